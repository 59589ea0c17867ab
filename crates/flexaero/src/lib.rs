//! flexaero: the library users call.
//!
//! `case.toml` ──[`case::Case`]──▶ [`vehicle::Vehicle`] + [`vehicle::FlightCondition`]
//! ──[`study::Registry`] → a [`study::Study`]──▶ its typed output ──▶ `results/<case>/`
//! (the study's files, `report.html`, `study.json`, written atomically).
//!
//! - [`case`]: the typed, strictly parsed and validated case file; it knows neither the
//!   vehicle nor the studies (`[study]` names one by its kind). [`schema`] prints its
//!   reference, with every registered study's settings.
//! - [`vehicle`]: geometry, aero meshes, beams, transfers and reference values from a case;
//!   the flight condition, passed to every analysis.
//! - [`analysis`]: the static aeroelastic analysis every study builds on and its reduction to
//!   coefficients, stresses, failure, mass, deflection and twist.
//! - [`study`]: the plug-in interface ([`study::Study`], [`study::StudyOutput`],
//!   [`study::Outcome`]) and the [`study::Registry`] the command line, reports, sweeps,
//!   histories and the Python bindings dispatch through.
//! - [`studies`]: the shipped studies (static, sweep, polar, optimisation), one module each.
//! - [`report`]: the self-contained `report.html` framework (sections, SVG plots).
//! - [`results`]: atomic result folders and the ParaView writer.
//! - [`samples`]: canonical cases (the sailplane wing) shared by tests, benches and docs.

// `!(x > 0.0)` is the deliberate NaN-rejecting form of the input checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod airfoils;
pub mod analysis;
pub mod case;
pub mod error;
pub mod markup;
pub mod report;
pub mod results;
pub mod samples;
pub mod schema;
pub mod studies;
pub mod study;
pub mod vehicle;

pub use analysis::{StaticAnalysis, StaticResult, StaticSummary, run_static};
pub use case::Case;
pub use error::FlexaeroError;
pub use studies::registry;
pub use vehicle::{FlightCondition, Vehicle};
