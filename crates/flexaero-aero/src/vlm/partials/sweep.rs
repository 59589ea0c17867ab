//! The reverse sweep of the stretched-frame induced velocity over the unique vortex segments
//! of a surface and its mirror image (spanwise, chordwise, semi-infinite legs with their net
//! circulations, as [`crate::vlm::lattice`] and [`crate::vlm::aic`] lay them out).

use flexaero_core::Vec3;

use super::{Geometry, KernelGradient, Relative, Seeds, VlmResidual, leg_kernel, segment_kernel};
use crate::vlm::aic::{KernelBuild, kernel_build};
use crate::vlm::biot_savart::{INV_FOUR_PI, ON_LINE_SIN_SQ};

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
    /// spanwise segment `skip` of the modelled image left out; for each of the K seeds
    /// `w[r]`, accumulates the gradient of w[r]·v' with respect to the stretched ring
    /// vertices, the wake direction and the segment strengths into `s[r]`, and with respect
    /// to p into `p_bar[r]`. Each segment's kernel and its gradient map are evaluated once
    /// for all K seeds ([`super::KernelGradient`]), a row of segments at a time in
    /// structure-of-arrays form (the widest build of [`crate::vlm::aic`]'s portable kernels
    /// this CPU runs; every build gives the same bits: the loops keep the order of every
    /// floating-point sum).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sweep<const K: usize>(
        &self,
        g: &Geometry,
        st: &Strengths,
        p: Vec3,
        w: [Vec3; K],
        skip: Option<usize>,
        s: &mut [Seeds; K],
        p_bar: &mut [Vec3; K],
    ) -> Vec3 {
        // SAFETY: `kernel_build` returns a build whose features this CPU has.
        unsafe { self.sweep_in(kernel_build(), g, st, p, w, skip, s, p_bar) }
    }

    /// [`Self::sweep`] with the given build.
    ///
    /// # Safety
    /// The CPU must have the features of `build` ([`KernelBuild::runs_here`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn sweep_in<const K: usize>(
        &self,
        build: KernelBuild,
        g: &Geometry,
        st: &Strengths,
        p: Vec3,
        w: [Vec3; K],
        skip: Option<usize>,
        s: &mut [Seeds; K],
        p_bar: &mut [Vec3; K],
    ) -> Vec3 {
        let job = SweepJob {
            model: self,
            g,
            st,
            p,
            skip,
        };
        match build {
            // SAFETY (both arms): the caller guarantees the build's features.
            #[cfg(target_arch = "x86_64")]
            KernelBuild::Avx512 => unsafe { avx512::sweep(&job, w, s, p_bar) },
            #[cfg(target_arch = "x86_64")]
            KernelBuild::Avx2 => unsafe { avx2::sweep(&job, w, s, p_bar) },
            _ => sweep_generic(&job, w, s, p_bar),
        }
    }
}

/// What one sweep reads: the model, the geometry, the segment strengths, the stretched
/// evaluation point and the own segment to leave out.
pub(super) struct SweepJob<'a> {
    model: &'a VlmResidual,
    g: &'a Geometry,
    st: &'a Strengths,
    p: Vec3,
    skip: Option<usize>,
}

/// Structure-of-arrays scratch of the sweep: the ring vertices relative to the evaluation
/// point, r = P − R, |r| and 1/|r|.
#[derive(Debug, Clone, Default)]
pub(super) struct SweepScratch {
    rx: Vec<f64>,
    ry: Vec<f64>,
    rz: Vec<f64>,
    rn: Vec<f64>,
    ri: Vec<f64>,
}

impl SweepScratch {
    fn fit(&mut self, n_vertices: usize) {
        for b in [
            &mut self.rx,
            &mut self.ry,
            &mut self.rz,
            &mut self.rn,
            &mut self.ri,
        ] {
            if b.len() < n_vertices {
                b.resize(n_vertices, 0.0);
            }
        }
    }
}

/// The portable sweep (module and [`VlmResidual::sweep`] documentation).
#[inline(always)]
fn sweep_generic<const K: usize>(
    job: &SweepJob<'_>,
    w: [Vec3; K],
    s: &mut [Seeds; K],
    p_bar: &mut [Vec3; K],
) -> Vec3 {
    let model = job.model;
    let (nc, ns) = (model.n_chord_nodes - 1, model.n_span_nodes - 1);
    let nn = ns + 1;
    let nv = (nc + 1) * nn;
    let mut v = Vec3::zeros();
    let images: &[f64] = if model.symmetric {
        &[1.0, -1.0]
    } else {
        &[1.0]
    };
    let mut sc = std::mem::take(&mut s[0].scratch);
    sc.fit(nv);
    for &sign in images {
        // r = P − R (mirrored R for the image), |r|, 1/|r|.
        let (px, py, pz) = (job.p.x, job.p.y, job.p.z);
        let [gx, gy, gz] = &job.g.ring_s_soa;
        let (gx, gy, gz) = (&gx[..nv], &gy[..nv], &gz[..nv]);
        let (rx, ry, rz) = (&mut sc.rx[..nv], &mut sc.ry[..nv], &mut sc.rz[..nv]);
        let (rn, ri) = (&mut sc.rn[..nv], &mut sc.ri[..nv]);
        for q in 0..nv {
            let (x, y, z) = (px - gx[q], py - sign * gy[q], pz - gz[q]);
            let n = (x * x + y * y + z * z).sqrt();
            rx[q] = x;
            ry[q] = y;
            rz[q] = z;
            rn[q] = n;
            ri[q] = 1.0 / n.max(1e-150);
        }
        let ws = w.map(|w| w * (INV_FOUR_PI * sign));
        for i in 0..nc {
            // Spanwise segments (i, j) → (i, j + 1), strengths i·ns + j; the own segment of
            // the modelled image left out.
            let own = job
                .skip
                .filter(|q| sign > 0.0 && q / ns == i)
                .map(|q| q % ns);
            v += segment_row(
                &sc,
                Row {
                    a0: i * nn,
                    b0: i * nn + 1,
                    strengths: &job.st.span[i * ns..(i + 1) * ns],
                    seeds_from: i * ns,
                    spanwise: true,
                    own,
                },
                &ws,
                sign,
                s,
                p_bar,
            );
            // Chordwise segments (i, j) → (i + 1, j), strengths i·nn + j.
            v += segment_row(
                &sc,
                Row {
                    a0: i * nn,
                    b0: (i + 1) * nn,
                    strengths: &job.st.chord[i * nn..(i + 1) * nn],
                    seeds_from: i * nn,
                    spanwise: false,
                    own: None,
                },
                &ws,
                sign,
                s,
                p_bar,
            );
        }
        // Semi-infinite legs from the trailing-edge ring vertices.
        for j in 0..nn {
            let a = nc * nn + j;
            let r = Vec3::new(sc.rx[a], sc.ry[a], sc.rz[a]);
            let k = leg_kernel(
                &Relative {
                    r,
                    norm: sc.rn[a],
                    inv_norm: sc.ri[a],
                },
                job.g.wake,
            );
            let gq = job.st.leg[j];
            v += k.v * (sign * gq);
            for r in 0..K {
                let (gr, gd) = k.apply(ws[r] * gq);
                let seeds = &mut s[r];
                seeds.leg[j] += ws[r].dot(&k.v);
                p_bar[r] += gr;
                seeds.ring_sx[a] -= gr.x;
                seeds.ring_sy[a] -= sign * gr.y;
                seeds.ring_sz[a] -= gr.z;
                seeds.wake += gd;
            }
        }
    }
    s[0].scratch = sc;
    v * INV_FOUR_PI
}

/// Lanes of the fixed-width chunks the segment rows are processed in (the loops over a
/// chunk's lanes are what the compiler vectorises; the width is part of the source, so the
/// order of every sum is the same in every build).
const LANES: usize = 4;

/// One row of finite segments, from ring vertex a0 + j to b0 + j with strength
/// `strengths[j]`, feeding strength seeds `seeds_from + j` (spanwise or chordwise).
struct Row<'a> {
    a0: usize,
    b0: usize,
    strengths: &'a [f64],
    seeds_from: usize,
    spanwise: bool,
    /// Index j of the point's own segment in this row, left out.
    own: Option<usize>,
}

/// Lane-wise a ⊙ b etc. on fixed-width chunks.
type Lane = [f64; LANES];

#[inline(always)]
fn lanes(f: impl FnMut(usize) -> f64) -> Lane {
    std::array::from_fn(f)
}

/// The first `valid` (≤ LANES) values of `v`, the rest `pad`.
#[inline(always)]
fn load(v: &[f64], valid: usize, pad: f64) -> Lane {
    if valid == LANES {
        let mut out = [0.0; LANES];
        out.copy_from_slice(&v[..LANES]);
        out
    } else {
        lanes(|l| if l < valid { v[l] } else { pad })
    }
}

/// dst[l] += scale · x[l] for the first `valid` (≤ LANES) lanes (scale ±1 is exact).
#[inline(always)]
fn add_scaled(dst: &mut [f64], x: &Lane, scale: f64, valid: usize) {
    if valid == LANES {
        let dst = &mut dst[..LANES];
        for l in 0..LANES {
            dst[l] += scale * x[l];
        }
    } else {
        for l in 0..valid {
            dst[l] += scale * x[l];
        }
    }
}

/// The kernels of one row of segments ([`segment_kernel`] lane by lane: the regular formula
/// vectorised over a chunk, the rare on-line or on-vertex lanes by [`segment_kernel`]
/// itself) and, for every seed w[r] (already × sign/4π), the strength seeds w·v, the
/// end-point seeds −S(g1), −S(g2) (S the image's mirror) and the point seed Σ (g1 + g2),
/// with g1, g2 the kernel's gradient map applied to g_j w. Returns Σ_j sign g_j v_j (× 4π).
#[inline(always)]
fn segment_row<const K: usize>(
    sc: &SweepScratch,
    row: Row<'_>,
    ws: &[Vec3; K],
    sign: f64,
    s: &mut [Seeds; K],
    p_bar: &mut [Vec3; K],
) -> Vec3 {
    let len = row.strengths.len();
    let mut v_acc = [[0.0; LANES]; 3];
    let mut p_acc = [[[0.0; LANES]; 3]; K];
    let mut j0 = 0;
    while j0 < len {
        let valid = (len - j0).min(LANES);
        // Inputs; padding lanes get a regular unit geometry and zero strength, so they add
        // nothing.
        let pick = |v: &[f64], o: usize, pad: f64| -> Lane { load(&v[o + j0..], valid, pad) };
        let (ax, ay, az) = (
            pick(&sc.rx, row.a0, 1.0),
            pick(&sc.ry, row.a0, 0.0),
            pick(&sc.rz, row.a0, 0.0),
        );
        let (an, ai) = (pick(&sc.rn, row.a0, 1.0), pick(&sc.ri, row.a0, 1.0));
        let (bx, by, bz) = (
            pick(&sc.rx, row.b0, 0.0),
            pick(&sc.ry, row.b0, 1.0),
            pick(&sc.rz, row.b0, 0.0),
        );
        let (bn, bi) = (pick(&sc.rn, row.b0, 1.0), pick(&sc.ri, row.b0, 1.0));
        let g: Lane = load(&row.strengths[j0..], valid, 0.0);
        let cx = lanes(|l| ay[l] * bz[l] - az[l] * by[l]);
        let cy = lanes(|l| az[l] * bx[l] - ax[l] * bz[l]);
        let cz = lanes(|l| ax[l] * by[l] - ay[l] * bx[l]);
        let c2 = lanes(|l| cx[l] * cx[l] + cy[l] * cy[l] + cz[l] * cz[l]);
        let ic2 = lanes(|l| 1.0 / c2[l]);
        let dot = lanes(|l| ax[l] * bx[l] + ay[l] * by[l] + az[l] * bz[l]);
        let s12 = lanes(|l| ai[l] + bi[l]);
        let a = lanes(|l| (an[l] + bn[l] - dot[l] * s12[l]) * ic2[l]);
        let k1 = lanes(|l| ai[l] + dot[l] * ai[l] * ai[l] * ai[l]);
        let k2 = lanes(|l| bi[l] + dot[l] * bi[l] * bi[l] * bi[l]);
        let kk = lanes(|l| 2.0 * a[l] * ic2[l]);
        let mut k = [
            // v = a c
            lanes(|l| cx[l] * a[l]),
            lanes(|l| cy[l] * a[l]),
            lanes(|l| cz[l] * a[l]),
            cx,
            cy,
            cz,
            // q1 = a r2
            lanes(|l| bx[l] * a[l]),
            lanes(|l| by[l] * a[l]),
            lanes(|l| bz[l] * a[l]),
            // p1 = ∂D/∂r1/|c|² − 2a (r2 × c)/|c|²
            lanes(|l| {
                (ax[l] * k1[l] - bx[l] * s12[l]) * ic2[l] - (by[l] * cz[l] - bz[l] * cy[l]) * kk[l]
            }),
            lanes(|l| {
                (ay[l] * k1[l] - by[l] * s12[l]) * ic2[l] - (bz[l] * cx[l] - bx[l] * cz[l]) * kk[l]
            }),
            lanes(|l| {
                (az[l] * k1[l] - bz[l] * s12[l]) * ic2[l] - (bx[l] * cy[l] - by[l] * cx[l]) * kk[l]
            }),
            // q2 = −a r1
            lanes(|l| -ax[l] * a[l]),
            lanes(|l| -ay[l] * a[l]),
            lanes(|l| -az[l] * a[l]),
            // p2 = ∂D/∂r2/|c|² − 2a (c × r1)/|c|²
            lanes(|l| {
                (bx[l] * k2[l] - ax[l] * s12[l]) * ic2[l] - (cy[l] * az[l] - cz[l] * ay[l]) * kk[l]
            }),
            lanes(|l| {
                (by[l] * k2[l] - ay[l] * s12[l]) * ic2[l] - (cz[l] * ax[l] - cx[l] * az[l]) * kk[l]
            }),
            lanes(|l| {
                (bz[l] * k2[l] - az[l] * s12[l]) * ic2[l] - (cx[l] * ay[l] - cy[l] * ax[l]) * kk[l]
            }),
        ];
        // Lanes off the regular formula's domain (on the segment's line, on a vertex) or on
        // the point's own segment: a vectorised test, the rare fix-up lane by lane.
        let regular = lanes(|l| {
            let nab = an[l] * bn[l];
            let ok = (c2[l] >= ON_LINE_SIN_SQ * (nab * nab)) & (an[l] != 0.0) & (bn[l] != 0.0);
            if ok { 1.0 } else { 0.0 }
        });
        let own_lane = row.own.filter(|j| (j0..j0 + valid).contains(j));
        if regular[..valid].contains(&0.0) || own_lane.is_some() {
            for l in 0..valid {
                let own = own_lane == Some(j0 + l);
                if regular[l] == 0.0 || own {
                    let fixed = if own {
                        KernelGradient::ZERO
                    } else {
                        let rel = |x: Lane, y: Lane, z: Lane, n: Lane, i: Lane| Relative {
                            r: Vec3::new(x[l], y[l], z[l]),
                            norm: n[l],
                            inv_norm: i[l],
                        };
                        segment_kernel(&rel(ax, ay, az, an, ai), &rel(bx, by, bz, bn, bi))
                    };
                    for (c, part) in fixed.parts().iter().enumerate() {
                        for d in 0..3 {
                            k[3 * c + d][l] = part[d];
                        }
                    }
                }
            }
        }
        let [
            vx,
            vy,
            vz,
            cx,
            cy,
            cz,
            q1x,
            q1y,
            q1z,
            p1x,
            p1y,
            p1z,
            q2x,
            q2y,
            q2z,
            p2x,
            p2y,
            p2z,
        ] = k;
        for l in 0..LANES {
            let f = sign * g[l];
            v_acc[0][l] += vx[l] * f;
            v_acc[1][l] += vy[l] * f;
            v_acc[2][l] += vz[l] * f;
        }
        for r in 0..K {
            let w = ws[r];
            let (wx, wy, wz) = (
                lanes(|l| w.x * g[l]),
                lanes(|l| w.y * g[l]),
                lanes(|l| w.z * g[l]),
            );
            let wc = lanes(|l| cx[l] * wx[l] + cy[l] * wy[l] + cz[l] * wz[l]);
            let g1x = lanes(|l| q1y[l] * wz[l] - q1z[l] * wy[l] + p1x[l] * wc[l]);
            let g1y = lanes(|l| q1z[l] * wx[l] - q1x[l] * wz[l] + p1y[l] * wc[l]);
            let g1z = lanes(|l| q1x[l] * wy[l] - q1y[l] * wx[l] + p1z[l] * wc[l]);
            let g2x = lanes(|l| q2y[l] * wz[l] - q2z[l] * wy[l] + p2x[l] * wc[l]);
            let g2y = lanes(|l| q2z[l] * wx[l] - q2x[l] * wz[l] + p2y[l] * wc[l]);
            let g2z = lanes(|l| q2x[l] * wy[l] - q2y[l] * wx[l] + p2z[l] * wc[l]);
            let strength = lanes(|l| w.x * vx[l] + w.y * vy[l] + w.z * vz[l]);
            for l in 0..LANES {
                p_acc[r][0][l] += g1x[l] + g2x[l];
                p_acc[r][1][l] += g1y[l] + g2y[l];
                p_acc[r][2][l] += g1z[l] + g2z[l];
            }
            let seeds = &mut s[r];
            let strength_seeds = if row.spanwise {
                &mut seeds.span
            } else {
                &mut seeds.chord
            };
            add_scaled(
                &mut strength_seeds[row.seeds_from + j0..],
                &strength,
                1.0,
                valid,
            );
            for (end, gx, gy, gz) in [(row.a0, g1x, g1y, g1z), (row.b0, g2x, g2y, g2z)] {
                let o = end + j0;
                add_scaled(&mut seeds.ring_sx[o..], &gx, -1.0, valid);
                add_scaled(&mut seeds.ring_sy[o..], &gy, -sign, valid);
                add_scaled(&mut seeds.ring_sz[o..], &gz, -1.0, valid);
            }
        }
        j0 += LANES;
    }
    for r in 0..K {
        for c in 0..3 {
            p_bar[r][c] += p_acc[r][c].iter().sum::<f64>();
        }
    }
    Vec3::new(
        v_acc[0].iter().sum(),
        v_acc[1].iter().sum(),
        v_acc[2].iter().sum(),
    )
}

/// The portable sweep compiled with AVX2 enabled (4-lane vectors), as the builds of
/// [`crate::vlm::aic`]: the same operations in the same order, so the same bits.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use flexaero_core::Vec3;

    use super::{Seeds, SweepJob};

    /// [`super::sweep_generic`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub fn sweep<const K: usize>(
        job: &SweepJob<'_>,
        w: [Vec3; K],
        s: &mut [Seeds; K],
        p_bar: &mut [Vec3; K],
    ) -> Vec3 {
        super::sweep_generic(job, w, s, p_bar)
    }
}

/// The portable sweep compiled with AVX-512F/VL enabled (8-lane vectors), as [`avx2`].
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use flexaero_core::Vec3;

    use super::{Seeds, SweepJob};

    /// [`super::sweep_generic`] with AVX-512F/VL.
    #[target_feature(enable = "avx512f,avx512vl")]
    pub fn sweep<const K: usize>(
        job: &SweepJob<'_>,
        w: [Vec3; K],
        s: &mut [Seeds; K],
        p_bar: &mut [Vec3; K],
    ) -> Vec3 {
        super::sweep_generic(job, w, s, p_bar)
    }
}
