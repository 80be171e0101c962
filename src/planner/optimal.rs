//! The exact minimum-time simple path (DESIGN section 2).
//!
//! The problem is the move graph of a [`PlanningGrid`]: from the start to the
//! destination by edges of the graph, each consecutive pair of moves within
//! the turn limit (C2), total length at most L_max (C3), no cell twice;
//! minimise the total flight time.
//!
//! 1. **State search.** A Dijkstra search over states (cell, incoming move),
//!    run backwards from the destination ([`super::bounds`]), gives for
//!    every state the least time to go (C2 exact, simplicity and range ignored). Walking forward
//!    from the start along the least time to go gives the state search's
//!    walk; its time is a lower bound on the optimum. If the walk repeats no
//!    cell and is within L_max, it is the optimum and the run ends there.
//! 2. **Branch and bound** over simple paths otherwise: a depth-first search
//!    from the start that tries the moves of each node in order of the
//!    bound `g + time_to_go`, prunes a branch when that bound reaches the
//!    incumbent, when it would revisit a cell, or when its length plus the
//!    least distance to go (a second backward state search, on length)
//!    exceeds L_max. When the search ends, the incumbent is the proven
//!    optimum (or no path exists).
//!
//!    Most searches end within a few thousand expansions. One that does not
//!    restarts (keeping its incumbent) with stronger bounds, in stages:
//!    - when the least-time walk is longer than L_max, after 50 000
//!      expansions, a Lagrangian bound on time and length together: with a
//!      multiplier lambda (h/km) and the least `time + lambda * length` to go
//!      H, a completion within the remaining range R takes at least
//!      `H - lambda * R`; lambda is chosen by the Handler-Zang iteration to
//!      (nearly) maximise the bound at the start;
//!    - after 1 000 000 expansions, the nodes of depth 1 and 2 get their own
//!      time to go, searched backwards without the cells of their path: a
//!      turn limit can make the destination reachable only through a cell
//!      the path has used (typically next to the start), which the plain
//!      bound cannot see and depth-first search alone cannot exhaust.
//!
//!    At `max_expansions` expansions in all it stops with
//!    [`Status::EffortLimit`]: the lower bound is the least bound over the
//!    children still waiting on the search stack (capped by the incumbent),
//!    or the best bound known before the search if higher.
//!
//! Float sums: the time and length of a path are summed in path order from
//! the edge table, exactly as [`PlanningGrid::evaluate`] sums them, so the
//! range test at the destination is the evaluation's own. The bounds are sums
//! in another order; a branch is pruned only when its bound is within a
//! relative 1e-12 of the incumbent or above, so "optimal" means optimal to
//! that relative rounding slack.
//!
//! Reports: the run is one iteration (`Outcome::iterations` = 1, every
//! [`Found::iteration`] = 0 as for a non-iterative planner). Progress is
//! reported at the end and, during the branch and bound, whenever the
//! incumbent improves (as iteration 1 of 1, with the incumbent as the best
//! path). `Outcome::work` counts the states settled by all the backward
//! state searches plus the nodes expanded by the branch and bound;
//! `max_expansions` limits only the latter. `Outcome::variant` says how the
//! result was reached: `state-search`, or `branch-and-bound (...)` with
//! `, range bound` and `, refined bounds` when those stages ran.
//! `proven_optimal` is true exactly when `best` is the proven optimum; a
//! proven absence of any path is [`Status::NoFeasiblePath`].

use super::bounds::{ToGo, to_go, to_go_avoiding};
use super::{Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use crate::grid::{Edge, PlanningGrid};
use crate::mission::OptimalParams;

/// Relative slack on bounds (rounding of sums taken in different orders).
const REL_EPS: f64 = 1e-12;
/// The branch and bound checks the cancel flag every this many expansions.
const CANCEL_EVERY: u64 = 4096;
/// What the variant says when the range bound was used.
const RANGE_BOUND: &str = ", range bound";
/// What the variant says when the refined bounds were used.
const REFINED: &str = ", refined bounds";

pub struct Optimal {
    pub params: OptimalParams,
}

impl Optimal {
    pub fn new(params: OptimalParams) -> Optimal {
        Optimal { params }
    }
}

/// The state search's walk: from the start along the least time to go.
#[derive(Debug, Clone, PartialEq)]
pub struct StateWalk {
    /// Cells from start to destination (a cell may repeat).
    pub path: Vec<usize>,
    pub time_h: f64,
    pub dist_km: f64,
    /// Whether no cell repeats.
    pub simple: bool,
}

/// The walk of least time over states from the start to the destination,
/// or `None` when the destination cannot be reached at all.
pub fn state_walk(grid: &PlanningGrid, time: &ToGo) -> Option<StateWalk> {
    follow(grid, time, |e| e.time_h)
}

/// The walk from the start along the least cost to go by weight `w`.
fn follow(grid: &PlanningGrid, to_go: &ToGo, w: impl Fn(&Edge) -> f64) -> Option<StateWalk> {
    if !to_go.at_start.is_finite() {
        return None;
    }
    let n = grid.n_moves();
    let mut seen = vec![false; grid.n_cells()];
    let mut path = vec![grid.start];
    seen[grid.start] = true;
    let (mut cell, mut m_in) = (grid.start, None);
    let (mut t, mut d, mut simple) = (0.0, 0.0, true);
    // Edge weights are positive, so the cost to go falls at every step and
    // no state repeats; the cap only guards degenerate zero-length edges.
    let cap = grid.n_cells() * n + 1;
    while cell != grid.dest {
        let mut best: Option<(f64, usize, &Edge)> = None;
        for m in 0..n {
            if !grid.turn_ok(m_in, m) {
                continue;
            }
            let Some(e) = grid.edge(cell, m) else { continue };
            let v = w(e) + to_go.per_state[e.to as usize * n + m];
            if v.is_finite() && best.is_none_or(|(bv, _, _)| v < bv) {
                best = Some((v, m, e));
            }
        }
        let (_, m, e) = best?;
        t += e.time_h;
        d += e.dist_km;
        cell = e.to as usize;
        m_in = Some(m);
        if seen[cell] {
            simple = false;
        }
        seen[cell] = true;
        path.push(cell);
        if path.len() > cap {
            simple = false;
            break;
        }
    }
    Some(StateWalk {
        path,
        time_h: t,
        dist_km: d,
        simple,
    })
}

/// A Lagrangian bound for C3: with `lambda` >= 0 (hours per km) and
/// `per_state` the least `time + lambda * length` to go, every completion
/// within the remaining range R takes at least `per_state - lambda * R`.
struct RangeBound {
    lambda: f64,
    per_state: Vec<f64>,
    /// The bound at the start: least time + lambda length minus lambda L_max.
    at_start: f64,
}

/// The multiplier that (nearly) maximises the Lagrangian bound at the start,
/// by the Handler-Zang iteration: `long` is the least-time walk (longer than
/// L_max), `short` the least-length walk (within it). `None` when cancelled.
fn range_bound(
    grid: &PlanningGrid,
    long: &StateWalk,
    short: &StateWalk,
    ctl: &RunCtl<'_>,
    work: &mut u64,
) -> Option<Option<RangeBound>> {
    let l_max = grid.params.l_max_km;
    let (mut a, mut b) = ((long.time_h, long.dist_km), (short.time_h, short.dist_km));
    let mut best: Option<RangeBound> = None;
    for _ in 0..8 {
        if !(a.1 > b.1 && b.0 > a.0) {
            break;
        }
        let lambda = (b.0 - a.0) / (a.1 - b.1);
        let w = |e: &Edge| e.time_h + lambda * e.dist_km;
        let to_go = to_go(grid, w, ctl)?;
        *work += to_go.settled;
        let at_start = to_go.at_start - lambda * l_max;
        let Some(walk) = follow(grid, &to_go, w) else { break };
        let line = a.0 + lambda * a.1;
        if best.as_ref().is_none_or(|r| at_start > r.at_start) {
            best = Some(RangeBound {
                lambda,
                per_state: to_go.per_state,
                at_start,
            });
        }
        // No walk below the line through a and b: lambda is the best.
        if to_go.at_start >= line * (1.0 - 1e-12) {
            break;
        }
        if walk.dist_km > l_max {
            a = (walk.time_h, walk.dist_km);
        } else {
            b = (walk.time_h, walk.dist_km);
        }
    }
    Some(best)
}

/// A node of the branch and bound on its stack.
struct Frame {
    cell: u32,
    /// Index of the first child of this node in the child buffer.
    first: u32,
    /// Index of the next child to try.
    next: u32,
    /// One past the last child.
    end: u32,
}

/// A child waiting on the stack.
#[derive(Clone, Copy)]
struct Child {
    /// The child's lower bound on the time of a whole path through it.
    f: f64,
    g: f64,
    d: f64,
    to: u32,
    m: u8,
}

/// How one pass of the branch and bound ended.
enum BbEnd {
    Exhausted,
    Limit { lower_bound_h: f64 },
    Cancelled,
}

/// When the branch and bound strengthens its bounds, in expansions from the
/// start of the search (each step restarts the search, keeping the incumbent).
#[derive(Debug, Clone, Copy)]
struct Stages {
    /// When C3 binds: expansions with the plain bounds before the range bound.
    range_after: u64,
    /// Expansions before the bounds of the nodes near the root are refined.
    refine_after: u64,
}

/// The stages of a normal run.
const STAGES: Stages = Stages {
    range_after: 50_000,
    refine_after: 1_000_000,
};

/// Nodes at most this deep (the root is 0) get refined bounds.
const REFINE_DEPTH: usize = 2;

struct BranchAndBound<'g> {
    grid: &'g PlanningGrid,
    time: &'g ToGo,
    dist: &'g ToGo,
    range: Option<RangeBound>,
    /// Whether nodes near the root get bounds that avoid the cells of their
    /// path (a backward state search each).
    refine: bool,
    /// Refined time to go, with the index of the frame that owns it.
    refined: Vec<(usize, Vec<f64>)>,
    /// States settled by the refinements.
    refine_settled: u64,
    /// A valid lower bound on the optimum known before the search.
    root_bound: f64,
    l_max_slack: f64,
    max_expansions: u64,
    expansions: u64,
    frames: Vec<Frame>,
    children: Vec<Child>,
    visited: Vec<bool>,
    best_time: f64,
    best: Option<Found>,
}

impl<'g> BranchAndBound<'g> {
    fn cutoff(&self) -> f64 {
        if self.best_time.is_finite() {
            self.best_time * (1.0 - REL_EPS)
        } else {
            f64::INFINITY
        }
    }

    /// Pushes the node (cell, m_in, g, d) and its children sorted by bound.
    /// An arrival at the destination is taken as an incumbent on the spot.
    fn expand(&mut self, cell: usize, m_in: Option<usize>, g: f64, d: f64, ctl: &mut RunCtl<'_>) {
        self.expansions += 1;
        let grid = self.grid;
        let n = grid.n_moves();
        let first = self.children.len();
        let l_max = grid.params.l_max_km;
        let depth = self.frames.len();
        self.frames.push(Frame {
            cell: cell as u32,
            first: first as u32,
            next: first as u32,
            end: first as u32,
        });
        self.visited[cell] = true;
        if self.refine
            && (1..=REFINE_DEPTH).contains(&depth)
            && let Some(t) = to_go_avoiding(grid, |e| e.time_h, Some(&self.visited), ctl)
        {
            self.refine_settled += t.settled;
            self.refined.push((depth, t.per_state));
        }
        let time_to_go: &[f64] = self.refined.last().map_or(&self.time.per_state, |r| &r.1);
        let cutoff = self.cutoff();
        let mut arrival = None;
        for m in 0..n {
            if !grid.turn_ok(m_in, m) {
                continue;
            }
            let Some(e) = grid.edge(cell, m) else { continue };
            let to = e.to as usize;
            if self.visited[to] {
                continue;
            }
            let (g2, d2) = (g + e.time_h, d + e.dist_km);
            if to == grid.dest {
                // One move at most leads to the destination.
                if d2 <= l_max && g2 < cutoff {
                    arrival = Some(g2);
                }
                continue;
            }
            let s = to * n + m;
            let mut f = g2 + time_to_go[s];
            if let Some(rb) = &self.range {
                f = f.max(g2 + rb.per_state[s] - rb.lambda * (l_max - d2));
            }
            if f >= cutoff || d2 + self.dist.per_state[s] > self.l_max_slack {
                continue;
            }
            self.children.push(Child {
                f,
                g: g2,
                d: d2,
                to: to as u32,
                m: m as u8,
            });
        }
        let kids = &mut self.children[first..];
        kids.sort_unstable_by(|a, b| a.f.total_cmp(&b.f).then(a.m.cmp(&b.m)));
        if let Some(top) = self.frames.last_mut() {
            top.end = self.children.len() as u32;
        }
        if let Some(t) = arrival {
            self.improve(t, ctl);
        }
    }

    /// A new incumbent: the cells on the stack, then the destination.
    fn improve(&mut self, time_h: f64, ctl: &mut RunCtl<'_>) {
        let mut path: Vec<usize> = self.frames.iter().map(|f| f.cell as usize).collect();
        path.push(self.grid.dest);
        let eval = self.grid.evaluate(&path);
        self.best_time = time_h;
        let found = Found {
            path,
            eval,
            iteration: 0,
        };
        report(ctl, Some(&found));
        self.best = Some(found);
    }

    /// The least bound over the children still waiting, capped by the
    /// incumbent and raised to the root bound.
    fn frontier_bound(&self) -> f64 {
        let mut lb = self.best_time;
        for fr in &self.frames {
            if fr.next < fr.end {
                lb = lb.min(self.children[fr.next as usize].f);
            }
        }
        lb.max(self.root_bound)
    }

    fn pop(&mut self) {
        if let Some(fr) = self.frames.pop() {
            self.visited[fr.cell as usize] = false;
            self.children.truncate(fr.first as usize);
            if self.refined.last().is_some_and(|r| r.0 == self.frames.len()) {
                self.refined.pop();
            }
        }
    }

    /// One pass from the root, until `max_expansions` in all.
    fn run(&mut self, ctl: &mut RunCtl<'_>) -> BbEnd {
        let grid = self.grid;
        while !self.frames.is_empty() {
            self.pop();
        }
        if self.expansions >= self.max_expansions {
            return BbEnd::Limit {
                lower_bound_h: self.root_bound,
            };
        }
        self.expand(grid.start, None, 0.0, 0.0, ctl);
        while let Some(top) = self.frames.last() {
            let cutoff = self.cutoff();
            let child = (top.next < top.end)
                .then(|| self.children[top.next as usize])
                .filter(|c| c.f < cutoff);
            let Some(child) = child else {
                // Done with this node: the rest of its children are bounded
                // out (they are sorted by bound).
                self.pop();
                continue;
            };
            if self.expansions >= self.max_expansions {
                return BbEnd::Limit {
                    lower_bound_h: self.frontier_bound(),
                };
            }
            if self.expansions.is_multiple_of(CANCEL_EVERY) && ctl.cancelled() {
                return BbEnd::Cancelled;
            }
            if let Some(top) = self.frames.last_mut() {
                top.next += 1;
            }
            self.expand(child.to as usize, Some(usize::from(child.m)), child.g, child.d, ctl);
        }
        BbEnd::Exhausted
    }
}

fn report(ctl: &mut RunCtl<'_>, best: Option<&Found>) {
    ctl.report(&Progress {
        iteration: 1,
        total: 1,
        best,
        iteration_best: best,
        fates: Fates::default(),
        distinct: usize::from(best.is_some()),
        soil: None,
        visits: None,
    });
}

impl Planner for Optimal {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn plan(&mut self, grid: &PlanningGrid, _seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        self.solve(grid, ctl, STAGES)
    }
}

impl Optimal {
    fn solve(&self, grid: &PlanningGrid, ctl: &mut RunCtl<'_>, stages: Stages) -> Outcome {
        let mut out = Outcome {
            algorithm: "optimal",
            variant: "state-search".into(),
            best: None,
            status: Status::NoFeasiblePath,
            iterations: 1,
            last_fates: Fates::default(),
            work: 0,
            proven_optimal: false,
        };
        let finish = |out: Outcome, ctl: &mut RunCtl<'_>| {
            report(ctl, out.best.as_ref());
            out
        };
        if ctl.cancelled() {
            out.status = Status::Cancelled;
            return finish(out, ctl);
        }
        let Some(time) = to_go(grid, |e| e.time_h, ctl) else {
            out.status = Status::Cancelled;
            return finish(out, ctl);
        };
        out.work += time.settled;
        let Some(walk) = state_walk(grid, &time) else {
            // Not even a walk reaches the destination.
            return finish(out, ctl);
        };
        let l_max = grid.params.l_max_km;
        if walk.simple && walk.dist_km <= l_max {
            let eval = grid.evaluate(&walk.path);
            out.best = Some(Found {
                path: walk.path,
                eval,
                iteration: 0,
            });
            out.status = Status::Done;
            out.proven_optimal = true;
            return finish(out, ctl);
        }
        out.variant = if walk.simple {
            "branch-and-bound (state walk exceeds L_max)".into()
        } else {
            "branch-and-bound (state walk repeats a cell)".into()
        };
        let Some(dist) = to_go(grid, |e| e.dist_km, ctl) else {
            out.status = Status::Cancelled;
            return finish(out, ctl);
        };
        out.work += dist.settled;
        let l_max_slack = l_max * (1.0 + REL_EPS);
        if dist.at_start > l_max_slack {
            // Even the shortest walk is longer than L_max.
            return finish(out, ctl);
        }
        let total = self.params.max_expansions;
        let mut bb = BranchAndBound {
            grid,
            time: &time,
            dist: &dist,
            range: None,
            refine: false,
            refined: Vec::new(),
            refine_settled: 0,
            root_bound: time.at_start,
            l_max_slack,
            max_expansions: total,
            expansions: 0,
            frames: Vec::with_capacity(256),
            children: Vec::with_capacity(256 * grid.n_moves()),
            visited: vec![false; grid.n_cells()],
            best_time: f64::INFINITY,
            best: None,
        };
        // Most searches end quickly with the plain bounds. One that does not
        // restarts, keeping its incumbent, with stronger bounds: when C3
        // binds, a Lagrangian bound on time and length together; then
        // bounds that avoid the path's own cells for the nodes near the root.
        let c3_binds = walk.dist_km > l_max;
        let mut stage = if c3_binds { 0 } else { 1 };
        let end = loop {
            bb.max_expansions = match stage {
                0 => stages.range_after,
                1 => stages.refine_after,
                _ => total,
            }
            .min(total);
            match bb.run(ctl) {
                BbEnd::Limit { lower_bound_h } if bb.expansions < total => {
                    bb.root_bound = bb.root_bound.max(lower_bound_h);
                    stage += 1;
                    if stage == 1
                        && let Some(short) = follow(grid, &dist, |e| e.dist_km)
                    {
                        let Some(range) = range_bound(grid, &walk, &short, ctl, &mut out.work) else {
                            break BbEnd::Cancelled;
                        };
                        if let Some(r) = &range {
                            bb.root_bound = bb.root_bound.max(r.at_start);
                            out.variant.push_str(RANGE_BOUND);
                        }
                        bb.range = range;
                    }
                    if stage == 2 {
                        bb.refine = true;
                        out.variant.push_str(REFINED);
                    }
                }
                other => break other,
            }
        };
        out.work += bb.expansions + bb.refine_settled;
        out.best = bb.best.take();
        match end {
            BbEnd::Exhausted => {
                out.proven_optimal = out.best.is_some();
                out.status = if out.best.is_some() {
                    Status::Done
                } else {
                    Status::NoFeasiblePath
                };
            }
            BbEnd::Limit { lower_bound_h } => out.status = Status::EffortLimit { lower_bound_h },
            BbEnd::Cancelled => out.status = Status::Cancelled,
        }
        finish(out, ctl)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;

    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::super::bounds::lower_bounds;
    use super::*;
    use crate::grid::testgrid;

    /// Every simple path from start to destination that keeps C1-C3 by the
    /// edge table, each checked by `evaluate`: the least time and its path.
    struct Brute {
        best: Option<(f64, Vec<usize>)>,
        arrivals: u64,
    }

    fn brute(grid: &PlanningGrid) -> Brute {
        fn go(
            grid: &PlanningGrid,
            cell: usize,
            m_in: Option<usize>,
            d: f64,
            path: &mut Vec<usize>,
            seen: &mut [bool],
            out: &mut Brute,
        ) {
            for m in 0..grid.n_moves() {
                if !grid.turn_ok(m_in, m) {
                    continue;
                }
                let Some(e) = grid.edge(cell, m) else { continue };
                let to = e.to as usize;
                let d2 = d + e.dist_km;
                if seen[to] || d2 > grid.params.l_max_km {
                    continue;
                }
                path.push(to);
                if to == grid.dest {
                    let ev = grid.evaluate(path);
                    assert!(ev.feasible(), "brute force path {path:?} fails evaluate: {ev:?}");
                    out.arrivals += 1;
                    let t = ev.metrics.flight_time_h;
                    if out.best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                        out.best = Some((t, path.clone()));
                    }
                } else {
                    seen[to] = true;
                    go(grid, to, Some(m), d2, path, seen, out);
                    seen[to] = false;
                }
                path.pop();
            }
        }
        let mut out = Brute {
            best: None,
            arrivals: 0,
        };
        let mut seen = vec![false; grid.n_cells()];
        seen[grid.start] = true;
        let mut path = vec![grid.start];
        go(grid, grid.start, None, 0.0, &mut path, &mut seen, &mut out);
        out
    }

    fn plan(grid: &PlanningGrid) -> Outcome {
        super::super::run(&mut Optimal::new(OptimalParams::default()), grid, 0)
    }

    fn rel_close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
    }

    /// Checks the planner against brute force on one grid; returns the
    /// brute-force optimum.
    /// A run with `max_expansions` and `plain_budget` expansions before the
    /// range bound.
    fn plan_with(grid: &PlanningGrid, max_expansions: u64, stages: Stages) -> Outcome {
        Optimal::new(OptimalParams { max_expansions }).solve(grid, &mut RunCtl::default(), stages)
    }

    /// Every strengthening from the start.
    const EAGER: Stages = Stages {
        range_after: 0,
        refine_after: 0,
    };
    /// Each strengthening after a few expansions.
    const STAGGERED: Stages = Stages {
        range_after: 2,
        refine_after: 4,
    };
    /// The range bound from the start, never refined bounds.
    const RANGE_ONLY: Stages = Stages {
        range_after: 0,
        refine_after: u64::MAX,
    };

    /// Checks the planner against brute force on one grid, as it runs, with
    /// the range bound from the start, and with every bound from the start; returns the brute-force optimum
    /// and whether the range bound and the refined bounds were used.
    fn check_exact(grid: &PlanningGrid, what: &str) -> (Option<(f64, Vec<usize>)>, bool, bool) {
        let b = brute(grid);
        let (mut range_bound, mut refined) = (false, false);
        let max = OptimalParams::default().max_expansions;
        for out in [
            plan(grid),
            plan_with(grid, max, RANGE_ONLY),
            plan_with(grid, max, EAGER),
        ] {
            range_bound |= out.variant.contains(RANGE_BOUND);
            refined |= out.variant.contains(REFINED);
            check_outcome(grid, &out, &b, what);
        }
        (b.best, range_bound, refined)
    }

    fn check_outcome(grid: &PlanningGrid, out: &Outcome, b: &Brute, what: &str) {
        match (&out.best, &b.best) {
            (Some(f), Some((bt, bp))) => {
                assert_eq!(out.status, Status::Done, "{what}");
                assert!(out.proven_optimal, "{what}");
                assert!(f.eval.feasible(), "{what}: {:?} {:?}", f.path, f.eval);
                assert_eq!(f.eval, grid.evaluate(&f.path), "{what}");
                let t = f.eval.metrics.flight_time_h;
                assert!(
                    rel_close(t, *bt),
                    "{what}: planner {t} ({:?}), brute force {bt} ({bp:?})",
                    f.path
                );
            }
            (None, None) => {
                assert_eq!(out.status, Status::NoFeasiblePath, "{what}");
                assert!(!out.proven_optimal, "{what}");
            }
            (p, q) => panic!("{what}: planner {p:?} ({:?}), brute force {q:?}", out.status),
        }
        assert_eq!(out.iterations, 1);
    }

    #[derive(Default, Debug)]
    struct Counts {
        grids: usize,
        with_path: usize,
        no_path: usize,
        revisit: usize,
        revisit_slower: usize,
        c3_binding: usize,
        /// C3 cases where the Lagrangian range bound was computed.
        range_bound: usize,
        /// Grids where refined bounds were used.
        refined: usize,
        c3_no_path: usize,
    }

    type Config = (f64, u8, &'static [(usize, usize)]);

    /// The turn limits, move sets and shapes of the tiny grids: brute force
    /// grows fast with the turn limit, so the 90 degree grids are smaller.
    const CONFIGS: [Config; 4] = [
        (45.0, 8, &[(3, 3), (4, 4), (5, 4), (4, 5), (5, 5), (6, 5), (6, 6)]),
        (45.0, 16, &[(3, 3), (4, 4), (5, 4), (4, 5), (5, 5), (6, 5), (6, 6)]),
        (90.0, 8, &[(3, 3), (3, 4), (4, 3), (4, 4), (5, 4), (4, 5)]),
        (90.0, 16, &[(3, 3), (3, 4), (4, 3), (4, 4)]),
    ];

    /// Tiny grid number `seed`. One in three is a looping case: 45 degrees,
    /// the destination next to the start and the UAV already
    /// flying across the line to it, so that the destination lies inside its
    /// turning circle; that is where the turn limit forces loops, and the
    /// state search's walk may cross itself.
    fn tiny_grid(seed: u64, l_max_km: f64) -> Option<PlanningGrid> {
        const LOOPING: [(usize, usize); 6] = [(5, 4), (4, 5), (5, 5), (6, 5), (5, 6), (6, 6)];
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        let (mut phi, moves, shapes) = CONFIGS[seed as usize % CONFIGS.len()];
        let (mut rows, mut cols) = shapes[(seed as usize / CONFIGS.len()) % shapes.len()];
        let blocked = if seed % 3 == 2 {
            [0.0, 0.1][(seed as usize / 7) % 2]
        } else {
            [0.0, 0.15, 0.3][(seed as usize / 7) % 3]
        };
        let looping = seed % 3 == 2;
        if looping {
            phi = 45.0;
            (rows, cols) = LOOPING[(seed as usize / 3) % LOOPING.len()];
        }
        let mut g = testgrid::random(seed, rows, cols, blocked, testgrid::params(phi, l_max_km, moves))?;
        if looping {
            let (sr, sc) = g.rc(g.start);
            let near: Vec<usize> = (0..g.n_cells())
                .filter(|&i| {
                    let (r, c) = g.rc(i);
                    i != g.start && g.cells[i].blocked.is_none() && r.abs_diff(sr) <= 1 && c.abs_diff(sc) <= 1
                })
                .collect();
            if !near.is_empty() {
                let dest = near[rng.random_range(0..near.len())];
                g.set_endpoints(g.start, dest).ok()?;
            }
            // Across the line to the destination, give or take 45 degrees.
            let ((sr, sc), (dr, dc)) = (g.rc(g.start), g.rc(g.dest));
            let toward = (dr as f64 - sr as f64).atan2(dc as f64 - sc as f64);
            let side = if rng.random::<bool>() { 90f64 } else { -90.0 };
            let a = toward + (side + rng.random_range(-45f64..45.0)).to_radians();
            g.set_initial_dir(Some(crate::geo::Vec2::new(a.cos(), a.sin())));
        } else if rng.random::<f64>() < 0.4 {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            g.set_initial_dir(Some(crate::geo::Vec2::new(a.cos(), a.sin())));
        }
        Some(g)
    }

    #[test]
    fn exact_against_brute_force_on_tiny_grids() {
        let mut c = Counts::default();
        for seed in 0..4800u64 {
            let Some(mut g) = tiny_grid(seed, 1e9) else { continue };
            let (rows, cols, phi, moves) = (g.rows, g.cols, g.params.phi_max_deg, g.n_moves());
            let what = format!(
                "seed {seed} {rows}x{cols} phi {phi} moves {moves} dir {:?}",
                g.initial_dir
            );
            c.grids += 1;
            let tg = to_go(&g, |e| e.time_h, &RunCtl::default()).expect("not cancelled");
            let walk = state_walk(&g, &tg);
            let revisits = walk.as_ref().is_some_and(|w| !w.simple);
            c.revisit += usize::from(revisits);
            let (best, _, refined) = check_exact(&g, &what);
            c.refined += usize::from(refined);
            let Some((t_free, p_free)) = best else {
                c.no_path += 1;
                continue;
            };
            c.with_path += 1;
            if revisits && walk.as_ref().is_some_and(|w| t_free > w.time_h * (1.0 + 1e-12)) {
                // The optimum is strictly slower than the walk: the branch
                // and bound had to find another path.
                c.revisit_slower += 1;
            }
            // C3 just under the unconstrained optimum's length, and well under.
            let len = g.evaluate(&p_free).metrics.distance_km;
            for frac in [1.0 - 1e-9, 0.93] {
                g.params.l_max_km = len * frac;
                c.grids += 1;
                let (best, range_bound, refined) = check_exact(&g, &format!("{what} l_max {}", g.params.l_max_km));
                c.range_bound += usize::from(range_bound);
                c.refined += usize::from(refined);
                match best {
                    Some((t, _)) if t > t_free * (1.0 + 1e-12) => c.c3_binding += 1,
                    Some(_) => {}
                    None => c.c3_no_path += 1,
                }
            }
        }
        eprintln!("{c:?}");
        assert!(c.grids >= 5000, "{c:?}");
        assert!(c.revisit >= 20, "{c:?}");
        assert!(c.revisit_slower >= 10, "{c:?}");
        assert!(c.c3_binding >= 50, "{c:?}");
        assert!(c.range_bound >= 50, "{c:?}");
        assert!(c.refined >= 50, "{c:?}");
        assert!(c.no_path + c.c3_no_path >= 10, "{c:?}");
    }

    fn is_simple(path: &[usize]) -> bool {
        let mut cells = path.to_vec();
        cells.sort_unstable();
        cells.windows(2).all(|w| w[0] != w[1])
    }

    /// Whether brute force is cheap enough on this grid.
    fn small(g: &PlanningGrid) -> bool {
        let cells = g.n_cells();
        let phi = g.params.phi_max_deg;
        cells <= 12 || (cells <= 16 && phi <= 90.0) || (cells <= 30 && phi <= 45.0)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn returned_paths_keep_every_constraint(
            seed in 0u64..1_000_000,
            rows in 2usize..8,
            cols in 2usize..8,
            blocked in 0.0f64..0.4,
            phi in prop_oneof![Just(45.0), Just(90.0), Just(135.0)],
            moves in prop_oneof![Just(8u8), Just(16u8)],
            l_max in prop_oneof![Just(1e9), 30.0f64..400.0],
            dir in proptest::option::of(0.0f64..std::f64::consts::TAU),
        ) {
            let Some(mut g) = testgrid::random(seed, rows, cols, blocked, testgrid::params(phi, l_max, moves)) else {
                return Ok(());
            };
            if let Some(a) = dir {
                g.set_initial_dir(Some(crate::geo::Vec2::new(a.cos(), a.sin())));
            }
            let out = plan(&g);
            match out.status {
                Status::Done => {
                    let f = out.best.as_ref().expect("Done carries a path");
                    let ev = g.evaluate(&f.path);
                    prop_assert!(ev.feasible(), "{:?} {:?}", f.path, ev);
                    prop_assert!(ev.constraints.all());
                    prop_assert!(is_simple(&f.path), "{:?}", f.path);
                    prop_assert_eq!(f.path.first(), Some(&g.start));
                    prop_assert_eq!(f.path.last(), Some(&g.dest));
                    prop_assert_eq!(f.eval, ev);
                    prop_assert!(out.proven_optimal);
                }
                Status::NoFeasiblePath => {
                    prop_assert!(out.best.is_none());
                    prop_assert!(!out.proven_optimal);
                }
                other => prop_assert!(false, "unexpected status {:?}", other),
            }
            if small(&g) {
                let b = brute(&g);
                match (&out.best, &b.best) {
                    (Some(f), Some((bt, _))) => prop_assert!(rel_close(f.eval.metrics.flight_time_h, *bt)),
                    (None, None) => {}
                    (p, q) => prop_assert!(false, "planner {:?}, brute force {:?}", p, q),
                }
            }
        }
    }

    /// Tiny grids where the branch and bound runs and proves an optimum:
    /// those whose state walk repeats a cell, and those with L_max just under
    /// the length of the unconstrained optimum.
    fn branch_and_bound_cases() -> Vec<(PlanningGrid, f64)> {
        let solve = |g: PlanningGrid| {
            let out = plan(&g);
            let f = out.best.as_ref()?;
            let t = f.eval.metrics.flight_time_h;
            let len = f.eval.metrics.distance_km;
            let bb = out.variant.starts_with("branch-and-bound") && out.status == Status::Done;
            Some((g, t, len, bb))
        };
        let mut cases = Vec::new();
        for (mut g, t, len, bb) in (0..4800u64).filter_map(|seed| tiny_grid(seed, 1e9)).filter_map(solve) {
            if bb {
                cases.push((g.clone(), t));
            }
            g.params.l_max_km = len * (1.0 - 1e-9);
            if let Some((g, t, _, true)) = solve(g) {
                cases.push((g, t));
            }
        }
        cases
    }

    #[test]
    fn effort_limit_brackets_the_optimum() {
        let cases = branch_and_bound_cases();
        let (mut limited, mut with_best, mut above_walk, mut with_range, mut with_refined) = (0, 0, 0, 0, 0);
        let runs = [0, 1, 2, 5, 20, 100]
            .into_iter()
            .flat_map(|m| [(m, STAGES), (m, EAGER), (m, RANGE_ONLY), (m, STAGGERED)]);
        for (g, opt) in &cases {
            let walk_bound = lower_bounds(g).time_h.at_start;
            for (max_expansions, stages) in runs.clone() {
                let out = plan_with(g, max_expansions, stages);
                match out.status {
                    Status::EffortLimit { lower_bound_h } => {
                        limited += 1;
                        with_range += usize::from(out.variant.contains(RANGE_BOUND));
                        with_refined += usize::from(out.variant.contains(REFINED));
                        assert!(!out.proven_optimal);
                        assert!(lower_bound_h <= opt * (1.0 + 1e-12), "{lower_bound_h} > {opt}");
                        assert!(
                            lower_bound_h >= walk_bound * (1.0 - 1e-12),
                            "{lower_bound_h} < {walk_bound}"
                        );
                        if lower_bound_h > walk_bound * (1.0 + 1e-9) {
                            above_walk += 1;
                        }
                        if let Some(f) = &out.best {
                            with_best += 1;
                            assert!(f.eval.feasible());
                            assert!(f.eval.metrics.flight_time_h >= opt * (1.0 - 1e-12));
                            assert!(lower_bound_h <= f.eval.metrics.flight_time_h);
                        }
                        if max_expansions == 0 {
                            assert!(out.best.is_none());
                            assert_eq!(lower_bound_h, walk_bound);
                        }
                    }
                    Status::Done => {
                        // Finished within the limit: the same optimum.
                        assert!(max_expansions > 0);
                        let t = out.best.as_ref().expect("path").eval.metrics.flight_time_h;
                        assert!(rel_close(t, *opt));
                    }
                    other => panic!("unexpected status {other:?}"),
                }
            }
        }
        eprintln!(
            "{} branch-and-bound grids, {limited} limited runs, {with_best} with a path, {above_walk} with a bound above \
             the walk, {with_range} with the range bound, {with_refined} with refined bounds",
            cases.len()
        );
        assert!(cases.len() >= 200);
        assert!(limited >= 500 && with_best >= 50 && above_walk >= 100 && with_range >= 100 && with_refined >= 100);
    }

    #[test]
    fn a_raised_cancel_flag_stops_at_once() {
        let cases = branch_and_bound_cases();
        let flag = AtomicBool::new(true);
        for (g, _) in cases.iter().take(20) {
            let mut reports = 0;
            let mut ctl = RunCtl {
                cancel: Some(&flag),
                on_progress: Some(Box::new(|_: &Progress<'_>| reports += 1)),
            };
            let out = Optimal::new(OptimalParams::default()).plan(g, 0, &mut ctl);
            drop(ctl);
            assert_eq!(out.status, Status::Cancelled);
            assert_eq!(out.work, 0);
            assert!(out.best.is_none() && !out.proven_optimal);
            assert_eq!(reports, 1);
        }
    }

    #[test]
    fn progress_reports_the_incumbents_and_the_result() {
        let cases = branch_and_bound_cases();
        for (g, _) in &cases {
            let mut seen: Vec<f64> = Vec::new();
            let mut ctl = RunCtl {
                cancel: None,
                on_progress: Some(Box::new(|p: &Progress<'_>| {
                    assert_eq!((p.iteration, p.total), (1, 1));
                    seen.push(p.best.map_or(f64::INFINITY, |f| f.eval.metrics.flight_time_h));
                })),
            };
            let out = Optimal::new(OptimalParams::default()).plan(g, 0, &mut ctl);
            drop(ctl);
            let t = out.best.as_ref().expect("path").eval.metrics.flight_time_h;
            // At least one incumbent and the final report, both the optimum
            // at the end; the incumbents only improve.
            assert!(seen.len() >= 2, "{seen:?}");
            assert_eq!(seen.last(), Some(&t));
            assert!(seen.windows(2).all(|w| w[1] <= w[0]), "{seen:?}");
        }
    }

    #[test]
    fn paper_mission_is_solved_by_the_state_search() {
        let m = crate::mission::Mission::default();
        let src = crate::world::open_weather(&m).expect("synthetic weather");
        let g = PlanningGrid::from_source(&m, &*src, src.product_at(m.route.takeoff)).expect("grid");
        let out = plan(&g);
        assert_eq!(out.status, Status::Done);
        assert!(out.proven_optimal);
        let f = out.best.expect("a path");
        assert!(f.eval.feasible(), "{:?}", f.eval);
        let lb = lower_bounds(&g);
        assert!(rel_close(f.eval.metrics.flight_time_h, lb.time_h.at_start));
    }
}
