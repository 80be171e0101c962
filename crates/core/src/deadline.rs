//! A wall-clock limit a long run checks as it goes: `--timeout S` on the
//! command line becomes a [`Deadline`], and the run stops at its next check
//! once the deadline has passed, saying so in one line.

use std::time::{Duration, Instant};

/// The longest `--timeout` (a day, in seconds).
pub const MAX_TIMEOUT_S: f64 = 86_400.0;

/// A point in wall-clock time after which a run stops, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Deadline {
    at: Option<(Instant, Duration)>,
}

impl Deadline {
    /// No limit.
    pub fn none() -> Deadline {
        Deadline { at: None }
    }

    /// `limit` from now.
    pub fn after(limit: Duration) -> Deadline {
        Deadline {
            at: Some((Instant::now() + limit, limit)),
        }
    }

    /// From `--timeout S`: seconds, more than 0 and at most
    /// [`MAX_TIMEOUT_S`]; `None` for no limit.
    pub fn from_secs(s: Option<f64>) -> Result<Deadline, String> {
        match s {
            None => Ok(Deadline::none()),
            Some(v) if v.is_finite() && v > 0.0 && v <= MAX_TIMEOUT_S => {
                Ok(Deadline::after(Duration::from_secs_f64(v)))
            }
            Some(v) => Err(format!(
                "expected seconds, more than 0 and at most {MAX_TIMEOUT_S}, got {v}"
            )),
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
        assert_eq!(Deadline::from_secs(None), Ok(Deadline::none()));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 86_401.0] {
            assert!(
                Deadline::from_secs(Some(bad)).unwrap_err().contains("at most 86400"),
                "{bad}"
            );
        }
        let d = Deadline::from_secs(Some(2.5)).expect("valid");
        assert_eq!(d.limit(), Some(Duration::from_millis(2500)));
        // A deadline already behind us has passed.
        assert!(Deadline::after(Duration::ZERO).passed());
    }
}
