//! Glyphs and styles. Colour is never the only carrier of meaning: every
//! class has its own glyph, in a Unicode set and an ASCII set. The styles
//! come from one table per theme (`ui::palette`): dark and light in the
//! xterm 256-colour palette, each colour with the RGB it is assumed to
//! show as; mono (NO_COLOR, plain terminals) uses no colour at all, only
//! bold, reverse and underline.

use ratatui::style::Style;
use ratatui::symbols::border;
use ratatui::text::Span;
use ratatui::widgets::Block;

use super::palette;
pub use super::palette::{Role, ThemeName};

/// Box borders in ASCII.
pub const ASCII_BORDER: border::Set = border::Set {
    top_left: "+",
    top_right: "+",
    bottom_left: "+",
    bottom_right: "+",
    vertical_left: "|",
    vertical_right: "|",
    horizontal_top: "-",
    horizontal_bottom: "-",
};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Theme {
    pub ascii: bool,
    /// Colours at all: false is the mono theme (bold, reverse, underline).
    pub color: bool,
    /// With colour: the light table (dark text on a light background)
    /// instead of the dark one.
    pub light: bool,
}

/// Map glyphs of one set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Glyphs {
    /// Shades from clear to the worst flyable class, then blocked.
    pub shades: [&'static str; 5],
    pub no_data: &'static str,
    pub hazard: &'static str,
    pub path: &'static str,
    pub optimum: &'static str,
    pub both: &'static str,
    pub start: &'static str,
    pub dest: &'static str,
    /// Wind arrows toward E, NE, N, NW, W, SW, S, SE (light, then strong).
    pub arrows: [&'static str; 8],
    pub strong_arrows: [&'static str; 8],
    pub calm: &'static str,
    pub ok: &'static str,
    pub fail: &'static str,
    pub sep: &'static str,
    pub point: &'static str,
    pub hline: &'static str,
}

pub const UNICODE: Glyphs = Glyphs {
    shades: ["·", "░", "▒", "▓", "█"],
    no_data: " ",
    hazard: "X",
    path: "●",
    optimum: "○",
    both: "◉",
    start: "S",
    dest: "D",
    arrows: ["→", "↗", "↑", "↖", "←", "↙", "↓", "↘"],
    strong_arrows: ["⇒", "⇗", "⇑", "⇖", "⇐", "⇙", "⇓", "⇘"],
    calm: "·",
    ok: "✓",
    fail: "✗",
    sep: "│",
    point: "•",
    hline: "─",
};

/// In ASCII every glyph has one meaning, over both modes: `+` is a box
/// corner only, `~` an ellipsis only, `@` the UAV only (fly mode's glyphs
/// are in `ui::fly`).
pub const ASCII: Glyphs = Glyphs {
    shades: [".", ":", "=", "%", "#"],
    no_data: " ",
    hazard: "X",
    path: "*",
    optimum: "o",
    // Not `@`: that is the UAV in fly mode.
    both: "&",
    start: "S",
    dest: "D",
    arrows: [">", ">", "^", "<", "<", "<", "v", ">"],
    strong_arrows: [">", ">", "^", "<", "<", "<", "v", ">"],
    calm: ".",
    ok: "Y",
    fail: "!",
    sep: "|",
    // The chart's marks: not `*` (the best path) nor `-` (a box's side).
    point: "\"",
    hline: "_",
};

impl Theme {
    /// The mark beside a stale vehicle (after the heartbeat timeout), so
    /// that staleness is not said by colour alone.
    pub const STALE_MARK: &'static str = "?";

    /// The link's vehicle glyph and its track's, apart from the simulated
    /// UAV's.
    pub fn vehicle_glyphs(&self) -> (&'static str, &'static str) {
        if self.ascii { ("V", ",") } else { ("▲", "∙") }
    }

    /// A theme by its name.
    pub fn named(ascii: bool, name: ThemeName) -> Theme {
        Theme {
            ascii,
            color: name != ThemeName::Mono,
            light: name == ThemeName::Light,
        }
    }

    /// This theme's name.
    pub fn name(&self) -> ThemeName {
        match (self.color, self.light) {
            (false, _) => ThemeName::Mono,
            (true, true) => ThemeName::Light,
            (true, false) => ThemeName::Dark,
        }
    }

    /// The table this theme draws with.
    pub fn table(&self) -> &'static palette::Table {
        palette::table(self.name())
    }

    pub fn glyphs(&self) -> &'static Glyphs {
        if self.ascii { &ASCII } else { &UNICODE }
    }

    /// ASCII arrows for the 8 directions: the nearest of the 4 cardinal ones
    /// (diagonals fold toward east/west, the prevailing flow).
    pub fn arrow(&self, sector: usize, strong: bool) -> &'static str {
        let g = self.glyphs();
        let s = sector % 8;
        if self.ascii {
            return match s {
                0 | 1 | 7 => ">",
                2 => "^",
                3..=5 => "<",
                _ => "v",
            };
        }
        if strong { g.strong_arrows[s] } else { g.arrows[s] }
    }

    /// A bordered box with a title, in the theme's border glyphs.
    pub fn block<'a>(&self, title: String, border_role: Role) -> Block<'a> {
        let b = Block::bordered()
            .title(Span::styled(title, self.style(Role::Title)))
            .border_style(self.style(border_role));
        if self.ascii { b.border_set(ASCII_BORDER) } else { b }
    }

    /// The style of a role: the theme's table made into a ratatui style.
    pub fn style(&self, role: Role) -> Style {
        self.table().look(role).style()
    }
}

/// Replaces the box-drawing lines ratatui's widgets draw (a chart's axes)
/// by ASCII ones inside `area`.
pub fn asciify(area: ratatui::layout::Rect, buf: &mut ratatui::buffer::Buffer) {
    for pos in area.positions() {
        if let Some(cell) = buf.cell_mut(pos) {
            let ascii = match cell.symbol() {
                "│" => "|",
                "─" => "-",
                "└" | "┌" | "┐" | "┘" | "┼" | "├" | "┤" | "┬" | "┴" => "+",
                _ => continue,
            };
            cell.set_symbol(ascii);
        }
    }
}

/// Whether the terminal's environment calls for ASCII glyphs: the locale
/// in force (the first of `LC_ALL`, `LC_CTYPE`, `LANG` that is set and not
/// empty, as POSIX reads them; none means the C locale) is not UTF-8, or
/// `TERM` is `dumb` or `linux` (the Linux console's font has few of the
/// glyphs). Pure, for tests; [`ascii_from_env`] reads the process's
/// environment.
pub fn ascii_for_env(lc_all: Option<&str>, lc_ctype: Option<&str>, lang: Option<&str>, term: Option<&str>) -> bool {
    let locale = [lc_all, lc_ctype, lang]
        .into_iter()
        .flatten()
        .find(|v| !v.is_empty())
        .unwrap_or("C");
    // The codeset follows the dot, before any @modifier: en_US.UTF-8, C.utf8.
    let codeset = locale
        .split_once('.')
        .map_or("", |(_, rest)| rest.split('@').next().unwrap_or(""));
    let utf8 = matches!(codeset.to_ascii_lowercase().as_str(), "utf-8" | "utf8");
    let plain_term = matches!(term.map(str::trim), Some("dumb" | "linux"));
    !utf8 || plain_term
}

/// Whether `TERM` names a terminal that shows no colour (no terminfo is
/// read: a short list of the usual names, with their `-variant`s).
pub fn colorless_term(term: Option<&str>) -> bool {
    const PLAIN: [&str; 10] = [
        "dumb",
        "unknown",
        "vt52",
        "vt100",
        "vt102",
        "vt220",
        "vt320",
        "vt420",
        "ansi-mono",
        "xterm-mono",
    ];
    let Some(t) = term.map(str::trim) else {
        return false;
    };
    PLAIN
        .iter()
        .any(|p| t == *p || t.strip_prefix(p).is_some_and(|rest| rest.starts_with('-')))
}

/// The theme in force: `--theme`, else the config's `theme`, else mono
/// where the config says `color = false`, `NO_COLOR` is set (and not
/// empty) or `TERM` shows no colour ([`colorless_term`]), else dark. An
/// explicit choice wins over the environment, as no-color.org asks.
pub fn pick_theme(
    flag: Option<ThemeName>,
    config: Option<ThemeName>,
    color: bool,
    no_color: bool,
    term: Option<&str>,
) -> ThemeName {
    flag.or(config)
        .unwrap_or(if !color || no_color || colorless_term(term) {
            ThemeName::Mono
        } else {
            ThemeName::Dark
        })
}

/// Whether `NO_COLOR` is set and not empty in this process's environment.
pub fn no_color_from_env() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty())
}

/// [`ascii_for_env`] on this process's environment (a variable that is not
/// valid Unicode counts as not UTF-8).
pub fn ascii_from_env() -> bool {
    let var = |name: &str| std::env::var_os(name).map(|v| v.into_string().unwrap_or_else(|_| "?".into()));
    let (all, ctype, lang, term) = (var("LC_ALL"), var("LC_CTYPE"), var("LANG"), var("TERM"));
    ascii_for_env(all.as_deref(), ctype.as_deref(), lang.as_deref(), term.as_deref())
}

impl Default for Theme {
    fn default() -> Self {
        Theme::named(false, ThemeName::Dark)
    }
}

#[cfg(test)]
mod tests {
    use super::ascii_for_env;

    #[test]
    fn ascii_is_chosen_when_the_locale_is_not_utf8_or_the_terminal_is_plain() {
        let utf = Some("en_US.UTF-8");
        // UTF-8 locales, in the spellings systems use.
        assert!(!ascii_for_env(None, None, utf, Some("xterm-256color")));
        assert!(!ascii_for_env(None, None, Some("C.utf8"), Some("screen")));
        assert!(!ascii_for_env(None, None, Some("de_DE.utf8@euro"), None));
        // No locale at all is the C locale: ASCII.
        assert!(ascii_for_env(None, None, None, Some("xterm")));
        assert!(ascii_for_env(None, None, Some("C"), Some("xterm")));
        assert!(ascii_for_env(None, None, Some("POSIX"), Some("xterm")));
        assert!(ascii_for_env(None, None, Some("en_US.ISO-8859-1"), Some("xterm")));
        // LC_ALL overrides LC_CTYPE, which overrides LANG; empty ones are skipped.
        assert!(ascii_for_env(Some("C"), utf, utf, Some("xterm")));
        assert!(!ascii_for_env(utf, Some("C"), Some("C"), Some("xterm")));
        assert!(ascii_for_env(None, Some("C"), utf, Some("xterm")));
        assert!(!ascii_for_env(Some(""), Some(""), utf, Some("xterm")));
        assert!(!ascii_for_env(Some(""), utf, Some("C"), Some("xterm")));
        // The plain terminals, whatever the locale.
        assert!(ascii_for_env(None, None, utf, Some("dumb")));
        assert!(ascii_for_env(utf, None, None, Some("linux")));
        assert!(!ascii_for_env(utf, None, None, Some("linux-ish")));
    }
}

#[cfg(test)]
mod colour_tests {
    use super::{ASCII, Role, Theme};
    use crate::ui::fly;

    #[test]
    fn the_uav_and_the_repulsion_have_colours_of_their_own() {
        let t = Theme::default();
        let shading = [
            Role::Clear,
            Role::Low,
            Role::Mid,
            Role::High,
            Role::Blocked,
            Role::NoData,
        ];
        let uav = t.style(Role::Uav);
        for r in shading {
            let sh = t.style(r);
            assert_ne!(uav.fg, sh.fg, "{r:?}");
            assert!(uav.bg.is_some() && uav.bg != sh.fg && uav.bg != sh.bg, "{r:?}");
        }
        let rep = t.style(Role::Repulsion).fg;
        for r in [Role::Hazard, Role::High, Role::Blocked] {
            assert_ne!(rep, t.style(r).fg, "{r:?}");
        }
    }

    #[test]
    fn in_ascii_each_map_glyph_has_one_meaning() {
        let f = fly::ASCII;
        let g = ASCII;
        // Everything drawn on either map, with what it means.
        let mut glyphs: Vec<(&str, &str)> = vec![
            (g.path, "best path"),
            (g.optimum, "optimum"),
            (g.both, "both paths"),
            (g.start, "start"),
            (g.dest, "destination"),
            (f.uav, "UAV"),
            (f.track, "flown"),
            (f.plan, "plan"),
            (f.old_plan, "old plan"),
            (f.replan, "replan"),
            (f.ring, "hazard radius"),
            (f.attraction[0], "attraction"),
            (f.repulsion[0], "repulsion"),
            (f.resultant[0], "resultant"),
            // The chrome and marks beside the map.
            ("+", "box corner"),
            ("|", "box side"),
            ("-", "box top"),
            ("~", "ellipsis"),
            (g.ok, "constraint met"),
            (g.fail, "constraint broken"),
            ("V", "vehicle"),
            (",", "vehicle track"),
            // The convergence chart's marks.
            (g.point, "chart: best time per iteration"),
            (g.hline, "chart: the optimum's level"),
        ];
        for (k, s) in g.shades.iter().enumerate() {
            glyphs.push((s, ["clear", "low", "mid", "high", "blocked"][k]));
        }
        for a in [">", "^", "<", "v"] {
            glyphs.push((a, "wind"));
        }
        assert_eq!(g.hazard, f.core, "an operator's hazard flies as a core");
        for (i, (a, what)) in glyphs.iter().enumerate() {
            for (b, other) in &glyphs[i + 1..] {
                assert_ne!(a, b, "`{a}` is both {what} and {other}");
            }
        }
    }
}
