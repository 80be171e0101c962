//! The candidate moves of a walker on the time-dependent graph, listed once
//! for the 4D/3D IIWD's drops, ACO's ants and GA's walks.
//!
//! A walker carries its clock ([`At4`]): from (cell, level) at time t,
//! having arrived by `prev` with `changes` level changes and `dist_km`
//! flown, a move m to level l2 is a candidate when
//!
//! 1. it keeps the turn limit C2 after `prev` and C1 (at least p_min long),
//! 2. it leads to a cell the walker has not visited (the aim's cell may be
//!    entered, and then only at the aim's level and with the aim's outgoing
//!    move within the turn limit),
//! 3. l2 is the same level or one up or down, within the change limit,
//! 4. the range test the caller gives passes (length flown + the move +
//!    what it says is still to fly <= L_max), and
//! 5. it is a move at the walker's departure time ([`TimeGraph::arrive`]:
//!    ground speed, horizon, feasibility windows),
//!
//! and the caller's weight of it is finite and positive. The moves come in
//! move order, then level order, so a run draws the same with the same seed.

use super::graph::TimeGraph;
use super::optimal4d::ToGo4;
use crate::planner::iwd;
use crate::planner::walk::Excluded;

/// A walker on the graph: where, when, and what it has flown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct At4 {
    pub cell: usize,
    pub level: usize,
    /// Hours after take-off.
    pub t: f64,
    /// The move that reached the cell (`None` at the start).
    pub prev: Option<usize>,
    /// Level changes so far.
    pub changes: usize,
    /// Length flown so far (km).
    pub dist_km: f64,
}

impl At4 {
    /// A walker at the graph's start at its departure time.
    pub fn start(g: &TimeGraph) -> At4 {
        At4 {
            cell: g.start,
            level: g.spec.start_level,
            t: g.spec.depart_h,
            prev: None,
            changes: 0,
            dist_km: 0.0,
        }
    }

    /// The walker after flying `mv`.
    pub fn after(&self, mv: &Move4) -> At4 {
        At4 {
            cell: mv.to,
            level: mv.l2,
            t: mv.t2,
            prev: Some(mv.m),
            changes: self.changes + usize::from(mv.l2 != self.level),
            dist_km: self.dist_km + mv.dist_km,
        }
    }
}

/// Where a walk heads: the cell it may enter though the walk marks it, the
/// level it must reach it at, and the move that must follow it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aim {
    pub cell: usize,
    pub level: Option<usize>,
    pub out: Option<usize>,
}

impl Aim {
    /// The destination, at any level.
    pub fn dest(g: &TimeGraph) -> Aim {
        Aim {
            cell: g.dest,
            level: None,
            out: None,
        }
    }
}

/// One candidate move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move4 {
    pub m: usize,
    pub to: usize,
    pub l2: usize,
    /// Arrival (hours after take-off).
    pub t2: f64,
    /// The move's time (hours; at least 1e-12).
    pub dt: f64,
    /// The move's length (km).
    pub dist_km: f64,
    /// h of formula (17) at the risk of the cell reached, at the level
    /// reached and the move's arrival time.
    pub h_km: f64,
}

impl Move4 {
    /// The move's effective ground speed: its length over its exact time
    /// (the climb included).
    pub fn ground_kmh(&self) -> f64 {
        self.dist_km / self.dt
    }
}

impl TimeGraph {
    /// Index of the state (cell, level, incoming move) in a [`ToGo4`].
    #[inline]
    pub fn state(&self, cell: usize, l: usize, m: usize) -> usize {
        (cell * self.n_levels() + l) * self.n_moves + m
    }

    /// A bound to go at the walker's state (at the start: `at_start`).
    pub fn go_at(&self, go: &ToGo4, at: &At4) -> f64 {
        match at.prev {
            None => go.at_start,
            Some(m) => go.per_state[self.state(at.cell, at.level, m)],
        }
    }

    /// A bound to go after a move (0 at the destination).
    pub fn go_after(&self, go: &ToGo4, mv: &Move4) -> f64 {
        if mv.to == self.dest {
            0.0
        } else {
            go.per_state[self.state(mv.to, mv.l2, mv.m)]
        }
    }

    /// The candidate moves of the walker at `at` (rules 1-5 above), each
    /// with the weight `weight` gives it, into `out` (cleared first).
    /// `visited(cell)`: the walker has been there; `rest(to, l2, m)`: the
    /// length the range test counts after the move (`None`: no range test).
    /// What ruled moves out says the walker's fate when `out` is empty.
    pub fn candidates(
        &self,
        at: &At4,
        aim: Aim,
        visited: impl Fn(usize) -> bool,
        rest: impl Fn(usize, usize, usize) -> Option<f64>,
        mut weight: impl FnMut(&Move4) -> f64,
        out: &mut Vec<(Move4, f64)>,
    ) -> Excluded {
        out.clear();
        let mut ex = Excluded::default();
        for m in 0..self.n_moves {
            if !self.turn_ok(at.prev, m) || !self.long_enough(at.cell, m) {
                continue;
            }
            let Some(to) = self.step(at.cell, m) else { continue };
            if to == aim.cell {
                if aim.out.is_some_and(|o| !self.turn_ok(Some(m), o)) {
                    continue;
                }
            } else if visited(to) {
                ex.by_visit = true;
                continue;
            }
            let dist_km = self.dist_km(at.cell, m);
            let d2 = at.dist_km + dist_km;
            for l2 in self.level_options(at.level) {
                if at.changes + usize::from(l2 != at.level) > self.spec.max_changes {
                    continue;
                }
                if to == aim.cell && aim.level.is_some_and(|l| l != l2) {
                    continue;
                }
                if rest(to, l2, m).is_some_and(|r| d2 + r > self.l_max_km) {
                    ex.by_range = true;
                    continue;
                }
                let Some(t2) = self.arrive(at.level, at.cell, m, l2, at.t) else {
                    continue;
                };
                let mv = Move4 {
                    m,
                    to,
                    l2,
                    t2,
                    dt: (t2 - at.t).max(1e-12),
                    dist_km,
                    h_km: iwd::difficulty(dist_km, self.risk_at(l2, to, t2)),
                };
                let w = weight(&mv);
                if w.is_finite() && w > 0.0 {
                    out.push((mv, w));
                }
            }
        }
        ex
    }
}
