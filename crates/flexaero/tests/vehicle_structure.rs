//! The joined vehicle structure from a case file (`[[beam]]`, `[[joint]]`, `[support]`): a
//! full-span wing and tail joined to a fuselage beam. Mass, centre of gravity and inertia
//! tensor against closed forms; free–free modes with exactly six rigid-body modes; the static
//! analysis in equilibrium (the support reaction balances lift and weight); bad input named.

mod common;

use std::path::Path;

use flexaero::Case;
use flexaero::case::{ReliefCase, StudyTable};
use flexaero::studies::modes::{ModesOutput, VEHICLE_STRUCTURE};
use flexaero::vehicle::ComponentKind;
use nalgebra::{Matrix3, Vector3};

const G0: f64 = 9.80665;

/// A 10 m rectangular wing (chord 1 m, t/c 0.12: a uniform tube r = 60 mm, t = 3 mm at 35 %
/// chord), a 3 m tail 5 m aft (r = 30 mm, t = 2 mm), a fuselage tube from x = −1 to 7 m
/// (r = 0.2 m, t = 3 mm) 0.3 m below the wing's spar; the wing on the fuselage by a rigid
/// joint, the tail by an elastic one; 80 kg payload at the fuselage node x = 1 m.
const VEHICLE: &str = r#"
[case]
name = "joined-vehicle"

[flight]
speed_m_s = 30.0
alpha_deg = 4.0
altitude_m = 0.0
load_factor = 1.0

[coupling]
tolerance = 1e-10

[[surface]]
name = "wing"
span_m = 10.0
root_chord_m = 1.0
symmetric = false
n_span_nodes = 21
n_chord_nodes = 5
span_spacing = "uniform"
airfoil = { naca4 = "0012" }
thickness_to_chord = 0.12

[surface.structure]
kind = "tube"
spar_chord_fraction = 0.35
wall_thickness_m = [0.003]

[[surface]]
name = "tail"
span_m = 3.0
root_chord_m = 0.6
symmetric = false
origin_m = [5.0, 0.0, 0.2]
n_span_nodes = 11
n_chord_nodes = 4
span_spacing = "uniform"
airfoil = { naca4 = "0012" }
thickness_to_chord = 0.1
twist_deg = [-2.0]

[surface.structure]
kind = "tube"
spar_chord_fraction = 0.35
wall_thickness_m = [0.002]

[[beam]]
name = "fuselage"
start_m = [-1.0, 0.0, -0.3]
end_m = [7.0, 0.0, -0.3]
n_elements = 16
outer_radius_m = 0.2
wall_thickness_m = 0.003

[[beam.point_mass]]
name = "payload"
position_m = [1.0, 0.0, -0.3]
mass_kg = 80.0

[[joint]]
parent = "fuselage"
child = "wing"
near_m = [0.35, 0.0, 0.0]

[[joint]]
parent = "fuselage"
child = "tail"
near_m = [5.21, 0.0, 0.0]
kind = "elastic"
translational_stiffness_n_m = [1e9, 1e9, 1e9]
rotational_stiffness_n_m_rad = [1e8, 1e8, 1e8]

[support]
kind = "clamped"
component = "fuselage"
near_m = [0.5, 0.0, -0.3]
"#;

fn case() -> Case {
    Case::from_toml(VEHICLE, "vehicle_structure.rs").unwrap()
}

/// Mass and inertia of a uniform straight tube from `a` to `b` as the consistent beam mass
/// represents it: m = ρ A L at the midpoint; about its own centre m L²/12 across the axis
/// (Euler–Bernoulli elements carry no rotary inertia of bending) and ρ J L about the axis.
fn tube(
    a: Vector3<f64>,
    b: Vector3<f64>,
    ro: f64,
    t: f64,
    rho: f64,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let ri = ro - t;
    let area = std::f64::consts::PI * (ro * ro - ri * ri);
    let polar = std::f64::consts::PI * (ro.powi(4) - ri.powi(4)) / 2.0;
    let l = (b - a).norm();
    let e = (b - a) / l;
    let m = rho * area * l;
    let across = m * l * l / 12.0;
    let axial = rho * polar * l;
    let inertia = Matrix3::identity() * across + e * e.transpose() * (axial - across);
    (m, 0.5 * (a + b), inertia)
}

/// The closed-form mass, centre of gravity and inertia tensor about it of the vehicle's
/// structure: three tubes and the payload (parallel-axis theorem). The tail's spar line at
/// 35 % chord of its sections twisted by −2° about the quarter chord:
/// x = 5 + 0.25 c + 0.1 c cos θ, z = 0.2 − 0.1 c sin θ.
fn closed_form() -> (f64, Vector3<f64>, Matrix3<f64>) {
    let rho = 2810.0;
    let (c, theta) = (0.6, -2f64.to_radians());
    let tail_x = 5.0 + 0.25 * c + 0.1 * c * theta.cos();
    let tail_z = 0.2 - 0.1 * c * theta.sin();
    let parts = [
        tube(
            Vector3::new(0.35, -5.0, 0.0),
            Vector3::new(0.35, 5.0, 0.0),
            0.06,
            0.003,
            rho,
        ),
        tube(
            Vector3::new(tail_x, -1.5, tail_z),
            Vector3::new(tail_x, 1.5, tail_z),
            0.03,
            0.002,
            rho,
        ),
        tube(
            Vector3::new(-1.0, 0.0, -0.3),
            Vector3::new(7.0, 0.0, -0.3),
            0.2,
            0.003,
            rho,
        ),
        (80.0, Vector3::new(1.0, 0.0, -0.3), Matrix3::zeros()),
    ];
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let cg = parts.iter().map(|p| p.0 * p.1).sum::<Vector3<f64>>() / mass;
    let inertia: Matrix3<f64> = parts
        .iter()
        .map(|(m, x, j)| {
            let d = x - cg;
            j + *m * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        })
        .sum();
    (mass, cg, inertia)
}

fn closed_form_mass() -> f64 {
    closed_form().0
}

#[test]
fn the_joined_vehicle_has_the_closed_form_mass_centre_of_gravity_and_inertia() {
    let model = common::build(&case(), Path::new("."));
    let v = &model.vehicle;
    let names: Vec<(&str, ComponentKind)> = v
        .components
        .iter()
        .map(|c| (c.name.as_str(), c.kind))
        .collect();
    assert_eq!(
        names,
        [
            ("wing", ComponentKind::Surface),
            ("tail", ComponentKind::Surface),
            ("fuselage", ComponentKind::Beam)
        ]
    );
    let joined = v.lattice.joined.as_ref().unwrap();
    assert_eq!(joined.model.joints.len(), 2);
    let (mass, cg, inertia) = closed_form();
    let props = flexaero_struct::MassProperties::of(&joined.model, &joined.masses);

    // Closed forms to 1e-10 relative (round-off of the assembly and of Φᵀ M Φ).
    assert!(
        (props.mass - mass).abs() < 1e-10 * mass,
        "{} vs {mass}",
        props.mass
    );
    for c in 0..3 {
        assert!(
            (props.centre_of_gravity[c] - cg[c]).abs() < 1e-10,
            "cg {c}: {} vs {}",
            props.centre_of_gravity[c],
            cg[c]
        );
    }
    let scale = inertia.amax();
    for r in 0..3 {
        for c in 0..3 {
            assert!(
                (props.inertia[(r, c)] - inertia[(r, c)]).abs() < 1e-9 * scale,
                "I[{r}{c}] {} vs {}",
                props.inertia[(r, c)],
                inertia[(r, c)]
            );
        }
    }
}

#[test]
fn the_free_free_vehicle_has_six_rigid_body_modes() {
    let mut table = toml::Table::new();
    table.insert("n_modes".into(), 12.into());
    table.insert("support".into(), "free".into());
    table.insert("animation_frames".into(), 0.into());
    let case = case().with_study(StudyTable::new("modes", table));
    let run = common::run_study(&case, "joined-vehicle-modes");
    let out = run.output.as_any().downcast_ref::<ModesOutput>().unwrap();
    let structures = &out.description.structures;
    assert_eq!(structures.len(), 1);
    let st = &structures[0];
    assert_eq!(st.surface, VEHICLE_STRUCTURE);
    let rigid = st.modes.iter().filter(|m| m.kind == "rigid-body").count();
    assert_eq!(
        rigid,
        6,
        "{:?}",
        st.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
    );
    let first_elastic = st.modes[6].frequency_hz;
    assert!(first_elastic > 1.0, "{first_elastic} Hz");
    // The rigid-body eigenvalues are round-off against the first elastic one.
    for m in &st.modes[..6] {
        assert!(
            m.eigenvalue.abs() < 1e-6 * st.modes[6].eigenvalue,
            "{}",
            m.eigenvalue
        );
    }
}

#[test]
fn the_clamped_vehicle_is_in_equilibrium_under_lift_and_weight() {
    let model = common::build(&case(), Path::new("."));
    let result = common::run_static(&model).unwrap();
    let s = &result.summary;
    assert!(s.converged, "{}", s.status);
    let vs = s.vehicle_structure.as_ref().unwrap();
    // The support balances lift and weight: R_z = W − L_z, with the weight of the
    // closed-form mass and L_z the air loads' z resultant, to 1e-8 of L_z.
    let flexaero::analysis::CoupledSolution::Vlm(solution) = &result.solution else {
        panic!("a vortex-lattice solution")
    };
    let (loads, _) = solution.joined.as_ref().unwrap();
    let total_z: f64 = loads.force.iter().map(|f| f.z).sum();
    let w = vs.mass_kg * G0;
    let air_z = total_z + w;
    assert!(air_z > 1000.0, "air load {air_z} N");
    let reaction = vs.support_reaction_force_n.unwrap();
    assert!(
        (reaction[2] - (w - air_z)).abs() < 1e-8 * air_z,
        "R_z {} vs W − L {}",
        reaction[2],
        w - air_z
    );
    assert!(vs.acceleration_m_s2.is_none());
    assert!((vs.mass_kg - closed_form_mass()).abs() < 1e-10 * vs.mass_kg);
    // Every component deflects; the wing most.
    let by_name = |n: &str| {
        vs.components
            .iter()
            .find(|c| c.name == n)
            .unwrap()
            .max_displacement_m
    };
    assert!(by_name("wing") > by_name("fuselage") && by_name("fuselage") > 0.0);
    assert!(by_name("tail") > 0.0);
}

#[test]
fn bad_vehicle_structures_name_the_key() {
    let expect = |edit: &dyn Fn(&mut Case), needles: &[&str]| {
        let mut c = case();
        edit(&mut c);
        let e = match common::try_build(&c, Path::new(".")) {
            Err(e) => e.to_string(),
            Ok(m) => match common::run_static(&m) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("{needles:?}: no error"),
            },
        };
        for n in needles {
            assert!(e.contains(n), "{n:?} not in: {e}");
        }
    };
    expect(&|c| c.support = None, &["support", "required"]);
    expect(
        &|c| c.joint[0].parent = "hull".into(),
        &["joint[0].parent", "'hull'", "fuselage"],
    );
    expect(
        &|c| c.surface[0].symmetric = true,
        &["surface[0].symmetric", "full span"],
    );
    expect(
        &|c| {
            c.joint.remove(1);
        },
        &["'tail' is not joined", "[[joint]]"],
    );
    expect(
        &|c| c.beam[0].wall_thickness_m = 0.5,
        &["beam[0].wall_thickness_m", "outer_radius_m"],
    );
    expect(
        &|c| {
            c.joint[1].rotational_stiffness_n_m_rad = None;
        },
        &["joint[1].rotational_stiffness_n_m_rad", "required"],
    );
    expect(
        &|c| c.beam[0].include_weight = false,
        &["include_weight", "every component"],
    );
    expect(
        &|c| c.support.as_mut().unwrap().inertia_relief = ReliefCase::Iterative,
        &["support.inertia_relief", "free"],
    );
}

/// The case's vehicle, free, with inertia relief by `method`.
fn free_vehicle(method: ReliefCase) -> Case {
    let mut c = case();
    let s = c.support.as_mut().unwrap();
    s.kind = flexaero::case::SupportKindCase::Free;
    s.component = None;
    s.near_m = None;
    s.inertia_relief = method;
    c
}

/// The free vehicle with inertia relief: its centre of mass accelerates by (ΣF)/m of the air
/// loads and the weight (1e-9), nothing holds it (no reaction), its elastic shape is in the
/// mean axes; the direct and the iterative (airship-study) relief give the same deformation
/// (1e-8 of the largest displacement) and accelerations.
#[test]
fn the_free_vehicle_is_balanced_by_inertia_relief() {
    let run = |method| {
        let model = common::build(&free_vehicle(method), Path::new("."));
        let result = common::run_static(&model).unwrap();
        assert!(result.summary.converged, "{}", result.summary.status);
        (model, result)
    };
    let (model, direct) = run(ReliefCase::Direct);
    let vs = direct.summary.vehicle_structure.as_ref().unwrap();
    assert!(vs.support_reaction_force_n.is_none());
    let flexaero::analysis::CoupledSolution::Vlm(solution) = &direct.solution else {
        panic!("a vortex-lattice solution")
    };
    let (loads, u) = solution.joined.as_ref().unwrap();
    let joined = model.vehicle.lattice.joined.as_ref().unwrap();
    let props = flexaero_struct::MassProperties::of(&joined.model, &joined.masses);
    let (force, _) = loads.resultant(&joined.model.nodes, &props.centre_of_gravity);
    let a = vs.acceleration_m_s2.unwrap();
    for k in 0..3 {
        assert!(
            (a[k] * props.mass - force[k]).abs() < 1e-9 * force.norm(),
            "a[{k}] m = {} vs F = {}",
            a[k] * props.mass,
            force[k]
        );
    }
    // Lift exceeds the weight at this speed: the aircraft accelerates upwards.
    assert!(a[2] > 0.0, "{a:?}");
    // Mean axes: the momentum of the elastic motion vanishes.
    let relief = flexaero_struct::beam::InertiaRelief::new(
        &joined.model,
        &joined.masses,
        None,
        flexaero_struct::beam::ReliefMethod::Direct,
    )
    .unwrap();
    let momentum = relief.mean_axis_momentum(u);
    let largest = u.translation.iter().map(|t| t.norm()).fold(0.0, f64::max);
    assert!(
        momentum
            .iter()
            .all(|m| m.abs() < 1e-9 * props.mass * largest),
        "{momentum:?}"
    );
    // The iterative scheme: the same deformation and accelerations.
    let (_, iterative) = run(ReliefCase::Iterative);
    let flexaero::analysis::CoupledSolution::Vlm(other) = &iterative.solution else {
        panic!("a vortex-lattice solution")
    };
    let (_, v) = other.joined.as_ref().unwrap();
    for (x, y) in u.translation.iter().zip(&v.translation) {
        assert!((x - y).norm() < 1e-8 * largest);
    }
    let b = iterative
        .summary
        .vehicle_structure
        .as_ref()
        .unwrap()
        .acceleration_m_s2
        .unwrap();
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() < 1e-9 * (a[2].abs() + 1.0));
    }
}

/// `flexaero schema` lists the vehicle-structure keys.
#[test]
fn the_schema_lists_the_vehicle_structure_keys() {
    let text = flexaero::schema::case_reference(&flexaero::registry());
    for key in [
        "beam",
        "start_m",
        "outer_radius_m",
        "joint",
        "parent",
        "child",
        "near_m",
        "translational_stiffness_n_m",
        "rotational_stiffness_n_m_rad",
        "support",
        "component",
    ] {
        assert!(text.contains(key), "schema lacks {key}");
    }
}

/// The two shipped wing–tail–fin cases describe the same vehicle: only `[case]` and
/// `[study]` differ.
#[test]
fn the_wing_tail_fin_cases_describe_one_vehicle() {
    let read = |name: &str| {
        Case::from_file(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../cases")
                .join(name),
        )
        .unwrap()
    };
    let (statics, modes) = (read("wing-tail-fin.toml"), read("wing-tail-fin-modes.toml"));
    let mut same = modes.clone();
    same.case = statics.case.clone();
    same.study = statics.study.clone();
    assert_eq!(same, statics);
    assert_eq!(modes.study.kind, "modes");
}

/// `reference.surface` picks the surface whose planform gives the reference values; a name
/// that is no surface is an error listing the surfaces.
#[test]
fn the_reference_surface_gives_the_reference_values() {
    let mut c = case();
    let wing = common::build(&c, Path::new(".")).vehicle.reference;
    assert!((wing.area - 10.0).abs() < 1e-12 && (wing.span - 10.0).abs() < 1e-12);
    c.reference.surface = Some("tail".into());
    let tail = common::build(&c, Path::new(".")).vehicle.reference;
    assert!((tail.area - 1.8).abs() < 1e-12 && (tail.span - 3.0).abs() < 1e-12);
    assert!((tail.chord - 0.6).abs() < 1e-12);
    c.reference.surface = Some("canard".into());
    let e = common::try_build(&c, Path::new("."))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("reference.surface") && e.contains("wing, tail"),
        "{e}"
    );
}
