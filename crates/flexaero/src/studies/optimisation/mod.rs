//! Gradient-based design optimisation (`[study] kind = "optimisation"`, or the older
//! `[optimisation]` table).
//!
//! The design variables act on the case (α, speed, taper, span, sweep, dihedral, twist /
//! chord-scale / wall-thickness B-spline control points); each evaluation converges the
//! coupled static solution and, for the gradients, solves one coupled adjoint per base
//! function (lift, induced and viscous drag, KS failure, mass, tip deflection) of
//! [`flexaero_couple::adjoint`]. The exact mesh sensitivities of the planform
//! ([`flexaero_geom::SurfaceDefinition::mesh_sensitivities`]) and the B-spline basis chain the
//! adjoint's derivatives to the design variables; composite functions (C_L, sink speed,
//! range, endurance) follow by the chain rule ([`quantity`]). The drivers and the recorder are
//! flexaero-opt's; it knows nothing of the physics.
//!
//! Files: `history.sqlite` (every evaluation; `--restart` resumes from its last design),
//! `optimisation.json`, `optimisation.md`, `optimum.toml` and the static analyses of the
//! baseline and the optimum in `baseline/` and `optimum/`.

pub mod problem;
pub mod quantity;
pub mod report;
pub mod run;
pub mod settings;

use std::path::Path;
use std::time::Instant;

use flexaero_opt::{HISTORY_FILE_NAME, Problem, last_design};

use crate::FlexaeroError;
use crate::case::{Case, StudyTable};
use crate::results::{ScratchFile, scratch_path};
use crate::studies::static_study::{StaticOutput, analyse_case};
use crate::study::{Outcome, ResultFile, ResultsFolder, Scalar, Study, StudyJob, StudyOutput};
pub use problem::{AerostructuralProblem, DESIGN_TOLERANCE, DesignFunctions, DesignStop};
pub use report::OptimisationRecord;
pub use run::{
    OPTIMISATION_JSON, OPTIMISATION_TABLE, OPTIMUM_CASE, OptimisationOutcome, comparison_markdown,
};
pub use settings::{FunctionKind, OptimisationSettings, VariableKind};

/// The optimisation study.
pub struct OptimisationStudy;

/// How the driver's run ended: by its own test, or stopped by a design outside the model
/// (with the last design recorded before it and this run's number of evaluations).
enum Ended {
    Driver(flexaero_opt::OptimizationResult),
    Stopped(DesignStop, Option<(flexaero_opt::IterationRecord, usize)>),
}

/// A finished optimisation: the outcome, the case at the optimum, the production analyses of
/// both designs and the recorded history.
pub struct OptimisationOutput {
    /// The outcome (`optimisation.json`).
    pub outcome: OptimisationOutcome,
    /// The case with the optimum design applied (and the same study: running it continues
    /// the optimisation from the optimum).
    pub optimum_case: Case,
    /// Production analysis of the baseline.
    pub baseline: StaticOutput,
    /// Production analysis of the optimum.
    pub optimum: StaticOutput,
    /// `history.sqlite` as written.
    pub history: Vec<u8>,
}

impl Study for OptimisationStudy {
    const KIND: &'static str = "optimisation";
    const SUMMARY: &'static str = "gradient-based design optimisation of the vehicle with exact \
        coupled-adjoint gradients (NLopt SLSQP, MMA, CCSAQ), history and restart";
    type Settings = OptimisationSettings;
    type Output = OptimisationOutput;

    fn check(&self, case: &Case, settings: &OptimisationSettings) -> Result<(), FlexaeroError> {
        settings.validate(case.study.table)?;
        problem::design_slots(case, settings).map(|_| ())
    }

    fn run(
        &self,
        job: &StudyJob<'_>,
        settings: &OptimisationSettings,
    ) -> Result<OptimisationOutput, FlexaeroError> {
        let case = job.case;
        let mut problem = AerostructuralProblem::new(case, settings, job.base_dir)?;
        // The history is recorded next to the results folder while the driver runs and moves
        // into it with the rest of the files; a restart continues the folder's history.
        let live = ScratchFile::new(scratch_path(job.results_dir, "history.sqlite"));
        let baseline_x = problem.baseline();
        let x0 = if job.restart {
            let recorded = job.results_dir.join(HISTORY_FILE_NAME);
            std::fs::copy(&recorded, live.path()).map_err(|e| FlexaeroError::Invalid {
                key: "--restart".into(),
                reason: format!("{}: {e} (run without --restart first)", recorded.display()),
            })?;
            last_design(live.path())?.ok_or_else(|| FlexaeroError::Invalid {
                key: "--restart".into(),
                reason: format!("{} holds no recorded design", recorded.display()),
            })?
        } else {
            baseline_x.clone()
        };
        if x0.len() != baseline_x.len() {
            return Err(FlexaeroError::Invalid {
                key: "--restart".into(),
                reason: format!(
                    "the recorded design has {} variables, the case {}",
                    x0.len(),
                    baseline_x.len()
                ),
            });
        }
        let start = Instant::now();
        let ended = match run::optimise(&mut problem, &x0, live.path(), job.restart) {
            Ok(result) => Ended::Driver(result),
            // A design outside the model (its coupled solution or adjoint did not converge)
            // stopped the driver: an outcome, reported at the last design recorded before it.
            Err(_) if problem.stopped.is_some() => {
                let entries = flexaero_opt::read_history(live.path())?.entries;
                let last = entries.last().map(|e| {
                    let this_run = entries.iter().filter(|o| o.run == e.run).count();
                    (e.record.clone(), this_run)
                });
                Ended::Stopped(problem.stopped.clone().expect("checked"), last)
            }
            Err(e) => return Err(e),
        };
        let wall = start.elapsed().as_secs_f64();
        let (x, status, converged, evaluations, objective, max_violation, stop_reason) =
            match &ended {
                Ended::Driver(r) => (
                    r.x.clone(),
                    run::status_text(&r.status),
                    r.status.is_converged(),
                    r.iterations,
                    r.objective,
                    r.max_violation,
                    None,
                ),
                Ended::Stopped(stop, last) => {
                    let reason = format!(
                        "stopped at the design [{}]: {}",
                        stop.x
                            .iter()
                            .map(|v| format!("{v}"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        stop.reason
                    );
                    let (x, objective, max_violation, evaluations) = match last {
                        Some((r, n)) => (r.x.clone(), r.objective, r.max_violation, *n),
                        None => (x0.clone(), f64::NAN, f64::NAN, 0),
                    };
                    (
                        x,
                        reason.clone(),
                        false,
                        evaluations,
                        objective,
                        max_violation,
                        Some(reason),
                    )
                }
            };
        let base_f = problem.functions(&baseline_x, false)?;
        let opt_f = problem.functions(&x, false)?;
        // An optimum beyond the linear model's range is not a result.
        let (status, converged, stop_reason) = match (&opt_f.outside_model, stop_reason) {
            (Some(why), None) => {
                let reason = format!("the optimum lies {why}");
                (reason.clone(), false, Some(reason))
            }
            (_, stop) => (status, converged, stop),
        };
        let outcome = OptimisationOutcome {
            case: case.case.name.clone(),
            algorithm: run::driver_options(&problem).algorithm.name().to_string(),
            status,
            converged,
            evaluations,
            wall_time_s: wall,
            fixed_weight: problem.fixed_weight(),
            restarted: job.restart,
            variables: problem.variables().iter().map(|v| v.name.clone()).collect(),
            baseline_x: baseline_x.clone(),
            optimum_x: x.clone(),
            objective,
            max_violation,
            stop_reason,
            comparison: run::comparison(&problem, &baseline_x, &base_f, &x, &opt_f),
        };
        let static_case = |c: &Case| c.with_study(StudyTable::default());
        let optimum_case = problem.case_at(&x)?;
        Ok(OptimisationOutput {
            outcome,
            baseline: analyse_case(&static_case(case), job.base_dir)?,
            optimum: analyse_case(&static_case(&optimum_case), job.base_dir)?,
            optimum_case,
            history: live.read()?,
        })
    }

    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError> {
        OptimisationRecord::read(folder)?.report().to_html()
    }

    fn restarts(&self) -> bool {
        true
    }

    fn history(&self, folder: &Path, csv: bool) -> Result<String, FlexaeroError> {
        let path = folder.join(HISTORY_FILE_NAME);
        Ok(if csv {
            flexaero_opt::history_csv(&path)?
        } else {
            flexaero_opt::history_table(&path)?
        })
    }
}

impl StudyOutput for OptimisationOutput {
    fn outcome(&self) -> Outcome {
        if self.outcome.converged {
            Outcome::Done
        } else {
            Outcome::NotConverged {
                reason: format!("the optimisation {}", self.outcome.status),
            }
        }
    }

    fn scalars(&self) -> Vec<Scalar> {
        let o = &self.outcome;
        let mut out = vec![
            Scalar::number("objective", o.objective),
            Scalar::number("max_violation", o.max_violation),
            Scalar::count("evaluations", o.evaluations),
            Scalar::flag("converged", o.converged),
            Scalar::text("status", o.status.clone()),
            Scalar::number("fixed_weight_N", o.fixed_weight),
        ];
        for (name, x) in o.variables.iter().zip(&o.optimum_x) {
            out.push(Scalar::number(format!("optimum.{name}"), *x));
        }
        out
    }

    fn files(&self) -> Result<Vec<ResultFile>, FlexaeroError> {
        let json =
            serde_json::to_string_pretty(&self.outcome).map_err(|e| FlexaeroError::Invalid {
                key: OPTIMISATION_JSON.into(),
                reason: e.to_string(),
            })?;
        let mut files = vec![
            ResultFile::bytes(HISTORY_FILE_NAME, self.history.clone()),
            ResultFile::text(OPTIMISATION_JSON, json),
            ResultFile::text(OPTIMISATION_TABLE, comparison_markdown(&self.outcome)),
            ResultFile::text(OPTIMUM_CASE, self.optimum_case.to_toml()?),
        ];
        files.extend(
            self.baseline
                .subfolder_files("baseline", &self.outcome.case)?,
        );
        files.extend(
            self.optimum
                .subfolder_files("optimum", &self.outcome.case)?,
        );
        Ok(files)
    }

    fn summary_text(&self) -> String {
        comparison_markdown(&self.outcome)
    }

    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.outcome).unwrap_or(serde_json::Value::Null)
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
