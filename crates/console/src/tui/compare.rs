//! The comparison worker behind the console's `c` table: every algorithm on
//! the current grid over a few seeds, on a rayon pool off the UI thread,
//! cancelled when a newer comparison replaces it.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::Sender;

use super::Msg;
use super::job::{Job, spawn};
use crate::app::{Action, GridKey};
use wxplan_core::compare::{self, CompareOptions};
use wxplan_core::grid::PlanningGrid;
use wxplan_core::world::Engine;

/// Starts the comparison of `grid`; progress and the table arrive as actions.
pub fn spawn_compare(
    key: GridKey,
    grid: Arc<PlanningGrid>,
    runs: usize,
    mission: String,
    engine: &Engine,
    tx: Sender<Msg>,
) -> Job<()> {
    let job = Job::new(0, ());
    let cancel = job.cancel.clone();
    let engine = engine.clone();
    let (k2, tx2) = (key.clone(), tx.clone());
    spawn(
        "compare",
        &job.gate,
        move || {
            let opts = CompareOptions {
                runs,
                ..CompareOptions::default()
            };
            if let Err(e) = engine.check_compare_memory(&opts.algorithms, opts.runs, opts.threads, &grid) {
                let message = e.to_string();
                let _ = tx.send(Msg::Action(Action::CompareFailed { key, message }));
                return;
            }
            let progress = {
                let (key, tx) = (key.clone(), tx.clone());
                move |done: usize, total: usize| {
                    let _ = tx.send(Msg::Action(Action::CompareProgress {
                        key: key.clone(),
                        done,
                        total,
                    }));
                }
            };
            let factory = |a| (engine.planners)(a);
            let r = compare::compare(&mission, &grid, &factory, &opts, Some(&cancel), Some(&progress));
            if cancel.load(Ordering::Relaxed) {
                return;
            }
            let _ = tx.send(Msg::Action(match r {
                Ok(report) => Action::CompareDone {
                    key,
                    report: Box::new(report),
                },
                Err(e) => Action::CompareFailed {
                    key,
                    message: e.to_string(),
                },
            }));
        },
        move |m| {
            let _ = tx2.send(Msg::Action(Action::CompareFailed {
                key: k2.clone(),
                message: format!("the comparison panicked: {m}"),
            }));
        },
    );
    job
}
