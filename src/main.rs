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
    /// Show what a GRIB2 file holds and what planning would miss.
    Inspect(wxplan::cli::inspect::InspectArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Some(Command::Plan { mission }) => {
            println!("{}", mission.display());
            Ok(())
        }
        Some(Command::Inspect(args)) => wxplan::cli::inspect::run(&args),
        None => Ok(()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wxplan: {e:#}");
            ExitCode::FAILURE
        }
    }
}
