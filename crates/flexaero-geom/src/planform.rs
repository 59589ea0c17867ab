//! Planforms of lifting surfaces and their camber-surface meshes.
//!
//! A [`SurfaceDefinition`] holds the design description of one surface (span, chord law, sweep,
//! dihedral, B-spline twist and chord scale, mesh density, airfoil); [`SurfaceDefinition::build`]
//! turns it into a [`LiftingSurface`]: the [`SurfaceMesh`] on the mean camber surface and one
//! [`SpanSection`] per spanwise mesh column.
//!
//! Spanwise parameter: η = (y − y₀)/(b/2) ∈ [0, 1] on a half-span model and [−1, 1] on a full
//! span; u = |η| is the B-spline parameter of [`flexaero_core::bspline`] (root 0, tip 1).
//!
//! Section geometry at u (OpenAeroStruct-style sheared sections; J. P. Jasa, J. T. Hwang,
//! J. R. R. A. Martins, "Open-source coupled aerostructural optimization using Python",
//! Struct. Multidisc. Optim. 57, 2018):
//! - planform leading edge x_LE = x₀ + |y − y₀| tan Λ + f (c(0) − c(u)), z_LE = z₀ + |y − y₀| tan Γ
//!   (f = 0 for the linear chord law, so Λ is the leading-edge sweep; for the elliptic law the
//!   line at chord fraction f is straight and Λ is its sweep);
//! - chord c(u) from the [`ChordLaw`] times the B-spline chord scale;
//! - twist θ(u) from the B-spline twist control points, nose up positive;
//! - the vertex at chord fraction ξ has local coordinates x' = (ξ − a) c, z' = z_c(ξ) c (a the
//!   twist axis, z_c the airfoil camber), rotated nose up by θ about the local y axis through the
//!   twist-axis point: x'' = x' cos θ + z' sin θ, z'' = −x' sin θ + z' cos θ, then placed at
//!   (x_LE + a c + x'', y, z_LE + z'').
//!
//! Sections are sheared, not rotated, by dihedral: every section stays parallel to the x–z plane.

use std::f64::consts::PI;

use flexaero_core::Vec3;
use flexaero_core::bspline::BSpline;

use crate::{Airfoil, GeomError, SurfaceGeometry, SurfaceMesh};

/// Degree of the twist and chord-scale B-splines (cubic, as in OpenAeroStruct), reduced to
/// n − 1 for fewer than four control points.
pub const BSPLINE_DEGREE: usize = 3;

/// Tip chord of the elliptic law as a fraction of the root chord: c(u) = c₀ max(√(1 − u²), this).
/// It keeps the tip panels non-degenerate; it changes the area by less than 1e-9 relative.
pub const ELLIPTIC_TIP_CHORD_RATIO: f64 = 1e-3;

/// Largest accepted number of spanwise vertex columns.
const MAX_SPAN_NODES: usize = 100_000;
/// Largest accepted number of chordwise vertex rows.
const MAX_CHORD_NODES: usize = 10_000;
/// Largest accepted number of mesh vertices.
const MAX_VERTICES: usize = 10_000_000;

/// Distribution of mesh nodes along a coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Equal intervals.
    Uniform,
    /// Cosine clustering: at the tip(s) spanwise, at the leading and trailing edges chordwise.
    Cosine,
}

/// How the chord varies along the span before the B-spline chord scale is applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChordLaw {
    /// Trapezoidal: c(u) = c_root (1 − (1 − λ) u), λ = `taper`; `sweep` is the leading-edge sweep.
    Linear,
    /// Elliptic: c(u) = c_root max(√(1 − u²), [`ELLIPTIC_TIP_CHORD_RATIO`]); `taper` is unused.
    /// The line at chord fraction `straight_line_fraction` (0.25: the classic elliptic wing with
    /// a straight quarter-chord line) is straight with sweep `sweep`.
    Elliptic {
        /// Chord fraction of the straight line, [0, 1].
        straight_line_fraction: f64,
    },
}

/// The design description of one lifting surface.
///
/// Angles are radians; lengths metres. [`SurfaceDefinition::validate`] states every valid range.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceDefinition {
    /// Name of the surface, copied into the mesh (e.g. "wing").
    pub name: String,
    /// Full tip-to-tip span b \[m\] projected on the y axis, also for half-span models; > 0.
    pub span: f64,
    /// Root chord c_root \[m\] (before the chord scale); > 0.
    pub root_chord: f64,
    /// Tip-to-root chord ratio λ of [`ChordLaw::Linear`], (0, 1.5].
    pub taper: f64,
    /// Sweep Λ \[rad\], (−60°, 60°): of the leading edge for [`ChordLaw::Linear`], of the straight
    /// line for [`ChordLaw::Elliptic`]. Positive sweeps the tips downstream.
    pub sweep: f64,
    /// Dihedral Γ \[rad\], (−30°, 30°); positive raises the tips.
    pub dihedral: f64,
    /// B-spline control points of the twist θ \[rad\], root (u = 0) to tip (u = 1), nose up
    /// positive, each in (−45°, 45°); empty = no twist.
    pub twist_control: Vec<f64>,
    /// B-spline control points of a chord scale factor applied to the chord law, each in (0, 10];
    /// empty = 1.
    pub chord_control: Vec<f64>,
    /// Spanwise vertex columns on the modelled part (half span if `symmetric`), [2, 100000].
    pub n_span_nodes: usize,
    /// Chordwise vertex rows, [2, 10000].
    pub n_chord_nodes: usize,
    /// Spanwise node distribution; `Cosine` clusters nodes at the tip(s).
    pub span_spacing: Spacing,
    /// Chordwise node distribution; `Cosine` clusters nodes at the leading and trailing edges.
    pub chord_spacing: Spacing,
    /// True: model y ∈ [0, b/2], mirrored about y = 0 (then `origin.y` must be 0).
    pub symmetric: bool,
    /// Root leading-edge point (x₀, y₀, z₀) \[m\], global frame.
    pub origin: Vec3,
    /// Chord fraction a about which sections twist, [0, 1] (usually 0.25).
    pub twist_axis: f64,
    /// The chord law (linear taper or elliptic).
    pub chord_law: ChordLaw,
    /// The section of the whole surface; its camber shapes the mesh.
    pub airfoil: Airfoil,
}

/// One spanwise mesh column of the undeformed surface.
///
/// Section frame (global axes): the section plane contains the global x axis and is rolled
/// by φ about it. With R_x(φ) v = (v_x, cos φ v_y − sin φ v_z, sin φ v_y + cos φ v_z):
/// spanwise axis ŝ = (0, cos φ, sin φ), chord direction ĉ = R_x(φ)(cos θ, 0, −sin θ) and
/// section normal ("up") n̂ = R_x(φ)(sin θ, 0, cos θ), θ the twist, a nose-up rotation about
/// ŝ. Planform-built surfaces have φ = 0 (sheared sections parallel to the x–z plane), for
/// which these are exactly (cos θ, 0, −sin θ) and (sin θ, 0, cos θ).
#[derive(Debug, Clone, PartialEq)]
pub struct SpanSection {
    /// The section's (twisted) leading-edge point \[m\], global frame: mesh vertex (0, j).
    pub leading_edge: Vec3,
    /// Chord length c \[m\].
    pub chord: f64,
    /// Twist θ \[rad\], nose up positive: a rotation about the spanwise axis ŝ.
    pub twist: f64,
    /// Roll φ \[rad\] of the section plane about the global x axis: 0 for a section parallel
    /// to the x–z plane (a wing), π/2 for a vertical fin along +z; positive turns +y towards
    /// +z.
    pub roll: f64,
    /// Spanwise parameter u ∈ [0, 1]: |y − y₀|/(b/2) for a planform, the arc-length fraction
    /// along the leading-edge polyline (projected on the y–z plane) for a sectioned surface.
    pub u: f64,
    /// Maximum thickness-to-chord ratio of the section's airfoil.
    pub thickness_to_chord: f64,
    /// Chord fraction of the maximum thickness.
    pub max_thickness_position: f64,
}

/// R_x(φ) v = (v_x, cos φ v_y − sin φ v_z, sin φ v_y + cos φ v_z): the rotation by the roll
/// angle φ \[rad\] about the global x axis (exactly v for φ = 0).
pub fn roll_about_x(roll: f64, v: Vec3) -> Vec3 {
    let (s, c) = roll.sin_cos();
    Vec3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z)
}

/// The chord direction ĉ = R_x(φ)(cos θ, 0, −sin θ) of a section of twist θ and roll φ \[rad\].
pub fn chord_direction(twist: f64, roll: f64) -> Vec3 {
    roll_about_x(roll, Vec3::new(twist.cos(), 0.0, -twist.sin()))
}

/// The section normal n̂ = R_x(φ)(sin θ, 0, cos θ) of a section of twist θ and roll φ \[rad\]:
/// "up" of the upright section, normal to the chord and to the spanwise axis.
pub fn up_direction(twist: f64, roll: f64) -> Vec3 {
    roll_about_x(roll, Vec3::new(twist.sin(), 0.0, twist.cos()))
}

impl SpanSection {
    /// The chord direction ĉ = R_x(φ)(cos θ, 0, −sin θ) (unit vector, leading to trailing edge).
    pub fn chord_direction(&self) -> Vec3 {
        chord_direction(self.twist, self.roll)
    }

    /// The section normal n̂ = R_x(φ)(sin θ, 0, cos θ) (unit vector, "up" of the section).
    pub fn up(&self) -> Vec3 {
        up_direction(self.twist, self.roll)
    }

    /// The spanwise axis ŝ = (0, cos φ, sin φ) of the section plane's normal.
    pub fn span_direction(&self) -> Vec3 {
        let (s, c) = self.roll.sin_cos();
        Vec3::new(0.0, c, s)
    }

    /// The point of the chord line at chord fraction ξ: leading_edge + ξ c ĉ.
    pub fn chord_point(&self, xi: f64) -> Vec3 {
        self.leading_edge + xi * self.chord * self.chord_direction()
    }
}

/// A built lifting surface: its definition, camber-surface mesh and spanwise sections.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftingSurface {
    /// The definition it was built from: a planform or a list of sections.
    pub definition: SurfaceGeometry,
    /// The mesh on the mean camber surface (see [`SurfaceMesh`] for the indexing).
    pub mesh: SurfaceMesh,
    /// One section per spanwise mesh column j, in the order of the columns.
    pub sections: Vec<SpanSection>,
}

impl Default for SurfaceDefinition {
    /// A convenient starting point for tests: a rectangular, untwisted, unswept half wing of
    /// span 10 m and chord 1 m, NACA 0012, 11 × 5 nodes, cosine spanwise.
    fn default() -> Self {
        Self {
            name: "wing".into(),
            span: 10.0,
            root_chord: 1.0,
            taper: 1.0,
            sweep: 0.0,
            dihedral: 0.0,
            twist_control: Vec::new(),
            chord_control: Vec::new(),
            n_span_nodes: 11,
            n_chord_nodes: 5,
            span_spacing: Spacing::Cosine,
            chord_spacing: Spacing::Uniform,
            symmetric: true,
            origin: Vec3::zeros(),
            twist_axis: 0.25,
            chord_law: ChordLaw::Linear,
            airfoil: Airfoil::naca0012(),
        }
    }
}

/// `Err(OutOfRange)` unless `ok` (written so that NaN fails).
fn check(ok: bool, name: &'static str, value: f64, range: &'static str) -> Result<(), GeomError> {
    if ok {
        Ok(())
    } else {
        Err(GeomError::OutOfRange { name, value, range })
    }
}

/// Spline over `control`, or `None` when the list is empty.
fn spline(control: &[f64]) -> Option<BSpline> {
    if control.is_empty() {
        None
    } else {
        BSpline::new(control.len(), BSPLINE_DEGREE).ok()
    }
}

/// 8-point Gauss–Legendre nodes on [−1, 1] (Abramowitz & Stegun, 1964, Table 25.4).
const GL8_X: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// 8-point Gauss–Legendre weights.
const GL8_W: [f64; 8] = [
    0.101_228_536_290_376_3,
    0.222_381_034_453_374_5,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Number of φ intervals of the elliptic-law quadrature.
const ELLIPTIC_INTERVALS: usize = 256;

impl SurfaceDefinition {
    /// Checks every field against its valid range; the error names the field, the value and
    /// the range.
    pub fn validate(&self) -> Result<(), GeomError> {
        let s = self;
        check(
            s.span.is_finite() && s.span > 0.0,
            "span",
            s.span,
            "(0, inf) m",
        )?;
        check(
            s.root_chord.is_finite() && s.root_chord > 0.0,
            "root_chord",
            s.root_chord,
            "(0, inf) m",
        )?;
        check(
            s.taper > 0.0 && s.taper <= 1.5,
            "taper",
            s.taper,
            "(0, 1.5]",
        )?;
        let deg60 = 60f64.to_radians();
        check(
            s.sweep > -deg60 && s.sweep < deg60,
            "sweep",
            s.sweep,
            "(-60 deg, 60 deg) = (-1.0472, 1.0472) rad",
        )?;
        let deg30 = 30f64.to_radians();
        check(
            s.dihedral > -deg30 && s.dihedral < deg30,
            "dihedral",
            s.dihedral,
            "(-30 deg, 30 deg) = (-0.5236, 0.5236) rad",
        )?;
        let deg45 = 45f64.to_radians();
        for &t in &s.twist_control {
            check(
                t > -deg45 && t < deg45,
                "twist_control",
                t,
                "(-45 deg, 45 deg) = (-0.7854, 0.7854) rad for every control point",
            )?;
        }
        for &c in &s.chord_control {
            check(
                c > 0.0 && c <= 10.0,
                "chord_control",
                c,
                "(0, 10] for every control point",
            )?;
        }
        check(
            (2..=MAX_SPAN_NODES).contains(&s.n_span_nodes),
            "n_span_nodes",
            s.n_span_nodes as f64,
            "[2, 100000]",
        )?;
        check(
            (2..=MAX_CHORD_NODES).contains(&s.n_chord_nodes),
            "n_chord_nodes",
            s.n_chord_nodes as f64,
            "[2, 10000]",
        )?;
        check(
            s.n_span_nodes * s.n_chord_nodes <= MAX_VERTICES,
            "n_span_nodes * n_chord_nodes",
            (s.n_span_nodes * s.n_chord_nodes) as f64,
            "[4, 10000000] vertices",
        )?;
        check(s.origin.x.is_finite(), "origin.x", s.origin.x, "finite [m]")?;
        check(s.origin.z.is_finite(), "origin.z", s.origin.z, "finite [m]")?;
        if s.symmetric {
            check(
                s.origin.y == 0.0,
                "origin.y",
                s.origin.y,
                "exactly 0 for a symmetric (half-span) model",
            )?;
        } else {
            check(s.origin.y.is_finite(), "origin.y", s.origin.y, "finite [m]")?;
        }
        check(
            (0.0..=1.0).contains(&s.twist_axis),
            "twist_axis",
            s.twist_axis,
            "[0, 1] (chord fraction)",
        )?;
        if let ChordLaw::Elliptic {
            straight_line_fraction: f,
        } = s.chord_law
        {
            check(
                (0.0..=1.0).contains(&f),
                "chord_law.straight_line_fraction",
                f,
                "[0, 1] (chord fraction)",
            )?;
        }
        Ok(())
    }

    /// Chord c(u) \[m\] at spanwise parameter u ∈ [0, 1] (clamped): the [`ChordLaw`] times the
    /// B-spline chord scale. Meaningful for a validated definition.
    pub fn chord(&self, u: f64) -> f64 {
        let scale = spline(&self.chord_control);
        self.chord_with(scale.as_ref(), u.clamp(0.0, 1.0))
    }

    /// Twist θ(u) \[rad\] at spanwise parameter u ∈ [0, 1] (clamped), nose up positive.
    pub fn twist(&self, u: f64) -> f64 {
        let tw = spline(&self.twist_control);
        self.twist_with(tw.as_ref(), u.clamp(0.0, 1.0))
    }

    fn chord_with(&self, scale: Option<&BSpline>, u: f64) -> f64 {
        let s = scale.map_or(1.0, |b| b.evaluate(&self.chord_control, u));
        let law = match self.chord_law {
            ChordLaw::Linear => 1.0 - (1.0 - self.taper) * u,
            ChordLaw::Elliptic { .. } => {
                (1.0 - u * u).max(0.0).sqrt().max(ELLIPTIC_TIP_CHORD_RATIO)
            }
        };
        self.root_chord * law * s
    }

    fn twist_with(&self, tw: Option<&BSpline>, u: f64) -> f64 {
        tw.map_or(0.0, |b| b.evaluate(&self.twist_control, u))
    }

    /// ∫₀¹ g(c(u)) du by Gauss–Legendre quadrature: exact to rounding for the linear law (8 points
    /// on each knot span of the chord-scale B-spline, where c is a polynomial of degree ≤ 4);
    /// for the elliptic law in φ with u = sin φ on 256 intervals (smooth integrand cos φ·g).
    fn integrate_chord(&self, g: impl Fn(f64) -> f64) -> f64 {
        let scale = spline(&self.chord_control);
        let mut sum = 0.0;
        match self.chord_law {
            ChordLaw::Linear => {
                let n_spans = scale
                    .as_ref()
                    .map_or(1, |b| (b.n_control() - b.degree()).max(1));
                let h = 1.0 / n_spans as f64;
                for k in 0..n_spans {
                    let mid = (k as f64 + 0.5) * h;
                    for (x, w) in GL8_X.iter().zip(GL8_W) {
                        let u = mid + 0.5 * h * x;
                        sum += 0.5 * h * w * g(self.chord_with(scale.as_ref(), u));
                    }
                }
            }
            ChordLaw::Elliptic { .. } => {
                let h = 0.5 * PI / ELLIPTIC_INTERVALS as f64;
                for k in 0..ELLIPTIC_INTERVALS {
                    let mid = (k as f64 + 0.5) * h;
                    for (x, w) in GL8_X.iter().zip(GL8_W) {
                        let phi = mid + 0.5 * h * x;
                        let u = phi.sin();
                        sum += 0.5 * h * w * phi.cos() * g(self.chord_with(scale.as_ref(), u));
                    }
                }
            }
        }
        sum
    }

    /// Projected planform area S \[m²\] of the full vehicle (both halves for a half-span model):
    /// S = b ∫₀¹ c(u) du. Trapezoid: S = b c_root (1 + λ)/2; ellipse: S = π b c₀/4.
    pub fn planform_area(&self) -> f64 {
        self.span * self.integrate_chord(|c| c)
    }

    /// Mean aerodynamic chord c̄ \[m\] = (2/S) ∫₀^{b/2} c² dy = ∫₀¹ c² du / ∫₀¹ c du.
    /// Trapezoid: c̄ = (2/3) c_root (1 + λ + λ²)/(1 + λ); ellipse: c̄ = 8 c₀/(3π)
    /// (the standard definition, e.g. D. P. Raymer, *Aircraft Design: A Conceptual Approach*,
    /// chapter 4, wing geometry).
    pub fn mean_aerodynamic_chord(&self) -> f64 {
        self.integrate_chord(|c| c * c) / self.integrate_chord(|c| c)
    }

    /// Aspect ratio AR = b²/S of the full vehicle.
    pub fn aspect_ratio(&self) -> f64 {
        self.span * self.span / self.planform_area()
    }

    /// Builds the camber-surface mesh and the spanwise sections (after [`Self::validate`]).
    pub fn build(&self) -> Result<LiftingSurface, GeomError> {
        self.validate()?;
        let eta = spanwise_stations(self.n_span_nodes, self.span_spacing, self.symmetric);
        let xi = chordwise_stations(self.n_chord_nodes, self.chord_spacing);
        let scale = spline(&self.chord_control);
        let tw = spline(&self.twist_control);
        let a = self.twist_axis;
        let half = 0.5 * self.span;
        let f = match self.chord_law {
            ChordLaw::Linear => 0.0,
            ChordLaw::Elliptic {
                straight_line_fraction,
            } => straight_line_fraction,
        };
        let c_root = self.chord_with(scale.as_ref(), 0.0);
        let (tan_sweep, tan_dihedral) = (self.sweep.tan(), self.dihedral.tan());
        let camber: Vec<f64> = xi.iter().map(|&x| self.airfoil.camber(x)).collect();

        let n_span = self.n_span_nodes;
        let mut vertices = vec![Vec3::zeros(); n_span * self.n_chord_nodes];
        let mut sections = Vec::with_capacity(n_span);
        for (j, &e) in eta.iter().enumerate() {
            let u = e.abs();
            let dy = u * half;
            let y = self.origin.y + e * half;
            let c = self.chord_with(scale.as_ref(), u);
            let theta = self.twist_with(tw.as_ref(), u);
            let (sin_t, cos_t) = theta.sin_cos();
            let x_le = self.origin.x + dy * tan_sweep + f * (c_root - c);
            let z_le = self.origin.z + dy * tan_dihedral;
            for (i, (&x_i, &z_c)) in xi.iter().zip(&camber).enumerate() {
                let xp = (x_i - a) * c;
                let zp = z_c * c;
                let xpp = xp * cos_t + zp * sin_t;
                let zpp = -xp * sin_t + zp * cos_t;
                vertices[i * n_span + j] = Vec3::new(x_le + a * c + xpp, y, z_le + zpp);
            }
            sections.push(SpanSection {
                leading_edge: vertices[j],
                chord: c,
                twist: theta,
                roll: 0.0,
                u,
                thickness_to_chord: self.airfoil.thickness_to_chord(),
                max_thickness_position: self.airfoil.max_thickness_position(),
            });
        }
        Ok(LiftingSurface {
            definition: SurfaceGeometry::Planform(self.clone()),
            mesh: SurfaceMesh {
                name: self.name.clone(),
                vertices,
                n_chord_nodes: self.n_chord_nodes,
                n_span_nodes: n_span,
                symmetric: self.symmetric,
            },
            sections,
        })
    }
}

/// Exact derivatives of every mesh vertex with respect to the design parameters of a
/// [`SurfaceDefinition`], for gradient-based optimisation and the coupled adjoint.
///
/// Each list is indexed like [`SurfaceMesh::vertices`] (`i * n_span_nodes + j`); units are
/// metres per unit of the parameter (m/rad for angles, m/m for lengths, m per unit scale).
/// The derivatives follow from differentiating the section geometry of this module:
/// ∂v/∂θ = (z'', 0, −x''), ∂v/∂c = (a − f + x''/c, 0, z''/c), ∂v/∂c(0) = (f, 0, 0),
/// ∂v/∂b = (u tan Λ/2, η/2, u tan Γ/2), ∂v/∂Λ = (|y − y₀| sec²Λ, 0, 0),
/// ∂v/∂Γ = (0, 0, |y − y₀| sec²Γ), with θ and the chord scale linear in their control points
/// through the B-spline basis (the basis matrix is the exact Jacobian, see
/// [`flexaero_core::bspline`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSensitivities {
    /// ∂vertices/∂twist_control\[k\] \[m/rad\], one list per control point.
    pub twist_control: Vec<Vec<Vec3>>,
    /// ∂vertices/∂chord_control\[k\] \[m\], one list per control point.
    pub chord_control: Vec<Vec<Vec3>>,
    /// ∂vertices/∂span \[m/m\].
    pub span: Vec<Vec3>,
    /// ∂vertices/∂root_chord \[m/m\].
    pub root_chord: Vec<Vec3>,
    /// ∂vertices/∂taper \[m\] (zero for the elliptic chord law).
    pub taper: Vec<Vec3>,
    /// ∂vertices/∂sweep \[m/rad\].
    pub sweep: Vec<Vec3>,
    /// ∂vertices/∂dihedral \[m/rad\].
    pub dihedral: Vec<Vec3>,
}

impl SurfaceDefinition {
    /// The exact derivatives of the mesh of [`SurfaceDefinition::build`] with respect to the
    /// twist and chord control points, span, root chord, taper, sweep and dihedral.
    pub fn mesh_sensitivities(&self) -> Result<MeshSensitivities, GeomError> {
        self.validate()?;
        let eta = spanwise_stations(self.n_span_nodes, self.span_spacing, self.symmetric);
        let xi = chordwise_stations(self.n_chord_nodes, self.chord_spacing);
        let scale = spline(&self.chord_control);
        let tw = spline(&self.twist_control);
        let a = self.twist_axis;
        let half = 0.5 * self.span;
        let f = match self.chord_law {
            ChordLaw::Linear => 0.0,
            ChordLaw::Elliptic {
                straight_line_fraction,
            } => straight_line_fraction,
        };
        let r = self.root_chord;
        let c_root = self.chord_with(scale.as_ref(), 0.0);
        let scale_basis_root = scale.as_ref().map(|b| b.basis(0.0));
        let (tan_sweep, tan_dihedral) = (self.sweep.tan(), self.dihedral.tan());
        let (sec2_sweep, sec2_dihedral) = (
            1.0 + tan_sweep * tan_sweep,
            1.0 + tan_dihedral * tan_dihedral,
        );
        let camber: Vec<f64> = xi.iter().map(|&x| self.airfoil.camber(x)).collect();

        let n_span = self.n_span_nodes;
        let n_v = n_span * self.n_chord_nodes;
        let zero = || vec![Vec3::zeros(); n_v];
        let mut out = MeshSensitivities {
            twist_control: vec![zero(); self.twist_control.len()],
            chord_control: vec![zero(); self.chord_control.len()],
            span: zero(),
            root_chord: zero(),
            taper: zero(),
            sweep: zero(),
            dihedral: zero(),
        };
        for (j, &e) in eta.iter().enumerate() {
            let u = e.abs();
            let dy = u * half;
            let c = self.chord_with(scale.as_ref(), u);
            let theta = self.twist_with(tw.as_ref(), u);
            let (sin_t, cos_t) = theta.sin_cos();
            let twist_basis = tw.as_ref().map(|b| b.basis(u));
            let scale_basis = scale.as_ref().map(|b| b.basis(u));
            let scale_u = scale
                .as_ref()
                .map_or(1.0, |b| b.evaluate(&self.chord_control, u));
            // The chord law at u without the scale: c = r · law · scale.
            let law = c / (r * scale_u);
            let dc_dtaper = match self.chord_law {
                ChordLaw::Linear => r * u * scale_u,
                ChordLaw::Elliptic { .. } => 0.0,
            };
            for (i, (&x_i, &z_c)) in xi.iter().zip(&camber).enumerate() {
                let k = i * n_span + j;
                let xp = (x_i - a) * c;
                let zp = z_c * c;
                let xpp = xp * cos_t + zp * sin_t;
                let zpp = -xp * sin_t + zp * cos_t;
                let d_theta = Vec3::new(zpp, 0.0, -xpp);
                let d_c = Vec3::new(a - f + xpp / c, 0.0, zpp / c);
                let d_c_root = Vec3::new(f, 0.0, 0.0);
                if let Some(nb) = &twist_basis {
                    for (col, n) in out.twist_control.iter_mut().zip(nb) {
                        col[k] = *n * d_theta;
                    }
                }
                if let (Some(nb), Some(nb0)) = (&scale_basis, &scale_basis_root) {
                    for ((col, n), n0) in out.chord_control.iter_mut().zip(nb).zip(nb0) {
                        col[k] = (r * law * n) * d_c + (r * n0) * d_c_root;
                    }
                }
                out.root_chord[k] = (c / r) * d_c + (c_root / r) * d_c_root;
                out.taper[k] = dc_dtaper * d_c;
                out.span[k] = Vec3::new(0.5 * u * tan_sweep, 0.5 * e, 0.5 * u * tan_dihedral);
                out.sweep[k] = Vec3::new(dy * sec2_sweep, 0.0, 0.0);
                out.dihedral[k] = Vec3::new(0.0, 0.0, dy * sec2_dihedral);
            }
        }
        Ok(out)
    }
}

/// Spanwise stations η = (y − y₀)/(b/2) of `n` vertex columns, increasing.
///
/// Half span (`symmetric`), η ∈ [0, 1]: uniform η_k = k/(n−1); cosine η_k = sin(π k / (2(n−1))).
/// Full span, η ∈ [−1, 1]: uniform η_k = (2k − (n−1))/(n−1); cosine η_k = −cos(π k/(n−1)),
/// evaluated as sin(π (2k − (n−1)) / (2(n−1))) so that the full span of 2n − 1 stations is
/// bit-for-bit the mirror of the half span of n stations. n = 0 gives no stations and n = 1 the
/// root only.
pub fn spanwise_stations(n: usize, spacing: Spacing, symmetric: bool) -> Vec<f64> {
    if n < 2 {
        return vec![0.0; n];
    }
    let m = (n - 1) as f64;
    (0..n)
        .map(|k| {
            // Integer numerator i and denominator d of the station, exact in floating point.
            let (i, d) = if symmetric {
                (k as f64, m)
            } else {
                (2.0 * k as f64 - m, m)
            };
            match spacing {
                Spacing::Uniform => i / d,
                Spacing::Cosine => (PI * i / (2.0 * d)).sin(),
            }
        })
        .collect()
}

/// Chordwise stations ξ ∈ [0, 1] of `n` vertex rows: uniform ξ_i = i/(n−1) or cosine
/// ξ_i = (1 − cos(π i/(n−1)))/2, with exact 0 and 1 at the ends.
pub fn chordwise_stations(n: usize, spacing: Spacing) -> Vec<f64> {
    if n < 2 {
        return vec![0.0; n];
    }
    let m = (n - 1) as f64;
    (0..n)
        .map(|i| {
            if i == n - 1 {
                return 1.0;
            }
            match spacing {
                Spacing::Uniform => i as f64 / m,
                Spacing::Cosine => {
                    let s = (0.5 * PI * i as f64 / m).sin();
                    s * s
                }
            }
        })
        .collect()
}

/// An elliptic planform for verification: c(y) = c₀ √(1 − (2y/b)²) with c₀ = 4b/(π AR), so that
/// S = π b c₀/4 and AR = b²/S; straight, unswept quarter-chord line (root leading edge at the
/// origin), no twist, NACA 0012 (flat camber surface), cosine spanwise and uniform chordwise
/// spacing. Lifting-line theory gives it a constant downwash and the minimum induced drag
/// C_Di = C_L²/(π AR) (L. Prandtl, 1918; J. D. Anderson, *Fundamentals of Aerodynamics*, 5th ed.,
/// 2011, §5.3.1). The tip chord is floored at [`ELLIPTIC_TIP_CHORD_RATIO`] c₀ so that the tip
/// panels keep a non-zero area. Bad arguments surface as errors of [`SurfaceDefinition::build`].
pub fn elliptic_definition(
    aspect_ratio: f64,
    span: f64,
    n_span_nodes: usize,
    n_chord_nodes: usize,
    symmetric: bool,
) -> SurfaceDefinition {
    SurfaceDefinition {
        name: "elliptic wing".into(),
        span,
        root_chord: 4.0 * span / (PI * aspect_ratio),
        taper: 1.0,
        sweep: 0.0,
        dihedral: 0.0,
        twist_control: Vec::new(),
        chord_control: Vec::new(),
        n_span_nodes,
        n_chord_nodes,
        span_spacing: Spacing::Cosine,
        chord_spacing: Spacing::Uniform,
        symmetric,
        origin: Vec3::zeros(),
        twist_axis: 0.25,
        chord_law: ChordLaw::Elliptic {
            straight_line_fraction: 0.25,
        },
        airfoil: Airfoil::naca0012(),
    }
}

#[cfg(test)]
mod tests;
