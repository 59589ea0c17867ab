//! The modes study's report: mass properties and the frequency table of each structure, the
//! frequencies against the mode number, and wireframe views of the first elastic mode shapes
//! — read back from `modes.json` alone.

use std::fmt::Write as _;

use super::{MODES_JSON, ModesDescription, StructureModes, animation_amplitude};
use crate::FlexaeroError;
use crate::report::plot::{LinePlot, Polyline3, Series, SeriesStyle, WireframePlot};
use crate::report::{Report, ReportSection, escape_html, format_number, key_value_table, plot_row};
use crate::study::ResultsFolder;

/// Elastic mode shapes drawn per structure.
const SHAPES_DRAWN: usize = 4;

/// A modes results folder read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesRecord {
    /// `modes.json`.
    pub description: ModesDescription,
}

impl ModesRecord {
    /// Reads `modes.json` of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let description = serde_json::from_str(&folder.read_text(MODES_JSON)?).map_err(|e| {
            FlexaeroError::Parse {
                file: folder.location(MODES_JSON),
                message: e.to_string(),
            }
        })?;
        Ok(Self { description })
    }

    /// The whole report.
    pub fn report(&self) -> Report<'_> {
        let d = &self.description;
        let mut sections: Vec<Box<dyn ReportSection + '_>> = Vec::new();
        for st in &d.structures {
            sections.push(Box::new(Frequencies(st)));
            sections.push(Box::new(Shapes(st)));
        }
        Report {
            title: format!("flexaero — {} natural modes", d.case),
            subtitle: format!(
                "{} modes of {} structure(s), support: {}",
                d.settings.n_modes,
                d.structures.len(),
                match d.settings.support {
                    super::ModeSupport::Case => "as in the static study",
                    super::ModeSupport::Free => "free",
                }
            ),
            sections,
        }
    }
}

/// The frequency tables as text (the command line's summary).
pub fn modes_text(d: &ModesDescription) -> String {
    let mut out = format!("flexaero modes — {}\n", d.case);
    for st in &d.structures {
        let _ = writeln!(
            out,
            "  {} ({}), mass {} kg",
            st.surface,
            st.support,
            format_number(st.mass_kg)
        );
        let _ = writeln!(out, "  {:>6} {:<11} {:>14}", "mode", "kind", "f [Hz]");
        for m in &st.modes {
            let _ = writeln!(
                out,
                "  {:>6} {:<11} {:>14}",
                m.mode,
                m.kind,
                format_number(m.frequency_hz)
            );
        }
    }
    out
}

struct Frequencies<'a>(&'a StructureModes);

impl ReportSection for Frequencies<'_> {
    fn title(&self) -> String {
        format!("Natural frequencies: {}", self.0.surface)
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let st = self.0;
        let v = |a: [f64; 3]| {
            format!(
                "({}, {}, {})",
                format_number(a[0]),
                format_number(a[1]),
                format_number(a[2])
            )
        };
        let mut out = key_value_table(&[
            ("support".into(), st.support.clone()),
            ("mass [kg]".into(), format_number(st.mass_kg)),
            ("centre of gravity [m]".into(), v(st.centre_of_gravity_m)),
            (
                "inertia about the centre of gravity [kg m²]".into(),
                st.inertia_kg_m2
                    .iter()
                    .map(|r| v(*r))
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
        ]);
        let elastic: Vec<(f64, f64)> = st
            .modes
            .iter()
            .filter(|m| m.kind == "elastic")
            .map(|m| (m.mode as f64, m.frequency_hz))
            .collect();
        if !elastic.is_empty() {
            out.push_str(&plot_row(&[LinePlot {
                title: "Elastic natural frequencies".into(),
                x_label: "mode".into(),
                y_label: "f [Hz]".into(),
                series: vec![Series {
                    label: st.surface.clone(),
                    points: elastic,
                    style: SeriesStyle::LineMarkers,
                }],
            }
            .to_svg()?]));
        }
        out.push_str(
            "<table class=\"data\">\n<tr><th>mode</th><th>kind</th><th>f [Hz]</th>\
             <th>ω [rad/s]</th></tr>\n",
        );
        for m in &st.modes {
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                m.mode,
                escape_html(&m.kind),
                format_number(m.frequency_hz),
                format_number(m.omega_rad_s)
            );
        }
        out.push_str(
            "</table>\n<p class=\"note\">K φ = ω² M φ with the consistent mass matrix; \
             shapes mass-normalised (φᵀ M φ = 1); rigid-body modes (zero strain energy) first, \
             with ω = 0.</p>\n",
        );
        Ok(out)
    }
}

struct Shapes<'a>(&'a StructureModes);

impl ReportSection for Shapes<'_> {
    fn title(&self) -> String {
        format!("Mode shapes: {}", self.0.surface)
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let st = self.0;
        let line = |amplitude: f64, m: &super::ModeRecord, group: usize| -> Vec<Polyline3> {
            st.elements
                .iter()
                .map(|e| Polyline3 {
                    points: e
                        .iter()
                        .map(|&n| {
                            [0, 1, 2].map(|c| st.nodes[n][c] + amplitude * m.translation[n][c])
                        })
                        .collect(),
                    group,
                })
                .collect()
        };
        let plots = st
            .modes
            .iter()
            .filter(|m| m.kind == "elastic")
            .take(SHAPES_DRAWN)
            .map(|m| {
                let a = animation_amplitude(st, m);
                let mut lines = line(0.0, m, 0);
                lines.extend(line(a, m, 1));
                WireframePlot {
                    title: format!("mode {}: {} Hz", m.mode, format_number(m.frequency_hz)),
                    groups: vec![("undeformed".into(), 1), ("mode shape".into(), 2)],
                    lines,
                    view: [-1.0, -0.6, 0.5],
                }
                .to_svg()
            })
            .collect::<Result<Vec<_>, _>>()?;
        if plots.is_empty() {
            return Ok("<p>No elastic mode among those computed.</p>\n".into());
        }
        let mut out = plot_row(&plots);
        out.push_str(
            "<p class=\"note\">Largest translation drawn at a tenth of the structure's extent. \
             modes.pvd holds every shape (ParaView: Warp By Vector on mode_translation); \
             animation/mode-SS-NN.pvd animates each over one period.</p>\n",
        );
        Ok(out)
    }
}
