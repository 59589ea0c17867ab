//! Natural modes (`[study] kind = "modes"`): the natural frequencies and mode shapes of the
//! vehicle's structures, K φ = ω² M φ, held as in the static study or free.
//!
//! K is the static analysis's stiffness and M the consistent mass matrix of the same beam
//! elements ([`flexaero_struct::beam::mass`]): tube spars (ρA, ρJ) and composite boxes (the
//! walls' and core's mass and polar mass moment per length). Rigid-body modes of a free
//! structure are identified and listed first with ω = 0; the elastic modes follow in
//! ascending order, mass-normalised. The dense solver ([`NaturalModes::dense`]) serves the
//! beam models of today's vehicles (a few hundred degrees of freedom each).
//!
//! Each flexible surface's structure is its own model, unless the case joins the structures
//! and beams into one vehicle structure (`[[beam]]`, `[[joint]]`, `[support]`): then the
//! joined structure is the one model, its rigid joints eliminated
//! ([`NaturalModes::dense_joined`], and the Lanczos solver on Tᵀ K T, Tᵀ M T).
//!
//! Files: `modes.csv` (one row per structure and mode), `modes.json` (mass properties,
//! frequencies and shapes), `modes.pvd` with one `shapes/mode-SS-NN.vtu` per mode (structure
//! SS, mode NN: the undeformed beam with the shape as point data, for ParaView's "Warp By
//! Vector") and, with `animation_frames` > 0, `animation/mode-SS-NN.pvd` animating each mode
//! over one period.

pub mod report;

use std::fmt::Write as _;

use flexaero_core::Vec3;
use flexaero_struct::beam::{
    DofMap, MassModel, MassProperties, ModeKind, NaturalModes, assemble_mass_dense,
    assemble_stiffness_dense,
};
use flexaero_struct::{BeamElementKind, BeamModel, NodalDisplacements, Support};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::FlexaeroError;
use crate::case::Case;
use crate::results::vtk::{DataArray, PvdEntry, UnstructuredGrid, VTK_LINE, pvd_collection};
use crate::study::{Outcome, ResultFile, ResultsFolder, Scalar, Study, StudyJob, StudyOutput};
use crate::vehicle::Vehicle;
pub use report::ModesRecord;

/// File name of the frequency table.
pub const MODES_CSV: &str = "modes.csv";
/// File name of the mass properties, frequencies and shapes.
pub const MODES_JSON: &str = "modes.json";
/// File name of the collection of mode shapes.
pub const MODES_PVD: &str = "modes.pvd";
/// Folder of the mode-shape grids.
pub const SHAPES_DIR: &str = "shapes";
/// Folder of the animated series.
pub const ANIMATION_DIR: &str = "animation";

/// The modes study.
pub struct ModesStudy;

/// The name the modes of a joined vehicle structure go by (`surface` in the files).
pub const VEHICLE_STRUCTURE: &str = "vehicle";

/// How the structures are held for the modes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ModeSupport {
    /// As in the static study: a half span clamped at its root (or held at its pillar with
    /// the symmetry conditions at y = 0); a full span held at its centre node.
    #[default]
    Case,
    /// Unsupported (free–free). A half-span model keeps the symmetry conditions of the
    /// plane y = 0 at its root node (u_y = θ_x = θ_z = 0): its modes are the symmetric modes
    /// of the whole wing, three of them rigid (surge, heave, pitch); a full span has six.
    Free,
}

/// Which eigen-solver the modes study uses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ModeSolver {
    /// Dense up to `DENSE_LIMIT` (2 000) free degrees of freedom, block Lanczos above.
    #[default]
    Auto,
    /// The dense shift-invert solution (every mode at once; O(n³)).
    Dense,
    /// The sparse block shift-invert Lanczos (residuals converged to 1e-10, Sturm check).
    Lanczos,
}

/// Free degrees of freedom up to which `solver = "auto"` solves densely.
pub const DENSE_LIMIT: usize = 2000;

/// Settings of the modes study (`[study] kind = "modes"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModesSettings {
    /// Modes per structure, rigid-body modes included, [1, 500] (at most the structure's
    /// free degrees of freedom).
    #[serde(default = "ten")]
    pub n_modes: usize,
    /// "case" (held as in the static study) or "free" (free–free).
    #[serde(default)]
    pub support: ModeSupport,
    /// "auto" (dense up to 2 000 free degrees of freedom, Lanczos above), "dense" or
    /// "lanczos".
    #[serde(default)]
    pub solver: ModeSolver,
    /// Frames per mode of the animated series `animation/mode-SS-NN.pvd` (one period), [0, 64];
    /// 0 writes none.
    #[serde(default = "frames")]
    pub animation_frames: usize,
}

fn ten() -> usize {
    10
}
fn frames() -> usize {
    12
}

/// One mode of a structure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeRecord {
    /// Mode number, from 1.
    pub mode: usize,
    /// "rigid-body" or "elastic".
    pub kind: String,
    /// Frequency [Hz] (0 for a rigid-body mode).
    pub frequency_hz: f64,
    /// Circular frequency [rad/s].
    pub omega_rad_s: f64,
    /// The eigenvalue ω² as computed [rad²/s²] (a rigid-body mode's is round-off).
    pub eigenvalue: f64,
    /// Translation of each node [m per unit modal amplitude], mass-normalised (φᵀ M φ = 1).
    pub translation: Vec<[f64; 3]>,
    /// Rotation of each node [rad per unit modal amplitude].
    pub rotation: Vec<[f64; 3]>,
}

/// The modes of one structure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StructureModes {
    /// The surface whose structure this is.
    pub surface: String,
    /// How it was held, in words.
    pub support: String,
    /// Node positions [m].
    pub nodes: Vec<[f64; 3]>,
    /// Element end nodes.
    pub elements: Vec<[usize; 2]>,
    /// Structural mass of the model [kg] (the half span of a symmetric wing).
    pub mass_kg: f64,
    /// Centre of gravity [m].
    pub centre_of_gravity_m: [f64; 3],
    /// Inertia tensor about the centre of gravity [kg m²], rows.
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// The solver used: "dense" or "lanczos".
    pub solver: String,
    /// `None` when every mode converged; the sparse solver's status and residuals otherwise.
    pub not_converged: Option<String>,
    /// The modes, rigid-body first.
    pub modes: Vec<ModeRecord>,
}

/// `modes.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModesDescription {
    /// The case's name.
    pub case: String,
    /// The settings as run.
    pub settings: ModesSettings,
    /// One entry per flexible surface.
    pub structures: Vec<StructureModes>,
}

/// A finished modes study.
#[derive(Debug, Clone)]
pub struct ModesOutput {
    /// Everything written to `modes.json`.
    pub description: ModesDescription,
}

impl ModesSettings {
    fn check(&self, at: impl Fn(&str) -> String) -> Result<(), FlexaeroError> {
        if !(1..=500).contains(&self.n_modes) {
            return Err(FlexaeroError::OutOfRange {
                key: at("n_modes"),
                value: self.n_modes as f64,
                range: "[1, 500]".into(),
            });
        }
        if self.animation_frames > 64 {
            return Err(FlexaeroError::OutOfRange {
                key: at("animation_frames"),
                value: self.animation_frames as f64,
                range: "[0, 64]".into(),
            });
        }
        Ok(())
    }
}

/// The modes of one beam with `symmetric` telling whether it is a half-span model.
fn structure_modes<E: BeamElementKind>(
    surface: &str,
    beam: &BeamModel<E>,
    masses: &MassModel,
    symmetric: bool,
    settings: &ModesSettings,
    key: &str,
) -> Result<StructureModes, FlexaeroError> {
    let n_dof = 6 * beam.nodes.len();
    let root = beam
        .nodes
        .iter()
        .enumerate()
        .min_by(|(_, a), (_, b)| a.y.abs().total_cmp(&b.y.abs()))
        .map_or(0, |(i, _)| i);
    let (is_fixed, support): (Box<dyn Fn(usize) -> bool>, String) = match settings.support {
        ModeSupport::Case => (
            Box::new(|d| beam.support.is_fixed(d)),
            support_words(&beam.support),
        ),
        ModeSupport::Free if symmetric => (
            Box::new(move |d| d / 6 == root && matches!(d % 6, 1 | 3 | 5)),
            format!("free, symmetry conditions u_y = θ_x = θ_z = 0 at node {root} (y = 0)"),
        ),
        ModeSupport::Free => (Box::new(|_| false), "free–free".to_string()),
    };
    let map =
        DofMap::new(&beam.nodes, &beam.joints).map_err(|source| FlexaeroError::Structure {
            surface: surface.into(),
            source,
        })?;
    let n_free = (0..n_dof)
        .filter(|&d| !is_fixed(d) && !map.is_dependent(d))
        .count();
    if settings.n_modes > n_free {
        return Err(FlexaeroError::OutOfRange {
            key: key.into(),
            value: settings.n_modes as f64,
            range: format!(
                "[1, {n_free}]: surface '{surface}''s structure has {n_free} free degrees of \
                 freedom"
            ),
        });
    }
    let k = assemble_stiffness_dense(beam);
    let m = assemble_mass_dense(beam, masses);
    let structure_error = |source| FlexaeroError::Structure {
        surface: surface.into(),
        source,
    };
    let lanczos = match settings.solver {
        ModeSolver::Lanczos => true,
        ModeSolver::Dense => false,
        ModeSolver::Auto => n_free > DENSE_LIMIT,
    };
    let (modes, status) = if lanczos {
        let run = NaturalModes::sparse(beam, masses, is_fixed, settings.n_modes)
            .map_err(structure_error)?;
        let status = (!run.is_converged()).then(|| {
            format!(
                "{:?}; residuals {:?}",
                run.status,
                run.stats
                    .residuals
                    .iter()
                    .map(|r| format!("{r:.1e}"))
                    .collect::<Vec<_>>()
            )
        });
        (run.modes, status)
    } else {
        let modes =
            NaturalModes::dense_joined(&k, &m, &beam.nodes, &map, is_fixed, settings.n_modes)
                .map_err(structure_error)?;
        (modes, None)
    };
    let props = MassProperties::from_mass_matrix(&m, &beam.nodes);
    let v3 = |v: &Vec3| [v.x, v.y, v.z];
    let records = modes
        .modes
        .iter()
        .enumerate()
        .map(|(i, mode)| ModeRecord {
            mode: i + 1,
            kind: match mode.kind {
                ModeKind::RigidBody => "rigid-body",
                ModeKind::Elastic => "elastic",
            }
            .into(),
            frequency_hz: mode.frequency_hz(),
            omega_rad_s: mode.omega,
            eigenvalue: mode.eigenvalue,
            translation: mode.shape.translation.iter().map(v3).collect(),
            rotation: mode.shape.rotation.iter().map(v3).collect(),
        })
        .collect();
    let inertia = props.inertia;
    Ok(StructureModes {
        surface: surface.into(),
        support,
        nodes: beam.nodes.iter().map(v3).collect(),
        elements: beam.elements.iter().map(|e| e.nodes()).collect(),
        mass_kg: props.mass,
        centre_of_gravity_m: v3(&props.centre_of_gravity),
        inertia_kg_m2: [0, 1, 2].map(|r| [0, 1, 2].map(|c| inertia[(r, c)])),
        solver: if lanczos { "lanczos" } else { "dense" }.into(),
        not_converged: status,
        modes: records,
    })
}

impl Study for ModesStudy {
    const KIND: &'static str = "modes";
    const SUMMARY: &'static str = "natural frequencies and mode shapes of the vehicle's \
        structures (consistent mass), held as in the static study or free–free, with their \
        mass properties";
    type Settings = ModesSettings;
    type Output = ModesOutput;

    fn check(&self, case: &Case, settings: &ModesSettings) -> Result<(), FlexaeroError> {
        settings.check(|key| case.study.key(key))?;
        if !case.surface.iter().any(|s| s.structure.is_some()) && case.beam.is_empty() {
            return Err(FlexaeroError::Invalid {
                key: "surface[*].structure".into(),
                reason: "a modes study needs at least one surface with a structure".into(),
            });
        }
        Ok(())
    }

    fn run(
        &self,
        job: &StudyJob<'_>,
        settings: &ModesSettings,
    ) -> Result<ModesOutput, FlexaeroError> {
        let case = job.case;
        let vehicle = Vehicle::build(case, job.base_dir)?;
        let key = case.study.key("n_modes");
        let structures = match &vehicle.lattice.joined {
            Some(joined) => vec![structure_modes(
                VEHICLE_STRUCTURE,
                &joined.model,
                &joined.masses,
                false,
                settings,
                &key,
            )?],
            None => vehicle
                .structures
                .iter()
                .map(|st| {
                    let s = &case.surface[st.surface];
                    structure_modes(&s.name, &st.beam, &st.masses, s.symmetric, settings, &key)
                })
                .collect::<Result<Vec<_>, FlexaeroError>>()?,
        };
        Ok(ModesOutput {
            description: ModesDescription {
                case: case.case.name.clone(),
                settings: settings.clone(),
                structures,
            },
        })
    }

    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError> {
        ModesRecord::read(folder)?.report().to_html()
    }
}

/// How a beam is held, in words.
fn support_words(support: &Support) -> String {
    match *support {
        Support::Clamped { node } => format!("clamped at node {node}"),
        Support::Free => "free".into(),
        Support::SymmetricPillar { root, pillar } => format!(
            "clamped at the pillar node {pillar}, symmetry conditions at node {root} (y = 0)"
        ),
    }
}

/// The file name stem of mode `mode` of structure `s`.
fn mode_stem(s: usize, mode: usize) -> String {
    format!("mode-{s:02}-{mode:02}")
}

/// The beam of `st` as line cells at its nodes displaced by `amplitude` × the mode's
/// translation, with the shape (translation, rotation) as point data.
fn mode_grid(st: &StructureModes, mode: &ModeRecord, amplitude: f64) -> UnstructuredGrid {
    UnstructuredGrid {
        points: st
            .nodes
            .iter()
            .zip(&mode.translation)
            .map(|(x, t)| [0, 1, 2].map(|c| x[c] + amplitude * t[c]))
            .collect(),
        cells: st.elements.iter().map(|e| e.to_vec()).collect(),
        cell_type: VTK_LINE,
        point_data: vec![
            DataArray {
                name: "mode_translation".into(),
                components: 3,
                values: mode.translation.iter().flatten().copied().collect(),
            },
            DataArray {
                name: "mode_rotation".into(),
                components: 3,
                values: mode.rotation.iter().flatten().copied().collect(),
            },
        ],
        cell_data: Vec::new(),
    }
}

/// The animation amplitude of a mode: its largest translation scaled to a tenth of the
/// structure's largest extent (a rotation-only mode: a tenth of a radian).
fn animation_amplitude(st: &StructureModes, mode: &ModeRecord) -> f64 {
    let extent = (0..3)
        .map(|c| {
            let (lo, hi) = st
                .nodes
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x[c]), hi.max(x[c]))
                });
            hi - lo
        })
        .fold(0.0, f64::max);
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let t = mode.translation.iter().map(norm).fold(0.0, f64::max);
    let r = mode.rotation.iter().map(norm).fold(0.0, f64::max);
    if t > 0.0 {
        0.1 * extent / t
    } else if r > 0.0 {
        0.1 / r
    } else {
        0.0
    }
}

impl ModesOutput {
    /// `modes.csv`: one row per structure and mode.
    pub fn csv(&self) -> String {
        let mut out = String::from("surface,mode,kind,frequency_hz,omega_rad_s,eigenvalue\n");
        for st in &self.description.structures {
            for m in &st.modes {
                let _ = writeln!(
                    out,
                    "{},{},{},{:e},{:e},{:e}",
                    st.surface, m.mode, m.kind, m.frequency_hz, m.omega_rad_s, m.eigenvalue
                );
            }
        }
        out
    }
}

impl StudyOutput for ModesOutput {
    fn outcome(&self) -> Outcome {
        let failed: Vec<String> = self
            .description
            .structures
            .iter()
            .filter_map(|s| {
                s.not_converged
                    .as_ref()
                    .map(|why| format!("{}: the Lanczos solution ended {why}", s.surface))
            })
            .collect();
        if failed.is_empty() {
            Outcome::Done
        } else {
            Outcome::NotConverged {
                reason: failed.join("; "),
            }
        }
    }

    fn scalars(&self) -> Vec<Scalar> {
        let d = &self.description;
        let mut out = vec![
            Scalar::number(
                "mass_kg",
                d.structures.iter().map(|s| s.mass_kg).sum::<f64>(),
            ),
            Scalar::count("structures", d.structures.len()),
        ];
        if let Some(first) = d.structures.first() {
            out.push(Scalar::count(
                "rigid_body_modes",
                first
                    .modes
                    .iter()
                    .filter(|m| m.kind == "rigid-body")
                    .count(),
            ));
            for (k, m) in first
                .modes
                .iter()
                .filter(|m| m.kind == "elastic")
                .enumerate()
            {
                out.push(Scalar::number(format!("f{}_hz", k + 1), m.frequency_hz));
            }
        }
        out
    }

    fn files(&self) -> Result<Vec<ResultFile>, FlexaeroError> {
        let d = &self.description;
        let mut files = vec![
            ResultFile::text(MODES_CSV, self.csv()),
            ResultFile::text(
                MODES_JSON,
                serde_json::to_string_pretty(d).unwrap_or_default(),
            ),
        ];
        let mut collection = Vec::new();
        for (s, st) in d.structures.iter().enumerate() {
            for m in &st.modes {
                let stem = mode_stem(s, m.mode);
                let file = format!("{SHAPES_DIR}/{stem}.vtu");
                files.push(ResultFile::text(&file, mode_grid(st, m, 0.0).to_vtu()));
                collection.push(PvdEntry {
                    timestep: m.mode as f64,
                    part: s,
                    file,
                });
                let n = d.settings.animation_frames;
                if n > 0 {
                    let amplitude = animation_amplitude(st, m);
                    let mut frames = Vec::with_capacity(n);
                    for f in 0..n {
                        let phase = std::f64::consts::TAU * f as f64 / n as f64;
                        let name = format!("{stem}-{f:02}.vtu");
                        files.push(ResultFile::text(
                            format!("{ANIMATION_DIR}/{name}"),
                            mode_grid(st, m, amplitude * phase.sin()).to_vtu(),
                        ));
                        frames.push(PvdEntry {
                            timestep: f as f64 / n as f64,
                            part: 0,
                            file: name,
                        });
                    }
                    files.push(ResultFile::text(
                        format!("{ANIMATION_DIR}/{stem}.pvd"),
                        pvd_collection(&frames),
                    ));
                }
            }
        }
        files.push(ResultFile::text(MODES_PVD, pvd_collection(&collection)));
        Ok(files)
    }

    fn summary_text(&self) -> String {
        report::modes_text(&self.description)
    }

    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.description).unwrap_or_default()
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// The mode shapes of a structure as [`NodalDisplacements`] (for tests and post-processing).
pub fn mode_shape(mode: &ModeRecord) -> NodalDisplacements {
    let v = |a: &[f64; 3]| Vec3::new(a[0], a[1], a[2]);
    NodalDisplacements {
        translation: mode.translation.iter().map(v).collect(),
        rotation: mode.rotation.iter().map(v).collect(),
    }
}
