//! wxplan: meteorology-aware UAV path planning with the improved intelligent
//! water drops algorithm (IIWD), an exact optimum as its yardstick.
//!
//! A workspace of crates (`docs/architecture.md`): `wxplan-core` (weather,
//! grid, planners, route, exports, flight; no terminal, command line or
//! async runtime), `wxplan-link` (MAVLink on tokio), `wxplan-console` (the
//! ratatui console) and this one, the binary's command line (`cli`). The
//! library re-exports them, so `wxplan::grid`, `wxplan::link` and
//! `wxplan::tui` name the same items wherever they live.

pub use wxplan_console::{app, lesson, tui, ui};
pub use wxplan_core::*;
pub use wxplan_link as link;

pub mod cli;
