//! The aerostructural design problem of a case: design variables applied to the vehicle in
//! place, the production static analysis of each design and its coupled adjoint, and every
//! objective and constraint with its exact gradient (flexaero-opt's [`Problem`]).
//!
//! **One path.** The vehicle is built once ([`Vehicle::build`]: the case validated once, the
//! airfoil read once). A design changes the surface's planform definition, the flight
//! condition and the spar's wall thicknesses, and [`Vehicle::update_surface`] rebuilds what
//! they touch (geometry, lattice mesh, tube beam, rigid link, reference area). Each design is
//! analysed by the production [`StaticAnalysis`] — the vortex lattice, rigid link and beam
//! solver of `flexaero run` — and its values are the production summary's (lift, Trefftz
//! induced drag, strip viscous drag, spar mass, KS failure, tip deflection). The adjoint
//! ([`flexaero_couple::adjoint`]) linearises that same converged state, so the gradients are
//! those of the functions reported.
//!
//! **Outcomes.** A design whose coupled solution does not converge, or whose adjoint does not,
//! stops the driver; the study reports it as a not-converged outcome with the design, the
//! status and the residual history ([`DesignStop`]), not as an error. A trial design whose
//! converged equilibrium exceeds the linear model's rotation limit is evaluated (the driver's
//! trial points are not results); an optimum beyond it is a not-converged outcome.

use std::f64::consts::PI;
use std::path::Path;

use flexaero_core::Vec3;
use flexaero_core::bspline::BSpline;
use flexaero_couple::adjoint::{
    AdjointFunction, AdjointStats, CoupledResidual, DesignInputs, TotalDerivatives,
};
use flexaero_couple::{CouplingSettings, CouplingStatus, DivergenceReason};
use flexaero_geom::{LiftingSurface, MeshSensitivities, SurfaceDefinition};
use flexaero_opt::{Constraint, Evaluation, Problem, Variable};
use rayon::prelude::*;

use super::quantity::Quantity;
use super::settings::{FunctionKind, OptimisationSettings, Sense, VariableKind};
use crate::FlexaeroError;
use crate::analysis::{StaticAnalysis, StaticResult, coupling_settings};
use crate::case::{AeroKind, Case, Spar, StructureKind, TransferSpec};
use crate::vehicle::{BSPLINE_DEGREE, FlightCondition, Vehicle};
use flexaero_core::constants::STANDARD_GRAVITY as GRAVITY;

/// Relative tolerance every design's coupled solution is converged to, whatever the case's
/// `[coupling] tolerance` (which applies to analyses): the adjoint linearises the converged
/// state, so the gradients are those of the values reported only as far as the state is
/// converged.
pub const DESIGN_TOLERANCE: f64 = 1e-12;

/// One optimiser variable: a member of a design-variable family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DesignSlot {
    /// The family.
    pub kind: VariableKind,
    /// Index within the family (control point), 0 for scalars.
    pub index: usize,
}

/// One constraint row: a function and, for per-element functions, the element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct ConstraintRow {
    function: FunctionKind,
    element: Option<usize>,
}

/// Every function at one design, with gradients when they were asked for.
#[derive(Debug, Clone)]
pub struct DesignFunctions {
    /// Scalar functions by kind (not `ThicknessMinusRadius`, not `WeightedSum`).
    pub scalars: Vec<(FunctionKind, Quantity)>,
    /// Wall thickness minus outer radius of each element [m].
    pub thickness_minus_radius: Vec<Quantity>,
    /// Fixed weight W0 [N].
    pub fixed_weight: f64,
    /// Iterations of the coupled solution.
    pub coupling_iterations: usize,
    /// Lift [N].
    pub lift_n: f64,
    /// Spar mass [kg].
    pub mass_kg: f64,
    /// Work of this evaluation: the primal passes, the linearisation and every adjoint.
    pub work: AdjointStats,
    /// Set when the design's equilibrium lies beyond the linear model's rotation limit
    /// ([`flexaero_couple::static_aeroelastic::MAX_ROTATION`]): the values are the model's,
    /// but no analysis would accept the design as a result.
    pub outside_model: Option<String>,
}

impl DesignFunctions {
    /// The quantity of a scalar function.
    pub fn get(&self, f: FunctionKind) -> Option<&Quantity> {
        self.scalars.iter().find(|(k, _)| *k == f).map(|(_, q)| q)
    }
}

/// Why the driver was stopped at a design: its coupled solution or its adjoint did not
/// converge.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignStop {
    /// The design (physical variables).
    pub x: Vec<f64>,
    /// What did not converge and how it ended, in words.
    pub reason: String,
    /// Relative residual at each iteration of the solve that did not converge.
    pub residual_history: Vec<f64>,
}

/// The aerostructural optimisation problem of a case with an `[optimisation]` section.
#[derive(Debug, Clone)]
pub struct AerostructuralProblem {
    case: Case,
    spec: OptimisationSettings,
    slots: Vec<DesignSlot>,
    variables: Vec<Variable>,
    constraints: Vec<Constraint>,
    rows: Vec<ConstraintRow>,
    fixed_weight: f64,
    objective_scale: f64,
    model: DesignModel,
    /// Functions at the last evaluated design.
    pub last: Option<DesignFunctions>,
    /// Set when a design stopped the driver (its evaluation returned an error naming it).
    pub stopped: Option<DesignStop>,
    /// Compute the gradient of every function, not only of those the objective and the
    /// constraints use (one adjoint each; for verification and reports). Default false.
    pub gradients_of_all: bool,
    /// Start each design's coupled solution from the last converged design's displacements
    /// (the same equilibrium to [`DESIGN_TOLERANCE`], in fewer passes). Default true; false
    /// starts every design from the undeformed shape (so that an evaluation's cost does not
    /// depend on the one before, as in the benchmarks).
    pub warm_start: bool,
}

/// The model of the problem, built once from the case and updated in place per design.
#[derive(Debug, Clone)]
struct DesignModel {
    /// The vehicle at the last evaluated design.
    vehicle: Vehicle,
    /// The baseline planform (its airfoil read once).
    definition: SurfaceDefinition,
    /// The baseline flight condition.
    flight: FlightCondition,
    /// The coupled residual of surface 0 on its tube (its beam template refreshed per design).
    residual: CoupledResidual,
    /// The production solver's settings, at [`DESIGN_TOLERANCE`].
    settings: CouplingSettings,
    /// The wall-thickness B-spline.
    thickness_spline: BSpline,
    /// The beam displacements of the last converged design, where the next design's coupled
    /// solution starts.
    warm: Option<Vec<flexaero_struct::NodalDisplacements>>,
}

/// The planform of an optimised surface: its mesh sensitivities and design updates are
/// those of [`SurfaceDefinition`]; a sectioned surface is refused naming its key.
fn planform_of(surface: &LiftingSurface) -> Result<&SurfaceDefinition, FlexaeroError> {
    surface.definition.planform().ok_or_else(|| {
        unsupported(
            "surface[0].section",
            "optimisation needs a planform surface (span_m, root_chord_m, ...): its design \
             variables and mesh sensitivities are the planform's, and a surface given by \
             [[surface.section]] has none",
        )
    })
}

fn unsupported(key: &str, reason: &str) -> FlexaeroError {
    FlexaeroError::Invalid {
        key: key.into(),
        reason: reason.into(),
    }
}

fn family_len(case: &Case, kind: VariableKind) -> usize {
    let s = &case.surface[0];
    match kind {
        VariableKind::TwistDeg => s.twist_deg().len(),
        VariableKind::ChordScale => s.chord_scale().len(),
        VariableKind::WallThicknessM => s
            .structure
            .as_ref()
            .and_then(|st| st.tube())
            .map_or(0, |t| t.wall_thickness_m.len()),
        _ => 1,
    }
}

fn slot_name(slot: DesignSlot, n: usize) -> String {
    let base = match slot.kind {
        VariableKind::AlphaDeg => "alpha_deg",
        VariableKind::SpeedMS => "speed_m_s",
        VariableKind::Taper => "taper",
        VariableKind::SpanM => "span_m",
        VariableKind::SweepDeg => "sweep_deg",
        VariableKind::DihedralDeg => "dihedral_deg",
        VariableKind::TwistDeg => "twist_deg",
        VariableKind::ChordScale => "chord_scale",
        VariableKind::WallThicknessM => "wall_thickness_m",
    };
    if n > 1
        || matches!(
            slot.kind,
            VariableKind::TwistDeg | VariableKind::ChordScale | VariableKind::WallThicknessM
        )
    {
        format!("{base}[{}]", slot.index)
    } else {
        base.to_string()
    }
}

/// The value of one design slot in a case.
pub fn slot_value(case: &Case, slot: DesignSlot) -> f64 {
    let s = &case.surface[0];
    match slot.kind {
        VariableKind::AlphaDeg => case.flight.alpha_deg,
        VariableKind::SpeedMS => case.flight.speed_m_s,
        VariableKind::Taper => s.taper(),
        VariableKind::SpanM => s.span_m.unwrap_or(f64::NAN),
        VariableKind::SweepDeg => s.sweep_deg(),
        VariableKind::DihedralDeg => s.dihedral_deg(),
        VariableKind::TwistDeg => s.twist_deg()[slot.index],
        VariableKind::ChordScale => s.chord_scale()[slot.index],
        VariableKind::WallThicknessM => s
            .structure
            .as_ref()
            .and_then(|st| st.tube())
            .map_or(f64::NAN, |t| t.wall_thickness_m[slot.index]),
    }
}

fn set_slot(case: &mut Case, slot: DesignSlot, v: f64) {
    let s = &mut case.surface[0];
    match slot.kind {
        VariableKind::AlphaDeg => case.flight.alpha_deg = v,
        VariableKind::SpeedMS => case.flight.speed_m_s = v,
        VariableKind::Taper => s.taper = Some(v),
        VariableKind::SpanM => s.span_m = Some(v),
        VariableKind::SweepDeg => s.sweep_deg = Some(v),
        VariableKind::DihedralDeg => s.dihedral_deg = Some(v),
        VariableKind::TwistDeg => {
            let mut t = s.twist_deg().to_vec();
            t[slot.index] = v;
            s.twist_deg = Some(t);
        }
        VariableKind::ChordScale => {
            let mut c = s.chord_scale().to_vec();
            c[slot.index] = v;
            s.chord_scale = Some(c);
        }
        VariableKind::WallThicknessM => {
            if let Some(Spar::Tube(t)) = s.structure.as_mut().map(|st| &mut st.spar) {
                t.wall_thickness_m[slot.index] = v;
            }
        }
    }
}

impl AerostructuralProblem {
    /// The problem of `case` (which must have an `[optimisation]` section); relative airfoil
    /// files resolve against `base_dir`. Analyses the baseline once (for W0 from the baseline
    /// and the objective scale). Errors: a case the adjoint does not cover (one vortex-lattice
    /// surface with a rigid-linked tube spar), bad bounds, a baseline outside them.
    pub fn new(
        case: &Case,
        spec: &OptimisationSettings,
        base_dir: &Path,
    ) -> Result<Self, FlexaeroError> {
        let spec = spec.clone();
        let slots = design_slots(case, &spec)?;
        let variables = slots
            .iter()
            .map(|slot| {
                let dv = spec
                    .design_variable
                    .iter()
                    .find(|d| d.name == slot.kind)
                    .expect("every slot comes from a design variable");
                Variable::new(
                    slot_name(*slot, family_len(case, slot.kind)),
                    dv.lower,
                    dv.upper,
                )
                .scaled(1.0 / (dv.upper - dv.lower), dv.lower)
            })
            .collect();
        // One beam element between consecutive mesh columns (half or full span alike).
        let n_elements = case.surface[0].n_span_nodes.saturating_sub(1);
        let mut constraints = Vec::new();
        let mut rows = Vec::new();
        for c in &spec.constraint {
            let default_scale = match c.name {
                FunctionKind::ThicknessMinusRadius => 100.0,
                _ => 1.0,
            };
            let scale = c.scale.unwrap_or(default_scale);
            let make = |name: String| {
                match (c.equals, c.lower, c.upper) {
                    (Some(e), _, _) => Constraint::equal(name, e),
                    (None, Some(l), Some(u)) => Constraint::range(name, l, u),
                    (None, Some(l), None) => Constraint::lower(name, l),
                    (None, None, Some(u)) => Constraint::upper(name, u),
                    // Rejected by `OptimisationSettings::validate`.
                    (None, None, None) => Constraint::upper(name, f64::INFINITY),
                }
                .scaled(scale)
            };
            if c.name == FunctionKind::ThicknessMinusRadius {
                for e in 0..n_elements {
                    constraints.push(make(format!("{}[{e}]", c.name.key())));
                    rows.push(ConstraintRow {
                        function: c.name,
                        element: Some(e),
                    });
                }
            } else {
                constraints.push(make(c.name.key().to_string()));
                rows.push(ConstraintRow {
                    function: c.name,
                    element: None,
                });
            }
        }
        let model = DesignModel::new(case, base_dir)?;
        let mut problem = Self {
            case: case.clone(),
            spec,
            slots,
            variables,
            constraints,
            rows,
            fixed_weight: 0.0,
            objective_scale: 1.0,
            model,
            last: None,
            stopped: None,
            gradients_of_all: false,
            warm_start: true,
        };
        problem.fixed_weight = problem.spec.fixed_weight_n.unwrap_or(0.0);
        let x0 = problem.baseline();
        let mut base = problem.functions(&x0, false)?;
        if problem.spec.fixed_weight_from_baseline {
            problem.fixed_weight = base.lift_n - GRAVITY * base.mass_kg;
            if problem.fixed_weight < 0.0 {
                return Err(FlexaeroError::OutOfRange {
                    key: "optimisation.fixed_weight_from_baseline".into(),
                    value: problem.fixed_weight,
                    range: "W0 = L − g m ≥ 0: the baseline lifts less than its spar weighs".into(),
                });
            }
            // The weight-dependent functions change with W0.
            base = problem.functions(&x0, false)?;
        }
        let objective = problem.objective(&base);
        if !objective.value.is_finite() {
            return Err(FlexaeroError::Invalid {
                key: format!(
                    "optimisation.objective = \"{}\"",
                    problem.spec.objective.key()
                ),
                reason: format!("is {} at the baseline design", objective.value),
            });
        }
        problem.objective_scale = 1.0 / objective.value.abs().max(1e-12);
        Ok(problem)
    }

    /// The design-variable slots, in optimiser order.
    pub fn slots(&self) -> &[DesignSlot] {
        &self.slots
    }

    /// The optimisation settings.
    pub fn spec(&self) -> &OptimisationSettings {
        &self.spec
    }

    /// The fixed weight W0 [N] in use.
    pub fn fixed_weight(&self) -> f64 {
        self.fixed_weight
    }

    /// The baseline design (the case's own values).
    pub fn baseline(&self) -> Vec<f64> {
        self.slots
            .iter()
            .map(|s| slot_value(&self.case, *s))
            .collect()
    }

    /// The case with the design `x` applied (validated).
    pub fn case_at(&self, x: &[f64]) -> Result<Case, FlexaeroError> {
        let mut case = self.case.clone();
        for (slot, v) in self.slots.iter().zip(x) {
            set_slot(&mut case, *slot, *v);
        }
        case.validate()?;
        Ok(case)
    }

    /// The objective as the driver sees it (sign for maximisation applied).
    fn objective(&self, f: &DesignFunctions) -> Quantity {
        let n = self.slots.len();
        let q = match self.spec.objective {
            FunctionKind::WeightedSum => {
                let mut sum = Quantity::constant(0.0, n);
                for t in &self.spec.objective_term {
                    if let Some(v) = f.get(t.function) {
                        sum = &sum + &v.scale(t.weight);
                    }
                }
                sum
            }
            k => f
                .get(k)
                .cloned()
                .unwrap_or_else(|| Quantity::constant(f64::NAN, n)),
        };
        match self.spec.sense {
            Sense::Minimize => q,
            Sense::Maximize => -&q,
        }
    }

    /// Every function at the design `x`, with gradients when `need_gradients`: the vehicle
    /// updated in place, the production analysis, the adjoint of its converged state. A
    /// design whose coupled solution or adjoint does not converge is an error naming it, and
    /// sets [`Self::stopped`].
    pub fn functions(
        &mut self,
        x: &[f64],
        need_gradients: bool,
    ) -> Result<DesignFunctions, FlexaeroError> {
        let case = self.case_at_unchecked(x);
        // A trial design that the model cannot represent (e.g. a wall thicker than the tube's
        // radius once the taper has shrunk the chord) stops the driver as an outcome, like a
        // design whose coupled solution does not converge: the bounds are checked family by
        // family, not in every combination.
        let flight = match self.model.apply(&case, &self.slots, x) {
            Ok(flight) => flight,
            Err(e) => {
                return Err(self.stop(
                    x,
                    format!("the design is outside the model: {e}"),
                    Vec::new(),
                ));
            }
        };
        let initial = self.model.warm.as_deref().filter(|_| self.warm_start);
        let result = StaticAnalysis::new(&self.model.vehicle, self.model.settings)?.solve_from(
            &self.model.vehicle,
            &flight,
            initial,
        )?;
        // A trial design past the linear model's rotation limit is still a converged solution
        // of the model (the driver's trial points are not results); only the optimum is judged
        // against the limit (`DesignFunctions::outside_model`).
        let outside_model = match result.solution.status() {
            CouplingStatus::Diverged {
                reason: DivergenceReason::RotationLimit { .. },
                ..
            } => Some(result.solution.status().describe()),
            _ => None,
        };
        if !result.summary.converged && outside_model.is_none() {
            return Err(self.stop(
                x,
                format!(
                    "the coupled solution at this design ended {} after {} passes",
                    result.solution.status().describe(),
                    result.summary.coupling_iterations
                ),
                result.summary.residual_history.clone(),
            ));
        }
        if result.summary.converged {
            self.model.warm = Some(result.solution.displacements().to_vec());
        }
        match evaluate_design(self, &case, &flight, &result, need_gradients)? {
            Ok(functions) => Ok(DesignFunctions {
                outside_model,
                ..functions
            }),
            Err((reason, history)) => Err(self.stop(x, reason, history)),
        }
    }

    /// Records why the design `x` stops the driver and returns the error that stops it.
    fn stop(&mut self, x: &[f64], reason: String, residual_history: Vec<f64>) -> FlexaeroError {
        let history = if residual_history.is_empty() {
            String::new()
        } else {
            format!(
                " (last relative residuals, newest first: {})",
                residual_history
                    .iter()
                    .rev()
                    .take(5)
                    .map(|r| format!("{r:.2e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let error = FlexaeroError::Invalid {
            key: "optimisation design".into(),
            reason: format!("{reason}{history}"),
        };
        self.stopped = Some(DesignStop {
            x: x.to_vec(),
            reason,
            residual_history,
        });
        error
    }

    /// The case with the design `x` applied, not validated (the slots' bounds were checked
    /// against the case once, [`design_slots`]).
    fn case_at_unchecked(&self, x: &[f64]) -> Case {
        let mut case = self.case.clone();
        for (slot, v) in self.slots.iter().zip(x) {
            set_slot(&mut case, *slot, *v);
        }
        case
    }
}

impl DesignModel {
    /// The vehicle, planform, flight condition and coupled residual of the baseline case.
    fn new(case: &Case, base_dir: &Path) -> Result<Self, FlexaeroError> {
        let vehicle = Vehicle::build(case, base_dir)?;
        let flight = FlightCondition::from_case(&case.flight)?;
        let surface = &vehicle.surfaces[0];
        let structure = &vehicle.structures[0];
        let st = case.surface[0]
            .structure
            .as_ref()
            .ok_or_else(|| unsupported("surface[0].structure", "missing"))?;
        let tube_spec = st.tube().ok_or_else(|| {
            unsupported(
                "surface[0].structure.kind",
                "optimisation supports the tube spar only",
            )
        })?;
        let beam = structure.tube().cloned().ok_or_else(|| {
            unsupported(
                "surface[0].structure.kind",
                "optimisation supports the tube spar only",
            )
        })?;
        let gravity = if st.include_weight {
            flight.gravity()
        } else {
            Vec3::zeros()
        };
        let tip = tip_node(&beam.nodes);
        let mut residual = CoupledResidual::new(
            &surface.mesh,
            beam,
            tube_spec.spar_chord_fraction,
            flight.atmosphere.density,
            gravity,
            tip,
        )?;
        residual.max_iterations = case.coupling.max_iterations;
        residual.tolerance = DESIGN_TOLERANCE;
        residual.speed_of_sound = Some(flight.atmosphere.speed_of_sound);
        residual.rho_ks = structure.rho_ks;
        if let Some(model) = vehicle.viscous_drag_model(0)? {
            residual.viscous = Some((model, flight.atmosphere.dynamic_viscosity));
        }
        let thickness_spline = BSpline::new(tube_spec.wall_thickness_m.len(), BSPLINE_DEGREE)
            .map_err(|e| FlexaeroError::Invalid {
                key: "surface[0].structure.wall_thickness_m".into(),
                reason: e.to_string(),
            })?;
        Ok(Self {
            definition: planform_of(surface)?.clone(),
            flight,
            residual,
            settings: CouplingSettings {
                tolerance: DESIGN_TOLERANCE,
                ..coupling_settings(&case.coupling)
            },
            thickness_spline,
            vehicle,
            warm: None,
        })
    }

    /// Applies the design `x` (already applied to `case`) to the vehicle in place; the
    /// flight condition at the design.
    fn apply(
        &mut self,
        case: &Case,
        slots: &[DesignSlot],
        x: &[f64],
    ) -> Result<FlightCondition, FlexaeroError> {
        let deg = PI / 180.0;
        let mut d = self.definition.clone();
        let mut flight = self.flight.clone();
        for (slot, v) in slots.iter().zip(x) {
            match slot.kind {
                VariableKind::AlphaDeg => flight = flight.at_alpha(v * deg)?,
                VariableKind::SpeedMS => flight = flight.at_speed(*v)?,
                VariableKind::Taper => d.taper = *v,
                VariableKind::SpanM => d.span = *v,
                VariableKind::SweepDeg => d.sweep = v * deg,
                VariableKind::DihedralDeg => d.dihedral = v * deg,
                VariableKind::TwistDeg => d.twist_control[slot.index] = v * deg,
                VariableKind::ChordScale => d.chord_control[slot.index] = *v,
                // In `case` (the structure's wall thicknesses).
                VariableKind::WallThicknessM => {}
            }
        }
        self.vehicle
            .update_surface(0, d, &case.surface[0], &case.reference)?;
        let tube = self.vehicle.structures[0].tube().cloned().ok_or_else(|| {
            unsupported(
                "surface[0].structure.kind",
                "optimisation supports the tube spar only",
            )
        })?;
        self.residual.beam = tube;
        Ok(flight)
    }
}

/// The optimiser's variables of `case`'s `[optimisation]` section, after checking that the
/// adjoint covers the case (one vortex-lattice surface with a rigid-linked tube spar), that
/// every family exists on the surface, that the baseline lies within the bounds, and that
/// every family at its lower and at its upper bound is a valid case — so that a bad bound is
/// one message naming it (also from `flexaero check`) rather than a failed evaluation later.
pub(crate) fn design_slots(
    case: &Case,
    spec: &OptimisationSettings,
) -> Result<Vec<DesignSlot>, FlexaeroError> {
    if case.aero.kind != AeroKind::Vlm {
        return Err(unsupported(
            "aero.kind",
            "optimisation uses the vortex-lattice adjoint: set aero.kind = \"vlm\"",
        ));
    }
    if case.surface.len() != 1 {
        return Err(unsupported(
            "surface",
            "optimisation supports one lifting surface (with its spar) for now",
        ));
    }
    if case.is_joined() {
        return Err(unsupported(
            "joint",
            "optimisation supports a surface whose structure stands alone; the adjoint of a \
             joined vehicle structure ([[beam]], [[joint]]) is not built yet",
        ));
    }
    if case.surface[0].is_sectioned() {
        return Err(unsupported(
            "surface[0].section",
            "optimisation needs a planform surface (span_m, root_chord_m, ...): its design \
             variables and mesh sensitivities are the planform's, and a surface given by \
             [[surface.section]] has none",
        ));
    }
    let st = case.surface[0].structure.as_ref().ok_or_else(|| {
        unsupported(
            "surface[0].structure",
            "optimisation needs the surface's spar ([surface.structure])",
        )
    })?;
    if st.kind() != StructureKind::Tube || st.transfer != TransferSpec::RigidLink {
        return Err(unsupported(
            "surface[0].structure",
            "optimisation supports kind = \"tube\" with transfer = \"rigid-link\"",
        ));
    }
    if !st.point_mass.is_empty() || st.nonstructural_mass_kg_m != 0.0 {
        return Err(unsupported(
            "surface[0].structure.point_mass / nonstructural_mass_kg_m",
            "the optimisation's adjoint does not include the weight of point masses or \
             non-structural mass yet: remove them from an optimisation case",
        ));
    }
    let mut slots = Vec::new();
    for (i, dv) in spec.design_variable.iter().enumerate() {
        let n = family_len(case, dv.name);
        if n == 0 {
            return Err(unsupported(
                &case.study.key(&format!("design_variable[{i}].name")),
                "the surface has no control points of this kind (give the list in the \
                 surface, e.g. chord_scale = [1, 1, 1])",
            ));
        }
        for index in 0..n {
            let slot = DesignSlot {
                kind: dv.name,
                index,
            };
            let value = slot_value(case, slot);
            if !(value >= dv.lower && value <= dv.upper) {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("baseline {}", slot_name(slot, n)),
                    value,
                    range: format!(
                        "[{}, {}] ({} bounds)",
                        dv.lower,
                        dv.upper,
                        case.study.key(&format!("design_variable[{i}]"))
                    ),
                });
            }
            slots.push(slot);
        }
    }
    // Every family at its lower and at its upper bound must be a valid case, so that a bound
    // outside the model's range is one message now rather than a failed evaluation later.
    for (i, dv) in spec.design_variable.iter().enumerate() {
        for (which, value) in [("lower", dv.lower), ("upper", dv.upper)] {
            let mut probe = case.clone();
            for slot in slots.iter().filter(|s| s.kind == dv.name) {
                set_slot(&mut probe, *slot, value);
            }
            probe.validate().map_err(|e| FlexaeroError::Invalid {
                key: case.study.key(&format!("design_variable[{i}].{which}")),
                reason: format!("{value} makes the case invalid: {e}"),
            })?;
        }
    }
    Ok(slots)
}

/// The adjoint's base functions a function needs.
fn bases(f: FunctionKind) -> &'static [AdjointFunction] {
    use AdjointFunction as A;
    match f {
        FunctionKind::Cl | FunctionKind::LiftOverWeight => &[A::Lift, A::Mass],
        FunctionKind::Cd => &[A::InducedDrag, A::ViscousDrag],
        FunctionKind::Cdi => &[A::InducedDrag],
        FunctionKind::LiftOverDrag | FunctionKind::Range => {
            &[A::Lift, A::InducedDrag, A::ViscousDrag]
        }
        FunctionKind::SinkSpeed | FunctionKind::Endurance => {
            &[A::Lift, A::InducedDrag, A::ViscousDrag, A::Mass]
        }
        FunctionKind::StructuralMass => &[A::Mass],
        FunctionKind::Failure => &[A::Failure],
        FunctionKind::TipDeflection => &[A::TipDeflection],
        FunctionKind::ThicknessMinusRadius
        | FunctionKind::Span
        | FunctionKind::Area
        | FunctionKind::AspectRatio
        | FunctionKind::WeightedSum => &[],
    }
}

/// The tip node: the beam node farthest from the plane of symmetry.
fn tip_node(nodes: &[Vec3]) -> usize {
    (0..nodes.len())
        .max_by(|&a, &b| nodes[a].y.abs().total_cmp(&nodes[b].y.abs()))
        .unwrap_or(0)
}

/// ∂S/∂p of the planform area for the parameters S is affine in (taper, span, chord-scale
/// control points): S(p + 1) − S(p), exact up to round-off.
fn area_derivative(definition: &SurfaceDefinition, slot: DesignSlot) -> f64 {
    let s0 = definition.planform_area();
    let mut d = definition.clone();
    match slot.kind {
        VariableKind::Taper => d.taper += 1.0,
        VariableKind::SpanM => d.span += 1.0,
        VariableKind::ChordScale => d.chord_control[slot.index] += 1.0,
        _ => return 0.0,
    }
    d.planform_area() - s0
}

struct Chain<'a> {
    slots: &'a [DesignSlot],
    sensitivities: Option<MeshSensitivities>,
    /// B-spline weights of each thickness control point at each element midpoint.
    thickness_basis: Vec<Vec<f64>>,
}

impl Chain<'_> {
    /// dF/dx for every slot from the total derivatives w.r.t. (α, U, t, X₀).
    fn gradient(&self, d: &TotalDerivatives) -> Vec<f64> {
        let deg = PI / 180.0;
        self.slots
            .iter()
            .map(|slot| {
                let mesh = |pick: &dyn Fn(&MeshSensitivities) -> &[Vec3]| {
                    self.sensitivities
                        .as_ref()
                        .map_or(0.0, |s| d.chain_vertices(pick(s)))
                };
                match slot.kind {
                    VariableKind::AlphaDeg => d.alpha * deg,
                    VariableKind::SpeedMS => d.speed,
                    VariableKind::Taper => mesh(&|s| &s.taper),
                    VariableKind::SpanM => mesh(&|s| &s.span),
                    VariableKind::SweepDeg => mesh(&|s| &s.sweep) * deg,
                    VariableKind::DihedralDeg => mesh(&|s| &s.dihedral) * deg,
                    VariableKind::TwistDeg => mesh(&|s| &s.twist_control[slot.index]) * deg,
                    VariableKind::ChordScale => mesh(&|s| &s.chord_control[slot.index]),
                    VariableKind::WallThicknessM => d
                        .thickness
                        .iter()
                        .zip(&self.thickness_basis)
                        .map(|(g, b)| g * b[slot.index])
                        .sum(),
                }
            })
            .collect()
    }
}

/// What stops an evaluation without an error of the model: the reason and residual history
/// of an adjoint that did not converge.
type NotConverged = (String, Vec<f64>);

/// Every function of `problem` at the design whose case, flight and production analysis are
/// given (the problem's vehicle is at that design); an adjoint that does not converge is
/// the inner `Err`.
fn evaluate_design(
    problem: &AerostructuralProblem,
    case: &Case,
    flight: &FlightCondition,
    result: &StaticResult,
    need_gradients: bool,
) -> Result<Result<DesignFunctions, NotConverged>, FlexaeroError> {
    let n = problem.slots.len();
    let model = &problem.model;
    let vehicle = &model.vehicle;
    let surface = &vehicle.surfaces[0];
    let residual = &model.residual;
    let tube = &residual.beam;
    let n_elements = tube.elements.len();
    let summary = &result.summary;
    let vlm = result.solution.vlm().ok_or_else(|| {
        unsupported(
            "aero.kind",
            "optimisation uses the vortex-lattice adjoint: set aero.kind = \"vlm\"",
        )
    })?;
    let inputs = DesignInputs {
        base: surface.mesh.vertices.clone(),
        thickness: tube
            .elements
            .iter()
            .map(|e| e.section.wall_thickness)
            .collect(),
        alpha: flight.alpha,
        speed: flight.speed,
    };
    let state = residual.state(&inputs, vlm)?;
    let mut work = state.stats;

    // The values: the production summary's (full vehicle).
    let qs = flight.dynamic_pressure * vehicle.reference.area;
    let values = [
        (AdjointFunction::Lift, summary.lift),
        (AdjointFunction::InducedDrag, vlm.aero.drag_induced_trefftz),
        (AdjointFunction::ViscousDrag, summary.cdv * qs),
        (AdjointFunction::Mass, summary.structural_mass),
        (AdjointFunction::TipDeflection, summary.tip_deflection),
        (AdjointFunction::Failure, summary.failure),
    ];

    // What the objective and the constraints need.
    let mut kinds: Vec<FunctionKind> = problem.rows.iter().map(|r| r.function).collect();
    kinds.push(problem.spec.objective);
    kinds.extend(problem.spec.objective_term.iter().map(|t| t.function));
    let mut needed: Vec<AdjointFunction> = Vec::new();
    for k in &kinds {
        for b in bases(*k) {
            if !needed.contains(b) {
                needed.push(*b);
            }
        }
    }
    let geometric = problem.slots.iter().any(|s| {
        !matches!(
            s.kind,
            VariableKind::AlphaDeg | VariableKind::SpeedMS | VariableKind::WallThicknessM
        )
    });
    let sections = &surface.sections;
    let chain = Chain {
        slots: &problem.slots,
        sensitivities: if need_gradients && geometric {
            Some(
                planform_of(surface)?
                    .mesh_sensitivities()
                    .map_err(|source| FlexaeroError::Geometry {
                        surface: surface.definition.name().to_string(),
                        source,
                    })?,
            )
        } else {
            None
        },
        thickness_basis: (0..n_elements)
            .map(|e| {
                model
                    .thickness_spline
                    .basis(0.5 * (sections[e].u + sections[e + 1].u))
            })
            .collect(),
    };
    // One linearisation of the converged state serves every function's adjoint.
    let lin = if need_gradients {
        let lin = residual.linearise(&inputs, &state)?;
        work += lin.stats;
        Some(lin)
    } else {
        None
    };
    // Gradients (one adjoint each, in parallel) only for what the objective and constraints
    // use.
    let derivatives: Vec<Option<TotalDerivatives>> = match &lin {
        Some(lin) => values
            .par_iter()
            .map(|(f, _)| {
                (problem.gradients_of_all || needed.contains(f))
                    .then(|| residual.total_derivatives_with(*f, &inputs, &state, lin))
                    .transpose()
            })
            .collect::<Result<_, _>>()?,
        None => vec![None; values.len()],
    };
    let mut base = Vec::new();
    for ((f, value), d) in values.into_iter().zip(derivatives) {
        let gradient = match d {
            Some(d) => {
                work += d.stats;
                if !d.status.is_converged() {
                    return Ok(Err((
                        format!(
                            "the coupled adjoint of {f:?} at this design ended {}",
                            d.status.describe()
                        ),
                        Vec::new(),
                    )));
                }
                chain.gradient(&d)
            }
            None => vec![0.0; n],
        };
        base.push((f, Quantity { value, gradient }));
    }
    let get = |f: AdjointFunction| {
        base.iter()
            .find(|(k, _)| *k == f)
            .map(|(_, q)| q.clone())
            .unwrap_or_else(|| Quantity::constant(0.0, n))
    };
    let unit = |kind: VariableKind, value: f64| {
        let mut q = Quantity::constant(value, n);
        for (j, s) in problem.slots.iter().enumerate() {
            if s.kind == kind {
                q.gradient[j] = 1.0;
            }
        }
        q
    };
    let speed = unit(VariableKind::SpeedMS, flight.speed);
    let span = unit(
        VariableKind::SpanM,
        case.surface[0]
            .span_m
            .unwrap_or_else(|| surface.definition.span()),
    );
    let mut area = Quantity::constant(vehicle.reference.area, n);
    if case.reference.area_m2.is_none() {
        for (j, s) in problem.slots.iter().enumerate() {
            area.gradient[j] = area_derivative(planform_of(surface)?, *s);
        }
    }
    let rho = flight.atmosphere.density;
    let q_inf = (&speed * &speed).scale(0.5 * rho);
    let qs = &q_inf * &area;
    let lift = get(AdjointFunction::Lift);
    let mass = get(AdjointFunction::Mass);
    let cl = &lift / &qs;
    let cdi = &get(AdjointFunction::InducedDrag) / &qs;
    let cd = &(&get(AdjointFunction::InducedDrag) + &get(AdjointFunction::ViscousDrag)) / &qs;
    let weight = &Quantity::constant(problem.fixed_weight, n) + &mass.scale(GRAVITY);
    let lod = &cl / &cd;
    let sink = &(&weight / &area).scale(2.0 / rho).sqrt() * &(&cd / &cl.powf(1.5));
    let dh = problem.spec.height_loss_m;
    let scalars = vec![
        (FunctionKind::Cl, cl.clone()),
        (FunctionKind::Cd, cd.clone()),
        (FunctionKind::Cdi, cdi),
        (FunctionKind::LiftOverDrag, lod.clone()),
        (FunctionKind::LiftOverWeight, &lift / &weight),
        (FunctionKind::StructuralMass, mass.clone()),
        (FunctionKind::Range, lod.scale(dh)),
        (FunctionKind::Endurance, &Quantity::constant(dh, n) / &sink),
        (FunctionKind::SinkSpeed, sink),
        (FunctionKind::Failure, get(AdjointFunction::Failure)),
        (
            FunctionKind::TipDeflection,
            get(AdjointFunction::TipDeflection),
        ),
        (FunctionKind::Span, span.clone()),
        (FunctionKind::Area, area.clone()),
        (FunctionKind::AspectRatio, &(&span * &span) / &area),
    ];

    // t_e − r_e with r_e from the column chords (through X₀ for geometric variables).
    let beam = &state.beam;
    let map = residual.map();
    let mut thickness_minus_radius = Vec::with_capacity(n_elements);
    for e in 0..n_elements {
        let el = &beam.elements[e];
        let mut q = Quantity::constant(el.section.wall_thickness - el.section.outer_radius, n);
        if need_gradients {
            let mut g_radius = vec![0.0; n_elements];
            g_radius[e] = -1.0;
            let mut g_x0 = vec![Vec3::zeros(); inputs.base.len()];
            map.chain(
                &inputs.base,
                &residual.thickness_to_chord,
                &vec![Vec3::zeros(); beam.nodes.len()],
                &g_radius,
                &mut g_x0,
            );
            let mut g_t = vec![0.0; n_elements];
            g_t[e] = 1.0;
            q.gradient = chain.gradient(&TotalDerivatives {
                alpha: 0.0,
                speed: 0.0,
                thickness: g_t,
                base_vertices: g_x0,
                status: flexaero_couple::CouplingStatus::Converged,
                stats: Default::default(),
            });
        }
        thickness_minus_radius.push(q);
    }
    Ok(Ok(DesignFunctions {
        scalars,
        thickness_minus_radius,
        fixed_weight: problem.fixed_weight,
        coupling_iterations: summary.coupling_iterations,
        lift_n: lift.value,
        mass_kg: mass.value,
        work,
        outside_model: None,
    }))
}

impl Problem for AerostructuralProblem {
    type Error = FlexaeroError;

    fn variables(&self) -> &[Variable] {
        &self.variables
    }

    fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    fn objective_name(&self) -> &str {
        self.spec.objective.key()
    }

    fn objective_scale(&self) -> f64 {
        self.objective_scale
    }

    fn evaluate(
        &mut self,
        x: &[f64],
        need_gradients: bool,
        out: &mut Evaluation,
    ) -> Result<(), FlexaeroError> {
        let f = self.functions(x, need_gradients)?;
        let n = self.slots.len();
        let objective = self.objective(&f);
        out.objective = objective.value;
        if need_gradients {
            out.gradient.copy_from_slice(&objective.gradient);
        }
        for (i, row) in self.rows.iter().enumerate() {
            let q = match row.element {
                Some(e) => f.thickness_minus_radius.get(e).cloned(),
                None => f.get(row.function).cloned(),
            }
            .unwrap_or_else(|| Quantity::constant(f64::NAN, n));
            out.constraints[i] = q.value;
            if need_gradients {
                out.jacobian_row_mut(i).copy_from_slice(&q.gradient);
            }
        }
        // A non-finite value (e.g. the sink speed at C_L ≤ 0) would derail the driver: stop
        // with a message naming the function and the design instead.
        let bad = std::iter::once((self.spec.objective.key().to_string(), out.objective))
            .chain(
                self.constraints
                    .iter()
                    .zip(&out.constraints)
                    .map(|(c, v)| (c.name.clone(), *v)),
            )
            .find(|(_, v)| !v.is_finite());
        if let Some((name, value)) = bad {
            return Err(FlexaeroError::Invalid {
                key: name,
                reason: format!(
                    "is {value} at the design [{}] (e.g. a sink speed or range at C_L <= 0)",
                    self.variables
                        .iter()
                        .zip(x)
                        .map(|(v, x)| format!("{} = {x}", v.name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        self.last = Some(f);
        Ok(())
    }
}
