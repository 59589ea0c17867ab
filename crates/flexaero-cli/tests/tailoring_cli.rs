//! The F1 rear-wing tailoring study end to end through the binary: a small study (9 × 4 nodes,
//! two plies, eight evaluations) runs with exit code 0, writes every file of its results
//! folder and no temporary ones, and `flexaero history` reads its record back.

use std::path::Path;
use std::process::Command;

use flexaero::Case;
use flexaero::case::StudyTable;
use flexaero::studies::sweep::set_case_value;
use flexaero::study::registry::parse_settings;
use flexaero_f1::TailoringStudy;
use flexaero_f1::results::{SPEED_SWEEP_CSV, SPEED_SWEEP_MD, SUMMARY_MD, TAILORING_JSON};
use flexaero_f1::settings::TailoringSettings;

/// The files of a tailoring results folder (besides `report.html` and `study.json`).
const TAILORING_FILES: [&str; 5] = [
    SPEED_SWEEP_CSV,
    SPEED_SWEEP_MD,
    SUMMARY_MD,
    TAILORING_JSON,
    flexaero_opt::HISTORY_FILE_NAME,
];

fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .parent()
        .unwrap()
}

/// The shipped F1 case on a 9 × 4 mesh, two plies, four sweep speeds and eight evaluations.
fn small_case() -> Case {
    let mut case = Case::from_file(&repo_root().join("cases/f1-rear-wing.toml")).unwrap();
    for (key, value) in [
        ("surface[0].n_span_nodes", toml::Value::Integer(9)),
        ("surface[0].n_chord_nodes", toml::Value::Integer(4)),
    ] {
        case = set_case_value(&case, key, &value).unwrap();
    }
    assert_eq!(
        case.study.kind, "tailoring",
        "the shipped case is a tailoring study"
    );
    let mut settings: TailoringSettings = parse_settings::<TailoringStudy>(&case).unwrap();
    settings.ply_counts = vec![2];
    settings.speeds_m_s = vec![30.0, 60.0, 90.0, 100.0];
    settings.max_evaluations = 8;
    settings.n_initial = 6;
    let table = toml::Value::try_from(&settings).unwrap();
    case = case.with_study(StudyTable::new(
        "tailoring",
        table.as_table().unwrap().clone(),
    ));
    case.case.name = "f1-small".into();
    flexaero_f1::registry().check(&case).unwrap();
    case
}

#[test]
fn the_cli_runs_a_small_tailoring_case_and_writes_every_file() {
    let dir = std::env::temp_dir().join(format!("flexaero-tailoring-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let case = small_case();
    let case_path = dir.join("f1-small.toml");
    std::fs::write(&case_path, case.to_toml().unwrap()).unwrap();
    let exe = env!("CARGO_BIN_EXE_flexaero");
    let out = Command::new(exe)
        .args(["run", case_path.to_str().unwrap(), "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let results = dir.join("results").join("f1-small");
    for f in TAILORING_FILES {
        let p = results.join(f);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 0,
            "{f} missing"
        );
    }
    // Four wings (benchmark, optimum, realised, selected) × the sweep speeds (4 + the design
    // speed 92) + the header.
    let csv = std::fs::read_to_string(results.join("speed_sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 5);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(results.join("tailoring.json")).unwrap())
            .unwrap();
    let evaluations = json["evaluations"].as_u64().unwrap() as usize;
    assert!((6..=8).contains(&evaluations));
    // `flexaero history` reads the recorded optimisation: one CSV row per evaluation.
    let hist = Command::new(exe)
        .args(["history", "--csv"])
        .arg(&results)
        .output()
        .unwrap();
    assert_eq!(hist.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&hist.stdout).lines().count(),
        1 + evaluations
    );
    // No temporary folder or history file is left next to the results.
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("results"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty());
}
