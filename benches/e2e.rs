//! End to end and paired (issue 26): each figure is a whole job as a user
//! runs it, the release `wxplan` binary started as a process on a mission
//! file, measured by the kernel (`wait4`'s rusage: user + system CPU time
//! and peak resident memory) beside wall time. Jobs run round-robin, one
//! round after another, so the machine's drift (it can move 2x within an
//! hour here) falls on every job alike; a pair's ratio is taken within each
//! round (B / A of the same round) and reported as the median of the rounds
//! with their spread (min..max). Nothing is asserted: the output is the
//! measurement.
//!
//! ```text
//! cargo bench --bench e2e                       # a table
//! cargo bench --bench e2e -- --rounds 11 --json # one JSON object
//! ```
//!
//! The pairs: the frozen KMG-DLC optimum against the same mission on
//! evolving weather (4D) and over five flight levels (3D), graphs included;
//! `plan --algo iiwd` against the console running the same planner on the
//! same mission to done (`tui --keys`: the console's runtime attached).
//! Singles: the GFS product to its grid, IIWD on KMG-DLC, the China
//! optimum at 0.05 deg.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One job: a name and the arguments of `wxplan`.
struct Job {
    name: &'static str,
    args: Vec<String>,
}

/// What the kernel says about one run.
#[derive(Clone, Copy)]
struct Sample {
    wall_s: f64,
    cpu_s: f64,
    rss_mib: f64,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let rounds = args
        .iter()
        .position(|a| a == "--rounds")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(7)
        .clamp(1, 1000);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("wxplan-e2e-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("e2e: {}: {e}", dir.display());
        std::process::exit(1);
    }
    let kmg = root.join("missions/kmg-dlc.toml");
    let evolving = variant(
        &dir,
        &kmg,
        "evolving.toml",
        None,
        "\n[planning]\nweather = \"evolving\"\n",
    );
    let levels = variant(
        &dir,
        &kmg,
        "levels.toml",
        Some("levels_m = [4500.0, 5250.0, 6000.0, 6750.0, 7500.0]\nmax_level_changes = 4\n"),
        "\n[planning]\nweather = \"evolving\"\n",
    );
    let china = root.join("missions/gfs-2011-01-15-china.toml");
    let china_fine = fine(&dir, &china);
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let keys = dir.join("done.keys");
    let _ = std::fs::write(&keys, "wait-done\nq\n");
    let plan = |m: &Path, algo: &str| vec!["plan".into(), s(m), "--algo".into(), algo.into()];
    let jobs = [
        Job {
            name: "kmg-dlc optimum (frozen)",
            args: plan(&kmg, "optimal"),
        },
        Job {
            name: "kmg-dlc optimum 4D (evolving)",
            args: plan(&evolving, "optimal"),
        },
        Job {
            name: "kmg-dlc optimum 3D (5 levels, evolving)",
            args: plan(&levels, "optimal"),
        },
        Job {
            name: "kmg-dlc iiwd (plan)",
            args: plan(&kmg, "iiwd"),
        },
        Job {
            name: "kmg-dlc iiwd (console attached)",
            args: vec![
                "tui".into(),
                s(&kmg),
                "--keys".into(),
                s(&keys),
                "--size".into(),
                "120x40".into(),
            ],
        },
        Job {
            name: "gfs china grib to grid",
            args: vec!["grid".into(), s(&china)],
        },
        Job {
            name: "china 0.05 deg optimum",
            args: plan(&china_fine, "optimal"),
        },
    ];
    // (A, B, what B / A measures)
    let pairs = [(0, 1, "4D / frozen"), (0, 2, "3D / frozen"), (3, 4, "console / plan")];
    let mut samples: Vec<Vec<Sample>> = vec![Vec::new(); jobs.len()];
    for r in 0..rounds {
        for (k, job) in jobs.iter().enumerate() {
            match run(root, &job.args) {
                Ok(x) => samples[k].push(x),
                Err(e) => {
                    eprintln!("e2e: {} (round {}): {e}", job.name, r + 1);
                    std::process::exit(1);
                }
            }
        }
        if !json {
            eprintln!("e2e: round {} of {rounds} done", r + 1);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let rows: Vec<serde_json::Value> = jobs
        .iter()
        .zip(&samples)
        .map(|(j, x)| {
            serde_json::json!({
                "job": j.name,
                "args": j.args.iter().map(|a| a.replace(&s(root), ".")).collect::<Vec<_>>(),
                "wall_s": stat(x.iter().map(|v| v.wall_s)),
                "cpu_s": stat(x.iter().map(|v| v.cpu_s)),
                "rss_mib": stat(x.iter().map(|v| v.rss_mib)),
            })
        })
        .collect();
    let ratios: Vec<serde_json::Value> = pairs
        .iter()
        .map(|&(a, b, what)| {
            let per_round = |f: fn(&Sample) -> f64| stat(samples[a].iter().zip(&samples[b]).map(|(x, y)| f(y) / f(x)));
            serde_json::json!({
                "ratio": what,
                "a": jobs[a].name,
                "b": jobs[b].name,
                "cpu": per_round(|v| v.cpu_s),
                "wall": per_round(|v| v.wall_s),
                "rss": per_round(|v| v.rss_mib),
            })
        })
        .collect();
    if json {
        let out = serde_json::json!({
            "rounds": rounds,
            "cores": std::thread::available_parallelism().map_or(0, |n| n.get()),
            "load_before": load(),
            "jobs": rows,
            "pairs": ratios,
        });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return;
    }
    println!("{rounds} rounds, medians (min..max); load average {}", load());
    println!("{:<42} {:>22} {:>22} {:>20}", "job", "CPU s", "wall s", "peak RSS MiB");
    for r in &rows {
        println!(
            "{:<42} {:>22} {:>22} {:>20}",
            r["job"].as_str().unwrap_or(""),
            cell(&r["cpu_s"], 3),
            cell(&r["wall_s"], 3),
            cell(&r["rss_mib"], 1)
        );
    }
    println!();
    println!(
        "{:<16} {:>22} {:>22} {:>20}",
        "pair (per round)", "CPU", "wall", "peak RSS"
    );
    for r in &ratios {
        println!(
            "{:<16} {:>22} {:>22} {:>20}",
            r["ratio"].as_str().unwrap_or(""),
            cell(&r["cpu"], 2),
            cell(&r["wall"], 2),
            cell(&r["rss"], 2)
        );
    }
}

/// A copy of `mission` in `dir` with `after_takeoff` inserted after its
/// `takeoff` line and `tail` appended; relative weather paths made
/// absolute, so the copy finds what the original does.
fn variant(dir: &Path, mission: &Path, name: &str, after_takeoff: Option<&str>, tail: &str) -> PathBuf {
    let text = read(mission);
    let mut out = String::new();
    for line in text.lines() {
        out.push_str(line);
        out.push('\n');
        if let Some(extra) = after_takeoff
            && line.trim_start().starts_with("takeoff")
        {
            out.push_str(extra);
        }
    }
    out.push_str(tail);
    write(dir, name, &absolute(mission, &out))
}

/// The China mission at 0.05 deg.
fn fine(dir: &Path, mission: &Path) -> PathBuf {
    let text = read(mission)
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("resolution_deg") {
                "resolution_deg = 0.05".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    write(dir, "china-005.toml", &absolute(mission, &text))
}

fn absolute(mission: &Path, text: &str) -> String {
    let base = mission
        .parent()
        .map(|p| p.to_string_lossy().into_owned())
        .unwrap_or_default();
    text.replace("\"../", &format!("\"{base}/../"))
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| {
        eprintln!("e2e: {}: {e}", p.display());
        std::process::exit(1)
    })
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    if let Err(e) = std::fs::write(&p, text) {
        eprintln!("e2e: {}: {e}", p.display());
        std::process::exit(1);
    }
    p
}

/// Runs `wxplan args` in `root`, output discarded, reaped by `wait4` for
/// its own rusage.
fn run(root: &Path, args: &[String]) -> Result<Sample, String> {
    let t0 = std::time::Instant::now();
    let child = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(args)
        .current_dir(root)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: rusage is plain data the kernel fills; pid is our own child,
    // not yet reaped (std's Child is dropped without waiting).
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let got = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall_s = t0.elapsed().as_secs_f64();
    if got != pid {
        return Err(format!("wait4: {}", std::io::Error::last_os_error()));
    }
    let mut err = String::new();
    if let Some(mut e) = child.stderr {
        use std::io::Read as _;
        let _ = e.read_to_string(&mut err);
    }
    // A plan that proves there is no feasible path exits 2 with its
    // report: still a whole job. Anything else is a failure of the bench.
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    if !matches!(code, Some(0 | 2)) {
        return Err(format!("exit {code:?}: {}", err.trim()));
    }
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    Ok(Sample {
        wall_s,
        cpu_s: secs(usage.ru_utime) + secs(usage.ru_stime),
        // ru_maxrss is in KiB on Linux.
        rss_mib: usage.ru_maxrss as f64 / 1024.0,
    })
}

/// Median, min and max.
fn stat(xs: impl Iterator<Item = f64>) -> serde_json::Value {
    let mut v: Vec<f64> = xs.collect();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return serde_json::Value::Null;
    }
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    serde_json::json!({ "median": median, "min": v[0], "max": v[n - 1], "n": n })
}

fn cell(v: &serde_json::Value, prec: usize) -> String {
    let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    format!("{:.prec$} ({:.prec$}..{:.prec$})", f("median"), f("min"), f("max"))
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}
