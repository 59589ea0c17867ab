//! Closed-form panel influence against numerical quadrature and finite differences.

use flexaero_aero::panel::influence::{PanelFrame, doublet_velocity, potentials, source_velocity};
use flexaero_core::Vec3;

fn panel() -> PanelFrame {
    // A planar, non-symmetric quadrilateral tilted out of the coordinate planes.
    let c = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.1, 0.05),
        Vec3::new(1.1, 0.9, 0.1),
        Vec3::new(-0.1, 0.8, 0.05),
    ];
    PanelFrame::new(&c, 4).expect("non-degenerate")
}

/// Gauss–Legendre quadrature (20×20 on each fan triangle mapped from a square) of
/// ∫ dS/R and ∫ (p−q)·n/R³ dS.
fn quadrature(f: &PanelFrame, p: &Vec3) -> (f64, f64) {
    let (x, w) = gauss(40);
    let mut src = 0.0;
    let mut dbl = 0.0;
    for t in 1..f.n_corners - 1 {
        let (a, b, c) = (f.corner(0), f.corner(t), f.corner(t + 1));
        let area2 = (b - a).cross(&(c - a)).norm();
        for (i, &u) in x.iter().enumerate() {
            for (j, &v) in x.iter().enumerate() {
                // Duffy map of the square [0,1]² to the triangle.
                let (s, r) = (u, v * (1.0 - u));
                let q = a + (b - a) * s + (c - a) * r;
                let jac = area2 * (1.0 - u) * w[i] * w[j];
                let d = p - q;
                let rr = d.norm();
                src += jac / rr;
                dbl += jac * d.dot(&f.n) / (rr * rr * rr);
            }
        }
    }
    let four_pi = 4.0 * std::f64::consts::PI;
    (-src / four_pi, dbl / four_pi)
}

fn gauss(n: usize) -> (Vec<f64>, Vec<f64>) {
    // Gauss–Legendre nodes on [0, 1] by Newton iteration on P_n.
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        x[i] = 0.5 * (1.0 - z);
        w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// The closed forms equal the integrals (40-point Gauss–Legendre on a Duffy map, accurate to
/// ~1e-9 at distances above a tenth of the panel size) at points near and far, both sides.
#[test]
fn closed_form_source_and_doublet_match_quadrature() {
    let f = panel();
    for p in [
        f.center + f.n * 0.3,
        f.center - f.n * 0.2 + f.l * 0.4,
        f.center + Vec3::new(1.5, -0.7, 0.9),
        f.center + f.m * 2.0 + f.n * 0.15,
    ] {
        let (s, d) = potentials(&f, &p, 1e9, false);
        let (sq, dq) = quadrature(&f, &p);
        assert!(
            (s - sq).abs() < 1e-7 * sq.abs().max(1e-3),
            "source {s} vs {sq}"
        );
        assert!(
            (d - dq).abs() < 1e-7 * dq.abs().max(1e-3),
            "doublet {d} vs {dq}"
        );
    }
}

/// The doublet potential jumps by 1 across the panel (±½ at the centroid, within 1e-8; the
/// self term is exactly −½) and the far-field point singularities agree with the closed form
/// at R = 10 diameters (error O((d/R)²): within 1e-3 for the source, 2e-2 for the doublet).
#[test]
fn doublet_jump_and_far_field_limits() {
    let f = panel();
    let eps = 1e-9;
    let (_, up) = potentials(&f, &(f.center + f.n * eps), 1e9, false);
    let (_, dn) = potentials(&f, &(f.center - f.n * eps), 1e9, false);
    assert!(
        (up - 0.5).abs() < 1e-8 && (dn + 0.5).abs() < 1e-8,
        "{up} {dn}"
    );
    let (_, self_in) = potentials(&f, &f.center, 5.0, true);
    assert_eq!(self_in, -0.5);
    let p = f.center + Vec3::new(0.6, 0.5, 0.62).normalize() * 10.0 * f.diameter;
    let (s_near, d_near) = potentials(&f, &p, 1e9, false);
    let (s_far, d_far) = potentials(&f, &p, 5.0, false);
    assert!((s_far - s_near).abs() < 1e-3 * s_near.abs());
    assert!((d_far - d_near).abs() < 2e-2 * d_near.abs());
}

/// Velocities are the gradients of the potentials (central differences, h = 1e-5, tolerance
/// 1e-6 relative to the largest component).
#[test]
fn velocities_are_potential_gradients() {
    let f = panel();
    let h = 1e-5;
    for p in [
        f.center + f.n * 0.3 + f.l * 0.2,
        f.center - f.n * 0.4 - f.m * 0.3,
        f.center + Vec3::new(2.0, 1.0, -1.0),
    ] {
        let mut gs = Vec3::zeros();
        let mut gd = Vec3::zeros();
        for i in 0..3 {
            let mut e = Vec3::zeros();
            e[i] = h;
            let (sp, dp) = potentials(&f, &(p + e), 1e9, false);
            let (sm, dm) = potentials(&f, &(p - e), 1e9, false);
            gs[i] = (sp - sm) / (2.0 * h);
            gd[i] = (dp - dm) / (2.0 * h);
        }
        let vs = source_velocity(&f, &p, 1e9);
        let vd = doublet_velocity(&f, &p, 0.0);
        assert!((vs - gs).norm() < 1e-6 * gs.norm(), "source {vs} vs {gs}");
        assert!((vd - gd).norm() < 1e-6 * gd.norm(), "doublet {vd} vs {gd}");
    }
}
