//! Mass: the consistent mass matrix of the beam elements, lumped (point) masses with offsets
//! and inertia tensors, non-structural mass per unit length, the rigid-body modes, mass
//! properties (mass, centre of gravity, inertia tensor) and body-force loads from M.
//!
//! M is assembled exactly as K ([`super::assembly`]): M = Σ_e Tᵀ m_e T + Σ_p M_p, global DOF
//! 6 × node + component (u_x u_y u_z θ_x θ_y θ_z). Everything here derives from M and the
//! rigid-body modes Φ, so the mass, the centre of gravity, the inertia and the inertia loads
//! of a later inertia-relief or time-domain analysis are one operator, not four formulas.

use super::element::{Matrix12, element_transformation};
use super::{BeamElementKind, BeamModel};
use crate::{NodalLoads, StructError};
use faer::Mat;
use flexaero_core::Vec3;
use nalgebra::{Matrix3, Matrix6};

/// The consistent mass matrix of a straight prismatic Euler–Bernoulli element of length `l`
/// \[m\], mass per unit length `mass_per_length` (ρA) \[kg/m\] and polar mass moment of
/// inertia per unit length `mass_moment_per_length` (ρ I_p about the element axis) \[kg m\],
/// in the local frame (DOF order of [`super::element_stiffness_local`]):
///
/// ```text
///  axial   (u₁,u₂):    ρAL/6  [ 2 1; 1 2 ]
///  torsion (θx₁,θx₂):  ρI_pL/6 [ 2 1; 1 2 ]
///  x–y plane (v₁,θz₁,v₂,θz₂):  ρAL/420 [ 156  22L   54  −13L;  22L  4L²  13L  −3L²;
///                                         54  13L  156  −22L; −13L −3L² −22L   4L² ]
///  x–z plane (w₁,θy₁,w₂,θy₂):  the same with the signs of the odd-L terms reversed
///                              (θ_y = −dw/dx)
/// ```
///
/// The same linear (axial, torsion) and cubic Hermite (bending) shape functions as the
/// stiffness, so M and K are consistent (J. S. Przemieniecki, *Theory of Matrix Structural
/// Analysis*, McGraw-Hill, 1968, eq. 11.41, without the rotary-inertia and shear terms).
/// Rigid-body motions are represented exactly, so the element's mass, first and second
/// moments follow exactly from Φᵀ M Φ — except the section's own rotary inertia about its
/// transverse axes (ρ I_y L, ρ I_z L), which the Euler–Bernoulli element leaves out; for a
/// slender beam it is (r/L)² of the line inertia.
pub fn element_mass_local(l: f64, mass_per_length: f64, mass_moment_per_length: f64) -> Matrix12 {
    let mut m = Matrix12::zeros();
    let axial = mass_per_length * l / 6.0;
    m[(0, 0)] = 2.0 * axial;
    m[(0, 6)] = axial;
    m[(6, 6)] = 2.0 * axial;
    let torsion = mass_moment_per_length * l / 6.0;
    m[(3, 3)] = 2.0 * torsion;
    m[(3, 9)] = torsion;
    m[(9, 9)] = 2.0 * torsion;
    let c = mass_per_length * l / 420.0;
    let (l1, l2) = (l, l * l);
    // x–y plane: v₁ = 1, θz₁ = 5, v₂ = 7, θz₂ = 11.
    m[(1, 1)] = 156.0 * c;
    m[(1, 5)] = 22.0 * l1 * c;
    m[(1, 7)] = 54.0 * c;
    m[(1, 11)] = -13.0 * l1 * c;
    m[(5, 5)] = 4.0 * l2 * c;
    m[(5, 7)] = 13.0 * l1 * c;
    m[(5, 11)] = -3.0 * l2 * c;
    m[(7, 7)] = 156.0 * c;
    m[(7, 11)] = -22.0 * l1 * c;
    m[(11, 11)] = 4.0 * l2 * c;
    // x–z plane: w₁ = 2, θy₁ = 4, w₂ = 8, θy₂ = 10 (θ_y = −dw/dx).
    m[(2, 2)] = 156.0 * c;
    m[(2, 4)] = -22.0 * l1 * c;
    m[(2, 8)] = 54.0 * c;
    m[(2, 10)] = 13.0 * l1 * c;
    m[(4, 4)] = 4.0 * l2 * c;
    m[(4, 8)] = -13.0 * l1 * c;
    m[(4, 10)] = -3.0 * l2 * c;
    m[(8, 8)] = 156.0 * c;
    m[(8, 10)] = 22.0 * l1 * c;
    m[(10, 10)] = 4.0 * l2 * c;
    for i in 0..12 {
        for j in 0..i {
            m[(i, j)] = m[(j, i)];
        }
    }
    m
}

/// A rigid point mass attached to a node: an engine, payload, ballast, a battery.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// The node it is attached to (rigidly).
    pub node: usize,
    /// Mass \[kg\], ≥ 0.
    pub mass: f64,
    /// Position of its centre of gravity relative to the node \[m\], global frame.
    pub offset: Vec3,
    /// Inertia tensor about its own centre of gravity \[kg m²\], global axes; symmetric,
    /// positive semi-definite.
    pub inertia: Matrix3<f64>,
}

impl PointMass {
    /// A point mass without offset or rotary inertia.
    pub fn at_node(node: usize, mass: f64) -> Self {
        Self {
            node,
            mass,
            offset: Vec3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// Its 6×6 mass matrix in the node's DOF (u, θ): the mass point moves with
    /// u_p = u + θ × s = u − [s×] θ, so
    ///
    /// ```text
    ///  M_p = [ m I      −m [s×]            ]
    ///        [ m [s×]   J + m (|s|² I − s sᵀ) ]
    /// ```
    /// (kinetic energy ½ m |u_p|² + ½ θᵀ J θ; the lower-right block is the parallel-axis
    /// theorem).
    pub fn node_matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let s = self.offset;
        let sx = s.cross_matrix();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * sx));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * sx));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(
            &(self.inertia + m * (Matrix3::identity() * s.norm_squared() - s * s.transpose())),
        );
        out
    }
}

/// The mass that is not in the elements' sections: point masses and non-structural mass per
/// unit length (fuel, systems, skins that carry no load), per element.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MassModel {
    /// Point masses at nodes.
    pub point_masses: Vec<PointMass>,
    /// Non-structural mass per unit length of each element \[kg/m\] (empty: none), on the
    /// element axis, with the consistent distribution of the element's own mass.
    pub nonstructural_per_length: Vec<f64>,
}

impl MassModel {
    /// Checks the data against a model of `n_nodes` nodes and `n_elements` elements: node
    /// indices in range, masses finite and ≥ 0, offsets finite, inertia tensors symmetric and
    /// positive semi-definite, one non-structural value per element (or none).
    pub fn validate(&self, n_nodes: usize, n_elements: usize) -> Result<(), StructError> {
        for (p, pm) in self.point_masses.iter().enumerate() {
            if pm.node >= n_nodes {
                return Err(StructError::NodeOutOfRange {
                    node: pm.node,
                    n_nodes,
                    element: None,
                });
            }
            let bad = |name: &'static str, value: f64, range: &'static str| {
                Err(StructError::OutOfRange {
                    name,
                    value,
                    range,
                    element: Some(p),
                })
            };
            if !(pm.mass.is_finite() && pm.mass >= 0.0) {
                return bad(
                    "point mass [kg] (point mass number)",
                    pm.mass,
                    "finite, >= 0",
                );
            }
            if let Some(&v) = pm.offset.iter().find(|c| !c.is_finite()) {
                return bad("point mass offset [m] (point mass number)", v, "finite");
            }
            let j = &pm.inertia;
            if let Some(&v) = j.iter().find(|c| !c.is_finite()) {
                return bad(
                    "point mass inertia [kg m^2] (point mass number)",
                    v,
                    "finite",
                );
            }
            let asym = (j - j.transpose()).abs().max();
            if asym > 1e-12 * j.abs().max() {
                return bad(
                    "point mass inertia asymmetry [kg m^2] (point mass number)",
                    asym,
                    "symmetric (J_ij = J_ji)",
                );
            }
            let smallest = j.symmetric_eigenvalues().min();
            if smallest < -1e-12 * j.abs().max() {
                return bad(
                    "point mass inertia, smallest principal moment [kg m^2] (point mass number)",
                    smallest,
                    ">= 0 (positive semi-definite)",
                );
            }
        }
        if !self.nonstructural_per_length.is_empty() {
            if self.nonstructural_per_length.len() != n_elements {
                return Err(StructError::LengthMismatch {
                    name: "nonstructural_per_length",
                    expected: n_elements,
                    found: self.nonstructural_per_length.len(),
                });
            }
            if let Some((e, &v)) = self
                .nonstructural_per_length
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(StructError::OutOfRange {
                    name: "non-structural mass per length [kg/m]",
                    value: v,
                    range: "finite, >= 0",
                    element: Some(e),
                });
            }
        }
        Ok(())
    }

    fn nonstructural(&self, e: usize) -> f64 {
        self.nonstructural_per_length.get(e).copied().unwrap_or(0.0)
    }

    /// Whether there is any mass in it.
    pub fn is_empty(&self) -> bool {
        self.point_masses.is_empty() && self.nonstructural_per_length.iter().all(|v| *v == 0.0)
    }

    /// The nodal loads of this mass (not the elements' own) in a uniform body-force field
    /// `acceleration` \[m/s²\] (gravity, or −a of a rigid-body acceleration a), consistent with
    /// its mass matrix: f = M Φ [a; 0] with M the non-structural element matrices and the point
    /// masses — a point mass gives m a at its node and the moment s × (m a) of its offset, the
    /// non-structural mass of an element its consistent load (the forces μ L a/2 and the end
    /// moments ±μ L² a_⊥/12 of a uniform line load).
    pub fn body_force_loads<E: BeamElementKind>(
        &self,
        model: &BeamModel<E>,
        acceleration: Vec3,
    ) -> NodalLoads {
        let mut loads = NodalLoads::zeros(model.nodes.len());
        for p in &self.point_masses {
            let f = p.mass * acceleration;
            loads.force[p.node] += f;
            loads.moment[p.node] += p.offset.cross(&f);
        }
        for (e, &mu) in self.nonstructural_per_length.iter().enumerate() {
            if mu == 0.0 {
                continue;
            }
            let Some(rotation) = model.element_rotation(e) else {
                continue;
            };
            let l = model.element_length(e);
            let t = element_transformation(&rotation);
            let m = t.transpose() * element_mass_local(l, mu, 0.0) * t;
            let mut a = nalgebra::SVector::<f64, 12>::zeros();
            for k in 0..3 {
                a[k] = acceleration[k];
                a[6 + k] = acceleration[k];
            }
            let f = m * a;
            let nodes = model.elements[e].nodes();
            for (end, &node) in nodes.iter().enumerate() {
                for k in 0..3 {
                    loads.force[node][k] += f[6 * end + k];
                    loads.moment[node][k] += f[6 * end + 3 + k];
                }
            }
        }
        loads
    }
}

/// The global-frame consistent mass matrix of element `e` with `extra_per_length` \[kg/m\]
/// of non-structural mass, or `None` if the element is degenerate.
pub(crate) fn element_mass_matrix<E: BeamElementKind>(
    model: &BeamModel<E>,
    e: usize,
    extra_per_length: f64,
) -> Option<Matrix12> {
    let rotation = model.element_rotation(e)?;
    let l = model.element_length(e);
    let el = &model.elements[e];
    let m = element_mass_local(
        l,
        el.mass_per_length() + extra_per_length,
        el.mass_moment_per_length(),
    );
    let t = element_transformation(&rotation);
    Some(t.transpose() * m * t)
}

/// Calls `add(row, col, value)` for every non-zero contribution to the global mass matrix M
/// (6 n × 6 n, no support applied): the consistent element matrices (with the non-structural
/// mass of `masses`) and the point masses. Entries for the same (row, col) are to be summed,
/// as for [`super::assemble_stiffness_into`]. The model and `masses` must be valid.
pub fn assemble_mass_into<E: BeamElementKind>(
    model: &BeamModel<E>,
    masses: &MassModel,
    mut add: impl FnMut(usize, usize, f64),
) {
    for e in 0..model.elements.len() {
        let Some(me) = element_mass_matrix(model, e, masses.nonstructural(e)) else {
            debug_assert!(false, "element {e} is degenerate: validate the model first");
            continue;
        };
        super::assembly::scatter_element(&me, model.elements[e].nodes(), &mut add);
    }
    for p in &masses.point_masses {
        let mp = p.node_matrix();
        for i in 0..6 {
            for j in 0..6 {
                let v = mp[(i, j)];
                if v != 0.0 {
                    add(6 * p.node + i, 6 * p.node + j, v);
                }
            }
        }
    }
}

/// The global mass matrix as a dense 6 n × 6 n faer matrix (no support applied).
pub fn assemble_mass_dense<E: BeamElementKind>(
    model: &BeamModel<E>,
    masses: &MassModel,
) -> Mat<f64> {
    let n = 6 * model.nodes.len();
    let mut m = Mat::<f64>::zeros(n, n);
    assemble_mass_into(model, masses, |i, j, v| m[(i, j)] += v);
    m
}

/// The six rigid-body modes of nodes at `nodes` about `reference` (6 n × 6, global frame):
/// columns 0–2 unit translations along x, y, z; columns 3–5 unit rotations about the axes
/// through `reference`, whose node displacement is e_k × (x_i − reference) and rotation e_k.
/// K Φ = 0 for any free structure (the patch test of the assembly).
pub fn rigid_body_modes(nodes: &[Vec3], reference: Vec3) -> Mat<f64> {
    let mut phi = Mat::<f64>::zeros(6 * nodes.len(), 6);
    for (i, x) in nodes.iter().enumerate() {
        let r = x - reference;
        for k in 0..3 {
            phi[(6 * i + k, k)] = 1.0;
            let mut axis = Vec3::zeros();
            axis[k] = 1.0;
            let u = axis.cross(&r);
            for c in 0..3 {
                phi[(6 * i + c, 3 + k)] = u[c];
            }
            phi[(6 * i + 3 + k, 3 + k)] = 1.0;
        }
    }
    phi
}

/// Mass, centre of gravity and inertia tensor of a structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass \[kg\].
    pub mass: f64,
    /// Centre of gravity \[m\], global frame.
    pub centre_of_gravity: Vec3,
    /// Inertia tensor about the centre of gravity \[kg m²\], global axes (I_xx = ∫(y² + z²) dm,
    /// products of inertia with the minus sign: I_xy = −∫ x y dm).
    pub inertia: Matrix3<f64>,
}

impl MassProperties {
    /// The mass properties of the structure whose mass matrix is `m` (6 n × 6 n, global DOF)
    /// and whose nodes are at `nodes`: the rigid-body mass matrix about the origin
    /// M_rb = Φᵀ M Φ = [ m I, −m [c×]; m [c×], J_O ] gives m, the centre of gravity c
    /// (from the coupling block) and, by the parallel-axis theorem, the inertia about c,
    /// J_c = J_O − m (|c|² I − c cᵀ). For the deformed structure pass the deformed nodes (and
    /// the mass matrix assembled on them).
    pub fn from_mass_matrix(m: &Mat<f64>, nodes: &[Vec3]) -> Self {
        let phi = rigid_body_modes(nodes, Vec3::zeros());
        let mphi = m * &phi;
        Self::from_rigid_body_mass(&(phi.transpose() * &mphi))
    }

    /// The mass properties from the rigid-body mass matrix about the origin, M_rb = Φᵀ M Φ
    /// (6 × 6, Φ from [`rigid_body_modes`] about the origin).
    pub fn from_rigid_body_mass(rb: &Mat<f64>) -> Self {
        // Average the symmetric pairs against round-off.
        let entry = |i: usize, j: usize| 0.5 * (rb[(i, j)] + rb[(j, i)]);
        let mass = (entry(0, 0) + entry(1, 1) + entry(2, 2)) / 3.0;
        // Coupling block S = M_rb[0..3, 3..6] = −m [c×]: S₁₂ = m c_x, S₂₀ = m c_y, S₀₁ = m c_z.
        let s = |i: usize, j: usize| 0.5 * (rb[(i, 3 + j)] - rb[(j, 3 + i)]);
        let c = if mass > 0.0 {
            Vec3::new(s(1, 2), s(2, 0), s(0, 1)) / mass
        } else {
            Vec3::zeros()
        };
        let mut j_o = Matrix3::zeros();
        for a in 0..3 {
            for b in 0..3 {
                j_o[(a, b)] = entry(3 + a, 3 + b);
            }
        }
        let inertia = j_o - mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        Self {
            mass,
            centre_of_gravity: c,
            inertia,
        }
    }

    /// The mass properties of `model` with `masses`, assembled on the model's nodes.
    pub fn of<E: BeamElementKind>(model: &BeamModel<E>, masses: &MassModel) -> Self {
        Self::from_mass_matrix(&assemble_mass_dense(model, masses), &model.nodes)
    }
}

/// The nodal loads of a uniform body-force field (gravity, or the inertia load −a of a
/// rigid-body acceleration a) with `acceleration` \[m/s²\] of every mass point:
/// f = M Φ [a; 0] — consistent with the mass matrix, so each element carries the end moments
/// ±m_e a_⊥ L/12 of its distributed weight beside the forces, and point masses with offsets
/// give their moments s × (m a) at their nodes.
pub fn body_force_loads(m: &Mat<f64>, n_nodes: usize, acceleration: Vec3) -> NodalLoads {
    let n = 6 * n_nodes;
    let mut a = vec![0.0; n];
    for i in 0..n_nodes {
        for k in 0..3 {
            a[6 * i + k] = acceleration[k];
        }
    }
    let mut f = vec![0.0; n];
    for (j, &aj) in a.iter().enumerate() {
        if aj != 0.0 {
            for (i, fi) in f.iter_mut().enumerate() {
                *fi += m[(i, j)] * aj;
            }
        }
    }
    NodalLoads::from_vector(&f)
}
