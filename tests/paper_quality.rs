//! IIWD at the paper's parameters (N_IWD = 50, I_max = 500) against the
//! exact optimum on both paper missions: the median over 5 seeds ends within
//! 3 % of the optimum's flight time, and at least half of the last
//! iteration's drops reach the destination.

use std::path::Path;

use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

fn setup(name: &str) -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions").join(name);
    Setup::load(&path).unwrap_or_else(|e| panic!("{e:#}"))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn check(name: &str) {
    let s = setup(name);
    assert_eq!(
        (s.mission.iiwd.n_iwd, s.mission.iiwd.i_max),
        (50, 500),
        "{name} uses the paper's parameters"
    );
    let opt = run(Algorithm::Optimal.planner(&s.mission).as_mut(), &s.grid, 0);
    assert!(opt.proven_optimal, "{name}: optimum not proven: {:?}", opt.status);
    let best = opt.best.as_ref().expect("optimum path").eval.metrics.flight_time_h;
    let mut gaps = Vec::new();
    for seed in 1..=5 {
        let out = run(Algorithm::Iiwd.planner(&s.mission).as_mut(), &s.grid, seed);
        let f = out
            .best
            .as_ref()
            .unwrap_or_else(|| panic!("{name} seed {seed}: no path"));
        assert!(f.eval.feasible(), "{name} seed {seed}: infeasible path");
        let t = f.eval.metrics.flight_time_h;
        assert!(
            t >= best - 1e-9,
            "{name} seed {seed}: IIWD {t} h beats the optimum {best} h"
        );
        let gap = t / best - 1.0;
        let fates = out.last_fates;
        println!(
            "{name} seed {seed}: {t:.4} h vs optimum {best:.4} h, gap {:.3} %, {} of {} drops arrived",
            gap * 100.0,
            fates.arrived,
            fates.launched()
        );
        assert!(2 * fates.arrived >= fates.launched(), "{name} seed {seed}: {fates:?}");
        gaps.push(gap);
    }
    let m = median(gaps);
    println!("{name}: median gap {:.3} %", m * 100.0);
    assert!(m <= 0.03, "{name}: median gap {:.2} % exceeds 3 %", m * 100.0);
}

#[test]
fn iiwd_near_optimum_on_kmg_dlc() {
    check("kmg-dlc.toml");
}

#[test]
fn iiwd_near_optimum_on_jgn_foc() {
    check("jgn-foc.toml");
}

#[test]
fn same_mission_and_seed_same_path_bit_for_bit() {
    let s = setup("kmg-dlc.toml");
    let mut m = s.mission.clone();
    m.iiwd.i_max = 60;
    let a = run(Algorithm::Iiwd.planner(&m).as_mut(), &s.grid, 42);
    let b = run(Algorithm::Iiwd.planner(&m).as_mut(), &s.grid, 42);
    let (fa, fb) = (a.best.expect("path"), b.best.expect("path"));
    assert_eq!(fa.path, fb.path);
    assert_eq!(
        fa.eval.metrics.flight_time_h.to_bits(),
        fb.eval.metrics.flight_time_h.to_bits()
    );
    assert_eq!(
        fa.eval.metrics.risk_degree.to_bits(),
        fb.eval.metrics.risk_degree.to_bits()
    );
    // And a rebuilt grid (same weather seed) gives the same cells.
    let s2 = setup("kmg-dlc.toml");
    assert!(
        s.grid
            .cells
            .iter()
            .zip(&s2.grid.cells)
            .all(|(x, y)| x.t_c.to_bits() == y.t_c.to_bits() && x.u_ms.to_bits() == y.u_ms.to_bits())
    );
    let c = run(Algorithm::Iiwd.planner(&m).as_mut(), &s.grid, 43);
    assert_ne!(
        c.best.map(|f| f.path),
        Some(fa.path),
        "another seed explores differently"
    );
}
