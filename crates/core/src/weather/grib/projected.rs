//! Grids other than regular latitude/longitude: Lambert conformal (template
//! 3.30), polar stereographic (3.20), Mercator (3.10), rotated
//! latitude/longitude (3.1) and the regular Gaussian grid (3.40).
//!
//! Each grid is a plane with two axes: projected metres for the map
//! projections, computed with the `grib` crate's own projections from the
//! template (earth shape of code table 3.2, LaD, LoV, Latin 1/2, the
//! projection centre); rotated latitude/longitude degrees for a rotated grid
//! (the `mappers` crate's oblique lon/lat turns a geographic point into
//! them); longitude and Gaussian latitude for a Gaussian grid (the crate's
//! Gaussian latitudes). Column `i` lies at `xs[i]` and row `j` at `ys[j]`, in
//! the file's own numbering (the scanning mode says which way each runs), so
//! values are kept as the file numbers them and no formula is written here:
//! a point (lat, lon) is carried into the plane and sampled bilinearly
//! between the four grid points around it.
//!
//! Winds: where flag table 3.3 bit 5 says u and v are resolved along the
//! grid's x and y, [`ProjGrid::wind_angle`] gives the angle between the
//! grid's y axis and true north at a point, from the plane itself (the
//! direction a step northward takes in it), and [`turn_winds`] turns the
//! components east/north with it.

use std::sync::Arc;

use grib::def::grib2::template::param_set::{EarthShape, ScanningMode};
use grib::projection::{Ellipsoid, Lcc, LccParams, Merc, MercParams, Project, Stere, StereParams};
use grib::{GridDefinitionTemplateValues as Tv, GridPointIndex, LatLons};
use mappers::Projection as _;
use mappers::projections::ObliqueLonLat;

use super::grid::{Crop, GridProblem, normalize_lon};
use super::{MAX_POINTS, crate_err, trim_num};
use crate::geo::Bounds;

/// Most parallels between a pole and the equator of a Gaussian grid read
/// (ECMWF's finest, O/N1280, has 1280; computing the latitudes costs N^2).
const MAX_GAUSSIAN_N: usize = 8000;

/// Tolerance, in grid steps, of "on the grid's edge".
const EDGE_EPS: f64 = 1e-6;

/// How a geographic point is carried into the grid's plane.
#[derive(Clone)]
enum Plane {
    /// One of the crate's map projections; the plane in metres.
    Map(Arc<dyn Project + Send + Sync>),
    /// Rotated latitude/longitude: (rotated longitude, rotated latitude) in
    /// degrees.
    Rotated(ObliqueLonLat),
    /// Geographic (longitude, latitude) in degrees (the Gaussian grid).
    LonLat,
}

/// A grid of template 3.1, 3.10, 3.20, 3.30 or 3.40 (or the part of one
/// kept for a region). Values are stored row by row in the file's
/// numbering: index `j * ni + i` is column `i`, row `j`.
#[derive(Clone)]
pub struct ProjGrid {
    /// The grid definition template number (3.N).
    pub template: u16,
    pub ni: usize,
    pub nj: usize,
    plane: Plane,
    /// Plane coordinate of each column (monotonic).
    xs: Vec<f64>,
    /// Plane coordinate of each row (monotonic).
    ys: Vec<f64>,
    /// The columns go all the way round (x in degrees, period 360).
    global: bool,
    /// u and v are resolved along the grid's x and y (flag table 3.3 bit 5).
    pub grid_relative: bool,
    /// What the template says, for `inspect` and errors.
    what: String,
    /// The template's values, for equality.
    key: Arc<str>,
    /// Where this part lies in the file's grid (first column, first row).
    origin: (usize, usize),
}

impl std::fmt::Debug for ProjGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProjGrid")
            .field("template", &self.template)
            .field("ni", &self.ni)
            .field("nj", &self.nj)
            .field("origin", &self.origin)
            .finish_non_exhaustive()
    }
}

impl PartialEq for ProjGrid {
    fn eq(&self, o: &ProjGrid) -> bool {
        self.key == o.key && self.origin == o.origin && (self.ni, self.nj) == (o.ni, o.nj)
    }
}

/// Flag table 3.3 bit 5 (0x08): u and v relative to the grid's x and y.
fn grid_relative(flags: u8) -> bool {
    flags & 0b0000_1000 != 0
}

fn radii(e: &EarthShape) -> Result<(f64, f64), GridProblem> {
    e.radii().ok_or_else(|| {
        GridProblem::Bad(format!(
            "shape of the Earth (code table 3.2) {} is not one wxplan knows (0..8)",
            e.shape
        ))
    })
}

fn earth_text(e: &EarthShape) -> String {
    match e.radii() {
        Some((a, b)) if (a - b).abs() < 0.5 => format!("sphere R {a:.0} m"),
        Some((a, b)) => format!("spheroid {a:.0}/{b:.1} m"),
        None => format!("earth shape {}", e.shape),
    }
}

/// The plane coordinates of `n` points from `first`, `step` apart.
fn axis(first: f64, step: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| first + step * k as f64).collect()
}

/// Signed grid length: negative when the scanning runs against the axis.
fn signed(len_mm: u32, positive: bool) -> f64 {
    let d = f64::from(len_mm) * 1e-3;
    if positive { d } else { -d }
}

impl ProjGrid {
    /// The grid of a template other than 3.0; `Err` says why it cannot be
    /// used. `num_points` is what section 3 declares.
    pub(super) fn read(tv: &Tv, num_points: usize) -> Result<ProjGrid, GridProblem> {
        let bad = |s: String| GridProblem::Bad(s);
        let (ni, nj) = tv.grid_shape();
        if ni < 2 || nj < 2 {
            return Err(bad(format!("{ni} x {nj} points, expected at least 2 x 2")));
        }
        if ni.checked_mul(nj) != Some(num_points) || num_points > MAX_POINTS {
            return Err(bad(format!(
                "{ni} x {nj} points but the grid declares {num_points} (at most {MAX_POINTS} supported)"
            )));
        }
        let deg = |v: f64| v * 1e-6;
        let crate_bad = |e: &'static str| GridProblem::Bad(e.to_string());
        let (template, plane, xs, ys, global, flags, what) = match tv {
            Tv::Template30(t) => {
                let (a, b) = radii(&t.earth_shape)?;
                let params = LccParams {
                    ellipsoid: Ellipsoid::from_a_and_b(a, b),
                    lat_0: deg(f64::from(t.lad)),
                    lon_0: deg(f64::from(t.lov)),
                    lat_1: deg(f64::from(t.latin1)),
                    lat_2: deg(f64::from(t.latin2)),
                };
                let p = Lcc::new(&params).map_err(crate_bad)?;
                let sm = &t.scanning_mode;
                let (x0, y0) = first_xy(&p, t.first_point_lat, t.first_point_lon)?;
                let what = format!(
                    "Lambert conformal {ni} x {nj}, {} x {} km, LoV {}, Latin {}/{}, {}",
                    trim_num(f64::from(t.dx) * 1e-6),
                    trim_num(f64::from(t.dy) * 1e-6),
                    trim_num(params.lon_0),
                    trim_num(params.lat_1),
                    trim_num(params.lat_2),
                    earth_text(&t.earth_shape)
                );
                (
                    30,
                    Plane::Map(Arc::new(p)),
                    axis(x0, signed(t.dx, sm.scans_positively_for_i()), ni),
                    axis(y0, signed(t.dy, sm.scans_positively_for_j()), nj),
                    false,
                    t.resolution_and_component_flags.0,
                    what,
                )
            }
            Tv::Template20(t) => {
                let (a, b) = radii(&t.earth_shape)?;
                let pc = t.projection_centre.0;
                if pc & 0b0011_1111 != 0 {
                    return Err(bad(format!(
                        "projection centre flags {pc:#010b} (bipolar or other than one pole) are not supported"
                    )));
                }
                let north = pc & 0b1000_0000 == 0;
                let params = StereParams {
                    ellipsoid: Ellipsoid::from_a_and_b(a, b),
                    lat_ts: deg(f64::from(t.lad)),
                    lat_0: if north { 90.0 } else { -90.0 },
                    lon_0: deg(f64::from(t.lov)),
                    k_0: 1.0,
                };
                let p = Stere::new(&params).map_err(crate_bad)?;
                let sm = &t.scanning_mode;
                let (x0, y0) = first_xy(&p, t.first_point_lat, t.first_point_lon)?;
                let what = format!(
                    "polar stereographic ({} pole) {ni} x {nj}, {} x {} km, LoV {}, LaD {}, {}",
                    if north { "north" } else { "south" },
                    trim_num(f64::from(t.dx) * 1e-6),
                    trim_num(f64::from(t.dy) * 1e-6),
                    trim_num(params.lon_0),
                    trim_num(params.lat_ts),
                    earth_text(&t.earth_shape)
                );
                (
                    20,
                    Plane::Map(Arc::new(p)),
                    axis(x0, signed(t.dx, sm.scans_positively_for_i()), ni),
                    axis(y0, signed(t.dy, sm.scans_positively_for_j()), nj),
                    false,
                    t.resolution_and_component_flags.0,
                    what,
                )
            }
            Tv::Template10(t) => {
                if t.orientation != 0 {
                    return Err(bad(format!(
                        "a Mercator grid turned by {} degrees to the equator is not supported",
                        trim_num(deg(f64::from(t.orientation)))
                    )));
                }
                let (a, b) = radii(&t.earth_shape)?;
                // As the crate places the points: the first and last points
                // projected about the middle longitude, evenly between.
                let sm = &t.scanning_mode;
                let lo1 = deg(f64::from(t.first_point_lon));
                let mut lo2 = deg(f64::from(t.last_point_lon));
                if sm.scans_positively_for_i() && lo2 < lo1 {
                    lo2 += 360.0;
                } else if !sm.scans_positively_for_i() && lo2 > lo1 {
                    lo2 -= 360.0;
                }
                let params = MercParams {
                    ellipsoid: Ellipsoid::from_a_and_b(a, b),
                    lat_ts: deg(f64::from(t.lad)),
                    lon_0: (lo1 + lo2) / 2.0,
                };
                let p = Merc::new(&params).map_err(crate_bad)?;
                let (x0, y0) = first_xy(&p, t.first_point_lat, t.first_point_lon)?;
                let (x1, y1) = first_xy(&p, t.last_point_lat, t.last_point_lon)?;
                let what = format!(
                    "Mercator {ni} x {nj}, {} x {} km, LaD {}, {}",
                    trim_num(f64::from(t.di) * 1e-6),
                    trim_num(f64::from(t.dj) * 1e-6),
                    trim_num(params.lat_ts),
                    earth_text(&t.earth_shape)
                );
                (
                    10,
                    Plane::Map(Arc::new(p)),
                    axis(x0, (x1 - x0) / (ni - 1) as f64, ni),
                    axis(y0, (y1 - y0) / (nj - 1) as f64, nj),
                    false,
                    t.resolution_and_component_flags.0,
                    what,
                )
            }
            Tv::Template1(t) => {
                let r = &t.rotation;
                if r.rot_angle != 0.0 {
                    return Err(bad(format!(
                        "a rotated grid turned by {} degrees about its pole is not supported",
                        r.rot_angle
                    )));
                }
                let unit = angle_unit(&t.lat_lon.grid)?;
                let sp_lat = f64::from(r.south_pole_lat) * unit;
                let sp_lon = normalize_lon(f64::from(r.south_pole_lon) * unit);
                // PROJ's ob_tran: o_lat_p = -(south pole latitude),
                // o_lon_p = 0, lon_0 = south pole longitude.
                let rot = ObliqueLonLat::builder()
                    .pole_lonlat(0.0, -sp_lat)
                    .central_lon(sp_lon)
                    .initialize_projection()
                    .map_err(|e| bad(format!("rotated pole ({sp_lat}, {sp_lon}): {e}")))?;
                // The rotated coordinates of the points: the crate's lat/lon
                // of the grid as if it were not rotated.
                let (xs, ys) = axes_of(&t.lat_lon, ni, nj)?;
                let global = is_global(&xs);
                let what = format!(
                    "rotated lat/lon {ni} x {nj}, {} x {} deg, south pole {}N {}E",
                    trim_num(((xs[ni - 1] - xs[0]) / (ni - 1) as f64).abs()),
                    trim_num(((ys[nj - 1] - ys[0]) / (nj - 1) as f64).abs()),
                    trim_num(sp_lat),
                    trim_num(sp_lon)
                );
                (
                    1,
                    Plane::Rotated(rot),
                    xs,
                    ys,
                    global,
                    t.lat_lon.grid.resolution_and_component_flags.0,
                    what,
                )
            }
            Tv::Template40(t) => {
                let g = &t.gaussian;
                let unit = angle_unit(&g.grid)?;
                let n = g.n as usize;
                if n == 0 || n > MAX_GAUSSIAN_N || 2 * n < nj {
                    return Err(bad(format!(
                        "N = {n} parallels between a pole and the equator for {nj} rows, expected 1..{MAX_GAUSSIAN_N} and at least half the rows"
                    )));
                }
                // All 2N Gaussian latitudes, north to south, from the
                // crate (which computes them for a global grid of 2N rows);
                // the grid's rows are those from La1 to La2.
                let mut whole = g.clone();
                whole.grid.ni = 2;
                whole.grid.nj = (2 * n) as u32;
                whole.scanning_mode = ScanningMode(0);
                let all: Vec<f64> = whole
                    .latlons_unchecked()
                    .map_err(|e| bad(crate_err(e)))?
                    .step_by(2)
                    .map(|(la, _)| la)
                    .collect();
                if all.len() != 2 * n || all.iter().any(|x| !x.is_finite()) {
                    return Err(bad("the Gaussian latitudes do not converge".into()));
                }
                let la1 = f64::from(g.grid.first_point_lat) * unit;
                let near = |la: f64| {
                    all.iter()
                        .enumerate()
                        .min_by(|a, b| (a.1 - la).abs().total_cmp(&(b.1 - la).abs()))
                        .map(|(k, _)| k)
                        .unwrap_or(0)
                };
                let k1 = near(la1);
                let down = g.scanning_mode.scans_positively_for_j();
                let rows: Vec<f64> = if down {
                    // South to north.
                    (0..nj).map_while(|k| k1.checked_sub(k).map(|kk| all[kk])).collect()
                } else {
                    all.iter().skip(k1).take(nj).copied().collect()
                };
                if rows.len() != nj {
                    return Err(bad(format!(
                        "{nj} rows from latitude {} do not fit the {} Gaussian latitudes of N = {n}",
                        trim_num(la1),
                        2 * n
                    )));
                }
                let xs = lon_axis(
                    f64::from(g.grid.first_point_lon) * unit,
                    f64::from(g.grid.last_point_lon) * unit,
                    ni,
                    &g.scanning_mode,
                );
                let global = is_global(&xs);
                let what = format!(
                    "regular Gaussian N{n} {ni} x {nj}, {} deg in longitude",
                    trim_num(((xs[ni - 1] - xs[0]) / (ni - 1) as f64).abs())
                );
                (
                    40,
                    Plane::LonLat,
                    xs,
                    rows,
                    global,
                    g.grid.resolution_and_component_flags.0,
                    what,
                )
            }
            _ => return Err(bad("template not supported".into())),
        };
        if !(monotonic(&xs) && monotonic(&ys)) {
            return Err(bad("the grid's points do not advance along its axes".into()));
        }
        Ok(ProjGrid {
            template,
            ni,
            nj,
            plane,
            xs: xs.to_vec(),
            ys: ys.to_vec(),
            global,
            grid_relative: grid_relative(flags) && template != 40,
            what,
            key: Arc::from(format!("{tv:?}")),
            origin: (0, 0),
        })
    }

    /// The plane coordinates of a geographic point.
    fn to_plane(&self, lat: f64, lon: f64) -> Option<(f64, f64)> {
        if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0) {
            return None;
        }
        let (x, y) = match &self.plane {
            Plane::Map(p) => p.project(&(lon.to_radians(), lat.to_radians()), false).ok()?,
            Plane::Rotated(r) => r.project(normalize_lon(lon), lat).ok()?,
            Plane::LonLat => (lon, lat),
        };
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        match self.plane {
            // Degrees: the longitude nearest the grid's middle column.
            Plane::Rotated(_) | Plane::LonLat => {
                let mid = (self.xs[0] + self.xs[self.ni - 1]) / 2.0;
                Some((mid + (x - mid + 180.0).rem_euclid(360.0) - 180.0, y))
            }
            Plane::Map(_) => Some((x, y)),
        }
    }

    /// The geographic (lat, lon) of a plane point.
    fn geographic(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let (lon, lat) = match &self.plane {
            Plane::Map(p) => {
                let (lam, phi) = p.project(&(x, y), true).ok()?;
                (lam.to_degrees(), phi.to_degrees())
            }
            Plane::Rotated(r) => r.inverse_project(x, y).ok()?,
            Plane::LonLat => (x, y),
        };
        (lat.is_finite() && lon.is_finite()).then(|| (lat, normalize_lon(lon)))
    }

    /// The geographic (lat, lon) of the point at column `i`, row `j`.
    pub fn point(&self, i: usize, j: usize) -> Option<(f64, f64)> {
        self.geographic(*self.xs.get(i)?, *self.ys.get(j)?)
    }

    /// The fractional (column, row) of a geographic point, or `None` off
    /// the grid. A global grid's column may lie between the last column and
    /// the first (in ni-1..ni).
    fn frac(&self, lat: f64, lon: f64) -> Option<(f64, f64)> {
        let (x, y) = self.to_plane(lat, lon)?;
        let fj = frac_on(&self.ys, y)?;
        let fi = match frac_on(&self.xs, x) {
            Some(f) => f,
            None if self.global => {
                // Between the last column and the first, 360 degrees on:
                // x taken 0..360 past the first column, the way the columns
                // run.
                let up = self.xs[1] > self.xs[0];
                let x0 = self.xs[0];
                let xr = if up {
                    x0 + (x - x0).rem_euclid(360.0)
                } else {
                    x0 - (x0 - x).rem_euclid(360.0)
                };
                let first = if up { x0 + 360.0 } else { x0 - 360.0 };
                let last = self.xs[self.ni - 1];
                let f = (xr - last) / (first - last);
                if !(0.0..=1.0).contains(&f) {
                    return None;
                }
                (self.ni - 1) as f64 + f
            }
            None => return None,
        };
        Some((fi, fj))
    }

    /// The four points around (lat, lon) with their bilinear weights in the
    /// plane, or `None` outside the grid.
    pub fn weights(&self, lat: f64, lon: f64) -> Option<[(usize, f64); 4]> {
        let (fi, fj) = self.frac(lat, lon)?;
        let (i0, i1, wi) = if self.global && fi > (self.ni - 1) as f64 {
            (self.ni - 1, 0, fi - (self.ni - 1) as f64)
        } else {
            let i0 = (fi.floor() as usize).min(self.ni - 2);
            (i0, i0 + 1, fi - i0 as f64)
        };
        let j0 = (fj.floor() as usize).min(self.nj - 2);
        let wj = fj - j0 as f64;
        let at = |j: usize, i: usize| j * self.ni + i;
        Some([
            (at(j0, i0), (1.0 - wj) * (1.0 - wi)),
            (at(j0, i1), (1.0 - wj) * wi),
            (at(j0 + 1, i0), wj * (1.0 - wi)),
            (at(j0 + 1, i1), wj * wi),
        ])
    }

    /// The grid point nearest (lat, lon) in the plane: its index and
    /// geographic coordinates.
    pub fn nearest(&self, lat: f64, lon: f64) -> Option<(usize, f64, f64)> {
        let w = self.weights(lat, lon)?;
        let best = w.iter().copied().fold(w[0], |b, c| if c.1 > b.1 { c } else { b });
        let (j, i) = (best.0 / self.ni, best.0 % self.ni);
        let (la, lo) = self.point(i, j)?;
        Some((best.0, la, lo))
    }

    /// Points along the edges and across a box, to test it against the grid.
    fn box_points(b: Bounds) -> impl Iterator<Item = (f64, f64)> {
        const N: usize = 16;
        (0..=N).flat_map(move |a| {
            (0..=N).map(move |c| {
                let lat = b.lat_min + (b.lat_max - b.lat_min) * a as f64 / N as f64;
                let lon = b.lon_min + (b.lon_max - b.lon_min) * c as f64 / N as f64;
                (lat, lon)
            })
        })
    }

    /// Whether the grid reaches every point of the box (checked on a 17 x 17
    /// lattice over it, edges included).
    pub fn covers(&self, b: Bounds) -> bool {
        if b.lon_max < b.lon_min || b.lat_max < b.lat_min {
            return false;
        }
        ProjGrid::box_points(b).all(|(la, lo)| self.frac(la, lo).is_some())
    }

    /// The latitude/longitude box of the grid's outline.
    pub fn bounds(&self) -> Bounds {
        let (ni, nj) = (self.ni, self.nj);
        let edge = (0..ni)
            .flat_map(|i| [(i, 0), (i, nj - 1)])
            .chain((0..nj).flat_map(|j| [(0, j), (ni - 1, j)]));
        let pts: Vec<(f64, f64)> = edge.filter_map(|(i, j)| self.point(i, j)).collect();
        let lat_min = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let lat_max = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        if self.global {
            return Bounds::new(lat_min, lat_max, -180.0, 180.0);
        }
        // Longitudes unwrapped about the grid's middle point.
        let mid = self.point(ni / 2, nj / 2).map(|p| p.1).unwrap_or(0.0);
        let lons = pts.iter().map(|p| mid + (p.1 - mid + 180.0).rem_euclid(360.0) - 180.0);
        let lon_min = lons.clone().fold(f64::INFINITY, f64::min);
        let lon_max = lons.fold(f64::NEG_INFINITY, f64::max);
        Bounds::new(lat_min, lat_max, lon_min, lon_max)
    }

    pub fn box_text(&self) -> String {
        format!("{} ({})", self.bounds(), self.what_short())
    }

    fn what_short(&self) -> String {
        format!("template 3.{} outline", self.template)
    }

    pub fn describe(&self) -> String {
        format!(
            "{} (template 3.{}), {}{}",
            self.what,
            self.template,
            self.bounds(),
            if self.grid_relative {
                ", winds grid-relative"
            } else {
                ""
            }
        )
    }

    /// The part of the grid that covers the box with a point to spare on
    /// every side.
    pub(super) fn crop(&self, b: Bounds) -> Crop<ProjGrid> {
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut any = false;
        for (la, ln) in ProjGrid::box_points(b) {
            if let Some((fi, fj)) = self.frac(la, ln) {
                any = true;
                lo = (lo.0.min(fi), lo.1.min(fj));
                hi = (hi.0.max(fi), hi.1.max(fj));
            }
        }
        // A global grid, or a box the grid misses (refused later), is kept
        // whole.
        if !any || self.global || hi.0 > (self.ni - 1) as f64 {
            return Crop::whole_of(self.clone(), self.ni, self.nj);
        }
        let span = |l: f64, h: f64, n: usize| {
            let a = (l.floor() as i64 - 1).clamp(0, n as i64 - 2) as usize;
            let b = ((h.ceil() as i64) + 1).clamp(a as i64 + 1, n as i64 - 1) as usize;
            (a, b - a + 1)
        };
        let (i0, ni) = span(lo.0, hi.0, self.ni);
        let (j0, nj) = span(lo.1, hi.1, self.nj);
        let mut g = self.clone();
        g.xs = self.xs[i0..i0 + ni].to_vec();
        g.ys = self.ys[j0..j0 + nj].to_vec();
        g.ni = ni;
        g.nj = nj;
        g.origin = (self.origin.0 + i0, self.origin.1 + j0);
        Crop::window(g, self.ni, i0, j0, ni, nj)
    }

    /// The angle (radians) from true north to the grid's y axis at point
    /// `k`, positive when the y axis points east of north; `None` when u
    /// and v are earth-relative already.
    pub fn wind_angle(&self, k: usize) -> Option<f64> {
        if !self.grid_relative {
            return None;
        }
        let (i, j) = (k % self.ni, k / self.ni);
        let (lat, lon) = self.point(i, j)?;
        // A short step north (south near the north pole) in the plane.
        let eps = 1e-3;
        let (dlat, sign) = if lat + eps < 90.0 { (eps, 1.0) } else { (-eps, -1.0) };
        let (x0, y0) = self.to_plane(lat, lon)?;
        let (x1, y1) = self.to_plane(lat + dlat, lon)?;
        let (mut dx, dy) = ((x1 - x0) * sign, (y1 - y0) * sign);
        if let Plane::Rotated(_) = self.plane {
            // Degrees of rotated longitude shrink with rotated latitude.
            dx *= y0.to_radians().cos();
        }
        // North in the grid's axes is (dx, dy); the y axis is as far east
        // of north as north is west of the y axis.
        Some((-dx).atan2(dy))
    }

    /// The window this grid is of the file's grid: first column and row.
    pub fn origin(&self) -> (usize, usize) {
        self.origin
    }
}

/// Turns grid-relative u and v (along the grid's x and y) east/north,
/// point by point, with the angle of [`ProjGrid::wind_angle`].
pub fn turn_winds(grid: &ProjGrid, u: &mut [f32], v: &mut [f32]) {
    if !grid.grid_relative {
        return;
    }
    for (k, (uk, vk)) in u.iter_mut().zip(v.iter_mut()).enumerate() {
        let Some(a) = grid.wind_angle(k) else {
            *uk = f32::NAN;
            *vk = f32::NAN;
            continue;
        };
        let (ue, ve) = turn(a, f64::from(*uk), f64::from(*vk));
        *uk = ue as f32;
        *vk = ve as f32;
    }
}

/// Grid-relative (u, v) turned east/north, the grid's y axis lying `a`
/// radians east of north.
pub fn turn(a: f64, u: f64, v: f64) -> (f64, f64) {
    let (s, c) = a.sin_cos();
    (c * u + s * v, -s * u + c * v)
}

/// The plane point of a first (or last) grid point given in micro-degrees.
fn first_xy<P: Project>(p: &P, lat: i32, lon: u32) -> Result<(f64, f64), GridProblem> {
    let (la, lo) = (f64::from(lat) * 1e-6, f64::from(lon) * 1e-6);
    p.project(&(lo.to_radians(), la.to_radians()), false)
        .map_err(|e| GridProblem::Bad(format!("the first grid point ({la}, {lo}) cannot be projected: {e}")))
}

/// The unit of a lat/lon grid's angles (degrees), from its basic angle.
fn angle_unit(g: &grib::def::grib2::template::param_set::Grid) -> Result<f64, GridProblem> {
    let (ba, sub) = (g.initial_production_domain_basic_angle, g.basic_angle_subdivisions);
    if ba == 0 || ba == u32::MAX {
        Ok(1e-6)
    } else if sub == 0 || sub == u32::MAX {
        Err(GridProblem::Bad("basic angle without subdivisions".into()))
    } else {
        Ok(f64::from(ba) / f64::from(sub))
    }
}

/// The columns' and rows' coordinates of a (rotated) lat/lon grid, from the
/// crate's lat/lon of its points.
fn axes_of(
    ll: &grib::def::grib2::template::param_set::LatLonGrid,
    ni: usize,
    nj: usize,
) -> Result<(Vec<f64>, Vec<f64>), GridProblem> {
    let mut xs = vec![f64::NAN; ni];
    let mut ys = vec![f64::NAN; nj];
    let ij = ll.ij().map_err(|e| GridProblem::Bad(crate_err(e)))?;
    let pts = ll.latlons_unchecked().map_err(|e| GridProblem::Bad(crate_err(e)))?;
    for ((i, j), (la, lo)) in ij.zip(pts) {
        if j == 0 && i < ni {
            xs[i] = lo;
        }
        if i == 0 && j < nj {
            ys[j] = la;
        }
    }
    // Longitudes unwrapped to advance one way.
    for k in 1..ni {
        let d = (xs[k] - xs[k - 1] + 180.0).rem_euclid(360.0) - 180.0;
        xs[k] = xs[k - 1] + d;
    }
    Ok((xs, ys))
}

/// Evenly spaced longitudes from `lo1` to `lo2` the way the scanning runs.
fn lon_axis(lo1: f64, lo2: f64, ni: usize, sm: &ScanningMode) -> Vec<f64> {
    let mut lo2 = lo2;
    if sm.scans_positively_for_i() && lo2 <= lo1 {
        lo2 += 360.0;
    } else if !sm.scans_positively_for_i() && lo2 >= lo1 {
        lo2 -= 360.0;
    }
    axis(lo1, (lo2 - lo1) / (ni - 1) as f64, ni)
}

/// Whether longitudes (degrees) go all the way round.
fn is_global(xs: &[f64]) -> bool {
    let n = xs.len();
    let step = ((xs[n - 1] - xs[0]) / (n - 1) as f64).abs();
    (n as f64 * step - 360.0).abs() < 0.01 * step
}

fn monotonic(a: &[f64]) -> bool {
    a.iter().all(|x| x.is_finite()) && (a.windows(2).all(|w| w[1] > w[0]) || a.windows(2).all(|w| w[1] < w[0]))
}

/// The fractional index of `x` on a monotonic axis, or `None` outside it
/// (a hair outside an end counts as the end).
fn frac_on(axis: &[f64], x: f64) -> Option<f64> {
    let n = axis.len();
    let up = axis[n - 1] > axis[0];
    let t = |v: f64| if up { v } else { -v };
    let (a0, an, xv) = (t(axis[0]), t(axis[n - 1]), t(x));
    let step = (an - a0) / (n - 1) as f64;
    if xv < a0 - EDGE_EPS * step || xv > an + EDGE_EPS * step {
        return None;
    }
    let k = axis.partition_point(|&v| t(v) <= xv).clamp(1, n - 1) - 1;
    let (lo, hi) = (t(axis[k]), t(axis[k + 1]));
    Some((k as f64 + (xv - lo) / (hi - lo)).clamp(0.0, (n - 1) as f64))
}

#[cfg(test)]
mod tests;
