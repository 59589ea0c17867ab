//! Rigid-link transfer between a beam along the span and the vortex lattice of the same
//! surface: every vertex of mesh column j follows beam node j, and each panel's
//! Kutta–Joukowski force reaches the nodes of its two edges through the bound-vortex end
//! points — the one rigid link of [`super::rigid_link::ColumnLinks`], exactly conservative.

use flexaero_aero::PanelForces;
use flexaero_core::Vec3;
use flexaero_geom::SurfaceMesh;
use flexaero_struct::{NodalDisplacements, NodalLoads};

use super::Transfer;
use super::rigid_link::ColumnLinks;
use crate::CoupleError;

/// The rigid-link transfer of one surface to one beam with a node per mesh column (column j
/// to node j).
#[derive(Debug, Clone)]
pub struct BeamToLattice {
    base: SurfaceMesh,
    links: ColumnLinks,
    /// Undeformed beam node positions [m].
    nodes: Vec<Vec3>,
}

impl BeamToLattice {
    /// Links column j of `mesh` to beam node j at `nodes[j]`; the beam needs one node per
    /// mesh column.
    pub fn new(mesh: &SurfaceMesh, nodes: &[Vec3]) -> Result<Self, CoupleError> {
        if nodes.len() != mesh.n_span_nodes {
            return Err(CoupleError::Mismatch {
                surface: mesh.name.clone(),
                reason: format!(
                    "{} mesh columns but {} beam nodes (the rigid link needs one node per column)",
                    mesh.n_span_nodes,
                    nodes.len()
                ),
            });
        }
        Ok(Self {
            base: mesh.clone(),
            links: ColumnLinks {
                n_rows: mesh.n_chord_nodes,
                n_cols: mesh.n_span_nodes,
            },
            nodes: nodes.to_vec(),
        })
    }

    /// The undeformed mesh.
    pub fn base(&self) -> &SurfaceMesh {
        &self.base
    }
}

impl Transfer for BeamToLattice {
    fn deform(&self, u: &NodalDisplacements) -> SurfaceMesh {
        self.base
            .displaced(&self.links.link(&self.base.vertices, &self.nodes, u))
    }

    fn loads(&self, f: &PanelForces) -> NodalLoads {
        self.links
            .lattice_loads(&self.base.vertices, &self.nodes, &f.force)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A swept, dihedral, cambered 4 × 6-node mesh with beam nodes on a line at 35 % chord.
    fn fixture(seed_z: f64) -> (SurfaceMesh, Vec<Vec3>) {
        let (nc, ns) = (4, 6);
        let mut vertices = Vec::new();
        for i in 0..nc {
            for j in 0..ns {
                let y = j as f64 * 0.8;
                let xi = i as f64 / (nc - 1) as f64;
                let chord = 1.0 - 0.05 * j as f64;
                vertices.push(Vec3::new(
                    0.3 * y + xi * chord,
                    y,
                    0.1 * y + seed_z * xi * (1.0 - xi),
                ));
            }
        }
        let mesh = SurfaceMesh {
            name: "wing".into(),
            vertices,
            n_chord_nodes: nc,
            n_span_nodes: ns,
            symmetric: true,
        };
        let nodes = (0..ns)
            .map(|j| {
                let y = j as f64 * 0.8;
                Vec3::new(0.3 * y + 0.35 * (1.0 - 0.05 * j as f64), y, 0.1 * y)
            })
            .collect();
        (mesh, nodes)
    }

    fn vec3() -> impl Strategy<Value = Vec3> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        /// Σ F_panel · δ(bound midpoint) = Σ (F_node · u + M_node · θ) for random forces and
        /// random structural displacements, to round-off.
        #[test]
        fn virtual_work_is_conserved(
            camber in 0.0..0.2f64,
            forces in proptest::collection::vec(vec3(), 15),
            trans in proptest::collection::vec(vec3(), 6),
            rot in proptest::collection::vec(vec3(), 6),
        ) {
            let (mesh, nodes) = fixture(camber);
            let t = BeamToLattice::new(&mesh, &nodes).unwrap();
            let u = NodalDisplacements { translation: trans, rotation: rot };
            let f = PanelForces { force: forces, at: Vec::new() };
            let deformed = t.deform(&u);
            let mut aero_work = 0.0;
            for i in 0..mesh.n_chord_panels() {
                for j in 0..mesh.n_span_panels() {
                    let mid = |m: &SurfaceMesh| {
                        let e = |jj: usize| m.vertex(i, jj) + 0.25 * (m.vertex(i + 1, jj) - m.vertex(i, jj));
                        0.5 * (e(j) + e(j + 1))
                    };
                    let delta = mid(&deformed) - mid(&mesh);
                    aero_work += f.force[mesh.panel_index(i, j)].dot(&delta);
                }
            }
            let loads = t.loads(&f);
            let struct_work: f64 = (0..6)
                .map(|n| loads.force[n].dot(&u.translation[n]) + loads.moment[n].dot(&u.rotation[n]))
                .sum();
            let scale = f.force.iter().map(|v| v.norm()).sum::<f64>() * 10.0;
            prop_assert!((aero_work - struct_work).abs() <= 1e-12 * scale,
                "aero {aero_work} vs struct {struct_work}");
        }
    }

    #[test]
    fn total_force_and_moment_are_preserved() {
        let (mesh, nodes) = fixture(0.1);
        let t = BeamToLattice::new(&mesh, &nodes).unwrap();
        let f = PanelForces {
            force: (0..15)
                .map(|k| Vec3::new(0.1 * k as f64, -0.2, 1.0 + 0.3 * k as f64))
                .collect(),
            at: Vec::new(),
        };
        let loads = t.loads(&f);
        let total: Vec3 = loads.force.iter().sum();
        let expected: Vec3 = f.force.iter().sum();
        assert!((total - expected).norm() < 1e-12 * expected.norm());
        // Moment about the origin: Σ X_n × F_n + M_n equals Σ midpoint × F.
        let m_struct: Vec3 = (0..6)
            .map(|n| nodes[n].cross(&loads.force[n]) + loads.moment[n])
            .sum();
        let mut m_aero = Vec3::zeros();
        for i in 0..3 {
            for j in 0..5 {
                let e = |jj: usize| {
                    mesh.vertex(i, jj) + 0.25 * (mesh.vertex(i + 1, jj) - mesh.vertex(i, jj))
                };
                let mid = 0.5 * (e(j) + e(j + 1));
                m_aero += mid.cross(&f.force[mesh.panel_index(i, j)]);
            }
        }
        assert!((m_struct - m_aero).norm() < 1e-12 * m_aero.norm());
    }

    #[test]
    fn rigid_translation_moves_every_vertex_equally() {
        let (mesh, nodes) = fixture(0.1);
        let t = BeamToLattice::new(&mesh, &nodes).unwrap();
        let shift = Vec3::new(0.01, -0.02, 0.03);
        let u = NodalDisplacements {
            translation: vec![shift; 6],
            rotation: vec![Vec3::zeros(); 6],
        };
        let d = t.deform(&u);
        for (a, b) in d.vertices.iter().zip(&mesh.vertices) {
            assert!((a - b - shift).norm() < 1e-15);
        }
    }

    #[test]
    fn rejects_a_beam_without_a_node_per_column() {
        let (mesh, nodes) = fixture(0.0);
        let err = BeamToLattice::new(&mesh, &nodes[..5]).unwrap_err();
        assert!(
            err.to_string().contains("6 mesh columns but 5 beam nodes"),
            "{err}"
        );
    }
}
