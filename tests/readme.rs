//! The README documents what the code does: its key list is the binding
//! table's, and its set-up command opens the console.

use std::path::Path;

use wxplan::app::Keymap;
use wxplan::app::bindings::markdown_keys;

const BEGIN: &str = "<!-- keys: generated from crates/console/src/app/bindings.rs (tests/readme.rs checks it) -->";
const END: &str = "<!-- /keys -->";

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).expect("README.md")
}

#[test]
fn the_readme_key_list_is_the_binding_table() {
    let text = readme();
    let want = markdown_keys(&Keymap::default());
    let (Some(b), Some(e)) = (text.find(BEGIN), text.find(END)) else {
        panic!("README.md has no key list between {BEGIN} and {END}; it should read:\n{want}");
    };
    let got = text[b + BEGIN.len()..e].trim();
    assert_eq!(
        got,
        want.trim(),
        "README.md's key list has drifted from the binding table; replace it with:\n{want}"
    );
    // Every command and every key of the table is in it.
    let km = Keymap::default();
    for binding in km.bindings() {
        assert!(got.contains(binding.description), "{}", binding.command.name());
        for k in &binding.keys {
            assert!(got.contains(&format!("`{k}`")), "`{k}` of {}", binding.command.name());
        }
    }
}

#[test]
fn the_readme_sets_up_with_the_console_and_tests_with_cargo_test() {
    let text = readme();
    let setup = text.split("## Set-up").nth(1).expect("a Set-up section");
    let block = setup.split("```").nth(1).expect("a code block");
    let commands: Vec<&str> = block
        .lines()
        .skip(1)
        .map(|l| l.split('#').next().unwrap_or_default().trim())
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(commands.first(), Some(&"cargo run --release"), "{block}");
    // .ci/run runs the README's test command.
    assert!(commands.contains(&"cargo test"), "{block}");
    assert!(text.contains("## Console"));
}
