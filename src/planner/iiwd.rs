//! Improved intelligent water drops (IIWD), the paper's formulas (15)-(24).
//!
//! Each iteration releases `n_iwd` drops at the start. As Algorithm 1 of the
//! paper does, the drops move in lockstep: at every step each drop still
//! flowing picks one move, so drops of the same iteration see each other's
//! local soil updates in a fixed order. A drop picks move `p -> q` among the
//! candidates delta(p) (edges of the move graph that honour the turn limit
//! from its last move, lead to a cell it has not visited, and after which
//! the destination can still be reached within the range limit, judged by
//! the least length to go over (cell, incoming move) states, which also
//! rules out moves into turn-limit traps) with probability
//!
//! ```text
//! P(q) ~ f(soil(p,q)) * desirability(p,q) * goal(p,q)
//! f    = 1 / (epsilon + g(soil))                      (15), (16)
//! desirability = 1 / h(p,q)   (selection = "inverse", the default)
//!              =     h(p,q)   (selection = "literal", formula 15 as printed)
//! goal = exp(beta * (progress toward the destination / step length - 1))
//! ```
//!
//! The goal term is ours (the paper gives none, and without one almost no
//! drop reaches a destination 100 cells away): it is scale-free, 1 for a move
//! straight at the destination, exp(-beta) for one square to it, and it does
//! not forbid moving away, so drops can get round obstacles.
//!
//! After each move the drop's velocity (19), the edge's soil (20)-(22) and the
//! drop's soil (23) are updated; times are in hours (in seconds delta soil is
//! ~1e-5 and the soil would stop mattering). The velocity of (19) is kept and
//! reported but changes nothing: (22) uses the ground speed, as the paper
//! writes. At the end of the iteration the iteration-best path (least flight
//! time) gets the global update (24), in the `paper` or `shah2009` form, and
//! the global best is kept.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::optimal::ToGo;
use super::walk::{self, Fate, Moves, Step, roulette};
use super::{Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use crate::grid::PlanningGrid;
use crate::mission::{GlobalUpdate, IiwdParams, Selection};

/// The IIWD planner.
pub struct Iiwd {
    pub params: IiwdParams,
    /// Soil to start from instead of `soil_init` everywhere (a warm start
    /// for replanning on the same grid shape).
    warm_soil: Option<Vec<f64>>,
    /// Soil at the end of the last run.
    last_soil: Option<Vec<f64>>,
}

impl Iiwd {
    pub fn new(params: IiwdParams) -> Iiwd {
        Iiwd {
            params,
            warm_soil: None,
            last_soil: None,
        }
    }

    /// Starts the next run from this soil (ignored if its size does not
    /// match the grid's edge count).
    pub fn warm_start(&mut self, soil: Vec<f64>) {
        self.warm_soil = Some(soil);
    }

    /// The soil at the end of the last run, per directed edge.
    pub fn last_soil(&self) -> Option<&[f64]> {
        self.last_soil.as_deref()
    }

    /// The Step_max a run on `grid` uses.
    pub fn step_max(&self, grid: &PlanningGrid) -> usize {
        if self.params.step_max == 0 {
            4 * (grid.rows + grid.cols)
        } else {
            self.params.step_max
        }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        let update = match p.global_update {
            GlobalUpdate::Paper => "paper",
            GlobalUpdate::Shah2009 => "shah2009",
        };
        let sel = match p.selection {
            Selection::Inverse => "",
            Selection::Literal => ", literal h",
        };
        let soil = if p.use_soil { "" } else { ", soil off" };
        format!("{update} update, eps {}, beta {}{sel}{soil}", p.epsilon, p.goal_beta)
    }
}

/// One drop's state while it flows.
struct Drop {
    cur: usize,
    prev_move: Option<usize>,
    path: Vec<usize>,
    dist_km: f64,
    time_h: f64,
    velocity: f64,
    soil: f64,
    flowing: bool,
}

impl Planner for Iiwd {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let p = self.params.clone();
        let n_moves = grid.n_moves();
        let n_edges = grid.n_cells() * n_moves;
        let mut soil = match self.warm_soil.take() {
            Some(s) if s.len() == n_edges => s,
            _ => vec![p.soil_init; n_edges],
        };
        // Least length to go from each state (cell, incoming move): infinite
        // where no continuation reaches the destination (a turn-limit trap),
        // and a sharper range bound than the great-circle distance.
        let moves = Moves::new(grid);
        let weight = static_weights(grid, &p, &moves.dist_to_go);
        let step_max = self.step_max(grid);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut best: Option<Found> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let mut last_fates = Fates::default();
        // visited[drop * cells + cell] == stamp means visited in this iteration.
        let mut visited = vec![0u32; p.n_iwd * grid.n_cells()];
        let mut cand: Vec<Step> = Vec::with_capacity(n_moves);
        let mut probs: Vec<f64> = Vec::with_capacity(n_moves);
        let mut drops: Vec<Drop> = (0..p.n_iwd)
            .map(|_| Drop {
                cur: grid.start,
                prev_move: None,
                path: Vec::with_capacity(step_max + 1),
                dist_km: 0.0,
                time_h: 0.0,
                velocity: p.v_ini,
                soil: p.soil_iwd_init,
                flowing: true,
            })
            .collect();
        let mut fates = vec![Fate::DeadEnd; p.n_iwd];
        let cells = grid.n_cells();

        for it in 1..=p.i_max {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            let stamp = it as u32;
            for (k, d) in drops.iter_mut().enumerate() {
                d.cur = grid.start;
                d.prev_move = None;
                d.path.clear();
                d.path.push(grid.start);
                d.dist_km = 0.0;
                d.time_h = 0.0;
                d.velocity = p.v_ini;
                d.soil = p.soil_iwd_init;
                d.flowing = true;
                visited[k * cells + grid.start] = stamp;
            }
            let mut flowing = p.n_iwd;
            let mut step = 0;
            while flowing > 0 {
                for (k, d) in drops.iter_mut().enumerate() {
                    if !d.flowing {
                        continue;
                    }
                    if step >= step_max {
                        d.flowing = false;
                        fates[k] = Fate::StepMax;
                        flowing -= 1;
                        continue;
                    }
                    // delta(i): the moves this drop may make.
                    let seen = &visited[k * cells..(k + 1) * cells];
                    let ex = moves.candidates(grid, d.cur, d.prev_move, d.dist_km, |c| seen[c] == stamp, &mut cand);
                    if cand.is_empty() {
                        d.flowing = false;
                        fates[k] = ex.fate();
                        flowing -= 1;
                        continue;
                    }
                    let min_soil = cand
                        .iter()
                        .map(|c| soil[d.cur * n_moves + c.m])
                        .fold(f64::INFINITY, f64::min);
                    // (15), (16): probabilities, then one draw.
                    let shift = if min_soil < 0.0 { min_soil } else { 0.0 };
                    let mut total = 0.0;
                    probs.clear();
                    for c in &cand {
                        let ei = d.cur * n_moves + c.m;
                        let f = if p.use_soil {
                            1.0 / (p.epsilon + (soil[ei] - shift))
                        } else {
                            1.0
                        };
                        let w = f * weight[ei];
                        total += w;
                        probs.push(w);
                    }
                    let Step { m: pick, edge: e } = cand[roulette(&mut rng, probs.iter().copied(), total, cand.len())];
                    let ei = d.cur * n_moves + pick;
                    // (19) velocity, (20)-(22) local soil, (23) drop soil.
                    let s = soil[ei];
                    d.velocity += p.a_v / (p.b_v + p.c_v * s * s);
                    let t = e.h_km / e.ground_kmh;
                    let delta = p.a_s / (p.b_s + p.c_s * t * t);
                    soil[ei] = (1.0 - p.rho_n) * s - p.rho_n * delta;
                    d.soil += delta;
                    d.dist_km += e.dist_km;
                    d.time_h += e.time_h;
                    d.prev_move = Some(pick);
                    d.cur = e.to as usize;
                    d.path.push(d.cur);
                    visited[k * cells + d.cur] = stamp;
                    if d.cur == grid.dest {
                        d.flowing = false;
                        fates[k] = Fate::Arrived;
                        flowing -= 1;
                    }
                }
                step += 1;
            }

            // The iteration's outcome.
            let mut it_fates = Fates::default();
            let mut ib: Option<usize> = None;
            let mut hashes = Vec::new();
            for (k, f) in fates.iter().enumerate() {
                match f {
                    Fate::Arrived => {
                        it_fates.arrived += 1;
                        let mut h = DefaultHasher::new();
                        drops[k].path.hash(&mut h);
                        hashes.push(h.finish());
                        if ib.is_none_or(|b| drops[k].time_h < drops[b].time_h) {
                            ib = Some(k);
                        }
                    }
                    Fate::DeadEnd => it_fates.dead_end += 1,
                    Fate::Revisit => it_fates.revisit += 1,
                    Fate::StepMax => it_fates.step_max += 1,
                    Fate::Range => it_fates.range += 1,
                }
            }
            hashes.sort_unstable();
            hashes.dedup();
            let mut it_best = None;
            if let Some(b) = ib {
                let d = &drops[b];
                // (24) on the iteration-best path.
                let n_ib = d.path.len() as f64;
                for w in d.path.windows(2) {
                    let Some(m) = grid.move_between(w[0], w[1]) else {
                        continue;
                    };
                    let ei = w[0] * n_moves + m;
                    soil[ei] = match p.global_update {
                        GlobalUpdate::Paper => {
                            let n = p.n_iwd as f64;
                            let scale = if p.n_iwd > 1 { 2.0 / (n * (n - 1.0)) } else { 1.0 };
                            (1.0 - p.rho) * soil[ei] + p.rho * scale * d.soil
                        }
                        GlobalUpdate::Shah2009 => (1.0 + p.rho) * soil[ei] - p.rho * d.soil / (n_ib - 1.0).max(1.0),
                    };
                }
                let found = Found {
                    path: d.path.clone(),
                    eval: grid.evaluate(&d.path),
                    iteration: it,
                };
                if best
                    .as_ref()
                    .is_none_or(|g| found.eval.metrics.flight_time_h < g.eval.metrics.flight_time_h)
                {
                    best = Some(found.clone());
                }
                it_best = Some(found);
            }
            iterations = it;
            last_fates = it_fates;
            ctl.report(&Progress {
                iteration: it,
                total: p.i_max,
                best: best.as_ref(),
                iteration_best: it_best.as_ref(),
                fates: it_fates,
                distinct: hashes.len(),
                soil: Some(&soil),
            });
        }
        if best.is_none() && status == Status::Done {
            status = Status::NoFeasiblePath;
        }
        self.last_soil = Some(soil);
        Outcome {
            algorithm: "iiwd",
            variant: self.variant(),
            best,
            status,
            iterations,
            last_fates,
            work: (iterations * p.n_iwd) as u64,
            proven_optimal: false,
        }
    }
}

/// The part of (15) that does not change during a run: desirability from h
/// and the goal-directed term ([`walk::goal_terms`]), per directed edge.
fn static_weights(grid: &PlanningGrid, p: &IiwdParams, go: &ToGo) -> Vec<f64> {
    let n = grid.n_moves();
    let mut w = walk::goal_terms(grid, p.goal_beta, p.goal, go);
    for cell in 0..grid.n_cells() {
        for m in 0..n {
            let Some(e) = grid.edge(cell, m) else { continue };
            let desirability = match p.selection {
                Selection::Inverse => 1.0 / e.h_km,
                Selection::Literal => e.h_km,
            };
            w[cell * n + m] *= desirability;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    fn small_params() -> IiwdParams {
        IiwdParams {
            n_iwd: 20,
            i_max: 30,
            ..IiwdParams::default()
        }
    }

    #[test]
    fn paths_are_feasible_and_runs_repeat() {
        let mut found = 0;
        for seed in 0..40 {
            let Some(g) = testgrid::random(seed, 8, 10, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            let mut a = Iiwd::new(small_params());
            let out = super::super::run(&mut a, &g, seed);
            if let Some(f) = &out.best {
                found += 1;
                assert!(f.eval.feasible(), "seed {seed}: {:?}", f.eval);
                assert_eq!(f.path.first(), Some(&g.start));
                assert_eq!(f.path.last(), Some(&g.dest));
                let mut b = Iiwd::new(small_params());
                let again = super::super::run(&mut b, &g, seed);
                assert_eq!(again.best.as_ref().map(|f| &f.path), Some(&f.path));
            } else {
                assert_eq!(out.status, Status::NoFeasiblePath);
            }
        }
        assert!(found > 20, "only {found} of 40 grids solved");
    }

    #[test]
    fn global_update_variants_move_soil_oppositely() {
        // The worked example of DESIGN section 3: rho 0.9, soil 1000,
        // soil_IWD 500, N = N_IB = 20.
        let (rho, soil, soil_iwd, n) = (0.9f64, 1000.0f64, 500.0f64, 20.0f64);
        let paper = (1.0 - rho) * soil + rho * 2.0 * soil_iwd / (n * (n - 1.0));
        let shah = (1.0 + rho) * soil - rho * soil_iwd / (n - 1.0);
        assert!((paper - 102.37).abs() < 0.01, "{paper}");
        assert!((shah - 1876.3).abs() < 0.1, "{shah}");
    }

    #[test]
    fn cancel_stops_before_the_first_iteration() {
        let g = testgrid::random(2, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let flag = std::sync::atomic::AtomicBool::new(true);
        let mut ctl = RunCtl {
            cancel: Some(&flag),
            on_progress: None,
        };
        let out = Iiwd::new(small_params()).plan(&g, 1, &mut ctl);
        assert_eq!(out.status, Status::Cancelled);
        assert_eq!(out.iterations, 0);
    }

    #[test]
    fn progress_is_reported_every_iteration() {
        let g = testgrid::random(4, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let mut seen = Vec::new();
        {
            let mut ctl = RunCtl {
                cancel: None,
                on_progress: Some(Box::new(|p: &Progress<'_>| {
                    seen.push((p.iteration, p.fates.launched()));
                })),
            };
            Iiwd::new(small_params()).plan(&g, 3, &mut ctl);
        }
        assert_eq!(seen.len(), 30);
        assert!(seen.iter().enumerate().all(|(i, &(it, n))| it == i + 1 && n == 20));
    }
}
