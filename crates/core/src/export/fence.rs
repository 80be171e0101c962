//! Blocked regions as polygons: the blocked cells near the route, merged.
//!
//! Cells are grouped into regions of edge-sharing neighbours; each region's
//! outline is traced along the cell edges into rings with the region on the
//! left, so outer rings run counter-clockwise and holes clockwise (in
//! longitude-latitude, the right-hand rule of RFC 7946). Where two cells of
//! one region touch only at a corner, the trace keeps them apart (it turns
//! left), so no ring crosses or touches itself. Points where the outline goes
//! straight on are dropped.

use std::collections::{BTreeMap, HashSet, VecDeque};

use crate::grid::PlanningGrid;
use crate::route::{Frame, Obstacles, Route};

/// One merged region.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Outer ring, counter-clockwise, as (lat, lon), closed (the first point
    /// repeated at the end).
    pub outer: Vec<(f64, f64)>,
    /// Holes, clockwise, closed.
    pub holes: Vec<Vec<(f64, f64)>>,
    /// Number of cells merged.
    pub cells: usize,
}

/// The regions of blocked cells within `near` cells (Chebyshev distance) of
/// a cell the route passes through.
pub fn regions(g: &PlanningGrid, route: &Route, near: usize) -> Vec<Region> {
    let obst = Obstacles::from_grid(g);
    let (rows, cols) = (g.rows as i64, g.cols as i64);
    let mut seeds = HashSet::new();
    for &(x, y) in &route.grid_points {
        let (c, r) = (x.round() as i64, y.round() as i64);
        let n = near as i64;
        for dr in -n..=n {
            for dc in -n..=n {
                let (rr, cc) = (r + dr, c + dc);
                if rr >= 0 && cc >= 0 && rr < rows && cc < cols && obst.blocked(rr, cc) {
                    seeds.insert((rr, cc));
                }
            }
        }
    }
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    let mut seeds: Vec<(i64, i64)> = seeds.into_iter().collect();
    seeds.sort_unstable();
    let frame = Frame::of(g);
    let mut out = Vec::new();
    for s in seeds {
        if seen.contains(&s) {
            continue;
        }
        // Flood the region over edge neighbours.
        let mut cells = HashSet::new();
        let mut queue = VecDeque::from([s]);
        seen.insert(s);
        while let Some((r, c)) = queue.pop_front() {
            cells.insert((r, c));
            for (dr, dc) in [(0, 1), (1, 0), (0, -1), (-1, 0)] {
                let n = (r + dr, c + dc);
                if n.0 >= 0 && n.1 >= 0 && n.0 < rows && n.1 < cols && obst.blocked(n.0, n.1) && seen.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        out.extend(trace(&cells, &frame));
    }
    out
}

type V = (i64, i64);

/// Rings of a set of cells, in doubled grid coordinates (corner (c + 1/2,
/// r + 1/2) is (2c + 1, 2r + 1)), then grouped into regions.
fn trace(cells: &HashSet<(i64, i64)>, frame: &Frame) -> Vec<Region> {
    // Directed boundary edges, region on the left.
    let mut out: BTreeMap<V, Vec<V>> = BTreeMap::new();
    let mut edges = 0;
    for &(r, c) in cells {
        let (x0, x1, y0, y1) = (2 * c - 1, 2 * c + 1, 2 * r - 1, 2 * r + 1);
        let mut add = |a: V, b: V| {
            out.entry(a).or_default().push(b);
            edges += 1;
        };
        if !cells.contains(&(r - 1, c)) {
            add((x0, y0), (x1, y0));
        }
        if !cells.contains(&(r, c + 1)) {
            add((x1, y0), (x1, y1));
        }
        if !cells.contains(&(r + 1, c)) {
            add((x1, y1), (x0, y1));
        }
        if !cells.contains(&(r, c - 1)) {
            add((x0, y1), (x0, y0));
        }
    }
    let mut rings: Vec<Vec<V>> = Vec::new();
    while let Some((&start, _)) = out.iter().find(|(_, v)| !v.is_empty()) {
        let mut ring = vec![start];
        let mut cur = start;
        let mut dir: Option<V> = None;
        for _ in 0..=edges {
            let Some(nexts) = out.get_mut(&cur) else { break };
            if nexts.is_empty() {
                break;
            }
            // Turn left where two ways leave a corner.
            let pick = match dir {
                Some(d) if nexts.len() > 1 => nexts
                    .iter()
                    .position(|&n| {
                        let e = (n.0 - cur.0, n.1 - cur.1);
                        d.0 * e.1 - d.1 * e.0 > 0
                    })
                    .unwrap_or(0),
                _ => 0,
            };
            let next = nexts.swap_remove(pick);
            dir = Some((next.0 - cur.0, next.1 - cur.1));
            cur = next;
            if cur == start {
                break;
            }
            ring.push(cur);
        }
        rings.push(simplify(ring));
    }
    let to_ll = |v: &V| frame.latlon((v.0 as f64 / 2.0, v.1 as f64 / 2.0));
    let closed = |ring: &[V]| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = ring.iter().map(to_ll).collect();
        if let Some(&f) = pts.first() {
            pts.push(f);
        }
        pts
    };
    let (outers, holes): (Vec<Vec<V>>, Vec<Vec<V>>) = rings.into_iter().partition(|r| area2(r) > 0);
    let mut regions: Vec<Region> = outers
        .iter()
        .map(|o| Region {
            outer: closed(o),
            holes: Vec::new(),
            cells: 0,
        })
        .collect();
    for h in &holes {
        // A point inside the hole: half a cell to the right of its first
        // edge (the region lies on the left of every edge).
        let (a, b) = (h[0], h[1 % h.len()]);
        let d = (b.0 - a.0, b.1 - a.1);
        let len = (d.0.abs() + d.1.abs()).max(1);
        let probe = (
            (a.0 + b.0) as f64 / 2.0 + d.1 as f64 / len as f64,
            (a.1 + b.1) as f64 / 2.0 - d.0 as f64 / len as f64,
        );
        if let Some(k) = outers.iter().position(|o| contains(o, probe)) {
            regions[k].holes.push(closed(h));
        }
    }
    for (k, o) in outers.iter().enumerate() {
        regions[k].cells = cells
            .iter()
            .filter(|&&(r, c)| contains(o, ((2 * c) as f64, (2 * r) as f64)))
            .count();
    }
    regions
}

/// Drops the corners where the ring goes straight on.
fn simplify(ring: Vec<V>) -> Vec<V> {
    let n = ring.len();
    if n < 4 {
        return ring;
    }
    (0..n)
        .filter(|&i| {
            let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
            (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
        })
        .map(|i| ring[i])
        .collect()
}

/// Twice the signed area (positive counter-clockwise).
fn area2(ring: &[V]) -> i64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum()
}

/// Even-odd test of a point against a ring.
fn contains(ring: &[V], p: (f64, f64)) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let (ax, ay, bx, by) = (a.0 as f64, a.1 as f64, b.0 as f64, b.1 as f64);
        if (ay > p.1) != (by > p.1) && p.0 < ax + (p.1 - ay) / (by - ay) * (bx - ax) {
            inside = !inside;
        }
    }
    inside
}

/// Whether (lat, lon) lies inside a closed ring of (lat, lon).
pub fn ring_contains(ring: &[(f64, f64)], lat: f64, lon: f64) -> bool {
    let mut inside = false;
    for w in ring.windows(2) {
        let ((ay, ax), (by, bx)) = (w[0], w[1]);
        if (ay > lat) != (by > lat) && lon < ax + (lat - ay) / (by - ay) * (bx - ax) {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        let g =
            crate::grid::testgrid::random(1, 6, 6, 0.0, crate::grid::testgrid::params(45.0, 4000.0, 8)).expect("grid");
        Frame::of(&g)
    }

    fn signed_area(ring: &[(f64, f64)]) -> f64 {
        ring.windows(2).map(|w| w[0].1 * w[1].0 - w[1].1 * w[0].0).sum::<f64>() / 2.0
    }

    #[test]
    fn a_block_of_cells_is_one_square() {
        let cells: HashSet<(i64, i64)> = [(1, 1), (1, 2), (2, 1), (2, 2)].into_iter().collect();
        let r = trace(&cells, &frame());
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].outer.len(), 5, "{:?}", r[0].outer);
        assert!(r[0].holes.is_empty());
        assert_eq!(r[0].cells, 4);
        assert!(signed_area(&r[0].outer) > 0.0, "counter-clockwise in lon-lat");
    }

    #[test]
    fn a_ring_of_cells_has_a_clockwise_hole() {
        let mut cells = HashSet::new();
        for r in 0..3 {
            for c in 0..3 {
                if (r, c) != (1, 1) {
                    cells.insert((r, c));
                }
            }
        }
        let r = trace(&cells, &frame());
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].holes.len(), 1);
        assert_eq!(r[0].holes[0].len(), 5);
        assert!(signed_area(&r[0].holes[0]) < 0.0);
        assert_eq!(r[0].cells, 8);
    }

    #[test]
    fn diagonal_neighbours_stay_apart() {
        // An L of three cells with a fourth touching its corner diagonally:
        // one region by edges is (0,0),(0,1),(1,0); (1,1) is not in it here,
        // but a set with two cells touching at a corner traces two rings.
        let cells: HashSet<(i64, i64)> = [(0, 0), (1, 1)].into_iter().collect();
        let r = trace(&cells, &frame());
        assert_eq!(r.len(), 2);
        assert!(r.iter().all(|x| x.outer.len() == 5 && x.cells == 1));
    }
}
