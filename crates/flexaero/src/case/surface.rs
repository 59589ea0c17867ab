//! Lifting surfaces (`[[surface]]`): planform, section, mesh and optional structure.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::check::{check, check_count, check_finite, check_list, closed, open, open_closed};
use super::structure::Structure;
use crate::FlexaeroError;

/// One lifting surface: planform, section, mesh and (optionally) structure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Surface name (unique within the case), e.g. "wing".
    pub name: String,
    /// Tip-to-tip span b [m], (0, 200]; also for half-span models.
    pub span_m: f64,
    /// Root chord [m], (0, 50].
    pub root_chord_m: f64,
    /// Tip-to-root chord ratio of the linear chord law [-], (0, 1.5].
    #[serde(default = "one")]
    pub taper: f64,
    /// Leading-edge sweep [deg], (-60, 60).
    #[serde(default)]
    pub sweep_deg: f64,
    /// Dihedral [deg], (-30, 30).
    #[serde(default)]
    pub dihedral_deg: f64,
    /// Twist B-spline control points [deg], root to tip, nose up positive, each in [-30, 30].
    #[serde(default = "zero_list")]
    pub twist_deg: Vec<f64>,
    /// Chord scale-factor B-spline control points on the linear chord law [-], root to tip,
    /// each in (0, 5].
    #[serde(default = "one_list")]
    pub chord_scale: Vec<f64>,
    /// Root leading-edge position [m], global frame.
    #[serde(default)]
    pub origin_m: [f64; 3],
    /// Model only the right half (y ≥ 0) and mirror it about y = 0.
    #[serde(default = "yes")]
    pub symmetric: bool,
    /// Mount the surface upside down (a race-car wing making downforce): the whole surface —
    /// section camber, twist, dihedral and its structure — is mirrored about the horizontal
    /// plane z = origin_m[2]. `twist_deg` and `dihedral_deg` then hold the values of the
    /// upright wing: a positive twist is an incidence nose DOWN in the global frame, which
    /// makes downforce (CL < 0 at zero angle of attack). Vortex lattice only.
    #[serde(default)]
    pub inverted: bool,
    /// Spanwise mesh nodes on the modelled part (the half span if symmetric), [2, 1000]. A
    /// full-span structural model needs an odd number (a node at y = 0).
    pub n_span_nodes: usize,
    /// Chordwise mesh nodes, [2, 100].
    pub n_chord_nodes: usize,
    /// Spanwise node spacing: "cosine" (clustered at the tips) or "uniform".
    #[serde(default = "cosine")]
    pub span_spacing: SpacingKind,
    /// Chordwise node spacing: "uniform" or "cosine" (clustered at leading and trailing edge).
    #[serde(default = "uniform")]
    pub chord_spacing: SpacingKind,
    /// The section: `{ naca4 = "2412" }`, `{ file = "path.dat" }` (Selig format, relative to the
    /// case file) or `{ builtin = "naca633618" }` (one of the shipped coordinate files).
    pub airfoil: AirfoilSpec,
    /// Section thickness-to-chord ratio used for the spar radius and the form factor [-],
    /// (0, 0.5]; default: the airfoil's maximum thickness.
    #[serde(default)]
    pub thickness_to_chord: Option<f64>,
    /// The structural model; absent: the surface is rigid.
    #[serde(default)]
    pub structure: Option<Structure>,
}

fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}
fn zero_list() -> Vec<f64> {
    vec![0.0]
}
fn one_list() -> Vec<f64> {
    vec![1.0]
}
fn cosine() -> SpacingKind {
    SpacingKind::Cosine
}
fn uniform() -> SpacingKind {
    SpacingKind::Uniform
}

/// Node spacing laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SpacingKind {
    /// Equal intervals.
    Uniform,
    /// Cosine (half-cosine on a half span) clustering.
    Cosine,
}

/// Where a section's coordinates come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub enum AirfoilSpec {
    /// A NACA 4-digit section, e.g. "2412".
    Naca4(String),
    /// A Selig-format coordinate file, relative to the case file's folder.
    File(PathBuf),
    /// A coordinate file shipped with flexaero: naca633618, s1223, naca0012, naca2412, naca4412.
    Builtin(String),
}

impl Surface {
    pub(super) fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        if self.name.trim().is_empty() {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.name"),
                reason: "must not be empty".into(),
            });
        }
        check(
            &format!("{at}.span_m"),
            self.span_m,
            open_closed(0.0, 200.0),
            "(0, 200] m",
        )?;
        check(
            &format!("{at}.root_chord_m"),
            self.root_chord_m,
            open_closed(0.0, 50.0),
            "(0, 50] m",
        )?;
        check(
            &format!("{at}.taper"),
            self.taper,
            open_closed(0.0, 1.5),
            "(0, 1.5]",
        )?;
        check(
            &format!("{at}.sweep_deg"),
            self.sweep_deg,
            open(-60.0, 60.0),
            "(-60, 60) deg",
        )?;
        check(
            &format!("{at}.dihedral_deg"),
            self.dihedral_deg,
            open(-30.0, 30.0),
            "(-30, 30) deg",
        )?;
        check_list(
            &format!("{at}.twist_deg"),
            &self.twist_deg,
            closed(-30.0, 30.0),
            "[-30, 30] deg",
        )?;
        check_list(
            &format!("{at}.chord_scale"),
            &self.chord_scale,
            open_closed(0.0, 5.0),
            "(0, 5]",
        )?;
        for (k, v) in self.origin_m.iter().enumerate() {
            check_finite(&format!("{at}.origin_m[{k}]"), *v)?;
        }
        check_count(&format!("{at}.n_span_nodes"), self.n_span_nodes, 2, 1000)?;
        check_count(&format!("{at}.n_chord_nodes"), self.n_chord_nodes, 2, 100)?;
        if let Some(tc) = self.thickness_to_chord {
            check(
                &format!("{at}.thickness_to_chord"),
                tc,
                open_closed(0.0, 0.5),
                "(0, 0.5]",
            )?;
        }
        if let AirfoilSpec::Builtin(name) = &self.airfoil
            && crate::airfoils::builtin(name).is_none()
        {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.airfoil.builtin"),
                reason: format!(
                    "'{name}' is not shipped; choose one of {}",
                    crate::airfoils::BUILTIN_NAMES.join(", ")
                ),
            });
        }
        if let Some(st) = &self.structure {
            if !self.symmetric && self.n_span_nodes.is_multiple_of(2) {
                return Err(FlexaeroError::Invalid {
                    key: format!("{at}.n_span_nodes"),
                    reason: format!(
                        "{} is even; a full-span structural model needs an odd number so that a \
                         node lies on y = 0 for the support",
                        self.n_span_nodes
                    ),
                });
            }
            st.validate(&format!("{at}.structure"))?;
            let semi_span = 0.5 * self.span_m;
            if st.pillar_y_m != 0.0 {
                if !self.symmetric {
                    return Err(FlexaeroError::Invalid {
                        key: format!("{at}.structure.pillar_y_m"),
                        reason: format!(
                            "{} m needs a half-span model (symmetric = true): a full-span \
                             structure is clamped at its centre node (y = 0)",
                            st.pillar_y_m
                        ),
                    });
                }
                check(
                    &format!("{at}.structure.pillar_y_m"),
                    st.pillar_y_m,
                    closed(0.0, 0.9 * semi_span),
                    &format!("[0, 0.9 x semi-span = {:.4} m]", 0.9 * semi_span),
                )?;
            }
        }
        Ok(())
    }
}
