//! The README's cluster recipe on a real Slurm (issue 26): a single-node
//! cluster started as root in a temporary folder (munged, slurmctld and
//! slurmd with `proctrack/linuxproc`, `task/none`, on ports of its own),
//! `contrib/slurm/sweep.sbatch` submitted as a 4-task array and
//! `contrib/slurm/merge.sbatch` after it (`afterok`), and the merged sweep
//! compared byte for byte with a single run's. `.ci/run` installs Slurm
//! (`slurm-wlm`, with munge) from the distribution's packages; where it is
//! not installed or we are not root the test says so and passes, except
//! under CI (`CI` set), where it fails.
#![cfg(unix)]

mod cli;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use cli::{scratch, wxplan};

const SWEEP: [&str; 6] = [
    "--altitudes",
    "3000,5000",
    "--days",
    "2020-05-26..2020-05-28",
    "--algo",
    "optimal",
];

fn have(cmd: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {cmd}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A port nobody listens on now.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// The cluster's daemons, stopped (by their pid files) when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        let d = dir.display();
        for sub in ["state", "spool", "munge"] {
            std::fs::create_dir_all(dir.join(sub)).expect("cluster folder");
        }
        let key: Vec<u8> = (0..1024u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
            .collect();
        let key_path = dir.join("munge/munge.key");
        std::fs::write(&key_path, key).expect("munge key");
        sh(&format!("chmod 700 {d}/munge && chmod 400 {d}/munge/munge.key"));
        sh(&format!(
            "munged --force --key-file={d}/munge/munge.key --socket={d}/munge/munge.socket \
             --pid-file={d}/munge/munged.pid --log-file={d}/munge/munged.log --seed-file={d}/munge/munged.seed"
        ));
        let host = String::from_utf8_lossy(&Command::new("hostname").arg("-s").output().expect("hostname").stdout)
            .trim()
            .to_string();
        let (ctld, slurmd) = (free_port(), free_port());
        let conf = dir.join("slurm.conf");
        std::fs::write(
            &conf,
            format!(
                "ClusterName=wxplan\nSlurmctldHost={host}(127.0.0.1)\nSlurmUser=root\nSlurmdUser=root\n\
                 AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={d}/munge/munge.socket\n\
                 StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
                 SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
                 SlurmctldPort={ctld}\nSlurmdPort={slurmd}\n\
                 ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
                 SchedulerType=sched/backfill\nSelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n\
                 ReturnToService=2\nMpiDefault=none\nJobAcctGatherType=jobacct_gather/none\n\
                 AccountingStorageType=accounting_storage/none\n\
                 SlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
                 NodeName={host} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n\
                 PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n"
            ),
        )
        .expect("slurm.conf");
        let c = Cluster {
            dir: dir.to_path_buf(),
            conf,
        };
        c.run("slurmctld", &[]);
        c.run("slurmd", &[]);
        // Wait for the node to be idle (a state, not a time; the bound is
        // for a cluster that never comes up).
        c.wait_for("the node to come up idle", || {
            c.out("sinfo", &["-h", "-o", "%T"]).lines().any(|l| l.trim() == "idle")
        });
        c
    }

    fn command(&self, prog: &str, args: &[&str]) -> Command {
        let mut c = Command::new(prog);
        c.args(args).env("SLURM_CONF", &self.conf);
        c
    }

    fn run(&self, prog: &str, args: &[&str]) {
        let out = self.command(prog, args).output().expect(prog);
        assert!(
            out.status.success(),
            "{prog} {args:?}: {}\n{}",
            String::from_utf8_lossy(&out.stderr),
            self.logs()
        );
    }

    fn out(&self, prog: &str, args: &[&str]) -> String {
        self.command(prog, args)
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
            .unwrap_or_default()
    }

    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log"]
            .iter()
            .map(|f| {
                let t = std::fs::read_to_string(self.dir.join(f)).unwrap_or_default();
                let tail: Vec<&str> = t.lines().rev().take(15).collect();
                format!("--- {f}:\n{}", tail.into_iter().rev().collect::<Vec<_>>().join("\n"))
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn wait_for(&self, what: &str, mut done: impl FnMut() -> bool) {
        let t0 = Instant::now();
        while !done() {
            assert!(
                t0.elapsed() < Duration::from_secs(900),
                "waited 900 s for {what}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }

    /// A job's state from `scontrol` (kept for MinJobAge after it ends).
    fn job_states(&self, job: &str) -> Vec<String> {
        self.out("scontrol", &["-o", "show", "job", job])
            .split_whitespace()
            .filter_map(|w| w.strip_prefix("JobState=").map(str::to_string))
            .collect()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for pid in ["slurmd.pid", "slurmctld.pid", "munge/munged.pid"] {
            if let Ok(p) = std::fs::read_to_string(self.dir.join(pid)) {
                let _ = Command::new("kill").arg(p.trim()).status();
            }
        }
    }
}

fn sh(script: &str) {
    let st = Command::new("sh").args(["-c", script]).status().expect("sh");
    assert!(st.success(), "{script}");
}

#[test]
fn the_readme_job_array_and_its_merge_give_the_single_runs_sweep() {
    let root = unsafe { libc::geteuid() } == 0;
    if !(root && ["slurmctld", "slurmd", "sbatch", "munged"].iter().all(|c| have(c))) {
        let why = "Slurm (slurm-wlm, munge) is not installed or this is not root; .ci/run installs it";
        assert!(std::env::var_os("CI").is_none(), "{why}");
        eprintln!("skipped: {why}");
        return;
    }
    let dir = scratch("cluster");
    let cluster = Cluster::start(&dir);
    let job = dir.join("job");
    std::fs::create_dir_all(&job).expect("job folder");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mission = repo.join("missions/classroom.toml");
    let (m, j) = (mission.to_string_lossy(), job.to_string_lossy());
    let sweep = repo.join("contrib/slurm/sweep.sbatch");
    let merge = repo.join("contrib/slurm/merge.sbatch");
    let chdir = format!("--chdir={j}");
    let mut array = vec![
        "--parsable",
        "--array=1-4",
        "--cpus-per-task=1",
        &chdir,
        "--output=slurm-%A_%a.out",
    ];
    let sweep_s = sweep.to_string_lossy();
    array.push(&sweep_s);
    array.push(&m);
    array.extend(SWEEP);
    let submit = |args: &[&str]| -> String {
        let out = cluster
            .command("sbatch", args)
            .env("WXPLAN", env!("CARGO_BIN_EXE_wxplan"))
            .output()
            .expect("sbatch");
        assert!(out.status.success(), "sbatch: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    };
    let array_id = submit(&array);
    let after = format!("--dependency=afterok:{array_id}");
    let merge_s = merge.to_string_lossy();
    let merge_id = submit(&["--parsable", &after, &chdir, "--output=merge.out", &merge_s]);
    cluster.wait_for("the merge job to end", || {
        let s = cluster.job_states(&merge_id);
        !s.is_empty()
            && s.iter()
                .all(|s| !matches!(s.as_str(), "PENDING" | "RUNNING" | "CONFIGURING"))
    });
    let log = |f: &str| std::fs::read_to_string(job.join(f)).unwrap_or_default();
    assert_eq!(
        cluster.job_states(&merge_id),
        ["COMPLETED"],
        "merge: {}\n{}",
        log("merge.out"),
        cluster.logs()
    );
    let tasks = cluster.job_states(&array_id);
    assert_eq!(tasks.len(), 4, "{tasks:?}");
    assert!(tasks.iter().all(|s| s == "COMPLETED"), "{tasks:?}");
    // The single run, byte for byte.
    let single = dir.join("single");
    let mut args = vec!["sweep", &*m];
    args.extend(SWEEP);
    let s = single.to_string_lossy();
    args.extend(["--out", &s]);
    let (code, _, err) = wxplan(&args);
    assert_eq!(code, 0, "{err}");
    let merged = job.join("sweep");
    let mut names: Vec<String> = std::fs::read_dir(&merged)
        .expect("the merged sweep")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    assert!(names.contains(&"sweep.csv".to_string()), "{names:?}");
    for n in &names {
        let a = std::fs::read(merged.join(n)).expect("merged file");
        let b = std::fs::read(single.join(n)).unwrap_or_else(|e| panic!("{n} in the single run: {e}"));
        assert!(a == b, "{n} differs between the merge and the single run");
    }
    drop(cluster);
    let _ = std::fs::remove_dir_all(&dir);
}
