//! IIWD at the paper's parameters and the exact optimum, on both paper
//! missions. `cargo bench --bench planners`.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

fn setup(name: &str) -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions").join(name);
    match Setup::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e:#}"),
    }
}

fn planners(c: &mut Criterion) {
    let mut group = c.benchmark_group("planners");
    group.sample_size(10);
    for mission in ["kmg-dlc.toml", "jgn-foc.toml"] {
        let s = setup(mission);
        group.bench_function(format!("iiwd/{mission}"), |b| {
            b.iter(|| run(Algorithm::Iiwd.planner(&s.mission).as_mut(), &s.grid, 1))
        });
        group.bench_function(format!("optimal/{mission}"), |b| {
            b.iter(|| run(Algorithm::Optimal.planner(&s.mission).as_mut(), &s.grid, 0))
        });
        group.bench_function(format!("grid/{mission}"), |b| {
            b.iter(|| Setup::from_mission(s.mission.clone()).map(|s| s.grid.n_cells()))
        });
    }
    group.finish();
}

criterion_group!(benches, planners);
criterion_main!(benches);
