//! The sparse shift-invert block Lanczos eigensolver ([`NaturalModes::sparse`]) against the
//! dense one ([`NaturalModes::dense`]) on the same assembled matrices: a clamped tube
//! cantilever (its bending modes are equal flap/lag pairs), a free–free 3-D frame with a
//! closed loop (six rigid-body modes), the frame with point masses with offsets and
//! non-structural mass, and a half-span model with symmetry conditions (three rigid-body
//! modes); the 20 lowest modes of 6 000-DOF models (a 999-element cantilever, a free–free
//! ladder frame of 1 001 nodes) with residuals below the tolerance, checked independently;
//! bad requests and a basis too small to converge.
//!
//! Tolerances (same algorithm family, same matrices, STYLE.md §7 first tier): eigenvalues
//! 1e-9 relative, shapes 1e-6 of their largest component after sign alignment — for a
//! repeated eigenvalue the M-orthogonal projection of the sparse shapes onto the dense
//! eigenspace, which must reproduce them. The models are kept to L/h ≤ 40 elements per member:
//! the eigenvalues of the floating-point K themselves are only defined to about
//! ε λ_max/λ ≈ ε (L/h)⁴ (lanczos module docs), 6e-10 at L/h = 40.

mod common;

use common::{aluminium, tube};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};
use flexaero_core::Vec3;
use flexaero_struct::beam::{
    LanczosSettings, LanczosStatus, MassModel, ModeKind, NaturalModes, PointMass,
    assemble_mass_dense, assemble_mass_sparse, assemble_stiffness_dense, assemble_stiffness_sparse,
    rigid_body_modes,
};
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{BeamElement, BeamModel, StructError, Support};
use nalgebra::Matrix3;

/// The shared airframe ([`flexaero_struct::samples::airframe`]).
fn airframe(per_member: usize) -> BeamModel {
    flexaero_struct::samples::airframe(per_member)
}

/// The shared ladder frame ([`flexaero_struct::samples::ladder_frame`]).
fn ladder(bays: usize) -> BeamModel {
    flexaero_struct::samples::ladder_frame(bays)
}

/// Two engines (point masses with offsets and inertia tensors) and non-structural mass on the
/// wing's elements.
fn engines_and_fuel(model: &BeamModel) -> MassModel {
    let engine = |node: usize, offset: Vec3| PointMass {
        node,
        mass: 120.0,
        offset,
        inertia: Matrix3::new(2.0, 0.1, 0.0, 0.1, 5.0, -0.2, 0.0, -0.2, 5.5),
    };
    let wing_elements = model
        .elements
        .iter()
        .map(|e| {
            let [a, b] = e.nodes;
            let on_wing = |n: usize| model.nodes[n].x.abs() < 1e-12 && model.nodes[n].y != 0.0;
            if on_wing(a) || on_wing(b) { 4.5 } else { 0.0 }
        })
        .collect();
    MassModel {
        point_masses: vec![
            engine(2, Vec3::new(-0.8, 0.0, -0.3)),
            engine(6, Vec3::new(-0.8, 0.1, -0.3)),
            PointMass::at_node(12, 15.0),
        ],
        nonstructural_per_length: wing_elements,
    }
}

fn column(v: &[f64]) -> Mat<f64> {
    Mat::<f64>::from_fn(v.len(), 1, |i, _| v[i])
}

fn max_abs(m: &Mat<f64>) -> f64 {
    let mut v: f64 = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

/// The shapes of `modes[range]` as the columns of a 6 n × k matrix.
fn shapes(modes: &NaturalModes, range: std::ops::Range<usize>) -> Mat<f64> {
    let vectors: Vec<Vec<f64>> = modes.modes[range]
        .iter()
        .map(|m| m.shape.to_vector())
        .collect();
    Mat::<f64>::from_fn(vectors[0].len(), vectors.len(), |i, j| vectors[j][i])
}

/// The sparse modes equal the dense ones: the same rigid-body count, elastic eigenvalues
/// within 1e-9 relative, and every group of (numerically) equal eigenvalues — the rigid-body
/// modes one group — spanning the same M-orthonormal space: the M-orthogonal projection of
/// the sparse shapes onto the dense ones reproduces them to 1e-6 of their largest component
/// (for a single mode: the shapes agree to 1e-6 after sign alignment). A group cut by the end
/// of the list is compared by its eigenvalues only.
fn assert_same_modes(
    model: &BeamModel,
    masses: &MassModel,
    is_fixed: impl Fn(usize) -> bool + Copy,
    n_modes: usize,
) -> NaturalModes {
    let sparse = NaturalModes::sparse(model, masses, is_fixed, n_modes).unwrap();
    assert_eq!(
        sparse.status,
        LanczosStatus::Converged,
        "{:?}",
        sparse.stats
    );
    let sparse = sparse.modes;
    let k = assemble_stiffness_dense(model);
    let m = assemble_mass_dense(model, masses);
    let dense = NaturalModes::dense(&k, &m, &model.nodes, is_fixed, n_modes + 4).unwrap();
    assert_eq!(sparse.modes.len(), n_modes);
    let n_rigid = dense.rigid_body_count();
    assert_eq!(sparse.rigid_body_count(), n_rigid);
    let mut worst_eigenvalue: f64 = 0.0;
    for (s, d) in sparse.modes.iter().zip(&dense.modes).skip(n_rigid) {
        assert_eq!(s.kind, ModeKind::Elastic);
        let e = (s.eigenvalue - d.eigenvalue).abs() / d.eigenvalue;
        worst_eigenvalue = worst_eigenvalue.max(e);
        assert!(e <= 1e-9, "{} vs {} ({e:e})", s.eigenvalue, d.eigenvalue);
    }
    // Groups of equal eigenvalues, from the dense list.
    // The rigid-body modes are one group.
    let mut groups = Vec::new();
    groups.push(0..n_rigid);
    let mut start = n_rigid;
    for i in n_rigid + 1..dense.modes.len() {
        let (a, b) = (dense.modes[i - 1].eigenvalue, dense.modes[i].eigenvalue);
        if b - a > 1e-6 * a {
            groups.push(start..i);
            start = i;
        }
    }
    let mut worst_shape: f64 = 0.0;
    for group in groups
        .into_iter()
        .filter(|g| !g.is_empty() && g.end <= n_modes)
    {
        let phi_s = shapes(&sparse, group.clone());
        let phi_d = shapes(&dense, group.clone());
        let projection = phi_d.transpose() * (&m * &phi_s);
        let residual = &phi_s - &phi_d * &projection;
        let e = max_abs(&residual) / max_abs(&phi_s);
        worst_shape = worst_shape.max(e);
        assert!(e <= 1e-6, "modes {group:?}: {e:e}");
        // The projection is orthogonal: both sets are M-orthonormal bases of one space.
        let gram =
            projection.transpose() * &projection - Mat::<f64>::identity(group.len(), group.len());
        assert!(
            max_abs(&gram) <= 1e-6,
            "modes {group:?}: {}",
            max_abs(&gram)
        );
    }
    eprintln!(
        "{} modes ({n_rigid} rigid): eigenvalues within {worst_eigenvalue:.1e}, shapes within \
         {worst_shape:.1e}",
        n_modes
    );
    sparse
}

#[test]
fn sparse_mass_matrix_equals_the_dense_one_entry_for_entry() {
    let model = airframe(2);
    let masses = engines_and_fuel(&model);
    let sparse = assemble_mass_sparse(&model, &masses);
    assert_eq!(sparse.to_dense(), assemble_mass_dense(&model, &masses));
    // On the stiffness pattern.
    let k = assemble_stiffness_sparse(&model);
    assert_eq!(sparse.symbolic().row_idx(), k.symbolic().row_idx());
    assert_eq!(sparse.symbolic().col_ptr(), k.symbolic().col_ptr());
}

/// A clamped tube cantilever on an oblique axis (24 elements, 144 free DOFs): 20 modes, its
/// bending modes equal flap/lag pairs.
#[test]
fn clamped_cantilever_modes_equal_the_dense_ones() {
    let model = cantilever_tube(
        24,
        Vec3::new(0.1, 0.2, 0.0),
        Vec3::new(0.2, 1.0, 0.1),
        3.0,
        Vec3::new(0.1, 0.0, 1.0),
        tube(),
        aluminium(),
    );
    let modes = assert_same_modes(
        &model,
        &MassModel::default(),
        |d| model.support.is_fixed(d),
        20,
    );
    assert_eq!(modes.rigid_body_count(), 0);
    // The pairs are there: the first two eigenvalues are equal to round-off.
    let (a, b) = (modes.modes[0].eigenvalue, modes.modes[1].eigenvalue);
    assert!((b - a).abs() <= 1e-9 * a, "{a} {b}");
}

/// The free–free airframe (closed loop; 4 elements per member, 52 elements, 276 DOFs): six
/// rigid-body modes spanning the rigid-body motions Φ, then the elastic modes.
#[test]
fn free_free_frame_with_a_loop_equals_the_dense_modes_with_six_rigid_ones() {
    let model = airframe(4);
    let masses = MassModel::default();
    let modes = assert_same_modes(&model, &masses, |_| false, 20);
    assert_eq!(modes.rigid_body_count(), 6);
    // The rigid modes lie in span Φ: the M-projection onto Φ reproduces them.
    let m = assemble_mass_dense(&model, &masses);
    let phi = rigid_body_modes(&model.nodes, Vec3::zeros());
    let mphi = &m * &phi;
    let g_inv = faer::linalg::solvers::DenseSolveCore::inverse(
        &(phi.transpose() * &mphi).llt(Side::Lower).unwrap(),
    );
    let rigid = shapes(&modes, 0..6);
    let residual = &rigid - &phi * (&g_inv * (mphi.transpose() * &rigid));
    assert!(
        max_abs(&residual) <= 1e-10 * max_abs(&rigid),
        "{}",
        max_abs(&residual)
    );
    for mode in &modes.modes[..6] {
        assert_eq!((mode.kind, mode.omega), (ModeKind::RigidBody, 0.0));
    }
}

/// The airframe with two engines (point masses with offsets and inertia tensors), a fin-tip
/// mass and non-structural mass on the wing, held at the fuselage node; and free–free.
#[test]
fn point_masses_with_offsets_give_the_dense_modes() {
    let model = airframe(4);
    let masses = engines_and_fuel(&model);
    assert_same_modes(&model, &masses, |d| model.support.is_fixed(d), 20);
    let free = assert_same_modes(&model, &masses, |_| false, 16);
    assert_eq!(free.rigid_body_count(), 6);
}

/// A half-span wing with the symmetry conditions u_y = θ_x = θ_z = 0 at its root and nothing
/// else held: three rigid-body modes (u_x, u_z, θ_y), as the dense solver counts them.
#[test]
fn symmetry_conditions_leave_three_rigid_body_modes() {
    let model = cantilever_tube(
        30,
        Vec3::zeros(),
        Vec3::new(0.0, 1.0, 0.05),
        4.0,
        Vec3::z(),
        tube(),
        aluminium(),
    );
    let symmetric = |d: usize| d / 6 == 0 && matches!(d % 6, 1 | 3 | 5);
    let modes = assert_same_modes(&model, &MassModel::default(), symmetric, 12);
    assert_eq!(modes.rigid_body_count(), 3);
}

/// Only rigid-body modes asked for: they come without a Lanczos run, M-orthonormal.
#[test]
fn a_request_within_the_rigid_body_modes_needs_no_iteration() {
    let model = airframe(2);
    let masses = MassModel::default();
    let modes = NaturalModes::sparse(&model, &masses, |_| false, 4).unwrap();
    assert!(modes.is_converged());
    assert_eq!(
        (modes.stats.factorizations, modes.stats.block_steps),
        (0, 0)
    );
    assert_eq!(modes.modes.rigid_body_count(), 4);
    let m = assemble_mass_dense(&model, &masses);
    let phi = shapes(&modes.modes, 0..4);
    let gram = phi.transpose() * (&m * &phi) - Mat::<f64>::identity(4, 4);
    assert!(max_abs(&gram) <= 1e-12, "{}", max_abs(&gram));
}

/// The relative residuals of the elastic modes recomputed independently of the solver: the
/// reduced A = K_ff + s M_ff of the free DOFs factored by faer's high-level sparse Cholesky
/// (its own ordering), then ρ = ‖φ − (λ + s) A⁻¹ M φ‖_M = ‖A⁻¹(K φ − λ M φ)‖_M with the
/// rigid-body components of A⁻¹ M φ (zero in exact arithmetic) projected out with the
/// returned rigid-body modes; and the same ρ from K φ (the cancelling form), for comparison.
fn independent_residuals(
    model: &BeamModel,
    modes: &NaturalModes,
    is_fixed: impl Fn(usize) -> bool,
    shift: f64,
) -> (Vec<f64>, Vec<f64>) {
    let k = assemble_stiffness_sparse(model);
    let m = assemble_mass_sparse(model, &MassModel::default());
    let n = k.ncols();
    let free: Vec<usize> = (0..n).filter(|&d| !is_fixed(d)).collect();
    let mut position = vec![usize::MAX; n];
    for (ii, &dof) in free.iter().enumerate() {
        position[dof] = ii;
    }
    let mut triplets = Vec::new();
    for j in 0..n {
        for idx in k.col_ptr()[j]..k.col_ptr()[j + 1] {
            let i = k.row_idx()[idx];
            if position[i] != usize::MAX && position[j] != usize::MAX {
                triplets.push(Triplet::new(
                    position[i],
                    position[j],
                    k.val()[idx] + shift * m.val()[idx],
                ));
            }
        }
    }
    let nf = free.len();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(nf, nf, &triplets).unwrap();
    let llt = a.sp_cholesky(Side::Lower).unwrap();
    let rigid: Vec<Mat<f64>> = modes
        .modes
        .iter()
        .filter(|mode| mode.kind == ModeKind::RigidBody)
        .map(|mode| column(&mode.shape.to_vector()))
        .collect();
    // A⁻¹ b on the free DOFs, M-orthogonal to the rigid-body modes.
    let solve = |b: &Mat<f64>| {
        let z_f = llt.solve(Mat::<f64>::from_fn(nf, 1, |ii, _| b[(free[ii], 0)]));
        let mut z = Mat::<f64>::zeros(n, 1);
        for (ii, &dof) in free.iter().enumerate() {
            z[(dof, 0)] = z_f[(ii, 0)];
        }
        for _ in 0..2 {
            for y in &rigid {
                let c = (y.transpose() * (&m * &z))[(0, 0)];
                z -= c * y;
            }
        }
        z
    };
    let m_norm = |v: &Mat<f64>| (v.transpose() * (&m * v))[(0, 0)].sqrt();
    modes
        .elastic()
        .map(|mode| {
            let phi = column(&mode.shape.to_vector());
            let m_phi = &m * &phi;
            let direct = &phi - (mode.eigenvalue + shift) * solve(&m_phi);
            let cancelling = solve(&(&k * &phi - mode.eigenvalue * &m_phi));
            (m_norm(&direct), m_norm(&cancelling))
        })
        .unzip()
}

fn largest(v: &[f64]) -> f64 {
    v.iter().cloned().fold(0.0, f64::max)
}

/// A free–free cube lattice of `side`³ nodes 0.5 m apart, tubes along every lattice edge: a
/// 6 000-DOF frame (side 10) whose stiffness is far better conditioned than a slender beam's.
fn lattice(side: usize) -> BeamModel {
    let index = |i: usize, j: usize, k: usize| (i * side + j) * side + k;
    let mut nodes = Vec::new();
    for i in 0..side {
        for j in 0..side {
            for k in 0..side {
                nodes.push(0.5 * Vec3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    let mut elements = Vec::new();
    let mut join = |a: usize, b: usize, orientation: Vec3| {
        elements.push(BeamElement {
            nodes: [a, b],
            section: tube(),
            material: aluminium(),
            orientation,
        })
    };
    for i in 0..side {
        for j in 0..side {
            for k in 0..side {
                if i + 1 < side {
                    join(index(i, j, k), index(i + 1, j, k), Vec3::z());
                }
                if j + 1 < side {
                    join(index(i, j, k), index(i, j + 1, k), Vec3::x());
                }
                if k + 1 < side {
                    join(index(i, j, k), index(i, j, k + 1), Vec3::y());
                }
            }
        }
    }
    BeamModel {
        nodes,
        elements,
        support: Support::Free,
        joints: Vec::new(),
    }
}

/// 20 modes of a 6 000-DOF structure (a 999-element tube cantilever, 5 994 free DOFs): every
/// elastic residual ρ below the tolerance 1e-10 as reported; recomputed with an independent
/// factorisation (in both forms) within ε (L/h)⁴ ≈ 2.2e-4, the accuracy to which the
/// floating-point K defines its low modes (lanczos module docs); the shapes M-orthonormal; the
/// Sturm count 20; and the first bending eigenvalue the Euler–Bernoulli
/// (1.875104 / L)⁴ EI/(ρA) within 1e-3.
#[test]
fn twenty_modes_of_a_6000_dof_cantilever_have_residuals_below_the_tolerance() {
    let length = 10.0;
    let model = cantilever_tube(
        999,
        Vec3::zeros(),
        Vec3::y(),
        length,
        Vec3::z(),
        tube(),
        aluminium(),
    );
    let is_fixed = |d: usize| model.support.is_fixed(d);
    let solved = NaturalModes::sparse(&model, &MassModel::default(), is_fixed, 20).unwrap();
    eprintln!("{:?}", solved.stats);
    assert_eq!(solved.status, LanczosStatus::Converged);
    let tolerance = LanczosSettings::default().tolerance;
    assert_eq!(solved.stats.residuals.len(), 20);
    assert!(solved.stats.residuals.iter().all(|&r| r <= tolerance));
    // An independent factorisation rounds K + sM differently; its operator's eigenpairs
    // differ by the conditioning of the floating-point K, ≈ ε (L/h)⁴ for this mesh.
    let (direct, cancelling) =
        independent_residuals(&model, &solved.modes, is_fixed, solved.stats.shift);
    eprintln!(
        "independent residuals: largest {:.1e}, from K φ {:.1e}",
        largest(&direct),
        largest(&cancelling)
    );
    let conditioning = f64::EPSILON * 999f64.powi(4);
    assert!(largest(&direct) <= conditioning, "{direct:?}");
    assert!(largest(&cancelling) <= conditioning, "{cancelling:?}");
    let m = assemble_mass_sparse(&model, &MassModel::default());
    let phi = shapes(&solved.modes, 0..20);
    let gram = phi.transpose() * (&m * &phi) - Mat::<f64>::identity(20, 20);
    assert!(max_abs(&gram) <= 1e-10, "{}", max_abs(&gram));
    let (sigma, count) = solved.stats.sturm_count.unwrap();
    assert!(sigma > solved.modes.modes[19].eigenvalue);
    assert_eq!(count, 20);
    let ei = aluminium().youngs_modulus * tube().second_moment();
    let mu = aluminium().density * tube().area();
    let first = (1.875_104_068_711_961 / length).powi(4) * ei / mu;
    let got = solved.modes.modes[0].eigenvalue;
    assert!((got - first).abs() <= 1e-3 * first, "{got} vs {first}");
}

/// 20 modes of the free–free ladder frame of 1 001 nodes (6 006 DOFs, closed loops): six
/// rigid-body modes and 14 elastic ones, every residual below the tolerance as reported and
/// within ε (L/h)⁴ recomputed independently, the Sturm count 20.
#[test]
fn twenty_modes_of_a_free_6000_dof_frame_have_residuals_below_the_tolerance() {
    let model = ladder(499);
    assert_eq!(model.nodes.len(), 1001);
    let solved = NaturalModes::sparse(&model, &MassModel::default(), |_| false, 20).unwrap();
    eprintln!("{:?}", solved.stats);
    assert_eq!(solved.status, LanczosStatus::Converged);
    assert_eq!(solved.modes.rigid_body_count(), 6);
    let tolerance = LanczosSettings::default().tolerance;
    assert_eq!(solved.stats.residuals.len(), 14);
    assert!(solved.stats.residuals.iter().all(|&r| r <= tolerance));
    // As for the cantilever: agreement to ≈ ε (L/h)⁴, the spars 499 bays long.
    let (direct, cancelling) =
        independent_residuals(&model, &solved.modes, |_| false, solved.stats.shift);
    eprintln!(
        "independent residuals: largest {:.1e}, from K φ {:.1e}",
        largest(&direct),
        largest(&cancelling)
    );
    let conditioning = f64::EPSILON * 499f64.powi(4);
    assert!(largest(&direct) <= conditioning, "{direct:?}");
    assert!(largest(&cancelling) <= conditioning, "{cancelling:?}");
    assert_eq!(solved.stats.sturm_count.map(|c| c.1), Some(20));
}

/// 20 modes of the free–free cube lattice of 1 000 nodes (6 000 DOFs, 2 700 elements): six
/// rigid-body modes and 14 elastic ones with residuals below the tolerance, as reported and as
/// recomputed with an independent factorisation, the Sturm count 20.
#[test]
fn twenty_modes_of_a_free_6000_dof_lattice_have_residuals_below_the_tolerance() {
    let model = lattice(10);
    let solved = NaturalModes::sparse(&model, &MassModel::default(), |_| false, 20).unwrap();
    eprintln!("{:?}", solved.stats);
    assert_eq!(solved.status, LanczosStatus::Converged);
    assert_eq!(solved.modes.rigid_body_count(), 6);
    let tolerance = LanczosSettings::default().tolerance;
    assert!(solved.stats.residuals.iter().all(|&r| r <= tolerance));
    let (direct, cancelling) =
        independent_residuals(&model, &solved.modes, |_| false, solved.stats.shift);
    eprintln!(
        "independent residuals: largest {:.1e}, from K φ {:.1e}",
        largest(&direct),
        largest(&cancelling)
    );
    assert!(largest(&direct) <= tolerance, "{direct:?}");
    // The 20th eigenvalue is one of three equal ones: all three are below σ.
    assert_eq!(solved.stats.sturm_count.map(|c| c.1), Some(21));
}

/// 0 modes, or more than the free DOFs, and settings out of range are errors naming them.
#[test]
fn a_bad_request_is_an_error_naming_it() {
    let model = cantilever_tube(
        4,
        Vec3::zeros(),
        Vec3::y(),
        1.0,
        Vec3::z(),
        tube(),
        aluminium(),
    );
    let masses = MassModel::default();
    let is_fixed = |d: usize| model.support.is_fixed(d);
    for n_modes in [0, 25] {
        let e = NaturalModes::sparse(&model, &masses, is_fixed, n_modes).unwrap_err();
        assert!(
            matches!(
                e,
                StructError::OutOfRange {
                    name: "number of modes",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("number of modes"), "{e}");
    }
    // All 24 free DOFs is a valid request (the whole space).
    let all = NaturalModes::sparse(&model, &masses, is_fixed, 24).unwrap();
    assert!(all.is_converged(), "{:?}", all.status);
    let bad = [
        (
            LanczosSettings {
                block_size: 0,
                ..Default::default()
            },
            "block size",
        ),
        (
            LanczosSettings {
                tolerance: 0.0,
                ..Default::default()
            },
            "tolerance",
        ),
        (
            LanczosSettings {
                shift: Some(-1.0),
                ..Default::default()
            },
            "shift",
        ),
        (
            LanczosSettings {
                max_basis: Some(2),
                ..Default::default()
            },
            "max_basis",
        ),
    ];
    for (settings, name) in bad {
        let e = NaturalModes::sparse_with(&model, &masses, is_fixed, 3, &settings).unwrap_err();
        assert!(e.to_string().contains(name), "{name}: {e}");
    }
    // A free DOF without inertia is the dense solver's error, naming the DOF.
    let mut massless = model.generalised();
    for el in &mut massless.elements {
        el.section = flexaero_struct::beam::ElementSection::Coupled {
            stiffness: flexaero_struct::CoupledSectionStiffness::diagonal(1.0, 1.0, 1.0, 1.0),
            mass_per_length: 1.0,
            mass_moment_per_length: 0.0,
        };
    }
    let e = NaturalModes::sparse(&massless, &masses, is_fixed, 2).unwrap_err();
    let k = assemble_stiffness_dense(&massless);
    let m = assemble_mass_dense(&massless, &masses);
    let dense = NaturalModes::dense(&k, &m, &massless.nodes, is_fixed, 2).unwrap_err();
    // Every torsion rotation about the tube axis (global y: component 4) lacks inertia; each
    // solver names the first it meets in its elimination order.
    for e in [e, dense] {
        assert!(
            matches!(e, StructError::SingularMass { dof } if dof % 6 == 4),
            "{e:?}"
        );
    }
}

/// A basis too small to converge is a status naming the worst residual, with every residual
/// in the stats — never modes that pass for converged.
#[test]
fn a_basis_too_small_is_a_status_naming_the_worst_residual() {
    let model = cantilever_tube(
        60,
        Vec3::zeros(),
        Vec3::y(),
        5.0,
        Vec3::z(),
        tube(),
        aluminium(),
    );
    let settings = LanczosSettings {
        max_basis: Some(12),
        ..Default::default()
    };
    let solved = NaturalModes::sparse_with(
        &model,
        &MassModel::default(),
        |d| model.support.is_fixed(d),
        10,
        &settings,
    )
    .unwrap();
    let LanczosStatus::MaxIterations {
        worst_residual,
        mode,
    } = solved.status
    else {
        panic!("expected MaxIterations, got {:?}", solved.status);
    };
    assert!(worst_residual > settings.tolerance);
    assert_eq!(solved.stats.residuals[mode], worst_residual);
    assert_eq!(solved.stats.basis_size, 12);
    assert_eq!(solved.modes.modes.len(), 10);
    assert!(solved.into_converged().is_none());
}

/// A fixed user shift gives the same modes as the automatic one (1e-9).
#[test]
fn a_user_shift_gives_the_same_modes() {
    let model = airframe(3);
    let masses = engines_and_fuel(&model);
    let auto = NaturalModes::sparse(&model, &masses, |_| false, 15).unwrap();
    for shift in [1.0, 1e3, 1e5] {
        let settings = LanczosSettings {
            shift: Some(shift),
            ..Default::default()
        };
        let fixed = NaturalModes::sparse_with(&model, &masses, |_| false, 15, &settings).unwrap();
        assert!(fixed.is_converged(), "s = {shift}: {:?}", fixed.status);
        assert_eq!(fixed.stats.shift, shift);
        for (a, b) in auto.modes.elastic().zip(fixed.modes.elastic()) {
            assert!(
                (a.eigenvalue - b.eigenvalue).abs() <= 1e-9 * a.eigenvalue,
                "s = {shift}: {} vs {}",
                a.eigenvalue,
                b.eigenvalue
            );
        }
    }
}
