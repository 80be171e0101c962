//! The live vehicle link: MAVLink 2 (common dialect, with the mission-type
//! extension) over UDP or TCP, on its own tokio runtime on its own thread.
//!
//! The rest of the program never sees tokio: it starts a [`Link`], reads
//! [`LinkState`] snapshots (plain data), waits on them, gets [`LinkEvent`]s
//! through a callback or a std channel, and asks for uploads.
//!
//! ```text
//!  console / cli (std threads)            link thread (tokio, current-thread)
//!  ┌───────────────────────┐  commands   ┌────────────────────────────────────┐
//!  │ Link::upload, cancel  │ ──────────► │ task: select! over                 │
//!  │ Link::state / wait    │ ◄── state ─ │   socket in, GCS heartbeat (1 Hz), │
//!  │ events (callback)     │ ◄── events  │   lost timer (3 s), upload timers  │
//!  └───────────────────────┘             └────────────────────────────────────┘
//! ```
//!
//! What it sends on its own: a GCS HEARTBEAT once a second, to the address it
//! was given (udpout, tcp) or, for udpin, to the address the chosen vehicle's
//! messages come from. Nothing else leaves the link unless asked: a mission
//! goes out only through [`Link::upload`].

pub mod addr;
pub mod codec;
pub mod download;
pub mod items;
pub mod mission;
pub mod modes;
pub mod preflight;
pub mod signing;
mod task;
pub mod telemetry;
mod transfer;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc as std_mpsc};
use std::thread::JoinHandle;
use std::time::Duration;

use tokio::sync::mpsc;

pub use addr::{AddrError, LinkAddr, Mode};
/// The mission types and items the transfers speak of.
pub use mavlink::dialects::common::{MISSION_ITEM_INT_DATA, MavMissionType};
pub use mission::{AltFrame, ItemCommand, MissionTiming, UploadError, UploadItem, UploadReport};
pub use modes::Autopilot;
pub use task::{MemoryPeer, Transport, memory_transport};
pub use telemetry::{
    Battery, Connection, Counters, DownloadStatus, Fix, GCS_COMPONENT_ID, GCS_SYSTEM_ID, Hud, Jump, LinkState,
    TrackerConfig, UploadStatus, Vehicle,
};

use task::{Command, Notifier, Shared};

/// Settings of a link. [`LinkConfig::new`] gives the protocol's defaults.
#[derive(Debug, Clone)]
pub struct LinkConfig {
    pub addr: LinkAddr,
    /// Our component id ([`GCS_COMPONENT_ID`] unless set); our system id is
    /// `tracker.own_system` ([`GCS_SYSTEM_ID`] unless set).
    pub component_id: u8,
    /// The vehicle choice, the jump limit, the track.
    pub tracker: TrackerConfig,
    pub heartbeat_period: Duration,
    /// No heartbeat for this long: the link is lost.
    pub lost_after: Duration,
    pub mission: MissionTiming,
    /// Read every accepted upload back and compare it item by item.
    pub verify: bool,
    /// Fewest time between two telemetry events (state changes more often).
    pub event_period: Duration,
    /// Wait before reconnecting a TCP link.
    pub reconnect_period: Duration,
    /// MAVLink 2 signing of what is sent and checking of what arrives.
    pub signing: Option<Arc<signing::Signing>>,
}

impl LinkConfig {
    pub fn new(addr: LinkAddr) -> LinkConfig {
        LinkConfig {
            addr,
            component_id: GCS_COMPONENT_ID,
            tracker: TrackerConfig::default(),
            heartbeat_period: Duration::from_secs(1),
            lost_after: Duration::from_secs(3),
            mission: MissionTiming::default(),
            verify: true,
            event_period: Duration::from_millis(100),
            reconnect_period: Duration::from_secs(1),
            signing: None,
        }
    }

    /// Signs what it sends with `key` and refuses frames signed otherwise
    /// (and unsigned ones when `require`).
    pub fn signing(mut self, key: Option<[u8; 32]>, require: bool) -> LinkConfig {
        self.signing = key.map(|k| Arc::new(signing::Signing::new(k, require)));
        self
    }

    /// Only this system is the vehicle.
    pub fn target_system(mut self, system: Option<u8>) -> LinkConfig {
        self.tracker.target_system = system;
        self
    }

    /// Speaks as this system and component.
    pub fn identity(mut self, system: u8, component: u8) -> LinkConfig {
        self.tracker.own_system = system;
        self.component_id = component;
        self
    }

    /// Sets the jump limit from the UAV's airspeed and the strongest wind it
    /// may meet: twice the airspeed plus the wind (km/h).
    pub fn jump_limit(mut self, airspeed_kmh: f64, max_wind_kmh: f64) -> LinkConfig {
        self.tracker.max_speed_kmh = jump_limit_kmh(airspeed_kmh, max_wind_kmh);
        self
    }
}

/// Twice the airspeed plus the wind: faster than that over the ground, a
/// position report is not believed.
pub fn jump_limit_kmh(airspeed_kmh: f64, max_wind_kmh: f64) -> f64 {
    2.0 * airspeed_kmh.max(0.0) + max_wind_kmh.max(0.0)
}

/// What happened on the link. Telemetry events are at most one per
/// `event_period`; the state always has the latest.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkEvent {
    /// The chosen vehicle's first heartbeat.
    Connected {
        system_id: u8,
    },
    /// No heartbeat for `lost_after`.
    Lost,
    /// Heartbeats again after a loss.
    Regained,
    /// New telemetry in the state.
    Telemetry,
    /// A position was refused as a jump (see `LinkState::jump`).
    PositionRejected,
    UploadProgress {
        id: u64,
        sent: usize,
        total: usize,
    },
    /// The vehicle's answer to the upload (its MISSION_ACK, or why none
    /// counts); a read-back follows an acceptance when the link verifies.
    UploadFinished {
        id: u64,
        result: Result<UploadReport, UploadError>,
    },
    /// The read-back of an accepted upload ended: `Ok` when the vehicle
    /// holds every item as sent.
    UploadVerified {
        id: u64,
        result: Result<(), UploadError>,
    },
    /// A download ended: how many items it read.
    DownloadFinished {
        id: u64,
        result: Result<usize, UploadError>,
    },
    /// A socket error (a refused TCP connection; the link retries).
    TransportError(String),
    /// The link task stopped.
    Closed,
}

/// The link could not start: the address does not resolve or cannot be bound.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--link {addr}: {why}")]
pub struct LinkError {
    pub addr: String,
    pub why: String,
}

/// A running link. Dropping it stops the link and joins its thread.
pub struct Link {
    shared: Arc<Shared>,
    commands: mpsc::UnboundedSender<Command>,
    thread: Option<JoinHandle<()>>,
    events: Option<std_mpsc::Receiver<LinkEvent>>,
    next_id: AtomicU64,
}

impl Link {
    /// Starts the link on its own thread; events queue in [`Link::events`].
    pub fn start(config: LinkConfig) -> Result<Link, LinkError> {
        let (tx, rx) = std_mpsc::channel();
        let mut link = Link::start_with(config, move |e| {
            let _ = tx.send(e);
        })?;
        link.events = Some(rx);
        Ok(link)
    }

    /// Starts the link on its own thread, calling `notify` (on the link
    /// thread: keep it short, e.g. a channel send) for each event.
    pub fn start_with(
        config: LinkConfig,
        notify: impl Fn(LinkEvent) + Send + Sync + 'static,
    ) -> Result<Link, LinkError> {
        let notify: Notifier = Arc::new(notify);
        let (ready_tx, ready_rx) = std_mpsc::channel::<Result<Arc<Shared>, LinkError>>();
        let (cmd_tx, cmd_rx) = mpsc::unbounded_channel();
        let addr = config.addr.clone();
        let thread = std::thread::Builder::new()
            .name("wxplan-link".into())
            .spawn(move || {
                let rt = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
                    Ok(rt) => rt,
                    Err(e) => {
                        let _ = ready_tx.send(Err(LinkError {
                            addr: config.addr.to_string(),
                            why: format!("cannot start the link runtime: {e}"),
                        }));
                        return;
                    }
                };
                rt.block_on(async move {
                    match task::open(Transport::addr(config.addr.clone())).await {
                        Err(e) => {
                            let _ = ready_tx.send(Err(e));
                        }
                        Ok((io, state)) => {
                            let shared = Arc::new(Shared::new(state));
                            let _ = ready_tx.send(Ok(shared.clone()));
                            task::run(io, config, shared, cmd_rx, notify).await;
                        }
                    }
                });
            })
            .map_err(|e| LinkError {
                addr: addr.to_string(),
                why: format!("cannot start the link thread: {e}"),
            })?;
        match ready_rx.recv() {
            Ok(Ok(shared)) => Ok(Link {
                shared,
                commands: cmd_tx,
                thread: Some(thread),
                events: None,
                next_id: AtomicU64::new(1),
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => {
                let _ = thread.join();
                Err(LinkError {
                    addr: addr.to_string(),
                    why: "the link thread stopped while starting".into(),
                })
            }
        }
    }

    /// Runs the link as a task on the current tokio runtime (tests on the
    /// paused clock). Must be called from within a runtime.
    pub async fn spawn(
        config: LinkConfig,
        transport: Transport,
        notify: impl Fn(LinkEvent) + Send + Sync + 'static,
    ) -> Result<Link, LinkError> {
        let (io, state) = task::open(transport).await?;
        let shared = Arc::new(Shared::new(state));
        let (cmd_tx, cmd_rx) = mpsc::unbounded_channel();
        tokio::spawn(task::run(io, config, shared.clone(), cmd_rx, Arc::new(notify)));
        Ok(Link {
            shared,
            commands: cmd_tx,
            thread: None,
            events: None,
            next_id: AtomicU64::new(1),
        })
    }

    /// A copy of the state now.
    pub fn state(&self) -> LinkState {
        self.shared.lock().clone()
    }

    /// Reads the state without copying it.
    pub fn with_state<R>(&self, f: impl FnOnce(&LinkState) -> R) -> R {
        f(&self.shared.lock())
    }

    /// Blocks until `pred` holds on the state, or `timeout` passes (then
    /// `Err` with the state at that moment). Not for use on a tokio thread.
    /// (The state at the timeout is the error: one copy, returned once.)
    #[allow(clippy::result_large_err)]
    pub fn wait_until(&self, timeout: Duration, pred: impl FnMut(&LinkState) -> bool) -> Result<LinkState, LinkState> {
        self.shared.wait_until(timeout, pred)
    }

    /// Waits until `pred` holds (for tasks on the runtime the link was spawned on).
    pub async fn wait_for(&self, pred: impl FnMut(&LinkState) -> bool) -> LinkState {
        self.shared.wait_for(pred).await
    }

    /// Events, when started with [`Link::start`].
    pub fn events(&self) -> Option<&std_mpsc::Receiver<LinkEvent>> {
        self.events.as_ref()
    }

    /// Starts uploading `items` to the chosen vehicle; returns the upload's
    /// id. Progress and the result arrive as events and in `state().upload`.
    pub fn upload(&self, items: Vec<UploadItem>) -> u64 {
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let _ = self.commands.send(Command::Upload { id, items });
        id
    }

    /// Uploads and blocks until the vehicle's answer and, when the link
    /// verifies, the read-back's verdict (or `timeout`). The report says
    /// whether it was verified; notes on what was ignored stay in
    /// `state().upload`.
    pub fn upload_blocking(&self, items: Vec<UploadItem>, timeout: Duration) -> Result<UploadReport, UploadError> {
        let id = self.upload(items);
        let done = |s: &LinkState| s.closed || s.upload.as_ref().is_some_and(|u| u.id == id && u.ended());
        match self.wait_until(timeout, done) {
            Ok(s) => match s.upload.filter(|u| u.id == id) {
                Some(u) => match (u.result, u.verified) {
                    (Some(Err(e)), _) | (_, Some(Err(e))) => Err(e),
                    (Some(Ok(())), verified) => Ok(UploadReport {
                        count: u.total,
                        resent: u.resent,
                        rerequested: 0,
                        verified: verified.is_some(),
                    }),
                    (None, _) => Err(UploadError::LinkClosed),
                },
                None => Err(UploadError::LinkClosed),
            },
            Err(s) => {
                self.cancel_upload();
                let st = s.upload.filter(|u| u.id == id);
                Err(UploadError::Deadline {
                    sent: st.as_ref().map_or(0, |u| u.sent),
                    count: st.as_ref().map_or(0, |u| u.total),
                    timeout_s: timeout.as_secs_f64(),
                })
            }
        }
    }

    /// Starts reading the vehicle's mission of `mission_type`; returns the
    /// download's id. The result arrives as an event and in `state().download`.
    pub fn download(&self, mission_type: MavMissionType) -> u64 {
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let _ = self.commands.send(Command::Download { id, mission_type });
        id
    }

    /// Downloads and blocks until the items (or `timeout`).
    pub fn download_blocking(
        &self,
        mission_type: MavMissionType,
        timeout: Duration,
    ) -> Result<Vec<MISSION_ITEM_INT_DATA>, UploadError> {
        let id = self.download(mission_type);
        let done = |s: &LinkState| s.closed || s.download.as_ref().is_some_and(|d| d.id == id && d.result.is_some());
        match self.wait_until(timeout, done) {
            Ok(s) => s
                .download
                .filter(|d| d.id == id)
                .and_then(|d| d.result)
                .unwrap_or(Err(UploadError::LinkClosed)),
            Err(s) => {
                self.cancel_upload();
                let d = s.download.filter(|d| d.id == id);
                Err(UploadError::DownloadDeadline {
                    got: d.as_ref().map_or(0, |d| d.received),
                    count: d.as_ref().and_then(|d| d.total).unwrap_or(0),
                    timeout_s: timeout.as_secs_f64(),
                })
            }
        }
    }

    /// Sets the jump limit (twice the airspeed plus the wind, km/h) for
    /// the fixes that follow: the console calls it when the grid in force
    /// changes, with that grid's strongest wind.
    pub fn set_jump_limit(&self, airspeed_kmh: f64, max_wind_kmh: f64) {
        let _ = self
            .commands
            .send(Command::SetJumpLimit(jump_limit_kmh(airspeed_kmh, max_wind_kmh)));
    }

    /// Aborts a running upload (the vehicle is told, and keeps its old
    /// mission), read-back or download.
    pub fn cancel_upload(&self) {
        let _ = self.commands.send(Command::CancelUpload);
    }

    /// Stops the link and waits for its thread.
    pub fn shutdown(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        let _ = self.commands.send(Command::Shutdown);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.stop();
    }
}
