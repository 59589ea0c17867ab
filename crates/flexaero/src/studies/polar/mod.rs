//! The polar (`[study] kind = "polar"`): the vehicle's lift, drag and pitching moment over a
//! range of angles of attack — or at given lift coefficients — flexible and rigid side by
//! side, and their characteristic values ([`fit`]): C_Lα, α₀, C_D0, the Oswald and induced
//! span efficiencies and the aerodynamic centre.
//!
//! Every point is one static aeroelastic analysis of the case's vehicle in the case's flight
//! condition at that angle of attack — the same analysis as the static study's, so a point
//! equals `flexaero run` of the case at that α. The rigid polar is the same vehicle without
//! its structures. At given lift coefficients the angle of attack of each is found by the
//! secant method on the flexible (or rigid) vehicle's C_L(α). Points run in parallel.
//!
//! Files: `polar.csv` (one row per point and configuration), `polar.json` (the fits, the
//! reference values and the settings); the report ([`report`]) reads them back.

pub mod fit;
pub mod report;

use std::fmt::Write as _;

use flexaero_couple::CouplingSettings;
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::FlexaeroError;
use crate::analysis::{StaticResult, coupling_settings, run_static};
use crate::case::Case;
use crate::case::check::{check, closed};
use crate::study::{Outcome, ResultFile, ResultsFolder, Scalar, Study, StudyJob, StudyOutput};
use crate::vehicle::{FlightCondition, Vehicle};
pub use fit::{PolarColumns, PolarFit, fit_polar};
pub use report::PolarRecord;

/// File name of the polar table.
pub const POLAR_CSV: &str = "polar.csv";
/// File name of the polar's fits and settings.
pub const POLAR_JSON: &str = "polar.json";

/// The polar study.
pub struct PolarStudy;

/// Settings of a polar (`[study] kind = "polar"`): `alpha_deg` or `cl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PolarSettings {
    /// Angles of attack [deg], each in [-30, 30], strictly ascending, at least two. Give this
    /// or `cl`.
    #[serde(default)]
    pub alpha_deg: Option<Vec<f64>>,
    /// Lift coefficients instead, strictly ascending, at least two, each |C_L| ≤ 5: the angle
    /// of attack of each is found on the flexible (and on the rigid) vehicle.
    #[serde(default)]
    pub cl: Option<Vec<f64>>,
    /// Also analyse the rigid vehicle (the same without its structures) at the same points.
    #[serde(default = "yes")]
    pub rigid: bool,
    /// Tolerance on C_L of the points given by `cl` [-], [1e-14, 1e-3].
    #[serde(default = "cl_tolerance")]
    pub cl_tolerance: f64,
    /// Secant iterations allowed per `cl` point, [2, 100].
    #[serde(default = "max_iterations")]
    pub max_iterations: usize,
}

fn yes() -> bool {
    true
}
fn cl_tolerance() -> f64 {
    1e-10
}
fn max_iterations() -> usize {
    30
}

/// One analysed point of a polar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolarPoint {
    /// Angle of attack [deg].
    pub alpha_deg: f64,
    /// Lift coefficient.
    #[serde(rename = "CL")]
    pub cl: f64,
    /// Drag coefficient C_Di + C_Dv.
    #[serde(rename = "CD")]
    pub cd: f64,
    /// Induced drag coefficient (Trefftz plane).
    #[serde(rename = "CDi")]
    pub cdi: f64,
    /// Viscous drag coefficient.
    #[serde(rename = "CDv")]
    pub cdv: f64,
    /// Pitching-moment coefficient about the reference point.
    #[serde(rename = "CM")]
    pub cm: f64,
    /// C_L/C_D.
    #[serde(rename = "L_over_D")]
    pub lift_over_drag: f64,
    /// Tip deflection [m] (0 for the rigid vehicle).
    pub tip_deflection_m: f64,
    /// Tip twist [deg] (0 for the rigid vehicle).
    pub tip_twist_deg: f64,
    /// Coupling passes.
    pub coupling_iterations: usize,
    /// Whether the point converged (the coupled solution and, for a `cl` point, its α).
    pub converged: bool,
    /// How the point ended, in words.
    pub status: String,
}

impl PolarPoint {
    fn of(result: &StaticResult) -> Self {
        let s = &result.summary;
        Self {
            alpha_deg: s.alpha_deg,
            cl: s.cl,
            cd: s.cd,
            cdi: s.cdi,
            cdv: s.cdv,
            cm: s.cm,
            lift_over_drag: s.lift_over_drag,
            tip_deflection_m: s.tip_deflection,
            tip_twist_deg: s.tip_twist_deg,
            coupling_iterations: s.coupling_iterations,
            converged: s.converged,
            status: s.status.clone(),
        }
    }
}

/// The polar of one configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polar {
    /// "flexible" or "rigid".
    pub configuration: String,
    /// The points, in the order of the settings.
    pub points: Vec<PolarPoint>,
    /// The fits of the converged points (`None` when fewer than two converged).
    pub fit: Option<PolarFit>,
}

/// `polar.json`: the fits, the reference values and the settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolarDescription {
    /// The case's name.
    pub case: String,
    /// Reference area [m²].
    pub reference_area_m2: f64,
    /// Reference chord [m].
    pub reference_chord_m: f64,
    /// Reference span [m].
    pub reference_span_m: f64,
    /// Moment reference point [m].
    pub moment_point_m: [f64; 3],
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// The flexible vehicle's fits.
    pub flexible: Option<PolarFit>,
    /// The rigid vehicle's fits.
    pub rigid: Option<PolarFit>,
    /// The settings as run.
    pub settings: PolarSettings,
}

/// A finished polar.
#[derive(Debug, Clone)]
pub struct PolarOutput {
    /// Fits and reference values.
    pub description: PolarDescription,
    /// The flexible vehicle's polar.
    pub flexible: Polar,
    /// The rigid vehicle's polar (`rigid = true` and a vehicle with structures).
    pub rigid: Option<Polar>,
}

impl PolarSettings {
    fn check(&self, at: impl Fn(&str) -> String) -> Result<(), FlexaeroError> {
        let (key, values, range): (&str, &[f64], f64) = match (&self.alpha_deg, &self.cl) {
            (Some(a), None) => ("alpha_deg", a, 30.0),
            (None, Some(c)) => ("cl", c, 5.0),
            (Some(_), Some(_)) => {
                return Err(FlexaeroError::Invalid {
                    key: at("cl"),
                    reason: "give alpha_deg or cl, not both".into(),
                });
            }
            (None, None) => {
                return Err(FlexaeroError::Invalid {
                    key: at("alpha_deg"),
                    reason: "a polar needs alpha_deg (angles of attack) or cl (lift \
                             coefficients), at least two, ascending"
                        .into(),
                });
            }
        };
        if values.len() < 2 || values.len() > 1000 {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{} (number of values)", at(key)),
                value: values.len() as f64,
                range: "[2, 1000]".into(),
            });
        }
        for (k, v) in values.iter().enumerate() {
            let unit = if key == "cl" { "" } else { " deg" };
            check(
                &format!("{}[{k}]", at(key)),
                *v,
                closed(-range, range),
                &format!("[-{range}, {range}]{unit}"),
            )?;
            if k > 0 && !(*v > values[k - 1]) {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("{}[{k}]", at(key)),
                    value: *v,
                    range: format!("> {}[{}] = {} (ascending)", at(key), k - 1, values[k - 1]),
                });
            }
        }
        check(
            &at("cl_tolerance"),
            self.cl_tolerance,
            closed(1e-14, 1e-3),
            "[1e-14, 1e-3]",
        )?;
        if !(2..=100).contains(&self.max_iterations) {
            return Err(FlexaeroError::OutOfRange {
                key: at("max_iterations"),
                value: self.max_iterations as f64,
                range: "[2, 100]".into(),
            });
        }
        Ok(())
    }
}

/// The same vehicle with its structures removed: every surface rigid.
fn rigid(vehicle: &Vehicle) -> Vehicle {
    let mut v = vehicle.clone();
    v.structures.clear();
    v.lattice.flexible.clear();
    if let Some(p) = v.panel.as_mut() {
        p.coupled.flexible.clear();
    }
    v
}

/// The point of `vehicle` whose C_L is `target`: the secant method on C_L(α) from the case's α
/// and α + 1°, to |C_L − target| ≤ `tolerance` within `max_iterations` analyses.
fn point_at_cl(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    coupling: CouplingSettings,
    target: f64,
    tolerance: f64,
    max_iterations: usize,
) -> Result<PolarPoint, FlexaeroError> {
    let analyse = |alpha: f64| -> Result<StaticResult, FlexaeroError> {
        run_static(vehicle, &flight.at_alpha(alpha)?, coupling)
    };
    let (mut a0, mut a1) = (flight.alpha, flight.alpha + 1f64.to_radians());
    let mut r0 = analyse(a0)?;
    let mut r1 = analyse(a1)?;
    let mut history = vec![r0.summary.cl - target, r1.summary.cl - target];
    for _ in 2..max_iterations {
        let (f0, f1) = (r0.summary.cl - target, r1.summary.cl - target);
        if f1.abs() <= tolerance {
            break;
        }
        if !(r0.summary.converged && r1.summary.converged) || f1 == f0 {
            break;
        }
        let a2 = (a1 - f1 * (a1 - a0) / (f1 - f0)).clamp(-30f64.to_radians(), 30f64.to_radians());
        (a0, r0) = (a1, r1);
        a1 = a2;
        r1 = analyse(a1)?;
        history.push(r1.summary.cl - target);
    }
    let mut point = PolarPoint::of(&r1);
    let miss = r1.summary.cl - target;
    if point.converged && miss.abs() > tolerance {
        point.converged = false;
        point.status = format!(
            "C_L = {target} not reached after {} analyses (C_L − target: {})",
            history.len(),
            history
                .iter()
                .map(|d| format!("{d:.2e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(point)
}

/// The polar of `vehicle` at the settings' points.
fn polar_of(
    configuration: &str,
    vehicle: &Vehicle,
    flight: &FlightCondition,
    coupling: CouplingSettings,
    settings: &PolarSettings,
) -> Result<Polar, FlexaeroError> {
    let points = match (&settings.alpha_deg, &settings.cl) {
        (Some(alpha), _) => alpha
            .par_iter()
            .map(|a| {
                let f = flight.at_alpha(a.to_radians())?;
                Ok(PolarPoint::of(&run_static(vehicle, &f, coupling)?))
            })
            .collect::<Result<Vec<_>, FlexaeroError>>()?,
        (None, Some(cl)) => cl
            .par_iter()
            .map(|&target| {
                point_at_cl(
                    vehicle,
                    flight,
                    coupling,
                    target,
                    settings.cl_tolerance,
                    settings.max_iterations,
                )
            })
            .collect::<Result<Vec<_>, FlexaeroError>>()?,
        (None, None) => Vec::new(),
    };
    let converged: Vec<&PolarPoint> = points.iter().filter(|p| p.converged).collect();
    let col = |f: fn(&PolarPoint) -> f64| converged.iter().map(|p| f(p)).collect::<Vec<f64>>();
    let r = &vehicle.reference;
    let (alpha, cl, cd, cdi, cm) = (
        col(|p| p.alpha_deg.to_radians()),
        col(|p| p.cl),
        col(|p| p.cd),
        col(|p| p.cdi),
        col(|p| p.cm),
    );
    let fit = fit_polar(
        &PolarColumns {
            alpha: &alpha,
            cl: &cl,
            cd: &cd,
            cdi: &cdi,
            cm: &cm,
        },
        r.span * r.span / r.area,
        r.chord,
        r.moment_point.x,
    );
    Ok(Polar {
        configuration: configuration.into(),
        points,
        fit,
    })
}

impl Study for PolarStudy {
    const KIND: &'static str = "polar";
    const SUMMARY: &'static str = "lift, drag and pitching moment over angles of attack (or at \
        lift coefficients), flexible and rigid side by side: C_Lα, α₀, C_D0, span efficiency, \
        aerodynamic centre";
    type Settings = PolarSettings;
    type Output = PolarOutput;

    fn check(&self, case: &Case, settings: &PolarSettings) -> Result<(), FlexaeroError> {
        settings.check(|key| case.study.key(key))
    }

    fn run(
        &self,
        job: &StudyJob<'_>,
        settings: &PolarSettings,
    ) -> Result<PolarOutput, FlexaeroError> {
        let case = job.case;
        let vehicle = Vehicle::build(case, job.base_dir)?;
        let flight = FlightCondition::from_case(&case.flight)?;
        let coupling = coupling_settings(&case.coupling);
        let flexible = polar_of("flexible", &vehicle, &flight, coupling, settings)?;
        let rigid = if settings.rigid && !vehicle.structures.is_empty() {
            Some(polar_of(
                "rigid",
                &rigid(&vehicle),
                &flight,
                coupling,
                settings,
            )?)
        } else {
            None
        };
        let r = &vehicle.reference;
        Ok(PolarOutput {
            description: PolarDescription {
                case: case.case.name.clone(),
                reference_area_m2: r.area,
                reference_chord_m: r.chord,
                reference_span_m: r.span,
                moment_point_m: [r.moment_point.x, r.moment_point.y, r.moment_point.z],
                speed_m_s: flight.speed,
                flexible: flexible.fit,
                rigid: rigid.as_ref().and_then(|p| p.fit),
                settings: settings.clone(),
            },
            flexible,
            rigid,
        })
    }

    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError> {
        PolarRecord::read(folder)?.report().to_html()
    }
}

/// The scalars of a fit, each name with `prefix`.
fn fit_scalars(prefix: &str, fit: &PolarFit) -> Vec<Scalar> {
    vec![
        Scalar::number(format!("{prefix}CL_alpha_per_rad"), fit.cl_alpha),
        Scalar::number(
            format!("{prefix}alpha_zero_lift_deg"),
            fit.alpha_zero_lift_deg,
        ),
        Scalar::number(format!("{prefix}CD0"), fit.cd0),
        Scalar::number(format!("{prefix}oswald_efficiency"), fit.oswald_efficiency),
        Scalar::number(format!("{prefix}span_efficiency"), fit.span_efficiency),
        Scalar::number(format!("{prefix}CM0"), fit.cm0),
        Scalar::number(format!("{prefix}dCM_dCL"), fit.dcm_dcl),
        Scalar::number(
            format!("{prefix}aerodynamic_centre_x_m"),
            fit.aerodynamic_centre_x_m,
        ),
    ]
}

impl PolarOutput {
    /// The polars, flexible first.
    pub fn polars(&self) -> Vec<&Polar> {
        std::iter::once(&self.flexible)
            .chain(self.rigid.as_ref())
            .collect()
    }

    /// `polar.csv`: one row per configuration and point.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "configuration,alpha_deg,CL,CD,CDi,CDv,CM,L_over_D,tip_deflection_m,tip_twist_deg,\
             coupling_iterations,converged\n",
        );
        for polar in self.polars() {
            for p in &polar.points {
                let _ = writeln!(
                    out,
                    "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{}",
                    polar.configuration,
                    p.alpha_deg,
                    p.cl,
                    p.cd,
                    p.cdi,
                    p.cdv,
                    p.cm,
                    p.lift_over_drag,
                    p.tip_deflection_m,
                    p.tip_twist_deg,
                    p.coupling_iterations,
                    p.converged
                );
            }
        }
        out
    }
}

impl StudyOutput for PolarOutput {
    fn outcome(&self) -> Outcome {
        let failed: Vec<String> = self
            .polars()
            .iter()
            .flat_map(|polar| {
                polar.points.iter().filter(|p| !p.converged).map(|p| {
                    format!(
                        "{} at α = {:.3}°: {}",
                        polar.configuration, p.alpha_deg, p.status
                    )
                })
            })
            .collect();
        if failed.is_empty() {
            Outcome::Done
        } else {
            Outcome::NotConverged {
                reason: failed.join("; "),
            }
        }
    }

    fn scalars(&self) -> Vec<Scalar> {
        let mut out = Vec::new();
        if let Some(f) = &self.flexible.fit {
            out.extend(fit_scalars("", f));
        }
        if let Some(f) = self.rigid.as_ref().and_then(|p| p.fit.as_ref()) {
            out.extend(fit_scalars("rigid.", f));
        }
        out.push(Scalar::count("points", self.flexible.points.len()));
        out.push(Scalar::flag(
            "converged",
            self.polars()
                .iter()
                .all(|p| p.points.iter().all(|q| q.converged)),
        ));
        out
    }

    fn files(&self) -> Result<Vec<ResultFile>, FlexaeroError> {
        Ok(vec![
            ResultFile::text(POLAR_CSV, self.csv()),
            ResultFile::text(
                POLAR_JSON,
                serde_json::to_string_pretty(&self.description).unwrap_or_default(),
            ),
        ])
    }

    fn summary_text(&self) -> String {
        report::fits_text(&self.description)
    }

    fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "description": self.description,
            "flexible": self.flexible,
            "rigid": self.rigid,
        })
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
