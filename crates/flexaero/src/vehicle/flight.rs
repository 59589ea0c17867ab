//! The flight condition: a case's `[flight]` resolved against the standard atmosphere. It is
//! passed to every analysis, never stored in the vehicle, so one vehicle serves a polar, a
//! speed sweep or an optimisation over α and speed.

use flexaero_aero::FreeStream;
use flexaero_core::Vec3;
use flexaero_core::atmosphere::{AtmosphereState, standard_atmosphere};
use flexaero_core::constants::STANDARD_GRAVITY;
use flexaero_couple::StaticLoadCase;

use crate::FlexaeroError;
use crate::case::Flight;

/// Highest Mach number of the Prandtl–Glauert-corrected aerodynamic models.
pub const MAX_MACH: f64 = 0.7;

/// The flight condition resolved against the standard atmosphere.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightCondition {
    /// The free stream the aerodynamics sees.
    pub free_stream: FreeStream,
    /// Air properties at the flight altitude.
    pub atmosphere: AtmosphereState,
    /// True airspeed [m/s].
    pub speed: f64,
    /// Angle of attack [rad].
    pub alpha: f64,
    /// Sideslip [rad].
    pub beta: f64,
    /// Dynamic pressure q = ρV²/2 [Pa].
    pub dynamic_pressure: f64,
    /// Load factor on the structural weight [-].
    pub load_factor: f64,
}

impl FlightCondition {
    /// The condition of a case's `[flight]` table. Errors: an altitude outside the
    /// atmosphere's range, a Mach number at or above [`MAX_MACH`].
    pub fn from_case(f: &Flight) -> Result<Self, FlexaeroError> {
        let atmosphere =
            standard_atmosphere(f.altitude_m).map_err(|source| FlexaeroError::Atmosphere {
                key: "flight.altitude_m".into(),
                source,
            })?;
        Self::new(
            atmosphere,
            f.speed_m_s,
            f.alpha_deg.to_radians(),
            f.beta_deg.to_radians(),
            f.load_factor,
        )
    }

    /// The condition at `speed` [m/s], angle of attack `alpha` and sideslip `beta` [rad] in
    /// `atmosphere`, with the weight at `load_factor` g.
    pub fn new(
        atmosphere: AtmosphereState,
        speed: f64,
        alpha: f64,
        beta: f64,
        load_factor: f64,
    ) -> Result<Self, FlexaeroError> {
        let mach = speed / atmosphere.speed_of_sound;
        if !(mach < MAX_MACH) {
            return Err(FlexaeroError::OutOfRange {
                key: "flight.speed_m_s".into(),
                value: speed,
                range: format!(
                    "below {:.1} m/s (Mach {MAX_MACH} at {} m: the aerodynamic models are \
                     subsonic potential flow, with a Prandtl–Glauert correction valid only below \
                     it; Mach here {mach:.3})",
                    MAX_MACH * atmosphere.speed_of_sound,
                    atmosphere.altitude
                ),
            });
        }
        Ok(Self {
            free_stream: FreeStream::from_angles(speed, alpha, beta, atmosphere.density, mach),
            atmosphere,
            speed,
            alpha,
            beta,
            dynamic_pressure: 0.5 * atmosphere.density * speed * speed,
            load_factor,
        })
    }

    /// The same condition at another angle of attack [rad].
    pub fn at_alpha(&self, alpha: f64) -> Result<Self, FlexaeroError> {
        Self::new(
            self.atmosphere,
            self.speed,
            alpha,
            self.beta,
            self.load_factor,
        )
    }

    /// The same condition at another speed [m/s].
    pub fn at_speed(&self, speed: f64) -> Result<Self, FlexaeroError> {
        Self::new(
            self.atmosphere,
            speed,
            self.alpha,
            self.beta,
            self.load_factor,
        )
    }

    /// The acceleration of the structural weight, (0, 0, −n g₀) [m/s²] in the global frame.
    pub fn gravity(&self) -> Vec3 {
        Vec3::new(0.0, 0.0, -STANDARD_GRAVITY * self.load_factor)
    }

    /// The load case of a static coupled solution.
    pub fn load_case(&self) -> StaticLoadCase {
        StaticLoadCase {
            free_stream: self.free_stream,
            gravity: self.gravity(),
        }
    }
}
