//! The layers' walls, kept by a test: inside each crate, imports go down the
//! layers only, and no modules import each other in a cycle (neither
//! top-level modules nor files within one).
//!
//! It reads `src/` as `../shared/tools/modcycles.py` does: every `use
//! crate::…`, `use super::…` and `use self::…` (braces expanded) and every
//! inline `crate::…` and `super::…` path, outside `#[cfg(test)]` items and
//! test files, resolved to the longest module it names. A failure names the
//! file, the line and the path that crosses the wall. Each crate of the
//! workspace is read with its own layers ([`CRATES`]); between crates the
//! compiler keeps the walls, and this test checks that each crate's
//! manifest names only the crates below it. `docs/architecture.md` draws
//! them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers of the core crate (`crates/core/src`), bottom to top: a
/// module may import its own layer (without a cycle) and the layers below
/// it, never one above.
/// Layers, bottom to top: each a name and its top-level modules.
type Layers = &'static [(&'static str, &'static [&'static str])];

const CORE: Layers = &[
    ("leaves", &["geo", "meteo", "files", "plain", "deadline"]),
    ("mission schema", &["mission"]),
    ("weather sources", &["weather"]),
    ("planning grid", &["grid"]),
    ("planner contract, 2D planners, smoothing", &["planner", "smooth"]),
    ("world", &["world"]),
    ("time-dependent graph (4D, 3D)", &["evolve"]),
    (
        "services",
        &[
            "route", "report", "export", "compare", "sweep", "shard", "journal", "flight", "engine",
        ],
    ),
];

/// The vehicle link (`crates/link/src`): one layer, no cycle.
const LINK: Layers = &[(
    "the vehicle link",
    &[
        "addr",
        "codec",
        "download",
        "items",
        "mission",
        "modes",
        "preflight",
        "signing",
        "task",
        "telemetry",
        "transfer",
    ],
)];

/// The console (`crates/console/src`).
const CONSOLE: Layers = &[
    ("console state", &["app"]),
    ("console views", &["ui"]),
    ("console runtime", &["tui"]),
    ("console lessons", &["lesson"]),
];

/// The binary's command line (`src`).
const BINARY: Layers = &[("command line", &["cli"])];

/// Each crate's sources with its layers, bottom crate first; a crate may
/// depend only on crates before it (the compiler keeps the rest).
const CRATES: &[(&str, &str, Layers)] = &[
    ("wxplan-core", "crates/core", CORE),
    ("wxplan-link", "crates/link", LINK),
    ("wxplan-console", "crates/console", CONSOLE),
    ("wxplan", ".", BINARY),
];

/// One import: where it is written and what it names.
#[derive(Debug, Clone)]
struct Import {
    file: String,
    line: usize,
    path: Vec<String>,
}

/// Source text with comments, strings and character literals blanked out
/// (newlines kept, so line numbers stay).
fn blank(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let keep = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(keep(b[i]));
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !ident_char(i.checked_sub(1).map(|j| b[j])) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            let close: String = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
            while j < b.len() && !b[j..].iter().take(close.len()).copied().eq(close.chars()) {
                j += 1;
            }
            j = (j + close.len()).min(b.len());
            b[i..j].iter().for_each(|&x| out.push(keep(x)));
            i = j;
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(keep(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' {
            // A character literal ('x', '\n', '\u{..}'), or a lifetime.
            if next == Some('\\') {
                let mut j = i + 2;
                while j < b.len() && b[j] != '\'' {
                    j += 1;
                }
                (i..=j.min(b.len() - 1)).for_each(|_| out.push(' '));
                i = j + 1;
            } else if b.get(i + 2) == Some(&'\'') {
                out.push_str("   ");
                i += 3;
            } else {
                out.push(c);
                i += 1;
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_char(c: Option<char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || c == '_')
}

/// Lines of `#[cfg(test)]` items blanked (a `mod x;` or a braced item).
fn strip_tests(src: &str) -> String {
    let lines: Vec<&str> = src.split('\n').collect();
    let mut out: Vec<String> = Vec::with_capacity(lines.len());
    let mut j = 0;
    while j < lines.len() {
        if lines[j].trim_start().starts_with("#[cfg(test)]") {
            let mut k = j + 1;
            while k < lines.len() && lines[k].trim_start().starts_with("#[") {
                k += 1;
            }
            if k < lines.len() && lines[k].trim_end().ends_with(';') {
                k += 1;
            } else {
                let (mut depth, mut started) = (0i64, false);
                while k < lines.len() {
                    let l = lines[k];
                    depth += l.matches('{').count() as i64 - l.matches('}').count() as i64;
                    started |= l.contains('{');
                    k += 1;
                    if started && depth <= 0 {
                        break;
                    }
                }
            }
            out.extend((j..k.min(lines.len())).map(|_| String::new()));
            j = k;
            continue;
        }
        out.push(lines[j].to_string());
        j += 1;
    }
    out.join("\n")
}

/// Expands a use tree (`a::{b, c::{d, self}}`) under `prefix`.
fn expand(tree: &str, prefix: &[String]) -> Vec<Vec<String>> {
    let tree = tree.trim();
    let (base, inner) = if let Some(open) = tree.find('{') {
        let close = tree.rfind('}').unwrap_or(tree.len());
        (tree[..open].trim_end_matches("::"), Some(&tree[open + 1..close]))
    } else {
        (tree, None)
    };
    let base = base.split(" as ").next().unwrap_or("");
    let mut pre: Vec<String> = prefix.to_vec();
    for seg in base.split("::").map(str::trim).filter(|s| !s.is_empty()) {
        if seg == "super" {
            pre.pop();
        } else {
            pre.push(seg.to_string());
        }
    }
    let Some(inner) = inner else {
        return vec![pre];
    };
    let (mut parts, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for ch in inner.chars() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        if ch == ',' && depth == 0 {
            parts.push(std::mem::take(&mut cur));
        } else {
            cur.push(ch);
        }
    }
    parts.push(cur);
    let mut out = Vec::new();
    for p in parts.iter().map(|p| p.trim()).filter(|p| !p.is_empty()) {
        if p == "self" {
            out.push(pre.clone());
        } else {
            out.extend(expand(p, &pre));
        }
    }
    out
}

/// The module path of a file under `src/` (`grid/vehicle.rs` is
/// `["grid", "vehicle"]`, `lib.rs` is `[]`).
fn module_of(rel: &str) -> Vec<String> {
    let rel = rel.trim_end_matches(".rs");
    let mut parts: Vec<String> = rel.split('/').map(String::from).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts == ["lib"] || parts == ["main"] {
        parts.clear();
    }
    parts
}

fn line_at(text: &str, byte: usize) -> usize {
    text[..byte].matches('\n').count() + 1
}

/// Every import of one file (module `me`), in order.
fn imports(file: &str, me: &[String], src: &str) -> Vec<Import> {
    let text = blank(&strip_tests(src));
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let word_at = |i: usize, w: &str| {
        text[i..].starts_with(w)
            && !ident_char(text[..i].chars().next_back())
            && !text[..i].ends_with("::")
            && !ident_char(text[i + w.len()..].chars().next())
    };
    let parent = |base: &[String], ups: usize| base[..base.len().saturating_sub(ups)].to_vec();
    let mut i = 0;
    let mut use_spans = Vec::new();
    while i < bytes.len() {
        if !text.is_char_boundary(i) {
            i += 1;
            continue;
        }
        if word_at(i, "use") {
            let start = i;
            let end = text[i..].find(';').map_or(text.len(), |e| i + e);
            let body: String = text[i + 3..end].split_whitespace().collect::<Vec<_>>().join(" ");
            let body = body.replace(":: ", "::").replace(" ::", "::");
            let (base, mut rest) = if let Some(r) = body.strip_prefix("crate::") {
                (Vec::new(), r.to_string())
            } else if let Some(r) = body.strip_prefix("super::") {
                (parent(me, 1), r.to_string())
            } else if let Some(r) = body.strip_prefix("self::") {
                (me.to_vec(), r.to_string())
            } else {
                i = end.max(i + 1);
                continue;
            };
            let mut base = base;
            while let Some(r) = rest.strip_prefix("super::") {
                base = parent(&base, 1);
                rest = r.to_string();
            }
            let line = line_at(&text, start);
            for path in expand(&rest, &base) {
                out.push(Import {
                    file: file.to_string(),
                    line,
                    path,
                });
            }
            use_spans.push((start, end));
            i = end.max(i + 1);
            continue;
        }
        i += 1;
    }
    let in_use = |p: usize| use_spans.iter().any(|&(a, b)| (a..b).contains(&p));
    // Inline paths: crate::a::b and super::(super::)*a::b.
    let path_after = |from: usize| -> Vec<String> {
        let tail = &text[from..];
        let end = tail
            .char_indices()
            .find(|&(k, ch)| {
                !(ch.is_alphanumeric() || ch == '_' || ch == ':')
                    || (ch == ':' && !tail[k..].starts_with("::") && !tail[..k].ends_with(':'))
            })
            .map_or(tail.len(), |(k, _)| k);
        tail[..end]
            .split("::")
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect()
    };
    for (k, _) in text.match_indices("crate::") {
        if in_use(k) || ident_char(text[..k].chars().next_back()) || text[..k].ends_with("::") {
            continue;
        }
        out.push(Import {
            file: file.to_string(),
            line: line_at(&text, k),
            path: path_after(k + "crate::".len()),
        });
    }
    for (k, _) in text.match_indices("super::") {
        if in_use(k) || ident_char(text[..k].chars().next_back()) || text[..k].ends_with("::") {
            continue;
        }
        let mut ups = 0;
        let mut j = k;
        while text[j..].starts_with("super::") {
            ups += 1;
            j += "super::".len();
        }
        let mut path = parent(me, ups);
        path.extend(path_after(j));
        out.push(Import {
            file: file.to_string(),
            line: line_at(&text, k),
            path,
        });
    }
    out
}

/// What the walls say about a tree of sources (`(path under src, text)`):
/// one line per import that goes up a layer, per module that has no layer,
/// and per edge of each cycle (top-level modules, then files).
fn check(files: &[(String, String)], layers: &[(&str, &[&str])]) -> Vec<String> {
    let rank = |m: &str| layers.iter().position(|(_, ms)| ms.contains(&m));
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(f, _)| module_of(f)).collect();
    let resolve = |p: &[String]| {
        (1..=p.len())
            .rev()
            .map(|n| p[..n].to_vec())
            .find(|m| modules.contains(m))
    };
    let mut problems = Vec::new();
    // (from, to) -> the first import that makes the edge.
    let mut top: BTreeMap<(String, String), Import> = BTreeMap::new();
    let mut by_file: BTreeMap<(Vec<String>, Vec<String>), Import> = BTreeMap::new();
    // (file, line, module) of each upward import said, so a line that
    // names one module twice is said once.
    let mut said: BTreeSet<(String, usize, String)> = BTreeSet::new();
    for (f, src) in files {
        let name = f.rsplit('/').next().unwrap_or(f);
        if name == "tests.rs" || f.starts_with("tests/") || f.contains("/tests/") {
            continue;
        }
        let me = module_of(f);
        if let Some(m) = me.first()
            && rank(m).is_none()
        {
            problems.push(format!(
                "src/{f}: module `{m}` has no layer: add it to its crate's layers (tests/layers.rs) and to docs/architecture.md"
            ));
        }
        for imp in imports(f, &me, src) {
            let Some(to) = resolve(&imp.path) else { continue };
            if to == me {
                continue;
            }
            by_file.entry((me.clone(), to.clone())).or_insert_with(|| imp.clone());
            let (Some(a), Some(b)) = (me.first(), to.first()) else {
                continue;
            };
            if a == b {
                continue;
            }
            if let (Some(ra), Some(rb)) = (rank(a), rank(b))
                && rb > ra
                && said.insert((imp.file.clone(), imp.line, b.clone()))
            {
                problems.push(format!(
                    "src/{}:{}: `{}` goes up from `{a}` ({}) to `{b}` ({})",
                    imp.file,
                    imp.line,
                    imp.path.join("::"),
                    layers[ra].0,
                    layers[rb].0
                ));
            }
            top.entry((a.clone(), b.clone())).or_insert(imp);
        }
    }
    let top_graph: BTreeMap<String, BTreeSet<String>> = top.keys().fold(BTreeMap::new(), |mut g, (a, b)| {
        g.entry(a.clone()).or_default().insert(b.clone());
        g
    });
    for comp in cycles(&top_graph) {
        for ((a, b), imp) in &top {
            if comp.contains(a) && comp.contains(b) {
                problems.push(format!(
                    "src/{}:{}: `{}` closes a cycle between modules {}",
                    imp.file,
                    imp.line,
                    imp.path.join("::"),
                    comp.iter().cloned().collect::<Vec<_>>().join(", ")
                ));
            }
        }
    }
    let file_graph: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> =
        by_file.keys().fold(BTreeMap::new(), |mut g, (a, b)| {
            g.entry(a.clone()).or_default().insert(b.clone());
            g
        });
    for comp in cycles(&file_graph) {
        let names: Vec<String> = comp.iter().map(|m| m.join("::")).collect();
        for ((a, b), imp) in &by_file {
            if comp.contains(a) && comp.contains(b) {
                problems.push(format!(
                    "src/{}:{}: `{}` closes a cycle between files {}",
                    imp.file,
                    imp.line,
                    imp.path.join("::"),
                    names.join(", ")
                ));
            }
        }
    }
    problems
}

/// The strongly connected components of more than one node (Tarjan).
fn cycles<T: Ord + Clone>(g: &BTreeMap<T, BTreeSet<T>>) -> Vec<BTreeSet<T>> {
    struct St<T> {
        index: BTreeMap<T, usize>,
        low: BTreeMap<T, usize>,
        stack: Vec<T>,
        on: BTreeSet<T>,
        next: usize,
        out: Vec<BTreeSet<T>>,
    }
    fn visit<T: Ord + Clone>(n: &T, g: &BTreeMap<T, BTreeSet<T>>, s: &mut St<T>) {
        s.index.insert(n.clone(), s.next);
        s.low.insert(n.clone(), s.next);
        s.next += 1;
        s.stack.push(n.clone());
        s.on.insert(n.clone());
        for m in g.get(n).into_iter().flatten() {
            if !s.index.contains_key(m) {
                visit(m, g, s);
                let l = s.low[n].min(s.low[m]);
                s.low.insert(n.clone(), l);
            } else if s.on.contains(m) {
                let l = s.low[n].min(s.index[m]);
                s.low.insert(n.clone(), l);
            }
        }
        if s.low[n] == s.index[n] {
            let mut comp = BTreeSet::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(&w);
                let done = &w == n;
                comp.insert(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                s.out.push(comp);
            }
        }
    }
    let mut s = St {
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for n in g.keys() {
        if !s.index.contains_key(n) {
            visit(n, g, &mut s);
        }
    }
    s.out
}

/// Every `.rs` file under `dir`, as (path relative to `dir`, text).
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(dir).map(|r| r.to_string_lossy().replace('\\', "/"));
                let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                out.push((rel.unwrap_or_default(), text));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn imports_go_down_the_layers_and_close_no_cycle() {
    let top = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut problems = Vec::new();
    for (name, dir, layers) in CRATES {
        let src = top.join(dir).join("src");
        let files = sources(&src);
        assert!(
            files.len() >= 2,
            "{name}: read only {} files from {}",
            files.len(),
            src.display()
        );
        problems.extend(check(&files, layers).into_iter().map(|p| format!("{dir}/{p}")));
    }
    assert!(
        problems.is_empty(),
        "the layers' walls are crossed:\n{}",
        problems.join("\n")
    );
}

/// The `wxplan-*` crates a manifest's `[dependencies]` name.
fn crate_deps(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]" || line.ends_with(".dependencies]");
            continue;
        }
        if in_deps && let Some(name) = line.split(['.', ' ', '=']).next().filter(|n| n.starts_with("wxplan-")) {
            out.push(name.to_string());
        }
    }
    out
}

#[test]
fn each_crate_depends_only_on_the_crates_below_it() {
    let top = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (k, (name, dir, _)) in CRATES.iter().enumerate() {
        let path = top.join(dir).join("Cargo.toml");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let below: Vec<&str> = CRATES[..k].iter().map(|c| c.0).collect();
        let deps = crate_deps(&text);
        assert!(
            k == 0 || !deps.is_empty(),
            "{name}: no wxplan crate found in {}",
            path.display()
        );
        for dep in deps {
            assert!(
                below.contains(&dep.as_str()),
                "{name} depends on {dep}, which is not below it ({below:?})"
            );
        }
    }
    let sample = "[dependencies]\nwxplan-core.workspace = true\nserde = \"1\"\n[dev-dependencies]\nwxplan-x = 1\n";
    assert_eq!(crate_deps(sample), ["wxplan-core"]);
}

fn tree(files: &[(&str, &str)]) -> Vec<(String, String)> {
    files.iter().map(|(f, t)| (f.to_string(), t.to_string())).collect()
}

#[test]
fn an_upward_import_is_named_with_its_line() {
    let files = tree(&[
        ("lib.rs", "pub mod geo;\npub mod grid;\n"),
        ("geo/mod.rs", "//! leaf\n\nuse crate::grid::PlanningGrid;\n"),
        ("grid.rs", "use crate::geo::haversine_km;\n"),
    ]);
    let p = check(&files, CORE);
    assert!(
        p.iter()
            .any(|l| l.starts_with("src/geo/mod.rs:3: `grid::PlanningGrid` goes up from `geo` (leaves) to `grid`")),
        "{p:#?}"
    );
}

#[test]
fn inline_paths_braces_and_super_count_and_tests_and_comments_do_not() {
    let files = tree(&[
        ("lib.rs", ""),
        ("grid.rs", "pub mod vehicle;\n"),
        (
            "grid/vehicle.rs",
            "use super::{Cell, super::planner::{self, Found}};\n\
             // use crate::flight::Args;\n\
             const S: &str = \"crate::flight::x\";\n\
             fn f() { let c = '\"'; crate::world::open(); }\n\
             #[cfg(test)]\nmod tests {\n    use crate::evolve::Runtime;\n}\n",
        ),
        ("planner/mod.rs", ""),
        ("world.rs", ""),
        ("flight/mod.rs", ""),
        ("evolve/mod.rs", ""),
    ]);
    let p = check(&files, CORE);
    let up: Vec<&String> = p.iter().filter(|l| l.contains("goes up")).collect();
    assert_eq!(up.len(), 2, "{p:#?}");
    assert!(
        up[0].starts_with("src/grid/vehicle.rs:1: `planner` goes up from `grid`"),
        "{p:#?}"
    );
    assert!(
        up.iter().any(|l| l.starts_with("src/grid/vehicle.rs:4: `world::open`")),
        "{p:#?}"
    );
    assert!(
        !p.iter().any(|l| l.contains("flight") || l.contains("evolve")),
        "{p:#?}"
    );
}

#[test]
fn a_cycle_within_one_layer_is_named_edge_by_edge() {
    let files = tree(&[
        ("lib.rs", ""),
        ("export/mod.rs", "use crate::report::Setup;\n"),
        ("report.rs", "\n\nfn f() -> crate::export::Plan { todo!() }\n"),
        ("ui/mod.rs", "pub mod link;\npub mod map;\n"),
        ("ui/link.rs", "use super::map::MapGeom;\n"),
        ("ui/map.rs", "use super::link::glyphs;\n"),
    ]);
    let p = check(&files, CORE);
    assert!(
        p.iter()
            .any(|l| l == "src/report.rs:3: `export::Plan` closes a cycle between modules export, report"),
        "{p:#?}"
    );
    assert!(
        p.iter()
            .any(|l| l == "src/ui/map.rs:1: `ui::link::glyphs` closes a cycle between files ui::link, ui::map"),
        "{p:#?}"
    );
    let unknown = check(&tree(&[("gadgets.rs", "")]), CORE);
    assert!(
        unknown.iter().any(|l| l.contains("module `gadgets` has no layer")),
        "{unknown:#?}"
    );
}
