//! The planner's side: worker threads that own the search.
//!
//! A run thread builds the grid, reports it, then runs the planner. After
//! every iteration the planner's progress callback records the best time,
//! publishes a [`Snapshot`] at most every [`PUBLISH_PERIOD`] into a
//! latest-wins [`Slot`], and passes the [`Gate`], where pause, single steps,
//! the iteration-rate cap and (for key scripts) an iteration limit hold it.
//! Cancellation raises the planner's flag and opens the gate, so a replaced
//! run stops within one iteration. A panic in a worker becomes an action
//! that puts the error on screen.

use std::collections::VecDeque;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread;
use std::time::{Duration, Instant};

use super::Msg;
use crate::app::{Action, RunRequest, Snapshot, soil};
use crate::grid::PlanningGrid;
use crate::planner::{Algorithm, Progress, RunCtl};
use crate::world::{Engine, GridKey};

/// Most often a run publishes a snapshot (20 per second).
pub const PUBLISH_PERIOD: Duration = Duration::from_millis(50);

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The latest snapshot, waiting for the UI. A newer run's snapshot is never
/// replaced by an older run's.
#[derive(Default)]
pub struct Slot {
    latest: Mutex<Option<Snapshot>>,
}

impl Slot {
    pub fn publish(&self, s: Snapshot, tx: &Sender<Msg>) {
        let mut g = lock(&self.latest);
        let notify = g.is_none();
        if g.as_ref().is_none_or(|old| old.run_id <= s.run_id) {
            *g = Some(s);
        }
        drop(g);
        if notify {
            let _ = tx.send(Msg::Wake);
        }
    }

    pub fn take(&self) -> Option<Snapshot> {
        lock(&self.latest).take()
    }
}

/// What holds a run between iterations, and what it tells the runtime.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct GateState {
    pub paused: bool,
    /// Iterations granted while paused (`n`).
    pub steps: usize,
    /// Iterations the run may complete (key scripts); `None` for no limit.
    pub limit: Option<usize>,
    /// Iterations-per-second cap.
    pub rate: Option<f64>,
    pub cancelled: bool,
    /// The worker waits in the gate.
    pub blocked: bool,
    /// The worker thread has ended.
    pub finished: bool,
    /// Iterations completed.
    pub iteration: usize,
    /// Bumped by every change from outside; the worker copies it into
    /// `seen` each time it looks at the state, so a waiter can tell a worker
    /// that holds after the change from one that has not woken up yet.
    pub epoch: u64,
    pub seen: u64,
}

#[derive(Default)]
pub struct Gate {
    st: Mutex<GateState>,
    cv: Condvar,
}

impl Gate {
    pub fn new(state: GateState) -> Gate {
        Gate {
            st: Mutex::new(state),
            cv: Condvar::new(),
        }
    }

    /// Changes the state and wakes everyone waiting on it.
    pub fn with<R>(&self, f: impl FnOnce(&mut GateState) -> R) -> R {
        let mut g = lock(&self.st);
        let r = f(&mut g);
        g.epoch += 1;
        drop(g);
        self.cv.notify_all();
        r
    }

    pub fn state(&self) -> GateState {
        lock(&self.st).clone()
    }

    /// Called by the worker after iteration `k` (0: before the first).
    /// Returns when the planner may go on or must stop. `on_block` runs once,
    /// without the lock, before the worker first waits, so the UI sees the
    /// state it waits in.
    pub fn pass(&self, k: usize, pace: bool, last: &mut Option<Instant>, mut on_block: impl FnMut()) {
        let mut published = false;
        let mut g = lock(&self.st);
        g.iteration = k;
        loop {
            g.seen = g.epoch;
            if g.cancelled {
                break;
            }
            if g.steps > 0 {
                g.steps -= 1;
                break;
            }
            let limited = g.limit.is_some_and(|l| k >= l);
            if !g.paused && !limited {
                if pace && let (Some(r), Some(t)) = (g.rate, *last) {
                    let due = t + Duration::from_secs_f64(1.0 / r);
                    let now = Instant::now();
                    if now < due {
                        g = self.cv.wait_timeout(g, due - now).unwrap_or_else(|e| e.into_inner()).0;
                        continue;
                    }
                }
                break;
            }
            if !published {
                published = true;
                drop(g);
                on_block();
                g = lock(&self.st);
                continue;
            }
            g.blocked = true;
            self.cv.notify_all();
            g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
            g.blocked = false;
        }
        g.blocked = false;
        *last = Some(Instant::now());
    }

    /// Blocks until the worker waits in the gate, having seen every change,
    /// or has ended.
    pub fn wait_idle(&self) {
        let mut g = lock(&self.st);
        while !((g.blocked && g.seen == g.epoch) || g.finished) {
            g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
        }
    }
}

/// Marks the gate finished when the thread ends, however it ends.
struct Finish(Arc<Gate>);

impl Drop for Finish {
    fn drop(&mut self) {
        self.0.with(|g| {
            g.finished = true;
            g.blocked = false;
        });
    }
}

/// A running (or finished) worker; by default an open gate and a lowered
/// cancel flag.
#[derive(Default)]
pub struct Handle {
    pub gate: Arc<Gate>,
    pub(super) cancel: Arc<AtomicBool>,
}

impl Handle {
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
        self.gate.with(|g| g.cancelled = true);
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Thread names start with this; the panic hook leaves the terminal alone
/// for them (their panics are shown on screen instead).
pub const WORKER_THREAD_PREFIX: &str = "wxplan-worker";

/// Runs `body` on a named thread; a panic goes to `on_panic`, and so does a
/// thread that cannot be started.
pub(super) fn spawn(
    name: String,
    gate: Arc<Gate>,
    body: impl FnOnce() + Send + 'static,
    on_panic: impl Fn(String) + Send + Sync + 'static,
) {
    let on_panic = Arc::new(on_panic);
    let (g2, p2) = (gate.clone(), on_panic.clone());
    let r = thread::Builder::new().name(name).spawn(move || {
        let _finish = Finish(g2);
        if let Err(p) = catch_unwind(AssertUnwindSafe(body)) {
            p2(panic_text(p.as_ref()));
        }
    });
    if let Err(e) = r {
        gate.with(|g| g.finished = true);
        on_panic(format!("cannot start a worker thread: {e}"));
    }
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
/// script lets them go (see [`GateState::limit`]) and do not measure rates.
pub fn spawn_run(req: RunRequest, engine: &Engine, tx: Sender<Msg>, slot: Arc<Slot>, scripted: bool) -> Handle {
    let gate = Arc::new(Gate::new(GateState {
        paused: req.paused,
        rate: req.rate,
        limit: scripted.then_some(0),
        ..GateState::default()
    }));
    let cancel = Arc::new(AtomicBool::new(false));
    let handle = Handle {
        gate: gate.clone(),
        cancel: cancel.clone(),
    };
    let engine = engine.clone();
    let run_id = req.run_id;
    let tx_panic = tx.clone();
    spawn(
        format!("{WORKER_THREAD_PREFIX}-run-{run_id}"),
        gate.clone(),
        move || run_body(req, engine, tx, slot, gate, cancel, scripted),
        move |m| {
            let _ = tx_panic.send(Msg::Action(Action::Failed {
                run_id,
                message: format!("the planner panicked: {m}"),
            }));
        },
    );
    handle
}

fn run_body(
    req: RunRequest,
    engine: Engine,
    tx: Sender<Msg>,
    slot: Arc<Slot>,
    gate: Arc<Gate>,
    cancel: Arc<AtomicBool>,
    scripted: bool,
) {
    let run_id = req.run_id;
    let grid = match engine.world.grid(req.product, req.altitude_m, &req.hazards) {
        Ok(g) => g,
        Err(message) => {
            let _ = tx.send(Msg::Action(Action::Failed { run_id, message }));
            return;
        }
    };
    let _ = tx.send(Msg::Action(Action::GridReady {
        run_id,
        grid: grid.clone(),
    }));
    let pace = !scripted;
    let mut last = None;
    gate.pass(0, pace, &mut last, || {});
    if cancel.load(Ordering::Relaxed) {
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
        soil: p.soil.and_then(|s| soil::erosion(s, n_cells, n_moves, req.soil_init)),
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
            gate.pass(p.iteration, pace, &mut last, || {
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
pub fn spawn_optimum(key: GridKey, grid: Arc<PlanningGrid>, engine: &Engine, tx: Sender<Msg>) -> Handle {
    let handle = Handle::default();
    let (gate, cancel) = (handle.gate.clone(), handle.cancel.clone());
    let planners = engine.planners.clone();
    let (k2, tx2) = (key.clone(), tx.clone());
    spawn(
        format!("{WORKER_THREAD_PREFIX}-optimum"),
        gate,
        move || {
            let mut planner = planners(Algorithm::Optimal);
            let mut ctl = RunCtl {
                cancel: Some(&cancel),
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
    handle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gate_holds_at_the_limit_and_steps_past_it() {
        let gate = Arc::new(Gate::new(GateState {
            limit: Some(2),
            ..GateState::default()
        }));
        let g2 = gate.clone();
        let t = thread::spawn(move || {
            let mut last = None;
            let mut done = 0;
            for k in 0..5 {
                g2.pass(k, false, &mut last, || {});
                if g2.state().cancelled {
                    break;
                }
                done = k + 1;
            }
            done
        });
        gate.wait_idle();
        assert_eq!(gate.state().iteration, 2);
        gate.with(|g| g.steps = 1);
        // Wait until it has moved on and blocked again.
        loop {
            gate.wait_idle();
            if gate.state().iteration == 3 {
                break;
            }
            thread::yield_now();
        }
        gate.with(|g| g.cancelled = true);
        assert_eq!(t.join().ok(), Some(3));
    }

    #[test]
    fn slot_keeps_the_newest_run() {
        let (tx, rx) = std::sync::mpsc::channel();
        let slot = Slot::default();
        let snap = |id| Snapshot {
            run_id: id,
            iteration: 0,
            total: 0,
            best: None,
            history: vec![],
            fates: Default::default(),
            distinct: 0,
            soil: None,
            ips: None,
        };
        slot.publish(snap(2), &tx);
        slot.publish(snap(1), &tx);
        assert_eq!(slot.take().map(|s| s.run_id), Some(2));
        assert_eq!(rx.try_iter().count(), 1);
        assert_eq!(slot.take(), None);
    }
}
