//! The planning pipeline: one plan from a loaded mission to the waypoints an
//! autopilot flies, the same for every front end (`plan`, `export`,
//! `upload`; the console's `w` and `u` through [`flight_of`]).
//!
//! ```text
//! Setup + Request --> planner (2D on the frozen grid, or 4D/3D on the
//!                     time-dependent graph) [+ the exact optimum beside it]
//!                 --> smoothing, report
//!                 --> route on the grid the plan meets (each stretch at its
//!                     level, in the product in force at its time)
//!                 --> waypoints at the plan's levels, with its times
//! ```
//!
//! A plan on one frozen grid flies the mission's altitude and its times of
//! arrival are counted along the legs, as before. A plan made on the
//! time-dependent graph (evolving weather, flight levels) carries per point
//! its level and arrival time ([`crate::planner::Found::timing`]): its
//! route is built and checked on [`route::profile::flown_grid`] and its
//! waypoints fly its levels (both ends of a level change are waypoints)
//! with the graph's times. What cannot be carried is refused in one line.
//!
//! On the time-dependent graph `optimal` is the exact search; IIWD, ACO and
//! GA run on the graph too; Q-learning plans on the product in force at
//! take-off at the start level and its path is then flown on the graph:
//! the numbers are what the aircraft would take, and `planned_on` says so.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

use anyhow::anyhow;
use chrono::{DateTime, Duration, Utc};
use serde::Serialize;

use crate::deadline::{Deadline, TimedOut};
use crate::evolve::build::{self, Grids};
use crate::evolve::graph::TimeGraph;
use crate::evolve::optimal4d::Result4;
use crate::evolve::path::{Plan4, Point4, evaluate};
use crate::export::{self, ExportError, Flown};
use crate::grid::PlanningGrid;
use crate::mission::Mission;
use crate::planner::{Algorithm, Found, Outcome, RunCtl, Status};
use crate::report::{PlanReport, Setup};
use crate::route::profile::{self, TimedPoint};
use crate::route::{self, Route};
use crate::smooth::{self, Smoothed};
use crate::world::MissionWorld;

/// What to plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Request {
    pub algo: Algorithm,
    pub seed: u64,
    /// Run the exact optimum beside the planner (the yardstick of `plan`).
    pub optimum: bool,
    /// Add the blocked regions near the route to the export.
    pub fence: bool,
    /// Build the flown route and its waypoints ([`Planned::flight`]); a
    /// caller that reads only the plan's numbers (a sweep) leaves it off.
    pub route: bool,
    /// A wall-clock limit (`--timeout`): past it the planners stop and
    /// [`plan`] ends [`TimedOut`].
    pub deadline: Deadline,
}

/// One plan through the whole pipeline.
pub struct Planned {
    pub outcome: Outcome,
    /// The exact optimum, when asked (or when it is the plan).
    pub optimum: Option<Outcome>,
    /// The optimum's flight time when proven.
    pub optimum_h: Option<f64>,
    /// The planner's own time (ms).
    pub elapsed_ms: f64,
    pub smoothed: Smoothed,
    /// What the time-dependent graph adds (evolving weather, levels).
    pub timed: Option<Timed>,
    /// The route and its waypoints (none without a path).
    pub flight: Option<Flight>,
}

/// A plan on the time-dependent graph: its path in time and level and
/// what it was planned over.
pub struct Timed {
    /// The path with its times and evaluation on the graph.
    pub plan: Option<Plan4>,
    /// `time-dependent graph`, or how a frozen plan was flown on it.
    pub planned_on: &'static str,
    pub levels_m: Vec<f64>,
    /// The products of the graph.
    pub n_products: usize,
    /// The products the flight used.
    pub products: Vec<ProductUsed>,
}

/// One product a flight used: its index in the weather source, its valid
/// time and its time after take-off.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProductUsed {
    pub index: usize,
    pub valid_time: String,
    pub t_h: f64,
}

/// The flown route and the export made of it.
pub struct Flight {
    pub route: Route,
    /// The waypoints and everything the export formats write, or why they
    /// cannot be made (one line).
    pub export: Result<export::Plan, ExportError>,
}

impl Planned {
    /// The plan's best path when it is feasible.
    pub fn feasible(&self) -> Option<&Found> {
        self.outcome.best.as_ref().filter(|f| f.eval.feasible())
    }

    /// `plan --json`'s report.
    pub fn report(&self, setup: &Setup, seed: u64) -> PlanReport {
        PlanReport::new(
            setup,
            seed,
            &self.outcome,
            &self.smoothed,
            self.elapsed_ms,
            self.optimum_h,
        )
    }
}

/// Readies a loaded mission for one run of `algo`: `iterations` (the
/// algorithm's own count: IIWD's and the optimum's `i_max`, ACO's
/// iterations, GA's generations, Q-learning's batches) and the memory
/// estimate of [`crate::planner::limits::check_plan`], refused above the
/// budget.
pub fn prepare(setup: &mut Setup, algo: Algorithm, iterations: Option<usize>) -> anyhow::Result<()> {
    if let Some(n) = iterations {
        if n == 0 {
            anyhow::bail!("--iterations: expected at least 1");
        }
        // The field --iterations sets, and its maximum (a mission's own).
        let (field, scale) = match algo {
            Algorithm::Iiwd | Algorithm::IiwdPaper | Algorithm::Optimal => ("iiwd.i_max", 1),
            Algorithm::Aco => ("aco.iterations", 1),
            Algorithm::Ga => ("ga.generations", 1),
            Algorithm::Qlearn | Algorithm::QlearnTime => ("qlearn.episodes", setup.mission.qlearn.batch.max(1) as u64),
        };
        let max = crate::mission::limits::count_max(field).map_or(u64::MAX, |m| m / scale);
        if n as u64 > max {
            anyhow::bail!(
                "--iterations: {n} is more than {max} (the most {field} may be for --algo {})",
                algo.name()
            );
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

/// Runs the pipeline on a loaded (and [`prepare`]d) mission; a run the
/// request's deadline stopped is [`TimedOut`], not a plan.
pub fn plan(setup: &Setup, req: &Request) -> anyhow::Result<Planned> {
    let planned = if crate::evolve::active(&setup.mission) {
        plan_timed(setup, req)?
    } else {
        plan_frozen(setup, req)
    };
    let cut = |o: &Outcome| o.status == Status::Cancelled;
    if cut(&planned.outcome) || planned.optimum.as_ref().is_some_and(cut) {
        return Err(TimedOut::after(&req.deadline).into());
    }
    Ok(planned)
}

/// The pipeline on the product frozen at take-off.
fn plan_frozen(setup: &Setup, req: &Request) -> Planned {
    let m = &setup.mission;
    let mut planner = req.algo.planner(m);
    let t0 = Instant::now();
    let outcome = planner.plan(&setup.grid, req.seed, &mut RunCtl::within(req.deadline));
    let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
    let optimum = req.optimum.then(|| {
        if req.algo == Algorithm::Optimal {
            outcome.clone()
        } else {
            Algorithm::Optimal
                .planner(m)
                .plan(&setup.grid, 0, &mut RunCtl::within(req.deadline))
        }
    });
    let optimum_h = optimum.as_ref().and_then(|o| match (&o.best, o.proven_optimal) {
        (Some(f), true) => Some(f.eval.metrics.flight_time_h),
        _ => None,
    });
    let path = outcome.best.as_ref().map(|f| f.path.as_slice()).unwrap_or(&[]);
    let smoothed = smooth::smooth(&setup.grid, path, m.smoothing.samples_per_segment);
    let flight = (req.route && !path.is_empty()).then(|| {
        let route = route::build(&setup.grid, path);
        let export = export::from_setup_with_route(setup, path, route.clone(), outcome.algorithm, req.seed, req.fence);
        Flight { route, export }
    });
    Planned {
        outcome,
        optimum,
        optimum_h,
        elapsed_ms,
        smoothed,
        timed: None,
        flight,
    }
}

/// The pipeline on the time-dependent graph.
fn plan_timed(setup: &Setup, req: &Request) -> anyhow::Result<Planned> {
    let m = &setup.mission;
    let grids = Grids::new(Arc::new(MissionWorld::new(m.clone(), setup.source.clone())));
    let base = &setup.grid;
    // The memory of the whole run, over every product it may use, refused
    // above the budget before any grid of another product is built.
    let n_products = build::products(m, &grids.valid_times()).map_err(|e| anyhow!(e))?.len();
    crate::planner::limits::check_plan4(req.algo, m, base, n_products)
        .map_err(|e| anyhow::Error::new(e).context(m.origin()))?;
    let mut ctl = RunCtl::within(req.deadline);
    let t0 = Instant::now();
    // The exact optimum: the answer for `optimal`, the yardstick otherwise.
    let opt: Option<(Result4, TimeGraph)> = if req.optimum || req.algo == Algorithm::Optimal {
        Some(build::optimum(&grids, base, 0.0, &mut ctl).map_err(|e| anyhow!(e))?)
    } else {
        None
    };
    let opt_ms = t0.elapsed().as_secs_f64() * 1e3;
    const ON_GRAPH: &str = "time-dependent graph";
    let (outcome, plan, graph, planned_on, elapsed_ms, opt) = match (req.algo, opt) {
        (Algorithm::Optimal, Some((r, g))) => (r.outcome(), r.best.clone(), g, ON_GRAPH, opt_ms, Some(r)),
        (Algorithm::Iiwd | Algorithm::IiwdPaper | Algorithm::Aco | Algorithm::Ga, opt) => {
            let g = full_graph(&grids, base)?;
            let t1 = Instant::now();
            let r = match req.algo {
                Algorithm::Aco => crate::evolve::aco::Aco4::new(m.aco.clone()).plan(&g, req.seed, &mut ctl),
                Algorithm::Ga => crate::evolve::ga::Ga4::new(m.ga.clone()).plan(&g, req.seed, &mut ctl),
                Algorithm::IiwdPaper => crate::evolve::iiwd::Iiwd4::new(m.iiwd.literal()).plan(&g, req.seed, &mut ctl),
                _ => crate::evolve::iiwd::Iiwd4::new(m.iiwd.clone()).plan(&g, req.seed, &mut ctl),
            };
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            (r.outcome, r.best, g, ON_GRAPH, ms, opt.map(|o| o.0))
        }
        (other, opt) => {
            const FROZEN: &str = "frozen product at take-off, flown on the time-dependent graph";
            let t1 = Instant::now();
            let static_out = other.planner(m).plan(base, req.seed, &mut ctl);
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            let start_level = crate::evolve::levels(m).1;
            // Flown on the optimum's graph when it lands within its horizon,
            // else on every product.
            let (opt, on_opt) = match opt {
                Some((r, g)) => {
                    let (o, p) = flown_on(&static_out, &g, start_level);
                    let fits = p.as_ref().is_some_and(|p| p.eval.connected) || g.spec.hold_last;
                    (Some(r), fits.then_some((o, p, g)))
                }
                None => (None, None),
            };
            match on_opt {
                Some((o, p, g)) => (o, p, g, FROZEN, ms, opt),
                None => {
                    let g = full_graph(&grids, base)?;
                    let (o, p) = flown_on(&static_out, &g, start_level);
                    (o, p, g, FROZEN, ms, opt)
                }
            }
        }
    };
    let optimum_h = opt.as_ref().and_then(|r| match (&r.best, r.proven_optimal) {
        (Some(p), true) => Some(p.eval.metrics.flight_time_h),
        _ => None,
    });
    let path = outcome.best.as_ref().map(|f| f.path.as_slice()).unwrap_or(&[]);
    let smoothed = smooth::smooth(base, path, m.smoothing.samples_per_segment);
    let flight = outcome
        .best
        .as_ref()
        .filter(|f| req.route && !f.path.is_empty())
        .map(|f| {
            let (la, lo) = base.latlon(f.path[0]);
            let ground = setup.source.column(setup.product, la, lo).surface_m;
            let grid_at = |k: usize, z: f64| grids.grid(k, z);
            flight_of(&FlightOf {
                mission: m,
                grid_at: &grid_at,
                valid_times: &grids.valid_times(),
                base,
                path: &f.path,
                timing: f.timing.as_deref(),
                algorithm: outcome.algorithm,
                seed: req.seed,
                departure: m.route.takeoff,
                ground_m: ground,
                fence: req.fence,
            })
        });
    let timed = Timed {
        products: products_used(&graph, plan.as_ref()),
        plan,
        planned_on,
        levels_m: graph.spec.levels_m.clone(),
        n_products: graph.n_products(),
    };
    Ok(Planned {
        optimum: opt.map(|r| r.outcome()),
        outcome,
        optimum_h,
        elapsed_ms,
        smoothed,
        timed: Some(timed),
        flight,
    })
}

/// A heuristic's outcome with its path flown on the time-dependent graph.
fn flown_on(outcome: &Outcome, g: &TimeGraph, level: usize) -> (Outcome, Option<Plan4>) {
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
fn full_graph(grids: &Grids, base: &PlanningGrid) -> anyhow::Result<TimeGraph> {
    let m = grids.mission();
    let all = build::products(m, &grids.valid_times()).map_err(|e| anyhow!(e))?;
    build::graph(grids, base, &all, 0.0).map_err(|e| anyhow!(e))
}

/// The products from the one in force at departure to the first at or after
/// the arrival (the one product of frozen weather).
fn products_used(g: &TimeGraph, plan: Option<&Plan4>) -> Vec<ProductUsed> {
    let lo = g.product_at(g.spec.depart_h);
    let hi = match plan {
        Some(p) if !g.spec.hold_last => {
            let a = p.eval.arrival_h;
            (0..g.n_products())
                .find(|&k| g.time_h(k) >= a)
                .unwrap_or(g.n_products() - 1)
        }
        _ => lo,
    };
    (lo..=hi.max(lo))
        .map(|k| ProductUsed {
            index: g.spec.products[k],
            valid_time: g.spec.valid_times[k].format("%Y-%m-%dT%H:%M:%SZ").to_string(),
            t_h: g.time_h(k),
        })
        .collect()
}

/// The grid of a weather product (source index) at an altitude.
pub type GridAt<'a> = dyn Fn(usize, f64) -> Result<Arc<PlanningGrid>, crate::world::WorldError> + 'a;

/// What [`flight_of`] turns into a route and its waypoints.
pub struct FlightOf<'a> {
    pub mission: &'a Mission,
    /// The grids of the mission's weather (the world's).
    pub grid_at: &'a GridAt<'a>,
    /// The weather's valid times.
    pub valid_times: &'a [DateTime<Utc>],
    /// The grid the plan was made on (endpoints, hazards, flight state).
    pub base: &'a PlanningGrid,
    /// The plan's cells, start first.
    pub path: &'a [usize],
    /// Each point's level and arrival time, for a plan made on the
    /// time-dependent graph ([`Found::timing`]).
    pub timing: Option<&'a [Point4]>,
    pub algorithm: &'a str,
    pub seed: u64,
    /// When the aircraft leaves the path's first cell, for a plan on one
    /// frozen grid (a timed plan's times are its own).
    pub departure: DateTime<Utc>,
    /// The ground height at the path's first cell, if known.
    pub ground_m: Option<f64>,
    pub fence: bool,
}

/// The route and waypoints of a found plan: on the frozen grid it was made
/// on, or for a plan with timing on the grid it meets along its levels and
/// times, waypoints at its levels with its times.
pub fn flight_of(f: &FlightOf<'_>) -> Flight {
    let m = f.mission;
    let path = f.path;
    let src = |takeoff: DateTime<Utc>| export::Source {
        name: &m.name,
        description: &m.description,
        algorithm: f.algorithm,
        seed: f.seed,
        takeoff,
        params: &m.export,
        source_elevation_m: f.ground_m,
    };
    if path.is_empty() {
        return Flight {
            route: route::build(f.base, path),
            export: Err(ExportError::Flown("there is no plan to export".into())),
        };
    }
    let Some(timing) = f.timing else {
        let route = route::build(f.base, path);
        let export = export::plan_with_route(f.base, path, route.clone(), &src(f.departure), f.fence);
        return Flight { route, export };
    };
    match timed_grid(f, timing) {
        Ok((grid, points)) => {
            let route = route::build(&grid, path);
            let flown = Flown {
                profile: profile::profile(&grid, &route, &points),
                path_alt_m: points.iter().map(|p| p.alt_m).collect(),
            };
            let t0 = points.first().map_or(0.0, |p| p.t_h);
            let takeoff = m.route.takeoff + Duration::milliseconds((t0 * 3.6e6).round() as i64);
            let export = export::plan_flown(&grid, path, route.clone(), Some(flown), &src(takeoff), f.fence);
            Flight { route, export }
        }
        Err(why) => {
            let route = route::build(f.base, path);
            Flight {
                route,
                export: Err(ExportError::Flown(why)),
            }
        }
    }
}

/// The grid a timed plan meets ([`profile::flown_grid`]) and its points
/// with their altitudes; the error is one line.
fn timed_grid(f: &FlightOf<'_>, timing: &[Point4]) -> Result<(PlanningGrid, Vec<TimedPoint>), String> {
    let m = f.mission;
    let path = f.path;
    if timing.len() != path.len() {
        return Err(format!(
            "the plan's times cover {} of its {} points (it cannot be flown as planned)",
            timing.len(),
            path.len()
        ));
    }
    let (levels, _) = crate::evolve::levels(m);
    let products = build::products(m, f.valid_times).map_err(|e| e.to_string())?;
    let frozen = m.planning.weather == crate::evolve::WeatherMode::Frozen;
    let at = |t: f64| products.partition_point(|p| p.1 <= t).saturating_sub(1);
    let until = |t: f64| {
        if frozen {
            products.len() - 1
        } else {
            products.iter().position(|p| p.1 >= t).unwrap_or(products.len() - 1)
        }
    };
    let mut cache: HashMap<(usize, usize), Arc<PlanningGrid>> = HashMap::new();
    let mut get = |l: usize, k: usize| -> Result<Arc<PlanningGrid>, String> {
        if let Some(g) = cache.get(&(l, k)) {
            return Ok(g.clone());
        }
        let z = *levels
            .get(l)
            .ok_or_else(|| format!("the plan flies level {l}, the mission has {}", levels.len()))?;
        let g = (f.grid_at)(products[k].0, z).map_err(|e| e.to_string())?;
        if g.n_cells() != f.base.n_cells() {
            return Err("the weather's grids do not match the plan's grid".into());
        }
        cache.insert((l, k), g.clone());
        Ok(g)
    };
    let mut at_point = Vec::with_capacity(timing.len());
    for p in timing {
        at_point.push(get(p.level, at(p.t_h))?);
    }
    let mut over_move = Vec::with_capacity(timing.len().saturating_sub(1));
    for w in timing.windows(2) {
        let (lo, hi) = (at(w[0].t_h), until(w[1].t_h).max(at(w[0].t_h)));
        let mut gs = Vec::new();
        for k in lo..=hi {
            gs.push(get(w[0].level, k)?);
            if w[1].level != w[0].level {
                gs.push(get(w[1].level, k)?);
            }
        }
        over_move.push(gs);
    }
    let refs: Vec<&PlanningGrid> = at_point.iter().map(|g| g.as_ref()).collect();
    let moves: Vec<Vec<&PlanningGrid>> = over_move
        .iter()
        .map(|v| v.iter().map(|g| g.as_ref()).collect())
        .collect();
    let grid = profile::flown_grid(f.base, path, &refs, &moves);
    let points = timing
        .iter()
        .map(|p| TimedPoint {
            cell: p.cell,
            alt_m: levels[p.level],
            t_h: p.t_h,
        })
        .collect();
    Ok((grid, points))
}
