//! Lifting surfaces from the case: the airfoil, the planform definition and the built
//! geometry (sections and the camber mesh the vortex lattice and the transfers read).

use std::path::Path;

use flexaero_core::Vec3;
use flexaero_geom::{Airfoil, ChordLaw, LiftingSurface, Spacing, SurfaceDefinition};

use crate::FlexaeroError;
use crate::case::{AirfoilSpec, SpacingKind, Surface};

/// The airfoil a surface names.
pub fn load_airfoil(
    spec: &AirfoilSpec,
    base_dir: &Path,
    surface: &str,
) -> Result<Airfoil, FlexaeroError> {
    let geometry = |source| FlexaeroError::Geometry {
        surface: surface.to_string(),
        source,
    };
    match spec {
        AirfoilSpec::Naca4(code) => Airfoil::naca4(code).map_err(geometry),
        AirfoilSpec::File(path) => Airfoil::from_selig_file(&base_dir.join(path)).map_err(geometry),
        AirfoilSpec::Builtin(name) => {
            let text = crate::airfoils::builtin(name).ok_or_else(|| FlexaeroError::Invalid {
                key: "airfoil.builtin".into(),
                reason: format!("'{name}' is not shipped"),
            })?;
            Airfoil::from_selig_str(name, text).map_err(geometry)
        }
    }
}

fn spacing(s: SpacingKind) -> Spacing {
    match s {
        SpacingKind::Uniform => Spacing::Uniform,
        SpacingKind::Cosine => Spacing::Cosine,
    }
}

/// How a surface's built geometry departs from its planform definition: a thickness-to-chord
/// override and the upside-down mounting of a race-car wing. Kept with the vehicle, so a
/// design change rebuilds the geometry from the definition alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceMounting {
    /// t/c of every section instead of the airfoil's maximum thickness.
    pub thickness_to_chord: Option<f64>,
    /// Mirrored about the horizontal plane z = `origin_z` ([`mirror_vertically`]).
    pub inverted: bool,
    /// Height of the mirror plane [m] (the root leading edge's z).
    pub origin_z: f64,
}

/// The planform definition and mounting of a case surface; its airfoil is read here, once.
pub fn surface_definition(
    s: &Surface,
    base_dir: &Path,
) -> Result<(SurfaceDefinition, SurfaceMounting), FlexaeroError> {
    let airfoil = load_airfoil(&s.airfoil, base_dir, &s.name)?;
    let definition = SurfaceDefinition {
        name: s.name.clone(),
        span: s.span_m,
        root_chord: s.root_chord_m,
        taper: s.taper,
        sweep: s.sweep_deg.to_radians(),
        dihedral: s.dihedral_deg.to_radians(),
        twist_control: s.twist_deg.iter().map(|t| t.to_radians()).collect(),
        chord_control: s.chord_scale.clone(),
        n_span_nodes: s.n_span_nodes,
        n_chord_nodes: s.n_chord_nodes,
        span_spacing: spacing(s.span_spacing),
        chord_spacing: spacing(s.chord_spacing),
        symmetric: s.symmetric,
        origin: Vec3::from(s.origin_m),
        twist_axis: 0.25,
        chord_law: ChordLaw::Linear,
        airfoil,
    };
    let mounting = SurfaceMounting {
        thickness_to_chord: s.thickness_to_chord,
        inverted: s.inverted,
        origin_z: s.origin_m[2],
    };
    Ok((definition, mounting))
}

/// The geometry of `definition` as mounted.
pub fn build_geometry(
    definition: SurfaceDefinition,
    mounting: &SurfaceMounting,
) -> Result<LiftingSurface, FlexaeroError> {
    let name = definition.name.clone();
    let mut surface = definition
        .build()
        .map_err(|source| FlexaeroError::Geometry {
            surface: name,
            source,
        })?;
    if let Some(tc) = mounting.thickness_to_chord {
        for section in &mut surface.sections {
            section.thickness_to_chord = tc;
        }
    }
    if mounting.inverted {
        mirror_vertically(&mut surface, mounting.origin_z);
    }
    Ok(surface)
}

/// The geometry of a case surface.
pub fn build_surface(s: &Surface, base_dir: &Path) -> Result<LiftingSurface, FlexaeroError> {
    let (definition, mounting) = surface_definition(s, base_dir)?;
    build_geometry(definition, &mounting)
}

/// Mirrors a built surface about the horizontal plane z = z0 (an inverted wing): every mesh
/// vertex and section leading edge z ↦ 2 z0 − z, every section twist θ ↦ −θ (the chord line
/// (cos θ, 0, −sin θ) mirrors to (cos θ, 0, sin θ)). The mesh keeps its node order, so the
/// vortex lattice solves the mirror image of the upright problem: at zero angle of attack
/// CL ↦ −CL with the same CDi. `definition` keeps the upright values it was built from.
pub fn mirror_vertically(surface: &mut LiftingSurface, z0: f64) {
    for v in &mut surface.mesh.vertices {
        v.z = 2.0 * z0 - v.z;
    }
    for section in &mut surface.sections {
        section.leading_edge.z = 2.0 * z0 - section.leading_edge.z;
        section.twist = -section.twist;
    }
}
