//! Improved intelligent water drops (placeholder).

use super::{Fates, Outcome, Planner, RunCtl, Status};
use crate::grid::PlanningGrid;
use crate::mission::IiwdParams;

pub struct Iiwd {
    pub params: IiwdParams,
}

impl Iiwd {
    pub fn new(params: IiwdParams) -> Iiwd {
        Iiwd { params }
    }
}

impl Planner for Iiwd {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, _grid: &PlanningGrid, _seed: u64, _ctl: &mut RunCtl<'_>) -> Outcome {
        Outcome {
            algorithm: "iiwd",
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
