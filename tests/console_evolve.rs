//! The console on a mission that plans in 4D (evolving weather): `t` / `T`
//! step the map through the products the plan flies through, and the best
//! path's points are coloured by the product in force at their arrival.
//! The real stack (synthetic weather, IIWD on the time-dependent graph) at
//! a fixed seed; a frozen mission's `t` only says it has one product.

mod common;

use common::{assert_path_glyphs, fixture_runtime, mission_runtime, run_script};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use wxplan::mission::Mission;
use wxplan::tui::Runtime;
use wxplan::ui::{self, palette::ARRIVAL_BANDS, palette::DARK, palette::Role};

/// About 940 km at 120 km/h airspeed, taking off on a product: 5-6 h over
/// the synthetic products of 00, 03 and 06Z.
const EVOLVING: &str = r#"
name = "evolving"
[route]
start = { name = "A", lat = 25.0, lon = 102.5 }
dest = { name = "B", lat = 29.0, lon = 110.0 }
altitude_m = 6000.0
takeoff = 2020-05-26T00:00:00Z
[grid]
resolution_deg = 0.5
margin_deg = 1.0
[uav]
airspeed_kmh = 120.0
[iiwd]
n_iwd = 20
i_max = 20
[planning]
weather = "evolving"
"#;

fn runtime(text: &str, size: (u16, u16)) -> Runtime {
    let mission = Mission::parse(text, "evolving.toml").unwrap_or_else(|e| panic!("{e}"));
    mission_runtime(mission, size)
}

fn map_title(text: &str) -> &str {
    text.lines().next().unwrap_or_default()
}

/// Every point of the best path off the endpoints is drawn in the colour
/// of the product in force at its arrival (each cell its own block here);
/// returns the bands seen.
fn assert_arrival_colours(rt: &Runtime, w: u16, h: u16) -> Vec<usize> {
    let app = &rt.app;
    let grid = app.map_grid().expect("a grid");
    let best = app.run.best.as_ref().expect("a best path");
    let timing = best.timing.as_ref().expect("a 4D plan carries its times");
    assert_eq!(timing.len(), best.path.len());
    assert!(timing.windows(2).all(|p| p[0].t_h < p[1].t_h), "{timing:?}");
    let products = app.plan_products();
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let geom = ui::draw(app, &rt.keymap, &rt.theme, area, &mut buf).expect("a map");
    assert_eq!(geom.k, 1, "one cell a block: {geom:?}");
    let mut bands = Vec::new();
    for p in timing {
        if p.cell == grid.start || p.cell == grid.dest {
            continue;
        }
        let band = products.iter().rposition(|q| q.1 <= p.t_h).expect("in force");
        let (x, y) = geom.screen_pos(p.cell / grid.cols, p.cell % grid.cols);
        let fg = buf[(x, y)].fg;
        assert_eq!(
            Some(fg),
            DARK.look(Role::Arrival {
                band: (band % usize::from(ARRIVAL_BANDS)) as u8,
                shown: false
            })
            .style()
            .fg,
            "point {p:?} at ({x},{y}) arrives in band {band}"
        );
        bands.push(band);
    }
    bands.dedup();
    bands
}

#[test]
fn t_steps_the_map_through_the_products_the_plan_flies_through() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = runtime(EVOLVING, (w, h));
        let text = run_script(&mut rt, "wait-done\n");
        let arrival = rt
            .app
            .run
            .best
            .as_ref()
            .and_then(|b| b.timing.as_ref())
            .and_then(|t| t.last())
            .map(|p| p.t_h);
        let arrival = arrival.expect("a 4D plan");
        assert!(arrival > 3.0 && arrival < 6.0, "{arrival}");
        // Take-off's product, named in the map's title.
        assert!(map_title(&text).contains("05-26 00:00Z +0h"), "{text}");
        assert!(text.contains("arr ●0h ●3h"), "{text}");
        assert_path_glyphs(&rt, w, h);
        if w == 160 {
            assert_eq!(assert_arrival_colours(&rt, w, h), vec![0, 1]);
        }
        // Forward: the product of 03Z, built and shown.
        let text = run_script(&mut rt, "t\n");
        let v = rt.app.time_view.as_ref().expect("a time view");
        assert_eq!((v.index, v.hours), (1, 3.0));
        let shown = rt.app.map_grid().expect("a grid").params.valid_time;
        assert_eq!(shown, rt.app.valid_times[v.product]);
        assert_eq!(shown.to_rfc3339(), "2020-05-26T03:00:00+00:00");
        assert!(map_title(&text).contains("05-26 03:00Z +3h"), "{text}");
        assert!(
            text.contains("map: valid 2020-05-26 03:00Z, +3.0 h (2 of 3 the plan uses)"),
            "{text}"
        );
        assert_path_glyphs(&rt, w, h);
        insta::assert_snapshot!(format!("evolve_t_{w}x{h}"), text);
        // 06Z is the last product the flight's winds reach; past it, a word.
        let text = run_script(&mut rt, "t\nt\n");
        assert_eq!(rt.app.time_view.as_ref().map(|v| v.index), Some(2));
        assert!(map_title(&text).contains("05-26 06:00Z +6h"), "{text}");
        assert!(text.contains("the last product the plan uses (3 of 3)"), "{text}");
        // Back to take-off's, and no further.
        let text = run_script(&mut rt, "T\nT\nT\n");
        assert_eq!(rt.app.time_view.as_ref().map(|v| v.index), Some(0));
        assert!(map_title(&text).contains("05-26 00:00Z +0h"), "{text}");
        assert!(text.contains("the first product the plan uses (1 of 3)"), "{text}");
        // A replan shows take-off's product again.
        let text = run_script(&mut rt, "t\nr\nwait-done\n");
        assert!(rt.app.time_view.is_none());
        assert!(map_title(&text).contains("05-26 00:00Z +0h"), "{text}");
    }
}

#[test]
fn a_frozen_plan_has_one_product_and_t_says_so() {
    // 2D on the fixture: nothing to step, the screen stays as it was.
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    let before = run_script(&mut rt, "wait-done\n");
    let after = run_script(&mut rt, "t\n");
    assert!(after.contains("the plan is frozen: one product"), "{after}");
    assert!(rt.app.time_view.is_none());
    let body = |s: &str| s.lines().take(22).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&before), body(&after));
    assert!(!after.contains("arr "), "{after}");
    // Levels on frozen weather: 3D, still one product.
    let levels = EVOLVING
        .replace("weather = \"evolving\"", "weather = \"frozen\"")
        .replace(
            "altitude_m = 6000.0",
            "altitude_m = 6000.0\nlevels_m = [4500.0, 6000.0, 7500.0]",
        );
    let mut rt = runtime(&levels, (80, 24));
    run_script(&mut rt, "wait-done\n");
    let text = run_script(&mut rt, "T\n");
    assert!(text.contains("the plan is frozen: one product"), "{text}");
    assert!(!map_title(&text).contains("+0h"), "{text}");
}

/// The evolving mission with three levels to choose from.
fn levels_mission() -> String {
    EVOLVING.replace(
        "altitude_m = 6000.0",
        "altitude_m = 6000.0\nlevels_m = [4500.0, 6000.0, 7500.0]\nmax_level_changes = 2",
    )
}

/// The profile pane's inside, as the screen shows it.
fn profile_inner(rt: &Runtime, w: u16, h: u16) -> Rect {
    let panes = ui::layout(&rt.app, Rect::new(0, 0, w, h));
    let c = panes.chart;
    Rect::new(c.x + 1, c.y + 1, c.width - 2, c.height - 2)
}

#[test]
fn the_profile_shows_risk_at_each_level_with_the_planned_level_through_it() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = runtime(&levels_mission(), (w, h));
        let text = run_script(&mut rt, "wait-done\nV\n");
        let p = rt.app.profile.as_ref().expect("the profile is on");
        let grids = p.grids.as_ref().expect("the levels' grids are built");
        assert_eq!(grids.len(), 3);
        for (g, z) in grids.iter().zip([4500.0, 6000.0, 7500.0]) {
            assert_eq!(g.params.altitude_m, z);
        }
        assert!(text.contains("profile"), "{text}");
        insta::assert_snapshot!(format!("evolve_profile_{w}x{h}"), text);
        // Each column: the path glyph on the planned level's row alone.
        let best = rt.app.run.best.as_ref().expect("a plan");
        let timing = best.timing.as_ref().expect("times and levels");
        let area = Rect::new(0, 0, w, h);
        let mut buf = Buffer::empty(area);
        ui::draw(&rt.app, &rt.keymap, &rt.theme, area, &mut buf);
        let inner = profile_inner(&rt, w, h);
        let g = rt.theme.glyphs();
        let labels: Vec<String> = (0..3)
            .map(|r| {
                (0..5)
                    .map(|x| buf[(inner.x + x, inner.y + r)].symbol().to_string())
                    .collect()
            })
            .collect();
        assert_eq!(labels, [" 7500", " 6000", " 4500"]);
        let cols = usize::from(inner.width - 6).min(timing.len() * 4);
        for x in 0..cols {
            let i = ui::profile::point_of_column(x, cols, timing.len());
            let on: Vec<u16> = (0..3)
                .filter(|&r| buf[(inner.x + 6 + x as u16, inner.y + r)].symbol() == g.path)
                .collect();
            assert_eq!(
                on,
                vec![2 - timing[i].level as u16],
                "column {x}, point {i}: {:?}",
                timing[i]
            );
        }
        // t: the profile follows the product the map shows.
        run_script(&mut rt, "t\n");
        let v = rt.app.time_view.as_ref().expect("a time view");
        let p = rt.app.profile.as_ref().expect("still on");
        assert!(p.keys.iter().all(|k| k.product == v.product), "{:?}", p.keys);
        assert!(
            p.grids
                .as_ref()
                .is_some_and(|g| g.iter().all(|g| g.params.valid_time == rt.app.valid_times[v.product]))
        );
        // V again: off, the chart is back.
        let text = run_script(&mut rt, "V\n");
        assert!(rt.app.profile.is_none());
        assert!(!text.contains(" profile"), "{text}");
    }
}

#[test]
fn one_flight_level_has_no_profile_and_shift_v_says_so() {
    let mut rt = runtime(EVOLVING, (80, 24));
    let text = run_script(&mut rt, "wait-done\nV\n");
    assert!(rt.app.profile.is_none());
    assert!(text.contains("one flight level (6000 m): [route] levels_m"), "{text}");
}
