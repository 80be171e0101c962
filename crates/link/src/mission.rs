//! The MAVLink mission protocol, upload side, as a state machine without I/O.
//!
//! ```text
//! GCS                                   vehicle
//!  |-- MISSION_COUNT(n) --------------->|   timeout: resend the count
//!  |<-------- MISSION_REQUEST_INT(0) ---|   (a legacy MISSION_REQUEST is
//!  |-- MISSION_ITEM_INT(0) ------------>|    answered the same way)
//!  |            ...                     |   timeout: resend the last item
//!  |<-------- MISSION_REQUEST_INT(n-1) -|
//!  |-- MISSION_ITEM_INT(n-1) ---------->|
//!  |<-------- MISSION_ACK(result) ------|   accepted, or the vehicle's error
//! ```
//!
//! The timeouts and retries are the protocol's recommendation (1.5 s, 5
//! retries: mavlink.io, mission protocol, "Timeouts and Retries"). The vehicle
//! may re-request any item; it gets it again. A request for an item that does
//! not exist, or for another mission type, is ignored (and counted).

use std::fmt;
use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MISSION_ACK_DATA, MISSION_COUNT_DATA, MISSION_ITEM_INT_DATA, MavCmd, MavFrame, MavMessage, MavMissionResult,
    MavMissionType,
};

/// Altitude reference of a waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AltFrame {
    /// Metres above mean sea level (MAV_FRAME_GLOBAL).
    #[default]
    Amsl,
    /// Metres above the home position (MAV_FRAME_GLOBAL_RELATIVE_ALT).
    RelativeHome,
}

impl AltFrame {
    /// The frame MISSION_ITEM_INT carries. The `_INT` variants are
    /// deprecated (MAVLink, 2024): the plain frames are their synonyms in
    /// the integer messages, and what QGroundControl and WPL files use.
    pub fn mav_frame(self) -> MavFrame {
        match self {
            AltFrame::Amsl => MavFrame::MAV_FRAME_GLOBAL,
            AltFrame::RelativeHome => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
        }
    }
}

/// What an item tells the vehicle, and so which mission it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ItemCommand {
    /// MAV_CMD_NAV_WAYPOINT, in the flight plan (MAV_MISSION_TYPE_MISSION).
    #[default]
    Waypoint,
    /// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, one vertex of an
    /// exclusion polygon of `vertices` vertices (MAV_MISSION_TYPE_FENCE).
    FenceExclusionVertex { vertices: u16 },
}

impl ItemCommand {
    pub fn mission_type(self) -> MavMissionType {
        match self {
            ItemCommand::Waypoint => MavMissionType::MAV_MISSION_TYPE_MISSION,
            ItemCommand::FenceExclusionVertex { .. } => MavMissionType::MAV_MISSION_TYPE_FENCE,
        }
    }
}

/// One item to upload: a waypoint, or a vertex of a fence polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UploadItem {
    /// Degrees north.
    pub lat: f64,
    /// Degrees east.
    pub lon: f64,
    /// Metres, in `frame` (unused by fence vertices).
    pub alt_m: f64,
    pub frame: AltFrame,
    pub command: ItemCommand,
}

impl UploadItem {
    /// A waypoint.
    pub fn new(lat: f64, lon: f64, alt_m: f64, frame: AltFrame) -> UploadItem {
        UploadItem {
            lat,
            lon,
            alt_m,
            frame,
            command: ItemCommand::Waypoint,
        }
    }

    /// A vertex of an exclusion polygon of `vertices` vertices.
    pub fn fence_vertex(lat: f64, lon: f64, vertices: u16) -> UploadItem {
        UploadItem {
            lat,
            lon,
            alt_m: 0.0,
            frame: AltFrame::Amsl,
            command: ItemCommand::FenceExclusionVertex { vertices },
        }
    }

    /// Whether the coordinates can be sent (finite, in range).
    pub fn valid(&self) -> bool {
        self.lat.is_finite()
            && self.lon.is_finite()
            && self.alt_m.is_finite()
            && self.lat.abs() <= 90.0
            && self.lon.abs() <= 180.0
            && self.alt_m.abs() < 1.0e6
    }

    /// Degrees times 1e7, as MISSION_ITEM_INT carries them.
    pub fn lat_e7(&self) -> i32 {
        (self.lat * 1e7).round() as i32
    }

    pub fn lon_e7(&self) -> i32 {
        (self.lon * 1e7).round() as i32
    }

    /// The MISSION_ITEM_INT for sequence number `seq`.
    pub fn to_mavlink(&self, seq: u16, target_system: u8, target_component: u8) -> MISSION_ITEM_INT_DATA {
        let (command, param1, param4) = match self.command {
            // param1 hold time (s), param4 yaw: unchanged.
            ItemCommand::Waypoint => (MavCmd::MAV_CMD_NAV_WAYPOINT, 0.0, f32::NAN),
            // param1 the polygon's vertex count.
            ItemCommand::FenceExclusionVertex { vertices } => {
                (MavCmd::MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, vertices as f32, 0.0)
            }
        };
        MISSION_ITEM_INT_DATA {
            param1,
            param2: 0.0, // acceptance radius: the autopilot's default
            param3: 0.0, // pass through
            param4,
            x: self.lat_e7(),
            y: self.lon_e7(),
            z: self.alt_m as f32,
            seq,
            command,
            target_system,
            target_component,
            frame: self.frame.mav_frame(),
            current: 0,
            autocontinue: 1,
            mission_type: self.command.mission_type(),
        }
    }
}

/// Timeouts and retries of the protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionTiming {
    /// How long to wait for the vehicle's next request (or ack) before resending.
    pub timeout: Duration,
    /// How many times a message is resent before the upload fails.
    pub retries: u32,
}

impl Default for MissionTiming {
    fn default() -> Self {
        MissionTiming {
            timeout: Duration::from_millis(1500),
            retries: 5,
        }
    }
}

/// What an accepted upload did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UploadReport {
    /// Items in the mission.
    pub count: usize,
    /// Messages resent after a timeout.
    pub resent: u32,
    /// Items the vehicle asked for again (its own retries).
    pub rerequested: u32,
    /// Read back and found equal, item by item.
    pub verified: bool,
}

/// Why an upload did not end in MAV_MISSION_ACCEPTED. Each displays as one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UploadError {
    #[error("no vehicle: nothing has sent a heartbeat on this link")]
    NoVehicle,
    #[error("nothing to upload: the mission has no waypoints")]
    Empty,
    #[error("{0} waypoints: MAVLink missions hold at most 65535")]
    TooMany(usize),
    #[error("mission item {0} (from 0) has coordinates out of range")]
    BadItem(usize),
    #[error("an upload is already in progress")]
    Busy,
    #[error(
        "timeout: the vehicle did not request any item after {tries} MISSION_COUNT messages {timeout_s:.1} s apart"
    )]
    NoRequest { tries: u32, timeout_s: f64 },
    #[error(
        "timeout: the vehicle stopped answering after item {last} of {count} ({tries} tries {timeout_s:.1} s apart)"
    )]
    Stalled {
        last: usize,
        count: usize,
        tries: u32,
        timeout_s: f64,
    },
    #[error(
        "timeout: all {count} items were sent but no MISSION_ACK addressed to us came ({tries} tries {timeout_s:.1} s apart)"
    )]
    NoAck { count: usize, tries: u32, timeout_s: f64 },
    #[error("denied by the vehicle: {}", result_words(*.0))]
    Denied(MavMissionResult),
    #[error(
        "the vehicle answered MAV_MISSION_ACCEPTED after only {sent} of {count} items were requested and sent: not an upload"
    )]
    EarlyAck { sent: usize, count: usize },
    #[error(
        "timeout: the vehicle did not answer {what} ({tries} tries {timeout_s:.1} s apart, {got} of {count} items read)"
    )]
    NoAnswer {
        what: String,
        got: usize,
        count: usize,
        tries: u32,
        timeout_s: f64,
    },
    #[error("timeout: the download did not finish within {timeout_s:.0} s ({got} of {count} items read)")]
    DownloadDeadline { got: usize, count: usize, timeout_s: f64 },
    #[error("read-back: the vehicle holds {got} items, {sent} were uploaded")]
    CountDiffers { got: usize, sent: usize },
    #[error("read-back: item {seq} (from 0) differs: {what}")]
    ItemDiffers { seq: usize, what: String },
    #[error("read-back abandoned: another transfer was started before it ended")]
    Superseded,
    #[error("timeout: the upload did not finish within {timeout_s:.0} s ({sent} of {count} items sent)")]
    Deadline { sent: usize, count: usize, timeout_s: f64 },
    #[error("cancelled")]
    Cancelled,
    #[error("the link closed during the upload")]
    LinkClosed,
}

/// MAV_MISSION_RESULT as its name and what it means.
pub fn result_words(r: MavMissionResult) -> String {
    use MavMissionResult::*;
    let what = match r {
        MAV_MISSION_ACCEPTED => "mission accepted",
        MAV_MISSION_ERROR => "generic error, or not accepting mission commands now",
        MAV_MISSION_UNSUPPORTED_FRAME => "coordinate frame not supported",
        MAV_MISSION_UNSUPPORTED => "command not supported",
        MAV_MISSION_NO_SPACE => "mission items exceed storage space",
        MAV_MISSION_INVALID => "a parameter has an invalid value",
        MAV_MISSION_INVALID_PARAM1 => "param1 has an invalid value",
        MAV_MISSION_INVALID_PARAM2 => "param2 has an invalid value",
        MAV_MISSION_INVALID_PARAM3 => "param3 has an invalid value",
        MAV_MISSION_INVALID_PARAM4 => "param4 has an invalid value",
        MAV_MISSION_INVALID_PARAM5_X => "latitude (x) has an invalid value",
        MAV_MISSION_INVALID_PARAM6_Y => "longitude (y) has an invalid value",
        MAV_MISSION_INVALID_PARAM7 => "altitude (z) has an invalid value",
        MAV_MISSION_INVALID_SEQUENCE => "mission item received out of sequence",
        MAV_MISSION_DENIED => "not accepting mission commands from this ground station",
        MAV_MISSION_OPERATION_CANCELLED => "operation cancelled",
    };
    format!("{r:?} ({what})")
}

/// At most this many ignored messages are kept, to say why an upload failed.
pub const NOTES: usize = 8;

/// A line for a mission message from the vehicle that was not for this
/// transfer, or `None` for any other message.
pub fn describe(msg: &MavMessage) -> Option<String> {
    #[allow(deprecated)]
    let (name, ts, tc, mt) = match msg {
        MavMessage::MISSION_ACK(a) => ("MISSION_ACK", a.target_system, a.target_component, a.mission_type),
        MavMessage::MISSION_REQUEST_INT(r) => (
            "MISSION_REQUEST_INT",
            r.target_system,
            r.target_component,
            r.mission_type,
        ),
        MavMessage::MISSION_REQUEST(r) => ("MISSION_REQUEST", r.target_system, r.target_component, r.mission_type),
        MavMessage::MISSION_COUNT(c) => ("MISSION_COUNT", c.target_system, c.target_component, c.mission_type),
        MavMessage::MISSION_ITEM_INT(i) => ("MISSION_ITEM_INT", i.target_system, i.target_component, i.mission_type),
        _ => return None,
    };
    Some(format!("{name} ({mt:?}) addressed to {ts}/{tc}"))
}

/// Keeps the first [`NOTES`] lines.
pub(crate) fn keep_note(notes: &mut Vec<String>, line: String) {
    if notes.len() < NOTES {
        notes.push(line);
    }
}

/// Where an upload stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// MISSION_COUNT sent; waiting for the first request.
    Count,
    /// Items being requested; `last` is the item sent last.
    Items { last: u16 },
}

/// What the link must do after feeding the machine.
#[derive(Debug, Clone, PartialEq)]
// Built once per message and sent at once; boxing would only add an allocation.
#[allow(clippy::large_enum_variant)]
pub enum Action {
    /// Nothing (a message that is not for this upload).
    None,
    /// Send this message to the vehicle.
    Send(MavMessage),
    /// The upload ended.
    Done(Result<UploadReport, UploadError>),
}

/// One mission upload to one vehicle component.
#[derive(Debug, Clone)]
pub struct Upload {
    items: Vec<UploadItem>,
    mission_type: MavMissionType,
    /// Our system and component: the ack must be addressed to them.
    own: (u8, u8),
    target_system: u8,
    target_component: u8,
    timing: MissionTiming,
    phase: Phase,
    /// Resends of the message in force.
    tries: u32,
    deadline: Instant,
    sent: Vec<bool>,
    resent: u32,
    rerequested: u32,
    ignored: u32,
    notes: Vec<String>,
}

impl Upload {
    /// Checks the items and returns the machine and the MISSION_COUNT to
    /// send. `own` is our system and component id, `target_*` the vehicle's.
    /// The items' command says the mission type (all the same).
    pub fn start(
        items: Vec<UploadItem>,
        own: (u8, u8),
        target_system: u8,
        target_component: u8,
        timing: MissionTiming,
        now: Instant,
    ) -> Result<(Upload, MavMessage), UploadError> {
        if items.is_empty() {
            return Err(UploadError::Empty);
        }
        if items.len() > u16::MAX as usize {
            return Err(UploadError::TooMany(items.len()));
        }
        let mission_type = items[0].command.mission_type();
        if let Some(i) = items
            .iter()
            .position(|w| !w.valid() || w.command.mission_type() != mission_type)
        {
            return Err(UploadError::BadItem(i));
        }
        let n = items.len();
        let up = Upload {
            items,
            mission_type,
            own,
            target_system,
            target_component,
            timing,
            phase: Phase::Count,
            tries: 0,
            deadline: now + timing.timeout,
            sent: vec![false; n],
            resent: 0,
            rerequested: 0,
            ignored: 0,
            notes: Vec::new(),
        };
        let count = up.count_message();
        Ok((up, count))
    }

    pub fn count(&self) -> usize {
        self.items.len()
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Distinct items sent so far.
    pub fn items_sent(&self) -> usize {
        self.sent.iter().filter(|&&s| s).count()
    }

    /// Messages resent after a timeout so far.
    pub fn resent(&self) -> u32 {
        self.resent
    }

    /// Requests that were not for this upload (another mission type, an
    /// item that does not exist).
    pub fn ignored(&self) -> u32 {
        self.ignored
    }

    /// What was ignored, one line each (the first [`NOTES`]).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The mission type being uploaded.
    pub fn mission_type(&self) -> MavMissionType {
        self.mission_type
    }

    /// The vehicle's system and component.
    pub fn target(&self) -> (u8, u8) {
        (self.target_system, self.target_component)
    }

    /// The items being uploaded.
    pub fn items(&self) -> &[UploadItem] {
        &self.items
    }

    /// A message from the vehicle that the link did not pass on because it
    /// was addressed to someone else: noted, and otherwise ignored.
    pub fn on_foreign(&mut self, msg: &MavMessage) {
        if let Some(line) = describe(msg) {
            self.ignored += 1;
            keep_note(&mut self.notes, format!("ignored {line}"));
        }
    }

    fn ignore(&mut self, msg: &MavMessage) -> Action {
        self.on_foreign(msg);
        Action::None
    }

    /// When the machine wants [`Upload::on_timeout`].
    pub fn deadline(&self) -> Instant {
        self.deadline
    }

    fn count_message(&self) -> MavMessage {
        MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: self.items.len() as u16,
            target_system: self.target_system,
            target_component: self.target_component,
            mission_type: self.mission_type,
            opaque_id: 0,
        })
    }

    fn item_message(&self, seq: u16) -> MavMessage {
        MavMessage::MISSION_ITEM_INT(self.items[seq as usize].to_mavlink(
            seq,
            self.target_system,
            self.target_component,
        ))
    }

    /// The cancellation to send when the operator aborts.
    pub fn cancel_message(&self) -> MavMessage {
        MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: self.target_system,
            target_component: self.target_component,
            mavtype: MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
            mission_type: self.mission_type,
            opaque_id: 0,
        })
    }

    /// Feeds a message from the vehicle (already filtered to the vehicle's
    /// system and component, and addressed to our system or to everyone).
    /// Only what is addressed to our component, for this mission type, counts;
    /// an ACCEPTED before every item was requested and sent ends the upload
    /// as failed.
    pub fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Action {
        let (seq, mission_type, to) = match msg {
            MavMessage::MISSION_REQUEST_INT(r) => (r.seq, r.mission_type, (r.target_system, r.target_component)),
            // Legacy, answered as though it were MISSION_REQUEST_INT (mavlink.io).
            #[allow(deprecated)]
            MavMessage::MISSION_REQUEST(r) => (r.seq, r.mission_type, (r.target_system, r.target_component)),
            MavMessage::MISSION_ACK(a) => {
                if a.mission_type != self.mission_type || (a.target_system, a.target_component) != self.own {
                    return self.ignore(msg);
                }
                let sent = self.items_sent();
                let count = self.items.len();
                return Action::Done(match a.mavtype {
                    MavMissionResult::MAV_MISSION_ACCEPTED if sent < count => {
                        Err(UploadError::EarlyAck { sent, count })
                    }
                    MavMissionResult::MAV_MISSION_ACCEPTED => Ok(UploadReport {
                        count,
                        resent: self.resent,
                        rerequested: self.rerequested,
                        verified: false,
                    }),
                    other => Err(UploadError::Denied(other)),
                });
            }
            _ => return Action::None,
        };
        if mission_type != self.mission_type || seq as usize >= self.items.len() || (to.1 != 0 && to.1 != self.own.1) {
            return self.ignore(msg);
        }
        if self.sent[seq as usize] {
            self.rerequested += 1;
        }
        self.sent[seq as usize] = true;
        self.phase = Phase::Items { last: seq };
        self.tries = 0;
        self.deadline = now + self.timing.timeout;
        Action::Send(self.item_message(seq))
    }

    /// The deadline passed without an answer: resend, or give up.
    pub fn on_timeout(&mut self, now: Instant) -> Action {
        if self.tries >= self.timing.retries {
            let tries = self.tries + 1;
            let timeout_s = self.timing.timeout.as_secs_f64();
            return Action::Done(Err(match self.phase {
                Phase::Count => UploadError::NoRequest { tries, timeout_s },
                Phase::Items { .. } if self.items_sent() == self.items.len() => UploadError::NoAck {
                    count: self.items.len(),
                    tries,
                    timeout_s,
                },
                Phase::Items { last } => UploadError::Stalled {
                    last: last as usize + 1,
                    count: self.items.len(),
                    tries,
                    timeout_s,
                },
            }));
        }
        self.tries += 1;
        self.resent += 1;
        self.deadline = now + self.timing.timeout;
        Action::Send(match self.phase {
            Phase::Count => self.count_message(),
            Phase::Items { last } => self.item_message(last),
        })
    }
}

impl fmt::Display for UploadReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} items accepted", self.count)?;
        if self.resent > 0 || self.rerequested > 0 {
            write!(
                f,
                " ({} resent after a timeout, {} asked for again)",
                self.resent, self.rerequested
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
