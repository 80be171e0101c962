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
use super::runtime::TIMED_OUT;
use super::script::Problem;
use crate::app::Action;
use crate::app::link::{LinkAction, LinkEffect, LinkSnapshot};
use crate::link::{Link, LinkAddr, LinkConfig, LinkError, LinkEvent, LinkState};
use crate::mission::Mission;

/// How long `wait-link` waits for a vehicle before it warns.
pub const WAIT_LINK: Duration = Duration::from_secs(30);
/// How long `wait-upload` waits for the vehicle's answer before it warns
/// (the protocol's own timeouts end an upload well before).
pub const WAIT_UPLOAD: Duration = Duration::from_secs(120);

/// The wind the jump limit takes before a grid exists (km/h).
pub const WIND_BEFORE_GRID_KMH: f64 = 150.0;

/// A running link.
pub struct LinkSide {
    link: Link,
    airspeed_kmh: f64,
    /// The wind the jump limit was last set with (km/h).
    wind_kmh: f64,
}

impl LinkSide {
    /// Starts the link; its events arrive on `tx` as [`Msg::Link`]. The
    /// jump limit is twice the mission's airspeed plus `max_wind_kmh`
    /// (until [`LinkSide::follow_grid`] sets it from the grid in force).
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
        Ok(LinkSide {
            link,
            airspeed_kmh: mission.uav.airspeed_kmh,
            wind_kmh: max_wind_kmh,
        })
    }

    /// Keeps the jump limit at twice the airspeed plus the strongest wind
    /// of `grid`, the grid in force (the flight's product in fly mode).
    /// The strongest wind anywhere on the map, not the wind at the
    /// vehicle's cell: between two fixes the vehicle may have crossed
    /// stronger wind than either end has, and a real fix refused is worse
    /// than a jump let through by a few tens of km/h.
    pub fn follow_grid(&mut self, grid: &crate::grid::PlanningGrid) {
        let wind = crate::link::live::max_wind_kmh(grid);
        if (wind - self.wind_kmh).abs() > 0.5 {
            self.wind_kmh = wind;
            self.link.set_jump_limit(self.airspeed_kmh, wind);
        }
    }

    /// The wind (km/h) the jump limit takes now.
    pub fn jump_wind_kmh(&self) -> f64 {
        self.wind_kmh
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
    /// `wait-link`: until a vehicle is connected, then its state on screen.
    /// An error with no link, or when the script's time runs out first; a
    /// warning when no vehicle is heard within [`WAIT_LINK`].
    pub fn wait_link(&mut self) -> Option<Problem> {
        self.settle();
        let Some(side) = &self.link else {
            return Some(Problem::Fail("wait-link: no vehicle link (--link ADDR)".into()));
        };
        let left = self.time_left();
        let bound = left.map_or(WAIT_LINK, |l| l.min(WAIT_LINK));
        let r = side.wait_connected(bound);
        let snap = side.snapshot();
        self.dispatch(Action::Link(LinkAction::State(Box::new(snap))));
        self.settle();
        match r {
            Ok(_) => None,
            Err(_) if left.is_some_and(|l| l < WAIT_LINK) => Some(Problem::Fail(format!("wait-link: {TIMED_OUT}"))),
            Err(s) => Some(Problem::Warn(format!(
                "wait-link: no heartbeat from a vehicle on {} within {} s{}",
                s.addr,
                WAIT_LINK.as_secs(),
                s.transport_error.map(|e| format!(" ({e})")).unwrap_or_default()
            ))),
        }
    }

    /// `wait-upload`: until the upload under way has its answer (the link
    /// gives up by itself after its retries), then the result on screen.
    /// An error with no link or no upload (as a flight wait with no
    /// flight), or when the script's time runs out first.
    pub fn wait_upload(&mut self) -> Option<Problem> {
        use crate::app::link::UploadPhase;
        self.settle();
        let Some(side) = &self.link else {
            return Some(Problem::Fail("wait-upload: no vehicle link (--link ADDR)".into()));
        };
        let id = match self.app.link.as_ref().and_then(|l| l.upload.clone()) {
            Some(UploadPhase::Sending { id, .. }) => id,
            // Already answered.
            Some(_) => return None,
            None => return Some(Problem::Fail("wait-upload: no upload (u, then y)".into())),
        };
        let done = |s: &LinkState| s.closed || s.upload.as_ref().is_some_and(|u| u.id == id && u.result.is_some());
        // The protocol's own timeouts end an upload; this bound only stops a hang.
        let bound = self.time_left().map_or(WAIT_UPLOAD, |l| l.min(WAIT_UPLOAD));
        let r = side.link().wait_until(bound, done);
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
        match r {
            Ok(_) => None,
            Err(_) if bound < WAIT_UPLOAD => Some(Problem::Fail(format!("wait-upload: {TIMED_OUT}"))),
            Err(_) => Some(Problem::Warn(format!(
                "wait-upload: no answer within {} s",
                WAIT_UPLOAD.as_secs()
            ))),
        }
    }
}
