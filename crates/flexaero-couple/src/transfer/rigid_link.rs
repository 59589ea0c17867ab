//! The rigid link, once: the points of column j of a structured mesh (vortex-lattice vertices,
//! or the node grid of a thick panel wing) follow beam node j as a rigid body, and forces
//! applied to the points reach the node through the transpose of that map.
//!
//! Under small rotations a point x attached to node j at X_j moves by
//! u_j + θ_j × (x − X_j) ([`link_displacement`]); a force F at x gives the node the load
//! (F, (x − X_j) × F). For the vortex lattice the Kutta–Joukowski force of a panel acts at
//! the midpoint of its bound vortex, whose end points are the quarter-chord points
//! e_(i,j) = ¾ X(i, j) + ¼ X(i+1, j) of its two edges; half of the force goes to each end
//! point and through its rigid link to the node of that edge's column, so the bound-vortex
//! midpoint moves by the mean of the end-point motions and the load map is the exact
//! transpose of the displacement map (the scheme of OpenAeroStruct, J. P. Jasa, J. T. Hwang
//! and J. R. R. A. Martins, *Struct. Multidisc. Optim.* 57, 2018, §3.3, written to be exactly
//! conservative). [`ColumnLinks`] holds the map and its exact derivatives with respect to the
//! undeformed points and the nodes, which the coupled adjoint chains to the design.

use flexaero_core::Vec3;
use flexaero_struct::{NodalDisplacements, NodalLoads};

/// The rigid-link motion u_n + θ_n × arm of a point at `arm` = x − X_n from node n.
#[inline]
pub fn link_displacement(u: &NodalDisplacements, node: usize, arm: Vec3) -> Vec3 {
    u.translation[node] + u.rotation[node].cross(&arm)
}

/// Rigid links of a structured grid of points, `n_rows` × `n_cols`, point `r·n_cols + j` on
/// column j, to beam node j.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColumnLinks {
    /// Rows of points (chordwise vertex rows of a lattice, node rows around a thick section).
    pub n_rows: usize,
    /// Columns of points, one beam node each.
    pub n_cols: usize,
}

impl ColumnLinks {
    /// Point displacements x − x₀ of the points `x0` under the beam displacements `u` of
    /// the `nodes` [m].
    pub fn link(&self, x0: &[Vec3], nodes: &[Vec3], u: &NodalDisplacements) -> Vec<Vec3> {
        let nc = self.n_cols;
        x0.iter()
            .enumerate()
            .map(|(v, p)| {
                let j = v % nc;
                link_displacement(u, j, p - nodes[j])
            })
            .collect()
    }

    /// The transpose of [`Self::link`] in u: nodal loads (F_j, M_j) = Σ_(v in column j)
    /// (g_v, (x₀_v − X_j) × g_v) of forces (or a gradient) g at the points.
    pub fn link_transpose(&self, x0: &[Vec3], nodes: &[Vec3], g: &[Vec3]) -> NodalLoads {
        let nc = self.n_cols;
        let mut out = NodalLoads::zeros(nc);
        for (v, gv) in g.iter().enumerate() {
            let j = v % nc;
            out.force[j] += gv;
            out.moment[j] += (x0[v] - nodes[j]).cross(gv);
        }
        out
    }

    /// Gradient of s = Σ_v g_v · (x − x₀)_v with respect to x₀ and the nodes at fixed u, g:
    /// ∂/∂x₀_v = g_v × θ_j, ∂/∂X_j = −Σ_v g_v × θ_j. Added to `g_x0`, `g_nodes`.
    pub fn link_geometry_vjp(
        &self,
        u: &NodalDisplacements,
        g: &[Vec3],
        g_x0: &mut [Vec3],
        g_nodes: &mut [Vec3],
    ) {
        let nc = self.n_cols;
        for (v, gv) in g.iter().enumerate() {
            let j = v % nc;
            let d = gv.cross(&u.rotation[j]);
            g_x0[v] += d;
            g_nodes[j] -= d;
        }
    }

    /// Bound-vortex end point e_(i,j) = ¾ x₀(i, j) + ¼ x₀(i+1, j) of a lattice.
    fn bound_end(&self, x0: &[Vec3], i: usize, j: usize) -> Vec3 {
        let nc = self.n_cols;
        0.75 * x0[i * nc + j] + 0.25 * x0[(i + 1) * nc + j]
    }

    /// For each lattice panel (i, j) (index i·(n_cols − 1) + j): the nodes of its two edge
    /// columns, [j, j + 1], and the arms e_(i,col) − X_col from those nodes to its
    /// bound-vortex end points, through which [`Self::lattice_loads`] sends half its force.
    pub fn bound_arms(&self, x0: &[Vec3], nodes: &[Vec3]) -> Vec<([usize; 2], [Vec3; 2])> {
        let ns = self.n_cols - 1;
        (0..(self.n_rows - 1) * ns)
            .map(|k| {
                let (i, j) = (k / ns, k % ns);
                let arm = |col: usize| self.bound_end(x0, i, col) - nodes[col];
                ([j, j + 1], [arm(j), arm(j + 1)])
            })
            .collect()
    }

    /// Nodal loads of the lattice panel forces `f` (panel (i, j) at index i·(n_cols − 1) + j),
    /// half of each at the two bound-vortex end points (module documentation).
    pub fn lattice_loads(&self, x0: &[Vec3], nodes: &[Vec3], f: &[Vec3]) -> NodalLoads {
        let ns = self.n_cols - 1;
        let mut out = NodalLoads::zeros(self.n_cols);
        for (k, fk) in f.iter().enumerate() {
            let (i, j) = (k / ns, k % ns);
            let half = 0.5 * fk;
            for col in [j, j + 1] {
                out.force[col] += half;
                out.moment[col] += (self.bound_end(x0, i, col) - nodes[col]).cross(&half);
            }
        }
        out
    }

    /// Panel weights λ_k with ψᵀ lattice_loads(f) = Σ_k λ_k · f_k: the rigid-link motion under
    /// ψ of the bound-vortex midpoint, the mean of the links at its two end points.
    pub fn load_weights(&self, x0: &[Vec3], nodes: &[Vec3], psi: &NodalDisplacements) -> Vec<Vec3> {
        let ns = self.n_cols - 1;
        let n_panels = (self.n_rows - 1) * ns;
        (0..n_panels)
            .map(|k| {
                let (i, j) = (k / ns, k % ns);
                let mut w = Vec3::zeros();
                for col in [j, j + 1] {
                    w += 0.5 * link_displacement(psi, col, self.bound_end(x0, i, col) - nodes[col]);
                }
                w
            })
            .collect()
    }

    /// Gradient of ψᵀ lattice_loads(f) with respect to x₀ (through the arms) and the nodes,
    /// at fixed f: ∂/∂e = ½ f_k × ψθ_j, ∂/∂X_j = −½ f_k × ψθ_j. Added to `g_x0`, `g_nodes`.
    pub fn loads_geometry_vjp(
        &self,
        f: &[Vec3],
        psi: &NodalDisplacements,
        g_x0: &mut [Vec3],
        g_nodes: &mut [Vec3],
    ) {
        let nn = self.n_cols;
        let ns = nn - 1;
        for (k, fk) in f.iter().enumerate() {
            let (i, j) = (k / ns, k % ns);
            for col in [j, j + 1] {
                let d = 0.5 * fk.cross(&psi.rotation[col]);
                g_x0[i * nn + col] += 0.75 * d;
                g_x0[(i + 1) * nn + col] += 0.25 * d;
                g_nodes[col] -= d;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 × 5 cambered, twisted, swept mesh with a non-trivial displacement field.
    fn fixture() -> (ColumnLinks, Vec<Vec3>, Vec<Vec3>, NodalDisplacements) {
        let links = ColumnLinks {
            n_rows: 4,
            n_cols: 5,
        };
        let mut x0 = Vec::new();
        for i in 0..4 {
            for j in 0..5 {
                let xi = i as f64 / 3.0;
                let c = 1.0 - 0.1 * j as f64;
                let t = 0.02 * j as f64;
                x0.push(Vec3::new(
                    0.1 * j as f64 + xi * c * t.cos(),
                    0.7 * j as f64,
                    0.03 * (xi * (1.0 - xi)) - xi * c * t.sin() + 0.01 * j as f64,
                ));
            }
        }
        let nodes = (0..5).map(|j| 0.65 * x0[j] + 0.35 * x0[15 + j]).collect();
        let u = NodalDisplacements {
            translation: (0..5)
                .map(|j| Vec3::new(0.01 * j as f64, -0.002, 0.05 * (j as f64).powi(2)))
                .collect(),
            rotation: (0..5)
                .map(|j| Vec3::new(0.03 * j as f64, -0.02 * j as f64, 0.004 * j as f64))
                .collect(),
        };
        (links, x0, nodes, u)
    }

    fn weights(n: usize, seed: f64) -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let s = seed + k as f64;
                Vec3::new((1.3 * s).sin(), (0.7 * s).cos(), (2.1 * s).sin())
            })
            .collect()
    }

    /// ψᵀ lattice_loads(f) = Σ λ_k · f_k and Σ g · link(ψ) = ψᵀ link_transpose(g), to
    /// round-off: each load map is the transpose of its displacement map.
    #[test]
    fn load_maps_are_the_transposes_of_the_links() {
        let (links, x0, nodes, psi) = fixture();
        let f = weights(12, 0.3);
        let work = |l: &NodalLoads| -> f64 {
            (0..5)
                .map(|j| l.force[j].dot(&psi.translation[j]) + l.moment[j].dot(&psi.rotation[j]))
                .sum()
        };
        let direct = work(&links.lattice_loads(&x0, &nodes, &f));
        let lambda = links.load_weights(&x0, &nodes, &psi);
        let via: f64 = lambda.iter().zip(&f).map(|(a, b)| a.dot(b)).sum();
        assert!((direct - via).abs() <= 1e-13 * direct.abs().max(1.0));
        let g = weights(x0.len(), 1.7);
        let moved: f64 = links
            .link(&x0, &nodes, &psi)
            .iter()
            .zip(&g)
            .map(|(a, b)| a.dot(b))
            .sum();
        let back = work(&links.link_transpose(&x0, &nodes, &g));
        assert!((moved - back).abs() <= 1e-13 * moved.abs().max(1.0));
    }

    /// The geometric VJPs of the link and the loads against central differences (relative
    /// 1e-7: polynomial functions, step 1e-6).
    #[test]
    fn geometric_vjps_match_central_differences() {
        let (links, x0, nodes0, u) = fixture();
        let g = weights(x0.len(), 1.1);
        let f = weights(12, 2.3);
        let scalar = |x: &[Vec3], nodes: &[Vec3]| -> f64 {
            let link: f64 = links
                .link(x, nodes, &u)
                .iter()
                .zip(&g)
                .map(|(a, b)| a.dot(b))
                .sum();
            let loads = links.lattice_loads(x, nodes, &f);
            let work: f64 = (0..5)
                .map(|j| {
                    loads.force[j].dot(&u.translation[j]) + loads.moment[j].dot(&u.rotation[j])
                })
                .sum();
            link + work
        };
        let mut g_x0 = vec![Vec3::zeros(); x0.len()];
        let mut g_nodes = vec![Vec3::zeros(); 5];
        links.link_geometry_vjp(&u, &g, &mut g_x0, &mut g_nodes);
        links.loads_geometry_vjp(&f, &u, &mut g_x0, &mut g_nodes);
        let h = 1e-6;
        for v in 0..x0.len() {
            for c in 0..3 {
                let (mut xp, mut xm) = (x0.clone(), x0.clone());
                xp[v][c] += h;
                xm[v][c] -= h;
                let fd = (scalar(&xp, &nodes0) - scalar(&xm, &nodes0)) / (2.0 * h);
                assert!(
                    (g_x0[v][c] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                    "vertex {v} component {c}: {} vs {fd}",
                    g_x0[v][c]
                );
            }
        }
        for j in 0..5 {
            for c in 0..3 {
                let (mut np, mut nm) = (nodes0.clone(), nodes0.clone());
                np[j][c] += h;
                nm[j][c] -= h;
                let fd = (scalar(&x0, &np) - scalar(&x0, &nm)) / (2.0 * h);
                assert!(
                    (g_nodes[j][c] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                    "node {j} component {c}: {} vs {fd}",
                    g_nodes[j][c]
                );
            }
        }
    }
}
