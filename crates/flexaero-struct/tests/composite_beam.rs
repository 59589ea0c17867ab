//! Beam elements carrying a coupled (composite) section stiffness: the exact coupled element
//! against Przemieniecki's element and against the closed-form coupled cantilever, and the
//! CAS box beam's wash-out / wash-in.

mod common;

use common::{aluminium, tube};
use flexaero_core::Vec3;
use flexaero_struct::beam::{
    BeamElementKind, CoupledSectionStiffness, ElementSection, SectionBeamElement,
    coupled_element_stiffness_local,
};
use flexaero_struct::box_beam::{BoxBeamSection, WallLaminate};
use flexaero_struct::laminate::{Laminate, PlyMaterial};
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{
    BeamModel, LinearBeamSolver, NodalLoads, SectionStiffness, StructError, element_stiffness_local,
};

const LENGTH: f64 = 1.5;
const N: usize = 8;

/// The tests' cantilever: `N` elements over `LENGTH`.
fn coupled_cantilever(
    s: CoupledSectionStiffness,
    mass_per_length: f64,
) -> BeamModel<SectionBeamElement> {
    common::coupled_cantilever(LENGTH, N, s, mass_per_length)
}

#[test]
fn uncoupled_section_reproduces_przemieniecki_element() {
    // The flexibility-derived element with diagonal S equals eq. 5.116 to rounding (1e-12 ‖k‖:
    // one 6×6 inverse of a matrix with condition ~1e6).
    let s = SectionStiffness::from_tube(&tube(), &aluminium());
    for l in [0.05, 0.7, 3.0] {
        let exact = element_stiffness_local(l, s.ea, s.gj, s.ei_y, s.ei_z);
        let k = coupled_element_stiffness_local(l, &s.into()).unwrap();
        assert!((k - exact).norm() <= 1e-12 * exact.norm(), "L = {l}");
    }
}

#[test]
fn coupled_element_is_symmetric_with_six_rigid_modes() {
    let mut s = CoupledSectionStiffness::with_bend_twist(4e7, 900.0, 2500.0, 30000.0, -700.0);
    s.matrix[(0, 1)] = 3e3;
    s.matrix[(1, 0)] = 3e3;
    s.matrix[(2, 3)] = 800.0;
    s.matrix[(3, 2)] = 800.0;
    s.validate().unwrap();
    let l = 0.4;
    let k = coupled_element_stiffness_local(l, &s).unwrap();
    assert!((k - k.transpose()).norm() <= 1e-15 * k.norm());
    // Rigid motions (translation c, rotation w) of the element on local x: zero end forces, to
    // rounding 1e-10 ‖k‖ ‖u‖.
    for (c, w) in [
        (Vec3::new(1.0, 0.0, 0.0), Vec3::zeros()),
        (Vec3::new(0.0, 1.0, 0.0), Vec3::zeros()),
        (Vec3::new(0.0, 0.0, 1.0), Vec3::zeros()),
        (Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)),
        (Vec3::zeros(), Vec3::new(0.0, 1.0, 0.0)),
        (Vec3::zeros(), Vec3::new(0.0, 0.0, 1.0)),
    ] {
        let mut u = nalgebra::SVector::<f64, 12>::zeros();
        for (n, x) in [Vec3::zeros(), Vec3::new(l, 0.0, 0.0)].iter().enumerate() {
            u.fixed_rows_mut::<3>(6 * n).copy_from(&(c + w.cross(x)));
            u.fixed_rows_mut::<3>(6 * n + 3).copy_from(&w);
        }
        assert!((k * u).norm() <= 1e-10 * k.norm() * u.norm());
    }
    let eig = nalgebra::SymmetricEigen::new(k).eigenvalues;
    let lmax = eig.amax();
    assert_eq!(eig.iter().filter(|v| v.abs() <= 1e-10 * lmax).count(), 6);
    assert!(eig.iter().all(|v| *v > -1e-10 * lmax));
}

#[test]
fn bend_twist_cantilever_matches_closed_form_compliance() {
    // Tip force F_z on a cantilever with [M_y; T] = [EI K; K GJ][κ_y; κ_x]: M_y(x) = −F(L−x),
    // T = 0, so with C = [EI K; K GJ]⁻¹ = [GJ −K; −K EI]/(EI GJ − K²):
    // κ_y = C₁₁ M_y, twist rate κ_x = C₂₁ M_y, giving w(y) = C₁₁ F y² (3L − y)/6,
    // θ_x(y) = dw/dy = C₁₁ F y (2L − y)/2 (global x rotation of a +y spar), and twist
    // φ(y) = θ_y,global(y) = −C₂₁ F (L y − y²/2). Exact for nodal loads: 1e-9.
    let (ei, gj) = (2.4e3, 1.1e3);
    for k_bt in [-900.0, -300.0, 0.0, 450.0] {
        let s = CoupledSectionStiffness::with_bend_twist(5e7, gj, ei, 4e4, k_bt);
        let model = coupled_cantilever(s, 0.8);
        let solver = LinearBeamSolver::new(&model).unwrap();
        let mut loads = NodalLoads::zeros(model.nodes.len());
        let f = 35.0;
        loads.force[N] = Vec3::new(0.0, 0.0, f);
        let u = solver.solve(&loads).unwrap();
        let det = ei * gj - k_bt * k_bt;
        let (c11, c21) = (gj / det, -k_bt / det);
        for (i, x) in model.nodes.iter().enumerate().skip(1) {
            let y = x.y;
            let w = c11 * f * y * y * (3.0 * LENGTH - y) / 6.0;
            let slope = c11 * f * y * (2.0 * LENGTH - y) / 2.0;
            let phi = -c21 * f * (LENGTH * y - 0.5 * y * y);
            assert!(
                (u.translation[i].z - w).abs() <= 1e-9 * w.abs(),
                "K={k_bt} node {i}"
            );
            assert!((u.rotation[i].x - slope).abs() <= 1e-9 * slope.abs());
            let phi_scale = phi.abs().max(1e-9 * slope.abs());
            assert!(
                (u.rotation[i].y - phi).abs() <= 1e-9 * phi_scale,
                "K={k_bt} node {i}"
            );
            // No lag or axial motion.
            assert!(u.translation[i].x.abs() <= 1e-9 * w.abs());
        }
        // Tip torque T: κ_x = C₂₂ T, κ_y = C₁₂ T: φ_tip = EI T L/det, w_tip = K T L²/(2 det).
        let mut loads = NodalLoads::zeros(model.nodes.len());
        let t = 12.0;
        loads.moment[N] = Vec3::new(0.0, t, 0.0);
        let u = solver.solve(&loads).unwrap();
        let phi = ei * t * LENGTH / det;
        assert!((u.rotation[N].y - phi).abs() <= 1e-9 * phi);
        let w = k_bt * t * LENGTH * LENGTH / (2.0 * det);
        assert!((u.translation[N].z - w).abs() <= 1e-9 * phi * LENGTH);
    }
}

fn cas_box(theta_deg: f64) -> BoxBeamSection {
    // A small race-car-wing torsion box: 3 plies of 0.075 mm T300/5208 skins at θ (top view),
    // [0/90]s spars, 120 mm × 25 mm.
    let ply = PlyMaterial::t300_5208_with_thickness(0.075e-3);
    let skin = WallLaminate::from_laminate(&Laminate::uniform(ply, &[theta_deg.to_radians(); 3]));
    let spar = WallLaminate::from_laminate(&Laminate::uniform(
        ply,
        &[0.0, 90f64.to_radians(), 90f64.to_radians(), 0.0],
    ));
    BoxBeamSection::cas(0.12, 0.025, skin, spar, None)
}

#[test]
fn forward_fibres_wash_out_and_mirrored_fibres_wash_in() {
    // Upward tip force on a +y spar: the nose (local +y = upstream) goes down for K_bt < 0
    // (global θ_y < 0) and up for the mirrored layup. Magnitudes equal (mirror symmetry, 1e-9)
    // and equal to the closed form −C₂₁ F L²/2 from the box's own S (1e-9).
    let mut twists = Vec::new();
    for theta in [25.0, -25.0] {
        let sec = cas_box(theta);
        let s = sec.stiffness().unwrap();
        let model = coupled_cantilever(s, sec.mass_per_length());
        let solver = LinearBeamSolver::new(&model).unwrap();
        let mut loads = NodalLoads::zeros(model.nodes.len());
        loads.force[N] = Vec3::new(0.0, 0.0, 50.0);
        let u = solver.solve(&loads).unwrap();
        assert!(u.translation[N].z > 0.0);
        let c = s.matrix.try_inverse().unwrap();
        // Full 4×4 compliance: κ_x = C[κ_x, M_y] M_y with M_y = −F (L − x).
        let phi = -c[(1, 2)] * 50.0 * LENGTH * LENGTH / 2.0;
        assert!((u.rotation[N].y - phi).abs() <= 1e-9 * phi.abs());
        twists.push((s.bend_twist(), u.rotation[N].y));
    }
    let ((k_fwd, phi_fwd), (k_aft, phi_aft)) = (twists[0], twists[1]);
    assert!(k_fwd < 0.0 && phi_fwd < 0.0, "forward fibres must wash out");
    assert!(k_aft > 0.0 && phi_aft > 0.0, "mirrored fibres must wash in");
    assert!((phi_fwd + phi_aft).abs() <= 1e-9 * phi_fwd.abs());
    // The mass per length adds up: m = Σ_e m' L_e.
    let sec = cas_box(25.0);
    let model = coupled_cantilever(sec.stiffness().unwrap(), sec.mass_per_length());
    assert!((model.mass() - sec.mass_per_length() * LENGTH).abs() <= 1e-14 * model.mass());
}

#[test]
fn generalised_tube_model_gives_identical_answers() {
    let tube_model = cantilever_tube(
        6,
        Vec3::zeros(),
        Vec3::new(0.1, 1.0, 0.2),
        2.0,
        Vec3::z(),
        tube(),
        aluminium(),
    );
    let general = tube_model.generalised();
    let a = LinearBeamSolver::new(&tube_model).unwrap();
    let b = LinearBeamSolver::new(&general).unwrap();
    let mut loads = NodalLoads::zeros(tube_model.nodes.len());
    loads.force[6] = Vec3::new(30.0, -20.0, 400.0);
    loads.moment[3] = Vec3::new(5.0, 9.0, -2.0);
    let (ua, ub) = (a.solve(&loads).unwrap(), b.solve(&loads).unwrap());
    // Same element matrices, same arithmetic: bit-identical.
    assert_eq!(ua.to_vector(), ub.to_vector());
    assert_eq!(tube_model.mass(), general.mass());
    assert_eq!(
        general.elements[0].mass_per_length(),
        aluminium().density * tube().area()
    );
}

#[test]
fn indefinite_or_non_finite_coupled_sections_are_rejected() {
    // |ψ| > 1: K_bt² > EI GJ is not positive definite.
    let s = CoupledSectionStiffness::with_bend_twist(1e7, 100.0, 100.0, 100.0, 150.0);
    let model = coupled_cantilever(s, 1.0);
    assert!(matches!(
        model.validate(),
        Err(StructError::OutOfRange {
            element: Some(0),
            ..
        })
    ));
    let mut bad = coupled_cantilever(CoupledSectionStiffness::diagonal(1.0, 1.0, 1.0, 1.0), 1.0);
    bad.elements[2].section = ElementSection::Coupled {
        stiffness: CoupledSectionStiffness::diagonal(1.0, f64::NAN, 1.0, 1.0),
        mass_per_length: 1.0,
        mass_moment_per_length: 0.0,
    };
    assert!(matches!(
        LinearBeamSolver::new(&bad),
        Err(StructError::OutOfRange {
            element: Some(2),
            ..
        })
    ));
    let mut neg = coupled_cantilever(CoupledSectionStiffness::diagonal(1.0, 1.0, 1.0, 1.0), 1.0);
    if let ElementSection::Coupled {
        mass_per_length, ..
    } = &mut neg.elements[1].section
    {
        *mass_per_length = -2.0;
    }
    assert!(matches!(
        neg.validate(),
        Err(StructError::OutOfRange {
            name: "mass_per_length [kg/m]",
            ..
        })
    ));
}
