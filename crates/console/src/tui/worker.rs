//! The planner's side: worker threads that own the search.
//!
//! A run thread builds the grid, reports it, then runs the planner. After
//! every iteration the planner's progress callback records the best time,
//! publishes a [`Snapshot`] at most every [`PUBLISH_PERIOD`] into a
//! latest-wins [`Slot`], and passes its [`Gate`] (see [`super::job`]), where
//! pause, single steps, the iteration-rate cap and (for key scripts) an
//! iteration limit ([`RunGate`]) hold it.
//! Cancellation raises the planner's flag and opens the gate, so a replaced
//! run stops within one iteration. A panic in a worker becomes an action
//! that puts the error on screen.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

use super::Msg;
use super::job::{Gate, Hold, Job, Slot, Tagged, spawn};
use crate::app::{Action, RunRequest, Snapshot, soil};
use wxplan_core::grid::PlanningGrid;
use wxplan_core::planner::{Algorithm, Progress, RunCtl};
use wxplan_core::world::{Engine, GridKey};

/// Most often a run publishes a snapshot (20 per second).
pub const PUBLISH_PERIOD: Duration = Duration::from_millis(50);

/// What holds a run between iterations (in its [`Gate`]).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct RunGate {
    pub paused: bool,
    /// Iterations granted while paused (`n`).
    pub steps: usize,
    /// Iterations the run may complete (key scripts); `None` for no limit.
    pub limit: Option<usize>,
    /// Iterations-per-second cap.
    pub rate: Option<f64>,
    /// Iterations completed.
    pub iteration: usize,
}

impl RunGate {
    /// The gate's answer after iteration `k` (0: before the first);
    /// `last` is when the worker last went on, for the rate cap (`None`
    /// or `pace` false: no pacing).
    fn decide(&mut self, k: usize, pace: bool, last: Option<Instant>, now: Instant) -> Hold<()> {
        self.iteration = k;
        if self.steps > 0 {
            self.steps -= 1;
            return Hold::Go(());
        }
        if self.paused || self.limit.is_some_and(|l| k >= l) {
            return Hold::Wait;
        }
        if pace && let (Some(r), Some(t)) = (self.rate, last) {
            let due = t + Duration::from_secs_f64(1.0 / r);
            if now < due {
                return Hold::Until(due);
            }
        }
        Hold::Go(())
    }
}

/// A run's job.
pub type RunJob = Job<RunGate>;

impl Tagged for Snapshot {
    fn job_id(&self) -> u64 {
        self.run_id
    }
}

/// Passes the run's gate after iteration `k`; false when cancelled.
fn pass(gate: &Gate<RunGate>, k: usize, pace: bool, last: &mut Option<Instant>, before_block: impl FnMut()) -> bool {
    let t = *last;
    let go = gate.hold(|g, now| g.decide(k, pace, t, now), before_block).is_some();
    *last = Some(Instant::now());
    go
}

/// Iterations-per-second over the last few iterations.
#[derive(Default)]
struct Rate {
    ends: VecDeque<Instant>,
}

impl Rate {
    fn tick(&mut self, now: Instant) {
        self.ends.push_back(now);
        while self.ends.len() > 32 {
            self.ends.pop_front();
        }
    }

    fn reset(&mut self) {
        self.ends.clear();
    }

    fn per_second(&self) -> Option<f64> {
        let (a, b) = (self.ends.front()?, self.ends.back()?);
        let dt = b.duration_since(*a).as_secs_f64();
        (self.ends.len() >= 2 && dt > 0.0).then(|| (self.ends.len() - 1) as f64 / dt)
    }
}

/// Starts a run. `scripted` runs hold before the first iteration until a
/// script lets them go (see [`RunGate::limit`]) and do not measure rates.
pub fn spawn_run(
    req: RunRequest,
    engine: &Engine,
    tx: Sender<Msg>,
    slot: Arc<Slot<Snapshot>>,
    scripted: bool,
) -> RunJob {
    let job = Job::new(
        req.run_id,
        RunGate {
            paused: req.paused,
            rate: req.rate,
            limit: scripted.then_some(0),
            ..RunGate::default()
        },
    );
    let (gate, cancel) = (job.gate.clone(), job.cancel.clone());
    let engine = engine.clone();
    let run_id = req.run_id;
    let tx_panic = tx.clone();
    spawn(
        &format!("run-{run_id}"),
        &job.gate,
        move || run_body(req, engine, tx, slot, gate, cancel, scripted),
        move |m| {
            let _ = tx_panic.send(Msg::Action(Action::Failed {
                run_id,
                message: format!("the planner panicked: {m}"),
            }));
        },
    );
    job
}

fn run_body(
    req: RunRequest,
    engine: Engine,
    tx: Sender<Msg>,
    slot: Arc<Slot<Snapshot>>,
    gate: Arc<Gate<RunGate>>,
    cancel: Arc<AtomicBool>,
    scripted: bool,
) {
    let run_id = req.run_id;
    let grid = match engine.world.grid(req.product, req.altitude_m, &req.hazards) {
        Ok(g) => g,
        Err(e) => {
            let message = e.to_string();
            let _ = tx.send(Msg::Action(Action::Failed { run_id, message }));
            return;
        }
    };
    let _ = tx.send(Msg::Action(Action::GridReady {
        run_id,
        grid: grid.clone(),
    }));
    // What `plan` refuses for its memory, the console refuses too, before
    // the planner allocates anything.
    if let Err(e) = engine.check_memory(req.algorithm, &grid) {
        let message = e.to_string();
        let _ = tx.send(Msg::Action(Action::Failed { run_id, message }));
        return;
    }
    let pace = !scripted;
    let mut last = None;
    if !pass(&gate, 0, pace, &mut last, || {}) {
        return;
    }
    let mut planner = (engine.planners)(req.algorithm);
    let (n_cells, n_moves) = (grid.n_cells(), grid.n_moves());
    let mut history: Vec<f64> = Vec::new();
    let mut last_pub: Option<Instant> = None;
    let mut rate = Rate::default();
    let snapshot = |p: &Progress<'_>, history: &[f64], ips: Option<f64>| Snapshot {
        run_id,
        iteration: p.iteration,
        total: p.total,
        best: p.best.cloned(),
        history: history.to_vec(),
        fates: p.fates,
        distinct: p.distinct,
        soil: p.soil.and_then(|s| soil::Soil::new(s, n_cells, n_moves, req.soil_init)),
        drops: p.visits.filter(|v| v.len() == n_cells).map(soil::Drops::new),
        ips,
    };
    let outcome = {
        let gate = gate.clone();
        let tx = tx.clone();
        let slot = slot.clone();
        let on_progress = move |p: &Progress<'_>| {
            let now = Instant::now();
            history.push(p.best.map_or(f64::NAN, |b| b.eval.metrics.flight_time_h));
            rate.tick(now);
            let ips = if scripted { None } else { rate.per_second() };
            let due = last_pub.is_none_or(|t| now.duration_since(t) >= PUBLISH_PERIOD) || p.iteration >= p.total;
            if due {
                slot.publish(snapshot(p, &history, ips), &tx);
                last_pub = Some(now);
            }
            let mut blocked = false;
            // A cancelled run stops at the planner's next check of the flag.
            pass(&gate, p.iteration, pace, &mut last, || {
                blocked = true;
                if !due {
                    slot.publish(snapshot(p, &history, ips), &tx);
                }
            });
            if blocked {
                // A pause is not planner time.
                rate.reset();
            }
        };
        let mut ctl = RunCtl {
            cancel: Some(&cancel),
            deadline: Default::default(),
            on_progress: Some(Box::new(on_progress)),
        };
        planner.plan(&grid, req.seed, &mut ctl)
    };
    // Planners that report no progress still leave their result on screen.
    let _ = tx.send(Msg::Action(Action::Finished {
        run_id,
        outcome: Box::new(outcome),
    }));
}

/// Starts the exact optimum of a grid.
pub fn spawn_optimum(key: GridKey, grid: Arc<PlanningGrid>, engine: &Engine, tx: Sender<Msg>) -> Job<()> {
    let job = Job::new(0, ());
    let cancel = job.cancel.clone();
    let engine = engine.clone();
    let (k2, tx2) = (key.clone(), tx.clone());
    spawn(
        "optimum",
        &job.gate,
        move || {
            if let Err(e) = engine.check_memory(Algorithm::Optimal, &grid) {
                let message = e.to_string();
                let _ = tx.send(Msg::Action(Action::OptimumFailed { key, message }));
                return;
            }
            let mut planner = (engine.planners)(Algorithm::Optimal);
            let mut ctl = RunCtl {
                cancel: Some(&cancel),
                deadline: Default::default(),
                on_progress: None,
            };
            let outcome = planner.plan(&grid, 0, &mut ctl);
            if !cancel.load(Ordering::Relaxed) {
                let _ = tx.send(Msg::Action(Action::OptimumDone {
                    key,
                    outcome: Box::new(outcome),
                }));
            }
        },
        move |m| {
            let _ = tx2.send(Msg::Action(Action::OptimumFailed {
                key: k2.clone(),
                message: format!("the optimum panicked: {m}"),
            }));
        },
    );
    job
}

/// Builds the grid the map shows at another product (`t` / `T`); the
/// world caches it, so stepping back and forth builds each once.
pub fn spawn_view(key: GridKey, engine: &Engine, tx: Sender<Msg>) -> Job<()> {
    let job = Job::new(0, ());
    let world = engine.world.clone();
    let (k2, tx2) = (key.clone(), tx.clone());
    spawn(
        "view",
        &job.gate,
        move || {
            let altitude_m = key.altitude_dm as f64 / 10.0;
            // The console shows the reason as it is said.
            let grid = world
                .grid(key.product, altitude_m, &key.hazards)
                .map_err(|e| e.to_string());
            let _ = tx.send(Msg::Action(Action::ViewReady { key, grid }));
        },
        move |m| {
            let _ = tx2.send(Msg::Action(Action::ViewReady {
                key: k2.clone(),
                grid: Err(format!("the grid's builder panicked: {m}")),
            }));
        },
    );
    job
}

/// Builds the grids of the profile's levels (`V`), in order.
pub fn spawn_profile(keys: Vec<GridKey>, engine: &Engine, tx: Sender<Msg>) -> Job<()> {
    let job = Job::new(0, ());
    let world = engine.world.clone();
    let (k2, tx2) = (keys.clone(), tx.clone());
    spawn(
        "profile",
        &job.gate,
        move || {
            let grids = keys
                .iter()
                .map(|k| world.grid(k.product, k.altitude_dm as f64 / 10.0, &k.hazards))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| e.to_string());
            let _ = tx.send(Msg::Action(Action::ProfileReady { keys, grids }));
        },
        move |m| {
            let _ = tx2.send(Msg::Action(Action::ProfileReady {
                keys: k2.clone(),
                grids: Err(format!("the grids' builder panicked: {m}")),
            }));
        },
    );
    job
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_run_gate_holds_at_the_limit_and_steps_past_it() {
        let now = Instant::now();
        let mut g = RunGate {
            limit: Some(2),
            ..RunGate::default()
        };
        assert_eq!(g.decide(1, false, None, now), Hold::Go(()));
        assert_eq!(g.decide(2, false, None, now), Hold::Wait);
        assert_eq!(g.iteration, 2);
        g.steps = 1;
        assert_eq!(g.decide(2, false, None, now), Hold::Go(()));
        assert_eq!(g.decide(3, false, None, now), Hold::Wait);
        g.limit = None;
        g.paused = true;
        assert_eq!(g.decide(3, false, None, now), Hold::Wait);
        g.paused = false;
        // The rate cap paces the next iteration from the last one.
        g.rate = Some(10.0);
        assert_eq!(
            g.decide(3, true, Some(now), now),
            Hold::Until(now + Duration::from_millis(100))
        );
        assert_eq!(g.decide(3, false, Some(now), now), Hold::Go(()));
        assert_eq!(
            g.decide(3, true, Some(now), now + Duration::from_millis(100)),
            Hold::Go(())
        );
    }
}
