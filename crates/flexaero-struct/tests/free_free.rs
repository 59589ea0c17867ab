//! A free structure held at one node (a statically determinate support, `Support::Clamped` at
//! a reference node) under a self-equilibrated load set deforms the same way whatever node
//! holds it; solutions differ only by a rigid
//! motion (small rotations: u(x) = c + ω × x, θ = ω). Linear algebra identity, so the
//! tolerance is rounding: 1e-9 relative to the largest displacement.

mod common;

use common::{aluminium, tube};
use flexaero_core::Vec3;
use flexaero_struct::{
    BeamElement, BeamModel, LinearBeamSolver, NodalDisplacements, NodalLoads, Support,
};

/// A cruciform airframe: a full-span spar along y (9 nodes, −4..4 m), a fuselage along x
/// through its middle node (nodes 9..12), a fin up from the tail and a strut from the
/// fuselage nose to the left wing (a closed loop, statically indeterminate inside).
fn airframe(support: Support) -> BeamModel {
    let mut nodes: Vec<Vec3> = (0..9)
        .map(|i| Vec3::new(0.0, -4.0 + i as f64, 0.0))
        .collect();
    nodes.extend([
        Vec3::new(-1.5, 0.0, -0.1),
        Vec3::new(1.5, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.05),
        Vec3::new(3.2, 0.0, 1.0),
    ]);
    let mut conn: Vec<[usize; 2]> = (0..8).map(|i| [i, i + 1]).collect();
    conn.extend([[9, 4], [4, 10], [10, 11], [11, 12], [9, 2]]);
    let elements = conn
        .into_iter()
        .map(|nodes| BeamElement {
            nodes,
            section: tube(),
            material: aluminium(),
            orientation: Vec3::new(0.3, 0.2, 1.0),
        })
        .collect();
    BeamModel {
        nodes,
        elements,
        support,
        joints: Vec::new(),
    }
}

/// Deterministic, varied loads on every node, then corrected at node 0 so that the resultant
/// force and moment vanish.
fn self_equilibrated_loads(model: &BeamModel) -> NodalLoads {
    let n = model.nodes.len();
    let mut loads = NodalLoads::zeros(n);
    for i in 0..n {
        let s = i as f64;
        loads.force[i] = Vec3::new(
            (1.3 * s).sin(),
            (0.7 * s + 1.0).cos(),
            (2.1 * s).sin() + 0.5,
        ) * 800.0;
        loads.moment[i] = Vec3::new((0.9 * s).cos(), (1.7 * s).sin(), (0.4 * s).cos()) * 150.0;
    }
    let (f, m) = loads.resultant(&model.nodes, &model.nodes[0]);
    loads.force[0] -= f;
    loads.moment[0] -= m;
    loads
}

fn relative_to(u: &NodalDisplacements, nodes: &[Vec3], r: usize) -> NodalDisplacements {
    let (c, w, xr) = (u.translation[r], u.rotation[r], nodes[r]);
    NodalDisplacements {
        translation: u
            .translation
            .iter()
            .zip(nodes)
            .map(|(t, x)| t - c - w.cross(&(x - xr)))
            .collect(),
        rotation: u.rotation.iter().map(|t| t - w).collect(),
    }
}

#[test]
fn free_free_deformation_equals_clamped_deformation_up_to_a_rigid_motion() {
    let reference = 4;
    let free = airframe(Support::Clamped { node: reference });
    let loads = self_equilibrated_loads(&free);
    let (f, m) = loads.resultant(&free.nodes, &Vec3::zeros());
    assert!(f.norm() < 1e-9 && m.norm() < 1e-9);

    let solver = LinearBeamSolver::new(&free).unwrap();
    let u_free = solver.solve(&loads).unwrap();
    // The reference node does not move; the reaction there vanishes for equilibrated loads.
    assert_eq!(u_free.translation[reference], Vec3::zeros());
    let scale_f: f64 = loads.force.iter().map(|v| v.norm()).sum::<f64>();
    let r = solver.reactions(&loads, &u_free);
    for (i, (rf, rm)) in r.force.iter().zip(&r.moment).enumerate() {
        assert!(
            rf.norm() <= 1e-9 * scale_f,
            "node {i}: reaction force {rf:?}"
        );
        assert!(
            rm.norm() <= 1e-9 * scale_f * 8.0,
            "node {i}: reaction moment {rm:?}"
        );
    }

    let u_max = u_free
        .to_vector()
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(u_max > 0.0);
    for clamp in [reference, 0, 7, 12] {
        let clamped = airframe(Support::Clamped { node: clamp });
        let u_c = LinearBeamSolver::new(&clamped)
            .unwrap()
            .solve(&loads)
            .unwrap();
        let rel = relative_to(&u_c, &clamped.nodes, reference);
        for (k, (a, b)) in rel.to_vector().iter().zip(u_free.to_vector()).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * u_max,
                "clamp {clamp}, dof {k}: {a} vs {b}"
            );
        }
    }
}
