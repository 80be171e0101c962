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
        let mut best: Option<(f64, usize, Edge)> = None;
        for m in 0..n {
            if !grid.turn_ok(m_in, m) {
                continue;
            }
            let Some(e) = grid.edge(cell, m) else { continue };
            let v = w(&e) + to_go.per_state[e.to as usize * n + m];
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
    /// A search with the plain bounds, limited to `max_expansions`.
    fn new(grid: &'g PlanningGrid, time: &'g ToGo, dist: &'g ToGo, l_max_slack: f64, max_expansions: u64) -> Self {
        BranchAndBound {
            grid,
            time,
            dist,
            range: None,
            refine: false,
            refined: Vec::new(),
            refine_settled: 0,
            root_bound: time.at_start,
            l_max_slack,
            max_expansions,
            expansions: 0,
            frames: Vec::with_capacity(256),
            children: Vec::with_capacity(256 * grid.n_moves()),
            visited: vec![false; grid.n_cells()],
            best_time: f64::INFINITY,
            best: None,
        }
    }

    /// Most searches end quickly with the plain bounds. One that does not
    /// restarts, keeping its incumbent, with stronger bounds: when C3
    /// binds, a Lagrangian bound on time and length together; then
    /// bounds that avoid the path's own cells for the nodes near the root.
    /// The stronger bounds' work goes to `out.work`, their names to
    /// `out.variant`.
    fn staged(&mut self, ctl: &mut RunCtl<'_>, stages: Stages, walk: &StateWalk, out: &mut Outcome) -> BbEnd {
        let grid = self.grid;
        let total = self.max_expansions;
        let c3_binds = walk.dist_km > grid.params.l_max_km;
        let mut stage = if c3_binds { 0 } else { 1 };
        loop {
            self.max_expansions = match stage {
                0 => stages.range_after,
                1 => stages.refine_after,
                _ => total,
            }
            .min(total);
            match self.run(ctl) {
                BbEnd::Limit { lower_bound_h } if self.expansions < total => {
                    self.root_bound = self.root_bound.max(lower_bound_h);
                    stage += 1;
                    if stage == 1
                        && let Some(short) = follow(grid, self.dist, |e| e.dist_km)
                    {
                        let Some(range) = range_bound(grid, walk, &short, ctl, &mut out.work) else {
                            break BbEnd::Cancelled;
                        };
                        if let Some(r) = &range {
                            self.root_bound = self.root_bound.max(r.at_start);
                            out.variant.push_str(RANGE_BOUND);
                        }
                        self.range = range;
                    }
                    if stage == 2 {
                        self.refine = true;
                        out.variant.push_str(REFINED);
                    }
                }
                other => break other,
            }
        }
    }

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
            timing: None,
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
                timing: None,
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
        let mut bb = BranchAndBound::new(grid, &time, &dist, l_max_slack, self.params.max_expansions);
        let end = bb.staged(ctl, stages, &walk, &mut out);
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
mod tests;
