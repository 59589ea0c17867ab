//! Unit tests of the partials: the thickness slice and the kernels of the geometric partials.

use super::*;
use crate::beam::{BeamElement, Support, assemble_stiffness_dense};
use crate::{IsotropicMaterial, TubeSection};

fn model() -> BeamModel {
    let nodes: Vec<Vec3> = (0..5)
        .map(|j| Vec3::new(0.1 * j as f64, 1.2 * j as f64, 0.05 * j as f64))
        .collect();
    let material = IsotropicMaterial {
        youngs_modulus: 70e9,
        shear_modulus: 26e9,
        density: 2800.0,
        yield_stress: 300e6,
        safety_factor: 1.5,
    };
    let elements = (0..4)
        .map(|e| BeamElement {
            nodes: [e, e + 1],
            section: TubeSection {
                outer_radius: 0.05 - 0.005 * e as f64,
                wall_thickness: 0.004 + 0.001 * e as f64,
            },
            material,
            orientation: Vec3::new(0.0, 0.0, 1.0),
        })
        .collect();
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

fn field(seed: f64, n: usize) -> NodalDisplacements {
    let r = |k: usize| ((k as f64 * 7.31 + seed).sin() * 1e3).fract();
    NodalDisplacements {
        translation: (0..n)
            .map(|i| Vec3::new(r(6 * i), r(6 * i + 1), r(6 * i + 2)))
            .collect(),
        rotation: (0..n)
            .map(|i| Vec3::new(r(6 * i + 3), r(6 * i + 4), r(6 * i + 5)))
            .collect(),
    }
}

/// ψᵀ ∂(K u)/∂t, ∂m/∂t and ψᵀ ∂W/∂t against central differences with h = 1e-7 m.
/// K, m and W are polynomials of degree ≤ 4 in t, so the truncation error is
/// O(h²) relative ~1e-10; tolerance 1e-6 relative.
#[test]
fn thickness_partials_match_central_differences() {
    let m = model();
    let n = m.nodes.len();
    let (u, psi) = (field(1.0, n), field(2.0, n));
    let flat = |d: &NodalDisplacements| {
        let mut v = vec![0.0; 6 * n];
        for i in 0..n {
            for c in 0..3 {
                v[6 * i + c] = d.translation[i][c];
                v[6 * i + 3 + c] = d.rotation[i][c];
            }
        }
        v
    };
    let (uf, pf) = (flat(&u), flat(&psi));
    let psi_ku = |m: &BeamModel| {
        let k = assemble_stiffness_dense(m);
        let mut s = 0.0;
        for i in 0..6 * n {
            for j in 0..6 * n {
                s += pf[i] * k[(i, j)] * uf[j];
            }
        }
        s
    };
    let a = Vec3::new(0.0, 0.0, -9.80665);
    let psi_loads = NodalLoads {
        force: psi.translation.clone(),
        moment: psi.rotation.clone(),
    };
    let psi_w = |m: &BeamModel| {
        let w = m.gravity_loads(a);
        w.force
            .iter()
            .zip(&psi_loads.force)
            .map(|(f, p)| f.dot(p))
            .sum::<f64>()
    };
    let dku = stiffness_thickness_vjp(&m, &u, &psi).unwrap();
    let dm = mass_thickness_gradient(&m);
    let dw = gravity_loads_thickness_vjp(&m, a, &psi_loads);
    let h = 1e-7;
    for e in 0..m.elements.len() {
        let (mut mp, mut mm) = (m.clone(), m.clone());
        mp.elements[e].section.wall_thickness += h;
        mm.elements[e].section.wall_thickness -= h;
        let fd_ku = (psi_ku(&mp) - psi_ku(&mm)) / (2.0 * h);
        let fd_m = (mp.mass() - mm.mass()) / (2.0 * h);
        let fd_w = (psi_w(&mp) - psi_w(&mm)) / (2.0 * h);
        assert!(
            (dku[e] - fd_ku).abs() < 1e-6 * fd_ku.abs(),
            "{} vs {fd_ku}",
            dku[e]
        );
        assert!(
            (dm[e] - fd_m).abs() < 1e-6 * fd_m.abs(),
            "{} vs {fd_m}",
            dm[e]
        );
        assert!(
            (dw[e] - fd_w).abs() < 1e-6 * fd_w.abs(),
            "{} vs {fd_w}",
            dw[e]
        );
    }
}

#[test]
fn bad_element_index_is_an_error() {
    assert!(element_stiffness_thickness_derivative(&model(), 9).is_err());
}

/// ∂k/∂L against central differences of [`element_stiffness_local`]: every entry is c L⁻ᵖ,
/// smooth; h = 1e-6 L gives O(h²) truncation ~1e-12 relative, rounding ~1e-10 of the largest
/// entry, so 1e-7 × max |entry| per entry.
#[test]
fn length_derivative_of_local_stiffness_matches_central_differences() {
    let (l, ea, gj, eiy, eiz) = (0.7, 3.1e7, 2.2e4, 4.5e4, 5.3e4);
    let dk = element_stiffness_local_length_derivative(l, ea, gj, eiy, eiz);
    let h = 1e-6 * l;
    let fd = (element_stiffness_local(l + h, ea, gj, eiy, eiz)
        - element_stiffness_local(l - h, ea, gj, eiy, eiz))
        / (2.0 * h);
    let scale = fd.amax();
    assert!((dk - fd).amax() <= 1e-7 * scale, "{}", (dk - fd).amax());
    // Every non-zero pattern entry is present: the same sparsity as k.
    let k = element_stiffness_local(l, ea, gj, eiy, eiz);
    for i in 0..12 {
        for j in 0..12 {
            assert_eq!(k[(i, j)] == 0.0, dk[(i, j)] == 0.0, "entry ({i}, {j})");
        }
    }
}

/// The stiffness contractions aᵀ k(L; eᵢ) b equal the explicit products with the unit
/// stiffnesses, to rounding (1e-13 relative).
#[test]
fn stiffness_contractions_equal_explicit_products() {
    let a = frame::Vector12::from_fn(|i, _| (1.3 * i as f64 + 0.4).sin());
    let b = frame::Vector12::from_fn(|i, _| (0.7 * i as f64 - 1.1).cos());
    let l = 0.83;
    let c = frame::stiffness_contractions(l, &a, &b);
    let units = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for (i, s) in units.iter().enumerate() {
        let exact = a.dot(&(element_stiffness_local(l, s[0], s[1], s[2], s[3]) * b));
        assert!(
            (c[i] - exact).abs() <= 1e-13 * exact.abs().max(1.0),
            "{i}: {} vs {exact}",
            c[i]
        );
    }
}

/// The reverse product of the frame against central differences of ⟨G, Λ(d)⟩ + g_L L(d):
/// smooth in d away from o ∥ d; h = 1e-6 gives ~1e-12 truncation; 1e-8 absolute on O(1)
/// values.
#[test]
fn frame_vjp_matches_central_differences_of_the_rotation() {
    let x0 = Vec3::new(0.3, -0.2, 0.1);
    let x1 = Vec3::new(1.1, 0.4, -0.5);
    let o = Vec3::new(0.2, 0.5, 1.0);
    let g = nalgebra::Matrix3::new(0.3, -1.2, 0.7, 2.0, 0.1, -0.4, -0.8, 0.9, 1.5);
    let g_length = -0.6;
    let f = |x1: &Vec3| {
        let r = crate::beam::element_rotation(&x0, x1, &o).unwrap();
        g.component_mul(&r).sum() + g_length * (x1 - x0).norm()
    };
    let frame = frame::ElementFrame::new(&x0, &x1, &o).unwrap();
    assert!(
        (frame.rotation() - crate::beam::element_rotation(&x0, &x1, &o).unwrap()).amax() == 0.0
    );
    let dd = frame.vjp(&g, g_length);
    let h = 1e-6;
    for c in 0..3 {
        let (mut p, mut m) = (x1, x1);
        p[c] += h;
        m[c] -= h;
        let fd = (f(&p) - f(&m)) / (2.0 * h);
        assert!((dd[c] - fd).abs() < 1e-8, "{c}: {} vs {fd}", dd[c]);
    }
}

/// For a tube (I_y = I_z) the global element stiffness and the stresses do not depend on the
/// orientation vector (a rotation of the local frame about the axis): changing it changes K
/// and every stress by rounding only (1e-12 relative). This is why the node-position partials
/// may hold the orientation vector fixed.
#[test]
fn tube_stiffness_and_stresses_are_invariant_to_the_orientation_vector() {
    let m = model();
    let mut rotated = m.clone();
    for (e, el) in rotated.elements.iter_mut().enumerate() {
        el.orientation = Vec3::new(1.0, 0.3 * e as f64, 0.2);
    }
    let (k0, k1) = (
        assemble_stiffness_dense(&m),
        assemble_stiffness_dense(&rotated),
    );
    let n = k0.nrows();
    let mut scale: f64 = 0.0;
    let mut diff: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            scale = scale.max(k0[(i, j)].abs());
            diff = diff.max((k0[(i, j)] - k1[(i, j)]).abs());
        }
    }
    assert!(diff <= 1e-12 * scale, "{diff} vs {scale}");
    let u = field(3.0, m.nodes.len());
    let (s0, s1) = (
        crate::element_stresses(&m, &u),
        crate::element_stresses(&rotated, &u),
    );
    for (a, b) in s0.iter().zip(&s1) {
        for k in 0..2 {
            for (x, y) in [
                (a.von_mises[k], b.von_mises[k]),
                (a.axial[k], b.axial[k]),
                (a.bending[k], b.bending[k]),
                (a.torsional_shear[k], b.torsional_shear[k]),
            ] {
                assert!((x - y).abs() <= 1e-12 * a.von_mises[k], "{x} vs {y}");
            }
        }
    }
}
