//! The static aeroelastic study's report: the case summary, spanwise lift and c_l against the
//! elliptic loading of the same lift, deflection and twist, von Mises stress and failure, a
//! projected 3-D view of the undeformed and deformed geometry, and the coupling residual
//! history — all read back from `summary.json`, `spanwise.csv` and `geometry.json`.

use flexaero_aero::lifting_line::EllipticLoading;
use flexaero_geom::thick_wing::camber_of_thick;
use serde::{Deserialize, Serialize};

use super::{SPANWISE_CSV, SUMMARY_JSON};
use crate::FlexaeroError;
use crate::analysis::{CoupledSolution, StaticResult};
use crate::report::plot::{LinePlot, Polyline3, Series, SeriesStyle, WireframePlot};
use crate::report::{CsvTable, Report, ReportSection, format_number, key_value_table, plot_row};
use crate::study::ResultsFolder;
use crate::vehicle::Vehicle;

/// File name of the geometry record.
pub const GEOMETRY_JSON: &str = "geometry.json";

/// The undeformed and deformed aero mesh of one surface (`geometry.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceGeometry {
    /// Surface name.
    pub name: String,
    /// Chordwise vertex rows.
    pub n_chord_nodes: usize,
    /// Spanwise vertex columns.
    pub n_span_nodes: usize,
    /// Half-span model mirrored about y = 0.
    pub symmetric: bool,
    /// Undeformed vertices [m], index i·n_span_nodes + j (as `SurfaceMesh`).
    pub undeformed: Vec<[f64; 3]>,
    /// Deformed vertices [m], same indexing.
    pub deformed: Vec<[f64; 3]>,
}

/// The beam of one flexible surface (`geometry.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeamGeometry {
    /// Name of the surface the beam belongs to.
    pub surface: String,
    /// Half-span model mirrored about y = 0.
    pub symmetric: bool,
    /// Undeformed node positions [m].
    pub nodes: Vec<[f64; 3]>,
    /// Node translations [m].
    pub translation: Vec<[f64; 3]>,
    /// Node rotation vectors [rad].
    pub rotation: Vec<[f64; 3]>,
}

/// Everything of the geometry the report and the VTK files need (`geometry.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeometryRecord {
    /// Aero meshes, in case order.
    pub surfaces: Vec<SurfaceGeometry>,
    /// Beams, in the order of the model's structures.
    pub beams: Vec<BeamGeometry>,
}

fn arr(v: &flexaero_core::Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl GeometryRecord {
    /// The undeformed meshes and beams of `vehicle` with the deformed state of `result`.
    /// Panel runs record the camber meshes: the mean of the thick wing's upper and lower
    /// nodes, which is exactly the vortex-lattice mesh of the same definition.
    pub fn new(vehicle: &Vehicle, result: &StaticResult) -> Self {
        let deformed: Vec<flexaero_geom::SurfaceMesh> = match &result.solution {
            CoupledSolution::Vlm(s) => s.meshes.clone(),
            CoupledSolution::Panel(s) => vehicle
                .lattice
                .meshes
                .iter()
                .zip(&s.meshes)
                .map(|(m, thick)| camber_of_thick(m, thick).unwrap_or_else(|| m.clone()))
                .collect(),
        };
        let surfaces = vehicle
            .lattice
            .meshes
            .iter()
            .zip(&deformed)
            .map(|(m, d)| SurfaceGeometry {
                name: m.name.clone(),
                n_chord_nodes: m.n_chord_nodes,
                n_span_nodes: m.n_span_nodes,
                symmetric: m.symmetric,
                undeformed: m.vertices.iter().map(arr).collect(),
                deformed: d.vertices.iter().map(arr).collect(),
            })
            .collect();
        let beams = vehicle
            .structures
            .iter()
            .zip(result.solution.displacements())
            .map(|(s, u)| BeamGeometry {
                surface: vehicle.surfaces[s.surface].definition.name().to_string(),
                symmetric: vehicle.surfaces[s.surface].definition.symmetric(),
                nodes: s.beam.nodes.iter().map(arr).collect(),
                translation: u.translation.iter().map(arr).collect(),
                rotation: u.rotation.iter().map(arr).collect(),
            })
            .collect();
        Self { surfaces, beams }
    }

    /// As JSON (floats in shortest round-trip form).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// One row of `spanwise.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanwiseRecord {
    /// Surface name.
    pub surface: String,
    /// Strip centre y [m].
    pub y: f64,
    /// Strip chord [m].
    pub chord: f64,
    /// Sectional lift coefficient.
    pub cl: f64,
    /// Lift per unit span [N/m].
    pub lift_per_span: f64,
    /// Deflection [m].
    pub deflection: f64,
    /// Twist [deg].
    pub twist_deg: f64,
    /// Von Mises stress [Pa].
    pub von_mises: f64,
    /// Failure value (NaN where the surface is rigid).
    pub failure: f64,
}

/// A static analysis read back from its results folder.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticRecord {
    /// `summary.json` as written (null for non-finite values).
    pub summary: serde_json::Map<String, serde_json::Value>,
    /// `spanwise.csv` rows.
    pub spanwise: Vec<SpanwiseRecord>,
    /// `geometry.json`.
    pub geometry: GeometryRecord,
    /// `surface_cp.csv` of a panel-method run (empty for the vortex lattice).
    pub surface_cp: Vec<SurfacePressureRecord>,
}

/// File of the panel centroids and their pressure coefficients, written by panel-method runs.
pub const SURFACE_CP_CSV: &str = "surface_cp.csv";

/// One panel of a panel-method run (`surface_cp.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePressureRecord {
    /// Index of the surface or body.
    pub surface: usize,
    /// Panel centroid [m], global frame.
    pub centroid: [f64; 3],
    /// Pressure coefficient C_p.
    pub cp: f64,
}

/// `surface_cp.csv` for panel centroids `(surface, centroid, cp)`.
pub fn surface_cp_csv(rows: impl Iterator<Item = SurfacePressureRecord>) -> String {
    let mut out = String::from("surface,x_m,y_m,z_m,cp\n");
    for r in rows {
        out.push_str(&format!(
            "{},{:.10e},{:.10e},{:.10e},{:.10e}\n",
            r.surface, r.centroid[0], r.centroid[1], r.centroid[2], r.cp
        ));
    }
    out
}

/// Quarter-chord line of a mesh (one point per vertex column) and the strip widths in the y–z
/// plane, as the vortex-lattice strip loads define them.
pub fn quarter_chord_line(mesh: &SurfaceGeometry) -> (Vec<[f64; 3]>, Vec<f64>) {
    let (nc, ns) = (mesh.n_chord_nodes, mesh.n_span_nodes);
    let v = |i: usize, j: usize| mesh.deformed[i * ns + j];
    let line: Vec<[f64; 3]> = (0..ns)
        .map(|j| {
            let (le, te) = (v(0, j), v(nc - 1, j));
            [0, 1, 2].map(|k| le[k] + 0.25 * (te[k] - le[k]))
        })
        .collect();
    let widths = line
        .windows(2)
        .map(|w| (w[1][1] - w[0][1]).hypot(w[1][2] - w[0][2]))
        .collect();
    (line, widths)
}

impl StaticRecord {
    /// Reads `summary.json`, `spanwise.csv`, `geometry.json` (and `surface_cp.csv` of a
    /// panel run) of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let text = |name: &str| -> Result<(String, String), FlexaeroError> {
            Ok((folder.read_text(name)?, folder.location(name)))
        };
        let (summary, spanwise, geometry) = (
            text(SUMMARY_JSON)?,
            text(SPANWISE_CSV)?,
            text(GEOMETRY_JSON)?,
        );
        let record = Self::parse(
            (&summary.0, &summary.1),
            (&spanwise.0, &spanwise.1),
            (&geometry.0, &geometry.1),
        )?;
        if folder.contains(SURFACE_CP_CSV) {
            let (cp, file) = text(SURFACE_CP_CSV)?;
            return record.with_surface_cp(&cp, &file);
        }
        Ok(record)
    }

    /// Parses the texts of `summary.json`, `spanwise.csv` and `geometry.json`, each given with
    /// its file name for error messages.
    pub fn parse(
        summary: (&str, &str),
        spanwise: (&str, &str),
        geometry: (&str, &str),
    ) -> Result<Self, FlexaeroError> {
        let summary_map: serde_json::Map<String, serde_json::Value> =
            serde_json::from_str(summary.0).map_err(|e| FlexaeroError::Parse {
                file: summary.1.to_string(),
                message: e.to_string(),
            })?;
        let file = spanwise.1;
        let table = CsvTable::parse(spanwise.0, file)?;
        let surface = table.column_index("surface", file)?;
        let col = |name: &str| table.numbers(name, file);
        let (y, chord, cl, lift, defl, twist, vm, failure) = (
            col("y_m")?,
            col("chord_m")?,
            col("cl")?,
            col("lift_per_span_N_m")?,
            col("deflection_m")?,
            col("twist_deg")?,
            col("von_mises_Pa")?,
            col("failure")?,
        );
        let rows = (0..table.rows.len())
            .map(|r| SpanwiseRecord {
                surface: table.rows[r][surface].clone(),
                y: y[r],
                chord: chord[r],
                cl: cl[r],
                lift_per_span: lift[r],
                deflection: defl[r],
                twist_deg: twist[r],
                von_mises: vm[r],
                failure: failure[r],
            })
            .collect();
        let geometry_record: GeometryRecord =
            serde_json::from_str(geometry.0).map_err(|e| FlexaeroError::Parse {
                file: geometry.1.to_string(),
                message: e.to_string(),
            })?;
        Ok(Self {
            summary: summary_map,
            spanwise: rows,
            geometry: geometry_record,
            surface_cp: Vec::new(),
        })
    }

    /// Adds the panel pressures of `surface_cp.csv` (text, file name for messages).
    pub fn with_surface_cp(mut self, text: &str, file: &str) -> Result<Self, FlexaeroError> {
        let table = CsvTable::parse(text, file)?;
        let col = |name: &str| table.numbers(name, file);
        let (surface, x, y, z, cp) = (
            col("surface")?,
            col("x_m")?,
            col("y_m")?,
            col("z_m")?,
            col("cp")?,
        );
        self.surface_cp = (0..table.rows.len())
            .map(|r| SurfacePressureRecord {
                surface: surface[r] as usize,
                centroid: [x[r], y[r], z[r]],
                cp: cp[r],
            })
            .collect();
        Ok(self)
    }

    /// A summary scalar (NaN if absent or null).
    pub fn scalar(&self, key: &str) -> f64 {
        self.summary
            .get(key)
            .and_then(serde_json::Value::as_f64)
            .unwrap_or(f64::NAN)
    }

    /// The spanwise rows of surface `name`.
    pub fn strips(&self, name: &str) -> Vec<&SpanwiseRecord> {
        self.spanwise.iter().filter(|r| r.surface == name).collect()
    }

    /// Lift of the modelled mesh of surface `k`, Σ l'_j w_j [N] (one half of a symmetric
    /// surface), and the elliptic loading of the same lift over the same strip line.
    pub fn elliptic_reference(&self, k: usize) -> Option<(f64, EllipticLoading)> {
        let mesh = self.geometry.surfaces.get(k)?;
        let strips = self.strips(&mesh.name);
        let (_, widths) = quarter_chord_line(mesh);
        if strips.len() != widths.len() {
            return None;
        }
        let lift: f64 = strips
            .iter()
            .zip(&widths)
            .map(|(s, w)| s.lift_per_span * w)
            .sum();
        let length: f64 = widths.iter().sum();
        Some((
            lift,
            EllipticLoading::with_lift(lift, length, mesh.symmetric),
        ))
    }

    /// The report sections of a static analysis.
    pub fn sections(&self) -> Vec<Box<dyn ReportSection + '_>> {
        let mut sections: Vec<Box<dyn ReportSection + '_>> = vec![Box::new(SummarySection(self))];
        // Spanwise plots only where there are strips (not for a bodies-only panel model).
        if !self.spanwise.is_empty() {
            sections.push(Box::new(SpanwiseLiftSection(self)));
            sections.push(Box::new(DeflectionTwistSection(self)));
            sections.push(Box::new(StressSection(self)));
        }
        if !self.surface_cp.is_empty() {
            sections.push(Box::new(SurfacePressureSection(self)));
        }
        if !self.geometry.surfaces.is_empty() {
            sections.push(Box::new(GeometrySection(self)));
        }
        sections.push(Box::new(ResidualSection(self)));
        sections
    }

    /// The whole report.
    pub fn report(&self) -> Report<'_> {
        let name = self
            .summary
            .get("case")
            .and_then(|v| v.as_str())
            .unwrap_or("case")
            .to_string();
        Report {
            title: format!("flexaero — {name}"),
            subtitle: if self.surface_cp.is_empty() {
                "Static aeroelastic analysis: vortex lattice coupled with tubular beam spars"
            } else {
                "Static analysis with the source–doublet panel method"
            }
            .into(),
            sections: self.sections(),
        }
    }
}

/// The labelled, unit-carrying rows of the summary table, in reading order.
const SUMMARY_ROWS: [(&str, &str); 28] = [
    ("status", "status"),
    ("converged", "converged"),
    ("coupling_iterations", "coupling iterations"),
    ("speed_m_s", "speed [m/s]"),
    ("alpha_deg", "angle of attack [deg]"),
    ("altitude_m", "altitude [m]"),
    ("density_kg_m3", "density [kg/m³]"),
    ("mach", "Mach"),
    ("dynamic_pressure_Pa", "dynamic pressure [Pa]"),
    ("reference_area_m2", "reference area [m²]"),
    ("aspect_ratio", "aspect ratio"),
    ("CL", "CL"),
    ("CD", "CD"),
    ("CDi", "CDi (Trefftz)"),
    ("CDi_near_field", "CDi (near field)"),
    ("CDv", "CDv"),
    ("CM", "CM"),
    ("L_over_D", "L/D"),
    ("lift_N", "lift [N]"),
    ("drag_N", "drag [N]"),
    ("structural_mass_kg", "structural mass [kg]"),
    ("failure", "failure (KS, ≤ 0 safe)"),
    ("max_failure", "largest failure value"),
    ("thickness_minus_radius_max_m", "max(t − r) [m]"),
    ("tip_deflection_m", "tip deflection [m]"),
    ("tip_twist_deg", "tip twist [deg]"),
    ("case", "case"),
    ("CDi_trefftz", "CDi (Trefftz)"),
];

fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => "—".into(),
        serde_json::Value::Bool(b) => b.to_string(),
        serde_json::Value::Number(n) => match n.as_i64() {
            Some(i) => i.to_string(),
            None => format_number(n.as_f64().unwrap_or(f64::NAN)),
        },
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

struct SummarySection<'a>(&'a StaticRecord);

impl ReportSection for SummarySection<'_> {
    fn title(&self) -> String {
        "Case summary".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let s = &self.0.summary;
        let mut rows: Vec<(String, String)> = SUMMARY_ROWS
            .iter()
            .filter(|(k, _)| *k != "case" && *k != "CDi_trefftz")
            .filter_map(|(k, label)| s.get(*k).map(|v| (label.to_string(), value_text(v))))
            .collect();
        // Scalars a later study adds appear without a label of their own.
        for (k, v) in s {
            if !v.is_array() && !SUMMARY_ROWS.iter().any(|(key, _)| key == k) {
                rows.push((k.clone(), value_text(v)));
            }
        }
        Ok(key_value_table(&rows))
    }
}

/// C_p of every panel against its streamwise position, one series per surface or body.
struct SurfacePressureSection<'a>(&'a StaticRecord);

impl ReportSection for SurfacePressureSection<'_> {
    fn title(&self) -> String {
        "Surface pressure".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let r = self.0;
        let n_surfaces = r
            .surface_cp
            .iter()
            .map(|p| p.surface + 1)
            .max()
            .unwrap_or(0);
        let series = (0..n_surfaces)
            .map(|k| Series {
                label: format!("surface {k} (panels)"),
                points: r
                    .surface_cp
                    .iter()
                    .filter(|p| p.surface == k)
                    .map(|p| (p.centroid[0], p.cp))
                    .collect(),
                style: SeriesStyle::Markers,
            })
            .collect();
        let plot = LinePlot {
            title: "Pressure coefficient at the panel centroids".into(),
            x_label: "x [m]".into(),
            y_label: "Cp".into(),
            series,
        };
        Ok(format!(
            "<p>Each point is one panel; C_p = 1 − (V/V∞)² from the doublet gradients \
             (docs/panel.md). <code>surface_cp.vtu</code> carries the same values for ParaView.</p>\n{}",
            plot.to_svg()?
        ))
    }
}

struct SpanwiseLiftSection<'a>(&'a StaticRecord);

impl ReportSection for SpanwiseLiftSection<'_> {
    fn title(&self) -> String {
        "Spanwise lift".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let r = self.0;
        let q = r.scalar("dynamic_pressure_Pa");
        let mut lift_series = Vec::new();
        let mut cl_series = Vec::new();
        let model = if r.surface_cp.is_empty() {
            "VLM"
        } else {
            "panel"
        };
        for (k, mesh) in r.geometry.surfaces.iter().enumerate() {
            let strips = r.strips(&mesh.name);
            lift_series.push(Series {
                label: format!("{} ({model})", mesh.name),
                points: strips.iter().map(|s| (s.y, s.lift_per_span)).collect(),
                style: SeriesStyle::LineMarkers,
            });
            cl_series.push(Series {
                label: format!("{} ({model})", mesh.name),
                points: strips.iter().map(|s| (s.y, s.cl)).collect(),
                style: SeriesStyle::LineMarkers,
            });
            let Some((_, ell)) = r.elliptic_reference(k) else {
                continue;
            };
            // The reference on a fine arc-length grid, mapped to y along the quarter-chord line.
            let (line, widths) = quarter_chord_line(mesh);
            let mut fine = Vec::new();
            let mut t0 = 0.0;
            for (j, w) in widths.iter().enumerate() {
                let n = 8;
                for m in 0..n {
                    let f = m as f64 / n as f64;
                    let y = line[j][1] + f * (line[j + 1][1] - line[j][1]);
                    fine.push((y, ell.lift_per_span(t0 + f * w)));
                }
                t0 += w;
            }
            fine.push((line[line.len() - 1][1], ell.lift_per_span(ell.length)));
            lift_series.push(Series {
                label: format!("{}: elliptic, same lift", mesh.name),
                points: fine,
                style: SeriesStyle::Dashed,
            });
            // c_l of the elliptic loading at the strip centres: l'_ell / (q c).
            let mut t = 0.0;
            let cl_ell = strips
                .iter()
                .zip(&widths)
                .map(|(s, w)| {
                    let p = (s.y, ell.lift_per_span(t + 0.5 * w) / (q * s.chord));
                    t += w;
                    p
                })
                .collect();
            cl_series.push(Series {
                label: format!("{}: elliptic, same lift", mesh.name),
                points: cl_ell,
                style: SeriesStyle::Dashed,
            });
        }
        let lift = LinePlot {
            title: "Lift per unit span".into(),
            x_label: "y [m]".into(),
            y_label: "l' [N/m]".into(),
            series: lift_series,
        };
        let cl = LinePlot {
            title: "Sectional lift coefficient".into(),
            x_label: "y [m]".into(),
            y_label: "cl [-]".into(),
            series: cl_series,
        };
        Ok(format!(
            "<div class=\"plots\">{}{}</div><p class=\"note\">Dashed: the elliptic loading l'(ξ) = l₀√(1 − ξ²) of the same \
             lift over the same strip line.</p>",
            lift.to_svg()?,
            cl.to_svg()?
        ))
    }
}

struct DeflectionTwistSection<'a>(&'a StaticRecord);

fn per_surface(
    r: &StaticRecord,
    value: impl Fn(&SpanwiseRecord) -> f64,
    flexible_only: bool,
) -> Vec<Series> {
    r.geometry
        .surfaces
        .iter()
        .filter(|m| !flexible_only || r.geometry.beams.iter().any(|b| b.surface == m.name))
        .map(|m| Series {
            label: m.name.clone(),
            points: r.strips(&m.name).iter().map(|s| (s.y, value(s))).collect(),
            style: SeriesStyle::LineMarkers,
        })
        .collect()
}

impl ReportSection for DeflectionTwistSection<'_> {
    fn title(&self) -> String {
        "Deflection and twist".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let deflection = LinePlot {
            title: "Vertical deflection".into(),
            x_label: "y [m]".into(),
            y_label: "w [m]".into(),
            series: per_surface(self.0, |s| s.deflection, true),
        };
        let twist = LinePlot {
            title: "Structural twist (nose up)".into(),
            x_label: "y [m]".into(),
            y_label: "θ [deg]".into(),
            series: per_surface(self.0, |s| s.twist_deg, true),
        };
        Ok(plot_row(&[deflection.to_svg()?, twist.to_svg()?]))
    }
}

struct StressSection<'a>(&'a StaticRecord);

impl ReportSection for StressSection<'_> {
    fn title(&self) -> String {
        "Stress and failure".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let stress = LinePlot {
            title: "Largest von Mises stress of each spar element".into(),
            x_label: "y [m]".into(),
            y_label: "σ_vm [MPa]".into(),
            series: per_surface(self.0, |s| s.von_mises * 1e-6, true),
        };
        let failure = LinePlot {
            title: "Failure value σ_vm/(σ_y/SF) − 1 (≤ 0 safe)".into(),
            x_label: "y [m]".into(),
            y_label: "failure [-]".into(),
            series: per_surface(self.0, |s| s.failure, true),
        };
        Ok(plot_row(&[stress.to_svg()?, failure.to_svg()?]))
    }
}

struct GeometrySection<'a>(&'a StaticRecord);

/// Grid lines of a mesh (chordwise rows and spanwise columns), mirrored when `mirror`.
fn mesh_lines(m: &SurfaceGeometry, v: &[[f64; 3]], mirror: bool, group: usize) -> Vec<Polyline3> {
    let (nc, ns) = (m.n_chord_nodes, m.n_span_nodes);
    let p = |i: usize, j: usize| {
        let q = v[i * ns + j];
        if mirror { [q[0], -q[1], q[2]] } else { q }
    };
    let mut lines: Vec<Polyline3> = (0..nc)
        .map(|i| Polyline3 {
            points: (0..ns).map(|j| p(i, j)).collect(),
            group,
        })
        .collect();
    lines.extend((0..ns).map(|j| Polyline3 {
        points: (0..nc).map(|i| p(i, j)).collect(),
        group,
    }));
    lines
}

impl ReportSection for GeometrySection<'_> {
    fn title(&self) -> String {
        "Undeformed and deformed geometry".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let g = &self.0.geometry;
        let mut lines = Vec::new();
        for m in &g.surfaces {
            for mirror in [false, true] {
                if mirror && !m.symmetric {
                    continue;
                }
                lines.extend(mesh_lines(m, &m.undeformed, mirror, 0));
                lines.extend(mesh_lines(m, &m.deformed, mirror, 1));
            }
        }
        for b in &g.beams {
            for mirror in [false, true] {
                if mirror && !b.symmetric {
                    continue;
                }
                let s = if mirror { -1.0 } else { 1.0 };
                lines.push(Polyline3 {
                    points: b
                        .nodes
                        .iter()
                        .zip(&b.translation)
                        .map(|(p, u)| [p[0] + u[0], s * (p[1] + u[1]), p[2] + u[2]])
                        .collect(),
                    group: 2,
                });
            }
        }
        let plot = WireframePlot {
            title: "Aero mesh and beam (true scale)".into(),
            groups: vec![
                ("undeformed mesh".into(), 1),
                ("deformed mesh".into(), 1),
                ("deformed beam".into(), 3),
            ],
            lines,
            view: [-1.0, -0.45, 0.6],
        };
        Ok(format!(
            "{}<p class=\"note\">Orthographic view from upstream, port side and above; \
             displacements at true scale.</p>",
            plot.to_svg()?
        ))
    }
}

struct ResidualSection<'a>(&'a StaticRecord);

impl ReportSection for ResidualSection<'_> {
    fn title(&self) -> String {
        "Coupling convergence".into()
    }
    fn render(&self) -> Result<String, FlexaeroError> {
        let history: Vec<f64> = self
            .0
            .summary
            .get("residual_history")
            .and_then(|v| v.as_array())
            .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
            .unwrap_or_default();
        let points: Vec<(f64, f64)> = history
            .iter()
            .enumerate()
            .filter(|(_, r)| **r > 0.0)
            .map(|(k, r)| ((k + 1) as f64, r.log10()))
            .collect();
        if points.is_empty() {
            return Ok("<p class=\"note\">No coupling iterations (rigid model).</p>".into());
        }
        let plot = LinePlot {
            title: "Relative displacement residual per coupling iteration".into(),
            x_label: "iteration".into(),
            y_label: "log10 residual".into(),
            series: vec![Series {
                label: "residual".into(),
                points,
                style: SeriesStyle::LineMarkers,
            }],
        };
        plot.to_svg()
    }
}
