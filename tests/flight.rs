//! The simulated flight: replans where the events say, hazard cores never
//! entered, the turn limit on every step, no hang in the symmetric case,
//! moving hazards, determinism.

use std::path::{Path, PathBuf};
use std::process::Command;

use wxplan::flight::{Events, Flight, FlightReport, Mode, Reason, SourceForecasts};
use wxplan::grid::haversine_km;
use wxplan::mission::Mission;

fn missions() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("missions")
}

fn fly(mission: &Mission, events: &Events, seed: u64) -> FlightReport {
    let forecasts = SourceForecasts::new(mission).expect("weather");
    let flight = Flight::new(mission, &forecasts, events, seed).expect("take-off plan");
    flight.run()
}

/// Every step of the track is a grid move within the turn limit.
fn check_turns(mission: &Mission, r: &FlightReport) {
    let res = mission.grid.resolution_deg;
    let vecs: Vec<(f64, f64)> = r
        .track
        .windows(2)
        .map(|w| ((w[1].lon - w[0].lon) / res, (w[1].lat - w[0].lat) / res))
        .collect();
    for v in &vecs {
        let (dc, dr) = (v.0.round(), v.1.round());
        assert!(
            (v.0 - dc).abs() < 1e-6 && (v.1 - dr).abs() < 1e-6,
            "off-grid step {v:?}"
        );
        assert!(
            dc.abs() <= 2.0 && dr.abs() <= 2.0 && (dc, dr) != (0.0, 0.0),
            "not a move: {v:?}"
        );
    }
    for (i, w) in vecs.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let cos = (a.0 * b.0 + a.1 * b.1) / (a.0.hypot(a.1) * b.0.hypot(b.1));
        let turn = cos.clamp(-1.0, 1.0).acos().to_degrees();
        assert!(
            turn <= mission.uav.phi_max_deg + 1e-6,
            "step {i}: turn of {turn:.1} degrees"
        );
    }
}

fn check_safe(r: &FlightReport) {
    for h in &r.hazards {
        assert!(
            !h.entered_core,
            "{} core entered (closest {:?} km)",
            h.name, h.min_distance_km
        );
        if let Some(d) = h.min_distance_km {
            assert!(d >= h.core_km, "{}: {d} km < core {}", h.name, h.core_km);
        }
    }
}

fn demo(events: &str) -> (Mission, Events) {
    let m = Mission::load(&missions().join("kmg-dlc.toml")).expect("mission");
    let ev = Events::load(&missions().join(events), m.grid_bounds()).expect("events");
    (m, ev)
}

#[test]
fn forecast_demo_replans_every_three_hours_and_arrives() {
    let (m, ev) = demo("kmg-dlc-forecasts.toml");
    let r = fly(&m, &ev, 1);
    assert!(r.reached, "{}", r.ended);
    check_turns(&m, &r);
    let forecast: Vec<f64> = r
        .replans
        .iter()
        .filter(|p| p.reason == Reason::Forecast)
        .map(|p| p.t_h)
        .collect();
    // One replan per product, at the first step at or after it: every 3 h
    // while in the air, and the product released early by the events file.
    let step_h = r.track.windows(2).map(|w| w[1].t_h - w[0].t_h).fold(0.0, f64::max);
    let flown = r.track.last().map(|p| p.t_h).unwrap_or(0.0);
    let mut products: Vec<f64> = (1..).map(|k| 3.0 * k as f64).take_while(|t| *t < flown).collect();
    products.extend(ev.forecast_h.iter().copied());
    products.sort_by(f64::total_cmp);
    assert!(products.len() >= 4, "{products:?}");
    assert_eq!(
        forecast.len(),
        products.len(),
        "replans {forecast:?} for products {products:?}"
    );
    for (t, mark) in forecast.iter().zip(&products) {
        assert!(
            *t >= mark - 1e-9 && *t < mark + step_h + 1e-9,
            "replan at {t} h for the product at {mark} h"
        );
    }
    assert!(r.track.iter().all(|p| p.mode == Mode::Plan));
}

#[test]
fn hazard_demo_avoids_every_core_and_arrives() {
    let (m, ev) = demo("kmg-dlc-hazards.toml");
    assert!(ev.hazard.len() >= 2);
    let r = fly(&m, &ev, 1);
    assert!(r.reached, "{}", r.ended);
    check_turns(&m, &r);
    check_safe(&r);
    assert!(r.track.iter().any(|p| p.mode == Mode::Avoid), "the field never steered");
    // Each hazard on the planned path was met: the UAV sensed it (came
    // within its radius) and a replan followed while it was near.
    for h in &r.hazards {
        let d = h.min_distance_km.expect("met while it existed");
        assert!(d < h.radius_km, "{} never sensed (closest {d} km)", h.name);
    }
    let hazard_replans = r
        .replans
        .iter()
        .filter(|p| matches!(p.reason, Reason::ReplanRequest | Reason::HazardClear | Reason::Stalled))
        .count();
    assert!(hazard_replans >= ev.hazard.len(), "{:?}", r.replans);
    // Replans after sensing happen near a hazard.
    for p in r.replans.iter().filter(|p| p.reason == Reason::ReplanRequest) {
        let near = ev.hazard.iter().any(|h| {
            let (hl, ho) = h.centre(p.t_h);
            haversine_km(p.lat, p.lon, hl, ho) < h.radius_km + 50.0
        });
        assert!(near, "replan request at {:.2}N {:.2}E is near no hazard", p.lat, p.lon);
    }
}

/// A small mission flown due east, with a hazard right on the line.
fn straight_mission() -> Mission {
    let text = r#"
name = "straight"
[route]
start = { lat = 30.0, lon = 104.0 }
dest = { lat = 30.0, lon = 116.0 }
altitude_m = 2500
[grid]
lat_min = 26.0
lat_max = 34.0
lon_min = 102.0
lon_max = 118.0
resolution_deg = 0.5
exempt_endpoints = true
[iiwd]
n_iwd = 30
i_max = 60
[flight]
replan_i_max = 40
"#;
    Mission::parse(text, "straight.toml").expect("mission")
}

#[test]
fn symmetric_hazard_on_the_line_ends_in_a_replan_not_a_hang() {
    let m = straight_mission();
    let ev = Events::parse(
        "[[hazard]]\nname = \"dead ahead\"\nlat = 30.0\nlon = 110.0\nradius_km = 250\ncore_km = 80\nappears_h = 0\n",
        "sym.toml",
        m.grid_bounds(),
    )
    .expect("events");
    let r = fly(&m, &ev, 3);
    assert!(r.reached, "{}", r.ended);
    assert!(r.track.len() < m.flight.max_steps / 10, "{} steps", r.track.len());
    check_turns(&m, &r);
    check_safe(&r);
    assert!(
        r.replans
            .iter()
            .any(|p| matches!(p.reason, Reason::ReplanRequest | Reason::Stalled)),
        "{:?}",
        r.replans
    );
}

#[test]
fn drifting_hazard_is_avoided() {
    let m = straight_mission();
    // Appears south of the line and drifts north across it.
    let ev = Events::parse(
        "[[hazard]]\nname = \"drifter\"\nlat = 28.0\nlon = 109.0\nradius_km = 220\ncore_km = 70\nappears_h = 0\ndrift_kmh = [0, 60]\n",
        "drift.toml",
        m.grid_bounds(),
    )
    .expect("events");
    let r = fly(&m, &ev, 5);
    assert!(r.reached, "{}", r.ended);
    check_turns(&m, &r);
    check_safe(&r);
    let d = r.hazards[0].min_distance_km.expect("met");
    assert!(d < r.hazards[0].radius_km, "the drifter was never sensed ({d} km)");
}

#[test]
fn same_mission_events_and_seed_same_track() {
    let m = straight_mission();
    let ev = Events::parse(
        "[[hazard]]\nlat = 29.5\nlon = 109.0\nradius_km = 200\ncore_km = 60\nappears_h = 1\nlasts_h = 8\n",
        "same.toml",
        m.grid_bounds(),
    )
    .expect("events");
    let a = fly(&m, &ev, 9);
    let b = fly(&m, &ev, 9);
    assert_eq!(a.track, b.track);
    assert_eq!(a.replans.len(), b.replans.len());
}

#[test]
fn bad_events_files_get_one_line_errors() {
    let dir = std::env::temp_dir().join(format!("wxplan-fly-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for (name, text, expect) in [
        (
            "unknown.toml",
            "[[hazard]]\nlat = 30\nlon = 110\nradius_km = 100\ncore_km = 10\nsize = 3\n",
            "size",
        ),
        (
            "negative.toml",
            "[[hazard]]\nlat = 30\nlon = 110\nradius_km = -100\ncore_km = 10\n",
            "radius_km",
        ),
        (
            "core.toml",
            "[[hazard]]\nlat = 30\nlon = 110\nradius_km = 100\ncore_km = 120\n",
            "core_km",
        ),
        (
            "offgrid.toml",
            "[[hazard]]\nlat = 60\nlon = 110\nradius_km = 100\ncore_km = 10\n",
            "lat",
        ),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).expect("write");
        let out = Command::new(env!("CARGO_BIN_EXE_wxplan"))
            .args(["fly", "missions/classroom.toml", "--events"])
            .arg(&p)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains(&*p.to_string_lossy()) && err.contains(expect),
            "{name}: {err}"
        );
        if name != "unknown.toml" {
            assert!(err.contains("hazard 1"), "{name}: names the hazard: {err}");
        }
    }
}

#[test]
fn classroom_flight_reaches_even_when_a_product_closes_the_way() {
    // The 9 h product closes every way ahead; the UAV keeps to its plan,
    // counts those moves, and arrives rather than stopping in the air.
    let m = Mission::load(&missions().join("classroom.toml")).expect("mission");
    let r = fly(&m, &Events::default(), 1);
    assert!(r.reached, "{}", r.ended);
    check_turns(&m, &r);
    assert!(r.track.len() < 200, "{} steps", r.track.len());
    let failed = r.replans.iter().filter(|p| !p.found).count();
    assert!(
        r.blocked_steps == 0 || failed > 0,
        "blocked moves without a failed replan"
    );
}
