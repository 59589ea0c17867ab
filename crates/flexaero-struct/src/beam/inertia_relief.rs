//! Inertia relief: the static elastic deformation of an unsupported structure under applied
//! loads, balanced by the rigid-body accelerations they cause.
//!
//! A free structure (K Φ = 0 for its six rigid-body modes Φ) under loads f accelerates as a
//! rigid body, ü_rigid = Φ a, with a the six accelerations about a reference point; the
//! elastic part of the motion is quasi-static:
//!
//! ```text
//!   Φᵀ M Φ a = Φᵀ f                  (the rigid-body equations: m a_O = F, J ω̇ = M)
//!   f_b = f − M Φ a                   (balanced loads: Φᵀ f_b = 0)
//!   K u = f_b,  Φᵀ M u = 0            (elastic shape in the mean axes)
//! ```
//!
//! K is singular on Φ, so K u = f_b is solved with any six degrees of freedom of a reference
//! node fixed (the solver's clamp, which carries no reaction since f_b is balanced), and the
//! solution is then shifted to the mean axes, u = u_s − Φ (Φᵀ M Φ)⁻¹ Φᵀ M u_s (the rigid motion
//! with no momentum relative to the body). The result does not depend on the reference node
//! (MSC Nastran's inertia relief with PARAM,INREL,−2 needs no SUPORT for the same reason;
//! MSC Nastran Linear Static Analysis User's Guide, "Inertia Relief"; R. R. Craig and
//! A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., 2006, §11.5).
//!
//! [`ReliefMethod::Iterative`] is the scheme of the airship study (Liu et al., ABAQUS): clamp
//! the reference node, take its reaction R (force R_F, moment M_R about the centre of mass),
//! add the accelerations a = R_F/m, ω̇ = Θ⁻¹ M_R, apply their inertia loads and repeat until the
//! reaction vanishes; the accelerations are summed over the iterations. With the consistent
//! mass matrix it reaches the direct solution (to the tolerance) in one or two iterations;
//! both are kept so that a case can be compared with the published procedure.
//!
//! Rigid joints keep the rigid-body modes (T Φ_i = Φ), so a joined structure is relieved as
//! one body.

use faer::Mat;
use flexaero_core::Vec3;
use nalgebra::{Matrix3, Matrix6, Vector6};

use super::lanczos::assemble_mass_sparse;
use super::mass::{MassModel, MassProperties, rigid_body_modes};
use super::{BeamElementKind, BeamModel, LinearBeamSolver, Support};
use crate::{NodalDisplacements, NodalLoads, StructError};

/// How the rigid-body accelerations are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReliefMethod {
    /// Φᵀ M Φ a = Φᵀ f in one solve (module docs).
    Direct,
    /// The reaction at the reference node turned into accelerations, repeated until the
    /// reaction falls below `tolerance` times the applied load's resultant, at most
    /// `max_iterations` times.
    Iterative {
        /// Relative reaction at which the iteration stops.
        tolerance: f64,
        /// Largest number of iterations.
        max_iterations: usize,
    },
}

/// The rigid-body accelerations of a relieved structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidAcceleration {
    /// Acceleration of the centre of mass \[m/s²\], global axes.
    pub linear: Vec3,
    /// Angular acceleration \[rad/s²\], global axes.
    pub angular: Vec3,
}

/// The relieved solution.
#[derive(Debug, Clone, PartialEq)]
pub struct ReliefSolution {
    /// Elastic displacements in the mean axes (Φᵀ M u = 0).
    pub displacements: NodalDisplacements,
    /// The rigid-body accelerations the loads cause.
    pub acceleration: RigidAcceleration,
    /// The balanced loads f − M Φ a (their resultant vanishes).
    pub balanced_loads: NodalLoads,
    /// Iterations of [`ReliefMethod::Iterative`] (1 for the direct method).
    pub iterations: usize,
    /// The relative reaction left at the reference node after each iteration.
    pub reaction_history: Vec<f64>,
}

/// The inertia-relief solver of a free structure: the stiffness factored with a reference
/// node clamped, the rigid-body modes about the centre of mass, M Φ and (Φᵀ M Φ)⁻¹.
#[derive(Debug, Clone)]
pub struct InertiaRelief {
    clamped: LinearBeamSolver,
    nodes: Vec<Vec3>,
    centre_of_mass: Vec3,
    /// M Φ, 6 n × 6, Φ about the centre of mass.
    m_phi: Mat<f64>,
    phi: Mat<f64>,
    /// Φᵀ M Φ about the centre of mass and its inverse.
    rigid_mass: Matrix6<f64>,
    rigid_mass_inverse: Matrix6<f64>,
    mass: MassProperties,
    method: ReliefMethod,
}

impl InertiaRelief {
    /// The relief solver of `model` (its support is ignored: the structure is free) with the
    /// extra masses `masses`, clamping `reference_node` for the elastic solve (`None`: the node
    /// nearest to the centre of mass; the result does not depend on it).
    ///
    /// Errors: any model error; [`StructError::OutOfRange`] for a reference node out of range,
    /// a structure without mass or a rigid-body mass matrix that is singular (a structure
    /// whose inertia vanishes about an axis).
    pub fn new<E: BeamElementKind>(
        model: &BeamModel<E>,
        masses: &MassModel,
        reference_node: Option<usize>,
        method: ReliefMethod,
    ) -> Result<Self, StructError> {
        model.validate()?;
        masses.validate(model.nodes.len(), model.elements.len())?;
        if let ReliefMethod::Iterative {
            tolerance,
            max_iterations,
        } = method
            && !(tolerance > 0.0 && tolerance < 1.0 && max_iterations >= 1)
        {
            return Err(StructError::OutOfRange {
                name: "inertia relief tolerance (iterations >= 1)",
                value: tolerance,
                range: "(0, 1)",
                element: None,
            });
        }
        let m = assemble_mass_sparse(model, masses);
        let phi_origin = rigid_body_modes(&model.nodes, Vec3::zeros());
        let mass =
            MassProperties::from_rigid_body_mass(&(phi_origin.transpose() * (&m * &phi_origin)));
        if mass.mass.is_nan() || mass.mass <= 0.0 {
            return Err(StructError::OutOfRange {
                name: "structure mass for inertia relief [kg]",
                value: mass.mass,
                range: "> 0",
                element: None,
            });
        }
        let centre = mass.centre_of_gravity;
        let reference = match reference_node {
            Some(n) if n >= model.nodes.len() => {
                return Err(StructError::NodeOutOfRange {
                    node: n,
                    n_nodes: model.nodes.len(),
                    element: None,
                });
            }
            Some(n) => n,
            None => (0..model.nodes.len())
                .min_by(|&a, &b| {
                    (model.nodes[a] - centre)
                        .norm()
                        .total_cmp(&(model.nodes[b] - centre).norm())
                })
                .unwrap_or(0),
        };
        let mut held = model.clone();
        held.support = Support::Clamped { node: reference };
        // A dependent node of a rigid joint cannot be clamped: clamp its independent node.
        let map = super::DofMap::new(&held.nodes, &held.joints)?;
        held.support = Support::Clamped {
            node: map.master_node(reference),
        };
        let clamped = LinearBeamSolver::new(&held)?;
        let phi = rigid_body_modes(&model.nodes, centre);
        let m_phi = &m * &phi;
        let rb = phi.transpose() * &m_phi;
        let rigid_mass = Matrix6::from_fn(|i, j| 0.5 * (rb[(i, j)] + rb[(j, i)]));
        let rigid_mass_inverse = rigid_mass.try_inverse().ok_or(StructError::OutOfRange {
            name: "determinant of the rigid-body mass matrix",
            value: rigid_mass.determinant(),
            range: "> 0 (inertia about every axis)",
            element: None,
        })?;
        Ok(Self {
            clamped,
            nodes: model.nodes.clone(),
            centre_of_mass: centre,
            m_phi,
            phi,
            rigid_mass,
            rigid_mass_inverse,
            mass,
            method,
        })
    }

    /// The mass properties of the structure.
    pub fn mass_properties(&self) -> &MassProperties {
        &self.mass
    }

    /// The number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The relieved elastic solution under `loads`.
    ///
    /// Errors: loads of another node count, or not finite.
    pub fn solve(&self, loads: &NodalLoads) -> Result<ReliefSolution, StructError> {
        let f = loads.to_vector();
        let resultant = self.generalised(&f);
        let scale = resultant.norm().max(f64::MIN_POSITIVE);
        let (accel, iterations, history) = match self.method {
            ReliefMethod::Direct => (self.rigid_mass_inverse * resultant, 1, Vec::new()),
            ReliefMethod::Iterative {
                tolerance,
                max_iterations,
            } => {
                let mut accel = Vector6::zeros();
                let mut history = Vec::new();
                let mut iterations = 0;
                while iterations < max_iterations {
                    iterations += 1;
                    let balanced = self.balanced(&f, &accel);
                    let u = self.clamped.solve(&NodalLoads::from_vector(&balanced))?;
                    let reaction = self
                        .clamped
                        .reactions(&NodalLoads::from_vector(&balanced), &u);
                    let (force, moment) = reaction.resultant(&self.nodes, &self.centre_of_mass);
                    // The clamp holds −(unbalanced load): the load left is −R.
                    let left = Vector6::new(
                        -force.x, -force.y, -force.z, -moment.x, -moment.y, -moment.z,
                    );
                    history.push(left.norm() / scale);
                    if left.norm() <= tolerance * scale {
                        break;
                    }
                    accel += self.iteration_step(&left);
                }
                (accel, iterations, history)
            }
        };
        let balanced = self.balanced(&f, &accel);
        let balanced_loads = NodalLoads::from_vector(&balanced);
        let u_s = self.clamped.solve(&balanced_loads)?.to_vector();
        // Mean axes: u = u_s − Φ (Φᵀ M Φ)⁻¹ (M Φ)ᵀ u_s.
        let momentum = self.m_phi_transpose_times(&u_s);
        let rigid = self.rigid_mass_inverse * momentum;
        let mut u = u_s;
        for (i, ui) in u.iter_mut().enumerate() {
            *ui -= (0..6).map(|k| self.phi[(i, k)] * rigid[k]).sum::<f64>();
        }
        Ok(ReliefSolution {
            displacements: NodalDisplacements::from_vector(&u),
            acceleration: RigidAcceleration {
                linear: Vec3::new(accel[0], accel[1], accel[2]),
                angular: Vec3::new(accel[3], accel[4], accel[5]),
            },
            balanced_loads,
            iterations,
            reaction_history: history,
        })
    }

    /// The residual Tᵀ (K u − f_b) of the balanced loads f_b = f − M Φ a(f) on the free DOFs
    /// of the elastic solve (the reference node clamped): zero when `u` is the relieved
    /// solution of `loads` (K Φ = 0, so the mean-axis shift does not change K u).
    pub fn reduced_residual(&self, u: &NodalDisplacements, loads: &NodalLoads) -> Vec<f64> {
        let f = loads.to_vector();
        let accel = self.rigid_mass_inverse * self.generalised(&f);
        let balanced = NodalLoads::from_vector(&self.balanced(&f, &accel));
        self.clamped.reduced_residual(u, &balanced)
    }

    /// Φᵀ f: the resultant force and moment about the centre of mass.
    fn generalised(&self, f: &[f64]) -> Vector6<f64> {
        Vector6::from_fn(|k, _| (0..f.len()).map(|i| self.phi[(i, k)] * f[i]).sum())
    }

    /// (M Φ)ᵀ u.
    fn m_phi_transpose_times(&self, u: &[f64]) -> Vector6<f64> {
        Vector6::from_fn(|k, _| (0..u.len()).map(|i| self.m_phi[(i, k)] * u[i]).sum())
    }

    /// f − M Φ a.
    fn balanced(&self, f: &[f64], accel: &Vector6<f64>) -> Vec<f64> {
        f.iter()
            .enumerate()
            .map(|(i, fi)| fi - (0..6).map(|k| self.m_phi[(i, k)] * accel[k]).sum::<f64>())
            .collect()
    }

    /// The airship study's update from the load left over (force F and moment M about the
    /// centre of mass): a = F/m, ω̇ = Θ⁻¹ M with Θ the inertia tensor about the centre of mass
    /// (the rigid-body mass matrix about the centre of mass is block diagonal).
    fn iteration_step(&self, left: &Vector6<f64>) -> Vector6<f64> {
        let m = self.rigid_mass[(0, 0)];
        let theta = Matrix3::from_fn(|i, j| self.rigid_mass[(3 + i, 3 + j)]);
        let omega = theta
            .try_inverse()
            .map(|t| t * Vec3::new(left[3], left[4], left[5]))
            .unwrap_or_else(Vec3::zeros);
        Vector6::new(
            left[0] / m,
            left[1] / m,
            left[2] / m,
            omega.x,
            omega.y,
            omega.z,
        )
    }
}

impl InertiaRelief {
    /// (M Φ)ᵀ u of a displacement field: the momentum of its motion relative to the body,
    /// zero in the mean axes.
    pub fn mean_axis_momentum(&self, u: &NodalDisplacements) -> [f64; 6] {
        let v = self.m_phi_transpose_times(&u.to_vector());
        [v[0], v[1], v[2], v[3], v[4], v[5]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::cantilever_tube;
    use crate::{IsotropicMaterial, TubeSection};

    fn free_beam(n: usize, l: f64) -> BeamModel {
        let mut model = cantilever_tube(
            n,
            Vec3::new(-0.5 * l, 0.0, 0.0),
            Vec3::x(),
            l,
            Vec3::z(),
            TubeSection {
                outer_radius: 0.05,
                wall_thickness: 0.005,
            },
            IsotropicMaterial::aluminium_7075(),
        );
        model.support = Support::Free;
        model
    }

    /// A free uniform beam with a transverse force P at its centre: a = P/m; each half is a
    /// cantilever from the centre under the uniform inertia load q = P/L, so the tips lag by
    /// q l⁴/(8EI), l = L/2, and the shape is w(s) − w(0) = −q s² (6l² − 4 l s + s²)/(24 EI).
    /// Cubic elements with consistent loads are exact at the nodes: 1e-10 relative.
    #[test]
    fn a_free_beam_under_a_central_force_takes_the_closed_form_shape() {
        let (n, l, p) = (20, 4.0, 1_000.0);
        let model = free_beam(n, l);
        let relief =
            InertiaRelief::new(&model, &MassModel::default(), None, ReliefMethod::Direct).unwrap();
        let mut loads = NodalLoads::zeros(n + 1);
        loads.force[n / 2].z = p;
        let s = relief.solve(&loads).unwrap();
        let m = model.mass();
        assert!((s.acceleration.linear.z - p / m).abs() < 1e-12 * p / m);
        assert!(s.acceleration.angular.norm() < 1e-12);
        let el = &model.elements[0];
        let ei = el.material.youngs_modulus * el.section.second_moment();
        let q = p / l;
        let half = 0.5 * l;
        let w0 = s.displacements.translation[n / 2].z;
        for (i, x) in model.nodes.iter().enumerate() {
            let r = x.x.abs();
            let exact = -q * r * r * (6.0 * half * half - 4.0 * half * r + r * r) / (24.0 * ei);
            let got = s.displacements.translation[i].z - w0;
            assert!(
                (got - exact).abs() < 1e-10 * (q * half.powi(4) / (8.0 * ei)),
                "node {i}: {got} vs {exact}"
            );
        }
        // Mean axes and balance.
        let momentum = relief.mean_axis_momentum(&s.displacements);
        assert!(momentum.iter().all(|v| v.abs() < 1e-12 * m), "{momentum:?}");
        let (force, moment) = s
            .balanced_loads
            .resultant(&model.nodes, &relief.mass_properties().centre_of_gravity);
        assert!(force.norm() < 1e-10 * p && moment.norm() < 1e-10 * p * l);
    }

    /// The relieved shape is the same whichever node is clamped for the elastic solve, and
    /// the iterative scheme gives the direct one's accelerations and shape.
    #[test]
    fn the_relieved_shape_does_not_depend_on_the_reference_node_or_the_method() {
        let (n, l) = (16, 3.0);
        let model = free_beam(n, l);
        let mut loads = NodalLoads::zeros(n + 1);
        loads.force[3] = Vec3::new(200.0, -150.0, 900.0);
        loads.force[n].y = 400.0;
        loads.moment[7] = Vec3::new(30.0, 80.0, -20.0);
        let solve = |node, method| {
            InertiaRelief::new(&model, &MassModel::default(), node, method)
                .unwrap()
                .solve(&loads)
                .unwrap()
        };
        let reference = solve(None, ReliefMethod::Direct);
        let scale = reference
            .displacements
            .translation
            .iter()
            .map(|t| t.norm())
            .fold(0.0, f64::max);
        for other in [
            solve(Some(0), ReliefMethod::Direct),
            solve(Some(n), ReliefMethod::Direct),
            solve(
                Some(5),
                ReliefMethod::Iterative {
                    tolerance: 1e-12,
                    max_iterations: 10,
                },
            ),
        ] {
            for (a, b) in reference
                .displacements
                .translation
                .iter()
                .zip(&other.displacements.translation)
            {
                assert!((a - b).norm() < 1e-9 * scale, "{a} vs {b}");
            }
            assert!(
                (reference.acceleration.linear - other.acceleration.linear).norm()
                    < 1e-10 * reference.acceleration.linear.norm()
            );
            assert!(
                (reference.acceleration.angular - other.acceleration.angular).norm()
                    < 1e-10 * reference.acceleration.angular.norm()
            );
        }
        let iterative = solve(
            Some(5),
            ReliefMethod::Iterative {
                tolerance: 1e-12,
                max_iterations: 10,
            },
        );
        // The first update gives the exact accelerations (the rigid-body mass is block diagonal
        // about the centre of mass); the second iteration finds no reaction left.
        assert_eq!(iterative.iterations, 2, "{:?}", iterative.reaction_history);
    }
}
