//! GA on the time-dependent graph ([`TimeGraph`]): evolving weather, flight
//! levels, or both.
//!
//! The genetic algorithm's one loop and operators ([`crate::planner::ga`])
//! with the same parameters, on the graph IIWD's 4D drops and ACO's 4D ants
//! flow on ([`super::iiwd`], [`super::aco`]), their moves listed by the one
//! candidate listing ([`super::moves`]). What the graph adds:
//!
//! - **Encoding**: the path of (cell, level) from the start at the start
//!   level to the destination at any level. Its times follow from the graph
//!   (each move flown on arrival at its exact time), so every individual is
//!   evaluated by [`evaluate`] and kept only when feasible there: C1-C3, no
//!   cell twice, the feasibility windows at the times it flies them, the
//!   change limit. Operators that would break a rule are rejected, never
//!   repaired into something else.
//! - **First population**: `population` random walks, each carrying its
//!   clock as ACO's ants do: a move is a candidate only when it is a move at
//!   the walk's departure from its cell ([`TimeGraph::arrive`]), within the
//!   turn and change limits, to a cell not visited, with the destination in
//!   range by the least length to go. P ~ goal / h, as the static GA's
//!   walks: h of formula (17) at the risk of the destination cell at the
//!   level reached and the move's arrival time, and the goal term
//!   exp(`init_beta` (decrease of the least time to go / dt - 1)) with dt
//!   the move's time at departure (`goal_bound = time`, the default: the 4D
//!   optimum's exact bound), or exp(`init_beta` (decrease of the least
//!   length to go / move length - 1)) (`goal_bound = length`, as the static
//!   GA: no reading of the optimum's bound). A walk
//!   that does not arrive is retried up to `init_tries` times; if fewer
//!   arrive, the ones that did fill the population; if none do, the run ends
//!   with no feasible path.
//! - **Fitness**: the arrival time (less is fitter).
//! - **Selection, elitism**: as the static GA.
//! - **Crossover at shared points** (probability `crossover_rate`): a
//!   (cell, level) both parents pass through (not the start or the
//!   destination) is the junction; the child is one parent up to it and the
//!   other after it, re-timed from the start: its second part is flown at
//!   the child's own times, so it is kept only if the whole child is
//!   feasible. Up to 8 junctions per child; none, a copy of the first parent.
//! - **Mutation by local re-routing** (probability `mutation_rate`): a
//!   stretch of at most `segment_max` moves is replaced by a random walk
//!   with the clock between its ends, drawn toward the far end (goal term on
//!   the great-circle decrease per km, as the static GA), which must avoid
//!   the rest of the path, reach the far end at its level and leave it
//!   within the turn limit; the child is re-timed and kept only if feasible,
//!   else it stays as it was.
//!
//! One generation is one iteration.

use rand_chacha::ChaCha8Rng;

use super::graph::TimeGraph;
use super::iiwd::{Run4, bound_weight, goal_along, goal_bound_label};
use super::moves::{Aim, At4, Move4};
use super::path::evaluate;
use crate::evolve::optimal4d::{self, ToGo4, Weight};
use crate::grid::haversine_km;
use crate::mission::{GaParams, GoalBound};
use crate::planner::ga::{GaGraph, Genome, evolve};
use crate::planner::walk::{Visited, roulette};
use crate::planner::{Found, Outcome, RunCtl};

/// GA on a [`TimeGraph`].
pub struct Ga4 {
    pub params: GaParams,
}

/// One feasible path with its times.
#[derive(Debug, Clone, PartialEq)]
struct Individual {
    path: Vec<(usize, usize)>,
    /// moves[k] leads from path[k] to path[k + 1].
    moves: Vec<usize>,
    /// Arrival at each point, hours after take-off.
    times: Vec<f64>,
    /// Length flown up to each point (km).
    dists: Vec<f64>,
    arrival_h: f64,
}

impl Individual {
    /// The individual of `path` when it is feasible on the graph.
    fn new(g: &TimeGraph, path: Vec<(usize, usize)>) -> Option<Individual> {
        let (points, ev) = evaluate(g, &path);
        if !ev.feasible() || points.len() != path.len() {
            return None;
        }
        let mut moves = Vec::with_capacity(path.len() - 1);
        let mut dists = Vec::with_capacity(path.len());
        dists.push(0.0);
        for w in path.windows(2) {
            let m = g.move_between(w[0].0, w[1].0)?;
            moves.push(m);
            dists.push(dists[dists.len() - 1] + g.dist_km(w[0].0, m));
        }
        Some(Individual {
            times: points.iter().map(|p| p.t_h).collect(),
            path,
            moves,
            dists,
            arrival_h: ev.arrival_h,
        })
    }
}

impl Genome for Individual {
    type Node = (usize, usize);
    fn nodes(&self) -> &[(usize, usize)] {
        &self.path
    }
    fn moves(&self) -> &[usize] {
        &self.moves
    }
    fn time_h(&self) -> f64 {
        self.arrival_h
    }
}

/// The time-dependent graph as a GA's graph, with the bounds the walks read.
struct Time4<'g> {
    g: &'g TimeGraph,
    beta: f64,
    goal_bound: GoalBound,
    step_max: usize,
    /// The goal term's bound: the least time to go (the 4D optimum's exact
    /// bound) or length to go, as `goal_bound` says.
    goal_go: &'g ToGo4,
    len_go: &'g ToGo4,
    /// Marks of the first population's walks.
    visited: Visited,
    cand: Vec<(Move4, f64)>,
}

impl Time4<'_> {
    /// A random walk with its clock from `from` toward `aim` in at most
    /// `steps` moves over cells not in `used` (marking those it passes):
    /// the points after `from`, the last being the aim, and the moves to
    /// them; `None` when it does not arrive. Toward the destination (`dest`)
    /// the moves keep the range by the least length to go and the goal term
    /// follows `goal_bound`; toward a point of a path, the great-circle
    /// decrease per km.
    #[allow(clippy::type_complexity)]
    fn walk(
        &mut self,
        rng: &mut ChaCha8Rng,
        from: At4,
        aim: Aim,
        dest: bool,
        used: &mut Visited,
        steps: usize,
    ) -> Option<(Vec<(usize, usize)>, Vec<usize>)> {
        let g = self.g;
        let (beta, bound, goal_go, len_go) = (self.beta, self.goal_bound, self.goal_go, self.len_go);
        let (tla, tlo) = g.latlon(aim.cell);
        let gc = |c: usize| {
            let (la, lo) = g.latlon(c);
            haversine_km(la, lo, tla, tlo)
        };
        let mut at = from;
        let (mut points, mut moves) = (Vec::new(), Vec::new());
        for _ in 0..steps {
            let here_go = g.go_at(goal_go, &at);
            let here_gc = gc(at.cell);
            let rest = |to: usize, l2: usize, m: usize| {
                dest.then(|| {
                    if to == g.dest {
                        0.0
                    } else {
                        len_go.per_state[g.state(to, l2, m)]
                    }
                })
            };
            // The frozen grid's walk weight: goal / h, h of (17) at the
            // risk of the cell reached when the move arrives.
            let weight = |mv: &Move4| {
                let goal = if dest {
                    goal_along(bound, beta, here_go, g.go_after(goal_go, mv), mv.dt, mv.dist_km)
                } else {
                    let progress = ((here_gc - gc(mv.to)) / mv.dist_km).min(1.0);
                    (beta * (progress - 1.0)).exp()
                };
                goal / mv.h_km
            };
            let _ = g.candidates(&at, aim, |c| used.contains(c), rest, weight, &mut self.cand);
            if self.cand.is_empty() {
                return None;
            }
            let total: f64 = self.cand.iter().map(|c| c.1).sum();
            let (mv, _) = self.cand[roulette(rng, self.cand.iter().map(|c| c.1), total, self.cand.len())];
            at = at.after(&mv);
            points.push((mv.to, mv.l2));
            moves.push(mv.m);
            if mv.to == aim.cell {
                return Some((points, moves));
            }
            used.insert(mv.to);
        }
        None
    }
}

impl GaGraph for Time4<'_> {
    type Ind = Individual;

    fn n_cells(&self) -> usize {
        self.g.n_cells()
    }

    fn cell(&self, n: (usize, usize)) -> usize {
        n.0
    }

    fn turn_ok(&self, m_in: Option<usize>, m: usize) -> bool {
        self.g.turn_ok(m_in, m)
    }

    fn first_walk(&mut self, rng: &mut ChaCha8Rng) -> Option<Option<Individual>> {
        let g = self.g;
        let mut visited = std::mem::replace(&mut self.visited, Visited::new(0));
        visited.clear();
        visited.insert(g.start);
        let walked = self.walk(rng, At4::start(g), Aim::dest(g), true, &mut visited, self.step_max);
        self.visited = visited;
        let (rest, _) = walked?;
        let mut path = vec![(g.start, g.spec.start_level)];
        path.extend(rest);
        // A walk that arrives infeasible is retried.
        Individual::new(g, path).map(Some)
    }

    fn individual(&self, path: Vec<(usize, usize)>, _moves: Vec<usize>) -> Option<Individual> {
        Individual::new(self.g, path)
    }

    fn reroute(
        &mut self,
        rng: &mut ChaCha8Rng,
        x: &Individual,
        i: usize,
        j: usize,
        used: &mut Visited,
        steps: usize,
    ) -> Option<(Vec<(usize, usize)>, Vec<usize>)> {
        let (cell, level) = x.path[j];
        let aim = Aim {
            cell,
            level: Some(level),
            out: (j + 1 < x.path.len()).then(|| x.moves[j]),
        };
        let from = At4 {
            cell: x.path[i].0,
            level: x.path[i].1,
            t: x.times[i],
            prev: (i > 0).then(|| x.moves[i - 1]),
            changes: x.path[..=i].windows(2).filter(|w| w[0].1 != w[1].1).count(),
            dist_km: x.dists[i],
        };
        self.walk(rng, from, aim, false, used, steps)
    }

    fn found(&self, x: &Individual, iteration: usize) -> Found {
        let (points, eval) = evaluate(self.g, &x.path);
        Found {
            path: x.path.iter().map(|p| p.0).collect(),
            eval: eval.as_evaluation(),
            iteration,
            timing: Some(points),
        }
    }
}

impl Ga4 {
    pub fn new(params: GaParams) -> Ga4 {
        Ga4 { params }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        format!(
            "4d, population {}, crossover {}, mutation {}, tournament {}, elite {}, walks by {} over h",
            p.population,
            p.crossover_rate,
            p.mutation_rate,
            p.tournament,
            p.elite,
            goal_bound_label(p.goal_bound)
        )
    }

    /// Runs on `g` with `seed`.
    pub fn plan(&self, g: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Run4 {
        let p = &self.params;
        let mut outcome = Outcome::cancelled("ga", self.variant());
        let none = |outcome: Outcome| Run4 { outcome, best: None };
        if ctl.cancelled() {
            return none(outcome);
        }
        let Some(len_go) = optimal4d::to_go(g, Weight::Length, ctl) else {
            return none(outcome);
        };
        let time_go = match p.goal_bound {
            GoalBound::Time => match optimal4d::to_go(g, bound_weight(p.goal_bound), ctl) {
                Some(t) => Some(t),
                None => return none(outcome),
            },
            GoalBound::Length => None,
        };
        let space = Time4::new(g, p, time_go.as_ref().unwrap_or(&len_go), &len_go);
        let run = evolve(space, p, seed, ctl);
        outcome.status = run.status;
        outcome.iterations = run.iterations;
        outcome.last_fates = run.fates;
        outcome.work = run.work;
        Run4::finish(g, run.best.map(|(x, it)| (x.path, it)), outcome)
    }
}

impl<'g> Time4<'g> {
    fn new(g: &'g TimeGraph, p: &GaParams, goal_go: &'g ToGo4, len_go: &'g ToGo4) -> Time4<'g> {
        Time4 {
            g,
            beta: p.init_beta,
            goal_bound: p.goal_bound,
            step_max: if p.step_max == 0 {
                4 * (g.rows + g.cols)
            } else {
                p.step_max
            },
            goal_go,
            len_go,
            visited: Visited::new(g.n_cells()),
            cand: Vec::with_capacity(3 * g.n_moves),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::graph::tests::graph_of;
    use crate::grid::{PlanningGrid, testgrid};
    use crate::planner::ga::Ops;
    use crate::planner::{Progress, Status};
    use rand::SeedableRng;

    /// A one-level graph over five products of random weather (cells
    /// blocked at random in each), on the endpoints of the first.
    fn graph(seed: u64, blocked: f64) -> Option<TimeGraph> {
        let params = testgrid::params(45.0, 4000.0, 8);
        let grids: Vec<PlanningGrid> = (0..5)
            .map(|k| testgrid::random(seed * 10 + k, 9, 11, blocked, params.clone()))
            .collect::<Option<_>>()?;
        Some(graph_of(&grids, &[0.0, 1.0, 2.5, 4.0, 40.0]))
    }

    /// Up to `n` feasible walks of the first population's kind.
    fn walks(ops: &mut Ops<'_, Time4<'_>>, rng: &mut ChaCha8Rng, n: usize) -> Vec<Individual> {
        let mut pop = Vec::new();
        for _ in 0..4 * n {
            if let Some(x) = ops.space.first_walk(rng) {
                pop.extend(x);
            }
            if pop.len() == n {
                break;
            }
        }
        pop
    }

    fn bounds(g: &TimeGraph) -> (ToGo4, ToGo4) {
        let ctl = RunCtl::default();
        (
            optimal4d::to_go(g, Weight::Time, &ctl).expect("time to go"),
            optimal4d::to_go(g, Weight::Length, &ctl).expect("length to go"),
        )
    }

    #[test]
    fn operators_keep_every_individual_feasible_at_its_own_times() {
        let p = GaParams {
            init_beta: 2.0,
            ..GaParams::default()
        };
        let (mut checked, mut crossed, mut mutated) = (0, 0, 0);
        for seed in 0..20 {
            let Some(g) = graph(seed, if seed % 2 == 0 { 0.0 } else { 0.15 }) else {
                continue;
            };
            let (time_go, len_go) = bounds(&g);
            let mut ops = Ops::new(Time4::new(&g, &p, &time_go, &len_go), &p);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let pop = walks(&mut ops, &mut rng, 20);
            if pop.len() < 2 {
                continue;
            }
            for k in 0..40 {
                let (a, b) = (&pop[k % pop.len()], &pop[(k * 7 + 1) % pop.len()]);
                let (c1, c2) = ops.crossover(&mut rng, a, b);
                crossed += usize::from(c1.path != a.path && c1.path != b.path);
                let mut m = c1.clone();
                ops.mutate(&mut rng, &mut m);
                mutated += usize::from(m.path != c1.path);
                for c in [&m, &c2] {
                    checked += 1;
                    let (points, ev) = evaluate(&g, &c.path);
                    assert!(ev.feasible(), "seed {seed}: {:?} {ev:?}", c.path);
                    assert_eq!(c.moves.len() + 1, c.path.len());
                    let times: Vec<f64> = points.iter().map(|p| p.t_h).collect();
                    assert_eq!(c.times, times, "seed {seed}");
                    assert_eq!(c.arrival_h.to_bits(), ev.arrival_h.to_bits());
                }
            }
        }
        assert!(checked > 500, "{checked}");
        assert!(crossed > 5 && mutated > 5, "{crossed} {mutated}");
    }

    #[test]
    fn runs_repeat_report_every_generation_and_cancel() {
        let g = graph(1, 0.1).expect("graph");
        let p = GaParams {
            population: 12,
            generations: 15,
            ..GaParams::default()
        };
        let mut seen = 0;
        let out = {
            let mut ctl = RunCtl {
                cancel: None,
                deadline: Default::default(),
                on_progress: Some(Box::new(|pr: &Progress<'_>| {
                    seen += 1;
                    assert_eq!(pr.iteration, seen);
                })),
            };
            Ga4::new(p.clone()).plan(&g, 4, &mut ctl)
        };
        assert_eq!(seen, 15);
        let again = Ga4::new(p.clone()).plan(&g, 4, &mut RunCtl::default());
        assert_eq!(out.best.as_ref().map(|b| &b.path), again.best.as_ref().map(|b| &b.path));
        assert!(out.best.is_some_and(|b| b.eval.feasible()));
        let flag = std::sync::atomic::AtomicBool::new(true);
        let mut ctl = RunCtl {
            cancel: Some(&flag),
            deadline: Default::default(),
            on_progress: None,
        };
        assert_eq!(Ga4::new(p).plan(&g, 4, &mut ctl).outcome.status, Status::Cancelled);
    }
}
