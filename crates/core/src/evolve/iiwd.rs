//! IIWD on the time-dependent graph ([`TimeGraph`]): evolving weather,
//! flight levels, or both.
//!
//! The drops are the static IIWD's ([`crate::planner::iiwd`]), moving in
//! lockstep, with the same parameters and formulas (15)-(24); what changes
//! is the graph they flow on:
//!
//! - A drop carries its clock: it leaves the start at the departure time and
//!   each move takes the move's exact time at the drop's departure from its
//!   cell ([`TimeGraph::arrive`]); a move is a candidate only when it is a
//!   move at that time (ground speed, horizon, feasibility windows), within
//!   the turn limit, to a cell the drop has not visited, within the change
//!   limit, and through the range test of `prune`.
//! - Soil lies on the edges of the level graph: (cell, level, move, level
//!   reached).
//! - The time of (22) is the move's time at its departure, and the inverse
//!   desirability 1/h of (15) becomes 1 / that time (`selection = literal`:
//!   the time itself).
//! - The goal term along the least *time* to go (`goal = path`):
//!   exp(beta (decrease of the time-to-go bound / move time - 1)), 1 for a
//!   move along the bound's fastest route at the bound's speed; with
//!   `goal = great-circle` the decrease of the great-circle distance per km
//!   flown, as in the static IIWD; `none`, 1.
//! - The iteration-best drop (earliest arrival) gets the global update (24).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::graph::TimeGraph;
use super::path::{Plan4, evaluate};
use crate::evolve::optimal4d::{self, ToGo4, Weight};
use crate::grid::haversine_km;
use crate::mission::{GlobalUpdate, GoalMeasure, IiwdParams, Prune, Selection};
use crate::planner::{Fates, Found, Outcome, Progress, RunCtl, Status};

/// The result of a heuristic on the time-dependent graph.
#[derive(Debug, Clone)]
pub struct Run4 {
    pub outcome: Outcome,
    pub best: Option<Plan4>,
}

/// The best drop so far: arrival, path, iteration.
type Best = (f64, Vec<(usize, usize)>, usize);

/// IIWD on a [`TimeGraph`].
pub struct Iiwd4 {
    pub params: IiwdParams,
}

/// One drop.
#[derive(Debug, Clone)]
struct Drop4 {
    cell: usize,
    level: usize,
    prev_move: Option<usize>,
    changes: usize,
    t: f64,
    dist_km: f64,
    path: Vec<(usize, usize)>,
    velocity: f64,
    soil: f64,
    /// Soil edges flown, for the global update.
    edges: Vec<usize>,
    fate: Option<Fate>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fate {
    Arrived,
    DeadEnd,
    Revisit,
    StepMax,
    Range,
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

impl Iiwd4 {
    pub fn new(params: IiwdParams) -> Iiwd4 {
        Iiwd4 { params }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        let goal = match p.goal {
            GoalMeasure::Path => "goal time-to-go",
            GoalMeasure::GreatCircle => "goal great-circle",
            GoalMeasure::None => "no goal",
        };
        let prune = match p.prune {
            Prune::Exact => "prune exact",
            Prune::GreatCircle => "prune great-circle",
            Prune::None => "prune none",
        };
        format!("4d, preset {}, {goal}, {prune}", p.preset.name())
    }

    /// Soil index of the move from (cell, l1) by m to l2.
    fn edge(g: &TimeGraph, l1: usize, cell: usize, m: usize, l2: usize) -> usize {
        let dl = l2 + 1 - l1; // 0 down, 1 level, 2 up
        ((l1 * g.n_cells() + cell) * g.n_moves + m) * 3 + dl
    }

    /// Runs on `g` with `seed`.
    pub fn plan(&self, g: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Run4 {
        let p = self.params.clone();
        let n = g.n_moves;
        let nl = g.n_levels();
        let n_edges = g.n_levels() * g.n_cells() * n * 3;
        let mut soil = vec![p.soil_init; n_edges];
        let need_time = p.goal == GoalMeasure::Path;
        let need_len = p.prune == Prune::Exact;
        let time_go: Option<ToGo4> = if need_time {
            optimal4d::to_go(g, Weight::Time, ctl)
        } else {
            None
        };
        let len_go: Option<ToGo4> = if need_len {
            optimal4d::to_go(g, Weight::Length, ctl)
        } else {
            None
        };
        if (need_time && time_go.is_none()) || (need_len && len_go.is_none()) {
            return self.none(Status::Cancelled, 0, Fates::default());
        }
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
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let fresh = Drop4 {
            cell: g.start,
            level: g.spec.start_level,
            prev_move: None,
            changes: 0,
            t: g.spec.depart_h,
            dist_km: 0.0,
            path: vec![(g.start, g.spec.start_level)],
            velocity: p.v_ini,
            soil: p.soil_iwd_init,
            edges: Vec::new(),
            fate: None,
        };
        let mut drops = vec![fresh.clone(); p.n_iwd];
        let mut visited = vec![vec![false; g.n_cells()]; p.n_iwd];
        let mut cand: Vec<Cand> = Vec::new();
        let mut best_t = vec![f64::INFINITY; p.n_iwd];
        // (arrival, path, iteration) of the best drop so far.
        let mut best: Option<Best> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let mut last_fates = Fates::default();
        for it in 1..=p.i_max {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            for (d, v) in drops.iter_mut().zip(visited.iter_mut()) {
                d.clone_from(&fresh);
                v.iter_mut().for_each(|x| *x = false);
                v[g.start] = true;
            }
            for _step in 0..step_max {
                let mut flowing = false;
                for k in 0..drops.len() {
                    if drops[k].fate.is_some() {
                        continue;
                    }
                    flowing = true;
                    let d = &drops[k];
                    let (mut saw_visited, mut saw_range) = (false, false);
                    cand.clear();
                    let here_go = time_go.as_ref().map(|tg| match d.prev_move {
                        None => tg.at_start,
                        Some(m) => tg.per_state[state(d.cell, d.level, m)],
                    });
                    for m in 0..n {
                        if !g.turn_ok(d.prev_move, m) || !g.long_enough(d.cell, m) {
                            continue;
                        }
                        let Some(to) = g.step(d.cell, m) else { continue };
                        if visited[k][to] {
                            saw_visited = true;
                            continue;
                        }
                        let d2 = d.dist_km + g.dist_km(d.cell, m);
                        for l2 in g.level_options(d.level) {
                            if d.changes + usize::from(l2 != d.level) > g.spec.max_changes {
                                continue;
                            }
                            let rest = match p.prune {
                                Prune::Exact if to == g.dest => 0.0,
                                Prune::Exact => len_go.as_ref().map_or(0.0, |lg| lg.per_state[state(to, l2, m)]),
                                Prune::GreatCircle => gc(to),
                                Prune::None => 0.0,
                            };
                            if d2 + rest > g.l_max_km {
                                saw_range = true;
                                continue;
                            }
                            let Some(t2) = g.arrive(d.level, d.cell, m, l2, d.t) else {
                                continue;
                            };
                            let dt = (t2 - d.t).max(1e-12);
                            let desirability = match p.selection {
                                Selection::Inverse => 1.0 / dt,
                                Selection::Literal => dt,
                            };
                            let goal = match (p.goal, here_go, time_go.as_ref()) {
                                (GoalMeasure::Path, Some(h), Some(tg)) => {
                                    let there = if to == g.dest {
                                        0.0
                                    } else {
                                        tg.per_state[state(to, l2, m)]
                                    };
                                    (p.goal_beta * ((h - there) / dt - 1.0)).exp()
                                }
                                (GoalMeasure::GreatCircle, _, _) => {
                                    let prog = gc(d.cell) - gc(to);
                                    (p.goal_beta * (prog / g.dist_km(d.cell, m) - 1.0)).exp()
                                }
                                _ => 1.0,
                            };
                            let w = desirability * goal;
                            if !(w.is_finite() && w > 0.0) {
                                continue;
                            }
                            cand.push(Cand {
                                m,
                                to,
                                l2,
                                t2,
                                edge: Self::edge(g, d.level, d.cell, m, l2),
                                weight: w,
                            });
                        }
                    }
                    let d = &mut drops[k];
                    if cand.is_empty() {
                        d.fate = Some(if saw_visited {
                            Fate::Revisit
                        } else if saw_range {
                            Fate::Range
                        } else {
                            Fate::DeadEnd
                        });
                        continue;
                    }
                    // (16): shift by the least soil when it is negative; (15).
                    let min_soil = cand.iter().map(|c| soil[c.edge]).fold(f64::INFINITY, f64::min);
                    let shift = if min_soil < 0.0 { min_soil } else { 0.0 };
                    let mut total = 0.0;
                    for c in cand.iter_mut() {
                        let f = if p.use_soil {
                            1.0 / (p.epsilon + (soil[c.edge] - shift))
                        } else {
                            1.0
                        };
                        c.weight *= f;
                        total += c.weight;
                    }
                    let mut r = rng.random::<f64>() * total;
                    let mut pick = cand.len() - 1;
                    for (i, c) in cand.iter().enumerate() {
                        if r < c.weight {
                            pick = i;
                            break;
                        }
                        r -= c.weight;
                    }
                    let c = cand[pick];
                    let s = soil[c.edge];
                    // (19)
                    d.velocity += p.a_v / (p.b_v + p.c_v * s * s);
                    // (22) on the move's time at its departure, then (21)
                    let time = c.t2 - d.t;
                    let delta = p.a_s / (p.b_s + p.c_s * time * time);
                    // (20), (23)
                    soil[c.edge] = (1.0 - p.rho_n) * s - p.rho_n * delta;
                    d.soil += delta;
                    d.dist_km += g.dist_km(d.cell, c.m);
                    d.changes += usize::from(c.l2 != d.level);
                    d.t = c.t2;
                    d.prev_move = Some(c.m);
                    d.cell = c.to;
                    d.level = c.l2;
                    d.path.push((c.to, c.l2));
                    d.edges.push(c.edge);
                    visited[k][c.to] = true;
                    if c.to == g.dest {
                        d.fate = Some(Fate::Arrived);
                    }
                }
                if !flowing {
                    break;
                }
            }
            let mut fates = Fates::default();
            let mut it_best: Option<usize> = None;
            for (k, d) in drops.iter_mut().enumerate() {
                match d.fate {
                    Some(Fate::Arrived) => fates.arrived += 1,
                    Some(Fate::DeadEnd) => fates.dead_end += 1,
                    Some(Fate::Revisit) => fates.revisit += 1,
                    Some(Fate::Range) => fates.range += 1,
                    Some(Fate::StepMax) | None => {
                        d.fate = Some(Fate::StepMax);
                        fates.step_max += 1;
                    }
                }
                if d.fate == Some(Fate::Arrived) && it_best.is_none_or(|b: usize| d.t < best_t[b]) {
                    it_best = Some(k);
                }
                best_t[k] = if d.fate == Some(Fate::Arrived) {
                    d.t
                } else {
                    f64::INFINITY
                };
            }
            let mut it_found = None;
            if let Some(k) = it_best {
                let d = &drops[k];
                // (24) on the iteration-best drop's edges.
                let n_ib = d.path.len() as f64;
                for &e in &d.edges {
                    soil[e] = match p.global_update {
                        GlobalUpdate::Paper => {
                            let nn = p.n_iwd as f64;
                            let scale = if p.n_iwd > 1 { 2.0 / (nn * (nn - 1.0)) } else { 1.0 };
                            (1.0 - p.rho) * soil[e] + p.rho * scale * d.soil
                        }
                        GlobalUpdate::Shah2009 => (1.0 + p.rho) * soil[e] - p.rho * d.soil / (n_ib - 1.0).max(1.0),
                    };
                }
                if best.as_ref().is_none_or(|b| d.t < b.0) {
                    best = Some((d.t, d.path.clone(), it));
                }
                let (points, ev) = evaluate(g, &d.path);
                it_found = Some(Found {
                    timing: Some(points),
                    path: d.path.iter().map(|x| x.0).collect(),
                    eval: ev.as_evaluation(),
                    iteration: it,
                });
            }
            iterations = it;
            last_fates = fates;
            let best_found = best.as_ref().map(|(_, path, i)| {
                let (points, ev) = evaluate(g, path);
                Found {
                    path: path.iter().map(|x| x.0).collect(),
                    eval: ev.as_evaluation(),
                    iteration: *i,
                    timing: Some(points),
                }
            });
            ctl.report(&Progress {
                iteration: it,
                total: p.i_max,
                best: best_found.as_ref(),
                iteration_best: it_found.as_ref(),
                fates,
                distinct: 0,
                soil: None,
                visits: None,
            });
        }
        let plan = best.map(|(_, path, it)| {
            let (points, eval) = evaluate(g, &path);
            (Plan4 { path, points, eval }, it)
        });
        let found = plan.as_ref().map(|(pl, it)| Found {
            timing: Some(pl.points.clone()),
            path: pl.cells(),
            eval: pl.eval.as_evaluation(),
            iteration: *it,
        });
        let status = if found.is_none() && status == Status::Done {
            Status::NoFeasiblePath
        } else {
            status
        };
        Run4 {
            outcome: Outcome {
                algorithm: "iiwd",
                variant: self.variant(),
                best: found,
                status,
                iterations,
                last_fates,
                work: (iterations * p.n_iwd) as u64,
                proven_optimal: false,
            },
            best: plan.map(|x| x.0),
        }
    }

    fn none(&self, status: Status, iterations: usize, fates: Fates) -> Run4 {
        Run4 {
            outcome: Outcome {
                algorithm: "iiwd",
                variant: self.variant(),
                best: None,
                status,
                iterations,
                last_fates: fates,
                work: 0,
                proven_optimal: false,
            },
            best: None,
        }
    }
}

/// IIWD on the mission's time-dependent graph behind the planner trait,
/// with the grid it is given as the base (endpoints, hazards, flight
/// state). The mission's weather is opened on the first run and kept.
pub struct Iiwd4Planner {
    graphs: super::build::MissionGraphs,
}

impl Iiwd4Planner {
    pub fn new(mission: crate::mission::Mission) -> Iiwd4Planner {
        Iiwd4Planner {
            graphs: super::build::MissionGraphs::new(mission),
        }
    }
}

impl crate::planner::Planner for Iiwd4Planner {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, grid: &crate::grid::PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let iiwd = Iiwd4::new(self.graphs.mission().iiwd.clone());
        let failed = |e: String| {
            let mut r = iiwd.none(Status::NoFeasiblePath, 0, Fates::default());
            r.outcome.variant = format!("error: {e}");
            r.outcome
        };
        match self.graphs.graph(grid) {
            Ok(g) => iiwd.plan(&g, seed, ctl).outcome,
            Err(e) => failed(e),
        }
    }
}
