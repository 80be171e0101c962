//! The console's comparison table (`c`) on the test fixture: computed by a
//! worker, shown as an overlay, kept for its grid, recomputed on another,
//! and closed by its own keys. The fixture's planners (tests/common) make
//! every number on the screen deterministic.

mod common;

use std::sync::Arc;

use common::{fixture_runtime, run_script};
use wxplan::app::Mode;
use wxplan::app::compare::{COMPARE_RUNS, CompareState};
use wxplan::planner::Algorithm;

#[test]
fn compare_snapshots() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = fixture_runtime(20, 30, (w, h), false);
        let text = run_script(&mut rt, "wait-iter 3\nc\n");
        assert_eq!(rt.app.mode, Mode::Compare);
        let CompareState::Done(report) = &rt.app.compare.state else {
            panic!("not done: {:?}", rt.app.compare.state);
        };
        assert_eq!(report.runs, COMPARE_RUNS);
        assert_eq!(report.algorithms.len(), 6);
        // Every row ran every seed; the fixture's heuristics reach the
        // optimum at their last iteration, so every gap is 0.
        for row in &report.algorithms {
            assert_eq!(row.feasible_runs, COMPARE_RUNS, "{}", row.algorithm);
            assert!(row.gap_to_optimum.max.is_some_and(|g| g.abs() < 1e-12), "{row:?}");
        }
        assert!(text.contains("compare: 5 runs per algorithm"), "{text}");
        assert!(text.contains("qlearn-time") && text.contains("optimum:"), "{text}");
        insta::assert_snapshot!(format!("fixture_compare_{w}x{h}"), text);
    }
}

#[test]
fn the_table_is_kept_for_its_grid_and_recomputed_on_another() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    run_script(&mut rt, "wait-iter 3\nc\n");
    let CompareState::Done(first) = rt.app.compare.state.clone() else {
        panic!("not done");
    };
    // Other keys do nothing while the table is open; `c` closes it.
    run_script(&mut rt, "a\nm\n");
    assert_eq!(rt.app.algorithm, Algorithm::Iiwd);
    assert_eq!(rt.app.mode, Mode::Compare);
    run_script(&mut rt, "c\n");
    assert_eq!(rt.app.mode, Mode::Normal);
    // Open again on the same grid: the same table, not a new computation.
    run_script(&mut rt, "c\n");
    let CompareState::Done(again) = rt.app.compare.state.clone() else {
        panic!("not done");
    };
    assert!(Arc::ptr_eq(&first, &again));
    // esc closes it too (it does not quit); a hazard makes a new grid, and
    // `c` compares on that one.
    run_script(&mut rt, "esc\n");
    assert!(!rt.app.quit && rt.app.mode == Mode::Normal);
    run_script(&mut rt, "k\nk\nk\nright\nright\nx\nwait-iter 3\nc\n");
    let CompareState::Done(third) = rt.app.compare.state.clone() else {
        panic!("not done");
    };
    assert!(!Arc::ptr_eq(&first, &third));
    assert_eq!(rt.app.compare.key, rt.app.run.grid_key);
    assert_eq!(rt.app.compare.key.as_ref().map(|k| k.hazards.len()), Some(1));
}
