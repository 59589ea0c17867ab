//! A point-mass racing car: the grip-limited cornering speed and a straight-line
//! acceleration integrated in time (classical fourth-order Runge–Kutta).
//!
//! The studied wing enters through a [`WingPolar`]: its downforce and drag coefficients
//! (on the wing's own area) at the speeds of the speed sweep, interpolated linearly in speed
//! and held constant outside the swept range (below the lowest swept speed the wing hardly
//! deforms, so its coefficients change little).

use flexaero::FlexaeroError;
use flexaero_core::constants::STANDARD_GRAVITY;

use crate::settings::CarCase;

/// Downforce and drag coefficients of the studied wing against speed (from a speed sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct WingPolar {
    /// Speeds [m/s], strictly ascending, at least one.
    pub speeds: Vec<f64>,
    /// Downforce coefficient C_L,w = downforce/(q S_w) at each speed [-] (positive down).
    pub downforce_coefficient: Vec<f64>,
    /// Drag coefficient C_D,w = (CDi + CDv) at each speed [-].
    pub drag_coefficient: Vec<f64>,
    /// Wing reference area S_w [m²].
    pub area: f64,
}

impl WingPolar {
    /// (C_L,w, C_D,w) at speed `v` [m/s]: piecewise-linear interpolation in speed, constant
    /// beyond the first and last speeds.
    pub fn at(&self, v: f64) -> (f64, f64) {
        let s = &self.speeds;
        let n = s.len();
        if n == 1 || v <= s[0] {
            return (self.downforce_coefficient[0], self.drag_coefficient[0]);
        }
        if v >= s[n - 1] {
            return (
                self.downforce_coefficient[n - 1],
                self.drag_coefficient[n - 1],
            );
        }
        let k = s.partition_point(|&x| x <= v).clamp(1, n - 1);
        let t = (v - s[k - 1]) / (s[k] - s[k - 1]);
        let lerp = |y: &[f64]| y[k - 1] + t * (y[k] - y[k - 1]);
        (
            lerp(&self.downforce_coefficient),
            lerp(&self.drag_coefficient),
        )
    }
}

/// The state of the straight-line acceleration after the integration time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationRun {
    /// Speed reached [m/s].
    pub speed: f64,
    /// Distance covered [m].
    pub distance: f64,
    /// RK4 steps taken.
    pub steps: usize,
}

/// The point-mass car of [`CarCase`] (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Car {
    /// The car data.
    pub data: CarCase,
}

impl Car {
    /// A car from validated case data.
    pub fn new(data: CarCase) -> Result<Self, FlexaeroError> {
        data.validate("car")?;
        Ok(Self { data })
    }

    /// The car's (C_L S, C_D S) [m²] at speed `v`: body values on the frontal area plus the
    /// wing's polar on its own area, C_L S = C_L,b A + C_L,w(V) S_w and
    /// C_D S = C_D,b A + C_D,w(V) S_w (C_D,w = CDi + CDv of the wing).
    pub fn force_areas(&self, wing: Option<&WingPolar>, v: f64) -> (f64, f64) {
        let d = &self.data;
        let (mut cls, mut cds) = (
            d.body_downforce_coefficient * d.frontal_area_m2,
            d.body_drag_coefficient * d.frontal_area_m2,
        );
        if let Some(w) = wing {
            let (cl, cd) = w.at(v);
            cls += cl * w.area;
            cds += cd * w.area;
        }
        (cls, cds)
    }

    /// Longitudinal acceleration a = (F_a − F_f − D)/m [m/s²] at speed `v` ≥ 0, with the
    /// tractive force F_a = min(F_t, P/V), rolling resistance F_f = μ_r(mg + ½ρV² C_L S) and
    /// drag D = ½ρV² C_D S (point-mass car: W. F. Milliken and D. L. Milliken, *Race Car
    /// Vehicle Dynamics*, SAE, 1995, ch. 2; T. D. Gillespie, *Fundamentals of Vehicle
    /// Dynamics*, SAE, 1992, ch. 2 and 4).
    pub fn acceleration(&self, wing: Option<&WingPolar>, v: f64) -> f64 {
        let d = &self.data;
        let (cls, cds) = self.force_areas(wing, v);
        let q = 0.5 * d.air_density_kg_m3 * v * v;
        let traction = if v > 0.0 {
            d.traction_force_n.min(d.power_w / v)
        } else {
            d.traction_force_n
        };
        let rolling = d.rolling_coefficient * (d.mass_kg * STANDARD_GRAVITY + q * cls);
        (traction - rolling - q * cds) / d.mass_kg
    }

    /// Straight-line acceleration from rest for `data.acceleration_time_s`: dV/dt = a(V),
    /// dx/dt = V, integrated with the classical fourth-order Runge–Kutta method (E. Hairer,
    /// S. P. Nørsett and G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
    /// Springer, 1993, §II.1) in steps of at most `data.time_step_s`.
    ///
    /// Errors: [`FlexaeroError::Invalid`] when the car cannot start (F_t ≤ μ_r m g).
    pub fn accelerate(&self, wing: Option<&WingPolar>) -> Result<AccelerationRun, FlexaeroError> {
        let d = &self.data;
        self.accelerate_with(wing, d.acceleration_time_s, d.time_step_s)
    }

    /// [`Car::accelerate`] for a given duration `t_end` [s] and largest step `dt` [s].
    pub fn accelerate_with(
        &self,
        wing: Option<&WingPolar>,
        t_end: f64,
        dt: f64,
    ) -> Result<AccelerationRun, FlexaeroError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(FlexaeroError::OutOfRange {
                key: "tailoring.car.acceleration_time_s".into(),
                value: t_end,
                range: "(0, 600] s".into(),
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(FlexaeroError::OutOfRange {
                key: "tailoring.car.time_step_s".into(),
                value: dt,
                range: "(0, 1] s".into(),
            });
        }
        let a0 = self.acceleration(wing, 0.0);
        if a0 <= 0.0 {
            return Err(FlexaeroError::Invalid {
                key: "tailoring.car.traction_force_n".into(),
                reason: format!(
                    "{} N does not overcome the rolling resistance μ_r m g = {:.1} N: the car \
                     cannot start",
                    self.data.traction_force_n,
                    self.data.rolling_coefficient * self.data.mass_kg * STANDARD_GRAVITY
                ),
            });
        }
        let steps = (t_end / dt).ceil().max(1.0) as usize;
        let h = t_end / steps as f64;
        let f = |v: f64| self.acceleration(wing, v.max(0.0));
        let (mut v, mut x) = (0.0_f64, 0.0_f64);
        for _ in 0..steps {
            let k1v = f(v);
            let k1x = v;
            let k2v = f(v + 0.5 * h * k1v);
            let k2x = v + 0.5 * h * k1v;
            let k3v = f(v + 0.5 * h * k2v);
            let k3x = v + 0.5 * h * k2v;
            let k4v = f(v + h * k3v);
            let k4x = v + h * k3v;
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        }
        Ok(AccelerationRun {
            speed: v,
            distance: x,
            steps,
        })
    }

    /// Radius of the reference turn R = V_c²/(n g) [m] in which the car pulls
    /// `data.lateral_acceleration_g` = n at the cornering speed `v_corner`.
    pub fn turn_radius(&self, v_corner: f64) -> f64 {
        v_corner * v_corner / (self.data.lateral_acceleration_g * STANDARD_GRAVITY)
    }

    /// Grip-limited cornering speed in a turn of radius `radius` [m]: m V²/R = μ(mg + ½ρV² C_L S)
    /// gives V = [1/(μ g R) − ρ C_L S/(2 m g)]^(−1/2) (Milliken & Milliken, *Race Car Vehicle
    /// Dynamics*, 1995, ch. 2). With a flexible wing C_L S depends on V, so the equation is
    /// solved by fixed-point iteration on V (to 1e-12 relative, at most 200 iterations).
    ///
    /// Errors: [`FlexaeroError::Invalid`] when the bracket is not positive (the downforce
    /// grows faster than the centripetal need: no grip limit).
    pub fn cornering_speed(
        &self,
        wing: Option<&WingPolar>,
        radius: f64,
    ) -> Result<f64, FlexaeroError> {
        let d = &self.data;
        let g = STANDARD_GRAVITY;
        let speed = |cls: f64| -> Result<f64, FlexaeroError> {
            let bracket = 1.0 / (d.tyre_friction * g * radius)
                - d.air_density_kg_m3 * cls / (2.0 * d.mass_kg * g);
            if bracket > 0.0 && bracket.is_finite() {
                Ok(bracket.powf(-0.5))
            } else {
                Err(FlexaeroError::Invalid {
                    key: "tailoring.car".into(),
                    reason: format!(
                        "no grip-limited cornering speed in a {radius:.2} m turn: \
                         1/(μgR) − ρ C_L S/(2mg) = {bracket:.3e} ≤ 0 (C_L S = {cls:.3} m²)"
                    ),
                })
            }
        };
        let mut v = speed(self.force_areas(wing, 0.0).0)?;
        for _ in 0..200 {
            let next = speed(self.force_areas(wing, v).0)?;
            let done = (next - v).abs() <= 1e-12 * next;
            v = next;
            if done {
                break;
            }
        }
        Ok(v)
    }
}
