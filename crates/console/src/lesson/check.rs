//! A lesson's steps on a console: reaching each step's state, and
//! `--check`, every step headless with its claims checked.
//!
//! `--check` prints, for each step, what it reached, the best path's
//! numbers and each claim's verdict with its facts, and the screen where
//! the step asks for it. A scripted console is deterministic (the same
//! lesson and seed give the same output), so the output can be quoted
//! (docs/classroom.md is, and a test compares the two).

use std::fmt::Write as _;
use std::time::{Duration, Instant};

use super::claim::{Before, Verdict};
use super::{Do, Lesson, Step, layer_name};
use crate::app::config::Config;
use crate::app::{Action, Command};
use crate::tui::script::{self, Problem};
use crate::tui::{self, Engine, Prepared, Runtime};
use crate::ui::Theme;
use wxplan_core::mission::Mission;

/// How long `--check` may take over a whole lesson when `--timeout` does
/// not say.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(600);

/// A step whose claim did not hold, or that could not be reached.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{origin}: step {number} ({name}): {message}")]
pub struct StepFailed {
    pub origin: String,
    pub number: usize,
    pub name: String,
    pub message: String,
}

/// The console a lesson runs on: its mission, planner seed and screen size.
pub fn console(lesson: &Lesson, config: Config, theme: Theme, scripted: bool) -> anyhow::Result<Runtime> {
    // One line, naming the lesson's field: `lesson mission: file: why`.
    let mission = Mission::load(&lesson.mission).map_err(|e| anyhow::anyhow!("lesson mission: {e}"))?;
    let engine = Engine::for_mission(&mission)?;
    let p = Prepared {
        mission,
        settings: config.settings.clone(),
        config,
        theme,
        seed: lesson.seed,
    };
    Ok(tui::runtime(&p, engine, lesson.size, scripted))
}

/// Puts the console in a step's state: [`reach_state`], then (scripted)
/// its iteration, then [`act`].
pub fn reach(rt: &mut Runtime, step: &Step, scripted: bool, screens: &mut String) -> Result<(), String> {
    reach_state(rt, step, scripted)?;
    if let (Some(n), true) = (step.iteration, scripted) {
        let (_, problem) = script::run_item(rt, &script::Item::WaitIter(n));
        problem_to(problem)?;
    }
    act(rt, step, scripted, screens)
}

fn settle(rt: &mut Runtime, scripted: bool) -> Result<(), String> {
    if scripted && !rt.settle() {
        return Err(format!("timed out at iteration {}", rt.app.run.iteration));
    }
    Ok(())
}

/// A step's layer, cursor and hazard. An error says what could not be
/// reached.
pub fn reach_state(rt: &mut Runtime, step: &Step, scripted: bool) -> Result<(), String> {
    settle(rt, scripted)?;
    if let Some(l) = step.layer {
        for _ in 0..crate::app::Layer::ALL.len() {
            if rt.app.layer == l {
                break;
            }
            rt.dispatch(Action::Command(Command::CycleLayer));
        }
    }
    let cursor_to = |rt: &mut Runtime, (row, col): (usize, usize), what: &str| -> Result<(), String> {
        rt.dispatch(Action::CursorTo { row, col });
        if rt.app.cursor != Some((row, col)) {
            let dims = rt
                .app
                .grid
                .as_ref()
                .map(|g| format!(" (the grid has {} x {} cells)", g.rows, g.cols));
            return Err(format!(
                "{what}: r{row} c{col} is not on the map{}",
                dims.unwrap_or_default()
            ));
        }
        Ok(())
    };
    if let Some(c) = step.cursor {
        cursor_to(rt, c, "cursor")?;
    }
    if let Some((row, col)) = step.hazard {
        cursor_to(rt, (row, col), "hazard")?;
        let idx = rt.app.grid.as_ref().map(|g| row * g.cols + col);
        if idx.is_some_and(|i| !rt.app.hazards.contains(&i)) {
            rt.dispatch(Action::Command(Command::Hazard));
        }
        if !idx.is_some_and(|i| rt.app.hazards.contains(&i)) {
            return Err(format!(
                "hazard: r{row} c{col} refused: {}",
                rt.app.message.clone().unwrap_or_default()
            ));
        }
        settle(rt, scripted)?;
    }
    Ok(())
}

/// A step's `do` items, whose screens go to `screens`. Scripted, each item
/// runs as in a key script; on the terminal the commands and keys run and
/// the waits are left out (the run and the flight go at their own pace).
pub fn act(rt: &mut Runtime, step: &Step, scripted: bool, screens: &mut String) -> Result<(), String> {
    for d in &step.actions {
        match d {
            Do::Command(c) => {
                rt.dispatch(Action::Command(*c));
                settle(rt, scripted)?;
            }
            Do::Script(item) if scripted => {
                let (screen, problem) = script::run_item(rt, item);
                if let Some(s) = screen {
                    screens.push_str("--- screen ---\n");
                    screens.push_str(&s);
                }
                problem_to(problem)?;
            }
            Do::Script(script::Item::Key(k)) => rt.key(*k),
            Do::Script(_) => {}
        }
    }
    settle(rt, scripted)
}

fn problem_to(p: Option<Problem>) -> Result<(), String> {
    match p {
        None => Ok(()),
        Some(Problem::Warn(m) | Problem::Fail(m)) => Err(m),
    }
}

/// The best path, the optimum and the gap, in one line.
pub fn numbers(rt: &Runtime) -> String {
    let app = &rt.app;
    let mut s = String::new();
    match &app.run.best {
        Some(b) => {
            let m = &b.eval.metrics;
            let _ = write!(
                s,
                "best path {:.2} h, {:.1} km, {} cells (iteration {})",
                m.flight_time_h,
                m.distance_km,
                b.path.len(),
                b.iteration
            );
        }
        None => s.push_str("no best path"),
    }
    if let Some(o) = app.optimum_found() {
        let _ = write!(s, "; optimum {:.2} h", o.eval.metrics.flight_time_h);
    }
    if let Some(g) = app.gap_pct() {
        let _ = write!(s, " (gap {g:.1} %)");
    }
    s
}

/// What a step reached, in one line.
fn reached(rt: &Runtime, step: &Step) -> String {
    let app = &rt.app;
    let mut parts = vec![match app.run.total {
        0 => format!("iteration {}", app.run.iteration),
        t => format!("iteration {} of {t}", app.run.iteration),
    }];
    parts.push(format!("{} m", app.altitude_m));
    parts.push(format!("layer {}", layer_name(app.layer)));
    if let Some((r, c)) = step.cursor {
        parts.push(format!("cursor r{r} c{c}"));
    }
    if let (Some(g), false) = (app.grid.as_ref(), app.hazards.is_empty()) {
        let cells: Vec<String> = app
            .hazards
            .iter()
            .map(|&h| {
                let (r, c) = g.rc(h);
                format!("r{r} c{c}")
            })
            .collect();
        parts.push(format!("hazards {}", cells.join(", ")));
    }
    if let Some(s) = app.flight() {
        parts.push(format!("flying: {} steps, {:.2} h", s.steps, s.t_h));
    }
    parts.join(", ")
}

/// The header of `--check`: the lesson, its mission and grid.
fn header(lesson: &Lesson, rt: &Runtime) -> String {
    let m = &rt.app.mission;
    let grid = match rt.app.grid.as_ref() {
        Some(g) => format!("{} x {} cells", g.rows, g.cols),
        None => "no grid".into(),
    };
    format!(
        "lesson: {}\nmission {}: {grid} of {} deg at {} m, {}; seed {}, screens {}x{}\n",
        lesson.title,
        m.name,
        m.grid.resolution_deg,
        m.route.altitude_m,
        rt.app.algorithm.name(),
        lesson.seed,
        lesson.size.0,
        lesson.size.1
    )
}

/// Runs every step of a lesson headless and writes what each reached and
/// claimed to `out`; the first step that could not be reached or whose
/// claim did not hold is the error (every step still prints, up to a step
/// that could not be reached). `origin` names the lesson.
pub fn check(lesson: &Lesson, origin: &str, timeout: Duration, out: &mut String) -> anyhow::Result<()> {
    let mut rt = console(
        lesson,
        Config::default(),
        Theme::named(false, crate::ui::theme::ThemeName::Dark),
        true,
    )?;
    rt.set_deadline(Instant::now().checked_add(timeout));
    let failed = |number: usize, step: &Step, message: String| StepFailed {
        origin: origin.to_string(),
        number,
        name: step.name.clone(),
        message,
    };
    if !rt.settle() {
        rt.shutdown();
        anyhow::bail!("{origin}: timed out before the first step");
    }
    out.push_str(&header(lesson, &rt));
    let mut first_failure: Option<StepFailed> = None;
    for (i, step) in lesson.steps.iter().enumerate() {
        let number = i + 1;
        let before = Before::of(&rt.app);
        let mut screens = String::new();
        let _ = writeln!(out, "\nstep {number} ({})", step.name);
        if let Err(m) = reach(&mut rt, step, true, &mut screens) {
            out.push_str(&screens);
            rt.shutdown();
            let _ = writeln!(out, "  not reached: {m}");
            return Err(first_failure
                .unwrap_or(failed(number, step, format!("not reached: {m}")))
                .into());
        }
        let _ = writeln!(out, "  {}", reached(&rt, step));
        let _ = writeln!(out, "  {}", numbers(&rt));
        for c in &step.claims {
            let Verdict { held, text } = c.check(&rt.app, &before);
            let _ = writeln!(
                out,
                "  {} {}: {text}",
                if held { "held:" } else { "DID NOT HOLD:" },
                c.describe()
            );
            if !held && first_failure.is_none() {
                first_failure = Some(failed(
                    number,
                    step,
                    format!("the claim `{}` did not hold: {text}", c.describe()),
                ));
            }
        }
        out.push_str(&screens);
        if step.screen {
            out.push_str("--- screen ---\n");
            out.push_str(&rt.screen_text());
        }
    }
    rt.shutdown();
    match first_failure {
        Some(f) => Err(f.into()),
        None => Ok(()),
    }
}
