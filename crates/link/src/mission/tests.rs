use super::*;
#[allow(deprecated)] // the legacy request a vehicle may still send
use mavlink::dialects::common::MISSION_REQUEST_DATA;
use mavlink::dialects::common::MISSION_REQUEST_INT_DATA;

/// Our identity in these tests (what `req` and `ack` are addressed to).
const US: (u8, u8) = (255, 190);

fn items(n: usize) -> Vec<UploadItem> {
    (0..n)
        .map(|i| UploadItem::new(25.0 + i as f64 * 0.1, 102.5 + i as f64 * 0.2, 6000.0, AltFrame::Amsl))
        .collect()
}

fn req(seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: 255,
        target_component: 190,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    })
}

fn ack(r: MavMissionResult) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: 255,
        target_component: 190,
        mavtype: r,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        opaque_id: 0,
    })
}

fn item_seq(a: &Action) -> Option<(u16, i32, i32, f32)> {
    match a {
        Action::Send(MavMessage::MISSION_ITEM_INT(i)) => Some((i.seq, i.x, i.y, i.z)),
        _ => None,
    }
}

#[test]
fn a_clean_upload() {
    let t0 = Instant::now();
    let (mut up, first) = Upload::start(items(3), US, 1, 1, MissionTiming::default(), t0).unwrap();
    match first {
        MavMessage::MISSION_COUNT(c) => {
            assert_eq!((c.count, c.target_system, c.target_component), (3, 1, 1));
            assert_eq!(c.mission_type, MavMissionType::MAV_MISSION_TYPE_MISSION);
        }
        m => panic!("{m:?}"),
    }
    for s in 0..3u16 {
        let a = up.on_message(&req(s), t0);
        let (seq, x, y, z) = item_seq(&a).unwrap();
        assert_eq!(seq, s);
        assert_eq!(x, ((25.0 + s as f64 * 0.1) * 1e7).round() as i32);
        assert_eq!(y, ((102.5 + s as f64 * 0.2) * 1e7).round() as i32);
        assert_eq!(z, 6000.0);
    }
    assert_eq!(up.items_sent(), 3);
    let done = up.on_message(&ack(MavMissionResult::MAV_MISSION_ACCEPTED), t0);
    assert_eq!(
        done,
        Action::Done(Ok(UploadReport {
            count: 3,
            resent: 0,
            rerequested: 0,
            verified: false
        }))
    );
}

#[test]
fn legacy_request_is_answered_with_an_int_item() {
    let t0 = Instant::now();
    let (mut up, _) = Upload::start(items(2), US, 1, 1, MissionTiming::default(), t0).unwrap();
    #[allow(deprecated)]
    let legacy = MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
        seq: 1,
        target_system: 255,
        target_component: 190,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    });
    assert_eq!(item_seq(&up.on_message(&legacy, t0)).map(|i| i.0), Some(1));
}

#[test]
fn timeouts_resend_the_message_in_force_then_give_up() {
    let t0 = Instant::now();
    let timing = MissionTiming::default();
    let (mut up, _) = Upload::start(items(3), US, 1, 1, timing, t0).unwrap();
    assert_eq!(up.deadline(), t0 + Duration::from_millis(1500));
    let mut t = t0;
    for _ in 0..5 {
        t = up.deadline();
        assert!(matches!(up.on_timeout(t), Action::Send(MavMessage::MISSION_COUNT(_))));
    }
    let e = up.on_timeout(up.deadline());
    assert_eq!(
        e,
        Action::Done(Err(UploadError::NoRequest {
            tries: 6,
            timeout_s: 1.5
        }))
    );
    assert!(e_line(&e).contains("did not request any item after 6 MISSION_COUNT"));

    // After a request, the item is what gets resent.
    let (mut up, _) = Upload::start(items(3), US, 1, 1, timing, t).unwrap();
    up.on_message(&req(0), t);
    let a = up.on_timeout(up.deadline());
    assert_eq!(item_seq(&a).map(|i| i.0), Some(0));
    // Progress resets the count of tries.
    up.on_message(&req(1), t);
    for _ in 0..5 {
        assert_eq!(item_seq(&up.on_timeout(up.deadline())).map(|i| i.0), Some(1));
    }
    let e = up.on_timeout(up.deadline());
    assert!(
        e_line(&e).contains("stopped answering after item 2 of 3"),
        "{}",
        e_line(&e)
    );
    assert_eq!(up.resent(), 6);
}

fn e_line(a: &Action) -> String {
    match a {
        Action::Done(Err(e)) => e.to_string(),
        a => format!("{a:?}"),
    }
}

#[test]
fn rerequests_and_foreign_requests() {
    let t0 = Instant::now();
    let (mut up, _) = Upload::start(items(2), US, 1, 1, MissionTiming::default(), t0).unwrap();
    up.on_message(&req(0), t0);
    up.on_message(&req(0), t0);
    assert_eq!(up.on_message(&req(7), t0), Action::None);
    let fence = MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq: 1,
        target_system: 255,
        target_component: 190,
        mission_type: MavMissionType::MAV_MISSION_TYPE_FENCE,
    });
    assert_eq!(up.on_message(&fence, t0), Action::None);
    assert_eq!(up.ignored(), 2);
    up.on_message(&req(1), t0);
    match up.on_message(&ack(MavMissionResult::MAV_MISSION_ACCEPTED), t0) {
        Action::Done(Ok(r)) => assert_eq!(r.rerequested, 1),
        a => panic!("{a:?}"),
    }
}

#[test]
fn an_ack_counts_only_after_every_item_and_only_for_us() {
    let t0 = Instant::now();
    // Before any request: not an upload.
    let (mut up, _) = Upload::start(items(4), US, 1, 1, MissionTiming::default(), t0).unwrap();
    assert_eq!(
        e_line(&up.on_message(&ack(MavMissionResult::MAV_MISSION_ACCEPTED), t0)),
        "the vehicle answered MAV_MISSION_ACCEPTED after only 0 of 4 items were requested and sent: not an upload"
    );
    // After half.
    let (mut up, _) = Upload::start(items(4), US, 1, 1, MissionTiming::default(), t0).unwrap();
    up.on_message(&req(0), t0);
    up.on_message(&req(1), t0);
    assert!(e_line(&up.on_message(&ack(MavMissionResult::MAV_MISSION_ACCEPTED), t0)).contains("only 2 of 4"));
    // Addressed to another component of our system, or of another
    // mission type: noted and ignored; then a silent vehicle fails.
    let (mut up, _) = Upload::start(items(2), US, 1, 1, MissionTiming::default(), t0).unwrap();
    up.on_message(&req(0), t0);
    up.on_message(&req(1), t0);
    let mut other = ack(MavMissionResult::MAV_MISSION_ACCEPTED);
    if let MavMessage::MISSION_ACK(a) = &mut other {
        a.target_component = 191;
    }
    assert_eq!(up.on_message(&other, t0), Action::None);
    assert_eq!(
        up.notes(),
        ["ignored MISSION_ACK (MAV_MISSION_TYPE_MISSION) addressed to 255/191".to_string()]
    );
    for _ in 0..5 {
        assert!(matches!(up.on_timeout(up.deadline()), Action::Send(_)));
    }
    assert_eq!(
        e_line(&up.on_timeout(up.deadline())),
        "timeout: all 2 items were sent but no MISSION_ACK addressed to us came (6 tries 1.5 s apart)"
    );
}

#[test]
fn fence_vertices_go_as_the_fence_type() {
    let t0 = Instant::now();
    let v = vec![UploadItem::fence_vertex(25.0, 102.0, 3); 3];
    let (mut up, count) = Upload::start(v, US, 1, 1, MissionTiming::default(), t0).unwrap();
    assert!(matches!(count, MavMessage::MISSION_COUNT(c) if c.mission_type == MavMissionType::MAV_MISSION_TYPE_FENCE));
    // A request for the flight plan is not for this upload.
    assert_eq!(up.on_message(&req(0), t0), Action::None);
    let fence_req = MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq: 0,
        target_system: 255,
        target_component: 190,
        mission_type: MavMissionType::MAV_MISSION_TYPE_FENCE,
    });
    match up.on_message(&fence_req, t0) {
        Action::Send(MavMessage::MISSION_ITEM_INT(i)) => {
            assert_eq!(i.command, MavCmd::MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION);
            assert_eq!(i.param1, 3.0);
            assert_eq!(i.mission_type, MavMissionType::MAV_MISSION_TYPE_FENCE);
        }
        a => panic!("{a:?}"),
    }
    // Mixed types are refused before anything is sent.
    let mixed = vec![UploadItem::fence_vertex(25.0, 102.0, 3), items(1)[0]];
    assert_eq!(
        Upload::start(mixed, US, 1, 1, MissionTiming::default(), t0).unwrap_err(),
        UploadError::BadItem(1)
    );
}

#[test]
fn a_denial_names_the_reason() {
    let t0 = Instant::now();
    let (mut up, _) = Upload::start(items(2), US, 1, 1, MissionTiming::default(), t0).unwrap();
    let a = up.on_message(&ack(MavMissionResult::MAV_MISSION_NO_SPACE), t0);
    assert_eq!(
        e_line(&a),
        "denied by the vehicle: MAV_MISSION_NO_SPACE (mission items exceed storage space)"
    );
}

#[test]
fn bad_inputs_are_refused_before_anything_is_sent() {
    let t0 = Instant::now();
    let t = MissionTiming::default();
    assert_eq!(Upload::start(vec![], US, 1, 1, t, t0).unwrap_err(), UploadError::Empty);
    let mut v = items(3);
    v[1].lat = f64::NAN;
    assert_eq!(Upload::start(v, US, 1, 1, t, t0).unwrap_err(), UploadError::BadItem(1));
    let v = vec![items(1)[0]; 70_000];
    assert_eq!(
        Upload::start(v, US, 1, 1, t, t0).unwrap_err(),
        UploadError::TooMany(70_000)
    );
}
