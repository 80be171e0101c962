//! The themes' tables: for each role of the screen, the colours and
//! attributes each theme draws it with.
//!
//! Dark and light use the xterm 256-colour palette (its 6x6x6 cube and grey
//! ramp, which terminals rarely remap, unlike the 16 named colours); each
//! colour is declared with the RGB it is assumed to show as (xterm's
//! default for that index), and each table with the terminal's own text and
//! background colours it assumes. `tests/console_theme.rs` computes the
//! WCAG contrast of every pair the views draw from these numbers. Mono
//! uses no colour, only bold, reverse and underline.

use ratatui::style::{Color, Modifier, Style};

pub use crate::app::theme_name::{ThemeName, ThemeNameError};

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
    /// The UAV in fly mode: on a background no shading uses.
    Uav,
    /// The repulsion arrows: not the cores' colour.
    Repulsion,
    /// A point of a 4D plan's path, by the product in force at its arrival
    /// (`band`, from take-off's); `shown` when the map shows that product.
    Arrival {
        band: u8,
        shown: bool,
    },
}

/// The arrival bands a table has colours for (the bands repeat past them).
pub const ARRIVAL_BANDS: u8 = 5;

impl Role {
    /// Every role the views draw, each arrival band shown and not.
    pub fn all() -> Vec<Role> {
        use Role::*;
        let mut v = vec![
            Clear, Low, Mid, High, Blocked, NoData, Hazard, Path, Optimum, Endpoint, Cursor, Title, Label, Good, Bad,
            Dim, Strong, Status, Warn, Uav, Repulsion,
        ];
        for band in 0..ARRIVAL_BANDS {
            v.push(Arrival { band, shown: false });
            v.push(Arrival { band, shown: true });
        }
        v
    }
}

/// The roles the views draw over another role's background, keeping it
/// (a cell's style patched, not replaced): (the one on top, the one under).
/// The link's vehicle and its stale mark can sit on the simulated UAV's
/// cell in a live flight.
pub const LAYERED: [(Role, Role); 3] = [
    (Role::Strong, Role::Uav),
    (Role::Dim, Role::Uav),
    (Role::Bad, Role::Uav),
];

/// A colour as a table declares it: the xterm palette index the terminal
/// is sent, and the RGB assumed for it (xterm's default for the index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ink {
    pub index: u8,
    pub rgb: [u8; 3],
}

const fn ink(index: u8, rgb: u32) -> Ink {
    Ink {
        index,
        rgb: [(rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8],
    }
}

/// How a role is drawn: colours (none: the terminal's own) and attributes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Look {
    pub fg: Option<Ink>,
    pub bg: Option<Ink>,
    pub bold: bool,
    pub underline: bool,
    pub reverse: bool,
}

impl Look {
    const fn fg(ink: Ink) -> Look {
        Look {
            fg: Some(ink),
            bg: None,
            bold: false,
            underline: false,
            reverse: false,
        }
    }

    const fn bold(self) -> Look {
        Look { bold: true, ..self }
    }

    const fn underline(self) -> Look {
        Look {
            underline: true,
            ..self
        }
    }

    const fn reverse(self) -> Look {
        Look { reverse: true, ..self }
    }

    const fn on(self, bg: Ink) -> Look {
        Look { bg: Some(bg), ..self }
    }

    const PLAIN: Look = Look {
        fg: None,
        bg: None,
        bold: false,
        underline: false,
        reverse: false,
    };

    /// The ratatui style.
    pub fn style(&self) -> Style {
        let mut s = Style::new();
        if let Some(f) = self.fg {
            s = s.fg(Color::Indexed(f.index));
        }
        if let Some(b) = self.bg {
            s = s.bg(Color::Indexed(b.index));
        }
        let mut m = Modifier::empty();
        m.set(Modifier::BOLD, self.bold);
        m.set(Modifier::UNDERLINED, self.underline);
        m.set(Modifier::REVERSED, self.reverse);
        s.add_modifier(m)
    }
}

/// One theme's table.
#[derive(Debug)]
pub struct Table {
    pub name: ThemeName,
    /// The terminal's own text colour the theme is made for (drawn where a
    /// role sets no foreground).
    pub text: [u8; 3],
    /// The terminal's own background the theme is made for.
    pub paper: [u8; 3],
    looks: fn(Role) -> Look,
    arrival: Option<[Ink; ARRIVAL_BANDS as usize]>,
}

impl Table {
    pub fn look(&self, role: Role) -> Look {
        match (role, self.arrival) {
            (Role::Arrival { band, shown }, Some(colours)) => {
                let l = Look::fg(colours[usize::from(band) % colours.len()]).bold();
                if shown { l.underline() } else { l }
            }
            _ => (self.looks)(role),
        }
    }

    /// The colours (foreground, background) a role shows in, as RGB: the
    /// terminal's own where the role sets none, swapped when reversed
    /// (the contrast is the same).
    pub fn rgb_pair(&self, role: Role) -> ([u8; 3], [u8; 3]) {
        let l = self.look(role);
        let fg = l.fg.map_or(self.text, |i| i.rgb);
        let bg = l.bg.map_or(self.paper, |i| i.rgb);
        if l.reverse { (bg, fg) } else { (fg, bg) }
    }
}

/// The table of a theme.
pub fn table(name: ThemeName) -> &'static Table {
    match name {
        ThemeName::Dark => &DARK,
        ThemeName::Light => &LIGHT,
        ThemeName::Mono => &MONO,
    }
}

/// For a dark background: xterm's default black, with light grey text.
pub static DARK: Table = Table {
    name: ThemeName::Dark,
    text: [0xe5, 0xe5, 0xe5],
    paper: [0x00, 0x00, 0x00],
    looks: dark,
    arrival: Some([
        ink(123, 0x87ffff),
        ink(111, 0x87afff),
        ink(231, 0xffffff),
        ink(80, 0x5fd7d7),
        ink(69, 0x5f87ff),
    ]),
};

fn dark(role: Role) -> Look {
    let grey = ink(245, 0x8a8a8a);
    let white = ink(231, 0xffffff);
    match role {
        Role::Clear | Role::NoData | Role::Dim => Look::fg(grey),
        Role::Low => Look::fg(ink(226, 0xffff00)),
        Role::Mid => Look::fg(ink(208, 0xff8700)),
        Role::High => Look::fg(ink(171, 0xd75fff)),
        Role::Blocked => Look::fg(ink(196, 0xff0000)),
        Role::Hazard => Look::fg(ink(201, 0xff00ff)).bold(),
        Role::Path => Look::fg(ink(51, 0x00ffff)).bold(),
        Role::Optimum => Look::fg(ink(120, 0x87ff87)),
        Role::Endpoint | Role::Strong => Look::fg(white).bold(),
        Role::Cursor => Look::PLAIN.reverse(),
        Role::Title => Look::fg(ink(44, 0x00d7d7)).bold(),
        Role::Label => Look::fg(ink(250, 0xbcbcbc)),
        Role::Good => Look::fg(ink(40, 0x00d700)),
        Role::Bad => Look::fg(ink(203, 0xff5f5f)).bold(),
        Role::Status => Look::fg(ink(16, 0x000000)).on(ink(44, 0x00d7d7)),
        Role::Warn => Look::fg(ink(220, 0xffd700)).bold(),
        Role::Uav => Look::fg(white).on(ink(17, 0x00005f)).bold(),
        Role::Repulsion => Look::fg(ink(75, 0x5fafff)).bold(),
        Role::Arrival { .. } => Look::fg(white).bold(),
    }
}

/// For a light background: white, with black text.
pub static LIGHT: Table = Table {
    name: ThemeName::Light,
    text: [0x00, 0x00, 0x00],
    paper: [0xff, 0xff, 0xff],
    looks: light,
    arrival: Some([
        ink(23, 0x005f5f),
        ink(18, 0x000087),
        ink(16, 0x000000),
        ink(53, 0x5f005f),
        ink(20, 0x0000d7),
    ]),
};

fn light(role: Role) -> Look {
    let grey = ink(241, 0x626262);
    let black = ink(16, 0x000000);
    match role {
        Role::Clear | Role::NoData | Role::Dim => Look::fg(grey),
        Role::Low => Look::fg(ink(94, 0x875f00)),
        Role::Mid => Look::fg(ink(130, 0xaf5f00)),
        Role::High => Look::fg(ink(127, 0xaf00af)),
        Role::Blocked => Look::fg(ink(160, 0xd70000)),
        Role::Hazard => Look::fg(ink(90, 0x870087)).bold(),
        Role::Path => Look::fg(ink(25, 0x005faf)).bold(),
        Role::Optimum => Look::fg(ink(22, 0x005f00)),
        Role::Endpoint | Role::Strong => Look::fg(black).bold(),
        Role::Cursor => Look::PLAIN.reverse(),
        Role::Title => Look::fg(ink(24, 0x005f87)).bold(),
        Role::Label => Look::fg(ink(238, 0x444444)),
        Role::Good => Look::fg(ink(28, 0x008700)),
        Role::Bad => Look::fg(ink(124, 0xaf0000)).bold(),
        Role::Status => Look::fg(ink(231, 0xffffff)).on(ink(24, 0x005f87)),
        Role::Warn => Look::fg(ink(130, 0xaf5f00)).bold(),
        Role::Uav => Look::fg(black).on(ink(229, 0xffffaf)).bold(),
        Role::Repulsion => Look::fg(ink(19, 0x0000af)).bold(),
        Role::Arrival { .. } => Look::fg(black).bold(),
    }
}

/// No colour: the terminal's own text on its own background (assumed
/// xterm's default black on white), marks by attribute alone.
pub static MONO: Table = Table {
    name: ThemeName::Mono,
    text: [0x00, 0x00, 0x00],
    paper: [0xff, 0xff, 0xff],
    looks: mono,
    arrival: None,
};

fn mono(role: Role) -> Look {
    match role {
        Role::Path | Role::Endpoint | Role::Title | Role::Strong | Role::Bad | Role::Warn => Look::PLAIN.bold(),
        Role::Cursor | Role::Status => Look::PLAIN.reverse(),
        Role::Uav | Role::Arrival { shown: true, .. } => Look::PLAIN.bold().underline(),
        Role::Arrival { .. } => Look::PLAIN.bold(),
        _ => Look::PLAIN,
    }
}

/// The RGB xterm shows for a palette index by default: the 16 system
/// colours, the 6x6x6 cube (levels 0, 95, 135, ..., 255) and the grey ramp
/// (8, 18, ..., 238).
pub fn xterm_rgb(index: u8) -> [u8; 3] {
    const SYSTEM: [[u8; 3]; 16] = [
        [0, 0, 0],
        [205, 0, 0],
        [0, 205, 0],
        [205, 205, 0],
        [0, 0, 238],
        [205, 0, 205],
        [0, 205, 205],
        [229, 229, 229],
        [127, 127, 127],
        [255, 0, 0],
        [0, 255, 0],
        [255, 255, 0],
        [92, 92, 255],
        [255, 0, 255],
        [0, 255, 255],
        [255, 255, 255],
    ];
    let level = |v: u8| if v == 0 { 0 } else { 55 + 40 * v };
    match index {
        0..=15 => SYSTEM[usize::from(index)],
        16..=231 => {
            let i = index - 16;
            [level(i / 36), level(i / 6 % 6), level(i % 6)]
        }
        _ => {
            let g = 8 + 10 * (index - 232);
            [g, g, g]
        }
    }
}

/// WCAG 2 relative luminance of an sRGB colour.
pub fn relative_luminance(rgb: [u8; 3]) -> f64 {
    let lin = |c: u8| {
        let v = f64::from(c) / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(rgb[0]) + 0.7152 * lin(rgb[1]) + 0.0722 * lin(rgb[2])
}

/// WCAG 2 contrast ratio of two colours (1 to 21).
pub fn contrast(a: [u8; 3], b: [u8; 3]) -> f64 {
    let (la, lb) = (relative_luminance(a), relative_luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// Every ink a table declares, for checking its RGB against the index.
pub fn inks(t: &Table) -> Vec<Ink> {
    let mut v: Vec<Ink> = Role::all()
        .into_iter()
        .flat_map(|r| {
            let l = t.look(r);
            [l.fg, l.bg]
        })
        .flatten()
        .collect();
    v.dedup();
    v
}
