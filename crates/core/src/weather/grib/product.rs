//! The completeness of one valid time's fields for planning: which
//! pressure levels hold all five quantities, and what is missing where
//! (the source assembles products from it; `inspect` prints it).

use std::collections::BTreeSet;

use chrono::{DateTime, Utc};

use super::{Need, Var, fmt_hpa};

/// The completeness of one valid time's fields for planning.
#[derive(Debug, Clone, PartialEq)]
pub struct ProductCheck {
    pub valid_time: DateTime<Utc>,
    /// Levels where gh, t, r (or q), u and v are all present (hPa, bottom up).
    pub usable_hpa: Vec<f64>,
    /// Quantities absent at some level where others are present:
    /// (short name, levels in hPa).
    pub missing: Vec<(String, Vec<f64>)>,
    pub surface_pressure: bool,
    pub surface_height: bool,
}

impl ProductCheck {
    pub fn plannable(&self) -> bool {
        self.usable_hpa.len() >= 2
    }

    /// One-line summary of what is missing.
    pub fn missing_text(&self) -> String {
        let all: BTreeSet<i64> = self
            .usable_hpa
            .iter()
            .chain(self.missing.iter().flat_map(|(_, l)| l.iter()))
            .map(|h| (h * 100.0).round() as i64)
            .collect();
        self.missing
            .iter()
            .map(|(name, levels)| {
                let lv = levels
                    .iter()
                    .map(|h| fmt_hpa((h * 100.0).round() as i64))
                    .collect::<Vec<_>>()
                    .join(", ");
                let long = long_name(name);
                if levels.len() == all.len() {
                    format!("{name} ({long}) at every level ({lv} hPa)")
                } else {
                    format!("{name} ({long}) at {lv} hPa")
                }
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}
/// Which levels of a valid time hold all five quantities, and what is
/// missing where.
pub(super) fn completeness(valid_time: DateTime<Utc>, needs: &BTreeSet<Need>) -> ProductCheck {
    let levels: BTreeSet<i64> = needs
        .iter()
        .filter_map(|n| match n {
            Need::Level(_, pa) => Some(*pa),
            _ => None,
        })
        .collect();
    let has = |v: Var, pa: i64| needs.contains(&Need::Level(v, pa));
    let hum = |pa: i64| has(Var::Rh, pa) || has(Var::Q, pa);
    let to_hpa = |pa: &i64| *pa as f64 / 100.0;
    // Bottom up: highest pressure first.
    let usable_hpa = levels
        .iter()
        .rev()
        .filter(|&&pa| has(Var::Gh, pa) && has(Var::T, pa) && hum(pa) && has(Var::U, pa) && has(Var::V, pa))
        .map(to_hpa)
        .collect();
    let mut missing = Vec::new();
    for (name, present) in [
        ("gh", &(|pa| has(Var::Gh, pa)) as &dyn Fn(i64) -> bool),
        ("t", &|pa| has(Var::T, pa)),
        (
            if levels.iter().any(|&pa| has(Var::Q, pa)) {
                "r or q"
            } else {
                "r"
            },
            &hum,
        ),
        ("u", &|pa| has(Var::U, pa)),
        ("v", &|pa| has(Var::V, pa)),
    ] {
        let absent: Vec<f64> = levels.iter().rev().filter(|&&pa| !present(pa)).map(to_hpa).collect();
        if !absent.is_empty() {
            missing.push((name.to_string(), absent));
        }
    }
    ProductCheck {
        valid_time,
        usable_hpa,
        missing,
        surface_pressure: needs.contains(&Need::SurfacePressure),
        surface_height: needs.contains(&Need::SurfaceHeight),
    }
}

/// The long name of a quantity's short name, as in `missing` lists.
fn long_name(short: &str) -> &'static str {
    match short {
        "gh" => "geopotential height",
        "t" => "temperature",
        "r" => "relative humidity",
        "r or q" => "relative or specific humidity",
        "u" => "u wind",
        "v" => "v wind",
        _ => "",
    }
}
