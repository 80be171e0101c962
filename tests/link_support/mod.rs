//! A fake vehicle for the link tests: the `mavlink` crate on a UDP socket on
//! 127.0.0.1 (an ephemeral port). Waits are bounded by generous timeouts that
//! only limit a failure; nothing sleeps to synchronise.

#![allow(dead_code)]

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use mavlink::MavHeader;
use mavlink::dialects::common::*;
use wxplan::link::codec::{Decoded, Encoder, decode_datagram};
use wxplan::link::{GCS_COMPONENT_ID, GCS_SYSTEM_ID, Link, LinkAddr, LinkConfig, LinkState, Mode};

/// Long enough for a loaded 2-core CI machine; only a failure waits this long.
pub const PATIENCE: Duration = Duration::from_secs(20);

pub struct FakeVehicle {
    pub sock: UdpSocket,
    pub enc: Encoder,
    /// Where the ground station was heard from.
    pub gcs: Option<SocketAddr>,
    /// Everything received, in order.
    pub log: Vec<(MavHeader, MavMessage)>,
}

impl FakeVehicle {
    pub fn new(system_id: u8) -> FakeVehicle {
        let sock = UdpSocket::bind("127.0.0.1:0").expect("bind 127.0.0.1:0");
        sock.set_read_timeout(Some(Duration::from_millis(20)))
            .expect("read timeout");
        FakeVehicle {
            sock,
            enc: Encoder::new(system_id, 1),
            gcs: None,
            log: Vec::new(),
        }
    }

    pub fn addr(&self) -> SocketAddr {
        self.sock.local_addr().expect("local addr")
    }

    /// A link that sends to this vehicle (udpout).
    pub fn link_config(&self) -> LinkConfig {
        let a = self.addr();
        LinkConfig::new(LinkAddr::new(Mode::UdpOut, &a.ip().to_string(), a.port()))
    }

    pub fn send_to(&mut self, to: SocketAddr, msg: &MavMessage) {
        let bytes = self.enc.encode(msg);
        self.sock.send_to(&bytes, to).expect("send");
    }

    /// Sends to the ground station (once heard from).
    pub fn send(&mut self, msg: &MavMessage) {
        let to = self.gcs.expect("the GCS has not been heard from");
        self.send_to(to, msg);
    }

    pub fn send_raw(&self, bytes: &[u8]) {
        let to = self.gcs.expect("the GCS has not been heard from");
        self.sock.send_to(bytes, to).expect("send");
    }

    /// The next message within `timeout`.
    pub fn recv(&mut self, timeout: Duration) -> Option<MavMessage> {
        let end = Instant::now() + timeout;
        let mut buf = [0u8; 2048];
        while Instant::now() < end {
            if let Ok((n, from)) = self.sock.recv_from(&mut buf) {
                let mut out = Decoded::default();
                decode_datagram(&buf[..n], None, &mut out);
                if let Some((h, m)) = out.frames.into_iter().next() {
                    self.gcs = Some(from);
                    self.log.push((h, m.clone()));
                    return Some(m);
                }
            }
        }
        None
    }

    /// Receives until `pick` returns something, or `timeout`.
    pub fn wait_for<T>(&mut self, timeout: Duration, mut pick: impl FnMut(&MavMessage) -> Option<T>) -> Option<T> {
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            if let Some(m) = self.recv(end.saturating_duration_since(Instant::now()))
                && let Some(t) = pick(&m)
            {
                return Some(t);
            }
        }
        None
    }

    /// Waits for the ground station's heartbeat (learning its address).
    pub fn wait_gcs_heartbeat(&mut self) -> HEARTBEAT_DATA {
        self.wait_for(PATIENCE, |m| match m {
            MavMessage::HEARTBEAT(h) => Some(h.clone()),
            _ => None,
        })
        .expect("no GCS heartbeat")
    }

    pub fn heartbeat(&mut self) {
        self.send(&heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
    }
}

pub fn heartbeat(autopilot: MavAutopilot) -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 10, // ArduPlane AUTO
        mavtype: MavType::MAV_TYPE_FIXED_WING,
        autopilot,
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

pub fn position(lat: f64, lon: f64, alt_m: f64, time_boot_ms: u32) -> MavMessage {
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms,
        lat: (lat * 1e7).round() as i32,
        lon: (lon * 1e7).round() as i32,
        alt: (alt_m * 1000.0) as i32,
        relative_alt: ((alt_m - 1900.0) * 1000.0) as i32,
        vx: 2500,
        vy: 1000,
        vz: -50,
        hdg: 9000,
    })
}

pub fn request(seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: GCS_SYSTEM_ID,
        target_component: GCS_COMPONENT_ID,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    })
}

pub fn ack(result: MavMissionResult) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: GCS_SYSTEM_ID,
        target_component: GCS_COMPONENT_ID,
        mavtype: result,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        opaque_id: 0,
    })
}

/// Starts a link to `v`, waits until it has chosen `v` as its vehicle.
pub fn connect(v: &mut FakeVehicle, config: LinkConfig) -> Link {
    let link = Link::start(config).expect("link starts");
    v.wait_gcs_heartbeat();
    v.heartbeat();
    link.wait_until(PATIENCE, LinkState::connected).expect("link connects");
    link
}

/// How a served vehicle answers an upload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Answer {
    /// Requests every item, then accepts.
    Accept,
    /// Answers the count with this result.
    Deny(MavMissionResult),
    /// Heartbeats, and ignores the mission protocol.
    Silent,
}

/// A vehicle on its own thread: heartbeats once a second (as ArduPilot,
/// a fixed wing) once it has heard the GCS, and serves one upload as
/// `answer` says. Returns the items it received (in order) when the
/// upload ends or after `PATIENCE`.
pub fn serve(answer: Answer) -> (SocketAddr, std::thread::JoinHandle<Vec<MISSION_ITEM_INT_DATA>>) {
    let mut v = FakeVehicle::new(1);
    let addr = v.addr();
    let h = std::thread::spawn(move || {
        let end = Instant::now() + PATIENCE * 3;
        let mut last_hb: Option<Instant> = None;
        let mut items: Vec<MISSION_ITEM_INT_DATA> = Vec::new();
        let mut count: Option<u16> = None;
        while Instant::now() < end {
            if v.gcs.is_some() && last_hb.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
                v.heartbeat();
                last_hb = Some(Instant::now());
            }
            let Some(m) = v.recv(Duration::from_millis(100)) else {
                continue;
            };
            match (&m, answer) {
                (MavMessage::MISSION_COUNT(c), Answer::Accept) => {
                    count = Some(c.count);
                    items.clear();
                    v.send(&request(0));
                }
                (MavMessage::MISSION_COUNT(_), Answer::Deny(r)) => {
                    v.send(&ack(r));
                    return items;
                }
                (MavMessage::MISSION_ITEM_INT(i), Answer::Accept) if Some(i.seq as usize) == Some(items.len()) => {
                    items.push(i.clone());
                    match count {
                        Some(n) if items.len() == n as usize => {
                            v.send(&ack(MavMissionResult::MAV_MISSION_ACCEPTED));
                            count = None;
                        }
                        _ => v.send(&request(items.len() as u16)),
                    }
                }
                // The read-back: what it holds, until the ground station's ack.
                (MavMessage::MISSION_REQUEST_LIST(r), Answer::Accept) if count.is_none() && !items.is_empty() => {
                    v.send(&MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                        count: items.len() as u16,
                        target_system: GCS_SYSTEM_ID,
                        target_component: GCS_COMPONENT_ID,
                        mission_type: r.mission_type,
                        opaque_id: 0,
                    }));
                }
                (MavMessage::MISSION_REQUEST_INT(r), Answer::Accept) if count.is_none() => {
                    if let Some(i) = items.get(r.seq as usize) {
                        v.send(&MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
                            target_system: GCS_SYSTEM_ID,
                            target_component: GCS_COMPONENT_ID,
                            ..i.clone()
                        }));
                    }
                }
                (MavMessage::MISSION_ACK(_), Answer::Accept) if count.is_none() && !items.is_empty() => return items,
                _ => {}
            }
        }
        items
    });
    (addr, h)
}
