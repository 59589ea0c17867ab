//! The modes study through the registry: the sailplane's uniform tube spar, clamped at its
//! root, against the Euler–Bernoulli cantilever (bending in both planes, torsion); free, with
//! the symmetry conditions of a half-span model, three rigid-body modes; the files, the report
//! re-created from the folder, and bad settings.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use flexaero::Case;
use flexaero::case::StudyTable;
use flexaero::studies::modes::{ModesOutput, ModesRecord};
use flexaero::study::{DiskFolder, RunOptions, StudyRun};

fn with_modes(case: &Case, settings: &[(&str, toml::Value)]) -> Case {
    let mut table = toml::Table::new();
    for (k, v) in settings {
        table.insert((*k).into(), v.clone());
    }
    case.with_study(StudyTable::new("modes", table))
}

fn run(case: &Case, name: &str) -> StudyRun {
    flexaero::registry()
        .run(
            case,
            Path::new("."),
            &RunOptions {
                out_root: &common::scratch(name),
                restart: false,
                progress: &|_| {},
            },
        )
        .unwrap()
}

fn output(run: &StudyRun) -> &ModesOutput {
    run.output.as_any().downcast_ref::<ModesOutput>().unwrap()
}

/// The sailplane's spar (cases/sailplane.toml: a 7.5 m half span of uniform aluminium tube,
/// r = 63 mm, t = 4.4 mm, 25 cosine-spaced elements; the section read from the vehicle) clamped at the root: its first two
/// elastic modes are the first flap and lag bending modes, equal (a tube), at the
/// Euler–Bernoulli ω₁ = 1.87510² √(EI/(ρA L⁴)); the next pair at 4.69409²; the first torsion
/// mode at π/(2L) √(G/ρ) — each within 0.1 %; the two planes' frequencies of each of the first
/// four pairs agree within 1e-10. The structural mass is ρ A L (1e-12) and
/// the study's outcome is done.
#[test]
fn the_sailplane_spar_has_the_euler_bernoulli_cantilever_frequencies() {
    let case = with_modes(
        &Case::default_case(),
        &[("n_modes", toml::Value::Integer(12))],
    );
    let r = run(&case, "modes-sailplane");
    assert!(r.output.outcome().is_done());
    let st = &output(&r).description.structures[0];
    assert!(st.modes.iter().all(|m| m.kind == "elastic"));
    let s = &Case::default_case().surface[0];
    let material = s
        .structure
        .as_ref()
        .and_then(|st| st.tube())
        .expect("the default case has a tube spar")
        .material
        .clone();
    let (e, g, rho) = (
        material.youngs_modulus_pa,
        material.shear_modulus_pa,
        material.density_kg_m3,
    );
    // The tube as the vehicle builds it: outer radius (t/c) c/2 with the t/c of the shipped
    // NACA 63(3)-618 coordinates, the same on every element (to round-off).
    let vehicle = flexaero::vehicle::Vehicle::build(&Case::default_case(), Path::new(".")).unwrap();
    let tube = vehicle.structures[0].tube().unwrap();
    let section = tube.elements[0].section;
    for e in &tube.elements {
        let d = (e.section.outer_radius / section.outer_radius - 1.0)
            .abs()
            .max((e.section.wall_thickness / section.wall_thickness - 1.0).abs());
        assert!(
            d < 1e-12,
            "a non-uniform tube: {:?} vs {section:?}",
            e.section
        );
    }
    let area = section.area();
    let i = section.second_moment();
    let l: f64 = 7.5;
    let bending = |beta_l: f64| beta_l * beta_l * (e * i / (rho * area * l.powi(4))).sqrt();
    let torsion = PI / (2.0 * l) * (g / rho).sqrt();
    let omega: Vec<f64> = st.modes.iter().map(|m| m.omega_rad_s).collect();
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            ((got - want) / want).abs() < 1e-3,
            "{what}: {got} vs {want} ({omega:?})"
        )
    };
    // The tube bends alike in both planes: each pair agrees to round-off of the low modes,
    // which the shift-invert solve keeps at a few ε of λ₁ although this cosine-spaced mesh has
    // λ_max/λ₁ ≈ 1e10.
    for pair in omega[..8].chunks(2) {
        assert!(((pair[0] - pair[1]) / pair[0]).abs() < 1e-10, "{pair:?}");
    }
    close(omega[0], bending(1.875_104_068_7), "first bending");
    close(
        omega[1],
        bending(1.875_104_068_7),
        "first bending, other plane",
    );
    close(omega[2], bending(4.694_091_133_0), "second bending");
    close(
        omega[3],
        bending(4.694_091_133_0),
        "second bending, other plane",
    );
    let nearest_torsion = omega
        .iter()
        .copied()
        .min_by(|a, b| (a - torsion).abs().total_cmp(&(b - torsion).abs()))
        .unwrap();
    close(nearest_torsion, torsion, "first torsion");
    let mass = rho * area * l;
    assert!(
        ((st.mass_kg - mass) / mass).abs() < 1e-12,
        "{} vs {mass}",
        st.mass_kg
    );
}

/// Free, the half-span model keeps the symmetry conditions at y = 0: three rigid-body modes
/// (surge, heave, pitch) come first, then the free–free symmetric bending modes of the whole
/// 15 m wing (β L = 4.73004 over the full span, both planes), within 0.1 %.
#[test]
fn a_free_half_span_has_three_rigid_body_modes_then_the_free_free_wing_modes() {
    let case = with_modes(
        &Case::default_case(),
        &[
            ("n_modes", toml::Value::Integer(8)),
            ("support", toml::Value::String("free".into())),
            ("animation_frames", toml::Value::Integer(0)),
        ],
    );
    let r = run(&case, "modes-free");
    let st = &output(&r).description.structures[0];
    let kinds: Vec<&str> = st.modes.iter().map(|m| m.kind.as_str()).collect();
    assert_eq!(
        &kinds[..4],
        &["rigid-body", "rigid-body", "rigid-body", "elastic"]
    );
    let vehicle = flexaero::vehicle::Vehicle::build(&Case::default_case(), Path::new(".")).unwrap();
    let section = vehicle.structures[0].tube().unwrap().elements[0].section;
    let (e, rho) = (71.7e9, 2810.0);
    let ratio = section.second_moment() / section.area();
    let span: f64 = 15.0;
    let want = 4.730_040_744_9_f64.powi(2) * (e * ratio / (rho * span.powi(4))).sqrt();
    for m in &st.modes[3..5] {
        assert!(
            ((m.omega_rad_s - want) / want).abs() < 1e-3,
            "{} vs {want}",
            m.omega_rad_s
        );
    }
    assert!(!r.dir.join("animation").exists());
}

/// The files: modes.csv (a row per mode), modes.json, modes.pvd and a .vtu per mode in
/// shapes/, an animated .pvd per mode with its frames in animation/; the report is re-created from the folder byte for
/// byte, with a frequency plot and four mode-shape views.
#[test]
fn the_modes_report_is_recreated_from_its_folder() {
    let case = with_modes(
        &Case::default_case(),
        &[
            ("n_modes", toml::Value::Integer(6)),
            ("animation_frames", toml::Value::Integer(4)),
        ],
    );
    let r = run(&case, "modes-report");
    let csv = std::fs::read_to_string(r.dir.join("modes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
    for f in [
        "modes.json",
        "modes.pvd",
        "shapes/mode-00-01.vtu",
        "animation/mode-00-06.pvd",
        "animation/mode-00-06-03.vtu",
    ] {
        assert!(r.dir.join(f).is_file(), "{f}");
    }
    let record = ModesRecord::read(&DiskFolder::new(&r.dir)).unwrap();
    assert_eq!(record.description, output(&r).description);
    let html = std::fs::read_to_string(r.dir.join("report.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), 1 + 4);
    std::fs::remove_file(r.dir.join("report.html")).unwrap();
    let again = std::fs::read_to_string(flexaero::registry().report(&r.dir).unwrap()).unwrap();
    assert_eq!(again, html);
}

/// Bad settings are one message naming the key: no modes, more modes than free degrees of
/// freedom, too many animation frames, an unknown support, an unknown key.
#[test]
fn bad_modes_settings_name_the_key() {
    let registry = flexaero::registry();
    let base = Case::default_case();
    let err = |case: &Case| registry.check(case).unwrap_err().to_string();
    let e = err(&with_modes(&base, &[("n_modes", toml::Value::Integer(0))]));
    assert!(e.contains("study.n_modes = 0"), "{e}");
    let e = err(&with_modes(
        &base,
        &[("animation_frames", toml::Value::Integer(65))],
    ));
    assert!(e.contains("study.animation_frames = 65"), "{e}");
    let e = err(&with_modes(
        &base,
        &[("support", toml::Value::String("pinned".into()))],
    ));
    assert!(e.contains("pinned"), "{e}");
    let e = err(&with_modes(&base, &[("n_mode", toml::Value::Integer(3))]));
    assert!(e.contains("unknown field `n_mode`"), "{e}");
    // 26 nodes, the root clamped: 150 free degrees of freedom.
    let too_many = with_modes(&base, &[("n_modes", toml::Value::Integer(151))]);
    let e = flexaero::registry()
        .run(
            &too_many,
            Path::new("."),
            &RunOptions {
                out_root: &common::scratch("modes-too-many"),
                restart: false,
                progress: &|_| {},
            },
        )
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("study.n_modes = 151") && e.contains("150 free"),
        "{e}"
    );
}
