//! The residual model of `vlm::partials` against the production vortex-lattice solver at
//! M = 0.3 (same algorithm and mesh: tier-1 tolerances, STYLE §7), and every gradient against
//! central finite differences.

use flexaero_aero::samples::{Spacing, WingSpec};
use flexaero_aero::vlm::partials::{
    CompressibleFlow, FlowGradient, ForceModel, MachNumber, VlmResidual,
};
use flexaero_aero::{VlmSettings, VortexLatticeSolver};
use flexaero_core::Vec3;
use flexaero_geom::SurfaceMesh;

/// Speed of sound of the ISA at sea level \[m/s\] (only sets M = U/a here).
const A: f64 = 340.294;

/// Cambered (NACA 34xx mean line), twisted, tapered, swept, dihedral wing.
fn wing(n_span: usize, n_chord: usize) -> WingSpec {
    let mut w = WingSpec::rectangular(7.0, n_span, n_chord);
    w.taper = 0.45;
    w.root_chord = 1.3;
    w.sweep = 25f64.to_radians();
    w.dihedral = 6f64.to_radians();
    w.tip_twist = -3f64.to_radians();
    w.camber = Some((0.03, 0.4));
    w.span_spacing = Spacing::Cosine;
    w
}

/// M = U/a = 0.3 at α = 4°, ρ = 1.1 kg/m³.
fn flow_m03() -> CompressibleFlow {
    CompressibleFlow {
        speed: 0.3 * A,
        alpha: 4f64.to_radians(),
        density: 1.1,
        mach: MachNumber::FromSpeed { speed_of_sound: A },
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |s, x| s.max(x.abs()))
}

/// Γ, forces, CL, near-field and Trefftz CDi of the residual model at M = 0.3 equal the
/// production solve of the same mesh (half span with symmetry and full span). The model
/// evaluates its values with the production kernels and factorises the same matrix with its
/// own LU (the solver uses a dense LU too for N ≤ 400), so only round-off and summation order
/// differ: Γ to 1e-9 relative to max|Γ|, forces (at the production Γ) to 1e-10 relative to
/// max|f|, CL, CDi to 1e-9 relative (measured: ≤ 3e-15).
#[test]
fn residual_model_matches_production_solver_at_mach_0_3() {
    let w = wing(8, 4);
    let f = flow_m03();
    assert!((f.mach() - 0.3).abs() < 1e-15);
    for mesh in [w.half_mesh(), w.full_mesh()] {
        let model = VlmResidual::new(&mesh).unwrap();
        let x = &mesh.vertices;
        let gamma = model.solve_circulation(x, &f).unwrap();
        let sol = VortexLatticeSolver::new(VlmSettings::default())
            .solve(std::slice::from_ref(&mesh), &f.free_stream())
            .unwrap();
        let prod = &sol.surfaces[0];
        let gmax = max_abs(prod.gamma.iter().copied());
        for (g, p) in gamma.iter().zip(&prod.gamma) {
            assert!(
                (g - p).abs() < 1e-9 * gmax,
                "sym {}: Γ {g} vs {p}",
                mesh.symmetric
            );
        }
        // The production Γ satisfies the model's residual to round-off (|R| ≤ 1e-10 U).
        let r = model.tangency_residual(x, &prod.gamma, &f).unwrap();
        assert!(max_abs(r) < 1e-10 * f.speed);
        // Forces, lift, drag at the production Γ.
        let forces = model
            .forces(x, &prod.gamma, &f, ForceModel::KuttaJoukowski)
            .unwrap();
        let fmax = max_abs(prod.forces.force.iter().map(|v| v.norm()));
        for (a, b) in forces.iter().zip(&prod.forces.force) {
            assert!((a - b).norm() < 1e-10 * fmax, "force {a:?} vs {b:?}");
        }
        let reference = w.area();
        let coeff = sol.coefficients(
            &f.free_stream(),
            &flexaero_aero::ReferenceValues {
                area: reference,
                chord: 1.0,
                span: w.span(),
                moment_point: Vec3::zeros(),
            },
        );
        let km = ForceModel::KuttaJoukowski;
        let cl = model
            .lift_coefficient(x, &gamma, &f, km, reference)
            .unwrap();
        assert!(rel(cl, coeff.cl) < 1e-9, "CL {cl} vs {}", coeff.cl);
        let q = f.dynamic_pressure();
        let cdi_nf = model.near_field_drag(x, &gamma, &f, km).unwrap() / (q * reference);
        assert!(rel(cdi_nf, coeff.cdi_near_field) < 1e-9, "CDi nf {cdi_nf}");
        let cdi = model
            .trefftz_drag_coefficient(x, &gamma, &f, reference)
            .unwrap();
        assert!(rel(cdi, coeff.cdi_trefftz) < 1e-9, "CDi {cdi}");
        // The Trefftz drag at the production Γ: the same formula, 1e-10.
        let di = model.trefftz_drag(x, &prod.gamma, &f).unwrap();
        assert!(rel(di, sol.drag_induced_trefftz) < 1e-10);
        assert!(rel(model.lift_force(x, &prod.gamma, &f, km).unwrap(), sol.lift) < 1e-10);
        // Sanity of the case: lifting, with induced drag > 0.
        assert!(cl > 0.2 && cdi > 0.0);
    }
}

/// Deterministic numbers in [0, 1).
fn pseudo_random(k: usize) -> f64 {
    ((k as f64 * 12.9898 + 1.0).sin() * 43758.5453)
        .fract()
        .abs()
}

type Scalar<'a> = &'a dyn Fn(&[Vec3], &[f64], &CompressibleFlow) -> f64;

/// Compares `grad` with central differences of `func` in every Γ_k, every vertex coordinate,
/// α and U. Error bound: 1e-6 × max(|FD|, floor), the floor being the largest entry of the
/// block (derivatives near zero) or `floor_scalar` for α and U.
#[allow(clippy::too_many_arguments)]
fn check_gradient(
    what: &str,
    func: Scalar,
    grad: &FlowGradient,
    x: &[Vec3],
    gamma: &[f64],
    flow: &CompressibleFlow,
    h: f64,
    floor_scalar: f64,
) {
    let tol = 1e-6;
    let check = |a: f64, fd: f64, floor: f64, label: &str| {
        assert!(
            (a - fd).abs() <= tol * fd.abs().max(floor),
            "{what} {label}: analytic {a} vs FD {fd}"
        );
    };
    let gmax = max_abs(grad.gamma.iter().copied());
    for k in 0..gamma.len() {
        let (mut gp, mut gm) = (gamma.to_vec(), gamma.to_vec());
        gp[k] += h;
        gm[k] -= h;
        let fd = (func(x, &gp, flow) - func(x, &gm, flow)) / (2.0 * h);
        check(grad.gamma[k], fd, gmax, &format!("dΓ[{k}]"));
    }
    let xmax = max_abs(grad.vertices.iter().map(|v| v.amax()));
    for v in 0..x.len() {
        for c in 0..3 {
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[v][c] += h;
            xm[v][c] -= h;
            let fd = (func(&xp, gamma, flow) - func(&xm, gamma, flow)) / (2.0 * h);
            check(grad.vertices[v][c], fd, xmax, &format!("dX[{v}][{c}]"));
        }
    }
    let (mut fp, mut fm) = (*flow, *flow);
    fp.alpha += h;
    fm.alpha -= h;
    let fd = (func(x, gamma, &fp) - func(x, gamma, &fm)) / (2.0 * h);
    check(grad.alpha, fd, floor_scalar, "dα");
    // U: step 1e-3 m/s at U ≈ 100 m/s (truncation (h/U)² ≈ 1e-10).
    let hu = 1e-3;
    let (mut fp, mut fm) = (*flow, *flow);
    fp.speed += hu;
    fm.speed -= hu;
    let fd = (func(x, gamma, &fp) - func(x, gamma, &fm)) / (2.0 * hu);
    check(grad.speed, fd, floor_scalar, "dU");
}

fn test_gamma(n: usize) -> Vec<f64> {
    (0..n).map(|k| 2.0 + pseudo_random(k)).collect()
}

fn test_weights(n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|k| {
            Vec3::new(
                pseudo_random(3 * k) - 0.5,
                pseudo_random(3 * k + 1) - 0.5,
                pseudo_random(3 * k + 2) - 0.5,
            )
        })
        .collect()
}

/// The small meshes of the finite-difference checks: the cambered, twisted, tapered, dihedral
/// wing as a half span with symmetry and as a full span.
fn fd_meshes() -> [SurfaceMesh; 2] {
    let w = wing(3, 3);
    [w.half_mesh(), w.full_mesh()]
}

/// The Mach models of the checks: M = U/a (β follows U) and a fixed M = 0.3.
fn fd_flows() -> [CompressibleFlow; 2] {
    let f = flow_m03();
    [
        f,
        CompressibleFlow {
            mach: MachNumber::Fixed(0.3),
            ..f
        },
    ]
}

/// ψᵀ ∂R_a/∂(Γ, X, α, U) against central differences of ψᵀ R_a (step 1e-6: truncation
/// O(h²) ≈ 1e-12, rounding ≈ 1e-16 |ψᵀR|/h ≈ 1e-10 of the scale; tolerance 1e-6 relative).
#[test]
fn tangency_residual_vjp_matches_central_differences() {
    for mesh in fd_meshes() {
        for f in fd_flows() {
            let model = VlmResidual::new(&mesh).unwrap();
            let n = model.n_panels();
            let gamma = test_gamma(n);
            let psi: Vec<f64> = (0..n).map(|k| pseudo_random(k + 100) - 0.5).collect();
            let obj = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| -> f64 {
                let r = model.tangency_residual(x, g, f).unwrap();
                r.iter().zip(&psi).map(|(r, p)| r * p).sum()
            };
            let grad = model
                .tangency_residual_vjp(&mesh.vertices, &gamma, &f, &psi)
                .unwrap();
            check_gradient("ψᵀR", &obj, &grad, &mesh.vertices, &gamma, &f, 1e-6, 1e-9);
        }
    }
}

/// Σ w·f of the Kutta–Joukowski and free-stream forces against central differences (step
/// 1e-6, tolerance 1e-6 relative; α and U floor 1e-6 × |Σ w·f|).
#[test]
fn force_vjp_matches_central_differences() {
    for mesh in fd_meshes() {
        for f in fd_flows() {
            for fm in [ForceModel::KuttaJoukowski, ForceModel::FreeStream] {
                let model = VlmResidual::new(&mesh).unwrap();
                let n = model.n_panels();
                let gamma = test_gamma(n);
                let w = test_weights(n);
                let wf = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| -> f64 {
                    let forces = model.forces(x, g, f, fm).unwrap();
                    forces.iter().zip(&w).map(|(a, b)| a.dot(b)).sum()
                };
                let grad = model
                    .forces_vjp(&mesh.vertices, &gamma, &f, fm, &w)
                    .unwrap();
                let scale = wf(&mesh.vertices, &gamma, &f).abs();
                check_gradient(
                    &format!("Σw·f {fm:?}"),
                    &wf,
                    &grad,
                    &mesh.vertices,
                    &gamma,
                    &f,
                    1e-6,
                    1e-6 * scale,
                );
            }
        }
    }
}

/// Lift, near-field drag, C_L and Trefftz D_i and C_Di gradients against central
/// differences (step 1e-6, tolerance 1e-6 relative).
#[test]
fn wind_axis_and_trefftz_gradients_match_central_differences() {
    let km = ForceModel::KuttaJoukowski;
    let s_ref = 3.0;
    for mesh in fd_meshes() {
        for f in fd_flows() {
            let model = VlmResidual::new(&mesh).unwrap();
            let x = &mesh.vertices;
            let gamma = test_gamma(model.n_panels());
            let lift = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| {
                model.lift_force(x, g, f, km).unwrap()
            };
            let drag = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| {
                model.near_field_drag(x, g, f, km).unwrap()
            };
            let cl = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| {
                model.lift_coefficient(x, g, f, km, s_ref).unwrap()
            };
            let di =
                |x: &[Vec3], g: &[f64], f: &CompressibleFlow| model.trefftz_drag(x, g, f).unwrap();
            let cdi = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| {
                model.trefftz_drag_coefficient(x, g, f, s_ref).unwrap()
            };
            let cases: [(&str, Scalar, FlowGradient); 5] = [
                (
                    "lift",
                    &lift,
                    model.lift_force_gradient(x, &gamma, &f, km).unwrap(),
                ),
                (
                    "near-field drag",
                    &drag,
                    model.near_field_drag_gradient(x, &gamma, &f, km).unwrap(),
                ),
                (
                    "CL",
                    &cl,
                    model
                        .lift_coefficient_gradient(x, &gamma, &f, km, s_ref)
                        .unwrap(),
                ),
                (
                    "Trefftz drag",
                    &di,
                    model.trefftz_drag_gradient(x, &gamma, &f).unwrap(),
                ),
                (
                    "Trefftz CDi",
                    &cdi,
                    model
                        .trefftz_drag_coefficient_gradient(x, &gamma, &f, s_ref)
                        .unwrap(),
                ),
            ];
            // Near-zero α and U derivatives (∂D/∂U = 0 at fixed M) are compared with the
            // floor 1e-6 × |L| (or |C_L|): the FD rounding is ≈ 1e-16 |f| U/h_U ≈ 1e-11 |L|.
            let l_scale = lift(x, &gamma, &f).abs();
            let cl_scale = cl(x, &gamma, &f).abs();
            for (name, func, grad) in cases {
                let value = func(x, &gamma, &f).abs();
                let scale = if name.starts_with('C') {
                    value.max(cl_scale)
                } else {
                    value.max(l_scale)
                };
                check_gradient(name, func, &grad, x, &gamma, &f, 1e-6, 1e-6 * scale);
            }
        }
    }
}

/// A flat, unswept, rectangular half wing (root at y = 0): the bound midpoints lie exactly on
/// the extensions of the other bound segments of their row and of the mirror image's, where
/// the Biot–Savart velocity vanishes but its gradient does not. The Kutta–Joukowski force
/// gradient still matches central differences (step 1e-4: the segment kernel's D = O(h²)
/// loses ≈ 1e-16/h² relative by cancellation near the line, 1e-8 at h = 1e-4; truncation
/// O(h²) ≈ 1e-8; tolerance 1e-6).
#[test]
fn force_vjp_on_collinear_bound_segments_matches_central_differences() {
    let w = WingSpec::rectangular(6.0, 3, 2);
    let mesh = w.half_mesh();
    let f = flow_m03();
    let model = VlmResidual::new(&mesh).unwrap();
    let n = model.n_panels();
    let gamma = test_gamma(n);
    let weights = test_weights(n);
    let km = ForceModel::KuttaJoukowski;
    let wf = |x: &[Vec3], g: &[f64], f: &CompressibleFlow| -> f64 {
        let forces = model.forces(x, g, f, km).unwrap();
        forces.iter().zip(&weights).map(|(a, b)| a.dot(b)).sum()
    };
    let grad = model
        .forces_vjp(&mesh.vertices, &gamma, &f, km, &weights)
        .unwrap();
    let scale = wf(&mesh.vertices, &gamma, &f).abs();
    check_gradient(
        "collinear Σw·f",
        &wf,
        &grad,
        &mesh.vertices,
        &gamma,
        &f,
        1e-4,
        1e-6 * scale,
    );
}

/// At M = 0 the old incompressible wrappers and the new functions agree exactly (the same
/// code path): residual, free-stream forces, lift and their gradients.
#[test]
fn incompressible_wrappers_equal_the_general_functions() {
    let mesh = fd_meshes()[0].clone();
    let model = VlmResidual::new(&mesh).unwrap();
    let x = &mesh.vertices;
    let rf = flexaero_aero::vlm::partials::ResidualFlow {
        speed: 25.0,
        alpha: 0.05,
        density: 1.2,
    };
    let cf: CompressibleFlow = rf.into();
    let gamma = test_gamma(model.n_panels());
    let psi: Vec<f64> = (0..model.n_panels()).map(pseudo_random).collect();
    assert_eq!(
        model.residual(x, &gamma, &rf).unwrap(),
        model.tangency_residual(x, &gamma, &cf).unwrap()
    );
    let a = model.residual_vjp(x, &gamma, &rf, &psi).unwrap();
    let b = model.tangency_residual_vjp(x, &gamma, &cf, &psi).unwrap();
    assert_eq!(a.gamma, b.gamma);
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.alpha, b.alpha);
    assert_eq!(
        model.lift(x, &gamma, &rf).unwrap(),
        model
            .lift_force(x, &gamma, &cf, ForceModel::FreeStream)
            .unwrap()
    );
    // M = 0: the Prandtl–Glauert terms vanish; dβ/dU = 0.
    assert_eq!(cf.beta(), 1.0);
    assert_eq!(cf.beta_speed_derivative(), 0.0);
}

/// Out-of-range Mach numbers and speeds of sound are errors naming the quantity.
#[test]
fn bad_mach_input_is_an_error() {
    let mesh = fd_meshes()[0].clone();
    let model = VlmResidual::new(&mesh).unwrap();
    let mut f = flow_m03();
    f.mach = MachNumber::Fixed(0.75);
    let e = model.influence_matrix(&mesh.vertices, &f).unwrap_err();
    assert!(e.to_string().contains("mach"), "{e}");
    f.mach = MachNumber::FromSpeed {
        speed_of_sound: -1.0,
    };
    let e = model.influence_matrix(&mesh.vertices, &f).unwrap_err();
    assert!(e.to_string().contains("speed of sound"), "{e}");
    f.mach = MachNumber::FromSpeed {
        speed_of_sound: 100.0,
    };
    assert!(model.influence_matrix(&mesh.vertices, &f).is_err()); // M = 1.02
    let g = vec![f64::NAN; model.n_panels()];
    assert!(
        model
            .forces(&mesh.vertices, &g, &flow_m03(), ForceModel::KuttaJoukowski)
            .is_err()
    );
}

// ----- Viscous drag from the mesh -----

use flexaero_aero::viscous::{
    FormFactorMach, MeshViscousDrag, SkinFriction, StripSection, ViscousFlow,
    viscous_drag_coefficient,
};

fn sections(n: usize) -> Vec<StripSection> {
    (0..n)
        .map(|j| StripSection {
            thickness_to_chord: 0.15 - 0.005 * j as f64,
            max_thickness_position: 0.3 + 0.01 * j as f64,
        })
        .collect()
}

/// Sea level: ρ = 1.225 kg/m³, μ = 1.7894e-5 Pa s, a = 340.294 m/s, U = 40 m/s.
fn viscous_flow() -> ViscousFlow {
    ViscousFlow {
        speed: 40.0,
        density: 1.225,
        viscosity: 1.7894e-5,
        speed_of_sound: A,
    }
}

/// On a flat, untwisted, straight-tapered swept half wing: strip chords and widths equal the
/// production solver's strip loads (same definitions, 1e-14 relative); strip areas add up to
/// the planform area S = (b/2) c_r (1 + λ) (trapezoidal strips are exact, 1e-12); the sweep of
/// the maximum-thickness line equals the closed form of a straight-tapered planform,
/// x_ξ(y) = y tan Λ_LE + ξ c_r (1 − (1 − λ) y/(b/2)), so tan Λ_ξ = tan Λ_LE − ξ c_r (1 − λ)/(b/2)
/// = tan Λ_LE − 4 ξ (1 − λ)/(AR (1 + λ)), to 1e-12; and C_D,v is exactly
/// `viscous_drag_coefficient` of these strips.
#[test]
fn mesh_viscous_strips_match_strip_loads_and_planform_geometry() {
    let mut w = WingSpec::rectangular(8.0, 6, 3);
    w.taper = 0.4;
    w.sweep = 20f64.to_radians();
    w.span_spacing = Spacing::Cosine;
    let mesh = w.half_mesh();
    let ns = mesh.n_span_panels();
    let secs = sections(ns);
    let tr = SkinFriction {
        transition_x_over_c: 0.1,
        form_factor_mach: FormFactorMach::Raymer,
    };
    let visc = MeshViscousDrag::new(&mesh, secs.clone(), tr, w.area()).unwrap();
    let strips = visc.strips(&mesh.vertices).unwrap();
    let f = flow_m03();
    let sol = VortexLatticeSolver::new(VlmSettings::default())
        .solve(std::slice::from_ref(&mesh), &f.free_stream())
        .unwrap();
    let ar = w.span() * w.span() / w.area();
    let mut area = 0.0;
    for (j, s) in strips.iter().enumerate() {
        let load = sol.surfaces[0].strips[j];
        assert!(rel(s.chord, load.chord) < 1e-14);
        assert!(rel(s.area, 2.0 * load.chord * load.width) < 1e-14);
        area += s.area;
        let xi = secs[j].max_thickness_position;
        let tan = w.sweep.tan() - 4.0 * xi * (1.0 - w.taper) / (ar * (1.0 + w.taper));
        assert!((s.sweep - tan.abs().atan()).abs() < 1e-12, "strip {j}");
    }
    assert!(rel(area, w.area()) < 1e-12, "{area} vs {}", w.area());
    let vf = viscous_flow();
    let cd = visc.drag_coefficient(&mesh.vertices, &vf).unwrap();
    let direct = viscous_drag_coefficient(
        &strips,
        vf.speed,
        vf.density,
        vf.viscosity,
        vf.speed / vf.speed_of_sound,
        &tr,
        w.area(),
    )
    .unwrap();
    assert_eq!(cd, direct);
    let g = visc.drag_coefficient_gradient(&mesh.vertices, &vf).unwrap();
    assert_eq!(g.value, cd);
    assert!(cd > 0.0);
}

/// Without the Mach factor the form factor, and so C_D,v, is that of Raymer's option divided
/// by 1.34 M^0.18 exactly (to round-off, 1e-14): at M = 0.074 (the sailplane at 25 m/s and
/// 1000 m) Raymer's factor is 0.8387, so leaving it out raises C_D,v by 19.2 %.
#[test]
fn leaving_out_the_mach_factor_divides_by_raymers_fit() {
    let w = wing(4, 3);
    let mesh = w.half_mesh();
    let mut vf = viscous_flow();
    vf.speed = 0.074 * vf.speed_of_sound;
    let cd = |m: FormFactorMach| {
        let tr = SkinFriction {
            transition_x_over_c: 0.1,
            form_factor_mach: m,
        };
        MeshViscousDrag::new(&mesh, sections(mesh.n_span_panels()), tr, 4.0)
            .unwrap()
            .drag_coefficient(&mesh.vertices, &vf)
            .unwrap()
    };
    let factor = 1.34 * 0.074f64.powf(0.18);
    assert!((factor - 0.8387).abs() < 1e-4, "{factor}");
    let (raymer, none) = (cd(FormFactorMach::Raymer), cd(FormFactorMach::None));
    assert!(
        (none * factor / raymer - 1.0).abs() < 1e-14,
        "{none} {raymer}"
    );
}

/// ∂C_D,v/∂X and ∂C_D,v/∂U against central differences (steps 1e-6 m and 1e-3 m/s;
/// tolerance 1e-6 relative, floor 1e-6 × the largest vertex entry) for the cambered,
/// twisted, tapered, dihedral wing, half and full span, transition at 10 %, fully turbulent
/// and fully laminar, with and without Raymer's Mach factor of the form factor.
#[test]
fn mesh_viscous_drag_gradient_matches_central_differences() {
    let w = wing(4, 3);
    for mesh in [w.half_mesh(), w.full_mesh()] {
        for (k, form_factor_mach) in [
            (0.1, FormFactorMach::Raymer),
            (0.0, FormFactorMach::Raymer),
            (1.0, FormFactorMach::Raymer),
            (0.1, FormFactorMach::None),
        ] {
            let tr = SkinFriction {
                transition_x_over_c: k,
                form_factor_mach,
            };
            let visc =
                MeshViscousDrag::new(&mesh, sections(mesh.n_span_panels()), tr, 4.0).unwrap();
            let vf = viscous_flow();
            let x = &mesh.vertices;
            let g = visc.drag_coefficient_gradient(x, &vf).unwrap();
            let cd = |x: &[Vec3], f: &ViscousFlow| visc.drag_coefficient(x, f).unwrap();
            let h = 1e-6;
            let xmax = max_abs(g.vertices.iter().map(|v| v.amax()));
            for v in 0..x.len() {
                for c in 0..3 {
                    let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
                    xp[v][c] += h;
                    xm[v][c] -= h;
                    let fd = (cd(&xp, &vf) - cd(&xm, &vf)) / (2.0 * h);
                    let a = g.vertices[v][c];
                    assert!(
                        (a - fd).abs() <= 1e-6 * fd.abs().max(xmax),
                        "k {k} dX[{v}][{c}]: {a} vs {fd}"
                    );
                }
            }
            let hu = 1e-3;
            let (mut fp, mut fm) = (vf, vf);
            fp.speed += hu;
            fm.speed -= hu;
            let fd = (cd(x, &fp) - cd(x, &fm)) / (2.0 * hu);
            assert!(
                (g.speed - fd).abs() <= 1e-6 * fd.abs(),
                "k {k} dU: {} vs {fd}",
                g.speed
            );
        }
    }
}

/// ψᵀ J of the row-wise Jacobians (`FlowGradient::weighted_sum`) equals the one-sweep VJPs with the same seeds (the rows are
/// the same reverse sweep with a unit seed, so only the summation order differs: 1e-12 of the
/// largest entry), for the residual and both force models, half and full span.
#[test]
fn row_jacobians_contract_to_the_vjps() {
    fn assert_same(a: &FlowGradient, b: &FlowGradient, what: &str) {
        let scale = max_abs(
            b.gamma
                .iter()
                .copied()
                .chain(b.vertices.iter().flat_map(|v| [v.x, v.y, v.z]))
                .chain([b.alpha, b.speed]),
        );
        let err = max_abs(
            a.gamma
                .iter()
                .zip(&b.gamma)
                .map(|(x, y)| x - y)
                .chain(
                    a.vertices
                        .iter()
                        .zip(&b.vertices)
                        .flat_map(|(x, y)| [x.x - y.x, x.y - y.y, x.z - y.z]),
                )
                .chain([a.alpha - b.alpha, a.speed - b.speed]),
        );
        assert!(err <= 1e-12 * scale, "{what}: {err:e} of {scale:e}");
    }
    for mesh in fd_meshes() {
        let f = flow_m03();
        let model = VlmResidual::new(&mesh).unwrap();
        let n = model.n_panels();
        let x = &mesh.vertices;
        let gamma = test_gamma(n);
        let psi: Vec<f64> = (0..n).map(|k| pseudo_random(k + 100) - 0.5).collect();
        let rows = model.tangency_residual_jacobian(x, &gamma, &f).unwrap();
        assert_eq!(rows.len(), n);
        let vjp = model.tangency_residual_vjp(x, &gamma, &f, &psi).unwrap();
        assert_same(
            &FlowGradient::weighted_sum(&rows, |r| psi[r]).unwrap(),
            &vjp,
            "residual",
        );
        let w = test_weights(n);
        for force_model in [ForceModel::KuttaJoukowski, ForceModel::FreeStream] {
            let rows = model.forces_jacobian(x, &gamma, &f, force_model).unwrap();
            assert_eq!(rows.len(), 3 * n);
            let vjp = model.forces_vjp(x, &gamma, &f, force_model, &w).unwrap();
            assert_same(
                &FlowGradient::weighted_sum(&rows, |r| w[r / 3][r % 3]).unwrap(),
                &vjp,
                &format!("{force_model:?} forces"),
            );
        }
    }
}
