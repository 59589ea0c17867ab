use super::*;
use crate::beam::{ElementSection, SectionBeamElement};
use crate::box_beam::{FoamCore, WallLaminate};
use crate::laminate::{ply_stresses, tsai_wu_failure_index};
use crate::test_rng::Rng;
use crate::{LinearBeamSolver, NodalLoads, Support};
use flexaero_core::Vec3;
use nalgebra::Matrix3;
use std::f64::consts::FRAC_PI_2;

const E_AL: f64 = 71.7e9;
const G_AL: f64 = 26.9e9;

/// Samplers of the seeded property loops.
impl Rng {
    fn laminate(&mut self, material: PlyMaterial) -> Laminate {
        let n = 2 + (self.uniform(0.0, 5.0) as usize);
        let angles: Vec<f64> = (0..n)
            .map(|_| self.uniform(-FRAC_PI_2, FRAC_PI_2))
            .collect();
        Laminate::uniform(material, &angles)
    }
    fn generalised(&mut self) -> Vector4<f64> {
        Vector4::new(
            self.uniform(-2e-3, 2e-3),
            self.uniform(-0.05, 0.05),
            self.uniform(-0.05, 0.05),
            self.uniform(-0.05, 0.05),
        )
    }
}

/// A random CAS or CUS box with its strength description (same laminates).
fn random_box(rng: &mut Rng, cas: bool) -> (BoxBeamSection, BoxStrength) {
    let ply = PlyMaterial::t300_5208();
    let (skin, spar) = (rng.laminate(ply), rng.laminate(ply));
    let (b, h) = (rng.uniform(0.05, 0.3), rng.uniform(0.01, 0.08));
    let (ws, wp) = (
        WallLaminate::from_laminate(&skin),
        WallLaminate::from_laminate(&spar),
    );
    let (ss, sp) = (WallStrength::Plies(skin), WallStrength::Plies(spar));
    if cas {
        (
            BoxBeamSection::cas(b, h, ws, wp, None),
            BoxStrength::cas(ss, sp),
        )
    } else {
        (BoxBeamSection::cus(b, h, ws, wp), BoxStrength::cus(ss, sp))
    }
}

fn walls_a(sec: &BoxBeamSection) -> [Matrix3<f64>; 4] {
    [sec.bottom.a, sec.front.a, sec.top.a, sec.rear.a]
}

#[test]
fn wall_strains_reproduce_the_section_resultants_and_a_constant_shear_flow() {
    // N_xx = (A ε)_xx is affine along each wall, so (N, M_y, M_z) = ∮ N_xx (1, z, −y) ds is
    // integrated exactly by Simpson's rule (exact for cubics); T = 2 A_e q with q = N_xs.
    // These must equal S e (the same theory, Berdichevsky, Armanios & Badir 1992) to rounding:
    // 1e-12 of the magnitude of the summed terms. N_xs is the same q in every wall and end
    // (1e-12 of the largest term of A ε), and N_ss = 0 (1e-12 likewise).
    let mut rng = Rng(0x5eed_0101);
    for trial in 0..200 {
        let (sec, _) = random_box(&mut rng, trial % 2 == 0);
        let e = rng.generalised();
        let ws = sec.wall_strains(&e).unwrap();
        let s = sec.stiffness().unwrap().matrix;
        let mut r = Vector4::zeros();
        let mut scale = Vector4::zeros();
        let mut flows = Vec::new();
        let mut flow_scale: f64 = 0.0;
        for (w, a) in ws.iter().zip(walls_a(&sec)) {
            let [p, q] = w.points;
            let l = (q[0] - p[0]).hypot(q[1] - p[1]);
            let n = w.strain.map(|x| a * x);
            let g = |pt: [f64; 2]| Vector3::new(1.0, pt[1], -pt[0]);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            let nmid = 0.5 * (n[0].x + n[1].x);
            let int = (g(p) * n[0].x + g(mid) * (4.0 * nmid) + g(q) * n[1].x) * (l / 6.0);
            for (k, i) in [0usize, 2, 3].iter().enumerate() {
                r[*i] += int[k];
                scale[*i] += l * n[0].x.abs().max(n[1].x.abs()) * g(p)[k].abs().max(g(q)[k].abs());
            }
            for (x, nx) in w.strain.iter().zip(&n) {
                let terms = (a.row(2).transpose().component_mul(x)).abs().sum();
                let terms_ss = (a.row(1).transpose().component_mul(x)).abs().sum();
                flow_scale = flow_scale.max(terms);
                assert!(nx.y.abs() <= 1e-12 * terms_ss.max(terms), "N_ss = {}", nx.y);
                flows.push(nx.z);
            }
        }
        for f in &flows {
            assert!(
                (f - flows[0]).abs() <= 1e-12 * flow_scale,
                "q {f} vs {}",
                flows[0]
            );
        }
        r[1] = 2.0 * sec.enclosed_area() * flows[0];
        scale[1] = 2.0 * sec.enclosed_area() * flow_scale;
        let se = s * e;
        for i in 0..4 {
            let term_scale: f64 = (0..4).map(|j| (s[(i, j)] * e[j]).abs()).sum();
            let tol = 1e-12 * term_scale.max(scale[i]);
            assert!(
                (r[i] - se[i]).abs() <= tol,
                "trial {trial} r[{i}] {} vs {}",
                r[i],
                se[i]
            );
        }
        // generalised_strains inverts S: S e' = S e to rounding of a 4×4 solve (1e-12 of the
        // summed terms).
        let e2 = sec.generalised_strains(&se).unwrap();
        let back = s * e2;
        for i in 0..4 {
            let term_scale: f64 = (0..4).map(|j| (s[(i, j)] * e[j]).abs()).sum();
            assert!((back[i] - se[i]).abs() <= 1e-12 * term_scale);
        }
    }
}

#[test]
fn a_foam_core_does_not_change_the_wall_strains() {
    // The core adds its stiffness in parallel; the wall kinematics for given e are those of
    // the bare cell, bit for bit (the same arithmetic).
    let mut rng = Rng(0x5eed_0102);
    let (bare, _) = random_box(&mut rng, true);
    let cored = BoxBeamSection {
        core: Some(FoamCore {
            youngs_modulus: 70e6,
            shear_modulus: 27e6,
            density: 52.0,
        }),
        ..bare
    };
    let e = rng.generalised();
    assert_eq!(
        bare.wall_strains(&e).unwrap(),
        cored.wall_strains(&e).unwrap()
    );
}

#[test]
fn isotropic_box_bending_strain_and_bredt_shear_strain_match_closed_forms() {
    // Pure M_y: ε_xx = z κ_y = M_y z/EI_y with EI_y = E(b t_s h²/2 + t_w h³/6), so the top skin
    // (z = +h/2) is in tension for M_y > 0; no shear strain. Pure torque T: the Bredt–Batho
    // shear flow q = T/(2 A_e) gives γ = T/(2 A_e G t) in each wall (T. H. G. Megson, *Aircraft
    // Structures for Engineering Students*, 4th ed., 2007, §18.1). Closed forms, one 4×4
    // solve of an uncoupled S: 1e-12.
    let (b, h, ts, tw) = (0.12, 0.03, 1.2e-3, 2.0e-3);
    let skin = WallLaminate::isotropic(E_AL, G_AL, 2810.0, ts);
    let spar = WallLaminate::isotropic(E_AL, G_AL, 2810.0, tw);
    let sec = BoxBeamSection::cas(b, h, skin, spar, None);
    let ei_y = E_AL * (b * ts * h * h / 2.0 + tw * h.powi(3) / 6.0);
    let m = 800.0;
    let e = sec
        .generalised_strains(&Vector4::new(0.0, 0.0, m, 0.0))
        .unwrap();
    let ws = sec.wall_strains(&e).unwrap();
    let top = m * (0.5 * h) / ei_y;
    for x in ws[2].strain {
        assert!((x.x - top).abs() <= 1e-12 * top, "top {} vs {top}", x.x);
        assert!(x.z.abs() <= 1e-12 * top && x.y.abs() <= 1e-12 * top);
    }
    for x in ws[0].strain {
        assert!((x.x + top).abs() <= 1e-12 * top);
    }
    // Spars: linear from −top at z = −h/2 to +top (front runs up, rear runs down).
    assert!((ws[1].strain[0].x + top).abs() <= 1e-12 * top);
    assert!((ws[1].strain[1].x - top).abs() <= 1e-12 * top);
    assert!((ws[3].strain[0].x - top).abs() <= 1e-12 * top);
    assert!((ws[3].strain[1].x + top).abs() <= 1e-12 * top);

    let t = 150.0;
    let e = sec
        .generalised_strains(&Vector4::new(0.0, t, 0.0, 0.0))
        .unwrap();
    let ws = sec.wall_strains(&e).unwrap();
    let ae = b * h;
    for (w, thick) in ws.iter().zip([ts, tw, ts, tw]) {
        let gamma = t / (2.0 * ae * G_AL * thick);
        for x in w.strain {
            assert!((x.z - gamma).abs() <= 1e-12 * gamma, "γ {} vs {gamma}", x.z);
            assert!(x.x.abs() <= 1e-12 * gamma && x.y.abs() <= 1e-12 * gamma);
        }
    }
}

/// A 0.1 m × 0.03 m CUS box of [0]₄ T300/5208 walls with compressive strength `xc` [Pa]:
/// its ply material, laminate and section.
fn unidirectional_box(xc: f64) -> (PlyMaterial, Laminate, BoxBeamSection) {
    let ply = PlyMaterial {
        xc,
        ..PlyMaterial::t300_5208()
    };
    let lam = Laminate::uniform(ply, &[0.0; 4]);
    let wall = WallLaminate::from_laminate(&lam);
    (ply, lam, BoxBeamSection::cus(0.1, 0.03, wall, wall))
}

#[test]
fn unidirectional_box_under_axial_strain_fails_at_e1_strain_over_xt() {
    // [0]₄ walls (A16 = A26 = 0, B̄ = 0) under e = (ε, 0, 0, 0): γ_xs = 0 and, from N_ss = 0,
    // ε_ss = −(A12/A22) ε = −(Q12/Q22) ε = −ν12 ε. Then σ2 = (Q12 − ν12 Q22) ε = 0 identically
    // (Q12 = ν12 Q22: the N_ss = 0 wall of a UD laminate is in uniaxial stress, so the
    // Poisson σ2 vanishes) and σ1 = (Q11 − Q12²/Q22) ε = E1 ε (Jones 1999, §2.5). Uniaxial
    // Tsai–Wu gives FI = σ1/Xt in tension and −σ1/Xc in compression, so the index is
    // E1 ε/Xt (E1 |ε|/Xc). Xc ≠ Xt here to exercise the linear term; rounding: 1e-12.
    let (ply, lam, sec) = unidirectional_box(1200.0e6);
    let plies = BoxStrength::cus(WallStrength::Plies(lam.clone()), WallStrength::Plies(lam));
    let omni = BoxStrength::cus(WallStrength::Omni(ply), WallStrength::Omni(ply));
    let q = ply.reduced_stiffness();
    for eps in [2e-3, -2e-3] {
        let e = Vector4::new(eps, 0.0, 0.0, 0.0);
        let ws = sec.wall_strains(&e).unwrap();
        let expected = if eps > 0.0 {
            ply.e1 * eps / ply.xt
        } else {
            -ply.e1 * eps / ply.xc
        };
        for (w, (strength, envelope)) in ws.iter().zip(plies.walls().iter().zip(omni.walls())) {
            for x in w.strain {
                assert!((x.y + ply.nu12 * eps).abs() <= 1e-12 * eps.abs());
                assert!(x.z.abs() <= 1e-15 * eps.abs());
                let s = ply_stresses(&ply, &x, 0.0);
                let s_expected = q * Vector3::new(eps, -q[(0, 1)] / q[(1, 1)] * eps, 0.0);
                assert!((s - s_expected).amax() <= 1e-12 * s_expected.amax());
                assert!(s.y.abs() <= 1e-12 * s.x.abs(), "σ2 = {}", s.y);
                assert!((s.x - ply.e1 * eps).abs() <= 1e-12 * (ply.e1 * eps).abs());
                let fi = strength.failure_index(&x).unwrap();
                assert!(
                    (fi - expected).abs() <= 1e-12 * expected,
                    "{fi} vs {expected}"
                );
                assert!(envelope.failure_index(&x).unwrap() >= fi * (1.0 - 1e-13));
            }
        }
        // Through the resultants (one Cholesky solve, condition ~1e5: 1e-9).
        let r = sec.stiffness().unwrap().matrix * e;
        let f = sec.failure_index(&plies, &r).unwrap();
        assert!((f.index - expected).abs() <= 1e-9 * expected);
        assert!(sec.failure_index(&omni, &r).unwrap().index >= f.index * (1.0 - 1e-9));
    }
}

#[test]
fn wall_ends_bound_the_failure_index_along_every_wall_and_omni_bounds_the_plies() {
    // Convexity of the index in the (affine-in-s) wall strain: 11 equally spaced points per
    // wall never exceed the larger end value (allowance 1e-12 for rounding). The omni envelope
    // bounds the stacking's index at every point (1e-13: rounding of the same function).
    let mut rng = Rng(0x5eed_0103);
    let ply = PlyMaterial::t300_5208();
    let omni = WallStrength::Omni(ply);
    for trial in 0..100 {
        let (sec, strength) = random_box(&mut rng, trial % 2 == 1);
        let ws = sec.wall_strains(&rng.generalised()).unwrap();
        for (w, st) in ws.iter().zip(strength.walls()) {
            let ends = w.strain.map(|x| st.failure_index(&x).unwrap());
            let omni_ends = w.strain.map(|x| omni.failure_index(&x).unwrap());
            for k in 0..=10 {
                let x = w.at(k as f64 / 10.0);
                let fi = st.failure_index(&x).unwrap();
                let fo = omni.failure_index(&x).unwrap();
                assert!(fi <= ends[0].max(ends[1]) * (1.0 + 1e-12));
                assert!(fo <= omni_ends[0].max(omni_ends[1]) * (1.0 + 1e-12));
                assert!(fi <= fo * (1.0 + 1e-13));
            }
        }
    }
}

#[test]
fn strength_constructors_follow_the_box_fibre_rules() {
    // BoxStrength::cas / cus hold the same laminates, in each wall's contour frame, as
    // BoxBeamSection::cas / cus: CLT of each strength laminate gives the wall's A exactly.
    let mut rng = Rng(0x5eed_0104);
    for cas in [true, false] {
        let (sec, strength) = random_box(&mut rng, cas);
        let walls = [sec.bottom, sec.front, sec.top, sec.rear];
        for (w, st) in walls.iter().zip(strength.walls()) {
            let WallStrength::Plies(lam) = st else {
                panic!("plies expected")
            };
            assert_eq!(WallLaminate::from_laminate(lam).a, w.a);
        }
    }
}

const LENGTH: f64 = 1.5;
const N: usize = 8;

fn cas_plies(theta_deg: f64) -> (Laminate, Laminate) {
    // The race-car-wing torsion box of tests/composite_beam.rs: 3 plies of 0.075 mm T300/5208
    // at θ (top view) in the skins, [0/90]s spars.
    let ply = PlyMaterial::t300_5208_with_thickness(0.075e-3);
    let skin = Laminate::uniform(ply, &[theta_deg.to_radians(); 3]);
    let spar = Laminate::uniform(ply, &[0.0, FRAC_PI_2, FRAC_PI_2, 0.0]);
    (skin, spar)
}

fn box_cantilever(sec: &BoxBeamSection) -> BeamModel<SectionBeamElement> {
    // Spar along global +y, local z = global z up (orientation z), clamped at the root.
    let stiffness = sec.stiffness().unwrap();
    BeamModel {
        nodes: (0..=N)
            .map(|i| Vec3::new(0.0, LENGTH * i as f64 / N as f64, 0.0))
            .collect(),
        elements: (0..N)
            .map(|i| SectionBeamElement {
                nodes: [i, i + 1],
                section: ElementSection::Coupled {
                    stiffness,
                    mass_per_length: sec.mass_per_length(),
                    mass_moment_per_length: sec.mass_moment_per_length(),
                },
                orientation: Vec3::z(),
            })
            .collect(),
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

/// A 0.12 m × 0.025 m CAS box with 25° skins: its skin and spar laminates and section.
fn cas_box_25() -> (Laminate, Laminate, BoxBeamSection) {
    let (skin, spar) = cas_plies(25.0);
    let sec = BoxBeamSection::cas(
        0.12,
        0.025,
        WallLaminate::from_laminate(&skin),
        WallLaminate::from_laminate(&spar),
        None,
    );
    (skin, spar, sec)
}

#[test]
fn cantilever_box_failure_matches_the_statics_moment_and_compresses_the_top_skin() {
    // Tip force P up at y = L: by statics the section at y carries N = T = M_z = 0 and
    // M_y = −P (L − y) (local y = −global x; the element solution is exact for nodal loads).
    // box_element_failure at every element end must equal failure_index of those resultants
    // to 1e-9 of the root index (solution rounding, condition of K ~1e8).
    let (skin, spar, sec) = cas_box_25();
    for strength in [
        BoxStrength::cas(
            WallStrength::Plies(skin.clone()),
            WallStrength::Plies(spar.clone()),
        ),
        BoxStrength::cas(
            WallStrength::Omni(skin.plies[0].material),
            WallStrength::Omni(spar.plies[0].material),
        ),
    ] {
        let model = box_cantilever(&sec);
        let solver = LinearBeamSolver::new(&model).unwrap();
        let p = 400.0;
        let mut loads = NodalLoads::zeros(model.nodes.len());
        loads.force[N] = Vec3::new(0.0, 0.0, p);
        let u = solver.solve(&loads).unwrap();
        let boxes = vec![sec; N];
        let strengths = vec![strength.clone(); N];
        let got = box_element_failure(&model, &boxes, &strengths, &u).unwrap();
        let moment = |y: f64| Vector4::new(0.0, 0.0, -p * (LENGTH - y), 0.0);
        let root = sec.failure_index(&strength, &moment(0.0)).unwrap();
        assert!(root.index > 0.0);
        for (e, ends) in got.iter().enumerate() {
            for (k, &fi) in ends.iter().enumerate() {
                let y = model.nodes[e + k].y;
                let expected = sec.failure_index(&strength, &moment(y)).unwrap().index;
                assert!(
                    (fi - expected).abs() <= 1e-9 * root.index,
                    "element {e} end {k}: {fi} vs {expected}"
                );
            }
        }
        // The root end is the statics root moment's index.
        assert!((got[0][0] - root.index).abs() <= 1e-9 * root.index);
        // Sign: an upward tip force bends the box up, so the top skin is compressed and the
        // bottom skin stretched at the root.
        let e = sec.generalised_strains(&moment(0.0)).unwrap();
        assert!(e[2] < 0.0);
        let ws = sec.wall_strains(&e).unwrap();
        for x in ws[2].strain {
            assert!(x.x < 0.0, "top skin ε_xx = {}", x.x);
        }
        for x in ws[0].strain {
            assert!(x.x > 0.0, "bottom skin ε_xx = {}", x.x);
        }
        // The omni envelope bounds the stacking at the root.
        let plies = BoxStrength::cas(
            WallStrength::Plies(skin.clone()),
            WallStrength::Plies(spar.clone()),
        );
        let f_plies = sec.failure_index(&plies, &moment(0.0)).unwrap().index;
        if matches!(strength.top, WallStrength::Omni(_)) {
            assert!(root.index >= f_plies * (1.0 - 1e-13));
        }
    }
}

#[test]
fn box_failure_reports_the_worst_wall_and_end() {
    // Under pure positive M_y on a symmetric UD box the compressed bottom skin and the
    // tensile top skin are the extreme walls; with Xc < Xt (compression weaker) the
    // bottom skin fails first, its index E1 |ε|/Xc with ε = M_y (h/2)/EI_y (uniaxial stress,
    // as in the UD test above). Tolerance 1e-9 (one 4×4 solve).
    let (ply, lam, sec) = unidirectional_box(1000.0e6);
    let strength = BoxStrength::cus(WallStrength::Plies(lam.clone()), WallStrength::Plies(lam));
    let m = 300.0;
    let f = sec
        .failure_index(&strength, &Vector4::new(0.0, 0.0, m, 0.0))
        .unwrap();
    assert_eq!(f.wall, BoxWall::Bottom);
    let ei_y = sec.stiffness().unwrap().ei_y();
    let strain = m * 0.015 / ei_y;
    let expected = ply.e1 * strain / ply.xc;
    assert!(
        (f.index - expected).abs() <= 1e-9 * expected,
        "{} vs {expected}",
        f.index
    );
    // The index of the reported point is the maximum of all eight.
    let ws = sec
        .wall_strains(
            &sec.generalised_strains(&Vector4::new(0.0, 0.0, m, 0.0))
                .unwrap(),
        )
        .unwrap();
    let all: Vec<f64> = ws
        .iter()
        .flat_map(|w| w.strain)
        .map(|x| tsai_wu_failure_index(&ply, &ply_stresses(&ply, &x, 0.0)))
        .collect();
    let max = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(f.index, max);
    assert_eq!(all[f.end], max);
}

#[test]
fn unrated_walls_are_never_the_worst() {
    // Skins rated by their plies, webs unrated: under a torque every wall shears, and the
    // box index is the skins' alone (exactly: the same maximum over fewer walls); with all
    // four walls unrated the box reports −∞ (nothing assessed).
    let ply = PlyMaterial::t300_5208();
    let lam = Laminate::uniform(ply, &[0.0, 90.0f64.to_radians()]);
    let wall = WallLaminate::from_laminate(&lam);
    let sec = BoxBeamSection::cus(0.1, 0.03, wall, wall);
    let load = Vector4::new(0.0, 40.0, 0.0, 0.0);
    let rated = BoxStrength::cus(
        WallStrength::Plies(lam.clone()),
        WallStrength::Plies(lam.clone()),
    );
    let skins_only = BoxStrength::cus(WallStrength::Plies(lam), WallStrength::Unrated);
    let all = sec.failure_index(&rated, &load).unwrap();
    let skins = sec.failure_index(&skins_only, &load).unwrap();
    assert!(matches!(skins.wall, BoxWall::Bottom | BoxWall::Top));
    assert!(skins.index > 0.0 && skins.index <= all.index);
    let none = BoxStrength::cus(WallStrength::Unrated, WallStrength::Unrated);
    assert_eq!(
        sec.failure_index(&none, &load).unwrap().index,
        f64::NEG_INFINITY
    );
}

#[test]
fn bad_box_failure_input_is_an_error() {
    let (skin, spar, sec) = cas_box_25();
    let strength = BoxStrength::cas(WallStrength::Plies(skin.clone()), WallStrength::Plies(spar));
    let nan = Vector4::new(0.0, f64::NAN, 0.0, 0.0);
    assert!(matches!(
        sec.failure_index(&strength, &nan),
        Err(StructError::OutOfRange { .. })
    ));
    assert!(sec.wall_strains(&nan).is_err());
    let mut weak = strength.clone();
    if let WallStrength::Plies(l) = &mut weak.top {
        l.plies[0].material.s = -1.0;
    }
    assert!(matches!(
        sec.failure_index(&weak, &Vector4::new(0.0, 0.0, 1.0, 0.0)),
        Err(StructError::OutOfRange {
            name: "ply s [Pa]",
            ..
        })
    ));
    let mut thin = sec;
    thin.height = 0.0;
    assert!(thin.generalised_strains(&Vector4::zeros()).is_err());

    let model = box_cantilever(&sec);
    let u = NodalDisplacements::zeros(model.nodes.len());
    let boxes = vec![sec; N];
    let strengths = vec![strength.clone(); N];
    assert!(matches!(
        box_element_failure(&model, &boxes[1..], &strengths, &u),
        Err(StructError::LengthMismatch { name: "boxes", .. })
    ));
    assert!(matches!(
        box_element_failure(&model, &boxes, &strengths[..3], &u),
        Err(StructError::LengthMismatch {
            name: "strengths",
            ..
        })
    ));
    assert!(matches!(
        box_element_failure(&model, &boxes, &strengths, &NodalDisplacements::zeros(2)),
        Err(StructError::LengthMismatch { .. })
    ));
    // A box that is not the element's section.
    let mut wrong = boxes.clone();
    wrong[5].width = 0.2;
    assert!(matches!(
        box_element_failure(&model, &wrong, &strengths, &u),
        Err(StructError::OutOfRange {
            element: Some(5),
            ..
        })
    ));
    // Zero displacements: zero index everywhere.
    let zero = box_element_failure(&model, &boxes, &strengths, &u).unwrap();
    assert!(zero.iter().all(|e| e == &[0.0, 0.0]));
}
