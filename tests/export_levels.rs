//! A plan over flight levels leaves the program at its levels and times:
//! `export` of a 3D plan (KMG-DLC over the flight-level study's levels
//! 4500-7500 m of docs/evolve-study.md, frozen and evolving weather) writes each waypoint at the level the plan flies it
//! there and with the plan's times of arrival to the second; the WPL, the
//! `.plan` and the GeoJSON read back agree waypoint for waypoint with
//! `plan --json`; `upload` sends those altitudes to a (fake) vehicle; the
//! frozen 3D optimum exports although its route crosses cells blocked at
//! the mission's own altitude (cells it flies at another level).

mod cli;

use cli::{scratch, wxplan};

mod link_support;

use std::path::Path;

use chrono::{DateTime, Utc};
use serde_json::Value;

use link_support::{Answer, serve};

/// The flight-level study's levels (docs/evolve-study.md).
const LEVELS: [f64; 5] = [4500.0, 5250.0, 6000.0, 6750.0, 7500.0];
/// The levels of the frozen JGN-FOC case.
const LOW_LEVELS: [f64; 3] = [4000.0, 5000.0, 6000.0];

/// KMG-DLC over the study's five levels (start 6000 m, climb 5 m/s, at
/// most 4 changes), on
/// `weather` ("frozen" or "evolving").
fn levels_mission(dir: &Path, weather: &str) -> String {
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml")).expect("mission");
    let takeoff = "takeoff = 2020-05-26T00:00:00Z\n";
    assert!(base.contains(takeoff));
    let text = base.replacen(
        takeoff,
        &format!("{takeoff}levels_m = [4500.0, 5250.0, 6000.0, 6750.0, 7500.0]\nmax_level_changes = 4\n"),
        1,
    );
    let p = dir.join(format!("levels-{weather}.toml"));
    std::fs::write(&p, format!("{text}\n[planning]\nweather = \"{weather}\"\n")).expect("write mission");
    p.display().to_string()
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = wxplan(args);
    assert_eq!(code, 0, "wxplan {args:?}: {err}");
    serde_json::from_str(&out).expect("JSON")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

fn time(v: &Value) -> DateTime<Utc> {
    DateTime::parse_from_rfc3339(v.as_str().unwrap_or_else(|| panic!("a time: {v}")))
        .expect("RFC 3339")
        .with_timezone(&Utc)
}

/// The plan's path points as (lat, lon, level, t_h).
fn path_points(v: &Value) -> Vec<(f64, f64, f64, f64)> {
    v["path"]
        .as_array()
        .expect("path")
        .iter()
        .map(|p| (num(&p["lat"]), num(&p["lon"]), num(&p["level_m"]), num(&p["t_h"])))
        .collect()
}

/// Checks `plan --json`'s waypoints against its own path: each at the level
/// the plan flies there (between the two levels inside a level change),
/// every level the plan flies at some waypoint, the times from take-off to
/// the plan's arrival (to the second), increasing.
fn check_waypoints(v: &Value, levels: &[f64]) -> Vec<(f64, DateTime<Utc>)> {
    assert_eq!(v["feasible"], Value::Bool(true), "{}", v["status"]);
    let pts = path_points(v);
    let wps = v["waypoints"]["items"]
        .as_array()
        .unwrap_or_else(|| panic!("waypoints: {}", v["waypoints"]));
    assert_eq!(v["waypoints"]["altitude_reference"], "amsl");
    let takeoff: DateTime<Utc> = "2020-05-26T00:00:00Z".parse().expect("time");
    let mut out = Vec::new();
    for w in wps {
        let (lat, lon, alt) = (num(&w["lat"]), num(&w["lon"]), num(&w["alt_m"]));
        let near = (0..pts.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (pts[k].0 - lat).hypot(pts[k].1 - lon);
                d(a).total_cmp(&d(b))
            })
            .expect("a path point");
        let around: Vec<f64> = [near.saturating_sub(1), near, (near + 1).min(pts.len() - 1)]
            .iter()
            .map(|&k| pts[k].2)
            .collect();
        let (lo, hi) = around
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &l| (a.min(l), b.max(l)));
        assert!(
            (lo - 1e-6..=hi + 1e-6).contains(&alt),
            "waypoint {} at {alt} m, the plan flies {around:?} there",
            w["seq"]
        );
        let eta = time(&w["eta"]);
        let eta_h = num(&w["eta_h"]);
        assert!(((eta - takeoff).num_milliseconds() as f64 / 3.6e6 - eta_h).abs() < 1.0 / 3600.0);
        out.push((alt, eta));
    }
    let flown: Vec<f64> = pts.iter().map(|p| p.2).collect();
    for l in &flown {
        assert!(levels.contains(l), "{l}");
        assert!(
            out.iter().any(|w| w.0 == *l),
            "no waypoint at {l} m, which the plan flies"
        );
    }
    assert!(out.windows(2).all(|w| w[1].1 > w[0].1), "times increase");
    assert_eq!(out[0].1, takeoff);
    let arrival = num(&v["arrival_h"]);
    let last = (out[out.len() - 1].1 - takeoff).num_milliseconds() as f64 / 3.6e6;
    assert!(
        (last - arrival).abs() * 3600.0 < 1.0,
        "last waypoint at {last} h, the plan arrives at {arrival} h"
    );
    out
}

/// Exports `mission` in `format` into `dir` and reads the file back.
fn exported(mission: &str, format: &str, dir: &Path) -> String {
    let out = dir.join(format!("plan.{format}"));
    let o = out.display().to_string();
    let (code, _, err) = wxplan(&["export", mission, "--algo", "optimal", "--format", format, "-o", &o]);
    assert_eq!(code, 0, "export {format}: {err}");
    std::fs::read_to_string(&out).expect("read export")
}

/// The waypoints' altitudes of a WPL file (line 0, home, left out).
fn wpl_altitudes(text: &str) -> Vec<f64> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    lines
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 12, "{l}");
            f[10].parse::<f64>().expect("altitude")
        })
        .collect()
}

fn plan_altitudes(text: &str) -> Vec<f64> {
    let v: Value = serde_json::from_str(text).expect(".plan JSON");
    v["mission"]["items"]
        .as_array()
        .expect("items")
        .iter()
        .map(|it| {
            let a = num(&it["Altitude"]);
            assert_eq!(num(&it["params"][6]), a);
            assert_eq!(num(&it["AMSLAltAboveTerrain"]), a);
            a
        })
        .collect()
}

fn geojson_waypoints(text: &str) -> Vec<(f64, DateTime<Utc>)> {
    let v: Value = serde_json::from_str(text).expect("GeoJSON");
    v["features"]
        .as_array()
        .expect("features")
        .iter()
        .filter(|f| f["properties"]["kind"] == "waypoint")
        .map(|f| (num(&f["geometry"]["coordinates"][2]), time(&f["properties"]["eta"])))
        .collect()
}

fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

fn check_mission(weather: &str) {
    let dir = scratch(weather);
    let m = levels_mission(&dir, weather);
    let v = json(&["plan", &m, "--json", "--algo", "optimal"]);
    assert_eq!(v["weather"], weather);
    let want = check_waypoints(&v, &LEVELS);
    let levels: Vec<f64> = path_points(&v).iter().map(|p| p.2).collect();
    eprintln!(
        "{weather}: {} path points, levels flown {:?}, {} waypoints at {:?}, arrival {} h",
        levels.len(),
        {
            let mut l = levels.clone();
            l.dedup();
            l
        },
        want.len(),
        want.iter().map(|w| w.0).collect::<Vec<_>>(),
        v["arrival_h"]
    );
    let wpl = wpl_altitudes(&exported(&m, "wpl", &dir));
    let plan = plan_altitudes(&exported(&m, "qgc-plan", &dir));
    let geo = geojson_waypoints(&exported(&m, "geojson", &dir));
    assert_eq!(wpl.len(), want.len());
    assert_eq!(plan.len(), want.len());
    assert_eq!(geo.len(), want.len());
    for (k, (alt, eta)) in want.iter().enumerate() {
        assert_eq!(wpl[k], round2(*alt), "WPL waypoint {k}");
        assert_eq!(plan[k], round2(*alt), ".plan waypoint {k}");
        assert_eq!(geo[k].0, round2(*alt), "GeoJSON waypoint {k}");
        assert!((geo[k].1 - *eta).num_milliseconds().abs() < 1000, "GeoJSON ETA {k}");
    }

    // upload sends the same altitudes, home first for ArduPilot.
    let (addr, vehicle) = serve(Answer::Accept);
    let link = format!("udpout:{addr}");
    // The fake vehicle is an armed ArduPlane in AUTO: replacing its mission
    // needs --in-flight (issue 21's checks).
    let (code, out, err) = wxplan(&[
        "upload",
        &m,
        "--algo",
        "optimal",
        "--link",
        &link,
        "--timeout",
        "60",
        "--in-flight",
    ]);
    assert_eq!(code, 0, "stdout {out} stderr {err}");
    let got = vehicle.join().expect("vehicle");
    assert_eq!(got.len(), want.len() + 1, "home and the waypoints");
    assert_eq!(got[0].z, 6000.0);
    for (k, (alt, _)) in want.iter().enumerate() {
        assert_eq!(got[k + 1].z, *alt as f32, "uploaded item {}", k + 1);
    }
}

#[test]
fn a_3d_plan_exports_and_uploads_at_its_levels_and_times_on_evolving_weather() {
    check_mission("evolving");
}

#[test]
fn a_3d_plan_exports_and_uploads_at_its_levels_and_times_on_frozen_weather() {
    check_mission("frozen");
}

/// JGN-FOC over 4000/5000/6000 m from its 6000 m on frozen weather: the
/// 3D optimum's route, checked at the one altitude of the mission as the
/// export did, meets a cell blocked there (the export refused it: "the grid
/// path's move into row 21, col 89 itself crosses a blocked cell"); checked
/// at the levels the plan flies it is clear, and the plan exports at them.
#[test]
fn the_frozen_3d_optimum_exports_where_the_missions_own_altitude_is_blocked() {
    let dir = scratch("jgn-frozen");
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/jgn-foc.toml")).expect("mission");
    let alt = "altitude_m = 6000.0\n";
    assert!(base.contains(alt));
    let text = base.replacen(
        alt,
        &format!("{alt}levels_m = [4000.0, 5000.0, 6000.0]\nmax_level_changes = 4\n"),
        1,
    );
    let p = dir.join("jgn-levels.toml");
    std::fs::write(&p, text).expect("write mission");
    let m = p.display().to_string();

    let mut setup = wxplan::report::Setup::load(&p).expect("mission");
    wxplan::engine::prepare(&mut setup, wxplan::planner::Algorithm::Optimal, None).expect("budget");
    let req = wxplan::engine::Request {
        algo: wxplan::planner::Algorithm::Optimal,
        seed: 1,
        optimum: false,
        fence: false,
        route: true,
        deadline: wxplan::deadline::Deadline::none(),
    };
    let planned = wxplan::engine::plan(&setup, &req).expect("plan");
    let found = planned.feasible().expect("a feasible 3D optimum");
    assert!(planned.outcome.proven_optimal);
    let at_one_altitude = wxplan::route::build(&setup.grid, &found.path);
    assert!(
        !at_one_altitude.flyable(),
        "the case needs a route blocked at the mission's altitude"
    );
    let flight = planned.flight.as_ref().expect("a route");
    assert!(flight.route.flyable(), "{:?}", flight.route.fallback);

    let v = json(&["plan", &m, "--json", "--algo", "optimal"]);
    let want = check_waypoints(&v, &LOW_LEVELS);
    let wpl = wpl_altitudes(&exported(&m, "wpl", &dir));
    assert_eq!(wpl, want.iter().map(|w| round2(w.0)).collect::<Vec<_>>());
}
