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
//! steers by the potential field). A flight wait with no flight is an error.
//!
//! With `--link`: `wait-link` (until a vehicle is connected; a warning after
//! 30 s without one) and `wait-upload` (until the upload under way is
//! accepted or has failed). Either with no link is an error, as is
//! `wait-upload` with no upload. In a live flight (fly mode with a link)
//! the flight waits wait for the vehicle's fixes, which alone move it.
//!
//! A `#` after an item starts a comment (`screen # the replan`). A script
//! is bounded in time (`--timeout S`, default [`DEFAULT_TIMEOUT`]): a wait
//! still going then is an error naming its line. Items after a key that
//! quits the console are an error.

use std::io::Write;
use std::time::{Duration, Instant};

use super::runtime::{Runtime, TIMED_OUT};
use crate::app::Action;
use crate::app::keys::Key;
use crate::app::link::LinkAction;
use crate::app::text::excerpt;
use wxplan_link::LinkState;

/// How long a script may run when `--timeout` does not say.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(60);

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
    WaitLink,
    WaitUpload,
}

/// A parsed script: (line number, item).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Script {
    pub items: Vec<(usize, Item)>,
}

impl Script {
    /// Parses a script; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Script, ScriptError> {
        use wxplan_core::files::{bounded, read::Kind};
        bounded::lines(text, origin, Kind::KeyScript).map_err(|e| ScriptError {
            origin: origin.to_string(),
            line: e.line,
            message: e.message(),
        })?;
        let mut items = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let err = |message: String| ScriptError {
                origin: origin.to_string(),
                line,
                message,
            };
            // `item # comment`: the comment goes.
            let t = match raw.find(" #").or_else(|| raw.find("\t#")) {
                Some(i) => raw[..i].trim(),
                None => raw.trim(),
            };
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let shown = excerpt(t);
            let mut words = t.split_whitespace();
            let first = words.next().unwrap_or_default();
            let item = match first {
                "wait-iter" => {
                    let n = words
                        .next()
                        .and_then(|w| w.parse::<usize>().ok())
                        .ok_or_else(|| err(format!("wait-iter: expected a number of iterations, got `{shown}`")))?;
                    Item::WaitIter(n)
                }
                "wait-done" => Item::WaitDone,
                "wait-flight" => Item::WaitFlight,
                "wait-avoid" => Item::WaitAvoid,
                "wait-link" => Item::WaitLink,
                "wait-upload" => Item::WaitUpload,
                "wait-flight-h" => {
                    let h = words
                        .next()
                        .and_then(|w| w.parse::<f64>().ok())
                        .filter(|h| h.is_finite() && *h >= 0.0)
                        .ok_or_else(|| err(format!("wait-flight-h: expected hours after take-off, got `{shown}`")))?;
                    Item::WaitFlightHours(h)
                }
                "wait-steps" | "wait-replans" => {
                    let n = words
                        .next()
                        .and_then(|w| w.parse::<usize>().ok())
                        .ok_or_else(|| err(format!("{first}: expected a number, got `{shown}`")))?;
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
                return Err(err(format!(
                    "unexpected `{}` after `{}`",
                    excerpt(extra),
                    excerpt(first)
                )));
            }
            items.push((line, item));
        }
        Ok(Script { items })
    }
}

/// What an item could not do: a wait that cannot be met (a paused planner
/// never gets there) is a warning; a flight wait with no flight, or a wait
/// the script's time ran out on, is an error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Problem {
    Warn(String),
    Fail(String),
}

/// How long `wait-link` waits for a vehicle before it warns.
pub const WAIT_LINK: Duration = Duration::from_secs(30);
/// How long `wait-upload` waits for the vehicle's answer before it warns
/// (the protocol's own timeouts end an upload well before).
pub const WAIT_UPLOAD: Duration = Duration::from_secs(120);

// The link waits of a script, as methods of the runtime they drive.
impl Runtime {
    /// `wait-link`: until a vehicle is connected, then its state on screen.
    /// An error with no link, or when the script's time runs out first; a
    /// warning when no vehicle is heard within [`WAIT_LINK`].
    pub fn wait_link(&mut self) -> Option<Problem> {
        self.settle();
        let Some(side) = &self.link else {
            return Some(Problem::Fail("wait-link: no vehicle link (--link ADDR)".into()));
        };
        let left = self.time_left();
        let bound = left.map_or(WAIT_LINK, |l| l.min(WAIT_LINK));
        let r = side.wait_connected(bound);
        let snap = side.snapshot_at(self.now());
        self.dispatch(Action::Link(LinkAction::State(Box::new(snap))));
        self.settle();
        match r {
            Ok(_) => None,
            Err(_) if left.is_some_and(|l| l < WAIT_LINK) => Some(Problem::Fail(format!("wait-link: {TIMED_OUT}"))),
            Err(s) => Some(Problem::Warn(format!(
                "wait-link: no heartbeat from a vehicle on {} within {} s{}",
                s.addr,
                WAIT_LINK.as_secs(),
                s.transport_error.map(|e| format!(" ({e})")).unwrap_or_default()
            ))),
        }
    }

    /// `wait-upload`: until the upload under way has its answer (the link
    /// gives up by itself after its retries), then the result on screen.
    /// An error with no link or no upload (as a flight wait with no
    /// flight), or when the script's time runs out first.
    pub fn wait_upload(&mut self) -> Option<Problem> {
        use crate::app::link::UploadPhase;
        self.settle();
        let Some(side) = &self.link else {
            return Some(Problem::Fail("wait-upload: no vehicle link (--link ADDR)".into()));
        };
        let id = match self.app.link.as_ref().and_then(|l| l.upload.clone()) {
            Some(UploadPhase::Sending { id, .. }) => id,
            // Already answered.
            Some(_) => return None,
            None => return Some(Problem::Fail("wait-upload: no upload (u, then y)".into())),
        };
        let done = |s: &LinkState| s.closed || s.upload.as_ref().is_some_and(|u| u.id == id && u.result.is_some());
        // The protocol's own timeouts end an upload; this bound only stops a hang.
        let bound = self.time_left().map_or(WAIT_UPLOAD, |l| l.min(WAIT_UPLOAD));
        let r = side.link().wait_until(bound, done);
        // The finishing event precedes the state that shows it: handle it.
        loop {
            self.settle();
            let sending = matches!(
                self.app.link.as_ref().and_then(|l| l.upload.as_ref()),
                Some(UploadPhase::Sending { .. })
            );
            if !sending || r.is_err() {
                break;
            }
            if self.recv_timeout(Duration::from_secs(5)) != super::Recv::Got {
                break;
            }
        }
        match r {
            Ok(_) => None,
            Err(_) if bound < WAIT_UPLOAD => Some(Problem::Fail(format!("wait-upload: {TIMED_OUT}"))),
            Err(_) => Some(Problem::Warn(format!(
                "wait-upload: no answer within {} s",
                WAIT_UPLOAD.as_secs()
            ))),
        }
    }
}

fn timed_out(rt: &Runtime, what: &str) -> Problem {
    Problem::Fail(format!(
        "{what}: {TIMED_OUT} (the planner was at iteration {}; --timeout gives a script longer)",
        rt.app.run.iteration
    ))
}

/// A flight wait: an error with no flight or when the time is up.
fn fly_wait(rt: &mut Runtime, what: &str, done: impl Fn(&crate::app::FlightSnapshot) -> bool) -> Option<Problem> {
    if rt.app.fly.is_none() {
        return Some(Problem::Fail(format!("{what}: no flight (p starts one)")));
    }
    let w = rt.fly_until(what, done)?;
    Some(if w.ends_with(TIMED_OUT) {
        timed_out(rt, what)
    } else {
        Problem::Warn(w)
    })
}

/// Runs one item; returns the screen for `screen` and what it could not do.
pub fn run_item(rt: &mut Runtime, item: &Item) -> (Option<String>, Option<Problem>) {
    match item {
        Item::Key(k) => {
            rt.key(*k);
            let done = rt.settle();
            (None, (!done).then(|| timed_out(rt, &format!("after `{k}`"))))
        }
        Item::WaitIter(n) => {
            rt.set_limit(Some(*n));
            if !rt.settle() {
                return (None, Some(timed_out(rt, &format!("wait-iter {n}"))));
            }
            let r = &rt.app.run;
            let warn = (rt.app.running() && r.iteration < *n).then(|| {
                Problem::Warn(format!(
                    "wait-iter {n}: the planner holds at iteration {}{}",
                    r.iteration,
                    if rt.app.paused { " (paused)" } else { "" }
                ))
            });
            (None, warn)
        }
        Item::WaitDone => {
            rt.set_limit(None);
            if !rt.settle() {
                return (None, Some(timed_out(rt, "wait-done")));
            }
            let warn = rt.app.running().then(|| {
                Problem::Warn(format!(
                    "wait-done: the planner holds at iteration {}{}",
                    rt.app.run.iteration,
                    if rt.app.paused { " (paused)" } else { "" }
                ))
            });
            (None, warn)
        }
        Item::Screen => {
            // The link's ages as of now.
            rt.tick();
            (Some(rt.screen_text()), None)
        }
        Item::WaitFlight => (None, fly_wait(rt, "wait-flight", |s| s.end.is_some())),
        Item::WaitFlightHours(h) => (None, fly_wait(rt, &format!("wait-flight-h {h}"), |s| s.t_h >= *h)),
        Item::WaitSteps(n) => (None, fly_wait(rt, &format!("wait-steps {n}"), |s| s.steps >= *n)),
        Item::WaitReplans(n) => (
            None,
            fly_wait(rt, &format!("wait-replans {n}"), |s| s.report.replans.len() >= *n),
        ),
        Item::WaitLink => (None, rt.wait_link()),
        Item::WaitUpload => (None, rt.wait_upload()),
        Item::WaitAvoid => (
            None,
            fly_wait(rt, "wait-avoid", |s| s.mode == wxplan_core::flight::Mode::Avoid),
        ),
    }
}

/// Why a script stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Script(#[from] ScriptError),
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// The most a script's `screen` items may print when `--max-output` does
/// not say (MB, 10^6 bytes).
pub const DEFAULT_MAX_OUTPUT_MB: u64 = 64;
/// The most `--max-output` may allow (MB).
pub const MAX_OUTPUT_MB: u64 = 100_000;

/// Runs a whole script within `timeout`: screens to `out`, warnings to
/// `err`. A key that quits ends it (items after it are an error); the
/// final screen is printed at the end, and before an error too. The
/// screens may print at most [`DEFAULT_MAX_OUTPUT_MB`] ([`run_within`]).
pub fn run(
    rt: &mut Runtime,
    script: &Script,
    origin: &str,
    timeout: Duration,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), RunError> {
    run_within(rt, script, origin, timeout, DEFAULT_MAX_OUTPUT_MB * 1_000_000, out, err)
}

/// [`run`] with the `screen` items' output capped at `max_output` bytes.
/// The whole run is bounded by `timeout`: its keys, its waits and its
/// output (an item that would start after the deadline is an error naming
/// its line, as is a `screen` that would pass the cap).
pub fn run_within(
    rt: &mut Runtime,
    script: &Script,
    origin: &str,
    timeout: Duration,
    max_output: u64,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), RunError> {
    let started = Instant::now();
    let deadline = started.checked_add(timeout);
    let mut printed: u64 = 0;
    let fail = |line: usize, message: String| ScriptError {
        origin: origin.to_string(),
        line,
        message,
    };
    rt.set_deadline(Instant::now().checked_add(timeout));
    if !rt.settle() {
        let p = timed_out(rt, "the first run");
        let (Problem::Fail(m) | Problem::Warn(m)) = p;
        return Err(fail(script.items.first().map_or(1, |i| i.0), m).into());
    }
    let mut quit_at = None;
    for (line, item) in &script.items {
        if let Some(q) = quit_at {
            out.write_all(rt.screen_text().as_bytes())?;
            return Err(fail(*line, format!("the console quit at line {q}; nothing may follow")).into());
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            out.write_all(rt.screen_text().as_bytes())?;
            out.flush()?;
            rt.shutdown();
            return Err(fail(
                *line,
                format!(
                    "{TIMED_OUT}: the script ran {:.1} s, over --timeout {} s, before this item; --timeout gives a script longer",
                    started.elapsed().as_secs_f64(),
                    timeout.as_secs_f64()
                ),
            )
            .into());
        }
        let (screen, problem) = run_item(rt, item);
        if let Some(s) = screen {
            let head = format!("--- screen (line {line}) ---\n");
            let more = (head.len() + s.len()) as u64;
            if printed.saturating_add(more) > max_output {
                out.write_all(rt.screen_text().as_bytes())?;
                out.flush()?;
                rt.shutdown();
                return Err(fail(
                    *line,
                    format!(
                        "screen: the screens would print more than {} (--max-output {}); --max-output allows more",
                        mb_text(max_output),
                        mb_text(max_output).trim_end_matches(" MB")
                    ),
                )
                .into());
            }
            printed += more;
            out.write_all(head.as_bytes())?;
            out.write_all(s.as_bytes())?;
        }
        match problem {
            Some(Problem::Warn(w)) => writeln!(err, "{origin}:{line}: {w}")?,
            Some(Problem::Fail(m)) => {
                out.write_all(rt.screen_text().as_bytes())?;
                out.flush()?;
                rt.shutdown();
                return Err(fail(*line, m).into());
            }
            None => {}
        }
        if rt.app.quit {
            quit_at = Some(*line);
        }
    }
    rt.tick();
    out.write_all(rt.screen_text().as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Bytes as MB (10^6), as `--max-output` takes them.
fn mb_text(bytes: u64) -> String {
    let mb = bytes as f64 / 1e6;
    if mb.fract() == 0.0 {
        format!("{mb:.0} MB")
    } else {
        format!("{mb} MB")
    }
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
    fn a_comment_may_follow_an_item_and_control_characters_are_escaped() {
        let s = Script::parse("screen # the replan\nq\t# quits\n", "s.keys").expect("valid");
        assert_eq!(s.items, vec![(1, Item::Screen), (2, Item::Key(Key::char('q')))]);
        let e = Script::parse("wait-iter \u{1b}[2J\n", "s.keys")
            .expect_err("bad")
            .to_string();
        assert!(!e.chars().any(char::is_control), "{e}");
        assert!(e.contains("\\u{1b}"), "{e}");
        let e = Script::parse("q \u{7}\n", "s.keys").expect_err("bad").to_string();
        assert!(!e.chars().any(char::is_control), "{e}");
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
