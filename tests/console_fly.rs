//! Fly mode on the real stack: `missions/kmg-dlc.toml` with and without
//! the hazards demo (`missions/kmg-dlc-hazards.toml`), the synthetic
//! weather, IIWD and the flight simulator, at a fixed seed; and the status
//! line's weather product (issue 6) on the synthetic source and the GFS file.
//!
//! The snapshots follow the planners, the weather and the flight: when one
//! of them changes, review and accept them in one step
//! (`INSTA_UPDATE=always cargo test --test console_fly`). The other
//! assertions check properties: glyphs on the flown cells and the cores,
//! arrows from the UAV, a hazard placed ahead avoided.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::run_script;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use wxplan::app::FlightSnapshot;
use wxplan::app::config::Config;
use wxplan::app::fly::{CORE_FRACTION, HAZARD_RADII_KM, placement_refusal};
use wxplan::flight::{End, Events, Mode as FlightMode, Reason};
use wxplan::grid::haversine_km;
use wxplan::mission::Mission;
use wxplan::tui::script::{Item, Problem, run_item};
use wxplan::tui::{self, Engine, Prepared, Runtime};
use wxplan::ui::{self, Theme, fly};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn load(mission: &str) -> Mission {
    Mission::load(&repo(mission)).unwrap_or_else(|e| panic!("{e}"))
}

fn console(mission: Mission, events: Option<&str>, size: (u16, u16), ascii: bool) -> Runtime {
    let events = match events {
        Some(e) => Events::load(&repo(e), mission.grid_bounds()).unwrap_or_else(|e| panic!("{e}")),
        None => Events::default(),
    };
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
    let mut rt = tui::runtime(&p, engine, size, true);
    rt.set_events(events);
    rt
}

fn hazards_demo(size: (u16, u16), ascii: bool) -> Runtime {
    console(
        load("missions/kmg-dlc.toml"),
        Some("missions/kmg-dlc-hazards.toml"),
        size,
        ascii,
    )
}

fn flight(rt: &Runtime) -> &FlightSnapshot {
    rt.app.flight().expect("a flight snapshot")
}

/// Checks the fly-mode map glyph by glyph against the snapshot it draws:
/// the UAV at its cell; core glyphs exactly on blocks holding a cell within
/// an active hazard's core (but the UAV's and the endpoints'); track glyphs
/// exactly on blocks holding a flown cell (where nothing drawn above the
/// track — a core, an arrow, a replan mark — takes the block); and, while a
/// hazard is sensed, each force's arrow on the first block off the UAV's in
/// the force's direction that is not a core's, in its glyph for that
/// direction. Returns how many flown blocks show the track.
fn assert_flight_glyphs(rt: &Runtime, w: u16, h: u16) -> usize {
    let app = &rt.app;
    let s = flight(rt);
    let grid = &s.grid;
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let geom = ui::draw(app, &rt.keymap, &rt.theme, area, &mut buf).expect("a map");
    let g = fly::glyphs(&rt.theme);
    let pg = rt.theme.glyphs();
    let n = grid.n_cells();
    // The flown cells are the track's points.
    assert_eq!(s.cells.len(), s.report.track.len());
    for (c, p) in s.cells.iter().zip(&s.report.track) {
        assert_eq!(grid.nearest_cell(p.lat, p.lon), Some(*c), "{p:?}");
    }
    let mut flown = vec![false; n];
    for &c in &s.cells {
        flown[c] = true;
    }
    let mut replan = vec![false; n];
    for r in &s.report.replans {
        replan[grid.nearest_cell(r.lat, r.lon).expect("on the grid")] = true;
    }
    let mut core = vec![false; n];
    for hz in s.hazards.iter().filter(|hz| hz.active(s.t_h)) {
        let (hl, ho) = hz.centre(s.t_h);
        for (i, c) in core.iter_mut().enumerate() {
            let (la, lo) = grid.latlon(i);
            *c |= haversine_km(la, lo, hl, ho) <= hz.core_km;
        }
    }
    let cells_of =
        |(bx, by): (usize, usize)| -> Vec<usize> { geom.cells_of(bx, by).map(|(r, c)| r * grid.cols + c).collect() };
    let core_block = |b: (usize, usize)| cells_of(b).iter().any(|&i| core[i]);
    let sym_at = |b: (usize, usize)| {
        let (r0, c0) = grid.rc(cells_of(b)[0]);
        buf[geom.screen_pos(r0, c0)].symbol().to_string()
    };
    let arrows = fly::arrows(s, grid, &geom, &rt.theme, &core_block);
    let mut shown = 0;
    for by in 0..geom.disp_rows {
        for bx in 0..geom.disp_cols {
            let cells = cells_of((bx, by));
            let sym = sym_at((bx, by));
            let sym = sym.as_str();
            let in_core = core_block((bx, by));
            if cells.contains(&s.cell) {
                assert_eq!(sym, g.uav, "the UAV's block ({bx},{by})");
                continue;
            }
            if cells.contains(&grid.start) || cells.contains(&grid.dest) {
                assert!(sym == pg.start || sym == pg.dest, "({bx},{by}) shows {sym:?}");
                continue;
            }
            assert_eq!(
                sym == g.core,
                in_core,
                "block ({bx},{by}) shows {sym:?}; in a core: {in_core}"
            );
            if in_core {
                continue;
            }
            if let Some((_, glyph, _)) = arrows.iter().rev().find(|(b, ..)| *b == (bx, by)) {
                assert_eq!(sym, *glyph, "arrow at ({bx},{by})");
                continue;
            }
            if cells.iter().any(|&i| replan[i]) {
                assert_eq!(sym, g.replan, "replan mark at ({bx},{by})");
                continue;
            }
            let on_track = cells.iter().any(|&i| flown[i]);
            assert_eq!(
                sym == g.track,
                on_track,
                "block ({bx},{by}) shows {sym:?}; flown: {on_track}"
            );
            shown += usize::from(on_track);
        }
    }
    if let Some(f) = s.forces {
        let (r, c) = grid.rc(s.cell);
        let from = geom.block_of(r, c);
        // Later arrows are drawn over earlier ones: resultant over repulsion
        // over attraction.
        let mut taken: Vec<(usize, usize)> = Vec::new();
        for (v, set) in [
            (f.resultant, &g.resultant),
            (f.repulsion, &g.repulsion),
            (f.attraction, &g.attraction),
        ] {
            let dir = fly::grid_dir(grid, s.cell, v);
            let glyph = set[fly::sector(dir.0, dir.1)];
            let line = fly::arrow_blocks(&geom, from, dir, 2 * fly::ARROW_MAX);
            let Some(&b) = line.iter().find(|b| !core_block(**b)) else {
                continue;
            };
            let cells = cells_of(b);
            let endpoint = cells.contains(&grid.start) || cells.contains(&grid.dest);
            if !endpoint && !taken.contains(&b) {
                assert_eq!(sym_at(b), glyph, "first arrow block {b:?} of {v:?}");
            }
            taken.push(b);
        }
    }
    shown
}

#[test]
fn fly_mode_snapshots_on_the_hazards_demo() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = hazards_demo((w, h), false);
        let text = run_script(&mut rt, "p\nwait-avoid\n");
        let s = flight(&rt);
        assert_eq!(s.mode, FlightMode::Avoid);
        assert!(s.forces.is_some(), "avoiding without forces");
        assert!(text.contains("avoid: potential field"), "{text}");
        assert!(text.contains("attraction") && text.contains("repulsion") && text.contains("resultant"));
        assert!(text.contains("flying"), "{text}");
        // At 80x24 a glyph is 5x5 cells and the arrows cover part of the track.
        assert!(assert_flight_glyphs(&rt, w, h) > usize::from(w > 80) * 3, "{text}");
        insta::assert_snapshot!(format!("fly_avoid_{w}x{h}"), text);
    }
}

#[test]
fn fly_mode_in_ascii() {
    let mut rt = hazards_demo((80, 24), true);
    let text = run_script(&mut rt, "p\nwait-avoid\n");
    assert!(text.is_ascii(), "{text}");
    assert!(assert_flight_glyphs(&rt, 80, 24) > 0);
    insta::assert_snapshot!("fly_avoid_ascii_80x24", text);
}

#[test]
fn the_hazards_demo_flies_to_the_end_with_its_glyphs_in_place() {
    let mut rt = hazards_demo((160, 48), false);
    let mut replans_seen = 0;
    run_script(&mut rt, "p\n");
    // Through the flight, a few hours at a time.
    for t in [3.0, 6.0, 9.0, 12.0] {
        run_script(&mut rt, &format!("wait-flight-h {t}\n"));
        let s = flight(&rt);
        assert!(s.t_h >= t);
        assert!(s.report.replans.len() >= replans_seen);
        replans_seen = s.report.replans.len();
        assert_flight_glyphs(&rt, 160, 48);
        assert_flight_glyphs(&rt, 80, 24);
    }
    let text = run_script(&mut rt, "wait-flight\n");
    let s = flight(&rt);
    assert_eq!(s.end, Some(End::Reached));
    assert_eq!(s.cell, s.grid.dest);
    assert!(s.report.hazards.iter().all(|h| !h.entered_core));
    assert!(text.contains("reached"), "{text}");
    // Each hazard and the replans are listed.
    for h in &s.report.hazards {
        assert!(text.contains(&h.name), "{} not listed\n{text}", h.name);
    }
    assert!(s.report.replans.iter().any(|r| r.reason != Reason::Forecast));
    assert_flight_glyphs(&rt, 160, 48);
    // Earlier plans are drawn faded: the old-plan glyph is on screen.
    assert!(s.plans.len() > 2);
    assert!(text.contains(fly::UNICODE.old_plan), "{text}");
}

/// Keys that move the cursor from where it is to `target`.
fn keys_to(rt: &Runtime, target: (usize, usize)) -> String {
    let (r, c) = rt.app.cursor.expect("cursor");
    let mut s = String::new();
    for _ in r..target.0 {
        s.push_str("up\n");
    }
    for _ in target.0..r {
        s.push_str("down\n");
    }
    for _ in c..target.1 {
        s.push_str("right\n");
    }
    for _ in target.1..c {
        s.push_str("left\n");
    }
    s
}

/// Flies KMG-DLC (no events file), places a sudden hazard with `H` on the
/// remaining plan ahead of the UAV at 2 h, and flies to the end; returns
/// the final screen and the runtime.
fn fly_with_a_hazard_ahead() -> (String, Runtime) {
    let mut rt = console(load("missions/kmg-dlc.toml"), None, (80, 24), false);
    run_script(&mut rt, "p\nwait-flight-h 2\n");
    let (uav, ahead, grid) = {
        let s = flight(&rt);
        let (ul, uo) = s.grid.latlon(s.cell);
        // The first cell of the plan 250 km or more ahead.
        let ahead = *s
            .remaining
            .iter()
            .find(|&&i| {
                let (la, lo) = s.grid.latlon(i);
                haversine_km(ul, uo, la, lo) >= 250.0
            })
            .expect("the plan goes on");
        (s.cell, ahead, s.grid.clone())
    };
    let keys = keys_to(&rt, grid.rc(ahead));
    run_script(&mut rt, &keys);
    assert_eq!(rt.app.cursor, Some(grid.rc(ahead)));
    let text = run_script(&mut rt, "H\n");
    let radius = HAZARD_RADII_KM[wxplan::app::fly::DEFAULT_RADIUS];
    assert!(text.contains("H1 at"), "{text}");
    let s = flight(&rt);
    let h = s.hazards.last().expect("the hazard is in the flight");
    assert_eq!(
        (h.name.as_str(), h.radius_km, h.core_km),
        ("H1", radius, radius * CORE_FRACTION)
    );
    assert_eq!(placement_refusal(&s.grid, uav, h), None);
    // It lies on the plan: the plan flown so far would have crossed its core.
    let (la, lo) = grid.latlon(ahead);
    assert_eq!((h.lat, h.lon), (la, lo));
    assert!(h.appears_h >= 2.0 && h.appears_h < 2.5, "{}", h.appears_h);
    let screen = run_script(&mut rt, "wait-flight\n");
    (screen, rt)
}

#[test]
fn a_hazard_placed_ahead_with_h_is_flown_round_without_entering_its_core() {
    let (text, rt) = fly_with_a_hazard_ahead();
    let s = flight(&rt);
    assert_eq!(s.end, Some(End::Reached), "{text}");
    assert_eq!(s.cell, s.grid.dest);
    assert!(text.contains("reached"), "{text}");
    let report = s.report.hazards.iter().find(|h| h.name == "H1").expect("H1 reported");
    let h = s.hazards.iter().find(|h| h.name == "H1").expect("H1");
    assert!(!report.entered_core, "{report:?}");
    let closest = report.min_distance_km.expect("met");
    // The UAV sensed it (came within its radius) and kept out of its core.
    assert!(closest < h.radius_km, "never sensed: {closest} km");
    assert!(closest >= h.core_km, "{closest} km < core {} km", h.core_km);
    for p in s.report.track.iter().filter(|p| p.t_h >= h.appears_h) {
        let d = haversine_km(p.lat, p.lon, h.lat, h.lon);
        assert!(d >= h.core_km, "track point {p:?} {d:.1} km from H1");
    }
    // It steered by the field and replanned round it.
    assert!(s.report.track.iter().any(|p| p.mode == FlightMode::Avoid));
    assert!(
        s.report
            .replans
            .iter()
            .any(|r| r.t_h >= h.appears_h && r.reason != Reason::Forecast),
        "{:?}",
        s.report.replans
    );
    assert_flight_glyphs(&rt, 80, 24);
}

#[test]
fn the_same_fly_script_gives_the_same_flight() {
    let (a, ra) = fly_with_a_hazard_ahead();
    let (b, rb) = fly_with_a_hazard_ahead();
    assert_eq!(a, b);
    let (ta, tb) = (&flight(&ra).report.track, &flight(&rb).report.track);
    assert_eq!(ta, tb);
}

#[test]
fn flight_waits_say_why_they_cannot_be_met() {
    let mut rt = console(load("missions/kmg-dlc.toml"), None, (80, 24), false);
    // With no flight, a flight wait is an error (not a warning).
    let (_, warn) = run_item(&mut rt, &Item::WaitFlight);
    assert_eq!(
        warn,
        Some(Problem::Fail("wait-flight: no flight (p starts one)".into()))
    );
    let (_, warn) = run_item(&mut rt, &Item::WaitSteps(3));
    assert_eq!(
        warn,
        Some(Problem::Fail("wait-steps 3: no flight (p starts one)".into()))
    );
    run_script(&mut rt, "p\nwait-steps 3\n");
    assert_eq!(flight(&rt).steps, 3);
    // Paused, the flight cannot get on.
    run_script(&mut rt, "p\n");
    let (_, warn) = run_item(&mut rt, &Item::WaitSteps(6));
    assert_eq!(
        warn,
        Some(Problem::Warn(
            "wait-steps 6: the flight is paused (p resumes it)".into()
        ))
    );
    assert_eq!(flight(&rt).steps, 3);
    run_script(&mut rt, "p\nwait-steps 6\nwait-replans 1\n");
    assert!(flight(&rt).steps >= 6);
    assert!(!flight(&rt).report.replans.is_empty());
    // A flight that has ended cannot reach a later hour.
    run_script(&mut rt, ">\n>\n>\nwait-flight\n");
    let end = flight(&rt).t_h;
    let (_, warn) = run_item(&mut rt, &Item::WaitFlightHours(end + 10.0));
    assert!(matches!(warn, Some(Problem::Warn(w)) if w.contains("ended first")));
    // P leaves fly mode: the planner's view comes back.
    let text = run_script(&mut rt, "P\ny\n");
    assert!(!rt.app.flying());
    assert!(
        text.contains("metrics") && !text.contains("replans and hazards"),
        "{text}"
    );
}

#[test]
fn f_in_flight_releases_a_forecast_replan_at_the_next_step() {
    let mut rt = console(load("missions/kmg-dlc.toml"), None, (80, 24), false);
    run_script(&mut rt, "p\nwait-flight-h 1\n");
    let before = flight(&rt).report.replans.len();
    let t = flight(&rt).t_h;
    let steps = flight(&rt).steps;
    run_script(&mut rt, &format!("f\nwait-steps {}\n", steps + 1));
    let s = flight(&rt);
    assert_eq!(s.report.replans.len(), before + 1);
    let r = s.report.replans.last().expect("a replan");
    assert_eq!(r.reason, Reason::Forecast);
    assert!(r.t_h >= t && r.t_h < 3.0, "{r:?}");
}

// --- issue 6: the weather product on the status line ---------------------

fn status_line(text: &str, h: u16) -> String {
    text.lines().nth(usize::from(h) - 2).unwrap_or_default().to_string()
}

#[test]
fn the_status_line_names_the_synthetic_source_and_f_steps_its_valid_times() {
    let mut rt = console(load("missions/kmg-dlc.toml"), None, (200, 50), false);
    let text = run_script(&mut rt, "");
    let line = status_line(&text, 50);
    assert!(line.contains("synthetic weather, seed 2020"), "{line}");
    assert!(line.contains("ref 2020-05-26 00:00Z"), "{line}");
    assert!(line.contains("valid 2020-05-26 00:00Z +0h"), "{line}");
    let text = run_script(&mut rt, "f\nf\n");
    let line = status_line(&text, 50);
    assert!(line.contains("ref 2020-05-26 00:00Z"), "{line}");
    assert!(line.contains("valid 2020-05-26 06:00Z +6h"), "{line}");
    run_script(&mut rt, "F\nF\nF\n");
    assert_eq!(rt.app.product, 0);
    assert!(
        rt.app
            .message
            .as_deref()
            .is_some_and(|m| m.starts_with("this is the first"))
    );
    // At 80 columns the short form still has all three.
    rt.size = (80, 24);
    let line = status_line(&rt.screen_text(), 24);
    assert!(
        line.contains("ref 05-26 00:00Z") && line.contains("valid 05-26 00:00Z +0h"),
        "{line}"
    );
    assert!(line.chars().count() <= 80);
}

/// Every time the status line shows is in the one format (`05-26 00:00Z`,
/// with the year where it fits): never `00Z` beside `00:00Z`.
fn assert_one_time_format(line: &str) {
    for (i, _) in line.match_indices('Z') {
        let head: String = line[..i]
            .chars()
            .rev()
            .take(5)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        let b = head.as_bytes();
        assert!(
            b.len() == 5 && b[2] == b':' && [0, 1, 3, 4].iter().all(|&k| b[k].is_ascii_digit()),
            "a time not in HH:MMZ form: {line}"
        );
    }
}

#[test]
fn the_status_line_has_one_time_format_and_in_flight_the_reference_time_of_the_product_in_force() {
    let mut rt = console(load("missions/kmg-dlc.toml"), None, (80, 24), false);
    for size in [(80, 24), (120, 40), (200, 50)] {
        rt.size = size;
        let line = status_line(&rt.screen_text(), size.1);
        assert_one_time_format(&line);
        assert!(
            line.contains("ref 05-26 00:00Z") || line.contains("ref 2020-05-26 00:00Z"),
            "{line}"
        );
    }
    // In flight the line still names the reference time: the take-off's
    // product, then the one issued at 03:00Z once the UAV is past 3 h.
    rt.size = (200, 50);
    let text = run_script(&mut rt, "p\nwait-steps 1\n");
    let line = status_line(&text, 50);
    assert_one_time_format(&line);
    assert!(
        line.contains("ref 2020-05-26 00:00Z") && line.contains("valid 2020-05-26 00:00Z +0h"),
        "{line}"
    );
    let text = run_script(&mut rt, "wait-flight-h 3.2\np\n");
    let line = status_line(&text, 50);
    assert_one_time_format(&line);
    assert!(
        line.contains("ref 2020-05-26 03:00Z") && line.contains("valid 2020-05-26 03:00Z +0h"),
        "{line}"
    );
    rt.size = (80, 24);
    let line = status_line(&rt.screen_text(), 24);
    assert_one_time_format(&line);
    assert!(line.contains("ref 05-26 03:00Z"), "{line}");
    assert!(line.chars().count() <= 80, "{line}");
}

/// The flight pane gives the distance and time to go along the plan in
/// force and the time of arrival, which the flight then keeps.
#[test]
fn the_flight_pane_shows_distance_to_go_and_the_eta() {
    let mut rt = console(load("missions/kmg-dlc.toml"), None, (120, 40), false);
    let text = run_script(&mut rt, "p\nwait-steps 2\np\n");
    let s = flight(&rt);
    let (lat, lon) = s.grid.latlon(s.cell);
    let want = wxplan::grid::vehicle::to_go(&s.grid, &s.remaining, lat, lon).expect("a plan to go");
    assert!(want.km > 100.0, "{want:?}");
    assert!(
        text.contains(&format!("to go       {:.0} km  {:.2} h", want.km, want.hours)),
        "{text}"
    );
    let eta =
        rt.app.mission.route.takeoff + chrono::Duration::milliseconds(((s.t_h + want.hours) * 3.6e6).round() as i64);
    assert!(
        text.contains(&format!("ETA         {}", eta.format("%Y-%m-%d %H:%MZ"))),
        "{text}"
    );
    // At the destination: nothing to go, and when it arrived.
    let text = run_script(&mut rt, "p\nwait-flight\n");
    let s = flight(&rt);
    assert!(s.report.reached, "{text}");
    let at = rt.app.mission.route.takeoff + chrono::Duration::milliseconds((s.t_h * 3.6e6).round() as i64);
    assert!(text.contains("to go       0 km"), "{text}");
    assert!(
        text.contains(&format!("arrived     {}", at.format("%Y-%m-%d %H:%MZ"))),
        "{text}"
    );
}

/// The shared GRIB data folder, if present (`../shared/data` beside the
/// checkout, else `/work/shared/data`).
fn gfs_file() -> Option<PathBuf> {
    let name = "gfs.t12z.pgrbf120.2p5deg.grib2";
    [repo("../shared/data"), PathBuf::from("/work/shared/data")]
        .into_iter()
        .map(|d| d.join(name))
        .find(|f| f.is_file())
}

#[test]
fn the_status_line_shows_the_gfs_product_and_f_stays_on_its_one_valid_time() {
    let Some(file) = gfs_file() else {
        eprintln!("SKIPPED: the GFS file is not in ../shared/data (nor /work/shared/data)");
        return;
    };
    let mut m = load("missions/gfs-2011-01-15-china.toml");
    if !m.resolve(&m.weather.files[0]).is_file() {
        m.weather.files = vec![file];
    }
    let mut rt = console(m, None, (200, 50), false);
    let text = run_script(&mut rt, "f\n");
    let line = status_line(&text, 50);
    assert!(
        line.contains("NCEP") && line.contains("gfs.t12z.pgrbf120.2p5deg.grib2"),
        "{line}"
    );
    assert!(line.contains("ref 2011-01-10 12:00Z"), "{line}");
    assert!(line.contains("valid 2011-01-15 12:00Z +120h"), "{line}");
    assert_eq!(rt.app.valid_times.len(), 1);
    assert_eq!(rt.app.product, 0);
    assert_eq!(
        rt.app.message.as_deref(),
        Some("the weather source holds one forecast product (valid 2011-01-15 12:00Z, 1 of 1)")
    );
    rt.size = (80, 24);
    let line = status_line(&rt.screen_text(), 24);
    assert!(
        line.contains("ref 01-10 12:00Z") && line.contains("valid 01-15 12:00Z +120h"),
        "{line}"
    );
    assert!(line.chars().count() <= 80, "{line}");
}

// --- the binary: `wxplan tui MISSION --events FILE` ----------------------

fn wxplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wxplan-fly-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn tui_events_drive_a_scripted_flight_and_bad_files_are_one_line_errors() {
    let d = temp_dir("cli");
    let keys = d.join("fly.keys");
    std::fs::write(&keys, "p\nwait-flight\n").expect("write");
    let mission = repo("missions/kmg-dlc.toml");
    let events = repo("missions/kmg-dlc-hazards.toml");
    let (ms, es, ks) = (
        mission.to_str().expect("utf-8"),
        events.to_str().expect("utf-8"),
        keys.to_str().expect("utf-8"),
    );
    let out = wxplan(&["tui", ms, "--events", es, "--keys", ks]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("reached") && text.contains("cell A"), "{text}");
    assert_eq!(text.lines().count(), 24);
    // The same errors as `wxplan fly`, one line, before any screen.
    let bad = d.join("bad.toml");
    std::fs::write(
        &bad,
        "[[hazard]]\nname = \"cb\"\nlat = 30\nlon = 110\nradius_km = 50\ncore_km = 80\n",
    )
    .expect("write");
    let missing = d.join("missing.toml");
    for file in [&bad, &missing] {
        let f = file.to_str().expect("utf-8");
        let tui = wxplan(&["tui", ms, "--events", f, "--keys", ks]);
        let fly = wxplan(&["fly", ms, "--events", f]);
        assert!(!tui.status.success() && tui.stdout.is_empty());
        let (te, fe) = (
            String::from_utf8_lossy(&tui.stderr).into_owned(),
            String::from_utf8_lossy(&fly.stderr).into_owned(),
        );
        assert_eq!(te, fe, "tui and fly disagree");
        assert_eq!(te.lines().count(), 1, "{te}");
        assert!(te.contains(f), "{te}");
    }
    let te =
        String::from_utf8_lossy(&wxplan(&["tui", ms, "--events", bad.to_str().expect("utf-8")]).stderr).into_owned();
    assert!(te.contains("hazard 1 (cb): core_km"), "{te}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn quit_confirmation_snapshots() {
    for (w, h) in [(80, 24), (160, 48)] {
        let mut rt = hazards_demo((w, h), false);
        let text = run_script(&mut rt, "p\nwait-avoid\nq\n");
        assert!(!rt.app.quit, "q in the air asks first");
        assert_eq!(rt.app.mode, wxplan::app::Mode::ConfirmQuit);
        assert!(text.contains("Quit now?") && text.contains("quit? "), "{text}");
        insta::assert_snapshot!(format!("fly_confirm_quit_{w}x{h}"), text);
    }
}
