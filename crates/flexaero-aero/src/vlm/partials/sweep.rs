//! The reverse sweep of the stretched-frame induced velocity over the unique vortex segments
//! of a surface and its mirror image (spanwise, chordwise, semi-infinite legs with their net
//! circulations, as [`crate::vlm::lattice`] and [`crate::vlm::aic`] lay them out).

use flexaero_core::Vec3;

use super::{Geometry, MIRROR, Seeds, VlmResidual, leg_kernel, segment_kernel};
use crate::vlm::biot_savart::INV_FOUR_PI;

/// Net circulations of the unique segments: spanwise (i, j): Γ(i,j) − Γ(i−1,j), index
/// i·ns + j; chordwise at node column j: Γ(i,j−1) − Γ(i,j), index i·(ns+1) + j; leg at
/// column j: Γ(nc−1,j−1) − Γ(nc−1,j) (Γ outside the mesh is zero).
pub(super) struct Strengths {
    span: Vec<f64>,
    chord: Vec<f64>,
    leg: Vec<f64>,
}

impl VlmResidual {
    pub(super) fn strengths(&self, gamma: &[f64]) -> Strengths {
        let (nc, ns) = (self.n_chord_nodes - 1, self.n_span_nodes - 1);
        let at = |i: usize, j: usize| gamma[i * ns + j];
        let mut span = Vec::with_capacity(nc * ns);
        let mut chord = Vec::with_capacity(nc * (ns + 1));
        for i in 0..nc {
            for j in 0..ns {
                span.push(at(i, j) - if i > 0 { at(i - 1, j) } else { 0.0 });
            }
            for j in 0..=ns {
                let left = if j > 0 { at(i, j - 1) } else { 0.0 };
                let right = if j < ns { at(i, j) } else { 0.0 };
                chord.push(left - right);
            }
        }
        let leg = (0..=ns)
            .map(|j| {
                let left = if j > 0 { at(nc - 1, j - 1) } else { 0.0 };
                let right = if j < ns { at(nc - 1, j) } else { 0.0 };
                left - right
            })
            .collect();
        Strengths { span, chord, leg }
    }

    /// Adds the transpose of the strength map applied to the segment seeds of `s` to its Γ
    /// seeds.
    pub(super) fn strengths_transpose(&self, s: &mut Seeds) {
        let (nc, ns) = (self.n_chord_nodes - 1, self.n_span_nodes - 1);
        let nn = ns + 1;
        for i in 0..nc {
            for j in 0..ns {
                let b = s.span[i * ns + j];
                s.gamma[i * ns + j] += b;
                if i > 0 {
                    s.gamma[(i - 1) * ns + j] -= b;
                }
            }
            for j in 0..=ns {
                let b = s.chord[i * nn + j];
                if j > 0 {
                    s.gamma[i * ns + j - 1] += b;
                }
                if j < ns {
                    s.gamma[i * ns + j] -= b;
                }
            }
        }
        for j in 0..=ns {
            let b = s.leg[j];
            if j > 0 {
                s.gamma[(nc - 1) * ns + j - 1] += b;
            }
            if j < ns {
                s.gamma[(nc - 1) * ns + j] -= b;
            }
        }
    }

    /// v' = (1/4π) Σ_images sign Σ_seg g_seg v_seg(p) at the stretched point p, the own
    /// spanwise segment `skip` of the modelled image left out; accumulates the gradient of
    /// w·v' with respect to the stretched ring vertices, the wake direction and the segment
    /// strengths into `s`, and with respect to p into `p_bar`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sweep(
        &self,
        g: &Geometry,
        st: &Strengths,
        p: Vec3,
        w: Vec3,
        skip: Option<usize>,
        s: &mut Seeds,
        p_bar: &mut Vec3,
    ) -> Vec3 {
        let (nc, ns) = (self.n_chord_nodes - 1, self.n_span_nodes - 1);
        let nn = ns + 1;
        let nv = (nc + 1) * nn;
        let mut v = Vec3::zeros();
        let images: &[f64] = if self.symmetric { &[1.0, -1.0] } else { &[1.0] };
        let wq = w * INV_FOUR_PI;
        for &sign in images {
            let mir = |q: Vec3| {
                if sign > 0.0 {
                    q
                } else {
                    q.component_mul(&MIRROR)
                }
            };
            s.scratch.clear();
            s.scratch.extend(g.ring_s[..nv].iter().map(|r| {
                let d = p - mir(*r);
                (d, d.norm())
            }));
            let ws = wq * sign;
            let r = &s.scratch;
            for i in 0..nc {
                for j in 0..ns {
                    let q = i * ns + j;
                    if sign > 0.0 && skip == Some(q) {
                        continue;
                    }
                    let gq = st.span[q];
                    let a = i * nn + j;
                    let (vel, g1, g2) =
                        segment_kernel(r[a].0, r[a].1, r[a + 1].0, r[a + 1].1, ws * gq);
                    v += vel * (sign * gq);
                    s.span[q] += ws.dot(&vel);
                    *p_bar += g1 + g2;
                    s.ring_s[a] -= mir(g1);
                    s.ring_s[a + 1] -= mir(g2);
                }
                for j in 0..nn {
                    let q = i * nn + j;
                    let gq = st.chord[q];
                    let (vel, g1, g2) =
                        segment_kernel(r[q].0, r[q].1, r[q + nn].0, r[q + nn].1, ws * gq);
                    v += vel * (sign * gq);
                    s.chord[q] += ws.dot(&vel);
                    *p_bar += g1 + g2;
                    s.ring_s[q] -= mir(g1);
                    s.ring_s[q + nn] -= mir(g2);
                }
            }
            for j in 0..nn {
                let a = nc * nn + j;
                let gq = st.leg[j];
                let (vel, gr, gd) = leg_kernel(r[a].0, r[a].1, g.wake, ws * gq);
                v += vel * (sign * gq);
                s.leg[j] += ws.dot(&vel);
                *p_bar += gr;
                s.wake += gd;
                s.ring_s[a] -= mir(gr);
            }
        }
        v * INV_FOUR_PI
    }
}
