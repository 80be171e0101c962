//! The comparison table (`c`): every algorithm on the current grid over a
//! few seeds, against the exact optimum, computed by a worker off the UI
//! thread. One table is kept, for the grid it was computed on: opening it
//! again on the same grid shows it at once; on another grid (a hazard, a
//! forecast, a level) it is computed anew.

use std::sync::Arc;

use super::{Action, App, Effect, GridKey, Mode};
use wxplan_core::compare::CompareReport;

/// Runs per algorithm of the console's comparison.
pub const COMPARE_RUNS: usize = 5;

#[derive(Debug, Clone, PartialEq)]
pub enum CompareState {
    /// Nothing asked yet.
    Idle,
    /// Runs done so far out of all.
    Computing {
        done: usize,
        total: usize,
    },
    Done(Arc<CompareReport>),
    Failed(String),
}

/// The comparison of one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareTable {
    pub key: Option<GridKey>,
    pub state: CompareState,
}

impl Default for CompareTable {
    fn default() -> Self {
        CompareTable {
            key: None,
            state: CompareState::Idle,
        }
    }
}

/// `c`: opens the table, starting the comparison when this grid has none.
pub fn open(app: &mut App) -> Vec<Effect> {
    let (Some(grid), Some(key)) = (app.grid.clone(), app.run.grid_key.clone()) else {
        app.message = Some("no grid yet".into());
        return vec![];
    };
    app.mode = Mode::Compare;
    let fresh = app.compare.key.as_ref() == Some(&key) && !matches!(app.compare.state, CompareState::Failed(_));
    if fresh {
        return vec![];
    }
    app.compare = CompareTable {
        key: Some(key.clone()),
        state: CompareState::Computing { done: 0, total: 0 },
    };
    vec![Effect::StartCompare {
        key,
        grid,
        runs: COMPARE_RUNS,
    }]
}

/// A worker's report on the comparison of `key`; stale ones are dropped.
pub fn on_action(app: &mut App, action: Action) {
    let current = |k: &GridKey| app.compare.key.as_ref() == Some(k);
    match action {
        Action::CompareProgress { key, done, total } if current(&key) => {
            if matches!(app.compare.state, CompareState::Computing { .. }) {
                app.compare.state = CompareState::Computing { done, total };
            }
        }
        Action::CompareDone { key, report } if current(&key) => {
            app.compare.state = CompareState::Done(Arc::new(*report));
        }
        Action::CompareFailed { key, message } if current(&key) => {
            app.compare.state = CompareState::Failed(message);
        }
        _ => {}
    }
}
