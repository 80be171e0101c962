//! The console on the test fixture: whole-screen snapshots, path glyphs on
//! the reported path, and key scripts through the runtime. These use only
//! the Planner trait (tests/common), so they do not change when the real
//! planners or weather change.

mod common;

use std::sync::Arc;

use common::{assert_path_glyphs, fixture_runtime, fixture_runtime_with, run_script};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier};
use wxplan::app::keys::Key;
use wxplan::app::{Layer, RunReason, RunState};
use wxplan::grid::PlanningGrid;
use wxplan::planner::{Algorithm, Outcome, Planner, RunCtl};
use wxplan::tui::Runtime;
use wxplan::tui::script::{Item, run_item};
use wxplan::ui;

const SIZES: [(u16, u16); 2] = [(80, 24), (160, 48)];

fn screen(rt: &Runtime) -> String {
    rt.screen_text()
}

#[test]
fn main_screen_snapshots() {
    for (w, h) in SIZES {
        let mut rt = fixture_runtime(20, 30, (w, h), false);
        // Iteration 8: the walk's greedy path, with the optimum beside it.
        let text = run_script(&mut rt, "wait-iter 8\n");
        let g = rt.theme.glyphs();
        assert!(text.contains(g.path) && text.contains(g.optimum), "{text}");
        insta::assert_snapshot!(format!("fixture_main_{w}x{h}"), text);
    }
}

#[test]
fn help_snapshots() {
    for (w, h) in SIZES {
        let mut rt = fixture_runtime(20, 30, (w, h), false);
        let text = run_script(&mut rt, "wait-iter 12\n?\n");
        insta::assert_snapshot!(format!("fixture_help_{w}x{h}"), text);
        // `?` again closes it.
        run_script(&mut rt, "?\n");
        assert_eq!(rt.app.mode, wxplan::app::Mode::Normal);
    }
}

/// Every group of the help stays whole under its heading: the heading's
/// column holds the group's keys on the rows right below it, and the
/// constraint legend is there in full (at 80x24 the Scenario group used to
/// flow across the columns and the legend was cut).
#[test]
fn help_keeps_every_group_whole_under_its_heading_and_cuts_nothing() {
    use wxplan::app::bindings::Group;
    for (w, h) in [(80, 24), (120, 40), (160, 48)] {
        let mut rt = fixture_runtime(20, 30, (w, h), false);
        let text = run_script(&mut rt, "wait-iter 2\n?\n");
        let rows: Vec<Vec<char>> = text.lines().map(|l| l.chars().collect()).collect();
        let at = |r: usize, c: usize, s: &str| {
            rows.get(r).is_some_and(|row| {
                row.len() >= c + s.chars().count() && row[c..].iter().take(s.chars().count()).copied().eq(s.chars())
            })
        };
        for group in [Group::Run, Group::Map, Group::Scenario, Group::Flight, Group::Console] {
            let descs: Vec<String> = rt
                .keymap
                .help_rows()
                .into_iter()
                .filter(|(g, _, _)| *g == group)
                .map(|(_, _, what)| what)
                .collect();
            // Where the heading stands: alone at the start of a column.
            let title = group.title();
            let found = (0..rows.len())
                .flat_map(|r| (0..rows[r].len()).map(move |c| (r, c)))
                .find(|&(r, c)| {
                    at(r, c, title)
                        && rows[r].get(c + title.len()).is_none_or(|ch| *ch == ' ')
                        && c > 0
                        && matches!(rows[r][c - 1], '│' | ' ')
                        && descs
                            .first()
                            .is_some_and(|d| rows[r + 1].iter().skip(c).collect::<String>().contains(d))
                });
            let Some((r, c)) = found else {
                panic!("{w}x{h}: no `{title}` heading over its first key\n{text}");
            };
            for (i, d) in descs.iter().enumerate() {
                let row: String = rows
                    .get(r + 1 + i)
                    .map(|row| row.iter().skip(c).collect())
                    .unwrap_or_default();
                let cell: String = row.chars().take(40).collect();
                assert!(
                    cell.contains(d),
                    "{w}x{h}: `{d}` is not row {i} under `{title}`\n{text}"
                );
            }
        }
        assert!(
            text.contains("C1 step>=p_min C2 turn<=phi_max C3 range<=L_max C4 icing C5 convection"),
            "{w}x{h}: the constraint legend is cut\n{text}"
        );
        assert!(!text.contains("more keys"), "{w}x{h}: the help is cut\n{text}");
    }
}

/// `tab` makes the cursor keys move a glyph block (as many cells as the
/// map draws per glyph), then ten blocks, then one cell again.
#[test]
fn tab_moves_the_cursor_by_a_glyph_block_and_by_ten() {
    let mut rt = fixture_runtime(120, 160, (80, 24), false);
    run_script(&mut rt, "wait-iter 2\n");
    let geom = ui::draw(
        &rt.app,
        &rt.keymap,
        &rt.theme,
        Rect::new(0, 0, 80, 24),
        &mut Buffer::empty(Rect::new(0, 0, 80, 24)),
    )
    .expect("a map");
    assert!(geom.k > 1, "the map must be scaled down for this test: {geom:?}");
    let (r0, c0) = rt.app.cursor.expect("a cursor");
    run_script(&mut rt, "right\n");
    assert_eq!(rt.app.cursor, Some((r0, c0 + 1)));
    let text = run_script(&mut rt, "tab\n");
    let k = geom.k;
    assert!(
        text.contains(&format!("the cursor keys move a glyph ({k}x{k} cells)")),
        "{text}"
    );
    let text = run_script(&mut rt, "right\nk\n");
    assert_eq!(rt.app.cursor, Some((r0 + geom.k, c0 + 1 + geom.k)), "{text}");
    run_script(&mut rt, "tab\nright\n");
    assert_eq!(rt.app.cursor, Some((r0 + geom.k, c0 + 1 + 11 * geom.k)));
    run_script(&mut rt, "tab\nh\n");
    assert_eq!(rt.app.cursor, Some((r0 + geom.k, c0 + 11 * geom.k)));
}

#[test]
fn inspector_snapshots() {
    for (w, h) in SIZES {
        let mut rt = fixture_runtime(20, 30, (w, h), false);
        // From the start (2, 2): 8 north, 9 east lands on the icing ring.
        let text = run_script(
            &mut rt,
            "wait-iter 12\ni\nk\nk\nk\nk\nk\nk\nk\nk\nright\nright\nright\nright\nright\nright\nright\nright\nright\n",
        );
        assert_eq!(rt.app.cursor, Some((10, 11)));
        assert!(text.contains("r10 c11"), "{text}");
        insta::assert_snapshot!(format!("fixture_inspector_{w}x{h}"), text);
    }
}

#[test]
fn layer_snapshots() {
    for (w, h) in SIZES {
        let mut rt = fixture_runtime(20, 30, (w, h), false);
        run_script(&mut rt, "wait-iter 12\n");
        for layer in [Layer::Icing, Layer::Dor, Layer::Wind, Layer::Soil, Layer::Drops] {
            let text = run_script(&mut rt, "m\n");
            assert_eq!(rt.app.layer, layer);
            let name = format!("{layer:?}").to_lowercase();
            insta::assert_snapshot!(format!("fixture_layer_{name}_{w}x{h}"), text);
        }
        run_script(&mut rt, "m\n");
        assert_eq!(rt.app.layer, Layer::Risk);
    }
}

#[test]
fn ascii_snapshots() {
    for (w, h) in SIZES {
        let mut rt = fixture_runtime(20, 30, (w, h), true);
        let text = run_script(&mut rt, "wait-iter 12\n");
        assert!(text.is_ascii(), "{text}");
        insta::assert_snapshot!(format!("fixture_ascii_{w}x{h}"), text);
    }
}

#[test]
fn too_small_snapshot_and_recovery() {
    let mut rt = fixture_runtime(20, 30, (50, 15), false);
    let text = run_script(&mut rt, "wait-iter 3\n");
    assert!(text.contains("terminal too small: need 60x20, have 50x15"), "{text}");
    insta::assert_snapshot!("fixture_too_small_50x15", text);
    // Growing the screen brings the console back, with the same state.
    rt.size = (80, 24);
    let text = screen(&rt);
    assert!(!text.contains("too small"));
    assert!(text.contains("iteration   3/20"), "{text}");
    // Tiny and degenerate sizes draw without panicking.
    for (w, h) in [(1, 1), (0, 0), (59, 20), (60, 19), (3, 40)] {
        let buf = rt.render(w, h);
        assert_eq!(buf.area, Rect::new(0, 0, w, h));
    }
}

#[test]
fn path_glyphs_lie_on_the_reported_path() {
    for (w, h) in SIZES {
        for ascii in [false, true] {
            let mut rt = fixture_runtime(20, 30, (w, h), ascii);
            // The greedy walk (first half), then the exact path.
            run_script(&mut rt, "wait-iter 3\n");
            let n = assert_path_glyphs(&rt, w, h);
            assert!(n + 2 >= rt.app.run.best.as_ref().map_or(0, |b| b.path.len()), "{n}");
            run_script(&mut rt, "wait-done\n");
            assert!(matches!(rt.app.run.state, RunState::Done(_)));
            let n = assert_path_glyphs(&rt, w, h);
            assert!(n > 5, "only {n} path cells drawn");
            // With the optimum hidden the path glyphs stay.
            run_script(&mut rt, "o\n");
            assert_path_glyphs(&rt, w, h);
        }
    }
}

#[test]
fn path_glyphs_on_a_grid_larger_than_the_pane() {
    // 81 x 102 cells at 80x24 and 160x48: several cells per glyph.
    for (w, h) in SIZES {
        let mut rt = fixture_runtime(81, 102, (w, h), false);
        run_script(&mut rt, "wait-done\n");
        let geom = ui::draw(
            &rt.app,
            &rt.keymap,
            &rt.theme,
            Rect::new(0, 0, w, h),
            &mut Buffer::empty(Rect::new(0, 0, w, h)),
        )
        .expect("a map");
        assert!(geom.k > 1, "{geom:?}");
        assert!(assert_path_glyphs(&rt, w, h) > 3);
    }
}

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

#[test]
fn hazard_on_the_path_makes_the_replan_avoid_it() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    run_script(&mut rt, "wait-iter 14\nspace\n");
    assert!(rt.app.paused);
    assert_eq!(rt.app.run_label(), "paused");
    let first_id = rt.app.run.id;
    let path = rt.app.run.best.as_ref().expect("a path").path.clone();
    let grid = rt.app.grid.clone().expect("grid");
    let target_idx = path[path.len() / 2];
    let target = grid.rc(target_idx);
    let keys = keys_to(&rt, target);
    run_script(&mut rt, &keys);
    assert_eq!(rt.app.cursor, Some(target));
    let text = run_script(&mut rt, "x\n");
    assert!(rt.app.hazards.contains(&target_idx));
    assert_eq!(
        rt.app.run.reason,
        RunReason::Hazard {
            row: target.0,
            col: target.1,
            on: true
        }
    );
    assert!(rt.app.run.id > first_id);
    assert!(!rt.app.paused, "a replan runs");
    assert!(text.contains("replanning"), "{text}");
    run_script(&mut rt, "wait-done\n");
    let new = rt.app.run.best.as_ref().expect("a new path");
    assert!(!new.path.contains(&target_idx), "the new path crosses the hazard");
    assert!(new.eval.feasible());
    assert_eq!(rt.app.run.state, RunState::Done(wxplan::planner::Status::Done));
    // The hazard is drawn where the cursor is.
    let buf = rt.render(80, 24);
    let geom = ui::draw(&rt.app, &rt.keymap, &rt.theme, buf.area, &mut buf.clone()).expect("a map");
    let (x, y) = geom.screen_pos(target.0, target.1);
    assert_eq!(buf[(x, y)].symbol(), "X");
    // And the grid of the replan has it blocked.
    let g = rt.app.grid.as_deref().expect("grid");
    assert_eq!(g.cells[target_idx].blocked, Some(wxplan::meteo::Infeasible::Hazard));
    // Toggling it again clears it and replans.
    run_script(&mut rt, "x\nwait-done\n");
    assert!(!rt.app.hazards.contains(&target_idx));
    assert_eq!(rt.app.run.best.as_ref().map(|b| &b.path), Some(&path));
}

#[test]
fn same_script_same_output() {
    let script = "wait-iter 4\nspace\nn\nn\nscreen\nspace\nm\nwait-iter 9\nf\nwait-iter 11\nscreen\nr\nwait-done\n";
    let a = run_script(&mut fixture_runtime(20, 30, (100, 30), false), script);
    let b = run_script(&mut fixture_runtime(20, 30, (100, 30), false), script);
    assert_eq!(a, b);
    assert!(a.contains("iteration   6/20"), "{a}");
    assert!(a.contains("+3h"), "{a}");
    assert!(a.contains("seed        8"), "{a}");
}

#[test]
fn step_while_paused_does_one_iteration() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    run_script(&mut rt, "wait-iter 5\nspace\n");
    assert_eq!(rt.app.run.iteration, 5);
    for want in 6..9 {
        let (_, warn) = run_item(&mut rt, &Item::Key(Key::char('n')));
        assert_eq!(warn, None);
        assert_eq!(rt.app.run.iteration, want);
    }
    // A wait while paused cannot be met: it says so instead of hanging.
    let (_, warn) = run_item(&mut rt, &Item::WaitIter(15));
    assert!(matches!(warn, Some(wxplan::tui::script::Problem::Warn(w)) if w.contains("paused")));
    assert_eq!(rt.app.run.iteration, 8);
    run_script(&mut rt, "space\nwait-iter 15\n");
    assert_eq!(rt.app.run.iteration, 15);
}

#[test]
fn forecast_level_and_algorithm_keys_replan() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    run_script(&mut rt, "wait-done\n");
    let t = run_script(&mut rt, "f\nwait-done\n");
    assert_eq!(rt.app.product, 1);
    assert!(t.contains("+3h"), "{t}");
    run_script(&mut rt, "F\nF\n");
    assert_eq!(rt.app.product, 0);
    assert_eq!(
        rt.app.message.as_deref(),
        Some("this is the first forecast product (valid 2020-05-26 00:00Z, 1 of 3)")
    );
    let t = run_script(&mut rt, "+\nwait-done\n");
    assert_eq!(rt.app.altitude_m, 7000.0);
    assert!(t.contains("7000 m"), "{t}");
    run_script(&mut rt, "-\n-\nwait-done\n");
    assert_eq!(rt.app.altitude_m, 5000.0);
    let t = run_script(&mut rt, "a\nwait-done\n");
    assert_eq!(rt.app.algorithm, wxplan::planner::Algorithm::Optimal);
    assert!(t.contains("optimal"), "{t}");
    assert!(rt.app.run.best.is_some());
    // `a` cycles every algorithm and comes back to IIWD.
    for _ in 1..wxplan::planner::Algorithm::ALL.len() {
        run_script(&mut rt, "a\n");
    }
    assert_eq!(rt.app.algorithm, wxplan::planner::Algorithm::Iiwd);
}

#[test]
fn export_writes_the_screen() {
    let dir = std::env::temp_dir().join(format!("wxplan-export-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    rt.set_export_dir(&dir);
    run_script(&mut rt, "wait-iter 12\n");
    let shown = rt.screen_text();
    run_script(&mut rt, "e\n");
    let msg = rt.app.message.clone().expect("a message");
    assert!(msg.starts_with("screen written to "), "{msg}");
    let path = dir.join("wxplan-fixture-001.txt");
    let text = std::fs::read_to_string(&path).expect("export file");
    assert_eq!(text, shown);
    run_script(&mut rt, "e\n");
    assert!(dir.join("wxplan-fixture-002.txt").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs a script within `timeout`; the error, if any.
fn run_with_timeout(rt: &mut Runtime, text: &str, timeout: std::time::Duration) -> Option<String> {
    let script = wxplan::tui::script::Script::parse(text, "t.keys").unwrap_or_else(|e| panic!("{e}"));
    let (mut out, mut err) = (Vec::new(), Vec::new());
    wxplan::tui::script::run(rt, &script, "t.keys", timeout, &mut out, &mut err)
        .err()
        .map(|e| e.to_string())
}

#[test]
fn quit_keys_end_the_script_and_nothing_may_follow() {
    for key in ["q", "ctrl+c"] {
        let mut rt = fixture_runtime(20, 30, (80, 24), false);
        run_script(&mut rt, &format!("wait-iter 2\n{key}\n"));
        assert!(rt.app.quit);
        let mut rt = fixture_runtime(20, 30, (80, 24), false);
        let hour = std::time::Duration::from_secs(3600);
        let e = run_with_timeout(&mut rt, &format!("wait-iter 2\n{key}\nwait-iter 10\n"), hour);
        assert_eq!(
            e.as_deref(),
            Some("t.keys:3: the console quit at line 2; nothing may follow"),
            "{key}"
        );
        assert_eq!(rt.app.run.iteration, 2, "{key}: the script stopped at the quit key");
    }
    // In the help overlay, q closes the help; esc never quits; ctrl+c does.
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    run_script(&mut rt, "?\nq\n?\n?\nesc\nesc\n");
    assert!(!rt.app.quit);
    rt.key(Key::ctrl('c'));
    assert!(rt.app.quit);
}

/// A planner that never ends unless cancelled.
struct Endless;

impl Planner for Endless {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, _grid: &PlanningGrid, _seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let mut i = 0;
        while !ctl.cancelled() {
            i += 1;
            if let Some(cb) = ctl.on_progress.as_mut() {
                cb(&wxplan::planner::Progress {
                    iteration: i,
                    total: usize::MAX,
                    best: None,
                    iteration_best: None,
                    fates: Default::default(),
                    distinct: 0,
                    soil: None,
                    visits: None,
                });
            }
        }
        Outcome {
            algorithm: "iiwd",
            variant: String::new(),
            best: None,
            status: wxplan::planner::Status::Cancelled,
            iterations: i,
            last_fates: Default::default(),
            work: 0,
            proven_optimal: false,
        }
    }
}

#[test]
fn a_script_is_bounded_in_time_and_names_the_line_it_waited_on() {
    let planners: wxplan::tui::PlannerFactory = Arc::new(|a: Algorithm| -> Box<dyn Planner> {
        match a {
            Algorithm::Optimal => Box::new(common::Exact),
            _ => Box::new(Endless),
        }
    });
    let mut rt = fixture_runtime_with(20, 30, (80, 24), false, planners);
    // With no time bound to speak of, the planner gets there.
    run_script(&mut rt, "wait-iter 3\n");
    assert_eq!(rt.app.run.iteration, 3);
    // The wait it can never meet ends at the script's timeout, as an error.
    let short = std::time::Duration::from_millis(300);
    let e = run_with_timeout(&mut rt, "# never\nwait-iter 18446744073709551615\n", short).unwrap_or_default();
    assert!(
        e.starts_with("t.keys:2: wait-iter 18446744073709551615: timed out"),
        "{e}"
    );
}

struct Boom;

impl Planner for Boom {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, _grid: &PlanningGrid, _seed: u64, _ctl: &mut RunCtl<'_>) -> Outcome {
        panic!("boom")
    }
}

#[test]
fn a_planner_panic_is_an_error_on_screen_and_the_console_goes_on() {
    let planners: wxplan::tui::PlannerFactory = Arc::new(|a: Algorithm| -> Box<dyn Planner> {
        match a {
            Algorithm::Optimal => Box::new(common::Exact),
            _ => Box::new(Boom),
        }
    });
    let mut rt = fixture_runtime_with(20, 30, (80, 24), false, planners);
    let text = run_script(&mut rt, "wait-done\n");
    assert!(matches!(rt.app.run.state, RunState::Failed(_)));
    assert!(
        text.contains("│ failed") && text.contains("error: the planner panicked: boom"),
        "{text}"
    );
    // The optimum still arrived, and keys still work.
    assert!(rt.app.optimum_found().is_some());
    let text = run_script(&mut rt, "a\nwait-done\n");
    assert!(text.contains("optimal") && text.contains("done"), "{text}");
}

#[test]
fn the_mono_theme_draws_no_colour_and_marks_with_bold_and_reverse() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    rt.theme = wxplan::ui::Theme {
        ascii: false,
        color: false,
        light: false,
    };
    run_script(&mut rt, "wait-iter 8\n");
    let buf = rt.render(80, 24);
    for c in buf.content() {
        assert_eq!((c.fg, c.bg), (Color::Reset, Color::Reset), "{c:?}");
    }
    let grid = rt.app.grid.clone().expect("grid");
    let area = buf.area;
    let geom = ui::draw(&rt.app, &rt.keymap, &rt.theme, area, &mut buf.clone()).expect("map");
    let path = rt.app.run.best.clone().expect("path").path;
    let (x, y) = geom.screen_pos(grid.rc(path[3]).0, grid.rc(path[3]).1);
    assert!(buf[(x, y)].modifier.contains(Modifier::BOLD));
    let (cr, cc) = rt.app.cursor.expect("cursor");
    let (x, y) = geom.screen_pos(cr, cc);
    assert!(buf[(x, y)].modifier.contains(Modifier::REVERSED));
    // With colour, the same path cell has one.
    rt.theme = wxplan::ui::Theme {
        ascii: false,
        color: true,
        light: false,
    };
    let buf = rt.render(80, 24);
    let (x, y) = geom.screen_pos(grid.rc(path[3]).0, grid.rc(path[3]).1);
    assert_ne!(buf[(x, y)].fg, Color::Reset);
}

#[test]
fn a_config_remaps_keys_and_the_help_and_hints_follow() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    let cfg = wxplan::app::config::Config::parse(
        "[keys]\ncycle_layer = \"v\"\ncursor_right = [\"right\", \"l\"]\n",
        "c.toml",
    )
    .expect("valid");
    rt.keymap = cfg.keymap;
    let text = run_script(&mut rt, "v\nl\n");
    assert_eq!(rt.app.layer, Layer::Icing);
    assert_eq!(rt.app.cursor, Some((2, 3)));
    assert!(text.contains(" v layer"), "{text}");
    let help = run_script(&mut rt, "?\n");
    assert!(help.contains("right l"), "{help}");
}

#[test]
fn start_rate_in_the_config_caps_the_first_run() {
    use wxplan::app::config::Config;
    for (text, cap) in [
        ("start_rate = 10\n", Some(10.0)),
        ("start-rate = 7\n", Some(5.0)),
        ("", None),
    ] {
        let config = Config::parse(text, "c.toml").expect("valid");
        let mission = wxplan::mission::Mission::parse(common::FIXTURE_MISSION, "fixture.toml").expect("mission");
        let p = wxplan::tui::Prepared {
            mission,
            settings: config.settings.clone(),
            config,
            theme: wxplan::ui::Theme {
                ascii: false,
                color: true,
                light: false,
            },
            seed: 7,
        };
        let engine = wxplan::world::Engine {
            world: std::sync::Arc::new(common::FixtureWorld::new(20, 30)),
            planners: common::test_planners(20),
        };
        let mut rt = wxplan::tui::runtime(&p, engine, (80, 24), true);
        assert_eq!(rt.app.rate_cap(), cap, "{text:?}");
        // With a start rate the class starts paused at iteration 0, and
        // `wait-iter` does not move it; space starts it.
        assert_eq!(rt.app.paused, cap.is_some(), "{text:?}");
        let script = wxplan::tui::script::Script::parse("wait-iter 3\n", "t.keys").expect("valid");
        let hour = std::time::Duration::from_secs(3600);
        let (mut out, mut err) = (Vec::new(), Vec::new());
        wxplan::tui::script::run(&mut rt, &script, "t.keys", hour, &mut out, &mut err).expect("runs");
        let want = if cap.is_some() { 0 } else { 3 };
        assert_eq!(rt.app.run.iteration, want, "{text:?}");
        if cap.is_some() {
            run_script(&mut rt, "space\nwait-iter 3\n");
            assert_eq!(rt.app.run.iteration, 3);
        }
    }
    let err = Config::parse("start_rate = -1\n", "c.toml")
        .expect_err("negative")
        .to_string();
    assert!(err.contains("c.toml") && err.contains("start_rate"), "{err}");
}

/// The console's loop draws a key's effect at once: the frame-rate cap
/// paces the workers' progress, not the operator's keys. With a cap of an
/// hour, a key after the first frame must be drawn before the loop ends
/// (the watchdog only bounds a failure; a pass never waits for it).
#[test]
fn a_key_is_drawn_at_once_not_at_the_frame_caps_next_slot() {
    use wxplan::tui::Msg;
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    let tx = rt.sender();
    let watchdog = tx.clone();
    std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(60));
        let _ = watchdog.send(Msg::Signal("the watchdog".into()));
    });
    let mut frames = 0;
    let mut layer_drawn = None;
    wxplan::tui::frame_loop(
        &mut rt,
        std::time::Duration::from_secs(3600),
        || Ok(()),
        |rt| {
            frames += 1;
            match frames {
                1 => {
                    let _ = tx.send(Msg::Key(Key::char('m')));
                }
                2 => {
                    layer_drawn = Some(rt.app.layer);
                    let _ = tx.send(Msg::Signal("the test".into()));
                }
                _ => {}
            }
            Ok(())
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rt.stopped_by.as_deref(), Some("the test"), "the key's frame never came");
    assert_eq!(frames, 2);
    assert_eq!(
        layer_drawn,
        Some(Layer::Icing),
        "the second frame shows the key's effect"
    );
    rt.shutdown();
}
