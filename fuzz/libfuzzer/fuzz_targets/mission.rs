//! Mission TOML: `Mission::parse` and what the commands derive from a
//! mission before any work starts (as `tests/fuzz.rs`'s `fuzz_mission_toml`).
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use wxplan::files::read::Kind;
use wxplan::mission::Mission;

fuzz_target!(|b: &[u8]| {
    if b.len() > Kind::Mission.max_bytes() as usize {
        return;
    }
    let Ok(t) = std::str::from_utf8(b) else { return };
    match Mission::parse(t, "fuzz.toml") {
        Ok(m) => {
            let _ = m.grid_bounds();
            let _ = m.planner_counts();
            let _ = m.origin();
        }
        Err(e) => common::check_error(&e.to_string(), "fuzz.toml"),
    }
});
