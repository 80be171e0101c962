//! The mission keys of 4D planning: `[planning] weather`, `[route]
//! levels_m` and `max_level_changes`, `[uav] climb_rate_ms`, and their
//! validation (called from the mission's own).

use chrono::{DateTime, Utc};
use serde::{Deserialize, Serialize};

use super::Mission;

/// The most level changes a mission may allow (the exact search keeps one
/// state per change count).
pub const MAX_LEVEL_CHANGES: usize = 32;

/// How the planners see the weather.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeatherMode {
    /// The product in force at take-off, held for the whole flight (the
    /// paper's static planning; default).
    #[default]
    Frozen,
    /// Every product from the one in force at take-off to the last, the wind
    /// interpolated in time between them.
    Evolving,
}

/// The `[planning]` section.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanningParams {
    /// `frozen` (default) or `evolving`.
    pub weather: WeatherMode,
}

/// Checks the 4D keys; the error is (field, what was expected).
pub fn validate(m: &Mission) -> Result<(), (String, String)> {
    let bad = |f: &str, msg: String| Err((f.to_string(), msg));
    let climb = m.uav.climb_rate_ms;
    if !(climb.is_finite() && climb > 0.0) {
        return bad(
            "uav.climb_rate_ms",
            format!("expected a positive climb rate in m/s, got {climb}"),
        );
    }
    if m.route.max_level_changes > MAX_LEVEL_CHANGES {
        return bad(
            "route.max_level_changes",
            format!(
                "expected at most {MAX_LEVEL_CHANGES}, got {}",
                m.route.max_level_changes
            ),
        );
    }
    let Some(levels) = &m.route.levels_m else {
        return Ok(());
    };
    let list = || {
        let v: Vec<String> = levels.iter().map(|l| l.to_string()).collect();
        format!("[{}]", v.join(", "))
    };
    if levels.is_empty() {
        return bad(
            "route.levels_m",
            "expected at least one flight level (m), got an empty list; leave the key out for level flight at route.altitude_m".into(),
        );
    }
    if let Some(l) = levels.iter().find(|l| !(l.is_finite() && (0.0..=20000.0).contains(*l))) {
        return bad("route.levels_m", format!("expected altitudes in 0..20000 m, got {l}"));
    }
    if levels
        .windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return bad(
            "route.levels_m",
            format!("expected levels in increasing order, each once, got {}", list()),
        );
    }
    if !levels.contains(&m.route.altitude_m) {
        return bad(
            "route.altitude_m",
            format!(
                "expected one of route.levels_m {} (the flight starts at route.altitude_m), got {}",
                list(),
                m.route.altitude_m
            ),
        );
    }
    Ok(())
}

/// Whether a mission plans on the time-dependent graph: evolving weather,
/// or a choice of flight levels.
pub fn active(m: &Mission) -> bool {
    m.planning.weather == WeatherMode::Evolving || m.route.levels_m.is_some()
}

/// The mission's levels (its altitude alone for level flight) and the index
/// of the start level.
pub fn levels(m: &Mission) -> (Vec<f64>, usize) {
    match &m.route.levels_m {
        Some(l) if !l.is_empty() => {
            let start = l.iter().position(|&x| x == m.route.altitude_m).unwrap_or(0);
            (l.clone(), start)
        }
        _ => (vec![m.route.altitude_m], 0),
    }
}

/// Hours from `a` to `b`.
pub fn hours(a: DateTime<Utc>, b: DateTime<Utc>) -> f64 {
    (b - a).num_milliseconds() as f64 / 3.6e6
}

/// How many products a run of `m` may fly through, for the memory
/// estimates: [`products`]' count on evolving weather or flight levels, else
/// (or where they cannot be listed, which the planner itself reports) 1.
pub fn product_count(m: &Mission, valid_times: &[DateTime<Utc>]) -> usize {
    if active(m) {
        products(m, valid_times).map_or(1, |p| p.len())
    } else {
        1
    }
}

/// Why a mission's products cannot be listed; each names the mission file
/// and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProductsError {
    #[error(
        "{origin}: route.takeoff: evolving weather needs a product valid at or before take-off ({takeoff}), the first is valid {first}"
    )]
    NoneBeforeTakeoff {
        origin: String,
        takeoff: String,
        first: String,
    },
    #[error(
        "{origin}: planning.weather: evolving needs at least two products; the weather has one valid time ({valid})"
    )]
    OneProduct { origin: String, valid: String },
    #[error(
        "{origin}: planning.weather: evolving needs at least two products from the one in force at take-off; the last product ({last}) is valid before take-off ({takeoff})"
    )]
    LastBeforeTakeoff {
        origin: String,
        last: String,
        takeoff: String,
    },
}

/// The products a mission plans on, as (source index, hours after
/// take-off): frozen, the one in force at take-off; evolving, every one from
/// it to the last.
pub fn products(m: &Mission, valid_times: &[DateTime<Utc>]) -> Result<Vec<(usize, f64)>, ProductsError> {
    let takeoff = m.route.takeoff;
    let origin = m.origin();
    let first = || valid_times.first().map(|t| t.to_rfc3339()).unwrap_or_default();
    let Some(k0) = valid_times.iter().rposition(|t| *t <= takeoff) else {
        return match m.planning.weather {
            WeatherMode::Frozen => Ok(vec![(
                0,
                valid_times.first().map_or(0.0, |&t| hours(takeoff, t).min(0.0)),
            )]),
            WeatherMode::Evolving => Err(ProductsError::NoneBeforeTakeoff {
                origin,
                takeoff: takeoff.to_rfc3339(),
                first: first(),
            }),
        };
    };
    match m.planning.weather {
        WeatherMode::Frozen => Ok(vec![(k0, hours(takeoff, valid_times[k0]))]),
        WeatherMode::Evolving => {
            if valid_times.len() < 2 {
                return Err(ProductsError::OneProduct { origin, valid: first() });
            }
            if k0 + 1 >= valid_times.len() {
                return Err(ProductsError::LastBeforeTakeoff {
                    origin,
                    last: valid_times[k0].to_rfc3339(),
                    takeoff: takeoff.to_rfc3339(),
                });
            }
            Ok((k0..valid_times.len())
                .map(|k| (k, hours(takeoff, valid_times[k])))
                .collect())
        }
    }
}
