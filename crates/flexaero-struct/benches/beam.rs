//! Linear beam solver cost: build (sparse assembly + ordering + symbolic and numeric
//! Cholesky), refactor (assembly + numeric Cholesky on the kept pattern) and one solve, for
//! cantilever tubes of 50, 200 and 2 000 elements (300, 1 200 and 12 000 DOF) and a ladder
//! frame of 2 000 elements (two spars joined by rungs: closed loops, and one branch).

use criterion::{Criterion, criterion_group, criterion_main};
use flexaero_core::Vec3;
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{
    BeamElement, BeamModel, IsotropicMaterial, LinearBeamSolver, NodalLoads, Support, TubeSection,
    element_stresses,
};
use std::hint::black_box;

/// Two spars along y (1 m apart, 0.5 m bays) joined by a rung at every station, with a strut
/// up from the middle of the first spar; clamped at the root of the first spar.
/// 3 `bays` + 2 elements, 2 `bays` + 3 nodes.
fn ladder(bays: usize) -> BeamModel {
    let material = IsotropicMaterial::aluminium_7075();
    let tube = |outer_radius: f64| TubeSection {
        outer_radius,
        wall_thickness: 0.1 * outer_radius,
    };
    let mut nodes = Vec::new();
    for i in 0..=bays {
        let y = 0.5 * i as f64;
        nodes.push(Vec3::new(0.0, y, 0.0));
        nodes.push(Vec3::new(1.0, y, 0.0));
    }
    nodes.push(Vec3::new(0.0, 0.25 * bays as f64, 1.5));
    let element = |a: usize, b: usize, orientation: Vec3, r: f64| BeamElement {
        nodes: [a, b],
        section: tube(r),
        material,
        orientation,
    };
    let mut elements = Vec::new();
    for i in 0..bays {
        elements.push(element(2 * i, 2 * i + 2, Vec3::z(), 0.04));
        elements.push(element(2 * i + 1, 2 * i + 3, Vec3::z(), 0.03));
    }
    for i in 0..=bays {
        elements.push(element(2 * i, 2 * i + 1, Vec3::z(), 0.02));
    }
    elements.push(element(2 * (bays / 2), nodes.len() - 1, Vec3::x(), 0.02));
    BeamModel {
        nodes,
        elements,
        support: Support::Clamped { node: 0 },
    }
}

fn uniform_loads(n_nodes: usize) -> NodalLoads {
    let mut loads = NodalLoads::zeros(n_nodes);
    for f in &mut loads.force {
        *f = Vec3::new(0.0, 0.0, 100.0);
    }
    loads
}

/// build / refactor / solve of one model, under `name`.
fn bench_solver(c: &mut Criterion, name: &str, model: &BeamModel) {
    c.bench_function(&format!("build_{name}"), |b| {
        b.iter(|| LinearBeamSolver::new(black_box(model)).unwrap())
    });
    let mut solver = LinearBeamSolver::new(model).unwrap();
    c.bench_function(&format!("refactor_{name}"), |b| {
        b.iter(|| solver.refactor(black_box(model)).unwrap())
    });
    let loads = uniform_loads(model.nodes.len());
    c.bench_function(&format!("solve_{name}"), |b| {
        b.iter(|| solver.solve(black_box(&loads)).unwrap())
    });
}

fn bench(c: &mut Criterion) {
    let section = TubeSection {
        outer_radius: 0.05,
        wall_thickness: 0.004,
    };
    for n in [50usize, 200, 2000] {
        let model = cantilever_tube(
            n,
            Vec3::zeros(),
            Vec3::y(),
            10.0,
            Vec3::z(),
            section,
            IsotropicMaterial::aluminium_7075(),
        );
        bench_solver(c, &format!("{n}_elements"), &model);
        let solver = LinearBeamSolver::new(&model).unwrap();
        let u = solver.solve(&uniform_loads(n + 1)).unwrap();
        c.bench_function(&format!("stresses_{n}_elements"), |b| {
            b.iter(|| element_stresses(black_box(&model), black_box(&u)))
        });
    }
    let frame = ladder(666);
    assert_eq!(frame.elements.len(), 2000);
    bench_solver(c, "ladder_2000_elements", &frame);
}

criterion_group!(benches, bench);
criterion_main!(benches);
