//! The vehicle link as the console's state sees it (no I/O): a copy of the
//! link's state taken by the runtime, the upload prompt, the upload's
//! progress and result, and which plan the vehicle holds.
//!
//! `u` builds the route's waypoints of the plan in force (in fly mode the
//! flight's remaining plan from the UAV's cell, else the current best
//! path; the route and waypoints `w` writes, [`App::plan_to_write`]) and
//! their mission items as `wxplan upload` sends them (for ArduPilot home
//! first), and opens a prompt with the waypoint count and the first and
//! last waypoint;
//! only `y` or `enter` there sends them ([`LinkEffect::Upload`]), any other
//! key cancels. After an accepted upload, a plan in force that differs from
//! the one uploaded is said: the vehicle holds an older plan, `u` uploads.

use std::time::{Duration, Instant};

use super::{App, Effect, Mode};
use wxplan_core::grid::vehicle::{self, Placement, ToGo};
use wxplan_link::items::route_items;
use wxplan_link::{Connection, LinkState, UploadItem};

/// The link's state as last copied, with the ages the copy was taken at
/// (so the views stay pure functions of the app).
#[derive(Debug, Clone)]
pub struct LinkSnapshot {
    pub state: LinkState,
    /// Seconds since the last message from the vehicle, and since its last
    /// heartbeat, when the copy was taken.
    pub message_age_s: Option<f64>,
    pub heartbeat_age_s: Option<f64>,
    /// Seconds since the last refused position.
    pub jump_age_s: Option<f64>,
}

impl LinkSnapshot {
    /// A copy of `state` with its ages at `now`.
    pub fn at(state: LinkState, now: Instant) -> LinkSnapshot {
        let mut s = LinkSnapshot {
            state,
            message_age_s: None,
            heartbeat_age_s: None,
            jump_age_s: None,
        };
        s.retime(now);
        s
    }

    /// The same copy with its ages at `now` (the runtime's tick: ages go
    /// on counting while nothing arrives).
    pub fn retime(&mut self, now: Instant) {
        let secs = |d: Option<Duration>| d.map(|d| d.as_secs_f64());
        self.message_age_s = secs(self.state.message_age(now));
        self.heartbeat_age_s = secs(self.state.heartbeat_age(now));
        self.jump_age_s = self
            .state
            .jump
            .as_ref()
            .map(|j| now.saturating_duration_since(j.received).as_secs_f64());
    }
}

/// The link's heartbeat timeout when none is given (the link's default).
pub const LOST_AFTER_S: f64 = 3.0;

/// A change of the link worth keeping for the flight's events list.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkNote {
    /// The flight it happened in (its id) and the flight's time then (h).
    pub flight: Option<(u64, f64)>,
    pub kind: LinkNoteKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkNoteKind {
    /// No heartbeat for the timeout.
    Lost,
    /// Heartbeats again, after this many seconds without one.
    Regained { after_s: f64 },
}

/// What the prompt offers to send.
#[derive(Debug, Clone, PartialEq)]
pub struct UploadPrompt {
    /// The mission items, as the vehicle gets them.
    pub items: Vec<UploadItem>,
    /// The route's waypoints (lat, lon, altitude in m AMSL).
    pub waypoints: Vec<(f64, f64, f64)>,
    /// The items begin with home (ArduPilot keeps item 0 for it).
    pub home_first: bool,
    /// The planned grid path the items come from.
    pub path: Vec<usize>,
    /// The checks before the upload (`wxplan_link::preflight`), shown on
    /// the prompt. The prompt is the confirmation to replace a mission in
    /// flight, so an armed vehicle is a warning here, not a refusal.
    pub checks: Vec<wxplan_link::preflight::Check>,
}

/// An upload under way or finished.
#[derive(Debug, Clone, PartialEq)]
pub enum UploadPhase {
    Sending { id: u64, sent: usize, total: usize },
    Accepted { count: usize, resent: u32 },
    Failed(String),
}

/// The console's side of the link.
#[derive(Debug, Clone)]
pub struct LinkView {
    /// The address as given (`udpin:127.0.0.1:14550`).
    pub addr: String,
    pub snap: Option<LinkSnapshot>,
    pub prompt: Option<UploadPrompt>,
    pub upload: Option<UploadPhase>,
    /// The path of the last accepted upload.
    pub uploaded: Option<Vec<usize>>,
    /// The path of the upload under way.
    sending: Option<Vec<usize>>,
    /// No heartbeat for this long (s): the link is lost and the vehicle's
    /// position stale, by the console's clock.
    pub lost_after_s: f64,
    /// Losses and reconnects, oldest first.
    pub notes: Vec<LinkNote>,
}

impl LinkView {
    pub fn new(addr: &str) -> LinkView {
        LinkView {
            addr: addr.to_string(),
            snap: None,
            prompt: None,
            upload: None,
            uploaded: None,
            sending: None,
            lost_after_s: LOST_AFTER_S,
            notes: Vec::new(),
        }
    }

    pub fn state(&self) -> Option<&LinkState> {
        self.snap.as_ref().map(|s| &s.state)
    }

    /// The connection as the console's clock sees it: a vehicle whose last
    /// heartbeat is `lost_after_s` old is lost, even before the link's own
    /// timer says so.
    pub fn connection(&self) -> Connection {
        let Some(snap) = &self.snap else {
            return Connection::Waiting;
        };
        match snap.state.connection {
            Connection::Connected if snap.heartbeat_age_s.is_some_and(|a| a >= self.lost_after_s) => Connection::Lost,
            c => c,
        }
    }

    /// The link is lost: the vehicle's position, track and time to go are
    /// as they were at its last message, not as they are.
    pub fn stale(&self) -> bool {
        self.connection() == Connection::Lost
    }

    /// Seconds since the last heartbeat while lost.
    pub fn lost_for_s(&self) -> Option<f64> {
        self.stale().then(|| self.snap.as_ref()?.heartbeat_age_s).flatten()
    }
}

/// What the link side asks the runtime for.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkEffect {
    Upload(Vec<UploadItem>),
}

/// What reaches the app from the link side.
#[derive(Debug, Clone)]
pub enum LinkAction {
    /// A fresh copy of the link's state.
    State(Box<LinkSnapshot>),
    /// The runtime's clock: the copy's ages at this instant.
    Tick(Instant),
    /// The runtime started the upload under this id.
    UploadStarted {
        id: u64,
        total: usize,
    },
    UploadProgress {
        id: u64,
        sent: usize,
        total: usize,
    },
    UploadFinished {
        id: u64,
        result: Result<(usize, u32), String>,
    },
    /// The prompt's answer.
    Confirm(bool),
}

impl App {
    /// The grid and the path of the plan in force: in fly mode the
    /// flight's remaining plan, else the current run's best path.
    pub fn plan_in_force(&self) -> Option<(&wxplan_core::grid::PlanningGrid, &[usize])> {
        match self.flight() {
            Some(s) => Some((s.grid.as_ref(), s.remaining.as_slice())),
            None => Some((self.grid.as_deref()?, self.run.best.as_ref()?.path.as_slice())),
        }
        .filter(|(_, p)| p.len() >= 2)
    }

    /// Where the vehicle is on the map in force, if it has a position.
    pub fn vehicle_placement(&self) -> Option<Placement> {
        let fix = self.link.as_ref()?.state()?.position?;
        Some(vehicle::place(self.map_grid()?, fix.lat, fix.lon))
    }

    /// Distance and time to go along the plan in force, from the vehicle.
    pub fn vehicle_to_go(&self) -> Option<ToGo> {
        let fix = self.link.as_ref()?.state()?.position?;
        let (grid, path) = self.plan_in_force()?;
        vehicle::to_go(grid, path, fix.lat, fix.lon)
    }

    /// Whether the vehicle flies an accepted upload that is not the plan in force.
    pub fn vehicle_plan_is_older(&self) -> bool {
        let Some(up) = self.link.as_ref().and_then(|l| l.uploaded.as_ref()) else {
            return false;
        };
        self.plan_in_force().is_some_and(|(_, p)| p != up.as_slice())
    }

    /// `u`: the prompt, or why there is none.
    pub(super) fn upload_command(&mut self) -> Vec<Effect> {
        let why = match &self.link {
            None => Some("no vehicle link: start the console with --link ADDR".to_string()),
            Some(l) if matches!(l.upload, Some(UploadPhase::Sending { .. })) => {
                Some("an upload is under way".to_string())
            }
            Some(l) => match l.state() {
                Some(s) if s.connected() => None,
                Some(s) if s.connection == Connection::Lost => Some("the vehicle link is lost: nothing sent".into()),
                _ => Some(format!("no vehicle on {} yet: nothing sent", l.addr)),
            },
        };
        if let Some(why) = why {
            self.message = Some(why);
            return vec![];
        }
        let autopilot = self
            .link
            .as_ref()
            .and_then(|l| l.state()?.vehicle.as_ref().map(|v| v.autopilot))
            .unwrap_or(wxplan_link::Autopilot::Other(0));
        let prompt = match self.upload_prompt(autopilot) {
            Ok(p) => p,
            Err(e) => {
                self.message = Some(format!("nothing to upload: {e}"));
                return vec![];
            }
        };
        if let Some(l) = self.link.as_mut() {
            l.prompt = Some(prompt);
        }
        self.mode = Mode::Confirm;
        vec![]
    }

    /// The route's waypoints of the plan in force and their mission items
    /// for `autopilot`, or why there are none (one line).
    pub fn upload_prompt(&self, autopilot: wxplan_link::Autopilot) -> Result<UploadPrompt, String> {
        let (p, plan) = self.made_plan(false, None)?;
        let waypoints = plan.waypoints.items.iter().map(|w| (w.lat, w.lon, w.amsl_m)).collect();
        let items = route_items(&plan, autopilot);
        let facts = wxplan_link::preflight::PlanFacts::of(&plan);
        let checks = match self.link.as_ref().and_then(|l| l.snap.as_ref()) {
            Some(s) => wxplan_link::preflight::checks(&s.state, &facts, true, s.heartbeat_age_s),
            None => Vec::new(),
        };
        Ok(UploadPrompt {
            home_first: items.len() > plan.waypoints.items.len(),
            items,
            waypoints,
            path: p.path,
            checks,
        })
    }

    /// Says a change of the connection (`was`: the connection and the
    /// heartbeat's age before the new copy or tick) on the message line,
    /// and keeps a loss or a reconnect for the flight's events list.
    fn link_changed(&mut self, (was, gap_s): (Connection, Option<f64>)) {
        let flight = self
            .fly
            .as_ref()
            .map(|f| (f.id, f.snap.as_ref().map_or(0.0, |s| s.t_h)));
        let Some(l) = self.link.as_mut() else {
            return;
        };
        let now = l.connection();
        if was == now {
            return;
        }
        let note = |kind| LinkNote { flight, kind };
        self.message = Some(match now {
            Connection::Connected if was == Connection::Lost => {
                let after_s = gap_s.unwrap_or(0.0);
                l.notes.push(note(LinkNoteKind::Regained { after_s }));
                format!("vehicle link regained after {after_s:.0} s without a heartbeat")
            }
            Connection::Connected => match l.state().and_then(|s| s.vehicle.as_ref()) {
                Some(v) => format!(
                    "vehicle connected: system {} ({} {})",
                    v.system_id,
                    v.autopilot.name(),
                    v.kind
                ),
                None => "vehicle connected".into(),
            },
            Connection::Lost => {
                l.notes.push(note(LinkNoteKind::Lost));
                format!(
                    "vehicle link LOST: no heartbeat for {:.0} s; its position is stale",
                    l.lost_after_s
                )
            }
            Connection::Waiting => String::new(),
        });
    }

    pub(super) fn link_action(&mut self, a: LinkAction) -> Vec<Effect> {
        let Some(l) = self.link.as_mut() else {
            return vec![];
        };
        match a {
            LinkAction::State(s) => {
                let was = (l.connection(), l.snap.as_ref().and_then(|s| s.heartbeat_age_s));
                l.snap = Some(*s);
                self.link_changed(was);
                // A live flight follows the vehicle.
                return self.forward_fix().into_iter().collect();
            }
            LinkAction::Tick(now) => {
                let was = (l.connection(), l.snap.as_ref().and_then(|s| s.heartbeat_age_s));
                if let Some(s) = l.snap.as_mut() {
                    s.retime(now);
                }
                self.link_changed(was);
            }
            LinkAction::Confirm(yes) => {
                self.mode = Mode::Normal;
                let Some(p) = l.prompt.take() else {
                    return vec![];
                };
                if !yes {
                    self.message = Some("upload cancelled: nothing sent".into());
                    return vec![];
                }
                let n = p.items.len();
                l.sending = Some(p.path);
                l.upload = Some(UploadPhase::Sending {
                    id: 0,
                    sent: 0,
                    total: n,
                });
                self.message = Some(format!("uploading {n} mission items to the vehicle"));
                return vec![Effect::Link(LinkEffect::Upload(p.items))];
            }
            LinkAction::UploadStarted { id, total } => {
                l.upload = Some(UploadPhase::Sending { id, sent: 0, total });
            }
            LinkAction::UploadProgress { id, sent, total } => {
                if matches!(l.upload, Some(UploadPhase::Sending { id: i, .. }) if i == id) {
                    l.upload = Some(UploadPhase::Sending { id, sent, total });
                }
            }
            LinkAction::UploadFinished { id, result } => {
                if !matches!(l.upload, Some(UploadPhase::Sending { id: i, .. }) if i == id) {
                    return vec![];
                }
                match result {
                    Ok((count, resent)) => {
                        l.uploaded = l.sending.take();
                        l.upload = Some(UploadPhase::Accepted { count, resent });
                        self.message = Some(format!("upload accepted by the vehicle: {count} mission items"));
                    }
                    Err(e) => {
                        l.sending = None;
                        self.message = Some(format!("upload failed: {e}"));
                        l.upload = Some(UploadPhase::Failed(e));
                    }
                }
            }
        }
        vec![]
    }
}
