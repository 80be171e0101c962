//! Lower bounds on what is left to fly: the least time and the least length
//! to go to the destination from every state (cell, incoming move).
//!
//! Both come from one backward state search (Dijkstra from the destination
//! over the states, the turn limit C2 exact, repeated cells and the range
//! ignored), run on one edge weight. The exact optimum ([`super::optimal`])
//! uses the time to go as its bound and the length to go for C3; the walkers
//! ([`super::walk`]) use the length to go to rule out moves after which the
//! destination is out of range or unreachable (a turn-limit trap), and IIWD's
//! goal-directed term measures progress along it.
//!
//! A walk through the start is left out (a simple path never returns to it),
//! and so is one through the destination; the search checks the cancel flag
//! every [`CANCEL_EVERY_SETTLED`] settled states.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::RunCtl;
use crate::grid::{Edge, PlanningGrid};

/// The state searches check the cancel flag every this many settled states.
const CANCEL_EVERY_SETTLED: u64 = 1 << 16;

/// The least cost to go to the destination from every state, over walks
/// that keep the turn limit (repeated cells and range ignored), by one edge
/// weight (time or length).
#[derive(Debug, Clone)]
pub struct ToGo {
    n_moves: usize,
    /// Indexed `cell * n_moves + m`, the state "at `cell`, arrived by move
    /// `m`"; infinite where the destination cannot be reached. Walks through
    /// the start are left out (a simple path never returns to it), so the
    /// start's own states are infinite.
    pub per_state: Vec<f64>,
    /// The least cost to go from the start (with its initial direction, if any).
    pub at_start: f64,
    /// States settled by the search.
    pub settled: u64,
}

impl ToGo {
    /// The cost to go at `cell` having arrived by `m_in` (`None`: the start).
    pub fn at(&self, cell: usize, m_in: Option<usize>) -> f64 {
        match m_in {
            Some(m) => self.per_state[cell * self.n_moves + m],
            None => self.at_start,
        }
    }
}

/// Lower bounds of the exact search: least time and least length to go.
#[derive(Debug, Clone)]
pub struct LowerBounds {
    pub time_h: ToGo,
    pub dist_km: ToGo,
}

/// Both backward state searches of `grid`.
pub fn lower_bounds(grid: &PlanningGrid) -> LowerBounds {
    LowerBounds {
        time_h: time_to_go(grid),
        dist_km: length_to_go(grid),
    }
}

/// The backward state search on step times: least time to go per state.
pub fn time_to_go(grid: &PlanningGrid) -> ToGo {
    // Without a cancel flag the search always finishes.
    to_go(grid, |e| e.time_h, &RunCtl::default()).unwrap_or_else(|| unreachable_to_go(grid))
}

/// The backward state search on step lengths alone: least length to go per
/// state (for walkers' range and dead-end checks, which need no times).
pub fn length_to_go(grid: &PlanningGrid) -> ToGo {
    to_go(grid, |e| e.dist_km, &RunCtl::default()).unwrap_or_else(|| unreachable_to_go(grid))
}

fn unreachable_to_go(grid: &PlanningGrid) -> ToGo {
    ToGo {
        n_moves: grid.n_moves(),
        per_state: vec![f64::INFINITY; grid.n_cells() * grid.n_moves()],
        at_start: f64::INFINITY,
        settled: 0,
    }
}

/// The backward state search by edge weight `w`; `None` when cancelled.
pub(super) fn to_go(grid: &PlanningGrid, w: impl Fn(&Edge) -> f64, ctl: &RunCtl<'_>) -> Option<ToGo> {
    to_go_avoiding(grid, w, None, ctl)
}

/// An entry of a search queue over states: least key first, then least
/// state (the exact 4D search uses it too).
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct Queued {
    pub(crate) key: f64,
    pub(crate) state: u32,
}

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .key
            .total_cmp(&self.key)
            .then_with(|| other.state.cmp(&self.state))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The backward state search by edge weight `w`, passing through no cell
/// marked in `excluded` (nor the start); `None` when cancelled.
pub(super) fn to_go_avoiding(
    grid: &PlanningGrid,
    w: impl Fn(&Edge) -> f64,
    excluded: Option<&[bool]>,
    ctl: &RunCtl<'_>,
) -> Option<ToGo> {
    let n = grid.n_moves();
    let n_cells = grid.n_cells();
    // rev[m]: the move opposite m (both move sets are symmetric).
    let rev: Vec<usize> = grid
        .moves
        .iter()
        .map(|&(dr, dc)| grid.moves.iter().position(|&x| x == (-dr, -dc)).unwrap_or(usize::MAX))
        .collect();
    let pred = |cell: usize, m: usize| -> Option<usize> {
        let r = rev[m];
        if r == usize::MAX {
            return None;
        }
        let p = grid.step(cell, r)?;
        grid.edge(p, m).map(|_| p)
    };
    // has_in[cell * n + m]: some edge arrives at cell by move m (a byte a
    // state: a bitset saves 7 bytes a state but made the search 4-8 % slower).
    let mut has_in = vec![false; n_cells * n];
    for cell in 0..n_cells {
        for m in 0..n {
            if let Some(e) = grid.edge(cell, m) {
                has_in[e.to as usize * n + m] = true;
            }
        }
    }
    let arrives = |s: usize| has_in[s];
    let mut val = vec![f64::INFINITY; n_cells * n];
    // The queue holds about the search front; it grows when it needs to.
    let mut heap = BinaryHeap::with_capacity(4 * (grid.rows + grid.cols) * n);
    for m in 0..n {
        let s = grid.dest * n + m;
        if arrives(s) {
            val[s] = 0.0;
            heap.push(Queued {
                key: 0.0,
                state: s as u32,
            });
        }
    }
    let mut settled = 0u64;
    while let Some(Queued { key, state }) = heap.pop() {
        let s = state as usize;
        if key > val[s] {
            continue;
        }
        settled += 1;
        if settled.is_multiple_of(CANCEL_EVERY_SETTLED) && ctl.cancelled() {
            return None;
        }
        let (cell, m) = (s / n, s % n);
        let Some(p) = pred(cell, m) else { continue };
        if p == grid.start || p == grid.dest || excluded.is_some_and(|x| x[p]) {
            // No simple path passes through the start or the destination
            // (or, for a refined bound, the cells already on the path).
            continue;
        }
        let Some(e) = grid.edge(p, m) else { continue };
        let cand = key + w(&e);
        for m_in in 0..n {
            let ps = p * n + m_in;
            if arrives(ps) && grid.turn_ok(Some(m_in), m) && cand < val[ps] {
                val[ps] = cand;
                heap.push(Queued {
                    key: cand,
                    state: ps as u32,
                });
            }
        }
    }
    let mut at_start = f64::INFINITY;
    for m in 0..n {
        if !grid.turn_ok(None, m) {
            continue;
        }
        if let Some(e) = grid.edge(grid.start, m) {
            at_start = at_start.min(w(&e) + val[e.to as usize * n + m]);
        }
    }
    Some(ToGo {
        n_moves: n,
        per_state: val,
        at_start,
        settled,
    })
}
