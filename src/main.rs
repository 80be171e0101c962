//! The `wxplan` binary: the command-line front door.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "wxplan", version, about = "Meteorology-aware UAV path planning (IIWD)")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a path for a mission and print its metrics.
    Plan {
        /// The mission file (TOML).
        mission: PathBuf,
    },
    /// The console: live planning on a text-cell risk map (the default).
    Tui(wxplan::tui::TuiArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Some(Command::Plan { mission }) => {
            println!("{}", mission.display());
            Ok(())
        }
        Some(Command::Tui(args)) => wxplan::tui::run(&args),
        None => wxplan::tui::run(&wxplan::tui::TuiArgs::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wxplan: {e:#}");
            ExitCode::FAILURE
        }
    }
}
