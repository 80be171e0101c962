//! Waypoints: the route reduced to the great-circle legs an autopilot flies.
//!
//! Waypoints are points of the route, in order, start and destination
//! included. Between consecutive waypoints the aircraft flies the great
//! circle, and every leg
//!
//! - is at least p_min long,
//! - misses every blocked cell (the great circle sampled at least every
//!   0.5 km, each piece between samples tested exactly),
//! - keeps within a tolerance of the route it replaces (every route point
//!   between the two waypoints within `tolerance_km` of the leg), so the
//!   legs fly the weather the route was planned through,
//!
//! and the turn at each waypoint (the final bearing of one leg against the
//! initial bearing of the next) is at most phi_max. The search takes the
//! farthest leg first and backs up when a choice leaves no way on, then
//! drops any waypoint whose neighbours can be joined directly: the count is
//! small, not proven minimal. More than the maximum is refused.
//!
//! A plan made on the time-dependent graph (evolving weather, flight
//! levels) gives the route a [`Profile`]: each route point's altitude and
//! planned time, and the route points that must be waypoints (both ends of
//! every level change, so that the climb or descent is flown over the move
//! the plan made it on). Waypoints then carry the profile's altitude and
//! time of arrival; without a profile every waypoint flies the one
//! altitude and its time is counted along the legs.

use std::collections::HashSet;

use chrono::{DateTime, Duration, Utc};
use serde::Serialize;

use super::{Frame, Obstacles, Route, SAMPLE_KM, curve_metrics, nearest_cell};
use crate::geo::sphere::{
    along_track_km, bearing_change_deg, bearing_to_theta, cross_track_km, final_bearing_deg, haversine_km,
    initial_bearing_deg, intermediate,
};
use crate::grid::{Metrics, PlanningGrid};
use crate::meteo;

/// How waypoints are chosen and what they carry.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointOptions {
    /// Most waypoints (start and destination included).
    pub max_waypoints: usize,
    /// Largest distance (km) of the route from a leg; 0 takes half the
    /// grid's smaller cell side.
    pub tolerance_km: f64,
    /// Flight altitude, metres above mean sea level.
    pub altitude_amsl_m: f64,
    /// `Some(home elevation AMSL)` for altitudes relative to home.
    pub relative_to_home_m: Option<f64>,
    /// Take-off time: the first waypoint's time of arrival.
    pub takeoff: DateTime<Utc>,
    /// The plan's altitude and time per route point, when it has them.
    pub profile: Option<Profile>,
}

/// What a plan on the time-dependent graph decided along its route, one
/// entry per route point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    /// Altitude (m AMSL) the plan flies at each route point.
    pub alt_amsl_m: Vec<f64>,
    /// The plan's time at each route point, hours after take-off.
    pub t_h: Vec<f64>,
    /// Route points that must be waypoints (ascending): both ends of each
    /// level change.
    pub forced: Vec<usize>,
}

/// One waypoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Waypoint {
    /// 0 for the start.
    pub seq: usize,
    pub lat: f64,
    pub lon: f64,
    /// Altitude (m): above mean sea level, or above home (see
    /// [`Waypoints::altitude_reference`]).
    pub alt_m: f64,
    /// The same altitude above mean sea level (what KML and GeoJSON carry).
    #[serde(skip)]
    pub amsl_m: f64,
    /// Planned time of arrival.
    pub eta: DateTime<Utc>,
    /// Hours after take-off.
    pub eta_h: f64,
    /// Ground speed there (km/h): on arrival, or on leaving the start.
    pub ground_speed_kmh: f64,
    /// Length of the leg that ends here (km; 0 for the start).
    pub leg_km: f64,
    /// Change of true heading here (deg, positive to the right; 0 at the
    /// ends).
    pub turn_deg: f64,
}

/// The waypoints of a route.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Waypoints {
    /// `amsl` or `relative` (to home).
    pub altitude_reference: &'static str,
    pub max_waypoints: usize,
    pub tolerance_km: f64,
    /// Length, flight time and risk degree along the legs.
    pub metrics: Metrics,
    pub items: Vec<Waypoint>,
}

/// Why a route has no waypoints.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaypointError {
    #[error("the route cannot be flown as waypoints: {0}")]
    NotFlyable(String),
    #[error(
        "the route needs {needed} waypoints, more than the maximum of {max} (export.max_waypoints); raise it or coarsen the plan"
    )]
    TooMany { needed: usize, max: usize },
    #[error(
        "no waypoints fit the route: legs of at least {p_min_km} km within {tolerance_km:.1} km of it, clear of blocked cells, turning at most {phi_max_deg} deg"
    )]
    NoFit {
        p_min_km: f64,
        tolerance_km: f64,
        phi_max_deg: f64,
    },
}

struct Search<'a> {
    g: &'a PlanningGrid,
    frame: Frame,
    obst: Obstacles,
    ll: Vec<(f64, f64)>,
    tol: f64,
    reach: Vec<Option<(usize, usize)>>,
    dead: HashSet<(usize, usize)>,
    /// The route point the current piece of the search ends at.
    end: usize,
    /// Route points that must stay waypoints.
    forced: HashSet<usize>,
}

/// Reduces `route` to waypoints.
pub fn reduce(g: &PlanningGrid, route: &Route, opts: &WaypointOptions) -> Result<Waypoints, WaypointError> {
    if let Some(why) = &route.fallback {
        return Err(WaypointError::NotFlyable(why.clone()));
    }
    if !route.clear {
        return Err(WaypointError::NotFlyable("it crosses a blocked cell".into()));
    }
    let frame = Frame::of(g);
    let tol = if opts.tolerance_km > 0.0 {
        opts.tolerance_km
    } else {
        let mid = g.lat[g.rows / 2];
        let (sx, sy) = frame.scales(frame.grid(mid, g.lon[0]).1);
        0.5 * sx.abs().min(sy.abs())
    };
    let ll: Vec<(f64, f64)> = route.points.iter().map(|p| (p.lat, p.lon)).collect();
    let n = ll.len();
    let no_fit = || WaypointError::NoFit {
        p_min_km: g.params.p_min_km,
        tolerance_km: tol,
        phi_max_deg: g.params.phi_max_deg,
    };
    if n < 2 {
        return Err(no_fit());
    }
    // The pieces between the points that must be waypoints (the whole route
    // without a profile).
    let mut stops: Vec<usize> = vec![0];
    if let Some(p) = &opts.profile {
        if p.alt_amsl_m.len() != n || p.t_h.len() != n {
            return Err(WaypointError::NotFlyable(format!(
                "the plan's profile has {} altitudes and {} times for {n} route points",
                p.alt_amsl_m.len(),
                p.t_h.len()
            )));
        }
        stops.extend(p.forced.iter().copied().filter(|&i| i > 0 && i + 1 < n));
        stops.sort_unstable();
        stops.dedup();
    }
    stops.push(n - 1);
    let mut s = Search {
        g,
        frame,
        obst: Obstacles::from_grid(g),
        ll,
        tol,
        reach: vec![None; n],
        dead: HashSet::new(),
        end: n - 1,
        forced: stops.iter().copied().collect(),
    };
    let mut chosen: Vec<usize> = Vec::new();
    for w in stops.windows(2) {
        s.end = w[1];
        s.reach.iter_mut().for_each(|r| *r = None);
        s.dead.clear();
        let prev = chosen.len().checked_sub(2).map(|k| chosen[k]);
        let mut part = s.search(prev, w[0]).ok_or_else(|| {
            if stops.len() > 2 {
                WaypointError::NotFlyable(format!(
                    "no waypoints fit the stretch from route point {} to {} that a level change must begin and end ({})",
                    w[0],
                    w[1],
                    no_fit()
                ))
            } else {
                no_fit()
            }
        })?;
        part.reverse();
        if !chosen.is_empty() {
            part.remove(0);
        }
        chosen.extend(part);
    }
    s.prune(&mut chosen);
    if chosen.len() > opts.max_waypoints {
        return Err(WaypointError::TooMany {
            needed: chosen.len(),
            max: opts.max_waypoints,
        });
    }
    Ok(s.describe(&chosen, opts, tol))
}

impl Search<'_> {
    fn last(&self) -> usize {
        self.end
    }

    fn dist(&self, i: usize, j: usize) -> f64 {
        let ((a, b), (c, d)) = (self.ll[i], self.ll[j]);
        haversine_km(a, b, c, d)
    }

    /// The great circle from route point i to j, at most SAMPLE_KM apart.
    fn leg_points(&self, i: usize, j: usize) -> Vec<(f64, f64)> {
        let ((a, b), (c, d)) = (self.ll[i], self.ll[j]);
        let n = (haversine_km(a, b, c, d) / SAMPLE_KM).ceil().max(1.0) as usize;
        (0..=n).map(|k| intermediate(a, b, c, d, k as f64 / n as f64)).collect()
    }

    /// Whether the leg from i to j keeps within the tolerance of the route
    /// and misses every blocked cell (its length is checked apart).
    fn leg_ok(&self, i: usize, j: usize) -> bool {
        let ((a, b), (c, d)) = (self.ll[i], self.ll[j]);
        let len = haversine_km(a, b, c, d);
        for k in i + 1..j {
            let (la, lo) = self.ll[k];
            if cross_track_km(la, lo, a, b, c, d).abs() > self.tol {
                return false;
            }
            // The foot of the route point must lie on the leg, or the leg
            // doubles back over the route.
            let along = along_track_km(la, lo, a, b, c, d);
            if along < -self.tol || along > len + self.tol {
                return false;
            }
        }
        let pts: Vec<(f64, f64)> = self
            .leg_points(i, j)
            .iter()
            .map(|&(la, lo)| self.frame.grid(la, lo))
            .collect();
        pts.windows(2).all(|w| self.obst.segment_clear(w[0], w[1]))
    }

    /// The legs out of route point i: (first point at least p_min away,
    /// farthest point the leg may reach), if any.
    fn reach(&mut self, i: usize) -> Option<(usize, usize)> {
        if let Some(r) = self.reach[i] {
            return Some(r);
        }
        let last = self.last();
        let p_min = self.g.params.p_min_km;
        let lo = (i + 1..=last).find(|&j| self.dist(i, j) >= p_min)?;
        // Gallop, then bisect, on "within tolerance and clear".
        let mut good = i + 1;
        let mut step = 1;
        let mut bad = None;
        loop {
            let j = (good + step).min(last);
            if self.leg_ok(i, j) {
                good = j;
                if j == last {
                    break;
                }
                step *= 2;
            } else {
                bad = Some(j);
                break;
            }
        }
        if let Some(mut b) = bad {
            while b - good > 1 {
                let m = (good + b) / 2;
                if self.leg_ok(i, m) {
                    good = m;
                } else {
                    b = m;
                }
            }
        }
        if good < lo {
            return None;
        }
        self.reach[i] = Some((lo, good));
        Some((lo, good))
    }

    fn turn(&self, prev: usize, cur: usize, next: usize) -> f64 {
        let ((a, b), (c, d), (e, f)) = (self.ll[prev], self.ll[cur], self.ll[next]);
        bearing_change_deg(final_bearing_deg(a, b, c, d), initial_bearing_deg(c, d, e, f))
    }

    fn turn_ok(&self, prev: Option<usize>, cur: usize, next: usize) -> bool {
        prev.is_none_or(|p| self.turn(p, cur, next).abs() <= self.g.params.phi_max_deg + 1e-9)
    }

    /// Waypoints from `cur` (reached from `prev`) to the end, last first.
    fn search(&mut self, prev: Option<usize>, cur: usize) -> Option<Vec<usize>> {
        let last = self.last();
        if cur == last {
            return Some(vec![cur]);
        }
        let key = (prev.unwrap_or(usize::MAX), cur);
        if self.dead.contains(&key) {
            return None;
        }
        if let Some((lo, hi)) = self.reach(cur) {
            let step = ((hi - lo) / 24).max(1);
            let mut j = hi;
            loop {
                if self.turn_ok(prev, cur, j)
                    && (j == hi || self.leg_ok(cur, j))
                    && let Some(mut rest) = self.search(Some(cur), j)
                {
                    rest.push(cur);
                    return Some(rest);
                }
                if j == lo {
                    break;
                }
                j = j.saturating_sub(step).max(lo);
            }
        }
        self.dead.insert(key);
        None
    }

    /// Drops waypoints whose neighbours can be joined by one valid leg.
    fn prune(&self, w: &mut Vec<usize>) {
        let mut k = 1;
        while k + 1 < w.len() {
            if self.forced.contains(&w[k]) {
                k += 1;
                continue;
            }
            let (a, c) = (w[k - 1], w[k + 1]);
            let ok = self.dist(a, c) >= self.g.params.p_min_km
                && self.leg_ok(a, c)
                && (k < 2 || self.turn_ok(Some(w[k - 2]), a, c))
                && (k + 2 >= w.len() || self.turn_ok(Some(a), c, w[k + 2]));
            if ok {
                w.remove(k);
            } else {
                k += 1;
            }
        }
    }

    fn ground_speed(&self, a: (f64, f64), b: (f64, f64)) -> f64 {
        let bearing = initial_bearing_deg(a.0, a.1, b.0, b.1);
        let cell = &self.g.cells[nearest_cell(self.g, &self.frame, 0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1))];
        meteo::ground_speed(
            self.g.params.airspeed_kmh,
            cell.u_ms,
            cell.v_ms,
            bearing_to_theta(bearing),
            self.g.params.wind_model,
        )
    }

    fn describe(&self, w: &[usize], opts: &WaypointOptions, tol: f64) -> Waypoints {
        let above = |amsl: f64| match opts.relative_to_home_m {
            Some(home) => amsl - home,
            None => amsl,
        };
        let alt = above(opts.altitude_amsl_m);
        let t0 = match (&opts.profile, w.first()) {
            (Some(p), Some(&i)) => p.t_h[i],
            _ => 0.0,
        };
        let mut items = Vec::with_capacity(w.len());
        let mut all: Vec<(f64, f64)> = Vec::new();
        let mut t_h = 0.0;
        for (k, &i) in w.iter().enumerate() {
            let (lat, lon) = self.ll[i];
            let (leg_km, speed) = if k == 0 {
                let pts = self.leg_points(i, w.get(1).copied().unwrap_or(i));
                (0.0, self.ground_speed(pts[0], pts[pts.len().min(2) - 1]))
            } else {
                let pts = self.leg_points(w[k - 1], i);
                let m = curve_metrics(self.g, &self.frame, &pts);
                t_h += m.flight_time_h;
                if all.last() == pts.first() {
                    all.pop();
                }
                all.extend_from_slice(&pts);
                let n = pts.len();
                (m.distance_km, self.ground_speed(pts[n.saturating_sub(2)], pts[n - 1]))
            };
            let turn_deg = if k > 0 && k + 1 < w.len() {
                self.turn(w[k - 1], i, w[k + 1])
            } else {
                0.0
            };
            // A plan's own time and altitude where it has them.
            let (alt_m, amsl_m, eta_h) = match &opts.profile {
                Some(p) => (above(p.alt_amsl_m[i]), p.alt_amsl_m[i], p.t_h[i] - t0),
                None => (alt, opts.altitude_amsl_m, t_h),
            };
            let eta = opts.takeoff + Duration::milliseconds((eta_h * 3.6e6).round() as i64);
            items.push(Waypoint {
                seq: k,
                lat,
                lon,
                alt_m,
                amsl_m,
                eta,
                eta_h,
                ground_speed_kmh: speed,
                leg_km,
                turn_deg,
            });
        }
        Waypoints {
            altitude_reference: if opts.relative_to_home_m.is_some() {
                "relative"
            } else {
                "amsl"
            },
            max_waypoints: opts.max_waypoints,
            tolerance_km: tol,
            metrics: curve_metrics(self.g, &self.frame, &all),
            items,
        }
    }
}

/// Checks a list of waypoints against the rules independently of the
/// search: each leg at least p_min and clear, each turn within phi_max.
/// Returns the first broken rule.
pub fn check(g: &PlanningGrid, items: &[Waypoint]) -> Result<(), String> {
    let frame = Frame::of(g);
    let obst = Obstacles::from_grid(g);
    for (k, w) in items.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let len = haversine_km(a.lat, a.lon, b.lat, b.lon);
        if len < g.params.p_min_km {
            return Err(format!("leg {} is {len:.2} km, shorter than p_min", k + 1));
        }
        let n = (len / SAMPLE_KM).ceil().max(1.0) as usize;
        let pts: Vec<(f64, f64)> = (0..=n)
            .map(|s| {
                let (la, lo) = intermediate(a.lat, a.lon, b.lat, b.lon, s as f64 / n as f64);
                frame.grid(la, lo)
            })
            .collect();
        if !pts.windows(2).all(|p| obst.segment_clear(p[0], p[1])) {
            return Err(format!("leg {} crosses a blocked cell", k + 1));
        }
    }
    for (k, w) in items.windows(3).enumerate() {
        let fb = final_bearing_deg(w[0].lat, w[0].lon, w[1].lat, w[1].lon);
        let ib = initial_bearing_deg(w[1].lat, w[1].lon, w[2].lat, w[2].lon);
        let turn = bearing_change_deg(fb, ib).abs();
        if turn > g.params.phi_max_deg + 1e-9 {
            return Err(format!("the turn at waypoint {} is {turn:.2} deg", k + 1));
        }
    }
    Ok(())
}
