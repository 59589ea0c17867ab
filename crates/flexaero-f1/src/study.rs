//! The tailoring study runner: for each ply count, the benchmark sweep, the surrogate
//! optimisation, the stacking recovery, the re-analysis and the car performance.

use std::collections::HashSet;
use std::path::Path;

use flexaero_opt::{Observer, Problem, SqliteRecorder};
use flexaero_struct::laminate::lamination_parameters::trig_kernels;
use flexaero_struct::laminate::{LaminationParameters, StackingTarget, closest_stacking_discrete};
use flexaero_surrogate::{SurrogateOptions, minimize_surrogate};
use rayon::prelude::*;
use serde::Serialize;

use flexaero::FlexaeroError;
use flexaero::case::Case;
use flexaero_struct::laminate::{LaminateScore, refine_stacking, stacking_key};

use crate::car::{Car, WingPolar};
use crate::problem::{
    DesignAnalyses, DesignLimits, SkinDesign, TailoringProblem, TailoringSpeeds, analyse,
    analyse_skin, downforce, failure_index, skin_of, with_ply_count,
};
use crate::settings::TailoringSettings;

/// One speed of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedPoint {
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Lift coefficient (negative: downforce).
    #[serde(rename = "CL")]
    pub cl: f64,
    /// Induced drag coefficient (Trefftz plane).
    #[serde(rename = "CDi")]
    pub cdi: f64,
    /// Viscous drag coefficient (strip estimate).
    #[serde(rename = "CDv")]
    pub cdv: f64,
    /// Downforce of the wing [N].
    #[serde(rename = "downforce_N")]
    pub downforce_n: f64,
    /// Drag of the wing [N].
    #[serde(rename = "drag_N")]
    pub drag_n: f64,
    /// Vertical tip deflection [m] (z up).
    pub tip_deflection_m: f64,
    /// Nose-up tip twist [deg].
    pub tip_twist_deg: f64,
    /// Largest first-ply failure index of the torsion box (≥ 1 fails): the Tsai–Wu index of
    /// the plies for a stacking, the omni envelope for continuous lamination parameters.
    pub failure_index: f64,
    /// Whether the coupled solution converged.
    pub converged: bool,
}

/// The speed sweep of one wing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WingSweep {
    /// "benchmark", "optimum" (continuous V), "realised" (closest stacking) or "selected"
    /// (best of the closest stackings).
    pub wing: String,
    /// The skin's in-plane lamination parameters V1..V4.
    pub lamination_parameters: [f64; 4],
    /// The skin's stacking [deg] (bottom to top) for a realisable wing; `None` for continuous
    /// lamination parameters.
    pub stacking_deg: Option<Vec<f64>>,
    /// One point per sweep speed.
    pub points: Vec<SpeedPoint>,
    /// Wing reference area [m²].
    pub reference_area_m2: f64,
}

impl WingSweep {
    /// The wing's downforce and drag coefficients against speed, for the car model.
    pub fn polar(&self) -> WingPolar {
        WingPolar {
            speeds: self.points.iter().map(|p| p.speed_m_s).collect(),
            downforce_coefficient: self.points.iter().map(|p| -p.cl).collect(),
            drag_coefficient: self.points.iter().map(|p| p.cdi + p.cdv).collect(),
            area: self.reference_area_m2,
        }
    }
}

/// The surrogate optimisation of one ply count.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimumRecord {
    /// Optimal in-plane lamination parameters V1..V4.
    pub lamination_parameters: [f64; 4],
    /// CDi at the design speed of the optimum.
    #[serde(rename = "CDi_design")]
    pub cdi_design: f64,
    /// Downforce at the cornering speed / benchmark's.
    pub cornering_downforce_ratio: f64,
    /// Aeroelastic evaluations (each: two or three static analyses, see
    /// [`TailoringProblem`]).
    pub evaluations: usize,
    /// Candidates refused by the cheap feasibility constraints (never analysed).
    pub screened: usize,
    /// How the driver ended, in words.
    pub status: String,
    /// Whether the optimum satisfies the downforce band.
    pub feasible: bool,
}

/// The stacking sequence recovered for the optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StackingRecord {
    /// Ply angles [deg], bottom to top.
    pub angles_deg: Vec<f64>,
    /// Its in-plane lamination parameters V1..V4.
    pub lamination_parameters: [f64; 4],
    /// Σ (Vᵢ − V*ᵢ)² over the in-plane parameters.
    pub misfit: f64,
    /// Leaves visited by the branch and bound.
    pub leaves_visited: usize,
}

/// The local search on the angle grid ([`refine_stacking`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RefinementRecord {
    /// The best of the closest stackings, where the search started [deg].
    pub start_angles_deg: Vec<f64>,
    /// Laminates it analysed (each three static analyses).
    pub evaluations: usize,
    /// Accepted moves (0: the start was the best of its neighbourhood or the budget was 0).
    pub steps: usize,
}

/// The car performance with one wing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarRecord {
    /// "benchmark", "optimum", "realised" or "selected".
    pub wing: String,
    /// Grip-limited cornering speed in the reference turn [m/s].
    pub cornering_speed_m_s: f64,
    /// Speed after the straight-line acceleration [m/s].
    pub speed_after_m_s: f64,
    /// Distance after the straight-line acceleration [m].
    pub distance_after_m: f64,
}

/// One wing against the benchmark at the report and cornering speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WingComparison {
    /// "benchmark", "optimum", "realised" or "selected".
    pub wing: String,
    /// CDi at the report speed.
    #[serde(rename = "CDi_report_speed")]
    pub cdi_report: f64,
    /// 1 − CDi/CDi_benchmark at the report speed [-].
    pub cdi_reduction: f64,
    /// Downforce at the cornering speed [N].
    #[serde(rename = "cornering_downforce_N")]
    pub cornering_downforce_n: f64,
    /// D/D_benchmark − 1 at the cornering speed [-].
    pub downforce_change: f64,
    /// Whether |D/D_benchmark − 1| ≤ band (plus the driver's tolerance).
    pub within_band: bool,
    /// Largest first-ply failure index over the sweep (omni Tsai–Wu envelope of the skins; at
    /// the top speed as a rule).
    pub max_failure_index: f64,
    /// Whether every coupled solution of the wing's sweep converged to a stable equilibrium.
    pub sweep_converged: bool,
}

/// The study of one ply count.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlyStudy {
    /// Skin plies.
    pub n_plies: usize,
    /// The sweeps of the benchmark, the optimum (continuous V), the realised laminate (the
    /// stacking closest to the optimum) and the selected laminate (the best of the closest
    /// stackings, re-analysed).
    pub sweeps: Vec<WingSweep>,
    /// The optimisation.
    pub optimum: OptimumRecord,
    /// The stacking closest to the optimum in V (`closest_stacking_discrete`).
    pub stacking: StackingRecord,
    /// Among the `stacking_candidates` stackings closest to the optimum, the one with the
    /// lowest CDi at the design speed whose cornering downforce lies in the band, whose
    /// design, cornering and top-speed analyses converge (and whose failure index and tip
    /// deflection meet `max_failure_index` and `max_tip_deflection_m` if given), or the least
    /// violating one if none does, then improved by the local search on the angle grid
    /// (`refinement`); `leaves_visited` counts the candidates, `misfit` is to the optimum.
    pub selected_stacking: StackingRecord,
    /// The local search that improved the best candidate into the selected stacking.
    pub refinement: RefinementRecord,
    /// Car performance with each wing.
    pub car: Vec<CarRecord>,
    /// Each wing against the benchmark, in the order of `sweeps`.
    pub comparison: Vec<WingComparison>,
}

/// The whole study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TailoringResult {
    /// Case name.
    pub case: String,
    /// The study settings as run.
    pub settings: TailoringSettings,
    /// Radius of the reference turn [m].
    pub turn_radius_m: f64,
    /// One entry per ply count.
    pub plies: Vec<PlyStudy>,
    /// Total aeroelastic evaluations of all optimisations.
    pub evaluations: usize,
    /// Wall time of the study [s].
    pub wall_time_s: f64,
}

/// The speed sweep of one wing (speeds in parallel).
pub fn speed_sweep(
    case: &Case,
    base_dir: &Path,
    wing: &str,
    skin: &SkinDesign,
    speeds: &[f64],
) -> Result<WingSweep, FlexaeroError> {
    let summaries = speeds
        .par_iter()
        .map(|&s| analyse_skin(case, base_dir, skin, s))
        .collect::<Result<Vec<_>, _>>()?;
    let reference_area_m2 = summaries.first().map(|s| s.reference_area).unwrap_or(0.0);
    Ok(WingSweep {
        wing: wing.to_string(),
        lamination_parameters: skin.lamination_parameters(),
        stacking_deg: skin.stacking_deg().map(<[f64]>::to_vec),
        reference_area_m2,
        points: summaries
            .iter()
            .map(|s| SpeedPoint {
                speed_m_s: s.speed,
                cl: s.cl,
                cdi: s.cdi,
                cdv: s.cdv,
                downforce_n: downforce(s),
                drag_n: s.drag,
                tip_deflection_m: s.tip_deflection,
                tip_twist_deg: s.tip_twist_deg,
                failure_index: failure_index(s),
                converged: s.converged,
            })
            .collect(),
    })
}

fn value_at(sweep: &WingSweep, speed: f64, f: impl Fn(&SpeedPoint) -> f64) -> f64 {
    let p = &sweep.points;
    let n = p.len();
    if speed <= p[0].speed_m_s {
        return f(&p[0]);
    }
    if speed >= p[n - 1].speed_m_s {
        return f(&p[n - 1]);
    }
    let k = p.partition_point(|q| q.speed_m_s <= speed).clamp(1, n - 1);
    let t = (speed - p[k - 1].speed_m_s) / (p[k].speed_m_s - p[k - 1].speed_m_s);
    f(&p[k - 1]) + t * (f(&p[k]) - f(&p[k - 1]))
}

/// Runs the study of one ply count; every optimisation evaluation goes to `observer`.
pub fn run_ply_count(
    case: &Case,
    base_dir: &Path,
    settings: &TailoringSettings,
    n_plies: usize,
    observer: &mut impl Observer,
) -> Result<PlyStudy, FlexaeroError> {
    let base = with_ply_count(case, n_plies)?;
    let bench_v = match settings.benchmark_lamination_parameters {
        Some(v) => v,
        None => skin_of(&base)?.in_plane_parameters(),
    };
    // Reported at `report_speed_m_s`; the exact design and cornering points are analysed on
    // their own so that the optimisation's reference is not an interpolation.
    let (design, corner) = rayon::join(
        || analyse(&base, base_dir, &bench_v, settings.design_speed_m_s),
        || analyse(&base, base_dir, &bench_v, settings.cornering_speed_m_s),
    );
    let (design, corner) = (design?, corner?);
    let mut problem = TailoringProblem::new(
        base.clone(),
        base_dir,
        TailoringSpeeds::of(settings),
        downforce(&corner),
        design.cdi,
        settings.downforce_band,
        DesignLimits::of(settings),
    )?;
    let options = SurrogateOptions {
        max_evaluations: settings.max_evaluations,
        n_initial: settings.n_initial,
        seed: settings.seed,
        constraint_tolerance: settings.constraint_tolerance,
    };
    let cheap = |x: &[f64]| TailoringProblem::cheap_constraints(x);
    let result = minimize_surrogate(&mut problem, &cheap, &options, observer).map_err(|e| {
        FlexaeroError::Study {
            kind: <crate::TailoringStudy as flexaero::study::Study>::KIND,
            source: Box::new(e),
        }
    })?;
    let opt_v: [f64; 4] = result
        .x
        .as_slice()
        .try_into()
        .map_err(|_| FlexaeroError::Invalid {
            key: "tailoring (surrogate optimisation)".into(),
            reason: format!("the driver returned {} variables, not 4", result.x.len()),
        })?;
    let ratio = result.constraints.first().copied().unwrap_or(f64::NAN);
    let feasible = result
        .constraints
        .iter()
        .zip(problem.constraints())
        .all(|(&c, k)| k.violation(c) <= settings.constraint_tolerance)
        && result.constraints.len() == problem.constraints().len();
    let optimum = OptimumRecord {
        lamination_parameters: opt_v,
        cdi_design: result.objective,
        cornering_downforce_ratio: ratio,
        evaluations: result.evaluations,
        screened: result.screened + problem.refused,
        status: result.status.to_string(),
        feasible,
    };

    let allowed: Vec<f64> = settings
        .allowed_angles_deg
        .iter()
        .map(|a| a.to_radians())
        .collect();
    let fit = closest_stacking_discrete(&StackingTarget::in_plane(opt_v), n_plies, &allowed)
        .map_err(|source| FlexaeroError::Structure {
            surface: base.surface[0].name.clone(),
            source,
        })?;
    let realised_v = LaminationParameters::from_angles(&fit.angles)
        .map_err(|source| FlexaeroError::Structure {
            surface: base.surface[0].name.clone(),
            source,
        })?
        .in_plane;
    let stacking = StackingRecord {
        angles_deg: fit.angles.iter().map(|a| a.to_degrees()).collect(),
        lamination_parameters: realised_v,
        misfit: fit.misfit,
        leaves_visited: fit.evaluations,
    };

    // Re-analyse the stackings closest to the optimum and keep the best one in the band that
    // also reaches a converged, stable equilibrium at the top sweep speed (a laminate that
    // fails there is no wing for the whole speed range).
    let candidates = closest_stackings(
        &opt_v,
        n_plies,
        &allowed,
        settings.stacking_candidates.max(1),
    )
    .unwrap_or_else(|| vec![stacking.clone()]);
    let band = settings.downforce_band * (1.0 + settings.constraint_tolerance);
    let limits = DesignLimits::of(settings);
    let speeds = TailoringSpeeds::of(settings);
    let score = |angles_deg: &[f64]| -> Result<LaminateScore, FlexaeroError> {
        let skin = SkinDesign::Stacking(angles_deg.to_vec());
        let a = DesignAnalyses::run(&base, base_dir, &skin, speeds)?;
        let band_violation =
            ((downforce(&a.corner) / downforce(&corner) - 1.0).abs() - band).max(0.0);
        let divergence = if a.not_converged() > 0 { 1e3 } else { 0.0 };
        Ok(LaminateScore {
            violation: band_violation + limits.violation(&a.design) + divergence,
            cdi: a.design.cdi,
        })
    };
    let scored = candidates
        .par_iter()
        .map(|c| score(&c.angles_deg))
        .collect::<Result<Vec<LaminateScore>, FlexaeroError>>()?;
    let best = (0..candidates.len())
        .min_by(|&a, &b| scored[a].order(&scored[b]))
        .unwrap_or(0);
    // Improve the best candidate by a local search on the angle grid.
    let mut analysed: HashSet<Vec<i64>> = candidates
        .iter()
        .map(|c| stacking_key(&c.angles_deg))
        .collect();
    let allowed_deg = &settings.allowed_angles_deg;
    let refinement = refine_stacking(
        &candidates[best].angles_deg,
        scored[best],
        allowed_deg,
        settings.stacking_refinement_evaluations,
        &mut analysed,
        score,
    )?;
    let selected_v = SkinDesign::Stacking(refinement.angles_deg.clone()).lamination_parameters();
    let selected_stacking = StackingRecord {
        angles_deg: refinement.angles_deg.clone(),
        lamination_parameters: selected_v,
        misfit: (0..4).map(|j| (selected_v[j] - opt_v[j]).powi(2)).sum(),
        leaves_visited: candidates.len(),
    };
    let refinement = RefinementRecord {
        start_angles_deg: candidates[best].angles_deg.clone(),
        evaluations: refinement.evaluations,
        steps: refinement.steps,
    };

    let mut speeds = settings.speeds_m_s.clone();
    for s in [
        settings.design_speed_m_s,
        settings.cornering_speed_m_s,
        settings.report_speed_m_s,
    ] {
        if !speeds.iter().any(|&x| (x - s).abs() < 1e-9) {
            speeds.push(s);
        }
    }
    speeds.sort_by(f64::total_cmp);
    let sweeps = [
        ("benchmark", SkinDesign::Parameters(bench_v)),
        ("optimum", SkinDesign::Parameters(opt_v)),
        (
            "realised",
            SkinDesign::Stacking(stacking.angles_deg.clone()),
        ),
        (
            "selected",
            SkinDesign::Stacking(selected_stacking.angles_deg.clone()),
        ),
    ]
    .par_iter()
    .map(|(name, skin)| speed_sweep(&base, base_dir, name, skin, &speeds))
    .collect::<Result<Vec<_>, _>>()?;

    let car = Car::new(settings.car.clone())?;
    let radius = car.turn_radius(settings.cornering_speed_m_s);
    let car_records = sweeps
        .iter()
        .map(|s| {
            let polar = s.polar();
            let run = car.accelerate(Some(&polar))?;
            Ok(CarRecord {
                wing: s.wing.clone(),
                cornering_speed_m_s: car.cornering_speed(Some(&polar), radius)?,
                speed_after_m_s: run.speed,
                distance_after_m: run.distance,
            })
        })
        .collect::<Result<Vec<_>, FlexaeroError>>()?;

    let tolerance = settings.downforce_band * (1.0 + settings.constraint_tolerance);
    let cdi = |s: &WingSweep| value_at(s, settings.report_speed_m_s, |p| p.cdi);
    let df = |s: &WingSweep| value_at(s, settings.cornering_speed_m_s, |p| p.downforce_n);
    let comparison = sweeps
        .iter()
        .map(|s| {
            let change = df(s) / df(&sweeps[0]) - 1.0;
            WingComparison {
                wing: s.wing.clone(),
                cdi_report: cdi(s),
                cdi_reduction: 1.0 - cdi(s) / cdi(&sweeps[0]),
                cornering_downforce_n: df(s),
                downforce_change: change,
                within_band: change.abs() <= tolerance,
                max_failure_index: s
                    .points
                    .iter()
                    .map(|p| p.failure_index)
                    .fold(f64::NEG_INFINITY, f64::max),
                sweep_converged: s.points.iter().all(|p| p.converged),
            }
        })
        .collect();
    Ok(PlyStudy {
        n_plies,
        sweeps,
        optimum,
        stacking,
        selected_stacking,
        refinement,
        car: car_records,
        comparison,
    })
}

/// Every stacking of `n_plies` plies from `allowed` [rad] up to ply order (the in-plane
/// parameters do not depend on it) with its in-plane misfit to `target`, closest first; at
/// most `keep` of them. `None` when there are more than 2·10⁵ multisets to enumerate.
pub fn closest_stackings(
    target: &[f64; 4],
    n_plies: usize,
    allowed: &[f64],
    keep: usize,
) -> Option<Vec<StackingRecord>> {
    let m = allowed.len();
    // C(m + n − 1, n) multisets.
    let mut count = 1.0_f64;
    for k in 0..n_plies {
        count *= (m + k) as f64 / (k + 1) as f64;
    }
    if count > 2e5 || m == 0 || n_plies == 0 {
        return None;
    }
    let kernels: Vec<[f64; 4]> = allowed.iter().map(|&a| trig_kernels(a)).collect();
    let mut all = Vec::with_capacity(count as usize);
    let mut idx = vec![0usize; n_plies];
    loop {
        let mut v = [0.0; 4];
        for &i in &idx {
            for j in 0..4 {
                v[j] += kernels[i][j] / n_plies as f64;
            }
        }
        let misfit: f64 = (0..4).map(|j| (v[j] - target[j]).powi(2)).sum();
        all.push((misfit, idx.clone(), v));
        // Next non-decreasing index sequence.
        let mut k = n_plies;
        while k > 0 && idx[k - 1] == m - 1 {
            k -= 1;
        }
        if k == 0 {
            break;
        }
        idx[k - 1] += 1;
        let start = idx[k - 1];
        for slot in idx.iter_mut().skip(k) {
            *slot = start;
        }
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    all.truncate(keep);
    Some(
        all.into_iter()
            .map(|(misfit, idx, v)| StackingRecord {
                angles_deg: idx.iter().map(|&i| allowed[i].to_degrees()).collect(),
                lamination_parameters: v,
                misfit,
                leaves_visited: 0,
            })
            .collect(),
    )
}

/// Runs the whole study of `case` with `settings` (checked); the optimisation history goes
/// to the SQLite file `history_path` (created fresh; one recorder run per ply count).
pub fn run_tailoring(
    case: &Case,
    settings: &TailoringSettings,
    base_dir: &Path,
    history_path: &Path,
) -> Result<TailoringResult, FlexaeroError> {
    let start = std::time::Instant::now();
    let settings = settings.clone();
    let mut plies = Vec::new();
    for (k, &n) in settings.ply_counts.iter().enumerate() {
        let label = format!("surrogate-kriging-ei n_plies={n}");
        // The recorder needs the problem's names only; a problem for the labels is cheap.
        let names = TailoringProblem::new(
            case.clone(),
            base_dir,
            TailoringSpeeds::of(&settings),
            1.0,
            1.0,
            settings.downforce_band,
            DesignLimits::of(&settings),
        )?;
        let mut recorder = if k == 0 {
            SqliteRecorder::create(history_path, &names, &label)
        } else {
            SqliteRecorder::append(history_path, &names, &label)
        }?;
        plies.push(run_ply_count(case, base_dir, &settings, n, &mut recorder)?);
    }
    let car = Car::new(settings.car.clone())?;
    Ok(TailoringResult {
        case: case.case.name.clone(),
        turn_radius_m: car.turn_radius(settings.cornering_speed_m_s),
        evaluations: plies.iter().map(|p| p.optimum.evaluations).sum(),
        settings,
        plies,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

impl TailoringResult {
    /// Whether every optimum satisfies the downforce band (the study's requirement).
    pub fn all_feasible(&self) -> bool {
        self.plies.iter().all(|p| p.optimum.feasible)
    }
}
