//! Unit tests of the residual model: the first slice's checks and the kernels.

use super::*;
use crate::FreeStream;
use crate::vlm::{VlmSettings, VortexLatticeSolver};

/// A swept, dihedral, twisted, cambered 4 × 5-node half wing (x downstream, y to the tip).
fn mesh(symmetric: bool) -> SurfaceMesh {
    let (nc, ns) = (4, 5);
    let mut vertices = Vec::new();
    for i in 0..nc {
        for j in 0..ns {
            let y = 0.1 + j as f64 * 0.9;
            let xi = i as f64 / (nc - 1) as f64;
            let chord = 1.0 - 0.08 * j as f64;
            let twist = 0.04 - 0.02 * j as f64;
            vertices.push(Vec3::new(
                0.2 * y + xi * chord,
                y,
                0.08 * y - twist * xi * chord + 0.05 * xi * (1.0 - xi),
            ));
        }
    }
    SurfaceMesh {
        name: "wing".into(),
        vertices,
        n_chord_nodes: nc,
        n_span_nodes: ns,
        symmetric,
    }
}

fn flow() -> ResidualFlow {
    ResidualFlow {
        speed: 20.0,
        alpha: 0.07,
        density: 1.2,
    }
}

fn dense_solve(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let m = nalgebra::DMatrix::from_row_slice(n, n, a);
    m.lu()
        .solve(&nalgebra::DVector::from_column_slice(b))
        .unwrap()
        .as_slice()
        .to_vec()
}

/// Γ from A Γ = −n·V∞ of this model (the production matrix, factorised by nalgebra here)
/// equals the production solver's Γ at M = 0 (round-off of two LUs; tolerance 1e-10 relative
/// to max|Γ|).
#[test]
fn residual_model_reproduces_production_circulations() {
    for symmetric in [true, false] {
        let m = mesh(symmetric);
        let model = VlmResidual::new(&m).unwrap();
        let f = flow();
        let a = model.aic(&m.vertices, &f).unwrap();
        let zero = vec![0.0; model.n_panels()];
        let b: Vec<f64> = model
            .residual(&m.vertices, &zero, &f)
            .unwrap()
            .iter()
            .map(|r| -r)
            .collect();
        let gamma = dense_solve(&a, &b);
        let fs = FreeStream::from_angles(f.speed, f.alpha, 0.0, f.density, 0.0);
        let sol = VortexLatticeSolver::new(VlmSettings::default())
            .solve(std::slice::from_ref(&m), &fs)
            .unwrap();
        let prod = &sol.surfaces[0].gamma;
        let scale = prod.iter().fold(0.0f64, |s, g| s.max(g.abs()));
        for (g, p) in gamma.iter().zip(prod) {
            assert!((g - p).abs() < 1e-10 * scale, "sym {symmetric}: {g} vs {p}");
        }
        let r = model.residual(&m.vertices, &gamma, &f).unwrap();
        assert!(r.iter().all(|r| r.abs() < 1e-12 * f.speed));
    }
}

fn pseudo_random(k: usize) -> f64 {
    ((k as f64 * 12.9898 + 1.0).sin() * 43758.5453).fract()
}

fn check(analytic: f64, fd: f64, floor: f64, what: &str) {
    let err = (analytic - fd).abs();
    assert!(
        err <= 1e-6 * fd.abs().max(floor),
        "{what}: analytic {analytic} vs FD {fd}"
    );
}

/// ψᵀ ∂R_a/∂(Γ, X, α) against central differences of ψᵀ R_a. Step 1e-6 m (1e-6 rad):
/// truncation O(h²) ~ 1e-12, rounding ~1e-16 |ψᵀR|/h ~ 1e-10 of the scale; tolerance 1e-6
/// relative with an absolute floor of 1e-6 × the largest component of the block.
#[test]
fn residual_vjp_matches_central_differences() {
    for symmetric in [true, false] {
        let m = mesh(symmetric);
        let model = VlmResidual::new(&m).unwrap();
        let f = flow();
        let n = model.n_panels();
        let gamma: Vec<f64> = (0..n).map(|k| 2.0 + pseudo_random(k)).collect();
        let psi: Vec<f64> = (0..n).map(|k| pseudo_random(k + 100) - 0.5).collect();
        let obj = |x: &[Vec3], g: &[f64], f: &ResidualFlow| -> f64 {
            let r = model.residual(x, g, f).unwrap();
            r.iter().zip(&psi).map(|(r, p)| r * p).sum()
        };
        let grad = model.residual_vjp(&m.vertices, &gamma, &f, &psi).unwrap();
        let h = 1e-6;
        let gmax = grad.gamma.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for k in 0..n {
            let (mut gp, mut gm) = (gamma.clone(), gamma.clone());
            gp[k] += h;
            gm[k] -= h;
            let fd = (obj(&m.vertices, &gp, &f) - obj(&m.vertices, &gm, &f)) / (2.0 * h);
            check(grad.gamma[k], fd, gmax, "dGamma");
        }
        let xmax = grad.vertices.iter().fold(0.0f64, |s, v| s.max(v.amax()));
        for v in 0..model.n_vertices() {
            for c in 0..3 {
                let (mut xp, mut xm) = (m.vertices.clone(), m.vertices.clone());
                xp[v][c] += h;
                xm[v][c] -= h;
                let fd = (obj(&xp, &gamma, &f) - obj(&xm, &gamma, &f)) / (2.0 * h);
                check(grad.vertices[v][c], fd, xmax, "dX");
            }
        }
        let (mut fp, mut fm) = (f, f);
        fp.alpha += h;
        fm.alpha -= h;
        let fd = (obj(&m.vertices, &gamma, &fp) - obj(&m.vertices, &gamma, &fm)) / (2.0 * h);
        check(grad.alpha, fd, 1e-9, "dalpha");
    }
}

/// Gradients of Σ w·f and of the lift against central differences (the forces are
/// bilinear in Γ and X, so central differences are exact up to rounding ~1e-10).
#[test]
fn force_and_lift_gradients_match_central_differences() {
    let m = mesh(true);
    let model = VlmResidual::new(&m).unwrap();
    let f = flow();
    let n = model.n_panels();
    let gamma: Vec<f64> = (0..n).map(|k| 2.0 + pseudo_random(k)).collect();
    let w: Vec<Vec3> = (0..n)
        .map(|k| {
            Vec3::new(
                pseudo_random(3 * k),
                pseudo_random(3 * k + 1),
                pseudo_random(3 * k + 2),
            )
        })
        .collect();
    let wf = |x: &[Vec3], g: &[f64], f: &ResidualFlow| -> f64 {
        let forces = model.panel_forces(x, g, f).unwrap();
        forces.iter().zip(&w).map(|(a, b)| a.dot(b)).sum()
    };
    let lift = |x: &[Vec3], g: &[f64], f: &ResidualFlow| model.lift(x, g, f).unwrap();
    let h = 1e-6;
    type Scalar<'a> = &'a dyn Fn(&[Vec3], &[f64], &ResidualFlow) -> f64;
    let cases: [(Scalar, VlmGradient); 2] = [
        (&wf, model.force_vjp(&m.vertices, &gamma, &f, &w).unwrap()),
        (&lift, model.lift_gradient(&m.vertices, &gamma, &f).unwrap()),
    ];
    for (func, grad) in cases {
        let gmax = grad.gamma.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for k in 0..n {
            let (mut gp, mut gm) = (gamma.clone(), gamma.clone());
            gp[k] += h;
            gm[k] -= h;
            let fd = (func(&m.vertices, &gp, &f) - func(&m.vertices, &gm, &f)) / (2.0 * h);
            check(grad.gamma[k], fd, gmax, "force dGamma");
        }
        let xmax = grad.vertices.iter().fold(0.0f64, |s, v| s.max(v.amax()));
        for v in 0..model.n_vertices() {
            for c in 0..3 {
                let (mut xp, mut xm) = (m.vertices.clone(), m.vertices.clone());
                xp[v][c] += h;
                xm[v][c] -= h;
                let fd = (func(&xp, &gamma, &f) - func(&xm, &gamma, &f)) / (2.0 * h);
                check(grad.vertices[v][c], fd, xmax, "force dX");
            }
        }
        let (mut fp, mut fm) = (f, f);
        fp.alpha += h;
        fm.alpha -= h;
        let fd = (func(&m.vertices, &gamma, &fp) - func(&m.vertices, &gamma, &fm)) / (2.0 * h);
        // ∂L/∂α of the free-stream force is nearly zero (f ⊥ V∞ rotates with L̂); the FD
        // rounding is ~1e-16 |F|/h = 1e-10 |F|, hence the floor 1e-3 |F| (error ≤ 1e-9 |F|).
        let scale = func(&m.vertices, &gamma, &f).abs();
        check(grad.alpha, fd, 1e-3 * scale, "force dalpha");
    }
}

#[test]
fn bad_input_is_an_error() {
    let m = mesh(true);
    let model = VlmResidual::new(&m).unwrap();
    let mut f = flow();
    f.speed = -1.0;
    assert!(matches!(
        model.aic(&m.vertices, &f),
        Err(AeroError::OutOfRange { .. })
    ));
    assert!(
        model
            .residual(&m.vertices[1..], &[0.0; 12], &flow())
            .is_err()
    );
}

/// On the extension of a segment's line the velocity is zero and the kernel's first-order
/// branch gives ∂(w·v)/∂(P, A, B); central differences of the regular formula at offsets
/// h = 1e-4 off the line agree (truncation O(h²) ≈ 1e-8, cancellation in D ≈ 1e-16/h² ≈ 1e-8;
/// tolerance 1e-6 relative to the largest component).
#[test]
fn segment_kernel_gradient_on_the_line_extension_matches_central_differences() {
    let a = Vec3::new(0.0, 0.3, 0.1);
    let b = Vec3::new(0.2, 1.3, 0.0);
    let w = Vec3::new(0.3, -0.7, 0.5);
    for t in [1.7, -0.6] {
        // P = A + t (B − A), outside the segment.
        let p = a + (b - a) * t;
        let value = |p: Vec3, a: Vec3, b: Vec3| {
            let (r1, r2) = (p - a, p - b);
            w.dot(&segment_kernel(&Relative::new(r1), &Relative::new(r2)).v)
        };
        let (r1, r2) = (p - a, p - b);
        let k = segment_kernel(&Relative::new(r1), &Relative::new(r2));
        let v = k.v;
        let (g1, g2) = k.apply(w);
        assert_eq!(v, Vec3::zeros());
        let scale = (g1 + g2).amax().max(g1.amax()).max(g2.amax());
        assert!(scale > 0.1, "the gradient on the line is not zero: {scale}");
        let h = 1e-4;
        for c in 0..3 {
            let mut e = Vec3::zeros();
            e[c] = h;
            let fd_p = (value(p + e, a, b) - value(p - e, a, b)) / (2.0 * h);
            let fd_a = (value(p, a + e, b) - value(p, a - e, b)) / (2.0 * h);
            let fd_b = (value(p, a, b + e) - value(p, a, b - e)) / (2.0 * h);
            for (an, fd, what) in [
                (g1[c] + g2[c], fd_p, "P"),
                (-g1[c], fd_a, "A"),
                (-g2[c], fd_b, "B"),
            ] {
                assert!(
                    (an - fd).abs() < 1e-6 * scale,
                    "t {t} {what}[{c}]: {an} vs {fd}"
                );
            }
        }
    }
}

/// A flat, straight, untwisted rectangular wing: every bound midpoint lies on the extension of
/// its row's other bound segments, so the sweep's on-line lanes are exercised.
fn flat_mesh(symmetric: bool) -> SurfaceMesh {
    let (nc, ns) = (3, 7);
    let mut vertices = Vec::new();
    for i in 0..nc {
        for j in 0..ns {
            vertices.push(Vec3::new(0.5 * i as f64, 0.2 + 0.6 * j as f64, 0.0));
        }
    }
    SurfaceMesh {
        name: "flat".into(),
        vertices,
        n_chord_nodes: nc,
        n_span_nodes: ns,
        symmetric,
    }
}

/// Every seed a sweep writes, as one list of f64.
fn seed_bits(s: &Seeds, p_bar: Vec3, v: Vec3) -> Vec<f64> {
    let mut out = Vec::new();
    for part in [
        &s.span, &s.chord, &s.leg, &s.ring_sx, &s.ring_sy, &s.ring_sz,
    ] {
        out.extend_from_slice(part);
    }
    out.extend([
        s.wake.x, s.wake.y, s.wake.z, p_bar.x, p_bar.y, p_bar.z, v.x, v.y, v.z,
    ]);
    out
}

/// The reverse sweep of every build this CPU runs (the dispatched one among them) gives the
/// bits of the portable build, for three seeds at once, at collocation points and at bound
/// midpoints (own segment left out), on a swept, cambered, mirrored wing and on a flat
/// straight one (on-line lanes), including a row whose length is not a multiple of the lane
/// count.
#[test]
fn sweeps_of_every_build_equal_the_portable_build_bit_for_bit() {
    use crate::vlm::aic::{KernelBuild, assert_same_bits, builds_under_test};
    let builds = builds_under_test("residual sweep");
    let compressible = CompressibleFlow::from(flow());
    for m in [mesh(true), mesh(false), flat_mesh(true)] {
        let model = VlmResidual::new(&m).unwrap();
        let g = model.geometry(&m.vertices, &compressible);
        let n = model.n_panels();
        let gamma: Vec<f64> = (0..n).map(|k| 0.3 + 0.1 * (k as f64).sin()).collect();
        let st = model.strengths(&gamma);
        let w = [
            Vec3::new(0.3, -0.2, 1.0),
            Vec3::new(-1.0, 0.5, 0.2),
            Vec3::new(0.1, 0.9, -0.4),
        ];
        for k in 0..n {
            for (point, skip) in [(g.colloc_s[k], None), (g.mid_s[k], Some(k))] {
                let run = |build: KernelBuild| {
                    let mut s: [Seeds; 3] =
                        std::array::from_fn(|_| Seeds::zeros(n, g.ring.len(), m.n_span_nodes));
                    let mut p_bar = [Vec3::zeros(); 3];
                    // SAFETY: `builds_under_test` lists only builds this CPU runs.
                    let v = unsafe {
                        model.sweep_in(build, &g, &st, point, w, skip, &mut s, &mut p_bar)
                    };
                    (0..3)
                        .flat_map(|r| seed_bits(&s[r], p_bar[r], v))
                        .collect::<Vec<_>>()
                };
                let portable = run(KernelBuild::Baseline);
                assert!(portable.iter().any(|x| *x != 0.0));
                for &build in &builds {
                    assert_same_bits(
                        &run(build),
                        &portable,
                        &format!("{build:?} sweep, mesh {}, point {k}, skip {skip:?}", m.name),
                    );
                }
            }
        }
    }
}
