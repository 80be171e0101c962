use proptest::prelude::*;

use super::waypoints::{self, WaypointOptions};
use super::*;
use crate::grid::testgrid;
use crate::mission::OptimalParams;
use crate::planner::optimal::Optimal;
use crate::planner::run;

/// Whether (lat, lon) lies inside a blocked cell by more than the
/// tolerance, from the grid's axes alone (independent of `Obstacles`).
fn in_blocked(g: &PlanningGrid, lat: f64, lon: f64) -> bool {
    let res_lat = g.lat[1] - g.lat[0];
    let res_lon = g.lon[1] - g.lon[0];
    let tol = 1e-4;
    for r in 0..g.rows {
        let dy = (lat - g.lat[r]).abs() / res_lat;
        if dy >= 0.5 - tol {
            continue;
        }
        for c in 0..g.cols {
            let dx = (lon - g.lon[c]).abs() / res_lon;
            if dx >= 0.5 - tol {
                continue;
            }
            let idx = r * g.cols + c;
            let b = g.cells[idx].blocked;
            let exempt = g.params.exempt_endpoints
                && (idx == g.start || idx == g.dest)
                && b != Some(crate::meteo::Infeasible::Hazard);
            if b.is_some() && !exempt {
                return true;
            }
        }
    }
    let inside_lat = lat >= g.lat[0] - 0.5 * res_lat && lat <= g.lat[g.rows - 1] + 0.5 * res_lat;
    let inside_lon = lon >= g.lon[0] - 0.5 * res_lon && lon <= g.lon[g.cols - 1] + 0.5 * res_lon;
    !(inside_lat && inside_lon)
}

/// Every point of the route and every quarter between points is outside
/// the blocked cells.
fn assert_clear(g: &PlanningGrid, pts: &[(f64, f64)]) {
    for w in pts.windows(2) {
        let d = haversine_km(w[0].0, w[0].1, w[1].0, w[1].1);
        assert!(d <= 1.0 + 1e-9, "samples {d} km apart");
        for k in 0..4 {
            let t = k as f64 / 4.0;
            let (la, lo) = (w[0].0 + (w[1].0 - w[0].0) * t, w[0].1 + (w[1].1 - w[0].1) * t);
            assert!(
                !in_blocked(g, la, lo),
                "route enters a blocked cell at {la:.4}N {lo:.4}E"
            );
        }
    }
}

fn options(g: &PlanningGrid) -> WaypointOptions {
    WaypointOptions {
        max_waypoints: 100,
        tolerance_km: 0.0,
        altitude_amsl_m: g.params.altitude_m,
        relative_to_home_m: None,
        takeoff: g.params.valid_time,
        profile: None,
    }
}

/// The route of `path` holds every promise or says it fell back.
fn check_route(g: &PlanningGrid, path: &[usize]) -> Route {
    let r = build(g, path);
    let ll: Vec<(f64, f64)> = r.points.iter().map(|p| (p.lat, p.lon)).collect();
    assert_eq!(ll.first().copied(), Some(g.latlon(path[0])));
    let (dl, dlo) = g.latlon(path[path.len() - 1]);
    let end = ll.last().copied().unwrap_or_default();
    assert!((end.0 - dl).abs() < 1e-9 && (end.1 - dlo).abs() < 1e-9);
    if r.fallback.is_none() {
        assert!(r.clear && r.within_turn_limit, "{r:?}");
        assert_clear(g, &ll);
        let turn = max_turn_over(&ll, g.params.p_min_km);
        assert!(turn <= g.params.phi_max_deg + 1e-9, "turn {turn}");
        let len: f64 = ll
            .windows(2)
            .map(|w| haversine_km(w[0].0, w[0].1, w[1].0, w[1].1))
            .sum();
        assert!((len - r.metrics.distance_km).abs() < 1e-6);
        // The B-spline is linear in latitude and longitude, so it is no
        // longer than its control polygon drawn the same way: the grid
        // path's moves as straight lines in latitude and longitude, not the
        // great circles the grid path's own length is measured on (along a
        // parallel those are the shorter by about 1e-6 of the way).
        let poly: f64 = path
            .windows(2)
            .map(|w| {
                let ((a, b), (c, d)) = (g.latlon(w[0]), g.latlon(w[1]));
                let n = 64;
                (0..n)
                    .map(|k| {
                        let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                        haversine_km(a + (c - a) * t0, b + (d - b) * t0, a + (c - a) * t1, b + (d - b) * t1)
                    })
                    .sum::<f64>()
            })
            .sum();
        assert!(
            len <= poly * (1.0 + 1e-9),
            "the curve is longer than the grid path: {len} km against {poly} km ({} corners repaired)",
            r.repaired_corners
        );
        assert!(poly >= r.grid_path.distance_km - 1e-6);
        assert_eq!(r.within_range, len <= g.params.l_max_km);
        if let Ok(w) = waypoints::reduce(g, &r, &options(g)) {
            waypoints::check(g, &w.items).expect("waypoint rules");
            assert!(w.items.len() >= 2 && w.items.len() <= 100);
            for leg in w.items.windows(2) {
                let pts: Vec<(f64, f64)> = (0..=200)
                    .map(|k| {
                        crate::geo::sphere::intermediate(
                            leg[0].lat,
                            leg[0].lon,
                            leg[1].lat,
                            leg[1].lon,
                            k as f64 / 200.0,
                        )
                    })
                    .collect();
                for p in pts {
                    assert!(!in_blocked(g, p.0, p.1), "a leg enters a blocked cell");
                }
            }
        }
    } else {
        // The fallback is the grid path itself.
        for &i in path {
            let (la, lo) = g.latlon(i);
            assert!(ll.iter().any(|p| (p.0 - la).abs() < 1e-9 && (p.1 - lo).abs() < 1e-9));
        }
    }
    r
}

#[test]
fn a_straight_path_needs_no_repair() {
    let mut g = testgrid::random(11, 5, 9, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    g.set_endpoints(9, 17).expect("endpoints");
    let path: Vec<usize> = (9..=17).collect();
    let r = check_route(&g, &path);
    assert!(r.flyable());
    assert_eq!(r.repaired_corners, 0);
    // Along a parallel the great-circle bearing drifts by about
    // dlon * sin(lat): 2 deg * 0.5 over the whole way, far below the limit.
    assert!(r.max_turn_deg < 0.2, "{}", r.max_turn_deg);
    let w = waypoints::reduce(&g, &r, &options(&g)).expect("waypoints");
    assert_eq!(w.items.len(), 2, "{:?}", w.items);
    assert_eq!(w.items[0].eta, g.params.valid_time);
    assert!(w.items[1].eta_h > 0.0);
}

#[test]
fn a_corner_cut_over_a_hazard_is_repaired() {
    let mut g = testgrid::random(11, 5, 5, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    g.set_endpoints(0, 14).expect("endpoints");
    let path = [0, 1, 7, 13, 14];
    g.set_hazard(8, true);
    assert!(
        !crate::smooth::smooth(&g, &path, 8).clear(),
        "the plain spline cuts over (1, 3)"
    );
    let r = check_route(&g, &path);
    assert!(r.flyable(), "{r:?}");
    assert!(r.repaired_corners >= 1);
}

#[test]
fn true_headings_make_a_grid_diagonal_a_sharper_turn() {
    // East then north-east at 40N: 45 deg on grid vectors, about 52 deg by
    // true bearing. The grid path breaks the limit by true heading; the
    // route keeps it.
    let mut g = testgrid::random(3, 6, 8, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    for (i, la) in g.lat.iter_mut().enumerate() {
        *la = 40.0 + 0.25 * i as f64;
    }
    let cols = g.cols;
    g.set_endpoints(cols, 4 * cols + 5).expect("endpoints");
    let path = [cols, cols + 1, cols + 2, 2 * cols + 3, 3 * cols + 4, 4 * cols + 5];
    let grid_ll: Vec<(f64, f64)> = path.iter().map(|&i| g.latlon(i)).collect();
    assert!(max_turn_over(&grid_ll, 10.0) > 50.0);
    // Block the inside of the turn so the spline is repaired there.
    g.set_hazard(2 * cols + 2, true);
    let r = check_route(&g, &path);
    assert!(r.flyable(), "{r:?}");
}

#[test]
fn a_knight_move_across_a_blocked_cell_falls_back() {
    let mut g = testgrid::random(5, 5, 6, 0.0, testgrid::params(45.0, 4000.0, 16)).expect("grid");
    let cols = g.cols;
    g.set_endpoints(cols, 2 * cols + 4).expect("endpoints");
    // (1,0) -> (1,1) -> (2,3) -> (2,4): the knight move crosses (1,2) and (2,2).
    let path = [cols, cols + 1, 2 * cols + 3, 2 * cols + 4];
    g.set_hazard(cols + 2, true);
    let r = check_route(&g, &path);
    assert!(r.fallback.is_some(), "{r:?}");
    assert!(!r.clear, "the grid path itself crosses the hazard");
    assert!(waypoints::reduce(&g, &r, &options(&g)).is_err());
}

#[test]
fn too_many_waypoints_are_refused() {
    let mut g = testgrid::random(7, 6, 12, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    let cols = g.cols;
    g.set_endpoints(0, 5 * cols + 11).expect("endpoints");
    let path = run(&mut Optimal::new(OptimalParams::default()), &g, 0)
        .best
        .expect("a path")
        .path;
    let r = check_route(&g, &path);
    let mut o = options(&g);
    o.max_waypoints = 1;
    match waypoints::reduce(&g, &r, &o) {
        Err(waypoints::WaypointError::TooMany { needed, max: 1 }) => assert!(needed >= 2),
        other => panic!("{other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn routes_on_random_grids_are_clear_or_say_so(
        seed in 0u64..10_000,
        rows in 5usize..12,
        cols in 5usize..14,
        frac in 0.0f64..0.3,
        hazards in proptest::collection::vec((0usize..12, 0usize..14), 0..6),
        moves in prop::sample::select(vec![8u8, 16]),
    ) {
        let Some(mut g) = testgrid::random(seed, rows, cols, frac, testgrid::params(45.0, 4000.0, moves)) else {
            return Ok(());
        };
        for (r, c) in hazards {
            let idx = (r % rows) * cols + (c % cols);
            if idx != g.start && idx != g.dest {
                g.set_hazard(idx, true);
            }
        }
        let out = run(&mut Optimal::new(OptimalParams::default()), &g, 0);
        if let Some(found) = out.best {
            let r = check_route(&g, &found.path);
            if moves == 8 {
                // On 8 moves every leg stays in the cells it joins: the repair
                // always succeeds.
                prop_assert!(r.fallback.is_none(), "{:?}", r.fallback);
            }
        }
    }
}
