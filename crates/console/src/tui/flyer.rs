//! The flight's side of fly mode: a worker thread that owns a simulated
//! flight ([`wxplan_core::flight::Flight`]).
//!
//! The thread opens the mission's forecasts, plans the take-off, then steps
//! the flight one grid move at a time. Between steps it holds in a
//! [`Gate`] of [`FlightCtl`] (see [`super::job`]): there pause, the time
//! speed-up (a step of `dt` simulated hours takes at least `dt / speed` wall
//! seconds, replans included), cancellation and the console's commands (sudden hazards,
//! early forecasts) reach it. It publishes a [`FlightSnapshot`] into a
//! latest-wins [`Slot`] at most every [`PUBLISH_PERIOD`], and always
//! before it holds and when the flight ends. Scripted flights take a step
//! only when a key script grants one, so the same script gives the same
//! flight. A panic becomes an error on screen.
//!
//! ```text
//! runtime --grant / pause / speed / cmds--> Gate<FlightCtl> <--hold-- worker: step, publish
//! worker --FlightSnapshot--> Slot --Msg::FlightWake--> runtime --> Action::FlightProgress
//! ```

use std::cell::Cell;
use std::sync::Arc;
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

use super::Msg;
use super::job::{Gate, Hold, Job, Slot, Tagged, spawn};
use super::worker::PUBLISH_PERIOD;
use crate::app::fly::placement_refusal;
use crate::app::{Action, FlightRequest, FlightSnapshot, FlyCmd, VehicleFix};
use wxplan_core::flight::{Events, Flight, SourceForecasts};
use wxplan_core::grid::PlanningGrid;
use wxplan_core::grid::vehicle::{self, Placement};
use wxplan_core::mission::Mission;
use wxplan_core::weather::WeatherSource;
use wxplan_core::world;

/// What every flight of a console flies: the mission, its events file and
/// its weather (`None`: opened at each flight's start).
#[derive(Clone)]
pub struct FlightSetup {
    pub mission: Mission,
    pub events: Events,
    pub source: Option<Arc<dyn WeatherSource>>,
}

/// What holds a flight between steps (in its [`Gate`]).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct FlightCtl {
    pub paused: bool,
    /// Simulated hours per wall second.
    pub speed: f64,
    /// Scripted flights: steps the worker may still take.
    pub grant: usize,
    /// Sudden hazards, early forecasts and (live) the vehicle's fixes, in
    /// the order given.
    pub cmds: Vec<FlyCmd>,
    /// A live flight: it moves only with the vehicle's fixes, never steps.
    pub live: bool,
}

/// What the flight worker does next.
#[derive(Debug, PartialEq)]
enum Next {
    Step,
    Cmds(Vec<FlyCmd>),
    /// Publish what changed (the period is up).
    Publish,
}

impl FlightCtl {
    /// The gate's answer. `last` is the previous step's start and its
    /// simulated hours; `publish_at` is when unpublished changes are due on
    /// screen (`None`: nothing to publish).
    fn decide(
        &mut self,
        scripted: bool,
        last: Option<(Instant, f64)>,
        publish_at: Option<Instant>,
        now: Instant,
    ) -> Hold<Next> {
        if !self.cmds.is_empty() {
            return Hold::Go(Next::Cmds(std::mem::take(&mut self.cmds)));
        }
        if self.paused || self.live || (scripted && self.grant == 0) {
            return Hold::Wait;
        }
        if scripted {
            self.grant -= 1;
            return Hold::Go(Next::Step);
        }
        if publish_at.is_some_and(|p| now >= p) {
            return Hold::Go(Next::Publish);
        }
        match last.map(|(t0, dt_h)| t0 + wall_time(dt_h, self.speed)) {
            Some(due) if now < due => Hold::Until(publish_at.map_or(due, |p| p.min(due))),
            _ => Hold::Go(Next::Step),
        }
    }
}

/// A flight's job.
pub type FlightJob = Job<FlightCtl>;

impl Tagged for FlightSnapshot {
    fn job_id(&self) -> u64 {
        self.run_id
    }
}

/// Passes a command to a flight.
pub fn send(job: &FlightJob, cmd: FlyCmd) {
    job.gate.with(|g| match cmd {
        FlyCmd::SetPaused(p) => g.paused = p,
        FlyCmd::SetSpeed(s) => g.speed = s,
        other => g.cmds.push(other),
    });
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
    slot: Arc<Slot<FlightSnapshot>>,
    scripted: bool,
) -> FlightJob {
    let job = Job::new(
        req.run_id,
        FlightCtl {
            speed: req.speed_h_per_s,
            live: req.live,
            ..FlightCtl::default()
        },
    );
    let run_id = req.run_id;
    let tx_panic = tx.clone();
    let gate = job.gate.clone();
    spawn(
        &format!("flight-{run_id}"),
        &job.gate,
        move || fly(req, &setup, &tx, &slot, &gate, scripted),
        move |m| {
            let _ = tx_panic.send(Msg::Action(Action::FlightFailed {
                run_id,
                message: format!("the flight panicked: {m}"),
            }));
        },
    );
    job
}

fn fly(
    req: FlightRequest,
    setup: &FlightSetup,
    tx: &Sender<Msg>,
    slot: &Slot<FlightSnapshot>,
    gate: &Gate<FlightCtl>,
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
    for h in &req.hazards {
        // The operator's cells (`x`): the flight senses them as hazards.
        if placement_refusal(flight.grid(), flight.cell(), h).is_none() {
            flight.add_hazard(h.clone());
        }
    }
    let mut w = Worker::new(run_id, req.live, flight, tx, slot);
    let mut last_step: Option<(Instant, f64)> = None;
    loop {
        // When unpublished changes are due; cleared once they are out, so
        // a flight resumed in the same hold does not publish them twice.
        let publish_at = Cell::new(
            w.dirty
                .then(|| w.last_pub.map_or_else(Instant::now, |t| t + PUBLISH_PERIOD)),
        );
        // Before it holds, the flight shows what it holds at.
        let next = gate.hold(
            |c, now| c.decide(scripted, last_step, publish_at.get(), now),
            || {
                if w.dirty {
                    w.publish();
                    publish_at.set(None);
                }
            },
        );
        let Some(next) = next else {
            return;
        };
        match next {
            Next::Publish => w.publish(),
            Next::Cmds(cmds) => {
                w.apply(cmds);
                // Shown at once, not at the next step.
                w.publish();
            }
            Next::Step => {
                let t0 = Instant::now();
                let before = w.flight.t_h();
                let going = w.step();
                last_step = Some((t0, w.flight.t_h() - before));
                if !going {
                    w.publish();
                    return;
                }
            }
        }
    }
}

/// The flight worker's state between holds: the flight, what it has shown
/// of it, and where it publishes.
struct Worker<'a> {
    run_id: u64,
    live: bool,
    flight: Flight<'a>,
    tx: &'a Sender<Msg>,
    slot: &'a Slot<FlightSnapshot>,
    /// The flown cells.
    cells: Vec<usize>,
    /// The grid last shown, and its weather's fingerprint.
    grid: Arc<PlanningGrid>,
    print: u64,
    steps: usize,
    clock: Live,
    /// Unpublished changes, and when the last publication was.
    dirty: bool,
    last_pub: Option<Instant>,
}

impl<'a> Worker<'a> {
    fn new(run_id: u64, live: bool, flight: Flight<'a>, tx: &'a Sender<Msg>, slot: &'a Slot<FlightSnapshot>) -> Self {
        let cells = vec![flight.cell()];
        let grid = Arc::new(flight.grid().clone());
        let print = fingerprint(&grid);
        Worker {
            run_id,
            live,
            flight,
            tx,
            slot,
            cells,
            grid,
            print,
            steps: 0,
            clock: Live::default(),
            dirty: true,
            last_pub: None,
        }
    }

    fn snapshot(&self) -> FlightSnapshot {
        let flight = &self.flight;
        FlightSnapshot {
            run_id: self.run_id,
            steps: self.steps,
            t_h: flight.t_h(),
            mode: flight.mode(),
            cell: flight.cell(),
            cells: self.cells.to_vec(),
            remaining: flight.remaining_plan().to_vec(),
            plans: flight.plans.clone(),
            forces: flight.forces(),
            hazards: flight.hazards(),
            grid: self.grid.clone(),
            reference_time: flight.reference_time(),
            report: flight.report(),
            end: flight.end().cloned(),
        }
    }

    fn publish(&mut self) {
        self.slot.publish(self.snapshot(), self.tx);
        self.dirty = false;
        self.last_pub = Some(Instant::now());
    }

    fn notice(&self, message: String) {
        let _ = self.tx.send(Msg::Action(Action::FlightNotice {
            run_id: self.run_id,
            message,
        }));
    }

    /// After the flight moved: its new cell, and its grid if the weather changed.
    fn track(&mut self) {
        if self.flight.track().len() > self.cells.len() {
            self.cells.push(self.flight.cell());
        }
        let p = fingerprint(self.flight.grid());
        if p != self.print {
            self.print = p;
            self.grid = Arc::new(self.flight.grid().clone());
        }
    }

    /// One step of the flight; false when it has ended.
    fn step(&mut self) -> bool {
        let going = self.flight.step();
        self.steps += 1;
        self.track();
        self.dirty = true;
        going
    }

    /// The console's commands, in order: sudden hazards, early forecasts
    /// and (live) the vehicle's fixes.
    fn apply(&mut self, cmds: Vec<FlyCmd>) {
        let others = cmds.iter().any(|c| !matches!(c, FlyCmd::Vehicle(_)));
        for cmd in cmds {
            match cmd {
                FlyCmd::AddHazard(mut h) => {
                    h.appears_h = self.flight.t_h();
                    match placement_refusal(self.flight.grid(), self.flight.cell(), &h) {
                        Some(why) => self.notice(format!("{} not placed: {why}", h.name)),
                        None => self.flight.add_hazard(h),
                    }
                }
                FlyCmd::ReleaseForecast => self.flight.release_forecast(),
                FlyCmd::SetPaused(_) | FlyCmd::SetSpeed(_) => {}
                FlyCmd::Vehicle(fix) => {
                    self.steps += 1;
                    let joined = self.clock.joined;
                    if let Some(m) = self.clock.follow(&mut self.flight, fix) {
                        self.notice(m);
                    }
                    if self.clock.joined && !joined {
                        // The flown cells start at the vehicle.
                        self.cells = vec![self.flight.cell()];
                    }
                }
            }
        }
        if self.live && others {
            // A hazard placed, or a product released, acts at once.
            let flight = &mut self.flight;
            let (cell, incoming, t_h) = (flight.cell(), flight.incoming(), flight.t_h());
            flight.observe(cell, None, incoming, t_h);
        }
        self.track();
    }
}

/// A live flight's side of the vehicle's fixes: the flight's time runs
/// with the vehicle's clock, from the first fix (a reboot of the vehicle,
/// its clock going back, starts it again from the flight's time).
#[derive(Debug, Default)]
struct Live {
    /// The vehicle's clock (ms) at flight time `base_h`.
    origin: Option<(u32, f64)>,
    /// The vehicle is off the map (said once per stretch).
    off_map: bool,
    /// The vehicle has joined the flight (its first fix on the map).
    joined: bool,
}

impl Live {
    /// Hours after take-off of a fix stamped `boot_ms`.
    fn t_h(&mut self, boot_ms: u32, flight_h: f64) -> f64 {
        match self.origin {
            Some((b0, base)) if boot_ms >= b0 => base + f64::from(boot_ms - b0) / 3.6e6,
            _ => {
                self.origin = Some((boot_ms, flight_h));
                flight_h
            }
        }
    }

    /// Moves `flight` to the vehicle's fix; a notice when it cannot.
    fn follow(&mut self, flight: &mut Flight<'_>, fix: VehicleFix) -> Option<String> {
        let t_h = self.t_h(fix.time_boot_ms, flight.t_h());
        match vehicle::place(flight.grid(), fix.lat, fix.lon) {
            Placement::OnMap { cell } => {
                self.off_map = false;
                let incoming = fix
                    .heading_deg
                    .and_then(|h| vehicle::incoming_move(flight.grid(), cell, h));
                let at = Some((fix.lat, fix.lon));
                if self.joined {
                    flight.observe(cell, at, incoming, t_h);
                } else {
                    self.joined = true;
                    flight.join(cell, at, incoming, t_h);
                }
                None
            }
            Placement::OffMap { km, .. } => {
                let first = !self.off_map;
                self.off_map = true;
                first.then(|| format!("the vehicle is {km:.0} km off the map: its fixes are not used until it is back"))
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

    #[test]
    fn the_flight_gate_takes_commands_first_and_paces_steps() {
        let now = Instant::now();
        let mut c = FlightCtl {
            speed: 2.0,
            ..FlightCtl::default()
        };
        // Scripted: a step per grant, then a hold.
        c.grant = 1;
        assert_eq!(c.decide(true, None, None, now), Hold::Go(Next::Step));
        assert_eq!(c.decide(true, None, None, now), Hold::Wait);
        c.cmds.push(FlyCmd::ReleaseForecast);
        assert_eq!(
            c.decide(true, None, None, now),
            Hold::Go(Next::Cmds(vec![FlyCmd::ReleaseForecast]))
        );
        // Live: a step of 0.5 h at 2 h/s is due 250 ms after it began, and
        // unpublished changes go out in between.
        let last = Some((now, 0.5));
        let due = now + Duration::from_millis(250);
        assert_eq!(c.decide(false, last, None, now), Hold::Until(due));
        let soon = now + Duration::from_millis(50);
        assert_eq!(c.decide(false, last, Some(soon), now), Hold::Until(soon));
        assert_eq!(c.decide(false, last, Some(soon), soon), Hold::Go(Next::Publish));
        assert_eq!(c.decide(false, last, None, due), Hold::Go(Next::Step));
        c.paused = true;
        assert_eq!(c.decide(false, last, None, due), Hold::Wait);
    }
}
