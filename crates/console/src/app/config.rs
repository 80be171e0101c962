//! The console's TOML config: frame rate, glyphs, colour, flight-level step,
//! export folder, start rate and key bindings. Keys in snake_case (the old
//! kebab-case spelling still reads, with a one-line deprecation warning); an
//! unknown key, a bad value or a key bound twice is an error naming the file,
//! the line and the field and saying in plain words what it accepts, and is
//! reported before the terminal enters raw mode.
//!
//! ```toml
//! max_fps = 10
//! ascii = false
//! color = true
//! theme = "dark"
//! level_step_m = 1000
//! export_dir = "."
//! start_rate = 0
//!
//! [keys]
//! pause = ["space", "p"]
//! cycle_layer = "v"
//! ```

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Duration;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::bindings::{BindingError, Command, Keymap, default_bindings};
use super::keys::{Key, KeyError};
use super::text::{escape, excerpt};
use super::theme_name::ThemeName;

/// Why a config cannot be used: one line naming the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read (not a regular file, too large, not text).
    #[error(transparent)]
    Read(#[from] wxplan_core::files::read::ReadError),
    /// Over a limit of what a console config may hold (checked before it
    /// is parsed).
    #[error(transparent)]
    Limit(#[from] wxplan_core::files::bounded::LimitError),
    /// Not TOML (the line it is on).
    #[error("{origin}:{line}: {message}")]
    Syntax {
        origin: String,
        line: usize,
        message: String,
    },
    /// A field of the wrong type or out of its range, or one that does not
    /// exist.
    #[error("{origin}:{line}: {field}: {message}")]
    Field {
        origin: String,
        line: usize,
        field: String,
        message: String,
    },
    #[error("{origin}:{line}: keys.{command}: {source}")]
    Key {
        origin: String,
        line: usize,
        command: String,
        #[source]
        source: KeyError,
    },
    #[error("{origin}: keys: {source}")]
    Bindings {
        origin: String,
        #[source]
        source: BindingError,
    },
}

/// The validated settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Most frames drawn per second. Default 10.
    pub max_fps: f64,
    /// ASCII glyphs only. Default false.
    pub ascii: bool,
    /// Colours (NO_COLOR in the environment turns them off). Default true;
    /// false is the mono theme.
    pub color: bool,
    /// `theme = "dark" | "light" | "mono"`: wins over `color`, NO_COLOR
    /// and TERM (`--theme` wins over it). Default none: dark, or mono as
    /// the environment asks.
    pub theme: Option<ThemeName>,
    /// Step of `+` / `-` (m). Default 1000, the paper's spacing of levels.
    pub level_step_m: f64,
    /// Where `e` writes screen exports. Default the current folder.
    pub export_dir: PathBuf,
    /// Iterations per second a run starts capped at, for narrating a
    /// class through the algorithm (`[` / `]` change it); the cap used is the
    /// nearest of theirs at or below. Default none: full speed.
    pub start_rate: Option<f64>,
    /// A left click on the map puts the cursor on the cell (mouse capture
    /// on). Default false, so that text can be selected and copied over SSH.
    pub mouse: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_fps: 10.0,
            ascii: false,
            color: true,
            theme: None,
            level_step_m: 1000.0,
            export_dir: PathBuf::from("."),
            start_rate: None,
            mouse: false,
        }
    }
}

impl Settings {
    /// Time between two frames at the frame cap.
    pub fn frame_period(&self) -> Duration {
        frame_period(self.max_fps)
    }
}

/// `1 / fps` seconds.
pub fn frame_period(fps: f64) -> Duration {
    Duration::from_secs_f64(1.0 / fps)
}

/// A config: settings, the keymap, and what it should say about itself
/// (deprecated spellings) before the console starts.
#[derive(Debug, Clone, Default)]
pub struct Config {
    pub settings: Settings,
    pub keymap: Keymap,
    /// One line each, for stderr.
    pub warnings: Vec<String>,
}

/// The top-level keys, in the order the errors list them.
const FIELDS: [&str; 9] = [
    "max_fps",
    "ascii",
    "color",
    "theme",
    "mouse",
    "level_step_m",
    "export_dir",
    "start_rate",
    "keys",
];

/// A value as an error quotes it: its kind, and its text when short.
fn got(text: &str, v: &Spanned<DeValue<'_>>) -> String {
    let src = text.get(v.span()).unwrap_or_default();
    match v.get_ref() {
        DeValue::String(_) => format!("got the string {}", excerpt(src)),
        DeValue::Integer(_) | DeValue::Float(_) => format!("got {}", excerpt(src)),
        DeValue::Boolean(b) => format!("got {b}"),
        DeValue::Datetime(_) => format!("got the date {}", excerpt(src)),
        DeValue::Array(_) => "got a list".into(),
        DeValue::Table(_) => "got a table".into(),
    }
}

fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix()).ok().map(|n| n as f64),
        DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
        _ => None,
    }
}

/// The line (1-based) a byte offset is on.
fn line_of(text: &str, offset: usize) -> usize {
    text.get(..offset.min(text.len()))
        .map_or(1, |t| t.matches('\n').count() + 1)
}

/// The config's text and where it came from, for errors.
struct Source<'a> {
    text: &'a str,
    origin: &'a str,
}

impl Source<'_> {
    fn field(&self, span: Range<usize>, field: &str, message: String) -> ConfigError {
        ConfigError::Field {
            origin: self.origin.to_string(),
            line: line_of(self.text, span.start),
            field: field.to_string(),
            message,
        }
    }

    /// A number in `range` (inclusive), or an error saying `expected`.
    fn number_in(
        &self,
        field: &str,
        v: &Spanned<DeValue<'_>>,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, ConfigError> {
        match number(v.get_ref()) {
            Some(x) if x.is_finite() && ok(x) => Ok(x),
            _ => Err(self.field(v.span(), field, format!("expected {expected}, {}", got(self.text, v)))),
        }
    }

    fn boolean(&self, field: &str, v: &Spanned<DeValue<'_>>) -> Result<bool, ConfigError> {
        v.get_ref().as_bool().ok_or_else(|| {
            self.field(
                v.span(),
                field,
                format!("expected true or false, {}", got(self.text, v)),
            )
        })
    }

    /// The key names of a `[keys]` entry: one name or a list of names.
    fn key_names(&self, field: &str, v: &Spanned<DeValue<'_>>) -> Result<Vec<(String, Range<usize>)>, ConfigError> {
        let expected = "expected a key name or a list of key names, such as \"p\" or [\"p\", \"g\"]";
        match v.get_ref() {
            DeValue::String(s) => Ok(vec![(s.to_string(), v.span())]),
            DeValue::Array(items) => {
                if items.is_empty() {
                    return Err(self.field(v.span(), field, "expected at least one key".into()));
                }
                items
                    .iter()
                    .map(|item| match item.get_ref() {
                        DeValue::String(s) => Ok((s.to_string(), item.span())),
                        _ => Err(self.field(
                            item.span(),
                            field,
                            format!("{expected}, {} in the list", got(self.text, item)),
                        )),
                    })
                    .collect()
            }
            _ => Err(self.field(v.span(), field, format!("{expected}, {}", got(self.text, v)))),
        }
    }
}

/// A kebab-case name in its snake_case spelling, if it is one.
fn snake(name: &str) -> Option<String> {
    name.contains('-').then(|| name.replace('-', "_"))
}

impl Config {
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let origin = path.display().to_string();
        let text = wxplan_core::files::read::text(path, wxplan_core::files::read::Kind::ConsoleConfig)?;
        Config::parse(&text, &origin)
    }

    /// Parses config text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Config, ConfigError> {
        wxplan_core::files::bounded::toml(text, origin, wxplan_core::files::read::Kind::ConsoleConfig)?;
        let src = Source { text, origin };
        let root = DeTable::parse(text).map_err(|e| syntax_error(text, origin, &e))?;
        let mut settings = Settings::default();
        let mut deprecated: Vec<String> = Vec::new();
        let mut bindings = default_bindings();
        // Which field each spelling set, to refuse both spellings at once.
        let mut set: Vec<String> = Vec::new();
        for (k, v) in root.get_ref().iter() {
            let raw = k.get_ref().as_ref();
            let name = match snake(raw) {
                Some(s) if FIELDS.contains(&s.as_str()) => {
                    deprecated.push(raw.to_string());
                    s
                }
                _ => raw.to_string(),
            };
            if set.contains(&name) {
                return Err(src.field(
                    k.span(),
                    &escape(raw),
                    format!("{name} is given twice (once in kebab-case); keep the snake_case one"),
                ));
            }
            set.push(name.clone());
            match name.as_str() {
                "max_fps" => {
                    settings.max_fps = src.number_in(
                        &name,
                        v,
                        |x| (1.0..=120.0).contains(&x),
                        "a number of frames per second in 1..120",
                    )?;
                }
                "ascii" => settings.ascii = src.boolean(&name, v)?,
                "color" => settings.color = src.boolean(&name, v)?,
                "theme" => {
                    let parsed = match v.get_ref() {
                        DeValue::String(t) => t.parse::<ThemeName>().ok(),
                        _ => None,
                    };
                    let Some(t) = parsed else {
                        return Err(src.field(
                            v.span(),
                            &name,
                            format!("expected \"dark\", \"light\" or \"mono\", {}", got(text, v)),
                        ));
                    };
                    settings.theme = Some(t);
                }
                "mouse" => settings.mouse = src.boolean(&name, v)?,
                "level_step_m" => {
                    settings.level_step_m =
                        src.number_in(&name, v, |x| (50.0..=5000.0).contains(&x), "a step in 50..5000 m")?;
                }
                "export_dir" => match v.get_ref() {
                    DeValue::String(s) => settings.export_dir = PathBuf::from(s.as_ref()),
                    _ => {
                        return Err(src.field(
                            v.span(),
                            &name,
                            format!("expected a folder as a string, such as \".\", {}", got(text, v)),
                        ));
                    }
                },
                "start_rate" => {
                    let r = src.number_in(
                        &name,
                        v,
                        |x| (0.0..=1e6).contains(&x),
                        "iterations per second in 0..1000000 (0: no cap)",
                    )?;
                    settings.start_rate = (r > 0.0).then_some(r);
                }
                "keys" => {
                    let Some(table) = v.get_ref().as_table() else {
                        return Err(src.field(
                            v.span(),
                            "keys",
                            format!("expected a table [keys] of command = key names, {}", got(text, v)),
                        ));
                    };
                    read_keys(&src, table, &mut bindings, &mut deprecated)?;
                }
                _ => {
                    return Err(src.field(
                        k.span(),
                        &escape(raw),
                        format!("unknown key; expected one of {}", FIELDS.join(", ")),
                    ));
                }
            }
        }
        let keymap = Keymap::new(bindings).map_err(|source| ConfigError::Bindings {
            origin: origin.to_string(),
            source,
        })?;
        let warnings = if deprecated.is_empty() {
            vec![]
        } else {
            let now: Vec<String> = deprecated.iter().map(|d| d.replace('-', "_")).collect();
            vec![format!(
                "{origin}: warning: kebab-case keys are deprecated: write {} (snake_case)",
                now.join(", ")
            )]
        };
        Ok(Config {
            settings,
            keymap,
            warnings,
        })
    }
}

/// The `[keys]` table: command name = key name or list of key names.
fn read_keys(
    src: &Source<'_>,
    table: &DeTable<'_>,
    bindings: &mut [super::bindings::Binding],
    deprecated: &mut Vec<String>,
) -> Result<(), ConfigError> {
    let mut seen: Vec<Command> = Vec::new();
    for (k, v) in table.iter() {
        let raw = k.get_ref().as_ref();
        let snake_name = snake(raw);
        let cmd = Command::from_name(snake_name.as_deref().unwrap_or(raw));
        let Some(cmd) = cmd else {
            let names: Vec<&str> = Command::ALL.iter().map(|c| c.name()).collect();
            return Err(src.field(
                k.span(),
                &format!("keys.{}", escape(raw)),
                format!("unknown command; expected one of {}", names.join(", ")),
            ));
        };
        if snake_name.is_some() {
            deprecated.push(format!("keys.{raw}"));
        }
        let field = format!("keys.{}", cmd.name());
        if seen.contains(&cmd) {
            return Err(src.field(
                k.span(),
                &field,
                "given twice (once in kebab-case); keep the snake_case one".into(),
            ));
        }
        seen.push(cmd);
        let keys = src
            .key_names(&field, v)?
            .into_iter()
            .map(|(n, span)| {
                Key::parse(&n).map_err(|source| ConfigError::Key {
                    origin: src.origin.to_string(),
                    line: line_of(src.text, span.start),
                    command: cmd.name().to_string(),
                    source,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(row) = bindings.iter_mut().find(|b| b.command == cmd) {
            row.keys = keys;
        }
    }
    Ok(())
}

/// A TOML syntax error in plain words, with its line.
fn syntax_error(text: &str, origin: &str, e: &toml::de::Error) -> ConfigError {
    let span = e.span().unwrap_or(0..0);
    let mut message = e.message().trim().replace('\n', " ");
    if message == "duplicate key" {
        let key = text.get(span.clone()).unwrap_or_default();
        message = format!("the key {} is given twice", excerpt(key));
    }
    ConfigError::Syntax {
        origin: origin.to_string(),
        line: line_of(text, span.start),
        message: escape(&message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_period_is_one_over_fps() {
        assert_eq!(frame_period(10.0), Duration::from_millis(100));
        assert_eq!(frame_period(20.0), Duration::from_millis(50));
        assert_eq!(Settings::default().frame_period(), Duration::from_millis(100));
    }

    #[test]
    fn empty_config_is_the_defaults() {
        let c = Config::parse("", "c.toml").expect("valid");
        assert_eq!(c.settings, Settings::default());
        assert_eq!(c.keymap.command(Key::char(' ')), Some(Command::Pause));
        assert!(c.warnings.is_empty());
    }

    #[test]
    fn every_field_reads_in_snake_case() {
        let c = Config::parse(
            "max_fps = 20\nascii = true\ncolor = false\ntheme = \"light\"\nlevel_step_m = 500\nexport_dir = \"out\"\nstart_rate = 5.0\nmouse = true\n",
            "c.toml",
        )
        .expect("valid");
        assert_eq!(
            c.settings,
            Settings {
                max_fps: 20.0,
                ascii: true,
                color: false,
                theme: Some(ThemeName::Light),
                level_step_m: 500.0,
                export_dir: PathBuf::from("out"),
                start_rate: Some(5.0),
                mouse: true,
            }
        );
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    }

    #[test]
    fn keys_are_remapped() {
        let c = Config::parse(
            "[keys]\ncycle_layer = \"v\"\ncursor_right = [\"right\", \"l\"]\n",
            "c.toml",
        )
        .expect("valid");
        assert_eq!(c.keymap.command(Key::char('v')), Some(Command::CycleLayer));
        assert_eq!(c.keymap.command(Key::char('l')), Some(Command::CursorRight));
        assert!(c.warnings.is_empty());
    }

    #[test]
    fn kebab_case_still_reads_with_one_warning_line() {
        let c = Config::parse(
            "max-fps = 20\nlevel-step-m = 500\n[keys]\ncycle-layer = \"v\"\n",
            "c.toml",
        )
        .expect("valid");
        assert_eq!(c.settings.max_fps, 20.0);
        assert_eq!(c.settings.level_step_m, 500.0);
        assert_eq!(c.keymap.command(Key::char('v')), Some(Command::CycleLayer));
        assert_eq!(
            c.warnings,
            vec![
                "c.toml: warning: kebab-case keys are deprecated: write keys.cycle_layer, level_step_m, max_fps (snake_case)"
            ]
        );
        // Both spellings of one key are refused.
        let err = Config::parse("max-fps = 20\nmax_fps = 30\n", "c.toml")
            .expect_err("twice")
            .to_string();
        assert!(err.contains("given twice"), "{err}");
    }

    #[test]
    fn errors_name_file_line_and_field_in_plain_words() {
        for (text, want) in [
            (
                "max_fps = 0\n",
                "c.toml:1: max_fps: expected a number of frames per second in 1..120, got 0",
            ),
            (
                "maxfps = 3\n",
                "c.toml:1: maxfps: unknown key; expected one of max_fps, ascii",
            ),
            (
                "\n[keys]\npauze = \"p\"\n",
                "c.toml:3: keys.pauze: unknown command; expected one of pause",
            ),
            (
                "[keys]\npause = \"spcae\"\n",
                "c.toml:2: keys.pause: expected a key such as",
            ),
            ("[keys]\npause = \"x\"\n", "c.toml: keys: `x` is bound to both"),
            (
                "[keys]\npause = []\n",
                "c.toml:2: keys.pause: expected at least one key",
            ),
            (
                "level_step_m = -3\n",
                "c.toml:1: level_step_m: expected a step in 50..5000 m, got -3",
            ),
            (
                "[keys]\npause = 3\n",
                "c.toml:2: keys.pause: expected a key name or a list of key names, such as \"p\" or [\"p\", \"g\"], got 3",
            ),
            (
                "[keys]\npause = { a = 1 }\n",
                "c.toml:2: keys.pause: expected a key name or a list of key names",
            ),
            (
                "[keys]\npause = [\"p\", 4]\n",
                "c.toml:2: keys.pause: expected a key name or a list of key names, such as \"p\" or [\"p\", \"g\"], got 4 in the list",
            ),
            ("ascii = 3\n", "c.toml:1: ascii: expected true or false, got 3"),
            (
                "theme = \"solarized\"\n",
                "c.toml:1: theme: expected \"dark\", \"light\" or \"mono\", got the string \"solarized\"",
            ),
            (
                "color = \"yes\"\n",
                "c.toml:1: color: expected true or false, got the string \"yes\"",
            ),
            (
                "max_fps = { a = 1 }\n",
                "c.toml:1: max_fps: expected a number of frames per second in 1..120, got a table",
            ),
            (
                "export_dir = 3\n",
                "c.toml:1: export_dir: expected a folder as a string",
            ),
            ("keys = 3\n", "c.toml:1: keys: expected a table [keys]"),
            (
                "ascii = true\nascii = false\n",
                "c.toml:2: the key ascii is given twice",
            ),
            (
                "start_rate = nan\n",
                "c.toml:1: start_rate: expected iterations per second",
            ),
            (
                "max_fps = 1e308\n",
                "c.toml:1: max_fps: expected a number of frames per second in 1..120, got 1e308",
            ),
        ] {
            let err = Config::parse(text, "c.toml").expect_err(text).to_string();
            assert!(err.starts_with(want), "{text}: {err}");
            assert!(!err.contains('\n'), "{err}");
            for leak in ["untagged", "variant", "invalid type", "wanted"] {
                assert!(!err.contains(leak), "{err}");
            }
        }
    }

    #[test]
    fn control_characters_in_names_are_escaped() {
        let err = Config::parse("[keys]\n\"pa\\u001b[2Juse\" = \"p\"\n", "c.toml")
            .expect_err("unknown")
            .to_string();
        assert!(!err.chars().any(|c| c.is_control()), "{err:?}");
        assert!(err.contains("\\u{1b}"), "{err}");
        let err = Config::parse("[keys]\npause = \"\\u0007\"\n", "c.toml")
            .expect_err("bad key")
            .to_string();
        assert!(!err.chars().any(|c| c.is_control()), "{err:?}");
    }
}
