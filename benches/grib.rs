//! Loading the GFS file and building the planning grid of the GFS mission
//! (floor: under 1 s for both). Needs `../shared/data/` beside the checkout.

use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::grid::PlanningGrid;
use wxplan::mission::Mission;
use wxplan::world;

const GFS: &str = "gfs.t12z.pgrbf120.2p5deg.grib2";

fn mission() -> Option<Mission> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = [root.join("../shared/data"), PathBuf::from("/work/shared/data")]
        .into_iter()
        .find(|d| d.join(GFS).is_file())?;
    let mut m = Mission::load(&root.join("missions/gfs-2011-01-15-china.toml")).ok()?;
    if !m.resolve(&m.weather.files[0]).is_file() {
        m.weather.files = vec![data.join(GFS)];
    }
    Some(m)
}

fn bench(c: &mut Criterion) {
    let Some(m) = mission() else {
        eprintln!("SKIPPED: the GFS file is not in ../shared/data");
        return;
    };
    let mut g = c.benchmark_group("grib");
    g.sample_size(20);
    g.bench_function("open_gfs", |b| {
        b.iter(|| world::open_weather(&m).map(|s| s.valid_times().len()).unwrap_or(0))
    });
    let src = match world::open_weather(&m) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("SKIPPED: {e}");
            return;
        }
    };
    let product = src.product_at(m.route.takeoff);
    g.bench_function("grid_gfs_mission", |b| {
        b.iter(|| {
            PlanningGrid::from_source(&m, src.as_ref(), product)
                .map(|g| g.n_cells())
                .unwrap_or(0)
        })
    });
    g.bench_function("open_and_grid_gfs_mission", |b| {
        b.iter(|| {
            world::open_weather(&m)
                .ok()
                .and_then(|s| PlanningGrid::from_source(&m, s.as_ref(), s.product_at(m.route.takeoff)).ok())
                .map(|g| g.n_cells())
                .unwrap_or(0)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
