//! Radial-basis-function transfer between a beam and a non-matching aero mesh.
//!
//! # Interpolation
//! Each displacement component d is interpolated from source points x_i (i = 1..n) by
//!
//! ```text
//! s(x) = Σ_i γ_i φ(‖x − x_i‖) + β₀ + β·(x − x̄),      φ(r) = (1 − r/R)⁴₊ (4 r/R + 1),
//! ```
//!
//! Wendland's compactly supported C2 function, positive definite in three dimensions
//! (H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial
//! functions of minimal degree", *Adv. Comput. Math.* 4, 1995, the function φ₃,₁), with support radius R
//! and x̄ the centroid of the sources. The n + 4 coefficients solve the saddle-point system
//!
//! ```text
//! ⎡M  P⎤⎡γ⎤   ⎡d⎤        M_ij = φ(‖x_i − x_j‖),  P_i = [1, (x_i − x̄)ᵀ],
//! ⎣Pᵀ 0⎦⎣β⎦ = ⎣0⎦
//! ```
//!
//! and the targets follow as u_t = [Φ_ts P_t] C⁻¹ [d; 0] = H d (A. de Boer, A. H. van Zuijlen
//! and H. Bijl, "Review of coupling methods for non-matching meshes", *Comput. Methods Appl.
//! Mech. Engrg.* 196, 2007; T. C. S. Rendall and C. B. Allen, "Unified fluid–structure
//! interpolation and mesh motion using radial basis functions", *Int. J. Numer. Meth. Engng*
//! 74, 2008). The constraint Pᵀγ = 0 makes the polynomial carry every linear field:
//! for d = a + B x the solution is γ = 0, so constant, linear and therefore rigid-body
//! displacement fields are reproduced exactly. Loads go back with the transpose, f_s = Hᵀ f_t,
//! which makes the transfer conservative (equal virtual work) by construction.
//!
//! # Beam rotations: satellite points
//! A beam node carries a translation u and a rotation θ; an interpolation of the node
//! translations alone would lose the twist, which is what matters aerodynamically. Each node
//! X therefore enters the interpolation with four **satellite points** X ± a e₁, X ± a e₂ on
//! two axes normal to the beam (e₁ the chordwise direction x̂ with its component along the beam removed, e₂ = t̂ × e₁
//! with t̂ the beam tangent), moved rigidly with the node: u_sat = u + θ × r. This is used
//! rather than interpolating the rotations as a second field because the result is again one
//! linear map H from the nodal (u, θ) to the mesh, whose transpose gives nodal forces *and*
//! moments (F = Σ f_sat, M = Σ r × f_sat) with exact virtual work. Four satellites are used,
//! not two: two chordwise satellites of a straight beam lie in one plane, where the linear
//! polynomial in the normal direction is undetermined (P loses rank), and a rigid pitch
//! rotation would not be reproduced at cambered mesh points off that plane. With the normal
//! pair the cloud spans three dimensions for any beam that is not a single point. The node
//! itself is kept as a fifth point: on a 7-node beam under a 25-column mesh it cut the
//! interpolation error of a bending-plus-twist field from 5.7 % to 3.7 % of the tip motion at
//! R = 2.5 node spacings (test `bending_and_twist_reach_a_non_matching_mesh`). The default
//! satellite distance a is half the mean chord, so the satellites bracket most of the chord.
//!
//! # Loads at bound-vortex midpoints
//! The vortex-lattice force of panel (i, j) acts at its bound-vortex midpoint, the mean of the
//! quarter-chord points of its two edges, ¾ v(i, ·) + ¼ v(i+1, ·). That point moves with the
//! mesh as the same fixed combination of vertices, so the force is split over the panel's four
//! vertices with weights 3/8, 3/8 (leading edge row) and 1/8, 1/8 (trailing edge row) before
//! Hᵀ carries it to the satellites: the load map stays the exact transpose of the motion map.

use faer::Mat;
use faer::linalg::solvers::Solve;
use flexaero_aero::PanelForces;
use flexaero_core::Vec3;
use flexaero_geom::SurfaceMesh;
use flexaero_struct::{NodalDisplacements, NodalLoads};

use super::Transfer;
use crate::CoupleError;

/// Wendland's C2 function φ(r) = (1 − r/R)⁴₊ (4 r/R + 1) for support radius R (Wendland 1995,
/// φ₃,₁): φ(0) = 1, φ(r ≥ R) = 0, twice continuously differentiable.
#[inline]
pub fn wendland_c2(r: f64, support_radius: f64) -> f64 {
    let xi = r / support_radius;
    if xi >= 1.0 {
        0.0
    } else {
        let s = 1.0 - xi;
        let s2 = s * s;
        s2 * s2 * (4.0 * xi + 1.0)
    }
}

/// The interpolation matrix H of Wendland C2 radial basis functions plus a linear polynomial
/// from source points to target points (module documentation), the same for each Cartesian
/// component: u_t = H u_s and f_s = Hᵀ f_t.
#[derive(Debug, Clone)]
pub struct RbfInterpolator {
    n_source: usize,
    n_target: usize,
    /// H, row-major: `h[t * n_source + s]`.
    h: Vec<f64>,
}

impl RbfInterpolator {
    /// Builds H from the n_s × n_s Wendland matrix and the linear polynomial by a dense LU
    /// solve of the (n_s + 4) × (n_s + 4) saddle-point system (faer, partial pivoting).
    ///
    /// Errors: a support radius that is not finite and positive, or smaller than the largest
    /// distance from a target to its nearest source (some target would see no source and take
    /// the polynomial alone); fewer than 4 sources; sources that coincide or do not span three
    /// dimensions (the linear polynomial is then undetermined).
    pub fn new(source: &[Vec3], target: &[Vec3], support_radius: f64) -> Result<Self, CoupleError> {
        if !(support_radius.is_finite() && support_radius > 0.0) {
            return Err(CoupleError::OutOfRange {
                quantity: "support_radius_m".into(),
                value: support_radius,
                range: "finite and > 0".into(),
            });
        }
        let n = source.len();
        if n < 4 {
            return Err(CoupleError::OutOfRange {
                quantity: "number of RBF source points".into(),
                value: n as f64,
                range: "≥ 4 (a linear polynomial in three dimensions has 4 coefficients)".into(),
            });
        }
        let centroid: Vec3 = source.iter().sum::<Vec3>() / n as f64;
        check_spans_three_dimensions(source, &centroid)?;
        check_distinct(source)?;

        // Coverage: every target must lie inside the support of at least one source.
        let coverage = target
            .iter()
            .map(|t| {
                source
                    .iter()
                    .map(|s| (t - s).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        if coverage >= support_radius {
            return Err(CoupleError::OutOfRange {
                quantity: "support_radius_m".into(),
                value: support_radius,
                range: format!(
                    "> {coverage:.6} m, the largest distance from an aero point to its nearest \
                     structural point (several structural point spacings are recommended)"
                ),
            });
        }

        let m = n + 4;
        let mut c = Mat::<f64>::zeros(m, m);
        for i in 0..n {
            for j in 0..n {
                c[(i, j)] = wendland_c2((source[i] - source[j]).norm(), support_radius);
            }
            let d = source[i] - centroid;
            let p = [1.0, d.x, d.y, d.z];
            for (k, pk) in p.into_iter().enumerate() {
                c[(i, n + k)] = pk;
                c[(n + k, i)] = pk;
            }
        }
        // C is symmetric: Hᵀ (first n rows) = C⁻¹ [Φ_ts P_t]ᵀ, one column per target.
        let nt = target.len();
        let mut rhs = Mat::<f64>::zeros(m, nt);
        for (t, xt) in target.iter().enumerate() {
            for (s, xs) in source.iter().enumerate() {
                rhs[(s, t)] = wendland_c2((xt - xs).norm(), support_radius);
            }
            let d = xt - centroid;
            rhs[(n, t)] = 1.0;
            rhs[(n + 1, t)] = d.x;
            rhs[(n + 2, t)] = d.y;
            rhs[(n + 3, t)] = d.z;
        }
        c.partial_piv_lu().solve_in_place(&mut rhs);
        let mut h = vec![0.0; nt * n];
        for t in 0..nt {
            for s in 0..n {
                h[t * n + s] = rhs[(s, t)];
            }
        }
        if h.iter().any(|x| !x.is_finite()) {
            return Err(CoupleError::OutOfRange {
                quantity: "RBF interpolation system".into(),
                value: f64::NAN,
                range: "non-singular (distinct source points spanning three dimensions)".into(),
            });
        }
        Ok(Self {
            n_source: n,
            n_target: nt,
            h,
        })
    }

    /// Number of source points.
    pub fn n_source(&self) -> usize {
        self.n_source
    }

    /// Number of target points.
    pub fn n_target(&self) -> usize {
        self.n_target
    }

    /// The weight H_ts of source `s` in target `t`.
    pub fn weight(&self, t: usize, s: usize) -> f64 {
        self.h[t * self.n_source + s]
    }

    /// u_t = H u_s, written into `out` (length n_target). Allocation-free.
    pub fn interpolate_into(&self, source_values: &[Vec3], out: &mut [Vec3]) {
        debug_assert_eq!(source_values.len(), self.n_source);
        debug_assert_eq!(out.len(), self.n_target);
        for (row, o) in self.h.chunks_exact(self.n_source).zip(out.iter_mut()) {
            *o = row
                .iter()
                .zip(source_values)
                .fold(Vec3::zeros(), |acc, (w, v)| acc + *w * v);
        }
    }

    /// u_t = H u_s.
    pub fn interpolate(&self, source_values: &[Vec3]) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); self.n_target];
        self.interpolate_into(source_values, &mut out);
        out
    }

    /// f_s = Hᵀ f_t, written into `out` (length n_source). Allocation-free.
    pub fn transpose_into(&self, target_values: &[Vec3], out: &mut [Vec3]) {
        debug_assert_eq!(target_values.len(), self.n_target);
        debug_assert_eq!(out.len(), self.n_source);
        out.fill(Vec3::zeros());
        for (row, f) in self.h.chunks_exact(self.n_source).zip(target_values) {
            for (o, w) in out.iter_mut().zip(row) {
                *o += *w * f;
            }
        }
    }

    /// f_s = Hᵀ f_t.
    pub fn transpose(&self, target_values: &[Vec3]) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); self.n_source];
        self.transpose_into(target_values, &mut out);
        out
    }
}

/// The linear polynomial needs sources spanning three dimensions: the smallest principal
/// extent of the cloud (square root of the smallest eigenvalue of its covariance) must not
/// vanish next to the largest.
fn check_spans_three_dimensions(source: &[Vec3], centroid: &Vec3) -> Result<(), CoupleError> {
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for x in source {
        let d = x - centroid;
        cov += d * d.transpose();
    }
    cov /= source.len() as f64;
    let eig = cov.symmetric_eigenvalues();
    let largest = eig.max().max(0.0).sqrt();
    let smallest = eig.min().max(0.0).sqrt();
    if !(largest > 0.0 && smallest > 1e-8 * largest) {
        return Err(CoupleError::OutOfRange {
            quantity: "smallest principal extent of the RBF source points [m]".into(),
            value: smallest,
            range: format!(
                "> 1e-8 × the largest, {largest:.6} m (the points must span three dimensions \
                 for the linear polynomial)"
            ),
        });
    }
    Ok(())
}

/// Coincident sources make the Wendland matrix singular.
fn check_distinct(source: &[Vec3]) -> Result<(), CoupleError> {
    let extent = source
        .iter()
        .flat_map(|a| source.iter().map(move |b| (a - b).norm()))
        .fold(0.0, f64::max);
    for (i, a) in source.iter().enumerate() {
        for (j, b) in source.iter().enumerate().skip(i + 1) {
            let d = (a - b).norm();
            if d <= 1e-10 * extent {
                return Err(CoupleError::OutOfRange {
                    quantity: format!("distance between RBF source points {i} and {j} [m]"),
                    value: d,
                    range: format!("> 1e-10 × the cloud's extent {extent:.6} m (distinct points)"),
                });
            }
        }
    }
    Ok(())
}

/// Interpolation points per beam node: the node and its four satellites (module documentation).
const SATELLITES: usize = 5;

/// The RBF transfer of one surface to one beam whose nodes need not match the mesh columns
/// (module documentation): u_a = H S u_s, f_s = Sᵀ Hᵀ f_a, with S the rigid satellite map.
#[derive(Debug, Clone)]
pub struct RbfTransfer {
    base: SurfaceMesh,
    /// Undeformed beam nodes [m].
    nodes: Vec<Vec3>,
    /// Satellite arms r (satellite − node) [m], `SATELLITES` per node.
    arms: Vec<Vec3>,
    /// Satellites → mesh vertices.
    interpolator: RbfInterpolator,
    support_radius: f64,
    satellite_offset: f64,
}

impl RbfTransfer {
    /// The transfer from beam `nodes` to the vertices of `mesh` with Wendland support radius
    /// `support_radius_m` [m] and satellites at half the mean chord of the mesh from each node.
    pub fn new(
        mesh: &SurfaceMesh,
        nodes: &[Vec3],
        support_radius_m: f64,
    ) -> Result<Self, CoupleError> {
        let n_cols = mesh.n_span_nodes;
        let last = mesh.n_chord_nodes.saturating_sub(1);
        let mean_chord = if n_cols == 0 || mesh.vertices.len() < mesh.n_chord_nodes * n_cols {
            0.0
        } else {
            (0..n_cols)
                .map(|j| (mesh.vertex(last, j) - mesh.vertex(0, j)).norm())
                .sum::<f64>()
                / n_cols as f64
        };
        Self::with_satellite_offset(mesh, nodes, support_radius_m, 0.5 * mean_chord)
    }

    /// As [`RbfTransfer::new`] with the satellite distance a = `satellite_offset_m` [m] > 0.
    pub fn with_satellite_offset(
        mesh: &SurfaceMesh,
        nodes: &[Vec3],
        support_radius_m: f64,
        satellite_offset_m: f64,
    ) -> Result<Self, CoupleError> {
        let mismatch = |reason: String| CoupleError::Mismatch {
            surface: mesh.name.clone(),
            reason,
        };
        if mesh.n_chord_nodes < 2
            || mesh.n_span_nodes < 2
            || mesh.vertices.len() != mesh.n_chord_nodes * mesh.n_span_nodes
        {
            return Err(mismatch(format!(
                "mesh of {} vertices is not a {} × {} grid of at least 2 × 2",
                mesh.vertices.len(),
                mesh.n_chord_nodes,
                mesh.n_span_nodes
            )));
        }
        if nodes.len() < 2 {
            return Err(mismatch(format!(
                "the RBF transfer needs a beam of at least 2 nodes, got {}",
                nodes.len()
            )));
        }
        if !(satellite_offset_m.is_finite() && satellite_offset_m > 0.0) {
            return Err(CoupleError::OutOfRange {
                quantity: format!("surface '{}': satellite offset [m]", mesh.name),
                value: satellite_offset_m,
                range: "finite and > 0".into(),
            });
        }
        let mut arms = Vec::with_capacity(SATELLITES * nodes.len());
        for k in 0..nodes.len() {
            let (a, b) = match k {
                0 => (nodes[0], nodes[1]),
                k if k + 1 == nodes.len() => (nodes[k - 1], nodes[k]),
                k => (nodes[k - 1], nodes[k + 1]),
            };
            let tangent = (b - a).try_normalize(0.0).ok_or_else(|| {
                mismatch(format!(
                    "beam nodes around node {k} coincide: no beam direction"
                ))
            })?;
            // Chordwise axis: x̂ without its component along the beam; a beam along x takes ẑ.
            let mut e1 = Vec3::x() - tangent * tangent.x;
            if e1.norm() < 1e-3 {
                e1 = Vec3::z() - tangent * tangent.z;
            }
            let e1 = e1.normalize();
            let e2 = tangent.cross(&e1);
            let a = satellite_offset_m;
            arms.extend([Vec3::zeros(), a * e1, -a * e1, a * e2, -a * e2]);
        }
        let satellites: Vec<Vec3> = arms
            .iter()
            .enumerate()
            .map(|(s, r)| nodes[s / SATELLITES] + r)
            .collect();
        let interpolator = RbfInterpolator::new(&satellites, &mesh.vertices, support_radius_m)
            .map_err(|e| match e {
                CoupleError::OutOfRange {
                    quantity,
                    value,
                    range,
                } => CoupleError::OutOfRange {
                    quantity: format!("surface '{}': {quantity}", mesh.name),
                    value,
                    range,
                },
                other => other,
            })?;
        Ok(Self {
            base: mesh.clone(),
            nodes: nodes.to_vec(),
            arms,
            interpolator,
            support_radius: support_radius_m,
            satellite_offset: satellite_offset_m,
        })
    }

    /// The undeformed mesh.
    pub fn base(&self) -> &SurfaceMesh {
        &self.base
    }

    /// The undeformed beam nodes [m].
    pub fn nodes(&self) -> &[Vec3] {
        &self.nodes
    }

    /// The Wendland support radius R [m].
    pub fn support_radius(&self) -> f64 {
        self.support_radius
    }

    /// The satellite distance a [m].
    pub fn satellite_offset(&self) -> f64 {
        self.satellite_offset
    }

    /// The satellite points → mesh vertices interpolation.
    pub fn interpolator(&self) -> &RbfInterpolator {
        &self.interpolator
    }

    /// The displacement of every mesh vertex, H S u [m] (vertex order of the mesh).
    pub fn vertex_displacements(&self, u: &NodalDisplacements) -> Vec<Vec3> {
        let satellite: Vec<Vec3> = self
            .arms
            .iter()
            .enumerate()
            .map(|(s, r)| {
                let n = s / SATELLITES;
                u.translation[n] + u.rotation[n].cross(r)
            })
            .collect();
        self.interpolator.interpolate(&satellite)
    }

    /// The nodal loads of forces applied at the mesh vertices, Sᵀ Hᵀ f [N, N m].
    pub fn vertex_loads(&self, vertex_forces: &[Vec3]) -> NodalLoads {
        let satellite = self.interpolator.transpose(vertex_forces);
        let mut loads = NodalLoads::zeros(self.nodes.len());
        for (s, (f, r)) in satellite.iter().zip(&self.arms).enumerate() {
            let n = s / SATELLITES;
            loads.force[n] += f;
            loads.moment[n] += r.cross(f);
        }
        loads
    }
}

impl Transfer for RbfTransfer {
    fn deform(&self, u: &NodalDisplacements) -> SurfaceMesh {
        self.base.displaced(&self.vertex_displacements(u))
    }

    fn loads(&self, f: &PanelForces) -> NodalLoads {
        let ns = self.base.n_span_nodes;
        let mut vertex_forces = vec![Vec3::zeros(); self.base.vertices.len()];
        for i in 0..self.base.n_chord_panels() {
            for j in 0..self.base.n_span_panels() {
                let force = f.force[self.base.panel_index(i, j)];
                let (front, back) = (0.375 * force, 0.125 * force);
                vertex_forces[i * ns + j] += front;
                vertex_forces[i * ns + j + 1] += front;
                vertex_forces[(i + 1) * ns + j] += back;
                vertex_forces[(i + 1) * ns + j + 1] += back;
            }
        }
        self.vertex_loads(&vertex_forces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A swept (0.3), dihedral (0.1), tapered, cambered half wing of span 4.8 m with
    /// `nc` × `ns` vertices, and `n_nodes` beam nodes on its 35 % chord line — a beam that does
    /// not match the mesh columns.
    fn wing(nc: usize, ns: usize, n_nodes: usize, camber: f64) -> (SurfaceMesh, Vec<Vec3>) {
        let span = 4.8;
        let chord = |y: f64| 1.0 - 0.05 * y;
        let mut vertices = Vec::new();
        for i in 0..nc {
            for j in 0..ns {
                let y = span * j as f64 / (ns - 1) as f64;
                let xi = i as f64 / (nc - 1) as f64;
                vertices.push(Vec3::new(
                    0.3 * y + xi * chord(y),
                    y,
                    0.1 * y + camber * xi * (1.0 - xi),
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
        let nodes = (0..n_nodes)
            .map(|k| {
                let y = span * k as f64 / (n_nodes - 1) as f64;
                Vec3::new(0.3 * y + 0.35 * chord(y), y, 0.1 * y)
            })
            .collect();
        (mesh, nodes)
    }

    /// The bound-vortex midpoint of panel (i, j) of `m`.
    fn bound_midpoint(m: &SurfaceMesh, i: usize, j: usize) -> Vec3 {
        let e = |jj: usize| m.vertex(i, jj) + 0.25 * (m.vertex(i + 1, jj) - m.vertex(i, jj));
        0.5 * (e(j) + e(j + 1))
    }

    /// A deterministic pseudo-random number in [−1, 1) (a linear congruential generator), so
    /// the fixtures need no extra dependency.
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn wendland_c2_has_its_closed_form_values() {
        // φ(0) = 1, φ(R/2) = (1/2)⁴·3 = 0.1875, φ(R) = 0, zero beyond: exact in binary.
        assert_eq!(wendland_c2(0.0, 2.0), 1.0);
        assert_eq!(wendland_c2(1.0, 2.0), 0.1875);
        assert_eq!(wendland_c2(2.0, 2.0), 0.0);
        assert_eq!(wendland_c2(3.0, 2.0), 0.0);
        // C2 at the support edge: φ'(r) = −20 (r/R)(1 − r/R)³/R vanishes at R; the one-sided
        // difference over δ = 1e-4 R is O(δ²) = 1e-8-small relative to φ'(R/2) = −1.25/R.
        let (r, d) = (2.0, 2e-4);
        let slope = (wendland_c2(r, 2.0) - wendland_c2(r - d, 2.0)) / d;
        assert!(slope.abs() < 1e-8, "{slope}");
    }

    #[test]
    fn interpolator_reproduces_linear_fields_exactly() {
        let mut s = 7;
        let source: Vec<Vec3> = (0..40)
            .map(|_| Vec3::new(lcg(&mut s), 3.0 * lcg(&mut s), 0.5 * lcg(&mut s)))
            .collect();
        let target: Vec<Vec3> = (0..60)
            .map(|_| Vec3::new(lcg(&mut s), 3.0 * lcg(&mut s), 0.5 * lcg(&mut s)))
            .collect();
        let h = RbfInterpolator::new(&source, &target, 2.5).unwrap();
        let a = Vec3::new(0.3, -0.1, 0.7);
        let b = nalgebra::Matrix3::new(0.2, -0.4, 0.1, 0.5, 0.3, -0.2, -0.1, 0.6, 0.25);
        let field = |x: &Vec3| a + b * x;
        let values: Vec<Vec3> = source.iter().map(field).collect();
        let out = h.interpolate(&values);
        for (x, u) in target.iter().zip(&out) {
            // Linear fields lie in the polynomial space (γ = 0): exact up to the round-off of a
            // well-conditioned 44 × 44 solve, relative to |u| ~ 1.
            assert!((u - field(x)).norm() < 1e-12, "{}", (u - field(x)).norm());
        }
        // At the sources themselves H is the identity (interpolation, not approximation).
        let at_sources = RbfInterpolator::new(&source, &source, 2.5).unwrap();
        for t in 0..source.len() {
            for k in 0..source.len() {
                let delta = if t == k { 1.0 } else { 0.0 };
                assert!((at_sources.weight(t, k) - delta).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn rigid_motions_are_reproduced_exactly_on_a_non_matching_mesh() {
        // 7 beam nodes under a 6 × 25-vertex cambered, swept, dihedral mesh.
        let (mesh, nodes) = wing(6, 25, 7, 0.08);
        let t = RbfTransfer::new(&mesh, &nodes, 2.0).unwrap();
        let u0 = Vec3::new(0.01, -0.02, 0.05);
        let theta = Vec3::new(0.03, -0.04, 0.02);
        let origin = Vec3::new(0.2, 1.0, -0.1);
        let u = NodalDisplacements {
            translation: nodes
                .iter()
                .map(|x| u0 + theta.cross(&(x - origin)))
                .collect(),
            rotation: vec![theta; nodes.len()],
        };
        let d = t.vertex_displacements(&u);
        for (x, dx) in mesh.vertices.iter().zip(&d) {
            let exact = u0 + theta.cross(&(x - origin));
            // The rigid field is linear, so the polynomial carries it: round-off only.
            assert!((dx - exact).norm() < 1e-12, "{}", (dx - exact).norm());
        }
        let deformed = t.deform(&u);
        for ((a, b), dx) in deformed.vertices.iter().zip(&mesh.vertices).zip(&d) {
            assert!((a - b - dx).norm() < 1e-15);
        }
    }

    #[test]
    fn spanwise_linear_field_without_rotation_is_reproduced_on_an_unswept_beam() {
        // Unswept, no dihedral: the satellites sit at the nodes' y, so a field u(y) = a + b y
        // with θ = 0 is linear in space at every satellite and must come out exactly.
        let (nc, ns) = (5, 25);
        let mut vertices = Vec::new();
        for i in 0..nc {
            for j in 0..ns {
                let xi = i as f64 / (nc - 1) as f64;
                vertices.push(Vec3::new(xi, 3.0 * j as f64 / (ns - 1) as f64, 0.05 * xi));
            }
        }
        let mesh = SurfaceMesh {
            name: "plate".into(),
            vertices,
            n_chord_nodes: nc,
            n_span_nodes: ns,
            symmetric: false,
        };
        let nodes: Vec<Vec3> = (0..7)
            .map(|k| Vec3::new(0.4, 0.5 * k as f64, 0.0))
            .collect();
        let t = RbfTransfer::new(&mesh, &nodes, 1.5).unwrap();
        let (a, b) = (Vec3::new(0.01, 0.0, -0.02), Vec3::new(0.002, 0.001, 0.03));
        let u = NodalDisplacements {
            translation: nodes.iter().map(|x| a + b * x.y).collect(),
            rotation: vec![Vec3::zeros(); 7],
        };
        for (x, dx) in mesh.vertices.iter().zip(t.vertex_displacements(&u)) {
            assert!((dx - (a + b * x.y)).norm() < 1e-12);
        }
    }

    /// A flat rectangular wing of chord 1 m and span `span` with `nc` × `ns` vertices, and
    /// `n_nodes` beam nodes on its 35 % chord line.
    fn rectangle(nc: usize, ns: usize, n_nodes: usize, span: f64) -> (SurfaceMesh, Vec<Vec3>) {
        let mut vertices = Vec::new();
        for i in 0..nc {
            for j in 0..ns {
                let xi = i as f64 / (nc - 1) as f64;
                vertices.push(Vec3::new(xi, span * j as f64 / (ns - 1) as f64, 0.0));
            }
        }
        let mesh = SurfaceMesh {
            name: "plate".into(),
            vertices,
            n_chord_nodes: nc,
            n_span_nodes: ns,
            symmetric: true,
        };
        let nodes = (0..n_nodes)
            .map(|k| Vec3::new(0.35, span * k as f64 / (n_nodes - 1) as f64, 0.0))
            .collect();
        (mesh, nodes)
    }

    #[test]
    fn bending_and_twist_reach_a_non_matching_mesh() {
        // A quadratic bending w = κ y²/2 with slope θ_x = κ y and a linear twist θ_y = τ y on
        // 7 nodes under 25 mesh columns; each mesh point should move as its chordwise section
        // does: u = w ẑ + θ(y) × (x − X(y)), X(y) the beam axis.
        let span = 4.8;
        let (mesh, nodes) = rectangle(6, 25, 7, span);
        let (kappa, tau) = (0.01, 0.005);
        let theta = |y: f64| Vec3::new(kappa * y, tau * y, 0.0);
        let w = |y: f64| Vec3::new(0.0, 0.0, 0.5 * kappa * y * y);
        let section = |x: &Vec3| w(x.y) + theta(x.y).cross(&(x - Vec3::new(0.35, x.y, 0.0)));
        let u = NodalDisplacements {
            translation: nodes.iter().map(|x| w(x.y)).collect(),
            rotation: nodes.iter().map(|x| theta(x.y)).collect(),
        };
        let tip_motion = section(&mesh.vertex(5, 24)).norm();
        let worst = |radius: f64| {
            let t = RbfTransfer::new(&mesh, &nodes, radius).unwrap();
            mesh.vertices
                .iter()
                .zip(t.vertex_displacements(&u))
                .map(|(x, d)| (d - section(x)).norm())
                .fold(0.0, f64::max)
                / tip_motion
        };
        // The field is quadratic along the span and bilinear over the chord, outside the
        // linear polynomial: what remains is interpolation error over node spacings of 0.8 m,
        // which shrinks as the support grows relative to the spacing (compact-support RBFs
        // interpolate well only when R spans several points; Rendall & Allen 2008). Measured
        // worst errors relative to the tip trailing-edge motion: 3.73 % (R = 2 m, 2.5
        // spacings), 1.28 % (R = 5 m), 0.66 % (R = 10 m, global). The bounds are these values
        // + ~15 %: same algorithm and mesh, a tripwire for regressions.
        let (e2, e5, e10) = (worst(2.0), worst(5.0), worst(10.0));
        assert!(e2 > e5 && e5 > e10, "{e2} {e5} {e10}");
        assert!(e2 < 0.043 && e5 < 0.015 && e10 < 0.0076, "{e2} {e5} {e10}");
    }

    fn vec3() -> impl Strategy<Value = Vec3> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        /// Σ F_panel · δ(bound midpoint) = Σ (F_n · u_n + M_n · θ_n) for random panel forces and
        /// random nodal displacements and rotations, to round-off: H and Hᵀ are exact transposes.
        #[test]
        fn virtual_work_is_conserved(
            camber in 0.0..0.2f64,
            forces in proptest::collection::vec(vec3(), 5 * 24),
            trans in proptest::collection::vec(vec3(), 7),
            rot in proptest::collection::vec(vec3(), 7),
        ) {
            let (mesh, nodes) = wing(6, 25, 7, camber);
            let t = RbfTransfer::new(&mesh, &nodes, 2.0).unwrap();
            let u = NodalDisplacements { translation: trans, rotation: rot };
            let f = PanelForces { force: forces, at: Vec::new() };
            let deformed = t.deform(&u);
            let mut aero_work = 0.0;
            for i in 0..mesh.n_chord_panels() {
                for j in 0..mesh.n_span_panels() {
                    let delta = bound_midpoint(&deformed, i, j) - bound_midpoint(&mesh, i, j);
                    aero_work += f.force[mesh.panel_index(i, j)].dot(&delta);
                }
            }
            let loads = t.loads(&f);
            let struct_work: f64 = (0..7)
                .map(|n| loads.force[n].dot(&u.translation[n]) + loads.moment[n].dot(&u.rotation[n]))
                .sum();
            // Scale: Σ|F|·(|u| + |θ|·lever ~ 10 m): the round-off of the two sums.
            let scale = f.force.iter().map(|v| v.norm()).sum::<f64>() * 10.0;
            prop_assert!((aero_work - struct_work).abs() <= 1e-12 * scale,
                "aero {} vs struct {}", aero_work, struct_work);
        }
    }

    #[test]
    fn total_force_and_moment_are_preserved() {
        // H reproduces rigid motions, so Hᵀ preserves the resultant force and moment.
        let (mesh, nodes) = wing(6, 25, 7, 0.1);
        let t = RbfTransfer::new(&mesh, &nodes, 2.0).unwrap();
        let f = PanelForces {
            force: (0..mesh.n_panels())
                .map(|k| Vec3::new(0.01 * k as f64, -0.2, 1.0 + 0.03 * k as f64))
                .collect(),
            at: Vec::new(),
        };
        let loads = t.loads(&f);
        let total: Vec3 = loads.force.iter().sum();
        let expected: Vec3 = f.force.iter().sum();
        assert!((total - expected).norm() < 1e-12 * expected.norm());
        let m_struct: Vec3 = (0..nodes.len())
            .map(|n| nodes[n].cross(&loads.force[n]) + loads.moment[n])
            .sum();
        let mut m_aero = Vec3::zeros();
        for i in 0..mesh.n_chord_panels() {
            for j in 0..mesh.n_span_panels() {
                m_aero += bound_midpoint(&mesh, i, j).cross(&f.force[mesh.panel_index(i, j)]);
            }
        }
        assert!((m_struct - m_aero).norm() < 1e-12 * m_aero.norm());
    }

    #[test]
    fn too_small_a_support_radius_is_an_error_naming_it() {
        let (mesh, nodes) = wing(6, 25, 7, 0.0);
        let err = RbfTransfer::new(&mesh, &nodes, 0.05).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("surface 'wing': support_radius_m = 0.05"),
            "{text}"
        );
        assert!(
            text.contains("largest distance from an aero point"),
            "{text}"
        );
        for bad in [0.0, -1.0, f64::NAN] {
            assert!(RbfTransfer::new(&mesh, &nodes, bad).is_err());
        }
    }

    #[test]
    fn degenerate_beams_are_errors() {
        let (mesh, nodes) = wing(3, 5, 3, 0.0);
        let err = RbfTransfer::new(&mesh, &nodes[..1], 2.0).unwrap_err();
        assert!(err.to_string().contains("at least 2 nodes"), "{err}");
        let same = vec![nodes[0]; 3];
        let err = RbfTransfer::new(&mesh, &same, 2.0).unwrap_err();
        assert!(err.to_string().contains("coincide"), "{err}");
        // Sources on one plane: the linear polynomial is undetermined.
        let flat: Vec<Vec3> = (0..9)
            .map(|k| Vec3::new((k % 3) as f64, (k / 3) as f64, 0.0))
            .collect();
        let err = RbfInterpolator::new(&flat, &flat, 3.0).unwrap_err();
        assert!(err.to_string().contains("span three dimensions"), "{err}");
    }

    #[test]
    fn transfer_kind_builds_either_scheme() {
        use crate::transfer::{BeamToLattice, SurfaceTransfer, TransferKind};
        let (mesh, nodes) = wing(4, 7, 7, 0.05);
        let u = NodalDisplacements {
            translation: (0..7)
                .map(|k| Vec3::new(0.0, 0.0, 0.01 * k as f64))
                .collect(),
            rotation: (0..7)
                .map(|k| Vec3::new(0.0, 0.002 * k as f64, 0.0))
                .collect(),
        };
        let rbf = TransferKind::Rbf {
            support_radius_m: 2.0,
        }
        .build(&mesh, &nodes)
        .unwrap();
        assert!(matches!(rbf, SurfaceTransfer::Rbf(_)));
        let direct = RbfTransfer::new(&mesh, &nodes, 2.0).unwrap();
        assert_eq!(rbf.deform(&u), direct.deform(&u));
        let rigid = TransferKind::RigidLink.build(&mesh, &nodes).unwrap();
        let direct = BeamToLattice::new(&mesh, &nodes).unwrap();
        assert!(matches!(rigid, SurfaceTransfer::RigidLink(_)));
        assert_eq!(rigid.deform(&u), direct.deform(&u));
    }
}
