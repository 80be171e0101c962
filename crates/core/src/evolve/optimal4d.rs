//! The exact minimum-time simple path on the time-dependent graph
//! ([`crate::evolve::TimeGraph`]): evolving weather (4D), flight levels
//! (3D), or both, in the spirit of the static optimum ([`crate::planner::optimal`]).
//!
//! The problem: from the start (at the start level, at the departure time)
//! to the destination (at any level) by moves of the graph, flown on
//! arrival (no waiting), each move possible at its departure time (ground
//! speed positive throughout, within the horizon, both cells free at both
//! levels over its interval), consecutive moves within the turn limit (C2),
//! at most `max_changes` level changes, total length at most L_max (C3), no
//! cell twice; minimise the arrival time.
//!
//! 1. **Backward static bound.** A Dijkstra search backwards from the
//!    destination over states (cell, level, incoming move), each move at the
//!    fastest of its ground speeds over the horizon (and the climb time when
//!    it changes level), over cells free in at least one product: for every
//!    state a least time to go that holds at every time. The same search on
//!    lengths gives the least length to go (for C3). It runs over moves
//!    (a state's cost is the least over the moves its turn limit allows, set
//!    when the first of them is taken from the queue), with a radix heap.
//! 2. **Forward time-dependent search** over states (cell, level, incoming
//!    move, changes so far) on a relaxation whose arrival functions are
//!    non-decreasing: waiting is allowed, so a move's arrival is the earliest
//!    over departures at or after the time the state is reached
//!    ([`TimeGraph::earliest`]); the start cell is never re-entered; the
//!    range and repeated cells are ignored. It is A*: states are taken in
//!    order of arrival plus the time to go of step 1, a consistent bound
//!    (every relaxed move takes at least its bound-graph time, since the
//!    ground speed between products is never above the fastest of them), so
//!    the order among states of one (cell, level, move) is by arrival, as
//!    in Dijkstra, and states the bound says cannot reach the destination
//!    are never queued. A state reached with more changes than one already
//!    settled at the same (cell, level, move) is dominated. The first
//!    destination state settled gives a lower bound on the optimum, and its
//!    walk. If the walk, flown exactly (no waits), is feasible and arrives
//!    at the bound, it is the optimum.
//! 3. **Branch and bound** otherwise (the walk waits somewhere, repeats a
//!    cell or breaks C3): a depth-first search over simple paths with the
//!    exact travel times and windows, children tried in order of `arrival +
//!    time to go`, pruned when that reaches the incumbent, when the length
//!    plus the least length to go exceeds L_max, or when a cell would
//!    repeat. The relaxation's walk, if feasible when flown exactly, is the
//!    first incumbent. At `max_expansions` expansions it stops with
//!    [`Status::EffortLimit`] and the least bound still waiting.
//!
//! Frozen weather (one product held for all time) at one level is the
//! static problem, and this search then finds the static optimum's time.
//! Bounds are compared with a relative slack of 1e-12, as in the static
//! optimum.

use std::collections::BinaryHeap;

mod heap;

use super::path::{Plan4, evaluate};
use super::{Eval4, TimeGraph};
use crate::mission::OptimalParams;
use crate::planner::bounds::Queued;
use crate::planner::{Fates, Found, Outcome, Progress, RunCtl, Status};
use heap::RadixHeap;

/// Relative slack on bounds (rounding of sums taken in different orders).
const REL_EPS: f64 = 1e-12;
/// Arrivals within this many hours of each other are ties, broken by fewer
/// level changes, then less risk (issue 25).
const TIE_H: f64 = 1e-9;
/// The searches check the cancel flag every this many steps.
const CANCEL_EVERY: u64 = 4096;

/// How a 4D search ended.
#[derive(Debug, Clone)]
pub struct Result4 {
    pub best: Option<Plan4>,
    pub status: Status,
    pub proven_optimal: bool,
    /// `state-search` or `branch-and-bound (...)`.
    pub variant: String,
    /// States settled by the searches plus nodes expanded by the branch and
    /// bound.
    pub work: u64,
    /// The proven lower bound on the flight time (hours).
    pub lower_bound_h: f64,
}

impl Result4 {
    /// As the planner trait's outcome (the path's cells; the evaluation in
    /// the static shape).
    pub fn outcome(&self) -> Outcome {
        Outcome {
            algorithm: "optimal",
            variant: self.variant.clone(),
            best: self.best.as_ref().map(|p| Found {
                timing: Some(p.points.clone()),
                path: p.cells(),
                eval: p.eval.as_evaluation(),
                iteration: 0,
            }),
            status: self.status,
            iterations: 1,
            last_fates: Fates::default(),
            work: self.work,
            proven_optimal: self.proven_optimal,
        }
    }
}

/// A least cost to go per state (cell, level, incoming move), indexed
/// `(cell * L + level) * n + m`.
#[derive(Debug, Clone)]
pub struct ToGo4 {
    pub per_state: Vec<f64>,
    /// From the start (at the start level, no incoming move).
    pub at_start: f64,
    pub settled: u64,
}

/// Which weight the backward search uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weight {
    /// The fastest time of a move over the horizon.
    Time,
    /// Its length.
    Length,
}

/// Whether the bound graph has the move from (cell, l1) by m to l2: C1, a
/// positive fastest speed, all four (cell, level) pairs free in at least one
/// product.
fn bound_edge(g: &TimeGraph, l1: usize, cell: usize, m: usize, l2: usize) -> Option<(usize, f64, f64)> {
    if !g.long_enough(cell, m) {
        return None;
    }
    let to = g.step(cell, m)?;
    let v = g.fastest_kmh(l1, cell, m);
    if !crate::evolve::graph::positive(v) {
        return None;
    }
    if !(g.ever_free(l1, cell) && g.ever_free(l1, to) && g.ever_free(l2, cell) && g.ever_free(l2, to)) {
        return None;
    }
    let d = g.dist_km(cell, m);
    Some((to, d, (d / v).max(g.climb_h(l1, l2))))
}

/// The backward static search: least time (or length) to go per state.
/// `None` when cancelled.
pub fn to_go(g: &TimeGraph, weight: Weight, ctl: &RunCtl<'_>) -> Option<ToGo4> {
    let n = g.n_moves;
    let nl = g.n_levels();
    let cells = g.n_cells();
    let idx = |cell: usize, l: usize, m: usize| (cell * nl + l) * n + m;
    let w = |d: f64, t: f64| match weight {
        Weight::Time => t,
        Weight::Length => d,
    };
    let rev: Vec<usize> = g
        .moves
        .iter()
        .map(|&(dr, dc)| g.moves.iter().position(|&x| x == (-dr, -dc)).unwrap_or(usize::MAX))
        .collect();
    // Dijkstra over moves: `edge[e]` for e = (cell, l1, m) is the least
    // cost to go through move m out of (cell, l1), to any level; a state's
    // cost is the least over the moves its turn limit allows, so it is set
    // (final) when the first of them leaves the heap. Each state is then
    // expanded once, each move queued at most once per level it ends at. A
    // state no move of the bound graph enters keeps an infinite cost.
    const UNSEEN: u8 = 0;
    const SET: u8 = 1;
    const NO_WAY_IN: u8 = 2;
    let mut val = vec![f64::INFINITY; cells * nl * n];
    let mut mark = vec![UNSEEN; cells * nl * n];
    let mut edge = vec![f64::INFINITY; cells * nl * n];
    let mut edge_done = vec![false; cells * nl * n];
    let mut heap = RadixHeap::new();
    let mut settled = 0u64;
    // Queues the moves into state `s` (cost `key` to go) from its
    // predecessor cell; whether any move of the bound graph enters `s`.
    let expand = |s: usize, key: f64, edge: &mut [f64], edge_done: &[bool], heap: &mut RadixHeap| {
        let (cell, l2, m) = (s / (nl * n), (s / n) % nl, s % n);
        if rev[m] == usize::MAX {
            return false;
        }
        let Some(p) = g.step(cell, rev[m]) else { return false };
        let queue = p != g.start && p != g.dest;
        let mut way_in = false;
        for l1 in g.level_options(l2) {
            let Some((to, d, t)) = bound_edge(g, l1, p, m, l2) else {
                continue;
            };
            debug_assert_eq!(to, cell);
            way_in = true;
            if !queue || (l1 != l2 && g.spec.max_changes == 0) {
                continue;
            }
            let cand = key + w(d, t);
            let e = idx(p, l1, m);
            if !edge_done[e] && cand < edge[e] {
                edge[e] = cand;
                heap.push(cand, e as u32);
            }
        }
        way_in
    };
    for l in 0..nl {
        for m in 0..n {
            let s = idx(g.dest, l, m);
            if expand(s, 0.0, &mut edge, &edge_done, &mut heap) {
                val[s] = 0.0;
                mark[s] = SET;
                settled += 1;
            } else {
                mark[s] = NO_WAY_IN;
            }
        }
    }
    while let Some((key, state)) = heap.pop() {
        let e = state as usize;
        if edge_done[e] {
            continue;
        }
        edge_done[e] = true;
        let m = e % n;
        let base = e - m;
        for m_in in 0..n {
            let s = base + m_in;
            if mark[s] != UNSEEN || !g.turn_ok(Some(m_in), m) {
                continue;
            }
            if expand(s, key, &mut edge, &edge_done, &mut heap) {
                val[s] = key;
                mark[s] = SET;
                settled += 1;
                if settled.is_multiple_of(CANCEL_EVERY * 16) && ctl.cancelled() {
                    return None;
                }
            } else {
                mark[s] = NO_WAY_IN;
            }
        }
    }
    let mut at_start = f64::INFINITY;
    let l0 = g.spec.start_level;
    for m in 0..n {
        if !g.turn_ok(None, m) {
            continue;
        }
        for l2 in g.level_options(l0) {
            if l2 != l0 && g.spec.max_changes == 0 {
                continue;
            }
            if let Some((to, d, t)) = bound_edge(g, l0, g.start, m, l2) {
                at_start = at_start.min(w(d, t) + val[idx(to, l2, m)]);
            }
        }
    }
    Some(ToGo4 {
        per_state: val,
        at_start,
        settled,
    })
}

/// The forward search's result: the relaxed earliest arrival at the
/// destination and the walk to it as (cell, level).
struct Relaxed {
    /// The least arrival of the relaxation: a lower bound on the optimum.
    bound_h: f64,
    /// The arrival of `walk` (within [`TIE_H`] of `bound_h`).
    arrival_h: f64,
    walk: Vec<(usize, usize)>,
}

/// The forward time-dependent Dijkstra on the waiting relaxation; `None`
/// inside when the destination is unreachable, outer `None` when cancelled.
fn forward(g: &TimeGraph, time: &ToGo4, ctl: &RunCtl<'_>, work: &mut u64) -> Option<Option<Relaxed>> {
    let n = g.n_moves;
    let nl = g.n_levels();
    let nc = if nl == 1 { 1 } else { g.spec.max_changes + 1 };
    let cells = g.n_cells();
    let n_states = cells * nl * n * nc;
    let start_state = n_states;
    let enc = |cell: usize, l: usize, m: usize, c: usize| ((cell * nl + l) * n + m) * nc + c;
    let mut tau = vec![f64::INFINITY; n_states + 1];
    let mut pred = vec![u32::MAX; n_states + 1];
    let mut settled = vec![false; n_states + 1];
    // The fewest changes settled per (cell, level, move).
    let mut min_c = vec![u8::MAX; cells * nl * n];
    let mut heap = BinaryHeap::new();
    tau[start_state] = g.spec.depart_h;
    heap.push(Queued {
        key: g.spec.depart_h + time.at_start,
        state: start_state as u32,
    });
    let mut steps = 0u64;
    let mut found = None;
    let mut bound_h = f64::INFINITY;
    while let Some(Queued { state, .. }) = heap.pop() {
        let s = state as usize;
        if settled[s] {
            continue;
        }
        let t = tau[s];
        settled[s] = true;
        steps += 1;
        if steps.is_multiple_of(CANCEL_EVERY) && ctl.cancelled() {
            *work += steps;
            return None;
        }
        let (cell, l, m_in, c) = if s == start_state {
            (g.start, g.spec.start_level, None, 0)
        } else {
            let key = s / nc;
            let c = s % nc;
            if usize::from(min_c[key]) <= c {
                continue;
            }
            min_c[key] = c as u8;
            (key / (nl * n), (key / n) % nl, Some(key % n), c)
        };
        if cell == g.dest {
            found = Some(s);
            bound_h = t;
            // Other destination states arriving within TIE_H are ties (a
            // last move that climbs takes max(travel, climb), so it often
            // ties the one that stays): take them off the queue for
            // `tie_break` to choose from.
            let mut ties = vec![s];
            while let Some(q) = heap.peek() {
                if q.key > t + TIE_H {
                    break;
                }
                let s2 = q.state as usize;
                heap.pop();
                if s2 != start_state && !settled[s2] && (s2 / nc) / (nl * n) == g.dest {
                    settled[s2] = true;
                    ties.push(s2);
                }
            }
            if ties.len() > 1 {
                found = Some(tie_break(g, &pred, &tau, &ties, nc));
            }
            break;
        }
        for m in 0..n {
            if !g.turn_ok(m_in, m) {
                continue;
            }
            let Some(to) = g.step(cell, m) else { continue };
            if to == g.start {
                continue;
            }
            for l2 in g.level_options(l) {
                let c2 = c + usize::from(l2 != l);
                if c2 >= nc {
                    continue;
                }
                let key2 = (to * nl + l2) * n + m;
                if usize::from(min_c[key2]) <= c2 {
                    continue;
                }
                let h = time.per_state[key2];
                if !h.is_finite() {
                    continue;
                }
                let Some(a) = g.earliest(l, cell, m, l2, t) else {
                    continue;
                };
                let s2 = enc(to, l2, m, c2);
                if a < tau[s2] {
                    tau[s2] = a;
                    pred[s2] = s as u32;
                    heap.push(Queued {
                        key: a + h,
                        state: s2 as u32,
                    });
                }
            }
        }
    }
    *work += steps;
    let Some(end) = found else { return Some(None) };
    Some(Some(Relaxed {
        bound_h,
        arrival_h: tau[end],
        walk: walk_back(g, &pred, end, nc),
    }))
}

/// Among destination states whose arrivals tie (within [`TIE_H`]), the
/// one whose walk is feasible flown exactly (no waits), then has the fewest
/// level changes, then the least risk, then arrives first (issue 25: a tie
/// in time should not cost a pointless level change).
fn tie_break(g: &TimeGraph, pred: &[u32], tau: &[f64], ties: &[usize], nc: usize) -> usize {
    let rank = |s: usize| {
        let plan = plan_of(g, walk_back(g, pred, s, nc));
        let e = &plan.eval;
        (
            !at_bound(e, tau[s] + TIE_H),
            e.level_changes,
            e.metrics.risk_degree,
            tau[s],
        )
    };
    let mut best = ties[0];
    let mut best_rank = rank(best);
    for &s in &ties[1..] {
        let r = rank(s);
        let better = (r.0, r.1)
            .cmp(&(best_rank.0, best_rank.1))
            .then(r.2.total_cmp(&best_rank.2))
            .then(r.3.total_cmp(&best_rank.3))
            .is_lt();
        if better {
            best = s;
            best_rank = r;
        }
    }
    best
}

/// The relaxation's walk to state `end`, as (cell, level) from the start,
/// read back through `pred` (the start state is the last, `pred.len() - 1`;
/// states are ((cell * levels + level) * moves + move) * nc + changes).
fn walk_back(g: &TimeGraph, pred: &[u32], end: usize, nc: usize) -> Vec<(usize, usize)> {
    let (n, nl) = (g.n_moves, g.n_levels());
    let start_state = pred.len() - 1;
    let mut walk = Vec::new();
    let mut s = end;
    while s != start_state {
        let key = s / nc;
        walk.push((key / (nl * n), (key / n) % nl));
        s = pred[s] as usize;
        if walk.len() > start_state {
            break;
        }
    }
    walk.push((g.start, g.spec.start_level));
    walk.reverse();
    walk
}

/// A node of the branch and bound on its stack.
struct Frame {
    cell: u32,
    level: u8,
    changes: u8,
    first: u32,
    next: u32,
    end: u32,
}

/// A child waiting on the stack.
#[derive(Clone, Copy)]
struct Child {
    /// Lower bound on the arrival of a whole path through it.
    f: f64,
    t: f64,
    d: f64,
    to: u32,
    m: u8,
    level: u8,
}

enum BbEnd {
    Exhausted,
    Limit,
    Cancelled,
}

struct BranchAndBound<'g> {
    g: &'g TimeGraph,
    time: &'g ToGo4,
    dist: &'g ToGo4,
    l_max_slack: f64,
    max_expansions: u64,
    expansions: u64,
    frames: Vec<Frame>,
    children: Vec<Child>,
    visited: Vec<bool>,
    best_time: f64,
    best: Option<Vec<(usize, usize)>>,
}

impl BranchAndBound<'_> {
    fn cutoff(&self) -> f64 {
        if self.best_time.is_finite() {
            self.best_time * (1.0 - REL_EPS)
        } else {
            f64::INFINITY
        }
    }

    fn expand(&mut self, cell: usize, level: usize, changes: usize, m_in: Option<usize>, t: f64, d: f64) {
        self.expansions += 1;
        let g = self.g;
        let n = g.n_moves;
        let nl = g.n_levels();
        let first = self.children.len();
        self.frames.push(Frame {
            cell: cell as u32,
            level: level as u8,
            changes: changes as u8,
            first: first as u32,
            next: first as u32,
            end: first as u32,
        });
        self.visited[cell] = true;
        let cutoff = self.cutoff();
        let l_max = g.l_max_km;
        let mut arrival: Option<(f64, usize)> = None;
        for m in 0..n {
            if !g.turn_ok(m_in, m) {
                continue;
            }
            let Some(to) = g.step(cell, m) else { continue };
            if self.visited[to] {
                continue;
            }
            let d2 = d + g.dist_km(cell, m);
            for l2 in g.level_options(level) {
                let c2 = changes + usize::from(l2 != level);
                if c2 > g.spec.max_changes {
                    continue;
                }
                let Some(t2) = g.arrive(level, cell, m, l2, t) else {
                    continue;
                };
                if to == g.dest {
                    // Ties in time (TIE_H) go to the move that keeps the level.
                    let better =
                        |(a, la): (f64, usize)| t2 < a - TIE_H || (t2 <= a + TIE_H && l2 == level && la != level);
                    if d2 <= l_max && t2 < cutoff && arrival.is_none_or(better) {
                        arrival = Some((t2, l2));
                    }
                    continue;
                }
                let s = (to * nl + l2) * n + m;
                let f = t2 + self.time.per_state[s];
                if f >= cutoff || d2 + self.dist.per_state[s] > self.l_max_slack {
                    continue;
                }
                self.children.push(Child {
                    f,
                    t: t2,
                    d: d2,
                    to: to as u32,
                    m: m as u8,
                    level: l2 as u8,
                });
            }
        }
        let kids = &mut self.children[first..];
        kids.sort_unstable_by(|a, b| a.f.total_cmp(&b.f).then(a.m.cmp(&b.m)).then(a.level.cmp(&b.level)));
        if let Some(top) = self.frames.last_mut() {
            top.end = self.children.len() as u32;
        }
        if let Some((t2, l2)) = arrival {
            let mut path: Vec<(usize, usize)> = self
                .frames
                .iter()
                .map(|f| (f.cell as usize, usize::from(f.level)))
                .collect();
            path.push((g.dest, l2));
            self.best_time = t2;
            self.best = Some(path);
        }
    }

    fn pop(&mut self) {
        if let Some(fr) = self.frames.pop() {
            self.visited[fr.cell as usize] = false;
            self.children.truncate(fr.first as usize);
        }
    }

    /// The least bound over the children still waiting, capped by the
    /// incumbent.
    fn frontier_bound(&self) -> f64 {
        let mut lb = self.best_time;
        for fr in &self.frames {
            if fr.next < fr.end {
                lb = lb.min(self.children[fr.next as usize].f);
            }
        }
        lb
    }

    fn run(&mut self, ctl: &RunCtl<'_>) -> BbEnd {
        let g = self.g;
        self.expand(g.start, g.spec.start_level, 0, None, g.spec.depart_h, 0.0);
        while let Some(top) = self.frames.last() {
            let cutoff = self.cutoff();
            let child = (top.next < top.end)
                .then(|| self.children[top.next as usize])
                .filter(|c| c.f < cutoff);
            let Some(child) = child else {
                self.pop();
                continue;
            };
            if self.expansions >= self.max_expansions {
                return BbEnd::Limit;
            }
            if self.expansions.is_multiple_of(CANCEL_EVERY) && ctl.cancelled() {
                return BbEnd::Cancelled;
            }
            let (level, changes) = (usize::from(top.level), usize::from(top.changes));
            if let Some(top) = self.frames.last_mut() {
                top.next += 1;
            }
            let c2 = changes + usize::from(usize::from(child.level) != level);
            self.expand(
                child.to as usize,
                usize::from(child.level),
                c2,
                Some(usize::from(child.m)),
                child.t,
                child.d,
            );
        }
        BbEnd::Exhausted
    }
}

fn plan_of(g: &TimeGraph, path: Vec<(usize, usize)>) -> Plan4 {
    let (points, eval) = evaluate(g, &path);
    Plan4 { path, points, eval }
}

fn report(ctl: &mut RunCtl<'_>, best: Option<&Plan4>) {
    let found = best.map(|p| Found {
        timing: Some(p.points.clone()),
        path: p.cells(),
        eval: p.eval.as_evaluation(),
        iteration: 0,
    });
    ctl.report(&Progress {
        iteration: 1,
        total: 1,
        best: found.as_ref(),
        iteration_best: found.as_ref(),
        fates: Fates::default(),
        distinct: usize::from(found.is_some()),
        soil: None,
        visits: None,
    });
}

/// Whether an evaluation is feasible and arrives at `t` (within the
/// rounding slack).
fn at_bound(ev: &Eval4, t: f64) -> bool {
    ev.feasible() && ev.arrival_h <= t + REL_EPS * t.abs().max(1.0)
}

/// Which rules the relaxation's walk breaks when flown exactly.
fn broken_rules(walk: &Plan4, relaxed_arrival: f64) -> String {
    let mut cells = walk.cells();
    cells.sort_unstable();
    let repeats = cells.windows(2).any(|w| w[0] == w[1]);
    let mut why = Vec::new();
    let late = walk.eval.arrival_h > relaxed_arrival + REL_EPS * relaxed_arrival.abs().max(1.0);
    if walk.eval.window_breaks > 0 || late || (!walk.eval.connected && !repeats) {
        why.push("waits");
    }
    if repeats {
        why.push("repeats a cell");
    }
    if !walk.eval.constraints.max_range {
        why.push("exceeds L_max");
    }
    format!("state walk {}", why.join(", "))
}

/// The exact optimum on `g`.
pub fn solve(g: &TimeGraph, params: &OptimalParams, ctl: &mut RunCtl<'_>) -> Result4 {
    let depart = g.spec.depart_h;
    let mut out = Result4 {
        best: None,
        status: Status::NoFeasiblePath,
        proven_optimal: false,
        variant: "state-search".into(),
        work: 0,
        lower_bound_h: f64::INFINITY,
    };
    let finish = |out: Result4, ctl: &mut RunCtl<'_>| {
        report(ctl, out.best.as_ref());
        out
    };
    let cancelled = |mut out: Result4, ctl: &mut RunCtl<'_>| {
        out.status = Status::Cancelled;
        out.best = None;
        report(ctl, None);
        out
    };
    if ctl.cancelled() {
        return cancelled(out, ctl);
    }
    let Some(time) = to_go(g, Weight::Time, ctl) else {
        return cancelled(out, ctl);
    };
    out.work += time.settled;
    if !time.at_start.is_finite() {
        return finish(out, ctl);
    }
    out.lower_bound_h = time.at_start;
    let Some(relaxed) = forward(g, &time, ctl, &mut out.work) else {
        return cancelled(out, ctl);
    };
    let Some(relaxed) = relaxed else {
        // Not even the relaxation reaches the destination.
        out.lower_bound_h = f64::INFINITY;
        return finish(out, ctl);
    };
    let root_bound = (relaxed.bound_h - depart).max(time.at_start);
    out.lower_bound_h = root_bound;
    let walk = plan_of(g, relaxed.walk);
    if at_bound(&walk.eval, relaxed.arrival_h) {
        out.best = Some(walk);
        out.status = Status::Done;
        out.proven_optimal = true;
        return finish(out, ctl);
    }
    out.variant = format!("branch-and-bound ({})", broken_rules(&walk, relaxed.arrival_h));
    let Some(dist) = to_go(g, Weight::Length, ctl) else {
        return cancelled(out, ctl);
    };
    out.work += dist.settled;
    let l_max_slack = g.l_max_km * (1.0 + REL_EPS);
    if dist.at_start > l_max_slack {
        out.lower_bound_h = f64::INFINITY;
        return finish(out, ctl);
    }
    let mut bb = BranchAndBound {
        g,
        time: &time,
        dist: &dist,
        l_max_slack,
        max_expansions: params.max_expansions,
        expansions: 0,
        frames: Vec::with_capacity(256),
        children: Vec::with_capacity(256 * g.n_moves * 3),
        visited: vec![false; g.n_cells()],
        best_time: f64::INFINITY,
        best: None,
    };
    if walk.eval.feasible() {
        bb.best_time = walk.eval.arrival_h;
        bb.best = Some(walk.path.clone());
        report(ctl, Some(&walk));
    }
    let end = bb.run(ctl);
    out.work += bb.expansions;
    let best = bb.best.take().map(|p| plan_of(g, p));
    match end {
        BbEnd::Exhausted => {
            out.proven_optimal = best.is_some();
            out.status = if best.is_some() {
                Status::Done
            } else {
                Status::NoFeasiblePath
            };
            out.lower_bound_h = best.as_ref().map_or(f64::INFINITY, |b| b.eval.metrics.flight_time_h);
        }
        BbEnd::Limit => {
            let lb = (bb.frontier_bound() - depart).max(root_bound);
            out.lower_bound_h = lb;
            out.status = Status::EffortLimit { lower_bound_h: lb };
        }
        BbEnd::Cancelled => return cancelled(out, ctl),
    }
    out.best = best;
    finish(out, ctl)
}
