//! The console's TOML config: frame rate, glyphs, colour, flight-level step,
//! export folder and key bindings. Kebab-case keys; an unknown key, a bad
//! value or a key bound twice is an error naming the file and the field, and
//! is reported before the terminal enters raw mode.
//!
//! ```toml
//! max-fps = 10
//! ascii = false
//! color = true
//! level-step-m = 1000
//! export-dir = "."
//!
//! [keys]
//! pause = ["space", "p"]
//! cycle-layer = "v"
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Deserialize;

use super::bindings::{BindingError, Command, Keymap, default_bindings};
use super::keys::{Key, KeyError};

/// Why a config cannot be used: one line naming the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{origin}: cannot read the config file: {source}")]
    Read {
        origin: String,
        #[source]
        source: std::io::Error,
    },
    /// Not TOML, or a value of the wrong type (the line it is on).
    #[error("{origin}:{line}: {message}")]
    Syntax {
        origin: String,
        line: usize,
        message: String,
    },
    /// A field out of its range, or an unknown command.
    #[error("{origin}: {field}: {message}")]
    Field {
        origin: String,
        field: String,
        message: String,
    },
    #[error("{origin}: keys.{command}: {source}")]
    Key {
        origin: String,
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

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
struct RawConfig {
    max_fps: f64,
    ascii: bool,
    color: bool,
    level_step_m: f64,
    export_dir: PathBuf,
    start_rate: f64,
    keys: BTreeMap<String, KeyList>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
enum KeyList {
    One(String),
    Many(Vec<String>),
}

impl Default for RawConfig {
    fn default() -> Self {
        let s = Settings::default();
        RawConfig {
            max_fps: s.max_fps,
            ascii: s.ascii,
            color: s.color,
            level_step_m: s.level_step_m,
            export_dir: s.export_dir,
            start_rate: s.start_rate.unwrap_or(0.0),
            keys: BTreeMap::new(),
        }
    }
}

/// The validated settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Most frames drawn per second. Default 10.
    pub max_fps: f64,
    /// ASCII glyphs only. Default false.
    pub ascii: bool,
    /// Colours (NO_COLOR in the environment turns them off). Default true.
    pub color: bool,
    /// Step of `+` / `-` (m). Default 1000, the paper's spacing of levels.
    pub level_step_m: f64,
    /// Where `e` writes screen exports. Default the current folder.
    pub export_dir: PathBuf,
    /// Iterations per second a run starts capped at, for narrating a
    /// class through the algorithm (`[` / `]` change it); the cap used is the
    /// nearest of theirs at or below. Default none: full speed.
    pub start_rate: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_fps: 10.0,
            ascii: false,
            color: true,
            level_step_m: 1000.0,
            export_dir: PathBuf::from("."),
            start_rate: None,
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

/// A config: settings and the keymap.
#[derive(Debug, Clone, Default)]
pub struct Config {
    pub settings: Settings,
    pub keymap: Keymap,
}

impl Config {
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            origin: origin.clone(),
            source,
        })?;
        Config::parse(&text, &origin)
    }

    /// Parses config text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Config, ConfigError> {
        let raw: RawConfig = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(1);
            ConfigError::Syntax {
                origin: origin.to_string(),
                line,
                message: e.message().trim().replace('\n', " "),
            }
        })?;
        let field = |field: &str, message: String| ConfigError::Field {
            origin: origin.to_string(),
            field: field.to_string(),
            message,
        };
        if !(raw.max_fps.is_finite() && (1.0..=120.0).contains(&raw.max_fps)) {
            return Err(field(
                "max-fps",
                format!("expected a number of frames per second in 1..120, got {}", raw.max_fps),
            ));
        }
        if !(raw.level_step_m.is_finite() && raw.level_step_m >= 50.0 && raw.level_step_m <= 5000.0) {
            return Err(field(
                "level-step-m",
                format!("expected a step in 50..5000 m, got {}", raw.level_step_m),
            ));
        }
        if !(raw.start_rate.is_finite() && raw.start_rate >= 0.0) {
            return Err(field(
                "start-rate",
                format!(
                    "expected iterations per second >= 0 (0: no cap), got {}",
                    raw.start_rate
                ),
            ));
        }
        let mut bindings = default_bindings();
        for (name, list) in &raw.keys {
            let Some(cmd) = Command::from_name(name) else {
                let names: Vec<&str> = Command::ALL.iter().map(|c| c.name()).collect();
                return Err(field(
                    &format!("keys.{name}"),
                    format!("unknown command; expected one of {}", names.join(", ")),
                ));
            };
            let names = match list {
                KeyList::One(s) => vec![s.clone()],
                KeyList::Many(v) => v.clone(),
            };
            if names.is_empty() {
                return Err(field(&format!("keys.{name}"), "expected at least one key".into()));
            }
            let keys = names
                .iter()
                .map(|n| {
                    Key::parse(n).map_err(|source| ConfigError::Key {
                        origin: origin.to_string(),
                        command: name.clone(),
                        source,
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            if let Some(row) = bindings.iter_mut().find(|b| b.command == cmd) {
                row.keys = keys;
            }
        }
        let keymap = Keymap::new(bindings).map_err(|source| ConfigError::Bindings {
            origin: origin.to_string(),
            source,
        })?;
        Ok(Config {
            settings: Settings {
                max_fps: raw.max_fps,
                ascii: raw.ascii,
                color: raw.color,
                level_step_m: raw.level_step_m,
                export_dir: raw.export_dir,
                start_rate: (raw.start_rate > 0.0).then_some(raw.start_rate),
            },
            keymap,
        })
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
    }

    #[test]
    fn keys_are_remapped() {
        let c = Config::parse(
            "[keys]\ncycle-layer = \"v\"\ncursor-right = [\"right\", \"l\"]\n",
            "c.toml",
        )
        .expect("valid");
        assert_eq!(c.keymap.command(Key::char('v')), Some(Command::CycleLayer));
        assert_eq!(c.keymap.command(Key::char('l')), Some(Command::CursorRight));
    }

    #[test]
    fn errors_name_file_and_field() {
        for (text, want) in [
            ("max-fps = 0\n", "c.toml: max-fps: expected"),
            ("maxfps = 3\n", "c.toml:1:"),
            ("[keys]\npauze = \"p\"\n", "c.toml: keys.pauze: unknown command"),
            ("[keys]\npause = \"spcae\"\n", "c.toml: keys.pause: expected a key"),
            ("[keys]\npause = \"x\"\n", "c.toml: keys: `x` is bound to both"),
            ("[keys]\npause = []\n", "c.toml: keys.pause: expected at least one key"),
            ("level-step-m = -3\n", "c.toml: level-step-m"),
        ] {
            let err = Config::parse(text, "c.toml").expect_err(text).to_string();
            assert!(err.starts_with(want), "{text}: {err}");
            assert!(!err.contains('\n'), "{err}");
        }
    }
}
