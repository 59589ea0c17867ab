//! The optimisation's report: the baseline-versus-optimum table and the convergence of the
//! objective, the constraint violation and the gradient norm — read back from
//! `optimisation.json` and `history.sqlite` alone. The full analyses of both designs have
//! their own reports in `baseline/` and `optimum/`.

use std::fmt::Write as _;

use flexaero_opt::{HISTORY_FILE_NAME, History, read_history};

use super::run::{OPTIMISATION_JSON, OptimisationOutcome};
use crate::FlexaeroError;
use crate::report::plot::{LinePlot, Series, SeriesStyle};
use crate::report::{Report, ReportSection, escape_html, format_number, plot_row};
use crate::study::{ResultsFolder, with_file_on_disk};

/// An optimisation results folder read back.
#[derive(Debug, Clone)]
pub struct OptimisationRecord {
    /// `optimisation.json`.
    pub outcome: OptimisationOutcome,
    /// `history.sqlite`.
    pub history: History,
}

impl OptimisationRecord {
    /// Reads `optimisation.json` and `history.sqlite` of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let outcome = serde_json::from_str(&folder.read_text(OPTIMISATION_JSON)?).map_err(|e| {
            FlexaeroError::Parse {
                file: folder.location(OPTIMISATION_JSON),
                message: e.to_string(),
            }
        })?;
        let history = with_file_on_disk(folder, HISTORY_FILE_NAME, |path| Ok(read_history(path)?))?;
        Ok(Self { outcome, history })
    }

    /// The whole report.
    pub fn report(&self) -> Report<'_> {
        let o = &self.outcome;
        Report {
            title: format!("flexaero — {} optimisation", o.case),
            subtitle: format!(
                "{}: {} in {} evaluations ({:.2} s); W0 = {} N",
                o.algorithm,
                o.status,
                o.evaluations,
                o.wall_time_s,
                format_number(o.fixed_weight)
            ),
            sections: vec![Box::new(Comparison(self)), Box::new(Convergence(self))],
        }
    }
}

struct Comparison<'a>(&'a OptimisationRecord);

impl ReportSection for Comparison<'_> {
    fn title(&self) -> String {
        "Baseline and optimum".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let mut out = String::from(
            "<table class=\"data\">\n<tr><th>quantity</th><th>baseline</th><th>optimum</th>\
             <th>change</th></tr>\n",
        );
        for r in &self.0.outcome.comparison {
            let change = if r.baseline.abs() > 1e-12 && r.optimum.is_finite() {
                format!("{:+.1} %", 100.0 * (r.optimum / r.baseline - 1.0))
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape_html(&r.quantity),
                format_number(r.baseline),
                format_number(r.optimum),
                change
            );
        }
        out.push_str(
            "</table>\n<p class=\"note\">Full analyses: <a href=\"baseline/report.html\">\
             baseline</a>, <a href=\"optimum/report.html\">optimum</a>; the optimum as a case \
             file: <code>optimum.toml</code>.</p>\n",
        );
        Ok(out)
    }
}

struct Convergence<'a>(&'a OptimisationRecord);

impl ReportSection for Convergence<'_> {
    fn title(&self) -> String {
        "Convergence".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let h = &self.0.history;
        let series = |label: &str, y: &dyn Fn(usize) -> f64| Series {
            label: label.into(),
            points: (0..h.entries.len())
                .map(|k| (h.entries[k].record.iteration as f64, y(k)))
                .collect(),
            style: SeriesStyle::LineMarkers,
        };
        let plots = [
            LinePlot {
                title: format!("{} at each evaluation", h.objective_name),
                x_label: "evaluation".into(),
                y_label: h.objective_name.clone(),
                series: vec![series(&h.objective_name, &|k| {
                    h.entries[k].record.objective
                })],
            },
            LinePlot {
                title: "largest scaled constraint violation".into(),
                x_label: "evaluation".into(),
                y_label: "max violation [-]".into(),
                series: vec![series("max violation", &|k| {
                    h.entries[k].record.max_violation
                })],
            },
            LinePlot {
                title: "objective gradient norm".into(),
                x_label: "evaluation".into(),
                y_label: "|df/dx| (physical variables)".into(),
                series: vec![series("gradient norm", &|k| {
                    h.entries[k].record.gradient_norm.unwrap_or(f64::NAN)
                })],
            },
        ];
        let svgs = plots
            .iter()
            .map(LinePlot::to_svg)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(plot_row(&svgs))
    }
}
