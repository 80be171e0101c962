//! Values from input files as the core's messages show them: control
//! characters escaped (a mission or hazard name cannot move the cursor,
//! clear the screen or ring the bell when it is printed) and numbers in a
//! short form (`1e308`, not 309 digits).
//!
//! The console's `app::text` re-exports [`escape`] for the keys and
//! scripts it reads and adds excerpts of long values.

/// `s` with every control character (C0, DEL, C1) written as a Rust escape
/// (`\n`, `\t`, `\u{1b}`); everything else unchanged.
pub fn escape(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", u32::from(c))),
            c => out.push(c),
        }
    }
    out
}

/// Longest run of digits (with a decimal point) a message keeps as it is.
const LONGEST_NUMBER: usize = 15;

/// `s` with every number longer than 15 characters written in scientific
/// notation (`1e308`, `1e-20`), so a huge or tiny value reads at a glance.
pub fn short_numbers(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut run = String::new();
    let flush = |run: &mut String, out: &mut String| {
        match run.parse::<f64>() {
            Ok(v) if run.len() > LONGEST_NUMBER && v.is_finite() => out.push_str(&format!("{v:e}")),
            _ => out.push_str(run),
        }
        run.clear();
    };
    for c in s.chars() {
        if c.is_ascii_digit() || (c == '.' && !run.is_empty() && !run.contains('.')) {
            run.push(c);
        } else {
            flush(&mut run, &mut out);
            out.push(c);
        }
    }
    flush(&mut run, &mut out);
    out
}

/// A number for a message: short form outside 1e-4..1e15.
pub fn num(v: f64) -> String {
    short_numbers(&v.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(escape("KMG"), "KMG");
        assert_eq!(escape("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(escape("x\ny\t\u{7}\u{9b}"), "x\\ny\\t\\u{7}\\u{9b}");
        assert_eq!(escape("°C ✈"), "°C ✈");
    }

    #[test]
    fn long_numbers_are_written_short() {
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-1e20), "-1e20");
        assert_eq!(num(1e-20), "1e-20");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(6000.0), "6000");
        assert_eq!(num(-9223372036854775808.0), "-9.223372036854776e18");
        let long = format!("got {} and 7 and 1.5", 1e308);
        assert_eq!(short_numbers(&long), "got 1e308 and 7 and 1.5");
        assert_eq!(short_numbers("1.2.3 v0.1.0"), "1.2.3 v0.1.0");
    }
}
