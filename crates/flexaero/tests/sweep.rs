//! Sweeps: the grid, the dotted-key setter and its errors, and that every sweep row is the
//! individual analysis of that point.

mod common;

use std::path::Path;

use flexaero::Case;
use flexaero::case::StudyTable;
use flexaero::studies::sweep::{SweepAxis, set_case_value};
use flexaero::study::{Progress, RunOptions, StudyRun};

/// `case` as a sweep of its own study over `sets`.
fn sweep_of(case: &Case, sets: &[&str]) -> Case {
    let mut settings = toml::Table::new();
    settings.insert(
        "set".into(),
        toml::Value::Array(
            sets.iter()
                .map(|s| toml::Value::String(s.to_string()))
                .collect(),
        ),
    );
    settings.insert("point".into(), toml::Value::Table(case.study.to_table()));
    case.with_study(StudyTable::new("sweep", settings))
}

/// Runs and writes a sweep under `root`, counting the progress calls.
fn run_sweep(
    case: &Case,
    root: &Path,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<StudyRun, flexaero::FlexaeroError> {
    flexaero::registry().run(
        case,
        Path::new("."),
        &RunOptions {
            out_root: root,
            restart: false,
            progress,
        },
    )
}

#[test]
fn a_range_is_inclusive_and_computed_without_accumulation() {
    let a = SweepAxis::parse("flight.speed_m_s=20:40:5").unwrap();
    assert_eq!(a.key, "flight.speed_m_s");
    let v: Vec<f64> = a.values.iter().map(|v| v.as_float().unwrap()).collect();
    assert_eq!(v, [20.0, 25.0, 30.0, 35.0, 40.0]);
    // 0.1 steps: ten values plus the end, each start + k·step (no drift past 1e-15).
    let b = SweepAxis::parse("flight.alpha_deg=0:1:0.1").unwrap();
    assert_eq!(b.values.len(), 11);
    assert!((b.values[10].as_float().unwrap() - 1.0).abs() < 1e-15);
    let c = SweepAxis::parse("coupling.method=gauss-seidel-aitken,newton-krylov").unwrap();
    assert_eq!(c.values[1].as_str(), Some("newton-krylov"));
    let d = SweepAxis::parse("surface[0].n_span_nodes=11,21").unwrap();
    assert_eq!(d.values[0].as_integer(), Some(11));
}

#[test]
fn bad_ranges_name_the_key() {
    let e = SweepAxis::parse("flight.speed_m_s=40:20:5")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("flight.speed_m_s step = 5 is out of range"),
        "{e}"
    );
    let e = SweepAxis::parse("flight.speed_m_s=20:x:5")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("flight.speed_m_s: stop 'x'"), "{e}");
    let e = SweepAxis::parse("flight.speed_m_s")
        .unwrap_err()
        .to_string();
    assert!(e.contains("KEY=START:STOP:STEP"), "{e}");
}

#[test]
fn both_index_spellings_set_the_same_value_and_validate() {
    let case = Case::default_case();
    let v = toml::Value::Float(12.0);
    let a = set_case_value(&case, "surface[0].span_m", &v).unwrap();
    let b = set_case_value(&case, "surface.0.span_m", &v).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.surface[0].span_m, Some(12.0));
    // An integer key takes a whole float from a range.
    let n = set_case_value(&case, "surface[0].n_span_nodes", &toml::Value::Float(11.0)).unwrap();
    assert_eq!(n.surface[0].n_span_nodes, 11);
    // Unknown keys, bad indices and out-of-range values are errors naming the key.
    let e = set_case_value(&case, "flight.spedd_m_s", &v)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("flight.spedd_m_s: unknown field `spedd_m_s`"),
        "{e}"
    );
    let e = set_case_value(&case, "surface[3].span_m", &v)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("surface[3].span_m: index 3 is out of range"),
        "{e}"
    );
    let e = set_case_value(&case, "surface[0].span_m", &toml::Value::Float(-1.0))
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("surface[0].span_m = -1 is out of range"),
        "{e}"
    );
}

#[test]
fn every_sweep_row_is_the_individual_analysis_of_its_point() {
    let case = Case::default_case();
    let sweep = sweep_of(
        &case,
        &["flight.speed_m_s=20:30:10", "flight.alpha_deg=2,4"],
    );
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let root = common::scratch("sweep");
    let run = run_sweep(&sweep, &root, &|p| {
        assert_eq!(p.total, 4);
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(calls.into_inner(), 4);
    assert!(run.output.outcome().is_done());
    let dir = run.dir.clone();
    assert!(
        dir.ends_with("results/sailplane-sweep"),
        "{}",
        dir.display()
    );

    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..4],
        ["point", "flight.speed_m_s", "flight.alpha_deg", "CL"]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    let db = rusqlite::Connection::open(dir.join("history.sqlite")).unwrap();
    // The last axis varies fastest.
    let expected = [(20.0, 2.0), (20.0, 4.0), (30.0, 2.0), (30.0, 4.0)];
    for (k, (speed, alpha)) in expected.iter().enumerate() {
        let mut c = case.clone();
        c.flight.speed_m_s = *speed;
        c.flight.alpha_deg = *alpha;
        let single = common::analyse(&c, Path::new(".")).result;
        let row = &rows[k];
        let num = |name: &str| row[col(name)].parse::<f64>().unwrap();
        assert_eq!(num("flight.speed_m_s"), *speed);
        assert_eq!(num("flight.alpha_deg"), *alpha);
        // Same model, same solver: equal to 1e-12 (parallel scheduling changes nothing).
        for (name, value) in [
            ("CL", single.summary.cl),
            ("CDi", single.summary.cdi),
            ("CD", single.summary.cd),
            ("tip_deflection_m", single.summary.tip_deflection),
            ("failure", single.summary.failure),
        ] {
            assert!(
                (num(name) - value).abs() <= 1e-12 * value.abs(),
                "point {k} {name}: {} vs {value}",
                num(name)
            );
        }
        let (cl, speed_db, converged): (f64, f64, i64) = db
            .query_row(
                "SELECT CL, \"flight.speed_m_s\", converged FROM points WHERE point = ?1",
                [k as i64],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .unwrap();
        assert!((cl - single.summary.cl).abs() <= 1e-12 * single.summary.cl.abs());
        assert_eq!(speed_db, *speed);
        assert_eq!(converged, 1);
    }
    // Lift grows with speed and angle of attack: CL(α = 4°) > CL(α = 2°) at both speeds.
    let cl: Vec<f64> = rows.iter().map(|r| r[col("CL")].parse().unwrap()).collect();
    assert!(cl[1] > cl[0] && cl[3] > cl[2]);

    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    // Five swept quantities plotted against the first key.
    assert_eq!(html.matches("<svg").count(), 5);
    assert!(html.contains("CL against flight.speed_m_s"));
    // The sweep report is re-created from sweep.json and sweep.csv alone.
    std::fs::remove_file(dir.join("report.html")).unwrap();
    let again = std::fs::read_to_string(flexaero::registry().report(&dir).unwrap()).unwrap();
    assert_eq!(again, html);
}

#[test]
fn a_bad_value_at_any_point_fails_before_anything_runs() {
    let sweep = sweep_of(&Case::default_case(), &["flight.speed_m_s=25,300"]);
    let root = common::scratch("sweep-bad");
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let e = run_sweep(&sweep, &root, &|_| {
        ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .err()
    .unwrap();
    // The error keeps its source: the point, then the case key of the bad value.
    let flexaero::FlexaeroError::SweepPoint { index, source, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(*index, 1);
    assert!(
        source
            .to_string()
            .starts_with("flight.speed_m_s = 300 is out of range"),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("sweep point 1 (flight.speed_m_s = 300): "),
        "{e}"
    );
    assert_eq!(ran.into_inner(), 0, "nothing ran");
    assert!(!root.join("results").exists());
}

/// A sweep of any study: a sweep of polars has the polar's scalars as columns, one row per
/// point, and each row equals the polar run alone.
#[test]
fn a_sweep_runs_any_registered_study_at_its_points() {
    let mut case = Case::default_case();
    case.surface[0].n_span_nodes = 9;
    case.surface[0].n_chord_nodes = 3;
    let mut settings = toml::Table::new();
    settings.insert(
        "alpha_deg".into(),
        toml::Value::Array(vec![toml::Value::Float(0.0), toml::Value::Float(4.0)]),
    );
    let polar = case.with_study(StudyTable::new("polar", settings));
    let sweep = sweep_of(&polar, &["flight.speed_m_s=20,30"]);
    let root = common::scratch("sweep-polar");
    let run = run_sweep(&sweep, &root, &|_| {}).unwrap();
    let csv = std::fs::read_to_string(run.dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert!(
        header.contains(&"CL_alpha_per_rad") && header.contains(&"rigid.CL_alpha_per_rad"),
        "{header:?}"
    );
    let col = header
        .iter()
        .position(|h| *h == "CL_alpha_per_rad")
        .unwrap();
    for (k, speed) in [20.0, 30.0].iter().enumerate() {
        let mut c = polar.clone();
        c.flight.speed_m_s = *speed;
        let alone = flexaero::registry()
            .run(
                &c,
                Path::new("."),
                &RunOptions {
                    out_root: &common::scratch(&format!("polar-alone-{k}")),
                    restart: false,
                    progress: &|_| {},
                },
            )
            .unwrap();
        let expected = alone
            .output
            .scalars()
            .into_iter()
            .find(|s| s.name == "CL_alpha_per_rad")
            .unwrap()
            .value
            .as_f64();
        let row: Vec<&str> = csv.lines().nth(k + 1).unwrap().split(',').collect();
        let got: f64 = row[col].parse().unwrap();
        assert!(
            (got - expected).abs() <= 1e-12 * expected.abs(),
            "{got} vs {expected}"
        );
    }
}
