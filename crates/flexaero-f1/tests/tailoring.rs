//! The F1 rear-wing tailoring study: the car model against its closed forms, the optimiser's
//! feasibility screen and history, the optimum against the benchmark, the stacking recovery,
//! (the end-to-end CLI run of a small study is in crates/flexaero-cli/tests/tailoring_cli.rs,
//! where the binary is built with the tests).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use flexaero::case::StudyTable;
use flexaero::studies::sweep::set_case_value;
use flexaero::study::registry::parse_settings;
use flexaero::{Case, FlexaeroError};
use flexaero_core::constants::STANDARD_GRAVITY;
use flexaero_f1::car::{Car, WingPolar};
use flexaero_f1::problem::analyse;
use flexaero_f1::settings::{CarCase, TailoringSettings};
use flexaero_f1::{TailoringResult, TailoringStudy};
use flexaero_opt::read_history;
use flexaero_struct::laminate::{LaminationParameters, in_plane_constraints};

/// The tailoring settings of a case.
fn settings(case: &Case) -> TailoringSettings {
    parse_settings::<TailoringStudy>(case).unwrap()
}

/// The case with its tailoring settings changed by `edit`.
fn edit(case: &mut Case, edit: impl FnOnce(&mut TailoringSettings)) {
    let mut s = settings(case);
    edit(&mut s);
    let table = toml::Value::try_from(&s).unwrap();
    *case = case.with_study(StudyTable::new(
        "tailoring",
        table.as_table().unwrap().clone(),
    ));
}

/// The case and its study's settings checked as `flexaero check` does.
fn check(case: &Case) -> Result<(), FlexaeroError> {
    flexaero_f1::registry().check(case).map(|_| ())
}

/// The whole study of `case`, its history recorded in `history`.
fn run_tailoring(
    case: &Case,
    base_dir: &Path,
    history: &Path,
) -> Result<TailoringResult, FlexaeroError> {
    flexaero_f1::run_tailoring(case, &settings(case), base_dir, history)
}

fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .parent()
        .unwrap()
}

/// A car with constant coefficients and effectively no power limit.
fn plain_car(cd: f64, cl: f64, mu_r: f64) -> Car {
    Car::new(CarCase {
        body_drag_coefficient: cd,
        body_downforce_coefficient: cl,
        rolling_coefficient: mu_r,
        power_w: 1e8,
        ..CarCase::default()
    })
    .unwrap()
}

#[test]
fn acceleration_without_drag_or_rolling_is_uniform() {
    // D = 0, F_f = 0, F_a = F constant: V = (F/m) t, x = ½ (F/m) t². RK4 integrates a
    // polynomial of degree ≤ 4 exactly, so only round-off remains (1e-12 relative).
    let car = plain_car(0.0, 0.0, 0.0);
    let a = car.data.traction_force_n / car.data.mass_kg;
    let run = car.accelerate(None).unwrap();
    let t = car.data.acceleration_time_s;
    assert_eq!(run.steps, 1000);
    assert!((run.speed - a * t).abs() <= 1e-12 * a * t, "{}", run.speed);
    assert!(
        (run.distance - 0.5 * a * t * t).abs() <= 1e-12 * 0.5 * a * t * t,
        "{}",
        run.distance
    );
}

/// m dV/dt = F0 − k V² with F0 = F_t − μ_r m g and k = ½ρA(C_D + μ_r C_L):
/// V = V∞ tanh(t/τ), x = (m/k) ln cosh(t/τ), V∞ = √(F0/k), τ = m/√(k F0).
fn quadratic_drag_closed_form(car: &Car, t: f64) -> (f64, f64) {
    let d = &car.data;
    let f0 = d.traction_force_n - d.rolling_coefficient * d.mass_kg * STANDARD_GRAVITY;
    let k = 0.5
        * d.air_density_kg_m3
        * d.frontal_area_m2
        * (d.body_drag_coefficient + d.rolling_coefficient * d.body_downforce_coefficient);
    let (v_inf, tau) = ((f0 / k).sqrt(), d.mass_kg / (k * f0).sqrt());
    (
        v_inf * (t / tau).tanh(),
        d.mass_kg / k * (t / tau).cosh().ln(),
    )
}

#[test]
fn acceleration_with_quadratic_drag_matches_the_tanh_solution_with_fourth_order_convergence() {
    let car = plain_car(0.9, 2.5, 0.015);
    let t = car.data.acceleration_time_s;
    let (v, x) = quadratic_drag_closed_form(&car, t);
    // Δt = 0.01 s: the RK4 truncation error is O(Δt⁴) ≈ 1e-8 of the state; 1e-9 relative
    // holds with margin (measured ≈ 1e-12).
    let run = car.accelerate(None).unwrap();
    assert!((run.speed - v).abs() < 1e-9 * v, "{} vs {v}", run.speed);
    assert!(
        (run.distance - x).abs() < 1e-9 * x,
        "{} vs {x}",
        run.distance
    );
    // Order of accuracy from halving the step: error ratio 2⁴ = 16 for RK4; [14, 18] allows for
    // the higher-order terms at these coarse steps.
    let err = |dt: f64| (car.accelerate_with(None, t, dt).unwrap().distance - x).abs();
    let (e1, e2) = (err(0.25), err(0.125));
    let ratio = e1 / e2;
    assert!(
        (14.0..18.0).contains(&ratio),
        "error ratio {ratio} ({e1}, {e2})"
    );
}

#[test]
fn cornering_speed_matches_the_closed_form_and_balances_the_forces() {
    let car = plain_car(0.9, 2.5, 0.015);
    let d = &car.data;
    let g = STANDARD_GRAVITY;
    // R from 1.8 g at 30 m/s: 900/(1.8 · 9.80665) = 50.987 m.
    let r = car.turn_radius(30.0);
    assert!((r - 900.0 / (1.8 * g)).abs() < 1e-12 * r);
    let v = car.cornering_speed(None, r).unwrap();
    let closed = (1.0 / (d.tyre_friction * g * r)
        - d.air_density_kg_m3 * d.body_downforce_coefficient * d.frontal_area_m2
            / (2.0 * d.mass_kg * g))
        .powf(-0.5);
    assert!((v - closed).abs() < 1e-12 * closed, "{v} vs {closed}");
    // Without downforce V = √(μ g R).
    let no_aero = plain_car(0.9, 0.0, 0.015);
    let v0 = no_aero.cornering_speed(None, r).unwrap();
    assert!((v0 - (d.tyre_friction * g * r).sqrt()).abs() < 1e-12 * v0);
    // With a speed-dependent wing the fixed point satisfies m V²/R = μ(mg + ½ρV² C_L S) with
    // C_L S interpolated at that V (1e-10 relative: the iteration stops at 1e-12 in V).
    let wing = WingPolar {
        speeds: vec![30.0, 60.0, 100.0],
        downforce_coefficient: vec![1.6, 1.5, 1.3],
        drag_coefficient: vec![0.05, 0.048, 0.045],
        area: 0.2,
    };
    let vw = car.cornering_speed(Some(&wing), r).unwrap();
    let (cls, _) = car.force_areas(Some(&wing), vw);
    let lhs = d.mass_kg * vw * vw / r;
    let rhs = d.tyre_friction * (d.mass_kg * g + 0.5 * d.air_density_kg_m3 * vw * vw * cls);
    assert!((lhs - rhs).abs() < 1e-10 * lhs, "{lhs} vs {rhs}");
    assert!(vw > v, "more downforce, faster corner: {vw} vs {v}");
}

#[test]
fn wing_polar_interpolates_linearly_and_holds_its_end_values() {
    let wing = WingPolar {
        speeds: vec![30.0, 60.0],
        downforce_coefficient: vec![1.6, 1.4],
        drag_coefficient: vec![0.05, 0.04],
        area: 0.2,
    };
    let (cl, cd) = wing.at(45.0);
    assert!((cl - 1.5).abs() < 1e-15 && (cd - 0.045).abs() < 1e-15);
    assert_eq!(wing.at(0.0), (1.6, 0.05));
    assert_eq!(wing.at(100.0), (1.4, 0.04));
}

#[test]
fn a_car_that_cannot_start_is_an_error_naming_the_traction_force() {
    let car = Car::new(CarCase {
        traction_force_n: 100.0,
        ..CarCase::default()
    })
    .unwrap();
    let e = car.accelerate(None).unwrap_err().to_string();
    assert!(e.contains("traction_force_n"), "{e}");
    let bad = Car::new(CarCase {
        mass_kg: -1.0,
        ..CarCase::default()
    })
    .unwrap_err()
    .to_string();
    assert!(bad.contains("car.mass_kg"), "{bad}");
}

/// The shipped case, made small: a coarse mesh, two plies, four sweep speeds and a 14-
/// evaluation optimisation (6 initial samples).
fn small_case() -> Case {
    let mut case = Case::from_file(&repo_root().join("cases/f1-rear-wing.toml")).unwrap();
    for (key, value) in [
        ("surface[0].n_span_nodes", toml::Value::Integer(9)),
        ("surface[0].n_chord_nodes", toml::Value::Integer(4)),
    ] {
        case = set_case_value(&case, key, &value).unwrap();
    }
    assert_eq!(
        case.study.kind, "tailoring",
        "the shipped case is a tailoring study"
    );
    edit(&mut case, |t| {
        t.ply_counts = vec![2];
        t.speeds_m_s = vec![30.0, 60.0, 90.0, 100.0];
        t.max_evaluations = 14;
        t.n_initial = 6;
    });
    case.case.name = "f1-small".into();
    check(&case).unwrap();
    case
}

fn small_study() -> &'static (TailoringResult, PathBuf) {
    static STUDY: OnceLock<(TailoringResult, PathBuf)> = OnceLock::new();
    STUDY.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("flexaero-tailoring-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let history = dir.join("history.sqlite");
        let result = run_tailoring(&small_case(), &repo_root().join("cases"), &history).unwrap();
        (result, history)
    })
}

#[test]
fn the_optimiser_never_evaluates_an_infeasible_laminate_and_records_every_evaluation() {
    let (result, history) = small_study();
    let h = read_history(history).unwrap();
    // One history row per aeroelastic evaluation (exact work counter).
    assert_eq!(h.entries.len(), result.evaluations);
    assert_eq!(result.evaluations, result.plies[0].optimum.evaluations);
    assert!(result.evaluations <= 14 && result.evaluations >= 6);
    assert_eq!(h.variable_names, ["V1", "V2", "V3", "V4"]);
    assert_eq!(
        h.constraint_names,
        [
            "cornering_downforce_ratio",
            "coupled_solutions_not_converged"
        ]
    );
    // Every recorded design satisfies the closed-form feasibility region to round-off (the
    // screen's tolerance, 1e-12).
    for e in &h.entries {
        let v: [f64; 4] = e.record.x.as_slice().try_into().unwrap();
        let worst = in_plane_constraints(&v)
            .iter()
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        assert!(
            worst <= 1e-12,
            "evaluated infeasible V {v:?}: max g = {worst}"
        );
    }
}

#[test]
fn the_optimised_wing_has_less_induced_drag_with_the_cornering_downforce_kept() {
    let (result, _) = small_study();
    let p = &result.plies[0];
    let s = &result.settings;
    let case = flexaero_f1::problem::with_ply_count(&small_case(), 2).unwrap();
    let base = repo_root().join("cases");
    let bench_v = p.sweeps[0].lamination_parameters;
    let opt_v = p.optimum.lamination_parameters;
    let bench_92 = analyse(&case, &base, &bench_v, s.design_speed_m_s).unwrap();
    let opt_92 = analyse(&case, &base, &opt_v, s.design_speed_m_s).unwrap();
    let bench_30 = analyse(&case, &base, &bench_v, s.cornering_speed_m_s).unwrap();
    let opt_30 = analyse(&case, &base, &opt_v, s.cornering_speed_m_s).unwrap();
    assert!(
        opt_92.converged && bench_92.converged && opt_30.converged,
        "{} / {} / {}",
        opt_92.status,
        bench_92.status,
        opt_30.status
    );
    assert!(
        opt_92.cdi < bench_92.cdi,
        "CDi at 92 m/s: optimum {} vs benchmark {}",
        opt_92.cdi,
        bench_92.cdi
    );
    // The band is two-sided, |D/D_b − 1| ≤ 1 %, plus the driver's constraint tolerance
    // (1e-4 in band units = 1e-6 of the ratio).
    let ratio = (-opt_30.lift) / (-bench_30.lift);
    assert!(
        (ratio - 1.0).abs() <= s.downforce_band * (1.0 + 1e-4),
        "ratio {ratio}"
    );
    assert!(p.optimum.feasible);
    // The optimum holds a converged, stable equilibrium up to the study's top speed (a
    // constraint of the problem, not only of the stacking selection).
    let top = s.top_speed_m_s();
    assert_eq!(top, 100.0);
    assert!(analyse(&case, &base, &opt_v, top).unwrap().converged);
    let sweep_top = p.sweeps[1].points.last().unwrap();
    assert!(sweep_top.speed_m_s == top && sweep_top.converged);
    // Re-analysis is deterministic: the recorded optimum is the analysis above (1e-12).
    assert!((p.optimum.cdi_design - opt_92.cdi).abs() <= 1e-12 * opt_92.cdi);
}

#[test]
fn the_recovered_stacking_has_the_reported_lamination_parameters_and_misfit() {
    let (result, _) = small_study();
    let p = &result.plies[0];
    let angles: Vec<f64> = p
        .stacking
        .angles_deg
        .iter()
        .map(|a| a.to_radians())
        .collect();
    assert_eq!(angles.len(), 2);
    let v = LaminationParameters::from_angles(&angles).unwrap().in_plane;
    let target = p.optimum.lamination_parameters;
    let misfit: f64 = (0..4).map(|j| (v[j] - target[j]).powi(2)).sum();
    for (a, b) in v.iter().zip(&p.stacking.lamination_parameters) {
        assert!((a - b).abs() < 1e-12);
    }
    assert!(
        (misfit - p.stacking.misfit).abs() < 1e-12,
        "{misfit} vs {}",
        p.stacking.misfit
    );
    // Exhaustive check over every pair of allowed angles: no realisable laminate is closer.
    let allowed = &result.settings.allowed_angles_deg;
    for a in allowed {
        for b in allowed {
            let w = LaminationParameters::from_angles(&[a.to_radians(), b.to_radians()])
                .unwrap()
                .in_plane;
            let m: f64 = (0..4).map(|j| (w[j] - target[j]).powi(2)).sum();
            assert!(m >= p.stacking.misfit - 1e-12, "[{a}/{b}] misfit {m}");
        }
    }
    // The realised wing is the one re-analysed in the sweep.
    assert_eq!(p.sweeps[2].wing, "realised");
    assert_eq!(
        p.sweeps[2].lamination_parameters,
        p.stacking.lamination_parameters
    );
    // The selected laminate is one of the candidates: its V follows from its angles (1e-12),
    // its misfit is at least the closest one's, and it is the sweep's fourth wing.
    let sel = &p.selected_stacking;
    let sel_angles: Vec<f64> = sel.angles_deg.iter().map(|a| a.to_radians()).collect();
    let w = LaminationParameters::from_angles(&sel_angles)
        .unwrap()
        .in_plane;
    let m: f64 = (0..4).map(|j| (w[j] - target[j]).powi(2)).sum();
    for (a, b) in w.iter().zip(&sel.lamination_parameters) {
        assert!((a - b).abs() < 1e-12);
    }
    assert!((m - sel.misfit).abs() < 1e-12 && sel.misfit >= p.stacking.misfit - 1e-12);
    assert_eq!(sel.leaves_visited, result.settings.stacking_candidates);
    assert_eq!(p.sweeps[3].wing, "selected");
    assert_eq!(p.sweeps[3].lamination_parameters, sel.lamination_parameters);
    // Both are analysed as laminates: the stacking's own plies judge first-ply failure. Same
    // stiffness as their lamination parameters (CL to 1e-12 at the top speed), index at most
    // the omni envelope's that the continuous designs use.
    assert_eq!(
        p.sweeps[2].stacking_deg.as_deref(),
        Some(&p.stacking.angles_deg[..])
    );
    assert_eq!(
        p.sweeps[3].stacking_deg.as_deref(),
        Some(&sel.angles_deg[..])
    );
    assert!(p.sweeps[..2].iter().all(|s| s.stacking_deg.is_none()));
    // The local search started from the best of the closest stackings and kept a laminate at
    // least as good at the design speed (both meet the band here), within its budget.
    let r = &p.refinement;
    assert!(r.evaluations <= result.settings.stacking_refinement_evaluations);
    assert_eq!(r.start_angles_deg.len(), 2);
    let start = flexaero_f1::problem::analyse_skin(
        &small_case(),
        &repo_root().join("cases"),
        &flexaero_f1::problem::SkinDesign::Stacking(r.start_angles_deg.clone()),
        result.settings.design_speed_m_s,
    )
    .unwrap();
    let design_point = p.sweeps[3]
        .points
        .iter()
        .find(|q| (q.speed_m_s - result.settings.design_speed_m_s).abs() < 1e-9)
        .unwrap();
    assert!(design_point.cdi <= start.cdi * (1.0 + 1e-12));
    assert_eq!(r.steps == 0, r.start_angles_deg == sel.angles_deg);
    let top = p.sweeps[3].points.last().unwrap();
    let omni = analyse(
        &small_case(),
        &repo_root().join("cases"),
        &sel.lamination_parameters,
        top.speed_m_s,
    )
    .unwrap();
    assert!(((top.cl - omni.cl) / omni.cl).abs() < 1e-12);
    assert!(
        top.failure_index <= (1.0 + omni.max_failure) * (1.0 + 1e-12),
        "{} vs omni {}",
        top.failure_index,
        1.0 + omni.max_failure
    );
}

/// The tailoring problem offers no derivatives (no composite-box adjoint): a gradient request is
/// an error that says so, and an infeasible laminate is refused before any analysis.
#[test]
fn gradient_requests_and_infeasible_laminates_are_errors() {
    use flexaero_f1::problem::{TailoringProblem, TailoringSpeeds};
    use flexaero_opt::{Evaluation, Problem};
    let case = small_case();
    let mut p = TailoringProblem::new(
        case,
        &repo_root().join("cases"),
        TailoringSpeeds {
            design_m_s: 92.0,
            cornering_m_s: 30.0,
            top_m_s: 100.0,
        },
        1000.0,
        0.1,
        0.01,
        Default::default(),
    )
    .unwrap();
    let mut out = Evaluation::new(4, p.constraints().len());
    let e = p
        .evaluate(&[0.0, 0.0, 1.0, 0.0], true, &mut out)
        .unwrap_err();
    assert!(e.to_string().contains("no derivatives"), "{e}");
    let e = p
        .evaluate(&[1.0, 0.0, -1.0, 0.0], false, &mut out)
        .unwrap_err();
    assert!(e.to_string().contains("lamination"), "{e}");
}

/// The optional strength constraint: the first-ply failure index at the design speed (omni
/// Tsai–Wu envelope) held below 1.15 × the benchmark's, a limit the unconstrained optimum
/// (the washing-out skins twist and strain more) exceeds. The history names the constraint,
/// every recorded index is the re-analysed one, and the constrained optimum meets the limit.
#[test]
fn the_strength_constraint_holds_the_first_ply_failure_index() {
    let mut case = small_case();
    let base = repo_root().join("cases");
    let two_ply = flexaero_f1::problem::with_ply_count(&case, 2).unwrap();
    let bench_v = [0.0, 0.0, 1.0, 0.0];
    let bench = analyse(&two_ply, &base, &bench_v, 92.0).unwrap();
    let bench_index = 1.0 + bench.max_failure;
    assert!(bench_index.is_finite() && bench_index > 0.0);
    let limit = 1.15 * bench_index;
    let (free, _) = small_study();
    let free_v = free.plies[0].optimum.lamination_parameters;
    let free_index = 1.0 + analyse(&two_ply, &base, &free_v, 92.0).unwrap().max_failure;
    assert!(
        free_index > limit,
        "unconstrained optimum index {free_index} vs limit {limit}"
    );
    edit(&mut case, |t| t.max_failure_index = Some(limit));
    check(&case).unwrap();
    let dir = std::env::temp_dir().join(format!("flexaero-strength-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let history = dir.join("history.sqlite");
    let result = run_tailoring(&case, &base, &history).unwrap();
    let h = read_history(&history).unwrap();
    assert_eq!(h.constraint_names[2], "failure_index_design_speed");
    // The recorded index of a design is that of its design-speed analysis (1e-12).
    let e = &h.entries[0];
    let v: [f64; 4] = e.record.x.as_slice().try_into().unwrap();
    let again = 1.0 + analyse(&two_ply, &base, &v, 92.0).unwrap().max_failure;
    assert!((e.record.constraints[2] - again).abs() <= 1e-12 * again);
    let p = &result.plies[0];
    assert!(p.optimum.feasible, "{}", p.optimum.status);
    let opt = analyse(&two_ply, &base, &p.optimum.lamination_parameters, 92.0).unwrap();
    assert!(
        1.0 + opt.max_failure <= limit * (1.0 + 1e-4),
        "{} vs {limit}",
        1.0 + opt.max_failure
    );
    // The sweeps report the index at every speed; it grows with speed (the load).
    let sweep = &p.sweeps[0].points;
    assert!(
        sweep
            .windows(2)
            .all(|w| w[1].failure_index > w[0].failure_index)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_strength_limit_names_the_key_and_range() {
    let mut case = small_case();
    edit(&mut case, |t| t.max_failure_index = Some(-1.0));
    let e = check(&case).unwrap_err().to_string();
    assert!(
        e.contains("max_failure_index") && e.contains("-1") && e.contains("(0, 100]"),
        "{e}"
    );
}

#[test]
fn the_deflection_constraint_holds_the_tip_deflection_at_the_design_speed() {
    // Limit: 1.3 × the benchmark's tip deflection at 92 m/s; the unconstrained optimum
    // deflects more (it buys its wash-out with bending flexibility), so the constraint is
    // active, and the constrained optimum and the selected stacking meet it.
    let mut case = small_case();
    let base = repo_root().join("cases");
    let two_ply = flexaero_f1::problem::with_ply_count(&case, 2).unwrap();
    let bench = analyse(&two_ply, &base, &[0.0, 0.0, 1.0, 0.0], 92.0).unwrap();
    let limit = 1.3 * bench.tip_deflection.abs();
    let (free, _) = small_study();
    let free_v = free.plies[0].optimum.lamination_parameters;
    let free_tip = analyse(&two_ply, &base, &free_v, 92.0)
        .unwrap()
        .tip_deflection;
    assert!(free_tip.abs() > limit, "{free_tip} vs limit {limit}");
    edit(&mut case, |t| t.max_tip_deflection_m = Some(limit));
    check(&case).unwrap();
    let dir = std::env::temp_dir().join(format!("flexaero-stiffness-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let history = dir.join("history.sqlite");
    let result = run_tailoring(&case, &base, &history).unwrap();
    let h = read_history(&history).unwrap();
    assert_eq!(h.constraint_names[2], "tip_deflection_design_speed_m");
    // The recorded value is the design-speed analysis' |w_tip| (1e-12).
    let e = &h.entries[0];
    let v: [f64; 4] = e.record.x.as_slice().try_into().unwrap();
    let again = analyse(&two_ply, &base, &v, 92.0)
        .unwrap()
        .tip_deflection
        .abs();
    assert!((e.record.constraints[2] - again).abs() <= 1e-12 * again);
    let p = &result.plies[0];
    assert!(p.optimum.feasible, "{}", p.optimum.status);
    let opt = analyse(&two_ply, &base, &p.optimum.lamination_parameters, 92.0).unwrap();
    assert!(
        opt.tip_deflection.abs() <= limit * (1.0 + 1e-4),
        "{} vs {limit}",
        opt.tip_deflection
    );
    // The optimum still beats the benchmark's drag. (Not asserted: that it is above the free
    // optimum's. True of the exact optima, but these are 14-evaluation surrogate searches
    // with no optimality guarantee: with the sparse beam solver's last-bit differences the
    // constrained search found CDi 0.07183 and the free one stopped at 0.07285.)
    assert!(p.optimum.cdi_design < bench.cdi);
    // The selected stacking meets the limit too (its 92 m/s sweep point).
    let selected = &p.sweeps[3];
    let at_92 = selected
        .points
        .iter()
        .find(|q| (q.speed_m_s - 92.0).abs() < 1e-9)
        .unwrap();
    assert!(at_92.tip_deflection_m.abs() <= limit * (1.0 + 1e-4));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_deflection_limit_names_the_key_and_range() {
    let mut case = small_case();
    edit(&mut case, |t| t.max_tip_deflection_m = Some(0.0));
    let e = check(&case).unwrap_err().to_string();
    assert!(
        e.contains("max_tip_deflection_m") && e.contains("(0, 10] m"),
        "{e}"
    );
}

#[test]
fn a_case_whose_skin_is_a_stacking_can_be_tailored() {
    // The benchmark of a case that gives its skin as plies is that stacking's V; every ply
    // count and every analysed design replaces the skin (parameters or another stacking)
    // instead of conflicting with it.
    use flexaero::case::SkinLaminate;
    use flexaero_f1::problem::{SkinDesign, skin_case, skin_of};
    let mut case = small_case();
    if let Some(flexaero::case::Spar::CompositeBox(b)) =
        case.surface[0].structure.as_mut().map(|st| &mut st.spar)
    {
        b.skin = SkinLaminate::from_stacking(&[0.0, 90.0], 0.075e-3);
    }
    check(&case).unwrap();
    let three = flexaero_f1::problem::with_ply_count(&case, 3).unwrap();
    let skin = skin_of(&three).unwrap();
    assert_eq!((skin.n_plies, skin.stacking_deg.as_ref()), (3, None));
    let v = skin.lamination_parameters.unwrap();
    for (a, b) in v.iter().zip([0.0, 0.0, 1.0, 0.0]) {
        assert!((a - b).abs() < 1e-15, "{v:?}");
    }
    let by_v = skin_case(&case, &SkinDesign::Parameters([0.0, 0.5, 0.0, 0.0]), 60.0).unwrap();
    let skin = skin_of(&by_v).unwrap();
    assert_eq!(skin.lamination_parameters, Some([0.0, 0.5, 0.0, 0.0]));
    assert!(skin.stacking_deg.is_none() && by_v.flight.speed_m_s == 60.0);
    let by_plies = skin_case(&three, &SkinDesign::Stacking(vec![30.0, 30.0]), 60.0).unwrap();
    let skin = skin_of(&by_plies).unwrap();
    assert_eq!((skin.n_plies, skin.lamination_parameters), (2, None));
    // A bad speed is still refused with its key.
    let e = skin_case(&case, &SkinDesign::Parameters([0.0, 0.0, 1.0, 0.0]), -1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("flight.speed_m_s"), "{e}");
}
