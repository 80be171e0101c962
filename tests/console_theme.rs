//! The themes (issue 24, item 3): every foreground/background pair of the
//! dark, light and mono tables at a WCAG contrast of at least 4.5:1,
//! computed from the RGB the tables declare; the views draw only from the
//! tables; mono draws no colour; the choice from `--theme`, the config,
//! NO_COLOR and TERM.

mod common;

use std::path::Path;
use std::process::Command;

use common::{fixture_runtime, run_script};
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};
use wxplan::ui::Theme;
use wxplan::ui::palette::{self, LAYERED, Role, Table, ThemeName, contrast, xterm_rgb};
use wxplan::ui::theme::{colorless_term, pick_theme};

const MIN_CONTRAST: f64 = 4.5;

fn tables() -> [&'static Table; 3] {
    [&palette::DARK, &palette::LIGHT, &palette::MONO]
}

#[test]
fn every_pair_of_every_theme_has_a_contrast_of_at_least_4_5() {
    let mut checked = 0;
    for t in tables() {
        for role in Role::all() {
            let (fg, bg) = t.rgb_pair(role);
            let c = contrast(fg, bg);
            assert!(
                c >= MIN_CONTRAST,
                "{}: {role:?} is {fg:?} on {bg:?}, contrast {c:.2}:1",
                t.name
            );
            checked += 1;
        }
        // A role drawn over another's background.
        for (top, under) in LAYERED {
            let fg = t.rgb_pair(top).0;
            let bg = t.look(under).bg.map_or(t.paper, |i| i.rgb);
            let c = contrast(fg, bg);
            assert!(
                c >= MIN_CONTRAST,
                "{}: {top:?} over {under:?} is {fg:?} on {bg:?}, contrast {c:.2}:1",
                t.name
            );
        }
    }
    assert_eq!(checked, 3 * Role::all().len());
}

#[test]
fn the_contrast_formula_is_wcag_s() {
    // The reference values: black on white 21:1, a colour on itself 1:1,
    // WCAG's own example grey #767676 on white just over 4.5:1.
    assert!((contrast([0, 0, 0], [255, 255, 255]) - 21.0).abs() < 1e-9);
    assert!((contrast([12, 34, 56], [12, 34, 56]) - 1.0).abs() < 1e-9);
    let grey = contrast([0x76, 0x76, 0x76], [255, 255, 255]);
    assert!((4.5..4.6).contains(&grey), "{grey}");
    // The colours the issue measured on white: yellow and cyan fail.
    assert!(contrast([255, 255, 0], [255, 255, 255]) < 1.1);
}

#[test]
fn each_declared_rgb_is_xterm_s_default_for_its_index() {
    for t in tables() {
        for ink in palette::inks(t) {
            assert_eq!(ink.rgb, xterm_rgb(ink.index), "{}: index {}", t.name, ink.index);
        }
    }
    assert_eq!(xterm_rgb(16), [0, 0, 0]);
    assert_eq!(xterm_rgb(231), [255, 255, 255]);
    assert_eq!(xterm_rgb(25), [0x00, 0x5f, 0xaf]);
    assert_eq!(xterm_rgb(244), [0x80, 0x80, 0x80]);
}

#[test]
fn mono_uses_bold_reverse_and_underline_only() {
    let t = &palette::MONO;
    let mut marked = 0;
    for role in Role::all() {
        let l = t.look(role);
        assert_eq!((l.fg, l.bg), (None, None), "{role:?}");
        marked += usize::from(l.bold || l.reverse || l.underline);
    }
    assert!(marked >= 8, "{marked}");
    // What must stay apart without colour.
    let s = |r| t.look(r).style();
    assert!(s(Role::Path).add_modifier.contains(Modifier::BOLD));
    assert!(s(Role::Cursor).add_modifier.contains(Modifier::REVERSED));
    assert!(s(Role::Uav).add_modifier.contains(Modifier::UNDERLINED));
}

/// The RGB a cell shows in under a table: its colours, the terminal's own
/// where it has none, swapped when reversed.
fn cell_rgb(t: &Table, c: &ratatui::buffer::Cell) -> ([u8; 3], [u8; 3]) {
    let rgb = |col: Color, own: [u8; 3]| match col {
        Color::Reset => Some(own),
        Color::Indexed(i) => Some(xterm_rgb(i)),
        _ => None,
    };
    let fg = rgb(c.fg, t.text).unwrap_or_else(|| panic!("{}: a colour not from the table: {c:?}", t.name));
    let bg = rgb(c.bg, t.paper).unwrap_or_else(|| panic!("{}: a colour not from the table: {c:?}", t.name));
    if c.modifier.contains(Modifier::REVERSED) {
        (bg, fg)
    } else {
        (fg, bg)
    }
}

fn check_screen(t: &Table, buf: &Buffer, what: &str) -> usize {
    let mut coloured = 0;
    for c in buf.content() {
        if c.symbol().trim().is_empty() {
            continue;
        }
        let (fg, bg) = cell_rgb(t, c);
        let k = contrast(fg, bg);
        assert!(
            k >= MIN_CONTRAST,
            "{}: {what}: `{}` at {k:.2}:1 ({c:?})",
            t.name,
            c.symbol()
        );
        coloured += usize::from(c.fg != Color::Reset || c.bg != Color::Reset);
    }
    coloured
}

#[test]
fn every_cell_drawn_in_each_theme_reads_at_4_5_to_1() {
    for name in ThemeName::ALL {
        let mut rt = fixture_runtime(20, 30, (120, 40), false);
        rt.theme = Theme::named(false, name);
        let t = rt.theme.table();
        run_script(&mut rt, "wait-iter 8\n");
        let mut total = 0;
        for (keys, what) in [("", "main"), ("i\n", "inspector"), ("i\nm\n", "layer"), ("?\n", "help")] {
            run_script(&mut rt, keys);
            total += check_screen(t, &rt.render(120, 40), what);
            total += check_screen(t, &rt.render(80, 24), what);
        }
        if name == ThemeName::Mono {
            assert_eq!(total, 0, "mono drew a colour");
        } else {
            assert!(total > 100, "{name}: only {total} coloured cells");
        }
    }
}

#[test]
fn the_views_take_every_colour_from_the_tables() {
    let ui = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/console/src/ui");
    let mut seen = 0;
    for e in std::fs::read_dir(&ui).expect("ui folder") {
        let p = e.expect("entry").path();
        if p.extension().is_none_or(|x| x != "rs") || p.ends_with("palette.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&p).expect("read");
        for (n, line) in text.lines().enumerate() {
            assert!(
                !line.contains("Color::") && !line.contains("Modifier::"),
                "{}:{}: a style outside the theme tables: {line}",
                p.display(),
                n + 1
            );
        }
        seen += 1;
    }
    assert!(seen >= 10, "{seen}");
}

#[test]
fn terminals_without_colour_are_named_without_terminfo() {
    for t in ["dumb", "vt100", "vt102", "vt220", "vt100-am", "unknown", " vt52 "] {
        assert!(colorless_term(Some(t)), "{t}");
    }
    for t in [
        "xterm",
        "xterm-256color",
        "screen",
        "tmux-256color",
        "linux",
        "vt100x",
        "dumbo",
    ] {
        assert!(!colorless_term(Some(t)), "{t}");
    }
    assert!(!colorless_term(None));
}

#[test]
fn the_theme_is_the_flag_then_the_config_then_the_environment() {
    use ThemeName::*;
    let xterm = Some("xterm-256color");
    assert_eq!(pick_theme(None, None, true, false, xterm), Dark);
    assert_eq!(pick_theme(None, None, true, true, xterm), Mono, "NO_COLOR");
    assert_eq!(pick_theme(None, None, true, false, Some("vt100")), Mono, "TERM=vt100");
    assert_eq!(pick_theme(None, None, true, false, Some("dumb")), Mono, "TERM=dumb");
    assert_eq!(pick_theme(None, None, false, false, xterm), Mono, "color = false");
    assert_eq!(pick_theme(None, Some(Light), true, true, xterm), Light);
    assert_eq!(pick_theme(Some(Light), Some(Mono), false, false, xterm), Light);
    assert_eq!(pick_theme(Some(Dark), None, true, true, Some("vt100")), Dark);
}

fn wxplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR")
        .output()
        .expect("run wxplan")
}

#[test]
fn a_theme_that_is_not_one_is_refused_in_one_line() {
    let out = wxplan(&["tui", "--theme", "solarized", "--keys", "/dev/null"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("expected a theme dark, light or mono, got `solarized`"),
        "{err}"
    );
    let dir = std::env::temp_dir().join(format!("wxplan-theme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "theme = 3\n").expect("write");
    let out = wxplan(&["tui", "--config", cfg.to_str().expect("utf-8"), "--keys", "/dev/null"]);
    assert_ne!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("c.toml:1: theme: expected \"dark\", \"light\" or \"mono\", got 3"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
