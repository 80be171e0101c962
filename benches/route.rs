//! Route repair plus waypoint reduction on KMG-DLC: at the mission's 0.25
//! degrees, and at 0.05 degrees with p_min 2 km (floor: under 50 ms at 0.25
//! degrees). The grid path is the exact optimum, planned once outside the
//! timing.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::mission::Mission;
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;
use wxplan::route::{self, waypoints};

fn setup(resolution: f64, p_min: f64) -> (Setup, Vec<usize>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml");
    let mut m = Mission::load(&path).expect("mission");
    m.grid.resolution_deg = resolution;
    m.uav.p_min_km = p_min;
    let s = Setup::from_mission(m).expect("setup");
    let out = run(Algorithm::Optimal.planner(&s.mission).as_mut(), &s.grid, 0);
    let p = out.best.expect("a path").path;
    (s, p)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("route");
    group.sample_size(20);
    for (name, res, p_min) in [
        ("kmg-dlc 0.25 deg", 0.25, 10.0),
        ("kmg-dlc 0.05 deg p_min 2 km", 0.05, 2.0),
    ] {
        let (s, path) = setup(res, p_min);
        let opts = waypoints::WaypointOptions {
            max_waypoints: 10_000,
            tolerance_km: 0.0,
            altitude_amsl_m: s.grid.params.altitude_m,
            relative_to_home_m: None,
            takeoff: s.mission.route.takeoff,
            profile: None,
        };
        let r = route::build(&s.grid, &path);
        let w = waypoints::reduce(&s.grid, &r, &opts).expect("waypoints");
        eprintln!(
            "{name}: {} cells on the path, route {:.1} km, {} corners repaired, {} waypoints",
            path.len(),
            r.metrics.distance_km,
            r.repaired_corners,
            w.items.len()
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                let r = route::build(&s.grid, &path);
                waypoints::reduce(&s.grid, &r, &opts).map(|w| w.items.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
