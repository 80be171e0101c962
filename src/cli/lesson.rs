//! `wxplan lesson FILE`: a lesson on the console, or `--check`, every step
//! headless with its claims checked.

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;

use crate::lesson::{Lesson, check};
use crate::tui::parse_timeout;

#[derive(Debug, Clone, Args)]
pub struct LessonArgs {
    /// The lesson file (TOML): steps of state, text and claims.
    pub file: PathBuf,
    /// Run every step headless and check its claims; exit 1 naming the
    /// first step whose claim did not hold.
    #[arg(long)]
    pub check: bool,
    /// Iterations a second when watched [default: the lesson's rate, else 2].
    #[arg(long, value_name = "N", conflicts_with = "check")]
    pub rate: Option<f64>,
    /// Longest --check may run, in seconds [default: 600].
    #[arg(long, value_name = "S", value_parser = parse_timeout, requires = "check")]
    pub timeout: Option<Duration>,
    /// Console config (TOML), as for the console.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// ASCII glyphs only.
    #[arg(long)]
    pub ascii: bool,
}

pub fn run_lesson(args: &LessonArgs) -> anyhow::Result<()> {
    let mut lesson = Lesson::load(&args.file)?;
    if args.check {
        let mut out = String::new();
        let origin = args.file.display().to_string();
        let r = check::check(
            &lesson,
            &origin,
            args.timeout.unwrap_or(check::DEFAULT_TIMEOUT),
            &mut out,
        );
        super::print_out(&out)?;
        return r;
    }
    if let Some(r) = args.rate {
        if !(r.is_finite() && r > 0.0) {
            anyhow::bail!("--rate: expected iterations a second above 0, such as 2, got {r}");
        }
        lesson.rate = r;
    }
    let config = match &args.config {
        Some(p) => crate::app::config::Config::load(p)?,
        None => crate::app::config::Config::default(),
    };
    // As the console picks it (the config's theme, NO_COLOR, TERM).
    let term = std::env::var("TERM").ok();
    let name = crate::ui::theme::pick_theme(
        None,
        config.settings.theme,
        config.settings.color,
        crate::ui::theme::no_color_from_env(),
        term.as_deref(),
    );
    let theme = crate::ui::Theme::named(args.ascii || config.settings.ascii, name);
    crate::lesson::pane::run(&lesson, config, theme)
}

/// `wxplan tui --lesson FILE`: as `wxplan lesson FILE`, with the console's
/// own flags.
pub fn run_tui_lesson(args: &crate::tui::TuiArgs) -> anyhow::Result<()> {
    let Some(file) = args.lesson.clone() else {
        anyhow::bail!("--lesson: expected a lesson file");
    };
    run_lesson(&LessonArgs {
        file,
        check: false,
        rate: None,
        timeout: None,
        config: args.config.clone(),
        ascii: args.ascii,
    })
}
