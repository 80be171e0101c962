//! `sweep --shard K/N` and `sweep merge DIR...`: four slices joined give the
//! single run's CSV and figures byte for byte, and its summary; slices that
//! do not fit together are refused in one line.

mod cli;

use cli::{scratch, wxplan};

use std::path::Path;

const FILES: [&str; 5] = [
    "sweep.csv",
    "distance.svg",
    "flight_time.svg",
    "avg_speed.svg",
    "risk_degree.svg",
];

/// The sweep's arguments: 3 altitudes x 3 days = 9 plans, so 4 slices get
/// 3, 2, 2 and 2 of them.
fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "sweep",
        "missions/classroom.toml",
        "--altitudes",
        "3000,5000,4000",
        "--days",
        "2020-05-27..2020-05-29",
        "--algo",
        "ga",
        "--out",
        out,
    ];
    v.extend_from_slice(extra);
    v
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The summary lines (without the last one, which names the files).
fn summary(stdout: &str) -> Vec<&str> {
    stdout.lines().filter(|l| !l.starts_with("wrote ")).collect()
}

#[test]
fn four_shards_merged_equal_the_single_run_byte_for_byte() {
    let root = scratch("equal");
    let single = root.join("single");
    let (code, single_out, err) = wxplan(&sweep_args(&s(&single), &[]));
    assert_eq!(code, 0, "{err}");
    let mut shard_dirs = Vec::new();
    for k in 1..=4 {
        let dir = root.join(format!("shard{k}"));
        let spec = format!("{k}/4");
        let (code, out, err) = wxplan(&sweep_args(&s(&dir), &["--shard", &spec]));
        assert_eq!(code, 0, "shard {k}: {err}");
        assert!(out.contains(&format!("shard {k}/4: ")), "{out}");
        let rows = std::fs::read_to_string(dir.join("sweep.csv")).expect("shard csv");
        assert_eq!(
            rows.lines().count(),
            1 + if k == 1 { 3 } else { 2 },
            "shard {k}: {rows}"
        );
        shard_dirs.push(s(&dir));
    }
    // Given in another order than 1..4: the merge orders the rows itself.
    shard_dirs.reverse();
    let merged = root.join("merged");
    let mut args = vec!["sweep", "merge"];
    args.extend(shard_dirs.iter().map(String::as_str));
    let out_dir = s(&merged);
    args.extend(["--out", &out_dir]);
    let (code, merged_out, err) = wxplan(&args);
    assert_eq!(code, 0, "{err}");
    for f in FILES {
        let a = std::fs::read(single.join(f)).expect(f);
        let b = std::fs::read(merged.join(f)).expect(f);
        assert!(a == b, "{f} differs between the single run and the merged shards");
    }
    let csv = std::fs::read_to_string(merged.join("sweep.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 10, "{csv}");
    assert_eq!(summary(&single_out), summary(&merged_out));
    assert!(merged_out.contains("ga by altitude"), "{merged_out}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn slices_that_do_not_fit_together_are_refused() {
    let root = scratch("refuse");
    let dir = |n: &str| root.join(n);
    let run = |name: &str, spec: &str, extra: &[&str]| {
        let d = s(&dir(name));
        let mut a = sweep_args(&d, &["--shard", spec]);
        a.extend_from_slice(extra);
        let (code, _, err) = wxplan(&a);
        assert_eq!(code, 0, "{name}: {err}");
    };
    run("a1", "1/2", &[]);
    run("a2", "2/2", &[]);
    run("seed", "2/2", &["--seed", "9"]);
    run("of3", "2/3", &[]);
    let merge = |names: &[&str]| {
        let mut args = vec!["sweep".to_string(), "merge".to_string()];
        args.extend(names.iter().map(|n| s(&dir(n))));
        args.extend(["--out".to_string(), s(&dir("out"))]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        wxplan(&refs)
    };
    let cases: [(&[&str], &str); 5] = [
        (&["a1"], "shard 2 of 2 missing"),
        (&["a1", "a1"], "given twice"),
        (&["a1", "seed"], "seed 1 vs 9"),
        (&["a1", "of3"], "2 vs 3 shards"),
        (&["a1", "nowhere"], "cannot read the shard"),
    ];
    for (names, want) in cases {
        let (code, _, err) = merge(names);
        assert_ne!(code, 0, "{names:?}");
        assert!(err.contains(want), "{names:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{names:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (code, _, err) = merge(&["a2", "a1"]);
    assert_eq!(code, 0, "{err}");
    for (spec, want) in [("0/4", "K/N"), ("5/4", "K/N"), ("x", "K/N")] {
        let d = s(&dir("bad"));
        let (code, _, err) = wxplan(&sweep_args(&d, &["--shard", spec]));
        assert_ne!(code, 0);
        assert!(err.contains(want) && err.contains("--shard"), "{spec}: {err}");
    }
    let _ = std::fs::remove_dir_all(&root);
}
