//! GRIB2 forecasts: temperature, humidity, wind and geopotential height on
//! pressure levels, read with the pure-Rust `grib` crate.
//!
//! A [`GribSource`] is opened from one or several files. Every message of
//! every file is listed; only the fields the planner needs are decoded (T, RH
//! or specific humidity, u, v, gh or geopotential on isobaric surfaces, and
//! surface pressure and surface height where the file has them), so a field
//! the planner does not use never stops a file, even when it cannot be
//! decoded. Fields are grouped into products by their valid time (reference
//! time + forecast step of each message). A product's usable levels are those
//! where all five quantities are present.
//!
//! Grids must be regular latitude/longitude (template 3.0), in any scanning
//! order; longitudes may run 0..360 or -180..180 and a regional grid may
//! cross the date line or the prime meridian. Values are stored south to
//! north and west to east, and [`WeatherSource::column`] interpolates them
//! bilinearly to any point. Levels below the ground (pressure above the
//! surface pressure, or height below the surface height) are left out of
//! columns, and `Column::surface_m` is set, so that an altitude below the
//! ground is refused by `Column::at_altitude`: from the file's surface height
//! (orography or surface geopotential) when it has one, else from its
//! surface pressure, placed on the levels' heights in log-pressure.
//!
//! No input panics: the bytes are checked message by message before the
//! crate sees them, and a panic inside the crate is caught and reported as a
//! corrupt file.

use std::collections::{BTreeMap, BTreeSet};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use chrono::{DateTime, Duration, SecondsFormat, TimeZone, Utc};
use grib::codetables::{CodeTable4_2, Lookup};
use grib::{Code, GridDefinitionTemplateValues, GridPointIndex};

use super::{Column, LevelValues, SourceInfo, WeatherSource};

/// Standard gravity (m s-2): geopotential / G0 = geopotential height (gpm).
pub const G0: f64 = 9.80665;

/// Most grid points one field may have (a 0.05 degree global grid has 26 M);
/// a corrupt header declaring more is refused before anything is allocated.
pub const MAX_POINTS: usize = 30_000_000;

/// Tolerance (degrees) of the coverage check and of grid arithmetic.
const DEG_EPS: f64 = 1e-6;

/// A GRIB file that cannot be used, with the file and the reason, in one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GribError {
    #[error("{path}: cannot read the file: {message}")]
    Io { path: String, message: String },
    #[error("{path}: not a GRIB file (no GRIB message in its {len} bytes)")]
    NotGrib { path: String, len: usize },
    #[error(
        "{path}: GRIB edition 1 is not supported, expected GRIB2; convert it first, e.g. with ecCodes `grib_set -s edition=2 {path} out.grib2` or with CDO `cdo -f grb2 copy {path} out.grib2`"
    )]
    Edition1 { path: String },
    #[error("{path}: corrupt or truncated GRIB2 file: {detail}")]
    Corrupt { path: String, detail: String },
    #[error(
        "{path}: {field} (message {message}) is on a {grid} grid (template 3.{template}); wxplan reads regular latitude/longitude grids (template 3.0) only: regrid the file to one first, e.g. with wgrib2 `-new_grid_winds earth -new_grid latlon LON0:NLON:DLON LAT0:NLAT:DLAT` or CDO `remapbil`"
    )]
    UnsupportedGrid {
        path: String,
        field: String,
        message: String,
        template: u16,
        grid: String,
    },
    #[error("{path}: {field} (message {message}): {detail}")]
    BadField {
        path: String,
        field: String,
        message: String,
        detail: String,
    },
    #[error("{path}: cannot plan on this product: {detail}")]
    Missing { path: String, detail: String },
    #[error("{path}: the grid {file_box} does not cover the point {lat:.2}N, {lon:.2}E")]
    PointOutside {
        path: String,
        file_box: String,
        lat: f64,
        lon: f64,
    },
    #[error("{path}: the grid {file_box} does not cover the mission's grid {mission_box}")]
    NotCovered {
        path: String,
        file_box: String,
        mission_box: String,
    },
}

/// The quantities the planner reads on pressure levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Var {
    /// Geopotential height (gpm); geopotential is divided by [`G0`].
    Gh,
    /// Temperature (K).
    T,
    /// Relative humidity (%).
    Rh,
    /// Specific humidity (kg/kg), converted to RH.
    Q,
    /// Zonal wind (m/s).
    U,
    /// Meridional wind (m/s).
    V,
}

impl Var {
    pub fn short_name(self) -> &'static str {
        match self {
            Var::Gh => "gh",
            Var::T => "t",
            Var::Rh => "r",
            Var::Q => "q",
            Var::U => "u",
            Var::V => "v",
        }
    }
}

/// What the planner uses a message for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Need {
    /// A quantity on an isobaric surface, keyed by its pressure in Pa.
    Level(Var, i64),
    /// Surface pressure (Pa).
    SurfacePressure,
    /// Height of the ground (m): orography, or surface geopotential / G0.
    SurfaceHeight,
}

impl Need {
    /// Short description, e.g. `t at 500 hPa`.
    pub fn describe(self) -> String {
        match self {
            Need::Level(v, pa) => format!("{} at {} hPa", v.short_name(), fmt_hpa(pa)),
            Need::SurfacePressure => "surface pressure".into(),
            Need::SurfaceHeight => "surface height".into(),
        }
    }
}

fn fmt_hpa(pa: i64) -> String {
    let hpa = pa as f64 / 100.0;
    if hpa.fract() == 0.0 {
        format!("{hpa:.0}")
    } else {
        format!("{hpa}")
    }
}

/// A regular latitude/longitude grid, stored south to north (row 0 the
/// southernmost) and west to east (column 0 the westernmost).
#[derive(Debug, Clone, PartialEq)]
pub struct LatLonGrid {
    pub ni: usize,
    pub nj: usize,
    /// Latitude of row 0 (degrees).
    pub lat_s: f64,
    /// Row spacing (degrees, > 0).
    pub dlat: f64,
    /// Longitude of column 0 (degrees, in -180..180).
    pub lon_w: f64,
    /// Column spacing (degrees, > 0).
    pub dlon: f64,
    /// The columns go all the way round: column ni-1 neighbours column 0.
    pub global: bool,
}

impl LatLonGrid {
    pub fn lat_n(&self) -> f64 {
        self.lat_s + (self.nj - 1) as f64 * self.dlat
    }

    pub fn lon_e(&self) -> f64 {
        self.lon_w + (self.ni - 1) as f64 * self.dlon
    }

    /// The box spanned by the grid points, as printed in errors.
    pub fn box_text(&self) -> String {
        box_text(self.lat_s, self.lat_n(), self.lon_w, self.lon_e())
    }

    pub fn describe(&self) -> String {
        format!(
            "regular lat/lon {} x {}, {} x {} deg, {}{}",
            self.ni,
            self.nj,
            trim_num(self.dlon),
            trim_num(self.dlat),
            self.box_text(),
            if self.global { " (global)" } else { "" }
        )
    }

    /// Fractional column of `lon`, measured eastward from column 0, in
    /// 0..360/dlon.
    fn frac_col(&self, lon: f64) -> f64 {
        (lon - self.lon_w).rem_euclid(360.0) / self.dlon
    }

    fn frac_row(&self, lat: f64) -> f64 {
        (lat - self.lat_s) / self.dlat
    }

    /// Whether every point of the box (lat_min..lat_max, lon_min..lon_max)
    /// lies within the grid points (so bilinear interpolation reaches it).
    pub fn covers(&self, lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> bool {
        let lat_ok = lat_min >= self.lat_s - DEG_EPS && lat_max <= self.lat_n() + DEG_EPS;
        if !lat_ok || lon_min.is_nan() || lon_max.is_nan() || lon_max < lon_min {
            return false;
        }
        if self.global {
            return true;
        }
        let span = (self.ni - 1) as f64 * self.dlon;
        let mut off = (lon_min - self.lon_w).rem_euclid(360.0);
        if off > 360.0 - DEG_EPS {
            off = 0.0;
        }
        off + (lon_max - lon_min) <= span + DEG_EPS
    }

    /// The four points around (lat, lon) with their bilinear weights, or
    /// `None` outside the grid.
    pub fn weights(&self, lat: f64, lon: f64) -> Option<[(usize, f64); 4]> {
        if !(lat.is_finite() && lon.is_finite()) {
            return None;
        }
        let fj = self.frac_row(lat);
        let last_j = (self.nj - 1) as f64;
        if fj < -DEG_EPS / self.dlat || fj > last_j + DEG_EPS / self.dlat {
            return None;
        }
        let fj = fj.clamp(0.0, last_j);
        let mut fi = self.frac_col(lon);
        let last_i = (self.ni - 1) as f64;
        let (i0, i1, wi) = if self.global {
            let i0 = (fi.floor() as usize).min(self.ni - 1);
            let wi = (fi - i0 as f64).clamp(0.0, 1.0);
            (i0, (i0 + 1) % self.ni, wi)
        } else {
            if fi > last_i + DEG_EPS / self.dlon {
                // Just west of column 0 counts as column 0.
                if fi >= 360.0 / self.dlon - DEG_EPS / self.dlon {
                    fi = 0.0;
                } else {
                    return None;
                }
            }
            let fi = fi.clamp(0.0, last_i);
            let i0 = (fi.floor() as usize).min(self.ni.saturating_sub(2));
            (i0, i0 + 1, fi - i0 as f64)
        };
        let j0 = (fj.floor() as usize).min(self.nj.saturating_sub(2));
        let j1 = (j0 + 1).min(self.nj - 1);
        let wj = fj - j0 as f64;
        let at = |j: usize, i: usize| j * self.ni + i;
        Some([
            (at(j0, i0), (1.0 - wj) * (1.0 - wi)),
            (at(j0, i1), (1.0 - wj) * wi),
            (at(j1, i0), wj * (1.0 - wi)),
            (at(j1, i1), wj * wi),
        ])
    }

    /// The grid point nearest (lat, lon): its index and coordinates.
    pub fn nearest(&self, lat: f64, lon: f64) -> Option<(usize, f64, f64)> {
        let w = self.weights(lat, lon)?;
        let mut best = w[0];
        for c in &w[1..] {
            if c.1 > best.1 {
                best = *c;
            }
        }
        let (j, i) = (best.0 / self.ni, best.0 % self.ni);
        let lo = normalize_lon(self.lon_w + i as f64 * self.dlon);
        Some((best.0, self.lat_s + j as f64 * self.dlat, lo))
    }

    /// The sub-grid that still covers the box with one point to spare on
    /// every side, and the index in `self` of each of its points.
    fn crop(&self, lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> (LatLonGrid, Vec<usize>) {
        let j0 = ((self.frac_row(lat_min).floor() as i64) - 1).clamp(0, self.nj as i64 - 1) as usize;
        let j1 = ((self.frac_row(lat_max).ceil() as i64) + 1).clamp(j0 as i64, self.nj as i64 - 1) as usize;
        let width = ((lon_max - lon_min).max(0.0) / self.dlon).ceil() as usize + 3;
        let (i0, ni, global) = if width >= self.ni {
            (0, self.ni, self.global)
        } else if self.global {
            let i0 = (self.frac_col(lon_min).floor() as i64 - 1).rem_euclid(self.ni as i64) as usize;
            (i0, width, false)
        } else {
            let i0 = (self.frac_col(lon_min).floor() as i64 - 1).clamp(0, self.ni as i64 - 1) as usize;
            (i0, width.min(self.ni - i0), false)
        };
        let ni = ni.max(2).min(self.ni);
        let i0 = if !self.global && i0 + ni > self.ni {
            self.ni - ni
        } else {
            i0
        };
        let nj = (j1 - j0 + 1).max(2).min(self.nj);
        let j0 = j0.min(self.nj - nj);
        let mut index = Vec::with_capacity(ni * nj);
        for j in j0..j0 + nj {
            for k in 0..ni {
                index.push(j * self.ni + (i0 + k) % self.ni);
            }
        }
        let grid = LatLonGrid {
            ni,
            nj,
            lat_s: self.lat_s + j0 as f64 * self.dlat,
            dlat: self.dlat,
            lon_w: normalize_lon(self.lon_w + i0 as f64 * self.dlon),
            dlon: self.dlon,
            global,
        };
        (grid, index)
    }
}

/// Longitude in -180..180.
fn normalize_lon(lon: f64) -> f64 {
    let l = (lon + 180.0).rem_euclid(360.0) - 180.0;
    if (l - 180.0).abs() < DEG_EPS { -180.0 } else { l }
}

fn trim_num(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn box_text(lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> String {
    format!("{lat_min:.2}..{lat_max:.2}N, {lon_min:.2}..{lon_max:.2}E")
}

/// Why a message's grid cannot be used.
#[derive(Debug, Clone, PartialEq)]
enum GridProblem {
    /// Another grid template (number, name).
    NotLatLon(u16, &'static str),
    /// A lat/lon grid whose definition makes no sense.
    Bad(String),
}

fn template_name(n: u16) -> &'static str {
    match n {
        0 => "regular latitude/longitude",
        1 => "rotated latitude/longitude",
        2 => "stretched latitude/longitude",
        10 => "Mercator",
        20 => "polar stereographic",
        30 => "Lambert conformal",
        31 => "Albers equal area",
        40 => "Gaussian",
        41 => "rotated Gaussian",
        50 => "spherical harmonics",
        90 => "space view",
        101 => "unstructured",
        204 => "curvilinear orthogonal",
        _ => "non lat/lon",
    }
}

/// One message (submessage) of a file, as listed by `inspect`.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldInfo {
    /// The crate's (message, submessage) index.
    pub message: (usize, usize),
    pub discipline: u8,
    pub category: Option<u8>,
    pub number: Option<u8>,
    /// Short name (gh, t, r, u, v, ...) or `discipline.category.number`.
    pub short_name: String,
    /// Parameter name from code table 4.2.
    pub parameter: String,
    /// Level, e.g. `500 hPa`, `surface`, `2 m above ground`.
    pub level: String,
    /// Pressure of an isobaric level (hPa).
    pub level_hpa: Option<f64>,
    pub reference_time: Option<DateTime<Utc>>,
    pub valid_time: Option<DateTime<Utc>>,
    /// Grid description, or why it is not usable.
    pub grid: String,
    /// Data representation template, e.g. `5.3`.
    pub packing: String,
    /// What the planner uses it for, if anything.
    pub need: Option<Need>,
    /// `None` if decoding was not attempted, else whether it decoded.
    pub decoded: Option<Result<(), String>>,
}

impl FieldInfo {
    pub fn message_text(&self) -> String {
        format!("{}.{}", self.message.0, self.message.1)
    }
}

/// One message decoded into the canonical grid order.
struct Decoded {
    grid: LatLonGrid,
    values: Vec<f32>,
}

struct Raw {
    info: FieldInfo,
    grid: Result<LatLonGrid, GridProblem>,
    /// Decoded values when asked for.
    values: Option<Result<Decoded, String>>,
}

/// Which messages to decode.
#[derive(Clone, Copy, PartialEq, Eq)]
enum DecodeWhat {
    All,
    Needed,
}

/// What a file holds: its edition, centre and messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Inventory {
    pub path: String,
    pub edition: u8,
    pub centre: String,
    pub fields: Vec<FieldInfo>,
    /// For each valid time with pressure-level fields, what is usable and
    /// what is missing for planning.
    pub products: Vec<ProductCheck>,
    /// Why the file cannot be planned on as it is, one line, if it cannot.
    pub refusal: Option<String>,
}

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

/// Reads a file's inventory, decoding every message to report which decode.
pub fn inventory(path: &Path) -> Result<Inventory, GribError> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    inventory_bytes(&name, &bytes)
}

/// [`inventory`] of bytes in memory; `name` names them in errors.
pub fn inventory_bytes(name: &str, bytes: &[u8]) -> Result<Inventory, GribError> {
    let (centre, raws) = read_messages(name, bytes, DecodeWhat::All)?;
    let fields: Vec<FieldInfo> = raws.iter().map(|r| r.info.clone()).collect();
    let products = check_products(raws.iter().map(|r| &r.info));
    let refusal = match assemble(&[name.to_string()], raws) {
        Ok(_) => None,
        Err(e) => Some(e.to_string()),
    };
    Ok(Inventory {
        path: name.to_string(),
        edition: 2,
        centre,
        fields,
        products,
        refusal,
    })
}

fn check_products<'a>(infos: impl Iterator<Item = &'a FieldInfo>) -> Vec<ProductCheck> {
    let mut by_time: BTreeMap<DateTime<Utc>, BTreeSet<Need>> = BTreeMap::new();
    for info in infos {
        if let (Some(need), Some(vt)) = (info.need, info.valid_time) {
            by_time.entry(vt).or_default().insert(need);
        }
    }
    by_time
        .into_iter()
        .filter(|(_, needs)| needs.iter().any(|n| matches!(n, Need::Level(..))))
        .map(|(vt, needs)| completeness(vt, &needs))
        .collect()
}

fn completeness(valid_time: DateTime<Utc>, needs: &BTreeSet<Need>) -> ProductCheck {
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

fn read_bytes(path: &Path) -> Result<Vec<u8>, GribError> {
    std::fs::read(path).map_err(|e| GribError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Checks the message structure of the bytes (magic, edition, lengths,
/// sections, end marker) and returns the GRIB2 messages' spans.
fn frame_messages(name: &str, bytes: &[u8]) -> Result<Vec<(usize, usize)>, GribError> {
    let corrupt = |detail: String| GribError::Corrupt {
        path: name.to_string(),
        detail,
    };
    let find = |from: usize| {
        bytes
            .get(from..)
            .and_then(|b| b.windows(4).position(|w| w == b"GRIB"))
            .map(|p| p + from)
    };
    // A message starts with "GRIB", two reserved bytes, the discipline and
    // the edition (1 or 2); "GRIB" anywhere else (in a text file, say) is
    // not one.
    let mut first = None;
    let mut from = 0;
    while let Some(p) = find(from) {
        if matches!(bytes.get(p + 7), Some(1 | 2)) {
            first = Some(p);
            break;
        }
        from = p + 1;
    }
    let Some(first) = first else {
        return Err(GribError::NotGrib {
            path: name.to_string(),
            len: bytes.len(),
        });
    };
    let mut spans = Vec::new();
    let mut pos = first;
    while let Some(start) = find(pos) {
        let n = spans.len() + 1;
        let Some(&edition) = bytes.get(start + 7) else {
            if spans.is_empty() {
                return Err(corrupt(format!("the file ends inside message {n}, at byte {start}")));
            }
            break;
        };
        match edition {
            2 => {}
            1 => {
                return Err(GribError::Edition1 { path: name.to_string() });
            }
            // "GRIB" inside trailing bytes that are not a message.
            _ => break,
        }
        let Some(len_bytes) = bytes.get(start + 8..start + 16) else {
            return Err(corrupt(format!("the file ends inside message {n}, at byte {start}")));
        };
        let mut b = [0u8; 8];
        b.copy_from_slice(len_bytes);
        let total = u64::from_be_bytes(b);
        let remain = (bytes.len() - start) as u64;
        if total > remain {
            return Err(corrupt(format!(
                "message {n} at byte {start} declares {total} bytes but only {remain} remain (truncated file?)"
            )));
        }
        let total = total as usize;
        let end = start + total;
        if total < 16 + 4 || &bytes[end - 4..end] != b"7777" {
            return Err(corrupt(format!(
                "message {n} at byte {start} does not end with 7777 after its declared {total} bytes"
            )));
        }
        // Walk the sections.
        let mut s = start + 16;
        let mut last = 0u8;
        while s < end - 4 {
            let Some(h) = bytes.get(s..s + 5) else {
                return Err(corrupt(format!(
                    "message {n}: section header at byte {s} runs past the message end"
                )));
            };
            let len = u32::from_be_bytes([h[0], h[1], h[2], h[3]]) as usize;
            let num = h[4];
            if len < 5 || s + len > end - 4 {
                return Err(corrupt(format!(
                    "message {n}: section {num} at byte {s} declares {len} bytes, past the message end at byte {end}"
                )));
            }
            if !(1..=7).contains(&num) {
                return Err(corrupt(format!(
                    "message {n}: byte {s} holds section number {num}, expected 1..7"
                )));
            }
            if last == 0 && num != 1 {
                return Err(corrupt(format!("message {n}: the first section is {num}, expected 1")));
            }
            last = num;
            s += len;
        }
        if last != 7 {
            return Err(corrupt(format!(
                "message {n}: it ends after section {last}, expected section 7"
            )));
        }
        spans.push((start, end));
        pos = end;
    }
    Ok(spans)
}

/// Reads every message of the bytes; decodes those `what` asks for.
fn read_messages(name: &str, bytes: &[u8], what: DecodeWhat) -> Result<(String, Vec<Raw>), GribError> {
    let spans = frame_messages(name, bytes)?;
    // Hand the crate the messages alone (without any bytes around them).
    let contiguous = spans.first().map(|s| s.0) == Some(0)
        && spans.last().map(|s| s.1) == Some(bytes.len())
        && spans.windows(2).all(|w| w[0].1 == w[1].0);
    let owned: Vec<u8>;
    let data: &[u8] = if contiguous {
        bytes
    } else {
        owned = spans.iter().flat_map(|&(a, b)| bytes[a..b].iter().copied()).collect();
        &owned
    };
    let at = std::cell::Cell::new((0usize, 0usize));
    let result = catch_unwind(AssertUnwindSafe(|| read_messages_inner(name, data, what, &at)));
    match result {
        Ok(r) => r,
        Err(_) => {
            let (m, s) = at.get();
            Err(GribError::Corrupt {
                path: name.to_string(),
                detail: format!("the GRIB2 reader failed on malformed data in message {m}.{s}"),
            })
        }
    }
}

fn crate_err(e: impl std::fmt::Display) -> String {
    one_line(&e.to_string())
}

/// Collapses any run of whitespace (the crate prints some errors over
/// several lines) into one space.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn read_messages_inner(
    name: &str,
    data: &[u8],
    what: DecodeWhat,
    at: &std::cell::Cell<(usize, usize)>,
) -> Result<(String, Vec<Raw>), GribError> {
    let corrupt = |detail: String| GribError::Corrupt {
        path: name.to_string(),
        detail,
    };
    let g = grib::from_bytes(data).map_err(|e| corrupt(crate_err(e)))?;
    let mut centre = String::new();
    let mut raws = Vec::new();
    for (index, sub) in g.iter() {
        at.set(index);
        let discipline = sub.indicator().discipline;
        let ident = sub.identification();
        if centre.is_empty() {
            centre = centre_name(ident.centre_id());
        }
        let rt = ident.ref_time_unchecked();
        let reference_time = Utc
            .with_ymd_and_hms(
                i32::from(rt.year),
                u32::from(rt.month),
                u32::from(rt.day),
                u32::from(rt.hour),
                u32::from(rt.minute),
                u32::from(rt.second),
            )
            .single();
        let pd = sub.prod_def();
        let category = pd.parameter_category();
        let number = pd.parameter_number();
        let tmpl = pd.prod_tmpl_num();
        let surfaces = pd.fixed_surfaces();
        let (surface_type, surface_value) = match &surfaces {
            Some((first, _)) => (Some(first.surface_type), first.value()),
            None => (None, f64::NAN),
        };
        let step = pd.forecast_time().and_then(|ft| {
            let unit = match ft.unit {
                Code::Name(u) => u8::from(u),
                Code::Num(n) => n,
            };
            step_duration(unit, ft.value)
        });
        let valid_time = match (reference_time, step) {
            (Some(r), Some(d)) => r.checked_add_signed(d),
            _ => None,
        };
        let need = classify(discipline, category, number, tmpl, surface_type, surface_value);
        let (short_name, parameter) = names(discipline, category, number);
        let level = level_text(surface_type, surface_value, surfaces.as_ref().map(|s| &s.0));
        let level_hpa = (surface_type == Some(100) && surface_value.is_finite()).then(|| surface_value / 100.0);
        let num_points = sub.grid_def().num_points() as usize;
        let grid = read_grid(&sub, num_points);
        let grid_text = match &grid {
            Ok((g, _)) => g.describe(),
            Err(GridProblem::NotLatLon(n, what)) => format!("{what} (template 3.{n}): not supported"),
            Err(GridProblem::Bad(why)) => format!("unusable lat/lon grid: {why}"),
        };
        let packing = format!("5.{}", sub.repr_def().repr_tmpl_num());
        let want = match what {
            DecodeWhat::All => true,
            DecodeWhat::Needed => need.is_some() && grid.is_ok(),
        };
        let mut info = FieldInfo {
            message: index,
            discipline,
            category,
            number,
            short_name,
            parameter,
            level,
            level_hpa,
            reference_time,
            valid_time,
            grid: grid_text,
            packing,
            need,
            decoded: None,
        };
        let values = if want {
            // Geopotential (m2 s-2) is stored as geopotential height (gpm).
            let scale = if need.is_some() && (category, number) == (Some(3), Some(4)) {
                1.0 / G0
            } else {
                1.0
            };
            let r = decode(sub, num_points, &grid, scale);
            info.decoded = Some(r.as_ref().map(|_| ()).map_err(|e| e.clone()));
            // Values are kept only where a lat/lon grid places them.
            Some(r.and_then(|v| v.ok_or_else(|| "no lat/lon grid".to_string())))
        } else {
            None
        };
        raws.push(Raw {
            info,
            grid: grid.map(|(g, _)| g),
            values,
        });
    }
    if raws.is_empty() {
        return Err(corrupt("no GRIB2 message could be read".into()));
    }
    Ok((centre, raws))
}

fn step_duration(unit: u8, value: u32) -> Option<Duration> {
    let v = i64::from(value);
    match unit {
        0 => Some(Duration::minutes(v)),
        1 => Some(Duration::hours(v)),
        2 => Some(Duration::days(v)),
        10 => Some(Duration::hours(3 * v)),
        11 => Some(Duration::hours(6 * v)),
        12 => Some(Duration::hours(12 * v)),
        13 => Some(Duration::seconds(v)),
        _ => None,
    }
}

fn classify(
    discipline: u8,
    category: Option<u8>,
    number: Option<u8>,
    tmpl: u16,
    surface_type: Option<u8>,
    value: f64,
) -> Option<Need> {
    // Instantaneous analyses and forecasts, deterministic or ensemble member.
    if !matches!(tmpl, 0 | 1) {
        return None;
    }
    let (c, n, st) = (category?, number?, surface_type?);
    match (discipline, st) {
        (0, 100) => {
            if !(value.is_finite() && value > 0.0) {
                return None;
            }
            let pa = value.round() as i64;
            let var = match (c, n) {
                (0, 0) => Var::T,
                (1, 0) => Var::Q,
                (1, 1) => Var::Rh,
                (2, 2) => Var::U,
                (2, 3) => Var::V,
                (3, 4) | (3, 5) => Var::Gh,
                _ => return None,
            };
            Some(Need::Level(var, pa))
        }
        (0, 1) => match (c, n) {
            (3, 0) => Some(Need::SurfacePressure),
            (3, 4) | (3, 5) => Some(Need::SurfaceHeight),
            _ => None,
        },
        // Land surface products: model terrain height.
        (2, 1) if (c, n) == (0, 7) => Some(Need::SurfaceHeight),
        _ => None,
    }
}

fn names(discipline: u8, category: Option<u8>, number: Option<u8>) -> (String, String) {
    let (Some(c), Some(n)) = (category, number) else {
        return (
            format!("{discipline}.?.?"),
            "unknown (product template not supported)".into(),
        );
    };
    let short = match (discipline, c, n) {
        (0, 0, 0) => "t",
        (0, 1, 0) => "q",
        (0, 1, 1) => "r",
        (0, 2, 2) => "u",
        (0, 2, 3) => "v",
        (0, 2, 8) => "w",
        (0, 2, 10) => "absv",
        (0, 3, 0) => "sp",
        (0, 3, 1) => "prmsl",
        (0, 3, 4) => "z",
        (0, 3, 5) => "gh",
        (2, 0, 7) => "orog",
        _ => "",
    };
    let short = if short.is_empty() {
        format!("{discipline}.{c}.{n}")
    } else {
        short.to_string()
    };
    let long = CodeTable4_2::new(discipline, c).lookup(usize::from(n)).to_string();
    (short, one_line(&long))
}

fn level_text(surface_type: Option<u8>, value: f64, first: Option<&grib::FixedSurface>) -> String {
    match surface_type {
        None => "unknown level".into(),
        Some(100) => format!("{} hPa", fmt_hpa(value.round() as i64)),
        Some(1) => "surface".into(),
        Some(101) => "mean sea level".into(),
        Some(103) => format!("{} m above ground", trim_num(value)),
        Some(102) => format!("{} m above sea level", trim_num(value)),
        Some(t) => {
            let unit = first.and_then(|f| f.unit()).unwrap_or("");
            if value.is_finite() {
                format!("level type {t} = {} {unit}", trim_num(value))
                    .trim_end()
                    .to_string()
            } else {
                format!("level type {t}")
            }
        }
    }
}

fn centre_name(id: u16) -> String {
    let name = match id {
        7 => "NCEP",
        34 => "JMA",
        54 => "CMC",
        74 => "UK Met Office",
        78 => "DWD",
        85 => "Meteo-France",
        98 => "ECMWF",
        _ => "",
    };
    if name.is_empty() {
        format!("centre {id}")
    } else {
        format!("{name} (centre {id})")
    }
}

/// The raw-order to canonical-order map of a lat/lon grid.
type Order = Vec<usize>;

fn read_grid<R>(sub: &grib::SubMessage<'_, R>, num_points: usize) -> Result<(LatLonGrid, Order), GridProblem> {
    let gd = sub.grid_def();
    let num = gd.grid_tmpl_num();
    if num != 0 {
        return Err(GridProblem::NotLatLon(num, template_name(num)));
    }
    let t = match GridDefinitionTemplateValues::try_from(gd) {
        Ok(GridDefinitionTemplateValues::Template0(t)) => t,
        Ok(_) => return Err(GridProblem::NotLatLon(num, template_name(num))),
        Err(e) => return Err(GridProblem::Bad(crate_err(e))),
    };
    let ll = &t.lat_lon;
    let g = &ll.grid;
    let (ni, nj) = (g.ni as usize, g.nj as usize);
    if ni < 2 || nj < 2 {
        return Err(GridProblem::Bad(format!("{ni} x {nj} points, expected at least 2 x 2")));
    }
    if ni.checked_mul(nj) != Some(num_points) || num_points > MAX_POINTS {
        return Err(GridProblem::Bad(format!(
            "{ni} x {nj} points but the grid declares {num_points} (at most {MAX_POINTS} supported)"
        )));
    }
    let unit = if g.initial_production_domain_basic_angle == 0 || g.initial_production_domain_basic_angle == u32::MAX {
        1e-6
    } else if g.basic_angle_subdivisions == 0 || g.basic_angle_subdivisions == u32::MAX {
        return Err(GridProblem::Bad("basic angle without subdivisions".into()));
    } else {
        f64::from(g.initial_production_domain_basic_angle) / f64::from(g.basic_angle_subdivisions)
    };
    let la1 = f64::from(g.first_point_lat) * unit;
    let la2 = f64::from(g.last_point_lat) * unit;
    let lo1 = f64::from(g.first_point_lon) * unit;
    let lo2 = f64::from(g.last_point_lon) * unit;
    if !(la1.abs() <= 90.0 + DEG_EPS && la2.abs() <= 90.0 + DEG_EPS) {
        return Err(GridProblem::Bad(format!("latitudes {la1} and {la2} outside -90..90")));
    }
    let mode = ll.scanning_mode;
    let east = mode.scans_positively_for_i();
    let mut span = if east {
        (lo2 - lo1).rem_euclid(360.0)
    } else {
        (lo1 - lo2).rem_euclid(360.0)
    };
    let inc = f64::from(ll.i_direction_inc) * unit;
    if span < DEG_EPS && ll.i_direction_inc != u32::MAX && inc > 0.0 {
        span = inc * (ni - 1) as f64;
    }
    let dlon = span / (ni - 1) as f64;
    let dlat = (la2 - la1).abs() / (nj - 1) as f64;
    if !(dlon > DEG_EPS && dlat > DEG_EPS) || span > 360.0 + DEG_EPS {
        return Err(GridProblem::Bad(format!(
            "first point ({la1}, {lo1}) and last point ({la2}, {lo2}) give no spacing for {ni} x {nj} points"
        )));
    }
    let north = la2 > la1;
    let lon_w = if east { lo1 } else { lo1 - span };
    let global = (ni as f64 * dlon - 360.0).abs() < 0.01 * dlon;
    let grid = LatLonGrid {
        ni,
        nj,
        lat_s: la1.min(la2),
        dlat,
        lon_w: normalize_lon(lon_w),
        dlon,
        global,
    };
    let ij = ll.ij().map_err(|e| GridProblem::Bad(crate_err(e)))?;
    let mut order = Vec::with_capacity(num_points);
    for (i, j) in ij {
        if i >= ni || j >= nj {
            return Err(GridProblem::Bad("scanning order outside the grid".into()));
        }
        let jj = if north { j } else { nj - 1 - j };
        let ii = if east { i } else { ni - 1 - i };
        order.push(jj * ni + ii);
    }
    if order.len() != num_points {
        return Err(GridProblem::Bad(
            "scanning order does not match the number of points".into(),
        ));
    }
    Ok((grid, order))
}

/// Decodes one message; `Ok(None)` when it decoded but has no usable grid.
fn decode<R: grib::Grib2Read>(
    sub: grib::SubMessage<'_, R>,
    num_points: usize,
    grid: &Result<(LatLonGrid, Order), GridProblem>,
    scale: f64,
) -> Result<Option<Decoded>, String> {
    if num_points > MAX_POINTS {
        return Err(format!(
            "{num_points} grid points, more than the {MAX_POINTS} supported"
        ));
    }
    let decoder = grib::Grib2SubmessageDecoder::from(sub).map_err(crate_err)?;
    let values = decoder.dispatch().map_err(crate_err)?;
    let (lo, hi) = values.size_hint();
    if hi != Some(lo) || lo != num_points {
        return Err(format!("the data hold {lo} values, the grid {num_points} points"));
    }
    let raw: Vec<f32> = values.collect();
    if raw.len() != num_points {
        return Err(format!("decoded {} values for {num_points} grid points", raw.len()));
    }
    let Ok((g, order)) = grid else {
        return Ok(None);
    };
    let mut values = vec![f32::NAN; num_points];
    for (k, &dst) in order.iter().enumerate() {
        let v = raw[k];
        values[dst] = if scale == 1.0 { v } else { (f64::from(v) * scale) as f32 };
    }
    Ok(Some(Decoded {
        grid: g.clone(),
        values,
    }))
}

/// A decoded field on one of the source's grids.
struct Field {
    grid: usize,
    values: Vec<f32>,
}

enum Humidity {
    Rh(Field),
    Q(Field),
}

struct Level {
    p_hpa: f64,
    gh: Field,
    t: Field,
    hum: Humidity,
    u: Field,
    v: Field,
}

struct Product {
    /// Usable levels, bottom up (pressure decreasing).
    levels: Vec<Level>,
    ps: Option<Field>,
    zs: Option<Field>,
}

/// Forecast products read from GRIB2 files.
pub struct GribSource {
    files: Vec<String>,
    centre: String,
    reference_time: Option<DateTime<Utc>>,
    times: Vec<DateTime<Utc>>,
    products: Vec<Product>,
    grids: Vec<LatLonGrid>,
}

impl std::fmt::Debug for GribSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GribSource")
            .field("files", &self.files)
            .field("centre", &self.centre)
            .field("valid_times", &self.times)
            .field("grids", &self.grids)
            .finish_non_exhaustive()
    }
}

/// A geographic box: (lat_min, lat_max, lon_min, lon_max), degrees.
pub type Bounds = (f64, f64, f64, f64);

impl GribSource {
    /// Opens one or several GRIB2 files: every message with a valid time
    /// joins the product of that time. Refuses a file that is not GRIB2, is
    /// corrupt, holds needed fields on a grid other than regular lat/lon, or
    /// a product lacking a required field.
    pub fn open(paths: &[PathBuf]) -> Result<GribSource, GribError> {
        GribSource::open_region(paths, None)
    }

    /// As [`GribSource::open`], keeping only the part of each grid that
    /// covers `region` (with a grid point to spare): a global 0.25 degree
    /// product then costs memory for the mission's box alone. Refuses a
    /// product whose grid does not cover the region.
    pub fn open_region(paths: &[PathBuf], region: Option<Bounds>) -> Result<GribSource, GribError> {
        if paths.is_empty() {
            return Err(GribError::Missing {
                path: "weather.files".into(),
                detail: "no GRIB2 file given".into(),
            });
        }
        let mut raws = Vec::new();
        let mut names = Vec::new();
        let mut centre = String::new();
        for p in paths {
            let name = p.display().to_string();
            let bytes = read_bytes(p)?;
            let (c, r) = read_messages(&name, &bytes, DecodeWhat::Needed)?;
            if centre.is_empty() {
                centre = c;
            }
            raws.extend(r.into_iter().map(|raw| (name.clone(), raw)));
            names.push(name);
        }
        let mut src = assemble_named(&names, raws, region)?;
        src.centre = centre;
        Ok(src)
    }

    /// Opens GRIB2 bytes held in memory (for tests and fuzzing).
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<GribSource, GribError> {
        let (centre, raws) = read_messages(name, bytes, DecodeWhat::Needed)?;
        let mut src = assemble(&[name.to_string()], raws)?;
        src.centre = centre;
        Ok(src)
    }

    /// Checks that every product's grid covers the box; the error gives the
    /// file's box and the mission's.
    pub fn covers(&self, lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> Result<(), GribError> {
        for g in &self.grids {
            if !g.covers(lat_min, lat_max, lon_min, lon_max) {
                return Err(GribError::NotCovered {
                    path: self.files.join(", "),
                    file_box: g.box_text(),
                    mission_box: box_text(lat_min, lat_max, lon_min, lon_max),
                });
            }
        }
        Ok(())
    }

    /// The files the products come from.
    pub fn files(&self) -> &[String] {
        &self.files
    }

    /// Pressure levels (hPa, bottom up) of a product.
    pub fn levels_hpa(&self, product: usize) -> Vec<f64> {
        self.products
            .get(product)
            .map(|p| p.levels.iter().map(|l| l.p_hpa).collect())
            .unwrap_or_default()
    }

    /// The grids the fields lie on.
    pub fn grids(&self) -> &[LatLonGrid] {
        &self.grids
    }
}

fn assemble(names: &[String], raws: Vec<Raw>) -> Result<GribSource, GribError> {
    let name = names.join(", ");
    assemble_named(names, raws.into_iter().map(|r| (name.clone(), r)).collect(), None)
}

fn assemble_named(names: &[String], raws: Vec<(String, Raw)>, region: Option<Bounds>) -> Result<GribSource, GribError> {
    let all = names.join(", ");
    // First: refuse needed fields the source cannot place or decode.
    // (valid time, quantity) -> (reference time, field)
    type Pool = BTreeMap<(DateTime<Utc>, Need), (Option<DateTime<Utc>>, Decoded)>;
    let mut pool = Pool::new();
    let mut refs = BTreeSet::new();
    for (file, raw) in raws {
        let Some(need) = raw.info.need else { continue };
        let field = format!("{} at {}", raw.info.short_name, raw.info.level);
        let message = raw.info.message_text();
        match &raw.grid {
            Err(GridProblem::NotLatLon(n, what)) => {
                return Err(GribError::UnsupportedGrid {
                    path: file,
                    field,
                    message,
                    template: *n,
                    grid: what.to_string(),
                });
            }
            Err(GridProblem::Bad(why)) => {
                return Err(GribError::BadField {
                    path: file,
                    field,
                    message,
                    detail: format!("unusable grid: {why}"),
                });
            }
            Ok(_) => {}
        }
        let Some(vt) = raw.info.valid_time else {
            return Err(GribError::BadField {
                path: file,
                field,
                message,
                detail: "no valid time (reference time or forecast step unreadable)".into(),
            });
        };
        let decoded = match raw.values {
            Some(Ok(d)) => d,
            Some(Err(why)) => {
                return Err(GribError::Corrupt {
                    path: file,
                    detail: format!("{field} (message {message}) cannot be decoded: {why}"),
                });
            }
            None => continue,
        };
        if let Some(r) = raw.info.reference_time {
            refs.insert(r);
        }
        let key = (vt, need);
        // Duplicates: the latest reference time wins, else the first seen.
        let replace = match pool.get(&key) {
            None => true,
            Some((r, _)) => raw.info.reference_time > *r,
        };
        if replace {
            pool.insert(key, (raw.info.reference_time, decoded));
        }
    }
    // Products: valid times with pressure-level fields.
    let mut by_time: BTreeMap<DateTime<Utc>, BTreeMap<Need, Decoded>> = BTreeMap::new();
    for ((vt, need), (_, d)) in pool {
        by_time.entry(vt).or_default().insert(need, d);
    }
    by_time.retain(|_, m| m.keys().any(|n| matches!(n, Need::Level(..))));
    if by_time.is_empty() {
        return Err(GribError::Missing {
            path: all,
            detail: "no temperature, humidity, wind or geopotential height on pressure levels (expected gh, t, r or q, u and v on isobaric surfaces)".into(),
        });
    }
    let mut grids: Vec<LatLonGrid> = Vec::new();
    let mut times = Vec::new();
    let mut products = Vec::new();
    for (vt, mut fields) in by_time {
        if let Some((la0, la1, lo0, lo1)) = region {
            for d in fields.values() {
                if !d.grid.covers(la0, la1, lo0, lo1) {
                    return Err(GribError::NotCovered {
                        path: all,
                        file_box: d.grid.box_text(),
                        mission_box: box_text(la0, la1, lo0, lo1),
                    });
                }
            }
        }
        let needs: BTreeSet<Need> = fields.keys().copied().collect();
        let check = completeness(vt, &needs);
        if !check.plannable() {
            return Err(GribError::Missing {
                path: all,
                detail: format!(
                    "valid {}: missing {}; planning needs gh, t, r (or q), u and v together on at least 2 pressure levels{}",
                    vt.to_rfc3339_opts(SecondsFormat::Secs, true),
                    check.missing_text(),
                    if check.usable_hpa.is_empty() {
                        String::new()
                    } else {
                        format!(
                            " (complete only at {} hPa)",
                            check
                                .usable_hpa
                                .iter()
                                .map(|h| trim_num(*h))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    }
                ),
            });
        }
        let mut field = |d: Decoded| -> Field {
            let (g, values) = match region {
                Some((la0, la1, lo0, lo1)) => {
                    let (cg, index) = d.grid.crop(la0, la1, lo0, lo1);
                    let v = index.iter().map(|&i| d.values[i]).collect();
                    (cg, v)
                }
                None => (d.grid.clone(), d.values),
            };
            let k = match grids.iter().position(|x| *x == g) {
                Some(k) => k,
                None => {
                    grids.push(g);
                    grids.len() - 1
                }
            };
            Field { grid: k, values }
        };
        let mut levels = Vec::new();
        for &p_hpa in &check.usable_hpa {
            let pa = (p_hpa * 100.0).round() as i64;
            let mut take = |v: Var| fields.remove(&Need::Level(v, pa));
            let (Some(gh), Some(t), Some(u), Some(v)) = (take(Var::Gh), take(Var::T), take(Var::U), take(Var::V))
            else {
                continue;
            };
            let (rh, q) = (take(Var::Rh), take(Var::Q));
            let hum = match (rh, q) {
                (Some(rh), _) => Humidity::Rh(field(rh)),
                (None, Some(q)) => Humidity::Q(field(q)),
                (None, None) => continue,
            };
            levels.push(Level {
                p_hpa,
                gh: field(gh),
                t: field(t),
                hum,
                u: field(u),
                v: field(v),
            });
        }
        let ps = fields.remove(&Need::SurfacePressure).map(&mut field);
        let zs = fields.remove(&Need::SurfaceHeight).map(&mut field);
        times.push(vt);
        products.push(Product { levels, ps, zs });
    }
    Ok(GribSource {
        files: names.to_vec(),
        centre: String::new(),
        reference_time: refs.iter().next_back().copied(),
        times,
        products,
        grids,
    })
}

/// Relative humidity (%) from specific humidity (kg/kg), temperature (K)
/// and pressure (hPa), over water (Bolton 1980), clamped to 0..100.
pub fn rh_from_q(q: f64, t_k: f64, p_hpa: f64) -> f64 {
    let e = q * p_hpa / (0.622 + 0.378 * q);
    let tc = t_k - crate::meteo::T0_K;
    let es = 6.112 * (17.67 * tc / (tc + 243.5)).exp();
    (100.0 * e / es).clamp(0.0, 100.0)
}

impl WeatherSource for GribSource {
    fn info(&self) -> SourceInfo {
        SourceInfo {
            kind: "grib2".into(),
            description: format!("{} from {}", self.centre, self.files.join(", ")),
            reference_time: self.reference_time,
        }
    }

    fn valid_times(&self) -> &[DateTime<Utc>] {
        &self.times
    }

    fn column(&self, product: usize, lat: f64, lon: f64) -> Column {
        let Some(p) = self.products.get(product.min(self.products.len().saturating_sub(1))) else {
            return Column::default();
        };
        let weights: Vec<Option<[(usize, f64); 4]>> = self.grids.iter().map(|g| g.weights(lat, lon)).collect();
        let sample = |f: &Field| -> f64 {
            match weights.get(f.grid).copied().flatten() {
                None => f64::NAN,
                Some(w) => {
                    let mut s = 0.0;
                    for (i, wt) in w {
                        let v = f.values.get(i).copied().map(f64::from).unwrap_or(f64::NAN);
                        // A missing point with no weight does not count.
                        if wt != 0.0 {
                            s += wt * v;
                        }
                    }
                    s
                }
            }
        };
        let ps_hpa = p.ps.as_ref().map(|f| sample(f) / 100.0).filter(|x| x.is_finite());
        let zs = p.zs.as_ref().map(sample).filter(|x| x.is_finite());
        let mut all = Vec::with_capacity(p.levels.len());
        for l in &p.levels {
            let gh = sample(&l.gh);
            let t_k = sample(&l.t);
            let rh = match &l.hum {
                Humidity::Rh(f) => sample(f),
                Humidity::Q(f) => rh_from_q(sample(f), t_k, l.p_hpa),
            };
            let lv = LevelValues {
                p_hpa: l.p_hpa,
                gh_m: gh,
                t_k,
                rh_pct: rh,
                u_ms: sample(&l.u),
                v_ms: sample(&l.v),
            };
            all.push(lv);
        }
        let surface_m = zs.or_else(|| ps_hpa.and_then(|ps| height_of_pressure(&all, ps)));
        let levels = all
            .into_iter()
            .filter(|lv| {
                [lv.gh_m, lv.t_k, lv.rh_pct, lv.u_ms, lv.v_ms]
                    .iter()
                    .all(|x| x.is_finite())
                    && ps_hpa.is_none_or(|ps| lv.p_hpa <= ps)
                    && zs.is_none_or(|z| lv.gh_m >= z)
            })
            .collect();
        Column { levels, surface_m }
    }
}

/// Height (gpm) of the pressure `p_hpa`, interpolated in log-pressure
/// between the levels around it (their values below the ground being the
/// model's extrapolation); `None` outside the levels.
fn height_of_pressure(levels: &[LevelValues], p_hpa: f64) -> Option<f64> {
    levels.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        if a.p_hpa >= p_hpa && p_hpa >= b.p_hpa && a.gh_m.is_finite() && b.gh_m.is_finite() && a.p_hpa > b.p_hpa {
            let x = (a.p_hpa / p_hpa).ln() / (a.p_hpa / b.p_hpa).ln();
            Some(a.gh_m + (b.gh_m - a.gh_m) * x)
        } else {
            None
        }
    })
}

/// A field the planner reads, decoded, south to north and west to east.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedField {
    pub info: FieldInfo,
    pub grid: LatLonGrid,
    pub values: Vec<f32>,
}

/// Decodes the fields of a file the planner would read (those on a lat/lon
/// grid), whether or not they make a complete product.
pub fn read_fields(path: &Path) -> Result<Vec<DecodedField>, GribError> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    let (_, raws) = read_messages(&name, &bytes, DecodeWhat::Needed)?;
    let mut out = Vec::new();
    for raw in raws {
        if let Some(Ok(d)) = raw.values {
            out.push(DecodedField {
                info: raw.info,
                grid: d.grid,
                values: d.values,
            });
        }
    }
    Ok(out)
}

/// The values of one pressure level at one grid point (None where absent).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointLevel {
    pub level_hpa: f64,
    pub gh_m: Option<f64>,
    pub t_k: Option<f64>,
    pub rh_pct: Option<f64>,
    pub u_ms: Option<f64>,
    pub v_ms: Option<f64>,
}

/// gh, t, r, u, v at the grid point nearest a location, on every level.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointValues {
    /// The grid point's coordinates.
    pub lat: f64,
    pub lon: f64,
    pub valid_time: Option<String>,
    /// Bottom up (pressure decreasing).
    pub levels: Vec<PointLevel>,
}

/// The values of gh, t, r, u and v on every pressure level at the grid point
/// nearest (lat, lon), for the file's first valid time; no interpolation.
/// RH comes from r, or from q where the file has no r at that level.
pub fn point_values(path: &Path, lat: f64, lon: f64) -> Result<PointValues, GribError> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    point_values_bytes(&name, &bytes, lat, lon)
}

/// [`point_values`] of bytes in memory.
pub fn point_values_bytes(name: &str, bytes: &[u8], lat: f64, lon: f64) -> Result<PointValues, GribError> {
    let (_, raws) = read_messages(name, bytes, DecodeWhat::Needed)?;
    let first_time = raws
        .iter()
        .filter(|r| matches!(r.info.need, Some(Need::Level(..))))
        .filter_map(|r| r.info.valid_time)
        .min();
    let mut at: BTreeMap<(i64, Var), f64> = BTreeMap::new();
    let mut point: Option<(f64, f64)> = None;
    let mut any_level = false;
    for raw in &raws {
        let Some(Need::Level(var, pa)) = raw.info.need else {
            continue;
        };
        if raw.info.valid_time != first_time {
            continue;
        }
        any_level = true;
        let field = format!("{} at {}", raw.info.short_name, raw.info.level);
        let message = raw.info.message_text();
        if let Err(GridProblem::NotLatLon(n, what)) = &raw.grid {
            return Err(GribError::UnsupportedGrid {
                path: name.to_string(),
                field,
                message,
                template: *n,
                grid: what.to_string(),
            });
        }
        let Some(Ok(d)) = &raw.values else {
            continue;
        };
        let Some((idx, la, lo)) = d.grid.nearest(lat, lon) else {
            return Err(GribError::PointOutside {
                path: name.to_string(),
                file_box: d.grid.box_text(),
                lat,
                lon,
            });
        };
        point.get_or_insert((la, lo));
        if let Some(v) = d.values.get(idx).copied().map(f64::from).filter(|v| v.is_finite()) {
            at.insert((pa, var), v);
        }
    }
    if !any_level {
        return Err(GribError::Missing {
            path: name.to_string(),
            detail: "no gh, t, r, q, u or v on pressure levels".into(),
        });
    }
    let (la, lo) = point.unwrap_or((lat, lon));
    let pas: BTreeSet<i64> = at.keys().map(|k| k.0).collect();
    let levels = pas
        .iter()
        .rev()
        .map(|&pa| {
            let get = |v: Var| at.get(&(pa, v)).copied();
            let p_hpa = pa as f64 / 100.0;
            let rh = get(Var::Rh).or_else(|| match (get(Var::Q), get(Var::T)) {
                (Some(q), Some(t)) => Some(rh_from_q(q, t, p_hpa)),
                _ => None,
            });
            PointLevel {
                level_hpa: p_hpa,
                gh_m: get(Var::Gh),
                t_k: get(Var::T),
                rh_pct: rh,
                u_ms: get(Var::U),
                v_ms: get(Var::V),
            }
        })
        .collect();
    Ok(PointValues {
        lat: la,
        lon: lo,
        valid_time: first_time.map(|t| t.to_rfc3339_opts(SecondsFormat::Secs, true)),
        levels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn regional(lon_w: f64, ni: usize) -> LatLonGrid {
        LatLonGrid {
            ni,
            nj: 11,
            lat_s: 30.0,
            dlat: 1.0,
            lon_w,
            dlon: 1.0,
            global: false,
        }
    }

    #[test]
    fn a_grid_across_the_date_line_covers_boxes_in_either_convention() {
        // 170E .. 170W.
        let g = regional(170.0, 21);
        assert!(g.covers(35.0, 38.0, 175.0, 185.0));
        assert!(g.covers(35.0, 38.0, -185.0, -175.0));
        assert!(g.covers(30.0, 40.0, 170.0, 190.0));
        assert!(!g.covers(35.0, 38.0, 165.0, 175.0));
        assert!(!g.covers(35.0, 38.0, 175.0, 195.0));
        assert!(!g.covers(29.0, 38.0, 175.0, 185.0));
        // 180.5E = 179.5W lies between columns 10 and 11.
        for lon in [180.5, -179.5] {
            let w = g.weights(35.5, lon).expect("inside");
            let cols: Vec<usize> = w.iter().map(|(i, _)| i % g.ni).collect();
            assert_eq!(cols, vec![10, 11, 10, 11]);
            assert!(w.iter().all(|(_, x)| (x - 0.25).abs() < 1e-12));
        }
        assert_eq!(g.weights(35.0, 191.0), None);
        assert_eq!(g.weights(35.0, 169.0), None);
        assert_eq!(g.weights(41.0, 175.0), None);
        assert_eq!(g.box_text(), "30.00..40.00N, 170.00..190.00E");
    }

    #[test]
    fn a_grid_across_the_prime_meridian() {
        // 10W .. 10E.
        let g = regional(-10.0, 21);
        assert!(g.covers(31.0, 39.0, -5.0, 5.0));
        assert!(g.covers(31.0, 39.0, 355.0, 365.0));
        assert!(!g.covers(31.0, 39.0, 5.0, 15.0));
        let (idx, lat, lon) = g.nearest(33.2, 359.6).expect("inside");
        assert_eq!((lat, lon), (33.0, 0.0));
        assert_eq!(idx, 3 * 21 + 10);
        // An exact grid point has all the weight.
        let w = g.weights(33.0, 0.0).expect("inside");
        let full: Vec<_> = w.iter().filter(|(_, x)| *x > 0.0).collect();
        assert_eq!(full, vec![&(3 * 21 + 10, 1.0)]);
    }

    #[test]
    fn a_global_grid_wraps_and_crops_across_the_meridian() {
        let g = LatLonGrid {
            ni: 144,
            nj: 73,
            lat_s: -90.0,
            dlat: 2.5,
            lon_w: 0.0,
            dlon: 2.5,
            global: true,
        };
        assert!(g.covers(-90.0, 90.0, -180.0, 180.0));
        let w = g.weights(0.0, 358.75).expect("wraps");
        let cols: Vec<usize> = w.iter().map(|(i, _)| i % g.ni).collect();
        assert_eq!(cols, vec![143, 0, 143, 0]);
        let (c, index) = g.crop(20.0, 40.0, -10.0, 10.0);
        assert!(!c.global);
        assert!(c.covers(20.0, 40.0, -10.0, 10.0));
        assert!(!c.covers(20.0, 40.0, 20.0, 30.0));
        assert_eq!(index.len(), c.ni * c.nj);
        // Each cropped point is the original point at the same place.
        for k in [0, 5, index.len() - 1] {
            let (j, i) = (k / c.ni, k % c.ni);
            let (la, lo) = (c.lat_s + j as f64 * c.dlat, c.lon_w + i as f64 * c.dlon);
            let (oj, oi) = (index[k] / g.ni, index[k] % g.ni);
            assert!((g.lat_s + oj as f64 * g.dlat - la).abs() < 1e-9);
            let olo = g.lon_w + oi as f64 * g.dlon;
            assert!(((olo - lo).rem_euclid(360.0)).min((lo - olo).rem_euclid(360.0)) < 1e-9);
        }
    }

    #[test]
    fn rh_from_specific_humidity() {
        // Saturation at 20 C and 1000 hPa.
        let es = 6.112 * (17.67 * 20.0f64 / (20.0 + 243.5)).exp();
        let qs = 0.622 * es / (1000.0 - 0.378 * es);
        assert!((rh_from_q(qs, 293.15, 1000.0) - 100.0).abs() < 1e-9);
        assert!((rh_from_q(qs / 2.0, 293.15, 1000.0) - 50.0).abs() < 0.5);
        assert_eq!(rh_from_q(0.0, 250.0, 500.0), 0.0);
        assert_eq!(rh_from_q(0.5, 250.0, 500.0), 100.0);
    }

    #[test]
    fn framing_refuses_text_and_broken_messages() {
        let e = frame_messages("a.txt", b"this mentions GRIB files but is text").unwrap_err();
        assert!(matches!(e, GribError::NotGrib { .. }), "{e}");
        let mut m = b"GRIB\xff\xff\x00\x02".to_vec();
        m.extend_from_slice(&25u64.to_be_bytes());
        m.extend_from_slice(b"\x00\x00\x00\x05\x01");
        m.extend_from_slice(b"7777");
        let e = frame_messages("m", &m).unwrap_err().to_string();
        assert!(e.contains("ends after section 1"), "{e}");
        let e = frame_messages("m", &m[..20]).unwrap_err().to_string();
        assert!(e.contains("declares 25 bytes but only 20 remain"), "{e}");
        let mut g1 = b"GRIB\x00\x00\x1c\x01".to_vec();
        g1.extend_from_slice(&[0; 20]);
        assert!(matches!(frame_messages("x.grib", &g1), Err(GribError::Edition1 { .. })));
    }
}
