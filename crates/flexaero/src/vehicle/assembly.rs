//! The joined vehicle structure from the case (`[[beam]]`, `[[joint]]`, `[support]`): the
//! structural surfaces' beams and the beams without a surface (a fuselage) as node ranges of
//! one [`BeamModel`], connected by rigid or elastic joints
//! ([`flexaero_struct::beam::joints`]) between the nodes nearest to each joint's point, held
//! once; the masses of every component on it.
//!
//! Components, in this order: the structural surfaces (case order, as
//! [`super::Vehicle::structures`]), then the beams (case order). Each keeps its own nodes and
//! elements, renumbered by the node and element offsets of the components before it, so a
//! surface's beam is exactly a slice of the joined model (what
//! [`flexaero_couple::JoinedStructure`] requires).

use flexaero_core::Vec3;
use flexaero_couple::JoinedStructure;
use flexaero_struct::{
    BeamElement, BeamModel, IsotropicMaterial, Joint, JointKind, MassModel, NodalLoads, PointMass,
    SectionBeamElement, Support, TubeSection,
};
use serde::Serialize;

use super::structure::SurfaceStructure;
use crate::FlexaeroError;
use crate::case::{BeamComponent, Case, JointKindCase, ReliefCase, SupportKindCase};
use flexaero_struct::beam::ReliefMethod;

/// Relative reaction at which the iterative inertia relief stops (the iteration reaches the
/// direct solution to round-off in two iterations with the consistent mass).
pub const RELIEF_TOLERANCE: f64 = 1e-12;
/// Largest number of iterations of the iterative inertia relief.
pub const RELIEF_ITERATIONS: usize = 20;

/// What a component of the joined structure is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ComponentKind {
    /// The structure of a lifting surface (`surface` in the case).
    Surface,
    /// A `[[beam]]` without a surface.
    Beam,
}

/// Where a component sits in the joined model.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Component {
    /// Its name (the surface's or the beam's).
    pub name: String,
    /// Surface structure or beam.
    pub kind: ComponentKind,
    /// Its first node in the joined model.
    pub first_node: usize,
    /// Its number of nodes.
    pub n_nodes: usize,
    /// Its first element in the joined model.
    pub first_element: usize,
    /// Its number of elements.
    pub n_elements: usize,
}

impl Component {
    /// Its node indices in the joined model.
    pub fn nodes(&self) -> std::ops::Range<usize> {
        self.first_node..self.first_node + self.n_nodes
    }
}

/// The joined structure of a vehicle and where each component sits in it.
#[derive(Debug, Clone)]
pub struct VehicleStructure {
    /// The joined model, its masses and weight, for the coupled solver.
    pub joined: JoinedStructure<SectionBeamElement>,
    /// The components, surfaces first.
    pub components: Vec<Component>,
}

/// A `[[beam]]` as a tube beam of `n_elements` equal elements from `start_m` to `end_m`.
pub fn build_beam_component(b: &BeamComponent) -> BeamModel<SectionBeamElement> {
    let (start, end) = (Vec3::from(b.start_m), Vec3::from(b.end_m));
    let n = b.n_elements;
    let axis = (end - start).normalize();
    let orientation = match b.orientation {
        Some(o) => Vec3::from(o),
        // Global z, or global x for a beam within 1° of vertical.
        None if axis.z.abs() > 1f64.to_radians().cos() => Vec3::x(),
        None => Vec3::z(),
    };
    let m = &b.material;
    let material = IsotropicMaterial {
        youngs_modulus: m.youngs_modulus_pa,
        shear_modulus: m.shear_modulus_pa,
        density: m.density_kg_m3,
        yield_stress: m.yield_stress_pa,
        safety_factor: m.safety_factor,
    };
    let section = TubeSection {
        outer_radius: b.outer_radius_m,
        wall_thickness: b.wall_thickness_m,
    };
    BeamModel {
        nodes: (0..=n)
            .map(|i| start + (end - start) * (i as f64 / n as f64))
            .collect(),
        elements: (0..n)
            .map(|i| {
                SectionBeamElement::from(BeamElement {
                    nodes: [i, i + 1],
                    section,
                    material,
                    orientation,
                })
            })
            .collect(),
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

/// The node of `nodes` (within `range`) nearest to `point`.
fn nearest(nodes: &[Vec3], range: std::ops::Range<usize>, point: Vec3) -> usize {
    range
        .min_by(|&a, &b| {
            (nodes[a] - point)
                .norm()
                .total_cmp(&(nodes[b] - point).norm())
        })
        .expect("a component has nodes")
}

/// The joined structure of `case` (which [`Case::is_joined`]) from the structural surfaces'
/// structures `structures` (case order). Errors name the key: a beam that does not pass the
/// beam model's checks, a joint whose two nodes are one, a component that no joint connects
/// (the disconnected component named), weights included for some components and not others.
pub fn build_vehicle_structure(
    case: &Case,
    structures: &[SurfaceStructure],
) -> Result<VehicleStructure, FlexaeroError> {
    let mut model = BeamModel::<SectionBeamElement> {
        nodes: Vec::new(),
        elements: Vec::new(),
        support: Support::Free,
        joints: Vec::new(),
    };
    let mut masses = MassModel::default();
    let mut nonstructural = Vec::new();
    let mut components = Vec::new();
    let mut weights = Vec::new();
    let mut add = |name: &str,
                   kind: ComponentKind,
                   beam: &BeamModel<SectionBeamElement>,
                   component_masses: &MassModel,
                   model: &mut BeamModel<SectionBeamElement>| {
        let (first_node, first_element) = (model.nodes.len(), model.elements.len());
        model.nodes.extend(beam.nodes.iter().copied());
        model.elements.extend(beam.elements.iter().map(|e| {
            let mut e = *e;
            e.nodes = [e.nodes[0] + first_node, e.nodes[1] + first_node];
            e
        }));
        masses
            .point_masses
            .extend(component_masses.point_masses.iter().map(|p| PointMass {
                node: p.node + first_node,
                ..*p
            }));
        nonstructural.extend((0..beam.elements.len()).map(|e| {
            component_masses
                .nonstructural_per_length
                .get(e)
                .copied()
                .unwrap_or(0.0)
        }));
        components.push(Component {
            name: name.to_string(),
            kind,
            first_node,
            n_nodes: beam.nodes.len(),
            first_element,
            n_elements: beam.elements.len(),
        });
    };
    for st in structures {
        let s = &case.surface[st.surface];
        add(
            &s.name,
            ComponentKind::Surface,
            &st.beam,
            &st.masses,
            &mut model,
        );
        let include = s.structure.as_ref().is_some_and(|x| x.include_weight);
        weights.push((
            format!("surface[{}].structure.include_weight", st.surface),
            include,
        ));
    }
    for (k, b) in case.beam.iter().enumerate() {
        let beam = build_beam_component(b);
        let mut beam_masses = MassModel {
            point_masses: Vec::with_capacity(b.point_mass.len()),
            nonstructural_per_length: vec![b.nonstructural_mass_kg_m; beam.elements.len()],
        };
        for p in &b.point_mass {
            let node = nearest(&beam.nodes, 0..beam.nodes.len(), Vec3::from(p.position_m));
            beam_masses.point_masses.push(PointMass {
                node,
                mass: p.mass_kg,
                offset: Vec3::from(p.offset_m),
                inertia: p.inertia_tensor(),
            });
        }
        beam_masses
            .validate(beam.nodes.len(), beam.elements.len())
            .map_err(|source| FlexaeroError::Structure {
                surface: b.name.clone(),
                source,
            })?;
        add(
            &b.name,
            ComponentKind::Beam,
            &beam,
            &beam_masses,
            &mut model,
        );
        weights.push((format!("beam[{k}].include_weight"), b.include_weight));
    }
    masses.nonstructural_per_length = if nonstructural.iter().any(|v| *v != 0.0) {
        nonstructural
    } else {
        Vec::new()
    };
    let component = |name: &str| {
        components
            .iter()
            .find(|c| c.name == name)
            .expect("validated: every joint and support names a component")
    };
    for (k, j) in case.joint.iter().enumerate() {
        let point = Vec3::from(j.near_m);
        let parent = nearest(&model.nodes, component(&j.parent).nodes(), point);
        let child = nearest(&model.nodes, component(&j.child).nodes(), point);
        let kind = match j.kind {
            JointKindCase::Rigid => JointKind::Rigid,
            JointKindCase::Elastic => JointKind::Elastic {
                translational: Vec3::from(j.translational_stiffness_n_m.unwrap_or_default()),
                rotational: Vec3::from(j.rotational_stiffness_n_m_rad.unwrap_or_default()),
            },
        };
        if let JointKind::Elastic {
            translational,
            rotational,
        } = kind
            && translational
                .iter()
                .chain(rotational.iter())
                .all(|v| *v == 0.0)
        {
            return Err(FlexaeroError::Invalid {
                key: format!("joint[{k}]"),
                reason: "every spring is zero: the components would not be joined".into(),
            });
        }
        model.joints.push(Joint {
            nodes: [parent, child],
            kind,
        });
    }
    let support = case
        .support
        .as_ref()
        .expect("validated: a joined structure has [support]");
    model.support = match support.kind {
        SupportKindCase::Free => Support::Free,
        SupportKindCase::Clamped => {
            let name = support.component.as_deref().expect("validated");
            let point = Vec3::from(support.near_m.expect("validated"));
            Support::Clamped {
                node: nearest(&model.nodes, component(name).nodes(), point),
            }
        }
    };
    if let Some((key, _)) = weights.iter().find(|(_, w)| *w != weights[0].1) {
        return Err(FlexaeroError::Invalid {
            key: key.clone(),
            reason: format!(
                "differs from {}: the joined structure's weight is applied to every component \
                 or to none",
                weights[0].0
            ),
        });
    }
    model
        .validate()
        .map_err(|source| structure_error(&source, &components, &model))?;
    masses
        .validate(model.nodes.len(), model.elements.len())
        .map_err(|source| FlexaeroError::Structure {
            surface: "vehicle structure".into(),
            source,
        })?;
    let n_nodes = model.nodes.len();
    let surface_nodes = components
        .iter()
        .filter(|c| c.kind == ComponentKind::Surface)
        .map(|c| c.first_node)
        .collect();
    Ok(VehicleStructure {
        joined: JoinedStructure {
            model,
            surface_nodes,
            weight: weights.first().is_some_and(|(_, w)| *w),
            masses,
            applied_loads: NodalLoads::zeros(n_nodes),
            inertia_relief: match support.inertia_relief {
                ReliefCase::Direct => ReliefMethod::Direct,
                ReliefCase::Iterative => ReliefMethod::Iterative {
                    tolerance: RELIEF_TOLERANCE,
                    max_iterations: RELIEF_ITERATIONS,
                },
            },
        },
        components,
    })
}

/// A structural error of the joined model, with a disconnected node named by its component.
fn structure_error(
    source: &flexaero_struct::StructError,
    components: &[Component],
    model: &BeamModel<SectionBeamElement>,
) -> FlexaeroError {
    let owner = |node: usize| {
        components
            .iter()
            .find(|c| c.nodes().contains(&node))
            .map_or("?", |c| c.name.as_str())
    };
    match source {
        flexaero_struct::StructError::Disconnected { node, support_node } => {
            FlexaeroError::Invalid {
                key: "joint".into(),
                reason: format!(
                    "component '{}' is not joined to component '{}' (held by [support]): add a \
                     [[joint]] between them",
                    owner(*node),
                    owner(*support_node)
                ),
            }
        }
        flexaero_struct::StructError::Joint { joint, reason } => {
            let [a, b] = model.joints[*joint].nodes;
            FlexaeroError::Invalid {
                key: format!("joint[{joint}]"),
                reason: format!(
                    "(node {a} of '{}', node {b} of '{}') {reason}",
                    owner(a),
                    owner(b)
                ),
            }
        }
        other => FlexaeroError::Structure {
            surface: "vehicle structure".into(),
            source: other.clone(),
        },
    }
}
