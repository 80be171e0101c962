//! The map's frame: latitude ticks left of the drawing, longitude ticks and
//! a scale bar (km) under it, where the pane has room. The frame takes a
//! gutter of columns on the left and a row at the bottom of the drawing
//! area; it is drawn only where the map keeps its scale with them (at most
//! a column and a row less of drawing, or a scaled-up map shrinking a
//! little), else it gives way and the map has the whole area.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

use super::map::MapGeom;
use super::theme::{Role, Theme};
use wxplan_core::grid::PlanningGrid;

/// How the frame lies in a drawing area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame {
    /// Where the map is drawn (the area less the gutter and the bottom row).
    pub inner: Rect,
    /// Columns of the latitude labels' gutter.
    pub gutter: u16,
}

/// Latitude steps, degrees, finest first.
const STEPS_DEG: [f64; 8] = [0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 45.0];
/// Scale bar lengths, km.
const BARS_KM: [f64; 12] = [
    1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0,
];

fn lat_label(lat: f64, step: f64) -> String {
    let h = if lat >= 0.0 { 'N' } else { 'S' };
    if step < 1.0 {
        format!("{:.1}{h}", lat.abs())
    } else {
        format!("{:.0}{h}", lat.abs())
    }
}

fn lon_label(lon: f64, step: f64) -> String {
    let h = if lon >= 0.0 { 'E' } else { 'W' };
    if step < 1.0 {
        format!("{:.1}{h}", lon.abs())
    } else {
        format!("{:.0}{h}", lon.abs())
    }
}

/// The grid's spacing in degrees along (lat, lon).
fn spacing(grid: &PlanningGrid) -> (f64, f64) {
    let d = |v: &[f64]| if v.len() > 1 { (v[1] - v[0]).abs() } else { 1.0 };
    (d(&grid.lat), d(&grid.lon))
}

/// The finest step whose ticks are at least `gap` terminal cells apart
/// when `per_deg` cells make a degree.
fn step_for(per_deg: f64, gap: f64) -> f64 {
    STEPS_DEG.iter().copied().find(|s| s * per_deg >= gap).unwrap_or(90.0)
}

/// Ticks of `values` (a coordinate per block, in order) at multiples of
/// `step`: (block, tick value), each tick at the block nearest to it and
/// within half a block.
fn ticks(values: &[f64], step: f64) -> Vec<(usize, f64)> {
    let Some((&first, &last)) = values.first().zip(values.last()) else {
        return vec![];
    };
    let (lo, hi) = (first.min(last), first.max(last));
    let half = if values.len() > 1 {
        (last - first).abs() / (values.len() - 1) as f64 / 2.0
    } else {
        0.5
    };
    let mut out = Vec::new();
    // Each value stands for its block, half a block either side of it.
    let mut t = ((lo - half) / step - 1e-9).ceil() * step;
    while t <= hi + half + 1e-9 {
        let best = values
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()));
        if let Some((i, v)) = best
            && (v - t).abs() <= half + 1e-9
        {
            out.push((i, t));
        }
        t += step;
    }
    out
}

/// The mean of some values (`None` for none).
fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (n, sum) = values.fold((0usize, 0.0), |(n, s), v| (n + 1, s + v));
    (n > 0).then(|| sum / n as f64)
}

/// The latitude labels' width for a grid (the widest label and a space).
pub fn gutter_for(grid: &PlanningGrid) -> u16 {
    let w = |lat: f64| lat_label(lat, 0.5).chars().count();
    let n = grid.lat.iter().map(|&l| w(l)).max().unwrap_or(4);
    (n + 1) as u16
}

/// Where the frame goes in `area`, or `None` where it does not fit
/// without changing the map's scale (see the module's notes).
pub fn frame(grid: &PlanningGrid, area: Rect) -> Option<Frame> {
    let full = MapGeom::fit(grid.rows, grid.cols, area)?;
    let gutter = gutter_for(grid);
    if area.width <= gutter + 2 || area.height < 4 {
        return None;
    }
    let inner = Rect::new(area.x + gutter, area.y, area.width - gutter, area.height - 1);
    let g = MapGeom::fit(grid.rows, grid.cols, inner)?;
    let same_scale = g.k == full.k && g.wide == full.wide;
    let small_cost = g.width() + 1 >= full.width() && g.height() + 1 >= full.height();
    (same_scale && (small_cost || full.scaled_up())).then_some(Frame { inner, gutter })
}

/// Draws the frame of a map drawn at `geom` (inside `f.inner`).
pub fn draw(grid: &PlanningGrid, geom: &MapGeom, theme: &Theme, buf: &mut Buffer) {
    let style = theme.style(Role::Dim);
    let (dlat, dlon) = spacing(grid);
    // Latitude: one value a block row (the middle of its cells, where a
    // block's glyph stands for all of them), north first.
    let lats: Vec<f64> = (0..geom.disp_rows)
        .filter_map(|by| mean(geom.cells_of(0, by).map(|(r, _)| grid.lat[r])))
        .collect();
    let rows_per_deg = f64::from(geom.height()) / (dlat * grid.rows as f64).max(1e-9);
    let step = step_for(rows_per_deg, 3.0);
    for (by, lat) in ticks(&lats, step) {
        let (x, y) = geom.anchor(0, by);
        let label = lat_label(lat, step);
        let n = label.chars().count() as u16;
        if let Some(x) = x.checked_sub(n + 1) {
            buf.set_string(x, y, format!("{label}-"), style);
        }
    }
    let y = geom.y0 + geom.height();
    let (x0, x1) = (geom.x0, geom.x0 + geom.width());
    // The scale bar at the right end of the bottom row.
    let mid = grid.lat[grid.rows / 2].to_radians().cos().abs();
    let km_per_col = dlon * grid.cols as f64 * 111.32 * mid / f64::from(geom.width()).max(1.0);
    let most = (f64::from(geom.width()) / 4.0).max(4.0);
    let bar = BARS_KM
        .iter()
        .copied()
        .rev()
        .find(|km| km / km_per_col <= most && km / km_per_col >= 3.0);
    let mut right = x1;
    if let Some(km) = bar {
        let n = (km / km_per_col).round() as usize;
        let (l, m, r) = if theme.ascii {
            ("|", "-", "|")
        } else {
            ("├", "─", "┤")
        };
        let text = format!("{l}{}{r} {km:.0} km", m.repeat(n.saturating_sub(2)));
        let w = text.chars().count() as u16;
        if w + 2 <= geom.width() {
            right = x1 - w;
            buf.set_string(right, y, text, style);
        }
    }
    // Longitude: one value a block column, west first; labels left of the
    // bar, a space apart, each starting at its block.
    let lons: Vec<f64> = (0..geom.disp_cols)
        .filter_map(|bx| mean(geom.cells_of(bx, 0).map(|(_, c)| grid.lon[c])))
        .collect();
    let cols_per_deg = f64::from(geom.width()) / (dlon * grid.cols as f64).max(1e-9);
    let step = step_for(cols_per_deg, 6.0);
    let mut free = x0;
    for (bx, lon) in ticks(&lons, step) {
        let (x, _) = geom.anchor(bx, 0);
        let label = format!("|{}", lon_label(lon, step));
        let n = label.chars().count() as u16;
        if x >= free && x + n < right {
            buf.set_string(x, y, label, style);
            free = x + n + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_fall_on_the_nearest_block_of_each_multiple() {
        let v: Vec<f64> = (0..20).map(|i| 43.0 + 0.5 * f64::from(i)).collect();
        let t = ticks(&v, 2.0);
        assert_eq!(t, vec![(2, 44.0), (6, 46.0), (10, 48.0), (14, 50.0), (18, 52.0)]);
        // North first works the same.
        let r: Vec<f64> = v.iter().rev().copied().collect();
        assert_eq!(ticks(&r, 5.0), vec![(15, 45.0), (5, 50.0)]);
        assert_eq!(step_for(2.0, 3.0), 2.0);
        assert_eq!(step_for(10.0, 3.0), 0.5);
        assert_eq!(lat_label(-30.0, 1.0), "30S");
        assert_eq!(lon_label(106.5, 0.5), "106.5E");
    }
}
