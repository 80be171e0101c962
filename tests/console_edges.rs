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
