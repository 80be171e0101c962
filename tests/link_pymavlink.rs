//! Interoperability: pymavlink plays the vehicle (MAVLink 2) and `wxplan
//! upload` sends it a mission; the items pymavlink decoded must equal the
//! waypoints uploaded, and every frame it heard must be MAVLink 2.
//!
//! `.ci/run` makes the virtual environment (.ci/venv, from
//! .ci/requirements.txt) and sets WXPLAN_PY to its python, so in CI a missing
//! pymavlink fails the test instead of skipping it. Unset (a local run), the
//! test skips with a note.
//!
//! The expected items: the waypoints the library computes for the upload
//! (`grid_path_items`, then `for_autopilot`). The flown route's WPL export is
//! on the route branch, not in main yet; once it lands the upload sends its
//! waypoints and this test compares with the WPL file line by line.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};

use wxplan::cli::upload::{for_autopilot, grid_path_items};
use wxplan::link::Autopilot;
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

const MISSION: &str = "missions/kmg-dlc.toml";

/// The venv's python (WXPLAN_PY), or `None` (with a note) when unset.
fn python() -> Option<PathBuf> {
    let Some(py) = std::env::var_os("WXPLAN_PY").map(PathBuf::from) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but WXPLAN_PY is not: .ci/run exports it"
        );
        eprintln!("skipped: WXPLAN_PY is not set (.ci/run sets it to .ci/venv/bin/python, with pymavlink)");
        return None;
    };
    let ok = Command::new(&py)
        .args(["-c", "import pymavlink"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok,
        "WXPLAN_PY={} cannot import pymavlink: .ci/run installs .ci/requirements.txt into .ci/venv",
        py.display()
    );
    Some(py)
}

#[test]
fn pymavlink_vehicle_receives_the_uploaded_waypoints() {
    let Some(py) = python() else { return };
    let dir = std::env::temp_dir().join(format!("wxplan-link-py-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join("items.json");
    let mut vehicle = Command::new(&py)
        .args(["tests/link_vehicle.py", "--drop", "2", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the pymavlink vehicle");
    let mut first = String::new();
    BufReader::new(vehicle.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("the vehicle's port");
    let port: u16 = first.trim().parse().expect("a port number");

    let link = format!("udpout:127.0.0.1:{port}");
    let result = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["upload", MISSION, "--link", &link, "--seed", "2", "--timeout", "120"])
        .output()
        .expect("run wxplan upload");
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    if !result.status.success() {
        let _ = vehicle.kill();
        let _ = vehicle.wait();
        panic!("wxplan upload failed: {stderr}");
    }
    let status = vehicle.wait().expect("vehicle exits");
    assert!(status.success(), "the pymavlink vehicle failed");
    assert!(stdout.contains("accepted"), "{stdout}");
    assert!(
        stdout.contains(", 1 resent"),
        "the dropped item was resent once: {stdout}"
    );

    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("items file")).expect("json");
    assert_eq!(got["mavlink2"], serde_json::Value::Bool(true), "every frame MAVLink 2");
    assert_eq!(got["dropped"], serde_json::Value::Bool(true));
    let items = got["items"].as_array().expect("items");

    let setup = Setup::load(std::path::Path::new(MISSION)).expect("mission");
    let mut planner = Algorithm::Iiwd.planner(&setup.mission);
    let best = run(planner.as_mut(), &setup.grid, 2).best.expect("a path");
    let want = for_autopilot(
        grid_path_items(&setup.grid, &best.path, setup.mission.route.altitude_m),
        Autopilot::ArduPilot,
    );
    assert_eq!(items.len(), want.len());
    for (i, (g, w)) in items.iter().zip(&want).enumerate() {
        let f = |k: &str| g[k].as_f64().unwrap_or(f64::NAN);
        assert_eq!(f("seq") as usize, i);
        assert_eq!(f("command"), 16.0, "MAV_CMD_NAV_WAYPOINT");
        assert_eq!(f("frame"), 0.0, "MAV_FRAME_GLOBAL (AMSL)");
        assert_eq!(f("mission_type"), 0.0);
        assert_eq!(f("autocontinue"), 1.0);
        assert!((f("lat") - w.lat).abs() < 1e-7, "item {i}: {} vs {}", f("lat"), w.lat);
        assert!((f("lon") - w.lon).abs() < 1e-7, "item {i}: {} vs {}", f("lon"), w.lon);
        assert!((f("alt") - w.alt_m).abs() < 1e-3, "item {i}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
