//! Lessons: a TOML file of steps, each a state of the console to reach, the
//! text a teacher shows with it, and the claims the step makes about what
//! the class sees, which the program checks.
//!
//! ```toml
//! title = "How water drops find a path"
//! mission = "../missions/classroom.toml"   # relative to the lesson file
//! seed = 1                                 # the planner's seed [1]
//! size = "120x40"                          # screens of --check [120x40]
//! rate = 2                                 # iterations/s when watched [2]
//!
//! [[step]]
//! name = "soil"                 # names the step in output and errors
//! text = "How the soil erodes"  # what the lesson pane shows
//! layer = "soil"                # risk | icing | dor | wind | soil | drops
//! cursor = [12, 7]              # [row, col], row 0 the southernmost
//! hazard = [12, 7]              # a hazard at that cell: the run replans
//! iteration = 20                # until the run has done 20 iterations
//! do = ["toggle_optimum"]       # commands by name, or key-script items
//! screen = true                 # --check prints the screen
//! [[step.claim]]
//! kind = "soil-falls"
//! cell = [12, 7]
//! ```
//!
//! A step is reached in this order: layer, cursor, hazard, iteration, `do`
//! (each item a command of the console's binding table by its config name,
//! such as `toggle_optimum`, else a key-script line such as `wait-iter 30`,
//! `p` or `wait-avoid`). The claims ([`Claim`]) are then checked against the
//! console's state. `wxplan lesson FILE --check` runs every step headless
//! ([`check`]); `wxplan lesson FILE` shows them on the terminal, one at a
//! time, with a lesson pane ([`pane`]).

pub mod check;
pub mod claim;
pub mod pane;

use std::path::{Path, PathBuf};

use serde::Deserialize;

pub use claim::{Claim, Verdict};

use crate::app::Layer;

/// The rate a watched lesson runs at when the file does not say
/// (iterations a second).
pub const DEFAULT_RATE: f64 = 2.0;

/// The screen size of `--check`'s screens when the file does not say.
pub const DEFAULT_SIZE: (u16, u16) = (120, 40);

/// A lesson file that could not be read: one line naming the file, the
/// field and what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LessonError {
    #[error(transparent)]
    Read(#[from] wxplan_core::files::read::ReadError),
    #[error(transparent)]
    Limit(#[from] wxplan_core::files::bounded::LimitError),
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        path: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error("{path}: {field}: {message}")]
    Field {
        path: String,
        field: String,
        message: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LessonFile {
    title: String,
    mission: PathBuf,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    size: Option<String>,
    #[serde(default)]
    rate: Option<f64>,
    #[serde(default)]
    step: Vec<StepFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepFile {
    name: String,
    text: String,
    #[serde(default)]
    layer: Option<String>,
    #[serde(default)]
    cursor: Option<[usize; 2]>,
    #[serde(default)]
    hazard: Option<[usize; 2]>,
    #[serde(default)]
    iteration: Option<usize>,
    #[serde(default, rename = "do")]
    actions: Vec<String>,
    #[serde(default)]
    screen: bool,
    #[serde(default)]
    claim: Vec<Claim>,
}

/// One step of a lesson.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub name: String,
    pub text: String,
    pub layer: Option<Layer>,
    pub cursor: Option<(usize, usize)>,
    pub hazard: Option<(usize, usize)>,
    pub iteration: Option<usize>,
    /// Commands by name or key-script lines, in order.
    pub actions: Vec<Do>,
    pub screen: bool,
    pub claims: Vec<Claim>,
}

/// An item of a step's `do`.
#[derive(Debug, Clone, PartialEq)]
pub enum Do {
    /// A command of the binding table, by its config name.
    Command(crate::app::Command),
    /// A key-script item (a key, a wait, `screen`).
    Script(crate::tui::script::Item),
}

/// A parsed lesson.
#[derive(Debug, Clone, PartialEq)]
pub struct Lesson {
    pub title: String,
    /// The mission file, resolved against the lesson file's folder.
    pub mission: PathBuf,
    pub seed: u64,
    pub size: (u16, u16),
    pub rate: f64,
    pub steps: Vec<Step>,
}

/// The layer of a lesson's `layer = "..."`.
pub fn layer_named(name: &str) -> Option<Layer> {
    Some(match name {
        "risk" => Layer::Risk,
        "icing" => Layer::Icing,
        "dor" => Layer::Dor,
        "wind" => Layer::Wind,
        "soil" => Layer::Soil,
        "drops" => Layer::Drops,
        _ => return None,
    })
}

/// The name [`layer_named`] reads.
pub fn layer_name(layer: Layer) -> &'static str {
    match layer {
        Layer::Risk => "risk",
        Layer::Icing => "icing",
        Layer::Dor => "dor",
        Layer::Wind => "wind",
        Layer::Soil => "soil",
        Layer::Drops => "drops",
    }
}

impl Lesson {
    /// Reads a lesson file (bounded as the other input files are).
    pub fn load(path: &Path) -> Result<Lesson, LessonError> {
        use wxplan_core::files::read::{Kind, text};
        let t = text(path, Kind::Lesson)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Lesson::parse(&t, &path.display().to_string(), dir)
    }

    /// Parses lesson text; `origin` names it in errors, `dir` is the folder
    /// its mission path is relative to.
    pub fn parse(text: &str, origin: &str, dir: &Path) -> Result<Lesson, LessonError> {
        use wxplan_core::files::{bounded, read::Kind};
        bounded::toml(text, origin, Kind::Lesson)?;
        let f: LessonFile = toml::from_str(text).map_err(|e| {
            let (line, col, message) = wxplan_core::mission::toml_failure(text, &e);
            LessonError::Parse {
                path: origin.to_string(),
                line,
                col,
                message,
            }
        })?;
        let field = |field: String, message: String| LessonError::Field {
            path: origin.to_string(),
            field,
            message,
        };
        let size = match &f.size {
            None => DEFAULT_SIZE,
            Some(s) => crate::tui::parse_size(s).map_err(|e| field("size".into(), e.to_string()))?,
        };
        let rate = f.rate.unwrap_or(DEFAULT_RATE);
        if !(rate.is_finite() && rate > 0.0) {
            return Err(field(
                "rate".into(),
                format!("expected iterations a second above 0, such as 2, got {rate}"),
            ));
        }
        if f.step.is_empty() {
            return Err(field("step".into(), "expected at least one [[step]]".into()));
        }
        let mut steps = Vec::new();
        for (i, s) in f.step.into_iter().enumerate() {
            let at = |k: &str| format!("step[{}] ({}).{k}", i + 1, crate::app::text::excerpt(&s.name));
            let layer = match &s.layer {
                None => None,
                Some(l) => Some(layer_named(l).ok_or_else(|| {
                    field(
                        at("layer"),
                        format!(
                            "expected risk, icing, dor, wind, soil or drops, got `{}`",
                            crate::app::text::excerpt(l)
                        ),
                    )
                })?),
            };
            let mut actions = Vec::new();
            for a in &s.actions {
                actions.push(parse_action(a).map_err(|m| field(at("do"), m))?);
            }
            for c in &s.claim {
                c.validate().map_err(|m| field(at("claim"), m))?;
            }
            steps.push(Step {
                name: s.name,
                text: s.text,
                layer,
                cursor: s.cursor.map(|[r, c]| (r, c)),
                hazard: s.hazard.map(|[r, c]| (r, c)),
                iteration: s.iteration,
                actions,
                screen: s.screen,
                claims: s.claim,
            });
        }
        Ok(Lesson {
            title: f.title,
            mission: dir.join(f.mission),
            seed: f.seed.unwrap_or(crate::tui::DEFAULT_SEED),
            size,
            rate,
            steps,
        })
    }
}

/// A `do` item: a command by its config name, else a key-script line.
fn parse_action(text: &str) -> Result<Do, String> {
    let t = text.trim();
    if let Some(c) = crate::app::Command::ALL.iter().find(|c| c.name() == t) {
        return Ok(Do::Command(*c));
    }
    let script = crate::tui::script::Script::parse(t, "do").map_err(|e| {
        format!(
            "expected a command name (such as toggle_optimum) or a key-script line, got `{}`: {}",
            crate::app::text::excerpt(t),
            e.message
        )
    })?;
    match script.items.as_slice() {
        [(_, item)] => Ok(Do::Script(item.clone())),
        _ => Err(format!(
            "expected one command or key-script item, got `{}`",
            crate::app::text::excerpt(t)
        )),
    }
}

#[cfg(test)]
mod tests;
