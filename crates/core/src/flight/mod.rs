//! One file: one state machine (modes, steps, replans) on one shared state; its separable parts are submodules.
//!
//! A simulated flight: the UAV flies its plan through time, replans when a
//! new forecast product arrives, and dodges sudden hazards with the virtual
//! potential field of formulas (25)-(27) (the paper's section IV.B).
//!
//! The UAV moves on the planning grid, one move per step, at the ground
//! speed of the product in force, so every step honours C1 and the turn
//! limit C2 whether it follows a plan or the potential field. A replan starts
//! at the UAV's cell with its last move as the incoming direction, so the
//! first move of the new plan honours the turn limit too.
//!
//! ```text
//!  plan ──(hazard sensed: inside its radius)──> avoid
//!  avoid: each step the move (within the turn limit) closest to
//!         F = F_att + sum F_rep; and then
//!    angle(F_rep, F_att) < 90 deg (hazard behind) ── replan-request ──> plan
//!    no progress for stall_steps, or a cell revisited ─ stalled ─────> plan
//!    no hazard sensed any more ─────────────────────── hazard-clear ──> plan
//!  plan: a new product every forecast_every_h ─────── forecast ──────> plan
//!        clear of every hazard it dodged ──────────── hazard-clear ──> plan
//! ```
//!
//! Replans block the cells within a hazard's core plus a clearance (half a
//! cell diagonal and 10 km by default); the UAV itself never moves into a core: in both modes
//! a move whose segment comes within a core (at the hazard's position while
//! the UAV flies it) is not taken. All of this acts on the hazards as the
//! UAV senses them ([`sensing`]: a range and a seeded error, none by
//! default); the reported closest approach and core entries on the true ones.

pub mod events;
mod field;
mod forecasts;
mod live;
mod report;
pub mod sensing;

use std::sync::Arc;
use std::time::Instant;

use chrono::{DateTime, Duration, Utc};
use serde::Serialize;

use crate::deadline::Deadline;
use crate::evolve::WeatherMode;
use crate::geo::plane::{self, Vec2};
use crate::grid::{Edge, GridError, GridParams, Layout, PlanningGrid, haversine_km};
use crate::mission::{FlightParams, Mission};
use crate::planner::iiwd::Iiwd;
use crate::planner::{Planner, RunCtl};
use crate::weather::{self, WeatherSource};
use crate::world;
pub use events::{Events, Hazard};
pub use field::{Forces, forces};
pub use forecasts::{Forecasts, SourceForecasts};
pub use report::{FlightReport, FlownMetrics, HazardReport, Replan, TrackPoint};
use sensing::Tracked;
pub use sensing::{Sensed, SensedReport};

/// How the UAV is steering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Following the current plan.
    Plan,
    /// Steering by the potential field.
    Avoid,
}

/// Why a replan happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reason {
    /// A new forecast product arrived.
    Forecast,
    /// The UAV is clear of every hazard it dodged.
    HazardClear,
    /// Repulsion and attraction point less than 90 degrees apart.
    ReplanRequest,
    /// The potential field made no progress (a local minimum) or oscillated.
    Stalled,
    /// Live flight: the vehicle sensed a new hazard (the field cannot
    /// steer it, so the flight plans round the hazard at once).
    Hazard,
    /// Live flight: the vehicle is not on the plan in force (it joined the
    /// flight elsewhere, or left the plan).
    OffPlan,
}

/// Why a flight could not start or go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlightError {
    /// A forecast's grid could not be built.
    #[error("{origin}: {err}")]
    Grid { origin: String, err: GridError },
    #[error("{origin}: no feasible path before take-off")]
    NoPathBeforeTakeoff { origin: String },
    /// A sudden hazard's core covers the start at take-off: no move out of
    /// it keeps clear of the core, so the flight could never leave.
    #[error(
        "{origin}: the start lies inside the core of hazard `{hazard}` at take-off ({distance_km:.1} km from its centre, core {core_km:.1} km); move the start, or the hazard in the events file"
    )]
    StartInCore {
        origin: String,
        hazard: String,
        distance_km: f64,
        core_km: f64,
    },
}

/// What one planning run gave the flight.
struct PlanFound {
    /// The feasible path found, if any.
    path: Option<Vec<usize>>,
    iterations: usize,
    /// Planned on the evolving weather.
    evolving: bool,
}

/// Why the flight stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    Reached,
    /// Gave up: too many steps, or no move at all.
    Abandoned(String),
}

/// A flight in progress.
pub struct Flight<'a> {
    params: FlightParams,
    forecasts: &'a dyn Forecasts,
    iiwd: Iiwd,
    /// With evolving weather (`planning.weather = "evolving"`), the mission
    /// the time-dependent graph is built from (at the flight's altitude, one
    /// level): plans are made on the issued product's own evolution.
    evolving: Option<Mission>,
    seed: u64,
    hazards: Vec<Tracked>,
    extra_forecasts: Vec<f64>,
    /// The grid of the product in force (weather only; hazards are blocked
    /// in copies made for replanning).
    grid: PlanningGrid,
    /// The reference time of the product in force, when known.
    reference_time: Option<DateTime<Utc>>,
    dest: usize,
    t_h: f64,
    cell: usize,
    prev_move: Option<usize>,
    mode: Mode,
    plan: Vec<usize>,
    plan_pos: usize,
    next_forecast_h: f64,
    /// When the product in force was issued, hours after take-off (a
    /// product released early is the next one, issued before its time).
    issue_h: f64,
    dodging: bool,
    avoid_best_km: f64,
    avoid_since_best: usize,
    avoid_cells: Vec<usize>,
    /// Steps left before the UAV may ask for a replan again, after one
    /// that found nothing.
    retry_after: usize,
    steps: usize,
    /// Steps in a row that ended without a move (see [`Flight::step`]).
    still_steps: usize,
    track: Vec<TrackPoint>,
    replans: Vec<Replan>,
    /// Every plan flown, with when it began (the console fades old ones).
    pub plans: Vec<(f64, Vec<usize>)>,
    metrics: FlownMetrics,
    /// Moves flown into or out of a cell the weather in force blocks, when
    /// no feasible plan was left.
    blocked_steps: usize,
    end: Option<End>,
    /// The wall-clock limit of [`Flight::run_within`]; replans stop at it too.
    deadline: Deadline,
}

/// Samples per move when checking distances to hazards.
const SEGMENT_SAMPLES: usize = 8;
/// Margin (km) a move keeps outside a core beyond the core radius.
const CORE_MARGIN_KM: f64 = 2.0;
/// Steps the UAV keeps to what it does after a replan found nothing, before
/// it asks again.
const RETRY_AFTER_STEPS: usize = 3;
/// The default clearance beyond half a cell diagonal (km).
const CLEARANCE_EXTRA_KM: f64 = 10.0;
/// Distance (km) below which a hazard's repulsion is taken at this distance
/// (formula 25 is singular at the centre).
const MIN_REPULSION_DISTANCE_KM: f64 = 1e-6;
/// Tolerance (hours) on forecast times.
const TIME_EPS_H: f64 = 1e-9;
/// Tolerance (km) on progress toward the destination while dodging.
const PROGRESS_EPS_KM: f64 = 1e-9;
/// Tolerance on the cosines of candidate moves (earlier moves win ties).
const SCORE_EPS: f64 = 1e-12;

/// Distances (km) from a hazard's centre to the points of the move from
/// `a` to `b` (lat, lon) that starts at `t_h` and lasts `dt_h`, sampled as
/// the UAV flies it, while the hazard exists.
fn distances_along(a: (f64, f64), b: (f64, f64), t_h: f64, dt_h: f64, h: &Hazard) -> impl Iterator<Item = f64> + '_ {
    let ((la, lo), (lb, lob)) = (a, b);
    (0..=SEGMENT_SAMPLES).filter_map(move |k| {
        let w = k as f64 / SEGMENT_SAMPLES as f64;
        let t = t_h + w * dt_h;
        if !h.active(t) {
            return None;
        }
        let (hl, ho) = h.centre(t);
        Some(haversine_km(la + w * (lb - la), lo + w * (lob - lo), hl, ho))
    })
}

/// Refuses a start inside the core of a hazard active at take-off (on
/// the true hazards: the flight could not leave).
fn start_clear(mission: &Mission, grid: &PlanningGrid, events: &Events) -> Result<(), FlightError> {
    let (lat, lon) = grid.latlon(grid.start);
    for h in events.hazard.iter().filter(|h| h.active(0.0)) {
        let (hl, ho) = h.centre(0.0);
        let d = haversine_km(lat, lon, hl, ho);
        if d < h.core_km {
            return Err(FlightError::StartInCore {
                origin: mission.origin(),
                hazard: crate::plain::escape(&h.name),
                distance_km: d,
                core_km: h.core_km,
            });
        }
    }
    Ok(())
}

impl<'a> Flight<'a> {
    /// Plans before take-off and returns the flight on the ground at the
    /// start. Errors when the initial grid cannot be built or no feasible
    /// path exists.
    pub fn new(
        mission: &Mission,
        forecasts: &'a dyn Forecasts,
        events: &Events,
        seed: u64,
    ) -> Result<Self, FlightError> {
        let grid = forecasts.grid(0.0, 0.0)?;
        start_clear(mission, &grid, events)?;
        let mut iiwd_params = mission.iiwd.clone();
        if mission.flight.replan_i_max > 0 {
            iiwd_params.i_max = mission.flight.replan_i_max;
        }
        let evolving = (mission.planning.weather == WeatherMode::Evolving).then(|| {
            let mut m = mission.clone();
            m.route.levels_m = None;
            m.route.altitude_m = grid.params.altitude_m;
            m
        });
        let mut extra: Vec<f64> = events.forecast_h.clone();
        extra.sort_by(f64::total_cmp);
        let mut f = Flight {
            params: mission.flight.clone(),
            forecasts,
            iiwd: Iiwd::new(mission.iiwd.clone()),
            evolving,
            seed,
            deadline: Deadline::none(),
            hazards: events.hazard.iter().cloned().map(Tracked::new).collect(),
            extra_forecasts: extra,
            dest: grid.dest,
            cell: grid.start,
            grid,
            reference_time: forecasts.reference_time(0.0),
            issue_h: 0.0,
            t_h: 0.0,
            prev_move: None,
            mode: Mode::Plan,
            plan: Vec::new(),
            plan_pos: 0,
            next_forecast_h: mission.flight.forecast_every_h,
            dodging: false,
            avoid_best_km: f64::INFINITY,
            avoid_since_best: 0,
            avoid_cells: Vec::new(),
            retry_after: 0,
            steps: 0,
            still_steps: 0,
            track: Vec::new(),
            replans: Vec::new(),
            plans: Vec::new(),
            metrics: FlownMetrics::default(),
            blocked_steps: 0,
            end: None,
        };
        f.sense_new();
        // The static plan before take-off, with the paper's I_max.
        let g = f.planning_grid(false);
        let Some(path) = f.plan_on(&g, seed).path else {
            return Err(FlightError::NoPathBeforeTakeoff {
                origin: mission.origin(),
            });
        };
        f.set_plan(path);
        f.iiwd.params = iiwd_params;
        let (lat, lon) = f.grid.latlon(f.cell);
        f.track.push(TrackPoint {
            t_h: 0.0,
            lat,
            lon,
            mode: Mode::Plan,
        });
        Ok(f)
    }

    pub fn t_h(&self) -> f64 {
        self.t_h
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn cell(&self) -> usize {
        self.cell
    }

    pub fn grid(&self) -> &PlanningGrid {
        &self.grid
    }

    /// The reference (issue) time of the product in force, when known.
    pub fn reference_time(&self) -> Option<DateTime<Utc>> {
        self.reference_time
    }

    /// The sudden hazards, from the events file and added since.
    pub fn hazards(&self) -> Vec<Hazard> {
        self.hazards.iter().map(|t| t.hazard.clone()).collect()
    }

    pub fn track(&self) -> &[TrackPoint] {
        &self.track
    }

    pub fn replans(&self) -> &[Replan] {
        &self.replans
    }

    /// The rest of the current plan, from the UAV's cell.
    pub fn remaining_plan(&self) -> &[usize] {
        &self.plan[self.plan_pos.min(self.plan.len())..]
    }

    pub fn end(&self) -> Option<&End> {
        self.end.as_ref()
    }

    /// Releases the next forecast product now.
    pub fn release_forecast(&mut self) {
        self.extra_forecasts.insert(0, self.t_h);
    }

    /// Adds a sudden hazard (the console's `H`).
    pub fn add_hazard(&mut self, h: Hazard) {
        self.hazards.push(Tracked::new(h));
        self.sense_new();
    }

    /// Rough sensing: the estimate of each hazard the UAV senses for the
    /// first time now (without a sensing range, every hazard at once, as
    /// it appears).
    fn sense_new(&mut self) {
        let here = self.grid.latlon(self.cell);
        let ranged = self.params.sensing_range_km.is_some();
        for (j, t) in self.hazards.iter_mut().enumerate() {
            if t.sensed.is_none() && sensing::in_range(&self.params, here, &t.hazard, self.t_h) {
                let at = if ranged {
                    self.t_h
                } else {
                    self.t_h.max(t.hazard.appears_h)
                };
                t.sensed = Some(Sensed::draw(&self.params, self.seed, j, &t.hazard, at));
            }
        }
    }

    /// The forces at the UAV now from the hazards it senses (formulas
    /// 25-27), or None when it senses none.
    pub fn forces(&self) -> Option<Forces> {
        let sensed = self.sensed();
        if sensed.is_empty() {
            return None;
        }
        Some(self.forces_from(&sensed))
    }

    fn forces_from(&self, sensed: &[usize]) -> Forces {
        let here = self.grid.latlon(self.cell);
        let centres: Vec<(f64, f64)> = sensed
            .iter()
            .filter_map(|&j| self.hazards[j].seen().map(|h| h.centre(self.t_h)))
            .collect();
        forces(&self.params, here, self.grid.latlon(self.dest), &centres)
    }

    /// Hazards that exist now and whose influence radius holds the UAV, as
    /// it senses them.
    fn sensed(&self) -> Vec<usize> {
        let (lat, lon) = self.grid.latlon(self.cell);
        (0..self.hazards.len())
            .filter(|&j| {
                let Some(h) = self.hazards[j].seen() else {
                    return false;
                };
                if !h.active(self.t_h) {
                    return false;
                }
                let (hl, ho) = h.centre(self.t_h);
                haversine_km(lat, lon, hl, ho) < h.radius_km
            })
            .collect()
    }

    fn clearance_km(&self) -> f64 {
        if self.params.clearance_km > 0.0 {
            return self.params.clearance_km;
        }
        let g = &self.grid;
        let (la, lo) = g.latlon(0);
        let (lb, lob) = g.latlon(g.cols + 1);
        0.5 * haversine_km(la, lo, lb, lob) + CLEARANCE_EXTRA_KM
    }

    /// A copy of the grid in force for replanning: start at the UAV, its
    /// last move as the incoming direction, cells near the active hazards it
    /// has sensed blocked.
    /// `tight` keeps only a few km round each core blocked, for when the
    /// UAV is already inside the clearance and the turn limit leaves it no
    /// way out of the wider ring.
    fn planning_grid(&self, tight: bool) -> PlanningGrid {
        let mut g = self.grid.clone();
        let margin = if tight {
            2.0 * CORE_MARGIN_KM
        } else {
            self.clearance_km()
        };
        for h in self
            .hazards
            .iter()
            .filter(|t| t.known_at(self.t_h))
            .filter_map(Tracked::seen)
        {
            let (hl, ho) = h.centre(self.t_h);
            for idx in 0..g.n_cells() {
                let (la, lo) = g.latlon(idx);
                if idx != self.cell && idx != self.dest && haversine_km(la, lo, hl, ho) <= h.core_km + margin {
                    g.set_hazard(idx, true);
                }
            }
        }
        g.initial_dir = self.prev_move.map(|m| g.move_vec(m));
        g.in_flight = true;
        // Start and destination coincide only once the flight is over.
        let _ = g.set_endpoints(self.cell, self.dest);
        g
    }

    /// Plans on `g` (the grid in force, the UAV at its start): on the
    /// evolving weather when the mission asks for it and the issued product
    /// covers the rest of the flight, else on the product frozen.
    fn plan_on(&mut self, g: &PlanningGrid, seed: u64) -> PlanFound {
        if let Some(p) = self.plan_evolving(g, seed) {
            return p;
        }
        let out = self.iiwd.plan(g, seed, &mut RunCtl::within(self.deadline));
        PlanFound {
            path: out.best.filter(|b| b.eval.feasible()).map(|b| b.path),
            iterations: out.iterations,
            evolving: false,
        }
    }

    /// IIWD on the time-dependent graph of the product issued by now, from
    /// now to its last valid time (issue 15: a flight replans on each new
    /// product with its own evolution). `None` when the mission plans
    /// frozen, the forecasts have no source to evolve, the graph cannot be
    /// built (a horizon shorter than the rest of the flight) or it has no
    /// feasible path: the frozen plan is tried then.
    fn plan_evolving(&self, g: &PlanningGrid, seed: u64) -> Option<PlanFound> {
        let m = self.evolving.as_ref()?;
        let source = self.forecasts.issued(self.issue_h)?;
        let grids = crate::evolve::build::Grids::new(Arc::new(world::MissionWorld::new(m.clone(), source)));
        let products = crate::evolve::build::products(m, &grids.valid_times()).ok()?;
        let graph = crate::evolve::build::graph(&grids, g, &products, self.t_h).ok()?;
        let run = crate::evolve::iiwd::Iiwd4::new(self.iiwd.params.clone()).plan(
            &graph,
            seed,
            &mut RunCtl::within(self.deadline),
        );
        let path = run.best.filter(|p| p.eval.feasible())?.cells();
        Some(PlanFound {
            path: Some(path),
            iterations: run.outcome.iterations,
            evolving: true,
        })
    }

    fn set_plan(&mut self, path: Vec<usize>) {
        self.plans.push((self.t_h, path.clone()));
        self.plan = path;
        self.plan_pos = 0;
    }

    fn replan(&mut self, reason: Reason) -> bool {
        let t0 = Instant::now();
        let seed = self.seed.wrapping_add(1 + self.replans.len() as u64);
        let mut iterations = 0;
        let mut found = None;
        let mut evolving = false;
        let near_hazard = self.hazards.iter().any(|t| t.known_at(self.t_h));
        for tight in [false, true] {
            if tight && !near_hazard {
                break;
            }
            let g = self.planning_grid(tight);
            if self.params.warm_start
                && let Some(s) = self.iiwd.last_soil()
            {
                let s = s.to_vec();
                self.iiwd.warm_start(s);
            }
            let out = self.plan_on(&g, seed);
            iterations += out.iterations;
            evolving = out.evolving;
            found = out.path;
            if found.is_some() {
                break;
            }
        }
        let ok = found.is_some();
        let (lat, lon) = self.grid.latlon(self.cell);
        self.replans.push(Replan {
            t_h: self.t_h,
            lat,
            lon,
            reason,
            found: ok,
            evolving,
            iterations,
            elapsed_ms: t0.elapsed().as_secs_f64() * 1e3,
        });
        if let Some(path) = found {
            self.set_plan(path);
            let t_h = self.t_h;
            for t in &mut self.hazards {
                t.acknowledged = t.known_at(t_h);
            }
        }
        ok
    }

    /// The move `m` from the UAV's cell: an edge of the grid, or, when the
    /// weather closed it, the move flown anyway (`raw`).
    fn flyable_move(&self, m: usize) -> Option<(Edge, bool)> {
        match self.grid.edge(self.cell, m) {
            Some(e) => Some((e, false)),
            None => self.grid.raw_edge(self.cell, m).map(|e| (e, true)),
        }
    }

    /// Whether the weather in force lets the UAV into the cell move `m`
    /// leads to (whatever the cell it is in now: it is already there).
    fn target_open(&self, m: usize) -> bool {
        let Some(to) = self.grid.step(self.cell, m) else {
            return false;
        };
        let exempt = self.grid.params.exempt_endpoints && to == self.dest;
        exempt || self.grid.cells[to].blocked.is_none()
    }

    /// Whether the move `m` from the UAV's cell keeps out of every core it
    /// has sensed (as it senses it).
    fn move_safe(&self, m: usize) -> Option<f64> {
        let (e, _) = self.flyable_move(m)?;
        let (a, b) = (self.grid.latlon(self.cell), self.grid.latlon(e.to as usize));
        let mut closest = f64::INFINITY;
        for h in self.hazards.iter().filter_map(Tracked::seen) {
            for d in distances_along(a, b, self.t_h, e.time_h, h) {
                closest = closest.min(d - h.core_km);
            }
        }
        (closest > CORE_MARGIN_KM).then_some(closest)
    }

    /// Marks known each sensed hazard whose core the move `m` would come
    /// within although its radius does not hold the UAV (a core within a
    /// move of the UAV, or a sensed radius smaller than the true one), so
    /// the replan that follows blocks it instead of planning the same move
    /// again.
    fn know_cores_across(&mut self, m: usize) {
        let Some((e, _)) = self.flyable_move(m) else {
            return;
        };
        let (a, b) = (self.grid.latlon(self.cell), self.grid.latlon(e.to as usize));
        let t_h = self.t_h;
        for t in self.hazards.iter_mut().filter(|t| !t.known) {
            let Some(h) = t.seen() else {
                continue;
            };
            if distances_along(a, b, t_h, e.time_h, h).any(|d| d - h.core_km <= CORE_MARGIN_KM) {
                t.known = true;
            }
        }
    }

    fn take_move(&mut self, m: usize) -> bool {
        let Some((e, raw)) = self.flyable_move(m) else {
            return false;
        };
        if raw {
            self.blocked_steps += 1;
        }
        let to = e.to as usize;
        let a = self.grid.latlon(self.cell);
        let (lb, lob) = self.grid.latlon(to);
        for t in &mut self.hazards {
            for d in distances_along(a, (lb, lob), self.t_h, e.time_h, &t.hazard) {
                t.closest_km = Some(t.closest_km.map_or(d, |x: f64| x.min(d)));
                if d < t.hazard.core_km {
                    t.entered_core = true;
                }
            }
        }
        self.metrics.distance_km += e.dist_km;
        self.metrics.flight_time_h += e.time_h;
        let r = self.grid.cells[to].risk;
        if r.is_finite() {
            self.metrics.risk_degree += r;
        }
        self.t_h += e.time_h;
        self.cell = to;
        self.prev_move = Some(m);
        self.still_steps = 0;
        self.track.push(TrackPoint {
            t_h: self.t_h,
            lat: lb,
            lon: lob,
            mode: self.mode,
        });
        true
    }

    fn enter_avoid(&mut self) {
        self.mode = Mode::Avoid;
        self.dodging = true;
        self.avoid_best_km = self.grid.dist_to_dest(self.cell);
        self.avoid_since_best = 0;
        self.avoid_cells.clear();
        self.avoid_cells.push(self.cell);
    }

    /// One step of the field: the safe move within the turn limit closest
    /// to the resultant force, with the cosine between them.
    fn field_move(&self, f: &Forces) -> Option<(usize, f64)> {
        let (lat, lon) = self.grid.latlon(self.cell);
        let mut best: Option<(usize, f64)> = None;
        for m in 0..self.grid.n_moves() {
            if !self.grid.turn_ok(self.prev_move, m) {
                continue;
            }
            let Some(e) = self.grid.edge(self.cell, m) else {
                continue;
            };
            if self.move_safe(m).is_none() {
                continue;
            }
            let (la, lo) = self.grid.latlon(e.to as usize);
            let score = plane::cos_between(plane::offset_km(lat, lon, la, lo), f.resultant);
            if best.is_none_or(|(_, s)| score > s + SCORE_EPS) {
                best = Some((m, score));
            }
        }
        best
    }

    /// Advances the flight by one move (replanning first when due). Returns
    /// false once the flight has ended.
    pub fn step(&mut self) -> bool {
        if self.end.is_some() {
            return false;
        }
        if self.cell == self.dest {
            self.end = Some(End::Reached);
            return false;
        }
        if self.steps >= self.params.max_steps {
            self.end = Some(End::Abandoned(format!("gave up after {} steps", self.steps)));
            return false;
        }
        // Two steps in a row without a move (replans that found a plan
        // whose first move the UAV may not take, a field with no way out):
        // the UAV holds where it is for one move's time, so the clock goes
        // on and hazards move or pass instead of the flight spinning at one
        // instant.
        if self.still_steps >= 2 {
            self.t_h += self.hold_h();
        }
        if self.t_h >= self.params.max_time_h {
            self.end = Some(End::Abandoned(format!(
                "gave up at {:.2} h, the simulated-time limit (flight.max_time_h = {})",
                self.t_h, self.params.max_time_h
            )));
            return false;
        }
        self.steps += 1;
        self.still_steps += 1;
        if self.retry_after > 0 {
            self.retry_after -= 1;
        }

        // A new forecast product (regular, or released early).
        if self.forecast_due() {
            match self.forecasts.grid(self.t_h, self.issue_h) {
                Ok(g) => {
                    self.grid = g;
                    self.reference_time = self.forecasts.reference_time(self.issue_h);
                    if self.mode == Mode::Plan {
                        self.replan(Reason::Forecast);
                    }
                }
                Err(e) => {
                    self.end = Some(End::Abandoned(format!("forecast at {:.2} h: {e}", self.t_h)));
                    return false;
                }
            }
        }

        self.sense_new();
        let sensed = self.sensed();
        for &j in &sensed {
            self.hazards[j].known = true;
        }
        let new_hazard = sensed.iter().any(|&j| !self.hazards[j].acknowledged);
        if self.mode == Mode::Plan {
            if new_hazard {
                self.enter_avoid();
            } else if self.dodging && sensed.is_empty() && self.retry_after == 0 {
                self.dodging = false;
                if !self.replan(Reason::HazardClear) {
                    self.retry_after = RETRY_AFTER_STEPS;
                }
            }
        }
        if self.mode == Mode::Plan {
            let next = self.plan.get(self.plan_pos + 1).copied();
            let m = next.and_then(|n| self.grid.move_between(self.cell, n));
            if let Some(m) = m {
                self.know_cores_across(m);
            }
            match m {
                Some(m)
                    if self.grid.turn_ok(self.prev_move, m)
                        && self.move_safe(m).is_some()
                        && (self.target_open(m) || self.retry_after > 0) =>
                {
                    self.take_move(m);
                    self.plan_pos += 1;
                    return true;
                }
                _ if sensed.is_empty() && self.retry_after == 0 => {
                    // The plan is blocked (a hazard drifted onto it, or the
                    // new product closed it): replan, else steer by the field.
                    if self.replan(Reason::Stalled) {
                        return true;
                    }
                    self.retry_after = RETRY_AFTER_STEPS;
                    if let Some(m) = m
                        && self.grid.turn_ok(self.prev_move, m)
                        && self.move_safe(m).is_some()
                    {
                        // Only the weather closed it and nothing better
                        // exists: keep to the plan the UAV was given.
                        self.take_move(m);
                        self.plan_pos += 1;
                        return true;
                    }
                    self.enter_avoid();
                }
                _ => self.enter_avoid(),
            }
        }

        // Avoid mode.
        if sensed.is_empty() {
            if self.retry_after == 0 && self.replan(Reason::HazardClear) {
                self.mode = Mode::Plan;
                self.dodging = false;
                return true;
            }
            self.retry_after = RETRY_AFTER_STEPS;
        }
        // With nothing sensed this is the attraction alone.
        let forces = self.forces_from(&sensed);
        if !sensed.is_empty() && self.retry_after == 0 {
            let request = forces.replan_requested();
            // A local minimum shows as no progress, a revisited cell, or a
            // resultant that points back out of the turn cone (at and past
            // the equilibrium of the symmetric case).
            let backward = self.field_move(&forces).is_some_and(|(_, cos)| cos <= 0.0);
            let stalled = backward
                || self.avoid_since_best >= self.params.stall_steps
                || self.avoid_cells[..self.avoid_cells.len().saturating_sub(1)].contains(&self.cell);
            if request || stalled {
                let reason = if request {
                    Reason::ReplanRequest
                } else {
                    Reason::Stalled
                };
                if self.replan(reason) {
                    self.mode = Mode::Plan;
                    return true;
                }
                self.retry_after = RETRY_AFTER_STEPS;
            }
        }
        match self.field_move(&forces) {
            Some((m, _)) => {
                self.take_move(m);
                let d = self.grid.dist_to_dest(self.cell);
                if d < self.avoid_best_km - PROGRESS_EPS_KM {
                    self.avoid_best_km = d;
                    self.avoid_since_best = 0;
                } else {
                    self.avoid_since_best += 1;
                }
                self.avoid_cells.push(self.cell);
                true
            }
            None => {
                if self.replan(Reason::Stalled) {
                    self.mode = Mode::Plan;
                    return true;
                }
                self.end = Some(End::Abandoned(format!(
                    "no safe move at {:.2} h and no feasible replan",
                    self.t_h
                )));
                false
            }
        }
    }

    /// The time the UAV holds in place when it cannot move: one move's
    /// time, its quickest move out of the cell (a forecast interval when
    /// the cell has none).
    fn hold_h(&self) -> f64 {
        (0..self.grid.n_moves())
            .filter_map(|m| self.grid.edge(self.cell, m))
            .map(|e| e.time_h)
            .filter(|t| t.is_finite() && *t > 0.0)
            .min_by(f64::total_cmp)
            .unwrap_or(self.params.forecast_every_h)
    }

    /// Flies to the end.
    pub fn run(self) -> FlightReport {
        self.run_within(&Deadline::none())
    }

    /// Flies to the end, or until the wall-clock `deadline` has passed
    /// (checked between steps and inside replans), when the flight is
    /// abandoned saying so.
    pub fn run_within(mut self, deadline: &Deadline) -> FlightReport {
        self.deadline = *deadline;
        while self.step() && !deadline.passed() {}
        // A replan the deadline cut short may have ended the flight as
        // "nothing feasible": the deadline is the reason then.
        if deadline.passed() && self.end != Some(End::Reached) {
            self.end = Some(End::Abandoned(format!(
                "stopped at {:.2} h of flight after {} steps: the wall-clock limit of {} s (--timeout) passed",
                self.t_h,
                self.steps,
                deadline.limit().map_or(0.0, |l| l.as_secs_f64())
            )));
        }
        self.report()
    }

    pub fn report(&self) -> FlightReport {
        let mut metrics = self.metrics;
        if metrics.flight_time_h > 0.0 {
            metrics.avg_speed_kmh = metrics.distance_km / metrics.flight_time_h;
        }
        FlightReport {
            reached: self.end == Some(End::Reached),
            track: self.track.clone(),
            replans: self.replans.clone(),
            hazards: self
                .hazards
                .iter()
                .map(|t| HazardReport {
                    name: t.hazard.name.clone(),
                    lat: t.hazard.lat,
                    lon: t.hazard.lon,
                    radius_km: t.hazard.radius_km,
                    core_km: t.hazard.core_km,
                    min_distance_km: t.closest_km,
                    entered_core: t.entered_core,
                    sensed: t.sensed.as_ref().map(Sensed::report),
                })
                .collect(),
            metrics,
            blocked_steps: self.blocked_steps,
            ended: match &self.end {
                Some(End::Reached) => "reached".into(),
                Some(End::Abandoned(why)) => why.clone(),
                None => "in flight".into(),
            },
        }
    }
}
