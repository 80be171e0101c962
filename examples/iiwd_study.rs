//! How IIWD's settings change its result, against the exact optimum.
//!
//! `cargo run --release --example iiwd_study -- [--seeds N] [MISSION ...]`
//! prints, for each mission and each variant, the median gap to the optimum
//! over seeds 1..=N (default 10), every seed's gap, how many runs found a
//! path, the share of the last iteration's drops that arrived, the distinct
//! paths among them, the iteration that found the best path, and the wall
//! time (runs go two at a time on a rayon pool, so it is indicative).
//!
//! The variants: the `wxplan` preset (the default) and its knobs (the
//! shah2009 update, other epsilons, soil off, formula (15) literally, the
//! great-circle goal, beta 4 and 16); the three ingredients that use the
//! exact backward search or the soil (goal term, filter, soil) switched off
//! and on one at a time and each alone; the `paper` preset (the algorithm as
//! printed) and the paper preset with one of wxplan's ingredients added.

use std::cell::Cell;
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;
use wxplan::mission::{GlobalUpdate, GoalMeasure, IiwdParams, Preset, Prune, Selection};
use wxplan::planner::iiwd::Iiwd;
use wxplan::planner::{Algorithm, Planner, Progress, RunCtl, run};
use wxplan::report::Setup;

/// A share in percent: two decimals below 1 %, so a few arrivals in
/// thousands of drops do not read as none.
fn pct(x: f64) -> String {
    if x > 0.0 && x < 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.0}")
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

/// The rows of the table: a name and the parameters, over the mission's own.
fn variants(base: &IiwdParams) -> Vec<(&'static str, IiwdParams)> {
    let b = || base.clone();
    let paper = base.literal();
    let with = |f: &dyn Fn(&mut IiwdParams)| {
        let mut p = b();
        f(&mut p);
        p
    };
    let paper_with = |f: &dyn Fn(&mut IiwdParams)| {
        let mut p = paper.clone();
        f(&mut p);
        p
    };
    vec![
        (
            "wxplan preset (default: goal path beta 8, exact filter, soil, eps 100, 1/h)",
            b(),
        ),
        ("shah2009 update", with(&|p| p.global_update = GlobalUpdate::Shah2009)),
        ("eps 0.01 (lock-in)", with(&|p| p.epsilon = 0.01)),
        (
            "shah2009, eps 0.01",
            with(&|p| {
                p.epsilon = 0.01;
                p.global_update = GlobalUpdate::Shah2009;
            }),
        ),
        ("eps 1", with(&|p| p.epsilon = 1.0)),
        (
            "shah2009, eps 1",
            with(&|p| {
                p.epsilon = 1.0;
                p.global_update = GlobalUpdate::Shah2009;
            }),
        ),
        ("eps 10", with(&|p| p.epsilon = 10.0)),
        ("eps 1000", with(&|p| p.epsilon = 1000.0)),
        ("literal (15): f * h", with(&|p| p.selection = Selection::Literal)),
        ("great-circle goal", with(&|p| p.goal = GoalMeasure::GreatCircle)),
        (
            "great-circle goal, eps 1",
            with(&|p| {
                p.goal = GoalMeasure::GreatCircle;
                p.epsilon = 1.0;
            }),
        ),
        ("beta 4", with(&|p| p.goal_beta = 4.0)),
        ("beta 16", with(&|p| p.goal_beta = 16.0)),
        // One ingredient off.
        (
            "no goal term (exact filter, soil)",
            with(&|p| p.goal = GoalMeasure::None),
        ),
        (
            "no goal term, great-circle filter (soil)",
            with(&|p| {
                p.goal = GoalMeasure::None;
                p.prune = Prune::GreatCircle;
            }),
        ),
        ("no filter (goal path, soil)", with(&|p| p.prune = Prune::None)),
        ("soil off (goal path, exact filter)", with(&|p| p.use_soil = false)),
        // One ingredient alone (the rest of wxplan: eps 100, 1/h).
        (
            "goal term alone (no filter, soil off)",
            with(&|p| {
                p.prune = Prune::None;
                p.use_soil = false;
            }),
        ),
        (
            "exact filter alone (no goal term, soil off)",
            with(&|p| {
                p.goal = GoalMeasure::None;
                p.use_soil = false;
            }),
        ),
        (
            "soil alone (no goal term, no filter)",
            with(&|p| {
                p.goal = GoalMeasure::None;
                p.prune = Prune::None;
            }),
        ),
        (
            "none of the three (1/h sampling only)",
            with(&|p| {
                p.goal = GoalMeasure::None;
                p.prune = Prune::None;
                p.use_soil = false;
            }),
        ),
        // The printed algorithm, and with one of wxplan's ingredients.
        (
            "paper preset (no goal term, no filter, soil, eps 0.01, h)",
            paper.clone(),
        ),
        ("paper preset + exact filter", paper_with(&|p| p.prune = Prune::Exact)),
        (
            "paper preset + goal term (path, beta 8)",
            paper_with(&|p| p.goal = GoalMeasure::Path),
        ),
        ("paper preset + eps 100", paper_with(&|p| p.epsilon = 100.0)),
        ("paper preset + 1/h", paper_with(&|p| p.selection = Selection::Inverse)),
    ]
}

/// One run's numbers.
struct RunResult {
    gap_pct: f64,
    arrived_pct: f64,
    /// Share of all the run's drops (every iteration) that arrived.
    arrived_all_pct: f64,
    distinct: usize,
    found_at: Option<usize>,
    ms: f64,
}

fn run_one(s: &Setup, params: &IiwdParams, seed: u64, t_opt: f64) -> RunResult {
    let last_distinct = Cell::new(0usize);
    let arrived_all = Cell::new(0usize);
    let launched_all = Cell::new(0usize);
    let mut planner = Iiwd::new(params.clone());
    let t0 = Instant::now();
    let out = {
        let mut ctl = RunCtl {
            cancel: None,
            deadline: Default::default(),
            on_progress: Some(Box::new(|p: &Progress<'_>| {
                last_distinct.set(p.distinct);
                arrived_all.set(arrived_all.get() + p.fates.arrived);
                launched_all.set(launched_all.get() + p.fates.launched());
            })),
        };
        planner.plan(&s.grid, seed, &mut ctl)
    };
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let f = out.last_fates;
    RunResult {
        gap_pct: out
            .best
            .as_ref()
            .map_or(f64::INFINITY, |b| 100.0 * (b.eval.metrics.flight_time_h / t_opt - 1.0)),
        arrived_pct: 100.0 * f.arrived as f64 / f.launched().max(1) as f64,
        arrived_all_pct: 100.0 * arrived_all.get() as f64 / launched_all.get().max(1) as f64,
        distinct: last_distinct.get(),
        found_at: out.best.as_ref().map(|b| b.iteration),
        ms,
    }
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let mut missions = Vec::new();
    let mut n_seeds = 10u64;
    while let Some(a) = args.next() {
        if a == "--seeds" {
            let v = args.next().unwrap_or_default();
            n_seeds = v
                .parse()
                .map_err(|_| anyhow::anyhow!("--seeds: expected a number of seeds, got `{v}`"))?;
        } else {
            missions.push(PathBuf::from(a));
        }
    }
    if missions.is_empty() {
        missions = vec![
            PathBuf::from("missions/kmg-dlc.toml"),
            PathBuf::from("missions/jgn-foc.toml"),
        ];
    }
    let seeds: Vec<u64> = (1..=n_seeds).collect();
    for path in missions {
        let s = Setup::load(&path)?;
        let opt = run(Algorithm::Optimal.planner(&s.mission).as_mut(), &s.grid, 0);
        let Some(best) = opt.best.as_ref() else {
            println!("{}: no feasible path", path.display());
            continue;
        };
        let t_opt = best.eval.metrics.flight_time_h;
        println!(
            "\n## {} (optimum {:.4} h, {:.1} km, risk {:.3}, proven {})\n",
            path.display(),
            t_opt,
            best.eval.metrics.distance_km,
            best.eval.metrics.risk_degree,
            opt.proven_optimal
        );
        println!(
            "| variant | median gap % | gaps % (seeds 1-{n_seeds}) | runs with a path | arrived % (last iteration) | arrived % (whole run) | distinct paths | best found at | ms/run |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        let base = s.mission.iiwd.clone();
        if base.preset != Preset::Wxplan || base.departs_from_preset() {
            anyhow::bail!("{}: the study starts from the wxplan preset as it is", path.display());
        }
        for (name, params) in variants(&base) {
            let results: Vec<RunResult> = seeds
                .par_iter()
                .map(|&seed| run_one(&s, &params, seed, t_opt))
                .collect();
            let gaps: Vec<f64> = results.iter().map(|r| r.gap_pct).collect();
            let list: Vec<String> = gaps
                .iter()
                .map(|g| {
                    if g.is_finite() {
                        format!("{g:.2}")
                    } else {
                        "none".into()
                    }
                })
                .collect();
            let found: Vec<f64> = results.iter().filter_map(|r| r.found_at.map(|i| i as f64)).collect();
            let median_gap = median(gaps.clone());
            println!(
                "| {name} | {} | {} | {} of {} | {:.0} | {} | {:.0} | {} | {:.0} |",
                if median_gap.is_finite() {
                    format!("{median_gap:.2}")
                } else {
                    "none".into()
                },
                list.join(", "),
                found.len(),
                results.len(),
                median(results.iter().map(|r| r.arrived_pct).collect()),
                pct(median(results.iter().map(|r| r.arrived_all_pct).collect())),
                median(results.iter().map(|r| r.distinct as f64).collect()),
                if found.is_empty() {
                    "-".into()
                } else {
                    format!("{:.0}", median(found))
                },
                median(results.iter().map(|r| r.ms).collect())
            );
        }
    }
    Ok(())
}
