//! The tubular spar as a function of the undeformed aerodynamic mesh X₀, so that every
//! geometric design variable (taper, twist, span, sweep, …) reaches the structure through one
//! set of vertex derivatives. The vehicle builds its tube beams with these functions, and the
//! adjoint differentiates the same ones.
//!
//! For mesh column j with leading-edge vertex L_j = X₀(0, j) and trailing-edge vertex
//! T_j = X₀(n_c − 1, j):
//!
//! - beam node x_j = (1 − ξ) L_j + ξ T_j (ξ the spar chord fraction; the section's chord point
//!   at ξ, since the mean line vanishes at both ends),
//! - chord c_j = |T_j − L_j|, element outer radius r_e = ½ τ_e (c_e + c_(e+1))/2 with τ_e the
//!   element's thickness-to-chord ratio,
//! - the rigid links of the vertices of column j to node j and the load transfer, their exact
//!   transpose at the bound-vortex end points: [`crate::transfer::rigid_link::ColumnLinks`].

use flexaero_core::Vec3;

use crate::transfer::rigid_link::ColumnLinks;

/// The spar line of one surface: the mesh topology and the spar's chord fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparLine {
    /// Chordwise vertex rows.
    pub n_chord_nodes: usize,
    /// Spanwise vertex columns (= beam nodes).
    pub n_span_nodes: usize,
    /// Spar chord fraction ξ ∈ [0, 1].
    pub spar_chord_fraction: f64,
}

impl SparLine {
    /// The rigid links of the mesh's columns to the spar's nodes.
    pub fn links(&self) -> ColumnLinks {
        ColumnLinks {
            n_rows: self.n_chord_nodes,
            n_cols: self.n_span_nodes,
        }
    }

    fn le(&self, x0: &[Vec3], j: usize) -> Vec3 {
        x0[j]
    }
    fn te(&self, x0: &[Vec3], j: usize) -> Vec3 {
        x0[(self.n_chord_nodes - 1) * self.n_span_nodes + j]
    }

    /// Beam nodes x_j = (1 − ξ) L_j + ξ T_j \[m\].
    pub fn nodes(&self, x0: &[Vec3]) -> Vec<Vec3> {
        let xi = self.spar_chord_fraction;
        (0..self.n_span_nodes)
            .map(|j| (1.0 - xi) * self.le(x0, j) + xi * self.te(x0, j))
            .collect()
    }

    /// Column chords c_j = |T_j − L_j| \[m\].
    pub fn chords(&self, x0: &[Vec3]) -> Vec<f64> {
        (0..self.n_span_nodes)
            .map(|j| (self.te(x0, j) - self.le(x0, j)).norm())
            .collect()
    }

    /// Outer radii r_e = τ_e (c_e + c_(e+1))/4 \[m\] for the elements between consecutive
    /// columns.
    pub fn radii(&self, x0: &[Vec3], thickness_to_chord: &[f64]) -> Vec<f64> {
        let c = self.chords(x0);
        thickness_to_chord
            .iter()
            .enumerate()
            .map(|(e, tc)| 0.25 * tc * (c[e] + c[e + 1]))
            .collect()
    }

    /// Adds to `g_x0` the vertex gradient implied by gradients with respect to the beam nodes
    /// (`g_nodes`) and the element radii (`g_radius`): ∂x_j/∂L_j = (1 − ξ) I, ∂x_j/∂T_j = ξ I,
    /// ∂c_j/∂T_j = −∂c_j/∂L_j = (T_j − L_j)/c_j.
    pub fn chain(
        &self,
        x0: &[Vec3],
        thickness_to_chord: &[f64],
        g_nodes: &[Vec3],
        g_radius: &[f64],
        g_x0: &mut [Vec3],
    ) {
        let xi = self.spar_chord_fraction;
        let ns = self.n_span_nodes;
        let te = (self.n_chord_nodes - 1) * ns;
        for (j, g) in g_nodes.iter().enumerate() {
            g_x0[j] += (1.0 - xi) * g;
            g_x0[te + j] += xi * g;
        }
        let mut g_chord = vec![0.0; ns];
        for (e, (g, tc)) in g_radius.iter().zip(thickness_to_chord).enumerate() {
            g_chord[e] += 0.25 * tc * g;
            g_chord[e + 1] += 0.25 * tc * g;
        }
        for (j, gc) in g_chord.iter().enumerate() {
            let d = self.te(x0, j) - self.le(x0, j);
            let unit = d / d.norm();
            g_x0[te + j] += *gc * unit;
            g_x0[j] -= *gc * unit;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexaero_struct::NodalDisplacements;

    /// A 4 × 5 cambered, twisted, swept mesh with a non-trivial displacement field.
    fn fixture() -> (SparLine, Vec<Vec3>, NodalDisplacements) {
        let map = SparLine {
            n_chord_nodes: 4,
            n_span_nodes: 5,
            spar_chord_fraction: 0.35,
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
        let u = NodalDisplacements {
            translation: (0..5)
                .map(|j| Vec3::new(0.01 * j as f64, -0.002, 0.05 * (j as f64).powi(2)))
                .collect(),
            rotation: (0..5)
                .map(|j| Vec3::new(0.03 * j as f64, -0.02 * j as f64, 0.004 * j as f64))
                .collect(),
        };
        (map, x0, u)
    }

    fn weights(n: usize, seed: f64) -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let s = seed + k as f64;
                Vec3::new((1.3 * s).sin(), (0.7 * s).cos(), (2.1 * s).sin())
            })
            .collect()
    }

    /// The geometric VJPs of the link and the loads chained through the spar nodes and radii
    /// (which move with the mesh) against central differences (relative 1e-7: the functions
    /// are polynomial or smooth, step 1e-6).
    #[test]
    fn geometric_vjps_match_central_differences() {
        let (map, x0, u) = fixture();
        let g = weights(x0.len(), 1.1);
        let f = weights(12, 2.3);
        let tc = [0.12, 0.13, 0.14, 0.15];
        let gr = [0.3, -0.2, 0.5, 0.1];
        let scalar = |x: &[Vec3]| -> f64 {
            let nodes = map.nodes(x);
            let links = map.links();
            let link: f64 = links
                .link(x, &nodes, &u)
                .iter()
                .zip(&g)
                .map(|(a, b)| a.dot(b))
                .sum();
            let loads = links.lattice_loads(x, &nodes, &f);
            let work: f64 = (0..5)
                .map(|j| {
                    loads.force[j].dot(&u.translation[j]) + loads.moment[j].dot(&u.rotation[j])
                })
                .sum();
            let radius: f64 = map.radii(x, &tc).iter().zip(&gr).map(|(r, w)| r * w).sum();
            link + work + radius
        };
        let mut g_x0 = vec![Vec3::zeros(); x0.len()];
        let mut g_nodes = vec![Vec3::zeros(); 5];
        map.links()
            .link_geometry_vjp(&u, &g, &mut g_x0, &mut g_nodes);
        map.links()
            .loads_geometry_vjp(&f, &u, &mut g_x0, &mut g_nodes);
        map.chain(&x0, &tc, &g_nodes, &gr, &mut g_x0);
        let h = 1e-6;
        for v in 0..x0.len() {
            for c in 0..3 {
                let (mut xp, mut xm) = (x0.clone(), x0.clone());
                xp[v][c] += h;
                xm[v][c] -= h;
                let fd = (scalar(&xp) - scalar(&xm)) / (2.0 * h);
                assert!(
                    (g_x0[v][c] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                    "vertex {v} component {c}: {} vs {fd}",
                    g_x0[v][c]
                );
            }
        }
    }
}
