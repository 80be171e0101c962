//! Events files: sudden hazards the forecast did not contain.
//!
//! ```toml
//! [[hazard]]
//! lat = 30.5          # centre when it appears, degrees north
//! lon = 110.0         # degrees east
//! radius_km = 150     # influence radius r: repulsion acts inside it
//! core_km = 60        # the UAV must never enter the core
//! appears_h = 4.0     # hours after take-off
//! lasts_h = 6.0       # optional: gone after this long
//! drift_kmh = [20, 5] # optional: the centre moves east, north at this velocity
//! ```

use std::path::Path;

use serde::Deserialize;

use crate::geo::Bounds;
use crate::geo::plane::{self, Vec2};

/// One sudden hazard.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hazard {
    /// Name shown in reports; default "hazard N".
    #[serde(default)]
    pub name: String,
    pub lat: f64,
    pub lon: f64,
    pub radius_km: f64,
    pub core_km: f64,
    #[serde(default)]
    pub appears_h: f64,
    #[serde(default)]
    pub lasts_h: Option<f64>,
    /// Velocity of the centre, [east, north] km/h.
    #[serde(default)]
    pub drift_kmh: Option<[f64; 2]>,
}

impl Hazard {
    /// Whether the hazard exists at `t_h` hours after take-off.
    pub fn active(&self, t_h: f64) -> bool {
        t_h >= self.appears_h && self.lasts_h.is_none_or(|l| t_h < self.appears_h + l)
    }

    /// The centre (lat, lon) at `t_h`: where it appeared, moved by its drift.
    pub fn centre(&self, t_h: f64) -> (f64, f64) {
        let Some([east, north]) = self.drift_kmh else {
            return (self.lat, self.lon);
        };
        let dt = (t_h - self.appears_h).max(0.0);
        plane::displaced(self.lat, self.lon, Vec2::new(east * dt, north * dt))
    }
}

/// An events file.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Events {
    #[serde(default)]
    pub description: String,
    /// Forecast products released early, hours after take-off (beside the
    /// regular 3-hourly ones).
    #[serde(default)]
    pub forecast_h: Vec<f64>,
    #[serde(default)]
    pub hazard: Vec<Hazard>,
}

/// The fastest a hazard may drift (km/h).
pub const MAX_DRIFT_KMH: f64 = 1000.0;

/// An events file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum EventsError {
    /// The file could not be read (not a regular file, too large, not text).
    #[error(transparent)]
    Read(#[from] crate::files::read::ReadError),
    /// Over a limit of what an events file may hold (checked before it is
    /// parsed: `hazard` and `forecast_h` at most 1000 items each).
    #[error(transparent)]
    Limit(#[from] crate::files::bounded::LimitError),
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        path: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error("{path}: {which}: {field}: {message}")]
    Invalid {
        path: String,
        which: String,
        field: &'static str,
        message: String,
    },
}

impl Events {
    pub fn load(path: &Path, bounds: Bounds) -> Result<Events, EventsError> {
        let text = crate::files::read::text(path, crate::files::read::Kind::Events)?;
        Events::parse(&text, &path.display().to_string(), bounds)
    }

    /// Parses and checks an events file; `bounds` is the grid's, which every
    /// hazard must lie in.
    pub fn parse(text: &str, origin: &str, bounds: Bounds) -> Result<Events, EventsError> {
        crate::files::bounded::toml(text, origin, crate::files::read::Kind::Events)?;
        let mut ev: Events = toml::from_str(text).map_err(|e| {
            let (line, col, message) = crate::mission::toml_failure(text, &e);
            EventsError::Parse {
                path: origin.to_string(),
                line,
                col,
                message,
            }
        })?;
        for (field, n) in [("hazard", ev.hazard.len()), ("forecast_h", ev.forecast_h.len())] {
            let max = crate::mission::core_count_max(&format!("events.{field}")).unwrap_or(usize::MAX);
            if n > max {
                return Err(EventsError::Invalid {
                    path: origin.to_string(),
                    which: field.into(),
                    field: "count",
                    message: format!("expected at most {max}, got {n}"),
                });
            }
        }
        let Bounds {
            lat_min,
            lat_max,
            lon_min,
            lon_max,
        } = bounds;
        for (i, h) in ev.hazard.iter_mut().enumerate() {
            if h.name.is_empty() {
                h.name = format!("hazard {}", i + 1);
            }
            // A grid across the antimeridian counts its longitudes past 180:
            // a hazard written at -179 lies at 181 on it.
            if h.lon.is_finite()
                && !(lon_min..=lon_max).contains(&h.lon)
                && let Some(k) = [360.0, -360.0]
                    .into_iter()
                    .find(|k| (lon_min..=lon_max).contains(&(h.lon + k)))
            {
                h.lon += k;
            }
            let bad = |field: &'static str, message: String| EventsError::Invalid {
                path: origin.to_string(),
                which: crate::plain::escape(&format!("hazard {} ({})", i + 1, h.name)),
                field,
                message: crate::plain::short_numbers(&message),
            };
            if !(h.radius_km.is_finite() && h.radius_km > 0.0) {
                return Err(bad(
                    "radius_km",
                    format!("expected a positive radius, got {}", h.radius_km),
                ));
            }
            if !(h.core_km.is_finite() && h.core_km >= 0.0) {
                return Err(bad("core_km", format!("expected a radius >= 0, got {}", h.core_km)));
            }
            if h.core_km > h.radius_km {
                return Err(bad(
                    "core_km",
                    format!(
                        "the core ({} km) is larger than the radius ({} km)",
                        h.core_km, h.radius_km
                    ),
                ));
            }
            if !(h.lat.is_finite() && (lat_min..=lat_max).contains(&h.lat)) {
                return Err(bad("lat", format!("{} is off the grid {lat_min}..{lat_max}N", h.lat)));
            }
            if !(h.lon.is_finite() && (lon_min..=lon_max).contains(&h.lon)) {
                return Err(bad("lon", format!("{} is off the grid {lon_min}..{lon_max}E", h.lon)));
            }
            if !(h.appears_h.is_finite() && h.appears_h >= 0.0) {
                return Err(bad("appears_h", format!("expected hours >= 0, got {}", h.appears_h)));
            }
            if let Some(l) = h.lasts_h
                && !(l.is_finite() && l > 0.0)
            {
                return Err(bad("lasts_h", format!("expected a positive duration, got {l}")));
            }
            if let Some([e, n]) = h.drift_kmh
                && !(e.is_finite() && n.is_finite() && e.hypot(n) <= MAX_DRIFT_KMH)
            {
                return Err(bad(
                    "drift_kmh",
                    format!("expected [east, north] in km/h, at most {MAX_DRIFT_KMH} km/h together, got [{e}, {n}]"),
                ));
            }
        }
        if let Some(t) = ev.forecast_h.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
            return Err(EventsError::Invalid {
                path: origin.to_string(),
                which: "forecast_h".into(),
                field: "forecast_h",
                message: crate::plain::short_numbers(&format!("expected hours >= 0, got {t}")),
            });
        }
        Ok(ev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: Bounds = Bounds {
        lat_min: 22.0,
        lat_max: 42.0,
        lon_min: 99.5,
        lon_max: 124.75,
    };

    #[test]
    fn parses_hazards_with_defaults() {
        let ev = Events::parse(
            "[[hazard]]\nlat = 30\nlon = 110\nradius_km = 150\ncore_km = 50\nappears_h = 2\n",
            "e.toml",
            B,
        )
        .expect("valid");
        assert_eq!(ev.hazard.len(), 1);
        assert_eq!(ev.hazard[0].name, "hazard 1");
        assert!(!ev.hazard[0].active(1.0) && ev.hazard[0].active(2.0) && ev.hazard[0].active(100.0));
    }

    #[test]
    fn drift_moves_the_centre() {
        let h = Hazard {
            name: "d".into(),
            lat: 30.0,
            lon: 110.0,
            radius_km: 100.0,
            core_km: 10.0,
            appears_h: 1.0,
            lasts_h: Some(2.0),
            drift_kmh: Some([0.0, 111.19]),
        };
        let (lat, lon) = h.centre(2.0);
        assert!((lat - 31.0).abs() < 0.01 && (lon - 110.0).abs() < 1e-9, "{lat} {lon}");
        assert!(!h.active(3.0));
    }

    #[test]
    fn bad_files_name_file_hazard_and_field() {
        for (text, expect) in [
            (
                "[[hazard]]\nlat = 30\nlon = 110\nradius_km = 1\ncore_km = 0\ncolour = 3\n",
                "e.toml:6:",
            ),
            (
                "[[hazard]]\nlat = 30\nlon = 110\nradius_km = -1\ncore_km = 0\n",
                "hazard 1 (hazard 1): radius_km",
            ),
            (
                "[[hazard]]\nlat = 30\nlon = 110\nradius_km = 10\ncore_km = 20\n",
                "core_km: the core",
            ),
            (
                "[[hazard]]\nname = \"cb\"\nlat = 50\nlon = 110\nradius_km = 10\ncore_km = 2\n",
                "(cb): lat",
            ),
            (
                "[[hazard]]\nlat = 30\nlon = 10\nradius_km = 10\ncore_km = 2\n",
                ": lon:",
            ),
        ] {
            let err = Events::parse(text, "e.toml", B).expect_err(expect).to_string();
            assert!(err.starts_with("e.toml:"), "{err}");
            assert!(err.contains(expect), "{expect:?} not in {err:?}");
            assert!(!err.contains('\n'));
        }
    }
}
