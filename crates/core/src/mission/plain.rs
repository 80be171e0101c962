//! Parser messages in plain words: the dotted field at an offset, what a
//! field expects and what it got, without serde's or toml's type names.

/// The dotted name of the key whose value (or name) is at `offset`: the
/// table header above it and the key on its line (`route.altitude_m`;
/// `hazard[2].lat` in the second `[[hazard]]`).
pub(super) fn field_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let here = &text[line_start..line_end];
    let header_of = |l: &str| -> Option<String> {
        let t = l.trim();
        let inner = t
            .strip_prefix("[[")
            .and_then(|r| r.split("]]").next())
            .map(|n| (n, true));
        let inner = inner.or_else(|| {
            t.strip_prefix('[')
                .and_then(|r| r.split(']').next())
                .map(|n| (n, false))
        });
        inner.map(|(n, array)| {
            let n = n.trim().replace(['"', ' '], "");
            if array {
                let count = text[..line_start]
                    .lines()
                    .filter(|x| {
                        x.trim()
                            .strip_prefix("[[")
                            .is_some_and(|r| r.trim_start().starts_with(&n))
                    })
                    .count();
                format!("{n}[{}]", count.max(1))
            } else {
                n
            }
        })
    };
    if here.trim_start().starts_with('[') {
        return header_of(here);
    }
    let key = here
        .split('=')
        .next()
        .filter(|_| here.contains('='))
        .map(|k| k.trim().replace(['"', ' '], ""));
    let header = text[..line_start]
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('['))
        .and_then(header_of);
    match (header, key) {
        (Some(h), Some(k)) if !k.is_empty() => Some(format!("{h}.{k}")),
        (None, Some(k)) if !k.is_empty() => Some(k),
        (h, _) => h,
    }
}

/// The accepted names of the fields that take one of a few names.
const NAMED_VALUES: [(&str, &str); 9] = [
    ("source", "\"synthetic\" or \"grib\""),
    ("global_update", "\"paper\" or \"shah2009\""),
    ("selection", "\"inverse\" or \"literal\""),
    ("goal", "\"path\", \"great-circle\" or \"none\""),
    ("preset", "\"paper\" or \"wxplan\""),
    ("prune", "\"exact\", \"great-circle\" or \"none\""),
    ("wind_model", "\"paper\" or \"triangle\""),
    ("risk_reading", "\"fraction\" or \"literal\""),
    ("deposit", "\"iteration-best\" or \"best-so-far\""),
];

/// A parser message in plain words: what was expected, what was found.
pub(super) fn plain_toml_message(raw: &str, field: Option<&str>, key: Option<&str>) -> String {
    let last = field.map(|f| f.rsplit('.').next().unwrap_or(f)).unwrap_or("");
    let named = NAMED_VALUES.iter().find(|(k, _)| *k == last).map(|&(_, v)| v);
    if raw == "wanted string or table" || raw.starts_with("data did not match any variant of untagged enum") {
        return match named {
            Some(v) => format!("expected {v} (a name in quotes)"),
            None => "expected a value of another kind (see the README's mission keys)".into(),
        };
    }
    if raw.starts_with("duplicate key") {
        let k = key.map(crate::plain::escape).unwrap_or_default();
        return format!("the key `{k}` is given twice; each key may appear once in a table");
    }
    for prefix in ["invalid type: ", "invalid value: "] {
        if let Some(rest) = raw.strip_prefix(prefix)
            && let Some((got, want)) = rest.rsplit_once(", expected ")
        {
            return format!("expected {}, got {}", plain_expected(want, named), plain_found(got));
        }
    }
    crate::plain::escape(raw)
}

pub(super) fn plain_expected(want: &str, named: Option<&str>) -> String {
    match want {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" | "u16" => "a whole number, 0 or more".into(),
        "u8" => "a whole number in 0..255".into(),
        "i64" | "i32" => "a whole number".into(),
        "a boolean" | "bool" => "true or false".into(),
        "a string" | "string" => "text in quotes".into(),
        "a sequence" => "an array [..]".into(),
        w if w.starts_with("struct ") || w == "a map" => "a table".into(),
        w if w.starts_with("enum ") || w.starts_with("variant ") => match named {
            Some(v) => format!("{v} (a name in quotes)"),
            None => "a name in quotes".into(),
        },
        w => crate::plain::escape(w),
    }
}

pub(super) fn plain_found(got: &str) -> String {
    let inner = |g: &str| g.trim_matches('`').to_string();
    if let Some(v) = got.strip_prefix("integer ") {
        return inner(v);
    }
    if let Some(v) = got.strip_prefix("floating point ") {
        return inner(v);
    }
    if let Some(v) = got.strip_prefix("boolean ") {
        return inner(v);
    }
    if let Some(v) = got.strip_prefix("string ") {
        let v: String = v.chars().take(40).collect();
        return format!("the text {}", crate::plain::escape(&v));
    }
    match got {
        "map" => "a table".into(),
        "sequence" => "an array".into(),
        g => crate::plain::escape(g),
    }
}

pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}
