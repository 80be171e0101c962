//! A lesson on the terminal: the console above, the lesson pane below it
//! with the step's text and whether its claims held; `n` / `N` the next
//! and previous step, the run paced for watching (the lesson's `rate`,
//! `[` / `]` change it, `space` pauses).

use std::cell::RefCell;

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Borders, Paragraph, Widget, Wrap};

use super::Lesson;
use super::check::{act, console, reach_state};
use super::claim::Before;
use crate::app::config::Config;
use crate::app::keys::Key;
use crate::tui::{self, Runtime};
use crate::ui::Theme;

/// Where a watched lesson is.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    pub step: usize,
    pub before: Before,
    /// Why the step's state could not be reached, if it could not.
    pub problem: Option<String>,
    /// Whether the step's `do` items have run (once the run has reached
    /// the step's iteration).
    pub acted: bool,
}

/// What a claim line says as the run goes.
pub fn claim_lines(lesson: &Lesson, p: &Progress, rt: &Runtime) -> Vec<String> {
    let step = &lesson.steps[p.step];
    if let Some(m) = &p.problem {
        return vec![format!("step not reached: {m}")];
    }
    let app = &rt.app;
    let waiting = step
        .iteration
        .filter(|&n| !p.acted && app.running() && app.run.iteration < n);
    step.claims
        .iter()
        .map(|c| match waiting {
            Some(n) => format!(
                "... {}: at iteration {n} (now {}{})",
                c.describe(),
                app.run.iteration,
                if app.paused { ", paused: space runs" } else { "" }
            ),
            None => {
                let v = c.check(app, &p.before);
                format!(
                    "{} {}: {}",
                    if v.held { "held:" } else { "does not hold:" },
                    c.describe(),
                    v.text
                )
            }
        })
        .collect()
}

/// The rows the console needs below which it says the terminal is too small.
const CONSOLE_ROWS: u16 = 20;

/// The lesson pane's rows for a screen of `height` rows: a third of it
/// (6 to 14 rows), less where the console would lose its 20, at least 3.
pub fn pane_height(height: u16) -> u16 {
    (height / 3)
        .clamp(6, 14)
        .min(height.saturating_sub(CONSOLE_ROWS))
        .max(3)
        .min(height)
}

/// A step's text as paragraphs: the file's line breaks inside a paragraph
/// become spaces (the pane wraps to its width); blank lines stay.
pub fn paragraphs(text: &str) -> Vec<String> {
    text.split("\n\n")
        .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
        .filter(|p| !p.is_empty())
        .collect()
}

/// Draws the lesson pane in `area`.
pub fn draw_pane(lesson: &Lesson, p: &Progress, rt: &Runtime, area: Rect, buf: &mut Buffer) {
    let step = &lesson.steps[p.step];
    let title = format!(
        " lesson: {} | step {} of {}: {} ",
        lesson.title,
        p.step + 1,
        lesson.steps.len(),
        step.name
    );
    let text: Vec<Line> = paragraphs(&step.text).into_iter().map(Line::from).collect();
    let claims: Vec<Line> = claim_lines(lesson, p, rt)
        .into_iter()
        .map(|c| Line::styled(c, Style::default().add_modifier(Modifier::BOLD)))
        .collect();
    let keys = Line::from(format!(
        "n next step, N previous, [ slower, ] faster ({}), space pause",
        match rt.app.rate_cap() {
            Some(r) => format!("{r} iterations/s"),
            None => "no cap".into(),
        }
    ));
    // The text first where it fits; else the claims and the keys first,
    // the text after them as far as it goes.
    let width = usize::from(area.width.max(1));
    let rows = |ls: &[Line]| ls.iter().map(|l| l.width().div_ceil(width).max(1)).sum::<usize>();
    let room = usize::from(area.height.saturating_sub(1));
    let mut lines = Vec::new();
    if rows(&text) + rows(&claims) < room {
        lines.extend(text);
        lines.extend(claims);
        lines.push(keys);
    } else {
        lines.extend(claims);
        lines.push(keys);
        lines.extend(text);
    }
    Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(Block::default().borders(Borders::TOP).title(title))
        .render(area, buf);
}

/// Enters step `i`: its state, and what its claims compare with.
fn enter(rt: &mut Runtime, lesson: &Lesson, i: usize) -> Progress {
    let before = Before::of(&rt.app);
    let problem = reach_state(rt, &lesson.steps[i], false).err();
    let mut p = Progress {
        step: i,
        before,
        problem,
        acted: false,
    };
    act_when_ready(rt, lesson, &mut p);
    p
}

/// Runs the step's `do` items once the run has reached its iteration (or
/// ended).
pub fn act_when_ready(rt: &mut Runtime, lesson: &Lesson, p: &mut Progress) {
    let step = &lesson.steps[p.step];
    let ready = step
        .iteration
        .is_none_or(|n| rt.app.run.iteration >= n || !rt.app.running());
    if p.acted || p.problem.is_some() || !ready {
        return;
    }
    p.acted = true;
    let mut screens = String::new();
    p.problem = act(rt, step, false, &mut screens).err();
}

/// `wxplan lesson FILE`: the lesson on the terminal.
pub fn run(lesson: &Lesson, mut config: Config, theme: Theme) -> anyhow::Result<()> {
    // Paced for watching: the lesson's rate, from iteration 0, paused.
    config.settings.start_rate = Some(lesson.rate);
    let settings = config.settings.clone();
    let mut rt = console(lesson, config, theme, false)?;
    rt.theme.ascii |= crate::ui::theme::ascii_from_env();
    rt.divert = vec![Key::char('n'), Key::char('N')];
    rt.app.message = Some("paused at iteration 0: space starts the run; n next step, N previous".into());
    // The first step's cursor and hazard need the grid: wait for it (a
    // grid that fails shows its error on the map instead).
    let started = std::time::Instant::now();
    while rt.app.grid.is_none()
        && rt.app.running()
        && started.elapsed() < std::time::Duration::from_secs(60)
        && rt.recv_timeout(std::time::Duration::from_millis(100)) != tui::Recv::Closed
    {}
    let progress = RefCell::new(enter(&mut rt, lesson, 0));
    tui::interactive_with(
        &mut rt,
        &settings,
        |rt| {
            act_when_ready(rt, lesson, &mut progress.borrow_mut());
            for k in std::mem::take(&mut rt.diverted) {
                let cur = progress.borrow().step;
                let next = if k == Key::char('n') {
                    (cur + 1).min(lesson.steps.len() - 1)
                } else {
                    cur.saturating_sub(1)
                };
                if next != cur {
                    *progress.borrow_mut() = enter(rt, lesson, next);
                }
            }
        },
        |rt, area, buf| {
            let h = pane_height(area.height);
            let top = Rect::new(area.x, area.y, area.width, area.height - h);
            let bottom = Rect::new(area.x, area.y + area.height - h, area.width, h);
            crate::ui::draw(&rt.app, &rt.keymap, &rt.theme, top, buf);
            draw_pane(lesson, &progress.borrow(), rt, bottom, buf);
        },
    )
}
