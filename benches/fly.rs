//! `fly` on the KMG-DLC hazard demo: the whole simulated flight, with its
//! forecast and hazard replans. `cargo bench --bench fly`.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wxplan::flight::{Events, Flight, SourceForecasts};
use wxplan::mission::Mission;

fn fly(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions");
    let mission = match Mission::load(&dir.join("kmg-dlc.toml")) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let events = match Events::load(&dir.join("kmg-dlc-hazards.toml"), mission.grid_bounds()) {
        Ok(e) => e,
        Err(e) => panic!("{e}"),
    };
    let forecasts = match SourceForecasts::new(&mission) {
        Ok(f) => f,
        Err(e) => panic!("{e:#}"),
    };
    // The replans of one flight, for the record.
    if let Ok(f) = Flight::new(&mission, &forecasts, &events, 1) {
        let r = f.run();
        for p in &r.replans {
            eprintln!("replan at {:.2} h ({:?}): {:.1} ms", p.t_h, p.reason, p.elapsed_ms);
        }
    }
    let mut g = c.benchmark_group("fly");
    g.sample_size(10);
    g.bench_function("kmg-dlc-hazards", |b| {
        b.iter(|| Flight::new(&mission, &forecasts, &events, 1).map(|f| f.run().track.len()))
    });
    g.finish();
}

criterion_group!(benches, fly);
criterion_main!(benches);
