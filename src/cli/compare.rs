//! `wxplan compare MISSION`: the paper's Table 2 on the mission, every
//! algorithm over the same seeds, against the exact optimum.

use std::path::PathBuf;

use clap::Args;

use crate::compare::{self, CompareOptions, DEFAULT_ALGORITHMS};
use crate::planner::Algorithm;
use crate::report::Setup;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// Runs per algorithm (seeds 1..=N).
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Algorithms to compare, separated by commas
    /// [default: iiwd,aco,ga,qlearn,qlearn-time,optimal].
    #[arg(long, value_parser = super::algo::parser(), value_delimiter = ',')]
    pub algos: Vec<Algorithm>,
    /// Worker threads (0: one per core). The numbers do not depend on it;
    /// only the wall times do.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Longest the comparison may run, in seconds (at most 86400); past it
    /// the runs stop and nothing is printed.
    #[arg(long, value_name = "S", value_parser = crate::tui::parse_timeout)]
    pub timeout: Option<std::time::Duration>,
}

pub fn run_compare(args: &CompareArgs) -> anyhow::Result<()> {
    if args.runs == 0 {
        anyhow::bail!("--runs: expected at least 1 run");
    }
    if args.runs > compare::MAX_RUNS {
        anyhow::bail!(compare::CompareError::TooManyRuns(args.runs));
    }
    if args.threads > 256 {
        anyhow::bail!(
            "--threads: expected at most 256 (0 for one per core), got {}",
            args.threads
        );
    }
    let setup = Setup::load(&args.mission)?;
    let opts = CompareOptions {
        runs: args.runs,
        algorithms: if args.algos.is_empty() {
            DEFAULT_ALGORITHMS.to_vec()
        } else {
            args.algos.clone()
        },
        threads: args.threads,
        first_seed: 1,
        deadline: crate::deadline::Deadline::within(args.timeout),
    };
    let m = &setup.mission;
    let products = crate::evolve::build::product_count(m, setup.source.valid_times());
    crate::planner::limits::check_compare(&opts.algorithms, opts.runs, opts.threads, m, &setup.grid, products)
        .map_err(|e| anyhow::Error::new(e).context(m.origin()))?;
    let factory = |a: Algorithm| a.planner(m);
    let report = match compare::compare(&m.name, &setup.grid, &factory, &opts, None, None) {
        Err(compare::CompareError::Cancelled) => anyhow::bail!(crate::deadline::TimedOut::after(&opts.deadline)),
        r => r?,
    };
    if args.json {
        return super::print_out(&format!("{}\n", serde_json::to_string_pretty(&report)?));
    }
    let g = &setup.grid;
    let mut out = format!(
        "{}: {} -> {} at {} m, valid {}, {} x {} cells; {} runs per algorithm (seeds 1-{}), mean ± sd\n",
        m.name,
        m.route.start.name,
        m.route.dest.name,
        g.params.altitude_m,
        g.params.valid_time.format("%Y-%m-%d %H:%MZ"),
        g.rows,
        g.cols,
        args.runs,
        args.runs
    );
    for l in compare::table_lines(&report, true, false) {
        out.push_str(&l);
        out.push('\n');
    }
    out.push_str(&compare::optimum_line(&report));
    out.push('\n');
    super::print_out(&out)?;
    Ok(())
}
