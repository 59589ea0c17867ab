//! Joints between component beams: rigid joints with offsets (eliminated as multipoint
//! constraints) and elastic joints, against closed-form cantilever solutions; the six
//! rigid-body modes of a joined free–free airframe; the sparse solver and the Lanczos modes
//! against dense references on joined structures.

use faer::Mat;
use faer::linalg::solvers::Solve;
use flexaero_core::Vec3;
use flexaero_struct::beam::{assemble_mass_dense, assemble_stiffness_dense, rigid_body_modes};
use flexaero_struct::samples::joined_airframe;
use flexaero_struct::{
    BeamElement, BeamModel, DofMap, IsotropicMaterial, Joint, JointKind, LinearBeamSolver,
    MassModel, NaturalModes, NodalLoads, Support, TubeSection,
};

fn material() -> IsotropicMaterial {
    IsotropicMaterial::aluminium_7075()
}

fn section() -> TubeSection {
    TubeSection {
        outer_radius: 0.05,
        wall_thickness: 0.004,
    }
}

/// Two beams along x: the first from 0 to `l1` (nodes 0..=n, clamped at 0), the second from
/// `start` to `start + (l2, 0, 0)` (nodes n+1..=2n+1), joined node n → node n+1 by `kind`.
fn two_beams(n: usize, l1: f64, l2: f64, start: Vec3, kind: JointKind) -> BeamModel {
    let mut nodes: Vec<Vec3> = (0..=n)
        .map(|i| Vec3::new(l1 * i as f64 / n as f64, 0.0, 0.0))
        .collect();
    nodes.extend((0..=n).map(|i| start + Vec3::new(l2 * i as f64 / n as f64, 0.0, 0.0)));
    let element = |a: usize| BeamElement {
        nodes: [a, a + 1],
        section: section(),
        material: material(),
        orientation: Vec3::z(),
    };
    let mut elements: Vec<BeamElement> = (0..n).map(element).collect();
    elements.extend((n + 1..2 * n + 1).map(element));
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
        joints: vec![Joint {
            nodes: [n, n + 1],
            kind,
        }],
    }
}

fn tip_load(model: &BeamModel, force: Vec3) -> NodalLoads {
    let mut loads = NodalLoads::zeros(model.nodes.len());
    *loads.force.last_mut().unwrap() = force;
    loads
}

#[test]
fn a_rigid_joint_without_offset_is_a_continuous_beam() {
    // Tip deflection P L³/(3EI) of the 3 m cantilever (exact for the cubic element), to 1e-12.
    let (l1, l2, p) = (1.2, 1.8, -1_000.0);
    let model = two_beams(4, l1, l2, Vec3::new(l1, 0.0, 0.0), JointKind::Rigid);
    let solver = LinearBeamSolver::new(&model).unwrap();
    let u = solver
        .solve(&tip_load(&model, Vec3::new(0.0, 0.0, p)))
        .unwrap();
    let ei = material().youngs_modulus * section().second_moment();
    let exact = p * (l1 + l2).powi(3) / (3.0 * ei);
    let tip = u.translation.last().unwrap().z;
    assert!(
        (tip - exact).abs() < 1e-12 * exact.abs(),
        "{tip} vs {exact}"
    );
    // The dependent node moves with the independent one.
    assert_eq!(u.translation[4], u.translation[5]);
    assert_eq!(u.rotation[4], u.rotation[5]);
}

#[test]
fn a_rigid_offset_carries_the_moment_of_an_axial_load_into_the_first_beam() {
    // Beam 2 runs h above beam 1's axis. A tension F at its tip loads beam 1's tip with F and
    // M_y = h F (r × F, r = (0, 0, h)): θ_y = M l1/EI, w₁ = −M l1²/(2EI). Beam 2 carries F
    // alone, so its tip: w = w₁ − θ_y l2, u = F (l1 + l2)/EA + θ_y h (the offset swings by
    // θ × r). Closed forms to 1e-10 relative.
    let (l1, l2, h, f) = (2.0, 1.5, 0.3, 5.0e4);
    let model = two_beams(6, l1, l2, Vec3::new(l1, 0.0, h), JointKind::Rigid);
    let solver = LinearBeamSolver::new(&model).unwrap();
    let u = solver
        .solve(&tip_load(&model, Vec3::new(f, 0.0, 0.0)))
        .unwrap();
    let (ea, ei) = (
        material().youngs_modulus * section().area(),
        material().youngs_modulus * section().second_moment(),
    );
    let m = h * f;
    let theta = m * l1 / ei;
    let w1 = -m * l1 * l1 / (2.0 * ei);
    let tip = *u.translation.last().unwrap();
    let (w, x) = (w1 - theta * l2, f * (l1 + l2) / ea + theta * h);
    assert!((tip.z - w).abs() < 1e-10 * w.abs(), "w {} vs {w}", tip.z);
    assert!((tip.x - x).abs() < 1e-10 * x.abs(), "u {} vs {x}", tip.x);
    assert!((u.rotation[6].y - theta).abs() < 1e-10 * theta);
    // Equilibrium with the joint: the support reaction balances the load.
    let r = solver.reactions(&tip_load(&model, Vec3::new(f, 0.0, 0.0)), &u);
    assert!((r.force[0].x + f).abs() < 1e-6 * f);
    assert!((r.moment[0].y + m).abs() < 1e-6 * m);
}

#[test]
fn an_elastic_joint_adds_its_springs_in_series() {
    // Springs k_z and k_θy between colinear beams: w = P (l1 + l2)³/(3EI) + P/k_z + P l2²/k_θy.
    let (l1, l2, p) = (1.0, 2.0, -800.0);
    let (kz, kry) = (4.0e6, 2.5e5);
    let kind = JointKind::Elastic {
        translational: Vec3::new(1e9, 1e9, kz),
        rotational: Vec3::new(1e8, kry, 1e8),
    };
    let model = two_beams(5, l1, l2, Vec3::new(l1, 0.0, 0.0), kind);
    let solver = LinearBeamSolver::new(&model).unwrap();
    let u = solver
        .solve(&tip_load(&model, Vec3::new(0.0, 0.0, p)))
        .unwrap();
    let ei = material().youngs_modulus * section().second_moment();
    let exact = p * (l1 + l2).powi(3) / (3.0 * ei) + p / kz + p * l2 * l2 / kry;
    let tip = u.translation.last().unwrap().z;
    assert!(
        (tip - exact).abs() < 1e-10 * exact.abs(),
        "{tip} vs {exact}"
    );
}

#[test]
fn the_joined_free_free_airframe_has_exactly_six_zero_energy_modes() {
    let mut model = joined_airframe(2);
    model.validate().unwrap();
    assert!(model.joints.iter().any(|j| j.kind == JointKind::Rigid));
    assert!(model.joints.iter().any(|j| j.kind != JointKind::Rigid));
    // K Φ = 0 for every rigid-body motion (the elastic joints included), to round-off.
    let k = assemble_stiffness_dense(&model);
    let phi = rigid_body_modes(&model.nodes, Vec3::new(3.0, 0.2, 0.4));
    let kphi = &k * &phi;
    let scale = (0..k.nrows()).map(|i| k[(i, i)].abs()).fold(0.0, f64::max);
    let worst = (0..kphi.nrows())
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| kphi[(i, j)].abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-12 * scale * 10.0,
        "|K Phi| = {worst:e} (K scale {scale:e})"
    );
    // And the free-free modes: six rigid-body modes, then elastic ones well above zero.
    model.support = Support::Free;
    let m = assemble_mass_dense(&model, &MassModel::default());
    let map = DofMap::new(&model.nodes, &model.joints).unwrap();
    let modes = NaturalModes::dense_joined(&k, &m, &model.nodes, &map, |_| false, 12).unwrap();
    assert_eq!(modes.rigid_body_count(), 6);
    let rigid_max = modes.modes[..6]
        .iter()
        .map(|m| m.eigenvalue.abs())
        .fold(0.0, f64::max);
    let first = modes.modes[6].eigenvalue;
    assert!(
        first > 1.0 && rigid_max < 1e-6 * first,
        "{rigid_max:e} vs {first}"
    );
    // The dependent nodes of the rigid joints move rigidly with their independent nodes.
    for j in model.joints.iter().filter(|j| j.kind == JointKind::Rigid) {
        let [a, b] = j.nodes;
        let shape = &modes.modes[7].shape;
        let r = model.nodes[b] - model.nodes[a];
        let expected = shape.translation[a] + shape.rotation[a].cross(&r);
        assert!((shape.translation[b] - expected).norm() < 1e-12);
        assert_eq!(shape.rotation[a], shape.rotation[b]);
    }
}

/// The reduced matrix Tᵀ A T of a dense global matrix on the free independent DOFs.
fn reduced(a: &Mat<f64>, map: &DofMap, free: &[usize]) -> Mat<f64> {
    let n = a.nrows();
    let position = |m: usize| free.iter().position(|&d| d == m);
    let mut t = Mat::<f64>::zeros(n, free.len());
    for i in 0..n {
        for &(m, c) in map.expand(i) {
            if let Some(p) = position(m) {
                t[(i, p)] += c;
            }
        }
    }
    t.transpose() * a * &t
}

#[test]
fn the_sparse_solver_of_a_joined_structure_equals_the_dense_reduced_solution() {
    // Clamped at the fuselage node under the wing; loads on every node, the dependent ones
    // included. The dense reference solves Tᵀ K T q_i = Tᵀ f and expands q = T q_i: 1e-10.
    let model = joined_airframe(3);
    let solver = LinearBeamSolver::new(&model).unwrap();
    let mut loads = NodalLoads::zeros(model.nodes.len());
    for (i, (f, m)) in loads.force.iter_mut().zip(&mut loads.moment).enumerate() {
        let s = i as f64;
        *f = Vec3::new((0.3 * s).sin(), (0.7 * s).cos(), 1.0 + 0.1 * s) * 1e3;
        *m = Vec3::new(0.2 * s.cos(), -0.1, 0.05 * s) * 1e2;
    }
    let u = solver.solve(&loads).unwrap();
    let map = DofMap::new(&model.nodes, &model.joints).unwrap();
    let n = 6 * model.nodes.len();
    let free: Vec<usize> = (0..n)
        .filter(|&d| !model.support.is_fixed(d) && !map.is_dependent(d))
        .collect();
    let k = assemble_stiffness_dense(&model);
    let f = Mat::<f64>::from_fn(n, 1, |i, _| loads.to_vector()[i]);
    let kr = reduced(&k, &map, &free);
    let mut t = Mat::<f64>::zeros(n, free.len());
    for i in 0..n {
        for &(m, c) in map.expand(i) {
            if let Some(p) = free.iter().position(|&d| d == m) {
                t[(i, p)] += c;
            }
        }
    }
    let fr = t.transpose() * &f;
    let qi = kr.llt(faer::Side::Lower).unwrap().solve(&fr);
    let q = &t * &qi;
    let uv = u.to_vector();
    let scale = uv.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for i in 0..n {
        assert!((uv[i] - q[(i, 0)]).abs() < 1e-10 * scale, "dof {i}");
    }
    // Refactoring the same model gives the same factor; a moved node changes the offsets.
    let mut again = solver.clone();
    again.refactor(&model).unwrap();
    assert_eq!(again.solve(&loads).unwrap(), u);
    let mut moved = model.clone();
    let last = moved.nodes.len() - 1;
    moved.nodes[last].z += 0.01;
    again.refactor(&moved).unwrap();
    let fresh = LinearBeamSolver::new(&moved).unwrap();
    assert_eq!(again.solve(&loads).unwrap(), fresh.solve(&loads).unwrap());
}

#[test]
fn lanczos_modes_of_the_joined_free_structure_match_the_dense_ones() {
    let mut model = joined_airframe(3);
    model.support = Support::Free;
    let masses = MassModel::default();
    let k = assemble_stiffness_dense(&model);
    let m = assemble_mass_dense(&model, &masses);
    let map = DofMap::new(&model.nodes, &model.joints).unwrap();
    let dense = NaturalModes::dense_joined(&k, &m, &model.nodes, &map, |_| false, 14).unwrap();
    let sparse = NaturalModes::sparse(&model, &masses, |_| false, 14)
        .unwrap()
        .into_converged()
        .unwrap();
    assert_eq!(sparse.rigid_body_count(), 6);
    for (a, b) in dense.elastic().zip(sparse.elastic()) {
        assert!(
            (a.omega - b.omega).abs() < 1e-8 * a.omega,
            "{} vs {}",
            a.omega,
            b.omega
        );
    }
}

#[test]
fn bad_joints_are_refused_with_the_joint_named() {
    let mut model = two_beams(2, 1.0, 1.0, Vec3::new(1.0, 0.0, 0.0), JointKind::Rigid);
    model.joints.push(Joint::rigid(0, 3));
    let e = model.validate().unwrap_err().to_string();
    assert!(
        e.contains("joint 1") && e.contains("already the dependent"),
        "{e}"
    );
    model.joints[1] = Joint::rigid(3, 0);
    let e = model.validate().unwrap_err().to_string();
    assert!(
        e.contains("joint 1") && e.contains("supported node 0"),
        "{e}"
    );
    model.joints[1] = Joint {
        nodes: [1, 4],
        kind: JointKind::Elastic {
            translational: Vec3::new(1.0, -2.0, 1.0),
            rotational: Vec3::zeros(),
        },
    };
    let e = model.validate().unwrap_err().to_string();
    assert!(e.contains("joint 1") && e.contains("-2"), "{e}");
    // Without its joint the second beam is disconnected.
    model.joints.clear();
    let e = model.validate().unwrap_err().to_string();
    assert!(e.contains("not connected"), "{e}");
}
