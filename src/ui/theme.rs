//! Glyphs and styles. Colour is never the only carrier of meaning: every
//! class has its own glyph, in a Unicode set and an ASCII set. The colour
//! theme uses the 16 named ANSI colours; the mono theme (NO_COLOR) uses no
//! colour at all, only bold and reverse.

use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::border;
use ratatui::text::Span;
use ratatui::widgets::Block;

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

/// What a styled piece of the screen is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Clear,
    Low,
    Mid,
    High,
    Blocked,
    NoData,
    Hazard,
    Path,
    Optimum,
    Endpoint,
    Cursor,
    Title,
    Label,
    Good,
    Bad,
    Dim,
    Strong,
    Status,
    Warn,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Theme {
    pub ascii: bool,
    pub color: bool,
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

pub const ASCII: Glyphs = Glyphs {
    shades: [".", ":", "+", "%", "#"],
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
    ok: "+",
    fail: "!",
    sep: "|",
    point: "*",
    hline: "-",
};

impl Theme {
    /// The theme for the flags and the environment (`NO_COLOR` set and not
    /// empty turns colour off).
    pub fn new(ascii: bool, color: bool) -> Theme {
        let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
        Theme {
            ascii,
            color: color && !no_color,
        }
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

    pub fn style(&self, role: Role) -> Style {
        let s = Style::new();
        if !self.color {
            return match role {
                Role::Path | Role::Endpoint | Role::Title | Role::Strong | Role::Bad | Role::Warn => {
                    s.add_modifier(Modifier::BOLD)
                }
                Role::Cursor | Role::Status => s.add_modifier(Modifier::REVERSED),
                _ => s,
            };
        }
        match role {
            Role::Clear => s.fg(Color::DarkGray),
            Role::Low => s.fg(Color::Yellow),
            Role::Mid => s.fg(Color::LightRed),
            Role::High => s.fg(Color::Magenta),
            Role::Blocked => s.fg(Color::Red),
            Role::NoData => s.fg(Color::DarkGray),
            Role::Hazard => s.fg(Color::LightMagenta).add_modifier(Modifier::BOLD),
            Role::Path => s.fg(Color::LightCyan).add_modifier(Modifier::BOLD),
            Role::Optimum => s.fg(Color::LightGreen),
            Role::Endpoint => s.fg(Color::White).add_modifier(Modifier::BOLD),
            Role::Cursor => s.add_modifier(Modifier::REVERSED),
            Role::Title => s.fg(Color::Cyan).add_modifier(Modifier::BOLD),
            Role::Label => s.fg(Color::Gray),
            Role::Good => s.fg(Color::Green),
            Role::Bad => s.fg(Color::Red).add_modifier(Modifier::BOLD),
            Role::Dim => s.fg(Color::DarkGray),
            Role::Strong => s.fg(Color::White).add_modifier(Modifier::BOLD),
            Role::Status => s.fg(Color::Black).bg(Color::Cyan),
            Role::Warn => s.fg(Color::Yellow).add_modifier(Modifier::BOLD),
        }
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

impl Default for Theme {
    fn default() -> Self {
        Theme {
            ascii: false,
            color: true,
        }
    }
}
