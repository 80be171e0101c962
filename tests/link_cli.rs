//! `wxplan upload` against a fake vehicle: accepted (exit 0, the vehicle
//! holds the planned waypoints), denied, no vehicle, bad address.

mod link_support;

use std::process::Command;

use link_support::*;
use mavlink::dialects::common::*;
use wxplan::link::Autopilot;
use wxplan::link::items::route_items;
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

const MISSION: &str = "missions/classroom.toml";

fn upload(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .arg("upload")
        .args(args)
        .output()
        .expect("run wxplan");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn accepted_and_the_vehicle_holds_the_plan() {
    let (addr, vehicle) = serve(Answer::Accept);
    let link = format!("udpout:{addr}");
    // The fake vehicle is an ArduPlane in AUTO, armed: replacing its mission
    // in flight is asked for.
    let (code, out, err) = upload(&[
        MISSION,
        "--link",
        &link,
        "--seed",
        "3",
        "--timeout",
        "60",
        "--in-flight",
    ]);
    assert_eq!(code, 0, "stdout {out} stderr {err}");
    let got = vehicle.join().expect("vehicle");

    // What it should hold: the same plan's route waypoints, home first for ArduPilot.
    let setup = Setup::load(std::path::Path::new(MISSION)).expect("mission");
    let mut planner = Algorithm::Iiwd.planner(&setup.mission);
    let best = run(planner.as_mut(), &setup.grid, 3).best.expect("a path");
    let plan = wxplan::export::from_setup(&setup, &best.path, "iiwd", 3, false).expect("a route");
    let want = route_items(&plan, Autopilot::ArduPilot);
    assert!(want.len() >= 3);
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(
            (g.seq as usize, g.x, g.y, g.z),
            (i, w.lat_e7(), w.lon_e7(), w.alt_m as f32),
            "item {i}"
        );
        assert_eq!(g.frame, MavFrame::MAV_FRAME_GLOBAL);
    }
    assert!(
        out.contains(&format!(
            "{} mission items uploaded to system 1 (ArduPilot fixed wing)",
            want.len()
        )),
        "{out}"
    );
    assert!(
        out.contains(": accepted, verified (read back, equal item by item; "),
        "{out}"
    );
    assert!(err.is_empty(), "{err}");
}

#[test]
fn denied_exits_with_the_vehicles_reason() {
    let (addr, vehicle) = serve(Answer::Deny(MavMissionResult::MAV_MISSION_DENIED));
    let link = format!("udpout:{addr}");
    let (code, out, err) = upload(&[MISSION, "--link", &link, "--timeout", "60", "--in-flight"]);
    vehicle.join().expect("vehicle");
    assert_eq!(code, 1, "{out} {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(
            "denied by the vehicle: MAV_MISSION_DENIED (not accepting mission commands from this ground station)"
        ),
        "{err}"
    );
    assert!(err.starts_with(&format!("wxplan: {link}: upload of ")), "{err}");
}

#[test]
fn no_vehicle_and_bad_addresses_are_one_line() {
    // A port nothing answers on.
    let quiet = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind");
    let link = format!("udpout:{}", quiet.local_addr().expect("addr"));
    let (code, _, err) = upload(&[MISSION, "--link", &link, "--timeout", "1"]);
    assert_eq!(code, 1);
    assert_eq!(
        err.trim_end(),
        format!("wxplan: no vehicle: no heartbeat from a vehicle on {link} within 1 s")
    );

    let (code, _, err) = upload(&[MISSION, "--link", "udp-in:1.2.3.4:5", "--timeout", "1"]);
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("expected udpin:HOST:PORT (listen), udpout:HOST:PORT (send to) or tcp:HOST:PORT"),
        "{err}"
    );

    // An argument error (the one reading of --timeout every command shares).
    let (code, _, err) = upload(&[MISSION, "--link", &link, "--timeout=0"]);
    assert_eq!(code, 2);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--timeout") && err.contains("expected seconds, more than 0"),
        "{err}"
    );

    // A TCP address nobody listens on says why.
    let closed = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    let port = closed.local_addr().expect("addr").port();
    drop(closed);
    let (code, _, err) = upload(&[MISSION, "--link", &format!("tcp:127.0.0.1:{port}"), "--timeout", "1"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("no heartbeat from a vehicle on tcp:127.0.0.1:") && err.contains("(TCP: "),
        "{err}"
    );
}

#[test]
fn a_silent_vehicle_times_out_with_a_target_system() {
    let (addr, vehicle) = serve(Answer::Silent);
    let link = format!("udpout:{addr}");
    let (code, _, err) = upload(&[
        MISSION,
        "--link",
        &link,
        "--timeout",
        "3",
        "--target-system",
        "1",
        "--in-flight",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("timeout: the upload did not finish within 3 s (0 of "),
        "{err}"
    );
    drop(vehicle);
    // Another target system is never the vehicle.
    let (addr, vehicle) = serve(Answer::Accept);
    let link = format!("udpout:{addr}");
    let (code, _, err) = upload(&[MISSION, "--link", &link, "--timeout", "2", "--target-system", "9"]);
    assert_eq!(code, 1);
    assert!(err.contains("no heartbeat from system 9 on"), "{err}");
    drop(vehicle);
}
