//! The 2D planners' behaviour, recorded before issue 20's refactor of the
//! planners (one copy of the paper's formulas, one loop per algorithm): for
//! every shipped mission that plans in 2D (frozen weather, one level), seeds
//! 1-5 and the heuristics, `tests/data/baselines_2d.json` holds the path and
//! metrics `wxplan plan MISSION --algo A --seed N --json` printed (made by
//! `tests/data/baselines_2d.py`). The runs are recomputed here through the
//! library and compared exactly: the same cells, metrics to 1e-9, the same
//! iteration count and fates of the last iteration's walkers (which is what
//! `iiwd-paper`, finding no path on these missions, can be checked by).
//!
//! The default test checks a subset that keeps the suite's CPU time modest
//! (seed 1 of every mission and algorithm, all five seeds on the classroom
//! mission); `cargo test --test baselines_2d -- --ignored` checks every
//! entry.

use std::path::Path;

use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

#[derive(Debug, serde::Deserialize)]
struct Entry {
    mission: String,
    algo: String,
    seed: u64,
    feasible: bool,
    path: Vec<(usize, usize)>,
    distance_km: f64,
    flight_time_h: f64,
    risk_degree: f64,
    iterations: usize,
    last_iteration: Fates,
}

/// How the last iteration's walkers ended, as `plan --json` prints it.
#[derive(Debug, PartialEq, serde::Deserialize)]
struct Fates {
    arrived: usize,
    dead_end: usize,
    revisit: usize,
    step_max: usize,
    range: usize,
}

fn entries() -> Vec<Entry> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/baselines_2d.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Recomputes the entries `keep` selects, mission by mission; returns how
/// many were checked and the mismatches, one line each.
fn check(keep: impl Fn(&Entry) -> bool) -> (usize, Vec<String>) {
    let all = entries();
    let mut bad = Vec::new();
    let mut checked = 0;
    let mut missions: Vec<&str> = all.iter().map(|e| e.mission.as_str()).collect();
    missions.dedup();
    for name in missions {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions").join(name);
        let setup = Setup::load(&file).unwrap_or_else(|e| panic!("{name}: {e:#}"));
        assert!(
            !wxplan::evolve::active(&setup.mission),
            "{name} plans on the time-dependent graph, not in 2D"
        );
        for e in all.iter().filter(|e| e.mission == name && keep(e)) {
            let algo = Algorithm::from_name(&e.algo).unwrap_or_else(|| panic!("unknown algorithm {}", e.algo));
            let out = run(algo.planner(&setup.mission).as_mut(), &setup.grid, e.seed);
            checked += 1;
            let what = format!("{name} {} seed {}", e.algo, e.seed);
            let (path, m, feasible) = match &out.best {
                Some(f) => (
                    f.path.iter().map(|&i| setup.grid.rc(i)).collect::<Vec<_>>(),
                    f.eval.metrics,
                    f.eval.feasible(),
                ),
                None => (Vec::new(), Default::default(), false),
            };
            if path != e.path {
                bad.push(format!(
                    "{what}: path of {} cells, recorded {}",
                    path.len(),
                    e.path.len()
                ));
            }
            let f = out.last_fates;
            let fates = Fates {
                arrived: f.arrived,
                dead_end: f.dead_end,
                revisit: f.revisit,
                step_max: f.step_max,
                range: f.range,
            };
            if (out.iterations, &fates) != (e.iterations, &e.last_iteration) {
                bad.push(format!(
                    "{what}: {} iterations, fates {fates:?}, recorded {} and {:?}",
                    out.iterations, e.iterations, e.last_iteration
                ));
            }
            if feasible != e.feasible {
                bad.push(format!("{what}: feasible {feasible}, recorded {}", e.feasible));
            }
            for (key, now, then) in [
                ("distance_km", m.distance_km, e.distance_km),
                ("flight_time_h", m.flight_time_h, e.flight_time_h),
                ("risk_degree", m.risk_degree, e.risk_degree),
            ] {
                if (now - then).abs() > 1e-9 {
                    bad.push(format!("{what}: {key} {now}, recorded {then}"));
                }
            }
        }
    }
    (checked, bad)
}

#[test]
fn the_recorded_set_covers_every_2d_mission_seed_and_heuristic() {
    let all = entries();
    for mission in [
        "classroom.toml",
        "kmg-dlc.toml",
        "jgn-foc.toml",
        "gfs-2011-01-15-china.toml",
    ] {
        for algo in ["iiwd", "iiwd-paper", "aco", "ga"] {
            for seed in 1..=5 {
                assert!(
                    all.iter()
                        .any(|e| e.mission == mission && e.algo == algo && e.seed == seed),
                    "{mission} {algo} seed {seed} not recorded"
                );
            }
        }
    }
}

#[test]
fn the_2d_planners_reproduce_the_recorded_subset() {
    let (checked, bad) = check(|e| e.seed == 1 || e.mission == "classroom.toml");
    assert!(checked >= 20, "{checked} entries checked");
    assert!(bad.is_empty(), "{} of {checked} differ:\n{}", bad.len(), bad.join("\n"));
}

#[test]
#[ignore = "every recorded run: about 45 s of CPU in the test profile; run with --ignored"]
fn the_2d_planners_reproduce_every_recorded_run() {
    let (checked, bad) = check(|_| true);
    assert!(bad.is_empty(), "{} of {checked} differ:\n{}", bad.len(), bad.join("\n"));
}
