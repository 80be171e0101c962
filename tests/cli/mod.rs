//! The binary as a user runs it, for the tests that drive the command line
//! (`mod cli;`): run from the checkout's root, where `missions/` is, with
//! its exit code and its output as text; and a scratch folder of the
//! test's own.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// `wxplan ARGS` from the checkout's root, not yet run.
pub fn wxplan_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wxplan"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs `c` to its end: exit code (-1 when a signal ended it), standard
/// output, standard error.
pub fn run(mut c: Command) -> (i32, String, String) {
    let out = c.output().expect("run wxplan");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `wxplan ARGS` run to its end.
pub fn wxplan(args: &[&str]) -> (i32, String, String) {
    run(wxplan_cmd(args))
}

/// An empty folder of this test binary's own under the temporary folder
/// (`wxplan-BINARY-NAME-PID`), emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "wxplan-{}-{name}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}
