//! Reducer tests: keys through the keymap into `update`, asserting on state
//! and effects. No threads, no terminal.

mod fly;
mod link;

use std::sync::Arc;

use chrono::{Duration, Utc};

use super::keys::{Key, KeyCode};
use super::*;
use wxplan_core::grid::{Cell, Evaluation, GridParams, PlanningGrid};
use wxplan_core::meteo::{RiskReading, WindModel};
use wxplan_core::planner::{Fates, Found, Outcome, Status};

fn grid() -> Arc<PlanningGrid> {
    let (rows, cols) = (6, 8);
    let lat: Vec<f64> = (0..rows).map(|r| 30.0 + 0.5 * r as f64).collect();
    let lon: Vec<f64> = (0..cols).map(|c| 100.0 + 0.5 * c as f64).collect();
    let cells = vec![Cell::from_fields(-20.0, 40.0, 10.0, 0.0, 470.0, 5.0, RiskReading::Fraction); rows * cols];
    let params = GridParams {
        altitude_m: 6000.0,
        valid_time: Utc::now(),
        airspeed_kmh: 120.0,
        p_min_km: 10.0,
        phi_max_deg: 45.0,
        l_max_km: 4000.0,
        moves: 8,
        exempt_endpoints: false,
        wind_model: WindModel::Paper,
        risk_reading: RiskReading::Fraction,
    };
    match PlanningGrid::new(lat, lon, cells, params, (1, 1), (4, 6)) {
        Ok(g) => Arc::new(g),
        Err(e) => panic!("{e}"),
    }
}

fn app() -> (App, Vec<Effect>) {
    let t0 = wxplan_core::mission::default_takeoff();
    let times = (0..4).map(|i| t0 + Duration::hours(3 * i)).collect();
    App::new(Mission::default(), times, 42, 1000.0)
}

/// An app whose first run has built its grid.
fn ready() -> App {
    let (mut a, _) = app();
    let id = a.run.id;
    update(
        &mut a,
        Action::GridReady {
            run_id: id,
            grid: grid(),
        },
    );
    a
}

/// Presses keys by name through the default keymap; returns all effects.
fn press(a: &mut App, keys: &str) -> Vec<Effect> {
    let km = Keymap::default();
    let mut out = Vec::new();
    for k in keys.split_whitespace() {
        let key = Key::parse(k).unwrap_or_else(|e| panic!("{e}"));
        if let Some(act) = km.lookup(a.mode, key) {
            out.extend(update(a, act.into()));
        }
    }
    out
}

fn snapshot(run_id: u64, iteration: usize, path: Vec<usize>) -> Snapshot {
    Snapshot {
        run_id,
        iteration,
        total: 500,
        best: Some(Found {
            timing: None,
            path,
            eval: Evaluation::default(),
            iteration,
        }),
        history: vec![f64::NAN; iteration],
        fates: Fates::default(),
        distinct: 1,
        soil: None,
        drops: None,
        ips: Some(10.0),
    }
}

fn started(effects: &[Effect]) -> Vec<&RunRequest> {
    effects
        .iter()
        .filter_map(|e| match e {
            Effect::StartRun(r) => Some(r),
            _ => None,
        })
        .collect()
}

#[test]
fn the_first_run_starts_at_take_off_with_the_seed() {
    let (a, fx) = app();
    let runs = started(&fx);
    assert_eq!(runs.len(), 1);
    assert_eq!(runs[0].run_id, a.run.id);
    assert_eq!(runs[0].seed, 42);
    assert_eq!(runs[0].product, 0);
    assert_eq!(runs[0].altitude_m, 6000.0);
    assert!(!runs[0].paused);
    assert_eq!(a.run_label(), "running");
}

#[test]
fn grid_ready_puts_the_cursor_on_the_start_and_asks_for_the_optimum() {
    let (mut a, _) = app();
    let id = a.run.id;
    let fx = update(
        &mut a,
        Action::GridReady {
            run_id: id,
            grid: grid(),
        },
    );
    assert_eq!(a.cursor, Some((1, 1)));
    assert!(matches!(fx.as_slice(), [Effect::StartOptimum { .. }]));
    assert_eq!(a.optimum.state, OptimumState::Computing);
    // A grid of an older run is ignored.
    let fx = update(
        &mut a,
        Action::GridReady {
            run_id: id + 7,
            grid: grid(),
        },
    );
    assert!(fx.is_empty());
}

#[test]
fn cursor_keys_move_north_up_and_stop_at_the_edges() {
    let mut a = ready();
    press(&mut a, "k k right right right");
    assert_eq!(a.cursor, Some((3, 4)));
    press(&mut a, "h j");
    assert_eq!(a.cursor, Some((2, 3)));
    press(&mut a, "k k k k k k k k left left left left left left left left");
    assert_eq!(a.cursor, Some((5, 0)));
    press(&mut a, "down down down down down down down down down");
    assert_eq!(a.cursor, Some((0, 0)));
}

#[test]
fn layer_optimum_inspector_and_help_toggle() {
    let mut a = ready();
    let mut seen = vec![a.layer];
    for _ in 0..6 {
        press(&mut a, "m");
        seen.push(a.layer);
    }
    assert_eq!(
        seen,
        vec![
            Layer::Risk,
            Layer::Icing,
            Layer::Dor,
            Layer::Wind,
            Layer::Soil,
            Layer::Drops,
            Layer::Risk
        ]
    );
    assert!(a.show_optimum);
    press(&mut a, "o");
    assert!(!a.show_optimum);
    press(&mut a, "i");
    assert!(a.inspector);
    press(&mut a, "?");
    assert_eq!(a.mode, Mode::Help);
    // Keys do nothing under the help overlay but close it.
    let before = a.cursor;
    assert!(press(&mut a, "x k l").is_empty());
    assert_eq!((a.cursor, a.layer), (before, Layer::Risk));
    press(&mut a, "esc");
    assert_eq!(a.mode, Mode::Normal);
    assert!(!a.quit);
}

#[test]
fn pause_step_and_rate_go_to_the_worker() {
    let mut a = ready();
    let fx = press(&mut a, "n");
    assert!(fx.is_empty());
    assert!(a.message.as_deref().is_some_and(|m| m.contains("while paused")));
    let fx = press(&mut a, "space");
    assert!(matches!(fx.as_slice(), [Effect::SetPaused(true)]));
    assert_eq!(a.run_label(), "paused");
    assert!(matches!(press(&mut a, "n").as_slice(), [Effect::Step]));
    assert_eq!(a.message, None);
    assert!(matches!(press(&mut a, "space").as_slice(), [Effect::SetPaused(false)]));
    // Slower from no cap goes to the highest cap, then down to 1/s and stays.
    assert!(matches!(press(&mut a, "[").as_slice(), [Effect::SetRate(Some(200.0))]));
    press(&mut a, "[ [ [ [ [ [ [ [ [");
    assert_eq!(a.rate_cap(), Some(1.0));
    assert!(matches!(press(&mut a, "]").as_slice(), [Effect::SetRate(Some(2.0))]));
    // 5, 10, 20, 50, 100, 200, then no cap.
    press(&mut a, "] ] ] ] ] ]");
    assert_eq!(a.rate_cap(), Some(200.0));
    press(&mut a, "]");
    assert_eq!(a.rate_cap(), None);
}

#[test]
fn hazard_toggles_and_replans_with_a_new_run_id() {
    let mut a = ready();
    press(&mut a, "space");
    let old = a.run.id;
    press(&mut a, "k right");
    let fx = press(&mut a, "x");
    let runs = started(&fx);
    assert_eq!(runs.len(), 1);
    let idx = 2 * 8 + 2;
    assert_eq!(runs[0].hazards, vec![idx]);
    assert!(runs[0].run_id > old);
    assert_eq!(a.run.id, runs[0].run_id);
    assert!(!a.paused, "a replan runs");
    assert_eq!(a.run_label(), "replanning");
    assert_eq!(
        a.run.reason,
        RunReason::Hazard {
            row: 2,
            col: 2,
            on: true
        }
    );
    let fx = press(&mut a, "x");
    assert_eq!(started(&fx)[0].hazards, Vec::<usize>::new());
    // Not on the start or the destination.
    press(&mut a, "left down");
    assert_eq!(a.cursor, Some((1, 1)));
    assert!(press(&mut a, "x").is_empty());
    assert!(a.message.as_deref().is_some_and(|m| m.contains("cannot be hazards")));
}

#[test]
fn a_stale_snapshot_after_a_replan_is_ignored() {
    let mut a = ready();
    let first = a.run.id;
    update(&mut a, Action::Progress(Box::new(snapshot(first, 3, vec![9, 10, 11]))));
    assert_eq!(a.run.iteration, 3);
    assert_eq!(a.run.best.as_ref().map(|b| b.path.clone()), Some(vec![9, 10, 11]));
    press(&mut a, "k right x");
    let second = a.run.id;
    assert_ne!(first, second);
    // The new run starts empty.
    assert_eq!((a.run.iteration, a.run.best.is_none()), (0, true));
    // The old run's late snapshot, finish and failure change nothing.
    update(&mut a, Action::Progress(Box::new(snapshot(first, 4, vec![1, 2]))));
    update(
        &mut a,
        Action::Finished {
            run_id: first,
            outcome: Box::new(outcome(Some(vec![1, 2]))),
        },
    );
    update(
        &mut a,
        Action::Failed {
            run_id: first,
            message: "old".into(),
        },
    );
    assert_eq!(a.run.iteration, 0);
    assert!(a.run.best.is_none());
    assert_eq!(a.run.state, RunState::Running);
    // The new run's snapshot lands.
    update(&mut a, Action::Progress(Box::new(snapshot(second, 2, vec![5, 6]))));
    assert_eq!(a.run.iteration, 2);
    assert_eq!(a.run.ips, Some(10.0));
}

fn outcome(path: Option<Vec<usize>>) -> Outcome {
    Outcome {
        algorithm: "optimal",
        variant: "v".into(),
        best: path.map(|p| Found {
            timing: None,
            path: p,
            eval: Evaluation::default(),
            iteration: 0,
        }),
        status: Status::Done,
        iterations: 9,
        last_fates: Fates::default(),
        work: 0,
        proven_optimal: true,
    }
}

#[test]
fn finish_and_optimum_results_land_only_for_their_run_and_grid() {
    let mut a = ready();
    let id = a.run.id;
    let key = a.run.grid_key.clone().expect("key");
    let mut other = key.clone();
    other.product = 3;
    update(
        &mut a,
        Action::OptimumDone {
            key: other,
            outcome: Box::new(outcome(Some(vec![1]))),
        },
    );
    assert_eq!(a.optimum.state, OptimumState::Computing);
    update(
        &mut a,
        Action::OptimumDone {
            key,
            outcome: Box::new(outcome(Some(vec![9, 17, 25]))),
        },
    );
    assert_eq!(a.optimum_found().map(|f| f.path.clone()), Some(vec![9, 17, 25]));
    update(
        &mut a,
        Action::Finished {
            run_id: id,
            outcome: Box::new(outcome(Some(vec![9, 18, 25]))),
        },
    );
    assert_eq!(a.run.state, RunState::Done(Status::Done));
    assert_eq!(a.run.iteration, 9);
    assert_eq!(a.run.variant.as_deref(), Some("v"));
    assert_eq!(a.run_label(), "done");
    // Space on a finished run explains itself.
    assert!(press(&mut a, "space").is_empty());
    assert!(a.message.is_some());
    // A late snapshot of a finished run does not undo it.
    update(&mut a, Action::Progress(Box::new(snapshot(id, 3, vec![1]))));
    assert_eq!(a.run.iteration, 9);
}

#[test]
fn forecast_level_restart_and_algorithm_keys() {
    let mut a = ready();
    let fx = press(&mut a, "f f");
    assert_eq!(a.product, 2);
    assert_eq!(started(&fx).len(), 2);
    assert_eq!(a.lead_hours(), Some(6));
    press(&mut a, "f f");
    assert_eq!(a.product, 3);
    let t3 = (wxplan_core::mission::default_takeoff() + Duration::hours(9)).format("%Y-%m-%d %H:%MZ");
    assert_eq!(
        a.message.as_deref(),
        Some(format!("this is the last forecast product (valid {t3}, 4 of 4)").as_str())
    );
    press(&mut a, "F F F F F");
    assert_eq!(a.product, 0);
    let fx = press(&mut a, "+");
    assert_eq!(started(&fx)[0].altitude_m, 7000.0);
    press(&mut a, "- - -");
    assert_eq!(a.altitude_m, 4000.0);
    assert_eq!(a.run.reason, RunReason::Level);
    let fx = press(&mut a, "r");
    assert_eq!(started(&fx)[0].seed, 43);
    assert_eq!(a.run.seed, 43);
    let fx = press(&mut a, "a");
    assert_eq!(started(&fx)[0].algorithm, Algorithm::Optimal);
    // Every algorithm in turn, then IIWD again.
    for want in &Algorithm::ALL[2..] {
        let fx = press(&mut a, "a");
        assert_eq!(started(&fx)[0].algorithm, *want);
    }
    press(&mut a, "a");
    assert_eq!(a.algorithm, Algorithm::Iiwd);
    let fx = press(&mut a, "e");
    assert!(matches!(fx.as_slice(), [Effect::Export]));
    update(&mut a, Action::Exported(Ok("x.txt".into())));
    assert_eq!(a.message.as_deref(), Some("screen written to x.txt"));
}

#[test]
fn quit_keys() {
    for k in ["q", "ctrl+c"] {
        let mut a = ready();
        let fx = press(&mut a, k);
        assert!(a.quit, "{k}");
        assert!(matches!(fx.as_slice(), [Effect::Quit]));
    }
    let mut a = ready();
    press(&mut a, "?");
    let km = Keymap::default();
    let act = km.lookup(a.mode, Key::ctrl('c')).map(Action::from);
    assert!(matches!(act, Some(Action::QuitNow)));
    assert_eq!(km.lookup(a.mode, Key::plain(KeyCode::Left)), None);
}

/// The screen as text at `w` x `h`.
fn text_of(a: &App, w: u16, h: u16) -> String {
    let theme = crate::ui::Theme::default();
    crate::ui::buffer_text(&crate::ui::render_to_buffer(a, &Keymap::default(), &theme, w, h))
}

#[test]
fn esc_never_quits_and_q_in_an_overlay_closes_it() {
    let mut a = ready();
    press(&mut a, "esc");
    assert!(!a.quit);
    press(&mut a, "? ? esc");
    assert!(!a.quit);
    press(&mut a, "? q");
    assert!(!a.quit);
    assert_eq!(a.mode, Mode::Normal);
    press(&mut a, "? esc");
    assert_eq!(a.mode, Mode::Normal);
    assert!(!a.quit);
}

#[test]
fn a_failed_replan_shows_no_stale_optimum_and_no_stale_grid() {
    let mut a = ready();
    let key = a.run.grid_key.clone().expect("key");
    update(
        &mut a,
        Action::OptimumDone {
            key,
            outcome: Box::new(outcome(Some(vec![9, 17, 25]))),
        },
    );
    assert!(text_of(&a, 100, 30).contains("proven"));
    press(&mut a, "+");
    // While the new level's grid builds, the old optimum is not shown.
    assert!(!text_of(&a, 100, 30).contains("proven"));
    let id = a.run.id;
    update(
        &mut a,
        Action::Failed {
            run_id: id,
            message: "no weather data at 7000 m".into(),
        },
    );
    let t = text_of(&a, 100, 30);
    assert!(!t.contains("proven"), "{t}");
    assert!(a.map_grid().is_none(), "the 6000 m grid is not the grid in force");
    assert!(t.contains("no weather data at 7000 m"), "{t}");
}

#[test]
fn rate_keys_and_o_say_what_they_did_and_the_status_keeps_the_cap() {
    let mut a = ready();
    press(&mut a, "]");
    assert_eq!(a.message.as_deref(), Some("already at full speed: no cap ([ sets one)"));
    press(&mut a, "[");
    assert_eq!(a.rate_cap(), Some(200.0));
    assert!(a.message.as_deref().is_some_and(|m| m.contains("capped at 200/s")));
    press(&mut a, "]");
    assert_eq!(a.rate_cap(), None);
    assert!(a.message.as_deref().is_some_and(|m| m.contains("no cap")));
    press(&mut a, "[ [ [ [ [ [ [ [");
    assert_eq!(a.rate_cap(), Some(1.0));
    press(&mut a, "[");
    assert!(a.message.as_deref().is_some_and(|m| m.contains("slowest")));
    press(&mut a, "o");
    assert_eq!(a.message.as_deref(), Some("optimum's path hidden (o shows it)"));
    press(&mut a, "o");
    assert_eq!(a.message.as_deref(), Some("optimum's path shown"));
    press(&mut a, "F");
    assert!(
        a.message
            .as_deref()
            .is_some_and(|m| m.contains("first forecast product"))
    );
    // The cap is never cut off the status line, however long the rest.
    press(&mut a, "] ] ] ] ] ] ] space");
    assert_eq!(a.rate_cap(), Some(200.0));
    a.mission.name = "a mission with a rather long name indeed".into();
    a.source = Some(wxplan_core::weather::SourceInfo {
        kind: "synthetic".into(),
        description: "synthetic weather, seed 7, fronts and jets".into(),
        reference_time: a.valid_times.first().copied(),
    });
    for w in [60, 80, 120] {
        let t = text_of(&a, w, 24);
        let status = t.lines().nth(22).unwrap_or_default();
        assert!(status.contains("paused (cap 200/s)"), "{w}: {status}");
    }
}

#[test]
fn the_variant_label_does_not_change_when_the_run_ends() {
    let mut a = ready();
    let before = crate::ui::metrics::variant(&a);
    let id = a.run.id;
    let mut o = outcome(Some(vec![9, 17, 25]));
    o.variant = wxplan_core::planner::iiwd::Iiwd::new(a.mission.iiwd.clone()).variant();
    update(
        &mut a,
        Action::Finished {
            run_id: id,
            outcome: Box::new(o),
        },
    );
    assert_eq!(crate::ui::metrics::variant(&a), before);
}

#[test]
fn the_optimal_algorithm_fills_the_optimum_itself() {
    let mut a = ready();
    press(&mut a, "a");
    let id = a.run.id;
    let fx = update(
        &mut a,
        Action::GridReady {
            run_id: id,
            grid: grid(),
        },
    );
    // Same grid as before: the optimum already asked for is kept.
    assert!(fx.is_empty());
    press(&mut a, "f");
    let id = a.run.id;
    let fx = update(
        &mut a,
        Action::GridReady {
            run_id: id,
            grid: grid(),
        },
    );
    assert!(fx.is_empty(), "the optimal run is its own optimum");
    update(
        &mut a,
        Action::Finished {
            run_id: id,
            outcome: Box::new(outcome(Some(vec![9, 17]))),
        },
    );
    assert_eq!(a.optimum_found().map(|f| f.path.len()), Some(2));
}

/// `t` / `T` on a 4D plan: the map's product steps through those the best
/// path flies through, the view's grid lands only for its key, and a
/// frozen plan's `t` asks for nothing.
#[test]
fn t_steps_the_map_through_the_flown_products_and_drops_stale_grids() {
    // Frozen: one product, nothing asked.
    let mut a = ready();
    assert!(press(&mut a, "t").is_empty());
    assert!(
        a.message
            .as_deref()
            .is_some_and(|m| m.contains("the plan is frozen: one product"))
    );
    assert!(a.time_view.is_none());
    // Evolving, four products 3 h apart from take-off.
    let t0 = wxplan_core::mission::default_takeoff();
    let times = (0..4).map(|i| t0 + Duration::hours(3 * i)).collect();
    let mut m = Mission::default();
    m.planning.weather = wxplan_core::evolve::WeatherMode::Evolving;
    let (mut a, _) = App::new(m, times, 42, 1000.0);
    let id = a.run.id;
    update(
        &mut a,
        Action::GridReady {
            run_id: id,
            grid: grid(),
        },
    );
    // No plan yet: nothing to step through.
    assert!(press(&mut a, "t").is_empty());
    let mut s = snapshot(id, 3, vec![9, 10, 11, 12]);
    let times_h = [0.0, 1.5, 3.5, 4.5];
    if let Some(b) = s.best.as_mut() {
        b.timing = Some(
            b.path
                .iter()
                .zip(times_h)
                .map(|(&cell, t_h)| wxplan_core::evolve::Point4 { cell, level: 0, t_h })
                .collect(),
        );
    }
    update(&mut a, Action::Progress(Box::new(s)));
    // Bands: 0 h and 1.5 h in the first product, 3.5 h and 4.5 h in the second.
    let bands = a.run.best.as_ref().and_then(|b| a.arrival_bands(b));
    assert_eq!(bands, Some(vec![(9, 0), (10, 0), (11, 1), (12, 1)]));
    let load = |fx: &[Effect]| match fx {
        [Effect::LoadView(k)] => Some(k.clone()),
        _ => None,
    };
    let k1 = load(&press(&mut a, "t")).expect("asks for the 03 h grid");
    assert_eq!(k1.product, 1);
    // Its grid is not there yet: the map keeps the run's.
    assert!(
        a.map_grid()
            .is_some_and(|g| Arc::ptr_eq(g, a.grid.as_ref().expect("grid")))
    );
    // A grid for another key is dropped.
    let other = grid();
    let stale = GridKey::new(3, 6000.0, []);
    update(
        &mut a,
        Action::ViewReady {
            key: stale,
            grid: Ok(other.clone()),
        },
    );
    assert!(a.time_view.as_ref().is_some_and(|v| v.grid.is_none()));
    update(
        &mut a,
        Action::ViewReady {
            key: k1.clone(),
            grid: Ok(other.clone()),
        },
    );
    assert!(a.map_grid().is_some_and(|g| Arc::ptr_eq(g, &other)));
    // The flight ends at 4.5 h: the 06 h product is the last it touches.
    let k2 = load(&press(&mut a, "t")).expect("asks for the 06 h grid");
    assert_eq!(k2.product, 2);
    assert!(press(&mut a, "t").is_empty());
    assert!(
        a.message
            .as_deref()
            .is_some_and(|m| m.contains("the last product the plan uses (3 of 3)"))
    );
    // A failed grid says why and shows the run's again.
    update(
        &mut a,
        Action::ViewReady {
            key: k2,
            grid: Err("no data".into()),
        },
    );
    assert!(a.time_view.is_none());
    assert!(a.message.as_deref().is_some_and(|m| m.contains("no data")));
    assert!(press(&mut a, "T").is_empty(), "at take-off's product already");
}
