//! `wxplan sweep MISSION`: the paper's altitude study (Figs. 9-12), one plan
//! per altitude and take-off day, as CSV, four SVG figures and a summary.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::mission::Mission;
use crate::planner::Algorithm;
use crate::sweep::{self, SweepOptions};

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// Flight altitudes (m), separated by commas.
    #[arg(long, default_value = "2000,3000,4000,5000,6000")]
    pub altitudes: String,
    /// Take-off days, YYYY-MM-DD..YYYY-MM-DD (inclusive), at the mission's
    /// take-off time of day.
    #[arg(long, default_value = "2020-05-26..2020-06-04")]
    pub days: String,
    /// The planning algorithm.
    #[arg(long, value_enum, default_value_t = Algorithm::Iiwd)]
    pub algo: Algorithm,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Let start and destination lie in a blocked cell (grid.exempt_endpoints),
    /// so that a day whose airport lies in icing or convection is still planned.
    #[arg(long)]
    pub exempt_endpoints: bool,
    /// Where the CSV and the figures go.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Overwrite the CSV and figures of an earlier sweep in --out.
    #[arg(long)]
    pub force: bool,
}

pub fn run_sweep(args: &SweepArgs) -> anyhow::Result<()> {
    if args.threads > 256 {
        anyhow::bail!(
            "--threads: expected at most 256 (0 for one per core), got {}",
            args.threads
        );
    }
    let altitudes_m = sweep::parse_altitudes(&args.altitudes).map_err(|e| anyhow::anyhow!("--altitudes: {e}"))?;
    let days = sweep::parse_days(&args.days).map_err(|e| anyhow::anyhow!("--days: {e}"))?;
    let mut mission = Mission::load(&args.mission)?;
    // Refused before the work, not after it.
    sweep::check_outputs(&args.out, args.force)?;
    if args.exempt_endpoints {
        mission.grid.exempt_endpoints = true;
    }
    let opts = SweepOptions {
        altitudes_m,
        days,
        algorithm: args.algo,
        seed: args.seed,
        threads: args.threads,
    };
    let total = (opts.altitudes_m.len() * opts.days.len()) as u64;
    let bar = ProgressBar::with_draw_target(
        Some(total),
        if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} plans, {elapsed} (eta {eta})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(format!("sweep {}", crate::plain::escape(&mission.name)));
    let tick = |n: usize, _total: usize| bar.set_position(n as u64);
    let rows = sweep::sweep(&mission, &opts, Some(&tick))?;
    bar.finish_and_clear();
    let files = sweep::write_outputs(&rows, &opts, &args.out, args.force)?;
    for l in sweep::summary(&rows, &opts) {
        println!("{l}");
    }
    println!(
        "wrote {}",
        files
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
