//! Planners: one trait, every algorithm behind it.
//!
//! A planner solves the move graph of a [`PlanningGrid`] from its start to
//! its destination. It is deterministic for a seed, reports progress after
//! every iteration through [`RunCtl`], and stops within one iteration when
//! the cancel flag is raised. The console pauses a planner by blocking in the
//! progress callback, which is why planners run on a worker thread.

pub mod aco;
pub mod bounds;
pub mod ga;
pub mod iiwd;
pub mod iwd;
pub mod limits;
pub mod optimal;
pub mod qlearn;
pub mod walk;

use std::sync::atomic::{AtomicBool, Ordering};

use crate::deadline::Deadline;
use crate::grid::{Evaluation, PlanningGrid};

/// One point of a path on the time-dependent graph (evolving weather,
/// flight levels): a cell at a level (an index into the mission's levels),
/// reached at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point4 {
    pub cell: usize,
    pub level: usize,
    /// Arrival time, hours after take-off.
    pub t_h: f64,
}

/// A path found by a planner, with its evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// Cell indices from start to destination.
    pub path: Vec<usize>,
    pub eval: Evaluation,
    /// The iteration that found it (1-based; 0 for non-iterative planners).
    pub iteration: usize,
    /// On the time-dependent graph (evolving weather, flight levels): each
    /// point's level and arrival time as flown (as far as the aircraft
    /// gets); `None` for plans on one frozen grid.
    pub timing: Option<Vec<Point4>>,
}

/// How the members of one iteration ended (drops for IIWD).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Fates {
    /// Reached the destination.
    pub arrived: usize,
    /// No move was possible (edges, turn limit, range).
    pub dead_end: usize,
    /// Every possible move led to a cell already visited.
    pub revisit: usize,
    /// Made Step_max moves without arriving.
    pub step_max: usize,
    /// Could not reach the destination within L_max any more.
    pub range: usize,
}

impl Fates {
    pub fn launched(&self) -> usize {
        self.arrived + self.dead_end + self.revisit + self.step_max + self.range
    }
}

/// What a planner reports after each iteration.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Iterations done so far (1-based).
    pub iteration: usize,
    /// Iterations the run will do at most.
    pub total: usize,
    /// The best path so far.
    pub best: Option<&'a Found>,
    /// The best path of this iteration alone.
    pub iteration_best: Option<&'a Found>,
    /// How this iteration's members ended.
    pub fates: Fates,
    /// Distinct paths among this iteration's arrivals.
    pub distinct: usize,
    /// Soil (or pheromone) per directed edge, indexed `cell * n_moves + move`.
    pub soil: Option<&'a [f64]>,
    /// How many of this iteration's members (drops, ants) passed through
    /// each cell, indexed by cell; `None` for planners without walkers of
    /// their own (optimal, GA, Q-learning).
    pub visits: Option<&'a [u32]>,
}

/// Cancellation and progress reporting for a run.
#[derive(Default)]
pub struct RunCtl<'a> {
    /// Raised to stop the run (the console's `x`).
    pub cancel: Option<&'a AtomicBool>,
    /// A wall-clock limit (`--timeout`): the run stops at its next check
    /// once it has passed, as if cancelled.
    pub deadline: Deadline,
    #[allow(clippy::type_complexity)]
    pub on_progress: Option<Box<dyn FnMut(&Progress<'_>) + 'a>>,
}

impl<'a> RunCtl<'a> {
    /// A run with no limit but `deadline`.
    pub fn within(deadline: Deadline) -> RunCtl<'a> {
        RunCtl {
            deadline,
            ..RunCtl::default()
        }
    }

    /// Whether the run should stop: cancelled, or past its deadline.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) || self.deadline.passed()
    }

    /// Whether anyone reads the progress reports (planners skip what only
    /// the reports need, such as visit counts, when not).
    pub fn wants_progress(&self) -> bool {
        self.on_progress.is_some()
    }

    pub fn report(&mut self, p: &Progress<'_>) {
        if let Some(f) = self.on_progress.as_mut() {
            f(p);
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Status {
    /// Ran to completion.
    Done,
    /// Stopped by the cancel flag.
    Cancelled,
    /// No path satisfies C1-C5 (proven for `optimal`; for a heuristic it
    /// means none was found).
    NoFeasiblePath,
    /// The exact search hit its effort limit: `best` is the best path found
    /// and `lower_bound_h` the proven lower bound on the optimum.
    EffortLimit { lower_bound_h: f64 },
}

impl Status {
    /// `NoFeasiblePath` for a run that ran to completion without a path.
    pub fn or_no_path(self, best: &Option<Found>) -> Status {
        if best.is_none() && self == Status::Done {
            Status::NoFeasiblePath
        } else {
            self
        }
    }
}

/// Keeps `found` as `best` when it is faster (or the first); says whether it was.
pub fn keep_if_faster(best: &mut Option<Found>, found: &Found) -> bool {
    let faster = best
        .as_ref()
        .is_none_or(|b| found.eval.metrics.flight_time_h < b.eval.metrics.flight_time_h);
    if faster {
        *best = Some(found.clone());
    }
    faster
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub algorithm: &'static str,
    /// Variant or settings worth showing (e.g. "global-update paper").
    pub variant: String,
    pub best: Option<Found>,
    pub status: Status,
    pub iterations: usize,
    /// Fates of the last iteration's members.
    pub last_fates: Fates,
    /// Nodes expanded (exact search) or drops launched (IIWD), for reports.
    pub work: u64,
    /// Whether the result is the proven optimum.
    pub proven_optimal: bool,
}

impl Outcome {
    /// A run that has not begun (or was stopped before it did): no path,
    /// no work; a planner fills it in as it goes.
    pub fn cancelled(algorithm: &'static str, variant: String) -> Outcome {
        Outcome {
            algorithm,
            variant,
            best: None,
            status: Status::Cancelled,
            iterations: 0,
            last_fates: Fates::default(),
            work: 0,
            proven_optimal: false,
        }
    }
}

/// One planning algorithm.
pub trait Planner: Send {
    fn name(&self) -> &'static str;
    /// Runs on `grid` with `seed`; returns when done or cancelled.
    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome;
}

/// The algorithms wxplan knows, by their command-line names (`cli::algo`
/// makes them clap values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    Iiwd,
    Optimal,
    Aco,
    Ga,
    Qlearn,
    /// Q-learning with minus the step's flight time as reward.
    QlearnTime,
    /// IIWD as the paper prints it: the `paper` preset's ingredients (no
    /// goal term, no exact search, h as desirability, epsilon 0.01) over
    /// the mission's `[iiwd]` numbers, so a class sees beside `iiwd` why
    /// the printed form stalls.
    IiwdPaper,
}

impl Algorithm {
    /// Every algorithm, in the order the console's `a` cycles them.
    pub const ALL: [Algorithm; 7] = [
        Algorithm::Iiwd,
        Algorithm::Optimal,
        Algorithm::Aco,
        Algorithm::Ga,
        Algorithm::Qlearn,
        Algorithm::QlearnTime,
        Algorithm::IiwdPaper,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Iiwd => "iiwd",
            Algorithm::Optimal => "optimal",
            Algorithm::Aco => "aco",
            Algorithm::Ga => "ga",
            Algorithm::Qlearn => "qlearn",
            Algorithm::QlearnTime => "qlearn-time",
            Algorithm::IiwdPaper => "iiwd-paper",
        }
    }

    /// Whether this is an IIWD (as wxplan runs it or as printed).
    pub fn is_iiwd(self) -> bool {
        matches!(self, Algorithm::Iiwd | Algorithm::IiwdPaper)
    }

    /// The algorithm of a command-line name.
    pub fn from_name(name: &str) -> Option<Algorithm> {
        Algorithm::ALL.into_iter().find(|a| a.name() == name)
    }

    // `Algorithm::planner`, the factory that also builds the planners of
    // the time-dependent graph, is in `crate::evolve::planners`, the layer
    // that knows both.
}

/// Runs a planner to the end without progress reports.
pub fn run(planner: &mut dyn Planner, grid: &PlanningGrid, seed: u64) -> Outcome {
    planner.plan(grid, seed, &mut RunCtl::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;
    use crate::mission::Mission;
    use proptest::prelude::*;

    /// `iiwd-paper` is IIWD with the paper preset over the mission's
    /// numbers: the same run as a mission that sets `preset = "paper"`, and
    /// not the default's.
    #[test]
    fn iiwd_paper_is_the_paper_preset_over_the_missions_numbers() {
        let grid = testgrid::random(5, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let mut m = Mission::default();
        m.iiwd.n_iwd = 12;
        m.iiwd.i_max = 8;
        let literal = run(Algorithm::IiwdPaper.planner(&m).as_mut(), &grid, 7);
        let mut paper = m.clone();
        paper.iiwd = m.iiwd.literal();
        let preset = run(Algorithm::Iiwd.planner(&paper).as_mut(), &grid, 7);
        assert_eq!((&literal.best, &literal.variant), (&preset.best, &preset.variant));
        assert!(literal.variant.starts_with("paper preset:"), "{}", literal.variant);
        assert_eq!(literal.work, 12 * 8);
        let ours = run(Algorithm::Iiwd.planner(&m).as_mut(), &grid, 7);
        assert!(ours.variant.starts_with("wxplan preset:"), "{}", ours.variant);
        assert_eq!(Algorithm::from_name("iiwd-paper"), Some(Algorithm::IiwdPaper));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Every path any planner returns satisfies C1-C5, or the planner
        /// says plainly that it found none; no heuristic beats the optimum,
        /// and none finds a path where the optimum proves there is none.
        #[test]
        fn every_returned_path_is_feasible(
            seed in 0u64..10_000,
            rows in 3usize..9,
            cols in 3usize..9,
            blocked in 0.0f64..0.4,
            phi in prop::sample::select(vec![45.0, 90.0]),
            moves in prop::sample::select(vec![8u8, 16]),
            l_max in prop::sample::select(vec![60.0, 150.0, 4000.0]),
        ) {
            let Some(grid) = testgrid::random(seed, rows, cols, blocked, testgrid::params(phi, l_max, moves)) else {
                return Ok(());
            };
            let mut mission = Mission::default();
            mission.iiwd.n_iwd = 10;
            mission.iiwd.i_max = 10;
            mission.aco.n_ants = 10;
            mission.aco.iterations = 10;
            mission.ga.population = 10;
            mission.ga.generations = 10;
            mission.qlearn.episodes = 1000;
            mission.qlearn.batch = 250;
            let opt = run(Algorithm::Optimal.planner(&mission).as_mut(), &grid, seed);
            for algo in Algorithm::ALL {
                let out = run(algo.planner(&mission).as_mut(), &grid, seed);
                match &out.best {
                    Some(f) => {
                        prop_assert!(f.eval.feasible(), "{}: {:?} on {:?}", algo.name(), f.eval, f.path);
                        prop_assert_eq!(&f.eval, &grid.evaluate(&f.path));
                        prop_assert_eq!(f.path.first(), Some(&grid.start));
                        prop_assert_eq!(f.path.last(), Some(&grid.dest));
                        prop_assert_ne!(opt.status, Status::NoFeasiblePath);
                        if opt.proven_optimal {
                            let o = opt.best.as_ref().map(|b| b.eval.metrics.flight_time_h).unwrap_or(f64::INFINITY);
                            prop_assert!(o <= f.eval.metrics.flight_time_h + 1e-9);
                        }
                    }
                    None => prop_assert!(
                        matches!(out.status, Status::NoFeasiblePath | Status::EffortLimit { .. }),
                        "{}: no path but status {:?}", algo.name(), out.status
                    ),
                }
            }
        }
    }
}
