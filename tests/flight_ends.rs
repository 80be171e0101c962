//! Flights that always end: a start inside a hazard's core is refused in one
//! line; a UAV that cannot move holds in place with the clock running, so a
//! hazard that covers it passes; the simulated-time limit (`[flight]
//! max_time_h`) and the wall-clock limit (`fly --timeout`) end a flight
//! with a one-line reason.

mod cli;

use cli::{scratch, wxplan};

fn file(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p.to_string_lossy().into_owned()
}

/// The classroom mission with `extra` added to its `[flight]` section.
fn mission_with(dir: &std::path::Path, extra: &str) -> String {
    let base =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/missions/classroom.toml")).expect("mission");
    assert!(
        !base.contains("[flight]"),
        "the classroom mission grew a [flight] section"
    );
    file(dir, "m.toml", &format!("{base}\n[flight]\n{extra}\n"))
}

fn one_line(err: &str) {
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_start_inside_a_hazard_core_is_refused_in_one_line() {
    let d = scratch("core");
    // Khovd, the classroom mission's start, inside a 60 km core.
    let events = file(
        &d,
        "ev.toml",
        "[[hazard]]\nname = \"cell over Khovd\"\nlat = 48.1\nlon = 91.7\nradius_km = 150\ncore_km = 60\n",
    );
    let (code, out, err) = wxplan(&["fly", "missions/classroom.toml", "--events", &events, "--timeout", "60"]);
    assert_ne!(code, 0, "{out}");
    one_line(&err);
    assert!(
        err.contains("the start lies inside the core of hazard `cell over Khovd`"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_uav_that_cannot_move_holds_with_the_clock_running_until_the_hazard_passes() {
    let d = scratch("hold");
    // A core appears beside the start just after take-off, for 0.2 h: the
    // plan's first move would come within it, so the UAV replans and then
    // holds, its clock running, until the hazard is gone (before, it
    // replanned at t = 0 until max_steps and the hazard never passed).
    let events = file(
        &d,
        "ev.toml",
        "[[hazard]]\nname = \"pop-up\"\nlat = 48.0\nlon = 91.9\nradius_km = 200\ncore_km = 90\nappears_h = 0.01\nlasts_h = 0.2\n",
    );
    // Before, the replans at t = 0 went on until max_steps.
    let mission = mission_with(&d, "max_steps = 200");
    let (code, out, err) = wxplan(&["fly", &mission, "--events", &events, "--json", "--timeout", "600"]);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"));
    assert_eq!(code, 0, "ended: {} {err}", report["ended"]);
    assert_eq!(report["reached"], true);
    // It replanned at t = 0 (the stall), then flew on once the clock had
    // moved past the hazard, without entering its core.
    let replans = report["replans"].as_array().expect("replans");
    assert!(
        replans
            .iter()
            .take(2)
            .all(|r| r["t_h"] == 0.0 && r["reason"] == "stalled"),
        "{replans:?}"
    );
    assert_eq!(report["hazards"][0]["entered_core"], false);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_simulated_and_the_wall_clock_limits_end_a_flight_in_one_line() {
    let d = scratch("limits");
    let mission = mission_with(&d, "max_time_h = 0.5");
    let (code, out, err) = wxplan(&["fly", &mission]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(out.contains("did NOT reach the destination"), "{out}");
    one_line(&err);
    assert!(
        err.contains("the simulated-time limit (flight.max_time_h = 0.5)"),
        "{err}"
    );
    for bad in ["0", "-3", "nan", "86401"] {
        let arg = format!("--timeout={bad}");
        let (code, _, err) = wxplan(&["fly", "missions/classroom.toml", &arg]);
        assert_ne!(code, 0, "{bad}");
        one_line(&err);
        assert!(
            err.contains("--timeout") && err.contains("at most 86400"),
            "{bad}: {err}"
        );
    }
    let bad = mission_with(&d, "max_time_h = 0");
    let (code, _, err) = wxplan(&["fly", &bad]);
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("flight.max_time_h"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_passed_wall_clock_deadline_stops_the_flight_after_one_step() {
    use wxplan::deadline::Deadline;
    use wxplan::flight::{Events, Flight, SourceForecasts};
    let mission = wxplan::mission::Mission::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/missions/classroom.toml"
    )))
    .expect("mission");
    let forecasts = SourceForecasts::new(&mission).expect("forecasts");
    let events = Events::default();
    let flight = Flight::new(&mission, &forecasts, &events, 1).expect("flight");
    let report = flight.run_within(&Deadline::after(std::time::Duration::ZERO));
    assert!(!report.reached);
    assert!(
        report.ended.contains("the wall-clock limit of 0 s (--timeout) passed"),
        "{}",
        report.ended
    );
    assert_eq!(report.track.len(), 2, "one step, then the deadline");
}
