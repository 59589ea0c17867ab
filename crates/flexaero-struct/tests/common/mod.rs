//! Helpers shared by the integration tests.
#![allow(dead_code)]

use flexaero_core::Vec3;
use flexaero_struct::beam::{CoupledSectionStiffness, ElementSection, SectionBeamElement};
use flexaero_struct::{BeamModel, IsotropicMaterial, Support, TubeSection};

pub fn tube() -> TubeSection {
    TubeSection {
        outer_radius: 0.05,
        wall_thickness: 0.004,
    }
}

pub fn aluminium() -> IsotropicMaterial {
    IsotropicMaterial::aluminium_7075()
}

/// |a − b| / |b| (or |a − b| when b = 0).
pub fn rel(a: &Vec3, b: &Vec3) -> f64 {
    let d = (a - b).norm();
    if b.norm() > 0.0 { d / b.norm() } else { d }
}

/// A unit vector perpendicular to `v`.
pub fn perpendicular(v: &Vec3) -> Vec3 {
    let trial = if v.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    v.cross(&trial).normalize()
}

/// A uniform cantilever of `n` coupled-section elements of total `length` [m] along global +y,
/// clamped at node 0 (local z = global z up, local y = −global x toward the leading edge).
pub fn coupled_cantilever(
    length: f64,
    n: usize,
    stiffness: CoupledSectionStiffness,
    mass_per_length: f64,
) -> BeamModel<SectionBeamElement> {
    let nodes = (0..=n)
        .map(|i| Vec3::new(0.0, length * i as f64 / n as f64, 0.0))
        .collect();
    let elements = (0..n)
        .map(|i| SectionBeamElement {
            nodes: [i, i + 1],
            section: ElementSection::Coupled {
                stiffness,
                mass_per_length,
                mass_moment_per_length: 0.0,
            },
            orientation: Vec3::z(),
        })
        .collect();
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
        joints: Vec::new(),
    }
}
