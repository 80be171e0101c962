//! `wxplan plan MISSION`: one plan, as a table or as JSON.
//!
//! With it, the command-line contracts of 4D planning: `grid --valid TIME
//! [--altitude M]` (the grid of one product at one level) and `plan` in
//! evolving or level mode (every path point with its arrival time `t_h` and
//! level `level_m`, and the products the flight used).
//!
//! `plan --algo optimal` searches the time-dependent graph exactly. IIWD,
//! ACO and GA run on the time-dependent graph too ([`crate::evolve::iiwd`],
//! [`crate::evolve::aco`], [`crate::evolve::ga`]). Q-learning plans on the product in
//! force at
//! take-off at the start level, as today (the frozen plan), and its path is
//! then flown on the time-dependent graph: the report's numbers are what
//! the aircraft would take on the evolving weather, and `planned_on` says
//! so.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{anyhow, bail};
use chrono::{DateTime, Utc};
use clap::Args;
use serde_json::{Value, json};

use crate::evolve::build::{self, Grids};
use crate::evolve::graph::TimeGraph;
use crate::evolve::optimal4d::Result4;
use crate::evolve::path::{Plan4, evaluate};
use crate::export;
use crate::mission::Mission;
use crate::mission::planning::WeatherMode;
use crate::planner::{Algorithm, Found, Outcome, RunCtl, Status, run};
use crate::report::{PlanReport, Setup};
use crate::route::{self, Route};
use crate::smooth;
use crate::world::{self, MissionWorld};

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// The planning algorithm.
    #[arg(long, value_parser = super::algo::parser(), default_value = "iiwd")]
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
        return run_plan4(args, setup);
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

// 4D and 3D: evolving weather or flight levels.

/// The setup of `grid --valid TIME --altitude M`: the mission's grid at the
/// product valid at TIME (the one in force at take-off without it) and at
/// M metres (the mission's altitude without it).
pub fn grid_setup(path: &Path, valid: Option<&str>, altitude_m: Option<f64>) -> anyhow::Result<Setup> {
    let mut mission = Mission::load(path)?;
    let origin = mission.origin();
    if let Some(a) = altitude_m {
        if !(a.is_finite() && (0.0..=20000.0).contains(&a)) {
            bail!("--altitude: expected an altitude in 0..20000 m, got {a}");
        }
        mission.route.altitude_m = a;
    }
    let source = world::open_weather(&mission)?;
    let product = match valid {
        None => source.product_at(mission.route.takeoff),
        Some(text) => {
            let t = DateTime::parse_from_rfc3339(text)
                .map(|t| t.with_timezone(&Utc))
                .map_err(|e| anyhow!("--valid: expected a time such as 2020-05-26T03:00:00Z, got {text:?} ({e})"))?;
            let times = source.valid_times();
            times.iter().position(|v| *v == t).ok_or_else(|| {
                let list: Vec<String> = times.iter().map(|v| v.format("%Y-%m-%dT%H:%MZ").to_string()).collect();
                anyhow!(
                    "{origin}: --valid {}: no product is valid then; the weather's valid times are {}",
                    t.format("%Y-%m-%dT%H:%MZ"),
                    list.join(", ")
                )
            })?
        }
    };
    let grid = world::build_grid(&mission, source.as_ref(), product, mission.route.altitude_m, true)
        .map_err(|e| anyhow!("{origin}: {e}"))?;
    Ok(Setup {
        mission,
        source,
        product,
        grid,
    })
}

/// One product a flight used: its index in the weather source, its valid
/// time and its time after take-off.
fn product_json(g: &TimeGraph, k: usize) -> Value {
    json!({
        "index": g.spec.products[k],
        "valid_time": g.spec.valid_times[k].format("%Y-%m-%dT%H:%M:%SZ").to_string(),
        "t_h": g.time_h(k),
    })
}

/// The products from the one in force at departure to the first at or after
/// the arrival (the one product of frozen weather).
fn products_used(g: &TimeGraph, plan: Option<&Plan4>) -> Vec<Value> {
    let depart = g.spec.depart_h;
    let lo = g.product_at(depart);
    let hi = match plan {
        Some(p) if !g.spec.hold_last => {
            let a = p.eval.arrival_h;
            (0..g.n_products())
                .find(|&k| g.time_h(k) >= a)
                .unwrap_or(g.n_products() - 1)
        }
        _ => lo,
    };
    (lo..=hi.max(lo)).map(|k| product_json(g, k)).collect()
}

/// A heuristic's outcome with its path flown on the time-dependent graph.
fn flown(outcome: &Outcome, g: &TimeGraph, level: usize) -> (Outcome, Option<Plan4>) {
    let mut out = outcome.clone();
    let Some(f) = &outcome.best else {
        return (out, None);
    };
    let path: Vec<(usize, usize)> = f.path.iter().map(|&c| (c, level)).collect();
    let (points, eval) = evaluate(g, &path);
    out.best = Some(Found {
        timing: Some(points.clone()),
        path: f.path.clone(),
        eval: eval.as_evaluation(),
        iteration: f.iteration,
    });
    out.variant = format!("{}; frozen plan flown on the time-dependent graph", out.variant);
    (out, Some(Plan4 { path, points, eval }))
}

/// The full graph of a mission (every product from take-off).
fn full_graph(grids: &Grids, base: &crate::grid::PlanningGrid) -> anyhow::Result<TimeGraph> {
    let m = grids.mission();
    let all = build::products(m, &grids.valid_times()).map_err(|e| anyhow!(e))?;
    build::graph(grids, base, &all, 0.0).map_err(|e| anyhow!(e))
}

/// `plan` on the time-dependent graph; `Ok(false)` when no feasible path was
/// found. Called by `cli::plan` when the mission plans on evolving weather
/// or over flight levels.
pub fn run_plan4(args: &PlanArgs, setup: Setup) -> anyhow::Result<bool> {
    let m = setup.mission.clone();
    let grids = Grids::new(Arc::new(MissionWorld::new(m.clone(), setup.source.clone())));
    let base = &setup.grid;
    // The memory of the whole run, over every product it may use, refused
    // above the budget before any grid of another product is built.
    let n_products = build::products(&m, &grids.valid_times()).map_err(|e| anyhow!(e))?.len();
    crate::planner::limits::check_plan4(args.algo, &m, base, n_products)
        .map_err(|e| anyhow::Error::new(e).context(m.origin()))?;
    let t0 = Instant::now();
    let mut ctl = RunCtl::default();
    // The exact optimum: the answer for `optimal`, the yardstick otherwise.
    let (opt, opt_graph): (Result4, TimeGraph) = build::optimum(&grids, base, 0.0, &mut ctl).map_err(|e| anyhow!(e))?;
    let opt_ms = t0.elapsed().as_secs_f64() * 1e3;
    let (outcome, plan, graph, planned_on, elapsed_ms) = match args.algo {
        Algorithm::Optimal => (
            opt.outcome(),
            opt.best.clone(),
            opt_graph,
            "time-dependent graph",
            opt_ms,
        ),
        Algorithm::Iiwd | Algorithm::IiwdPaper => {
            let g = full_graph(&grids, base)?;
            let t1 = Instant::now();
            let params = if args.algo == Algorithm::IiwdPaper {
                m.iiwd.literal()
            } else {
                m.iiwd.clone()
            };
            let r = crate::evolve::iiwd::Iiwd4::new(params).plan(&g, args.seed, &mut ctl);
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            (r.outcome, r.best, g, "time-dependent graph", ms)
        }
        Algorithm::Aco => {
            let g = full_graph(&grids, base)?;
            let t1 = Instant::now();
            let r = crate::evolve::aco::Aco4::new(m.aco.clone()).plan(&g, args.seed, &mut ctl);
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            (r.outcome, r.best, g, "time-dependent graph", ms)
        }
        Algorithm::Ga => {
            let g = full_graph(&grids, base)?;
            let t1 = Instant::now();
            let r = crate::evolve::ga::Ga4::new(m.ga.clone()).plan(&g, args.seed, &mut ctl);
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            (r.outcome, r.best, g, "time-dependent graph", ms)
        }
        other => {
            let t1 = Instant::now();
            let static_out = run(other.planner(&m).as_mut(), base, args.seed);
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            // Flown on the optimum's graph when it lands within its horizon,
            // else on every product.
            let start_level = opt_graph.spec.start_level;
            let (o, p) = flown(&static_out, &opt_graph, start_level);
            if p.as_ref().is_some_and(|p| p.eval.connected) || opt_graph.spec.hold_last {
                (
                    o,
                    p,
                    opt_graph,
                    "frozen product at take-off, flown on the time-dependent graph",
                    ms,
                )
            } else {
                let g = full_graph(&grids, base)?;
                let (o, p) = flown(&static_out, &g, start_level);
                (
                    o,
                    p,
                    g,
                    "frozen product at take-off, flown on the time-dependent graph",
                    ms,
                )
            }
        }
    };
    let optimum_h = match (&opt.best, opt.proven_optimal) {
        (Some(p), true) => Some(p.eval.metrics.flight_time_h),
        _ => None,
    };
    let path = outcome.best.as_ref().map(|f| f.path.as_slice()).unwrap_or(&[]);
    let smoothed = crate::smooth::smooth(base, path, m.smoothing.samples_per_segment);
    let report = PlanReport::new(&setup, args.seed, &outcome, &smoothed, elapsed_ms, optimum_h);
    let mut v = serde_json::to_value(&report)?;
    if let (Some(p), Some(points)) = (&plan, v.get_mut("path").and_then(Value::as_array_mut)) {
        for (pt, p4) in points.iter_mut().zip(&p.points) {
            if let Some(o) = pt.as_object_mut() {
                o.insert("t_h".into(), json!(p4.t_h));
                o.insert("level_m".into(), json!(graph.level_m(p4.level)));
            }
        }
    }
    if let Some(o) = v.as_object_mut() {
        let mode = match m.planning.weather {
            WeatherMode::Frozen => "frozen",
            WeatherMode::Evolving => "evolving",
        };
        o.insert("weather".into(), json!(mode));
        o.insert("planned_on".into(), json!(planned_on));
        o.insert("levels_m".into(), json!(graph.spec.levels_m));
        o.insert("products".into(), Value::Array(products_used(&graph, plan.as_ref())));
        if let Some(p) = &plan {
            o.insert("arrival_h".into(), json!(p.eval.arrival_h));
            o.insert("window_breaks".into(), json!(p.eval.window_breaks));
            o.insert("level_changes".into(), json!(p.eval.level_changes));
        }
    }
    if args.json {
        crate::cli::print_out(&format!("{}\n", serde_json::to_string_pretty(&v)?))?;
    } else {
        let mut out = String::new();
        print_table4(&mut out, &m, &report, plan.as_ref(), &graph, planned_on, optimum_h);
        crate::cli::print_out(&out)?;
    }
    if !report.feasible {
        let why = match (&plan, outcome.status) {
            (Some(p), _) if p.eval.window_breaks > 0 => format!(
                "{} planned a path that crosses {} closed feasibility window(s) on the evolving weather",
                outcome.algorithm, p.eval.window_breaks
            ),
            (Some(p), _) if !p.eval.connected => format!(
                "{}'s path cannot be flown on the evolving weather (ground speed or horizon)",
                outcome.algorithm
            ),
            (_, Status::NoFeasiblePath) if args.algo == Algorithm::Optimal => {
                "no feasible path: none satisfies C1-C5 and the feasibility windows (proven by the exact search)".into()
            }
            (_, s) => format!("{} ended with {s:?} and no feasible path", outcome.algorithm),
        };
        eprintln!("wxplan: {}: {why}", args.mission.display());
    }
    Ok(report.feasible)
}

fn print_table4(
    out: &mut String,
    m: &Mission,
    r: &PlanReport,
    plan: Option<&Plan4>,
    g: &TimeGraph,
    planned_on: &str,
    optimum_h: Option<f64>,
) {
    let mode = match m.planning.weather {
        WeatherMode::Frozen => "frozen",
        WeatherMode::Evolving => "evolving",
    };
    say!(
        out,
        "{}: {} weather over {} product(s), levels {:?} m, take-off {}",
        m.name,
        mode,
        g.n_products(),
        g.spec.levels_m,
        m.route.takeoff.format("%Y-%m-%d %H:%MZ")
    );
    say!(
        out,
        "algorithm         {} ({}), seed {}",
        r.algorithm,
        r.variant,
        r.seed
    );
    say!(out, "planned on        {planned_on}");
    match plan {
        None => say!(out, "result            no path ({:?})", r.status),
        Some(p) => {
            say!(out, "distance          {:.2} km", p.eval.metrics.distance_km);
            say!(out, "flight time       {:.3} h", p.eval.metrics.flight_time_h);
            say!(out, "risk degree       {:.3}", p.eval.metrics.risk_degree);
            say!(out, "window breaks     {}", p.eval.window_breaks);
            say!(out, "level changes     {}", p.eval.level_changes);
            say!(
                out,
                "feasible          {}",
                if p.eval.feasible() { "yes" } else { "NO" }
            );
        }
    }
    match optimum_h {
        Some(o) => say!(out, "optimum           {o:.3} h"),
        None => say!(out, "optimum           unknown"),
    }
}
