//! The panel method through the case file and the library (`aero.kind = "panel"`): the shipped
//! sphere and Gertler-hull cases, the coupled panel wing against the vortex lattice on the same
//! planform, the results files, and the validation of the `[aero.panel]` keys.

mod common;

use std::path::Path;

use common::{Model, run_static};
use flexaero::analysis::CoupledSolution;
use flexaero::{Case, FlexaeroError, Vehicle};

fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .parent()
        .unwrap()
}

fn shipped(name: &str) -> Case {
    Case::from_file(&repo_root().join("cases").join(name)).unwrap()
}

fn build(case: &Case) -> Model {
    common::build(case, &repo_root().join("cases"))
}

#[test]
fn sphere_case_surface_pressure_matches_potential_flow_and_has_no_net_force() {
    let case = shipped("sphere.toml");
    let r = run_static(&build(&case)).unwrap();
    let CoupledSolution::Panel(p) = &r.solution else {
        panic!("the sphere case runs the panel method");
    };
    let s = &p.aero.surfaces[0];
    assert_eq!(s.cp.len(), 1600);
    // Exact: C_p = 1 − (9/4) sin²θ, θ from the flow axis through the centre (0, 0, 0)
    // (Katz & Plotkin, Low-Speed Aerodynamics, 2nd ed., 2001, §3.13, eq. 3.103).
    let mut sum2 = 0.0;
    for (c, cp) in s.centroid.iter().zip(&s.cp) {
        let sin2 = 1.0 - (c.x / c.norm()).powi(2);
        sum2 += (cp - (1.0 - 2.25 * sin2)).powi(2);
    }
    let rms = (sum2 / s.cp.len() as f64).sqrt();
    // Issue 5: within 1 % at a few thousand panels (the standalone test measures 1.5e-3 RMS
    // at 3 200 full-body panels; this half model has the same density).
    assert!(rms < 0.01, "RMS C_p error {rms}");
    // d'Alembert: zero net force on a closed body in potential flow; round-off of the
    // symmetric pressure integration.
    let cf = r.summary.cf_net.unwrap();
    assert!(cf < 1e-8, "net force coefficient {cf}");
    assert!(r.summary.cl.abs() < 1e-8 && r.summary.cdi_trefftz == 0.0);
    assert_eq!(r.summary.n_panels, Some(1600));
    // Reference values of a body-only case: frontal area πR², length 2R.
    assert!((r.summary.reference_area - std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn gertler_hull_case_gives_finite_forces_and_half_equals_full_model() {
    let case = shipped("gertler-hull.toml");
    let half = run_static(&build(&case)).unwrap();
    let mut full_case = case.clone();
    full_case.body[0].symmetric = false;
    let full = run_static(&build(&full_case)).unwrap();
    let (h, f) = (&half.summary, &full.summary);
    for v in [h.cl, h.cm, h.cdi_near_field, h.cf_net.unwrap()] {
        assert!(v.is_finite());
    }
    // A body at incidence has a (Munk) pitching moment but, closed and without a wake, no net
    // force in potential flow.
    assert!(h.cm.abs() > 1e-4, "CM {}", h.cm);
    assert!(h.cf_net.unwrap() < 1e-3, "CF {}", h.cf_net.unwrap());
    assert_eq!(f.n_panels, Some(2 * h.n_panels.unwrap()));
    // The symmetry plane is the full model to round-off (the panel tests find 1e-10; the
    // full mesh is the bit-for-bit mirror of the half mesh).
    for (a, b) in [
        (h.cl, f.cl),
        (h.cm, f.cm),
        (h.cdi_near_field, f.cdi_near_field),
    ] {
        assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()) + 1e-10, "{a} vs {b}");
    }
}

#[test]
fn coupled_panel_wing_converges_and_matches_the_vortex_lattice_to_the_thickness_effect() {
    let panel_case = shipped("panel-wing.toml");
    let mut vlm_case = panel_case.clone();
    vlm_case.aero.kind = flexaero::case::AeroKind::Vlm;
    let mut rigid_panel = panel_case.clone();
    rigid_panel.surface[0].structure = None;
    let mut rigid_vlm = vlm_case.clone();
    rigid_vlm.surface[0].structure = None;
    let run = |c: &Case| run_static(&build(c)).unwrap().summary;
    let (p, v, rp, rv) = (
        run(&panel_case),
        run(&vlm_case),
        run(&rigid_panel),
        run(&rigid_vlm),
    );
    assert!(p.converged && v.converged, "{} / {}", p.status, v.status);
    // The thickness effect of the rigid wing: a 12 % section lifts about 7 % more than its
    // camber surface (the panel tests: 1.069 at AR 10, thin-airfoil estimate 1 + 0.77 t/c).
    let thickness = rp.cl / rv.cl;
    assert!(
        (1.04..1.10).contains(&thickness),
        "rigid CL ratio {thickness}"
    );
    // Flexible: the same ratio of lift, and the deflection follows the lift; the spar twists
    // little (0.2°), so the coupled ratios stay within 1 % of the rigid one.
    let cl_ratio = p.cl / v.cl;
    let deflection_ratio = p.tip_deflection / v.tip_deflection;
    assert!(
        (cl_ratio / thickness - 1.0).abs() < 0.01,
        "{cl_ratio} vs {thickness}"
    );
    assert!(
        (deflection_ratio / thickness - 1.0).abs() < 0.01,
        "{deflection_ratio} vs {thickness}"
    );
    assert!(p.tip_deflection > 0.1, "{}", p.tip_deflection);
}

#[test]
fn every_coupling_method_reaches_the_same_panel_wing_equilibrium() {
    let mut case = shipped("panel-wing.toml");
    case.surface[0].n_span_nodes = 11;
    case.surface[0].n_chord_nodes = 9;
    let mut tips = Vec::new();
    for method in [
        flexaero::case::CouplingMethodKind::GaussSeidelAitken,
        flexaero::case::CouplingMethodKind::NewtonKrylov,
        flexaero::case::CouplingMethodKind::SerialStaggered,
    ] {
        case.coupling.method = method;
        let s = run_static(&build(&case)).unwrap().summary;
        assert!(s.converged, "{method:?}: {}", s.status);
        tips.push(s.tip_deflection);
    }
    // Same fixed point; the tolerance 1e-8 on the relative residual bounds the difference.
    for t in &tips[1..] {
        assert!((t - tips[0]).abs() < 1e-6 * tips[0], "{tips:?}");
    }
}

#[test]
fn panel_results_folder_has_surface_cp_with_cell_arrays() {
    let case = shipped("sphere.toml");
    let output = common::analyse(&case, &repo_root().join("cases"));
    let files = common::static_files(&case, &output);
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    assert!(names.contains(&"surface_cp.vtu") && !names.contains(&"aero.vtu"));
    let vtu = common::file_text(&files, "surface_cp.vtu");
    for array in ["\"Cp\"", "\"mu\"", "\"sigma\"", "\"normal\"", "\"area\""] {
        assert!(vtu.contains(array), "{array} missing");
    }
    assert!(vtu.contains("NumberOfCells=\"1600\""));
    // Nose and tail rings are triangles (VTK type 5), the rest quads (9): 2 × 40 triangles.
    let types = vtu.split("Name=\"types\"").nth(1).unwrap();
    let types = &types[..types.find("</DataArray>").unwrap()];
    let n_tri = types.split_whitespace().filter(|t| *t == "5").count();
    assert_eq!(n_tri, 80);
    // The summary keys of the vortex lattice, plus the pressure drag reported separately.
    let summary = common::file_text(&files, "summary.json");
    for key in [
        "\"CL\"",
        "\"CDi\"",
        "\"CM\"",
        "\"CD_pressure\"",
        "\"CF_net\"",
    ] {
        assert!(summary.contains(key), "{key} missing");
    }
    // The report renders from the same folder (plots inline as SVG).
    let html = common::file_text(&files, "report.html");
    assert!(html.contains("<svg") || html.contains("<img"));
}

#[test]
fn an_unknown_or_out_of_range_panel_key_gives_one_clear_error() {
    let base = std::fs::read_to_string(repo_root().join("cases/sphere.toml")).unwrap();
    let unknown = base.replace(
        "viscous = false",
        "viscous = false\n[aero.panel]\nwake_length_m = 3.0",
    );
    match Case::from_toml(&unknown, "sphere.toml") {
        Err(FlexaeroError::Parse { message, .. }) => {
            assert!(message.contains("wake_length_m"), "{message}")
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let bad = base.replace(
        "viscous = false",
        "viscous = false\n[aero.panel]\nfar_field_diameters = 1.0",
    );
    let case = Case::from_toml(&bad, "sphere.toml").unwrap();
    let err = Vehicle::build(&case, Path::new(".")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "aero.panel.far_field_diameters = 1 is out of range: valid [2, 100] panel diameters"
    );
    let vlm_body = base.replace("kind = \"panel\"", "kind = \"vlm\"");
    let err = Case::from_toml(&vlm_body, "x")
        .unwrap()
        .validate()
        .unwrap_err();
    assert!(err.to_string().starts_with("surface:"), "{err}");
    let missing = base.replace("radius_m = 1.0\n", "");
    let err = Case::from_toml(&missing, "x").unwrap_err().to_string();
    assert!(
        err.contains("radius_m is required for kind = \"sphere\"") && err.contains("line"),
        "{err}"
    );
}
