//! The settings of the optimisation study (`[study] kind = "optimisation"`, or the older
//! `[optimisation]` table): design variables with bounds, an objective and named constraints
//! over the coupled static solution of the first flexible surface.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::FlexaeroError;

/// A gradient-based design optimisation of the case (`[study] kind = "optimisation"`). The coupled solution
/// of every design is converged to a relative residual of 1e-12 (the adjoint's gradients are
/// exact only at a converged state), within `coupling.max_iterations`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimisationSettings {
    /// Driver: "slsqp" (sequential quadratic programming) or, for many variables and
    /// constraints, "mma" / "ccsaq" (Svanberg's moving asymptotes / conservative quadratic
    /// approximations), all through NLopt.
    #[serde(default)]
    pub algorithm: AlgorithmKind,
    /// Largest number of evaluations of the coupled model [-], [1, 100000].
    #[serde(default = "max_iterations")]
    pub max_iterations: usize,
    /// Relative change of the scaled objective that stops the driver [-], [1e-14, 1e-2].
    #[serde(default = "tolerance")]
    pub tolerance: f64,
    /// The function to minimise or maximise (see `sense`).
    pub objective: FunctionKind,
    /// "minimize" (default) or "maximize".
    #[serde(default)]
    pub sense: Sense,
    /// Terms of the objective when `objective = "weighted_sum"`: Σ weight · function.
    #[serde(default)]
    pub objective_term: Vec<ObjectiveTerm>,
    /// Fixed (non-structural) weight W0 [N], [0, 1e9]: the weight is W = W0 + g · structural
    /// mass. Give this or `fixed_weight_from_baseline`.
    #[serde(default, rename = "fixed_weight_N")]
    pub fixed_weight_n: Option<f64>,
    /// Choose W0 so that the baseline design flies level (L = W at the case's α and speed);
    /// the value is stated in the results.
    #[serde(default)]
    pub fixed_weight_from_baseline: bool,
    /// Height loss for the glide range and endurance [m], (0, 1e5].
    #[serde(default = "height_loss")]
    pub height_loss_m: f64,
    /// The design variables, `[[study.design_variable]]` blocks.
    pub design_variable: Vec<DesignVariableSpec>,
    /// The constraints, `[[study.constraint]]` blocks.
    #[serde(default)]
    pub constraint: Vec<ConstraintSpec>,
}

fn max_iterations() -> usize {
    200
}
fn tolerance() -> f64 {
    1e-6
}
fn height_loss() -> f64 {
    1000.0
}

/// The gradient-based drivers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum AlgorithmKind {
    /// Sequential least-squares quadratic programming (Kraft 1988).
    #[default]
    Slsqp,
    /// Method of moving asymptotes (Svanberg 1987/2002).
    Mma,
    /// Conservative convex separable quadratic approximations (Svanberg 2002).
    Ccsaq,
}

/// Minimise or maximise.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Sense {
    /// Minimise the objective.
    #[default]
    Minimize,
    /// Maximise the objective.
    Maximize,
}

/// One term of a weighted-sum objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveTerm {
    /// The function.
    pub function: FunctionKind,
    /// Its weight [-], finite.
    pub weight: f64,
}

/// What a design variable changes (of the first surface and the flight condition); angles in
/// degrees as in the rest of the case file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VariableKind {
    /// Angle of attack `flight.alpha_deg` [deg].
    AlphaDeg,
    /// Flight speed `flight.speed_m_s` [m/s].
    SpeedMS,
    /// Taper ratio `surface[0].taper` [-].
    Taper,
    /// Span `surface[0].span_m` [m].
    SpanM,
    /// Sweep `surface[0].sweep_deg` [deg].
    SweepDeg,
    /// Dihedral `surface[0].dihedral_deg` [deg].
    DihedralDeg,
    /// Every twist control point `surface[0].twist_deg` [deg] (one variable each).
    TwistDeg,
    /// Every chord-scale control point `surface[0].chord_scale` [-].
    ChordScale,
    /// Every spar wall-thickness control point `surface[0].structure.wall_thickness_m` [m].
    WallThicknessM,
}

/// A design variable (or a family of control points) with bounds in the case's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignVariableSpec {
    /// What it changes.
    pub name: VariableKind,
    /// Lower bound (every control point of a family), finite.
    pub lower: f64,
    /// Upper bound, finite, > lower.
    pub upper: f64,
}

/// The functions an objective or a constraint can name. Forces and masses are for the full
/// vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum FunctionKind {
    /// Sink speed of the steady glide √(2W/(ρS)) C_D/C_L^1.5 [m/s].
    #[serde(rename = "sink_speed_m_s")]
    SinkSpeed,
    /// Lift coefficient C_L [-].
    #[serde(rename = "CL")]
    Cl,
    /// Drag coefficient C_D = C_Di (Trefftz) + C_Dv [-].
    #[serde(rename = "CD")]
    Cd,
    /// Induced drag coefficient (Trefftz plane) [-].
    #[serde(rename = "CDi")]
    Cdi,
    /// Lift-to-drag ratio C_L/C_D [-].
    #[serde(rename = "L_over_D")]
    LiftOverDrag,
    /// Lift over weight L/W [-] (1 in level flight).
    #[serde(rename = "lift_over_weight")]
    LiftOverWeight,
    /// Spar mass [kg].
    #[serde(rename = "structural_mass_kg")]
    StructuralMass,
    /// Glide range (C_L/C_D) Δh for the height loss Δh [m].
    #[serde(rename = "range_m")]
    Range,
    /// Endurance Δh / sink speed [s].
    #[serde(rename = "endurance_s")]
    Endurance,
    /// KS aggregate of the spar failure values [-] (≤ 0 safe).
    #[serde(rename = "failure")]
    Failure,
    /// Wall thickness minus outer radius of every element [m] (≤ 0; one constraint each).
    #[serde(rename = "thickness_minus_radius_m")]
    ThicknessMinusRadius,
    /// Vertical tip deflection [m].
    #[serde(rename = "tip_deflection_m")]
    TipDeflection,
    /// Span [m].
    #[serde(rename = "span_m")]
    Span,
    /// Reference (planform) area [m²].
    #[serde(rename = "area_m2")]
    Area,
    /// Aspect ratio b²/S [-].
    #[serde(rename = "aspect_ratio")]
    AspectRatio,
    /// Σ weight · function over `objective_term` (objective only).
    #[serde(rename = "weighted_sum")]
    WeightedSum,
}

impl FunctionKind {
    /// The name in case files and results.
    pub fn key(self) -> &'static str {
        match self {
            Self::SinkSpeed => "sink_speed_m_s",
            Self::Cl => "CL",
            Self::Cd => "CD",
            Self::Cdi => "CDi",
            Self::LiftOverDrag => "L_over_D",
            Self::LiftOverWeight => "lift_over_weight",
            Self::StructuralMass => "structural_mass_kg",
            Self::Range => "range_m",
            Self::Endurance => "endurance_s",
            Self::Failure => "failure",
            Self::ThicknessMinusRadius => "thickness_minus_radius_m",
            Self::TipDeflection => "tip_deflection_m",
            Self::Span => "span_m",
            Self::Area => "area_m2",
            Self::AspectRatio => "aspect_ratio",
            Self::WeightedSum => "weighted_sum",
        }
    }

    /// Whether the function needs the weight W (hence W0).
    pub fn needs_weight(self) -> bool {
        matches!(
            self,
            Self::SinkSpeed | Self::LiftOverWeight | Self::Endurance
        )
    }
}

/// A named constraint: `lower ≤ f ≤ upper`, or `f = equals`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// The constrained function.
    pub name: FunctionKind,
    /// Lower bound, finite.
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper bound, finite.
    #[serde(default)]
    pub upper: Option<f64>,
    /// Equality target, finite (excludes `lower`/`upper`).
    #[serde(default)]
    pub equals: Option<f64>,
    /// Scale of the constraint the driver sees [-], (0, 1e12]; default 1 (for forces and
    /// thicknesses choose one that makes the value O(1)).
    #[serde(default)]
    pub scale: Option<f64>,
}

fn invalid(key: String, reason: impl Into<String>) -> FlexaeroError {
    FlexaeroError::Invalid {
        key,
        reason: reason.into(),
    }
}

fn finite(key: String, v: f64, range: &str) -> Result<(), FlexaeroError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(FlexaeroError::OutOfRange {
            key,
            value: v,
            range: range.into(),
        })
    }
}

impl OptimisationSettings {
    /// Checks ranges and consistency (names the key, the value and the valid range).
    pub fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        if !(1..=100_000).contains(&self.max_iterations) {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{at}.max_iterations"),
                value: self.max_iterations as f64,
                range: "[1, 100000]".into(),
            });
        }
        if !(self.tolerance >= 1e-14 && self.tolerance <= 1e-2) {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{at}.tolerance"),
                value: self.tolerance,
                range: "[1e-14, 1e-2]".into(),
            });
        }
        if !(self.height_loss_m > 0.0 && self.height_loss_m <= 1e5) {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{at}.height_loss_m"),
                value: self.height_loss_m,
                range: "(0, 1e5] m".into(),
            });
        }
        if let Some(w) = self.fixed_weight_n
            && !(w.is_finite() && (0.0..=1e9).contains(&w))
        {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{at}.fixed_weight_N"),
                value: w,
                range: "[0, 1e9] N".into(),
            });
        }
        if self.fixed_weight_n.is_some() && self.fixed_weight_from_baseline {
            return Err(invalid(
                format!("{at}.fixed_weight_N"),
                "give either fixed_weight_N or fixed_weight_from_baseline = true, not both",
            ));
        }
        if self.design_variable.is_empty() {
            return Err(invalid(
                format!("{at}.design_variable"),
                "at least one [[study.design_variable]] is needed",
            ));
        }
        for (i, dv) in self.design_variable.iter().enumerate() {
            let k = format!("{at}.design_variable[{i}]");
            finite(format!("{k}.lower"), dv.lower, "finite")?;
            finite(format!("{k}.upper"), dv.upper, "finite")?;
            if dv.upper <= dv.lower {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("{k}.upper"),
                    value: dv.upper,
                    range: format!("> lower = {}", dv.lower),
                });
            }
            if self.design_variable[..i].iter().any(|o| o.name == dv.name) {
                return Err(invalid(
                    format!("{k}.name"),
                    "the same design variable is listed twice",
                ));
            }
        }
        if self.objective == FunctionKind::ThicknessMinusRadius {
            return Err(invalid(
                format!("{at}.objective"),
                "thickness_minus_radius_m is one value per element: a constraint, not an objective",
            ));
        }
        if self.objective == FunctionKind::WeightedSum {
            if self.objective_term.is_empty() {
                return Err(invalid(
                    format!("{at}.objective_term"),
                    "objective = \"weighted_sum\" needs [[study.objective_term]] blocks",
                ));
            }
            for (i, t) in self.objective_term.iter().enumerate() {
                finite(
                    format!("{at}.objective_term[{i}].weight"),
                    t.weight,
                    "finite",
                )?;
                if matches!(
                    t.function,
                    FunctionKind::WeightedSum | FunctionKind::ThicknessMinusRadius
                ) {
                    return Err(invalid(
                        format!("{at}.objective_term[{i}].function"),
                        "a term must be a scalar function",
                    ));
                }
            }
        }
        for (i, c) in self.constraint.iter().enumerate() {
            let k = format!("{at}.constraint[{i}]");
            if c.name == FunctionKind::WeightedSum {
                return Err(invalid(
                    format!("{k}.name"),
                    "weighted_sum is an objective only",
                ));
            }
            match (c.equals, c.lower, c.upper) {
                (Some(e), None, None) => finite(format!("{k}.equals"), e, "finite")?,
                (Some(_), _, _) => {
                    return Err(invalid(
                        format!("{k}.equals"),
                        "an equality takes no lower/upper bound",
                    ));
                }
                (None, None, None) => {
                    return Err(invalid(k, "give lower, upper or equals"));
                }
                (None, lo, hi) => {
                    if let Some(l) = lo {
                        finite(format!("{k}.lower"), l, "finite")?;
                    }
                    if let Some(u) = hi {
                        finite(format!("{k}.upper"), u, "finite")?;
                    }
                    if let (Some(l), Some(u)) = (lo, hi)
                        && u < l
                    {
                        return Err(FlexaeroError::OutOfRange {
                            key: format!("{k}.upper"),
                            value: u,
                            range: format!(">= lower = {l}"),
                        });
                    }
                }
            }
            if let Some(s) = c.scale
                && !(s > 0.0 && s <= 1e12)
            {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("{k}.scale"),
                    value: s,
                    range: "(0, 1e12]".into(),
                });
            }
        }
        let needs_weight = self.objective.needs_weight()
            || self
                .objective_term
                .iter()
                .any(|t| t.function.needs_weight())
            || self.constraint.iter().any(|c| c.name.needs_weight());
        if needs_weight && self.fixed_weight_n.is_none() && !self.fixed_weight_from_baseline {
            return Err(invalid(
                format!("{at}.fixed_weight_N"),
                "the objective or a constraint uses the weight: give fixed_weight_N or \
                 fixed_weight_from_baseline = true",
            ));
        }
        Ok(())
    }
}
