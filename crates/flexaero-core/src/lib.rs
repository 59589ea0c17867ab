//! Shared foundations of flexaero.
//!
//! - [`atmosphere`]: the ICAO / U.S. 1976 standard atmosphere (T, p, ρ, a, μ) from 0 to 32 km.
//! - [`constants`]: physical constants (standard gravity, the one definition of it).
//! - [`frames`]: the global aerodynamic frame, body, stability and wind axes and the one place
//!   their conversions live.
//! - [`bspline`]: clamped uniform B-splines that map design control points to spanwise
//!   distributions (twist, chord, spar thickness); the map is linear in the control points, so
//!   [`bspline::BSpline::basis_matrix`] is also its exact Jacobian.
//! - [`ks`]: Kreisselmeier–Steinhauser aggregation of many constraints into one, with its gradient.
//! - [`Vec3`]: the 3-vector used for every position, velocity, force and rotation, in the global
//!   frame (x downstream, y to starboard, z up) unless a doc comment says otherwise.
//!
//! Units are SI everywhere (m, s, kg, N, Pa, K, rad).

pub mod atmosphere;
pub mod bspline;
pub mod constants;
pub mod error;
pub mod frames;
pub mod ks;

pub use error::CoreError;

/// A 3-vector in the global frame (x downstream, y starboard, z up) [SI units of the quantity].
pub type Vec3 = nalgebra::Vector3<f64>;
