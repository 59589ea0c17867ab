//! Golden tests: the headline numbers of the shipped studies stay what they were.
//!
//! Each test runs the `flexaero` binary on a shipped case at its default mesh (`flexaero run
//! <case> --out <fresh folder> --quiet`), reads the JSON files of the results folder and
//! compares them with `fixtures/reference/flexaero-golden/<case>/values.toml`. The tests use
//! nothing of the library API, so they hold the engine to its results across refactors of the
//! library; a deliberate change of a result is one reviewed edit of a fixture.
//!
//! A fixture holds, per number, where it is in the result files (`file`, and `path`: object
//! keys, array indices, or `{ key = value }` to pick the array element with those fields),
//! the value, its unit, one tolerance (`relative_tolerance` or `absolute_tolerance`) and the
//! tolerance's `reason`; `[[equals]]` entries hold flags and strings, `[[at_most]]` entries
//! work counters, `[[consistency]]` entries two numbers of the results that must agree. Each
//! entry has a `group`, and each test below checks the groups its claim is about; the fixture
//! test checks that every group is some test's. Every case runs once per test process (a
//! `OnceLock`), however many tests read it.

use serde_json::Value as Json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The golden cases and the groups of fixture entries their tests check.
const CASES: [(&str, &[&str]); 7] = [
    ("sailplane", &["baseline"]),
    ("wing-tail-fin", &["vehicle"]),
    ("wing-tail-fin-modes", &["vehicle-modes"]),
    ("sailplane-polar", &["polar"]),
    ("sailplane-modes", &["modes"]),
    (
        "sailplane-sink-speed",
        &["baseline", "optimum", "consistency"],
    ),
    ("f1-rear-wing", &["benchmark", "optimum", "selected"]),
];

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture(case: &str) -> toml::Table {
    let path = repo_root().join(format!(
        "fixtures/reference/flexaero-golden/{case}/values.toml"
    ));
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    text.parse()
        .unwrap_or_else(|e| panic!("{} is not TOML: {e}", path.display()))
}

/// One run of the binary on a case: its fixture, exit code, stderr, and every file of its
/// results folder (relative paths), with the JSON ones parsed.
struct Study {
    fixture: toml::Table,
    exit_code: Option<i32>,
    stderr: String,
    files: Vec<String>,
    json: BTreeMap<String, Json>,
}

impl Study {
    fn run(case: &str) -> Study {
        let fixture = fixture(case);
        let run = fixture["run"].as_table().expect("[run]");
        let case_file = repo_root().join(run["case"].as_str().expect("run.case"));
        let out =
            std::env::temp_dir().join(format!("flexaero-golden-{case}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_flexaero"))
            .arg("run")
            .arg(&case_file)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .current_dir(&out)
            .output()
            .expect("the flexaero binary runs");
        let results = out.join(run["result_dir"].as_str().expect("run.result_dir"));
        let mut files = Vec::new();
        collect_files(&results, &results, &mut files);
        files.sort();
        let mut json = BTreeMap::new();
        for f in files.iter().filter(|f| f.ends_with(".json")) {
            let text = std::fs::read_to_string(results.join(f)).unwrap();
            let value: Json = serde_json::from_str(&text)
                .unwrap_or_else(|e| panic!("{case}: {f} is not JSON: {e}"));
            json.insert(f.clone(), value);
        }
        let _ = std::fs::remove_dir_all(&out);
        Study {
            fixture,
            exit_code: o.status.code(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
            files,
            json,
        }
    }

    /// The run ended with the fixture's exit code and wrote the files it lists.
    fn assert_ran(&self) {
        let run = self.fixture["run"].as_table().unwrap();
        let expected = run["exit_code"].as_integer().expect("run.exit_code");
        assert_eq!(
            self.exit_code,
            Some(expected as i32),
            "{}: exit code ({}); stderr:\n{}",
            run["case"],
            run["exit_code_reason"],
            self.stderr
        );
        for f in run["expected_files"]
            .as_array()
            .expect("run.expected_files")
        {
            let f = f.as_str().unwrap();
            assert!(
                self.files.iter().any(|g| g == f),
                "{}: {f} missing from the results folder, which holds {:?}",
                run["case"],
                self.files
            );
        }
    }

    fn json(&self, file: &str) -> &Json {
        self.json
            .get(file)
            .unwrap_or_else(|| panic!("no {file} among {:?}", self.files))
    }

    /// The number at `file` / `path` of the results.
    fn number(&self, file: &str, path: &[toml::Value]) -> Result<f64, String> {
        let v = lookup(self.json(file), path)?;
        v.as_f64()
            .ok_or_else(|| format!("{file} {}: {v} is not a number", show(path)))
    }

    /// Checks every fixture entry of `group`; panics with the list of those that fail.
    fn check_group(&self, group: &str) {
        let mut failures = Vec::new();
        let mut checked = 0;
        for (kind, entry) in entries(&self.fixture) {
            if entry["group"].as_str() != Some(group) {
                continue;
            }
            checked += 1;
            let name = entry["name"].as_str().unwrap();
            let file = entry["file"].as_str().unwrap();
            let path = entry["path"].as_array().unwrap();
            let reason = entry["reason"].as_str().unwrap();
            let outcome = match kind {
                "value" => self
                    .number(file, path)
                    .and_then(|actual| within(actual, number(&entry["value"]), entry).map(|_| ())),
                "at_most" => self.number(file, path).and_then(|actual| {
                    let limit = number(&entry["limit"]);
                    if actual <= limit {
                        Ok(())
                    } else {
                        Err(format!("got {actual}, more than the limit {limit}"))
                    }
                }),
                "equals" => lookup(self.json(file), path).and_then(|actual| {
                    if same(&entry["value"], actual) {
                        Ok(())
                    } else {
                        Err(format!("got {actual}, golden {}", entry["value"]))
                    }
                }),
                "consistency" => self.number(file, path).and_then(|actual| {
                    let against = self.number(
                        entry["against_file"].as_str().unwrap(),
                        entry["against_path"].as_array().unwrap(),
                    )?;
                    within(actual, against, entry).map(|_| ())
                }),
                _ => unreachable!(),
            };
            if let Err(e) = outcome {
                failures.push(format!("{name} ({file} {}): {e} [{reason}]", show(path)));
            }
        }
        let case = self.fixture["run"]["case"].as_str().unwrap();
        assert!(
            checked > 0,
            "{case}: the fixture has no entry in group {group}"
        );
        assert!(
            failures.is_empty(),
            "{case}, group {group}: {} of {checked} checks failed:\n  {}",
            failures.len(),
            failures.join("\n  ")
        );
    }
}

fn collect_files(root: &Path, dir: &Path, files: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let p = e.unwrap().path();
        if p.is_dir() {
            collect_files(root, &p, files);
        } else {
            let rel = p.strip_prefix(root).unwrap();
            files.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

/// Every checked entry of a fixture, with its kind.
fn entries(fixture: &toml::Table) -> Vec<(&'static str, &toml::Table)> {
    let mut all = Vec::new();
    for kind in ["value", "at_most", "equals", "consistency"] {
        if let Some(list) = fixture.get(kind) {
            for e in list.as_array().unwrap() {
                all.push((kind, e.as_table().unwrap()));
            }
        }
    }
    all
}

fn number(v: &toml::Value) -> f64 {
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap_or_else(|| panic!("{v} is not a number"))
}

/// |actual − expected| within the entry's relative (of |expected|) or absolute tolerance.
fn within(actual: f64, expected: f64, entry: &toml::Table) -> Result<f64, String> {
    let (tolerance, bound) = match (
        entry.get("relative_tolerance"),
        entry.get("absolute_tolerance"),
    ) {
        (Some(r), None) => (
            format!("relative {:e}", number(r)),
            number(r) * expected.abs(),
        ),
        (None, Some(a)) => (format!("absolute {:e}", number(a)), number(a)),
        _ => panic!("{entry:?}: give one of relative_tolerance, absolute_tolerance"),
    };
    let difference = (actual - expected).abs();
    // A NaN difference compares false and fails.
    if difference <= bound {
        Ok(difference)
    } else {
        Err(format!(
            "got {actual:.17e}, golden {expected:.17e}: difference {difference:.3e} (relative {:.3e}) beyond the {tolerance} tolerance",
            difference / expected.abs()
        ))
    }
}

/// Follows `path` into `json`: a string is an object key, an integer an array index, a table
/// the one array element whose fields equal the table's.
fn lookup<'a>(json: &'a Json, path: &[toml::Value]) -> Result<&'a Json, String> {
    let mut here = json;
    for (i, step) in path.iter().enumerate() {
        let at = || show(&path[..=i]);
        here = match step {
            toml::Value::String(key) => {
                here.get(key).ok_or_else(|| format!("no key at {}", at()))?
            }
            toml::Value::Integer(index) => here
                .get(*index as usize)
                .ok_or_else(|| format!("no element at {}", at()))?,
            toml::Value::Table(fields) => {
                let list = here
                    .as_array()
                    .ok_or_else(|| format!("not an array at {}", at()))?;
                let mut matching = list.iter().filter(|element| {
                    fields
                        .iter()
                        .all(|(k, v)| element.get(k).is_some_and(|e| same(v, e)))
                });
                let first = matching
                    .next()
                    .ok_or_else(|| format!("no element matches {}", at()))?;
                if matching.next().is_some() {
                    return Err(format!("several elements match {}", at()));
                }
                first
            }
            other => panic!("path step {other} is neither a key, an index nor a table"),
        };
    }
    Ok(here)
}

/// A TOML scalar equal to a JSON one (numbers exactly).
fn same(expected: &toml::Value, actual: &Json) -> bool {
    match expected {
        toml::Value::String(s) => actual.as_str() == Some(s),
        toml::Value::Boolean(b) => actual.as_bool() == Some(*b),
        toml::Value::Integer(i) => actual.as_f64() == Some(*i as f64),
        toml::Value::Float(f) => actual.as_f64() == Some(*f),
        _ => false,
    }
}

fn show(path: &[toml::Value]) -> String {
    path.iter()
        .map(|s| match s {
            toml::Value::String(k) => k.clone(),
            other => format!("[{other}]"),
        })
        .collect::<Vec<_>>()
        .join(".")
}

fn sailplane() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("sailplane"))
}

fn sailplane_polar() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("sailplane-polar"))
}

fn sailplane_modes() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("sailplane-modes"))
}

fn wing_tail_fin() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("wing-tail-fin"))
}

fn wing_tail_fin_modes() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("wing-tail-fin-modes"))
}

fn sink_speed() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("sailplane-sink-speed"))
}

fn f1_rear_wing() -> &'static Study {
    static RUN: OnceLock<Study> = OnceLock::new();
    RUN.get_or_init(|| Study::run("f1-rear-wing"))
}

/// The sailplane baseline (cases/sailplane.toml, 26 × 9 nodes) converges (exit code 0, at
/// most 8 coupling passes) to CL, CDi, CD, L/D, tip twist within 1e-7 relative, tip deflection
/// within 3e-6, KS failure within 1e-6 and spar mass within 1e-9 of the golden run.
///
/// Tolerances (reasons in the fixture): the coupling stops at a displacement residual of 1e-8,
/// and converged iterates (tolerance 1e-12, Newton–Krylov) differ by at most 1.6e-9 relative;
/// the larger spread is round-off: a last-bit change of the stiffness (E × (1 + k·1e-14))
/// moves the tip deflection by up to 2.7e-7 and the failure by up to 8.7e-8 relative (the
/// 25-element beam's stiffness matrix is ill-conditioned and factored by faer, whose kernels
/// are chosen at run time per CPU), CL and CDi by 6e-10. Each tolerance is about ten times
/// its measured spread; a 1 % change of L/D fails by a factor 1e5.
#[test]
fn sailplane_baseline_headline_numbers_hold() {
    let s = sailplane();
    s.assert_ran();
    s.check_group("baseline");
}

/// The sailplane polar (cases/sailplane-polar.toml, α −4° … 10°, flexible and rigid) ends
/// with outcome "done" and keeps every fitted value of both polars — C_Lα, α₀, C_D0, the
/// Oswald and induced span efficiencies, C_M0, dC_M/dC_L and the aerodynamic centre — within
/// 1e-7 relative of the golden run.
///
/// Tolerances (reasons in the fixture): each point converges to 1e-10; other converged
/// iterates move the fits by ≤ 1.3e-11 relative, last-bit changes of the beam stiffness by
/// ≤ 5.4e-9; 1e-7 is about twenty times that, and a 1 % change of any fit fails.
#[test]
fn sailplane_polar_fits_hold() {
    let s = sailplane_polar();
    s.assert_ran();
    s.check_group("polar");
}

/// The natural modes of the sailplane's spar (cases/sailplane-modes.toml, clamped, consistent
/// mass) end "done" with their structural mass and inertia within 1e-10 relative and the
/// frequencies of the bending pairs, the first torsion mode and the twelfth mode within 1e-6.
///
/// Tolerances (reasons in the fixture): the mass properties are exact projections of M; the
/// frequencies move by ≤ 1.7e-8 relative under last-bit changes of the stiffness (round-off
/// of the eigen-solution on a mesh with λ_max/λ₁ ≈ 1e10); 1e-6 is about sixty times that.
#[test]
fn sailplane_modes_keep_their_frequencies() {
    let s = sailplane_modes();
    s.assert_ran();
    s.check_group("modes");
}

/// The wing–tail–fin demonstration vehicle (cases/wing-tail-fin.toml: wing, tail, fin by
/// sections and a fuselage beam joined into one structure, clamped at the wing–fuselage
/// joint) converges in at most 9 passes to CL, CD, CDi within 1e-9 relative, CM within 3e-9,
/// the wing tip deflection and the support reaction within 3e-8, the KS failure within 2e-8
/// and the structure's mass and centre of gravity within 1e-10 of the golden run.
///
/// Tolerances (reasons in the fixture): last-bit changes of the stiffness move the
/// displacements and the reaction (a difference W − L) by up to 2.1e-9 relative, the
/// coefficients by ≤ 1.3e-10; each tolerance is 14–30 times its measured spread.
#[test]
fn wing_tail_fin_vehicle_headline_numbers_hold() {
    let s = wing_tail_fin();
    s.assert_ran();
    s.check_group("vehicle");
}

/// The free–free modes of the same vehicle (cases/wing-tail-fin-modes.toml) end "done" with
/// exactly six rigid-body modes, the mass properties within 1e-10 and six elastic
/// frequencies within 1e-8 of the golden run (last-bit changes of the stiffness: ≤ 6.7e-10).
#[test]
fn wing_tail_fin_modes_keep_their_frequencies() {
    let s = wing_tail_fin_modes();
    s.assert_ran();
    s.check_group("vehicle-modes");
}

/// The sink-speed optimisation (SLSQP, 13 variables, cases/sailplane-sink-speed.toml) exits
/// with 0 (converged) in at most 30 evaluations, meets its constraints (max violation ≤ 1e-6,
/// CL at its 1.3 bound and L/W = 1 within 1e-6, KS failure active within 1e-6, taper at its
/// 0.3 bound) and reaches the golden optimum: sink speed and L/D within 5e-4 relative, flight
/// speed within 1e-4, spar mass within 2e-3.
///
/// Tolerances (reasons in the fixture): SLSQP stops on its objective tolerance (ftol 1e-7),
/// not at the exact optimum. Round-off does not change its path (RAYON_NUM_THREADS = 1 and 2
/// give identical files; E × (1 + 1e-12) or (1 + k·1e-14) moves the optimum by ≤ 5e-9), but
/// a different path would stop elsewhere within ftol: ftol 1e-8 (42 evaluations) moves the
/// sink speed by 6.3e-5, L/D by 7.0e-5, the mass by 2.4e-4 and the speed by 6.9e-6 relative.
/// Each tolerance is about eight times that; a 1 % change of L/D or sink speed fails. α and
/// the twist are not asserted: ftol 1e-8 moved α from 6.4° to its 10° bound and every twist
/// control point by −3.6°, a near-null direction of the problem (incidence and uniform twist
/// trade against each other).
#[test]
fn sink_speed_optimisation_converges_to_the_reference_optimum() {
    let s = sink_speed();
    s.assert_ran();
    s.check_group("optimum");
}

/// The sink-speed study's baseline (the sailplane case, analysed by the optimisation at its
/// own coupling tolerance 1e-12, W0 chosen so that it flies level at 25 m/s) keeps its sink
/// speed, L/D, CL, CD and W0 within 1e-7 relative and its spar mass within 1e-9.
///
/// Tolerances: same algorithm and mesh, converged to 1e-12; last-bit changes of the stiffness
/// (E × (1 + 1e-12), × (1 + k·1e-14)) move these values by ≤ 8.5e-12 relative, the thread
/// count not at all; 1e-7 is the static case's tolerance (the baseline is the same wing).
#[test]
fn sink_speed_baseline_numbers_hold() {
    let s = sink_speed();
    s.assert_ran();
    s.check_group("baseline");
}

/// The static analyses written beside the optimisation (`optimum/summary.json`,
/// `baseline/summary.json`, as `flexaero run` of the case with the design applied) agree with
/// the optimisation's own record (`optimisation.json`) to 1e-7 relative (CL, CD, L/D; mass
/// 1e-9, flight speed 1e-12, KS failure 1e-6 absolute), as docs/sailplane-optimisation.md
/// states: the static analysis stops at the 1e-8 coupling residual and the optimisation's at
/// 1e-12; measured differences 4.3e-10 (CL) and below. This is the claim the "one analysis
/// path for analysis and adjoint" refactor must keep.
#[test]
fn sink_speed_result_files_agree_with_the_optimisation_record() {
    let s = sink_speed();
    s.assert_ran();
    s.check_group("consistency");
}

/// The F1 study's [0/90] benchmark wings (2, 3, 4 plies; no bend–twist coupling) keep their CDi
/// at 90 m/s and downforce at 30 m/s within 1e-7 relative: these are plain analyses, not
/// optimisation results (measured spread ≤ 3e-11 and 9.6e-11 under the coupling tolerance,
/// Newton–Krylov and last-bit perturbations of the ply data; none with the thread count), and
/// every reduction below is relative to them. The study ends with exit code 0.
///
/// The whole study runs once (≈ 15–35 s in release on 2 cores) for all three F1 tests; it is
/// not `#[ignore]`d because CI (`.ci/run`) does not run ignored tests.
#[test]
fn f1_benchmark_wings_keep_their_induced_drag_and_downforce() {
    let s = f1_rear_wing();
    s.assert_ran();
    s.check_group("benchmark");
}

/// The F1 study's continuous optima (Kriging/EI, at most 60 evaluations per ply count: the
/// budget, or fewer when the expected improvement becomes negligible) reduce CDi at 90 m/s by
/// the golden amounts within ±1.5 points per ply count and within ±0.6 points on the mean
/// over 2, 3 and 4 plies, each inside the ±1 % downforce band with a converged sweep.
///
/// Tolerances (reasons in the fixture): the surrogate's optimum is a point in a flat valley
/// that moves with round-off. Last-bit changes of the inputs (coupling tolerance 1e-9 or
/// 1e-10, Newton–Krylov, E1, G12 or the ply thickness × (1 + 1e-12), E1 × (1 + k·1e-14),
/// altitude + 1e-6 m) and seed 2 moved the optima by −0.11…+0.70 (2 plies), −0.31…+0.60 (3)
/// and −0.15…+0.05 points (4), the mean by at most 0.27 points; the tolerances are about
/// twice these. A 20 %
/// regression (3.4–3.7 points per ply count) fails; the mean catches a systematic 3.5 %.
#[test]
fn f1_continuous_optima_keep_their_cdi_reductions() {
    let s = f1_rear_wing();
    s.assert_ran();
    s.check_group("optimum");

    let mean = s.fixture["mean_optimum_cdi_reduction"]
        .as_table()
        .expect("[mean_optimum_cdi_reduction]");
    let plies = s.json("tailoring.json")["plies"].as_array().unwrap();
    assert_eq!(plies.len(), 3, "one entry per ply count 2, 3, 4");
    let reductions: Vec<f64> = plies
        .iter()
        .map(|p| {
            let path = [
                toml::Value::String("comparison".into()),
                toml::Value::Table(toml::toml! { wing = "optimum" }),
                toml::Value::String("cdi_reduction".into()),
            ];
            lookup(p, &path).unwrap().as_f64().unwrap()
        })
        .collect();
    let actual = reductions.iter().sum::<f64>() / reductions.len() as f64;
    if let Err(e) = within(actual, number(&mean["value"]), mean) {
        panic!(
            "mean CDi reduction of the optima {reductions:?}: {e} [{}]",
            mean["reason"]
        );
    }
}

/// The F1 study's selected stackings (best laminate of the 40 closest in V, then the local
/// search) are valid laminates of their ply count — every angle one of the case's allowed
/// angles, their lamination parameters those of the angles (V = mean of cos 2θ, sin 2θ,
/// cos 4θ, sin 4θ) to 1e-12 — inside the downforce band with converged sweeps; where the
/// fixture marks the stacking robust (2 plies [15/60], 4 plies [30/30/30/75]) it is that
/// stacking and its CDi reduction holds to 1e-6 (a fixed laminate's analysis: measured spread
/// 9e-10); the 3-ply choice is not robust ([30/90/90], [30/60/75] or [30/45/60] under
/// last-bit perturbations: 18.48, 17.96, 18.42 %), so only its CDi reduction is asserted,
/// within ±1.5 points.
#[test]
fn f1_selected_stackings_are_valid_and_keep_their_cdi_reductions() {
    let s = f1_rear_wing();
    s.assert_ran();
    s.check_group("selected");

    let case: toml::Table = std::fs::read_to_string(repo_root().join("cases/f1-rear-wing.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let allowed: Vec<f64> = case["study"]["allowed_angles_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(number)
        .collect();
    let stackings = s.fixture["stacking"].as_array().expect("[[stacking]]");
    assert_eq!(stackings.len(), 3, "one [[stacking]] per ply count 2, 3, 4");
    for expected in stackings {
        let n = expected["n_plies"].as_integer().unwrap();
        let path = [
            toml::Value::String("plies".into()),
            toml::Value::Table(toml::toml! { n_plies = n }),
            toml::Value::String("selected_stacking".into()),
        ];
        let selected = lookup(s.json("tailoring.json"), &path).unwrap();
        let angles: Vec<f64> = selected["angles_deg"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_f64().unwrap())
            .collect();
        assert_eq!(angles.len() as i64, n, "{n} plies: {angles:?}");
        for a in &angles {
            assert!(
                allowed.iter().any(|b| fibre_direction(*a, *b).abs() < 1e-9),
                "{n} plies: angle {a} not among the allowed {allowed:?}"
            );
        }
        let v: Vec<f64> = selected["lamination_parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let from_angles = lamination_parameters(&angles);
        for (i, (a, b)) in v.iter().zip(&from_angles).enumerate() {
            assert!(
                (a - b).abs() < 1e-12,
                "{n} plies: V{} = {a} but the angles {angles:?} give {b}",
                i + 1
            );
        }
        if expected["robust"].as_bool().unwrap() {
            let want: Vec<f64> = expected["angles_deg"]
                .as_array()
                .unwrap()
                .iter()
                .map(number)
                .collect();
            assert_eq!(
                normalised(&angles).len(),
                want.len(),
                "{n} plies: {angles:?}"
            );
            let same_plies = normalised(&angles)
                .iter()
                .zip(normalised(&want))
                .all(|(a, b)| (a - b).abs() < 1e-9);
            assert!(
                same_plies,
                "{n} plies: selected {angles:?}, golden {want:?} [{}]",
                expected["reason"]
            );
        }
    }
}

/// The difference of two fibre angles [deg] as directions (modulo 180°), in (−90, 90].
fn fibre_direction(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(180.0);
    if d > 90.0 { d - 180.0 } else { d }
}

/// Ply angles as a sorted multiset of directions in (−90, 90] (the in-plane stiffness and the
/// study's candidates do not depend on the ply order).
fn normalised(angles: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = angles.iter().map(|a| fibre_direction(*a, 0.0)).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// In-plane lamination parameters of equal-thickness plies: V = (1/n) Σ (cos 2θ, sin 2θ,
/// cos 4θ, sin 4θ) (docs/f1-rear-wing.md, stacking recovery).
fn lamination_parameters(angles: &[f64]) -> [f64; 4] {
    let n = angles.len() as f64;
    let mut v = [0.0; 4];
    for a in angles {
        let t = a.to_radians();
        v[0] += (2.0 * t).cos() / n;
        v[1] += (2.0 * t).sin() / n;
        v[2] += (4.0 * t).cos() / n;
        v[3] += (4.0 * t).sin() / n;
    }
    v
}

/// Every golden fixture names its source and provenance (commit, machine, date, command) and
/// its case's run (case file, exit code with its reason, expected files); every checked entry
/// has a group that some test checks, a name, a file and path, and a reason; every number a
/// unit and exactly one tolerance. (Reads the fixtures only; runs nothing.)
#[test]
fn golden_fixtures_give_every_number_a_unit_a_tolerance_a_reason_and_provenance() {
    for (case, groups) in CASES {
        let f = fixture(case);
        assert!(f["source"].is_str(), "{case}: source");
        for key in ["flexaero_commit", "machine", "date", "command"] {
            assert!(f["provenance"][key].is_str(), "{case}: provenance.{key}");
        }
        for key in ["case", "result_dir", "exit_code_reason"] {
            assert!(f["run"][key].is_str(), "{case}: run.{key}");
        }
        assert!(f["run"]["exit_code"].is_integer(), "{case}: run.exit_code");
        assert!(
            repo_root()
                .join(f["run"]["case"].as_str().unwrap())
                .is_file(),
            "{case}: run.case names no file"
        );
        let all = entries(&f);
        for &g in groups {
            assert!(
                all.iter().any(|(_, e)| e["group"].as_str() == Some(g)),
                "{case}: no entry in group {g}"
            );
        }
        for (kind, e) in &all {
            let name = e.get("name").and_then(|n| n.as_str()).unwrap_or("?");
            let group = e.get("group").and_then(|g| g.as_str());
            assert!(
                group.is_some_and(|g| groups.contains(&g)),
                "{case} {kind} {name}: group {group:?} is no test's ({groups:?})"
            );
            for key in ["file", "reason"] {
                assert!(
                    e.get(key).is_some_and(|v| v.is_str()),
                    "{case} {kind} {name}: {key}"
                );
            }
            assert!(
                e.get("path").is_some_and(|v| v.is_array()),
                "{case} {kind} {name}: path"
            );
            let tolerances = ["relative_tolerance", "absolute_tolerance"]
                .iter()
                .filter(|k| e.contains_key(**k))
                .count();
            match *kind {
                "value" => {
                    assert!(e["unit"].is_str(), "{case} {name}: unit");
                    assert_eq!(tolerances, 1, "{case} {name}: one tolerance");
                }
                "consistency" => {
                    assert!(e["against_file"].is_str() && e["against_path"].is_array());
                    assert_eq!(tolerances, 1, "{case} {name}: one tolerance");
                }
                "at_most" => assert!(e.contains_key("limit"), "{case} {name}: limit"),
                _ => assert!(e.contains_key("value"), "{case} {name}: value"),
            }
        }
    }
    let f1 = fixture("f1-rear-wing");
    let mean = f1["mean_optimum_cdi_reduction"].as_table().unwrap();
    assert!(mean["unit"].is_str() && mean["reason"].is_str());
    for s in f1["stacking"].as_array().unwrap() {
        assert!(s["reason"].is_str() && s["robust"].is_bool() && s["angles_deg"].is_array());
    }
}
