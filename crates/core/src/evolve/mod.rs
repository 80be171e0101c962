//! Planning on the weather as it evolves along the flight (4D), and on a
//! choice of flight levels (3D).
//!
//! Every plan today assumes the weather frozen at take-off; a 13-17 hour
//! flight crosses four to six forecast valid times. This module builds the
//! time-dependent planning graph of a mission ([`TimeGraph`]: products in
//! time, flight levels, exact travel times and feasibility windows),
//! evaluates paths on it ([`path`]) and drives the exact optimum
//! ([`crate::evolve::optimal4d`]) over the forecast horizon ([`build`]).
//!
//! ```text
//! Mission [planning] weather, [route] levels_m
//!   -> products k0..K (valid times T_k, hours after take-off)
//!   -> World grids per (product, level) -> TimeGraph
//!   -> optimal4d::solve -> Plan4 (cell, level, t_h per point)
//! ```

pub mod aco;
pub mod build;
pub mod ga;
pub mod graph;
pub mod iiwd;
pub mod moves;
pub mod optimal4d;
pub mod path;
pub mod planners;

pub use crate::mission::planning::{PlanningParams, WeatherMode, active, levels};
pub use graph::{GraphSpec, TimeGraph};
pub use path::{Eval4, Plan4, Point4, evaluate};
