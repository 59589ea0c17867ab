//! The thin-walled single-cell composite box beam: section stiffness with bending–twist and
//! extension–twist couplings from the wall laminates.
//!
//! Theory: the classical closed-section model of V. Berdichevsky, E. Armanios and A. Badir,
//! "Theory of anisotropic thin-walled closed-cross-section beams", *Composites Engineering*
//! 2(5–7), 411–432, 1992 (also E. A. Armanios and A. M. Badir, "Free vibration analysis of
//! anisotropic thin-walled closed-section beams", AIAA J. 33(10), 1995). Each wall is a
//! membrane with its hoop stress resultant N_ss = 0, which condenses its in-plane stiffness A
//! (contour frame: x along the beam, s along the contour) to
//! ```text
//! N_xx = Ā ε_xx + B̄ γ_xs,  N_xs = B̄ ε_xx + C̄ γ_xs,
//! Ā = A11 − A12²/A22,  B̄ = A16 − A12 A26/A22,  C̄ = A66 − A26²/A22.
//! ```
//! The shear flow q = N_xs is constant around the cell (no warping restraint, no transverse
//! shear), and compatibility ∮ γ_xs ds = 2 A_e κ_x (Bredt–Batho) fixes it:
//! q = (2 A_e κ_x + ∮ (B̄/C̄) ε ds) / ∮ ds/C̄, with ε(s) = ε₀ + z κ_y − y κ_z. Then
//! N_xx = (Ā − B̄²/C̄) ε + (B̄/C̄) q, T = 2 A_e q, (N, M_y, M_z) = ∮ N_xx (1, z, −y) ds, so with
//! g = (1, z, −y), w = ∮ (B̄/C̄) g ds and Σ = ∮ ds/C̄ the 4×4 stiffness is
//! ```text
//! S_bb = ∮ (Ā − B̄²/C̄) g gᵀ ds + w wᵀ/Σ,  S_b,twist = 2 A_e w/Σ,  GJ = 4 A_e²/Σ.
//! ```
//! For isotropic walls B̄ = 0, Ā = E t, C̄ = G t: EI = E ∮ t z² ds and the Bredt–Batho
//! GJ = 4 A_e² G/∮ ds/t. An optional foam core adds its solid-rectangle EA, EI and
//! Saint-Venant GJ in parallel (the core and the cell twist together; the shear coupling at
//! their interface is neglected).
//!
//! Section frame: the element's local (y, z); for a wing spar along global +y with
//! orientation (0, 0, 1) local y points upstream (toward the leading edge) and z up. The box is
//! centred on the beam axis; walls lie on the mid-line rectangle of width `width` (between the
//! spar mid-planes) and height `height` (between the skin mid-surfaces). The contour runs
//! counter-clockwise seen from +x: bottom skin (s = +y), front spar at y = +b/2 (s = +z), top
//! skin (s = −y), rear spar at y = −b/2 (s = −z).
//!
//! Wall strains, ply stresses and first-ply failure of the box: [`strain`]
//! ([`BoxBeamSection::wall_strains`], [`BoxBeamSection::failure_index`],
//! [`box_element_failure`]).

pub mod strain;

pub use strain::{BoxFailure, BoxStrength, BoxWall, WallStrain, WallStrength, box_element_failure};

use crate::StructError;
use crate::beam::CoupledSectionStiffness;
use crate::laminate::{Laminate, MaterialInvariants, a_from_lamination_parameters};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// The membrane stiffness of one wall in its own frame (x along the beam, s along the contour
/// or, for the helpers, the laminate's own x–y frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLaminate {
    /// In-plane stiffness A \[N/m\], Voigt order (xx, ss, xs).
    pub a: Matrix3<f64>,
    /// Wall thickness \[m\], > 0 (for the mass and the report; the stiffness is in `a`).
    pub thickness: f64,
    /// Mass per unit wall area \[kg/m²\], ≥ 0.
    pub areal_mass: f64,
}

impl WallLaminate {
    /// From a stacking sequence by classical lamination theory ([`Laminate::abd`]); the ply
    /// angles are measured from the beam axis x toward the wall's s direction.
    pub fn from_laminate(laminate: &Laminate) -> Self {
        Self {
            a: laminate.abd().a,
            thickness: laminate.thickness(),
            areal_mass: laminate.areal_mass(),
        }
    }

    /// From in-plane lamination parameters V1..V4 (plain inputs, A linear in them:
    /// A = h (Γ0 + Σ Vᵢ Γᵢ), Tsai & Pagano 1968) for thickness `h` \[m\] and ply density
    /// `density` \[kg/m³\].
    pub fn from_lamination_parameters(
        invariants: &MaterialInvariants,
        h: f64,
        v: &[f64; 4],
        density: f64,
    ) -> Self {
        Self {
            a: a_from_lamination_parameters(invariants, h, v),
            thickness: h,
            areal_mass: density * h,
        }
    }

    /// An isotropic wall: with N_ss = 0 only E and G matter, so A = diag(E t, E t, G t) gives
    /// Ā = E t, B̄ = 0, C̄ = G t exactly.
    pub fn isotropic(
        youngs_modulus: f64,
        shear_modulus: f64,
        density: f64,
        thickness: f64,
    ) -> Self {
        let (et, gt) = (youngs_modulus * thickness, shear_modulus * thickness);
        Self {
            a: Matrix3::new(et, 0.0, 0.0, 0.0, et, 0.0, 0.0, 0.0, gt),
            thickness,
            areal_mass: density * thickness,
        }
    }

    /// The same wall with its s axis reversed (θ → −θ): A16 and A26 change sign.
    pub fn mirrored(&self) -> Self {
        let mut a = self.a;
        for (i, j) in [(0, 2), (2, 0), (1, 2), (2, 1)] {
            a[(i, j)] = -a[(i, j)];
        }
        Self { a, ..*self }
    }

    /// (Ā, B̄, C̄) of the N_ss = 0 condensation (module docs) \[N/m\].
    pub fn reduced_membrane(&self) -> (f64, f64, f64) {
        let a = &self.a;
        let a22 = a[(1, 1)];
        (
            a[(0, 0)] - a[(0, 1)] * a[(0, 1)] / a22,
            a[(0, 2)] - a[(0, 1)] * a[(1, 2)] / a22,
            a[(2, 2)] - a[(1, 2)] * a[(1, 2)] / a22,
        )
    }

    fn validate(&self, name: &'static str) -> Result<(), StructError> {
        if let Some(&value) = self.a.iter().find(|v| !v.is_finite()) {
            return Err(StructError::OutOfRange {
                name,
                value,
                range: "finite membrane stiffness entries",
                element: None,
            });
        }
        if !(self.thickness.is_finite() && self.thickness > 0.0) {
            return Err(StructError::OutOfRange {
                name: "wall thickness [m]",
                value: self.thickness,
                range: "finite and > 0",
                element: None,
            });
        }
        if !(self.areal_mass.is_finite() && self.areal_mass >= 0.0) {
            return Err(StructError::OutOfRange {
                name: "wall areal mass [kg/m^2]",
                value: self.areal_mass,
                range: "finite and >= 0",
                element: None,
            });
        }
        let (ab, bb, cb) = if self.a[(1, 1)] > 0.0 {
            self.reduced_membrane()
        } else {
            (f64::NAN, 0.0, f64::NAN)
        };
        let axial = ab - bb * bb / cb;
        if !(cb > 0.0 && axial > 0.0) {
            return Err(StructError::OutOfRange {
                name,
                value: if cb > 0.0 { axial } else { cb },
                range: "a positive-definite membrane stiffness (A22 > 0, C > 0, A - B^2/C > 0)",
                element: None,
            });
        }
        Ok(())
    }
}

/// An isotropic foam core filling the cell (E, G \[Pa\] > 0, density \[kg/m³\] ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoamCore {
    /// Young's modulus \[Pa\].
    pub youngs_modulus: f64,
    /// Shear modulus \[Pa\].
    pub shear_modulus: f64,
    /// Density \[kg/m³\].
    pub density: f64,
}

/// A single-cell rectangular box: four walls and an optional core (module docs for the
/// theory and frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxBeamSection {
    /// Width b between the spar mid-planes, along local y \[m\], > 0.
    pub width: f64,
    /// Height h between the skin mid-surfaces, along local z \[m\], > 0.
    pub height: f64,
    /// Upper skin (z = +h/2), A in its contour frame (s = −y).
    pub top: WallLaminate,
    /// Lower skin (z = −h/2), A in its contour frame (s = +y).
    pub bottom: WallLaminate,
    /// Front spar (y = +b/2), A in its contour frame (s = +z).
    pub front: WallLaminate,
    /// Rear spar (y = −b/2), A in its contour frame (s = −z).
    pub rear: WallLaminate,
    /// Optional foam core filling the b × h mid-line rectangle.
    pub core: Option<FoamCore>,
}

impl BoxBeamSection {
    /// A circumferentially asymmetric stiffness (CAS) box: the same `skin` laminate top and
    /// bottom with mirrored normals, i.e. the same fibre direction seen from above. `skin` is
    /// given in the top-view frame (ply angle from the beam axis x toward local +y, the
    /// leading edge); the bottom skin's contour s = +y takes it as is, the top skin's s = −y
    /// takes it mirrored. Each skin alone is uncoupled in bending–twist, the box is coupled:
    /// K_bt = 2 A_e b h B̄_top / (C̄ Σ) < 0 (wash-out under upward bending) when the skin fibres
    /// point forward (toward +y) from the span axis. `spar` is given in the side view from +y
    /// (angle from x toward +z); front takes it as is, rear mirrored.
    pub fn cas(
        width: f64,
        height: f64,
        skin: WallLaminate,
        spar: WallLaminate,
        core: Option<FoamCore>,
    ) -> Self {
        Self {
            width,
            height,
            top: skin.mirrored(),
            bottom: skin,
            front: spar,
            rear: spar.mirrored(),
            core,
        }
    }

    /// A circumferentially uniform stiffness (CUS) box: the same laminate in every wall's
    /// contour frame (B̄ of one sign all round), which couples extension and twist.
    pub fn cus(width: f64, height: f64, skin: WallLaminate, spar: WallLaminate) -> Self {
        Self {
            width,
            height,
            top: skin,
            bottom: skin,
            front: spar,
            rear: spar,
            core: None,
        }
    }

    /// The four walls with their end points in (y, z), in contour order.
    fn walls(&self) -> [(&WallLaminate, [f64; 2], [f64; 2]); 4] {
        let (y, z) = (0.5 * self.width, 0.5 * self.height);
        [
            (&self.bottom, [-y, -z], [y, -z]),
            (&self.front, [y, -z], [y, z]),
            (&self.top, [y, z], [-y, z]),
            (&self.rear, [-y, z], [-y, -z]),
        ]
    }

    /// Checks the dimensions, walls and core.
    pub fn validate(&self) -> Result<(), StructError> {
        for (name, value) in [
            ("box width [m]", self.width),
            ("box height [m]", self.height),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(StructError::OutOfRange {
                    name,
                    value,
                    range: "finite and > 0",
                    element: None,
                });
            }
        }
        self.top.validate("top skin membrane stiffness")?;
        self.bottom.validate("bottom skin membrane stiffness")?;
        self.front.validate("front spar membrane stiffness")?;
        self.rear.validate("rear spar membrane stiffness")?;
        if let Some(c) = &self.core {
            for (name, value) in [
                ("core youngs_modulus [Pa]", c.youngs_modulus),
                ("core shear_modulus [Pa]", c.shear_modulus),
            ] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(StructError::OutOfRange {
                        name,
                        value,
                        range: "finite and > 0",
                        element: None,
                    });
                }
            }
            if !(c.density.is_finite() && c.density >= 0.0) {
                return Err(StructError::OutOfRange {
                    name: "core density [kg/m^3]",
                    value: c.density,
                    range: "finite and >= 0",
                    element: None,
                });
            }
        }
        Ok(())
    }

    /// The enclosed (mid-line) area A_e = b h \[m²\].
    pub fn enclosed_area(&self) -> f64 {
        self.width * self.height
    }

    /// The coupled section stiffness S about the box centre in the element's local axes
    /// (module docs: Berdichevsky, Armanios & Badir 1992). Straight walls with constant
    /// stiffness integrate exactly: ∫ds = ℓ, ∫z ds = ℓ z̄, ∫z² ds = ℓ (z̄² + Δz²/12),
    /// ∫yz ds = ℓ (ȳ z̄ + Δy Δz/12).
    ///
    /// Errors: any [`BoxBeamSection::validate`] error.
    pub fn stiffness(&self) -> Result<CoupledSectionStiffness, StructError> {
        self.validate()?;
        let ae = self.enclosed_area();
        let mut s_bb = Matrix3::<f64>::zeros();
        let mut w = Vector3::<f64>::zeros();
        let mut sigma = 0.0;
        for (wall, p, q) in self.walls() {
            let (ab, bb, cb) = wall.reduced_membrane();
            let (dy, dz) = (q[0] - p[0], q[1] - p[1]);
            let l = dy.hypot(dz);
            let (ym, zm) = (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
            let int_g = Vector3::new(l, l * zm, -l * ym);
            let izz = l * (zm * zm + dz * dz / 12.0);
            let iyy = l * (ym * ym + dy * dy / 12.0);
            let iyz = l * (ym * zm + dy * dz / 12.0);
            let int_ggt = Matrix3::new(l, l * zm, -l * ym, l * zm, izz, -iyz, -l * ym, -iyz, iyy);
            s_bb += int_ggt * (ab - bb * bb / cb);
            w += int_g * (bb / cb);
            sigma += l / cb;
        }
        s_bb += w * w.transpose() / sigma;
        let s_bt = w * (2.0 * ae / sigma);
        let mut gj = 4.0 * ae * ae / sigma;
        if let Some(c) = &self.core {
            let (b, h) = (self.width, self.height);
            s_bb[(0, 0)] += c.youngs_modulus * b * h;
            s_bb[(1, 1)] += c.youngs_modulus * b * h.powi(3) / 12.0;
            s_bb[(2, 2)] += c.youngs_modulus * h * b.powi(3) / 12.0;
            gj += c.shear_modulus * rectangle_torsion_constant(b, h);
        }
        // Order (ε, κ_x, κ_y, κ_z): bending block indices 0, 2, 3; twist 1.
        let idx = [0usize, 2, 3];
        let mut s = nalgebra::Matrix4::<f64>::zeros();
        for (a, &i) in idx.iter().enumerate() {
            for (b, &j) in idx.iter().enumerate() {
                s[(i, j)] = s_bb[(a, b)];
            }
            s[(i, 1)] = s_bt[a];
            s[(1, i)] = s_bt[a];
        }
        s[(1, 1)] = gj;
        Ok(CoupledSectionStiffness { matrix: s })
    }

    /// Mass per unit length Σ (areal mass × wall length) + ρ_core b h \[kg/m\].
    pub fn mass_per_length(&self) -> f64 {
        let walls: f64 = self
            .walls()
            .iter()
            .map(|(w, p, q)| w.areal_mass * (q[0] - p[0]).hypot(q[1] - p[1]))
            .sum();
        walls
            + self
                .core
                .map_or(0.0, |c| c.density * self.width * self.height)
    }
}

impl BoxBeamSection {
    /// Polar mass moment of inertia per unit length about the box centre (the beam axis),
    /// Σ_walls (areal mass) ∫ (y² + z²) ds + ρ_core b h (b² + h²)/12 \[kg m\]; for a straight
    /// wall from p to q, ∫ |r|² ds = L (|p|² + p·q + |q|²)/3 (thin walls on their mid-lines).
    pub fn mass_moment_per_length(&self) -> f64 {
        let walls: f64 = self
            .walls()
            .iter()
            .map(|(w, p, q)| {
                let length = (q[0] - p[0]).hypot(q[1] - p[1]);
                let pp = p[0] * p[0] + p[1] * p[1];
                let qq = q[0] * q[0] + q[1] * q[1];
                let pq = p[0] * q[0] + p[1] * q[1];
                w.areal_mass * length * (pp + pq + qq) / 3.0
            })
            .sum();
        let (b, h) = (self.width, self.height);
        walls
            + self
                .core
                .map_or(0.0, |c| c.density * b * h * (b * b + h * h) / 12.0)
    }
}

/// Saint-Venant torsion constant of a solid a × b rectangle (a ≥ b after sorting),
/// J = (a b³/3) [1 − (192 b/(π⁵ a)) Σ_{n odd} tanh(nπa/(2b))/n⁵] \[m⁴\]
/// (S. P. Timoshenko and J. N. Goodier, *Theory of Elasticity*, 3rd ed., 1970, §109); the
/// series is summed to n = 999 (remainder below 1/(8·999⁴) ≈ 1.3e-13).
pub fn rectangle_torsion_constant(a: f64, b: f64) -> f64 {
    let (a, b) = if a >= b { (a, b) } else { (b, a) };
    let sum: f64 = (0..500)
        .map(|k| {
            let n = (2 * k + 1) as f64;
            (n * PI * a / (2.0 * b)).tanh() / n.powi(5)
        })
        .sum();
    a * b.powi(3) / 3.0 * (1.0 - 192.0 * b / (PI.powi(5) * a) * sum)
}

#[cfg(test)]
mod tests;
