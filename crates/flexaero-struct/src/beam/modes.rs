//! Natural modes: K φ = ω² M φ on the unrestrained degrees of freedom, dense.
//!
//! The symmetric generalised problem is solved in its shifted, inverted form: with a shift
//! s > 0, A = K_ff + s M_ff (positive definite even for a free structure) = L Lᵀ, the standard
//! problem C y = μ y, C = L⁻¹ M_ff L⁻ᵀ, has μ = 1/(λ + s) and φ = L⁻ᵀ y (B. N. Parlett, *The
//! Symmetric Eigenvalue Problem*, SIAM, 1998, §15.2; the shift-invert of Ericsson and Ruhe,
//! Math. Comp. 35, 1980), solved by faer's self-adjoint eigendecomposition. The low modes are
//! the large μ, which the eigensolver gets to ε relative to μ_max — where the plain reduction
//! L_M⁻¹ K L_M⁻ᵀ would lose ε λ_max, and a cosine-spaced spar's tiny tip elements make
//! λ_max/λ₁ ≈ 1e10. What remains is the round-off of K itself, which bounds any solver's low
//! eigenvalues at about ε (L/h)⁴ relative on a fine mesh of a beam of length L and element
//! length h (measured: 1.7e-8 on the sailplane spar under last-bit changes of E). So the solve runs twice: first with s a
//! small fraction of the mean eigenvalue (tr K / tr M), then with s at the first elastic
//! eigenvalue found. The modes come out mass-normalised (φᵀ M φ = 1) and M-orthogonal. Cost
//! 2 (6n)³: for models of a few thousand degrees of freedom; the sparse shift-invert Lanczos of
//! [`super::lanczos`] is the path for larger ones.
//!
//! Rigid-body modes: a connected structure has as many as the six rigid-body motions Φ
//! ([`super::rigid_body_modes`]) leave free, n_rb = 6 − rank Φ_s with Φ_s the rows of Φ at the
//! fixed degrees of freedom (6 free–free, 3 for a half-span model with the symmetry
//! conditions u_y = θ_x = θ_z = 0 at its root, 0 clamped). They are the n_rb lowest
//! eigenvalues (zero but for round-off of order n ε λ_max) and are reported as such, with
//! ω = 0. Counting them from the constraints rather than by a threshold on λ keeps them apart
//! from the elastic modes even where the mesh makes λ_max / λ₁ larger than 1/ε — a
//! cosine-spaced spar's tiny tip elements do.

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};

use crate::{NodalDisplacements, StructError};
use flexaero_core::Vec3;
use nalgebra::Matrix6;

/// The first pass's shift as a fraction of tr K / tr M.
pub(crate) const INITIAL_SHIFT_RATIO: f64 = 1e-8;

/// A singular value of Φ_s below this fraction of the largest counts as zero (Φ_s holds
/// unit translations and lever arms of the structure's size; its rank is well separated).
const RANK_RATIO: f64 = 1e-9;

/// Whether a mode is a rigid-body (zero-energy) mode or an elastic one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// Zero strain energy (a free structure's translations and rotations).
    RigidBody,
    /// An elastic mode.
    Elastic,
}

/// One natural mode.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalMode {
    /// Rigid-body or elastic.
    pub kind: ModeKind,
    /// The eigenvalue λ = ω² \[rad²/s²\] (as computed: a rigid-body mode's is round-off).
    pub eigenvalue: f64,
    /// Circular frequency ω = √λ \[rad/s\] (0 for rigid-body modes).
    pub omega: f64,
    /// The mass-normalised shape (φᵀ M φ = 1), zero at the fixed degrees of freedom.
    pub shape: NodalDisplacements,
}

impl NaturalMode {
    /// Frequency f = ω / 2π \[Hz\].
    pub fn frequency_hz(&self) -> f64 {
        self.omega / std::f64::consts::TAU
    }
}

/// The lowest natural modes of a structure.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalModes {
    /// Modes in ascending order of eigenvalue: the rigid-body modes first.
    pub modes: Vec<NaturalMode>,
}

impl NaturalModes {
    /// The `n_modes` lowest modes of K φ = ω² M φ with K and M the global 6 n × 6 n matrices
    /// of a connected structure with nodes at `nodes`, and the degrees of freedom for which
    /// `is_fixed(dof)` holds removed (none for a free–free structure). Dense: see the module
    /// docs.
    ///
    /// Errors: [`StructError::SingularMass`] when M_ff is not positive definite (a node with
    /// no mass and no element, or a rotation without rotary inertia), naming the DOF;
    /// [`StructError::OutOfRange`] for `n_modes` = 0 or more than the free DOF count.
    pub fn dense(
        k: &Mat<f64>,
        m: &Mat<f64>,
        nodes: &[Vec3],
        is_fixed: impl Fn(usize) -> bool,
        n_modes: usize,
    ) -> Result<Self, StructError> {
        let map = super::DofMap::new(nodes, &[])?;
        Self::dense_joined(k, m, nodes, &map, is_fixed, n_modes)
    }

    /// [`NaturalModes::dense`] of a structure with rigid joints, `map` (q = T q_i, e.g.
    /// `DofMap::new(&model.nodes, &model.joints)`): the pencil Tᵀ K T, Tᵀ M T on the free
    /// independent DOFs, the shapes expanded to every node, T φ_i.
    pub fn dense_joined(
        k: &Mat<f64>,
        m: &Mat<f64>,
        nodes: &[Vec3],
        map: &super::DofMap,
        is_fixed: impl Fn(usize) -> bool,
        n_modes: usize,
    ) -> Result<Self, StructError> {
        let n = k.nrows();
        if nodes.len() * 6 != n || m.nrows() != n {
            return Err(StructError::LengthMismatch {
                name: "nodes (x 6) and the mass matrix",
                expected: n,
                found: nodes.len() * 6,
            });
        }
        let n_rigid = free_rigid_body_modes(nodes, &is_fixed);
        let free: Vec<usize> = (0..n)
            .filter(|&d| !is_fixed(d) && !map.is_dependent(d))
            .collect();
        let nf = free.len();
        if n_modes == 0 || n_modes > nf {
            return Err(StructError::OutOfRange {
                name: "number of modes",
                value: n_modes as f64,
                range: "1 ..= the number of free degrees of freedom",
                element: None,
            });
        }
        let position = super::solve::positions(&free, n);
        let reduced = |a: &Mat<f64>| {
            if map.is_identity() {
                return Mat::<f64>::from_fn(nf, nf, |i, j| a[(free[i], free[j])]);
            }
            // Tᵀ A T: first A T (columns gathered), then Tᵀ (A T) (rows gathered).
            let mut at = Mat::<f64>::zeros(n, nf);
            for j in 0..n {
                for &(mj, c) in map.expand(j) {
                    if position[mj] != usize::MAX {
                        for i in 0..n {
                            at[(i, position[mj])] += c * a[(i, j)];
                        }
                    }
                }
            }
            let mut tat = Mat::<f64>::zeros(nf, nf);
            for i in 0..n {
                for &(mi, c) in map.expand(i) {
                    if position[mi] != usize::MAX {
                        for j in 0..nf {
                            tat[(position[mi], j)] += c * at[(i, j)];
                        }
                    }
                }
            }
            tat
        };
        let kf = reduced(k);
        let mf = reduced(m);
        // M_ff must be positive definite (every free DOF has inertia): checked by its factor.
        mf.llt(Side::Lower).map_err(|e| match e {
            faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                StructError::SingularMass { dof: free[index] }
            }
        })?;
        // First pass with a small shift (the trace ratio is the mean eigenvalue, far above
        // the lowest), then again shifted to the first elastic eigenvalue found.
        let trace_ratio =
            (0..nf).map(|i| kf[(i, i)]).sum::<f64>() / (0..nf).map(|i| mf[(i, i)]).sum::<f64>();
        let count = n_modes.max(n_rigid + 1).min(nf);
        let first = shifted_modes(&kf, &mf, INITIAL_SHIFT_RATIO * trace_ratio, &free, count)?;
        let lowest_elastic = first
            .iter()
            .skip(n_rigid)
            .map(|(lambda, _)| *lambda)
            .find(|l| *l > 0.0);
        let pairs = match lowest_elastic {
            Some(l) => shifted_modes(&kf, &mf, l, &free, count)?,
            None => first,
        };
        let modes = pairs
            .into_iter()
            .take(n_modes)
            .enumerate()
            .map(|(j, (eigenvalue, phi))| {
                let rigid = j < n_rigid;
                let mut u = vec![0.0; n];
                for (ii, &dof) in free.iter().enumerate() {
                    u[dof] = phi[ii];
                }
                if !map.is_identity() {
                    u = map.expand_values(|m| u[m]);
                }
                NaturalMode {
                    kind: if rigid {
                        ModeKind::RigidBody
                    } else {
                        ModeKind::Elastic
                    },
                    eigenvalue,
                    omega: if rigid {
                        0.0
                    } else {
                        eigenvalue.max(0.0).sqrt()
                    },
                    shape: NodalDisplacements::from_vector(&u),
                }
            })
            .collect();
        Ok(Self { modes })
    }

    /// The number of rigid-body modes found.
    pub fn rigid_body_count(&self) -> usize {
        self.modes
            .iter()
            .filter(|m| m.kind == ModeKind::RigidBody)
            .count()
    }

    /// The elastic modes, in ascending order.
    pub fn elastic(&self) -> impl Iterator<Item = &NaturalMode> {
        self.modes.iter().filter(|m| m.kind == ModeKind::Elastic)
    }
}

/// The number of rigid-body motions the fixed degrees of freedom leave free: 6 − rank Φ_s
/// (module docs), from the eigenvalues of the 6 × 6 Gram matrix Φ_sᵀ Φ_s.
pub(crate) fn free_rigid_body_modes(nodes: &[Vec3], is_fixed: &impl Fn(usize) -> bool) -> usize {
    let (_, gram) = support_gram(nodes, is_fixed);
    let eig = gram.symmetric_eigenvalues();
    let largest = eig.max();
    let rank = if largest > 0.0 {
        // Singular values are the square roots of the Gram matrix's eigenvalues.
        eig.iter()
            .filter(|&&e| e > (RANK_RATIO * RANK_RATIO) * largest)
            .count()
    } else {
        0
    };
    6 - rank
}

/// The rigid-body modes Φ about the centroid of `nodes` and the Gram matrix Φ_sᵀ Φ_s of their
/// rows at the fixed DOFs: its null space is the rigid motions the supports leave free.
pub(crate) fn support_gram(
    nodes: &[Vec3],
    is_fixed: &impl Fn(usize) -> bool,
) -> (faer::Mat<f64>, Matrix6<f64>) {
    let phi = super::rigid_body_modes(nodes, centroid(nodes));
    let mut gram = Matrix6::<f64>::zeros();
    for d in (0..6 * nodes.len()).filter(|&d| is_fixed(d)) {
        for a in 0..6 {
            for b in 0..6 {
                gram[(a, b)] += phi[(d, a)] * phi[(d, b)];
            }
        }
    }
    (phi, gram)
}

/// The mean node position (the rotation centre that keeps Φ's lever arms small).
pub(crate) fn centroid(nodes: &[Vec3]) -> Vec3 {
    nodes.iter().sum::<Vec3>() / nodes.len().max(1) as f64
}

/// The `count` lowest eigenpairs (λ, φ) of K_ff φ = λ M_ff φ, ascending in λ, φ
/// mass-normalised, by the shift-invert reduction with `shift` (module docs). `free` names the
/// global DOF of each reduced one, for the error of a non-positive-definite K_ff + s M_ff.
fn shifted_modes(
    kf: &Mat<f64>,
    mf: &Mat<f64>,
    shift: f64,
    free: &[usize],
    count: usize,
) -> Result<Vec<(f64, Vec<f64>)>, StructError> {
    let nf = kf.nrows();
    let a = Mat::<f64>::from_fn(nf, nf, |i, j| kf[(i, j)] + shift * mf[(i, j)]);
    let llt = a.llt(Side::Lower).map_err(|e| match e {
        faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
            StructError::SingularStiffness { dof: free[index] }
        }
    })?;
    let l = llt.L().to_owned();
    // C = L⁻¹ M L⁻ᵀ: X = L⁻¹ M, then C = (L⁻¹ Xᵀ)ᵀ (M, hence X L⁻ᵀ, symmetric).
    let mut x = mf.clone();
    solve_lower_triangular_in_place(l.as_ref(), x.as_mut(), Par::Seq);
    let mut c = x.transpose().to_owned();
    solve_lower_triangular_in_place(l.as_ref(), c.as_mut(), Par::Seq);
    let c = Mat::<f64>::from_fn(nf, nf, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let eig = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| StructError::EigenNotConverged { size: nf })?;
    let (mu, y) = (eig.S(), eig.U());
    // φ = L⁻ᵀ y: solve Lᵀ φ = y; the largest μ (lowest λ) first.
    let mut phi = y.to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        phi.as_mut(),
        Par::Seq,
    );
    let mut pairs = Vec::with_capacity(count);
    for j in (nf - count..nf).rev() {
        let v: Vec<f64> = (0..nf).map(|i| phi[(i, j)]).collect();
        let mut norm = 0.0;
        for (c, vc) in v.iter().enumerate() {
            if *vc != 0.0 {
                for (r, vr) in v.iter().enumerate() {
                    norm += vr * mf[(r, c)] * vc;
                }
            }
        }
        let scale = 1.0 / norm.sqrt();
        pairs.push((1.0 / mu[j] - shift, v.iter().map(|x| x * scale).collect()));
    }
    Ok(pairs)
}
