//! Building the time-dependent graph of a mission from its weather, through
//! the [`World`] the console plans with (grids cached, built the same way),
//! and running the exact optimum over the horizon.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use chrono::{DateTime, Utc};

use super::graph::GraphError;
use super::graph::{GraphSpec, TimeGraph};
use crate::evolve::optimal4d::{self, Result4, Weight};
use crate::grid::PlanningGrid;
use crate::mission::Mission;
use crate::mission::planning::{self, WeatherMode};
use crate::planner::RunCtl;
use crate::weather::WeatherSource;
use crate::world::{self, GridKey, MissionWorld, World, WorldError};

/// The grids of a mission's products at any level: the world's (cached),
/// and where the world refuses one because an endpoint is blocked in that
/// product, the same grid with the endpoint left blocked (a 4D plan needs
/// every product; its windows decide whether the endpoint may be flown).
pub struct Grids {
    world: Arc<MissionWorld>,
    unchecked: Mutex<HashMap<GridKey, Arc<PlanningGrid>>>,
}

impl Grids {
    pub fn new(world: Arc<MissionWorld>) -> Grids {
        Grids {
            world,
            unchecked: Mutex::new(HashMap::new()),
        }
    }

    /// A mission's weather, opened as the console opens it.
    pub fn open(mission: &Mission) -> anyhow::Result<Grids> {
        let source = crate::world::open_weather(mission)?;
        Ok(Grids::new(Arc::new(MissionWorld::new(mission.clone(), source))))
    }

    pub fn world(&self) -> &Arc<MissionWorld> {
        &self.world
    }

    pub fn mission(&self) -> &Mission {
        self.world.mission()
    }

    pub fn source(&self) -> &Arc<dyn WeatherSource> {
        self.world.source()
    }

    pub fn valid_times(&self) -> Vec<DateTime<Utc>> {
        self.world.valid_times()
    }

    /// The grid of a product at an altitude.
    pub fn grid(&self, product: usize, altitude_m: f64) -> Result<Arc<PlanningGrid>, WorldError> {
        match self.world.weather_grid(product, altitude_m) {
            Ok(g) => Ok(g),
            Err(checked) => {
                let key = GridKey::new(product, altitude_m, []);
                let mut cache = self.unchecked.lock().unwrap_or_else(|e| e.into_inner());
                if let Some(g) = cache.get(&key) {
                    return Ok(g.clone());
                }
                let m = self.world.mission();
                let g = world::build_grid(m, self.world.source().as_ref(), product, altitude_m, false)
                    .map_err(|_| checked)?;
                let g = Arc::new(g);
                cache.insert(key, g.clone());
                Ok(g)
            }
        }
    }
}

pub use crate::mission::planning::{ProductsError, hours, product_count, products};

/// Why a mission's time-dependent graph (or its optimum) cannot be had; each
/// says it in one line naming the mission file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The mission's weather could not be opened (its error, rendered with
    /// its causes).
    #[error("{0}")]
    Open(String),
    #[error(transparent)]
    Products(#[from] ProductsError),
    #[error(transparent)]
    World(#[from] WorldError),
    /// The grids do not make a graph.
    #[error("{origin}: {error}")]
    Graph {
        origin: String,
        #[source]
        error: GraphError,
    },
    /// Even the fastest winds cannot bring the flight in before the last
    /// product.
    #[error(
        "{origin}: planning.weather: the forecast horizon is shorter than the flight: the last product ({last}) is valid {left_h:.1} h after departure, but the flight takes at least {bound_h:.1} h even at the fastest winds (evolving weather is not extrapolated)"
    )]
    HorizonTooShort {
        origin: String,
        last: String,
        left_h: f64,
        bound_h: f64,
    },
}

/// The graph of a mission over `products` (from [`products`]), with the
/// base grid's endpoints, hazards and flight state; departing `depart_h`
/// hours after take-off.
pub fn graph(
    grids: &Grids,
    base: &PlanningGrid,
    products: &[(usize, f64)],
    depart_h: f64,
) -> Result<TimeGraph, BuildError> {
    let m = grids.mission();
    let (levels, start_level) = planning::levels(m);
    let vt = grids.valid_times();
    let mut rows = Vec::with_capacity(levels.len());
    for &z in &levels {
        let mut row = Vec::with_capacity(products.len());
        for &(k, _) in products {
            row.push(grids.grid(k, z)?);
        }
        rows.push(row);
    }
    let refs: Vec<Vec<&PlanningGrid>> = rows.iter().map(|r| r.iter().map(|g| g.as_ref()).collect()).collect();
    let spec = GraphSpec {
        times_h: products.iter().map(|p| p.1).collect(),
        products: products.iter().map(|p| p.0).collect(),
        valid_times: products.iter().map(|p| vt[p.0]).collect(),
        hold_last: m.planning.weather == WeatherMode::Frozen,
        levels_m: levels,
        start_level,
        climb_rate_ms: m.uav.climb_rate_ms,
        max_changes: m.route.max_level_changes,
        depart_h,
    };
    TimeGraph::from_grids(base, &refs, spec).map_err(|error| BuildError::Graph {
        origin: m.origin(),
        error,
    })
}

/// A mission's time-dependent graph as the 4D heuristics behind the planner
/// trait build it: the weather opened on the first run and kept, the graph
/// over every product from take-off with the base grid's endpoints, hazards
/// and flight state.
pub struct MissionGraphs {
    mission: Mission,
    grids: Option<Arc<Grids>>,
}

impl MissionGraphs {
    pub fn new(mission: Mission) -> MissionGraphs {
        MissionGraphs { mission, grids: None }
    }

    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The graph on `base`, departing at take-off; the error is one line.
    pub fn graph(&mut self, base: &PlanningGrid) -> Result<TimeGraph, BuildError> {
        let grids = match &self.grids {
            Some(g) => g.clone(),
            None => {
                let g = Arc::new(Grids::open(&self.mission).map_err(|e| BuildError::Open(format!("{e:#}")))?);
                self.grids = Some(g.clone());
                g
            }
        };
        let all = products(grids.mission(), &grids.valid_times())?;
        graph(&grids, base, &all, 0.0)
    }
}

/// The exact optimum of a mission on its time-dependent graph, with the
/// graph it was found on. Evolving weather is searched over a horizon that
/// grows (doubling) until a path is found or every product is in: a path
/// found within a shorter horizon is the optimum over the whole, since any
/// path that ends later is slower. The error is one line: a horizon shorter
/// than the flight, or a graph that cannot be built.
pub fn optimum(
    grids: &Grids,
    base: &PlanningGrid,
    depart_h: f64,
    ctl: &mut RunCtl<'_>,
) -> Result<(Result4, TimeGraph), BuildError> {
    let m = grids.mission();
    let all = products(m, &grids.valid_times())?;
    if m.planning.weather == WeatherMode::Frozen {
        let g = graph(grids, base, &all, depart_h)?;
        let r = optimal4d::solve(&g, &m.optimal, ctl);
        return Ok((r, g));
    }
    // First horizon: one and a half times the straight flight at airspeed.
    let straight = base.dist_to_dest(base.start) / m.uav.airspeed_kmh.max(1.0);
    let mut until = depart_h + 1.5 * straight;
    loop {
        let cut = all.iter().position(|p| p.1 >= until).unwrap_or(all.len() - 1).max(1);
        let g = graph(grids, base, &all[..=cut], depart_h)?;
        let mut r = optimal4d::solve(&g, &m.optimal, ctl);
        let last = cut + 1 == all.len();
        if r.best.is_some() || last || matches!(r.status, crate::planner::Status::Cancelled) {
            if !r.proven_optimal && !last {
                // Paths ending past this horizon take at least this long.
                r.lower_bound_h = r.lower_bound_h.min(g.horizon_h() - depart_h);
                if let crate::planner::Status::EffortLimit { lower_bound_h } = &mut r.status {
                    *lower_bound_h = r.lower_bound_h;
                }
            }
            if r.best.is_none() && last && r.status == crate::planner::Status::NoFeasiblePath {
                too_short(m, &g, ctl)?;
            }
            return Ok((r, g));
        }
        until = (until - depart_h) * 2.0 + depart_h;
    }
}

/// The horizon error, when even the fastest winds cannot bring the flight in
/// before the last product.
fn too_short(m: &Mission, g: &TimeGraph, ctl: &RunCtl<'_>) -> Result<(), BuildError> {
    let Some(bound) = optimal4d::to_go(g, Weight::Time, ctl) else {
        return Ok(());
    };
    let left = g.horizon_h() - g.spec.depart_h;
    if bound.at_start.is_finite() && bound.at_start > left {
        let last = g.spec.valid_times.last().map(|t| t.to_rfc3339()).unwrap_or_default();
        return Err(BuildError::HorizonTooShort {
            origin: m.origin(),
            last,
            left_h: left,
            bound_h: bound.at_start,
        });
    }
    Ok(())
}
