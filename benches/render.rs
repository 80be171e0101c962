//! Console benchmarks.
//!
//! - `render/main_200x60`: drawing the main screen (the 81 x 102 cell grid of
//!   the KMG-DLC scenario, a path, the optimum, the chart) into a buffer at
//!   200x60, and the same through a `TestBackend` terminal (with ratatui's
//!   diff). Floor: 2 ms median.
//! - `planner_rate/*`: one run of an iterative planner alone (`RunCtl`
//!   without callback) and with the console attached (the worker's progress
//!   callback, gate and snapshots, and a UI thread rendering at 10 fps until
//!   the run ends). Floor: the console costs the planner under 10 %.
//!   `standin` is a drop colony written here (goal-directed random walks
//!   with soil, the shape of IIWD's work) so the figure exists before the
//!   real IIWD lands; `iiwd` is `Algorithm::Iiwd` on the same grid and is
//!   skipped while it does no iterations.
//!
//! Run: `cargo bench --bench render`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use wxplan::app::RunState;
use wxplan::app::config::Config;
use wxplan::grid::PlanningGrid;
use wxplan::mission::Mission;
use wxplan::planner::{Algorithm, Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use wxplan::tui::{self, Engine, PlannerFactory, Prepared, Recv, Runtime};
use wxplan::ui::{self, Theme};

/// A drop colony: each iteration launches `drops` walks from the start that
/// pick moves by soil and progress toward the destination, erode the soil
/// they pass, and keep the fastest arrival.
struct Standin {
    iterations: usize,
    drops: usize,
}

impl Planner for Standin {
    fn name(&self) -> &'static str {
        "standin"
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = grid.n_moves();
        let mut soil = vec![1000.0f64; grid.n_cells() * n];
        let mut visited = vec![false; grid.n_cells()];
        let mut best: Option<Found> = None;
        let step_max = 4 * (grid.rows + grid.cols);
        let mut weights = Vec::with_capacity(n);
        let mut done = 0;
        for it in 1..=self.iterations {
            if ctl.cancelled() {
                break;
            }
            let mut fates = Fates::default();
            for _ in 0..self.drops {
                let mut path = vec![grid.start];
                visited[grid.start] = true;
                let mut m_in = None;
                let mut time = 0.0;
                while path.len() < step_max {
                    let cur = *path.last().unwrap_or(&grid.start);
                    if cur == grid.dest {
                        break;
                    }
                    weights.clear();
                    let dcur = grid.dist_to_dest(cur);
                    for m in 0..n {
                        if let Some(e) = grid.edge(cur, m)
                            && grid.turn_ok(m_in, m)
                            && !visited[e.to as usize]
                        {
                            let progress = (dcur - grid.dist_to_dest(e.to as usize)) / e.dist_km;
                            let w = (8.0 * progress).exp() / (1.0 + soil[cur * n + m].max(0.0) / 100.0) / e.h_km;
                            weights.push((m, w, e.to as usize, e.time_h));
                        }
                    }
                    let total: f64 = weights.iter().map(|w| w.1).sum();
                    if weights.is_empty() || total <= 0.0 {
                        break;
                    }
                    let mut x = rng.random::<f64>() * total;
                    let mut pick = weights[weights.len() - 1];
                    for w in &weights {
                        x -= w.1;
                        if x <= 0.0 {
                            pick = *w;
                            break;
                        }
                    }
                    soil[cur * n + pick.0] = 0.9 * soil[cur * n + pick.0] - 5.0;
                    visited[pick.2] = true;
                    path.push(pick.2);
                    m_in = Some(pick.0);
                    time += pick.3;
                }
                for &c in &path {
                    visited[c] = false;
                }
                if path.last() == Some(&grid.dest) {
                    fates.arrived += 1;
                    if best.as_ref().is_none_or(|b| time < b.eval.metrics.flight_time_h) {
                        best = Some(Found {
                            timing: None,
                            eval: grid.evaluate(&path),
                            path,
                            iteration: it,
                        });
                    }
                } else {
                    fates.dead_end += 1;
                }
            }
            done = it;
            ctl.report(&Progress {
                iteration: it,
                total: self.iterations,
                best: best.as_ref(),
                iteration_best: None,
                fates,
                distinct: 0,
                soil: Some(&soil),
                visits: None,
            });
        }
        Outcome {
            algorithm: "standin",
            variant: String::new(),
            status: if best.is_some() {
                Status::Done
            } else {
                Status::NoFeasiblePath
            },
            best,
            iterations: done,
            last_fates: Fates::default(),
            work: 0,
            proven_optimal: false,
        }
    }
}

const ITERATIONS: usize = 60;

fn standin_factory() -> PlannerFactory {
    Arc::new(|a: Algorithm| -> Box<dyn Planner> {
        match a {
            Algorithm::Optimal => Box::new(common::Exact),
            _ => Box::new(Standin {
                iterations: ITERATIONS,
                drops: 50,
            }),
        }
    })
}

fn prepared(ascii: bool) -> Prepared {
    let config = Config::default();
    Prepared {
        mission: Mission::parse(common::FIXTURE_MISSION, "bench.toml").unwrap_or_default(),
        settings: config.settings.clone(),
        config,
        theme: Theme {
            ascii,
            color: true,
            light: false,
        },
        seed: 1,
    }
}

fn kmg_engine(planners: PlannerFactory) -> Engine {
    Engine {
        world: Arc::new(common::FixtureWorld::new(81, 102)),
        planners,
    }
}

/// A scripted runtime at the end of a run, for rendering.
fn finished_app() -> Runtime {
    let mut rt = tui::runtime(&prepared(false), kmg_engine(standin_factory()), (200, 60), true);
    let script = tui::script::Script::parse("wait-done\ni\n", "bench").unwrap_or_default();
    let mut sink = Vec::new();
    let hour = std::time::Duration::from_secs(3600);
    let _ = tui::script::run(&mut rt, &script, "bench", hour, &mut sink, &mut std::io::sink());
    rt
}

fn bench_render(c: &mut Criterion) {
    let rt = finished_app();
    assert!(rt.app.run.best.is_some(), "the stand-in found no path");
    let area = Rect::new(0, 0, 200, 60);
    let mut g = c.benchmark_group("render");
    let mut buf = Buffer::empty(area);
    g.bench_function("main_200x60_buffer", |b| {
        b.iter(|| {
            buf.reset();
            ui::draw(&rt.app, &rt.keymap, &rt.theme, area, &mut buf)
        })
    });
    let mut term = match Terminal::new(TestBackend::new(200, 60)) {
        Ok(t) => t,
        Err(e) => match e {},
    };
    g.bench_function("main_200x60_terminal", |b| {
        b.iter(|| {
            let _ = term.draw(|f| {
                ui::draw(&rt.app, &rt.keymap, &rt.theme, f.area(), f.buffer_mut());
            });
        })
    });
    g.finish();
}

/// One run with the console attached: the worker as the console runs it
/// and this thread as the UI, rendering at most every 100 ms while dirty.
/// Returns the time from the first iteration the UI saw to the end of the
/// run, and the iterations in between, so that start-up (building the grid,
/// spawning threads) is not counted against the planner.
fn run_with_console(planners: PlannerFactory) -> (Duration, usize) {
    let mut rt = tui::runtime(&prepared(false), kmg_engine(planners), (200, 60), false);
    let mut term = match Terminal::new(TestBackend::new(200, 60)) {
        Ok(t) => t,
        Err(e) => match e {},
    };
    let period = Duration::from_millis(100);
    let mut next = Instant::now();
    let mut dirty = true;
    let mut first: Option<(Instant, usize)> = None;
    loop {
        let timeout = if dirty {
            next.saturating_duration_since(Instant::now())
        } else {
            Duration::from_secs(5)
        };
        if rt.recv_timeout(timeout) == Recv::Closed {
            break;
        }
        rt.drain();
        if first.is_none() && rt.app.run.iteration > 0 {
            first = Some((Instant::now(), rt.app.run.iteration));
        }
        if !matches!(rt.app.run.state, RunState::Running) {
            break;
        }
        dirty |= rt.take_dirty();
        if dirty && Instant::now() >= next {
            let _ = term.draw(|f| {
                ui::draw(&rt.app, &rt.keymap, &rt.theme, f.area(), f.buffer_mut());
            });
            dirty = false;
            next = Instant::now() + period;
        }
    }
    let end = Instant::now();
    match first {
        Some((t, it)) => (end.duration_since(t), rt.app.run.iteration.saturating_sub(it)),
        None => (Duration::ZERO, 0),
    }
}

/// One run alone, timed the same way: from the first iteration's report to
/// the end of the run.
fn run_alone(planners: &PlannerFactory, grid: &PlanningGrid) -> (Duration, usize) {
    let mut p = planners(Algorithm::Iiwd);
    let first: std::cell::Cell<Option<Instant>> = std::cell::Cell::new(None);
    let o = {
        let mut ctl = RunCtl {
            cancel: None,
            deadline: Default::default(),
            on_progress: Some(Box::new(|_p: &wxplan::planner::Progress<'_>| {
                if first.get().is_none() {
                    first.set(Some(Instant::now()));
                }
            })),
        };
        p.plan(grid, 1, &mut ctl)
    };
    let end = Instant::now();
    match first.get() {
        Some(t) => (end.duration_since(t), o.iterations.saturating_sub(1)),
        None => (Duration::ZERO, 0),
    }
}

fn bench_planner_rate(c: &mut Criterion) {
    let grid = common::fixture_grid(81, 102, 0);
    let mut g = c.benchmark_group("planner_rate");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    let mut factories = vec![("standin", standin_factory())];
    let m = Mission::default();
    let real: PlannerFactory = Arc::new(move |a: Algorithm| a.planner(&m));
    if run_alone(&real, &grid).1 > 0 {
        factories.push(("iiwd", real));
    } else {
        eprintln!("planner_rate/iiwd skipped: Algorithm::Iiwd does no iterations on this branch");
    }
    for (name, f) in factories {
        // Per iteration, so that the two figures compare directly.
        let f1 = f.clone();
        let grid1 = grid.clone();
        g.bench_function(format!("{name}_alone_per_iter"), move |b| {
            b.iter_custom(|n| {
                let mut total = Duration::ZERO;
                for _ in 0..n {
                    let (t, it) = run_alone(&f1, &grid1);
                    total += t / it.max(1) as u32;
                }
                total
            })
        });
        let f2 = f.clone();
        g.bench_function(format!("{name}_console_per_iter"), move |b| {
            b.iter_custom(|n| {
                let mut total = Duration::ZERO;
                for _ in 0..n {
                    let (t, it) = run_with_console(f2.clone());
                    total += t / it.max(1) as u32;
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_render, bench_planner_rate);
criterion_main!(benches);
