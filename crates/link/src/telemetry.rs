//! What the link knows about the vehicle, as plain data ([`LinkState`]), and
//! the pure bookkeeping that turns decoded messages into it ([`Tracker`]).
//!
//! Everything here takes the time as an argument, so tests drive it with
//! made-up instants and the link task with tokio's clock.

use std::collections::VecDeque;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MISSION_ITEM_INT_DATA, MavAutopilot, MavMessage, MavMissionType, MavModeFlag, MavType,
};
use mavlink::{MavHeader, Message};

use super::mission::UploadError;
use super::modes::{self, Autopilot};
use wxplan_core::geo::haversine_km;

/// Whether a vehicle is talking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Connection {
    /// No heartbeat from a vehicle yet.
    #[default]
    Waiting,
    /// A heartbeat within the last `lost_after`.
    Connected,
    /// The chosen vehicle's heartbeats stopped for `lost_after` or more.
    Lost,
}

/// The chosen vehicle and what its last heartbeat said.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub system_id: u8,
    pub component_id: u8,
    /// "fixed wing", "quadrotor", ...
    pub kind: &'static str,
    pub autopilot: Autopilot,
    pub armed: bool,
    /// Flight mode in words ("AUTO", "RTL", "AUTO.MISSION", "mode 42").
    pub mode: String,
    /// MAV_STATE in words ("standby", "active", ...).
    pub status: &'static str,
}

/// A position report the link accepted (GLOBAL_POSITION_INT).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    pub lat: f64,
    pub lon: f64,
    /// Metres above mean sea level.
    pub alt_m: f64,
    /// Metres above home.
    pub relative_alt_m: f64,
    /// Ground velocity north, east, down (m/s).
    pub vn: f64,
    pub ve: f64,
    pub vd: f64,
    /// Compass heading, degrees clockwise from true north (the vehicle's own,
    /// or from the velocity when it gives none and moves).
    pub heading_deg: Option<f64>,
    /// The vehicle's clock (ms since boot).
    pub time_boot_ms: u32,
    /// When it arrived.
    pub received: Instant,
}

impl Fix {
    /// Ground speed (km/h).
    pub fn ground_speed_kmh(&self) -> f64 {
        self.vn.hypot(self.ve) * 3.6
    }

    /// The heading as the planner measures moves: radians counter-clockwise
    /// from east (see `geo::heading`).
    pub fn heading_ccw_from_east_rad(&self) -> Option<f64> {
        self.heading_deg.map(|h| (90.0 - h).to_radians())
    }
}

/// VFR_HUD, when the vehicle sends it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Hud {
    pub airspeed_ms: f64,
    pub groundspeed_ms: f64,
    pub alt_m: f64,
    pub climb_ms: f64,
    pub heading_deg: f64,
    pub throttle_pct: u16,
}

/// SYS_STATUS's battery fields, each absent when the vehicle says unknown.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Battery {
    pub voltage_v: Option<f64>,
    pub current_a: Option<f64>,
    pub remaining_pct: Option<u8>,
}

/// A position the link refused: no aircraft could have flown there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    pub lat: f64,
    pub lon: f64,
    /// The speed it would have needed (km/h).
    pub speed_kmh: f64,
    /// The limit it broke (km/h): twice the airspeed plus the wind.
    pub limit_kmh: f64,
    pub received: Instant,
}

/// Counters, for the link pane and the robustness tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Datagrams or stream chunks read from the socket.
    pub packets: u64,
    pub bytes: u64,
    /// Well-formed MAVLink frames (right CRC) of any system.
    pub frames: u64,
    /// Frames with the right CRC that did not decode (a bad enum value, say).
    pub undecodable: u64,
    /// Datagrams with no valid frame in them.
    pub garbage_packets: u64,
    /// Frames the signing check refused (`--signing-key`): another key, a
    /// replay, or unsigned where signing is required.
    pub unsigned_refused: u64,
    /// Frames from other systems or components, or addressed to others.
    pub ignored: u64,
    pub heartbeats: u64,
    pub positions: u64,
    pub rejected_positions: u64,
    /// Messages the link sent, and those it dropped because the socket was full.
    pub sent: u64,
    pub send_dropped: u64,
}

/// Where an upload stands, for a progress line.
#[derive(Debug, Clone, PartialEq)]
pub struct UploadStatus {
    pub id: u64,
    pub total: usize,
    /// Distinct items the vehicle has asked for and been sent.
    pub sent: usize,
    pub resent: u32,
    /// The vehicle's MISSION_ACK: `None` while running.
    pub result: Option<Result<(), UploadError>>,
    /// Whether the mission is being read back after its acceptance.
    pub verifying: bool,
    /// Items read back so far.
    pub read: usize,
    /// The read-back's verdict: `Ok` when every item read back equals the
    /// one sent; `None` while it runs or when none was asked for.
    pub verified: Option<Result<(), UploadError>>,
    /// Messages from the vehicle that were ignored (not for this transfer),
    /// during the upload and during the read-back.
    pub notes: Vec<String>,
    pub read_notes: Vec<String>,
}

impl UploadStatus {
    pub fn new(id: u64, total: usize) -> UploadStatus {
        UploadStatus {
            id,
            total,
            sent: 0,
            resent: 0,
            result: None,
            verifying: false,
            read: 0,
            verified: None,
            notes: Vec::new(),
            read_notes: Vec::new(),
        }
    }

    /// Whether the upload is over: refused, accepted without a read-back,
    /// or read back.
    pub fn ended(&self) -> bool {
        match &self.result {
            None => false,
            Some(Err(_)) => true,
            Some(Ok(())) => !self.verifying,
        }
    }
}

/// Where a download stands.
#[derive(Debug, Clone, PartialEq)]
pub struct DownloadStatus {
    pub id: u64,
    pub mission_type: MavMissionType,
    pub received: usize,
    /// What the vehicle's MISSION_COUNT said, once it came.
    pub total: Option<usize>,
    pub resent: u32,
    pub notes: Vec<String>,
    /// The items, in order: `None` while running.
    pub result: Option<Result<Vec<MISSION_ITEM_INT_DATA>, UploadError>>,
}

/// Everything the link knows, as a plain snapshot the console can render.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkState {
    /// The address as given (`udpin:0.0.0.0:14550`).
    pub addr: String,
    /// The socket's own address once bound or connected.
    pub local_addr: Option<SocketAddr>,
    /// Where the link sends: the udpout/tcp target, or for udpin the address
    /// the chosen vehicle's messages came from.
    pub peer: Option<SocketAddr>,
    pub connection: Connection,
    pub vehicle: Option<Vehicle>,
    pub last_heartbeat: Option<Instant>,
    /// The last message accepted from the chosen vehicle.
    pub last_message: Option<Instant>,
    pub position: Option<Fix>,
    /// Accepted positions, oldest first, at least `track_spacing_m` apart.
    pub track: VecDeque<(f64, f64)>,
    pub hud: Option<Hud>,
    pub battery: Option<Battery>,
    /// The last refused position.
    pub jump: Option<Jump>,
    pub counters: Counters,
    pub upload: Option<UploadStatus>,
    pub download: Option<DownloadStatus>,
    /// The vehicle's home (HOME_POSITION: lat, lon, metres AMSL), once reported.
    pub home: Option<(f64, f64, f64)>,
    /// The socket's last error (a refused TCP connection, say), cleared on success.
    pub transport_error: Option<String>,
    /// Set once the link task has stopped.
    pub closed: bool,
}

impl LinkState {
    pub fn connected(&self) -> bool {
        self.connection == Connection::Connected
    }

    /// Age of the last accepted message at `now`.
    pub fn message_age(&self, now: Instant) -> Option<Duration> {
        self.last_message.map(|t| now.saturating_duration_since(t))
    }

    /// Age of the last heartbeat at `now`.
    pub fn heartbeat_age(&self, now: Instant) -> Option<Duration> {
        self.last_heartbeat.map(|t| now.saturating_duration_since(t))
    }
}

/// Our system id by default: a ground station's own, not QGroundControl's
/// or MAVProxy's 255, so a vehicle's answers to them (behind a router that
/// shares one vehicle among several ground stations) are not taken for ours.
pub const GCS_SYSTEM_ID: u8 = 245;
/// Our component id by default (MAV_COMP_ID_MISSIONPLANNER).
pub const GCS_COMPONENT_ID: u8 = 190;

/// Settings of the bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// Our own system id (messages addressed to another system are ignored).
    pub own_system: u8,
    /// Only this system is the vehicle; `None`: the first one that sends an
    /// autopilot heartbeat.
    pub target_system: Option<u8>,
    /// Fastest ground speed a fix may imply (km/h): twice the airspeed plus the wind.
    pub max_speed_kmh: f64,
    /// Position noise allowed before speed is judged (m).
    pub jump_tolerance_m: f64,
    /// Consistent refused fixes after which the vehicle is believed to be there.
    pub reanchor_after: u32,
    pub track_spacing_m: f64,
    pub track_capacity: usize,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            own_system: GCS_SYSTEM_ID,
            target_system: None,
            max_speed_kmh: 1000.0,
            jump_tolerance_m: 50.0,
            reanchor_after: 3,
            track_spacing_m: 50.0,
            track_capacity: 4096,
        }
    }
}

/// What changed, for the link's event stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// A message from another system, or nothing that matters.
    Nothing,
    /// State of the vehicle updated.
    Telemetry,
    /// The first heartbeat of the chosen vehicle.
    Connected,
    /// Heartbeats again after a loss.
    Regained,
    /// A position was refused as a jump.
    Rejected,
}

/// The bookkeeping behind [`LinkState`].
#[derive(Debug, Clone)]
pub struct Tracker {
    pub config: TrackerConfig,
    /// Refused fixes that agree with each other, since the last accepted one.
    candidate: Option<(f64, f64, u32, Instant)>,
    consistent: u32,
}

impl Tracker {
    pub fn new(config: TrackerConfig) -> Tracker {
        Tracker {
            config,
            candidate: None,
            consistent: 0,
        }
    }

    /// Whether a frame belongs to the chosen vehicle (choosing it on its
    /// first autopilot heartbeat) and is addressed to us or to everyone.
    pub fn accepts(&self, state: &mut LinkState, header: &MavHeader, msg: &MavMessage) -> bool {
        let Ok(sys) = u8::try_from(header.system_id) else {
            return false;
        };
        if let Some(t) = msg.target_system_id()
            && t != 0
            && t != self.config.own_system
        {
            return false;
        }
        match &state.vehicle {
            Some(v) => v.system_id == sys && v.component_id == header.component_id,
            None => match msg {
                MavMessage::HEARTBEAT(hb) => {
                    self.config.target_system.is_none_or(|t| t == sys)
                        && hb.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID
                        && hb.mavtype != MavType::MAV_TYPE_GCS
                }
                _ => false,
            },
        }
    }

    /// Applies a frame already [`accepts`](Tracker::accepts)ed.
    pub fn apply(&mut self, state: &mut LinkState, header: &MavHeader, msg: &MavMessage, now: Instant) -> Change {
        state.last_message = Some(now);
        match msg {
            MavMessage::HEARTBEAT(hb) => {
                state.counters.heartbeats += 1;
                let autopilot = Autopilot::from_mav(hb.autopilot);
                state.vehicle = Some(Vehicle {
                    system_id: header.system_id as u8,
                    component_id: header.component_id,
                    kind: modes::vehicle_kind(hb.mavtype),
                    autopilot,
                    armed: hb.base_mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
                    mode: modes::mode_name(autopilot, hb.mavtype, hb.base_mode, hb.custom_mode),
                    status: modes::state_name(hb.system_status),
                });
                state.last_heartbeat = Some(now);
                let before = state.connection;
                state.connection = Connection::Connected;
                match before {
                    Connection::Waiting => Change::Connected,
                    Connection::Lost => Change::Regained,
                    Connection::Connected => Change::Telemetry,
                }
            }
            MavMessage::GLOBAL_POSITION_INT(p) => {
                if (p.lat == 0 && p.lon == 0)
                    || p.lat.unsigned_abs() > 900_000_000
                    || p.lon.unsigned_abs() > 1_800_000_000
                {
                    // No fix yet (0, 0), or out of range.
                    return Change::Nothing;
                }
                let (vn, ve, vd) = (p.vx as f64 / 100.0, p.vy as f64 / 100.0, p.vz as f64 / 100.0);
                let heading_deg = if p.hdg != u16::MAX {
                    Some(p.hdg as f64 / 100.0)
                } else if vn.hypot(ve) > 0.5 {
                    Some(ve.atan2(vn).to_degrees().rem_euclid(360.0))
                } else {
                    None
                };
                let fix = Fix {
                    lat: p.lat as f64 * 1e-7,
                    lon: p.lon as f64 * 1e-7,
                    alt_m: p.alt as f64 / 1000.0,
                    relative_alt_m: p.relative_alt as f64 / 1000.0,
                    vn,
                    ve,
                    vd,
                    heading_deg,
                    time_boot_ms: p.time_boot_ms,
                    received: now,
                };
                state.counters.positions += 1;
                self.position(state, fix)
            }
            MavMessage::VFR_HUD(h) => {
                state.hud = Some(Hud {
                    airspeed_ms: h.airspeed as f64,
                    groundspeed_ms: h.groundspeed as f64,
                    alt_m: h.alt as f64,
                    climb_ms: h.climb as f64,
                    heading_deg: h.heading as f64,
                    throttle_pct: h.throttle,
                });
                Change::Telemetry
            }
            MavMessage::HOME_POSITION(h) => {
                if h.latitude.unsigned_abs() > 900_000_000 || h.longitude.unsigned_abs() > 1_800_000_000 {
                    return Change::Nothing;
                }
                state.home = Some((
                    h.latitude as f64 / 1e7,
                    h.longitude as f64 / 1e7,
                    h.altitude as f64 / 1e3,
                ));
                Change::Telemetry
            }
            MavMessage::SYS_STATUS(s) => {
                state.battery = Some(Battery {
                    voltage_v: (s.voltage_battery != u16::MAX).then(|| s.voltage_battery as f64 / 1000.0),
                    current_a: (s.current_battery >= 0).then(|| s.current_battery as f64 / 100.0),
                    remaining_pct: u8::try_from(s.battery_remaining).ok().filter(|&p| p <= 100),
                });
                Change::Telemetry
            }
            _ => Change::Nothing,
        }
    }

    /// Marks the link lost when the last heartbeat is `lost_after` old.
    /// Returns whether it changed.
    pub fn check_lost(&self, state: &mut LinkState, now: Instant, lost_after: Duration) -> bool {
        if state.connection == Connection::Connected && state.heartbeat_age(now).is_some_and(|age| age >= lost_after) {
            state.connection = Connection::Lost;
            return true;
        }
        false
    }

    /// The speed (km/h) needed to get from `a` to `b`, beyond the noise allowance.
    fn implied_speed_kmh(&self, a: (f64, f64, u32, Instant), b: &Fix) -> f64 {
        let km = haversine_km(a.0, a.1, b.lat, b.lon);
        let beyond_km = (km - self.config.jump_tolerance_m / 1000.0).max(0.0);
        if beyond_km == 0.0 {
            return 0.0;
        }
        // The vehicle's clock when it moves forward, else the arrival times.
        let dt_s = if b.time_boot_ms > a.2 {
            (b.time_boot_ms - a.2) as f64 / 1000.0
        } else {
            b.received.saturating_duration_since(a.3).as_secs_f64()
        };
        beyond_km / (dt_s.max(1e-3) / 3600.0)
    }

    fn position(&mut self, state: &mut LinkState, fix: Fix) -> Change {
        if let Some(last) = state.position {
            let anchor = (last.lat, last.lon, last.time_boot_ms, last.received);
            let speed = self.implied_speed_kmh(anchor, &fix);
            if speed > self.config.max_speed_kmh {
                let here = (fix.lat, fix.lon, fix.time_boot_ms, fix.received);
                // Refused fixes that agree with each other: after a few, the
                // vehicle really is there (a simulator reset, a GPS recovered).
                self.consistent = match self.candidate {
                    Some(c) if self.implied_speed_kmh(c, &fix) <= self.config.max_speed_kmh => self.consistent + 1,
                    _ => 1,
                };
                self.candidate = Some(here);
                if self.consistent < self.config.reanchor_after {
                    state.counters.rejected_positions += 1;
                    state.jump = Some(Jump {
                        lat: fix.lat,
                        lon: fix.lon,
                        speed_kmh: speed,
                        limit_kmh: self.config.max_speed_kmh,
                        received: fix.received,
                    });
                    return Change::Rejected;
                }
                // Believe it; the track starts again there.
                state.track.clear();
            }
        }
        self.candidate = None;
        self.consistent = 0;
        state.position = Some(fix);
        let far_enough = state
            .track
            .back()
            .is_none_or(|&(la, lo)| haversine_km(la, lo, fix.lat, fix.lon) * 1000.0 >= self.config.track_spacing_m);
        if far_enough {
            if state.track.len() >= self.config.track_capacity.max(1) {
                state.track.pop_front();
            }
            state.track.push_back((fix.lat, fix.lon));
        }
        Change::Telemetry
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::common::{GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA, MISSION_ACK_DATA, MavState};

    fn hb(autopilot: MavAutopilot, t: MavType) -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 10,
            mavtype: t,
            autopilot,
            base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    fn header(sys: u32, comp: u8) -> MavHeader {
        MavHeader {
            system_id: sys,
            component_id: comp,
            sequence: 0,
        }
    }

    fn pos(lat: f64, lon: f64, t_ms: u32) -> MavMessage {
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms: t_ms,
            lat: (lat * 1e7) as i32,
            lon: (lon * 1e7) as i32,
            alt: 6_000_000,
            relative_alt: 4_100_000,
            vx: 2000,
            vy: 2000,
            vz: 0,
            hdg: u16::MAX,
        })
    }

    fn feed(t: &mut Tracker, s: &mut LinkState, h: MavHeader, m: &MavMessage, now: Instant) -> Option<Change> {
        t.accepts(s, &h, m).then(|| t.apply(s, &h, m, now))
    }

    #[test]
    fn the_first_autopilot_heartbeat_chooses_the_vehicle() {
        let mut t = Tracker::new(TrackerConfig::default());
        let mut s = LinkState::default();
        let now = Instant::now();
        // A GCS and a camera do not count; then system 7's autopilot does.
        let gcs = hb(MavAutopilot::MAV_AUTOPILOT_INVALID, MavType::MAV_TYPE_GCS);
        assert_eq!(feed(&mut t, &mut s, header(255, 190), &gcs, now), None);
        let cam = hb(MavAutopilot::MAV_AUTOPILOT_INVALID, MavType::MAV_TYPE_CAMERA);
        assert_eq!(feed(&mut t, &mut s, header(7, 100), &cam, now), None);
        assert_eq!(feed(&mut t, &mut s, header(7, 1), &pos(25.0, 102.5, 0), now), None);
        let plane = hb(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA, MavType::MAV_TYPE_FIXED_WING);
        assert_eq!(feed(&mut t, &mut s, header(7, 1), &plane, now), Some(Change::Connected));
        let v = s.vehicle.clone().unwrap();
        assert_eq!(
            (v.system_id, v.component_id, v.kind, v.armed),
            (7, 1, "fixed wing", true)
        );
        assert_eq!(
            (v.autopilot, v.mode.as_str(), v.status),
            (Autopilot::ArduPilot, "AUTO", "active")
        );
        // Another vehicle is ignored from now on.
        assert_eq!(feed(&mut t, &mut s, header(8, 1), &plane, now), None);
        assert_eq!(feed(&mut t, &mut s, header(8, 1), &pos(30.0, 110.0, 0), now), None);
        assert!(s.position.is_none());
    }

    #[test]
    fn a_target_system_is_waited_for() {
        let mut t = Tracker::new(TrackerConfig {
            target_system: Some(9),
            ..TrackerConfig::default()
        });
        let mut s = LinkState::default();
        let plane = hb(MavAutopilot::MAV_AUTOPILOT_PX4, MavType::MAV_TYPE_FIXED_WING);
        let now = Instant::now();
        assert_eq!(feed(&mut t, &mut s, header(1, 1), &plane, now), None);
        assert_eq!(feed(&mut t, &mut s, header(9, 1), &plane, now), Some(Change::Connected));
        // A message addressed to another ground station is not ours.
        let ack = MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: 254,
            ..MISSION_ACK_DATA::default()
        });
        assert_eq!(feed(&mut t, &mut s, header(9, 1), &ack, now), None);
    }

    #[test]
    fn lost_after_three_seconds_and_regained() {
        let t = Tracker::new(TrackerConfig::default());
        let mut tr = t.clone();
        let mut s = LinkState::default();
        let t0 = Instant::now();
        let plane = hb(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA, MavType::MAV_TYPE_FIXED_WING);
        feed(&mut tr, &mut s, header(1, 1), &plane, t0);
        let lost_after = Duration::from_secs(3);
        assert!(!t.check_lost(&mut s, t0 + Duration::from_millis(2999), lost_after));
        assert!(s.connected());
        assert!(t.check_lost(&mut s, t0 + Duration::from_secs(3), lost_after));
        assert_eq!(s.connection, Connection::Lost);
        assert!(!t.check_lost(&mut s, t0 + Duration::from_secs(4), lost_after));
        let back = feed(&mut tr, &mut s, header(1, 1), &plane, t0 + Duration::from_secs(10));
        assert_eq!(back, Some(Change::Regained));
        assert_eq!(
            s.message_age(t0 + Duration::from_secs(11)),
            Some(Duration::from_secs(1))
        );
    }

    #[test]
    fn impossible_jumps_are_refused_until_the_vehicle_is_clearly_there() {
        let mut t = Tracker::new(TrackerConfig {
            max_speed_kmh: 2.0 * 120.0 + 100.0,
            ..TrackerConfig::default()
        });
        let mut s = LinkState::default();
        let t0 = Instant::now();
        let h = header(1, 1);
        let plane = hb(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA, MavType::MAV_TYPE_FIXED_WING);
        feed(&mut t, &mut s, h, &plane, t0);
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        assert_eq!(
            feed(&mut t, &mut s, h, &pos(25.0, 102.5, 1000), at(0)),
            Some(Change::Telemetry)
        );
        // 1 km in 10 s is 360 km/h minus the 50 m allowance: 342 > 340, refused.
        let jump = pos(25.0 + 1.0 / 111.195, 102.5, 11_000);
        assert_eq!(feed(&mut t, &mut s, h, &jump, at(10_000)), Some(Change::Rejected));
        assert_eq!(s.position.unwrap().lat, 25.0);
        assert!(s.jump.unwrap().speed_kmh > 340.0);
        // 500 m in 10 s is fine.
        let ok = pos(25.0 + 0.5 / 111.195, 102.5, 21_000);
        assert_eq!(feed(&mut t, &mut s, h, &ok, at(20_000)), Some(Change::Telemetry));
        // GPS noise of 20 m in 20 ms is not a jump.
        let noise = pos(25.0 + 0.52 / 111.195, 102.5, 21_020);
        assert_eq!(feed(&mut t, &mut s, h, &noise, at(20_020)), Some(Change::Telemetry));
        // A teleport 100 km away: refused twice, believed the third time.
        for (i, want) in [Change::Rejected, Change::Rejected, Change::Telemetry]
            .into_iter()
            .enumerate()
        {
            let far = pos(26.0, 102.5 + i as f64 * 1e-4, 22_000 + i as u32 * 1000);
            assert_eq!(
                feed(&mut t, &mut s, h, &far, at(21_000 + i as u64 * 1000)),
                Some(want),
                "{i}"
            );
        }
        assert_eq!(s.position.unwrap().lat, 26.0);
        assert_eq!(s.track.len(), 1);
        assert_eq!(s.counters.rejected_positions, 3);
    }

    #[test]
    fn no_fix_and_out_of_range_positions_are_dropped() {
        let mut t = Tracker::new(TrackerConfig::default());
        let mut s = LinkState::default();
        let now = Instant::now();
        let plane = hb(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA, MavType::MAV_TYPE_FIXED_WING);
        feed(&mut t, &mut s, header(1, 1), &plane, now);
        feed(&mut t, &mut s, header(1, 1), &pos(0.0, 0.0, 1), now);
        let bad = MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            lat: i32::MAX,
            lon: 5,
            ..GLOBAL_POSITION_INT_DATA::default()
        });
        feed(&mut t, &mut s, header(1, 1), &bad, now);
        assert!(s.position.is_none());
        feed(&mut t, &mut s, header(1, 1), &pos(25.0, 102.5, 1), now);
        let f = s.position.unwrap();
        assert!((f.alt_m - 6000.0).abs() < 1e-9 && (f.relative_alt_m - 4100.0).abs() < 1e-9);
        // Heading from the velocity (20 m/s north, 20 m/s east): north-east.
        assert!((f.heading_deg.unwrap() - 45.0).abs() < 1e-9);
        assert!((f.heading_ccw_from_east_rad().unwrap() - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
        assert!((f.ground_speed_kmh() - 20.0 * 2f64.sqrt() * 3.6).abs() < 1e-9);
    }

    #[test]
    fn the_track_is_bounded() {
        let mut t = Tracker::new(TrackerConfig {
            track_capacity: 10,
            ..TrackerConfig::default()
        });
        let mut s = LinkState::default();
        let t0 = Instant::now();
        let h = header(1, 1);
        let plane = hb(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA, MavType::MAV_TYPE_FIXED_WING);
        feed(&mut t, &mut s, h, &plane, t0);
        for i in 0..100u32 {
            let p = pos(25.0 + i as f64 * 0.001, 102.5, i * 1000);
            feed(&mut t, &mut s, h, &p, t0 + Duration::from_secs(i as u64));
        }
        assert_eq!(s.track.len(), 10);
        assert!((s.track.back().unwrap().0 - 25.099).abs() < 1e-6);
    }
}
