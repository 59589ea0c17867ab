//! report.html and the results folder it is re-created from: the elliptic reference carries the
//! computed lift, the report is rebuilt byte for byte from the folder alone, and it is
//! self-contained.

mod common;

use std::path::{Path, PathBuf};

use flexaero::Case;
use flexaero::studies::static_study::report::quarter_chord_line;
use flexaero::studies::static_study::{StaticOutput, StaticRecord};
use flexaero::study::DiskFolder;
use flexaero_aero::lifting_line::EllipticLoading as EllipticReference;

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("report-{name}"))
}

fn default_results(name: &str) -> (PathBuf, StaticOutput) {
    let case = Case::default_case();
    let output = common::analyse(&case, Path::new("."));
    let dir = scratch(name).join("sailplane");
    common::write_static(&dir, &case, &output);
    (dir, output)
}

fn read(dir: &Path) -> StaticRecord {
    StaticRecord::read(&DiskFolder::new(dir)).unwrap()
}

#[test]
fn elliptic_reference_integrates_to_the_lift_of_the_strips() {
    // Closed form: ∫₀ᴮ l₀√(1 − (t/B)²) dt = π l₀ B / 4. A midpoint rule with 2·10⁵ cells
    // converges as h^1.5 at the √ end point: relative error < 1e-6 here.
    for symmetric in [true, false] {
        let ell = EllipticReference::with_lift(1234.5, 7.3, symmetric);
        let n = 200_000;
        let h = ell.length / n as f64;
        let integral: f64 = (0..n)
            .map(|k| ell.lift_per_span((k as f64 + 0.5) * h) * h)
            .sum();
        assert!(
            (integral / 1234.5 - 1.0).abs() < 1e-6,
            "{integral} (symmetric {symmetric})"
        );
        assert!((ell.total_lift() / 1234.5 - 1.0).abs() < 1e-14);
    }

    let (dir, output) = default_results("elliptic");
    let result = &output.result;
    let record = read(&dir);
    let (half_lift, ell) = record.elliptic_reference(0).unwrap();
    // The reference of the report carries the strips' lift Σ l'_j w_j exactly (1e-12: rounding).
    assert!((ell.total_lift() / half_lift - 1.0).abs() < 1e-12);
    // Σ l'_j w_j over the half wing, doubled, is the vehicle's lift: the strip widths
    // recomputed from geometry.json are those of the vortex lattice (1e-9: the CSV's 11
    // significant digits).
    assert!(
        (2.0 * half_lift / result.summary.lift - 1.0).abs() < 1e-9,
        "{} vs {}",
        2.0 * half_lift,
        result.summary.lift
    );
    // The strip line of the sailplane is its 7.5 m semi-span (rectangular, unswept, no
    // dihedral), shortened by the bending only to second order: w_tip/s = 0.19/7.5 gives
    // (1 − cos) < 1e-3.
    let (_, widths) = quarter_chord_line(&record.geometry.surfaces[0]);
    let length: f64 = widths.iter().sum();
    assert!((length / 7.5 - 1.0).abs() < 1e-3, "{length}");
}

#[test]
fn report_is_recreated_byte_for_byte_from_the_results_folder() {
    let (dir, _) = default_results("recreate");
    let written = std::fs::read_to_string(dir.join("report.html")).unwrap();
    std::fs::remove_file(dir.join("report.html")).unwrap();
    // Only summary.json, spanwise.csv and geometry.json are read.
    for f in ["aero.vtu", "structure.vtu"] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    let path = flexaero::registry().report(&dir).unwrap();
    assert_eq!(std::fs::read_to_string(path).unwrap(), written);
}

#[test]
fn report_is_self_contained_with_every_plot() {
    let (dir, _) = default_results("contained");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // No scripts, links, images, fonts or style sheets from anywhere.
    for forbidden in [
        "<script",
        "<link",
        "<img",
        "src=",
        "href=",
        "url(",
        "@import",
        "@font-face",
    ] {
        assert!(!html.contains(forbidden), "report contains {forbidden}");
    }
    // The only URL is the SVG namespace.
    let urls = html.matches("http").count();
    let namespaces = html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count();
    assert_eq!(urls, namespaces);
    // 2 lift + 2 deflection/twist + 2 stress/failure + 1 geometry + 1 residual plots.
    assert_eq!(html.matches("<svg").count(), 8);
    assert_eq!(namespaces, 8);
    for title in [
        "Case summary",
        "Spanwise lift",
        "Deflection and twist",
        "Stress and failure",
        "Undeformed and deformed geometry",
        "Coupling convergence",
    ] {
        assert!(
            html.contains(&format!("<h2>{title}</h2>")),
            "no section {title}"
        );
    }
}

#[test]
fn geometry_record_round_trips_the_meshes_and_beams_exactly() {
    let (dir, output) = default_results("geometry");
    let (vehicle, result) = (&output.vehicle, &output.result);
    let record = read(&dir);
    let g = &record.geometry;
    assert_eq!(g.surfaces.len(), 1);
    assert_eq!(g.beams.len(), 1);
    // serde_json writes shortest round-trip floats: equality is exact.
    for (v, r) in vehicle.lattice.meshes[0]
        .vertices
        .iter()
        .zip(&g.surfaces[0].undeformed)
    {
        assert_eq!([v.x, v.y, v.z], *r);
    }
    for (v, r) in result.solution.vlm().unwrap().meshes[0]
        .vertices
        .iter()
        .zip(&g.surfaces[0].deformed)
    {
        assert_eq!([v.x, v.y, v.z], *r);
    }
    let u = &result.solution.displacements()[0];
    let tip = u.translation.len() - 1;
    assert_eq!(
        g.beams[0].translation[tip][2],
        result.summary.tip_deflection
    );
}

#[test]
fn a_missing_results_file_is_an_error_naming_it() {
    let (dir, _) = default_results("missing");
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    let err = flexaero::registry().report(&dir).unwrap_err().to_string();
    assert!(err.contains("summary.json"), "{err}");
    // A folder that no study wrote says so.
    let empty = scratch("empty");
    let err = flexaero::registry().report(&empty).unwrap_err().to_string();
    assert!(err.contains("study.json"), "{err}");
}

/// A panel-method run adds `surface_cp.csv` and a surface-pressure plot; the report is rebuilt
/// byte for byte from the folder, and the sphere's pressures span the exact range of
/// C_p = 1 − (9/4) sin²θ, [−1.25, 1], to the panel method's resolution (1 % RMS in its tests).
#[test]
fn a_panel_run_reports_its_surface_pressures() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases");
    let case = Case::from_file(&root.join("sphere.toml")).unwrap();
    let output = common::analyse(&case, &root);
    let result = &output.result;
    let dir = scratch("panel").join("sphere");
    common::write_static(&dir, &case, &output);
    let written = std::fs::read_to_string(dir.join("report.html")).unwrap();
    std::fs::remove_file(dir.join("report.html")).unwrap();
    let rebuilt = std::fs::read_to_string(flexaero::registry().report(&dir).unwrap()).unwrap();
    assert_eq!(written, rebuilt);
    assert!(written.contains("Surface pressure"));
    assert!(!written.contains("Spanwise lift"), "a sphere has no strips");
    let record = read(&dir);
    let n_panels = result.solution.panel().unwrap().aero.surfaces[0].cp.len();
    assert_eq!(record.surface_cp.len(), n_panels);
    let cp_max = record
        .surface_cp
        .iter()
        .map(|p| p.cp)
        .fold(f64::MIN, f64::max);
    let cp_min = record
        .surface_cp
        .iter()
        .map(|p| p.cp)
        .fold(f64::MAX, f64::min);
    assert!((cp_max - 1.0).abs() < 0.02, "stagnation Cp {cp_max}");
    assert!((cp_min + 1.25).abs() < 0.02, "equator Cp {cp_min}");
}
