//! The vehicle on the planning grid, as live flight needs it: the cell it
//! is in (or how far off the map it is), the incoming move nearest its
//! heading (the direction a replan starts with), and the distance and time
//! to go along the plan in force. Pure functions of the grid and a fix: no
//! terminal, no link, no clock.

use super::PlanningGrid;
use crate::geo::haversine_km;

/// Where a position lies relative to the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    /// In this cell (the nearest centre; half a cell beyond the outer
    /// centres counts as inside).
    OnMap { cell: usize },
    /// Outside the grid: the distance to its nearest edge cell and the
    /// compass direction the map lies in, from the vehicle.
    OffMap { km: f64, bearing_deg: f64 },
}

/// Places a position on the grid.
pub fn place(grid: &PlanningGrid, lat: f64, lon: f64) -> Placement {
    if let Some(cell) = grid.nearest_cell(lat, lon) {
        return Placement::OnMap { cell };
    }
    // The nearest cell of the clamped position is the nearest edge cell.
    let clamp = |v: f64, axis: &[f64]| {
        let (lo, hi) = axis
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        v.clamp(lo, hi)
    };
    let (clat, clon) = (clamp(lat, &grid.lat), clamp(lon, &grid.lon));
    let km = haversine_km(lat, lon, clat, clon);
    Placement::OffMap {
        km,
        bearing_deg: bearing_deg(lat, lon, clat, clon),
    }
}

/// Initial great-circle bearing (degrees clockwise from true north, 0-360)
/// from one point to another.
pub fn bearing_deg(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let dl = (lon2 - lon1).to_radians();
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    y.atan2(x).to_degrees().rem_euclid(360.0)
}

/// The compass bearing of move `m` out of `cell`: towards the cell it leads
/// to, or, at the edge of the grid, along the move's direction in degrees of
/// latitude and longitude.
pub fn move_bearing_deg(grid: &PlanningGrid, cell: usize, m: usize) -> f64 {
    let (lat, lon) = grid.latlon(cell);
    if let Some(to) = grid.step(cell, m) {
        let (la, lo) = grid.latlon(to);
        return bearing_deg(lat, lon, la, lo);
    }
    let (dr, dc) = grid.moves[m];
    let dlat = if grid.rows > 1 { grid.lat[1] - grid.lat[0] } else { 1.0 };
    let dlon = if grid.cols > 1 { grid.lon[1] - grid.lon[0] } else { 1.0 };
    let north = f64::from(dr) * dlat;
    let east = f64::from(dc) * dlon * lat.to_radians().cos();
    east.atan2(north).to_degrees().rem_euclid(360.0)
}

/// Smallest angle (degrees, 0-180) between two compass directions.
pub fn angle_between_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// The move whose direction out of `cell` is nearest the vehicle's heading
/// (compass degrees): the incoming direction a replan from `cell` starts
/// with, so that its first move honours the turn limit as flown.
pub fn incoming_move(grid: &PlanningGrid, cell: usize, heading_deg: f64) -> Option<usize> {
    if !heading_deg.is_finite() || cell >= grid.n_cells() {
        return None;
    }
    (0..grid.n_moves())
        .map(|m| (m, angle_between_deg(move_bearing_deg(grid, cell, m), heading_deg)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(m, _)| m)
}

/// How far and how long along the plan in force, from the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToGo {
    pub km: f64,
    /// At the ground speed of the weather in force on each leg.
    pub hours: f64,
    /// The plan's cell the vehicle is taken to be at (or heading for).
    pub index: usize,
    /// Distance from the vehicle to that cell's centre.
    pub off_plan_km: f64,
}

/// The distance and time to go along `plan` from a vehicle at (lat, lon):
/// to the plan's nearest cell at or beyond the one it has passed, then
/// along the plan's moves. `None` for an empty plan.
pub fn to_go(grid: &PlanningGrid, plan: &[usize], lat: f64, lon: f64) -> Option<ToGo> {
    let (index, off_plan_km) = plan
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let (la, lo) = grid.latlon(c);
            (k, haversine_km(lat, lon, la, lo))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))?;
    let speed = grid.params.airspeed_kmh.max(1.0);
    let mut km = off_plan_km;
    let mut hours = off_plan_km / speed;
    for w in plan[index..].windows(2) {
        let (a, b) = (w[0], w[1]);
        let edge = grid
            .move_between(a, b)
            .and_then(|m| grid.edge(a, m).or_else(|| grid.raw_edge(a, m)));
        match edge {
            Some(e) => {
                km += e.dist_km;
                hours += e.time_h;
            }
            None => {
                let (la, lo) = grid.latlon(a);
                let (lb, lob) = grid.latlon(b);
                let d = haversine_km(la, lo, lb, lob);
                km += d;
                hours += d / speed;
            }
        }
    }
    Some(ToGo {
        km,
        hours,
        index,
        off_plan_km,
    })
}

/// The strongest wind on the grid (km/h), for the jump limit.
pub fn max_wind_kmh(grid: &PlanningGrid) -> f64 {
    grid.cells
        .iter()
        .map(|c| c.u_ms.hypot(c.v_ms) * 3.6)
        .filter(|w| w.is_finite())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid as testing;

    fn grid() -> PlanningGrid {
        match testing::random(7, 12, 14, 0.0, testing::params(60.0, 5000.0, 8)) {
            Some(g) => g,
            None => panic!("no test grid"),
        }
    }

    #[test]
    fn bearings_point_the_right_way() {
        assert!(bearing_deg(25.0, 102.0, 26.0, 102.0).abs() < 1e-9);
        assert!((bearing_deg(25.0, 102.0, 25.0, 103.0) - 90.0).abs() < 0.3);
        assert!((bearing_deg(25.0, 102.0, 24.0, 102.0) - 180.0).abs() < 1e-9);
        assert!((bearing_deg(25.0, 102.0, 25.0, 101.0) - 270.0).abs() < 0.3);
        assert_eq!(angle_between_deg(350.0, 10.0), 20.0);
        assert_eq!(angle_between_deg(10.0, 190.0), 180.0);
    }

    #[test]
    fn a_cell_is_found_and_off_map_is_said() {
        let g = grid();
        let c = g.rows / 2 * g.cols + g.cols / 2;
        let (lat, lon) = g.latlon(c);
        assert_eq!(place(&g, lat, lon), Placement::OnMap { cell: c });
        let north = g.lat.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match place(&g, north + 1.0, lon) {
            Placement::OffMap { km, bearing_deg } => {
                assert!((km - 111.2).abs() < 1.0, "{km}");
                assert!(
                    angle_between_deg(bearing_deg, 180.0) < 1.0,
                    "the map is south: {bearing_deg}"
                );
            }
            p => panic!("{p:?}"),
        }
    }

    #[test]
    fn the_incoming_move_is_the_one_nearest_the_heading() {
        let g = grid();
        let c = g.rows / 2 * g.cols + g.cols / 2;
        for m in 0..g.n_moves() {
            let b = move_bearing_deg(&g, c, m);
            // A few degrees off the move's own direction still picks it.
            assert_eq!(incoming_move(&g, c, b + 4.0), Some(m), "move {m} at {b}");
            assert_eq!(incoming_move(&g, c, b - 4.0), Some(m), "move {m} at {b}");
        }
        assert_eq!(incoming_move(&g, c, f64::NAN), None);
    }

    #[test]
    fn to_go_follows_the_plan_from_the_vehicle() {
        let g = grid();
        let row = g.rows / 2;
        let plan: Vec<usize> = (1..g.cols - 1).map(|c| row * g.cols + c).collect();
        let whole: f64 = plan
            .windows(2)
            .map(|w| {
                g.edge(w[0], g.move_between(w[0], w[1]).expect("a move"))
                    .expect("an edge")
                    .dist_km
            })
            .sum();
        let (lat, lon) = g.latlon(plan[0]);
        let t = to_go(&g, &plan, lat, lon).expect("a plan");
        assert_eq!(t.index, 0);
        assert!((t.km - whole).abs() < 1e-9);
        // Halfway along: less to go, the index moved on.
        let (lat, lon) = g.latlon(plan[plan.len() / 2]);
        let half = to_go(&g, &plan, lat, lon).expect("a plan");
        assert_eq!(half.index, plan.len() / 2);
        assert!(half.km < t.km && half.hours < t.hours);
        assert!(to_go(&g, &[], lat, lon).is_none());
    }
}
