use std::sync::atomic::AtomicBool;

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::super::bounds::lower_bounds;
use super::*;
use crate::grid::testgrid;

/// Every simple path from start to destination that keeps C1-C3 by the
/// edge table, each checked by `evaluate`: the least time and its path.
struct Brute {
    best: Option<(f64, Vec<usize>)>,
    arrivals: u64,
}

fn brute(grid: &PlanningGrid) -> Brute {
    fn go(
        grid: &PlanningGrid,
        cell: usize,
        m_in: Option<usize>,
        d: f64,
        path: &mut Vec<usize>,
        seen: &mut [bool],
        out: &mut Brute,
    ) {
        for m in 0..grid.n_moves() {
            if !grid.turn_ok(m_in, m) {
                continue;
            }
            let Some(e) = grid.edge(cell, m) else { continue };
            let to = e.to as usize;
            let d2 = d + e.dist_km;
            if seen[to] || d2 > grid.params.l_max_km {
                continue;
            }
            path.push(to);
            if to == grid.dest {
                let ev = grid.evaluate(path);
                assert!(ev.feasible(), "brute force path {path:?} fails evaluate: {ev:?}");
                out.arrivals += 1;
                let t = ev.metrics.flight_time_h;
                if out.best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                    out.best = Some((t, path.clone()));
                }
            } else {
                seen[to] = true;
                go(grid, to, Some(m), d2, path, seen, out);
                seen[to] = false;
            }
            path.pop();
        }
    }
    let mut out = Brute {
        best: None,
        arrivals: 0,
    };
    let mut seen = vec![false; grid.n_cells()];
    seen[grid.start] = true;
    let mut path = vec![grid.start];
    go(grid, grid.start, None, 0.0, &mut path, &mut seen, &mut out);
    out
}

fn plan(grid: &PlanningGrid) -> Outcome {
    super::super::run(&mut Optimal::new(OptimalParams::default()), grid, 0)
}

fn rel_close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Checks the planner against brute force on one grid; returns the
/// brute-force optimum.
/// A run with `max_expansions` and `plain_budget` expansions before the
/// range bound.
fn plan_with(grid: &PlanningGrid, max_expansions: u64, stages: Stages) -> Outcome {
    Optimal::new(OptimalParams { max_expansions }).solve(grid, &mut RunCtl::default(), stages)
}

/// Every strengthening from the start.
const EAGER: Stages = Stages {
    range_after: 0,
    refine_after: 0,
};
/// Each strengthening after a few expansions.
const STAGGERED: Stages = Stages {
    range_after: 2,
    refine_after: 4,
};
/// The range bound from the start, never refined bounds.
const RANGE_ONLY: Stages = Stages {
    range_after: 0,
    refine_after: u64::MAX,
};

/// Checks the planner against brute force on one grid, as it runs, with
/// the range bound from the start, and with every bound from the start; returns the brute-force optimum
/// and whether the range bound and the refined bounds were used.
fn check_exact(grid: &PlanningGrid, what: &str) -> (Option<(f64, Vec<usize>)>, bool, bool) {
    let b = brute(grid);
    let (mut range_bound, mut refined) = (false, false);
    let max = OptimalParams::default().max_expansions;
    for out in [
        plan(grid),
        plan_with(grid, max, RANGE_ONLY),
        plan_with(grid, max, EAGER),
    ] {
        range_bound |= out.variant.contains(RANGE_BOUND);
        refined |= out.variant.contains(REFINED);
        check_outcome(grid, &out, &b, what);
    }
    (b.best, range_bound, refined)
}

fn check_outcome(grid: &PlanningGrid, out: &Outcome, b: &Brute, what: &str) {
    match (&out.best, &b.best) {
        (Some(f), Some((bt, bp))) => {
            assert_eq!(out.status, Status::Done, "{what}");
            assert!(out.proven_optimal, "{what}");
            assert!(f.eval.feasible(), "{what}: {:?} {:?}", f.path, f.eval);
            assert_eq!(f.eval, grid.evaluate(&f.path), "{what}");
            let t = f.eval.metrics.flight_time_h;
            assert!(
                rel_close(t, *bt),
                "{what}: planner {t} ({:?}), brute force {bt} ({bp:?})",
                f.path
            );
        }
        (None, None) => {
            assert_eq!(out.status, Status::NoFeasiblePath, "{what}");
            assert!(!out.proven_optimal, "{what}");
        }
        (p, q) => panic!("{what}: planner {p:?} ({:?}), brute force {q:?}", out.status),
    }
    assert_eq!(out.iterations, 1);
}

#[derive(Default, Debug)]
struct Counts {
    grids: usize,
    with_path: usize,
    no_path: usize,
    revisit: usize,
    revisit_slower: usize,
    c3_binding: usize,
    /// C3 cases where the Lagrangian range bound was computed.
    range_bound: usize,
    /// Grids where refined bounds were used.
    refined: usize,
    c3_no_path: usize,
}

type Config = (f64, u8, &'static [(usize, usize)]);

/// The turn limits, move sets and shapes of the tiny grids: brute force
/// grows fast with the turn limit, so the 90 degree grids are smaller.
const CONFIGS: [Config; 4] = [
    (45.0, 8, &[(3, 3), (4, 4), (5, 4), (4, 5), (5, 5), (6, 5), (6, 6)]),
    (45.0, 16, &[(3, 3), (4, 4), (5, 4), (4, 5), (5, 5), (6, 5), (6, 6)]),
    (90.0, 8, &[(3, 3), (3, 4), (4, 3), (4, 4), (5, 4), (4, 5)]),
    (90.0, 16, &[(3, 3), (3, 4), (4, 3), (4, 4)]),
];

/// Tiny grid number `seed`. One in three is a looping case: 45 degrees,
/// the destination next to the start and the UAV already
/// flying across the line to it, so that the destination lies inside its
/// turning circle; that is where the turn limit forces loops, and the
/// state search's walk may cross itself.
fn tiny_grid(seed: u64, l_max_km: f64) -> Option<PlanningGrid> {
    const LOOPING: [(usize, usize); 6] = [(5, 4), (4, 5), (5, 5), (6, 5), (5, 6), (6, 6)];
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let (mut phi, moves, shapes) = CONFIGS[seed as usize % CONFIGS.len()];
    let (mut rows, mut cols) = shapes[(seed as usize / CONFIGS.len()) % shapes.len()];
    let blocked = if seed % 3 == 2 {
        [0.0, 0.1][(seed as usize / 7) % 2]
    } else {
        [0.0, 0.15, 0.3][(seed as usize / 7) % 3]
    };
    let looping = seed % 3 == 2;
    if looping {
        phi = 45.0;
        (rows, cols) = LOOPING[(seed as usize / 3) % LOOPING.len()];
    }
    let mut g = testgrid::random(seed, rows, cols, blocked, testgrid::params(phi, l_max_km, moves))?;
    if looping {
        let (sr, sc) = g.rc(g.start);
        let near: Vec<usize> = (0..g.n_cells())
            .filter(|&i| {
                let (r, c) = g.rc(i);
                i != g.start && g.cells[i].blocked.is_none() && r.abs_diff(sr) <= 1 && c.abs_diff(sc) <= 1
            })
            .collect();
        if !near.is_empty() {
            let dest = near[rng.random_range(0..near.len())];
            g.set_endpoints(g.start, dest).ok()?;
        }
        // Across the line to the destination, give or take 45 degrees.
        let ((sr, sc), (dr, dc)) = (g.rc(g.start), g.rc(g.dest));
        let toward = (dr as f64 - sr as f64).atan2(dc as f64 - sc as f64);
        let side = if rng.random::<bool>() { 90f64 } else { -90.0 };
        let a = toward + (side + rng.random_range(-45f64..45.0)).to_radians();
        g.set_initial_dir(Some(crate::geo::Vec2::new(a.cos(), a.sin())));
    } else if rng.random::<f64>() < 0.4 {
        let a = rng.random_range(0.0..std::f64::consts::TAU);
        g.set_initial_dir(Some(crate::geo::Vec2::new(a.cos(), a.sin())));
    }
    Some(g)
}

#[test]
fn exact_against_brute_force_on_tiny_grids() {
    let mut c = Counts::default();
    for seed in 0..4800u64 {
        let Some(mut g) = tiny_grid(seed, 1e9) else { continue };
        let (rows, cols, phi, moves) = (g.rows, g.cols, g.params.phi_max_deg, g.n_moves());
        let what = format!(
            "seed {seed} {rows}x{cols} phi {phi} moves {moves} dir {:?}",
            g.initial_dir
        );
        c.grids += 1;
        let tg = to_go(&g, |e| e.time_h, &RunCtl::default()).expect("not cancelled");
        let walk = state_walk(&g, &tg);
        let revisits = walk.as_ref().is_some_and(|w| !w.simple);
        c.revisit += usize::from(revisits);
        let (best, _, refined) = check_exact(&g, &what);
        c.refined += usize::from(refined);
        let Some((t_free, p_free)) = best else {
            c.no_path += 1;
            continue;
        };
        c.with_path += 1;
        if revisits && walk.as_ref().is_some_and(|w| t_free > w.time_h * (1.0 + 1e-12)) {
            // The optimum is strictly slower than the walk: the branch
            // and bound had to find another path.
            c.revisit_slower += 1;
        }
        // C3 just under the unconstrained optimum's length, and well under.
        let len = g.evaluate(&p_free).metrics.distance_km;
        for frac in [1.0 - 1e-9, 0.93] {
            g.params.l_max_km = len * frac;
            c.grids += 1;
            let (best, range_bound, refined) = check_exact(&g, &format!("{what} l_max {}", g.params.l_max_km));
            c.range_bound += usize::from(range_bound);
            c.refined += usize::from(refined);
            match best {
                Some((t, _)) if t > t_free * (1.0 + 1e-12) => c.c3_binding += 1,
                Some(_) => {}
                None => c.c3_no_path += 1,
            }
        }
    }
    eprintln!("{c:?}");
    assert!(c.grids >= 5000, "{c:?}");
    assert!(c.revisit >= 20, "{c:?}");
    assert!(c.revisit_slower >= 10, "{c:?}");
    assert!(c.c3_binding >= 50, "{c:?}");
    assert!(c.range_bound >= 50, "{c:?}");
    assert!(c.refined >= 50, "{c:?}");
    assert!(c.no_path + c.c3_no_path >= 10, "{c:?}");
}

fn is_simple(path: &[usize]) -> bool {
    let mut cells = path.to_vec();
    cells.sort_unstable();
    cells.windows(2).all(|w| w[0] != w[1])
}

/// Whether brute force is cheap enough on this grid.
fn small(g: &PlanningGrid) -> bool {
    let cells = g.n_cells();
    let phi = g.params.phi_max_deg;
    cells <= 12 || (cells <= 16 && phi <= 90.0) || (cells <= 30 && phi <= 45.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn returned_paths_keep_every_constraint(
        seed in 0u64..1_000_000,
        rows in 2usize..8,
        cols in 2usize..8,
        blocked in 0.0f64..0.4,
        phi in prop_oneof![Just(45.0), Just(90.0), Just(135.0)],
        moves in prop_oneof![Just(8u8), Just(16u8)],
        l_max in prop_oneof![Just(1e9), 30.0f64..400.0],
        dir in proptest::option::of(0.0f64..std::f64::consts::TAU),
    ) {
        let Some(mut g) = testgrid::random(seed, rows, cols, blocked, testgrid::params(phi, l_max, moves)) else {
            return Ok(());
        };
        if let Some(a) = dir {
            g.set_initial_dir(Some(crate::geo::Vec2::new(a.cos(), a.sin())));
        }
        let out = plan(&g);
        match out.status {
            Status::Done => {
                let f = out.best.as_ref().expect("Done carries a path");
                let ev = g.evaluate(&f.path);
                prop_assert!(ev.feasible(), "{:?} {:?}", f.path, ev);
                prop_assert!(ev.constraints.all());
                prop_assert!(is_simple(&f.path), "{:?}", f.path);
                prop_assert_eq!(f.path.first(), Some(&g.start));
                prop_assert_eq!(f.path.last(), Some(&g.dest));
                prop_assert_eq!(f.eval, ev);
                prop_assert!(out.proven_optimal);
            }
            Status::NoFeasiblePath => {
                prop_assert!(out.best.is_none());
                prop_assert!(!out.proven_optimal);
            }
            other => prop_assert!(false, "unexpected status {:?}", other),
        }
        if small(&g) {
            let b = brute(&g);
            match (&out.best, &b.best) {
                (Some(f), Some((bt, _))) => prop_assert!(rel_close(f.eval.metrics.flight_time_h, *bt)),
                (None, None) => {}
                (p, q) => prop_assert!(false, "planner {:?}, brute force {:?}", p, q),
            }
        }
    }
}

/// Tiny grids where the branch and bound runs and proves an optimum:
/// those whose state walk repeats a cell, and those with L_max just under
/// the length of the unconstrained optimum.
fn branch_and_bound_cases() -> Vec<(PlanningGrid, f64)> {
    let solve = |g: PlanningGrid| {
        let out = plan(&g);
        let f = out.best.as_ref()?;
        let t = f.eval.metrics.flight_time_h;
        let len = f.eval.metrics.distance_km;
        let bb = out.variant.starts_with("branch-and-bound") && out.status == Status::Done;
        Some((g, t, len, bb))
    };
    let mut cases = Vec::new();
    for (mut g, t, len, bb) in (0..4800u64).filter_map(|seed| tiny_grid(seed, 1e9)).filter_map(solve) {
        if bb {
            cases.push((g.clone(), t));
        }
        g.params.l_max_km = len * (1.0 - 1e-9);
        if let Some((g, t, _, true)) = solve(g) {
            cases.push((g, t));
        }
    }
    cases
}

#[test]
fn effort_limit_brackets_the_optimum() {
    let cases = branch_and_bound_cases();
    let (mut limited, mut with_best, mut above_walk, mut with_range, mut with_refined) = (0, 0, 0, 0, 0);
    let runs = [0, 1, 2, 5, 20, 100]
        .into_iter()
        .flat_map(|m| [(m, STAGES), (m, EAGER), (m, RANGE_ONLY), (m, STAGGERED)]);
    for (g, opt) in &cases {
        let walk_bound = lower_bounds(g).time_h.at_start;
        for (max_expansions, stages) in runs.clone() {
            let out = plan_with(g, max_expansions, stages);
            match out.status {
                Status::EffortLimit { lower_bound_h } => {
                    limited += 1;
                    with_range += usize::from(out.variant.contains(RANGE_BOUND));
                    with_refined += usize::from(out.variant.contains(REFINED));
                    assert!(!out.proven_optimal);
                    assert!(lower_bound_h <= opt * (1.0 + 1e-12), "{lower_bound_h} > {opt}");
                    assert!(
                        lower_bound_h >= walk_bound * (1.0 - 1e-12),
                        "{lower_bound_h} < {walk_bound}"
                    );
                    if lower_bound_h > walk_bound * (1.0 + 1e-9) {
                        above_walk += 1;
                    }
                    if let Some(f) = &out.best {
                        with_best += 1;
                        assert!(f.eval.feasible());
                        assert!(f.eval.metrics.flight_time_h >= opt * (1.0 - 1e-12));
                        assert!(lower_bound_h <= f.eval.metrics.flight_time_h);
                    }
                    if max_expansions == 0 {
                        assert!(out.best.is_none());
                        assert_eq!(lower_bound_h, walk_bound);
                    }
                }
                Status::Done => {
                    // Finished within the limit: the same optimum.
                    assert!(max_expansions > 0);
                    let t = out.best.as_ref().expect("path").eval.metrics.flight_time_h;
                    assert!(rel_close(t, *opt));
                }
                other => panic!("unexpected status {other:?}"),
            }
        }
    }
    eprintln!(
        "{} branch-and-bound grids, {limited} limited runs, {with_best} with a path, {above_walk} with a bound above \
             the walk, {with_range} with the range bound, {with_refined} with refined bounds",
        cases.len()
    );
    assert!(cases.len() >= 200);
    assert!(limited >= 500 && with_best >= 50 && above_walk >= 100 && with_range >= 100 && with_refined >= 100);
}

#[test]
fn a_raised_cancel_flag_stops_at_once() {
    let cases = branch_and_bound_cases();
    let flag = AtomicBool::new(true);
    for (g, _) in cases.iter().take(20) {
        let mut reports = 0;
        let mut ctl = RunCtl {
            cancel: Some(&flag),
            deadline: Default::default(),
            on_progress: Some(Box::new(|_: &Progress<'_>| reports += 1)),
        };
        let out = Optimal::new(OptimalParams::default()).plan(g, 0, &mut ctl);
        drop(ctl);
        assert_eq!(out.status, Status::Cancelled);
        assert_eq!(out.work, 0);
        assert!(out.best.is_none() && !out.proven_optimal);
        assert_eq!(reports, 1);
    }
}

#[test]
fn progress_reports_the_incumbents_and_the_result() {
    let cases = branch_and_bound_cases();
    for (g, _) in &cases {
        let mut seen: Vec<f64> = Vec::new();
        let mut ctl = RunCtl {
            cancel: None,
            deadline: Default::default(),
            on_progress: Some(Box::new(|p: &Progress<'_>| {
                assert_eq!((p.iteration, p.total), (1, 1));
                seen.push(p.best.map_or(f64::INFINITY, |f| f.eval.metrics.flight_time_h));
            })),
        };
        let out = Optimal::new(OptimalParams::default()).plan(g, 0, &mut ctl);
        drop(ctl);
        let t = out.best.as_ref().expect("path").eval.metrics.flight_time_h;
        // At least one incumbent and the final report, both the optimum
        // at the end; the incumbents only improve.
        assert!(seen.len() >= 2, "{seen:?}");
        assert_eq!(seen.last(), Some(&t));
        assert!(seen.windows(2).all(|w| w[1] <= w[0]), "{seen:?}");
    }
}

#[test]
fn paper_mission_is_solved_by_the_state_search() {
    let m = crate::mission::Mission::default();
    let src = crate::world::open_weather(&m).expect("synthetic weather");
    let g = PlanningGrid::from_source(&m, &*src, src.product_at(m.route.takeoff)).expect("grid");
    let out = plan(&g);
    assert_eq!(out.status, Status::Done);
    assert!(out.proven_optimal);
    let f = out.best.expect("a path");
    assert!(f.eval.feasible(), "{:?}", f.eval);
    let lb = lower_bounds(&g);
    assert!(rel_close(f.eval.metrics.flight_time_h, lb.time_h.at_start));
}
