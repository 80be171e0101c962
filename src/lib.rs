//! wxplan: meteorology-aware UAV path planning with the improved intelligent
//! water drops algorithm (IIWD), an exact optimum as its yardstick.
//!
//! The core (`geo`, `weather`, `meteo`, `grid`, `world`, `planner`,
//! `flight`, `smooth`) has no terminal or async dependency; data flows one
//! way, from weather to plans:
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
//!                                                    |
//!                 flight: forecasts reissued in time, potential field on geo::plane
//! ```
//!
//! `app`, `ui` and `tui` are the console on top; `cli` the command line.

pub mod app;
pub mod cli;
pub mod compare;
pub mod engine;
pub mod evolve;
pub mod export;
pub mod files;
pub mod flight;
pub mod geo;
pub mod grid;
pub mod link;
pub mod meteo;
pub mod mission;
pub mod plain;
pub mod planner;
pub mod report;
pub mod route;
pub mod shard;
pub mod smooth;
pub mod sweep;
pub mod tui;
pub mod ui;
pub mod weather;
pub mod world;
