//! Mass and natural modes of beam structures against closed forms: rigid-body (patch) tests of
//! K and M, the mass, centre of gravity and inertia tensor of assembled structures with point
//! masses, consistent body-force loads, and the natural frequencies of uniform beams (bending
//! in both planes, torsion, axial; clamped and free–free; with a tip mass) with their mesh
//! convergence.

mod common;

use std::f64::consts::PI;

use common::{aluminium, tube};
use flexaero_core::Vec3;
use flexaero_struct::beam::{
    CoupledSectionStiffness, ElementSection, MassModel, MassProperties, ModeKind, NaturalModes,
    PointMass, SectionBeamElement, assemble_mass_dense, assemble_stiffness_dense, body_force_loads,
    rigid_body_modes,
};
use flexaero_struct::{BeamElement, BeamModel, LinearBeamSolver, Support};
use nalgebra::Matrix3;

/// The free airframe of the shared samples ([`flexaero_struct::samples::airframe`]): a wing
/// with dihedral, a fuselage, a fin and a strut closing a loop, one element per member.
fn airframe() -> BeamModel {
    flexaero_struct::samples::airframe(1)
}

fn max_abs(m: &faer::Mat<f64>) -> f64 {
    let mut v: f64 = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

/// K Φ = 0 for the six rigid-body modes of the free airframe (the assembly's patch test), to
/// round-off: max |K Φ| ≤ 1e-12 · max |K| · max |Φ|.
#[test]
fn stiffness_times_every_rigid_body_mode_is_zero() {
    let model = airframe();
    let k = assemble_stiffness_dense(&model);
    let phi = rigid_body_modes(&model.nodes, Vec3::new(0.7, -0.3, 0.2));
    let kphi = &k * &phi;
    let bound = 1e-12 * max_abs(&k) * max_abs(&phi);
    assert!(max_abs(&kphi) <= bound, "{} > {bound}", max_abs(&kphi));
}

/// The free–free airframe has exactly six zero-energy modes: the six lowest are flagged rigid
/// and their eigenvalues are round-off, the seventh is elastic and at least 1e6 times the
/// largest of them in magnitude; the rigid modes span the rigid-body space
/// (each lies in span Φ to 1e-8) and every mode is mass-normalised (φᵀ M φ = 1 to 1e-10).
#[test]
fn a_free_free_structure_has_exactly_six_rigid_body_modes() {
    let model = airframe();
    let k = assemble_stiffness_dense(&model);
    let m = assemble_mass_dense(&model, &MassModel::default());
    let modes = NaturalModes::dense(&k, &m, &model.nodes, |_| false, 12).unwrap();
    assert_eq!(modes.rigid_body_count(), 6);
    for (i, mode) in modes.modes.iter().enumerate() {
        let expected = if i < 6 {
            ModeKind::RigidBody
        } else {
            ModeKind::Elastic
        };
        assert_eq!(mode.kind, expected, "mode {i}: {}", mode.eigenvalue);
    }
    let largest_rigid = modes.modes[..6]
        .iter()
        .map(|m| m.eigenvalue.abs())
        .fold(0.0, f64::max);
    eprintln!(
        "rigid |λ| ≤ {largest_rigid:.3e}, first elastic {:.3e}, largest {:.3e}",
        modes.modes[6].eigenvalue,
        modes.modes.last().unwrap().eigenvalue
    );
    assert!(modes.modes[6].eigenvalue > 1e6 * largest_rigid.max(1e-300));
    // Each rigid mode lies in span Φ: the M-orthogonal projection onto Φ reproduces it.
    let phi = rigid_body_modes(&model.nodes, Vec3::zeros());
    let mphi = &m * &phi;
    let g = phi.transpose() * &mphi;
    let g_inv = faer::linalg::solvers::DenseSolveCore::inverse(&g.llt(faer::Side::Lower).unwrap());
    for mode in &modes.modes[..6] {
        let u = mode.shape.to_vector();
        let uv = faer::Mat::<f64>::from_fn(u.len(), 1, |i, _| u[i]);
        let coeff = &g_inv * (mphi.transpose() * &uv);
        let residual = &uv - &phi * &coeff;
        assert!(
            max_abs(&residual) <= 1e-8 * max_abs(&uv),
            "{}",
            max_abs(&residual)
        );
    }
    for mode in &modes.modes {
        let u = mode.shape.to_vector();
        let uv = faer::Mat::<f64>::from_fn(u.len(), 1, |i, _| u[i]);
        let norm = (uv.transpose() * (&m * &uv))[(0, 0)];
        assert!((norm - 1.0).abs() <= 1e-10, "{norm}");
    }
}

/// The mass properties of a straight tube of length L along y (from y = 1 to 1 + L, at
/// x = 0.5, z = −0.2) from Φᵀ M Φ: m = ρ A L, the centre at the mid-length, I_xx = I_zz =
/// m L²/12 (the Euler–Bernoulli element carries no rotary inertia of the section about its
/// transverse axes) and I_yy = ρ J L — exact for the consistent mass matrix (1e-12 relative),
/// on 1 and on 7 elements.
#[test]
fn mass_properties_of_a_straight_tube_are_the_closed_form() {
    for n in [1, 7] {
        let l = 3.0;
        let model = BeamModel {
            nodes: (0..=n)
                .map(|i| Vec3::new(0.5, 1.0 + l * i as f64 / n as f64, -0.2))
                .collect(),
            elements: (0..n)
                .map(|i| BeamElement {
                    nodes: [i, i + 1],
                    section: tube(),
                    material: aluminium(),
                    orientation: Vec3::z(),
                })
                .collect(),
            support: Support::Clamped { node: 0 },
            joints: Vec::new(),
        };
        let p = MassProperties::of(&model, &MassModel::default());
        let rho = aluminium().density;
        let mass = rho * tube().area() * l;
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(mass),
                "{what}: {a} vs {b} (n = {n})"
            )
        };
        close(p.mass, mass, "mass");
        close(p.centre_of_gravity.x, 0.5, "x_cg");
        close(p.centre_of_gravity.y, 1.0 + 0.5 * l, "y_cg");
        close(p.centre_of_gravity.z, -0.2, "z_cg");
        let line = mass * l * l / 12.0;
        close(p.inertia[(0, 0)], line, "I_xx");
        close(p.inertia[(2, 2)], line, "I_zz");
        close(p.inertia[(1, 1)], rho * tube().polar_moment() * l, "I_yy");
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            assert!(
                p.inertia[(i, j)].abs() <= 1e-12 * line,
                "I_{i}{j} = {}",
                p.inertia[(i, j)]
            );
        }
    }
}

/// The airframe with two engines (point masses with offsets and their own inertia tensors)
/// and non-structural mass on the wing: the mass properties from the assembled M equal the
/// sum of the parts — each tube element as a line mass (m_e, its centre, m_e L²/12 about its
/// transverse axes and ρ J L about its own, rotated to global axes) and each point mass at
/// node + offset with its own J — combined by the parallel-axis theorem (1e-12 relative).
#[test]
fn mass_properties_of_an_airframe_with_engines_are_the_sum_of_its_parts() {
    let model = airframe();
    let engine = |node: usize, offset: Vec3| PointMass {
        node,
        mass: 120.0,
        offset,
        inertia: Matrix3::new(2.0, 0.1, 0.0, 0.1, 5.0, -0.2, 0.0, -0.2, 5.5),
    };
    let mut nonstructural = vec![0.0; model.elements.len()];
    for v in nonstructural.iter_mut().take(8) {
        *v = 4.5;
    }
    let masses = MassModel {
        point_masses: vec![
            engine(2, Vec3::new(-0.8, 0.0, -0.3)),
            engine(6, Vec3::new(-0.8, 0.1, -0.3)),
        ],
        nonstructural_per_length: nonstructural.clone(),
    };
    masses
        .validate(model.nodes.len(), model.elements.len())
        .unwrap();
    let p = MassProperties::of(&model, &masses);

    // The parts: (mass, centre, inertia about its own centre, global axes).
    let mut parts: Vec<(f64, Vec3, Matrix3<f64>)> = Vec::new();
    let rho = aluminium().density;
    for (e, el) in model.elements.iter().enumerate() {
        let (a, b) = (model.nodes[el.nodes[0]], model.nodes[el.nodes[1]]);
        let l = (b - a).norm();
        let axis = (b - a) / l;
        let m_e = (rho * tube().area() + nonstructural[e]) * l;
        let transverse = m_e * l * l / 12.0;
        let polar = rho * tube().polar_moment() * l;
        // transverse (I − a aᵀ) + polar a aᵀ.
        let outer = axis * axis.transpose();
        let j = transverse * (Matrix3::identity() - outer) + polar * outer;
        parts.push((m_e, 0.5 * (a + b), j));
    }
    for pm in &masses.point_masses {
        parts.push((pm.mass, model.nodes[pm.node] + pm.offset, pm.inertia));
    }
    let mass: f64 = parts.iter().map(|(m, _, _)| m).sum();
    let cg = parts.iter().map(|(m, c, _)| *m * c).sum::<Vec3>() / mass;
    let mut inertia = Matrix3::zeros();
    for (m, c, j) in &parts {
        let d = c - cg;
        inertia += j + *m * (Matrix3::identity() * d.norm_squared() - d * d.transpose());
    }
    assert!(
        (p.mass - mass).abs() <= 1e-12 * mass,
        "{} vs {mass}",
        p.mass
    );
    assert!((p.centre_of_gravity - cg).norm() <= 1e-12 * cg.norm().max(1.0));
    let scale = inertia.abs().max();
    assert!(
        (p.inertia - inertia).abs().max() <= 1e-11 * scale,
        "{} vs {}",
        p.inertia,
        inertia
    );
}

/// Bad point masses and non-structural masses are one error naming the quantity.
#[test]
fn bad_mass_data_names_the_quantity() {
    let model = airframe();
    let (n, ne) = (model.nodes.len(), model.elements.len());
    let err = |m: MassModel| m.validate(n, ne).unwrap_err().to_string();
    let mut pm = PointMass::at_node(3, -1.0);
    assert!(
        err(MassModel {
            point_masses: vec![pm],
            ..Default::default()
        })
        .contains("point mass [kg]")
    );
    pm.mass = 1.0;
    pm.inertia = Matrix3::new(1.0, 2.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(
        err(MassModel {
            point_masses: vec![pm],
            ..Default::default()
        })
        .contains("symmetric")
    );
    pm.inertia = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, 1.0));
    assert!(
        err(MassModel {
            point_masses: vec![pm],
            ..Default::default()
        })
        .contains("positive semi-definite")
    );
    assert!(
        err(MassModel {
            point_masses: vec![PointMass::at_node(99, 1.0)],
            ..Default::default()
        })
        .contains("node index 99")
    );
    assert!(
        err(MassModel {
            nonstructural_per_length: vec![1.0; 3],
            ..Default::default()
        })
        .contains("nonstructural_per_length")
    );
}

/// A uniform cantilever of `n` tube elements along y, length `l`, clamped at node 0.
fn tube_cantilever(n: usize, l: f64) -> BeamModel {
    BeamModel {
        nodes: (0..=n)
            .map(|i| Vec3::new(0.0, l * i as f64 / n as f64, 0.0))
            .collect(),
        elements: (0..n)
            .map(|i| BeamElement {
                nodes: [i, i + 1],
                section: tube(),
                material: aluminium(),
                orientation: Vec3::z(),
            })
            .collect(),
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

/// Gravity as a consistent body-force load f = M Φ g: its resultant is m g (1e-12), and the
/// cantilever's nodal deflections under it equal the exact Euler–Bernoulli deflection under
/// the uniform load q = ρ A g, w(y) = q y² (6 L² − 4 L y + y²)/(24 EI), at every node (1e-10
/// relative, four elements; the consistent load vector makes the nodal solution exact).
#[test]
fn consistent_gravity_loads_give_the_exact_cantilever_deflection() {
    let (n, l) = (4, 5.0);
    let model = tube_cantilever(n, l);
    let m = assemble_mass_dense(&model, &MassModel::default());
    let g = Vec3::new(0.0, 0.0, -9.80665);
    let loads = body_force_loads(&m, model.nodes.len(), g);
    let (force, _) = loads.resultant(&model.nodes, &Vec3::zeros());
    let mass = model.mass();
    assert!((force - mass * g).norm() <= 1e-12 * mass * g.norm());
    let u = LinearBeamSolver::new(&model)
        .unwrap()
        .solve(&loads)
        .unwrap();
    let q = aluminium().density * tube().area() * g.z;
    let ei = aluminium().youngs_modulus * tube().second_moment();
    for (i, x) in model.nodes.iter().enumerate() {
        let y = x.y;
        let exact = q * y * y * (6.0 * l * l - 4.0 * l * y + y * y) / (24.0 * ei);
        let tip = q * l.powi(4) / (8.0 * ei);
        assert!(
            (u.translation[i].z - exact).abs() <= 1e-10 * tip.abs(),
            "node {i}: {} vs {exact}",
            u.translation[i].z
        );
    }
}

/// A uniform cantilever of `n` coupled-section elements along y with independent EA, GJ,
/// EI_y (flap, about local y: deflection along z), EI_z (lag), mass per length and polar mass
/// moment; clamped at node 0 (or free with `free`).
fn section_beam(
    n: usize,
    l: f64,
    s: CoupledSectionStiffness,
    mu: f64,
    ip: f64,
) -> BeamModel<SectionBeamElement> {
    BeamModel {
        nodes: (0..=n)
            .map(|i| Vec3::new(0.0, l * i as f64 / n as f64, 0.0))
            .collect(),
        elements: (0..n)
            .map(|i| SectionBeamElement {
                nodes: [i, i + 1],
                section: ElementSection::Coupled {
                    stiffness: s,
                    mass_per_length: mu,
                    mass_moment_per_length: ip,
                },
                orientation: Vec3::z(),
            })
            .collect(),
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

/// The roots β_n L of the clamped–free frequency equation 1 + cos βL cosh βL = 0 and of the
/// free–free one 1 − cos βL cosh βL = 0 (the first three elastic ones; e.g. L. Meirovitch,
/// *Fundamentals of Vibrations*, 2001, §8.10; R. D. Blevins, *Formulas for Natural Frequency
/// and Mode Shape*, 1979, table 8-1), found by bisection here to 1e-14.
fn beam_roots(clamped_free: bool) -> [f64; 3] {
    let f = |x: f64| {
        if clamped_free {
            1.0 + x.cos() * x.cosh()
        } else {
            1.0 - x.cos() * x.cosh()
        }
    };
    let brackets = if clamped_free {
        [(1.0, 3.0), (4.0, 6.0), (7.0, 9.0)]
    } else {
        [(4.0, 5.5), (7.0, 8.5), (10.0, 11.5)]
    };
    brackets.map(|(a, b)| bisect(f, a, b))
}

fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0);
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if (f(c) > 0.0) == (fa > 0.0) {
            a = c;
        } else {
            b = c;
        }
    }
    0.5 * (a + b)
}

/// The motions of a straight beam along y with uncoupled sections: lag (u_x, θ_z), axial
/// (u_y), flap (u_z, θ_x) and torsion (θ_y).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Lag,
    Axial,
    Flap,
    Torsion,
}

/// The motion a mode shape is (the group of DOF components carrying the most of Σ φ²; the
/// modes of an uncoupled straight beam are pure, the other groups hold round-off only).
fn motion(shape: &flexaero_struct::NodalDisplacements) -> Motion {
    let u = shape.to_vector();
    let e = |c: usize| u.iter().skip(c).step_by(6).map(|v| v * v).sum::<f64>();
    let groups = [
        (Motion::Lag, e(0) + e(5)),
        (Motion::Axial, e(1)),
        (Motion::Flap, e(2) + e(3)),
        (Motion::Torsion, e(4)),
    ];
    groups
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
        .0
}

/// The lowest `count` elastic frequencies [rad/s] of `kind`.
fn frequencies_of(modes: &NaturalModes, kind: Motion, count: usize) -> Vec<f64> {
    modes
        .elastic()
        .filter(|m| motion(&m.shape) == kind)
        .take(count)
        .map(|m| m.omega)
        .collect()
}

/// A cantilever with distinct flap (EI_y) and lag (EI_z) stiffnesses: its first three flap
/// and lag bending frequencies are the Euler–Bernoulli ω_n = (β_n L)² √(EI/(μ L⁴)), its first
/// two torsion frequencies (2n − 1)π/(2L) √(GJ/(ρ I_p)) and axial (2n − 1)π/(2L) √(EA/μ), all
/// within 0.1 % on 40 elements; and the errors of the bending frequencies fall with the mesh
/// (5 → 10 → 20 elements) at the fourth order of the Hermite element (ratio ≥ 12 per halving
/// for the first three flap modes).
#[test]
fn cantilever_frequencies_match_euler_bernoulli_in_every_plane() {
    let l: f64 = 2.0;
    let (ea, gj, ei_flap, ei_lag) = (5.0e7, 4.0e3, 2.0e4, 1.2e5);
    let (mu, ip) = (3.0, 0.01);
    let s = CoupledSectionStiffness::diagonal(ea, gj, ei_flap, ei_lag);
    let roots = beam_roots(true);
    let bending = |ei: f64| roots.map(|r| r * r * (ei / (mu * l.powi(4))).sqrt());
    let odd = |n: usize, c: f64| (2 * n - 1) as f64 * PI / (2.0 * l) * c;
    let errors = |n_el: usize| {
        let model = section_beam(n_el, l, s, mu, ip);
        let k = assemble_stiffness_dense(&model);
        let m = assemble_mass_dense(&model, &MassModel::default());
        let n_free = 6 * n_el;
        let modes = NaturalModes::dense(
            &k,
            &m,
            &model.nodes,
            |d| model.support.is_fixed(d),
            n_free.min(40),
        )
        .unwrap();
        assert_eq!(modes.rigid_body_count(), 0);
        let rel = |got: &[f64], want: &[f64]| -> Vec<f64> {
            assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
            got.iter()
                .zip(want)
                .map(|(g, w)| (g - w).abs() / w)
                .collect()
        };
        let flap = rel(&frequencies_of(&modes, Motion::Flap, 3), &bending(ei_flap));
        let lag = rel(&frequencies_of(&modes, Motion::Lag, 3), &bending(ei_lag));
        let torsion = rel(
            &frequencies_of(&modes, Motion::Torsion, 2),
            &[odd(1, (gj / ip).sqrt()), odd(2, (gj / ip).sqrt())],
        );
        let axial = rel(
            &frequencies_of(&modes, Motion::Axial, 2),
            &[odd(1, (ea / mu).sqrt()), odd(2, (ea / mu).sqrt())],
        );
        (flap, lag, torsion, axial)
    };
    let (f5, _, _, _) = errors(5);
    let (f10, _, _, _) = errors(10);
    let (f20, _, _, _) = errors(20);
    let (f40, lag40, torsion40, axial40) = errors(40);
    eprintln!(
        "flap errors: 5 {f5:?}\n 10 {f10:?}\n 20 {f20:?}\n 40 {f40:?}\n lag {lag40:?} torsion {torsion40:?} axial {axial40:?}"
    );
    for e in f40.iter().chain(&lag40).chain(&torsion40).chain(&axial40) {
        assert!(
            *e < 1e-3,
            "flap {f40:?} lag {lag40:?} torsion {torsion40:?} axial {axial40:?}"
        );
    }
    for k in 0..3 {
        assert!(
            f5[k] / f10[k] >= 12.0 && f10[k] / f20[k] >= 12.0,
            "{f5:?} {f10:?} {f20:?}"
        );
    }
}

/// The free–free uniform beam: six rigid-body modes, then its bending frequencies with the
/// roots of 1 − cos βL cosh βL = 0, first three in each plane within 0.1 % on 40 elements.
#[test]
fn free_free_beam_frequencies_match_euler_bernoulli() {
    let l = 2.0;
    let (ea, gj, ei_flap, ei_lag) = (5.0e7, 4.0e3, 2.0e4, 1.2e5);
    let (mu, ip) = (3.0, 0.01);
    let model = section_beam(
        40,
        l,
        CoupledSectionStiffness::diagonal(ea, gj, ei_flap, ei_lag),
        mu,
        ip,
    );
    let k = assemble_stiffness_dense(&model);
    let m = assemble_mass_dense(&model, &MassModel::default());
    let modes = NaturalModes::dense(&k, &m, &model.nodes, |_| false, 30).unwrap();
    assert_eq!(modes.rigid_body_count(), 6);
    let roots = beam_roots(false);
    for (component, ei) in [(Motion::Flap, ei_flap), (Motion::Lag, ei_lag)] {
        let got = frequencies_of(&modes, component, 3);
        for (g, r) in got.iter().zip(roots) {
            let want = r * r * (ei / (mu * l.powi(4))).sqrt();
            assert!(
                (g - want).abs() / want < 1e-3,
                "{component:?}: {g} vs {want}"
            );
        }
    }
}

/// A cantilever with a tip mass M_t (no rotary inertia): its first two flap frequencies solve
/// 1 + cos βL cosh βL + (M_t/(μL)) βL (cos βL sinh βL − sin βL cosh βL) = 0 (Blevins 1979,
/// table 8-8), within 0.1 % on 40 elements, for M_t/(μL) = 0.5 and 2.
#[test]
fn cantilever_with_a_tip_mass_matches_its_frequency_equation() {
    let l = 2.0;
    let s = CoupledSectionStiffness::diagonal(5.0e7, 4.0e3, 2.0e4, 1.2e5);
    let (mu, ip) = (3.0, 0.01);
    for ratio in [0.5, 2.0] {
        let model = section_beam(40, l, s, mu, ip);
        let tip = PointMass::at_node(40, ratio * mu * l);
        let masses = MassModel {
            point_masses: vec![tip],
            ..Default::default()
        };
        let k = assemble_stiffness_dense(&model);
        let m = assemble_mass_dense(&model, &masses);
        let modes =
            NaturalModes::dense(&k, &m, &model.nodes, |d| model.support.is_fixed(d), 20).unwrap();
        let f = |x: f64| {
            1.0 + x.cos() * x.cosh() + ratio * x * (x.cos() * x.sinh() - x.sin() * x.cosh())
        };
        // Sign changes of f on a fine grid bracket its roots.
        let mut roots = Vec::new();
        let mut x = 0.05;
        while roots.len() < 2 {
            if f(x) * f(x + 0.01) < 0.0 {
                roots.push(bisect(f, x, x + 0.01));
            }
            x += 0.01;
        }
        let got = frequencies_of(&modes, Motion::Flap, 2);
        for (g, r) in got.iter().zip(&roots) {
            let want = r * r * (2.0e4 / (mu * l.powi(4))).sqrt();
            assert!(
                (g - want).abs() / want < 1e-3,
                "M_t/(μL) = {ratio}: {g} vs {want}"
            );
        }
    }
}

/// A massless free DOF is an error naming it (a node with only a point mass and no rotary
/// inertia on a structure … here an element with zero mass and zero polar moment).
#[test]
fn a_degree_of_freedom_without_inertia_is_an_error_naming_it() {
    let model = section_beam(
        3,
        1.0,
        CoupledSectionStiffness::diagonal(1.0, 1.0, 1.0, 1.0),
        1.0,
        0.0,
    );
    let k = assemble_stiffness_dense(&model);
    let m = assemble_mass_dense(&model, &MassModel::default());
    let e = NaturalModes::dense(&k, &m, &model.nodes, |d| model.support.is_fixed(d), 2)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mass matrix is singular") && e.contains("component 4"),
        "{e}"
    );
}

/// `Support::Free` fixes nothing: its natural modes start with six rigid-body modes, and a
/// static solution of it is refused with an error that says what it needs.
#[test]
fn a_free_support_has_six_rigid_body_modes_and_no_static_solution() {
    let mut model = airframe();
    model.support = Support::Free;
    model.validate().unwrap();
    let k = assemble_stiffness_dense(&model);
    let m = assemble_mass_dense(&model, &MassModel::default());
    let modes =
        NaturalModes::dense(&k, &m, &model.nodes, |d| model.support.is_fixed(d), 8).unwrap();
    assert_eq!(modes.rigid_body_count(), 6);
    let e = LinearBeamSolver::new(&model).unwrap_err().to_string();
    assert!(e.contains("free") && e.contains("inertia relief"), "{e}");
}

/// The coupled bend–twist modes of a uniform cantilever whose section couples flap bending
/// and torsion through its stiffness (a CAS composite box: U = ½∫(EI κ² + 2K κ θ' + GJ θ'²),
/// K² = 0.5 EI GJ), against an independent Rayleigh–Ritz solution of the same beam (polynomial
/// bases w = Σ a_i ξ^(i+2), θ = Σ b_j ξ^(j+1), ξ = y/L, 8 terms each, exact integrals; the
/// Ritz frequencies converge from above; 7 and 8 terms agree within 1e-6 on these modes, 2e-4
/// on the fourth, which is left out): the three lowest frequencies of the 40-element
/// coupled-element model within 0.1 %.
#[test]
fn bend_twist_coupled_cantilever_modes_match_a_rayleigh_ritz_solution() {
    let l: f64 = 2.0;
    let (ei, gj): (f64, f64) = (2.0e4, 4.0e3);
    let k_bt = (0.5 * ei * gj).sqrt();
    let (mu, ip) = (3.0, 0.02);
    // Lag and axial far above the flap–torsion modes.
    let s = CoupledSectionStiffness::with_bend_twist(1e10, gj, ei, 1e3 * ei, k_bt);
    let model = section_beam(40, l, s, mu, ip);
    let k = assemble_stiffness_dense(&model);
    let m = assemble_mass_dense(&model, &MassModel::default());
    let fe = NaturalModes::dense(&k, &m, &model.nodes, |d| model.support.is_fixed(d), 4).unwrap();

    let ritz = |n: usize| -> Vec<f64> {
        let size = 2 * n;
        let mut kr = nalgebra::DMatrix::<f64>::zeros(size, size);
        let mut mr = nalgebra::DMatrix::<f64>::zeros(size, size);
        let f = |i: usize| i as f64;
        for i in 0..n {
            for k2 in 0..n {
                // w'' of ξ^(i+2): (i+2)(i+1) ξ^i / L²; θ' of ξ^(j+1): (j+1) ξ^j / L.
                let wi = (f(i) + 2.0) * (f(i) + 1.0);
                let wk = (f(k2) + 2.0) * (f(k2) + 1.0);
                kr[(i, k2)] = ei * wi * wk / l.powi(3) / (f(i) + f(k2) + 1.0);
                mr[(i, k2)] = mu * l / (f(i) + f(k2) + 5.0);
                let tj = f(i) + 1.0;
                let tl = f(k2) + 1.0;
                kr[(n + i, n + k2)] = gj * tj * tl / l / (f(i) + f(k2) + 1.0);
                mr[(n + i, n + k2)] = ip * l / (f(i) + f(k2) + 3.0);
                // Coupling K ∫ w_i'' θ_j' dy.
                let c = k_bt * wi * tl / (l * l) / (f(i) + f(k2) + 1.0);
                kr[(i, n + k2)] = c;
                kr[(n + k2, i)] = c;
            }
        }
        let chol = nalgebra::Cholesky::new(mr).unwrap();
        let linv = chol.l().try_inverse().unwrap();
        let c = &linv * kr * linv.transpose();
        let c = 0.5 * (&c + c.transpose());
        let mut omega: Vec<f64> = c
            .symmetric_eigenvalues()
            .iter()
            .map(|v| v.max(0.0).sqrt())
            .collect();
        omega.sort_by(f64::total_cmp);
        omega
    };
    let (r7, r8) = (ritz(7), ritz(8));
    for j in 0..3 {
        assert!(
            ((r7[j] - r8[j]) / r8[j]).abs() < 1e-6,
            "Ritz not converged: {r7:?} {r8:?}"
        );
        let got = fe.modes[j].omega;
        eprintln!(
            "mode {j}: FE {got}, Ritz {}, {:.2e}",
            r8[j],
            (got - r8[j]) / r8[j]
        );
        assert!(
            ((got - r8[j]) / r8[j]).abs() < 1e-3,
            "mode {j}: {got} vs Ritz {}",
            r8[j]
        );
    }
    // The coupling matters: the uncoupled first flap and torsion frequencies are not these.
    let flap = 1.875_104_068_7_f64.powi(2) * (ei / (mu * l.powi(4))).sqrt();
    assert!((fe.modes[0].omega - flap).abs() / flap > 0.05);
}
