//! Property tests on random clamped 3-D frames: Maxwell–Betti reciprocity and global
//! equilibrium of the support reactions (J. C. Maxwell 1864; E. Betti 1872).

mod common;

use common::aluminium;
use flexaero_core::Vec3;
use flexaero_struct::{BeamElement, BeamModel, LinearBeamSolver, NodalLoads, Support, TubeSection};
use proptest::prelude::*;

fn vec3(range: f64) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A connected frame: a chain through all nodes plus a few extra members (closed loops), each
/// element with its own orientation vector and tube.
fn frame() -> impl Strategy<Value = BeamModel> {
    (3usize..8)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(vec3(3.0), n),
                prop::collection::vec((0..n, 0..n), 0..4),
                prop::collection::vec(vec3(1.0), n - 1 + 4),
                prop::collection::vec((0.02..0.08f64, 0.1..1.0f64), n - 1 + 4),
                0..n,
            )
        })
        .prop_map(|(nodes, extra, orient, tubes, clamp)| {
            let n = nodes.len();
            let mut conn: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
            conn.extend(
                extra
                    .into_iter()
                    .filter(|(a, b)| a != b)
                    .map(|(a, b)| [a, b]),
            );
            let elements = conn
                .into_iter()
                .enumerate()
                .map(|(k, nodes)| BeamElement {
                    nodes,
                    section: TubeSection {
                        outer_radius: tubes[k].0,
                        wall_thickness: tubes[k].0 * tubes[k].1,
                    },
                    material: aluminium(),
                    orientation: orient[k],
                })
                .collect();
            BeamModel {
                nodes,
                elements,
                support: Support::Clamped { node: clamp },
                joints: Vec::new(),
            }
        })
}

fn loads(n: usize) -> impl Strategy<Value = NodalLoads> {
    (
        prop::collection::vec(vec3(1.0e3), n),
        prop::collection::vec(vec3(2.0e2), n),
    )
        .prop_map(|(force, moment)| NodalLoads { force, moment })
}

/// Frames whose elements are long enough and well oriented: keeps the condition number of K
/// (≈ EA/L_min over the softest bending stiffness) below ~1e9, so the rounding bounds below hold.
fn well_formed(m: &BeamModel) -> bool {
    m.validate().is_ok()
        && (0..m.elements.len()).all(|e| {
            let l = m.element_length(e);
            let axis = (m.nodes[m.elements[e].nodes[1]] - m.nodes[m.elements[e].nodes[0]]) / l;
            let o = m.elements[e].orientation;
            l > 0.3 && o.norm() > 0.1 && o.cross(&axis).norm() > 0.1 * o.norm()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn reciprocity_and_equilibrium_hold_for_random_frames(
        (model, fi, fj) in frame().prop_flat_map(|m| {
            let n = m.nodes.len();
            (Just(m), loads(n), loads(n))
        })
    ) {
        prop_assume!(well_formed(&model));
        let solver = LinearBeamSolver::new(&model).unwrap();
        let ui = solver.solve(&fi).unwrap();
        let uj = solver.solve(&fj).unwrap();

        // Maxwell–Betti: the work of load set i through the displacements of set j equals the
        // work of j through those of i (K symmetric). Only rounding separates them: measured
        // ≤ 3e-16 of the work scale over these frames; 1e-10 leaves room for cond(K)·ε growth
        // on worse-conditioned draws.
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let norm = |a: &[f64]| dot(a, a).sqrt();
        let (fiv, fjv, uiv, ujv) = (fi.to_vector(), fj.to_vector(), ui.to_vector(), uj.to_vector());
        let wij = dot(&ujv, &fiv);
        let wji = dot(&uiv, &fjv);
        let scale = norm(&ujv) * norm(&fiv) + norm(&uiv) * norm(&fjv);
        prop_assert!((wij - wji).abs() <= 1e-10 * scale, "W_ij {wij} W_ji {wji} scale {scale}");

        // Equilibrium: reactions R = K u − F vanish away from the clamp and, together with the
        // applied loads, have zero resultant force and moment. K u − F is a Cholesky residual:
        // bounded by ~n ε ‖K‖ ‖u‖, i.e. 1e-9 of the load scale here.
        let r = solver.reactions(&fi, &ui);
        let clamp = model.support.node().expect("a clamped frame");
        let f_scale: f64 = fi.force.iter().map(|v| v.norm()).sum::<f64>()
            + fi.moment.iter().map(|v| v.norm()).sum::<f64>();
        let l_scale = 6.0 * 3f64.sqrt();
        for k in 0..model.nodes.len() {
            if k != clamp {
                prop_assert!(r.force[k].norm() <= 1e-9 * f_scale, "node {k}: {:?}", r.force[k]);
                prop_assert!(r.moment[k].norm() <= 1e-9 * f_scale * l_scale, "node {k}: {:?}", r.moment[k]);
            }
        }
        let mut total = fi.clone();
        total += &r;
        let (f, m) = total.resultant(&model.nodes, &Vec3::zeros());
        prop_assert!(f.norm() <= 1e-9 * f_scale, "ΣF {f:?}");
        prop_assert!(m.norm() <= 1e-9 * f_scale * l_scale, "ΣM {m:?}");
    }
}
