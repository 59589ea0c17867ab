//! The aerostructural design problem of a case: design variables applied to the case, the
//! coupled solution and its adjoint, and every objective and constraint with its exact
//! gradient (flexaero-opt's [`Problem`]).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use flexaero_core::Vec3;
use flexaero_core::bspline::BSpline;
use flexaero_couple::adjoint::{AdjointFunction, CoupledResidual, CoupledState, TotalDerivatives};
use flexaero_geom::{MeshSensitivities, SurfaceDefinition};
use flexaero_opt::{Constraint, Evaluation, Problem, Variable};

use super::quantity::Quantity;
use super::settings::{FunctionKind, OptimisationSettings, Sense, VariableKind};
use crate::FlexaeroError;
use crate::case::{AeroKind, Case, Spar, StructureKind, TransferSpec};
use crate::vehicle::{BSPLINE_DEGREE, FlightCondition, Vehicle};
use flexaero_core::constants::STANDARD_GRAVITY as GRAVITY;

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
}

impl DesignFunctions {
    /// The quantity of a scalar function.
    pub fn get(&self, f: FunctionKind) -> Option<&Quantity> {
        self.scalars.iter().find(|(k, _)| *k == f).map(|(_, q)| q)
    }
}

/// The aerostructural optimisation problem of a case with an `[optimisation]` section.
#[derive(Debug, Clone)]
pub struct AerostructuralProblem {
    case: Case,
    base_dir: PathBuf,
    spec: OptimisationSettings,
    slots: Vec<DesignSlot>,
    variables: Vec<Variable>,
    constraints: Vec<Constraint>,
    rows: Vec<ConstraintRow>,
    fixed_weight: f64,
    objective_scale: f64,
    /// Functions at the last evaluated design.
    pub last: Option<DesignFunctions>,
    /// Compute the gradient of every function, not only of those the objective and the
    /// constraints use (one adjoint each; for verification and reports). Default false.
    pub gradients_of_all: bool,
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
        VariableKind::TwistDeg => s.twist_deg.len(),
        VariableKind::ChordScale => s.chord_scale.len(),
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
        VariableKind::Taper => s.taper,
        VariableKind::SpanM => s.span_m,
        VariableKind::SweepDeg => s.sweep_deg,
        VariableKind::DihedralDeg => s.dihedral_deg,
        VariableKind::TwistDeg => s.twist_deg[slot.index],
        VariableKind::ChordScale => s.chord_scale[slot.index],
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
        VariableKind::Taper => s.taper = v,
        VariableKind::SpanM => s.span_m = v,
        VariableKind::SweepDeg => s.sweep_deg = v,
        VariableKind::DihedralDeg => s.dihedral_deg = v,
        VariableKind::TwistDeg => s.twist_deg[slot.index] = v,
        VariableKind::ChordScale => s.chord_scale[slot.index] = v,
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
        case.validate()?;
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
        let mut problem = Self {
            case: case.clone(),
            base_dir: base_dir.to_path_buf(),
            spec,
            slots,
            variables,
            constraints,
            rows,
            fixed_weight: 0.0,
            objective_scale: 1.0,
            last: None,
            gradients_of_all: false,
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

    /// Every function at the design `x`, with gradients when `need_gradients`.
    pub fn functions(
        &self,
        x: &[f64],
        need_gradients: bool,
    ) -> Result<DesignFunctions, FlexaeroError> {
        let case = self.case_at(x)?;
        let vehicle = Vehicle::build(&case, &self.base_dir)?;
        let flight = FlightCondition::from_case(&case.flight)?;
        evaluate_design(self, &case, &vehicle, &flight, need_gradients)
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

fn not_converged(state: &CoupledState) -> FlexaeroError {
    FlexaeroError::Invalid {
        key: "coupling".into(),
        reason: format!(
            "the coupled solution at this design ended {} after {} passes (last relative \
             residuals, newest first: {})",
            state.status.describe(),
            state.stats.iterations,
            state
                .residual_history
                .iter()
                .rev()
                .take(5)
                .map(|r| format!("{r:.2e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Every function of `problem` at the design whose case, vehicle and flight are given.
fn evaluate_design(
    problem: &AerostructuralProblem,
    case: &Case,
    vehicle: &Vehicle,
    flight: &FlightCondition,
    need_gradients: bool,
) -> Result<DesignFunctions, FlexaeroError> {
    let n = problem.slots.len();
    let surface = &vehicle.surfaces[0];
    let structure = &vehicle.structures[0];
    let st = case.surface[0]
        .structure
        .as_ref()
        .ok_or_else(|| unsupported("surface[0].structure", "missing"))?;
    let tube = st.tube().ok_or_else(|| {
        unsupported(
            "surface[0].structure.kind",
            "optimisation supports the tube spar only",
        )
    })?;
    let mesh = &surface.mesh;
    let beam = structure.tube().cloned().ok_or_else(|| {
        unsupported(
            "surface[0].structure.kind",
            "optimisation supports the tube spar only",
        )
    })?;
    let tip = tip_node(&beam.nodes);
    let gravity = if st.include_weight {
        flight.gravity()
    } else {
        Vec3::zeros()
    };
    let n_elements = beam.elements.len();
    let mut residual = CoupledResidual::new(
        mesh,
        beam,
        tube.spar_chord_fraction,
        flight.atmosphere.density,
        gravity,
        tip,
    )?;
    // Each design is converged to the residual's own 1e-12 (not `coupling.tolerance`), so that
    // the adjoint gradients are those of the functions reported; the iteration limit is the case's.
    residual.max_iterations = case.coupling.max_iterations;
    residual.speed_of_sound = Some(flight.atmosphere.speed_of_sound);
    residual.rho_ks = structure.rho_ks;
    if let Some(model) = vehicle.viscous_drag_model(0)? {
        residual.viscous = Some((model, flight.atmosphere.dynamic_viscosity));
    }
    let inputs = residual.inputs(&mesh.vertices, flight.alpha, flight.speed);
    let state = residual.solve(&inputs)?;
    if !state.status.is_converged() {
        return Err(not_converged(&state));
    }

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
    let n_cp = tube.wall_thickness_m.len();
    let spline = BSpline::new(n_cp, BSPLINE_DEGREE).map_err(|e| FlexaeroError::Invalid {
        key: "surface[0].structure.wall_thickness_m".into(),
        reason: e.to_string(),
    })?;
    let sections = &surface.sections;
    let chain = Chain {
        slots: &problem.slots,
        sensitivities: if need_gradients && geometric {
            Some(surface.definition.mesh_sensitivities().map_err(|source| {
                FlexaeroError::Geometry {
                    surface: surface.definition.name.clone(),
                    source,
                }
            })?)
        } else {
            None
        },
        thickness_basis: (0..n_elements)
            .map(|e| spline.basis(0.5 * (sections[e].u + sections[e + 1].u)))
            .collect(),
    };
    // One linearisation of the converged state serves every function's adjoint.
    let lin = if need_gradients {
        Some(residual.linearise(&inputs, &state)?)
    } else {
        None
    };
    let mut base = Vec::new();
    for f in [
        AdjointFunction::Lift,
        AdjointFunction::InducedDrag,
        AdjointFunction::ViscousDrag,
        AdjointFunction::Mass,
        AdjointFunction::TipDeflection,
        AdjointFunction::Failure,
    ] {
        let f = &f;
        let value = residual.function(*f, &inputs, &state)?;
        // Gradients (one adjoint each) only for what the objective and constraints use.
        let gradient = match &lin {
            Some(lin) if problem.gradients_of_all || needed.contains(f) => {
                chain.gradient(&residual.total_derivatives_with(*f, &inputs, &state, lin)?)
            }
            _ => vec![0.0; n],
        };
        base.push((*f, Quantity { value, gradient }));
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
    let span = unit(VariableKind::SpanM, case.surface[0].span_m);
    let mut area = Quantity::constant(vehicle.reference.area, n);
    if case.reference.area_m2.is_none() {
        for (j, s) in problem.slots.iter().enumerate() {
            area.gradient[j] = area_derivative(&surface.definition, *s);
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
                stats: Default::default(),
            });
        }
        thickness_minus_radius.push(q);
    }
    Ok(DesignFunctions {
        scalars,
        thickness_minus_radius,
        fixed_weight: problem.fixed_weight,
        coupling_iterations: state.stats.iterations,
        lift_n: lift.value,
        mass_kg: mass.value,
    })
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
