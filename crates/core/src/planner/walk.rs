//! What the stochastic planners share: the feasible candidate moves of a
//! walker, the goal-directed term, roulette selection and whole random walks.
//!
//! Every heuristic (IIWD, ACO, GA, Q-learning's greedy path) picks its moves
//! from the same candidate set, so their results are comparable: from cell
//! `p`, having arrived by move `m_in`, a move `m` is a candidate when
//!
//! 1. it is an edge of the move graph (C1, C4, C5 and a positive ground
//!    speed are in the edge table),
//! 2. it honours the turn limit C2 from `m_in`,
//! 3. it leads to a cell the walker has not visited, and
//! 4. after it the destination can still be reached within L_max (C3),
//!    judged by the least length to go over (cell, incoming move) states
//!    ([`super::bounds`]); an infinite length to go marks a
//!    turn-limit trap, from which no continuation reaches the destination.
//!
//! A walker with no candidate stops, and [`Fate`] says why. The goal-directed
//! term `exp(beta (progress / step - 1))` is the one IIWD documents: 1 for a
//! move straight at the destination, exp(-beta) for one at right angles; it
//! never forbids a move, so walkers can get round obstacles.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::Fates;
use super::bounds::{self, ToGo};
use crate::grid::{Edge, PlanningGrid};
use crate::mission::{GoalMeasure, Prune};

/// One candidate move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The move's index in the grid's move set.
    pub m: usize,
    pub edge: Edge,
}

/// Why a walker stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fate {
    /// Reached the destination.
    Arrived,
    /// No move was possible (edges, turn limit, traps).
    DeadEnd,
    /// Every possible move led to a cell already visited.
    Revisit,
    /// Made Step_max moves without arriving.
    StepMax,
    /// Could not reach the destination within L_max any more.
    Range,
}

impl Fates {
    /// Counts one walker's fate.
    pub fn add(&mut self, f: Fate) {
        match f {
            Fate::Arrived => self.arrived += 1,
            Fate::DeadEnd => self.dead_end += 1,
            Fate::Revisit => self.revisit += 1,
            Fate::StepMax => self.step_max += 1,
            Fate::Range => self.range += 1,
        }
    }
}

/// What ruled candidates out, for the fate of a walker left with none.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Excluded {
    pub by_visit: bool,
    pub by_range: bool,
}

impl Excluded {
    /// The fate of a walker with no candidate.
    pub fn fate(self) -> Fate {
        if self.by_visit {
            Fate::Revisit
        } else if self.by_range {
            Fate::Range
        } else {
            Fate::DeadEnd
        }
    }
}

/// The range test of a grid's candidate moves (rule 4 above).
#[derive(Debug, Clone)]
enum RangeTest {
    /// The least length to go per state ([`bounds::length_to_go`]).
    Exact(ToGo),
    /// The great-circle distance from each cell to the destination.
    GreatCircle(Vec<f64>),
    /// The distance flown so far only.
    Flown,
}

/// The feasibility test of a grid's candidate moves.
#[derive(Debug, Clone)]
pub struct Moves {
    pub n_moves: usize,
    pub l_max_km: f64,
    range: RangeTest,
}

impl Moves {
    /// The feasibility test of `grid` (runs the backward state search on length).
    pub fn new(grid: &PlanningGrid) -> Moves {
        Moves::with_bounds(grid, bounds::length_to_go(grid))
    }

    /// The feasibility test from a least length to go already computed.
    pub fn with_bounds(grid: &PlanningGrid, dist_to_go: ToGo) -> Moves {
        Moves {
            n_moves: grid.n_moves(),
            l_max_km: grid.params.l_max_km,
            range: RangeTest::Exact(dist_to_go),
        }
    }

    /// The feasibility test of `prune`: `exact` uses `dist_to_go` when given
    /// (and runs the backward search otherwise); the others ignore it and
    /// run no search.
    pub fn with_prune(grid: &PlanningGrid, prune: Prune, dist_to_go: Option<ToGo>) -> Moves {
        let range = match prune {
            Prune::Exact => RangeTest::Exact(dist_to_go.unwrap_or_else(|| bounds::length_to_go(grid))),
            Prune::GreatCircle => RangeTest::GreatCircle((0..grid.n_cells()).map(|i| grid.dist_to_dest(i)).collect()),
            Prune::None => RangeTest::Flown,
        };
        Moves {
            n_moves: grid.n_moves(),
            l_max_km: grid.params.l_max_km,
            range,
        }
    }

    /// The least length to go per state, when the test uses it.
    pub fn length_to_go(&self) -> Option<&ToGo> {
        match &self.range {
            RangeTest::Exact(t) => Some(t),
            _ => None,
        }
    }

    /// The length still to fly after arriving at `cell` by move `m`, as the
    /// range test counts it: infinite when the destination cannot be reached
    /// from there (exact test only), 0 for the distance flown alone.
    #[inline]
    pub fn go_km(&self, cell: usize, m: usize) -> f64 {
        match &self.range {
            RangeTest::Exact(t) => t.per_state[cell * self.n_moves + m],
            RangeTest::GreatCircle(d) => d[cell],
            RangeTest::Flown => 0.0,
        }
    }

    /// Fills `out` with the candidate moves of a walker at `cur` that
    /// arrived by `prev_move` (`None`: the first move) having flown
    /// `dist_km`, in move order; `visited(cell)` says whether it has been at
    /// `cell`. Returns what ruled moves out.
    #[inline]
    pub fn candidates(
        &self,
        grid: &PlanningGrid,
        cur: usize,
        prev_move: Option<usize>,
        dist_km: f64,
        visited: impl Fn(usize) -> bool,
        out: &mut Vec<Step>,
    ) -> Excluded {
        out.clear();
        let mut ex = Excluded::default();
        for m in 0..self.n_moves {
            // The turn first: it is a table look-up and rules out most moves.
            if !grid.turn_ok(prev_move, m) {
                continue;
            }
            let Some(e) = grid.edge(cur, m) else { continue };
            let to = e.to as usize;
            if visited(to) {
                ex.by_visit = true;
                continue;
            }
            let go = self.go_km(to, m);
            if !go.is_finite() {
                continue;
            }
            if dist_km + e.dist_km + go > self.l_max_km {
                ex.by_range = true;
                continue;
            }
            out.push(Step { m, edge: e });
        }
        ex
    }
}

/// The goal-directed term of every directed edge, indexed `cell * n_moves +
/// m`: `exp(beta (min(progress / step, 1) - 1))`, progress the decrease of the
/// distance to the destination along the move (`Path`: the least length to
/// go over states, `go` or, when not given, a backward search run here;
/// `GreatCircle`: the great-circle distance). 0 where there is no edge or
/// the destination cannot be reached. `None`: 1 on every edge (no term).
pub fn goal_terms(grid: &PlanningGrid, beta: f64, measure: GoalMeasure, go: Option<&ToGo>) -> Vec<f64> {
    let n = grid.n_moves();
    let mut w = vec![0.0; grid.n_cells() * n];
    let owned;
    let go = match (measure, go) {
        (GoalMeasure::None, _) => {
            for cell in 0..grid.n_cells() {
                for m in 0..n {
                    if grid.edge(cell, m).is_some() {
                        w[cell * n + m] = 1.0;
                    }
                }
            }
            return w;
        }
        (GoalMeasure::Path, Some(go)) => Some(go),
        (GoalMeasure::Path, None) => {
            owned = bounds::length_to_go(grid);
            Some(&owned)
        }
        (GoalMeasure::GreatCircle, _) => None,
    };
    let to_dest: Vec<f64> = match measure {
        GoalMeasure::GreatCircle => (0..grid.n_cells()).map(|i| grid.dist_to_dest(i)).collect(),
        _ => Vec::new(),
    };
    // Least length to go from a cell, whichever way the walker arrived.
    let cell_go = |go: &ToGo, cell: usize| {
        if cell == grid.start {
            go.at_start
        } else {
            (0..n).map(|m| go.per_state[cell * n + m]).fold(f64::INFINITY, f64::min)
        }
    };
    for cell in 0..grid.n_cells() {
        let here = match go {
            Some(go) => cell_go(go, cell),
            None => to_dest[cell],
        };
        for m in 0..n {
            let Some(e) = grid.edge(cell, m) else { continue };
            let there = match go {
                Some(go) => go.per_state[e.to as usize * n + m],
                None => to_dest[e.to as usize],
            };
            if !(here.is_finite() && there.is_finite()) {
                continue;
            }
            let progress = ((here - there) / e.dist_km).min(1.0);
            w[cell * n + m] = (beta * (progress - 1.0)).exp();
        }
    }
    w
}

/// Roulette selection: index `i` with probability `weights[i] / total`
/// (`total` their sum, taken in order). One draw from `rng`; the last index
/// when rounding leaves the draw past the end.
#[inline]
pub fn roulette(rng: &mut ChaCha8Rng, weights: impl IntoIterator<Item = f64>, total: f64, len: usize) -> usize {
    let mut r = rng.random::<f64>() * total;
    for (i, w) in weights.into_iter().enumerate() {
        if r < w {
            return i;
        }
        r -= w;
    }
    len.saturating_sub(1)
}

/// Cells visited in the current walk: a stamp per cell, so starting a new
/// walk costs nothing.
#[derive(Debug, Clone)]
pub struct Visited {
    marks: Vec<u32>,
    stamp: u32,
}

impl Visited {
    pub fn new(n_cells: usize) -> Visited {
        Visited {
            marks: vec![0; n_cells],
            stamp: 1,
        }
    }

    /// Forgets every cell.
    pub fn clear(&mut self) {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.marks.fill(0);
            self.stamp = 1;
        }
    }

    #[inline]
    pub fn insert(&mut self, cell: usize) {
        self.marks[cell] = self.stamp;
    }

    #[inline]
    pub fn contains(&self, cell: usize) -> bool {
        self.marks[cell] == self.stamp
    }
}

/// Cells visited by each of several walkers that move at the same time
/// (IIWD's drops): one bit per walker and cell. Forgetting a walker's cells
/// costs the length of its walk, not the size of the grid.
#[derive(Debug, Clone)]
pub struct Visits {
    /// 64-bit words per cell.
    words: usize,
    /// `bits[cell * words + walker / 64]`, bit `walker % 64`.
    bits: Vec<u64>,
}

impl Visits {
    pub fn new(n_cells: usize, walkers: usize) -> Visits {
        let words = walkers.div_ceil(64).max(1);
        Visits {
            words,
            bits: vec![0; n_cells * words],
        }
    }

    #[inline]
    fn at(&self, walker: usize, cell: usize) -> (usize, u64) {
        (cell * self.words + walker / 64, 1u64 << (walker % 64))
    }

    #[inline]
    pub fn insert(&mut self, walker: usize, cell: usize) {
        let (i, bit) = self.at(walker, cell);
        self.bits[i] |= bit;
    }

    #[inline]
    pub fn contains(&self, walker: usize, cell: usize) -> bool {
        let (i, bit) = self.at(walker, cell);
        self.bits[i] & bit != 0
    }

    /// Forgets that `walker` visited the cells of `cells`.
    pub fn forget(&mut self, walker: usize, cells: &[usize]) {
        for &c in cells {
            let (i, bit) = self.at(walker, c);
            self.bits[i] &= !bit;
        }
    }
}

/// How many walkers of one iteration passed through each cell, kept only
/// while someone watches the run ([`super::RunCtl::wants_progress`]): the
/// console's drops layer. Clearing touches only the cells counted, so an
/// iteration costs the length of its paths, not the size of the grid.
#[derive(Debug, Clone, Default)]
pub struct VisitCounts {
    counts: Vec<u32>,
    /// Cells whose count is not zero.
    touched: Vec<usize>,
}

impl VisitCounts {
    pub fn new(n_cells: usize) -> VisitCounts {
        VisitCounts {
            counts: vec![0; n_cells],
            touched: Vec::new(),
        }
    }

    /// Counts one walker's path (each cell once per walker: paths do not
    /// revisit).
    pub fn add_path(&mut self, path: &[usize]) {
        for &c in path {
            let n = &mut self.counts[c];
            if *n == 0 {
                self.touched.push(c);
            }
            *n = n.saturating_add(1);
        }
    }

    /// Every count back to zero, for the next iteration.
    pub fn clear(&mut self) {
        for c in self.touched.drain(..) {
            self.counts[c] = 0;
        }
    }

    /// The counts, indexed by cell.
    pub fn as_slice(&self) -> &[u32] {
        &self.counts
    }
}

/// A hash of a path (the same on every machine), for counting distinct paths.
pub fn path_hash(path: &[usize]) -> u64 {
    let mut h = DefaultHasher::new();
    path.hash(&mut h);
    h.finish()
}

/// The number of distinct values among `hashes`.
pub fn count_distinct(mut hashes: Vec<u64>) -> usize {
    hashes.sort_unstable();
    hashes.dedup();
    hashes.len()
}

/// The number of distinct paths among `paths`.
pub fn distinct_paths<'a>(paths: impl IntoIterator<Item = &'a [usize]>) -> usize {
    count_distinct(paths.into_iter().map(path_hash).collect())
}

/// A walk from the start that ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Walked {
    /// Cells from the start (to the destination when it arrived).
    pub path: Vec<usize>,
    /// The move that reached each cell after the start.
    pub moves: Vec<usize>,
    pub dist_km: f64,
    pub time_h: f64,
    pub fate: Fate,
}

/// Buffers for [`random_walk`], reused across walks.
pub struct Walker {
    pub visited: Visited,
    cand: Vec<Step>,
    weights: Vec<f64>,
}

impl Walker {
    pub fn new(grid: &PlanningGrid) -> Walker {
        Walker {
            visited: Visited::new(grid.n_cells()),
            cand: Vec::with_capacity(grid.n_moves()),
            weights: Vec::with_capacity(grid.n_moves()),
        }
    }

    /// One walk from the start, each move drawn among the candidates with
    /// probability proportional to `weight(cell, step)`, for at most
    /// `step_max` moves. A candidate of weight 0 is never drawn unless all
    /// are 0, when the draw is uniform.
    pub fn random_walk(
        &mut self,
        grid: &PlanningGrid,
        moves: &Moves,
        step_max: usize,
        rng: &mut ChaCha8Rng,
        mut weight: impl FnMut(usize, &Step) -> f64,
    ) -> Walked {
        let mut w = Walked {
            path: vec![grid.start],
            moves: Vec::new(),
            dist_km: 0.0,
            time_h: 0.0,
            fate: Fate::StepMax,
        };
        self.visited.clear();
        self.visited.insert(grid.start);
        let mut cur = grid.start;
        let mut prev = None;
        for _ in 0..step_max {
            let visited = &self.visited;
            let ex = moves.candidates(grid, cur, prev, w.dist_km, |c| visited.contains(c), &mut self.cand);
            if self.cand.is_empty() {
                w.fate = ex.fate();
                return w;
            }
            self.weights.clear();
            let mut total = 0.0;
            for s in &self.cand {
                let x = weight(cur, s);
                let x = if x.is_finite() && x > 0.0 { x } else { 0.0 };
                total += x;
                self.weights.push(x);
            }
            let k = if total > 0.0 {
                roulette(rng, self.weights.iter().copied(), total, self.cand.len())
            } else {
                rng.random_range(0..self.cand.len())
            };
            let s = self.cand[k];
            w.dist_km += s.edge.dist_km;
            w.time_h += s.edge.time_h;
            cur = s.edge.to as usize;
            prev = Some(s.m);
            w.path.push(cur);
            w.moves.push(s.m);
            self.visited.insert(cur);
            if cur == grid.dest {
                w.fate = Fate::Arrived;
                return w;
            }
        }
        w
    }
}

/// Length and time of a path summed in path order from the edge table, as
/// [`PlanningGrid::evaluate`] sums them; `None` when a step is not an edge.
pub fn path_sums(grid: &PlanningGrid, path: &[usize]) -> Option<(f64, f64)> {
    let (mut d, mut t) = (0.0, 0.0);
    for w in path.windows(2) {
        let m = grid.move_between(w[0], w[1])?;
        let e = grid.edge(w[0], m)?;
        d += e.dist_km;
        t += e.time_h;
    }
    Some((d, t))
}

/// A stop rule: Step_max from a parameter, 0 meaning 4 (rows + cols).
pub fn step_max(grid: &PlanningGrid, param: usize) -> usize {
    if param == 0 { 4 * (grid.rows + grid.cols) } else { param }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;
    use rand::SeedableRng;

    #[test]
    fn random_walks_that_arrive_are_feasible() {
        let mut arrived = 0;
        for seed in 0..60 {
            let Some(g) = testgrid::random(seed, 7, 9, 0.2, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            let moves = Moves::new(&g);
            let goal = goal_terms(&g, 8.0, GoalMeasure::Path, moves.length_to_go());
            let mut walker = Walker::new(&g);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let n = g.n_moves();
            for _ in 0..5 {
                let w = walker.random_walk(&g, &moves, 100, &mut rng, |c, s| goal[c * n + s.m]);
                if w.fate == Fate::Arrived {
                    arrived += 1;
                    let ev = g.evaluate(&w.path);
                    assert!(ev.feasible(), "seed {seed}: {:?} {ev:?}", w.path);
                    let (d, t) = path_sums(&g, &w.path).expect("edges");
                    assert_eq!(d.to_bits(), ev.metrics.distance_km.to_bits());
                    assert_eq!(t.to_bits(), ev.metrics.flight_time_h.to_bits());
                    assert_eq!(w.moves.len() + 1, w.path.len());
                } else {
                    // A walk that stops early stops for a reason.
                    assert_ne!(w.fate, Fate::StepMax, "seed {seed}");
                }
            }
        }
        assert!(arrived > 100, "{arrived}");
    }

    #[test]
    fn roulette_follows_the_weights() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let w = [1.0, 0.0, 3.0];
        let mut hits = [0usize; 3];
        for _ in 0..4000 {
            hits[roulette(&mut rng, w.iter().copied(), 4.0, 3)] += 1;
        }
        assert_eq!(hits[1], 0);
        assert!((2700..3300).contains(&hits[2]), "{hits:?}");
    }

    #[test]
    fn visited_forgets_on_clear() {
        let mut v = Visited::new(4);
        v.insert(2);
        assert!(v.contains(2) && !v.contains(1));
        v.clear();
        assert!(!v.contains(2));
    }

    #[test]
    fn visits_keep_each_walker_apart_and_forget_a_walk() {
        // 130 walkers: three words per cell.
        let mut v = Visits::new(5, 130);
        v.insert(0, 1);
        v.insert(64, 1);
        v.insert(129, 4);
        assert!(v.contains(0, 1) && v.contains(64, 1) && v.contains(129, 4));
        assert!(!v.contains(1, 1) && !v.contains(63, 1) && !v.contains(129, 1) && !v.contains(0, 4));
        v.forget(0, &[1, 2]);
        assert!(!v.contains(0, 1) && v.contains(64, 1));
    }

    #[test]
    fn visit_counts_count_walkers_per_cell_and_clear_to_zero() {
        let mut v = VisitCounts::new(6);
        v.add_path(&[0, 1, 2]);
        v.add_path(&[0, 3, 2]);
        assert_eq!(v.as_slice(), &[2, 1, 2, 1, 0, 0]);
        v.clear();
        assert_eq!(v.as_slice(), &[0; 6]);
        v.add_path(&[5]);
        assert_eq!(v.as_slice(), &[0, 0, 0, 0, 0, 1]);
    }

    #[test]
    fn distinct_paths_counts_each_path_once() {
        let (a, b) = (vec![1, 2, 3], vec![1, 4, 3]);
        assert_eq!(distinct_paths([&a[..], &b[..], &a[..]]), 2);
        assert_eq!(distinct_paths(std::iter::empty()), 0);
    }
}
