//! Non-lifting bodies: sphere and prolate ellipsoid against exact potential flow; the
//! influence matrix's solid-angle consistency; half vs full body.

use flexaero_aero::FreeStream;
use flexaero_aero::panel::geometry::PanelModel;
use flexaero_aero::panel::{
    LinearMethod, PanelSettings, PanelSolver, PanelSurfaceSolution, assemble_into,
};
use flexaero_core::Vec3;
use flexaero_geom::{BodyOfRevolution, BodyProfile, GertlerHull, PanelMesh};

fn body(profile: BodyProfile, n_axial: usize, n_circ: usize, symmetric: bool) -> PanelMesh {
    BodyOfRevolution {
        name: "body".into(),
        profile,
        nose: Vec3::zeros(),
        n_axial,
        n_circumferential: n_circ,
        symmetric,
    }
    .mesh()
    .expect("valid body")
}

fn flow(alpha: f64) -> FreeStream {
    FreeStream::from_angles(10.0, alpha, 0.0, 1.225, 0.0)
}

/// Max and RMS of |C_p − (1 − (9/4) sin²θ)| over the panels of a sphere centred at `centre`
/// in axial flow (θ from the flow axis) that do not touch the poles (the triangles at the two
/// stagnation points, where the one-sided gradient is first order).
fn sphere_cp_error(mesh: &PanelMesh, s: &PanelSurfaceSolution, centre: Vec3) -> (f64, f64) {
    let (mut max_err, mut sum2, mut count) = (0.0f64, 0.0, 0);
    for (k, c) in s.centroid.iter().enumerate() {
        if mesh.corner_count(k) == 3 {
            continue;
        }
        let d = c - centre;
        let sin2 = (d.y * d.y + d.z * d.z) / d.norm_squared();
        let err = (s.cp[k] - (1.0 - 2.25 * sin2)).abs();
        max_err = max_err.max(err);
        sum2 += err * err;
        count += 1;
    }
    (max_err, (sum2 / count as f64).sqrt())
}

/// Sphere, 40 × 80 = 3200 panels, axial flow: C_p = 1 − (9/4) sin²θ (θ from the flow axis;
/// exact potential flow, e.g. Katz & Plotkin, *Low-Speed Aerodynamics*, 2001, §3.13) within
/// 0.01 (1 % of the stagnation value) at every panel that does not touch the poles (the two
/// stagnation points, where the one-sided gradient is first order), RMS within 0.005; net
/// force coefficient |F|/(q π R²) < 1e-3 (d'Alembert).
#[test]
fn sphere_pressure_matches_exact_potential_flow() {
    let r = 1.0;
    let mesh = body(BodyProfile::Sphere { radius: r }, 40, 80, false);
    let f = flow(0.0);
    let sol = PanelSolver::new(PanelSettings::default())
        .solve(std::slice::from_ref(&mesh), &f, Vec3::new(r, 0.0, 0.0))
        .expect("solves");
    let (max_err, rms) = sphere_cp_error(&mesh, &sol.surfaces[0], Vec3::new(r, 0.0, 0.0));
    let cf = sol.force.norm() / (f.dynamic_pressure() * std::f64::consts::PI * r * r);
    println!("sphere: max |dCp| {max_err:.2e}, rms {rms:.2e}, C_F {cf:.2e}");
    assert!(max_err < 0.01, "max |ΔCp| = {max_err}");
    assert!(rms < 0.005, "rms |ΔCp| = {rms}");
    assert!(cf < 1e-3, "C_F = {cf}");
}

/// Longitudinal added-mass coefficient of a prolate spheroid (H. Lamb, *Hydrodynamics*,
/// 6th ed., 1932, §373; H. Lamb, "The inertia-coefficients of an ellipsoid moving in fluid",
/// ARC R&M 623, 1918): k₁ = α₀/(2 − α₀), α₀ = (2(1 − e²)/e³)(½ ln((1 + e)/(1 − e)) − e),
/// e = √(1 − b²/a²).
fn lamb_k1(length_over_diameter: f64) -> f64 {
    let e = (1.0 - 1.0 / (length_over_diameter * length_over_diameter)).sqrt();
    let a0 = 2.0 * (1.0 - e * e) / (e * e * e) * (0.5 * ((1.0 + e) / (1.0 - e)).ln() - e);
    a0 / (2.0 - a0)
}

/// The formula reproduces Lamb's table (R&M 623, 1918: c/a = 2.99 → k₁ = 0.122,
/// 3.99 → 0.082, 4.99 → 0.059, 9.97 → 0.021; three decimals, so ±0.0006).
#[test]
fn lamb_added_mass_formula_matches_lambs_table() {
    for (ld, k) in [(2.99, 0.122), (3.99, 0.082), (4.99, 0.059), (9.97, 0.021)] {
        assert!(
            (lamb_k1(ld) - k).abs() < 6e-4,
            "L/D {ld}: {} vs {k}",
            lamb_k1(ld)
        );
    }
}

/// Prolate spheroid L/D = 5 in axial flow, 60 × 48 panels: surface speed
/// V/V∞ = (1 + k₁) t_x (Lamb §373: the disturbance potential of a translating spheroid is
/// linear on the surface so the tangential speed is (1 + k₁) V∞ times the axial component t_x
/// of the meridian tangent, t_x = (r/b²)/√(x²/a⁴ + r²/b⁴), x from the centre) within 0.5 %
/// (max relative speed error < 5e-3) on panels between 5 % and 95 % of the length (measured
/// 8e-5: the low-order method is very accurate on this smooth body; 0.5 % leaves room for other
/// platforms' round-off in LU).
#[test]
fn prolate_ellipsoid_surface_speed_matches_lamb() {
    let (len, dia) = (5.0, 1.0);
    let mesh = body(
        BodyProfile::ProlateEllipsoid {
            length: len,
            diameter: dia,
        },
        60,
        48,
        false,
    );
    let f = flow(0.0);
    let sol = PanelSolver::new(PanelSettings::default())
        .solve(std::slice::from_ref(&mesh), &f, Vec3::zeros())
        .expect("solves");
    let (a, b) = (0.5 * len, 0.5 * dia);
    let k1 = lamb_k1(len / dia);
    let s = &sol.surfaces[0];
    let mut max_rel: f64 = 0.0;
    for (k, c) in s.centroid.iter().enumerate() {
        if c.x < 0.05 * len || c.x > 0.95 * len {
            continue;
        }
        let x = c.x - a;
        let r = b * (1.0 - (x / a).powi(2)).sqrt();
        let tx = (r / (b * b)) / ((x * x) / a.powi(4) + (r * r) / b.powi(4)).sqrt();
        let exact = (1.0 + k1) * tx;
        let got = s.velocity[k].norm() / f.speed();
        max_rel = max_rel.max((got - exact).abs() / exact);
    }
    println!("ellipsoid: k1 {k1:.4}, max rel speed error {max_rel:.2e}");
    assert!(max_rel < 0.005, "max relative speed error {max_rel}");
}

/// For a watertight mesh of planar panels the doublet influence of all panels at an interior
/// collocation point is the solid angle −4π/(4π) = −1 exactly (Gauss); with the far-field
/// point doublets at 5 diameters the row sums stay within 2e-3 of −1.
#[test]
fn doublet_rows_sum_to_minus_one_on_closed_bodies() {
    let mesh = body(BodyProfile::Sphere { radius: 0.7 }, 16, 24, false);
    for (far, tol) in [(1e9, 1e-11), (5.0, 2e-3)] {
        let model =
            PanelModel::new(std::slice::from_ref(&mesh), Vec3::x(), 1, 0.0, 1.0).expect("model");
        let n = model.n_panels();
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        assemble_into(&mut a, &mut b, &model, &vec![0.0; n], far);
        for j in 0..n {
            let s: f64 = a[j * n..(j + 1) * n].iter().sum();
            assert!((s + 1.0).abs() < tol, "far {far}: row {j} sums to {s}");
        }
    }
}

/// A half hull (y ≥ 0, mirrored) and the full hull give the same Munk moment and the same
/// C_p to round-off (1e-10 relative): the image panels are the full model's left half.
#[test]
fn half_and_full_gertler_hull_agree_to_round_off() {
    let g = BodyProfile::Gertler(GertlerHull::series58_parent(10.0, 6.0));
    let half = body(g, 30, 24, true);
    let full = body(g, 30, 24, false);
    let f = flow(6f64.to_radians());
    let mp = Vec3::new(4.0, 0.0, 0.0);
    let settings = PanelSettings::default();
    let sh = PanelSolver::new(settings).solve(&[half], &f, mp).unwrap();
    let sf = PanelSolver::new(settings).solve(&[full], &f, mp).unwrap();
    let scale = f.dynamic_pressure() * 10.0 * (10.0f64 / 6.0).powi(2);
    println!("hull: M_y half {} full {}", sh.moment.y, sf.moment.y);
    assert!((sh.moment.y - sf.moment.y).abs() < 1e-10 * scale);
    assert!((sh.force - sf.force).norm() < 1e-10 * scale);
    // The (Munk) moment is not trivially zero, so the comparison is meaningful.
    assert!(sh.moment.y.abs() > 1e-3 * scale);
    // C_p of the modelled half equals that of the matching right half of the full mesh.
    let cf: Vec<(Vec3, f64)> = sf.surfaces[0]
        .centroid
        .iter()
        .zip(&sf.surfaces[0].cp)
        .map(|(c, p)| (*c, *p))
        .collect();
    for (c, p) in sh.surfaces[0].centroid.iter().zip(&sh.surfaces[0].cp) {
        let (_, q) = cf
            .iter()
            .find(|(d, _)| (d - c).norm() < 1e-12)
            .expect("matching panel");
        assert!((p - q).abs() < 1e-10, "cp {p} vs {q}");
    }
}

/// Block-Jacobi GMRES and dense LU give the same doublet solution (relative residual
/// tolerance 1e-10 → μ agrees to 1e-8 relative; the system is well conditioned, ≈ −½ I plus a
/// compact operator) on a wing–hull configuration.
#[test]
fn gmres_matches_dense_lu() {
    use flexaero_aero::panel::LinearSolver;
    let hull = body(
        BodyProfile::Gertler(GertlerHull::series58_parent(6.0, 6.0)),
        24,
        16,
        true,
    );
    let fin = flexaero_geom::SurfaceDefinition {
        span: 3.0,
        root_chord: 0.6,
        n_span_nodes: 6,
        n_chord_nodes: 9,
        origin: Vec3::new(4.0, 0.0, 0.0),
        chord_spacing: flexaero_geom::Spacing::Cosine,
        ..flexaero_geom::SurfaceDefinition::default()
    }
    .build_thick()
    .unwrap();
    let f = flow(4f64.to_radians());
    let mut sols = Vec::new();
    for solver in [LinearSolver::DenseLu, LinearSolver::Gmres] {
        let s = PanelSettings {
            solver,
            gmres_tolerance: 1e-10,
            block_size: 64,
            ..PanelSettings::default()
        };
        sols.push(
            PanelSolver::new(s)
                .solve(&[hull.clone(), fin.clone()], &f, Vec3::zeros())
                .unwrap(),
        );
    }
    match sols[1].stats.method {
        LinearMethod::Gmres {
            iterations,
            converged,
            ..
        } => {
            println!("gmres iterations {iterations}");
            assert!(converged && iterations < 60);
        }
        m => panic!("expected GMRES, got {m:?}"),
    }
    let mu_max = sols[0]
        .surfaces
        .iter()
        .flat_map(|s| &s.mu)
        .fold(0.0f64, |a, b| a.max(b.abs()));
    for (a, b) in sols[0].surfaces.iter().zip(&sols[1].surfaces) {
        for (x, y) in a.mu.iter().zip(&b.mu) {
            assert!((x - y).abs() < 1e-8 * mu_max);
        }
    }
    assert!((sols[0].lift - sols[1].lift).abs() < 1e-7 * sols[0].lift.abs());
}

/// 10 000-panel sphere (100 × 100) by GMRES: C_p within 1.5e-3 of the exact value at every
/// panel that does not touch the poles. The error of the low-order method falls as 1/N
/// (second order in the panel size): the 3200-panel error of
/// [`sphere_pressure_matches_exact_potential_flow`] (max 2.31e-3, measured) times 3200/10 000
/// is 7.4e-4, and 1.5e-3 allows twice that, so a loss of order is caught (measured here:
/// max 7.43e-4, RMS 4.97e-4; the 3200-panel test's 0.01 is an accuracy requirement, not a
/// bound for this mesh). Runs by default: 3.5–5.5 s in release on a 2-core AMD EPYC with
/// other builds running, 0.8 GB of doublet matrix; timing lives in benches/panel.rs.
#[test]
fn sphere_ten_thousand_panels_by_gmres() {
    let mesh = body(BodyProfile::Sphere { radius: 1.0 }, 100, 100, false);
    let f = flow(0.0);
    let t = std::time::Instant::now();
    let sol = PanelSolver::new(PanelSettings::default())
        .solve(std::slice::from_ref(&mesh), &f, Vec3::zeros())
        .unwrap();
    println!("10k sphere: {:?} {:?}", t.elapsed(), sol.stats);
    assert!(matches!(
        sol.stats.method,
        LinearMethod::Gmres {
            converged: true,
            ..
        }
    ));
    let (max_err, rms) = sphere_cp_error(&mesh, &sol.surfaces[0], Vec3::new(1.0, 0.0, 0.0));
    println!("10k sphere: max |dCp| {max_err:.2e}, rms {rms:.2e}");
    assert!(max_err < 1.5e-3, "max |ΔCp| = {max_err}");
}
