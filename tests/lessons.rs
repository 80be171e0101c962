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

/// The lesson pane: the step's text, a line per claim (waiting for the
/// step's iteration, then its verdict) and the keys, drawn from the state.
#[test]
fn the_lesson_pane_shows_the_step_and_whether_its_claim_held() {
    use ratatui::buffer::Buffer;
    use ratatui::layout::Rect;
    use wxplan::lesson::claim::Before;
    use wxplan::lesson::pane::{Progress, draw_pane};
    let lesson = Lesson::load(&root().join("lessons/classroom.toml")).unwrap_or_else(|e| panic!("{e}"));
    let theme = wxplan::ui::Theme::named(false, wxplan::ui::theme::ThemeName::Mono);
    let config = wxplan::app::config::Config::default();
    let mut rt = check::console(&lesson, config, theme, true).unwrap_or_else(|e| panic!("{e}"));
    assert!(rt.settle());
    let step = &lesson.steps[1];
    let before = Before::of(&rt.app);
    // Entered as on the terminal: the state, not the iteration.
    let mut screens = String::new();
    check::reach(&mut rt, &step_without_iteration(step), true, &mut screens).expect("reached");
    let p = Progress {
        step: 1,
        before,
        problem: None,
        acted: false,
    };
    let area = Rect::new(0, 0, 100, 12);
    let text = |rt: &wxplan::tui::Runtime| {
        let mut buf = Buffer::empty(area);
        draw_pane(&lesson, &p, rt, area, &mut buf);
        wxplan::ui::buffer_text(&buf)
    };
    let waiting = text(&rt);
    assert!(waiting.contains("step 2 of 6: the soil erodes"), "{waiting}");
    assert!(waiting.contains("IIWD sends drops from the start"), "{waiting}");
    assert!(
        waiting.contains("... the soil at r2 c12 falls: at iteration 5 (now 0)"),
        "{waiting}"
    );
    assert!(waiting.contains("n next step, N previous"), "{waiting}");
    // The run gets there: the verdict.
    let (_, problem) = wxplan::tui::script::run_item(&mut rt, &wxplan::tui::script::Item::WaitIter(5));
    assert!(problem.is_none(), "{problem:?}");
    let held = text(&rt);
    assert!(
        held.contains("held: the soil at r2 c12 falls: the soil out of r2 c12 went"),
        "{held}"
    );
    rt.shutdown();
}

/// On the terminal a step begins when the teacher presses `n`, wherever
/// the run is: a step entered after the soil has already fallen still says
/// the soil fell (against the soil the run started from). Before, the
/// claim compared with the step's start and said "does not hold".
#[test]
fn soil_falls_holds_when_the_step_begins_late_in_the_run() {
    use wxplan::lesson::claim::{Before, Claim};
    let lesson = Lesson::load(&root().join("lessons/classroom.toml")).unwrap_or_else(|e| panic!("{e}"));
    let theme = wxplan::ui::Theme::named(false, wxplan::ui::theme::ThemeName::Mono);
    let config = wxplan::app::config::Config::default();
    let mut rt = check::console(&lesson, config, theme, true).unwrap_or_else(|e| panic!("{e}"));
    assert!(rt.settle());
    let mut screens = String::new();
    check::reach(&mut rt, &step_without_iteration(&lesson.steps[1]), true, &mut screens).expect("reached");
    let (_, problem) = wxplan::tui::script::run_item(&mut rt, &wxplan::tui::script::Item::WaitIter(20));
    assert!(problem.is_none(), "{problem:?}");
    // The step begins now, late.
    let before = Before::of(&rt.app);
    let (_, problem) = wxplan::tui::script::run_item(&mut rt, &wxplan::tui::script::Item::WaitIter(21));
    assert!(problem.is_none(), "{problem:?}");
    let v = Claim::SoilFalls { cell: [2, 12] }.check(&rt.app, &before);
    assert!(v.held, "{}", v.text);
    assert!(
        v.text.starts_with("the soil out of r2 c12 went 1000.000 -> "),
        "{}",
        v.text
    );
    rt.shutdown();
}

fn step_without_iteration(s: &wxplan::lesson::Step) -> wxplan::lesson::Step {
    let mut s = s.clone();
    s.iteration = None;
    s
}

/// On the terminal `n` / `N` are the lesson's (next, previous step), not
/// the console's one iteration: the runtime hands them over, and the other
/// keys still reach the console.
#[test]
fn a_lesson_takes_n_and_shift_n_from_the_console() {
    use wxplan::app::keys::Key;
    let lesson = Lesson::load(&root().join("lessons/classroom.toml")).unwrap_or_else(|e| panic!("{e}"));
    let theme = wxplan::ui::Theme::named(false, wxplan::ui::theme::ThemeName::Mono);
    let mut rt =
        check::console(&lesson, wxplan::app::config::Config::default(), theme, true).unwrap_or_else(|e| panic!("{e}"));
    assert!(rt.settle());
    rt.divert = vec![Key::char('n'), Key::char('N')];
    let layer = rt.app.layer;
    rt.key(Key::char(' '));
    assert!(rt.app.paused, "space still pauses");
    rt.key(Key::char('n'));
    rt.key(Key::char('N'));
    assert!(rt.settle());
    assert_eq!(rt.diverted, vec![Key::char('n'), Key::char('N')]);
    assert_eq!(rt.app.run.iteration, 0, "n did not step the paused run");
    assert_eq!(rt.app.layer, layer);
    rt.shutdown();
}

/// Each claim can fail: on the classroom at iteration 20 the drops take
/// far more than one path, the wind is far from a jet, r10 c0 (the start)
/// is clear, and no flight steers by the field. Each failure names its step.
#[test]
fn claims_that_do_not_hold_fail_with_their_facts() {
    let mission = root().join("missions/classroom.toml").display().to_string();
    for (claim, want) in [
        (
            "kind = \"converges\"\nmax_paths = 1",
            "the drops take at most 1 distinct paths",
        ),
        ("kind = \"jet\"\nmin_ms = 50", "the strongest wind on the path is"),
        ("kind = \"blocked\"\ncell = [10, 0]", "r10 c0 may be flown through"),
        ("kind = \"steers-by-field\"", "no flight"),
        ("kind = \"path-changes\"", "0 of the path's"),
    ] {
        let text = format!(
            "title = \"t\"\nmission = {mission:?}\n[[step]]\nname = \"one\"\ntext = \"\"\niteration = 20\n\
             [[step]]\nname = \"two\"\ntext = \"\"\niteration = 20\n[[step.claim]]\n{claim}\n"
        );
        let lesson = Lesson::parse(&text, "f.toml", root()).unwrap_or_else(|e| panic!("{e}"));
        let (out, r) = run_check(&lesson, "f.toml");
        let e = r.expect_err(claim).to_string();
        assert!(e.starts_with("f.toml: step 2 (two): the claim `"), "{e}");
        assert!(e.contains(want), "{claim}: {e}\n{out}");
    }
}
