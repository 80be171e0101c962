//! Key scripts: the console driven headlessly, for tests, demos and reports.
//!
//! One item a line: a key name (`q`, `x`, `space`, `left`, `ctrl+c`, ...),
//! `wait-iter N` (let the planner run until it has done N iterations),
//! `wait-done` (until the run ends), `screen` (print the screen now), and
//! `#` comments. Planners in a scripted console move only inside `wait-*`
//! items (and one iteration per `n` while paused), and every item waits until
//! the workers hold still, so the same script and seed give the same output.
//!
//! Fly mode (`p`) has its own waits; the flight moves only inside them:
//! `wait-flight` (until the flight ends), `wait-flight-h H` (until H
//! simulated hours after take-off), `wait-steps N` (until N steps in all),
//! `wait-replans N` (until N replans in all) and `wait-avoid` (until the UAV
//! steers by the potential field).

use std::io::Write;

use super::runtime::Runtime;
use crate::app::keys::Key;

/// A script line that is not an item: `origin:line: what was expected`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{origin}:{line}: {message}")]
pub struct ScriptError {
    pub origin: String,
    pub line: usize,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Key(Key),
    WaitIter(usize),
    WaitDone,
    Screen,
    WaitFlight,
    WaitFlightHours(f64),
    WaitSteps(usize),
    WaitReplans(usize),
    WaitAvoid,
}

/// A parsed script: (line number, item).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Script {
    pub items: Vec<(usize, Item)>,
}

impl Script {
    /// Parses a script; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Script, ScriptError> {
        let mut items = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let err = |message: String| ScriptError {
                origin: origin.to_string(),
                line,
                message,
            };
            let t = raw.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let mut words = t.split_whitespace();
            let first = words.next().unwrap_or_default();
            let item = match first {
                "wait-iter" => {
                    let n = words
                        .next()
                        .and_then(|w| w.parse::<usize>().ok())
                        .ok_or_else(|| err(format!("wait-iter: expected a number of iterations, got `{t}`")))?;
                    Item::WaitIter(n)
                }
                "wait-done" => Item::WaitDone,
                "wait-flight" => Item::WaitFlight,
                "wait-avoid" => Item::WaitAvoid,
                "wait-flight-h" => {
                    let h = words
                        .next()
                        .and_then(|w| w.parse::<f64>().ok())
                        .filter(|h| h.is_finite() && *h >= 0.0)
                        .ok_or_else(|| err(format!("wait-flight-h: expected hours after take-off, got `{t}`")))?;
                    Item::WaitFlightHours(h)
                }
                "wait-steps" | "wait-replans" => {
                    let n = words
                        .next()
                        .and_then(|w| w.parse::<usize>().ok())
                        .ok_or_else(|| err(format!("{first}: expected a number, got `{t}`")))?;
                    if first == "wait-steps" {
                        Item::WaitSteps(n)
                    } else {
                        Item::WaitReplans(n)
                    }
                }
                "screen" => Item::Screen,
                // A key is one word; anything after it is an error.
                key => Item::Key(Key::parse(key).map_err(|e| err(e.to_string()))?),
            };
            if let Some(extra) = words.next() {
                return Err(err(format!("unexpected `{extra}` after `{first}`")));
            }
            items.push((line, item));
        }
        Ok(Script { items })
    }
}

/// Runs one item; returns the screen for `screen`, and a warning when a wait
/// could not be met (a paused planner never gets there).
pub fn run_item(rt: &mut Runtime, item: &Item) -> (Option<String>, Option<String>) {
    match item {
        Item::Key(k) => {
            rt.key(*k);
            rt.settle();
            (None, None)
        }
        Item::WaitIter(n) => {
            rt.set_limit(Some(*n));
            rt.settle();
            let r = &rt.app.run;
            let warn = (rt.app.running() && r.iteration < *n).then(|| {
                format!(
                    "wait-iter {n}: the planner holds at iteration {}{}",
                    r.iteration,
                    if rt.app.paused { " (paused)" } else { "" }
                )
            });
            (None, warn)
        }
        Item::WaitDone => {
            rt.set_limit(None);
            rt.settle();
            let warn = rt.app.running().then(|| {
                format!(
                    "wait-done: the planner holds at iteration {}{}",
                    rt.app.run.iteration,
                    if rt.app.paused { " (paused)" } else { "" }
                )
            });
            (None, warn)
        }
        Item::Screen => (Some(rt.screen_text()), None),
        Item::WaitFlight => (None, rt.fly_until("wait-flight", |s| s.end.is_some())),
        Item::WaitFlightHours(h) => (None, rt.fly_until(&format!("wait-flight-h {h}"), |s| s.t_h >= *h)),
        Item::WaitSteps(n) => (None, rt.fly_until(&format!("wait-steps {n}"), |s| s.steps >= *n)),
        Item::WaitReplans(n) => (
            None,
            rt.fly_until(&format!("wait-replans {n}"), |s| s.report.replans.len() >= *n),
        ),
        Item::WaitAvoid => (
            None,
            rt.fly_until("wait-avoid", |s| s.mode == crate::flight::Mode::Avoid),
        ),
    }
}

/// Runs a whole script: screens to `out`, warnings to `err`. Stops at a key
/// that quits; prints the final screen at the end.
pub fn run(
    rt: &mut Runtime,
    script: &Script,
    origin: &str,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> std::io::Result<()> {
    rt.settle();
    for (line, item) in &script.items {
        let (screen, warn) = run_item(rt, item);
        if let Some(w) = warn {
            writeln!(err, "{origin}:{line}: {w}")?;
        }
        if let Some(s) = screen {
            writeln!(out, "--- screen (line {line}) ---")?;
            out.write_all(s.as_bytes())?;
        }
        if rt.app.quit {
            break;
        }
    }
    out.write_all(rt.screen_text().as_bytes())?;
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_keys_waits_and_comments() {
        let s = Script::parse(
            "# a demo\nspace\n\nwait-iter 20\n  left \nctrl+c\nwait-done\nscreen\n",
            "s.keys",
        )
        .expect("valid");
        assert_eq!(
            s.items,
            vec![
                (2, Item::Key(Key::char(' '))),
                (4, Item::WaitIter(20)),
                (5, Item::Key(Key::plain(crate::app::keys::KeyCode::Left))),
                (6, Item::Key(Key::ctrl('c'))),
                (7, Item::WaitDone),
                (8, Item::Screen),
            ]
        );
    }

    #[test]
    fn parses_the_flight_waits() {
        let s = Script::parse(
            "p\nwait-flight-h 2.5\nwait-steps 10\nwait-replans 3\nwait-avoid\nwait-flight\n",
            "s.keys",
        )
        .expect("valid");
        assert_eq!(
            s.items,
            vec![
                (1, Item::Key(Key::char('p'))),
                (2, Item::WaitFlightHours(2.5)),
                (3, Item::WaitSteps(10)),
                (4, Item::WaitReplans(3)),
                (5, Item::WaitAvoid),
                (6, Item::WaitFlight),
            ]
        );
        for (text, want) in [
            ("wait-flight-h\n", "s.keys:1: wait-flight-h: expected hours"),
            ("wait-flight-h -1\n", "s.keys:1: wait-flight-h: expected hours"),
            ("wait-flight-h nan\n", "s.keys:1: wait-flight-h: expected hours"),
            ("q\nwait-steps x\n", "s.keys:2: wait-steps: expected a number"),
            ("wait-replans\n", "s.keys:1: wait-replans: expected a number"),
            ("wait-flight 3\n", "s.keys:1: unexpected `3`"),
        ] {
            let e = Script::parse(text, "s.keys").expect_err(text).to_string();
            assert!(e.starts_with(want), "{e}");
        }
    }

    #[test]
    fn errors_name_the_line() {
        for (text, want) in [
            ("q\nwait-iter\n", "s.keys:2: wait-iter: expected a number"),
            ("wait-iter x\n", "s.keys:1: wait-iter"),
            ("spcae\n", "s.keys:1: expected a key"),
            ("q q\n", "s.keys:1: unexpected `q`"),
        ] {
            let e = Script::parse(text, "s.keys").expect_err(text).to_string();
            assert!(e.starts_with(want), "{e}");
        }
    }
}
