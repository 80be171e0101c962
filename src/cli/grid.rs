//! `wxplan grid MISSION`: the planning grid at the mission's altitude and
//! take-off time.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use chrono::{DateTime, Utc};
use clap::Args;

use crate::mission::Mission;
use crate::report::{GridReport, Setup};
use crate::world;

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

/// The setup of `grid --valid TIME --altitude M`: the mission's grid at the
/// product valid at TIME (the one in force at take-off without it) and at
/// M metres (the mission's altitude without it).
pub fn grid_setup(path: &Path, valid: Option<&str>, altitude_m: Option<f64>) -> anyhow::Result<Setup> {
    let mut mission = Mission::load(path)?;
    let origin = mission.origin();
    if let Some(a) = altitude_m {
        if !(a.is_finite() && (0.0..=20000.0).contains(&a)) {
            bail!("--altitude: expected an altitude in 0..20000 m, got {a}");
        }
        mission.route.altitude_m = a;
    }
    let source = world::open_weather(&mission)?;
    let product = match valid {
        None => source.product_at(mission.route.takeoff),
        Some(text) => {
            let t = DateTime::parse_from_rfc3339(text)
                .map(|t| t.with_timezone(&Utc))
                .map_err(|e| anyhow!("--valid: expected a time such as 2020-05-26T03:00:00Z, got {text:?} ({e})"))?;
            let times = source.valid_times();
            times.iter().position(|v| *v == t).ok_or_else(|| {
                let list: Vec<String> = times.iter().map(|v| v.format("%Y-%m-%dT%H:%MZ").to_string()).collect();
                anyhow!(
                    "{origin}: --valid {}: no product is valid then; the weather's valid times are {}",
                    t.format("%Y-%m-%dT%H:%MZ"),
                    list.join(", ")
                )
            })?
        }
    };
    let grid = world::build_grid(&mission, source.as_ref(), product, mission.route.altitude_m, true)
        .map_err(|error| crate::world::WorldError::Grid { origin, error })?;
    Ok(Setup {
        mission,
        source,
        product,
        grid,
    })
}

pub fn run_grid(args: &GridArgs) -> anyhow::Result<()> {
    let setup = match (&args.valid, args.altitude) {
        (None, None) => Setup::load(&args.mission)?,
        (valid, altitude) => grid_setup(&args.mission, valid.as_deref(), altitude)?,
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
