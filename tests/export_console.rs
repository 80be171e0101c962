//! The console's `w` on the real stack (`missions/classroom.toml`, its
//! weather and planners): before a plan it says there is none and writes
//! nothing; after one it writes the plan in every export format into the
//! export folder under fresh names; in fly mode it writes the plan in force
//! from the UAV's cell, its times of arrival counted from the simulated now.

mod common;

use std::path::{Path, PathBuf};

use common::run_script;
use serde_json::Value;
use wxplan::app::config::Config;
use wxplan::mission::Mission;
use wxplan::tui::{self, Engine, Prepared, Runtime};
use wxplan::ui::Theme;

fn runtime(dir: &Path) -> Runtime {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/classroom.toml");
    runtime_of(Mission::load(&path).unwrap_or_else(|e| panic!("{e}")), dir)
}

/// The console on `mission`'s real stack, exporting into `dir`.
fn runtime_of(mission: Mission, dir: &Path) -> Runtime {
    let engine = Engine::for_mission(&mission).unwrap_or_else(|e| panic!("{e}"));
    let config = Config::default();
    let p = Prepared {
        mission,
        settings: config.settings.clone(),
        config,
        theme: Theme {
            ascii: false,
            color: true,
            light: false,
        },
        seed: 1,
    };
    let mut rt = tui::runtime(&p, engine, (100, 30), true);
    rt.set_export_dir(dir);
    rt
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

fn first_waypoint(geojson: &Path) -> Value {
    let g: Value = serde_json::from_str(&std::fs::read_to_string(geojson).expect("geojson")).expect("JSON");
    g["features"]
        .as_array()
        .expect("features")
        .iter()
        .find(|f| f["properties"]["kind"] == "waypoint")
        .cloned()
        .expect("a waypoint")
}

#[test]
fn w_writes_the_plan_in_force_in_every_format() {
    let dir = std::env::temp_dir().join(format!("wxplan-export-console-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut rt = runtime(&dir);
    // No plan yet: one line, nothing written.
    run_script(&mut rt, "w\n");
    let msg = rt.app.message.clone().expect("a message");
    assert!(msg.starts_with("plan not written: no plan yet"), "{msg}");
    assert!(files(&dir).is_empty());

    run_script(&mut rt, "wait-done\nw\n");
    let msg = rt.app.message.clone().expect("a message");
    let stem = format!("classroom-{}-seed1", rt.app.run.algorithm.name());
    for ext in ["plan", "waypoints", "geojson", "kml"] {
        assert!(msg.contains(&format!("{stem}.{ext}")), "{msg}");
        assert!(dir.join(format!("{stem}.{ext}")).is_file(), "{msg}");
    }
    assert_eq!(msg.lines().count(), 1);
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{stem}.plan"))).expect("plan")).expect("JSON");
    assert_eq!(plan["fileType"], "Plan");
    let best = rt.app.run.best.clone().expect("a plan");
    let grid = rt.app.grid.clone().expect("a grid");
    let (la, lo) = grid.latlon(best.path[0]);
    assert_eq!(plan["mission"]["plannedHomePosition"][0], la);
    assert_eq!(plan["mission"]["plannedHomePosition"][1], lo);
    // Again: fresh names, the first files untouched.
    run_script(&mut rt, "w\n");
    assert_eq!(files(&dir).len(), 8);
    assert!(dir.join(format!("{stem}-2.kml")).is_file());

    // Fly mode: the remaining plan from the UAV's cell, at the simulated now.
    run_script(&mut rt, "p\nwait-flight-h 1\np\nw\n");
    let msg = rt.app.message.clone().expect("a message");
    let snap = rt.app.fly.as_ref().and_then(|f| f.snap.clone()).expect("a flight");
    assert!(snap.end.is_none(), "the flight is still under way");
    let geo = dir.join("classroom-flight-seed1.geojson");
    assert!(geo.is_file(), "{msg}");
    let wp0 = first_waypoint(&geo);
    let (la, lo) = snap.grid.latlon(snap.remaining[0]);
    let at = |k: usize| wp0["geometry"]["coordinates"][k].as_f64().expect("coordinate");
    assert!((at(0) - lo).abs() < 1e-7 && (at(1) - la).abs() < 1e-7, "{wp0}");
    let eta = chrono::DateTime::parse_from_rfc3339(wp0["properties"]["eta"].as_str().expect("eta")).expect("time");
    let want = rt.app.mission.route.takeoff + chrono::Duration::milliseconds((snap.t_h * 3.6e6).round() as i64);
    assert_eq!(eta, want);
    assert!(snap.t_h >= 1.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `w` took home's ground as 0 m where `wxplan export` takes the weather
/// source's terrain: on the GFS mission with relative altitudes the two
/// files disagreed by the ground height at Kunming.
#[test]
fn w_takes_home_elevation_from_the_weather_as_export_does() {
    let dir = std::env::temp_dir().join(format!("wxplan-export-console-gfs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/gfs-2011-01-15-china.toml");
    let mut mission = Mission::load(&path).unwrap_or_else(|e| panic!("{e}"));
    mission.export.altitude = wxplan::export::AltitudeRef::Relative;
    let source = wxplan::world::open_weather(&mission).unwrap_or_else(|e| panic!("{e}"));
    let mut rt = runtime_of(mission, &dir);
    run_script(&mut rt, "wait-done\nw\n");
    let msg = rt.app.message.clone().expect("a message");
    let best = rt.app.run.best.clone().expect("a plan");
    let grid = rt.app.grid.clone().expect("a grid");
    let (la, lo) = grid.latlon(best.path[0]);
    let ground = source
        .column(source.product_at(grid.params.valid_time), la, lo)
        .surface_m
        .expect("GFS has terrain");
    assert!(ground > 500.0, "Kunming's plateau: {ground} m");
    let stem = format!("gfs-2011-01-15-china-{}-seed1", rt.app.run.algorithm.name());
    let plan: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("{stem}.plan"))).unwrap_or_else(|e| panic!("{msg}: {e}")),
    )
    .expect("JSON");
    let items = plan["mission"]["items"].as_array().expect("items");
    let alt = items[0]["params"][6].as_f64().expect("altitude");
    let want = grid.params.altitude_m - ground;
    assert!(
        (alt - want).abs() < 0.5,
        "item altitude {alt} m, want {want} m above home"
    );
    assert_eq!(items[0]["frame"], 3, "relative to home");
    let _ = std::fs::remove_dir_all(&dir);
}
