//! The exact optimum on the time-dependent graph (evolving weather, flight
//! levels) against brute force on tiny grids whose blocked cells move from
//! product to product and whose winds change in time, with 8 and 16 moves
//! and with the range C3 binding; and a proptest that no heuristic's path,
//! flown on the evolving weather, beats it.
//!
//! The brute force enumerates every simple path by depth-first search with
//! the graph's exact move times, and checks its best with the independent
//! path evaluation (`evolve::evaluate`).

use chrono::Duration;
use proptest::prelude::*;

use wxplan::evolve::aco::Aco4;
use wxplan::evolve::ga::Ga4;
use wxplan::evolve::iiwd::Iiwd4;
use wxplan::evolve::optimal4d;
use wxplan::evolve::{GraphSpec, TimeGraph, evaluate};
use wxplan::grid::{Cell, GridParams, PlanningGrid};
use wxplan::meteo::{RiskReading, WindModel};
use wxplan::mission::{Mission, OptimalParams};
use wxplan::planner::{Algorithm, RunCtl, run};

/// A small deterministic generator (splitmix64), so the grids need no
/// crate of their own.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

fn params(moves: u8, altitude_m: f64) -> GridParams {
    GridParams {
        altitude_m,
        valid_time: wxplan::mission::default_takeoff(),
        airspeed_kmh: 120.0,
        p_min_km: 10.0,
        phi_max_deg: if moves == 8 { 45.0 } else { 60.0 },
        l_max_km: 4000.0,
        moves,
        exempt_endpoints: false,
        wind_model: WindModel::Paper,
        risk_reading: RiskReading::Fraction,
    }
}

/// Product times (hours after take-off) of the tiny cases.
const TIMES: [f64; 7] = [0.0, 0.35, 0.8, 1.3, 1.9, 2.7, 4.0];

/// A tiny case: grids per level and product (winds drifting in time, cells
/// blocked at random in each product, the endpoints free in all).
struct Tiny {
    grids: Vec<Vec<PlanningGrid>>,
    spec: GraphSpec,
}

impl Tiny {
    fn new(seed: u64, rows: usize, cols: usize, moves: u8, levels: &[f64], blocked: f64) -> Option<Tiny> {
        let mut rng = Rng(seed);
        let lat: Vec<f64> = (0..rows).map(|r| 30.0 + 0.25 * r as f64).collect();
        let lon: Vec<f64> = (0..cols).map(|c| 110.0 + 0.25 * c as f64).collect();
        let cells = rows * cols;
        let start = rng.below(cells);
        let mut dest = rng.below(cells);
        while dest == start {
            dest = rng.below(cells);
        }
        let mut grids = Vec::new();
        for &z in levels {
            // Per cell a wind and its drift per hour (m/s).
            let wind: Vec<(f64, f64, f64, f64)> = (0..cells)
                .map(|_| {
                    (
                        rng.range(-22.0, 22.0),
                        rng.range(-15.0, 15.0),
                        rng.range(-12.0, 12.0),
                        rng.range(-8.0, 8.0),
                    )
                })
                .collect();
            let mut row = Vec::new();
            for &t in &TIMES {
                let mut cs = Vec::with_capacity(cells);
                for (i, &(u, v, du, dv)) in wind.iter().enumerate() {
                    let (u, v) = (u + du * t, v + dv * t);
                    let roll = rng.next();
                    let endpoint = i == start || i == dest;
                    let (tc, rh, ri) = if !endpoint && roll < blocked * 0.6 {
                        (-7.0, 95.0, 5.0)
                    } else if !endpoint && roll < blocked {
                        (-20.0, 30.0, -3.0)
                    } else {
                        (-10.0, rng.range(20.0, 80.0), 3.0)
                    };
                    cs.push(Cell::from_fields(tc, rh, u, v, 450.0, ri, RiskReading::Fraction));
                }
                let mut p = params(moves, z);
                p.valid_time += Duration::milliseconds((t * 3.6e6) as i64);
                let g = PlanningGrid::new(
                    lat.clone(),
                    lon.clone(),
                    cs,
                    p,
                    (start / cols, start % cols),
                    (dest / cols, dest % cols),
                )
                .ok()?;
                row.push(g);
            }
            grids.push(row);
        }
        let spec = GraphSpec {
            times_h: TIMES.to_vec(),
            products: (0..TIMES.len()).collect(),
            valid_times: grids[0].iter().map(|g| g.params.valid_time).collect(),
            hold_last: false,
            levels_m: levels.to_vec(),
            start_level: 0,
            climb_rate_ms: 1.0,
            max_changes: if levels.len() > 1 { 2 } else { 0 },
            depart_h: 0.0,
        };
        Some(Tiny { grids, spec })
    }

    fn graph(&self) -> TimeGraph {
        let refs: Vec<Vec<&PlanningGrid>> = self.grids.iter().map(|r| r.iter().collect()).collect();
        TimeGraph::from_grids(&self.grids[0][0], &refs, self.spec.clone()).expect("graph")
    }
}

/// The least arrival over every simple path, and the path; `windows`
/// false flies every move whatever the windows say.
fn brute(g: &TimeGraph, windows: bool) -> Option<(f64, Vec<(usize, usize)>)> {
    struct S<'a> {
        g: &'a TimeGraph,
        windows: bool,
        seen: Vec<bool>,
        path: Vec<(usize, usize)>,
        best: Option<(f64, Vec<(usize, usize)>)>,
    }
    fn dfs(s: &mut S<'_>, cell: usize, level: usize, m_in: Option<usize>, changes: usize, t: f64, d: f64) {
        let g = s.g;
        for m in 0..g.n_moves {
            if !g.turn_ok(m_in, m) || !g.long_enough(cell, m) {
                continue;
            }
            let Some(to) = g.step(cell, m) else { continue };
            if s.seen[to] {
                continue;
            }
            let d2 = d + g.dist_km(cell, m);
            if d2 > g.l_max_km {
                continue;
            }
            for l2 in g.level_options(level) {
                let c2 = changes + usize::from(l2 != level);
                if c2 > g.spec.max_changes {
                    continue;
                }
                let t2 = if s.windows {
                    g.arrive(level, cell, m, l2, t)
                } else {
                    g.arrive_ignoring_windows(level, cell, m, l2, t)
                };
                let Some(t2) = t2 else { continue };
                if s.best.as_ref().is_some_and(|b| t2 >= b.0) {
                    continue;
                }
                s.path.push((to, l2));
                if to == g.dest {
                    s.best = Some((t2, s.path.clone()));
                } else {
                    s.seen[to] = true;
                    dfs(s, to, l2, Some(m), c2, t2, d2);
                    s.seen[to] = false;
                }
                s.path.pop();
            }
        }
    }
    let mut s = S {
        g,
        windows,
        seen: vec![false; g.n_cells()],
        path: vec![(g.start, g.spec.start_level)],
        best: None,
    };
    s.seen[g.start] = true;
    dfs(&mut s, g.start, g.spec.start_level, None, 0, g.spec.depart_h, 0.0);
    s.best
}

/// The fewest level changes over every simple path arriving within 1e-9 h
/// of `t_star` (the ties the optimum breaks by changes, issue 25).
fn fewest_changes_at(g: &TimeGraph, t_star: f64) -> Option<usize> {
    fn dfs(
        g: &TimeGraph,
        seen: &mut [bool],
        at: (usize, usize, Option<usize>, usize),
        t: f64,
        d: f64,
        lim: f64,
        best: &mut Option<usize>,
    ) {
        let (cell, level, m_in, changes) = at;
        for m in 0..g.n_moves {
            if !g.turn_ok(m_in, m) || !g.long_enough(cell, m) {
                continue;
            }
            let Some(to) = g.step(cell, m) else { continue };
            let d2 = d + g.dist_km(cell, m);
            if seen[to] || d2 > g.l_max_km {
                continue;
            }
            for l2 in g.level_options(level) {
                let c2 = changes + usize::from(l2 != level);
                if c2 > g.spec.max_changes || best.is_some_and(|b| c2 >= b) {
                    continue;
                }
                let Some(t2) = g.arrive(level, cell, m, l2, t).filter(|&t2| t2 <= lim) else {
                    continue;
                };
                if to == g.dest {
                    *best = Some(c2);
                } else {
                    seen[to] = true;
                    dfs(g, seen, (to, l2, Some(m), c2), t2, d2, lim, best);
                    seen[to] = false;
                }
            }
        }
    }
    let mut seen = vec![false; g.n_cells()];
    seen[g.start] = true;
    let mut best = None;
    let at = (g.start, g.spec.start_level, None, 0);
    dfs(g, &mut seen, at, g.spec.depart_h, 0.0, t_star + 1e-9, &mut best);
    best
}

fn solve(g: &TimeGraph) -> optimal4d::Result4 {
    optimal4d::solve(g, &OptimalParams::default(), &mut RunCtl::default())
}

/// What the comparison over a set of cases saw, so that the test can show
/// it was not vacuous.
#[derive(Debug, Default)]
struct Seen {
    cases: usize,
    feasible: usize,
    windows_mattered: usize,
    range_bound: usize,
    branch_and_bound: usize,
    level_changes: usize,
}

/// Compares the optimum with brute force on `g`, then again with C3 set
/// just below the optimum's length.
fn check(g: &mut TimeGraph, seen: &mut Seen, what: &str) {
    for round in 0..2 {
        seen.cases += 1;
        let r = solve(g);
        let b = brute(g, true);
        assert!(
            !matches!(r.status, wxplan::planner::Status::EffortLimit { .. }),
            "{what}: effort limit"
        );
        if r.variant.starts_with("branch-and-bound") {
            seen.branch_and_bound += 1;
        }
        match (&r.best, &b) {
            (None, None) => {
                assert!(r.proven_optimal || r.status == wxplan::planner::Status::NoFeasiblePath);
                return;
            }
            (Some(p), Some((tb, pb))) => {
                seen.feasible += 1;
                assert!(r.proven_optimal, "{what}: not proven");
                let ta = p.eval.arrival_h;
                assert!(p.eval.feasible(), "{what}: optimum infeasible: {:?}", p.eval);
                assert!(
                    (ta - tb).abs() <= 1e-9 * tb.max(1.0),
                    "{what} round {round}: optimum {ta} vs brute force {tb}"
                );
                assert!(
                    (r.lower_bound_h - (ta - g.spec.depart_h)).abs() <= 1e-9 * ta.max(1.0),
                    "{what}: bound {} vs {ta}",
                    r.lower_bound_h
                );
                let (_, ev) = evaluate(g, pb);
                assert!(
                    ev.feasible() && (ev.arrival_h - tb).abs() < 1e-12,
                    "{what}: brute force path {ev:?}"
                );
                if p.eval.level_changes > 0 {
                    seen.level_changes += 1;
                }
                if round == 0 {
                    if let Some((tw, _)) = brute(g, false)
                        && tw < tb - 1e-9
                    {
                        seen.windows_mattered += 1;
                    }
                    // C3 just below the optimum's length: it binds.
                    g.l_max_km = p.eval.metrics.distance_km - 0.5;
                    seen.range_bound += 1;
                }
            }
            (a, b) => panic!(
                "{what}: optimum {:?} vs brute force {:?}",
                a.as_ref().map(|p| p.eval.arrival_h),
                b.as_ref().map(|b| b.0)
            ),
        }
    }
}

#[test]
fn the_4d_optimum_equals_brute_force_with_8_and_16_moves() {
    for moves in [8u8, 16] {
        let mut seen = Seen::default();
        for seed in 0..40u64 {
            let (rows, cols) = if moves == 8 { (4, 4) } else { (3, 4) };
            let Some(tiny) = Tiny::new(seed * 7 + u64::from(moves), rows, cols, moves, &[6000.0], 0.3) else {
                continue;
            };
            let mut g = tiny.graph();
            check(&mut g, &mut seen, &format!("{moves} moves, seed {seed}"));
        }
        eprintln!("{moves} moves: {seen:?}");
        // Not vacuous: paths were found, the windows changed the answer and
        // C3 was made binding.
        assert!(seen.feasible >= 20, "{moves}: {seen:?}");
        assert!(seen.windows_mattered >= 1, "{moves}: {seen:?}");
        assert!(seen.range_bound >= 10, "{moves}: {seen:?}");
    }
}

#[test]
fn the_3d_optimum_equals_brute_force_over_levels() {
    let mut seen = Seen::default();
    for seed in 0..30u64 {
        let moves = if seed % 2 == 0 { 8 } else { 16 };
        let Some(tiny) = Tiny::new(1000 + seed, 3, 4, moves, &[3000.0, 4500.0, 6000.0], 0.35) else {
            continue;
        };
        let mut g = tiny.graph();
        g.spec.start_level = 1;
        check(&mut g, &mut seen, &format!("levels, seed {seed}"));
        // Frozen weather over levels too: the first product held.
        let frozen_grids: Vec<Vec<&PlanningGrid>> = tiny.grids.iter().map(|r| vec![&r[0]]).collect();
        let mut spec = tiny.spec.clone();
        spec.times_h.truncate(1);
        spec.products.truncate(1);
        spec.valid_times.truncate(1);
        spec.hold_last = true;
        spec.start_level = 1;
        let mut f = TimeGraph::from_grids(&tiny.grids[0][0], &frozen_grids, spec).expect("graph");
        check(&mut f, &mut seen, &format!("levels frozen, seed {seed}"));
    }
    eprintln!("levels: {seen:?}");
    assert!(seen.feasible >= 20, "{seen:?}");
    assert!(seen.level_changes >= 3, "{seen:?}");
}

/// Issue 25: among paths that tie the least time (within 1e-9 h, as a last
/// move that climbs ties one that stays: it takes max(travel, climb)), the
/// 3D optimum flies the fewest level changes; brute force says how few.
#[test]
fn the_3d_optimum_breaks_ties_in_time_by_fewer_level_changes() {
    let (mut compared, mut tied) = (0, 0);
    for seed in 0..40u64 {
        let moves = if seed % 2 == 0 { 8 } else { 16 };
        let Some(tiny) = Tiny::new(3000 + seed, 3, 4, moves, &[3000.0, 4500.0, 6000.0], 0.3) else {
            continue;
        };
        let mut g = tiny.graph();
        g.spec.start_level = 1;
        let r = solve(&g);
        let Some(p) = &r.best else { continue };
        let fewest = fewest_changes_at(&g, p.eval.arrival_h).expect("the optimum's own path ties itself");
        if fewest < b_changes(&g, &brute(&g, true)) {
            tied += 1;
        }
        compared += 1;
        assert_eq!(
            p.eval.level_changes, fewest,
            "seed {seed}: the optimum changes level {} times at {} h, a path as fast changes {fewest}",
            p.eval.level_changes, p.eval.arrival_h
        );
    }
    eprintln!("compared {compared}, brute force's first path changed more than needed in {tied}");
    assert!(compared >= 20, "{compared}");
    assert!(tied >= 1, "no case where a tie mattered: the test would be vacuous");
}

/// Level changes of the path brute force found first (it keeps the first
/// of equal arrivals, as the search used to).
fn b_changes(g: &TimeGraph, b: &Option<(f64, Vec<(usize, usize)>)>) -> usize {
    b.as_ref().map_or(0, |(_, p)| evaluate(g, p).1.level_changes)
}

#[test]
fn frozen_weather_at_one_level_is_the_static_optimum() {
    let mut compared = 0;
    for seed in 0..30u64 {
        let moves = if seed % 2 == 0 { 8 } else { 16 };
        let Some(tiny) = Tiny::new(500 + seed, 5, 5, moves, &[6000.0], 0.25) else {
            continue;
        };
        let base = &tiny.grids[0][0];
        let mut spec = tiny.spec.clone();
        spec.times_h.truncate(1);
        spec.products.truncate(1);
        spec.valid_times.truncate(1);
        spec.hold_last = true;
        let g = TimeGraph::from_grids(base, &[vec![base]], spec).expect("graph");
        let r = solve(&g);
        let s = run(Algorithm::Optimal.planner(&Mission::default()).as_mut(), base, 0);
        match (&r.best, &s.best) {
            (Some(a), Some(b)) => {
                let (ta, tb) = (a.eval.metrics.flight_time_h, b.eval.metrics.flight_time_h);
                assert!(
                    (ta - tb).abs() < 1e-9 * tb.max(1.0),
                    "seed {seed}: 4D {ta} vs static {tb}"
                );
                compared += 1;
            }
            (None, None) => {}
            (a, b) => panic!("seed {seed}: 4D {:?} vs static {:?}", a.is_some(), b.is_some()),
        }
    }
    assert!(compared >= 15, "{compared}");
}

/// ACO on the time-dependent graph, at one level and over three: its paths
/// are feasible on the graph (windows, turn, changes, range), repeat with
/// the seed, never arrive before the optimum, and reach it on some cases.
#[test]
fn aco_on_the_time_dependent_graph_is_feasible_and_never_beats_the_optimum() {
    let mut m = small().aco;
    m.iterations = 30;
    for levels in [&[6000.0][..], &[3000.0, 4500.0, 6000.0][..]] {
        let (mut found, mut at_optimum, mut changed) = (0, 0, 0);
        for seed in 0..30u64 {
            let Some(tiny) = Tiny::new(3000 + seed, 5, 5, if seed % 2 == 0 { 8 } else { 16 }, levels, 0.2) else {
                continue;
            };
            let mut g = tiny.graph();
            g.spec.start_level = levels.len() / 2;
            let opt = solve(&g);
            let r = Aco4::new(m.clone()).plan(&g, seed, &mut RunCtl::default());
            let again = Aco4::new(m.clone()).plan(&g, seed, &mut RunCtl::default());
            assert_eq!(
                r.best.as_ref().map(|p| &p.path),
                again.best.as_ref().map(|p| &p.path),
                "seed {seed}"
            );
            let Some(p) = r.best else {
                assert_eq!(r.outcome.status, wxplan::planner::Status::NoFeasiblePath);
                continue;
            };
            found += 1;
            assert!(p.eval.feasible(), "seed {seed}: {:?}", p.eval);
            assert!(p.eval.level_changes <= g.spec.max_changes, "seed {seed}");
            let b = opt
                .best
                .as_ref()
                .map(|o| o.eval.arrival_h)
                .expect("an optimum where ACO found a path");
            assert!(
                p.eval.arrival_h >= b - 1e-9 * b.max(1.0),
                "seed {seed}: {} < {b}",
                p.eval.arrival_h
            );
            if p.eval.arrival_h <= b + 1e-9 * b.max(1.0) {
                at_optimum += 1;
            }
            if p.eval.level_changes > 0 {
                changed += 1;
            }
        }
        eprintln!(
            "{} levels: found {found}, at the optimum {at_optimum}, with changes {changed}",
            levels.len()
        );
        assert!(found >= 15, "{levels:?}: {found}");
        assert!(at_optimum >= 5, "{levels:?}: {at_optimum}");
        if levels.len() > 1 {
            assert!(changed >= 1, "{levels:?}: {changed}");
        }
    }
}

/// GA on the time-dependent graph, at one level and over three: its paths
/// are feasible on the graph (windows at their own times, turn, changes,
/// range), repeat with the seed, never arrive before the optimum, and reach
/// it on some cases.
#[test]
fn ga_on_the_time_dependent_graph_is_feasible_and_never_beats_the_optimum() {
    let mut m = small().ga;
    m.generations = 30;
    for levels in [&[6000.0][..], &[3000.0, 4500.0, 6000.0][..]] {
        let (mut found, mut at_optimum, mut changed) = (0, 0, 0);
        for seed in 0..30u64 {
            let Some(tiny) = Tiny::new(5000 + seed, 5, 5, if seed % 2 == 0 { 8 } else { 16 }, levels, 0.2) else {
                continue;
            };
            let mut g = tiny.graph();
            g.spec.start_level = levels.len() / 2;
            let opt = solve(&g);
            let r = Ga4::new(m.clone()).plan(&g, seed, &mut RunCtl::default());
            let again = Ga4::new(m.clone()).plan(&g, seed, &mut RunCtl::default());
            assert_eq!(
                r.best.as_ref().map(|p| &p.path),
                again.best.as_ref().map(|p| &p.path),
                "seed {seed}"
            );
            let Some(p) = r.best else {
                assert_eq!(r.outcome.status, wxplan::planner::Status::NoFeasiblePath);
                continue;
            };
            found += 1;
            assert!(p.eval.feasible(), "seed {seed}: {:?}", p.eval);
            assert_eq!(evaluate(&g, &p.path).1, p.eval, "seed {seed}");
            assert!(p.eval.level_changes <= g.spec.max_changes, "seed {seed}");
            let b = opt
                .best
                .as_ref()
                .map(|o| o.eval.arrival_h)
                .expect("an optimum where GA found a path");
            assert!(
                p.eval.arrival_h >= b - 1e-9 * b.max(1.0),
                "seed {seed}: {} < {b}",
                p.eval.arrival_h
            );
            if p.eval.arrival_h <= b + 1e-9 * b.max(1.0) {
                at_optimum += 1;
            }
            if p.eval.level_changes > 0 {
                changed += 1;
            }
        }
        eprintln!(
            "{} levels: found {found}, at the optimum {at_optimum}, with changes {changed}",
            levels.len()
        );
        assert!(found >= 15, "{levels:?}: {found}");
        assert!(at_optimum >= 5, "{levels:?}: {at_optimum}");
        if levels.len() > 1 {
            assert!(changed >= 1, "{levels:?}: {changed}");
        }
    }
}

/// A mission whose heuristics run small budgets.
fn small() -> Mission {
    let mut m = Mission::default();
    m.iiwd.i_max = 15;
    m.iiwd.n_iwd = 10;
    m.aco.iterations = 15;
    m.aco.n_ants = 10;
    m.ga.generations = 15;
    m.ga.population = 20;
    m.qlearn.episodes = 2_000;
    m.qlearn.batch = 500;
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every heuristic plans on the weather at take-off (the frozen plan);
    /// flown on the evolving weather, a feasible plan never arrives before
    /// the 4D optimum. Nor do IIWD, ACO and GA on the time-dependent graph,
    /// nor a random simple walk.
    #[test]
    fn no_heuristic_beats_the_4d_optimum(seed in 0u64..1_000_000, sixteen in any::<bool>()) {
        let moves = if sixteen { 16 } else { 8 };
        let Some(tiny) = Tiny::new(seed, 5, 5, moves, &[6000.0], 0.2) else {
            return Ok(());
        };
        let g = tiny.graph();
        let r = solve(&g);
        prop_assume!(!matches!(r.status, wxplan::planner::Status::EffortLimit { .. }));
        let best = r.best.as_ref().map(|p| p.eval.arrival_h);
        let m = small();
        let base = &tiny.grids[0][0];
        let mut paths: Vec<(String, Vec<usize>)> = Vec::new();
        for a in Algorithm::ALL {
            if let Some(f) = run(a.planner(&m).as_mut(), base, seed).best {
                paths.push((a.name().to_string(), f.path));
            }
        }
        // IIWD on the time-dependent graph itself (wxplan and paper presets).
        for params in [m.iiwd.clone(), m.iiwd.literal()] {
            let r = Iiwd4::new(params).plan(&g, seed, &mut RunCtl::default());
            if let Some(p) = r.best {
                prop_assert!(p.eval.feasible(), "iiwd 4d returned an infeasible path: {:?}", p.eval);
                let b = best.unwrap_or(f64::NEG_INFINITY);
                prop_assert!(p.eval.arrival_h >= b - 1e-9 * b.abs().max(1.0), "iiwd 4d: {} before the optimum {:?}", p.eval.arrival_h, best);
            }
        }
        // ACO on the time-dependent graph.
        let r = Aco4::new(m.aco.clone()).plan(&g, seed, &mut RunCtl::default());
        if let Some(p) = r.best {
            prop_assert!(p.eval.feasible(), "aco 4d returned an infeasible path: {:?}", p.eval);
            let b = best.unwrap_or(f64::NEG_INFINITY);
            prop_assert!(p.eval.arrival_h >= b - 1e-9 * b.abs().max(1.0), "aco 4d: {} before the optimum {:?}", p.eval.arrival_h, best);
        }
        // GA on the time-dependent graph.
        let r = Ga4::new(m.ga.clone()).plan(&g, seed, &mut RunCtl::default());
        if let Some(p) = r.best {
            prop_assert!(p.eval.feasible(), "ga 4d returned an infeasible path: {:?}", p.eval);
            let b = best.unwrap_or(f64::NEG_INFINITY);
            prop_assert!(p.eval.arrival_h >= b - 1e-9 * b.abs().max(1.0), "ga 4d: {} before the optimum {:?}", p.eval.arrival_h, best);
        }
        let mut rng = Rng(seed ^ 0xABCD);
        for i in 0..200 {
            let mut seen = vec![false; g.n_cells()];
            let mut path = vec![g.start];
            seen[g.start] = true;
            let mut m_in = None;
            while let Some(&cell) = path.last() {
                if cell == g.dest {
                    break;
                }
                let options: Vec<(usize, usize)> = (0..g.n_moves)
                    .filter(|&mv| g.turn_ok(m_in, mv))
                    .filter_map(|mv| g.step(cell, mv).map(|to| (mv, to)))
                    .filter(|&(_, to)| !seen[to])
                    .collect();
                if options.is_empty() {
                    break;
                }
                let (mv, to) = options[rng.below(options.len())];
                seen[to] = true;
                path.push(to);
                m_in = Some(mv);
            }
            paths.push((format!("walk {i}"), path));
        }
        for (name, path) in &paths {
            let cells: Vec<(usize, usize)> = path.iter().map(|&c| (c, 0)).collect();
            let (_, ev) = evaluate(&g, &cells);
            if ev.feasible() {
                let b = best.unwrap_or(f64::NEG_INFINITY);
                prop_assert!(ev.arrival_h >= b - 1e-9 * b.abs().max(1.0), "{}: {} before the optimum {:?}", name, ev.arrival_h, best);
            }
        }
    }
}
