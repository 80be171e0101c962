//! The current run and the exact optimum as the console knows them.

use super::*;

/// Why the current run was started.
#[derive(Debug, Clone, PartialEq)]
pub enum RunReason {
    Start,
    Restart,
    Algorithm,
    Hazard { row: usize, col: usize, on: bool },
    Forecast,
    Level,
}

impl RunReason {
    pub fn is_replan(&self) -> bool {
        matches!(self, RunReason::Hazard { .. } | RunReason::Forecast | RunReason::Level)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    Running,
    Done(Status),
    Failed(String),
}

/// The current run as the console knows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub id: u64,
    pub reason: RunReason,
    pub algorithm: Algorithm,
    pub seed: u64,
    pub state: RunState,
    pub iteration: usize,
    pub total: usize,
    pub best: Option<Found>,
    pub history: Vec<f64>,
    pub fates: Fates,
    pub distinct: usize,
    pub soil: Option<soil::Soil>,
    pub drops: Option<soil::Drops>,
    pub ips: Option<f64>,
    /// The planner's own variant text once it has finished.
    pub variant: Option<String>,
    pub proven_optimal: bool,
    /// The key of the grid this run plans on, once the grid is built.
    pub grid_key: Option<GridKey>,
}

impl Run {
    pub(super) fn new(id: u64, reason: RunReason, algorithm: Algorithm, seed: u64) -> Run {
        Run {
            id,
            reason,
            algorithm,
            seed,
            state: RunState::Running,
            iteration: 0,
            total: 0,
            best: None,
            history: Vec::new(),
            fates: Fates::default(),
            distinct: 0,
            soil: None,
            drops: None,
            ips: None,
            variant: None,
            proven_optimal: false,
            grid_key: None,
        }
    }
}

/// The exact optimum of the current grid, the yardstick.
#[derive(Debug, Clone, PartialEq)]
pub enum OptimumState {
    None,
    Computing,
    Done {
        best: Option<Found>,
        proven: bool,
        lower_bound_h: Option<f64>,
    },
    Failed(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    pub key: Option<GridKey>,
    pub state: OptimumState,
}
