//! The standard atmosphere: U.S. Standard Atmosphere 1976 (identical to the ICAO standard
//! atmosphere below 32 km), with Sutherland's law for the dynamic viscosity.
//!
//! Source: *U.S. Standard Atmosphere, 1976*, NOAA-S/T 76-1562, U.S. Government Printing Office,
//! Washington D.C., 1976 — Table 4 (base values of the layers), eqs. 18 (geopotential
//! altitude), 23 and 33a/33b (temperature and pressure in gradient and isothermal layers),
//! 42 (density), 50 (speed of sound) and 51 (Sutherland's viscosity).

use crate::CoreError;
use crate::constants::STANDARD_GRAVITY as G0;
/// Specific gas constant of air R = R*/M₀ [J/(kg·K)] (R* = 8314.32 J/(kmol·K), M₀ = 28.9644 kg/kmol).
pub const R_AIR: f64 = 8314.32 / 28.9644;
/// Ratio of specific heats of air γ [-].
pub const GAMMA: f64 = 1.4;
/// Effective Earth radius r₀ used for geopotential altitude [m].
pub const EARTH_RADIUS: f64 = 6_356_766.0;
/// Sutherland's constant β_S [kg/(m·s·K^½)].
pub const SUTHERLAND_BETA: f64 = 1.458e-6;
/// Sutherland's temperature S [K].
pub const SUTHERLAND_S: f64 = 110.4;

/// Highest geometric altitude the model covers [m] (top of the third layer, 32 km geopotential).
pub const MAX_ALTITUDE: f64 = 32_161.9;
/// Lowest geometric altitude the model covers [m].
pub const MIN_ALTITUDE: f64 = -2_000.0;

/// Layers of the 1976 atmosphere: (base geopotential altitude [m'], base temperature [K],
/// lapse rate [K/m']).
const LAYERS: [(f64, f64, f64); 3] = [
    (0.0, 288.15, -0.0065),
    (11_000.0, 216.65, 0.0),
    (20_000.0, 216.65, 0.001),
];
/// Sea-level pressure [Pa].
const P0: f64 = 101_325.0;

/// The state of the standard atmosphere at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereState {
    /// Geometric altitude above mean sea level [m].
    pub altitude: f64,
    /// Static temperature T [K].
    pub temperature: f64,
    /// Static pressure p [Pa].
    pub pressure: f64,
    /// Density ρ = p/(R T) [kg/m³].
    pub density: f64,
    /// Speed of sound a = √(γ R T) [m/s].
    pub speed_of_sound: f64,
    /// Dynamic viscosity μ = β_S T^{3/2}/(T + S) (Sutherland) [Pa·s].
    pub dynamic_viscosity: f64,
}

impl AtmosphereState {
    /// Kinematic viscosity ν = μ/ρ [m²/s].
    pub fn kinematic_viscosity(&self) -> f64 {
        self.dynamic_viscosity / self.density
    }
}

/// The standard atmosphere at a geometric altitude `altitude` [m], valid from −2 km to 32 km.
///
/// Geopotential altitude H = r₀ z/(r₀ + z) (eq. 18); in a layer with lapse rate L:
/// T = T_b + L (H − H_b), p = p_b (T_b/T)^{g₀/(R L)} (eq. 33a), or, where L = 0,
/// p = p_b exp(−g₀ (H − H_b)/(R T_b)) (eq. 33b).
pub fn standard_atmosphere(altitude: f64) -> Result<AtmosphereState, CoreError> {
    if !(MIN_ALTITUDE..=MAX_ALTITUDE).contains(&altitude) {
        return Err(CoreError::OutOfRange {
            name: "altitude_m",
            value: altitude,
            range: "[-2000, 32161] m (U.S. Standard Atmosphere 1976, first three layers)",
        });
    }
    let h = EARTH_RADIUS * altitude / (EARTH_RADIUS + altitude);
    let mut p_base = P0;
    let mut layer = LAYERS[0];
    for (k, &(h_b, t_b, lapse)) in LAYERS.iter().enumerate() {
        layer = (h_b, t_b, lapse);
        let top = LAYERS.get(k + 1).map_or(f64::INFINITY, |l| l.0);
        if h < top {
            break;
        }
        p_base = layer_pressure(p_base, t_b, lapse, top - h_b);
    }
    let (h_b, t_b, lapse) = layer;
    let temperature = t_b + lapse * (h - h_b);
    let pressure = layer_pressure(p_base, t_b, lapse, h - h_b);
    Ok(AtmosphereState {
        altitude,
        temperature,
        pressure,
        density: pressure / (R_AIR * temperature),
        speed_of_sound: (GAMMA * R_AIR * temperature).sqrt(),
        dynamic_viscosity: sutherland_viscosity(temperature),
    })
}

/// Pressure at a geopotential height `dh` above the base of a layer (eqs. 33a/33b).
fn layer_pressure(p_base: f64, t_base: f64, lapse: f64, dh: f64) -> f64 {
    if lapse == 0.0 {
        p_base * (-G0 * dh / (R_AIR * t_base)).exp()
    } else {
        p_base * (t_base / (t_base + lapse * dh)).powf(G0 / (R_AIR * lapse))
    }
}

/// Sutherland's law μ = β_S T^{3/2}/(T + S) [Pa·s] (1976 standard, eq. 51).
pub fn sutherland_viscosity(temperature: f64) -> f64 {
    SUTHERLAND_BETA * temperature.powf(1.5) / (temperature + SUTHERLAND_S)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tabulated values of the U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562, Table I,
    /// geometric altitude): (z [m], T [K], p [Pa], ρ [kg/m³], a [m/s], μ [Pa·s]).
    const TABLE: [(f64, f64, f64, f64, f64, f64); 6] = [
        (0.0, 288.150, 101_325.0, 1.2250, 340.29, 1.7894e-5),
        (1_000.0, 281.651, 89_876.0, 1.1117, 336.43, 1.7579e-5),
        (5_000.0, 255.676, 54_048.0, 0.73643, 320.55, 1.6282e-5),
        (10_000.0, 223.252, 26_500.0, 0.41351, 299.53, 1.4577e-5),
        (15_000.0, 216.650, 12_111.0, 0.19476, 295.07, 1.4216e-5),
        (20_000.0, 216.650, 5_529.3, 0.088_910, 295.07, 1.4216e-5),
    ];

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn matches_1976_table_to_its_printed_digits() {
        for &(z, t, p, rho, a, mu) in &TABLE {
            let s = standard_atmosphere(z).unwrap();
            // The table prints five significant figures: 1e-4 relative covers its rounding.
            assert!(
                rel(s.temperature, t) < 2e-5,
                "T at {z} m: {}",
                s.temperature
            );
            assert!(rel(s.pressure, p) < 1e-4, "p at {z} m: {}", s.pressure);
            assert!(rel(s.density, rho) < 1e-4, "rho at {z} m: {}", s.density);
            assert!(
                rel(s.speed_of_sound, a) < 5e-5,
                "a at {z} m: {}",
                s.speed_of_sound
            );
            assert!(rel(s.dynamic_viscosity, mu) < 2e-4, "mu at {z} m");
        }
    }

    #[test]
    fn pressure_is_continuous_across_layer_boundaries() {
        for h_geopotential in [11_000.0_f64, 20_000.0] {
            let z = EARTH_RADIUS * h_geopotential / (EARTH_RADIUS - h_geopotential);
            let below = standard_atmosphere(z - 1e-6).unwrap();
            let above = standard_atmosphere(z + 1e-6).unwrap();
            assert!(rel(below.pressure, above.pressure) < 1e-9);
            assert!(rel(below.temperature, above.temperature) < 1e-9);
        }
    }

    #[test]
    fn rejects_altitudes_outside_the_model() {
        for z in [-3_000.0, 40_000.0, f64::NAN] {
            let err = standard_atmosphere(z).unwrap_err();
            assert!(err.to_string().contains("altitude_m"), "{err}");
        }
    }
}
