//! Studies as plug-ins: every capability of flexaero (the static analysis, sweeps, polars,
//! optimisation, the F1 tailoring study, and later trim, modes, time simulation, flutter) is
//! one type implementing [`Study`] and one entry of a [`Registry`]. The command line,
//! `flexaero report`, `flexaero sweep`, `flexaero history` and the Python bindings dispatch
//! through the registry and know no study by name.
//!
//! A study has
//! - a `kind` (`[study] kind = "…"` in a case file) and typed settings, the rest of `[study]`,
//!   with their schema (printed by `flexaero schema`),
//! - a `check` of those settings against the case (`flexaero check`, and before every run),
//! - a `run` giving its typed output, which says how it ended ([`Outcome`]: done, or ran but
//!   did not converge → exit 0 / 1), what its scalars are (for tables, sweep rows, history and
//!   `study.json`) and which files it writes ([`ResultFile`], written atomically as one folder
//!   by the registry, with `report.html` and `study.json`),
//! - a report rendered from its results folder alone, so `flexaero report DIR` re-creates it,
//! - optionally a recorded history (`flexaero history DIR`).

pub mod folder;
pub mod registry;

use std::any::Any;
use std::path::Path;

use schemars::JsonSchema;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::FlexaeroError;
use crate::case::Case;
pub use crate::results::ResultFile;
pub use folder::{
    DiskFolder, MemoryFolder, ResultsFolder, STUDY_JSON, StudyRecord, with_file_on_disk,
};
pub use registry::{DynStudy, REPORT_HTML, Registry, RunOptions, StudyRun, record_file};

/// How a study that ran ended. Errors (bad input, a failed write) are not outcomes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum Outcome {
    /// Every requirement met (exit code 0).
    Done,
    /// The study ran but a requirement failed (exit code 1): a coupled solution did not
    /// converge, an optimisation stopped before convergence, points of a sweep did not
    /// converge. `reason` says which, with the residuals where there are any.
    NotConverged {
        /// What did not converge, for people.
        reason: String,
    },
}

impl Outcome {
    /// True for [`Outcome::Done`].
    pub fn is_done(&self) -> bool {
        matches!(self, Outcome::Done)
    }

    /// The outcome in words.
    pub fn describe(&self) -> String {
        match self {
            Outcome::Done => "done".into(),
            Outcome::NotConverged { reason } => format!("not converged: {reason}"),
        }
    }
}

/// The value of a [`Scalar`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ScalarValue {
    /// A count (iterations, evaluations).
    Count(u64),
    /// A yes/no result (converged, feasible).
    Flag(bool),
    /// A number in the unit its name carries.
    Number(f64),
    /// A word or phrase (a status).
    Text(String),
}

impl ScalarValue {
    /// The value as a number: counts and flags (0/1) convert, text is NaN.
    pub fn as_f64(&self) -> f64 {
        match self {
            ScalarValue::Number(v) => *v,
            ScalarValue::Count(n) => *n as f64,
            ScalarValue::Flag(b) => f64::from(u8::from(*b)),
            ScalarValue::Text(_) => f64::NAN,
        }
    }
}

/// One scalar result of a study: a sweep column, a history field, an entry of `study.json`.
/// Names follow the results' convention (`CL`, `tip_deflection_m`, `sink_speed_m_s`).
#[derive(Debug, Clone, PartialEq)]
pub struct Scalar {
    /// The name, with its unit where it has one.
    pub name: String,
    /// The value.
    pub value: ScalarValue,
}

impl Scalar {
    /// A number.
    pub fn number(name: impl Into<String>, value: f64) -> Self {
        Self {
            name: name.into(),
            value: ScalarValue::Number(value),
        }
    }
    /// A count.
    pub fn count(name: impl Into<String>, value: usize) -> Self {
        Self {
            name: name.into(),
            value: ScalarValue::Count(value as u64),
        }
    }
    /// A flag.
    pub fn flag(name: impl Into<String>, value: bool) -> Self {
        Self {
            name: name.into(),
            value: ScalarValue::Flag(value),
        }
    }
    /// A text.
    pub fn text(name: impl Into<String>, value: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value: ScalarValue::Text(value.into()),
        }
    }
}

/// Progress of a running study: `done` of `total` units (sweep points, evaluations).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Units finished.
    pub done: usize,
    /// Units in all (0: unknown).
    pub total: usize,
}

/// Everything a study's run may use besides its settings.
pub struct StudyJob<'a> {
    /// The case (validated, with the study's settings already checked).
    pub case: &'a Case,
    /// Folder that relative file names of the case resolve against.
    pub base_dir: &'a Path,
    /// The registry the study was found in (a sweep runs its points' studies through it).
    pub registry: &'a Registry,
    /// The folder the results will be written to. A study may keep live files beside it
    /// (hidden, removed when it finishes) and, on `restart`, read its previous results in it.
    pub results_dir: &'a Path,
    /// Resume from the results already in `results_dir` (studies that record a history).
    pub restart: bool,
    /// Called as the study advances (a progress bar; the library prints nothing).
    pub progress: &'a (dyn Fn(Progress) + Sync),
}

/// A study: typed settings from `[study]`, a run, a typed output, a report and (optionally)
/// a history. Implement this and add the type to a [`Registry`]; nothing else changes.
pub trait Study: Send + Sync + 'static {
    /// `[study] kind = "…"`.
    const KIND: &'static str;
    /// One line for `flexaero schema`: what the study computes.
    const SUMMARY: &'static str;
    /// The settings: every key of `[study]` but `kind`, parsed strictly (unknown keys are
    /// errors); their doc comments are the schema's.
    type Settings: DeserializeOwned + JsonSchema + Send + Sync;
    /// The typed result.
    type Output: StudyOutput;

    /// Checks `settings` against `case` without solving (ranges, references to the case's
    /// surfaces, what the study supports); one error naming the key, the value and the range.
    fn check(&self, case: &Case, settings: &Self::Settings) -> Result<(), FlexaeroError>;

    /// Runs the study.
    fn run(
        &self,
        job: &StudyJob<'_>,
        settings: &Self::Settings,
    ) -> Result<Self::Output, FlexaeroError>;

    /// `report.html` of a results folder this study wrote, from the folder's files alone.
    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError>;

    /// The results folder's name for `case` (default: the case name).
    fn folder_name(&self, case: &Case) -> String {
        case.case.name.clone()
    }

    /// Whether a run can resume from the results already written (`--restart`); default no.
    fn restarts(&self) -> bool {
        false
    }

    /// The recorded history of a results folder as a table (or CSV with `csv`), for
    /// `flexaero history`; studies without one answer with an error saying so.
    fn history(&self, folder: &Path, csv: bool) -> Result<String, FlexaeroError> {
        let _ = csv;
        Err(FlexaeroError::Invalid {
            key: folder.display().to_string(),
            reason: format!("a {} study records no history", Self::KIND),
        })
    }
}

/// The typed result of a study, as the registry and the command line see it.
pub trait StudyOutput: Send + Any {
    /// How the study ended.
    fn outcome(&self) -> Outcome;
    /// Its scalar results, in a stable order.
    fn scalars(&self) -> Vec<Scalar>;
    /// The files of its results folder (the registry adds `report.html` and `study.json`).
    fn files(&self) -> Result<Vec<ResultFile>, FlexaeroError>;
    /// A summary table for people (the command line prints it).
    fn summary_text(&self) -> String;
    /// The result as JSON (`--json`).
    fn to_json(&self) -> serde_json::Value;
    /// The concrete output, for callers that know the study (tests, the Python bindings).
    fn as_any(&self) -> &dyn Any;
}

/// The scalars as a JSON object (non-finite numbers as null).
pub fn scalars_json(scalars: &[Scalar]) -> serde_json::Value {
    let mut map = serde_json::Map::new();
    for s in scalars {
        let v = match &s.value {
            ScalarValue::Number(x) if !x.is_finite() => serde_json::Value::Null,
            other => serde_json::to_value(other).unwrap_or(serde_json::Value::Null),
        };
        map.insert(s.name.clone(), v);
    }
    serde_json::Value::Object(map)
}
