//! Bad input on the socket: random bytes, truncated frames, bad CRCs,
//! frames that decode to nothing, and a flood of 100 000 garbage datagrams.
//! The link never panics, its memory stays bounded, and it still keeps
//! company with the vehicle afterwards. (Its own test binary, so the memory
//! figure is this test's alone.)

mod link_support;

use link_support::*;
use mavlink::dialects::common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wxplan::link::LinkState;

/// Resident memory of this process (kB), from /proc.
fn rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmRSS:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

#[test]
fn garbage_never_panics_nor_grows_memory_and_the_link_stays_alive() {
    let mut v = FakeVehicle::new(1);
    let cfg = v.link_config();
    let link = connect(&mut v, cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let mut enc = wxplan::link::codec::Encoder::new(1, 1);
    let good = enc.encode(&position(25.0, 102.5, 6000.0, 1));

    // The kinds of bad input, a few of each.
    let mut bad: Vec<Vec<u8>> = Vec::new();
    for _ in 0..50 {
        let n = rng.random_range(1..1500);
        bad.push((0..n).map(|_| rng.random::<u8>()).collect());
    }
    for cut in 1..good.len() {
        bad.push(good[..cut].to_vec()); // truncated
    }
    for i in 0..good.len() {
        let mut b = good.clone();
        b[i] ^= 0x5a; // one byte wrong: a bad CRC (or a bad header)
        bad.push(b);
    }
    // Right CRC, a value no enum has: decodes to nothing.
    let mut hb = enc.encode(&heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA));
    hb[10 + 4] = 0xee; // mavtype
    let crc = mavlink::calculate_crc(&hb[1..hb.len() - 2], 50);
    let n = hb.len();
    hb[n - 2..].copy_from_slice(&crc.to_le_bytes());
    bad.push(hb);
    bad.push(vec![0xfd; 1400]); // markers everywhere
    bad.push(vec![]);
    for b in &bad {
        v.send_raw(b);
    }
    let before = link.state();
    assert!(before.connected());

    // Warm up, then the flood: 100 000 datagrams of up to 1 KB (about 50 MB).
    let rss0 = rss_kb();
    let sizes: Vec<usize> = (0..64).map(|_| rng.random_range(1..1024)).collect();
    let pool: Vec<Vec<u8>> = sizes
        .iter()
        .map(|&n| {
            let mut d: Vec<u8> = (0..n).map(|_| rng.random::<u8>()).collect();
            if n > 12 {
                d[0] = 0xfd; // looks like a frame start
                d[1] = rng.random();
            }
            d
        })
        .collect();
    for i in 0..100_000usize {
        v.send_raw(&pool[i % pool.len()]);
    }
    // Then the vehicle goes on as a vehicle does, a heartbeat and a position
    // now and then (the kernel drops what arrives while the socket's buffer
    // is full of the flood, as it would on a real link): they get through.
    let end = std::time::Instant::now() + PATIENCE;
    let mut after = None;
    while after.is_none() && std::time::Instant::now() < end {
        v.heartbeat();
        v.send(&position(26.0, 103.0, 6000.0, 1000));
        after = link
            .wait_until(std::time::Duration::from_millis(250), |s| {
                s.position.is_some_and(|p| (p.lat - 26.0).abs() < 1e-6)
            })
            .ok();
    }
    let after = after.expect("the link still decodes the vehicle after the flood");
    let rss1 = rss_kb();
    assert!(after.connected());
    assert!(after.counters.heartbeats > before.counters.heartbeats);
    let c = after.counters;
    // The kernel may drop datagrams in a flood; most arrive on loopback.
    assert!(c.garbage_packets > 1_000, "{c:?}");
    assert!(c.undecodable >= 1, "{c:?}");
    assert_eq!(c.rejected_positions, 0, "{c:?}");
    // Memory: the flood is about 50 MB; the link keeps none of it.
    eprintln!("after the flood: {c:?}; RSS {rss0:?} -> {rss1:?} kB");
    if let (Some(a), Some(b)) = (rss0, rss1) {
        let grew_kb = b.saturating_sub(a);
        assert!(grew_kb < 8 * 1024, "RSS grew by {grew_kb} kB over the flood");
    }
    // And the ground station still talks: a heartbeat arrives after the flood.
    let hb = v.wait_gcs_heartbeat();
    assert_eq!(hb.mavtype, MavType::MAV_TYPE_GCS);
    // Nothing bad was taken for the vehicle's state.
    let s = link.state();
    assert_eq!(s.vehicle.map(|v| v.system_id), Some(1));
    assert!(LinkState::connected(&link.state()));
}
