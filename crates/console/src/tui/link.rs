//! The console's side of the vehicle link (`wxplan tui --link ADDR`).
//!
//! The link runs on its own thread with its own tokio runtime
//! ([`wxplan_link`]); here it is plain data and channels. Each link event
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
use wxplan_core::mission::Mission;
use wxplan_link::{Link, LinkAddr, LinkConfig, LinkError, LinkEvent, LinkState};

/// The wind the jump limit takes before a grid exists (km/h).
pub const WIND_BEFORE_GRID_KMH: f64 = 150.0;

/// A running link.
pub struct LinkSide {
    link: Link,
    airspeed_kmh: f64,
    /// The wind the jump limit was last set with (km/h).
    wind_kmh: f64,
    /// No heartbeat for this long: lost.
    lost_after: Duration,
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
        let lost_after = config.lost_after;
        let link = Link::start_with(config, move |e| {
            let _ = tx.send(Msg::Link(e));
        })?;
        Ok(LinkSide {
            link,
            airspeed_kmh: mission.uav.airspeed_kmh,
            wind_kmh: max_wind_kmh,
            lost_after,
        })
    }

    /// Keeps the jump limit at twice the airspeed plus the strongest wind
    /// of `grid`, the grid in force (the flight's product in fly mode).
    /// The strongest wind anywhere on the map, not the wind at the
    /// vehicle's cell: between two fixes the vehicle may have crossed
    /// stronger wind than either end has, and a real fix refused is worse
    /// than a jump let through by a few tens of km/h.
    pub fn follow_grid(&mut self, grid: &wxplan_core::grid::PlanningGrid) {
        let wind = wxplan_core::grid::vehicle::max_wind_kmh(grid);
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

    /// The heartbeat timeout the link declares the vehicle lost after.
    pub fn lost_after(&self) -> Duration {
        self.lost_after
    }

    /// The link's state now, as the app keeps it (ages by the real clock).
    pub fn snapshot(&self) -> LinkSnapshot {
        self.snapshot_at(Instant::now())
    }

    /// The link's state with its ages at `now` (the runtime's clock).
    pub fn snapshot_at(&self, now: Instant) -> LinkSnapshot {
        LinkSnapshot::at(self.link.state(), now)
    }

    /// The actions one link event brings, its ages at `now`.
    pub fn on_event(&self, e: LinkEvent, now: Instant) -> Vec<Action> {
        let mut v = vec![Action::Link(LinkAction::State(Box::new(self.snapshot_at(now))))];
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
