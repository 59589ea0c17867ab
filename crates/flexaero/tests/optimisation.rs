//! The aerostructural optimisation problem: every function's gradient with respect to every
//! kind of design variable against central differences of the converged coupled solution; the
//! functions against the production static analysis; an end-to-end run with its history and
//! a restart.

use std::path::Path;

use flexaero::FlexaeroError;
use flexaero::case::Case;
use flexaero::studies::optimisation::{
    AerostructuralProblem, DESIGN_TOLERANCE, FunctionKind, OptimisationOutput, OptimisationStudy,
};
use flexaero::studies::static_study::analyse_case;
use flexaero::study::RunOptions;
use flexaero::study::registry::parse_settings;
use flexaero_opt::{Problem, read_history};

/// The optimisation problem of a case.
fn problem_of(case: &Case) -> Result<AerostructuralProblem, FlexaeroError> {
    let settings = parse_settings::<OptimisationStudy>(case)?;
    AerostructuralProblem::new(case, &settings, Path::new("."))
}

/// Runs and writes the optimisation of `case` under `root`; its output and results folder.
fn run_and_write(
    case: &Case,
    root: &Path,
    restart: bool,
) -> (flexaero::study::StudyRun, std::path::PathBuf) {
    let run = flexaero::registry()
        .run(
            case,
            Path::new("."),
            &RunOptions {
                out_root: root,
                restart,
                progress: &|_| {},
            },
        )
        .unwrap();
    let dir = run.dir.clone();
    (run, dir)
}

fn outcome(
    run: &flexaero::study::StudyRun,
) -> &flexaero::studies::optimisation::OptimisationOutcome {
    &run.output
        .as_any()
        .downcast_ref::<OptimisationOutput>()
        .unwrap()
        .outcome
}

/// A coarse (7 × 3 nodes) sailplane-like wing with every kind of design variable.
const CASE: &str = r#"
[case]
name = "opt-fd"

[flight]
speed_m_s = 25.0
alpha_deg = 3.0
altitude_m = 1000.0

[aero]
kind = "vlm"
viscous = true

[coupling]
tolerance = 1e-10

[[surface]]
name = "wing"
span_m = 15.0
root_chord_m = 0.7
taper = 0.8
sweep_deg = 2.0
dihedral_deg = 3.0
twist_deg = [1.0, 0.5, 0.0, -1.0]
chord_scale = [1.0, 1.0, 0.9]
symmetric = true
n_span_nodes = 7
n_chord_nodes = 3
span_spacing = "cosine"
airfoil = { naca4 = "2412" }

[surface.structure]
kind = "tube"
spar_chord_fraction = 0.35
wall_thickness_m = [0.004, 0.003, 0.002]

[study]
kind = "optimisation"
objective = "sink_speed_m_s"
fixed_weight_N = 2500.0

[[study.design_variable]]
name = "alpha_deg"
lower = -10.0
upper = 10.0

[[study.design_variable]]
name = "speed_m_s"
lower = 10.0
upper = 60.0

[[study.design_variable]]
name = "taper"
lower = 0.3
upper = 1.0

[[study.design_variable]]
name = "span_m"
lower = 10.0
upper = 20.0

[[study.design_variable]]
name = "sweep_deg"
lower = -10.0
upper = 10.0

[[study.design_variable]]
name = "dihedral_deg"
lower = -10.0
upper = 10.0

[[study.design_variable]]
name = "twist_deg"
lower = -10.0
upper = 15.0

[[study.design_variable]]
name = "chord_scale"
lower = 0.5
upper = 1.5

[[study.design_variable]]
name = "wall_thickness_m"
lower = 0.001
upper = 0.05

[[study.constraint]]
name = "lift_over_weight"
equals = 1.0

[[study.constraint]]
name = "failure"
upper = 0.0

[[study.constraint]]
name = "thickness_minus_radius_m"
upper = 0.0
"#;

fn problem() -> AerostructuralProblem {
    problem_of(&Case::from_toml(CASE, "opt-fd.toml").unwrap()).unwrap()
}

/// Every scalar function and every t − r margin against central differences, for every
/// design variable: |adjoint − FD| ≤ 1e-5 |FD| + 1e-8 · max(|f|, 1e-3) · (typical range of the
/// variable)/h... stated per variable below. The coupled solution is converged to 1e-12, so
/// the FD rounding is ~1e-12 |f|/h.
#[test]
fn every_gradient_matches_central_differences() {
    let mut p = problem();
    p.gradients_of_all = true;
    let x0 = p.baseline();
    let f0 = p.functions(&x0, true).unwrap();
    let kinds = [
        FunctionKind::SinkSpeed,
        FunctionKind::Cl,
        FunctionKind::Cd,
        FunctionKind::Cdi,
        FunctionKind::LiftOverDrag,
        FunctionKind::LiftOverWeight,
        FunctionKind::StructuralMass,
        FunctionKind::Range,
        FunctionKind::Endurance,
        FunctionKind::Failure,
        FunctionKind::TipDeflection,
        FunctionKind::Span,
        FunctionKind::Area,
        FunctionKind::AspectRatio,
    ];
    for (j, var) in p.variables().to_vec().iter().enumerate() {
        let h = 1e-5 * (var.upper - var.lower);
        let mut xp = x0.clone();
        let mut xm = x0.clone();
        xp[j] += h;
        xm[j] -= h;
        let fp = p.functions(&xp, false).unwrap();
        let fm = p.functions(&xm, false).unwrap();
        for k in kinds {
            let q = f0.get(k).unwrap();
            let fd = (fp.get(k).unwrap().value - fm.get(k).unwrap().value) / (2.0 * h);
            // Coupled solution converged to 1e-12: values good to ~1e-11 relative, so the FD
            // rounding is below 1e-10 |f|/h.
            let floor = 1e-10 * q.value.abs().max(1e-3) / h;
            assert!(
                (q.gradient[j] - fd).abs() <= 1e-5 * fd.abs() + floor,
                "d{}/d{}: adjoint {:e} vs FD {:e}",
                k.key(),
                var.name,
                q.gradient[j],
                fd
            );
        }
        for (e, q) in f0.thickness_minus_radius.iter().enumerate() {
            let fd = (fp.thickness_minus_radius[e].value - fm.thickness_minus_radius[e].value)
                / (2.0 * h);
            assert!(
                (q.gradient[j] - fd).abs() <= 1e-6 * fd.abs() + 1e-10,
                "d(t - r)[{e}]/d{}: {:e} vs FD {:e}",
                var.name,
                q.gradient[j],
                fd
            );
        }
    }
}

/// The optimisation's functions are the production static analysis's numbers: C_L, C_D, C_Di,
/// C_Dv, spar mass, KS failure and tip deflection of `flexaero run` on the same case. The
/// optimisation converges every design to 1e-12 ([`DESIGN_TOLERANCE`]); with the case's
/// `[coupling] tolerance` at 1e-12 too, the two are the same computation (vehicle, solver,
/// reduction) and agree to round-off in the coefficients' last operations (bound 1e-13
/// relative); at the case's own 1e-10 they agree to the solve's tolerance (bound 1e-8).
#[test]
fn functions_equal_the_static_analysis() {
    let mut p = problem();
    // From the undeformed shape, as the static analysis.
    p.warm_start = false;
    let x0 = p.baseline();
    let f = p.functions(&x0, false).unwrap();
    for (tolerance, bound) in [(DESIGN_TOLERANCE, 1e-13), (1e-10, 1e-8)] {
        let text = CASE.replace("tolerance = 1e-10", &format!("tolerance = {tolerance:e}"));
        let case = Case::from_toml(&text, "opt-fd.toml").unwrap();
        functions_agree(
            &f,
            &analyse_case(&case, Path::new(".")).unwrap().result.summary,
            bound,
        );
    }
}

fn functions_agree(
    f: &flexaero::studies::optimisation::DesignFunctions,
    s: &flexaero::analysis::StaticSummary,
    bound: f64,
) {
    let pairs = [
        (FunctionKind::Cl, s.cl),
        (FunctionKind::Cd, s.cd),
        (FunctionKind::Cdi, s.cdi),
        (FunctionKind::StructuralMass, s.structural_mass),
        (FunctionKind::Failure, s.failure),
        (FunctionKind::TipDeflection, s.tip_deflection),
    ];
    for (k, reference) in pairs {
        let v = f.get(k).unwrap().value;
        assert!(
            (v - reference).abs() <= bound * reference.abs(),
            "{}: optimisation {v} vs static analysis {reference} (bound {bound:e})",
            k.key()
        );
    }
}

/// The run case: α, speed, taper, twist and thickness (span, sweep, dihedral and chord free
/// make a 7 × 3 wing that the optimiser can drive into static divergence), with the wall
/// thickness at least `min_wall` and the constraints `extra` (TOML) added.
fn run_case(min_wall: &str, extra: &str) -> Case {
    let mut text = CASE.replace("name = \"opt-fd\"", "name = \"opt-run\"");
    for (name, lower, upper) in [
        ("span_m", "10.0", "20.0"),
        ("sweep_deg", "-10.0", "10.0"),
        ("dihedral_deg", "-10.0", "10.0"),
        ("chord_scale", "0.5", "1.5"),
    ] {
        let block = format!(
            "[[study.design_variable]]\nname = \"{name}\"\nlower = {lower}\nupper = {upper}\n\n"
        );
        assert!(text.contains(&block), "{name}");
        text = text.replace(&block, "");
    }
    let text = text.replace(
        "name = \"wall_thickness_m\"\nlower = 0.001",
        &format!("name = \"wall_thickness_m\"\nlower = {min_wall}"),
    );
    Case::from_toml(&format!("{text}\n{extra}"), "opt-run.toml").unwrap()
}

/// An optimum outside the model's range is a not-converged outcome, not a result: with 1 mm
/// walls allowed and no deflection limit, SLSQP thins the spar until the optimum bends it
/// through 24° of structural rotation, beyond the 20° of the linear beam and the
/// small-rotation rigid link (`flexaero_couple::static_aeroelastic::MAX_ROTATION`). The
/// study names the reason, writes its files and its outcome is not converged (exit code 1).
/// (Trial designs beyond the limit on the way — the fourth reaches 64° — are evaluated: the
/// driver's trial points are not results.)
#[test]
fn an_optimum_outside_the_model_is_a_not_converged_outcome() {
    let case = run_case("0.001", "");
    let root = std::env::temp_dir().join(format!("flexaero-opt-stop-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let (run, dir) = run_and_write(&case, &root, false);
    let o = outcome(&run);
    assert!(!o.converged);
    let reason = o.stop_reason.as_deref().unwrap();
    assert!(
        reason.contains("optimum lies outside the model's range")
            && reason.contains("structural rotation"),
        "{reason}"
    );
    assert_eq!(o.status, reason);
    assert!(matches!(
        run.output.outcome(),
        flexaero::study::Outcome::NotConverged { .. }
    ));
    let h = read_history(dir.join("history.sqlite")).unwrap();
    assert_eq!(h.entries.len(), o.evaluations);
    assert!(dir.join("optimum").join("summary.json").is_file());
    let _ = std::fs::remove_dir_all(&root);
}

/// A small optimisation runs to convergence, records one history row per evaluation, and a
/// restart resumes from the last recorded design and appends to the same history.
#[test]
fn optimisation_runs_records_and_restarts() {
    let case = run_case(
        "0.001",
        // The tip may rise by 1 m (13 % of the half span), well inside the linear beam's range.
        "[[study.constraint]]\nname = \"tip_deflection_m\"\nupper = 1.0\n",
    );
    let root = std::env::temp_dir().join(format!("flexaero-opt-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let (first, dir) = run_and_write(&case, &root, false);
    let run = outcome(&first);
    assert!(run.converged, "{}", run.status);
    let h = read_history(dir.join("history.sqlite")).unwrap();
    assert_eq!(h.entries.len(), run.evaluations);
    for f in ["optimisation.json", "optimisation.md", "optimum.toml"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert!(dir.join("optimum").join("summary.json").is_file());
    // The optimum is feasible and sinks slower than the baseline.
    assert!(run.max_violation <= 1e-6);
    let sink = run
        .comparison
        .iter()
        .find(|r| r.quantity.starts_with("sink speed"))
        .unwrap();
    assert!(sink.optimum < sink.baseline, "{sink:?}");
    let (second, _) = run_and_write(&case, &root, true);
    let again = outcome(&second);
    assert!(again.restarted);
    let h2 = read_history(dir.join("history.sqlite")).unwrap();
    assert_eq!(h2.entries.len(), h.entries.len() + again.evaluations);
    // Resumed at the converged design: it stops quickly at the same objective.
    assert!((again.objective - run.objective).abs() <= 1e-6 * run.objective.abs());
    let _ = std::fs::remove_dir_all(&root);
}

/// A bound outside the model's range is one message naming the bound, before anything runs; an
/// objective that is undefined at the baseline is named too.
#[test]
fn bad_bounds_and_variables_are_errors_that_name_the_key() {
    let text = CASE.replace(
        "name = \"wall_thickness_m\"\nlower = 0.001",
        "name = \"wall_thickness_m\"\nlower = 0.0",
    );
    let case = Case::from_toml(&text, "bad.toml").unwrap();
    let e = problem_of(&case).unwrap_err().to_string();
    assert!(
        e.contains("study.design_variable[8].lower") && e.contains("wall_thickness_m"),
        "{e}"
    );
    // At α = −8° the wing pushes down: C_L < 0 and the sink speed √(2W/ρS)·C_D/C_L^1.5 is
    // undefined — an error naming the objective, not a NaN handed to the driver.
    let text = CASE.replace("alpha_deg = 3.0", "alpha_deg = -8.0");
    let case = Case::from_toml(&text, "bad.toml").unwrap();
    let e = problem_of(&case).unwrap_err().to_string();
    assert!(e.contains("sink_speed_m_s") && e.contains("NaN"), "{e}");
}

/// A design whose coupled solution does not converge stops the optimisation as an outcome,
/// not an error: with span, sweep, dihedral and chord free as well, SLSQP's fifth trial
/// design (19 m span, 1 mm walls) is past the wing's static divergence speed; the fixed-point
/// solver recognises divergence (dominant eigenvalue of the coupled loop ≈ 18.5 > 1) and the
/// study ends at the last design recorded before it, naming the design and the reason, with
/// its files written and a not-converged outcome (exit code 1).
#[test]
fn a_diverging_design_stops_the_optimisation_as_an_outcome() {
    let case = Case::from_toml(
        &CASE.replace("name = \"opt-fd\"", "name = \"opt-diverge\""),
        "opt-diverge.toml",
    )
    .unwrap();
    let root = std::env::temp_dir().join(format!("flexaero-opt-diverge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let (run, dir) = run_and_write(&case, &root, false);
    let o = outcome(&run);
    assert!(!o.converged);
    let reason = o.stop_reason.as_deref().unwrap();
    assert!(
        reason.starts_with("stopped at the design [")
            && reason.contains("static aeroelastic divergence"),
        "{reason}"
    );
    assert!(matches!(
        run.output.outcome(),
        flexaero::study::Outcome::NotConverged { .. }
    ));
    let h = read_history(dir.join("history.sqlite")).unwrap();
    assert_eq!(h.entries.len(), o.evaluations);
    assert_eq!(o.optimum_x, h.entries.last().unwrap().record.x);
    assert!(dir.join("optimum").join("summary.json").is_file());
    let _ = std::fs::remove_dir_all(&root);
}

/// The work of one evaluation with gradients — counted where it is done: coupled-loop passes,
/// factorisations, aerodynamic and beam solves, Jacobian rows and products, reverse sweeps —
/// is the same for 5 and for 200 design variables (α with 2 + 2 or 99 + 100 twist and
/// wall-thickness control points; zero twist and uniform walls, so the same design): the
/// variables enter only the chain rule through the mesh sensitivities and the B-spline basis.
/// And it is what the adjoint does: one linearisation (4 N Jacobian rows for N panels, the
/// structural system's 6 n_nodes aerodynamic and beam solves) and, per function, two
/// transposed aerodynamic solves and one beam solve.
#[test]
fn gradient_work_does_not_grow_with_the_number_of_design_variables() {
    let work = |n_twist: usize, n_wall: usize| {
        let list = |v: &str, n: usize| vec![v; n].join(", ");
        let mut text = CASE
            .replace(
                "wall_thickness_m = [0.004, 0.003, 0.002]",
                &format!("wall_thickness_m = [{}]", list("0.003", n_wall)),
            )
            .replace(
                "twist_deg = [1.0, 0.5, 0.0, -1.0]",
                &format!("twist_deg = [{}]", list("0.0", n_twist)),
            )
            .replace("name = \"opt-fd\"", "name = \"opt-work\"");
        // Keep α, the twist and the walls as variables.
        for name in [
            "speed_m_s",
            "taper",
            "span_m",
            "sweep_deg",
            "dihedral_deg",
            "chord_scale",
        ] {
            let start = text
                .find(&format!("[[study.design_variable]]\nname = \"{name}\""))
                .unwrap();
            let end = start + text[start..].find("\n\n").unwrap() + 2;
            text.replace_range(start..end, "");
        }
        let mut p = problem_of(&Case::from_toml(&text, "opt-work.toml").unwrap()).unwrap();
        assert_eq!(p.variables().len(), 1 + n_twist + n_wall);
        p.warm_start = false;
        let x0 = p.baseline();
        let f = p.functions(&x0, true).unwrap();
        (f.work, f.coupling_iterations)
    };
    let (five, passes) = work(2, 2);
    let (many, _) = work(99, 100);
    assert_eq!(five, many);
    // 6 × 2 panels, 7 beam nodes; the sink-speed problem with L = W, KS failure and t − r
    // needs the adjoints of lift, induced and viscous drag, mass and failure.
    let (n_panels, n_dof, n_functions) = (12, 42, 5);
    assert_eq!(five.jacobian_rows, 4 * n_panels);
    assert_eq!(five.reverse_sweeps, 0);
    assert_eq!(five.iterations, passes);
    // Primal: one LU of A per pass and K once; linearisation: A, K, structural system.
    assert_eq!(five.factorisations, passes + 1 + 3);
    assert_eq!(five.aero_solves, passes + n_dof + 2 * n_functions);
    assert_eq!(five.structural_solves, passes + n_dof + n_functions);
}

/// A trial design the model cannot represent — here a wall thicker than the tube's outer
/// radius once the taper has shrunk the tip chord, with each variable within its own bounds —
/// stops the driver with the reason recorded (`stopped`, which the study reports as a
/// not-converged outcome with the design), instead of ending the run as a bad-input error.
#[test]
fn a_design_outside_the_model_stops_the_driver_with_its_reason() {
    let case = Case::from_toml(CASE, "opt-fd.toml").unwrap();
    let mut p = problem_of(&case).unwrap();
    let mut x = p.baseline();
    for (k, slot) in p.slots().iter().enumerate() {
        match slot.kind {
            flexaero::studies::optimisation::VariableKind::Taper => x[k] = 0.3,
            flexaero::studies::optimisation::VariableKind::WallThicknessM => x[k] = 0.02,
            _ => {}
        }
    }
    let e = p.functions(&x, true).unwrap_err().to_string();
    let stop = p.stopped.as_ref().expect("the design stops the driver");
    assert_eq!(stop.x, x);
    assert!(
        stop.reason.starts_with("the design is outside the model:")
            && stop.reason.contains("wall_thickness"),
        "{}",
        stop.reason
    );
    assert!(e.contains(&stop.reason), "{e}");
    // The next design inside the model evaluates normally.
    let base = p.baseline();
    assert!(p.functions(&base, false).is_ok());
}
