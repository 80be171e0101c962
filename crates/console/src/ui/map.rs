//! The map pane: the planning grid as text cells, one layer at a time, with
//! the best path, the optimum's path, start, destination, hazards and the
//! cursor drawn over it.
//!
//! North is up: grid row 0 (the southernmost) is the bottom line. When the
//! grid is larger than the pane, each terminal cell stands for a k x k block
//! of grid cells and shows the block's worst value; when there is room, each
//! block takes two terminal columns, which keeps cells about square. A grid
//! smaller than the pane is scaled up at that aspect (two columns to a row)
//! to fill it: each grid cell takes a patch of terminal cells (the patches
//! of a row differ by a cell at most), a shade fills the patch (an arrow or
//! a digit shows once) and
//! what lies over the layer (paths, endpoints, hazards, the UAV) is drawn
//! once, at the patch's anchor ([`MapGeom::screen_pos`]), so a path reads
//! as a line of marks as at full scale. The cursor still moves by grid
//! cells and covers the whole patch.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;

use super::theme::{Role, Theme};
use crate::app::{App, Layer};
use wxplan_core::grid::{Cell, PlanningGrid};
use wxplan_core::meteo;

/// How the grid is laid on the pane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapGeom {
    pub rows: usize,
    pub cols: usize,
    /// Grid cells per terminal cell along each axis.
    pub k: usize,
    /// Two terminal columns (or more, scaled up) per block.
    pub wide: bool,
    /// Blocks across and down.
    pub disp_cols: usize,
    pub disp_rows: usize,
    /// Top-left terminal cell of the drawing.
    pub x0: u16,
    pub y0: u16,
    /// Terminal columns and rows the drawing takes: `2 disp_cols` (wide) or
    /// `disp_cols` by `disp_rows`, or more when scaled up.
    pub draw_w: u16,
    pub draw_h: u16,
}

impl MapGeom {
    /// The finest scale at which a rows x cols grid fits `area`, centred;
    /// a grid smaller than `area` is scaled up to fill it at the aspect of
    /// the wide layout.
    pub fn fit(rows: usize, cols: usize, area: Rect) -> Option<MapGeom> {
        let (w, h) = (usize::from(area.width), usize::from(area.height));
        if w == 0 || h == 0 || rows == 0 || cols == 0 {
            return None;
        }
        let mut k = 1;
        loop {
            let (dc, dr) = (cols.div_ceil(k), rows.div_ceil(k));
            let wide = 2 * dc <= w && dr <= h;
            if wide || (dc <= w && dr <= h) {
                let (mut draw_w, mut draw_h) = (if wide { 2 * dc } else { dc }, dr);
                if wide && k == 1 {
                    // Scaled up: the tallest drawing whose width at two
                    // columns a row still fits.
                    let up_h = h.min(w * dr / (2 * dc));
                    let up_w = ((2 * dc * up_h) as f64 / dr as f64).round() as usize;
                    if up_h > dr && up_w > 2 * dc && up_w <= w {
                        (draw_w, draw_h) = (up_w, up_h);
                    }
                }
                return Some(MapGeom {
                    rows,
                    cols,
                    k,
                    wide,
                    disp_cols: dc,
                    disp_rows: dr,
                    x0: area.x + ((w - draw_w) / 2) as u16,
                    y0: area.y + ((h - draw_h) / 2) as u16,
                    draw_w: draw_w as u16,
                    draw_h: draw_h as u16,
                });
            }
            k += 1;
        }
    }

    /// Terminal columns the drawing takes.
    pub fn width(&self) -> u16 {
        self.draw_w
    }

    /// Terminal rows the drawing takes.
    pub fn height(&self) -> u16 {
        self.draw_h
    }

    /// Whether a grid cell takes more than its one glyph (two columns
    /// when wide) on the screen.
    pub fn scaled_up(&self) -> bool {
        usize::from(self.draw_h) > self.disp_rows
    }

    /// The terminal columns of block column `bx`, from the drawing's left
    /// edge: (first, how many).
    pub fn col_span(&self, bx: usize) -> (u16, u16) {
        let at = |b: usize| (b * usize::from(self.draw_w) / self.disp_cols) as u16;
        (at(bx), at(bx + 1) - at(bx))
    }

    /// The terminal rows of block row `by`, from the drawing's top edge.
    pub fn row_span(&self, by: usize) -> (u16, u16) {
        let at = |b: usize| (b * usize::from(self.draw_h) / self.disp_rows) as u16;
        (at(by), at(by + 1) - at(by))
    }

    /// The block (across, down) holding grid cell (row, col).
    pub fn block_of(&self, row: usize, col: usize) -> (usize, usize) {
        (col / self.k, (self.rows - 1 - row) / self.k)
    }

    /// The terminal cell of block (bx, by) where what lies over the layer
    /// is drawn: its first column (the first of the two in wide mode; in a
    /// patch scaled up, the even column nearest its middle) on its middle
    /// row.
    pub fn anchor(&self, bx: usize, by: usize) -> (u16, u16) {
        let ((cx, cw), (ry, rh)) = (self.col_span(bx), self.row_span(by));
        let dx = (cw.saturating_sub(1) / 2) & !1;
        (self.x0 + cx + dx, self.y0 + ry + rh.saturating_sub(1) / 2)
    }

    /// The terminal cell where grid cell (row, col) is drawn: its block's
    /// anchor.
    pub fn screen_pos(&self, row: usize, col: usize) -> (u16, u16) {
        let (bx, by) = self.block_of(row, col);
        self.anchor(bx, by)
    }

    /// The block shown at terminal cell (x, y), if the drawing covers it.
    pub fn block_at(&self, x: u16, y: u16) -> Option<(usize, usize)> {
        let (dx, dy) = (x.checked_sub(self.x0)?, y.checked_sub(self.y0)?);
        if dx >= self.draw_w || dy >= self.draw_h {
            return None;
        }
        let bx = (0..self.disp_cols).find(|&b| {
            let (c, n) = self.col_span(b);
            dx >= c && dx < c + n
        })?;
        let by = (0..self.disp_rows).find(|&b| {
            let (r, n) = self.row_span(b);
            dy >= r && dy < r + n
        })?;
        Some((bx, by))
    }

    /// The grid cells of a block.
    pub fn cells_of(&self, bx: usize, by: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let c0 = bx * self.k;
        let c1 = (c0 + self.k).min(self.cols);
        // Display row `by` covers rows counted from the north edge.
        let n0 = by * self.k;
        let n1 = (n0 + self.k).min(self.rows);
        (n0..n1).flat_map(move |n| (c0..c1).map(move |c| (self.rows - 1 - n, c)))
    }
}

/// Shade classes of the risk-like layers (index into `Glyphs::shades`).
pub(crate) fn risk_class(cell: &Cell) -> Option<usize> {
    if cell.ic.is_nan() || cell.risk.is_nan() {
        return None;
    }
    if meteo::feasibility(cell.ic, cell.dor).is_some() {
        return Some(4);
    }
    Some(match cell.risk {
        d if d <= 0.0 => 0,
        d if d <= 0.5 => 1,
        d if d <= 2.0 => 2,
        _ => 3,
    })
}

fn icing_class(cell: &Cell) -> Option<usize> {
    if cell.ic.is_nan() {
        return None;
    }
    Some(match cell.ic {
        i if i <= 0.0 => 0,
        i if i <= 25.0 => 1,
        i if i <= 50.0 => 2,
        _ => 4,
    })
}

pub(crate) fn shade_role(class: usize) -> Role {
    [Role::Clear, Role::Low, Role::Mid, Role::High, Role::Blocked][class.min(4)]
}

/// Wind strength bands (m/s).
pub const CALM_MS: f64 = 2.0;
pub const STRONG_MS: f64 = 20.0;

/// The 45-degree sector the wind blows toward, counter-clockwise from east.
pub fn wind_sector(u: f64, v: f64) -> usize {
    let a = v.atan2(u).to_degrees().rem_euclid(360.0);
    ((a / 45.0).round() as usize) % 8
}

/// What one block shows on the current layer: glyph, second glyph (wide
/// mode), role.
pub(crate) fn layer_glyph(
    app: &App,
    grid: &PlanningGrid,
    theme: &Theme,
    cells: &[(usize, usize)],
) -> (&'static str, &'static str, Role) {
    let g = theme.glyphs();
    let cell_at = |&(r, c): &(usize, usize)| &grid.cells[r * grid.cols + c];
    let shade = |class: Option<usize>| match class {
        Some(k) => (g.shades[k], g.shades[k], shade_role(k)),
        None => (g.no_data, g.no_data, Role::NoData),
    };
    match app.layer {
        Layer::Risk => shade(cells.iter().filter_map(|rc| risk_class(cell_at(rc))).max()),
        Layer::Icing => shade(cells.iter().filter_map(|rc| icing_class(cell_at(rc))).max()),
        Layer::Dor => {
            let worst = cells
                .iter()
                .map(cell_at)
                .filter(|c| !c.ri.is_nan())
                .map(|c| c.dor)
                .max();
            match worst {
                None => (g.no_data, g.no_data, Role::NoData),
                Some(0) => (g.shades[0], " ", Role::Clear),
                Some(d) => (
                    ["0", "1", "2", "3", "4"][usize::from(d.min(4))],
                    " ",
                    [Role::Clear, Role::Low, Role::Mid, Role::Blocked, Role::Blocked][usize::from(d.min(4))],
                ),
            }
        }
        Layer::Wind => {
            let (mut su, mut sv, mut n) = (0.0, 0.0, 0usize);
            for c in cells.iter().map(cell_at) {
                if c.u_ms.is_finite() && c.v_ms.is_finite() {
                    su += c.u_ms;
                    sv += c.v_ms;
                    n += 1;
                }
            }
            if n == 0 {
                return (g.no_data, g.no_data, Role::NoData);
            }
            let (u, v) = (su / n as f64, sv / n as f64);
            let speed = u.hypot(v);
            if speed < CALM_MS {
                (g.calm, " ", Role::Clear)
            } else {
                let strong = speed >= STRONG_MS;
                let a = theme.arrow(wind_sector(u, v), strong);
                if strong {
                    (a, if theme.ascii { a } else { " " }, Role::Strong)
                } else {
                    (a, " ", Role::Label)
                }
            }
        }
        Layer::Soil => match &app.run.soil {
            Some(s) if s.erosion.len() == grid.n_cells() => {
                let worst = cells
                    .iter()
                    .map(|&(r, c)| s.class(s.erosion[r * grid.cols + c]))
                    .max()
                    .unwrap_or(0);
                let role = [Role::Clear, Role::Label, Role::Good, Role::Good, Role::Strong][worst];
                (g.shades[worst], g.shades[worst], role)
            }
            _ => (g.shades[0], g.shades[0], Role::Dim),
        },
        Layer::Drops => match &app.run.drops {
            Some(d) if d.counts.len() == grid.n_cells() => {
                let most = cells
                    .iter()
                    .map(|&(r, c)| d.class(r * grid.cols + c))
                    .max()
                    .unwrap_or(0);
                let role = [Role::Clear, Role::Label, Role::Good, Role::Good, Role::Strong][most];
                (g.shades[most], g.shades[most], role)
            }
            _ => (g.shades[0], g.shades[0], Role::Dim),
        },
    }
}

/// Per-cell marks of the overlays.
struct Marks {
    path: Vec<bool>,
    /// The arrival band of the best path's points (4D plans).
    arrival: Vec<Option<usize>>,
    optimum: Vec<bool>,
    hazard: Vec<bool>,
}

fn marks(app: &App, grid: &PlanningGrid) -> Marks {
    let n = grid.n_cells();
    let mut m = Marks {
        path: vec![false; n],
        arrival: vec![None; n],
        optimum: vec![false; n],
        hazard: vec![false; n],
    };
    if let Some(b) = &app.run.best {
        for &i in b.path.iter().filter(|&&i| i < n) {
            m.path[i] = true;
        }
        for (i, k) in app.arrival_bands(b).unwrap_or_default() {
            if i < n {
                m.arrival[i] = Some(k);
            }
        }
    }
    if app.show_optimum
        && let Some(o) = app.optimum_found()
    {
        for &i in o.path.iter().filter(|&&i| i < n) {
            m.optimum[i] = true;
        }
    }
    for &i in app.hazards.iter().filter(|&&i| i < n) {
        m.hazard[i] = true;
    }
    m
}

/// One block of the map as the overlay drawer sees it: which block, and
/// the grid cells (row, col) in it.
pub struct Block<'a> {
    pub bx: usize,
    pub by: usize,
    pub cells: &'a [(usize, usize)],
}

impl Block<'_> {
    /// Whether one of the block's cells is `target` (an index on `grid`).
    pub fn has(&self, grid: &PlanningGrid, target: usize) -> bool {
        self.cells.iter().any(|&(r, c)| r * grid.cols + c == target)
    }

    /// Whether `marks` (one per cell of `grid`) holds for one of its cells.
    pub fn any(&self, grid: &PlanningGrid, marks: &[bool]) -> bool {
        self.cells.iter().any(|&(r, c)| marks[r * grid.cols + c])
    }
}

/// Draws every block of `grid` laid out by `geom`: the layer's glyph,
/// under what `overlay` puts on the block, with the cursor's reverse video.
/// In wide mode the second column keeps the layer's glyph.
pub fn draw_blocks(
    app: &App,
    grid: &PlanningGrid,
    geom: &MapGeom,
    theme: &Theme,
    buf: &mut Buffer,
    overlay: impl Fn(&Block<'_>) -> Option<(&'static str, Role)>,
) {
    let mut cells = Vec::with_capacity(geom.k * geom.k);
    for by in 0..geom.disp_rows {
        for bx in 0..geom.disp_cols {
            cells.clear();
            cells.extend(geom.cells_of(bx, by));
            if cells.is_empty() {
                continue;
            }
            let (base, base2, layer_role) = layer_glyph(app, grid, theme, &cells);
            let block = Block { bx, by, cells: &cells };
            let (glyph, role) = overlay(&block).unwrap_or((base, layer_role));
            let cursor = app.cursor.is_some_and(|rc| cells.contains(&rc));
            let with_cursor = |s: Style| if cursor { s.patch(theme.style(Role::Cursor)) } else { s };
            // The patch: the overlay (or the layer's glyph) at the anchor,
            // the layer's second glyph elsewhere (a shade fills the patch;
            // an arrow or a digit shows once).
            let ((cx, cw), (ry, rh)) = (geom.col_span(bx), geom.row_span(by));
            let anchor = geom.anchor(bx, by);
            for y in geom.y0 + ry..geom.y0 + ry + rh {
                for x in geom.x0 + cx..geom.x0 + cx + cw {
                    if (x, y) == anchor {
                        put(buf, x, y, glyph, with_cursor(theme.style(role)));
                    } else {
                        put(buf, x, y, base2, with_cursor(theme.style(layer_role)));
                    }
                }
            }
        }
    }
}

/// Draws the map of `app.grid` into `area`; returns the geometry it chose.
pub fn render_map(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) -> Option<MapGeom> {
    let grid = app.map_grid()?.as_ref();
    let geom = MapGeom::fit(grid.rows, grid.cols, area)?;
    let g = theme.glyphs();
    let m = marks(app, grid);
    let shown = app.time_view.as_ref().map_or(0, |v| v.index);
    // A 4D plan's points by arrival: the earliest band in the block.
    let path_role = |b: &Block<'_>| {
        b.cells
            .iter()
            .filter_map(|&(r, c)| m.arrival.get(r * grid.cols + c).copied().flatten())
            .min()
            .map_or(Role::Path, |k| Role::Arrival {
                band: u8::try_from(k).unwrap_or(u8::MAX),
                shown: k == shown,
            })
    };
    draw_blocks(app, grid, &geom, theme, buf, |b| {
        if b.has(grid, grid.start) {
            Some((g.start, Role::Endpoint))
        } else if b.has(grid, grid.dest) {
            Some((g.dest, Role::Endpoint))
        } else {
            match (b.any(grid, &m.path), b.any(grid, &m.optimum)) {
                (true, true) => Some((g.both, path_role(b))),
                (true, false) => Some((g.path, path_role(b))),
                (false, true) => Some((g.optimum, Role::Optimum)),
                (false, false) if b.any(grid, &m.hazard) => Some((g.hazard, Role::Hazard)),
                _ => None,
            }
        }
    });
    Some(geom)
}

pub(crate) fn put(buf: &mut Buffer, x: u16, y: u16, sym: &str, style: Style) {
    if let Some(c) = buf.cell_mut((x, y)) {
        c.set_symbol(sym).set_style(style);
    }
}

/// The legend of the current layer, in the theme's glyphs.
pub fn legend(app: &App, theme: &Theme) -> Vec<(String, Role)> {
    let g = theme.glyphs();
    let s = &g.shades;
    let item = |glyph: &str, text: &str, role: Role| (format!("{glyph}{text}"), role);
    let mut v = match app.layer {
        Layer::Risk => vec![
            ("D".to_string(), Role::Label),
            item(s[0], "0", Role::Clear),
            item(s[1], "<=.5", Role::Low),
            item(s[2], "<=2", Role::Mid),
            item(s[3], ">2", Role::High),
            item(s[4], "no-fly", Role::Blocked),
        ],
        Layer::Icing => vec![
            ("Ic".to_string(), Role::Label),
            item(s[0], "0", Role::Clear),
            item(s[1], "<=25", Role::Low),
            item(s[2], "<=50", Role::Mid),
            item(s[4], ">50 no-fly", Role::Blocked),
        ],
        Layer::Dor => vec![
            ("DoR".to_string(), Role::Label),
            item(s[0], "0", Role::Clear),
            ("1 2".to_string(), Role::Mid),
            ("3 4 no-fly".to_string(), Role::Blocked),
        ],
        Layer::Wind => vec![
            ("wind".to_string(), Role::Label),
            item(theme.arrow(0, false), &format!("<{STRONG_MS:.0}m/s"), Role::Label),
            (
                format!(
                    "{}{}",
                    theme.arrow(0, true),
                    if theme.ascii {
                        format!("{} bold>={STRONG_MS:.0}", theme.arrow(0, true))
                    } else {
                        format!(">={STRONG_MS:.0}")
                    }
                ),
                Role::Strong,
            ),
            item(g.calm, "calm", Role::Clear),
        ],
        Layer::Soil => {
            if app.run.soil.is_some() {
                vec![
                    ("soil eroded".to_string(), Role::Label),
                    item(s[0], "none", Role::Clear),
                    (format!("{}{}{}quartiles", s[1], s[2], s[3]), Role::Good),
                    item(s[4], "most", Role::Strong),
                ]
            } else {
                vec![(format!("no soil from {}", app.run.algorithm.name()), Role::Dim)]
            }
        }
        Layer::Drops => {
            if app.run.drops.is_some() {
                vec![
                    ("drops passed".to_string(), Role::Label),
                    item(s[0], "none", Role::Clear),
                    (format!("{}{}{}quartiles", s[1], s[2], s[3]), Role::Good),
                    item(s[4], "most", Role::Strong),
                ]
            } else {
                vec![(format!("no drops from {}", app.run.algorithm.name()), Role::Dim)]
            }
        }
    };
    let mut out = overlays(app, theme);
    out.append(&mut v);
    out
}

/// The overlays' items, first in the planning legend: they are on the map
/// whatever the layer (with a link, the vehicle and its track, which in
/// flight the fly legend says; for a 4D plan, its arrival bands).
fn overlays(app: &App, theme: &Theme) -> Vec<(String, Role)> {
    let g = theme.glyphs();
    let item = |glyph: &str, text: &str, role: Role| (format!("{glyph}{text}"), role);
    let mut out = vec![
        item(g.path, "best", Role::Path),
        item(g.optimum, "opt", Role::Optimum),
        item(g.both, "both", Role::Path),
        item(g.hazard, "hazard", Role::Hazard),
    ];
    if app.link.is_some() && !app.flying() {
        let (vehicle, track) = theme.vehicle_glyphs();
        if app.link.as_ref().is_some_and(|l| l.stale()) {
            let mark = Theme::STALE_MARK;
            out.push(item(&format!("{vehicle}{mark}"), "stale", Role::Dim));
            out.push(item(track, "track", Role::Dim));
        } else {
            out.push(item(vehicle, "vehicle", Role::Strong));
            out.push(item(track, "track", Role::Strong));
        }
    }
    out.append(&mut arrival_legend(app, theme));
    out
}

/// The best path's arrival bands (4D plans): `arr` and, per product the
/// plan uses, the hour after take-off from which it is in force, in its
/// band's colour (the shown product's underlined); empty otherwise.
fn arrival_legend(app: &App, theme: &Theme) -> Vec<(String, Role)> {
    let Some(bands) = app.run.best.as_ref().and_then(|b| app.arrival_bands(b)) else {
        return vec![];
    };
    let products = app.plan_products();
    let last = bands.iter().map(|b| b.1).max().unwrap_or(0);
    let shown = app.time_view.as_ref().map_or(0, |v| v.index);
    let g = theme.glyphs();
    let mut out = vec![("arr".to_string(), Role::Label)];
    for (k, p) in products.iter().enumerate().take(last + 1) {
        out.push((
            format!("{}{:.0}h", g.path, p.1.max(0.0)),
            Role::Arrival {
                band: u8::try_from(k).unwrap_or(u8::MAX),
                shown: k == shown,
            },
        ));
    }
    out
}

/// A shorter legend of the layers whose full one is long (soil and drops:
/// `drops ·0 ░▒▓ █most`), for a narrow map pane; `None` for the others.
pub fn legend_short(app: &App, theme: &Theme) -> Option<Vec<(String, Role)>> {
    let s = &theme.glyphs().shades;
    let name = match app.layer {
        Layer::Soil if app.run.soil.is_some() => "soil",
        Layer::Drops if app.run.drops.is_some() => "drops",
        _ => return None,
    };
    let mut out = overlays(app, theme);
    out.extend([
        (name.to_string(), Role::Label),
        (format!("{}0", s[0]), Role::Clear),
        (format!("{}{}{}", s[1], s[2], s[3]), Role::Good),
        (format!("{}most", s[4]), Role::Strong),
    ]);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_prefers_full_resolution_then_square_cells() {
        let a = Rect::new(0, 0, 44, 20);
        let g = MapGeom::fit(20, 30, a).expect("fits");
        assert_eq!((g.k, g.wide, g.disp_cols, g.disp_rows), (1, false, 30, 20));
        let g = MapGeom::fit(20, 30, Rect::new(0, 0, 60, 40)).expect("fits");
        assert_eq!((g.k, g.wide), (1, true));
        assert_eq!(g.width(), 60);
        assert_eq!((g.x0, g.y0), (0, 10));
        let g = MapGeom::fit(81, 102, a).expect("fits");
        assert_eq!((g.k, g.wide, g.disp_cols, g.disp_rows), (5, true, 21, 17));
        assert_eq!(MapGeom::fit(10, 10, Rect::new(0, 0, 0, 5)), None);
    }

    #[test]
    fn a_small_grid_is_scaled_up_at_the_wide_aspect_and_patches_tile_the_drawing() {
        // The classroom's 20 x 32 grid in the map of a 120 x 40 screen.
        let a = Rect::new(0, 1, 83, 35);
        let g = MapGeom::fit(20, 32, a).expect("fits");
        assert_eq!((g.k, g.wide, g.disp_cols, g.disp_rows), (1, true, 32, 20));
        assert!(g.scaled_up(), "{g:?}");
        assert!(g.width() > 64 && g.height() > 20, "{g:?}");
        assert!(g.width() <= a.width && g.height() <= a.height);
        // Two columns a row, as at full scale, within a column's rounding.
        let aspect = f64::from(g.width()) / f64::from(g.height());
        assert!(
            (aspect - 2.0 * 32.0 / 20.0).abs() * f64::from(g.height()) <= 1.0,
            "{g:?}"
        );
        // Every terminal cell of the drawing belongs to one block, each
        // block's anchor is its own, and patches differ by a cell at most.
        let mut per_block = vec![0usize; 32 * 20];
        for y in g.y0..g.y0 + g.height() {
            for x in g.x0..g.x0 + g.width() {
                let (bx, by) = g.block_at(x, y).expect("covered");
                per_block[by * 32 + bx] += 1;
            }
        }
        assert!(per_block.iter().all(|&n| n >= 2));
        let (lo, hi) = (0..32)
            .map(|b| g.col_span(b).1)
            .fold((u16::MAX, 0), |(l, h), n| (l.min(n), h.max(n)));
        assert!(hi - lo <= 1, "{lo} {hi}");
        for r in 0..20 {
            for c in 0..32 {
                let (x, y) = g.screen_pos(r, c);
                assert_eq!(g.block_at(x, y), Some(g.block_of(r, c)));
            }
        }
        assert_eq!(g.block_at(g.x0 + g.width(), g.y0), None);
        // Not scaled up where the grid just fits.
        let g = MapGeom::fit(20, 30, Rect::new(0, 0, 60, 20)).expect("fits");
        assert!(!g.scaled_up() && g.width() == 60 && g.height() == 20);
    }

    #[test]
    fn north_is_up_and_blocks_cover_every_cell_once() {
        let g = MapGeom::fit(7, 9, Rect::new(3, 2, 4, 3)).expect("fits");
        assert_eq!(g.k, 3);
        // Row 0 (south) is on the last display line.
        assert_eq!(g.block_of(0, 0).1, g.disp_rows - 1);
        assert_eq!(g.block_of(6, 0).1, 0);
        let mut seen = vec![0; 63];
        for by in 0..g.disp_rows {
            for bx in 0..g.disp_cols {
                for (r, c) in g.cells_of(bx, by) {
                    assert_eq!(g.block_of(r, c), (bx, by));
                    seen[r * 9 + c] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }

    #[test]
    fn wind_sectors() {
        assert_eq!(wind_sector(10.0, 0.0), 0);
        assert_eq!(wind_sector(10.0, 10.0), 1);
        assert_eq!(wind_sector(0.0, 10.0), 2);
        assert_eq!(wind_sector(-10.0, 0.0), 4);
        assert_eq!(wind_sector(0.0, -10.0), 6);
        assert_eq!(wind_sector(10.0, -10.0), 7);
    }
}
