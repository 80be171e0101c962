//! Every input bounded before it is read, every wait bounded in time
//! (issue 22): the binary as a user runs it, with its peak memory measured
//! by the kernel (`wait4`'s `ru_maxrss` of that one child).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wxplan-bounds-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

const MISSION: &str = r#"
name = "tiny"
[route]
start = { lat = 26.0, lon = 101.0 }
dest = { lat = 30.0, lon = 106.0 }
[grid]
lat_min = 25.0
lat_max = 31.0
lon_min = 100.0
lon_max = 107.0
resolution_deg = 0.5
[iiwd]
i_max = 5
"#;

/// What a run of the binary left: exit code, stdout (at most what was
/// read), stderr, and its peak resident memory in MiB.
struct Run {
    code: Option<i32>,
    stdout: Vec<u8>,
    stderr: String,
    peak_mib: f64,
}

/// Runs the binary with `args`; stdout and stderr go to files (so a flood
/// of output cannot fill a pipe), and the child is reaped with `wait4` for
/// its own rusage.
fn wxplan(dir: &Path, args: &[&str]) -> Run {
    let (o, e) = (dir.join("stdout"), dir.join("stderr"));
    let child = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(args)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&o).expect("stdout file"))
        .stderr(std::fs::File::create(&e).expect("stderr file"))
        .spawn()
        .expect("runs");
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: rusage is plain data the kernel fills; pid is our own child,
    // not yet reaped (std's Child is dropped without waiting).
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let got = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(got, pid, "wait4: {}", std::io::Error::last_os_error());
    drop(child);
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    Run {
        code,
        stdout: std::fs::read(&o).unwrap_or_default(),
        stderr: std::fs::read_to_string(&e).unwrap_or_default(),
        // ru_maxrss is in KiB on Linux.
        peak_mib: usage.ru_maxrss as f64 / 1024.0,
    }
}

/// `key = [item,item,...]` of about `bytes` bytes.
fn flood(key: &str, item: &str, bytes: usize) -> String {
    let n = bytes / (item.len() + 1);
    let mut s = String::with_capacity(bytes + 64);
    s.push_str(key);
    s.push_str(" = [");
    for _ in 0..n {
        s.push_str(item);
        s.push(',');
    }
    s.push_str("]\n");
    s
}

fn one_line(r: &Run) -> &str {
    let t = r.stderr.trim_end();
    assert!(
        !t.is_empty() && !t.contains('\n'),
        "expected one line, got {:?}",
        r.stderr
    );
    t
}

#[test]
fn floods_of_items_are_refused_in_one_line_within_64_mib() {
    let d = temp_dir("floods");
    let m = d.join("tiny.toml");
    std::fs::write(&m, MISSION).expect("write");
    let k = d.join("q.keys");
    std::fs::write(&k, "q\n").expect("write");
    let ms = m.to_str().expect("utf-8");
    let ks = k.to_str().expect("utf-8");
    // The issue's files: 16 MiB events of `forecast_h = [1,...]` (8.4 M
    // items) and of `hazard = [{},...]`, a 4 MiB mission of `x = [1,...]`;
    // each just under its byte cap.
    let ev_cap = wxplan::files::read::MAX_EVENTS_BYTES as usize - 64;
    let mi_cap = wxplan::files::read::MAX_MISSION_BYTES as usize - 64;
    let cases = [
        (
            "forecast.toml",
            flood("forecast_h", "1", ev_cap),
            "forecast_h: more than 1000 items",
        ),
        (
            "hazards.toml",
            flood("hazard", "{}", ev_cap),
            "hazard: more than 1000 items",
        ),
        ("blank.toml", "\n".repeat(ev_cap), "more than 1000000 TOML tokens"),
    ];
    for (name, text, want) in cases {
        let p = d.join(name);
        std::fs::write(&p, text).expect("write");
        let r = wxplan(&d, &["tui", ms, "--keys", ks, "--events", p.to_str().expect("utf-8")]);
        let line = one_line(&r);
        assert!(line.starts_with(&format!("wxplan: {}:1", p.display())), "{line}");
        assert!(line.contains(want), "{line}");
        assert_eq!(r.code, Some(1), "{line}");
        assert!(r.peak_mib < 64.0, "{name}: peak {:.1} MiB", r.peak_mib);
        eprintln!("{name}: refused at a peak of {:.1} MiB", r.peak_mib);
    }
    let big = d.join("big.toml");
    std::fs::write(&big, format!("{MISSION}\n[export]\n{}", flood("x", "1", mi_cap - 400))).expect("write");
    let r = wxplan(&d, &["grid", big.to_str().expect("utf-8")]);
    let line = one_line(&r);
    assert!(line.contains("export.x: more than 10000 items"), "{line}");
    assert!(r.peak_mib < 64.0, "mission: peak {:.1} MiB", r.peak_mib);
    eprintln!("mission: refused at a peak of {:.1} MiB", r.peak_mib);
    let _ = std::fs::remove_dir_all(&d);
}

/// The console on the tiny mission with a key script of `keys` (written
/// to `name` in `d`) and `extra` arguments.
fn key_script(d: &Path, name: &str, keys: &str, extra: &[&str]) -> Run {
    let m = d.join("tiny.toml");
    std::fs::write(&m, MISSION).expect("write");
    let k = d.join(name);
    std::fs::write(&k, keys).expect("write");
    let mut args = vec!["tui", m.to_str().expect("utf-8"), "--keys", k.to_str().expect("utf-8")];
    args.extend_from_slice(extra);
    wxplan(d, &args)
}

#[test]
fn a_million_keys_end_at_the_timeout_with_one_line() {
    let d = temp_dir("keys");
    // `l` moves the cursor east: every key redraws, none ends the console.
    let r = key_script(&d, "many.keys", &"l\n".repeat(1_000_000), &["--timeout", "2"]);
    let line = one_line(&r);
    assert!(line.contains("timed out: the script ran"), "{line}");
    assert!(line.contains("over --timeout 2 s"), "{line}");
    assert_eq!(r.code, Some(1));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_screens_stop_at_the_output_cap() {
    let d = temp_dir("screens");
    let r = key_script(
        &d,
        "flood.keys",
        &"screen\n".repeat(100_000),
        &["--size", "200x100", "--max-output", "1"],
    );
    let line = one_line(&r);
    assert!(
        line.contains("screen: the screens would print more than 1 MB (--max-output 1)"),
        "{line}"
    );
    // The screens printed stay under the cap; the final screen follows them
    // (one screen, at most 200 x 100 cells of up to 4 bytes).
    let screens = r.stdout.len() as u64;
    assert!(screens <= 1_000_000 + 4 * 101 * 201, "{screens} bytes");
    assert!(screens > 500_000, "{screens} bytes");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn counts_on_the_command_line_have_a_maximum_said_in_one_line() {
    let d = temp_dir("counts");
    let m = d.join("tiny.toml");
    std::fs::write(&m, MISSION).expect("write");
    let ms = m.to_str().expect("utf-8");
    let k = d.join("q.keys");
    std::fs::write(&k, "q\n").expect("write");
    let ks = k.to_str().expect("utf-8");
    let altitudes: Vec<String> = (0..999).map(|i| (i * 10).to_string()).collect();
    let altitudes = altitudes.join(",");
    for (args, want) in [
        (
            vec!["compare", ms, "--runs", "4294967295"],
            "wxplan: --runs: 4294967295 is more than 10000 (the most runs per algorithm a comparison makes)",
        ),
        (
            vec!["plan", ms, "--iterations", "18446744073709551615"],
            "wxplan: --iterations: 18446744073709551615 is more than 100000 (the most iiwd.i_max may be for --algo iiwd)",
        ),
        (
            vec!["tui", ms, "--keys", ks, "--size", "10000x10000"],
            "wxplan: --size: 10000x10000 is larger than 1000x1000 (the most a key script renders)",
        ),
        (
            vec![
                "sweep",
                ms,
                "--days",
                "2020-01-01..2020-12-31",
                "--altitudes",
                &altitudes,
            ],
            "999 altitudes x 366 days is 365634 plans, more than 20000 (the most a sweep makes)",
        ),
        (
            vec!["plan", ms, "--no-such-flag"],
            "wxplan: unexpected argument '--no-such-flag' found",
        ),
    ] {
        let r = wxplan(&d, &args);
        let line = one_line(&r);
        assert!(line.contains(want), "{args:?}: {line}");
        assert_ne!(r.code, Some(0), "{args:?}");
    }
    // --help is still clap's, on stdout.
    let r = wxplan(&d, &["compare", "--help"]);
    assert_eq!(r.code, Some(0));
    assert!(String::from_utf8_lossy(&r.stdout).contains("Usage: wxplan compare"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_memory_budget_refuses_the_grid_before_it_is_built() {
    let d = temp_dir("budget");
    let cap = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/limits-cap.toml")).expect("read");
    let m = d.join("cap-512.toml");
    std::fs::write(&m, format!("{cap}\n[limits]\nmemory_mb = 512\n")).expect("write");
    let ms = m.to_str().expect("utf-8");
    for cmd in ["grid", "plan"] {
        let r = wxplan(&d, &[cmd, ms]);
        let line = one_line(&r);
        assert!(
            line.contains("the planning grid would need about 802 MiB of memory (estimated before it is built), above the limit of 512 MiB"),
            "{cmd}: {line}"
        );
        assert_eq!(r.code, Some(2), "{cmd}: a refusal over the budget exits 2");
        assert!(r.peak_mib < 512.0, "{cmd}: peak {:.1} MiB", r.peak_mib);
        eprintln!(
            "{cmd} on limits-cap, memory_mb = 512: refused at a peak of {:.1} MiB",
            r.peak_mib
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_big_file_that_is_not_grib_is_refused_in_little_memory() {
    let d = temp_dir("notgrib");
    let p = d.join("big.grib2");
    // A sparse file of 1.9 GB: zeros, no "GRIB" in it.
    let f = std::fs::File::create(&p).expect("create");
    f.set_len(1_900_000_000).expect("set_len");
    drop(f);
    let r = wxplan(&d, &["inspect", p.to_str().expect("utf-8")]);
    let line = one_line(&r);
    assert!(line.contains("big.grib2"), "{line}");
    assert_ne!(r.code, Some(0));
    assert!(r.peak_mib < 64.0, "peak {:.1} MiB", r.peak_mib);
    eprintln!("1.9 GB non-GRIB file: refused at a peak of {:.1} MiB", r.peak_mib);
    let _ = std::fs::remove_dir_all(&d);
}
