//! `wxplan grid MISSION`: the planning grid at the mission's altitude and
//! take-off time.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use crate::report::{GridReport, Setup};

#[derive(Debug, Args)]
pub struct GridArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// Print the whole grid as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The product valid at this time (RFC 3339, e.g. 2020-05-26T03:00:00Z)
    /// instead of the one in force at take-off.
    #[arg(long)]
    pub valid: Option<String>,
    /// This altitude (m) instead of the mission's.
    #[arg(long)]
    pub altitude: Option<f64>,
}

pub fn run_grid(args: &GridArgs) -> anyhow::Result<()> {
    let setup = match (&args.valid, args.altitude) {
        (None, None) => Setup::load(&args.mission)?,
        (valid, altitude) => super::plan::grid_setup(&args.mission, valid.as_deref(), altitude)?,
    };
    if args.json {
        let mut json = serde_json::to_string(&GridReport::new(&setup))?;
        json.push('\n');
        return super::print_out(&json);
    }
    let mut out = String::new();
    let g = &setup.grid;
    let n = g.n_cells();
    let count = |f: &dyn Fn(&crate::grid::Cell) -> bool| g.cells.iter().filter(|c| f(c)).count();
    let pct = |k: usize| 100.0 * k as f64 / n as f64;
    let icing = count(&|c| c.ic / 100.0 > 0.5);
    let conv = count(&|c| c.dor > 2);
    let blocked = count(&|c| c.blocked.is_some());
    writeln!(
        out,
        "{}: {} x {} cells, {:.2}..{:.2}N {:.2}..{:.2}E at {} m, valid {} ({})",
        crate::plain::escape(&setup.mission.name),
        g.rows,
        g.cols,
        g.lat[0],
        g.lat[g.rows - 1],
        g.lon[0],
        g.lon[g.cols - 1],
        g.params.altitude_m,
        g.params.valid_time.format("%Y-%m-%d %H:%MZ"),
        setup.source.info().description
    )?;
    writeln!(out, "blocked cells     {blocked} ({:.1} %)", pct(blocked))?;
    writeln!(out, "  icing (C4)      {icing} ({:.1} %)", pct(icing))?;
    writeln!(out, "  convection (C5) {conv} ({:.1} %)", pct(conv))?;
    let finite: Vec<&crate::grid::Cell> = g.cells.iter().filter(|c| c.t_c.is_finite()).collect();
    if !finite.is_empty() {
        let mean =
            |f: &dyn Fn(&crate::grid::Cell) -> f64| finite.iter().map(|c| f(c)).sum::<f64>() / finite.len() as f64;
        writeln!(out, "mean temperature  {:.1} C", mean(&|c| c.t_c))?;
        writeln!(out, "mean RH           {:.1} %", mean(&|c| c.rh_pct))?;
        writeln!(
            out,
            "mean wind u, v    {:.1}, {:.1} m/s",
            mean(&|c| c.u_ms),
            mean(&|c| c.v_ms)
        )?;
    }
    let (sr, sc) = g.rc(g.start);
    let (dr, dc) = g.rc(g.dest);
    writeln!(out, "start             row {sr}, col {sc}")?;
    writeln!(out, "destination       row {dr}, col {dc}")?;
    super::print_out(&out)
}
