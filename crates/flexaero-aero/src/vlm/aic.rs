//! Aerodynamic influence coefficients and induced velocities.
//!
//! Both kernels loop over the *unique* segments of each surface image (spanwise, chordwise,
//! semi-infinite legs; see [`crate::vlm::lattice`]) with the point-to-vertex vectors P − R and
//! 1/|P − R| precomputed once per vertex in structure-of-arrays scratch, so each segment costs
//! one cross product, one dot product and one division, and the loops over a vertex row
//! vectorise. Each kernel has one portable source (`*_generic`, `#[inline(always)]`),
//! compiled three ways and chosen at run time by `kernel_build()`: for AVX-512F/VL
//! (`avx512`), for AVX2 (`avx2`) and for the baseline target. The builds differ only in
//! vector width: Rust neither contracts a·b + c into a fused multiply-add nor reassociates
//! sums, so every build performs the same operations in the same order and gives the same
//! bits, and results do not depend on the CPU. (Hand-written AVX-512 kernels with FMA, a
//! reciprocal-square-root estimate and a different summation order ran here until they were
//! replaced for that reason; see docs/benchmarks.md.) Tried and dropped in the portable code
//! (no gain measured, the loops are not limited by the division or by cache-line splits):
//! stored unit vectors r/|r|, 64-byte aligned scratch, and r0 · (â − b̂) rewritten as
//! (|a| + |b|)(1 − â · b̂) (also loses accuracy: cancellation).

use flexaero_core::Vec3;
use rayon::prelude::*;

use super::biot_savart::{INV_FOUR_PI, TINY};
use super::lattice::{Lattice, LatticeSurface};

/// Below this many points the kernels run on the calling thread (the rayon hand-off costs
/// more than the work).
const SEQUENTIAL_BELOW: usize = 64;

/// Per-thread scratch of the influence kernels (sized by [`KernelScratch::fit`]).
#[derive(Debug, Clone, Default)]
pub struct KernelScratch {
    rx: Vec<f64>,
    ry: Vec<f64>,
    rz: Vec<f64>,
    ri: Vec<f64>,
    span: Vec<f64>,
    chord: Vec<f64>,
    leg: Vec<f64>,
    tx: Vec<f64>,
    ty: Vec<f64>,
    tz: Vec<f64>,
}

impl KernelScratch {
    /// Grows the buffers to fit the largest surface of `lattice` (no-op when they fit).
    pub fn fit(&mut self, lattice: &Lattice) {
        let mut nv = 0;
        let mut nspan = 0;
        let mut nchord = 0;
        let mut nleg = 0;
        for s in &lattice.surfaces {
            nv = nv.max((s.nc + 1) * (s.ns + 1));
            nspan = nspan.max(s.nc * s.ns);
            nchord = nchord.max(s.nc * (s.ns + 1));
            nleg = nleg.max(s.ns + 1);
        }
        let grow = |b: &mut Vec<f64>, len: usize| {
            if b.len() < len {
                b.resize(len, 0.0);
            }
        };
        for b in [&mut self.rx, &mut self.ry, &mut self.rz, &mut self.ri] {
            grow(b, nv);
        }
        grow(&mut self.span, nspan);
        grow(&mut self.chord, nchord);
        for b in [&mut self.leg, &mut self.tx, &mut self.ty, &mut self.tz] {
            grow(b, nleg);
        }
    }
}

/// Net circulations of the unique segments of every surface, from the ring circulations.
#[derive(Debug, Clone, Default)]
pub struct SegmentStrengths {
    span: Vec<Vec<f64>>,
    chord: Vec<Vec<f64>>,
    leg: Vec<Vec<f64>>,
}

impl SegmentStrengths {
    /// Fills the net segment circulations from the ring circulations `gamma` (global panel
    /// order); see the segment rules in [`crate::vlm::lattice`].
    pub fn update(&mut self, lattice: &Lattice, gamma: &[f64]) {
        let n = lattice.surfaces.len();
        self.span.resize_with(n, Vec::new);
        self.chord.resize_with(n, Vec::new);
        self.leg.resize_with(n, Vec::new);
        for (k, s) in lattice.surfaces.iter().enumerate() {
            let (nc, ns) = (s.nc, s.ns);
            let g = &gamma[s.panel_offset..s.panel_offset + nc * ns];
            let at = |i: usize, j: usize| g[i * ns + j];
            let sp = &mut self.span[k];
            sp.clear();
            for i in 0..nc {
                for j in 0..ns {
                    let prev = if i > 0 { at(i - 1, j) } else { 0.0 };
                    sp.push(at(i, j) - prev);
                }
            }
            let ch = &mut self.chord[k];
            ch.clear();
            for i in 0..nc {
                for j in 0..=ns {
                    let left = if j > 0 { at(i, j - 1) } else { 0.0 };
                    let right = if j < ns { at(i, j) } else { 0.0 };
                    ch.push(left - right);
                }
            }
            let lg = &mut self.leg[k];
            lg.clear();
            for j in 0..=ns {
                let left = if j > 0 { at(nc - 1, j - 1) } else { 0.0 };
                let right = if j < ns { at(nc - 1, j) } else { 0.0 };
                lg.push(left - right);
            }
        }
    }
}

/// Fills r = P − R and 1/|r| for the `nv` vertices of one image.
#[inline(always)]
fn vertex_offsets(p: Vec3, lattice: &Lattice, offset: usize, nv: usize, s: &mut KernelScratch) {
    let vx = &lattice.vx[offset..offset + nv];
    let vy = &lattice.vy[offset..offset + nv];
    let vz = &lattice.vz[offset..offset + nv];
    let rx = &mut s.rx[..nv];
    let ry = &mut s.ry[..nv];
    let rz = &mut s.rz[..nv];
    let ri = &mut s.ri[..nv];
    for q in 0..nv {
        let x = p.x - vx[q];
        let y = p.y - vy[q];
        let z = p.z - vz[q];
        rx[q] = x;
        ry[q] = y;
        rz[q] = z;
        ri[q] = 1.0 / (x * x + y * y + z * z).sqrt().max(1e-150);
    }
}

/// n · (4π v) of the finite segments a[q] → b[q] = a[q] + stride, q in 0..len, accumulated
/// as out[q] += sign · n · v (Katz & Plotkin eq. 10.115 with the core of
/// [`super::biot_savart::segment_velocity`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn normal_wash_segments(
    n: Vec3,
    r: (&[f64], &[f64], &[f64], &[f64]),
    a0: usize,
    stride: usize,
    core: &[f64],
    sign: f64,
    out: &mut [f64],
) {
    let len = out.len();
    let (rx, ry, rz, ri) = r;
    let (ax, ay, az, ai) = (
        &rx[a0..a0 + len],
        &ry[a0..a0 + len],
        &rz[a0..a0 + len],
        &ri[a0..a0 + len],
    );
    let b0 = a0 + stride;
    let (bx, by, bz, bi) = (
        &rx[b0..b0 + len],
        &ry[b0..b0 + len],
        &rz[b0..b0 + len],
        &ri[b0..b0 + len],
    );
    let core = &core[..len];
    for q in 0..len {
        let cx = ay[q] * bz[q] - az[q] * by[q];
        let cy = az[q] * bx[q] - ax[q] * bz[q];
        let cz = ax[q] * by[q] - ay[q] * bx[q];
        let c2 = cx * cx + cy * cy + cz * cz;
        let r0x = ax[q] - bx[q];
        let r0y = ay[q] - by[q];
        let r0z = az[q] - bz[q];
        let d = r0x * (ax[q] * ai[q] - bx[q] * bi[q])
            + r0y * (ay[q] * ai[q] - by[q] * bi[q])
            + r0z * (az[q] * ai[q] - bz[q] * bi[q]);
        let nc = n.x * cx + n.y * cy + n.z * cz;
        out[q] += sign * nc * d / (c2 + core[q] + TINY);
    }
}

/// Σ x with eight independent accumulators (vectorises).
#[inline(always)]
fn lane_sum(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = x.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..8 {
            acc[l] += c[l];
        }
    }
    acc.iter().sum::<f64>() + rest.iter().sum::<f64>()
}

/// g · 4π v of one finite segment from the point-to-end vectors (a, 1/|a|), (b, 1/|b|).
#[inline(always)]
fn segment_term(
    a: (f64, f64, f64, f64),
    b: (f64, f64, f64, f64),
    core: f64,
    g: f64,
) -> (f64, f64, f64) {
    let (ax, ay, az, ai) = a;
    let (bx, by, bz, bi) = b;
    let cx = ay * bz - az * by;
    let cy = az * bx - ax * bz;
    let cz = ax * by - ay * bx;
    let c2 = cx * cx + cy * cy + cz * cz;
    let d = (ax - bx) * (ax * ai - bx * bi)
        + (ay - by) * (ay * ai - by * bi)
        + (az - bz) * (az * ai - bz * bi);
    let f = g * d / (c2 + core + TINY);
    (f * cx, f * cy, f * cz)
}

/// 4π v of the finite segments a[q] → a[q] + stride with strengths g[q], accumulated;
/// segment `skip` (the evaluation point's own segment, or usize::MAX) is left out: its
/// exact contribution on its own line is zero, and the floating-point r1 × r2 ≈ 1e-16 r²
/// would otherwise be amplified by 1/core.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn velocity_segments(
    r: (&[f64], &[f64], &[f64], &[f64]),
    a0: usize,
    stride: usize,
    core: &[f64],
    g: &[f64],
    sign: f64,
    skip: usize,
    t: (&mut [f64], &mut [f64], &mut [f64]),
) -> Vec3 {
    let len = g.len();
    let (rx, ry, rz, ri) = r;
    let (ax, ay, az, ai) = (
        &rx[a0..a0 + len],
        &ry[a0..a0 + len],
        &rz[a0..a0 + len],
        &ri[a0..a0 + len],
    );
    let b0 = a0 + stride;
    let (bx, by, bz, bi) = (
        &rx[b0..b0 + len],
        &ry[b0..b0 + len],
        &rz[b0..b0 + len],
        &ri[b0..b0 + len],
    );
    let core = &core[..len];
    // Two passes so both vectorise: element-wise terms into scratch, then lane sums
    // (floating-point reductions are not reordered by the compiler).
    let (tx, ty, tz) = t;
    let (tx, ty, tz) = (&mut tx[..len], &mut ty[..len], &mut tz[..len]);
    for q in 0..len {
        let gq = if q == skip { 0.0 } else { g[q] };
        let (x, y, z) = segment_term(
            (ax[q], ay[q], az[q], ai[q]),
            (bx[q], by[q], bz[q], bi[q]),
            core[q],
            gq,
        );
        tx[q] = x;
        ty[q] = y;
        tz[q] = z;
    }
    let (vx, vy, vz) = (lane_sum(tx), lane_sum(ty), lane_sum(tz));
    Vec3::new(vx, vy, vz) * sign
}

/// 4π v of the unit-strength semi-infinite leg from vertex a0 + q along `d`; see
/// [`super::biot_savart::semi_infinite_velocity`].
#[inline(always)]
fn leg_velocity(
    r: (&[f64], &[f64], &[f64], &[f64]),
    a0: usize,
    d: Vec3,
    core: &[f64],
    q: usize,
) -> Vec3 {
    let (rx, ry, rz, ri) = r;
    let rr = Vec3::new(rx[a0 + q], ry[a0 + q], rz[a0 + q]);
    let c = d.cross(&rr);
    c * ((1.0 + d.dot(&rr) * ri[a0 + q]) / (c.norm_squared() + core[q] + TINY))
}

/// The point-to-vertex vectors and inverse distances of the current image.
#[inline(always)]
fn image_scratch(s: &KernelScratch) -> (&[f64], &[f64], &[f64], &[f64]) {
    (&s.rx, &s.ry, &s.rz, &s.ri)
}

/// Influence of every ring of `surf` on the normal velocity at `p` (effective normal `n`),
/// written into `row` (length nc·ns, this surface's panel order), per unit circulation.
#[inline(always)]
fn normal_wash_surface(
    p: Vec3,
    n: Vec3,
    lattice: &Lattice,
    surf: &LatticeSurface,
    s: &mut KernelScratch,
    row: &mut [f64],
) {
    let (nc, ns) = (surf.nc, surf.ns);
    let nn = ns + 1;
    let nv = (nc + 1) * nn;
    s.span[..nc * ns].fill(0.0);
    s.chord[..nc * nn].fill(0.0);
    s.leg[..nn].fill(0.0);
    for image in &surf.images {
        vertex_offsets(p, lattice, image.vertex_offset, nv, s);
        let mut span = std::mem::take(&mut s.span);
        let mut chord = std::mem::take(&mut s.chord);
        let mut leg = std::mem::take(&mut s.leg);
        {
            let r = image_scratch(s);
            for i in 0..nc {
                normal_wash_segments(
                    n,
                    r,
                    i * nn,
                    1,
                    &surf.core_span[i * ns..(i + 1) * ns],
                    image.sign,
                    &mut span[i * ns..(i + 1) * ns],
                );
                normal_wash_segments(
                    n,
                    r,
                    i * nn,
                    nn,
                    &surf.core_chord[i * nn..(i + 1) * nn],
                    image.sign,
                    &mut chord[i * nn..(i + 1) * nn],
                );
            }
            for (q, l) in leg[..nn].iter_mut().enumerate() {
                *l += image.sign
                    * n.dot(&leg_velocity(
                        r,
                        nc * nn,
                        lattice.wake_dir,
                        &surf.core_leg,
                        q,
                    ));
            }
        }
        s.span = span;
        s.chord = chord;
        s.leg = leg;
    }
    // Ring combination: front span − back span (or legs) + right chord − left chord.
    for i in 0..nc {
        let out = &mut row[i * ns..(i + 1) * ns];
        let sp = &s.span[i * ns..(i + 1) * ns];
        let ch = &s.chord[i * nn..(i + 1) * nn];
        if i + 1 < nc {
            let back = &s.span[(i + 1) * ns..(i + 2) * ns];
            for j in 0..ns {
                out[j] = INV_FOUR_PI * (sp[j] - back[j] + ch[j + 1] - ch[j]);
            }
        } else {
            let lg = &s.leg[..nn];
            for j in 0..ns {
                out[j] = INV_FOUR_PI * (sp[j] + lg[j + 1] - lg[j] + ch[j + 1] - ch[j]);
            }
        }
    }
}

/// Writes one influence row: a_k,m = n_k · v_m(C_k) for every ring m of every surface, with
/// the widest build of the portable kernel this CPU runs (`kernel_build()`; every build
/// gives the same bits).
pub fn aic_row(lattice: &Lattice, k: usize, s: &mut KernelScratch, row: &mut [f64]) {
    // SAFETY: `kernel_build` returns a build whose features this CPU has.
    unsafe { aic_row_in(kernel_build(), lattice, k, s, row) }
}

/// [`aic_row`] with the given build.
///
/// # Safety
/// The CPU must have the features of `build` ([`KernelBuild::runs_here`]).
#[inline]
unsafe fn aic_row_in(
    build: KernelBuild,
    lattice: &Lattice,
    k: usize,
    s: &mut KernelScratch,
    row: &mut [f64],
) {
    match build {
        // SAFETY (both arms): the caller guarantees the build's features.
        #[cfg(target_arch = "x86_64")]
        KernelBuild::Avx512 => unsafe { avx512::aic_row(lattice, k, s, row) },
        #[cfg(target_arch = "x86_64")]
        KernelBuild::Avx2 => unsafe { avx2::aic_row(lattice, k, s, row) },
        _ => aic_row_generic(lattice, k, s, row),
    }
}

/// The builds of the portable VLM kernels (here and in [`super::solve`]), widest first.
/// They differ only in the vector instructions the compiler may use, never in the
/// arithmetic, so they give the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(super) enum KernelBuild {
    /// Compiled for AVX-512F/VL (8-lane vectors; module `avx512`).
    Avx512,
    /// Compiled for AVX2 (4-lane vectors; module `avx2`).
    Avx2,
    /// Compiled for the baseline target (x86-64: 2-lane SSE2).
    Baseline,
}

impl KernelBuild {
    /// Whether this CPU has the build's features (the checks are cached by the standard
    /// library).
    pub(super) fn runs_here(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Self::Avx512 => {
                    std::is_x86_feature_detected!("avx512f")
                        && std::is_x86_feature_detected!("avx512vl")
                }
                Self::Avx2 => std::is_x86_feature_detected!("avx2"),
                Self::Baseline => true,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == Self::Baseline
        }
    }

    /// Every build this CPU runs, widest first (the baseline always).
    #[cfg(test)]
    pub(super) fn detected() -> Vec<Self> {
        [Self::Avx512, Self::Avx2, Self::Baseline]
            .into_iter()
            .filter(|b| b.runs_here())
            .collect()
    }
}

/// The widest kernel build this CPU runs: the one the dispatchers use.
pub(super) fn kernel_build() -> KernelBuild {
    [KernelBuild::Avx512, KernelBuild::Avx2]
        .into_iter()
        .find(|b| b.runs_here())
        .unwrap_or(KernelBuild::Baseline)
}

/// The builds a kernel-equality test covers: every build this CPU runs. Asserts that the
/// dispatched build is among them and reports which ran (`family` names the kernels).
#[cfg(test)]
pub(super) fn builds_under_test(family: &str) -> Vec<KernelBuild> {
    let builds = KernelBuild::detected();
    let dispatched = kernel_build();
    assert!(builds.contains(&KernelBuild::Baseline));
    assert!(
        builds.contains(&dispatched),
        "{family}: dispatched build {dispatched:?} not among the tested {builds:?}"
    );
    eprintln!("{family}: builds tested {builds:?}, dispatched {dispatched:?}");
    builds
}

/// Asserts that `got` and `want` are the same f64 values bit for bit (so also the same
/// zeros' signs and NaNs), naming the first entry that differs.
#[cfg(test)]
#[track_caller]
pub(super) fn assert_same_bits(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    if let Some(i) = (0..got.len()).find(|&i| got[i].to_bits() != want[i].to_bits()) {
        panic!(
            "{what}: entry {i} is {:e}, the portable code gives {:e}",
            got[i], want[i]
        );
    }
}

#[inline(always)]
fn aic_row_generic(lattice: &Lattice, k: usize, s: &mut KernelScratch, row: &mut [f64]) {
    let p = lattice.collocation[k];
    let n = lattice.normal_eff[k];
    for surf in &lattice.surfaces {
        let m = surf.nc * surf.ns;
        normal_wash_surface(
            p,
            n,
            lattice,
            surf,
            s,
            &mut row[surf.panel_offset..surf.panel_offset + m],
        );
    }
}

/// Assembles the aerodynamic influence matrix A (row-major, `n_panels × n_panels`, into the
/// caller's storage `aic`): A_km is the physical normal velocity at collocation point k
/// induced by ring m (with its wake legs and mirror image) of unit circulation,
/// A_km = n_k · (u'/β, v', w')_m, where (u', v', w') is the incompressible Biot–Savart velocity
/// in the Prandtl–Glauert stretched frame (see [`crate::vlm`]). Rows are computed in parallel
/// (rayon) with one scratch per chunk from `scratch` (at least one).
pub fn assemble_aic_into(aic: &mut [f64], lattice: &Lattice, scratch: &mut [KernelScratch]) {
    let n = lattice.n_panels;
    assert_eq!(aic.len(), n * n, "aic storage must be n_panels^2");
    assert!(!scratch.is_empty());
    for s in scratch.iter_mut() {
        s.fit(lattice);
    }
    if n < SEQUENTIAL_BELOW {
        for (k, row) in aic.chunks_mut(n).enumerate() {
            aic_row(lattice, k, &mut scratch[0], row);
        }
        return;
    }
    let rows_per_chunk = n.div_ceil(scratch.len()).max(1);
    aic.par_chunks_mut(rows_per_chunk * n)
        .zip(scratch.par_iter_mut())
        .enumerate()
        .for_each(|(c, (block, s))| {
            for (r, row) in block.chunks_mut(n).enumerate() {
                aic_row(lattice, c * rows_per_chunk + r, s, row);
            }
        });
}

/// Which spanwise segment (surface, panel index i·ns + j) a velocity point sits on; its own
/// (zero) contribution is skipped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OwnSegment {
    /// Surface index.
    pub surface: usize,
    /// Spanwise-segment index i·ns + j of the modelled image.
    pub segment: usize,
}

/// Physical induced velocity at `p` (a point in the stretched frame) from all rings with the
/// net segment strengths `g`: v = (u'/β, v', w') (Prandtl–Glauert, see [`crate::vlm`]).
/// `own`: the bound segment `p` lies on, if any (its contribution is exactly zero).
pub fn induced_velocity(
    p: Vec3,
    own: Option<OwnSegment>,
    lattice: &Lattice,
    g: &SegmentStrengths,
    s: &mut KernelScratch,
) -> Vec3 {
    // SAFETY: `kernel_build` returns a build whose features this CPU has.
    unsafe { induced_velocity_in(kernel_build(), p, own, lattice, g, s) }
}

/// [`induced_velocity`] with the given build.
///
/// # Safety
/// The CPU must have the features of `build` ([`KernelBuild::runs_here`]).
#[inline]
unsafe fn induced_velocity_in(
    build: KernelBuild,
    p: Vec3,
    own: Option<OwnSegment>,
    lattice: &Lattice,
    g: &SegmentStrengths,
    s: &mut KernelScratch,
) -> Vec3 {
    match build {
        // SAFETY (both arms): the caller guarantees the build's features.
        #[cfg(target_arch = "x86_64")]
        KernelBuild::Avx512 => unsafe { avx512::induced_velocity(p, own, lattice, g, s) },
        #[cfg(target_arch = "x86_64")]
        KernelBuild::Avx2 => unsafe { avx2::induced_velocity(p, own, lattice, g, s) },
        _ => induced_velocity_generic(p, own, lattice, g, s),
    }
}

#[inline(always)]
fn induced_velocity_generic(
    p: Vec3,
    own: Option<OwnSegment>,
    lattice: &Lattice,
    g: &SegmentStrengths,
    s: &mut KernelScratch,
) -> Vec3 {
    let mut v = Vec3::zeros();
    for (k, surf) in lattice.surfaces.iter().enumerate() {
        let (nc, ns) = (surf.nc, surf.ns);
        let nn = ns + 1;
        let nv = (nc + 1) * nn;
        for (m, image) in surf.images.iter().enumerate() {
            vertex_offsets(p, lattice, image.vertex_offset, nv, s);
            let KernelScratch {
                rx,
                ry,
                rz,
                ri,
                tx,
                ty,
                tz,
                ..
            } = &mut *s;
            let r = (&rx[..], &ry[..], &rz[..], &ri[..]);
            let skip_seg = match own {
                Some(o) if o.surface == k && m == 0 => o.segment,
                _ => usize::MAX,
            };
            for i in 0..nc {
                let skip = if skip_seg / ns == i && skip_seg != usize::MAX {
                    skip_seg % ns
                } else {
                    usize::MAX
                };
                v += velocity_segments(
                    r,
                    i * nn,
                    1,
                    &surf.core_span[i * ns..(i + 1) * ns],
                    &g.span[k][i * ns..(i + 1) * ns],
                    image.sign,
                    skip,
                    (&mut tx[..], &mut ty[..], &mut tz[..]),
                );
                v += velocity_segments(
                    r,
                    i * nn,
                    nn,
                    &surf.core_chord[i * nn..(i + 1) * nn],
                    &g.chord[k][i * nn..(i + 1) * nn],
                    image.sign,
                    usize::MAX,
                    (&mut tx[..], &mut ty[..], &mut tz[..]),
                );
            }
            for q in 0..nn {
                v += leg_velocity(r, nc * nn, lattice.wake_dir, &surf.core_leg, q)
                    * (image.sign * g.leg[k][q]);
            }
        }
    }
    let v = v * INV_FOUR_PI;
    Vec3::new(v.x / lattice.beta, v.y, v.z)
}

/// Physical induced velocities at the bound-segment midpoints of every panel (global panel
/// order), in parallel; each point skips its own segment.
pub fn bound_velocities_into(
    out: &mut [Vec3],
    lattice: &Lattice,
    g: &SegmentStrengths,
    scratch: &mut [KernelScratch],
) {
    let points = &lattice.bound_mid_stretched;
    assert_eq!(points.len(), out.len());
    for s in scratch.iter_mut() {
        s.fit(lattice);
    }
    // Owner surface of every global panel index.
    let owner = |k: usize| {
        let surface = lattice
            .surfaces
            .iter()
            .rposition(|s| s.panel_offset <= k)
            .unwrap_or(0);
        OwnSegment {
            surface,
            segment: k - lattice.surfaces[surface].panel_offset,
        }
    };
    if points.len() < SEQUENTIAL_BELOW {
        for (k, o) in out.iter_mut().enumerate() {
            *o = induced_velocity(points[k], Some(owner(k)), lattice, g, &mut scratch[0]);
        }
        return;
    }
    let per = points.len().div_ceil(scratch.len()).max(1);
    out.par_chunks_mut(per)
        .enumerate()
        .zip(scratch.par_iter_mut())
        .for_each(|((c, o), s)| {
            for (r, o) in o.iter_mut().enumerate() {
                let k = c * per + r;
                *o = induced_velocity(points[k], Some(owner(k)), lattice, g, s);
            }
        });
}

/// The portable kernels compiled with AVX2 enabled (4-lane vectors for the loops the compiler
/// vectorises; the baseline x86-64 target has only 2-lane SSE2). The arithmetic is the
/// portable code's, operation for operation (no reassociation), so the results are the
/// same bits.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use flexaero_core::Vec3;

    use super::{KernelScratch, OwnSegment, SegmentStrengths};
    use crate::vlm::lattice::Lattice;

    /// [`super::aic_row_generic`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub fn aic_row(lattice: &Lattice, k: usize, s: &mut KernelScratch, row: &mut [f64]) {
        super::aic_row_generic(lattice, k, s, row)
    }

    /// [`super::induced_velocity_generic`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub fn induced_velocity(
        p: Vec3,
        own: Option<OwnSegment>,
        lattice: &Lattice,
        g: &SegmentStrengths,
        s: &mut KernelScratch,
    ) -> Vec3 {
        super::induced_velocity_generic(p, own, lattice, g, s)
    }
}

/// The portable kernels compiled with AVX-512F/VL enabled (8-lane vectors), as [`avx2`]:
/// the same operations in the same order, so the same bits. (AVX-512F implies FMA, but the
/// compiler fuses a·b + c only where the source asks for it, as `f64::mul_add` does; the
/// kernels do not.)
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use flexaero_core::Vec3;

    use super::{KernelScratch, OwnSegment, SegmentStrengths};
    use crate::vlm::lattice::Lattice;

    /// [`super::aic_row_generic`] with AVX-512F/VL.
    #[target_feature(enable = "avx512f,avx512vl")]
    pub fn aic_row(lattice: &Lattice, k: usize, s: &mut KernelScratch, row: &mut [f64]) {
        super::aic_row_generic(lattice, k, s, row)
    }

    /// [`super::induced_velocity_generic`] with AVX-512F/VL.
    #[target_feature(enable = "avx512f,avx512vl")]
    pub fn induced_velocity(
        p: Vec3,
        own: Option<OwnSegment>,
        lattice: &Lattice,
        g: &SegmentStrengths,
        s: &mut KernelScratch,
    ) -> Vec3 {
        super::induced_velocity_generic(p, own, lattice, g, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::{Spacing, WingSpec};
    use crate::{FreeStream, VlmSettings};

    /// A symmetric cambered, swept, cosine-spaced wing (100 × 4 panels, mirror image) and a
    /// smaller non-symmetric fin of a different size (so the shared scratch holds stale data
    /// of the larger surface beyond the smaller one's length), at M = 0.5: 415 panels.
    fn lattice(core_radius: f64) -> Lattice {
        let mut w = WingSpec::rectangular(8.0, 100, 4);
        w.span_spacing = Spacing::Cosine;
        w.camber = Some((0.03, 0.4));
        w.sweep = 20f64.to_radians();
        w.taper = 0.4;
        let mut fin = WingSpec::rectangular(3.0, 5, 3);
        fin.origin = Vec3::new(3.0, 0.7, 0.4);
        fin.dihedral = 60f64.to_radians();
        let flow = FreeStream::from_angles(100.0, 3f64.to_radians(), 0.0, 1.0, 0.5);
        let mut l = Lattice::default();
        l.rebuild(
            &[w.half_mesh(), fin.full_mesh()],
            &flow,
            &VlmSettings { core_radius },
        )
        .unwrap();
        l
    }

    /// Net segment strengths of the ring circulations Γ_k = 1 + sin(0.37 k).
    fn test_strengths(l: &Lattice) -> SegmentStrengths {
        let gamma: Vec<f64> = (0..l.n_panels)
            .map(|k| 1.0 + (k as f64 * 0.37).sin())
            .collect();
        let mut g = SegmentStrengths::default();
        g.update(l, &gamma);
        g
    }

    /// The surface and spanwise segment that global panel `k`'s bound midpoint lies on.
    fn owner(l: &Lattice, k: usize) -> OwnSegment {
        let surface = l
            .surfaces
            .iter()
            .rposition(|s| s.panel_offset <= k)
            .unwrap();
        OwnSegment {
            surface,
            segment: k - l.surfaces[surface].panel_offset,
        }
    }

    /// Every build of the influence-row kernel this CPU runs (the baseline always, AVX2 and
    /// AVX-512F/VL where detected) gives the portable code's rows to the bit on a lattice with
    /// two surfaces of different sizes, one of them mirrored, and the dispatched build is
    /// among those tested. On a CPU without AVX-512 the AVX-512 build is not in the list and
    /// does not run here; that is not a skip: it is the same portable source compiled for
    /// wider vectors (Rust neither contracts nor reassociates), and CI machines with
    /// AVX-512 run this test on it.
    #[test]
    fn influence_rows_of_every_build_equal_portable_bit_for_bit() {
        let builds = builds_under_test("influence rows");
        let l = lattice(1e-7);
        let n = l.n_panels;
        let mut s = KernelScratch::default();
        s.fit(&l);
        let (mut got, mut want) = (vec![0.0; n], vec![0.0; n]);
        for k in 0..n {
            aic_row_generic(&l, k, &mut s, &mut want);
            for &build in &builds {
                // SAFETY: `builds_under_test` lists only builds this CPU runs.
                unsafe { aic_row_in(build, &l, k, &mut s, &mut got) };
                assert_same_bits(&got, &want, &format!("{build:?}, row {k}"));
            }
        }
    }

    /// Every build of the induced-velocity kernel this CPU runs gives the portable code's
    /// velocities to the bit, at the bound midpoints (own segment skipped) and at the
    /// collocation points (nothing skipped), and the dispatched build is among those tested.
    /// On a CPU without AVX-512 the AVX-512 build is not in the list; that is not a skip, for
    /// the reason given at [`influence_rows_of_every_build_equal_portable_bit_for_bit`].
    #[test]
    fn induced_velocities_of_every_build_equal_portable_bit_for_bit() {
        let builds = builds_under_test("induced velocities");
        let l = lattice(1e-7);
        let mut s = KernelScratch::default();
        s.fit(&l);
        let g = test_strengths(&l);
        for k in 0..l.n_panels {
            let points = [
                (l.bound_mid_stretched[k], Some(owner(&l, k))),
                (l.collocation[k], None),
            ];
            for (p, own) in points {
                let want = induced_velocity_generic(p, own, &l, &g, &mut s);
                for &build in &builds {
                    // SAFETY: `builds_under_test` lists only builds this CPU runs.
                    let got = unsafe { induced_velocity_in(build, p, own, &l, &g, &mut s) };
                    let what = format!("{build:?}, point {k}, {own:?}");
                    assert_same_bits(got.as_slice(), want.as_slice(), &what);
                }
            }
        }
    }

    /// The dispatchers give the portable code's bits: the parallel assembly (every row
    /// through [`aic_row`]) and the parallel bound-midpoint velocities (through
    /// [`induced_velocity`]) on the two-surface lattice with a mirror image.
    #[test]
    fn dispatched_kernels_equal_portable_bit_for_bit() {
        eprintln!("dispatched build {:?}", kernel_build());
        let l = lattice(1e-7);
        let n = l.n_panels;
        assert!(n >= SEQUENTIAL_BELOW, "the parallel paths are tested");
        let mut scratch = vec![KernelScratch::default(); 3];
        let mut aic = vec![0.0; n * n];
        assemble_aic_into(&mut aic, &l, &mut scratch);
        let s = &mut scratch[0];
        let mut want = vec![0.0; n];
        for (k, row) in aic.chunks(n).enumerate() {
            aic_row_generic(&l, k, s, &mut want);
            assert_same_bits(row, &want, &format!("row {k}"));
        }
        let g = test_strengths(&l);
        let mut v = vec![Vec3::zeros(); n];
        bound_velocities_into(&mut v, &l, &g, &mut scratch);
        for (k, v) in v.iter().enumerate() {
            let p = l.bound_mid_stretched[k];
            let want = induced_velocity_generic(p, Some(owner(&l, k)), &l, &g, &mut scratch[0]);
            assert_same_bits(v.as_slice(), want.as_slice(), &format!("point {k}"));
        }
    }
}
