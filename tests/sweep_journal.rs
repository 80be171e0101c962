//! Sweeps that keep their work: a sweep killed with SIGKILL after some plans
//! is continued by `--resume` into the single run's output, byte for byte; a
//! full disk (a file-size limit) leaves the whole set of outputs or none, and
//! the error names the file the user asked for; an `--out` that is a
//! symbolic link is refused.
#![cfg(unix)]

mod cli;

use cli::{run, scratch, wxplan, wxplan_cmd};

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Stdio;

const FILES: [&str; 5] = [
    "sweep.csv",
    "distance.svg",
    "flight_time.svg",
    "avg_speed.svg",
    "risk_degree.svg",
];

/// 4 altitudes x 6 days = 24 plans, one at a time (so the kill lands
/// between plans, whatever the machine's speed: the test waits for the
/// journal, not for a time).
fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "sweep",
        "missions/classroom.toml",
        "--altitudes",
        "3000,5000,4000,6000",
        "--days",
        "2020-05-26..2020-05-31",
        "--algo",
        "ga",
        "--threads",
        "1",
        "--out",
        out,
    ];
    v.extend_from_slice(extra);
    v
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn journal_lines(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("sweep.journal"))
        .map(|t| t.matches('\n').count())
        .unwrap_or(0)
}

fn assert_same_outputs(a: &Path, b: &Path) {
    for f in FILES {
        let x = std::fs::read(a.join(f)).unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display()));
        let y = std::fs::read(b.join(f)).unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display()));
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
}

fn one_line(err: &str) {
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_sweep_killed_after_some_plans_resumes_into_the_single_runs_output() {
    let root = scratch("kill");
    let single = root.join("single");
    let (code, single_out, err) = wxplan(&sweep_args(&s(&single), &[]));
    assert_eq!(code, 0, "{err}");
    // The finished journal: head, 24 plans, the outputs written.
    assert_eq!(journal_lines(&single), 26);

    let killed = root.join("killed");
    let mut child = wxplan_cmd(&sweep_args(&s(&killed), &[]))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    // The head and 5 plans on disk, then SIGKILL.
    while journal_lines(&killed) < 6 {
        if let Some(st) = child.try_wait().expect("wait") {
            panic!("the sweep ended ({st}) before it journaled 5 plans");
        }
        std::thread::yield_now();
    }
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    let kept = journal_lines(&killed) - 1;
    eprintln!("killed after {kept} of 24 plans");
    assert!(kept < 24, "the sweep finished ({kept} plans) before the kill");
    for f in FILES {
        assert!(!killed.join(f).exists(), "{f} written before the sweep ended");
    }
    // A kill in the middle of a line leaves it cut short: dropped on resume.
    let mut j = std::fs::OpenOptions::new()
        .append(true)
        .open(killed.join("sweep.journal"))
        .expect("journal");
    j.write_all(b"{\"index\":23,\"altitude_m\":\"60").expect("torn line");
    drop(j);

    // Without --resume: refused, saying how to continue.
    let (code, _, err) = wxplan(&sweep_args(&s(&killed), &[]));
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("sweep.journal") && err.contains("--resume"), "{err}");
    // Another sweep's journal: refused, naming what differs.
    let (code, _, err) = wxplan(&sweep_args(&s(&killed), &["--resume", "--seed", "7"]));
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("seed 1 vs 7"), "{err}");

    let (code, out, err) = wxplan(&sweep_args(&s(&killed), &["--resume"]));
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(&format!("resuming: {kept} of 24 plans already done")),
        "{err}"
    );
    assert_same_outputs(&single, &killed);
    let lines = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.starts_with("wrote "))
            .map(String::from)
            .collect()
    };
    assert_eq!(lines(&single_out), lines(&out));
    // Every plan once, then the last line.
    assert_eq!(journal_lines(&killed), 26);
    let text = std::fs::read_to_string(killed.join("sweep.journal")).expect("journal");
    assert!(text.lines().last().is_some_and(|l| l.contains("\"wrote\"")), "{text}");
    // A resume of a finished sweep plans nothing and writes the same files.
    let (code, _, err) = wxplan(&sweep_args(&s(&killed), &["--resume"]));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("24 of 24 plans already done, outputs written"), "{err}");
    assert_same_outputs(&single, &killed);
    let _ = std::fs::remove_dir_all(&root);
}

/// Runs `args` with a file-size limit of `bytes` (SIGXFSZ ignored, so a
/// write past it fails with EFBIG as on a full disk instead of killing the
/// process).
fn run_with_fsize(args: &[&str], bytes: u64) -> (i32, String, String) {
    use std::os::unix::process::CommandExt;
    let mut c = wxplan_cmd(args);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        c.pre_exec(move || {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: bytes as libc::rlim_t,
                rlim_max: bytes as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    run(c)
}

#[test]
fn a_full_disk_leaves_the_whole_set_or_none_and_names_the_file() {
    let root = scratch("full");
    let single = root.join("single");
    let short = |out: &str, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = sweep_args(out, extra).iter().map(|a| a.to_string()).collect();
        // 2 x 2 = 4 plans: a small journal and CSV, figures many times larger.
        v[3] = "3000,5000".into();
        v[5] = "2020-05-27..2020-05-28".into();
        v
    };
    let call = |v: Vec<String>| {
        let a: Vec<&str> = v.iter().map(String::as_str).collect();
        wxplan(&a)
    };
    let (code, _, err) = call(short(&s(&single), &[]));
    assert_eq!(code, 0, "{err}");
    let size = |p: PathBuf| {
        std::fs::metadata(&p)
            .map(|m| m.len())
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let small = size(single.join("sweep.csv")).max(size(single.join("sweep.journal")));
    let figure = FILES[1..].iter().map(|f| size(single.join(f))).min().expect("figures");
    // The limit lets the journal and the CSV through and stops every figure.
    let limit = small + 64;
    assert!(figure > limit, "figures of {figure} bytes, limit {limit}");

    let full = root.join("full");
    let v = short(&s(&full), &[]);
    let a: Vec<&str> = v.iter().map(String::as_str).collect();
    let (code, _, err) = run_with_fsize(&a, limit);
    assert_ne!(code, 0, "written under a {limit}-byte limit");
    one_line(&err);
    let named = full.join("distance.svg");
    assert!(err.contains(&format!("{}: cannot write", named.display())), "{err}");
    assert!(
        !err.contains(".tmp") && !err.contains(".wxplan"),
        "names a temporary: {err}"
    );
    // None of the set, and nothing hidden left behind: only the journal.
    let left: Vec<String> = std::fs::read_dir(&full)
        .expect("out")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, vec!["sweep.journal".to_string()], "{left:?}");
    // Room again: the resume writes the whole set, the single run's bytes.
    let (code, _, err) = call(short(&s(&full), &["--resume"]));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("4 of 4 plans already done"), "{err}");
    assert_same_outputs(&single, &full);

    // Over an earlier set with --force: the old set stays whole.
    let before: Vec<Vec<u8>> = FILES.iter().map(|f| std::fs::read(full.join(f)).expect(f)).collect();
    let v = short(&s(&full), &["--force", "--seed", "2"]);
    let a: Vec<&str> = v.iter().map(String::as_str).collect();
    let (code, _, err) = run_with_fsize(&a, limit);
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("distance.svg: cannot write"), "{err}");
    let after: Vec<Vec<u8>> = FILES.iter().map(|f| std::fs::read(full.join(f)).expect(f)).collect();
    assert!(before == after, "the earlier set was changed");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_out_folder_that_is_a_link_is_refused() {
    let root = scratch("link");
    let target = root.join("target");
    std::fs::create_dir_all(&target).expect("target");
    let link = root.join("link");
    std::os::unix::fs::symlink(&target, &link).expect("symlink");
    let (code, _, err) = wxplan(&sweep_args(&s(&link), &[]));
    assert_ne!(code, 0);
    one_line(&err);
    assert!(
        err.contains(&format!("{}: is a symbolic link", link.display())),
        "{err}"
    );
    let (code, _, err) = wxplan(&sweep_args(&s(&link), &["--shard", "1/2"]));
    assert_ne!(code, 0);
    assert!(err.contains("is a symbolic link"), "{err}");
    let (code, _, err) = wxplan(&["sweep", "merge", &s(&root), "--out", &s(&link)]);
    assert_ne!(code, 0);
    assert!(err.contains("is a symbolic link"), "{err}");
    assert_eq!(
        std::fs::read_dir(&target).expect("target").count(),
        0,
        "wrote through the link"
    );
    let _ = std::fs::remove_dir_all(&root);
}
