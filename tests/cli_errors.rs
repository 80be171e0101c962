//! Bad input: each gets a one-line error naming the file and field, and a
//! non-zero exit, never a panic.

mod cli;

use cli::wxplan;

use std::path::PathBuf;

use wxplan::meteo::Infeasible;
use wxplan::mission::Mission;
use wxplan::report::Setup;

fn temp_mission(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wxplan-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write mission");
    p
}

/// Runs `plan` on the mission text and checks the error's shape.
fn refused(name: &str, text: &str, expect: &[&str]) {
    let p = temp_mission(name, text);
    let path = p.to_string_lossy().into_owned();
    for args in [
        vec!["plan", &path],
        vec!["plan", &path, "--json"],
        vec!["grid", &path, "--json"],
    ] {
        let (code, _out, err) = wxplan(&args);
        assert_ne!(code, 0, "{args:?} should fail: {err}");
        assert!(!err.contains("panicked"), "{err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "one line expected, got {err:?}");
        assert!(err.contains(&path), "the error names the file: {err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: expected {e:?} in {err:?}");
        }
    }
}

#[test]
fn missing_file() {
    let (code, _, err) = wxplan(&["plan", "missions/no-such-mission.toml"]);
    assert_ne!(code, 0);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("missions/no-such-mission.toml") && err.contains("cannot read"),
        "{err}"
    );
}

#[test]
fn invalid_toml() {
    refused("invalid.toml", "name = \"x\"\n[uav\nairspeed_kmh = 1\n", &[":2:"]);
}

#[test]
fn unknown_key() {
    refused(
        "unknown.toml",
        "[uav]\nairspeed_kmh = 100\nmax_trun = 3\n",
        &[":3:", "max_trun"],
    );
}

#[test]
fn wrong_type() {
    refused(
        "type.toml",
        "[route]\naltitude_m = \"high\"\n",
        &[":2:", "route.altitude_m", "expected a number, got the text \"high\""],
    );
}

#[test]
fn coordinate_outside_the_grid() {
    refused(
        "offgrid.toml",
        "[route]\nstart = { lat = 10.0, lon = 102.5 }\n[grid]\nlat_min = 20.0\nlat_max = 40.0\nlon_min = 100.0\nlon_max = 125.0\n",
        &["route.start", "outside the grid"],
    );
}

#[test]
fn zero_or_negative_airspeed_and_resolution() {
    refused(
        "v0.toml",
        "[uav]\nairspeed_kmh = 0\n",
        &["uav.airspeed_kmh", "positive"],
    );
    refused(
        "vneg.toml",
        "[uav]\nairspeed_kmh = -120\n",
        &["uav.airspeed_kmh", "positive"],
    );
    refused(
        "r0.toml",
        "[grid]\nresolution_deg = 0\n",
        &["grid.resolution_deg", "expected a cell size in 0.001..10 degrees"],
    );
    refused(
        "rneg.toml",
        "[grid]\nresolution_deg = -0.5\n",
        &["grid.resolution_deg", "expected a cell size in 0.001..10 degrees"],
    );
}

#[test]
fn start_or_destination_in_an_infeasible_cell() {
    // Find an icing cell on the default mission's grid and start there.
    let setup = Setup::from_mission(Mission::default()).expect("default mission");
    let g = &setup.grid;
    let icing = (0..g.n_cells()).find(|&i| g.cells[i].blocked == Some(Infeasible::Icing));
    let Some(i) = icing else {
        panic!("the default mission's weather has no icing cell at 6000 m to test with");
    };
    let (lat, lon) = g.latlon(i);
    refused(
        "icing-start.toml",
        &format!("[route]\nstart = {{ lat = {lat}, lon = {lon} }}\n"),
        &["route.start", "icing"],
    );
    refused(
        "icing-dest.toml",
        &format!("[route]\ndest = {{ lat = {lat}, lon = {lon} }}\n"),
        &["route.dest", "icing"],
    );
    // Above the top of the synthetic levels there is no data at all.
    refused(
        "nodata.toml",
        "[route]\naltitude_m = 19000\n",
        &["route.start", "no data"],
    );
}

#[test]
fn no_feasible_path() {
    let p = temp_mission("short-range.toml", "[uav]\nl_max_km = 500\n");
    let path = p.to_string_lossy().into_owned();
    for algo in ["iiwd", "optimal"] {
        let (code, out, err) = wxplan(&["plan", &path, "--algo", algo, "--iterations", "5", "--json"]);
        assert_eq!(code, 2, "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(&path) && err.contains("no feasible path"), "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).expect("JSON still printed");
        assert_eq!(v["feasible"], serde_json::Value::Bool(false));
        assert_eq!(v["path"].as_array().map(|a| a.len()), Some(0));
    }
}

#[test]
fn bad_flags() {
    let (code, _, err) = wxplan(&["plan", "missions/kmg-dlc.toml", "--algo", "dijkstra"]);
    assert_ne!(code, 0);
    assert!(err.contains("dijkstra"), "{err}");
    let (code, _, err) = wxplan(&["plan", "missions/kmg-dlc.toml", "--iterations", "0"]);
    assert_ne!(code, 0);
    assert!(err.contains("--iterations"), "{err}");
}
