//! The console's state and its reducer.
//!
//! One [`App`] state, one [`Action`] enum and one [`update`] that does no I/O:
//! it changes the state and returns [`Effect`]s (start a run, pause it, export
//! the screen, quit) for the runtime to carry out. Keys reach it through the
//! [`Keymap`] built from the binding table; planner results reach it as
//! actions tagged with the run id that asked for them, so results of a run
//! that was replaced are dropped.

mod action;
pub mod ask;
pub mod bindings;
mod command;
pub mod compare;
pub mod config;
pub mod fly;
pub mod keys;
pub mod link;
mod profile;
mod run;
pub mod soil;
#[cfg(test)]
mod tests;
pub mod text;
pub mod theme_name;
mod timeview;
pub mod write_plan;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;

use chrono::{DateTime, Utc};

pub use action::{Action, Effect, ExportError, RunRequest, Snapshot};
pub use bindings::{Command, KeyAction, Keymap, Mode};
pub use fly::{FlightRequest, FlightSnapshot, Fly, FlyCmd, VehicleFix};
pub use profile::Profile;
pub use run::{Optimum, OptimumState, Run, RunReason, RunState};
pub use timeview::TimeView;

use wxplan_core::grid::PlanningGrid;
use wxplan_core::mission::Mission;
use wxplan_core::planner::{Algorithm, Fates, Found, Outcome, Status};
use wxplan_core::weather::SourceInfo;

/// The map's layers, cycled with `l`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    Risk,
    Icing,
    Dor,
    Wind,
    Soil,
    /// How many of the current iteration's drops passed each cell.
    Drops,
}

impl Layer {
    pub const ALL: [Layer; 6] = [
        Layer::Risk,
        Layer::Icing,
        Layer::Dor,
        Layer::Wind,
        Layer::Soil,
        Layer::Drops,
    ];

    pub fn next(self) -> Layer {
        let i = Layer::ALL.iter().position(|l| *l == self).unwrap_or(0);
        Layer::ALL[(i + 1) % Layer::ALL.len()]
    }

    pub fn name(self) -> &'static str {
        match self {
            Layer::Risk => "risk D",
            Layer::Icing => "icing Ic",
            Layer::Dor => "DoR",
            Layer::Wind => "wind",
            Layer::Soil => "IIWD soil",
            Layer::Drops => "drops",
        }
    }
}

/// How far one press of a cursor key moves the cursor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CursorStep {
    /// One grid cell.
    Cell,
    /// One glyph block of the map (several cells when the map is scaled down).
    Glyph,
    /// Ten glyph blocks.
    TenGlyphs,
}

impl CursorStep {
    /// The next step of `tab`.
    pub fn next(self) -> CursorStep {
        match self {
            CursorStep::Cell => CursorStep::Glyph,
            CursorStep::Glyph => CursorStep::TenGlyphs,
            CursorStep::TenGlyphs => CursorStep::Cell,
        }
    }

    /// Cells a press moves, with `block` cells per glyph.
    pub fn cells(self, block: usize) -> usize {
        match self {
            CursorStep::Cell => 1,
            CursorStep::Glyph => block.max(1),
            CursorStep::TenGlyphs => 10 * block.max(1),
        }
    }
}

/// Iterations-per-second caps of `[` / `]`; past the last is no cap.
pub const RATES: [f64; 8] = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0];

/// Lowest and highest flight altitude `+` / `-` reach (m).
pub const ALTITUDE_RANGE_M: (f64, f64) = (500.0, 15000.0);

pub use wxplan_core::world::GridKey;

/// The console's whole state.
#[derive(Debug, Clone)]
pub struct App {
    pub mission: Mission,
    pub valid_times: Vec<DateTime<Utc>>,
    pub product: usize,
    pub altitude_m: f64,
    pub level_step_m: f64,
    pub hazards: BTreeSet<usize>,
    pub algorithm: Algorithm,
    pub seed: u64,
    /// The grid of the current run (or of the last one that built).
    pub grid: Option<Arc<PlanningGrid>>,
    pub run: Run,
    pub optimum: Optimum,
    /// The comparison table of `c`.
    pub compare: compare::CompareTable,
    /// (row, col); row 0 is the southernmost.
    pub cursor: Option<(usize, usize)>,
    pub layer: Layer,
    /// How far the cursor keys move it (`tab` cycles).
    pub cursor_step: CursorStep,
    /// Grid cells per map glyph along each axis, as the runtime last drew
    /// the map (a glyph block is `map_block` x `map_block` cells).
    pub map_block: usize,
    pub show_optimum: bool,
    pub mode: Mode,
    /// The question open in [`Mode::Ask`].
    pub asking: Option<ask::Ask>,
    pub inspector: bool,
    pub paused: bool,
    /// Index into [`RATES`]; `None` is no cap.
    pub rate: Option<usize>,
    /// One line for the status bar, cleared by the next key.
    pub message: Option<String>,
    pub quit: bool,
    next_run_id: u64,
    /// What the weather source says about itself (the status line).
    pub source: Option<SourceInfo>,
    /// The flight of fly mode, `None` while planning.
    pub fly: Option<Fly>,
    /// Index into [`fly::SPEEDS_H_PER_S`].
    pub fly_speed: usize,
    /// Index into [`fly::HAZARD_RADII_KM`].
    pub fly_radius: usize,
    next_flight_id: u64,
    /// The vehicle link, with `--link`.
    pub link: Option<link::LinkView>,
    /// The product the map shows when `t` / `T` chose one (4D plans).
    pub time_view: Option<TimeView>,
    /// The vertical profile pane (`V`), when on.
    pub profile: Option<Profile>,
    /// The world the runs plan in, for the grids a plan on the
    /// time-dependent graph meets along its levels and times (`w`, `u`).
    pub world: Option<write_plan::WorldRef>,
}

impl App {
    /// The app for a mission, and the effect that starts its first run.
    pub fn new(mission: Mission, valid_times: Vec<DateTime<Utc>>, seed: u64, level_step_m: f64) -> (App, Vec<Effect>) {
        let takeoff = mission.route.takeoff;
        let product = valid_times.iter().rposition(|t| *t <= takeoff).unwrap_or(0);
        let altitude_m = mission.route.altitude_m;
        let mut app = App {
            mission,
            valid_times,
            product,
            altitude_m,
            level_step_m,
            hazards: BTreeSet::new(),
            algorithm: Algorithm::Iiwd,
            seed,
            grid: None,
            run: Run::new(0, RunReason::Start, Algorithm::Iiwd, seed),
            optimum: Optimum {
                key: None,
                state: OptimumState::None,
            },
            compare: compare::CompareTable::default(),
            cursor: None,
            layer: Layer::Risk,
            cursor_step: CursorStep::Cell,
            map_block: 1,
            show_optimum: true,
            mode: Mode::Normal,
            asking: None,
            inspector: false,
            paused: false,
            rate: None,
            message: None,
            quit: false,
            next_run_id: 1,
            source: None,
            fly: None,
            fly_speed: fly::DEFAULT_SPEED,
            fly_radius: fly::DEFAULT_RADIUS,
            next_flight_id: 1,
            link: None,
            time_view: None,
            profile: None,
            world: None,
        };
        let effects = app.start_run(RunReason::Start);
        (app, effects)
    }

    pub fn valid_time(&self) -> Option<DateTime<Utc>> {
        self.valid_times.get(self.product).copied()
    }

    /// Hours from the source's reference time to the current product's
    /// valid time (from the first product when the source gives none).
    pub fn lead_hours(&self) -> Option<i64> {
        let base = match self.source.as_ref().and_then(|s| s.reference_time) {
            Some(t) => t,
            None => *self.valid_times.first()?,
        };
        Some((self.valid_time()? - base).num_hours())
    }

    /// Caps the iteration rate at the nearest of `[` / `]`'s rates at or
    /// below `per_second` (the slowest when it is below them all).
    pub fn cap_rate(&mut self, per_second: f64) -> Vec<Effect> {
        let i = RATES.iter().rposition(|&r| r <= per_second).unwrap_or(0);
        self.rate = Some(i);
        vec![Effect::SetRate(self.rate_cap())]
    }

    /// Holds the first run at iteration 0 (`effects` are the ones
    /// [`App::new`] returned): the console starts paused.
    pub fn start_paused(&mut self, effects: &mut [Effect]) {
        for e in effects.iter_mut() {
            if let Effect::StartRun(r) = e {
                r.paused = true;
                self.paused = true;
                self.message = Some("paused at iteration 0: space starts the run, n steps it".into());
            }
        }
    }

    pub fn rate_cap(&self) -> Option<f64> {
        self.rate.map(|i| RATES[i])
    }

    fn rate_message(&self) -> String {
        match self.rate_cap() {
            Some(c) => format!("iterations capped at {c}/s ([ slower, ] faster)"),
            None => "no cap: iterations at full speed".into(),
        }
    }

    /// What makes quitting worth a question (a flight in the air), if
    /// anything does.
    pub fn busy(&self) -> Option<&'static str> {
        match &self.fly {
            Some(f) if !f.ended() => Some("a flight is in the air"),
            _ => None,
        }
    }

    /// The optimum's result, when it is known for the current grid.
    pub fn optimum_found(&self) -> Option<&Found> {
        match (&self.optimum.state, &self.optimum.key, &self.run.grid_key) {
            (OptimumState::Done { best, .. }, Some(k), Some(rk)) if k == rk => best.as_ref(),
            _ => None,
        }
    }

    /// Gap of the best path so far to the optimum (%).
    pub fn gap_pct(&self) -> Option<f64> {
        let best = self.run.best.as_ref()?.eval.metrics.flight_time_h;
        let opt = self.optimum_found()?.eval.metrics.flight_time_h;
        (opt > 0.0).then(|| (best - opt) / opt * 100.0)
    }

    /// What the status line says about the run.
    pub fn run_label(&self) -> String {
        match &self.run.state {
            RunState::Failed(_) => "failed".into(),
            RunState::Done(s) => match s {
                Status::Done | Status::Cancelled if self.run.best.is_some() => "done".into(),
                Status::EffortLimit { .. } => "done (effort limit)".into(),
                _ => "done: no feasible path".into(),
            },
            RunState::Running if self.paused => "paused".into(),
            RunState::Running if self.run.reason.is_replan() => "replanning".into(),
            RunState::Running => "running".into(),
        }
    }

    /// Whether the current run may still do iterations.
    pub fn running(&self) -> bool {
        self.run.state == RunState::Running
    }

    fn grid_dims(&self) -> Option<(usize, usize)> {
        self.map_grid().map(|g| (g.rows, g.cols))
    }

    fn start_run(&mut self, reason: RunReason) -> Vec<Effect> {
        let id = self.next_run_id;
        self.next_run_id += 1;
        self.run = Run::new(id, reason, self.algorithm, self.seed);
        self.paused = false;
        // A new run shows take-off's product again.
        self.time_view = None;
        let mut fx = self.reload_profile();
        fx.insert(
            0,
            Effect::StartRun(RunRequest {
                run_id: id,
                product: self.product,
                altitude_m: self.altitude_m,
                hazards: self.hazards.iter().copied().collect(),
                algorithm: self.algorithm,
                seed: self.seed,
                paused: false,
                rate: self.rate_cap(),
                soil_init: self.mission.iiwd.soil_init,
            }),
        );
        fx
    }

    fn move_cursor(&mut self, drow: i64, dcol: i64) {
        let (Some((rows, cols)), Some((r, c))) = (self.grid_dims(), self.cursor) else {
            return;
        };
        let step = self.cursor_step.cells(self.map_block) as i64;
        let r = (r as i64 + drow * step).clamp(0, rows as i64 - 1) as usize;
        let c = (c as i64 + dcol * step).clamp(0, cols as i64 - 1) as usize;
        self.cursor = Some((r, c));
    }

    /// PageUp / PageDown / Home / End: the cursor to the map's north,
    /// south, west or east edge, keeping the other coordinate.
    fn cursor_to_edge(&mut self, cmd: Command) {
        let (Some((rows, cols)), Some((r, c))) = (self.grid_dims(), self.cursor) else {
            return;
        };
        self.cursor = Some(match cmd {
            Command::CursorNorthEdge => (rows - 1, c),
            Command::CursorSouthEdge => (0, c),
            Command::CursorWestEdge => (r, 0),
            _ => (r, cols - 1),
        });
    }

    fn command(&mut self, cmd: Command) -> Vec<Effect> {
        if let Some(fx) = self.fly_command(cmd) {
            return fx;
        }
        match cmd {
            Command::Quit => self.quit_command(),
            Command::Help => {
                self.mode = Mode::Help;
                vec![]
            }
            Command::Pause => self.toggle_pause(),
            Command::Step => self.step_command(),
            Command::Slower => self.slower(),
            Command::Faster => self.faster(),
            Command::Restart => {
                self.seed = self.seed.wrapping_add(1);
                self.start_run(RunReason::Restart)
            }
            Command::CycleAlgorithm => self.cycle_algorithm(),
            Command::CycleLayer => {
                self.layer = self.layer.next();
                vec![]
            }
            Command::ToggleOptimum => self.toggle_optimum(),
            Command::CursorStep => self.cycle_cursor_step(),
            Command::CursorLeft => {
                self.move_cursor(0, -1);
                vec![]
            }
            Command::CursorRight => {
                self.move_cursor(0, 1);
                vec![]
            }
            Command::CursorUp => {
                self.move_cursor(1, 0);
                vec![]
            }
            Command::CursorDown => {
                self.move_cursor(-1, 0);
                vec![]
            }
            Command::CursorNorthEdge | Command::CursorSouthEdge | Command::CursorWestEdge | Command::CursorEastEdge => {
                self.cursor_to_edge(cmd);
                vec![]
            }
            Command::Inspector => {
                self.inspector = !self.inspector;
                vec![]
            }
            Command::Hazard => self.toggle_hazard(),
            Command::NextForecast | Command::PrevForecast => self.step_forecast(cmd == Command::NextForecast),
            Command::LevelUp | Command::LevelDown => self.step_level(cmd == Command::LevelUp),
            Command::TimeForward | Command::TimeBack => {
                let mut fx = self.step_time(cmd == Command::TimeForward);
                fx.extend(self.reload_profile());
                fx
            }
            Command::Profile => self.toggle_profile(),
            Command::Compare => compare::open(self),
            Command::Export => vec![Effect::Export],
            Command::Upload => self.upload_command(),
            Command::WritePlan => vec![Effect::WritePlan],
            // Handled by `fly_command`.
            Command::Fly
            | Command::LeaveFly
            | Command::TimeSlower
            | Command::TimeFaster
            | Command::SuddenHazard
            | Command::RadiusDown
            | Command::RadiusUp => vec![],
        }
    }

    fn toggle_hazard(&mut self) -> Vec<Effect> {
        let (Some(grid), Some((row, col))) = (self.grid.as_ref(), self.cursor) else {
            self.message = Some("no grid yet".into());
            return vec![];
        };
        let idx = row * grid.cols + col;
        if idx == grid.start || idx == grid.dest {
            self.message = Some("the start and the destination cannot be hazards".into());
            return vec![];
        }
        let on = !self.hazards.remove(&idx);
        if on {
            self.hazards.insert(idx);
        }
        self.start_run(RunReason::Hazard { row, col, on })
    }

    fn accept_snapshot(&mut self, s: Snapshot) {
        if s.run_id != self.run.id || !self.running() {
            return;
        }
        let r = &mut self.run;
        r.iteration = s.iteration;
        r.total = s.total;
        r.best = s.best;
        r.history = s.history;
        r.fates = s.fates;
        r.distinct = s.distinct;
        if s.soil.is_some() {
            r.soil = s.soil;
        }
        if s.drops.is_some() {
            r.drops = s.drops;
        }
        r.ips = s.ips;
    }
}

/// Applies one action to the state; returns what the runtime must do.
pub fn update(app: &mut App, action: Action) -> Vec<Effect> {
    match action {
        Action::Command(cmd) => {
            app.message = None;
            app.command(cmd)
        }
        Action::CloseHelp => {
            app.mode = Mode::Normal;
            vec![]
        }
        Action::QuitNow => {
            app.quit = true;
            vec![Effect::Quit]
        }
        Action::CursorTo { row, col } => {
            if let Some(g) = app.map_grid()
                && row < g.rows
                && col < g.cols
            {
                app.cursor = Some((row, col));
            }
            vec![]
        }
        Action::Answer(yes) => app.answer(yes),
        Action::StayOpen => {
            app.mode = Mode::Normal;
            app.message = Some("not quitting".into());
            vec![]
        }
        Action::GridReady { run_id, grid } => app.grid_ready(run_id, grid),
        Action::Progress(s) => {
            app.accept_snapshot(*s);
            vec![]
        }
        Action::Finished { run_id, outcome } => {
            app.run_finished(run_id, *outcome);
            vec![]
        }
        Action::Failed { run_id, message } => {
            app.run_failed(run_id, message);
            vec![]
        }
        Action::OptimumDone { key, outcome } => {
            if app.optimum.key.as_ref() == Some(&key) {
                app.optimum.state = optimum_state(&outcome);
            }
            vec![]
        }
        Action::ViewReady { key, grid } => {
            app.view_ready(key, grid);
            vec![]
        }
        Action::ProfileReady { keys, grids } => {
            app.profile_ready(keys, grids);
            vec![]
        }
        Action::OptimumFailed { key, message } => {
            if app.optimum.key.as_ref() == Some(&key) {
                app.optimum.state = OptimumState::Failed(message);
            }
            vec![]
        }
        a @ (Action::CompareProgress { .. } | Action::CompareDone { .. } | Action::CompareFailed { .. }) => {
            compare::on_action(app, a);
            vec![]
        }
        Action::Exported(Err(ExportError::Exists(p))) => {
            app.ask(ask::Ask::OverwriteExport(p));
            vec![]
        }
        Action::Exported(r) => {
            app.message = Some(match r {
                Ok(p) => format!("screen written to {}", p.display()),
                Err(e) => format!("export failed: {e}"),
            });
            vec![]
        }
        Action::PlanWritten(r) => {
            app.message = Some(write_plan::message(&r));
            vec![]
        }
        Action::FlightProgress(s) => {
            app.accept_flight(*s);
            vec![]
        }
        Action::FlightFailed { run_id, message } => {
            app.flight_failed(run_id, message);
            vec![]
        }
        Action::FlightNotice { run_id, message } => {
            app.flight_notice(run_id, message);
            vec![]
        }
        Action::Link(a) => app.link_action(a),
        Action::Stop(why) => {
            app.message = Some(why);
            app.quit = true;
            vec![Effect::Quit]
        }
    }
}

fn optimum_state(o: &Outcome) -> OptimumState {
    OptimumState::Done {
        best: o.best.clone(),
        proven: o.proven_optimal,
        lower_bound_h: match o.status {
            Status::EffortLimit { lower_bound_h } => Some(lower_bound_h),
            _ => None,
        },
    }
}
