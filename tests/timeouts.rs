//! Every long command stops at `--timeout` with a one-line reason, through
//! one clock (`core::deadline::Deadline`, seen by the planners through
//! `RunCtl`): `plan` in 2D and on evolving weather, `compare`, and `sweep`,
//! whose finished plans stay in its journal for `--resume`. The limits used
//! (a microsecond) have passed before the first plan begins whatever the
//! machine's speed: loading the mission alone takes longer.

mod cli;

use cli::{scratch, wxplan};

use wxplan::deadline::{Deadline, TimedOut};
use wxplan::engine::{self, Request};
use wxplan::planner::{Algorithm, RunCtl};
use wxplan::report::Setup;

const PASSED: &str = "0.000001";

fn one_line_timeout(code: i32, err: &str) {
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("--timeout: stopped after the wall-clock limit of 0.000001 s passed"),
        "{err}"
    );
}

#[test]
fn a_passed_deadline_is_a_cancelled_run() {
    assert!(!RunCtl::default().cancelled());
    assert!(RunCtl::within(Deadline::after(std::time::Duration::ZERO)).cancelled());
}

#[test]
fn the_pipeline_ends_timed_out_not_with_a_plan() {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/missions/classroom.toml"));
    let setup = Setup::load(path).expect("classroom");
    for algo in [Algorithm::Iiwd, Algorithm::Optimal, Algorithm::Aco, Algorithm::Ga] {
        let req = Request {
            algo,
            seed: 1,
            optimum: true,
            fence: false,
            route: true,
            deadline: Deadline::after(std::time::Duration::ZERO),
        };
        let err = match engine::plan(&setup, &req) {
            Ok(_) => panic!("{algo:?} planned past its deadline"),
            Err(e) => e,
        };
        assert!(err.downcast_ref::<TimedOut>().is_some(), "{algo:?}: {err:#}");
        // Without the deadline the same request plans.
        let req = Request {
            deadline: Deadline::none(),
            ..req
        };
        assert!(engine::plan(&setup, &req).is_ok(), "{algo:?}");
    }
}

#[test]
fn plan_stops_at_the_timeout_in_2d_and_on_evolving_weather() {
    let (code, _, err) = wxplan(&["plan", "missions/classroom.toml", "--timeout", PASSED]);
    one_line_timeout(code, &err);
    let d = scratch("evolving");
    // KMG-DLC (the classroom's destination is iced on its evolving weather).
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/missions/kmg-dlc.toml")).expect("kmg-dlc");
    let mission = d.join("evolving.toml");
    std::fs::write(&mission, format!("{base}\n[planning]\nweather = \"evolving\"\n")).expect("write");
    let m = mission.to_string_lossy();
    let (code, out, err) = wxplan(&["plan", &m, "--algo", "optimal", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"t_h\""), "a 4D plan without the limit");
    for algo in ["iiwd", "optimal"] {
        let (code, _, err) = wxplan(&["plan", &m, "--algo", algo, "--timeout", PASSED]);
        one_line_timeout(code, &err);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn compare_stops_at_the_timeout() {
    let (code, _, err) = wxplan(&["compare", "missions/classroom.toml", "--runs", "2", "--timeout", PASSED]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--timeout: stopped after the wall-clock limit of 0.000001 s passed"),
        "{err}"
    );
}

#[test]
fn a_sweep_stopped_by_the_timeout_keeps_its_journal_and_resume_finishes_it() {
    let d = scratch("sweep");
    let out = d.join("out");
    let o = out.to_string_lossy();
    let args = [
        "sweep",
        "missions/classroom.toml",
        "--altitudes",
        "3000,5000",
        "--days",
        "2020-05-26..2020-05-26",
        "--algo",
        "ga",
        "--threads",
        "1",
        "--out",
        &o,
    ];
    let mut timed = args.to_vec();
    timed.extend(["--timeout", PASSED]);
    let (code, _, err) = wxplan(&timed);
    one_line_timeout(code, &err);
    assert!(err.contains("sweep.journal") && err.contains("--resume"), "{err}");
    assert!(out.join("sweep.journal").exists(), "the journal stays");
    assert!(!out.join("sweep.csv").exists(), "no outputs from a stopped sweep");
    let mut resume = args.to_vec();
    resume.push("--resume");
    let (code, stdout, err) = wxplan(&resume);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).expect("sweep.csv");
    assert_eq!(csv.lines().count(), 3, "header and two plans: {csv}\n{stdout}");
    assert!(!csv.contains("cancelled"), "{csv}");
    let _ = std::fs::remove_dir_all(&d);
}
