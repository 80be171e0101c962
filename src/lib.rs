//! wxplan: meteorology-aware UAV path planning with the improved intelligent
//! water drops algorithm (IIWD), an exact optimum as its yardstick.
//!
//! The core (`weather`, `meteo`, `grid`, `planner`, `smooth`) has no terminal
//! or async dependency; data flows one way, from weather to plans:
//!
//! ```text
//! weather source -> Column per point -> meteo indices -> PlanningGrid
//!                -> planners (iiwd, optimal) -> Outcome -> smoothing
//! ```

pub mod app;
pub mod cli;
pub mod compare;
pub mod export;
pub mod files;
pub mod flight;
pub mod geo;
pub mod grid;
pub mod meteo;
pub mod mission;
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
