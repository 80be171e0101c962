//! The binding table: one list of (command, keys, group, description) that
//! feeds the keymap, the `?` help overlay and the status-line hints.
//!
//! Every essential command has a plain key that works over SSH; none needs
//! Ctrl-H, Alt or an F key. `ctrl+c` always quits, whatever the config says.

use std::collections::HashMap;

use super::keys::{Key, KeyCode};

/// Declares the commands once: each line gives the variant, the config
/// name, the default keys, the help group, the help text and the
/// status-line hint (`None` keeps it off the line). The enum, [`Command::ALL`],
/// [`Command::name`] and the default table all come from this one list.
macro_rules! commands {
    ($( $variant:ident = $name:literal, [$($key:literal),+], $group:ident, $desc:literal, $hint:expr; )+) => {
        /// What a key can ask for.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Command {
            $($variant,)+
        }

        impl Command {
            /// Every command, in table order.
            pub const ALL: &'static [Command] = &[$(Command::$variant,)+];

            /// The config name (snake_case).
            pub fn name(self) -> &'static str {
                match self {
                    $(Command::$variant => $name,)+
                }
            }

            fn default_row(self) -> Row {
                match self {
                    $(Command::$variant => Row {
                        keys: &[$($key),+],
                        group: Group::$group,
                        description: $desc,
                        hint: $hint,
                    },)+
                }
            }
        }
    };
}

commands! {
    Pause = "pause", ["space"], Run, "pause / resume", Some("pause");
    Step = "step", ["n"], Run, "one iteration (paused)", Some("step");
    Slower = "slower", ["["], Run, "slower (iterations/s)", None;
    Faster = "faster", ["]"], Run, "faster (iterations/s)", None;
    Restart = "restart", ["r"], Run, "restart, new seed", Some("restart");
    CycleAlgorithm = "cycle_algorithm", ["a"], Run, "next algorithm", Some("algo");
    // Off the status line (it is full at 80 columns); `?` lists it.
    Compare = "compare", ["c"], Run, "compare the algorithms", None;
    // `m`, not `l`: `l` moves east, as in vi (`h j k l`).
    CycleLayer = "cycle_layer", ["m"], Map, "next map layer", Some("layer");
    ToggleOptimum = "toggle_optimum", ["o"], Map, "optimum's path on/off", Some("optimum");
    CursorLeft = "cursor_left", ["left", "h"], Map, "cursor west", None;
    CursorDown = "cursor_down", ["down", "j"], Map, "cursor south", None;
    CursorUp = "cursor_up", ["up", "k"], Map, "cursor north", None;
    CursorRight = "cursor_right", ["right", "l"], Map, "cursor east", None;
    CursorNorthEdge = "cursor_north_edge", ["pageup"], Map, "cursor to the north edge", None;
    CursorSouthEdge = "cursor_south_edge", ["pagedown"], Map, "cursor to the south edge", None;
    CursorWestEdge = "cursor_west_edge", ["home"], Map, "cursor to the west edge", None;
    CursorEastEdge = "cursor_east_edge", ["end"], Map, "cursor to the east edge", None;
    CursorStep = "cursor_step", ["tab"], Map, "cursor step cell/glyph/x10", None;
    Inspector = "inspector", ["i", "enter"], Map, "inspector on/off", Some("inspect");
    TimeForward = "time_forward", ["t"], Map, "map: next product (4D plan)", None;
    TimeBack = "time_back", ["T"], Map, "map: prev. product (4D plan)", None;
    Profile = "profile", ["V"], Map, "vertical profile (levels)", None;
    Hazard = "hazard", ["x"], Scenario, "hazard at cursor, replan", Some("hazard");
    NextForecast = "next_forecast", ["f"], Scenario, "next valid time, replan", Some("forecast");
    PrevForecast = "prev_forecast", ["F"], Scenario, "prev. valid time, replan", None;
    LevelUp = "level_up", ["+", "="], Scenario, "level up, replan", Some("level");
    LevelDown = "level_down", ["-"], Scenario, "level down, replan", None;
    Fly = "fly", ["p"], Flight, "fly: start / pause", Some("fly");
    LeaveFly = "leave_fly", ["P"], Flight, "leave fly mode", None;
    TimeSlower = "time_slower", ["<"], Flight, "time slower (h/s)", None;
    TimeFaster = "time_faster", [">"], Flight, "time faster (h/s)", Some("time");
    SuddenHazard = "sudden_hazard", ["H"], Flight, "sudden hazard at cursor", Some("hazard");
    RadiusDown = "radius_down", ["{"], Flight, "smaller sudden hazard", None;
    RadiusUp = "radius_up", ["}"], Flight, "larger sudden hazard", None;
    Upload = "upload", ["u"], Flight, "upload plan (--link)", None;
    Export = "export", ["e"], Console, "export screen as text", Some("export");
    // Off the status line (it is full at 80 columns); `?` lists it.
    WritePlan = "write_plan", ["w"], Console, "write plan (4 formats)", None;
    Help = "help", ["?"], Console, "this help", Some("help");
    // `esc` only closes overlays: it never quits.
    Quit = "quit", ["q", "ctrl+c"], Console, "quit", Some("quit");
}

/// A command's row of the default table, as declared.
struct Row {
    keys: &'static [&'static str],
    group: Group,
    description: &'static str,
    hint: Option<&'static str>,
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
    pub fn from_name(name: &str) -> Option<Command> {
        Command::ALL.iter().copied().find(|c| c.name() == name)
    }
}

/// The default binding table.
pub fn default_bindings() -> Vec<Binding> {
    Command::ALL
        .iter()
        .map(|&command| {
            let row = command.default_row();
            Binding {
                command,
                // The defaults are names this module parses; a typo is caught by the tests.
                keys: row.keys.iter().filter_map(|k| Key::parse(k).ok()).collect(),
                group: row.group,
                description: row.description,
                hint: row.hint,
            }
        })
        .collect()
}

/// A binding table that cannot be a keymap.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BindingError {
    #[error("`{key}` is bound to both {first} and {second}")]
    Conflict {
        key: Key,
        first: &'static str,
        second: &'static str,
    },
    #[error("`ctrl+c` always quits; it cannot be bound to {0}")]
    CtrlC(&'static str),
}

/// What the keys mean right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Normal,
    /// The help overlay is open: `?`, `esc` and `q` close it, `ctrl+c` quits.
    Help,
    /// The comparison table is open: `c`, `esc` and `q` close it, `ctrl+c` quits.
    Compare,
    /// The upload prompt is open: `y` or `enter` sends, any other key
    /// cancels, `ctrl+c` quits.
    Confirm,
    /// `q` asked to confirm (a flight is in the air): `y` or `q` quits,
    /// any other key goes on.
    ConfirmQuit,
    /// A question (`app::ask`): `y` or `enter` answers yes, any other key
    /// no, `ctrl+c` quits.
    Ask,
}

/// What a key press asks of the app in a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyAction {
    Command(Command),
    /// Closes the open overlay (help or comparison).
    CloseHelp,
    /// Answers the upload prompt.
    Confirm(bool),
    /// Quits at once, whatever runs (`ctrl+c`, or `y` when asked).
    QuitNow,
    /// Answers "no" to the quit question.
    StayOpen,
    /// Answers the open question.
    Answer(bool),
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
    pub fn new(mut bindings: Vec<Binding>) -> Result<Keymap, BindingError> {
        let mut map = HashMap::new();
        for b in &bindings {
            for k in &b.keys {
                if let Some(other) = map.insert(*k, b.command)
                    && other != b.command
                {
                    return Err(BindingError::Conflict {
                        key: *k,
                        first: other.name(),
                        second: b.command.name(),
                    });
                }
            }
        }
        // ctrl+c always quits.
        let ctrl_c = Key::ctrl('c');
        match map.get(&ctrl_c) {
            Some(c) if *c != Command::Quit => {
                return Err(BindingError::CtrlC(c.name()));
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
        if key == Key::ctrl('c') {
            return Some(KeyAction::QuitNow);
        }
        match mode {
            Mode::Normal => cmd.map(KeyAction::Command),
            Mode::Confirm if key == Key::ctrl('c') => Some(KeyAction::Command(Command::Quit)),
            Mode::Confirm => Some(KeyAction::Confirm(
                key == Key::char('y') || key == Key::char('Y') || key.code == KeyCode::Enter,
            )),
            Mode::Ask => Some(KeyAction::Answer(
                key == Key::char('y') || key == Key::char('Y') || key.code == KeyCode::Enter,
            )),
            Mode::ConfirmQuit => Some(
                if key == Key::char('y') || key == Key::char('Y') || cmd == Some(Command::Quit) {
                    KeyAction::QuitNow
                } else {
                    KeyAction::StayOpen
                },
            ),
            Mode::Help | Mode::Compare => {
                let own = if mode == Mode::Help {
                    Command::Help
                } else {
                    Command::Compare
                };
                if cmd == Some(own) || cmd == Some(Command::Quit) || key.code == KeyCode::Esc {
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

    /// The help overlay's rows, in table order: (group, keys, what they
    /// do). The cursor's moves share rows two by two (`left h right l
    /// cursor west / east`), so the Map group keeps the height it fits in
    /// at 80x24.
    pub fn help_rows(&self) -> Vec<(Group, String, String)> {
        const PAIRS: [(Command, Command, &str); 4] = [
            (Command::CursorLeft, Command::CursorRight, "cursor west / east"),
            (Command::CursorDown, Command::CursorUp, "cursor south / north"),
            (
                Command::CursorNorthEdge,
                Command::CursorSouthEdge,
                "cursor to N / S edge",
            ),
            (Command::CursorWestEdge, Command::CursorEastEdge, "cursor to W / E edge"),
        ];
        let mut rows = Vec::new();
        for b in &self.bindings {
            if PAIRS.iter().any(|(_, second, _)| *second == b.command) {
                continue;
            }
            match PAIRS.iter().find(|(first, _, _)| *first == b.command) {
                Some((first, second, what)) => {
                    let keys = format!("{} {}", self.keys_label(*first), self.keys_label(*second));
                    rows.push((b.group, keys.trim().to_string(), (*what).to_string()));
                }
                None => rows.push((b.group, self.keys_label(b.command), b.description.to_string())),
            }
        }
        rows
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
    /// hint is the key that starts a flight. In a simulated flight `p`
    /// pauses (or resumes) it; in a live flight the vehicle flies by itself,
    /// so the keys that pause or speed up the simulation do not show, and
    /// `P` (leave) and `u` (upload) do.
    pub fn hints_for(&self, view: HintView) -> Vec<(String, &'static str)> {
        let flying = view != HintView::Planning;
        let live = view == HintView::Live;
        let shown = |b: &&Binding| {
            if live && matches!(b.command, Command::Fly | Command::TimeSlower | Command::TimeFaster) {
                false
            } else if flying {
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
                    Command::Fly if view == HintView::FlightPaused => "resume",
                    Command::Fly if flying => "pause",
                    Command::LeaveFly if live => "leave",
                    Command::Upload if live => "upload",
                    _ => b.hint?,
                };
                Some((b.keys.first()?.to_string(), word))
            })
            .collect()
    }
}

/// Which view the status-line hints are for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HintView {
    Planning,
    /// A simulated flight, running.
    Flight,
    /// A simulated flight, paused.
    FlightPaused,
    /// A live flight: the vehicle on the link is the UAV.
    Live,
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
        for &c in Command::ALL {
            for n in c.default_row().keys {
                assert!(Key::parse(n).is_ok(), "{n}");
            }
        }
        let km = Keymap::new(default_bindings()).expect("no conflicts");
        assert_eq!(km.bindings().len(), Command::ALL.len());
        for &c in Command::ALL {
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
        assert_eq!(km.lookup(Mode::Help, Key::ctrl('c')), Some(KeyAction::QuitNow));
        assert_eq!(
            km.lookup(Mode::Normal, Key::char('x')),
            Some(KeyAction::Command(Command::Hazard))
        );
    }

    #[test]
    fn hints_follow_the_view() {
        let km = Keymap::default();
        let words = |view| {
            km.hints_for(view)
                .into_iter()
                .map(|(k, w)| format!("{k} {w}"))
                .collect::<Vec<_>>()
        };
        let planning = words(HintView::Planning);
        assert!(planning.contains(&"p fly".to_string()), "{planning:?}");
        assert!(planning.contains(&"f forecast".to_string()));
        assert!(!planning.iter().any(|h| h.starts_with("H ") || h.starts_with("> ")));
        let flying = words(HintView::Flight);
        // The flight's keys come first, and f releases a forecast.
        assert_eq!(&flying[..4], ["p pause", "> time", "H hazard", "f release"]);
        assert!(!flying.iter().any(|h| h.starts_with("x ") || h.starts_with("space ")));
        assert!(flying.contains(&"? help".to_string()) && flying.contains(&"q quit".to_string()));
        let paused: Vec<String> = km
            .hints_for(HintView::FlightPaused)
            .into_iter()
            .map(|(k, w)| format!("{k} {w}"))
            .collect();
        assert_eq!(paused[0], "p resume");
        // Live: the vehicle flies by itself; nothing pauses or speeds it up.
        let live = words(HintView::Live);
        assert_eq!(&live[..4], ["P leave", "H hazard", "u upload", "f release"], "{live:?}");
        assert!(
            !live
                .iter()
                .any(|h| h.starts_with("p ") || h.starts_with("> ") || h.starts_with("< ")),
            "{live:?}"
        );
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
        assert_eq!(km.lookup(Mode::Compare, Key::ctrl('c')), Some(KeyAction::QuitNow));
    }

    #[test]
    fn esc_never_quits_and_the_quit_question_takes_y_or_q() {
        let km = Keymap::default();
        assert_eq!(km.lookup(Mode::Normal, Key::plain(KeyCode::Esc)), None);
        assert_eq!(km.lookup(Mode::Normal, Key::ctrl('c')), Some(KeyAction::QuitNow));
        for k in [Key::char('y'), Key::char('q'), Key::ctrl('c')] {
            assert_eq!(km.lookup(Mode::ConfirmQuit, k), Some(KeyAction::QuitNow), "{k}");
        }
        for k in [Key::char('n'), Key::plain(KeyCode::Esc), Key::char(' ')] {
            assert_eq!(km.lookup(Mode::ConfirmQuit, k), Some(KeyAction::StayOpen), "{k}");
        }
    }

    #[test]
    fn conflicts_are_refused() {
        let mut b = default_bindings();
        b[0].keys.push(Key::char('x'));
        let err = Keymap::new(b).expect_err("x twice").to_string();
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
