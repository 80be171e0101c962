//! The route: the curve the aircraft flies, built from a planner's grid
//! path (DESIGN section 7).
//!
//! The grid path is what the planners search; its corners are sharp and its
//! turns are measured on grid vectors. The route is the cubic B-spline of
//! [`crate::smooth`] over the path's cell centres, repaired wherever it comes
//! near a blocked cell or turns too sharply:
//!
//! - **Repair.** A repaired corner's single control point (the cell centre)
//!   is replaced by points on a circular fillet that lies inside the corner
//!   cell: two points on the incoming leg, the arc between the tangent points
//!   (at most 7/8 of the way from the centre to the cell's edge along each
//!   leg), two points on the outgoing leg. Every four consecutive control
//!   points then either lie on one leg or inside one free cell, so by the
//!   B-spline's convex-hull property the curve there stays in the cells the
//!   grid path already flies through. The fillet's radius is at least
//!   p_min / (0.9 phi_max), so the curve turns by less than phi_max over
//!   any stretch of p_min.
//! - **Which corners.** Each segment of the curve is certified: its Bezier
//!   form is subdivided until every piece's control hull misses every
//!   blocked square grown by a tenth of a cell (pieces built from repaired
//!   corners only need to miss the squares themselves), and its curvature,
//!   in km on the local east-north plane, is at most 0.95 phi_max / p_min.
//!   A segment that fails repairs the unrepaired corners it depends on; this
//!   repeats until every segment passes. A segment made only of repaired
//!   corners that still fails (a fillet too tight for the turn limit, a
//!   knight move across a blocked cell) cannot be repaired here: the route
//!   then falls back to the grid path and says why.
//! - **Checks.** The result is sampled at least every 0.5 km and checked
//!   again independently of the construction: every piece between samples
//!   misses every blocked square (exactly, in latitude and longitude), the
//!   true heading (great-circle bearing) changes by at most phi_max over any
//!   stretch of p_min (all the turning counted, left and right, including
//!   the great circles' own change of bearing), and the length is within
//!   L_max.
//!
//! Length, flight time (the ground speed of formula (12), or the wind
//! triangle, in the cell each piece crosses, along its true heading) and risk
//! degree are computed on the curve; see [`Route::metrics`].

pub mod clear;
pub mod profile;
pub mod waypoints;

use serde::Serialize;

use crate::geo::LatLon;
use crate::geo::sphere::{
    EARTH_RADIUS_KM, bearing_change_deg, bearing_to_theta, final_bearing_deg, haversine_km, initial_bearing_deg,
};
use crate::grid::{Metrics, PlanningGrid};
use crate::meteo;
use crate::smooth;
pub use clear::Obstacles;

type P = (f64, f64);

/// Margin (grid units) within which the smoothed curve counts as near a
/// blocked cell and is repaired.
pub const NEAR_CELLS: f64 = 0.1;
/// Largest distance (km) between two samples of the route.
pub const SAMPLE_KM: f64 = 0.5;
/// Share of the turn limit the construction aims for.
const CURVATURE_SHARE: f64 = 0.95;
/// Share of the turn limit a fillet's radius allows at most.
const FILLET_SHARE: f64 = 0.9;

/// Grid coordinates (fractional column, row) to and from latitude and
/// longitude, and the local scale in km.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    lat0: f64,
    dlat: f64,
    lon0: f64,
    dlon: f64,
}

impl Frame {
    pub fn of(g: &PlanningGrid) -> Frame {
        let step = |a: &[f64]| if a.len() > 1 { a[1] - a[0] } else { 1.0 };
        Frame {
            lat0: g.lat[0],
            dlat: step(&g.lat),
            lon0: g.lon[0],
            dlon: step(&g.lon),
        }
    }

    /// (lat, lon) of grid point (x, y).
    pub fn latlon(&self, p: P) -> (f64, f64) {
        (self.lat0 + p.1 * self.dlat, self.lon0 + p.0 * self.dlon)
    }

    /// Grid point (x, y) of (lat, lon).
    pub fn grid(&self, lat: f64, lon: f64) -> P {
        ((lon - self.lon0) / self.dlon, (lat - self.lat0) / self.dlat)
    }

    /// km per grid unit east and north at grid row `y`.
    pub fn scales(&self, y: f64) -> (f64, f64) {
        let lat = (self.lat0 + y * self.dlat).to_radians();
        let sy = self.dlat.to_radians() * EARTH_RADIUS_KM;
        (self.dlon.to_radians() * EARTH_RADIUS_KM * lat.cos(), sy)
    }

    /// Length (km) a cell's centre line has along a true bearing at `lat`:
    /// the cell's width for east, its height for north, its diagonal for
    /// the grid diagonal.
    fn cell_chord_km(&self, lat: f64, bearing_deg: f64) -> f64 {
        let a = self.dlon.to_radians().abs() * EARTH_RADIUS_KM * lat.to_radians().cos();
        let b = self.dlat.to_radians().abs() * EARTH_RADIUS_KM;
        let (s, c) = bearing_deg.to_radians().sin_cos();
        let along_x = if s.abs() > 1e-12 { a / s.abs() } else { f64::INFINITY };
        let along_y = if c.abs() > 1e-12 { b / c.abs() } else { f64::INFINITY };
        along_x.min(along_y)
    }
}

/// The flown route and its checks.
#[derive(Debug, Clone, Serialize)]
pub struct Route {
    /// Whether every piece of the route misses every blocked cell (sampled
    /// at least every 0.5 km).
    pub clear: bool,
    /// Whether the true heading changes by at most phi_max over every
    /// stretch of p_min.
    pub within_turn_limit: bool,
    /// Whether the length is within L_max.
    pub within_range: bool,
    /// The largest change of true heading over any stretch of p_min (deg).
    pub max_turn_deg: f64,
    /// Corners of the grid path replaced by fillets.
    pub repaired_corners: usize,
    /// Why the route is the grid path itself, when it is.
    pub fallback: Option<String>,
    /// Length, flight time and risk degree on the curve.
    pub metrics: Metrics,
    /// The same figures of the grid path, beside them.
    pub grid_path: Metrics,
    /// The curve, from start to destination, at most 0.5 km apart.
    pub points: Vec<LatLon>,
    /// The same points in grid coordinates (column, row).
    #[serde(skip)]
    pub grid_points: Vec<(f64, f64)>,
}

impl Route {
    /// Whether the route may be flown as planned: clear, within the turn
    /// limit and the range, and not the grid-path fallback.
    pub fn flyable(&self) -> bool {
        self.clear && self.within_turn_limit && self.within_range && self.fallback.is_none()
    }
}

/// Builds the route of `path` (cell indices, start to destination) on `g`.
pub fn build(g: &PlanningGrid, path: &[usize]) -> Route {
    let frame = Frame::of(g);
    let obst = Obstacles::from_grid(g);
    let grid_path = g.evaluate(path).metrics;
    if path.len() < 2 {
        return finish(g, &frame, &obst, Vec::new(), 0, Some("no grid path".into()), grid_path);
    }
    let verts: Vec<P> = path
        .iter()
        .map(|&i| {
            let (r, c) = g.rc(i);
            (c as f64, r as f64)
        })
        .collect();
    match construct(g, &frame, &obst, &verts) {
        Ok((ctrl, repaired)) => {
            let pts = sample_curve(&frame, &ctrl);
            let r = finish(g, &frame, &obst, pts, repaired, None, grid_path);
            if r.clear && r.within_turn_limit {
                return r;
            }
            let why = if r.clear {
                format!(
                    "the repaired curve turns {:.1} deg over {} km (limit {})",
                    r.max_turn_deg, g.params.p_min_km, g.params.phi_max_deg
                )
            } else {
                "the repaired curve crosses a blocked cell between samples".to_string()
            };
            fallback(g, &frame, &obst, &verts, why, grid_path)
        }
        Err(why) => fallback(g, &frame, &obst, &verts, why, grid_path),
    }
}

fn fallback(g: &PlanningGrid, frame: &Frame, obst: &Obstacles, verts: &[P], why: String, grid_path: Metrics) -> Route {
    let mut pts = Vec::new();
    for w in verts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (la, lo) = frame.latlon(a);
        let (lb, lob) = frame.latlon(b);
        let n = (haversine_km(la, lo, lb, lob) / SAMPLE_KM).ceil().max(1.0) as usize;
        for k in 0..n {
            let t = k as f64 / n as f64;
            pts.push((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
        }
    }
    if let Some(&last) = verts.last() {
        pts.push(last);
    }
    finish(
        g,
        frame,
        obst,
        pts,
        0,
        Some(format!("{why}; the route is the grid path")),
        grid_path,
    )
}

/// Where a control point comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Tag {
    /// The centre of path cell k, unrepaired.
    Centre(usize),
    /// A point of the fillet of corner k.
    Fillet(usize),
}

/// The repaired control polygon and the number of repaired corners, or why
/// no repair clears the curve.
fn construct(g: &PlanningGrid, frame: &Frame, obst: &Obstacles, verts: &[P]) -> Result<(Vec<P>, usize), String> {
    let n = verts.len();
    let phi = g.params.phi_max_deg.to_radians();
    let p_min = g.params.p_min_km.max(1e-6);
    let kappa_max = CURVATURE_SHARE * phi / p_min;
    let r_min = p_min / (FILLET_SHARE * phi);
    let mut repaired = vec![false; n];
    let mut fillets: Vec<Option<Vec<P>>> = vec![None; n];
    loop {
        let (ctrl, tags) = polygon(verts, &fillets);
        let mut add = Vec::new();
        for s in 0..smooth::segments(ctrl.len()) {
            let window: Vec<Tag> = (0..4)
                .map(|k| tags[(s as isize + k - 2).clamp(0, ctrl.len() as isize - 1) as usize])
                .collect();
            let centres: Vec<usize> = window
                .iter()
                .filter_map(|t| match *t {
                    Tag::Centre(k) if k > 0 && k + 1 < n => Some(k),
                    _ => None,
                })
                .collect();
            let b = smooth::bezier(&ctrl, s);
            let margin = if centres.is_empty() {
                -clear::CLEAR_TOL
            } else {
                NEAR_CELLS
            };
            let ok = obst.bezier_clear(&b, margin) && max_curvature(frame, &b) <= kappa_max;
            if ok {
                continue;
            }
            if centres.is_empty() {
                let k = window
                    .iter()
                    .map(|t| match *t {
                        Tag::Centre(k) | Tag::Fillet(k) => k,
                    })
                    .max()
                    .unwrap_or(0);
                let (r, c) = (verts[k].1, verts[k].0);
                let kappa = max_curvature(frame, &b);
                return Err(if kappa > kappa_max {
                    format!(
                        "no fillet inside the cell at row {r}, col {c} keeps the turn within {} deg over {} km",
                        g.params.phi_max_deg, g.params.p_min_km
                    )
                } else {
                    format!("the grid path's move into row {r}, col {c} itself crosses a blocked cell")
                });
            }
            add.extend(centres);
        }
        if add.is_empty() {
            return Ok((ctrl, repaired.iter().filter(|&&r| r).count()));
        }
        for k in add {
            if repaired[k] {
                continue;
            }
            repaired[k] = true;
            match fillet(frame, verts[k - 1], verts[k], verts[k + 1], r_min) {
                Some(pts) => fillets[k] = Some(pts),
                None => {
                    return Err(format!(
                        "the turn at row {}, col {} needs a radius of {:.1} km, more than fits in its cell",
                        verts[k].1, verts[k].0, r_min
                    ));
                }
            }
        }
    }
}

/// The control polygon: cell centres, with each repaired corner's fillet
/// points in place of its centre.
fn polygon(verts: &[P], fillets: &[Option<Vec<P>>]) -> (Vec<P>, Vec<Tag>) {
    let mut ctrl = Vec::with_capacity(verts.len());
    let mut tags = Vec::with_capacity(verts.len());
    for (k, v) in verts.iter().enumerate() {
        match &fillets[k] {
            Some(pts) => {
                for &p in pts {
                    ctrl.push(p);
                    tags.push(Tag::Fillet(k));
                }
            }
            None => {
                ctrl.push(*v);
                tags.push(Tag::Centre(k));
            }
        }
    }
    (ctrl, tags)
}

/// The fillet points of the corner at `v` between the legs from `a` and to
/// `b` (grid coordinates), or `None` when the largest fillet that fits in
/// the cell is tighter than `r_min` (km).
fn fillet(frame: &Frame, a: P, v: P, b: P, r_min: f64) -> Option<Vec<P>> {
    let (sx, sy) = frame.scales(v.1);
    let to_km = |d: P| (d.0 * sx, d.1 * sy);
    let from_km = |d: P| (v.0 + d.0 / sx, v.1 + d.1 / sy);
    let din = (v.0 - a.0, v.1 - a.1);
    let dout = (b.0 - v.0, b.1 - v.1);
    let (ki, ko) = (to_km(din), to_km(dout));
    let (li, lo) = (ki.0.hypot(ki.1), ko.0.hypot(ko.1));
    if li < 1e-9 || lo < 1e-9 {
        return None;
    }
    let ui = (ki.0 / li, ki.1 / li);
    let uo = (ko.0 / lo, ko.1 / lo);
    // Distance from the centre to the cell's edge along each leg.
    let e_in = 0.5 / din.0.abs().max(din.1.abs()) * li;
    let e_out = 0.5 / dout.0.abs().max(dout.1.abs()) * lo;
    let e = e_in.min(e_out);
    let h = e / 16.0;
    let t = e - 2.0 * h;
    let theta = (ui.0 * uo.1 - ui.1 * uo.0).atan2(ui.0 * uo.0 + ui.1 * uo.1);
    let mut km: Vec<P> = vec![
        (-(t + 2.0 * h) * ui.0, -(t + 2.0 * h) * ui.1),
        (-(t + h) * ui.0, -(t + h) * ui.1),
    ];
    if theta.abs() < 1e-6 {
        km.push((0.0, 0.0));
    } else {
        let r = t / (theta.abs() / 2.0).tan();
        if r < r_min {
            return None;
        }
        let steps = ((theta.abs() * r / h).ceil() as usize).max(2);
        let dphi = theta / steps as f64;
        let chord = 2.0 * r * (dphi.abs() / 2.0).sin();
        let mut p = (-t * ui.0, -t * ui.1);
        km.push(p);
        let mut heading = ui.1.atan2(ui.0);
        for j in 0..steps {
            let mid = heading + dphi / 2.0;
            p = (p.0 + chord * mid.cos(), p.1 + chord * mid.sin());
            heading += dphi;
            if j + 1 == steps {
                p = (t * uo.0, t * uo.1);
            }
            km.push(p);
        }
    }
    km.push(((t + h) * uo.0, (t + h) * uo.1));
    km.push(((t + 2.0 * h) * uo.0, (t + 2.0 * h) * uo.1));
    Some(km.into_iter().map(from_km).collect())
}

/// The largest curvature (1/km) of a cubic Bezier in grid coordinates, on
/// the local east-north plane, over 17 points.
fn max_curvature(frame: &Frame, b: &[P; 4]) -> f64 {
    let d1 = [sub(b[1], b[0]), sub(b[2], b[1]), sub(b[3], b[2])];
    let d2 = [sub(d1[1], d1[0]), sub(d1[2], d1[1])];
    let mut worst: f64 = 0.0;
    for k in 0..=16 {
        let t = k as f64 / 16.0;
        let u = 1.0 - t;
        let v = (
            3.0 * (u * u * d1[0].0 + 2.0 * u * t * d1[1].0 + t * t * d1[2].0),
            3.0 * (u * u * d1[0].1 + 2.0 * u * t * d1[1].1 + t * t * d1[2].1),
        );
        let a = (6.0 * (u * d2[0].0 + t * d2[1].0), 6.0 * (u * d2[0].1 + t * d2[1].1));
        let y = u * u * u * b[0].1 + 3.0 * u * u * t * b[1].1 + 3.0 * u * t * t * b[2].1 + t * t * t * b[3].1;
        let (sx, sy) = frame.scales(y);
        let (vx, vy, ax, ay) = (v.0 * sx, v.1 * sy, a.0 * sx, a.1 * sy);
        let speed = vx.hypot(vy);
        if speed < 1e-9 {
            continue;
        }
        worst = worst.max((vx * ay - vy * ax).abs() / speed.powi(3));
    }
    worst
}

fn sub(a: P, b: P) -> P {
    (a.0 - b.0, a.1 - b.1)
}

/// Samples the B-spline over `ctrl` at most [`SAMPLE_KM`] apart: densely
/// (a segment's speed is at most three times its longest Bezier control
/// edge, so `3 * edge / step` samples per segment are never further apart
/// than `step`), then keeping only as many as that spacing needs.
fn sample_curve(frame: &Frame, ctrl: &[P]) -> Vec<P> {
    const STEP: f64 = SAMPLE_KM / 4.0;
    let mut dense: Vec<P> = Vec::new();
    for s in 0..smooth::segments(ctrl.len()) {
        let b = smooth::bezier(ctrl, s);
        let (sx, sy) = frame.scales(0.5 * (b[0].1 + b[3].1));
        let edge = (0..3)
            .map(|k| {
                let d = sub(b[k + 1], b[k]);
                (d.0 * sx).hypot(d.1 * sy)
            })
            .fold(0.0, f64::max);
        // The scale varies by well under 1 % across one segment.
        let n = (3.0 * edge * 1.02 / STEP).ceil().max(1.0) as usize;
        for k in 0..n {
            push_distinct(&mut dense, smooth::bezier_point(&b, k as f64 / n as f64));
        }
    }
    if let Some(&last) = ctrl.last() {
        push_distinct(&mut dense, last);
    }
    let km = |a: P, b: P| {
        let (sx, sy) = frame.scales(0.5 * (a.1 + b.1));
        ((a.0 - b.0) * sx).hypot((a.1 - b.1) * sy)
    };
    let mut out: Vec<P> = Vec::with_capacity(dense.len() / 4 + 2);
    for (i, &p) in dense.iter().enumerate() {
        let Some(&kept) = out.last() else {
            out.push(p);
            continue;
        };
        let last = i + 1 == dense.len();
        if last || km(kept, dense[i + 1]) > SAMPLE_KM * 0.98 {
            out.push(p);
        }
    }
    out
}

fn push_distinct(out: &mut Vec<P>, p: P) {
    if let Some(&q) = out.last()
        && (p.0 - q.0).abs() < 1e-9
        && (p.1 - q.1).abs() < 1e-9
    {
        return;
    }
    out.push(p);
}

/// Checks and metrics of a sampled route.
fn finish(
    g: &PlanningGrid,
    frame: &Frame,
    obst: &Obstacles,
    pts: Vec<P>,
    repaired: usize,
    fallback: Option<String>,
    grid_path: Metrics,
) -> Route {
    let ll: Vec<(f64, f64)> = pts.iter().map(|&p| frame.latlon(p)).collect();
    let clear = !pts.is_empty() && pts.windows(2).all(|w| obst.segment_clear(w[0], w[1]));
    let max_turn_deg = max_turn_over(&ll, g.params.p_min_km);
    let metrics = curve_metrics(g, frame, &ll);
    Route {
        clear,
        within_turn_limit: !pts.is_empty() && max_turn_deg <= g.params.phi_max_deg + 1e-9,
        within_range: !pts.is_empty() && metrics.distance_km <= g.params.l_max_km,
        max_turn_deg,
        repaired_corners: repaired,
        fallback,
        metrics,
        grid_path,
        points: ll.iter().map(|&(lat, lon)| LatLon { lat, lon }).collect(),
        grid_points: pts,
    }
}

/// The largest change of true heading (deg) over any stretch of
/// `window_km` of a polyline of (lat, lon) points flown as great circles:
/// the turns at the points and the change of bearing along each great
/// circle, all counted as positive.
pub fn max_turn_over(ll: &[(f64, f64)], window_km: f64) -> f64 {
    let mut events: Vec<(f64, f64)> = Vec::new();
    let mut dist = 0.0;
    let mut prev_final: Option<f64> = None;
    for w in ll.windows(2) {
        let ((a, b), (c, d)) = (w[0], w[1]);
        let len = haversine_km(a, b, c, d);
        if len < 1e-9 {
            continue;
        }
        let ib = initial_bearing_deg(a, b, c, d);
        let fb = final_bearing_deg(a, b, c, d);
        if let Some(pf) = prev_final {
            events.push((dist, bearing_change_deg(pf, ib).abs()));
        }
        events.push((dist + 0.5 * len, bearing_change_deg(ib, fb).abs()));
        prev_final = Some(fb);
        dist += len;
    }
    let mut best: f64 = 0.0;
    let mut sum = 0.0;
    let mut lo = 0;
    for hi in 0..events.len() {
        sum += events[hi].1;
        while events[hi].0 - events[lo].0 > window_km {
            sum -= events[lo].1;
            lo += 1;
        }
        best = best.max(sum);
    }
    best
}

/// Length, flight time and risk degree of a polyline of (lat, lon) points.
///
/// Each piece between samples is flown along its true heading at the ground
/// speed of the cell its midpoint lies in (the grid's wind model). The risk
/// degree is the integral of the cells' D along the curve, each km divided
/// by the length a cell has along that heading, so that a straight run of
/// grid moves has the risk degree the grid path counts for it (at the ends
/// it counts half of the start's and of the destination's cell, where the
/// grid path counts none of the start and all of the destination).
pub fn curve_metrics(g: &PlanningGrid, frame: &Frame, ll: &[(f64, f64)]) -> Metrics {
    let (mut distance, mut time, mut risk) = (0.0, 0.0, 0.0);
    for w in ll.windows(2) {
        let ((a, b), (c, d)) = (w[0], w[1]);
        let len = haversine_km(a, b, c, d);
        if len < 1e-9 {
            continue;
        }
        let ib = initial_bearing_deg(a, b, c, d);
        let bearing = ib + 0.5 * bearing_change_deg(ib, final_bearing_deg(a, b, c, d));
        let (mla, mlo) = (0.5 * (a + c), 0.5 * (b + d));
        let cell = &g.cells[nearest_cell(g, frame, mla, mlo)];
        let vg = meteo::ground_speed(
            g.params.airspeed_kmh,
            cell.u_ms,
            cell.v_ms,
            bearing_to_theta(bearing),
            g.params.wind_model,
        );
        distance += len;
        time += len / vg;
        if cell.risk.is_finite() {
            risk += cell.risk * len / frame.cell_chord_km(mla, bearing);
        }
    }
    Metrics {
        distance_km: distance,
        flight_time_h: time,
        avg_speed_kmh: if time > 0.0 { distance / time } else { 0.0 },
        risk_degree: risk,
    }
}

/// The cell whose square holds (lat, lon), clamped to the grid.
pub fn nearest_cell(g: &PlanningGrid, frame: &Frame, lat: f64, lon: f64) -> usize {
    let (x, y) = frame.grid(lat, lon);
    let c = (x.round().max(0.0) as usize).min(g.cols - 1);
    let r = (y.round().max(0.0) as usize).min(g.rows - 1);
    r * g.cols + c
}

#[cfg(test)]
mod tests;
