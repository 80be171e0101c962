//! Facts about a path on a grid that a lesson's claims check: whether the
//! path passes a cell, and the strongest wind it meets.

use super::PlanningGrid;

/// The wind speed of a cell (m/s); NaN where the cell has no data.
pub fn wind_ms(grid: &PlanningGrid, cell: usize) -> f64 {
    grid.cells.get(cell).map_or(f64::NAN, |c| c.u_ms.hypot(c.v_ms))
}

/// The direction the wind of a cell blows from (degrees, 0 = north, 90 =
/// east), as a forecast gives it; NaN where the cell has no data.
pub fn wind_from_deg(grid: &PlanningGrid, cell: usize) -> f64 {
    grid.cells
        .get(cell)
        .map_or(f64::NAN, |c| (-c.u_ms).atan2(-c.v_ms).to_degrees().rem_euclid(360.0))
}

/// Whether `path` passes through `cell`.
pub fn passes(path: &[usize], cell: usize) -> bool {
    path.contains(&cell)
}

/// The strongest wind a path meets: the cell and its speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrongestWind {
    pub cell: usize,
    pub speed_ms: f64,
    pub from_deg: f64,
}

/// The strongest wind on the cells of `path` (`None` for an empty path or
/// one with no wind data).
pub fn strongest_wind(grid: &PlanningGrid, path: &[usize]) -> Option<StrongestWind> {
    path.iter()
        .map(|&cell| StrongestWind {
            cell,
            speed_ms: wind_ms(grid, cell),
            from_deg: wind_from_deg(grid, cell),
        })
        .filter(|w| w.speed_ms.is_finite())
        // The first of equal maxima, so the answer does not depend on order
        // beyond the path's own.
        .fold(None, |best: Option<StrongestWind>, w| match best {
            Some(b) if b.speed_ms >= w.speed_ms => Some(b),
            _ => Some(w),
        })
}

/// How many of `a`'s cells `b` does not pass (0: `b` covers `a`).
pub fn cells_not_shared(a: &[usize], b: &[usize]) -> usize {
    a.iter().filter(|c| !b.contains(c)).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    #[test]
    fn the_strongest_wind_is_found_on_the_path_only() {
        let mut g = testgrid::random(1, 3, 4, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("a grid");
        for (i, c) in g.cells.iter_mut().enumerate() {
            c.u_ms = i as f64;
            c.v_ms = 0.0;
        }
        let w = strongest_wind(&g, &[0, 1, 5]).expect("a wind");
        assert_eq!((w.cell, w.speed_ms), (5, 5.0));
        // A westerly (u > 0) blows from the west.
        assert!((w.from_deg - 270.0).abs() < 1e-9, "{}", w.from_deg);
        assert!(strongest_wind(&g, &[]).is_none());
        assert!(passes(&[0, 1, 5], 5) && !passes(&[0, 1, 5], 11));
        assert_eq!(cells_not_shared(&[0, 1, 5], &[0, 4, 5]), 1);
    }
}
