//! The sink-speed optimisation at the shipped case's default mesh (26 × 9 nodes, half span):
//! one analysis, one analysis with the full gradient of every function the problem uses (both
//! from the undeformed shape, as a first evaluation), and the whole SLSQP optimisation (each
//! design starting from the last one's equilibrium, as `flexaero run` does). Issue 11
//! targets: analysis + gradient < 25 ms, optimisation < 0.3 s.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use flexaero::case::Case;
use flexaero::studies::optimisation::run::optimise;
use flexaero::studies::optimisation::{AerostructuralProblem, OptimisationStudy};
use flexaero::study::registry::parse_settings;

fn problem() -> AerostructuralProblem {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases");
    let case = Case::from_file(&dir.join("sailplane-sink-speed.toml")).unwrap();
    let settings = parse_settings::<OptimisationStudy>(&case).unwrap();
    AerostructuralProblem::new(&case, &settings, &dir).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut p = problem();
    let x0 = p.baseline();
    let warm_start = p.warm_start;
    // Single evaluations from the undeformed shape: repeated at one design, a warm start would
    // begin at its own equilibrium.
    p.warm_start = false;
    let mut g = c.benchmark_group("sink_speed");
    g.sample_size(10);
    g.bench_function("analysis", |b| b.iter(|| p.functions(&x0, false).unwrap()));
    g.bench_function("analysis_and_gradient", |b| {
        b.iter(|| p.functions(&x0, true).unwrap())
    });
    let history =
        std::env::temp_dir().join(format!("flexaero-bench-{}.sqlite", std::process::id()));
    g.bench_function("optimisation", |b| {
        b.iter(|| {
            let mut q = p.clone();
            q.warm_start = warm_start;
            optimise(&mut q, &x0, &history, false).unwrap()
        })
    });
    g.finish();
    let _ = std::fs::remove_file(&history);
}

criterion_group!(benches, bench);
criterion_main!(benches);
