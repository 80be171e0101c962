//! The link against a fake vehicle on 127.0.0.1: telemetry, vehicle choice,
//! mission upload (accepted, retried, denied, unanswered), TCP.

mod link_support;

use std::net::TcpListener;
use std::time::Duration;

use link_support::*;
use mavlink::dialects::common::*;
use wxplan::link::codec::{Decoded, Encoder, StreamDecoder};
use wxplan::link::{
    AltFrame, Autopilot, Connection, GCS_COMPONENT_ID, GCS_SYSTEM_ID, Link, LinkAddr, LinkConfig, LinkEvent, LinkState,
    MissionTiming, Mode, UploadError, UploadItem,
};

fn items(n: usize) -> Vec<UploadItem> {
    (0..n)
        .map(|i| {
            UploadItem::new(
                25.0 + 0.05 * i as f64,
                102.5 + 0.1 * i as f64,
                6000.0 + i as f64,
                AltFrame::Amsl,
            )
        })
        .collect()
}

/// Quick protocol timing, so unanswered steps do not wait 1.5 s each (with
/// retries to spare for a loaded machine: a slow answer only costs a resend).
fn quick(mut c: LinkConfig) -> LinkConfig {
    c.mission = MissionTiming {
        timeout: Duration::from_millis(300),
        retries: 10,
    };
    // Heartbeats are not the subject of these tests: never lose the link.
    c.lost_after = Duration::from_secs(3600);
    c
}

/// Plays the vehicle's side of an upload: requests every item in order,
/// `drop_first_count` ignores the first MISSION_COUNT, `ignore_item`
/// drops the first answer to that request (and waits for the resend).
/// Returns the items received, by sequence number.
fn serve_upload(
    v: &mut FakeVehicle,
    drop_first_count: bool,
    ignore_item: Option<u16>,
    rerequest: Option<u16>,
) -> Vec<MISSION_ITEM_INT_DATA> {
    let mut count = None;
    let mut seen_counts = 0;
    while count.is_none() {
        let c = v
            .wait_for(PATIENCE, |m| match m {
                MavMessage::MISSION_COUNT(c) => Some(c.clone()),
                _ => None,
            })
            .expect("no MISSION_COUNT");
        seen_counts += 1;
        assert_eq!((c.target_system, c.target_component), (1, 1));
        assert_eq!(c.mission_type, MavMissionType::MAV_MISSION_TYPE_MISSION);
        if drop_first_count && seen_counts == 1 {
            continue;
        }
        count = Some(c.count);
    }
    let n = count.unwrap_or(0);
    let mut got: Vec<Option<MISSION_ITEM_INT_DATA>> = vec![None; n as usize];
    let mut ignored = false;
    for seq in 0..n {
        v.send(&request(seq));
        let mut item = v
            .wait_for(PATIENCE, |m| match m {
                MavMessage::MISSION_ITEM_INT(i) if i.seq == seq => Some(i.clone()),
                _ => None,
            })
            .expect("no item");
        if ignore_item == Some(seq) && !ignored {
            ignored = true;
            // Pretend it was lost: the link must send it again by itself.
            item = v
                .wait_for(PATIENCE, |m| match m {
                    MavMessage::MISSION_ITEM_INT(i) if i.seq == seq => Some(i.clone()),
                    _ => None,
                })
                .expect("the lost item was not resent");
        }
        if rerequest == Some(seq) {
            v.send(&request(seq));
            item = v
                .wait_for(PATIENCE, |m| match m {
                    MavMessage::MISSION_ITEM_INT(i) if i.seq == seq => Some(i.clone()),
                    _ => None,
                })
                .expect("a re-requested item was not sent again");
        }
        got[seq as usize] = Some(item);
    }
    v.send(&ack(MavMissionResult::MAV_MISSION_ACCEPTED));
    got.into_iter().map(|i| i.expect("every item")).collect()
}

fn assert_items_equal(sent: &[UploadItem], got: &[MISSION_ITEM_INT_DATA]) {
    assert_eq!(sent.len(), got.len());
    for (i, (s, g)) in sent.iter().zip(got).enumerate() {
        assert_eq!(g.seq as usize, i);
        assert_eq!(g.command, MavCmd::MAV_CMD_NAV_WAYPOINT);
        assert_eq!(g.frame, MavFrame::MAV_FRAME_GLOBAL);
        assert_eq!(g.mission_type, MavMissionType::MAV_MISSION_TYPE_MISSION);
        assert_eq!(
            (g.x, g.y),
            ((s.lat * 1e7).round() as i32, (s.lon * 1e7).round() as i32),
            "item {i}"
        );
        assert_eq!(g.z, s.alt_m as f32, "item {i}");
        assert_eq!(g.autocontinue, 1);
    }
}

fn upload_result(link: &Link, id: u64) -> Result<(), UploadError> {
    let s = link
        .wait_until(PATIENCE, |s| {
            s.upload.as_ref().is_some_and(|u| u.id == id && u.result.is_some())
        })
        .expect("the upload ends");
    s.upload.and_then(|u| u.result).expect("a result")
}

#[test]
fn gcs_heartbeat_and_telemetry_decoded() {
    let mut v = FakeVehicle::new(1);
    let link = Link::start(v.link_config()).expect("link starts");
    let hb = v.wait_gcs_heartbeat();
    assert_eq!(hb.mavtype, MavType::MAV_TYPE_GCS);
    assert_eq!(hb.autopilot, MavAutopilot::MAV_AUTOPILOT_INVALID);
    assert_eq!(v.log[0].0.system_id, GCS_SYSTEM_ID as u32);
    assert_eq!(link.state().connection, Connection::Waiting);

    v.heartbeat();
    v.send(&position(31.25, 110.5, 6000.0, 1000));
    v.send(&MavMessage::VFR_HUD(VFR_HUD_DATA {
        airspeed: 33.3,
        groundspeed: 30.0,
        alt: 6000.0,
        climb: -0.5,
        heading: 90,
        throttle: 55,
    }));
    v.send(&MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        voltage_battery: 15_800,
        current_battery: 1234,
        battery_remaining: 71,
        ..SYS_STATUS_DATA::default()
    }));
    let s = link
        .wait_until(PATIENCE, |s| {
            s.position.is_some() && s.hud.is_some() && s.battery.is_some()
        })
        .expect("telemetry arrives");
    assert!(s.connected());
    let veh = s.vehicle.clone().expect("vehicle");
    assert_eq!((veh.system_id, veh.component_id), (1, 1));
    assert_eq!(
        (veh.kind, veh.autopilot, veh.armed),
        ("fixed wing", Autopilot::ArduPilot, true)
    );
    assert_eq!(veh.mode, "AUTO");
    let p = s.position.expect("position");
    assert!((p.lat - 31.25).abs() < 1e-7 && (p.lon - 110.5).abs() < 1e-7);
    assert!((p.alt_m - 6000.0).abs() < 1e-9 && (p.relative_alt_m - 4100.0).abs() < 1e-9);
    assert_eq!(p.heading_deg, Some(90.0));
    assert!((p.vn - 25.0).abs() < 1e-9 && (p.ve - 10.0).abs() < 1e-9 && (p.vd + 0.5).abs() < 1e-9);
    assert_eq!(s.track.len(), 1);
    let hud = s.hud.expect("hud");
    assert!((hud.airspeed_ms - 33.3).abs() < 1e-5 && hud.throttle_pct == 55);
    let b = s.battery.expect("battery");
    assert_eq!(b.remaining_pct, Some(71));
    assert!((b.voltage_v.unwrap_or(0.0) - 15.8).abs() < 1e-9 && (b.current_a.unwrap_or(0.0) - 12.34).abs() < 1e-9);
    assert_eq!(s.peer, Some(v.addr()));
    assert!(s.message_age(std::time::Instant::now()).is_some());

    // The events say so too.
    let events: Vec<LinkEvent> = link.events().expect("events").try_iter().collect();
    assert!(events.contains(&LinkEvent::Connected { system_id: 1 }), "{events:?}");
    assert!(events.contains(&LinkEvent::Telemetry), "{events:?}");
}

#[test]
fn udpin_listens_only_where_told_and_answers_the_vehicle() {
    let link = Link::start(LinkConfig::new(LinkAddr::new(Mode::UdpIn, "127.0.0.1", 0))).expect("link starts");
    let local = link.state().local_addr.expect("bound");
    assert!(local.ip().is_loopback() && local.port() != 0);
    // Nothing is sent before a vehicle is heard: there is nobody to send to.
    assert_eq!(link.state().counters.sent, 0);
    let mut v = FakeVehicle::new(3);
    v.send_to(local, &heartbeat(MavAutopilot::MAV_AUTOPILOT_PX4));
    link.wait_until(PATIENCE, LinkState::connected).expect("connects");
    // The GCS heartbeat now goes to the vehicle's address.
    let hb = v.wait_gcs_heartbeat();
    assert_eq!(hb.mavtype, MavType::MAV_TYPE_GCS);
    assert_eq!(link.state().peer, Some(v.addr()));
    assert_eq!(link.state().vehicle.map(|v| v.autopilot), Some(Autopilot::Px4));
}

#[test]
fn other_systems_are_ignored_and_a_target_system_is_chosen() {
    let link = Link::start(LinkConfig::new(LinkAddr::new(Mode::UdpIn, "127.0.0.1", 0))).expect("link starts");
    let local = link.state().local_addr.expect("bound");
    let mut a = FakeVehicle::new(1);
    let mut b = FakeVehicle::new(2);
    a.send_to(local, &heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
    link.wait_until(PATIENCE, LinkState::connected).expect("connects");
    b.send_to(local, &heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
    b.send_to(local, &position(40.0, 120.0, 5000.0, 1));
    a.send_to(local, &position(25.0, 102.5, 6000.0, 1));
    let s = link
        .wait_until(PATIENCE, |s| s.position.is_some())
        .expect("a's position");
    let s2 = link.wait_until(PATIENCE, |s| s.counters.ignored >= 2).unwrap_or(s);
    assert_eq!(s2.vehicle.map(|v| v.system_id), Some(1));
    assert!((s2.position.expect("pos").lat - 25.0).abs() < 1e-7);
    // Replies still go to a, not to b.
    assert_eq!(s2.peer, Some(a.addr()));
    drop(link);

    // With a target system, the first vehicle is not the one.
    let cfg = LinkConfig::new(LinkAddr::new(Mode::UdpIn, "127.0.0.1", 0)).target_system(Some(2));
    let link = Link::start(cfg).expect("link starts");
    let local = link.state().local_addr.expect("bound");
    a.send_to(local, &heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
    link.wait_until(PATIENCE, |s| s.counters.ignored >= 1)
        .expect("a ignored");
    assert!(link.state().vehicle.is_none());
    b.send_to(local, &heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
    let s = link.wait_until(PATIENCE, LinkState::connected).expect("b chosen");
    assert_eq!(s.vehicle.map(|v| v.system_id), Some(2));
}

#[test]
fn an_upload_is_accepted_and_the_vehicle_gets_the_waypoints() {
    let mut v = FakeVehicle::new(1);
    let cfg = quick(v.link_config());
    let link = connect(&mut v, cfg);
    let sent = items(7);
    let id = link.upload(sent.clone());
    let got = serve_upload(&mut v, false, None, None);
    assert_eq!(upload_result(&link, id), Ok(()));
    assert_items_equal(&sent, &got);
    let s = link.state();
    let u = s.upload.expect("status");
    assert_eq!((u.total, u.sent), (7, 7));
    // Progress events for every item, then the result.
    let events: Vec<LinkEvent> = link.events().expect("events").try_iter().collect();
    let progress = events
        .iter()
        .filter(|e| matches!(e, LinkEvent::UploadProgress { id: i, .. } if *i == id))
        .count();
    assert!(progress >= 8, "{events:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e, LinkEvent::UploadFinished { id: i, result: Ok(r) } if *i == id && r.count == 7))
    );
}

#[test]
fn lost_messages_are_resent_and_rerequests_answered() {
    let mut v = FakeVehicle::new(1);
    let cfg = quick(v.link_config());
    let link = connect(&mut v, cfg);
    let sent = items(5);
    let id = link.upload(sent.clone());
    let got = serve_upload(&mut v, true, Some(2), Some(3));
    assert_eq!(upload_result(&link, id), Ok(()));
    assert_items_equal(&sent, &got);
    let events: Vec<LinkEvent> = link.events().expect("events").try_iter().collect();
    let report = events
        .iter()
        .find_map(|e| match e {
            LinkEvent::UploadFinished { result: Ok(r), .. } => Some(r.clone()),
            _ => None,
        })
        .expect("accepted");
    // The count resent once at least, item 2 resent at least once, item 3 asked twice.
    assert!(report.resent >= 2, "{report:?}");
    assert!(report.rerequested >= 1, "{report:?}");
}

#[test]
fn legacy_mission_request_gets_int_items() {
    let mut v = FakeVehicle::new(1);
    let cfg = quick(v.link_config());
    let link = connect(&mut v, cfg);
    let sent = items(2);
    let id = link.upload(sent.clone());
    v.wait_for(PATIENCE, |m| matches!(m, MavMessage::MISSION_COUNT(_)).then_some(()))
        .expect("count");
    let mut got = Vec::new();
    for seq in 0..2u16 {
        #[allow(deprecated)]
        let legacy = MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
            seq,
            target_system: GCS_SYSTEM_ID,
            target_component: GCS_COMPONENT_ID,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        });
        v.send(&legacy);
        got.push(
            v.wait_for(PATIENCE, |m| match m {
                MavMessage::MISSION_ITEM_INT(i) if i.seq == seq => Some(i.clone()),
                _ => None,
            })
            .expect("item"),
        );
    }
    v.send(&ack(MavMissionResult::MAV_MISSION_ACCEPTED));
    assert_eq!(upload_result(&link, id), Ok(()));
    assert_items_equal(&sent, &got);
}

#[test]
fn a_vehicle_that_denies_gives_its_reason() {
    let mut v = FakeVehicle::new(1);
    let cfg = quick(v.link_config());
    let link = connect(&mut v, cfg);
    let id = link.upload(items(300));
    v.wait_for(PATIENCE, |m| matches!(m, MavMessage::MISSION_COUNT(_)).then_some(()))
        .unwrap_or_else(|| panic!("count: {:?}", link.state()));
    v.send(&ack(MavMissionResult::MAV_MISSION_NO_SPACE));
    let e = upload_result(&link, id).expect_err("denied");
    assert_eq!(e, UploadError::Denied(MavMissionResult::MAV_MISSION_NO_SPACE));
    assert_eq!(
        e.to_string(),
        "denied by the vehicle: MAV_MISSION_NO_SPACE (mission items exceed storage space)"
    );
    // An error in the middle, too.
    let id = link.upload(items(3));
    v.wait_for(PATIENCE, |m| matches!(m, MavMessage::MISSION_COUNT(_)).then_some(()))
        .expect("count");
    v.send(&request(0));
    v.wait_for(PATIENCE, |m| matches!(m, MavMessage::MISSION_ITEM_INT(_)).then_some(()))
        .expect("item 0");
    v.send(&ack(MavMissionResult::MAV_MISSION_INVALID_PARAM7));
    let e = upload_result(&link, id).expect_err("denied");
    assert!(
        e.to_string()
            .contains("MAV_MISSION_INVALID_PARAM7 (altitude (z) has an invalid value)"),
        "{e}"
    );
}

#[test]
fn a_vehicle_that_never_answers_times_out_clearly() {
    let mut v = FakeVehicle::new(1);
    let mut cfg = quick(v.link_config());
    cfg.mission = MissionTiming {
        timeout: Duration::from_millis(100),
        retries: 5,
    };
    let link = connect(&mut v, cfg);
    let id = link.upload(items(4));
    let e = upload_result(&link, id).expect_err("times out");
    assert_eq!(
        e.to_string(),
        "timeout: the vehicle did not request any item after 6 MISSION_COUNT messages 0.1 s apart"
    );
    // All six reached the vehicle.
    let mut counts = 0;
    while let Some(m) = v.recv(Duration::from_millis(200)) {
        counts += matches!(m, MavMessage::MISSION_COUNT(_)) as usize;
    }
    let logged = v
        .log
        .iter()
        .filter(|(_, m)| matches!(m, MavMessage::MISSION_COUNT(_)))
        .count();
    assert_eq!(logged, 6, "{counts}");
}

#[test]
fn an_upload_without_a_vehicle_is_refused_at_once() {
    let v = FakeVehicle::new(1);
    let link = Link::start(v.link_config()).expect("link starts");
    let id = link.upload(items(2));
    assert_eq!(upload_result(&link, id), Err(UploadError::NoVehicle));
    let mut v = v;
    // And nothing but heartbeats went out.
    while let Some(m) = v.recv(Duration::from_millis(100)) {
        assert!(matches!(m, MavMessage::HEARTBEAT(_)), "{m:?}");
    }
}

#[test]
fn tcp_stream_in_pieces_and_reconnect() {
    let listener = TcpListener::bind("127.0.0.1:0").expect("listen");
    let port = listener.local_addr().expect("addr").port();
    let link = Link::start(LinkConfig::new(LinkAddr::new(Mode::Tcp, "127.0.0.1", port))).expect("link starts");
    use std::io::{Read, Write};
    let mut enc = Encoder::new(1, 1);
    for round in 0..2 {
        let (mut sock, _) = listener.accept().expect("accept");
        sock.set_read_timeout(Some(Duration::from_millis(50))).expect("timeout");
        // The link says who it is at once.
        let mut dec = StreamDecoder::default();
        let mut out = Decoded::default();
        let mut buf = [0u8; 512];
        let end = std::time::Instant::now() + PATIENCE;
        while out.frames.is_empty() && std::time::Instant::now() < end {
            if let Ok(n) = sock.read(&mut buf) {
                dec.push(&buf[..n], None, &mut out);
            }
        }
        assert!(
            matches!(out.frames.first(), Some((_, MavMessage::HEARTBEAT(h))) if h.mavtype == MavType::MAV_TYPE_GCS)
        );
        // A heartbeat and a position, one byte at a time.
        let mut bytes = enc.encode(&heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
        // 100 m further, 10 s later: a flight, not a jump.
        bytes.extend(enc.encode(&position(
            30.0 + 0.001 * round as f64,
            110.0,
            3000.0,
            1000 + 10_000 * round,
        )));
        for b in bytes {
            sock.write_all(&[b]).expect("write");
        }
        let want = 30.0 + 0.001 * round as f64;
        let s = link
            .wait_until(PATIENCE, |s| s.position.is_some_and(|p| (p.lat - want).abs() < 1e-6))
            .expect("position over tcp");
        assert!(s.connected());
        drop(sock);
        if round == 0 {
            link.wait_until(PATIENCE, |s| s.transport_error.is_some())
                .expect("the close is seen");
        }
    }
}

#[test]
fn bad_addresses_fail_in_one_line() {
    let e = Link::start(LinkConfig::new(LinkAddr::new(Mode::UdpIn, "203.0.113.7", 14550)))
        .err()
        .expect("cannot bind an address this machine does not have");
    let line = e.to_string();
    assert!(
        line.starts_with("--link udpin:203.0.113.7:14550: cannot listen there"),
        "{line}"
    );
    assert!(!line.contains('\n'));
    let e = Link::start(LinkConfig::new(LinkAddr::new(
        Mode::UdpOut,
        "no-such-host.invalid",
        14550,
    )))
    .err()
    .expect("does not resolve");
    assert!(e.to_string().contains("cannot resolve the host"), "{e}");
}
