//! The sweep's report: the swept quantities (CL, CDi, CD, tip deflection, failure for a
//! sweep of static analyses; the first numeric scalars of any other point study) against the
//! first swept key, one line per combination of the other keys, and the table of points — read
//! back from `sweep.json` and `sweep.csv` alone.

use std::fmt::Write as _;

use super::{SWEEP_CSV, SWEEP_JSON, SweepDescription};
use crate::FlexaeroError;
use crate::report::plot::{LinePlot, Series, SeriesStyle};
use crate::report::{CsvTable, Report, ReportSection, escape_html, format_number, plot_row};
use crate::study::ResultsFolder;

/// `sweep.json` and `sweep.csv` read back.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRecord {
    /// Case name.
    pub case: String,
    /// The swept keys, in order (the columns after `point`).
    pub keys: Vec<String>,
    /// The points' study.
    pub point_study: String,
    /// The table.
    pub table: CsvTable,
}

impl SweepRecord {
    /// Reads `sweep.json` and `sweep.csv` of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let description: SweepDescription = serde_json::from_str(&folder.read_text(SWEEP_JSON)?)
            .map_err(|e| FlexaeroError::Parse {
                file: folder.location(SWEEP_JSON),
                message: e.to_string(),
            })?;
        let file = folder.location(SWEEP_CSV);
        let table = CsvTable::parse(&folder.read_text(SWEEP_CSV)?, &file)?;
        for k in &description.keys {
            table.column_index(k, &file)?;
        }
        Ok(Self {
            case: description.case,
            keys: description.keys,
            point_study: description.point_study,
            table,
        })
    }

    /// The scalar columns (after `point` and the keys).
    pub fn scalar_columns(&self) -> &[String] {
        let start = (1 + self.keys.len()).min(self.table.header.len());
        &self.table.header[start..]
    }

    /// The quantities plotted against the first key: those of [`SWEPT_PLOTS`] the table has,
    /// else its first five numeric scalar columns.
    pub fn plotted(&self) -> Vec<(String, String)> {
        let columns = self.scalar_columns();
        let known: Vec<(String, String)> = SWEPT_PLOTS
            .iter()
            .filter(|(q, _)| columns.iter().any(|c| c == q))
            .map(|(q, l)| (q.to_string(), l.to_string()))
            .collect();
        if !known.is_empty() {
            return known;
        }
        columns
            .iter()
            .filter(|c| {
                self.table
                    .numbers(c, SWEEP_CSV)
                    .is_ok_and(|v| v.iter().any(|x| x.is_finite()))
            })
            .take(5)
            .map(|c| (c.clone(), c.clone()))
            .collect()
    }

    /// The points as a text table: point, the keys and a few headline columns.
    pub fn text_table(&self) -> String {
        text_table_of(&self.case, &self.keys, &self.table)
    }

    /// The report sections of a sweep.
    pub fn sections(&self) -> Vec<Box<dyn ReportSection + '_>> {
        let mut sections: Vec<Box<dyn ReportSection + '_>> = vec![Box::new(SweptQuantities(self))];
        sections.push(Box::new(PointTable(self)));
        sections
    }

    /// The whole report.
    pub fn report(&self) -> Report<'_> {
        Report {
            title: format!("flexaero — {} sweep", self.case),
            subtitle: format!(
                "{} points over {}",
                self.table.rows.len(),
                self.keys.join(", ")
            ),
            sections: self.sections(),
        }
    }

    /// Series of column `quantity` against the first key, one per combination of the other
    /// keys' values (in order of first appearance).
    pub fn series_against_first_key(&self, quantity: &str) -> Result<Vec<Series>, FlexaeroError> {
        let file = SWEEP_CSV;
        let x = self.table.numbers(&self.keys[0], file)?;
        let y = self.table.numbers(quantity, file)?;
        let others: Vec<usize> = self.keys[1..]
            .iter()
            .map(|k| self.table.column_index(k, file))
            .collect::<Result<_, _>>()?;
        let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for (r, row) in self.table.rows.iter().enumerate() {
            let label = others
                .iter()
                .map(|&c| format!("{} = {}", self.table.header[c], row[c]))
                .collect::<Vec<_>>()
                .join(", ");
            match groups.iter_mut().find(|(l, _)| *l == label) {
                Some((_, pts)) => pts.push((x[r], y[r])),
                None => groups.push((label, vec![(x[r], y[r])])),
            }
        }
        Ok(groups
            .into_iter()
            .map(|(label, mut points)| {
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label: if label.is_empty() {
                        quantity.to_string()
                    } else {
                        label
                    },
                    points,
                    style: SeriesStyle::LineMarkers,
                }
            })
            .collect())
    }
}

/// The quantities plotted against the first swept key, with their axis labels.
pub const SWEPT_PLOTS: [(&str, &str); 5] = [
    ("CL", "CL [-]"),
    ("CDi", "CDi [-]"),
    ("CD", "CD [-]"),
    ("tip_deflection_m", "tip deflection [m]"),
    ("failure", "failure (KS) [-]"),
];

struct SweptQuantities<'a>(&'a SweepRecord);

impl ReportSection for SweptQuantities<'_> {
    fn title(&self) -> String {
        format!("Swept quantities against {}", self.0.keys[0])
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let mut plots = Vec::new();
        for (q, label) in self.0.plotted() {
            let plot = LinePlot {
                title: format!("{q} against {}", self.0.keys[0]),
                x_label: self.0.keys[0].clone(),
                y_label: label,
                series: self.0.series_against_first_key(&q)?,
            };
            plots.push(plot.to_svg()?);
        }
        Ok(plot_row(&plots))
    }
}

struct PointTable<'a>(&'a SweepRecord);

impl ReportSection for PointTable<'_> {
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

/// The headline columns of the text table, where the table has them.
const HEADLINE: [(&str, &str); 6] = [
    ("CL", "CL"),
    ("CD", "CD"),
    ("CDi", "CDi"),
    ("tip_deflection_m", "tip defl. [m]"),
    ("failure", "failure"),
    ("converged", "converged"),
];

/// The sweep of `case` over `keys` as a text table.
pub fn text_table_of(case: &str, keys: &[String], table: &CsvTable) -> String {
    let mut picked: Vec<(usize, String)> = vec![(0, "point".into())];
    for k in keys {
        if let Ok(c) = table.column_index(k, SWEEP_CSV) {
            picked.push((c, k.clone()));
        }
    }
    let mut headline: Vec<(usize, String)> = HEADLINE
        .iter()
        .filter_map(|(name, label)| {
            table
                .column_index(name, SWEEP_CSV)
                .ok()
                .map(|c| (c, label.to_string()))
        })
        .collect();
    if headline.is_empty() {
        headline = (1 + keys.len()..table.header.len())
            .take(6)
            .map(|c| (c, table.header[c].clone()))
            .collect();
    }
    picked.extend(headline);
    let cell = |raw: &str| match raw.parse::<f64>() {
        Ok(v) if raw.contains(['.', 'e', 'E']) => format_number(v),
        _ => raw.to_string(),
    };
    let rows: Vec<Vec<String>> = table
        .rows
        .iter()
        .map(|r| picked.iter().map(|(c, _)| cell(&r[*c])).collect())
        .collect();
    let widths: Vec<usize> = (0..picked.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].chars().count())
                .chain([picked[c].1.chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: Vec<&str>| {
        let mut l = String::from(" ");
        for (c, w) in cells.iter().zip(&widths) {
            let _ = write!(l, " {c:>w$}");
        }
        l.push('\n');
        l
    };
    let mut out = format!("flexaero sweep — {case} ({} points)\n", table.rows.len());
    out.push_str(&line(picked.iter().map(|(_, h)| h.as_str()).collect()));
    for r in &rows {
        out.push_str(&line(r.iter().map(String::as_str).collect()));
    }
    out
}

/// The text table of a sweep from its description and `sweep.csv` text.
pub fn text_table(description: &SweepDescription, csv: &str) -> String {
    match CsvTable::parse(csv, SWEEP_CSV) {
        Ok(table) => text_table_of(&description.case, &description.keys, &table),
        Err(e) => e.to_string(),
    }
}
