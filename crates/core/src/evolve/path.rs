//! Paths in time and level, and their exact evaluation on a [`TimeGraph`].
//!
//! A 4D path is a sequence of (cell, level) from the start (at the start
//! level) to the destination (at any level); its times follow from the
//! graph: the aircraft departs at the graph's departure time and flies each
//! move on arrival, never waiting. The evaluation is independent of the
//! planners' searches: it recomputes every move from the graph's tables and
//! reports C1-C5 as the static evaluation does, with C4 and C5 read as the
//! feasibility windows, plus what a window break cost.

use crate::grid::{Constraints, Evaluation, Metrics};
use crate::meteo::Infeasible;

use super::graph::TimeGraph;

pub use crate::planner::Point4;

/// A path's metrics and constraints on the time-dependent graph.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Eval4 {
    /// Distance, flight time (arrival minus departure), average speed and
    /// the risk degree (each point's risk at its arrival time, the start's
    /// left out).
    pub metrics: Metrics,
    /// C1-C3 as in the static evaluation; C4 (icing) and C5 (convection)
    /// hold when no move crosses a window closed by icing or convection.
    pub constraints: Constraints,
    /// From the start (at the start level) to the destination by moves of
    /// the move set, one level step at most per move, no cell twice, a
    /// positive ground speed throughout, within the horizon, and no window
    /// closed by missing data or a hazard.
    pub connected: bool,
    /// Moves flown through a closed window (for any reason).
    pub window_breaks: usize,
    /// Level changes made.
    pub level_changes: usize,
    /// Whether the level changes are within the limit.
    pub within_changes: bool,
    /// Arrival at the last point reached, hours after take-off.
    pub arrival_h: f64,
}

impl Eval4 {
    /// Every rule holds: connected, C1-C5, the windows and the change limit.
    pub fn feasible(&self) -> bool {
        self.connected && self.constraints.all() && self.window_breaks == 0 && self.within_changes
    }

    /// The static evaluation's shape (for the planner trait and reports):
    /// window breaks and the change limit count against `connected`.
    pub fn as_evaluation(&self) -> Evaluation {
        Evaluation {
            metrics: self.metrics,
            constraints: self.constraints,
            connected: self.connected && self.window_breaks == 0 && self.within_changes,
        }
    }
}

/// Evaluates the path of (cell, level) pairs: its points with their times
/// (as far as the aircraft gets) and its evaluation.
pub fn evaluate(g: &TimeGraph, path: &[(usize, usize)]) -> (Vec<Point4>, Eval4) {
    let mut ev = Eval4 {
        constraints: Constraints {
            min_step: true,
            max_turn: true,
            max_range: true,
            icing: true,
            convection: true,
        },
        connected: path.len() >= 2,
        within_changes: true,
        ..Eval4::default()
    };
    let depart = g.spec.depart_h;
    let mut points = Vec::with_capacity(path.len());
    let Some(&(first, first_level)) = path.first() else {
        ev.connected = false;
        return (points, ev);
    };
    if first != g.start || first_level != g.spec.start_level || path.last().map(|p| p.0) != Some(g.dest) {
        ev.connected = false;
    }
    let n_cells = g.n_cells();
    if path.iter().any(|&(c, l)| c >= n_cells || l >= g.n_levels()) {
        ev.connected = false;
        return (points, ev);
    }
    let mut seen = vec![false; n_cells];
    seen[first] = true;
    points.push(Point4 {
        cell: first,
        level: first_level,
        t_h: depart,
    });
    let (mut t, mut dist, mut risk) = (depart, 0.0, 0.0);
    let mut prev_move = None;
    for w in path.windows(2) {
        let ((a, la), (b, lb)) = (w[0], w[1]);
        let Some(m) = g.move_between(a, b) else {
            ev.connected = false;
            break;
        };
        if la.abs_diff(lb) > 1 {
            ev.connected = false;
            break;
        }
        if seen[b] {
            ev.connected = false;
        }
        seen[b] = true;
        if la != lb {
            ev.level_changes += 1;
        }
        if !g.long_enough(a, m) {
            ev.constraints.min_step = false;
        }
        if !g.turn_ok(prev_move, m) {
            ev.constraints.max_turn = false;
        }
        prev_move = Some(m);
        let Some(arr) = g.arrive_ignoring_windows(la, a, m, lb, t) else {
            // The ground speed is not positive on the way, or the flight
            // runs past the horizon: the aircraft gets no further.
            ev.connected = false;
            break;
        };
        if !g.move_free(la, lb, a, b, t, arr) {
            ev.window_breaks += 1;
            match g.move_blocked_by(la, lb, a, b, t, arr) {
                Some(Infeasible::Icing) => ev.constraints.icing = false,
                Some(Infeasible::Convection) => ev.constraints.convection = false,
                Some(Infeasible::IcingAndConvection) => {
                    ev.constraints.icing = false;
                    ev.constraints.convection = false;
                }
                _ => ev.connected = false,
            }
        }
        dist += g.dist_km(a, m);
        risk += g.risk_at(lb, b, arr);
        t = arr;
        points.push(Point4 {
            cell: b,
            level: lb,
            t_h: t,
        });
    }
    ev.within_changes = ev.level_changes <= g.spec.max_changes;
    ev.constraints.max_range = dist <= g.l_max_km;
    let time = t - depart;
    ev.arrival_h = t;
    ev.metrics = Metrics {
        distance_km: dist,
        flight_time_h: time,
        avg_speed_kmh: if time > 0.0 { dist / time } else { 0.0 },
        risk_degree: risk,
    };
    (points, ev)
}

/// Evaluates a path of cells flown at one level.
pub fn evaluate_at_level(g: &TimeGraph, cells: &[usize], level: usize) -> (Vec<Point4>, Eval4) {
    let path: Vec<(usize, usize)> = cells.iter().map(|&c| (c, level)).collect();
    evaluate(g, &path)
}

/// A path with its times and evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan4 {
    /// (cell, level) from the start to the destination.
    pub path: Vec<(usize, usize)>,
    /// The points as flown (as far as the aircraft gets).
    pub points: Vec<Point4>,
    pub eval: Eval4,
}

impl Plan4 {
    /// A path of (cell, level) evaluated on `g`.
    pub fn of(g: &TimeGraph, path: Vec<(usize, usize)>) -> Plan4 {
        let (points, eval) = evaluate(g, &path);
        Plan4 { path, points, eval }
    }

    /// The plan as the planner contract reports it, found at `iteration`.
    pub fn found(&self, iteration: usize) -> crate::planner::Found {
        crate::planner::Found {
            path: self.cells(),
            eval: self.eval.as_evaluation(),
            iteration,
            timing: Some(self.points.clone()),
        }
    }

    /// The path's cells.
    pub fn cells(&self) -> Vec<usize> {
        self.path.iter().map(|p| p.0).collect()
    }
}
