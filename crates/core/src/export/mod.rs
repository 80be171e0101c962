//! Exports: a plan's waypoints (and its route, grid path and blocked
//! regions) in the formats ground stations and GIS tools load.
//!
//! - `qgc-plan`: QGroundControl's `.plan` JSON (mission, geofence, rally
//!   points), as its loader requires ([`qgc`]);
//! - `wpl`: the QGC WPL 110 text format MAVProxy and Mission Planner read
//!   ([`wpl`]);
//! - `geojson`: RFC 7946 ([`geojson`]);
//! - `kml`: OGC KML 2.2 ([`kml`]).
//!
//! Every export carries waypoints only as what an autopilot flies; the route
//! and the grid path go into the GIS formats for display. Altitudes are
//! metres above mean sea level (the altitude the plan flies each waypoint
//! at: the mission's altitude, or on flight levels the level of that part
//! of the plan; geopotential metres, within a few metres of AMSL at these
//! heights), or relative to home where the mission's `[export]` section
//! asks (`.plan` and WPL only; KML and GeoJSON always carry AMSL). The
//! times of arrival are the plan's: counted along the legs for a plan on
//! one frozen grid, the time-dependent graph's for a plan made on it.
//! `wxplan_link::items` turns a plan into the mission items an autopilot is
//! sent (the link crate knows the protocol's items; the core knows no link).

pub mod fence;
pub mod geojson;
pub mod kml;
pub mod qgc;
pub mod wpl;

use std::path::{Path, PathBuf};
use std::str::FromStr;

use chrono::{DateTime, Utc};

use crate::files::write;
use crate::grid::PlanningGrid;
use crate::route::waypoints::{self, Profile, WaypointOptions, Waypoints};
use crate::route::{self, Route};
use fence::Region;

pub use crate::mission::export::{AltitudeRef, ExportParams, Firmware};

/// An export format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    QgcPlan,
    Wpl,
    GeoJson,
    Kml,
}

impl Format {
    pub const ALL: [Format; 4] = [Format::QgcPlan, Format::Wpl, Format::GeoJson, Format::Kml];

    pub fn name(self) -> &'static str {
        match self {
            Format::QgcPlan => "qgc-plan",
            Format::Wpl => "wpl",
            Format::GeoJson => "geojson",
            Format::Kml => "kml",
        }
    }

    /// File extension.
    pub fn ext(self) -> &'static str {
        match self {
            Format::QgcPlan => "plan",
            Format::Wpl => "waypoints",
            Format::GeoJson => "geojson",
            Format::Kml => "kml",
        }
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        Format::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
            format!("unknown format \"{s}\": expected one of {}", names.join(", "))
        })
    }
}

/// Everything an export writes.
#[derive(Debug, Clone)]
pub struct Plan {
    pub name: String,
    pub description: String,
    pub algorithm: String,
    pub seed: u64,
    pub takeoff: DateTime<Utc>,
    /// Home (the start): lat, lon, and the flight altitude AMSL.
    pub home: (f64, f64, f64),
    /// Ground elevation at home (m AMSL) used for relative altitudes.
    pub home_elevation_m: f64,
    pub airspeed_kmh: f64,
    pub params: ExportParams,
    pub route: Route,
    /// The altitude (m AMSL) the plan flies at each route point.
    pub route_alt_m: Vec<f64>,
    pub waypoints: Waypoints,
    /// The grid path's cell centres (lat, lon).
    pub grid_path: Vec<(f64, f64)>,
    /// The altitude (m AMSL) the plan flies at each grid path point.
    pub grid_path_alt_m: Vec<f64>,
    /// Blocked regions near the route (with `--fence`).
    pub fence: Option<Vec<Region>>,
}

/// What a plan is made from.
pub struct Source<'a> {
    pub name: &'a str,
    pub description: &'a str,
    pub algorithm: &'a str,
    pub seed: u64,
    pub takeoff: DateTime<Utc>,
    pub params: &'a ExportParams,
    /// Ground elevation at home, if the weather source knows it.
    pub source_elevation_m: Option<f64>,
}

/// Why a plan could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{0}")]
    Waypoints(#[from] waypoints::WaypointError),
    #[error("{0}")]
    Write(#[from] write::WriteError),
    /// A plan on the time-dependent graph whose levels and times cannot be
    /// carried into waypoints.
    #[error("{0}")]
    Flown(String),
}

/// Builds the route and the waypoints of `path` on `g` and everything the
/// exports need. `fence` adds the blocked regions near the route.
pub fn plan(g: &PlanningGrid, path: &[usize], src: &Source<'_>, fence: bool) -> Result<Plan, ExportError> {
    let route = route::build(g, path);
    plan_with_route(g, path, route, src, fence)
}

/// As [`plan`], with the route already built.
pub fn plan_with_route(
    g: &PlanningGrid,
    path: &[usize],
    route: Route,
    src: &Source<'_>,
    fence: bool,
) -> Result<Plan, ExportError> {
    plan_flown(g, path, route, None, src, fence)
}

/// What a plan on the time-dependent graph adds to its export: per route
/// point the altitude and time ([`Profile`]), and per grid path point the
/// altitude flown.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Flown {
    pub profile: Profile,
    pub path_alt_m: Vec<f64>,
}

/// As [`plan_with_route`], for a plan that flies levels and times of its
/// own (`flown`; `None`: the grid's altitude throughout, times along the
/// legs). `src.takeoff` is the time of the plan's first point.
pub fn plan_flown(
    g: &PlanningGrid,
    path: &[usize],
    route: Route,
    flown: Option<Flown>,
    src: &Source<'_>,
    fence: bool,
) -> Result<Plan, ExportError> {
    let p = src.params;
    if path.is_empty() {
        return Err(ExportError::Waypoints(waypoints::WaypointError::NotFlyable(
            "there is no plan to export".into(),
        )));
    }
    let home_elevation_m = p.home_elevation_m.or(src.source_elevation_m).unwrap_or(0.0);
    let alt = g.params.altitude_m;
    let (profile, path_alt) = match flown {
        Some(f) => (Some(f.profile), Some(f.path_alt_m)),
        None => (None, None),
    };
    // Home at the altitude the plan starts at.
    let home_alt = profile
        .as_ref()
        .and_then(|pr| pr.alt_amsl_m.first().copied())
        .unwrap_or(alt);
    let route_alt_m = match &profile {
        Some(pr) => pr.alt_amsl_m.clone(),
        None => vec![alt; route.points.len()],
    };
    let opts = WaypointOptions {
        max_waypoints: p.max_waypoints,
        tolerance_km: p.tolerance_km,
        altitude_amsl_m: alt,
        relative_to_home_m: (p.altitude == AltitudeRef::Relative).then_some(home_elevation_m),
        takeoff: src.takeoff,
        profile,
    };
    let waypoints = waypoints::reduce(g, &route, &opts)?;
    let (hl, ho) = g.latlon(path[0]);
    let grid_path_alt_m = path_alt.unwrap_or_else(|| vec![alt; path.len()]);
    Ok(Plan {
        name: src.name.to_string(),
        description: src.description.to_string(),
        algorithm: src.algorithm.to_string(),
        seed: src.seed,
        takeoff: src.takeoff,
        home: (hl, ho, home_alt),
        home_elevation_m,
        airspeed_kmh: g.params.airspeed_kmh,
        params: p.clone(),
        fence: fence.then(|| fence::regions(g, &route, p.fence_near_cells)),
        route,
        route_alt_m,
        waypoints,
        grid_path: path.iter().map(|&i| g.latlon(i)).collect(),
        grid_path_alt_m,
    })
}

/// The plan in one format.
pub fn render(format: Format, plan: &Plan) -> String {
    match format {
        Format::QgcPlan => qgc::render(plan),
        Format::Wpl => wpl::render(plan),
        Format::GeoJson => geojson::render(plan),
        Format::Kml => kml::render(plan),
    }
}

/// Writes the plan in every format into `dir` as `stem.<ext>`, choosing
/// `stem-2`, `stem-3`, ... when any of the names exists, and returns the
/// paths written (for the console's export key). Nothing is overwritten.
pub fn write_all(dir: &Path, stem: &str, plan: &Plan) -> Result<Vec<PathBuf>, ExportError> {
    let exts: Vec<&str> = Format::ALL.iter().map(|f| f.ext()).collect();
    let stem = write::free_stem(dir, stem, &exts);
    let mut paths = Vec::new();
    for f in Format::ALL {
        let path = dir.join(format!("{stem}.{}", f.ext()));
        write::write_file(&path, render(f, plan).as_bytes(), false)?;
        paths.push(path);
    }
    Ok(paths)
}

/// A longitude in -180..180.
pub fn wrap_lon(lon: f64) -> f64 {
    let l = (lon + 180.0).rem_euclid(360.0) - 180.0;
    if l == -180.0 && lon > 0.0 { 180.0 } else { l }
}

/// Whether the `.plan` and WPL items (each at its waypoint's `alt_m`)
/// carry altitudes relative to home.
pub fn relative_items(plan: &Plan) -> bool {
    plan.params.altitude == AltitudeRef::Relative
}

/// The plan of `path` on a loaded mission's grid, with the mission's export
/// settings and the weather source's ground height at home.
pub fn from_setup(
    setup: &crate::report::Setup,
    path: &[usize],
    algorithm: &str,
    seed: u64,
    fence: bool,
) -> Result<Plan, ExportError> {
    let route = route::build(&setup.grid, path);
    from_setup_with_route(setup, path, route, algorithm, seed, fence)
}

/// As [`from_setup`], with the route already built.
pub fn from_setup_with_route(
    setup: &crate::report::Setup,
    path: &[usize],
    route: Route,
    algorithm: &str,
    seed: u64,
    fence: bool,
) -> Result<Plan, ExportError> {
    let m = &setup.mission;
    let (la, lo) = path.first().map(|&i| setup.grid.latlon(i)).unwrap_or_default();
    let src = Source {
        name: &m.name,
        description: &m.description,
        algorithm,
        seed,
        takeoff: m.route.takeoff,
        params: &m.export,
        source_elevation_m: setup.source.column(setup.product, la, lo).surface_m,
    };
    plan_with_route(&setup.grid, path, route, &src, fence)
}

/// What the console's export key writes: the plan in force.
#[derive(Debug, Clone, Copy)]
pub struct Current<'a> {
    pub mission: &'a crate::mission::Mission,
    /// The grid the plan was made on (in fly mode the grid in force).
    pub grid: &'a PlanningGrid,
    /// The plan's cells, start first (in fly mode the remaining plan, from
    /// the UAV's cell).
    pub path: &'a [usize],
    pub algorithm: &'a str,
    pub seed: u64,
    /// When the aircraft leaves the path's first cell: the mission's
    /// take-off, or in fly mode the simulated time now. The waypoints'
    /// times of arrival count from it.
    pub departure: DateTime<Utc>,
    /// The ground height (m AMSL) at the path's first cell, when the
    /// weather source knows it (for altitudes relative to home).
    pub ground_m: Option<f64>,
    /// The folder to write into (the console's `export_dir`); made if
    /// missing.
    pub folder: &'a Path,
}

/// For the console's export key: writes the plan of `c.path` on `c.grid`
/// in every format into `c.folder` (made if missing), under a new name
/// `<mission>-<algorithm>-seed<N>[-k]`, and returns the paths written, in
/// the order of [`Format::ALL`]. Nothing is overwritten; the blocked
/// regions near the route are included (as with `--fence`). The error is
/// one line (no plan, too many waypoints, the folder not writable).
pub fn write_current(c: &Current<'_>) -> Result<Vec<PathBuf>, ExportError> {
    let mission = c.mission;
    let src = Source {
        name: &mission.name,
        description: &mission.description,
        algorithm: c.algorithm,
        seed: c.seed,
        takeoff: c.departure,
        params: &mission.export,
        source_elevation_m: c.ground_m,
    };
    if c.path.len() < 2 {
        return Err(ExportError::Waypoints(waypoints::WaypointError::NotFlyable(
            "there is no plan to export".into(),
        )));
    }
    let plan = plan(c.grid, c.path, &src, true)?;
    write_named(&plan, mission, c.algorithm, c.seed, c.folder)
}

/// Writes a made plan in every format into `folder` (made if missing)
/// under a new name `<mission>-<algorithm>-seed<N>[-k]`, as
/// [`write_current`] does; nothing is overwritten.
pub fn write_named(
    plan: &Plan,
    mission: &crate::mission::Mission,
    algorithm: &str,
    seed: u64,
    folder: &Path,
) -> Result<Vec<PathBuf>, ExportError> {
    let dir = folder;
    std::fs::create_dir_all(dir).map_err(|err| write::WriteError::Io {
        path: dir.display().to_string(),
        err,
    })?;
    let stem: String = format!("{}-{}-seed{}", mission.name, algorithm, seed)
        .chars()
        .map(|ch| {
            if ch.is_ascii_alphanumeric() || ch == '-' || ch == '_' {
                ch
            } else {
                '_'
            }
        })
        .collect();
    write_all(dir, &stem, plan)
}
