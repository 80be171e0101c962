//! How IIWD's settings change its result, against the exact optimum.
//!
//! `cargo run --release --example iiwd_study [MISSION ...]` prints, for each
//! mission and each variant, the median gap to the optimum over 5 seeds, the
//! share of the last iteration's drops that arrived, the distinct paths
//! among them, the iteration that found the best path, and the wall time.
//! The variants: the default (paper update, epsilon 100, beta 8, progress
//! measured along the least length to go), the shah2009 update, other
//! epsilons (0.01 shows the lock-in), soil off (the goal-directed sampling
//! alone), formula (15) literally (h instead of 1/h), the great-circle goal,
//! beta 4 and 16.

use std::cell::Cell;
use std::path::PathBuf;
use std::time::Instant;

use wxplan::mission::{GlobalUpdate, GoalMeasure, IiwdParams, Selection};
use wxplan::planner::iiwd::Iiwd;
use wxplan::planner::{Algorithm, Planner, Progress, RunCtl, run};
use wxplan::report::Setup;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let missions = if args.is_empty() {
        vec![
            PathBuf::from("missions/kmg-dlc.toml"),
            PathBuf::from("missions/jgn-foc.toml"),
        ]
    } else {
        args
    };
    let seeds: Vec<u64> = (1..=5).collect();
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
            "| variant | median gap % | gaps % (seeds 1-5) | arrived % | distinct paths | best found at | ms/run |"
        );
        println!("|---|---|---|---|---|---|---|");
        let base = s.mission.iiwd.clone();
        let variants: Vec<(&str, IiwdParams)> = vec![
            ("default (paper, eps 100, beta 8, path goal)", base.clone()),
            (
                "shah2009 update",
                IiwdParams {
                    global_update: GlobalUpdate::Shah2009,
                    ..base.clone()
                },
            ),
            (
                "eps 0.01 (lock-in)",
                IiwdParams {
                    epsilon: 0.01,
                    ..base.clone()
                },
            ),
            (
                "shah2009, eps 0.01",
                IiwdParams {
                    epsilon: 0.01,
                    global_update: GlobalUpdate::Shah2009,
                    ..base.clone()
                },
            ),
            (
                "eps 1",
                IiwdParams {
                    epsilon: 1.0,
                    ..base.clone()
                },
            ),
            (
                "shah2009, eps 1",
                IiwdParams {
                    epsilon: 1.0,
                    global_update: GlobalUpdate::Shah2009,
                    ..base.clone()
                },
            ),
            (
                "eps 10",
                IiwdParams {
                    epsilon: 10.0,
                    ..base.clone()
                },
            ),
            (
                "eps 1000",
                IiwdParams {
                    epsilon: 1000.0,
                    ..base.clone()
                },
            ),
            (
                "soil off (goal sampling alone)",
                IiwdParams {
                    use_soil: false,
                    ..base.clone()
                },
            ),
            (
                "literal (15): f * h",
                IiwdParams {
                    selection: Selection::Literal,
                    ..base.clone()
                },
            ),
            (
                "great-circle goal",
                IiwdParams {
                    goal: GoalMeasure::GreatCircle,
                    ..base.clone()
                },
            ),
            (
                "great-circle goal, eps 1",
                IiwdParams {
                    goal: GoalMeasure::GreatCircle,
                    epsilon: 1.0,
                    ..base.clone()
                },
            ),
            (
                "beta 4",
                IiwdParams {
                    goal_beta: 4.0,
                    ..base.clone()
                },
            ),
            (
                "beta 16",
                IiwdParams {
                    goal_beta: 16.0,
                    ..base.clone()
                },
            ),
        ];
        for (name, params) in variants {
            let mut gaps = Vec::new();
            let mut arrived = Vec::new();
            let mut distinct = Vec::new();
            let mut found_at = Vec::new();
            let mut ms = Vec::new();
            for &seed in &seeds {
                let last_distinct = Cell::new(0usize);
                let mut planner = Iiwd::new(params.clone());
                let t0 = Instant::now();
                let out = {
                    let mut ctl = RunCtl {
                        cancel: None,
                        on_progress: Some(Box::new(|p: &Progress<'_>| last_distinct.set(p.distinct))),
                    };
                    planner.plan(&s.grid, seed, &mut ctl)
                };
                ms.push(t0.elapsed().as_secs_f64() * 1e3);
                let f = out.last_fates;
                arrived.push(100.0 * f.arrived as f64 / f.launched().max(1) as f64);
                distinct.push(last_distinct.get() as f64);
                match out.best {
                    Some(b) => {
                        gaps.push(100.0 * (b.eval.metrics.flight_time_h / t_opt - 1.0));
                        found_at.push(b.iteration as f64);
                    }
                    None => gaps.push(f64::INFINITY),
                }
            }
            let list: Vec<String> = gaps.iter().map(|g| format!("{g:.2}")).collect();
            println!(
                "| {name} | {:.2} | {} | {:.0} | {:.0} | {:.0} | {:.0} |",
                median(gaps.clone()),
                list.join(", "),
                median(arrived),
                median(distinct),
                median(found_at),
                median(ms)
            );
        }
    }
    Ok(())
}
