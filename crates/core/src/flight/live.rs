//! Live flight: the simulated UAV replaced by a real vehicle.
//!
//! The flight no longer moves itself ([`Flight::step`]); the caller reports
//! where the vehicle is: its cell on the grid in force, the incoming move
//! nearest its heading ([`crate::grid::vehicle::incoming_move`]) and the time
//! since take-off. [`Flight::observe`] takes such a fix and replans for the
//! same reasons as the simulation (a new product, a hazard sensed and then
//! passed or cleared, the replan request of formulas 25-27, a stall), and
//! also when the vehicle is not on the plan in force (it joined the flight
//! elsewhere, or left the plan). Every replan starts from the vehicle's
//! cell with its incoming move, so the new plan's first move honours the
//! turn limit as the vehicle flies ([`Flight::replan_from`]).
//!
//! The potential field cannot steer a real vehicle: while the vehicle
//! senses a hazard the flight is in avoid mode, shows the forces, and asks
//! for a replan by the paper's rule or when the vehicle stalls; the
//! operator uploads the new plan (`u`).

use super::{Flight, Mode, RETRY_AFTER_STEPS, Reason, TIME_EPS_H, TrackPoint, distances_along};
use crate::grid::haversine_km;

/// Grid rows or columns a vehicle may be from the plan and still fly it (a
/// smoothed route cuts the grid path's corners through the neighbouring
/// cells).
const ON_PLAN_CELLS: usize = 1;

impl Flight<'_> {
    /// The move the UAV arrived with (a live flight: the one nearest the
    /// vehicle's heading).
    pub fn incoming(&self) -> Option<usize> {
        self.prev_move
    }

    /// Puts the UAV at `cell`, arrived with the move `incoming` (None: no
    /// known direction), at `t_h` hours after take-off (never earlier than
    /// the flight's time), and replans from there. Returns whether a
    /// feasible plan was found (if not, the old plan stays).
    pub fn replan_from(&mut self, cell: usize, incoming: Option<usize>, t_h: f64, reason: Reason) -> bool {
        self.relocate(cell, None, incoming, t_h);
        self.replan(reason)
    }

    /// The vehicle joins a live flight at `cell`, arrived with `incoming`,
    /// at `t_h` (its first fix, after the take-off plan): the UAV is put
    /// there without flying there, so the track starts at the vehicle and
    /// nothing before counts as flown. Then [`Flight::observe`] as for any
    /// fix (which replans when the vehicle is not on the plan).
    pub fn join(&mut self, cell: usize, at: Option<(f64, f64)>, incoming: Option<usize>, t_h: f64) -> Option<Reason> {
        if cell >= self.grid.n_cells() {
            return None;
        }
        self.relocate(cell, at, incoming, t_h);
        self.metrics = super::FlownMetrics::default();
        for t in &mut self.hazards {
            t.closest_km = None;
            t.entered_core = false;
        }
        if let Some(mut last) = self.track.last().copied() {
            if let Some((lat, lon)) = at {
                (last.lat, last.lon) = (lat, lon);
            }
            self.track = vec![last];
        }
        self.observe(cell, at, incoming, t_h)
    }

    /// A fix of the vehicle in a live flight: it is at `cell` (at the
    /// position `at`, if given, else the cell's centre), arrived with
    /// `incoming`, at `t_h` hours after take-off. The track and the distance
    /// flown follow the positions where the cell changed. Moves the flight there
    /// and replans when due (see the module). Returns the reason of the
    /// replan it made, if any. Nothing once the flight has ended.
    pub fn observe(
        &mut self,
        cell: usize,
        at: Option<(f64, f64)>,
        incoming: Option<usize>,
        t_h: f64,
    ) -> Option<Reason> {
        if self.end.is_some() || cell >= self.grid.n_cells() {
            return None;
        }
        let moved = self.relocate(cell, at, incoming, t_h);
        if self.cell == self.dest {
            self.end = Some(super::End::Reached);
            return None;
        }
        if moved {
            self.steps += 1;
            self.retry_after = self.retry_after.saturating_sub(1);
        }
        let mut made = None;
        if self.forecast_due() {
            match self.forecasts.grid(self.t_h, self.issue_h) {
                Ok(g) => {
                    self.grid = g;
                    self.reference_time = self.forecasts.reference_time(self.issue_h);
                    if self.mode == Mode::Plan {
                        self.live_replan(Reason::Forecast, &mut made);
                    }
                }
                Err(e) => {
                    self.end = Some(super::End::Abandoned(format!("forecast at {:.2} h: {e}", self.t_h)));
                    return None;
                }
            }
        }

        let sensed = self.sensed();
        for &j in &sensed {
            self.hazards[j].known = true;
        }
        let new_hazard = sensed.iter().any(|&j| !self.hazards[j].acknowledged);
        if self.mode == Mode::Avoid && moved {
            self.avoid_progress();
        }
        let can_ask = made.is_none() && self.retry_after == 0;
        if new_hazard && made.is_none() {
            // The field cannot steer the vehicle: plan round the hazard now.
            self.dodging = true;
            if !self.live_replan(Reason::Hazard, &mut made) && self.mode == Mode::Plan {
                self.enter_avoid();
            }
            return made;
        }
        if !can_ask {
            return made;
        }
        match self.mode {
            Mode::Plan => {
                if self.dodging && sensed.is_empty() {
                    self.dodging = false;
                    self.live_replan(Reason::HazardClear, &mut made);
                } else if !self.on_plan() {
                    self.live_replan(Reason::OffPlan, &mut made);
                } else if !self.next_move_open() {
                    self.live_replan(Reason::Stalled, &mut made);
                }
            }
            Mode::Avoid => {
                let revisited = self.avoid_cells[..self.avoid_cells.len().saturating_sub(1)].contains(&self.cell);
                let reason = if sensed.is_empty() {
                    Some(Reason::HazardClear)
                } else if self.forces_from(&sensed).replan_requested() {
                    Some(Reason::ReplanRequest)
                } else if revisited || self.avoid_since_best >= self.params.stall_steps {
                    Some(Reason::Stalled)
                } else {
                    None
                };
                if let Some(r) = reason
                    && self.live_replan(r, &mut made)
                {
                    self.mode = Mode::Plan;
                    self.dodging = r != Reason::HazardClear;
                }
            }
        }
        made
    }

    /// A replan in a live flight; a failed one waits a few fixes before
    /// the next. Notes the reason in `made`.
    fn live_replan(&mut self, reason: Reason, made: &mut Option<Reason>) -> bool {
        *made = Some(reason);
        let ok = self.replan(reason);
        if ok {
            self.mode = Mode::Plan;
        } else {
            self.retry_after = RETRY_AFTER_STEPS;
        }
        ok
    }

    /// Progress toward the destination while in avoid mode, after a move.
    fn avoid_progress(&mut self) {
        let d = self.grid.dist_to_dest(self.cell);
        if d < self.avoid_best_km - super::PROGRESS_EPS_KM {
            self.avoid_best_km = d;
            self.avoid_since_best = 0;
        } else {
            self.avoid_since_best += 1;
        }
        self.avoid_cells.push(self.cell);
    }

    /// Whether a new forecast product is due now (regular, or released
    /// early); consumes it and sets the issue in force: a regular product
    /// is the one issued by now, one released early the next one due (so
    /// its reference time is the new product's). For [`Flight::step`] and
    /// the live flight alike.
    pub(super) fn forecast_due(&mut self) -> bool {
        let every = self.params.forecast_every_h;
        let early = self.extra_forecasts.first().is_some_and(|&t| self.t_h >= t);
        if early {
            self.extra_forecasts.remove(0);
            self.issue_h += every;
            return true;
        }
        if self.t_h >= self.next_forecast_h - TIME_EPS_H {
            while self.next_forecast_h <= self.t_h + TIME_EPS_H {
                self.next_forecast_h += every;
            }
            self.issue_h = self.issue_h.max(((self.t_h + TIME_EPS_H) / every).floor() * every);
            return true;
        }
        false
    }

    /// Moves the UAV to `cell` (the track, the metrics and the closest
    /// approaches to hazards follow, along the straight line between the
    /// two cells' centres) and onto the plan where it can. Returns whether
    /// the cell changed.
    fn relocate(&mut self, cell: usize, at: Option<(f64, f64)>, incoming: Option<usize>, t_h: f64) -> bool {
        let t_h = if t_h.is_finite() { t_h.max(self.t_h) } else { self.t_h };
        let dt_h = t_h - self.t_h;
        let moved = cell != self.cell;
        if moved {
            // From where the UAV was last put (its last track point) to
            // where it is now (the fix, else the cell's centre).
            let a = self
                .track
                .last()
                .map_or_else(|| self.grid.latlon(self.cell), |p| (p.lat, p.lon));
            let (lb, lob) = at.unwrap_or_else(|| self.grid.latlon(cell));
            for t in &mut self.hazards {
                for d in distances_along(a, (lb, lob), self.t_h, dt_h, &t.hazard) {
                    t.closest_km = Some(t.closest_km.map_or(d, |x: f64| x.min(d)));
                    if d < t.hazard.core_km {
                        t.entered_core = true;
                    }
                }
            }
            self.metrics.distance_km += haversine_km(a.0, a.1, lb, lob);
            let r = self.grid.cells[cell].risk;
            if r.is_finite() {
                self.metrics.risk_degree += r;
            }
            self.cell = cell;
            self.track.push(TrackPoint {
                t_h,
                lat: lb,
                lon: lob,
                mode: self.mode,
            });
        }
        // Time flies whether or not the cell changed.
        self.metrics.flight_time_h += dt_h;
        self.t_h = t_h;
        self.prev_move = incoming;
        // Onto the plan: the first of its cells from here on that the UAV
        // is in, else the nearest one within reach.
        let rest = &self.plan[self.plan_pos.min(self.plan.len())..];
        if let Some(k) = rest.iter().position(|&c| c == cell) {
            self.plan_pos += k;
        } else if let Some((k, _)) = rest
            .iter()
            .enumerate()
            .map(|(k, &c)| (k, self.cells_apart(c, cell)))
            .filter(|&(_, d)| d <= ON_PLAN_CELLS)
            .min_by_key(|&(k, d)| (d, k))
        {
            self.plan_pos += k;
        }
        moved
    }

    /// Rows or columns between two cells, whichever is more.
    fn cells_apart(&self, a: usize, b: usize) -> usize {
        let ((ra, ca), (rb, cb)) = (self.grid.rc(a), self.grid.rc(b));
        ra.abs_diff(rb).max(ca.abs_diff(cb))
    }

    /// Whether the UAV is on the rest of the plan or next to it.
    fn on_plan(&self) -> bool {
        self.plan
            .get(self.plan_pos)
            .is_some_and(|&c| self.cells_apart(c, self.cell) <= ON_PLAN_CELLS)
            && self.plan.len() > self.plan_pos + 1
    }

    /// Whether the plan's next move from the UAV's cell is open: within the
    /// turn limit, clear of every core, into a cell the weather allows. A
    /// UAV next to the plan (not in its cell) is not judged here.
    fn next_move_open(&self) -> bool {
        if self.plan.get(self.plan_pos) != Some(&self.cell) {
            return true;
        }
        let next = self.plan.get(self.plan_pos + 1).copied();
        match next.and_then(|n| self.grid.move_between(self.cell, n)) {
            Some(m) => self.grid.turn_ok(self.prev_move, m) && self.move_safe(m).is_some() && self.target_open(m),
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::flight::{Events, Hazard, SourceForecasts};
    use crate::mission::Mission;

    fn mission() -> Mission {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/kmg-dlc.toml");
        match Mission::load(&p) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        }
    }

    /// A cell well inside the grid, off the take-off plan.
    fn off_plan_cell(f: &Flight<'_>) -> usize {
        let g = f.grid();
        let plan = f.remaining_plan().to_vec();
        (0..g.n_cells())
            .filter(|&c| {
                let (r, col) = g.rc(c);
                r > 2 && r + 3 < g.rows && col > 2 && col + 3 < g.cols && g.cells[c].blocked.is_none()
            })
            .filter(|&c| plan.iter().all(|&p| f.cells_apart(p, c) > 3))
            .find(|&c| f.grid().dist_to_dest(c) > 300.0)
            .expect("a free cell off the plan")
    }

    #[test]
    fn a_replan_from_a_cell_starts_there_and_honours_the_turn_limit_from_the_incoming_move() {
        let m = mission();
        let fc = SourceForecasts::new(&m).expect("weather");
        let mut f = Flight::new(&m, &fc, &Events::default(), 1).expect("take-off plan");
        let cell = off_plan_cell(&f);
        let n = f.grid().n_moves();
        let mut tried = 0;
        for incoming in 0..n {
            let g = f.grid().clone();
            if !f.replan_from(cell, Some(incoming), 0.5, Reason::OffPlan) {
                continue;
            }
            tried += 1;
            let plan = f.remaining_plan();
            assert_eq!(plan[0], cell, "incoming {incoming}");
            assert_eq!(f.cell(), cell);
            let first = g.move_between(plan[0], plan[1]).expect("a grid move");
            assert!(
                g.turn_ok(Some(incoming), first),
                "incoming {incoming}: first move {first} breaks the turn limit"
            );
            let r = f.replans().last().expect("a replan");
            let (lat, lon) = g.latlon(cell);
            assert_eq!((r.lat, r.lon, r.reason), (lat, lon, Reason::OffPlan));
            assert!((r.t_h - 0.5).abs() < 1e-12);
        }
        // Most headings leave a way to the destination.
        assert!(tried * 2 >= n, "only {tried} of {n} headings found a plan");
    }

    #[test]
    fn fixes_move_the_flight_and_a_vehicle_off_the_plan_is_replanned_from_its_cell() {
        let m = mission();
        let fc = SourceForecasts::new(&m).expect("weather");
        let mut f = Flight::new(&m, &fc, &Events::default(), 1).expect("take-off plan");
        let plan = f.remaining_plan().to_vec();
        // On the plan: no replan, the plan advances.
        let g = f.grid().clone();
        let m1 = g.move_between(plan[0], plan[1]);
        assert_eq!(f.observe(plan[1], None, m1, 0.1), None);
        assert_eq!(f.cell(), plan[1]);
        assert_eq!(f.remaining_plan()[0], plan[1]);
        assert_eq!(f.track().len(), 2);
        // The same fix again changes nothing; in the same cell later, only
        // the time flown grows.
        assert_eq!(f.observe(plan[1], None, m1, 0.1), None);
        assert_eq!(f.track().len(), 2);
        assert_eq!(f.observe(plan[1], None, m1, 0.15), None);
        assert_eq!(f.track().len(), 2);
        assert!((f.report().metrics.flight_time_h - 0.15).abs() < 1e-12);
        // Far off the plan: replanned from there.
        let cell = off_plan_cell(&f);
        assert_eq!(f.observe(cell, None, None, 0.2), Some(Reason::OffPlan));
        assert_eq!(f.remaining_plan()[0], cell);
        assert!(f.report().metrics.distance_km > 0.0);
        // A new product at its hour replans (as the simulation does).
        let at = m.flight.forecast_every_h + 0.01;
        let next = f.remaining_plan()[1];
        let mv = g.move_between(cell, next);
        assert_eq!(f.observe(next, None, mv, at), Some(Reason::Forecast));
        assert_eq!(f.remaining_plan()[0], next);
    }

    #[test]
    fn the_vehicle_joins_where_it_is_without_flying_there() {
        let m = mission();
        let fc = SourceForecasts::new(&m).expect("weather");
        let mut f = Flight::new(&m, &fc, &Events::default(), 1).expect("take-off plan");
        let cell = off_plan_cell(&f);
        assert_eq!(f.join(cell, None, None, 0.0), Some(Reason::OffPlan));
        assert_eq!(f.cell(), cell);
        assert_eq!(f.track().len(), 1, "the track starts at the vehicle");
        assert_eq!((f.track()[0].lat, f.track()[0].lon), f.grid().latlon(cell));
        assert_eq!(f.report().metrics.distance_km, 0.0);
        assert_eq!(f.remaining_plan()[0], cell);
    }

    #[test]
    fn the_distance_flown_follows_the_fixes_positions() {
        let m = mission();
        let fc = SourceForecasts::new(&m).expect("weather");
        let mut f = Flight::new(&m, &fc, &Events::default(), 1).expect("take-off plan");
        let cell = off_plan_cell(&f);
        let g = f.grid().clone();
        let (lat, lon) = g.latlon(cell);
        // Joined a little off the cell's centre: the track starts there.
        let p0 = (lat + 0.05, lon - 0.05);
        f.join(cell, Some(p0), None, 0.0);
        assert_eq!((f.track()[0].lat, f.track()[0].lon), p0);
        // Into the next cell east, just past its edge.
        let east = cell + 1;
        let p1 = (lat + 0.05, lon + g.lon[1] - g.lon[0] - 0.1);
        assert_eq!(g.nearest_cell(p1.0, p1.1), Some(east));
        f.observe(east, Some(p1), None, 0.5);
        let flown = f.report().metrics.distance_km;
        let want = haversine_km(p0.0, p0.1, p1.0, p1.1);
        assert!(
            (flown - want).abs() < 1e-9,
            "{flown} km flown, {want} km between the fixes"
        );
        let (cl, co) = g.latlon(east);
        assert!(want < haversine_km(lat, lon, cl, co), "less than centre to centre");
        assert_eq!((f.track()[1].lat, f.track()[1].lon), p1);
    }

    #[test]
    fn a_hazard_sensed_by_the_vehicle_asks_for_a_replan_that_avoids_it() {
        let m = mission();
        let fc = SourceForecasts::new(&m).expect("weather");
        let mut f = Flight::new(&m, &fc, &Events::default(), 1).expect("take-off plan");
        let plan = f.remaining_plan().to_vec();
        let g = f.grid().clone();
        // A hazard on the plan a third of the way, sensed from its start.
        let k = plan.len() / 3;
        let (hl, ho) = g.latlon(plan[k]);
        let (sl, so) = g.latlon(plan[0]);
        let d = haversine_km(sl, so, hl, ho);
        f.add_hazard(Hazard {
            name: "test".into(),
            lat: hl,
            lon: ho,
            radius_km: d + 50.0,
            core_km: (d / 3.0).min(80.0),
            appears_h: 0.0,
            lasts_h: None,
            drift_kmh: None,
        });
        // Sensed at the first fix: replanned from the vehicle's cell at once,
        // round the core.
        let m1 = g.move_between(plan[0], plan[1]);
        assert_eq!(f.observe(plan[1], None, m1, 0.05), Some(Reason::Hazard));
        assert_eq!(f.mode(), Mode::Plan);
        let new = f.remaining_plan().to_vec();
        assert_eq!(new[0], plan[1]);
        assert_ne!(new, plan[1..].to_vec());
        let core = (d / 3.0).min(80.0);
        for &c in &new[1..] {
            let (la, lo) = g.latlon(c);
            assert!(haversine_km(la, lo, hl, ho) > core, "the new plan crosses the core");
        }
        // The same hazard is not a new one at the next fix.
        let m2 = g.move_between(new[0], new[1]);
        assert_ne!(f.observe(new[1], None, m2, 0.1), Some(Reason::Hazard));
    }
}
