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
/// A mission whose `.plan` carries a fence (seed 2: one polygon of 40 vertices).
const FENCED: &str = "missions/jgn-foc.toml";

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
        .args(["tests/link_vehicle.py", "--drop", "2", "--disarmed", "--out"])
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

/// A pymavlink vehicle in `mode` (tests/link_vehicle.py --mode), with its
/// port; `extra` are further arguments.
fn vehicle(py: &PathBuf, mode: &str, extra: &[&str], out: &std::path::Path) -> (std::process::Child, u16) {
    let mut child = Command::new(py)
        .args(["tests/link_vehicle.py", "--disarmed", "--mode", mode, "--out"])
        .arg(out)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the pymavlink vehicle");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("the vehicle's port");
    (child, first.trim().parse().expect("a port number"))
}

/// `wxplan upload` of the test mission to the vehicle on `port`.
fn upload(port: u16, extra: &[&str]) -> std::process::Output {
    upload_mission(MISSION, port, extra)
}

fn upload_mission(mission: &str, port: u16, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["upload", mission, "--link", &format!("udpout:127.0.0.1:{port}")])
        .args(["--seed", "2", "--timeout", "120"])
        .args(extra)
        .output()
        .expect("run wxplan upload")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wxplan-link-py-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A faulty vehicle: the upload fails with exit 1 and one line on stderr
/// that contains `want`; nothing on stdout claims success.
fn fails_with(mode: &str, want: &[&str]) {
    let Some(py) = python() else { return };
    let dir = temp(mode);
    let (mut v, port) = vehicle(&py, mode, &["--stay", "--seconds", "60"], &dir.join("items.json"));
    let out = upload(port, &[]);
    let _ = v.kill();
    let _ = v.wait();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{mode}: exit 1 expected: {stdout}{stderr}");
    assert!(
        !stdout.contains("uploaded") && !stdout.contains("verified"),
        "{mode}: no success claimed: {stdout}"
    );
    assert_eq!(stderr.lines().count(), 1, "{mode}: one line: {stderr}");
    for w in want {
        assert!(stderr.contains(w), "{mode}: {w:?} not in {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_vehicle_that_acks_before_requesting_fails() {
    fails_with("ack-early", &["MAV_MISSION_ACCEPTED after only 0 of", "not an upload"]);
}

#[test]
fn a_vehicle_that_acks_after_half_fails() {
    // kmg-dlc seed 2 uploads home and 10 waypoints: the ack comes after 5.
    fails_with("ack-half", &["MAV_MISSION_ACCEPTED after only 5 of 11"]);
}

#[test]
fn a_foreign_ack_is_ignored_and_the_upload_fails() {
    fails_with(
        "foreign-ack",
        &[
            "all 11 items were sent but no MISSION_ACK addressed to us came",
            "ignored MISSION_ACK (MAV_MISSION_TYPE_MISSION) addressed to 255/190",
        ],
    );
}

#[test]
fn a_changed_read_back_fails() {
    fails_with(
        "readback-changed",
        &["accepted, not verified: read-back: item 5 (from 0) differs: at 32.0010000,"],
    );
}

/// Every third item and read-back request is lost: the resends carry the
/// upload and the read-back through, and it ends verified.
#[test]
fn a_lossy_vehicle_is_verified_after_resends() {
    let Some(py) = python() else { return };
    let dir = temp("drop-third");
    let (mut v, port) = vehicle(&py, "drop-third", &[], &dir.join("items.json"));
    let out = upload(port, &[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let _ = v.kill();
        let _ = v.wait();
        panic!("upload to a lossy vehicle failed: {stderr}");
    }
    assert!(v.wait().expect("vehicle exits").success());
    assert!(stdout.contains("11 mission items uploaded"), "{stdout}");
    assert!(stdout.contains("resent, verified"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A good vehicle: the upload ends "verified", from our own identity (not
/// 255/190), and `wxplan download` writes back the WPL file `wxplan export`
/// writes: every field byte for byte, latitude and longitude as MAVLink
/// carries them (degrees times 1e7: within half of 1e-7 of the export's
/// 8 decimals, which no upload can carry).
#[test]
fn upload_is_verified_and_download_reproduces_the_wpl() {
    let Some(py) = python() else { return };
    let dir = temp("download");
    let json = dir.join("items.json");
    let (mut v, port) = vehicle(&py, "normal", &["--stay"], &json);
    let out = upload(port, &[]);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let file = dir.join("back.waypoints");
    let down = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["download", "--link", &format!("udpout:127.0.0.1:{port}"), "-o"])
        .arg(&file)
        .args(["--timeout", "60"])
        .output()
        .expect("run wxplan download");
    let _ = v.kill();
    let _ = v.wait();
    assert!(out.status.success(), "upload failed: {stderr}");
    assert!(stdout.contains("accepted, verified"), "{stdout}");
    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("items file")).expect("json");
    assert_eq!(
        got["senders"],
        serde_json::json!(["245/190"]),
        "our own identity: {got}"
    );
    assert!(
        down.status.success(),
        "download failed: {}",
        String::from_utf8_lossy(&down.stderr)
    );
    let wpl = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["export", MISSION, "--format", "wpl", "--seed", "2"])
        .output()
        .expect("run wxplan export");
    assert!(wpl.status.success());
    let back = std::fs::read_to_string(&file).expect("the downloaded file");
    let want = String::from_utf8_lossy(&wpl.stdout).to_string();
    assert_eq!(back.lines().count(), want.lines().count(), "{back}");
    for (k, (b, w)) in back.lines().zip(want.lines()).enumerate() {
        if k == 0 {
            assert_eq!(b, w);
            continue;
        }
        let (bf, wf): (Vec<&str>, Vec<&str>) = (b.split('\t').collect(), w.split('\t').collect());
        assert_eq!(bf.len(), 12, "{b}");
        for (i, (x, y)) in bf.iter().zip(&wf).enumerate() {
            if i == 8 || i == 9 {
                // The item carries the plan's degrees rounded to 1e-7; the
                // export's text, the same degrees rounded to 1e-8.
                let (got, want): (f64, f64) = (x.parse().expect("a number"), y.parse().expect("a number"));
                assert!(x.ends_with('0'), "line {k} field {i}: 7 decimals carried: {b}");
                assert!((got - want).abs() <= 0.55e-7 + 1e-12, "line {k} field {i}: {b} vs {w}");
            } else {
                assert_eq!(x, y, "line {k} field {i}: {b} vs {w}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--fence` uploads the `.plan`'s exclusion polygons as the fence, and
/// `--sysid`/`--compid` say who we are.
#[test]
fn fence_upload_carries_the_plan_polygons() {
    let Some(py) = python() else { return };
    let dir = temp("fence");
    let json = dir.join("items.json");
    let (mut v, port) = vehicle(&py, "normal", &["--uploads", "2"], &json);
    let out = upload_mission(FENCED, port, &["--fence", "--sysid", "200", "--compid", "191"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let _ = v.kill();
        let _ = v.wait();
        panic!("upload --fence failed: {stderr}");
    }
    assert!(v.wait().expect("vehicle exits").success());
    let plan = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["export", FENCED, "--format", "qgc-plan", "--seed", "2", "--fence"])
        .output()
        .expect("run wxplan export");
    assert!(plan.status.success(), "{}", String::from_utf8_lossy(&plan.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&plan.stdout).expect("plan json");
    let polygons = doc["geoFence"]["polygons"].as_array().expect("polygons");
    assert!(
        !polygons.is_empty(),
        "the test mission has blocked regions near the route"
    );
    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("items file")).expect("json");
    assert_eq!(got["senders"], serde_json::json!(["200/191"]));
    let fence = got["fence"].as_array().expect("fence items");
    let want: Vec<(f64, f64, usize)> = polygons
        .iter()
        .flat_map(|p| {
            let ring = p["polygon"].as_array().expect("ring");
            ring.iter()
                .map(|v| {
                    (
                        v[0].as_f64().unwrap_or(f64::NAN),
                        v[1].as_f64().unwrap_or(f64::NAN),
                        ring.len(),
                    )
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(fence.len(), want.len(), "one fence item per polygon vertex");
    for (i, (f, w)) in fence.iter().zip(&want).enumerate() {
        assert_eq!(
            f["command"], 5002,
            "item {i}: MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION"
        );
        assert_eq!(f["mission_type"], 1, "item {i}: MAV_MISSION_TYPE_FENCE");
        assert_eq!(f["params"][0].as_f64(), Some(w.2 as f64), "item {i}: vertex count");
        assert!((f["lat"].as_f64().unwrap_or(f64::NAN) - w.0).abs() < 1.5e-7, "item {i}");
        assert!((f["lon"].as_f64().unwrap_or(f64::NAN) - w.1).abs() < 1.5e-7, "item {i}");
    }
    assert_eq!(
        stdout.matches("verified").count(),
        2,
        "mission and fence verified: {stdout}"
    );
    assert!(
        stdout.contains(&format!("{} fence items uploaded", want.len())),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The checks before the upload: an armed vehicle keeps its mission unless
/// `--in-flight` is given, and the refusal is one line.
#[test]
fn an_armed_vehicle_is_refused_without_in_flight() {
    let Some(py) = python() else { return };
    let mut v = Command::new(&py)
        .args(["tests/link_vehicle.py", "--stay", "--seconds", "60"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the pymavlink vehicle");
    let mut first = String::new();
    BufReader::new(v.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("the vehicle's port");
    let port: u16 = first.trim().parse().expect("a port number");
    let out = upload(port, &[]);
    let _ = v.kill();
    let _ = v.wait();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("vehicle armed (AUTO): refusing to replace its mission in flight (--in-flight to allow)"),
        "{stderr}"
    );
    assert!(
        stdout.contains("check vehicle: vehicle a fixed wing, as planned"),
        "{stdout}"
    );
    assert!(stdout.contains("check position: vehicle position unknown"), "{stdout}");
}

/// MAVLink 2 signing against pymavlink's own (`setup_signing` with the
/// SHA-256 of a passphrase, as MAVProxy's `signing setup`): with the same
/// passphrase in `--signing-key` the upload is verified and every frame the
/// vehicle heard carried a good signature; a vehicle that requires signing
/// never hears an unsigned wxplan; frames signed with another key, and
/// unsigned ones under `--require-signing`, are refused and said so.
#[test]
fn signed_uploads_verify_and_foreign_or_unsigned_frames_are_refused() {
    let Some(py) = python() else { return };
    let dir = temp("signing");
    let key = dir.join("key.txt");
    std::fs::write(&key, "correct horse battery staple\n").expect("key");
    let k = key.to_string_lossy().into_owned();

    // Both sign with the same key and require it: verified.
    let out = dir.join("items.json");
    let (mut v, port) = vehicle(&py, "normal", &["--signing", "correct horse battery staple"], &out);
    let up = upload(port, &["--signing-key", &k, "--require-signing"]);
    let _ = v.wait();
    let stdout = String::from_utf8_lossy(&up.stdout);
    assert!(up.status.success(), "{stdout}{}", String::from_utf8_lossy(&up.stderr));
    assert!(stdout.contains("verified"), "{stdout}");
    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("items file")).expect("json");
    assert_eq!(got["badsig"], 0, "{got}");
    assert!(got["goodsig"].as_u64().unwrap_or(0) > 10, "{got}");

    // Fails within the timeout, in one line containing `want`.
    let refused = |vehicle_args: &[&str], ours: &[&str], want: &str| {
        let (mut v, port) = vehicle(
            &py,
            "normal",
            &[&["--stay", "--seconds", "30"], vehicle_args].concat(),
            &out,
        );
        let up = Command::new(env!("CARGO_BIN_EXE_wxplan"))
            .args(["upload", MISSION, "--link", &format!("udpout:127.0.0.1:{port}")])
            .args(["--seed", "2", "--timeout", "4"])
            .args(ours)
            .output()
            .expect("run wxplan upload");
        let _ = v.kill();
        let _ = v.wait();
        let stderr = String::from_utf8_lossy(&up.stderr);
        assert_eq!(up.status.code(), Some(1), "{vehicle_args:?} {ours:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains(want),
            "{vehicle_args:?} {ours:?}: {want:?} not in {stderr}"
        );
    };
    // A vehicle that requires signing ignores an unsigned ground station's
    // mission: we hear it (we check nothing without a key), it asks for
    // nothing.
    refused(
        &["--signing", "correct horse battery staple"],
        &[],
        "(0 of 11 items sent)",
    );
    // Another key: the vehicle hears us (it accepts anything), we refuse it.
    refused(
        &["--signing", "another key", "--accept-unsigned"],
        &["--signing-key", &k],
        "frames refused by the signing check",
    );
    // An unsigned vehicle under --require-signing.
    refused(
        &[],
        &["--signing-key", &k, "--require-signing"],
        "frames refused by the signing check",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
