//! The link's timers on tokio's paused clock: the link runs as a task on the
//! test's runtime over an in-memory transport, and time only moves when
//! every task waits, so the 3 s loss and the protocol's 1.5 s x 6 tries are
//! checked to the millisecond without waiting for them.

use std::time::Duration;

use mavlink::dialects::common::*;
use tokio::time::Instant;
use wxplan::link::codec::{Decoded, Encoder, decode_datagram};
use wxplan::link::{
    AltFrame, Connection, Link, LinkAddr, LinkConfig, LinkState, MemoryPeer, Mode, UploadError, UploadItem,
    memory_transport,
};

fn heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_FIXED_WING,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

fn config() -> LinkConfig {
    // The address is not used by the memory transport; the timings are the defaults.
    LinkConfig::new(LinkAddr::new(Mode::UdpOut, "127.0.0.1", 14550))
}

fn drain(peer: &mut MemoryPeer) -> Vec<MavMessage> {
    let mut out = Vec::new();
    while let Ok(d) = peer.from_link.try_recv() {
        let mut dec = Decoded::default();
        decode_datagram(&d, None, &mut dec);
        out.extend(dec.frames.into_iter().map(|(_, m)| m));
    }
    out
}

async fn start() -> (Link, MemoryPeer, Encoder) {
    let (transport, peer) = memory_transport(4096);
    let link = Link::spawn(config(), transport, |_| {}).await.expect("spawn");
    (link, peer, Encoder::new(1, 1))
}

#[tokio::test(start_paused = true)]
async fn lost_after_three_seconds_without_heartbeat_and_regained() {
    let (link, mut peer, mut enc) = start().await;
    peer.to_link.send(enc.encode(&heartbeat())).await.expect("send");
    link.wait_for(LinkState::connected).await;
    let t0 = Instant::now();

    // Heartbeats every 2.5 s keep it connected for a long while.
    for _ in 0..4 {
        tokio::time::sleep(Duration::from_millis(2500)).await;
        assert_eq!(link.state().connection, Connection::Connected);
        peer.to_link.send(enc.encode(&heartbeat())).await.expect("send");
    }
    let t_last = Instant::now();
    let lost = link.wait_for(|s| s.connection == Connection::Lost).await;
    let waited = Instant::now() - t_last;
    assert!(
        waited >= Duration::from_secs(3) && waited < Duration::from_millis(3050),
        "{waited:?}"
    );
    assert!(lost.vehicle.is_some(), "the vehicle is remembered while lost");

    // The GCS kept its 1 Hz heartbeat all along: one per second since t0.
    let sent = drain(&mut peer)
        .iter()
        .filter(|m| matches!(m, MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS))
        .count();
    let secs = (Instant::now() - t0).as_secs_f64();
    assert!((sent as f64 - secs).abs() <= 2.0, "{sent} heartbeats in {secs} s");

    peer.to_link.send(enc.encode(&heartbeat())).await.expect("send");
    let back = link.wait_for(LinkState::connected).await;
    assert_eq!(back.counters.heartbeats, 6);
}

#[tokio::test(start_paused = true)]
async fn the_protocol_timeouts_are_one_and_a_half_seconds_times_six() {
    let (link, mut peer, mut enc) = start().await;
    peer.to_link.send(enc.encode(&heartbeat())).await.expect("send");
    link.wait_for(LinkState::connected).await;
    // Keep the link up while the upload goes unanswered.
    let keep = {
        let to_link = peer.to_link.clone();
        tokio::spawn(async move {
            let mut enc = Encoder::new(1, 1);
            loop {
                tokio::time::sleep(Duration::from_secs(1)).await;
                if to_link.send(enc.encode(&heartbeat())).await.is_err() {
                    break;
                }
            }
        })
    };
    let items = vec![UploadItem::new(25.0, 102.5, 6000.0, AltFrame::Amsl); 3];
    let t0 = Instant::now();
    let id = link.upload(items);
    let s = link
        .wait_for(|s| s.upload.as_ref().is_some_and(|u| u.id == id && u.result.is_some()))
        .await;
    let took = Instant::now() - t0;
    keep.abort();
    assert_eq!(
        s.upload.and_then(|u| u.result),
        Some(Err(UploadError::NoRequest {
            tries: 6,
            timeout_s: 1.5
        }))
    );
    assert!(
        took >= Duration::from_secs(9) && took < Duration::from_millis(9050),
        "{took:?}"
    );
    let counts = drain(&mut peer)
        .iter()
        .filter(|m| matches!(m, MavMessage::MISSION_COUNT(c) if c.count == 3))
        .count();
    assert_eq!(counts, 6);
}
