//! IIWD on the time-dependent graph ([`TimeGraph`]): evolving weather,
//! flight levels, or both.
//!
//! The drops are the static IIWD's ([`crate::planner::iiwd`]), moving in
//! lockstep, with the same parameters and the same formulas (15)-(24), from
//! the one module that writes them ([`crate::planner::iwd`]); what changes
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
//! - h of (17) takes the risk D of the move's destination cell at the level
//!   reached and the move's arrival time ([`TimeGraph::risk_at`], the risk
//!   the path's metric counts there), so the desirability of (15) is 1/h
//!   (`selection = inverse`) or h (`literal`) as on the frozen grid; vg of
//!   (22) is the move's effective ground speed, its length over its exact
//!   time (for a level change that time includes the climb), so the time of
//!   (22), h / vg, is [1 + exp(-1/D)] times the move's time.
//! - The goal term (`goal = path`) along the least *time* to go
//!   (`goal_bound = time`, the default: the 4D optimum's exact bound):
//!   exp(beta (decrease of the time-to-go bound / move time - 1)), 1 for a
//!   move along the bound's fastest route at the bound's speed; or along the
//!   least *length* to go (`goal_bound = length`, as the frozen grid's
//!   IIWD: no reading of the optimum's bound): exp(beta (decrease of the
//!   length to go / move length - 1)); with `goal = great-circle` the
//!   decrease of the great-circle distance per km flown, as in the static
//!   IIWD; `none`, 1. The variant string says which.
//! - The iteration-best drop (earliest arrival) gets the global update (24).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::graph::TimeGraph;
use super::moves::{Aim, At4, Move4};
use super::path::{Plan4, evaluate};
use crate::evolve::optimal4d::{self, ToGo4, Weight};
use crate::grid::haversine_km;
use crate::mission::{GoalBound, GoalMeasure, IiwdParams, Prune, Selection};
use crate::planner::iwd;
use crate::planner::walk::{Fate as WalkFate, roulette};
use crate::planner::{Fates, Found, Outcome, Progress, RunCtl, Status};

/// The result of a heuristic on the time-dependent graph.
#[derive(Debug, Clone)]
pub struct Run4 {
    pub outcome: Outcome,
    pub best: Option<Plan4>,
}

impl Run4 {
    /// A heuristic's run that ended with `best` (its path and the iteration
    /// that found it), evaluated on `g`; `outcome` says how it ended, and a
    /// run that ran to its end without a path has no feasible path.
    pub fn finish(g: &TimeGraph, best: Option<(Vec<(usize, usize)>, usize)>, mut outcome: Outcome) -> Run4 {
        let plan = best.map(|(path, it)| (Plan4::of(g, path), it));
        outcome.best = plan.as_ref().map(|(pl, it)| pl.found(*it));
        outcome.status = outcome.status.or_no_path(&outcome.best);
        Run4 {
            outcome,
            best: plan.map(|x| x.0),
        }
    }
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

impl Drop4 {
    /// Where the drop is, as the candidate listing reads it.
    fn at(&self) -> At4 {
        At4 {
            cell: self.cell,
            level: self.level,
            t: self.t,
            prev: self.prev_move,
            changes: self.changes,
            dist_km: self.dist_km,
        }
    }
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
    /// h of (17) at the risk of the destination when the move arrives.
    h_km: f64,
    /// The move's effective ground speed (km/h): length over time.
    ground_kmh: f64,
    /// The static part of (15): desirability times the goal term.
    weight: f64,
}

/// The goal term of a 4D/3D heuristic with `goal = path`: exp(beta
/// (decrease of the bound to go / the move's cost - 1)), where the bound and
/// the cost are the time (`goal_bound = time`, the 4D optimum's exact
/// bound, per the move's time) or the length (`goal_bound = length`, per
/// the move's length, as on the frozen grid). 1 for a move along the
/// bound's best route at the bound's rate.
pub(crate) fn goal_along(bound: GoalBound, beta: f64, here: f64, there: f64, dt_h: f64, dist_km: f64) -> f64 {
    let cost = match bound {
        GoalBound::Time => dt_h,
        GoalBound::Length => dist_km,
    };
    (beta * ((here - there) / cost - 1.0)).exp()
}

/// The words a variant string uses for a goal term along a bound.
pub(crate) fn goal_bound_label(bound: GoalBound) -> &'static str {
    match bound {
        GoalBound::Time => "goal time-to-go (the 4D optimum's exact bound)",
        GoalBound::Length => "goal length-to-go (no exact time bound)",
    }
}

/// Which weight the goal term's bound is.
pub(crate) fn bound_weight(bound: GoalBound) -> Weight {
    match bound {
        GoalBound::Time => Weight::Time,
        GoalBound::Length => Weight::Length,
    }
}

/// What a drop's moves are drawn with: the graph, the parameters and the
/// bounds to go the run computed.
struct Field<'a> {
    g: &'a TimeGraph,
    p: &'a IiwdParams,
    /// The goal term's bound (`goal = path`).
    goal_go: Option<&'a ToGo4>,
    /// The least length to go (`prune = exact`).
    len_go: Option<&'a ToGo4>,
}

impl Field<'_> {
    fn gc(&self, c: usize) -> f64 {
        let (dla, dlo) = self.g.latlon(self.g.dest);
        let (la, lo) = self.g.latlon(c);
        haversine_km(la, lo, dla, dlo)
    }

    /// The candidate moves of drop `d` (`visited` its cells) with the
    /// static part of (15) each, into `cand` (`moves` the listing's
    /// scratch); the drop's fate when there are none.
    fn candidates(
        &self,
        d: &Drop4,
        visited: &[bool],
        moves: &mut Vec<(Move4, f64)>,
        cand: &mut Vec<Cand>,
    ) -> Option<Fate> {
        let (g, p) = (self.g, self.p);
        let at = d.at();
        let here_go = self.goal_go.map(|tg| g.go_at(tg, &at));
        let rest = |to: usize, l2: usize, m: usize| {
            Some(match p.prune {
                Prune::Exact if to == g.dest => 0.0,
                Prune::Exact => self.len_go.map_or(0.0, |lg| lg.per_state[g.state(to, l2, m)]),
                Prune::GreatCircle => self.gc(to),
                Prune::None => 0.0,
            })
        };
        let weight = |mv: &Move4| {
            let goal = match (p.goal, here_go, self.goal_go) {
                (GoalMeasure::Path, Some(h), Some(tg)) => {
                    goal_along(p.goal_bound, p.goal_beta, h, g.go_after(tg, mv), mv.dt, mv.dist_km)
                }
                (GoalMeasure::GreatCircle, _, _) => {
                    let prog = self.gc(d.cell) - self.gc(mv.to);
                    (p.goal_beta * (prog / mv.dist_km - 1.0)).exp()
                }
                _ => 1.0,
            };
            iwd::desirability(p.selection, mv.h_km) * goal
        };
        let ex = g.candidates(&at, Aim::dest(g), |c| visited[c], rest, weight, moves);
        cand.clear();
        cand.extend(moves.iter().map(|&(mv, w)| Cand {
            m: mv.m,
            to: mv.to,
            l2: mv.l2,
            t2: mv.t2,
            edge: Iiwd4::edge(g, d.level, d.cell, mv.m, mv.l2),
            h_km: mv.h_km,
            ground_kmh: mv.ground_kmh(),
            weight: w,
        }));
        if !cand.is_empty() {
            None
        } else {
            Some(match ex.fate() {
                WalkFate::Revisit => Fate::Revisit,
                WalkFate::Range => Fate::Range,
                _ => Fate::DeadEnd,
            })
        }
    }
}

/// The unnormalised probabilities (15)-(16) of the candidates, in order,
/// into `out`; returns their sum.
fn selection_weights(p: &IiwdParams, soil: &[f64], cand: &[Cand], out: &mut Vec<f64>) -> f64 {
    let min_soil = cand.iter().map(|c| soil[c.edge]).fold(f64::INFINITY, f64::min);
    let shift = iwd::soil_shift(min_soil);
    out.clear();
    let mut total = 0.0;
    for c in cand {
        let w = c.weight * iwd::soil_factor(p, soil[c.edge], shift);
        total += w;
        out.push(w);
    }
    total
}

impl Iiwd4 {
    pub fn new(params: IiwdParams) -> Iiwd4 {
        Iiwd4 { params }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        let goal = match p.goal {
            GoalMeasure::Path => goal_bound_label(p.goal_bound),
            GoalMeasure::GreatCircle => "goal great-circle",
            GoalMeasure::None => "no goal",
        };
        let prune = match p.prune {
            Prune::Exact => "prune exact",
            Prune::GreatCircle => "prune great-circle",
            Prune::None => "prune none",
        };
        let sel = match p.selection {
            Selection::Inverse => "1/h",
            Selection::Literal => "h",
        };
        format!("4d, preset {}, {goal}, {prune}, {sel}", p.preset.name())
    }

    /// Soil index of the move from (cell, l1) by m to l2.
    fn edge(g: &TimeGraph, l1: usize, cell: usize, m: usize, l2: usize) -> usize {
        let dl = l2 + 1 - l1; // 0 down, 1 level, 2 up
        ((l1 * g.n_cells() + cell) * g.n_moves + m) * 3 + dl
    }

    /// The bounds to go a run needs: the goal term's and the exact filter's
    /// (`None` when cancelled).
    #[allow(clippy::type_complexity)]
    fn bounds(&self, g: &TimeGraph, ctl: &RunCtl<'_>) -> Option<(Option<ToGo4>, Option<ToGo4>)> {
        let p = &self.params;
        let goal_go = if p.goal == GoalMeasure::Path {
            Some(optimal4d::to_go(g, bound_weight(p.goal_bound), ctl)?)
        } else {
            None
        };
        let len_go = if p.prune == Prune::Exact {
            Some(optimal4d::to_go(g, Weight::Length, ctl)?)
        } else {
            None
        };
        Some((goal_go, len_go))
    }

    fn fresh(&self, g: &TimeGraph) -> Drop4 {
        Drop4 {
            cell: g.start,
            level: g.spec.start_level,
            prev_move: None,
            changes: 0,
            t: g.spec.depart_h,
            dist_km: 0.0,
            path: vec![(g.start, g.spec.start_level)],
            velocity: self.params.v_ini,
            soil: self.params.soil_iwd_init,
            edges: Vec::new(),
            fate: None,
        }
    }

    /// The probabilities (15)-(16) of a fresh drop's first moves, as
    /// (move, level reached, probability), with soil `soil_init` on every
    /// edge, from the same pieces a run draws with.
    #[cfg(test)]
    fn first_step_probabilities(&self, g: &TimeGraph) -> Vec<(usize, usize, f64)> {
        let ctl = RunCtl::default();
        let (goal_go, len_go) = self.bounds(g, &ctl).expect("not cancelled");
        let field = Field {
            g,
            p: &self.params,
            goal_go: goal_go.as_ref(),
            len_go: len_go.as_ref(),
        };
        let mut visited = vec![false; g.n_cells()];
        visited[g.start] = true;
        let mut cand = Vec::new();
        field.candidates(&self.fresh(g), &visited, &mut Vec::new(), &mut cand);
        let soil = vec![self.params.soil_init; g.n_levels() * g.n_cells() * g.n_moves * 3];
        let mut w = Vec::new();
        let total = selection_weights(&self.params, &soil, &cand, &mut w);
        cand.iter().zip(w).map(|(c, x)| (c.m, c.l2, x / total)).collect()
    }

    /// Runs on `g` with `seed`.
    pub fn plan(&self, g: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Run4 {
        let p = self.params.clone();
        let n_edges = g.n_levels() * g.n_cells() * g.n_moves * 3;
        let mut soil = vec![p.soil_init; n_edges];
        let Some((goal_go, len_go)) = self.bounds(g, ctl) else {
            return self.none(Status::Cancelled, 0, Fates::default());
        };
        let field = Field {
            g,
            p: &p,
            goal_go: goal_go.as_ref(),
            len_go: len_go.as_ref(),
        };
        let step_max = if p.step_max == 0 {
            4 * (g.rows + g.cols)
        } else {
            p.step_max
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let fresh = self.fresh(g);
        let mut drops = vec![fresh.clone(); p.n_iwd];
        let mut visited = vec![vec![false; g.n_cells()]; p.n_iwd];
        let mut cand: Vec<Cand> = Vec::new();
        let mut moves: Vec<(Move4, f64)> = Vec::new();
        let mut probs: Vec<f64> = Vec::new();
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
                    if let Some(fate) = field.candidates(&drops[k], &visited[k], &mut moves, &mut cand) {
                        drops[k].fate = Some(fate);
                        continue;
                    }
                    let total = selection_weights(&p, &soil, &cand, &mut probs);
                    let c = cand[roulette(&mut rng, probs.iter().copied(), total, cand.len())];
                    let d = &mut drops[k];
                    // (19)-(23) with h (17) and the effective speed (22).
                    let f = iwd::flow(&p, d.velocity, d.soil, soil[c.edge], c.h_km, c.ground_kmh);
                    d.velocity = f.velocity;
                    d.soil = f.drop_soil;
                    soil[c.edge] = f.edge_soil;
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
                for &e in &d.edges {
                    soil[e] = iwd::global_soil(&p, soil[e], d.soil, d.path.len());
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
        let outcome = Outcome {
            algorithm: "iiwd",
            variant: self.variant(),
            best: None,
            status,
            iterations,
            last_fates,
            work: (iterations * p.n_iwd) as u64,
            proven_optimal: false,
        };
        Run4::finish(g, best.map(|(_, path, it)| (path, it)), outcome)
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

#[cfg(test)]
mod tests;
