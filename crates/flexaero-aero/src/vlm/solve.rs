//! Linear solution of the vortex-lattice system A Γ = b.
//!
//! - Small systems (n ≤ [`DENSE_LIMIT`]) on the first call: dense LU with partial pivoting
//!   (faer, sequential).
//! - Large systems on the first call: restarted GMRES (Saad & Schultz, SIAM J. Sci. Stat.
//!   Comput. 7(3), 1986) with a two-level right preconditioner: a coarse correction on one
//!   unknown per chordwise strip (Galerkin coarse matrix A_c = Zᵀ A Z, Z the strip indicator
//!   weighted by the cumulative flat-plate chordwise loading shape of the ring circulations,
//!   which captures the long-range spanwise coupling of the trailing vortices) followed by
//!   block Jacobi on groups of whole chordwise strips (the strongly coupled near field):
//!   M⁻¹ r = Z y + B⁻¹ (r − A Z y), y = A_c⁻¹ Zᵀ r (multiplicative two-level Schwarz; Smith,
//!   Bjørstad & Gropp, *Domain Decomposition*, 1996, §1.5), with A Z precomputed. Products
//!   with Z run over runs of consecutive unknowns in consecutive strips (the chordwise panel
//!   rows), so they vectorise; the block triangular solves use multi-accumulator dot
//!   products. Measured at n = 1000 (100 × 10 panels, 2 threads): 21 iterations to the
//!   1e-11 residual; larger blocks or two extra chordwise coarse modes per strip cut that only
//!   to 17–20 at a higher factorisation cost, and a dense LU (faer, 12–15 ms with 1–2
//!   threads) is slower than the whole preconditioned GMRES solve (≈ 4 ms).
//! - Later calls with the same number of unknowns (a slightly deformed mesh in a coupling
//!   loop): GMRES warm-started from the previous Γ, preconditioned by the previous
//!   factorisation (dense LU or block Jacobi); if it does not converge within
//!   [`REUSE_MAX_ITERATIONS`], the current matrix is factorised afresh. A reused block-Jacobi
//!   preconditioner that needed more than [`UPGRADE_ITERATIONS`] is replaced by a dense LU of
//!   the current matrix (n ≤ [`UPGRADE_LIMIT`]), so the rest of a coupling loop converges in
//!   a few iterations per solve.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve as lu_solve};
use faer::perm::PermRef;
use faer::{MatMut, Par};
use rayon::prelude::*;

use super::aic::{KernelBuild, kernel_build};

/// Largest system solved by a fresh dense LU on a first call.
pub const DENSE_LIMIT: usize = 400;
/// Krylov subspace dimension before a restart.
pub const KRYLOV_DIM: usize = 40;
/// Iteration budget of a reused preconditioner before refactorising.
pub const REUSE_MAX_ITERATIONS: usize = 40;
/// Iteration budget of a fresh block-Jacobi GMRES before falling back to dense LU.
pub const FRESH_MAX_ITERATIONS: usize = 200;
/// A reused block-Jacobi preconditioner that needed more GMRES iterations than this is
/// replaced by a dense LU (for n ≤ [`UPGRADE_LIMIT`]) after the solve.
pub const UPGRADE_ITERATIONS: usize = 8;
/// Largest system whose block-Jacobi preconditioner is upgraded to a dense LU during
/// repeated solves (LU ≈ 27 ms at n = 1000 on one core, amortised over a coupling loop).
pub const UPGRADE_LIMIT: usize = 1600;
/// Relative residual ‖b − AΓ‖/‖b‖ at which GMRES stops.
pub const RELATIVE_TOLERANCE: f64 = 1e-11;

/// Index groups of the large-system preconditioner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PreconditionerLayout {
    /// Block-Jacobi groups (unknown indices); empty: always dense LU.
    pub blocks: Vec<Vec<usize>>,
    /// Coarse-level groups, one coarse unknown each (may be empty: no coarse level).
    pub strips: Vec<Vec<usize>>,
    /// Coarse basis value of every unknown (empty: all ones).
    pub weights: Vec<f64>,
}

/// How the last system was solved (work counters for tests and diagnostics).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SolveStats {
    /// A new factorisation (dense LU or block Jacobi) was computed.
    pub factorised: bool,
    /// The factorisation used was a dense LU (else block Jacobi).
    pub dense: bool,
    /// GMRES iterations (0 for a direct solve).
    pub gmres_iterations: usize,
}

#[derive(Debug, Clone, Default)]
struct DenseBlock {
    idx: Vec<usize>,
    lu: Vec<f64>, // row-major
    piv: Vec<usize>,
    work: Vec<f64>,
}

impl DenseBlock {
    /// LU with partial pivoting (Golub & Van Loan, *Matrix Computations*, 4th ed., Alg. 3.4.1)
    /// of the rows and columns `idx` of the row-major n × n matrix `a`, with the widest build
    /// this CPU runs ([`kernel_build`]; every build gives the same bits).
    fn factor(&mut self, a: &[f64], n: usize) {
        // SAFETY: `kernel_build` returns a build whose features this CPU has.
        unsafe { self.factor_in(kernel_build(), a, n) }
    }

    /// [`Self::factor`] with the given build.
    ///
    /// # Safety
    /// The CPU must have the features of `build` ([`KernelBuild::runs_here`]).
    #[inline]
    unsafe fn factor_in(&mut self, build: KernelBuild, a: &[f64], n: usize) {
        match build {
            // SAFETY (both arms): the caller guarantees the build's features.
            #[cfg(target_arch = "x86_64")]
            KernelBuild::Avx512 => unsafe { avx512::factor(self, a, n) },
            #[cfg(target_arch = "x86_64")]
            KernelBuild::Avx2 => unsafe { avx2::factor(self, a, n) },
            _ => self.factor_generic(a, n),
        }
    }

    #[inline(always)]
    fn factor_generic(&mut self, a: &[f64], n: usize) {
        let m = self.idx.len();
        self.lu.resize(m * m, 0.0);
        self.piv.resize(m, 0);
        for (r, &gi) in self.idx.iter().enumerate() {
            for (c, &gj) in self.idx.iter().enumerate() {
                self.lu[r * m + c] = a[gi * n + gj];
            }
        }
        let lu = &mut self.lu;
        for k in 0..m {
            let mut p = k;
            let mut best = lu[k * m + k].abs();
            for r in k + 1..m {
                let v = lu[r * m + k].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            self.piv[k] = p;
            if p != k {
                for c in 0..m {
                    lu.swap(k * m + c, p * m + c);
                }
            }
            let d = lu[k * m + k];
            let d = if d.abs() > 0.0 { d } else { f64::MIN_POSITIVE };
            for r in k + 1..m {
                let f = lu[r * m + k] / d;
                lu[r * m + k] = f;
                for c in k + 1..m {
                    lu[r * m + c] -= f * lu[k * m + c];
                }
            }
        }
    }

    /// LU of the dense row-major m × m matrix `a` (all of it).
    fn factor_full(&mut self, a: &[f64], m: usize) {
        self.idx.clear();
        self.idx.extend(0..m);
        self.factor(a, m);
    }

    /// x ← (LU)⁻¹ P x; the row dot products use [`dot`]'s independent accumulators (a
    /// single running sum would serialise on the add latency). Widest build this CPU runs.
    fn solve_in_place(&self, x: &mut [f64]) {
        // SAFETY: `kernel_build` returns a build whose features this CPU has.
        unsafe { self.solve_in_place_in(kernel_build(), x) }
    }

    /// [`Self::solve_in_place`] with the given build.
    ///
    /// # Safety
    /// The CPU must have the features of `build` ([`KernelBuild::runs_here`]).
    #[inline]
    unsafe fn solve_in_place_in(&self, build: KernelBuild, x: &mut [f64]) {
        match build {
            // SAFETY (both arms): the caller guarantees the build's features.
            #[cfg(target_arch = "x86_64")]
            KernelBuild::Avx512 => unsafe { avx512::solve_in_place(self, x) },
            #[cfg(target_arch = "x86_64")]
            KernelBuild::Avx2 => unsafe { avx2::solve_in_place(self, x) },
            _ => self.solve_in_place_generic(x),
        }
    }

    #[inline(always)]
    fn solve_in_place_generic(&self, x: &mut [f64]) {
        let m = self.idx.len();
        let lu = &self.lu;
        for k in 0..m {
            x.swap(k, self.piv[k]);
        }
        for r in 1..m {
            let s = dot(&lu[r * m..r * m + r], &x[..r]);
            x[r] -= s;
        }
        for r in (0..m).rev() {
            let s = dot(&lu[r * m + r + 1..(r + 1) * m], &x[r + 1..m]);
            x[r] = (x[r] - s) / lu[r * m + r];
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Preconditioner {
    None,
    Dense,
    BlockJacobi,
}

/// Storage of the linear solver, reused between calls.
pub struct LinearWorkspace {
    n: usize,
    kind: Preconditioner,
    lu: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    stack: MemBuffer,
    blocks: Vec<DenseBlock>,
    strip_of: Vec<usize>,
    /// (first unknown, its strip, length) of every run of consecutive unknowns in
    /// consecutive strips.
    runs: Vec<(usize, usize, usize)>,
    weight: Vec<f64>,
    strip_members: Vec<Vec<usize>>,
    az: Vec<f64>,
    ac: Vec<f64>,
    coarse: DenseBlock,
    y: Vec<f64>,
    r1: Vec<f64>,
    v: Vec<f64>,
    z: Vec<f64>,
    h: Vec<f64>,
    cs: Vec<f64>,
    sn: Vec<f64>,
    g: Vec<f64>,
    r: Vec<f64>,
}

impl std::fmt::Debug for LinearWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinearWorkspace")
            .field("n", &self.n)
            .field("kind", &self.kind)
            .field("blocks", &self.blocks.len())
            .finish_non_exhaustive()
    }
}

impl Default for LinearWorkspace {
    fn default() -> Self {
        Self {
            n: 0,
            kind: Preconditioner::None,
            lu: Vec::new(),
            perm: Vec::new(),
            perm_inv: Vec::new(),
            stack: MemBuffer::new(faer::dyn_stack::StackReq::empty()),
            blocks: Vec::new(),
            strip_of: Vec::new(),
            runs: Vec::new(),
            weight: Vec::new(),
            strip_members: Vec::new(),
            az: Vec::new(),
            ac: Vec::new(),
            coarse: DenseBlock::default(),
            y: Vec::new(),
            r1: Vec::new(),
            v: Vec::new(),
            z: Vec::new(),
            h: Vec::new(),
            cs: Vec::new(),
            sn: Vec::new(),
            g: Vec::new(),
            r: Vec::new(),
        }
    }
}

/// Below this many unknowns the matrix–vector product runs on the calling thread (the rayon
/// hand-off costs more than the n² work).
const SEQUENTIAL_MATVEC_BELOW: usize = 256;

fn matvec(a: &[f64], x: &[f64], y: &mut [f64]) {
    let n = x.len();
    if n < SEQUENTIAL_MATVEC_BELOW {
        matvec_rows(a, x, y, 0);
        return;
    }
    let chunk = 64;
    y.par_chunks_mut(chunk)
        .enumerate()
        .for_each(|(c, yc)| matvec_rows(a, x, yc, c * chunk));
}

/// y_r = A_(first + r) · x for the rows of `y` (A row-major with x.len() columns), with the
/// widest build this CPU runs.
fn matvec_rows(a: &[f64], x: &[f64], y: &mut [f64], first: usize) {
    // SAFETY: `kernel_build` returns a build whose features this CPU has.
    unsafe { matvec_rows_in(kernel_build(), a, x, y, first) }
}

/// [`matvec_rows`] with the given build.
///
/// # Safety
/// The CPU must have the features of `build` ([`KernelBuild::runs_here`]).
#[inline]
unsafe fn matvec_rows_in(build: KernelBuild, a: &[f64], x: &[f64], y: &mut [f64], first: usize) {
    match build {
        // SAFETY (both arms): the caller guarantees the build's features.
        #[cfg(target_arch = "x86_64")]
        KernelBuild::Avx512 => unsafe { avx512::matvec_rows(a, x, y, first) },
        #[cfg(target_arch = "x86_64")]
        KernelBuild::Avx2 => unsafe { avx2::matvec_rows(a, x, y, first) },
        _ => matvec_rows_generic(a, x, y, first),
    }
}

#[inline(always)]
fn matvec_rows_generic(a: &[f64], x: &[f64], y: &mut [f64], first: usize) {
    let n = x.len();
    for (r, yr) in y.iter_mut().enumerate() {
        *yr = dot(&a[(first + r) * n..(first + r + 1) * n], x);
    }
}

/// The dense kernels compiled with AVX2 enabled (4-lane vectors; the baseline x86-64 target
/// has 2-lane SSE2) for CPUs that have it; the same operations in the same order as the
/// portable code, so the same results.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::DenseBlock;

    #[target_feature(enable = "avx2")]
    pub fn matvec_rows(a: &[f64], x: &[f64], y: &mut [f64], first: usize) {
        super::matvec_rows_generic(a, x, y, first)
    }

    #[target_feature(enable = "avx2")]
    pub fn factor(block: &mut DenseBlock, a: &[f64], n: usize) {
        block.factor_generic(a, n)
    }

    #[target_feature(enable = "avx2")]
    pub fn solve_in_place(block: &DenseBlock, x: &mut [f64]) {
        block.solve_in_place_generic(x)
    }
}

/// The dense kernels compiled with AVX-512F/VL enabled (8-lane vectors), as [`avx2`]: the
/// same operations in the same order, so the same results (no FMA contraction: the compiler
/// fuses a·b + c only where the source asks for it).
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::DenseBlock;

    #[target_feature(enable = "avx512f,avx512vl")]
    pub fn matvec_rows(a: &[f64], x: &[f64], y: &mut [f64], first: usize) {
        super::matvec_rows_generic(a, x, y, first)
    }

    #[target_feature(enable = "avx512f,avx512vl")]
    pub fn factor(block: &mut DenseBlock, a: &[f64], n: usize) {
        block.factor_generic(a, n)
    }

    #[target_feature(enable = "avx512f,avx512vl")]
    pub fn solve_in_place(block: &DenseBlock, x: &mut [f64]) {
        block.solve_in_place_generic(x)
    }
}

#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Eight independent accumulators so the loop vectorises.
    let mut s = [0.0; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            s[k] += x[k] * y[k];
        }
    }
    let mut t: f64 = s.iter().sum();
    for (x, y) in ra.iter().zip(rb) {
        t += x * y;
    }
    t
}

impl LinearWorkspace {
    /// Forgets the stored factorisation (the next solve factorises afresh).
    pub fn reset(&mut self) {
        self.kind = Preconditioner::None;
    }

    fn factor_dense(&mut self, a: &[f64], n: usize) {
        // The row-major buffer viewed column-major is Aᵀ; factor Aᵀ = Pᵀ L U and solve
        // A x = b with the transposed solve.
        self.lu.clear();
        self.lu.extend_from_slice(a);
        self.perm.resize(n, 0);
        self.perm_inv.resize(n, 0);
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()).or(
            lu_solve::solve_transpose_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
        );
        if self.stack.len() < req.unaligned_bytes_required() + 256 {
            self.stack = MemBuffer::new(req);
        }
        let mat = MatMut::from_column_major_slice_mut(&mut self.lu, n, n);
        let _ = factor::lu_in_place(
            mat,
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.stack),
            Default::default(),
        );
        self.kind = Preconditioner::Dense;
        self.n = n;
    }

    fn factor_blocks(
        &mut self,
        a: &[f64],
        n: usize,
        blocks: &[Vec<usize>],
        strips: &[Vec<usize>],
        weights: &[f64],
    ) {
        self.blocks.resize_with(blocks.len(), DenseBlock::default);
        for (b, idx) in self.blocks.iter_mut().zip(blocks) {
            b.idx.clear();
            b.idx.extend_from_slice(idx);
        }
        self.blocks.par_iter_mut().for_each(|b| b.factor(a, n));
        // Coarse level: A Z (n × nc) and A_c = Zᵀ A Z.
        let nc = strips.len();
        self.strip_members.clear();
        self.strip_members.extend(strips.iter().cloned());
        self.strip_of.clear();
        self.strip_of.resize(n, usize::MAX);
        self.weight.clear();
        if weights.len() == n {
            self.weight.extend_from_slice(weights);
        } else {
            self.weight.resize(n, 1.0);
        }
        for (g, members) in strips.iter().enumerate() {
            for &k in members {
                self.strip_of[k] = g;
            }
        }
        // Runs of consecutive unknowns in consecutive strips (the chordwise panel rows of
        // the vortex-lattice layout), so that the products with Z vectorise.
        self.runs.clear();
        let mut m = 0;
        while m < n {
            let g0 = self.strip_of[m];
            if g0 == usize::MAX {
                m += 1;
                continue;
            }
            let mut len = 1;
            while m + len < n && self.strip_of[m + len] == g0 + len {
                len += 1;
            }
            self.runs.push((m, g0, len));
            m += len;
        }
        self.az.clear();
        self.az.resize(n * nc, 0.0);
        if nc > 0 {
            let runs = &self.runs;
            let weight = &self.weight;
            self.az
                .par_chunks_mut(nc)
                .zip(a.par_chunks(n))
                .for_each(|(azk, ak)| {
                    for &(m0, g0, len) in runs {
                        let (a, w) = (&ak[m0..m0 + len], &weight[m0..m0 + len]);
                        for ((z, a), w) in azk[g0..g0 + len].iter_mut().zip(a).zip(w) {
                            *z += a * w;
                        }
                    }
                });
            self.ac.clear();
            self.ac.resize(nc * nc, 0.0);
            for (g, members) in strips.iter().enumerate() {
                for &k in members {
                    for h in 0..nc {
                        self.ac[g * nc + h] += self.weight[k] * self.az[k * nc + h];
                    }
                }
            }
            let ac = std::mem::take(&mut self.ac);
            self.coarse.factor_full(&ac, nc);
            self.ac = ac;
        }
        self.kind = Preconditioner::BlockJacobi;
        self.n = n;
    }

    /// x ← M⁻¹ x with the stored factorisation.
    #[allow(clippy::needless_range_loop)]
    fn precondition(&mut self, x: &mut [f64]) {
        let n = x.len();
        match self.kind {
            Preconditioner::None => {}
            Preconditioner::Dense => {
                let lu = faer::MatRef::from_column_major_slice(&self.lu, n, n);
                let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
                let rhs = MatMut::from_column_major_slice_mut(x, n, 1);
                lu_solve::solve_transpose_in_place(
                    lu,
                    lu,
                    perm,
                    rhs,
                    Par::Seq,
                    MemStack::new(&mut self.stack),
                );
            }
            Preconditioner::BlockJacobi => {
                let nc = self.strip_members.len();
                if nc > 0 {
                    // Coarse correction y = A_c⁻¹ Zᵀ r, then r1 = r − A Z y.
                    self.y.clear();
                    self.y.resize(nc, 0.0);
                    for &(m0, g0, len) in &self.runs {
                        let (xs, w) = (&x[m0..m0 + len], &self.weight[m0..m0 + len]);
                        for ((y, x), w) in self.y[g0..g0 + len].iter_mut().zip(xs).zip(w) {
                            *y += w * x;
                        }
                    }
                    self.coarse.solve_in_place(&mut self.y);
                    self.r1.resize(n, 0.0);
                    for k in 0..n {
                        let azk = &self.az[k * nc..(k + 1) * nc];
                        self.r1[k] = x[k] - dot(azk, &self.y);
                    }
                    // x = Z y + B⁻¹ r1 (unknowns outside every block keep r1).
                    x.copy_from_slice(&self.r1);
                    self.r1.fill(0.0);
                    for &(m0, g0, len) in &self.runs {
                        let (y, w) = (&self.y[g0..g0 + len], &self.weight[m0..m0 + len]);
                        for ((z, y), w) in self.r1[m0..m0 + len].iter_mut().zip(y).zip(w) {
                            *z = w * y;
                        }
                    }
                }
                // Blocks are disjoint: gather, solve, scatter each in turn (sequential: one
                // apply is ~25 µs at n = 1000, less than a rayon hand-off would save).
                for b in &mut self.blocks {
                    let mut work = std::mem::take(&mut b.work);
                    work.clear();
                    work.extend(b.idx.iter().map(|&gi| x[gi]));
                    b.solve_in_place(&mut work);
                    for (&gi, &v) in b.idx.iter().zip(&work) {
                        x[gi] = v;
                    }
                    b.work = work;
                }
                if nc > 0 {
                    for (xk, zk) in x.iter_mut().zip(&self.r1) {
                        *xk += zk;
                    }
                }
            }
        }
    }

    /// Solves A x = b (A row-major n × n). On entry `x` holds the initial guess used when a
    /// stored factorisation is reused (`warm` = true); `layout` gives the block-Jacobi and
    /// coarse groups for large systems.
    pub fn solve(
        &mut self,
        a: &[f64],
        b: &[f64],
        x: &mut [f64],
        warm: bool,
        layout: &PreconditionerLayout,
    ) -> SolveStats {
        let (blocks, strips, weights) = (&layout.blocks, &layout.strips, &layout.weights);
        let n = b.len();
        let reusable = self.kind != Preconditioner::None && self.n == n;
        if reusable {
            if !warm {
                x.fill(0.0);
            }
            let dense = self.kind == Preconditioner::Dense;
            if let Some(it) = self.gmres(a, b, x, REUSE_MAX_ITERATIONS) {
                // A coupling loop is under way: a block-Jacobi preconditioner that needed many
                // iterations is replaced by a dense LU of this matrix for the next calls.
                if !dense && it > UPGRADE_ITERATIONS && n <= UPGRADE_LIMIT {
                    self.factor_dense(a, n);
                }
                return SolveStats {
                    factorised: false,
                    dense,
                    gmres_iterations: it,
                };
            }
        }
        if n <= DENSE_LIMIT || blocks.is_empty() {
            self.factor_dense(a, n);
            x.copy_from_slice(b);
            self.precondition(x);
            return SolveStats {
                factorised: true,
                dense: true,
                gmres_iterations: 0,
            };
        }
        self.factor_blocks(a, n, blocks, strips, weights);
        x.fill(0.0);
        if let Some(it) = self.gmres(a, b, x, FRESH_MAX_ITERATIONS) {
            return SolveStats {
                factorised: true,
                dense: false,
                gmres_iterations: it,
            };
        }
        self.factor_dense(a, n);
        x.copy_from_slice(b);
        self.precondition(x);
        SolveStats {
            factorised: true,
            dense: true,
            gmres_iterations: 0,
        }
    }

    /// Right-preconditioned restarted GMRES (flexible form, Saad, *Iterative Methods for
    /// Sparse Linear Systems*, 2nd ed., 2003, Alg. 9.6). Returns the iteration count when
    /// ‖b − Ax‖ ≤ tol ‖b‖ within `max_iterations`, None otherwise.
    fn gmres(
        &mut self,
        a: &[f64],
        b: &[f64],
        x: &mut [f64],
        max_iterations: usize,
    ) -> Option<usize> {
        let n = b.len();
        let m = KRYLOV_DIM.min(n);
        self.v.resize((m + 1) * n, 0.0);
        self.z.resize(m * n, 0.0);
        self.h.resize((m + 1) * m, 0.0);
        self.cs.resize(m, 0.0);
        self.sn.resize(m, 0.0);
        self.g.resize(m + 1, 0.0);
        self.r.resize(n, 0.0);
        let bnorm = dot(b, b).sqrt();
        if bnorm == 0.0 {
            x.fill(0.0);
            return Some(0);
        }
        let tol = RELATIVE_TOLERANCE * bnorm;
        let mut iterations = 0;
        loop {
            let mut r = std::mem::take(&mut self.r);
            if x.iter().all(|&v| v == 0.0) {
                r.copy_from_slice(b);
            } else {
                matvec(a, x, &mut r);
                for (ri, bi) in r.iter_mut().zip(b) {
                    *ri = bi - *ri;
                }
            }
            let beta = dot(&r, &r).sqrt();
            if !beta.is_finite() {
                self.r = r;
                return None;
            }
            if beta <= tol {
                self.r = r;
                return Some(iterations);
            }
            if iterations >= max_iterations {
                self.r = r;
                return None;
            }
            for (vi, ri) in self.v[..n].iter_mut().zip(&r) {
                *vi = ri / beta;
            }
            self.r = r;
            self.g.fill(0.0);
            self.g[0] = beta;
            let mut k_used = 0;
            for j in 0..m {
                let mut zj = std::mem::take(&mut self.z);
                zj[j * n..(j + 1) * n].copy_from_slice(&self.v[j * n..(j + 1) * n]);
                self.precondition(&mut zj[j * n..(j + 1) * n]);
                self.z = zj;
                let (vhead, vtail) = self.v.split_at_mut((j + 1) * n);
                let w = &mut vtail[..n];
                matvec(a, &self.z[j * n..(j + 1) * n], w);
                for i in 0..=j {
                    let vi = &vhead[i * n..(i + 1) * n];
                    let hij = dot(w, vi);
                    self.h[i * m + j] = hij;
                    for (wk, vk) in w.iter_mut().zip(vi) {
                        *wk -= hij * vk;
                    }
                }
                let hn = dot(w, w).sqrt();
                self.h[(j + 1) * m + j] = hn;
                if hn > 0.0 {
                    for wk in w.iter_mut() {
                        *wk /= hn;
                    }
                }
                for i in 0..j {
                    let (c, s) = (self.cs[i], self.sn[i]);
                    let h0 = self.h[i * m + j];
                    let h1 = self.h[(i + 1) * m + j];
                    self.h[i * m + j] = c * h0 + s * h1;
                    self.h[(i + 1) * m + j] = -s * h0 + c * h1;
                }
                let h0 = self.h[j * m + j];
                let h1 = self.h[(j + 1) * m + j];
                let den = h0.hypot(h1);
                let (c, s) = if den > 0.0 {
                    (h0 / den, h1 / den)
                } else {
                    (1.0, 0.0)
                };
                self.cs[j] = c;
                self.sn[j] = s;
                self.h[j * m + j] = den;
                self.h[(j + 1) * m + j] = 0.0;
                self.g[j + 1] = -s * self.g[j];
                self.g[j] *= c;
                iterations += 1;
                k_used = j + 1;
                if self.g[j + 1].abs() <= tol || iterations >= max_iterations || hn == 0.0 {
                    break;
                }
            }
            // Back substitution H y = g, then x += Z y.
            for i in (0..k_used).rev() {
                let mut s = self.g[i];
                for l in i + 1..k_used {
                    s -= self.h[i * m + l] * self.g[l];
                }
                let d = self.h[i * m + i];
                self.g[i] = if d != 0.0 { s / d } else { 0.0 };
            }
            for i in 0..k_used {
                let yi = self.g[i];
                for (xk, zk) in x.iter_mut().zip(&self.z[i * n..(i + 1) * n]) {
                    *xk += yi * zk;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vlm::aic::{assert_same_bits, builds_under_test};

    fn test_matrix(n: usize) -> Vec<f64> {
        // Diagonally dominant non-symmetric matrix with smooth off-diagonal decay.
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let d = (i as f64 - j as f64).abs();
                a[i * n + j] = if i == j {
                    4.0
                } else {
                    1.0 / (1.0 + d * d) + 0.1 * (j as f64 / n as f64)
                };
            }
        }
        a
    }

    fn residual(a: &[f64], b: &[f64], x: &[f64]) -> f64 {
        let n = b.len();
        let mut y = vec![0.0; n];
        matvec(a, x, &mut y);
        y.iter()
            .zip(b)
            .map(|(y, b)| (y - b).powi(2))
            .sum::<f64>()
            .sqrt()
            / b.iter().map(|b| b * b).sum::<f64>().sqrt()
    }

    /// Dense LU, block-Jacobi GMRES and reused-LU GMRES all solve A x = b to the requested
    /// relative residual (1e-11 for GMRES, round-off for LU).
    #[test]
    fn solvers_reach_residual() {
        let n = 500;
        let a = test_matrix(n);
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 1.0).collect();
        let blocks: Vec<Vec<usize>> = (0..n)
            .collect::<Vec<_>>()
            .chunks(37)
            .map(|c| c.to_vec())
            .collect();
        let mut ws = LinearWorkspace::default();
        let mut x = vec![0.0; n];
        let layout = PreconditionerLayout {
            blocks: blocks.clone(),
            strips: blocks,
            weights: Vec::new(),
        };
        let st = ws.solve(&a, &b, &mut x, false, &layout);
        assert!(st.factorised && !st.dense && st.gmres_iterations > 0);
        assert!(residual(&a, &b, &x) < 2e-11);
        let mut ws = LinearWorkspace::default();
        let mut x = vec![0.0; n];
        let st = ws.solve(&a, &b, &mut x, false, &PreconditionerLayout::default());
        assert!(st.dense && st.gmres_iterations == 0);
        assert!(residual(&a, &b, &x) < 1e-14);
        // Perturbed matrix, reuse of the old LU as preconditioner.
        let mut a2 = a.clone();
        for (k, v) in a2.iter_mut().enumerate() {
            *v *= 1.0 + 1e-3 * ((k % 7) as f64 - 3.0);
        }
        let st = ws.solve(&a2, &b, &mut x, true, &PreconditionerLayout::default());
        assert!(!st.factorised && st.gmres_iterations <= 10, "{st:?}");
        assert!(residual(&a2, &b, &x) < 2e-11);
    }

    /// Every build of the matrix–vector product this CPU runs (the baseline always, AVX2 and
    /// AVX-512F/VL where detected) gives the portable code's bits, for row counts and
    /// lengths that are not multiples of the vector width, and the dispatched build is among
    /// those tested. On a CPU without AVX-512 the AVX-512 build is not in the list and does
    /// not run here; that is not a skip: it is the same portable source compiled for wider
    /// vectors (Rust neither contracts nor reassociates), and CI machines with AVX-512 run
    /// this test on it.
    #[test]
    fn matvec_of_every_build_equals_portable_bit_for_bit() {
        let builds = builds_under_test("matrix-vector product");
        let n = 203;
        let a = test_matrix(n);
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.61).cos()).collect();
        let (first, rows) = (5, 117);
        let mut want = vec![0.0; rows];
        matvec_rows_generic(&a, &x, &mut want, first);
        for &build in &builds {
            let mut got = vec![0.0; rows];
            // SAFETY: `builds_under_test` lists only builds this CPU runs.
            unsafe { matvec_rows_in(build, &a, &x, &mut got, first) };
            assert_same_bits(&got, &want, &format!("{build:?}"));
        }
    }

    /// Every build of the block LU factorisation and of the block solve this CPU runs gives
    /// the portable code's factors, pivots and solution to the bit (a 68-unknown block
    /// gathered from every third row and column), and the dispatched build is among those
    /// tested. On a CPU without AVX-512 the AVX-512 build is not in the list; that is not a
    /// skip, for the reason given at [`matvec_of_every_build_equals_portable_bit_for_bit`].
    #[test]
    fn block_lu_of_every_build_equals_portable_bit_for_bit() {
        let builds = builds_under_test("block LU factor and solve");
        let n = 203;
        let a = test_matrix(n);
        let block = || DenseBlock {
            idx: (0..n).step_by(3).collect(),
            ..DenseBlock::default()
        };
        let rhs: Vec<f64> = (0..block().idx.len())
            .map(|i| (i as f64 * 0.61).cos())
            .collect();
        let mut want = block();
        want.factor_generic(&a, n);
        let mut want_x = rhs.clone();
        want.solve_in_place_generic(&mut want_x);
        for &build in &builds {
            let mut got = block();
            let mut got_x = rhs.clone();
            // SAFETY: `builds_under_test` lists only builds this CPU runs.
            unsafe {
                got.factor_in(build, &a, n);
                got.solve_in_place_in(build, &mut got_x);
            }
            assert_same_bits(&got.lu, &want.lu, &format!("{build:?}: LU factors"));
            assert_eq!(got.piv, want.piv, "{build:?}: pivots");
            assert_same_bits(&got_x, &want_x, &format!("{build:?}: solution"));
        }
    }

    /// The dispatchers give the portable code's bits: the parallel matrix–vector product
    /// (n above the sequential limit, rows through [`matvec_rows`]) and the block LU factor
    /// and solve.
    #[test]
    fn dispatched_dense_kernels_equal_portable_bit_for_bit() {
        eprintln!("dispatched build {:?}", kernel_build());
        let n = 301;
        assert!(n >= SEQUENTIAL_MATVEC_BELOW, "the parallel path is tested");
        let a = test_matrix(n);
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.61).cos()).collect();
        let (mut got, mut want) = (vec![0.0; n], vec![0.0; n]);
        matvec(&a, &x, &mut got);
        matvec_rows_generic(&a, &x, &mut want, 0);
        assert_same_bits(&got, &want, "matrix-vector product");
        let mut got = DenseBlock::default();
        got.factor_full(&a, n);
        let mut want = DenseBlock {
            idx: (0..n).collect(),
            ..DenseBlock::default()
        };
        want.factor_generic(&a, n);
        assert_same_bits(&got.lu, &want.lu, "LU factors");
        assert_eq!(got.piv, want.piv);
        let (mut got_x, mut want_x) = (x.clone(), x);
        got.solve_in_place(&mut got_x);
        want.solve_in_place_generic(&mut want_x);
        assert_same_bits(&got_x, &want_x, "solution");
    }
}
