//! The symmetric half-span model held at a pillar (`Support::SymmetricPillar`): closed forms
//! of the two spans it separates. Full wing: a beam on −L..L clamped at ±a. The centre span
//! −a..a is clamped–clamped; the outer spans are cantilevers from the pillars. Cubic Hermite
//! elements are exact at the nodes for point loads at nodes, so the tolerance is rounding
//! (1e-9 relative).

mod common;

use common::{aluminium, tube};
use flexaero_core::Vec3;
use flexaero_struct::{BeamElement, BeamModel, LinearBeamSolver, NodalLoads, Support};

const L: f64 = 2.0;
const N_ELEMENTS: usize = 10;
/// The pillar node: y = 0.6 m.
const PILLAR: usize = 3;

/// The half wing 0..L along +y (node 0 on the plane of symmetry), pillar at node `PILLAR`.
fn half_wing() -> BeamModel {
    let nodes: Vec<Vec3> = (0..=N_ELEMENTS)
        .map(|i| Vec3::new(0.0, L * i as f64 / N_ELEMENTS as f64, 0.0))
        .collect();
    let elements = (0..N_ELEMENTS)
        .map(|e| BeamElement {
            nodes: [e, e + 1],
            section: tube(),
            material: aluminium(),
            orientation: Vec3::new(1.0, 0.0, 0.0),
        })
        .collect();
    BeamModel {
        nodes,
        elements,
        support: Support::SymmetricPillar {
            root: 0,
            pillar: PILLAR,
        },
        joints: Vec::new(),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn tip_load_bends_only_the_outer_cantilever() {
    let model = half_wing();
    let solver = LinearBeamSolver::new(&model).unwrap();
    let (p, torque) = (1500.0, 120.0);
    let mut loads = NodalLoads::zeros(model.nodes.len());
    loads.force[N_ELEMENTS].z = p;
    loads.moment[N_ELEMENTS].y = torque;
    let u = solver.solve(&loads).unwrap();
    let s = flexaero_struct::SectionStiffness::from_tube(&tube(), &aluminium());
    let a = model.nodes[PILLAR].y;
    let overhang = L - a;
    // Cantilever of length L − a from the pillar: w = P ℓ³/(3 EI), twist = T ℓ/GJ.
    let ei = s.ei_y;
    assert!(
        rel(
            u.translation[N_ELEMENTS].z,
            p * overhang.powi(3) / (3.0 * ei)
        ) < 1e-9
    );
    assert!(rel(u.rotation[N_ELEMENTS].y, torque * overhang / s.gj) < 1e-9);
    // The clamp isolates the centre span: no deflection or twist inboard.
    for i in 0..=PILLAR {
        assert!(u.translation[i].norm() < 1e-12 * u.translation[N_ELEMENTS].norm());
        assert!(u.rotation[i].norm() < 1e-12 * u.rotation[N_ELEMENTS].norm());
    }
    // Equilibrium: the pillar carries the whole load, the symmetry plane nothing.
    let r = solver.reactions(&loads, &u);
    assert!(rel(-r.force[PILLAR].z, p) < 1e-9);
    assert!(r.force[0].norm() < 1e-9 * p);
}

#[test]
fn centre_load_deflects_the_clamped_clamped_centre_span() {
    let model = half_wing();
    let solver = LinearBeamSolver::new(&model).unwrap();
    // A load P on the full wing's centre line: the half model takes P/2 at its root node.
    let p = 2000.0;
    let mut loads = NodalLoads::zeros(model.nodes.len());
    loads.force[0].z = 0.5 * p;
    let u = solver.solve(&loads).unwrap();
    let s = flexaero_struct::SectionStiffness::from_tube(&tube(), &aluminium());
    let span = 2.0 * model.nodes[PILLAR].y;
    // Clamped–clamped beam of length ℓ with a centre load: w = P ℓ³/(192 EI), zero slope at
    // the centre (the symmetry condition θ_x = 0 holds by construction).
    assert!(rel(u.translation[0].z, p * span.powi(3) / (192.0 * s.ei_y)) < 1e-9);
    assert_eq!(u.rotation[0].x, 0.0);
    assert_eq!(u.translation[0].y, 0.0);
    // Outboard of the pillar nothing moves.
    for i in PILLAR..=N_ELEMENTS {
        assert!(u.translation[i].norm() < 1e-12 * u.translation[0].norm());
    }
    // Symmetric support reaction: half the load at the pillar, the centre-line moment
    // P ℓ/8 carried across the plane of symmetry as the reaction moment about x at the root.
    let r = solver.reactions(&loads, &u);
    assert!(rel(-r.force[PILLAR].z, 0.5 * p) < 1e-9);
    assert!(rel(r.moment[0].x.abs(), p * span / 8.0) < 1e-9);
}

#[test]
fn pillar_on_the_root_is_the_clamped_root() {
    let mut pillar = half_wing();
    pillar.support = Support::SymmetricPillar { root: 0, pillar: 0 };
    let mut clamped = half_wing();
    clamped.support = Support::Clamped { node: 0 };
    let mut loads = NodalLoads::zeros(pillar.nodes.len());
    for (i, f) in loads.force.iter_mut().enumerate() {
        *f = Vec3::new(10.0 * i as f64, 0.0, 100.0 + 3.0 * i as f64);
    }
    let a = LinearBeamSolver::new(&pillar)
        .unwrap()
        .solve(&loads)
        .unwrap();
    let b = LinearBeamSolver::new(&clamped)
        .unwrap()
        .solve(&loads)
        .unwrap();
    assert_eq!(a.to_vector(), b.to_vector());
}

#[test]
fn a_pillar_outside_the_model_is_an_error() {
    let mut model = half_wing();
    model.support = Support::SymmetricPillar {
        root: 0,
        pillar: 99,
    };
    let err = LinearBeamSolver::new(&model).unwrap_err();
    assert!(err.to_string().contains("99"), "{err}");
}
