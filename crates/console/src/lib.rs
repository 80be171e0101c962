//! wxplan's console: `app` (one state, one reducer over explicit actions,
//! no I/O), `ui` (pure views of the state) and `tui` (the terminal, the
//! worker threads, key scripts), over the core and the vehicle link.

pub mod app;
pub mod tui;
pub mod ui;
