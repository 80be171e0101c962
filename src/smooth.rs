//! Cubic B-spline smoothing of a path, formulas (28)-(29).
//!
//! The path's cell centres are the control points of a uniform cubic
//! B-spline. The first and last points are tripled, which clamps the curve to
//! start and destination (the segment over P0, P0, P0, P1 starts exactly at
//! P0). Each segment is evaluated with the uniform basis of formula (29):
//!
//! ```text
//! P(t) = [(1-t)^3 P_i + (3t^3 - 6t^2 + 4) P_i+1 + (-3t^3 + 3t^2 + 3t + 1) P_i+2 + t^3 P_i+3] / 6
//! ```
//!
//! The curve is computed in grid coordinates (column, row), so it maps to
//! latitude and longitude linearly. It is then checked against the grid: a
//! curve that cuts the corner of a blocked cell (C4/C5) is reported, since
//! the control polygon's clearance does not carry over to the curve.

use crate::grid::PlanningGrid;

/// A smoothed path.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// Points of the curve as (lat, lon), start and destination included.
    pub points: Vec<(f64, f64)>,
    /// Cells the curve passes over that may not be flown (none when clear).
    pub blocked_cells: Vec<usize>,
}

impl Smoothed {
    /// Whether the curve stays clear of C4/C5 (and other blocked) cells.
    pub fn clear(&self) -> bool {
        self.blocked_cells.is_empty()
    }
}

/// Checks per segment, beyond the output samples, for blocked cells.
const CHECK_PER_SEGMENT: usize = 32;

/// Smooths `path` (cell indices) with `samples` points per segment.
pub fn smooth(grid: &PlanningGrid, path: &[usize], samples: usize) -> Smoothed {
    if path.is_empty() {
        return Smoothed {
            points: Vec::new(),
            blocked_cells: Vec::new(),
        };
    }
    let ctrl: Vec<(f64, f64)> = path
        .iter()
        .map(|&i| {
            let (r, c) = grid.rc(i);
            (c as f64, r as f64)
        })
        .collect();
    let points = curve(&ctrl, samples.max(1));
    let dense = curve(&ctrl, CHECK_PER_SEGMENT);
    let mut blocked_cells = Vec::new();
    let exempt = grid.params.exempt_endpoints;
    for &(x, y) in &dense {
        let (c, r) = (x.round().max(0.0) as usize, y.round().max(0.0) as usize);
        if r >= grid.rows || c >= grid.cols {
            continue;
        }
        let idx = r * grid.cols + c;
        if exempt && (idx == grid.start || idx == grid.dest) {
            continue;
        }
        if grid.cells[idx].blocked.is_some() && !blocked_cells.contains(&idx) {
            blocked_cells.push(idx);
        }
    }
    let to_latlon = |(x, y): (f64, f64)| (interp(&grid.lat, y), interp(&grid.lon, x));
    Smoothed {
        points: points.into_iter().map(to_latlon).collect(),
        blocked_cells,
    }
}

/// The clamped uniform cubic B-spline through control points `p`, with
/// `samples` points per segment (the last point included once).
pub fn curve(p: &[(f64, f64)], samples: usize) -> Vec<(f64, f64)> {
    match p.len() {
        0 => return Vec::new(),
        1 => return vec![p[0]],
        _ => {}
    }
    let mut q = Vec::with_capacity(p.len() + 4);
    q.push(p[0]);
    q.push(p[0]);
    q.extend_from_slice(p);
    q.push(p[p.len() - 1]);
    q.push(p[p.len() - 1]);
    let mut out = Vec::new();
    for s in 0..q.len() - 3 {
        for k in 0..samples {
            let t = k as f64 / samples as f64;
            out.push(point(&q[s..s + 4], t));
        }
    }
    out.push(p[p.len() - 1]);
    out
}

fn point(q: &[(f64, f64)], t: f64) -> (f64, f64) {
    let t2 = t * t;
    let t3 = t2 * t;
    let b = [
        (1.0 - t).powi(3) / 6.0,
        (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
        t3 / 6.0,
    ];
    let x = b[0] * q[0].0 + b[1] * q[1].0 + b[2] * q[2].0 + b[3] * q[3].0;
    let y = b[0] * q[0].1 + b[1] * q[1].1 + b[2] * q[2].1 + b[3] * q[3].1;
    (x, y)
}

/// Linear interpolation of a regular axis at a fractional index.
fn interp(axis: &[f64], x: f64) -> f64 {
    if axis.len() < 2 {
        return axis.first().copied().unwrap_or(f64::NAN);
    }
    let step = axis[1] - axis[0];
    axis[0] + step * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_sums_to_one_and_curve_is_clamped() {
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let q = [(1.0, 1.0); 4];
            let (x, y) = point(&q, t);
            assert!((x - 1.0).abs() < 1e-12 && (y - 1.0).abs() < 1e-12);
        }
        let p = [(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (3.0, 1.0)];
        let c = curve(&p, 8);
        assert_eq!(c.first(), Some(&(0.0, 0.0)));
        assert_eq!(c.last(), Some(&(3.0, 1.0)));
        // A straight polygon stays straight.
        let line = curve(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)], 5);
        assert!(line.iter().all(|(x, y)| (x - y).abs() < 1e-12));
        // The curve stays in the control polygon's convex hull.
        assert!(
            c.iter()
                .all(|&(x, y)| (0.0..=3.0).contains(&x) && (0.0..=1.0).contains(&y))
        );
    }

    #[test]
    fn corner_cutting_is_reported() {
        use crate::grid::testgrid;
        let mut g = testgrid::random(11, 5, 5, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        g.set_endpoints(0, 14).expect("endpoints");
        // East, north-east, north-east, east: the curve cuts below the
        // second diagonal, over the cell (row 1, col 3).
        let path = [0, 1, 7, 13, 14];
        assert!(g.evaluate(&path).connected);
        assert!(smooth(&g, &path, 8).clear());
        g.set_hazard(8, true);
        assert!(g.evaluate(&path).feasible(), "the polygon itself stays clear");
        let s = smooth(&g, &path, 8);
        assert!(!s.clear(), "the curve cuts over (1, 3)");
        assert_eq!(s.blocked_cells, vec![8]);
    }
}
