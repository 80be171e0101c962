//! wxplan's console: `app` (one state, one reducer over explicit actions,
//! no I/O), `ui` (pure views of the state), `tui` (the terminal, the
//! worker threads, key scripts) and `lesson` (lessons: steps of state,
//! text and checked claims, on a console), over the core and the vehicle
//! link.

pub mod app;
pub mod lesson;
pub mod tui;
pub mod ui;
