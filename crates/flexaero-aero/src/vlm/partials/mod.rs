//! Residual form of the vortex lattice and its exact partial derivatives, for the coupled
//! adjoint.
//!
//! **Residual.** For one surface with mesh vertices X (the [`crate::vlm`] discretisation:
//! rings on the quarter-chord lines, collocation at three-quarter chord, normals from the
//! panel diagonals, a horseshoe wake along V∞, the mirror image for a symmetric mesh) the
//! flow-tangency residual is
//!
//! R_a,k(Γ, X, α, U) = n_k(X) · V∞(α, U) + n_eff,k · Σ_m Γ_m v'_m(S(P_k(X)); S(X), d'(α, β))
//!                   = (A Γ − b)_k,
//!
//! with v'_m the velocity per unit circulation of ring m (Biot–Savart, Katz & Plotkin,
//! *Low-Speed Aerodynamics*, 2nd ed., 2001, eq. 10.115, and its semi-infinite limit),
//! V∞ = U (cos α, 0, sin α), and the Prandtl–Glauert transformation of the production solver
//! ([`crate::vlm`] module documentation; Drela & Youngren, *AVL 3.36 User Primer*, 2017):
//! the lattice is evaluated in the stretched frame S(p) = (p_x/β, p_y, p_z), β = √(1 − M²),
//! the wake direction is d' = S(V̂∞)/|S(V̂∞)|, the effective normal is
//! n_eff = (n_x/β, n_y, n_z), and the physical induced velocity is T v' = (v'_x/β, v'_y, v'_z).
//! The Mach number is fixed or follows the speed, M = U/a ([`MachNumber`]), so that
//! dβ/dU = −M (dM/dU)/β enters every derivative with respect to U.
//!
//! **Values are the production functions.** The residual, the influence matrix, Γ, the
//! induced velocities, the forces and the Trefftz drag are evaluated by the production
//! kernels ([`crate::vlm::lattice::Lattice`], [`crate::vlm::aic::assemble_aic_into`],
//! [`crate::vlm::aic::bound_velocities_into`], [`crate::vlm::forces::panel_forces_into`],
//! [`crate::vlm::trefftz::trefftz_drag`]) with the default [`crate::VlmSettings`] (those of
//! `flexaero::study::run_static`), so the functions differentiated here are the analysis.
//! The reverse sweeps differentiate the same formulas with the regularising core left out
//! (δ = 0): the production core ε = 1e-7 changes every kernel by O(ε²) ≈ 1e-14 relative
//! (collocation points and bound midpoints never lie on another vortex segment). On the
//! extension of a segment's line (the collinear bound segments of a straight, flat wing)
//! the velocity is zero but its gradient is not; the sweep uses the first-order expansion
//! there (see `segment_kernel`), the δ → 0 limit of the production function (whose exact
//! derivative is flattened to zero within ≈ ε ℓ of the line, a band no finite-difference
//! step resolves). Measured against central differences of the production functions: ≈ 1e-9
//! relative to the force scale, ≈ 2e-7 relative on ∂D_near-field/∂X (a quantity 100× smaller
//! than the forces it is the difference of); 0 with ε = 0.
//!
//! **Forces** ([`ForceModel`]): Kutta–Joukowski on the bound segments,
//! f_k = ρ (V∞ + T v'(S(m_k))) × l_k Γnet_k, Γnet_k = Γ_k − Γ_(k−ns) (Katz & Plotkin eq. 12.25
//! generalised to the local velocity, as [`crate::vlm::forces::panel_forces_into`]), with the
//! induced velocity at the bound midpoint m_k from every ring and its mirror image, the
//! panel's own bound segment left out (its contribution on its own line is zero); or the
//! free-stream part only, f_k = ρ V∞ × l_k Γnet_k.
//!
//! **Trefftz plane** ([`VlmResidual::trefftz_drag`]): the production
//! [`crate::vlm::trefftz::trefftz_drag`] as a function of (Γ, X, α).
//!
//! **Partials.** `∂R_a/∂Γ = A` ([`VlmResidual::influence_matrix`]); vector–Jacobian
//! products ψᵀ ∂R_a/∂(Γ, X, α, U) ([`VlmResidual::tangency_residual_vjp`]) by one reverse
//! sweep per evaluation point over the unique segments of the lattice (spanwise, chordwise,
//! legs) with their net circulations, O(N²) like the assembly (rayon over a fixed number of
//! row chunks, summed in chunk order, so results are deterministic and independent of the
//! thread count), with the analytic gradients of the segment and semi-infinite kernels with
//! respect to the evaluation point, the end points and the wake direction, of the stretching
//! with respect to β, and of the normal n = c/|c|, c = (X₁₁ − X₀₀) × (X₀₁ − X₁₀); the same for
//! the weighted panel forces Σ_k w_k · f_k ([`VlmResidual::forces_vjp`]), the wind-axis
//! lift and near-field drag, and the Trefftz drag. Measured on the 2-core development machine
//! (other builds running, so ±50 %): 320 panels (40 × 8, symmetric) ≈ 12–17 ms per VJP,
//! 1000 panels (100 × 10) ≈ 200 ms, against a production solve of ≈ 3 ms and ≈ 33 ms.
//!
//! The first slice's incompressible, free-stream-force functions ([`VlmResidual::aic`],
//! [`VlmResidual::residual`], [`VlmResidual::residual_vjp`],
//! [`VlmResidual::panel_forces`], [`VlmResidual::force_vjp`],
//! [`VlmResidual::lift`], [`VlmResidual::lift_gradient`]) remain as thin wrappers
//! (M = 0, [`ForceModel::FreeStream`]).

mod forces;
mod sweep;
#[cfg(test)]
mod tests;
mod trefftz;

use flexaero_core::Vec3;
use flexaero_geom::SurfaceMesh;
use rayon::prelude::*;

use super::aic::{KernelScratch, assemble_aic_into};
use super::biot_savart::ON_LINE_SIN_SQ;
use super::lattice::Lattice;
use crate::{AeroError, FreeStream, VlmSettings};

/// Symmetric, incompressible free stream of the residual model (the first slice's flow; see
/// [`CompressibleFlow`] for Mach number and speed derivatives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualFlow {
    /// Speed U \[m/s\], > 0.
    pub speed: f64,
    /// Angle of attack α \[rad\], |α| < π/2; V∞ = U (cos α, 0, sin α).
    pub alpha: f64,
    /// Air density ρ \[kg/m³\], > 0.
    pub density: f64,
}

impl ResidualFlow {
    /// V∞ = U (cos α, 0, sin α) \[m/s\].
    pub fn velocity(&self) -> Vec3 {
        self.speed * Vec3::new(self.alpha.cos(), 0.0, self.alpha.sin())
    }
    /// ∂V∞/∂α = U (−sin α, 0, cos α).
    pub fn velocity_alpha(&self) -> Vec3 {
        self.speed * Vec3::new(-self.alpha.sin(), 0.0, self.alpha.cos())
    }
    /// Lift direction L̂ = (−sin α, 0, cos α) (normal to V∞ in the x–z plane).
    pub fn lift_direction(&self) -> Vec3 {
        Vec3::new(-self.alpha.sin(), 0.0, self.alpha.cos())
    }
    /// q = ½ ρ U² \[Pa\].
    pub fn dynamic_pressure(&self) -> f64 {
        0.5 * self.density * self.speed * self.speed
    }
    /// This flow with a Mach number model ([`MachNumber::Fixed`] or
    /// [`MachNumber::FromSpeed`]).
    pub fn with_mach(self, mach: MachNumber) -> CompressibleFlow {
        CompressibleFlow {
            speed: self.speed,
            alpha: self.alpha,
            density: self.density,
            mach,
        }
    }
    /// This flow with M = U/a following the speed (a = `speed_of_sound` \[m/s\]).
    pub fn with_speed_of_sound(self, speed_of_sound: f64) -> CompressibleFlow {
        self.with_mach(MachNumber::FromSpeed { speed_of_sound })
    }
}

/// How the free-stream Mach number is obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MachNumber {
    /// A fixed Mach number M \[-\], 0 ≤ M < 0.7, independent of U (dM/dU = 0).
    Fixed(f64),
    /// M = U/a with the speed of sound a \[m/s\] > 0 (dM/dU = 1/a); U/a < 0.7.
    FromSpeed {
        /// Speed of sound a \[m/s\].
        speed_of_sound: f64,
    },
}

/// Symmetric free stream of the residual model with the Mach number of the Prandtl–Glauert
/// transformation (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompressibleFlow {
    /// Speed U \[m/s\], > 0.
    pub speed: f64,
    /// Angle of attack α \[rad\], |α| < π/2; V∞ = U (cos α, 0, sin α).
    pub alpha: f64,
    /// Air density ρ \[kg/m³\], > 0.
    pub density: f64,
    /// Mach number model.
    pub mach: MachNumber,
}

impl From<ResidualFlow> for CompressibleFlow {
    /// The incompressible flow (M = 0 fixed).
    fn from(f: ResidualFlow) -> Self {
        f.with_mach(MachNumber::Fixed(0.0))
    }
}

impl CompressibleFlow {
    /// Mach number M \[-\].
    pub fn mach(&self) -> f64 {
        match self.mach {
            MachNumber::Fixed(m) => m,
            MachNumber::FromSpeed { speed_of_sound } => self.speed / speed_of_sound,
        }
    }
    /// dM/dU \[s/m\]: 0 for a fixed Mach number, 1/a when M = U/a.
    pub fn mach_speed_derivative(&self) -> f64 {
        match self.mach {
            MachNumber::Fixed(_) => 0.0,
            MachNumber::FromSpeed { speed_of_sound } => 1.0 / speed_of_sound,
        }
    }
    /// Prandtl–Glauert factor β = √(1 − M²).
    pub fn beta(&self) -> f64 {
        let m = self.mach();
        (1.0 - m * m).sqrt()
    }
    /// dβ/dU = −M (dM/dU)/β \[s/m\].
    pub fn beta_speed_derivative(&self) -> f64 {
        -self.mach() * self.mach_speed_derivative() / self.beta()
    }
    /// V∞ = U (cos α, 0, sin α) \[m/s\].
    pub fn velocity(&self) -> Vec3 {
        self.speed * self.drag_direction()
    }
    /// ∂V∞/∂α = U (−sin α, 0, cos α).
    pub fn velocity_alpha(&self) -> Vec3 {
        self.speed * self.lift_direction()
    }
    /// Drag direction D̂ = V̂∞ = (cos α, 0, sin α) (= ∂V∞/∂U).
    pub fn drag_direction(&self) -> Vec3 {
        Vec3::new(self.alpha.cos(), 0.0, self.alpha.sin())
    }
    /// Lift direction L̂ = (−sin α, 0, cos α) = ∂D̂/∂α; ∂L̂/∂α = −D̂.
    pub fn lift_direction(&self) -> Vec3 {
        Vec3::new(-self.alpha.sin(), 0.0, self.alpha.cos())
    }
    /// q = ½ ρ U² \[Pa\].
    pub fn dynamic_pressure(&self) -> f64 {
        0.5 * self.density * self.speed * self.speed
    }
    /// The production solver's free stream of this flow (zero sideslip).
    pub fn free_stream(&self) -> FreeStream {
        FreeStream::from_angles(self.speed, self.alpha, 0.0, self.density, self.mach())
    }
    /// The incompressible part (speed, α, ρ).
    pub fn residual_flow(&self) -> ResidualFlow {
        ResidualFlow {
            speed: self.speed,
            alpha: self.alpha,
            density: self.density,
        }
    }

    fn validate(&self) -> Result<(), AeroError> {
        let bad = |quantity: &str, value: f64, range| {
            Err(AeroError::OutOfRange {
                quantity: quantity.to_string(),
                value,
                range,
            })
        };
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return bad("speed [m/s]", self.speed, "finite and > 0");
        }
        if !(self.alpha.is_finite() && self.alpha.abs() < std::f64::consts::FRAC_PI_2) {
            return bad("alpha [rad]", self.alpha, "|alpha| < pi/2");
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return bad("density [kg/m^3]", self.density, "finite and > 0");
        }
        if let MachNumber::FromSpeed { speed_of_sound } = self.mach
            && !(speed_of_sound.is_finite() && speed_of_sound > 0.0)
        {
            return bad("speed of sound [m/s]", speed_of_sound, "finite and > 0");
        }
        let m = self.mach();
        if !(0.0..0.7).contains(&m) {
            return bad("mach", m, "0 <= M < 0.7 (Prandtl-Glauert)");
        }
        Ok(())
    }
}

/// Gradient of a scalar (ψᵀR, a force functional, the lift) with respect to the circulations,
/// the mesh vertices and α (the first slice's type; [`FlowGradient`] adds the speed).
#[derive(Debug, Clone, PartialEq)]
pub struct VlmGradient {
    /// ∂/∂Γ_k, panel order.
    pub gamma: Vec<f64>,
    /// ∂/∂X_v \[per m\], vertex order of [`SurfaceMesh::vertices`].
    pub vertices: Vec<Vec3>,
    /// ∂/∂α \[per rad\].
    pub alpha: f64,
}

/// Gradient of a scalar with respect to the circulations, the mesh vertices, α and the
/// speed U (including U through M = U/a and β when the Mach number follows the speed).
#[derive(Debug, Clone, PartialEq)]
pub struct FlowGradient {
    /// ∂/∂Γ_k, panel order.
    pub gamma: Vec<f64>,
    /// ∂/∂X_v \[per m\], vertex order of [`SurfaceMesh::vertices`].
    pub vertices: Vec<Vec3>,
    /// ∂/∂α \[per rad\].
    pub alpha: f64,
    /// ∂/∂U \[per (m/s)\].
    pub speed: f64,
}

impl From<FlowGradient> for VlmGradient {
    /// Drops the speed component.
    fn from(g: FlowGradient) -> Self {
        Self {
            gamma: g.gamma,
            vertices: g.vertices,
            alpha: g.alpha,
        }
    }
}

impl FlowGradient {
    /// Σ_r seed(r) · `rows[r]`: the vector–Jacobian product of row-wise Jacobians
    /// ([`VlmResidual::tangency_residual_jacobian`], [`VlmResidual::forces_jacobian`])
    /// with the seed vector, as dense products. `None` for no rows.
    pub fn weighted_sum(rows: &[FlowGradient], seed: impl Fn(usize) -> f64) -> Option<Self> {
        let first = rows.first()?;
        let mut out = Self::zeros(first.gamma.len(), first.vertices.len());
        for (r, row) in rows.iter().enumerate() {
            let s = seed(r);
            if s == 0.0 {
                continue;
            }
            out.gamma
                .iter_mut()
                .zip(&row.gamma)
                .for_each(|(o, g)| *o += s * g);
            out.vertices
                .iter_mut()
                .zip(&row.vertices)
                .for_each(|(o, g)| *o += s * g);
            out.alpha += s * row.alpha;
            out.speed += s * row.speed;
        }
        Some(out)
    }

    fn zeros(n_panels: usize, n_vertices: usize) -> Self {
        Self {
            gamma: vec![0.0; n_panels],
            vertices: vec![Vec3::zeros(); n_vertices],
            alpha: 0.0,
            speed: 0.0,
        }
    }
    /// self ← a·self.
    fn scale(&mut self, a: f64) {
        self.gamma.iter_mut().for_each(|s| *s *= a);
        self.vertices.iter_mut().for_each(|s| *s *= a);
        self.alpha *= a;
        self.speed *= a;
    }
}

/// Which Kutta–Joukowski velocity the panel forces use (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceModel {
    /// f_k = ρ V∞ × l_k Γnet_k (the first slice's model).
    FreeStream,
    /// f_k = ρ (V∞ + v_ind(m_k)) × l_k Γnet_k, exactly as the production solver.
    KuttaJoukowski,
}

/// The residual model of one surface (topology only; vertices are passed to every call).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VlmResidual {
    /// Chordwise nodes.
    pub n_chord_nodes: usize,
    /// Spanwise nodes.
    pub n_span_nodes: usize,
    /// Half-span model mirrored about y = 0.
    pub symmetric: bool,
}

/// Derived geometry at one flow: ring vertices (physical and stretched), collocation points
/// and bound midpoints (stretched), normals, wake direction.
struct Geometry {
    beta: f64,
    ring: Vec<Vec3>,
    ring_s: Vec<Vec3>,
    /// The stretched ring vertices by component (for the sweep's vectorised loops).
    ring_s_soa: [Vec<f64>; 3],
    colloc_s: Vec<Vec3>,
    mid_s: Vec<Vec3>,
    normal: Vec<Vec3>,
    normal_eff: Vec<Vec3>,
    /// Unnormalised normal c = d1 × d2 and its diagonals.
    cross: Vec<(Vec3, Vec3, Vec3)>,
    /// Unit wake direction d' in the stretched frame and |S(V̂∞)|.
    wake: Vec3,
    wake_norm: f64,
}

/// Reverse-mode seeds (adjoints) of the derived geometry and flow quantities.
#[derive(Clone)]
struct Seeds {
    gamma: Vec<f64>,
    /// Seeds of the unique-segment strengths (see [`sweep::Strengths`]).
    span: Vec<f64>,
    chord: Vec<f64>,
    leg: Vec<f64>,
    /// Scratch of the sweep (not a seed).
    scratch: sweep::SweepScratch,
    ring: Vec<Vec3>,
    /// Seeds of the stretched ring vertices, by component.
    ring_sx: Vec<f64>,
    ring_sy: Vec<f64>,
    ring_sz: Vec<f64>,
    colloc_s: Vec<Vec3>,
    mid_s: Vec<Vec3>,
    normal: Vec<Vec3>,
    normal_eff: Vec<Vec3>,
    wake: Vec3,
    velocity: Vec3,
    beta: f64,
    alpha: f64,
}

impl Seeds {
    fn zeros(n_panels: usize, n_ring: usize, n_span_nodes: usize) -> Self {
        let n_chord = n_ring / n_span_nodes - 1;
        Self {
            gamma: vec![0.0; n_panels],
            span: vec![0.0; n_panels],
            chord: vec![0.0; n_chord * n_span_nodes],
            leg: vec![0.0; n_span_nodes],
            scratch: sweep::SweepScratch::default(),
            ring: vec![Vec3::zeros(); n_ring],
            ring_sx: vec![0.0; n_ring],
            ring_sy: vec![0.0; n_ring],
            ring_sz: vec![0.0; n_ring],
            colloc_s: vec![Vec3::zeros(); n_panels],
            mid_s: vec![Vec3::zeros(); n_panels],
            normal: vec![Vec3::zeros(); n_panels],
            normal_eff: vec![Vec3::zeros(); n_panels],
            wake: Vec3::zeros(),
            velocity: Vec3::zeros(),
            beta: 0.0,
            alpha: 0.0,
        }
    }
    fn add(&mut self, o: &Seeds) {
        fn addv(a: &mut [Vec3], b: &[Vec3]) {
            a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
        }
        fn adds(a: &mut [f64], b: &[f64]) {
            a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
        }
        adds(&mut self.gamma, &o.gamma);
        adds(&mut self.span, &o.span);
        adds(&mut self.chord, &o.chord);
        adds(&mut self.leg, &o.leg);
        addv(&mut self.ring, &o.ring);
        adds(&mut self.ring_sx, &o.ring_sx);
        adds(&mut self.ring_sy, &o.ring_sy);
        adds(&mut self.ring_sz, &o.ring_sz);
        addv(&mut self.colloc_s, &o.colloc_s);
        addv(&mut self.mid_s, &o.mid_s);
        addv(&mut self.normal, &o.normal);
        addv(&mut self.normal_eff, &o.normal_eff);
        self.wake += o.wake;
        self.velocity += o.velocity;
        self.beta += o.beta;
        self.alpha += o.alpha;
    }
}

/// Fixed number of row chunks of the parallel loops (independent of the thread count, so the
/// order of the floating-point sums, and hence the result, is the same on every machine).
const CHUNKS: usize = 16;
/// Below this many rows the loops run on the calling thread.
const SEQUENTIAL_BELOW: usize = 64;

/// A ring vertex relative to the evaluation point, r = P − A, with |r| and 1/|r|.
#[derive(Debug, Clone, Copy)]
pub(super) struct Relative {
    /// r = P − A.
    pub r: Vec3,
    /// |r|.
    pub norm: f64,
    /// 1/|r| (infinite at r = 0, where the kernels return zero).
    pub inv_norm: f64,
}

impl Relative {
    /// r with its norm and inverse norm.
    #[cfg(test)]
    pub fn new(r: Vec3) -> Self {
        let norm = r.norm();
        Self {
            r,
            norm,
            inv_norm: 1.0 / norm,
        }
    }
}

/// The velocity of one vortex segment per unit circulation (times 4π) at a point and the
/// gradient of w·v with respect to the segment's two relative positions, as a linear map of
/// the seed w: ∂(w·v)/∂r₁ = q₁ × w + p₁ (c·w), ∂(w·v)/∂r₂ = q₂ × w + p₂ (c·w). The map is
/// built once per (point, segment) and applied to any number of seeds (one per adjoint row:
/// the three force components of a bound midpoint share one sweep).
#[derive(Debug, Clone, Copy)]
pub(super) struct KernelGradient {
    /// Velocity per unit circulation times 4π.
    pub v: Vec3,
    c: Vec3,
    q1: Vec3,
    p1: Vec3,
    q2: Vec3,
    p2: Vec3,
}

impl KernelGradient {
    pub(super) const ZERO: Self = Self {
        v: Vec3::new(0.0, 0.0, 0.0),
        c: Vec3::new(0.0, 0.0, 0.0),
        q1: Vec3::new(0.0, 0.0, 0.0),
        p1: Vec3::new(0.0, 0.0, 0.0),
        q2: Vec3::new(0.0, 0.0, 0.0),
        p2: Vec3::new(0.0, 0.0, 0.0),
    };

    /// v, c, q1, p1, q2, p2.
    pub(super) fn parts(&self) -> [Vec3; 6] {
        [self.v, self.c, self.q1, self.p1, self.q2, self.p2]
    }

    /// (∂(w·v)/∂r₁, ∂(w·v)/∂r₂) for the seed w.
    #[inline(always)]
    pub fn apply(&self, w: Vec3) -> (Vec3, Vec3) {
        let wc = self.c.dot(&w);
        (
            self.q1.cross(&w) + self.p1 * wc,
            self.q2.cross(&w) + self.p2 * wc,
        )
    }
}

/// Velocity per unit circulation times 4π of segment A→B at P, δ = 0 (Katz & Plotkin
/// eq. 10.115) and the gradients of w·v with respect to r1 = P − A and r2 = P − B:
/// ∂(w·c)/∂r1 = r2 × w, ∂(w·c)/∂r2 = w × r1, ∂|c|²/∂r1 = 2 r2 × c, ∂|c|²/∂r2 = 2 c × r1,
/// ∂D/∂r1 = r1/|r1| − r2/|r2| − r2/|r1| + (r1·r2) r1/|r1|³ (and symmetrically), with
/// c = r1 × r2, D = (r1 − r2)·(r1/|r1| − r2/|r2|), v = c D/|c|²; so, with a = D/|c|²,
/// ∂(w·v)/∂r1 = a r2 × w + (∂D/∂r1/|c|² − 2 a (r2 × c)/|c|²)(c·w) and
/// ∂(w·v)/∂r2 = −a r1 × w + (∂D/∂r2/|c|² − 2 a (c × r1)/|c|²)(c·w) ([`KernelGradient`]).
///
/// On the line of the segment (sin² ∠(r1, r2) < [`ON_LINE_SIN_SQ`]) the velocity is zero.
/// Outside the segment (r1·e and r2·e of one sign, e = (r1 − r2)/L) the field is smooth with
/// the first-order expansion 4π v = κ e × ρ, κ = σ/2 (1/s2² − 1/s1²), s_i = r_i·e, σ = sign s1,
/// ρ = δP − (1 − s1/L) δA − (s1/L) δB the offset from the (moved) line, so the gradients are
/// ∂/∂r1 = κ (1 − s1/L) (w × e), ∂/∂r2 = κ (s1/L) (w × e) (collinear bound segments of a
/// straight wing). Inside the segment (the own bound segment) the gradients are zero.
/// r1, r2 come with their norms and inverse norms, computed once per vertex by the sweep.
#[inline(always)]
pub(super) fn segment_kernel(p1: &Relative, p2: &Relative) -> KernelGradient {
    let (r1, n1, i1) = (p1.r, p1.norm, p1.inv_norm);
    let (r2, n2, i2) = (p2.r, p2.norm, p2.inv_norm);
    let c = r1.cross(&r2);
    let c2 = c.norm_squared();
    if n1 == 0.0 || n2 == 0.0 {
        return KernelGradient::ZERO;
    }
    if c2 < ON_LINE_SIN_SQ * (n1 * n2).powi(2) {
        return segment_on_line(r1, r2);
    }
    let ic2 = 1.0 / c2;
    let dot = r1.dot(&r2);
    let d = n1 + n2 - dot * (i1 + i2);
    let a = d * ic2;
    let dd1 = r1 * (i1 + dot * i1 * i1 * i1) - r2 * (i1 + i2);
    let dd2 = r2 * (i2 + dot * i2 * i2 * i2) - r1 * (i1 + i2);
    let k2 = 2.0 * a * ic2;
    KernelGradient {
        v: c * a,
        c,
        q1: r2 * a,
        p1: dd1 * ic2 - r2.cross(&c) * k2,
        q2: -r1 * a,
        p2: dd2 * ic2 - c.cross(&r1) * k2,
    }
}

/// The on-line branch of [`segment_kernel`] (see there): w × e = −e × w.
#[cold]
fn segment_on_line(r1: Vec3, r2: Vec3) -> KernelGradient {
    let r0 = r1 - r2;
    let l = r0.norm();
    if l == 0.0 {
        return KernelGradient::ZERO;
    }
    let e = r0 / l;
    let (s1, s2) = (r1.dot(&e), r2.dot(&e));
    if s1 * s2 <= 0.0 {
        return KernelGradient::ZERO;
    }
    let kappa = 0.5 * s1.signum() * (1.0 / (s2 * s2) - 1.0 / (s1 * s1));
    KernelGradient {
        q1: e * (-kappa * (1.0 - s1 / l)),
        q2: e * (-kappa * (s1 / l)),
        ..KernelGradient::ZERO
    }
}

/// Semi-infinite line from A along the unit vector d, δ = 0: 4π v = (d × r)(1 + d·r/|r|)/|d × r|²,
/// r = P − A, and the gradients of w·v with respect to r and d:
/// ∂(w·c)/∂r = w × d, ∂(w·c)/∂d = r × w, ∂|c|²/∂r = 2 c × d, ∂|c|²/∂d = 2 r × c,
/// ∂e/∂r = d/|r| − (d·r) r/|r|³, ∂e/∂d = r/|r|, with c = d × r, e = 1 + d·r/|r|; as a
/// [`KernelGradient`] whose first output is ∂/∂r and second ∂/∂d.
#[inline(always)]
pub(super) fn leg_kernel(p: &Relative, d: Vec3) -> KernelGradient {
    let (r, n) = (p.r, p.norm);
    let c = d.cross(&r);
    let c2 = c.norm_squared();
    if n == 0.0 || c2 < ON_LINE_SIN_SQ * n * n {
        return KernelGradient::ZERO;
    }
    let dr = d.dot(&r);
    let e = 1.0 + dr / n;
    let a = e / c2;
    let k2 = 2.0 * a / c2;
    KernelGradient {
        v: c * a,
        c,
        q1: -d * a,
        p1: (d / n - r * (dr / (n * n * n))) / c2 - c.cross(&d) * k2,
        q2: r * a,
        p2: r / (n * c2) - r.cross(&c) * k2,
    }
}

/// (p_x/β, p_y, p_z): the Prandtl–Glauert stretch S, which is also its own transpose acting
/// on gradients and the map T of stretched to physical velocities.
fn stretch(p: Vec3, beta: f64) -> Vec3 {
    Vec3::new(p.x / beta, p.y, p.z)
}

fn length_error(quantity: &str, value: usize, range: &'static str) -> AeroError {
    AeroError::OutOfRange {
        quantity: quantity.to_string(),
        value: value as f64,
        range,
    }
}

impl VlmResidual {
    /// The model of `mesh` (its topology and symmetry flag). Errors: fewer than 2 × 2 nodes or a
    /// vertex count that does not match.
    pub fn new(mesh: &SurfaceMesh) -> Result<Self, AeroError> {
        if mesh.n_chord_nodes < 2
            || mesh.n_span_nodes < 2
            || mesh.vertices.len() != mesh.n_chord_nodes * mesh.n_span_nodes
        {
            return Err(AeroError::InvalidMesh {
                surface: mesh.name.clone(),
                n_vertices: mesh.vertices.len(),
                n_chord_nodes: mesh.n_chord_nodes,
                n_span_nodes: mesh.n_span_nodes,
            });
        }
        Ok(Self {
            n_chord_nodes: mesh.n_chord_nodes,
            n_span_nodes: mesh.n_span_nodes,
            symmetric: mesh.symmetric,
        })
    }

    /// Number of panels (and circulations).
    pub fn n_panels(&self) -> usize {
        (self.n_chord_nodes - 1) * (self.n_span_nodes - 1)
    }

    /// Number of mesh vertices.
    pub fn n_vertices(&self) -> usize {
        self.n_chord_nodes * self.n_span_nodes
    }

    /// Full-vehicle factor m: 2 for a symmetric (half-span) mesh, else 1.
    pub fn vehicle_factor(&self) -> f64 {
        if self.symmetric { 2.0 } else { 1.0 }
    }

    fn check(
        &self,
        x: &[Vec3],
        gamma: Option<&[f64]>,
        flow: &CompressibleFlow,
    ) -> Result<(), AeroError> {
        flow.validate()?;
        let range = "the mesh's vertex / panel count";
        if x.len() != self.n_vertices() {
            return Err(length_error("number of vertices", x.len(), range));
        }
        if let Some(&c) = x.iter().flat_map(|v| v.iter()).find(|c| !c.is_finite()) {
            return Err(AeroError::OutOfRange {
                quantity: "vertex coordinate [m]".to_string(),
                value: c,
                range: "finite",
            });
        }
        if let Some(g) = gamma {
            if g.len() != self.n_panels() {
                return Err(length_error("number of circulations", g.len(), range));
            }
            if let Some(&v) = g.iter().find(|v| !v.is_finite()) {
                return Err(AeroError::OutOfRange {
                    quantity: "circulation [m^2/s]".to_string(),
                    value: v,
                    range: "finite",
                });
            }
        }
        // Degenerate panels (zero normal) would give NaN normals.
        let nn = self.n_span_nodes;
        for i in 0..self.n_chord_nodes - 1 {
            for j in 0..nn - 1 {
                let d1 = x[(i + 1) * nn + j + 1] - x[i * nn + j];
                let d2 = x[i * nn + j + 1] - x[(i + 1) * nn + j];
                let scale = d1.norm_squared().max(d2.norm_squared());
                if !(d1.cross(&d2).norm() > 1e-12 * scale) {
                    return Err(AeroError::DegeneratePanel {
                        surface: "residual model".to_string(),
                        panel: i * (nn - 1) + j,
                    });
                }
            }
        }
        Ok(())
    }

    fn geometry(&self, x: &[Vec3], flow: &CompressibleFlow) -> Geometry {
        let beta = flow.beta();
        let (nc, nn) = (self.n_chord_nodes - 1, self.n_span_nodes);
        let ns = nn - 1;
        let v = |i: usize, j: usize| x[i * nn + j];
        let mut ring = Vec::with_capacity((nc + 1) * nn);
        for i in 0..=nc {
            for j in 0..nn {
                ring.push(if i < nc {
                    0.75 * v(i, j) + 0.25 * v(i + 1, j)
                } else {
                    1.25 * v(nc, j) - 0.25 * v(nc - 1, j)
                });
            }
        }
        let ring_s: Vec<Vec3> = ring.iter().map(|r| stretch(*r, beta)).collect();
        let ring_s_soa = [0, 1, 2].map(|c| ring_s.iter().map(|r| r[c]).collect());
        let n = nc * ns;
        let mut colloc_s = Vec::with_capacity(n);
        let mut mid_s = Vec::with_capacity(n);
        let mut normal = Vec::with_capacity(n);
        let mut normal_eff = Vec::with_capacity(n);
        let mut cross = Vec::with_capacity(n);
        for i in 0..nc {
            for j in 0..ns {
                let (p00, p01, p10, p11) = (v(i, j), v(i, j + 1), v(i + 1, j), v(i + 1, j + 1));
                colloc_s.push(stretch(0.125 * (p00 + p01) + 0.375 * (p10 + p11), beta));
                mid_s.push(stretch(
                    0.5 * (ring[i * nn + j] + ring[i * nn + j + 1]),
                    beta,
                ));
                let d1 = p11 - p00;
                let d2 = p01 - p10;
                let c = d1.cross(&d2);
                let nk = c / c.norm();
                normal.push(nk);
                normal_eff.push(stretch(nk, beta));
                cross.push((c, d1, d2));
            }
        }
        let w = stretch(flow.drag_direction(), beta);
        let wake_norm = w.norm();
        Geometry {
            beta,
            ring,
            ring_s,
            ring_s_soa,
            colloc_s,
            mid_s,
            normal,
            normal_eff,
            cross,
            wake: w / wake_norm,
            wake_norm,
        }
    }

    /// Runs `row(k, seeds)` for every panel k, in parallel over fixed chunks, and sums the
    /// per-chunk seeds in chunk order (deterministic).
    fn accumulate<F>(&self, n_ring: usize, row: F) -> Seeds
    where
        F: Fn(usize, &mut Seeds) + Sync,
    {
        let n = self.n_panels();
        let nn = self.n_span_nodes;
        if n < SEQUENTIAL_BELOW {
            let mut s = Seeds::zeros(n, n_ring, nn);
            (0..n).for_each(|k| row(k, &mut s));
            return s;
        }
        let per = n.div_ceil(CHUNKS);
        let parts: Vec<Seeds> = (0..n.div_ceil(per))
            .into_par_iter()
            .map(|c| {
                let mut s = Seeds::zeros(n, n_ring, nn);
                (c * per..((c + 1) * per).min(n)).for_each(|k| row(k, &mut s));
                s
            })
            .collect();
        let mut it = parts.into_iter();
        let mut total = it.next().unwrap_or_else(|| Seeds::zeros(n, n_ring, nn));
        for p in it {
            total.add(&p);
        }
        total
    }

    /// Maps the seeds of the derived quantities back to Γ, X, α and U: the stretch S (and
    /// ∂S/∂β), the wake direction d' = w/|w|, w = (cos α/β, 0, sin α), V∞ = U D̂(α),
    /// β(U), then the linear ring / collocation maps and n = c/|c| through (I − n nᵀ)/|c|.
    fn finish(&self, g: &Geometry, flow: &CompressibleFlow, mut s: Seeds) -> FlowGradient {
        self.strengths_transpose(&mut s);
        let b = g.beta;
        let nn = self.n_span_nodes;
        let ns = nn - 1;
        let n = self.n_panels();
        let mut beta_bar = s.beta;
        let mut ring = s.ring;
        for (q, r) in ring.iter_mut().enumerate() {
            let rs = Vec3::new(s.ring_sx[q], s.ring_sy[q], s.ring_sz[q]);
            *r += stretch(rs, b);
            beta_bar -= rs.x * g.ring_s[q].x / b;
        }
        let mut colloc = vec![Vec3::zeros(); n];
        let mut normal = s.normal;
        let zero = Vec3::zeros();
        for k in 0..n {
            // A row's seeds are sparse (one point's collocation or midpoint); zeros add
            // nothing.
            if s.mid_s[k] == zero && s.colloc_s[k] == zero && s.normal_eff[k] == zero {
                continue;
            }
            let (i, j) = (k / ns, k % ns);
            let ms = s.mid_s[k];
            let mb = stretch(ms, b) * 0.5;
            beta_bar -= ms.x * g.mid_s[k].x / b;
            ring[i * nn + j] += mb;
            ring[i * nn + j + 1] += mb;
            let cs = s.colloc_s[k];
            colloc[k] = stretch(cs, b);
            beta_bar -= cs.x * g.colloc_s[k].x / b;
            let ne = s.normal_eff[k];
            normal[k] += stretch(ne, b);
            beta_bar -= ne.x * g.normal[k].x / (b * b);
        }
        let mut out = FlowGradient::zeros(n, self.n_vertices());
        // d' = w/|w|.
        let wb = (s.wake - g.wake * g.wake.dot(&s.wake)) / g.wake_norm;
        let (sa, ca) = flow.alpha.sin_cos();
        out.alpha = s.alpha + wb.x * (-sa / b) + wb.z * ca;
        beta_bar -= wb.x * ca / (b * b);
        out.alpha += s.velocity.dot(&flow.velocity_alpha());
        out.speed =
            s.velocity.dot(&flow.drag_direction()) + beta_bar * flow.beta_speed_derivative();
        out.gamma = s.gamma;
        self.scatter(g, &ring, &colloc, &normal, &mut out.vertices);
        out
    }

    /// Maps gradients with respect to ring vertices, collocation points and normals back to
    /// the mesh vertices (transposes of the linear maps; n = c/|c| through (I − n nᵀ)/|c|).
    fn scatter(
        &self,
        g: &Geometry,
        ring: &[Vec3],
        colloc: &[Vec3],
        normal: &[Vec3],
        out: &mut [Vec3],
    ) {
        let nn = self.n_span_nodes;
        let nc = self.n_chord_nodes - 1;
        let ns = nn - 1;
        for i in 0..=nc {
            for j in 0..nn {
                let r = ring[i * nn + j];
                if i < nc {
                    out[i * nn + j] += 0.75 * r;
                    out[(i + 1) * nn + j] += 0.25 * r;
                } else {
                    out[nc * nn + j] += 1.25 * r;
                    out[(nc - 1) * nn + j] -= 0.25 * r;
                }
            }
        }
        let zero = Vec3::zeros();
        for i in 0..nc {
            for j in 0..ns {
                let k = i * ns + j;
                if colloc[k] == zero && normal[k] == zero {
                    continue;
                }
                let (i00, i01, i10, i11) = (
                    i * nn + j,
                    i * nn + j + 1,
                    (i + 1) * nn + j,
                    (i + 1) * nn + j + 1,
                );
                out[i00] += 0.125 * colloc[k];
                out[i01] += 0.125 * colloc[k];
                out[i10] += 0.375 * colloc[k];
                out[i11] += 0.375 * colloc[k];
                let (c, d1, d2) = g.cross[k];
                let nk = g.normal[k];
                let gc = (normal[k] - nk * nk.dot(&normal[k])) / c.norm();
                let gd1 = d2.cross(&gc);
                let gd2 = gc.cross(&d1);
                out[i11] += gd1;
                out[i00] -= gd1;
                out[i01] += gd2;
                out[i10] -= gd2;
            }
        }
    }

    /// The production lattice of the mesh X in `flow` ([`Lattice::rebuild`] with the default
    /// [`VlmSettings`], the settings of `flexaero::study::run_static`).
    fn lattice(&self, x: &[Vec3], flow: &CompressibleFlow) -> Result<Lattice, AeroError> {
        let mesh = SurfaceMesh {
            name: "residual model".to_string(),
            vertices: x.to_vec(),
            n_chord_nodes: self.n_chord_nodes,
            n_span_nodes: self.n_span_nodes,
            symmetric: self.symmetric,
        };
        let mut lattice = Lattice::default();
        lattice.rebuild(
            std::slice::from_ref(&mesh),
            &flow.free_stream(),
            &VlmSettings::default(),
        )?;
        Ok(lattice)
    }

    fn production_aic(lattice: &Lattice) -> Vec<f64> {
        let n = lattice.n_panels;
        let mut a = vec![0.0; n * n];
        let mut scratch = vec![KernelScratch::default(); 4 * rayon::current_num_threads().max(1)];
        assemble_aic_into(&mut a, lattice, &mut scratch);
        a
    }

    /// The influence matrix A = ∂R_a/∂Γ (row-major, n_panels²) at the flow's Mach number:
    /// A_km = n_eff,k · v'_m(S(P_k)), assembled by the production
    /// [`crate::vlm::aic::assemble_aic_into`] (so that R_a is the production residual; its
    /// core ε = 1e-7 differs from the δ = 0 kernels of the partials by O(ε²)).
    pub fn influence_matrix(
        &self,
        x: &[Vec3],
        flow: &CompressibleFlow,
    ) -> Result<Vec<f64>, AeroError> {
        self.check(x, None, flow)?;
        Ok(Self::production_aic(&self.lattice(x, flow)?))
    }

    /// The tangency residual R_a = A Γ − b, b_k = −n_k · V∞ (module documentation), with the
    /// production influence matrix.
    pub fn tangency_residual(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
    ) -> Result<Vec<f64>, AeroError> {
        self.check(x, Some(gamma), flow)?;
        let lattice = self.lattice(x, flow)?;
        let a = Self::production_aic(&lattice);
        let n = self.n_panels();
        let vinf = flow.velocity();
        Ok((0..n)
            .map(|k| {
                lattice.normal[k].dot(&vinf)
                    + a[k * n..(k + 1) * n]
                        .iter()
                        .zip(gamma)
                        .map(|(a, g)| a * g)
                        .sum::<f64>()
            })
            .collect())
    }

    /// Γ solving R_a(Γ) = 0, A Γ = −n·V∞, by dense LU (faer); the production solve of one
    /// surface (same matrix; the production solver also uses a dense LU up to 400 panels).
    /// Errors: bad input, or a singular A.
    pub fn solve_circulation(
        &self,
        x: &[Vec3],
        flow: &CompressibleFlow,
    ) -> Result<Vec<f64>, AeroError> {
        use faer::linalg::solvers::Solve;
        self.check(x, None, flow)?;
        let lattice = self.lattice(x, flow)?;
        let a = Self::production_aic(&lattice);
        let n = self.n_panels();
        let vinf = flow.velocity();
        let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
        let rhs = faer::Mat::<f64>::from_fn(n, 1, |i, _| -lattice.normal[i].dot(&vinf));
        let sol = m.partial_piv_lu().solve(&rhs);
        let gamma: Vec<f64> = (0..n).map(|i| sol[(i, 0)]).collect();
        if let Some(k) = gamma.iter().position(|v| !v.is_finite()) {
            return Err(AeroError::DegeneratePanel {
                surface: "residual model".to_string(),
                panel: k,
            });
        }
        Ok(gamma)
    }

    /// ψᵀ ∂R_a/∂(Γ, X, α, U) by one reverse sweep (module documentation):
    /// ∂R_k/∂n_k = V∞, ∂R_k/∂n_eff,k = v'_k, ∂R_k/∂V∞ = n_k, ∂R_k/∂Γ_m = A_km, and the kernel
    /// gradients (δ = 0) for the stretched geometry, over the unique segments with their net
    /// circulations.
    pub fn tangency_residual_vjp(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
        psi: &[f64],
    ) -> Result<FlowGradient, AeroError> {
        self.check(x, Some(gamma), flow)?;
        let n = self.n_panels();
        if psi.len() != n {
            return Err(length_error(
                "adjoint vector length",
                psi.len(),
                "the number of panels",
            ));
        }
        let g = self.geometry(x, flow);
        let st = self.strengths(gamma);
        let vinf = flow.velocity();
        let seeds = self.accumulate(g.ring.len(), |k, s| {
            self.residual_row(&g, &st, vinf, k, psi[k], s);
        });
        Ok(self.finish(&g, flow, seeds))
    }

    /// ψ_k ∂R_a,k/∂(derived quantities) of one tangency row into `s` (nothing for ψ_k = 0).
    fn residual_row(
        &self,
        g: &Geometry,
        st: &sweep::Strengths,
        vinf: Vec3,
        k: usize,
        pk: f64,
        s: &mut Seeds,
    ) {
        if pk == 0.0 {
            return;
        }
        let ne = g.normal_eff[k];
        let mut point = [Vec3::zeros()];
        let vt = self.sweep(
            g,
            st,
            g.colloc_s[k],
            [ne * pk],
            None,
            std::array::from_mut(s),
            &mut point,
        );
        s.colloc_s[k] += point[0];
        s.normal_eff[k] += vt * pk;
        s.normal[k] += vinf * pk;
        s.velocity += g.normal[k] * pk;
    }

    /// The full Jacobian of the tangency residual, one row per panel: row k is
    /// ∂R_a,k/∂(Γ, X, α, U) (its Γ part is row k of A). Each row costs one sweep of the
    /// influence of every segment on collocation point k, so the whole Jacobian costs about one
    /// [`Self::tangency_residual_vjp`]; rows run in parallel. With it, the adjoint's products
    /// ψᵀ ∂R_a/∂X are dense matrix–vector products.
    pub fn tangency_residual_jacobian(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
    ) -> Result<Vec<FlowGradient>, AeroError> {
        self.check(x, Some(gamma), flow)?;
        let g = self.geometry(x, flow);
        let st = self.strengths(gamma);
        let vinf = flow.velocity();
        Ok(self.rows::<1, _>(&g, flow, self.n_panels(), |k, [s]| {
            self.residual_row(&g, &st, vinf, k, 1.0, s)
        }))
    }

    /// `row(r, seeds)` for each r in 0..count on K seeds of its own, each finished into one
    /// gradient (rows K r .. K r + K of the result), in parallel (each row's result is
    /// independent of the scheduling).
    fn rows<const K: usize, F>(
        &self,
        g: &Geometry,
        flow: &CompressibleFlow,
        count: usize,
        row: F,
    ) -> Vec<FlowGradient>
    where
        F: Fn(usize, &mut [Seeds; K]) + Sync,
    {
        let (n, nn, n_ring) = (self.n_panels(), self.n_span_nodes, g.ring.len());
        let per_row: Vec<[FlowGradient; K]> = (0..count)
            .into_par_iter()
            .map_init(sweep::SweepScratch::default, |scratch, r| {
                let mut s: [Seeds; K] = std::array::from_fn(|_| Seeds::zeros(n, n_ring, nn));
                std::mem::swap(&mut s[0].scratch, scratch);
                row(r, &mut s);
                std::mem::swap(&mut s[0].scratch, scratch);
                s.map(|s| self.finish(g, flow, s))
            })
            .collect();
        per_row.into_iter().flatten().collect()
    }

    // ----- The first slice's incompressible API (thin wrappers) -----

    /// The influence matrix A = ∂R_a/∂Γ at M = 0 (row-major, n_panels²): A_km = n_k · v_m(P_k).
    pub fn aic(&self, x: &[Vec3], flow: &ResidualFlow) -> Result<Vec<f64>, AeroError> {
        self.influence_matrix(x, &(*flow).into())
    }

    /// The residual R_a = A Γ − b, b_k = −n_k · V∞, at M = 0.
    pub fn residual(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &ResidualFlow,
    ) -> Result<Vec<f64>, AeroError> {
        self.tangency_residual(x, gamma, &(*flow).into())
    }

    /// ψᵀ ∂R_a/∂(Γ, X, α) at M = 0 ([`Self::tangency_residual_vjp`] without the speed).
    pub fn residual_vjp(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &ResidualFlow,
        psi: &[f64],
    ) -> Result<VlmGradient, AeroError> {
        Ok(self
            .tangency_residual_vjp(x, gamma, &(*flow).into(), psi)?
            .into())
    }

    /// Free-stream Kutta–Joukowski panel forces f_k = ρ V∞ × l_k Γnet_k \[N\] (M = 0;
    /// [`Self::forces`] with [`ForceModel::FreeStream`]).
    pub fn panel_forces(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &ResidualFlow,
    ) -> Result<Vec<Vec3>, AeroError> {
        self.forces(x, gamma, &(*flow).into(), ForceModel::FreeStream)
    }

    /// Gradient of Σ_k w_k · f_k of the free-stream forces with respect to (Γ, X, α), for
    /// fixed weights w_k: ∂/∂Γnet_k = ρ w_k·(V∞ × l_k), ∂/∂l_k = ρ Γnet_k (w_k × V∞),
    /// ∂/∂V∞ = ρ Γnet_k (l_k × w_k).
    pub fn force_vjp(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &ResidualFlow,
        weights: &[Vec3],
    ) -> Result<VlmGradient, AeroError> {
        Ok(self
            .forces_vjp(x, gamma, &(*flow).into(), ForceModel::FreeStream, weights)?
            .into())
    }

    /// Lift of the full vehicle L = m Σ_k f_k · L̂(α) \[N\] of the free-stream forces, m = 2 for
    /// a symmetric mesh, else 1.
    pub fn lift(&self, x: &[Vec3], gamma: &[f64], flow: &ResidualFlow) -> Result<f64, AeroError> {
        self.lift_force(x, gamma, &(*flow).into(), ForceModel::FreeStream)
    }

    /// ∂L/∂(Γ, X, α) of [`Self::lift`].
    pub fn lift_gradient(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &ResidualFlow,
    ) -> Result<VlmGradient, AeroError> {
        Ok(self
            .lift_force_gradient(x, gamma, &(*flow).into(), ForceModel::FreeStream)?
            .into())
    }
}
