//! Linear beam solver cost: build (sparse assembly + ordering + symbolic and numeric
//! Cholesky), refactor (assembly + numeric Cholesky on the kept pattern) and one solve, for
//! cantilever tubes of 50, 200 and 2 000 elements (300, 1 200 and 12 000 DOF) and a ladder
//! frame of 2 000 elements (two spars joined by rungs: closed loops, and one branch); and the
//! natural modes, sparse and dense (`bench_modes`).

use criterion::{Criterion, criterion_group, criterion_main};
use flexaero_core::Vec3;
use flexaero_struct::beam::{
    MassModel, NaturalModes, assemble_mass_dense, assemble_stiffness_dense,
};
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{
    BeamModel, IsotropicMaterial, LinearBeamSolver, NodalLoads, TubeSection, element_stresses,
};
use std::hint::black_box;

/// The branched frame of the sparse benchmarks ([`flexaero_struct::samples::ladder_frame`]).
fn ladder(bays: usize) -> BeamModel {
    flexaero_struct::samples::ladder_frame(bays)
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

/// Natural modes (issue 12): the 20 lowest modes of 6 000-DOF structures by the sparse
/// shift-invert block Lanczos (`NaturalModes::sparse`: assembly, ordering, factorisations,
/// recurrence, Sturm check) — a 999-element tube cantilever (5 994 free DOFs) and the
/// free–free ladder frame of 1 001 nodes (6 006 DOFs, six rigid-body modes); and on a
/// 99-element cantilever (594 DOFs) the sparse solver beside the dense one
/// (`NaturalModes::dense` on the assembled dense K and M, assembly included).
fn bench_modes(c: &mut Criterion) {
    let section = TubeSection {
        outer_radius: 0.05,
        wall_thickness: 0.004,
    };
    let tube = |n: usize| {
        cantilever_tube(
            n,
            Vec3::zeros(),
            Vec3::y(),
            10.0,
            Vec3::z(),
            section,
            IsotropicMaterial::aluminium_7075(),
        )
    };
    let none = MassModel::default();
    let mut group = c.benchmark_group("modes");
    group.sample_size(20);
    let large = tube(999);
    let frame = ladder(499);
    assert_eq!(frame.nodes.len(), 1001);
    for (name, model, free_free) in [
        ("sparse_20_modes_tube_999_elements", &large, false),
        ("sparse_20_modes_free_ladder_1001_nodes", &frame, true),
    ] {
        let is_fixed = |d: usize| !free_free && model.support.is_fixed(d);
        assert!(
            NaturalModes::sparse(model, &none, is_fixed, 20)
                .unwrap()
                .is_converged()
        );
        group.bench_function(name, |b| {
            b.iter(|| NaturalModes::sparse(black_box(model), &none, is_fixed, 20).unwrap())
        });
    }
    let small = tube(99);
    let is_fixed = |d: usize| small.support.is_fixed(d);
    group.bench_function("sparse_20_modes_tube_99_elements", |b| {
        b.iter(|| NaturalModes::sparse(black_box(&small), &none, is_fixed, 20).unwrap())
    });
    group.bench_function("dense_20_modes_tube_99_elements", |b| {
        b.iter(|| {
            let k = assemble_stiffness_dense(black_box(&small));
            let m = assemble_mass_dense(&small, &none);
            NaturalModes::dense(&k, &m, &small.nodes, is_fixed, 20).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench, bench_modes);
criterion_main!(benches);
