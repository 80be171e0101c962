use super::*;

#[test]
fn turn_limit_on_grid_vectors() {
    let g = testgrid::random(1, 5, 5, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    // east then north-east: 45 degrees, allowed; east then north: 90, not.
    assert!(g.turn_ok(Some(0), 1));
    assert!(!g.turn_ok(Some(0), 2));
    assert!(g.turn_ok(None, 4));
    let g16 = testgrid::random(1, 5, 5, 0.0, testgrid::params(45.0, 4000.0, 16)).expect("grid");
    assert_eq!(g16.n_moves(), 16);
    // east then the knight move (1, 2): about 26.6 degrees.
    assert!(g16.turn_ok(Some(0), 8));
}

#[test]
fn evaluate_counts_risk_after_the_start_and_checks_constraints() {
    let mut g = testgrid::random(3, 4, 6, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    g.set_endpoints(0, 3).expect("endpoints");
    let path = [0, 1, 2, 3];
    let e = g.evaluate(&path);
    assert!(e.connected, "{e:?}");
    assert!(e.constraints.all());
    let risk: f64 = path[1..].iter().map(|&i| g.cells[i].risk).sum();
    assert!((e.metrics.risk_degree - risk).abs() < 1e-12);
    // A 90 degree turn breaks C2.
    g.set_endpoints(0, g.cols + 1).expect("endpoints");
    let e = g.evaluate(&[0, 1, g.cols + 1]);
    assert!(!e.constraints.max_turn);
    // A revisit breaks connectivity.
    let e = g.evaluate(&[0, 1, 0, g.cols + 1]);
    assert!(!e.connected);
}

#[test]
fn hazard_removes_the_edges_into_a_cell() {
    let mut g = testgrid::random(5, 5, 5, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    g.set_endpoints(0, 24).expect("endpoints");
    let mid = 12;
    assert!((0..8).any(|m| g.step(mid, m).and_then(|s| g.move_between(s, mid)).is_some()));
    g.set_hazard(mid, true);
    for src in 0..25 {
        for m in 0..8 {
            if let Some(e) = g.edge(src, m) {
                assert_ne!(e.to as usize, mid);
            }
        }
    }
    g.set_hazard(mid, false);
    assert!((0..25).any(|s| (0..8).any(|m| g.edge(s, m).map(|e| e.to as usize) == Some(mid))));
}
