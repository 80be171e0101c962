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
//! the UAV flies it) is not taken.

pub mod events;

use std::time::Instant;

use anyhow::Context;
use chrono::Duration;
use serde::Serialize;

use crate::grid::{EARTH_RADIUS_KM, Edge, PlanningGrid, haversine_km};
use crate::mission::{FlightParams, Mission, SourceKind};
use crate::planner::iiwd::Iiwd;
use crate::planner::{Planner, RunCtl};
use crate::weather::synthetic::Synthetic;
use crate::weather::{self, WeatherSource};
use crate::world;
pub use events::{Events, Hazard};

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
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackPoint {
    pub t_h: f64,
    pub lat: f64,
    pub lon: f64,
    pub mode: Mode,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replan {
    pub t_h: f64,
    pub lat: f64,
    pub lon: f64,
    pub reason: Reason,
    /// Whether IIWD found a feasible path (if not, the UAV keeps its plan or
    /// keeps steering by the field, and asks again later).
    pub found: bool,
    pub iterations: usize,
    pub elapsed_ms: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HazardReport {
    pub name: String,
    pub lat: f64,
    pub lon: f64,
    pub radius_km: f64,
    pub core_km: f64,
    /// Closest approach of the flown track to the hazard's centre while it
    /// existed (null if the UAV never flew while it existed).
    pub min_distance_km: Option<f64>,
    pub entered_core: bool,
}

/// The four figures of Table 2 for the flown track.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FlownMetrics {
    pub distance_km: f64,
    pub flight_time_h: f64,
    pub avg_speed_kmh: f64,
    pub risk_degree: f64,
}

/// `fly --json`.
#[derive(Debug, Clone, Serialize)]
pub struct FlightReport {
    pub reached: bool,
    pub track: Vec<TrackPoint>,
    pub replans: Vec<Replan>,
    pub hazards: Vec<HazardReport>,
    pub metrics: FlownMetrics,
    /// Beyond the issue: moves flown through cells the weather in force
    /// blocks (C4/C5), when a new product closed the way and no feasible
    /// replan was left.
    pub blocked_steps: usize,
    /// Beyond the issue: why the flight ended, when it did not reach.
    pub ended: String,
}

/// The forces at the UAV, in the local east-north plane (for the console).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    pub attraction: (f64, f64),
    pub repulsion: (f64, f64),
    pub resultant: (f64, f64),
}

/// Where forecasts come from during the flight.
pub trait Forecasts {
    /// The grid of the newest product issued by `t_h` hours after take-off,
    /// valid at that time. Its endpoints are the mission's; they are not
    /// checked (the flight moves the start).
    fn grid(&self, t_h: f64) -> anyhow::Result<PlanningGrid>;
}

/// Forecasts from the mission's weather source: the synthetic source is
/// reissued at each product time (its forecast error grows with lead time,
/// so a later issue revises the weather); other sources give the product
/// valid at that time.
pub struct SourceForecasts {
    mission: Mission,
    source: std::sync::Arc<dyn WeatherSource>,
    altitude_m: f64,
}

impl SourceForecasts {
    /// Forecasts at the mission's altitude.
    pub fn new(mission: &Mission) -> anyhow::Result<SourceForecasts> {
        SourceForecasts::at_altitude(mission, mission.route.altitude_m)
    }

    /// Forecasts at another altitude.
    pub fn at_altitude(mission: &Mission, altitude_m: f64) -> anyhow::Result<SourceForecasts> {
        Ok(SourceForecasts {
            mission: mission.clone(),
            source: weather::open_at(mission, altitude_m)?,
            altitude_m,
        })
    }
}

impl Forecasts for SourceForecasts {
    fn grid(&self, t_h: f64) -> anyhow::Result<PlanningGrid> {
        let m = &self.mission;
        let t = m.route.takeoff + Duration::milliseconds((t_h * 3.6e6).round() as i64);
        let grid = match m.weather.source {
            SourceKind::Synthetic => {
                let every = m.flight.forecast_every_h;
                let issue_h = (t_h / every).floor() * every;
                let issue = m.route.takeoff + Duration::milliseconds((issue_h * 3.6e6).round() as i64);
                let src = Synthetic::issued(m.weather.seed, m.route.takeoff, issue);
                world::build_grid(m, &src, src.product_at(t), self.altitude_m, false)
            }
            SourceKind::Grib => world::build_grid(
                m,
                self.source.as_ref(),
                self.source.product_at(t),
                self.altitude_m,
                false,
            ),
        };
        grid.with_context(|| m.origin())
    }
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
    seed: u64,
    hazards: Vec<Hazard>,
    extra_forecasts: Vec<f64>,
    /// The grid of the product in force (weather only; hazards are blocked
    /// in copies made for replanning).
    grid: PlanningGrid,
    dest: usize,
    t_h: f64,
    cell: usize,
    prev_move: Option<usize>,
    mode: Mode,
    plan: Vec<usize>,
    plan_pos: usize,
    next_forecast_h: f64,
    /// Hazards the UAV has sensed (the ground station knows of them).
    known: Vec<bool>,
    /// Hazards accounted for by the current plan.
    acknowledged: Vec<bool>,
    dodging: bool,
    avoid_best_km: f64,
    avoid_since_best: usize,
    avoid_cells: Vec<usize>,
    retry_after: usize,
    steps: usize,
    track: Vec<TrackPoint>,
    replans: Vec<Replan>,
    /// Every plan flown, with when it began (the console fades old ones).
    pub plans: Vec<(f64, Vec<usize>)>,
    min_dist: Vec<Option<f64>>,
    entered: Vec<bool>,
    metrics: FlownMetrics,
    /// Moves flown into or out of a cell the weather in force blocks, when
    /// no feasible plan was left.
    blocked_steps: usize,
    end: Option<End>,
}

/// Samples per move when checking distances to hazards.
const SEGMENT_SAMPLES: usize = 8;
/// Margin (km) a move keeps outside a core beyond the core radius.
const CORE_MARGIN_KM: f64 = 2.0;

impl<'a> Flight<'a> {
    /// Plans before take-off and returns the flight on the ground at the
    /// start. Errors when the initial grid cannot be built or no feasible
    /// path exists.
    pub fn new(mission: &Mission, forecasts: &'a dyn Forecasts, events: &Events, seed: u64) -> anyhow::Result<Self> {
        let grid = forecasts.grid(0.0)?;
        let mut iiwd_params = mission.iiwd.clone();
        if mission.flight.replan_i_max > 0 {
            iiwd_params.i_max = mission.flight.replan_i_max;
        }
        let n = events.hazard.len();
        let mut extra: Vec<f64> = events.forecast_h.clone();
        extra.sort_by(f64::total_cmp);
        let mut f = Flight {
            params: mission.flight.clone(),
            forecasts,
            iiwd: Iiwd::new(mission.iiwd.clone()),
            seed,
            hazards: events.hazard.clone(),
            extra_forecasts: extra,
            dest: grid.dest,
            cell: grid.start,
            grid,
            t_h: 0.0,
            prev_move: None,
            mode: Mode::Plan,
            plan: Vec::new(),
            plan_pos: 0,
            next_forecast_h: mission.flight.forecast_every_h,
            known: vec![false; n],
            acknowledged: vec![false; n],
            dodging: false,
            avoid_best_km: f64::INFINITY,
            avoid_since_best: 0,
            avoid_cells: Vec::new(),
            retry_after: 0,
            steps: 0,
            track: Vec::new(),
            replans: Vec::new(),
            plans: Vec::new(),
            min_dist: vec![None; n],
            entered: vec![false; n],
            metrics: FlownMetrics::default(),
            blocked_steps: 0,
            end: None,
        };
        // The static plan before take-off, with the paper's I_max.
        let g = f.planning_grid(false);
        let out = f.iiwd.plan(&g, seed, &mut RunCtl::default());
        let Some(best) = out.best.filter(|b| b.eval.feasible()) else {
            anyhow::bail!("{}: no feasible path before take-off", mission.origin());
        };
        f.set_plan(best.path);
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

    pub fn hazards(&self) -> &[Hazard] {
        &self.hazards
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
        self.hazards.push(h);
        self.known.push(false);
        self.acknowledged.push(false);
        self.min_dist.push(None);
        self.entered.push(false);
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
        let (lat, lon) = self.grid.latlon(self.cell);
        let (dlat, dlon) = self.grid.latlon(self.dest);
        let to_dest = east_north(lat, lon, dlat, dlon);
        let attraction = (self.params.k_att * to_dest.0, self.params.k_att * to_dest.1);
        let mut repulsion = (0.0, 0.0);
        for &j in sensed {
            let (hl, ho) = self.hazards[j].centre(self.t_h);
            let away = east_north(hl, ho, lat, lon);
            let d = (away.0 * away.0 + away.1 * away.1).sqrt().max(1e-6);
            let mag = self.params.k_rep / (d * d);
            repulsion.0 += mag * away.0 / d;
            repulsion.1 += mag * away.1 / d;
        }
        Forces {
            attraction,
            repulsion,
            resultant: (attraction.0 + repulsion.0, attraction.1 + repulsion.1),
        }
    }

    /// Hazards that exist now and whose influence radius holds the UAV.
    fn sensed(&self) -> Vec<usize> {
        let (lat, lon) = self.grid.latlon(self.cell);
        (0..self.hazards.len())
            .filter(|&j| {
                let h = &self.hazards[j];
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
        0.5 * haversine_km(la, lo, lb, lob) + 10.0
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
        let known = self
            .hazards
            .iter()
            .zip(&self.known)
            .filter(|(h, k)| **k && h.active(self.t_h));
        for (h, _) in known {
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
        let near_hazard = (0..self.hazards.len()).any(|j| self.known[j] && self.hazards[j].active(self.t_h));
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
            let out = self.iiwd.plan(&g, seed, &mut RunCtl::default());
            iterations += out.iterations;
            found = out.best.filter(|b| b.eval.feasible());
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
            iterations,
            elapsed_ms: t0.elapsed().as_secs_f64() * 1e3,
        });
        if let Some(b) = found {
            self.set_plan(b.path);
            for j in 0..self.hazards.len() {
                self.acknowledged[j] = self.known[j] && self.hazards[j].active(self.t_h);
            }
        }
        ok
    }

    /// The move `m` from the UAV's cell: an edge of the grid, or, when the
    /// weather closed it, the move flown anyway (`raw`).
    fn flyable_move(&self, m: usize) -> Option<(Edge, bool)> {
        match self.grid.edge(self.cell, m) {
            Some(e) => Some((*e, false)),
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

    /// Whether the move `m` from the UAV's cell keeps out of every core.
    fn move_safe(&self, m: usize) -> Option<f64> {
        let (e, _) = self.flyable_move(m)?;
        let (la, lo) = self.grid.latlon(self.cell);
        let (lb, lob) = self.grid.latlon(e.to as usize);
        let mut closest = f64::INFINITY;
        for h in &self.hazards {
            for k in 0..=SEGMENT_SAMPLES {
                let w = k as f64 / SEGMENT_SAMPLES as f64;
                let t = self.t_h + w * e.time_h;
                if !h.active(t) {
                    continue;
                }
                let (hl, ho) = h.centre(t);
                let d = haversine_km(la + w * (lb - la), lo + w * (lob - lo), hl, ho) - h.core_km;
                closest = closest.min(d);
            }
        }
        (closest > CORE_MARGIN_KM).then_some(closest)
    }

    fn take_move(&mut self, m: usize) -> bool {
        let Some((e, raw)) = self.flyable_move(m) else {
            return false;
        };
        if raw {
            self.blocked_steps += 1;
        }
        let (la, lo) = self.grid.latlon(self.cell);
        let to = e.to as usize;
        let (lb, lob) = self.grid.latlon(to);
        for (j, h) in self.hazards.iter().enumerate() {
            for k in 0..=SEGMENT_SAMPLES {
                let w = k as f64 / SEGMENT_SAMPLES as f64;
                let t = self.t_h + w * e.time_h;
                if !h.active(t) {
                    continue;
                }
                let (hl, ho) = h.centre(t);
                let d = haversine_km(la + w * (lb - la), lo + w * (lob - lo), hl, ho);
                self.min_dist[j] = Some(self.min_dist[j].map_or(d, |x: f64| x.min(d)));
                if d < h.core_km {
                    self.entered[j] = true;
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
            let v = east_north(lat, lon, la, lo);
            let score = cos_between(v, f.resultant);
            if best.is_none_or(|(_, s)| score > s + 1e-12) {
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
        self.steps += 1;
        if self.retry_after > 0 {
            self.retry_after -= 1;
        }

        // A new forecast product (regular, or released early).
        let early = self.extra_forecasts.first().is_some_and(|&t| self.t_h >= t);
        if early || self.t_h >= self.next_forecast_h - 1e-9 {
            if early {
                self.extra_forecasts.remove(0);
            } else {
                while self.next_forecast_h <= self.t_h + 1e-9 {
                    self.next_forecast_h += self.params.forecast_every_h;
                }
            }
            match self.forecasts.grid(self.t_h) {
                Ok(g) => {
                    self.grid = g;
                    if self.mode == Mode::Plan {
                        self.replan(Reason::Forecast);
                    }
                }
                Err(e) => {
                    self.end = Some(End::Abandoned(format!("forecast at {:.2} h: {e:#}", self.t_h)));
                    return false;
                }
            }
        }

        let sensed = self.sensed();
        for &j in &sensed {
            self.known[j] = true;
        }
        let new_hazard = sensed.iter().any(|&j| !self.acknowledged[j]);
        if self.mode == Mode::Plan {
            if new_hazard {
                self.enter_avoid();
            } else if self.dodging && sensed.is_empty() && self.retry_after == 0 {
                self.dodging = false;
                if !self.replan(Reason::HazardClear) {
                    self.retry_after = 3;
                }
            }
        }
        if self.mode == Mode::Plan {
            let next = self.plan.get(self.plan_pos + 1).copied();
            let m = next.and_then(|n| self.grid.move_between(self.cell, n));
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
                    self.retry_after = 3;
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
            self.retry_after = 3;
        }
        // With nothing sensed this is the attraction alone.
        let forces = self.forces_from(&sensed);
        if !sensed.is_empty() && self.retry_after == 0 {
            let rep = forces.repulsion;
            let att = forces.attraction;
            let request = rep.0 * att.0 + rep.1 * att.1 > 0.0;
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
                self.retry_after = 3;
            }
        }
        match self.field_move(&forces) {
            Some((m, _)) => {
                self.take_move(m);
                let d = self.grid.dist_to_dest(self.cell);
                if d < self.avoid_best_km - 1e-9 {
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

    /// Flies to the end.
    pub fn run(mut self) -> FlightReport {
        while self.step() {}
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
                .enumerate()
                .map(|(j, h)| HazardReport {
                    name: h.name.clone(),
                    lat: h.lat,
                    lon: h.lon,
                    radius_km: h.radius_km,
                    core_km: h.core_km,
                    min_distance_km: self.min_dist[j],
                    entered_core: self.entered[j],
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

/// The vector (east, north) in km from one point to another, in the local
/// plane at their mid latitude.
pub fn east_north(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> (f64, f64) {
    let mid = (0.5 * (lat1 + lat2)).to_radians();
    (
        (lon2 - lon1).to_radians() * mid.cos() * EARTH_RADIUS_KM,
        (lat2 - lat1).to_radians() * EARTH_RADIUS_KM,
    )
}

fn cos_between(a: (f64, f64), b: (f64, f64)) -> f64 {
    let na = (a.0 * a.0 + a.1 * a.1).sqrt();
    let nb = (b.0 * b.0 + b.1 * b.1).sqrt();
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    (a.0 * b.0 + a.1 * b.1) / (na * nb)
}
