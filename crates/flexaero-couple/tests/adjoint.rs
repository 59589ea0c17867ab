//! Coupled-adjoint total derivatives against central differences of the converged coupled
//! solution of the same residual, for every function and every kind of design input: angle of
//! attack, speed, element wall thickness, twist control points and taper (the last two move
//! the mesh, the beam nodes and the spar radii together).

use flexaero_aero::viscous::{FormFactorMach, MeshViscousDrag, SkinFriction, StripSection};
use flexaero_core::Vec3;
use flexaero_core::bspline::BSpline;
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

/// The adjoint work (Gauss–Seidel iterations, aerodynamic and structural solves, reverse
/// sweeps) is that of one adjoint solve whatever the number of thickness B-spline control
/// points: dF/dc = Bᵀ dF/dt is a product with the basis matrix. Same counts for 5 and 200.
#[test]
fn adjoint_cost_does_not_grow_with_the_number_of_design_variables() {
    for (r, x0) in operators() {
        adjoint_cost_is_flat(&r, &x0);
    }
}

fn adjoint_cost_is_flat(r: &CoupledResidual, x0: &DesignInputs) {
    let state = r.solve(x0).unwrap();
    let mid: Vec<f64> = (0..T0.len())
        .map(|e| {
            let [a, b] = r.beam.elements[e].nodes;
            0.5 * (r.beam.nodes[a].y + r.beam.nodes[b].y).abs() / 5.0
        })
        .collect();
    let mut counts = Vec::new();
    for n_cp in [5, 200] {
        let basis = BSpline::new(n_cp, 3).unwrap().basis_matrix(&mid);
        let d = r
            .total_derivatives(AdjointFunction::TipDeflection, x0, &state)
            .unwrap();
        let grad_cp: Vec<f64> = (0..n_cp)
            .map(|c| (0..T0.len()).map(|e| basis[(e, c)] * d.thickness[e]).sum())
            .collect();
        assert_eq!(grad_cp.len(), n_cp);
        // Partition of unity of the B-spline basis: Σ_c dF/dc = Σ_e dF/dt_e.
        let total: f64 = d.thickness.iter().sum();
        let sum: f64 = grad_cp.iter().sum();
        assert!((sum - total).abs() <= 1e-12 * total.abs());
        counts.push(d.stats);
    }
    assert_eq!(counts[0], counts[1]);
    // One transposed aero solve and one beam solve per iteration; two reverse sweeps per
    // iteration without the dense Jacobians, none with them (built once per state).
    let s = counts[0];
    assert!(s.iterations > 0 && s.iterations < 200);
    assert_eq!(s.aero_solves, s.iterations);
    let dense = r.linearise(x0, &state).unwrap().is_dense();
    assert_eq!(s.reverse_sweeps, if dense { 0 } else { 2 * s.iterations });
    assert_eq!(s.structural_solves, s.iterations);
}
