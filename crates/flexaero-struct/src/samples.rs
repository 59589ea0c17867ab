//! Canonical structural models shared by tests, examples and benchmarks.

use crate::{BeamElement, BeamModel, IsotropicMaterial, Support, TubeSection};
use flexaero_core::Vec3;

/// A straight uniform cantilever tube of `n_elements` equal elements from `root` along the
/// unit direction of `axis` over `length` \[m\], clamped at node 0 (the root); nodes are numbered
/// from root to tip. `orientation` is the elements' local x–z plane vector.
///
/// The classic check case of beam theory: under a tip force P the tip deflects P L³/(3EI)
/// and rotates P L²/(2EI) (S. P. Timoshenko and J. M. Gere, *Mechanics of Materials*, 1972).
pub fn cantilever_tube(
    n_elements: usize,
    root: Vec3,
    axis: Vec3,
    length: f64,
    orientation: Vec3,
    section: TubeSection,
    material: IsotropicMaterial,
) -> BeamModel {
    let dir = axis.normalize();
    let nodes = (0..=n_elements)
        .map(|i| root + dir * (length * i as f64 / n_elements as f64))
        .collect();
    let elements = (0..n_elements)
        .map(|i| BeamElement {
            nodes: [i, i + 1],
            section,
            material,
            orientation,
        })
        .collect();
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

/// A ladder frame: two aluminium tube spars along y, 1 m apart in x, in `bays` bays of 0.5 m,
/// joined by a rung at every station, with a strut up (1.5 m) from the middle of the first
/// spar; clamped at the root of the first spar. 3 `bays` + 1 elements, 2 `bays` + 3 nodes,
/// closed loops: the branched, statically indeterminate frame of the sparse-solver tests and
/// benchmarks (spar radii 40 and 30 mm, rungs and strut 20 mm, walls a tenth of the radius).
pub fn ladder_frame(bays: usize) -> BeamModel {
    let material = IsotropicMaterial::aluminium_7075();
    let tube = |outer_radius: f64| TubeSection {
        outer_radius,
        wall_thickness: 0.1 * outer_radius,
    };
    let mut nodes = Vec::new();
    for i in 0..=bays {
        let y = 0.5 * i as f64;
        nodes.push(Vec3::new(0.0, y, 0.0));
        nodes.push(Vec3::new(1.0, y, 0.0));
    }
    nodes.push(Vec3::new(0.0, 0.25 * bays as f64, 1.5));
    let element = |a: usize, b: usize, orientation: Vec3, r: f64| BeamElement {
        nodes: [a, b],
        section: tube(r),
        material,
        orientation,
    };
    let mut elements = Vec::new();
    for i in 0..bays {
        elements.push(element(2 * i, 2 * i + 2, Vec3::z(), 0.04));
        elements.push(element(2 * i + 1, 2 * i + 3, Vec3::z(), 0.03));
    }
    for i in 0..=bays {
        elements.push(element(2 * i, 2 * i + 1, Vec3::z(), 0.02));
    }
    elements.push(element(2 * (bays / 2), nodes.len() - 1, Vec3::x(), 0.02));
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}

/// A small airframe of aluminium tubes (r = 50 mm, t = 4 mm) in no special orientation: a
/// wing along y from −4 to 4 m with 5 % dihedral (9 nodes), a fuselage along x through its
/// middle node (node 4), a fin up from the tail and a strut from the nose to the left wing
/// (a closed loop); each of the 13 members cut into `per_member` elements. Clamped at the
/// wing's middle node 4 (set `support` to [`Support::Free`] for a free–free structure).
pub fn airframe(per_member: usize) -> BeamModel {
    let section = TubeSection {
        outer_radius: 0.05,
        wall_thickness: 0.004,
    };
    let material = IsotropicMaterial::aluminium_7075();
    let mut nodes: Vec<Vec3> = (0..9)
        .map(|i| {
            let y = -4.0 + i as f64;
            Vec3::new(0.0, y, 0.05 * y.abs())
        })
        .collect();
    nodes.extend([
        Vec3::new(-1.5, 0.0, -0.1),
        Vec3::new(1.5, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.05),
        Vec3::new(3.2, 0.0, 1.0),
    ]);
    let mut members: Vec<[usize; 2]> = (0..8).map(|i| [i, i + 1]).collect();
    members.extend([[9, 4], [4, 10], [10, 11], [11, 12], [9, 2]]);
    let mut elements = Vec::new();
    for [a, b] in members {
        let mut previous = a;
        for k in 1..=per_member.max(1) {
            let next = if k == per_member.max(1) {
                b
            } else {
                let t = k as f64 / per_member as f64;
                nodes.push(nodes[a] + t * (nodes[b] - nodes[a]));
                nodes.len() - 1
            };
            elements.push(BeamElement {
                nodes: [previous, next],
                section,
                material,
                orientation: Vec3::new(0.3, 0.2, 1.0),
            });
            previous = next;
        }
    }
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 4 },
        joints: Vec::new(),
    }
}

/// A wing–fuselage–tail airframe of separate component beams joined by joints with offsets,
/// the structure of a vehicle model: a fuselage tube (r = 150 mm) along x from 0 to 10 m; a
/// wing spar (r = 80 mm) along y from −5 to 5 m at x = 4.2, z = 0.4, its centre node joined
/// rigidly to the fuselage node at x = 4 (offset (0.2, 0, 0.4) m); a horizontal-tail spar
/// (r = 40 mm) from y = −1.5 to 1.5 m at x = 9.8, z = 0.2, its centre joined elastically to
/// the fuselage's last node (springs 10⁸ N/m, 10⁷ N m/rad); a fin spar (r = 50 mm) from
/// (9.6, 0, 0.3) up to (10.2, 0, 2.3), its root joined rigidly to the fuselage's last node.
/// Aluminium tubes, walls of a tenth of the radius (4 mm for the fuselage); every member cut
/// into `per_member` elements; clamped at the fuselage node under the wing.
pub fn joined_airframe(per_member: usize) -> BeamModel {
    use crate::{Joint, JointKind};
    let material = IsotropicMaterial::aluminium_7075();
    let tube = |outer_radius: f64, wall_thickness: f64| TubeSection {
        outer_radius,
        wall_thickness,
    };
    let mut nodes = Vec::new();
    let mut elements = Vec::new();
    let per = per_member.max(1);
    // One straight component from `a` to `b` in `members` members: its node indices.
    let mut component = |a: Vec3, b: Vec3, members: usize, section: TubeSection| {
        let n = members * per;
        let first = nodes.len();
        nodes.extend((0..=n).map(|i| a + (b - a) * (i as f64 / n as f64)));
        elements.extend((0..n).map(|i| BeamElement {
            nodes: [first + i, first + i + 1],
            section,
            material,
            orientation: Vec3::new(0.3, 0.2, 1.0),
        }));
        (first, first + n)
    };
    let fuselage = component(
        Vec3::zeros(),
        Vec3::new(10.0, 0.0, 0.0),
        5,
        tube(0.15, 0.004),
    );
    let wing = component(
        Vec3::new(4.2, -5.0, 0.4),
        Vec3::new(4.2, 5.0, 0.4),
        10,
        tube(0.08, 0.008),
    );
    let tail = component(
        Vec3::new(9.8, -1.5, 0.2),
        Vec3::new(9.8, 1.5, 0.2),
        4,
        tube(0.04, 0.004),
    );
    let fin = component(
        Vec3::new(9.6, 0.0, 0.3),
        Vec3::new(10.2, 0.0, 2.3),
        3,
        tube(0.05, 0.005),
    );
    let centre = |(first, last): (usize, usize)| (first + last) / 2;
    let under_wing = fuselage.0 + 2 * per;
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: under_wing },
        joints: vec![
            Joint::rigid(under_wing, centre(wing)),
            Joint {
                nodes: [fuselage.1, centre(tail)],
                kind: JointKind::Elastic {
                    translational: Vec3::new(1e8, 1e8, 1e8),
                    rotational: Vec3::new(1e7, 1e7, 1e7),
                },
            },
            Joint::rigid(fuselage.1, fin.0),
        ],
    }
}
