//! `plan --json` against a recomputation from `grid --json` alone: the path
//! satisfies C1-C5 and its metrics agree within 0.5 %. The recomputation
//! here shares no code with the library: it reads only the two JSON objects.

use std::process::Command;

use serde_json::Value;

fn wxplan_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run wxplan");
    assert!(
        out.status.success(),
        "wxplan {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn at(grid: &Value, key: &str, r: usize, c: usize) -> f64 {
    num(&grid[key][r][c])
}

struct Recomputed {
    distance_km: f64,
    flight_time_h: f64,
    risk_degree: f64,
    min_step: bool,
    max_turn: bool,
    max_range: bool,
    icing: bool,
    convection: bool,
}

fn recompute(grid: &Value, path: &[(usize, usize)]) -> Recomputed {
    let lat: Vec<f64> = grid["lat"].as_array().expect("lat").iter().map(num).collect();
    let lon: Vec<f64> = grid["lon"].as_array().expect("lon").iter().map(num).collect();
    let moves: Vec<(i64, i64)> = grid["moves"]
        .as_array()
        .expect("moves")
        .iter()
        .map(|m| (m[0].as_i64().expect("drow"), m[1].as_i64().expect("dcol")))
        .collect();
    let airspeed = num(&grid["airspeed_kmh"]);
    let p_min = num(&grid["p_min_km"]);
    let phi_max = num(&grid["phi_max_deg"]);
    let l_max = num(&grid["l_max_km"]);
    let exempt = grid["exempt_endpoints"].as_bool().expect("exempt_endpoints");
    let r_earth = 6371.0f64;
    let mut out = Recomputed {
        distance_km: 0.0,
        flight_time_h: 0.0,
        risk_degree: 0.0,
        min_step: true,
        max_turn: true,
        max_range: true,
        icing: true,
        convection: true,
    };
    let mut prev: Option<(f64, f64)> = None;
    for (i, &(r, c)) in path.iter().enumerate() {
        let endpoint = i == 0 || i + 1 == path.len();
        if !(exempt && endpoint) {
            let ic = at(grid, "ic", r, c);
            if ic.is_nan() || ic / 100.0 > 0.5 {
                out.icing = false;
            }
            if grid["dor"][r][c].as_u64().unwrap_or(99) > 2 {
                out.convection = false;
            }
        }
        if i > 0 {
            out.risk_degree += at(grid, "risk", r, c);
        }
        let Some(&(r2, c2)) = path.get(i + 1) else { break };
        let (dr, dc) = (r2 as i64 - r as i64, c2 as i64 - c as i64);
        assert!(
            moves.contains(&(dr, dc)),
            "step {i} ({dr}, {dc}) is not a move of the grid"
        );
        let (p1, p2) = (lat[r].to_radians(), lat[r2].to_radians());
        let dl = (lon[c2] - lon[c]).to_radians();
        let a = ((p2 - p1) / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
        let d = 2.0 * r_earth * a.sqrt().asin();
        if d < p_min {
            out.min_step = false;
        }
        let mid = 0.5 * (p1 + p2);
        let theta = (p2 - p1).atan2(dl * mid.cos());
        let u = at(grid, "u_ms", r, c) * 3.6;
        let v = at(grid, "v_ms", r, c) * 3.6;
        let vg = airspeed + u * theta.cos() + v * theta.sin();
        assert!(vg > 0.0, "step {i}: ground speed {vg}");
        out.distance_km += d;
        out.flight_time_h += d / vg;
        let vec = (dc as f64, dr as f64);
        if let Some(pv) = prev {
            let cos = (pv.0 * vec.0 + pv.1 * vec.1) / ((pv.0.hypot(pv.1)) * (vec.0.hypot(vec.1)));
            if cos.clamp(-1.0, 1.0).acos().to_degrees() > phi_max + 1e-6 {
                out.max_turn = false;
            }
        }
        prev = Some(vec);
    }
    out.max_range = out.distance_km <= l_max;
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 0.005 * b.abs().max(a.abs()) + 1e-9
}

fn check(mission: &str) {
    let grid = wxplan_json(&["grid", mission, "--json"]);
    let plan = wxplan_json(&["plan", mission, "--algo", "iiwd", "--seed", "7", "--json"]);
    assert_eq!(plan["feasible"], Value::Bool(true), "{mission}: {}", plan["status"]);
    let path: Vec<(usize, usize)> = plan["path"]
        .as_array()
        .expect("path")
        .iter()
        .map(|p| {
            (
                p["row"].as_u64().expect("row") as usize,
                p["col"].as_u64().expect("col") as usize,
            )
        })
        .collect();
    assert!(path.len() >= 2);
    let start = (
        grid["start"]["row"].as_u64().expect("row") as usize,
        grid["start"]["col"].as_u64().expect("col") as usize,
    );
    let dest = (
        grid["dest"]["row"].as_u64().expect("row") as usize,
        grid["dest"]["col"].as_u64().expect("col") as usize,
    );
    assert_eq!(path.first(), Some(&start), "{mission}: path starts at the start");
    assert_eq!(path.last(), Some(&dest), "{mission}: path ends at the destination");
    let mut seen = std::collections::HashSet::new();
    assert!(
        path.iter().all(|p| seen.insert(*p)),
        "{mission}: a cell is visited twice"
    );
    for (p, &(r, c)) in plan["path"].as_array().expect("path").iter().zip(&path) {
        assert_eq!(num(&p["lat"]), num(&grid["lat"][r]));
        assert_eq!(num(&p["lon"]), num(&grid["lon"][c]));
    }
    let re = recompute(&grid, &path);
    assert!(
        re.min_step && re.max_turn && re.max_range && re.icing && re.convection,
        "{mission}: C1-C5 fail on recomputation"
    );
    let m = &plan["metrics"];
    assert!(
        close(re.distance_km, num(&m["distance_km"])),
        "{mission}: distance {} vs {}",
        re.distance_km,
        m["distance_km"]
    );
    assert!(
        close(re.flight_time_h, num(&m["flight_time_h"])),
        "{mission}: time {} vs {}",
        re.flight_time_h,
        m["flight_time_h"]
    );
    assert!(
        close(re.risk_degree, num(&m["risk_degree"])),
        "{mission}: risk {} vs {}",
        re.risk_degree,
        m["risk_degree"]
    );
    assert!(close(re.distance_km / re.flight_time_h, num(&m["avg_speed_kmh"])));
    let c = &plan["constraints"];
    for k in ["min_step", "max_turn", "max_range", "icing", "convection"] {
        assert_eq!(c[k], Value::Bool(true), "{mission}: constraint {k}");
    }
    // The DESIGN keys are all there.
    for k in [
        "mission",
        "algorithm",
        "seed",
        "feasible",
        "metrics",
        "constraints",
        "path",
        "smoothed",
        "iterations",
        "elapsed_ms",
    ] {
        assert!(plan.get(k).is_some(), "plan --json lacks {k}");
    }
    let smoothed = plan["smoothed"].as_array().expect("smoothed");
    assert!(smoothed.len() >= path.len());
    assert_eq!(num(&smoothed[0]["lat"]), num(&grid["lat"][start.0]));
}

#[test]
fn kmg_dlc_plan_agrees_with_grid() {
    check("missions/kmg-dlc.toml");
}

#[test]
fn jgn_foc_plan_agrees_with_grid() {
    check("missions/jgn-foc.toml");
}

#[test]
fn classroom_plan_agrees_with_grid() {
    check("missions/classroom.toml");
}

#[test]
fn same_seed_same_json() {
    let strip = |mut v: Value| {
        v["elapsed_ms"] = Value::Null;
        v
    };
    let a = strip(wxplan_json(&[
        "plan",
        "missions/classroom.toml",
        "--seed",
        "3",
        "--json",
    ]));
    let b = strip(wxplan_json(&[
        "plan",
        "missions/classroom.toml",
        "--seed",
        "3",
        "--json",
    ]));
    assert_eq!(a, b);
}

#[test]
fn gfs_plan_agrees_with_grid() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gfs.t12z.pgrbf120.2p5deg.grib2");
    if !data.exists() {
        println!("skipped: {} is absent (CI has it beside the clone)", data.display());
        return;
    }
    check("missions/gfs-2011-01-15-china.toml");
}
