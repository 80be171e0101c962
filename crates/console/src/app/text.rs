//! Text from the user (key names, script lines, config keys) as messages
//! show it: control characters escaped, so a name cannot move the cursor,
//! clear the screen or ring the bell when it is printed, and long values cut.

/// The core's escape ([`wxplan_core::plain::escape`]): one rule for every message.
pub use wxplan_core::plain::escape;

/// The console's one time format: UTC to the minute, `2020-05-26 03:00Z`.
pub fn utc(t: chrono::DateTime<chrono::Utc>) -> String {
    t.format("%Y-%m-%d %H:%MZ").to_string()
}

/// [`utc`] without the year, where a line is short of room: `05-26 03:00Z`.
pub fn utc_short(t: chrono::DateTime<chrono::Utc>) -> String {
    t.format("%m-%d %H:%MZ").to_string()
}

/// Longest excerpt of a value an error quotes, in characters.
pub const EXCERPT_MAX: usize = 40;

/// `s` escaped and cut to [`EXCERPT_MAX`] characters, ending in `…` when cut.
pub fn excerpt(s: &str) -> String {
    let e = escape(s);
    if e.chars().count() <= EXCERPT_MAX {
        e
    } else {
        let mut cut: String = e.chars().take(EXCERPT_MAX - 1).collect();
        cut.push('…');
        cut
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_the_rest_kept() {
        assert_eq!(escape("pause"), "pause");
        assert_eq!(escape("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(escape("x\ny\tz\r"), "x\\ny\\tz\\r");
        assert_eq!(escape("\u{7}\u{7f}\u{9b}"), "\\u{7}\\u{7f}\\u{9b}");
        assert_eq!(escape("°C ✈"), "°C ✈");
        assert!(!escape("\u{0}\u{1f}").chars().any(char::is_control));
    }

    #[test]
    fn excerpts_are_cut_with_an_ellipsis() {
        assert_eq!(excerpt("1e308"), "1e308");
        let long = "9".repeat(309);
        let e = excerpt(&long);
        assert_eq!(e.chars().count(), EXCERPT_MAX);
        assert!(e.ends_with('…'));
    }
}
