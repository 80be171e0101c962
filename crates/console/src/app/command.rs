//! The handlers behind [`App::command`](super::App) and [`update`](super::update)
//! that are more than a line: the run's speed and pause, the forecast
//! product and flight level steps, the view toggles, and the planner's
//! results (a grid, a finished or failed run, the optimum).

use std::sync::Arc;

use wxplan_core::grid::PlanningGrid;
use wxplan_core::planner::{Algorithm, Outcome};

use super::{
    ALTITUDE_RANGE_M, App, CursorStep, Effect, GridKey, Mode, OptimumState, RATES, RunReason, RunState, optimum_state,
    text,
};

impl App {
    pub(super) fn quit_command(&mut self) -> Vec<Effect> {
        if let Some(what) = self.busy() {
            self.mode = Mode::ConfirmQuit;
            self.message = Some(format!("{what}: quit? y quits, any other key goes on"));
            return vec![];
        }
        self.quit = true;
        vec![Effect::Quit]
    }

    pub(super) fn toggle_pause(&mut self) -> Vec<Effect> {
        if !self.running() {
            self.message = Some("the run has ended; r restarts it".into());
            return vec![];
        }
        self.paused = !self.paused;
        vec![Effect::SetPaused(self.paused)]
    }

    pub(super) fn step_command(&mut self) -> Vec<Effect> {
        if !self.running() {
            self.message = Some("the run has ended; r restarts it".into());
            vec![]
        } else if !self.paused {
            self.message = Some("n steps while paused; space pauses".into());
            vec![]
        } else {
            vec![Effect::Step]
        }
    }

    pub(super) fn slower(&mut self) -> Vec<Effect> {
        if self.rate == Some(0) {
            self.message = Some(format!("already at the slowest cap, {}/s (] is faster)", RATES[0]));
            return vec![];
        }
        self.rate = match self.rate {
            None => Some(RATES.len() - 1),
            Some(i) => Some(i.saturating_sub(1)),
        };
        self.message = Some(self.rate_message());
        vec![Effect::SetRate(self.rate_cap())]
    }

    pub(super) fn faster(&mut self) -> Vec<Effect> {
        if self.rate.is_none() {
            self.message = Some("already at full speed: no cap ([ sets one)".into());
            return vec![];
        }
        self.rate = match self.rate {
            Some(i) if i + 1 < RATES.len() => Some(i + 1),
            _ => None,
        };
        self.message = Some(self.rate_message());
        vec![Effect::SetRate(self.rate_cap())]
    }

    pub(super) fn cycle_algorithm(&mut self) -> Vec<Effect> {
        let all = Algorithm::ALL;
        let i = all.iter().position(|a| *a == self.algorithm).unwrap_or(0);
        self.algorithm = all[(i + 1) % all.len()];
        self.start_run(RunReason::Algorithm)
    }

    pub(super) fn toggle_optimum(&mut self) -> Vec<Effect> {
        self.show_optimum = !self.show_optimum;
        self.message = Some(if self.show_optimum {
            "optimum's path shown".into()
        } else {
            "optimum's path hidden (o shows it)".into()
        });
        vec![]
    }

    pub(super) fn cycle_cursor_step(&mut self) -> Vec<Effect> {
        self.cursor_step = self.cursor_step.next();
        let k = self.map_block.max(1);
        self.message = Some(match self.cursor_step {
            CursorStep::Cell => "the cursor keys move a cell".into(),
            CursorStep::Glyph => format!("the cursor keys move a glyph ({k}x{k} cells)"),
            CursorStep::TenGlyphs => format!("the cursor keys move ten glyphs ({} cells)", 10 * k),
        });
        vec![]
    }

    /// The next (or previous) forecast product, and a new run on it.
    pub(super) fn step_forecast(&mut self, next: bool) -> Vec<Effect> {
        let last = self.valid_times.len().saturating_sub(1);
        if (next && self.product >= last) || (!next && self.product == 0) {
            let when = self
                .valid_time()
                .map_or_else(String::new, |t| format!("valid {}, ", text::utc(t)));
            self.message = Some(if self.valid_times.len() == 1 {
                format!("the weather source holds one forecast product ({when}1 of 1)")
            } else {
                format!(
                    "this is the {} forecast product ({when}{} of {})",
                    if next { "last" } else { "first" },
                    self.product + 1,
                    self.valid_times.len()
                )
            });
            return vec![];
        }
        self.product = if next { self.product + 1 } else { self.product - 1 };
        self.start_run(RunReason::Forecast)
    }

    /// One flight level up (or down), and a new run on it.
    pub(super) fn step_level(&mut self, up: bool) -> Vec<Effect> {
        let sign = if up { 1.0 } else { -1.0 };
        let alt = self.altitude_m + sign * self.level_step_m;
        let (lo, hi) = ALTITUDE_RANGE_M;
        if !(lo..=hi).contains(&alt) {
            self.message = Some(format!("flight levels go from {lo:.0} to {hi:.0} m"));
            return vec![];
        }
        self.altitude_m = alt;
        self.start_run(RunReason::Level)
    }

    /// The current run's grid: keep the cursor on it, and start the optimum
    /// on it unless it is known (or this run computes it).
    pub(super) fn grid_ready(&mut self, run_id: u64, grid: Arc<PlanningGrid>) -> Vec<Effect> {
        if run_id != self.run.id {
            return vec![];
        }
        let (rows, cols) = (grid.rows, grid.cols);
        self.cursor = Some(match self.cursor {
            Some((r, c)) => (r.min(rows - 1), c.min(cols - 1)),
            None => grid.rc(grid.start),
        });
        let key = GridKey::new(self.product, self.altitude_m, self.hazards.iter().copied());
        self.run.grid_key = Some(key.clone());
        self.grid = Some(grid.clone());
        if self.optimum.key.as_ref() == Some(&key) {
            return vec![];
        }
        self.optimum.key = Some(key.clone());
        if self.run.algorithm == Algorithm::Optimal {
            // This run is the optimum; it lands in `optimum` when it ends.
            self.optimum.state = OptimumState::Computing;
            vec![]
        } else {
            self.optimum.state = OptimumState::Computing;
            vec![Effect::StartOptimum { key, grid }]
        }
    }

    pub(super) fn run_finished(&mut self, run_id: u64, o: Outcome) {
        if run_id != self.run.id || !self.running() {
            return;
        }
        let r = &mut self.run;
        r.state = RunState::Done(o.status);
        r.best = o.best.clone();
        r.iteration = r.iteration.max(o.iterations);
        r.fates = o.last_fates;
        r.variant = (!o.variant.is_empty()).then(|| o.variant.clone());
        r.proven_optimal = o.proven_optimal;
        self.paused = false;
        if r.algorithm == Algorithm::Optimal && self.optimum.key == r.grid_key {
            self.optimum.state = optimum_state(&o);
        }
    }

    pub(super) fn run_failed(&mut self, run_id: u64, message: String) {
        if run_id == self.run.id {
            self.run.state = RunState::Failed(message);
            self.paused = false;
            if self.run.grid_key.is_none() {
                // No grid of its own: the last run's would be stale.
                self.grid = None;
            }
        }
    }
}
