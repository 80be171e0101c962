//! A plan flown over levels and time (evolving weather, flight levels):
//! the grid its route is built and checked on, and the altitude and time
//! the plan gives each route point.
//!
//! The planners of the time-dependent graph decide, per path point, a level
//! and an arrival time; a move may be flown only where both its cells are
//! free at both its levels in every product of its window. The route of
//! such a plan is built on one grid whose cells are what the plan meets
//! there ([`flown_grid`]): a cell takes its weather from the (level,
//! product) in force at the nearest path point, and is blocked where any of
//! the (level, product) pairs of the moves beside that point blocks it. A
//! cell the plan flies is then blocked only if the plan itself is not
//! feasible; a cell convective at a level the plan does not fly there is
//! not an obstacle. [`profile`] then reads each route point's altitude and
//! time off the path: projected on the grid path's segment it lies along,
//! the level and time interpolated along that move.

use super::Route;
use super::waypoints::Profile;
use crate::grid::PlanningGrid;
use crate::meteo::Infeasible;

/// One point of a timed plan: its cell, the altitude flown there (m AMSL)
/// and the arrival time (hours after take-off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedPoint {
    pub cell: usize,
    pub alt_m: f64,
    pub t_h: f64,
}

/// The grid a timed plan's route is built on. `at_point[i]` is the grid (of
/// the level and product) in force at path point `i`; `over_move[j]` the
/// grids the move from point `j` to `j + 1` must be clear in (both its
/// levels, every product of its window). The base grid gives the layout,
/// the endpoints, the operator's hazards and the flight state.
pub fn flown_grid(
    base: &PlanningGrid,
    path: &[usize],
    at_point: &[&PlanningGrid],
    over_move: &[Vec<&PlanningGrid>],
) -> PlanningGrid {
    if path.is_empty() || at_point.len() != path.len() {
        return base.clone();
    }
    let rc: Vec<(i64, i64)> = path
        .iter()
        .map(|&i| {
            let (r, c) = base.rc(i);
            (r as i64, c as i64)
        })
        .collect();
    let mut cells = Vec::with_capacity(base.n_cells());
    let mut nearest: Vec<usize> = Vec::new();
    for idx in 0..base.n_cells() {
        let (r, c) = base.rc(idx);
        let (r, c) = (r as i64, c as i64);
        let d = |k: usize| (rc[k].0 - r).abs().max((rc[k].1 - c).abs());
        let best = (0..path.len()).map(d).min().unwrap_or(0);
        nearest.clear();
        nearest.extend((0..path.len()).filter(|&k| d(k) == best));
        let mut cell = at_point[nearest[0]].cells[idx];
        let grids = nearest.iter().flat_map(|&k| {
            let before = k.checked_sub(1).and_then(|j| over_move.get(j));
            let after = over_move.get(k);
            std::iter::once(at_point[k])
                .chain(before.into_iter().flatten().copied())
                .chain(after.into_iter().flatten().copied())
        });
        let mut blocked = None;
        for g in grids {
            if let Some(b) = g.cells[idx].blocked {
                blocked = Some(b);
                break;
            }
        }
        if base.cells[idx].blocked == Some(Infeasible::Hazard) {
            blocked = Some(Infeasible::Hazard);
        }
        cell.blocked = blocked;
        cells.push(cell);
    }
    base.with_cells(cells)
}

/// Each route point's altitude and time from the timed path it was built
/// from, and the route points that must be waypoints: the two ends of
/// every level change (the route points nearest the move's two cells, at
/// the move's two levels exactly).
pub fn profile(g: &PlanningGrid, route: &Route, points: &[TimedPoint]) -> Profile {
    let n = route.grid_points.len();
    if n == 0 || points.is_empty() {
        return Profile::default();
    }
    let verts: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let (r, c) = g.rc(p.cell);
            (c as f64, r as f64)
        })
        .collect();
    let segs = verts.len().saturating_sub(1);
    // (segment, fraction along it) of each route point, in order along
    // the path.
    let mut at: Vec<(usize, f64)> = Vec::with_capacity(n);
    let mut j = 0;
    for &p in &route.grid_points {
        if segs == 0 {
            at.push((0, 0.0));
            continue;
        }
        let mut best = (f64::INFINITY, j, 0.0);
        for s in j..(j + 3).min(segs) {
            let (f, d) = project(p, verts[s], verts[s + 1]);
            if d < best.0 - 1e-12 {
                best = (d, s, f);
            }
        }
        j = best.1;
        at.push((best.1, best.2));
    }
    let value = |s: usize, f: f64, v: &dyn Fn(&TimedPoint) -> f64| {
        let a = v(&points[s]);
        match points.get(s + 1) {
            Some(b) => a + f * (v(b) - a),
            None => a,
        }
    };
    let mut alt: Vec<f64> = at
        .iter()
        .map(|&(s, f)| value(s, f, &|p: &TimedPoint| p.alt_m))
        .collect();
    let mut t: Vec<f64> = at.iter().map(|&(s, f)| value(s, f, &|p: &TimedPoint| p.t_h)).collect();
    let (first, last) = (points[0], points[points.len() - 1]);
    alt[0] = first.alt_m;
    t[0] = first.t_h;
    alt[n - 1] = last.alt_m;
    t[n - 1] = last.t_h;
    // The route point nearest each path point, among those along the
    // segments beside it.
    let near = |v: usize| -> usize {
        let mut best = (f64::INFINITY, if v == 0 { 0 } else { n - 1 });
        for (k, &(s, _)) in at.iter().enumerate() {
            if s + 1 == v || s == v || (v == 0 && k == 0) {
                let p = route.grid_points[k];
                let d = (p.0 - verts[v].0).hypot(p.1 - verts[v].1);
                if d < best.0 {
                    best = (d, k);
                }
            }
        }
        best.1
    };
    let mut forced = Vec::new();
    for s in 0..segs {
        if points[s].alt_m != points[s + 1].alt_m {
            for v in [s, s + 1] {
                let k = near(v);
                alt[k] = points[v].alt_m;
                forced.push(k);
            }
        }
    }
    forced.sort_unstable();
    forced.dedup();
    Profile {
        alt_amsl_m: alt,
        t_h: t,
        forced,
    }
}

/// The fraction along segment a-b of the foot of p (clamped to the
/// segment) and p's distance from it.
fn project(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let f = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (x, y) = (a.0 + f * dx, a.1 + f * dy);
    (f, (p.0 - x).hypot(p.1 - y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    /// A clear 8 x 10 grid and the path along row 4 from column 1 to 8.
    fn setup() -> (PlanningGrid, Vec<usize>) {
        let g = testgrid::random(3, 8, 10, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let path = (1..=8).map(|c| 4 * g.cols + c).collect();
        (g, path)
    }

    #[test]
    fn a_cell_blocked_only_at_a_level_the_plan_does_not_fly_there_is_free() {
        let (g, path) = setup();
        let idx = 4 * g.cols + 5;
        let mut other = g.clone();
        other.cells[idx].blocked = Some(Infeasible::Convection);
        // The plan flies `other`'s level at its first three points (far
        // from the cell) and `g`'s everywhere else.
        let at: Vec<&PlanningGrid> = (0..path.len()).map(|k| if k < 3 { &other } else { &g }).collect();
        let moves: Vec<Vec<&PlanningGrid>> = (0..path.len() - 1).map(|k| vec![at[k], at[k + 1]]).collect();
        let flown = flown_grid(&g, &path, &at, &moves);
        assert_eq!(flown.cells[idx].blocked, None);
        // A level change on the move out of the cell meets `other` there.
        let mut climbing = moves.clone();
        climbing[4].push(&other);
        let flown = flown_grid(&g, &path, &at, &climbing);
        assert_eq!(flown.cells[idx].blocked, Some(Infeasible::Convection));
    }

    #[test]
    fn the_profile_keeps_both_ends_of_a_level_change_at_their_levels() {
        let (g, path) = setup();
        let points: Vec<TimedPoint> = path
            .iter()
            .enumerate()
            .map(|(k, &cell)| TimedPoint {
                cell,
                alt_m: if k < 4 { 6000.0 } else { 7500.0 },
                t_h: 0.25 * k as f64,
            })
            .collect();
        let route = crate::route::build(&g, &path);
        assert!(route.fallback.is_none(), "{:?}", route.fallback);
        let p = profile(&g, &route, &points);
        assert_eq!(p.alt_amsl_m.len(), route.points.len());
        assert_eq!(p.forced.len(), 2, "{:?}", p.forced);
        assert_eq!(p.alt_amsl_m[p.forced[0]], 6000.0);
        assert_eq!(p.alt_amsl_m[p.forced[1]], 7500.0);
        assert!(p.alt_amsl_m[..p.forced[0]].iter().all(|&a| a == 6000.0));
        assert!(p.alt_amsl_m[p.forced[1]..].iter().all(|&a| a == 7500.0));
        assert_eq!(p.t_h[0], 0.0);
        assert_eq!(p.t_h[p.t_h.len() - 1], 1.75);
        assert!(p.t_h.windows(2).all(|w| w[1] >= w[0]), "{:?}", p.t_h);
    }
}
