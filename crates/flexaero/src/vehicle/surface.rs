//! Lifting surfaces from the case: the airfoil, the planform or sectioned definition and the
//! built geometry (sections and the camber mesh the vortex lattice and the transfers read).

use std::path::Path;

use flexaero_core::Vec3;
use flexaero_geom::{
    Airfoil, ChordLaw, LiftingSurface, SectionSpec, SectionedDefinition, Spacing,
    SurfaceDefinition, SurfaceGeometry,
};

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

/// How a surface's built geometry departs from its definition: a thickness-to-chord
/// override and the upside-down mounting of a race-car wing. Kept with the vehicle, so a
/// design change rebuilds the geometry from the definition alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceMounting {
    /// t/c of every section instead of the airfoil's maximum thickness.
    pub thickness_to_chord: Option<f64>,
    /// Mirrored about the horizontal plane z = `origin_z` ([`mirror_vertically`]).
    pub inverted: bool,
    /// Height of the mirror plane [m] (the root leading edge's z: `origin_m[2]` of a planform,
    /// the first section's leading-edge z with sections).
    pub origin_z: f64,
}

/// The definition (planform or sections) and mounting of a case surface; its airfoils are
/// read here, once.
pub fn surface_definition(
    s: &Surface,
    base_dir: &Path,
) -> Result<(SurfaceGeometry, SurfaceMounting), FlexaeroError> {
    let airfoil = load_airfoil(&s.airfoil, base_dir, &s.name)?;
    let definition = if s.is_sectioned() {
        let sections = s
            .section
            .iter()
            .map(|sec| {
                let airfoil = match &sec.airfoil {
                    Some(spec) => load_airfoil(spec, base_dir, &s.name)?,
                    None => airfoil.clone(),
                };
                Ok(SectionSpec {
                    leading_edge: Vec3::from(sec.leading_edge_m),
                    chord: sec.chord_m,
                    twist: sec.twist_deg.to_radians(),
                    airfoil,
                })
            })
            .collect::<Result<Vec<_>, FlexaeroError>>()?;
        SurfaceGeometry::Sections(SectionedDefinition {
            name: s.name.clone(),
            sections,
            n_span_nodes: s.n_span_nodes,
            n_chord_nodes: s.n_chord_nodes,
            span_spacing: spacing(s.span_spacing),
            chord_spacing: spacing(s.chord_spacing),
            symmetric: s.symmetric,
            twist_axis: 0.25,
        })
    } else {
        let required = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| FlexaeroError::Invalid {
                key: format!("surface '{}' {key}", s.name),
                reason: "is required for a planform surface".into(),
            })
        };
        SurfaceGeometry::Planform(SurfaceDefinition {
            name: s.name.clone(),
            span: required("span_m", s.span_m)?,
            root_chord: required("root_chord_m", s.root_chord_m)?,
            taper: s.taper(),
            sweep: s.sweep_deg().to_radians(),
            dihedral: s.dihedral_deg().to_radians(),
            twist_control: s.twist_deg().iter().map(|t| t.to_radians()).collect(),
            chord_control: s.chord_scale().to_vec(),
            n_span_nodes: s.n_span_nodes,
            n_chord_nodes: s.n_chord_nodes,
            span_spacing: spacing(s.span_spacing),
            chord_spacing: spacing(s.chord_spacing),
            symmetric: s.symmetric,
            origin: Vec3::from(s.origin_m()),
            twist_axis: 0.25,
            chord_law: ChordLaw::Linear,
            airfoil,
        })
    };
    let mounting = SurfaceMounting {
        thickness_to_chord: s.thickness_to_chord,
        inverted: s.inverted,
        origin_z: s.origin_m()[2],
    };
    Ok((definition, mounting))
}

/// The geometry of `definition` (a planform or sections) as mounted.
pub fn build_geometry(
    definition: impl Into<SurfaceGeometry>,
    mounting: &SurfaceMounting,
) -> Result<LiftingSurface, FlexaeroError> {
    let definition = definition.into();
    let mut surface = definition
        .build()
        .map_err(|source| FlexaeroError::Geometry {
            surface: definition.name().to_string(),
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
/// vertex and section leading edge z ↦ 2 z0 − z, every section twist θ ↦ −θ and roll φ ↦ −φ.
/// The mirror is exact: the chord line R_x(φ)(cos θ, 0, −sin θ) =
/// (cos θ, sin φ sin θ, −cos φ sin θ) maps to (cos θ, sin φ sin θ, cos φ sin θ), which is the
/// chord line of (−θ, −φ) bit for bit (sin is odd, cos even); the section normal
/// R_x(φ)(sin θ, 0, cos θ) of (−θ, −φ) is minus the mirrored normal, as for a planform (φ = 0),
/// which is why the box beam's camber offset changes sign on an inverted surface. The mesh
/// keeps its node order, so the vortex lattice solves the mirror image of the upright
/// problem: at zero angle of attack CL ↦ −CL with the same CDi. `definition` keeps the
/// upright values it was built from.
pub fn mirror_vertically(surface: &mut LiftingSurface, z0: f64) {
    for v in &mut surface.mesh.vertices {
        v.z = 2.0 * z0 - v.z;
    }
    for section in &mut surface.sections {
        section.leading_edge.z = 2.0 * z0 - section.leading_edge.z;
        section.twist = -section.twist;
        // Sheared sections keep their exact +0 roll.
        if section.roll != 0.0 {
            section.roll = -section.roll;
        }
    }
}
