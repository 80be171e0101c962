//! GRIB2 (and GRIB1, which is refused): the source, the inventory and the
//! point values of the bytes, and two columns of an accepted source (as
//! `tests/fuzz.rs`'s `run_grib`). Decode errors are one line and leak no
//! crate enum names.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use wxplan::weather::WeatherSource;
use wxplan::weather::grib::{self, GribSource};

fuzz_target!(|b: &[u8]| {
    let a = GribSource::from_bytes("fuzz.grib2", b).map(|s| {
        let _ = s.column(0, 30.0, 110.0);
        let _ = s.column(0, -89.0, 179.9);
    });
    let i = grib::inventory_bytes("fuzz.grib2", b);
    let p = grib::point_values_bytes("fuzz.grib2", b, 30.0, 110.0);
    if let Ok(inv) = &i {
        for f in &inv.fields {
            if let Some(Err(e)) = &f.decoded {
                assert!(!e.contains('\n'), "multi-line decode error: {e}");
                assert!(
                    !e.contains("UnclassifiedError") && !e.contains("LengthMismatch"),
                    "the crate's enum leaks: {e}"
                );
            }
        }
    }
    for e in [a.err(), i.err(), p.err()].into_iter().flatten() {
        common::check_error(&e.to_string(), "fuzz.grib2");
    }
});
