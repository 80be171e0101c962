//! The route and its waypoints on every shipped mission, for every
//! algorithm and seeds 1-5: the route is clear of every blocked cell, turns
//! within phi_max over any stretch of p_min by true bearing, stays within
//! the range, and its waypoint legs are clear, at least p_min long and turn
//! within phi_max. The checks here share no code with the construction:
//! they walk the curve and the legs densely and look the cells up from the
//! grid's axes.
//!
//! IIWD (ours and the printed one) and the optimum run with the missions' own settings; ACO, GA and
//! the two Q-learning variants with the small budgets of tests/baselines.rs
//! (their full budgets take minutes per run on this machine): the route is
//! built from whatever path they return.

use std::path::{Path, PathBuf};

use wxplan::geo::sphere::{bearing_change_deg, final_bearing_deg, haversine_km, initial_bearing_deg, intermediate};
use wxplan::grid::PlanningGrid;
use wxplan::meteo::Infeasible;
use wxplan::mission::Mission;
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;
use wxplan::route;

const GFS: &str = "gfs.t12z.pgrbf120.2p5deg.grib2";

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The shipped mission, the GFS one pointed at the shared data folder when
/// the checkout does not lie beside `shared/`. `None` when its data are
/// missing (only the GFS mission has data outside the repository).
fn mission(name: &str) -> Option<Mission> {
    let mut m = Mission::load(&repo(&format!("missions/{name}"))).expect("shipped mission parses");
    if m.weather.files.is_empty() {
        return Some(m);
    }
    let f = m.resolve(&m.weather.files[0]);
    if !f.is_file() {
        let alt = [repo("../shared/data"), PathBuf::from("/work/shared/data")]
            .into_iter()
            .map(|d| d.join(GFS))
            .find(|p| p.is_file())?;
        m.weather.files = vec![alt];
    }
    Some(m)
}

fn small(m: &Mission, algo: Algorithm) -> Mission {
    let mut m = m.clone();
    match algo {
        Algorithm::Iiwd | Algorithm::IiwdPaper | Algorithm::Optimal => {}
        _ => {
            m.aco.iterations = 30;
            m.ga.generations = 30;
            m.qlearn.episodes = 20_000;
            m.qlearn.batch = 5_000;
        }
    }
    m
}

/// Whether (lat, lon) lies inside a blocked cell by more than 1e-4 of a
/// cell, or off the grid.
fn in_blocked(g: &PlanningGrid, lat: f64, lon: f64) -> bool {
    let (rl, ro) = (g.lat[1] - g.lat[0], g.lon[1] - g.lon[0]);
    let (y, x) = ((lat - g.lat[0]) / rl, (lon - g.lon[0]) / ro);
    if y < -0.5 || x < -0.5 || y > g.rows as f64 - 0.5 || x > g.cols as f64 - 0.5 {
        return true;
    }
    let (r0, c0) = (y.round() as i64, x.round() as i64);
    for r in r0 - 1..=r0 + 1 {
        for c in c0 - 1..=c0 + 1 {
            if r < 0 || c < 0 || r as usize >= g.rows || c as usize >= g.cols {
                continue;
            }
            if (y - r as f64).abs() >= 0.5 - 1e-4 || (x - c as f64).abs() >= 0.5 - 1e-4 {
                continue;
            }
            let idx = r as usize * g.cols + c as usize;
            let b = g.cells[idx].blocked;
            let exempt =
                g.params.exempt_endpoints && (idx == g.start || idx == g.dest) && b != Some(Infeasible::Hazard);
            if b.is_some() && !exempt {
                return true;
            }
        }
    }
    false
}

/// Total change of true bearing over the worst stretch of `window` km of
/// a dense polyline (turns at points and along the great circles).
fn worst_turn(ll: &[(f64, f64)], window: f64) -> f64 {
    let mut ev = Vec::new();
    let mut d = 0.0;
    let mut prev: Option<f64> = None;
    for w in ll.windows(2) {
        let len = haversine_km(w[0].0, w[0].1, w[1].0, w[1].1);
        if len < 1e-9 {
            continue;
        }
        let ib = initial_bearing_deg(w[0].0, w[0].1, w[1].0, w[1].1);
        let fb = final_bearing_deg(w[0].0, w[0].1, w[1].0, w[1].1);
        if let Some(p) = prev {
            ev.push((d, bearing_change_deg(p, ib).abs()));
        }
        ev.push((d + len / 2.0, bearing_change_deg(ib, fb).abs()));
        prev = Some(fb);
        d += len;
    }
    let mut best: f64 = 0.0;
    for i in 0..ev.len() {
        let s: f64 = ev[i..]
            .iter()
            .take_while(|e| e.0 - ev[i].0 <= window)
            .map(|e| e.1)
            .sum();
        best = best.max(s);
    }
    best
}

fn check(name: &str, algo: Algorithm, seed: u64, setup: &Setup, m: &Mission) -> Option<route::Route> {
    let g = &setup.grid;
    let out = run(algo.planner(m).as_mut(), g, seed);
    let found = out.best.filter(|f| f.eval.feasible())?;
    let what = format!("{name} {} seed {seed}", algo.name());
    let r = route::build(g, &found.path);
    assert!(r.fallback.is_none(), "{what}: {:?}", r.fallback);
    assert!(r.clear && r.within_turn_limit && r.within_range, "{what}: {r:?}");
    let ll: Vec<(f64, f64)> = r.points.iter().map(|p| (p.lat, p.lon)).collect();
    for w in ll.windows(2) {
        assert!(
            haversine_km(w[0].0, w[0].1, w[1].0, w[1].1) <= 1.0,
            "{what}: samples over 1 km apart"
        );
        for k in 0..8 {
            let t = k as f64 / 8.0;
            let (la, lo) = (w[0].0 + (w[1].0 - w[0].0) * t, w[0].1 + (w[1].1 - w[0].1) * t);
            assert!(
                !in_blocked(g, la, lo),
                "{what}: the route enters a blocked cell at {la:.4}N {lo:.4}E"
            );
        }
    }
    let turn = worst_turn(&ll, g.params.p_min_km);
    assert!(
        turn <= g.params.phi_max_deg + 1e-9,
        "{what}: the route turns {turn:.2} deg over p_min"
    );
    let len: f64 = ll
        .windows(2)
        .map(|w| haversine_km(w[0].0, w[0].1, w[1].0, w[1].1))
        .sum();
    assert!(len <= g.params.l_max_km, "{what}: {len} km");
    let plan = wxplan::export::from_setup_with_route(setup, &found.path, r.clone(), algo.name(), seed, false)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let wps = &plan.waypoints.items;
    assert!(wps.len() >= 2 && wps.len() <= 100, "{what}: {} waypoints", wps.len());
    assert_eq!(
        (wps[0].lat, wps[0].lon),
        g.latlon(found.path[0]),
        "{what}: starts at the start"
    );
    let last = wps[wps.len() - 1].clone();
    assert_eq!(
        (last.lat, last.lon),
        g.latlon(found.path[found.path.len() - 1]),
        "{what}"
    );
    for (k, leg) in wps.windows(2).enumerate() {
        let d = haversine_km(leg[0].lat, leg[0].lon, leg[1].lat, leg[1].lon);
        assert!(d >= g.params.p_min_km, "{what}: leg {k} is {d} km");
        let n = (d / 0.25).ceil() as usize;
        for s in 0..=n {
            let (la, lo) = intermediate(leg[0].lat, leg[0].lon, leg[1].lat, leg[1].lon, s as f64 / n as f64);
            assert!(
                !in_blocked(g, la, lo),
                "{what}: leg {k} enters a blocked cell at {la:.4}N {lo:.4}E"
            );
        }
        assert!(leg[1].eta > leg[0].eta, "{what}: times of arrival increase");
    }
    for w in wps.windows(3) {
        let fb = final_bearing_deg(w[0].lat, w[0].lon, w[1].lat, w[1].lon);
        let ib = initial_bearing_deg(w[1].lat, w[1].lon, w[2].lat, w[2].lon);
        let t = bearing_change_deg(fb, ib).abs();
        assert!(
            t <= g.params.phi_max_deg + 1e-9,
            "{what}: turn {t} at waypoint {}",
            w[1].seq
        );
    }
    Some(r)
}

fn all_algorithms(name: &str) {
    let Some(m) = mission(name) else {
        eprintln!("SKIPPED {name}: its GRIB file is not in ../shared/data (nor /work/shared/data)");
        return;
    };
    let setup = Setup::from_mission(m.clone()).expect("mission loads");
    let mut routes = 0;
    for algo in Algorithm::ALL {
        let m = small(&m, algo);
        for seed in 1..=5 {
            if check(name, algo, seed, &setup, &m).is_some() {
                routes += 1;
            }
        }
    }
    assert!(routes >= 5, "{name}: only {routes} runs found a feasible path");
}

#[test]
fn kmg_dlc_routes() {
    all_algorithms("kmg-dlc.toml");
}

#[test]
fn jgn_foc_routes() {
    all_algorithms("jgn-foc.toml");
}

#[test]
fn classroom_routes() {
    all_algorithms("classroom.toml");
}

/// kmg-dlc-forecasts.toml is a flight's events (new forecast products):
/// the routes of plans on the products valid 6 and 12 hours after take-off.
#[test]
fn kmg_dlc_forecasts_routes() {
    let m = mission("kmg-dlc.toml").expect("mission");
    let mut setup = Setup::from_mission(m.clone()).expect("mission loads");
    let mut routes = 0;
    for product in [2, 4] {
        setup.grid =
            wxplan::world::build_grid(&m, setup.source.as_ref(), product, m.route.altitude_m, false).expect("grid");
        for algo in Algorithm::ALL {
            let m = small(&m, algo);
            for seed in 1..=5 {
                if check(&format!("kmg-dlc product {product}"), algo, seed, &setup, &m).is_some() {
                    routes += 1;
                }
            }
        }
    }
    assert!(routes >= 10, "only {routes} runs found a feasible path");
}

#[test]
fn gfs_routes() {
    all_algorithms("gfs-2011-01-15-china.toml");
}

/// The hazards file of `kmg-dlc-hazards.toml` is a flight's events, not a
/// mission: its hazards, blocked round their cores as a replan in flight
/// blocks them, must be avoided by the route of a plan around them.
#[test]
fn kmg_dlc_hazards_routes() {
    let m = mission("kmg-dlc.toml").expect("mission");
    let mut setup = Setup::from_mission(m.clone()).expect("mission loads");
    let g = &mut setup.grid;
    let text = std::fs::read_to_string(repo("missions/kmg-dlc-hazards.toml")).expect("hazards file");
    let ev = wxplan::flight::events::Events::parse(&text, "kmg-dlc-hazards.toml", m.grid_bounds()).expect("events");
    let mut blocked = 0;
    for h in &ev.hazard {
        for idx in 0..g.n_cells() {
            let (la, lo) = g.latlon(idx);
            if idx != g.start && idx != g.dest && haversine_km(la, lo, h.lat, h.lon) <= h.core_km + 10.0 {
                g.set_hazard(idx, true);
                blocked += 1;
            }
        }
    }
    assert!(blocked > 0);
    let mut routes = 0;
    for algo in Algorithm::ALL {
        let m = small(&m, algo);
        for seed in 1..=5 {
            if check("kmg-dlc+hazards", algo, seed, &setup, &m).is_some() {
                routes += 1;
            }
        }
    }
    assert!(routes >= 5, "only {routes} runs found a feasible path");
}
