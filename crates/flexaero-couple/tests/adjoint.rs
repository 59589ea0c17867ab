//! Coupled-adjoint total derivatives against central differences of the converged coupled
//! solution of the same residual, for every function and every kind of design input: angle of
//! attack, speed, element wall thickness, twist control points and taper (the last two move
//! the mesh, the beam nodes and the spar radii together).

use flexaero_aero::viscous::{FormFactorMach, MeshViscousDrag, SkinFriction, StripSection};
use flexaero_core::Vec3;
use flexaero_couple::adjoint::{AdjointFunction, CoupledResidual, DesignInputs, SparLine};
use flexaero_geom::{Spacing, SurfaceDefinition};
use flexaero_struct::beam::{BeamElement, Support};
use flexaero_struct::{BeamModel, IsotropicMaterial, TubeSection};

const TWIST: [f64; 4] = [0.03, 0.01, -0.01, -0.03];
const TAPER: f64 = 0.6;
const XI: f64 = 0.35;
const TC: f64 = 0.12;

fn definition(twist: &[f64], taper: f64) -> SurfaceDefinition {
    SurfaceDefinition {
        span: 10.0,
        root_chord: 1.0,
        taper,
        twist_control: twist.to_vec(),
        n_span_nodes: 6,
        n_chord_nodes: 3,
        span_spacing: Spacing::Uniform,
        symmetric: true,
        ..SurfaceDefinition::default()
    }
}

/// A 6 × 3-node half wing on an aluminium tube at 35 % chord (radius 6 % of the chord),
/// clamped at the root.
fn case() -> (CoupledResidual, DesignInputs) {
    let mesh = definition(&TWIST, TAPER).build().unwrap().mesh;
    let ns = mesh.n_span_nodes;
    let map = SparLine {
        n_chord_nodes: mesh.n_chord_nodes,
        n_span_nodes: ns,
        spar_chord_fraction: XI,
    };
    let nodes = map.nodes(&mesh.vertices);
    let radii = map.radii(&mesh.vertices, &vec![TC; ns - 1]);
    let material = IsotropicMaterial {
        youngs_modulus: 70e9,
        shear_modulus: 26e9,
        density: 2800.0,
        yield_stress: 300e6,
        safety_factor: 1.5,
    };
    let elements = (0..ns - 1)
        .map(|e| BeamElement {
            nodes: [e, e + 1],
            section: TubeSection {
                outer_radius: radii[e],
                wall_thickness: T0[e],
            },
            material,
            orientation: Vec3::new(0.0, 0.0, 1.0),
        })
        .collect();
    let beam = BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    };
    let mut r = CoupledResidual::new(
        &mesh,
        beam,
        XI,
        1.225,
        Vec3::new(0.0, 0.0, -9.80665),
        ns - 1,
    )
    .unwrap();
    // Prandtl–Glauert at M = U/a = 0.3, so the speed derivative includes dβ/dU.
    r.speed_of_sound = Some(25.0 / 0.3);
    let sections = vec![
        StripSection {
            thickness_to_chord: TC,
            max_thickness_position: 0.35,
        };
        ns - 1
    ];
    let viscous = MeshViscousDrag::new(
        &mesh,
        sections,
        SkinFriction {
            transition_x_over_c: 0.05,
            form_factor_mach: FormFactorMach::Raymer,
        },
        1.0,
    )
    .unwrap();
    r.viscous = Some((viscous, 1.789e-5));
    let inputs = r.inputs(&mesh.vertices, 3f64.to_radians(), 25.0);
    (r, inputs)
}

const T0: [f64; 5] = [0.004, 0.0035, 0.003, 0.0025, 0.002];

const FUNCTIONS: [AdjointFunction; 6] = [
    AdjointFunction::Lift,
    AdjointFunction::InducedDrag,
    AdjointFunction::ViscousDrag,
    AdjointFunction::TipDeflection,
    AdjointFunction::Mass,
    AdjointFunction::Failure,
];

fn value(r: &CoupledResidual, inputs: &DesignInputs, f: AdjointFunction) -> f64 {
    let s = r.solve(inputs).unwrap();
    assert!(s.status.is_converged(), "{}", s.status.describe());
    r.function(f, inputs, &s).unwrap()
}

/// |adjoint − FD| ≤ 1e-5 |FD| + floor: the coupled solution is converged to 1e-12, so the FD
/// rounding is ~1e-12 |F|/h, and the central-difference truncation O(h²) is below 1e-10
/// relative.
fn assert_close(adjoint: f64, fd: f64, floor: f64, what: &str) {
    assert!(
        (adjoint - fd).abs() <= 1e-5 * fd.abs() + floor,
        "{what}: adjoint {adjoint:e} vs FD {fd:e}"
    );
}

fn central(
    r: &CoupledResidual,
    f: AdjointFunction,
    h: f64,
    make: impl Fn(f64) -> DesignInputs,
) -> f64 {
    (value(r, &make(h), f) - value(r, &make(-h), f)) / (2.0 * h)
}

/// Both adjoint operators: dense row-wise Jacobians (the default on this mesh) and reverse
/// sweeps in every iteration.
fn operators() -> [(CoupledResidual, DesignInputs); 2] {
    let (dense, x0) = case();
    let mut sweeps = dense.clone();
    sweeps.dense_jacobian_max_panels = 0;
    [(dense, x0.clone()), (sweeps, x0)]
}

#[test]
fn coupled_adjoint_total_derivatives_match_central_differences() {
    for (r, x0) in operators() {
        total_derivatives_match_central_differences(&r, &x0);
    }
}

fn total_derivatives_match_central_differences(r: &CoupledResidual, x0: &DesignInputs) {
    let (r, x0) = (r.clone(), x0.clone());
    let state = r.solve(&x0).unwrap();
    assert!(state.status.is_converged());
    // The wing bends up under lift: a non-trivial coupled state.
    assert!(state.displacement.translation[r.tip_node].z > 0.01);
    let sens = definition(&TWIST, TAPER).mesh_sensitivities().unwrap();
    for f in FUNCTIONS {
        let f0 = r.function(f, &x0, &state).unwrap().abs();
        let d = r.total_derivatives(f, &x0, &state).unwrap();
        let floor = |h: f64| 1e-11 * f0.max(1e-3) / h;
        let h = 1e-6;
        let fd = central(&r, f, h, |s| DesignInputs {
            alpha: x0.alpha + s,
            ..x0.clone()
        });
        assert_close(d.alpha, fd, floor(h), &format!("{f:?} / alpha"));
        let h = 1e-5;
        let fd = central(&r, f, h, |s| DesignInputs {
            speed: x0.speed + s,
            ..x0.clone()
        });
        assert_close(d.speed, fd, floor(h), &format!("{f:?} / speed"));
        let h = 1e-7;
        for e in 0..T0.len() {
            let fd = central(&r, f, h, |s| {
                let mut x = x0.clone();
                x.thickness[e] += s;
                x
            });
            assert_close(d.thickness[e], fd, floor(h), &format!("{f:?} / t[{e}]"));
        }
        let h = 1e-6;
        for (k, dx) in sens.twist_control.iter().enumerate() {
            let fd = central(&r, f, h, |s| {
                let mut w = TWIST;
                w[k] += s;
                DesignInputs {
                    base: definition(&w, TAPER).build().unwrap().mesh.vertices,
                    ..x0.clone()
                }
            });
            assert_close(
                d.chain_vertices(dx),
                fd,
                floor(h),
                &format!("{f:?} / twist[{k}]"),
            );
        }
        let fd = central(&r, f, h, |s| DesignInputs {
            base: definition(&TWIST, TAPER + s).build().unwrap().mesh.vertices,
            ..x0.clone()
        });
        assert_close(
            d.chain_vertices(&sens.taper),
            fd,
            floor(h),
            &format!("{f:?} / taper"),
        );
    }
}

/// The direct and the iterative adjoint operators solve the same linear system: their total
/// derivatives agree to the iterative solve's tolerance (1e-12 relative change; bound 1e-8
/// relative to the largest component). Their counted work is what each does: the direct
/// operator two transposed aerodynamic solves, one beam solve and three dense Jacobian
/// products per function (its rows, factorisations and 6 n_nodes structural columns counted
/// once in the linearisation); the iterative one, per Gauss–Seidel iteration, one transposed
/// aerodynamic solve, one beam solve and two reverse sweeps, plus a final consistent pass.
#[test]
fn direct_and_iterative_adjoints_agree_and_count_their_work() {
    let [(direct, x0), (iterative, _)] = operators();
    let state = direct.solve(&x0).unwrap();
    let lin_direct = direct.linearise(&x0, &state).unwrap();
    let lin_iterative = iterative.linearise(&x0, &state).unwrap();
    assert!(lin_direct.is_direct() && !lin_iterative.is_direct());
    let n = direct.aero_panels();
    let n_dof = 6 * state.beam.nodes.len();
    assert_eq!(lin_direct.stats.jacobian_rows, 4 * n);
    assert_eq!(lin_direct.stats.factorisations, 3);
    assert_eq!(lin_direct.stats.aero_solves, n_dof);
    assert_eq!(lin_direct.stats.structural_solves, n_dof);
    assert_eq!(lin_iterative.stats.jacobian_rows, 0);
    assert_eq!(lin_iterative.stats.factorisations, 2);
    for f in FUNCTIONS {
        let a = direct
            .total_derivatives_with(f, &x0, &state, &lin_direct)
            .unwrap();
        let b = iterative
            .total_derivatives_with(f, &x0, &state, &lin_iterative)
            .unwrap();
        assert!(a.status.is_converged() && b.status.is_converged());
        let all = |d: &flexaero_couple::adjoint::TotalDerivatives| {
            let mut v = vec![d.alpha, d.speed];
            v.extend(&d.thickness);
            v.extend(d.base_vertices.iter().flat_map(|p| [p.x, p.y, p.z]));
            v
        };
        let (va, vb) = (all(&a), all(&b));
        let scale = va.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for (x, y) in va.iter().zip(&vb) {
            assert!(
                (x - y).abs() <= 1e-8 * scale,
                "{f:?}: direct {x:e} vs iterative {y:e}"
            );
        }
        // The lift's own partials are one more product with the force rows (direct) or one
        // more reverse sweep (iterative).
        let lift = usize::from(f == AdjointFunction::Lift);
        let s = a.stats;
        assert_eq!(
            (
                s.iterations,
                s.aero_solves,
                s.structural_solves,
                s.jacobian_products
            ),
            (0, 2, 1, 3 + lift),
            "{f:?}"
        );
        assert_eq!(s.reverse_sweeps, 0);
        let s = b.stats;
        assert!(s.iterations > 0 && s.iterations < 200, "{f:?}: {s:?}");
        assert_eq!(s.aero_solves, s.iterations + 1);
        assert_eq!(s.structural_solves, s.iterations);
        assert_eq!(s.reverse_sweeps, 2 * (s.iterations + 1) + lift);
        assert_eq!(s.jacobian_products, 0);
    }
}
