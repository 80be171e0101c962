//! Fuzzing every input format through its public parser: mission TOML,
//! events TOML, console config, key scripts and GRIB2 (issue 12).
//!
//! Each test runs a campaign of mutated and generated inputs
//! (`fuzz/engine.rs`): no input may panic, and no single allocation may
//! exceed 1 GiB (the test binary's allocator refuses it, which aborts with
//! the input's number). A run prints its counts, the largest allocation and
//! the slowest input; it asserts no time (machine speed varies).
//!
//! CI runs a short sample (2,000 inputs a format by default). The long
//! campaigns of `fuzz/README.md` set `WXPLAN_FUZZ_INPUTS` (and
//! `WXPLAN_FUZZ_SEED`), e.g.
//! `WXPLAN_FUZZ_INPUTS=1000000 nice -n 19 cargo test --test fuzz -- --nocapture --test-threads=1`.

#[path = "../fuzz/engine.rs"]
mod engine;
#[path = "../fuzz/grib2_build.rs"]
mod grib2_build;

use std::path::PathBuf;

use engine::{Report, Rng};
use wxplan::app::config::Config;
use wxplan::files::read::Kind;
use wxplan::flight::events::Events;
use wxplan::mission::Mission;
use wxplan::tui::script::Script;
use wxplan::weather::WeatherSource;
use wxplan::weather::grib::{self, GribSource};

#[global_allocator]
static ALLOC: engine::Counting = engine::Counting;

fn inputs() -> u64 {
    std::env::var("WXPLAN_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2_000)
}

fn seed(format: u64) -> u64 {
    let base: u64 = std::env::var("WXPLAN_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12);
    base.wrapping_mul(1_000_003).wrapping_add(format)
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read_seeds(paths: &[PathBuf]) -> Vec<Vec<u8>> {
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

/// Every file in `missions/` whose name passes `keep`.
fn mission_files(keep: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("missions"))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(&keep));
    v.sort();
    v
}

/// Fails with every panic of the campaign, after printing its summary.
fn finish(r: Report) {
    println!("{}", r.line());
    assert!(r.inputs > 0);
    assert!(
        r.panics.is_empty(),
        "{} inputs panicked (saved under target/fuzz-failures/), first: #{} {}",
        r.panics.len(),
        r.panics[0].0,
        r.panics[0].1
    );
    assert!(r.largest_alloc <= engine::ALLOC_LIMIT);
}

/// One-line errors that name the input.
fn check_error(e: &str, origin: &str) {
    assert!(!e.contains('\n'), "multi-line error: {e}");
    assert!(e.contains(origin), "error not naming the input: {e}");
}

/// A random TOML document from the seeds' lines: keys of every table with
/// their values swapped around.
fn generate_toml(rng: &mut Rng, dict: &[String]) -> Vec<u8> {
    let mut s = String::new();
    for _ in 0..rng.below(40) {
        if dict.is_empty() {
            break;
        }
        let line = rng.pick(dict);
        if rng.chance(5)
            && let Some((k, _)) = line.split_once('=')
        {
            s.push_str(&format!("{k}= {}\n", rng.pick(&engine::NUMBERS)));
            continue;
        }
        s.push_str(line);
        s.push('\n');
    }
    s.into_bytes()
}

#[test]
fn fuzz_mission_toml() {
    let seeds = read_seeds(&mission_files(|n| {
        n.ends_with(".toml") && !n.contains("hazards") && !n.contains("forecasts")
    }));
    assert!(!seeds.is_empty(), "no mission seeds in missions/");
    let dict = engine::dictionary(&seeds);
    let r = engine::campaign(
        "mission",
        seed(1),
        inputs(),
        seeds,
        true,
        Kind::Mission.max_bytes() as usize,
        |rng| generate_toml(rng, &dict),
        |b| {
            let Ok(t) = std::str::from_utf8(b) else { return false };
            match Mission::parse(t, "fuzz.toml") {
                Ok(m) => {
                    // What the commands derive before any work starts.
                    let _ = m.grid_bounds();
                    let _ = m.planner_counts();
                    let _ = m.origin();
                    true
                }
                Err(e) => {
                    check_error(&e.to_string(), "fuzz.toml");
                    false
                }
            }
        },
    );
    finish(r);
}

#[test]
fn fuzz_events_toml() {
    let seeds = read_seeds(&mission_files(|n| n.contains("hazards") || n.contains("forecasts")));
    assert!(!seeds.is_empty(), "no events seeds in missions/");
    let dict = engine::dictionary(&seeds);
    let m = Mission::load(&root().join("missions/kmg-dlc.toml")).expect("shipped mission");
    let bounds = m.grid_bounds();
    let r = engine::campaign(
        "events",
        seed(2),
        inputs(),
        seeds,
        true,
        Kind::Events.max_bytes() as usize,
        |rng| generate_toml(rng, &dict),
        |b| {
            let Ok(t) = std::str::from_utf8(b) else { return false };
            match Events::parse(t, "fuzz-events.toml", bounds) {
                Ok(ev) => {
                    let _ = format!("{ev:?}").len();
                    true
                }
                Err(e) => {
                    check_error(&e.to_string(), "fuzz-events.toml");
                    false
                }
            }
        },
    );
    finish(r);
}

/// Console configs: the documented example and the keys of every command.
fn config_seeds() -> Vec<Vec<u8>> {
    let full = "max_fps = 10\nascii = false\ncolor = true\nlevel_step_m = 1000\nexport_dir = \".\"\nstart_rate = 0\n\n[keys]\npause = [\"space\", \"p\"]\ncycle_layer = \"v\"\ncursor_right = [\"right\", \"l\"]\nquit = \"q\"\n";
    let kebab = "max-fps = 30\nlevel-step-m = 500\n[keys]\ncycle-layer = \"ctrl+v\"\n";
    vec![
        full.as_bytes().to_vec(),
        kebab.as_bytes().to_vec(),
        b"ascii = true\n".to_vec(),
    ]
}

#[test]
fn fuzz_console_config() {
    let seeds = config_seeds();
    let dict = engine::dictionary(&seeds);
    let r = engine::campaign(
        "console-config",
        seed(3),
        inputs(),
        seeds,
        true,
        Kind::ConsoleConfig.max_bytes() as usize,
        |rng| generate_toml(rng, &dict),
        |b| {
            let Ok(t) = std::str::from_utf8(b) else { return false };
            match Config::parse(t, "fuzz-console.toml") {
                Ok(_) => true,
                Err(e) => {
                    check_error(&e.to_string(), "fuzz-console.toml");
                    false
                }
            }
        },
    );
    finish(r);
}

/// Key scripts: every item kind and a spread of key names.
fn script_seeds() -> Vec<Vec<u8>> {
    let items = [
        "# a comment",
        "wait-iter 5",
        "wait-done",
        "screen",
        "wait-flight",
        "wait-flight-h 1.5",
        "wait-steps 10",
        "wait-replans 2",
        "wait-avoid",
        "q",
        "x",
        "space",
        "left",
        "ctrl+c",
        "shift+tab",
        "enter",
        "esc",
        "f5",
        "p",
        "v",
    ];
    vec![items.join("\n").into_bytes(), b"x\nwait-iter 3\nscreen\n".to_vec()]
}

#[test]
fn fuzz_key_scripts() {
    let seeds = script_seeds();
    let dict = engine::dictionary(&seeds);
    let r = engine::campaign(
        "key-script",
        seed(4),
        inputs(),
        seeds,
        true,
        Kind::KeyScript.max_bytes() as usize,
        |rng| {
            let mut s = String::new();
            for _ in 0..rng.below(30) {
                s.push_str(rng.pick(&dict).as_str());
                if rng.chance(4) {
                    s.push(' ');
                    let x: &str = engine::NUMBERS[rng.below(engine::NUMBERS.len())];
                    s.push_str(x);
                }
                s.push('\n');
            }
            s.into_bytes()
        },
        |b| {
            let Ok(t) = std::str::from_utf8(b) else { return false };
            match Script::parse(t, "fuzz.keys") {
                Ok(_) => true,
                Err(e) => {
                    check_error(&e.to_string(), "fuzz.keys");
                    false
                }
            }
        },
    );
    finish(r);
}

/// The shared data folder, if present (`../shared/data` beside the
/// checkout, else `/work/shared/data`).
fn data_dir() -> Option<PathBuf> {
    [root().join("../shared/data"), PathBuf::from("/work/shared/data")]
        .into_iter()
        .find(|d| d.join("gfs.complex.grib2").is_file())
}

/// GRIB2 seeds: small generated products (every packing path of the
/// writer), and the first message of each shared file that is small.
fn grib_seeds() -> Vec<Vec<u8>> {
    let mut seeds = vec![
        grib2_build::product(&[850, 700, 500], 4, 3, 30.0, 110.0),
        grib2_build::product(&[1000, 300], 3, 3, -10.0, 175.0),
    ];
    let mut masked = grib2_build::Field::grid((0, 0), 50_000, 5, 4, 20.0, 100.0, |i, j| {
        if (i + j) % 3 == 0 {
            f64::NAN
        } else {
            250.0 + f64::from(i)
        }
    });
    masked.bits = 12;
    seeds.push(grib2_build::message(&masked).0);
    if let Some(d) = data_dir() {
        // Small real messages: the 2.5 degree GFS file (complex packing with
        // spatial differencing, 10,512 points), NAM (Lambert conformal) and
        // GRIB1.
        for (f, n) in [
            ("gfs.t12z.pgrbf120.2p5deg.grib2", 4),
            ("nam.t00z.awp21100.tm00.grib2", 2),
            ("ecmwf-pl-regular-ll.grib1", 1),
        ] {
            if let Ok(b) = std::fs::read(d.join(f)) {
                seeds.extend(messages(&b).into_iter().take(n));
            }
        }
    }
    seeds
}

/// The first GRIB message of the bytes (or all of them).
fn first_message(b: &[u8]) -> Vec<u8> {
    if b.len() >= 16 && &b[..4] == b"GRIB" {
        let mut n = [0u8; 8];
        n.copy_from_slice(&b[8..16]);
        let len = u64::from_be_bytes(n) as usize;
        if len <= b.len() {
            return b[..len].to_vec();
        }
    }
    b.to_vec()
}

/// The GRIB messages of the bytes, one by one (edition 1 or 2).
fn messages(b: &[u8]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let mut at = 0;
    while at + 16 <= b.len() && &b[at..at + 4] == b"GRIB" {
        let len = if b[at + 7] == 1 {
            (usize::from(b[at + 4]) << 16) | (usize::from(b[at + 5]) << 8) | usize::from(b[at + 6])
        } else {
            let mut n = [0u8; 8];
            n.copy_from_slice(&b[at + 8..at + 16]);
            u64::from_be_bytes(n) as usize
        };
        if len == 0 || at + len > b.len() {
            break;
        }
        out.push(b[at..at + len].to_vec());
        at += len;
    }
    out
}

/// A random field: grid size, position, scanning, bits, bitmap.
fn generate_grib(rng: &mut Rng) -> Vec<u8> {
    if rng.chance(3) {
        let levels: Vec<u32> = (0..rng.below(4) + 1)
            .map(|_| *rng.pick(&[1000u32, 925, 850, 700, 500, 300, 200]))
            .collect();
        return grib2_build::product(
            &levels,
            rng.below(6) as u32 + 2,
            rng.below(6) as u32 + 2,
            rng.below(120) as f64 - 60.0,
            rng.below(360) as f64 - 180.0,
        );
    }
    let params = [
        (0u8, 0u8),
        (1, 1),
        (1, 0),
        (2, 2),
        (2, 3),
        (3, 5),
        (3, 4),
        (3, 0),
        (0, 1),
    ];
    let (ni, nj) = (rng.below(12) as u32 + 1, rng.below(12) as u32 + 1);
    let missing = rng.below(4);
    let mut f = grib2_build::Field::grid(
        *rng.pick(&params),
        *rng.pick(&[100_000u32, 85_000, 50_000, 0]),
        ni,
        nj,
        rng.below(170) as f64 - 85.0,
        rng.below(720) as f64 - 360.0,
        |i, j| {
            if missing > 0 && (i * 7 + j) % 5 == 0 {
                f64::NAN
            } else {
                f64::from(i * 3 + j)
            }
        },
    );
    f.bits = *rng.pick(&[0u8, 1, 7, 8, 12, 16, 24, 31]);
    f.scanning = *rng.pick(&[0x40u8, 0x00, 0x80, 0xc0, 0x20, 0x10]);
    f.dlat = *rng.pick(&[1.0, 0.25, 2.5, 0.0]);
    f.dlon = *rng.pick(&[1.0, 0.25, 2.5, 0.0, 360.0 / f64::from(ni)]);
    f.step_h = *rng.pick(&[0u32, 6, 120, u32::MAX]);
    f.surface.0 = *rng.pick(&[100u8, 1, 103, 255]);
    f.bitmap = rng.chance(3);
    grib2_build::message(&f).0
}

#[test]
fn fuzz_grib2() {
    let seeds = grib_seeds();
    let r = engine::campaign(
        "grib2",
        seed(5),
        inputs(),
        seeds,
        false,
        1 << 20,
        generate_grib,
        run_grib,
    );
    finish(r);
}

/// The real files' messages as seeds (1 M points a field for PNG, JPEG 2000
/// and complex packing): slower inputs, a smaller share of the campaigns.
#[test]
fn fuzz_grib2_real_fields() {
    let Some(d) = data_dir() else {
        eprintln!("SKIPPED: no shared data for the GRIB2 real-field campaign");
        return;
    };
    let seeds: Vec<Vec<u8>> = [
        "gfs.complex.grib2",
        "gfs.png.grib2",
        "gfs.jpeg.grib2",
        "jma-meps-20190605-pall.grib2",
    ]
    .iter()
    .filter_map(|f| std::fs::read(d.join(f)).ok())
    .map(|b| first_message(&b))
    .collect();
    let n = (inputs() / 20).max(100);
    let r = engine::campaign("grib2-real", seed(6), n, seeds, false, 4 << 20, generate_grib, run_grib);
    finish(r);
}

/// Every GRIB2 reader on the bytes: the source, the inventory and a point.
fn run_grib(b: &[u8]) -> bool {
    {
        let a = GribSource::from_bytes("fuzz.grib2", b).map(|s| {
            let _ = s.column(0, 30.0, 110.0);
            let _ = s.column(0, -89.0, 179.9);
        });
        let i = grib::inventory_bytes("fuzz.grib2", b);
        let p = grib::point_values_bytes("fuzz.grib2", b, 30.0, 110.0);
        let accepted = a.is_ok()
            || i.as_ref()
                .is_ok_and(|inv| inv.fields.iter().any(|f| f.decoded == Some(Ok(()))));
        if let Ok(inv) = &i {
            for f in &inv.fields {
                if let Some(Err(e)) = &f.decoded {
                    assert!(!e.contains('\n'), "multi-line decode error: {e}");
                    assert!(
                        !e.contains("UnclassifiedError") && !e.contains("LengthMismatch"),
                        "the crate's enum leaks: {e}"
                    );
                }
            }
        }
        for e in [a.err(), i.err(), p.err()].into_iter().flatten() {
            check_error(&e.to_string(), "fuzz.grib2");
        }
        accepted
    }
}

/// The campaigns' inputs stay reproducible: the same seed gives the same
/// inputs, so a reported input number can be found again.
#[test]
fn campaigns_are_reproducible() {
    let make = |rng: &mut Rng| (0..rng.below(20)).map(|_| rng.next() as u8).collect::<Vec<u8>>();
    let mut seen_a = Vec::new();
    let mut seen_b = Vec::new();
    engine::campaign("a", 7, 200, vec![b"abc".to_vec()], true, 1 << 10, make, |b| {
        seen_a.push(b.to_vec());
        b.len() % 2 == 0
    });
    engine::campaign("b", 7, 200, vec![b"abc".to_vec()], true, 1 << 10, make, |b| {
        seen_b.push(b.to_vec());
        b.len() % 2 == 0
    });
    assert_eq!(seen_a, seen_b);
    assert!(seen_a.iter().any(|x| x != b"abc"), "mutations change the input");
}

/// Writes the seed corpora of the coverage-guided targets
/// (`fuzz/libfuzzer`, see `fuzz/README.md`) from the same seeds and
/// generators as the campaigns above, under `fuzz/libfuzzer/seeds/TARGET/`
/// (`grib2-real/` holds the large real fields, a campaign of its own).
/// Every seed is checked to be one the parser accepts, so a seed corpus of
/// refused inputs fails here. Run with
/// `cargo test --test fuzz -- --ignored write_libfuzzer_seeds`.
#[test]
#[ignore = "writes files: the seed corpora for cargo-fuzz"]
fn write_libfuzzer_seeds() {
    let out = root().join("fuzz/libfuzzer/seeds");
    let write = |target: &str, seeds: &[Vec<u8>], accepts: &dyn Fn(&[u8]) -> bool| {
        let dir = out.join(target);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        let mut accepted = 0;
        for (n, s) in seeds.iter().enumerate() {
            let p = dir.join(format!("seed-{n:03}"));
            std::fs::write(&p, s).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            accepted += usize::from(accepts(s));
        }
        println!(
            "{target}: {} seeds ({accepted} accepted) in {}",
            seeds.len(),
            dir.display()
        );
        assert!(accepted > 0, "no {target} seed is accepted by its parser");
    };
    let text = |b: &[u8]| std::str::from_utf8(b).map(str::to_owned).unwrap_or_default();
    let mut missions = read_seeds(&mission_files(|n| {
        n.ends_with(".toml") && !n.contains("hazards") && !n.contains("forecasts")
    }));
    missions.extend(read_seeds(&[root().join("docs/limits-cap.toml")]));
    write("mission", &missions, &|b| Mission::parse(&text(b), "m.toml").is_ok());
    let bounds = Mission::load(&root().join("missions/kmg-dlc.toml"))
        .expect("shipped mission")
        .grid_bounds();
    let events = read_seeds(&mission_files(|n| n.contains("hazards") || n.contains("forecasts")));
    write("events", &events, &|b| {
        Events::parse(&text(b), "e.toml", bounds).is_ok()
    });
    write("console_config", &config_seeds(), &|b| {
        Config::parse(&text(b), "c.toml").is_ok()
    });
    let mut scripts = script_seeds();
    let items = text(&scripts[0]);
    scripts.extend(items.lines().map(|l| format!("{l}\n").into_bytes()));
    write("key_script", &scripts, &|b| Script::parse(&text(b), "k.keys").is_ok());
    let mut gribs = grib_seeds();
    let mut rng = Rng::new(seed(5));
    gribs.extend((0..40).map(|_| generate_grib(&mut rng)));
    write("grib2", &gribs, &|b| run_grib(b));
    if let Some(d) = data_dir() {
        let real: Vec<Vec<u8>> = [
            "gfs.complex.grib2",
            "gfs.png.grib2",
            "gfs.jpeg.grib2",
            "jma-meps-20190605-pall.grib2",
        ]
        .iter()
        .filter_map(|f| std::fs::read(d.join(f)).ok())
        .map(|b| first_message(&b))
        .collect();
        write("grib2-real", &real, &|b| run_grib(b));
    }
}
