//! Key scripts: `Script::parse` (as `tests/fuzz.rs`'s `fuzz_key_scripts`).
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use wxplan::files::read::Kind;
use wxplan::tui::script::Script;

fuzz_target!(|b: &[u8]| {
    if b.len() > Kind::KeyScript.max_bytes() as usize {
        return;
    }
    let Ok(t) = std::str::from_utf8(b) else { return };
    if let Err(e) = Script::parse(t, "fuzz.keys") {
        common::check_error(&e.to_string(), "fuzz.keys");
    }
});
