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

use nalgebra::{Matrix4, Matrix4x2, RowVector4};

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

/// The uniform cubic B-spline basis matrix of formula (29): a segment over
/// control points G = [P_i; P_i+1; P_i+2; P_i+3] (rows) is
/// `P(t) = [t^3, t^2, t, 1] * M * G`.
pub fn bspline_basis() -> Matrix4<f64> {
    Matrix4::new(
        -1.0, 3.0, -3.0, 1.0, //
        3.0, -6.0, 3.0, 0.0, //
        -3.0, 0.0, 3.0, 0.0, //
        1.0, 4.0, 1.0, 0.0,
    ) / 6.0
}

/// The matrix that turns a uniform B-spline segment's control points into
/// the Bezier control points of the same cubic: `B = C * G`.
pub fn bspline_to_bezier() -> Matrix4<f64> {
    Matrix4::new(
        1.0, 4.0, 1.0, 0.0, //
        0.0, 4.0, 2.0, 0.0, //
        0.0, 2.0, 4.0, 0.0, //
        0.0, 1.0, 4.0, 1.0,
    ) / 6.0
}

/// The four control points of segment `s` of the clamped curve over `p`, as
/// the rows of a 4 x 2 matrix. The control polygon is `p` with its first and
/// last points tripled.
pub fn segment(p: &[(f64, f64)], s: usize) -> Matrix4x2<f64> {
    let n = p.len() as isize;
    let at = |k: isize| p[(s as isize + k - 2).clamp(0, n - 1) as usize];
    let (a, b, c, d) = (at(0), at(1), at(2), at(3));
    Matrix4x2::new(a.0, a.1, b.0, b.1, c.0, c.1, d.0, d.1)
}

/// Number of segments of the clamped curve over `n` control points.
pub fn segments(n: usize) -> usize {
    if n < 2 { 0 } else { n + 1 }
}

/// The weights of the four control points at `t`: formula (29)'s basis
/// functions, the row `[t^3, t^2, t, 1] * M` of [`bspline_basis`] (written
/// out, so the curve is the same to the last bit as the closed forms).
pub fn weights(t: f64) -> RowVector4<f64> {
    let t2 = t * t;
    let t3 = t2 * t;
    RowVector4::new(
        (1.0 - t).powi(3) / 6.0,
        (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
        t3 / 6.0,
    )
}

/// The clamped uniform cubic B-spline through control points `p`, with
/// `samples` points per segment (the last point included once): each point
/// is the weight row times the segment's 4 x 2 matrix of control points.
pub fn curve(p: &[(f64, f64)], samples: usize) -> Vec<(f64, f64)> {
    match p.len() {
        0 => return Vec::new(),
        1 => return vec![p[0]],
        _ => {}
    }
    let mut out = Vec::with_capacity(segments(p.len()) * samples + 1);
    for s in 0..segments(p.len()) {
        let g = segment(p, s);
        for k in 0..samples {
            let q = weights(k as f64 / samples as f64) * g;
            out.push((q[0], q[1]));
        }
    }
    out.push(p[p.len() - 1]);
    out
}

/// The Bezier control points of segment `s` of the clamped curve over `p`.
pub fn bezier(p: &[(f64, f64)], s: usize) -> [(f64, f64); 4] {
    let b = bspline_to_bezier() * segment(p, s);
    [
        (b[(0, 0)], b[(0, 1)]),
        (b[(1, 0)], b[(1, 1)]),
        (b[(2, 0)], b[(2, 1)]),
        (b[(3, 0)], b[(3, 1)]),
    ]
}

/// The point of the cubic Bezier `b` at `t`.
pub fn bezier_point(b: &[(f64, f64); 4], t: f64) -> (f64, f64) {
    let u = 1.0 - t;
    let w = [u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t];
    (
        w[0] * b[0].0 + w[1] * b[1].0 + w[2] * b[2].0 + w[3] * b[3].0,
        w[0] * b[0].1 + w[1] * b[1].1 + w[2] * b[2].1 + w[3] * b[3].1,
    )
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
        // The basis functions sum to one and agree with formula (29)'s
        // closed forms for every t.
        let m = bspline_basis();
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let w = RowVector4::new(t * t * t, t * t, t, 1.0) * m;
            assert!((w.sum() - 1.0).abs() < 1e-12);
            let closed = weights(t);
            for i in 0..4 {
                assert!((w[i] - closed[i]).abs() < 1e-15, "t {t} i {i}");
            }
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
    fn bezier_form_is_the_same_cubic() {
        let p = [(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (3.0, 1.0), (3.0, 2.5)];
        let c = curve(&p, 4);
        for s in 0..segments(p.len()) {
            let b = bezier(&p, s);
            for k in 0..4 {
                let (x, y) = bezier_point(&b, k as f64 / 4.0);
                let (cx, cy) = c[s * 4 + k];
                assert!(
                    (x - cx).abs() < 1e-12 && (y - cy).abs() < 1e-12,
                    "segment {s} sample {k}"
                );
            }
        }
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
