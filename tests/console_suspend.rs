//! Suspend and resume in a real pty (tmux): `ctrl+z` during a run gives the
//! shell its terminal back (main screen, cursor shown, the modes `stty -a`
//! showed before), `fg` takes it again and the run goes on to done, and
//! after `q` the terminal is as it was; the same with an external
//! `kill -TSTP` and `kill -CONT`.
//!
//! Every wait polls the pane (`capture-pane`, `display`) for a state with a
//! generous overall deadline; nothing sleeps a fixed time and then asserts.
//! Without tmux the tests say so and pass, except under CI (`CI` set),
//! where `.ci/run` installs it and its absence fails them.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Only a failure waits this long (a loaded 2-core machine).
const PATIENCE: Duration = Duration::from_secs(120);

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Whether tmux runs here; `false` (with a note) when it may be skipped.
fn have_tmux(test: &str) -> bool {
    let ok = Command::new("tmux")
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "{test}: tmux is not installed (.ci/run installs it)"
        );
        eprintln!("{test}: skipped: tmux is not installed");
    }
    ok
}

/// A tmux server of its own (its own socket), killed when dropped.
struct Tmux {
    socket: String,
}

impl Tmux {
    /// A detached 100x30 session running `cmd`.
    fn start(name: &str, cmd: &str) -> Tmux {
        let t = Tmux {
            socket: format!("wxplan-{name}-{}", std::process::id()),
        };
        t.run(&["-f", "/dev/null", "new-session", "-d", "-x", "100", "-y", "30", cmd]);
        t
    }

    fn run(&self, args: &[&str]) -> String {
        let out = Command::new("tmux")
            .args(["-L", &self.socket])
            .args(args)
            .output()
            .expect("run tmux");
        assert!(
            out.status.success(),
            "tmux {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    fn screen(&self) -> String {
        self.run(&["capture-pane", "-p"])
    }

    fn display(&self, format: &str) -> String {
        self.run(&["display-message", "-p", format]).trim().to_string()
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys"];
        args.extend_from_slice(keys);
        self.run(&args);
    }

    /// Polls until `done` holds of the screen; the screen then.
    fn wait(&self, what: &str, done: impl Fn(&Tmux, &str) -> bool) -> String {
        let end = Instant::now() + PATIENCE;
        loop {
            let s = self.screen();
            if done(self, &s) {
                return s;
            }
            assert!(Instant::now() < end, "never: {what}; the screen:\n{s}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// The terminal as the console leaves it to the shell: main screen, cursor shown.
    fn is_shells(&self) -> bool {
        self.display("#{alternate_on}") == "0" && self.display("#{cursor_flag}") == "1"
    }

    /// The console's: alternate screen, cursor hidden.
    fn is_consoles(&self) -> bool {
        self.display("#{alternate_on}") == "1" && self.display("#{cursor_flag}") == "0"
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux").args(["-L", &self.socket, "kill-server"]).output();
    }
}

/// The run's iteration on the console's screen (`iteration   12/60`).
fn iteration(screen: &str) -> Option<usize> {
    let line = screen.lines().find(|l| l.contains("iteration "))?;
    let at = line.find("iteration ")? + "iteration ".len();
    line[at..].trim_start().split('/').next()?.trim().parse().ok()
}

/// A scratch folder with a short KMG-DLC (60 iterations) and a config that
/// starts it paused and caps it at 5 iterations a second, so that a
/// suspend comes in the middle of the run.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wxplan-suspend-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let mission = std::fs::read_to_string(repo("missions/kmg-dlc.toml")).expect("the mission");
    assert!(mission.contains("i_max = 500"));
    std::fs::write(dir.join("m.toml"), mission.replace("i_max = 500", "i_max = 60")).expect("mission");
    std::fs::write(dir.join("c.toml"), "start_rate = 5\n").expect("config");
    dir
}

fn console_cmd(dir: &Path) -> String {
    format!(
        "{} tui {} --config {}",
        env!("CARGO_BIN_EXE_wxplan"),
        dir.join("m.toml").display(),
        dir.join("c.toml").display()
    )
}

/// Starts the paused run and waits until it is a few iterations in; the
/// iteration then.
fn run_a_little(t: &Tmux) -> usize {
    t.wait("the console paused at iteration 0", |t, s| {
        t.is_consoles() && s.contains("paused at iteration 0")
    });
    t.keys(&["Space"]);
    let s = t.wait("a few iterations", |_, s| iteration(s).is_some_and(|i| i >= 3));
    iteration(&s).unwrap_or(0)
}

/// After a resume: the console's screen again, the run on past `before`
/// and then to done.
fn runs_on_to_done(t: &Tmux, before: usize) {
    t.wait("the console back", |t, s| t.is_consoles() && iteration(s).is_some());
    t.wait("the run going on", |_, s| iteration(s).is_some_and(|i| i > before));
    // The status line's run state (`| done`, `│ done (cap 5/s)`).
    let s = t.wait("the run done", |_, s| s.contains("| done") || s.contains("│ done"));
    assert_eq!(iteration(&s), Some(60), "{s}");
}

#[test]
fn ctrl_z_and_fg_suspend_and_resume_the_console_and_the_run_goes_on() {
    if !have_tmux("ctrl_z_and_fg") {
        return;
    }
    let dir = scratch("ctrlz");
    let t = Tmux::start(
        "ctrlz",
        "env -i PATH=/usr/bin:/bin TERM=xterm-256color PS1='$ ' bash --norc --noprofile -i",
    );
    t.wait("the shell", |t, s| t.is_shells() && s.contains('$'));
    let before = dir.join("before.txt");
    let during = dir.join("during.txt");
    let after = dir.join("after.txt");
    // Each marker is quoted on the command line, so only its output matches.
    t.keys(&[&format!("stty -a > {}; echo SAVED-\"OK\"", before.display()), "Enter"]);
    t.wait("stty saved", |_, s| s.contains("SAVED-OK"));
    t.keys(&[&console_cmd(&dir), "Enter"]);
    let at = run_a_little(&t);

    t.keys(&["C-z"]);
    t.wait("the shell's terminal while suspended", |t, s| {
        t.is_shells() && s.contains("Stopped")
    });
    t.keys(&[&format!("stty -a > {}; echo DURING-\"OK\"", during.display()), "Enter"]);
    t.wait("stty while suspended", |_, s| s.contains("DURING-OK"));
    let read = |p: &Path| std::fs::read_to_string(p).expect("stty's output");
    assert_eq!(read(&during), read(&before), "the terminal while suspended");

    t.keys(&["fg", "Enter"]);
    runs_on_to_done(&t, at);

    t.keys(&["q"]);
    t.wait("the shell after quitting", |t, _| t.is_shells());
    t.keys(&[
        &format!("echo EXIT-\"$?\"; stty -a > {}; echo AFTER-\"OK\"", after.display()),
        "Enter",
    ]);
    let s = t.wait("stty after quitting", |_, s| s.contains("AFTER-OK"));
    assert!(s.contains("EXIT-0"), "{s}");
    assert_eq!(read(&after), read(&before), "the terminal after quitting");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn kill_tstp_and_kill_cont_suspend_and_resume_the_console_and_the_run_goes_on() {
    if !have_tmux("kill_tstp_and_kill_cont") {
        return;
    }
    let dir = scratch("tstp");
    let before = dir.join("before.txt");
    let after = dir.join("after.txt");
    // No interactive shell: the console stays in the terminal's foreground
    // while stopped, so SIGCONT alone resumes it.
    let script = format!(
        "stty -a > {}; {}; echo EXIT-\"$?\"; stty -a > {}; echo AFTER-\"OK\"; exec sleep 600",
        before.display(),
        console_cmd(&dir),
        after.display()
    );
    let t = Tmux::start("tstp", &format!("bash --norc --noprofile -c '{script}'"));
    let at = run_a_little(&t);
    let shell = t.display("#{pane_pid}");
    let ps = Command::new("ps")
        .args(["-o", "pid=", "--ppid", &shell])
        .output()
        .expect("ps");
    let pid = String::from_utf8_lossy(&ps.stdout).trim().to_string();
    assert!(pid.parse::<u32>().is_ok(), "the console's pid under {shell}: {pid:?}");
    let stat = |pid: &str| {
        let o = Command::new("ps")
            .args(["-o", "stat=", "-p", pid])
            .output()
            .expect("ps");
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    let tty = t.display("#{pane_tty}");
    let stty = || {
        let o = Command::new("stty").args(["-a", "-F", &tty]).output().expect("stty");
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let read = |p: &Path| std::fs::read_to_string(p).expect("stty's output");

    let kill = |sig: &str| {
        let ok = Command::new("kill").args([sig, &pid]).status().expect("kill");
        assert!(ok.success(), "kill {sig} {pid}");
    };
    kill("-TSTP");
    t.wait("stopped, the terminal given back", |t, _| {
        stat(&pid).starts_with('T') && t.is_shells()
    });
    assert_eq!(stty(), read(&before), "the terminal while stopped");

    kill("-CONT");
    runs_on_to_done(&t, at);

    t.keys(&["q"]);
    let s = t.wait("the console quit", |_, s| s.contains("AFTER-OK"));
    assert!(s.contains("EXIT-0"), "{s}");
    assert_eq!(read(&after), read(&before), "the terminal after quitting");
    let _ = std::fs::remove_dir_all(&dir);
}
