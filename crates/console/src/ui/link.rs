//! The vehicle link's views (pure functions of the app): the real vehicle
//! and its track on the map, the link pane, the link's end of the status
//! line and the upload prompt.

use ratatui::buffer::Buffer;
use ratatui::layout::Constraint::{Fill, Length};
use ratatui::layout::{Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget};

use super::map::MapGeom;
use super::theme::{Role, Theme};
use crate::app::App;
use crate::app::link::{LinkView, UploadPhase};
use wxplan_core::grid::vehicle::{Placement, angle_between_deg};
use wxplan_link::Connection;

/// Lines of the link pane, borders excluded.
pub const LINK_LINES: u16 = 6;

/// Draws the vehicle's track and the vehicle over a drawn map; after the
/// heartbeat timeout both are dimmed and the vehicle has a `?` beside it.
pub fn draw_vehicle(app: &App, theme: &Theme, geom: &MapGeom, buf: &mut Buffer) {
    let (Some(l), Some(grid)) = (&app.link, app.map_grid()) else {
        return;
    };
    let Some(s) = l.state() else {
        return;
    };
    let (vehicle, track) = theme.vehicle_glyphs();
    let stale = l.stale();
    let live_role = if stale { Role::Dim } else { Role::Strong };
    let put = |buf: &mut Buffer, cell: usize, glyph: &str, role: Role| {
        let (r, c) = grid.rc(cell);
        let (x, y) = geom.screen_pos(r, c);
        if let Some(b) = buf.cell_mut((x, y)) {
            // Stale: dimmed whatever the map drew there (no bold kept).
            let base = if stale { Style::reset() } else { Style::new() };
            b.set_symbol(glyph).set_style(base.patch(theme.style(role)));
        }
        (x, y)
    };
    // In a live flight the flight's own track (●flown) is the vehicle's:
    // the link's would only cover it.
    let live = app.fly.as_ref().is_some_and(|f| f.live);
    for &(lat, lon) in s.track.iter().filter(|_| !live) {
        if let Some(cell) = grid.nearest_cell(lat, lon) {
            put(buf, cell, track, live_role);
        }
    }
    if let Some(Placement::OnMap { cell }) = app.vehicle_placement() {
        let (x, y) = put(buf, cell, vehicle, live_role);
        if stale {
            // Beside it, inside the map: to the right, else to the left.
            let right = x + 1 < geom.x0 + geom.draw_w;
            let mx = if right { x + 1 } else { x.saturating_sub(1) };
            if let Some(b) = buf.cell_mut((mx, y)) {
                b.set_symbol(Theme::STALE_MARK).set_style(theme.style(Role::Bad));
            }
        }
    }
}

/// Eight compass words.
fn compass(deg: f64) -> &'static str {
    const W: [&str; 8] = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];
    W.iter()
        .enumerate()
        .min_by(|a, b| angle_between_deg(deg, a.0 as f64 * 45.0).total_cmp(&angle_between_deg(deg, b.0 as f64 * 45.0)))
        .map_or("N", |(_, w)| w)
}

fn connection_words(l: &LinkView) -> (String, Role) {
    let s = l.state();
    match (l.connection(), s.and_then(|s| s.vehicle.as_ref())) {
        (Connection::Connected, Some(v)) => (format!("connected, system {}", v.system_id), Role::Good),
        (Connection::Connected, None) => ("connected".into(), Role::Good),
        (Connection::Lost, Some(v)) => (
            format!("{} (system {}, no heartbeat)", lost_words(l), v.system_id),
            Role::Bad,
        ),
        (Connection::Lost, None) => (lost_words(l), Role::Bad),
        (Connection::Waiting, _) if s.is_some_and(|s| s.closed) => ("closed".into(), Role::Bad),
        (Connection::Waiting, _) => ("waiting for a heartbeat".into(), Role::Warn),
    }
}

/// `LOST 14 s`: how long without a heartbeat, counting on.
fn lost_words(l: &LinkView) -> String {
    match l.lost_for_s() {
        Some(a) => format!("LOST {a:.0} s"),
        None => "LOST".into(),
    }
}

fn age(s: Option<f64>) -> String {
    s.map_or("-".into(), |a| format!("{a:.1} s"))
}

/// The link pane's lines.
pub fn pane_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let Some(l) = &app.link else {
        return vec![];
    };
    let label = |t: &str| Span::styled(format!("{t:<9}"), theme.style(Role::Label));
    let (words, role) = connection_words(l);
    let mut lines = vec![Line::from(vec![label("link"), Span::styled(words, theme.style(role))])];
    let snap = l.snap.as_ref();
    let s = snap.map(|s| &s.state);
    let mode = s
        .and_then(|s| s.vehicle.as_ref())
        .map(|v| {
            format!(
                "{} {}, {}, {}",
                v.autopilot.name(),
                v.kind,
                v.mode,
                if v.armed { "armed" } else { "disarmed" }
            )
        })
        .unwrap_or_else(|| l.addr.clone());
    lines.push(Line::from(vec![label("vehicle"), Span::raw(mode)]));
    lines.push(Line::from(vec![
        label("last msg"),
        Span::raw(age(snap.and_then(|s| s.message_age_s))),
        Span::styled("  heartbeat ", theme.style(Role::Label)),
        Span::raw(age(snap.and_then(|s| s.heartbeat_age_s))),
    ]));
    let pos = position_span(app, l, theme);
    lines.push(Line::from(vec![label("position"), pos]));
    let togo = match app.vehicle_to_go() {
        // From a stale position: how far from there, no time.
        Some(t) if l.stale() => Span::styled(
            format!("{:.0} km from the last fix (stale, no ETA)", t.km),
            theme.style(Role::Dim),
        ),
        Some(t) => Span::raw(format!(
            "{:.0} km, {:.2} h on the plan in force{}",
            t.km,
            t.hours,
            if t.off_plan_km > 50.0 {
                format!(" ({:.0} km off it)", t.off_plan_km)
            } else {
                String::new()
            }
        )),
        None => Span::styled("-", theme.style(Role::Dim)),
    };
    lines.push(Line::from(vec![label("to go"), togo]));
    let last = upload_span(app, l, theme);
    lines.push(Line::from(vec![label("upload"), last]));
    lines
}

/// The vehicle's last position: where, how high, how fast, and its cell
/// (or how far off the map it is).
fn position_span(app: &App, l: &LinkView, theme: &Theme) -> Span<'static> {
    let s = l.snap.as_ref().map(|s| &s.state);
    match (s.and_then(|s| s.position), app.vehicle_placement()) {
        (None, _) => Span::styled("no position yet", theme.style(Role::Dim)),
        (Some(f), _) if l.stale() => Span::styled(
            format!(
                "{} stale: {:.3},{:.3} {:.0} m, {} old",
                Theme::STALE_MARK,
                f.lat,
                f.lon,
                f.alt_m,
                age(l.snap.as_ref().and_then(|s| s.message_age_s))
            ),
            theme.style(Role::Dim),
        ),
        (Some(f), Some(Placement::OffMap { km, bearing_deg })) => Span::styled(
            format!(
                "{:.3},{:.3} OFF THE MAP ({km:.0} km, map {} {})",
                f.lat,
                f.lon,
                compass(bearing_deg),
                super::bearing(bearing_deg, theme)
            ),
            theme.style(Role::Warn),
        ),
        (Some(f), _) => {
            let cell = match app.vehicle_placement() {
                Some(Placement::OnMap { cell }) => app.map_grid().map(|g| {
                    let (r, c) = g.rc(cell);
                    format!(" r{r} c{c}")
                }),
                _ => None,
            };
            Span::raw(format!(
                "{:.3},{:.3} {:.0} m{} {:.0} km/h{}",
                f.lat,
                f.lon,
                f.alt_m,
                f.heading_deg
                    .map_or(String::new(), |h| format!(" hdg {}", super::bearing(h, theme))),
                f.ground_speed_kmh(),
                cell.unwrap_or_default()
            ))
        }
    }
}

/// The upload's state, or a recent position jump the link refused.
fn upload_span(app: &App, l: &LinkView, theme: &Theme) -> Span<'static> {
    let snap = l.snap.as_ref();
    let jump = snap.and_then(|s| Some((s.state.jump.as_ref()?, s.jump_age_s?)));
    match (&l.upload, jump) {
        (_, Some((j, a))) if a < 10.0 => Span::styled(
            format!("JUMP refused ({:.0} > {:.0} km/h), not used", j.speed_kmh, j.limit_kmh),
            theme.style(Role::Warn),
        ),
        (Some(UploadPhase::Sending { sent, total, .. }), _) => {
            Span::styled(format!("uploading {sent}/{total}"), theme.style(Role::Warn))
        }
        (Some(UploadPhase::Accepted { count, .. }), _) if app.vehicle_plan_is_older() => Span::styled(
            format!("vehicle holds an older plan ({count} items), u to upload"),
            theme.style(Role::Warn),
        ),
        (Some(UploadPhase::Accepted { count, resent }), _) => Span::styled(
            format!(
                "accepted: {count} items{}",
                if *resent > 0 {
                    format!(", {resent} resent")
                } else {
                    String::new()
                }
            ),
            theme.style(Role::Good),
        ),
        (Some(UploadPhase::Failed(e)), _) => Span::styled(format!("failed: {e}"), theme.style(Role::Bad)),
        (None, _) => Span::styled("nothing uploaded (u)", theme.style(Role::Dim)),
    }
}

/// Draws the link pane at the top of `area` when there is a link and room;
/// returns what is left of `area` for the pane below.
pub fn render_pane(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) -> Rect {
    if app.link.is_none() || area.height < LINK_LINES + 2 {
        return area;
    }
    let [pane, rest] = area.layout(&Layout::vertical([Length(LINK_LINES + 2), Fill(1)]));
    let block = theme.block(" vehicle link ".into(), Role::Label);
    let inner = block.inner(pane);
    block.render(pane, buf);
    Paragraph::new(pane_lines(app, theme)).render(inner, buf);
    rest
}

/// The link's few words at the right end of the status line.
pub fn status_words(app: &App) -> Option<(String, Role)> {
    let l = app.link.as_ref()?;
    let s = l.snap.as_ref();
    let sys = s
        .and_then(|s| s.state.vehicle.as_ref())
        .map_or(String::new(), |v| format!(" sys {}", v.system_id));
    let off = matches!(app.vehicle_placement(), Some(Placement::OffMap { .. }));
    Some(match l.connection() {
        Connection::Connected => (
            format!(
                "link{sys} {}{}",
                age(s.and_then(|s| s.message_age_s)),
                if off { " OFF MAP" } else { "" }
            ),
            if off { Role::Warn } else { Role::Good },
        ),
        Connection::Lost => (format!("link{sys} {}", lost_words(l)), Role::Bad),
        Connection::Waiting => ("link waiting".into(), Role::Warn),
    })
}

/// Splits the status row: the console's part, and the link's at the right.
pub fn split_status(app: &App, area: Rect) -> (Rect, Rect) {
    let Some((w, _)) = status_words(app) else {
        return (area, Rect::default());
    };
    let n = (w.chars().count() as u16 + 2).min(area.width / 2);
    let [left, right] = area.layout(&Layout::horizontal([Fill(1), Length(n)]));
    (left, right)
}

pub fn render_status(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    if area.is_empty() {
        return;
    }
    if let Some((w, role)) = status_words(app) {
        Paragraph::new(Line::from(Span::styled(format!(" {w} "), theme.style(role)))).render(area, buf);
    }
}

/// The upload prompt over the panes.
pub fn render_prompt(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let Some(p) = app.link.as_ref().and_then(|l| l.prompt.as_ref()) else {
        return;
    };
    let (Some(first), Some(last)) = (p.waypoints.first(), p.waypoints.last()) else {
        return;
    };
    let sys = app
        .link
        .as_ref()
        .and_then(|l| {
            l.state()?
                .vehicle
                .as_ref()
                .map(|v| format!("system {} ({})", v.system_id, v.autopilot.name()))
        })
        .unwrap_or_else(|| "the vehicle".into());
    let wp = |&(lat, lon, alt): &(f64, f64, f64)| format!("{lat:.4}, {lon:.4}  {alt:.0} m AMSL");
    let items = if p.home_first {
        format!("{} mission items, home first", p.items.len())
    } else {
        format!("{} mission items", p.items.len())
    };
    let lines = [
        Line::from(Span::styled(
            format!("Upload {} waypoints to {sys}?", p.waypoints.len()),
            theme.style(Role::Strong),
        )),
        Line::from(Span::styled(
            format!("the route's waypoints of the plan in force ({items})"),
            theme.style(Role::Label),
        )),
        Line::from(vec![
            Span::styled("first  ", theme.style(Role::Label)),
            Span::raw(wp(first)),
        ]),
        Line::from(vec![
            Span::styled("last   ", theme.style(Role::Label)),
            Span::raw(wp(last)),
        ]),
    ]
    .into_iter()
    .chain(p.checks.iter().map(|c| {
        let role = if c.warn { Role::Warn } else { Role::Label };
        Line::from(vec![
            Span::styled(format!("{:<9} ", c.what), theme.style(Role::Label)),
            Span::styled(c.line.clone(), theme.style(role)),
        ])
    }))
    .chain([
        Line::from(""),
        Line::from(Span::styled(
            "It replaces the vehicle's mission. y / enter: send, any other key: cancel",
            theme.style(Role::Warn),
        )),
    ])
    .collect::<Vec<_>>();
    let w = lines.iter().map(|l| l.width()).max().unwrap_or(40) as u16 + 4;
    let popup = super::centered(area, w, lines.len() as u16 + 2);
    Clear.render(popup, buf);
    let block = theme.block(" upload mission ".into(), Role::Warn);
    let inner = block.inner(popup);
    block.render(popup, buf);
    Paragraph::new(lines).style(Style::new()).render(inner, buf);
}
