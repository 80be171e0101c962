//! Issue 12, the core's inputs: each test holds the input that broke the
//! program (a panic, unbounded work, a parser's message, a file overwritten)
//! and checks the one clear line or the right result it gives now.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use wxplan::flight::Events;
use wxplan::grid::{GridParams, Layout, PlanningGrid};
use wxplan::mission::Mission;
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;
use wxplan::world;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wxplan"))
}

fn missions() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("missions")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wxplan-robust-core-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// The error a mission text gives (it must not parse).
fn mission_error(text: &str) -> String {
    match Mission::parse(text, "m.toml") {
        Ok(_) => panic!("the mission parsed:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Runs `wxplan grid` on a mission text; returns (exit code, stderr).
fn grid_cli(text: &str, name: &str) -> (Option<i32>, String) {
    let dir = scratch(name);
    let path = dir.join("m.toml");
    std::fs::write(&path, text).expect("mission written");
    let out = bin().arg("grid").arg(&path).output().expect("wxplan runs");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn grid_numbers_that_panicked_are_refused_naming_the_field() {
    let cases = [
        ("[grid]\nresolution_deg = 1e-20\n", "grid.resolution_deg"),
        ("[grid]\nmargin_deg = 1e19\n", "grid.margin_deg"),
        ("[grid]\nlon_min = -1e20\nlon_max = 1e20\n", "grid.lon_min"),
        ("[grid]\nlat_min = -1e308\n", "grid.lat_min"),
        ("[grid]\nlon_min = -9223372036854775808\n", "grid.lon_min"),
        ("[grid]\nlat_min = 40.0\nlat_max = 30.0\n", "grid.lat_min"),
        ("[grid]\nresolution_deg = 11.0\n", "grid.resolution_deg"),
    ];
    for (text, field) in cases {
        let e = mission_error(text);
        assert!(e.contains(field), "{text}: {e}");
        assert!(e.len() < 200, "{text}: a long message: {e}");
        let (code, stderr) = grid_cli(text, "grid-numbers");
        assert_eq!(code, Some(1), "{text}: {stderr}");
        assert!(!stderr.contains("panicked"), "{text}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{text}: {stderr}");
        assert!(stderr.contains(field), "{text}: {stderr}");
    }
}

#[test]
fn a_grid_built_directly_refuses_a_tiny_cell_instead_of_panicking() {
    let m = Mission::default();
    let source = world::open_weather(&m).expect("synthetic");
    let mut layout = Layout::from_mission(&m);
    for res in [1e-20, 0.0, -1.0, f64::NAN] {
        layout.resolution_deg = res;
        let params = GridParams::from_mission(&m, m.route.takeoff);
        let e = PlanningGrid::build(&layout, params, source.as_ref(), 0, true).expect_err("no grid");
        assert!(e.to_string().contains("grid."), "{res}: {e}");
    }
    let mut layout = Layout::from_mission(&m);
    layout.bounds.lon_min = -1e20;
    layout.bounds.lon_max = 1e20;
    let params = GridParams::from_mission(&m, m.route.takeoff);
    let e = PlanningGrid::build(&layout, params, source.as_ref(), 0, true).expect_err("no grid");
    assert!(e.to_string().contains("more than the 2000"), "{e}");
    assert!(e.to_string().len() < 200, "{e}");
}

#[test]
fn counts_have_a_maximum() {
    let e = mission_error("[smoothing]\nsamples_per_segment = 50000\n");
    assert!(e.contains("smoothing.samples_per_segment") && e.contains("1000"), "{e}");
    let e = mission_error("[flight]\nmax_steps = 100000000\n");
    assert!(e.contains("flight.max_steps"), "{e}");
    // An events file of 300,000 hazards took 1.1 GB; the limit is 1000.
    let m = Mission::default();
    let one = "[[hazard]]\nlat = 30.0\nlon = 110.0\nradius_km = 50.0\ncore_km = 10.0\n";
    let text = one.repeat(1001);
    let e = Events::parse(&text, "ev.toml", m.grid_bounds()).expect_err("too many hazards");
    assert!(e.to_string().contains("at most 1000"), "{e}");
    assert!(Events::parse(&one.repeat(1000), "ev.toml", m.grid_bounds()).is_ok());
}

#[test]
fn parser_messages_name_the_field_and_the_accepted_forms() {
    let cases: [(&str, &[&str], &[&str]); 6] = [
        (
            "[route]\ntakeoff = 3\n",
            &["route.takeoff", "RFC 3339"],
            &["untagged", "Either"],
        ),
        (
            "[route]\naltitude_m = {x = 1}\n",
            &["route.altitude_m", "expected a number, got a table"],
            &["map", "f64"],
        ),
        (
            "[weather]\nsource = 3\n",
            &["weather.source", "\"synthetic\" or \"grib\""],
            &["wanted string or table"],
        ),
        ("name = \"a\"\nname = \"b\"\n", &["`name`", "twice"], &[]),
        (
            "[smoothing]\nsamples_per_segment = -1\n",
            &["smoothing.samples_per_segment", "a whole number, 0 or more, got -1"],
            &["usize"],
        ),
        (
            "[uav]\nairspeed_kmh = \"fast\"\n",
            &["uav.airspeed_kmh", "expected a number, got the text"],
            &["f64"],
        ),
    ];
    for (text, wanted, unwanted) in cases {
        let e = mission_error(text);
        for w in wanted {
            assert!(e.contains(w), "{text}: `{w}` missing from: {e}");
        }
        for u in unwanted {
            assert!(!e.contains(u), "{text}: `{u}` leaks into: {e}");
        }
    }
    // 1e308 was echoed as 309 digits.
    let e = mission_error("[route]\naltitude_m = 1e308\n");
    assert!(e.contains("1e308") && e.len() < 120, "{e}");
    // The events file shares the rules.
    let m = Mission::default();
    let e = Events::parse("[[hazard]]\nlat = {a = 1}\n", "ev.toml", m.grid_bounds()).expect_err("bad");
    assert!(
        e.to_string().contains("hazard[1].lat: expected a number, got a table"),
        "{e}"
    );
}

#[test]
fn control_characters_from_names_are_escaped() {
    let dir = scratch("names");
    let path = dir.join("m.toml");
    std::fs::write(
        &path,
        "name = \"evil\\u001b[2J\\u0007\"\n[grid]\nresolution_deg = 1.0\n",
    )
    .expect("mission written");
    let out = bin().arg("grid").arg(&path).output().expect("wxplan runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains('\u{1b}') && !stdout.contains('\u{7}'), "{stdout:?}");
    assert!(stdout.contains("evil\\u{1b}[2J\\u{7}"), "{stdout}");
    let m = Mission::default();
    let text = "[[hazard]]\nname = \"h\\u001b]0;x\"\nlat = 30.0\nlon = 110.0\nradius_km = -1.0\n";
    let e = Events::parse(text, "ev.toml", m.grid_bounds()).expect_err("bad radius");
    assert!(!e.to_string().chars().any(char::is_control), "{e:?}");
}

/// A route across the antimeridian plans as the same route written past
/// 180 does (179 to -179 built a 364-degree grid and found no path).
#[test]
fn routes_across_the_antimeridian_plan() {
    let text = |dest_lon: f64| {
        format!(
            "[route]\nstart = {{ lat = 30.0, lon = 179.0 }}\ndest = {{ lat = 31.0, lon = {dest_lon} }}\naltitude_m = 3000.0\n[grid]\nresolution_deg = 0.5\nmargin_deg = 1.0\nexempt_endpoints = true\n"
        )
    };
    let across = Mission::parse(&text(-179.0), "across.toml").expect("mission");
    let past = Mission::parse(&text(181.0), "past.toml").expect("mission");
    let b = across.grid_bounds();
    assert!(b.lon_max - b.lon_min < 10.0, "{b:?}");
    assert_eq!(b, past.grid_bounds());
    let plan = |m: Mission| {
        let setup = Setup::from_mission(m).expect("setup");
        let out = run(Algorithm::Optimal.planner(&setup.mission).as_mut(), &setup.grid, 0);
        out.best
            .filter(|b| b.eval.feasible())
            .map(|b| b.eval.metrics.distance_km)
    };
    let (a, p) = (plan(across), plan(past));
    assert!(a.is_some(), "no feasible path across the antimeridian");
    assert_eq!(a, p);
    // Edges given across it: 175 to -175.
    let m = Mission::parse(
        &format!("{}lon_min = 175.0\nlon_max = -175.0\n", text(-179.0)),
        "edges.toml",
    )
    .expect("mission");
    let b = m.grid_bounds();
    assert_eq!((b.lon_min, b.lon_max), (175.0, 185.0));
    let ((_, slon), (_, dlon)) = m.route_points();
    assert_eq!((slon, dlon), (179.0, 181.0));
    assert!(plan(m).is_some());
}

/// `grid --json | head` and `fly --json | head` panicked on the closed
/// pipe; `plan` and `compare` printed line by line and panicked too.
#[test]
fn a_closed_output_pipe_ends_quietly() {
    let kmg = missions().join("kmg-dlc.toml");
    let class = missions().join("classroom.toml");
    let hazards = missions().join("kmg-dlc-hazards.toml");
    let runs: [Vec<&std::ffi::OsStr>; 7] = [
        vec!["grid".as_ref(), kmg.as_os_str(), "--json".as_ref()],
        vec!["grid".as_ref(), kmg.as_os_str()],
        vec!["plan".as_ref(), class.as_os_str()],
        vec!["plan".as_ref(), class.as_os_str(), "--json".as_ref()],
        vec!["compare".as_ref(), class.as_os_str(), "--runs".as_ref(), "1".as_ref()],
        vec![
            "compare".as_ref(),
            class.as_os_str(),
            "--runs".as_ref(),
            "1".as_ref(),
            "--json".as_ref(),
        ],
        vec![
            "fly".as_ref(),
            kmg.as_os_str(),
            "--events".as_ref(),
            hazards.as_os_str(),
            "--json".as_ref(),
        ],
    ];
    for args in runs {
        let mut child = bin()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("wxplan runs");
        // The reader goes away before anything is written.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("wxplan ends");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(stderr.trim().is_empty(), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    }
}

fn sweep(out: &Path, force: bool) -> std::process::Output {
    let mut c = bin();
    c.args(["sweep"])
        .arg(missions().join("classroom.toml"))
        .args([
            "--altitudes",
            "3000",
            "--days",
            "2020-05-27",
            "--algo",
            "optimal",
            "--out",
        ])
        .arg(out);
    if force {
        c.arg("--force");
    }
    c.output().expect("wxplan runs")
}

/// `sweep --out DIR` overwrote files and followed a link in DIR to a file
/// outside it.
#[test]
fn sweep_never_overwrites_without_force_nor_through_a_link() {
    let dir = scratch("sweep");
    let out = dir.join("out");
    let first = sweep(&out, false);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let csv = std::fs::read(out.join("sweep.csv")).expect("csv");
    assert!(!csv.is_empty());
    // Again without --force: refused, before any work, files unchanged.
    std::fs::write(out.join("sweep.csv"), b"mine").expect("write");
    let again = sweep(&out, false);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("sweep.csv") && stderr.contains("--force"), "{stderr}");
    assert_eq!(std::fs::read(out.join("sweep.csv")).expect("csv"), b"mine");
    // With --force: written whole.
    let forced = sweep(&out, true);
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    assert_eq!(std::fs::read(out.join("sweep.csv")).expect("csv"), csv);
    // A link in DIR to a file outside: refused even with --force, the
    // outside file untouched.
    #[cfg(unix)]
    {
        let outside = dir.join("outside.txt");
        std::fs::write(&outside, b"precious").expect("write");
        std::fs::remove_file(out.join("sweep.csv")).expect("rm");
        std::os::unix::fs::symlink(&outside, out.join("sweep.csv")).expect("symlink");
        let linked = sweep(&out, true);
        let stderr = String::from_utf8_lossy(&linked.stderr);
        assert_eq!(linked.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("link"), "{stderr}");
        assert_eq!(std::fs::read(&outside).expect("outside"), b"precious");
    }
    // No temporary file is left behind.
    let left: Vec<String> = std::fs::read_dir(&out)
        .expect("dir")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// The console config and key scripts were read with `read_to_string`:
/// `/dev/zero` grew until memory ran out and a FIFO blocked forever. They
/// are read as every other input is: regular files within a size limit.
#[test]
fn console_configs_and_key_scripts_are_read_only_from_regular_files() {
    let kmg = missions().join("kmg-dlc.toml");
    let d = scratch("console-special");
    let fifo = d.join("keys.fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    let mut specials = vec![(PathBuf::from("/dev/zero"), "a character device")];
    if made {
        specials.push((fifo.clone(), "a FIFO (named pipe)"));
    } else {
        eprintln!("SKIPPED (FIFO part): mkfifo is not available");
    }
    for (path, found) in specials.iter().filter(|(p, _)| p.exists()) {
        for (flag, what) in [("--config", "console config"), ("--keys", "key script")] {
            let out = bin()
                .arg("tui")
                .arg(&kmg)
                .arg(flag)
                .arg(path)
                .stdin(Stdio::null())
                .output()
                .expect("wxplan runs");
            let err = String::from_utf8_lossy(&out.stderr);
            assert_ne!(out.status.code(), Some(0), "{flag} {path:?}: {err}");
            assert!(
                err.contains(&format!("the {what} is {found}, expected a regular file")),
                "{flag} {path:?}: {err}"
            );
            assert_eq!(err.trim_end().lines().count(), 1, "{flag} {path:?}: {err}");
        }
    }
    // Too large: a script of more than the limit's bytes is refused by size.
    let big = d.join("big.keys");
    let limit = wxplan::files::read::MAX_KEY_SCRIPT_BYTES;
    std::fs::write(&big, vec![b'#'; usize::try_from(limit + 1).expect("fits")]).expect("write");
    let out = bin()
        .arg("tui")
        .arg(&kmg)
        .arg("--keys")
        .arg(&big)
        .output()
        .expect("wxplan runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("more than the {limit} bytes a key script may have")),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
