use super::*;
use crate::grid::testgrid;

fn small_params() -> IiwdParams {
    IiwdParams {
        n_iwd: 20,
        i_max: 30,
        ..IiwdParams::default()
    }
}

#[test]
fn paths_are_feasible_and_runs_repeat() {
    let mut found = 0;
    for seed in 0..40 {
        let Some(g) = testgrid::random(seed, 8, 10, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
            continue;
        };
        let mut a = Iiwd::new(small_params());
        let out = super::super::run(&mut a, &g, seed);
        if let Some(f) = &out.best {
            found += 1;
            assert!(f.eval.feasible(), "seed {seed}: {:?}", f.eval);
            assert_eq!(f.path.first(), Some(&g.start));
            assert_eq!(f.path.last(), Some(&g.dest));
            let mut b = Iiwd::new(small_params());
            let again = super::super::run(&mut b, &g, seed);
            assert_eq!(again.best.as_ref().map(|f| &f.path), Some(&f.path));
        } else {
            assert_eq!(out.status, Status::NoFeasiblePath);
        }
    }
    assert!(found > 20, "only {found} of 40 grids solved");
}

/// A calm grid on the equator (no wind, so ground speed = airspeed =
/// 120 km/h; no risk, so h = d), `rows` x `cols` cells of 0.25 degrees,
/// row 0 at latitude -0.25; except the `icy` cells, with Ic = 20 (T -7
/// C, RH 60 %), DoR 0, so D = 0.2 and h = (1 + e^-5) d into them.
fn calm(rows: usize, cols: usize, start: (usize, usize), dest: (usize, usize), icy: &[usize]) -> PlanningGrid {
    let lat = (0..rows).map(|r| -0.25 + 0.25 * r as f64).collect();
    let lon = (0..cols).map(|c| 0.25 * c as f64).collect();
    let params = testgrid::params(45.0, 4000.0, 8);
    let cell = |t, rh| crate::grid::Cell::from_fields(t, rh, 0.0, 0.0, 450.0, 3.0, params.risk_reading);
    let cells = (0..rows * cols)
        .map(|i| {
            if icy.contains(&i) {
                cell(-7.0, 60.0)
            } else {
                cell(-20.0, 30.0)
            }
        })
        .collect();
    PlanningGrid::new(lat, lon, cells, params, start, dest).expect("calm grid")
}

/// Moves E, NE and SE of the move set.
const E: usize = 0;
const NE: usize = 1;
const SE: usize = 7;

/// The probabilities of (15)-(16) for a drop at the centre of a 3 x 3
/// grid that arrived by an east move: its candidates under the 45
/// degree turn limit are E, NE and SE, with h = d = 27.79873 km (E) and
/// 39.31328 km (NE, SE).
fn centre_step(p: &IiwdParams, soils: [(usize, f64); 3]) -> Vec<(usize, f64)> {
    let g = calm(3, 3, (1, 0), (1, 2), &[]);
    let centre = 4;
    let mut soil = vec![1000.0; g.n_cells() * g.n_moves()];
    for (m, x) in soils {
        soil[centre * g.n_moves() + m] = x;
    }
    let mut drop = WaterDrop::at_start(&g, p, 4);
    let e = g.edge(g.start, E).expect("edge");
    drop.flow(p, E, &e, &mut 1000.0);
    assert_eq!(drop.cur, centre);
    for m in [E, NE, SE] {
        let e = g.edge(centre, m).expect("edge");
        assert_eq!(e.h_km, e.dist_km, "no risk: h = d");
    }
    step_probabilities(p, &g, &soil, &drop, |c| c == 3 || c == centre)
}

fn assert_probs(got: &[(usize, f64)], want: [(usize, f64); 3]) {
    assert_eq!(got.len(), 3, "{got:?}");
    for (&(m, pg), (mw, pw)) in got.iter().zip(want) {
        assert_eq!(m, mw, "{got:?}");
        assert!((pg - pw).abs() <= 1e-6 * pw, "move {m}: {pg} against {pw} ({got:?})");
    }
}

#[test]
fn one_drop_step_draws_by_formulas_15_and_16() {
    // The printed algorithm: f * h, epsilon 0.01, no goal term, no filter.
    let paper = IiwdParams::preset(crate::mission::Preset::Paper);
    // Every soil positive: g = soil, f = 1 / (0.01 + soil), P ~ f h.
    let got = centre_step(&paper, [(E, 300.0), (NE, 600.0), (SE, 200.0)]);
    assert_probs(&got, [(E, 0.2612058), (NE, 0.1847032), (SE, 0.5540910)]);
    // A negative soil: g = soil - min (16), so E gets f = 1 / 0.01.
    let got = centre_step(&paper, [(E, -40.0), (NE, 600.0), (SE, 200.0)]);
    assert_probs(&got, [(E, 0.9999190), (NE, 2.209492e-5), (SE, 5.891824e-5)]);
    // wxplan's selection without its goal term and filter (which would
    // rule out NE and SE here: both lead into a corner the turn limit
    // cannot leave): f / h, epsilon 100.
    let inverse = IiwdParams {
        goal: GoalMeasure::None,
        prune: Prune::None,
        ..IiwdParams::default()
    };
    let got = centre_step(&inverse, [(E, -40.0), (NE, 600.0), (SE, 200.0)]);
    assert_probs(&got, [(E, 0.7671488), (NE, 0.07330500), (SE, 0.1595462)]);
    // Soil off: 1/h alone.
    let no_soil = IiwdParams {
        use_soil: false,
        ..inverse
    };
    let got = centre_step(&no_soil, [(E, -40.0), (NE, 600.0), (SE, 200.0)]);
    // 1/27.79873 : 1/39.31328 : 1/39.31328
    assert_probs(&got, [(E, 0.4142132), (NE, 0.2928934), (SE, 0.2928934)]);
}

#[test]
fn a_move_updates_velocity_and_soils_by_formulas_19_to_23() {
    // The centre is icy: h = (1 + e^-5) 27.79873 = 27.98604 km into it.
    let g = calm(3, 3, (1, 0), (1, 2), &[4]);
    let p = IiwdParams::default();
    let mut drop = WaterDrop::at_start(&g, &p, 4);
    let e = g.edge(g.start, E).expect("edge");
    assert!((e.h_km - 27.986038).abs() < 1e-6, "{e:?}");
    let mut edge_soil = 2.0;
    drop.flow(&p, E, &e, &mut edge_soil);
    // (19): 120 + 1 / (0.01 + 1 * 2^2).
    assert!((drop.velocity - 120.2493766).abs() < 1e-7, "{}", drop.velocity);
    // (22): time = h / vg = 27.98604 km / 120 km/h = 0.2332170 h;
    // (21): delta = 1 / (0.01 + 1 * time^2) = 15.53032;
    // (20): soil = (1 - 0.8) 2 - 0.8 delta = -12.02426; (23): 0 + delta.
    assert!((edge_soil - -12.024258).abs() < 1e-6, "{edge_soil}");
    assert!((drop.soil - 15.530323).abs() < 1e-6, "{}", drop.soil);
    assert_eq!(
        (drop.cur, drop.prev_move, drop.path.as_slice()),
        (4, Some(E), &[3, 4][..])
    );
    // The flight time is d / vg, not h / vg.
    assert!((drop.dist_km - 27.798732).abs() < 1e-6 && (drop.time_h - 0.2316561).abs() < 1e-7);
    // A second move, NE from the centre with soil 1000: velocity
    // + 1 / (0.01 + 1e6), delta = 1 / (0.01 + (39.31328 / 120)^2) = 8.523060.
    let e = g.edge(4, NE).expect("edge");
    let mut edge_soil = 1000.0;
    drop.flow(&p, NE, &e, &mut edge_soil);
    assert!((drop.velocity - 120.2493776).abs() < 1e-7, "{}", drop.velocity);
    assert!((edge_soil - 193.181552).abs() < 1e-6, "{edge_soil}");
    assert!((drop.soil - 24.053383).abs() < 1e-6, "{}", drop.soil);
}

#[test]
fn the_global_update_24_in_both_forms_on_a_known_path() {
    // DESIGN section 3's worked example: rho 0.9, soil 1000, soil_IWD
    // 500, N_IWD = N_IB = 20 (a path of 20 cells along row 0).
    let g = calm(2, 21, (0, 0), (0, 19), &[]);
    let path: Vec<usize> = (0..20).collect();
    let n = g.n_moves();
    for (update, want) in [(GlobalUpdate::Paper, 102.368421), (GlobalUpdate::Shah2009, 1876.315789)] {
        let p = IiwdParams {
            n_iwd: 20,
            rho: 0.9,
            global_update: update,
            ..IiwdParams::default()
        };
        let mut soil = vec![1000.0; g.n_cells() * n];
        global_update(&p, &g, &mut soil, &path, 500.0);
        for c in 0..19 {
            let x = soil[c * n + E];
            assert!((x - want).abs() < 1e-6, "{update:?} edge {c}: {x}, want {want}");
        }
        // Only the path's edges change.
        let changed = soil.iter().filter(|&&x| x != 1000.0).count();
        assert_eq!(changed, 19, "{update:?}");
    }
}

#[test]
fn the_paper_preset_is_the_printed_algorithm_and_does_no_exact_search() {
    use crate::mission::Preset;
    let paper = IiwdParams::preset(Preset::Paper);
    assert_eq!(paper, IiwdParams::default().literal());
    assert_eq!(
        (paper.goal, paper.prune, paper.selection, paper.epsilon, paper.use_soil),
        (GoalMeasure::None, Prune::None, Selection::Literal, 0.01, true)
    );
    assert!(!Iiwd::new(paper.clone()).uses_exact_search());
    assert!(Iiwd::new(IiwdParams::default()).uses_exact_search());
    let label = Iiwd::new(paper.clone()).variant();
    assert_eq!(
        label,
        "paper preset: no goal term, no filter, soil, eps 0.01, h, paper update"
    );
    let label = Iiwd::new(IiwdParams::default()).variant();
    assert_eq!(
        label,
        "wxplan preset: goal path (beta 8), exact filter, soil, eps 100, 1/h, paper update"
    );
    let label = Iiwd::new(IiwdParams {
        prune: Prune::Exact,
        ..paper
    })
    .variant();
    assert!(
        label.starts_with("paper preset, modified: no goal term, exact filter"),
        "{label}"
    );
}

#[test]
fn without_the_exact_filter_drops_walk_into_traps_and_with_it_never() {
    // The 45 degree turn limit makes traps near the edges of a grid; the
    // exact filter forbids moves into them, the distance flown does not.
    let (mut trapped, mut exact_dead) = (0, 0);
    for seed in 0..20 {
        let Some(g) = testgrid::random(seed, 8, 10, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
            continue;
        };
        if !bounds::length_to_go(&g).at_start.is_finite() {
            continue;
        }
        for (prune, count) in [(Prune::None, &mut trapped), (Prune::Exact, &mut exact_dead)] {
            let p = IiwdParams {
                prune,
                goal: GoalMeasure::None,
                n_iwd: 20,
                i_max: 5,
                ..IiwdParams::default()
            };
            let mut dead = 0;
            let mut ctl = RunCtl {
                cancel: None,
                deadline: Default::default(),
                on_progress: Some(Box::new(|pr: &Progress<'_>| dead += pr.fates.dead_end)),
            };
            Iiwd::new(p).plan(&g, seed, &mut ctl);
            drop(ctl);
            *count += dead;
        }
    }
    assert_eq!(exact_dead, 0);
    assert!(trapped > 0, "{trapped}");
}

#[test]
fn cancel_stops_before_the_first_iteration() {
    let g = testgrid::random(2, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    let flag = std::sync::atomic::AtomicBool::new(true);
    let mut ctl = RunCtl {
        cancel: Some(&flag),
        deadline: Default::default(),
        on_progress: None,
    };
    let out = Iiwd::new(small_params()).plan(&g, 1, &mut ctl);
    assert_eq!(out.status, Status::Cancelled);
    assert_eq!(out.iterations, 0);
}

#[test]
fn progress_is_reported_every_iteration() {
    let g = testgrid::random(4, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    let mut seen = Vec::new();
    {
        let mut ctl = RunCtl {
            cancel: None,
            deadline: Default::default(),
            on_progress: Some(Box::new(|p: &Progress<'_>| {
                seen.push((p.iteration, p.fates.launched()));
            })),
        };
        Iiwd::new(small_params()).plan(&g, 3, &mut ctl);
    }
    assert_eq!(seen.len(), 30);
    assert!(seen.iter().enumerate().all(|(i, &(it, n))| it == i + 1 && n == 20));
}

#[test]
fn progress_counts_this_iterations_drops_per_cell() {
    let g = testgrid::random(4, 8, 10, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
    let mut checked = 0;
    {
        let mut ctl = RunCtl {
            cancel: None,
            deadline: Default::default(),
            on_progress: Some(Box::new(|p: &Progress<'_>| {
                let v = p.visits.expect("visit counts while watched");
                assert_eq!(v.len(), g.n_cells());
                // Every drop starts at the start; the arrivals end at the destination.
                assert_eq!(v[g.start], 20, "iteration {}", p.iteration);
                assert_eq!(v[g.dest] as usize, p.fates.arrived);
                assert!(v.iter().all(|&n| n <= 20));
                if let Some(f) = p.iteration_best {
                    assert!(f.path.iter().all(|&c| v[c] >= 1));
                }
                checked += 1;
            })),
        };
        Iiwd::new(small_params()).plan(&g, 3, &mut ctl);
    }
    assert_eq!(checked, 30);
}
