//! What planning on the evolving weather is worth, on the synthetic weather.
//!
//! `cargo run --release --example evolve_study -- [--days N] [--levels]
//! [MISSION ...]` (default: 10 take-off days from the mission's own, both
//! paper missions) prints, per take-off day:
//!
//! - the frozen plan: the exact static optimum on the product in force at
//!   take-off (what wxplan plans today), then flown on the evolving weather
//!   (the wind interpolated in time between products, the feasibility
//!   windows checked): the time it really takes, its risk, and whether it
//!   crosses a closed window;
//! - the evolving plan: the exact 4D optimum on the same evolving weather.
//!
//! With `--levels`, also the best single level of `5 levels` (each one's 4D
//! optimum at that level alone) against the level-choosing 4D optimum over
//! all of them. Every figure is computed here, none is stored.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use chrono::Duration;
use wxplan::evolve::build::{self, Grids};
use wxplan::evolve::path::evaluate_at_level;
use wxplan::mission::Mission;
use wxplan::mission::planning::WeatherMode;
use wxplan::planner::{Algorithm, RunCtl, run};
use wxplan::world::MissionWorld;

const LEVELS: [f64; 5] = [4500.0, 5250.0, 6000.0, 6750.0, 7500.0];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

struct Day {
    /// The static optimum's time on the product at take-off (`None`: no
    /// path there).
    frozen_planned_h: Option<f64>,
    frozen_flown_h: Option<f64>,
    frozen_risk: f64,
    frozen_breaks: usize,
    /// Whether the frozen plan, flown on the evolving weather, keeps every
    /// rule (windows included).
    frozen_feasible: bool,
    evolving_h: Option<f64>,
    evolving_risk: f64,
    /// How the 4D optimum ended.
    evolving_status: String,
}

fn day(m: &Mission) -> anyhow::Result<Day> {
    let source = wxplan::world::open_weather(m)?;
    let grids = Grids::new(Arc::new(MissionWorld::new(m.clone(), source)));
    let base = grids.grid(0, m.route.altitude_m).map_err(anyhow::Error::msg)?;
    let frozen = run(Algorithm::Optimal.planner(&frozen_mission(m)).as_mut(), &base, 0);
    let (r, g) = build::optimum(&grids, &base, 0.0, &mut RunCtl::default()).map_err(anyhow::Error::msg)?;
    let evolving_status = match (&r.best, r.proven_optimal, r.status) {
        (Some(_), true, _) => "optimal".to_string(),
        (_, _, s) => format!("{s:?}"),
    };
    let mut day = Day {
        frozen_planned_h: None,
        frozen_flown_h: None,
        frozen_risk: f64::NAN,
        frozen_breaks: 0,
        frozen_feasible: false,
        evolving_h: r.best.as_ref().map(|p| p.eval.metrics.flight_time_h),
        evolving_risk: r.best.as_ref().map_or(f64::NAN, |p| p.eval.metrics.risk_degree),
        evolving_status,
    };
    let Some(f) = frozen.best else {
        return Ok(day);
    };
    // The frozen path flown on every product (its flight may end later than
    // the optimum's horizon).
    let all = build::products(m, &grids.valid_times()).map_err(anyhow::Error::msg)?;
    let full = if g.n_products() == all.len() {
        g
    } else {
        build::graph(&grids, &base, &all, 0.0).map_err(anyhow::Error::msg)?
    };
    let (_, ev) = evaluate_at_level(&full, &f.path, full.spec.start_level);
    day.frozen_planned_h = Some(f.eval.metrics.flight_time_h);
    day.frozen_flown_h = ev.connected.then_some(ev.metrics.flight_time_h);
    day.frozen_risk = ev.metrics.risk_degree;
    day.frozen_breaks = ev.window_breaks;
    day.frozen_feasible = ev.feasible();
    Ok(day)
}

/// The mission as planned today: frozen weather, one level.
fn frozen_mission(m: &Mission) -> Mission {
    let mut f = m.clone();
    f.planning.weather = WeatherMode::Frozen;
    f.route.levels_m = None;
    f
}

/// The 4D optimum's time at one level, and over all of `LEVELS`.
fn levels(m: &Mission) -> anyhow::Result<(Vec<Option<f64>>, Option<f64>, usize)> {
    let source = wxplan::world::open_weather(m)?;
    let mut per_level = Vec::new();
    for &z in &LEVELS {
        let mut one = m.clone();
        one.route.altitude_m = z;
        one.route.levels_m = None;
        let grids = Grids::new(Arc::new(MissionWorld::new(one.clone(), source.clone())));
        let base = grids.grid(0, z).map_err(anyhow::Error::msg)?;
        let t = build::optimum(&grids, &base, 0.0, &mut RunCtl::default())
            .ok()
            .and_then(|(r, _)| r.best.map(|p| p.eval.metrics.flight_time_h));
        per_level.push(t);
    }
    let mut all = m.clone();
    all.route.levels_m = Some(LEVELS.to_vec());
    let grids = Grids::new(Arc::new(MissionWorld::new(all.clone(), source)));
    let base = grids.grid(0, all.route.altitude_m).map_err(anyhow::Error::msg)?;
    let (r, _) = build::optimum(&grids, &base, 0.0, &mut RunCtl::default()).map_err(anyhow::Error::msg)?;
    let changes = r.best.as_ref().map_or(0, |p| p.eval.level_changes);
    Ok((per_level, r.best.map(|p| p.eval.metrics.flight_time_h), changes))
}

fn main() -> anyhow::Result<()> {
    let mut days = 10i64;
    let mut with_levels = false;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--days" => days = args.next().and_then(|v| v.parse().ok()).unwrap_or(10),
            "--levels" => with_levels = true,
            _ => files.push(PathBuf::from(a)),
        }
    }
    if files.is_empty() {
        files = vec!["missions/kmg-dlc.toml".into(), "missions/jgn-foc.toml".into()];
    }
    for file in files {
        let base = Mission::load(&file)?;
        println!("## {} ({})", base.name, file.display());
        println!(
            "| take-off | frozen planned h | frozen flown h | frozen breaks | evolving h (status) | saved h | frozen risk | evolving risk |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        let mut saved = Vec::new();
        let mut risk_saved = Vec::new();
        let mut broke = 0;
        let mut n = 0;
        for d in 0..days {
            let mut m = base.clone();
            m.route.takeoff = base.route.takeoff + Duration::days(d);
            m.planning.weather = WeatherMode::Evolving;
            m.route.levels_m = None;
            let t0 = Instant::now();
            let r = match day(&m) {
                Ok(r) => r,
                Err(e) => {
                    println!("| {} | error: {e} |", m.route.takeoff.format("%m-%d"));
                    continue;
                }
            };
            n += 1;
            if r.frozen_planned_h.is_some() && !r.frozen_feasible {
                broke += 1;
            }
            // Saved: only where the frozen plan is feasible on the evolving
            // weather (otherwise it is not a plan the aircraft may fly).
            let s = match (r.frozen_feasible, r.frozen_flown_h, r.evolving_h) {
                (true, Some(a), Some(b)) => {
                    saved.push(a - b);
                    risk_saved.push(r.frozen_risk - r.evolving_risk);
                    format!("{:.3}", a - b)
                }
                _ => "-".into(),
            };
            let opt = |x: Option<f64>| x.map_or("-".into(), |x| format!("{x:.3}"));
            println!(
                "| {} | {} | {} | {} | {} ({}) | {} | {:.3} | {:.3} | ({:.1} s)",
                m.route.takeoff.format("%m-%d"),
                opt(r.frozen_planned_h),
                opt(r.frozen_flown_h),
                r.frozen_breaks,
                opt(r.evolving_h),
                r.evolving_status,
                s,
                r.frozen_risk,
                r.evolving_risk,
                t0.elapsed().as_secs_f64()
            );
        }
        println!(
            "\nmedian time saved {:.3} h and risk saved {:.3} over the {} days the frozen plan is feasible on the evolving weather; the frozen plan breaks a rule (a closed window) on {broke} of {n} days\n",
            median(saved.clone()),
            median(risk_saved),
            saved.len()
        );
        if with_levels {
            println!(
                "| take-off | {} | best single | level-choosing (from the mission's level) | changes | saved vs the mission's level |",
                LEVELS.map(|z| format!("{z} m")).join(" | ")
            );
            println!("|---|{}---|---|---|---|", "---|".repeat(LEVELS.len()));
            for d in 0..days {
                let mut m = base.clone();
                m.route.takeoff = base.route.takeoff + Duration::days(d);
                m.planning.weather = WeatherMode::Evolving;
                match levels(&m) {
                    Ok((per, all, changes)) => {
                        let best = per.iter().flatten().copied().fold(f64::INFINITY, f64::min);
                        let cells: Vec<String> = per
                            .iter()
                            .map(|t| t.map_or("-".into(), |t| format!("{t:.3}")))
                            .collect();
                        let own = LEVELS
                            .iter()
                            .position(|&z| z == m.route.altitude_m)
                            .and_then(|i| per[i]);
                        let vs_own = match (own, all) {
                            (Some(a), Some(b)) => format!("{:.3}", a - b),
                            _ => "-".into(),
                        };
                        println!(
                            "| {} | {} | {best:.3} | {} | {changes} | {vs_own} |",
                            m.route.takeoff.format("%m-%d"),
                            cells.join(" | "),
                            all.map_or("-".into(), |t| format!("{t:.3}"))
                        );
                    }
                    Err(e) => println!("| {} | error: {e} |", m.route.takeoff.format("%m-%d")),
                }
            }
            println!();
        }
    }
    Ok(())
}
