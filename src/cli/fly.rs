//! `wxplan fly MISSION [--events FILE]`: a simulated flight with forecast
//! replans and potential-field avoidance of sudden hazards.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use crate::deadline::Deadline;
use crate::flight::{Events, Flight, SourceForecasts};
use crate::mission::Mission;

#[derive(Debug, Args)]
pub struct FlyArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// An events file of sudden hazards (TOML, `[[hazard]]` tables).
    #[arg(long)]
    pub events: Option<PathBuf>,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Stop the flight after S seconds of wall-clock time (0 < S <= 86400),
    /// reporting how far it got; the simulated time is bounded by the
    /// mission's `flight.max_time_h`.
    #[arg(long, value_name = "S", value_parser = crate::tui::parse_timeout)]
    pub timeout: Option<std::time::Duration>,
}

/// Runs the command; `Ok(false)` when the UAV did not reach the destination.
pub fn run_fly(args: &FlyArgs) -> anyhow::Result<bool> {
    let deadline = Deadline::within(args.timeout);
    let mission = Mission::load(&args.mission)?;
    let events = match &args.events {
        Some(p) => Events::load(p, mission.grid_bounds())?,
        None => Events::default(),
    };
    if mission.route.levels_m.is_some() {
        // Said, not refused: the operator should know that the level choice
        // does not reach the flight.
        eprintln!(
            "wxplan: {}: note: the flight stays at route.altitude_m ({:.0} m); route.levels_m applies to `plan` and the console's plan, not yet to flight replans",
            args.mission.display(),
            mission.route.altitude_m
        );
    }
    let forecasts = SourceForecasts::new(&mission)?;
    let flight = Flight::new(&mission, &forecasts, &events, args.seed)?;
    let report = flight.run_within(&deadline);
    let mut out = String::new();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        let m = &report.metrics;
        writeln!(
            out,
            "{}: {} after {:.2} h, {:.1} km, {:.1} km/h, risk degree {:.3}",
            crate::plain::escape(&mission.name),
            if report.reached {
                "reached the destination"
            } else {
                "did NOT reach the destination"
            },
            m.flight_time_h,
            m.distance_km,
            m.avg_speed_kmh,
            m.risk_degree
        )?;
        writeln!(out, "track             {} points", report.track.len())?;
        if report.blocked_steps > 0 {
            writeln!(
                out,
                "blocked steps     {} moves through cells a new product closed, with no feasible replan left",
                report.blocked_steps
            )?;
        }
        writeln!(out, "replans           {}", report.replans.len())?;
        for r in &report.replans {
            writeln!(
                out,
                "  {:6.2} h  {:6.2}N {:7.2}E  {:<15} {} ({} iterations, {:.0} ms)",
                r.t_h,
                r.lat,
                r.lon,
                serde_json::to_value(r.reason)?.as_str().unwrap_or("?"),
                match (r.found, r.evolving) {
                    (true, true) => "new plan on the evolving weather",
                    (true, false) => "new plan",
                    (false, _) => "no feasible path",
                },
                r.iterations,
                r.elapsed_ms
            )?;
        }
        for h in &report.hazards {
            writeln!(
                out,
                "{:<17} r {:.0} km, core {:.0} km: closest {}, {}",
                crate::plain::escape(&h.name),
                h.radius_km,
                h.core_km,
                h.min_distance_km
                    .map_or("never met".to_string(), |d| format!("{d:.1} km")),
                if h.entered_core {
                    "ENTERED THE CORE"
                } else {
                    "core never entered"
                }
            )?;
        }
    }
    super::print_out(&out)?;
    if !report.reached {
        eprintln!("wxplan: {}: the flight ended: {}", args.mission.display(), report.ended);
    }
    Ok(report.reached)
}
