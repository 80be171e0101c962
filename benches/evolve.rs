//! The exact optimum on the time-dependent graph against the frozen (static)
//! optimum, on KMG-DLC: evolving weather at one level (4D) and five levels
//! (3D + time). `cargo bench --bench evolve`.
//!
//! The graphs are built once outside the timed loop (their grids come from
//! the world's cache); `build/...` times the graph's construction from cached
//! grids alone.

use std::path::Path;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::evolve::build::{self, Grids};
use wxplan::evolve::config::WeatherMode;
use wxplan::mission::Mission;
use wxplan::planner::optimal4d;
use wxplan::planner::{Algorithm, RunCtl, run};
use wxplan::report::Setup;
use wxplan::world::MissionWorld;

fn mission(levels: Option<Vec<f64>>) -> Mission {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("missions")
        .join("kmg-dlc.toml");
    let mut m = Mission::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    m.planning.weather = WeatherMode::Evolving;
    m.route.levels_m = levels;
    m
}

fn evolve(c: &mut Criterion) {
    let mut group = c.benchmark_group("evolve");
    group.sample_size(10);
    let s = Setup::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("missions")
            .join("kmg-dlc.toml"),
    )
    .unwrap_or_else(|e| panic!("{e:#}"));
    group.bench_function("frozen-optimum/kmg-dlc", |b| {
        b.iter(|| run(Algorithm::Optimal.planner(&s.mission).as_mut(), &s.grid, 0))
    });
    for (name, levels) in [
        ("4d-optimum/kmg-dlc", None),
        (
            "3d-5-levels-optimum/kmg-dlc",
            Some(vec![4500.0, 5250.0, 6000.0, 6750.0, 7500.0]),
        ),
    ] {
        let m = mission(levels);
        let source = wxplan::world::open_weather(&m).unwrap_or_else(|e| panic!("{e:#}"));
        let grids = Grids::new(Arc::new(MissionWorld::new(m.clone(), source)));
        let base = grids.grid(0, m.route.altitude_m).unwrap_or_else(|e| panic!("{e}"));
        let (_, g) = build::optimum(&grids, &base, 0.0, &mut RunCtl::default()).unwrap_or_else(|e| panic!("{e}"));
        let products: Vec<(usize, f64)> = g
            .spec
            .products
            .iter()
            .copied()
            .zip(g.spec.times_h.iter().copied())
            .collect();
        group.bench_function(name, |b| {
            b.iter(|| optimal4d::solve(&g, &m.optimal, &mut RunCtl::default()))
        });
        group.bench_function(format!("build/{name}"), |b| {
            b.iter(|| build::graph(&grids, &base, &products, 0.0).map(|g| g.n_cells()))
        });
    }
    group.finish();
}

criterion_group!(benches, evolve);
criterion_main!(benches);
