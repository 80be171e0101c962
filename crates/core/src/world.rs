//! The world a front end plans in: a mission's weather turned into planning
//! grids at any forecast product and altitude, and the planners to run on
//! them.
//!
//! The console, the flight and the altitude sweep all ask the same question
//! ("the grid at this product, this altitude, with these cells closed"), so
//! it is answered here once: [`World::grid`], keyed by [`GridKey`]. A
//! [`MissionWorld`] builds grids from a mission and its weather source and
//! caches them; tests serve fixtures through the same trait. An [`Engine`]
//! is a world and a [`PlannerFactory`], what the console plans with.
//!
//! ```text
//! Mission + WeatherSource --> MissionWorld::grid(product, altitude, hazards) --> Arc<PlanningGrid>
//!                             Engine { world, planners } --> console workers
//! ```

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

use chrono::{DateTime, Utc};

use crate::grid::{GridError, GridParams, Layout, PlanningGrid};
use crate::mission::Mission;
use crate::planner::{Algorithm, Planner};
use crate::weather::{self, Needs, SourceInfo, WeatherSource};

/// Makes a planner of a kind.
pub type PlannerFactory = Arc<dyn Fn(Algorithm) -> Box<dyn Planner> + Send + Sync>;

/// What a planning grid was built from: equal keys, equal grids.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct GridKey {
    pub product: usize,
    /// Altitude in decimetres, so that the key can be compared exactly.
    pub altitude_dm: i64,
    /// Operator hazards, sorted.
    pub hazards: Vec<usize>,
}

impl GridKey {
    /// The key of the grid at a product and altitude with the operator's
    /// hazards (cell indices, in any order) closed.
    pub fn new(product: usize, altitude_m: f64, hazards: impl IntoIterator<Item = usize>) -> GridKey {
        let mut hazards: Vec<usize> = hazards.into_iter().collect();
        hazards.sort_unstable();
        hazards.dedup();
        GridKey {
            product,
            altitude_dm: (altitude_m * 10.0).round() as i64,
            hazards,
        }
    }
}

/// Why a world has no grid at a product and altitude.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// The grid cannot be built; `origin` names the mission file. "file:
    /// message" on one line: the grid's error is a field, not a `source`,
    /// so no printer of the chain repeats it; its kind stays for the
    /// caller (a refusal over the memory budget exits 2).
    #[error("{origin}: {error}")]
    Grid { origin: String, error: GridError },
    /// The world holds no such product.
    #[error("no product {product}: the weather has {count}")]
    NoProduct { product: usize, count: usize },
    /// There is no weather to build grids from (a console without a world).
    #[error("no weather to fly the plan's levels and times in")]
    NoWeather,
}

/// Where grids come from: the mission's weather, or a test's fixture.
pub trait World: Send + Sync {
    /// Valid times of the forecast products.
    fn valid_times(&self) -> Vec<DateTime<Utc>>;

    /// The grid of the weather alone at a product and altitude, before
    /// operator hazards.
    fn weather_grid(&self, product: usize, altitude_m: f64) -> Result<Arc<PlanningGrid>, WorldError>;

    /// What the weather source says about itself, if there is one.
    fn info(&self) -> Option<SourceInfo> {
        None
    }

    /// The weather source the grids come from, if there is one (a flight
    /// shares it rather than opening the files again).
    fn source(&self) -> Option<Arc<dyn WeatherSource>> {
        None
    }

    /// The mission the grids are built for, if there is one (a test's
    /// fixture has none).
    fn mission(&self) -> Option<&Mission> {
        None
    }

    /// The grid a run plans on: the weather's at a product and altitude,
    /// with the operator's hazards (cell indices; those off the grid are
    /// ignored) closed.
    fn grid(&self, product: usize, altitude_m: f64, hazards: &[usize]) -> Result<Arc<PlanningGrid>, WorldError> {
        let base = self.weather_grid(product, altitude_m)?;
        if hazards.is_empty() {
            return Ok(base);
        }
        let mut g = (*base).clone();
        let n = g.n_cells();
        for &h in hazards.iter().filter(|&&h| h < n) {
            g.set_hazard(h, true);
        }
        Ok(Arc::new(g))
    }
}

/// Opens a mission's weather for its take-off and altitude.
pub fn open_weather(mission: &Mission) -> anyhow::Result<Arc<dyn WeatherSource>> {
    open_weather_at(mission, mission.route.takeoff, mission.route.altitude_m)
}

/// Opens a mission's weather for another take-off (the synthetic products
/// start there) and altitude (a GRIB file's levels must reach it).
pub fn open_weather_at(
    mission: &Mission,
    takeoff: DateTime<Utc>,
    altitude_m: f64,
) -> anyhow::Result<Arc<dyn WeatherSource>> {
    let origin = mission.origin();
    weather::open(
        &mission.weather,
        mission.base_dir(),
        &needs(mission, &origin, takeoff, altitude_m),
    )
}

/// Checks a mission's weather, opened for its own altitude, at another.
pub fn check_weather_at(mission: &Mission, source: &dyn WeatherSource, altitude_m: f64) -> anyhow::Result<()> {
    let origin = mission.origin();
    weather::check(
        &mission.weather,
        source,
        &needs(mission, &origin, mission.route.takeoff, altitude_m),
    )
}

fn needs<'a>(m: &Mission, origin: &'a str, takeoff: DateTime<Utc>, altitude_m: f64) -> Needs<'a> {
    let (start, dest) = m.route_points();
    Needs {
        bounds: m.grid_bounds(),
        takeoff,
        altitude_m,
        points: [start, dest],
        origin,
    }
}

/// Builds the grid of a mission at a product and altitude (the mission's
/// own altitude is ignored). `check_endpoints = false` accepts blocked
/// endpoints, for replans in flight.
pub fn build_grid(
    mission: &Mission,
    source: &dyn WeatherSource,
    product: usize,
    altitude_m: f64,
    check_endpoints: bool,
) -> Result<PlanningGrid, GridError> {
    let layout = Layout::from_mission(mission);
    PlanningGrid::check_memory(mission, &layout)?;
    let params = GridParams::at_altitude(mission, mission.route.takeoff, altitude_m);
    PlanningGrid::build(&layout, params, source, product, check_endpoints)
}

/// [`build_grid`] with checked endpoints, its error one line naming the
/// mission file.
pub fn mission_grid(
    mission: &Mission,
    source: &dyn WeatherSource,
    product: usize,
    altitude_m: f64,
) -> Result<PlanningGrid, WorldError> {
    build_grid(mission, source, product, altitude_m, true).map_err(|error| WorldError::Grid {
        origin: mission.origin(),
        error,
    })
}

/// The grids of a mission under its weather source, cached.
pub struct MissionWorld {
    mission: Mission,
    source: Arc<dyn WeatherSource>,
    cache: Mutex<HashMap<GridKey, Arc<PlanningGrid>>>,
}

impl MissionWorld {
    pub fn new(mission: Mission, source: Arc<dyn WeatherSource>) -> MissionWorld {
        MissionWorld {
            mission,
            source,
            cache: Mutex::new(HashMap::new()),
        }
    }

    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn source(&self) -> &Arc<dyn WeatherSource> {
        &self.source
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl World for MissionWorld {
    fn valid_times(&self) -> Vec<DateTime<Utc>> {
        self.source.valid_times().to_vec()
    }

    fn info(&self) -> Option<SourceInfo> {
        Some(self.source.info())
    }

    fn source(&self) -> Option<Arc<dyn WeatherSource>> {
        Some(self.source.clone())
    }

    fn mission(&self) -> Option<&Mission> {
        Some(&self.mission)
    }

    fn weather_grid(&self, product: usize, altitude_m: f64) -> Result<Arc<PlanningGrid>, WorldError> {
        let key = GridKey::new(product, altitude_m, []);
        if let Some(g) = lock(&self.cache).get(&key) {
            return Ok(g.clone());
        }
        let g = Arc::new(mission_grid(&self.mission, self.source.as_ref(), product, altitude_m)?);
        lock(&self.cache).insert(key, g.clone());
        Ok(g)
    }
}

/// A run the memory budget refuses, said as the console says it (the
/// short form of [`crate::planner::limits::OverBudget`]: what and the limit
/// first, naming the mission file).
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}", .over.short(.origin))]
pub struct MemoryRefusal {
    pub origin: String,
    pub over: crate::planner::limits::OverBudget,
}

/// What the console plans with.
#[derive(Clone)]
pub struct Engine {
    pub world: Arc<dyn World>,
    pub planners: PlannerFactory,
}

impl Engine {
    // `Engine::for_mission`, the mission's weather with the real planners
    // (2D and on the time-dependent graph), is in `crate::evolve::planners`.

    /// Refuses a run of `algo` on `grid` that `plan` would refuse for its
    /// memory (the estimate before anything is allocated; the message says
    /// which limit and how to raise it). A world without a mission is not
    /// checked.
    pub fn check_memory(&self, algo: Algorithm, grid: &PlanningGrid) -> Result<(), MemoryRefusal> {
        self.within_budget(|m, products| crate::planner::limits::check_run(algo, m, grid, products))
    }

    /// Refuses the console's comparison that `compare` would refuse for its
    /// memory, as [`Engine::check_memory`] does a run.
    pub fn check_compare_memory(
        &self,
        algorithms: &[Algorithm],
        runs: usize,
        threads: usize,
        grid: &PlanningGrid,
    ) -> Result<(), MemoryRefusal> {
        self.within_budget(|m, products| {
            crate::planner::limits::check_compare(algorithms, runs, threads, m, grid, products)
        })
    }

    /// Runs a budget check on the world's mission and the number of products
    /// a run may fly through; its refusal in the console's short form.
    fn within_budget(
        &self,
        check: impl FnOnce(&Mission, usize) -> Result<u64, crate::planner::limits::OverBudget>,
    ) -> Result<(), MemoryRefusal> {
        let Some(m) = self.world.mission() else {
            return Ok(());
        };
        let products = crate::mission::planning::product_count(m, &self.world.valid_times());
        check(m, products).map(|_| ()).map_err(|over| MemoryRefusal {
            origin: m.origin(),
            over,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_ignore_the_order_of_hazards_and_round_to_decimetres() {
        assert_eq!(
            GridKey::new(2, 6000.04, [5, 1, 3]),
            GridKey::new(2, 6000.0, [1, 3, 5, 3])
        );
        assert_ne!(GridKey::new(2, 6000.0, []), GridKey::new(2, 6000.1, []));
        assert_ne!(GridKey::new(1, 6000.0, []), GridKey::new(2, 6000.0, []));
    }

    #[test]
    fn mission_world_caches_and_closes_hazards() {
        let mut m = Mission::default();
        m.grid.resolution_deg = 1.0;
        let source = open_weather(&m).expect("synthetic");
        let w = MissionWorld::new(m, source);
        let a = w.grid(0, 6000.0, &[]).expect("grid");
        let b = w.grid(0, 6000.0, &[]).expect("grid");
        assert!(Arc::ptr_eq(&a, &b));
        let c = w.grid(0, 3000.0, &[]).expect("grid");
        assert_eq!(c.params.altitude_m, 3000.0);
        let h = w.grid(0, 6000.0, &[7, a.n_cells() + 5]).expect("grid");
        assert_eq!(h.cells[7].blocked, Some(crate::meteo::Infeasible::Hazard));
        assert_eq!(a.cells[7].blocked, b.cells[7].blocked);
        assert_ne!(a.cells[7].blocked, Some(crate::meteo::Infeasible::Hazard));
    }
}
