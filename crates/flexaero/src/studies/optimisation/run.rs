//! Running an optimisation: the driver with the SQLite recorder, the outcome and the
//! baseline-versus-optimum comparison.

use std::path::Path;

use flexaero_opt::{
    Algorithm, DriverOptions, FailureReason, NloptDriver, OptimizationResult, OptimizationStatus,
    Problem, SqliteRecorder, StopCriterion,
};
use serde::{Deserialize, Serialize};

use super::problem::{AerostructuralProblem, DesignFunctions};
use super::settings::{AlgorithmKind, FunctionKind, VariableKind};
use crate::FlexaeroError;

/// File names of an optimisation's results folder.
pub const OPTIMISATION_JSON: &str = "optimisation.json";
/// The baseline-versus-optimum table.
pub const OPTIMISATION_TABLE: &str = "optimisation.md";
/// The case file with the optimum design applied.
pub const OPTIMUM_CASE: &str = "optimum.toml";

/// One row of the baseline-versus-optimum table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparisonRow {
    /// Quantity and unit.
    pub quantity: String,
    /// Baseline value.
    pub baseline: f64,
    /// Optimum value.
    pub optimum: f64,
}

/// The outcome of an optimisation run (`optimisation.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct OptimisationOutcome {
    /// Case name.
    pub case: String,
    /// Driver.
    pub algorithm: String,
    /// How the driver ended, in words.
    pub status: String,
    /// True when the driver converged to a feasible point.
    pub converged: bool,
    /// Evaluations of the coupled model with derivatives (this run).
    pub evaluations: usize,
    /// Wall time of the driver [s].
    pub wall_time_s: f64,
    /// Fixed weight W0 [N].
    #[serde(rename = "fixed_weight_N")]
    pub fixed_weight: f64,
    /// Whether the run resumed from a recorded design.
    pub restarted: bool,
    /// Design-variable names, optimiser order.
    pub variables: Vec<String>,
    /// Baseline design.
    pub baseline_x: Vec<f64>,
    /// Optimum design.
    pub optimum_x: Vec<f64>,
    /// Objective at the optimum.
    pub objective: f64,
    /// Largest scaled constraint violation at the optimum.
    pub max_violation: f64,
    /// Present when a design outside the model (coupled solution or adjoint not converged)
    /// stopped the driver: that design and why; the "optimum" is then the last design
    /// recorded before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_reason: Option<String>,
    /// Baseline versus optimum.
    pub comparison: Vec<ComparisonRow>,
}

/// The driver's status in words.
pub fn status_text(s: &OptimizationStatus) -> String {
    match s {
        OptimizationStatus::Converged { criterion } => format!(
            "converged ({})",
            match criterion {
                StopCriterion::ObjectiveTolerance => "objective change below tolerance",
                StopCriterion::StepTolerance => "step below tolerance",
                StopCriterion::Optimality => "optimality test",
                _ => "convergence test",
            }
        ),
        OptimizationStatus::Infeasible { max_violation } => {
            format!("stopped at an infeasible point (max violation {max_violation:.3e})")
        }
        OptimizationStatus::IterationLimit => "iteration limit reached".into(),
        OptimizationStatus::TimeLimit => "time limit reached".into(),
        OptimizationStatus::Failed { reason } => format!(
            "driver failed ({})",
            match reason {
                FailureReason::RoundoffLimited => "round-off limited",
                FailureReason::Generic => "SLSQP subproblem failed",
                FailureReason::OutOfMemory => "out of memory",
                FailureReason::InvalidArguments => "invalid arguments",
                _ => "unknown",
            }
        ),
        _ => "ended".into(),
    }
}

/// The driver's options from the settings.
pub fn driver_options(problem: &AerostructuralProblem) -> DriverOptions {
    let spec = problem.spec();
    let algorithm = match spec.algorithm {
        AlgorithmKind::Slsqp => Algorithm::Slsqp,
        AlgorithmKind::Mma => Algorithm::Mma,
        AlgorithmKind::Ccsaq => Algorithm::Ccsaq,
    };
    DriverOptions {
        ftol_rel: spec.tolerance,
        xtol_rel: 0.0,
        max_iterations: spec.max_iterations,
        ..DriverOptions::with_algorithm(algorithm)
    }
}

/// Runs the driver on `problem` from `x0`, recording into `history` (created, or appended to
/// when `restart`).
pub fn optimise(
    problem: &mut AerostructuralProblem,
    x0: &[f64],
    history: &Path,
    restart: bool,
) -> Result<OptimizationResult, FlexaeroError> {
    let options = driver_options(problem);
    let label = options.algorithm.name();
    let mut recorder = if restart {
        SqliteRecorder::append(history, &*problem, label)
    } else {
        SqliteRecorder::create(history, &*problem, label)
    }?;
    Ok(NloptDriver::new(options).minimize(problem, x0, &mut recorder)?)
}

/// The baseline-versus-optimum rows.
pub fn comparison(
    problem: &AerostructuralProblem,
    base_x: &[f64],
    base: &DesignFunctions,
    opt_x: &[f64],
    opt: &DesignFunctions,
) -> Vec<ComparisonRow> {
    let mut rows = Vec::new();
    let value = |f: &DesignFunctions, k: FunctionKind| f.get(k).map_or(f64::NAN, |q| q.value);
    let mut push = |quantity: &str, scale: f64, k: FunctionKind| {
        rows.push(ComparisonRow {
            quantity: quantity.into(),
            baseline: scale * value(base, k),
            optimum: scale * value(opt, k),
        });
    };
    push("sink speed [m/s]", 1.0, FunctionKind::SinkSpeed);
    push("CL", 1.0, FunctionKind::Cl);
    push("CD", 1.0, FunctionKind::Cd);
    push("CL/CD", 1.0, FunctionKind::LiftOverDrag);
    push("aspect ratio", 1.0, FunctionKind::AspectRatio);
    push("spar mass [kg]", 1.0, FunctionKind::StructuralMass);
    push("failure (KS, <= 0 safe)", 1.0, FunctionKind::Failure);
    push("lift / weight", 1.0, FunctionKind::LiftOverWeight);
    push("glide range [km]", 1e-3, FunctionKind::Range);
    push("endurance [min]", 1.0 / 60.0, FunctionKind::Endurance);
    for (j, slot) in problem.slots().iter().enumerate() {
        let (label, scale) = match slot.kind {
            VariableKind::WallThicknessM => (format!("{} [mm]", problem.variables()[j].name), 1e3),
            _ => (problem.variables()[j].name.clone(), 1.0),
        };
        rows.push(ComparisonRow {
            quantity: label,
            baseline: scale * base_x[j],
            optimum: scale * opt_x[j],
        });
    }
    rows
}

/// The baseline-versus-optimum table as Markdown.
pub fn comparison_markdown(outcome: &OptimisationOutcome) -> String {
    let mut s = format!(
        "# Optimisation of {}\n\n{} — {} in {} evaluations ({:.2} s); W0 = {:.2} N\n\n\
         | quantity | baseline | optimum | change |\n|---|---:|---:|---:|\n",
        outcome.case,
        outcome.algorithm,
        outcome.status,
        outcome.evaluations,
        outcome.wall_time_s,
        outcome.fixed_weight
    );
    for r in &outcome.comparison {
        let change = if r.baseline.abs() > 1e-12 {
            format!("{:+.1} %", 100.0 * (r.optimum / r.baseline - 1.0))
        } else {
            String::new()
        };
        s.push_str(&format!(
            "| {} | {:.5} | {:.5} | {} |\n",
            r.quantity, r.baseline, r.optimum, change
        ));
    }
    s
}
