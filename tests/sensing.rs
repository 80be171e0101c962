//! Rough sensing (`[flight] sensing_range_km`, `position_error_km`,
//! `radius_error_pct`): a hazard beyond the sensing range is not avoided,
//! with no error the sensed hazard is the true one, and with an error the
//! field acts on the sensed centre and radius while the core check reports
//! on the true hazard.
//!
//! The geometry is tests/known_values_flight.rs's: the UAV at its start,
//! 45.0 N 100.0 E, the destination 786 km due east, a 0.5 degree grid.

use wxplan::flight::{Events, Flight, Hazard, SourceForecasts};
use wxplan::geo::plane;
use wxplan::grid::haversine_km;
use wxplan::mission::Mission;

mod flight_support;

use flight_support::K_REP;

fn mission(flight_extra: &str) -> Mission {
    flight_support::mission("sensing", flight_extra)
}

fn hazard(lat: f64, lon: f64, radius_km: f64, core_km: f64) -> Hazard {
    Hazard {
        name: "h".into(),
        lat,
        lon,
        radius_km,
        core_km,
        appears_h: 0.0,
        lasts_h: None,
        drift_kmh: None,
    }
}

fn events(h: Hazard) -> Events {
    Events {
        hazard: vec![h],
        ..Events::default()
    }
}

/// A small hazard whose core holds the cell the take-off plan moves to
/// first, 39-70 km from the UAV: beyond its 30 km radius, so only a UAV
/// that senses it beyond that radius keeps out.
fn on_the_first_move(m: &Mission) -> (Hazard, (f64, f64)) {
    let forecasts = SourceForecasts::new(m).expect("forecasts");
    let flight = Flight::new(m, &forecasts, &Events::default(), 1).expect("flight");
    let next = flight.remaining_plan()[1];
    let (lat, lon) = flight.grid().latlon(next);
    let (sl, so) = flight.grid().latlon(flight.cell());
    assert!(haversine_km(sl, so, lat, lon) > 35.0);
    (hazard(lat, lon, 30.0, 20.0), (lat, lon))
}

/// The first move of a flight with that hazard: where it went, whether the
/// core was entered, and when the hazard was sensed. (Before a sensed core
/// within one move counted as known, replans planned the refused move again
/// and the UAV replanned in place until `max_steps`.)
fn first_move(extra: &str) -> ((f64, f64), bool, Option<f64>) {
    let m = mission(extra);
    let (h, _) = on_the_first_move(&m);
    let forecasts = SourceForecasts::new(&m).expect("forecasts");
    let mut flight = Flight::new(&m, &forecasts, &events(h), 1).expect("flight");
    // A step that replans does not move: a few steps, each of which
    // replans at most once, before the first move.
    for _ in 0..4 {
        if flight.track().len() > 1 {
            break;
        }
        let going = flight.step();
        assert!(going, "{extra}: {:?}", flight.report().ended);
    }
    assert!(
        flight.track().len() > 1,
        "{extra}: no move after 4 steps: {:?}",
        flight.replans()
    );
    let p = flight.track()[1];
    let r = flight.report();
    (
        (p.lat, p.lon),
        r.hazards[0].entered_core,
        r.hazards[0].sensed.as_ref().map(|s| s.sensed_h),
    )
}

#[test]
fn a_hazard_beyond_the_sensing_range_is_not_avoided() {
    let (_, cell) = on_the_first_move(&mission(""));
    // Sensed only on entering its radius: the UAV flies its plan into the
    // core it did not know of.
    let (went, entered, sensed_h) = first_move("sensing_range_km = 0");
    assert_eq!(went, cell);
    assert!(entered, "the core holds the cell flown to");
    assert_eq!(sensed_h, None, "not sensed before the move");
    // Sensed 100 km beyond its radius, i.e. at take-off: the move into the
    // core is refused.
    let (went, entered, sensed_h) = first_move("sensing_range_km = 100");
    assert_ne!(went, cell);
    assert!(!entered);
    assert_eq!(sensed_h, Some(0.0));
    // Without a range, as before: sensed as it appears.
    let (went, entered, sensed_h) = first_move("");
    assert_ne!(went, cell);
    assert!(!entered);
    assert_eq!(sensed_h, Some(0.0));
}

#[test]
fn without_error_the_sensed_hazard_is_the_true_one() {
    for extra in [
        "",
        "sensing_range_km = 500\nposition_error_km = 0\nradius_error_pct = 0",
    ] {
        let m = mission(extra);
        let forecasts = SourceForecasts::new(&m).expect("forecasts");
        let mut h = hazard(45.9, 100.0, 400.0, 20.0);
        h.appears_h = 0.0;
        let flight = Flight::new(&m, &forecasts, &events(h.clone()), 3).expect("flight");
        let r = flight.report();
        let s = r.hazards[0].sensed.as_ref().expect("sensed at take-off");
        assert_eq!(
            (s.lat, s.lon, s.radius_km, s.core_km),
            (h.lat, h.lon, h.radius_km, h.core_km)
        );
        assert_eq!((s.position_error_km, s.radius_error_pct), (0.0, 0.0));
        // The field is the true hazard's (known value: due south, k_rep /
        // d^2 at d = 100.0754 km).
        let f = flight.forces().expect("inside the radius");
        assert!(f.repulsion.x.abs() < 1e-9);
        assert!((f.repulsion.y + 998.493_03).abs() < 1e-2, "{:?}", f.repulsion);
    }
}

#[test]
fn the_field_acts_on_the_sensed_centre() {
    let m = mission("position_error_km = 60");
    let forecasts = SourceForecasts::new(&m).expect("forecasts");
    // The true hazard 100 km due north; its field alone would point due
    // south with 998.49.
    let flight = Flight::new(&m, &forecasts, &events(hazard(45.9, 100.0, 400.0, 20.0)), 1).expect("flight");
    let r = flight.report();
    let s = r.hazards[0].sensed.as_ref().expect("sensed at take-off");
    assert!(s.position_error_km > 1.0 && s.position_error_km <= 60.0, "{s:?}");
    assert!((haversine_km(45.9, 100.0, s.lat, s.lon) - s.position_error_km).abs() < 0.1);
    let (lat, lon) = flight.grid().latlon(flight.cell());
    let away = plane::offset_km(s.lat, s.lon, lat, lon);
    let f = flight.forces().expect("inside the radius");
    // (25) from the sensed centre: along `away`, k_rep / |away|^2.
    let want = away * (K_REP / away.norm().powi(3));
    assert!(
        (f.repulsion - want).norm() < 1e-6 * want.norm(),
        "{:?} vs {want:?}",
        f.repulsion
    );
    // And not the true centre's.
    let truth = nalgebra::Vector2::new(0.0, -998.493_03);
    assert!((f.repulsion - truth).norm() > 1.0, "{:?}", f.repulsion);
    // The error is the flight's and the hazard's: the same seed, the same
    // estimate; another seed, another.
    let again = Flight::new(&m, &forecasts, &events(hazard(45.9, 100.0, 400.0, 20.0)), 1).expect("flight");
    assert_eq!(again.report().hazards[0].sensed.as_ref(), Some(s));
    let other = Flight::new(&m, &forecasts, &events(hazard(45.9, 100.0, 400.0, 20.0)), 2).expect("flight");
    assert_ne!(other.report().hazards[0].sensed.as_ref().map(|o| o.lat), Some(s.lat));
}

#[test]
fn the_field_acts_inside_the_sensed_radius() {
    // The true hazard 100 km north, radius 110 km: the UAV is inside it.
    // With a 50 % radius error the sensed radius is 55-165 km: the field
    // acts exactly when that holds the UAV.
    let m = mission("radius_error_pct = 50");
    let forecasts = SourceForecasts::new(&m).expect("forecasts");
    let (mut inside, mut outside) = (0, 0);
    for seed in 1..=30 {
        let flight = Flight::new(&m, &forecasts, &events(hazard(45.9, 100.0, 110.0, 20.0)), seed).expect("flight");
        let r = flight.report();
        let s = r.hazards[0].sensed.as_ref().expect("sensed");
        assert!((55.0..=165.0).contains(&s.radius_km), "{s:?}");
        assert!(
            (s.core_km / s.radius_km - 20.0 / 110.0).abs() < 1e-12,
            "core scaled alike"
        );
        // The true hazard is still what the report names.
        assert_eq!((r.hazards[0].radius_km, r.hazards[0].core_km), (110.0, 20.0));
        if s.radius_km > 100.08 {
            inside += 1;
            assert!(flight.forces().is_some(), "seed {seed}: {s:?}");
        } else if s.radius_km < 100.07 {
            outside += 1;
            assert!(flight.forces().is_none(), "seed {seed}: {s:?}");
        }
    }
    assert!(inside > 0 && outside > 0, "{inside} {outside}");
}

#[test]
fn sensing_keys_are_checked_and_named() {
    for (extra, field) in [
        ("sensing_range_km = -1", "flight.sensing_range_km"),
        ("sensing_range_km = nan", "flight.sensing_range_km"),
        ("sensing_range_km = 20001", "flight.sensing_range_km"),
        ("position_error_km = -0.5", "flight.position_error_km"),
        ("position_error_km = inf", "flight.position_error_km"),
        ("position_error_km = 1001", "flight.position_error_km"),
        ("radius_error_pct = 90.5", "flight.radius_error_pct"),
        ("radius_error_pct = -1", "flight.radius_error_pct"),
    ] {
        let text = format!(
            "name = \"x\"\n[route]\nstart = {{ name = \"S\", lat = 45.0, lon = 100.0 }}\ndest = {{ name = \"D\", lat = 45.0, lon = 110.0 }}\n[flight]\n{extra}\n"
        );
        let err = Mission::parse(&text, "m.toml").expect_err(extra).to_string();
        assert!(err.starts_with("m.toml: ") && err.contains(field), "{extra}: {err}");
        assert!(err.contains("expected a number in 0.."), "{extra}: {err}");
    }
    for extra in [
        "sensing_range_km = 0\nposition_error_km = 1000\nradius_error_pct = 90",
        "sensing_range_km = 20000",
    ] {
        let text = format!(
            "name = \"x\"\n[route]\nstart = {{ name = \"S\", lat = 45.0, lon = 100.0 }}\ndest = {{ name = \"D\", lat = 45.0, lon = 110.0 }}\n[flight]\n{extra}\n"
        );
        Mission::parse(&text, "m.toml").expect(extra);
    }
}
