//! One job kind for every worker of the console (the run, the optimum, the
//! comparison and the flight), on plain threads.
//!
//! - A [`Slot`] keeps the latest result a worker publishes (latest wins; a
//!   newer job's is never replaced by an older job's) and wakes the runtime
//!   once per result it has not taken yet.
//! - A [`Gate`] is where a worker holds between steps. It carries the job's
//!   own state `S` (pause, steps, rate, ... for a run; pause, speed, grants
//!   and commands for a flight) beside what every job shares: the cancel
//!   flag, whether the worker waits, whether its thread has ended, and an
//!   epoch that tells a waiter whether the worker has seen the last change.
//! - A [`Job`] is the runtime's handle: cancel it and it stops within one
//!   step; [`replace`] cancels the old job and keeps the new one.
//!
//! ```text
//! runtime --with(change S) / cancel--> Gate<S> <--hold(decide)-- worker thread
//! worker --publish(T)--> Slot<T> --Msg (once per untaken result)--> runtime --take()
//! ```

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread;
use std::time::Instant;

use super::Msg;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A result tagged with the job that made it.
pub trait Tagged {
    fn job_id(&self) -> u64;
}

/// The latest result of a kind of job, waiting for the UI.
pub struct Slot<T> {
    latest: Mutex<Option<T>>,
    wake: fn() -> Msg,
}

impl<T: Tagged> Slot<T> {
    /// A slot that sends `wake()` when a result arrives in it empty.
    pub fn new(wake: fn() -> Msg) -> Slot<T> {
        Slot {
            latest: Mutex::new(None),
            wake,
        }
    }

    pub fn publish(&self, s: T, tx: &Sender<Msg>) {
        let mut g = lock(&self.latest);
        let notify = g.is_none();
        if g.as_ref().is_none_or(|old| old.job_id() <= s.job_id()) {
            *g = Some(s);
        }
        drop(g);
        if notify {
            let _ = tx.send((self.wake)());
        }
    }

    pub fn take(&self) -> Option<T> {
        lock(&self.latest).take()
    }
}

/// What the worker's `decide` says at the gate.
#[derive(Debug, PartialEq)]
pub enum Hold<R> {
    /// Go on, with this.
    Go(R),
    /// Wait until something changes (the worker counts as idle).
    Wait,
    /// Wait until this time or a change, then decide again (busy: pacing).
    Until(Instant),
}

/// A gate's state: the job's own and what every job shares.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct GateState<S> {
    pub job: S,
    pub cancelled: bool,
    /// The worker waits in the gate.
    pub blocked: bool,
    /// The worker thread has ended.
    pub finished: bool,
    /// Bumped by every change from outside; the worker copies it into
    /// `seen` each time it looks at the state, so a waiter can tell a worker
    /// that holds after the change from one that has not woken up yet.
    pub epoch: u64,
    pub seen: u64,
}

/// Where a worker holds between steps.
pub struct Gate<S> {
    st: Mutex<GateState<S>>,
    cv: Condvar,
}

impl<S: Default> Default for Gate<S> {
    fn default() -> Self {
        Gate::new(S::default())
    }
}

impl<S> Gate<S> {
    pub fn new(job: S) -> Gate<S> {
        Gate {
            st: Mutex::new(GateState {
                job,
                cancelled: false,
                blocked: false,
                finished: false,
                epoch: 0,
                seen: 0,
            }),
            cv: Condvar::new(),
        }
    }

    /// Changes the job's state and wakes everyone waiting on it.
    pub fn with<R>(&self, f: impl FnOnce(&mut S) -> R) -> R {
        self.with_all(|g| f(&mut g.job))
    }

    fn with_all<R>(&self, f: impl FnOnce(&mut GateState<S>) -> R) -> R {
        let mut g = lock(&self.st);
        let r = f(&mut g);
        g.epoch += 1;
        drop(g);
        self.cv.notify_all();
        r
    }

    pub fn cancel(&self) {
        self.with_all(|g| g.cancelled = true);
    }

    pub fn state(&self) -> GateState<S>
    where
        S: Clone,
    {
        lock(&self.st).clone()
    }

    pub fn finished(&self) -> bool {
        lock(&self.st).finished
    }

    fn finish(&self) {
        self.with_all(|g| {
            g.finished = true;
            g.blocked = false;
        });
    }

    /// The worker's wait: `decide` looks at the state (under the lock, with
    /// the time now) until it says go; returns what it said, or `None` once
    /// the job is cancelled. `before_block` runs once, without the lock,
    /// before the worker first waits for a change, so it can publish the
    /// state it waits in; then `decide` is asked again.
    pub fn hold<R>(
        &self,
        mut decide: impl FnMut(&mut S, Instant) -> Hold<R>,
        mut before_block: impl FnMut(),
    ) -> Option<R> {
        let mut announced = false;
        let mut g = lock(&self.st);
        loop {
            g.seen = g.epoch;
            if g.cancelled {
                g.blocked = false;
                return None;
            }
            match decide(&mut g.job, Instant::now()) {
                Hold::Go(r) => {
                    g.blocked = false;
                    return Some(r);
                }
                Hold::Until(t) => {
                    let wait = t.saturating_duration_since(Instant::now());
                    g = self.cv.wait_timeout(g, wait).unwrap_or_else(|e| e.into_inner()).0;
                }
                Hold::Wait if !announced => {
                    announced = true;
                    drop(g);
                    before_block();
                    g = lock(&self.st);
                }
                Hold::Wait => {
                    g.blocked = true;
                    self.cv.notify_all();
                    g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
                    g.blocked = false;
                }
            }
        }
    }

    /// Blocks until the worker waits in the gate, having seen every change,
    /// or has ended.
    pub fn wait_idle(&self) {
        let mut g = lock(&self.st);
        while !((g.blocked && g.seen == g.epoch) || g.finished) {
            g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// [`Gate::wait_idle`] until `deadline` at the latest; false when the
    /// deadline came first.
    pub fn wait_idle_until(&self, deadline: Instant) -> bool {
        let mut g = lock(&self.st);
        while !((g.blocked && g.seen == g.epoch) || g.finished) {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            g = self.cv.wait_timeout(g, left).unwrap_or_else(|e| e.into_inner()).0;
        }
        true
    }
}

/// A running (or finished) job: its id, its gate and the cancel flag its
/// planner checks.
pub struct Job<S> {
    pub id: u64,
    pub gate: Arc<Gate<S>>,
    pub cancel: Arc<AtomicBool>,
}

impl<S> Job<S> {
    pub fn new(id: u64, state: S) -> Job<S> {
        Job {
            id,
            gate: Arc::new(Gate::new(state)),
            cancel: Arc::new(AtomicBool::new(false)),
        }
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
        self.gate.cancel();
    }

    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Cancels the job in `slot`, if any, and keeps `new` there.
pub fn replace<S>(slot: &mut Option<Job<S>>, new: Option<Job<S>>) {
    if let Some(old) = slot.take() {
        old.cancel();
    }
    *slot = new;
}

/// Marks the gate finished when the thread ends, however it ends.
struct Finish<S>(Arc<Gate<S>>);

impl<S> Drop for Finish<S> {
    fn drop(&mut self) {
        self.0.finish();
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

/// Runs `body` on a thread named `wxplan-worker-{name}`; a panic goes to
/// `on_panic`, and so does a thread that cannot be started. The gate is
/// marked finished when the thread ends.
pub fn spawn<S: Send + 'static>(
    name: &str,
    gate: &Arc<Gate<S>>,
    body: impl FnOnce() + Send + 'static,
    on_panic: impl Fn(String) + Send + Sync + 'static,
) {
    let on_panic = Arc::new(on_panic);
    let (g2, p2) = (gate.clone(), on_panic.clone());
    let r = thread::Builder::new()
        .name(format!("{WORKER_THREAD_PREFIX}-{name}"))
        .spawn(move || {
            let _finish = Finish(g2);
            if let Err(p) = catch_unwind(AssertUnwindSafe(body)) {
                p2(panic_text(p.as_ref()));
            }
        });
    if let Err(e) = r {
        gate.finish();
        on_panic(format!("cannot start a worker thread: {e}"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Default, Clone, PartialEq)]
    struct Counter {
        limit: usize,
        done: usize,
    }

    #[test]
    fn a_worker_holds_at_its_limit_until_told_and_stops_when_cancelled() {
        let job = Job::new(1, Counter { limit: 2, done: 0 });
        let gate = job.gate.clone();
        let announced = Arc::new(Mutex::new(0));
        let a2 = announced.clone();
        let t = thread::spawn(move || {
            loop {
                let go = gate.hold(
                    |c, _| {
                        if c.done < c.limit {
                            c.done += 1;
                            Hold::Go(c.done)
                        } else {
                            Hold::Wait
                        }
                    },
                    || *lock(&a2) += 1,
                );
                if go.is_none() {
                    return;
                }
            }
        });
        job.gate.wait_idle();
        assert_eq!(job.gate.state().job.done, 2);
        job.gate.with(|c| c.limit = 3);
        // It moves on and holds again, having announced each hold once.
        loop {
            job.gate.wait_idle();
            if job.gate.state().job.done == 3 {
                break;
            }
            thread::yield_now();
        }
        assert_eq!(*lock(&announced), 2);
        job.cancel();
        assert!(t.join().is_ok());
    }

    #[derive(Debug, PartialEq)]
    struct R(u64);

    impl Tagged for R {
        fn job_id(&self) -> u64 {
            self.0
        }
    }

    #[test]
    fn a_slot_keeps_the_newest_job_and_wakes_once() {
        let (tx, rx) = std::sync::mpsc::channel();
        let slot: Slot<R> = Slot::new(|| Msg::Wake);
        slot.publish(R(2), &tx);
        slot.publish(R(1), &tx);
        assert_eq!(slot.take(), Some(R(2)));
        assert_eq!(rx.try_iter().count(), 1);
        assert_eq!(slot.take(), None);
    }

    #[test]
    fn a_spawned_panic_is_reported_and_the_gate_finishes() {
        let gate: Arc<Gate<()>> = Arc::new(Gate::default());
        let (tx, rx) = std::sync::mpsc::channel();
        spawn("test", &gate, || panic!("boom"), move |m| drop(tx.send(m)));
        gate.wait_idle();
        assert!(gate.finished());
        assert_eq!(rx.recv().ok().as_deref(), Some("boom"));
    }
}
