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

/// The edge table keeps 16 bytes of each edge and recomputes the rest; what
/// it gives must be what building the edge gives, bit for bit, hazards and
/// blocked cells included.
#[test]
fn stored_edges_are_the_built_edges_bit_for_bit() {
    for (seed, moves) in [(7, 8), (8, 16)] {
        let mut g = testgrid::random(seed, 9, 11, 0.3, testgrid::params(45.0, 4000.0, moves)).expect("grid");
        g.set_hazard(40, true);
        let mut edges = 0;
        for idx in 0..g.n_cells() {
            for m in 0..g.n_moves() {
                let built = g.compute_edge(idx, m);
                assert_eq!(g.edge(idx, m), built, "cell {idx} move {m}");
                if let Some(e) = built {
                    assert_eq!(e.time_h.to_bits(), (e.dist_km / e.ground_kmh).to_bits());
                    let risk = g.cells[e.to as usize].risk;
                    let h = crate::meteo::difficulty(e.dist_km, if risk.is_finite() { risk } else { 0.0 });
                    assert_eq!(e.h_km.to_bits(), h.to_bits(), "cell {idx} move {m}");
                    edges += 1;
                }
            }
        }
        assert!(edges > g.n_cells(), "{edges} edges: the grid is too blocked to test");
    }
}

/// Issue 12's footprint: a cell's values (72 bytes), its moves' stored
/// edges (16 bytes each) and its difficulty factor; no `Option<Edge>`
/// (48 bytes a move) per cell any more.
#[test]
fn a_cell_costs_about_210_bytes_with_8_moves() {
    let g = testgrid::random(3, 60, 80, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    let per_cell = g.heap_bytes() as f64 / g.n_cells() as f64;
    assert!((200.0..216.0).contains(&per_cell), "{per_cell:.1} bytes a cell");
}
