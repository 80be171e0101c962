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
//! [`MIN_SIZE`] the screen says so and recovers on resize. The comparison
//! table (`c`) covers the panes, the help overlay the whole screen.

pub mod ask;
pub mod compare;
pub mod fly;
pub mod frame;
pub mod link;
pub mod map;
pub mod metrics;
pub mod palette;
pub mod panels;
pub mod profile;
pub mod theme;

use ratatui::buffer::Buffer;
use ratatui::layout::Constraint::{Fill, Length};
use ratatui::layout::{Layout, Rect};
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
    /// Everything above the status line (the overlays cover it).
    pub main: Rect,
    pub map: Rect,
    pub metrics: Rect,
    pub inspector: Rect,
    pub chart: Rect,
    pub status: Rect,
    pub hints: Rect,
}

/// Map pane rows that are not the map: the title and the legend.
const MAP_CHROME_H: u16 = 2;

/// Lines of the metrics pane: the run's, or the flight's in fly mode.
fn metrics_lines(app: &App) -> u16 {
    if app.flying() {
        fly::METRICS_LINES
    } else {
        metrics::METRICS_LINES
    }
}

fn split_right(app: &App, right: Rect, p: &mut Panes) {
    let metrics_h = metrics_lines(app) + 2;
    let insp_h = panels::INSPECTOR_LINES + 2;
    let rest_h = right.height.saturating_sub(metrics_h);
    if app.inspector && rest_h >= insp_h + 5 {
        [p.metrics, p.inspector, p.chart] =
            right.layout(&Layout::vertical([Length(metrics_h), Length(insp_h), Fill(1)]));
    } else if app.inspector {
        [p.metrics, p.inspector] = right.layout(&Layout::vertical([Length(metrics_h), Fill(1)]));
    } else if rest_h >= 4 {
        [p.metrics, p.chart] = right.layout(&Layout::vertical([Length(metrics_h), Fill(1)]));
    } else {
        [p.metrics, _] = right.layout(&Layout::vertical([Length(metrics_h), Fill(1)]));
    }
}

/// The layout for a screen (pure, for views and tests alike).
pub fn layout(app: &App, area: Rect) -> Panes {
    let mut p = Panes::default();
    [p.main, p.status, p.hints] = area.layout(&Layout::vertical([Fill(1), Length(1), Length(1)]));
    let main = p.main;
    let (rows, cols) = app.map_grid().map_or((1, 1), |g| (g.rows, g.cols));
    if area.width >= SIDE_BY_SIDE_MIN_W {
        // The map takes what its grid needs (30 columns at least), the
        // right column the rest, within its bounds.
        let avail = Rect::new(
            0,
            0,
            area.width - RIGHT_MIN_W - 1,
            main.height.saturating_sub(MAP_CHROME_H),
        );
        // A grid scaled up to fill the map leaves the right column a third
        // of the screen (its lines are cut narrower than that).
        let third = Rect {
            width: area.width.saturating_sub(RIGHT_MIN_W.max(area.width / 3) + 1),
            ..avail
        };
        let full = MapGeom::fit(rows, cols, avail);
        let scaled_up = full.is_some_and(|g| g.scaled_up());
        let limit = if scaled_up { third.width } else { avail.width };
        let fit = if scaled_up {
            MapGeom::fit(rows, cols, third).or(full)
        } else {
            full
        };
        // A layer with a short legend (soil, drops) gets the width it
        // needs on one line, where the right column keeps its least width.
        let legend_w = legend_choices(app, &Theme::default())
            .get(1)
            .map_or(0, |c| legend_width(c))
            .min(usize::from(avail.width)) as u16;
        let mut map_w = fit.map_or(avail.width, |g| g.width()).max(30).max(legend_w);
        // And the frame's gutter (latitude labels) where that still leaves
        // the right column its least width.
        let split = |map_w: u16| {
            let right_w = (area.width.saturating_sub(map_w + 1)).clamp(RIGHT_MIN_W, RIGHT_MAX_W);
            let [map, _, right] = main.layout(&Layout::horizontal([Fill(1), Length(1), Length(right_w)]));
            (map, right)
        };
        if let Some(g) = app.map_grid() {
            let with = map_w + frame::gutter_for(g);
            // Only where the frame is then drawn.
            let (pane, _) = split(with);
            let drawing = map_rows(pane, legend_height(app, &Theme::default(), pane))[1];
            if with <= limit && frame::frame(g, drawing).is_some() {
                map_w = with;
            }
        }
        let right;
        (p.map, right) = split(map_w);
        split_right(app, right, &mut p);
    } else {
        let box_h = if app.inspector {
            panels::INSPECTOR_LINES + 2
        } else {
            metrics_lines(app) + 2
        };
        let below;
        [p.map, below] = main.layout(&Layout::vertical([Fill(1), Length(box_h.min(main.height / 2))]));
        if app.inspector {
            p.inspector = below;
        } else {
            p.metrics = below;
        }
    }
    p
}

/// The map pane's rows: title, drawing, legend (`legend_h` rows).
fn map_rows(pane: Rect, legend_h: u16) -> [Rect; 3] {
    pane.layout(&Layout::vertical([Length(1), Fill(1), Length(legend_h)]))
}

/// The legend's items for the view.
fn legend_items(app: &App, theme: &Theme) -> Vec<(String, Role)> {
    if app.flying() {
        fly::legend(app, theme)
    } else {
        map::legend(app, theme)
    }
}

/// The legends of the view, longest first: the full one, then a short one
/// where the layer has it.
fn legend_choices(app: &App, theme: &Theme) -> Vec<Vec<(String, Role)>> {
    let mut v = vec![legend_items(app, theme)];
    if !app.flying()
        && let Some(s) = map::legend_short(app, theme)
    {
        v.push(s);
    }
    v
}

/// Columns a legend takes on one line.
fn legend_width(items: &[(String, Role)]) -> usize {
    items
        .iter()
        .map(|(t, _)| t.chars().count() + 1)
        .sum::<usize>()
        .saturating_sub(1)
}

/// Whether every item of a legend fits in `rows` lines of `width`.
fn legend_fits(items: &[(String, Role)], width: usize, rows: usize) -> bool {
    let (mut lines, mut used) = (1usize, 0usize);
    for (t, _) in items {
        let n = t.chars().count();
        if n > width {
            return false;
        }
        if used > 0 && used + 1 + n > width {
            lines += 1;
            used = n;
        } else {
            used += n + usize::from(used > 0);
        }
    }
    lines <= rows
}

/// The legend's lines for `rows` lines of `width`: the first legend of the
/// view that fits whole, else the full one with what fits.
fn legend_for(app: &App, theme: &Theme, width: usize, rows: usize) -> Vec<Line<'static>> {
    let mut choices = legend_choices(app, theme);
    let pick = choices.iter().position(|c| legend_fits(c, width, rows)).unwrap_or(0);
    let mut lines = legend_lines(choices.swap_remove(pick), theme, width);
    lines.truncate(rows);
    lines
}

/// The legend in lines of at most `width` columns, whole items only: one
/// line when they fit, else two (items that fit neither are left out).
fn legend_lines(items: Vec<(String, Role)>, theme: &Theme, width: usize) -> Vec<Line<'static>> {
    let mut lines: Vec<Line<'static>> = Vec::new();
    let mut spans = Vec::new();
    let mut used = 0usize;
    for (text, role) in items {
        let n = text.chars().count() + usize::from(used > 0);
        if used + n > width {
            if lines.len() == 1 || spans.is_empty() {
                break;
            }
            lines.push(Line::from(std::mem::take(&mut spans)));
            used = 0;
        }
        if used > 0 {
            spans.push(Span::raw(" "));
        }
        used += text.chars().count() + usize::from(used > 0);
        spans.push(Span::styled(text, theme.style(role)));
    }
    if !spans.is_empty() {
        lines.push(Line::from(spans));
    }
    lines
}

/// Rows the legend takes in a map pane: two when its items need them and
/// the map keeps its scale with a row less, else one.
fn legend_height(app: &App, theme: &Theme, pane: Rect) -> u16 {
    let w = usize::from(pane.width);
    if legend_choices(app, theme).iter().any(|c| legend_fits(c, w, 1)) {
        return 1;
    }
    let Some(g) = app.map_grid() else {
        return 2;
    };
    let scale = |h: u16| MapGeom::fit(g.rows, g.cols, map_rows(pane, h)[1]).map(|m| (m.k, m.wide));
    if scale(2) == scale(1) { 2 } else { 1 }
}

/// Grid cells per map glyph along each axis on a `size` screen (1 when
/// no map is drawn), for the cursor's glyph step.
pub fn map_block(app: &App, theme: &Theme, size: (u16, u16)) -> usize {
    let area = Rect::new(0, 0, size.0, size.1);
    if size.0 < MIN_SIZE.0 || size.1 < MIN_SIZE.1 {
        return 1;
    }
    let Some(g) = app.map_grid() else {
        return 1;
    };
    let drawing = map_area(app, theme, layout(app, area).map);
    MapGeom::fit(g.rows, g.cols, drawing).map_or(1, |m| m.k)
}

/// The drawing area of the map inside its pane (inside its frame when the
/// frame is drawn).
pub fn map_area(app: &App, theme: &Theme, pane: Rect) -> Rect {
    let area = map_rows(pane, legend_height(app, theme, pane))[1];
    app.map_grid()
        .and_then(|g| frame::frame(g, area))
        .map_or(area, |f| f.inner)
}

fn render_map_pane(app: &App, theme: &Theme, pane: Rect, buf: &mut Buffer) -> Option<MapGeom> {
    if pane.height < 3 || pane.width < 4 {
        return None;
    }
    let [title_row, drawing, legend_row] = map_rows(pane, legend_height(app, theme, pane));
    let framed = app.map_grid().and_then(|g| frame::frame(g, drawing));
    let inner = framed.map_or(drawing, |f| f.inner);
    let geom = if app.flying() {
        fly::render_fly_map(app, theme, inner, buf)
    } else {
        map::render_map(app, theme, inner, buf)
    };
    if let (Some(_), Some(g), Some(grid)) = (framed, &geom, app.map_grid()) {
        frame::draw(grid, g, theme, buf);
    }
    let mut title = vec![Span::styled(
        format!(" {} ", app.layer.name()),
        theme.style(Role::Title),
    )];
    if let Some(t) = map_time(app) {
        title.push(Span::styled(t, theme.style(Role::Strong)));
    }
    if let Some((r, c)) = app.cursor {
        title.push(Span::styled(format!(" cursor r{r} c{c}"), theme.style(Role::Label)));
        let step = app.cursor_step.cells(app.map_block);
        if app.cursor_step != crate::app::CursorStep::Cell {
            title.push(Span::styled(format!(" step {step}"), theme.style(Role::Label)));
        }
    }
    if let Some(g) = geom.filter(|g| g.k > 1) {
        title.push(Span::styled(
            format!("  {0}x{0} cells/glyph", g.k),
            theme.style(Role::Dim),
        ));
    }
    if app.map_grid().is_none() {
        let what = match app.run.state {
            crate::app::RunState::Failed(_) => "  no grid: see the error below",
            _ => "  building the grid",
        };
        title.push(Span::styled(what, theme.style(Role::Dim)));
    }
    Paragraph::new(fit_line(Line::from(title), usize::from(title_row.width), theme)).render(title_row, buf);
    // Whole legend items only, on one line or two.
    let lines = legend_for(app, theme, usize::from(pane.width), usize::from(legend_row.height));
    Paragraph::new(lines).render(legend_row, buf);
    geom
}

/// Which product the map shows, for a 4D plan: ` 05-27 09:00Z +3h` (its
/// valid time and hours after take-off); `None` for a frozen plan and in
/// flight.
pub(crate) fn map_time(app: &App) -> Option<String> {
    if app.flying() {
        return None;
    }
    let products = app.plan_products();
    if products.len() < 2 {
        return None;
    }
    let (product, hours) = match &app.time_view {
        Some(v) => (v.product, v.hours),
        None => products[0],
    };
    let when = app.valid_times.get(product).map(|t| crate::app::text::utc_short(*t))?;
    Some(format!(" {when} {hours:+.0}h"))
}

/// Draws the whole screen; returns the map's geometry when a map was drawn.
pub fn draw(app: &App, keymap: &Keymap, theme: &Theme, area: Rect, buf: &mut Buffer) -> Option<MapGeom> {
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        panels::render_too_small(theme, MIN_SIZE, area, buf);
        return None;
    }
    let mut p = layout(app, area);
    let geom = render_map_pane(app, theme, p.map, buf);
    if let Some(g) = &geom {
        link::draw_vehicle(app, theme, g, buf);
    }
    p.chart = link::render_pane(app, theme, p.chart, buf);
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
        } else if app.profile.is_some() {
            profile::render_profile(app, theme, p.chart, buf);
        } else {
            metrics::render_chart(app, theme, p.chart, buf);
        }
    }
    let (status, link_status) = link::split_status(app, p.status);
    panels::render_status(app, theme, status, buf);
    link::render_status(app, theme, link_status, buf);
    panels::render_message_or_hints(app, keymap, theme, p.hints, buf);
    match app.mode {
        // The help may take the status rows too (at 80x24 it needs them).
        Mode::Help => panels::render_help(keymap, theme, area, buf),
        Mode::Compare => compare::render_compare(app, theme, p.main, buf),
        Mode::Confirm => link::render_prompt(app, theme, p.main, buf),
        Mode::ConfirmQuit => panels::render_confirm_quit(app, theme, p.main, buf),
        Mode::Ask => ask::render_ask(app, theme, p.main, buf),
        Mode::Normal => {}
    }
    geom
}

/// The grid cell (row, col) the map shows at terminal cell (x, y) of a
/// screen of `area`, if it shows one there: the main view only (an overlay
/// covers the map). The screen is drawn into a scratch buffer, so the cell
/// is the one drawn there whatever the layout; in a block of k x k cells,
/// its middle one.
pub fn cell_at(app: &App, keymap: &Keymap, theme: &Theme, area: Rect, x: u16, y: u16) -> Option<(usize, usize)> {
    if app.mode != Mode::Normal {
        return None;
    }
    let mut buf = Buffer::empty(area);
    let geom = draw(app, keymap, theme, area, &mut buf)?;
    let (bx, by) = geom.block_at(x, y)?;
    let mid = (geom.k - 1) / 2;
    let col = (bx * geom.k + mid).min(geom.cols.checked_sub(1)?);
    let north = (by * geom.k + mid).min(geom.rows.checked_sub(1)?);
    Some((geom.rows - 1 - north, col))
}

/// A `w` x `h` box centred in `area` (clipped to it); an odd cell left
/// over goes to the right and below.
pub fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let (w, h) = (w.min(area.width), h.min(area.height));
    let [_, col, _] = area.layout(&Layout::horizontal([Length((area.width - w) / 2), Length(w), Fill(1)]));
    let [_, cell, _] = col.layout(&Layout::vertical([Length((area.height - h) / 2), Length(h), Fill(1)]));
    cell
}

/// A bearing as operators read it: whole degrees clockwise from true
/// north, three digits (`045°`; in ASCII `045deg`), 359.6 read as `000`.
pub fn bearing(deg: f64, theme: &Theme) -> String {
    let unit = if theme.ascii { "deg" } else { "°" };
    if !deg.is_finite() {
        return format!("---{unit}");
    }
    let d = (deg.rem_euclid(360.0).round() as u32) % 360;
    format!("{d:03}{unit}")
}

/// Where a wind of east and north components (`u`, `v`) blows from,
/// in degrees clockwise from true north (a westerly, `u` > 0, is 270).
pub fn wind_from_deg(u: f64, v: f64) -> f64 {
    (-u).atan2(-v).to_degrees().rem_euclid(360.0)
}

/// A wind as operators read it: the bearing it blows from and its speed
/// (`270° 12.3 m/s`), or `calm` under 0.05 m/s.
pub fn wind_text(u: f64, v: f64, theme: &Theme) -> String {
    let speed = u.hypot(v);
    if !speed.is_finite() {
        return "n/a".into();
    }
    if speed < 0.05 {
        return "calm".into();
    }
    format!("{} {speed:.1} m/s", bearing(wind_from_deg(u, v), theme))
}

/// `line` cut to `width` columns, its last character `…` when cut.
/// In ASCII the ellipsis is `~`.
pub fn fit_line(line: Line<'static>, width: usize, theme: &Theme) -> Line<'static> {
    if line.width() <= width {
        return line;
    }
    let style = line.style;
    let mut spans: Vec<Span<'static>> = Vec::new();
    let mut room = width.saturating_sub(1);
    for sp in line.spans {
        if room == 0 {
            break;
        }
        let n = sp.content.chars().count();
        if n <= room {
            room -= n;
            spans.push(sp);
        } else {
            let cut: String = sp.content.chars().take(room).collect();
            spans.push(Span::styled(cut, sp.style));
            room = 0;
        }
    }
    if width > 0 {
        let st = spans.last().map(|s| s.style).unwrap_or_default();
        spans.push(Span::styled(if theme.ascii { "~" } else { "…" }, st));
    }
    Line::from(spans).style(style)
}

/// Every line cut to `width` with [`fit_line`].
pub fn fit_lines(lines: Vec<Line<'static>>, width: u16, theme: &Theme) -> Vec<Line<'static>> {
    lines
        .into_iter()
        .map(|l| fit_line(l, usize::from(width), theme))
        .collect()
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

#[cfg(test)]
mod tests {
    use super::{Theme, bearing, wind_text};

    #[test]
    fn bearings_run_clockwise_from_north_in_three_digits() {
        let t = Theme::default();
        assert_eq!(bearing(0.0, &t), "000°");
        assert_eq!(bearing(45.0, &t), "045°");
        assert_eq!(bearing(317.4, &t), "317°");
        assert_eq!(bearing(359.6, &t), "000°");
        assert_eq!(bearing(-90.0, &t), "270°");
        assert_eq!(bearing(f64::NAN, &t), "---°");
        let a = Theme {
            ascii: true,
            color: false,
            light: false,
        };
        assert_eq!(bearing(7.0, &a), "007deg");
    }

    #[test]
    fn wind_is_the_bearing_it_blows_from_with_its_speed() {
        let t = Theme::default();
        // A westerly (blowing toward the east) comes from 270.
        assert_eq!(wind_text(10.0, 0.0, &t), "270° 10.0 m/s");
        // A northerly (toward the south) comes from 360, read 000.
        assert_eq!(wind_text(0.0, -5.0, &t), "000° 5.0 m/s");
        // Toward the north-east: from the south-west.
        assert_eq!(wind_text(3.0, 3.0, &t), "225° 4.2 m/s");
        assert_eq!(wind_text(0.0, 0.01, &t), "calm");
    }
}
