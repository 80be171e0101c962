//! `wxplan sweep MISSION`: the paper's altitude study (Figs. 9-12), one plan
//! per altitude and take-off day, as CSV, four SVG figures and a summary.
//! `--shard K/N` plans one slice of it and `sweep merge DIR...` joins the
//! slices into what a single run writes ([`crate::shard`]).

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::deadline::TimedOut;
use crate::journal::{self, Journal};
use crate::mission::Mission;
use crate::planner::Algorithm;
use crate::shard::{self, Origin, Shard};
use crate::sweep::{self, SweepOptions};

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The mission file (TOML).
    #[arg(required = true)]
    pub mission: Option<PathBuf>,
    /// Flight altitudes (m), separated by commas.
    #[arg(long, default_value = "2000,3000,4000,5000,6000")]
    pub altitudes: String,
    /// Take-off days, YYYY-MM-DD..YYYY-MM-DD (inclusive), at the mission's
    /// take-off time of day.
    #[arg(long, default_value = "2020-05-26..2020-06-04")]
    pub days: String,
    /// The planning algorithm.
    #[arg(long, value_parser = super::algo::parser(), default_value = "iiwd")]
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
    /// Overwrite the CSV and figures of an earlier sweep in --out (and
    /// start its journal over).
    #[arg(long)]
    pub force: bool,
    /// Continue the sweep journaled in --out (`sweep.journal`, one line per
    /// finished plan): keep its plans, plan the rest, write what a single
    /// run writes. Without a journal there, the sweep starts one.
    #[arg(long)]
    pub resume: bool,
    /// Plan only the K-th of N slices of the sweep (1 <= K <= N), for
    /// running it on several machines; `--out` gets the slice's rows
    /// (sweep.csv and shard.json), `sweep merge` joins the slices.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Stop after S seconds of wall-clock time (0 < S <= 86400): the plans
    /// under way are dropped, the finished ones stay in the journal, and
    /// `--resume` plans the rest.
    #[arg(long, value_name = "S", value_parser = crate::tui::parse_timeout)]
    pub timeout: Option<std::time::Duration>,
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Joins the slices of `sweep --shard K/N` (their `--out` folders) into
    /// the CSV, figures and summary a single run writes.
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The folders the shards were written to (or their shard.json files).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where the CSV and the figures go.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Overwrite the CSV and figures of an earlier sweep in --out.
    #[arg(long)]
    pub force: bool,
}

/// "wrote A, B, C": the files a sweep, a shard or a merge wrote.
fn wrote(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    format!("wrote {}", names.join(", "))
}

/// Prints the summary and the files written, as a single run does.
fn print_done(rows: &[sweep::SweepRow], opts: &SweepOptions, files: &[PathBuf]) -> anyhow::Result<()> {
    let mut out = String::new();
    for l in sweep::summary(rows, opts) {
        say!(out, "{l}");
    }
    say!(out, "{}", wrote(files));
    super::print_out(&out)
}

fn run_merge(args: &MergeArgs) -> anyhow::Result<()> {
    sweep::check_outputs(&args.out, args.force)?;
    let merged = shard::merge(&args.dirs)?;
    let files = sweep::write_outputs(&merged.rows, &merged.opts, &args.out, args.force)?;
    print_done(&merged.rows, &merged.opts, &files)?;
    Ok(())
}

pub fn run_sweep(args: &SweepArgs) -> anyhow::Result<()> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        return run_merge(m);
    }
    let Some(mission_path) = args.mission.as_ref() else {
        anyhow::bail!("sweep: expected a mission file (or `sweep merge DIR...`)");
    };
    let shard = match &args.shard {
        Some(s) => Some(Shard::parse(s).map_err(|e| anyhow::anyhow!("--shard: {e}"))?),
        None => None,
    };
    if args.threads > 256 {
        anyhow::bail!(
            "--threads: expected at most 256 (0 for one per core), got {}",
            args.threads
        );
    }
    let altitudes_m = sweep::parse_altitudes(&args.altitudes).map_err(|e| anyhow::anyhow!("--altitudes: {e}"))?;
    let days = sweep::parse_days(&args.days).map_err(|e| anyhow::anyhow!("--days: {e}"))?;
    sweep::check_plans(altitudes_m.len(), days.len()).map_err(|e| anyhow::anyhow!("--altitudes, --days: {e}"))?;
    let mut mission = Mission::load(mission_path)?;
    // A journal to continue (--resume with one there) lets the outputs it
    // would have written be written over: the folder is this sweep's.
    let resuming = args.resume && crate::files::write::check_folder(&args.out)? && journal::exists_in(&args.out);
    let outputs: Vec<&str> = match shard {
        None => sweep::output_names(),
        Some(_) => vec!["sweep.csv", shard::SHARD_FILE],
    };
    // Refused before the work, not after it.
    if crate::files::write::check_folder(&args.out)? && !resuming {
        for name in &outputs {
            crate::files::write::check_target(&args.out.join(name), args.force)?;
        }
    }
    if args.exempt_endpoints {
        mission.grid.exempt_endpoints = true;
    }
    let opts = SweepOptions {
        altitudes_m,
        days,
        algorithm: args.algo,
        seed: args.seed,
        threads: args.threads,
        deadline: crate::deadline::Deadline::within(args.timeout),
    };
    let origin = Origin {
        mission: mission.name.clone(),
        mission_bytes: std::fs::read(mission_path)
            .with_context(|| format!("{}: cannot read", mission_path.display()))?,
        exempt_endpoints: args.exempt_endpoints,
    };
    let all = sweep::jobs(&opts);
    let mine = match shard {
        Some(s) => s.select(&all),
        None => all.iter().copied().enumerate().collect(),
    };
    let plans = journal::Plans {
        opts: &opts,
        origin: &origin,
        shard,
        jobs: &mine,
        outputs: &outputs,
    };
    crate::files::write::make_folder(&args.out)?;
    let (journal, mut done) = if resuming {
        let (j, r) = Journal::resume(&args.out, &plans)?;
        eprintln!(
            "wxplan: {}: resuming: {} of {} plans already done{}",
            j.path().display(),
            r.rows.len(),
            mine.len(),
            if r.complete { ", outputs written" } else { "" }
        );
        (j, r.rows)
    } else {
        (Journal::start(&args.out, &plans, args.force)?, BTreeMap::new())
    };
    let todo: Vec<(usize, (f64, chrono::NaiveDate))> =
        mine.iter().copied().filter(|(i, _)| !done.contains_key(i)).collect();
    let jobs: Vec<_> = todo.iter().map(|(_, j)| *j).collect();
    let bar = progress(mine.len() as u64, &mission.name);
    bar.set_position(done.len() as u64);
    let each = |k: usize, row: &sweep::SweepRow| -> anyhow::Result<()> {
        journal.append(todo[k].0, row)?;
        bar.inc(1);
        Ok(())
    };
    let rows = sweep::sweep_each(&mission, &opts, &jobs, &each).map_err(|e| match e.downcast_ref::<TimedOut>() {
        Some(t) => anyhow::anyhow!(
            "{t}; the plans that finished are kept in {}: `--resume` plans the rest",
            journal.path().display()
        ),
        None => e,
    })?;
    bar.finish_and_clear();
    done.extend(todo.iter().map(|(i, _)| *i).zip(rows));
    // The outputs a journal's own run wrote (or began to) are written over.
    let force = args.force || resuming;
    let Some(shard) = shard else {
        let rows: Vec<sweep::SweepRow> = done.into_values().collect();
        let files = sweep::write_outputs(&rows, &opts, &args.out, force)?;
        journal.finish(&files)?;
        print_done(&rows, &opts, &files)?;
        return Ok(());
    };
    let numbered: Vec<(usize, sweep::SweepRow)> = done.into_iter().collect();
    let files = shard::write_shard(shard, &opts, &origin, &numbered, &args.out, force)?;
    journal.finish(&files)?;
    let mut out = String::new();
    say!(
        out,
        "shard {}/{}: {} of {} plans; join the {} shards with `wxplan sweep merge DIR...`",
        shard.k,
        shard.n,
        numbered.len(),
        all.len(),
        shard.n
    );
    say!(out, "{}", wrote(&files));
    super::print_out(&out)
}

/// The progress bar of a sweep, drawn only on a terminal.
fn progress(total: u64, mission: &str) -> ProgressBar {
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
    bar.set_prefix(format!("sweep {}", crate::plain::escape(mission)));
    bar
}
