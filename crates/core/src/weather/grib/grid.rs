//! The regular latitude/longitude grid of a GRIB2 message (template 3.0):
//! reading it from section 3 in any scanning order, its geometry (the box it
//! spans, whether it goes all the way round), whether it covers a box,
//! bilinear weights and nearest points, and the crop that keeps a box.

use grib::{GridDefinitionTemplateValues, GridPointIndex};

use super::{MAX_POINTS, crate_err, trim_num};
use crate::geo::Bounds;

/// Tolerance (degrees) of the coverage check and of grid arithmetic.
const DEG_EPS: f64 = 1e-6;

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

    /// The box spanned by the grid points.
    pub fn bounds(&self) -> Bounds {
        Bounds::new(self.lat_s, self.lat_n(), self.lon_w, self.lon_e())
    }

    /// The box spanned by the grid points, as printed in errors.
    pub fn box_text(&self) -> String {
        self.bounds().to_string()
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

    /// Whether every point of the box lies within the grid points (so
    /// bilinear interpolation reaches it).
    pub fn covers(&self, b: Bounds) -> bool {
        let (lat_min, lat_max, lon_min, lon_max) = (b.lat_min, b.lat_max, b.lon_min, b.lon_max);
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
    /// every side, and where its points lie in `self`.
    pub(super) fn crop(&self, b: Bounds) -> Crop {
        let j0 = ((self.frac_row(b.lat_min).floor() as i64) - 1).clamp(0, self.nj as i64 - 1) as usize;
        let j1 = ((self.frac_row(b.lat_max).ceil() as i64) + 1).clamp(j0 as i64, self.nj as i64 - 1) as usize;
        let width = ((b.lon_max - b.lon_min).max(0.0) / self.dlon).ceil() as usize + 3;
        let (i0, ni, global) = if width >= self.ni {
            (0, self.ni, self.global)
        } else if self.global {
            let i0 = (self.frac_col(b.lon_min).floor() as i64 - 1).rem_euclid(self.ni as i64) as usize;
            (i0, width, false)
        } else {
            let i0 = (self.frac_col(b.lon_min).floor() as i64 - 1).clamp(0, self.ni as i64 - 1) as usize;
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
        let grid = LatLonGrid {
            ni,
            nj,
            lat_s: self.lat_s + j0 as f64 * self.dlat,
            dlat: self.dlat,
            lon_w: normalize_lon(self.lon_w + i0 as f64 * self.dlon),
            dlon: self.dlon,
            global,
        };
        Crop::window(grid, self.ni, i0, j0, ni, nj)
    }
}

/// A window of a grid: rows `j0..j0 + nj`, columns `i0..i0 + ni` (modulo
/// the full grid's columns, for a global grid).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Crop<G = LatLonGrid> {
    /// The window as a grid of its own.
    pub(super) grid: G,
    full_ni: usize,
    i0: usize,
    j0: usize,
    ni: usize,
    nj: usize,
}

impl<G> Crop<G> {
    /// The whole of a grid of `ni` x `nj` points, as a window.
    pub(super) fn whole_of(grid: G, ni: usize, nj: usize) -> Crop<G> {
        Crop::window(grid, ni, 0, 0, ni, nj)
    }

    /// The window `grid` of `ni` x `nj` points from column `i0`, row `j0` of
    /// a grid `full_ni` columns wide.
    pub(super) fn window(grid: G, full_ni: usize, i0: usize, j0: usize, ni: usize, nj: usize) -> Crop<G> {
        Crop {
            grid,
            full_ni,
            i0,
            j0,
            ni,
            nj,
        }
    }

    /// The same window over another grid value.
    pub(super) fn map<H>(self, f: impl FnOnce(G) -> H) -> Crop<H> {
        Crop {
            grid: f(self.grid),
            full_ni: self.full_ni,
            i0: self.i0,
            j0: self.j0,
            ni: self.ni,
            nj: self.nj,
        }
    }

    /// The number of points in the window.
    pub(super) fn len(&self) -> usize {
        self.ni * self.nj
    }

    /// The window's index of the full grid's point (row `j`, column `i`),
    /// if the window holds it.
    pub(super) fn index_of(&self, j: usize, i: usize) -> Option<usize> {
        let dj = j.checked_sub(self.j0).filter(|&d| d < self.nj)?;
        let di = (i + self.full_ni - self.i0 % self.full_ni) % self.full_ni;
        (di < self.ni).then_some(dj * self.ni + di)
    }

    /// The full grid's index of the window's point `k`.
    #[cfg(test)]
    pub(super) fn full_index(&self, k: usize) -> usize {
        let (j, i) = (k / self.ni, k % self.ni);
        (self.j0 + j) * self.full_ni + (self.i0 + i) % self.full_ni
    }
}

/// Longitude in -180..180.
pub(super) fn normalize_lon(lon: f64) -> f64 {
    let l = (lon + 180.0).rem_euclid(360.0) - 180.0;
    if (l - 180.0).abs() < DEG_EPS { -180.0 } else { l }
}

/// Why a message's grid cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum GridProblem {
    /// Another grid template (number, name).
    NotLatLon(u16, &'static str),
    /// A grid whose definition makes no sense.
    Bad(String),
    /// A reduced (quasi-regular) grid of template 3.N: rows of different
    /// lengths.
    Reduced(u16),
}

/// The name of grid definition template 3.N.
pub(super) fn template_name(n: u16) -> &'static str {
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

/// The file's scanning order: the (column, row) of each value in turn, as
/// the file stores them (before [`Placement`] turns them south-up,
/// west-first).
pub(super) type Scan = grib::GridPointIndexIterator;

/// How the values of a lat/lon grid, in the file's scanning order, map to
/// the canonical order (rows south to north, columns west to east).
#[derive(Clone)]
pub(super) struct Placement {
    pub(super) scan: Scan,
    /// Rows run north to south in the file's numbering.
    flip_j: bool,
    /// Columns run east to west in the file's numbering.
    flip_i: bool,
    ni: usize,
    nj: usize,
}

impl Placement {
    /// Values kept in the file's own numbering (column i, row j).
    pub(super) fn as_scanned(scan: Scan, ni: usize, nj: usize) -> Placement {
        Placement {
            scan,
            flip_j: false,
            flip_i: false,
            ni,
            nj,
        }
    }

    /// The canonical (row, column) of the file's (column i, row j).
    pub(super) fn place(&self, i: usize, j: usize) -> (usize, usize) {
        let jj = if self.flip_j { self.nj - 1 - j } else { j };
        let ii = if self.flip_i { self.ni - 1 - i } else { i };
        (jj, ii)
    }
}

/// The lat/lon grid of a submessage with `num_points` points (section 3),
/// and the map from the file's scanning order to south-up, west-first.
pub(super) fn read_grid<R>(
    sub: &grib::SubMessage<'_, R>,
    num_points: usize,
) -> Result<(LatLonGrid, Placement), GridProblem> {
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
    let scan = ll.ij().map_err(|e| GridProblem::Bad(crate_err(e)))?;
    if scan.size_hint() != (num_points, Some(num_points)) {
        return Err(GridProblem::Bad(
            "scanning order does not match the number of points".into(),
        ));
    }
    let placement = Placement {
        scan,
        flip_j: !north,
        flip_i: !east,
        ni,
        nj,
    };
    Ok((grid, placement))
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
        assert!(g.covers(Bounds::new(35.0, 38.0, 175.0, 185.0)));
        assert!(g.covers(Bounds::new(35.0, 38.0, -185.0, -175.0)));
        assert!(g.covers(Bounds::new(30.0, 40.0, 170.0, 190.0)));
        assert!(!g.covers(Bounds::new(35.0, 38.0, 165.0, 175.0)));
        assert!(!g.covers(Bounds::new(35.0, 38.0, 175.0, 195.0)));
        assert!(!g.covers(Bounds::new(29.0, 38.0, 175.0, 185.0)));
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
        assert!(g.covers(Bounds::new(31.0, 39.0, -5.0, 5.0)));
        assert!(g.covers(Bounds::new(31.0, 39.0, 355.0, 365.0)));
        assert!(!g.covers(Bounds::new(31.0, 39.0, 5.0, 15.0)));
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
        assert!(g.covers(Bounds::new(-90.0, 90.0, -180.0, 180.0)));
        let w = g.weights(0.0, 358.75).expect("wraps");
        let cols: Vec<usize> = w.iter().map(|(i, _)| i % g.ni).collect();
        assert_eq!(cols, vec![143, 0, 143, 0]);
        let crop = g.crop(Bounds::new(20.0, 40.0, -10.0, 10.0));
        let c = &crop.grid;
        let index: Vec<usize> = (0..c.ni * c.nj).map(|k| crop.full_index(k)).collect();
        // The window finds each of its points back.
        for (k, &full) in index.iter().enumerate() {
            assert_eq!(crop.index_of(full / g.ni, full % g.ni), Some(k));
        }
        assert_eq!(crop.index_of(0, 72), None);
        assert!(!c.global);
        assert!(c.covers(Bounds::new(20.0, 40.0, -10.0, 10.0)));
        assert!(!c.covers(Bounds::new(20.0, 40.0, 20.0, 30.0)));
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
}
