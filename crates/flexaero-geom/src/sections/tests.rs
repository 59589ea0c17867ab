use super::*;
use crate::{ChordLaw, SurfaceDefinition, roll_about_x};

fn section(x: f64, y: f64, z: f64, chord: f64, twist_deg: f64, airfoil: &Airfoil) -> SectionSpec {
    SectionSpec {
        leading_edge: Vec3::new(x, y, z),
        chord,
        twist: twist_deg.to_radians(),
        airfoil: airfoil.clone(),
    }
}

fn sectioned(name: &str, sections: Vec<SectionSpec>, n_span: usize) -> SectionedDefinition {
    SectionedDefinition {
        name: name.into(),
        sections,
        n_span_nodes: n_span,
        n_chord_nodes: 6,
        span_spacing: Spacing::Uniform,
        chord_spacing: Spacing::Cosine,
        symmetric: false,
        twist_axis: 0.25,
    }
}

/// A tapered, swept, linearly twisted, cambered planform with zero dihedral: its two
/// defining sections are the root and the tip.
fn swept_planform(symmetric: bool, spacing: Spacing) -> SurfaceDefinition {
    SurfaceDefinition {
        name: "wing".into(),
        span: 9.0,
        root_chord: 1.4,
        taper: 0.45,
        sweep: 25f64.to_radians(),
        dihedral: 0.0,
        // Two control points: a linear B-spline, θ(u) = θ₀ (1 − u) + θ₁ u.
        twist_control: vec![2f64.to_radians(), -3f64.to_radians()],
        chord_control: Vec::new(),
        n_span_nodes: if symmetric { 9 } else { 17 },
        n_chord_nodes: 6,
        span_spacing: spacing,
        chord_spacing: Spacing::Cosine,
        symmetric,
        origin: Vec3::new(0.3, 0.0, -0.2),
        twist_axis: 0.25,
        chord_law: ChordLaw::Linear,
        airfoil: Airfoil::naca4("2412").unwrap(),
    }
}

/// The sections reproducing [`swept_planform`]: root and tip (and the left tip for a full
/// span).
fn sections_of(p: &SurfaceDefinition) -> SectionedDefinition {
    let half = 0.5 * p.span;
    let tip_x = p.origin.x + half * p.sweep.tan();
    let c_tip = p.root_chord * p.taper;
    let (t0, t1) = (
        p.twist_control[0].to_degrees(),
        p.twist_control[1].to_degrees(),
    );
    let (o, f) = (p.origin, &p.airfoil);
    let root = section(o.x, 0.0, o.z, p.root_chord, t0, f);
    let right = section(tip_x, half, o.z, c_tip, t1, f);
    let list = if p.symmetric {
        vec![root, right]
    } else {
        vec![section(tip_x, -half, o.z, c_tip, t1, f), root, right]
    };
    SectionedDefinition {
        n_span_nodes: p.n_span_nodes,
        span_spacing: p.span_spacing,
        symmetric: p.symmetric,
        ..sectioned("wing", list, p.n_span_nodes)
    }
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

/// (a) A sectioned flat wing (root and tip of a tapered, swept, twisted, cambered planform
/// with zero dihedral) gives the planform's mesh vertices and sections to 1e-12 m: the same
/// stations and the same formulas, so only the rounding of the linear interpolation differs
/// (measured: printed by the test). Half span (uniform and half-cosine spacing) and full span (three
/// sections, uniform).
#[test]
fn sectioned_flat_wing_reproduces_the_planform_mesh() {
    for (symmetric, spacing) in [
        (true, Spacing::Uniform),
        (true, Spacing::Cosine),
        (false, Spacing::Uniform),
    ] {
        let planform = swept_planform(symmetric, spacing);
        let p = planform.build().unwrap();
        let s = sections_of(&planform).build().unwrap();
        assert_eq!(p.mesh.n_span_nodes, s.mesh.n_span_nodes);
        let d = max_distance(&p.mesh.vertices, &s.mesh.vertices);
        println!("symmetric {symmetric} {spacing:?}: max vertex distance {d:e} m");
        assert!(d < 1e-12, "symmetric {symmetric} {spacing:?}: {d:e} m");
        for (a, b) in p.sections.iter().zip(&s.sections) {
            assert!((a.leading_edge - b.leading_edge).norm() < 1e-12);
            assert!((a.chord - b.chord).abs() < 1e-12 && (a.twist - b.twist).abs() < 1e-12);
            // u: |η| on a planform, the arc-length fraction from the first section on a
            // sectioned surface; the same on a half span.
            if symmetric {
                assert!((a.u - b.u).abs() < 1e-12, "u {} vs {}", a.u, b.u);
            }
            assert_eq!((a.roll, b.roll), (0.0, 0.0));
            assert!((a.chord_point(0.7) - b.chord_point(0.7)).norm() < 1e-12);
        }
        // Reference values: trapezoid S = b c_r (1 + λ)/2 and c̄ = (2/3) c_r (1 + λ + λ²)/(1 + λ).
        let (ga, gb) = (&p.definition, &s.definition);
        assert!((ga.planform_area() - gb.planform_area()).abs() < 1e-12);
        assert!((ga.span() - gb.span()).abs() < 1e-12);
        assert!((ga.mean_aerodynamic_chord() - gb.mean_aerodynamic_chord()).abs() < 1e-12);
        // The thick wings agree too (same t̃ for one airfoil).
        let (tp, ts) = (ga.build_thick().unwrap(), gb.build_thick().unwrap());
        assert_eq!(tp.panels, ts.panels);
        assert!(max_distance(&tp.nodes, &ts.nodes) < 1e-12);
    }
}

/// A planform surface's sections are sheared (φ = 0) and their frame is exactly today's:
/// ĉ = (cos θ, 0, −sin θ), n̂ = (sin θ, 0, cos θ), bit for bit.
#[test]
fn planform_sections_have_zero_roll_and_the_sheared_frame_bit_for_bit() {
    let p = swept_planform(true, Spacing::Cosine).build().unwrap();
    for sec in &p.sections {
        assert_eq!(sec.roll, 0.0);
        let (s, c) = sec.twist.sin_cos();
        assert_eq!(sec.chord_direction(), Vec3::new(c, 0.0, -s));
        assert_eq!(sec.up(), Vec3::new(s, 0.0, c));
    }
}

/// (c) A V-tail panel of dihedral γ is the flat panel rotated by γ about x: every vertex to
/// 1e-12 m (measured ~1e-16 m: only the rounding of cos γ, sin γ and atan2 differs); every
/// section has roll γ and its normal is the rotated flat normal. The full (non-symmetric)
/// V-tail's halves have roll −γ and +γ, its root the bisecting roll 0; a symmetric half
/// V-tail keeps its root column on y = 0 (roll 0, the bisector with its mirror image).
#[test]
fn v_tail_is_the_flat_tail_rotated_about_x() {
    let f = Airfoil::naca4("2412").unwrap();
    let gamma = 35f64.to_radians();
    let (b, xt) = (1.5, 0.8);
    let flat = sectioned(
        "flat",
        vec![
            section(0.0, 0.0, 0.0, 1.0, 2.0, &f),
            section(xt, b, 0.0, 0.5, -1.0, &f),
        ],
        9,
    );
    let vee = sectioned(
        "vee",
        vec![
            section(0.0, 0.0, 0.0, 1.0, 2.0, &f),
            section(xt, b * gamma.cos(), b * gamma.sin(), 0.5, -1.0, &f),
        ],
        9,
    );
    let (fl, ve) = (flat.build().unwrap(), vee.build().unwrap());
    let rotated: Vec<Vec3> = fl
        .mesh
        .vertices
        .iter()
        .map(|v| roll_about_x(gamma, *v))
        .collect();
    let d = max_distance(&rotated, &ve.mesh.vertices);
    assert!(d < 1e-12, "{d:e} m");
    for (a, s) in fl.sections.iter().zip(&ve.sections) {
        assert!((s.roll - gamma).abs() < 1e-15);
        assert!((s.up() - roll_about_x(gamma, a.up())).norm() < 1e-15);
        assert!((s.chord_direction() - roll_about_x(gamma, a.chord_direction())).norm() < 1e-15);
    }
    // Full V-tail: left tip, root, right tip.
    let full = sectioned(
        "vee",
        vec![
            section(xt, -b * gamma.cos(), b * gamma.sin(), 0.5, -1.0, &f),
            section(0.0, 0.0, 0.0, 1.0, 2.0, &f),
            section(xt, b * gamma.cos(), b * gamma.sin(), 0.5, -1.0, &f),
        ],
        17,
    )
    .build()
    .unwrap();
    assert_eq!(
        full.definition.sectioned().unwrap().panels_per_segment(),
        [8, 8]
    );
    for (j, s) in full.sections.iter().enumerate() {
        let expected = match j {
            0..8 => -gamma,
            8 => 0.0,
            _ => gamma,
        };
        assert!((s.roll - expected).abs() < 1e-15, "column {j}: {}", s.roll);
    }
    // Right half (columns 8.. but the root) is the rotated flat tail.
    for j in 9..17 {
        for i in 0..6 {
            let v = full.mesh.vertex(i, j);
            assert!((v - rotated[i * 9 + (j - 8)]).norm() < 1e-12);
        }
    }
    // Symmetric half V-tail: root column on the symmetry plane.
    let half = SectionedDefinition {
        symmetric: true,
        ..vee.clone()
    }
    .build()
    .unwrap();
    assert_eq!(half.sections[0].roll, 0.0);
    assert!((0..6).all(|i| half.mesh.vertex(i, 0).y == 0.0));
    assert!(
        half.sections[1..]
            .iter()
            .all(|s| (s.roll - gamma).abs() < 1e-15)
    );
}

/// (d) A winglet: a flat tapered panel to a kink and a vertical panel above it. The mesh is
/// continuous (the kink column is shared: one column, the kink section's leading edge to
/// 1e-15 m), columns are shared 8 : 2 by the segment lengths 4 m : 1 m, the kink column has the
/// bisecting roll 45°, and the reference values are the hand-computed ones (to 1e-14):
/// S = 2 (½(1 + 0.6)·4 + ½(0.6 + 0.3)·1) = 7.3 m², b = 2 (4 + 1) = 10 m,
/// c̄ = (4 (1 + 0.6 + 0.36)/3 + (0.36 + 0.18 + 0.09)/3) / (3.2 + 0.45) = 8.47/10.95 m.
#[test]
fn winglet_builds_a_continuous_mesh_with_the_bisecting_kink() {
    let f = Airfoil::naca0012();
    let def = SectionedDefinition {
        symmetric: true,
        ..sectioned(
            "winglet",
            vec![
                section(0.0, 0.0, 0.0, 1.0, 0.0, &f),
                section(0.2, 4.0, 0.0, 0.6, 0.0, &f),
                section(0.5, 4.0, 1.0, 0.3, 0.0, &f),
            ],
            11,
        )
    };
    assert_eq!(def.panels_per_segment(), [8, 2]);
    let s = def.build().unwrap();
    assert_eq!(s.mesh.n_span_nodes, 11);
    let kink = &s.sections[8];
    assert!((kink.roll - 45f64.to_radians()).abs() < 1e-15);
    assert!((kink.leading_edge - Vec3::new(0.2, 4.0, 0.0)).norm() < 1e-15);
    assert!((kink.u - 0.8).abs() < 1e-15);
    assert!(
        s.sections[9..]
            .iter()
            .all(|c| (c.roll - 0.5 * PI).abs() < 1e-15)
    );
    assert!(s.sections[..8].iter().all(|c| c.roll == 0.0));
    assert_eq!((s.sections[0].u, s.sections[10].u), (0.0, 1.0));
    // Continuity: neighbouring columns are one panel width apart (0.5 m in the y-z plane on
    // both segments), nowhere more.
    for j in 0..10 {
        for i in 0..6 {
            let d = s.mesh.vertex(i, j + 1) - s.mesh.vertex(i, j);
            assert!(d.y.hypot(d.z) < 0.5 + 1e-12, "row {i} column {j}: {d:?}");
        }
    }
    // The upper panel is vertical: its columns' trailing edges are at y = 4.
    for j in 8..11 {
        assert!((s.mesh.vertex(5, j).y - 4.0).abs() < 1e-15);
    }
    let g = &s.definition;
    assert!((g.planform_area() - 7.3).abs() < 1e-14);
    assert!((g.span() - 10.0).abs() < 1e-14);
    assert!((g.mean_aerodynamic_chord() - 8.47 / 10.95).abs() < 1e-14);
    assert!((g.aspect_ratio() - 100.0 / 7.3).abs() < 1e-12);
    // The thick winglet closes and is a valid panel mesh (validated in build_thick).
    let thick = g.build_thick().unwrap();
    assert_eq!(thick.wake_edges.len(), 10);
}

/// Airfoils interpolate between sections: halfway along a segment from NACA 0012 to 4412
/// the camber is half the 4412's and t/c stays 0.12.
#[test]
fn camber_and_thickness_interpolate_between_the_sections_airfoils() {
    let a = Airfoil::naca0012();
    let b = Airfoil::naca4("4412").unwrap();
    let def = SectionedDefinition {
        n_chord_nodes: 5,
        chord_spacing: Spacing::Uniform,
        ..sectioned(
            "wing",
            vec![
                section(0.0, 0.0, 0.0, 1.0, 0.0, &a),
                section(0.0, 2.0, 0.0, 1.0, 0.0, &b),
            ],
            3,
        )
    };
    let s = def.build().unwrap();
    // Column 1 at t = 1/2, ξ = 1/2 (row 2): z = ½ z_c,4412(½).
    let z = s.mesh.vertex(2, 1).z;
    assert!((z - 0.5 * b.camber(0.5)).abs() < 1e-15, "{z}");
    assert!((s.sections[1].thickness_to_chord - 0.12).abs() < 2e-3);
    assert!(def.common_airfoil().is_none());
}

/// Bad sections give one clear error naming what is wrong.
#[test]
fn bad_sections_are_rejected_with_the_field_named() {
    let f = Airfoil::naca0012();
    let good = || {
        sectioned(
            "fin",
            vec![
                section(0.0, 0.0, 0.0, 1.0, 0.0, &f),
                section(0.3, 0.0, 1.2, 0.6, 0.0, &f),
            ],
            5,
        )
    };
    good().validate().unwrap();
    let err = |d: SectionedDefinition| d.validate().unwrap_err().to_string();
    let mut one = good();
    one.sections.truncate(1);
    assert!(err(one).contains("sections (count) = 1"));
    let mut negative = good();
    negative.sections[1].chord = -0.2;
    assert!(err(negative).contains("sections.chord = -0.2"));
    let mut same = good();
    same.sections[1].leading_edge = same.sections[0].leading_edge;
    assert!(err(same).contains("must not coincide"));
    let mut along_x = good();
    along_x.sections[1].leading_edge = Vec3::new(2.0, 0.0, 0.0);
    assert!(err(along_x).contains("along x only"));
    let mut left = good();
    left.symmetric = true;
    left.sections[1].leading_edge.y = -0.1;
    assert!(err(left).contains("for a symmetric surface"));
    let mut nan = good();
    nan.sections[0].leading_edge.z = f64::NAN;
    assert!(err(nan).contains("sections.leading_edge.z = NaN"));
    let mut few = good();
    few.sections.push(section(0.5, 0.0, 2.0, 0.4, 0.0, &f));
    few.n_span_nodes = 2;
    assert!(err(few).contains("n_span_nodes = 2"));
}
