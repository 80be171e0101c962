//! Missions: what to fly, where, when, with which UAV and planner settings.
//!
//! A mission is a TOML file. Every field has a default (documented on the
//! field and in the README); an unknown or mistyped key is an error naming
//! the file, the key and its line.
//!
//! The sections of the planners are in `planners.rs`, the checks a parsed
//! mission passes in `check.rs`, the parser's messages in plain words in
//! `plain.rs`.

use std::path::{Path, PathBuf};

use chrono::{DateTime, Utc};
use serde::{Deserialize, Serialize};

mod check;
pub mod export;
pub mod limits;
mod plain;
mod planners;
pub mod planning;

use plain::*;
pub use planners::{
    AcoParams, Deposit, GaParams, GlobalUpdate, GoalBound, GoalMeasure, IiwdParams, OptimalParams, Preset, Prune,
    QlearnParams, Selection,
};

use crate::geo::Bounds;
use crate::meteo::{RiskReading, WindModel};

/// A mission file's contents.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mission {
    /// Short name, shown on the status line. Default: the file stem.
    pub name: String,
    /// One line on what the mission is for.
    pub description: String,
    pub route: Route,
    pub grid: GridSpec,
    pub uav: Uav,
    pub weather: WeatherSpec,
    pub iiwd: IiwdParams,
    pub optimal: OptimalParams,
    pub aco: AcoParams,
    pub ga: GaParams,
    pub qlearn: QlearnParams,
    pub limits: Limits,
    pub smoothing: SmoothingParams,
    pub flight: FlightParams,
    /// Exports: firmware, altitude reference, waypoint limits.
    pub export: export::ExportParams,
    /// `[planning]`: frozen or evolving weather (see `evolve`).
    pub planning: planning::PlanningParams,
    /// Where the file was read from; paths in the mission are relative to it.
    #[serde(skip)]
    pub source_path: Option<PathBuf>,
}

/// A named point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    #[serde(default)]
    pub name: String,
    /// Latitude, degrees north.
    pub lat: f64,
    /// Longitude, degrees east.
    pub lon: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Route {
    /// Take-off point. Default: KMG (102.50E, 25.00N).
    pub start: Place,
    /// Destination. Default: DLC (121.54E, 38.96N).
    pub dest: Place,
    /// Flight altitude (m, geopotential). Default 6000.
    pub altitude_m: f64,
    /// Take-off time, RFC 3339 (a TOML date-time or a string). Default
    /// 2020-05-26T00:00:00Z.
    #[serde(with = "toml_time")]
    pub takeoff: DateTime<Utc>,
    /// Flight levels (m) the plan may choose between, increasing; must hold
    /// `altitude_m`, where the flight starts. Absent (default): level
    /// flight at `altitude_m`.
    pub levels_m: Option<Vec<f64>>,
    /// Most level changes (one step up or down `levels_m` each). Default 4.
    pub max_level_changes: usize,
}

impl Default for Route {
    fn default() -> Self {
        Route {
            start: Place {
                name: "KMG".into(),
                lat: 25.00,
                lon: 102.50,
            },
            dest: Place {
                name: "DLC".into(),
                lat: 38.96,
                lon: 121.54,
            },
            altitude_m: 6000.0,
            takeoff: default_takeoff(),
            levels_m: None,
            max_level_changes: 4,
        }
    }
}

pub fn default_takeoff() -> DateTime<Utc> {
    DateTime::parse_from_rfc3339("2020-05-26T00:00:00Z")
        .map(|t| t.with_timezone(&Utc))
        .unwrap_or_default()
}

/// The planning grid's extent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridSpec {
    /// Southern edge (degrees). Default: 3 degrees south of the southernmost
    /// endpoint, snapped to the resolution.
    pub lat_min: Option<f64>,
    /// Northern edge. Default: 3 degrees north of the northernmost endpoint.
    pub lat_max: Option<f64>,
    /// Western edge. Default: 3 degrees west of the westernmost endpoint.
    pub lon_min: Option<f64>,
    /// Eastern edge. Default: 3 degrees east of the easternmost endpoint.
    pub lon_max: Option<f64>,
    /// Margin (degrees) used for the edges that are not given. Default 3.
    pub margin_deg: f64,
    /// Cell size (degrees). Default 0.25.
    pub resolution_deg: f64,
    /// 8 (neighbours) or 16 (neighbours and knight moves). Default 8.
    pub moves: u8,
    /// Whether start and destination may lie in an icing or convective cell.
    /// Default false: such an endpoint is an error.
    pub exempt_endpoints: bool,
}

impl Default for GridSpec {
    fn default() -> Self {
        GridSpec {
            lat_min: None,
            lat_max: None,
            lon_min: None,
            lon_max: None,
            margin_deg: 3.0,
            resolution_deg: 0.25,
            moves: 8,
            exempt_endpoints: false,
        }
    }
}

/// The UAV's performance limits (constraints C1-C3) and airspeed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Uav {
    /// Airspeed V of formula (12), km/h. Default 120 (the paper's v_ini).
    pub airspeed_kmh: f64,
    /// C1 minimum step, km. Default 10.
    pub p_min_km: f64,
    /// C2 maximum turn between consecutive moves, degrees. Default 45.
    pub phi_max_deg: f64,
    /// C3 maximum range, km. Default 4000.
    pub l_max_km: f64,
    /// `paper` (formula 12, default) or `triangle` (exact wind triangle).
    pub wind_model: WindModel,
    /// `fraction` (Ic/100 in formula 18, default) or `literal`.
    pub risk_reading: RiskReading,
    /// Climb and descent rate for level changes (m/s). Default 5.
    pub climb_rate_ms: f64,
}

impl Default for Uav {
    fn default() -> Self {
        Uav {
            airspeed_kmh: 120.0,
            p_min_km: 10.0,
            phi_max_deg: 45.0,
            l_max_km: 4000.0,
            wind_model: WindModel::Paper,
            risk_reading: RiskReading::Fraction,
            climb_rate_ms: 5.0,
        }
    }
}

/// Where the weather comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WeatherSpec {
    /// `synthetic` (default, embedded) or `grib`.
    pub source: SourceKind,
    /// Seed of the synthetic weather. Default 2020.
    pub seed: u64,
    /// GRIB2 files, relative to the mission file (for `source = "grib"`).
    pub files: Vec<PathBuf>,
}

impl Default for WeatherSpec {
    fn default() -> Self {
        WeatherSpec {
            source: SourceKind::Synthetic,
            seed: 2020,
            files: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SourceKind {
    Synthetic,
    Grib,
}

/// The cell sizes a grid may have (degrees): 0.001 (about 110 m) to 10.
pub const RESOLUTION_RANGE_DEG: (f64, f64) = (0.001, 10.0);
/// The largest margin (degrees) round the route.
pub const MAX_MARGIN_DEG: f64 = 90.0;

/// The largest value of each count of the mission's core sections and of an
/// events file (the README's "Limits" section lists the same; the planners'
/// are in `planner::limits`).
pub const CORE_COUNT_MAXIMA: [(&str, usize); 6] = [
    ("smoothing.samples_per_segment", 1_000),
    ("flight.replan_i_max", 100_000),
    ("flight.stall_steps", 10_000),
    ("flight.max_steps", 1_000_000),
    ("events.hazard", crate::files::bounded::EVENTS_FIELDS[0].1),
    ("events.forecast_h", crate::files::bounded::EVENTS_FIELDS[1].1),
];

/// The maximum of a core count (`None` for a field without one).
pub fn core_count_max(field: &str) -> Option<usize> {
    CORE_COUNT_MAXIMA.iter().find(|(f, _)| *f == field).map(|&(_, m)| m)
}

/// Budgets of a run (`[limits]`): see the README's "Limits" section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Working memory a planner run may use on top of the grid (MiB),
    /// estimated before it starts; a run estimated above it is refused.
    /// Default 2048, at most 1048576.
    pub memory_mb: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            memory_mb: limits::DEFAULT_MEMORY_MB,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmoothingParams {
    /// Points of the smoothed curve per path segment. Default 8.
    pub samples_per_segment: usize,
}

impl Default for SmoothingParams {
    fn default() -> Self {
        SmoothingParams { samples_per_segment: 8 }
    }
}

/// The simulated flight: replanning and the virtual potential field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlightParams {
    /// Hours between forecast products. Default 3.
    pub forecast_every_h: f64,
    /// I_max of the replans in flight; 0 uses `iiwd.i_max`. Default 0.
    pub replan_i_max: usize,
    /// Whether a replan starts from the previous run's soil. Default true.
    pub warm_start: bool,
    /// k_att of formula (27), per km. Default 1.
    pub k_att: f64,
    /// k_rep of formula (25), km^3. Default 2e7.
    pub k_rep: f64,
    /// Extra distance (km) beyond a hazard's core that replans keep clear
    /// of; 0 uses half a cell diagonal plus 10 km. Default 0.
    pub clearance_km: f64,
    /// Avoidance steps without getting closer to the destination before the
    /// UAV counts as stalled and asks for a replan. Default 6.
    pub stall_steps: usize,
    /// Most steps a flight may take before it is abandoned. Default 5000.
    pub max_steps: usize,
    /// Most simulated hours a flight may last before it is abandoned
    /// (time spent held in place counts). Default 48, at most
    /// [`MAX_FLIGHT_TIME_H`].
    pub max_time_h: f64,
    /// Rough sensing (`flight::sensing`): the UAV senses a sudden hazard
    /// once within this distance (km) of its influence region. Absent
    /// (default): every hazard is sensed the moment it appears. At most
    /// [`MAX_SENSING_RANGE_KM`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensing_range_km: Option<f64>,
    /// The most the sensed centre of a hazard lies from the true one (km),
    /// drawn uniformly over that disc. Default 0, at most
    /// [`MAX_POSITION_ERROR_KM`].
    pub position_error_km: f64,
    /// The most the sensed radius and core differ from the true ones, in
    /// percent, drawn uniformly. Default 0, at most [`MAX_RADIUS_ERROR_PCT`].
    pub radius_error_pct: f64,
}

/// The largest `[flight] max_time_h` (a year).
pub const MAX_FLIGHT_TIME_H: f64 = 8_760.0;
/// The largest `[flight] sensing_range_km` (half the Earth's circumference).
pub const MAX_SENSING_RANGE_KM: f64 = 20_000.0;
/// The largest `[flight] position_error_km`.
pub const MAX_POSITION_ERROR_KM: f64 = 1_000.0;
/// The largest `[flight] radius_error_pct` (a sensed radius stays positive).
pub const MAX_RADIUS_ERROR_PCT: f64 = 90.0;

impl Default for FlightParams {
    fn default() -> Self {
        FlightParams {
            forecast_every_h: 3.0,
            replan_i_max: 0,
            warm_start: true,
            k_att: 1.0,
            k_rep: 2.0e7,
            clearance_km: 0.0,
            stall_steps: 6,
            max_steps: 5000,
            max_time_h: 48.0,
            sensing_range_km: None,
            position_error_km: 0.0,
            radius_error_pct: 0.0,
        }
    }
}

/// A mission that could not be read, with where and why.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The file could not be read (not a regular file, too large, not text).
    #[error(transparent)]
    Read(#[from] crate::files::read::ReadError),
    /// Over a limit of what a mission file may hold (checked before it is
    /// parsed).
    #[error(transparent)]
    Limit(#[from] crate::files::bounded::LimitError),
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        path: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error("{path}: {field}: {message}")]
    Invalid {
        path: String,
        field: String,
        message: String,
    },
}

impl Mission {
    /// Reads and validates a mission file.
    pub fn load(path: &Path) -> Result<Mission, MissionError> {
        let text = crate::files::read::text(path, crate::files::read::Kind::Mission)?;
        let mut m = Mission::parse(&text, &path.display().to_string())?;
        if m.name.is_empty() {
            m.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        m.source_path = Some(path.to_path_buf());
        Ok(m)
    }

    /// Parses and validates mission text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Mission, MissionError> {
        crate::files::bounded::toml(text, origin, crate::files::read::Kind::Mission)?;
        let m: Mission = toml::from_str(text).map_err(|e| {
            let (line, col, message) = toml_failure(text, &e);
            MissionError::Parse {
                path: origin.to_string(),
                line,
                col,
                message,
            }
        })?;
        m.validate(origin)?;
        Ok(m)
    }

    /// The origin to name in errors: the file, or `<mission>`.
    pub fn origin(&self) -> String {
        self.source_path
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "<mission>".into())
    }

    /// The grid's edges, with the margin applied to the edges not given and
    /// snapped to the resolution so that cell centres fall on multiples of
    /// it.
    pub fn grid_bounds(&self) -> Bounds {
        let g = &self.grid;
        let res = g.resolution_deg;
        let ((slat, slon), (dlat, dlon)) = self.route_points_unbounded();
        let snap_down = |x: f64| (x / res).floor() * res;
        let snap_up = |x: f64| (x / res).ceil() * res;
        let lat_min = g
            .lat_min
            .unwrap_or_else(|| snap_down(slat.min(dlat) - g.margin_deg).max(-89.0));
        let lat_max = g
            .lat_max
            .unwrap_or_else(|| snap_up(slat.max(dlat) + g.margin_deg).min(89.0));
        let lon_min = g.lon_min.unwrap_or_else(|| snap_down(slon.min(dlon) - g.margin_deg));
        let mut lon_max = g.lon_max.unwrap_or_else(|| snap_up(slon.max(dlon) + g.margin_deg));
        // Edges given across the antimeridian (170 to -170): the eastern one
        // counts past 180.
        if lon_max < lon_min && g.lon_min.is_some() && g.lon_max.is_some() {
            lon_max += 360.0;
        }
        Bounds::new(lat_min, lat_max, lon_min, lon_max)
    }

    /// The route's start and destination (lat, lon), the destination's
    /// longitude taken the short way round from the start's (179 to -179 is
    /// 2 degrees east, to 181), and both moved by 360 degrees when the
    /// grid's given edges lie there.
    pub fn route_points(&self) -> ((f64, f64), (f64, f64)) {
        let (s, d) = self.route_points_unbounded();
        let (Some(_), Some(_)) = (self.grid.lon_min, self.grid.lon_max) else {
            return (s, d);
        };
        let b = self.grid_bounds();
        let shift = [0.0, 360.0, -360.0]
            .into_iter()
            .find(|k| (b.lon_min..=b.lon_max).contains(&(s.1 + k)))
            .unwrap_or(0.0);
        ((s.0, s.1 + shift), (d.0, d.1 + shift))
    }

    fn route_points_unbounded(&self) -> ((f64, f64), (f64, f64)) {
        let (s, d) = (&self.route.start, &self.route.dest);
        let dlon = d.lon - s.lon;
        // Exact when the route does not cross the antimeridian.
        let dest_lon = if dlon > 180.0 {
            d.lon - 360.0
        } else if dlon < -180.0 {
            d.lon + 360.0
        } else {
            d.lon
        };
        ((s.lat, s.lon), (d.lat, dest_lon))
    }

    /// The folder paths in the mission are relative to: the mission file's.
    pub fn base_dir(&self) -> Option<&Path> {
        self.source_path.as_ref().and_then(|m| m.parent())
    }

    /// A path given in the mission, resolved against the mission file's folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        match self.base_dir() {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        }
    }
}

/// Where and why TOML text could not be read: (line, column, one line
/// naming the field, in plain words rather than the parser's).
pub fn toml_failure(text: &str, e: &toml::de::Error) -> (usize, usize, String) {
    let span = e.span();
    let (line, col) = span.as_ref().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
    let raw = e.message().trim().replace('\n', " ");
    let field = span.as_ref().and_then(|s| field_at(text, s.start));
    let key = span
        .as_ref()
        .and_then(|s| text.get(s.clone()))
        .map(|k| k.trim().trim_matches('"').to_string());
    let message = plain_toml_message(&raw, field.as_deref(), key.as_deref());
    let message = crate::plain::short_numbers(&message);
    match field {
        Some(f) if !message.starts_with(&format!("{f}:")) => {
            (line, col, format!("{}: {message}", crate::plain::escape(&f)))
        }
        _ => (line, col, message),
    }
}

/// Take-off times as TOML date-times or RFC 3339 strings.
mod toml_time {
    use chrono::{DateTime, Utc};
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(t: &DateTime<Utc>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&t.to_rfc3339())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DateTime<Utc>, D::Error> {
        let text = match toml::Value::deserialize(d)? {
            toml::Value::String(s) => s,
            toml::Value::Datetime(t) => t.to_string(),
            other => {
                return Err(serde::de::Error::custom(format!(
                    "expected an RFC 3339 date-time such as 2020-05-26T00:00:00Z (a TOML date-time, or the same in quotes), got {} {}",
                    other.type_str(),
                    crate::plain::short_numbers(&other.to_string())
                )));
            }
        };
        DateTime::parse_from_rfc3339(&text)
            .map(|t| t.with_timezone(&Utc))
            .map_err(|e| {
                serde::de::Error::custom(format!(
                    "expected an RFC 3339 date-time such as 2020-05-26T00:00:00Z, got `{text}` ({e})"
                ))
            })
    }
}

#[cfg(test)]
mod tests;
