//! Console config TOML: `Config::parse` (as `tests/fuzz.rs`'s
//! `fuzz_console_config`).
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use wxplan::app::config::Config;
use wxplan::files::read::Kind;

fuzz_target!(|b: &[u8]| {
    if b.len() > Kind::ConsoleConfig.max_bytes() as usize {
        return;
    }
    let Ok(t) = std::str::from_utf8(b) else { return };
    if let Err(e) = Config::parse(t, "fuzz-console.toml") {
        common::check_error(&e.to_string(), "fuzz-console.toml");
    }
});
