//! `flexaero sweep` and `flexaero report` as a user meets them: files, numbers, messages and
//! exit codes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn flexaero(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexaero"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexaero-cli-sw-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::copy(root.join("cases/sailplane.toml"), dir.join("wing.toml")).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn sweep_rows_equal_single_runs_at_those_points() {
    let dir = scratch("rows");
    let o = flexaero(
        &[
            "sweep",
            "wing.toml",
            "--set",
            "flight.speed_m_s=20:30:10",
            "--json",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let out = dir.join("results/sailplane-sweep");
    for f in [
        "sweep.csv",
        "history.sqlite",
        "sweep.pvd",
        "report.html",
        "aero-000.vtu",
        "structure-001.vtu",
    ] {
        assert!(out.join(f).is_file(), "no {f}");
    }
    let db = rusqlite::Connection::open(out.join("history.sqlite")).unwrap();
    let n: i64 = db
        .query_row("SELECT COUNT(*) FROM points", [], |r| r.get(0))
        .unwrap();
    assert_eq!(n, 2);
    for (k, speed) in [20.0, 30.0].iter().enumerate() {
        let case = std::fs::read_to_string(dir.join("wing.toml"))
            .unwrap()
            .replace("speed_m_s = 25.0", &format!("speed_m_s = {speed:.1}"));
        std::fs::write(dir.join("point.toml"), case).unwrap();
        let single = flexaero(&["run", "point.toml", "--json", "--out", "single"], &dir);
        assert_eq!(single.status.code(), Some(0), "{}", stderr(&single));
        let s: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
        assert_eq!(rows[k]["flight.speed_m_s"].as_f64(), Some(*speed));
        // The same analysis: CL equal to 1e-12.
        let (a, b) = (rows[k]["CL"].as_f64().unwrap(), s["CL"].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
        let sql: f64 = db
            .query_row("SELECT CL FROM points WHERE point = ?1", [k as i64], |r| {
                r.get(0)
            })
            .unwrap();
        assert!((sql - b).abs() <= 1e-12 * b.abs());
    }
}

#[test]
fn a_bad_sweep_key_is_one_line_naming_it_with_exit_2() {
    let dir = scratch("badkey");
    let o = flexaero(
        &["sweep", "wing.toml", "--set", "flight.spedd_m_s=1,2"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: flight.spedd_m_s: unknown field `spedd_m_s`"),
        "{err}"
    );
    let o = flexaero(
        &["sweep", "wing.toml", "--set", "flight.speed_m_s=20:30:0"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    insta::assert_snapshot!(stderr(&o), @"error: flight.speed_m_s step = 0 is out of range: valid non-zero, with the sign of stop − start = 10");
    assert!(!dir.join("results").exists());
}

#[test]
fn report_recreates_the_page_of_a_run() {
    let dir = scratch("report");
    let o = flexaero(&["run", "wing.toml", "--quiet"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let results = dir.join("results/sailplane");
    let first = std::fs::read(results.join("report.html")).unwrap();
    std::fs::remove_file(results.join("report.html")).unwrap();
    let o = flexaero(&["report", "results/sailplane"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        "report: results/sailplane/report.html"
    );
    assert_eq!(std::fs::read(results.join("report.html")).unwrap(), first);
    // A missing folder, and a folder no study wrote, are errors naming them.
    let o = flexaero(&["report", "nowhere"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: nowhere: "), "{}", stderr(&o));
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let o = flexaero(&["report", "empty"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: empty: has no study.json"),
        "{}",
        stderr(&o)
    );
    // A file of the results is missing: the error names it.
    std::fs::remove_file(results.join("summary.json")).unwrap();
    let o = flexaero(&["report", "results/sailplane"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: results/sailplane/summary.json: "),
        "{}",
        stderr(&o)
    );
}
