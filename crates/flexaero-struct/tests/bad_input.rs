//! Bad input gives a `StructError` naming the field, value and element — never a panic.

mod common;

use common::{aluminium, tube};
use flexaero_core::Vec3;
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{BeamModel, LinearBeamSolver, NodalLoads, StructError, Support};

fn model() -> BeamModel {
    cantilever_tube(
        6,
        Vec3::zeros(),
        Vec3::y(),
        3.0,
        Vec3::z(),
        tube(),
        aluminium(),
    )
}

fn err(m: &BeamModel) -> StructError {
    let e = m.validate().unwrap_err();
    // The solver reports the same error (compared as text: NaN values are not PartialEq).
    assert_eq!(
        format!("{:?}", LinearBeamSolver::new(m).unwrap_err()),
        format!("{e:?}")
    );
    e
}

#[test]
fn negative_thickness_names_the_element() {
    let mut m = model();
    m.elements[3].section.wall_thickness = -0.001;
    let e = err(&m);
    assert!(matches!(
        e,
        StructError::OutOfRange { name: "wall_thickness [m]", value, element: Some(3), .. } if value == -0.001
    ));
    let text = e.to_string();
    assert!(
        text.contains("wall_thickness") && text.contains("-0.001") && text.contains("element 3"),
        "{text}"
    );
}

#[test]
fn thickness_above_radius_is_rejected() {
    let mut m = model();
    m.elements[1].section.wall_thickness = 0.06;
    assert!(matches!(
        err(&m),
        StructError::OutOfRange {
            name: "wall_thickness [m]",
            element: Some(1),
            ..
        }
    ));
}

#[test]
fn zero_length_element_is_rejected() {
    let mut m = model();
    m.nodes[3] = m.nodes[2];
    assert!(matches!(
        err(&m),
        StructError::OutOfRange { name: "element length [m]", value, element: Some(2), .. } if value == 0.0
    ));
}

#[test]
fn node_index_out_of_range_is_rejected() {
    let mut m = model();
    m.elements[4].nodes[1] = 42;
    assert_eq!(
        err(&m),
        StructError::NodeOutOfRange {
            node: 42,
            n_nodes: 7,
            element: Some(4)
        }
    );
    let mut m = model();
    m.support = Support::Clamped { node: 9 };
    assert_eq!(
        err(&m),
        StructError::NodeOutOfRange {
            node: 9,
            n_nodes: 7,
            element: None
        }
    );
    let mut m = model();
    m.elements[0].nodes = [1, 1];
    assert_eq!(
        err(&m),
        StructError::RepeatedNode {
            element: 0,
            node: 1
        }
    );
}

#[test]
fn non_positive_modulus_is_rejected() {
    for value in [0.0, -70e9] {
        let mut m = model();
        m.elements[5].material.youngs_modulus = value;
        assert!(matches!(
            err(&m),
            StructError::OutOfRange {
                name: "youngs_modulus [Pa]",
                element: Some(5),
                ..
            }
        ));
    }
}

#[test]
fn nan_inputs_are_rejected() {
    let mut m = model();
    m.nodes[2].z = f64::NAN;
    assert!(matches!(
        err(&m),
        StructError::NonFiniteNode { node: 2, .. }
    ));

    let mut m = model();
    m.elements[1].section.outer_radius = f64::NAN;
    assert!(matches!(
        err(&m),
        StructError::OutOfRange {
            name: "outer_radius [m]",
            element: Some(1),
            ..
        }
    ));

    let mut m = model();
    m.elements[2].material.density = f64::NAN;
    assert!(matches!(
        err(&m),
        StructError::OutOfRange {
            name: "density [kg/m^3]",
            element: Some(2),
            ..
        }
    ));

    let mut m = model();
    m.elements[0].orientation.x = f64::NAN;
    assert!(matches!(
        err(&m),
        StructError::OutOfRange {
            name: "orientation component",
            element: Some(0),
            ..
        }
    ));

    let m = model();
    let solver = LinearBeamSolver::new(&m).unwrap();
    let mut loads = NodalLoads::zeros(7);
    loads.moment[4].y = f64::NAN;
    assert!(matches!(
        solver.solve(&loads),
        Err(StructError::OutOfRange { .. })
    ));
    assert_eq!(
        solver.solve(&NodalLoads::zeros(5)).unwrap_err(),
        StructError::LengthMismatch {
            name: "loads.force",
            expected: 7,
            found: 5
        }
    );
}

#[test]
fn orientation_parallel_to_the_axis_is_rejected() {
    let mut m = model();
    m.elements[2].orientation = Vec3::new(0.0, -3.0, 0.0);
    assert!(matches!(
        err(&m),
        StructError::OutOfRange {
            name: "sin(angle between orientation and element axis)",
            element: Some(2),
            ..
        }
    ));
}

#[test]
fn unconnected_node_and_empty_models_are_rejected() {
    let mut m = model();
    m.nodes.push(Vec3::new(5.0, 5.0, 5.0));
    assert_eq!(
        err(&m),
        StructError::Disconnected {
            node: 7,
            support_node: 0
        }
    );
    // Two separate pieces: the second is not held.
    let mut m = model();
    m.elements.remove(2);
    assert_eq!(
        err(&m),
        StructError::Disconnected {
            node: 3,
            support_node: 0
        }
    );
    let mut m = model();
    m.elements.clear();
    assert_eq!(err(&m), StructError::Empty { what: "elements" });
}

#[test]
fn vanishing_bending_stiffness_is_reported_as_singular_not_a_panic() {
    // r_o = 1e-90 m passes the range checks but I = π r⁴/4 underflows to 0: no bending
    // stiffness, so K is singular and the factorisation must say so.
    let mut m = model();
    m.elements[3].section = flexaero_struct::TubeSection {
        outer_radius: 1e-90,
        wall_thickness: 1e-90,
    };
    assert_eq!(m.elements[3].section.second_moment(), 0.0);
    match LinearBeamSolver::new(&m) {
        Err(StructError::SingularStiffness { dof }) => {
            // The breakdown shows at a DOF of the part held only through the soft element
            // (nodes 4..=6): in root-to-tip elimination order, at its last rigid mode.
            assert!((4..=6).contains(&(dof / 6)), "dof {dof}");
        }
        other => panic!("expected SingularStiffness, got {other:?}"),
    }
}
