//! The settings of the F1 rear-wing tailoring study (`[study] kind = "tailoring"`, or the
//! older `[tailoring]` table): speed sweeps, surrogate optimisation of the skin lamination
//! parameters, stacking recovery, car performance, several ply counts.

use flexaero::FlexaeroError;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The aeroelastic tailoring study (`[study] kind = "tailoring"`): for every ply count, a benchmark wing
/// without bend–twist coupling, a surrogate optimisation of the skin's in-plane lamination
/// parameters V1–V4 (minimise CDi at `design_speed_m_s` while the downforce at
/// `cornering_speed_m_s` stays within `downforce_band` of the benchmark's, two-sided), the
/// stacking sequence closest to the optimum and its re-analysis, speed sweeps and a point-mass
/// car model. Needs `surface[0].structure.kind = "composite-box"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TailoringSettings {
    /// Skin ply counts to study, each in [1, 12] (the stacking search is exhaustive).
    pub ply_counts: Vec<usize>,
    /// Speeds of the sweeps [m/s], ascending, each in [1, 200]; must include the design,
    /// cornering and report speeds' neighbours (the car model interpolates between them).
    pub speeds_m_s: Vec<f64>,
    /// Speed at which CDi is minimised [m/s], (0, 200].
    pub design_speed_m_s: f64,
    /// Cornering speed at which the downforce is held [m/s], (0, 200].
    pub cornering_speed_m_s: f64,
    /// Speed at which the CDi reduction is reported [m/s], (0, 200] (the published study's
    /// 90 m/s).
    pub report_speed_m_s: f64,
    /// Two-sided relative band on the cornering downforce: |D/D_benchmark − 1| ≤ band [-],
    /// (0, 0.5].
    pub downforce_band: f64,
    /// In-plane lamination parameters [V1, V2, V3, V4] of the benchmark skin (V2 = V4 = 0: no
    /// bend–twist coupling); absent: those of the case's own `surface[0].structure.skin`
    /// (given, or following from its `stacking_deg`).
    pub benchmark_lamination_parameters: Option<[f64; 4]>,
    /// Ply angles the stacking recovery may use [deg], each in (−90, 90], at least one.
    pub allowed_angles_deg: Vec<f64>,
    /// Stackings closest to the optimum (in V) that are re-analysed to select the best
    /// realisable laminate in the downforce band, [1, 1000] (1: the closest only).
    pub stacking_candidates: usize,
    /// Laminates analysed by the local search on the angle grid that improves the best of the
    /// closest stackings (one ply moved to an adjacent allowed angle per step), [0, 1000]
    /// (0: no search).
    pub stacking_refinement_evaluations: usize,
    /// Aeroelastic evaluations of one optimisation (initial design included), [2, 500].
    pub max_evaluations: usize,
    /// Initial (Latin-hypercube) samples of the surrogate, [2, max_evaluations].
    pub n_initial: usize,
    /// Seed of the sampling, for reproducible runs.
    pub seed: u64,
    /// Constraint tolerance of the surrogate driver (scaled units) [-], [0, 0.1].
    pub constraint_tolerance: f64,
    /// Optional strength constraint: the largest first-ply failure index of the torsion box at
    /// the design speed must not exceed it [-], (0, 100] (the optimiser's continuous skins are
    /// judged by the omni Tsai–Wu envelope of the ply material, an upper bound for any
    /// stacking of the design's lamination parameters; the stacking selection judges each
    /// candidate's own plies); absent: no strength constraint (the published study's set-up).
    pub max_failure_index: Option<f64>,
    /// Optional stiffness constraint: the magnitude of the vertical tip deflection at the
    /// design speed must not exceed it [m], (0, 10] (a stand-in for the regulations' static
    /// deflection tests); applies to the optimisation and the stacking selection; absent: no
    /// deflection constraint.
    pub max_tip_deflection_m: Option<f64>,
    /// The car of the performance estimate.
    pub car: CarCase,
}

impl Default for TailoringSettings {
    fn default() -> Self {
        Self {
            ply_counts: vec![2, 3, 4],
            speeds_m_s: (0..=14).map(|k| 30.0 + 5.0 * k as f64).collect(),
            design_speed_m_s: 92.0,
            cornering_speed_m_s: 30.0,
            report_speed_m_s: 90.0,
            downforce_band: 0.01,
            benchmark_lamination_parameters: None,
            allowed_angles_deg: (-5..=6).map(|k| 15.0 * k as f64).collect(),
            stacking_candidates: 40,
            stacking_refinement_evaluations: 40,
            max_evaluations: 60,
            n_initial: 15,
            seed: 1,
            constraint_tolerance: 1e-4,
            max_failure_index: None,
            max_tip_deflection_m: None,
            car: CarCase::default(),
        }
    }
}

/// A point-mass racing car (`[study.car]`). Defaults: a 2022 Formula One car — mass
/// 798 kg with driver (FIA 2022 Formula 1 Technical Regulations, art. 4.1 minimum mass);
/// frontal area 1.5 m², body (everything but the studied wing) drag and downforce
/// coefficients 0.9 and 2.5 on that area and tyre friction 1.5 — representative round numbers
/// of an open-wheel car of the kind J. Katz, *Race Car Aerodynamics*, Bentley, 1995, discusses,
/// not a team's data; rolling coefficient 0.015, a typical tyre value (T. D. Gillespie,
/// *Fundamentals of Vehicle Dynamics*, SAE, 1992, ch. 4); traction limit 8 kN (≈ 1 g of the
/// car's weight) and 750 kW at the wheels, the order of a current power unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CarCase {
    /// Mass including the driver [kg], (0, 1e4].
    pub mass_kg: f64,
    /// Frontal (reference) area of the car [m²], (0, 20].
    pub frontal_area_m2: f64,
    /// Drag coefficient of the car without the studied wing, on the frontal area [-], [0, 5].
    pub body_drag_coefficient: f64,
    /// Downforce coefficient of the car without the studied wing, on the frontal area [-],
    /// [0, 10].
    pub body_downforce_coefficient: f64,
    /// Tyre–road friction coefficient μ [-], (0, 5].
    pub tyre_friction: f64,
    /// Rolling-resistance coefficient μ_r [-], [0, 0.5].
    pub rolling_coefficient: f64,
    /// Largest tractive force [N], (0, 1e6].
    pub traction_force_n: f64,
    /// Power at the wheels [W], (0, 1e8]; the tractive force is min(traction, P/V).
    pub power_w: f64,
    /// Lateral acceleration of the reference turn [g], (0, 10]: the radius R = V_c²/(n g) of
    /// the turn taken at the cornering speed V_c with this acceleration.
    pub lateral_acceleration_g: f64,
    /// Duration of the straight-line acceleration from rest [s], (0, 600].
    pub acceleration_time_s: f64,
    /// Time step of the RK4 integration [s], (0, 1].
    pub time_step_s: f64,
    /// Air density of the car model [kg/m³], (0, 2]; the case's atmosphere gives the wing's.
    pub air_density_kg_m3: f64,
}

impl Default for CarCase {
    fn default() -> Self {
        Self {
            mass_kg: 798.0,
            frontal_area_m2: 1.5,
            body_drag_coefficient: 0.9,
            body_downforce_coefficient: 2.5,
            tyre_friction: 1.5,
            rolling_coefficient: 0.015,
            traction_force_n: 8000.0,
            power_w: 750.0e3,
            lateral_acceleration_g: 1.8,
            acceleration_time_s: 10.0,
            time_step_s: 0.01,
            air_density_kg_m3: 1.225,
        }
    }
}

fn full_range(key: String, value: f64, ok: bool, valid: &str) -> Result<(), FlexaeroError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(FlexaeroError::OutOfRange {
            key,
            value,
            range: valid.to_string(),
        })
    }
}

impl TailoringSettings {
    /// The highest speed the study analyses (sweep, design, cornering and report speeds)
    /// [m/s]: every tailored wing must reach a converged, stable equilibrium there.
    pub fn top_speed_m_s(&self) -> f64 {
        self.speeds_m_s
            .iter()
            .copied()
            .chain([
                self.design_speed_m_s,
                self.cornering_speed_m_s,
                self.report_speed_m_s,
            ])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Checks every value against its valid range; the first violation is the error.
    pub fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        let range = |key: &str, value: f64, ok: bool, valid: &str| {
            full_range(format!("{at}.{key}"), value, ok, valid)
        };
        if self.ply_counts.is_empty() {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.ply_counts"),
                reason: "needs at least one ply count".into(),
            });
        }
        for (k, &n) in self.ply_counts.iter().enumerate() {
            range(
                &format!("ply_counts[{k}]"),
                n as f64,
                (1..=12).contains(&n),
                "[1, 12]",
            )?;
        }
        if self.speeds_m_s.len() < 2 {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.speeds_m_s"),
                reason: format!("needs at least 2 speeds, got {}", self.speeds_m_s.len()),
            });
        }
        for (k, &v) in self.speeds_m_s.iter().enumerate() {
            let ascending = k == 0 || v > self.speeds_m_s[k - 1];
            range(
                &format!("speeds_m_s[{k}]"),
                v,
                (1.0..=200.0).contains(&v) && ascending,
                "[1, 200] m/s, strictly ascending",
            )?;
        }
        for (key, v) in [
            ("design_speed_m_s", self.design_speed_m_s),
            ("cornering_speed_m_s", self.cornering_speed_m_s),
            ("report_speed_m_s", self.report_speed_m_s),
        ] {
            range(key, v, v > 0.0 && v <= 200.0, "(0, 200] m/s")?;
        }
        range(
            "downforce_band",
            self.downforce_band,
            self.downforce_band > 0.0 && self.downforce_band <= 0.5,
            "(0, 0.5]",
        )?;
        if let Some(v) = &self.benchmark_lamination_parameters {
            for (k, &x) in v.iter().enumerate() {
                range(
                    &format!("benchmark_lamination_parameters[{k}]"),
                    x,
                    (-1.0..=1.0).contains(&x),
                    "[-1, 1]",
                )?;
            }
            if !flexaero_struct::laminate::is_in_plane_feasible(v, 1e-9) {
                return Err(FlexaeroError::Invalid {
                    key: format!("{at}.benchmark_lamination_parameters"),
                    reason: format!(
                        "{v:?} lies outside the feasible region of the lamination parameters"
                    ),
                });
            }
        }
        if self.allowed_angles_deg.is_empty() {
            return Err(FlexaeroError::Invalid {
                key: format!("{at}.allowed_angles_deg"),
                reason: "needs at least one angle".into(),
            });
        }
        for (k, &a) in self.allowed_angles_deg.iter().enumerate() {
            range(
                &format!("allowed_angles_deg[{k}]"),
                a,
                a > -90.0 && a <= 90.0,
                "(-90, 90] deg",
            )?;
        }
        range(
            "stacking_candidates",
            self.stacking_candidates as f64,
            (1..=1000).contains(&self.stacking_candidates),
            "[1, 1000]",
        )?;
        range(
            "stacking_refinement_evaluations",
            self.stacking_refinement_evaluations as f64,
            self.stacking_refinement_evaluations <= 1000,
            "[0, 1000]",
        )?;
        range(
            "max_evaluations",
            self.max_evaluations as f64,
            (2..=500).contains(&self.max_evaluations),
            "[2, 500]",
        )?;
        range(
            "n_initial",
            self.n_initial as f64,
            self.n_initial >= 2 && self.n_initial <= self.max_evaluations,
            &format!("[2, max_evaluations = {}]", self.max_evaluations),
        )?;
        range(
            "constraint_tolerance",
            self.constraint_tolerance,
            (0.0..=0.1).contains(&self.constraint_tolerance),
            "[0, 0.1]",
        )?;
        if let Some(limit) = self.max_failure_index {
            range(
                "max_failure_index",
                limit,
                limit > 0.0 && limit <= 100.0,
                "(0, 100]",
            )?;
        }
        if let Some(limit) = self.max_tip_deflection_m {
            range(
                "max_tip_deflection_m",
                limit,
                limit > 0.0 && limit <= 10.0,
                "(0, 10] m",
            )?;
        }
        self.car.validate(&format!("{at}.car"))
    }
}

impl CarCase {
    /// Checks every value against its valid range (`at`: the key of the car's table).
    pub fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        let checks: [(&str, f64, bool, &str); 12] = [
            (
                "mass_kg",
                self.mass_kg,
                self.mass_kg > 0.0 && self.mass_kg <= 1e4,
                "(0, 1e4] kg",
            ),
            (
                "frontal_area_m2",
                self.frontal_area_m2,
                self.frontal_area_m2 > 0.0 && self.frontal_area_m2 <= 20.0,
                "(0, 20] m²",
            ),
            (
                "body_drag_coefficient",
                self.body_drag_coefficient,
                (0.0..=5.0).contains(&self.body_drag_coefficient),
                "[0, 5]",
            ),
            (
                "body_downforce_coefficient",
                self.body_downforce_coefficient,
                (0.0..=10.0).contains(&self.body_downforce_coefficient),
                "[0, 10]",
            ),
            (
                "tyre_friction",
                self.tyre_friction,
                self.tyre_friction > 0.0 && self.tyre_friction <= 5.0,
                "(0, 5]",
            ),
            (
                "rolling_coefficient",
                self.rolling_coefficient,
                (0.0..=0.5).contains(&self.rolling_coefficient),
                "[0, 0.5]",
            ),
            (
                "traction_force_n",
                self.traction_force_n,
                self.traction_force_n > 0.0 && self.traction_force_n <= 1e6,
                "(0, 1e6] N",
            ),
            (
                "power_w",
                self.power_w,
                self.power_w > 0.0 && self.power_w <= 1e8,
                "(0, 1e8] W",
            ),
            (
                "lateral_acceleration_g",
                self.lateral_acceleration_g,
                self.lateral_acceleration_g > 0.0 && self.lateral_acceleration_g <= 10.0,
                "(0, 10] g",
            ),
            (
                "acceleration_time_s",
                self.acceleration_time_s,
                self.acceleration_time_s > 0.0 && self.acceleration_time_s <= 600.0,
                "(0, 600] s",
            ),
            (
                "time_step_s",
                self.time_step_s,
                self.time_step_s > 0.0 && self.time_step_s <= 1.0,
                "(0, 1] s",
            ),
            (
                "air_density_kg_m3",
                self.air_density_kg_m3,
                self.air_density_kg_m3 > 0.0 && self.air_density_kg_m3 <= 2.0,
                "(0, 2] kg/m³",
            ),
        ];
        for (key, v, ok, valid) in checks {
            full_range(format!("{at}.{key}"), v, ok, valid)?;
        }
        Ok(())
    }
}
