//! Surfaces described by `[[surface.section]]` in a case: a vertical fin with a tube spar and a
//! point mass placed by position, a V-tail, through `Vehicle::build` and a static analysis;
//! bad section input gives one error naming the key.

use std::path::Path;

use flexaero::analysis::{coupling_settings, run_static};
use flexaero::vehicle::FlightCondition;
use flexaero::{Case, Vehicle};
use flexaero_struct::Support;

/// A full-span rigid wing, a symmetric V-tail and a flexible vertical fin at sideslip
/// (`fin` is appended last so tests can edit it).
fn case_text(fin_extra: &str) -> String {
    format!(
        r#"
[case]
name = "fin-and-vee"

[flight]
speed_m_s = 30.0
alpha_deg = 2.0
beta_deg = 4.0
altitude_m = 0.0

[[surface]]
name = "wing"
span_m = 10.0
root_chord_m = 1.0
symmetric = false
n_span_nodes = 15
n_chord_nodes = 4
airfoil = {{ naca4 = "2412" }}

[[surface]]
name = "vee"
symmetric = false
n_span_nodes = 9
n_chord_nodes = 4
span_spacing = "uniform"
airfoil = {{ naca4 = "0012" }}

[[surface.section]]
leading_edge_m = [5.3, -1.2, 0.7]
chord_m = 0.4

[[surface.section]]
leading_edge_m = [5.0, 0.0, 0.0]
chord_m = 0.7

[[surface.section]]
leading_edge_m = [5.3, 1.2, 0.7]
chord_m = 0.4

[[surface]]
name = "fin"
symmetric = false
n_span_nodes = 9
n_chord_nodes = 4
airfoil = {{ naca4 = "0012" }}
{fin_extra}

[[surface.section]]
leading_edge_m = [5.0, 0.0, 0.0]
chord_m = 1.0
twist_deg = 0.0

[[surface.section]]
leading_edge_m = [5.6, 0.0, 1.5]
chord_m = 0.5
airfoil = {{ naca4 = "0009" }}

[surface.structure]
kind = "tube"
wall_thickness_m = [0.002]

[surface.structure.material]
youngs_modulus_pa = 71.7e9
shear_modulus_pa = 26.9e9
density_kg_m3 = 2810.0
yield_stress_pa = 503e6

[[surface.structure.point_mass]]
name = "antenna"
position_m = [5.78, 0.0, 1.52]
mass_kg = 0.3
"#
    )
}

fn case(fin_extra: &str) -> Case {
    Case::from_toml(&case_text(fin_extra), "sectioned.toml").unwrap()
}

/// (e) The case builds: the fin's sections have roll 90° (the V-tail's halves ∓30.3°, its root
/// the bisecting 0), the fin's beam is clamped at its root node 0 with the point mass on the
/// node nearest to position_m (the tip), the reference values come from the planform wing
/// unchanged; a static analysis in sideslip converges and bends the fin tip towards −y
/// (C_Y < 0 for β > 0, see the fin-in-sideslip test of flexaero-aero).
#[test]
fn a_case_with_section_surfaces_builds_and_solves_in_sideslip() {
    let case = case("");
    let vehicle = Vehicle::build(&case, Path::new(".")).unwrap();
    let fin = &vehicle.surfaces[2];
    assert!(
        fin.sections
            .iter()
            .all(|s| (s.roll - 0.5 * std::f64::consts::PI).abs() < 1e-15)
    );
    // Side area of the fin: ½ (1 + 0.5) · 1.5.
    assert!((fin.definition.planform_area() - 1.125).abs() < 1e-14);
    let vee = &vehicle.surfaces[1];
    let gamma = 0.7f64.atan2(1.2);
    assert!((vee.sections[0].roll + gamma).abs() < 1e-15);
    assert_eq!(vee.sections[4].roll, 0.0);
    assert!((vee.sections[8].roll - gamma).abs() < 1e-15);
    // Reference values: the first surface, the 10 m × 1 m wing.
    // (Gauss quadrature of the planform area: 10 m² to 2e-15.)
    assert!((vehicle.reference.area - 10.0).abs() < 1e-12);
    assert_eq!(vehicle.reference.span, 10.0);
    let st = &vehicle.structures[0];
    assert_eq!(st.surface, 2);
    assert!(matches!(st.beam.support, Support::Clamped { node: 0 }));
    assert_eq!(st.masses.point_masses[0].node, st.beam.nodes.len() - 1);
    let flight = FlightCondition::from_case(&case.flight).unwrap();
    let result = run_static(&vehicle, &flight, coupling_settings(&case.coupling)).unwrap();
    let u = &result.solution.displacements()[0];
    assert!(matches!(
        result.solution.status(),
        flexaero_couple::CouplingStatus::Converged
    ));
    let tip = u.translation.last().unwrap();
    println!("fin tip deflection {tip:?} m, CL {}", result.summary.cl);
    assert!(tip.y < 0.0, "the fin tip moves to port: {tip:?}");
    assert!(tip.y.abs() > 10.0 * tip.z.abs());
}

/// (e) Bad sections: one error naming the key.
#[test]
fn bad_section_input_names_the_key() {
    let err = |text: String| {
        let case = Case::from_toml(&text, "bad.toml");
        match case {
            Err(e) => e.to_string(),
            Ok(c) => Vehicle::build(&c, Path::new("."))
                .map(|_| ())
                .unwrap_err()
                .to_string(),
        }
    };
    // One section.
    let one = case_text("").replacen(
        "[[surface.section]]\nleading_edge_m = [5.6, 0.0, 1.5]",
        "[surface.extra_removed]\nleading_edge_m = [5.6, 0.0, 1.5]",
        1,
    );
    let one = one.replace(
        "[surface.extra_removed]\nleading_edge_m = [5.6, 0.0, 1.5]\nchord_m = 0.5\nairfoil = { naca4 = \"0009\" }\n",
        "",
    );
    let e = err(one);
    assert!(
        e.contains("surface[2].section") && e.contains("at least 2 sections"),
        "{e}"
    );
    // Negative chord.
    let e = err(case_text("").replace("chord_m = 0.5", "chord_m = -0.5"));
    assert!(
        e.contains("surface[2].section[1].chord_m = -0.5") && e.contains("(0, 50] m"),
        "{e}"
    );
    // A planform key together with sections.
    let e = err(case_text("span_m = 2.0"));
    assert!(
        e.contains("surface[2].span_m") && e.contains("must be absent"),
        "{e}"
    );
    // A planform without its span.
    let e = err(case_text("").replace("span_m = 10.0\n", ""));
    assert!(
        e.contains("surface[0].span_m") && e.contains("required"),
        "{e}"
    );
    // Coincident sections.
    let e = err(case_text("").replace("[5.6, 0.0, 1.5]", "[5.0, 0.0, 0.0]"));
    assert!(
        e.contains("surface[2].section[1].leading_edge_m") && e.contains("coincides"),
        "{e}"
    );
    // A point mass with both a station and a position.
    let e = err(case_text("").replace("mass_kg = 0.3", "mass_kg = 0.3\ny_m = 0.0"));
    assert!(e.contains("point_mass[0].position_m"), "{e}");
}

/// The schema lists the section keys with their units.
#[test]
fn the_schema_lists_the_section_keys() {
    let text = flexaero::schema::case_reference(&flexaero::registry());
    for key in ["section", "leading_edge_m", "chord_m", "position_m"] {
        assert!(text.contains(key), "schema lacks {key}");
    }
}
