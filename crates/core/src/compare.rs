//! The paper's Table 2, measured: every algorithm on the same grid, the same
//! constraints and the same seeds, against the exact optimum.
//!
//! [`compare`] runs each algorithm once per seed (seeds 1..=runs; the exact
//! optimum ignores its seed, so its rows repeat and only its wall time
//! varies) on a rayon pool, and reduces the runs to a [`CompareReport`]:
//! per algorithm the feasible runs out of N and, for distance, flight time,
//! average speed, risk degree, wall time and the gap to the optimum, the
//! mean, sample standard deviation (n - 1; 0 for one run), minimum and
//! maximum. Wall time is over every run; the four metrics and the gap are
//! over the feasible runs; the gap (flight time over the optimum's, minus 1)
//! only when the optimum is proven. Each run is a pure function of its
//! algorithm and seed, and the runs are reduced in job order, so every
//! number but the wall time is the same whatever the thread count.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::deadline::Deadline;
use crate::grid::{Metrics, PlanningGrid};
use crate::planner::{Algorithm, Planner, RunCtl, Status};

/// The algorithms `compare` runs when none are named: Table 2's four,
/// the time-reward Q-learning and the optimum.
pub const DEFAULT_ALGORITHMS: [Algorithm; 6] = [
    Algorithm::Iiwd,
    Algorithm::Aco,
    Algorithm::Ga,
    Algorithm::Qlearn,
    Algorithm::QlearnTime,
    Algorithm::Optimal,
];

/// What to compare.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOptions {
    /// Runs per algorithm (seeds `first_seed ..`).
    pub runs: usize,
    pub algorithms: Vec<Algorithm>,
    /// Worker threads; 0 for one per core.
    pub threads: usize,
    pub first_seed: u64,
    /// A wall-clock limit (`--timeout`): past it the runs stop and the
    /// comparison ends [`CompareError::Cancelled`].
    pub deadline: Deadline,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            runs: 5,
            algorithms: DEFAULT_ALGORITHMS.to_vec(),
            threads: 0,
            first_seed: 1,
            deadline: Deadline::none(),
        }
    }
}

/// Mean, sample standard deviation, minimum and maximum; null when no run
/// gave a value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Stat {
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Stat {
    /// The statistics of `v`, summed in order.
    pub fn of(v: &[f64]) -> Stat {
        if v.is_empty() {
            return Stat::default();
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = if v.len() > 1 {
            (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Stat {
            mean: Some(mean),
            sd: Some(sd),
            min: v.iter().copied().reduce(f64::min),
            max: v.iter().copied().reduce(f64::max),
        }
    }
}

/// One algorithm's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlgorithmRow {
    pub algorithm: String,
    pub feasible_runs: usize,
    pub distance_km: Stat,
    pub flight_time_h: Stat,
    pub avg_speed_kmh: Stat,
    pub risk_degree: Stat,
    pub wall_ms: Stat,
    pub gap_to_optimum: Stat,
}

/// One run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    pub algorithm: Algorithm,
    pub seed: u64,
    pub feasible: bool,
    pub metrics: Option<Metrics>,
    pub status: Status,
    pub wall_ms: f64,
}

/// What the exact optimum said about the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OptimumSummary {
    Proven(Metrics),
    /// Stopped at its effort limit: the best path's metrics, if any, and the
    /// proven lower bound on the flight time.
    Bounded {
        best: Option<Metrics>,
        lower_bound_h: f64,
    },
    NoFeasiblePath,
}

impl OptimumSummary {
    pub fn time_h(&self) -> Option<f64> {
        match self {
            OptimumSummary::Proven(m) => Some(m.flight_time_h),
            _ => None,
        }
    }
}

/// The comparison: `mission`, `runs` and `algorithms` are the JSON of
/// `compare --json`; the rest is for tables.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareReport {
    pub mission: String,
    pub runs: usize,
    pub algorithms: Vec<AlgorithmRow>,
    #[serde(skip)]
    pub optimum: OptimumSummary,
    /// Every run, in job order (algorithm, then seed).
    #[serde(skip)]
    pub records: Vec<RunRecord>,
}

/// The most runs per algorithm a comparison makes (`compare --runs`).
pub const MAX_RUNS: usize = 10_000;

/// Why a comparison did not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    #[error("cancelled")]
    Cancelled,
    #[error("--runs: expected at least 1 run")]
    NoRuns,
    #[error("--runs: {0} is more than {MAX_RUNS} (the most runs per algorithm a comparison makes)")]
    TooManyRuns(usize),
    #[error("--algos: expected at least one algorithm")]
    NoAlgorithms,
    #[error("cannot start {threads} worker threads: {message}")]
    Pool { threads: usize, message: String },
}

/// Makes the planner of an algorithm (the mission's parameters, or a test's).
pub type Factory<'a> = dyn Fn(Algorithm) -> Box<dyn Planner> + Send + Sync + 'a;

/// Runs the comparison on `grid`. `on_run(done, total)` is called after each
/// run (from a worker thread); a raised `cancel`, or `opts.deadline`
/// passing, stops the runs not yet started and those under way within one
/// iteration.
pub fn compare(
    mission: &str,
    grid: &PlanningGrid,
    planners: &Factory<'_>,
    opts: &CompareOptions,
    cancel: Option<&AtomicBool>,
    on_run: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<CompareReport, CompareError> {
    if opts.runs == 0 {
        return Err(CompareError::NoRuns);
    }
    if opts.runs > MAX_RUNS {
        return Err(CompareError::TooManyRuns(opts.runs));
    }
    if opts.algorithms.is_empty() {
        return Err(CompareError::NoAlgorithms);
    }
    let mut algos: Vec<Algorithm> = Vec::new();
    for &a in &opts.algorithms {
        if !algos.contains(&a) {
            algos.push(a);
        }
    }
    let mut jobs: Vec<(Algorithm, u64)> = algos
        .iter()
        .flat_map(|&a| (0..opts.runs as u64).map(move |k| (a, opts.first_seed + k)))
        .collect();
    // The optimum is the yardstick even when it is not a row.
    let hidden_optimum = !algos.contains(&Algorithm::Optimal);
    if hidden_optimum {
        jobs.push((Algorithm::Optimal, 0));
    }
    let total = jobs.len();
    let done = AtomicUsize::new(0);
    let run_job = |&(algo, seed): &(Algorithm, u64)| {
        let mut ctl = RunCtl {
            cancel,
            deadline: opts.deadline,
            on_progress: None,
        };
        let r = run_one(algo, seed, grid, planners, &mut ctl)?;
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(f) = on_run {
            f(n, total);
        }
        Some(r)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| CompareError::Pool {
            threads: opts.threads,
            message: e.to_string(),
        })?;
    let results: Vec<Option<(RunRecord, Option<OptimumSummary>)>> =
        pool.install(|| jobs.par_iter().map(run_job).collect());
    let mut records = Vec::with_capacity(results.len());
    let mut optimum = None;
    for r in results {
        let (rec, summary) = r.ok_or(CompareError::Cancelled)?;
        if optimum.is_none() {
            optimum = summary;
        }
        records.push(rec);
    }
    let optimum = optimum.unwrap_or(OptimumSummary::NoFeasiblePath);
    if hidden_optimum {
        records.pop();
    }
    let opt_h = optimum.time_h();
    let algorithms = algos.iter().map(|&a| algorithm_row(a, &records, opt_h)).collect();
    Ok(CompareReport {
        mission: mission.to_string(),
        runs: opts.runs,
        algorithms,
        optimum,
        records,
    })
}

/// One run of a comparison: its record, and for the optimum what it proved;
/// `None` when cancelled.
fn run_one(
    algo: Algorithm,
    seed: u64,
    grid: &PlanningGrid,
    planners: &Factory<'_>,
    ctl: &mut RunCtl<'_>,
) -> Option<(RunRecord, Option<OptimumSummary>)> {
    if ctl.cancelled() {
        return None;
    }
    let mut planner = planners(algo);
    let t0 = Instant::now();
    let out = planner.plan(grid, seed, ctl);
    let wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    if out.status == Status::Cancelled {
        return None;
    }
    let feasible = out.best.as_ref().is_some_and(|f| f.eval.feasible());
    let metrics = out.best.as_ref().filter(|f| f.eval.feasible()).map(|f| f.eval.metrics);
    let summary = match (out.status, out.proven_optimal, metrics) {
        _ if algo != Algorithm::Optimal => None,
        (_, true, Some(m)) => Some(OptimumSummary::Proven(m)),
        (Status::EffortLimit { lower_bound_h }, _, best) => Some(OptimumSummary::Bounded { best, lower_bound_h }),
        _ => Some(OptimumSummary::NoFeasiblePath),
    };
    let record = RunRecord {
        algorithm: algo,
        seed,
        feasible,
        metrics,
        status: out.status,
        wall_ms,
    };
    Some((record, summary))
}

/// The row of one algorithm: its runs' statistics and gaps to the optimum
/// (`opt_h`, when proven or bounded).
fn algorithm_row(a: Algorithm, records: &[RunRecord], opt_h: Option<f64>) -> AlgorithmRow {
    let runs: Vec<&RunRecord> = records.iter().filter(|r| r.algorithm == a).collect();
    let ok: Vec<Metrics> = runs.iter().filter_map(|r| r.metrics).collect();
    let col = |f: fn(&Metrics) -> f64| Stat::of(&ok.iter().map(f).collect::<Vec<_>>());
    let gaps: Vec<f64> = match opt_h {
        Some(o) if o > 0.0 => ok.iter().map(|m| m.flight_time_h / o - 1.0).collect(),
        _ => Vec::new(),
    };
    AlgorithmRow {
        algorithm: a.name().to_string(),
        feasible_runs: ok.len(),
        distance_km: col(|m| m.distance_km),
        flight_time_h: col(|m| m.flight_time_h),
        avg_speed_kmh: col(|m| m.avg_speed_kmh),
        risk_degree: col(|m| m.risk_degree),
        wall_ms: Stat::of(&runs.iter().map(|r| r.wall_ms).collect::<Vec<_>>()),
        gap_to_optimum: Stat::of(&gaps),
    }
}

/// `mean ± sd` with `prec` decimals, or `-` when there is no value.
pub fn mean_sd(s: &Stat, prec: usize, scale: f64) -> String {
    match (s.mean, s.sd) {
        (Some(m), Some(sd)) => format!("{:.prec$} ± {:.prec$}", m * scale, sd * scale),
        _ => "-".into(),
    }
}

/// The table as text lines: one header, one line per algorithm (wall time
/// only when `wall` is set, so that screens stay free of clocks).
pub fn table_lines(r: &CompareReport, wall: bool, ascii: bool) -> Vec<String> {
    let pm = |s: String| if ascii { s.replace('±', "+-") } else { s };
    let mut head = format!(
        "{:<11} {:>8} {:>17} {:>15} {:>15} {:>13} {:>15}",
        "algorithm", "feasible", "distance km", "flight time h", "speed km/h", "risk degree", "gap %"
    );
    if wall {
        head.push_str(&format!(" {:>17}", "wall ms"));
    }
    let mut lines = vec![head];
    for a in &r.algorithms {
        let mut l = format!(
            "{:<11} {:>8} {:>17} {:>15} {:>15} {:>13} {:>15}",
            a.algorithm,
            format!("{}/{}", a.feasible_runs, r.runs),
            pm(mean_sd(&a.distance_km, 1, 1.0)),
            pm(mean_sd(&a.flight_time_h, 3, 1.0)),
            pm(mean_sd(&a.avg_speed_kmh, 2, 1.0)),
            pm(mean_sd(&a.risk_degree, 2, 1.0)),
            pm(mean_sd(&a.gap_to_optimum, 2, 100.0)),
        );
        if wall {
            l.push_str(&format!(" {:>17}", pm(mean_sd(&a.wall_ms, 0, 1.0))));
        }
        lines.push(l);
    }
    lines
}

/// One line on the optimum.
pub fn optimum_line(r: &CompareReport) -> String {
    match r.optimum {
        OptimumSummary::Proven(m) => format!(
            "optimum: {:.3} h, {:.1} km, risk {:.2} (proven); gap = flight time / optimum - 1",
            m.flight_time_h, m.distance_km, m.risk_degree
        ),
        OptimumSummary::Bounded { lower_bound_h, .. } => format!(
            "optimum: unknown, the exact search stopped at its effort limit (lower bound {lower_bound_h:.3} h); no gaps"
        ),
        OptimumSummary::NoFeasiblePath => "optimum: no feasible path exists (proven)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;
    use crate::mission::Mission;

    fn small_mission() -> Mission {
        let mut m = Mission::default();
        m.iiwd.n_iwd = 8;
        m.iiwd.i_max = 8;
        m.aco.n_ants = 8;
        m.aco.iterations = 8;
        m.ga.population = 8;
        m.ga.generations = 8;
        m.qlearn.episodes = 2000;
        m.qlearn.batch = 500;
        m
    }

    #[test]
    fn stats_are_mean_sample_sd_min_max() {
        let s = Stat::of(&[1.0, 2.0, 3.0, 6.0]);
        assert_eq!(s.mean, Some(3.0));
        assert!((s.sd.unwrap_or(0.0) - (14.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!((s.min, s.max), (Some(1.0), Some(6.0)));
        assert_eq!(Stat::of(&[2.5]).sd, Some(0.0));
        assert_eq!(Stat::of(&[]), Stat::default());
    }

    #[test]
    fn the_same_numbers_with_one_thread_and_with_two() {
        let m = small_mission();
        let factory = |a: Algorithm| a.planner(&m);
        let mut compared = 0;
        for seed in 0..6 {
            let Some(g) = testgrid::random(seed, 8, 10, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            let run = |threads| {
                let opts = CompareOptions {
                    runs: 3,
                    threads,
                    ..CompareOptions::default()
                };
                compare("t", &g, &factory, &opts, None, None).expect("compare")
            };
            let (a, b) = (run(1), run(2));
            let strip = |r: &CompareReport| {
                let mut r = r.clone();
                for row in &mut r.algorithms {
                    row.wall_ms = Stat::default();
                }
                for rec in &mut r.records {
                    rec.wall_ms = 0.0;
                }
                r
            };
            assert_eq!(strip(&a), strip(&b));
            assert_eq!(a.records.len(), 3 * DEFAULT_ALGORITHMS.len());
            compared += 1;
        }
        assert!(compared >= 4);
    }

    #[test]
    fn cancelled_and_empty_comparisons_are_errors() {
        let m = small_mission();
        let factory = |a: Algorithm| a.planner(&m);
        let g = testgrid::random(1, 6, 6, 0.0, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let flag = AtomicBool::new(true);
        let opts = CompareOptions::default();
        assert_eq!(
            compare("t", &g, &factory, &opts, Some(&flag), None),
            Err(CompareError::Cancelled)
        );
        let none = CompareOptions {
            runs: 0,
            ..CompareOptions::default()
        };
        assert_eq!(compare("t", &g, &factory, &none, None, None), Err(CompareError::NoRuns));
    }

    #[test]
    fn the_optimum_is_the_yardstick_even_when_not_a_row() {
        let m = small_mission();
        let factory = |a: Algorithm| a.planner(&m);
        let g = testgrid::random(2, 7, 9, 0.1, testgrid::params(45.0, 4000.0, 8)).expect("grid");
        let opts = CompareOptions {
            runs: 2,
            algorithms: vec![Algorithm::Iiwd, Algorithm::Iiwd],
            threads: 1,
            first_seed: 1,
            deadline: Deadline::none(),
        };
        let r = compare("t", &g, &factory, &opts, None, None).expect("compare");
        assert_eq!(r.algorithms.len(), 1);
        assert_eq!(r.records.len(), 2);
        assert!(matches!(r.optimum, OptimumSummary::Proven(_)));
        let row = &r.algorithms[0];
        if row.feasible_runs > 0 {
            assert!(row.gap_to_optimum.min.is_some_and(|g| g >= -1e-12));
        }
        let json = serde_json::to_value(&r).expect("json");
        let keys: Vec<&String> = json.as_object().expect("object").keys().collect();
        assert_eq!(keys.len(), 3, "{keys:?}");
        let row = &json["algorithms"][0];
        assert_eq!(row.as_object().map(|o| o.len()), Some(8));
        for k in [
            "distance_km",
            "flight_time_h",
            "avg_speed_kmh",
            "risk_degree",
            "wall_ms",
            "gap_to_optimum",
        ] {
            assert_eq!(row[k].as_object().map(|o| o.len()), Some(4), "{k}");
        }
    }
}
