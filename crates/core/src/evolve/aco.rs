//! ACO on the time-dependent graph ([`TimeGraph`]): evolving weather, flight
//! levels, or both.
//!
//! The MAX-MIN ant system's one loop ([`crate::planner::aco::colony`]) with
//! the same parameters, on the graph IIWD's 4D drops flow on
//! ([`super::iiwd`]), the moves listed by the one candidate listing
//! ([`super::moves`]). What the graph adds:
//!
//! - An ant carries its clock: it leaves the start at the departure time and
//!   each move takes its exact time at the ant's departure from its cell
//!   ([`TimeGraph::arrive`]); a move is a candidate only when it is a move
//!   at that time (ground speed, horizon, feasibility windows), within the
//!   turn limit, to a cell the ant has not visited, within the change limit,
//!   and with the destination still in range by the least length to go.
//! - Pheromone lies on the edges of the level graph: (cell, level, move,
//!   level reached).
//! - P ~ tau^alpha * eta^beta * goal with the static ACO's eta
//!   ([`aco::eta`]) = 1 / (h / vg): h of formula (17) at the risk of the
//!   destination cell at the level reached and the move's arrival time, vg
//!   the move's effective ground speed (its length over its exact time, the
//!   climb included), so eta = 1 / ([1 + exp(-1/D)] times the move's time);
//!   and the goal term of IIWD's 4D drops: along the least time to go
//!   (`goal = path`, `goal_bound = time`, the default: the 4D optimum's
//!   exact bound) or the least length to go (`goal_bound = length`, as the
//!   static ACO: no reading of the optimum's bound), the great-circle
//!   decrease per km (`great-circle`), or 1 (`none`).
//! - Evaporation, the best ant's deposit q * T_lb / T (T its flight time;
//!   T_lb the least time to go at the start, or with `goal_bound = length`
//!   the least length to go over the graph's fastest ground speed, so that
//!   variant reads no time bound at all) and the bounds [tau_min, tau_max]
//!   as in the static ACO.

use rand_chacha::ChaCha8Rng;

use super::graph::TimeGraph;
use super::iiwd::{Run4, goal_along, goal_bound_label};
use super::moves::{Aim, At4, Move4};
use super::path::evaluate;
use crate::evolve::optimal4d::{self, ToGo4, Weight};
use crate::grid::haversine_km;
use crate::mission::{AcoParams, Deposit, GoalBound, GoalMeasure};
use crate::planner::aco::{self, Ant, AntGraph, colony};
use crate::planner::walk::{Fate, Visited, roulette};
use crate::planner::{Found, Outcome, RunCtl};

/// ACO on a [`TimeGraph`].
pub struct Aco4 {
    pub params: AcoParams,
}

impl Aco4 {
    pub fn new(params: AcoParams) -> Aco4 {
        Aco4 { params }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        let dep = match p.deposit {
            Deposit::IterationBest => "iteration-best",
            Deposit::BestSoFar => "best-so-far",
        };
        let goal = match p.goal {
            GoalMeasure::Path => format!("{} beta {}", goal_bound_label(p.goal_bound), p.goal_beta),
            GoalMeasure::GreatCircle => format!("great-circle goal beta {}", p.goal_beta),
            GoalMeasure::None => "no goal term".into(),
        };
        format!(
            "4d, {} ants, alpha {}, beta {} on 1/(h/vg), {goal}, rho {}, {dep} deposit",
            p.n_ants, p.alpha, p.beta, p.rho
        )
    }

    /// Pheromone index of the move from (cell, l1) by m to l2.
    fn edge(g: &TimeGraph, l1: usize, cell: usize, m: usize, l2: usize) -> usize {
        let dl = l2 + 1 - l1; // 0 down, 1 level, 2 up
        ((l1 * g.n_cells() + cell) * g.n_moves + m) * 3 + dl
    }

    /// Runs on `g` with `seed`.
    pub fn plan(&self, g: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Run4 {
        let p = &self.params;
        let mut outcome = Outcome::cancelled("aco", self.variant());
        let none = |outcome: Outcome| Run4 { outcome, best: None };
        let Some(len_go) = optimal4d::to_go(g, Weight::Length, ctl) else {
            return none(outcome);
        };
        let time_go = match p.goal_bound {
            GoalBound::Time => match optimal4d::to_go(g, Weight::Time, ctl) {
                Some(t) => Some(t),
                None => return none(outcome),
            },
            GoalBound::Length => None,
        };
        // The goal term's bound, and T_lb of the deposit.
        let (goal_go, t_lb) = match &time_go {
            Some(tg) => (tg, tg.at_start),
            None => (&len_go, len_go.at_start / fastest_kmh(g)),
        };
        let space = Time4 {
            g,
            p,
            goal_go,
            len_go: &len_go,
            t_lb,
            step_max: if p.step_max == 0 {
                4 * (g.rows + g.cols)
            } else {
                p.step_max
            },
            visited: Visited::new(g.n_cells()),
            cand: Vec::new(),
        };
        let run = colony(space, p, seed, ctl);
        outcome.status = run.status;
        outcome.iterations = run.iterations;
        outcome.last_fates = run.last_fates;
        outcome.work = run.work;
        Run4::finish(g, run.best.map(|(w, it)| (w.path, it)), outcome)
    }
}

/// The time-dependent graph as an ant system's graph: pheromone on the
/// edges of the level graph, ants carrying their clocks.
struct Time4<'g> {
    g: &'g TimeGraph,
    p: &'g AcoParams,
    /// The goal term's bound (time or length to go, as `goal_bound` says).
    goal_go: &'g ToGo4,
    len_go: &'g ToGo4,
    t_lb: f64,
    step_max: usize,
    visited: Visited,
    cand: Vec<(Move4, f64)>,
}

impl AntGraph for Time4<'_> {
    type Node = (usize, usize);

    fn n_cells(&self) -> usize {
        self.g.n_cells()
    }

    fn cell(&self, n: (usize, usize)) -> usize {
        n.0
    }

    fn n_edges(&self) -> usize {
        self.g.n_levels() * self.g.n_cells() * self.g.n_moves * 3
    }

    fn t_lb(&self) -> f64 {
        self.t_lb
    }

    fn ant(&mut self, rng: &mut ChaCha8Rng, tau_pow: impl Fn(usize) -> f64) -> Ant<(usize, usize)> {
        let (g, p, goal_go, len_go) = (self.g, self.p, self.goal_go, self.len_go);
        let (dla, dlo) = g.latlon(g.dest);
        let gc = |c: usize| {
            let (la, lo) = g.latlon(c);
            haversine_km(la, lo, dla, dlo)
        };
        self.visited.clear();
        self.visited.insert(g.start);
        let mut at = At4::start(g);
        let mut ant = Ant {
            path: vec![(at.cell, at.level)],
            edges: Vec::new(),
            rank: at.t,
            time_h: 0.0,
            fate: Fate::StepMax,
        };
        for _ in 0..self.step_max {
            let here_go = g.go_at(goal_go, &at);
            let rest = |to: usize, l2: usize, m: usize| {
                Some(if to == g.dest {
                    0.0
                } else {
                    len_go.per_state[g.state(to, l2, m)]
                })
            };
            let weight = |mv: &Move4| {
                // The static ACO's eta: h (17) at the risk of the cell
                // reached when the move arrives, over the move's effective
                // ground speed.
                let eta = aco::eta(mv.h_km, mv.ground_kmh());
                let goal = match p.goal {
                    GoalMeasure::Path => goal_along(
                        p.goal_bound,
                        p.goal_beta,
                        here_go,
                        g.go_after(goal_go, mv),
                        mv.dt,
                        mv.dist_km,
                    ),
                    GoalMeasure::GreatCircle => {
                        let prog = gc(at.cell) - gc(mv.to);
                        (p.goal_beta * (prog / mv.dist_km - 1.0)).exp()
                    }
                    GoalMeasure::None => 1.0,
                };
                let edge = Aco4::edge(g, at.level, at.cell, mv.m, mv.l2);
                tau_pow(edge) * aco::pow(eta, p.beta) * goal
            };
            let visited = &self.visited;
            let ex = g.candidates(&at, Aim::dest(g), |c| visited.contains(c), rest, weight, &mut self.cand);
            if self.cand.is_empty() {
                ant.fate = ex.fate();
                break;
            }
            let total: f64 = self.cand.iter().map(|c| c.1).sum();
            let (mv, _) = self.cand[roulette(rng, self.cand.iter().map(|c| c.1), total, self.cand.len())];
            ant.edges.push(Aco4::edge(g, at.level, at.cell, mv.m, mv.l2));
            at = at.after(&mv);
            ant.path.push((at.cell, at.level));
            self.visited.insert(at.cell);
            if at.cell == g.dest {
                ant.fate = Fate::Arrived;
                break;
            }
        }
        ant.rank = at.t;
        ant.time_h = (at.t - g.spec.depart_h).max(1e-12);
        ant
    }

    fn found(&self, path: &[(usize, usize)], iteration: usize) -> Found {
        let (points, ev) = evaluate(self.g, path);
        Found {
            path: path.iter().map(|x| x.0).collect(),
            eval: ev.as_evaluation(),
            iteration,
            timing: Some(points),
        }
    }
}

/// The fastest ground speed of any move on the graph (km/h; 1 if none is
/// known), for a lower bound on time from a length.
fn fastest_kmh(g: &TimeGraph) -> f64 {
    let mut v = f64::NAN;
    for l in 0..g.n_levels() {
        for cell in 0..g.n_cells() {
            for m in 0..g.n_moves {
                v = v.max(g.fastest_kmh(l, cell, m));
            }
        }
    }
    if v.is_finite() && v > 0.0 { v } else { 1.0 }
}
