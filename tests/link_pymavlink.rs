//! Interoperability: pymavlink plays the vehicle (MAVLink 2) and `wxplan
//! upload` sends it a mission; the items pymavlink decoded must equal the
//! waypoints uploaded, and every frame it heard must be MAVLink 2.
//!
//! `.ci/run` makes the virtual environment (.ci/venv, from
//! .ci/requirements.txt) and sets WXPLAN_PY to its python, so in CI a missing
//! pymavlink fails the test instead of skipping it. Unset (a local run), the
//! test skips with a note.
//!
//! The expected items: the WPL file `wxplan export --format wpl` writes for
//! the same mission and seed, line by line (line 0 is home, ArduPilot's
//! item 0; each line's frame, command, latitude, longitude, altitude and
//! autocontinue).

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};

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

    let wpl = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["export", MISSION, "--format", "wpl", "--seed", "2"])
        .output()
        .expect("run wxplan export");
    assert!(wpl.status.success(), "{}", String::from_utf8_lossy(&wpl.stderr));
    let text = String::from_utf8_lossy(&wpl.stdout);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    let want: Vec<Vec<f64>> = lines
        .map(|l| {
            let f: Vec<f64> = l.split('\t').map(|x| x.parse().expect("a number")).collect();
            assert_eq!(f.len(), 12, "{l}");
            f
        })
        .collect();
    assert!(want.len() >= 3, "home and two waypoints at least: {text}");
    assert_eq!(items.len(), want.len(), "the items received are the WPL's lines");
    for (i, (g, w)) in items.iter().zip(&want).enumerate() {
        let f = |k: &str| g[k].as_f64().unwrap_or(f64::NAN);
        assert_eq!(f("seq") as usize, i);
        assert_eq!(w[0] as usize, i);
        assert_eq!(f("frame"), w[2], "item {i}: frame");
        assert_eq!(f("command"), w[3], "item {i}: command");
        assert_eq!(f("mission_type"), 0.0);
        assert_eq!(f("autocontinue"), w[11], "item {i}");
        // int32 degrees * 1e7 against the file's 8 decimals.
        assert!((f("lat") - w[8]).abs() < 1.5e-7, "item {i}: {} vs {}", f("lat"), w[8]);
        assert!((f("lon") - w[9]).abs() < 1.5e-7, "item {i}: {} vs {}", f("lon"), w[9]);
        assert!((f("alt") - w[10]).abs() < 0.01, "item {i}: {} vs {}", f("alt"), w[10]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Live flight through the binary: a key script flies the pymavlink
/// vehicle (it flies a straight line off the take-off plan), and the route
/// `u` uploads starts at the vehicle's cell.
#[test]
fn a_key_script_flies_the_pymavlink_vehicle_and_uploads_from_its_cell() {
    let Some(py) = python() else { return };
    let dir = std::env::temp_dir().join(format!("wxplan-link-py-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join("items.json");
    let mut vehicle = Command::new(&py)
        .args([
            "tests/link_vehicle.py",
            "--fly",
            "--start",
            "28.0,103.0",
            "--track",
            "60",
            "--out",
        ])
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
    let keys = dir.join("live.keys");
    std::fs::write(
        &keys,
        "wait-link\nwait-done\np\nwait-steps 5\nu\ny\nwait-upload\nscreen\n",
    )
    .expect("script");
    let result = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["tui", MISSION, "--link", &format!("udpout:127.0.0.1:{port}")])
        .args(["--size", "140x44", "--timeout", "120", "--keys"])
        .arg(&keys)
        .output()
        .expect("run the console");
    let screen = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    if !result.status.success() {
        let _ = vehicle.kill();
        let _ = vehicle.wait();
        panic!("the console failed: {stderr}");
    }
    let status = vehicle.wait().expect("vehicle exits");
    assert!(status.success(), "the pymavlink vehicle failed");
    assert!(stderr.is_empty(), "no warnings: {stderr}");
    assert!(screen.contains("flight      live"), "{screen}");
    assert!(screen.contains("off-plan       28.00N 103.00E"), "{screen}");
    assert!(screen.contains("upload accepted by the vehicle"), "{screen}");
    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("items file")).expect("json");
    let items = got["items"].as_array().expect("items");
    assert!(items.len() >= 3, "{items:?}");
    // Item 0 is home (ArduPilot), item 1 the first waypoint: the vehicle's cell.
    let f = |i: usize, k: &str| items[i][k].as_f64().unwrap_or(f64::NAN);
    assert!(
        (f(1, "lat") - 28.0).abs() < 1e-6 && (f(1, "lon") - 103.0).abs() < 1e-6,
        "{:?}",
        items[1]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
