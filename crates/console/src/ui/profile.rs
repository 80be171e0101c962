//! The vertical profile pane (`V`): risk along the best path at each
//! flight level of `[route] levels_m` (a row a level, highest on top; a
//! column a stretch of the path from start to destination), in the product
//! the map shows, with the planned level drawn through it (the path glyph
//! in its arrival colour). Pure: drawn from the app's state.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::widgets::Widget;

use super::map::{put, risk_class, shade_role};
use super::theme::{Role, Theme};
use crate::app::App;

/// Columns of the level labels (`7500 `).
const LABEL_W: u16 = 6;

/// The point of the path drawn in column `x` of `width` (`n` points).
pub fn point_of_column(x: usize, width: usize, n: usize) -> usize {
    if width <= 1 || n <= 1 {
        return 0;
    }
    (x * (n - 1) + (width - 1) / 2) / (width - 1)
}

/// Draws the profile into `area` (its border included).
pub fn render_profile(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let Some(p) = &app.profile else {
        return;
    };
    // The product shown, as the map's title names it.
    let shown = super::map_time(app)
        .or_else(|| app.valid_time().map(|t| format!(" {}", crate::app::text::utc_short(t))))
        .unwrap_or_default();
    let title = [
        format!(" profile: risk D by level{shown} "),
        format!(" profile D{shown} "),
        " profile D ".to_string(),
    ]
    .into_iter()
    .find(|t| t.chars().count() + 2 <= usize::from(area.width))
    .unwrap_or_default();
    let block = theme.block(title, Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    let say = |buf: &mut Buffer, text: &str| {
        put_text(buf, inner.x, inner.y, inner.width, text, theme.style(Role::Dim));
    };
    let (Some(grids), Some(best)) = (&p.grids, &app.run.best) else {
        say(
            buf,
            if p.grids.is_none() {
                "building the levels' grids"
            } else {
                "no path yet"
            },
        );
        return;
    };
    let levels = p.levels_m.len();
    if inner.width <= LABEL_W || inner.height < 1 || grids.len() != levels {
        return;
    }
    let rows = (inner.height as usize).min(levels);
    // The highest levels that fit, highest on top.
    let top = levels - 1;
    let path = &best.path;
    let planned: Vec<usize> = match &best.timing {
        Some(t) => t.iter().map(|q| q.level).collect(),
        None => vec![wxplan_core::evolve::levels(&app.mission).1; path.len()],
    };
    let bands = app.arrival_bands(best).unwrap_or_default();
    let g = theme.glyphs();
    let width = usize::from(inner.width - LABEL_W);
    let n = path.len();
    for row in 0..rows {
        let level = top - row;
        let y = inner.y + row as u16;
        let label = format!("{:>5.0}", p.levels_m[level]);
        put_text(buf, inner.x, y, LABEL_W, &label, theme.style(Role::Label));
        for x in 0..width.min(n.max(1) * 4) {
            let i = point_of_column(x, width.min(n.max(1) * 4), n);
            let (Some(&cell), Some(grid)) = (path.get(i), grids.get(level)) else {
                continue;
            };
            let sx = inner.x + LABEL_W + x as u16;
            if planned.get(i) == Some(&level) {
                let role = bands.get(i).map_or(Role::Path, |&(_, k)| Role::Arrival {
                    band: u8::try_from(k).unwrap_or(u8::MAX),
                    shown: app.time_view.as_ref().map_or(0, |v| v.index) == k,
                });
                put(buf, sx, y, g.path, theme.style(role));
                continue;
            }
            match grid.cells.get(cell).and_then(risk_class) {
                Some(k) => put(buf, sx, y, g.shades[k], theme.style(shade_role(k))),
                None => put(buf, sx, y, g.no_data, theme.style(Role::NoData)),
            }
        }
    }
}

fn put_text(buf: &mut Buffer, x: u16, y: u16, width: u16, text: &str, style: ratatui::style::Style) {
    for (i, ch) in text.chars().take(usize::from(width)).enumerate() {
        let mut s = [0u8; 4];
        put(buf, x + i as u16, y, ch.encode_utf8(&mut s), style);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_run_from_the_start_to_the_destination() {
        assert_eq!(point_of_column(0, 10, 4), 0);
        assert_eq!(point_of_column(9, 10, 4), 3);
        let cols: Vec<usize> = (0..10).map(|x| point_of_column(x, 10, 4)).collect();
        assert!(cols.windows(2).all(|w| w[0] <= w[1]), "{cols:?}");
        for i in 0..4 {
            assert!(cols.contains(&i), "{cols:?}");
        }
        assert_eq!(point_of_column(0, 1, 5), 0);
    }
}
