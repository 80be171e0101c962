//! `compare --runs 5` on both paper missions (every algorithm at its
//! defaults, 5 seeds, on a rayon pool), and one run of each heuristic at its
//! defaults (the floor: under 5 s a run). `cargo bench --bench compare`.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::compare::{self, CompareOptions};
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

fn setup(name: &str) -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions").join(name);
    match Setup::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e:#}"),
    }
}

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("compare");
    group.sample_size(10);
    for mission in ["kmg-dlc.toml", "jgn-foc.toml"] {
        let s = setup(mission);
        let m = &s.mission;
        let factory = |a: Algorithm| a.planner(m);
        group.bench_function(format!("runs5/{mission}"), |b| {
            b.iter(|| compare::compare(&m.name, &s.grid, &factory, &CompareOptions::default(), None, None))
        });
        for algo in [Algorithm::Aco, Algorithm::Ga, Algorithm::Qlearn, Algorithm::QlearnTime] {
            group.bench_function(format!("{}/{mission}", algo.name()), |b| {
                b.iter(|| run(algo.planner(m).as_mut(), &s.grid, 1))
            });
        }
    }
    group.finish();
}

criterion_group!(compare_benches, benches);
criterion_main!(compare_benches);
