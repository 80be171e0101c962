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

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::walk::{self, Fate, Moves, VisitCounts, Walked, Walker};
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

impl Planner for Aco {
    fn name(&self) -> &'static str {
        "aco"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let p = self.params.clone();
        let n = grid.n_moves();
        let n_edges = grid.n_cells() * n;
        let lb = super::bounds::lower_bounds(grid);
        let t_lb = lb.time_h.at_start;
        let moves = Moves::with_bounds(grid, lb.dist_km);
        // The static part of the probability: eta^beta * goal, per edge.
        let mut fixed = walk::goal_terms(grid, p.goal_beta, p.goal, moves.length_to_go());
        for cell in 0..grid.n_cells() {
            for m in 0..n {
                if let Some(e) = grid.edge(cell, m) {
                    let eta = eta(e.h_km, e.ground_kmh);
                    fixed[cell * n + m] *= if p.beta == 1.0 { eta } else { eta.powf(p.beta) };
                }
            }
        }
        let mut tau = vec![p.tau_init.clamp(p.tau_min, p.tau_max); n_edges];
        let step_max = walk::step_max(grid, p.step_max);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut walker = Walker::new(grid);
        let mut counts = ctl.wants_progress().then(|| VisitCounts::new(grid.n_cells()));
        let mut best: Option<Found> = None;
        let mut best_walk: Option<Walked> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let mut last_fates = Fates::default();
        for it in 1..=p.iterations {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            let mut fates = Fates::default();
            let mut ib: Option<Walked> = None;
            let mut hashes = Vec::new();
            if let Some(v) = counts.as_mut() {
                v.clear();
            }
            for _ in 0..p.n_ants {
                let w = {
                    let tau = &tau;
                    let fixed = &fixed;
                    walker.random_walk(grid, &moves, step_max, &mut rng, |cell, s| {
                        let ei = cell * n + s.m;
                        let t = if p.alpha == 1.0 { tau[ei] } else { tau[ei].powf(p.alpha) };
                        t * fixed[ei]
                    })
                };
                fates.add(w.fate);
                if let Some(v) = counts.as_mut() {
                    v.add_path(&w.path);
                }
                if w.fate == Fate::Arrived {
                    hashes.push(walk::path_hash(&w.path));
                    if ib.as_ref().is_none_or(|b| w.time_h < b.time_h) {
                        ib = Some(w);
                    }
                }
            }
            let distinct = walk::count_distinct(hashes);
            let it_best = ib.as_ref().map(|w| Found {
                timing: None,
                path: w.path.clone(),
                eval: grid.evaluate(&w.path),
                iteration: it,
            });
            if let (Some(f), Some(w)) = (&it_best, &ib)
                && super::keep_if_faster(&mut best, f)
            {
                best_walk = Some(w.clone());
            }
            // Evaporation, then the best ant's deposit, then the bounds.
            let keep = 1.0 - p.rho;
            for t in tau.iter_mut() {
                *t *= keep;
            }
            let depositor = match p.deposit {
                Deposit::IterationBest => ib.as_ref(),
                Deposit::BestSoFar => best_walk.as_ref(),
            };
            if let Some(w) = depositor {
                let amount = p.q * t_lb / w.time_h;
                for (k, &m) in w.moves.iter().enumerate() {
                    tau[w.path[k] * n + m] += amount;
                }
            }
            for t in tau.iter_mut() {
                *t = t.clamp(p.tau_min, p.tau_max);
            }
            iterations = it;
            last_fates = fates;
            ctl.report(&Progress {
                iteration: it,
                total: p.iterations,
                best: best.as_ref(),
                iteration_best: it_best.as_ref(),
                fates,
                distinct,
                soil: None,
                visits: counts.as_ref().map(VisitCounts::as_slice),
            });
        }
        Outcome {
            algorithm: "aco",
            variant: self.variant(),
            status: status.or_no_path(&best),
            best,
            iterations,
            last_fates,
            work: (iterations * p.n_ants) as u64,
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
            on_progress: None,
        };
        let out = Aco::new(small()).plan(&g, 1, &mut ctl);
        assert_eq!((out.status, out.iterations), (Status::Cancelled, 0));
    }
}
