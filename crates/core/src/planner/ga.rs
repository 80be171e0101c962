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

/// One feasible path.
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

/// Scratch space of the operators.
struct Ops<'g> {
    grid: &'g PlanningGrid,
    p: &'g GaParams,
    /// Position + 1 of each cell in the second parent (stamped).
    pos: Vec<u32>,
    pos_stamp: Vec<u32>,
    stamp: u32,
    used: Visited,
    cand: Vec<Step>,
    weights: Vec<f64>,
}

impl<'g> Ops<'g> {
    fn new(grid: &'g PlanningGrid, p: &'g GaParams) -> Ops<'g> {
        Ops {
            grid,
            p,
            pos: vec![0; grid.n_cells()],
            pos_stamp: vec![0; grid.n_cells()],
            stamp: 0,
            used: Visited::new(grid.n_cells()),
            cand: Vec::with_capacity(grid.n_moves()),
            weights: Vec::with_capacity(grid.n_moves()),
        }
    }

    /// `a` up to its cell `i`, then `b` after its cell `j` (the same cell).
    fn splice(&mut self, a: &Individual, i: usize, b: &Individual, j: usize) -> Option<Individual> {
        let g = self.grid;
        if !g.turn_ok(Some(a.moves[i - 1]), b.moves[j]) {
            return None;
        }
        self.used.clear();
        for &c in &a.path[..=i] {
            self.used.insert(c);
        }
        if b.path[j + 1..].iter().any(|&c| self.used.contains(c)) {
            return None;
        }
        let mut path = a.path[..=i].to_vec();
        path.extend_from_slice(&b.path[j + 1..]);
        let mut moves = a.moves[..i].to_vec();
        moves.extend_from_slice(&b.moves[j..]);
        Individual::new(g, path, moves)
    }

    /// Two children of `a` and `b` (copies when no junction works).
    fn crossover(&mut self, rng: &mut ChaCha8Rng, a: &Individual, b: &Individual) -> (Individual, Individual) {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.pos_stamp.fill(0);
            self.stamp = 1;
        }
        let last_b = b.path.len() - 1;
        for (j, &c) in b.path.iter().enumerate().take(last_b).skip(1) {
            self.pos[c] = j as u32;
            self.pos_stamp[c] = self.stamp;
        }
        let last_a = a.path.len() - 1;
        let shared: Vec<(usize, usize)> = (1..last_a)
            .filter(|&i| self.pos_stamp[a.path[i]] == self.stamp)
            .map(|i| (i, self.pos[a.path[i]] as usize))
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

    /// Re-routes a stretch of `x` by a random walk between its ends; leaves
    /// `x` unchanged when the walk fails.
    fn mutate(&mut self, rng: &mut ChaCha8Rng, x: &mut Individual) {
        let g = self.grid;
        let len = x.path.len();
        if len < 3 {
            return;
        }
        let i = rng.random_range(0..len - 2);
        let k = rng.random_range(2..=self.p.segment_max.max(2));
        let j = (i + k).min(len - 1);
        let target = x.path[j];
        let out_move = (j + 1 < len).then(|| x.moves[j]);
        self.used.clear();
        for &c in x.path[..=i].iter().chain(&x.path[j + 1..]) {
            self.used.insert(c);
        }
        let (tla, tlo) = g.latlon(target);
        let beta = self.p.init_beta;
        let mut cur = x.path[i];
        let mut prev = (i > 0).then(|| x.moves[i - 1]);
        let mut seg = Vec::new();
        let mut seg_moves = Vec::new();
        for _ in 0..2 * (j - i) + 4 {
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
                } else if self.used.contains(to) {
                    continue;
                }
                let (la2, lo2) = g.latlon(to);
                let progress = ((here - haversine_km(la2, lo2, tla, tlo)) / e.dist_km).min(1.0);
                let w = (beta * (progress - 1.0)).exp() / e.h_km;
                total += w;
                self.cand.push(Step { m, edge: e });
                self.weights.push(w);
            }
            if self.cand.is_empty() {
                return;
            }
            let pick = if total > 0.0 {
                roulette(rng, self.weights.iter().copied(), total, self.cand.len())
            } else {
                rng.random_range(0..self.cand.len())
            };
            let s = self.cand[pick];
            cur = s.edge.to as usize;
            prev = Some(s.m);
            seg_moves.push(s.m);
            if cur == target {
                let mut path = x.path[..=i].to_vec();
                path.extend_from_slice(&seg);
                path.extend_from_slice(&x.path[j..]);
                let mut moves = x.moves[..i].to_vec();
                moves.extend_from_slice(&seg_moves);
                moves.extend_from_slice(&x.moves[j..]);
                if let Some(y) = Individual::new(g, path, moves) {
                    *x = y;
                }
                return;
            }
            seg.push(cur);
            self.used.insert(cur);
        }
    }
}

/// The fittest of `size` individuals drawn with replacement.
fn tournament<'a>(rng: &mut ChaCha8Rng, pop: &'a [Individual], size: usize) -> &'a Individual {
    let mut best = rng.random_range(0..pop.len());
    for _ in 1..size {
        let k = rng.random_range(0..pop.len());
        if pop[k].time_h < pop[best].time_h {
            best = k;
        }
    }
    &pop[best]
}

fn found(grid: &PlanningGrid, x: &Individual, iteration: usize) -> Found {
    Found {
        timing: None,
        path: x.path.clone(),
        eval: grid.evaluate(&x.path),
        iteration,
    }
}

impl Planner for Ga {
    fn name(&self) -> &'static str {
        "ga"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let p = self.params.clone();
        let n = grid.n_moves();
        let moves = Moves::new(grid);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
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
        if ctl.cancelled() {
            return outcome(None, Status::Cancelled, 0, Fates::default(), 0);
        }
        // The first population.
        let goal = walk::goal_terms(grid, p.init_beta, GoalMeasure::Path, moves.length_to_go());
        let step_max = walk::step_max(grid, p.step_max);
        let mut walker = Walker::new(grid);
        let mut pop: Vec<Individual> = Vec::with_capacity(p.population);
        let mut walks = 0u64;
        for _ in 0..p.population {
            for _ in 0..p.init_tries {
                walks += 1;
                let w = walker.random_walk(grid, &moves, step_max, &mut rng, |c, s| goal[c * n + s.m] / s.edge.h_km);
                if w.fate == Fate::Arrived {
                    if let Some(x) = Individual::new(grid, w.path, w.moves) {
                        pop.push(x);
                    }
                    break;
                }
            }
        }
        if pop.is_empty() {
            return outcome(None, Status::NoFeasiblePath, 0, Fates::default(), walks);
        }
        let arrived = pop.len();
        while pop.len() < p.population {
            let k = rng.random_range(0..arrived);
            pop.push(pop[k].clone());
        }
        let mut ops = Ops::new(grid, &p);
        let mut best: Option<Found> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let fates = Fates {
            arrived: p.population,
            ..Fates::default()
        };
        for it in 1..=p.generations {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            // Fastest first; the sort is stable, so ties keep their order.
            pop.sort_by(|a, b| a.time_h.total_cmp(&b.time_h));
            let mut next: Vec<Individual> = pop[..p.elite].to_vec();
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
                .min_by(|a, b| a.1.time_h.total_cmp(&b.1.time_h).then(a.0.cmp(&b.0)))
                .map(|(_, x)| found(grid, x, it));
            if let Some(f) = &gen_best {
                super::keep_if_faster(&mut best, f);
            }
            iterations = it;
            ctl.report(&Progress {
                iteration: it,
                total: p.generations,
                best: best.as_ref(),
                iteration_best: gen_best.as_ref(),
                fates,
                distinct: walk::distinct_paths(pop.iter().map(|x| x.path.as_slice())),
                soil: None,
                visits: None,
            });
        }
        let work = walks + (iterations * p.population) as u64;
        let status = status.or_no_path(&best);
        outcome(best, status, iterations, fates, work)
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
            let mut ops = Ops::new(&g, &p);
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
        let mut ops = Ops::new(&g, &p);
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
            on_progress: None,
        };
        assert_eq!(Ga::new(small()).plan(&g, 4, &mut ctl).status, Status::Cancelled);
    }
}
