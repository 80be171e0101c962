//! Key press to frame, and idle wake-ups, of the console's own loop
//! ([`wxplan::tui::frame_loop`], the one the terminal runs) over a
//! `TestBackend` terminal: the console on `missions/kmg-dlc.toml` with its
//! real planners and workers, not scripted.
//!
//! 1. Idle: once the run and the optimum are done, the context switches of
//!    every thread of the process (`/proc/self/task/*/status`, voluntary and
//!    not, this measuring thread left out) over `IDLE_S` seconds, per second.
//! 2. Latency: `c` starts the comparison on its worker pool; while it
//!    computes, a key every 30-70 ms (a key the comparison overlay ignores,
//!    so each press only asks for a redraw); for each press, the time from
//!    sending the key into the console's channel (where the terminal's
//!    input thread sends it) to the end of the first frame drawn after it.
//!
//! Run: `cargo run --release --example latency [-- WxH]` (default 80x24).
//! Figures depend on the machine and its load; nothing here asserts them.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use wxplan::app::OptimumState;
use wxplan::app::compare::CompareState;
use wxplan::app::config::Config;
use wxplan::app::keys::Key;
use wxplan::mission::Mission;
use wxplan::tui::{self, Engine, Msg, Prepared, Recv};
use wxplan::ui::{self, Theme};

const IDLE_S: u64 = 5;
const MAX_PRESSES: usize = 400;

fn switches(skip: &str) -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    dir.filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy() != skip)
        .filter_map(|e| std::fs::read_to_string(e.path().join("status")).ok())
        .map(|s| {
            s.lines()
                .filter(|l| l.contains("ctxt_switches"))
                .filter_map(|l| l.split_whitespace().last()?.parse::<u64>().ok())
                .sum::<u64>()
        })
        .sum()
}

fn own_tid() -> String {
    std::fs::read_link("/proc/thread-self")
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_default()
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn main() -> anyhow::Result<()> {
    let size = std::env::args()
        .nth(1)
        .map(|s| tui::parse_size(&s))
        .transpose()?
        .unwrap_or((80, 24));
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/kmg-dlc.toml");
    let mission = Mission::load(&path)?;
    let engine = Engine::for_mission(&mission)?;
    let config = Config::default();
    let period = config.settings.frame_period();
    let p = Prepared {
        mission,
        settings: config.settings.clone(),
        config,
        theme: Theme {
            ascii: false,
            color: true,
            light: false,
        },
        seed: 1,
    };
    let mut rt = tui::runtime(&p, engine, size, false);
    // The run and the optimum first, so that idle is idle.
    while rt.app.running() || matches!(rt.app.optimum.state, OptimumState::Computing) {
        if rt.recv_timeout(Duration::from_secs(60)) == Recv::Closed {
            anyhow::bail!("the console's channel closed");
        }
        rt.drain();
    }
    let mut term = Terminal::new(TestBackend::new(size.0, size.1))?;
    let tx = rt.sender();
    let sent: Arc<Mutex<Vec<Instant>>> = Arc::default();
    let drawn: Arc<Mutex<Vec<Instant>>> = Arc::default();
    let computing = Arc::new(Mutex::new(None::<bool>));
    let idle = Arc::new(Mutex::new((0u64, 0usize)));
    let driver = {
        let (sent, drawn, computing, idle) = (sent.clone(), drawn.clone(), computing.clone(), idle.clone());
        std::thread::spawn(move || {
            let me = own_tid();
            // Let the first frame go out, then nothing happens.
            std::thread::sleep(Duration::from_millis(500));
            let (s0, d0) = (switches(&me), drawn.lock().map_or(0, |d| d.len()));
            std::thread::sleep(Duration::from_secs(IDLE_S));
            let (s1, d1) = (switches(&me), drawn.lock().map_or(0, |d| d.len()));
            if let Ok(mut i) = idle.lock() {
                *i = (s1 - s0, d1 - d0);
            }
            let _ = tx.send(Msg::Key(Key::char('c')));
            // Wait until the comparison computes, then press while it does.
            let t0 = Instant::now();
            while computing.lock().map_or(None, |c| *c) != Some(true) && t0.elapsed() < Duration::from_secs(30) {
                std::thread::sleep(Duration::from_millis(5));
            }
            let mut rng = 0x9e3779b97f4a7c15u64;
            for _ in 0..MAX_PRESSES {
                if computing.lock().map_or(None, |c| *c) != Some(true) {
                    break;
                }
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                std::thread::sleep(Duration::from_millis(30 + rng % 41));
                if let Ok(mut s) = sent.lock() {
                    s.push(Instant::now());
                }
                let _ = tx.send(Msg::Key(Key::char('x')));
            }
            let _ = tx.send(Msg::Signal("the end of the benchmark".into()));
        })
    };
    let started = Instant::now();
    tui::frame_loop(
        &mut rt,
        period,
        || Ok(()),
        |rt| {
            term.draw(|f| {
                ui::draw(&rt.app, &rt.keymap, &rt.theme, f.area(), f.buffer_mut());
            })?;
            let now = Instant::now();
            if let Ok(mut d) = drawn.lock() {
                d.push(now);
            }
            if let Ok(mut c) = computing.lock() {
                *c = Some(matches!(rt.app.compare.state, CompareState::Computing { .. }));
            }
            Ok(())
        },
    )?;
    let _ = driver.join();
    rt.shutdown();
    let (sw, frames) = idle.lock().map(|i| *i).unwrap_or_default();
    let sent = sent.lock().map(|s| s.clone()).unwrap_or_default();
    let drawn = drawn.lock().map(|d| d.clone()).unwrap_or_default();
    let mut lat: Vec<f64> = sent
        .iter()
        .filter_map(|&s| drawn.iter().find(|&&d| d >= s).map(|d| (*d - s).as_secs_f64() * 1e3))
        .collect();
    lat.sort_by(f64::total_cmp);
    println!(
        "idle: {:.1} wake-ups/s (context switches of all threads over {IDLE_S} s), {frames} frames drawn",
        sw as f64 / IDLE_S as f64
    );
    println!(
        "key to frame while `c` computes ({}x{}, frame cap {} ms): {} presses, median {:.1} ms, p95 {:.1} ms, max {:.1} ms ({:.1} s in all)",
        size.0,
        size.1,
        period.as_millis(),
        lat.len(),
        pct(&lat, 0.5),
        pct(&lat, 0.95),
        lat.last().copied().unwrap_or(f64::NAN),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
