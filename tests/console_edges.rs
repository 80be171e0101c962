//! The console's rough edges (issue 24, item 5), each with a test that
//! failed before its fix.

mod common;

use common::{fixture_runtime, run_script};
use wxplan::app::Layer;

#[test]
fn l_moves_east_like_h_j_k_and_m_changes_the_layer() {
    // Large enough for the whole help.
    let mut rt = fixture_runtime(20, 30, (160, 48), false);
    run_script(&mut rt, "wait-iter 2\n");
    let (r, c) = rt.app.cursor.expect("cursor");
    run_script(&mut rt, "l\n");
    assert_eq!(rt.app.cursor, Some((r, c + 1)));
    assert_eq!(rt.app.layer, Layer::Risk, "l no longer changes the layer");
    run_script(&mut rt, "h\nk\nj\n");
    assert_eq!(rt.app.cursor, Some((r, c)));
    run_script(&mut rt, "m\n");
    assert_eq!(rt.app.layer, Layer::Icing);
    // The help and the hints say so.
    let text = run_script(&mut rt, "screen\n");
    assert!(text.contains(" m layer"), "{text}");
    let help = run_script(&mut rt, "?\n");
    assert!(
        help.contains("left h right l") && help.contains("cursor west / east"),
        "{help}"
    );
    assert!(help.contains("next map layer"), "{help}");
}

#[test]
fn pageup_pagedown_home_and_end_take_the_cursor_to_the_map_s_edges() {
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    run_script(&mut rt, "wait-iter 2\n");
    let (r, c) = rt.app.cursor.expect("cursor");
    assert!(r > 0 && r < 19 && c > 0 && c < 29, "the cursor starts inside: {r} {c}");
    run_script(&mut rt, "pageup\n");
    assert_eq!(rt.app.cursor, Some((19, c)), "north edge");
    run_script(&mut rt, "pagedown\n");
    assert_eq!(rt.app.cursor, Some((0, c)), "south edge");
    run_script(&mut rt, "end\n");
    assert_eq!(rt.app.cursor, Some((0, 29)), "east edge");
    run_script(&mut rt, "home\n");
    assert_eq!(rt.app.cursor, Some((0, 0)), "west edge");
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("wxplan-edges-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn e_names_its_files_by_the_session_s_count_and_overwrites_only_when_told() {
    use wxplan::app::Mode;
    let dir = temp_dir("export");
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    rt.set_export_dir(&dir);
    run_script(&mut rt, "wait-iter 2\ne\ne\n");
    assert_eq!(names(&dir), ["wxplan-fixture-001.txt", "wxplan-fixture-002.txt"]);
    std::fs::write(dir.join("wxplan-fixture-001.txt"), "mine").expect("write");
    // A second run in the same folder: the same names, so it asks.
    let mut rt = fixture_runtime(20, 30, (80, 24), false);
    rt.set_export_dir(&dir);
    let text = run_script(&mut rt, "wait-iter 2\ne\n");
    assert_eq!(rt.app.mode, Mode::Ask);
    assert!(text.contains("wxplan-fixture-001.txt exists: overwrite it?"), "{text}");
    run_script(&mut rt, "n\n");
    assert_eq!(rt.app.mode, Mode::Normal);
    let kept = std::fs::read_to_string(dir.join("wxplan-fixture-001.txt")).expect("read");
    assert_eq!(kept, "mine", "no answer yes, no overwrite");
    run_script(&mut rt, "e\ny\n");
    let over = std::fs::read_to_string(dir.join("wxplan-fixture-001.txt")).expect("read");
    assert!(over.contains("fixture"), "{over}");
    // The next export goes on from 002, and asks for it too.
    run_script(&mut rt, "e\n");
    assert!(
        rt.app
            .message
            .as_deref()
            .is_some_and(|m| m.contains("wxplan-fixture-002.txt exists"))
    );
    run_script(&mut rt, "y\n");
    assert_eq!(names(&dir), ["wxplan-fixture-001.txt", "wxplan-fixture-002.txt"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// At 120x40 the default mission's map is 3x3 cells a glyph: KMG, at
/// 25.00N, must sit on the row of the `25N-` tick (it was drawn a row
/// above it: the tick took each block's northernmost cell for the block).
#[test]
fn the_latitude_tick_is_on_the_row_of_the_cells_at_that_latitude() {
    let mission =
        wxplan::mission::Mission::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml"))
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mission.route.start.lat, 25.0);
    let mut rt = common::mission_runtime(mission, (120, 40));
    let text = run_script(&mut rt, "wait-iter 1\n");
    let lines: Vec<&str> = text.lines().collect();
    let tick = lines
        .iter()
        .position(|l| l.trim_start().starts_with("25N-"))
        .unwrap_or_else(|| panic!("no 25N- tick\n{text}"));
    // The start's glyph, on the map (left of the right column).
    let s_row = lines
        .iter()
        .position(|l| l.chars().take(70).collect::<String>().contains('S'))
        .unwrap_or_else(|| panic!("no S\n{text}"));
    assert_eq!(s_row, tick, "S at 25.00N is not on the 25N- row\n{text}");
}

/// `f` in flight releases the next product early: the status line then
/// names its reference time (03:00Z) at once, not at the 3 h schedule (it
/// kept 00:00Z: the early product was the one issued by now, the old one).
#[test]
fn after_f_releases_a_forecast_early_the_status_line_names_the_new_product() {
    let mission =
        wxplan::mission::Mission::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml"))
            .unwrap_or_else(|e| panic!("{e}"));
    let mut rt = common::mission_runtime(mission, (200, 50));
    let status = |text: &str| text.lines().nth(48).unwrap_or_default().to_string();
    let text = run_script(&mut rt, "p\nwait-flight-h 1\n");
    assert!(status(&text).contains("ref 2020-05-26 00:00Z"), "{}", status(&text));
    let snap = rt.app.flight().expect("flying").clone();
    assert!(snap.t_h < 2.0, "{}", snap.t_h);
    let text = run_script(&mut rt, &format!("f\nwait-steps {}\np\n", snap.steps + 1));
    let s = rt.app.flight().expect("flying");
    assert!(s.t_h < 3.0, "still before the 3 h product: {}", s.t_h);
    assert!(status(&text).contains("ref 2020-05-26 03:00Z"), "{}", status(&text));
}

/// In fly mode the legend says which glyphs mean something else than on
/// the planning map (`●` flown, not the best path; `○` the plan, not the
/// optimum); the planning legend has no such mark, nor ASCII (whose glyphs
/// keep one meaning over both modes).
#[test]
fn the_fly_legend_marks_the_glyphs_whose_meaning_changed() {
    let legend = |text: &str, h: usize| text.lines().nth(h - 3).unwrap_or_default().to_string();
    let mission =
        wxplan::mission::Mission::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml"))
            .unwrap_or_else(|e| panic!("{e}"));
    let mut rt = common::mission_runtime(mission, (160, 48));
    let text = run_script(&mut rt, "wait-iter 1\n");
    let plan = legend(&text, 48);
    assert!(plan.contains("●best") && !plan.contains('*'), "{plan}");
    let text = run_script(&mut rt, "p\nwait-steps 1\np\n");
    let fly = legend(&text, 48);
    assert!(
        fly.contains("●flown*") && fly.contains("○plan*") && fly.contains("*not as planning"),
        "{fly}"
    );
    rt.theme.ascii = true;
    let fly = legend(&rt.screen_text(), 48);
    assert!(!fly.contains("not as planning"), "{fly}");
}
