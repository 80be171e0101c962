//! The baselines and the comparison on the shipped missions: no heuristic
//! beats the exact optimum in any run, every returned path keeps C1-C5, the
//! numbers do not depend on the thread count, and `compare --json` and
//! `sweep` write what the issue asks. Budgets are small here to keep the
//! suite fast; the full Table 2 is in docs/results.md.

mod cli;

use cli::wxplan;

use std::path::Path;

use wxplan::compare::{self, CompareOptions, OptimumSummary, Stat};
use wxplan::mission::Mission;
use wxplan::planner::Algorithm;
use wxplan::report::Setup;

fn setup(name: &str) -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions").join(name);
    Setup::load(&path).unwrap_or_else(|e| panic!("{e:#}"))
}

/// The mission with every heuristic cut to a small budget.
fn small(m: &Mission) -> Mission {
    let mut m = m.clone();
    m.iiwd.i_max = 30;
    m.aco.iterations = 30;
    m.ga.generations = 30;
    m.qlearn.episodes = 20_000;
    m.qlearn.batch = 5_000;
    m
}

#[test]
fn no_heuristic_beats_the_optimum_in_any_run_of_any_mission() {
    for name in ["kmg-dlc.toml", "jgn-foc.toml", "classroom.toml"] {
        let s = setup(name);
        let m = small(&s.mission);
        let factory = |a: Algorithm| a.planner(&m);
        let opts = CompareOptions {
            runs: 4,
            ..CompareOptions::default()
        };
        let r = compare::compare(&m.name, &s.grid, &factory, &opts, None, None).expect("compare");
        let OptimumSummary::Proven(opt) = r.optimum else {
            panic!("{name}: optimum not proven: {:?}", r.optimum);
        };
        let mut checked = 0;
        for rec in &r.records {
            let Some(mt) = rec.metrics else { continue };
            checked += 1;
            assert!(
                mt.flight_time_h >= opt.flight_time_h * (1.0 - 1e-12),
                "{name}: {} seed {} {} h beats the optimum {} h",
                rec.algorithm.name(),
                rec.seed,
                mt.flight_time_h,
                opt.flight_time_h
            );
        }
        // The walkers reach the destination on every seed even at this budget.
        for row in &r.algorithms {
            if ["iiwd", "aco", "ga", "optimal"].contains(&row.algorithm.as_str()) {
                assert_eq!(row.feasible_runs, 4, "{name}: {}", row.algorithm);
            }
            if row.feasible_runs > 0 {
                assert!(row.gap_to_optimum.min.is_some_and(|g| g >= -1e-12), "{name}: {row:?}");
            }
        }
        assert!(checked >= 16, "{name}: {checked} feasible runs");
    }
}

#[test]
fn every_returned_path_on_the_missions_keeps_c1_to_c5() {
    let s = setup("jgn-foc.toml");
    let m = small(&s.mission);
    for algo in Algorithm::ALL {
        for seed in [3, 4] {
            let out = wxplan::planner::run(algo.planner(&m).as_mut(), &s.grid, seed);
            if let Some(f) = &out.best {
                let ev = s.grid.evaluate(&f.path);
                assert!(ev.feasible(), "{} seed {seed}: {ev:?}", algo.name());
                assert_eq!(ev, f.eval);
            }
        }
    }
}

#[test]
fn compare_gives_the_same_numbers_with_one_thread_and_with_two() {
    let s = setup("classroom.toml");
    let m = small(&s.mission);
    let factory = |a: Algorithm| a.planner(&m);
    let run = |threads| {
        let opts = CompareOptions {
            runs: 3,
            threads,
            ..CompareOptions::default()
        };
        let mut r = compare::compare(&m.name, &s.grid, &factory, &opts, None, None).expect("compare");
        for row in &mut r.algorithms {
            row.wall_ms = Stat::default();
        }
        for rec in &mut r.records {
            rec.wall_ms = 0.0;
        }
        r
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn compare_json_has_exactly_the_keys_of_the_issue() {
    let (code, out, err) = wxplan(&[
        "compare",
        "missions/classroom.toml",
        "--runs",
        "2",
        "--algos",
        "iiwd,ga,optimal",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let keys = |v: &serde_json::Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().expect("object").keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&v), ["algorithms", "mission", "runs"]);
    assert_eq!(v["mission"], "classroom");
    assert_eq!(v["runs"], 2);
    let rows = v["algorithms"].as_array().expect("rows");
    let names: Vec<&str> = rows.iter().filter_map(|r| r["algorithm"].as_str()).collect();
    assert_eq!(names, ["iiwd", "ga", "optimal"]);
    for r in rows {
        assert_eq!(
            keys(r),
            [
                "algorithm",
                "avg_speed_kmh",
                "distance_km",
                "feasible_runs",
                "flight_time_h",
                "gap_to_optimum",
                "risk_degree",
                "wall_ms"
            ]
        );
        assert_eq!(r["feasible_runs"], 2);
        for k in [
            "distance_km",
            "flight_time_h",
            "avg_speed_kmh",
            "risk_degree",
            "wall_ms",
            "gap_to_optimum",
        ] {
            assert_eq!(keys(&r[k]), ["max", "mean", "min", "sd"], "{k}");
            assert!(r[k]["mean"].is_number(), "{k}: {}", r[k]);
        }
    }
    assert_eq!(rows[2]["gap_to_optimum"]["max"], 0.0);
    // The table names every row and the optimum.
    let (code, out, err) = wxplan(&["compare", "missions/classroom.toml", "--runs", "1", "--algos", "aco"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("aco") && out.contains("optimum:") && out.contains("wall ms"),
        "{out}"
    );
}

#[test]
fn compare_and_sweep_refuse_bad_arguments_in_one_line() {
    for (args, want) in [
        (vec!["compare", "missions/classroom.toml", "--runs", "0"], "--runs"),
        (vec!["compare", "missions/classroom.toml", "--algos", "sa"], "sa"),
        (
            vec!["sweep", "missions/classroom.toml", "--days", "2020-06-01..2020-05-01"],
            "--days",
        ),
        (
            vec!["sweep", "missions/classroom.toml", "--altitudes", "2000,x"],
            "--altitudes",
        ),
        (vec!["compare", "missions/nope.toml"], "missions/nope.toml"),
        (
            vec!["compare", "missions/classroom.toml", "--threads", "100000"],
            "--threads",
        ),
    ] {
        let (code, _, err) = wxplan(&args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn sweep_writes_the_csv_the_figures_and_a_summary() {
    let dir = std::env::temp_dir().join(format!("wxplan-sweep-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out_dir = dir.to_string_lossy().into_owned();
    let (code, out, err) = wxplan(&[
        "sweep",
        "missions/classroom.toml",
        "--altitudes",
        "3000,5000",
        "--days",
        "2020-05-27..2020-05-28",
        "--algo",
        "ga",
        "--out",
        &out_dir,
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(lines[0].starts_with("altitude_m,day,"), "{}", lines[0]);
    assert!(
        lines[1].starts_with("3000,2020-05-27,2020-05-27T06:00:00+00:00,"),
        "{}",
        lines[1]
    );
    assert!(lines[4].starts_with("5000,2020-05-28,"), "{}", lines[4]);
    for f in ["distance.svg", "flight_time.svg", "avg_speed.svg", "risk_degree.svg"] {
        let svg = std::fs::read_to_string(dir.join(f)).expect(f);
        assert!(
            svg.starts_with("<svg") && svg.contains("3000 m") && svg.contains("5000 m"),
            "{f}"
        );
    }
    assert!(out.contains("ga by altitude") && out.contains("average speed"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}
