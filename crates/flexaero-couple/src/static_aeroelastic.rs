//! The static aeroelastic equilibrium of flexible lifting surfaces in a steady flow.
//!
//! States: the displacements u of every flexible surface's beam. One pass of the loop is
//! G(u) = K⁻¹ (Hᵀ f_aero(mesh₀ + H u) + f_fixed): deform each aero mesh through its transfer,
//! solve the vortex lattice of all surfaces together (so wing and tail interact), transfer the
//! panel forces to the beams and add the fixed loads (weight), and solve each beam. The
//! equilibrium u = G(u) is found by [`crate::fixed_point`]'s solvers.
//!
//! The aerodynamics is any [`Aerodynamics`]: the vortex lattice ([`VortexLatticeSolver`], the
//! default type parameters) or the panel method ([`crate::aero_model::PanelMethod`] on
//! thick wings and bodies, with [`crate::aero_model::PanelWingTransfer`]).
//!
//! The configuration ([`AeroelasticConfiguration`]) holds no flight condition: every solve
//! takes its [`StaticLoadCase`] (free stream and gravity), so one solver with its factored
//! stiffnesses serves a polar, a sweep of speeds or an optimisation.

use flexaero_aero::{AeroError, FreeStream, VlmSettings, VlmSolution, VortexLatticeSolver};
use flexaero_core::Vec3;
use flexaero_geom::SurfaceMesh;
use flexaero_struct::{
    BeamElement, BeamElementKind, BeamModel, LinearBeamSolver, MassModel, NodalDisplacements,
    NodalLoads,
};

use crate::CoupleError;
use crate::aero_model::{Aerodynamics, MeshTransfer};
use crate::fixed_point::{
    CouplingSettings, CouplingStatus, DivergenceReason, FixedPointMap, solve_fixed_point,
};
use crate::transfer::SurfaceTransfer;

/// A lifting surface whose structure deforms: its beam, its transfer and whether it carries
/// its own weight.
///
/// `E` is the beam element kind: the tubular [`BeamElement`] by default, or
/// [`flexaero_struct::SectionBeamElement`] for coupled composite sections (e.g. a CAS box
/// from [`flexaero_struct::box_beam`]); the loop only needs the assembled and factored
/// stiffness, so every element kind runs through the same solvers and transfers.
#[derive(Debug, Clone)]
pub struct FlexibleSurface<T = SurfaceTransfer, E = BeamElement> {
    /// Index of the surface in [`AeroelasticConfiguration::meshes`].
    pub surface: usize,
    /// The beam model of the surface's spar or torsion box.
    pub beam: BeamModel<E>,
    /// The displacement and load transfer between the beam and the surface's lattice.
    pub transfer: T,
    /// Apply the weight under the load case's gravity: the beam elements' own
    /// ([`BeamModel::gravity_loads`], lumped half to each end node) and that of `masses`
    /// (consistent with its mass matrix, [`MassModel::body_force_loads`]).
    pub weight: bool,
    /// The mass that is not in the elements' sections: point masses (engines, payload,
    /// ballast) and non-structural mass per length; empty for most wings.
    pub masses: MassModel,
    /// Loads that depend neither on the deformation nor on the flight condition (point
    /// loads of a test, a fixed thrust) [N, N m]; usually zero.
    pub applied_loads: NodalLoads,
}

/// The steady load case of a static solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticLoadCase {
    /// The free stream the aerodynamics sees.
    pub free_stream: FreeStream,
    /// Body-force acceleration of the structure's weight [m/s²], global frame, e.g.
    /// (0, 0, −n g₀) in a pull-up at load factor n.
    pub gravity: Vec3,
}

/// All surfaces of a vehicle (undeformed) and the flexible ones among them; `M` is the aero
/// mesh type, `T` the transfer of a flexible surface, `E` its beam element kind.
#[derive(Debug, Clone)]
pub struct AeroelasticConfiguration<M = SurfaceMesh, T = SurfaceTransfer, E = BeamElement> {
    /// Undeformed aero meshes of every surface; surfaces not listed in `flexible` stay rigid.
    pub meshes: Vec<M>,
    /// The flexible surfaces.
    pub flexible: Vec<FlexibleSurface<T, E>>,
}

/// The coupled state at an equilibrium (or at the last iterate when not converged).
#[derive(Debug, Clone)]
pub struct StaticAeroelasticSolution<M = SurfaceMesh, S = VlmSolution> {
    /// How the coupled solution ended.
    pub status: CouplingStatus,
    /// Relative displacement residual at each iteration.
    pub residual_history: Vec<f64>,
    /// Number of passes around the loop (aero + structural solves).
    pub loop_evaluations: usize,
    /// Beam displacements of each flexible surface, in the order of `model.flexible`.
    pub displacements: Vec<NodalDisplacements>,
    /// Nodal loads on each flexible surface's beam (aero + fixed).
    pub loads: Vec<NodalLoads>,
    /// Deformed aero meshes of every surface.
    pub meshes: Vec<M>,
    /// The aerodynamic solution on the deformed meshes.
    pub aero: S,
}

/// The solver: owns the factored beam stiffnesses and the aerodynamic model `A` (by default
/// the vortex lattice) with its workspace; `E` is the beam element kind of the model.
pub struct StaticAeroelastic<
    A: Aerodynamics = VortexLatticeSolver,
    T = SurfaceTransfer,
    E: BeamElementKind = BeamElement,
> {
    model: AeroelasticConfiguration<A::Mesh, T, E>,
    beams: Vec<LinearBeamSolver>,
    aero: A,
    settings: CouplingSettings,
}

impl<E: BeamElementKind> StaticAeroelastic<VortexLatticeSolver, SurfaceTransfer, E> {
    /// The vortex-lattice coupled solver; assembles and factors each beam once.
    pub fn new(
        model: AeroelasticConfiguration<SurfaceMesh, SurfaceTransfer, E>,
        vlm: VlmSettings,
        settings: CouplingSettings,
    ) -> Result<Self, CoupleError> {
        Self::with_aero(model, VortexLatticeSolver::new(vlm), settings)
    }
}

impl<A: Aerodynamics, T: MeshTransfer<A::Mesh>, E: BeamElementKind> StaticAeroelastic<A, T, E> {
    /// The coupled solver with the aerodynamic model `aero`; assembles and factors each beam
    /// once.
    pub fn with_aero(
        model: AeroelasticConfiguration<A::Mesh, T, E>,
        aero: A,
        settings: CouplingSettings,
    ) -> Result<Self, CoupleError> {
        let beams = model
            .flexible
            .iter()
            .map(|f| LinearBeamSolver::new(&f.beam))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            model,
            beams,
            aero,
            settings,
        })
    }

    /// The model solved.
    pub fn model(&self) -> &AeroelasticConfiguration<A::Mesh, T, E> {
        &self.model
    }

    /// The static aeroelastic equilibrium under `load`, starting from the undeformed shape.
    pub fn solve(
        &mut self,
        load: &StaticLoadCase,
    ) -> Result<StaticAeroelasticSolution<A::Mesh, A::Solution>, CoupleError> {
        self.solve_from(load, None)
    }

    /// [`Self::solve`] starting from the displacements `initial` of every flexible surface (in
    /// the order of `model.flexible`; e.g. the equilibrium of a nearby design or flight
    /// condition), or from the undeformed shape for `None` or displacements of another size.
    /// The equilibrium is the same to the solver's tolerance; fewer passes reach it.
    pub fn solve_from(
        &mut self,
        load: &StaticLoadCase,
        initial: Option<&[NodalDisplacements]>,
    ) -> Result<StaticAeroelasticSolution<A::Mesh, A::Solution>, CoupleError> {
        let n_dof: Vec<usize> = self
            .model
            .flexible
            .iter()
            .map(|f| 6 * f.beam.nodes.len())
            .collect();
        let settings = self.settings;
        let weights: Vec<NodalLoads> = self
            .model
            .flexible
            .iter()
            .map(|f| {
                let mut loads = f.applied_loads.clone();
                if f.weight {
                    loads += &f.beam.gravity_loads(load.gravity);
                    if !f.masses.is_empty() {
                        loads += &f.masses.body_force_loads(&f.beam, load.gravity);
                    }
                }
                loads
            })
            .collect();
        let mut map = Loop {
            model: &self.model,
            beams: &self.beams,
            aero: &mut self.aero,
            flow: &load.free_stream,
            weights: &weights,
            n_dof: &n_dof,
            last: None,
        };
        if n_dof.is_empty() {
            let state = map.evaluate(&[])?;
            return Ok(state.into_solution(CouplingStatus::Converged, Vec::new(), 1));
        }
        let u0 = match initial {
            Some(d)
                if d.len() == n_dof.len()
                    && d.iter()
                        .zip(&n_dof)
                        .all(|(d, &n)| 6 * d.translation.len() == n) =>
            {
                d.iter().flat_map(|d| d.to_vector()).collect()
            }
            _ => vec![0.0; n_dof.iter().sum()],
        };
        let fp = solve_fixed_point(&mut map, &u0, &settings)?;
        let mut evaluations = fp.evaluations;
        let state = match (&fp.status, map.last.take()) {
            // The last pass of a converged solve is the equilibrium; otherwise (stability
            // checks perturb the state) evaluate the returned iterate once more.
            (CouplingStatus::Converged, Some(state)) => state,
            _ => {
                evaluations += 1;
                map.evaluate(&fp.u)?
            }
        };
        let max_rotation = state
            .displacements
            .iter()
            .flat_map(|d| d.rotation.iter().map(|r| r.norm()))
            .fold(0.0, f64::max);
        let status = match fp.status {
            CouplingStatus::Converged if max_rotation > MAX_ROTATION => CouplingStatus::Diverged {
                at_iteration: fp.residual_history.len(),
                reason: DivergenceReason::RotationLimit {
                    rotation: max_rotation,
                    limit: MAX_ROTATION,
                },
            },
            other => other,
        };
        Ok(state.into_solution(status, fp.residual_history, evaluations))
    }
}

/// Largest structural rotation of an accepted equilibrium [rad] (20°): beyond it the linear
/// beam and the small-rotation rigid links (x ↦ x + θ × r) distort the geometry by more than
/// 1 − cos 20° ≈ 6 %.
pub const MAX_ROTATION: f64 = 0.349_065_850_398_865_9;

/// Everything one pass computes, kept for the result.
struct LoopState<M, S> {
    meshes: Vec<M>,
    aero: S,
    loads: Vec<NodalLoads>,
    displacements: Vec<NodalDisplacements>,
}

impl<M, S> LoopState<M, S> {
    fn into_solution(
        self,
        status: CouplingStatus,
        residual_history: Vec<f64>,
        loop_evaluations: usize,
    ) -> StaticAeroelasticSolution<M, S> {
        StaticAeroelasticSolution {
            status,
            residual_history,
            loop_evaluations,
            displacements: self.displacements,
            loads: self.loads,
            meshes: self.meshes,
            aero: self.aero,
        }
    }
}

struct Loop<'a, A: Aerodynamics, T, E> {
    model: &'a AeroelasticConfiguration<A::Mesh, T, E>,
    beams: &'a [LinearBeamSolver],
    aero: &'a mut A,
    flow: &'a FreeStream,
    weights: &'a [NodalLoads],
    n_dof: &'a [usize],
    /// The state of the last pass whose outputs were all finite.
    last: Option<LoopState<A::Mesh, A::Solution>>,
}

impl<A: Aerodynamics, T: MeshTransfer<A::Mesh>, E> Loop<'_, A, T, E> {
    fn evaluate(&mut self, u: &[f64]) -> Result<LoopState<A::Mesh, A::Solution>, CoupleError> {
        let mut meshes = self.model.meshes.clone();
        let mut offset = 0;
        for (f, &n) in self.model.flexible.iter().zip(self.n_dof) {
            let d = NodalDisplacements::from_vector(&u[offset..offset + n]);
            meshes[f.surface] = f.transfer.deform(&d);
            offset += n;
        }
        let aero = self.aero.solve(&meshes, self.flow)?;
        let mut loads = Vec::with_capacity(self.model.flexible.len());
        let mut displacements = Vec::with_capacity(self.model.flexible.len());
        for ((f, beam), weight) in self.model.flexible.iter().zip(self.beams).zip(self.weights) {
            let mut l = f.transfer.loads(A::forces(&aero, f.surface));
            for (a, b) in l.force.iter_mut().zip(&weight.force) {
                *a += b;
            }
            for (a, b) in l.moment.iter_mut().zip(&weight.moment) {
                *a += b;
            }
            displacements.push(beam.solve(&l)?);
            loads.push(l);
        }
        Ok(LoopState {
            meshes,
            aero,
            loads,
            displacements,
        })
    }
}

impl<A: Aerodynamics, T: MeshTransfer<A::Mesh>, E> FixedPointMap for Loop<'_, A, T, E> {
    type Error = CoupleError;

    fn apply(&mut self, u: &[f64]) -> Result<Vec<f64>, CoupleError> {
        let state = match self.evaluate(u) {
            Ok(s) => s,
            // A deformation so large that the lattice degenerates is a divergence of the
            // iteration, not bad input: report non-finite growth to the solver.
            Err(CoupleError::Aero(AeroError::DegeneratePanel { .. })) => {
                return Ok(vec![f64::NAN; u.len()]);
            }
            Err(e) => return Err(e),
        };
        let g: Vec<f64> = state
            .displacements
            .iter()
            .flat_map(|d| d.to_vector())
            .collect();
        if g.iter().all(|x| x.is_finite()) {
            self.last = Some(state);
        }
        Ok(g)
    }
}
