//! The coupled static analysis of the sailplane wing and of small wings built for a purpose:
//! analytic mass, consistency of the two coupled solvers, symmetry, and divergence detection
//! against an independent eigenvalue analysis of the coupled loop.

mod common;

use std::path::Path;

use common::{Model, run_static};
use flexaero::Case;
use flexaero::case::CouplingMethodKind;
use flexaero_aero::{VlmSettings, VortexLatticeSolver};
use flexaero_couple::transfer::Transfer;
use flexaero_couple::{CouplingStatus, DivergenceReason};
use flexaero_struct::{LinearBeamSolver, NodalDisplacements};

fn build(case: &Case) -> Model {
    common::build(case, Path::new("."))
}

fn tube_of(st: &mut flexaero::case::Structure) -> &mut flexaero::case::TubeSpar {
    match &mut st.spar {
        flexaero::case::Spar::Tube(t) => t,
        flexaero::case::Spar::CompositeBox(_) => panic!("a tube"),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn sailplane_baseline_converges_and_its_mass_is_the_analytic_tube_mass() {
    let model = build(&Case::default_case());
    let r = run_static(&model).unwrap();
    let s = &r.summary;
    assert!(s.converged, "{}", s.status);
    // Tube of outer radius (t/c)·c/2 = 0.18·0.7/2 = 0.063 m, wall 4.4 mm, two halves of 7.5 m.
    let tc = model.vehicle.surfaces[0].sections[0].thickness_to_chord;
    let ro = 0.5 * tc * 0.7;
    let ri = ro - 0.0044;
    let mass = 2810.0 * std::f64::consts::PI * (ro * ro - ri * ri) * 15.0;
    assert!(
        rel(s.structural_mass, mass) < 1e-9,
        "{} vs {mass}",
        s.structural_mass
    );
    // Lift = CL q S with S = 15 × 0.7 m².
    assert!(rel(s.lift, s.cl * s.dynamic_pressure * 10.5) < 1e-9);
    assert!(rel(s.drag, s.cd * s.dynamic_pressure * 10.5) < 1e-12);
    assert!(rel(s.cd, s.cdi + s.cdv) < 1e-12);
    // Physical range for this wing: positive lift, upward bending, a safe spar.
    assert!(s.cl > 0.3 && s.cl < 1.2, "CL = {}", s.cl);
    assert!(s.tip_deflection > 0.0);
    assert!(s.failure < 0.0 && s.failure >= s.max_failure);
    assert!(s.cdv > 0.003 && s.cdv < 0.02, "CDv = {}", s.cdv);
    // Gauss–Seidel with Aitken: a handful of passes for this stiff spar.
    assert!(
        s.coupling_iterations <= 20,
        "{} passes",
        s.coupling_iterations
    );
    assert_eq!(r.spanwise.len(), 25);
}

#[test]
fn newton_krylov_and_gauss_seidel_reach_the_same_equilibrium() {
    let mut case = Case::default_case();
    case.coupling.tolerance = 1e-10;
    let gs = run_static(&build(&case)).unwrap();
    case.coupling.method = CouplingMethodKind::NewtonKrylov;
    let nk = run_static(&build(&case)).unwrap();
    assert!(
        gs.summary.converged && nk.summary.converged,
        "{} / {}",
        gs.summary.status,
        nk.summary.status
    );
    assert!(rel(nk.summary.tip_deflection, gs.summary.tip_deflection) < 1e-7);
    assert!(rel(nk.summary.tip_twist_deg, gs.summary.tip_twist_deg) < 1e-6);
    assert!(rel(nk.summary.cl, gs.summary.cl) < 1e-9);
    assert!(
        nk.summary.residual_history.len() <= 6,
        "{:?}",
        nk.summary.residual_history
    );
}

#[test]
fn half_span_with_symmetry_equals_the_full_span_model() {
    let mut half = Case::default_case();
    half.surface[0].n_span_nodes = 11;
    half.coupling.tolerance = 1e-12;
    let mut full = half.clone();
    full.surface[0].symmetric = false;
    full.surface[0].n_span_nodes = 21;
    let h = run_static(&build(&half)).unwrap().summary;
    let f = run_static(&build(&full)).unwrap().summary;
    assert!(h.converged && f.converged);
    for (a, b, what) in [
        (h.cl, f.cl, "CL"),
        (h.cdi, f.cdi, "CDi"),
        (h.cdv, f.cdv, "CDv"),
        (h.cm, f.cm, "CM"),
        (h.structural_mass, f.structural_mass, "mass"),
        (h.tip_deflection, f.tip_deflection, "tip deflection"),
        (h.failure, f.failure, "failure"),
    ] {
        assert!(rel(a, b) < 1e-8, "{what}: half {a} vs full {b}");
    }
}

#[test]
fn a_rigid_wing_needs_one_pass() {
    let mut case = Case::default_case();
    case.surface[0].structure = None;
    let r = run_static(&build(&case)).unwrap();
    assert!(r.summary.converged);
    assert_eq!(r.summary.coupling_iterations, 1);
    assert_eq!(r.summary.structural_mass, 0.0);
}

/// A soft straight wing with a symmetric section whose spar (35 % chord) lies behind the
/// aerodynamic centre, so lift twists it nose up: it has a static divergence dynamic pressure.
/// (A cambered section would add a nose-down pitching moment that, amplified near
/// divergence, twists the wing far beyond the small-rotation transfer's range.)
fn soft_wing() -> Case {
    let mut case = Case::default_case();
    case.case.name = "soft".into();
    let s = &mut case.surface[0];
    s.airfoil = flexaero::case::AirfoilSpec::Naca4("0012".into());
    s.span_m = Some(10.0);
    s.n_span_nodes = 9;
    s.n_chord_nodes = 3;
    let st = s.structure.as_mut().unwrap();
    st.include_weight = false;
    let tube = tube_of(st);
    tube.wall_thickness_m = vec![0.001];
    // Twenty times the bending stiffness of aluminium keeps the bending small, so the loop
    // stays close to linear up to divergence, which is torsional.
    tube.material.youngs_modulus_pa *= 20.0;
    case.flight.speed_m_s = 60.0;
    case.flight.alpha_deg = 1.0;
    case.aero.viscous = false;
    case
}

/// The dominant real eigenvalue of the linearised loop ∂G/∂u at u = 0, by finite differences
/// of one pass (deform → VLM → loads → beam), independent of the coupled solvers.
fn dominant_loop_eigenvalue(model: &Model) -> f64 {
    let f = &model.vehicle.lattice.flexible[0];
    let beam = LinearBeamSolver::new(&f.beam).unwrap();
    let mut vlm = VortexLatticeSolver::new(VlmSettings::default());
    let n = 6 * f.beam.nodes.len();
    let mut pass = |u: &[f64]| -> Vec<f64> {
        let mesh = f.transfer.deform(&NodalDisplacements::from_vector(u));
        let aero = vlm.solve(&[mesh], &model.flight.free_stream).unwrap();
        beam.solve(&f.transfer.loads(&aero.surfaces[0].forces))
            .unwrap()
            .to_vector()
    };
    let g0 = pass(&vec![0.0; n]);
    let h = 1e-6;
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    for i in 0..n {
        let mut u = vec![0.0; n];
        u[i] = h;
        let g = pass(&u);
        for r in 0..n {
            jac[(r, i)] = (g[r] - g0[r]) / h;
        }
    }
    jac.complex_eigenvalues()
        .iter()
        .filter(|z| z.im.abs() < 1e-9 * z.re.abs().max(1e-30))
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn divergence_is_detected_above_the_divergence_pressure_and_not_below() {
    let case = soft_wing();
    let lambda = dominant_loop_eigenvalue(&build(&case));
    assert!(
        lambda > 0.05,
        "the test wing should be soft in torsion: λ = {lambda}"
    );
    // ∂G/∂u scales with the compliance: scaling E and G by λ/λ_target sets λ_target.
    let scaled = |target: f64| {
        let mut c = case.clone();
        let m = &mut tube_of(c.surface[0].structure.as_mut().unwrap()).material;
        m.youngs_modulus_pa *= lambda / target;
        m.shear_modulus_pa *= lambda / target;
        c
    };
    for method in [
        CouplingMethodKind::GaussSeidelAitken,
        CouplingMethodKind::NewtonKrylov,
    ] {
        let mut below = scaled(0.8);
        below.coupling.method = method;
        let r = run_static(&build(&below)).unwrap();
        assert!(
            r.summary.converged,
            "{method:?} at λ = 0.8: {}",
            r.summary.status
        );

        let mut above = scaled(1.25);
        above.coupling.method = method;
        let r = run_static(&build(&above)).unwrap();
        match &r.solution.status() {
            CouplingStatus::Diverged {
                reason: DivergenceReason::StaticInstability { eigenvalue },
                ..
            } => assert!(
                (eigenvalue - 1.25).abs() < 0.1,
                "{method:?}: estimated λ = {eigenvalue}, expected ≈ 1.25"
            ),
            other => panic!("{method:?} at λ = 1.25: expected divergence, got {other:?}"),
        }
        assert!(!r.summary.converged);
        assert!(r.summary.cl.is_finite() && r.summary.tip_deflection.is_finite());
    }
}

#[test]
fn rbf_transfer_and_serial_staggered_reach_the_rigid_link_equilibrium() {
    let mut case = Case::default_case();
    case.coupling.tolerance = 1e-10;
    let reference = run_static(&build(&case)).unwrap().summary;
    // The serial staggered loop (no relaxation) converges to the same equilibrium; this wing
    // is weakly coupled (dominant loop eigenvalue ≈ 0.15), so it needs about as many passes.
    case.coupling.method = CouplingMethodKind::SerialStaggered;
    let staggered = run_static(&build(&case)).unwrap().summary;
    assert!(staggered.converged, "{}", staggered.status);
    assert!(rel(staggered.tip_deflection, reference.tip_deflection) < 1e-8);
    // The RBF transfer on the same (matching) meshes: a different interpolation of the same
    // beam motion, so the equilibrium agrees to the interpolation error, which the default
    // global support radius keeps below 0.1 % in CL (0.8 % at a 1.5 m radius).
    case.coupling.method = CouplingMethodKind::GaussSeidelAitken;
    case.surface[0].structure.as_mut().unwrap().transfer = flexaero::case::TransferSpec::Rbf;
    let rbf = run_static(&build(&case)).unwrap().summary;
    assert!(rbf.converged, "{}", rbf.status);
    assert!(
        rel(rbf.tip_deflection, reference.tip_deflection) < 0.01,
        "{} vs {}",
        rbf.tip_deflection,
        reference.tip_deflection
    );
    assert!(
        rel(rbf.cl, reference.cl) < 1e-3,
        "{} vs {}",
        rbf.cl,
        reference.cl
    );
    // Loads are conserved by both transfers: the beams carry the same total lift.
    assert!(rel(rbf.lift, reference.lift) < 1e-3);
}
