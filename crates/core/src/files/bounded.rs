//! Bounded parsing: the limits on what an input file may hold, checked
//! before it is parsed, so that a file within its byte cap ([`super::read`])
//! cannot make the parser allocate without bound.
//!
//! A TOML parser turns every token into memory (the `toml` crate keeps about
//! 24 bytes a token and some 150 bytes a value): a 16 MiB events file of
//! `forecast_h = [1,1,...]` is 8 million values and over 1 GB. [`toml`] walks
//! the file once with `toml_parser`'s lexer (an iterator: memory does not
//! grow with the file) and refuses it at the first limit it passes:
//!
//! - the items of one array, or the `[[tables]]` of one name
//!   ([`Limits::max_items`], or the field's own maximum in
//!   [`Limits::fields`]);
//! - the nesting depth of arrays, inline tables and dotted keys
//!   ([`Limits::max_depth`]);
//! - the length of one string or key ([`Limits::max_string`]);
//! - the values and keys of the whole file ([`Limits::max_values`]) and its
//!   tokens, which counts comments and line breaks too
//!   ([`Limits::max_tokens`]).
//!
//! The walk is lenient about syntax (the parser reports that, with its line
//! and column, once the file is within its limits): whatever the tokens are,
//! the token, value and depth counts still bound what the parser will hold.
//! The same limits serve the line-based key scripts ([`Limits::max_items`]
//! items, lines of at most [`Limits::max_string`] bytes).
//!
//! Every refusal is one line: `file:line: field: what was over which limit`.

use std::collections::HashMap;

use toml_parser::Source;
use toml_parser::lexer::TokenKind;

use super::read::Kind;

/// What one file of a kind may hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Items in one array (and `[[tables]]` of one name; lines of a key
    /// script).
    pub max_items: usize,
    /// Nesting of arrays, inline tables, tables and dotted keys.
    pub max_depth: usize,
    /// Bytes of one string or key as written (quotes and escapes included;
    /// of one line of a key script).
    pub max_string: usize,
    /// Values and keys in the whole file.
    pub max_values: usize,
    /// TOML tokens in the whole file (values, keys, punctuation, comments,
    /// line breaks, runs of blanks).
    pub max_tokens: usize,
    /// Fields with a maximum of their own, by their dotted path in the file
    /// (`hazard`, `forecast_h`): used instead of `max_items` for them.
    pub fields: &'static [(&'static str, usize)],
}

/// The most steps a lesson may have.
pub const LESSON_FIELDS: [(&str, usize); 1] = [("step", 200)];

/// The largest value of each count of an events file (the README's
/// "Limits" section lists the same; `mission::CORE_COUNT_MAXIMA` names them
/// `events.hazard`, `events.forecast_h`).
pub const EVENTS_FIELDS: [(&str, usize); 2] = [("hazard", 1_000), ("forecast_h", 1_000)];

impl Kind {
    /// What a file of this kind may hold (see the README's "Limits").
    pub const fn limits(self) -> Limits {
        match self {
            Kind::Mission => Limits {
                max_items: 10_000,
                max_depth: 8,
                max_string: 64 << 10,
                max_values: 100_000,
                max_tokens: 1_000_000,
                fields: &[],
            },
            Kind::Events => Limits {
                max_items: 1_000,
                max_depth: 8,
                max_string: 64 << 10,
                max_values: 100_000,
                max_tokens: 1_000_000,
                fields: &EVENTS_FIELDS,
            },
            Kind::ConsoleConfig => Limits {
                max_items: 1_000,
                max_depth: 8,
                max_string: 64 << 10,
                max_values: 100_000,
                max_tokens: 1_000_000,
                fields: &[],
            },
            // A lesson: at most 200 steps, each with a few claims and key
            // items, its text at most 16 KiB a string.
            Kind::Lesson => Limits {
                max_items: 1_000,
                max_depth: 8,
                max_string: 16 << 10,
                max_values: 100_000,
                max_tokens: 1_000_000,
                fields: &LESSON_FIELDS,
            },
            // A key script is lines: at most a million items (the most
            // `wait-*`, key and `screen` lines a run takes), each at most
            // 4 KiB.
            Kind::KeyScript => Limits {
                max_items: 1_000_000,
                max_depth: 1,
                max_string: 4 << 10,
                max_values: 1_000_000,
                max_tokens: 1_000_000,
                fields: &[],
            },
            // Not TOML: a GRIB file is bounded by its reader, message by
            // message.
            Kind::Grib => Limits {
                max_items: 0,
                max_depth: 0,
                max_string: 0,
                max_values: 0,
                max_tokens: 0,
                fields: &[],
            },
        }
    }
}

impl Limits {
    /// The most items the field at `path` may have.
    pub fn items_of(&self, path: &str) -> usize {
        self.fields
            .iter()
            .find(|(f, _)| *f == path)
            .map_or(self.max_items, |&(_, m)| m)
    }
}

/// Which limit a file passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Over {
    Items,
    Depth,
    String,
    Values,
    Tokens,
}

/// A file over one of its limits: `file:line: field: ...`, one line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}:{line}: {field}: {}", self.message())]
pub struct LimitError {
    pub path: String,
    pub line: usize,
    /// The dotted path of the field (`hazard`, `planning.levels_m`), or
    /// `(top level)`.
    pub field: String,
    pub over: Over,
    pub limit: usize,
    pub what: &'static str,
}

impl LimitError {
    /// The message after `field: `.
    pub fn message(&self) -> String {
        let limit = self.limit;
        // "a mission file", "an events file".
        let article = if self.what.starts_with(['a', 'e', 'i', 'o', 'u']) {
            "an"
        } else {
            "a"
        };
        let what = format!("{article} {}", self.what);
        match self.over {
            Over::Items => format!("more than {limit} items ({what} allows at most {limit} there)"),
            Over::Depth => format!("nested more than {limit} deep (the most {what} allows)"),
            Over::String => format!("a string, key or line longer than {limit} bytes (the most {what} allows)"),
            Over::Values => format!("more than {limit} values and keys in all (the most {what} may hold)"),
            Over::Tokens => format!(
                "more than {limit} TOML tokens in all (values, keys, comments, line breaks; the most {what} may hold)"
            ),
        }
    }
}

/// One open array or inline table: its field and how many items so far.
struct Frame {
    array: bool,
    field: String,
    items: usize,
    /// The key path before the inline table opened (restored at its end).
    outer_key: String,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Pos {
    /// A key (top level, a header's name, in an inline table).
    Key,
    /// A value starts here.
    Value,
    /// Inside or after a value (a float or a date is several tokens).
    After,
}

/// Refuses TOML `text` (of a `kind` file named `origin`) over its limits,
/// before it is parsed; `Ok` says nothing of its syntax.
pub fn toml(text: &str, origin: &str, kind: Kind) -> Result<(), LimitError> {
    toml_within(text, origin, kind.what(), &kind.limits())
}

/// [`toml`] with the limits given; `what` names the kind of file.
pub fn toml_within(text: &str, origin: &str, what: &'static str, limits: &Limits) -> Result<(), LimitError> {
    let limits = *limits;
    let over = |at: usize, field: &str, over: Over, limit: usize| LimitError {
        path: origin.to_string(),
        line: line_of(text, at),
        field: if field.is_empty() {
            "(top level)".into()
        } else {
            field.to_string()
        },
        over,
        limit,
        what,
    };
    let mut stack: Vec<Frame> = Vec::new();
    // The current table's path ([table] or [[table]]) and the key being read.
    let mut table = String::new();
    let mut key = String::new();
    let mut key_depth = 0usize;
    let mut pos = Pos::Key;
    // In a header: Some(double) until its closing bracket(s).
    let mut header: Option<bool> = None;
    let mut array_tables: HashMap<String, usize> = HashMap::new();
    let (mut tokens, mut values) = (0usize, 0usize);
    let full = |table: &str, key: &str| -> String {
        match (table.is_empty(), key.is_empty()) {
            (true, _) => key.to_string(),
            (false, true) => table.to_string(),
            (false, false) => format!("{table}.{key}"),
        }
    };
    let mut lexer = Source::new(text).lex().peekable();
    while let Some(tok) = lexer.next() {
        let span = tok.span();
        let (start, len) = (span.start(), span.end() - span.start());
        let kind_ = tok.kind();
        if kind_ == TokenKind::Eof {
            break;
        }
        tokens += 1;
        if tokens > limits.max_tokens {
            return Err(over(start, &full(&table, &key), Over::Tokens, limits.max_tokens));
        }
        match kind_ {
            TokenKind::Whitespace | TokenKind::Comment | TokenKind::Eof => {}
            TokenKind::Newline => {
                if stack.is_empty() && header.is_none() {
                    pos = Pos::Key;
                    key.clear();
                    key_depth = 0;
                }
            }
            TokenKind::Atom
            | TokenKind::BasicString
            | TokenKind::LiteralString
            | TokenKind::MlBasicString
            | TokenKind::MlLiteralString => {
                values += 1;
                if values > limits.max_values {
                    return Err(over(start, &full(&table, &key), Over::Values, limits.max_values));
                }
                if len > limits.max_string {
                    return Err(over(start, &full(&table, &key), Over::String, limits.max_string));
                }
                match pos {
                    Pos::Key => {
                        key_depth += 1;
                        if stack.len() + key_depth > limits.max_depth {
                            return Err(over(start, &full(&table, &key), Over::Depth, limits.max_depth));
                        }
                        if !key.is_empty() {
                            key.push('.');
                        }
                        key.push_str(text[start..span.end()].trim_matches(['"', '\'']));
                    }
                    Pos::Value => {
                        item(&mut stack, &limits).map_err(|f| over(start, &f, Over::Items, limits.items_of(&f)))?;
                        pos = Pos::After;
                    }
                    Pos::After => {}
                }
            }
            TokenKind::Dot => {}
            TokenKind::Equals => pos = Pos::Value,
            TokenKind::LeftSquareBracket => {
                if stack.is_empty() && pos == Pos::Key && key.is_empty() && header.is_none() {
                    let double = lexer.peek().is_some_and(|t| t.kind() == TokenKind::LeftSquareBracket);
                    if double {
                        lexer.next();
                    }
                    header = Some(double);
                    table.clear();
                    continue;
                }
                if pos == Pos::Value {
                    item(&mut stack, &limits).map_err(|f| over(start, &f, Over::Items, limits.items_of(&f)))?;
                }
                let field = full(&table, &key);
                if stack.len() + 1 > limits.max_depth {
                    return Err(over(start, &field, Over::Depth, limits.max_depth));
                }
                stack.push(Frame {
                    array: true,
                    field,
                    items: 0,
                    outer_key: String::new(),
                });
                pos = Pos::Value;
            }
            TokenKind::RightSquareBracket => {
                if let Some(double) = header.take() {
                    if double && lexer.peek().is_some_and(|t| t.kind() == TokenKind::RightSquareBracket) {
                        lexer.next();
                    }
                    // The header's name is the table from here on.
                    table = std::mem::take(&mut key);
                    key_depth = 0;
                    if double {
                        let n = array_tables.entry(table.clone()).or_insert(0);
                        *n += 1;
                        let max = limits.items_of(&table);
                        if *n > max {
                            return Err(over(start, &table, Over::Items, max));
                        }
                    }
                    pos = Pos::Key;
                } else if stack.last().is_some_and(|f| f.array) {
                    stack.pop();
                    pos = Pos::After;
                }
            }
            TokenKind::LeftCurlyBracket => {
                if pos == Pos::Value {
                    item(&mut stack, &limits).map_err(|f| over(start, &f, Over::Items, limits.items_of(&f)))?;
                }
                let field = full(&table, &key);
                if stack.len() + 1 > limits.max_depth {
                    return Err(over(start, &field, Over::Depth, limits.max_depth));
                }
                let outer_key = std::mem::take(&mut key);
                key_depth = 0;
                // Keys inside the inline table are named below its field.
                key.push_str(&field_below(&table, &field));
                stack.push(Frame {
                    array: false,
                    field,
                    items: 0,
                    outer_key,
                });
                pos = Pos::Key;
            }
            TokenKind::RightCurlyBracket => {
                if stack.last().is_some_and(|f| !f.array) {
                    if let Some(f) = stack.pop() {
                        key = f.outer_key;
                    }
                    pos = Pos::After;
                }
            }
            TokenKind::Comma => match stack.last() {
                Some(f) if f.array => pos = Pos::Value,
                Some(f) => {
                    pos = Pos::Key;
                    key_depth = 0;
                    key = field_below(&table, &f.field);
                }
                None => {}
            },
        }
    }
    Ok(())
}

/// The key path of `field` below the current `table` (`field` starts with
/// it when the table is not the top level).
fn field_below(table: &str, field: &str) -> String {
    if table.is_empty() {
        return field.to_string();
    }
    field
        .strip_prefix(table)
        .map(|s| s.trim_start_matches('.').to_string())
        .unwrap_or_else(|| field.to_string())
}

/// One more value starts: an item of the array it is in, if any; the
/// array's field when that is one too many.
fn item(stack: &mut [Frame], limits: &Limits) -> Result<(), String> {
    if let Some(f) = stack.last_mut().filter(|f| f.array) {
        f.items += 1;
        if f.items > limits.items_of(&f.field) {
            return Err(f.field.clone());
        }
    }
    Ok(())
}

/// The 1-based line of byte `at` of `text`.
pub fn line_of(text: &str, at: usize) -> usize {
    let at = at.min(text.len());
    text.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Refuses a line-based `text` (a key script) with more than
/// `max_items` non-blank lines or a line over `max_string` bytes.
pub fn lines(text: &str, origin: &str, kind: Kind) -> Result<(), LimitError> {
    let limits = kind.limits();
    let over = |line: usize, over: Over, limit: usize| LimitError {
        path: origin.to_string(),
        line,
        field: "(top level)".into(),
        over,
        limit,
        what: kind.what(),
    };
    let mut items = 0usize;
    for (i, l) in text.lines().enumerate() {
        if l.len() > limits.max_string {
            return Err(over(i + 1, Over::String, limits.max_string));
        }
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        items += 1;
        if items > limits.max_items {
            return Err(over(i + 1, Over::Items, limits.max_items));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn events(text: &str) -> Result<(), LimitError> {
        toml(text, "e.toml", Kind::Events)
    }

    fn mission(text: &str) -> Result<(), LimitError> {
        toml(text, "m.toml", Kind::Mission)
    }

    fn list(key: &str, item: &str, n: usize) -> String {
        let mut s = format!("{key} = [");
        for _ in 0..n {
            s.push_str(item);
            s.push(',');
        }
        s.push_str("]\n");
        s
    }

    #[test]
    fn an_array_at_its_maximum_passes_and_one_more_is_refused() {
        assert_eq!(events(&list("forecast_h", "1.5", 1000)), Ok(()));
        let e = events(&list("forecast_h", "1.5", 1001)).expect_err("1001 items");
        assert_eq!(
            e.to_string(),
            "e.toml:1: forecast_h: more than 1000 items (an events file allows at most 1000 there)"
        );
        let e = events(&list("hazard", "{}", 5000)).expect_err("inline tables");
        assert_eq!((e.field.as_str(), e.over, e.limit), ("hazard", Over::Items, 1000));
        assert_eq!(mission(&list("x", "1", 10_000)), Ok(()));
        let e = mission(&format!("[planning]\n{}", list("levels_m", "1", 10_001))).expect_err("too many");
        assert_eq!((e.field.as_str(), e.line), ("planning.levels_m", 2));
    }

    #[test]
    fn array_tables_count_by_name() {
        let one = "[[hazard]]\nlat = 1.0\nlon = 2.0\n";
        assert_eq!(events(&one.repeat(1000)), Ok(()));
        let e = events(&one.repeat(1001)).expect_err("1001 hazards");
        assert_eq!((e.field.as_str(), e.line, e.over), ("hazard", 3001, Over::Items));
    }

    #[test]
    fn depth_strings_values_and_tokens_are_bounded() {
        let deep = format!("x = {}1{}\n", "[".repeat(9), "]".repeat(9));
        assert_eq!(mission(&deep).expect_err("deep").over, Over::Depth);
        let ok = format!("x = {}1{}\n", "[".repeat(7), "]".repeat(7));
        assert_eq!(mission(&ok), Ok(()));
        let inline = format!("x = {}1{}\n", "{a = ".repeat(9), "}".repeat(9));
        assert_eq!(mission(&inline).expect_err("deep tables").over, Over::Depth);
        let dotted = format!("{} = 1\n", ["a"; 9].join("."));
        assert_eq!(mission(&dotted).expect_err("deep keys").over, Over::Depth);
        let long = format!("name = \"{}\"\n", "a".repeat(70_000));
        let e = mission(&long).expect_err("long string");
        assert_eq!((e.field.as_str(), e.over), ("name", Over::String));
        // Many small arrays: each within its limit, the file over its values.
        let many: String = (0..20_000).map(|i| format!("k{i} = [1, 2, 3, 4, 5]\n")).collect();
        assert_eq!(mission(&many).expect_err("values").over, Over::Values);
        // Blank lines and comments cost tokens too.
        let blank = "#\n".repeat(600_000);
        assert_eq!(mission(&blank).expect_err("tokens").over, Over::Tokens);
    }

    #[test]
    fn floats_dates_and_strings_with_brackets_are_one_item() {
        let t = "a = [1.5, 1979-05-27 07:32:00Z, \"[,]\", 'x,y', [1, 2], {b = [3]}]\n";
        assert_eq!(toml(t, "c.toml", Kind::ConsoleConfig), Ok(()));
        // Six items at the top of `a`: a limit of five refuses it, six pass.
        static FIVE: [(&str, usize); 1] = [("a", 5)];
        static SIX: [(&str, usize); 1] = [("a", 6)];
        let mut l = Kind::Events.limits();
        l.fields = &FIVE;
        let e = toml_within(t, "c.toml", "test file", &l).expect_err("six items");
        assert_eq!((e.field.as_str(), e.limit), ("a", 5));
        l.fields = &SIX;
        assert_eq!(toml_within(t, "c.toml", "test file", &l), Ok(()));
    }

    #[test]
    fn a_syntax_error_does_not_lift_the_limits() {
        let t = format!("= ]]] {{ x\n{}", list("forecast_h", "1", 2000));
        assert!(events(&t).is_err());
    }

    #[test]
    fn key_script_lines_are_bounded() {
        assert_eq!(lines("n\n# c\n\nq\n", "k", Kind::KeyScript), Ok(()));
        let e = lines(&"x".repeat(5000), "k", Kind::KeyScript).expect_err("long line");
        assert_eq!(e.over, Over::String);
    }
}
