//! Projected grids against ecCodes (issue 23): NCEP's NAM file on its
//! Lambert conformal grid, and files ecCodes' Python module makes from it at
//! test time (polar stereographic, Mercator, rotated lat/lon, regular
//! Gaussian, and NAM's grid with code table 5.1 = 1), by `tests/interop/grib_projected.py`. At 20
//! named places `inspect --at` gives ecCodes' grid point, its gh, t and r,
//! and u/v turned east/north as the script turns them from the grid's own
//! parameters; a plan on the NAM file has the icing, DoR and risk the script
//! recomputes cell by cell from ecCodes' values with its own sampling.
//!
//! `.ci/run` makes the virtual environment (.ci/venv, from
//! .ci/requirements.txt, which holds `eccodes`) and sets WXPLAN_PY to its
//! python; without it the tests say they skipped (local runs), and when
//! WXPLAN_PY is set but the python is missing they fail.

mod cli;

use cli::{scratch, wxplan};

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use wxplan::cli::inspect::{self, InspectArgs};
use wxplan::weather::grib;

const NAM: &str = "nam.t00z.awp21100.tm00.grib2";
const MISSION: &str = "missions/nam-2018-09-17-conus.toml";
/// The agreement asked for: values, coordinates and angles.
const TOL: f64 = 1e-3;

fn venv_python() -> Option<PathBuf> {
    let py = PathBuf::from(std::env::var_os("WXPLAN_PY")?);
    assert!(
        py.is_file(),
        "WXPLAN_PY is set but {} is missing: run .ci/run, which makes the venv at .ci/venv",
        py.display()
    );
    Some(py)
}

fn data_dir() -> Option<PathBuf> {
    let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    [beside, PathBuf::from("/work/shared/data")]
        .into_iter()
        .find(|d| d.join(NAM).is_file())
}

macro_rules! needs {
    () => {{
        let Some(py) = venv_python() else {
            eprintln!("SKIPPED: WXPLAN_PY is not set (.ci/run sets it to the venv it makes at .ci/venv)");
            return;
        };
        let Some(data) = data_dir() else {
            panic!("WXPLAN_PY is set but the NAM file is not in ../shared/data (nor /work/shared/data)");
        };
        (py, data)
    }};
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/grib_projected.py")
}

/// Runs the script; its stdout as JSON (empty for `make`).
fn python(py: &Path, args: &[&str]) -> Value {
    let out = Command::new(py).arg(script()).args(args).output().expect("run python");
    assert!(
        out.status.success(),
        "grib_projected.py {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    if out.stdout.is_empty() {
        Value::Null
    } else {
        serde_json::from_slice(&out.stdout).expect("JSON from python")
    }
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

#[test]
fn twenty_places_agree_with_eccodes_on_every_projected_grid() {
    let (py, data) = needs!();
    let dir = scratch("projected");
    let nam = data.join(NAM);
    python(&py, &["make", &nam.display().to_string(), &dir.display().to_string()]);
    let files = [
        ("Lambert conformal", nam.clone(), true),
        ("polar stereographic", dir.join("nam-polar.grib2"), true),
        ("Mercator", dir.join("nam-mercator.grib2"), false),
        ("rotated lat/lon", dir.join("nam-rotated.grib2"), true),
        ("regular Gaussian", dir.join("nam-gaussian.grib2"), false),
        ("Lambert conformal", dir.join("nam-integer.grib2"), true),
    ];
    for (grid_name, file, turned) in files {
        // inspect lists the grid as supported and the file as plannable.
        let inv = grib::inventory(&file).expect("inventory");
        assert_eq!(inv.refusal, None, "{}", file.display());
        let used: Vec<_> = inv.fields.iter().filter(|f| f.need.is_some()).collect();
        assert!(used.len() >= 95, "{}: {} fields used", file.display(), used.len());
        for f in &used {
            assert!(
                f.grid.starts_with(grid_name) && !f.grid.contains("not supported"),
                "{}: {}",
                file.display(),
                f.grid
            );
            assert_eq!(f.decoded, Some(Ok(())), "{}: {}", file.display(), f.short_name);
        }
        let want = python(&py, &["points", &file.display().to_string()]);
        let places = want["places"].as_array().expect("places");
        assert_eq!(places.len(), 20);
        let mut worst = [0.0f64; 7];
        for p in places {
            let name = p["name"].as_str().unwrap_or("?");
            let (lat, lon) = (num(&p["lat"]).expect("lat"), num(&p["lon"]).expect("lon"));
            let out = inspect::render(&InspectArgs {
                file: file.clone(),
                at: Some((lat, lon)),
                json: true,
            })
            .expect("inspect --at");
            let got: Value = serde_json::from_str(&out).expect("JSON");
            let d_lat = (num(&got["lat"]).expect("lat") - lat).abs();
            let d_lon = ((num(&got["lon"]).expect("lon") - lon + 180.0).rem_euclid(360.0) - 180.0).abs();
            assert!(
                d_lat <= TOL && d_lon <= TOL,
                "{name} on {}: grid point {} {} vs ecCodes {lat} {lon}",
                file.display(),
                got["lat"],
                got["lon"]
            );
            worst[0] = worst[0].max(d_lat.max(d_lon));
            let angle = num(&p["angle_deg"]).expect("angle");
            match num(&got["wind_turn_deg"]) {
                Some(a) => {
                    assert!(turned, "{name}: turned by {a} on an earth-relative grid");
                    assert!(
                        (a - angle).abs() <= TOL,
                        "{name}: turned {a} deg, ecCodes side {angle} deg"
                    );
                    worst[1] = worst[1].max((a - angle).abs());
                }
                None => assert!(!turned && angle == 0.0, "{name}: not turned, expected {angle} deg"),
            }
            let levels = got["levels"].as_array().expect("levels");
            let wl = p["levels"].as_array().expect("levels");
            assert_eq!(levels.len(), wl.len(), "{name}: levels");
            for w in wl {
                let hpa = num(&w["hpa"]).expect("hpa");
                let g = levels
                    .iter()
                    .find(|l| num(&l["level_hpa"]) == Some(hpa))
                    .unwrap_or_else(|| panic!("{name}: {hpa} hPa missing"));
                for (k, (ours, theirs)) in [
                    ("gh_m", "gh"),
                    ("t_k", "t"),
                    ("rh_pct", "r"),
                    ("u_ms", "u"),
                    ("v_ms", "v"),
                ]
                .into_iter()
                .enumerate()
                {
                    let a = num(&g[ours]).unwrap_or(f64::NAN);
                    let b = num(&w[theirs]).expect("value");
                    let d = (a - b).abs();
                    // Values are decoded to f32 (the grib crate's type): at
                    // gh above 8192 gpm one f32 step is 0.001 gpm, and the
                    // crate's f32 arithmetic is a step or two off ecCodes'
                    // doubles, so gh is held to 1e-3 or two f32 steps.
                    let tol = if ours == "gh_m" {
                        TOL.max(2.0 * f64::from(f32::EPSILON) * b.abs())
                    } else {
                        TOL
                    };
                    assert!(
                        d <= tol,
                        "{name} on {} at {hpa} hPa: {ours} {a} vs ecCodes {b}",
                        file.display()
                    );
                    worst[2 + k] = worst[2 + k].max(d);
                }
            }
        }
        eprintln!(
            "{grid_name} ({}): 20 places, largest differences: point {:.1e} deg, turn {:.1e} deg, gh {:.1e}, t {:.1e}, r {:.1e}, u {:.1e}, v {:.1e}",
            file.file_name().and_then(|n| n.to_str()).unwrap_or(""),
            worst[0],
            worst[1],
            worst[2],
            worst[3],
            worst[4],
            worst[5],
            worst[6]
        );
    }
    // A reduced Gaussian grid (rows of different lengths) is refused in one
    // line saying so and how to make it regular.
    let reduced = dir.join("reduced-gg.grib2");
    let err = grib::GribSource::open(std::slice::from_ref(&reduced)).expect_err("refused");
    assert!(
        matches!(err, grib::GribError::ReducedGrid { template: 40, .. }),
        "{err}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("reduced grid") && msg.contains("setgridtype,regular") && !msg.contains('\n'),
        "{msg}"
    );
    let inv = grib::inventory(&reduced).expect("inventory");
    assert!(
        inv.fields
            .iter()
            .all(|f| f.grid.starts_with("reduced grid (template 3.40")),
        "{:?}",
        inv.fields.iter().map(|f| &f.grid).collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn wxplan_json(args: &[&str]) -> Value {
    let (code, out, err) = wxplan(args);
    assert_eq!(code, 0, "wxplan {args:?}: {err}");
    serde_json::from_str(&out).expect("JSON")
}

#[test]
fn a_nam_plan_agrees_cell_by_cell_with_an_independent_recomputation() {
    let (py, data) = needs!();
    let dir = scratch("nam-plan");
    // The shipped mission, pointed at the data folder found.
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(MISSION)).expect("mission");
    let nam = data.join(NAM);
    let text = text.replace(
        &format!("\"../../shared/data/{NAM}\""),
        &format!("{:?}", nam.display().to_string()),
    );
    let mission = dir.join("nam.toml");
    std::fs::write(&mission, text).expect("mission copy");
    let m = mission.display().to_string();
    let grid = wxplan_json(&["grid", &m, "--json"]);
    let grid_file = dir.join("grid.json");
    std::fs::write(&grid_file, grid.to_string()).expect("grid json");
    let alt = num(&grid["altitude_m"]).expect("altitude");
    assert_eq!(alt, 3000.0);
    let re = python(
        &py,
        &[
            "recompute",
            &nam.display().to_string(),
            &grid_file.display().to_string(),
            "3000",
        ],
    );
    let rows = grid["lat"].as_array().expect("lat").len();
    let cols = grid["lon"].as_array().expect("lon").len();
    let (mut cells, mut below, mut worst_ic, mut worst_risk, mut worst_t) = (0, 0, 0.0f64, 0.0f64, 0.0f64);
    let mut dor_seen = [0usize; 5];
    for r in 0..rows {
        for c in 0..cols {
            cells += 1;
            let ours = |k: &str| num(&grid[k][r][c]);
            let theirs = |k: &str| num(&re[k][r][c]);
            let Some(ic_re) = theirs("ic") else {
                // Below the ground (or off the levels) on the script's side
                // too: no values, and the worst DoR.
                below += 1;
                assert_eq!(
                    ours("ic"),
                    None,
                    "cell ({r}, {c}): ic {:?} where ecCodes' has none",
                    ours("ic")
                );
                assert_eq!(grid["dor"][r][c].as_u64(), Some(4), "cell ({r}, {c})");
                continue;
            };
            let ic = ours("ic").unwrap_or_else(|| panic!("cell ({r}, {c}): no ic, recomputed {ic_re}"));
            assert!((ic - ic_re).abs() <= TOL, "cell ({r}, {c}): ic {ic} vs {ic_re}");
            let dor = grid["dor"][r][c].as_u64().expect("dor");
            assert_eq!(
                Some(dor),
                re["dor"][r][c].as_u64(),
                "cell ({r}, {c}): DoR, Ri {:?} vs {:?}",
                ours("ri"),
                theirs("ri")
            );
            let risk = ours("risk").expect("risk");
            let risk_re = theirs("risk").expect("risk");
            assert!(
                (risk - risk_re).abs() <= TOL,
                "cell ({r}, {c}): risk {risk} vs {risk_re}"
            );
            let t = ours("t_c").expect("t");
            assert!((t - theirs("t_c").expect("t")).abs() <= TOL, "cell ({r}, {c}): t");
            worst_ic = worst_ic.max((ic - ic_re).abs());
            worst_risk = worst_risk.max((risk - risk_re).abs());
            worst_t = worst_t.max((t - theirs("t_c").expect("t")).abs());
            dor_seen[dor as usize] += 1;
        }
    }
    eprintln!(
        "NAM at 3000 m: {cells} cells agree ({below} below the ground on both sides); DoR 0..4: {dor_seen:?}; largest differences ic {worst_ic:.1e}, risk {worst_risk:.1e}, t {worst_t:.1e} C"
    );
    // The recomputation is not empty: some cells are flyable, some not.
    assert!(below > 0 && below < cells / 2, "{below} of {cells} below the ground");
    assert!(
        dor_seen[0] > 0 && dor_seen[1..].iter().sum::<usize>() > 0,
        "{dor_seen:?}"
    );

    // The plan on it: feasible, and its risk degree is the sum of the
    // recomputed risks over its cells after the first.
    let plan = wxplan_json(&["plan", &m, "--json"]);
    assert_eq!(plan["feasible"].as_bool(), Some(true), "{}", plan["constraints"]);
    let path = plan["path"].as_array().expect("path");
    let mut risk = 0.0;
    for (k, p) in path.iter().enumerate() {
        let (r, c) = (
            p["row"].as_u64().expect("row") as usize,
            p["col"].as_u64().expect("col") as usize,
        );
        let ic = num(&re["ic"][r][c]).unwrap_or_else(|| panic!("path cell ({r}, {c}) has no recomputed values"));
        let dor = re["dor"][r][c].as_u64().expect("dor");
        let end = k == 0 || k + 1 == path.len();
        if !end || grid["exempt_endpoints"].as_bool() == Some(false) {
            assert!(
                ic / 100.0 <= 0.5 && dor <= 2,
                "path cell ({r}, {c}): ic {ic}, DoR {dor}"
            );
        }
        if k > 0 {
            risk += num(&re["risk"][r][c]).expect("risk");
        }
    }
    let got = num(&plan["metrics"]["risk_degree"]).expect("risk degree");
    assert!((got - risk).abs() <= TOL, "risk degree {got}, recomputed {risk}");
    let _ = std::fs::remove_dir_all(&dir);
}
