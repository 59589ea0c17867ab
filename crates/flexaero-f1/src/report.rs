//! The F1 tailoring study's report: induced drag, downforce, tip twist and the first-ply failure
//! index against speed for the benchmark and the tailored wings of every ply count, and the
//! study's summary tables — read back from `speed_sweep.csv` and `summary.md` alone.

use flexaero::FlexaeroError;
use flexaero::report::plot::{LinePlot, Series, SeriesStyle};
use flexaero::report::{CsvTable, Report, ReportSection, escape_html};
use flexaero::study::ResultsFolder;

use crate::results::{SPEED_SWEEP_CSV, SUMMARY_MD};

/// A tailoring results folder read back.
#[derive(Debug, Clone, PartialEq)]
pub struct TailoringRecord {
    /// Case name (the folder name).
    pub case: String,
    /// `speed_sweep.csv`.
    pub sweep: CsvTable,
    /// `summary.md`.
    pub summary: String,
}

/// The quantities plotted against speed, with their axis labels.
const PLOTS: [(&str, &str); 4] = [
    ("CDi", "CDi [-]"),
    ("downforce_N", "downforce [N]"),
    ("tip_twist_deg", "tip twist [deg]"),
    ("failure_index", "first-ply failure index [-]"),
];

impl TailoringRecord {
    /// Reads `speed_sweep.csv` and `summary.md` of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let sweep = CsvTable::parse(
            &folder.read_text(SPEED_SWEEP_CSV)?,
            &folder.location(SPEED_SWEEP_CSV),
        )?;
        let summary = folder.read_text(SUMMARY_MD)?;
        let case = folder.folder_name();
        Ok(Self {
            case,
            sweep,
            summary,
        })
    }

    /// The whole report.
    pub fn report(&self) -> Report<'_> {
        Report {
            title: format!("flexaero — {} tailoring study", self.case),
            subtitle: "composite-skin lamination parameters optimised for low induced drag at \
                       speed with the cornering downforce kept"
                .into(),
            sections: vec![Box::new(AgainstSpeed(self)), Box::new(Summary(self))],
        }
    }

    /// `quantity` against speed, one series per (ply count, wing).
    fn series(&self, quantity: &str) -> Result<Vec<Series>, FlexaeroError> {
        let file = SPEED_SWEEP_CSV;
        let t = &self.sweep;
        let (plies, wing) = (
            t.column_index("n_plies", file)?,
            t.column_index("wing", file)?,
        );
        let v = t.numbers("speed_m_s", file)?;
        let y = t.numbers(quantity, file)?;
        let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for (r, row) in t.rows.iter().enumerate() {
            let label = format!("{} plies, {}", row[plies], row[wing]);
            match groups.iter_mut().find(|(l, _)| *l == label) {
                Some((_, pts)) => pts.push((v[r], y[r])),
                None => groups.push((label, vec![(v[r], y[r])])),
            }
        }
        Ok(groups
            .into_iter()
            .map(|(label, mut points)| {
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label,
                    points,
                    style: SeriesStyle::LineMarkers,
                }
            })
            .collect())
    }
}

struct AgainstSpeed<'a>(&'a TailoringRecord);

impl ReportSection for AgainstSpeed<'_> {
    fn title(&self) -> String {
        "Against speed".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let mut svgs = Vec::new();
        for (q, label) in PLOTS {
            let plot = LinePlot {
                title: format!("{q} against speed"),
                x_label: "speed [m/s]".into(),
                y_label: label.into(),
                series: self.0.series(q)?,
            };
            svgs.push(plot.to_svg()?);
        }
        Ok(flexaero::report::plot_row(&svgs))
    }
}

struct Summary<'a>(&'a TailoringRecord);

impl ReportSection for Summary<'_> {
    fn title(&self) -> String {
        "Study summary (summary.md)".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        Ok(format!(
            "<div class=\"wide\"><pre>{}</pre></div>\n",
            escape_html(&self.0.summary)
        ))
    }
}
