//! `wxplan plan MISSION`: one plan, as a table or as JSON.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use crate::export;
use crate::planner::{Algorithm, Outcome, Status, run};
use crate::report::{PlanReport, Setup};
use crate::route::{self, Route};
use crate::smooth;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// The planning algorithm.
    #[arg(long, value_enum, default_value_t = Algorithm::Iiwd)]
    pub algo: Algorithm,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Iterations, overriding the mission's: IIWD's I_max, ACO's
    /// iterations, GA's generations, Q-learning's batches of episodes.
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Readies a loaded mission for one planner run: `--iterations` (the
/// algorithm's own count: IIWD's and the optimum's `i_max`, ACO's
/// iterations, GA's generations, Q-learning's batches) and the memory
/// estimate of [`crate::planner::limits::check_plan`], refused above the
/// budget. `plan`, `export` and `upload` share it.
pub(crate) fn prepare(setup: &mut Setup, algo: Algorithm, iterations: Option<usize>) -> anyhow::Result<()> {
    if let Some(n) = iterations {
        if n == 0 {
            anyhow::bail!("--iterations: expected at least 1");
        }
        let m = &mut setup.mission;
        match algo {
            Algorithm::Iiwd | Algorithm::IiwdPaper | Algorithm::Optimal => m.iiwd.i_max = n,
            Algorithm::Aco => m.aco.iterations = n,
            Algorithm::Ga => m.ga.generations = n,
            Algorithm::Qlearn | Algorithm::QlearnTime => m.qlearn.episodes = n.saturating_mul(m.qlearn.batch),
        }
    }
    crate::planner::limits::check_plan(algo, &setup.mission, &setup.grid)
        .map_err(|e| anyhow::Error::new(e).context(setup.mission.origin()))?;
    Ok(())
}

/// Runs the command; `Ok(false)` when no feasible path was found (the
/// report is still printed, and the caller exits non-zero).
pub fn run_plan(args: &PlanArgs) -> anyhow::Result<bool> {
    let mut setup = Setup::load(&args.mission)?;
    prepare(&mut setup, args.algo, args.iterations)?;
    if crate::evolve::active(&setup.mission) {
        return crate::evolve::cli::run_plan(args, setup);
    }
    let mut planner = args.algo.planner(&setup.mission);
    let t0 = Instant::now();
    let outcome = run(planner.as_mut(), &setup.grid, args.seed);
    let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
    let optimum = if args.algo == Algorithm::Optimal {
        outcome.clone()
    } else {
        run(Algorithm::Optimal.planner(&setup.mission).as_mut(), &setup.grid, 0)
    };
    let optimum_h = match (&optimum.best, optimum.proven_optimal) {
        (Some(f), true) => Some(f.eval.metrics.flight_time_h),
        _ => None,
    };
    let path = outcome.best.as_ref().map(|f| f.path.as_slice()).unwrap_or(&[]);
    let smoothed = smooth::smooth(&setup.grid, path, setup.mission.smoothing.samples_per_segment);
    let report = PlanReport::new(&setup, args.seed, &outcome, &smoothed, elapsed_ms, optimum_h);
    let flown = (!path.is_empty()).then(|| {
        let r = route::build(&setup.grid, path);
        let w = export::from_setup_with_route(&setup, path, r.clone(), outcome.algorithm, args.seed, false)
            .map(|p| p.waypoints)
            .map_err(|e| e.to_string());
        (r, w)
    });
    if args.json {
        let with = WithRoute {
            report: &report,
            route: flown.as_ref().map(|(r, _)| RouteJson::new(r)),
            waypoints: flown.as_ref().map(|(_, w)| match w {
                Ok(w) => serde_json::to_value(w).unwrap_or_default(),
                Err(e) => serde_json::json!({ "error": e }),
            }),
        };
        super::print_out(&format!("{}\n", serde_json::to_string_pretty(&with)?))?;
    } else {
        let mut out = String::new();
        print_table(&mut out, &setup, &report, &outcome, &optimum);
        if let Some((r, w)) = &flown {
            print_route(&mut out, &setup, r, w);
        }
        super::print_out(&out)?;
    }
    if !report.feasible {
        let why = match outcome.status {
            Status::NoFeasiblePath if args.algo == Algorithm::Optimal => {
                "no feasible path: none satisfies C1-C5 (proven by the exact search)".to_string()
            }
            Status::NoFeasiblePath => format!(
                "{} found no feasible path in {} iterations{}",
                outcome.algorithm,
                outcome.iterations,
                match optimum.status {
                    Status::NoFeasiblePath => "; none exists (proven by the exact search)",
                    _ => "",
                }
            ),
            _ => format!(
                "{} ended with {:?} and no feasible path",
                outcome.algorithm, outcome.status
            ),
        };
        eprintln!("wxplan: {}: {why}", args.mission.display());
    }
    Ok(report.feasible)
}

/// `plan --json`: the report's keys, then `route` and `waypoints`.
#[derive(serde::Serialize)]
struct WithRoute<'a> {
    #[serde(flatten)]
    report: &'a PlanReport,
    /// The flown curve, its checks and its metrics (null without a path).
    route: Option<RouteJson<'a>>,
    /// The waypoints, or {"error": why} (null without a path).
    waypoints: Option<serde_json::Value>,
}

/// The route with its points thinned to at most 1 km apart.
#[derive(serde::Serialize)]
struct RouteJson<'a> {
    clear: bool,
    within_turn_limit: bool,
    within_range: bool,
    max_turn_deg: f64,
    repaired_corners: usize,
    fallback: &'a Option<String>,
    metrics: &'a crate::grid::Metrics,
    grid_path: &'a crate::grid::Metrics,
    points: Vec<&'a crate::report::LatLon>,
}

impl<'a> RouteJson<'a> {
    fn new(r: &'a Route) -> RouteJson<'a> {
        let n = r.points.len();
        RouteJson {
            clear: r.clear,
            within_turn_limit: r.within_turn_limit,
            within_range: r.within_range,
            max_turn_deg: r.max_turn_deg,
            repaired_corners: r.repaired_corners,
            fallback: &r.fallback,
            metrics: &r.metrics,
            grid_path: &r.grid_path,
            points: r
                .points
                .iter()
                .enumerate()
                .filter(|(i, _)| i % 2 == 0 || i + 1 == n)
                .map(|(_, p)| p)
                .collect(),
        }
    }
}

fn print_route(out: &mut String, setup: &Setup, r: &Route, w: &Result<crate::route::waypoints::Waypoints, String>) {
    let m = &r.metrics;
    say!(
        out,
        "route             {:.2} km, {:.3} h, risk degree {:.3} (grid path {:.2} km, {:.3} h, {:.3})",
        m.distance_km,
        m.flight_time_h,
        m.risk_degree,
        r.grid_path.distance_km,
        r.grid_path.flight_time_h,
        r.grid_path.risk_degree
    );
    let g = &setup.grid.params;
    say!(
        out,
        "route checks      {}, turns {} (at most {:.1} deg over {} km), range {}, {} corners repaired",
        if r.clear {
            "clear of blocked cells"
        } else {
            "CROSSES BLOCKED CELLS"
        },
        yes(r.within_turn_limit),
        r.max_turn_deg,
        g.p_min_km,
        yes(r.within_range),
        r.repaired_corners
    );
    if let Some(why) = &r.fallback {
        say!(out, "route fallback    {why}");
    }
    match w {
        Ok(w) => say!(
            out,
            "waypoints         {} (max {}), legs {:.2} km, {:.3} h",
            w.items.len(),
            w.max_waypoints,
            w.metrics.distance_km,
            w.metrics.flight_time_h
        ),
        Err(e) => say!(out, "waypoints         none: {e}"),
    }
}

fn yes(b: bool) -> &'static str {
    if b { "ok" } else { "VIOLATED" }
}

fn print_table(out: &mut String, setup: &Setup, r: &PlanReport, outcome: &Outcome, optimum: &Outcome) {
    let m = &setup.mission;
    let g = &setup.grid;
    say!(
        out,
        "{}: {} -> {} at {} m, valid {}, {} x {} cells",
        m.name,
        place(&m.route.start.name, "start"),
        place(&m.route.dest.name, "destination"),
        g.params.altitude_m,
        g.params.valid_time.format("%Y-%m-%d %H:%MZ"),
        g.rows,
        g.cols
    );
    say!(
        out,
        "algorithm         {} ({}), seed {}",
        r.algorithm,
        r.variant,
        r.seed
    );
    if r.path.is_empty() {
        say!(out, "result            no feasible path ({:?})", r.status);
    } else {
        say!(out, "distance          {:.2} km", r.metrics.distance_km);
        say!(out, "flight time       {:.3} h", r.metrics.flight_time_h);
        say!(out, "average speed     {:.2} km/h", r.metrics.avg_speed_kmh);
        say!(out, "risk degree       {:.3}", r.metrics.risk_degree);
        let c = &r.constraints;
        say!(
            out,
            "constraints       C1 min step {}, C2 max turn {}, C3 max range {}, C4 icing {}, C5 convection {}",
            yes(c.min_step),
            yes(c.max_turn),
            yes(c.max_range),
            yes(c.icing),
            yes(c.convection)
        );
        say!(out, "path              {} cells", r.path.len());
        say!(
            out,
            "smoothed curve    {}",
            if r.smoothed_clear {
                "clear of C4/C5 cells"
            } else {
                "crosses blocked cells"
            }
        );
    }
    if outcome.algorithm == "iiwd" {
        let f = &outcome.last_fates;
        say!(
            out,
            "drops arrived     {} of {} in the last iteration (dead end {}, revisit {}, step max {}, range {})",
            f.arrived,
            f.launched(),
            f.dead_end,
            f.revisit,
            f.step_max,
            f.range
        );
    }
    say!(out, "iterations        {}", r.iterations);
    say!(out, "elapsed           {:.1} ms", r.elapsed_ms);
    let optimum_h = optimum.best.as_ref().map(|f| f.eval.metrics.flight_time_h);
    match (r.gap_to_optimum, optimum.status) {
        (Some(_), _) if outcome.algorithm == "optimal" => say!(out, "gap to optimum    0 (this is the proven optimum)"),
        (Some(gap), _) => say!(
            out,
            "gap to optimum    {:+.2} % (optimum {:.3} h)",
            gap * 100.0,
            optimum_h.unwrap_or(f64::NAN)
        ),
        (None, Status::EffortLimit { lower_bound_h }) => say!(
            out,
            "gap to optimum    unknown: the exact search stopped at its effort limit (lower bound {lower_bound_h:.3} h)"
        ),
        (None, Status::NoFeasiblePath) => say!(out, "gap to optimum    none: no feasible path exists"),
        (None, _) => say!(out, "gap to optimum    unknown"),
    }
}

fn place<'a>(name: &'a str, fallback: &'a str) -> &'a str {
    if name.is_empty() { fallback } else { name }
}
