//! The planner of each algorithm for a mission: on one frozen grid the 2D
//! planners of [`crate::planner`], on the time-dependent graph (evolving
//! weather or flight levels) the planners of this module. It lives here, the
//! layer that knows both, so the planner contract below knows neither.

use std::marker::PhantomData;
use std::sync::Arc;

use super::aco::Aco4;
use super::active;
use super::build::MissionGraphs;
use super::ga::Ga4;
use super::graph::TimeGraph;
use super::iiwd::Iiwd4;
use crate::mission::Mission;
use crate::planner::{self, Algorithm, Planner};
use crate::planner::{Fates, Outcome, RunCtl, Status};
use crate::world::{Engine, MissionWorld, PlannerFactory, open_weather};

impl Algorithm {
    /// A planner of this kind with the mission's parameters.
    pub fn planner(self, mission: &Mission) -> Box<dyn Planner> {
        match self {
            Algorithm::Iiwd if active(mission) => Box::new(Graph4Planner::<Iiwd4>::new(mission.clone())),
            Algorithm::Iiwd => Box::new(planner::iiwd::Iiwd::new(mission.iiwd.clone())),
            Algorithm::Optimal if active(mission) => Box::new(Optimal4d::new(mission.clone())),
            Algorithm::Optimal => Box::new(planner::optimal::Optimal::new(mission.optimal.clone())),
            Algorithm::Aco if active(mission) => Box::new(Graph4Planner::<Aco4>::new(mission.clone())),
            Algorithm::Aco => Box::new(planner::aco::Aco::new(mission.aco.clone())),
            Algorithm::Ga if active(mission) => Box::new(Graph4Planner::<Ga4>::new(mission.clone())),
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
                Box::new(Graph4Planner::<Iiwd4>::new(m))
            }
            Algorithm::IiwdPaper => Box::new(planner::iiwd::Iiwd::new(mission.iiwd.literal())),
        }
    }
}

/// A heuristic of the time-dependent graph, made from a mission's
/// parameters: IIWD, ACO and GA behind the one planner wrapper below.
pub trait Heuristic4 {
    /// The algorithm's name in reports.
    const NAME: &'static str;
    fn for_mission(mission: &Mission) -> Self;
    fn run(&self, graph: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome;
}

impl Heuristic4 for Iiwd4 {
    const NAME: &'static str = "iiwd";
    fn for_mission(mission: &Mission) -> Iiwd4 {
        Iiwd4::new(mission.iiwd.clone())
    }
    fn run(&self, graph: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        self.plan(graph, seed, ctl).outcome
    }
}

impl Heuristic4 for Aco4 {
    const NAME: &'static str = "aco";
    fn for_mission(mission: &Mission) -> Aco4 {
        Aco4::new(mission.aco.clone())
    }
    fn run(&self, graph: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        self.plan(graph, seed, ctl).outcome
    }
}

impl Heuristic4 for Ga4 {
    const NAME: &'static str = "ga";
    fn for_mission(mission: &Mission) -> Ga4 {
        Ga4::new(mission.ga.clone())
    }
    fn run(&self, graph: &TimeGraph, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        self.plan(graph, seed, ctl).outcome
    }
}

/// A heuristic on the mission's time-dependent graph behind the planner
/// trait, with the grid it is given as the base (endpoints, hazards, flight
/// state). The mission's weather is opened on the first run and kept. A
/// graph that cannot be built is a run with no path whose variant says why.
pub struct Graph4Planner<H> {
    graphs: MissionGraphs,
    heuristic: PhantomData<fn() -> H>,
}

impl<H: Heuristic4> Graph4Planner<H> {
    pub fn new(mission: Mission) -> Graph4Planner<H> {
        Graph4Planner {
            graphs: MissionGraphs::new(mission),
            heuristic: PhantomData,
        }
    }
}

impl<H: Heuristic4> Planner for Graph4Planner<H> {
    fn name(&self) -> &'static str {
        H::NAME
    }

    fn plan(&mut self, grid: &crate::grid::PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let heuristic = H::for_mission(self.graphs.mission());
        match self.graphs.graph(grid) {
            Ok(g) => heuristic.run(&g, seed, ctl),
            Err(e) => Outcome {
                algorithm: H::NAME,
                variant: format!("error: {e}"),
                best: None,
                status: Status::NoFeasiblePath,
                iterations: 0,
                last_fates: Fates::default(),
                work: 0,
                proven_optimal: false,
            },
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
