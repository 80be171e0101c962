//! `wxplan plan MISSION`: one plan through [`crate::engine`], as a table or
//! as JSON (on the time-dependent graph every path point with its arrival
//! time `t_h` and level `level_m`, and the products the flight used).

use std::path::PathBuf;

use chrono::Duration;
use clap::Args;
use serde_json::{Value, json};

use crate::engine::{self, Planned, Request, Timed};
use crate::evolve::WeatherMode;
use crate::mission::Mission;
use crate::planner::{Algorithm, Outcome, Status};
use crate::report::{PlanReport, Setup};
use crate::route::Route;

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
    /// Stop planning after S seconds of wall-clock time (0 < S <= 86400),
    /// in every dimension (2D, evolving weather, levels), with a one-line
    /// refusal and exit 1.
    #[arg(long, value_name = "S", value_parser = crate::tui::parse_timeout)]
    pub timeout: Option<std::time::Duration>,
}

/// Readies a loaded mission for one planner run ([`engine::prepare`]);
/// `plan`, `export` and `upload` share it.
pub(crate) fn prepare(setup: &mut Setup, algo: Algorithm, iterations: Option<usize>) -> anyhow::Result<()> {
    engine::prepare(setup, algo, iterations)
}

/// Runs the command; `Ok(false)` when no feasible path was found (the
/// report is still printed, and the caller exits non-zero).
pub fn run_plan(args: &PlanArgs) -> anyhow::Result<bool> {
    // The limit counts from the command's start, loading included.
    let deadline = crate::deadline::Deadline::within(args.timeout);
    let mut setup = Setup::load(&args.mission)?;
    prepare(&mut setup, args.algo, args.iterations)?;
    let req = Request {
        algo: args.algo,
        seed: args.seed,
        optimum: true,
        fence: false,
        route: true,
        deadline,
    };
    let planned = engine::plan(&setup, &req)?;
    let report = planned.report(&setup, args.seed);
    let flown = planned.flight.as_ref().map(|f| {
        (
            &f.route,
            f.export.as_ref().map(|p| &p.waypoints).map_err(|e| e.to_string()),
        )
    });
    if args.json {
        let with = WithRoute {
            report: &report,
            route: flown.as_ref().map(|(r, _)| RouteJson::new(r)),
            waypoints: flown.as_ref().map(|(_, w)| match w {
                Ok(w) => serde_json::to_value(w).unwrap_or_default(),
                Err(e) => json!({ "error": e }),
            }),
        };
        let text = match &planned.timed {
            None => serde_json::to_string_pretty(&with)?,
            Some(t) => serde_json::to_string_pretty(&timed_json(&setup.mission, &with, t)?)?,
        };
        super::print_out(&format!("{text}\n"))?;
    } else {
        let mut out = String::new();
        match &planned.timed {
            None => print_table(&mut out, &setup, &report, &planned),
            Some(t) => print_table4(&mut out, &setup.mission, &report, t, planned.optimum_h),
        }
        if let Some((r, w)) = &flown {
            print_route(&mut out, &setup, r, w);
            if let (Some(_), Ok(w)) = (&planned.timed, w) {
                print_timed_waypoints(&mut out, w);
            }
        }
        super::print_out(&out)?;
    }
    if !report.feasible {
        eprintln!("wxplan: {}: {}", args.mission.display(), why_not(args.algo, &planned));
    }
    Ok(report.feasible)
}

/// Why a run ended without a feasible path (one line).
fn why_not(algo: Algorithm, planned: &Planned) -> String {
    let outcome = &planned.outcome;
    if let Some(t) = &planned.timed {
        return match (&t.plan, outcome.status) {
            (Some(p), _) if p.eval.window_breaks > 0 => format!(
                "{} planned a path that crosses {} closed feasibility window(s) on the evolving weather",
                outcome.algorithm, p.eval.window_breaks
            ),
            (Some(p), _) if !p.eval.connected => format!(
                "{}'s path cannot be flown on the evolving weather (ground speed or horizon)",
                outcome.algorithm
            ),
            (_, Status::NoFeasiblePath) if algo == Algorithm::Optimal => {
                "no feasible path: none satisfies C1-C5 and the feasibility windows (proven by the exact search)".into()
            }
            (_, s) => format!("{} ended with {s:?} and no feasible path", outcome.algorithm),
        };
    }
    match outcome.status {
        Status::NoFeasiblePath if algo == Algorithm::Optimal => {
            "no feasible path: none satisfies C1-C5 (proven by the exact search)".to_string()
        }
        Status::NoFeasiblePath => format!(
            "{} found no feasible path in {} iterations{}",
            outcome.algorithm,
            outcome.iterations,
            match planned.optimum.as_ref().map(|o| o.status) {
                Some(Status::NoFeasiblePath) => "; none exists (proven by the exact search)",
                _ => "",
            }
        ),
        _ => format!(
            "{} ended with {:?} and no feasible path",
            outcome.algorithm, outcome.status
        ),
    }
}

fn mode_name(m: &Mission) -> &'static str {
    match m.planning.weather {
        WeatherMode::Frozen => "frozen",
        WeatherMode::Evolving => "evolving",
    }
}

/// `plan --json` on the time-dependent graph: the report, route and
/// waypoints, every path point with its arrival time (`t_h`, `eta`) and
/// level (`level_m`), and the products the flight used.
fn timed_json(m: &Mission, with: &WithRoute<'_>, t: &Timed) -> anyhow::Result<Value> {
    let mut v = serde_json::to_value(with)?;
    if let (Some(p), Some(points)) = (&t.plan, v.get_mut("path").and_then(Value::as_array_mut)) {
        for (pt, p4) in points.iter_mut().zip(&p.points) {
            if let Some(o) = pt.as_object_mut() {
                let eta = m.route.takeoff + Duration::milliseconds((p4.t_h * 3.6e6).round() as i64);
                o.insert("t_h".into(), json!(p4.t_h));
                o.insert("eta".into(), json!(eta.to_rfc3339()));
                o.insert("level_m".into(), json!(t.levels_m.get(p4.level)));
            }
        }
    }
    if let Some(o) = v.as_object_mut() {
        o.insert("weather".into(), json!(mode_name(m)));
        o.insert("planned_on".into(), json!(t.planned_on));
        o.insert("levels_m".into(), json!(t.levels_m));
        o.insert("products".into(), serde_json::to_value(&t.products)?);
        if let Some(p) = &t.plan {
            o.insert("arrival_h".into(), json!(p.eval.arrival_h));
            o.insert("window_breaks".into(), json!(p.eval.window_breaks));
            o.insert("level_changes".into(), json!(p.eval.level_changes));
        }
    }
    Ok(v)
}

fn print_table4(out: &mut String, m: &Mission, r: &PlanReport, t: &Timed, optimum_h: Option<f64>) {
    say!(
        out,
        "{}: {} weather over {} product(s), levels {:?} m, take-off {}",
        m.name,
        mode_name(m),
        t.n_products,
        t.levels_m,
        m.route.takeoff.format("%Y-%m-%d %H:%MZ")
    );
    say!(
        out,
        "algorithm         {} ({}), seed {}",
        r.algorithm,
        r.variant,
        r.seed
    );
    say!(out, "planned on        {}", t.planned_on);
    match &t.plan {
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

fn print_route(out: &mut String, setup: &Setup, r: &Route, w: &Result<&crate::route::waypoints::Waypoints, String>) {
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

/// A timed plan's waypoints: the altitudes they fly and the last one's
/// time of arrival (the plan's, on the time-dependent graph).
fn print_timed_waypoints(out: &mut String, w: &crate::route::waypoints::Waypoints) {
    let mut alts: Vec<f64> = w.items.iter().map(|i| i.amsl_m).collect();
    alts.dedup();
    if let Some(last) = w.items.last() {
        say!(
            out,
            "waypoints fly     {:?} m AMSL in turn; last ETA {} ({:.3} h, the plan's)",
            alts,
            last.eta.format("%Y-%m-%d %H:%M:%SZ"),
            last.eta_h
        );
    }
}

fn yes(b: bool) -> &'static str {
    if b { "ok" } else { "VIOLATED" }
}

fn print_table(out: &mut String, setup: &Setup, r: &PlanReport, planned: &Planned) {
    let outcome: &Outcome = &planned.outcome;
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
    let optimum_h = planned
        .optimum
        .as_ref()
        .and_then(|o| o.best.as_ref())
        .map(|f| f.eval.metrics.flight_time_h);
    let status = planned.optimum.as_ref().map_or(Status::Done, |o| o.status);
    match (r.gap_to_optimum, status) {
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
