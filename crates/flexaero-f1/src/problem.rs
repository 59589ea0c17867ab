//! The aeroelastic tailoring problem as a [`flexaero_opt::Problem`]: design variables the skin's
//! in-plane lamination parameters V1–V4, objective the induced drag coefficient at the design
//! speed, one constraint: the downforce at the cornering speed relative to the benchmark's.

use std::path::{Path, PathBuf};

use flexaero::FlexaeroError;
use flexaero::analysis::{StaticSummary, coupling_settings, run_static};
use flexaero::case::{Case, SkinLaminate, Spar};
use flexaero::vehicle::{FlightCondition, Vehicle};
use flexaero_opt::{Constraint, Evaluation, Problem, Variable};
use flexaero_struct::laminate::{in_plane_constraints, is_in_plane_feasible};

use crate::settings::TailoringSettings;

/// Case key of the skin laminate the study designs.
pub const KEY_SKIN: &str = "surface[0].structure.skin";
/// Case key of the skin's in-plane lamination parameters [V1, V2, V3, V4].
pub const KEY_LAMINATION_PARAMETERS: &str = "surface[0].structure.skin.lamination_parameters";

/// Tolerance of the feasibility screen: a design is sent to the aeroelastic model only when
/// every in-plane constraint gᵢ(V) ≤ this (round-off of the closed-form region).
pub const FEASIBILITY_TOLERANCE: f64 = 1e-12;

/// The skin laminate of the case's first surface (the one the study designs).
pub fn skin_of(case: &Case) -> Result<&SkinLaminate, FlexaeroError> {
    case.surface
        .first()
        .and_then(|s| s.structure.as_ref())
        .and_then(|st| st.composite_box())
        .map(|b| &b.skin)
        .ok_or_else(|| FlexaeroError::Invalid {
            key: KEY_SKIN.into(),
            reason: "the tailoring study needs surface[0].structure.kind = \"composite-box\" \
                     with a skin"
                .into(),
        })
}

/// A copy of the case with surface[0]'s skin replaced by `skin(old skin)` (not validated).
fn with_skin(
    base: &Case,
    skin: impl FnOnce(&SkinLaminate) -> SkinLaminate,
) -> Result<Case, FlexaeroError> {
    let new = skin(skin_of(base)?);
    let mut case = base.clone();
    if let Some(Spar::CompositeBox(b)) = case.surface[0].structure.as_mut().map(|st| &mut st.spar) {
        b.skin = new;
    }
    Ok(case)
}

/// The case with `n_plies` skin plies of the same thickness and the skin's in-plane
/// lamination parameters (a skin given by its stacking keeps the stacking's V).
pub fn with_ply_count(base: &Case, n_plies: usize) -> Result<Case, FlexaeroError> {
    let case = with_skin(base, |old| SkinLaminate {
        n_plies,
        ply_thickness_m: old.ply_thickness_m,
        lamination_parameters: Some(old.in_plane_parameters()),
        stacking_deg: None,
    })?;
    case.validate()?;
    Ok(case)
}

/// One static aeroelastic analysis of the wing with skin parameters `v` at `speed`.
pub fn analyse(
    base: &Case,
    base_dir: &Path,
    v: &[f64; 4],
    speed: f64,
) -> Result<StaticSummary, FlexaeroError> {
    analyse_skin(base, base_dir, &SkinDesign::Parameters(*v), speed)
}

/// The skin of one analysed wing: continuous lamination parameters (the optimiser's designs;
/// first-ply failure from the omni envelope, an upper bound over stackings) or a stacking
/// sequence (a realisable laminate; failure from its own plies).
#[derive(Debug, Clone, PartialEq)]
pub enum SkinDesign {
    /// In-plane lamination parameters [V1, V2, V3, V4].
    Parameters([f64; 4]),
    /// Ply angles [deg], bottom to top, in the top-view frame of `skin.stacking_deg`.
    Stacking(Vec<f64>),
}

impl SkinDesign {
    /// The in-plane lamination parameters of the skin.
    pub fn lamination_parameters(&self) -> [f64; 4] {
        match self {
            SkinDesign::Parameters(v) => *v,
            SkinDesign::Stacking(angles) => {
                SkinLaminate::from_stacking(angles, 1.0).in_plane_parameters()
            }
        }
    }

    /// The stacking, if the skin is one.
    pub fn stacking_deg(&self) -> Option<&[f64]> {
        match self {
            SkinDesign::Parameters(_) => None,
            SkinDesign::Stacking(angles) => Some(angles),
        }
    }
}

/// The case with the skin `skin` (lamination parameters, or a stacking that also sets the ply
/// count; the ply thickness is kept) and the flight speed `speed` [m/s], re-validated.
pub fn skin_case(base: &Case, skin: &SkinDesign, speed: f64) -> Result<Case, FlexaeroError> {
    let mut case = with_skin(base, |old| match skin {
        SkinDesign::Parameters(v) => SkinLaminate {
            lamination_parameters: Some(*v),
            stacking_deg: None,
            ..old.clone()
        },
        SkinDesign::Stacking(angles) => SkinLaminate::from_stacking(angles, old.ply_thickness_m),
    })?;
    case.flight.speed_m_s = speed;
    case.validate()?;
    Ok(case)
}

/// One static aeroelastic analysis of the wing with the skin `skin` at `speed`.
pub fn analyse_skin(
    base: &Case,
    base_dir: &Path,
    skin: &SkinDesign,
    speed: f64,
) -> Result<StaticSummary, FlexaeroError> {
    let case = skin_case(base, skin, speed)?;
    let vehicle = Vehicle::build(&case, base_dir)?;
    let flight = FlightCondition::from_case(&case.flight)?;
    Ok(run_static(&vehicle, &flight, coupling_settings(&case.coupling))?.summary)
}

/// Downforce of a summary [N]: −lift (the inverted wing's lift is negative in the global
/// frame, z up).
pub fn downforce(summary: &StaticSummary) -> f64 {
    -summary.lift
}

/// The largest first-ply failure index of a summary's structures (1 + `max_failure`: ≥ 1
/// fails; the composite box's Tsai–Wu index of a stacking, or the omni envelope of
/// lamination parameters).
pub fn failure_index(summary: &StaticSummary) -> f64 {
    1.0 + summary.max_failure
}

/// The speeds of the tailoring problem [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TailoringSpeeds {
    /// Where the induced drag is minimised.
    pub design_m_s: f64,
    /// Where the downforce is held within the band of the benchmark's.
    pub cornering_m_s: f64,
    /// The highest speed of the study: the wing must reach a converged, stable equilibrium
    /// there too (not analysed again when it is the design speed).
    pub top_m_s: f64,
}

impl TailoringSpeeds {
    /// The speeds of a `[tailoring]` section.
    pub fn of(settings: &TailoringSettings) -> Self {
        Self {
            design_m_s: settings.design_speed_m_s,
            cornering_m_s: settings.cornering_speed_m_s,
            top_m_s: settings.top_speed_m_s(),
        }
    }
}

/// The static analyses of one tailoring design, run in parallel: at the design and cornering
/// speeds, and at the top speed when it lies above the design speed.
#[derive(Debug, Clone)]
pub struct DesignAnalyses {
    /// At the design speed.
    pub design: StaticSummary,
    /// At the cornering speed.
    pub corner: StaticSummary,
    /// At the top speed (`None` when it is the design speed).
    pub top: Option<StaticSummary>,
}

impl DesignAnalyses {
    /// Analyses the wing with the skin `skin` at `speeds`.
    pub fn run(
        base: &Case,
        base_dir: &Path,
        skin: &SkinDesign,
        speeds: TailoringSpeeds,
    ) -> Result<Self, FlexaeroError> {
        let at = |speed: f64| analyse_skin(base, base_dir, skin, speed);
        let (design, (corner, top)) = rayon::join(
            || at(speeds.design_m_s),
            || {
                rayon::join(
                    || at(speeds.cornering_m_s),
                    || (speeds.top_m_s > speeds.design_m_s).then(|| at(speeds.top_m_s)),
                )
            },
        );
        Ok(Self {
            design: design?,
            corner: corner?,
            top: top.transpose()?,
        })
    }

    /// How many of the coupled solutions did not converge to a stable equilibrium.
    pub fn not_converged(&self) -> usize {
        [Some(&self.design), Some(&self.corner), self.top.as_ref()]
            .into_iter()
            .flatten()
            .filter(|s| !s.converged)
            .count()
    }
}

/// The functions of one tailoring design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TailoringFunctions {
    /// CDi at the design speed.
    pub cdi_design: f64,
    /// Downforce at the cornering speed / the benchmark's.
    pub cornering_downforce_ratio: f64,
    /// Coupled solutions (design, cornering and top speed) that did not converge to a stable
    /// equilibrium.
    pub not_converged: f64,
    /// First-ply failure index at the design speed.
    pub failure_index_design: f64,
    /// Magnitude of the vertical tip deflection at the design speed [m].
    pub tip_deflection_design_m: f64,
}

/// The optional limits of a tailored wing at the design speed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DesignLimits {
    /// Largest first-ply failure index [-].
    pub max_failure_index: Option<f64>,
    /// Largest magnitude of the vertical tip deflection [m].
    pub max_tip_deflection_m: Option<f64>,
}

impl DesignLimits {
    /// The limits of a `[tailoring]` section.
    pub fn of(settings: &TailoringSettings) -> Self {
        Self {
            max_failure_index: settings.max_failure_index,
            max_tip_deflection_m: settings.max_tip_deflection_m,
        }
    }

    /// The summed relative violation of a design-speed analysis (0 when every limit holds):
    /// (FI − limit) for the failure index and (|w_tip| − limit)/limit for the deflection.
    pub fn violation(&self, design: &StaticSummary) -> f64 {
        let strength = self
            .max_failure_index
            .map_or(0.0, |limit| (failure_index(design) - limit).max(0.0));
        let stiffness = self.max_tip_deflection_m.map_or(0.0, |limit| {
            ((design.tip_deflection.abs() - limit) / limit).max(0.0)
        });
        strength + stiffness
    }
}

/// min CDi(V; V_design) over V = (V1..V4) ∈ [−1, 1]⁴ subject to
/// 1 − band ≤ D(V; V_corner)/D_benchmark ≤ 1 + band (two-sided), D the downforce, and
/// n_failed(V) ≤ 0, the number of the coupled solutions at the design, cornering and top
/// speeds that did not converge to a statically stable equilibrium within the beam's
/// small-rotation range (a design past divergence anywhere in the car's speed range is not a
/// wing), optionally the first-ply failure index at the design speed
/// ≤ `max_failure_index` (omni Tsai–Wu envelope of the skins) and the tip deflection there
/// |w_tip| ≤ `max_tip_deflection_m`; the
/// lamination-parameter feasibility gᵢ(V) ≤ 0 (`in_plane_constraints`, Diaconu, Sato &
/// Sekine, AIAA J. 40(3), 2002) is left to the driver as the cheap constraint and enforced here
/// as a screen: an infeasible V is refused with an error before any aeroelastic analysis.
///
/// Each evaluation runs three static aeroelastic analyses (design, cornering and top speed;
/// two when the top speed is the design speed) in parallel ([`DesignAnalyses`]). It provides
/// no derivatives (a gradient-based driver gets an error): the coupled adjoint does not cover
/// composite-box wings yet.
#[derive(Debug, Clone)]
pub struct TailoringProblem {
    base: Case,
    base_dir: PathBuf,
    speeds: TailoringSpeeds,
    limits: DesignLimits,
    benchmark_downforce: f64,
    objective_scale: f64,
    variables: Vec<Variable>,
    constraints: Vec<Constraint>,
    /// Designs analysed by the aeroelastic model (each two or three static analyses).
    pub analysed: usize,
    /// Designs refused by the feasibility screen (never analysed).
    pub refused: usize,
}

impl TailoringProblem {
    /// The problem for the case `base` (ply count already set), the speeds, the benchmark's
    /// cornering downforce [N] and design-speed CDi (objective scale), the relative downforce
    /// band, and the optional limits at the design speed.
    pub fn new(
        base: Case,
        base_dir: &Path,
        speeds: TailoringSpeeds,
        benchmark_downforce: f64,
        benchmark_cdi: f64,
        band: f64,
        limits: DesignLimits,
    ) -> Result<Self, FlexaeroError> {
        if !(benchmark_downforce.is_finite() && benchmark_downforce > 0.0) {
            return Err(FlexaeroError::OutOfRange {
                key: "benchmark downforce at the cornering speed [N]".into(),
                value: benchmark_downforce,
                range: "> 0 (an inverted wing that makes downforce)".into(),
            });
        }
        let objective_scale = if benchmark_cdi.is_finite() && benchmark_cdi > 0.0 {
            1.0 / benchmark_cdi
        } else {
            1.0
        };
        let variables = (1..=4)
            .map(|i| Variable::new(format!("V{i}"), -1.0, 1.0))
            .collect();
        let mut constraints = vec![
            Constraint::range("cornering_downforce_ratio", 1.0 - band, 1.0 + band)
                .scaled(1.0 / band),
            Constraint::upper("coupled_solutions_not_converged", 0.0),
        ];
        if let Some(limit) = limits.max_failure_index {
            constraints.push(Constraint::upper("failure_index_design_speed", limit));
        }
        if let Some(limit) = limits.max_tip_deflection_m {
            constraints.push(
                Constraint::upper("tip_deflection_design_speed_m", limit).scaled(1.0 / limit),
            );
        }
        Ok(Self {
            base,
            base_dir: base_dir.to_path_buf(),
            speeds,
            limits,
            benchmark_downforce,
            objective_scale,
            variables,
            constraints,
            analysed: 0,
            refused: 0,
        })
    }

    /// The cheap constraints of a design: the ten in-plane feasibility functions gᵢ(V) ≤ 0.
    pub fn cheap_constraints(x: &[f64]) -> Vec<f64> {
        match <[f64; 4]>::try_from(x) {
            Ok(v) => in_plane_constraints(&v).to_vec(),
            Err(_) => vec![f64::INFINITY],
        }
    }

    /// (CDi at the design speed, downforce at the cornering speed / benchmark's, number of the
    /// coupled solutions at the design, cornering and top speeds that did not converge to a
    /// stable equilibrium within the model's range, first-ply failure index at the design
    /// speed) of a feasible design; refuses an infeasible one.
    pub fn functions(&mut self, v: &[f64; 4]) -> Result<TailoringFunctions, FlexaeroError> {
        if !v.iter().all(|x| x.is_finite()) || !is_in_plane_feasible(v, FEASIBILITY_TOLERANCE) {
            self.refused += 1;
            return Err(FlexaeroError::Invalid {
                key: KEY_LAMINATION_PARAMETERS.into(),
                reason: format!(
                    "{v:?} lies outside the feasible region of the lamination parameters \
                     (max gᵢ = {:.3e}); the screen keeps it from the aeroelastic model",
                    in_plane_constraints(v)
                        .iter()
                        .fold(f64::NEG_INFINITY, |a, &b| a.max(b))
                ),
            });
        }
        self.analysed += 1;
        let a = DesignAnalyses::run(
            &self.base,
            &self.base_dir,
            &SkinDesign::Parameters(*v),
            self.speeds,
        )?;
        Ok(TailoringFunctions {
            cdi_design: a.design.cdi,
            cornering_downforce_ratio: downforce(&a.corner) / self.benchmark_downforce,
            not_converged: a.not_converged() as f64,
            failure_index_design: failure_index(&a.design),
            tip_deflection_design_m: a.design.tip_deflection.abs(),
        })
    }
}

impl Problem for TailoringProblem {
    type Error = FlexaeroError;

    fn variables(&self) -> &[Variable] {
        &self.variables
    }

    fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    fn objective_name(&self) -> &str {
        "CDi_design_speed"
    }

    fn objective_scale(&self) -> f64 {
        self.objective_scale
    }

    fn evaluate(
        &mut self,
        x: &[f64],
        need_gradients: bool,
        out: &mut Evaluation,
    ) -> Result<(), Self::Error> {
        if need_gradients {
            // The coupled adjoint covers tube spars only; a composite box has no exact
            // derivatives yet, and finite differences are not offered in their place.
            return Err(FlexaeroError::Invalid {
                key: "tailoring driver".into(),
                reason: "the tailoring problem provides no derivatives (no adjoint for \
                         composite-box wings yet): use the surrogate driver"
                    .into(),
            });
        }
        let v = <[f64; 4]>::try_from(x).map_err(|_| FlexaeroError::Invalid {
            key: KEY_LAMINATION_PARAMETERS.into(),
            reason: format!("needs 4 values, got {}", x.len()),
        })?;
        let f = self.functions(&v)?;
        out.objective = f.cdi_design;
        out.constraints[0] = f.cornering_downforce_ratio;
        out.constraints[1] = f.not_converged;
        let optional = [
            self.limits
                .max_failure_index
                .map(|_| f.failure_index_design),
            self.limits
                .max_tip_deflection_m
                .map(|_| f.tip_deflection_design_m),
        ];
        for (slot, value) in out.constraints[2..]
            .iter_mut()
            .zip(optional.into_iter().flatten())
        {
            *slot = value;
        }
        Ok(())
    }
}
