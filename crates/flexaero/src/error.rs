//! Errors of the flexaero library: bad input, named by its case key, value and valid range,
//! and failures of the layers below, each with its source.
//!
//! Outcomes of a study that ran (a coupled solution that did not converge, an optimisation
//! that stopped, an untrimmable condition) are not errors: they are the study's
//! [`crate::study::Outcome`].

/// Why a case could not be read, built or run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FlexaeroError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A file is not valid TOML, JSON or CSV, or does not match its schema.
    #[error("{file}: {message}")]
    Parse {
        /// The file (or table) read.
        file: String,
        /// The parser's message (with line, column and key where it has them).
        message: String,
    },
    /// A value outside its valid range.
    #[error("{key} = {value} is out of range: valid {range}")]
    OutOfRange {
        /// The case key, e.g. `surface[0].span_m`.
        key: String,
        /// The value given.
        value: f64,
        /// The valid range.
        range: String,
    },
    /// A value that is invalid for another reason.
    #[error("{key}: {reason}")]
    Invalid {
        /// The case key.
        key: String,
        /// Why.
        reason: String,
    },
    /// `[study] kind` names no registered study.
    #[error("study.kind = \"{kind}\" is not a study: valid {known}")]
    UnknownStudy {
        /// The kind given.
        kind: String,
        /// The registered kinds, comma separated.
        known: String,
    },
    /// The geometry could not be built.
    #[error("surface '{surface}': {source}")]
    Geometry {
        /// The surface or body.
        surface: String,
        /// The geometry error.
        source: flexaero_geom::GeomError,
    },
    /// The structural model could not be built.
    #[error("surface '{surface}' structure: {source}")]
    Structure {
        /// The surface.
        surface: String,
        /// The structural error.
        source: flexaero_struct::StructError,
    },
    /// The flight condition lies outside the standard atmosphere's range.
    #[error("{key}: {source}")]
    Atmosphere {
        /// The case key (`flight.altitude_m`).
        key: String,
        /// The atmosphere's error.
        source: flexaero_core::CoreError,
    },
    /// The analysis failed for a reason other than non-convergence.
    #[error(transparent)]
    Couple(#[from] flexaero_couple::CoupleError),
    /// An aerodynamic model rejected its input.
    #[error(transparent)]
    Aero(#[from] flexaero_aero::AeroError),
    /// The optimisation driver or its history failed (bad settings, an unreadable history).
    #[error("optimisation: {0}")]
    Optimisation(#[from] flexaero_opt::OptError),
    /// A results database could not be written or read.
    #[error("{path}: {source}")]
    Database {
        /// The database file.
        path: String,
        /// SQLite's error.
        source: rusqlite::Error,
    },
    /// One point of a sweep failed; `at` names the point's values.
    #[error("sweep point {index} ({at}): {source}")]
    SweepPoint {
        /// Position of the point in the grid.
        index: usize,
        /// The swept keys and values of the point.
        at: String,
        /// Why the point failed.
        source: Box<FlexaeroError>,
    },
    /// A study defined outside this crate failed with an error of its own.
    #[error("{kind} study: {source}")]
    Study {
        /// The study's kind.
        kind: &'static str,
        /// The study's error.
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
}

impl FlexaeroError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
