//! Events TOML (hazards, forecasts): `Events::parse` within the bounds of
//! the shipped KMG-DLC mission (as `tests/fuzz.rs`'s `fuzz_events_toml`).
#![no_main]

mod common;

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use wxplan::files::read::Kind;
use wxplan::flight::events::Events;
use wxplan::mission::Mission;

fn mission() -> &'static Mission {
    static M: OnceLock<Mission> = OnceLock::new();
    M.get_or_init(|| {
        Mission::parse(include_str!("../../../missions/kmg-dlc.toml"), "kmg-dlc.toml")
            .unwrap_or_else(|e| panic!("the shipped mission: {e}"))
    })
}

fuzz_target!(|b: &[u8]| {
    if b.len() > Kind::Events.max_bytes() as usize {
        return;
    }
    let Ok(t) = std::str::from_utf8(b) else { return };
    match Events::parse(t, "fuzz-events.toml", mission().grid_bounds()) {
        Ok(ev) => {
            let _ = format!("{ev:?}").len();
        }
        Err(e) => common::check_error(&e.to_string(), "fuzz-events.toml"),
    }
});
