//! Trefftz-plane induced drag of the residual model and its gradient.
//!
//! The production [`crate::vlm::trefftz::trefftz_drag`] of one surface as a function of
//! (Γ, X, α) (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., 2001, §8.3; Drela, *Flight
//! Vehicle Aerodynamics*, 2014, §5.5): the trailing vortices g_q = Γ_te,(q−1) − Γ_te,q start
//! at the trailing-edge ring vertices R(nc, q), projected on the Trefftz plane as
//! (η, ζ) = (R·Ŝ, R·L̂(α)), Ŝ = ŷ at zero sideslip (mirror images at (−η, ζ) with −g); the
//! normal wash at the midpoint of wake strip j is
//! w_n,j = Σ_v g_v/(2π (|m_j − p_v|² + δ_j²)) (ê × (m_j − p_v)) · n̂_j, δ_j² = 1e-12 s_j²,
//! and D_i = −(ρ/2) m Σ_j Γ_te,j w_n,j s_j, m = 2 for a symmetric mesh. Since
//! n̂_j s_j = (−Δζ_j, Δη_j), w_n,j s_j = v_ζ Δη_j − v_η Δζ_j. D_i depends on U only through
//! Γ (∂D_i/∂U = 0 at fixed Γ); the Prandtl–Glauert stretch does not enter (as in the
//! production solver).

use flexaero_core::Vec3;

use super::forces::check_area;
use super::{CompressibleFlow, FlowGradient, VlmResidual};
use crate::AeroError;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Relative core of the Trefftz-plane point vortices (as the production solver).
const CORE: f64 = 1e-12;

/// One projected trailing vortex: (η, ζ, g, column q, mirror sign).
type Vortex = (f64, f64, f64, usize, f64);

impl VlmResidual {
    fn trefftz_vortices(&self, ring: &[Vec3], gamma: &[f64], lhat: Vec3) -> Vec<Vortex> {
        let nc = self.n_chord_nodes - 1;
        let nn = self.n_span_nodes;
        let ns = nn - 1;
        let te = |j: usize| gamma[(nc - 1) * ns + j];
        let mut v = Vec::with_capacity(2 * nn);
        for q in 0..nn {
            let left = if q > 0 { te(q - 1) } else { 0.0 };
            let right = if q < ns { te(q) } else { 0.0 };
            let g = left - right;
            let r = ring[nc * nn + q];
            v.push((r.y, r.dot(&lhat), g, q, 1.0));
            if self.symmetric {
                v.push((-r.y, r.dot(&lhat), -g, q, -1.0));
            }
        }
        v
    }

    /// Full-vehicle Trefftz-plane induced drag D_i \[N\] (module documentation): the
    /// production [`crate::vlm::trefftz::trefftz_drag`] of this surface alone, i.e.
    /// `VlmSolution::drag_induced_trefftz` of a one-surface solve.
    pub fn trefftz_drag(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
    ) -> Result<f64, AeroError> {
        self.check(x, Some(gamma), flow)?;
        let lattice = self.lattice(x, flow)?;
        let fs = flow.free_stream();
        let mut scratch = Vec::new();
        Ok(crate::vlm::trefftz::trefftz_drag(
            &lattice,
            gamma,
            &fs.wind_axes(),
            flow.density,
            &mut scratch,
        )
        .drag)
    }

    /// ∂D_i/∂(Γ, X, α, U) of [`Self::trefftz_drag`] by reverse mode through the 2-D vortex
    /// sums (module documentation; the core δ_j² = 1e-12 s_j² is differentiated too);
    /// the speed component is zero.
    pub fn trefftz_drag_gradient(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
    ) -> Result<FlowGradient, AeroError> {
        self.check(x, Some(gamma), flow)?;
        let g = self.geometry(x, flow);
        let nc = self.n_chord_nodes - 1;
        let nn = self.n_span_nodes;
        let ns = nn - 1;
        let n = self.n_panels();
        let lhat = flow.lift_direction();
        let dhat = flow.drag_direction();
        let vort = self.trefftz_vortices(&g.ring, gamma, lhat);
        let c0 = -0.5 * flow.density * self.vehicle_factor();
        let mut out = FlowGradient::zeros(n, self.n_vertices());
        // Seeds of the projected positions (η_q, ζ_q) and strengths g_q of the own vortices.
        let mut b_eta = vec![0.0; nn];
        let mut b_zeta = vec![0.0; nn];
        let mut b_g = vec![0.0; nn];
        for j in 0..ns {
            let a = g.ring[nc * nn + j];
            let b = g.ring[nc * nn + j + 1];
            let (ea, za) = (a.y, a.dot(&lhat));
            let (eb, zb) = (b.y, b.dot(&lhat));
            let (te, tz) = (eb - ea, zb - za);
            let width2 = te * te + tz * tz;
            let (mx, mz) = (0.5 * (ea + eb), 0.5 * (za + zb));
            let core = CORE * width2;
            let (mut ve, mut vz) = (0.0, 0.0);
            for &(pe, pz, gk, _, _) in &vort {
                let de = mx - pe;
                let dz = mz - pz;
                let f = gk / (TWO_PI * (de * de + dz * dz + core));
                ve -= f * dz;
                vz += f * de;
            }
            let gj = gamma[(nc - 1) * ns + j];
            out.gamma[(nc - 1) * ns + j] += c0 * (vz * te - ve * tz);
            let bve = -c0 * gj * tz;
            let bvz = c0 * gj * te;
            let mut bte = c0 * gj * vz;
            let mut btz = -c0 * gj * ve;
            let (mut bmx, mut bmz, mut bcore) = (0.0, 0.0, 0.0);
            for &(pe, pz, gk, q, sign) in &vort {
                let de = mx - pe;
                let dz = mz - pz;
                let den = de * de + dz * dz + core;
                let f = gk / (TWO_PI * den);
                let bf = -bve * dz + bvz * de;
                let bden = -bf * f / den;
                let bde = bvz * f + 2.0 * de * bden;
                let bdz = -bve * f + 2.0 * dz * bden;
                bcore += bden;
                bmx += bde;
                bmz += bdz;
                b_eta[q] -= sign * bde;
                b_zeta[q] -= bdz;
                b_g[q] += sign * bf / (TWO_PI * den);
            }
            bte += 2.0 * CORE * te * bcore;
            btz += 2.0 * CORE * tz * bcore;
            b_eta[j] += 0.5 * bmx - bte;
            b_eta[j + 1] += 0.5 * bmx + bte;
            b_zeta[j] += 0.5 * bmz - btz;
            b_zeta[j + 1] += 0.5 * bmz + btz;
        }
        let mut ring = vec![Vec3::zeros(); g.ring.len()];
        for q in 0..nn {
            if q > 0 {
                out.gamma[(nc - 1) * ns + q - 1] += b_g[q];
            }
            if q < ns {
                out.gamma[(nc - 1) * ns + q] -= b_g[q];
            }
            let r = g.ring[nc * nn + q];
            ring[nc * nn + q] += Vec3::y() * b_eta[q] + lhat * b_zeta[q];
            out.alpha -= b_zeta[q] * r.dot(&dhat);
        }
        let zeros = vec![Vec3::zeros(); n];
        self.scatter(&g, &ring, &zeros, &zeros, &mut out.vertices);
        Ok(out)
    }

    /// Trefftz-plane induced drag coefficient C_Di = D_i/(q S_ref), q = ½ ρ U².
    pub fn trefftz_drag_coefficient(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
        reference_area: f64,
    ) -> Result<f64, AeroError> {
        check_area(reference_area)?;
        Ok(self.trefftz_drag(x, gamma, flow)? / (flow.dynamic_pressure() * reference_area))
    }

    /// ∂C_Di/∂(Γ, X, α, U) = (∂D_i/∂·)/(q S), with ∂C_Di/∂U = −2 C_Di/U at fixed Γ.
    pub fn trefftz_drag_coefficient_gradient(
        &self,
        x: &[Vec3],
        gamma: &[f64],
        flow: &CompressibleFlow,
        reference_area: f64,
    ) -> Result<FlowGradient, AeroError> {
        check_area(reference_area)?;
        let qs = flow.dynamic_pressure() * reference_area;
        let cd = self.trefftz_drag(x, gamma, flow)? / qs;
        let mut g = self.trefftz_drag_gradient(x, gamma, flow)?;
        g.scale(1.0 / qs);
        g.speed -= 2.0 * cd / flow.speed;
        Ok(g)
    }
}
