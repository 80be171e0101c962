//! The comparison overlay (`c`): the paper's Table 2 on the current grid.
//!
//! ```text
//! +-- compare: 5 runs per algorithm (c or esc closes) ----------+
//! | algorithm   ok   time h          gap %          risk     km  |
//! | iiwd        5/5  13.497 ± 0.002  0.02 ± 0.01    0.15  2512   |
//! | ...                                                          |
//! | optimum: 13.494 h, 2511.3 km, risk 0.15 (proven)             |
//! +--------------------------------------------------------------+
//! ```
//!
//! Means and standard deviations over the runs; no wall times (the screen
//! stays free of clocks). Wider screens get the full table of
//! `wxplan compare` (with the average speed and deviations of every column).

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget};

use super::theme::{Role, Theme};
use crate::app::App;
use crate::app::compare::CompareState;
use wxplan_core::compare::{self, CompareReport, Stat, mean_sd};

/// Width of the full table's lines without wall times.
const FULL_W: u16 = 101;

fn compact_lines(r: &CompareReport, ascii: bool) -> Vec<String> {
    let pm = |s: String| if ascii { s.replace('±', "+-") } else { s };
    let mean = |s: &Stat, prec: usize| s.mean.map_or("-".to_string(), |m| format!("{m:.prec$}"));
    let mut lines = vec![format!(
        "{:<11} {:>5} {:>16} {:>14} {:>6} {:>6}",
        "algorithm", "ok", "time h", "gap %", "risk", "km"
    )];
    for a in &r.algorithms {
        lines.push(format!(
            "{:<11} {:>5} {:>16} {:>14} {:>6} {:>6}",
            a.algorithm,
            format!("{}/{}", a.feasible_runs, r.runs),
            pm(mean_sd(&a.flight_time_h, 3, 1.0)),
            pm(mean_sd(&a.gap_to_optimum, 2, 100.0)),
            mean(&a.risk_degree, 2),
            mean(&a.distance_km, 0),
        ));
    }
    lines
}

/// The overlay's lines for the current comparison.
pub fn compare_lines(app: &App, theme: &Theme, width: u16) -> Vec<Line<'static>> {
    match &app.compare.state {
        CompareState::Idle => vec![Line::from(Span::styled("no comparison yet", theme.style(Role::Dim)))],
        CompareState::Computing { done, total } => vec![Line::from(Span::styled(
            if *total == 0 {
                "starting the runs ...".to_string()
            } else {
                format!("computing: {done} of {total} runs done")
            },
            theme.style(Role::Warn),
        ))],
        CompareState::Failed(m) => vec![Line::from(Span::styled(
            format!("the comparison failed: {m}"),
            theme.style(Role::Bad),
        ))],
        CompareState::Done(r) => {
            let rows = if width >= FULL_W + 2 {
                compare::table_lines(r, false, theme.ascii)
            } else {
                compact_lines(r, theme.ascii)
            };
            let mut lines: Vec<Line<'static>> = rows
                .into_iter()
                .enumerate()
                .map(|(i, l)| {
                    let role = if i == 0 { Role::Label } else { Role::Strong };
                    Line::from(Span::styled(l, theme.style(role)))
                })
                .collect();
            lines.push(Line::from(""));
            // "optimum: ...; gap = ..." on two lines, to fit 80 columns.
            for part in compare::optimum_line(r).split("; ") {
                lines.push(Line::from(Span::styled(part.to_string(), theme.style(Role::Dim))));
            }
            lines
        }
    }
}

/// Draws the overlay centred in `area`.
pub fn render_compare(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    if area.width < 4 || area.height < 3 {
        return;
    }
    let lines = compare_lines(app, theme, area.width);
    let title = format!(
        " compare: {} runs per algorithm, mean {} sd (c or esc closes) ",
        crate::app::compare::COMPARE_RUNS,
        if theme.ascii { "+-" } else { "±" }
    );
    let body_w = lines.iter().map(|l| l.width()).max().unwrap_or(0) as u16;
    let w = (body_w.max(title.chars().count() as u16) + 2).min(area.width);
    let h = (lines.len() as u16 + 2).min(area.height);
    let popup = super::centered(area, w, h);
    Clear.render(popup, buf);
    let block = theme.block(title, Role::Strong);
    let inner = block.inner(popup);
    block.render(popup, buf);
    Paragraph::new(lines).render(inner, buf);
}
