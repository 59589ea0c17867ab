//! Thick wings: against the vortex lattice on the camber mesh of the same definition,
//! symmetric vs full model, mesh convergence, wake relaxation.

use flexaero_aero::panel::{PanelSettings, PanelSolver, WakeRelaxation};
use flexaero_aero::{FreeStream, ReferenceValues, VlmSettings, VortexLatticeSolver};
use flexaero_core::Vec3;
use flexaero_geom::{Airfoil, Spacing, SurfaceDefinition};

fn wing(code: &str, n_span: usize, n_chord: usize, symmetric: bool) -> SurfaceDefinition {
    SurfaceDefinition {
        span: 10.0,
        root_chord: 1.0,
        n_span_nodes: n_span,
        n_chord_nodes: n_chord,
        span_spacing: Spacing::Cosine,
        chord_spacing: Spacing::Cosine,
        symmetric,
        airfoil: Airfoil::naca4(code).expect("valid"),
        ..SurfaceDefinition::default()
    }
}

fn reference() -> ReferenceValues {
    ReferenceValues {
        area: 10.0,
        chord: 1.0,
        span: 10.0,
        moment_point: Vec3::zeros(),
    }
}

fn flow(alpha_deg: f64) -> FreeStream {
    FreeStream::from_angles(20.0, alpha_deg.to_radians(), 0.0, 1.225, 0.0)
}

fn panel_cl(def: &SurfaceDefinition, alpha_deg: f64) -> (f64, f64) {
    let mesh = def.build_thick().expect("thick wing");
    let f = flow(alpha_deg);
    let sol = PanelSolver::new(PanelSettings::default())
        .solve(&[mesh], &f, Vec3::zeros())
        .expect("solves");
    let c = sol.coefficients(&f, &reference());
    (c.cl, c.cdi_trefftz)
}

fn vlm_cl(def: &SurfaceDefinition, alpha_deg: f64) -> (f64, f64) {
    let mesh = def.build().expect("camber mesh").mesh;
    let f = flow(alpha_deg);
    let sol = VortexLatticeSolver::new(VlmSettings::default())
        .solve(&[mesh], &f)
        .expect("solves");
    let c = sol.coefficients(&f, &reference());
    (c.cl, c.cdi_trefftz)
}

/// Lift-slope ratio thick/thin predicted from the section slope of a symmetric Joukowski
/// airfoil, c_lα = 2π(1 + 0.77 t/c) (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., 2001,
/// §6.6, eq. 6.61 with t/c ≈ 1.299 ε), carried to the finite wing by the lifting-line relation
/// 1/a = 1/a₀ + 1/(π AR e) with π AR e taken from the vortex lattice's own slope a_VLM (a₀ = 2π).
fn thickness_factor(t_over_c: f64, a_vlm: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let inv_pare = 1.0 / a_vlm - 1.0 / two_pi;
    let a_thick = 1.0 / (1.0 / (two_pi * (1.0 + 0.77 * t_over_c)) + inv_pare);
    a_thick / a_vlm
}

/// AR 10 rectangular NACA 0006 and 0012 wings at 5°, 41 chordwise × 21 spanwise nodes (half
/// model, 1620 panels): the panel CL is above the vortex-lattice CL on the camber mesh of the
/// same definition by the thickness effect (measured +3.5 % and +6.9 %; predicted +3.6 % and
/// +7.0 % by [`thickness_factor`]), and within 2 % of CL_VLM × that factor (2 %: the Joukowski
/// factor is for a different section family and lifting line is approximate). The Trefftz
/// induced drag is within 6 % of the VLM's (CDi ∝ CL², so the thicker wing's higher CL gives
/// a higher CDi; both use a wake along V∞).
#[test]
fn thick_wing_lift_exceeds_vortex_lattice_by_the_thickness_effect() {
    for (code, t) in [("0006", 0.06), ("0012", 0.12)] {
        let def = wing(code, 21, 41, true);
        let (cl_p, cd_p) = panel_cl(&def, 5.0);
        let (cl_v, cd_v) = vlm_cl(&def, 5.0);
        let factor = thickness_factor(t, cl_v / 5f64.to_radians());
        println!(
            "{code}: panel CL {cl_p:.5} CDi {cd_p:.6} | VLM CL {cl_v:.5} CDi {cd_v:.6} | ratio {:.4} predicted {factor:.4}",
            cl_p / cl_v
        );
        assert!(cl_p > cl_v, "thickness raises the lift slope");
        assert!((cl_p / (cl_v * factor) - 1.0).abs() < 0.02);
        let cd_scaled = cd_v * (cl_p / cl_v).powi(2);
        assert!(
            (cd_p / cd_scaled - 1.0).abs() < 0.06,
            "CDi {cd_p} vs {cd_scaled}"
        );
    }
}

/// A half wing mirrored about y = 0 and the full wing of 2n − 1 spanwise nodes (bit-for-bit
/// mirrored nodes) give the same CL, CDi and C_m to 1e-10: the image panels of the half model
/// are the full model's left half.
#[test]
fn half_and_full_thick_wing_agree_to_round_off() {
    let f = flow(4.0);
    let r = reference();
    let mut out = Vec::new();
    for (ns, sym) in [(11, true), (21, false)] {
        let mesh = wing("0012", ns, 15, sym).build_thick().unwrap();
        let sol = PanelSolver::new(PanelSettings::default())
            .solve(&[mesh], &f, Vec3::new(0.25, 0.0, 0.0))
            .unwrap();
        out.push(sol.coefficients(&f, &r));
    }
    let (h, w) = (out[0], out[1]);
    println!("half {h:?}\nfull {w:?}");
    assert!((h.cl - w.cl).abs() < 1e-10 * w.cl.abs());
    assert!((h.cdi_trefftz - w.cdi_trefftz).abs() < 1e-10 * w.cdi_trefftz.abs());
    assert!((h.cm - w.cm).abs() < 1e-10 * w.cl.abs());
}

/// Mesh convergence, NACA 0012, AR 10, 5°, 21 spanwise nodes (half model):
///
/// | chordwise nodes | panels | CL      | CDi (Trefftz) |
/// |-----------------|--------|---------|---------------|
/// | 21              | 820    | 0.45464 | 0.006492      |
/// | 31              | 1230   | 0.45493 | 0.006621      |
/// | 41              | 1640   | 0.45585 | 0.006687      |
///
/// The finest two differ by < 1 % in CL (measured 0.2 %) and < 2 % in CDi (measured 1.0 %).
#[test]
fn thick_wing_mesh_convergence() {
    let mut cl = Vec::new();
    let mut cd = Vec::new();
    for nc in [21, 31, 41] {
        let (c, d) = panel_cl(&wing("0012", 21, nc, true), 5.0);
        println!("nc {nc}: CL {c:.5} CDi {d:.6}");
        cl.push(c);
        cd.push(d);
    }
    assert!((cl[2] - cl[1]).abs() < 0.01 * cl[2]);
    assert!((cl[1] - cl[0]).abs() < 0.01 * cl[2]);
    assert!((cd[2] - cd[1]).abs() < 0.02 * cd[2]);
}

/// Fixed-point wake relaxation on an AR 10 wing at 8° (12 rows over half a span, ω = 0.5,
/// core 0.25 edge lengths): the iteration stays bounded (every node move below 1 % of the
/// configuration size; measured ≈ 0.4 %, not decreasing further because the tip vortex keeps
/// rolling up), the report is consistent with its tolerance, and relaxing changes CL by less
/// than 2 % (measured 0.3 %: the roll-up of a planar wing's wake barely changes its lift).
#[test]
fn wake_relaxation_stays_bounded_and_barely_changes_lift() {
    let def = wing("0012", 13, 17, true);
    let mesh = def.build_thick().unwrap();
    let f = flow(8.0);
    let fixed = PanelSolver::new(PanelSettings::default())
        .solve(std::slice::from_ref(&mesh), &f, Vec3::zeros())
        .unwrap();
    let settings = PanelSettings {
        relaxation: Some(WakeRelaxation {
            max_iterations: 10,
            tolerance: 1e-4,
            rows: 12,
            relaxed_length: 0.5,
            factor: 0.5,
        }),
        ..PanelSettings::default()
    };
    let relaxed = PanelSolver::new(settings)
        .solve(std::slice::from_ref(&mesh), &f, Vec3::zeros())
        .unwrap();
    let rep = relaxed.relaxation.clone().expect("report");
    println!(
        "moves {:?}; CL fixed {} relaxed {}",
        rep.max_move, fixed.lift, relaxed.lift
    );
    assert_eq!(rep.max_move.len(), 10);
    assert!(rep.max_move.iter().all(|m| *m < 0.01));
    assert_eq!(rep.converged, *rep.max_move.last().unwrap() < 1e-4);
    assert!((relaxed.lift / fixed.lift - 1.0).abs() < 0.02);
}
