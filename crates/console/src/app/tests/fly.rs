//! Reducer tests of fly mode: its keys through the keymap into `update`,
//! flight snapshots as actions, asserting on state and effects.

use std::sync::Arc;

use chrono::{Duration, Utc};

use crate::app::fly::{CORE_FRACTION, DEFAULT_RADIUS, DEFAULT_SPEED, HAZARD_RADII_KM, SPEEDS_H_PER_S};
use crate::app::keys::Key;
use crate::app::*;
use wxplan_core::flight::{End, FlightReport, FlownMetrics, Forces, Hazard, Mode as FlightMode};
use wxplan_core::geo::Vec2;
use wxplan_core::grid::{Cell, GridParams, PlanningGrid, haversine_km};
use wxplan_core::meteo::{RiskReading, WindModel};

/// 12 x 16 cells at 0.5 degrees from (30N, 100E); start (1, 1), destination (10, 14).
fn grid() -> Arc<PlanningGrid> {
    let (rows, cols) = (12, 16);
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
    match PlanningGrid::new(lat, lon, cells, params, (1, 1), (10, 14)) {
        Ok(g) => Arc::new(g),
        Err(e) => panic!("{e}"),
    }
}

/// An app whose first run has built its grid, cursor on the start.
fn ready() -> App {
    let t0 = wxplan_core::mission::default_takeoff();
    let times = (0..4).map(|i| t0 + Duration::hours(3 * i)).collect();
    let (mut a, _) = App::new(Mission::default(), times, 42, 1000.0);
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

fn flight_id(a: &App) -> u64 {
    a.fly.as_ref().expect("a flight").id
}

/// A snapshot of flight `run_id` with the UAV at `cell` at `t_h`.
fn snap(run_id: u64, t_h: f64, cell: usize, end: Option<End>) -> Box<FlightSnapshot> {
    let g = grid();
    Box::new(FlightSnapshot {
        run_id,
        steps: 3,
        t_h,
        mode: FlightMode::Plan,
        cell,
        cells: vec![g.start, cell],
        remaining: vec![cell, g.dest],
        plans: vec![(0.0, vec![g.start, cell, g.dest])],
        forces: None,
        hazards: vec![],
        grid: g,
        reference_time: None,
        report: FlightReport {
            reached: end == Some(End::Reached),
            track: vec![],
            replans: vec![],
            hazards: vec![],
            metrics: FlownMetrics::default(),
            blocked_steps: 0,
            ended: String::new(),
        },
        end,
    })
}

fn flight_cmds(fx: &[Effect]) -> Vec<(u64, FlyCmd)> {
    fx.iter()
        .filter_map(|e| match e {
            Effect::Flight { run_id, cmd } => Some((*run_id, cmd.clone())),
            _ => None,
        })
        .collect()
}

#[test]
fn p_takes_off_with_the_console_seed_level_and_speed_and_holds_the_planner() {
    let mut a = ready();
    press(&mut a, "+");
    let fx = press(&mut a, "p");
    let reqs: Vec<&FlightRequest> = fx
        .iter()
        .filter_map(|e| match e {
            Effect::StartFlight(r) => Some(r),
            _ => None,
        })
        .collect();
    assert_eq!(reqs.len(), 1);
    assert_eq!(reqs[0].seed, 42);
    assert_eq!(reqs[0].altitude_m, 7000.0);
    assert_eq!(reqs[0].speed_h_per_s, SPEEDS_H_PER_S[DEFAULT_SPEED]);
    assert_eq!(reqs[0].run_id, flight_id(&a));
    assert!(fx.iter().any(|e| matches!(e, Effect::SetPaused(true))), "{fx:?}");
    assert!(a.paused && a.flying());
    assert_eq!(a.fly.as_ref().map(|f| f.label()).as_deref(), Some("taking off"));
    // The first snapshot clears the take-off message.
    assert!(a.message.as_deref().is_some_and(|m| m.starts_with("taking off")));
    let id = flight_id(&a);
    update(&mut a, Action::FlightProgress(snap(id, 0.5, 18, None)));
    assert_eq!(a.message, None);
    assert_eq!(a.flight().map(|s| s.t_h), Some(0.5));
}

#[test]
fn p_pauses_and_resumes_and_a_finished_flight_flies_again_with_a_new_id() {
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    update(&mut a, Action::FlightProgress(snap(id, 1.0, 18, None)));
    let fx = press(&mut a, "p");
    assert_eq!(flight_cmds(&fx), vec![(id, FlyCmd::SetPaused(true))]);
    assert_eq!(a.fly.as_ref().map(|f| f.label()).as_deref(), Some("paused"));
    let fx = press(&mut a, "p");
    assert_eq!(flight_cmds(&fx), vec![(id, FlyCmd::SetPaused(false))]);
    assert_eq!(a.fly.as_ref().map(|f| f.label()).as_deref(), Some("flying"));
    let dest = grid().dest;
    update(&mut a, Action::FlightProgress(snap(id, 9.0, dest, Some(End::Reached))));
    assert_eq!(a.fly.as_ref().map(|f| f.label()).as_deref(), Some("reached"));
    assert!(
        a.message
            .as_deref()
            .is_some_and(|m| m.starts_with("reached the destination"))
    );
    let fx = press(&mut a, "p");
    assert!(fx.iter().any(|e| matches!(e, Effect::StartFlight(r) if r.run_id > id)));
    assert!(flight_id(&a) > id);
    assert!(a.flight().is_none(), "the new flight starts without the old snapshot");
}

#[test]
fn stale_and_foreign_flight_snapshots_are_dropped() {
    let mut a = ready();
    press(&mut a, "p");
    let first = flight_id(&a);
    press(&mut a, "P y");
    // After leaving fly mode nothing lands.
    update(&mut a, Action::FlightProgress(snap(first, 1.0, 18, None)));
    assert!(a.fly.is_none());
    press(&mut a, "p");
    let second = flight_id(&a);
    assert!(second > first);
    update(&mut a, Action::FlightProgress(snap(first, 2.0, 19, None)));
    assert!(a.flight().is_none(), "a snapshot of the replaced flight");
    update(&mut a, Action::FlightProgress(snap(second, 0.5, 18, None)));
    assert_eq!(a.flight().map(|s| s.cell), Some(18));
    // Failures and notices of other flights are dropped too.
    update(
        &mut a,
        Action::FlightFailed {
            run_id: first,
            message: "old".into(),
        },
    );
    assert!(a.fly.as_ref().is_some_and(|f| f.failed.is_none()));
    update(
        &mut a,
        Action::FlightFailed {
            run_id: second,
            message: "no feasible path before take-off".into(),
        },
    );
    assert!(a.fly.as_ref().is_some_and(|f| f.ended()));
    assert_eq!(a.fly.as_ref().map(|f| f.label()).as_deref(), Some("flight failed"));
    // A failed flight takes no more snapshots.
    update(&mut a, Action::FlightProgress(snap(second, 0.7, 19, None)));
    assert_eq!(a.flight().map(|s| s.cell), Some(18));
}

#[test]
fn p_capital_leaves_fly_mode() {
    let mut a = ready();
    let fx = press(&mut a, "P");
    assert!(fx.is_empty());
    assert_eq!(a.message.as_deref(), Some("not flying: p starts a flight"));
    press(&mut a, "p");
    // A flight in the air: P asks first, and any key but y keeps it.
    let fx = press(&mut a, "P");
    assert!(fx.is_empty(), "{fx:?}");
    assert!(a.flying() && a.mode == Mode::Ask);
    assert!(a.message.as_deref().is_some_and(|m| m.contains("discard the flight")));
    let fx = press(&mut a, "n");
    assert!(fx.is_empty() && a.flying() && a.mode == Mode::Normal, "{fx:?}");
    assert_eq!(a.message.as_deref(), Some("still flying"));
    let fx = press(&mut a, "P y");
    assert!(matches!(fx.as_slice(), [Effect::StopFlight]), "{fx:?}");
    assert!(!a.flying());
    assert!(a.message.as_deref().is_some_and(|m| m.contains("space resumes")));
}

#[test]
fn time_speed_up_keys_step_through_the_speeds_and_reach_the_flight() {
    let mut a = ready();
    // Without a flight the speed is kept for the next one.
    let fx = press(&mut a, ">");
    assert!(fx.is_empty());
    assert_eq!(a.fly_speed, DEFAULT_SPEED + 1);
    press(&mut a, "p");
    let id = flight_id(&a);
    let fx = press(&mut a, "> >");
    assert_eq!(
        flight_cmds(&fx),
        vec![
            (id, FlyCmd::SetSpeed(SPEEDS_H_PER_S[DEFAULT_SPEED + 2])),
            (id, FlyCmd::SetSpeed(SPEEDS_H_PER_S[DEFAULT_SPEED + 3])),
        ]
    );
    press(&mut a, "> > > > > > > > > >");
    assert_eq!(a.speed_h_per_s(), *SPEEDS_H_PER_S.last().expect("speeds"));
    press(&mut a, "< < < < < < < < < < < < < <");
    assert_eq!(a.speed_h_per_s(), SPEEDS_H_PER_S[0]);
    assert!(a.message.as_deref().is_some_and(|m| m.contains("h/s")));
}

#[test]
fn braces_change_the_sudden_hazard_radius_within_bounds() {
    let mut a = ready();
    assert_eq!(a.hazard_radius_km(), HAZARD_RADII_KM[DEFAULT_RADIUS]);
    press(&mut a, "}");
    assert_eq!(a.hazard_radius_km(), HAZARD_RADII_KM[DEFAULT_RADIUS + 1]);
    press(&mut a, "{ { { { { { { { {");
    assert_eq!(a.hazard_radius_km(), HAZARD_RADII_KM[0]);
    press(&mut a, "} } } } } } } } } }");
    assert_eq!(a.hazard_radius_km(), *HAZARD_RADII_KM.last().expect("radii"));
    let r = a.hazard_radius_km();
    assert_eq!(
        a.message.as_deref(),
        Some(format!("sudden hazards: radius {r:.0} km, core {:.0} km", r * CORE_FRACTION).as_str())
    );
}

#[test]
fn h_places_a_hazard_at_the_cursor_with_the_radius_and_its_core() {
    let mut a = ready();
    // Not flying: nothing to place it in.
    let fx = press(&mut a, "H");
    assert!(fx.is_empty() && a.message.as_deref().is_some_and(|m| m.contains("p starts")));
    press(&mut a, "p");
    let id = flight_id(&a);
    // Still planning the take-off.
    assert!(press(&mut a, "H").is_empty());
    assert_eq!(a.message.as_deref(), Some("the flight is still planning its take-off"));
    // The UAV at (2, 2); the cursor 6 columns east and 4 rows north of it.
    let g = grid();
    let uav = 2 * g.cols + 2;
    update(&mut a, Action::FlightProgress(snap(id, 1.25, uav, None)));
    a.cursor = Some((6, 8));
    press(&mut a, "{");
    let fx = press(&mut a, "H");
    let cmds = flight_cmds(&fx);
    let [(rid, FlyCmd::AddHazard(h))] = cmds.as_slice() else {
        panic!("{fx:?}");
    };
    assert_eq!(*rid, id);
    let (lat, lon) = g.latlon(6 * g.cols + 8);
    let want = Hazard {
        name: "H1".into(),
        lat,
        lon,
        radius_km: HAZARD_RADII_KM[DEFAULT_RADIUS - 1],
        core_km: HAZARD_RADII_KM[DEFAULT_RADIUS - 1] * CORE_FRACTION,
        appears_h: 1.25,
        lasts_h: None,
        drift_kmh: None,
    };
    assert_eq!(h, &want);
    assert!(
        a.message
            .as_deref()
            .is_some_and(|m| m.starts_with("H1 at 33.00N 104.00E"))
    );
    // The next one is H2.
    a.cursor = Some((3, 12));
    let fx = press(&mut a, "H");
    assert!(matches!(flight_cmds(&fx).as_slice(), [(_, FlyCmd::AddHazard(h))] if h.name == "H2"));
}

#[test]
fn h_refuses_a_core_over_the_uav_or_the_destination() {
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    let g = grid();
    let uav = 2 * g.cols + 2;
    update(&mut a, Action::FlightProgress(snap(id, 1.0, uav, None)));
    // On the UAV, and one cell (about 55 km) from it: inside a 52 km core + margin.
    for cursor in [(2, 2), (3, 2)] {
        a.cursor = Some(cursor);
        let fx = press(&mut a, "H");
        assert!(fx.is_empty(), "{cursor:?}: {fx:?}");
        assert!(
            a.message.as_deref().is_some_and(|m| m.contains("inside")),
            "{:?}",
            a.message
        );
    }
    // On the destination.
    a.cursor = Some(g.rc(g.dest));
    assert!(press(&mut a, "H").is_empty());
    assert!(a.message.as_deref().is_some_and(|m| m.contains("destination")));
    // Nothing was counted: the next hazard placed is still H1.
    a.cursor = Some((7, 7));
    let fx = press(&mut a, "H");
    assert!(matches!(flight_cmds(&fx).as_slice(), [(_, FlyCmd::AddHazard(h))] if h.name == "H1"));
    // The refusal is the same function the worker checks with.
    let (la, lo) = g.latlon(uav);
    let h = Hazard {
        name: "x".into(),
        lat: la,
        lon: lo,
        radius_km: 100.0,
        core_km: 30.0,
        appears_h: 0.0,
        lasts_h: None,
        drift_kmh: None,
    };
    assert!(fly::placement_refusal(&g, uav, &h).is_some());
    let away = Hazard {
        lat: g.lat[7],
        lon: g.lon[7],
        ..h
    };
    assert!(haversine_km(la, lo, away.lat, away.lon) > away.core_km + fly::PLACE_MARGIN_KM);
    assert_eq!(fly::placement_refusal(&g, uav, &away), None);
}

#[test]
fn f_in_flight_releases_a_forecast_instead_of_stepping_the_product() {
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    let product = a.product;
    let fx = press(&mut a, "f");
    assert_eq!(flight_cmds(&fx), vec![(id, FlyCmd::ReleaseForecast)]);
    assert!(!fx.iter().any(|e| matches!(e, Effect::StartRun(_))));
    assert_eq!(a.product, product);
    let dest = grid().dest;
    update(
        &mut a,
        Action::FlightProgress(snap(id, 9.0, dest, Some(End::Abandoned("gave up".into())))),
    );
    assert_eq!(a.message.as_deref(), Some("the flight ended: gave up"));
    let fx = press(&mut a, "f");
    assert!(fx.is_empty());
    assert!(
        a.message
            .as_deref()
            .is_some_and(|m| m.starts_with("the flight has ended"))
    );
    // Back in planning, f steps the product again.
    press(&mut a, "P");
    let fx = press(&mut a, "f");
    assert_eq!(a.product, product + 1);
    assert!(fx.iter().any(|e| matches!(e, Effect::StartRun(_))));
}

#[test]
fn keys_that_change_the_plan_wait_for_the_end_of_fly_mode() {
    let mut a = ready();
    press(&mut a, "p");
    let (alt, algo, seed, product) = (a.altitude_m, a.algorithm, a.seed, a.product);
    for key in ["x", "+", "-", "a", "r", "F"] {
        let fx = press(&mut a, key);
        assert!(fx.is_empty(), "{key}: {fx:?}");
        assert_eq!(
            a.message.as_deref(),
            Some("in fly mode: P leaves it to change the plan")
        );
    }
    assert_eq!(
        (a.altitude_m, a.algorithm, a.seed, a.product),
        (alt, algo, seed, product)
    );
    assert!(a.hazards.is_empty());
    // Map keys still work.
    let c = a.cursor;
    press(&mut a, "right m i");
    assert_ne!(a.cursor, c);
    assert_eq!(a.layer, Layer::Icing);
    assert!(a.inspector);
}

#[test]
fn the_map_shows_the_flights_grid_in_fly_mode() {
    let mut a = ready();
    let planning = a.grid.clone().expect("grid");
    press(&mut a, "p");
    assert!(a.map_grid().is_some_and(|g| Arc::ptr_eq(g, &planning)));
    let id = flight_id(&a);
    let s = snap(id, 1.0, 18, None);
    let flown = s.grid.clone();
    update(&mut a, Action::FlightProgress(s));
    assert!(a.map_grid().is_some_and(|g| Arc::ptr_eq(g, &flown)));
    press(&mut a, "P enter");
    assert!(a.map_grid().is_some_and(|g| Arc::ptr_eq(g, &planning)));
}

#[test]
fn forces_survive_a_snapshot() {
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    let mut s = snap(id, 2.0, 20, None);
    s.mode = FlightMode::Avoid;
    s.forces = Some(Forces {
        attraction: Vec2::new(3.0, 4.0),
        repulsion: Vec2::new(-1.0, 0.0),
        resultant: Vec2::new(2.0, 4.0),
    });
    update(&mut a, Action::FlightProgress(s));
    let f = a.flight().and_then(|s| s.forces).expect("forces");
    assert_eq!(f.resultant, Vec2::new(2.0, 4.0));
}

#[test]
fn q_asks_while_a_flight_is_in_the_air_and_space_pauses_the_flight() {
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    update(&mut a, Action::FlightProgress(snap(id, 0.5, 20, None)));
    // space pauses the flight, as p does, and the hint says p resumes.
    let fx = press(&mut a, "space");
    assert_eq!(flight_cmds(&fx), vec![(id, FlyCmd::SetPaused(true))]);
    assert!(a.fly.as_ref().is_some_and(|f| f.paused));
    let km = Keymap::default();
    assert_eq!(
        km.hints_for(crate::app::bindings::HintView::FlightPaused)[0].1,
        "resume"
    );
    press(&mut a, "space");
    assert!(a.fly.as_ref().is_some_and(|f| !f.paused));
    // n in the air does not talk about the planner's run.
    press(&mut a, "n");
    assert!(
        a.message.as_deref().is_some_and(|m| m.contains("fly mode")),
        "{:?}",
        a.message
    );
    // q asks; anything but y or q goes on.
    let fx = press(&mut a, "q");
    assert!(fx.is_empty() && !a.quit);
    assert_eq!(a.mode, Mode::ConfirmQuit);
    press(&mut a, "n");
    assert_eq!(a.mode, Mode::Normal);
    assert!(!a.quit);
    press(&mut a, "q y");
    assert!(a.quit);
    // Once the flight has ended, q quits at once.
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    update(&mut a, Action::FlightProgress(snap(id, 2.0, 20, Some(End::Reached))));
    press(&mut a, "q");
    assert!(a.quit);
}

/// The link's state with a connected vehicle at (lat, lon), heading east,
/// its clock at `boot_ms`.
fn vehicle_at(lat: f64, lon: f64, boot_ms: u32) -> Action {
    use wxplan_link::{Connection, Fix, LinkState};
    let now = std::time::Instant::now();
    let state = LinkState {
        connection: Connection::Connected,
        position: Some(Fix {
            lat,
            lon,
            alt_m: 6000.0,
            relative_alt_m: 4000.0,
            vn: 0.0,
            ve: 30.0,
            vd: 0.0,
            heading_deg: Some(90.0),
            time_boot_ms: boot_ms,
            received: now,
        }),
        ..LinkState::default()
    };
    Action::Link(link::LinkAction::State(Box::new(link::LinkSnapshot::at(state, now))))
}

fn vehicle_fixes(fx: &[Effect]) -> Vec<(u64, VehicleFix)> {
    fx.iter()
        .filter_map(|e| match e {
            Effect::Flight {
                run_id,
                cmd: FlyCmd::Vehicle(f),
            } => Some((*run_id, *f)),
            _ => None,
        })
        .collect()
}

#[test]
fn with_a_link_p_flies_the_vehicle_and_its_new_fixes_go_to_the_flight() {
    let mut a = ready();
    a.link = Some(link::LinkView::new("udpout:127.0.0.1:14550"));
    // Before fly mode, fixes go nowhere.
    assert!(vehicle_fixes(&update(&mut a, vehicle_at(32.0, 104.0, 1_000))).is_empty());
    let fx = press(&mut a, "p");
    let req = fx
        .iter()
        .find_map(|e| match e {
            Effect::StartFlight(r) => Some(r.clone()),
            _ => None,
        })
        .expect("a flight");
    assert!(req.live, "a link makes the flight live");
    let id = flight_id(&a);
    // The vehicle's position now goes with the start.
    let fixes = vehicle_fixes(&fx);
    assert_eq!(fixes.len(), 1);
    assert_eq!((fixes[0].0, fixes[0].1.lat, fixes[0].1.lon), (id, 32.0, 104.0));
    assert_eq!(fixes[0].1.heading_deg, Some(90.0));
    // The same fix again: nothing; a new one: forwarded.
    assert!(vehicle_fixes(&update(&mut a, vehicle_at(32.0, 104.0, 1_000))).is_empty());
    let fx = update(&mut a, vehicle_at(32.1, 104.2, 61_000));
    assert_eq!(vehicle_fixes(&fx).len(), 1);
    assert_eq!(vehicle_fixes(&fx)[0].1.time_boot_ms, 61_000);
    // p and space do not pause the vehicle.
    let fx = press(&mut a, "p space");
    assert!(fx.is_empty(), "{fx:?}");
    assert!(!a.fly.as_ref().expect("flying").paused);
    assert!(a.message.as_deref().is_some_and(|m| m.contains("live flight")));
    // Once the flight has ended, fixes stop going to it.
    update(&mut a, Action::FlightProgress(snap(id, 1.0, 5, Some(End::Reached))));
    assert!(vehicle_fixes(&update(&mut a, vehicle_at(32.2, 104.4, 121_000))).is_empty());
}

#[test]
fn without_a_link_p_flies_the_simulated_uav() {
    let mut a = ready();
    let fx = press(&mut a, "p");
    assert!(fx.iter().any(|e| matches!(e, Effect::StartFlight(r) if !r.live)));
    assert!(vehicle_fixes(&fx).is_empty());
}

/// The screen's text, a line a row.
fn screen(a: &App, w: u16, h: u16) -> String {
    let area = ratatui::layout::Rect::new(0, 0, w, h);
    let mut buf = ratatui::buffer::Buffer::empty(area);
    crate::ui::draw(a, &Keymap::default(), &crate::ui::Theme::default(), area, &mut buf);
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_live_flight_shows_the_vehicles_glyph_and_only_keys_that_act() {
    let mut a = ready();
    a.link = Some(link::LinkView::new("udpout:127.0.0.1:14550"));
    update(&mut a, vehicle_at(32.0, 104.0, 1_000));
    let (vehicle, track) = crate::ui::Theme::default().vehicle_glyphs();
    // Planning: the vehicle and its track are in the legend as on the map.
    for (w, h) in [(80, 24), (160, 48)] {
        let text = screen(&a, w, h);
        assert!(text.contains(&format!("{vehicle}vehicle")), "{text}");
        assert!(text.contains(&format!("{track}track")), "{text}");
    }
    press(&mut a, "p");
    let id = flight_id(&a);
    update(&mut a, Action::FlightProgress(snap(id, 1.0, 5, None)));
    for (w, h) in [(80, 24), (160, 48)] {
        let text = screen(&a, w, h);
        assert!(text.contains(&format!("{vehicle}UAV")), "{text}");
        // The flight's track is the vehicle's: the link's is not drawn over it.
        assert!(!text.contains(track), "{text}");
        assert!(text.contains("no-fly"), "{text}");
        assert!(!text.contains("✈"), "{text}");
        let hints = text.lines().last().unwrap_or_default();
        for gone in [" p pause", " p resume", " > time", " < time"] {
            assert!(!hints.contains(gone), "{gone} in {hints}");
        }
        assert!(hints.contains(" P leave") && hints.contains(" H hazard"), "{hints}");
    }
    // Without a link the simulated UAV keeps its glyph and its keys.
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    update(&mut a, Action::FlightProgress(snap(id, 1.0, 5, None)));
    let text = screen(&a, 80, 24);
    assert!(text.contains("✈UAV"), "{text}");
    let hints = text.lines().last().unwrap_or_default();
    assert!(hints.contains(" p pause") && hints.contains(" > time"), "{hints}");
}

#[test]
fn the_flight_log_keeps_a_space_after_a_long_hazard_name() {
    let mut a = ready();
    press(&mut a, "p");
    let id = flight_id(&a);
    let mut s = snap(id, 1.0, 5, None);
    let g = grid();
    let (lat, lon) = g.latlon(7);
    for name in ["x r12 c11", "cell A"] {
        s.hazards.push(Hazard {
            name: name.into(),
            lat,
            lon,
            radius_km: 50.0,
            core_km: 20.0,
            appears_h: 0.0,
            lasts_h: None,
            drift_kmh: None,
        });
        s.report.hazards.push(wxplan_core::flight::HazardReport {
            name: name.into(),
            lat,
            lon,
            radius_km: 50.0,
            core_km: 20.0,
            min_distance_km: Some(25.0),
            entered_core: false,
            sensed: None,
        });
    }
    update(&mut a, Action::FlightProgress(s));
    let theme = crate::ui::Theme::default();
    let text: Vec<String> = crate::ui::fly::log_lines(&a, &theme, 40, 6)
        .iter()
        .map(|l| l.spans.iter().map(|s| s.content.as_ref()).collect())
        .collect();
    assert!(
        text.iter().any(|l| l == " X x r12 c11 closest 25 km, core 20"),
        "{text:?}"
    );
    assert!(
        text.iter().any(|l| l == " X cell A  closest 25 km, core 20"),
        "{text:?}"
    );
}
