//! GA on the time-dependent graph ([`TimeGraph`]): evolving weather, flight
//! levels, or both.
//!
//! The static genetic algorithm ([`crate::planner::ga`]) with the same
//! parameters and operators, on the graph IIWD's 4D drops and ACO's 4D ants
//! flow on ([`super::iiwd`], [`super::aco`]):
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

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::graph::TimeGraph;
use super::iiwd::{Run4, bound_weight, goal_along, goal_bound_label};
use super::path::evaluate;
use crate::evolve::optimal4d::{self, ToGo4, Weight};
use crate::grid::haversine_km;
use crate::mission::{GaParams, GoalBound};
use crate::planner::{Fates, Found, Outcome, Progress, RunCtl, Status};

/// Junctions tried per child.
const CROSSOVER_TRIES: usize = 8;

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

/// Where a walk heads and how its moves are weighted.
#[derive(Clone, Copy)]
enum Toward {
    /// The destination, along the least time to go, in range by the least
    /// length to go.
    Dest,
    /// A point of the path being re-routed, by the great-circle decrease per
    /// km; `out` is the move that must follow it.
    Point {
        cell: usize,
        level: usize,
        out: Option<usize>,
    },
}

/// Where a walk starts: a point with its clock and what was flown before.
#[derive(Clone, Copy)]
struct Origin {
    cell: usize,
    level: usize,
    t: f64,
    prev: Option<usize>,
    changes: usize,
    dist: f64,
}

/// A candidate move.
#[derive(Debug, Clone, Copy)]
struct Cand {
    m: usize,
    to: usize,
    l2: usize,
    t2: f64,
    weight: f64,
}

/// Scratch space and bounds of the operators.
struct Ops<'g> {
    g: &'g TimeGraph,
    p: &'g GaParams,
    /// The goal term's bound: the least time to go (the 4D optimum's exact
    /// bound) or length to go, as `goal_bound` says.
    goal_go: &'g ToGo4,
    len_go: &'g ToGo4,
    /// Marks of the cells a walk may not enter (stamped).
    used: Vec<u32>,
    /// Position of each marked cell in the second parent (crossover).
    pos: Vec<u32>,
    stamp: u32,
    cand: Vec<Cand>,
}

impl<'g> Ops<'g> {
    fn state(&self, cell: usize, l: usize, m: usize) -> usize {
        (cell * self.g.n_levels() + l) * self.g.n_moves + m
    }

    /// A fresh set of marks.
    fn clear(&mut self) {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.used.fill(0);
            self.stamp = 1;
        }
    }

    fn mark(&mut self, c: usize) {
        self.used[c] = self.stamp;
    }

    fn marked(&self, c: usize) -> bool {
        self.used[c] == self.stamp
    }

    /// A random walk with its clock from `from` toward `to` in at most
    /// `steps` moves, over cells not marked: the points after `from`, the
    /// last being the target, or `None` when it does not arrive.
    fn walk(&mut self, rng: &mut ChaCha8Rng, from: Origin, to: Toward, steps: usize) -> Option<Vec<(usize, usize)>> {
        let g = self.g;
        let beta = self.p.init_beta;
        let (target, t_level, out) = match to {
            Toward::Dest => (g.dest, None, None),
            Toward::Point { cell, level, out } => (cell, Some(level), out),
        };
        let (tla, tlo) = g.latlon(target);
        let gc = |c: usize| {
            let (la, lo) = g.latlon(c);
            haversine_km(la, lo, tla, tlo)
        };
        let Origin {
            mut cell,
            mut level,
            mut t,
            mut prev,
            mut changes,
            mut dist,
        } = from;
        let mut out_path = Vec::new();
        for _ in 0..steps {
            self.cand.clear();
            let here_go = match prev {
                None => self.goal_go.at_start,
                Some(m) => self.goal_go.per_state[self.state(cell, level, m)],
            };
            let here_gc = gc(cell);
            let mut total = 0.0;
            for m in 0..g.n_moves {
                if !g.turn_ok(prev, m) || !g.long_enough(cell, m) {
                    continue;
                }
                let Some(c2) = g.step(cell, m) else { continue };
                if c2 == target {
                    if out.is_some_and(|o| !g.turn_ok(Some(m), o)) {
                        continue;
                    }
                } else if self.marked(c2) {
                    continue;
                }
                let d2 = dist + g.dist_km(cell, m);
                for l2 in g.level_options(level) {
                    if changes + usize::from(l2 != level) > g.spec.max_changes {
                        continue;
                    }
                    if c2 == target && t_level.is_some_and(|tl| tl != l2) {
                        continue;
                    }
                    if matches!(to, Toward::Dest) {
                        let rest = if c2 == g.dest {
                            0.0
                        } else {
                            self.len_go.per_state[self.state(c2, l2, m)]
                        };
                        if d2 + rest > g.l_max_km {
                            continue;
                        }
                    }
                    let Some(t2) = g.arrive(level, cell, m, l2, t) else {
                        continue;
                    };
                    let dt = (t2 - t).max(1e-12);
                    let goal = match to {
                        Toward::Dest => {
                            let there = if c2 == g.dest {
                                0.0
                            } else {
                                self.goal_go.per_state[self.state(c2, l2, m)]
                            };
                            goal_along(self.p.goal_bound, beta, here_go, there, dt, g.dist_km(cell, m))
                        }
                        Toward::Point { .. } => {
                            let progress = ((here_gc - gc(c2)) / g.dist_km(cell, m)).min(1.0);
                            (beta * (progress - 1.0)).exp()
                        }
                    };
                    // The static GA's walk weight: goal / h, h of (17) at
                    // the risk of the destination when the move arrives.
                    let w = goal / crate::meteo::difficulty(g.dist_km(cell, m), g.risk_at(l2, c2, t2));
                    if !(w.is_finite() && w > 0.0) {
                        continue;
                    }
                    total += w;
                    self.cand.push(Cand {
                        m,
                        to: c2,
                        l2,
                        t2,
                        weight: w,
                    });
                }
            }
            if self.cand.is_empty() {
                return None;
            }
            let mut r = rng.random::<f64>() * total;
            let mut pick = self.cand.len() - 1;
            for (i, c) in self.cand.iter().enumerate() {
                if r < c.weight {
                    pick = i;
                    break;
                }
                r -= c.weight;
            }
            let c = self.cand[pick];
            dist += g.dist_km(cell, c.m);
            changes += usize::from(c.l2 != level);
            t = c.t2;
            prev = Some(c.m);
            cell = c.to;
            level = c.l2;
            out_path.push((cell, level));
            if cell == target {
                return Some(out_path);
            }
            self.mark(cell);
        }
        None
    }

    /// `a` up to its point `i`, then `b` after its point `j` (the same
    /// point), re-timed.
    fn splice(&mut self, a: &Individual, i: usize, b: &Individual, j: usize) -> Option<Individual> {
        let g = self.g;
        if !g.turn_ok(Some(a.moves[i - 1]), b.moves[j]) {
            return None;
        }
        self.clear();
        for &(c, _) in &a.path[..=i] {
            self.mark(c);
        }
        if b.path[j + 1..].iter().any(|&(c, _)| self.marked(c)) {
            return None;
        }
        if a.dists[i] + (b.dists[b.dists.len() - 1] - b.dists[j]) > g.l_max_km {
            return None;
        }
        let mut path = a.path[..=i].to_vec();
        path.extend_from_slice(&b.path[j + 1..]);
        Individual::new(g, path)
    }

    /// Two children of `a` and `b` (copies when no junction works).
    fn crossover(&mut self, rng: &mut ChaCha8Rng, a: &Individual, b: &Individual) -> (Individual, Individual) {
        // Points shared by both, inner to both paths: (index in a, in b).
        // A path passes a cell once, so b's position of each cell is kept
        // in the marks' stamp and `pos`.
        self.clear();
        let last_b = b.path.len() - 1;
        for (j, &(c, _)) in b.path.iter().enumerate().take(last_b).skip(1) {
            self.mark(c);
            self.pos[c] = j as u32;
        }
        let last_a = a.path.len() - 1;
        let shared: Vec<(usize, usize)> = (1..last_a)
            .filter(|&i| self.marked(a.path[i].0))
            .map(|i| (i, self.pos[a.path[i].0] as usize))
            .filter(|&(i, j)| a.path[i].1 == b.path[j].1)
            .collect();
        let child = |ops: &mut Self, rng: &mut ChaCha8Rng, first: &Individual, second: &Individual, flip: bool| {
            for _ in 0..CROSSOVER_TRIES.min(shared.len()) {
                let (i, j) = shared[rng.random_range(0..shared.len())];
                let (i, j) = if flip { (j, i) } else { (i, j) };
                if let Some(c) = ops.splice(first, i, second, j) {
                    return c;
                }
            }
            first.clone()
        };
        let c1 = child(self, rng, a, b, false);
        let c2 = child(self, rng, b, a, true);
        (c1, c2)
    }

    /// Re-routes a stretch of `x` by a random walk with the clock between
    /// its ends; leaves `x` unchanged when the walk fails or the re-timed
    /// child is not feasible.
    fn mutate(&mut self, rng: &mut ChaCha8Rng, x: &mut Individual) {
        let len = x.path.len();
        if len < 3 {
            return;
        }
        let i = rng.random_range(0..len - 2);
        let k = rng.random_range(2..=self.p.segment_max.max(2));
        let j = (i + k).min(len - 1);
        let (tc, tl) = x.path[j];
        let out = (j + 1 < len).then(|| x.moves[j]);
        self.clear();
        for &(c, _) in x.path[..=i].iter().chain(&x.path[j + 1..]) {
            self.mark(c);
        }
        let changes = x.path[..=i].windows(2).filter(|w| w[0].1 != w[1].1).count();
        let from = Origin {
            cell: x.path[i].0,
            level: x.path[i].1,
            t: x.times[i],
            prev: (i > 0).then(|| x.moves[i - 1]),
            changes,
            dist: x.dists[i],
        };
        let to = Toward::Point {
            cell: tc,
            level: tl,
            out,
        };
        let Some(seg) = self.walk(rng, from, to, 2 * (j - i) + 4) else {
            return;
        };
        let mut path = x.path[..=i].to_vec();
        path.extend_from_slice(&seg);
        path.extend_from_slice(&x.path[j + 1..]);
        if let Some(y) = Individual::new(self.g, path) {
            *x = y;
        }
    }
}

/// The fittest of `size` individuals drawn with replacement.
fn tournament<'a>(rng: &mut ChaCha8Rng, pop: &'a [Individual], size: usize) -> &'a Individual {
    let mut best = rng.random_range(0..pop.len());
    for _ in 1..size {
        let k = rng.random_range(0..pop.len());
        if pop[k].arrival_h < pop[best].arrival_h {
            best = k;
        }
    }
    &pop[best]
}

fn found(g: &TimeGraph, x: &Individual, iteration: usize) -> Found {
    let (points, eval) = evaluate(g, &x.path);
    Found {
        path: x.path.iter().map(|p| p.0).collect(),
        eval: eval.as_evaluation(),
        iteration,
        timing: Some(points),
    }
}

/// Distinct paths among a population.
fn distinct(pop: &[Individual]) -> usize {
    let mut paths: Vec<&[(usize, usize)]> = pop.iter().map(|x| x.path.as_slice()).collect();
    paths.sort();
    paths.dedup();
    paths.len()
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
        let p = self.params.clone();
        let outcome = |best: Option<Found>, status, iterations, last_fates, work| Outcome {
            algorithm: "ga",
            variant: self.variant(),
            best,
            status,
            iterations,
            last_fates,
            work,
            proven_optimal: false,
        };
        let none = |status| Run4 {
            outcome: outcome(None, status, 0, Fates::default(), 0),
            best: None,
        };
        if ctl.cancelled() {
            return none(Status::Cancelled);
        }
        let Some(len_go) = optimal4d::to_go(g, Weight::Length, ctl) else {
            return none(Status::Cancelled);
        };
        let time_go = match p.goal_bound {
            GoalBound::Time => match optimal4d::to_go(g, bound_weight(p.goal_bound), ctl) {
                Some(t) => Some(t),
                None => return none(Status::Cancelled),
            },
            GoalBound::Length => None,
        };
        let step_max = if p.step_max == 0 {
            4 * (g.rows + g.cols)
        } else {
            p.step_max
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut ops = Ops {
            g,
            p: &p,
            goal_go: time_go.as_ref().unwrap_or(&len_go),
            len_go: &len_go,
            used: vec![0; g.n_cells()],
            pos: vec![0; g.n_cells()],
            stamp: 0,
            cand: Vec::with_capacity(3 * g.n_moves),
        };
        // The first population.
        let start = Origin {
            cell: g.start,
            level: g.spec.start_level,
            t: g.spec.depart_h,
            prev: None,
            changes: 0,
            dist: 0.0,
        };
        let mut pop: Vec<Individual> = Vec::with_capacity(p.population);
        let mut walks = 0u64;
        for _ in 0..p.population {
            for _ in 0..p.init_tries {
                walks += 1;
                ops.clear();
                ops.mark(g.start);
                if let Some(rest) = ops.walk(&mut rng, start, Toward::Dest, step_max) {
                    let mut path = vec![(g.start, g.spec.start_level)];
                    path.extend(rest);
                    if let Some(x) = Individual::new(g, path) {
                        pop.push(x);
                        break;
                    }
                }
            }
        }
        if pop.is_empty() {
            return Run4 {
                outcome: outcome(None, Status::NoFeasiblePath, 0, Fates::default(), walks),
                best: None,
            };
        }
        let arrived = pop.len();
        while pop.len() < p.population {
            let k = rng.random_range(0..arrived);
            pop.push(pop[k].clone());
        }
        let fates = Fates {
            arrived: p.population,
            ..Fates::default()
        };
        let mut best: Option<(Individual, usize)> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        for it in 1..=p.generations {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            // Fastest first; the sort is stable, so ties keep their order.
            pop.sort_by(|a, b| a.arrival_h.total_cmp(&b.arrival_h));
            let mut next: Vec<Individual> = pop[..p.elite.min(pop.len())].to_vec();
            while next.len() < p.population {
                let a = tournament(&mut rng, &pop, p.tournament);
                let b = tournament(&mut rng, &pop, p.tournament);
                let (mut c1, mut c2) = if rng.random::<f64>() < p.crossover_rate {
                    ops.crossover(&mut rng, a, b)
                } else {
                    (a.clone(), b.clone())
                };
                for c in [&mut c1, &mut c2] {
                    if rng.random::<f64>() < p.mutation_rate {
                        ops.mutate(&mut rng, c);
                    }
                }
                next.push(c1);
                if next.len() < p.population {
                    next.push(c2);
                }
            }
            pop = next;
            let gen_best = pop
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.arrival_h.total_cmp(&b.1.arrival_h).then(a.0.cmp(&b.0)))
                .map(|(_, x)| x);
            if let Some(x) = gen_best
                && best.as_ref().is_none_or(|(b, _)| x.arrival_h < b.arrival_h)
            {
                best = Some((x.clone(), it));
            }
            iterations = it;
            if ctl.wants_progress() {
                let gen_found = gen_best.map(|x| found(g, x, it));
                let best_found = best.as_ref().map(|(x, i)| found(g, x, *i));
                ctl.report(&Progress {
                    iteration: it,
                    total: p.generations,
                    best: best_found.as_ref(),
                    iteration_best: gen_found.as_ref(),
                    fates,
                    distinct: distinct(&pop),
                    soil: None,
                    visits: None,
                });
            }
        }
        let work = walks + (iterations * p.population) as u64;
        Run4::finish(
            g,
            best.map(|(x, it)| (x.path, it)),
            outcome(None, status, iterations, fates, work),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::graph::tests::graph_of;
    use crate::grid::{PlanningGrid, testgrid};

    /// A one-level graph over five products of random weather (cells
    /// blocked at random in each), on the endpoints of the first.
    fn graph(seed: u64, blocked: f64) -> Option<TimeGraph> {
        let params = testgrid::params(45.0, 4000.0, 8);
        let grids: Vec<PlanningGrid> = (0..5)
            .map(|k| testgrid::random(seed * 10 + k, 9, 11, blocked, params.clone()))
            .collect::<Option<_>>()?;
        Some(graph_of(&grids, &[0.0, 1.0, 2.5, 4.0, 40.0]))
    }

    /// Up to `n` arrived walks of the first population's kind.
    fn walks(ops: &mut Ops<'_>, rng: &mut ChaCha8Rng, n: usize) -> Vec<Individual> {
        let g = ops.g;
        let start = Origin {
            cell: g.start,
            level: 0,
            t: 0.0,
            prev: None,
            changes: 0,
            dist: 0.0,
        };
        let mut pop = Vec::new();
        for _ in 0..4 * n {
            ops.clear();
            ops.mark(g.start);
            if let Some(rest) = ops.walk(rng, start, Toward::Dest, 200) {
                let mut path = vec![(g.start, 0)];
                path.extend(rest);
                pop.extend(Individual::new(g, path));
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
            let mut ops = Ops {
                g: &g,
                p: &p,
                goal_go: &time_go,
                len_go: &len_go,
                used: vec![0; g.n_cells()],
                pos: vec![0; g.n_cells()],
                stamp: 0,
                cand: Vec::new(),
            };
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
            on_progress: None,
        };
        assert_eq!(Ga4::new(p).plan(&g, 4, &mut ctl).outcome.status, Status::Cancelled);
    }
}
