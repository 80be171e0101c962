//! `wxplan download --link ADDR -o FILE`: reads the mission the vehicle
//! holds (MISSION_REQUEST_LIST, then every item) into a WPL file (`.waypoints`,
//! `.wpl`, `.txt`) or a QGroundControl `.plan`, by the file's extension, so
//! an operator can check what it will fly. A WPL file of an upload comes
//! back as `wxplan export --format wpl` wrote it.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::bail;
use clap::Args;

use crate::files::write::write_file;
use crate::link::download::{render_plan, render_wpl};
use crate::link::{Autopilot, Link, LinkAddr, LinkConfig, MavMissionType};

#[derive(Debug, Args)]
pub struct DownloadArgs {
    /// Where the vehicle is: udpin:HOST:PORT, udpout:HOST:PORT or tcp:HOST:PORT.
    #[arg(long, value_name = "ADDR")]
    pub link: String,
    /// The file to write: WPL (.waypoints, .wpl, .txt) or QGroundControl .plan.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: PathBuf,
    /// Replace the file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Seconds to wait for a vehicle and for the whole download.
    #[arg(long, default_value = "30", value_name = "S", value_parser = crate::tui::parse_timeout)]
    pub timeout: Duration,
    /// Read from this system id only (default: the first vehicle heard).
    #[arg(long, value_name = "N")]
    pub target_system: Option<u8>,
    #[command(flatten)]
    pub identity: super::upload::Identity,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Wpl,
    Plan,
}

fn kind(path: &std::path::Path) -> anyhow::Result<Kind> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "waypoints" | "wpl" | "txt" => Ok(Kind::Wpl),
        "plan" => Ok(Kind::Plan),
        _ => bail!(
            "-o {}: expected a .waypoints, .wpl or .txt (WPL) or a .plan (QGroundControl) file",
            path.display()
        ),
    }
}

/// Runs the command.
pub fn run_download(args: &DownloadArgs) -> anyhow::Result<bool> {
    let addr: LinkAddr = args.link.parse()?;
    let kind = kind(&args.out)?;
    crate::files::write::check_target(&args.out, args.force)?;
    let deadline = Instant::now() + args.timeout;
    let config = args
        .identity
        .apply(LinkConfig::new(addr.clone()))?
        .target_system(args.target_system);
    let link = Link::start(config)?;
    let state = match link.wait_until(deadline.saturating_duration_since(Instant::now()), |s| s.connected()) {
        Ok(s) => s,
        Err(s) => {
            let why = super::upload::no_heartbeat_why(&s);
            bail!(
                "no vehicle: no heartbeat on {addr} within {} s{why}",
                args.timeout.as_secs_f64()
            );
        }
    };
    let Some(vehicle) = state.vehicle else {
        bail!("no vehicle on {addr}");
    };
    let left = deadline.saturating_duration_since(Instant::now());
    let items = link
        .download_blocking(MavMissionType::MAV_MISSION_TYPE_MISSION, left)
        .map_err(|e| anyhow::anyhow!("{addr}: download from system {}: {e}", vehicle.system_id))?;
    let ardupilot = vehicle.autopilot == Autopilot::ArduPilot;
    let text = match kind {
        Kind::Wpl => render_wpl(&items),
        Kind::Plan => {
            let firmware = match vehicle.autopilot {
                Autopilot::ArduPilot => 3,
                Autopilot::Px4 => 12,
                Autopilot::Other(n) => n,
            };
            render_plan(&items, firmware, ardupilot)
        }
    };
    write_file(&args.out, text.as_bytes(), args.force)?;
    println!(
        "{} mission items downloaded from system {} ({} {}) on {addr} into {}",
        items.len(),
        vehicle.system_id,
        vehicle.autopilot.name(),
        vehicle.kind,
        args.out.display()
    );
    Ok(true)
}
