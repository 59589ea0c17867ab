//! The static aeroelastic study (`[study] kind = "static"`, and every case without a
//! `[study]`): one coupled equilibrium of the vehicle in the case's flight condition.
//!
//! Files: `summary.json` (the scalars of [`crate::analysis::StaticSummary`]), `spanwise.csv`,
//! `geometry.json` (undeformed and deformed meshes and beams), `aero.vtu` (or the panel
//! method's `surface_cp.vtu` and `surface_cp.csv`), `structure.vtu`; the report ([`report`])
//! reads them back.

pub mod paraview;
pub mod report;

use std::fmt::Write as _;

use schemars::JsonSchema;
use serde::Deserialize;

use crate::FlexaeroError;
use crate::analysis::{
    CoupledSolution, StaticResult, StaticSummary, coupling_settings, run_static,
};
use crate::case::Case;
use crate::study::{
    MemoryFolder, Outcome, REPORT_HTML, ResultFile, ResultsFolder, Scalar, Study, StudyJob,
    StudyOutput, record_file,
};
use crate::vehicle::{FlightCondition, Vehicle};
pub use report::{
    GEOMETRY_JSON, GeometryRecord, SURFACE_CP_CSV, StaticRecord, SurfacePressureRecord,
    surface_cp_csv,
};

/// File name of the summary.
pub const SUMMARY_JSON: &str = "summary.json";
/// File name of the spanwise table.
pub const SPANWISE_CSV: &str = "spanwise.csv";
/// The vortex lattice's ParaView file.
pub const AERO_VTU: &str = "aero.vtu";
/// The panel method's ParaView file (in place of `aero.vtu`).
pub const SURFACE_CP_VTU: &str = "surface_cp.vtu";
/// The beams' ParaView file.
pub const STRUCTURE_VTU: &str = "structure.vtu";

/// The static study: no settings of its own (`[study] kind = "static"` takes no other key).
pub struct StaticStudy;

/// Settings of the static study: none.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StaticSettings {}

/// The static study's result: the vehicle analysed, its flight condition and the reduced
/// coupled solution.
pub struct StaticOutput {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The flight condition.
    pub flight: FlightCondition,
    /// The result.
    pub result: StaticResult,
    /// The case's description (or name), the title of the summary table.
    pub title: String,
}

impl Study for StaticStudy {
    const KIND: &'static str = "static";
    const SUMMARY: &'static str = "one static aeroelastic equilibrium of the vehicle in the \
        case's flight condition (the default when a case has no [study])";
    type Settings = StaticSettings;
    type Output = StaticOutput;

    fn check(&self, _case: &Case, _settings: &StaticSettings) -> Result<(), FlexaeroError> {
        Ok(())
    }

    fn run(&self, job: &StudyJob<'_>, _: &StaticSettings) -> Result<StaticOutput, FlexaeroError> {
        analyse_case(job.case, job.base_dir)
    }

    fn report(&self, folder: &dyn ResultsFolder) -> Result<String, FlexaeroError> {
        StaticRecord::read(folder)?.report().to_html()
    }
}

/// The static analysis of `case` (relative files against `base_dir`).
pub fn analyse_case(
    case: &Case,
    base_dir: &std::path::Path,
) -> Result<StaticOutput, FlexaeroError> {
    let vehicle = Vehicle::build(case, base_dir)?;
    let flight = FlightCondition::from_case(&case.flight)?;
    let result = run_static(&vehicle, &flight, coupling_settings(&case.coupling))?;
    Ok(StaticOutput {
        vehicle,
        flight,
        result,
        title: case_title(case),
    })
}

/// The title of a case's tables: its description, else its name.
pub fn case_title(case: &Case) -> String {
    if case.case.description.is_empty() {
        case.case.name.clone()
    } else {
        case.case.description.clone()
    }
}

/// The scalars of a static summary, in the column order of sweeps (names as in
/// `summary.json`), then those that only some models give.
pub fn summary_scalars(s: &StaticSummary) -> Vec<Scalar> {
    let mut out = vec![
        Scalar::number("CL", s.cl),
        Scalar::number("CD", s.cd),
        Scalar::number("CDi", s.cdi),
        Scalar::number("CDi_near_field", s.cdi_near_field),
        Scalar::number("CDv", s.cdv),
        Scalar::number("CM", s.cm),
        Scalar::number("L_over_D", s.lift_over_drag),
        Scalar::number("lift_N", s.lift),
        Scalar::number("drag_N", s.drag),
        Scalar::number("structural_mass_kg", s.structural_mass),
        Scalar::number("failure", s.failure),
        Scalar::number("max_failure", s.max_failure),
        Scalar::number("tip_deflection_m", s.tip_deflection),
        Scalar::number("tip_twist_deg", s.tip_twist_deg),
        Scalar::count("coupling_iterations", s.coupling_iterations),
        Scalar::flag("converged", s.converged),
        Scalar::text("status", s.status.clone()),
    ];
    if let Some(d) = s.downforce {
        out.push(Scalar::number("downforce_N", d));
    }
    if let Some(c) = s.cd_pressure {
        out.push(Scalar::number("CD_pressure", c));
    }
    if let Some(c) = s.cf_net {
        out.push(Scalar::number("CF_net", c));
    }
    out
}

/// The outcome of a static analysis: done when the coupled solution converged.
pub fn static_outcome(s: &StaticSummary) -> Outcome {
    if s.converged {
        Outcome::Done
    } else {
        Outcome::NotConverged {
            reason: s.status.clone(),
        }
    }
}

impl StaticOutput {
    /// The files of the results folder (`report.html` and `study.json` come from the
    /// registry).
    pub fn result_files(&self) -> Vec<ResultFile> {
        let r = &self.result;
        let mut files = vec![
            ResultFile::text(SUMMARY_JSON, summary_json(&r.summary)),
            ResultFile::text(SPANWISE_CSV, spanwise_csv(r)),
            ResultFile::text(
                GEOMETRY_JSON,
                GeometryRecord::new(&self.vehicle, r).to_json(),
            ),
        ];
        let aero = paraview::aero_grid(&self.vehicle, &self.flight, r).to_vtu();
        match &r.solution {
            CoupledSolution::Vlm(_) => files.push(ResultFile::text(AERO_VTU, aero)),
            CoupledSolution::Panel(s) => {
                files.push(ResultFile::text(SURFACE_CP_VTU, aero));
                files.push(ResultFile::text(
                    SURFACE_CP_CSV,
                    surface_cp_csv(s.aero.surfaces.iter().enumerate().flat_map(|(k, surf)| {
                        surf.centroid.iter().zip(&surf.cp).map(move |(c, &cp)| {
                            SurfacePressureRecord {
                                surface: k,
                                centroid: [c.x, c.y, c.z],
                                cp,
                            }
                        })
                    })),
                ));
            }
        }
        files.push(ResultFile::text(
            STRUCTURE_VTU,
            paraview::structure_grid(&self.vehicle, r).to_vtu(),
        ));
        files
    }
}

impl StaticOutput {
    /// Its results folder as the subfolder `prefix` of another study's folder (e.g. an
    /// optimisation's `baseline/`): the files, `study.json` and `report.html`.
    pub fn subfolder_files(
        &self,
        prefix: &str,
        case: &str,
    ) -> Result<Vec<ResultFile>, FlexaeroError> {
        let mut files = self.result_files();
        files.push(record_file(StaticStudy::KIND, case, self));
        let html = StaticRecord::read(&MemoryFolder::new(std::path::Path::new(prefix), &files))?
            .report()
            .to_html()?;
        files.push(ResultFile::text(REPORT_HTML, html));
        for f in &mut files {
            f.name = format!("{prefix}/{}", f.name);
        }
        Ok(files)
    }
}

impl StudyOutput for StaticOutput {
    fn outcome(&self) -> Outcome {
        static_outcome(&self.result.summary)
    }
    fn scalars(&self) -> Vec<Scalar> {
        summary_scalars(&self.result.summary)
    }
    fn files(&self) -> Result<Vec<ResultFile>, FlexaeroError> {
        Ok(self.result_files())
    }
    fn summary_text(&self) -> String {
        summary_table(&self.title, &self.result.summary)
    }
    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.result.summary).unwrap_or(serde_json::Value::Null)
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// The spanwise table as CSV (a header line, then one row per strip).
pub fn spanwise_csv(result: &StaticResult) -> String {
    let mut out = String::from(
        "surface,y_m,chord_m,cl,lift_per_span_N_m,deflection_m,twist_deg,von_mises_Pa,failure,\
         spar_radius_m,spar_wall_thickness_m\n",
    );
    for r in &result.spanwise {
        let failure = if r.failure.is_finite() {
            format!("{:.10e}", r.failure)
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "{},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{},{:.10e},{:.10e}",
            r.surface,
            r.y_m,
            r.chord_m,
            r.cl,
            r.lift_per_span_n_m,
            r.deflection_m,
            r.twist_deg,
            r.von_mises_pa,
            failure,
            r.spar_radius_m,
            r.spar_wall_thickness_m
        );
    }
    out
}

/// The summary as pretty JSON; non-finite values (e.g. the failure of a rigid model, −∞) are
/// written as null.
pub fn summary_json(summary: &StaticSummary) -> String {
    let value = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
    serde_json::to_string_pretty(&value).unwrap_or_default()
}

/// The summary as a table for people, under `title`.
pub fn summary_table(title: &str, s: &StaticSummary) -> String {
    let rows: Vec<(&str, String)> = vec![
        ("case", s.case.clone()),
        ("status", s.status.clone()),
        ("coupling iterations", s.coupling_iterations.to_string()),
        ("speed [m/s]", format!("{:.3}", s.speed)),
        ("alpha [deg]", format!("{:.3}", s.alpha_deg)),
        ("altitude [m]", format!("{:.1}", s.altitude)),
        ("density [kg/m³]", format!("{:.5}", s.density)),
        ("Mach", format!("{:.4}", s.mach)),
        ("CL", format!("{:.5}", s.cl)),
        ("CD", format!("{:.6}", s.cd)),
        ("CDi (Trefftz)", format!("{:.6}", s.cdi_trefftz)),
        ("CDi (near field)", format!("{:.6}", s.cdi_near_field)),
        ("CDv", format!("{:.6}", s.cdv)),
        ("CM", format!("{:.5}", s.cm)),
        ("L/D", format!("{:.3}", s.lift_over_drag)),
        ("lift [N]", format!("{:.2}", s.lift)),
        ("drag [N]", format!("{:.3}", s.drag)),
        ("structural mass [kg]", format!("{:.3}", s.structural_mass)),
        ("failure (KS)", format!("{:.4}", s.failure)),
        ("tip deflection [m]", format!("{:.4}", s.tip_deflection)),
        ("tip twist [deg]", format!("{:.4}", s.tip_twist_deg)),
    ];
    let width = rows
        .iter()
        .map(|(k, _)| k.chars().count())
        .max()
        .unwrap_or(0);
    let mut out = format!("flexaero static aeroelastic analysis — {title}\n");
    for (k, v) in rows {
        let _ = writeln!(out, "  {k:<width$}  {v}");
    }
    out
}
