//! What rough sensing costs the hazards demo: closest approach, core entries
//! and replans as the sensing error grows.
//!
//! `cargo run --release --example sensing_study -- [--flights N] [--row K
//! ...] [MISSION EVENTS]` (default: 100 flights, seeds 1..=100, of
//! `missions/kmg-dlc.toml` with `missions/kmg-dlc-hazards.toml`, every row)
//! flies the same seeds under each sensing setting below (`--row`: only
//! those, numbered from 0, so the rows can run on several machines) and
//! prints one markdown row per setting. A flight's
//! margin is its closest approach to the edge of a true core (the smallest
//! over its hazards; negative inside); the figures are measured on the true
//! hazards, as `fly --json` reports them. Every figure is computed here, none
//! is stored.

use std::path::PathBuf;
use std::time::Instant;

use wxplan::flight::{Events, Flight, Reason, SourceForecasts};
use wxplan::mission::Mission;

/// (sensing range km (None: every hazard as it appears), position error
/// km, radius error %).
const SETTINGS: [(Option<f64>, f64, f64); 10] = [
    (None, 0.0, 0.0),
    (Some(0.0), 0.0, 0.0),
    (Some(50.0), 0.0, 0.0),
    (Some(50.0), 5.0, 0.0),
    (Some(50.0), 10.0, 0.0),
    (Some(50.0), 20.0, 0.0),
    (Some(50.0), 40.0, 0.0),
    (Some(50.0), 0.0, 10.0),
    (Some(50.0), 0.0, 25.0),
    (Some(50.0), 20.0, 25.0),
];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
    }
}

#[derive(Default)]
struct Row {
    flights: usize,
    no_takeoff: usize,
    reached: usize,
    margins: Vec<f64>,
    entries: usize,
    flights_entering: usize,
    replans: usize,
    requests: usize,
    time_h: Vec<f64>,
}

fn main() -> anyhow::Result<()> {
    let mut flights = 100u64;
    let mut rows: Vec<usize> = Vec::new();
    let mut paths = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--flights" {
            let v = args
                .next()
                .ok_or_else(|| anyhow::anyhow!("--flights: expected a count"))?;
            flights = v
                .parse()
                .map_err(|e| anyhow::anyhow!("--flights: expected a count, got {v:?}: {e}"))?;
        } else if a == "--row" {
            let v = args
                .next()
                .ok_or_else(|| anyhow::anyhow!("--row: expected a row number"))?;
            let k: usize = v
                .parse()
                .map_err(|e| anyhow::anyhow!("--row: expected a row number, got {v:?}: {e}"))?;
            anyhow::ensure!(k < SETTINGS.len(), "--row: expected 0..{}, got {k}", SETTINGS.len() - 1);
            rows.push(k);
        } else {
            paths.push(PathBuf::from(a));
        }
    }
    let (mission_path, events_path) = match paths.as_slice() {
        [] => (
            PathBuf::from("missions/kmg-dlc.toml"),
            PathBuf::from("missions/kmg-dlc-hazards.toml"),
        ),
        [m, e] => (m.clone(), e.clone()),
        _ => anyhow::bail!("expected MISSION EVENTS or nothing"),
    };
    let base = Mission::load(&mission_path)?;
    let events = Events::load(&events_path, base.grid_bounds())?;
    let forecasts = SourceForecasts::new(&base)?;
    println!(
        "{} with {}, seeds 1..={flights}, {} hazards",
        mission_path.display(),
        events_path.display(),
        events.hazard.len()
    );
    println!();
    println!(
        "| sensing range | position error | radius error | reached | median margin to core (km) | min margin (km) | core entries (flights) | mean replans (requests) | median time (h) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let t0 = Instant::now();
    for (k, &(range, pos, pct)) in SETTINGS.iter().enumerate() {
        if !rows.is_empty() && !rows.contains(&k) {
            continue;
        }
        let mut m = base.clone();
        m.flight.sensing_range_km = range;
        m.flight.position_error_km = pos;
        m.flight.radius_error_pct = pct;
        let mut row = Row::default();
        for seed in 1..=flights {
            row.flights += 1;
            let Ok(flight) = Flight::new(&m, &forecasts, &events, seed) else {
                row.no_takeoff += 1;
                continue;
            };
            let r = flight.run();
            row.reached += usize::from(r.reached);
            if r.reached {
                row.time_h.push(r.metrics.flight_time_h);
            }
            let margin = r
                .hazards
                .iter()
                .filter_map(|h| h.min_distance_km.map(|d| d - h.core_km))
                .fold(f64::INFINITY, f64::min);
            if margin.is_finite() {
                row.margins.push(margin);
            }
            let entries = r.hazards.iter().filter(|h| h.entered_core).count();
            row.entries += entries;
            row.flights_entering += usize::from(entries > 0);
            row.replans += r.replans.len();
            row.requests += r.replans.iter().filter(|p| p.reason == Reason::ReplanRequest).count();
        }
        let flown = (row.flights - row.no_takeoff).max(1) as f64;
        let min = row.margins.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "| {} | {pos} km | {pct} % | {}/{}{} | {:.1} | {:.1} | {} ({}) | {:.1} ({:.1}) | {:.2} |",
            range.map_or("none (as it appears)".to_string(), |r| format!("{r} km")),
            row.reached,
            row.flights,
            if row.no_takeoff > 0 {
                format!(", {} no plan", row.no_takeoff)
            } else {
                String::new()
            },
            median(row.margins.clone()),
            min,
            row.entries,
            row.flights_entering,
            row.replans as f64 / flown,
            row.requests as f64 / flown,
            median(row.time_h.clone()),
        );
        eprintln!("  {:.0} s so far", t0.elapsed().as_secs_f64());
    }
    Ok(())
}
