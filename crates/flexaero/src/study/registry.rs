//! The registry of studies: the one place the command line, `flexaero report`, `flexaero
//! sweep`, `flexaero history` and the Python bindings find a study by its kind, parse its
//! settings, check, run and write it.

use std::path::{Path, PathBuf};

use super::{
    DiskFolder, MemoryFolder, Progress, ResultFile, ResultsFolder, STUDY_JSON, Study, StudyJob,
    StudyOutput, StudyRecord, scalars_json,
};
use crate::FlexaeroError;
use crate::case::Case;
use crate::results::{write_file_atomically, write_folder_atomically};
use crate::vehicle::FlightCondition;

/// A [`Study`] behind a trait object: what the registry holds.
pub trait DynStudy: Send + Sync {
    /// The study's kind.
    fn kind(&self) -> &'static str;
    /// What it computes, in one line.
    fn summary(&self) -> &'static str;
    /// The JSON schema of its settings.
    fn settings_schema(&self) -> schemars::Schema;
    /// Parses the case's `[study]` settings and checks them against the case.
    fn check(&self, case: &Case) -> Result<(), FlexaeroError>;
    /// Parses the settings and runs the study.
    fn run(&self, job: &StudyJob<'_>) -> Result<Box<dyn StudyOutput>, FlexaeroError>;
    /// `report.html` of a results folder it wrote.
    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError>;
    /// Its results folder's name for `case`.
    fn folder_name(&self, case: &Case) -> String;
    /// Whether it can resume from written results.
    fn restarts(&self) -> bool;
    /// Its recorded history of a results folder.
    fn history(&self, folder: &Path, csv: bool) -> Result<String, FlexaeroError>;
}

impl std::fmt::Debug for dyn DynStudy + '_ {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "study \"{}\"", self.kind())
    }
}

impl std::fmt::Debug for StudyRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} study written to {}", self.kind, self.dir.display())
    }
}

struct Entry<S: Study>(S);

/// The settings of study `S` from `case`'s `[study]` table, parsed strictly.
pub fn parse_settings<S: Study>(case: &Case) -> Result<S::Settings, FlexaeroError> {
    toml::Value::Table(case.study.settings.clone())
        .try_into()
        .map_err(|e: toml::de::Error| FlexaeroError::Parse {
            file: format!("[study] kind = \"{}\"", S::KIND),
            message: e.message().trim().to_string(),
        })
}

impl<S: Study> DynStudy for Entry<S> {
    fn kind(&self) -> &'static str {
        S::KIND
    }
    fn summary(&self) -> &'static str {
        S::SUMMARY
    }
    fn settings_schema(&self) -> schemars::Schema {
        schemars::schema_for!(S::Settings)
    }
    fn check(&self, case: &Case) -> Result<(), FlexaeroError> {
        self.0.check(case, &parse_settings::<S>(case)?)
    }
    fn run(&self, job: &StudyJob<'_>) -> Result<Box<dyn StudyOutput>, FlexaeroError> {
        let settings = parse_settings::<S>(job.case)?;
        Ok(Box::new(self.0.run(job, &settings)?))
    }
    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError> {
        self.0.report(folder)
    }
    fn folder_name(&self, case: &Case) -> String {
        self.0.folder_name(case)
    }
    fn restarts(&self) -> bool {
        self.0.restarts()
    }
    fn history(&self, folder: &Path, csv: bool) -> Result<String, FlexaeroError> {
        self.0.history(folder, csv)
    }
}

/// How the registry runs a case.
pub struct RunOptions<'a> {
    /// Folder under which `results/<folder>/` is written.
    pub out_root: &'a Path,
    /// Resume a study that records a history.
    pub restart: bool,
    /// Progress callback.
    pub progress: &'a (dyn Fn(Progress) + Sync),
}

/// A study that ran and was written.
pub struct StudyRun {
    /// Its kind.
    pub kind: &'static str,
    /// Its output.
    pub output: Box<dyn StudyOutput>,
    /// The results folder written.
    pub dir: PathBuf,
}

/// The studies a program knows, by kind.
#[derive(Default)]
pub struct Registry {
    studies: Vec<Box<dyn DynStudy>>,
}

impl Registry {
    /// A registry without studies.
    pub fn empty() -> Self {
        Self::default()
    }

    /// This registry with `study` added (replacing a study of the same kind).
    pub fn with<S: Study>(mut self, study: S) -> Self {
        self.studies.retain(|s| s.kind() != S::KIND);
        self.studies.push(Box::new(Entry(study)));
        self
    }

    /// The registered kinds, in registration order.
    pub fn kinds(&self) -> Vec<&'static str> {
        self.studies.iter().map(|s| s.kind()).collect()
    }

    /// Every registered study.
    pub fn studies(&self) -> impl Iterator<Item = &dyn DynStudy> {
        self.studies.iter().map(|s| s.as_ref())
    }

    /// The study of `kind`; an unknown kind is an error listing the known ones.
    pub fn get(&self, kind: &str) -> Result<&dyn DynStudy, FlexaeroError> {
        self.studies
            .iter()
            .find(|s| s.kind() == kind)
            .map(|s| s.as_ref())
            .ok_or_else(|| FlexaeroError::UnknownStudy {
                kind: kind.to_string(),
                known: self
                    .kinds()
                    .iter()
                    .map(|k| format!("\"{k}\""))
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Validates the case and checks its study's settings against it, without solving;
    /// returns the study.
    pub fn check(&self, case: &Case) -> Result<&dyn DynStudy, FlexaeroError> {
        case.validate()?;
        // The flight condition against the atmosphere and the models' Mach limit.
        FlightCondition::from_case(&case.flight)?;
        let study = self.get(&case.study.kind)?;
        study.check(case)?;
        Ok(study)
    }

    /// Checks and runs the case's study, without writing anything (a sweep's points).
    pub fn execute(&self, job: &StudyJob<'_>) -> Result<Box<dyn StudyOutput>, FlexaeroError> {
        self.check(job.case)?.run(job)
    }

    /// The results folder of `case` under `out_root`: `out_root/results/<folder name>`.
    pub fn results_dir(&self, case: &Case, out_root: &Path) -> Result<PathBuf, FlexaeroError> {
        let study = self.get(&case.study.kind)?;
        Ok(out_root.join("results").join(study.folder_name(case)))
    }

    /// Checks and runs the case's study and writes its results folder atomically
    /// ([`Self::write`]).
    pub fn run(
        &self,
        case: &Case,
        base_dir: &Path,
        options: &RunOptions<'_>,
    ) -> Result<StudyRun, FlexaeroError> {
        let study = self.check(case)?;
        if options.restart && !study.restarts() {
            let able: Vec<&str> = self
                .studies()
                .filter(|s| s.restarts())
                .map(|s| s.kind())
                .collect();
            return Err(FlexaeroError::Invalid {
                key: "--restart".into(),
                reason: format!(
                    "a {} study cannot be restarted; studies that record a history can: {}",
                    study.kind(),
                    able.join(", ")
                ),
            });
        }
        let dir = self.results_dir(case, options.out_root)?;
        let job = StudyJob {
            case,
            base_dir,
            registry: self,
            results_dir: &dir,
            restart: options.restart,
            progress: options.progress,
        };
        let output = study.run(&job)?;
        self.write(study.kind(), case, &dir, output.as_ref())?;
        Ok(StudyRun {
            kind: study.kind(),
            output,
            dir,
        })
    }

    /// Writes a study's results folder `dir` atomically: its files, `report.html` rendered
    /// from them exactly as `flexaero report` re-creates it, and `study.json`.
    pub fn write(
        &self,
        kind: &str,
        case: &Case,
        dir: &Path,
        output: &dyn StudyOutput,
    ) -> Result<(), FlexaeroError> {
        write_folder_atomically(dir, &self.folder_files(kind, case, dir, output)?)
    }

    /// Every file of the results folder `dir` of a study's output, as [`Self::write`] writes
    /// them: the study's files, `study.json` and `report.html`.
    pub fn folder_files(
        &self,
        kind: &str,
        case: &Case,
        dir: &Path,
        output: &dyn StudyOutput,
    ) -> Result<Vec<ResultFile>, FlexaeroError> {
        let study = self.get(kind)?;
        let mut files = output.files()?;
        files.push(record_file(kind, &case.case.name, output));
        let html = study.report(&MemoryFolder::new(dir, &files))?;
        files.push(ResultFile::text(REPORT_HTML, html));
        Ok(files)
    }

    /// The study that wrote the results folder `dir` (from its `study.json`).
    pub fn study_of(&self, dir: &Path) -> Result<&dyn DynStudy, FlexaeroError> {
        if !dir.is_dir() {
            return Err(FlexaeroError::io(dir, std::io::ErrorKind::NotFound.into()));
        }
        let folder = DiskFolder::new(dir);
        if !folder.contains(STUDY_JSON) {
            return Err(FlexaeroError::Invalid {
                key: dir.display().to_string(),
                reason: format!(
                    "has no {STUDY_JSON}: not a flexaero results folder, or one written by a \
                     version before 0.2 (run the case again)"
                ),
            });
        }
        self.get(&StudyRecord::read(&folder)?.kind)
    }

    /// Re-creates `dir/report.html` from the folder's files (atomically: a failure leaves the
    /// old report); returns the report's path.
    pub fn report(&self, dir: &Path) -> Result<PathBuf, FlexaeroError> {
        let html = self.study_of(dir)?.report(&DiskFolder::new(dir))?;
        let path = dir.join(REPORT_HTML);
        write_file_atomically(&path, html.as_bytes())?;
        Ok(path)
    }

    /// The recorded history of the results folder `path` (or of the folder holding the file
    /// `path`, e.g. its `history.sqlite`), as a table or CSV.
    /// A folder without `study.json` but with a `history.sqlite` (a history recorded by
    /// flexaero-opt's recorder outside a study, e.g. from a script) is read as such.
    pub fn history(&self, path: &Path, csv: bool) -> Result<String, FlexaeroError> {
        let dir = if path.is_file() {
            path.parent().unwrap_or(Path::new("."))
        } else {
            path
        };
        let bare = dir.join(flexaero_opt::HISTORY_FILE_NAME);
        if !dir.join(STUDY_JSON).is_file() && bare.is_file() {
            return Ok(if csv {
                flexaero_opt::history_csv(&bare)?
            } else {
                flexaero_opt::history_table(&bare)?
            });
        }
        self.study_of(dir)?.history(dir, csv)
    }
}

/// `study.json` of a study's output.
pub fn record_file(kind: &str, case: &str, output: &dyn StudyOutput) -> ResultFile {
    let record = StudyRecord {
        kind: kind.to_string(),
        flexaero_version: env!("CARGO_PKG_VERSION").to_string(),
        case: case.to_string(),
        outcome: output.outcome(),
        scalars: scalars_json(&output.scalars()),
    };
    ResultFile::text(
        STUDY_JSON,
        serde_json::to_string_pretty(&record).unwrap_or_default(),
    )
}

/// File name of the HTML report of every results folder.
pub const REPORT_HTML: &str = "report.html";
