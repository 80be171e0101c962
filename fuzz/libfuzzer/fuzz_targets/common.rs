//! Shared by every target: the allocator that refuses any single allocation
//! over 1 GiB (`fuzz/engine.rs`'s, as `tests/fuzz.rs` uses; refused, it
//! aborts, and libFuzzer saves the input as a crash), and the one-line error
//! check of `tests/fuzz.rs`.

#![allow(dead_code)]

#[path = "../../engine.rs"]
mod engine;

#[global_allocator]
static ALLOC: engine::Counting = engine::Counting;

/// Every error is one line naming the input.
pub fn check_error(e: &str, origin: &str) {
    assert!(!e.contains('\n'), "multi-line error: {e}");
    assert!(e.contains(origin), "error not naming the input: {e}");
}
