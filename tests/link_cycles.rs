//! A link started and stopped again and again (the console restarts none,
//! but `cargo bench --bench link` starts one per run, hundreds in a row)
//! leaves no thread and no socket behind: stopping a link joins its thread
//! and closes its socket. Its own test binary, so that the counts of
//! threads and open files are this test's alone.

mod link_support;

use link_support::*;

fn count(dir: &str) -> usize {
    std::fs::read_dir(dir).map(|d| d.count()).unwrap_or(0)
}

#[test]
fn starting_and_stopping_a_link_leaves_no_thread_or_socket_behind() {
    if !std::path::Path::new("/proc/self/task").is_dir() {
        eprintln!("skipped: no /proc (threads and files cannot be counted here)");
        return;
    }
    // One cycle first, so that whatever is made once per process (the
    // runtime's globals) is counted before.
    let cycle = || {
        let mut v = FakeVehicle::new(1);
        let config = v.link_config();
        let link = connect(&mut v, config);
        assert!(link.state().connected());
        link.shutdown();
    };
    cycle();
    let (threads, files) = (count("/proc/self/task"), count("/proc/self/fd"));
    for _ in 0..40 {
        cycle();
    }
    let (threads_after, files_after) = (count("/proc/self/task"), count("/proc/self/fd"));
    assert_eq!(
        threads_after, threads,
        "threads: {threads} before 40 links, {threads_after} after"
    );
    assert_eq!(
        files_after, files,
        "open files: {files} before 40 links, {files_after} after"
    );
}
