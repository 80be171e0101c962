//! The 4D/3D IIWD draws by the same formulas as the frozen grid's: on a
//! one-product graph its first-step probabilities are the 2D ones, and on
//! both they fall with the risk D of a fast corridor (1/h) or rise with it
//! (the literal h), the risk read at the time the move arrives.

use super::*;
use crate::evolve::graph::tests::graph_of;
use crate::grid::{Cell, PlanningGrid, testgrid};
use crate::mission::{Preset, Selection};
use crate::planner::iiwd::{WaterDrop, step_probabilities};

/// East of the move set.
const E: usize = 0;

/// A 3 x 3 grid on the equator from (1, 0) to (1, 2), a westerly of 20 m/s
/// everywhere (so the straight east move is the fastest), no risk except at
/// the centre: icing Ic = 2 (RH - 50) at T = -7 C, DoR 0, so D = Ic / 100.
fn corridor(centre_rh: f64) -> PlanningGrid {
    let lat = (0..3).map(|r| -0.25 + 0.25 * r as f64).collect();
    let lon = (0..3).map(|c| 0.25 * c as f64).collect();
    let params = testgrid::params(45.0, 4000.0, 8);
    let cells = (0..9)
        .map(|i| {
            let (t, rh) = if i == 4 { (-7.0, centre_rh) } else { (-20.0, 30.0) };
            Cell::from_fields(t, rh, 20.0, 0.0, 450.0, 3.0, params.risk_reading)
        })
        .collect();
    PlanningGrid::new(lat, lon, cells, params, (1, 0), (1, 2)).expect("corridor grid")
}

fn params(selection: Selection) -> IiwdParams {
    IiwdParams {
        goal: GoalMeasure::None,
        prune: Prune::None,
        selection,
        ..IiwdParams::preset(Preset::Wxplan)
    }
}

/// P(east) of a fresh drop on the frozen grid (2D) and on the one-product
/// time-dependent graph of the same grid (4D).
fn p_east(grid: &PlanningGrid, p: &IiwdParams) -> (f64, f64) {
    let soil = vec![p.soil_init; grid.n_cells() * grid.n_moves()];
    let drop = WaterDrop::at_start(grid, p, 4);
    let two = step_probabilities(p, grid, &soil, &drop, |c| c == grid.start);
    let mut g = graph_of(std::slice::from_ref(grid), &[0.0]);
    g.spec.hold_last = true;
    let four = Iiwd4::new(p.clone()).first_step_probabilities(&g);
    assert_eq!(two.len(), four.len(), "{two:?} against {four:?}");
    for (&(m2, p2), &(m4, l4, p4)) in two.iter().zip(&four) {
        assert_eq!((m2, l4), (m4, 0));
        assert!((p2 - p4).abs() <= 1e-12, "move {m2}: 2D {p2}, 4D {p4}");
    }
    let east = |v: &[(usize, f64)]| v.iter().find(|x| x.0 == E).map(|x| x.1).expect("east");
    (east(&two), east(&four.iter().map(|x| (x.0, x.2)).collect::<Vec<_>>()))
}

#[test]
fn first_step_probabilities_fall_with_the_risk_as_in_2d() {
    // D = 0, 0.2, 0.4, 0.5 at the centre (RH 50, 60, 70, 75).
    let grids: Vec<PlanningGrid> = [50.0, 60.0, 70.0, 75.0].map(corridor).into();
    let risks: Vec<f64> = grids.iter().map(|g| g.cells[4].risk).collect();
    assert_eq!(risks.len(), 4);
    for (r, want) in risks.iter().zip([0.0, 0.2, 0.4, 0.5]) {
        assert!((r - want).abs() < 1e-9, "{risks:?}");
    }
    let inverse: Vec<(f64, f64)> = grids.iter().map(|g| p_east(g, &params(Selection::Inverse))).collect();
    let literal: Vec<(f64, f64)> = grids.iter().map(|g| p_east(g, &params(Selection::Literal))).collect();
    for w in inverse.windows(2) {
        assert!(w[1].0 < w[0].0 && w[1].1 < w[0].1, "1/h: {inverse:?}");
    }
    for w in literal.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 > w[0].1, "h: {literal:?}");
    }
    // The east move is the fastest; without risk 1/h favours it (the
    // shortest), with D = 0.5 its h is (1 + e^-2) d.
    let h0 = grids[0].edge(grids[0].start, E).expect("edge").h_km;
    let h3 = grids[3].edge(grids[3].start, E).expect("edge").h_km;
    assert!((h3 / h0 - (1.0 + (-2.0f64).exp())).abs() < 1e-12);
}

#[test]
fn the_risk_is_read_at_the_time_the_move_arrives() {
    // The centre calm in the first product and at D = 0.5 in the second,
    // 0.4 h later: the east move arrives about 0.14 h after take-off, when
    // the risk is about a third of the way, so P(east) lies between the two
    // products' frozen values.
    let (calm, risky) = (corridor(50.0), corridor(75.0));
    let p = params(Selection::Inverse);
    let (calm_p, _) = p_east(&calm, &p);
    let (risky_p, _) = p_east(&risky, &p);
    let g = graph_of(&[calm.clone(), risky.clone()], &[0.0, 0.4]);
    let four = Iiwd4::new(p.clone()).first_step_probabilities(&g);
    let east = four.iter().find(|x| x.0 == E).map(|x| x.2).expect("east");
    assert!(risky_p < east && east < calm_p, "{risky_p} < {east} < {calm_p}");
    // Exactly the risk interpolated at the arrival.
    let t2 = g.arrive(0, g.start, E, 0, 0.0).expect("east move");
    let d = g.risk_at(0, calm.step(calm.start, E).expect("centre"), t2);
    assert!(d > 0.1 && d < 0.4, "D {d} at {t2} h");
}
