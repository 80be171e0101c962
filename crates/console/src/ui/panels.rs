//! The inspector, the status line, the help overlay and the too-small screen.

use ratatui::buffer::Buffer;
use ratatui::layout::Constraint::{Fill, Length};
use ratatui::layout::{Alignment, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use super::theme::{Role, Theme};
use crate::app::bindings::{Group, HintView};
use chrono::{DateTime, Utc};

use crate::app::{App, Command, Keymap, Layer, RunState};
use wxplan_core::grid::{Cell, PlanningGrid};
use wxplan_core::meteo;

/// Lines the inspector needs inside its border.
pub const INSPECTOR_LINES: u16 = 9;

fn label(theme: &Theme, text: &str) -> Span<'static> {
    Span::styled(format!("{text:<9}"), theme.style(Role::Label))
}

fn val(theme: &Theme, text: String) -> Span<'static> {
    Span::styled(text, theme.style(Role::Strong))
}

fn num(v: f64, prec: usize) -> String {
    if v.is_finite() {
        format!("{v:.prec$}")
    } else if v.is_nan() {
        "n/a".into()
    } else if v > 0.0 {
        "+inf".into()
    } else {
        "-inf".into()
    }
}

/// The inspector's lines for the cell under the cursor.
pub fn inspector_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let (Some(grid), Some((row, col))) = (app.map_grid().map(|g| g.as_ref()), app.cursor) else {
        return vec![Line::from(Span::styled("no grid yet", theme.style(Role::Dim)))];
    };
    let idx = row * grid.cols + col;
    let Some(cell) = grid.cells.get(idx) else {
        return vec![];
    };
    let mut lines = weather_lines(grid, cell, (row, col), theme);
    lines.push(feasible_line(app, cell, idx, theme));
    lines.extend(plan_lines(app, grid, idx, theme));
    // The soil's and the drops' lines: the shown layer's first, under the
    // cell's (a short inspector keeps what the map shows), else last.
    let soil = soil_line(app, grid, idx, theme);
    let drops = drops_line(app, grid, idx, theme);
    let (first, last) = match app.layer {
        Layer::Drops => (drops, soil),
        _ => (soil, drops),
    };
    let shown = matches!(app.layer, Layer::Soil | Layer::Drops);
    match first {
        Some(l) if shown => lines.insert(1, l),
        Some(l) => lines.push(l),
        None => {}
    }
    lines.extend(last);
    lines
}

/// The cell's place and weather: where it is, T and RH, the wind, Ic, Ri,
/// DoR and the risk D.
fn weather_lines(grid: &PlanningGrid, cell: &Cell, (row, col): (usize, usize), theme: &Theme) -> Vec<Line<'static>> {
    let idx = row * grid.cols + col;
    let deg = if theme.ascii { " C" } else { " °C" };
    let (lat, lon) = grid.latlon(idx);
    let ns = if lat >= 0.0 { 'N' } else { 'S' };
    let ew = if lon >= 0.0 { 'E' } else { 'W' };
    vec![
        Line::from(vec![
            label(theme, "cell"),
            val(theme, format!("r{row} c{col}")),
            Span::styled(
                format!("  {:.2}{ns} {:.2}{ew}", lat.abs(), lon.abs()),
                theme.style(Role::Dim),
            ),
        ]),
        Line::from(vec![
            label(theme, "T"),
            val(theme, format!("{}{deg}", num(cell.t_c, 1))),
            Span::styled("  RH ", theme.style(Role::Label)),
            val(theme, format!("{} %", num(cell.rh_pct, 0))),
        ]),
        Line::from(vec![
            label(theme, "wind"),
            // From where it blows, as operators read it; then the grid's
            // east and north components.
            val(theme, super::wind_text(cell.u_ms, cell.v_ms, theme)),
            Span::styled(
                format!("  u {} v {}", num(cell.u_ms, 0), num(cell.v_ms, 0)),
                theme.style(Role::Dim),
            ),
        ]),
        Line::from(vec![
            Span::styled("Ic ", theme.style(Role::Label)),
            val(theme, num(cell.ic, 1)),
            Span::styled("  Ri ", theme.style(Role::Label)),
            val(theme, num(cell.ri, 2)),
            Span::styled("  DoR ", theme.style(Role::Label)),
            val(theme, cell.dor.to_string()),
            Span::styled("  D ", theme.style(Role::Label)),
            val(theme, num(cell.risk, 2)),
        ]),
    ]
}

/// Whether the cell is feasible, and why not (an operator's hazard first).
fn feasible_line(app: &App, cell: &Cell, idx: usize, theme: &Theme) -> Line<'static> {
    let hazard = app.hazards.contains(&idx);
    let why = if hazard {
        Some(meteo::Infeasible::Hazard.describe())
    } else {
        cell.blocked.map(|b| b.describe())
    };
    Line::from(vec![
        label(theme, "feasible"),
        match why {
            None => Span::styled("yes", theme.style(Role::Good)),
            Some(w) => Span::styled(format!("no: {w}"), theme.style(Role::Bad)),
        },
    ])
}

/// Where the cell is on the best path and whether on the optimum's.
fn plan_lines(app: &App, grid: &PlanningGrid, idx: usize, theme: &Theme) -> [Line<'static>; 2] {
    let role = if idx == grid.start {
        " (start)"
    } else if idx == grid.dest {
        " (destination)"
    } else {
        ""
    };
    let on_path = app
        .run
        .best
        .as_ref()
        .and_then(|b| b.path.iter().position(|&i| i == idx));
    let on_opt = app.optimum_found().is_some_and(|o| o.path.contains(&idx));
    [
        Line::from(vec![
            label(theme, "path"),
            match (on_path, &app.run.best) {
                (Some(i), Some(b)) => val(theme, format!("step {i} of {}{role}", b.path.len() - 1)),
                _ => Span::styled(format!("not on the best path{role}"), theme.style(Role::Dim)),
            },
        ]),
        Line::from(vec![
            label(theme, "optimum"),
            Span::styled(
                if on_opt { "on its path" } else { "not on its path" },
                theme.style(Role::Dim),
            ),
        ]),
    ]
}

/// The IIWD soil out of the cell, when the run has a soil of this grid.
fn soil_line(app: &App, grid: &PlanningGrid, idx: usize, theme: &Theme) -> Option<Line<'static>> {
    let s = app.run.soil.as_ref().filter(|s| s.outgoing.len() == grid.n_cells())?;
    let e = s.erosion[idx];
    Some(Line::from(vec![
        label(theme, "soil out"),
        val(theme, num(f64::from(s.outgoing[idx]), 0)),
        Span::styled(
            format!(
                "  init {:.0}, {:.0} % of max erosion",
                app.mission.iiwd.soil_init,
                e * 100.0
            ),
            theme.style(Role::Dim),
        ),
    ]))
}

/// The iteration's drops through the cell. Every drop leaves the start:
/// its count is the iteration's drops.
fn drops_line(app: &App, grid: &PlanningGrid, idx: usize, theme: &Theme) -> Option<Line<'static>> {
    let d = app.run.drops.as_ref().filter(|d| d.counts.len() == grid.n_cells())?;
    Some(Line::from(vec![
        label(theme, "drops"),
        val(theme, format!("{} of {}", d.counts[idx], d.counts[grid.start])),
        Span::styled("  this iteration", theme.style(Role::Dim)),
    ]))
}

pub fn render_inspector(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block(" inspector ".to_string(), Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    Paragraph::new(super::fit_lines(inspector_lines(app, theme), inner.width, theme)).render(inner, buf);
}

/// The status line's left part: mission, altitude, the weather product
/// (source, reference time, valid time and lead) and what runs, in the
/// longest form that fits `width`. Without source information it is
/// mission, altitude and valid time, the lead counted from the first
/// product.
pub fn status_segments(app: &App, width: usize) -> Vec<String> {
    use crate::app::text::{utc, utc_short};
    let name = app.mission.name.clone();
    let alt = format!("{:.0} m", app.altitude_m);
    let flight = app.flight();
    let valid = match flight {
        Some(s) => Some(s.grid.params.valid_time),
        None => app.valid_time(),
    };
    let Some(info) = &app.source else {
        let v = match (valid, app.lead_hours()) {
            (Some(t), Some(h)) => format!("valid {} +{h}h", utc(t)),
            _ => "valid -".into(),
        };
        return vec![name, alt, v];
    };
    // The product in force: in flight the flight's own (a product released
    // early with `f` shows here), else the source's.
    let reference = match flight {
        Some(s) => s.reference_time,
        None => info.reference_time,
    };
    let lead = match (valid, reference.or_else(|| app.valid_times.first().copied())) {
        (Some(t), Some(b)) => format!(" +{}h", (t - b).num_hours()),
        _ => String::new(),
    };
    let valid_as = |f: fn(DateTime<Utc>) -> String| match valid {
        Some(t) => format!("valid {}{lead}", f(t)),
        None => "valid -".into(),
    };
    let short_name = if name.chars().count() > 12 {
        format!("{}~", name.chars().take(11).collect::<String>())
    } else {
        name.clone()
    };
    // One time format throughout, the year left out when room is short
    // (for both times at once); the longest form that fits is shown.
    let (desc, kind) = (info.description.clone(), info.kind.clone());
    let mut candidates: Vec<Vec<String>> = match reference {
        Some(r) => vec![
            vec![
                name.clone(),
                alt.clone(),
                desc,
                format!("ref {}", utc(r)),
                valid_as(utc),
            ],
            vec![
                name.clone(),
                alt.clone(),
                kind.clone(),
                format!("ref {}", utc(r)),
                valid_as(utc),
            ],
            vec![
                name,
                alt.clone(),
                format!("{kind} ref {}", utc_short(r)),
                valid_as(utc_short),
            ],
            vec![
                short_name.clone(),
                alt.clone(),
                format!("{kind} ref {}", utc_short(r)),
                valid_as(utc_short),
            ],
            vec![
                short_name.clone(),
                alt.clone(),
                format!("ref {}", utc_short(r)),
                valid_as(utc_short),
            ],
            // Shortest: the product named by its reference time and lead.
            vec![short_name, alt, format!("ref {}{lead}", utc_short(r))],
        ],
        None => vec![
            vec![name.clone(), alt.clone(), desc, valid_as(utc)],
            vec![name.clone(), alt.clone(), kind.clone(), valid_as(utc)],
            vec![name, alt.clone(), kind.clone(), valid_as(utc_short)],
            vec![short_name.clone(), alt.clone(), kind, valid_as(utc_short)],
            vec![short_name, alt, valid_as(utc_short)],
        ],
    };
    let state_w = status_state(app).0.chars().count() + 1;
    let len = |v: &Vec<String>| 1 + v.iter().map(|s| s.chars().count() + 3).sum::<usize>() + state_w;
    let last = candidates.len() - 1;
    let pick = candidates.iter().position(|v| len(v) <= width).unwrap_or(last);
    candidates.swap_remove(pick)
}

/// What runs, for the status line, and its role.
fn status_state(app: &App) -> (String, Role) {
    if let Some(f) = &app.fly {
        let t = f.snap.as_ref().map_or(String::new(), |s| format!(" {:.2} h", s.t_h));
        let role = if f.failed.is_some() {
            Role::Bad
        } else if f.paused {
            Role::Warn
        } else {
            Role::Strong
        };
        if f.live {
            return (format!("{}{t}", f.label()), role);
        }
        return (format!("{}{t} x{} h/s", f.label(), app.speed_h_per_s()), role);
    }
    let role = match app.run.state {
        RunState::Failed(_) => Role::Bad,
        RunState::Running if app.paused => Role::Warn,
        _ => Role::Strong,
    };
    match app.rate_cap() {
        Some(c) => (format!("{} (cap {c}/s)", app.run_label()), role),
        None => (app.run_label(), role),
    }
}

/// `s` cut to `max` characters, ending in `…` (`~` in ASCII) when cut.
pub fn ellipsize(s: &str, max: usize, theme: &Theme) -> String {
    if s.chars().count() <= max {
        return s.to_string();
    }
    if max == 0 {
        return String::new();
    }
    let mut out: String = s.chars().take(max - 1).collect();
    out.push(if theme.ascii { '~' } else { '…' });
    out
}

/// The status line: mission, altitude, weather product, run state, rate cap.
pub fn render_status(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let g = theme.glyphs();
    let sep = format!(" {} ", g.sep);
    let segments = status_segments(app, usize::from(area.width));
    let (state, state_role) = status_state(app);
    // The run's state always shows whole; the left part gives way.
    let room = usize::from(area.width).saturating_sub(state.chars().count() + 1);
    let left = format!(" {}{sep}", segments.join(&sep));
    let left = if left.chars().count() > room {
        format!("{} ", ellipsize(left.trim_end(), room.saturating_sub(1), theme))
    } else {
        left
    };
    let spans = vec![
        Span::styled(left, theme.style(Role::Status)),
        Span::styled(format!("{state} "), theme.style(state_role)),
    ];
    Paragraph::new(Line::from(spans)).render(area, buf);
}

/// The line under the status line: the last message, else a failed run's
/// error, else key hints.
pub fn render_message_or_hints(app: &App, keymap: &Keymap, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let line = match (&app.message, &app.run.state) {
        (Some(m), _) => Line::from(Span::styled(format!(" {m}"), theme.style(Role::Warn))),
        (None, RunState::Failed(m)) => Line::from(Span::styled(format!(" error: {m}"), theme.style(Role::Bad))),
        _ => {
            let view = match &app.fly {
                None => HintView::Planning,
                Some(f) if f.live && !f.ended() => HintView::Live,
                Some(f) if f.paused && !f.ended() => HintView::FlightPaused,
                Some(_) => HintView::Flight,
            };
            return render_hints_for(keymap, view, theme, area, buf);
        }
    };
    Paragraph::new(super::fit_line(line, usize::from(area.width), theme)).render(area, buf);
}

/// Key hints from the binding table: help and quit first, then the rest.
pub fn render_hints(keymap: &Keymap, theme: &Theme, area: Rect, buf: &mut Buffer) {
    render_hints_for(keymap, HintView::Planning, theme, area, buf);
}

/// The hints of the planning view or of fly mode: help, quit and the
/// flight's key first, then the rest in table order.
pub fn render_hints_for(keymap: &Keymap, view: HintView, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let mut hints = keymap.hints_for(view);
    let fly_key = keymap.first_key(Command::Fly).map(|k| k.to_string());
    hints.sort_by_key(|(k, w)| {
        if *w == "help" {
            0
        } else if *w == "quit" {
            1
        } else if Some(k) == fly_key.as_ref() {
            2
        } else {
            3
        }
    });
    let mut spans = Vec::new();
    let mut used = 0usize;
    let width = usize::from(area.width);
    for (key, word) in hints {
        let n = key.chars().count() + word.len() + 3;
        if used + n > width {
            break;
        }
        used += n;
        spans.push(Span::styled(format!(" {key}"), theme.style(Role::Strong)));
        spans.push(Span::styled(format!(" {word} "), theme.style(Role::Dim)));
    }
    Paragraph::new(Line::from(spans)).render(area, buf);
}

/// The help overlay's columns: which groups go left (`true`) and which
/// right, each group whole with its heading, so that the taller column is
/// at most `budget` rows. Groups keep their order within a column; a split
/// in table order (the first groups left) is preferred when one fits, else
/// the most even split that fits. `None` when no split fits.
pub fn help_columns(heights: &[usize], budget: usize) -> Option<Vec<bool>> {
    let n = heights.len();
    if n == 0 || n > 16 {
        return None;
    }
    let side = |mask: u32, left: bool| -> usize {
        (0..n)
            .filter(|&i| ((mask >> i) & 1 == 1) == left)
            .map(|i| heights[i])
            .sum()
    };
    let tallest = |mask: u32| side(mask, true).max(side(mask, false));
    // Splits in table order: the first k groups left.
    let in_order = (1..n as u32)
        .map(|k| (1u32 << k) - 1)
        .filter(|&m| tallest(m) <= budget)
        .min_by_key(|&m| tallest(m));
    // Any split with the first group left, most even first.
    let any = (0..(1u32 << n))
        .filter(|m| m & 1 == 1 && tallest(*m) <= budget)
        .min_by_key(|&m| (tallest(m), m.count_ones() as usize));
    in_order.or(any).map(|m| (0..n).map(|i| (m >> i) & 1 == 1).collect())
}

/// The help overlay: the binding table by group, each group whole under its
/// heading (one column, or two when one is too tall), then the legends of
/// the map's glyphs and of the constraints. Where even two columns do not
/// hold every group, the groups that fit are shown whole and a last line
/// says more needs a larger terminal.
pub fn render_help(keymap: &Keymap, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let key_w = keymap
        .bindings()
        .iter()
        .map(|b| keymap.keys_label(b.command).chars().count())
        .max()
        .unwrap_or(8)
        .min(14);
    let groups = help_groups(keymap, theme, key_w);
    let footer = help_footer(theme);
    let heights: Vec<usize> = groups.iter().map(|(_, rows)| rows.len()).collect();
    let col_w = groups
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(Line::width))
        .max()
        .unwrap_or(20) as u16;
    let foot_w = footer.iter().map(Line::width).max().unwrap_or(0) as u16;
    let inner_h = usize::from(area.height.saturating_sub(2));
    let inner_w = area.width.saturating_sub(2);
    // The footer, and a blank row above it when there is room for one.
    let foot_h = footer.len();
    let two_fit = 2 * col_w + 2 <= inner_w;
    let (body_h, gap, split) = help_layout(&heights, foot_h, inner_h, two_fit);
    let cols = usize::from(split.is_some()) + 1;
    let column = |left: bool| -> Vec<Line<'static>> {
        groups
            .iter()
            .enumerate()
            .filter(|(i, _)| split.as_ref().is_none_or(|s| s[*i] == left))
            .flat_map(|(_, (_, rows))| rows.iter().cloned())
            .collect()
    };
    let mut left = column(true);
    let right = if split.is_some() { column(false) } else { Vec::new() };
    if left.len() > body_h {
        // Not even two columns hold every group: whole groups that fit.
        left = whole_groups(&groups, body_h, theme);
    }
    let body_h = left.len().max(right.len()).min(body_h) as u16;
    let body_w = if cols == 2 { 2 * col_w + 2 } else { col_w };
    let w = (body_w.max(foot_w) + 2).min(area.width);
    let h = (body_h + (foot_h + gap) as u16 + 2).min(area.height);
    let popup = super::centered(area, w, h);
    Clear.render(popup, buf);
    let block = theme.block(" keys  (? or esc closes) ".to_string(), Role::Strong);
    let inner = block.inner(popup);
    block.render(popup, buf);
    let [body, _, foot] = inner.layout(&Layout::vertical([Length(body_h), Length(gap as u16), Fill(1)]));
    if cols == 2 {
        let [left_col, right_col] = body.layout(&Layout::horizontal([Length(col_w + 2), Fill(1)]));
        Paragraph::new(super::fit_lines(left, col_w + 2, theme)).render(left_col, buf);
        Paragraph::new(super::fit_lines(right, right_col.width, theme)).render(right_col, buf);
    } else {
        Paragraph::new(super::fit_lines(left, body.width, theme)).render(body, buf);
    }
    Paragraph::new(super::fit_lines(footer, foot.width, theme)).render(foot, buf);
}

/// The bindings by group, in order of first appearance: each group's
/// title, then a row per binding (its keys in `key_w` columns).
fn help_groups(keymap: &Keymap, theme: &Theme, key_w: usize) -> Vec<(Group, Vec<Line<'static>>)> {
    let mut groups: Vec<(Group, Vec<Line<'static>>)> = Vec::new();
    for (group, keys, what) in keymap.help_rows() {
        let row = Line::from(vec![
            Span::styled(format!(" {keys:<key_w$} "), theme.style(Role::Strong)),
            Span::styled(what, theme.style(Role::Label)),
        ]);
        match groups.iter_mut().find(|(gr, _)| *gr == group) {
            Some((_, rows)) => rows.push(row),
            None => groups.push((
                group,
                vec![
                    Line::from(Span::styled(group.title().to_string(), theme.style(Role::Title))),
                    row,
                ],
            )),
        }
    }
    groups
}

/// The legends of the map's glyphs and of the constraints.
fn help_footer(theme: &Theme) -> Vec<Line<'static>> {
    let g = theme.glyphs();
    vec![
        Line::from(Span::styled(
            format!(
                "{} start  {} destination  {} best path  {} optimum  {} both  {} hazard",
                g.start, g.dest, g.path, g.optimum, g.both, g.hazard
            ),
            theme.style(Role::Label),
        )),
        Line::from(Span::styled(
            "C1 step>=p_min C2 turn<=phi_max C3 range<=L_max C4 icing C5 convection",
            theme.style(Role::Label),
        )),
    ]
}

/// (body rows, blank row above the footer, left/right split) for groups of
/// `heights` rows and a footer of `foot_h` in `inner_h` rows; two columns
/// only where they fit side by side (`two_fit`).
fn help_layout(heights: &[usize], foot_h: usize, inner_h: usize, two_fit: bool) -> (usize, usize, Option<Vec<bool>>) {
    let total: usize = heights.iter().sum();
    if total + foot_h < inner_h {
        (total, 1, None)
    } else if total + foot_h == inner_h {
        (total, 0, None)
    } else if let Some(split) = two_fit
        .then(|| help_columns(heights, inner_h.saturating_sub(foot_h + 1)))
        .flatten()
    {
        (inner_h - foot_h - 1, 1, Some(split))
    } else if let Some(split) = two_fit
        .then(|| help_columns(heights, inner_h.saturating_sub(foot_h)))
        .flatten()
    {
        (inner_h - foot_h, 0, Some(split))
    } else {
        (inner_h.saturating_sub(foot_h), 0, None)
    }
}

/// The whole groups that fit in `body_h` rows, and a line that says more
/// keys need a larger terminal.
fn whole_groups(groups: &[(Group, Vec<Line<'static>>)], body_h: usize, theme: &Theme) -> Vec<Line<'static>> {
    let mut kept = Vec::new();
    for (_, rows) in groups {
        if kept.len() + rows.len() + 1 > body_h {
            break;
        }
        kept.extend(rows.iter().cloned());
    }
    kept.push(Line::from(Span::styled(
        format!("{} more keys on a larger terminal", if theme.ascii { "~" } else { "…" }),
        theme.style(Role::Dim),
    )));
    kept
}

/// The quit question (`q` while a flight is in the air).
pub fn render_confirm_quit(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let what = app.busy().unwrap_or("the console is busy");
    let lines = vec![
        Line::from(Span::styled(format!("{what}."), theme.style(Role::Strong))),
        Line::from(Span::styled("Quit now?", theme.style(Role::Label))),
        Line::from(vec![
            Span::styled("y", theme.style(Role::Strong)),
            Span::styled(" or ", theme.style(Role::Label)),
            Span::styled("q", theme.style(Role::Strong)),
            Span::styled(" quits, any other key goes on", theme.style(Role::Label)),
        ]),
    ];
    let w = lines.iter().map(|l| l.width()).max().unwrap_or(20) as u16 + 4;
    let popup = super::centered(area, w, lines.len() as u16 + 2);
    Clear.render(popup, buf);
    let block = theme.block(" quit? ".to_string(), Role::Warn);
    let inner = block.inner(popup);
    block.render(popup, buf);
    Paragraph::new(lines).alignment(Alignment::Center).render(inner, buf);
}

/// The screen below the declared minimum size.
pub fn render_too_small(theme: &Theme, need: (u16, u16), area: Rect, buf: &mut Buffer) {
    let text = format!(
        "terminal too small: need {}x{}, have {}x{}",
        need.0, need.1, area.width, area.height
    );
    let [_, rect] = area.layout(&Layout::vertical([Length(area.height / 2), Fill(1)]));
    Paragraph::new(Line::from(Span::styled(text, theme.style(Role::Warn))))
        .alignment(Alignment::Center)
        .wrap(Wrap { trim: true })
        .render(rect, buf);
}
