use std::path::Path;

use super::*;

const MIN: &str = r#"
title = "t"
mission = "m.toml"
[[step]]
name = "one"
text = "hello"
layer = "soil"
cursor = [3, 4]
do = ["toggle_optimum", "wait-iter 5", "x"]
[[step.claim]]
kind = "soil-falls"
cell = [3, 4]
[[step.claim]]
kind = "jet"
min_ms = 20
"#;

#[test]
fn a_lesson_parses_with_its_defaults() {
    let l = Lesson::parse(MIN, "l.toml", Path::new("lessons")).expect("valid");
    assert_eq!(l.mission, Path::new("lessons/m.toml"));
    assert_eq!((l.seed, l.size, l.rate), (1, DEFAULT_SIZE, DEFAULT_RATE));
    let s = &l.steps[0];
    assert_eq!((s.layer, s.cursor), (Some(Layer::Soil), Some((3, 4))));
    assert_eq!(
        s.actions,
        vec![
            Do::Command(crate::app::Command::ToggleOptimum),
            Do::Script(crate::tui::script::Item::WaitIter(5)),
            Do::Script(crate::tui::script::Item::Key(crate::app::keys::Key::char('x'))),
        ]
    );
    assert_eq!(
        s.claims,
        vec![Claim::SoilFalls { cell: [3, 4] }, Claim::Jet { min_ms: 20.0 }]
    );
}

#[test]
fn errors_name_the_file_the_field_and_what_was_expected() {
    for (text, want) in [
        (
            MIN.replace("\"soil\"", "\"mud\""),
            "l.toml: step[1] (one).layer: expected risk, icing",
        ),
        (
            MIN.replace("min_ms = 20", "min_ms = -1"),
            "l.toml: step[1] (one).claim: jet: expected min_ms above 0",
        ),
        (
            MIN.replace("\"x\"]", "\"nokey\"]"),
            "l.toml: step[1] (one).do: expected a command name",
        ),
        (MIN.replace("kind = \"jet\"", "kind = \"rainbow\""), "l.toml:"),
        (
            MIN.replace("title = \"t\"", "title = \"t\"\nrate = 0"),
            "l.toml: rate: expected iterations a second above 0",
        ),
        (
            MIN.replace("title = \"t\"", "title = \"t\"\nsize = \"big\""),
            "l.toml: size: expected a size WxH",
        ),
        (
            "title = \"t\"\nmission = \"m\"\n".to_string(),
            "l.toml: step: expected at least one [[step]]",
        ),
    ] {
        let e = Lesson::parse(&text, "l.toml", Path::new("."))
            .expect_err(want)
            .to_string();
        assert!(e.starts_with(want), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn a_lesson_is_bounded_before_it_is_parsed() {
    let mut text = String::from("title = \"t\"\nmission = \"m\"\n");
    for i in 0..201 {
        text.push_str(&format!("[[step]]\nname = \"s{i}\"\ntext = \"\"\n"));
    }
    let e = Lesson::parse(&text, "l.toml", Path::new("."))
        .expect_err("too many steps")
        .to_string();
    assert!(e.contains("step"), "{e}");
}
