//! Ant colony optimisation (the `aco` baseline of the paper's Table 2).
//!
//! A MAX-MIN ant system on the directed edges of the move graph. Each
//! iteration `n_ants` ants walk from the start, one after another, each move
//! drawn among IIWD's candidate set ([`super::walk`]) with probability
//!
//! ```text
//! P(p -> q) ~ tau(p,q)^alpha * eta(p,q)^beta * goal(p,q)
//! eta  = 1 / (h(p,q) / ground speed)   the flight time, weighted by risk as
//!                                      formula (17) weights the length
//! goal = exp(goal_beta (progress / step - 1))   IIWD's goal-directed term
//! ```
//!
//! After the iteration every edge's pheromone evaporates, tau <- (1 - rho)
//! tau, and the best ant (the iteration's fastest, or the fastest path so far)
//! deposits q * T_lb / T on each edge of its path (T its flight time, T_lb the
//! least time to go at the start, so a deposit is about q); then the
//! pheromone is kept within [tau_min, tau_max], so that no edge becomes
//! impossible or certain. Ants see no pheromone change within an iteration
//! (there is no local update), so the order they walk in does not matter
//! beyond the random draws. The defaults give ACO IIWD's budget: 50 walkers
//! and 500 iterations.
//!
//! The loop (the ants of an iteration, evaporation, the deposit, the
//! bounds) is written once here ([`colony`]) over a graph abstraction
//! ([`AntGraph`]: one ant's walk with the candidate moves and the static part
//! eta^beta * goal of each, the pheromone edges, T_lb); the frozen grid
//! ([`Grid2`]) is one such graph, the time-dependent graph of evolving
//! weather and flight levels ([`crate::evolve::aco`]) another.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::walk::{self, Fate, Moves, VisitCounts, Walker};
use super::{Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use crate::grid::PlanningGrid;
use crate::mission::{AcoParams, Deposit, GoalMeasure};

/// The ACO planner.
pub struct Aco {
    pub params: AcoParams,
}

impl Aco {
    pub fn new(params: AcoParams) -> Aco {
        Aco { params }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        let dep = match p.deposit {
            Deposit::IterationBest => "iteration-best",
            Deposit::BestSoFar => "best-so-far",
        };
        let goal = match p.goal {
            GoalMeasure::Path => format!("goal beta {}", p.goal_beta),
            GoalMeasure::GreatCircle => format!("great-circle goal beta {}", p.goal_beta),
            GoalMeasure::None => "no goal term".into(),
        };
        format!(
            "{} ants, alpha {}, beta {}, {goal}, rho {}, {dep} deposit",
            p.n_ants, p.alpha, p.beta, p.rho
        )
    }
}

/// The desirability eta of a move: 1 / (h / vg), its flight time weighted
/// by risk as formula (17) weights its length (`h_km` of (17), `ground_kmh`
/// the move's ground speed). The 4D/3D ACO ([`crate::evolve::aco`]) calls
/// it too.
#[inline]
pub(crate) fn eta(h_km: f64, ground_kmh: f64) -> f64 {
    ground_kmh / h_km
}

/// `x^e`, exact for the default exponent 1 (alpha of tau, beta of eta).
#[inline]
pub(crate) fn pow(x: f64, e: f64) -> f64 {
    if e == 1.0 { x } else { x.powf(e) }
}

/// One ant's walk from the start.
#[derive(Debug, Clone)]
pub(crate) struct Ant<N> {
    /// Points from the start (to the destination when it arrived).
    pub path: Vec<N>,
    /// The pheromone edge of each move.
    pub edges: Vec<usize>,
    /// What ants are ranked by: the flight time, or the arrival time on a
    /// graph with a clock.
    pub rank: f64,
    /// The flight time T of the deposit q * T_lb / T (hours).
    pub time_h: f64,
    pub fate: Fate,
}

/// What the ant system needs of the graph it runs on.
pub(crate) trait AntGraph {
    /// A point of a path: a cell, or a (cell, level).
    type Node: Copy + Hash;
    fn n_cells(&self) -> usize;
    fn cell(&self, n: Self::Node) -> usize;
    /// The number of pheromone edges.
    fn n_edges(&self) -> usize;
    /// T_lb of the deposit: a lower bound on the flight time (hours).
    fn t_lb(&self) -> f64;
    /// One ant's walk from the start in at most Step_max moves, each move
    /// drawn with probability proportional to tau^alpha (`tau_pow(edge)`)
    /// times the move's eta^beta times its goal term.
    fn ant(&mut self, rng: &mut ChaCha8Rng, tau_pow: impl Fn(usize) -> f64) -> Ant<Self::Node>;
    /// The result of a path found at `iteration`.
    fn found(&self, path: &[Self::Node], iteration: usize) -> Found;
}

/// How an ACO run ended: the best ant and the iteration that found it, and
/// the rest of an [`Outcome`].
pub(crate) struct AcoRun<N> {
    pub best: Option<(Ant<N>, usize)>,
    pub status: Status,
    pub iterations: usize,
    pub last_fates: Fates,
    pub work: u64,
}

/// The MAX-MIN ant system on graph `space` with `seed` (the module's text),
/// reporting each iteration to `ctl`.
pub(crate) fn colony<S: AntGraph>(mut space: S, p: &AcoParams, seed: u64, ctl: &mut RunCtl<'_>) -> AcoRun<S::Node> {
    let t_lb = space.t_lb();
    let mut tau = vec![p.tau_init.clamp(p.tau_min, p.tau_max); space.n_edges()];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut counts = ctl.wants_progress().then(|| VisitCounts::new(space.n_cells()));
    let mut cells = Vec::new();
    let mut run = AcoRun {
        best: None,
        status: Status::Done,
        iterations: 0,
        last_fates: Fates::default(),
        work: 0,
    };
    for it in 1..=p.iterations {
        if ctl.cancelled() {
            run.status = Status::Cancelled;
            break;
        }
        let mut fates = Fates::default();
        let mut ib: Option<Ant<S::Node>> = None;
        let mut hashes = Vec::new();
        if let Some(v) = counts.as_mut() {
            v.clear();
        }
        for _ in 0..p.n_ants {
            let w = {
                let tau = &tau;
                space.ant(&mut rng, |e| pow(tau[e], p.alpha))
            };
            fates.add(w.fate);
            if let Some(v) = counts.as_mut() {
                cells.clear();
                cells.extend(w.path.iter().map(|&n| space.cell(n)));
                v.add_path(&cells);
            }
            if w.fate == Fate::Arrived {
                let mut h = DefaultHasher::new();
                w.path.hash(&mut h);
                hashes.push(h.finish());
                if ib.as_ref().is_none_or(|b| w.rank < b.rank) {
                    ib = Some(w);
                }
            }
        }
        if let Some(w) = &ib
            && run.best.as_ref().is_none_or(|(b, _)| w.rank < b.rank)
        {
            run.best = Some((w.clone(), it));
        }
        // Evaporation, then the best ant's deposit, then the bounds.
        let keep = 1.0 - p.rho;
        for t in tau.iter_mut() {
            *t *= keep;
        }
        let depositor = match p.deposit {
            Deposit::IterationBest => ib.as_ref(),
            Deposit::BestSoFar => run.best.as_ref().map(|b| &b.0),
        };
        if let Some(w) = depositor {
            let amount = p.q * t_lb / w.time_h;
            for &e in &w.edges {
                tau[e] += amount;
            }
        }
        for t in tau.iter_mut() {
            *t = t.clamp(p.tau_min, p.tau_max);
        }
        run.iterations = it;
        run.last_fates = fates;
        if ctl.wants_progress() {
            let it_best = ib.as_ref().map(|w| space.found(&w.path, it));
            let best = run.best.as_ref().map(|(w, i)| space.found(&w.path, *i));
            ctl.report(&Progress {
                iteration: it,
                total: p.iterations,
                best: best.as_ref(),
                iteration_best: it_best.as_ref(),
                fates,
                distinct: walk::count_distinct(hashes),
                soil: None,
                visits: counts.as_ref().map(VisitCounts::as_slice),
            });
        }
    }
    run.work = (run.iterations * p.n_ants) as u64;
    run
}

/// The frozen grid as an ant system's graph: pheromone on the directed
/// edges, ants over IIWD's candidate set ([`super::walk`]), the static part
/// of each edge's probability computed once.
struct Grid2<'g> {
    grid: &'g PlanningGrid,
    moves: Moves,
    /// eta^beta * goal per edge.
    fixed: Vec<f64>,
    t_lb: f64,
    step_max: usize,
    walker: Walker,
}

impl<'g> Grid2<'g> {
    fn new(grid: &'g PlanningGrid, p: &AcoParams) -> Grid2<'g> {
        let n = grid.n_moves();
        let lb = super::bounds::lower_bounds(grid);
        let moves = Moves::with_bounds(grid, lb.dist_km);
        let mut fixed = walk::goal_terms(grid, p.goal_beta, p.goal, moves.length_to_go());
        for cell in 0..grid.n_cells() {
            for m in 0..n {
                if let Some(e) = grid.edge(cell, m) {
                    fixed[cell * n + m] *= pow(eta(e.h_km, e.ground_kmh), p.beta);
                }
            }
        }
        Grid2 {
            grid,
            moves,
            fixed,
            t_lb: lb.time_h.at_start,
            step_max: walk::step_max(grid, p.step_max),
            walker: Walker::new(grid),
        }
    }
}

impl AntGraph for Grid2<'_> {
    type Node = usize;

    fn n_cells(&self) -> usize {
        self.grid.n_cells()
    }

    fn cell(&self, n: usize) -> usize {
        n
    }

    fn n_edges(&self) -> usize {
        self.grid.n_cells() * self.grid.n_moves()
    }

    fn t_lb(&self) -> f64 {
        self.t_lb
    }

    fn ant(&mut self, rng: &mut ChaCha8Rng, tau_pow: impl Fn(usize) -> f64) -> Ant<usize> {
        let (n, fixed) = (self.grid.n_moves(), &self.fixed);
        let w = self
            .walker
            .random_walk(self.grid, &self.moves, self.step_max, rng, |cell, s| {
                let ei = cell * n + s.m;
                tau_pow(ei) * fixed[ei]
            });
        Ant {
            edges: w.moves.iter().enumerate().map(|(k, &m)| w.path[k] * n + m).collect(),
            path: w.path,
            rank: w.time_h,
            time_h: w.time_h,
            fate: w.fate,
        }
    }

    fn found(&self, path: &[usize], iteration: usize) -> Found {
        Found {
            timing: None,
            path: path.to_vec(),
            eval: self.grid.evaluate(path),
            iteration,
        }
    }
}

impl Planner for Aco {
    fn name(&self) -> &'static str {
        "aco"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let space = Grid2::new(grid, &self.params);
        let run = colony(space, &self.params, seed, ctl);
        let best = run.best.map(|(w, it)| Found {
            timing: None,
            eval: grid.evaluate(&w.path),
            path: w.path,
            iteration: it,
        });
        Outcome {
            algorithm: "aco",
            variant: self.variant(),
            status: run.status.or_no_path(&best),
            best,
            iterations: run.iterations,
            last_fates: run.last_fates,
            work: run.work,
            proven_optimal: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    fn small() -> AcoParams {
        AcoParams {
            n_ants: 10,
            iterations: 15,
            ..AcoParams::default()
        }
    }

    #[test]
    fn paths_are_feasible_runs_repeat_and_progress_comes_every_iteration() {
        let mut found = 0;
        for seed in 0..30 {
            let Some(g) = testgrid::random(seed, 8, 10, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            let mut seen = 0;
            let out = {
                let mut ctl = RunCtl {
                    cancel: None,
                    deadline: Default::default(),
                    on_progress: Some(Box::new(|p: &Progress<'_>| {
                        seen += 1;
                        assert_eq!(p.iteration, seen);
                        assert_eq!(p.fates.launched(), 10);
                        let v = p.visits.expect("visit counts while watched");
                        assert_eq!((v[g.start], v[g.dest] as usize), (10, p.fates.arrived));
                    })),
                };
                Aco::new(small()).plan(&g, seed, &mut ctl)
            };
            assert_eq!(seen, 15);
            let again = super::super::run(&mut Aco::new(small()), &g, seed);
            assert_eq!(out.best, again.best);
            if let Some(f) = &out.best {
                found += 1;
                assert!(f.eval.feasible(), "seed {seed}: {:?}", f.eval);
            } else {
                assert_eq!(out.status, Status::NoFeasiblePath);
            }
        }
        assert!(found > 15, "{found}");
    }

    #[test]
    fn cancel_stops_before_the_first_iteration() {
        let g = testgrid::random(2, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let flag = std::sync::atomic::AtomicBool::new(true);
        let mut ctl = RunCtl {
            cancel: Some(&flag),
            deadline: Default::default(),
            on_progress: None,
        };
        let out = Aco::new(small()).plan(&g, 1, &mut ctl);
        assert_eq!((out.status, out.iterations), (Status::Cancelled, 0));
    }
}
