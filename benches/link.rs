//! What a live vehicle link costs the planner: telemetry at 50 Hz.
//!
//! The same form as the console's overhead bench (`planner_rate` in
//! `benches/render.rs`): one IIWD run on the KMG-DLC mission, timed per
//! iteration from the first iteration's report to the end of the run,
//!
//! - `link_telemetry/iiwd_alone_per_iter`: the planner alone, run after run;
//! - `link_telemetry/iiwd_link50hz_per_iter`: the same runs while one link
//!   (its tokio runtime on its own thread), up for the whole benchmark as in
//!   the console, receives a fake vehicle's GLOBAL_POSITION_INT and VFR_HUD
//!   at 50 Hz each, SYS_STATUS at 2 Hz and a heartbeat at 1 Hz over UDP on
//!   127.0.0.1, sends its own heartbeat, and a consumer thread takes every
//!   event and reads the state as the console does. The vehicle runs in
//!   this process too, so its sending counts against the planner: the
//!   figure is an upper bound.
//!
//! Then two paired forms, alone and with telemetry alternated run by run
//! (so that the load of a shared machine falls on both alike), the medians
//! and the median and mean of the per-pair ratios printed: `paired` starts
//! and stops a link for each run with telemetry; `long-lived` keeps one link
//! up and has the vehicle stream during one run and send its heartbeat only
//! during the next. Floor: under 2 %.
//!
//! Every timed run starts on a busy core. On the 2-core VMs here a core
//! that idled (a sleep, a wait for threads to stop) has at times run the
//! next 100 ms or so slower: a 200 ms sleep before a run made its first
//! quarter 60 % slower in 6 runs of 8, and minutes later not at all
//! (`WXPLAN_LINK_SEQ`, below). The link's own stop used to wait up to
//! 200 ms, so the run after a link's was the slow one, whichever kind it
//! was. Runs that follow a pause therefore spin the core first ([`warm`]),
//! so that no form charges that warm-up to one side.
//!
//! `WXPLAN_LINK_SEQ=AAWWzA...` runs that sequence instead (`A` alone, `W`
//! with a link started for the run, `z` the core idle 200 ms, `s` the core
//! spinning 200 ms; no warm-up) and prints each run's quarters and the
//! median by the kind of the step before it.
//!
//! Run: `cargo bench --bench link` (`-- nomatch` for the paired forms only).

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
    let (marks, end, iterations) = run_marked(mission, grid, seed);
    match marks.first() {
        Some(t) => (end.duration_since(*t), iterations.saturating_sub(1)),
        None => (Duration::ZERO, 0),
    }
}

/// One IIWD run: the time of each iteration's report, the end, and the
/// iterations run.
fn run_marked(mission: &Mission, grid: &PlanningGrid, seed: u64) -> (Vec<Instant>, Instant, usize) {
    let mut p = Algorithm::Iiwd.planner(mission);
    let marks = std::cell::RefCell::new(Vec::with_capacity(mission.iiwd.i_max + 1));
    let o = {
        let mut ctl = RunCtl {
            cancel: None,
            deadline: Default::default(),
            on_progress: Some(Box::new(|_p: &wxplan::planner::Progress<'_>| {
                marks.borrow_mut().push(Instant::now());
            })),
        };
        p.plan(grid, seed, &mut ctl)
    };
    (marks.into_inner(), Instant::now(), o.iterations)
}

/// Keeps the core busy for `d`, so that the run that follows starts at full
/// speed (see the module's note).
fn warm(d: Duration) {
    let t = Instant::now();
    while t.elapsed() < d {
        std::hint::spin_loop();
    }
}

/// The warm-up before a run that follows a pause.
const WARM: Duration = Duration::from_millis(100);

fn per_iter((t, it): (Duration, usize)) -> Duration {
    t / it.max(1) as u32
}

/// What the consumer thread receives: the link's events, and the bench's
/// stop (so that stopping does not wait for the next event).
enum Msg {
    Event(LinkEvent),
    Stop,
}

/// A fake vehicle streaming telemetry, a link receiving it and a consumer
/// reading it, all running until finished.
struct Telemetry {
    stop: Arc<AtomicBool>,
    wake: std::sync::mpsc::Sender<Msg>,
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
        let (tx, rx) = std::sync::mpsc::channel();
        let wake = tx.clone();
        // The consumer owns the link, as the console's UI thread does: every
        // event wakes it, and it reads the state.
        let spawned = std::thread::Builder::new()
            .name("bench-consumer".into())
            .spawn(move || {
                let config = LinkConfig::new(LinkAddr::new(Mode::UdpOut, "127.0.0.1", addr.port()));
                let link = match Link::start_with(config, move |e| {
                    let _ = tx.send(Msg::Event(e));
                }) {
                    Ok(l) => l,
                    Err(e) => panic!("{e}"),
                };
                let mut seen: u64 = 0;
                let mut ready = false;
                loop {
                    match rx.recv() {
                        Ok(Msg::Stop | Msg::Event(LinkEvent::Closed)) | Err(_) => break,
                        Ok(Msg::Event(_)) => {
                            let (fix, connected) = link.with_state(|st| (st.position.is_some(), st.connected()));
                            seen += u64::from(fix);
                            if fix && connected && !ready {
                                ready = true;
                                let _ = ready_tx.send(());
                            }
                        }
                    }
                }
                let positions = link.with_state(|st| st.counters.positions);
                link.shutdown();
                (seen, positions)
            });
        let consumer = match spawned {
            Ok(h) => h,
            Err(e) => panic!("cannot start the consumer thread: {e}"),
        };
        // The ground station's first heartbeat tells the vehicle where it is.
        let mut buf = [0u8; 512];
        let gcs = match sock.recv_from(&mut buf) {
            Ok((_, from)) => from,
            Err(e) => panic!("no GCS heartbeat: {e}"),
        };
        let s = stop.clone();
        let quiet = Arc::new(AtomicBool::new(false));
        let q = quiet.clone();
        let spawned = std::thread::Builder::new().name("bench-vehicle".into()).spawn(move || {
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
        let vehicle = match spawned {
            Ok(h) => h,
            Err(e) => panic!("cannot start the vehicle thread: {e}"),
        };
        if ready_rx.recv_timeout(Duration::from_secs(20)).is_err() {
            panic!("the link never saw the fake vehicle's telemetry");
        }
        Telemetry {
            stop,
            wake,
            quiet,
            vehicle: Some(vehicle),
            consumer: Some(consumer),
        }
    }

    /// Stops everything; returns (telemetry steps sent, events with a fix,
    /// position messages the link accepted).
    fn finish(mut self) -> (u64, u64, u64) {
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.wake.send(Msg::Stop);
        let sent = self.vehicle.take().and_then(|h| h.join().ok()).unwrap_or(0);
        let (seen, positions) = self.consumer.take().and_then(|h| h.join().ok()).unwrap_or((0, 0));
        (sent, seen, positions)
    }
}

impl Drop for Telemetry {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.wake.send(Msg::Stop);
    }
}

fn run_with_link(mission: &Mission, grid: &PlanningGrid, seed: u64) -> (Duration, usize) {
    let (lat, lon) = grid.latlon(grid.start);
    let tel = Telemetry::start(lat, lon);
    warm(WARM);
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
    if let Ok(seq) = std::env::var("WXPLAN_LINK_SEQ") {
        sequence(&mission, &grid, &seq);
        return;
    }
    let mut g = c.benchmark_group("link_telemetry");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(30));
    g.bench_function("iiwd_alone_per_iter", |b| {
        b.iter_custom(|n| (0..n).map(|_| per_iter(run_once(&mission, &grid, 1))).sum())
    });
    {
        // One link for the whole benchmark, as in the console.
        let (lat, lon) = grid.latlon(grid.start);
        let tel = Telemetry::start(lat, lon);
        g.bench_function("iiwd_link50hz_per_iter", |b| {
            b.iter_custom(|n| (0..n).map(|_| per_iter(run_once(&mission, &grid, 1))).sum())
        });
        let (sent, seen, positions) = tel.finish();
        assert!(sent > 0 && seen > 0 && positions > 0, "no telemetry flowed");
    }
    // The same as the first, measured again after the link's: how far two
    // runs of the same benchmark differ on this machine.
    g.bench_function("iiwd_alone_again_per_iter", |b| {
        b.iter_custom(|n| (0..n).map(|_| per_iter(run_once(&mission, &grid, 1))).sum())
    });
    g.finish();

    // Alternated pairs: both halves of a pair meet the same machine load.
    // WXPLAN_LINK_PAIRS=N runs more pairs (and prints the ratios in order).
    let pairs: usize = std::env::var("WXPLAN_LINK_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(31);
    let (mut alone, mut with, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..pairs {
        // A run alone after one with the link follows the link's stop: it
        // warms the core first, as a run with the link does after its start.
        let alone_run = || {
            warm(WARM);
            per_iter(run_once(&mission, &grid, 1))
        };
        let (a, w) = if k % 2 == 0 {
            let a = alone_run();
            (a, per_iter(run_with_link(&mission, &grid, 1)))
        } else {
            let w = per_iter(run_with_link(&mission, &grid, 1));
            (alone_run(), w)
        };
        let (a, w) = (a.as_secs_f64() * 1e3, w.as_secs_f64() * 1e3);
        alone.push(a);
        with.push(w);
        ratio.push(w / a);
    }
    if std::env::var("WXPLAN_LINK_PAIRS").is_ok() {
        let line: Vec<String> = ratio.iter().map(|r| format!("{r:.3}")).collect();
        eprintln!("link_telemetry/paired ratios in order: {}", line.join(" "));
    }
    summary(
        &format!("paired ({pairs} pairs, a link started for each run with telemetry)"),
        ("alone", &alone),
        ("with 50 Hz telemetry", &with),
        &ratio,
    );
    long_lived(&mission, &grid);
}

/// Prints a paired form's figures: the medians per iteration, the median
/// of the per-pair ratios with its bootstrap 95 % interval (the figure the
/// floor is read on), the mean ratio, and how many runs of each kind were
/// over 10 % slower than that kind's median (a stall of the shared host
/// falls on one run of a pair and moves the mean, not the median).
fn summary(form: &str, (a_name, a): (&str, &[f64]), (b_name, b): (&str, &[f64]), ratio: &[f64]) {
    let mean = ratio.iter().sum::<f64>() / ratio.len().max(1) as f64;
    let (mr, lo, hi) = median_ci(ratio);
    let (ma, mb) = (median(&mut a.to_vec()), median(&mut b.to_vec()));
    let slow = |v: &[f64], m: f64| v.iter().filter(|x| **x > 1.1 * m).count();
    let pct = |r: f64| (r - 1.0) * 100.0;
    eprintln!(
        "link_telemetry/{form}: per iteration {a_name} {ma:.3} ms, {b_name} {mb:.3} ms; \
         median ratio {mr:.4} ({:+.2} %, 95 % interval {:+.2} to {:+.2} %; floor: under +2 %); \
         mean ratio {mean:.4} ({:+.2} %); runs over 10 % slower than their median: {a_name} {}, {b_name} {}",
        pct(mr),
        pct(lo),
        pct(hi),
        pct(mean),
        slow(a, ma),
        slow(b, mb)
    );
}

/// One thread of this process (`/proc/self/task`).
struct ThreadStat {
    tid: u64,
    name: String,
    /// CPU time so far.
    cpu_ns: u64,
    /// Involuntary context switches so far (times taken off its core).
    preempted: u64,
}

/// This process's threads.
fn threads() -> Vec<ThreadStat> {
    let mut out = Vec::new();
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return out;
    };
    for e in dir.flatten() {
        let Some(tid) = e.file_name().to_str().and_then(|t| t.parse::<u64>().ok()) else {
            continue;
        };
        let read = |f: &str| std::fs::read_to_string(e.path().join(f)).unwrap_or_default();
        let ns = read("schedstat")
            .split_whitespace()
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0);
        let preempted = read("status")
            .lines()
            .find_map(|l| l.strip_prefix("nonvoluntary_ctxt_switches:"))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(0);
        out.push(ThreadStat {
            tid,
            name: read("comm").trim().to_string(),
            cpu_ns: ns,
            preempted,
        });
    }
    out
}

/// This thread's id.
fn own_tid() -> u64 {
    std::fs::read_link("/proc/thread-self")
        .ok()
        .and_then(|p| p.file_name().and_then(|n| n.to_str()).and_then(|n| n.parse().ok()))
        .unwrap_or(0)
}

/// The median of `v` and a bootstrap 95 % interval for it (fixed seed).
fn median_ci(v: &[f64]) -> (f64, f64, f64) {
    use rand::{RngExt, SeedableRng};
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut m: Vec<f64> = (0..2000)
        .map(|_| {
            let mut r: Vec<f64> = (0..v.len()).map(|_| v[rng.random_range(0..v.len())]).collect();
            median(&mut r)
        })
        .collect();
    m.sort_by(f64::total_cmp);
    let mut all = v.to_vec();
    (median(&mut all), m[50], m[1949])
}

/// What the link's threads cost while the planner ran: CPU time of each
/// other thread, and the planner thread's own CPU time and involuntary
/// context switches (times it was taken off its core).
#[derive(Default)]
struct Cost {
    wall_s: f64,
    planner_ns: u64,
    preempted: u64,
    others: std::collections::BTreeMap<String, u64>,
}

impl Cost {
    fn add(&mut self, me: u64, before: &[ThreadStat], after: &[ThreadStat], wall: Duration) {
        self.wall_s += wall.as_secs_f64();
        for t in after {
            let (ns0, pre0) = before
                .iter()
                .find(|b| b.tid == t.tid)
                .map_or((0, 0), |b| (b.cpu_ns, b.preempted));
            if t.tid == me {
                self.planner_ns += t.cpu_ns.saturating_sub(ns0);
                self.preempted += t.preempted.saturating_sub(pre0);
            } else {
                *self.others.entry(t.name.clone()).or_default() += t.cpu_ns.saturating_sub(ns0);
            }
        }
    }

    fn line(&self) -> String {
        let per_s = |ns: u64| ns as f64 / 1e6 / self.wall_s.max(1e-9);
        let others: Vec<String> = self
            .others
            .iter()
            .filter(|(_, ns)| **ns > 0)
            .map(|(n, ns)| format!("{n} {:.2} ms/s", per_s(*ns)))
            .collect();
        let total: u64 = self.others.values().sum();
        format!(
            "planner {:.0} ms/s, taken off its core {:.1} times/s; others {} (together {:.2} % of the planner's CPU)",
            per_s(self.planner_ns),
            self.preempted as f64 / self.wall_s.max(1e-9),
            others.join(", "),
            100.0 * total as f64 / self.planner_ns.max(1) as f64
        )
    }
}

/// The console's own case: one link for the whole session. The same link
/// stays up while IIWD runs, the vehicle streaming 50 Hz telemetry during
/// one run and sending its heartbeat only during the next, alternated.
/// `WXPLAN_LINK_LONG_PAIRS=N` runs N pairs (61).
fn long_lived(mission: &Mission, grid: &PlanningGrid) {
    let (lat, lon) = grid.latlon(grid.start);
    let tel = Telemetry::start(lat, lon);
    let pairs: usize = std::env::var("WXPLAN_LINK_LONG_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(61);
    let me = own_tid();
    let (mut quiet, mut streaming, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    let (mut quiet_cost, mut streaming_cost) = (Cost::default(), Cost::default());
    let mut run = |q: bool| {
        tel.quiet.store(q, Ordering::Relaxed);
        // Let the change reach the link before the run starts, the core
        // kept busy.
        warm(WARM);
        let before = threads();
        let t = Instant::now();
        let ms = per_iter(run_once(mission, grid, 1)).as_secs_f64() * 1e3;
        let wall = t.elapsed();
        let cost = if q { &mut quiet_cost } else { &mut streaming_cost };
        cost.add(me, &before, &threads(), wall);
        ms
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
    summary(
        &format!("long-lived ({pairs} pairs on one link, streaming and heartbeat only alternated)"),
        ("quiet", &quiet),
        ("streaming 50 Hz", &streaming),
        &ratio,
    );
    eprintln!(
        "link_telemetry/long-lived CPU while streaming: {}",
        streaming_cost.line()
    );
    eprintln!("link_telemetry/long-lived CPU while quiet:     {}", quiet_cost.line());
}

/// `WXPLAN_LINK_SEQ`: runs `seq` (`A` alone, `W` with a link started for
/// the run, `z` idle 200 ms, `s` spin 200 ms; nothing warms the core) and
/// prints each run's four quarters of iterations (ms) and the median per
/// iteration by the step before it.
fn sequence(mission: &Mission, grid: &PlanningGrid, seq: &str) {
    let mut by: std::collections::BTreeMap<(char, char), Vec<f64>> = Default::default();
    let mut prev = '-';
    for (k, c) in seq.chars().enumerate() {
        let tel = match c {
            'A' => None,
            'W' => {
                let (lat, lon) = grid.latlon(grid.start);
                Some(Telemetry::start(lat, lon))
            }
            'z' | 's' => {
                let d = Duration::from_millis(200);
                if c == 'z' {
                    std::thread::sleep(d);
                } else {
                    warm(d);
                }
                prev = c;
                continue;
            }
            _ => continue,
        };
        let (m, _, _) = run_marked(mission, grid, 1);
        if let Some(t) = tel {
            let _ = t.finish();
        }
        if m.len() < 5 {
            continue;
        }
        let q = m.len() / 4;
        let part = |a: usize, b: usize| m[b].duration_since(m[a]).as_secs_f64() * 1e3;
        let ms = part(0, m.len() - 1) / (m.len() - 1) as f64;
        eprintln!(
            "seq {k} {prev}{c} per iteration {ms:.4} ms; quarters {:.1} {:.1} {:.1} {:.1} ms",
            part(0, q),
            part(q, 2 * q),
            part(2 * q, 3 * q),
            part(3 * q, m.len() - 1)
        );
        by.entry((prev, c)).or_default().push(ms);
        prev = c;
    }
    for ((p, c), mut v) in by {
        eprintln!(
            "seq after {p}: {c} n {} median {:.4} ms per iteration",
            v.len(),
            median(&mut v)
        );
    }
}

criterion_group!(benches, bench_link);
criterion_main!(benches);
