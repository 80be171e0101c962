//! The `wxplan` binary: the command-line front door.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use wxplan::cli;

#[derive(Parser)]
#[command(name = "wxplan", version, about = "Meteorology-aware UAV path planning (IIWD)")]
// `wxplan --ascii` (the console's flags without the `tui` word).
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    tui: wxplan::tui::TuiArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a path for a mission and print its metrics (or JSON).
    Plan(cli::plan::PlanArgs),
    /// Print the planning grid at the mission's altitude and take-off time.
    Grid(cli::grid::GridArgs),
    /// Every algorithm on the mission over N seeds, against the optimum (Table 2).
    Compare(cli::compare::CompareArgs),
    /// One plan per altitude and take-off day: CSV, SVG figures, trends.
    Sweep(cli::sweep::SweepArgs),
    /// Fly a mission in simulated time: forecast replans, sudden hazards.
    Fly(cli::fly::FlyArgs),
    /// Plan, then write the route's waypoints for a ground station (QGC .plan, WPL, GeoJSON, KML).
    Export(cli::export::ExportArgs),
    /// Show what a GRIB2 file holds and what planning would miss.
    Inspect(cli::inspect::InspectArgs),
    /// Plan, then upload the waypoints to a vehicle over MAVLink.
    Upload(cli::upload::UploadArgs),
    /// Read the vehicle's mission over MAVLink into a WPL or .plan file.
    Download(cli::download::DownloadArgs),
    /// A lesson: steps of the console with text and checked claims (--check: headless).
    Lesson(cli::lesson::LessonArgs),
    /// The console: live planning on a text-cell risk map (the default).
    Tui(wxplan::tui::TuiArgs),
}

/// A command-line error in the program's one-line style: `wxplan: --size:
/// 10000x10000 is larger than 1000x1000 (...)` for a value its parser
/// refused, clap's first line otherwise; `--help` and `--version` print as
/// clap prints them.
fn argument_error(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let arg = match e.get(ContextKind::InvalidArg) {
        Some(ContextValue::String(s)) => s.split_whitespace().next().map(str::to_string),
        _ => None,
    };
    if let (ErrorKind::ValueValidation, Some(arg), Some(source)) = (e.kind(), &arg, std::error::Error::source(e)) {
        return format!("wxplan: {arg}: {source}");
    }
    let text = e.to_string();
    let first = text.lines().next().unwrap_or_default();
    format!("wxplan: {}", first.strip_prefix("error: ").unwrap_or(first))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            eprintln!("{}", argument_error(&e));
            return ExitCode::from(2);
        }
    };
    let result: anyhow::Result<bool> = match cli.command {
        Some(Command::Plan(args)) => cli::plan::run_plan(&args),
        Some(Command::Grid(args)) => cli::grid::run_grid(&args).map(|()| true),
        Some(Command::Compare(args)) => cli::compare::run_compare(&args).map(|()| true),
        Some(Command::Sweep(args)) => cli::sweep::run_sweep(&args).map(|()| true),
        Some(Command::Fly(args)) => cli::fly::run_fly(&args),
        Some(Command::Export(args)) => cli::export::run_export(&args),
        Some(Command::Inspect(args)) => cli::inspect::run(&args).map(|()| true),
        Some(Command::Upload(args)) => cli::upload::run_upload(&args),
        Some(Command::Download(args)) => cli::download::run_download(&args),
        Some(Command::Lesson(args)) => cli::lesson::run_lesson(&args).map(|()| true),
        Some(Command::Tui(args)) if args.lesson.is_some() => cli::lesson::run_tui_lesson(&args).map(|()| true),
        Some(Command::Tui(args)) => wxplan::tui::run(&args).map(|()| true),
        None => wxplan::tui::run(&cli.tui).map(|()| true),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(2),
        // `| head` closed the output: nothing to say.
        Err(e) if e.downcast_ref::<cli::ReaderGone>().is_some() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wxplan: {e:#}");
            // A signal exits as the shell expects: 128 + its number.
            if let Some(s) = e.downcast_ref::<wxplan::tui::Stopped>() {
                ExitCode::from(s.exit_code())
            } else if over_budget(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// Whether `e` is a refusal over `[limits] memory_mb` (a planner's run or
/// the planning grid, estimated before either is allocated): exit status 2,
/// as the README says, like a run that found no path.
fn over_budget(e: &anyhow::Error) -> bool {
    use wxplan::grid::GridError;
    e.chain().any(|c| {
        c.downcast_ref::<wxplan::planner::limits::OverBudget>().is_some()
            || matches!(c.downcast_ref::<GridError>(), Some(GridError::Memory { .. }))
            || matches!(
                c.downcast_ref::<wxplan::world::WorldError>(),
                Some(wxplan::world::WorldError::Grid {
                    error: GridError::Memory { .. },
                    ..
                })
            )
    })
}
