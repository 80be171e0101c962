//! The command-line contracts of 4D planning: `grid --valid --altitude`,
//! `plan --json` with `t_h` and `level_m` per point and the products used,
//! and one-line errors for bad input (levels, climb rate, a horizon shorter
//! than the flight, one product asked to evolve).

mod cli;

use cli::wxplan;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use chrono::{DateTime, Utc};
use serde_json::Value;

use wxplan::evolve::build::{self, Grids};
use wxplan::mission::Mission;
use wxplan::planner::RunCtl;
use wxplan::weather::synthetic::Synthetic;
use wxplan::weather::{Column, SourceInfo, WeatherSource};
use wxplan::world::MissionWorld;

/// A small mission (0.5 degree cells, a short route) with `extra` TOML
/// appended to its sections, written to a file of its own.
fn mission(name: &str, route_extra: &str, uav_extra: &str, tail: &str) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
[route]
start = {{ name = "A", lat = 25.0, lon = 102.5 }}
dest = {{ name = "B", lat = 27.5, lon = 107.0 }}
altitude_m = 6000.0
takeoff = 2020-05-26T00:00:00Z
{route_extra}
[grid]
resolution_deg = 0.5
margin_deg = 1.0
[uav]
airspeed_kmh = 120.0
{uav_extra}
{tail}
"#
    );
    let dir = std::env::temp_dir().join(format!("wxplan-evolve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write mission");
    path
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = wxplan(args);
    assert_eq!(code, 0, "wxplan {args:?}: {err}");
    serde_json::from_str(&out).expect("JSON")
}

#[test]
fn grid_prints_the_product_valid_at_a_time_and_altitude() {
    let m = mission("grid-valid", "", "", "");
    let m = m.to_str().expect("utf-8 path");
    let at0 = json(&["grid", m, "--json"]);
    let at3 = json(&[
        "grid",
        m,
        "--json",
        "--valid",
        "2020-05-26T03:00:00Z",
        "--altitude",
        "4500",
    ]);
    assert!(
        at3["valid_time"]
            .as_str()
            .is_some_and(|t| t.starts_with("2020-05-26T03:00")),
        "{}",
        at3["valid_time"]
    );
    assert_eq!(at3["altitude_m"].as_f64(), Some(4500.0));
    assert_ne!(at0["u_ms"], at3["u_ms"]);
    let same = json(&["grid", m, "--json", "--valid", "2020-05-26T00:00:00Z"]);
    assert_eq!(same["u_ms"], at0["u_ms"]);
    let (code, _, err) = wxplan(&["grid", m, "--json", "--valid", "2020-05-26T04:00:00Z"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("no product is valid then") && err.contains("2020-05-26T03:00Z"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

/// Checks the points of a 4D `plan --json`: times from 0 increasing to
/// the flight time, levels among `levels`, products listed from take-off.
fn check_points(v: &Value, levels: &[f64]) {
    assert_eq!(v["feasible"], Value::Bool(true), "{v}");
    let path = v["path"].as_array().expect("path");
    assert!(path.len() >= 2);
    let t: Vec<f64> = path.iter().map(|p| p["t_h"].as_f64().expect("t_h")).collect();
    assert_eq!(t[0], 0.0);
    assert!(t.windows(2).all(|w| w[1] > w[0]), "{t:?}");
    let time = v["metrics"]["flight_time_h"].as_f64().expect("time");
    assert!((t[t.len() - 1] - time).abs() < 1e-9, "{t:?} {time}");
    for p in path {
        let l = p["level_m"].as_f64().expect("level_m");
        assert!(levels.contains(&l), "{l}");
    }
    let products = v["products"].as_array().expect("products");
    assert!(!products.is_empty());
    assert_eq!(products[0]["t_h"].as_f64(), Some(0.0));
    assert_eq!(products[0]["valid_time"].as_str(), Some("2020-05-26T00:00:00Z"));
}

#[test]
fn plan_json_on_evolving_weather_and_levels_carries_times_and_levels() {
    let ev = mission("plan-evolving", "", "", "[planning]\nweather = \"evolving\"\n");
    let ev = ev.to_str().expect("utf-8 path");
    let v = json(&["plan", ev, "--json", "--algo", "optimal"]);
    check_points(&v, &[6000.0]);
    assert_eq!(v["weather"], "evolving");
    let products = v["products"].as_array().expect("products");
    let last = products.last().and_then(|p| p["t_h"].as_f64()).expect("last product");
    assert!(last >= v["metrics"]["flight_time_h"].as_f64().expect("time"));
    assert!(products.len() >= 2, "a flight of hours crosses products: {products:?}");
    // The frozen plan of another heuristic, flown on the same weather: never
    // faster than the 4D optimum when it is feasible.
    let (_, out, _) = wxplan(&["plan", ev, "--json", "--algo", "qlearn", "--iterations", "20"]);
    let ql: Value = serde_json::from_str(&out).expect("JSON");
    assert!(
        ql["planned_on"].as_str().is_some_and(|s| s.starts_with("frozen")),
        "{}",
        ql["planned_on"]
    );
    if ql["feasible"] == Value::Bool(true) {
        let (a, o) = (
            ql["metrics"]["flight_time_h"].as_f64(),
            v["metrics"]["flight_time_h"].as_f64(),
        );
        assert!(a >= o.map(|o| o - 1e-9), "{a:?} {o:?}");
    }
    let lv = mission(
        "plan-levels",
        "levels_m = [4500.0, 6000.0, 7500.0]\nmax_level_changes = 2",
        "climb_rate_ms = 5.0",
        "[planning]\nweather = \"evolving\"\n",
    );
    let lv = lv.to_str().expect("utf-8 path");
    let v3 = json(&["plan", lv, "--json", "--algo", "optimal"]);
    check_points(&v3, &[4500.0, 6000.0, 7500.0]);
    assert_eq!(v3["path"][0]["level_m"].as_f64(), Some(6000.0));
    assert!(v3["level_changes"].as_u64().is_some_and(|c| c <= 2));
    // More levels to choose from never make the optimum slower.
    let (t1, t3) = (
        v["metrics"]["flight_time_h"].as_f64(),
        v3["metrics"]["flight_time_h"].as_f64(),
    );
    assert!(t3 <= t1.map(|t| t + 1e-9), "{t3:?} {t1:?}");
    let iiwd = json(&["plan", lv, "--json", "--algo", "iiwd", "--iterations", "10"]);
    check_points(&iiwd, &[4500.0, 6000.0, 7500.0]);
    assert!(iiwd["metrics"]["flight_time_h"].as_f64() >= t3.map(|t| t - 1e-9));
    // ACO and GA plan on the time-dependent graph too, over the levels.
    for algo in ["aco", "ga"] {
        for (mission, levels, optimum) in [(ev, &[6000.0][..], t1), (lv, &[4500.0, 6000.0, 7500.0][..], t3)] {
            let h = json(&["plan", mission, "--json", "--algo", algo, "--iterations", "20"]);
            assert_eq!(h["planned_on"], "time-dependent graph", "{algo}: {}", h["planned_on"]);
            assert_eq!(h["algorithm"], algo, "{}", h["algorithm"]);
            check_points(&h, levels);
            assert!(
                h["metrics"]["flight_time_h"].as_f64() >= optimum.map(|t| t - 1e-9),
                "{algo}: {} before the optimum {optimum:?}",
                h["metrics"]["flight_time_h"]
            );
        }
    }
}

#[test]
fn bad_input_is_one_line_naming_the_field() {
    for (name, route, uav, tail, want) in [
        ("empty-levels", "levels_m = []", "", "", "route.levels_m"),
        (
            "unsorted-levels",
            "levels_m = [6000.0, 4500.0]",
            "",
            "",
            "route.levels_m",
        ),
        (
            "start-not-a-level",
            "levels_m = [4500.0, 7500.0]",
            "",
            "",
            "route.altitude_m",
        ),
        (
            "climb-zero",
            "levels_m = [4500.0, 6000.0]",
            "climb_rate_ms = 0.0",
            "",
            "uav.climb_rate_ms",
        ),
        (
            "bad-weather-mode",
            "",
            "",
            "[planning]\nweather = \"thawed\"\n",
            "thawed",
        ),
    ] {
        let m = mission(name, route, uav, tail);
        let (code, _, err) = wxplan(&["plan", m.to_str().expect("utf-8 path"), "--algo", "optimal"]);
        assert_ne!(code, 0, "{name}");
        assert!(err.contains(want), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
    }
}

/// The GFS file beside the checkout (or in /work/shared/data), if present.
fn gfs() -> Option<PathBuf> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    [repo.join("../shared/data"), PathBuf::from("/work/shared/data")]
        .into_iter()
        .map(|d| d.join("gfs.t12z.pgrbf120.2p5deg.grib2"))
        .find(|p| p.exists())
}

#[test]
fn one_grib_product_cannot_evolve() {
    let Some(file) = gfs() else {
        eprintln!("SKIPPED: the GFS file is not in ../shared/data (nor /work/shared/data)");
        return;
    };
    let text = format!(
        r#"name = "gfs-evolving"
[route]
start = {{ name = "KMG", lat = 25.00, lon = 102.50 }}
dest = {{ name = "DLC", lat = 38.96, lon = 121.54 }}
altitude_m = 4000.0
takeoff = 2011-01-15T12:00:00Z
[grid]
resolution_deg = 0.25
margin_deg = 3.0
[weather]
source = "grib"
files = [{:?}]
[planning]
weather = "evolving"
"#,
        file.to_str().expect("utf-8 path")
    );
    let dir = std::env::temp_dir().join(format!("wxplan-evolve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("gfs-evolving.toml");
    std::fs::write(&path, text).expect("write mission");
    let (code, _, err) = wxplan(&["plan", path.to_str().expect("utf-8 path"), "--algo", "optimal"]);
    assert_ne!(code, 0);
    assert!(err.contains("evolving needs at least two products"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

/// The synthetic weather cut to its first `n` products.
struct Cut {
    inner: Synthetic,
    n: usize,
}

impl WeatherSource for Cut {
    fn info(&self) -> SourceInfo {
        self.inner.info()
    }
    fn valid_times(&self) -> &[DateTime<Utc>] {
        &self.inner.valid_times()[..self.n]
    }
    fn column(&self, product: usize, lat: f64, lon: f64) -> Column {
        self.inner.column(product, lat, lon)
    }
}

#[test]
fn a_horizon_shorter_than_the_flight_is_refused_with_the_figures() {
    let path = mission("short-horizon", "", "", "[planning]\nweather = \"evolving\"\n");
    let mut m = Mission::load(&path).expect("mission");
    // KMG to DLC: about 2100 km, many hours even at the fastest winds.
    m.route.dest.lat = 38.96;
    m.route.dest.lon = 121.54;
    let source = Arc::new(Cut {
        inner: Synthetic::new(m.weather.seed, m.route.takeoff),
        n: 3,
    });
    let grids = Grids::new(Arc::new(MissionWorld::new(m.clone(), source)));
    let base = grids.grid(0, m.route.altitude_m).expect("grid");
    let err = match build::optimum(&grids, &base, 0.0, &mut RunCtl::default()) {
        Ok((r, _)) => panic!("planned past the horizon: {:?}", r.best.map(|p| p.eval.arrival_h)),
        Err(e) => e,
    };
    assert!(
        matches!(err, build::BuildError::HorizonTooShort { left_h, .. } if (left_h - 6.0).abs() < 1e-9),
        "{err:?}"
    );
    let err = err.to_string();
    assert!(
        err.contains("forecast horizon is shorter than the flight") && err.contains("6.0 h"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// A flight on evolving weather plans (before take-off and at every new
/// product) on the issued product's own evolution, and says so per replan;
/// a flight with levels to choose says in one line that it stays at its
/// altitude; a frozen mission's replans are frozen.
#[test]
fn fly_replans_on_the_evolving_weather_and_says_so() {
    let ev = mission("fly-evolving", "", "", "[planning]\nweather = \"evolving\"\n");
    let ev = ev.to_str().expect("utf-8 path");
    let (code, out, err) = wxplan(&["fly", ev, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("note:"), "{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(v["reached"], Value::Bool(true), "{out}");
    let replans = v["replans"].as_array().expect("replans");
    assert!(!replans.is_empty(), "{out}");
    for r in replans {
        assert_eq!(r["evolving"], Value::Bool(r["found"] == Value::Bool(true)), "{r}");
    }
    let frozen = mission("fly-frozen", "", "", "");
    let (code, out, err) = wxplan(&["fly", frozen.to_str().expect("utf-8 path"), "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("note:"), "{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    let replans = v["replans"].as_array().expect("replans");
    assert!(!replans.is_empty(), "{out}");
    assert!(replans.iter().all(|r| r["evolving"] == Value::Bool(false)), "{out}");
    let lv = mission(
        "fly-levels",
        "levels_m = [4500.0, 6000.0, 7500.0]",
        "climb_rate_ms = 5.0",
        "",
    );
    let (code, out, err) = wxplan(&["fly", lv.to_str().expect("utf-8 path")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("reached the destination"), "{out}");
    let notes: Vec<&str> = err.lines().filter(|l| l.contains("note:")).collect();
    assert_eq!(notes.len(), 1, "{err}");
    assert!(notes[0].contains("stays at route.altitude_m (6000 m)"), "{err}");
}
