//! The exact minimum-time simple path (placeholder: replaced by the exact search).

use super::{Fates, Outcome, Planner, RunCtl, Status};
use crate::grid::PlanningGrid;
use crate::mission::OptimalParams;

pub struct Optimal {
    pub params: OptimalParams,
}

impl Optimal {
    pub fn new(params: OptimalParams) -> Optimal {
        Optimal { params }
    }
}

impl Planner for Optimal {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn plan(&mut self, _grid: &PlanningGrid, _seed: u64, _ctl: &mut RunCtl<'_>) -> Outcome {
        Outcome {
            algorithm: "optimal",
            variant: String::new(),
            best: None,
            status: Status::NoFeasiblePath,
            iterations: 0,
            last_fates: Fates::default(),
            work: 0,
            proven_optimal: false,
        }
    }
}
