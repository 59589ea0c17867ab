//! The polar's report: the characteristic values of the flexible and the rigid vehicle side
//! by side, C_L(α), C_D(C_L), C_M(α) and C_L/C_D(C_L) of both, and the table of points — read
//! back from `polar.json` and `polar.csv` alone.

use std::fmt::Write as _;

use super::{POLAR_CSV, POLAR_JSON, PolarDescription, PolarFit};
use crate::FlexaeroError;
use crate::report::plot::{LinePlot, Series, SeriesStyle};
use crate::report::{
    CsvTable, Report, ReportSection, escape_html, format_number, key_value_table, plot_row,
};
use crate::study::ResultsFolder;

/// A polar's results folder read back.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarRecord {
    /// `polar.json`.
    pub description: PolarDescription,
    /// `polar.csv`.
    pub table: CsvTable,
}

impl PolarRecord {
    /// Reads `polar.json` and `polar.csv` of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let description = serde_json::from_str(&folder.read_text(POLAR_JSON)?).map_err(|e| {
            FlexaeroError::Parse {
                file: folder.location(POLAR_JSON),
                message: e.to_string(),
            }
        })?;
        let table = CsvTable::parse(&folder.read_text(POLAR_CSV)?, &folder.location(POLAR_CSV))?;
        for c in ["configuration", "alpha_deg", "CL", "CD", "CM", "L_over_D"] {
            table.column_index(c, POLAR_CSV)?;
        }
        Ok(Self { description, table })
    }

    /// The (x, y) points of one configuration.
    fn series(&self, configuration: &str, x: &str, y: &str) -> Result<Series, FlexaeroError> {
        let c = self.table.column_index("configuration", POLAR_CSV)?;
        let xs = self.table.numbers(x, POLAR_CSV)?;
        let ys = self.table.numbers(y, POLAR_CSV)?;
        let points = self
            .table
            .rows
            .iter()
            .enumerate()
            .filter(|(_, r)| r[c] == configuration)
            .map(|(k, _)| (xs[k], ys[k]))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect();
        Ok(Series {
            label: configuration.into(),
            points,
            style: if configuration == "rigid" {
                SeriesStyle::Dashed
            } else {
                SeriesStyle::LineMarkers
            },
        })
    }

    fn configurations(&self) -> Vec<&'static str> {
        if self.description.rigid.is_some() {
            vec!["flexible", "rigid"]
        } else {
            vec!["flexible"]
        }
    }

    /// The whole report.
    pub fn report(&self) -> Report<'_> {
        let d = &self.description;
        Report {
            title: format!("flexaero — {} polar", d.case),
            subtitle: format!(
                "{} points at {} m/s, flexible{}",
                self.table.rows.len() / self.configurations().len().max(1),
                format_number(d.speed_m_s),
                if d.rigid.is_some() { " and rigid" } else { "" }
            ),
            sections: vec![
                Box::new(Characteristics(self)),
                Box::new(Curves(self)),
                Box::new(Points(self)),
            ],
        }
    }
}

/// One value of a fit.
type FitValue = fn(&PolarFit) -> f64;

/// The rows of the characteristic values: (label, value of a fit).
const FIT_ROWS: [(&str, FitValue); 8] = [
    ("C_Lα [1/rad]", |f| f.cl_alpha),
    ("α₀ [deg]", |f| f.alpha_zero_lift_deg),
    ("C_D0", |f| f.cd0),
    ("Oswald efficiency e", |f| f.oswald_efficiency),
    ("induced span efficiency e_i", |f| f.span_efficiency),
    ("C_M0", |f| f.cm0),
    ("dC_M/dC_L", |f| f.dcm_dcl),
    ("aerodynamic centre x [m]", |f| f.aerodynamic_centre_x_m),
];

/// The characteristic values as a text table (the command line's summary).
pub fn fits_text(d: &PolarDescription) -> String {
    let mut out = format!("flexaero polar — {}\n", d.case);
    let _ = writeln!(out, "  {:<30} {:>14} {:>14}", "", "flexible", "rigid");
    for (label, value) in FIT_ROWS {
        let cell = |f: &Option<PolarFit>| {
            f.as_ref()
                .map_or("—".to_string(), |f| format_number(value(f)))
        };
        let _ = writeln!(
            out,
            "  {label:<30} {:>14} {:>14}",
            cell(&d.flexible),
            cell(&d.rigid)
        );
    }
    out
}

struct Characteristics<'a>(&'a PolarRecord);

impl ReportSection for Characteristics<'_> {
    fn title(&self) -> String {
        "Characteristic values".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let d = &self.0.description;
        let mut out = String::from(
            "<table class=\"data\">\n<tr><th>quantity</th><th>flexible</th><th>rigid</th></tr>\n",
        );
        for (label, value) in FIT_ROWS {
            let cell = |f: &Option<PolarFit>| {
                f.as_ref()
                    .map_or("—".to_string(), |f| format_number(value(f)))
            };
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape_html(label),
                cell(&d.flexible),
                cell(&d.rigid)
            );
        }
        out.push_str("</table>\n");
        out.push_str(&key_value_table(&[
            (
                "reference area [m²]".into(),
                format_number(d.reference_area_m2),
            ),
            (
                "reference chord [m]".into(),
                format_number(d.reference_chord_m),
            ),
            (
                "reference span [m]".into(),
                format_number(d.reference_span_m),
            ),
            (
                "moment reference point [m]".into(),
                format!(
                    "({}, {}, {})",
                    format_number(d.moment_point_m[0]),
                    format_number(d.moment_point_m[1]),
                    format_number(d.moment_point_m[2])
                ),
            ),
        ]));
        out.push_str(
            "<p class=\"note\">Least-squares fits of the converged points: C_L = C_Lα (α − α₀); \
             C_D = C_D0 + C_L²/(π A e), A = b²/S; C_Di = C_L²/(π A e_i); \
             x_ac = x_ref − c dC_M/dC_L.</p>\n",
        );
        Ok(out)
    }
}

struct Curves<'a>(&'a PolarRecord);

impl ReportSection for Curves<'_> {
    fn title(&self) -> String {
        "Lift, drag and pitching moment".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let r = self.0;
        let plot = |title: &str, x: &str, y: &str, x_label: &str, y_label: &str| {
            let series = r
                .configurations()
                .iter()
                .map(|c| r.series(c, x, y))
                .collect::<Result<Vec<_>, _>>()?;
            LinePlot {
                title: title.into(),
                x_label: x_label.into(),
                y_label: y_label.into(),
                series,
            }
            .to_svg()
        };
        Ok(plot_row(&[
            plot("Lift curve", "alpha_deg", "CL", "α [deg]", "C_L")?,
            plot("Drag polar", "CL", "CD", "C_L", "C_D")?,
            plot("Pitching moment", "alpha_deg", "CM", "α [deg]", "C_M")?,
            plot("Lift-to-drag ratio", "CL", "L_over_D", "C_L", "C_L/C_D")?,
        ]))
    }
}

struct Points<'a>(&'a PolarRecord);

impl ReportSection for Points<'_> {
    fn title(&self) -> String {
        "Points".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let t = &self.0.table;
        let mut out = String::from("<div class=\"wide\"><table class=\"data\">\n<tr>");
        for h in &t.header {
            let _ = write!(out, "<th>{}</th>", escape_html(h));
        }
        out.push_str("</tr>\n");
        for row in &t.rows {
            out.push_str("<tr>");
            for cell in row {
                let text = match cell.parse::<f64>() {
                    Ok(v) if cell.contains(['.', 'e', 'E']) => format_number(v),
                    _ => cell.clone(),
                };
                let _ = write!(out, "<td>{}</td>", escape_html(&text));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</table></div>\n");
        Ok(out)
    }
}
