//! The one aerodynamic interface of the coupled solvers.
//!
//! A coupled pass needs three things of an aerodynamic model: solve the flow about the current
//! (deformed) meshes of every surface, and give back, per surface, the forces and their
//! application points ([`PanelForces`]) that the transfer maps to the structure.
//! [`Aerodynamics`] is that interface; the vortex lattice ([`VortexLatticeSolver`],
//! camber-surface [`SurfaceMesh`]es) and the panel method ([`PanelMethod`], closed
//! [`PanelMesh`]es) implement it, so every fixed-point solver of
//! [`crate::fixed_point`] (Gauss–Seidel/Aitken, Newton–Krylov, serial staggered) runs with
//! either through [`crate::StaticAeroelastic`].
//!
//! [`MeshTransfer`] is the matching displacement/load transfer for a mesh type:
//! [`crate::transfer::SurfaceTransfer`] for lattices, [`PanelWingTransfer`] for thick panel
//! wings. Both are linear maps u_a = H u_s with loads f_s = Hᵀ f_a, so the virtual work of the
//! aero forces through the aero displacements equals that of the nodal loads through the beam
//! displacements (C. Farhat, M. Lesoinne and P. Le Tallec, *Comput. Methods Appl. Mech. Engrg.*
//! 157, 1998, §3).

use flexaero_aero::panel::{PanelSettings, PanelSolution, PanelSolver};
use flexaero_aero::{AeroError, FreeStream, PanelForces, VlmSolution, VortexLatticeSolver};
use flexaero_core::Vec3;
use flexaero_geom::{PanelMesh, SurfaceMesh};
use flexaero_struct::{NodalDisplacements, NodalLoads};

use crate::CoupleError;
use crate::transfer::rigid_link::ColumnLinks;
use crate::transfer::{RbfTransfer, SurfaceTransfer, Transfer};

/// An aerodynamic model as the coupled loop sees it: meshes in, per-surface forces out.
pub trait Aerodynamics {
    /// The geometry of one surface or body.
    type Mesh: Clone;
    /// The full solution, kept for post-processing.
    type Solution;
    /// Solves the flow `flow` about all `meshes` together (so surfaces interact).
    fn solve(
        &mut self,
        meshes: &[Self::Mesh],
        flow: &FreeStream,
    ) -> Result<Self::Solution, AeroError>;
    /// The forces \[N\] and application points \[m\] on mesh `surface` of `solution`.
    fn forces(solution: &Self::Solution, surface: usize) -> &PanelForces;
}

/// Transfer between one beam and one aero mesh of type `M` (u_a = H u_s, f_s = Hᵀ f_a).
pub trait MeshTransfer<M> {
    /// The mesh displaced by the beam displacements `u`.
    fn deform(&self, u: &NodalDisplacements) -> M;
    /// The nodal loads equivalent to the aero forces `f` (Hᵀ f).
    fn loads(&self, f: &PanelForces) -> NodalLoads;
}

impl MeshTransfer<SurfaceMesh> for SurfaceTransfer {
    fn deform(&self, u: &NodalDisplacements) -> SurfaceMesh {
        Transfer::deform(self, u)
    }
    fn loads(&self, f: &PanelForces) -> NodalLoads {
        Transfer::loads(self, f)
    }
}

/// The vortex-lattice method behind [`Aerodynamics`] (forces at the bound-vortex midpoints).
impl Aerodynamics for VortexLatticeSolver {
    type Mesh = SurfaceMesh;
    type Solution = VlmSolution;
    fn solve(
        &mut self,
        meshes: &[SurfaceMesh],
        flow: &FreeStream,
    ) -> Result<VlmSolution, AeroError> {
        VortexLatticeSolver::solve(self, meshes, flow)
    }
    fn forces(solution: &VlmSolution, surface: usize) -> &PanelForces {
        &solution.surfaces[surface].forces
    }
}

/// The source–doublet panel method behind [`Aerodynamics`] (pressure forces −C_p q A n at the panel
/// centroids; moments about `moment_point`).
#[derive(Debug, Clone)]
pub struct PanelMethod {
    solver: PanelSolver,
    /// Moment reference point \[m\].
    pub moment_point: Vec3,
}

impl PanelMethod {
    /// A panel method with `settings`, moments about `moment_point` \[m\].
    pub fn new(settings: PanelSettings, moment_point: Vec3) -> Self {
        Self {
            solver: PanelSolver::new(settings),
            moment_point,
        }
    }
}

impl Aerodynamics for PanelMethod {
    type Mesh = PanelMesh;
    type Solution = PanelSolution;
    fn solve(
        &mut self,
        meshes: &[PanelMesh],
        flow: &FreeStream,
    ) -> Result<PanelSolution, AeroError> {
        self.solver.solve(meshes, flow, self.moment_point)
    }
    fn forces(solution: &PanelSolution, surface: usize) -> &PanelForces {
        &solution.surfaces[surface].forces
    }
}

/// How the nodes of a thick panel wing follow the beam.
#[derive(Debug, Clone)]
enum NodeMap {
    /// Node column j rigidly linked to beam node j ([`ColumnLinks`]).
    RigidLink(ColumnLinks),
    /// Wendland C2 RBF from the beam nodes and their satellites to every mesh node.
    Rbf(Box<RbfTransfer>),
}

/// Transfer between a beam and a thick wing [`PanelMesh`] built by
/// `SurfaceDefinition::build_thick` (nodes on a structured grid: node `r·n_cols + j` on
/// spanwise column j, with [`flexaero_geom::SpanColumns`]).
///
/// Displacements: every node moves by the rigid link of its column's beam node, or by the RBF
/// interpolation ([`RbfTransfer`], satellites at half the mean chord). Loads: the force F_k of
/// panel k is applied in equal parts F_k/m to its m distinct corner nodes, so its application
/// point moves by the mean of the corner motions (the centroid motion of a flat panel under a
/// linear displacement field); the node forces then go to the beam through the transpose of the
/// node map. The scheme is exactly conservative: Σ_k F_k·δx̄_k = Σ_n (F_n·u_n + M_n·θ_n).
#[derive(Debug, Clone)]
pub struct PanelWingTransfer {
    base: PanelMesh,
    /// Undeformed beam nodes \[m\].
    nodes: Vec<Vec3>,
    map: NodeMap,
}

impl PanelWingTransfer {
    fn columns(mesh: &PanelMesh) -> Result<(usize, usize), CoupleError> {
        let mismatch = |reason: String| CoupleError::Mismatch {
            surface: mesh.name.clone(),
            reason,
        };
        let cols = mesh.span_columns.as_ref().ok_or_else(|| {
            mismatch("the panel mesh has no spanwise columns (only thick wings couple)".into())
        })?;
        let n_cols = cols.n_span + 1;
        let n_rows = cols.n_chordwise + 1;
        if mesh.nodes.len() != n_rows * n_cols {
            return Err(mismatch(format!(
                "{} nodes is not the {n_rows} × {n_cols} grid of a thick wing",
                mesh.nodes.len()
            )));
        }
        Ok((n_rows, n_cols))
    }

    /// Rigid links: node column j of the thick wing `mesh` to node j of the beam `nodes` \[m\]
    /// (one beam node per column).
    pub fn rigid_link(mesh: &PanelMesh, nodes: &[Vec3]) -> Result<Self, CoupleError> {
        let (n_rows, n_cols) = Self::columns(mesh)?;
        if nodes.len() != n_cols {
            return Err(CoupleError::Mismatch {
                surface: mesh.name.clone(),
                reason: format!(
                    "{n_cols} node columns need as many beam nodes, got {}",
                    nodes.len()
                ),
            });
        }
        Ok(Self {
            base: mesh.clone(),
            nodes: nodes.to_vec(),

            map: NodeMap::RigidLink(ColumnLinks { n_rows, n_cols }),
        })
    }

    /// RBF interpolation from the beam `nodes` \[m\] (and satellites at half the mean chord)
    /// to every node of the thick wing `mesh`, Wendland support radius `support_radius_m` \[m\].
    pub fn rbf(
        mesh: &PanelMesh,
        nodes: &[Vec3],
        support_radius_m: f64,
    ) -> Result<Self, CoupleError> {
        let (n_rows, n_cols) = Self::columns(mesh)?;
        let cols = mesh.span_columns.as_ref().expect("checked by columns()");
        let mean_chord = (0..n_cols)
            .map(|j| {
                (mesh.nodes[cols.trailing_edge_nodes[j]] - mesh.nodes[cols.leading_edge_nodes[j]])
                    .norm()
            })
            .sum::<f64>()
            / n_cols as f64;
        // The node grid as a structured mesh (rows around the section, columns along the span).
        let grid = SurfaceMesh {
            name: mesh.name.clone(),
            vertices: mesh.nodes.clone(),
            n_chord_nodes: n_rows,
            n_span_nodes: n_cols,
            symmetric: mesh.symmetric,
        };
        let rbf =
            RbfTransfer::with_satellite_offset(&grid, nodes, support_radius_m, 0.5 * mean_chord)?;
        Ok(Self {
            base: mesh.clone(),
            nodes: nodes.to_vec(),

            map: NodeMap::Rbf(Box::new(rbf)),
        })
    }

    /// The undeformed mesh.
    pub fn base(&self) -> &PanelMesh {
        &self.base
    }

    /// The displacement of every mesh node \[m\] (H u).
    pub fn node_displacements(&self, u: &NodalDisplacements) -> Vec<Vec3> {
        match &self.map {
            NodeMap::RigidLink(links) => links.link(&self.base.nodes, &self.nodes, u),
            NodeMap::Rbf(t) => t.vertex_displacements(u),
        }
    }

    /// The mean displacement of the distinct corners of every panel \[m\]: the motion of the
    /// force application points.
    pub fn panel_displacements(&self, u: &NodalDisplacements) -> Vec<Vec3> {
        let d = self.node_displacements(u);
        (0..self.base.panels.len())
            .map(|k| {
                let m = self.base.corner_count(k);
                self.base.panels[k][..m].iter().map(|&n| d[n]).sum::<Vec3>() / m as f64
            })
            .collect()
    }

    /// Nodal beam loads of forces applied at the mesh nodes (Hᵀ f) \[N, N m\].
    pub fn node_loads(&self, node_forces: &[Vec3]) -> NodalLoads {
        match &self.map {
            NodeMap::RigidLink(links) => {
                links.link_transpose(&self.base.nodes, &self.nodes, node_forces)
            }
            NodeMap::Rbf(t) => t.vertex_loads(node_forces),
        }
    }
}

impl MeshTransfer<PanelMesh> for PanelWingTransfer {
    fn deform(&self, u: &NodalDisplacements) -> PanelMesh {
        let d = self.node_displacements(u);
        let mut mesh = self.base.clone();
        for (x, dx) in mesh.nodes.iter_mut().zip(&d) {
            *x += dx;
        }
        mesh
    }

    fn loads(&self, f: &PanelForces) -> NodalLoads {
        let mut node_forces = vec![Vec3::zeros(); self.base.nodes.len()];
        for (k, fk) in f.force.iter().enumerate() {
            let m = self.base.corner_count(k);
            let share = fk / m as f64;
            for &n in &self.base.panels[k][..m] {
                node_forces[n] += share;
            }
        }
        self.node_loads(&node_forces)
    }
}
