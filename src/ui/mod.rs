//! Pure views: `&App` in, cells of a buffer out.
//!
//! The screen, side by side (72 columns and wider):
//!
//! ```text
//! +-- map pane ------------------+ +-- right column -------------+
//! | layer · cursor · scale       | | metrics                     |
//! |                              | |  algorithm, iteration, seed |
//! |   the grid, north up,        | |  best time, gap, distance,  |
//! |   path ● optimum ○ S D X     | |  risk, C1-C5, drops, optimum|
//! |                              | +-----------------------------+
//! |                              | | inspector (i), if open      |
//! |                              | +-----------------------------+
//! |                              | | best time per iteration     |
//! | legend of the layer          | |  ─── optimum                |
//! +------------------------------+ +-----------------------------+
//!  mission │ altitude │ valid time │ run state (rate cap)
//!  the last message, a failed run's error, or key hints from the binding table
//! ```
//!
//! Narrower than 72 columns the right column goes under the map; below
//! [`MIN_SIZE`] the screen says so and recovers on resize. The help overlay
//! and the comparison table (`c`) cover the panes.

pub mod compare;
pub mod fly;
pub mod map;
pub mod metrics;
pub mod panels;
pub mod theme;

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

pub use map::MapGeom;
use theme::Role;
pub use theme::Theme;

use crate::app::{App, Keymap, Mode};

/// The smallest screen the console draws on (columns, rows).
pub const MIN_SIZE: (u16, u16) = (60, 20);

/// Below this width the right column goes under the map.
pub const SIDE_BY_SIDE_MIN_W: u16 = 72;

const RIGHT_MIN_W: u16 = 36;
const RIGHT_MAX_W: u16 = 72;

/// Where the panes went.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Panes {
    pub map: Rect,
    pub metrics: Rect,
    pub inspector: Rect,
    pub chart: Rect,
    pub status: Rect,
    pub hints: Rect,
}

/// Map pane rows that are not the map: the title and the legend.
const MAP_CHROME_H: u16 = 2;

fn split_right(app: &App, right: Rect, p: &mut Panes) {
    let metrics_h = (metrics::METRICS_LINES + 2).min(right.height);
    p.metrics = Rect::new(right.x, right.y, right.width, metrics_h);
    let rest = Rect::new(right.x, right.y + metrics_h, right.width, right.height - metrics_h);
    let insp_h = panels::INSPECTOR_LINES + 2;
    if app.inspector {
        if rest.height >= insp_h + 5 {
            p.inspector = Rect::new(rest.x, rest.y, rest.width, insp_h);
            p.chart = Rect::new(rest.x, rest.y + insp_h, rest.width, rest.height - insp_h);
        } else {
            p.inspector = rest;
        }
    } else if rest.height >= 4 {
        p.chart = rest;
    }
}

/// The layout for a screen (pure, for views and tests alike).
pub fn layout(app: &App, area: Rect) -> Panes {
    let mut p = Panes::default();
    let main_h = area.height.saturating_sub(2);
    p.status = Rect::new(area.x, area.y + main_h, area.width, 1.min(area.height));
    p.hints = Rect::new(
        area.x,
        area.y + main_h + 1,
        area.width,
        1.min(area.height.saturating_sub(1)),
    );
    let main = Rect::new(area.x, area.y, area.width, main_h);
    let (rows, cols) = app.map_grid().map_or((1, 1), |g| (g.rows, g.cols));
    if area.width >= SIDE_BY_SIDE_MIN_W {
        let avail = Rect::new(0, 0, area.width - RIGHT_MIN_W - 1, main_h.saturating_sub(MAP_CHROME_H));
        let map_w = MapGeom::fit(rows, cols, avail)
            .map_or(avail.width, |g| g.width())
            .max(30);
        let right_w = (area.width.saturating_sub(map_w + 1)).clamp(RIGHT_MIN_W, RIGHT_MAX_W);
        let map_pane_w = area.width - right_w - 1;
        p.map = Rect::new(main.x, main.y, map_pane_w, main.height);
        split_right(
            app,
            Rect::new(main.x + map_pane_w + 1, main.y, right_w, main.height),
            &mut p,
        );
    } else {
        let box_h = if app.inspector {
            panels::INSPECTOR_LINES + 2
        } else {
            metrics::METRICS_LINES + 2
        };
        let below = box_h.min(main.height / 2);
        let map_h = main.height - below;
        p.map = Rect::new(main.x, main.y, main.width, map_h);
        let r = Rect::new(main.x, main.y + map_h, main.width, below);
        if app.inspector {
            p.inspector = r;
        } else {
            p.metrics = r;
        }
    }
    p
}

/// The drawing area of the map inside its pane.
pub fn map_area(pane: Rect) -> Rect {
    Rect::new(pane.x, pane.y + 1, pane.width, pane.height.saturating_sub(MAP_CHROME_H))
}

fn render_map_pane(app: &App, theme: &Theme, pane: Rect, buf: &mut Buffer) -> Option<MapGeom> {
    if pane.height < 3 || pane.width < 4 {
        return None;
    }
    let geom = if app.flying() {
        fly::render_fly_map(app, theme, map_area(pane), buf)
    } else {
        map::render_map(app, theme, map_area(pane), buf)
    };
    let mut title = vec![Span::styled(
        format!(" {} ", app.layer.name()),
        theme.style(Role::Title),
    )];
    if let Some((r, c)) = app.cursor {
        title.push(Span::styled(format!(" cursor r{r} c{c}"), theme.style(Role::Label)));
    }
    if let Some(g) = geom.filter(|g| g.k > 1) {
        title.push(Span::styled(
            format!("  {0}x{0} cells/glyph", g.k),
            theme.style(Role::Dim),
        ));
    }
    if app.map_grid().is_none() {
        title.push(Span::styled("  building the grid", theme.style(Role::Dim)));
    }
    Paragraph::new(Line::from(title)).render(Rect::new(pane.x, pane.y, pane.width, 1), buf);
    // Whole legend items only, as many as fit.
    let mut spans = Vec::new();
    let mut used = 0usize;
    let items = if app.flying() {
        fly::legend(app, theme)
    } else {
        map::legend(app, theme)
    };
    for (text, role) in items {
        let n = text.chars().count() + usize::from(used > 0);
        if used + n > usize::from(pane.width) {
            break;
        }
        if used > 0 {
            spans.push(Span::raw(" "));
        }
        used += n;
        spans.push(Span::styled(text, theme.style(role)));
    }
    Paragraph::new(Line::from(spans)).render(Rect::new(pane.x, pane.y + pane.height - 1, pane.width, 1), buf);
    geom
}

/// Draws the whole screen; returns the map's geometry when a map was drawn.
pub fn draw(app: &App, keymap: &Keymap, theme: &Theme, area: Rect, buf: &mut Buffer) -> Option<MapGeom> {
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        panels::render_too_small(theme, MIN_SIZE, area, buf);
        return None;
    }
    let p = layout(app, area);
    let geom = render_map_pane(app, theme, p.map, buf);
    if !p.metrics.is_empty() {
        if app.flying() {
            fly::render_fly_metrics(app, theme, p.metrics, buf);
        } else {
            metrics::render_metrics(app, theme, p.metrics, buf);
        }
    }
    if !p.inspector.is_empty() {
        panels::render_inspector(app, theme, p.inspector, buf);
    }
    if !p.chart.is_empty() {
        if app.flying() {
            fly::render_fly_log(app, theme, p.chart, buf);
        } else {
            metrics::render_chart(app, theme, p.chart, buf);
        }
    }
    panels::render_status(app, theme, p.status, buf);
    panels::render_message_or_hints(app, keymap, theme, p.hints, buf);
    if app.mode == Mode::Help {
        let main = Rect::new(area.x, area.y, area.width, area.height - 2);
        panels::render_help(keymap, theme, main, buf);
    }
    if app.mode == Mode::Compare {
        let main = Rect::new(area.x, area.y, area.width, area.height - 2);
        compare::render_compare(app, theme, main, buf);
    }
    geom
}

/// The text of a buffer, one line per row, trailing spaces trimmed.
pub fn buffer_text(buf: &Buffer) -> String {
    let area = buf.area;
    let mut out = String::new();
    for y in area.y..area.y + area.height {
        let mut line = String::new();
        for x in area.x..area.x + area.width {
            if let Some(c) = buf.cell((x, y)) {
                line.push_str(c.symbol());
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// Renders a fresh screen of `width` x `height` and returns it.
pub fn render_to_buffer(app: &App, keymap: &Keymap, theme: &Theme, width: u16, height: u16) -> Buffer {
    let area = Rect::new(0, 0, width, height);
    let mut buf = Buffer::empty(area);
    draw(app, keymap, theme, area, &mut buf);
    buf
}
