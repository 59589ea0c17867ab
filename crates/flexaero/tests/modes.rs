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
use flexaero::studies::static_study::analyse_case;
use flexaero::study::{DiskFolder, RunOptions, StudyRun};

fn with_modes(case: &Case, settings: &[(&str, toml::Value)]) -> Case {
    let mut table = toml::Table::new();
    for (k, v) in settings {
        table.insert((*k).into(), v.clone());
    }
    case.with_study(StudyTable::new("modes", table))
}

fn run(case: &Case, name: &str) -> StudyRun {
    common::run_study(case, name)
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

/// The default case with `point_mass` tables added to its structure.
fn with_point_masses(masses: &str) -> Case {
    let text = Case::default_case().to_toml().unwrap();
    let at = text.find("[surface.structure.material]").unwrap();
    let mut text = text.clone();
    text.insert_str(at, masses);
    Case::from_toml(&text, "point-mass.toml").unwrap()
}

/// A tip mass given in the case file (`[[surface.structure.point_mass]]` at y = 7.5 m, half
/// the spar's mass) lowers the first bending frequencies of both planes to the root of the
/// cantilever-with-tip-mass equation 1 + cos βL cosh βL + r βL (cos βL sinh βL − sin βL
/// cosh βL) = 0, r = M_t/(ρAL) = 0.5 (Blevins 1979, table 8-8): within 0.1 %.
#[test]
fn a_tip_mass_from_the_case_file_gives_the_tip_mass_frequency() {
    let vehicle = flexaero::vehicle::Vehicle::build(&Case::default_case(), Path::new(".")).unwrap();
    let tube = vehicle.structures[0].tube().unwrap();
    let spar_mass = tube.mass();
    let section = tube.elements[0].section;
    let case = with_point_masses(&format!(
        "[[surface.structure.point_mass]]\nname = \"tip tank\"\ny_m = 7.5\nmass_kg = {}\n\n",
        0.5 * spar_mass
    ));
    let r = run(
        &with_modes(&case, &[("n_modes", toml::Value::Integer(4))]),
        "modes-tip-mass",
    );
    let st = &output(&r).description.structures[0];
    assert!((st.mass_kg - 1.5 * spar_mass).abs() < 1e-10 * spar_mass);
    let f = |x: f64| 1.0 + x.cos() * x.cosh() + 0.5 * x * (x.cos() * x.sinh() - x.sin() * x.cosh());
    let (mut a, mut b) = (1.0_f64, 1.9_f64);
    assert!(f(a) * f(b) < 0.0);
    for _ in 0..100 {
        let c = 0.5 * (a + b);
        if (f(c) > 0.0) == (f(a) > 0.0) {
            a = c;
        } else {
            b = c;
        }
    }
    let beta_l = 0.5 * (a + b);
    let (e, rho, l) = (71.7e9, 2810.0, 7.5_f64);
    let want =
        beta_l * beta_l * (e * section.second_moment() / (rho * section.area() * l.powi(4))).sqrt();
    for m in &st.modes[..2] {
        assert!(
            ((m.omega_rad_s - want) / want).abs() < 1e-3,
            "{} vs {want}",
            m.omega_rad_s
        );
    }
}

/// The weight of a tip point mass W (include_weight) bends the sailplane's spar down by
/// W L³/(3 EI) more than without it, within 1 % (the aerodynamic feedback of an unswept
/// wing's bending is small, and a mass on the spar axis does not twist it); the point mass's
/// offset adds its moment: a mass 0.1 m ahead of the spar twists the tip nose-down (x is
/// downstream, so "ahead" is −x and its weight −W z gives the moment s × F with a −y
/// component, nose-down about the spar).
#[test]
fn the_weight_of_a_point_mass_deflects_the_spar() {
    let base = analyse_case(&Case::default_case(), Path::new(".")).unwrap();
    let w = 30.0 * 9.80665;
    let loaded = analyse_case(
        &with_point_masses("[[surface.structure.point_mass]]\ny_m = 7.5\nmass_kg = 30.0\n\n"),
        Path::new("."),
    )
    .unwrap();
    let vehicle = &base.vehicle;
    let section = vehicle.structures[0].tube().unwrap().elements[0].section;
    let ei = 71.7e9 * section.second_moment();
    let l: f64 = 7.5;
    let want = w * l.powi(3) / (3.0 * ei);
    let got = base.result.summary.tip_deflection - loaded.result.summary.tip_deflection;
    assert!(((got - want) / want).abs() < 1e-2, "{got} vs {want}");
    let ahead = analyse_case(
        &with_point_masses(
            "[[surface.structure.point_mass]]\ny_m = 7.5\nmass_kg = 30.0\noffset_m = [-0.1, 0.0, 0.0]\n\n",
        ),
        Path::new("."),
    )
    .unwrap();
    assert!(
        ahead.result.summary.tip_twist_deg < loaded.result.summary.tip_twist_deg,
        "{} vs {}",
        ahead.result.summary.tip_twist_deg,
        loaded.result.summary.tip_twist_deg
    );
}

/// Bad point masses name their key: a station off the beam, a negative mass, an inertia tensor
/// that is not positive semi-definite; an optimisation case with a point mass is refused
/// (its adjoint does not include their weight yet).
#[test]
fn bad_point_masses_name_their_key() {
    let build = |masses: &str| {
        let text = Case::default_case().to_toml().unwrap();
        let at = text.find("[surface.structure.material]").unwrap();
        let mut text = text.clone();
        text.insert_str(at, masses);
        Case::from_toml(&text, "bad.toml")
            .and_then(|c| flexaero::vehicle::Vehicle::build(&c, Path::new(".")).map(|_| ()))
    };
    let e = build("[[surface.structure.point_mass]]\ny_m = 9.0\nmass_kg = 1.0\n\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("point_mass[0].y_m") && e.contains("spanwise extent"),
        "{e}"
    );
    let e = build("[[surface.structure.point_mass]]\ny_m = 1.0\nmass_kg = -1.0\n\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("point_mass[0].mass_kg"), "{e}");
    let e = build(
        "[[surface.structure.point_mass]]\ny_m = 1.0\nmass_kg = 1.0\ninertia_kg_m2 = [1, 1, 1, 5, 0, 0]\n\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("point_mass[0].inertia_kg_m2") && e.contains("semi-definite"),
        "{e}"
    );
    let sink = Case::from_file(Path::new("../../cases/sailplane-sink-speed.toml")).unwrap();
    let text = sink.to_toml().unwrap();
    let at = text.find("[surface.structure.material]").unwrap();
    let mut text = text.clone();
    text.insert_str(
        at,
        "[[surface.structure.point_mass]]\ny_m = 1.0\nmass_kg = 1.0\n\n",
    );
    let case = Case::from_toml(&text, "opt.toml").unwrap();
    let e = flexaero::registry().check(&case).unwrap_err().to_string();
    assert!(e.contains("point_mass") && e.contains("adjoint"), "{e}");
}

/// `solver = "lanczos"` (the sparse block shift-invert Lanczos) gives the dense solver's
/// frequencies of the sailplane spar within 1e-6 relative, clamped and free (with the
/// symmetry conditions: three rigid-body modes), and says which solver ran; "auto" solves
/// this 150-DOF model densely. (1e-6 as the golden test: on this cosine-spaced mesh the low
/// eigenvalues carry the round-off of K itself, ≈ ε (L/h)⁴ — measured 1.7e-8 under last-bit
/// changes of E, and 5.6e-8 between the two solvers on the second clamped mode.)
#[test]
fn the_lanczos_solver_gives_the_dense_frequencies() {
    for support in ["case", "free"] {
        let settings = |solver: &str| {
            vec![
                ("n_modes", toml::Value::Integer(10)),
                ("support", toml::Value::String(support.into())),
                ("solver", toml::Value::String(solver.into())),
                ("animation_frames", toml::Value::Integer(0)),
            ]
        };
        let sparse = run(
            &with_modes(&Case::default_case(), &settings("lanczos")),
            &format!("modes-lanczos-{support}"),
        );
        let dense = run(
            &with_modes(&Case::default_case(), &settings("auto")),
            &format!("modes-auto-{support}"),
        );
        assert!(sparse.output.outcome().is_done());
        let (s, d) = (
            &output(&sparse).description.structures[0],
            &output(&dense).description.structures[0],
        );
        assert_eq!((s.solver.as_str(), d.solver.as_str()), ("lanczos", "dense"));
        for (a, b) in s.modes.iter().zip(&d.modes) {
            assert_eq!(a.kind, b.kind);
            if b.kind == "elastic" {
                assert!(
                    ((a.omega_rad_s - b.omega_rad_s) / b.omega_rad_s).abs() < 1e-6,
                    "{support}: mode {}: {} vs {}",
                    b.mode,
                    a.omega_rad_s,
                    b.omega_rad_s
                );
            }
        }
    }
}
