//! The reference frames and the one place their conversions live.
//!
//! - **Global (aerodynamic) frame** `g`: x downstream, y to starboard (the right wing), z up —
//!   the frame of the meshes, the structure and the aerodynamic models (OpenAeroStruct and the
//!   Nastran aero model use the same).
//! - **Body axes** `b` (flight mechanics): x forward, y to starboard, z down, origin at the
//!   reference point (B. Etkin and L. D. Reid, *Dynamics of Flight: Stability and Control*,
//!   3rd ed., Wiley, 1996, §4.2). For the vehicle at rest in the global frame the two differ by
//!   a half turn about y: v_b = diag(−1, 1, −1) v_g ([`global_to_body`]), a proper rotation,
//!   so moments transform like forces: a nose-up moment is +M_y in both, a right-wing-down
//!   roll is +L in body axes and −M_x in the global frame.
//! - **Stability axes** `s`: body axes turned about y_b by the angle of attack α, so that x_s is
//!   the projection of the flight velocity on the body's plane of symmetry:
//!   v_s = C_sb(α) v_b with C_sb = [[cos α, 0, sin α], [0, 1, 0], [−sin α, 0, cos α]]
//!   (Etkin & Reid §4.3).
//! - **Wind axes** `w`: stability axes turned about z_s by the sideslip β, x_w along the flight
//!   velocity: v_w = C_ws(β) v_s with C_ws = [[cos β, sin β, 0], [−sin β, cos β, 0], [0, 0, 1]].
//!
//! The flight velocity relative to the air in body axes is (u, v, w) = V (cos α cos β, sin β,
//! sin α cos β), α = atan(w/u), β = asin(v/V); the free stream the aerodynamic models see, the
//! air's velocity relative to the vehicle in the global frame, is therefore
//! V∞ = V (cos α cos β, −sin β, sin α cos β) ([`free_stream_velocity`]). Lift, drag and side
//! force are the negative wind-axis components of the aerodynamic force,
//! (−D, Y, −L) = C_wb F_b ([`wind_force_components`]).

use nalgebra::Matrix3;

use crate::Vec3;

/// A 3 × 3 direction-cosine matrix.
pub type Rotation = Matrix3<f64>;

/// C_bg: global (x downstream, z up) to body axes (x forward, z down), diag(−1, 1, −1).
pub fn global_to_body() -> Rotation {
    Matrix3::from_diagonal(&Vec3::new(-1.0, 1.0, -1.0))
}

/// C_gb = C_bgᵀ (= C_bg: the half turn is its own inverse).
pub fn body_to_global() -> Rotation {
    global_to_body()
}

/// C_sb(α): body to stability axes, a turn about y_b by the angle of attack α \[rad\].
pub fn body_to_stability(alpha: f64) -> Rotation {
    let (s, c) = alpha.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// C_ws(β): stability to wind axes, a turn about z_s by the sideslip β \[rad\].
pub fn stability_to_wind(beta: f64) -> Rotation {
    let (s, c) = beta.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// C_wb(α, β) = C_ws(β) C_sb(α): body to wind axes.
pub fn body_to_wind(alpha: f64, beta: f64) -> Rotation {
    stability_to_wind(beta) * body_to_stability(alpha)
}

/// C_wg(α, β) = C_wb C_bg: global to wind axes.
pub fn global_to_wind(alpha: f64, beta: f64) -> Rotation {
    body_to_wind(alpha, beta) * global_to_body()
}

/// C_sg(α) = C_sb C_bg: global to stability axes.
pub fn global_to_stability(alpha: f64) -> Rotation {
    body_to_stability(alpha) * global_to_body()
}

/// The flight velocity relative to the air in body axes, (u, v, w) = V (cos α cos β, sin β,
/// sin α cos β) \[m/s\].
pub fn flight_velocity_body(speed: f64, alpha: f64, beta: f64) -> Vec3 {
    speed
        * Vec3::new(
            alpha.cos() * beta.cos(),
            beta.sin(),
            alpha.sin() * beta.cos(),
        )
}

/// The free stream in the global frame, V∞ = −C_gb (u, v, w) = V (cos α cos β, −sin β,
/// sin α cos β) \[m/s\].
pub fn free_stream_velocity(speed: f64, alpha: f64, beta: f64) -> Vec3 {
    -(body_to_global() * flight_velocity_body(speed, alpha, beta))
}

/// Angle of attack and sideslip \[rad\] of the flight velocity (u, v, w) in body axes:
/// α = atan2(w, u), β = asin(v/|V|).
pub fn flow_angles(flight_velocity_body: &Vec3) -> (f64, f64) {
    let v = flight_velocity_body;
    (v.z.atan2(v.x), (v.y / v.norm()).asin())
}

/// Drag, side force and lift \[N\] of the aerodynamic force `force_global` (global frame):
/// (−D, Y, −L) = C_wg F, so D = −F_xw, Y = F_yw, L = −F_zw.
pub fn wind_force_components(force_global: &Vec3, alpha: f64, beta: f64) -> (f64, f64, f64) {
    let f = global_to_wind(alpha, beta) * force_global;
    (-f.x, f.y, -f.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_close(a: &Vec3, b: &Vec3, tol: f64) {
        assert!((a - b).norm() <= tol, "{a:?} vs {b:?}");
    }

    fn is_rotation(r: &Rotation) -> bool {
        (r * r.transpose() - Matrix3::identity()).norm() < 1e-14
            && (r.determinant() - 1.0).abs() < 1e-14
    }

    #[test]
    fn every_conversion_is_a_proper_rotation() {
        for (a, b) in [(0.0, 0.0), (0.3, -0.2), (-1.1, 0.7)] {
            for r in [
                global_to_body(),
                body_to_stability(a),
                stability_to_wind(b),
                body_to_wind(a, b),
                global_to_wind(a, b),
                global_to_stability(a),
            ] {
                assert!(is_rotation(&r), "{r}");
            }
        }
    }

    #[test]
    fn body_axes_point_forward_right_and_down() {
        let c = global_to_body();
        // Upstream (−x global) is forward (+x body); up (+z global) is −z body; starboard stays.
        assert_close(&(c * Vec3::new(-1.0, 0.0, 0.0)), &Vec3::x(), 0.0);
        assert_close(&(c * Vec3::z()), &-Vec3::z(), 0.0);
        assert_close(&(c * Vec3::y()), &Vec3::y(), 0.0);
        assert_close(
            &(body_to_global() * (c * Vec3::new(0.3, -2.0, 5.0))),
            &Vec3::new(0.3, -2.0, 5.0),
            0.0,
        );
    }

    #[test]
    fn the_flight_velocity_lies_along_x_of_the_wind_axes() {
        for (a, b) in [(0.1, 0.0), (0.2, 0.15), (-0.4, -0.3)] {
            let v = flight_velocity_body(30.0, a, b);
            assert_close(&(body_to_wind(a, b) * v), &Vec3::new(30.0, 0.0, 0.0), 1e-13);
            // Stability axes: the velocity has no z component.
            assert!((body_to_stability(a) * v).z.abs() < 1e-13);
            let (a2, b2) = flow_angles(&v);
            assert!((a2 - a).abs() < 1e-14 && (b2 - b).abs() < 1e-14);
        }
    }

    #[test]
    fn free_stream_is_the_global_frame_wind_of_etkin_and_reid() {
        let (a, b): (f64, f64) = (0.12, -0.05);
        let v = free_stream_velocity(25.0, a, b);
        let expected = 25.0 * Vec3::new(a.cos() * b.cos(), -b.sin(), a.sin() * b.cos());
        assert_close(&v, &expected, 1e-13);
        // Lift is perpendicular to the free stream, drag along it.
        let (d, y, l) = wind_force_components(&v, a, b);
        assert!((d - 25.0).abs() < 1e-12 && y.abs() < 1e-12 && l.abs() < 1e-12);
        // At α = β = 0 an upward force is lift and a downstream force is drag.
        assert_eq!(wind_force_components(&Vec3::z(), 0.0, 0.0), (0.0, 0.0, 1.0));
        assert_eq!(wind_force_components(&Vec3::x(), 0.0, 0.0), (1.0, 0.0, 0.0));
    }

    #[test]
    fn lift_at_an_angle_of_attack_is_normal_to_the_tilted_free_stream() {
        // A force normal to V∞ in the x–z plane, pointing up: (−sin α, 0, cos α).
        let a: f64 = 0.2;
        let f = Vec3::new(-a.sin(), 0.0, a.cos());
        let (d, y, l) = wind_force_components(&f, a, 0.0);
        assert!(d.abs() < 1e-15 && y.abs() < 1e-15 && (l - 1.0).abs() < 1e-15);
    }
}
