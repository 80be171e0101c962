//! The flight's side of fly mode: a worker thread that owns a simulated
//! flight ([`crate::flight::Flight`]).
//!
//! The thread opens the mission's forecasts, plans the take-off, then steps
//! the flight one grid move at a time. Between steps it holds in a
//! [`FlightControl`]: there pause, the time speed-up (a step of `dt`
//! simulated hours takes at least `dt / speed` wall seconds, replans
//! included), cancellation and the console's commands (sudden hazards,
//! early forecasts) reach it. It publishes a [`FlightSnapshot`] into a
//! latest-wins [`FlightSlot`] at most every [`PUBLISH_PERIOD`], and always
//! before it holds and when the flight ends. Scripted flights take a step
//! only when a key script grants one, so the same script gives the same
//! flight. A panic becomes an error on screen.
//!
//! ```text
//! runtime --grant / pause / speed / cmds--> FlightControl <--wait-- worker: step, publish
//! worker --FlightSnapshot--> FlightSlot --Msg::FlightWake--> runtime --> Action::FlightProgress
//! ```

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread;
use std::time::{Duration, Instant};

use super::Msg;
use super::worker::{PUBLISH_PERIOD, WORKER_THREAD_PREFIX};
use crate::app::fly::placement_refusal;
use crate::app::{Action, FlightRequest, FlightSnapshot, FlyCmd};
use crate::flight::{Events, Flight, SourceForecasts};
use crate::grid::PlanningGrid;
use crate::mission::Mission;
use crate::weather::WeatherSource;
use crate::world;

/// What every flight of a console flies: the mission, its events file and
/// its weather (`None`: opened at each flight's start).
#[derive(Clone)]
pub struct FlightSetup {
    pub mission: Mission,
    pub events: Events,
    pub source: Option<Arc<dyn WeatherSource>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The newest flight snapshot, waiting for the UI; an older flight's never
/// replaces a newer one's.
#[derive(Default)]
pub struct FlightSlot {
    latest: Mutex<Option<FlightSnapshot>>,
}

impl FlightSlot {
    pub fn publish(&self, s: FlightSnapshot, tx: &Sender<Msg>) {
        let mut g = lock(&self.latest);
        let notify = g.is_none();
        if g.as_ref().is_none_or(|old| old.run_id <= s.run_id) {
            *g = Some(s);
        }
        drop(g);
        if notify {
            let _ = tx.send(Msg::FlightWake);
        }
    }

    pub fn take(&self) -> Option<FlightSnapshot> {
        lock(&self.latest).take()
    }
}

#[derive(Debug, Default)]
struct Ctl {
    paused: bool,
    /// Simulated hours per wall second.
    speed: f64,
    cancelled: bool,
    /// Scripted flights: steps the worker may still take.
    grant: usize,
    /// Sudden hazards and early forecasts, in the order given.
    cmds: Vec<FlyCmd>,
    /// The worker waits, having published what it has.
    blocked: bool,
    finished: bool,
    /// Bumped by every change from outside; `seen` is the last the worker
    /// looked at (see [`super::worker::GateState`]).
    epoch: u64,
    seen: u64,
}

/// Where the flight worker holds between steps.
#[derive(Default)]
pub struct FlightControl {
    st: Mutex<Ctl>,
    cv: Condvar,
}

enum Next {
    Step,
    Cmds(Vec<FlyCmd>),
    /// Publish what changed (before holding, or when the period is up).
    Publish,
    Stop,
}

impl FlightControl {
    fn with<R>(&self, f: impl FnOnce(&mut Ctl) -> R) -> R {
        let mut g = lock(&self.st);
        let r = f(&mut g);
        g.epoch += 1;
        drop(g);
        self.cv.notify_all();
        r
    }

    /// Blocks until the worker holds, having seen every change, or has ended.
    pub fn wait_idle(&self) {
        let mut g = lock(&self.st);
        while !((g.blocked && g.seen == g.epoch) || g.finished) {
            g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// What the worker does next. `last` is the previous step's start and
    /// its simulated hours; `publish_at` is when unpublished changes are
    /// due on screen (`None`: nothing to publish).
    fn next(&self, scripted: bool, last: Option<(Instant, f64)>, publish_at: Option<Instant>) -> Next {
        let mut g = lock(&self.st);
        loop {
            g.seen = g.epoch;
            if g.cancelled {
                return Next::Stop;
            }
            if !g.cmds.is_empty() {
                return Next::Cmds(std::mem::take(&mut g.cmds));
            }
            if g.paused || (scripted && g.grant == 0) {
                if publish_at.is_some() {
                    return Next::Publish;
                }
                g.blocked = true;
                self.cv.notify_all();
                g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
                g.blocked = false;
                continue;
            }
            if scripted {
                g.grant -= 1;
                return Next::Step;
            }
            let now = Instant::now();
            if publish_at.is_some_and(|p| now >= p) {
                return Next::Publish;
            }
            let due = last.map(|(t0, dt_h)| t0 + wall_time(dt_h, g.speed));
            let Some(due) = due.filter(|d| now < *d) else {
                return Next::Step;
            };
            let until = publish_at.map_or(due, |p| p.min(due));
            g = self
                .cv
                .wait_timeout(g, until.saturating_duration_since(now))
                .unwrap_or_else(|e| e.into_inner())
                .0;
        }
    }
}

/// Wall time of `dt_h` simulated hours at `speed` hours per second (at most
/// a minute, so a stray value cannot freeze the flight).
pub fn wall_time(dt_h: f64, speed: f64) -> Duration {
    let s = dt_h / speed;
    if s.is_finite() && s > 0.0 {
        Duration::from_secs_f64(s.min(60.0))
    } else {
        Duration::ZERO
    }
}

/// A running (or finished) flight.
pub struct FlightHandle {
    pub run_id: u64,
    ctl: Arc<FlightControl>,
}

impl FlightHandle {
    pub fn send(&self, cmd: FlyCmd) {
        self.ctl.with(|g| match cmd {
            FlyCmd::SetPaused(p) => g.paused = p,
            FlyCmd::SetSpeed(s) => g.speed = s,
            other => g.cmds.push(other),
        });
    }

    /// Scripted flights: lets the worker take `n` more steps.
    pub fn grant(&self, n: usize) {
        self.ctl.with(|g| g.grant += n);
    }

    pub fn cancel(&self) {
        self.ctl.with(|g| g.cancelled = true);
    }

    pub fn wait_idle(&self) {
        self.ctl.wait_idle();
    }

    pub fn finished(&self) -> bool {
        lock(&self.ctl.st).finished
    }
}

/// Marks the control finished when the thread ends, however it ends.
struct Finish(Arc<FlightControl>);

impl Drop for Finish {
    fn drop(&mut self) {
        self.0.with(|g| {
            g.finished = true;
            g.blocked = false;
        });
    }
}

/// A cheap fingerprint of a grid's weather, to notice a new product.
fn fingerprint(g: &PlanningGrid) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |x: u64| {
        h ^= x;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    mix(g.params.valid_time.timestamp() as u64);
    for c in &g.cells {
        for v in [c.t_c, c.rh_pct, c.u_ms, c.v_ms, c.ri] {
            mix(v.to_bits());
        }
    }
    h
}

/// Starts a flight. Scripted flights hold after take-off until granted steps.
pub fn spawn_flight(
    req: FlightRequest,
    setup: Arc<FlightSetup>,
    tx: Sender<Msg>,
    slot: Arc<FlightSlot>,
    scripted: bool,
) -> FlightHandle {
    let ctl = Arc::new(FlightControl::default());
    ctl.with(|g| g.speed = req.speed_h_per_s);
    let handle = FlightHandle {
        run_id: req.run_id,
        ctl: ctl.clone(),
    };
    let run_id = req.run_id;
    let tx_panic = tx.clone();
    let on_panic = move |m: String| {
        let _ = tx_panic.send(Msg::Action(Action::FlightFailed { run_id, message: m }));
    };
    let c2 = ctl.clone();
    let r = thread::Builder::new()
        .name(format!("{WORKER_THREAD_PREFIX}-flight-{run_id}"))
        .spawn({
            let on_panic = on_panic.clone();
            move || {
                let _finish = Finish(c2.clone());
                let body = AssertUnwindSafe(|| fly(req, &setup, &tx, &slot, &c2, scripted));
                if let Err(p) = catch_unwind(body) {
                    let text = p
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| p.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown panic".into());
                    on_panic(format!("the flight panicked: {text}"));
                }
            }
        });
    if let Err(e) = r {
        ctl.with(|g| g.finished = true);
        on_panic(format!("cannot start the flight's thread: {e}"));
    }
    handle
}

fn fly(
    req: FlightRequest,
    setup: &FlightSetup,
    tx: &Sender<Msg>,
    slot: &FlightSlot,
    ctl: &FlightControl,
    scripted: bool,
) {
    let run_id = req.run_id;
    let fail = |message: String| {
        let _ = tx.send(Msg::Action(Action::FlightFailed { run_id, message }));
    };
    let source = match &setup.source {
        Some(s) => Ok(s.clone()),
        None => world::open_weather(&setup.mission),
    };
    let forecasts = match source.and_then(|s| SourceForecasts::at_altitude(&setup.mission, s, req.altitude_m)) {
        Ok(f) => f,
        Err(e) => return fail(format!("{e:#}")),
    };
    let mut flight = match Flight::new(&setup.mission, &forecasts, &setup.events, req.seed) {
        Ok(f) => f,
        Err(e) => return fail(format!("{e:#}")),
    };
    let mut cells = vec![flight.cell()];
    let mut grid = Arc::new(flight.grid().clone());
    let mut print = fingerprint(&grid);
    let mut steps = 0usize;
    let snapshot = |flight: &Flight<'_>, cells: &[usize], grid: &Arc<PlanningGrid>, steps: usize| FlightSnapshot {
        run_id,
        steps,
        t_h: flight.t_h(),
        mode: flight.mode(),
        cell: flight.cell(),
        cells: cells.to_vec(),
        remaining: flight.remaining_plan().to_vec(),
        plans: flight.plans.clone(),
        forces: flight.forces(),
        hazards: flight.hazards(),
        grid: grid.clone(),
        report: flight.report(),
        end: flight.end().cloned(),
    };
    // Unpublished changes, and when the last publication was.
    let mut dirty = true;
    let mut last_pub: Option<Instant> = None;
    let mut last_step: Option<(Instant, f64)> = None;
    loop {
        let publish_at = dirty.then(|| last_pub.map_or_else(Instant::now, |t| t + PUBLISH_PERIOD));
        match ctl.next(scripted, last_step, publish_at) {
            Next::Stop => return,
            Next::Publish => {
                slot.publish(snapshot(&flight, &cells, &grid, steps), tx);
                dirty = false;
                last_pub = Some(Instant::now());
            }
            Next::Cmds(cmds) => {
                for cmd in cmds {
                    match cmd {
                        FlyCmd::AddHazard(mut h) => {
                            h.appears_h = flight.t_h();
                            match placement_refusal(flight.grid(), flight.cell(), &h) {
                                Some(why) => {
                                    let _ = tx.send(Msg::Action(Action::FlightNotice {
                                        run_id,
                                        message: format!("{} not placed: {why}", h.name),
                                    }));
                                }
                                None => flight.add_hazard(h),
                            }
                        }
                        FlyCmd::ReleaseForecast => flight.release_forecast(),
                        FlyCmd::SetPaused(_) | FlyCmd::SetSpeed(_) => {}
                    }
                }
                // Shown at once, not at the next step.
                slot.publish(snapshot(&flight, &cells, &grid, steps), tx);
                dirty = false;
                last_pub = Some(Instant::now());
            }
            Next::Step => {
                let t0 = Instant::now();
                let before = flight.t_h();
                let going = flight.step();
                steps += 1;
                if flight.track().len() > cells.len() {
                    cells.push(flight.cell());
                }
                let p = fingerprint(flight.grid());
                if p != print {
                    print = p;
                    grid = Arc::new(flight.grid().clone());
                }
                dirty = true;
                last_step = Some((t0, flight.t_h() - before));
                if !going {
                    slot.publish(snapshot(&flight, &cells, &grid, steps), tx);
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_time_is_simulated_hours_over_the_speed_up() {
        assert_eq!(wall_time(0.5, 1.0), Duration::from_millis(500));
        assert_eq!(wall_time(0.2, 2.0), Duration::from_millis(100));
        assert_eq!(wall_time(3.0, 0.1), Duration::from_secs(30));
        assert_eq!(wall_time(-1.0, 1.0), Duration::ZERO);
        assert_eq!(wall_time(1.0, 0.0), Duration::ZERO);
        assert_eq!(wall_time(1e9, 1.0), Duration::from_secs(60));
    }
}
