//! Clearance: which cells the route may not enter, and exact tests of
//! curves and straight pieces against them.
//!
//! Everything here works in grid coordinates: x is the fractional column,
//! y the fractional row, so that a cell (r, c) is the square
//! [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5] and latitude and longitude are
//! linear in (y, x). "Clear" means no point lies inside a blocked square by
//! more than [`CLEAR_TOL`] (a point on a square's edge is clear: a diagonal
//! grid move passes exactly through the corner two blocked cells share).

use crate::grid::PlanningGrid;
use crate::meteo::Infeasible;

/// How far (grid units) a point may lie inside a blocked square and still
/// count as clear: 1e-4 of a cell, about 2.5 m at 0.25 degrees. It absorbs
/// rounding and the metres by which a great circle and the straight line in
/// latitude and longitude differ where a route passes a cell corner.
pub const CLEAR_TOL: f64 = 1e-4;

/// Depth of the Bezier subdivision before a curve that keeps touching a
/// square counts as not certified.
const MAX_DEPTH: u32 = 18;

type P = (f64, f64);

/// The blocked cells of a grid, as the route sees them.
#[derive(Debug, Clone)]
pub struct Obstacles {
    pub rows: usize,
    pub cols: usize,
    blocked: Vec<bool>,
}

impl Obstacles {
    /// Every cell the grid's planners may not enter: C4, C5, no data, below
    /// the ground, operator and sudden hazards in force, with the grid's own
    /// exemptions (start and destination when the mission exempts them,
    /// except from hazards; the start of a replan in flight).
    pub fn from_grid(g: &PlanningGrid) -> Obstacles {
        let blocked = (0..g.n_cells())
            .map(|idx| {
                let b = g.cells[idx].blocked;
                let exempt = (g.in_flight && idx == g.start)
                    || (g.params.exempt_endpoints
                        && (idx == g.start || idx == g.dest)
                        && b != Some(Infeasible::Hazard));
                b.is_some() && !exempt
            })
            .collect();
        Obstacles {
            rows: g.rows,
            cols: g.cols,
            blocked,
        }
    }

    /// Whether cell (r, c) is blocked; everything off the grid is (there is
    /// no weather there).
    pub fn blocked(&self, r: i64, c: i64) -> bool {
        if r < 0 || c < 0 || r as usize >= self.rows || c as usize >= self.cols {
            return true;
        }
        self.blocked[r as usize * self.cols + c as usize]
    }

    pub fn is_blocked_idx(&self, idx: usize) -> bool {
        self.blocked.get(idx).copied().unwrap_or(true)
    }

    /// Blocked cells whose squares, grown by `m`, meet the box.
    fn near_box(&self, lo: P, hi: P, m: f64, out: &mut Vec<(i64, i64)>) {
        out.clear();
        let c0 = (lo.0 - 0.5 - m).ceil() as i64;
        let c1 = (hi.0 + 0.5 + m).floor() as i64;
        let r0 = (lo.1 - 0.5 - m).ceil() as i64;
        let r1 = (hi.1 + 0.5 + m).floor() as i64;
        for r in r0..=r1 {
            for c in c0..=c1 {
                if self.blocked(r, c) {
                    out.push((r, c));
                }
            }
        }
    }

    /// Whether the point lies inside a blocked square grown by `m` (a
    /// negative `m` shrinks it).
    pub fn point_inside(&self, p: P, m: f64) -> bool {
        let (c, r) = (p.0.round() as i64, p.1.round() as i64);
        for dr in -1..=1 {
            for dc in -1..=1 {
                let (rr, cc) = (r + dr, c + dc);
                if self.blocked(rr, cc) && inside_square(p, rr, cc, m) {
                    return true;
                }
            }
        }
        false
    }

    /// Whether the straight piece from `a` to `b` stays out of every blocked
    /// square shrunk by [`CLEAR_TOL`].
    pub fn segment_clear(&self, a: P, b: P) -> bool {
        self.hull_clear(&[a, b], -CLEAR_TOL)
    }

    /// Whether the convex hull of `pts` misses every blocked square grown
    /// by `m`.
    fn hull_clear(&self, pts: &[P], m: f64) -> bool {
        let (lo, hi) = bbox(pts);
        let mut cells = Vec::new();
        self.near_box(lo, hi, m, &mut cells);
        cells.iter().all(|&(r, c)| separated(pts, square(r, c, m)))
    }

    /// Whether the cubic Bezier `b` stays out of every blocked square grown
    /// by `m` (negative: shrunk), certified by subdivision: each piece's
    /// control hull misses the squares, or the piece is split until it does.
    /// A curve that truly enters a square, or keeps within 1/2^18 of a cell
    /// of one, is not certified.
    pub fn bezier_clear(&self, b: &[P; 4], m: f64) -> bool {
        let (lo, hi) = bbox(b);
        let mut cells = Vec::new();
        self.near_box(lo, hi, m, &mut cells);
        if cells.is_empty() {
            return true;
        }
        let squares: Vec<[f64; 4]> = cells.iter().map(|&(r, c)| square(r, c, m)).collect();
        certify(b, &squares, MAX_DEPTH)
    }
}

fn certify(b: &[P; 4], squares: &[[f64; 4]], depth: u32) -> bool {
    let touching: Vec<[f64; 4]> = squares.iter().copied().filter(|s| !separated(b, *s)).collect();
    if touching.is_empty() {
        return true;
    }
    let mid = crate::smooth::bezier_point(b, 0.5);
    if touching
        .iter()
        .any(|s| mid.0 > s[0] && mid.0 < s[2] && mid.1 > s[1] && mid.1 < s[3])
    {
        return false;
    }
    if depth == 0 {
        return false;
    }
    let (l, r) = split(b);
    certify(&l, &touching, depth - 1) && certify(&r, &touching, depth - 1)
}

/// De Casteljau split at t = 1/2.
fn split(b: &[P; 4]) -> ([P; 4], [P; 4]) {
    let m = |p: P, q: P| ((p.0 + q.0) * 0.5, (p.1 + q.1) * 0.5);
    let (p01, p12, p23) = (m(b[0], b[1]), m(b[1], b[2]), m(b[2], b[3]));
    let (p012, p123) = (m(p01, p12), m(p12, p23));
    let c = m(p012, p123);
    ([b[0], p01, p012, c], [c, p123, p23, b[3]])
}

/// The square of cell (r, c) grown by `m`: [x0, y0, x1, y1].
fn square(r: i64, c: i64, m: f64) -> [f64; 4] {
    let (x, y) = (c as f64, r as f64);
    [x - 0.5 - m, y - 0.5 - m, x + 0.5 + m, y + 0.5 + m]
}

fn inside_square(p: P, r: i64, c: i64, m: f64) -> bool {
    let s = square(r, c, m);
    p.0 > s[0] && p.0 < s[2] && p.1 > s[1] && p.1 < s[3]
}

fn bbox(pts: &[P]) -> (P, P) {
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in pts {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    (lo, hi)
}

/// Whether the convex hull of `pts` and the open square `s` are disjoint
/// (touching counts as disjoint): the separating-axis test on the square's
/// axes and on the lines through every pair of points (which include the
/// hull's edges, also for a degenerate hull).
fn separated(pts: &[P], s: [f64; 4]) -> bool {
    let (lo, hi) = bbox(pts);
    if hi.0 <= s[0] || lo.0 >= s[2] || hi.1 <= s[1] || lo.1 >= s[3] {
        return true;
    }
    let corners = [(s[0], s[1]), (s[2], s[1]), (s[2], s[3]), (s[0], s[3])];
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            let (a, b) = (pts[i], pts[j]);
            let d = (b.0 - a.0, b.1 - a.1);
            let len = (d.0 * d.0 + d.1 * d.1).sqrt();
            if len < 1e-12 {
                continue;
            }
            let side = |p: P| (d.0 * (p.1 - a.1) - d.1 * (p.0 - a.0)) / len;
            let (mut pmin, mut pmax) = (f64::INFINITY, f64::NEG_INFINITY);
            for &p in pts {
                let v = side(p);
                pmin = pmin.min(v);
                pmax = pmax.max(v);
            }
            let (mut smin, mut smax) = (f64::INFINITY, f64::NEG_INFINITY);
            for &p in &corners {
                let v = side(p);
                smin = smin.min(v);
                smax = smax.max(v);
            }
            if smin >= pmax - 1e-15 || smax <= pmin + 1e-15 {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obstacles(rows: usize, cols: usize, blocked: &[(usize, usize)]) -> Obstacles {
        let mut b = vec![false; rows * cols];
        for &(r, c) in blocked {
            b[r * cols + c] = true;
        }
        Obstacles { rows, cols, blocked: b }
    }

    #[test]
    fn a_diagonal_between_two_blocked_corners_is_clear() {
        let o = obstacles(4, 4, &[(1, 2), (2, 1)]);
        assert!(o.segment_clear((1.0, 1.0), (2.0, 2.0)));
        // Off the diagonal by a hundredth of a cell it is not.
        assert!(!o.segment_clear((1.0, 1.02), (2.0, 2.02)));
        // A straight Bezier on the diagonal is certified clear.
        let line = [(1.0, 1.0), (1.3, 1.3), (1.7, 1.7), (2.0, 2.0)];
        assert!(o.bezier_clear(&line, -CLEAR_TOL));
    }

    #[test]
    fn bezier_certification_sees_a_corner_cut() {
        let o = obstacles(4, 4, &[(2, 1)]);
        // From (1,1) east then north-east, cutting inside the corner.
        let cut = [(0.5, 1.0), (1.2, 1.0), (1.2, 1.8), (1.2, 2.4)];
        assert!(!o.bezier_clear(&cut, 0.0));
        let o2 = obstacles(4, 4, &[(0, 3)]);
        assert!(o2.bezier_clear(&cut, 0.0));
        // Growing the squares makes a near miss count.
        let near = [(0.0, 1.0), (0.4, 1.0), (0.8, 1.0), (1.0, 1.0)];
        let o3 = obstacles(4, 4, &[(2, 0)]);
        assert!(o3.bezier_clear(&near, 0.0));
        assert!(!o3.bezier_clear(&near, 0.6));
    }

    #[test]
    fn off_grid_counts_as_blocked() {
        let o = obstacles(3, 3, &[]);
        assert!(o.blocked(-1, 0) && o.blocked(0, 3));
        assert!(!o.point_inside((2.4, 2.4), 0.0));
        assert!(o.point_inside((2.6, 1.0), 0.0));
    }
}
