//! The link task: one tokio task that owns the socket, sends the GCS
//! heartbeat, decodes what arrives, keeps the state and runs uploads.
//!
//! ```text
//!             commands (upload, cancel, shutdown)
//!  Link  ───────────────────────────────────────────►  task ◄──► socket
//!  (std)  ◄── state: Mutex<LinkState> + Condvar/Notify ─┘
//!         ◄── events: a callback (connected, lost, upload progress/result)
//! ```
//!
//! Nothing in the loop awaits a peer: UDP sends use `try_send`, TCP writes go
//! through a bounded queue to a writer task, so a stalled or hostile peer
//! can delay nothing but its own traffic.

use std::future::Future;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

use mavlink::dialects::common::{
    HEARTBEAT_DATA, MavAutopilot, MavMessage, MavMissionType, MavModeFlag, MavState, MavType,
};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::tcp::OwnedReadHalf;
use tokio::net::{TcpStream, UdpSocket};
use tokio::sync::{Notify, mpsc};
use tokio::time::{Instant, MissedTickBehavior, Sleep};

use super::addr::{LinkAddr, Mode};
use super::codec::{Decoded, Encoder, StreamDecoder, decode_datagram};
use super::download::Download;
use super::mission::{Upload, UploadError, UploadItem};
use super::modes::Autopilot;
use super::telemetry::{Change, DownloadStatus, LinkState, Tracker, UploadStatus};
use super::transfer::{Ended, Job, Running, verdict};
use super::{LinkConfig, LinkError, LinkEvent};

/// The state shared between the task and its handles.
pub(crate) struct Shared {
    state: Mutex<LinkState>,
    changed: Condvar,
    notify: Notify,
}

impl Shared {
    pub(crate) fn new(state: LinkState) -> Shared {
        Shared {
            state: Mutex::new(state),
            changed: Condvar::new(),
            notify: Notify::new(),
        }
    }

    pub(crate) fn lock(&self) -> MutexGuard<'_, LinkState> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub(crate) fn update<R>(&self, f: impl FnOnce(&mut LinkState) -> R) -> R {
        let r = f(&mut self.lock());
        self.changed.notify_all();
        self.notify.notify_waiters();
        r
    }

    /// Blocks until `pred` holds or `timeout` passes; the state either way.
    #[allow(clippy::result_large_err)]
    pub(crate) fn wait_until(
        &self,
        timeout: Duration,
        mut pred: impl FnMut(&LinkState) -> bool,
    ) -> Result<LinkState, LinkState> {
        let guard = self.lock();
        let (guard, res) = self
            .changed
            .wait_timeout_while(guard, timeout, |s| !pred(s))
            .unwrap_or_else(|e| e.into_inner());
        if res.timed_out() && !pred(&guard) {
            Err(guard.clone())
        } else {
            Ok(guard.clone())
        }
    }

    /// Waits (asynchronously) until `pred` holds.
    pub(crate) async fn wait_for(&self, mut pred: impl FnMut(&LinkState) -> bool) -> LinkState {
        loop {
            let notified = self.notify.notified();
            tokio::pin!(notified);
            notified.as_mut().enable();
            {
                let s = self.lock();
                if pred(&s) {
                    return s.clone();
                }
            }
            notified.await;
        }
    }
}

pub(crate) enum Command {
    Upload {
        id: u64,
        items: Vec<UploadItem>,
    },
    Download {
        id: u64,
        mission_type: MavMissionType,
    },
    CancelUpload,
    /// The fastest ground speed a fix may imply from now on (km/h).
    SetJumpLimit(f64),
    Shutdown,
}

pub(crate) type Notifier = Arc<dyn Fn(LinkEvent) + Send + Sync>;

mod io;
pub(crate) use io::open;
use io::*;
pub use io::{MemoryPeer, Transport, memory_transport};

fn gcs_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

struct Core {
    config: LinkConfig,
    shared: Arc<Shared>,
    notify: Notifier,
    tracker: Tracker,
    encoder: Encoder,
    upload: Option<Running>,
    decoded: Decoded,
    last_event: Option<Instant>,
    lost_deadline: Option<Instant>,
}

impl Core {
    fn send(&mut self, io: &mut Io, msg: &MavMessage) {
        let ok = io.send(self.encoder.encode(msg));
        // Counted without waking anyone: sends are not news.
        let mut s = self.shared.lock();
        if ok {
            s.counters.sent += 1;
        } else {
            s.counters.send_dropped += 1;
        }
    }

    fn event(&self, e: LinkEvent) {
        (self.notify)(e);
    }

    /// Telemetry events at most once per `event_period`.
    fn telemetry_event(&mut self, now: Instant, e: LinkEvent) {
        if self
            .last_event
            .is_none_or(|t| now.duration_since(t) >= self.config.event_period)
        {
            self.last_event = Some(now);
            self.event(e);
        }
    }

    fn on_bytes(&mut self, io: &mut Io, n: usize, from: Option<SocketAddr>, buf: &[u8]) {
        let now = Instant::now();
        let now_std = now.into_std();
        let mut decoded = std::mem::take(&mut self.decoded);
        decoded.frames.clear();
        decoded.undecodable = 0;
        decoded.unsigned_refused = 0;
        let stream = matches!(io, Io::Tcp { .. });
        let follow_peer = matches!(io, Io::Udp { connected: false, .. });
        match io {
            Io::Tcp { decoder, .. } => decoder.push(&buf[..n], self.config.signing.as_deref(), &mut decoded),
            _ => decode_datagram(&buf[..n], self.config.signing.as_deref(), &mut decoded),
        }
        let mut sends = Vec::new();
        let mut finished = None;
        let mut changes = Vec::new();
        let mut new_peer = None;
        let mut heartbeat = false;
        let tracker = &mut self.tracker;
        let mut upload = self.upload.as_mut();
        self.shared.update(|s| {
            let c = &mut s.counters;
            c.packets += 1;
            c.bytes += n as u64;
            c.frames += decoded.frames.len() as u64;
            c.undecodable += decoded.undecodable;
            c.unsigned_refused += decoded.unsigned_refused;
            if !stream && decoded.frames.is_empty() && decoded.unsigned_refused == 0 {
                c.garbage_packets += 1;
            }
            for (h, m) in &decoded.frames {
                if !tracker.accepts(s, h, m) {
                    s.counters.ignored += 1;
                    let from_vehicle = s
                        .vehicle
                        .as_ref()
                        .is_some_and(|v| h.system_id == v.system_id as u32 && h.component_id == v.component_id);
                    if from_vehicle
                        && finished.is_none()
                        && let Some(run) = upload.as_mut()
                    {
                        run.foreign(m);
                        run.sync(s);
                    }
                    continue;
                }
                if let Some(f) = from
                    && s.peer != Some(f)
                    && follow_peer
                {
                    s.peer = Some(f);
                    new_peer = Some(f);
                }
                heartbeat |= matches!(m, MavMessage::HEARTBEAT(_));
                let change = tracker.apply(s, h, m, now_std);
                if change != Change::Nothing {
                    changes.push(change);
                }
                if finished.is_none()
                    && let Some(run) = upload.as_mut()
                {
                    let (send, ended) = run.feed(m, now_std);
                    if let Some(msg) = send {
                        sends.push(msg);
                    }
                    run.sync(s);
                    finished = ended;
                }
            }
        });
        self.decoded = decoded;
        if let (Some(p), Io::Udp { peer, .. }) = (new_peer, &mut *io) {
            *peer = Some(p);
        }
        if heartbeat {
            self.lost_deadline = Some(now + self.config.lost_after);
        }
        let progress = !sends.is_empty();
        for msg in sends {
            self.send(io, &msg);
        }
        if progress
            && let Some(run) = &self.upload
            && let Some((sent, total)) = run.upload_progress()
        {
            self.event(LinkEvent::UploadProgress {
                id: run.id,
                sent,
                total,
            });
        }
        if let Some(r) = finished {
            self.finish(io, r);
        }
        for c in changes {
            match c {
                Change::Connected => {
                    let sys = self.shared.lock().vehicle.as_ref().map_or(0, |v| v.system_id);
                    self.event(LinkEvent::Connected { system_id: sys });
                }
                Change::Regained => self.event(LinkEvent::Regained),
                Change::Telemetry => self.telemetry_event(now, LinkEvent::Telemetry),
                Change::Rejected => self.telemetry_event(now, LinkEvent::PositionRejected),
                Change::Nothing => {}
            }
        }
    }

    /// The transfer in force ended: the upload's answer (and its read-back
    /// started, when the link verifies), the read-back's verdict, or the
    /// download's items.
    fn finish(&mut self, io: &mut Io, ended: Ended) {
        let Some(run) = self.upload.take() else { return };
        let id = run.id;
        self.shared.update(|s| run.sync(s));
        match (run.job, ended) {
            (job @ Job::Upload { .. }, Ended::Upload(r)) => {
                let next = match r {
                    Ok(_) => Running::read_back(job, self.own(), self.config.mission, Instant::now().into_std()),
                    Err(_) => None,
                };
                // The event first: whoever sees the result in the state can
                // count on the event being queued already.
                self.event(LinkEvent::UploadFinished { id, result: r.clone() });
                let verifying = next.is_some();
                self.shared.update(|s| {
                    if let Some(st) = s.upload.as_mut().filter(|st| st.id == id) {
                        st.result = Some(r.map(|_| ()));
                        st.verifying = verifying;
                    }
                });
                if let Some((job, first)) = next {
                    self.upload = Some(Running { id, job });
                    self.send(io, &first);
                }
            }
            (Job::ReadBack { sent, skip_home, .. }, Ended::Read(got)) => {
                let v = verdict(&sent, got, skip_home);
                self.event(LinkEvent::UploadVerified { id, result: v.clone() });
                self.shared.update(|s| {
                    if let Some(st) = s.upload.as_mut().filter(|st| st.id == id) {
                        st.verifying = false;
                        st.verified = Some(v);
                    }
                });
            }
            (Job::Download(_), Ended::Read(got)) => {
                self.event(LinkEvent::DownloadFinished {
                    id,
                    result: got.as_ref().map(|v| v.len()).map_err(|e| e.clone()),
                });
                self.shared.update(|s| {
                    if let Some(st) = s.download.as_mut().filter(|st| st.id == id) {
                        st.result = Some(got);
                    }
                });
            }
            // A job ends only the way it can (Running::fail, feed, timeout).
            (_, _) => {}
        }
    }

    /// Our system and component.
    fn own(&self) -> (u8, u8) {
        (self.config.tracker.own_system, self.config.component_id)
    }

    /// The chosen vehicle, while connected: (system, component, autopilot).
    fn target(&self) -> Option<(u8, u8, Autopilot)> {
        let s = self.shared.lock();
        s.vehicle
            .as_ref()
            .filter(|_| s.connected())
            .map(|v| (v.system_id, v.component_id, v.autopilot))
    }

    /// A read-back in force gives way to a new transfer; anything else
    /// makes the new one wait (`true`: busy).
    fn busy(&mut self, io: &mut Io) -> bool {
        match &self.upload {
            Some(run) if matches!(run.job, Job::ReadBack { .. }) => {
                let e = run.fail(UploadError::Superseded);
                self.finish(io, e);
                false
            }
            Some(_) => true,
            None => false,
        }
    }

    fn start_download(&mut self, io: &mut Io, id: u64, mission_type: MavMissionType) {
        let status = |result| DownloadStatus {
            id,
            mission_type,
            received: 0,
            total: None,
            resent: 0,
            notes: Vec::new(),
            result,
        };
        let refuse = |core: &Core, e: UploadError| {
            core.event(LinkEvent::DownloadFinished {
                id,
                result: Err(e.clone()),
            });
            core.shared.update(|s| s.download = Some(status(Some(Err(e)))));
        };
        if self.busy(io) {
            return refuse(self, UploadError::Busy);
        }
        let Some((sys, comp, _)) = self.target() else {
            return refuse(self, UploadError::NoVehicle);
        };
        let (download, first) = Download::start(
            mission_type,
            self.own(),
            (sys, comp),
            self.config.mission,
            Instant::now().into_std(),
        );
        self.shared.update(|s| s.download = Some(status(None)));
        self.upload = Some(Running {
            id,
            job: Job::Download(download),
        });
        self.send(io, &first);
    }

    fn start_upload(&mut self, io: &mut Io, id: u64, items: Vec<UploadItem>) {
        let refuse = |core: &Core, e: UploadError| {
            core.event(LinkEvent::UploadFinished {
                id,
                result: Err(e.clone()),
            });
            core.shared.update(|s| {
                s.upload = Some(UploadStatus {
                    result: Some(Err(e)),
                    ..UploadStatus::new(id, items.len())
                })
            });
        };
        if self.busy(io) {
            // Do not disturb the running upload's status.
            self.event(LinkEvent::UploadFinished {
                id,
                result: Err(UploadError::Busy),
            });
            return;
        }
        let Some((sys, comp, autopilot)) = self.target() else {
            return refuse(self, UploadError::NoVehicle);
        };
        let total = items.len();
        let now = Instant::now().into_std();
        match Upload::start(items.clone(), self.own(), sys, comp, self.config.mission, now) {
            Err(e) => refuse(self, e),
            Ok((upload, count)) => {
                self.shared.update(|s| s.upload = Some(UploadStatus::new(id, total)));
                let job = Job::Upload {
                    upload,
                    verify: self.config.verify,
                    skip_home: autopilot == Autopilot::ArduPilot,
                };
                self.upload = Some(Running { id, job });
                self.send(io, &count);
                self.event(LinkEvent::UploadProgress { id, sent: 0, total });
            }
        }
    }

    fn upload_timeout(&mut self, io: &mut Io) {
        let now = Instant::now().into_std();
        let Some(run) = self.upload.as_mut() else { return };
        let (send, ended) = run.timeout(now);
        let run = &*run;
        self.shared.update(|s| run.sync(s));
        if let Some(msg) = send {
            self.send(io, &msg);
        }
        if let Some(e) = ended {
            self.finish(io, e);
        }
    }

    /// A command from a handle (other than shutdown).
    fn command(&mut self, io: &mut Io, cmd: Command) {
        match cmd {
            // `run` stops on it.
            Command::Shutdown => {}
            Command::Upload { id, items } => self.start_upload(io, id, items),
            Command::Download { id, mission_type } => self.start_download(io, id, mission_type),
            Command::SetJumpLimit(kmh) => self.tracker.config.max_speed_kmh = kmh,
            Command::CancelUpload => {
                if let Some(run) = &self.upload {
                    let msg = match &run.job {
                        Job::Upload { upload, .. } => Some(upload.cancel_message()),
                        _ => None,
                    };
                    let e = run.fail(UploadError::Cancelled);
                    if let Some(msg) = msg {
                        self.send(io, &msg);
                    }
                    self.finish(io, e);
                }
            }
        }
    }

    /// A TCP connection attempt ended: the link reads and writes the new
    /// stream and says who we are, or the error is shown and the attempt is
    /// retried at the returned time.
    fn connected(&mut self, io: &mut Io, res: std::io::Result<TcpStream>) -> Option<Instant> {
        if let Io::Tcp {
            read, write, decoder, ..
        } = io
        {
            match res {
                Ok(stream) => {
                    let _ = stream.set_nodelay(true);
                    let local = stream.local_addr().ok();
                    let peer = stream.peer_addr().ok();
                    let (r, mut w) = stream.into_split();
                    let (tx, mut rx) = mpsc::channel::<Vec<u8>>(256);
                    tokio::spawn(async move {
                        while let Some(b) = rx.recv().await {
                            if w.write_all(&b).await.is_err() {
                                break;
                            }
                        }
                    });
                    *read = Some(r);
                    *write = Some(tx);
                    *decoder = StreamDecoder::default();
                    self.shared.update(|s| {
                        s.local_addr = local;
                        s.peer = peer;
                        s.transport_error = None;
                    });
                    // Say who we are at once.
                    self.send(io, &gcs_heartbeat());
                }
                Err(e) => {
                    let why = format!("TCP: {e}");
                    self.shared.update(|s| s.transport_error = Some(why.clone()));
                    self.event(LinkEvent::TransportError(why));
                    return Some(Instant::now() + self.config.reconnect_period);
                }
            }
        }
        None
    }

    /// The lost deadline passed: the vehicle is lost unless it was heard
    /// from since.
    fn check_lost(&mut self) {
        self.lost_deadline = None;
        let now = Instant::now().into_std();
        let lost_after = self.config.lost_after;
        let tracker = &self.tracker;
        if self.shared.update(|s| tracker.check_lost(s, now, lost_after)) {
            self.event(LinkEvent::Lost);
        }
    }

    fn upload_deadline(&self) -> Option<Instant> {
        self.upload.as_ref().map(|r| Instant::from_std(r.deadline()))
    }
}

/// A TCP connection attempt to `target`, given up after the reconnect
/// period (at least 2 s).
fn connect(target: String, reconnect_period: Duration) -> Connecting {
    let limit = reconnect_period.max(Duration::from_secs(2));
    Box::pin(async move {
        match tokio::time::timeout(limit, TcpStream::connect(target)).await {
            Ok(r) => r,
            Err(_) => Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                "connection timed out",
            )),
        }
    })
}

fn reset(sleep: &mut Pin<&mut Sleep>, at: Option<Instant>) {
    // A far deadline stands for "none"; the branch is disabled meanwhile.
    let at = at.unwrap_or_else(|| Instant::now() + Duration::from_secs(86_400));
    if sleep.deadline() != at {
        sleep.as_mut().reset(at);
    }
}

/// Runs the link until shutdown or until every handle is gone.
pub(crate) async fn run(
    mut io: Io,
    config: LinkConfig,
    shared: Arc<Shared>,
    mut commands: mpsc::UnboundedReceiver<Command>,
    notify: Notifier,
) {
    let mut core = Core {
        tracker: Tracker::new(config.tracker),
        encoder: Encoder::new(config.tracker.own_system, config.component_id).signed(config.signing.clone()),
        config,
        shared,
        notify,
        upload: None,
        decoded: Decoded::default(),
        last_event: None,
        lost_deadline: None,
    };
    let mut heartbeat = tokio::time::interval(core.config.heartbeat_period);
    heartbeat.set_missed_tick_behavior(MissedTickBehavior::Skip);
    let lost = tokio::time::sleep(Duration::from_secs(86_400));
    tokio::pin!(lost);
    let upload_timer = tokio::time::sleep(Duration::from_secs(86_400));
    tokio::pin!(upload_timer);
    let retry = tokio::time::sleep(Duration::ZERO);
    tokio::pin!(retry);
    let mut buf = vec![0u8; 65_536];
    let mut connecting: Option<Connecting> = None;

    loop {
        reset(&mut lost, core.lost_deadline);
        reset(&mut upload_timer, core.upload_deadline());
        let tcp_idle = connecting.is_none() && matches!(&io, Io::Tcp { read: None, .. });
        tokio::select! {
            biased;
            cmd = commands.recv() => match cmd {
                None | Some(Command::Shutdown) => break,
                Some(cmd) => core.command(&mut io, cmd),
            },
            res = maybe(connecting.as_mut()) => {
                connecting = None;
                if let Some(at) = core.connected(&mut io, res) {
                    retry.as_mut().reset(at);
                }
            },
            () = &mut retry, if tcp_idle => {
                if let Io::Tcp { target, .. } = &io {
                    connecting = Some(connect(target.clone(), core.config.reconnect_period));
                }
            },
            () = &mut lost, if core.lost_deadline.is_some() => core.check_lost(),
            () = &mut upload_timer, if core.upload.is_some() => core.upload_timeout(&mut io),
            _ = heartbeat.tick() => {
                if io.can_send() {
                    core.send(&mut io, &gcs_heartbeat());
                }
            },
            // Last: a flood of input must not starve the timers above.
            incoming = io.recv(&mut buf) => match incoming {
                Incoming::Datagram(n, from) => core.on_bytes(&mut io, n, from, &buf),
                Incoming::Chunk(n) => core.on_bytes(&mut io, n, None, &buf),
                Incoming::Transient(why) => {
                    core.shared.update(|s| s.transport_error = Some(why));
                }
                Incoming::Closed(why) => {
                    core.shared.update(|s| s.transport_error = Some(why.clone()));
                    core.event(LinkEvent::TransportError(why));
                    match &mut io {
                        Io::Tcp { read, write, .. } => {
                            *read = None;
                            *write = None;
                            retry.as_mut().reset(Instant::now() + core.config.reconnect_period);
                        }
                        _ => break,
                    }
                }
            },
        }
    }
    if let Some(run) = &core.upload {
        let e = run.fail(UploadError::LinkClosed);
        core.finish(&mut io, e);
    }
    core.shared.update(|s| s.closed = true);
    core.event(LinkEvent::Closed);
}
