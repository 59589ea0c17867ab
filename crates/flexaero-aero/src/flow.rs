//! Free-stream conditions and reference values for coefficients.

use flexaero_core::Vec3;

use crate::AeroError;

/// The undisturbed flow seen by the vehicle, in the global frame (x downstream, y starboard,
/// z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeStream {
    /// Free-stream velocity V∞ \[m/s\], global frame; the wake trails along it.
    pub velocity: Vec3,
    /// Air density ρ \[kg/m³\], > 0.
    pub density: f64,
    /// Free-stream Mach number M \[-\], 0 ≤ M < 0.7 for the Prandtl–Glauert correction.
    pub mach: f64,
}

impl FreeStream {
    /// Free stream from speed U \[m/s\], angle of attack α \[rad\] and sideslip β \[rad\]:
    /// V∞ = U (cos α cos β, −sin β, sin α cos β) with the body x axis pointing downstream
    /// (the wind-axis definition of Etkin & Reid, *Dynamics of Flight*, 3rd ed., 1996, §4.2,
    /// written in this crate's x-downstream, z-up frame).
    pub fn from_angles(speed: f64, alpha: f64, beta: f64, density: f64, mach: f64) -> Self {
        let velocity = flexaero_core::frames::free_stream_velocity(speed, alpha, beta);
        Self {
            velocity,
            density,
            mach,
        }
    }

    /// Free-stream speed |V∞| \[m/s\].
    pub fn speed(&self) -> f64 {
        self.velocity.norm()
    }

    /// Dynamic pressure q = ½ ρ |V∞|² \[Pa\].
    pub fn dynamic_pressure(&self) -> f64 {
        0.5 * self.density * self.velocity.norm_squared()
    }

    /// Wind axes (drag D̂ = V̂∞, lift L̂ = V̂∞ × ŷ normalised, side Ŝ = L̂ × D̂); lift is
    /// perpendicular to V∞ and to the y axis, positive up for a forward-flying vehicle.
    pub fn wind_axes(&self) -> WindAxes {
        let drag = self.velocity / self.velocity.norm();
        let lift_raw = drag.cross(&Vec3::y());
        let lift = if lift_raw.norm() > 1e-12 {
            lift_raw / lift_raw.norm()
        } else {
            Vec3::z()
        };
        let side = lift.cross(&drag);
        WindAxes { drag, lift, side }
    }

    /// Checks density, speed and Mach number: ρ > 0 finite, V∞ finite and non-zero,
    /// 0 ≤ M < 0.7 (Prandtl–Glauert is not valid beyond).
    pub fn validate(&self) -> Result<(), AeroError> {
        for (name, v) in [
            ("free-stream velocity x", self.velocity.x),
            ("free-stream velocity y", self.velocity.y),
            ("free-stream velocity z", self.velocity.z),
        ] {
            if !v.is_finite() {
                return Err(AeroError::OutOfRange {
                    quantity: name.to_string(),
                    value: v,
                    range: "finite [m/s]",
                });
            }
        }
        let speed = self.velocity.norm();
        if !(speed > 0.0) {
            return Err(AeroError::OutOfRange {
                quantity: "free-stream speed".to_string(),
                value: speed,
                range: "> 0 m/s",
            });
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(AeroError::OutOfRange {
                quantity: "density".to_string(),
                value: self.density,
                range: "> 0 kg/m^3, finite",
            });
        }
        if !(self.mach >= 0.0 && self.mach < 0.7) {
            return Err(AeroError::OutOfRange {
                quantity: "mach".to_string(),
                value: self.mach,
                range: "0 <= M < 0.7 (Prandtl-Glauert)",
            });
        }
        Ok(())
    }
}

/// Unit vectors of the wind axes in the global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindAxes {
    /// Along V∞ (drag direction).
    pub drag: Vec3,
    /// Perpendicular to V∞ and ŷ, positive up (lift direction).
    pub lift: Vec3,
    /// L̂ × D̂ (side-force direction, +y at zero sideslip).
    pub side: Vec3,
}

/// Reference quantities for force and moment coefficients (full vehicle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceValues {
    /// Reference area S_ref \[m²\] (full vehicle, both halves).
    pub area: f64,
    /// Reference chord c_ref \[m\] for the pitching moment.
    pub chord: f64,
    /// Reference span b_ref \[m\] for rolling and yawing moments.
    pub span: f64,
    /// Moment reference point \[m\], global frame.
    pub moment_point: Vec3,
}

impl ReferenceValues {
    /// Checks that area, chord and span are positive and finite.
    pub fn validate(&self) -> Result<(), AeroError> {
        for (quantity, value) in [
            ("area", self.area),
            ("chord", self.chord),
            ("span", self.span),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AeroError::InvalidReference { quantity, value });
            }
        }
        Ok(())
    }
}
