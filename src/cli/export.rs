//! `wxplan export MISSION --format F`: plan through [`crate::engine`] (the
//! route and its waypoints at the plan's levels and times) and write them
//! in a format a ground station loads.

use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::plan::prepare;
use crate::engine::{self, Request};
use crate::export::{self, Format};
use crate::files::write;
use crate::planner::Algorithm;
use crate::report::Setup;

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// qgc-plan, wpl, geojson or kml.
    #[arg(long)]
    pub format: String,
    /// The planning algorithm.
    #[arg(long, value_parser = super::algo::parser(), default_value = "iiwd")]
    pub algo: Algorithm,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Iterations, overriding the mission's (as for `plan`).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Write to this file instead of standard output.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
    /// Add the blocked regions near the route: geofence exclusion polygons
    /// (qgc-plan), Polygons (geojson, kml).
    #[arg(long)]
    pub fence: bool,
}

/// Runs the command; `Ok(false)` when the planner found no feasible path
/// (nothing is written; the caller exits with status 2).
pub fn run_export(args: &ExportArgs) -> anyhow::Result<bool> {
    let format: Format = args
        .format
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--format: {e}"))?;
    if let Some(out) = &args.output {
        write::check_target(out, args.force)?;
    }
    let mut setup = Setup::load(&args.mission)?;
    prepare(&mut setup, args.algo, args.iterations)?;
    let req = Request {
        algo: args.algo,
        seed: args.seed,
        optimum: false,
        fence: args.fence,
        route: true,
        deadline: crate::deadline::Deadline::none(),
    };
    let planned = engine::plan(&setup, &req)?;
    let feasible = planned.feasible().is_some();
    let (true, Some(flight)) = (feasible, planned.flight) else {
        eprintln!(
            "wxplan: {}: {} found no feasible path with seed {}; nothing written",
            args.mission.display(),
            planned.outcome.algorithm,
            args.seed
        );
        return Ok(false);
    };
    let plan = flight
        .export
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.mission.display()))?;
    let text = export::render(format, &plan);
    match &args.output {
        Some(out) => {
            write::write_file(out, text.as_bytes(), args.force)?;
            eprintln!(
                "wxplan: wrote {} ({}, {} waypoints)",
                out.display(),
                format.name(),
                plan.waypoints.items.len()
            );
        }
        None => {
            let mut stdout = std::io::stdout().lock();
            if let Err(e) = stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush())
                && e.kind() != std::io::ErrorKind::BrokenPipe
            {
                anyhow::bail!("standard output: {e}");
            }
        }
    }
    Ok(true)
}
