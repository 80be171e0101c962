//! The grid a field lies on, whichever its template: a regular
//! latitude/longitude grid ([`LatLonGrid`], template 3.0) or a projected,
//! rotated or Gaussian one ([`ProjGrid`]); one interface for sampling,
//! coverage, cropping and `inspect`'s descriptions, and the reading of
//! section 3 into either.

use grib::GridDefinitionTemplateValues;

use super::grid::{Crop, GridProblem, LatLonGrid, Placement, read_grid, template_name};
use super::projected::ProjGrid;
use crate::geo::Bounds;

/// The grid of a field.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceGrid {
    LatLon(LatLonGrid),
    Projected(ProjGrid),
}

impl SourceGrid {
    pub fn ni(&self) -> usize {
        match self {
            SourceGrid::LatLon(g) => g.ni,
            SourceGrid::Projected(g) => g.ni,
        }
    }

    pub fn nj(&self) -> usize {
        match self {
            SourceGrid::LatLon(g) => g.nj,
            SourceGrid::Projected(g) => g.nj,
        }
    }

    /// The four points around (lat, lon) and their bilinear weights.
    pub fn weights(&self, lat: f64, lon: f64) -> Option<[(usize, f64); 4]> {
        match self {
            SourceGrid::LatLon(g) => g.weights(lat, lon),
            SourceGrid::Projected(g) => g.weights(lat, lon),
        }
    }

    /// The grid point nearest (lat, lon): its index and coordinates.
    pub fn nearest(&self, lat: f64, lon: f64) -> Option<(usize, f64, f64)> {
        match self {
            SourceGrid::LatLon(g) => g.nearest(lat, lon),
            SourceGrid::Projected(g) => g.nearest(lat, lon),
        }
    }

    pub fn covers(&self, b: Bounds) -> bool {
        match self {
            SourceGrid::LatLon(g) => g.covers(b),
            SourceGrid::Projected(g) => g.covers(b),
        }
    }

    pub fn box_text(&self) -> String {
        match self {
            SourceGrid::LatLon(g) => g.box_text(),
            SourceGrid::Projected(g) => g.box_text(),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            SourceGrid::LatLon(g) => g.describe(),
            SourceGrid::Projected(g) => g.describe(),
        }
    }

    /// The regular lat/lon grid, if it is one.
    pub fn lat_lon(&self) -> Option<&LatLonGrid> {
        match self {
            SourceGrid::LatLon(g) => Some(g),
            SourceGrid::Projected(_) => None,
        }
    }

    /// The projected grid, if it is one.
    pub fn projected(&self) -> Option<&ProjGrid> {
        match self {
            SourceGrid::Projected(g) => Some(g),
            SourceGrid::LatLon(_) => None,
        }
    }

    /// The part of the grid covering the box with a point to spare.
    pub(super) fn crop(&self, b: Bounds) -> Crop<SourceGrid> {
        match self {
            SourceGrid::LatLon(g) => g.crop(b).map(SourceGrid::LatLon),
            SourceGrid::Projected(g) => g.crop(b).map(SourceGrid::Projected),
        }
    }

    /// The whole grid as a window.
    pub(super) fn whole(&self) -> Crop<SourceGrid> {
        Crop::whole_of(self.clone(), self.ni(), self.nj())
    }
}

/// The grid of a submessage with `num_points` points and the map from the
/// file's scanning order to the stored order; `s3` is its section 3.
pub(super) fn read_source_grid<R>(
    sub: &grib::SubMessage<'_, R>,
    num_points: usize,
    s3: &[u8],
) -> Result<(SourceGrid, Placement), GridProblem> {
    // Octet 11: the length of the list of points per row (a reduced grid).
    if s3.get(10).is_some_and(|&n| n != 0) {
        return Err(GridProblem::Reduced(sub.grid_def().grid_tmpl_num()));
    }
    let num = sub.grid_def().grid_tmpl_num();
    match num {
        0 => read_grid(sub, num_points).map(|(g, p)| (SourceGrid::LatLon(g), p)),
        1 | 10 | 20 | 30 | 40 => {
            let tv = match GridDefinitionTemplateValues::try_from(sub.grid_def()) {
                Ok(tv) => tv,
                Err(e) => return Err(GridProblem::Bad(super::crate_err(e))),
            };
            let g = ProjGrid::read(&tv, num_points)?;
            let scan = grib::GridPointIndex::ij(&tv).map_err(|e| GridProblem::Bad(super::crate_err(e)))?;
            if scan.size_hint() != (num_points, Some(num_points)) {
                return Err(GridProblem::Bad(
                    "scanning order does not match the number of points".into(),
                ));
            }
            let placement = Placement::as_scanned(scan, g.ni, g.nj);
            Ok((SourceGrid::Projected(g), placement))
        }
        n => Err(GridProblem::NotLatLon(n, template_name(n))),
    }
}
