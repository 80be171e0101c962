//! What a live vehicle link costs the planner: telemetry at 50 Hz.
//!
//! The same form as the console's overhead bench (`planner_rate` in
//! `benches/render.rs`): one IIWD run on the KMG-DLC mission, timed per
//! iteration from the first iteration's report to the end of the run,
//!
//! - `link_telemetry/iiwd_alone_per_iter`: the planner alone;
//! - `link_telemetry/iiwd_link50hz_per_iter`: the same run while a link
//!   (its tokio runtime on its own thread) receives a fake vehicle's
//!   GLOBAL_POSITION_INT and VFR_HUD at 50 Hz each, SYS_STATUS at 2 Hz and a
//!   heartbeat at 1 Hz over UDP on 127.0.0.1, sends its own heartbeat, and a
//!   consumer thread takes every event and reads the state as the console
//!   does. The vehicle runs in this process too, so its sending counts
//!   against the planner: the figure is an upper bound.
//!
//! Then `paired`: alone and with the link, alternated run by run (so that
//! the load of a shared machine falls on both alike), the medians and the
//! median of the per-pair ratios printed. Floor: under 2 %. Last
//! `long-lived`: the console's case, one link up for every run, the
//! vehicle streaming during one run and sending heartbeats only during the
//! next, alternated.
//!
//! Run: `cargo bench --bench link`.

use std::net::UdpSocket;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use mavlink::dialects::common::*;
use wxplan::grid::PlanningGrid;
use wxplan::link::codec::Encoder;
use wxplan::link::{Link, LinkAddr, LinkConfig, LinkEvent, Mode};
use wxplan::mission::Mission;
use wxplan::planner::{Algorithm, RunCtl};
use wxplan::report::Setup;

/// Telemetry rate of the fake vehicle (Hz).
const RATE_HZ: f64 = 50.0;

fn setup() -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml");
    match Setup::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e:#}"),
    }
}

/// One IIWD run: (time from the first iteration's report to the end,
/// iterations in between).
fn run_once(mission: &Mission, grid: &PlanningGrid, seed: u64) -> (Duration, usize) {
    let mut p = Algorithm::Iiwd.planner(mission);
    let first: std::cell::Cell<Option<Instant>> = std::cell::Cell::new(None);
    let o = {
        let mut ctl = RunCtl {
            cancel: None,
            on_progress: Some(Box::new(|_p: &wxplan::planner::Progress<'_>| {
                if first.get().is_none() {
                    first.set(Some(Instant::now()));
                }
            })),
        };
        p.plan(grid, seed, &mut ctl)
    };
    let end = Instant::now();
    match first.get() {
        Some(t) => (end.duration_since(t), o.iterations.saturating_sub(1)),
        None => (Duration::ZERO, 0),
    }
}

fn per_iter((t, it): (Duration, usize)) -> Duration {
    t / it.max(1) as u32
}

/// A fake vehicle streaming telemetry, a link receiving it and a consumer
/// reading it, all running until finished.
struct Telemetry {
    stop: Arc<AtomicBool>,
    /// While raised the vehicle sends its heartbeat only (the link stays
    /// connected, with no telemetry to take).
    quiet: Arc<AtomicBool>,
    vehicle: Option<JoinHandle<u64>>,
    consumer: Option<JoinHandle<(u64, u64)>>,
}

impl Telemetry {
    fn start(lat: f64, lon: f64) -> Telemetry {
        let sock = match UdpSocket::bind("127.0.0.1:0") {
            Ok(s) => s,
            Err(e) => panic!("bind 127.0.0.1:0: {e}"),
        };
        let _ = sock.set_read_timeout(Some(Duration::from_secs(20)));
        let addr = match sock.local_addr() {
            Ok(a) => a,
            Err(e) => panic!("{e}"),
        };
        let stop = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let s = stop.clone();
        // The consumer owns the link, as the console's UI thread does: every
        // event wakes it, and it reads the state.
        let consumer = std::thread::spawn(move || {
            let config = LinkConfig::new(LinkAddr::new(Mode::UdpOut, "127.0.0.1", addr.port()));
            let (tx, rx) = std::sync::mpsc::channel();
            let link = match Link::start_with(config, move |e| {
                let _ = tx.send(e);
            }) {
                Ok(l) => l,
                Err(e) => panic!("{e}"),
            };
            let mut seen: u64 = 0;
            let mut ready = false;
            while !s.load(Ordering::Relaxed) {
                match rx.recv_timeout(Duration::from_millis(200)) {
                    Ok(LinkEvent::Closed) => break,
                    Ok(_) => {
                        let (fix, connected) = link.with_state(|st| (st.position.is_some(), st.connected()));
                        seen += u64::from(fix);
                        if fix && connected && !ready {
                            ready = true;
                            let _ = ready_tx.send(());
                        }
                    }
                    Err(_) => {}
                }
            }
            let positions = link.with_state(|st| st.counters.positions);
            link.shutdown();
            (seen, positions)
        });
        // The ground station's first heartbeat tells the vehicle where it is.
        let mut buf = [0u8; 512];
        let gcs = match sock.recv_from(&mut buf) {
            Ok((_, from)) => from,
            Err(e) => panic!("no GCS heartbeat: {e}"),
        };
        let s = stop.clone();
        let quiet = Arc::new(AtomicBool::new(false));
        let q = quiet.clone();
        let vehicle = std::thread::spawn(move || {
            let mut enc = Encoder::new(1, 1);
            let period = Duration::from_secs_f64(1.0 / RATE_HZ);
            let t0 = Instant::now();
            let mut next = t0;
            let mut k: u64 = 0;
            while !s.load(Ordering::Relaxed) {
                let t = t0.elapsed().as_secs_f64();
                let mut send = |m: &MavMessage| {
                    let _ = sock.send_to(&enc.encode(m), gcs);
                };
                if k.is_multiple_of(RATE_HZ as u64) {
                    send(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                        custom_mode: 10,
                        mavtype: MavType::MAV_TYPE_FIXED_WING,
                        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                            | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
                        system_status: MavState::MAV_STATE_ACTIVE,
                        mavlink_version: 3,
                    }));
                }
                if q.load(Ordering::Relaxed) {
                    k += 1;
                    next += period;
                    std::thread::sleep(next.saturating_duration_since(Instant::now()));
                    continue;
                }
                if k.is_multiple_of(25) {
                    send(&MavMessage::SYS_STATUS(SYS_STATUS_DATA {
                        voltage_battery: 15800,
                        current_battery: 1200,
                        battery_remaining: 80,
                        ..SYS_STATUS_DATA::default()
                    }));
                }
                // 33 m/s to the north-east.
                let d = 33.0 * t;
                send(&MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
                    time_boot_ms: (t * 1000.0) as u32,
                    lat: ((lat + d * std::f64::consts::FRAC_1_SQRT_2 / 111_195.0) * 1e7) as i32,
                    lon: ((lon + d * std::f64::consts::FRAC_1_SQRT_2 / (111_195.0 * lat.to_radians().cos())) * 1e7)
                        as i32,
                    alt: 6_000_000,
                    relative_alt: 4_100_000,
                    vx: 2333,
                    vy: 2333,
                    vz: 0,
                    hdg: 4500,
                }));
                send(&MavMessage::VFR_HUD(VFR_HUD_DATA {
                    airspeed: 33.0,
                    groundspeed: 33.0,
                    heading: 45,
                    throttle: 60,
                    alt: 6000.0,
                    climb: 0.0,
                }));
                k += 1;
                next += period;
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
            }
            k
        });
        if ready_rx.recv_timeout(Duration::from_secs(20)).is_err() {
            panic!("the link never saw the fake vehicle's telemetry");
        }
        Telemetry {
            stop,
            quiet,
            vehicle: Some(vehicle),
            consumer: Some(consumer),
        }
    }

    /// Stops everything; returns (telemetry steps sent, events with a fix,
    /// position messages the link accepted).
    fn finish(mut self) -> (u64, u64, u64) {
        self.stop.store(true, Ordering::Relaxed);
        let sent = self.vehicle.take().and_then(|h| h.join().ok()).unwrap_or(0);
        let (seen, positions) = self.consumer.take().and_then(|h| h.join().ok()).unwrap_or((0, 0));
        (sent, seen, positions)
    }
}

impl Drop for Telemetry {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

fn run_with_link(mission: &Mission, grid: &PlanningGrid, seed: u64) -> (Duration, usize) {
    let (lat, lon) = grid.latlon(grid.start);
    let tel = Telemetry::start(lat, lon);
    let r = run_once(mission, grid, seed);
    let (sent, seen, positions) = tel.finish();
    assert!(
        sent > 0 && seen > 0 && positions > 0,
        "no telemetry flowed: {sent} {seen} {positions}"
    );
    r
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn bench_link(c: &mut Criterion) {
    let s = setup();
    let (mission, grid) = (s.mission.clone(), s.grid.clone());
    if run_once(&mission, &grid, 1).1 == 0 {
        eprintln!("link_telemetry skipped: IIWD does no iterations on this mission");
        return;
    }
    let mut g = c.benchmark_group("link_telemetry");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(30));
    g.bench_function("iiwd_alone_per_iter", |b| {
        b.iter_custom(|n| (0..n).map(|_| per_iter(run_once(&mission, &grid, 1))).sum())
    });
    g.bench_function("iiwd_link50hz_per_iter", |b| {
        b.iter_custom(|n| (0..n).map(|_| per_iter(run_with_link(&mission, &grid, 1))).sum())
    });
    g.finish();

    // Alternated pairs: both halves of a pair meet the same machine load.
    // WXPLAN_LINK_PAIRS=N runs more pairs (and prints the ratios in order).
    let pairs: usize = std::env::var("WXPLAN_LINK_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(15);
    let (mut alone, mut with, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..pairs {
        let (a, w) = if k % 2 == 0 {
            let a = per_iter(run_once(&mission, &grid, 1));
            (a, per_iter(run_with_link(&mission, &grid, 1)))
        } else {
            let w = per_iter(run_with_link(&mission, &grid, 1));
            (per_iter(run_once(&mission, &grid, 1)), w)
        };
        let (a, w) = (a.as_secs_f64() * 1e3, w.as_secs_f64() * 1e3);
        alone.push(a);
        with.push(w);
        ratio.push(w / a);
    }
    if pairs != 15 {
        let line: Vec<String> = ratio.iter().map(|r| format!("{r:.3}")).collect();
        eprintln!("link_telemetry/paired ratios in order: {}", line.join(" "));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let (aa, aw, ar) = (mean(&alone), mean(&with), mean(&ratio));
    let (ma, mw, mr) = (median(&mut alone), median(&mut with), median(&mut ratio));
    eprintln!(
        "link_telemetry/paired ({pairs} pairs, alternated): per iteration alone {ma:.3} ms, \
         with 50 Hz telemetry {mw:.3} ms; median ratio {mr:.4} ({:+.2} %; floor: under +2 %)",
        (mr - 1.0) * 100.0
    );
    // Criterion's figures are means; a few slow runs (four threads on a
    // 2-core machine) move a mean where they leave a median.
    eprintln!(
        "link_telemetry/paired means: alone {aa:.3} ms, with 50 Hz telemetry {aw:.3} ms; mean ratio {ar:.4} ({:+.2} %); slowest with the link {:.3} ms, alone {:.3} ms",
        (ar - 1.0) * 100.0,
        with.last().copied().unwrap_or(f64::NAN),
        alone.last().copied().unwrap_or(f64::NAN)
    );
    long_lived(&mission, &grid);
}

/// The console's own case: one link for the whole session. The same link
/// stays up while IIWD runs, the vehicle streaming 50 Hz telemetry during
/// one run and sending its heartbeat only during the next, alternated.
fn long_lived(mission: &Mission, grid: &PlanningGrid) {
    let (lat, lon) = grid.latlon(grid.start);
    let tel = Telemetry::start(lat, lon);
    let pairs = 21;
    let (mut quiet, mut streaming, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    let run = |q: bool| {
        tel.quiet.store(q, Ordering::Relaxed);
        // Let the change reach the link before the run starts.
        std::thread::sleep(Duration::from_millis(100));
        per_iter(run_once(mission, grid, 1)).as_secs_f64() * 1e3
    };
    for k in 0..pairs {
        let (q, w) = if k % 2 == 0 {
            let q = run(true);
            (q, run(false))
        } else {
            let w = run(false);
            (run(true), w)
        };
        quiet.push(q);
        streaming.push(w);
        ratio.push(w / q);
    }
    let (sent, seen, positions) = tel.finish();
    assert!(sent > 0 && seen > 0 && positions > 0, "no telemetry flowed");
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let ar = mean(&ratio);
    let (mq, mw, mr) = (median(&mut quiet), median(&mut streaming), median(&mut ratio));
    eprintln!(
        "link_telemetry/long-lived ({pairs} pairs on one link, streaming and heartbeat only alternated): \
         per iteration quiet {mq:.3} ms, streaming 50 Hz {mw:.3} ms; median ratio {mr:.4} ({:+.2} %), \
         mean ratio {ar:.4} ({:+.2} %; floor: under +2 %)",
        (mr - 1.0) * 100.0,
        (ar - 1.0) * 100.0
    );
}

criterion_group!(benches, bench_link);
criterion_main!(benches);
