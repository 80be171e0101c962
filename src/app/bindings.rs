//! The binding table: one list of (command, keys, group, description) that
//! feeds the keymap, the `?` help overlay and the status-line hints.
//!
//! Every essential command has a plain key that works over SSH; none needs
//! Ctrl-H, Alt or an F key. `ctrl+c` always quits, whatever the config says.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::keys::{Key, KeyCode};

/// What a key can ask for. The kebab-case names are the config's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Command {
    Pause,
    Step,
    Slower,
    Faster,
    Restart,
    CycleAlgorithm,
    Compare,
    CycleLayer,
    ToggleOptimum,
    CursorLeft,
    CursorDown,
    CursorUp,
    CursorRight,
    Inspector,
    Hazard,
    NextForecast,
    PrevForecast,
    LevelUp,
    LevelDown,
    Fly,
    LeaveFly,
    TimeSlower,
    TimeFaster,
    SuddenHazard,
    RadiusDown,
    RadiusUp,
    Export,
    Help,
    Quit,
}

/// Groups of the help overlay, in display order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    Run,
    Map,
    Scenario,
    Flight,
    Console,
}

impl Group {
    pub fn title(self) -> &'static str {
        match self {
            Group::Run => "Run",
            Group::Map => "Map",
            Group::Scenario => "Scenario",
            Group::Flight => "Flight",
            Group::Console => "Console",
        }
    }
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Binding {
    pub command: Command,
    pub keys: Vec<Key>,
    pub group: Group,
    /// One line for the help overlay.
    pub description: &'static str,
    /// A word or two for the status-line hints; `None` keeps it off the line.
    pub hint: Option<&'static str>,
}

impl Command {
    /// Every command, in table order.
    pub const ALL: [Command; 29] = [
        Command::Pause,
        Command::Step,
        Command::Slower,
        Command::Faster,
        Command::Restart,
        Command::CycleAlgorithm,
        Command::Compare,
        Command::CycleLayer,
        Command::ToggleOptimum,
        Command::CursorLeft,
        Command::CursorDown,
        Command::CursorUp,
        Command::CursorRight,
        Command::Inspector,
        Command::Hazard,
        Command::NextForecast,
        Command::PrevForecast,
        Command::LevelUp,
        Command::LevelDown,
        Command::Fly,
        Command::LeaveFly,
        Command::TimeSlower,
        Command::TimeFaster,
        Command::SuddenHazard,
        Command::RadiusDown,
        Command::RadiusUp,
        Command::Export,
        Command::Help,
        Command::Quit,
    ];

    /// The config name (kebab-case).
    pub fn name(self) -> &'static str {
        match self {
            Command::Pause => "pause",
            Command::Step => "step",
            Command::Slower => "slower",
            Command::Faster => "faster",
            Command::Restart => "restart",
            Command::CycleAlgorithm => "cycle-algorithm",
            Command::Compare => "compare",
            Command::CycleLayer => "cycle-layer",
            Command::ToggleOptimum => "toggle-optimum",
            Command::CursorLeft => "cursor-left",
            Command::CursorDown => "cursor-down",
            Command::CursorUp => "cursor-up",
            Command::CursorRight => "cursor-right",
            Command::Inspector => "inspector",
            Command::Hazard => "hazard",
            Command::NextForecast => "next-forecast",
            Command::PrevForecast => "prev-forecast",
            Command::LevelUp => "level-up",
            Command::LevelDown => "level-down",
            Command::Fly => "fly",
            Command::LeaveFly => "leave-fly",
            Command::TimeSlower => "time-slower",
            Command::TimeFaster => "time-faster",
            Command::SuddenHazard => "sudden-hazard",
            Command::RadiusDown => "radius-down",
            Command::RadiusUp => "radius-up",
            Command::Export => "export",
            Command::Help => "help",
            Command::Quit => "quit",
        }
    }

    pub fn from_name(name: &str) -> Option<Command> {
        Command::ALL.into_iter().find(|c| c.name() == name)
    }

    fn default_row(self) -> (&'static [&'static str], Group, &'static str, Option<&'static str>) {
        use Command::*;
        match self {
            Pause => (&["space"], Group::Run, "pause / resume", Some("pause")),
            Step => (&["n"], Group::Run, "one iteration (paused)", Some("step")),
            Slower => (&["["], Group::Run, "slower (iterations/s)", None),
            Faster => (&["]"], Group::Run, "faster (iterations/s)", None),
            Restart => (&["r"], Group::Run, "restart, new seed", Some("restart")),
            CycleAlgorithm => (&["a"], Group::Run, "next algorithm", Some("algo")),
            // Off the status line (it is full at 80 columns); `?` lists it.
            Compare => (&["c"], Group::Run, "compare the algorithms", None),
            CycleLayer => (&["l"], Group::Map, "next map layer", Some("layer")),
            ToggleOptimum => (&["o"], Group::Map, "optimum's path on/off", Some("optimum")),
            CursorLeft => (&["left", "h"], Group::Map, "cursor west", None),
            CursorDown => (&["down", "j"], Group::Map, "cursor south", None),
            CursorUp => (&["up", "k"], Group::Map, "cursor north", None),
            CursorRight => (&["right"], Group::Map, "cursor east", None),
            Inspector => (&["i", "enter"], Group::Map, "inspector on/off", Some("inspect")),
            Hazard => (&["x"], Group::Scenario, "hazard at cursor, replan", Some("hazard")),
            NextForecast => (&["f"], Group::Scenario, "next valid time, replan", Some("forecast")),
            PrevForecast => (&["F"], Group::Scenario, "prev. valid time, replan", None),
            LevelUp => (&["+", "="], Group::Scenario, "level up, replan", Some("level")),
            LevelDown => (&["-"], Group::Scenario, "level down, replan", None),
            Fly => (&["p"], Group::Flight, "fly: start / pause", Some("fly")),
            LeaveFly => (&["P"], Group::Flight, "leave fly mode", None),
            TimeSlower => (&["<"], Group::Flight, "time slower (h/s)", None),
            TimeFaster => (&[">"], Group::Flight, "time faster (h/s)", Some("time")),
            SuddenHazard => (&["H"], Group::Flight, "sudden hazard at cursor", Some("hazard")),
            RadiusDown => (&["{"], Group::Flight, "smaller sudden hazard", None),
            RadiusUp => (&["}"], Group::Flight, "larger sudden hazard", None),
            Export => (&["e"], Group::Console, "export screen as text", Some("export")),
            Help => (&["?"], Group::Console, "this help", Some("help")),
            Quit => (&["q", "esc", "ctrl+c"], Group::Console, "quit", Some("quit")),
        }
    }
}

/// The default binding table.
pub fn default_bindings() -> Vec<Binding> {
    Command::ALL
        .into_iter()
        .map(|command| {
            let (keys, group, description, hint) = command.default_row();
            Binding {
                command,
                // The defaults are names this module parses; a typo is caught by the tests.
                keys: keys.iter().filter_map(|k| Key::parse(k).ok()).collect(),
                group,
                description,
                hint,
            }
        })
        .collect()
}

/// What the keys mean right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Normal,
    /// The help overlay is open: `?`, `esc` and `q` close it, `ctrl+c` quits.
    Help,
    /// The comparison table is open: `c`, `esc` and `q` close it, `ctrl+c` quits.
    Compare,
}

/// What a key press asks of the app in a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyAction {
    Command(Command),
    /// Closes the open overlay (help or comparison).
    CloseHelp,
}

/// Keys to commands, built from a binding table.
#[derive(Debug, Clone)]
pub struct Keymap {
    bindings: Vec<Binding>,
    map: HashMap<Key, Command>,
}

impl Default for Keymap {
    fn default() -> Self {
        // The default table has no conflicts (tested).
        Keymap::new(default_bindings()).unwrap_or_else(|_| Keymap {
            bindings: Vec::new(),
            map: HashMap::new(),
        })
    }
}

impl Keymap {
    /// A keymap from a table; a key bound to two commands is an error.
    pub fn new(mut bindings: Vec<Binding>) -> Result<Keymap, String> {
        let mut map = HashMap::new();
        for b in &bindings {
            for k in &b.keys {
                if let Some(other) = map.insert(*k, b.command)
                    && other != b.command
                {
                    return Err(format!(
                        "`{k}` is bound to both {} and {}",
                        other.name(),
                        b.command.name()
                    ));
                }
            }
        }
        // ctrl+c always quits.
        let ctrl_c = Key::ctrl('c');
        match map.get(&ctrl_c) {
            Some(c) if *c != Command::Quit => {
                return Err(format!("`ctrl+c` always quits; it cannot be bound to {}", c.name()));
            }
            Some(_) => {}
            None => {
                map.insert(ctrl_c, Command::Quit);
                if let Some(q) = bindings.iter_mut().find(|b| b.command == Command::Quit) {
                    q.keys.push(ctrl_c);
                }
            }
        }
        Ok(Keymap { bindings, map })
    }

    pub fn bindings(&self) -> &[Binding] {
        &self.bindings
    }

    pub fn command(&self, key: Key) -> Option<Command> {
        self.map.get(&key.normalized()).copied()
    }

    /// What a key does in a mode.
    pub fn lookup(&self, mode: Mode, key: Key) -> Option<KeyAction> {
        let key = key.normalized();
        let cmd = self.command(key);
        match mode {
            Mode::Normal => cmd.map(KeyAction::Command),
            Mode::Help | Mode::Compare => {
                let own = if mode == Mode::Help {
                    Command::Help
                } else {
                    Command::Compare
                };
                if key == Key::ctrl('c') {
                    Some(KeyAction::Command(Command::Quit))
                } else if cmd == Some(own) || cmd == Some(Command::Quit) || key.code == KeyCode::Esc {
                    Some(KeyAction::CloseHelp)
                } else {
                    None
                }
            }
        }
    }

    /// The keys of a command as the help shows them (`left h`).
    pub fn keys_label(&self, cmd: Command) -> String {
        self.bindings
            .iter()
            .find(|b| b.command == cmd)
            .map(|b| b.keys.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(" "))
            .unwrap_or_default()
    }

    /// The first key of a command, for hints.
    pub fn first_key(&self, cmd: Command) -> Option<Key> {
        self.bindings
            .iter()
            .find(|b| b.command == cmd)
            .and_then(|b| b.keys.first().copied())
    }

    /// Status-line hints, in table order: (key, word).
    pub fn hints(&self) -> Vec<(String, &'static str)> {
        self.bindings
            .iter()
            .filter_map(|b| Some((b.keys.first()?.to_string(), b.hint?)))
            .collect()
    }

    /// The hints of a view: in fly mode the flight's keys first, then `f`
    /// (which releases a forecast in flight), the layer, the inspector and
    /// the console's; otherwise every group but the flight's, whose only
    /// hint is the key that starts a flight.
    pub fn hints_for(&self, flying: bool) -> Vec<(String, &'static str)> {
        let shown = |b: &&Binding| {
            if flying {
                matches!(b.group, Group::Flight | Group::Console)
                    || matches!(
                        b.command,
                        Command::NextForecast | Command::CycleLayer | Command::Inspector
                    )
            } else {
                b.group != Group::Flight || b.command == Command::Fly
            }
        };
        let mut rows: Vec<&Binding> = self.bindings.iter().filter(shown).collect();
        if flying {
            rows.sort_by_key(|b| match b.group {
                Group::Flight => 0,
                _ if b.command == Command::NextForecast => 1,
                _ => 2,
            });
        }
        rows.into_iter()
            .filter_map(|b| {
                let word = match b.command {
                    Command::NextForecast if flying => "release",
                    Command::Fly if flying => "pause",
                    _ => b.hint?,
                };
                Some((b.keys.first()?.to_string(), word))
            })
            .collect()
    }
}

/// The key list of the README's "Console" section, from a keymap: one
/// Markdown table, a bold row per group, then a row per command with its
/// keys and description. The README carries the default table's output
/// verbatim (a test checks it).
pub fn markdown_keys(keymap: &Keymap) -> String {
    let mut out = String::from("| keys | what they do |\n|---|---|\n");
    let mut group = None;
    for b in keymap.bindings() {
        if group != Some(b.group) {
            group = Some(b.group);
            out.push_str(&format!("| **{}** | |\n", b.group.title()));
        }
        let keys: Vec<String> = b.keys.iter().map(|k| format!("`{k}`")).collect();
        out.push_str(&format!("| {} | {} |\n", keys.join(" "), b.description));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_key_parses_and_none_conflicts() {
        for c in Command::ALL {
            let (names, ..) = c.default_row();
            for n in names {
                assert!(Key::parse(n).is_ok(), "{n}");
            }
        }
        let km = Keymap::new(default_bindings()).expect("no conflicts");
        assert_eq!(km.bindings().len(), Command::ALL.len());
        for c in Command::ALL {
            assert!(km.first_key(c).is_some(), "{} has no key", c.name());
            assert_eq!(Command::from_name(c.name()), Some(c));
        }
    }

    #[test]
    fn every_command_has_a_plain_key() {
        let km = Keymap::default();
        for b in km.bindings() {
            assert!(
                b.keys
                    .iter()
                    .any(|k| !k.ctrl && !k.alt && !matches!(k.code, KeyCode::F(_))),
                "{} needs a plain key",
                b.command.name()
            );
        }
    }

    #[test]
    fn help_mode_closes_on_help_keys_and_ignores_others() {
        let km = Keymap::default();
        assert_eq!(km.lookup(Mode::Help, Key::char('?')), Some(KeyAction::CloseHelp));
        assert_eq!(km.lookup(Mode::Help, Key::char('q')), Some(KeyAction::CloseHelp));
        assert_eq!(
            km.lookup(Mode::Help, Key::plain(KeyCode::Esc)),
            Some(KeyAction::CloseHelp)
        );
        assert_eq!(km.lookup(Mode::Help, Key::char('x')), None);
        assert_eq!(
            km.lookup(Mode::Help, Key::ctrl('c')),
            Some(KeyAction::Command(Command::Quit))
        );
        assert_eq!(
            km.lookup(Mode::Normal, Key::char('x')),
            Some(KeyAction::Command(Command::Hazard))
        );
    }

    #[test]
    fn hints_follow_the_view() {
        let km = Keymap::default();
        let words = |flying| {
            km.hints_for(flying)
                .into_iter()
                .map(|(k, w)| format!("{k} {w}"))
                .collect::<Vec<_>>()
        };
        let planning = words(false);
        assert!(planning.contains(&"p fly".to_string()), "{planning:?}");
        assert!(planning.contains(&"f forecast".to_string()));
        assert!(!planning.iter().any(|h| h.starts_with("H ") || h.starts_with("> ")));
        let flying = words(true);
        // The flight's keys come first, and f releases a forecast.
        assert_eq!(&flying[..4], ["p pause", "> time", "H hazard", "f release"]);
        assert!(!flying.iter().any(|h| h.starts_with("x ") || h.starts_with("space ")));
        assert!(flying.contains(&"? help".to_string()) && flying.contains(&"q quit".to_string()));
    }

    #[test]
    fn compare_mode_closes_on_its_keys_and_ignores_others() {
        let km = Keymap::default();
        assert_eq!(
            km.lookup(Mode::Normal, Key::char('c')),
            Some(KeyAction::Command(Command::Compare))
        );
        for k in [Key::char('c'), Key::char('q'), Key::plain(KeyCode::Esc)] {
            assert_eq!(km.lookup(Mode::Compare, k), Some(KeyAction::CloseHelp));
        }
        assert_eq!(km.lookup(Mode::Compare, Key::char('?')), None);
        assert_eq!(km.lookup(Mode::Compare, Key::char('a')), None);
        assert_eq!(
            km.lookup(Mode::Compare, Key::ctrl('c')),
            Some(KeyAction::Command(Command::Quit))
        );
    }

    #[test]
    fn conflicts_are_refused() {
        let mut b = default_bindings();
        b[0].keys.push(Key::char('x'));
        let err = Keymap::new(b).expect_err("x twice");
        assert!(
            err.contains("`x`") && err.contains("hazard") && err.contains("pause"),
            "{err}"
        );
    }

    #[test]
    fn ctrl_c_always_quits() {
        let mut b = default_bindings();
        for row in &mut b {
            if row.command == Command::Quit {
                row.keys = vec![Key::char('Q')];
            }
        }
        let km = Keymap::new(b).expect("valid");
        assert_eq!(km.command(Key::ctrl('c')), Some(Command::Quit));
        assert!(km.keys_label(Command::Quit).contains("ctrl+c"));
    }
}
