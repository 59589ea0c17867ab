//! The vehicle structure (`[[beam]]`, `[[joint]]`, `[support]`): beams that carry no lifting
//! surface (a fuselage, a tail boom), the joints that connect them and the surfaces'
//! structures into one structure, and its one support.
//!
//! A case with no `[[beam]]` and no `[[joint]]` keeps today's model: each surface's structure
//! stands alone with its own support. With them, every component (each structural surface
//! and each beam) is part of one joined model, held once by `[support]`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::check::{check, check_count, check_finite, closed, open_closed};
use super::structure::Material;
use crate::FlexaeroError;

/// A straight tube of the vehicle structure that carries no lifting surface (`[[beam]]`):
/// a fuselage, a tail boom, a strut.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamComponent {
    /// Component name, unique among the surfaces and beams (e.g. "fuselage").
    pub name: String,
    /// First end of the beam axis [m], global frame.
    pub start_m: [f64; 3],
    /// Second end of the beam axis [m], global frame.
    pub end_m: [f64; 3],
    /// Number of equal elements, [1, 2000].
    pub n_elements: usize,
    /// Tube outer radius [m], (0, 10].
    pub outer_radius_m: f64,
    /// Tube wall thickness [m], (0, outer_radius_m].
    pub wall_thickness_m: f64,
    /// The material (default aluminium 7075-T6).
    #[serde(default)]
    pub material: Material,
    /// Orientation vector of the elements' local x–z plane [-], global frame; default global z
    /// (global x for a beam within 1° of vertical). A tube is axisymmetric, so it only orders
    /// the stress output.
    #[serde(default)]
    pub orientation: Option<[f64; 3]>,
    /// Apply the beam's weight (times the flight load factor) as a structural load.
    #[serde(default = "yes")]
    pub include_weight: bool,
    /// Non-structural mass per unit length [kg/m] on every element, [0, 1e5] (systems, skins,
    /// fuel that carry no load).
    #[serde(default)]
    pub nonstructural_mass_kg_m: f64,
    /// Point masses on the beam (`[[beam.point_mass]]`).
    #[serde(default)]
    pub point_mass: Vec<BeamPointMass>,
}

fn yes() -> bool {
    true
}

/// A point mass attached to the beam node nearest to a point (`[[beam.point_mass]]`):
/// payload, an engine, a battery, ballast.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamPointMass {
    /// A name for messages and reports (e.g. "payload").
    #[serde(default)]
    pub name: String,
    /// The point [m], global frame, whose nearest beam node carries the mass.
    pub position_m: [f64; 3],
    /// Mass [kg], [0, 1e7].
    pub mass_kg: f64,
    /// Its centre of gravity relative to that node [m], global axes, each |component| ≤ 1e3.
    #[serde(default)]
    pub offset_m: [f64; 3],
    /// Its inertia tensor about its own centre of gravity [kg m²], global axes, as
    /// [I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]; symmetric positive semi-definite. Default 0.
    #[serde(default)]
    pub inertia_kg_m2: [f64; 6],
}

/// How a joint connects its two components.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum JointKindCase {
    /// The child's node moves rigidly with the parent's (u_c = u_p + θ_p × r, θ_c = θ_p;
    /// Nastran's RBE2): the child's degrees of freedom there are eliminated.
    #[default]
    Rigid,
    /// Six springs in the global axes between the child's node and the point of the parent's
    /// rigid body at it (a CBUSH).
    Elastic,
}

/// A joint between two components (`[[joint]]`), at the node of each nearest to `near_m`;
/// the two nodes may be apart (the offset between the beam axes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointCase {
    /// The component that carries the joint (a beam's or a structural surface's name), e.g.
    /// "fuselage".
    pub parent: String,
    /// The component joined to it, e.g. "wing"; with a rigid joint its node follows the
    /// parent's.
    pub child: String,
    /// The point [m], global frame, nearest to which each component's node is taken.
    pub near_m: [f64; 3],
    /// "rigid" (default) or "elastic".
    #[serde(default)]
    pub kind: JointKindCase,
    /// Springs along global x, y, z [N/m], each in [0, 1e15] (`kind = "elastic"` only).
    #[serde(default)]
    pub translational_stiffness_n_m: Option<[f64; 3]>,
    /// Springs about global x, y, z [N m/rad], each in [0, 1e15] (`kind = "elastic"` only).
    #[serde(default)]
    pub rotational_stiffness_n_m_rad: Option<[f64; 3]>,
}

/// How the joined vehicle structure is held.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SupportKindCase {
    /// All six degrees of freedom of one node fixed (e.g. the wing–fuselage joint of a
    /// static analysis).
    #[default]
    Clamped,
    /// Nothing fixed: free–free modes; a static analysis balances the loads by the
    /// rigid-body accelerations they cause (inertia relief).
    Free,
}

/// How a free structure's loads are balanced (`[support] inertia_relief`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ReliefCase {
    /// The rigid-body accelerations from Φᵀ M Φ a = Φᵀ f, the elastic shape in the mean
    /// axes (Nastran's inertia relief without SUPORT).
    #[default]
    Direct,
    /// The airship study's iteration: the reaction at a reference node turned into
    /// accelerations (a = R_F/m, ω̇ = Θ⁻¹ M_R) until it vanishes (relative 1e-12, at most 20
    /// iterations); the same result as "direct".
    Iterative,
}

/// The support of the joined vehicle structure (`[support]`), given once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SupportCase {
    /// "clamped" (default) or "free" (a static analysis balances the free structure's loads
    /// by inertia relief; the modes study leaves it free–free).
    #[serde(default)]
    pub kind: SupportKindCase,
    /// For kind = "free": "direct" (default) or "iterative" inertia relief.
    #[serde(default)]
    pub inertia_relief: ReliefCase,
    /// The component whose node is clamped (`kind = "clamped"`).
    #[serde(default)]
    pub component: Option<String>,
    /// The point [m] nearest to which that component's node is clamped.
    #[serde(default)]
    pub near_m: Option<[f64; 3]>,
}

/// Largest accepted spring stiffness of an elastic joint [N/m or N m/rad].
const MAX_SPRING: f64 = 1e15;

impl BeamComponent {
    pub(super) fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        if self.name.trim().is_empty() {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.name"),
                reason: "must not be empty".into(),
            });
        }
        for (key, p) in [("start_m", self.start_m), ("end_m", self.end_m)] {
            for (k, v) in p.iter().enumerate() {
                check_finite(&format!("{at}.{key}[{k}]"), *v)?;
            }
        }
        let length = (0..3)
            .map(|k| (self.end_m[k] - self.start_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if !(length > 1e-6) {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{at}.end_m"),
                value: length,
                range: "a beam length |end_m − start_m| > 1e-6 m".into(),
            });
        }
        check_count(&format!("{at}.n_elements"), self.n_elements, 1, 2000)?;
        check(
            &format!("{at}.outer_radius_m"),
            self.outer_radius_m,
            open_closed(0.0, 10.0),
            "(0, 10] m",
        )?;
        check(
            &format!("{at}.wall_thickness_m"),
            self.wall_thickness_m,
            open_closed(0.0, self.outer_radius_m),
            &format!("(0, outer_radius_m = {}] m", self.outer_radius_m),
        )?;
        self.material.validate(&format!("{at}.material"))?;
        if let Some(o) = self.orientation {
            for (k, v) in o.iter().enumerate() {
                check_finite(&format!("{at}.orientation[{k}]"), *v)?;
            }
        }
        check(
            &format!("{at}.nonstructural_mass_kg_m"),
            self.nonstructural_mass_kg_m,
            closed(0.0, 1e5),
            "[0, 1e5] kg/m",
        )?;
        for (i, p) in self.point_mass.iter().enumerate() {
            let at = format!("{at}.point_mass[{i}]");
            for (k, v) in p.position_m.iter().chain(&p.offset_m).enumerate() {
                let key = if k < 3 { "position_m" } else { "offset_m" };
                check_finite(&format!("{at}.{key}[{}]", k % 3), *v)?;
            }
            check(
                &format!("{at}.mass_kg"),
                p.mass_kg,
                closed(0.0, 1e7),
                "[0, 1e7] kg",
            )?;
            for (k, v) in p.inertia_kg_m2.iter().enumerate() {
                check_finite(&format!("{at}.inertia_kg_m2[{k}]"), *v)?;
            }
        }
        Ok(())
    }
}

impl BeamPointMass {
    /// The inertia tensor about its centre of gravity [kg m²].
    pub fn inertia_tensor(&self) -> nalgebra::Matrix3<f64> {
        let [xx, yy, zz, xy, xz, yz] = self.inertia_kg_m2;
        nalgebra::Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }
}

impl JointCase {
    pub(super) fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        for (k, v) in self.near_m.iter().enumerate() {
            check_finite(&format!("{at}.near_m[{k}]"), *v)?;
        }
        if self.parent == self.child {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.child"),
                reason: format!(
                    "'{}' is also the parent: a joint joins two components",
                    self.child
                ),
            });
        }
        let springs = [
            (
                "translational_stiffness_n_m",
                self.translational_stiffness_n_m,
            ),
            (
                "rotational_stiffness_n_m_rad",
                self.rotational_stiffness_n_m_rad,
            ),
        ];
        match self.kind {
            JointKindCase::Rigid => {
                if let Some((key, _)) = springs.iter().find(|(_, s)| s.is_some()) {
                    return Err(FlexaeroError::Invalid {
                        key: format!("{at}.{key}"),
                        reason: "applies to kind = \"elastic\"; a rigid joint has no springs"
                            .into(),
                    });
                }
            }
            JointKindCase::Elastic => {
                for (key, s) in springs {
                    let Some(values) = s else {
                        return Err(FlexaeroError::Invalid {
                            key: format!("{at}.{key}"),
                            reason: "is required for kind = \"elastic\" (three springs, [0, \
                                     1e15])"
                                .into(),
                        });
                    };
                    for (k, v) in values.iter().enumerate() {
                        check(
                            &format!("{at}.{key}[{k}]"),
                            *v,
                            closed(0.0, MAX_SPRING),
                            "[0, 1e15]",
                        )?;
                    }
                }
            }
        }
        Ok(())
    }
}

impl SupportCase {
    pub(super) fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        match self.kind {
            SupportKindCase::Clamped => {
                if self.component.is_none() {
                    return Err(FlexaeroError::Invalid {
                        key: format!("{at}.component"),
                        reason: "is required for kind = \"clamped\" (the component whose node \
                                 is clamped)"
                            .into(),
                    });
                }
                let Some(p) = self.near_m else {
                    return Err(FlexaeroError::Invalid {
                        key: format!("{at}.near_m"),
                        reason: "is required for kind = \"clamped\" (the point nearest to \
                                 which the node is clamped)"
                            .into(),
                    });
                };
                for (k, v) in p.iter().enumerate() {
                    check_finite(&format!("{at}.near_m[{k}]"), *v)?;
                }
                if self.inertia_relief != ReliefCase::Direct {
                    return Err(FlexaeroError::Invalid {
                        key: format!("{at}.inertia_relief"),
                        reason: "applies to kind = \"free\"; a clamped structure's support \
                                 carries the unbalanced load"
                            .into(),
                    });
                }
            }
            SupportKindCase::Free => {
                if let Some(key) = [
                    self.component.is_some().then_some("component"),
                    self.near_m.is_some().then_some("near_m"),
                ]
                .into_iter()
                .flatten()
                .next()
                {
                    return Err(FlexaeroError::Invalid {
                        key: format!("{at}.{key}"),
                        reason: "applies to kind = \"clamped\"; a free structure has no \
                                 support node"
                            .into(),
                    });
                }
            }
        }
        Ok(())
    }
}
