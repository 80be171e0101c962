//! `wxplan tui --keys` as a user runs it: the binary, a mission file and a
//! key script on disk.

use std::path::PathBuf;
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wxplan-cli-{name}-{}", std::process::id()));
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

fn wxplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("runs")
}

#[test]
fn a_key_script_prints_the_final_screen_at_the_size_asked() {
    let d = temp_dir("ok");
    let (m, k) = (d.join("tiny.toml"), d.join("demo.keys"));
    std::fs::write(&m, MISSION).expect("write");
    std::fs::write(&k, "# demo\nwait-iter 3\nm\nscreen\ni\nwait-done\n").expect("write");
    let out = wxplan(&[
        "tui",
        m.to_str().expect("utf-8"),
        "--keys",
        k.to_str().expect("utf-8"),
        "--size",
        "100x30",
        "--seed",
        "5",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let (before, screens) = text.split_once("--- screen (line 4) ---\n").expect("the screen marker");
    assert!(before.is_empty(), "{before}");
    let screens: Vec<&str> = screens.lines().collect();
    // The `screen` item and the final screen, 30 lines each.
    assert_eq!(screens.len(), 60, "{text}");
    assert!(screens.iter().all(|l| l.chars().count() <= 100));
    assert!(screens[0].contains("icing Ic"), "{}", screens[0]);
    assert!(screens[30..].iter().any(|l| l.contains("inspector")), "{text}");
    assert!(text.contains("tiny"));
    assert!(text.contains("seed        5"), "{text}");
    // Same script, same seed: same output.
    let again = wxplan(&[
        "tui",
        m.to_str().expect("utf-8"),
        "--keys",
        k.to_str().expect("utf-8"),
        "--size",
        "100x30",
        "--seed",
        "5",
    ]);
    assert_eq!(out.stdout, again.stdout);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_inputs_are_one_line_errors() {
    let d = temp_dir("bad");
    let (m, k) = (d.join("tiny.toml"), d.join("bad.keys"));
    std::fs::write(&m, MISSION).expect("write");
    std::fs::write(&k, "wait-iter 2\nspcae\n").expect("write");
    let ms = m.to_str().expect("utf-8");
    let ks = k.to_str().expect("utf-8");
    let cfg = d.join("bad.toml");
    std::fs::write(&cfg, "[keys]\npause = \"x\"\n").expect("write");
    let missing = d.join("nope.toml");
    for (args, want) in [
        (vec!["tui", ms, "--keys", ks], format!("{ks}:2: expected a key")),
        (
            vec!["tui", ms, "--keys", ks, "--size", "100"],
            "expected a size WxH".to_string(),
        ),
        (
            vec!["tui", missing.to_str().expect("utf-8"), "--keys", ks],
            format!("{}: cannot read the mission file", missing.display()),
        ),
        (
            vec!["tui", ms, "--keys", ks, "--config", cfg.to_str().expect("utf-8")],
            format!("{}: keys: `x` is bound to both", cfg.display()),
        ),
    ] {
        let out = wxplan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(&want), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_kebab_case_config_still_works_with_one_warning_line() {
    let d = temp_dir("kebab");
    let (m, k, c) = (d.join("tiny.toml"), d.join("demo.keys"), d.join("old.toml"));
    std::fs::write(&m, MISSION).expect("write");
    std::fs::write(&k, "v\n").expect("write");
    std::fs::write(&c, "max-fps = 20\n[keys]\ncycle-layer = \"v\"\n").expect("write");
    let out = wxplan(&[
        "tui",
        m.to_str().expect("utf-8"),
        "--keys",
        k.to_str().expect("utf-8"),
        "--config",
        c.to_str().expect("utf-8"),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("deprecated") && err.contains("keys.cycle_layer") && err.contains("max_fps"),
        "{err}"
    );
    // The rebinding took effect: `v` cycled to the icing layer.
    assert!(String::from_utf8_lossy(&out.stdout).contains("icing Ic"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_console_flags_work_without_the_tui_word_and_bad_scripts_fail() {
    let d = temp_dir("flags");
    let (m, k) = (d.join("tiny.toml"), d.join("demo.keys"));
    std::fs::write(&m, MISSION).expect("write");
    std::fs::write(&k, "wait-iter 2\nscreen # a note after an item\n").expect("write");
    let (m, k) = (m.to_str().expect("utf-8"), k.to_str().expect("utf-8"));
    let out = wxplan(&["--ascii", m, "--keys", k, "--size", "80x24"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.is_ascii() && text.contains("tiny"), "{text}");
    // The subcommands still parse as before.
    let out = wxplan(&["grid", m, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // A flight wait with no flight, and items after a quit, are errors.
    for (script, want) in [
        ("wait-flight\n", ":1: wait-flight: no flight (p starts one)"),
        ("wait-steps 3\n", ":1: wait-steps 3: no flight (p starts one)"),
        ("q\nwait-iter 3\n", ":2: the console quit at line 1; nothing may follow"),
    ] {
        std::fs::write(k, script).expect("write");
        let out = wxplan(&[m, "--keys", k]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{script}: {err}");
        assert!(err.trim_end().ends_with(want), "{script}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `wxplan` with no mission, run where there is no missions/ folder (an
/// installed binary over SSH), plans the default mission built in.
#[test]
fn the_default_mission_is_built_in() {
    let d = temp_dir("built-in");
    let k = d.join("done.keys");
    std::fs::write(&k, "wait-iter 2\nscreen\n").expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["--keys", k.to_str().expect("utf-8")])
        .current_dir(&d)
        .env("NO_COLOR", "1")
        .output()
        .expect("runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("KMG-DLC"), "{stdout}");
    let _ = std::fs::remove_dir_all(&d);
}
