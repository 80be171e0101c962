//! Keys as the console sees them, independent of any terminal library.
//!
//! A key is written in bindings, configs and key scripts as a name: a single
//! character (`q`, `?`, `[`, `F`), a named key (`space`, `left`, `esc`,
//! `enter`, `tab`, `backspace`, `home`, `end`, `pageup`, `pagedown`, `f1` ..
//! `f12`) or either with modifiers (`ctrl+c`, `alt+x`, `shift+left`).

use std::fmt;

/// A key name that is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a key such as `q`, `space`, `left`, `ctrl+c`, got `{}`", super::text::excerpt(.0))]
pub struct KeyError(pub String);

/// The key itself, without modifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum KeyCode {
    Char(char),
    Left,
    Right,
    Up,
    Down,
    Esc,
    Enter,
    Tab,
    BackTab,
    Backspace,
    Home,
    End,
    PageUp,
    PageDown,
    F(u8),
}

/// A key with its modifiers. Shift is folded into the character for
/// character keys (`F` rather than `shift+f`), so it is kept only for the
/// named keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key {
    pub code: KeyCode,
    pub ctrl: bool,
    pub alt: bool,
    pub shift: bool,
}

impl Key {
    pub const fn plain(code: KeyCode) -> Key {
        Key {
            code,
            ctrl: false,
            alt: false,
            shift: false,
        }
    }

    pub const fn char(c: char) -> Key {
        Key::plain(KeyCode::Char(c))
    }

    pub const fn ctrl(c: char) -> Key {
        Key {
            code: KeyCode::Char(c),
            ctrl: true,
            alt: false,
            shift: false,
        }
    }

    /// A key with shift dropped for character keys (their case carries it).
    pub fn normalized(mut self) -> Key {
        if let KeyCode::Char(c) = self.code {
            self.shift = false;
            if self.ctrl {
                self.code = KeyCode::Char(c.to_ascii_lowercase());
            }
        }
        self
    }

    /// Parses a key name such as `q`, `space`, `ctrl+c` or `shift+left`.
    pub fn parse(text: &str) -> Result<Key, KeyError> {
        let expected = || KeyError(text.to_string());
        if text.is_empty() {
            return Err(expected());
        }
        // A lone "+" is the plus key; "ctrl++" is ctrl and plus.
        let mut rest = text;
        let (mut ctrl, mut alt, mut shift) = (false, false, false);
        loop {
            let lower = rest.to_ascii_lowercase();
            if let Some(r) = lower.strip_prefix("ctrl+").filter(|r| !r.is_empty()) {
                ctrl = true;
                rest = &rest[rest.len() - r.len()..];
            } else if let Some(r) = lower.strip_prefix("alt+").filter(|r| !r.is_empty()) {
                alt = true;
                rest = &rest[rest.len() - r.len()..];
            } else if let Some(r) = lower.strip_prefix("shift+").filter(|r| !r.is_empty()) {
                shift = true;
                rest = &rest[rest.len() - r.len()..];
            } else {
                break;
            }
        }
        let mut chars = rest.chars();
        let code = match (chars.next(), chars.next()) {
            (Some(c), None) if !c.is_control() => KeyCode::Char(c),
            _ => match rest.to_ascii_lowercase().as_str() {
                "space" => KeyCode::Char(' '),
                "left" => KeyCode::Left,
                "right" => KeyCode::Right,
                "up" => KeyCode::Up,
                "down" => KeyCode::Down,
                "esc" | "escape" => KeyCode::Esc,
                "enter" | "return" => KeyCode::Enter,
                "tab" => KeyCode::Tab,
                "backtab" => KeyCode::BackTab,
                "backspace" => KeyCode::Backspace,
                "home" => KeyCode::Home,
                "end" => KeyCode::End,
                "pageup" => KeyCode::PageUp,
                "pagedown" => KeyCode::PageDown,
                "plus" => KeyCode::Char('+'),
                "minus" => KeyCode::Char('-'),
                f if f.starts_with('f') => match f[1..].parse::<u8>() {
                    Ok(n @ 1..=12) => KeyCode::F(n),
                    _ => return Err(expected()),
                },
                _ => return Err(expected()),
            },
        };
        Ok(Key { code, ctrl, alt, shift }.normalized())
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.ctrl {
            f.write_str("ctrl+")?;
        }
        if self.alt {
            f.write_str("alt+")?;
        }
        if self.shift {
            f.write_str("shift+")?;
        }
        match self.code {
            KeyCode::Char(' ') => f.write_str("space"),
            KeyCode::Char(c) => write!(f, "{c}"),
            KeyCode::Left => f.write_str("left"),
            KeyCode::Right => f.write_str("right"),
            KeyCode::Up => f.write_str("up"),
            KeyCode::Down => f.write_str("down"),
            KeyCode::Esc => f.write_str("esc"),
            KeyCode::Enter => f.write_str("enter"),
            KeyCode::Tab => f.write_str("tab"),
            KeyCode::BackTab => f.write_str("backtab"),
            KeyCode::Backspace => f.write_str("backspace"),
            KeyCode::Home => f.write_str("home"),
            KeyCode::End => f.write_str("end"),
            KeyCode::PageUp => f.write_str("pageup"),
            KeyCode::PageDown => f.write_str("pagedown"),
            KeyCode::F(n) => write!(f, "f{n}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for name in [
            "q",
            "?",
            "[",
            "]",
            "+",
            "-",
            "F",
            "space",
            "left",
            "esc",
            "ctrl+c",
            "alt+x",
            "shift+left",
            "f5",
        ] {
            let k = Key::parse(name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(k.to_string(), name);
        }
    }

    #[test]
    fn modifiers_and_aliases() {
        assert_eq!(Key::parse("ctrl+C"), Ok(Key::ctrl('c')));
        assert_eq!(Key::parse("CTRL+c"), Ok(Key::ctrl('c')));
        assert_eq!(Key::parse("plus"), Ok(Key::char('+')));
        assert_eq!(Key::parse("ctrl++"), Ok(Key::ctrl('+')));
        assert_eq!(Key::parse("Space"), Ok(Key::char(' ')));
        assert_ne!(Key::parse("F"), Key::parse("f"));
    }

    #[test]
    fn bad_names_say_what_was_expected() {
        for bad in ["", "spcae", "ctrl+", "f13", "f0", "leftt", "\u{7}", "ctrl+\u{1b}"] {
            let err = Key::parse(bad).expect_err(bad).to_string();
            assert!(err.contains("expected a key"), "{err}");
        }
    }
}
