use super::*;
use crate::grid::testgrid;

/// A one-level graph over `grids` at `times`.
pub(crate) fn graph_of(grids: &[PlanningGrid], times: &[f64]) -> TimeGraph {
    let base = &grids[0];
    let spec = GraphSpec {
        times_h: times.to_vec(),
        products: (0..times.len()).collect(),
        valid_times: vec![crate::mission::default_takeoff(); times.len()],
        hold_last: false,
        levels_m: vec![base.params.altitude_m],
        start_level: 0,
        climb_rate_ms: 5.0,
        max_changes: 0,
        depart_h: 0.0,
    };
    let refs: Vec<&PlanningGrid> = grids.iter().collect();
    TimeGraph::from_grids(base, &[refs], spec).expect("graph")
}

/// Numerical integration of the speed: the time to fly `r` km from `t`.
fn integrate(g: &TimeGraph, cell: usize, m: usize, t: f64) -> Option<f64> {
    let r = g.dist_km(cell, m);
    let (mut x, mut t) = (0.0, t);
    let dt = 1e-6;
    while x < r {
        let v = g.ground_at(0, cell, m, t);
        if !positive(v) {
            return None;
        }
        let v2 = g.ground_at(0, cell, m, t + dt);
        if !positive(v2) {
            return None;
        }
        let step = 0.5 * (v + v2) * dt;
        if x + step >= r {
            return Some(t + dt * (r - x) / step);
        }
        x += step;
        t += dt;
    }
    Some(t)
}

#[test]
fn travel_time_integrates_the_linear_ground_speed() {
    let params = testgrid::params(45.0, 4000.0, 8);
    let grids: Vec<PlanningGrid> = (0..6)
        .filter_map(|k| testgrid::random(7 + k, 4, 4, 0.0, params.clone()))
        .collect();
    assert_eq!(grids.len(), 6);
    // Short intervals, so that a move spans several.
    let g = graph_of(&grids, &[0.0, 0.05, 0.12, 0.2, 0.45, 0.9]);
    let mut checked = 0;
    for cell in 0..g.n_cells() {
        for m in 0..g.n_moves {
            if g.step(cell, m).is_none() {
                continue;
            }
            for t in [0.0, 0.01, 0.05, 0.07, 0.15, 0.3] {
                let exact = g.fly(0, cell, m, t, false);
                let num = integrate(&g, cell, m, t);
                match (exact, num) {
                    (Some(a), Some(b)) => {
                        assert!((a - b).abs() < 1e-5, "{cell} {m} {t}: {a} vs {b}");
                        checked += 1;
                    }
                    (None, None) => {}
                    (a, b) => {
                        // Near a zero of the speed the two may disagree by
                        // the numerical step only.
                        let t_end = a.or(b).unwrap_or(t);
                        assert!(
                            (g.ground_at(0, cell, m, t_end)).abs() < 1.0 || t_end > 0.89,
                            "{cell} {m} {t}: {a:?} vs {b:?}"
                        );
                    }
                }
            }
        }
    }
    assert!(checked > 100, "{checked}");
}

/// A one-level graph on a 5 x 5 grid at `times` whose move (centre,
/// its first move) is `dist_km` long with ground speeds `speeds`.
fn one_move(times: &[f64], hold_last: bool, dist_km: f64, speeds: &[f64]) -> (TimeGraph, usize, usize) {
    let mut params = testgrid::params(180.0, 4000.0, 8);
    params.p_min_km = 1.0;
    let grid = testgrid::random(11, 5, 5, 0.0, params).expect("grid");
    let grids = vec![grid; times.len()];
    let mut g = graph_of(&grids, times);
    g.spec.hold_last = hold_last;
    let cell = 12;
    let m = (0..g.n_moves).find(|&m| g.step(cell, m).is_some()).expect("a move");
    g.set_move_for_test(0, cell, m, dist_km, speeds);
    (g, cell, m)
}

#[test]
fn travel_time_at_known_values() {
    let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
    // Accelerating 100 -> 200 km/h over 1 h: 100 t + 50 t^2 = 150 at t = 1.
    let (g, c, m) = one_move(&[0.0, 1.0, 2.0], false, 150.0, &[100.0, 200.0, 200.0]);
    assert!(
        close(g.fly(0, c, m, 0.0, false), 1.0),
        "{:?}",
        g.fly(0, c, m, 0.0, false)
    );
    // Departing at 0.5 (150 km/h), the rest of the interval covers 87.5 km.
    let (g, c, m) = one_move(&[0.0, 1.0, 2.0], false, 87.5, &[100.0, 200.0, 200.0]);
    assert!(close(g.fly(0, c, m, 0.5, false), 1.0));
    // Across an interval: 150 km in the first, 200 km at 200 km/h after.
    let (g, c, m) = one_move(&[0.0, 1.0, 2.0], false, 350.0, &[100.0, 200.0, 200.0]);
    assert!(close(g.fly(0, c, m, 0.0, false), 2.0));
    // Decelerating 200 -> 100: 200 t - 50 t^2 = 150 at t = 1.
    let (g, c, m) = one_move(&[0.0, 1.0], false, 150.0, &[200.0, 100.0]);
    assert!(close(g.fly(0, c, m, 0.0, false), 1.0));
    // Slowing to a stop at 0.5 h (25 km flown by then): 20 km take
    // t with t^2 - t + 0.2 = 0, t = (1 - sqrt 0.2) / 2; 30 km are never flown.
    let (g, c, m) = one_move(&[0.0, 1.0], false, 20.0, &[100.0, -100.0]);
    assert!(close(g.fly(0, c, m, 0.0, false), (1.0 - 0.2f64.sqrt()) / 2.0));
    let (g, c, m) = one_move(&[0.0, 1.0], false, 30.0, &[100.0, -100.0]);
    assert_eq!(g.fly(0, c, m, 0.0, false), None);
    // No extrapolation: 150 km at 100 km/h end past the last product.
    let (g, c, m) = one_move(&[0.0, 1.0], false, 150.0, &[100.0, 100.0]);
    assert_eq!(g.fly(0, c, m, 0.0, false), None);
    assert_eq!(g.arrive(0, c, m, 0, 0.0), None);
    // Frozen weather holds the one product: 150 km at 100 km/h.
    let (g, c, m) = one_move(&[0.0], true, 150.0, &[100.0]);
    assert!(close(g.fly(0, c, m, 0.0, false), 1.5));
    assert!(close(g.fly(0, c, m, 7.0, false), 8.5));
}

#[test]
fn the_relaxed_move_waits_for_a_positive_speed() {
    // -50 -> 100 km/h over [0, 1]: zero at 1/3 h, slope 150 km/h^2; from
    // rest 15 km take 2 r / sqrt(2 s r) = 30 / sqrt(4500) h.
    let (g, c, m) = one_move(&[0.0, 1.0, 2.0], false, 15.0, &[-50.0, 100.0, 100.0]);
    assert_eq!(g.arrive(0, c, m, 0, 0.0), None);
    let e = g.earliest(0, c, m, 0, 0.0).expect("a departure");
    assert!((e - (1.0 / 3.0 + 30.0 / 4500f64.sqrt())).abs() < 1e-9, "{e}");
    // Departing just after the zero arrives just after the relaxed arrival.
    let a = g.arrive(0, c, m, 0, 1.0 / 3.0 + 1e-9).expect("flies");
    assert!(a >= e && a - e < 1e-3, "{a} {e}");
}

#[test]
fn later_departures_never_arrive_earlier() {
    let params = testgrid::params(45.0, 4000.0, 16);
    let grids: Vec<PlanningGrid> = (0..5)
        .filter_map(|k| testgrid::random(30 + k, 5, 5, 0.0, params.clone()))
        .collect();
    let g = graph_of(&grids, &[0.0, 0.1, 0.15, 0.3, 0.32]);
    for cell in 0..g.n_cells() {
        for m in 0..g.n_moves {
            let mut last = f64::NEG_INFINITY;
            let mut last_relaxed = f64::NEG_INFINITY;
            for i in 0..300 {
                let t = i as f64 * 0.001;
                if let Some(a) = g.fly(0, cell, m, t, false) {
                    assert!(a >= last - 1e-12, "{cell} {m} {t}: {a} < {last}");
                    assert!(a > t);
                    last = a;
                }
                let e = g.earliest(0, cell, m, 0, t).unwrap_or(f64::INFINITY);
                assert!(
                    e >= last_relaxed - 1e-12,
                    "relaxed {cell} {m} {t}: {e} < {last_relaxed}"
                );
                last_relaxed = e;
                // Never later than any exact departure at or after t.
                for j in i..(i + 40).min(300) {
                    if let Some(a) = g.arrive(0, cell, m, 0, j as f64 * 0.001) {
                        assert!(e <= a + 1e-12, "{cell} {m} {t}: relaxed {e} > exact {a}");
                    }
                }
            }
        }
    }
}

#[test]
fn windows_span_the_products_around_the_move() {
    let params = testgrid::params(45.0, 4000.0, 8);
    let mut grids: Vec<PlanningGrid> = (0..3)
        .filter_map(|k| testgrid::random(50 + k, 4, 4, 0.0, params.clone()))
        .collect();
    let (s, d) = (grids[0].start, grids[0].dest);
    for g in grids.iter_mut() {
        g.set_endpoints(s, d).expect("endpoints");
    }
    // Block cell 5 in the middle product only.
    let cell = (0..16).find(|&c| c != s && c != d).expect("a cell");
    grids[1].cells[cell].blocked = Some(Infeasible::Icing);
    let g = graph_of(&grids, &[0.0, 1.0, 2.0]);
    assert!(g.free_over(0, cell, 0, 0));
    assert!(!g.free_over(0, cell, 0, 1));
    assert!(g.free_over(0, cell, 2, 2));
    // [0.2, 0.9]: products 0 and 1.
    assert_eq!(g.window(0.2, 0.9), Some((0, 1)));
    assert_eq!(g.window(1.0, 1.0), Some((1, 1)));
    assert_eq!(g.window(1.5, 2.0), Some((1, 2)));
    assert_eq!(g.window(2.0, 2.5), None);
    assert_eq!(g.window(0.0, 0.0), Some((0, 0)));
    // Risk interpolates linearly.
    let r = g.risk_at(0, s, 0.25);
    let (r0, r1) = (grids[0].cells[s].risk, grids[1].cells[s].risk);
    assert!((r - (0.75 * r0 + 0.25 * r1)).abs() < 1e-12);
}

#[test]
fn frozen_weather_gives_the_static_edge_times() {
    let params = testgrid::params(45.0, 4000.0, 16);
    let grid = testgrid::random(3, 6, 6, 0.2, params).expect("grid");
    let spec = GraphSpec {
        times_h: vec![0.0],
        products: vec![0],
        valid_times: vec![grid.params.valid_time],
        hold_last: true,
        levels_m: vec![grid.params.altitude_m],
        start_level: 0,
        climb_rate_ms: 5.0,
        max_changes: 0,
        depart_h: 0.0,
    };
    let g = TimeGraph::from_grids(&grid, &[vec![&grid]], spec).expect("graph");
    for cell in 0..grid.n_cells() {
        for m in 0..grid.n_moves() {
            let e = grid.edge(cell, m);
            let a = g.arrive(0, cell, m, 0, 0.0);
            match (e, a) {
                (Some(e), Some(a)) => assert_eq!(a, e.time_h),
                (None, None) => {}
                (e, a) => panic!("{cell} {m}: edge {e:?}, arrival {a:?}"),
            }
        }
    }
}
