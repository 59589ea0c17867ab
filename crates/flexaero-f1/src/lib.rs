//! flexaero-f1: the Formula One rear-wing application — the aeroelastic tailoring study of a
//! composite rear wing and the point-mass car that judges it — as a flexaero study plug-in
//! (`[study] kind = "tailoring"`, or the older `[tailoring]` table).
//!
//! [`settings::TailoringSettings`] ──▶ for each ply count: benchmark sweep
//! ([`study::speed_sweep`]) → surrogate optimisation of V1–V4 ([`problem::TailoringProblem`]
//! through `flexaero_surrogate::minimize_surrogate`, history in `history.sqlite`) → stacking
//! recovery (`closest_stacking_discrete`), re-analysis of the closest stackings and a local
//! search on the angle grid (`flexaero_struct::laminate::refine_stacking`) → car performance
//! ([`car::Car`]) ──▶ [`study::TailoringResult`] ──[`results`]──▶ `speed_sweep.csv`,
//! `speed_sweep.md`, `summary.md`, `tailoring.json`; [`report`] reads them back.
//!
//! The study joins a registry with `flexaero::registry().with(TailoringStudy)`
//! ([`registry`] does it); nothing in flexaero knows it.

pub mod car;
pub mod problem;
pub mod report;
pub mod results;
pub mod settings;
pub mod study;

use flexaero::FlexaeroError;
use flexaero::case::Case;
use flexaero::results::{ScratchFile, scratch_path};
use flexaero::study::{
    Outcome, Registry, ResultFile, ResultsFolder, Scalar, Study, StudyJob, StudyOutput,
};
use flexaero_opt::HISTORY_FILE_NAME;

pub use car::{AccelerationRun, Car, WingPolar};
pub use problem::TailoringProblem;
pub use report::TailoringRecord;
pub use settings::{CarCase, TailoringSettings};
pub use study::{PlyStudy, TailoringResult, run_tailoring};

/// The F1 rear-wing tailoring study.
pub struct TailoringStudy;

/// flexaero's shipped studies and the tailoring study.
pub fn registry() -> Registry {
    flexaero::registry().with(TailoringStudy)
}

/// A finished tailoring study and its optimisation history.
pub struct TailoringOutput {
    /// The result.
    pub result: TailoringResult,
    /// `history.sqlite` as written.
    pub history: Vec<u8>,
}

impl Study for TailoringStudy {
    const KIND: &'static str = "tailoring";
    const SUMMARY: &'static str = "F1 rear-wing aeroelastic tailoring: surrogate optimisation of \
        the composite skin's lamination parameters per ply count, stacking recovery, speed \
        sweeps and a point-mass car";
    type Settings = TailoringSettings;
    type Output = TailoringOutput;

    fn check(&self, case: &Case, settings: &TailoringSettings) -> Result<(), FlexaeroError> {
        settings.validate(case.study.table)?;
        problem::skin_of(case).map(|_| ())
    }

    fn run(
        &self,
        job: &StudyJob<'_>,
        settings: &TailoringSettings,
    ) -> Result<TailoringOutput, FlexaeroError> {
        // The history is recorded next to the results folder and moves into it with the rest.
        let history = ScratchFile::new(scratch_path(job.results_dir, "history.sqlite"));
        let result = run_tailoring(job.case, settings, job.base_dir, history.path())?;
        Ok(TailoringOutput {
            result,
            history: history.read()?,
        })
    }

    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError> {
        TailoringRecord::read(folder)?.report().to_html()
    }

    fn history(&self, folder: &std::path::Path, csv: bool) -> Result<String, FlexaeroError> {
        let path = folder.join(HISTORY_FILE_NAME);
        Ok(if csv {
            flexaero_opt::history_csv(&path)?
        } else {
            flexaero_opt::history_table(&path)?
        })
    }
}

impl StudyOutput for TailoringOutput {
    fn outcome(&self) -> Outcome {
        let infeasible: Vec<String> = self
            .result
            .plies
            .iter()
            .filter(|p| !p.optimum.feasible)
            .map(|p| p.n_plies.to_string())
            .collect();
        if infeasible.is_empty() {
            Outcome::Done
        } else {
            Outcome::NotConverged {
                reason: format!(
                    "the optimum of {} plies misses the downforce band",
                    infeasible.join(", ")
                ),
            }
        }
    }

    fn scalars(&self) -> Vec<Scalar> {
        let mut out = vec![
            Scalar::count("evaluations", self.result.evaluations),
            Scalar::number("wall_time_s", self.result.wall_time_s),
        ];
        for p in &self.result.plies {
            for c in &p.comparison {
                out.push(Scalar::number(
                    format!("CDi_reduction_{}_plies_{}", p.n_plies, c.wing),
                    c.cdi_reduction,
                ));
            }
        }
        out
    }

    fn files(&self) -> Result<Vec<ResultFile>, FlexaeroError> {
        let r = &self.result;
        Ok(vec![
            ResultFile::text(results::SPEED_SWEEP_CSV, results::speed_sweep_csv(r)),
            ResultFile::text(results::SPEED_SWEEP_MD, results::speed_sweep_markdown(r)),
            ResultFile::text(results::SUMMARY_MD, results::summary_markdown(r)),
            ResultFile::text(results::TAILORING_JSON, results::tailoring_json(r)),
            ResultFile::bytes(HISTORY_FILE_NAME, self.history.clone()),
        ])
    }

    fn summary_text(&self) -> String {
        results::summary_markdown(&self.result)
    }

    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.result).unwrap_or(serde_json::Value::Null)
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
