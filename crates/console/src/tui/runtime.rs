//! The runtime core shared by the terminal loop and key scripts: it feeds
//! messages (keys, planner results) through the keymap into the reducer and
//! carries out the effects the reducer returns.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

use ratatui::buffer::Buffer;

use super::flyer::{self, FlightJob, FlightSetup};
use super::job::{Job, Slot, replace};
use super::worker::{self, RunJob};
use crate::app::keys::Key;
use crate::app::{Action, App, Effect, ExportError, FlightSnapshot, Keymap, update};
use crate::ui::{self, Theme};
use wxplan_core::flight::Events;
use wxplan_core::world::Engine;

/// What reaches the runtime.
#[derive(Debug)]
pub enum Msg {
    Key(Key),
    /// The terminal changed size.
    Resize,
    /// From a worker.
    Action(Action),
    /// A snapshot waits in the slot.
    Wake,
    /// A flight snapshot waits in the flight's slot.
    FlightWake,
    /// A signal asks to stop.
    Signal(String),
    /// From the vehicle link (src/tui/link.rs).
    Link(wxplan_link::LinkEvent),
    /// `ctrl+z` in raw mode: suspend as terminal programs do.
    Suspend,
    /// A left click at terminal cell (x, y) of a `width` x `height` screen
    /// (`mouse = true`).
    Click {
        x: u16,
        y: u16,
        width: u16,
        height: u16,
    },
}

/// The runtime's clock: what "now" is for the link's ages (the real
/// clock, or a test's).
pub type Clock = Arc<dyn Fn() -> Instant + Send + Sync>;

/// How often the terminal loop tells the app the time while there is a
/// link, so that the link's ages go on counting while nothing arrives.
pub const TICK: Duration = Duration::from_secs(1);

/// Whether a message came in.
#[derive(Debug, PartialEq, Eq)]
pub enum Recv {
    Got,
    Timeout,
    Closed,
}

pub struct Runtime {
    pub app: App,
    pub keymap: Keymap,
    pub theme: Theme,
    engine: Engine,
    tx: Sender<Msg>,
    rx: Receiver<Msg>,
    slot: Arc<Slot<crate::app::Snapshot>>,
    run: Option<RunJob>,
    optimum: Option<Job<()>>,
    flight_setup: Arc<FlightSetup>,
    flight_slot: Arc<Slot<FlightSnapshot>>,
    flight: Option<FlightJob>,
    compare: Option<Job<()>>,
    /// Builds the grid of the product the map shows (`t` / `T`).
    view: Option<Job<()>>,
    /// Builds the grids of the profile's levels (`V`).
    profile: Option<Job<()>>,
    scripted: bool,
    export_dir: PathBuf,
    /// Screens `e` has written this session (names count from 001).
    exports: usize,
    /// The screen size exports are rendered at.
    pub size: (u16, u16),
    dirty: bool,
    /// A key came in since the last frame: it is drawn at once, not at
    /// the frame-rate cap's next slot.
    keyed: bool,
    /// Set when a signal stopped the console.
    pub stopped_by: Option<String>,
    /// The vehicle link, with `--link` (src/tui/link.rs).
    pub link: Option<super::link::LinkSide>,
    /// Scripted runs: when the script must be done.
    deadline: Option<Instant>,
    /// `ctrl+z` asked to suspend the console (the terminal loop does it).
    pub suspend: bool,
    clock: Clock,
    /// Keys a front end above the console takes for itself (a lesson's
    /// `n` / `N`) in the normal mode: they go to [`Runtime::diverted`],
    /// not to the keymap.
    pub divert: Vec<Key>,
    pub diverted: Vec<Key>,
}

/// How long a flight wait in a live flight waits for the vehicle's next
/// message when no script deadline bounds it.
const LIVE_WAIT: Duration = Duration::from_secs(60);

/// What a wait says when the script's time is up.
pub const TIMED_OUT: &str = "timed out";

impl Runtime {
    /// A runtime for an app; carries out the app's first effects.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        app: App,
        effects: Vec<Effect>,
        keymap: Keymap,
        theme: Theme,
        engine: Engine,
        export_dir: &Path,
        size: (u16, u16),
        scripted: bool,
    ) -> Runtime {
        let (tx, rx) = mpsc::channel();
        let mut app = app;
        app.world = Some(crate::app::write_plan::WorldRef(engine.world.clone()));
        let flight_setup = Arc::new(FlightSetup {
            mission: app.mission.clone(),
            events: Events::default(),
            source: engine.world.source(),
        });
        let mut rt = Runtime {
            app,
            keymap,
            theme,
            engine,
            tx,
            rx,
            slot: Arc::new(Slot::new(|| Msg::Wake)),
            run: None,
            optimum: None,
            flight_setup,
            flight_slot: Arc::new(Slot::new(|| Msg::FlightWake)),
            flight: None,
            compare: None,
            view: None,
            profile: None,
            scripted,
            export_dir: export_dir.to_path_buf(),
            exports: 0,
            size,
            dirty: true,
            keyed: false,
            stopped_by: None,
            link: None,
            deadline: None,
            suspend: false,
            clock: Arc::new(Instant::now),
            divert: Vec::new(),
            diverted: Vec::new(),
        };
        for e in effects {
            rt.apply(e);
        }
        rt
    }

    /// The events file every flight of this console flies with.
    pub fn set_events(&mut self, events: Events) {
        self.flight_setup = Arc::new(FlightSetup {
            mission: self.app.mission.clone(),
            events,
            source: self.flight_setup.source.clone(),
        });
    }

    /// Where `e` writes.
    pub fn set_export_dir(&mut self, dir: &Path) {
        self.export_dir = dir.to_path_buf();
    }

    pub fn sender(&self) -> Sender<Msg> {
        self.tx.clone()
    }

    /// The runtime's "now".
    pub fn now(&self) -> Instant {
        (self.clock)()
    }

    /// Replaces the clock (tests: a clock ahead of the real one).
    pub fn set_clock(&mut self, clock: Clock) {
        self.clock = clock;
    }

    /// Tells the app the time (the link's ages at the clock's now).
    pub fn tick(&mut self) {
        if self.app.link.is_some() {
            let now = self.now();
            self.dispatch(Action::Link(crate::app::link::LinkAction::Tick(now)));
        }
    }

    /// Whether something changed since the last call.
    pub fn take_dirty(&mut self) -> bool {
        std::mem::take(&mut self.dirty)
    }

    /// Whether a key came in since the last call.
    pub fn take_keyed(&mut self) -> bool {
        std::mem::take(&mut self.keyed)
    }

    pub fn handle(&mut self, msg: Msg) {
        self.dirty = true;
        match msg {
            Msg::Key(k) => self.key(k),
            Msg::Resize => {}
            Msg::Action(a) => self.dispatch(a),
            Msg::Wake => {
                if let Some(s) = self.slot.take() {
                    self.dispatch(Action::Progress(Box::new(s)));
                    self.follow_grid();
                }
            }
            Msg::FlightWake => {
                if let Some(s) = self.flight_slot.take() {
                    self.dispatch(Action::FlightProgress(Box::new(s)));
                    self.follow_grid();
                }
            }
            Msg::Suspend => self.suspend = true,
            Msg::Click { x, y, width, height } => {
                let area = ratatui::layout::Rect::new(0, 0, width, height);
                if let Some((row, col)) = crate::ui::cell_at(&self.app, &self.keymap, &self.theme, area, x, y) {
                    self.dispatch(Action::CursorTo { row, col });
                }
            }
            Msg::Signal(name) => {
                self.stopped_by = Some(name.clone());
                self.dispatch(Action::Stop(format!("stopped by {name}")));
            }
            Msg::Link(e) => {
                let now = self.now();
                let actions = self.link.as_ref().map(|l| l.on_event(e, now)).unwrap_or_default();
                for a in actions {
                    self.dispatch(a);
                }
            }
        }
    }

    /// The link's jump limit follows the grid in force.
    fn follow_grid(&mut self) {
        // The grid planned or flown on, not another product the map shows.
        let grid = self.app.flight().map(|s| &s.grid).or(self.app.grid.as_ref());
        if let (Some(side), Some(g)) = (self.link.as_mut(), grid) {
            side.follow_grid(g);
        }
    }

    /// A key through the keymap into the reducer.
    pub fn key(&mut self, key: Key) {
        self.dirty = true;
        self.keyed = true;
        // The cursor's glyph step follows the map as it is drawn now.
        self.app.map_block = ui::map_block(&self.app, &self.theme, self.size);
        if self.app.mode == crate::app::Mode::Normal && self.divert.contains(&key) {
            self.diverted.push(key);
            return;
        }
        if let Some(a) = self.keymap.lookup(self.app.mode, key) {
            self.dispatch(a.into());
        }
    }

    pub fn dispatch(&mut self, action: Action) {
        self.dirty = true;
        for e in update(&mut self.app, action) {
            self.apply(e);
        }
    }

    fn apply(&mut self, e: Effect) {
        match e {
            Effect::StartRun(req) => {
                // The old run stops before the new one starts.
                replace(&mut self.run, None);
                let job = worker::spawn_run(req, &self.engine, self.tx.clone(), self.slot.clone(), self.scripted);
                self.run = Some(job);
            }
            Effect::SetPaused(p) => {
                if let Some(r) = &self.run {
                    r.gate.with(|g| g.paused = p);
                }
            }
            Effect::Step => {
                if let Some(r) = &self.run {
                    r.gate.with(|g| g.steps += 1);
                }
            }
            Effect::SetRate(rate) => {
                if let Some(r) = &self.run {
                    r.gate.with(|g| g.rate = rate);
                }
            }
            Effect::StartOptimum { key, grid } => {
                replace(&mut self.optimum, None);
                let job = worker::spawn_optimum(key, grid, &self.engine, self.tx.clone());
                self.optimum = Some(job);
            }
            Effect::StartCompare { key, grid, runs } => {
                replace(&mut self.compare, None);
                let name = self.app.mission.name.clone();
                let job = super::compare::spawn_compare(key, grid, runs, name, &self.engine, self.tx.clone());
                self.compare = Some(job);
            }
            Effect::LoadView(key) => {
                replace(&mut self.view, None);
                self.view = Some(worker::spawn_view(key, &self.engine, self.tx.clone()));
            }
            Effect::LoadProfile(keys) => {
                replace(&mut self.profile, None);
                self.profile = Some(worker::spawn_profile(keys, &self.engine, self.tx.clone()));
            }
            Effect::Export => {
                let r = self.export(None);
                self.dispatch(Action::Exported(r));
            }
            Effect::ExportOver(path) => {
                let r = self.export(Some(path));
                self.dispatch(Action::Exported(r));
            }
            Effect::WritePlan => {
                let source = self.flight_setup.source.as_deref();
                let r = crate::app::write_plan::write(&self.app, &self.export_dir, source);
                self.dispatch(Action::PlanWritten(r));
            }
            Effect::StartFlight(req) => {
                replace(&mut self.flight, None);
                let job = flyer::spawn_flight(
                    req,
                    self.flight_setup.clone(),
                    self.tx.clone(),
                    self.flight_slot.clone(),
                    self.scripted,
                );
                self.flight = Some(job);
            }
            Effect::Flight { run_id, cmd } => {
                if let Some(f) = self.flight.as_ref().filter(|f| f.id == run_id) {
                    flyer::send(f, cmd);
                }
            }
            Effect::StopFlight => replace(&mut self.flight, None),
            Effect::Link(e) => {
                if let Some(a) = self.link.as_ref().map(|l| l.apply(e)) {
                    self.dispatch(a);
                }
            }
            Effect::Quit => {}
        }
    }

    /// Waits up to `timeout` for one message and handles it.
    pub fn recv_timeout(&mut self, timeout: Duration) -> Recv {
        match self.rx.recv_timeout(timeout) {
            Ok(m) => {
                self.handle(m);
                Recv::Got
            }
            Err(RecvTimeoutError::Timeout) => Recv::Timeout,
            Err(RecvTimeoutError::Disconnected) => Recv::Closed,
        }
    }

    /// Handles every message already queued; returns how many.
    pub fn drain(&mut self) -> usize {
        let mut n = 0;
        while let Ok(m) = self.rx.try_recv() {
            self.handle(m);
            n += 1;
        }
        n
    }

    /// The screen as it would be drawn now.
    pub fn render(&self, width: u16, height: u16) -> Buffer {
        ui::render_to_buffer(&self.app, &self.keymap, &self.theme, width, height)
    }

    pub fn screen_text(&self) -> String {
        ui::buffer_text(&self.render(self.size.0, self.size.1))
    }

    /// The file the session's next `e` writes: `wxplan-<mission>-NNN.txt`
    /// in the export folder, NNN counting this session's exports from 001
    /// (so a script's names do not depend on earlier runs).
    pub fn next_export_path(&self) -> PathBuf {
        let stem: String = self
            .app
            .mission
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        self.export_dir
            .join(format!("wxplan-{stem}-{:03}.txt", self.exports + 1))
    }

    /// Writes the screen to the session's next name (`over`: that file,
    /// over what is there); a file already there is [`ExportError::Exists`]
    /// without `over`.
    fn export(&mut self, over: Option<PathBuf>) -> Result<PathBuf, ExportError> {
        let overwrite = over.is_some();
        let path = over.unwrap_or_else(|| self.next_export_path());
        if self.exports >= 999 {
            return Err(ExportError::Full {
                dir: self.export_dir.clone(),
            });
        }
        let text = self.screen_text();
        let mut opts = std::fs::OpenOptions::new();
        opts.write(true);
        if overwrite {
            opts.create(true).truncate(true);
        } else {
            opts.create_new(true);
        }
        let written = opts.open(&path).and_then(|mut f| {
            use std::io::Write;
            f.write_all(text.as_bytes())
        });
        match written {
            Ok(()) => {
                self.exports += 1;
                Ok(path)
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(ExportError::Exists(path)),
            Err(e) => Err(ExportError::Write {
                path,
                message: e.to_string(),
            }),
        }
    }

    /// Scripted runs: lets the current run complete `limit` iterations in
    /// all (`None`: to the end).
    pub fn set_limit(&mut self, limit: Option<usize>) {
        if let Some(r) = &self.run {
            r.gate.with(|g| {
                g.limit = match (limit, g.limit) {
                    (Some(n), Some(old)) => Some(n.max(old)),
                    (Some(n), None) => Some(n),
                    (None, _) => None,
                }
            });
        }
    }

    /// Scripted runs: waits until every worker holds in its gate or has
    /// ended, and every message they sent is handled.
    /// With a deadline set ([`Runtime::set_deadline`]) it waits until then
    /// at the latest and returns false when the deadline came first.
    pub fn settle(&mut self) -> bool {
        // Ten years is no deadline.
        let never = Instant::now() + Duration::from_secs(315_360_000);
        self.settle_until(self.deadline.unwrap_or(never))
    }

    /// Scripted runs: the time left before the script's deadline (`None`:
    /// no deadline).
    pub fn time_left(&self) -> Option<Duration> {
        self.deadline.map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// Scripted runs: the time by which every wait must be over.
    pub fn set_deadline(&mut self, deadline: Option<Instant>) {
        self.deadline = deadline;
    }

    /// [`Runtime::settle`] until `deadline` at the latest; false when the
    /// deadline came first (the workers are still busy).
    pub fn settle_until(&mut self, deadline: Instant) -> bool {
        loop {
            let gates = [
                self.run.as_ref().map(|j| j.gate.wait_idle_until(deadline)),
                self.optimum.as_ref().map(|j| j.gate.wait_idle_until(deadline)),
                self.flight.as_ref().map(|j| j.gate.wait_idle_until(deadline)),
                self.compare.as_ref().map(|j| j.gate.wait_idle_until(deadline)),
                self.view.as_ref().map(|j| j.gate.wait_idle_until(deadline)),
                self.profile.as_ref().map(|j| j.gate.wait_idle_until(deadline)),
            ];
            if gates.contains(&Some(false)) {
                self.drain();
                return false;
            }
            if self.drain() == 0 {
                return true;
            }
        }
    }

    /// Stops the workers (they end within one iteration).
    pub fn shutdown(&mut self) {
        replace(&mut self.run, None);
        replace(&mut self.optimum, None);
        replace(&mut self.flight, None);
        replace(&mut self.compare, None);
        replace(&mut self.view, None);
        replace(&mut self.profile, None);
    }

    /// Scripted runs: steps the flight until `done` holds of its latest
    /// snapshot; a warning when it cannot (no flight, paused, failed, or
    /// ended first). `what` names the wait in the warning.
    pub fn fly_until(&mut self, what: &str, done: impl Fn(&FlightSnapshot) -> bool) -> Option<String> {
        loop {
            if !self.settle() {
                return Some(format!("{what}: {TIMED_OUT}"));
            }
            let Some(f) = &self.app.fly else {
                return Some(format!("{what}: no flight (p starts one)"));
            };
            if let Some(m) = &f.failed {
                return Some(format!("{what}: the flight failed: {m}"));
            }
            match f.snap.as_deref() {
                Some(s) if done(s) => return None,
                Some(s) if s.end.is_some() => {
                    return Some(format!("{what}: the flight ended first, at {:.2} h", s.t_h));
                }
                _ => {}
            }
            if f.live {
                // Only the vehicle's fixes move a live flight: wait for them.
                let left = self.deadline.map(|d| d.saturating_duration_since(Instant::now()));
                match self.recv_timeout(left.unwrap_or(LIVE_WAIT)) {
                    Recv::Got => continue,
                    Recv::Timeout => return Some(format!("{what}: {TIMED_OUT}")),
                    Recv::Closed => return Some(format!("{what}: the console's channel closed")),
                }
            }
            if f.paused {
                return Some(format!("{what}: the flight is paused (p resumes it)"));
            }
            match &self.flight {
                Some(h) if !h.gate.finished() => h.gate.with(|g| g.grant += 1),
                _ => return Some(format!("{what}: the flight's worker has stopped")),
            }
        }
    }
}

impl Drop for Runtime {
    fn drop(&mut self) {
        self.shutdown();
    }
}
