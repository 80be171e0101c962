//! What goes into the reducer and what comes out of it: the planner's
//! snapshots, the [`Action`]s of keys and workers, and the [`Effect`]s the
//! runtime carries out.

use super::*;

/// The planner's state after some iteration, as the worker publishes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub run_id: u64,
    pub iteration: usize,
    pub total: usize,
    pub best: Option<Found>,
    /// Best flight time (h) after each iteration, NaN while none.
    pub history: Vec<f64>,
    pub fates: Fates,
    pub distinct: usize,
    /// Soil per cell (see [`soil::Soil`]).
    pub soil: Option<soil::Soil>,
    /// How many of this iteration's drops (ants) passed each cell (see
    /// [`soil::Drops`]; graded on the worker, off the UI thread).
    pub drops: Option<soil::Drops>,
    /// Measured iterations per second; `None` when runs are scripted.
    pub ips: Option<f64>,
}

/// A run for the runtime to start (replacing the current one).
#[derive(Debug, Clone, PartialEq)]
pub struct RunRequest {
    pub run_id: u64,
    pub product: usize,
    pub altitude_m: f64,
    pub hazards: Vec<usize>,
    pub algorithm: Algorithm,
    pub seed: u64,
    pub paused: bool,
    /// Iterations-per-second cap, `None` for none.
    pub rate: Option<f64>,
    /// Initial soil, the baseline of the soil layer.
    pub soil_init: f64,
}

impl RunRequest {
    pub fn grid_key(&self) -> GridKey {
        GridKey::new(self.product, self.altitude_m, self.hazards.iter().copied())
    }
}

/// What the reducer asks the runtime to do.
#[derive(Debug, Clone)]
pub enum Effect {
    /// Cancel the current run and start this one.
    StartRun(RunRequest),
    SetPaused(bool),
    /// One more iteration while paused.
    Step,
    SetRate(Option<f64>),
    /// Compute the exact optimum of this grid (for the gap and its path).
    StartOptimum {
        key: GridKey,
        grid: Arc<PlanningGrid>,
    },
    /// Compare every algorithm on this grid (the `c` table).
    StartCompare {
        key: GridKey,
        grid: Arc<PlanningGrid>,
        runs: usize,
    },
    /// Write the current screen as text to a file (`e`): the session's
    /// next name, refused as [`ExportError::Exists`] where that file is there.
    Export,
    /// Write the screen over this file (`y` to the overwrite question).
    ExportOver(PathBuf),
    /// Write the plan in force in every export format (`w`).
    WritePlan,
    /// Cancel the current flight (if any) and start this one.
    StartFlight(FlightRequest),
    /// Pass a command to the current flight.
    Flight {
        run_id: u64,
        cmd: FlyCmd,
    },
    /// Cancel the current flight.
    StopFlight,
    /// Build the grid of the product the map shows (`t` / `T`).
    LoadView(GridKey),
    /// Build the grids of the profile's levels (`V`).
    LoadProfile(Vec<GridKey>),
    /// The vehicle link's (src/app/link.rs).
    Link(link::LinkEffect),
    Quit,
}

/// Why `e` wrote no file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExportError {
    #[error("{}: {message}", path.display())]
    Write { path: PathBuf, message: String },
    #[error("{}: too many exports already", dir.display())]
    Full { dir: PathBuf },
    /// The file is there already: the app asks before overwriting it.
    #[error("{} exists", .0.display())]
    Exists(PathBuf),
}

/// Everything that can happen to the app.
#[derive(Debug, Clone)]
pub enum Action {
    Command(Command),
    CloseHelp,
    /// Quit without asking (`ctrl+c`, or `y` to the quit question).
    QuitNow,
    /// "No" to the quit question.
    StayOpen,
    /// The answer to the open question (`app::ask`).
    Answer(bool),
    /// A click on the map (`mouse = true`): the cursor to grid cell (row, col).
    CursorTo {
        row: usize,
        col: usize,
    },
    /// The grid of a run is built.
    GridReady {
        run_id: u64,
        grid: Arc<PlanningGrid>,
    },
    Progress(Box<Snapshot>),
    Finished {
        run_id: u64,
        outcome: Box<Outcome>,
    },
    Failed {
        run_id: u64,
        message: String,
    },
    OptimumDone {
        key: GridKey,
        outcome: Box<Outcome>,
    },
    OptimumFailed {
        key: GridKey,
        message: String,
    },
    /// The grid of the product the map shows (`t` / `T`), or why none.
    ViewReady {
        key: GridKey,
        grid: Result<Arc<PlanningGrid>, String>,
    },
    /// The grids of the profile's levels, or why none.
    ProfileReady {
        keys: Vec<GridKey>,
        grids: Result<Vec<Arc<PlanningGrid>>, String>,
    },
    /// The comparison of a grid: runs done, the table, or why it failed.
    CompareProgress {
        key: GridKey,
        done: usize,
        total: usize,
    },
    CompareDone {
        key: GridKey,
        report: Box<wxplan_core::compare::CompareReport>,
    },
    CompareFailed {
        key: GridKey,
        message: String,
    },
    Exported(Result<PathBuf, ExportError>),
    /// What `w` wrote: the paths, or why nothing (one line).
    PlanWritten(Result<Vec<PathBuf>, String>),
    /// The flight worker's latest state.
    FlightProgress(Box<FlightSnapshot>),
    /// The flight could not take off, or its worker panicked.
    FlightFailed {
        run_id: u64,
        message: String,
    },
    /// The flight worker refused a command (one line for the status bar).
    FlightNotice {
        run_id: u64,
        message: String,
    },
    /// From the vehicle link (src/app/link.rs).
    Link(link::LinkAction),
    /// A signal or the runtime asks to stop.
    Stop(String),
}

impl From<KeyAction> for Action {
    fn from(k: KeyAction) -> Action {
        match k {
            KeyAction::Command(c) => Action::Command(c),
            KeyAction::CloseHelp => Action::CloseHelp,
            KeyAction::Confirm(yes) => Action::Link(link::LinkAction::Confirm(yes)),
            KeyAction::QuitNow => Action::QuitNow,
            KeyAction::StayOpen => Action::StayOpen,
            KeyAction::Answer(yes) => Action::Answer(yes),
        }
    }
}
