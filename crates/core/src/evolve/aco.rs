//! ACO on the time-dependent graph ([`TimeGraph`]): evolving weather, flight
//! levels, or both.
//!
//! The static MAX-MIN ant system ([`crate::planner::aco`]) with the same
//! parameters, on the graph IIWD's 4D drops flow on ([`super::iiwd`]):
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

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::graph::TimeGraph;
use super::iiwd::{Run4, goal_along, goal_bound_label};
use super::path::evaluate;
use crate::evolve::optimal4d::{self, Weight};
use crate::grid::haversine_km;
use crate::mission::{AcoParams, Deposit, GoalBound, GoalMeasure};
use crate::planner::aco;
use crate::planner::walk::roulette;
use crate::planner::{Fates, Found, Outcome, Progress, RunCtl, Status};

/// ACO on a [`TimeGraph`].
pub struct Aco4 {
    pub params: AcoParams,
}

/// An ant's walk: its path, the pheromone edges it used and its arrival.
#[derive(Debug, Clone)]
struct Walk {
    path: Vec<(usize, usize)>,
    edges: Vec<usize>,
    t: f64,
}

/// A candidate move.
#[derive(Debug, Clone, Copy)]
struct Cand {
    m: usize,
    to: usize,
    l2: usize,
    t2: f64,
    edge: usize,
    weight: f64,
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
        let p = self.params.clone();
        let n = g.n_moves;
        let nl = g.n_levels();
        let none = |status: Status| Run4 {
            outcome: Outcome {
                algorithm: "aco",
                variant: self.variant(),
                best: None,
                status,
                iterations: 0,
                last_fates: Fates::default(),
                work: 0,
                proven_optimal: false,
            },
            best: None,
        };
        let Some(len_go) = optimal4d::to_go(g, Weight::Length, ctl) else {
            return none(Status::Cancelled);
        };
        let time_go = match p.goal_bound {
            GoalBound::Time => match optimal4d::to_go(g, Weight::Time, ctl) {
                Some(t) => Some(t),
                None => return none(Status::Cancelled),
            },
            GoalBound::Length => None,
        };
        // The goal term's bound, and T_lb of the deposit.
        let (goal_go, t_lb) = match &time_go {
            Some(tg) => (tg, tg.at_start),
            None => (&len_go, len_go.at_start / fastest_kmh(g)),
        };
        let state = |cell: usize, l: usize, m: usize| (cell * nl + l) * n + m;
        let (dla, dlo) = g.latlon(g.dest);
        let gc = |c: usize| {
            let (la, lo) = g.latlon(c);
            haversine_km(la, lo, dla, dlo)
        };
        let step_max = if p.step_max == 0 {
            4 * (g.rows + g.cols)
        } else {
            p.step_max
        };
        let mut tau = vec![p.tau_init.clamp(p.tau_min, p.tau_max); nl * g.n_cells() * n * 3];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut visited = vec![false; g.n_cells()];
        let mut cand: Vec<Cand> = Vec::new();
        let mut best: Option<(Walk, usize)> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let mut last_fates = Fates::default();
        for it in 1..=p.iterations {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            let mut fates = Fates::default();
            let mut ib: Option<Walk> = None;
            for _ in 0..p.n_ants {
                visited.iter_mut().for_each(|x| *x = false);
                visited[g.start] = true;
                let (mut cell, mut level, mut changes) = (g.start, g.spec.start_level, 0usize);
                let (mut t, mut dist, mut prev) = (g.spec.depart_h, 0.0, None::<usize>);
                let mut walk = Walk {
                    path: vec![(cell, level)],
                    edges: Vec::new(),
                    t,
                };
                let mut arrived = false;
                let mut steps = 0;
                loop {
                    if steps >= step_max {
                        fates.step_max += 1;
                        break;
                    }
                    steps += 1;
                    let (mut saw_visited, mut saw_range) = (false, false);
                    cand.clear();
                    let here_go = match prev {
                        None => goal_go.at_start,
                        Some(m) => goal_go.per_state[state(cell, level, m)],
                    };
                    for m in 0..n {
                        if !g.turn_ok(prev, m) || !g.long_enough(cell, m) {
                            continue;
                        }
                        let Some(to) = g.step(cell, m) else { continue };
                        if visited[to] {
                            saw_visited = true;
                            continue;
                        }
                        let step_km = g.dist_km(cell, m);
                        let d2 = dist + step_km;
                        for l2 in g.level_options(level) {
                            if changes + usize::from(l2 != level) > g.spec.max_changes {
                                continue;
                            }
                            let rest = if to == g.dest {
                                0.0
                            } else {
                                len_go.per_state[state(to, l2, m)]
                            };
                            if d2 + rest > g.l_max_km {
                                saw_range = true;
                                continue;
                            }
                            let Some(t2) = g.arrive(level, cell, m, l2, t) else {
                                continue;
                            };
                            let dt = (t2 - t).max(1e-12);
                            // The static ACO's eta: h (17) at the risk of the
                            // destination when the move arrives, over the
                            // move's effective ground speed.
                            let h_km = crate::meteo::difficulty(step_km, g.risk_at(l2, to, t2));
                            let eta = aco::eta(h_km, step_km / dt);
                            let goal = match p.goal {
                                GoalMeasure::Path => {
                                    let there = if to == g.dest {
                                        0.0
                                    } else {
                                        goal_go.per_state[state(to, l2, m)]
                                    };
                                    goal_along(p.goal_bound, p.goal_beta, here_go, there, dt, step_km)
                                }
                                GoalMeasure::GreatCircle => {
                                    let prog = gc(cell) - gc(to);
                                    (p.goal_beta * (prog / g.dist_km(cell, m) - 1.0)).exp()
                                }
                                GoalMeasure::None => 1.0,
                            };
                            let edge = Self::edge(g, level, cell, m, l2);
                            let ph = if p.alpha == 1.0 {
                                tau[edge]
                            } else {
                                tau[edge].powf(p.alpha)
                            };
                            let e = if p.beta == 1.0 { eta } else { eta.powf(p.beta) };
                            let w = ph * e * goal;
                            if !(w.is_finite() && w > 0.0) {
                                continue;
                            }
                            cand.push(Cand {
                                m,
                                to,
                                l2,
                                t2,
                                edge,
                                weight: w,
                            });
                        }
                    }
                    if cand.is_empty() {
                        if saw_visited {
                            fates.revisit += 1;
                        } else if saw_range {
                            fates.range += 1;
                        } else {
                            fates.dead_end += 1;
                        }
                        break;
                    }
                    let total: f64 = cand.iter().map(|c| c.weight).sum();
                    let c = cand[roulette(&mut rng, cand.iter().map(|c| c.weight), total, cand.len())];
                    dist += g.dist_km(cell, c.m);
                    changes += usize::from(c.l2 != level);
                    t = c.t2;
                    prev = Some(c.m);
                    cell = c.to;
                    level = c.l2;
                    walk.path.push((cell, level));
                    walk.edges.push(c.edge);
                    visited[cell] = true;
                    if cell == g.dest {
                        arrived = true;
                        fates.arrived += 1;
                        break;
                    }
                }
                walk.t = t;
                if arrived && ib.as_ref().is_none_or(|b| walk.t < b.t) {
                    ib = Some(walk);
                }
            }
            let it_found = ib.as_ref().map(|w| {
                let (points, ev) = evaluate(g, &w.path);
                Found {
                    path: w.path.iter().map(|x| x.0).collect(),
                    eval: ev.as_evaluation(),
                    iteration: it,
                    timing: Some(points),
                }
            });
            if let Some(w) = &ib
                && best.as_ref().is_none_or(|(b, _)| w.t < b.t)
            {
                best = Some((w.clone(), it));
            }
            // Evaporation, then the best ant's deposit, then the bounds.
            let keep = 1.0 - p.rho;
            for x in tau.iter_mut() {
                *x *= keep;
            }
            let depositor = match p.deposit {
                Deposit::IterationBest => ib.as_ref(),
                Deposit::BestSoFar => best.as_ref().map(|b| &b.0),
            };
            if let Some(w) = depositor {
                let amount = p.q * t_lb / (w.t - g.spec.depart_h).max(1e-12);
                for &e in &w.edges {
                    tau[e] += amount;
                }
            }
            for x in tau.iter_mut() {
                *x = x.clamp(p.tau_min, p.tau_max);
            }
            iterations = it;
            last_fates = fates;
            let best_found = best.as_ref().map(|(w, i)| {
                let (points, ev) = evaluate(g, &w.path);
                Found {
                    path: w.path.iter().map(|x| x.0).collect(),
                    eval: ev.as_evaluation(),
                    iteration: *i,
                    timing: Some(points),
                }
            });
            ctl.report(&Progress {
                iteration: it,
                total: p.iterations,
                best: best_found.as_ref(),
                iteration_best: it_found.as_ref(),
                fates,
                distinct: 0,
                soil: None,
                visits: None,
            });
        }
        let outcome = Outcome {
            algorithm: "aco",
            variant: self.variant(),
            best: None,
            status,
            iterations,
            last_fates,
            work: (iterations * p.n_ants) as u64,
            proven_optimal: false,
        };
        Run4::finish(g, best.map(|(w, it)| (w.path, it)), outcome)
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
