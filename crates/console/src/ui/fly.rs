//! Fly mode's views: the flight on the map (as the paper's Figs. 5 and 13),
//! its numbers in the metrics pane, and its replans and hazards where the
//! convergence chart is while planning.
//!
//! The map draws, over the layer of the product in force, from the top:
//!
//! ```text
//! ✈ the UAV (@)          S D endpoints          X hazard core
//! ⇒ resultant (F)        ▸ repulsion (r)        → attraction (a)
//!     short arrow lines from the UAV, lengths in proportion, while a hazard is sensed
//! ◆ replan point (R)     ● flown track (;)
//! ○ remaining plan (O)   ∘ earlier plans (')    x within a hazard's radius
//! ```
//!
//! Nothing hides a core, however small: a plan made before its hazard was
//! sensed may cross it, and an arrow that meets one goes on past it. The
//! arrows exist only while the UAV senses a hazard and outrank the track
//! (the repulsion often points back along it).
//!
//! (ASCII glyphs in brackets.) Every item has its own glyph, so colour is
//! never the only thing telling them apart.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use super::map::{self, MapGeom};
use super::theme::{Role, Theme};
use crate::app::{App, FlightSnapshot};
use wxplan_core::flight::{End, Mode as FlightMode, Reason};
use wxplan_core::geo::plane::{self, Vec2};
use wxplan_core::grid::{PlanningGrid, haversine_km};

/// Fly mode's map glyphs of one set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlyGlyphs {
    pub uav: &'static str,
    pub track: &'static str,
    pub plan: &'static str,
    pub old_plan: &'static str,
    pub replan: &'static str,
    pub core: &'static str,
    pub ring: &'static str,
    /// Toward E, NE, N, NW, W, SW, S, SE.
    pub attraction: [&'static str; 8],
    pub repulsion: [&'static str; 8],
    pub resultant: [&'static str; 8],
}

pub const UNICODE: FlyGlyphs = FlyGlyphs {
    uav: "✈",
    track: "●",
    plan: "○",
    old_plan: "∘",
    replan: "◆",
    core: "X",
    ring: "x",
    attraction: ["→", "↗", "↑", "↖", "←", "↙", "↓", "↘"],
    repulsion: ["▸", "◥", "▴", "◤", "◂", "◣", "▾", "◢"],
    resultant: ["⇒", "⇗", "⇑", "⇖", "⇐", "⇙", "⇓", "⇘"],
};

/// Not the planning map's glyphs (`*` best path, `o` optimum), nor `~`
/// (the ellipsis).
pub const ASCII: FlyGlyphs = FlyGlyphs {
    uav: "@",
    track: ";",
    plan: "O",
    old_plan: "'",
    replan: "R",
    core: "X",
    ring: "x",
    attraction: ["a"; 8],
    repulsion: ["r"; 8],
    resultant: ["F"; 8],
};

pub fn glyphs(theme: &Theme) -> &'static FlyGlyphs {
    if theme.ascii { &ASCII } else { &UNICODE }
}

/// Longest arrow line on the map, in glyphs.
pub const ARROW_MAX: usize = 4;

/// Where a hazard is, per cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Zone {
    Free,
    Ring,
    Core,
}

/// Per-cell zones of the hazards active at the snapshot's time.
fn zones(s: &FlightSnapshot, grid: &PlanningGrid) -> Vec<Zone> {
    let mut z = vec![Zone::Free; grid.n_cells()];
    for h in s.hazards.iter().filter(|h| h.active(s.t_h)) {
        let (hl, ho) = h.centre(s.t_h);
        // Rows farther than the radius in latitude cannot be inside.
        let dlat = h.radius_km / 111.0 + 1.0;
        for (r, &lat) in grid.lat.iter().enumerate() {
            if (lat - hl).abs() > dlat {
                continue;
            }
            for (c, &lon) in grid.lon.iter().enumerate() {
                let d = haversine_km(lat, lon, hl, ho);
                let i = r * grid.cols + c;
                if d <= h.core_km {
                    z[i] = Zone::Core;
                } else if d <= h.radius_km && z[i] == Zone::Free {
                    z[i] = Zone::Ring;
                }
            }
        }
    }
    z
}

/// The 45-degree sector of a direction (dcol, drow), counter-clockwise from east.
pub fn sector(dx: f64, dy: f64) -> usize {
    map::wind_sector(dx, dy)
}

/// A force in east-north km as a direction on the grid (dcol, drow).
pub fn grid_dir(grid: &PlanningGrid, cell: usize, f: Vec2) -> (f64, f64) {
    let (lat, _) = grid.latlon(cell);
    let dlat = if grid.rows > 1 {
        (grid.lat[1] - grid.lat[0]).abs()
    } else {
        1.0
    };
    let dlon = if grid.cols > 1 {
        (grid.lon[1] - grid.lon[0]).abs()
    } else {
        1.0
    };
    let cell_km = plane::span_km(lat, dlat, dlon);
    (f.x / cell_km.x, f.y / cell_km.y)
}

/// The blocks of an arrow line from the UAV's block: `len` glyphs along
/// (dcol, drow), one block per glyph along the steeper axis.
pub fn arrow_blocks(geom: &MapGeom, from: (usize, usize), dir: (f64, f64), len: usize) -> Vec<(usize, usize)> {
    let m = dir.0.abs().max(dir.1.abs());
    if !(m.is_finite() && m > 0.0) {
        return vec![];
    }
    let (ux, uy) = (dir.0 / m, -dir.1 / m);
    let mut out = Vec::new();
    for t in 1..=len {
        let x = from.0 as f64 + (t as f64 * ux).round();
        let y = from.1 as f64 + (t as f64 * uy).round();
        if x < 0.0 || y < 0.0 || x >= geom.disp_cols as f64 || y >= geom.disp_rows as f64 {
            break;
        }
        out.push((x as usize, y as usize));
    }
    out
}

/// The arrows to draw: (block, glyph, role), attraction first, resultant
/// last (on top where they share a block). An arrow's line skips blocks
/// for which `core` is true (it is drawn past a hazard's core).
pub fn arrows(
    s: &FlightSnapshot,
    grid: &PlanningGrid,
    geom: &MapGeom,
    theme: &Theme,
    core: &dyn Fn((usize, usize)) -> bool,
) -> Vec<((usize, usize), &'static str, Role)> {
    let Some(f) = s.forces else {
        return vec![];
    };
    let g = glyphs(theme);
    let max = [f.attraction, f.repulsion, f.resultant]
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max);
    if !(max.is_finite() && max > 0.0) {
        return vec![];
    }
    let (r, c) = grid.rc(s.cell);
    let from = geom.block_of(r, c);
    let mut out = Vec::new();
    for (v, set, role) in [
        (f.attraction, &g.attraction, Role::Good),
        (f.repulsion, &g.repulsion, Role::Repulsion),
        (f.resultant, &g.resultant, Role::Strong),
    ] {
        let n = v.norm();
        if !(n.is_finite() && n > 0.0) {
            continue;
        }
        let len = ((ARROW_MAX as f64 * n / max).round() as usize).clamp(1, ARROW_MAX);
        let dir = grid_dir(grid, s.cell, v);
        let glyph = set[sector(dir.0, dir.1)];
        let line = arrow_blocks(geom, from, dir, len + ARROW_MAX);
        for b in line.into_iter().filter(|b| !core(*b)).take(len) {
            out.push((b, glyph, role));
        }
    }
    out
}

/// Draws fly mode's map into `area`; returns the geometry it chose.
pub fn render_fly_map(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) -> Option<MapGeom> {
    let grid = app.map_grid()?.as_ref();
    let geom = MapGeom::fit(grid.rows, grid.cols, area)?;
    let pg = theme.glyphs();
    let g = glyphs(theme);
    let snap = app.flight();
    let n = grid.n_cells();
    let mut track = vec![false; n];
    let mut plan = vec![false; n];
    let mut old = vec![false; n];
    let mut replan = vec![false; n];
    let mut zone = vec![Zone::Free; n];
    let mut uav = None;
    let mut arrow_at: Vec<((usize, usize), &'static str, Role)> = Vec::new();
    if let Some(s) = snap {
        for &i in s.cells.iter().filter(|&&i| i < n) {
            track[i] = true;
        }
        for &i in s.remaining.iter().filter(|&&i| i < n) {
            plan[i] = true;
        }
        let current = s.plans.len().saturating_sub(1);
        for (_, p) in &s.plans[..current] {
            for &i in p.iter().filter(|&&i| i < n) {
                old[i] = true;
            }
        }
        for r in &s.report.replans {
            if let Some(i) = grid.nearest_cell(r.lat, r.lon) {
                replan[i] = true;
            }
        }
        zone = zones(s, grid);
        // In a live flight the vehicle's own glyph marks the UAV (drawn
        // over the map where the link places it), never a second one.
        let live = app.fly.as_ref().is_some_and(|f| f.live);
        uav = (s.cell < n && !live).then_some(s.cell);
        let core = |(bx, by): (usize, usize)| {
            geom.cells_of(bx, by)
                .any(|(r, c)| zone[r * grid.cols + c] == Zone::Core)
        };
        arrow_at = arrows(s, grid, &geom, theme, &core);
    }
    // The operator's hazard cells (`x`), flown as hazards.
    let mut operator = vec![false; n];
    for &i in app.hazards.iter().filter(|&&i| i < n) {
        operator[i] = true;
    }
    let zone_of = |b: &map::Block<'_>| {
        b.cells
            .iter()
            .map(|&(r, c)| zone[r * grid.cols + c])
            .fold(Zone::Free, |a, z| match (a, z) {
                (Zone::Core, _) | (_, Zone::Core) => Zone::Core,
                (Zone::Ring, _) | (_, Zone::Ring) => Zone::Ring,
                _ => Zone::Free,
            })
    };
    // A live flight's track is the vehicle's: stale with it.
    let track_role = if app.fly.as_ref().is_some_and(|f| f.live) && stale_for_s(app).is_some() {
        Role::Dim
    } else {
        Role::Path
    };
    map::draw_blocks(app, grid, &geom, theme, buf, |b| {
        let zone_max = zone_of(b);
        let arrow = arrow_at.iter().rev().find(|(at, ..)| *at == (b.bx, b.by));
        if uav.is_some_and(|u| b.has(grid, u)) {
            Some((g.uav, Role::Uav))
        } else if b.has(grid, grid.start) {
            Some((pg.start, Role::Endpoint))
        } else if b.has(grid, grid.dest) {
            Some((pg.dest, Role::Endpoint))
        } else if zone_max == Zone::Core {
            Some((g.core, Role::Hazard))
        } else if b.any(grid, &operator) {
            Some((pg.hazard, Role::Hazard))
        } else if let Some(&(_, glyph, role)) = arrow {
            Some((glyph, role))
        } else if b.any(grid, &replan) {
            Some((g.replan, Role::Strong))
        } else if b.any(grid, &track) {
            Some((g.track, track_role))
        } else if b.any(grid, &plan) {
            Some((g.plan, Role::Good))
        } else if b.any(grid, &old) {
            Some((g.old_plan, Role::Dim))
        } else if zone_max == Zone::Ring {
            Some((g.ring, Role::High))
        } else {
            None
        }
    });
    Some(geom)
}

/// Fly mode's legend: the flight's glyphs, then the layer's.
pub fn legend(app: &App, theme: &Theme) -> Vec<(String, Role)> {
    let g = glyphs(theme);
    // In a live flight the vehicle on the link is the UAV (its glyph is
    // drawn over the flight's cell; see `super::link::draw_vehicle`).
    let live = app.fly.as_ref().is_some_and(|f| f.live);
    let (vehicle, track) = theme.vehicle_glyphs();
    // After the heartbeat timeout the vehicle is dimmed with a `?` beside it.
    let (mark, role, stale) = match stale_for_s(app) {
        Some(_) => (Theme::STALE_MARK, Role::Dim, " stale"),
        None => ("", Role::Strong, ""),
    };
    let mut v = if live {
        // The flight's track is the vehicle's (the link's is not drawn).
        vec![(format!("{vehicle}{mark}UAV{stale}"), role)]
    } else if app.link.is_some() {
        // A link's vehicle beside the simulated UAV.
        vec![
            (format!("{}UAV", g.uav), Role::Uav),
            (format!("{vehicle}{mark}vehicle{stale}"), role),
            (format!("{track}link"), role),
        ]
    } else {
        vec![(format!("{}UAV", g.uav), Role::Uav)]
    };
    v.extend([
        (
            format!("{}flown", g.track),
            if live && !stale.is_empty() {
                Role::Dim
            } else {
                Role::Path
            },
        ),
        (format!("{}plan", g.plan), Role::Good),
        (format!("{}old", g.old_plan), Role::Dim),
        (format!("{}replan", g.replan), Role::Strong),
        (format!("{}core", g.core), Role::Hazard),
        (format!("{}<r", g.ring), Role::High),
        (format!("{}att", g.attraction[0]), Role::Good),
        (format!("{}rep", g.repulsion[0]), Role::Repulsion),
        (format!("{}F", g.resultant[0]), Role::Strong),
    ]);
    // The layer's own items, without the planning overlays (the
    // operator's hazards are flown as cores, X).
    let planning = map::legend(app, theme);
    v.extend(planning.into_iter().skip(4));
    mark_changed_meanings(&mut v, theme);
    v
}

/// Marks with `*` the fly legend's glyphs that mean something else on the
/// planning map (in Unicode `●` is the flown track, not the best path, `○`
/// the plan, not the optimum), and adds `*not as planning` saying so. In
/// ASCII every glyph has one meaning over both modes: nothing is marked.
fn mark_changed_meanings(items: &mut Vec<(String, Role)>, theme: &Theme) {
    let p = theme.glyphs();
    let planning = [(p.path, "best"), (p.optimum, "opt"), (p.both, "both")];
    let mut any = false;
    for (text, _) in items.iter_mut() {
        let changed = planning
            .iter()
            .any(|(glyph, meaning)| text.starts_with(glyph) && !text[glyph.len()..].starts_with(meaning));
        if changed {
            text.push('*');
            any = true;
        }
    }
    if any {
        items.push(("*not as planning".to_string(), Role::Dim));
    }
}

const LABEL_W: usize = 12;

fn label(theme: &Theme, text: &str) -> Span<'static> {
    Span::styled(format!("{text:<LABEL_W$}"), theme.style(Role::Label))
}

fn value(theme: &Theme, text: String) -> Span<'static> {
    Span::styled(text, theme.style(Role::Strong))
}

fn dim(theme: &Theme, text: String) -> Span<'static> {
    Span::styled(text, theme.style(Role::Dim))
}

/// A reason as `fly --json` spells it.
pub fn reason_name(r: Reason) -> &'static str {
    match r {
        Reason::Forecast => "forecast",
        Reason::HazardClear => "hazard-clear",
        Reason::ReplanRequest => "replan-request",
        Reason::Stalled => "stalled",
        Reason::Hazard => "hazard",
        Reason::OffPlan => "off-plan",
    }
}

fn latlon_text(lat: f64, lon: f64) -> String {
    let ns = if lat >= 0.0 { 'N' } else { 'S' };
    let ew = if lon >= 0.0 { 'E' } else { 'W' };
    format!("{:.2}{ns} {:.2}{ew}", lat.abs(), lon.abs())
}

/// Hazards active now, and how many of them the UAV senses.
pub fn hazard_counts(s: &FlightSnapshot) -> (usize, usize) {
    let (lat, lon) = s.grid.latlon(s.cell.min(s.grid.n_cells().saturating_sub(1)));
    let active: Vec<_> = s.hazards.iter().filter(|h| h.active(s.t_h)).collect();
    let sensed = active
        .iter()
        .filter(|h| {
            let (hl, ho) = h.centre(s.t_h);
            haversine_km(lat, lon, hl, ho) < h.radius_km
        })
        .count();
    (active.len(), sensed)
}

/// Lines the flight pane needs inside its border (the forces take three).
pub const METRICS_LINES: u16 = 13;

/// Seconds without a heartbeat when the link is lost (the vehicle's
/// position is stale), `None` while it is live or there is no link.
fn stale_for_s(app: &App) -> Option<f64> {
    let l = app.link.as_ref().filter(|l| l.stale())?;
    Some(l.lost_for_s().unwrap_or(l.lost_after_s))
}

/// Distance and time to go along the plan in force from the UAV (at the
/// ground speeds of the weather in force), and the time of arrival. In a
/// live flight whose vehicle is stale, the distance from its last fix and
/// no ETA: nothing is extrapolated from a position that is not so.
fn to_go_lines(app: &App, s: &FlightSnapshot, theme: &Theme) -> Vec<Line<'static>> {
    let at = |t_h: f64| {
        let ms = (t_h * 3.6e6).round();
        if ms.is_finite() && ms.abs() < 1e15 {
            crate::app::text::utc(app.mission.route.takeoff + chrono::Duration::milliseconds(ms as i64))
        } else {
            "-".into()
        }
    };
    let (lat, lon) = s.grid.latlon(s.cell.min(s.grid.n_cells().saturating_sub(1)));
    let stale = app.fly.as_ref().is_some_and(|f| f.live) && stale_for_s(app).is_some();
    let (go, eta_label, eta) = match &s.end {
        Some(End::Reached) => (vec![value(theme, "0 km".into())], "arrived", at(s.t_h)),
        Some(End::Abandoned(_)) => (vec![dim(theme, "-".into())], "ETA", "-".into()),
        None => match wxplan_core::grid::vehicle::to_go(&s.grid, &s.remaining, lat, lon) {
            Some(t) if stale => (
                vec![
                    value(theme, format!("{:.0} km", t.km)),
                    dim(theme, "  from the last fix".into()),
                ],
                "ETA",
                "- (position stale)".into(),
            ),
            Some(t) => (
                vec![
                    value(theme, format!("{:.0} km", t.km)),
                    dim(theme, format!("  {:.2} h", t.hours)),
                ],
                "ETA",
                at(s.t_h + t.hours),
            ),
            None => (vec![dim(theme, "no plan".into())], "ETA", "-".into()),
        },
    };
    let mut go_line = vec![label(theme, "to go")];
    go_line.extend(go);
    vec![
        Line::from(go_line),
        Line::from(vec![label(theme, eta_label), value(theme, eta)]),
    ]
}

/// The metrics pane's lines in fly mode.
pub fn metrics_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let Some(fly) = &app.fly else {
        return vec![];
    };
    let mut lines = vec![Line::from(vec![
        label(theme, "flight"),
        value(theme, fly.label()),
        dim(
            theme,
            if fly.live {
                "  the vehicle's clock".into()
            } else {
                format!("  x{} h/s", app.speed_h_per_s())
            },
        ),
    ])];
    if let Some(m) = &fly.failed {
        lines.push(Line::from(Span::styled(m.clone(), theme.style(Role::Bad))));
        return lines;
    }
    let Some(s) = fly.snap.as_deref() else {
        lines.push(Line::from(dim(theme, "planning the first leg".into())));
        return lines;
    };
    let stale = stale_for_s(app).filter(|_| fly.live);
    lines.extend(flown_lines(s, stale, theme));
    let m = &s.report.metrics;
    lines.extend(to_go_lines(app, s, theme));
    lines.push(Line::from(vec![
        label(theme, "risk degree"),
        value(theme, format!("{:.3}", m.risk_degree)),
    ]));
    let last = s
        .report
        .replans
        .last()
        .map_or(String::new(), |r| format!("  last {}", reason_name(r.reason)));
    lines.push(Line::from(vec![
        label(theme, "replans"),
        value(theme, s.report.replans.len().to_string()),
        dim(theme, last),
    ]));
    let (active, sensed) = hazard_counts(s);
    lines.push(Line::from(vec![
        label(theme, "hazards"),
        value(theme, format!("{active} ({sensed} sensed)")),
        dim(theme, format!("  H {:.0} km", app.hazard_radius_km())),
    ]));
    lines.extend(force_lines(s, theme));
    lines
}

/// Where the flight is: its time and step, its mode, the UAV's position
/// and cell, the distance flown and its mean speed.
fn flown_lines(s: &FlightSnapshot, stale_s: Option<f64>, theme: &Theme) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    lines.push(Line::from(vec![
        label(theme, "time"),
        value(theme, format!("{:.2} h", s.t_h)),
        dim(theme, format!("  step {}", s.steps)),
    ]));
    let mode = match (&s.end, s.mode) {
        (Some(End::Reached), _) => "at the destination".to_string(),
        (Some(End::Abandoned(_)), _) => "ended".to_string(),
        (None, FlightMode::Plan) => "plan: following it".to_string(),
        (None, FlightMode::Avoid) => "avoid: potential field".to_string(),
    };
    match stale_s {
        // A live flight's vehicle went silent: where it is, is not known.
        Some(a) if s.end.is_none() => lines.push(Line::from(vec![
            label(theme, "mode"),
            Span::styled(
                format!("{} position STALE: no heartbeat {a:.0} s", Theme::STALE_MARK),
                theme.style(Role::Bad),
            ),
        ])),
        _ => lines.push(Line::from(vec![label(theme, "mode"), value(theme, mode)])),
    }
    let (lat, lon) = s.grid.latlon(s.cell.min(s.grid.n_cells().saturating_sub(1)));
    let (r, c) = s.grid.rc(s.cell);
    lines.push(Line::from(vec![
        label(theme, "UAV"),
        value(theme, latlon_text(lat, lon)),
        dim(theme, format!("  r{r} c{c}")),
    ]));
    let m = &s.report.metrics;
    let avg = if m.flight_time_h > 0.0 {
        m.distance_km / m.flight_time_h
    } else {
        0.0
    };
    lines.push(Line::from(vec![
        label(theme, "flown"),
        value(theme, format!("{:.1} km", m.distance_km)),
        dim(theme, format!("  {avg:.1} km/h")),
    ]));
    lines
}

/// The potential field's forces on the UAV (formulas 25 and 27), or that
/// no hazard is sensed.
fn force_lines(s: &FlightSnapshot, theme: &Theme) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    let g = glyphs(theme);
    match s.forces {
        Some(f) => {
            for (name, v, set) in [
                ("attraction", f.attraction, &g.attraction),
                ("repulsion", f.repulsion, &g.repulsion),
                ("resultant", f.resultant, &g.resultant),
            ] {
                let dir = grid_dir(&s.grid, s.cell, v);
                // The field's plane is in km (formulas 25 and 27); the
                // bearing runs clockwise from true north.
                lines.push(Line::from(vec![
                    label(theme, name),
                    value(theme, format!("{:.0} km", v.norm())),
                    Span::styled(format!(" {}", set[sector(dir.0, dir.1)]), theme.style(Role::Strong)),
                    dim(theme, format!(" {}", super::bearing(plane::bearing_deg(v), theme))),
                ]));
            }
        }
        None => lines.push(Line::from(vec![
            label(theme, "forces"),
            dim(theme, "no hazard sensed".into()),
        ])),
    }
    lines
}

pub fn render_fly_metrics(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block(" flight ".to_string(), Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    Paragraph::new(super::fit_lines(metrics_lines(app, theme), inner.width, theme)).render(inner, buf);
}

/// The replans (latest last) and the hazards' closest approaches, in
/// lines of at most `width` columns (a replan's position only when it fits).
pub fn log_lines(app: &App, theme: &Theme, width: usize, height: usize) -> Vec<Line<'static>> {
    let Some(s) = app.flight() else {
        return vec![Line::from(dim(theme, "no replans yet".into()))];
    };
    let g = glyphs(theme);
    let hazards: Vec<Line<'static>> = s
        .report
        .hazards
        .iter()
        .zip(&s.hazards)
        .filter(|(_, h)| h.appears_h <= s.t_h)
        .map(|(r, _)| {
            let (text, role) = match (r.entered_core, r.min_distance_km) {
                (true, _) => ("ENTERED THE CORE".to_string(), Role::Bad),
                (false, Some(d)) => (format!("closest {d:.0} km, core {:.0}", r.core_km), Role::Good),
                (false, None) => ("not met".to_string(), Role::Dim),
            };
            // Names pad to 8 columns; a longer one (the operator's
            // `x r12 c11`) keeps a space before its figures.
            let name = if r.name.chars().count() >= 8 {
                format!("{} ", r.name)
            } else {
                format!("{:<8}", r.name)
            };
            Line::from(vec![
                Span::styled(format!(" {} {name}", g.core), theme.style(Role::Hazard)),
                Span::styled(text, theme.style(role)),
            ])
        })
        .collect();
    let mut replans: Vec<(f64, Line<'static>)> = s
        .report
        .replans
        .iter()
        .map(|r| {
            let head = format!(" {} {:5.2} h ", g.replan, r.t_h);
            let reason = format!("{:<15}", reason_name(r.reason));
            let tail = if r.found {
                latlon_text(r.lat, r.lon)
            } else {
                "no path".into()
            };
            let used = head.chars().count() + reason.chars().count();
            let mut spans = vec![
                Span::styled(head, theme.style(Role::Strong)),
                Span::styled(reason, theme.style(Role::Label)),
            ];
            if used + tail.chars().count() <= width {
                spans.push(Span::styled(
                    tail,
                    theme.style(if r.found { Role::Dim } else { Role::Warn }),
                ));
            }
            (r.t_h, Line::from(spans))
        })
        .collect();
    // The link's losses and reconnects in this flight, in time order
    // with the replans.
    replans.extend(link_note_lines(app, theme));
    replans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut replans: Vec<Line<'static>> = replans.into_iter().map(|(_, l)| l).collect();
    if replans.is_empty() {
        replans.push(Line::from(dim(theme, " no replans yet".into())));
    }
    // Hazards keep their lines; the replans show the latest that fit.
    let room = height.saturating_sub(hazards.len()).max(1);
    let skip = replans.len().saturating_sub(room);
    let mut out: Vec<Line<'static>> = replans.into_iter().skip(skip).collect();
    out.extend(hazards);
    out.truncate(height);
    out
}

/// The link's losses and reconnects during the current flight, each at
/// the flight's time it came at.
fn link_note_lines(app: &App, theme: &Theme) -> Vec<(f64, Line<'static>)> {
    use crate::app::link::LinkNoteKind;
    let (Some(l), Some(fly)) = (&app.link, &app.fly) else {
        return vec![];
    };
    let (vehicle, _) = theme.vehicle_glyphs();
    l.notes
        .iter()
        .filter_map(|n| {
            let (id, t_h) = n.flight?;
            (id == fly.id).then_some((t_h, n.kind))
        })
        .map(|(t_h, kind)| {
            let (text, role) = match kind {
                LinkNoteKind::Lost => (format!("link LOST {}", Theme::STALE_MARK), Role::Bad),
                LinkNoteKind::Regained { after_s } => (format!("link regained after {after_s:.0} s"), Role::Good),
            };
            let line = Line::from(vec![
                Span::styled(format!(" {vehicle} {t_h:5.2} h "), theme.style(Role::Strong)),
                Span::styled(text, theme.style(role)),
            ]);
            (t_h, line)
        })
        .collect()
}

pub fn render_fly_log(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block(" replans and hazards ".to_string(), Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    let lines = log_lines(app, theme, usize::from(inner.width), usize::from(inner.height));
    Paragraph::new(super::fit_lines(lines, inner.width, theme)).render(inner, buf);
}
