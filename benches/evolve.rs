//! The exact optimum on the time-dependent graph against the frozen (static)
//! optimum, on KMG-DLC: evolving weather at one level (4D) and five levels
//! (3D + time). `cargo bench --bench evolve`.
//!
//! The graphs are built once outside the timed loop (their grids come from
//! the world's cache); `build/...` times the graph's construction from cached
//! grids alone.
//!
//! Then `paired`: each 4D and 3D solve followed by a frozen solve, 21
//! pairs, so that a shared machine's load falls on both alike; the medians
//! and the median of the per-pair ratios are printed against the issue's
//! floors (4D within 3x, 3D over five levels within 10x of the frozen
//! optimum).

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::evolve::build::{self, Grids};
use wxplan::evolve::optimal4d;
use wxplan::mission::Mission;
use wxplan::mission::planning::WeatherMode;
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
    let mut paired = Vec::new();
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
        paired.push((name, m, g));
    }
    group.finish();

    let time = |f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        f();
        t0.elapsed()
    };
    for (name, m, g) in &paired {
        let (mut td, mut frozen, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..21 {
            let a = time(&mut || {
                std::hint::black_box(optimal4d::solve(g, &m.optimal, &mut RunCtl::default()));
            });
            let f = time(&mut || {
                std::hint::black_box(run(Algorithm::Optimal.planner(&s.mission).as_mut(), &s.grid, 0));
            });
            td.push(a.as_secs_f64() * 1e3);
            frozen.push(f.as_secs_f64() * 1e3);
            ratio.push(a.as_secs_f64() / f.as_secs_f64().max(Duration::from_nanos(1).as_secs_f64()));
        }
        let floor = if name.starts_with("3d") { 10.0 } else { 3.0 };
        eprintln!(
            "evolve/paired {name} (21 pairs): {:.2} ms against the frozen optimum's {:.2} ms; median ratio {:.2}x (floor {floor}x)",
            median(&mut td),
            median(&mut frozen),
            median(&mut ratio)
        );
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

criterion_group!(benches, evolve);
criterion_main!(benches);
