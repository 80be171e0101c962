//! `wxplan upload MISSION --link ADDR`: plan, then send the waypoints to a
//! vehicle through the MAVLink mission protocol. Exits 0 when the vehicle
//! answers MAV_MISSION_ACCEPTED, otherwise with one line saying why.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::bail;
use clap::Args;

use crate::engine::{self, Request};
use crate::link::{Link, LinkAddr, LinkConfig};
use crate::planner::Algorithm;
use crate::report::Setup;

#[derive(Debug, Args)]
pub struct UploadArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// Where the vehicle is: udpin:HOST:PORT (listen), udpout:HOST:PORT
    /// (send to) or tcp:HOST:PORT (connect), as MAVProxy writes them.
    #[arg(long, value_name = "ADDR")]
    pub link: String,
    /// The planning algorithm.
    #[arg(long, value_parser = super::algo::parser(), default_value = "iiwd")]
    pub algo: Algorithm,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Seconds to wait for a vehicle and for the whole upload.
    #[arg(long, default_value_t = 30.0, value_name = "S")]
    pub timeout: f64,
    /// Upload to this system id only (default: the first vehicle heard).
    #[arg(long, value_name = "N")]
    pub target_system: Option<u8>,
}

use crate::link::items::route_items;

/// Runs the command; `Ok(false)` when there is no plan to upload.
pub fn run_upload(args: &UploadArgs) -> anyhow::Result<bool> {
    let addr: LinkAddr = args.link.parse()?;
    if !(args.timeout.is_finite() && args.timeout > 0.0 && args.timeout <= 86_400.0) {
        bail!(
            "--timeout {}: expected seconds, more than 0 and at most 86400",
            args.timeout
        );
    }
    let deadline = Instant::now() + Duration::from_secs_f64(args.timeout);
    let mut setup = Setup::load(&args.mission)?;
    super::plan::prepare(&mut setup, args.algo, None)?;
    let req = Request {
        algo: args.algo,
        seed: args.seed,
        optimum: false,
        fence: false,
    };
    let planned = engine::plan(&setup, &req)?;
    let feasible = planned.feasible().is_some();
    let (true, Some(flight)) = (feasible, planned.flight) else {
        eprintln!(
            "wxplan: {}: {} found no feasible path (seed {}): nothing to upload",
            args.mission.display(),
            planned.outcome.algorithm,
            args.seed
        );
        return Ok(false);
    };
    let plan = flight
        .export
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.mission.display()))?;

    let m = &setup.mission;
    let config = LinkConfig::new(addr.clone())
        .target_system(args.target_system)
        .jump_limit(m.uav.airspeed_kmh, 0.0);
    let link = Link::start(config)?;
    let who = match args.target_system {
        Some(n) => format!("system {n}"),
        None => "a vehicle".to_string(),
    };
    let state = match link.wait_until(deadline.saturating_duration_since(Instant::now()), |s| s.connected()) {
        Ok(s) => s,
        Err(s) => {
            let why = s.transport_error.map(|e| format!(" ({e})")).unwrap_or_default();
            bail!(
                "no vehicle: no heartbeat from {who} on {addr} within {} s{why}",
                args.timeout
            );
        }
    };
    let Some(vehicle) = state.vehicle else {
        bail!("no vehicle on {addr}");
    };
    let items = route_items(&plan, vehicle.autopilot);
    let n = items.len();
    let left = deadline.saturating_duration_since(Instant::now());
    match link.upload_blocking(items, left) {
        Ok(report) => {
            println!(
                "{}: {} mission items uploaded to system {} ({} {}) on {addr}: accepted{}",
                m.name,
                n,
                vehicle.system_id,
                vehicle.autopilot.name(),
                vehicle.kind,
                if report.resent > 0 {
                    format!(", {} resent", report.resent)
                } else {
                    String::new()
                }
            );
            Ok(true)
        }
        Err(e) => bail!("{addr}: upload of {n} items to system {}: {e}", vehicle.system_id),
    }
}
