//! `wxplan upload MISSION --link ADDR`: plan, then send the waypoints (and
//! with `--fence` the `.plan`'s exclusion polygons) to a vehicle through
//! the MAVLink mission protocol, then read them back. Exits 0 when the
//! vehicle answered MAV_MISSION_ACCEPTED to this transfer and holds every
//! item as sent ("verified"), otherwise with one line saying why.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::bail;
use clap::Args;

use crate::engine::{self, Request};
use crate::link::preflight::{self, PlanFacts};
use crate::link::{
    Autopilot, GCS_COMPONENT_ID, GCS_SYSTEM_ID, Link, LinkAddr, LinkConfig, UploadError, UploadItem, Vehicle,
};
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
    #[arg(long, default_value = "30", value_name = "S", value_parser = crate::tui::parse_timeout)]
    pub timeout: Duration,
    /// Upload to this system id only (default: the first vehicle heard).
    #[arg(long, value_name = "N")]
    pub target_system: Option<u8>,
    #[command(flatten)]
    pub identity: Identity,
    /// Also upload the geofence the `.plan` carries (the blocked regions
    /// near the route, as exclusion polygons: MAV_MISSION_TYPE_FENCE).
    #[arg(long)]
    pub fence: bool,
    /// Replace the mission of an armed (flying) vehicle.
    #[arg(long)]
    pub in_flight: bool,
}

/// Who wxplan speaks as on the link, and how it signs.
#[derive(Debug, Clone, Args)]
pub struct Identity {
    /// Our MAVLink system id (a ground station of its own, not
    /// QGroundControl's 255).
    #[arg(long, value_name = "N", default_value_t = GCS_SYSTEM_ID, value_parser = clap::value_parser!(u8).range(1..))]
    pub sysid: u8,
    /// Our MAVLink component id.
    #[arg(long, value_name = "N", default_value_t = GCS_COMPONENT_ID, value_parser = clap::value_parser!(u8).range(1..))]
    pub compid: u8,
    /// MAVLink 2 message signing: sign all we send with the key in FILE
    /// (64 hexadecimal digits, or a passphrase whose SHA-256 is the key, as
    /// MAVProxy and QGroundControl derive it) and refuse frames signed
    /// with another key or replayed.
    #[arg(long, value_name = "FILE")]
    pub signing_key: Option<PathBuf>,
    /// With --signing-key: refuse unsigned frames too.
    #[arg(long, requires = "signing_key")]
    pub require_signing: bool,
}

/// What the link saw while no heartbeat came: the transport's error, and
/// frames the signing check refused.
pub(crate) fn no_heartbeat_why(s: &crate::link::LinkState) -> String {
    let mut why = s
        .transport_error
        .as_ref()
        .map(|e| format!(" ({e})"))
        .unwrap_or_default();
    let refused = s.counters.unsigned_refused;
    if refused > 0 {
        why.push_str(&format!(
            " ({refused} frames refused by the signing check: signed with another key, replayed, or unsigned under --require-signing)"
        ));
    }
    why
}

impl Identity {
    /// `config` speaking as this identity, signing as it asks; a key file
    /// that gives no key is one line naming it.
    pub fn apply(&self, config: LinkConfig) -> anyhow::Result<LinkConfig> {
        let key = match &self.signing_key {
            None => None,
            Some(path) => {
                let bytes = crate::files::read::bytes_limited(
                    path,
                    "signing key",
                    crate::link::signing::MAX_KEY_FILE_BYTES as u64,
                )?;
                Some(
                    crate::link::signing::key_from_file(&bytes)
                        .map_err(|e| anyhow::anyhow!("{}: --signing-key: {e}", path.display()))?,
                )
            }
        };
        Ok(config
            .identity(self.sysid, self.compid)
            .signing(key, self.require_signing))
    }
}

use crate::link::items::{fence_items, route_items};

/// One transfer to the vehicle, verified: the line to print, or the one
/// line saying why not (with what was ignored on the way).
fn send(
    link: &Link,
    what: &str,
    items: Vec<UploadItem>,
    args: &UploadArgs,
    deadline: Instant,
    vehicle: &Vehicle,
) -> anyhow::Result<String> {
    let n = items.len();
    let left = deadline.saturating_duration_since(Instant::now());
    let result = link.upload_blocking(items, left).map_err(|e| match e {
        // The whole command's budget ran out.
        UploadError::Deadline { sent, count, .. } => UploadError::Deadline {
            sent,
            count,
            timeout_s: args.timeout.as_secs_f64(),
        },
        e => e,
    });
    let status = link.state().upload;
    let accepted = status.as_ref().is_some_and(|u| u.result == Some(Ok(())));
    let notes = status
        .map(|u| u.notes.into_iter().chain(u.read_notes).collect::<Vec<_>>())
        .unwrap_or_default();
    let ignored = match notes.as_slice() {
        [] => String::new(),
        [one] => format!("; {one}"),
        [first, rest @ ..] => format!("; {first}, and {} more ignored", rest.len()),
    };
    match result {
        Ok(report) if report.verified => Ok(format!(
            "{n} {what} items uploaded to system {} ({} {}): accepted{}, verified (read back, equal item by item{}){ignored}",
            vehicle.system_id,
            vehicle.autopilot.name(),
            vehicle.kind,
            if report.resent > 0 {
                format!(", {} resent", report.resent)
            } else {
                String::new()
            },
            if what == "mission" && vehicle.autopilot == Autopilot::ArduPilot {
                "; item 0 is home, which ArduPilot sets itself"
            } else {
                ""
            },
        )),
        Ok(_) => bail!(
            "upload of {n} {what} items to system {}: accepted but not read back{ignored}",
            vehicle.system_id
        ),
        Err(e) if accepted => bail!(
            "upload of {n} {what} items to system {}: accepted, not verified: {e}{ignored}",
            vehicle.system_id
        ),
        Err(e) => bail!(
            "upload of {n} {what} items to system {}: {e}{ignored}",
            vehicle.system_id
        ),
    }
}

/// Runs the command; `Ok(false)` when there is no plan to upload.
pub fn run_upload(args: &UploadArgs) -> anyhow::Result<bool> {
    let addr: LinkAddr = args.link.parse()?;
    let deadline = Instant::now() + args.timeout;
    let mut setup = Setup::load(&args.mission)?;
    super::plan::prepare(&mut setup, args.algo, None)?;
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
    let fence = if args.fence {
        Some(fence_items(&plan).map_err(|e| anyhow::anyhow!("{}: {e}", args.mission.display()))?)
    } else {
        None
    };
    let config = args
        .identity
        .apply(LinkConfig::new(addr.clone()))?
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
            let why = no_heartbeat_why(&s);
            bail!(
                "no vehicle: no heartbeat from {who} on {addr} within {} s{why}",
                args.timeout.as_secs_f64()
            );
        }
    };
    let Some(vehicle) = state.vehicle else {
        bail!("no vehicle on {addr}");
    };
    let facts = PlanFacts::of(&plan);
    // A moment for a position and home to arrive after the first heartbeat.
    let state = link
        .wait_until(
            Duration::from_secs(1).min(deadline.saturating_duration_since(Instant::now())),
            |s| s.position.is_some() && s.home.is_some(),
        )
        .unwrap_or_else(|s| s);
    let age = state.heartbeat_age(Instant::now()).map(|a| a.as_secs_f64());
    let checks = preflight::checks(&state, &facts, args.in_flight, age);
    for c in &checks {
        println!(
            "{}: check {}: {}{}",
            m.name,
            c.what,
            c.line,
            if c.warn { " (!)" } else { "" }
        );
    }
    if let Some(why) = preflight::refusal(&checks) {
        bail!("{addr}: {why}");
    }
    let items = route_items(&plan, vehicle.autopilot);
    let line = send(&link, "mission", items, args, deadline, &vehicle).map_err(|e| anyhow::anyhow!("{addr}: {e}"))?;
    println!("{}: {line} on {addr}", m.name);
    match fence {
        Some(f) if f.is_empty() => println!("{}: no fence to upload: no blocked region near the route", m.name),
        Some(f) => {
            let line = send(&link, "fence", f, args, deadline, &vehicle).map_err(|e| anyhow::anyhow!("{addr}: {e}"))?;
            println!("{}: {line} on {addr}", m.name);
        }
        None => {}
    }
    Ok(true)
}
