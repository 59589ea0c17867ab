//! aero.vtu, structure.vtu and sweep.pvd read back by an independent reader, meshio (PyPI),
//! which the test installs with pip when it is missing. Values must come back exactly: the
//! writer prints floats in shortest round-trip form and meshio parses them with numpy. A
//! machine without Python or pip fails these tests (`.ci/run` installs them): they never pass
//! by skipping.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use flexaero::Case;
use flexaero::case::StudyTable;
use flexaero::study::RunOptions;
use flexaero_aero::vlm::forces::quad_normal_area;

fn python() -> Option<&'static str> {
    ["python3", "python"].into_iter().find(|p| {
        Command::new(p)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// Python with meshio importable, installing it with pip if needed; a machine without Python
/// or pip fails the test with a message saying what to install.
fn meshio_python() -> &'static str {
    let py = python().expect(
        "python3 is missing: these tests read the ParaView files back with meshio (Debian: \
         apt-get install python3 python3-pip; .ci/run installs them)",
    );
    let has = |py: &str| {
        Command::new(py)
            .args(["-c", "import meshio"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if has(py) {
        return py;
    }
    let pip = Command::new(py).args(["-m", "pip", "--version"]).output();
    assert!(
        pip.is_ok_and(|o| o.status.success()),
        "pip is missing, so meshio cannot be installed (Debian: apt-get install python3-pip; \
         .ci/run installs it, or run `python3 -m pip install meshio`)"
    );
    let install = Command::new(py)
        .args(["-m", "pip", "install", "--quiet", "meshio"])
        .output()
        .unwrap();
    assert!(
        install.status.success(),
        "pip install meshio failed: {}",
        String::from_utf8_lossy(&install.stderr)
    );
    assert!(has(py), "meshio still not importable after pip install");
    py
}

const READER: &str = r#"
import json, sys, meshio
m = meshio.read(sys.argv[1])
out = {"points": m.points.tolist(),
       "cells": [[b.type, b.data.tolist()] for b in m.cells],
       "point_data": {k: v.tolist() for k, v in m.point_data.items()},
       "cell_data": {k: [(a.ravel() if a.ndim > 1 and a.shape[1] == 1 else a).tolist() for a in v]
                     for k, v in m.cell_data.items()}}
print(json.dumps(out))
"#;

fn read_with_meshio(py: &str, file: &Path) -> serde_json::Value {
    let o = Command::new(py)
        .args(["-c", READER])
        .arg(file)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "meshio could not read {}: {}",
        file.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn vec3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("vtk-{name}"))
}

#[test]
fn meshio_reads_back_the_aero_and_structure_grids_exactly() {
    let py = meshio_python();
    let case = Case::default_case();
    let output = common::analyse(&case, Path::new("."));
    let (vehicle, result) = (&output.vehicle, &output.result);
    let dir = scratch("static").join("sailplane");
    common::write_static(&dir, &case, &output);

    // Aero: quads of the deformed mesh.
    let aero = read_with_meshio(py, &dir.join("aero.vtu"));
    let base = &vehicle.lattice.meshes[0];
    let mesh = &result.solution.vlm().unwrap().meshes[0];
    let points = aero["points"].as_array().unwrap();
    assert_eq!(points.len(), mesh.vertices.len());
    let disp = aero["point_data"]["displacement"].as_array().unwrap();
    for (k, (v, v0)) in mesh.vertices.iter().zip(&base.vertices).enumerate() {
        assert_eq!(vec3(&points[k]), [v.x, v.y, v.z], "point {k}");
        let d = v - v0;
        assert_eq!(vec3(&disp[k]), [d.x, d.y, d.z], "displacement {k}");
    }
    let cells = aero["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 1);
    assert_eq!(cells[0][0], "quad");
    let quads = cells[0][1].as_array().unwrap();
    assert_eq!(quads.len(), mesh.n_panels());
    let gamma = aero["cell_data"]["Gamma"][0].as_array().unwrap();
    let dcp = aero["cell_data"]["DeltaCp"][0].as_array().unwrap();
    let sol = &result.solution.vlm().unwrap().aero.surfaces[0];
    let q = output.flight.dynamic_pressure;
    let mut lift_from_dcp = 0.0;
    for (p, quad) in quads.iter().enumerate() {
        let ids: Vec<usize> = quad
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i.as_u64().unwrap() as usize)
            .collect();
        assert_eq!(gamma[p].as_f64().unwrap(), sol.gamma[p]);
        // ΔCp recomputed from the points meshio read: F·n̂/(qA), n̂A = ½ d₁ × d₂ (1e-12:
        // the same formula, evaluated in another order).
        let c = ids.iter().map(|&i| mesh.vertices[i]).collect::<Vec<_>>();
        let (n, area) = quad_normal_area(c[0], c[1], c[2], c[3]);
        let expected = sol.forces.force[p].dot(&n) / (q * area);
        let got = dcp[p].as_f64().unwrap();
        assert!(
            (got - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "{got} {expected}"
        );
        lift_from_dcp += got * q * area * n.z;
    }
    // Conservation: Σ ΔCp q A n̂_z over the half wing is the normal-force part of the half
    // wing's vertical force Σ F_z (the Kutta–Joukowski force of a flat ring at α = 3° has an
    // in-plane part: 2 % covers cos/sin of the local incidence).
    let fz: f64 = sol.forces.force.iter().map(|f| f.z).sum();
    assert!(
        (lift_from_dcp / fz - 1.0).abs() < 0.02,
        "{lift_from_dcp} vs {fz}"
    );

    // Structure: lines of the deformed beam.
    let st = read_with_meshio(py, &dir.join("structure.vtu"));
    let beam = &vehicle.structures[0].beam;
    let u = &result.solution.displacements()[0];
    let points = st["points"].as_array().unwrap();
    let t = st["point_data"]["displacement"].as_array().unwrap();
    let r = st["point_data"]["rotation"].as_array().unwrap();
    assert_eq!(points.len(), beam.nodes.len());
    for k in 0..beam.nodes.len() {
        let x = beam.nodes[k] + u.translation[k];
        assert_eq!(vec3(&points[k]), [x.x, x.y, x.z]);
        let (tk, rk) = (u.translation[k], u.rotation[k]);
        assert_eq!(vec3(&t[k]), [tk.x, tk.y, tk.z]);
        assert_eq!(vec3(&r[k]), [rk.x, rk.y, rk.z]);
    }
    assert_eq!(st["cells"][0][0], "line");
    assert_eq!(
        st["cells"][0][1].as_array().unwrap().len(),
        beam.elements.len()
    );
    // Cell data are the spanwise table's values (one element per strip).
    let vm = st["cell_data"]["von_mises"][0].as_array().unwrap();
    let failure = st["cell_data"]["failure"][0].as_array().unwrap();
    for (e, row) in result.spanwise.iter().enumerate() {
        assert_eq!(vm[e].as_f64().unwrap(), row.von_mises_pa);
        assert_eq!(failure[e].as_f64().unwrap(), row.failure);
    }
}

#[test]
fn the_sweep_series_lists_readable_files_for_every_point() {
    let py = meshio_python();
    let case = Case::default_case();
    let mut settings = toml::Table::new();
    settings.insert(
        "set".into(),
        toml::Value::Array(vec![toml::Value::String("flight.alpha_deg=2,4".into())]),
    );
    let sweep = case.with_study(StudyTable::new("sweep", settings));
    let root = scratch("pvd");
    let run = flexaero::registry()
        .run(
            &sweep,
            Path::new("."),
            &RunOptions {
                out_root: &root,
                restart: false,
                progress: &|_| {},
            },
        )
        .unwrap();
    let dir = run.dir.clone();
    let pvd = std::fs::read_to_string(dir.join("sweep.pvd")).unwrap();
    let files: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    assert_eq!(
        files,
        [
            "aero-000.vtu",
            "structure-000.vtu",
            "aero-001.vtu",
            "structure-001.vtu"
        ]
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "tip_deflection_m")
        .unwrap();
    for k in 0..2 {
        let st = read_with_meshio(py, &dir.join(files[2 * k + 1]));
        let t = st["point_data"]["displacement"].as_array().unwrap();
        // The tip deflection of each point's structure file is that point's table value.
        let tip = vec3(t.last().unwrap())[2];
        let row: Vec<&str> = csv.lines().nth(k + 1).unwrap().split(',').collect();
        assert_eq!(tip, row[col].parse::<f64>().unwrap());
        assert_eq!(t.len(), case.surface[0].n_span_nodes);
    }
}
