//! The MAVLink mission protocol, download side, as a state machine without
//! I/O: `wxplan download`, and the read-back that verifies an upload.
//!
//! ```text
//! GCS                                   vehicle
//!  |-- MISSION_REQUEST_LIST ----------->|   timeout: resend the list request
//!  |<----------------- MISSION_COUNT(n) |
//!  |-- MISSION_REQUEST_INT(0) --------->|   timeout: resend the item request
//!  |<-------------- MISSION_ITEM_INT(0) |
//!  |            ...                     |
//!  |-- MISSION_REQUEST_INT(n-1) ------->|
//!  |<------------ MISSION_ITEM_INT(n-1) |
//!  |-- MISSION_ACK(ACCEPTED) ---------->|
//! ```
//!
//! Timeouts and retries as the upload's ([`MissionTiming`]). Only messages
//! of this mission type addressed to our system and component count;
//! anything else is noted and ignored.

use std::fmt::Write as _;
use std::time::Instant;

use mavlink::dialects::common::{
    MISSION_ACK_DATA, MISSION_ITEM_INT_DATA, MISSION_REQUEST_INT_DATA, MISSION_REQUEST_LIST_DATA, MavMessage,
    MavMissionResult, MavMissionType,
};

use super::mission::{MissionTiming, UploadError, UploadItem, describe, keep_note};

/// What the link must do after feeding the machine.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Step {
    /// Nothing (a message that is not for this download).
    None,
    /// Send this message to the vehicle.
    Send(MavMessage),
    /// The download ended: send the message, if any (the closing ack), then
    /// report the items, in sequence order.
    Done(Option<MavMessage>, Result<Vec<MISSION_ITEM_INT_DATA>, UploadError>),
}

/// One mission download from one vehicle component.
#[derive(Debug, Clone)]
pub struct Download {
    mission_type: MavMissionType,
    own: (u8, u8),
    target: (u8, u8),
    timing: MissionTiming,
    /// `None` until MISSION_COUNT arrives.
    count: Option<u16>,
    items: Vec<MISSION_ITEM_INT_DATA>,
    tries: u32,
    deadline: Instant,
    resent: u32,
    notes: Vec<String>,
}

impl Download {
    /// The machine and the MISSION_REQUEST_LIST to send.
    pub fn start(
        mission_type: MavMissionType,
        own: (u8, u8),
        target: (u8, u8),
        timing: MissionTiming,
        now: Instant,
    ) -> (Download, MavMessage) {
        let d = Download {
            mission_type,
            own,
            target,
            timing,
            count: None,
            items: Vec::new(),
            tries: 0,
            deadline: now + timing.timeout,
            resent: 0,
            notes: Vec::new(),
        };
        let first = d.list_message();
        (d, first)
    }

    pub fn deadline(&self) -> Instant {
        self.deadline
    }

    /// Items received so far, and how many the vehicle said it holds.
    pub fn progress(&self) -> (usize, Option<usize>) {
        (self.items.len(), self.count.map(usize::from))
    }

    pub fn resent(&self) -> u32 {
        self.resent
    }

    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    pub fn mission_type(&self) -> MavMissionType {
        self.mission_type
    }

    fn list_message(&self) -> MavMessage {
        MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
            target_system: self.target.0,
            target_component: self.target.1,
            mission_type: self.mission_type,
        })
    }

    fn request_message(&self, seq: u16) -> MavMessage {
        MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
            seq,
            target_system: self.target.0,
            target_component: self.target.1,
            mission_type: self.mission_type,
        })
    }

    fn ack_message(&self) -> MavMessage {
        MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: self.target.0,
            target_component: self.target.1,
            mavtype: MavMissionResult::MAV_MISSION_ACCEPTED,
            mission_type: self.mission_type,
            opaque_id: 0,
        })
    }

    /// The message in force: the list request, or the next item's request.
    fn in_force(&self) -> MavMessage {
        match self.count {
            None => self.list_message(),
            Some(_) => self.request_message(self.items.len() as u16),
        }
    }

    /// A message from the vehicle that the link did not pass on (addressed
    /// to someone else): noted, and otherwise ignored.
    pub fn on_foreign(&mut self, msg: &MavMessage) {
        if let Some(line) = describe(msg) {
            keep_note(&mut self.notes, format!("ignored {line}"));
        }
    }

    fn ignore(&mut self, msg: &MavMessage) -> Step {
        self.on_foreign(msg);
        Step::None
    }

    fn for_us(&self, mission_type: MavMissionType, ts: u8, tc: u8) -> bool {
        mission_type == self.mission_type && ts == self.own.0 && (tc == self.own.1 || tc == 0)
    }

    /// Feeds a message from the vehicle (already filtered to its system and
    /// component).
    pub fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Step {
        match msg {
            MavMessage::MISSION_COUNT(c) => {
                if !self.for_us(c.mission_type, c.target_system, c.target_component) {
                    return self.ignore(msg);
                }
                if self.count.is_some() {
                    // A repeat of the count (our list request was resent): the
                    // item request in force answers it.
                    return Step::Send(self.in_force());
                }
                self.count = Some(c.count);
                self.progress_made(now);
                if c.count == 0 {
                    return Step::Done(Some(self.ack_message()), Ok(Vec::new()));
                }
                Step::Send(self.request_message(0))
            }
            MavMessage::MISSION_ITEM_INT(i) => {
                if !self.for_us(i.mission_type, i.target_system, i.target_component) {
                    return self.ignore(msg);
                }
                let Some(n) = self.count else { return self.ignore(msg) };
                if i.seq as usize != self.items.len() {
                    // A late copy of an item already received, or one not asked for.
                    return self.ignore(msg);
                }
                self.items.push(i.clone());
                self.progress_made(now);
                if self.items.len() == n as usize {
                    return Step::Done(Some(self.ack_message()), Ok(std::mem::take(&mut self.items)));
                }
                Step::Send(self.request_message(self.items.len() as u16))
            }
            MavMessage::MISSION_ACK(a) => {
                if !self.for_us(a.mission_type, a.target_system, a.target_component) {
                    return self.ignore(msg);
                }
                // The vehicle ends the transfer (an error, or it has no mission).
                Step::Done(None, Err(UploadError::Denied(a.mavtype)))
            }
            _ => Step::None,
        }
    }

    fn progress_made(&mut self, now: Instant) {
        self.tries = 0;
        self.deadline = now + self.timing.timeout;
    }

    /// The deadline passed without an answer: resend, or give up.
    pub fn on_timeout(&mut self, now: Instant) -> Step {
        if self.tries >= self.timing.retries {
            let (got, count) = self.progress();
            let what = match count {
                None => "MISSION_REQUEST_LIST".to_string(),
                Some(_) => format!("MISSION_REQUEST_INT for item {got}"),
            };
            return Step::Done(
                None,
                Err(UploadError::NoAnswer {
                    what,
                    got,
                    count: count.unwrap_or(0),
                    tries: self.tries + 1,
                    timeout_s: self.timing.timeout.as_secs_f64(),
                }),
            );
        }
        self.tries += 1;
        self.resent += 1;
        self.deadline = now + self.timing.timeout;
        Step::Send(self.in_force())
    }
}

/// Compares what the vehicle holds with what was uploaded, item by item:
/// command, frame, latitude and longitude (exact, degrees times 1e7),
/// altitude (within 1 cm: ArduPilot keeps centimetres), autocontinue and,
/// for fence vertices, the vertex count. `skip_home`: item 0 is the home
/// position, which ArduPilot sets itself and reports in its place (it is
/// still counted).
pub fn compare(sent: &[UploadItem], got: &[MISSION_ITEM_INT_DATA], skip_home: bool) -> Result<(), UploadError> {
    if sent.len() != got.len() {
        return Err(UploadError::CountDiffers {
            got: got.len(),
            sent: sent.len(),
        });
    }
    for (seq, (s, g)) in sent.iter().zip(got).enumerate() {
        if skip_home && seq == 0 {
            continue;
        }
        let want = s.to_mavlink(seq as u16, 0, 0);
        let what = if g.command != want.command {
            Some(format!("command {:?}, uploaded {:?}", g.command, want.command))
        } else if g.frame != want.frame {
            Some(format!("frame {:?}, uploaded {:?}", g.frame, want.frame))
        } else if g.x != want.x || g.y != want.y {
            Some(format!(
                "at {:.7},{:.7}, uploaded {:.7},{:.7}",
                g.x as f64 / 1e7,
                g.y as f64 / 1e7,
                want.x as f64 / 1e7,
                want.y as f64 / 1e7
            ))
        } else if (g.z as f64 - want.z as f64).abs() > 0.01 || g.z.is_nan() {
            Some(format!("altitude {:.2} m, uploaded {:.2} m", g.z, want.z))
        } else if g.autocontinue != want.autocontinue {
            Some(format!(
                "autocontinue {}, uploaded {}",
                g.autocontinue, want.autocontinue
            ))
        } else if matches!(s.command, super::mission::ItemCommand::FenceExclusionVertex { .. })
            && g.param1 != want.param1
        {
            Some(format!("vertex count {}, uploaded {}", g.param1, want.param1))
        } else {
            None
        };
        if let Some(what) = what {
            return Err(UploadError::ItemDiffers { seq, what });
        }
    }
    Ok(())
}

/// A parameter as a WPL field: 0 for zero or unset (NaN), otherwise the
/// shortest decimal that reads back the same.
fn param(p: f32) -> String {
    if p == 0.0 || p.is_nan() {
        "0".into()
    } else {
        format!("{p}")
    }
}

/// The items as a QGC WPL 110 file, in the layout `wxplan export --format
/// wpl` writes (line 0 marked current, as WPL files mark home; latitude and
/// longitude to 8 decimals, altitude to 2).
pub fn render_wpl(items: &[MISSION_ITEM_INT_DATA]) -> String {
    let mut s = String::from("QGC WPL 110\n");
    for (k, i) in items.iter().enumerate() {
        let _ = writeln!(
            s,
            "{k}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.8}\t{:.8}\t{:.2}\t{}",
            u8::from(k == 0),
            i.frame as u8,
            i.command as u16,
            param(i.param1),
            param(i.param2),
            param(i.param3),
            param(i.param4),
            i.x as f64 / 1e7,
            i.y as f64 / 1e7,
            i.z,
            i.autocontinue
        );
    }
    s
}

/// A parameter as a `.plan` number: 0 for unset (NaN), as QGroundControl
/// writes it.
fn plan_param(p: f32) -> serde_json::Value {
    if p.is_nan() {
        serde_json::json!(0)
    } else {
        serde_json::json!(p as f64)
    }
}

/// The items as a QGroundControl `.plan` (mission only; empty geofence and
/// rally points). With `home_first` (ArduPilot), item 0 is the home
/// position: it becomes `plannedHomePosition`, not an item.
pub fn render_plan(items: &[MISSION_ITEM_INT_DATA], firmware: u8, home_first: bool) -> String {
    use serde_json::json;
    let (home, rest) = match items.split_first() {
        Some((h, rest)) if home_first => (Some(h), rest),
        _ => (None, items),
    };
    let to_deg = |v: i32| v as f64 / 1e7;
    let list: Vec<serde_json::Value> = rest
        .iter()
        .enumerate()
        .map(|(k, i)| {
            json!({
                "type": "SimpleItem",
                "command": i.command as u16,
                "frame": i.frame as u8,
                "autoContinue": i.autocontinue != 0,
                "doJumpId": k + 1,
                "params": [plan_param(i.param1), plan_param(i.param2), plan_param(i.param3), plan_param(i.param4),
                           to_deg(i.x), to_deg(i.y), (i.z as f64 * 100.0).round() / 100.0],
            })
        })
        .collect();
    let planned_home = match home {
        Some(h) => json!([to_deg(h.x), to_deg(h.y), (h.z as f64 * 100.0).round() / 100.0]),
        None => match rest.first() {
            Some(f) => json!([to_deg(f.x), to_deg(f.y), 0]),
            None => json!([0, 0, 0]),
        },
    };
    let doc = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "wxplan download",
        "mission": {
            "version": 2,
            "firmwareType": firmware,
            "vehicleType": 1,
            "plannedHomePosition": planned_home,
            "items": list,
        },
        "geoFence": {"version": 2, "circles": [], "polygons": []},
        "rallyPoints": {"version": 2, "points": []},
    });
    let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AltFrame;
    use mavlink::dialects::common::MISSION_COUNT_DATA;

    const US: (u8, u8) = (245, 190);

    fn count(n: u16, to: (u8, u8)) -> MavMessage {
        MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: n,
            target_system: to.0,
            target_component: to.1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            opaque_id: 0,
        })
    }

    fn sent() -> Vec<UploadItem> {
        (0..3)
            .map(|i| UploadItem::new(25.0 + i as f64 * 0.125, 102.5, 6000.0, AltFrame::Amsl))
            .collect()
    }

    fn echo(items: &[UploadItem]) -> Vec<MISSION_ITEM_INT_DATA> {
        items
            .iter()
            .enumerate()
            .map(|(k, i)| i.to_mavlink(k as u16, US.0, US.1))
            .collect()
    }

    #[test]
    fn a_clean_download_acks_at_the_end() {
        let t0 = Instant::now();
        let timing = MissionTiming::default();
        let (mut d, first) = Download::start(MavMissionType::MAV_MISSION_TYPE_MISSION, US, (1, 1), timing, t0);
        assert!(matches!(first, MavMessage::MISSION_REQUEST_LIST(_)));
        // Addressed to QGroundControl: not ours.
        assert_eq!(d.on_message(&count(3, (255, 190)), t0), Step::None);
        assert_eq!(d.notes().len(), 1, "{:?}", d.notes());
        let items = echo(&sent());
        assert!(
            matches!(d.on_message(&count(3, US), t0), Step::Send(MavMessage::MISSION_REQUEST_INT(r)) if r.seq == 0)
        );
        d.on_message(&MavMessage::MISSION_ITEM_INT(items[0].clone()), t0);
        // A timeout resends the request for item 1.
        assert!(matches!(d.on_timeout(d.deadline()), Step::Send(MavMessage::MISSION_REQUEST_INT(r)) if r.seq == 1));
        d.on_message(&MavMessage::MISSION_ITEM_INT(items[1].clone()), t0);
        match d.on_message(&MavMessage::MISSION_ITEM_INT(items[2].clone()), t0) {
            Step::Done(Some(MavMessage::MISSION_ACK(a)), Ok(got)) => {
                assert_eq!(a.mavtype, MavMissionResult::MAV_MISSION_ACCEPTED);
                // (param4 is NaN, so the items are compared field by field.)
                let key = |v: &[MISSION_ITEM_INT_DATA]| v.iter().map(|i| (i.seq, i.x, i.y)).collect::<Vec<_>>();
                assert_eq!(key(&got), key(&items));
                assert_eq!(compare(&sent(), &got, false), Ok(()));
            }
            s => panic!("{s:?}"),
        }
    }

    #[test]
    fn compare_names_the_first_difference() {
        let s = sent();
        let mut got = echo(&s);
        got[2].x += 1;
        let e = compare(&s, &got, false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "read-back: item 2 (from 0) differs: at 25.2500001,102.5000000, uploaded 25.2500000,102.5000000"
        );
        got[2].x -= 1;
        got[0].x += 10;
        assert_eq!(compare(&s, &got, true), Ok(()), "home skipped");
        got.pop();
        assert_eq!(
            compare(&s, &got, true).unwrap_err().to_string(),
            "read-back: the vehicle holds 2 items, 3 were uploaded"
        );
    }

    #[test]
    fn silence_ends_in_one_line() {
        let t0 = Instant::now();
        let (mut d, _) = Download::start(
            MavMissionType::MAV_MISSION_TYPE_MISSION,
            US,
            (1, 1),
            MissionTiming::default(),
            t0,
        );
        for _ in 0..5 {
            assert!(matches!(
                d.on_timeout(d.deadline()),
                Step::Send(MavMessage::MISSION_REQUEST_LIST(_))
            ));
        }
        match d.on_timeout(d.deadline()) {
            Step::Done(None, Err(e)) => assert_eq!(
                e.to_string(),
                "timeout: the vehicle did not answer MISSION_REQUEST_LIST (6 tries 1.5 s apart, 0 of 0 items read)"
            ),
            s => panic!("{s:?}"),
        }
    }

    #[test]
    fn wpl_layout() {
        let mut items = echo(&sent());
        items[1].frame = mavlink::dialects::common::MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT;
        let text = render_wpl(&items);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "QGC WPL 110");
        assert_eq!(
            lines[1],
            "0\t1\t0\t16\t0\t0\t0\t0\t25.00000000\t102.50000000\t6000.00\t1"
        );
        assert_eq!(
            lines[2],
            "1\t0\t3\t16\t0\t0\t0\t0\t25.12500000\t102.50000000\t6000.00\t1"
        );
    }
}
