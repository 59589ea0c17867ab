//! Coupled adjoint of the static aeroelastic residual of one vortex-lattice surface on one
//! tubular beam with the rigid-link transfer: exact total derivatives of lift, drag, failure,
//! mass and deflection with respect to the angle of attack, the flight speed, every wall
//! thickness and every vertex of the undeformed mesh (hence, through the exact mesh
//! sensitivities, every planform and twist parameter).
//!
//! **Inputs** x = (X₀, t, α, U): undeformed mesh vertices, element wall thicknesses, angle of
//! attack and speed. The beam follows the mesh ([`geometry`]): nodes on the spar line of each
//! column, radii from the column chords.
//!
//! **Residuals** (states y = (Γ, u)):
//!
//! R_a(Γ, u, x) = A(X, U) Γ − b(X, α, U),  X = X₀ + H(X₀) u,
//! R_s(Γ, u, x) = K(t, r(X₀), x_n(X₀)) u − T(X₀) f(Γ, X, α, U) − W(t, r, x_n),
//!
//! with A, b, f from [`flexaero_aero::vlm::partials`], H the rigid links, T = Hᵀ at the
//! bound-vortex end points (the load transfer), K the beam stiffness and W the lumped weight.
//!
//! **Primal.** The state is the production static solution: [`CoupledResidual::solve`] runs
//! [`crate::StaticAeroelastic`] (the vortex-lattice solver, the rigid link
//! [`crate::transfer::BeamToLattice`] and the beam solver of `flexaero run`), and
//! [`CoupledResidual::state`] takes the state of a solution computed elsewhere (the vehicle's
//! own analysis), so the functions differentiated are those reported.
//!
//! **Adjoint** (J. R. R. A. Martins and A. Ning, *Engineering Design Optimization*, 2021,
//! §6.7 and §13.3): [∂R/∂y]ᵀ ψ = ∂F/∂y, i.e.
//!
//! Aᵀ ψ_a = ∂F/∂Γ + (∂f/∂Γ)ᵀ λ(ψ_s),  λ = Tᵀ ψ_s,
//! K ψ_s = ∂F/∂u − Hᵀ (∂R_a/∂X)ᵀ ψ_a + Hᵀ (∂f/∂X)ᵀ λ(ψ_s),
//!
//! then dF/dx = ∂F/∂x − ψᵀ ∂R/∂x. Two operators solve it:
//!
//! - **direct** (meshes up to [`CoupledResidual::dense_jacobian_max_panels`]): the
//!   linearisation builds the row-wise Jacobians ∂R_a/∂(Γ, X, α, U) and ∂f/∂(Γ, X, α, U) once
//!   and eliminates ψ_a: with P = (∂R_a/∂X) H and Z = T ((∂f/∂Γ) A⁻¹ P − (∂f/∂X) H), the
//!   structural adjoint solves (I + K⁻¹ Zᵀ) ψ_s = K⁻¹ (∂F/∂u − Pᵀ A⁻ᵀ ∂F/∂Γ), a dense system of
//!   the beam's 6 n_nodes unknowns factored once per state. Each function then costs two
//!   transposed aerodynamic solves, one beam solve and two dense Jacobian–vector products;
//! - **iterative** (larger meshes): block Gauss–Seidel on the transposed blocks with Aitken
//!   relaxation of ψ_s (the project's fixed-point solver), each iteration one transposed
//!   aerodynamic solve, two reverse sweeps over the lattice and one beam solve. An iteration
//!   that does not converge is a status of the result ([`TotalDerivatives::status`]).
//!
//! Neither cost depends on the number of design variables; [`AdjointStats`] counts the work.

pub mod geometry;

use faer::Mat;
use faer::linalg::solvers::{PartialPivLu, Solve};
use flexaero_aero::viscous::{MeshViscousDrag, ViscousFlow};
use flexaero_aero::vlm::partials::{
    CompressibleFlow, FlowGradient, ForceModel, MachNumber, ResidualFlow, VlmResidual,
};
use flexaero_aero::{VlmSettings, VlmSolution};
use flexaero_core::Vec3;
use flexaero_geom::SurfaceMesh;
use flexaero_struct::beam::partials::{
    gravity_loads_vjp, ks_failure_gradient, mass_gradient, stiffness_vjp,
};
use flexaero_struct::{BeamModel, LinearBeamSolver, NodalDisplacements, NodalLoads};
use flexaero_struct::{element_stresses, failure_values, ks_failure};

use crate::CoupleError;
use crate::fixed_point::{
    CouplingMethod, CouplingSettings, CouplingStatus, FixedPointMap, solve_gauss_seidel_aitken,
};
use crate::static_aeroelastic::{
    AeroelasticConfiguration, FlexibleSurface, StaticAeroelastic, StaticAeroelasticSolution,
    StaticLoadCase,
};
use crate::transfer::{BeamToLattice, SurfaceTransfer};
pub use geometry::SparLine;

/// The functions whose total derivatives the adjoint gives (full vehicle: a symmetric
/// half-span model counts both halves).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AdjointFunction {
    /// Lift L \[N\].
    Lift,
    /// Trefftz-plane induced drag D_i \[N\].
    InducedDrag,
    /// Strip viscous (profile) drag D_v = q S C_D,v \[N\] on the deformed mesh (zero without
    /// [`CoupledResidual::viscous`]).
    ViscousDrag,
    /// Structural mass Σ ρ A L \[kg\].
    Mass,
    /// Vertical (z) displacement of the tip node \[m\].
    TipDeflection,
    /// KS aggregate of the element-end failure values σ_vm/(σ_y/SF) − 1 of the full vehicle
    /// (a mirrored half counts twice), ≤ 0 safe.
    Failure,
}

/// Work counters of a primal solve, a linearisation or an adjoint solve: what was actually
/// computed, counted where it is computed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdjointStats {
    /// Fixed-point iterations (coupled-loop passes of the primal, Gauss–Seidel iterations of
    /// the iterative adjoint; 0 for the direct adjoint).
    pub iterations: usize,
    /// LU factorisations (influence matrix A, beam stiffness K, structural Schur system).
    pub factorisations: usize,
    /// Right-hand sides solved with A or Aᵀ.
    pub aero_solves: usize,
    /// Right-hand sides solved with K.
    pub structural_solves: usize,
    /// Rows of the dense Jacobians ∂R_a/∂(Γ, X, α, U) and ∂f/∂(Γ, X, α, U) built (each a
    /// sweep of every vortex segment's influence on one point).
    pub jacobian_rows: usize,
    /// Products of a dense Jacobian (all its rows) with a vector.
    pub jacobian_products: usize,
    /// Reverse sweeps over the whole lattice (ψᵀ ∂R_a/∂· or λᵀ ∂f/∂· without the dense rows).
    pub reverse_sweeps: usize,
}

impl std::ops::AddAssign for AdjointStats {
    fn add_assign(&mut self, o: Self) {
        self.iterations += o.iterations;
        self.factorisations += o.factorisations;
        self.aero_solves += o.aero_solves;
        self.structural_solves += o.structural_solves;
        self.jacobian_rows += o.jacobian_rows;
        self.jacobian_products += o.jacobian_products;
        self.reverse_sweeps += o.reverse_sweeps;
    }
}

/// The design-dependent inputs of the residual.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignInputs {
    /// Undeformed mesh vertices X₀ \[m\] (vertex order of [`SurfaceMesh::vertices`]).
    pub base: Vec<Vec3>,
    /// Wall thickness of each beam element \[m\].
    pub thickness: Vec<f64>,
    /// Angle of attack α \[rad\].
    pub alpha: f64,
    /// Flight speed U \[m/s\].
    pub speed: f64,
}

/// Converged coupled state.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledState {
    /// Ring circulations Γ \[m²/s\].
    pub gamma: Vec<f64>,
    /// Beam displacements.
    pub displacement: NodalDisplacements,
    /// Deformed mesh vertices X = X₀ + H u \[m\].
    pub vertices: Vec<Vec3>,
    /// The beam at these inputs (nodes and radii from X₀, thicknesses t).
    pub beam: BeamModel,
    /// Relative residual ‖G(u) − u‖/‖G(u)‖ of the coupled loop at each iteration.
    pub residual_history: Vec<f64>,
    /// How the coupled solution ended (converged, iteration limit, divergence).
    pub status: CouplingStatus,
    /// Work of the solve.
    pub stats: AdjointStats,
}

/// Total derivatives of one function.
#[derive(Debug, Clone, PartialEq)]
pub struct TotalDerivatives {
    /// dF/dα \[per rad\].
    pub alpha: f64,
    /// dF/dU \[per m/s\].
    pub speed: f64,
    /// dF/dt_e per element \[per m\].
    pub thickness: Vec<f64>,
    /// dF/dX₀ per base-mesh vertex \[per m\]; chain with `MeshSensitivities` for twist etc.
    pub base_vertices: Vec<Vec3>,
    /// How the adjoint solve ended: always converged for the direct operator; the iterative
    /// operator's status otherwise (its derivatives are then those of the last iterate).
    pub status: CouplingStatus,
    /// Work of the adjoint solve (not counting the shared [`Linearisation`]).
    pub stats: AdjointStats,
}

impl TotalDerivatives {
    /// dF/dp = Σ_v dF/dX₀_v · ∂X₀_v/∂p for one geometric parameter p (e.g. a twist control
    /// point, with ∂X₀/∂p from `SurfaceDefinition::mesh_sensitivities`).
    pub fn chain_vertices(&self, dx0_dp: &[Vec3]) -> f64 {
        self.base_vertices
            .iter()
            .zip(dx0_dp)
            .map(|(a, b)| a.dot(b))
            .sum()
    }
}

/// The static aeroelastic residual of one surface on one beam with its partials.
#[derive(Debug, Clone)]
pub struct CoupledResidual {
    /// The mesh the residual was built for (name, topology, symmetry; its vertices are
    /// replaced by those of the inputs).
    mesh: SurfaceMesh,
    aero: VlmResidual,
    map: SparLine,
    /// The beam template: materials, orientations and support; nodes, radii and thicknesses
    /// are replaced by those of the inputs.
    pub beam: BeamModel,
    /// Thickness-to-chord ratio τ_e of each element (r_e = τ_e c̄_e / 2).
    pub thickness_to_chord: Vec<f64>,
    /// Air density ρ \[kg/m³\].
    pub density: f64,
    /// Speed of sound a \[m/s\] of the Prandtl–Glauert correction (M = U/a); `None`:
    /// incompressible.
    pub speed_of_sound: Option<f64>,
    /// Body-force acceleration of the weight loads \[m/s²\] (e.g. (0, 0, −n g); zero for none).
    pub gravity: Vec3,
    /// Node whose z displacement is the tip deflection.
    pub tip_node: usize,
    /// 2 for a symmetric half-span model (forces and mass count the mirror), else 1.
    pub multiplicity: f64,
    /// The strip viscous-drag estimate (built with S_ref = 1 m², so that it gives D_v/q) and
    /// the air's dynamic viscosity μ \[Pa s\]; `None`: no viscous drag. Needs
    /// `speed_of_sound`.
    pub viscous: Option<(MeshViscousDrag, f64)>,
    /// Largest mesh (panels) whose adjoint is solved directly with the dense row-wise
    /// Jacobians of the residual and the forces (memory ≈ 8 · 4N · (N + 3 N_vertices) bytes);
    /// larger meshes use the iterative operator with reverse sweeps. Default 800.
    pub dense_jacobian_max_panels: usize,
    /// KS aggregation parameter ρ of [`AdjointFunction::Failure`], default 100.
    pub rho_ks: f64,
    /// Convergence tolerance of the primal and adjoint iterations (relative change), default 1e-12.
    pub tolerance: f64,
    /// Iteration limit, default 200.
    pub max_iterations: usize,
}

fn singular_influence_matrix() -> CoupleError {
    CoupleError::OutOfRange {
        quantity: "aerodynamic influence matrix".into(),
        value: f64::NAN,
        range: "non-singular (check the mesh)".into(),
    }
}

fn to_vec(d: &NodalDisplacements) -> Vec<f64> {
    d.translation
        .iter()
        .zip(&d.rotation)
        .flat_map(|(t, r)| [t.x, t.y, t.z, r.x, r.y, r.z])
        .collect()
}

fn from_vec(v: &[f64]) -> NodalDisplacements {
    let n = v.len() / 6;
    NodalDisplacements {
        translation: (0..n)
            .map(|i| Vec3::new(v[6 * i], v[6 * i + 1], v[6 * i + 2]))
            .collect(),
        rotation: (0..n)
            .map(|i| Vec3::new(v[6 * i + 3], v[6 * i + 4], v[6 * i + 5]))
            .collect(),
    }
}

fn loads_from_vec(v: &[f64]) -> NodalLoads {
    let d = from_vec(v);
    NodalLoads {
        force: d.translation,
        moment: d.rotation,
    }
}

fn loads_vec(l: &NodalLoads) -> Vec<f64> {
    l.force
        .iter()
        .zip(&l.moment)
        .flat_map(|(f, m)| [f.x, f.y, f.z, m.x, m.y, m.z])
        .collect()
}

impl CoupledResidual {
    /// The residual of the surface `mesh` on `beam` (one node per mesh column, nodes on the
    /// spar line at `spar_chord_fraction`, radii from the column chords). Errors: a beam whose
    /// nodes or radii do not follow the mesh (1e-9 relative), bad mesh, beam or values.
    pub fn new(
        mesh: &SurfaceMesh,
        beam: BeamModel,
        spar_chord_fraction: f64,
        density: f64,
        gravity: Vec3,
        tip_node: usize,
    ) -> Result<Self, CoupleError> {
        beam.validate()?;
        let aero = VlmResidual::new(mesh)?;
        let map = SparLine {
            n_chord_nodes: mesh.n_chord_nodes,
            n_span_nodes: mesh.n_span_nodes,
            spar_chord_fraction,
        };
        let bad = |quantity: &str, value: f64, range: &str| CoupleError::OutOfRange {
            quantity: quantity.into(),
            value,
            range: range.into(),
        };
        if !(0.0..=1.0).contains(&spar_chord_fraction) {
            return Err(bad("spar chord fraction", spar_chord_fraction, "[0, 1]"));
        }
        if beam.nodes.len() != mesh.n_span_nodes
            || beam.elements.len() + 1 != mesh.n_span_nodes
            || beam
                .elements
                .iter()
                .enumerate()
                .any(|(e, el)| el.nodes != [e, e + 1])
        {
            return Err(bad(
                "beam nodes",
                beam.nodes.len() as f64,
                "one node per mesh column, element e from node e to e + 1",
            ));
        }
        let nodes = map.nodes(&mesh.vertices);
        let scale = nodes
            .iter()
            .map(|n| n.norm())
            .fold(f64::MIN_POSITIVE, f64::max);
        if let Some(j) =
            (0..nodes.len()).find(|&j| (nodes[j] - beam.nodes[j]).norm() > 1e-9 * scale)
        {
            return Err(bad(
                "beam node off the spar line [m]",
                (nodes[j] - beam.nodes[j]).norm(),
                "the node at the spar chord fraction of its mesh column",
            ));
        }
        let chords = map.chords(&mesh.vertices);
        let thickness_to_chord: Vec<f64> = beam
            .elements
            .iter()
            .enumerate()
            .map(|(e, el)| 4.0 * el.section.outer_radius / (chords[e] + chords[e + 1]))
            .collect();
        if tip_node >= beam.nodes.len() {
            return Err(bad(
                "tip node",
                tip_node as f64,
                &format!("0..{}", beam.nodes.len()),
            ));
        }
        if !(density.is_finite() && density > 0.0) {
            return Err(bad("density [kg/m^3]", density, "finite and > 0"));
        }
        Ok(Self {
            mesh: mesh.clone(),
            aero,
            map,
            beam,
            thickness_to_chord,
            density,
            speed_of_sound: None,
            gravity,
            tip_node,
            multiplicity: if mesh.symmetric { 2.0 } else { 1.0 },
            viscous: None,
            dense_jacobian_max_panels: 800,
            rho_ks: 100.0,
            tolerance: 1e-12,
            max_iterations: 200,
        })
    }

    /// Panels of the vortex lattice.
    pub fn aero_panels(&self) -> usize {
        self.aero.n_panels()
    }

    /// The mesh-to-beam map.
    pub fn map(&self) -> &SparLine {
        &self.map
    }

    /// The free stream of the residual model at `inputs`.
    pub fn flow(&self, inputs: &DesignInputs) -> CompressibleFlow {
        let incompressible = ResidualFlow {
            speed: inputs.speed,
            alpha: inputs.alpha,
            density: self.density,
        };
        match self.speed_of_sound {
            Some(a) => incompressible.with_mach(MachNumber::FromSpeed { speed_of_sound: a }),
            None => incompressible.into(),
        }
    }

    /// The viscous estimate and its flow at `inputs`, when the residual has one.
    fn viscous_flow(
        &self,
        inputs: &DesignInputs,
    ) -> Result<Option<(&MeshViscousDrag, ViscousFlow)>, CoupleError> {
        let Some((model, viscosity)) = &self.viscous else {
            return Ok(None);
        };
        let speed_of_sound = self.speed_of_sound.ok_or_else(|| CoupleError::OutOfRange {
            quantity: "speed of sound for the viscous drag [m/s]".into(),
            value: f64::NAN,
            range: "given (the skin friction and form factor need the Mach number)".into(),
        })?;
        Ok(Some((
            model,
            ViscousFlow {
                speed: inputs.speed,
                density: self.density,
                viscosity: *viscosity,
                speed_of_sound,
            },
        )))
    }

    /// The beam at `inputs`: nodes and radii from X₀, thicknesses t.
    pub fn beam_at(&self, inputs: &DesignInputs) -> Result<BeamModel, CoupleError> {
        let n_el = self.beam.elements.len();
        if inputs.thickness.len() != n_el || inputs.base.len() != self.aero.n_vertices() {
            return Err(CoupleError::OutOfRange {
                quantity: "design inputs (thicknesses, vertices)".into(),
                value: inputs.thickness.len() as f64,
                range: format!("{n_el} thicknesses and {} vertices", self.aero.n_vertices()),
            });
        }
        let mut beam = self.beam.clone();
        beam.nodes = self.map.nodes(&inputs.base);
        let radii = self.map.radii(&inputs.base, &self.thickness_to_chord);
        for ((el, r), t) in beam.elements.iter_mut().zip(radii).zip(&inputs.thickness) {
            el.section.outer_radius = r;
            el.section.wall_thickness = *t;
        }
        beam.validate()?;
        Ok(beam)
    }

    /// The inputs the residual was built from (its mesh would be passed separately): the
    /// template beam's thicknesses with the given mesh and flight state.
    pub fn inputs(&self, base: &[Vec3], alpha: f64, speed: f64) -> DesignInputs {
        DesignInputs {
            base: base.to_vec(),
            thickness: self
                .beam
                .elements
                .iter()
                .map(|e| e.section.wall_thickness)
                .collect(),
            alpha,
            speed,
        }
    }

    fn lu(
        &self,
        x: &[Vec3],
        flow: &CompressibleFlow,
        stats: &mut AdjointStats,
    ) -> Result<PartialPivLu<f64>, CoupleError> {
        let n = self.aero.n_panels();
        let a = self.aero.influence_matrix(x, flow)?;
        let m = Mat::from_fn(n, n, |i, j| a[i * n + j]);
        stats.factorisations += 1;
        Ok(m.partial_piv_lu())
    }

    fn aero_solve(
        lu: &PartialPivLu<f64>,
        rhs: &[f64],
        transpose: bool,
        stats: &mut AdjointStats,
    ) -> Result<Vec<f64>, CoupleError> {
        let mut x = Mat::from_fn(rhs.len(), 1, |i, _| rhs[i]);
        if transpose {
            lu.solve_transpose_in_place(x.as_mut());
        } else {
            lu.solve_in_place(x.as_mut());
        }
        stats.aero_solves += 1;
        let out: Vec<f64> = (0..rhs.len()).map(|i| x[(i, 0)]).collect();
        if out.iter().all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(singular_influence_matrix())
        }
    }

    /// Solves R(y, x) = 0 with the production static solver: the coupled loop of
    /// [`StaticAeroelastic`] (vortex-lattice solve on the mesh deformed by the rigid link
    /// [`BeamToLattice`], load transfer, beam solve) by Gauss–Seidel/Aitken iteration (divergence
    /// and rotation-limit detection included) to a relative residual below `tolerance`. A
    /// solve that does not converge returns its last iterate with the status and the residual
    /// history.
    pub fn solve(&self, inputs: &DesignInputs) -> Result<CoupledState, CoupleError> {
        let beam = self.beam_at(inputs)?;
        let mesh = SurfaceMesh {
            vertices: inputs.base.clone(),
            ..self.mesh.clone()
        };
        let transfer = BeamToLattice::new(&mesh, &beam.nodes)?;
        let n_nodes = beam.nodes.len();
        let configuration = AeroelasticConfiguration {
            meshes: vec![mesh],
            flexible: vec![FlexibleSurface {
                surface: 0,
                beam,
                transfer: SurfaceTransfer::RigidLink(transfer),
                weight: true,
                masses: flexaero_struct::MassModel::default(),
                applied_loads: NodalLoads::zeros(n_nodes),
            }],
            joined: None,
        };
        let mut solver =
            StaticAeroelastic::new(configuration, VlmSettings::default(), self.loop_settings())?;
        let solution = solver.solve(&StaticLoadCase {
            free_stream: self.flow(inputs).free_stream(),
            gravity: self.gravity,
        })?;
        self.state(inputs, &solution)
    }

    /// The state of this residual in a production static `solution` at `inputs` (surface 0
    /// and flexible surface 0 of the solution are this residual's): Γ of the last
    /// vortex-lattice solve, its deformed mesh, the beam displacements, the status and the
    /// residual history. Errors: a solution of another mesh or beam.
    pub fn state(
        &self,
        inputs: &DesignInputs,
        solution: &StaticAeroelasticSolution<SurfaceMesh, VlmSolution>,
    ) -> Result<CoupledState, CoupleError> {
        let beam = self.beam_at(inputs)?;
        let mismatch = |what: &str| CoupleError::Mismatch {
            surface: self.mesh.name.clone(),
            reason: format!("the static solution's {what} is not this residual's"),
        };
        let gamma = solution
            .aero
            .surfaces
            .first()
            .map(|s| s.gamma.clone())
            .filter(|g| g.len() == self.aero.n_panels())
            .ok_or_else(|| mismatch("circulation"))?;
        let vertices = solution
            .meshes
            .first()
            .map(|m| m.vertices.clone())
            .filter(|v| v.len() == self.aero.n_vertices())
            .ok_or_else(|| mismatch("mesh"))?;
        let displacement = solution
            .displacements
            .first()
            .cloned()
            .filter(|d| d.translation.len() == beam.nodes.len())
            .ok_or_else(|| mismatch("beam displacement"))?;
        let passes = solution.loop_evaluations;
        Ok(CoupledState {
            gamma,
            displacement,
            vertices,
            beam,
            residual_history: solution.residual_history.clone(),
            status: solution.status.clone(),
            stats: AdjointStats {
                iterations: passes,
                // Per pass: one factorisation and solve of A; K factored once.
                factorisations: passes + 1,
                aero_solves: passes,
                structural_solves: passes,
                ..AdjointStats::default()
            },
        })
    }

    /// The settings of the primal and adjoint fixed-point iterations.
    fn loop_settings(&self) -> CouplingSettings {
        CouplingSettings {
            method: CouplingMethod::GaussSeidelAitken,
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            initial_relaxation: 1.0,
        }
    }

    /// The value of `function` at a converged `state` for `inputs`.
    pub fn function(
        &self,
        function: AdjointFunction,
        inputs: &DesignInputs,
        state: &CoupledState,
    ) -> Result<f64, CoupleError> {
        let flow = self.flow(inputs);
        Ok(match function {
            AdjointFunction::Lift => self.aero.lift_force(
                &state.vertices,
                &state.gamma,
                &flow,
                ForceModel::KuttaJoukowski,
            )?,
            AdjointFunction::InducedDrag => {
                self.aero
                    .trefftz_drag(&state.vertices, &state.gamma, &flow)?
            }
            AdjointFunction::ViscousDrag => match self.viscous_flow(inputs)? {
                Some((model, vflow)) => {
                    flow.dynamic_pressure() * model.drag_coefficient(&state.vertices, &vflow)?
                }
                None => 0.0,
            },
            AdjointFunction::TipDeflection => state.displacement.translation[self.tip_node].z,
            AdjointFunction::Mass => self.multiplicity * state.beam.mass(),
            AdjointFunction::Failure => {
                let mut values = failure_values(
                    &state.beam,
                    &element_stresses(&state.beam, &state.displacement),
                );
                if self.multiplicity > 1.0 {
                    values.extend_from_within(..);
                }
                ks_failure(&values, self.rho_ks)
            }
        })
    }

    /// Partials of `function` at fixed states: the aerodynamic part (∂F/∂Γ, ∂F/∂X, ∂F/∂α,
    /// ∂F/∂U), ∂F/∂u, ∂F/∂t, and the explicit geometric part (∂F/∂x_n, ∂F/∂r); from the
    /// linearisation's dense force rows where it has them.
    fn function_partials(
        &self,
        function: AdjointFunction,
        inputs: &DesignInputs,
        state: &CoupledState,
        lin: Option<&Linearisation>,
    ) -> Result<FunctionPartials, CoupleError> {
        let flow = self.flow(inputs);
        let mut p = FunctionPartials::zeros(
            self.aero.n_panels(),
            self.aero.n_vertices(),
            state.beam.nodes.len(),
            state.beam.elements.len(),
        );
        match function {
            AdjointFunction::Lift => match lin.and_then(|l| l.rows().map(|r| (l, r.1))) {
                // L = m Σ_k f_k · L̂(α): the force rows weighted by m L̂, and m Σ f_k · ∂L̂/∂α
                // with ∂L̂/∂α = −D̂ (as `lift_force_gradient`, without its sweep).
                Some((lin, force_rows)) => {
                    let m = self.aero.vehicle_factor();
                    let lift = flow.lift_direction();
                    let mut g = FlowGradient::weighted_sum(force_rows, |r| m * lift[r % 3])
                        .ok_or_else(AdjointLoop::no_rows)?;
                    let drag = flow.drag_direction();
                    g.alpha -= m * lin.forces.iter().map(|f| f.dot(&drag)).sum::<f64>();
                    p.aero = g;
                    p.stats.jacobian_products += 1;
                }
                None => {
                    p.aero = self.aero.lift_force_gradient(
                        &state.vertices,
                        &state.gamma,
                        &flow,
                        ForceModel::KuttaJoukowski,
                    )?;
                    p.stats.reverse_sweeps += 1;
                }
            },
            AdjointFunction::InducedDrag => {
                p.aero = self
                    .aero
                    .trefftz_drag_gradient(&state.vertices, &state.gamma, &flow)?;
            }
            AdjointFunction::ViscousDrag => {
                if let Some((model, vflow)) = self.viscous_flow(inputs)? {
                    // D_v = q C(X, U) with q = ½ ρ U².
                    let g = model.drag_coefficient_gradient(&state.vertices, &vflow)?;
                    let q = flow.dynamic_pressure();
                    p.aero.vertices = g.vertices.iter().map(|v| q * v).collect();
                    p.aero.speed = q * g.speed + self.density * inputs.speed * g.value;
                }
            }
            AdjointFunction::TipDeflection => {
                p.u[6 * self.tip_node + 2] = 1.0;
            }
            AdjointFunction::Mass => {
                let g = mass_gradient(&state.beam)?;
                let m = self.multiplicity;
                p.thickness = g.thickness.iter().map(|v| m * v).collect();
                p.nodes = g.nodes.iter().map(|v| m * v).collect();
                p.radius = g.radius.iter().map(|v| m * v).collect();
            }
            AdjointFunction::Failure => {
                let g = ks_failure_gradient(
                    &state.beam,
                    &state.displacement,
                    self.rho_ks,
                    self.multiplicity as usize,
                )?
                .gradient;
                p.u = to_vec(&g.displacements);
                p.thickness = g.design.thickness;
                p.nodes = g.design.nodes;
                p.radius = g.design.radius;
            }
        }
        Ok(p)
    }

    /// Total derivatives dF/d(α, U, t, X₀) of `function` at the converged `state` by the
    /// coupled adjoint (module documentation).
    pub fn total_derivatives(
        &self,
        function: AdjointFunction,
        inputs: &DesignInputs,
        state: &CoupledState,
    ) -> Result<TotalDerivatives, CoupleError> {
        self.total_derivatives_with(function, inputs, state, &self.linearise(inputs, state)?)
    }

    /// The linearisation of the coupled residual at `state` that every function's adjoint
    /// shares: the factorisations of A and K and the panel forces; on meshes of at most
    /// `dense_jacobian_max_panels` panels also the row-wise Jacobians ∂R_a/∂(Γ, X, α, U) and
    /// ∂f/∂(Γ, X, α, U) (the three force rows of a panel share one sweep) and the factored
    /// structural system of the direct adjoint (module documentation).
    pub fn linearise(
        &self,
        inputs: &DesignInputs,
        state: &CoupledState,
    ) -> Result<Linearisation, CoupleError> {
        let flow = self.flow(inputs);
        let (x, gamma) = (&state.vertices, &state.gamma);
        let mut stats = AdjointStats::default();
        let lu = self.lu(x, &flow, &mut stats)?;
        let beam = LinearBeamSolver::new(&state.beam)?;
        stats.factorisations += 1;
        let forces = self
            .aero
            .forces(x, gamma, &flow, ForceModel::KuttaJoukowski)?;
        let operator = if self.aero.n_panels() <= self.dense_jacobian_max_panels {
            let residual_rows = self.aero.tangency_residual_jacobian(x, gamma, &flow)?;
            let force_rows =
                self.aero
                    .forces_jacobian(x, gamma, &flow, ForceModel::KuttaJoukowski)?;
            stats.jacobian_rows += residual_rows.len() + force_rows.len();
            let structural = self.structural_system(
                &inputs.base,
                &state.beam.nodes,
                &lu,
                &beam,
                &residual_rows,
                &force_rows,
                &mut stats,
            )?;
            AdjointOperator::Direct {
                residual_rows,
                force_rows,
                structural,
            }
        } else {
            AdjointOperator::Iterative
        };
        Ok(Linearisation {
            lu,
            beam,
            forces,
            operator,
            stats,
        })
    }

    /// The factored structural system I + K⁻¹ Zᵀ of the direct adjoint, Z = T ((∂f/∂Γ) A⁻¹ P
    /// − (∂f/∂X) H), P = (∂R_a/∂X) H (module documentation), from the dense rows.
    #[allow(clippy::too_many_arguments)]
    fn structural_system(
        &self,
        base: &[Vec3],
        nodes: &[Vec3],
        lu: &PartialPivLu<f64>,
        beam: &LinearBeamSolver,
        residual_rows: &[FlowGradient],
        force_rows: &[FlowGradient],
        stats: &mut AdjointStats,
    ) -> Result<PartialPivLu<f64>, CoupleError> {
        let links = self.map.links();
        let n = self.aero.n_panels();
        let n_dof = 6 * nodes.len();
        let nn = nodes.len();
        // Hᵀ of each row's vertex gradient (the rows of P and of (∂f/∂X) H): node j of column
        // j takes (g_v, (x₀_v − X_j) × g_v), as `ColumnLinks::link_transpose`.
        let vertex_arms: Vec<Vec3> = base
            .iter()
            .enumerate()
            .map(|(v, x)| x - nodes[v % nn])
            .collect();
        let projected = |rows: &[FlowGradient]| {
            let mut m = vec![0.0; rows.len() * n_dof];
            for (row, out) in rows.iter().zip(m.chunks_mut(n_dof)) {
                for (v, g) in row.vertices.iter().enumerate() {
                    let j = v % nn;
                    let moment = vertex_arms[v].cross(g);
                    for c in 0..3 {
                        out[6 * j + c] += g[c];
                        out[6 * j + 3 + c] += moment[c];
                    }
                }
            }
            Mat::from_fn(rows.len(), n_dof, |r, c| m[r * n_dof + c])
        };
        // T M for a 3N-row matrix M given by `entry(row, column)` (row 3k + c: component c of
        // panel k's force), panel by panel: half of panel k's force goes to each end point of
        // its bound vortex and through its rigid link to that edge's node, as
        // `ColumnLinks::lattice_loads`.
        let arms = links.bound_arms(base, nodes);
        let transfer = |width: usize, entry: &dyn Fn(usize, usize) -> f64| -> Mat<f64> {
            let mut out = Mat::<f64>::zeros(n_dof, width);
            for (k, (cols, arm)) in arms.iter().enumerate() {
                for col in 0..width {
                    let half = 0.5
                        * Vec3::new(
                            entry(3 * k, col),
                            entry(3 * k + 1, col),
                            entry(3 * k + 2, col),
                        );
                    for (node, arm) in cols.iter().zip(arm) {
                        let moment = arm.cross(&half);
                        for c in 0..3 {
                            out[(6 * node + c, col)] += half[c];
                            out[(6 * node + 3 + c, col)] += moment[c];
                        }
                    }
                }
            }
            out
        };
        // A⁻¹ P.
        let mut ainv_p = projected(residual_rows);
        lu.solve_in_place(ainv_p.as_mut());
        stats.aero_solves += n_dof;
        // Z = G A⁻¹ P − T (∂f/∂X) H, G = T ∂f/∂Γ (6 n_nodes × N).
        let g = transfer(n, &|r, m| force_rows[r].gamma[m]);
        let fxh = projected(force_rows);
        let z = &g * &ainv_p - transfer(n_dof, &|r, j| fxh[(r, j)]);
        // Column i of Zᵀ is row i of Z, as a load case; K⁻¹ of each is column i of K⁻¹ Zᵀ.
        let cases: Vec<NodalLoads> = (0..n_dof)
            .map(|i| loads_from_vec(&(0..n_dof).map(|r| z[(i, r)]).collect::<Vec<_>>()))
            .collect();
        let solved = beam.solve_many(&cases)?;
        stats.structural_solves += n_dof;
        let mut system = Mat::<f64>::identity(n_dof, n_dof);
        for (i, d) in solved.iter().enumerate() {
            for (r, x) in to_vec(d).into_iter().enumerate() {
                system[(r, i)] += x;
            }
        }
        stats.factorisations += 1;
        Ok(system.partial_piv_lu())
    }

    /// [`Self::total_derivatives`] with a linearisation of this state from [`Self::linearise`]
    /// (build it once and pass it to every function's call).
    pub fn total_derivatives_with(
        &self,
        function: AdjointFunction,
        inputs: &DesignInputs,
        state: &CoupledState,
        lin: &Linearisation,
    ) -> Result<TotalDerivatives, CoupleError> {
        let flow = self.flow(inputs);
        let beam = &state.beam;
        let nodes = &beam.nodes;
        let base = &inputs.base;
        let links = self.map.links();
        let fp = self.function_partials(function, inputs, state, Some(lin))?;
        // ∂F/∂u including the aerodynamic part through X = X₀ + H u.
        let fu_x = loads_vec(&links.link_transpose(base, nodes, &fp.aero.vertices));
        let rhs_u: Vec<f64> = fp.u.iter().zip(&fu_x).map(|(a, b)| a + b).collect();
        let mut adjoint = AdjointLoop {
            residual: self,
            base,
            nodes,
            x: &state.vertices,
            gamma: &state.gamma,
            flow: &flow,
            lin,
            fp: &fp,
            rhs_u: &rhs_u,
            stats: fp.stats,
        };
        let (psi_s, status) = match &lin.operator {
            AdjointOperator::Direct {
                residual_rows,
                structural,
                ..
            } => {
                // ψ_s = (I + K⁻¹ Zᵀ)⁻¹ K⁻¹ (∂F/∂u − Pᵀ A⁻ᵀ ∂F/∂Γ).
                let y = Self::aero_solve(&lin.lu, &fp.aero.gamma, true, &mut adjoint.stats)?;
                let ry = FlowGradient::weighted_sum(residual_rows, |k| y[k])
                    .ok_or_else(AdjointLoop::no_rows)?;
                adjoint.stats.jacobian_products += 1;
                let py = loads_vec(&links.link_transpose(base, nodes, &ry.vertices));
                let b: Vec<f64> = rhs_u.iter().zip(&py).map(|(a, p)| a - p).collect();
                let kb = lin.beam.solve(&loads_from_vec(&b))?;
                adjoint.stats.structural_solves += 1;
                let mut psi = Mat::from_fn(b.len(), 1, |i, _| to_vec(&kb)[i]);
                structural.solve_in_place(psi.as_mut());
                let psi: Vec<f64> = (0..b.len()).map(|i| psi[(i, 0)]).collect();
                if psi.iter().any(|v| !v.is_finite()) {
                    return Err(CoupleError::OutOfRange {
                        quantity: "structural adjoint system".into(),
                        value: f64::NAN,
                        range: "non-singular (a statically unstable equilibrium?)".into(),
                    });
                }
                (psi, CouplingStatus::Converged)
            }
            AdjointOperator::Iterative => {
                let solution = solve_gauss_seidel_aitken(
                    &mut adjoint,
                    &vec![0.0; rhs_u.len()],
                    &self.loop_settings(),
                )?;
                (solution.u, solution.status)
            }
        };
        // Final consistent pass: ψ_a and the force term for the final ψ_s.
        let psi_nodes = from_vec(&psi_s);
        let (_, rvjp, fvjp) = adjoint.aero_adjoint(&psi_s)?;
        let stats = adjoint.stats;

        // dF/dx = ∂F/∂x − ψ_aᵀ ∂R_a/∂x − ψ_sᵀ ∂R_s/∂x, with R_s = K u − T f − W.
        let n_v = base.len();
        let n_el = beam.elements.len();
        // Vertex gradient of the X-dependent terms: g_X = ∂F/∂X − ψ_aᵀ∂R_a/∂X + λᵀ ∂f/∂X.
        let g_x: Vec<Vec3> = (0..n_v)
            .map(|v| fp.aero.vertices[v] - rvjp.vertices[v] + fvjp.vertices[v])
            .collect();
        let mut g_x0 = g_x.clone();
        let mut g_nodes = fp.nodes.clone();
        links.link_geometry_vjp(&state.displacement, &g_x, &mut g_x0, &mut g_nodes);
        links.loads_geometry_vjp(&lin.forces, &psi_nodes, &mut g_x0, &mut g_nodes);
        let dku = stiffness_vjp(beam, &state.displacement, &psi_nodes)?;
        let dw = gravity_loads_vjp(beam, self.gravity, &loads_from_vec(&psi_s))?;
        let mut g_radius = fp.radius.clone();
        for (g, (k, w)) in g_radius.iter_mut().zip(dku.radius.iter().zip(&dw.radius)) {
            *g += w - k;
        }
        for (g, (k, w)) in g_nodes.iter_mut().zip(dku.nodes.iter().zip(&dw.nodes)) {
            *g += w - k;
        }
        self.map.chain(
            base,
            &self.thickness_to_chord,
            &g_nodes,
            &g_radius,
            &mut g_x0,
        );
        let speed = fp.aero.speed - rvjp.speed + fvjp.speed;
        Ok(TotalDerivatives {
            alpha: fp.aero.alpha - rvjp.alpha + fvjp.alpha,
            speed,
            thickness: (0..n_el)
                .map(|e| fp.thickness[e] - dku.thickness[e] + dw.thickness[e])
                .collect(),
            base_vertices: g_x0,
            status,
            stats,
        })
    }
}

/// Explicit partials of one function.
struct FunctionPartials {
    /// Work of computing them.
    stats: AdjointStats,
    aero: FlowGradient,
    u: Vec<f64>,
    thickness: Vec<f64>,
    nodes: Vec<Vec3>,
    radius: Vec<f64>,
}

impl FunctionPartials {
    fn zeros(n_panels: usize, n_vertices: usize, n_nodes: usize, n_elements: usize) -> Self {
        Self {
            stats: AdjointStats::default(),
            aero: FlowGradient {
                gamma: vec![0.0; n_panels],
                vertices: vec![Vec3::zeros(); n_vertices],
                alpha: 0.0,
                speed: 0.0,
            },
            u: vec![0.0; 6 * n_nodes],
            thickness: vec![0.0; n_elements],
            nodes: vec![Vec3::zeros(); n_nodes],
            radius: vec![0.0; n_elements],
        }
    }
}

/// The linearisation of the coupled residual at one state ([`CoupledResidual::linearise`]).
pub struct Linearisation {
    lu: PartialPivLu<f64>,
    beam: LinearBeamSolver,
    forces: Vec<Vec3>,
    operator: AdjointOperator,
    /// Work of building it.
    pub stats: AdjointStats,
}

/// How the adjoint system is solved (module documentation).
enum AdjointOperator {
    /// Dense rows and the factored structural system.
    Direct {
        /// Row k: ∂R_a,k/∂(Γ, X, α, U).
        residual_rows: Vec<FlowGradient>,
        /// Row 3k + c: ∂f_k,c/∂(Γ, X, α, U).
        force_rows: Vec<FlowGradient>,
        /// LU of I + K⁻¹ Zᵀ.
        structural: PartialPivLu<f64>,
    },
    /// Reverse sweeps inside block Gauss–Seidel.
    Iterative,
}

impl Linearisation {
    /// Whether the adjoint is solved directly with the dense Jacobians (else iteratively
    /// with reverse sweeps).
    pub fn is_direct(&self) -> bool {
        matches!(self.operator, AdjointOperator::Direct { .. })
    }

    fn rows(&self) -> Option<(&[FlowGradient], &[FlowGradient])> {
        match &self.operator {
            AdjointOperator::Direct {
                residual_rows,
                force_rows,
                ..
            } => Some((residual_rows, force_rows)),
            AdjointOperator::Iterative => None,
        }
    }
}

/// The adjoint loop ψ_s ↦ K⁻¹ (∂F/∂u − Hᵀ (∂R_a/∂X)ᵀ ψ_a + Hᵀ (∂f/∂X)ᵀ λ(ψ_s)) with
/// ψ_a = A⁻ᵀ (∂F/∂Γ + (∂f/∂Γ)ᵀ λ(ψ_s)): linear, with the primal loop's Jacobian transposed.
struct AdjointLoop<'a> {
    residual: &'a CoupledResidual,
    base: &'a [Vec3],
    nodes: &'a [Vec3],
    x: &'a [Vec3],
    gamma: &'a [f64],
    flow: &'a CompressibleFlow,
    lin: &'a Linearisation,
    fp: &'a FunctionPartials,
    rhs_u: &'a [f64],
    stats: AdjointStats,
}

impl AdjointLoop<'_> {
    fn no_rows() -> CoupleError {
        CoupleError::OutOfRange {
            quantity: "rows of the dense Jacobian".into(),
            value: 0.0,
            range: "at least one panel".into(),
        }
    }

    /// For the structural adjoint ψ_s: λ(ψ_s), λᵀ ∂f/∂(·), ψ_a = A⁻ᵀ (∂F/∂Γ + λᵀ ∂f/∂Γ) and
    /// ψ_aᵀ ∂R_a/∂(·), from the dense Jacobians or by reverse sweeps.
    fn aero_adjoint(
        &mut self,
        psi_s: &[f64],
    ) -> Result<(Vec<f64>, FlowGradient, FlowGradient), CoupleError> {
        let r = self.residual;
        let (x, gamma, flow) = (self.x, self.gamma, self.flow);
        let lambda = r
            .map
            .links()
            .load_weights(self.base, self.nodes, &from_vec(psi_s));
        let rows = self.lin.rows();
        let fvjp = match rows {
            Some((_, force_rows)) => {
                self.stats.jacobian_products += 1;
                FlowGradient::weighted_sum(force_rows, |q| lambda[q / 3][q % 3])
                    .ok_or_else(Self::no_rows)?
            }
            None => {
                self.stats.reverse_sweeps += 1;
                r.aero
                    .forces_vjp(x, gamma, flow, ForceModel::KuttaJoukowski, &lambda)?
            }
        };
        let rhs_a: Vec<f64> = (0..self.fp.aero.gamma.len())
            .map(|k| self.fp.aero.gamma[k] + fvjp.gamma[k])
            .collect();
        let psi_a = CoupledResidual::aero_solve(&self.lin.lu, &rhs_a, true, &mut self.stats)?;
        let rvjp = match rows {
            Some((residual_rows, _)) => {
                self.stats.jacobian_products += 1;
                FlowGradient::weighted_sum(residual_rows, |k| psi_a[k]).ok_or_else(Self::no_rows)?
            }
            None => {
                self.stats.reverse_sweeps += 1;
                r.aero.tangency_residual_vjp(x, gamma, flow, &psi_a)?
            }
        };
        Ok((psi_a, rvjp, fvjp))
    }
}

impl FixedPointMap for AdjointLoop<'_> {
    type Error = CoupleError;
    fn apply(&mut self, psi_s: &[f64]) -> Result<Vec<f64>, CoupleError> {
        self.stats.iterations += 1;
        let (_, rvjp, fvjp) = self.aero_adjoint(psi_s)?;
        let r = self.residual;
        let a_u = loads_vec(
            &r.map
                .links()
                .link_transpose(self.base, self.nodes, &rvjp.vertices),
        );
        let f_u = loads_vec(
            &r.map
                .links()
                .link_transpose(self.base, self.nodes, &fvjp.vertices),
        );
        let rhs: Vec<f64> = (0..self.rhs_u.len())
            .map(|i| self.rhs_u[i] - a_u[i] + f_u[i])
            .collect();
        self.stats.structural_solves += 1;
        Ok(to_vec(&self.lin.beam.solve(&loads_from_vec(&rhs))?))
    }
}
