//! A wall-clock limit a long run checks as it goes: `--timeout S` on the
//! command line becomes a [`Deadline`], and the run stops at its next check
//! once the deadline has passed, saying so in one line.

use std::time::{Duration, Instant};

/// The longest `--timeout` (a day, in seconds).
pub const MAX_TIMEOUT_S: f64 = 86_400.0;

/// A `--timeout` that is not a number of seconds in (0, [`MAX_TIMEOUT_S`]].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected seconds, more than 0 and at most 86400, such as 60, got `{0}`")]
pub struct TimeoutError(String);

/// Parses `--timeout S` (every command's: one reading of the value).
pub fn parse_timeout(s: &str) -> Result<Duration, TimeoutError> {
    let shown: String = s.chars().take(40).collect();
    let err = || TimeoutError(shown.clone());
    let secs: f64 = s.trim().parse().map_err(|_| err())?;
    if !(secs > 0.0 && secs <= MAX_TIMEOUT_S) {
        return Err(err());
    }
    Ok(Duration::from_secs_f64(secs))
}

/// A run stopped because its wall-clock limit passed (one line, naming
/// the flag that sets it).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("--timeout: stopped after the wall-clock limit of {limit_s} s passed; a longer --timeout gives it more time")]
pub struct TimedOut {
    pub limit_s: f64,
}

impl TimedOut {
    /// The stop `deadline` caused.
    pub fn after(deadline: &Deadline) -> TimedOut {
        TimedOut {
            limit_s: deadline.limit().map_or(0.0, |l| l.as_secs_f64()),
        }
    }
}

/// A point in wall-clock time after which a run stops, or none (the
/// default). Planners see it through `RunCtl`, flights through
/// `Flight::run_within`: one clock for every `--timeout`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Deadline {
    at: Option<(Instant, Duration)>,
}

impl Deadline {
    /// No limit.
    pub fn none() -> Deadline {
        Deadline { at: None }
    }

    /// From `--timeout`: `limit` from now, or no limit.
    pub fn within(limit: Option<Duration>) -> Deadline {
        limit.map_or(Deadline::none(), Deadline::after)
    }

    /// `limit` from now.
    pub fn after(limit: Duration) -> Deadline {
        Deadline {
            at: Some((Instant::now() + limit, limit)),
        }
    }

    /// Whether the deadline has passed.
    pub fn passed(&self) -> bool {
        self.at.is_some_and(|(t, _)| Instant::now() >= t)
    }

    /// The limit it was made with.
    pub fn limit(&self) -> Option<Duration> {
        self.at.map(|(_, l)| l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn none_never_passes_and_zero_seconds_are_refused() {
        assert!(!Deadline::none().passed());
        assert_eq!(Deadline::within(None), Deadline::none());
        for bad in ["0", "-1", "NaN", "inf", "86401", "x"] {
            assert!(
                parse_timeout(bad).unwrap_err().to_string().contains("at most 86400"),
                "{bad}"
            );
        }
        assert_eq!(parse_timeout("2.5"), Ok(Duration::from_millis(2500)));
        let d = Deadline::within(Some(Duration::from_millis(2500)));
        assert_eq!(d.limit(), Some(Duration::from_millis(2500)));
        // A deadline already behind us has passed.
        assert!(Deadline::after(Duration::ZERO).passed());
    }
}
