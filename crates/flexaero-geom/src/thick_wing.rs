//! Thick lifting surfaces for the panel method, built from the same [`SurfaceDefinition`] (or
//! [`SectionedDefinition`]) as the vortex-lattice camber mesh, so that one case can switch between the two models.
//!
//! At every mesh vertex (i, j) of [`SurfaceDefinition::build`] (camber point v_ij at chord
//! fraction ξ_i of a section of chord c_j and twist θ_j) the upper and lower surface points are
//! v_ij ± ½ t̃(ξ_i) c_j ẑ'_j, with ẑ'_j = R_x(φ_j)(sin θ_j, 0, cos θ_j) the section's normal to the
//! chord ([`crate::SpanSection::up`]; (sin θ_j, 0, cos θ_j) for the sheared sections of a planform)
//! (the camber ± half-thickness construction of thin-airfoil practice; Abbott & von Doenhoff,
//! *Theory of Wing Sections*, 1959, §6.2 lay the thickness normal to the mean line, which differs
//! by O(t·dz_c/dx)). The mean of the two surfaces is exactly the camber mesh.
//! t̃(ξ) = t(ξ) − ξ t(1) closes an open trailing edge (NACA 4-digit: t(1)/c = 0.0025 for 12 %)
//! so that the Kutta condition applies at a sharp edge.

use flexaero_core::Vec3;

use crate::surface_mesh_io::{PanelMesh, SpanColumns, WakeEdge};
use crate::{
    Airfoil, GeomError, LiftingSurface, SectionedDefinition, SurfaceDefinition, chordwise_stations,
};

/// ½ t̃(ξ_i) = ½ max(t(ξ_i) − ξ_i t(1), 0) per unit chord at the chordwise stations `xi`: the
/// half thickness of `airfoil` with its trailing edge closed.
pub(crate) fn closed_half_thickness(airfoil: &Airfoil, xi: &[f64]) -> Vec<f64> {
    let t_te = airfoil.thickness(1.0);
    xi.iter()
        .map(|&x| 0.5 * (airfoil.thickness(x) - x * t_te).max(0.0))
        .collect()
}

impl SurfaceDefinition {
    /// The closed thick surface of this definition (see the module doc): a structured grid of
    /// `2 (n_chord_nodes − 1)` panels around each section (lower trailing edge → leading edge →
    /// upper trailing edge) by `n_span_nodes − 1` columns, panel (r, j) at index
    /// `r (n_span_nodes − 1) + j`, followed by flat tip caps (one tip for a half model, whose
    /// root lies on the symmetry plane, both tips otherwise); one [`WakeEdge`] per column at the
    /// trailing edge. Errors: those of [`SurfaceDefinition::validate`].
    pub fn build_thick(&self) -> Result<PanelMesh, GeomError> {
        let surface = self.build()?;
        let xi = chordwise_stations(self.n_chord_nodes, self.chord_spacing);
        let half_t = closed_half_thickness(&self.airfoil, &xi);
        thick_surface(&surface, |i, _| half_t[i], !self.symmetric)
    }
}

impl SectionedDefinition {
    /// The closed thick surface of this definition, built as
    /// [`SurfaceDefinition::build_thick`] with the thickness laid off along each column's
    /// section normal n̂ = R_x(φ)(sin θ, 0, cos θ) and t̃ interpolated between the two airfoils
    /// of the column's segment; the first section gets a cap unless it is the root of a
    /// symmetric surface on y = 0. Errors: those of [`SectionedDefinition::validate`].
    pub fn build_thick(&self) -> Result<PanelMesh, GeomError> {
        let surface = self.build()?;
        let half_t = self.half_thickness();
        let ns = surface.mesh.n_span_nodes;
        let root_on_plane = self.symmetric
            && (0..surface.mesh.n_chord_nodes).all(|i| surface.mesh.vertex(i, 0).y == 0.0);
        thick_surface(&surface, |i, j| half_t[i * ns + j], !root_on_plane)
    }
}

/// The thick panel mesh around the camber mesh of `surface`: node (r, j) at
/// v_ij ± ½ t̃_ij c_j n̂_j (`half_t(i, j)` = ½ t̃ per unit chord), tip cap at the last column
/// and, with `cap_root`, at the first.
fn thick_surface(
    surface: &LiftingSurface,
    half_t: impl Fn(usize, usize) -> f64,
    cap_root: bool,
) -> Result<PanelMesh, GeomError> {
    let nc = surface.mesh.n_chord_nodes;
    let ns = surface.mesh.n_span_nodes;
    let n_rows = 2 * nc - 1;
    let le_row = nc - 1;
    let mut nodes = vec![Vec3::zeros(); n_rows * ns];
    for (j, sec) in surface.sections.iter().enumerate() {
        let zhat = sec.up() * sec.chord;
        for r in 0..n_rows {
            let (i, sign) = if r < le_row {
                (le_row - r, -1.0)
            } else {
                (r - le_row, 1.0)
            };
            let v = surface.mesh.vertex(i, j);
            let p = if i == 0 {
                v
            } else {
                v + zhat * (sign * half_t(i, j))
            };
            // Sheared sections (φ = 0) keep y exactly, so the root nodes of a half model stay
            // on the symmetry plane.
            let y = if sec.roll == 0.0 { v.y } else { p.y };
            nodes[r * ns + j] = Vec3::new(p.x, y, p.z);
        }
    }
    let node = |r: usize, j: usize| r * ns + j;
    let nsp = ns - 1;
    let n_around = n_rows - 1;
    let mut panels = Vec::with_capacity(n_around * nsp + 2 * nc);
    for r in 0..n_around {
        for j in 0..nsp {
            panels.push([
                node(r, j),
                node(r + 1, j),
                node(r + 1, j + 1),
                node(r, j + 1),
            ]);
        }
    }
    // Tip caps: lower node row s pairs with upper row n_rows − 1 − s (same ξ).
    let cap = |j: usize, right: bool, panels: &mut Vec<[usize; 4]>| {
        for s in 0..le_row {
            let l0 = node(s, j);
            let l1 = node(s + 1, j);
            let u0 = node(n_rows - 1 - s, j);
            let u1 = node(n_rows - 2 - s, j);
            let p = if s + 1 == le_row {
                if right {
                    [l0, l1, u0, u0]
                } else {
                    [u0, l1, l0, l0]
                }
            } else if right {
                [l0, l1, u1, u0]
            } else {
                [u0, u1, l1, l0]
            };
            panels.push(p);
        }
    };
    cap(ns - 1, true, &mut panels);
    if cap_root {
        cap(0, false, &mut panels);
    }
    let top = n_rows - 1;
    let wake_edges = (0..nsp)
        .map(|j| WakeEdge {
            upper_panel: (n_around - 1) * nsp + j,
            lower_panel: j,
            upper_nodes: [node(top, j), node(top, j + 1)],
            lower_nodes: [node(0, j), node(0, j + 1)],
        })
        .collect();
    let mesh = PanelMesh {
        name: surface.mesh.name.clone(),
        nodes,
        panels,
        wake_edges,
        symmetric: surface.mesh.symmetric,
        span_columns: Some(SpanColumns {
            n_chordwise: n_around,
            n_span: nsp,
            leading_edge_nodes: (0..ns).map(|j| node(le_row, j)).collect(),
            trailing_edge_nodes: (0..ns).map(|j| node(top, j)).collect(),
        }),
    };
    mesh.validate()?;
    Ok(mesh)
}

/// The camber mesh of a thick wing built by [`SurfaceDefinition::build_thick`] (deformed or
/// not): vertex (i, j) is the mean of node rows `n_c − 1 − i` (lower) and `n_c − 1 + i`
/// (upper) of column j, exactly the camber mesh of the same definition for the undeformed
/// wing. `camber` gives the layout (name, node counts, symmetry); `None` when `thick` does
/// not have the node grid of that layout.
pub fn camber_of_thick(
    camber: &crate::SurfaceMesh,
    thick: &PanelMesh,
) -> Option<crate::SurfaceMesh> {
    let (nc, ns) = (camber.n_chord_nodes, camber.n_span_nodes);
    let le = nc.checked_sub(1)?;
    if thick.nodes.len() < (2 * nc - 1) * ns {
        return None;
    }
    let mut out = camber.clone();
    for i in 0..nc {
        for j in 0..ns {
            let lower = thick.nodes[(le - i) * ns + j];
            let upper = thick.nodes[(le + i) * ns + j];
            out.vertices[i * ns + j] = 0.5 * (lower + upper);
        }
    }
    Some(out)
}
