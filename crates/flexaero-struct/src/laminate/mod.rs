//! Laminates: ply materials, classical lamination theory, lamination parameters, their
//! feasible region and stacking-sequence recovery.
//!
//! - [`PlyMaterial`] → [`PlyMaterial::reduced_stiffness`] Q and [`MaterialInvariants`]
//!   U1–U5 → Γ0–Γ4 ([`MaterialInvariants::gamma`]);
//! - [`Laminate`] (plies bottom to top) → [`Laminate::abd`] ([`Abd`]: A, B, D by CLT);
//! - stacking angles → [`LaminationParameters`] → [`a_from_lamination_parameters`] (and B, D);
//! - [`in_plane_constraints`] with [`in_plane_constraints_jacobian`]: the feasible region;
//! - membrane strain → [`ply_strains`] → [`ply_stresses`] → [`tsai_wu_failure_index`],
//!   [`laminate_failure_index`] (first ply) and [`omni_failure_index`] (every angle);
//! - [`StackingTarget`] → [`closest_stacking_discrete`] / [`closest_stacking_continuous`];
//! - [`refine_stacking`]: a local search on the angle grid scored by the caller (in degrees).
//!
//! Angles in radians; the fibre angle θ is measured from the laminate x axis toward y.

pub mod clt;
pub mod failure;
pub mod feasibility;
pub mod lamination_parameters;
pub mod ply;
pub mod stacking;
pub mod stacking_search;

pub use clt::{Abd, Laminate, Ply, rotated_reduced_stiffness};
pub use failure::{
    PlyFailure, laminate_failure_index, max_stress_failure_index, omni_failure_index, ply_strains,
    ply_stresses, tsai_wu_failure_index, tsai_wu_strength_ratio,
};
pub use feasibility::{
    N_IN_PLANE_CONSTRAINTS, in_plane_constraints, in_plane_constraints_jacobian,
    is_in_plane_feasible,
};
pub use lamination_parameters::{
    LaminationParameters, a_from_lamination_parameters, b_from_lamination_parameters,
    d_from_lamination_parameters,
};
pub use ply::{MaterialInvariants, PlyMaterial};
pub use stacking::{
    StackingFit, StackingTarget, closest_stacking_continuous, closest_stacking_discrete,
    stacking_misfit,
};
pub use stacking_search::{LaminateScore, Refinement, neighbours, refine_stacking, stacking_key};

#[cfg(test)]
mod tests;
