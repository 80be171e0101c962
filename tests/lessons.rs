//! Lessons (lessons/*.toml): every shipped lesson's claims hold under
//! `--check`; a claim made false on purpose fails naming its step; and
//! docs/classroom.md quotes the classroom lesson's `--check` output as it
//! is (`LESSON_DOC_UPDATE=1 cargo test --test lessons` rewrites the quoted
//! blocks after a change that moves them, for review in the diff).

use std::path::{Path, PathBuf};
use std::process::Command;

use wxplan::lesson::{Lesson, check};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn shipped() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("lessons"))
        .expect("lessons/")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

fn run_check(lesson: &Lesson, origin: &str) -> (String, anyhow::Result<()>) {
    let mut out = String::new();
    let r = check::check(lesson, origin, check::DEFAULT_TIMEOUT, &mut out);
    (out, r)
}

#[test]
fn every_shipped_lesson_passes_its_check() {
    let files = shipped();
    assert!(files.len() >= 4, "{files:?}");
    for f in &files {
        let lesson = Lesson::load(f).unwrap_or_else(|e| panic!("{e}"));
        let (out, r) = run_check(&lesson, &f.display().to_string());
        assert!(r.is_ok(), "{}: {:?}\n{out}", f.display(), r.err());
        // Every claim printed, every one held.
        let claims: usize = lesson.steps.iter().map(|s| s.claims.len()).sum();
        assert_eq!(out.matches("\n  held: ").count(), claims, "{out}");
        assert!(!out.contains("DID NOT HOLD"), "{out}");
    }
}

#[test]
fn the_check_is_the_same_on_every_run() {
    let f = root().join("lessons/classroom.toml");
    let lesson = Lesson::load(&f).unwrap_or_else(|e| panic!("{e}"));
    let (a, _) = run_check(&lesson, "classroom");
    let (b, _) = run_check(&lesson, "classroom");
    assert_eq!(a, b);
}

/// The classroom lesson with step 5's "avoids r2 c12" turned into "passes
/// r2 c12": the replan goes round the hazard, so the claim is false.
fn falsified() -> String {
    let text = std::fs::read_to_string(root().join("lessons/classroom.toml")).expect("the classroom lesson");
    let at = text.find("name = \"a hazard on the path\"").expect("step 5");
    let (head, tail) = text.split_at(at);
    let tail = tail.replacen("kind = \"avoids\"", "kind = \"passes\"", 1);
    assert_ne!(tail, text[at..], "the claim to falsify is there");
    format!("{head}{tail}")
}

#[test]
fn a_false_claim_fails_naming_its_step() {
    let lesson = Lesson::parse(&falsified(), "false.toml", &root().join("lessons")).unwrap_or_else(|e| panic!("{e}"));
    let (out, r) = run_check(&lesson, "false.toml");
    let e = r.expect_err("a false claim").to_string();
    assert_eq!(
        e,
        "false.toml: step 5 (a hazard on the path): the claim `the best path passes r2 c12` did not hold: \
         the best path does not pass r2 c12"
    );
    assert!(out.contains("  DID NOT HOLD: the best path passes r2 c12"), "{out}");
    // The steps after it still ran and printed.
    assert!(out.contains("step 6 (the aircraft flies)"), "{out}");
}

#[test]
fn the_command_exits_non_zero_naming_the_step() {
    let dir = std::env::temp_dir().join(format!("wxplan-lesson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let file = dir.join("false.toml");
    let text = falsified().replace(
        "mission = \"../missions/classroom.toml\"",
        &format!(
            "mission = {:?}",
            root().join("missions/classroom.toml").display().to_string()
        ),
    );
    std::fs::write(&file, text).expect("written");
    let out = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["lesson", "--check"])
        .arg(&file)
        .output()
        .expect("wxplan runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(": step 5 (a hazard on the path): the claim"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // And the shipped lesson passes, printing what the test above reads.
    let ok = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .args(["lesson", "--check"])
        .arg(root().join("lessons/classroom.toml"))
        .output()
        .expect("wxplan runs");
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    assert!(String::from_utf8_lossy(&ok.stdout).starts_with("lesson: How water drops find a path\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The check's output cut into its header and one section per step.
fn sections(out: &str) -> Vec<String> {
    let mut v: Vec<String> = vec![String::new()];
    for line in out.lines() {
        if line.starts_with("step ") && line.ends_with(')') {
            v.push(String::new());
        }
        let cur = v.last_mut().expect("a section");
        cur.push_str(line);
        cur.push('\n');
    }
    v.into_iter().map(|s| s.trim_end().to_string() + "\n").collect()
}

/// The doc's ```check blocks, with their byte ranges.
fn check_blocks(doc: &str) -> Vec<(usize, usize)> {
    let mut v = Vec::new();
    let mut from = 0;
    while let Some(i) = doc[from..].find("```check\n") {
        let start = from + i + "```check\n".len();
        let end = start + doc[start..].find("```\n").expect("a closed block");
        v.push((start, end));
        from = end + 4;
    }
    v
}

#[test]
fn docs_classroom_is_the_classroom_lesson_and_its_check_output() {
    let lesson = Lesson::load(&root().join("lessons/classroom.toml")).unwrap_or_else(|e| panic!("{e}"));
    let (out, r) = run_check(&lesson, "lessons/classroom.toml");
    assert!(r.is_ok(), "{r:?}");
    let want = sections(&out);
    let path = root().join("docs/classroom.md");
    let doc = std::fs::read_to_string(&path).expect("docs/classroom.md");
    let blocks = check_blocks(&doc);
    if std::env::var_os("LESSON_DOC_UPDATE").is_some() && blocks.len() == want.len() {
        let mut new = String::new();
        let mut at = 0;
        for ((s, e), w) in blocks.iter().zip(&want) {
            new.push_str(&doc[at..*s]);
            new.push_str(w);
            at = *e;
        }
        new.push_str(&doc[at..]);
        std::fs::write(&path, new).expect("docs/classroom.md written");
        return;
    }
    assert_eq!(
        blocks.len(),
        want.len(),
        "docs/classroom.md quotes the header and each of the {} steps",
        lesson.steps.len()
    );
    for (i, ((s, e), w)) in blocks.iter().zip(&want).enumerate() {
        assert_eq!(
            &doc[*s..*e],
            w.as_str(),
            "block {i} of docs/classroom.md differs from --check"
        );
    }
    // The doc's prose is the lesson's: every step's text, as the pane shows it.
    let prose = doc.split_whitespace().collect::<Vec<_>>().join(" ");
    for s in &lesson.steps {
        let text = s.text.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            prose.contains(&text),
            "step `{}`'s text is not in docs/classroom.md",
            s.name
        );
    }
}
