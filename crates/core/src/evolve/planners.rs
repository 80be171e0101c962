//! The planner of each algorithm for a mission: on one frozen grid the 2D
//! planners of [`crate::planner`], on the time-dependent graph (evolving
//! weather or flight levels) the planners of this module. It lives here, the
//! layer that knows both, so the planner contract below knows neither.

use std::sync::Arc;

use super::active;
use crate::mission::Mission;
use crate::planner::{self, Algorithm, Planner};
use crate::planner::{Fates, Outcome, RunCtl, Status};
use crate::world::{Engine, MissionWorld, PlannerFactory, open_weather};

impl Algorithm {
    /// A planner of this kind with the mission's parameters.
    pub fn planner(self, mission: &Mission) -> Box<dyn Planner> {
        match self {
            Algorithm::Iiwd if active(mission) => Box::new(super::iiwd::Iiwd4Planner::new(mission.clone())),
            Algorithm::Iiwd => Box::new(planner::iiwd::Iiwd::new(mission.iiwd.clone())),
            Algorithm::Optimal if active(mission) => Box::new(Optimal4d::new(mission.clone())),
            Algorithm::Optimal => Box::new(planner::optimal::Optimal::new(mission.optimal.clone())),
            Algorithm::Aco if active(mission) => Box::new(super::aco::Aco4Planner::new(mission.clone())),
            Algorithm::Aco => Box::new(planner::aco::Aco::new(mission.aco.clone())),
            Algorithm::Ga if active(mission) => Box::new(super::ga::Ga4Planner::new(mission.clone())),
            Algorithm::Ga => Box::new(planner::ga::Ga::new(mission.ga.clone())),
            Algorithm::Qlearn => Box::new(planner::qlearn::Qlearn::new(
                mission.qlearn.clone(),
                planner::qlearn::Reward::Paper,
            )),
            Algorithm::QlearnTime => Box::new(planner::qlearn::Qlearn::new(
                mission.qlearn.clone(),
                planner::qlearn::Reward::Time,
            )),
            Algorithm::IiwdPaper if active(mission) => {
                let mut m = mission.clone();
                m.iiwd = m.iiwd.literal();
                Box::new(super::iiwd::Iiwd4Planner::new(m))
            }
            Algorithm::IiwdPaper => Box::new(planner::iiwd::Iiwd::new(mission.iiwd.literal())),
        }
    }
}

impl Engine {
    /// The mission's weather and the real planners.
    pub fn for_mission(mission: &Mission) -> anyhow::Result<Engine> {
        let source = open_weather(mission)?;
        let m = mission.clone();
        let planners: PlannerFactory = Arc::new(move |a: Algorithm| a.planner(&m));
        Ok(Engine {
            world: Arc::new(MissionWorld::new(mission.clone(), source)),
            planners,
        })
    }
}

/// The 4D optimum behind the planner trait: it plans on the mission's
/// time-dependent graph, with the grid it is given as the base (endpoints,
/// hazards, flight state). The mission's weather is opened on the first run
/// and kept.
pub struct Optimal4d {
    mission: crate::mission::Mission,
    grids: Option<std::sync::Arc<super::build::Grids>>,
}

impl Optimal4d {
    pub fn new(mission: crate::mission::Mission) -> Optimal4d {
        Optimal4d { mission, grids: None }
    }

    /// Plans on grids already open (the console's world).
    pub fn with_grids(mission: crate::mission::Mission, grids: std::sync::Arc<super::build::Grids>) -> Optimal4d {
        Optimal4d {
            mission,
            grids: Some(grids),
        }
    }
}

impl crate::planner::Planner for Optimal4d {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn plan(&mut self, grid: &crate::grid::PlanningGrid, _seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let failed = |e: String| Outcome {
            algorithm: "optimal",
            variant: format!("error: {e}"),
            best: None,
            status: Status::NoFeasiblePath,
            iterations: 1,
            last_fates: Fates::default(),
            work: 0,
            proven_optimal: false,
        };
        let grids = match &self.grids {
            Some(g) => g.clone(),
            None => match super::build::Grids::open(&self.mission) {
                Ok(g) => {
                    let g = std::sync::Arc::new(g);
                    self.grids = Some(g.clone());
                    g
                }
                Err(e) => return failed(format!("{e:#}")),
            },
        };
        match super::build::optimum(&grids, grid, 0.0, ctl) {
            Ok((r, _)) => r.outcome(),
            Err(e) => failed(e.to_string()),
        }
    }
}
