//! A genetic algorithm over paths (the `ga` baseline of the paper's Table 2).
//!
//! - **Encoding**: the path itself, the sequence of cells from the start to
//!   the destination, so any feasible path can be expressed. Every individual
//!   is feasible (C1-C5, no cell twice): operators that would break a
//!   constraint are rejected, never repaired into something else.
//! - **First population**: `population` random walks over IIWD's candidate
//!   set ([`super::walk`]), each move drawn with probability proportional to
//!   the goal-directed term (beta `init_beta`) over h, IIWD's desirability
//!   without soil; a walk that does not arrive is retried up to `init_tries`
//!   times. If fewer arrive, the ones that did are copied to fill the
//!   population; if none do, the run ends with no feasible path.
//! - **Fitness**: the flight time (less is fitter).
//! - **Selection**: tournaments of `tournament` individuals drawn with
//!   replacement; the `elite` fastest go to the next generation unchanged.
//! - **Crossover at shared cells** (probability `crossover_rate`): a cell
//!   that both parents pass through (not the start or the destination) is
//!   the junction; a child is one parent's path up to it and the other's
//!   after it. A child is kept only if the turn at the junction honours C2,
//!   no cell repeats and its length honours C3; up to 8 junctions are tried
//!   per child, and a child with none is a copy of its first parent.
//! - **Mutation by local re-routing** (probability `mutation_rate`): a
//!   stretch of at most `segment_max` moves is replaced by a random walk
//!   between its ends (drawn as the first population's walks, toward the
//!   stretch's far end), which must avoid the rest of the path, leave the far
//!   end within the turn limit and keep C3; a failed re-routing leaves the
//!   child as it was.
//!
//! One generation is one iteration; the defaults give GA IIWD's budget (50
//! individuals, 500 generations).
//!
//! The loop, selection, crossover and the choice of the stretch a mutation
//! re-routes are written once here ([`evolve`]), over a graph abstraction
//! ([`GaGraph`]: its walks, its turn limit, what makes a path an
//! individual); the frozen grid ([`Grid2`]) is one such graph, the
//! time-dependent graph of evolving weather and flight levels
//! ([`crate::evolve::ga`]) another.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::walk::{self, Fate, Moves, Step, Visited, Walker, roulette};
use super::{Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use crate::grid::{PlanningGrid, haversine_km};
use crate::mission::{GaParams, GoalMeasure};

/// Junctions tried per child.
const CROSSOVER_TRIES: usize = 8;

/// The GA planner.
pub struct Ga {
    pub params: GaParams,
}

impl Ga {
    pub fn new(params: GaParams) -> Ga {
        Ga { params }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        format!(
            "population {}, crossover {}, mutation {}, tournament {}, elite {}",
            p.population, p.crossover_rate, p.mutation_rate, p.tournament, p.elite
        )
    }
}

/// A feasible path a GA evolves: its points, the moves between them and
/// its fitness.
pub(crate) trait Genome: Clone {
    /// A point of a path: a cell, or a (cell, level).
    type Node: Copy + PartialEq + Hash;
    fn nodes(&self) -> &[Self::Node];
    /// moves()[k] leads from nodes()[k] to nodes()[k + 1].
    fn moves(&self) -> &[usize];
    /// The path's flight time (hours; less is fitter).
    fn time_h(&self) -> f64;
}

/// What the GA needs of the graph it evolves paths on.
pub(crate) trait GaGraph {
    type Ind: Genome;
    fn n_cells(&self) -> usize;
    /// The cell of a point (a path passes each cell once).
    fn cell(&self, n: <Self::Ind as Genome>::Node) -> usize;
    /// Whether move `m` may follow `m_in` (C2).
    fn turn_ok(&self, m_in: Option<usize>, m: usize) -> bool;
    /// One walk of the first population from the start: `None` when it
    /// did not arrive, `Some(None)` when it arrived but is no individual.
    fn first_walk(&mut self, rng: &mut ChaCha8Rng) -> Option<Option<Self::Ind>>;
    /// The individual of a path and its moves, when it is feasible.
    fn individual(&self, path: Vec<<Self::Ind as Genome>::Node>, moves: Vec<usize>) -> Option<Self::Ind>;
    /// A random walk from point `i` of `x` to its point `j` over cells not
    /// in `used` (marking the cells it passes), in at most `steps` moves,
    /// drawn toward point `j`: the points after `i` up to `j` and the moves
    /// to them, or `None` when it does not arrive.
    #[allow(clippy::type_complexity)]
    fn reroute(
        &mut self,
        rng: &mut ChaCha8Rng,
        x: &Self::Ind,
        i: usize,
        j: usize,
        used: &mut Visited,
        steps: usize,
    ) -> Option<(Vec<<Self::Ind as Genome>::Node>, Vec<usize>)>;
    /// The result of an individual found at `iteration`.
    fn found(&self, x: &Self::Ind, iteration: usize) -> Found;
}

/// How a GA run ended: its best individual and the iteration that found
/// it, and the rest of an [`Outcome`].
pub(crate) struct GaRun<I> {
    pub best: Option<(I, usize)>,
    pub status: Status,
    pub iterations: usize,
    pub fates: Fates,
    pub work: u64,
}

/// One feasible path on the frozen grid.
#[derive(Debug, Clone, PartialEq)]
struct Individual {
    path: Vec<usize>,
    /// moves[k] leads from path[k] to path[k + 1].
    moves: Vec<usize>,
    dist_km: f64,
    time_h: f64,
}

impl Individual {
    /// An individual from cells and moves, with C3 checked and sums taken in
    /// path order from the edge table; `None` when a move is not an edge or
    /// the length exceeds L_max.
    fn new(grid: &PlanningGrid, path: Vec<usize>, moves: Vec<usize>) -> Option<Individual> {
        let (mut d, mut t) = (0.0, 0.0);
        for (k, &m) in moves.iter().enumerate() {
            let e = grid.edge(path[k], m)?;
            d += e.dist_km;
            t += e.time_h;
        }
        (d <= grid.params.l_max_km).then_some(Individual {
            path,
            moves,
            dist_km: d,
            time_h: t,
        })
    }
}

impl Genome for Individual {
    type Node = usize;
    fn nodes(&self) -> &[usize] {
        &self.path
    }
    fn moves(&self) -> &[usize] {
        &self.moves
    }
    fn time_h(&self) -> f64 {
        self.time_h
    }
}

/// The frozen grid as a GA's graph: walks over IIWD's candidate set
/// ([`super::walk`]) drawn by goal / h, re-routings toward a point by the
/// great-circle decrease per km over h.
struct Grid2<'g> {
    grid: &'g PlanningGrid,
    moves: Moves,
    /// The goal term per edge (`init_beta`, along the least length to go).
    goal: Vec<f64>,
    beta: f64,
    step_max: usize,
    walker: Walker,
    cand: Vec<Step>,
    weights: Vec<f64>,
}

impl<'g> Grid2<'g> {
    fn new(grid: &'g PlanningGrid, p: &GaParams) -> Grid2<'g> {
        let moves = Moves::new(grid);
        let goal = walk::goal_terms(grid, p.init_beta, GoalMeasure::Path, moves.length_to_go());
        Grid2 {
            grid,
            moves,
            goal,
            beta: p.init_beta,
            step_max: walk::step_max(grid, p.step_max),
            walker: Walker::new(grid),
            cand: Vec::with_capacity(grid.n_moves()),
            weights: Vec::with_capacity(grid.n_moves()),
        }
    }
}

impl GaGraph for Grid2<'_> {
    type Ind = Individual;

    fn n_cells(&self) -> usize {
        self.grid.n_cells()
    }

    fn cell(&self, n: usize) -> usize {
        n
    }

    fn turn_ok(&self, m_in: Option<usize>, m: usize) -> bool {
        self.grid.turn_ok(m_in, m)
    }

    fn first_walk(&mut self, rng: &mut ChaCha8Rng) -> Option<Option<Individual>> {
        let (grid, n, goal) = (self.grid, self.grid.n_moves(), &self.goal);
        let w = self.walker.random_walk(grid, &self.moves, self.step_max, rng, |c, s| {
            goal[c * n + s.m] / s.edge.h_km
        });
        (w.fate == Fate::Arrived).then(|| Individual::new(grid, w.path, w.moves))
    }

    fn individual(&self, path: Vec<usize>, moves: Vec<usize>) -> Option<Individual> {
        Individual::new(self.grid, path, moves)
    }

    fn reroute(
        &mut self,
        rng: &mut ChaCha8Rng,
        x: &Individual,
        i: usize,
        j: usize,
        used: &mut Visited,
        steps: usize,
    ) -> Option<(Vec<usize>, Vec<usize>)> {
        let g = self.grid;
        let target = x.path[j];
        let out_move = (j + 1 < x.path.len()).then(|| x.moves[j]);
        let (tla, tlo) = g.latlon(target);
        let mut cur = x.path[i];
        let mut prev = (i > 0).then(|| x.moves[i - 1]);
        let mut seg = Vec::new();
        let mut seg_moves = Vec::new();
        for _ in 0..steps {
            self.cand.clear();
            self.weights.clear();
            let mut total = 0.0;
            let (la, lo) = g.latlon(cur);
            let here = haversine_km(la, lo, tla, tlo);
            for m in 0..g.n_moves() {
                if !g.turn_ok(prev, m) {
                    continue;
                }
                let Some(e) = g.edge(cur, m) else { continue };
                let to = e.to as usize;
                if to == target {
                    if out_move.is_some_and(|o| !g.turn_ok(Some(m), o)) {
                        continue;
                    }
                } else if used.contains(to) {
                    continue;
                }
                let (la2, lo2) = g.latlon(to);
                let progress = ((here - haversine_km(la2, lo2, tla, tlo)) / e.dist_km).min(1.0);
                let w = (self.beta * (progress - 1.0)).exp() / e.h_km;
                total += w;
                self.cand.push(Step { m, edge: e });
                self.weights.push(w);
            }
            if self.cand.is_empty() {
                return None;
            }
            let pick = if total > 0.0 {
                roulette(rng, self.weights.iter().copied(), total, self.cand.len())
            } else {
                rng.random_range(0..self.cand.len())
            };
            let s = self.cand[pick];
            cur = s.edge.to as usize;
            prev = Some(s.m);
            seg.push(cur);
            seg_moves.push(s.m);
            if cur == target {
                return Some((seg, seg_moves));
            }
            used.insert(cur);
        }
        None
    }

    fn found(&self, x: &Individual, iteration: usize) -> Found {
        found(self.grid, x, iteration)
    }
}

/// The result of an individual on `grid`.
fn found(grid: &PlanningGrid, x: &Individual, iteration: usize) -> Found {
    Found {
        timing: None,
        path: x.path.clone(),
        eval: grid.evaluate(&x.path),
        iteration,
    }
}

/// The operators over a graph, with their scratch space.
pub(crate) struct Ops<'p, S> {
    pub space: S,
    p: &'p GaParams,
    /// Position of each cell in the second parent (crossover).
    pos: Vec<u32>,
    in_b: Visited,
    used: Visited,
}

impl<'p, S: GaGraph> Ops<'p, S> {
    pub(crate) fn new(space: S, p: &'p GaParams) -> Ops<'p, S> {
        let n = space.n_cells();
        Ops {
            space,
            p,
            pos: vec![0; n],
            in_b: Visited::new(n),
            used: Visited::new(n),
        }
    }

    /// `a` up to its point `i`, then `b` after its point `j` (the same
    /// point), when the turn at the junction honours C2, no cell repeats
    /// and the graph takes the child as an individual.
    fn splice(&mut self, a: &S::Ind, i: usize, b: &S::Ind, j: usize) -> Option<S::Ind> {
        let s = &self.space;
        if !s.turn_ok(Some(a.moves()[i - 1]), b.moves()[j]) {
            return None;
        }
        self.used.clear();
        for &n in &a.nodes()[..=i] {
            self.used.insert(s.cell(n));
        }
        if b.nodes()[j + 1..].iter().any(|&n| self.used.contains(s.cell(n))) {
            return None;
        }
        let mut path = a.nodes()[..=i].to_vec();
        path.extend_from_slice(&b.nodes()[j + 1..]);
        let mut moves = a.moves()[..i].to_vec();
        moves.extend_from_slice(&b.moves()[j..]);
        s.individual(path, moves)
    }

    /// Two children of `a` and `b` (copies when no junction works).
    pub(crate) fn crossover(&mut self, rng: &mut ChaCha8Rng, a: &S::Ind, b: &S::Ind) -> (S::Ind, S::Ind) {
        // Points both pass through, inner to both paths: (index in a, in b).
        self.in_b.clear();
        let (na, nb) = (a.nodes(), b.nodes());
        for (j, &n) in nb.iter().enumerate().take(nb.len() - 1).skip(1) {
            let c = self.space.cell(n);
            self.in_b.insert(c);
            self.pos[c] = j as u32;
        }
        let shared: Vec<(usize, usize)> = (1..na.len() - 1)
            .filter(|&i| self.in_b.contains(self.space.cell(na[i])))
            .map(|i| (i, self.pos[self.space.cell(na[i])] as usize))
            .filter(|&(i, j)| na[i] == nb[j])
            .collect();
        let child = |ops: &mut Self, rng: &mut ChaCha8Rng, first: &S::Ind, second: &S::Ind, flip: bool| {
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

    /// Re-routes a stretch of at most `segment_max` moves of `x` by a random
    /// walk between its ends that avoids the rest of the path; leaves `x`
    /// unchanged when the walk fails or the graph does not take the child.
    pub(crate) fn mutate(&mut self, rng: &mut ChaCha8Rng, x: &mut S::Ind) {
        let len = x.nodes().len();
        if len < 3 {
            return;
        }
        let i = rng.random_range(0..len - 2);
        let k = rng.random_range(2..=self.p.segment_max.max(2));
        let j = (i + k).min(len - 1);
        self.used.clear();
        for &n in x.nodes()[..=i].iter().chain(&x.nodes()[j + 1..]) {
            self.used.insert(self.space.cell(n));
        }
        let Some((seg, seg_moves)) = self.space.reroute(rng, x, i, j, &mut self.used, 2 * (j - i) + 4) else {
            return;
        };
        let mut path = x.nodes()[..=i].to_vec();
        path.extend_from_slice(&seg);
        path.extend_from_slice(&x.nodes()[j + 1..]);
        let mut moves = x.moves()[..i].to_vec();
        moves.extend_from_slice(&seg_moves);
        moves.extend_from_slice(&x.moves()[j..]);
        if let Some(y) = self.space.individual(path, moves) {
            *x = y;
        }
    }
}

/// The fittest of `size` individuals drawn with replacement.
fn tournament<'a, I: Genome>(rng: &mut ChaCha8Rng, pop: &'a [I], size: usize) -> &'a I {
    let mut best = rng.random_range(0..pop.len());
    for _ in 1..size {
        let k = rng.random_range(0..pop.len());
        if pop[k].time_h() < pop[best].time_h() {
            best = k;
        }
    }
    &pop[best]
}

/// Distinct paths among a population.
fn distinct<I: Genome>(pop: &[I]) -> usize {
    walk::count_distinct(
        pop.iter()
            .map(|x| {
                let mut h = DefaultHasher::new();
                x.nodes().hash(&mut h);
                h.finish()
            })
            .collect(),
    )
}

/// The GA on graph `space` with `seed`: the first population, then
/// `generations` generations of elitism, tournaments, crossover and
/// mutation (the module's text), reporting each to `ctl`.
pub(crate) fn evolve<S: GaGraph>(space: S, p: &GaParams, seed: u64, ctl: &mut RunCtl<'_>) -> GaRun<S::Ind> {
    let mut ops = Ops::new(space, p);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut run = GaRun {
        best: None,
        status: Status::Done,
        iterations: 0,
        fates: Fates::default(),
        work: 0,
    };
    // The first population.
    let mut pop: Vec<S::Ind> = Vec::with_capacity(p.population);
    let mut walks = 0u64;
    for _ in 0..p.population {
        for _ in 0..p.init_tries {
            walks += 1;
            if let Some(x) = ops.space.first_walk(&mut rng) {
                pop.extend(x);
                break;
            }
        }
    }
    if pop.is_empty() {
        run.status = Status::NoFeasiblePath;
        run.work = walks;
        return run;
    }
    let arrived = pop.len();
    while pop.len() < p.population {
        let k = rng.random_range(0..arrived);
        pop.push(pop[k].clone());
    }
    run.fates = Fates {
        arrived: p.population,
        ..Fates::default()
    };
    for it in 1..=p.generations {
        if ctl.cancelled() {
            run.status = Status::Cancelled;
            break;
        }
        // Fastest first; the sort is stable, so ties keep their order.
        pop.sort_by(|a, b| a.time_h().total_cmp(&b.time_h()));
        let mut next: Vec<S::Ind> = pop[..p.elite.min(pop.len())].to_vec();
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
            .min_by(|a, b| a.1.time_h().total_cmp(&b.1.time_h()).then(a.0.cmp(&b.0)))
            .map(|(_, x)| x);
        if let Some(x) = gen_best
            && run.best.as_ref().is_none_or(|(b, _)| x.time_h() < b.time_h())
        {
            run.best = Some((x.clone(), it));
        }
        run.iterations = it;
        if ctl.wants_progress() {
            let gen_found = gen_best.map(|x| ops.space.found(x, it));
            let best_found = run.best.as_ref().map(|(x, i)| ops.space.found(x, *i));
            ctl.report(&Progress {
                iteration: it,
                total: p.generations,
                best: best_found.as_ref(),
                iteration_best: gen_found.as_ref(),
                fates: run.fates,
                distinct: distinct(&pop),
                soil: None,
                visits: None,
            });
        }
    }
    run.work = walks + (run.iterations * p.population) as u64;
    run
}

impl Planner for Ga {
    fn name(&self) -> &'static str {
        "ga"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let mut outcome = Outcome::cancelled("ga", self.variant());
        if ctl.cancelled() {
            return outcome;
        }
        let space = Grid2::new(grid, &self.params);
        let run = evolve(space, &self.params, seed, ctl);
        outcome.best = run.best.map(|(x, it)| found(grid, &x, it));
        outcome.status = run.status.or_no_path(&outcome.best);
        outcome.iterations = run.iterations;
        outcome.last_fates = run.fates;
        outcome.work = run.work;
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    fn small() -> GaParams {
        GaParams {
            population: 12,
            generations: 15,
            ..GaParams::default()
        }
    }

    #[test]
    fn operators_keep_every_individual_feasible() {
        let mut checked = 0;
        for seed in 0..40 {
            let Some(g) = testgrid::random(seed, 9, 11, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            let p = GaParams::default();
            let moves = Moves::new(&g);
            let goal = walk::goal_terms(&g, 4.0, GoalMeasure::Path, moves.length_to_go());
            let mut walker = Walker::new(&g);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let n = g.n_moves();
            let mut pop = Vec::new();
            for _ in 0..60 {
                let w = walker.random_walk(&g, &moves, 200, &mut rng, |c, s| goal[c * n + s.m]);
                if w.fate == Fate::Arrived {
                    pop.extend(Individual::new(&g, w.path, w.moves));
                }
            }
            if pop.len() < 2 {
                continue;
            }
            let mut ops = Ops::new(Grid2::new(&g, &p), &p);
            for k in 0..40 {
                let (a, b) = (&pop[k % pop.len()], &pop[(k * 7 + 1) % pop.len()]);
                let (mut c1, c2) = ops.crossover(&mut rng, a, b);
                ops.mutate(&mut rng, &mut c1);
                for c in [&c1, &c2] {
                    checked += 1;
                    let ev = g.evaluate(&c.path);
                    assert!(ev.feasible(), "seed {seed}: {:?} {ev:?}", c.path);
                    assert_eq!(c.moves.len() + 1, c.path.len());
                    assert_eq!(c.time_h.to_bits(), ev.metrics.flight_time_h.to_bits());
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    #[test]
    fn crossover_and_mutation_make_new_paths() {
        // On an open grid the operators do change paths.
        let g = testgrid::random(3, 12, 14, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let p = GaParams::default();
        let moves = Moves::new(&g);
        let goal = walk::goal_terms(&g, 2.0, GoalMeasure::Path, moves.length_to_go());
        let mut walker = Walker::new(&g);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = g.n_moves();
        let mut pop = Vec::new();
        while pop.len() < 20 {
            let w = walker.random_walk(&g, &moves, 200, &mut rng, |c, s| goal[c * n + s.m]);
            if w.fate == Fate::Arrived {
                pop.extend(Individual::new(&g, w.path, w.moves));
            }
        }
        let mut ops = Ops::new(Grid2::new(&g, &p), &p);
        let (mut crossed, mut mutated) = (0, 0);
        for k in 0..40 {
            let (a, b) = (&pop[k % 20], &pop[(k + 3) % 20]);
            let (c1, _) = ops.crossover(&mut rng, a, b);
            crossed += usize::from(c1.path != a.path && c1.path != b.path);
            let mut m = a.clone();
            ops.mutate(&mut rng, &mut m);
            mutated += usize::from(m.path != a.path);
        }
        assert!(crossed > 5 && mutated > 5, "{crossed} {mutated}");
    }

    #[test]
    fn runs_repeat_report_every_generation_and_cancel() {
        let g = testgrid::random(5, 9, 11, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let mut seen = 0;
        let out = {
            let mut ctl = RunCtl {
                cancel: None,
                deadline: Default::default(),
                on_progress: Some(Box::new(|p: &Progress<'_>| {
                    seen += 1;
                    assert_eq!(p.iteration, seen);
                })),
            };
            Ga::new(small()).plan(&g, 4, &mut ctl)
        };
        assert_eq!(seen, 15);
        let again = super::super::run(&mut Ga::new(small()), &g, 4);
        assert_eq!(out.best, again.best);
        let flag = std::sync::atomic::AtomicBool::new(true);
        let mut ctl = RunCtl {
            cancel: Some(&flag),
            deadline: Default::default(),
            on_progress: None,
        };
        assert_eq!(Ga::new(small()).plan(&g, 4, &mut ctl).status, Status::Cancelled);
    }
}
