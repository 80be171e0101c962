//! The console on the real stack: `missions/classroom.toml`, its weather
//! source and the real planners, at a fixed seed and iteration count.
//!
//! These snapshots follow the planners and the weather: when either
//! changes, review and accept them in one step
//! (`INSTA_UPDATE=always cargo test --test console_classroom`, or
//! `cargo insta accept`). Until `missions/classroom.toml` exists on this
//! branch a stand-in of the same shape (30 x 20 cells) is used, and says so.

mod common;

use std::path::Path;

use common::{assert_path_glyphs, run_script};
use wxplan::app::config::Config;
use wxplan::mission::Mission;
use wxplan::tui::{self, Engine, Prepared, Runtime};
use wxplan::ui::Theme;

const STAND_IN: &str = r#"
name = "classroom"
description = "stand-in for missions/classroom.toml: 30 x 20 cells"
[route]
start = { name = "A", lat = 26.0, lon = 101.0 }
dest = { name = "B", lat = 33.5, lon = 113.5 }
[grid]
lat_min = 25.0
lat_max = 34.5
lon_min = 100.0
lon_max = 114.5
resolution_deg = 0.5
[iiwd]
i_max = 40
"#;

fn classroom() -> Mission {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/classroom.toml");
    let m = if path.exists() {
        Mission::load(&path)
    } else {
        eprintln!("missions/classroom.toml is missing: using the stand-in mission");
        Mission::parse(STAND_IN, "classroom (stand-in)")
    };
    m.unwrap_or_else(|e| panic!("{e}"))
}

fn classroom_runtime(size: (u16, u16), ascii: bool) -> Runtime {
    let mission = classroom();
    let engine = Engine::for_mission(&mission).unwrap_or_else(|e| panic!("{e}"));
    let config = Config::default();
    let p = Prepared {
        mission,
        settings: config.settings.clone(),
        config,
        theme: Theme {
            ascii,
            color: true,
            light: false,
        },
        seed: 1,
    };
    tui::runtime(&p, engine, size, true)
}

#[test]
fn classroom_main_screen() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = classroom_runtime((w, h), false);
        let text = run_script(&mut rt, "wait-iter 20\n");
        assert!(text.contains("classroom"), "{text}");
        assert_path_glyphs(&rt, w, h);
        // At 80x24 the frame would cost the map its scale: it gives way.
        assert_eq!(w > 80, text.contains("N-") && text.contains(" km"), "{text}");
        insta::assert_snapshot!(format!("classroom_main_{w}x{h}"), text);
    }
}

#[test]
fn classroom_ascii() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = classroom_runtime((w, h), true);
        let text = run_script(&mut rt, "wait-iter 20\n");
        assert!(text.is_ascii(), "{text}");
        assert_path_glyphs(&rt, w, h);
        insta::assert_snapshot!(format!("classroom_ascii_{w}x{h}"), text);
    }
}

/// The 20 x 32 classroom fills a 120 x 40 screen's map pane: each grid
/// cell takes a patch of terminal cells at the map's two-columns-a-row
/// aspect; the path's marks stay one a cell, and the cursor and the
/// inspector still go a grid cell at a time.
#[test]
fn classroom_scaled_up_at_120x40() {
    let (w, h) = (120, 40);
    let mut rt = classroom_runtime((w, h), false);
    let text = run_script(&mut rt, "wait-iter 20\n");
    let area = ratatui::layout::Rect::new(0, 0, w, h);
    let mut buf = ratatui::buffer::Buffer::empty(area);
    let geom = wxplan::ui::draw(&rt.app, &rt.keymap, &rt.theme, area, &mut buf).expect("a map");
    let grid = rt.app.grid.clone().expect("a grid");
    assert_eq!((geom.k, geom.disp_cols, geom.disp_rows), (1, grid.cols, grid.rows));
    assert!(geom.scaled_up(), "{geom:?}");
    // Bigger than the 64 x 20 of one glyph pair a cell, in both axes.
    assert!(
        geom.width() > 2 * grid.cols as u16 && geom.height() > grid.rows as u16,
        "{geom:?}"
    );
    assert_path_glyphs(&rt, w, h);
    // Framed: latitude ticks left of the map, longitude ticks and a scale
    // bar under it.
    for want in ["48N-", "44N-", "|92E", "|100E", "0 km"] {
        assert!(text.contains(want), "{want}:\n{text}");
    }
    insta::assert_snapshot!("classroom_main_120x40", text);

    // The cursor moves a grid cell; its reverse video covers the patch.
    let (r0, c0) = rt.app.cursor.expect("a cursor");
    let text = run_script(&mut rt, "right\ni\n");
    assert_eq!(rt.app.cursor, Some((r0, c0 + 1)));
    assert!(text.contains(&format!("r{r0} c{}", c0 + 1)), "{text}");
    let mut buf = ratatui::buffer::Buffer::empty(area);
    let geom = wxplan::ui::draw(&rt.app, &rt.keymap, &rt.theme, area, &mut buf).expect("a map");
    let reversed = |x: u16, y: u16| {
        buf[(x, y)]
            .style()
            .add_modifier
            .contains(ratatui::style::Modifier::REVERSED)
    };
    let block = geom.block_of(r0, c0 + 1);
    let mut patch = 0;
    for y in geom.y0..geom.y0 + geom.height() {
        for x in geom.x0..geom.x0 + geom.width() {
            let on = geom.block_at(x, y) == Some(block);
            assert_eq!(reversed(x, y), on, "({x}, {y})");
            patch += usize::from(on);
        }
    }
    assert!(patch > 2, "the cursor's patch is {patch} cells");
    insta::assert_snapshot!("classroom_inspector_120x40", text);
}

#[test]
fn classroom_is_the_same_for_the_same_seed() {
    let script = "wait-iter 10\nm\nwait-iter 20\n";
    let a = run_script(&mut classroom_runtime((100, 30), false), script);
    let b = run_script(&mut classroom_runtime((100, 30), false), script);
    assert_eq!(a, b);
}

#[test]
fn the_soil_layer_grades_the_real_run_in_every_shade() {
    let mut rt = classroom_runtime((120, 40), false);
    let text = run_script(&mut rt, "wait-iter 20\nm\nm\nm\nm\n");
    assert_eq!(rt.app.layer, wxplan::app::Layer::Soil);
    let g = rt.theme.glyphs();
    let geom = wxplan::ui::draw(
        &rt.app,
        &rt.keymap,
        &rt.theme,
        ratatui::layout::Rect::new(0, 0, 120, 40),
        &mut ratatui::buffer::Buffer::empty(ratatui::layout::Rect::new(0, 0, 120, 40)),
    )
    .expect("a map");
    let map: String = text
        .lines()
        .skip(usize::from(geom.y0))
        .take(usize::from(geom.height()))
        .map(|l| {
            l.chars()
                .skip(usize::from(geom.x0))
                .take(usize::from(geom.width()))
                .collect::<String>()
        })
        .collect();
    // Graded by the run's quantiles: every shade is in use, not two.
    for shade in &g.shades[1..] {
        assert!(map.contains(shade), "{shade} missing from the soil layer:\n{text}");
    }
    // And the inspector shows the cell's outgoing soil.
    let text = run_script(&mut rt, "i\n");
    assert!(text.contains("soil out"), "{text}");
}

/// The drops layer: how many of the current iteration's drops passed each
/// cell, every drop from the start, and more of them on the best path than
/// elsewhere once the soil has eroded; with `n` one iteration at a time.
#[test]
fn the_drops_layer_shows_where_the_iterations_drops_went() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = classroom_runtime((w, h), false);
        let text = run_script(&mut rt, "wait-iter 20\nspace\nm\nm\nm\nm\nm\n");
        assert_eq!(rt.app.layer, wxplan::app::Layer::Drops);
        assert!(text.starts_with(" drops "), "{text}");
        // Its legend, whole: in full where the map pane has room, else short.
        let legend = if w < 160 {
            "drops ·0 ░▒▓ █most"
        } else {
            "drops passed ·none ░▒▓quartiles █most"
        };
        assert!(text.contains(legend), "{text}");
        insta::assert_snapshot!(format!("classroom_drops_{w}x{h}"), text);
        let grid = rt.app.grid.clone().expect("a grid");
        let d = rt.app.run.drops.clone().expect("drops from IIWD");
        assert_eq!(d.counts.len(), grid.n_cells());
        let n_iwd = rt.app.mission.iiwd.n_iwd as u32;
        assert_eq!(d.counts[grid.start], n_iwd, "every drop leaves the start");
        assert!(d.counts.iter().all(|&c| c <= n_iwd));
        assert_eq!(d.class(grid.start), 4);
        let best = rt.app.run.best.clone().expect("a best path").path;
        let mean = |cells: &mut dyn Iterator<Item = usize>| {
            let v: Vec<f64> = cells.map(|c| f64::from(d.counts[c])).collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        let on = mean(&mut best.iter().copied());
        let off = mean(&mut (0..grid.n_cells()).filter(|c| d.counts[*c] > 0 && !best.contains(c)));
        assert!(on > off, "on the best path {on:.1} drops a cell, elsewhere {off:.1}");
        // `n` steps one iteration: the layer shows that iteration's drops.
        let before = rt.app.run.iteration;
        run_script(&mut rt, "n\nwait-iter 21\n");
        assert_eq!(rt.app.run.iteration, before + 1);
        assert_eq!(rt.app.run.drops.as_ref().map(|d| d.counts[grid.start]), Some(n_iwd));
        // The inspector counts the drops that passed the cursor's cell, its
        // line first on the drops layer (at 80x24 the inspector is short).
        let d = rt.app.run.drops.clone().expect("drops");
        let mut seen = Vec::new();
        for keys in ["i\n", "right\n", "right\n", "down\n"] {
            let text = run_script(&mut rt, keys);
            let (r, c) = rt.app.cursor.expect("a cursor");
            let n = d.counts[r * grid.cols + c];
            let want = format!("drops    {n} of {n_iwd}  this iteration");
            assert!(text.contains(&want), "{want}:\n{text}");
            seen.push(n);
        }
        assert!(seen.iter().any(|&n| n != seen[0]) || seen[0] > 0, "{seen:?}");
        run_script(&mut rt, "i\n");
    }
}

// docs/classroom.md is lessons/classroom.toml and its `--check` output:
// tests/lessons.rs replays and compares it.

/// `mouse = true`: a left click on the map puts the cursor on the cell
/// drawn there (every cell of the scaled-up classroom at 120x40, and at
/// 80x24 where it is drawn a glyph a cell); a click off the map, or under
/// the help, leaves the cursor where it was. The config key parses.
#[test]
fn a_click_on_the_map_puts_the_cursor_on_that_cell() {
    use ratatui::buffer::Buffer;
    use ratatui::layout::Rect;
    use wxplan::tui::Msg;
    let c = Config::parse("mouse = true\n", "console.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(c.settings.mouse);
    assert!(
        !Config::default().settings.mouse,
        "off by default: copy and paste over SSH"
    );
    for (w, h) in [(120, 40), (80, 24)] {
        let mut rt = classroom_runtime((w, h), false);
        run_script(&mut rt, "wait-iter 1\n");
        let area = Rect::new(0, 0, w, h);
        let mut buf = Buffer::empty(area);
        let geom = wxplan::ui::draw(&rt.app, &rt.keymap, &rt.theme, area, &mut buf).expect("the map is drawn");
        let (rows, cols) = (geom.rows, geom.cols);
        let mut clicked = 0;
        for row in (0..rows).step_by(3) {
            for col in (0..cols).step_by(5) {
                let (x, y) = geom.screen_pos(row, col);
                rt.handle(Msg::Click {
                    x,
                    y,
                    width: w,
                    height: h,
                });
                let got = rt.app.cursor.expect("a cursor after a click");
                assert_eq!(
                    geom.block_of(got.0, got.1),
                    geom.block_of(row, col),
                    "{w}x{h}: clicked r{row} c{col}"
                );
                if geom.k == 1 {
                    assert_eq!(got, (row, col), "{w}x{h}");
                }
                clicked += 1;
            }
        }
        assert!(clicked > 20, "{clicked}");
        let before = rt.app.cursor;
        // The status line is not the map.
        rt.handle(Msg::Click {
            x: 1,
            y: h - 2,
            width: w,
            height: h,
        });
        assert_eq!(rt.app.cursor, before);
        // Under the help nothing is clicked.
        run_script(&mut rt, "?\n");
        let (x, y) = geom.screen_pos(0, 0);
        rt.handle(Msg::Click {
            x,
            y,
            width: w,
            height: h,
        });
        assert_eq!(rt.app.cursor, before, "{w}x{h}");
    }
}
