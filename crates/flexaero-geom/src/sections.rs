//! Lifting surfaces defined by sections, in any orientation: vertical fins, V-tails, winglets.
//!
//! A [`SectionedDefinition`] lists two or more [`SectionSpec`]s (untwisted leading-edge point,
//! chord, twist, airfoil); consecutive sections bound a *segment*. [`SectionedDefinition::build`]
//! makes the same [`LiftingSurface`] as [`crate::SurfaceDefinition::build`]: a camber-surface
//! mesh and one [`SpanSection`] per spanwise column.
//!
//! Geometry (global frame, x downstream, y starboard, z up):
//! - segment k joins sections k and k + 1; its length in the y–z plane is
//!   L_k = √(Δy² + Δz²) of the leading-edge difference, and its roll φ_k = atan2(Δz, Δy);
//! - mesh columns: the `n_span_nodes` columns are shared out over the segments in proportion
//!   to L_k (at least two columns, i.e. one panel, per segment; interior sections are shared
//!   columns); inside segment k at parameter t ∈ [0, 1] the leading edge, chord and twist are
//!   (1 − t) q_k + t q_{k+1}, and so are the camber z_c(ξ), t/c and the chord fraction of the
//!   maximum thickness of the two airfoils;
//! - stations t: uniform t_i = i/n_k, or cosine t_i = (1 − cos(π i/n_k))/2 clustered at both
//!   ends of the segment (kinks and tips); the first segment of a symmetric surface whose
//!   first section lies on y = 0 clusters only at its outer end, t_i = sin(π i/(2 n_k)), as the
//!   half-span cosine of a planform (the root is no edge of the mirrored surface);
//! - roll of a column: φ_k inside segment k; at an interior section the bisecting plane
//!   φ = (φ_{k−1} + φ_k)/2 (taken the short way round); at the first section of a symmetric
//!   surface lying on y = 0, φ = 0, the bisector of the segment and its mirror image, so that
//!   the root column stays on the symmetry plane;
//! - the vertex at chord fraction ξ of a column with leading edge P, chord c, twist θ, roll φ:
//!   x' = (ξ − a) c, z' = z_c(ξ) c (a the twist axis), rotated nose up by θ about the spanwise
//!   axis through the twist-axis point: x'' = x' cos θ + z' sin θ, z'' = −x' sin θ + z' cos θ,
//!   placed at P + (a c + x'') x̂ + z'' ẑ_φ with ẑ_φ = R_x(φ) ẑ = (0, −sin φ, cos φ); for φ = 0 the
//!   construction of [`crate::SurfaceDefinition::build`];
//! - u of a column: its arc length along the leading-edge polyline in the y–z plane over the
//!   total (0 at the first section, 1 at the last).
//!
//! Reference values ([`SectionedDefinition::planform_area`], [`SectionedDefinition::span`],
//! [`SectionedDefinition::mean_aerodynamic_chord`]) are measured in the y–z plane along the
//! leading-edge polyline, so a fin's area is its side area; a symmetric surface counts both
//! halves.

use std::f64::consts::PI;

use flexaero_core::Vec3;

use crate::{
    Airfoil, GeomError, LiftingSurface, Spacing, SpanSection, SurfaceGeometry, SurfaceMesh,
    chordwise_stations,
};

/// Largest accepted number of sections.
const MAX_SECTIONS: usize = 1000;
/// Largest accepted number of spanwise vertex columns (as for planforms).
const MAX_SPAN_NODES: usize = 100_000;
/// Largest accepted number of chordwise vertex rows (as for planforms).
const MAX_CHORD_NODES: usize = 10_000;
/// Largest accepted number of mesh vertices (as for planforms).
const MAX_VERTICES: usize = 10_000_000;

/// One defining section of a [`SectionedDefinition`].
#[derive(Debug, Clone, PartialEq)]
pub struct SectionSpec {
    /// Leading-edge point of the untwisted section \[m\], global frame; the section twists
    /// about the point at chord fraction `twist_axis` behind it.
    pub leading_edge: Vec3,
    /// Chord c \[m\], > 0.
    pub chord: f64,
    /// Twist θ \[rad\], nose up positive (a rotation about the section's spanwise axis),
    /// (−45°, 45°).
    pub twist: f64,
    /// The section's airfoil; between two sections camber and thickness interpolate linearly.
    pub airfoil: Airfoil,
}

/// A lifting surface described by a list of sections (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct SectionedDefinition {
    /// Name of the surface, copied into the mesh (e.g. "fin").
    pub name: String,
    /// The defining sections, in mesh-column order (increasing y for a wing), ≥ 2.
    pub sections: Vec<SectionSpec>,
    /// Spanwise vertex columns on the modelled surface, all segments together (interior
    /// sections shared), [sections, 100000].
    pub n_span_nodes: usize,
    /// Chordwise vertex rows, [2, 10000].
    pub n_chord_nodes: usize,
    /// Spanwise node distribution within each segment.
    pub span_spacing: Spacing,
    /// Chordwise node distribution; `Cosine` clusters nodes at the leading and trailing edges.
    pub chord_spacing: Spacing,
    /// True: the surface is mirrored about y = 0 (every section must then have y ≥ 0).
    pub symmetric: bool,
    /// Chord fraction a about which sections twist, [0, 1] (usually 0.25).
    pub twist_axis: f64,
}

/// One mesh column of a sectioned surface: where it lies and what it interpolates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Column {
    /// Segment index k (sections k and k + 1).
    segment: usize,
    /// Segment parameter t ∈ [0, 1].
    t: f64,
    /// Untwisted leading edge \[m\].
    leading_edge: Vec3,
    /// Chord \[m\].
    chord: f64,
    /// Twist \[rad\].
    twist: f64,
    /// Roll \[rad\].
    roll: f64,
    /// Arc-length fraction u.
    u: f64,
}

/// `Err(OutOfRange)` unless `ok` (written so that NaN fails).
fn check(ok: bool, name: &'static str, value: f64, range: &'static str) -> Result<(), GeomError> {
    if ok {
        Ok(())
    } else {
        Err(GeomError::OutOfRange { name, value, range })
    }
}

/// (1 − t) a + t b: exactly a at t = 0 and b at t = 1.
#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    (1.0 - t) * a + t * b
}

/// a wrapped to (−π, π].
fn wrap_angle(a: f64) -> f64 {
    let mut w = a % (2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    } else if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// Bisector of two angles, taken the short way round: (a + b)/2 when |b − a| ≤ π.
fn mean_angle(a: f64, b: f64) -> f64 {
    if (b - a).abs() <= PI {
        0.5 * (a + b)
    } else {
        wrap_angle(a + 0.5 * wrap_angle(b - a))
    }
}

impl SectionedDefinition {
    /// Segment lengths L_k = √(Δy² + Δz²) \[m\] in the y–z plane.
    fn segment_lengths(&self) -> Vec<f64> {
        self.sections
            .windows(2)
            .map(|w| {
                let d = w[1].leading_edge - w[0].leading_edge;
                d.y.hypot(d.z)
            })
            .collect()
    }

    /// Segment rolls φ_k = atan2(Δz, Δy) \[rad\].
    fn segment_rolls(&self) -> Vec<f64> {
        self.sections
            .windows(2)
            .map(|w| {
                let d = w[1].leading_edge - w[0].leading_edge;
                d.z.atan2(d.y)
            })
            .collect()
    }

    /// Whether the first section lies on the symmetry plane of a symmetric surface.
    fn root_on_symmetry_plane(&self) -> bool {
        self.symmetric
            && self
                .sections
                .first()
                .is_some_and(|s| s.leading_edge.y == 0.0)
    }

    /// Checks the sections and the mesh density; the error names the field (with the section
    /// or segment index in words where it applies), the value and the valid range.
    pub fn validate(&self) -> Result<(), GeomError> {
        let n = self.sections.len();
        check(
            (2..=MAX_SECTIONS).contains(&n),
            "sections (count)",
            n as f64,
            "[2, 1000] sections",
        )?;
        let deg45 = 45f64.to_radians();
        for s in &self.sections {
            let p = s.leading_edge;
            check(
                p.x.is_finite(),
                "sections.leading_edge.x",
                p.x,
                "finite [m]",
            )?;
            check(
                p.y.is_finite(),
                "sections.leading_edge.y",
                p.y,
                "finite [m]",
            )?;
            check(
                p.z.is_finite(),
                "sections.leading_edge.z",
                p.z,
                "finite [m]",
            )?;
            check(
                s.chord.is_finite() && s.chord > 0.0,
                "sections.chord",
                s.chord,
                "(0, inf) m",
            )?;
            check(
                s.twist > -deg45 && s.twist < deg45,
                "sections.twist",
                s.twist,
                "(-45 deg, 45 deg) = (-0.7854, 0.7854) rad",
            )?;
            if self.symmetric {
                check(
                    p.y >= 0.0,
                    "sections.leading_edge.y",
                    p.y,
                    "[0, inf) m for a symmetric surface (mirrored about y = 0)",
                )?;
            }
        }
        for w in self.sections.windows(2) {
            let d = w[1].leading_edge - w[0].leading_edge;
            check(
                d.norm() > 0.0,
                "distance between consecutive sections' leading edges",
                d.norm(),
                "(0, inf) m: consecutive sections must not coincide",
            )?;
            check(
                d.y.hypot(d.z) > 1e-9 * d.norm(),
                "segment length in the y-z plane",
                d.y.hypot(d.z),
                "(0, inf) m: a segment must not run along x only",
            )?;
        }
        let n_segments = n - 1;
        if self.n_span_nodes < n_segments + 1 || self.n_span_nodes > MAX_SPAN_NODES {
            return Err(GeomError::OutOfRange {
                name: "n_span_nodes",
                value: self.n_span_nodes as f64,
                range: "[number of sections, 100000]: at least two columns per segment, \
                        interior sections shared",
            });
        }
        check(
            (2..=MAX_CHORD_NODES).contains(&self.n_chord_nodes),
            "n_chord_nodes",
            self.n_chord_nodes as f64,
            "[2, 10000]",
        )?;
        check(
            self.n_span_nodes * self.n_chord_nodes <= MAX_VERTICES,
            "n_span_nodes * n_chord_nodes",
            (self.n_span_nodes * self.n_chord_nodes) as f64,
            "[4, 10000000] vertices",
        )?;
        check(
            (0.0..=1.0).contains(&self.twist_axis),
            "twist_axis",
            self.twist_axis,
            "[0, 1] (chord fraction)",
        )?;
        Ok(())
    }

    /// Panels per segment: n_k ≥ 1 with Σ n_k = n_span_nodes − 1, in proportion to the segment
    /// lengths L_k (largest-remainder rounding of (n_span_nodes − 1) L_k / ΣL; ties go to the
    /// earlier segment). Meaningful for a validated definition.
    pub fn panels_per_segment(&self) -> Vec<usize> {
        let lengths = self.segment_lengths();
        let total: f64 = lengths.iter().sum();
        let n_panels = self.n_span_nodes.saturating_sub(1);
        let ideal: Vec<f64> = lengths
            .iter()
            .map(|l| n_panels as f64 * l / total)
            .collect();
        let mut n: Vec<usize> = ideal.iter().map(|x| (x.floor() as usize).max(1)).collect();
        // Add panels where the ideal count is furthest above the current one, remove where it
        // is furthest below (never below one panel).
        while n.iter().sum::<usize>() < n_panels {
            let k = (0..n.len())
                .max_by(|&a, &b| {
                    (ideal[a] - n[a] as f64)
                        .total_cmp(&(ideal[b] - n[b] as f64))
                        .then(b.cmp(&a))
                })
                .unwrap_or(0);
            n[k] += 1;
        }
        while n.iter().sum::<usize>() > n_panels {
            let Some(k) = (0..n.len()).filter(|&k| n[k] > 1).min_by(|&a, &b| {
                (ideal[a] - n[a] as f64)
                    .total_cmp(&(ideal[b] - n[b] as f64))
                    .then(a.cmp(&b))
            }) else {
                break;
            };
            n[k] -= 1;
        }
        n
    }

    /// Stations t_i, i = 0..=n, of a segment of n panels (see the module documentation).
    fn segment_stations(&self, n: usize, half_cosine: bool) -> Vec<f64> {
        let m = n as f64;
        (0..=n)
            .map(|i| {
                if i == n {
                    return 1.0;
                }
                let x = i as f64;
                match (self.span_spacing, half_cosine) {
                    (Spacing::Uniform, _) => x / m,
                    (Spacing::Cosine, true) => (0.5 * PI * x / m).sin(),
                    (Spacing::Cosine, false) => {
                        let s = (0.5 * PI * x / m).sin();
                        s * s
                    }
                }
            })
            .collect()
    }

    /// The mesh columns in order (see the module documentation).
    fn columns(&self) -> Vec<Column> {
        let lengths = self.segment_lengths();
        let rolls = self.segment_rolls();
        let total: f64 = lengths.iter().sum();
        let panels = self.panels_per_segment();
        let n_seg = panels.len();
        let mut columns = Vec::with_capacity(self.n_span_nodes);
        let mut arc = 0.0;
        for (k, &n_k) in panels.iter().enumerate() {
            let (a, b) = (&self.sections[k], &self.sections[k + 1]);
            let stations = self.segment_stations(n_k, k == 0 && self.root_on_symmetry_plane());
            let first = if k == 0 { 0 } else { 1 };
            for (i, &t) in stations.iter().enumerate().skip(first) {
                let roll = if i == 0 {
                    if self.root_on_symmetry_plane() {
                        0.0
                    } else {
                        rolls[0]
                    }
                } else if i == n_k && k + 1 < n_seg {
                    mean_angle(rolls[k], rolls[k + 1])
                } else {
                    rolls[k]
                };
                let leading_edge = if i == n_k {
                    b.leading_edge
                } else if i == 0 {
                    a.leading_edge
                } else {
                    (1.0 - t) * a.leading_edge + t * b.leading_edge
                };
                let u = if i == n_k && k + 1 == n_seg {
                    1.0
                } else {
                    (arc + t * lengths[k]) / total
                };
                columns.push(Column {
                    segment: k,
                    t,
                    leading_edge,
                    chord: lerp(a.chord, b.chord, t),
                    twist: lerp(a.twist, b.twist, t),
                    roll,
                    u,
                });
            }
            arc += lengths[k];
        }
        columns
    }

    /// Builds the camber-surface mesh and the spanwise sections (after [`Self::validate`]).
    pub fn build(&self) -> Result<LiftingSurface, GeomError> {
        self.validate()?;
        let xi = chordwise_stations(self.n_chord_nodes, self.chord_spacing);
        let camber: Vec<Vec<f64>> = self
            .sections
            .iter()
            .map(|s| xi.iter().map(|&x| s.airfoil.camber(x)).collect())
            .collect();
        let columns = self.columns();
        let n_span = columns.len();
        let a = self.twist_axis;
        let mut vertices = vec![Vec3::zeros(); n_span * self.n_chord_nodes];
        let mut sections = Vec::with_capacity(n_span);
        for (j, col) in columns.iter().enumerate() {
            let (k, t, c) = (col.segment, col.t, col.chord);
            let (sin_t, cos_t) = col.twist.sin_cos();
            let (sin_r, cos_r) = col.roll.sin_cos();
            let p = col.leading_edge;
            for (i, &x_i) in xi.iter().enumerate() {
                let z_c = lerp(camber[k][i], camber[k + 1][i], t);
                let xp = (x_i - a) * c;
                let zp = z_c * c;
                let xpp = xp * cos_t + zp * sin_t;
                let zpp = -xp * sin_t + zp * cos_t;
                vertices[i * n_span + j] =
                    Vec3::new(p.x + a * c + xpp, p.y - sin_r * zpp, p.z + cos_r * zpp);
            }
            let (fa, fb) = (&self.sections[k].airfoil, &self.sections[k + 1].airfoil);
            sections.push(SpanSection {
                leading_edge: vertices[j],
                chord: c,
                twist: col.twist,
                roll: col.roll,
                u: col.u,
                thickness_to_chord: lerp(fa.thickness_to_chord(), fb.thickness_to_chord(), t),
                max_thickness_position: lerp(
                    fa.max_thickness_position(),
                    fb.max_thickness_position(),
                    t,
                ),
            });
        }
        Ok(LiftingSurface {
            definition: SurfaceGeometry::Sections(self.clone()),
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

    /// Half thickness ½ t̃(ξ_i) per unit chord at every vertex (i, j) of the mesh of
    /// [`Self::build`], t̃ the trailing-edge-closed thickness of [`crate::thick_wing`]
    /// interpolated linearly between the two airfoils of column j's segment; indexed like the
    /// mesh vertices.
    pub(crate) fn half_thickness(&self) -> Vec<f64> {
        let xi = chordwise_stations(self.n_chord_nodes, self.chord_spacing);
        let per_section: Vec<Vec<f64>> = self
            .sections
            .iter()
            .map(|s| crate::thick_wing::closed_half_thickness(&s.airfoil, &xi))
            .collect();
        let columns = self.columns();
        let n_span = columns.len();
        let mut out = vec![0.0; n_span * xi.len()];
        for (j, col) in columns.iter().enumerate() {
            for i in 0..xi.len() {
                out[i * n_span + j] = lerp(
                    per_section[col.segment][i],
                    per_section[col.segment + 1][i],
                    col.t,
                );
            }
        }
        out
    }

    /// Total length of the leading-edge polyline in the y–z plane \[m\] of the modelled part.
    fn polyline_length(&self) -> f64 {
        self.segment_lengths().iter().sum()
    }

    /// Span b \[m\]: the length of the leading-edge polyline in the y–z plane, ×2 when
    /// symmetric (for a flat wing the tip-to-tip span, for a fin its height).
    pub fn span(&self) -> f64 {
        let f = if self.symmetric { 2.0 } else { 1.0 };
        f * self.polyline_length()
    }

    /// Area S \[m²\] = Σ_k ½ (c_k + c_{k+1}) L_k, ×2 when symmetric: exact for the chord linear
    /// along each segment; a fin's side area, a V-tail's area in the planes of its panels.
    pub fn planform_area(&self) -> f64 {
        let f = if self.symmetric { 2.0 } else { 1.0 };
        let lengths = self.segment_lengths();
        f * self
            .sections
            .windows(2)
            .zip(&lengths)
            .map(|(w, l)| 0.5 * (w[0].chord + w[1].chord) * l)
            .sum::<f64>()
    }

    /// Mean aerodynamic chord c̄ \[m\] = ∫c² ds / ∫c ds along the polyline, with
    /// ∫c² ds = Σ L_k (c_k² + c_k c_{k+1} + c_{k+1}²)/3 and ∫c ds = Σ L_k (c_k + c_{k+1})/2
    /// (exact for the chord linear along each segment).
    pub fn mean_aerodynamic_chord(&self) -> f64 {
        let lengths = self.segment_lengths();
        let (mut c2, mut c1) = (0.0, 0.0);
        for (w, l) in self.sections.windows(2).zip(&lengths) {
            let (a, b) = (w[0].chord, w[1].chord);
            c2 += l * (a * a + a * b + b * b) / 3.0;
            c1 += l * 0.5 * (a + b);
        }
        c2 / c1
    }

    /// Aspect ratio AR = b²/S.
    pub fn aspect_ratio(&self) -> f64 {
        let b = self.span();
        b * b / self.planform_area()
    }

    /// The airfoil every section shares, or `None` when they differ.
    pub fn common_airfoil(&self) -> Option<&Airfoil> {
        let first = &self.sections.first()?.airfoil;
        self.sections
            .iter()
            .all(|s| s.airfoil == *first)
            .then_some(first)
    }
}

#[cfg(test)]
mod tests;
