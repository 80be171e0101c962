//! Improved intelligent water drops (IIWD), the paper's formulas (15)-(24),
//! on the frozen grid. The formulas themselves are written once, in
//! [`super::iwd`], which the 4D/3D IIWD ([`crate::evolve::iiwd`]) calls too.
//!
//! Each iteration releases `n_iwd` drops at the start. As Algorithm 1 of the
//! paper does, the drops move in lockstep: at every step each drop still
//! flowing picks one move, so drops of the same iteration see each other's
//! local soil updates in a fixed order. A drop picks move `p -> q` among the
//! candidates delta(p) (edges of the move graph that honour the turn limit
//! from its last move, lead to a cell it has not visited, and pass the
//! range test of `prune`, see [`walk`]) with probability
//!
//! ```text
//! P(q) ~ f(soil(p,q)) * desirability(p,q) * goal(p,q)
//! f    = 1 / (epsilon + g(soil))                      (15), (16)
//! desirability = 1 / h(p,q)   (selection = "inverse", wxplan)
//!              =     h(p,q)   (selection = "literal", formula 15 as printed)
//! goal = exp(beta * (progress toward the destination / step length - 1))
//!        (goal = "path" or "great-circle"; 1 with goal = "none")
//! ```
//!
//! The goal term is ours (the paper gives none, and without one almost no
//! drop reaches a destination 100 cells away): it is scale-free, 1 for a move
//! straight at the destination, exp(-beta) for one square to it, and it does
//! not forbid moving away, so drops can get round obstacles.
//!
//! The ingredients are switched one by one (`goal`, `prune`, `use_soil`,
//! `selection`, `epsilon`); the two presets set them all: `wxplan` (goal
//! along the least length to go, the exact filter, 1/h, epsilon 100) and
//! `paper`, the algorithm as printed (no goal term, the distance flown so
//! far as the only range test, h, epsilon 0.01): a run of the paper preset
//! does no exact search at all ([`Iiwd::uses_exact_search`]).
//!
//! After each move the drop's velocity (19), the edge's soil (20)-(22) and the
//! drop's soil (23) are updated ([`WaterDrop::flow`]); times are in hours (in
//! seconds delta soil is ~1e-5 and the soil would stop mattering). The
//! velocity of (19) is kept and reported but changes nothing: (22) uses the
//! ground speed, as the paper writes. At the end of the iteration the
//! iteration-best path (least flight time) gets the global update (24), in
//! the `paper` or `shah2009` form ([`global_update`]), and the global best is
//! kept.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::bounds::{self, ToGo};
use super::iwd;
use super::walk::{self, Fate, Moves, Step, VisitCounts, Visits, roulette};
use super::{Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use crate::grid::{Edge, PlanningGrid};
use crate::mission::{GlobalUpdate, GoalMeasure, IiwdParams, Prune, Selection};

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

    /// The label of a run: the preset, whether the mission departs from it,
    /// and each ingredient.
    pub fn variant(&self) -> String {
        let p = &self.params;
        let goal = match p.goal {
            GoalMeasure::Path => format!("goal path (beta {})", p.goal_beta),
            GoalMeasure::GreatCircle => format!("goal great-circle (beta {})", p.goal_beta),
            GoalMeasure::None => "no goal term".into(),
        };
        let prune = match p.prune {
            Prune::Exact => "exact filter",
            Prune::GreatCircle => "great-circle filter",
            Prune::None => "no filter",
        };
        let soil = if p.use_soil { "soil" } else { "soil off" };
        let sel = match p.selection {
            Selection::Inverse => "1/h",
            Selection::Literal => "h",
        };
        let update = match p.global_update {
            GlobalUpdate::Paper => "paper",
            GlobalUpdate::Shah2009 => "shah2009",
        };
        let modified = if p.departs_from_preset() { ", modified" } else { "" };
        format!(
            "{} preset{modified}: {goal}, {prune}, {soil}, eps {}, {sel}, {update} update",
            p.preset.name(),
            p.epsilon
        )
    }

    /// Whether a run does an exact backward search (for the goal term or
    /// the filter); the paper's algorithm does none.
    pub fn uses_exact_search(&self) -> bool {
        uses_exact_search(&self.params)
    }

    /// The soil a run on `grid` starts from: the warm start if it fits,
    /// else `soil_init` on every directed edge.
    fn initial_soil(&mut self, grid: &PlanningGrid) -> Vec<f64> {
        let n_edges = grid.n_cells() * grid.n_moves();
        match self.warm_soil.take() {
            Some(s) if s.len() == n_edges => s,
            _ => vec![self.params.soil_init; n_edges],
        }
    }
}

/// One water drop while it flows: where it is, how it got there, and what
/// it carries.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WaterDrop {
    pub cur: usize,
    pub prev_move: Option<usize>,
    /// Cells from the start.
    pub path: Vec<usize>,
    pub dist_km: f64,
    pub time_h: f64,
    /// v_IWD of formula (19).
    pub velocity: f64,
    /// soil_IWD of formula (23).
    pub soil: f64,
    /// How it ended; `None` while it flows.
    pub fate: Option<Fate>,
}

impl WaterDrop {
    /// A drop at the start, as released at the beginning of an iteration.
    pub fn at_start(grid: &PlanningGrid, p: &IiwdParams, capacity: usize) -> WaterDrop {
        let mut path = Vec::with_capacity(capacity);
        path.push(grid.start);
        WaterDrop {
            cur: grid.start,
            prev_move: None,
            path,
            dist_km: 0.0,
            time_h: 0.0,
            velocity: p.v_ini,
            soil: p.soil_iwd_init,
            fate: None,
        }
    }

    /// Back at the start with v_ini and soil_iwd_init, its path forgotten.
    fn release(&mut self, grid: &PlanningGrid, p: &IiwdParams) {
        self.cur = grid.start;
        self.prev_move = None;
        self.path.clear();
        self.path.push(grid.start);
        self.dist_km = 0.0;
        self.time_h = 0.0;
        self.velocity = p.v_ini;
        self.soil = p.soil_iwd_init;
        self.fate = None;
    }

    /// Moves along `e` (move `m`), updating the drop's velocity (19), the
    /// edge's soil `edge_soil` (20)-(22) and the drop's soil (23).
    pub fn flow(&mut self, p: &IiwdParams, m: usize, e: &Edge, edge_soil: &mut f64) {
        // (19)-(23) with h (17) of the edge and its ground speed (22).
        let f = iwd::flow(p, self.velocity, self.soil, *edge_soil, e.h_km, e.ground_kmh);
        self.velocity = f.velocity;
        *edge_soil = f.edge_soil;
        self.soil = f.drop_soil;
        self.dist_km += e.dist_km;
        self.time_h += e.time_h;
        self.prev_move = Some(m);
        self.cur = e.to as usize;
        self.path.push(self.cur);
    }
}

/// Whether settings need the exact backward search (for the goal term or
/// the filter).
fn uses_exact_search(p: &IiwdParams) -> bool {
    p.prune == Prune::Exact || p.goal == GoalMeasure::Path
}

/// The unnormalised probabilities of formulas (15)-(16) ([`iwd`]) for the candidate
/// moves `cand` out of `cell`, in candidate order, into `out`; returns their
/// sum. `weight` is the static part per directed edge ([`static_weights`]).
pub(crate) fn selection_weights(
    p: &IiwdParams,
    soil: &[f64],
    weight: &[f64],
    n_moves: usize,
    cell: usize,
    cand: &[Step],
    out: &mut Vec<f64>,
) -> f64 {
    let min_soil = cand
        .iter()
        .map(|c| soil[cell * n_moves + c.m])
        .fold(f64::INFINITY, f64::min);
    let shift = iwd::soil_shift(min_soil);
    let mut total = 0.0;
    out.clear();
    for c in cand {
        let ei = cell * n_moves + c.m;
        let w = iwd::soil_factor(p, soil[ei], shift) * weight[ei];
        total += w;
        out.push(w);
    }
    total
}

/// The global soil update (24) ([`iwd::global_soil`]) on the edges of `path` (the iteration-best
/// drop's, which carried `drop_soil`), in the `paper` or `shah2009` form.
pub(crate) fn global_update(p: &IiwdParams, grid: &PlanningGrid, soil: &mut [f64], path: &[usize], drop_soil: f64) {
    let n_moves = grid.n_moves();
    for w in path.windows(2) {
        let Some(m) = grid.move_between(w[0], w[1]) else {
            continue;
        };
        let ei = w[0] * n_moves + m;
        soil[ei] = iwd::global_soil(p, soil[ei], drop_soil, path.len());
    }
}

/// The probabilities (15)-(16) of the moves a drop may make next, in move
/// order, from the same pieces a run draws with ([`static_weights`], the
/// candidate set, [`selection_weights`]); `visited` says where it has been.
/// The known-value tests call it; a run draws from the same pieces inline.
#[cfg(test)]
pub(crate) fn step_probabilities(
    p: &IiwdParams,
    grid: &PlanningGrid,
    soil: &[f64],
    drop: &WaterDrop,
    visited: impl Fn(usize) -> bool,
) -> Vec<(usize, f64)> {
    let exact = uses_exact_search(p).then(|| bounds::length_to_go(grid));
    let weight = static_weights(grid, p, exact.as_ref());
    let moves = Moves::with_prune(grid, p.prune, exact);
    let mut cand = Vec::new();
    moves.candidates(grid, drop.cur, drop.prev_move, drop.dist_km, visited, &mut cand);
    let mut w = Vec::new();
    let total = selection_weights(p, soil, &weight, grid.n_moves(), drop.cur, &cand, &mut w);
    cand.iter().zip(w).map(|(c, x)| (c.m, x / total)).collect()
}

/// The drops of one iteration and the buffers they share.
struct Colony {
    drops: Vec<WaterDrop>,
    /// Cells each drop has visited in this iteration.
    visits: Visits,
    cand: Vec<Step>,
    probs: Vec<f64>,
}

/// How an iteration ended.
struct Tally {
    fates: Fates,
    /// The drop that arrived fastest (the first of equals).
    best: Option<usize>,
    /// Distinct paths among the arrivals.
    distinct: usize,
}

impl Colony {
    fn new(grid: &PlanningGrid, p: &IiwdParams, step_max: usize) -> Colony {
        Colony {
            drops: (0..p.n_iwd)
                .map(|_| WaterDrop::at_start(grid, p, step_max + 1))
                .collect(),
            visits: Visits::new(grid.n_cells(), p.n_iwd),
            cand: Vec::with_capacity(grid.n_moves()),
            probs: Vec::with_capacity(grid.n_moves()),
        }
    }

    /// Releases every drop at the start and lets them flow in lockstep, one
    /// move each per step in drop order, until every drop has ended.
    #[allow(clippy::too_many_arguments)]
    fn flow(
        &mut self,
        grid: &PlanningGrid,
        p: &IiwdParams,
        moves: &Moves,
        weight: &[f64],
        soil: &mut [f64],
        step_max: usize,
        rng: &mut ChaCha8Rng,
    ) {
        for (k, d) in self.drops.iter_mut().enumerate() {
            self.visits.forget(k, &d.path);
            d.release(grid, p);
            self.visits.insert(k, grid.start);
        }
        let mut flowing = self.drops.len();
        let mut step = 0;
        while flowing > 0 {
            for k in 0..self.drops.len() {
                if self.drops[k].fate.is_some() {
                    continue;
                }
                let fate = if step >= step_max {
                    Some(Fate::StepMax)
                } else {
                    self.step(k, grid, p, moves, weight, soil, rng)
                };
                if fate.is_some() {
                    self.drops[k].fate = fate;
                    flowing -= 1;
                }
            }
            step += 1;
        }
    }

    /// One move of drop `k`: delta(i), the draw by (15)-(16), the local
    /// updates (19)-(23). Returns the drop's fate when it ends here.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn step(
        &mut self,
        k: usize,
        grid: &PlanningGrid,
        p: &IiwdParams,
        moves: &Moves,
        weight: &[f64],
        soil: &mut [f64],
        rng: &mut ChaCha8Rng,
    ) -> Option<Fate> {
        let n_moves = grid.n_moves();
        let d = &mut self.drops[k];
        let visits = &self.visits;
        let ex = moves.candidates(
            grid,
            d.cur,
            d.prev_move,
            d.dist_km,
            |c| visits.contains(k, c),
            &mut self.cand,
        );
        if self.cand.is_empty() {
            return Some(ex.fate());
        }
        let total = selection_weights(p, soil, weight, n_moves, d.cur, &self.cand, &mut self.probs);
        let Step { m, edge } = self.cand[roulette(rng, self.probs.iter().copied(), total, self.cand.len())];
        let ei = d.cur * n_moves + m;
        d.flow(p, m, &edge, &mut soil[ei]);
        self.visits.insert(k, d.cur);
        (d.cur == grid.dest).then_some(Fate::Arrived)
    }

    /// The fates, the fastest arrival and the distinct paths of the iteration.
    fn tally(&self) -> Tally {
        let mut fates = Fates::default();
        let mut best: Option<usize> = None;
        for (k, d) in self.drops.iter().enumerate() {
            let fate = d.fate.unwrap_or(Fate::StepMax);
            fates.add(fate);
            if fate == Fate::Arrived && best.is_none_or(|b| d.time_h < self.drops[b].time_h) {
                best = Some(k);
            }
        }
        let arrived = self.drops.iter().filter(|d| d.fate == Some(Fate::Arrived));
        Tally {
            fates,
            best,
            distinct: walk::distinct_paths(arrived.map(|d| d.path.as_slice())),
        }
    }
}

impl Planner for Iiwd {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let p = self.params.clone();
        let mut soil = self.initial_soil(grid);
        // Least length to go from each state (cell, incoming move), for the
        // goal term and the exact filter: infinite where no continuation
        // reaches the destination (a turn-limit trap), and a sharper range
        // bound than the great-circle distance.
        let exact = uses_exact_search(&p).then(|| bounds::length_to_go(grid));
        let weight = static_weights(grid, &p, exact.as_ref());
        let moves = Moves::with_prune(grid, p.prune, exact);
        let step_max = walk::step_max(grid, p.step_max);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut colony = Colony::new(grid, &p, step_max);
        let mut counts = ctl.wants_progress().then(|| VisitCounts::new(grid.n_cells()));
        let mut best: Option<Found> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let mut last_fates = Fates::default();
        for it in 1..=p.i_max {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            colony.flow(grid, &p, &moves, &weight, &mut soil, step_max, &mut rng);
            let tally = colony.tally();
            let it_best = tally.best.map(|k| {
                let d = &colony.drops[k];
                global_update(&p, grid, &mut soil, &d.path, d.soil);
                Found {
                    timing: None,
                    path: d.path.clone(),
                    eval: grid.evaluate(&d.path),
                    iteration: it,
                }
            });
            if let Some(f) = &it_best {
                super::keep_if_faster(&mut best, f);
            }
            iterations = it;
            last_fates = tally.fates;
            if let Some(v) = counts.as_mut() {
                v.clear();
                for d in &colony.drops {
                    v.add_path(&d.path);
                }
            }
            ctl.report(&Progress {
                iteration: it,
                total: p.i_max,
                best: best.as_ref(),
                iteration_best: it_best.as_ref(),
                fates: tally.fates,
                distinct: tally.distinct,
                soil: Some(&soil),
                visits: counts.as_ref().map(VisitCounts::as_slice),
            });
        }
        self.last_soil = Some(soil);
        Outcome {
            algorithm: "iiwd",
            variant: self.variant(),
            status: status.or_no_path(&best),
            best,
            iterations,
            last_fates,
            work: (iterations * p.n_iwd) as u64,
            proven_optimal: false,
        }
    }
}

/// The part of (15) that does not change during a run: desirability from h
/// and the goal-directed term ([`walk::goal_terms`]), per directed edge.
pub(crate) fn static_weights(grid: &PlanningGrid, p: &IiwdParams, go: Option<&ToGo>) -> Vec<f64> {
    let n = grid.n_moves();
    let mut w = walk::goal_terms(grid, p.goal_beta, p.goal, go);
    for cell in 0..grid.n_cells() {
        for m in 0..n {
            let Some(e) = grid.edge(cell, m) else { continue };
            w[cell * n + m] *= iwd::desirability(p.selection, e.h_km);
        }
    }
    w
}

#[cfg(test)]
mod tests;
