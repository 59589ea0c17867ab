//! The thick-wing panel transfer is conservative: the virtual work of random panel forces
//! through the displacement of their application points equals that of the transferred beam
//! loads through the beam displacements, for the rigid link and the RBF scheme.

use flexaero_aero::PanelForces;
use flexaero_core::Vec3;
use flexaero_couple::{MeshTransfer, PanelWingTransfer};
use flexaero_geom::{Airfoil, ChordLaw, Spacing, SurfaceDefinition};
use flexaero_struct::NodalDisplacements;

fn wing() -> (flexaero_geom::PanelMesh, Vec<Vec3>) {
    let def = SurfaceDefinition {
        name: "wing".into(),
        span: 10.0,
        root_chord: 1.0,
        taper: 0.6,
        sweep: 0.2,
        dihedral: 0.05,
        twist_control: vec![0.05, -0.02],
        chord_control: vec![1.0],
        n_span_nodes: 7,
        n_chord_nodes: 6,
        span_spacing: Spacing::Cosine,
        chord_spacing: Spacing::Cosine,
        symmetric: true,
        origin: Vec3::zeros(),
        twist_axis: 0.25,
        chord_law: ChordLaw::Linear,
        airfoil: Airfoil::naca4("2412").unwrap(),
    };
    let surface = def.build().unwrap();
    let thick = def.build_thick().unwrap();
    let nodes = surface
        .sections
        .iter()
        .map(|s| s.chord_point(0.35))
        .collect();
    (thick, nodes)
}

/// A deterministic pseudo-random sequence in (−1, 1) (linear congruential generator).
fn noise(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn check(transfer: &PanelWingTransfer, n_nodes: usize, n_panels: usize) {
    let mut seed = 7;
    let mut v = || Vec3::new(noise(&mut seed), noise(&mut seed), noise(&mut seed));
    let u = NodalDisplacements {
        translation: (0..n_nodes).map(|_| 0.01 * v()).collect(),
        rotation: (0..n_nodes).map(|_| 0.01 * v()).collect(),
    };
    let f = PanelForces {
        force: (0..n_panels).map(|_| 100.0 * v()).collect(),
        at: vec![Vec3::zeros(); n_panels],
    };
    let du = transfer.panel_displacements(&u);
    let aero_work: f64 = f.force.iter().zip(&du).map(|(a, b)| a.dot(b)).sum();
    let loads = transfer.loads(&f);
    let beam_work: f64 = (0..n_nodes)
        .map(|n| loads.force[n].dot(&u.translation[n]) + loads.moment[n].dot(&u.rotation[n]))
        .sum();
    // Exact transposes: equal to round-off of sums of ~10³ terms of size ~1.
    assert!(
        (aero_work - beam_work).abs() < 1e-12 * aero_work.abs().max(1.0) * 1e3,
        "{aero_work} vs {beam_work}"
    );
    // The deformed mesh is the base plus the node displacements.
    let d = transfer.deform(&u);
    let dn = transfer.node_displacements(&u);
    for ((x, x0), dx) in d.nodes.iter().zip(&transfer.base().nodes).zip(&dn) {
        assert!((x - x0 - dx).norm() < 1e-15 * (1.0 + x.norm()));
    }
}

#[test]
fn rigid_link_panel_transfer_conserves_virtual_work() {
    let (mesh, nodes) = wing();
    let t = PanelWingTransfer::rigid_link(&mesh, &nodes).unwrap();
    check(&t, nodes.len(), mesh.panels.len());
}

#[test]
fn rbf_panel_transfer_conserves_virtual_work() {
    let (mesh, nodes) = wing();
    let t = PanelWingTransfer::rbf(&mesh, &nodes, 10.0).unwrap();
    check(&t, nodes.len(), mesh.panels.len());
}

#[test]
fn rigid_body_beam_motion_moves_the_panel_wing_rigidly() {
    // A uniform translation of every beam node translates every mesh node by it (both schemes:
    // the RBF's linear polynomial reproduces it exactly).
    let (mesh, nodes) = wing();
    let shift = Vec3::new(0.01, -0.02, 0.03);
    let u = NodalDisplacements {
        translation: vec![shift; nodes.len()],
        rotation: vec![Vec3::zeros(); nodes.len()],
    };
    for t in [
        PanelWingTransfer::rigid_link(&mesh, &nodes).unwrap(),
        PanelWingTransfer::rbf(&mesh, &nodes, 10.0).unwrap(),
    ] {
        for d in t.node_displacements(&u) {
            assert!((d - shift).norm() < 1e-12, "{d:?}");
        }
    }
}

#[test]
fn a_mesh_without_span_columns_is_rejected_by_name() {
    let (mut mesh, nodes) = wing();
    mesh.span_columns = None;
    let err = PanelWingTransfer::rigid_link(&mesh, &nodes).unwrap_err();
    assert!(err.to_string().starts_with("surface 'wing':"), "{err}");
}
