//! The polar study: every point is the static analysis at its angle of attack (to 1e-12), the
//! rigid polar that of the same vehicle without its structure, lift-coefficient points land on
//! their targets, and the characteristic values of a rigid high-aspect-ratio wing agree with
//! thin-airfoil and lifting-line theory.

mod common;

use std::path::Path;

use flexaero::Case;
use flexaero::case::StudyTable;
use flexaero::studies::polar::{PolarOutput, PolarRecord};
use flexaero::study::{DiskFolder, StudyRun};

fn with_polar(case: &Case, key: &str, values: &[f64]) -> Case {
    let mut settings = toml::Table::new();
    settings.insert(
        key.into(),
        toml::Value::Array(values.iter().map(|v| toml::Value::Float(*v)).collect()),
    );
    case.with_study(StudyTable::new("polar", settings))
}

fn run(case: &Case, name: &str) -> StudyRun {
    common::run_study(case, name)
}

fn output(run: &StudyRun) -> &PolarOutput {
    run.output.as_any().downcast_ref::<PolarOutput>().unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Every flexible point of the sailplane's polar is `flexaero run` of the case at that angle
/// of attack, and every rigid point that of the case without its structure: C_L, C_D, C_M and
/// the tip deflection to 1e-12 relative (the same analysis; in fact bit for bit).
#[test]
fn polar_points_are_the_static_analyses_at_their_angles() {
    let alphas = [-2.0, 1.5, 5.0];
    let polar = with_polar(&Case::default_case(), "alpha_deg", &alphas);
    let r = run(&polar, "polar-points");
    assert!(r.output.outcome().is_done());
    let out = output(&r);
    let rigid = out.rigid.as_ref().unwrap();
    for (k, &a) in alphas.iter().enumerate() {
        let mut case = Case::default_case();
        case.flight.alpha_deg = a;
        let flexible = common::analyse(&case, Path::new(".")).result.summary;
        case.surface[0].structure = None;
        let stiff = common::analyse(&case, Path::new(".")).result.summary;
        let (p, q) = (&out.flexible.points[k], &rigid.points[k]);
        for (got, want) in [
            (p.cl, flexible.cl),
            (p.cd, flexible.cd),
            (p.cm, flexible.cm),
            (p.tip_deflection_m, flexible.tip_deflection),
            (q.cl, stiff.cl),
            (q.cd, stiff.cd),
            (q.cm, stiff.cm),
        ] {
            assert!(rel(got, want) <= 1e-12, "α = {a}: {got} vs {want}");
        }
        assert_eq!(q.tip_deflection_m, 0.0);
    }
    // The flexible wing bends up more the more it lifts.
    let tips: Vec<f64> = out
        .flexible
        .points
        .iter()
        .map(|p| p.tip_deflection_m)
        .collect();
    assert!(tips.windows(2).all(|w| w[1] > w[0]), "{tips:?}");
    // Both lift-curve slopes are positive, and the structure changes the flexible one.
    let (f, s) = (out.flexible.fit.unwrap(), rigid.fit.unwrap());
    assert!(f.cl_alpha > 0.0 && s.cl_alpha > 0.0);
    assert!(f.cl_alpha != s.cl_alpha);
}

/// Glauert's solution of Prandtl's lifting-line equation for a straight wing of aspect ratio
/// A and taper λ (chord c_r (1 − (1 − λ)|2y/b|)) with section lift slope a₀ = 2π:
/// Γ = 2 b V Σ A_n sin nθ, y = −(b/2) cos θ, at 40 points on the half span,
/// Σ A_n sin nθ (sin θ + n μ(θ)) = μ(θ) α sin θ, μ = a₀ c(θ)/(4 b) (Glauert, *The Elements of
/// Aerofoil and Airscrew Theory*, 1926, §11.5; Anderson, *Fundamentals of Aerodynamics*, 6th
/// ed., §5.3.2); C_Lα = π A A₁ and e = A₁²/Σ n A_n² (odd n, symmetric loading). Converged to
/// 1e-7 with 40 terms (80 and 160 agree); for λ = 1 at A = 6 it gives δ = 1/e − 1 = 0.048, the
/// value of Glauert's chart.
fn lifting_line(aspect_ratio: f64, taper: f64) -> (f64, f64) {
    let n = 40;
    let root_over_span = 2.0 / (aspect_ratio * (1.0 + taper));
    let mut m = nalgebra::DMatrix::zeros(n, n);
    let mut rhs = nalgebra::DVector::zeros(n);
    for i in 0..n {
        let theta = (i as f64 + 0.5) * std::f64::consts::FRAC_PI_2 / n as f64;
        let chord_over_span = root_over_span * (1.0 - (1.0 - taper) * theta.cos());
        let mu = 2.0 * std::f64::consts::PI * chord_over_span / 4.0;
        for j in 0..n {
            let k = (2 * j + 1) as f64;
            m[(i, j)] = (k * theta).sin() * (theta.sin() + k * mu);
        }
        rhs[i] = mu * theta.sin();
    }
    let a = m.lu().solve(&rhs).unwrap();
    let sum: f64 = (0..n).map(|j| (2 * j + 1) as f64 * a[j] * a[j]).sum();
    (
        std::f64::consts::PI * aspect_ratio * a[0],
        a[0] * a[0] / sum,
    )
}

/// A rigid, untwisted wing of span 16 m, aspect ratio 20 and taper `taper` with section
/// `naca4`, 40 spanwise panels on the half span and `n_chord_nodes − 1` uniform chordwise
/// panels, incompressible: its polar.
fn ar20_wing(taper: f64, naca4: &str, n_chord_nodes: usize) -> Case {
    let mut case = Case::default_case();
    case.case.name = format!("ar20-{taper}-{n_chord_nodes}");
    let s = &mut case.surface[0];
    s.span_m = Some(16.0);
    s.root_chord_m = Some(2.0 * 16.0 / (20.0 * (1.0 + taper)));
    s.taper = Some(taper);
    s.airfoil = flexaero::case::AirfoilSpec::Naca4(naca4.into());
    s.n_span_nodes = 41;
    s.n_chord_nodes = n_chord_nodes;
    s.chord_spacing = flexaero::case::SpacingKind::Uniform;
    s.structure = None;
    case.aero.viscous = false;
    case.flight.speed_m_s = 10.0;
    with_polar(&case, "alpha_deg", &[-2.0, 0.0, 2.0, 4.0])
}

fn rigid_fit(case: &Case) -> flexaero::studies::polar::PolarFit {
    let r = run(case, &format!("polar-{}", case.case.name));
    let out = output(&r);
    assert!(out.rigid.is_none(), "a rigid case has one polar");
    out.flexible.fit.unwrap()
}

/// The zero-lift angle of the rigid rectangular AR-20 wing (NACA 2412) is the section's
/// thin-airfoil α_L0 (lifting-line theory: independent of the planform for an untwisted
/// wing), and the lattice converges to it at first order in the chordwise panel size: with 12,
/// 24 and 48 panels the error falls monotonically, by a factor of at least 1.8 per halving
/// (measured 2.3 and 2.9), the finest within 0.03° (measured 0.020°). The aerodynamic centre
/// lies at the quarter chord within 2 % of the chord (thin-airfoil theory; finite span moves it
/// little on an unswept wing; measured −1.1 %).
#[test]
fn the_zero_lift_angle_converges_to_thin_airfoil_theory() {
    let vehicle = flexaero::Vehicle::build(&ar20_wing(1.0, "2412", 13), Path::new(".")).unwrap();
    let alpha_l0 = vehicle.surfaces[0]
        .definition
        .common_airfoil()
        .unwrap()
        .zero_lift_angle()
        .to_degrees();
    let fits: Vec<_> = [13, 25, 49]
        .iter()
        .map(|&n| rigid_fit(&ar20_wing(1.0, "2412", n)))
        .collect();
    let errors: Vec<f64> = fits
        .iter()
        .map(|f| (f.alpha_zero_lift_deg - alpha_l0).abs())
        .collect();
    println!("AR 20: α₀ errors {errors:?}° against thin-airfoil α_L0 = {alpha_l0:.4}°");
    assert!(
        errors[0] / errors[1] > 1.8 && errors[1] / errors[2] > 1.8,
        "{errors:?}"
    );
    assert!(
        errors[2] < 0.03,
        "α₀ error {errors:?} (thin airfoil {alpha_l0}°)"
    );
    let chord = 0.8;
    let x_ac = fits[1].aerodynamic_centre_x_m;
    assert!(
        (x_ac - 0.25 * chord).abs() < 0.02 * chord,
        "x_ac {x_ac} vs c/4"
    );
}

/// The lift-curve slope and the induced span efficiency of the rigid AR-20 wing of taper 0.4
/// (close to the elliptic loading, where lifting-line theory is at its best; NACA 0012) are
/// Prandtl's lifting line's within 3 % (C_Lα; measured −1.2 %) and 4 % (e_i; measured +2.9 %
/// on these 40 spanwise panels, +2.2 % on 80: the lattice approaches its own limit from above,
/// and the lifting surface carries the tip load differently from the lifting line by O(c/b)).
#[test]
fn lift_slope_and_span_efficiency_agree_with_the_lifting_line() {
    let fit = rigid_fit(&ar20_wing(0.4, "0012", 5));
    let (cla, e) = lifting_line(20.0, 0.4);
    println!(
        "AR 20, λ 0.4: CLα {:.4} (lifting line {cla:.4}), e_i {:.4} ({e:.4})",
        fit.cl_alpha, fit.span_efficiency
    );
    assert!(
        rel(fit.cl_alpha, cla) < 0.03,
        "CLα {} vs {cla}",
        fit.cl_alpha
    );
    assert!(
        rel(fit.span_efficiency, e) < 0.04,
        "e {} vs {e}",
        fit.span_efficiency
    );
    // A symmetric section lifts nothing at 0° (1e-6°: round-off of the fit).
    assert!(
        fit.alpha_zero_lift_deg.abs() < 1e-6,
        "α₀ = {}",
        fit.alpha_zero_lift_deg
    );
    // Glauert's chart: the rectangular wing of aspect ratio 6 has δ = 0.048.
    let (_, e6) = lifting_line(6.0, 1.0);
    assert!(
        (1.0 / e6 - 1.0 - 0.048).abs() < 0.001,
        "δ = {}",
        1.0 / e6 - 1.0
    );
}

/// Points given by their lift coefficient land on it (1e-10, the default tolerance), and each
/// is the analysis at the angle of attack found (the α-polar at those angles gives the same
/// C_L to 1e-12). Both configurations reach every target, each at its own angle of attack.
#[test]
fn lift_coefficient_points_land_on_their_targets() {
    let targets = [0.4, 0.8, 1.1];
    let polar = with_polar(&Case::default_case(), "cl", &targets);
    let r = run(&polar, "polar-cl");
    assert!(r.output.outcome().is_done(), "{:?}", r.output.outcome());
    let out = output(&r);
    for polar in out.polars() {
        for (p, t) in polar.points.iter().zip(targets) {
            assert!(
                (p.cl - t).abs() <= 1e-10,
                "{}: {} vs {t}",
                polar.configuration,
                p.cl
            );
        }
    }
    let alphas: Vec<f64> = out.flexible.points.iter().map(|p| p.alpha_deg).collect();
    let check = run(
        &with_polar(&Case::default_case(), "alpha_deg", &alphas),
        "polar-cl-check",
    );
    for (a, b) in output(&check)
        .flexible
        .points
        .iter()
        .zip(&out.flexible.points)
    {
        assert!(rel(a.cl, b.cl) <= 1e-12, "{} vs {}", a.cl, b.cl);
    }
}

/// The files and the report: `polar.csv` holds every point of both configurations, the report
/// is re-created from the folder byte for byte and plots the four curves.
#[test]
fn the_polar_report_is_recreated_from_its_folder() {
    let polar = with_polar(&Case::default_case(), "alpha_deg", &[0.0, 4.0]);
    let r = run(&polar, "polar-report");
    let record = PolarRecord::read(&DiskFolder::new(&r.dir)).unwrap();
    assert_eq!(record.table.rows.len(), 4);
    assert_eq!(record.description.flexible, output(&r).flexible.fit);
    let html = std::fs::read_to_string(r.dir.join("report.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), 4);
    for title in [
        "Characteristic values",
        "Lift, drag and pitching moment",
        "Points",
    ] {
        assert!(html.contains(&format!("<h2>{title}</h2>")), "{title}");
    }
    std::fs::remove_file(r.dir.join("report.html")).unwrap();
    let again = std::fs::read_to_string(flexaero::registry().report(&r.dir).unwrap()).unwrap();
    assert_eq!(again, html);
}

/// Bad settings are one message naming the key: both or neither of `alpha_deg` and `cl`, a
/// single point, angles out of order, an unknown key.
#[test]
fn bad_polar_settings_name_the_key() {
    let registry = flexaero::registry();
    let base = Case::default_case();
    let err = |case: &Case| registry.check(case).unwrap_err().to_string();
    let e = err(&with_polar(&base, "alpha_deg", &[2.0]));
    assert!(e.contains("study.alpha_deg (number of values) = 1"), "{e}");
    let e = err(&with_polar(&base, "alpha_deg", &[2.0, 1.0]));
    assert!(
        e.contains("study.alpha_deg[1] = 1") && e.contains("ascending"),
        "{e}"
    );
    let e = err(&with_polar(&base, "alpha_deg", &[0.0, 45.0]));
    assert!(
        e.contains("study.alpha_deg[1] = 45 is out of range: valid [-30, 30] deg"),
        "{e}"
    );
    let e = err(&base.with_study(StudyTable::of_kind("polar")));
    assert!(
        e.starts_with("study.alpha_deg: a polar needs alpha_deg"),
        "{e}"
    );
    let mut both = with_polar(&base, "alpha_deg", &[0.0, 2.0]);
    both.study.settings.insert(
        "cl".into(),
        toml::Value::Array(vec![toml::Value::Float(0.5)]),
    );
    assert!(err(&both).contains("not both"), "{}", err(&both));
    let mut typo = with_polar(&base, "alpha_deg", &[0.0, 2.0]);
    typo.study
        .settings
        .insert("rigd".into(), toml::Value::Boolean(false));
    assert!(
        err(&typo).contains("unknown field `rigd`"),
        "{}",
        err(&typo)
    );
}
