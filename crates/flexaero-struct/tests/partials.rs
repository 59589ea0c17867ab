//! Finite-difference checks of the exact tube-beam partials (beam::partials) on a small,
//! non-trivial frame: six elements on a swept, cranked, dihedral spar line with tapered
//! sections, displacements and adjoints from real solves.
//!
//! Every partial is compared with the fourth-order central difference
//! (−F(2h) + 8F(h) − 8F(−h) + F(−2h)) / (12h) of the primal function, per component, to
//! |exact − fd| ≤ 1e-6 |fd| + 1e-10 × scale, where scale is the larger of the block's largest
//! |fd| and |F|/x_ref (x_ref the size of the quantity: t_e, r_e, 1 m for node coordinates,
//! max |u| for displacements), so a block that is zero in exact arithmetic is held to the
//! rounding noise of the differences (≈ 1.5 ε |F| / h). The steps are `POLYNOMIAL_STEPS` and
//! `STRESS_STEPS` below (with their reasons) and 1e-6 max |u| for u (the failure values are
//! homogeneous of degree 1 in u and smooth away from zero stresses; E h / L ≈ 80 kPa ≪ the
//! smallest axial stress). Rounding: ≈ ε × (magnitudes cancelled) / h, below 1e-8 relative
//! here.

use flexaero_core::Vec3;
use flexaero_struct::beam::assemble_stiffness_dense;
use flexaero_struct::beam::partials::{
    BeamDesignGradient, KsBeam, failure_values_vjp, gravity_loads_vjp, ks_failure_gradient,
    ks_failure_gradient_many, mass_gradient, outer_radii, set_node_positions, set_outer_radii,
    set_wall_thicknesses, stiffness_thickness_vjp, stiffness_vjp,
    thickness_radius_margins_jacobian, wall_thicknesses,
};
use flexaero_struct::{
    BeamElement, BeamModel, IsotropicMaterial, LinearBeamSolver, NodalDisplacements, NodalLoads,
    StructError, Support, TubeSection, element_stresses, failure_values, ks_failure,
    thickness_radius_margins,
};

const N_EL: usize = 6;
const GRAVITY: Vec3 = Vec3::new(0.0, 0.0, -9.80665);
/// Steps (relative for t and r, absolute in m for node coordinates) for K u, m and W:
/// polynomials of degree ≤ 4 in t and r (the four-point formula is exact for them, so a large
/// step only lowers the rounding noise); in X, ψᵀ K u varies through the frame on the scale
/// of the element (1.1 m) but its rounding noise is large (K u cancels the rigid part of
/// metre-size displacements): measured, the truncation error is 3e-5 of the block's scale at
/// h = 1e-2 m (so ≈ 3e-11 at 3e-4 m, scaling as h⁴) and the rounding ≈ 1e-9 at 3e-4 m.
const POLYNOMIAL_STEPS: (f64, f64) = (1e-2, 3e-4);
/// Steps for the stresses: rational in r (truncation (h/r)⁴ ≈ 1e-12) and, in X, sensitive
/// through the frame rotation acting on the large displacements (δσ ≈ E |Δu| h / L²), so
/// 1e-5 m keeps every axial stress far from its zero crossing.
const STRESS_STEPS: (f64, f64) = (1e-3, 1e-5);

/// A cranked, swept, dihedral half-wing spar (7 nodes, root at 0, clamped there), tapered
/// radius and thickness, orientation (0, 0, 1).
fn model() -> BeamModel {
    let nodes = (0..=N_EL)
        .map(|j| {
            let y = 1.1 * j as f64;
            // Sweep 0.12 y, a crank at node 3 (more sweep outboard), dihedral growing as y².
            let x = 0.12 * y + if j > 3 { 0.15 * (y - 3.3) } else { 0.0 };
            let z = 0.01 * y * y;
            Vec3::new(x, y, z)
        })
        .collect();
    let material = IsotropicMaterial::aluminium_7075();
    let elements = (0..N_EL)
        .map(|e| BeamElement {
            nodes: [e, e + 1],
            section: TubeSection {
                outer_radius: 0.06 - 0.006 * e as f64,
                wall_thickness: 0.005 - 0.0005 * e as f64,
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

/// Lift-, drag- and torque-like loads with weight, plus an outboard (tension) force of 600 N per
/// node: a non-trivial displacement state whose element ends all carry axial force, both
/// bending moments and torque. The tension keeps every axial stress ≥ 1 MPa, far from the
/// kink of |σ| in the von Mises stress at σ = 0 (a wing's own axial stress is ~1e-3 of its
/// bending stress, and a finite difference across the kink is meaningless).
fn loads(m: &BeamModel) -> NodalLoads {
    let mut f = m.gravity_loads(GRAVITY);
    for j in 1..m.nodes.len() {
        let s = j as f64;
        f.force[j] += Vec3::new(40.0 + 5.0 * s, 600.0, 450.0 - 30.0 * s);
        f.moment[j] += Vec3::new(15.0, -80.0 + 9.0 * s, 25.0);
    }
    f
}

/// The real displacement state u (K u = f) and an adjoint-like field ψ (K ψ = g for another
/// load g), both from the solver.
fn states(m: &BeamModel) -> (NodalDisplacements, NodalDisplacements) {
    let solver = LinearBeamSolver::new(m).unwrap();
    let u = solver.solve(&loads(m)).unwrap();
    let mut g = NodalLoads::zeros(m.nodes.len());
    for j in 1..m.nodes.len() {
        let s = j as f64;
        g.force[j] = Vec3::new((1.3 * s).sin(), (0.7 * s).cos(), 1.0 + 0.2 * s) * 300.0;
        g.moment[j] = Vec3::new((0.4 * s).cos(), -1.0, (2.1 * s).sin()) * 50.0;
    }
    let psi = solver.solve(&g).unwrap();
    (u, psi)
}

fn dot_fields(a: &NodalDisplacements, b: &NodalDisplacements) -> f64 {
    a.to_vector()
        .iter()
        .zip(b.to_vector())
        .map(|(x, y)| x * y)
        .sum()
}

/// ψᵀ K u with K assembled densely (the primal of `stiffness_vjp`).
fn psi_k_u(m: &BeamModel, u: &NodalDisplacements, psi: &NodalDisplacements) -> f64 {
    let k = assemble_stiffness_dense(m);
    let (uv, pv) = (u.to_vector(), psi.to_vector());
    let mut s = 0.0;
    for i in 0..uv.len() {
        let mut row = 0.0;
        for (j, uj) in uv.iter().enumerate() {
            row += k[(i, j)] * uj;
        }
        s += pv[i] * row;
    }
    s
}

/// The study's KS pipeline (crates/flexaero/src/study.rs, `reduce_parts`): element_stresses →
/// failure_values → each value repeated `multiplicity` times → ks_failure.
fn study_ks(m: &BeamModel, u: &NodalDisplacements, rho: f64, multiplicity: usize) -> f64 {
    let failure = failure_values(m, &element_stresses(m, u));
    let mut all = Vec::new();
    for _ in 0..multiplicity {
        all.extend_from_slice(&failure);
    }
    ks_failure(&all, rho)
}

/// Fourth-order central difference of `f` in one scalar set by `set(model, value)`.
fn fd4(x0: f64, h: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    (-f(x0 + 2.0 * h) + 8.0 * f(x0 + h) - 8.0 * f(x0 - h) + f(x0 - 2.0 * h)) / (12.0 * h)
}

/// Asserts exact vs finite-difference values component by component (module tolerance);
/// `floor_scale` = |F|/x_ref.
fn assert_close(what: &str, exact: &[f64], fd: &[f64], floor_scale: f64) {
    assert_eq!(exact.len(), fd.len());
    let scale = fd.iter().fold(floor_scale.abs(), |a, b| a.max(b.abs()));
    assert!(scale > 0.0, "{what}: no scale");
    for (i, (a, b)) in exact.iter().zip(fd).enumerate() {
        assert!(
            (a - b).abs() <= 1e-6 * b.abs() + 1e-10 * scale,
            "{what}[{i}]: exact {a:e} vs fd {b:e} (scale {scale:e})"
        );
    }
}

/// Finite differences of `f` w.r.t. every t_e, r_e and X_j component.
fn fd_design(
    m: &BeamModel,
    f: &dyn Fn(&BeamModel) -> f64,
    (section_step, node_step): (f64, f64),
) -> BeamDesignGradient {
    let mut out = BeamDesignGradient::zeros(m.elements.len(), m.nodes.len());
    for e in 0..m.elements.len() {
        let t0 = m.elements[e].section.wall_thickness;
        out.thickness[e] = fd4(t0, section_step * t0, |t| {
            let mut p = m.clone();
            p.elements[e].section.wall_thickness = t;
            f(&p)
        });
        let r0 = m.elements[e].section.outer_radius;
        out.radius[e] = fd4(r0, section_step * r0, |r| {
            let mut p = m.clone();
            p.elements[e].section.outer_radius = r;
            f(&p)
        });
    }
    for j in 0..m.nodes.len() {
        for c in 0..3 {
            out.nodes[j][c] = fd4(m.nodes[j][c], node_step, |x| {
                let mut p = m.clone();
                p.nodes[j][c] = x;
                f(&p)
            });
        }
    }
    out
}

fn flat_nodes(v: &[Vec3]) -> Vec<f64> {
    v.iter().flat_map(|x| x.iter().copied()).collect()
}

fn assert_design_close(
    what: &str,
    m: &BeamModel,
    f: &dyn Fn(&BeamModel) -> f64,
    exact: &BeamDesignGradient,
    steps: (f64, f64),
) {
    let fd = fd_design(m, f, steps);
    let f0 = f(m).abs();
    let t_min = wall_thicknesses(m)
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let r_min = outer_radii(m).iter().copied().fold(f64::INFINITY, f64::min);
    assert_close(
        &format!("{what} d/dt"),
        &exact.thickness,
        &fd.thickness,
        f0 / t_min,
    );
    assert_close(
        &format!("{what} d/dr"),
        &exact.radius,
        &fd.radius,
        f0 / r_min,
    );
    assert_close(
        &format!("{what} d/dX"),
        &flat_nodes(&exact.nodes),
        &flat_nodes(&fd.nodes),
        f0,
    );
}

/// Finite differences of `f` w.r.t. every displacement component, and |F|/max |u|.
fn fd_displacements(
    u: &NodalDisplacements,
    f: &dyn Fn(&NodalDisplacements) -> f64,
) -> (Vec<f64>, f64) {
    let uv = u.to_vector();
    let umax = uv.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let fd = (0..uv.len())
        .map(|i| {
            fd4(uv[i], 1e-6 * umax, |x| {
                let mut v = uv.clone();
                v[i] = x;
                f(&NodalDisplacements::from_vector(&v))
            })
        })
        .collect();
    (fd, f(u).abs() / umax)
}

/// Σ_j ∂F/∂X_j = 0 for a function invariant to a rigid translation of all nodes (1e-9 of the
/// largest component: rounding of the per-element sums).
fn assert_translation_invariant(what: &str, g: &BeamDesignGradient) {
    let sum: Vec3 = g.nodes.iter().sum();
    let scale = g.nodes.iter().fold(0.0_f64, |a, x| a.max(x.amax()));
    assert!(
        sum.amax() <= 1e-9 * scale,
        "{what}: Σ ∂F/∂X = {sum:?}, scale {scale:e}"
    );
}

#[test]
fn stiffness_vjp_matches_finite_differences_in_thickness_radius_and_nodes() {
    let m = model();
    let (u, psi) = states(&m);
    let exact = stiffness_vjp(&m, &u, &psi).unwrap();
    assert_design_close(
        "psi^T K u",
        &m,
        &|p| psi_k_u(p, &u, &psi),
        &exact,
        POLYNOMIAL_STEPS,
    );
    // The first slice (t only, through the global 12×12 ∂K_e/∂t) gives the same thickness
    // partials: the same expression summed in another order, so equal to rounding amplified by
    // the cancellation in ψᵀ K_e u: 1e-10 of the largest entry.
    let t_only = stiffness_thickness_vjp(&m, &u, &psi).unwrap();
    let t_scale = t_only.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    for (a, b) in exact.thickness.iter().zip(&t_only) {
        assert!((a - b).abs() <= 1e-10 * t_scale, "{a} vs {b}");
    }
    assert_translation_invariant("psi^T K u", &exact);
}

#[test]
fn mass_gradient_matches_finite_differences_and_eulers_homogeneity() {
    let m = model();
    let exact = mass_gradient(&m).unwrap();
    assert_design_close("mass", &m, &|p| p.mass(), &exact, POLYNOMIAL_STEPS);
    assert_translation_invariant("mass", &exact);
    // m = Σ ρ A L is homogeneous of degree 1 in the node positions and of degree 2 in (t, r):
    // Σ X_j · ∂m/∂X_j = m and Σ (t ∂m/∂t + r ∂m/∂r) = 2m (Euler's theorem), to rounding 1e-13.
    let mass = m.mass();
    let deg1: f64 = m
        .nodes
        .iter()
        .zip(&exact.nodes)
        .map(|(x, g)| x.dot(g))
        .sum();
    assert!((deg1 - mass).abs() <= 1e-13 * mass, "{deg1} vs {mass}");
    let deg2: f64 = (0..N_EL)
        .map(|e| {
            let s = &m.elements[e].section;
            s.wall_thickness * exact.thickness[e] + s.outer_radius * exact.radius[e]
        })
        .sum();
    assert!(
        (deg2 - 2.0 * mass).abs() <= 1e-13 * mass,
        "{deg2} vs {}",
        2.0 * mass
    );
}

#[test]
fn gravity_loads_vjp_matches_finite_differences() {
    let m = model();
    let (_, psi) = states(&m);
    let psi_loads = NodalLoads {
        force: psi.translation.clone(),
        moment: psi.rotation.clone(),
    };
    let primal = |p: &BeamModel| {
        let w = p.gravity_loads(GRAVITY);
        w.force
            .iter()
            .zip(&psi_loads.force)
            .map(|(f, q)| f.dot(q))
            .sum::<f64>()
    };
    let exact = gravity_loads_vjp(&m, GRAVITY, &psi_loads).unwrap();
    assert_design_close("psi^T W", &m, &primal, &exact, POLYNOMIAL_STEPS);
}

#[test]
fn failure_values_vjp_matches_finite_differences_in_u_and_design() {
    let m = model();
    let (u, _) = states(&m);
    let weights: Vec<f64> = (0..2 * N_EL)
        .map(|i| 0.3 + (1.7 * i as f64).sin())
        .collect();
    let primal = |p: &BeamModel, u: &NodalDisplacements| {
        failure_values(p, &element_stresses(p, u))
            .iter()
            .zip(&weights)
            .map(|(g, w)| g * w)
            .sum::<f64>()
    };
    let exact = failure_values_vjp(&m, &u, &weights).unwrap();
    // Closed form: at fixed u the tube stresses σ = E ε, σ_b = E κ r_o, τ = G θ' r_o do not
    // depend on the wall thickness (EA/A, EI/I, GJ/J cancel), so ∂g/∂t|_u = 0 exactly; the
    // sum of products that gives it cancels to rounding, 1e-12 of |F|/t_min.
    let f0 = primal(&m, &u).abs();
    let t_min = wall_thicknesses(&m)
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    for d in &exact.design.thickness {
        assert!(d.abs() <= 1e-12 * f0 / t_min, "{d}");
    }
    assert_design_close("w^T g", &m, &|p| primal(p, &u), &exact.design, STRESS_STEPS);
    let (fd_u, floor) = fd_displacements(&u, &|v| primal(&m, v));
    assert_close("w^T g d/du", &exact.displacements.to_vector(), &fd_u, floor);
}

#[test]
fn ks_failure_equals_the_study_pipeline_and_its_gradient_matches_finite_differences() {
    let m = model();
    let (u, _) = states(&m);
    let rho = 50.0;
    let g = failure_values(&m, &element_stresses(&m, &u));
    // The state is meaningful: the failure values spread over more than 0.3, the largest within
    // 0.5 of the allowable (so several values carry KS weight).
    let gmax = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let gmin = g.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(gmax - gmin > 0.3 && gmax > -0.5, "{g:?}");
    for multiplicity in [1, 2] {
        let ks = ks_failure_gradient(&m, &u, rho, multiplicity).unwrap();
        // Same operations in the same order: identical to the last bit.
        assert_eq!(ks.value, study_ks(&m, &u, rho, multiplicity));
        let ks_of = |p: &BeamModel| study_ks(p, &u, rho, multiplicity);
        assert_design_close(
            &format!("KS (x{multiplicity})"),
            &m,
            &ks_of,
            &ks.gradient.design,
            STRESS_STEPS,
        );
        assert_translation_invariant("KS", &ks.gradient.design);
        let (fd_u, floor) = fd_displacements(&u, &|v| study_ks(&m, v, rho, multiplicity));
        assert_close(
            &format!("KS (x{multiplicity}) d/du"),
            &ks.gradient.displacements.to_vector(),
            &fd_u,
            floor,
        );
    }
}

/// Two beams aggregated together as the study does (the mirrored wing spar, multiplicity 2,
/// then a thinner unmirrored spar elsewhere, multiplicity 1): the value equals the study's
/// concatenation to the last bit, and each beam's gradient matches central differences of the
/// combined KS (tolerances as above). ρ = 20 gives both beams KS weight.
#[test]
fn ks_over_two_beams_equals_the_study_and_matches_finite_differences() {
    let wing = model();
    let mut fin = model();
    for x in &mut fin.nodes {
        x.x += 2.0;
    }
    for el in &mut fin.elements {
        el.section.wall_thickness *= 0.9;
    }
    let (u_wing, _) = states(&wing);
    let (u_fin, _) = states(&fin);
    let rho = 20.0;
    let combined =
        |w: &BeamModel, uw: &NodalDisplacements, f: &BeamModel, uf: &NodalDisplacements| {
            let mut all = Vec::new();
            for (m, u, times) in [(w, uw, 2), (f, uf, 1)] {
                let g = failure_values(m, &element_stresses(m, u));
                for _ in 0..times {
                    all.extend_from_slice(&g);
                }
            }
            ks_failure(&all, rho)
        };
    let ks = ks_failure_gradient_many(
        &[
            KsBeam {
                model: &wing,
                displacements: &u_wing,
                multiplicity: 2,
            },
            KsBeam {
                model: &fin,
                displacements: &u_fin,
                multiplicity: 1,
            },
        ],
        rho,
    )
    .unwrap();
    assert_eq!(ks.value, combined(&wing, &u_wing, &fin, &u_fin));
    // Both beams carry weight: each gradient's largest displacement partial is within a
    // factor 1e3 of the other's.
    let peak = |g: &flexaero_struct::beam::partials::BeamFunctionGradient| {
        g.displacements
            .to_vector()
            .iter()
            .fold(0.0_f64, |a, b| a.max(b.abs()))
    };
    let (p0, p1) = (peak(&ks.gradients[0]), peak(&ks.gradients[1]));
    assert!(p0 > 1e-3 * p1 && p1 > 1e-3 * p0, "{p0} vs {p1}");
    assert_design_close(
        "KS wing",
        &wing,
        &|p| combined(p, &u_wing, &fin, &u_fin),
        &ks.gradients[0].design,
        STRESS_STEPS,
    );
    assert_design_close(
        "KS fin",
        &fin,
        &|p| combined(&wing, &u_wing, p, &u_fin),
        &ks.gradients[1].design,
        STRESS_STEPS,
    );
    let (fd_u, floor) = fd_displacements(&u_fin, &|v| combined(&wing, &u_wing, &fin, v));
    assert_close(
        "KS fin d/du",
        &ks.gradients[1].displacements.to_vector(),
        &fd_u,
        floor,
    );
    let (fd_u, floor) = fd_displacements(&u_wing, &|v| combined(&wing, v, &fin, &u_fin));
    assert_close(
        "KS wing d/du",
        &ks.gradients[0].displacements.to_vector(),
        &fd_u,
        floor,
    );
    assert!(matches!(
        ks_failure_gradient_many(&[], rho),
        Err(StructError::Empty { what: "beams" })
    ));
}

#[test]
fn mirrored_half_adds_ln2_over_rho_and_keeps_the_gradient() {
    // KS of every value twice = KS + ln(2)/ρ exactly (Σ doubles inside the log), so the
    // gradients agree; 1e-12 relative for rounding of the log and the weight sums.
    let m = model();
    let (u, _) = states(&m);
    let rho = 80.0;
    let one = ks_failure_gradient(&m, &u, rho, 1).unwrap();
    let two = ks_failure_gradient(&m, &u, rho, 2).unwrap();
    let expected = one.value + std::f64::consts::LN_2 / rho;
    assert!((two.value - expected).abs() <= 1e-12 * expected.abs().max(1.0));
    let (a, b) = (
        one.gradient.displacements.to_vector(),
        two.gradient.displacements.to_vector(),
    );
    let scale = a.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * scale, "{x} vs {y}");
    }
    for (x, y) in one
        .gradient
        .design
        .radius
        .iter()
        .zip(&two.gradient.design.radius)
    {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-300), "{x} vs {y}");
    }
}

#[test]
fn margins_and_their_jacobian_match_the_definition() {
    let m = model();
    let j = thickness_radius_margins_jacobian(&m);
    assert_eq!(j.values, thickness_radius_margins(&m));
    for e in 0..N_EL {
        let s = &m.elements[e].section;
        // t − r is exact in floating point up to one rounding.
        assert_eq!(j.values[e], s.wall_thickness - s.outer_radius);
        // ∂(t − r)/∂t = 1, ∂/∂r = −1: central differences of a linear function are exact to
        // rounding (1e-9 with h = 1e-6 m on values ~1e-2 m).
        let h = 1e-6;
        let mut p = m.clone();
        p.elements[e].section.wall_thickness += h;
        let dt = (thickness_radius_margins(&p)[e] - j.values[e]) / h;
        let mut p = m.clone();
        p.elements[e].section.outer_radius += h;
        let dr = (thickness_radius_margins(&p)[e] - j.values[e]) / h;
        assert!((dt - j.thickness[e]).abs() < 1e-9 && j.thickness[e] == 1.0);
        assert!((dr - j.radius[e]).abs() < 1e-9 && j.radius[e] == -1.0);
    }
}

#[test]
fn setters_round_trip_and_reject_bad_arrays_without_changing_the_model() {
    let mut m = model();
    let radii: Vec<f64> = (0..N_EL).map(|e| 0.07 - 0.005 * e as f64).collect();
    let thick: Vec<f64> = (0..N_EL).map(|e| 0.003 + 0.0002 * e as f64).collect();
    let nodes: Vec<Vec3> = m.nodes.iter().map(|x| x * 1.01).collect();
    set_outer_radii(&mut m, &radii).unwrap();
    set_wall_thicknesses(&mut m, &thick).unwrap();
    set_node_positions(&mut m, &nodes).unwrap();
    assert_eq!(outer_radii(&m), radii);
    assert_eq!(wall_thicknesses(&m), thick);
    assert_eq!(m.nodes, nodes);
    assert!(m.validate().is_ok());

    let before = m.clone();
    let mut bad = radii.clone();
    bad[3] = -0.01;
    assert!(matches!(
        set_outer_radii(&mut m, &bad),
        Err(StructError::OutOfRange { name: "outer_radius [m]", value, element: Some(3), .. })
            if value == -0.01
    ));
    bad[3] = f64::NAN;
    assert!(matches!(
        set_wall_thicknesses(&mut m, &bad),
        Err(StructError::OutOfRange {
            name: "wall_thickness [m]",
            element: Some(3),
            ..
        })
    ));
    assert!(matches!(
        set_outer_radii(&mut m, &radii[..4]),
        Err(StructError::LengthMismatch {
            expected: N_EL,
            found: 4,
            ..
        })
    ));
    let mut bad_nodes = nodes.clone();
    bad_nodes[2].y = f64::INFINITY;
    assert!(matches!(
        set_node_positions(&mut m, &bad_nodes),
        Err(StructError::NonFiniteNode { node: 2, .. })
    ));
    assert_eq!(m, before);
}

#[test]
fn bad_inputs_to_the_gradients_are_errors() {
    let m = model();
    let (u, psi) = states(&m);
    for rho in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            ks_failure_gradient(&m, &u, rho, 1),
            Err(StructError::OutOfRange {
                name: "rho_ks [-]",
                ..
            })
        ));
    }
    assert!(matches!(
        ks_failure_gradient(&m, &u, 50.0, 3),
        Err(StructError::OutOfRange { name: "multiplicity [-]", value, .. }) if value == 3.0
    ));
    let short = NodalDisplacements::zeros(3);
    assert!(matches!(
        ks_failure_gradient(&m, &short, 50.0, 1),
        Err(StructError::LengthMismatch {
            expected: 7,
            found: 3,
            ..
        })
    ));
    let mut nan = u.clone();
    nan.rotation[4].x = f64::NAN;
    assert!(stiffness_vjp(&m, &nan, &psi).is_err());
    assert!(failure_values_vjp(&m, &u, &[1.0; 5]).is_err());
    let mut broken = m.clone();
    broken.nodes[2] = broken.nodes[1];
    assert!(matches!(
        mass_gradient(&broken),
        Err(StructError::OutOfRange {
            element: Some(1),
            ..
        })
    ));
    // The model itself is valid and its states solve: the errors above come from the inputs.
    assert!(dot_fields(&u, &psi).is_finite());
}
