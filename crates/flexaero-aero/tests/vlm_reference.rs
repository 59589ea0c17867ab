//! Vortex-lattice results against closed forms and published lifting-surface values.

mod common;

use common::*;
use flexaero_aero::samples::{Spacing, WingSpec};
use std::f64::consts::PI;

/// Elliptic planform, AR 8, planar, untwisted, cosine spacing, 80 spanwise × 4 chordwise on
/// the half span: Trefftz CDi = CL²/(π AR) (Prandtl's minimum induced drag; Katz & Plotkin,
/// *Low-Speed Aerodynamics*, 2nd ed., 2001, eq. 8.57 with e = 1) within 1 %. The remaining
/// error is the first-order discretisation error of the pointed tip (0.70 % here, 1.5 % with
/// 40 strips, halving with each doubling).
#[test]
fn elliptic_wing_induced_drag_matches_lifting_line() {
    let ar = 8.0;
    let w = WingSpec::elliptic(ar, 80, 4);
    let a = 4f64.to_radians();
    let c = coefficients(&w, &w.half_mesh(), a, 0.0);
    let ideal = c.cl * c.cl / (PI * ar);
    let err = rel(c.cdi_trefftz, ideal);
    println!(
        "elliptic AR 8: CL {:.5} CDi_T {:.6} CL²/(πAR) {:.6} rel {:.4}",
        c.cl, c.cdi_trefftz, ideal, err
    );
    assert!(err < 0.01, "Trefftz CDi off elliptic by {err}");
}

/// Constant Trefftz-plane downwash of an elliptically loaded wing (Prandtl lifting-line
/// theory, Katz & Plotkin §8.1.2, eq. 8.48: w = −2 V CL/(π AR) in the Trefftz plane, twice
/// the value at the wing). Lifting-surface effects make an AR 8 elliptic *planform* deviate
/// from elliptic *loading* by ~4 % at η = 0.8 (a converged, mesh-independent difference), so
/// the lifting-line limit is tested on AR 30 (uniform spacing, 40 × 2): max deviation from the
/// mean < 1 % over η ≤ 0.8, < 2 % away from the last two tip strips, and the mean equals
/// −2 V CL/(π AR) within 1.5 %.
#[test]
fn elliptic_wing_trefftz_downwash_is_constant() {
    let ar = 30.0;
    let mut w = WingSpec::elliptic(ar, 40, 2);
    w.span_spacing = Spacing::Uniform;
    let mesh = w.half_mesh();
    let a = 3f64.to_radians();
    let f = flow(a, 0.0);
    let sol = solve(std::slice::from_ref(&mesh), &f);
    let c = sol.coefficients(&f, &reference(&w));
    let wn = &sol.surfaces[0].trefftz_normalwash;
    let n = wn.len();
    let inner: Vec<f64> = (0..n)
        .filter(|&j| mesh.vertex(0, j + 1).y <= 0.8 * w.half_span + 1e-12)
        .map(|j| wn[j])
        .collect();
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    let dev_inner = inner.iter().map(|x| rel(*x, mean)).fold(0.0, f64::max);
    let dev_outer = wn[..n - 2]
        .iter()
        .map(|x| rel(*x, mean))
        .fold(0.0, f64::max);
    let theory = -2.0 * f.speed() * c.cl / (PI * ar);
    println!(
        "AR 30 downwash: mean {mean:.5} theory {theory:.5} dev(η≤0.8) {dev_inner:.4} dev(all but 2) {dev_outer:.4}"
    );
    assert!(dev_inner < 0.01);
    assert!(dev_outer < 0.02);
    assert!(rel(mean, theory) < 0.015);
}

/// Flat rectangular wings, 80 × 20 (cosine spanwise) on the half span.
///
/// References:
/// - AR 4 and 8: Tuck, E. O., "Some accurate solutions of the lifting surface integral
///   equation", J. Austral. Math. Soc. Ser. B 35 (1993) 127–144: accurate lifting-surface
///   solutions fitted by CLα = 2π − (π/A)(ln A + 2.5620) + (1.404/A²)(ln A + 3.645) (as
///   transcribed in E. Branlard's `welib` airfoil module, `CLalpha_models(..., 'tuck')`),
///   a large-aspect-ratio expansion: 3.6237 (A = 4), 4.5861 (A = 8).
/// - AR 1: Helmbold's formula (Helmbold 1942; the basis of the USAF DATCOM §4.1.3.2 lift-curve
///   slope with κ = 1, Λ = 0): CLα = 2πA/(2 + √(A² + 4)) = 1.4833 at A = 1, an approximation
///   that is accurate for A ≲ 1.5 (it overestimates by 4 % at A = 2 and 6 % at A = 8 against
///   Tuck, so it is used only at A = 1).
///
/// Tolerance 2 % (different discretisation of the same lifting-surface problem).
#[test]
fn rectangular_wing_lift_slopes_match_lifting_surface_theory() {
    let tuck = |a: f64| 2.0 * PI - PI / a * (a.ln() + 2.5620) + 1.404 / (a * a) * (a.ln() + 3.645);
    let helmbold = |a: f64| 2.0 * PI * a / (2.0 + (a * a + 4.0).sqrt());
    assert!((tuck(4.0) - 3.6237).abs() < 1e-4 && (tuck(8.0) - 4.5861).abs() < 1e-4);
    assert!((helmbold(1.0) - 1.4833).abs() < 1e-4);
    for (ar, reference) in [(1.0, helmbold(1.0)), (4.0, tuck(4.0)), (8.0, tuck(8.0))] {
        let mut w = WingSpec::rectangular(ar, 80, 20);
        w.span_spacing = Spacing::Cosine;
        let cla = lift_slope(&w, 0.0);
        println!(
            "rectangular AR {ar}: CLα {cla:.4} reference {reference:.4} rel {:.4}",
            rel(cla, reference)
        );
        assert!(rel(cla, reference) < 0.02);
    }
}

/// Warren-12 wing (LE sweep 53.54°, root chord 1.5, tip chord 0.5, semi-span √2, AR 2.83):
/// CLα = 2.743 /rad, the published lifting-surface value quoted as "Validation 3" of *Great
/// OWL Publishing, Surfaces: Vortex Lattice Module* user manual, p. 109 (as used in FLOWVLM's
/// validation script `warren12()`); the classic Warren-12 benchmark of Lan's quasi-vortex-
/// lattice method (Lan, J. Aircraft 11(9), 1974). Tolerance 2 %.
#[test]
fn warren12_swept_wing_lift_slope_matches_published_value() {
    let mut w = WingSpec::rectangular(1.0, 60, 16);
    w.half_span = 2f64.sqrt();
    w.root_chord = 1.5;
    w.taper = 1.0 / 3.0;
    w.sweep = 53.54f64.to_radians();
    assert!(rel(w.span() * w.span() / w.area(), 2.83) < 1e-3);
    let cla = lift_slope(&w, 0.0);
    println!(
        "Warren-12: CLα {cla:.4} vs 2.743, rel {:.4}",
        rel(cla, 2.743)
    );
    assert!(rel(cla, 2.743) < 0.02);
}

/// Prandtl–Glauert: the lift-curve-slope ratio CLα(M = 0.5)/CLα(0) of a rectangular AR 8
/// wing matches the DATCOM/Helmbold compressible formula (USAF DATCOM §4.1.3.2:
/// CLα = 2πA/(2 + √(A²β²(1 + tan²Λ/β²) + 4)), κ = 1, Λ = 0) ratio
/// (2 + √(A² + 4))/(2 + √(A²β² + 4)) = 1.1124 within 2 %.
#[test]
fn prandtl_glauert_ratio_matches_datcom() {
    let a: f64 = 8.0;
    let beta = (1.0f64 - 0.25).sqrt();
    let datcom = (2.0 + (a * a + 4.0).sqrt()) / (2.0 + (a * a * beta * beta + 4.0).sqrt());
    assert!((datcom - 1.1124).abs() < 1e-4);
    let mut w = WingSpec::rectangular(a, 40, 10);
    w.span_spacing = Spacing::Cosine;
    let ratio = lift_slope(&w, 0.5) / lift_slope(&w, 0.0);
    println!("PG ratio {ratio:.4} vs DATCOM {datcom:.4}");
    assert!(rel(ratio, datcom) < 0.02);
}

/// Camber: NACA 2412 mean line (m = 0.02, p = 0.4). Thin-airfoil theory (Anderson,
/// *Fundamentals of Aerodynamics*, 5th ed., 2011, eq. 4.61 and Example 4.6):
/// α_L0 = −(1/π)∫₀^π (dz/dx)(cos θ − 1) dθ = −2.077° for NACA 2412; checked here by
/// quadrature. An untwisted AR 8 wing of this section has CL(α) = CLα (α − α_L0): at α = 0,
/// CL(0)/CLα = −α_L0 within 3 % (lifting-surface camber effects on a finite wing).
#[test]
fn cambered_wing_zero_lift_angle_matches_thin_airfoil_theory() {
    let (m, p) = (0.02, 0.4);
    let slope = |x: f64| {
        if x < p {
            2.0 * m / (p * p) * (p - x)
        } else {
            2.0 * m / ((1.0 - p) * (1.0 - p)) * (p - x)
        }
    };
    let n = 200_000;
    let mut integral = 0.0;
    for k in 0..n {
        let th = (k as f64 + 0.5) * PI / n as f64;
        let x = 0.5 * (1.0 - th.cos());
        integral += slope(x) * (th.cos() - 1.0) * PI / n as f64;
    }
    let alpha_l0 = -integral / PI;
    assert!(
        (alpha_l0.to_degrees() + 2.077).abs() < 2e-3,
        "{}",
        alpha_l0.to_degrees()
    );
    let mut w = WingSpec::rectangular(8.0, 40, 16);
    w.span_spacing = Spacing::Cosine;
    w.camber = Some((m, p));
    let cl0 = coefficients(&w, &w.half_mesh(), 0.0, 0.0).cl;
    let a = 2f64.to_radians();
    let cla = (coefficients(&w, &w.half_mesh(), a, 0.0).cl - cl0) / a;
    println!(
        "camber: CL(0) {cl0:.5} CLα {cla:.4} −α_L0 {:.5} rad vs CL0/CLα {:.5}",
        -alpha_l0,
        cl0 / cla
    );
    assert!(cl0 > 0.0);
    assert!(rel(cl0 / cla, -alpha_l0) < 0.03);
}

/// Mesh refinement of a cambered (NACA 2412 mean line) rectangular AR 8 wing at α = 4°,
/// cosine spanwise, uniform chordwise spacing, each mesh doubling both panel counts:
/// CL changes by < 0.5 % and Trefftz CDi by < 1 % between the two finest meshes (table
/// printed with `--nocapture`). Both directions converge to first order: the panel normal
/// (diagonal cross product) has the camber *secant* slope, not the slope at the ¾-chord
/// collocation point, so CL rises with chordwise refinement (≈ +1 % per halving at 32
/// panels), while the rectangular tip makes CL fall with spanwise refinement (≈ −0.3 % per
/// halving at 40). The two nearly cancel in CL; CDi ∝ CL² follows the chordwise trend, so
/// 0.5 % on CDi would need ≈ 128 chordwise panels (20 000 unknowns), hence 1 % here.
/// Measured (CL, CDi_T, CDi_NF):
///
/// | ns × nc | CL      | CDi_T    | CDi_NF   |
/// |---------|---------|----------|----------|
/// | 10 × 8  | 0.48308 | 0.009179 | 0.009142 |
/// | 20 × 16 | 0.48710 | 0.009561 | 0.009535 |
/// | 40 × 32 | 0.48885 | 0.009747 | 0.009727 |
/// | 80 × 64 | 0.48966 | 0.009839 | 0.009822 |
#[test]
fn mesh_convergence_rectangular_cambered_wing() {
    let a = 4f64.to_radians();
    let mut rows = Vec::new();
    for (ns, nc) in [(5, 4), (10, 8), (20, 16), (40, 32), (80, 64)] {
        let mut w = WingSpec::rectangular(8.0, ns, nc);
        w.span_spacing = Spacing::Cosine;
        w.camber = Some((0.02, 0.4));
        let c = coefficients(&w, &w.half_mesh(), a, 0.0);
        rows.push((ns, nc, c.cl, c.cdi_trefftz, c.cdi_near_field));
    }
    println!("  ns  nc        CL     CDi_T    CDi_NF");
    for r in &rows {
        println!("{:4} {:3} {:9.5} {:9.6} {:9.6}", r.0, r.1, r.2, r.3, r.4);
    }
    let (f1, f0) = (rows[4], rows[3]);
    assert!(rel(f0.2, f1.2) < 0.005, "CL change {}", rel(f0.2, f1.2));
    assert!(rel(f0.3, f1.3) < 0.01, "CDi change {}", rel(f0.3, f1.3));
    // Near field and Trefftz agree within 2 % on the finest mesh.
    assert!(
        rel(f1.4, f1.3) < 0.02,
        "near field {} vs Trefftz {}",
        f1.4,
        f1.3
    );
}

/// Mesh refinement of a flat (uncambered) rectangular AR 8 wing at α = 4°, cosine spanwise,
/// uniform chordwise, doubling the spanwise panels and adding chordwise ones: the foundation
/// issue's criterion — CL and CDi change by less than 0.5 % between the two finest meshes — holds
/// for the flat lattice, whose only first-order error is the spanwise one. (The cambered test
/// above converges to first order in the chordwise direction; see its table.) Measured:
///
/// | ns × nc  | CL       | CDi_T     |
/// |----------|----------|-----------|
/// | 10 × 4   | 0.327663 | 0.0041846 |
/// | 20 × 6   | 0.323873 | 0.0041914 |
/// | 40 × 8   | 0.321885 | 0.0041922 |
/// | 80 × 12  | 0.320877 | 0.0041923 |
/// | 160 × 16 | 0.320366 | 0.0041921 |
#[test]
fn mesh_convergence_flat_rectangular_wing_within_half_a_percent() {
    let a = 4f64.to_radians();
    let mut rows = Vec::new();
    for (ns, nc) in [(10, 4), (20, 6), (40, 8), (80, 12), (160, 16)] {
        let mut w = WingSpec::rectangular(8.0, ns, nc);
        w.span_spacing = Spacing::Cosine;
        let c = coefficients(&w, &w.half_mesh(), a, 0.0);
        rows.push((ns, nc, c.cl, c.cdi_trefftz));
    }
    for r in &rows {
        println!("{:4} {:3} {:9.6} {:9.7}", r.0, r.1, r.2, r.3);
    }
    let (f1, f0) = (rows[4], rows[3]);
    assert!(rel(f0.2, f1.2) < 0.005, "CL change {}", rel(f0.2, f1.2));
    assert!(rel(f0.3, f1.3) < 0.005, "CDi change {}", rel(f0.3, f1.3));
}
