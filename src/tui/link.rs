//! The console's side of the vehicle link (`wxplan tui --link ADDR`).
//!
//! The link runs on its own thread with its own tokio runtime
//! ([`crate::link`]); here it is plain data and channels. Each link event
//! becomes a [`Msg::Link`] on the console's one channel; the runtime then
//! copies the link's state into the app ([`LinkAction::State`]) and turns
//! upload events into actions. An upload starts only from the prompt's
//! confirmation ([`LinkEffect::Upload`]).
//!
//! ```text
//! link thread (tokio) --LinkEvent--> Msg::Link --> Runtime --> LinkAction --> update
//! update --LinkEffect::Upload--> Runtime --> Link::upload
//! ```

use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

use super::Msg;
use crate::app::Action;
use crate::app::link::{LinkAction, LinkEffect, LinkSnapshot};
use crate::link::{Link, LinkAddr, LinkConfig, LinkError, LinkEvent, LinkState};
use crate::mission::Mission;

/// How long `wait-link` waits for a vehicle before it warns.
pub const WAIT_LINK: Duration = Duration::from_secs(30);

/// A running link.
pub struct LinkSide {
    link: Link,
}

impl LinkSide {
    /// Starts the link; its events arrive on `tx` as [`Msg::Link`]. The
    /// jump limit is twice the mission's airspeed plus `max_wind_kmh`.
    pub fn start(
        addr: LinkAddr,
        target_system: Option<u8>,
        mission: &Mission,
        max_wind_kmh: f64,
        tx: Sender<Msg>,
    ) -> Result<LinkSide, LinkError> {
        let config = LinkConfig::new(addr)
            .target_system(target_system)
            .jump_limit(mission.uav.airspeed_kmh, max_wind_kmh);
        let link = Link::start_with(config, move |e| {
            let _ = tx.send(Msg::Link(e));
        })?;
        Ok(LinkSide { link })
    }

    pub fn link(&self) -> &Link {
        &self.link
    }

    /// The link's state now, as the app keeps it.
    pub fn snapshot(&self) -> LinkSnapshot {
        LinkSnapshot::at(self.link.state(), Instant::now())
    }

    /// The actions one link event brings.
    pub fn on_event(&self, e: LinkEvent) -> Vec<Action> {
        let mut v = vec![Action::Link(LinkAction::State(Box::new(self.snapshot())))];
        match e {
            LinkEvent::UploadProgress { id, sent, total } => {
                v.push(Action::Link(LinkAction::UploadProgress { id, sent, total }));
            }
            LinkEvent::UploadFinished { id, result } => {
                let result = result.map(|r| (r.count, r.resent)).map_err(|e| e.to_string());
                v.push(Action::Link(LinkAction::UploadFinished { id, result }));
            }
            _ => {}
        }
        v
    }

    /// Carries out a link effect; the action that follows.
    pub fn apply(&self, e: LinkEffect) -> Action {
        match e {
            LinkEffect::Upload(items) => {
                let total = items.len();
                let id = self.link.upload(items);
                Action::Link(LinkAction::UploadStarted { id, total })
            }
        }
    }

    /// Blocks until a vehicle is connected, or `timeout` (then the state).
    #[allow(clippy::result_large_err)] // as Link::wait_until
    pub fn wait_connected(&self, timeout: Duration) -> Result<LinkState, LinkState> {
        self.link.wait_until(timeout, LinkState::connected)
    }
}

impl super::Runtime {
    /// `wait-link`: until a vehicle is connected, then its state on screen;
    /// a warning when there is no link or no vehicle within [`WAIT_LINK`].
    pub fn wait_link(&mut self) -> Option<String> {
        self.settle();
        let Some(side) = &self.link else {
            return Some("wait-link: no vehicle link (--link ADDR)".into());
        };
        let r = side.wait_connected(WAIT_LINK);
        let snap = side.snapshot();
        self.dispatch(Action::Link(LinkAction::State(Box::new(snap))));
        self.settle();
        match r {
            Ok(_) => None,
            Err(s) => Some(format!(
                "wait-link: no heartbeat from a vehicle on {} within {} s{}",
                s.addr,
                WAIT_LINK.as_secs(),
                s.transport_error.map(|e| format!(" ({e})")).unwrap_or_default()
            )),
        }
    }
}

impl super::Runtime {
    /// `wait-upload`: until the upload under way has its answer (the link
    /// gives up by itself after its retries), then the result on screen.
    pub fn wait_upload(&mut self) -> Option<String> {
        use crate::app::link::UploadPhase;
        self.settle();
        let Some(side) = &self.link else {
            return Some("wait-upload: no vehicle link (--link ADDR)".into());
        };
        let id = match self.app.link.as_ref().and_then(|l| l.upload.clone()) {
            Some(UploadPhase::Sending { id, .. }) => id,
            // Already answered.
            Some(_) => return None,
            None => return Some("wait-upload: no upload (u, then y)".into()),
        };
        let done = |s: &LinkState| s.closed || s.upload.as_ref().is_some_and(|u| u.id == id && u.result.is_some());
        // The protocol's own timeouts end an upload; this bound only stops a hang.
        let r = side.link().wait_until(Duration::from_secs(120), done);
        // The finishing event precedes the state that shows it: handle it.
        loop {
            self.settle();
            let sending = matches!(
                self.app.link.as_ref().and_then(|l| l.upload.as_ref()),
                Some(UploadPhase::Sending { .. })
            );
            if !sending || r.is_err() {
                break;
            }
            if self.recv_timeout(Duration::from_secs(5)) != super::Recv::Got {
                break;
            }
        }
        r.err().map(|_| "wait-upload: no answer within 120 s".to_string())
    }
}
