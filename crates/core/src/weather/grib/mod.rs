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
//! Grids are regular latitude/longitude (template 3.0), in any scanning
//! order; longitudes may run 0..360 or -180..180 and a regional grid may
//! cross the date line or the prime meridian. Such values are stored south to
//! north and west to east. Rotated latitude/longitude (3.1), Mercator (3.10),
//! polar stereographic (3.20), Lambert conformal (3.30) and regular Gaussian
//! (3.40) grids are read natively (`projected`, docs/grib.md): values are
//! kept in the file's numbering, sampled bilinearly in the grid's own plane,
//! and grid-relative winds are turned east/north. [`WeatherSource::column`]
//! interpolates bilinearly to any point. Levels below the ground (pressure above the
//! surface pressure, or height below the surface height) are left out of
//! columns, and `Column::surface_m` is set, so that an altitude below the
//! ground is refused by `Column::at_altitude`: from the file's surface height
//! (orography or surface geopotential) when it has one, else from its
//! surface pressure, placed on the levels' heights in log-pressure.
//!
//! No input panics: the bytes are checked message by message before the
//! crate sees them, and a panic inside the crate is caught and reported as a
//! corrupt file.
//!
//! The module's parts, in the order the bytes flow through them:
//!
//! - `message`: framing (the sections of every message, checked before
//!   the crate sees them), what each submessage is (parameter, level, valid
//!   time) and its decoding;
//! - `packing`: section 5 as the crate is handed it (5.1 = 1 read as 0);
//! - `check`: every size a submessage declares, checked against its bytes,
//!   and the budget of a whole file, before anything is decoded;
//! - `grid`: the regular latitude/longitude grid: its geometry, coverage
//!   of a box, bilinear weights and cropping;
//! - `projected`: the projected, rotated and Gaussian grids (the same
//!   operations in the grid's plane) and the turning of grid-relative winds;
//! - `geometry`: either grid behind one interface, and section 3 read into
//!   it;
//! - `source`: [`GribSource`], the products assembled from the decoded
//!   fields, and their columns;
//! - `inventory`: what `wxplan inspect` prints: every field, each valid
//!   time's completeness for planning, and the values at a grid point.

mod check;
mod geometry;
mod grid;
mod inventory;
mod message;
mod packing;
mod product;
mod projected;
mod source;

pub use crate::meteo::rh_from_q;
pub use check::{MAX_FILE_POINTS, MAX_KEPT_BYTES};
pub use geometry::SourceGrid;
pub use grid::LatLonGrid;
pub use inventory::{
    DecodedField, Inventory, PointLevel, PointValues, ProductCheck, inventory, inventory_bytes, point_values,
    point_values_bytes, read_fields,
};
pub use message::FieldInfo;
pub use projected::ProjGrid;
pub use source::GribSource;

/// Standard gravity (m s-2): geopotential / G0 = geopotential height (gpm).
pub const G0: f64 = 9.80665;

/// Most grid points one field may have (a 0.05 degree global grid has 26 M);
/// a corrupt header declaring more is refused before anything is allocated.
pub const MAX_POINTS: usize = 30_000_000;

/// A GRIB file that cannot be used, with the file and the reason, in one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GribError {
    #[error("{path}: cannot read the file: {message}")]
    Io { path: String, message: String },
    /// Not a regular file, or larger than a GRIB file may be.
    #[error(transparent)]
    Read(crate::files::read::ReadError),
    #[error("{path}: not a GRIB file (no GRIB message in its {len} bytes)")]
    NotGrib { path: String, len: usize },
    #[error(
        "{path}: GRIB edition 1 is not supported, expected GRIB2; convert it first, e.g. with ecCodes `grib_set -s edition=2 {path} out.grib2` or with CDO `cdo -f grb2 copy {path} out.grib2`"
    )]
    Edition1 { path: String },
    #[error("{path}: corrupt or truncated GRIB2 file: {detail}")]
    Corrupt { path: String, detail: String },
    /// More to decode or keep than one file may ask for.
    #[error("{path}: too much to decode: {detail}")]
    OverBudget { path: String, detail: String },
    #[error(
        "{path}: {field} (message {message}) is on a {grid} grid (template 3.{template}); wxplan reads regular and rotated latitude/longitude (3.0, 3.1), Mercator (3.10), polar stereographic (3.20), Lambert conformal (3.30) and regular Gaussian (3.40) grids: regrid the file to one first, e.g. with wgrib2 `-new_grid_winds earth -new_grid latlon LON0:NLON:DLON LAT0:NLAT:DLAT` or CDO `remapbil`"
    )]
    UnsupportedGrid {
        path: String,
        field: String,
        message: String,
        template: u16,
        grid: String,
    },
    #[error(
        "{path}: {field} (message {message}) is on a reduced grid (template 3.{template} with a number of points per row), which wxplan does not read: make it regular first, e.g. with CDO `setgridtype,regular` or wgrib2 `-new_grid`"
    )]
    ReducedGrid {
        path: String,
        field: String,
        message: String,
        template: u16,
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

impl GribError {
    /// A [`GribError::Corrupt`] of the file `path`.
    pub(crate) fn corrupt(path: &str, detail: String) -> GribError {
        GribError::Corrupt {
            path: path.to_string(),
            detail,
        }
    }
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

/// A pressure in Pa as hPa, without decimals when whole.
fn fmt_hpa(pa: i64) -> String {
    let hpa = pa as f64 / 100.0;
    if hpa.fract() == 0.0 {
        format!("{hpa:.0}")
    } else {
        format!("{hpa}")
    }
}

/// A number with at most 4 decimals, trailing zeros trimmed.
fn trim_num(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The crate's error in plain words, on one line: its decoding errors print
/// as Rust enums (`UnclassifiedError("inconsistent bitmap")`,
/// `LengthMismatch`), which say nothing to a reader of `inspect`.
fn crate_err(e: grib::GribError) -> String {
    use grib::{DecodeError, GribError as E};
    let text = match e {
        E::DecodeError(DecodeError::LengthMismatch) => {
            "the packed data are shorter or longer than section 5 declares".to_string()
        }
        E::DecodeError(DecodeError::NotSupported(what, 254)) if what.contains("6.0") => {
            "it reuses the bitmap of an earlier field (section 6 bitmap indicator 254), which is not supported".into()
        }
        E::DecodeError(DecodeError::NotSupported(what, n)) => format!("{what} value {n} is not supported"),
        E::DecodeError(DecodeError::UnclassifiedError(s)) if s == "inconsistent bitmap" => {
            "the bitmap (section 6) does not mark as many points present as section 5 declares packed values".into()
        }
        E::DecodeError(DecodeError::UnclassifiedError(s)) => s,
        E::DecodeError(other) => format!("the data cannot be decoded ({other:?})"),
        E::InternalDataError => "the sections of a submessage do not fit together".into(),
        E::NotSupported(s) => format!("not supported: {s}"),
        E::InvalidValueError(s) => format!("invalid value: {s}"),
        E::Unknown(s) => s,
        other => other.to_string(),
    };
    one_line(&text)
}

/// Collapses any run of whitespace (the crate prints some errors over
/// several lines) into one space.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
