//! Surfaces defined by sections through the vortex lattice: a sectioned flat wing solves as
//! its planform, and a vertical fin in sideslip as the same wing laid flat at incidence.

use flexaero_aero::{FreeStream, ReferenceValues, VlmSettings, VortexLatticeSolver};
use flexaero_core::Vec3;
use flexaero_geom::{
    Airfoil, ChordLaw, SectionSpec, SectionedDefinition, Spacing, SurfaceDefinition, SurfaceMesh,
};

fn section(le: [f64; 3], chord: f64, twist_deg: f64, airfoil: &Airfoil) -> SectionSpec {
    SectionSpec {
        leading_edge: Vec3::from(le),
        chord,
        twist: twist_deg.to_radians(),
        airfoil: airfoil.clone(),
    }
}

fn coefficients(mesh: &SurfaceMesh, flow: &FreeStream, r: &ReferenceValues) -> [f64; 4] {
    let solution = VortexLatticeSolver::new(VlmSettings::default())
        .solve(std::slice::from_ref(mesh), flow)
        .expect("valid input");
    let c = solution.coefficients(flow, r);
    [c.cl, c.cdi_trefftz, c.cdi_near_field, c.cy]
}

/// (a) The two-section description of a tapered, swept, linearly twisted, cambered half wing
/// (zero dihedral, uniform spanwise spacing) gives the planform's CL and CDi (Trefftz and near
/// field) to 1e-12: the meshes agree to 1e-15 m, so only rounding separates the solves.
#[test]
fn sectioned_flat_wing_gives_the_planform_cl_and_cdi() {
    let airfoil = Airfoil::naca4("2412").unwrap();
    let planform = SurfaceDefinition {
        name: "wing".into(),
        span: 9.0,
        root_chord: 1.4,
        taper: 0.45,
        sweep: 25f64.to_radians(),
        dihedral: 0.0,
        twist_control: vec![2f64.to_radians(), -3f64.to_radians()],
        chord_control: Vec::new(),
        n_span_nodes: 13,
        n_chord_nodes: 5,
        span_spacing: Spacing::Uniform,
        chord_spacing: Spacing::Uniform,
        symmetric: true,
        origin: Vec3::zeros(),
        twist_axis: 0.25,
        chord_law: ChordLaw::Linear,
        airfoil: airfoil.clone(),
    };
    let tip_x = 4.5 * 25f64.to_radians().tan();
    let sections = SectionedDefinition {
        name: "wing".into(),
        sections: vec![
            section([0.0, 0.0, 0.0], 1.4, 2.0, &airfoil),
            section([tip_x, 4.5, 0.0], 1.4 * 0.45, -3.0, &airfoil),
        ],
        n_span_nodes: 13,
        n_chord_nodes: 5,
        span_spacing: Spacing::Uniform,
        chord_spacing: Spacing::Uniform,
        symmetric: true,
        twist_axis: 0.25,
    };
    let (p, s) = (planform.build().unwrap(), sections.build().unwrap());
    let r = ReferenceValues {
        area: planform.planform_area(),
        chord: planform.mean_aerodynamic_chord(),
        span: planform.span,
        moment_point: Vec3::zeros(),
    };
    let flow = FreeStream::from_angles(30.0, 4f64.to_radians(), 0.0, 1.225, 0.2);
    let (a, b) = (
        coefficients(&p.mesh, &flow, &r),
        coefficients(&s.mesh, &flow, &r),
    );
    println!(
        "planform CL {} CDi {} | sections CL {} CDi {}",
        a[0], a[1], b[0], b[1]
    );
    for (k, name) in ["CL", "CDi Trefftz", "CDi near field"].iter().enumerate() {
        assert!(
            (a[k] - b[k]).abs() < 1e-12,
            "{name}: planform {} sections {} (difference {:e})",
            a[k],
            b[k],
            (a[k] - b[k]).abs()
        );
    }
}

/// (b) Rotational invariance: a non-symmetric vertical fin (sections along +z, roll 90°) at
/// sideslip β is the wing with the same sections laid along +y (non-symmetric, from y = 0) at
/// α = β, rotated by 90° about x with its free stream: V∞ = U (cos β, −sin β, 0) =
/// R_x(90°) U (cos α, 0, sin α). The wing's lift L̂ = (−sin α, 0, cos α) rotates to
/// (−sin β, −cos β, 0) = −Ŝ, minus the side axis of the fin's wind axes (Ŝ = L̂ × D̂ with
/// L̂ = ẑ), so C_Y(fin) = −C_L(wing): positive sideslip (wind from starboard) pushes the fin
/// to port, C_Yβ < 0. |C_Y| = C_L and the induced drags agree to 1e-10 (the meshes differ by
/// the rounding of cos 90° = 6e-17 and the solves by summation order; measured ~1e-15); the
/// wing's side axis ŷ rotates to ẑ, so the fin's C_L is the (non-symmetric) wing's C_Y.
#[test]
fn fin_in_sideslip_is_the_wing_at_incidence_rotated_about_x() {
    let airfoil = Airfoil::naca4("2412").unwrap();
    let surface = |tip: [f64; 3]| SectionedDefinition {
        name: "surface".into(),
        sections: vec![
            section([0.0, 0.0, 0.0], 1.2, 1.0, &airfoil),
            section(tip, 0.6, -2.0, &airfoil),
        ],
        n_span_nodes: 12,
        n_chord_nodes: 5,
        span_spacing: Spacing::Cosine,
        chord_spacing: Spacing::Uniform,
        symmetric: false,
        twist_axis: 0.25,
    };
    let wing = surface([0.5, 3.0, 0.0]).build().unwrap();
    let fin = surface([0.5, 0.0, 3.0]).build().unwrap();
    assert!(
        fin.sections
            .iter()
            .all(|s| s.roll == 0.5 * std::f64::consts::PI)
    );
    let r = ReferenceValues {
        area: wing.definition.planform_area(),
        chord: wing.definition.mean_aerodynamic_chord(),
        span: wing.definition.span(),
        moment_point: Vec3::zeros(),
    };
    assert_eq!(fin.definition.planform_area(), r.area);
    let angle = 5f64.to_radians();
    let w = coefficients(
        &wing.mesh,
        &FreeStream::from_angles(30.0, angle, 0.0, 1.225, 0.2),
        &r,
    );
    let f = coefficients(
        &fin.mesh,
        &FreeStream::from_angles(30.0, 0.0, angle, 1.225, 0.2),
        &r,
    );
    println!(
        "wing CL {} CDi {} CY {} | fin CY {} CDi {} CL {}",
        w[0], w[1], w[3], f[3], f[1], f[0]
    );
    assert!(w[0] > 0.1, "the wing lifts: CL {}", w[0]);
    assert!((f[3] + w[0]).abs() < 1e-10, "CY {} vs -CL {}", f[3], -w[0]);
    assert!((f[1] - w[1]).abs() < 1e-10 && (f[2] - w[2]).abs() < 1e-10);
    assert!(
        (f[0] - w[3]).abs() < 1e-10,
        "fin CL {} vs wing CY {}",
        f[0],
        w[3]
    );
}
