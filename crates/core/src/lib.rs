//! wxplan's core: meteorology-aware UAV path planning with the improved
//! intelligent water drops algorithm (IIWD), an exact optimum as its
//! yardstick, the paper's baselines, the route and the exports an autopilot
//! flies, and the flight simulation. No terminal, no command line, no async
//! runtime: the console (`wxplan-console`), the vehicle link (`wxplan-link`)
//! and the binary (`wxplan`) stand on it.
//!
//! Layers, bottom to top (`docs/architecture.md`; `tests/layers.rs` keeps
//! them): leaves (`geo`, `meteo`, `files`, `plain`) -> `mission` -> `weather`
//! -> `grid` -> `planner`, `smooth` -> `world` -> `evolve` -> services
//! (`route`, `report`, `export`, `compare`, `sweep`, `shard`, `flight`).
//!
//! ```text
//! mission (TOML) --> weather::open(spec, needs) --> WeatherSource (synthetic | GRIB2)
//!                                                    | column per point, reissued(t)
//!                                                    v
//!      geo (sphere, plane) --> meteo indices --> PlanningGrid::build(layout, params, source, product)
//!                                                    |
//!                     world: World::grid(product, altitude, hazards), Engine { world, planners }
//!                                                    |
//!                 planners (iiwd, optimal, aco, ga, qlearn) --> Outcome --> smoothing, report
//!                 evolve: the time-dependent graph (4D, 3D) and its planners
//!                                                    |
//!                 flight: forecasts reissued in time, potential field on geo::plane
//! ```

pub mod compare;
pub mod deadline;
pub mod engine;
pub mod evolve;
pub mod export;
pub mod files;
pub mod flight;
pub mod geo;
pub mod grid;
pub mod journal;
pub mod meteo;
pub mod mission;
pub mod plain;
pub mod planner;
pub mod report;
pub mod route;
pub mod shard;
pub mod smooth;
pub mod sweep;
pub mod weather;
pub mod world;
