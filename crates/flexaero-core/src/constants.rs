//! Physical constants used across flexaero (SI units).

/// Standard acceleration of gravity g₀ = 9.806 65 m/s² (3rd CGPM, 1901; the value of the
/// U.S. Standard Atmosphere 1976). The one definition in flexaero: the atmosphere, the
/// structural weight and every study use it.
pub const STANDARD_GRAVITY: f64 = 9.806_65;
