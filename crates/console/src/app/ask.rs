//! Questions the console asks before it discards or overwrites something:
//! `P` with a flight in the air, `e` over a screen export of the same name.
//! `y` or `enter` answers yes, any other key no (and does nothing else).

use std::path::PathBuf;

use super::{App, Effect, Mode};

/// What the console asks about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ask {
    /// `P` while a flight is in the air: leaving discards it.
    LeaveFlight,
    /// `e` found its file there already (from an earlier run).
    OverwriteExport(PathBuf),
}

impl Ask {
    /// The question, one line.
    pub fn question(&self) -> String {
        match self {
            Ask::LeaveFlight => {
                "leave fly mode and discard the flight in the air? y or enter: yes, other keys: no".into()
            }
            Ask::OverwriteExport(p) => format!("{} exists: overwrite it? y or enter: yes, other keys: no", p.display()),
        }
    }
}

impl App {
    /// Asks `a`: the next key answers it.
    pub(super) fn ask(&mut self, a: Ask) {
        self.message = Some(a.question());
        self.asking = Some(a);
        self.mode = Mode::Ask;
    }

    /// The answer to the open question.
    pub(super) fn answer(&mut self, yes: bool) -> Vec<Effect> {
        self.mode = Mode::Normal;
        let Some(a) = self.asking.take() else {
            return vec![];
        };
        match (a, yes) {
            (Ask::LeaveFlight, true) => self.leave_fly_now(),
            (Ask::LeaveFlight, false) => {
                self.message = Some("still flying".into());
                vec![]
            }
            (Ask::OverwriteExport(p), true) => vec![Effect::ExportOver(p)],
            (Ask::OverwriteExport(p), false) => {
                self.message = Some(format!("{} kept; nothing written", p.display()));
                vec![]
            }
        }
    }
}
