//! What a [`crate::LiftingSurface`] was built from: a planform ([`SurfaceDefinition`]) or a list
//! of sections ([`SectionedDefinition`]), with the reference values and builders both share.

use crate::{
    Airfoil, GeomError, LiftingSurface, PanelMesh, SectionedDefinition, SurfaceDefinition,
};

/// The definition of one lifting surface, by kind.
///
/// An enum rather than a trait object: the callers that need the planform's design
/// parameters (the optimisation's mesh sensitivities and design updates) match on
/// [`SurfaceGeometry::Planform`] and reject a sectioned surface by name; everything else uses
/// the methods below, which mean the same for both kinds.
#[allow(
    clippy::large_enum_variant,
    reason = "one per surface beside its mesh, which dwarfs it; boxing would only add an \
              indirection to every planform access"
)]
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceGeometry {
    /// Span, chord law, sweep, dihedral, B-spline twist and chord (sheared sections, φ = 0).
    Planform(SurfaceDefinition),
    /// Two or more sections in any orientation (fins, V-tails, winglets).
    Sections(SectionedDefinition),
}

impl From<SurfaceDefinition> for SurfaceGeometry {
    fn from(d: SurfaceDefinition) -> Self {
        Self::Planform(d)
    }
}

impl From<SectionedDefinition> for SurfaceGeometry {
    fn from(d: SectionedDefinition) -> Self {
        Self::Sections(d)
    }
}

impl SurfaceGeometry {
    /// Name of the surface.
    pub fn name(&self) -> &str {
        match self {
            Self::Planform(d) => &d.name,
            Self::Sections(d) => &d.name,
        }
    }

    /// True for a surface mirrored about y = 0.
    pub fn symmetric(&self) -> bool {
        match self {
            Self::Planform(d) => d.symmetric,
            Self::Sections(d) => d.symmetric,
        }
    }

    /// Spanwise vertex columns of the built mesh.
    pub fn n_span_nodes(&self) -> usize {
        match self {
            Self::Planform(d) => d.n_span_nodes,
            Self::Sections(d) => d.n_span_nodes,
        }
    }

    /// The planform definition, or `None` for a sectioned surface.
    pub fn planform(&self) -> Option<&SurfaceDefinition> {
        match self {
            Self::Planform(d) => Some(d),
            Self::Sections(_) => None,
        }
    }

    /// The sectioned definition, or `None` for a planform.
    pub fn sectioned(&self) -> Option<&SectionedDefinition> {
        match self {
            Self::Planform(_) => None,
            Self::Sections(d) => Some(d),
        }
    }

    /// Area S \[m²\] of the full surface (both halves when symmetric): the projected planform
    /// area b ∫₀¹ c du of a planform ([`SurfaceDefinition::planform_area`]); Σ ½ (c_a + c_b) L
    /// over the segments of a sectioned surface, L in the y–z plane
    /// ([`SectionedDefinition::planform_area`]: a fin's side area).
    pub fn planform_area(&self) -> f64 {
        match self {
            Self::Planform(d) => d.planform_area(),
            Self::Sections(d) => d.planform_area(),
        }
    }

    /// Mean aerodynamic chord c̄ = ∫c² / ∫c \[m\] (over u for a planform, over the arc length
    /// in the y–z plane for sections).
    pub fn mean_aerodynamic_chord(&self) -> f64 {
        match self {
            Self::Planform(d) => d.mean_aerodynamic_chord(),
            Self::Sections(d) => d.mean_aerodynamic_chord(),
        }
    }

    /// Span b \[m\]: a planform's tip-to-tip `span`; the leading-edge polyline length in the
    /// y–z plane of a sectioned surface, ×2 when symmetric.
    pub fn span(&self) -> f64 {
        match self {
            Self::Planform(d) => d.span,
            Self::Sections(d) => d.span(),
        }
    }

    /// Aspect ratio AR = b²/S.
    pub fn aspect_ratio(&self) -> f64 {
        match self {
            Self::Planform(d) => d.aspect_ratio(),
            Self::Sections(d) => d.aspect_ratio(),
        }
    }

    /// The airfoil of the whole surface: a planform's, or the one every section shares
    /// (`None` when the sections' airfoils differ).
    pub fn common_airfoil(&self) -> Option<&Airfoil> {
        match self {
            Self::Planform(d) => Some(&d.airfoil),
            Self::Sections(d) => d.common_airfoil(),
        }
    }

    /// Checks the definition (see each kind's `validate`).
    pub fn validate(&self) -> Result<(), GeomError> {
        match self {
            Self::Planform(d) => d.validate(),
            Self::Sections(d) => d.validate(),
        }
    }

    /// Builds the camber mesh and sections.
    pub fn build(&self) -> Result<LiftingSurface, GeomError> {
        match self {
            Self::Planform(d) => d.build(),
            Self::Sections(d) => d.build(),
        }
    }

    /// Builds the closed thick surface for the panel method.
    pub fn build_thick(&self) -> Result<PanelMesh, GeomError> {
        match self {
            Self::Planform(d) => d.build_thick(),
            Self::Sections(d) => d.build_thick(),
        }
    }
}
