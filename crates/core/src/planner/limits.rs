//! Bounded work: the largest value of every planner count, and each
//! planner's working memory estimated before it starts.
//!
//! The counts are checked when a mission is read (`crate::mission`), each
//! against its maximum here, with a message naming the field. The memory
//! estimate is what a run allocates on top of the planning grid (the grid is
//! built already; its own size is bounded by the 2000 x 2000 cell cap): the
//! arrays sized by the grid's states (`cells x moves`), the buffers sized by
//! the planner's counts, and an allowance for the backward search's queue.
//! [`check`] refuses a run whose estimate exceeds the budget, `[limits]
//! memory_mb` (default 2048), before anything is allocated.
//!
//! On the time-dependent graph (evolving weather or flight levels,
//! [`check_plan4`]) the estimate adds the grids of every (level, product)
//! and the graph built from them, the exact 4D search (its forward states
//! carry the change count), and IIWD's soil per level option; it counts
//! every product from take-off, since the optimum's horizon may grow to the
//! last, and is refused in the same line before any other grid is built.
//!
//! The estimate is an upper bound for the normal course of a run: the exact
//! optimum is counted with every stage of its branch and bound (most runs
//! use one array of the five); Q-learning's table with the turn limit's
//! actions only, as it is stored.

use crate::grid::PlanningGrid;
use crate::mission::{IiwdParams, Mission, Prune};

use super::Algorithm;

pub use crate::mission::limits::{COUNT_MAXIMA, DEFAULT_MEMORY_MB, MAX_MEMORY_MB, count_max};

/// Bytes of one f64 per state.
const F64: u64 = 8;
/// Bytes of a path cell (usize).
const CELL: u64 = std::mem::size_of::<usize>() as u64;
/// Bytes of a queued state of the backward search (key and state).
const QUEUED: u64 = 16;

/// The shape that sizes a run: cells, moves, and the Step_max of 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape {
    pub cells: u64,
    pub moves: u64,
    pub rows: u64,
    pub cols: u64,
    /// The most moves of a simple path within L_max (L_max / p_min + 1,
    /// at most the number of cells): the depth of the exact search.
    pub depth_max: u64,
    /// Pairs (incoming move, move) within the turn limit: the actions per
    /// cell of Q-learning's table.
    pub turn_pairs: u64,
}

impl Shape {
    pub fn of(grid: &PlanningGrid) -> Shape {
        let cells = grid.n_cells() as u64;
        let p = &grid.params;
        let by_range = if p.p_min_km > 0.0 {
            (p.l_max_km / p.p_min_km).floor().min(cells as f64) as u64 + 1
        } else {
            cells
        };
        Shape {
            cells,
            moves: grid.n_moves() as u64,
            rows: grid.rows as u64,
            cols: grid.cols as u64,
            depth_max: by_range.min(cells),
            turn_pairs: (0..grid.n_moves())
                .map(|a| (0..grid.n_moves()).filter(|&b| grid.turn_ok(Some(a), b)).count() as u64)
                .sum(),
        }
    }

    fn states(&self) -> u64 {
        self.cells * self.moves
    }

    /// A Step_max parameter as a run uses it (0: 4 (rows + cols)).
    fn step_max(&self, param: usize) -> u64 {
        if param == 0 {
            4 * (self.rows + self.cols)
        } else {
            param as u64
        }
    }

    /// One array of an f64 per state.
    fn per_state(&self) -> u64 {
        F64 * self.states()
    }

    /// A backward state search while it runs: the values, the in-edge flags
    /// (a byte a state) and the queue (its peak length is about the search front, a few
    /// times the grid's perimeter in states; a quarter of the states is
    /// allowed, which is far above what the shipped missions reach).
    fn search(&self) -> u64 {
        self.per_state() + self.states() + QUEUED * (self.states() / 4).max(1024)
    }
}

/// The estimated working memory (bytes) of one run of `algo` with the
/// mission's parameters on a grid of `shape`: what the run holds at its
/// peak, and what its planner keeps after it (IIWD's last soil).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Estimate {
    pub peak: u64,
    pub retained: u64,
}

pub fn estimate(algo: Algorithm, mission: &Mission, shape: Shape) -> Estimate {
    let s = shape;
    let cells = s.cells;
    match algo {
        Algorithm::Iiwd => iiwd(&mission.iiwd, s),
        Algorithm::IiwdPaper => iiwd(&mission.iiwd.literal(), s),
        Algorithm::Optimal => {
            // time, length, the range bound (and its next iterate), two
            // refined bounds: at most five arrays at once, plus a search.
            let stack = s.depth_max * (16 + s.moves * 40);
            Estimate {
                peak: 4 * s.per_state() + s.search() + stack + 2 * cells,
                retained: 0,
            }
        }
        Algorithm::Aco => {
            let p = &mission.aco;
            let walks = 3 * 2 * CELL * s.step_max(p.step_max);
            Estimate {
                // time and length to go, static weights, pheromone, marks.
                peak: 3 * s.per_state() + s.search() + 4 * cells + walks,
                retained: 0,
            }
        }
        Algorithm::Ga => {
            let p = &mission.ga;
            let pop = 2 * (p.population as u64) * 2 * CELL * s.step_max(p.step_max);
            Estimate {
                // length to go, goal terms, operators' marks and positions.
                peak: s.per_state() + s.search() + 16 * cells + pop,
                retained: 0,
            }
        }
        Algorithm::Qlearn | Algorithm::QlearnTime => {
            let table = F64 * (cells * s.turn_pairs + s.moves);
            Estimate {
                // the table, the length to go, the exploring starts, marks.
                peak: table + s.search() + 8 * cells,
                retained: 0,
            }
        }
    }
}

fn iiwd(p: &IiwdParams, s: Shape) -> Estimate {
    let exact = p.prune == Prune::Exact || p.goal == crate::mission::GoalMeasure::Path;
    let to_go = if exact {
        s.search()
    } else if p.prune == Prune::GreatCircle {
        F64 * s.cells
    } else {
        0
    };
    let visits = s.cells * (p.n_iwd as u64).div_ceil(64).max(1) * 8;
    let paths = (p.n_iwd as u64 + 2) * CELL * (s.step_max(p.step_max) + 1);
    Estimate {
        // soil and static weights per state, the length to go, the drops.
        peak: 2 * s.per_state() + to_go + F64 * s.cells + visits + paths,
        retained: s.per_state(),
    }
}

/// The shape of a time-dependent graph ([`crate::evolve::TimeGraph`]): the
/// grid's, its flight levels and products, and the change counts the exact
/// search tells apart (`max_level_changes + 1` over levels, 1 at one level).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape4 {
    pub plane: Shape,
    pub levels: u64,
    pub products: u64,
    pub changes: u64,
}

impl Shape4 {
    /// The shape of a mission's graph over `products` products on `grid`.
    pub fn of(mission: &Mission, grid: &PlanningGrid, products: usize) -> Shape4 {
        let levels = crate::mission::planning::levels(mission).0.len().max(1) as u64;
        Shape4 {
            plane: Shape::of(grid),
            levels,
            products: products.max(1) as u64,
            changes: if levels > 1 {
                mission.route.max_level_changes as u64 + 1
            } else {
                1
            },
        }
    }

    /// States (cell, level, incoming move) of the backward search.
    fn states(&self) -> u64 {
        self.plane.states() * self.levels
    }

    /// The planning grids of every (level, product) the graph is built
    /// from, each as it is stored: cells and edges.
    fn grids(&self) -> u64 {
        let cell = std::mem::size_of::<crate::grid::Cell>() as u64;
        let edge = std::mem::size_of::<Option<crate::grid::Edge>>() as u64;
        let one = self.plane.cells * cell + self.plane.states() * edge + F64 * (self.plane.rows + self.plane.cols);
        self.levels * self.products * one
    }

    /// The graph's arrays: per (level, cell, move, product) a ground speed;
    /// per (level, cell, product) the window index, the blocking reason and
    /// the risk; per (level, cell, move) the fastest speed; per (cell, move)
    /// the cell reached, the length and (while it is built) the heading.
    fn graph(&self) -> u64 {
        let blocked = std::mem::size_of::<Option<crate::meteo::Infeasible>>() as u64;
        let (lc, p) = (self.levels * self.plane.cells, self.products);
        F64 * self.states() * p
            + lc * p * (2 + blocked + F64)
            + F64 * self.states()
            + lc
            + self.plane.states() * (4 + 2 * F64)
    }

    /// One backward search while it runs: cost, mark, move cost and move
    /// flag per state, and the radix heap (the allowance of the 2D search's
    /// queue, twice for the buckets' spare capacity).
    fn backward(&self) -> u64 {
        let s = self.states();
        s * (F64 + 1 + F64 + 1) + 2 * QUEUED * (s / 4).max(1024)
    }

    /// The forward search: arrival, predecessor and settled flag per state
    /// with its change count, the fewest changes per state, and its queue.
    fn forward(&self) -> u64 {
        let s = self.states() * self.changes + 1;
        s * (F64 + 4 + 1) + self.states() + QUEUED * (s / 4).max(1024)
    }

    /// The exact 4D search: both bounds kept (time, then length) and at its
    /// peak the forward search or the second backward search or the branch
    /// and bound's stack (counted together: an upper bound).
    fn optimum(&self) -> u64 {
        let stack = self.plane.depth_max * (32 + self.plane.moves * 3 * 32);
        2 * F64 * self.states() + self.forward() + self.backward() + stack + self.plane.cells
    }

    /// IIWD on the graph: soil per move and level option, both bounds (one
    /// kept while the other runs), the drops' marks and paths.
    fn iiwd(&self, p: &IiwdParams) -> u64 {
        let soil = F64 * self.states() * 3;
        let bounds = F64 * self.states() + self.backward();
        let drops = p.n_iwd as u64 * (self.plane.cells + 24 * (self.plane.step_max(p.step_max) + 1));
        soil + bounds + drops + 16 * (self.plane.step_max(p.step_max) + 1)
    }
}

impl Shape4 {
    /// ACO on the graph: pheromone per move and level option, both bounds
    /// kept (the second computed while the first is), an ant's marks and
    /// walk, the iteration's and the best walk.
    fn aco(&self, p: &crate::mission::AcoParams) -> u64 {
        let tau = F64 * self.states() * 3;
        let bounds = F64 * self.states() + self.backward();
        let walk = 3 * 24 * (self.plane.step_max(p.step_max) + 1);
        tau + bounds + self.plane.cells + walk
    }

    /// GA on the graph: both bounds kept (the second computed while the
    /// first is), the operators' marks, positions and candidates, and two
    /// populations (the current and the next) plus the best, each
    /// individual a path of at most Step_max + 1 points with per point the
    /// (cell, level), the move in, the time and the length flown (40
    /// bytes), and an evaluation's points beside it (24 bytes a point).
    fn ga(&self, p: &crate::mission::GaParams) -> u64 {
        let bounds = F64 * self.states() + self.backward();
        let points = self.plane.step_max(p.step_max) + 1;
        let individual = 64 + (40 + 24) * points;
        let pops = (2 * p.population as u64 + 3) * individual;
        let scratch = 8 * self.plane.cells + 40 * 3 * self.plane.moves + F64 * self.plane.cells;
        bounds + pops + scratch
    }
}

/// The estimated working memory (bytes) of `plan --algo ALGO` on the
/// time-dependent graph (evolving weather or flight levels): the grids of
/// every (level, product) and the graph, the exact optimum (it always runs
/// first, as the answer or the yardstick), then, while that graph is kept,
/// IIWD, ACO or GA on a second graph, or a 2D planner's run on the grid at
/// take-off and its path flown on a second graph.
pub fn plan4_bytes(algo: Algorithm, mission: &Mission, shape: Shape4) -> u64 {
    let built = shape.grids() + shape.graph();
    let then = match algo {
        Algorithm::Optimal => 0,
        Algorithm::Iiwd => shape.graph() + shape.iiwd(&mission.iiwd),
        Algorithm::IiwdPaper => shape.graph() + shape.iiwd(&mission.iiwd.literal()),
        Algorithm::Aco => shape.graph() + shape.aco(&mission.aco),
        Algorithm::Ga => shape.graph() + shape.ga(&mission.ga),
        other => shape.graph() + estimate(other, mission, shape.plane).peak,
    };
    built + shape.optimum().max(then)
}

/// Refuses `plan --algo ALGO` on the time-dependent graph of `products`
/// products above the mission's budget.
pub fn check_plan4(
    algo: Algorithm,
    mission: &Mission,
    grid: &PlanningGrid,
    products: usize,
) -> Result<u64, OverBudget> {
    check4(&format!("plan --algo {}", algo.name()), algo, mission, grid, products)
}

/// Refuses a console run of `algo` on `grid` above the mission's budget,
/// at the figures `plan` refuses at: [`plan_bytes`], or on evolving weather
/// or flight levels [`plan4_bytes`] over `products` products.
pub fn check_run(algo: Algorithm, mission: &Mission, grid: &PlanningGrid, products: usize) -> Result<u64, OverBudget> {
    let name = format!("the {} run", algo.name());
    if crate::mission::planning::active(mission) {
        check4(&name, algo, mission, grid, products)
    } else {
        check(name, plan_bytes(algo, mission, grid), mission)
    }
}

/// [`plan4_bytes`] checked, the run named `name` with its levels and
/// products.
fn check4(
    name: &str,
    algo: Algorithm,
    mission: &Mission,
    grid: &PlanningGrid,
    products: usize,
) -> Result<u64, OverBudget> {
    let shape = Shape4::of(mission, grid, products);
    check(
        format!(
            "{name} over {} level(s) and {} product(s)",
            shape.levels, shape.products
        ),
        plan4_bytes(algo, mission, shape),
        mission,
    )
}

/// A run refused for its memory.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{what} would need about {} of memory (estimated before it starts), above the limit of {} ([limits] memory_mb = {limit_mb}); raise limits.memory_mb or use a coarser grid",
    mib(*estimate),
    mib(*limit_mb * 1024 * 1024)
)]
pub struct OverBudget {
    /// What was refused, e.g. "plan --algo optimal".
    pub what: String,
    pub estimate: u64,
    pub limit_mb: u64,
}

impl OverBudget {
    /// The refusal in the console's one line, what was refused and the
    /// limit first (the end is cut on a narrow terminal): `the iiwd run
    /// needs about 3 MiB of memory, over [limits] memory_mb = 1 of m.toml;
    /// raise it or use a coarser grid`.
    pub fn short(&self, origin: &str) -> String {
        format!(
            "{} needs about {} of memory, over [limits] memory_mb = {} of {origin}; raise it or use a coarser grid",
            self.what,
            mib(self.estimate),
            self.limit_mb
        )
    }
}

fn mib(bytes: u64) -> String {
    let m = bytes as f64 / (1024.0 * 1024.0);
    if m >= 1024.0 {
        format!("{:.2} GiB", m / 1024.0)
    } else {
        format!("{m:.0} MiB")
    }
}

/// The budget of a mission (bytes).
pub fn budget_bytes(mission: &Mission) -> u64 {
    mission.limits.memory_mb.saturating_mul(1024 * 1024)
}

/// Refuses `estimate` bytes for `what` above the mission's budget.
pub fn check(what: impl Into<String>, estimate: u64, mission: &Mission) -> Result<u64, OverBudget> {
    if estimate > budget_bytes(mission) {
        Err(OverBudget {
            what: what.into(),
            estimate,
            limit_mb: mission.limits.memory_mb,
        })
    } else {
        Ok(estimate)
    }
}

/// The memory of `plan --algo ALGO` on top of the grid it plans on (built
/// already: `PlanningGrid::heap_bytes`, about 210 bytes a cell): the run,
/// then the exact optimum for the gap while the planner keeps what it
/// retains.
pub fn plan_bytes(algo: Algorithm, mission: &Mission, grid: &PlanningGrid) -> u64 {
    let shape = Shape::of(grid);
    let run = estimate(algo, mission, shape);
    if algo == Algorithm::Optimal {
        run.peak
    } else {
        let opt = estimate(Algorithm::Optimal, mission, shape);
        run.peak.max(run.retained + opt.peak)
    }
}

/// The memory of a comparison of `algos` (the optimum always runs) on
/// `threads` workers: the largest runs, as many as run at once (on top of
/// the grid they share). On evolving weather or flight levels each run is
/// a planner on the time-dependent graph of `products` products, estimated
/// as `plan` estimates it ([`plan4_bytes`]).
pub fn compare_bytes(
    algos: &[Algorithm],
    threads: usize,
    mission: &Mission,
    grid: &PlanningGrid,
    products: usize,
) -> u64 {
    let shape = Shape::of(grid);
    let four = crate::mission::planning::active(mission).then(|| Shape4::of(mission, grid, products));
    let mut runs: Vec<u64> = algos
        .iter()
        .chain(std::iter::once(&Algorithm::Optimal))
        .map(|&a| match four {
            Some(s4) => plan4_bytes(a, mission, s4),
            None => estimate(a, mission, shape).peak,
        })
        .collect();
    runs.sort_unstable_by(|a, b| b.cmp(a));
    runs.iter().take(threads.max(1)).sum()
}

/// Refuses `plan --algo ALGO` on `grid` above the mission's budget.
pub fn check_plan(algo: Algorithm, mission: &Mission, grid: &PlanningGrid) -> Result<u64, OverBudget> {
    check(
        format!("plan --algo {}", algo.name()),
        plan_bytes(algo, mission, grid),
        mission,
    )
}

/// Refuses a comparison of `algos` with `runs` runs each on `threads`
/// workers (0: one per core) above the mission's budget (`products`: see
/// [`compare_bytes`]).
pub fn check_compare(
    algos: &[Algorithm],
    runs: usize,
    threads: usize,
    mission: &Mission,
    grid: &PlanningGrid,
    products: usize,
) -> Result<u64, OverBudget> {
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, usize::from)
    } else {
        threads
    };
    let jobs = algos.len() * runs + 1;
    let need = compare_bytes(algos, threads.min(jobs), mission, grid, products);
    check(
        format!("compare on {} worker threads", threads.min(jobs)),
        need,
        mission,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    #[test]
    fn the_q_table_holds_the_turn_limits_actions() {
        // 8 moves, 45 degrees: the move itself and its two neighbours.
        let g = testgrid::random(1, 5, 5, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        assert_eq!(Shape::of(&g).turn_pairs, 24);
        let g = testgrid::random(1, 5, 5, 0.0, testgrid::params(180.0, 4000.0, 8)).expect("grid");
        assert_eq!(Shape::of(&g).turn_pairs, 64);
    }

    #[test]
    fn a_grid_shapes_the_estimate_and_the_budget_refuses_above_it() {
        let g = testgrid::random(1, 8, 10, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let m = Mission::default();
        let shape = Shape::of(&g);
        assert_eq!((shape.cells, shape.moves), (80, 8));
        for a in Algorithm::ALL {
            let e = estimate(a, &m, shape);
            assert!(e.peak > 80 * 8 * 8, "{a:?}: {e:?}");
        }
        let mut small = m.clone();
        small.limits.memory_mb = 1;
        let need = plan_bytes(Algorithm::Iiwd, &small, &g);
        assert!(check("x", need, &small).is_ok(), "{need}");
        let err = check("plan --algo iiwd", 3 * 1024 * 1024, &small).expect_err("over");
        let msg = err.to_string();
        assert!(msg.starts_with("plan --algo iiwd would need about 3 MiB"), "{msg}");
        assert!(msg.contains("limit of 1 MiB ([limits] memory_mb = 1)"), "{msg}");
    }
}
