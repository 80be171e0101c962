//! The console runtime: terminal lifecycle, event loop, worker threads and
//! key scripts.
//!
//! Plain threads, no async runtime: a thread reads terminal events
//! (crossterm `poll`, waking only for an event), a thread turns
//! signals into messages, worker threads run the planner and the optimum,
//! and the UI thread waits on one channel for all of them. It handles every
//! queued message, then draws at most once per frame period (default 10 fps)
//! when something changed, inside a synchronized update; with nothing
//! happening it sleeps in `recv` and draws nothing.
//!
//! ```text
//! input thread --Msg::Key/Resize--+
//! signal thread --Msg::Signal-----+--> channel --> Runtime::handle --> keymap --> update --> effects
//! run worker --Msg::Action + Wake-+                                                       |
//! optimum worker --Msg::Action----+          spawn / pause / step / rate / export <------+
//! ```

pub mod compare;
pub mod flyer;
pub mod job;
pub mod link;
pub mod runtime;
pub mod script;
pub mod terminal;
pub mod worker;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use crossterm::execute;
use crossterm::terminal::{BeginSynchronizedUpdate, EndSynchronizedUpdate};

pub use runtime::{Msg, Recv, Runtime};
pub use wxplan_core::world::{Engine, MissionWorld, PlannerFactory, World};

use crate::app::App;
use crate::app::config::{Config, Settings};
use crate::app::theme_name::ThemeName;
use crate::ui::{self, Theme};
use wxplan_core::flight::Events;
use wxplan_core::mission::Mission;

/// The mission `wxplan` opens with no arguments.
pub const DEFAULT_MISSION: &str = "missions/kmg-dlc.toml";

/// The default mission as built into the binary (synthetic weather, no
/// files of its own), for `wxplan` run outside the repository.
const DEFAULT_MISSION_TEXT: &str = include_str!("../../../../missions/kmg-dlc.toml");

/// The planner seed when none is given.
pub const DEFAULT_SEED: u64 = 1;

/// The screen size of a scripted run when none is given.
pub const DEFAULT_SCRIPT_SIZE: (u16, u16) = (80, 24);

/// `wxplan tui`: the console.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct TuiArgs {
    /// The mission file (TOML) [default: missions/kmg-dlc.toml, or the copy
    /// built into the binary when there is no such file].
    pub mission: Option<PathBuf>,
    /// Replay a key script headlessly and print the final screen as text.
    #[arg(long, value_name = "FILE")]
    pub keys: Option<PathBuf>,
    /// Screen size of a scripted run, WxH [default: 80x24].
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u16, u16)>,
    /// Planner seed [default: 1].
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// ASCII glyphs only.
    #[arg(long)]
    pub ascii: bool,
    /// Colours: dark, light or mono (bold, reverse, underline only)
    /// [default: the config's `theme`, else mono where NO_COLOR is set or
    /// TERM shows no colour (dumb, vt100, ...), else dark].
    #[arg(long, value_name = "NAME")]
    pub theme: Option<ThemeName>,
    /// Where `e` and `w` write their files [default: the config's
    /// `export_dir`, else the current folder].
    #[arg(long, value_name = "DIR")]
    pub export_dir: Option<PathBuf>,
    /// Console config (TOML): frame rate, glyphs, colour, key bindings.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Sudden hazards and early forecasts for fly mode (`p`), as for `wxplan fly`.
    #[arg(long, value_name = "FILE")]
    pub events: Option<PathBuf>,
    /// A vehicle link: udpin:HOST:PORT (listen), udpout:HOST:PORT (send
    /// to) or tcp:HOST:PORT, as MAVProxy writes them. Nothing listens without it.
    #[arg(long, value_name = "ADDR")]
    pub link: Option<String>,
    /// With --link: only this system id is the vehicle (default: the first heard).
    #[arg(long, value_name = "N", requires = "link")]
    pub target_system: Option<u8>,
    /// Longest a key script may run, in seconds [default: 60]; a wait still
    /// going then is an error naming its line.
    #[arg(long, value_name = "S", value_parser = parse_timeout)]
    pub timeout: Option<Duration>,
    /// The most a key script's `screen` items may print, in MB (10^6 bytes)
    /// [default: 64, at most 100000]; a `screen` past it is an error naming
    /// its line.
    #[arg(long, value_name = "MB", value_parser = parse_max_output)]
    pub max_output: Option<f64>,
    /// A lesson (TOML) on the console, as `wxplan lesson FILE` shows it.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["keys", "mission"])]
    pub lesson: Option<PathBuf>,
}

/// Parses `--timeout S`: the core's one reading of it.
pub use wxplan_core::deadline::{TimeoutError, parse_timeout};

/// A `--max-output` that is not a number of MB in (0, 100000].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected MB in (0, {max}], such as 64, got `{0}`", max = script::MAX_OUTPUT_MB)]
pub struct MaxOutputError(String);

/// Parses `--max-output MB`.
pub fn parse_max_output(s: &str) -> Result<f64, MaxOutputError> {
    let err = || MaxOutputError(crate::app::text::excerpt(s));
    let mb: f64 = s.trim().parse().map_err(|_| err())?;
    if !(mb > 0.0 && mb <= script::MAX_OUTPUT_MB as f64) {
        return Err(err());
    }
    Ok(mb)
}

/// The largest screen a key script renders (columns and rows).
pub const MAX_SCRIPT_SIZE: u16 = 1000;

/// A `--size` that is not `WxH`, or is larger than [`MAX_SCRIPT_SIZE`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SizeError {
    #[error("expected a size WxH such as 100x30, got `{0}`")]
    NotSize(String),
    #[error("{0} is larger than {MAX_SCRIPT_SIZE}x{MAX_SCRIPT_SIZE} (the most a key script renders)")]
    TooLarge(String),
    #[error("{0} has no cells: expected a width and height of at least 1")]
    Empty(String),
}

/// Parses `WxH`, e.g. `100x30`.
pub fn parse_size(s: &str) -> Result<(u16, u16), SizeError> {
    let shown = crate::app::text::excerpt(s);
    let err = || SizeError::NotSize(shown.clone());
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(err)?;
    // Digits that overflow u16 are a size too large, not a typo.
    let dim = |t: &str| -> Result<u64, SizeError> {
        let t = t.trim();
        if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
            return Err(err());
        }
        Ok(t.parse::<u64>().unwrap_or(u64::MAX))
    };
    let (w, h) = (dim(w)?, dim(h)?);
    if w == 0 || h == 0 {
        return Err(SizeError::Empty(shown));
    }
    let max = u64::from(MAX_SCRIPT_SIZE);
    if w > max || h > max {
        return Err(SizeError::TooLarge(shown));
    }
    Ok((w as u16, h as u16))
}

/// Everything read and checked before the terminal is touched.
pub struct Prepared {
    pub mission: Mission,
    pub settings: Settings,
    pub config: Config,
    pub theme: Theme,
    pub seed: u64,
}

/// Reads the config and the mission (errors print normally, before raw mode).
pub fn prepare(args: &TuiArgs) -> anyhow::Result<Prepared> {
    let config = match &args.config {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    for w in &config.warnings {
        eprintln!("{w}");
    }
    let mission = match &args.mission {
        Some(path) => Mission::load(path)?,
        // The file where there is one (the repository's, which may have
        // been edited), else the copy built in.
        None if Path::new(DEFAULT_MISSION).exists() => Mission::load(Path::new(DEFAULT_MISSION))?,
        None => Mission::parse(
            DEFAULT_MISSION_TEXT,
            "the built-in default mission (missions/kmg-dlc.toml)",
        )?,
    };
    let mut settings = config.settings.clone();
    if let Some(dir) = &args.export_dir {
        settings.export_dir = dir.clone();
    }
    // TERM is the terminal's only on the terminal: key scripts print the
    // same screens anywhere.
    let term = std::env::var("TERM").ok().filter(|_| args.keys.is_none());
    let name = ui::theme::pick_theme(
        args.theme,
        settings.theme,
        settings.color,
        ui::theme::no_color_from_env(),
        term.as_deref(),
    );
    let theme = Theme::named(args.ascii || settings.ascii, name);
    Ok(Prepared {
        mission,
        settings,
        config,
        theme,
        seed: args.seed.unwrap_or(DEFAULT_SEED),
    })
}

/// The events file of `--events`, checked against the mission's grid (no
/// file: no events).
pub fn load_events(args: &TuiArgs, mission: &Mission) -> anyhow::Result<Events> {
    match &args.events {
        Some(path) => Ok(Events::load(path, mission.grid_bounds())?),
        None => Ok(Events::default()),
    }
}

/// A runtime for a prepared console and an engine.
pub fn runtime(p: &Prepared, engine: Engine, size: (u16, u16), scripted: bool) -> Runtime {
    let (mut app, mut effects) = App::new(
        p.mission.clone(),
        engine.world.valid_times(),
        p.seed,
        p.settings.level_step_m,
    );
    if let Some(r) = p.settings.start_rate {
        effects.extend(app.cap_rate(r));
        // A class starts at iteration 0, paused: space sets it going.
        app.start_paused(&mut effects);
    }
    app.source = engine.world.info();
    Runtime::new(
        app,
        effects,
        p.config.keymap.clone(),
        p.theme,
        engine,
        &p.settings.export_dir,
        size,
        scripted,
    )
}

/// Runs the console: interactive on the terminal, or a key script.
pub fn run(args: &TuiArgs) -> anyhow::Result<()> {
    let p = prepare(args)?;
    let events = load_events(args, &p.mission)?;
    let engine = Engine::for_mission(&p.mission)?;
    match &args.keys {
        Some(keys) => {
            let script = read_script(keys)?;
            let size = args.size.unwrap_or(DEFAULT_SCRIPT_SIZE);
            let mut rt = runtime(&p, engine, size, true);
            rt.set_events(events);
            start_link(args, &p.mission, &mut rt)?;
            let origin = keys.display().to_string();
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            let timeout = args.timeout.unwrap_or(script::DEFAULT_TIMEOUT);
            let max_output = args
                .max_output
                .map_or(script::DEFAULT_MAX_OUTPUT_MB * 1_000_000, |mb| (mb * 1e6) as u64);
            script::run_within(
                &mut rt,
                &script,
                &origin,
                timeout,
                max_output,
                &mut out,
                &mut std::io::stderr(),
            )?;
            Ok(())
        }
        None => {
            if args.size.is_some() {
                bail!("--size applies to scripted runs (--keys); the console takes the terminal's size");
            }
            if args.timeout.is_some() {
                bail!("--timeout applies to scripted runs (--keys)");
            }
            if args.max_output.is_some() {
                bail!("--max-output applies to scripted runs (--keys)");
            }
            let mut rt = runtime(&p, engine, (80, 24), false);
            // On the terminal, ASCII also when its locale or TERM cannot show
            // the Unicode glyphs (key scripts print the same screens anywhere).
            rt.theme.ascii |= crate::ui::theme::ascii_from_env();
            rt.set_events(events);
            start_link(args, &p.mission, &mut rt)?;
            interactive(&mut rt, &p.settings)
        }
    }
}

/// Starts the link of `--link`, if given (before the terminal is touched,
/// so an address error prints normally).
pub fn start_link(args: &TuiArgs, mission: &Mission, rt: &mut Runtime) -> anyhow::Result<()> {
    let Some(addr) = &args.link else {
        return Ok(());
    };
    let parsed: wxplan_link::LinkAddr = addr.parse()?;
    // The jump limit takes the strongest wind of the grid in force, once
    // built (the runtime follows it, see LinkSide::follow_grid).
    let wind = rt
        .app
        .grid
        .as_deref()
        .map_or(link::WIND_BEFORE_GRID_KMH, wxplan_core::grid::vehicle::max_wind_kmh);
    let side = link::LinkSide::start(parsed, args.target_system, mission, wind, rt.sender())?;
    let mut view = crate::app::link::LinkView::new(addr);
    view.lost_after_s = side.lost_after().as_secs_f64();
    rt.app.link = Some(view);
    rt.dispatch(crate::app::Action::Link(crate::app::link::LinkAction::State(Box::new(
        side.snapshot_at(rt.now()),
    ))));
    rt.link = Some(side);
    Ok(())
}

fn read_script(path: &Path) -> anyhow::Result<script::Script> {
    let text = wxplan_core::files::read::text(path, wxplan_core::files::read::Kind::KeyScript)?;
    Ok(script::Script::parse(&text, &path.display().to_string())?)
}

/// The terminal loop.
fn interactive(rt: &mut Runtime, settings: &Settings) -> anyhow::Result<()> {
    interactive_with(
        rt,
        settings,
        |_| {},
        |rt, area, buf| {
            ui::draw(&rt.app, &rt.keymap, &rt.theme, area, buf);
        },
    )
}

/// The terminal loop with a front end's own steps: `update` before each
/// frame (it may dispatch actions), `view` to draw it.
pub fn interactive_with(
    rt: &mut Runtime,
    settings: &Settings,
    mut update: impl FnMut(&mut Runtime),
    view: impl Fn(&Runtime, ratatui::layout::Rect, &mut ratatui::buffer::Buffer),
) -> anyhow::Result<()> {
    let period = settings.frame_period();
    let (mut term, guard) = terminal::enter(settings.mouse).context("cannot set up the terminal")?;
    let stop = Arc::new(AtomicBool::new(false));
    terminal::spawn_input(rt.sender(), stop.clone());
    terminal::spawn_signals(rt.sender()).context("cannot install the signal handlers")?;
    let resumed = std::cell::Cell::new(false);
    let result = frame_loop(
        rt,
        period,
        || {
            terminal::suspend().context("cannot suspend the console")?;
            resumed.set(true);
            Ok(())
        },
        |rt| {
            // Back from `fg`: the whole screen again.
            if resumed.replace(false) {
                terminal::redraw_all(&mut term)?;
            }
            update(rt);
            execute!(std::io::stdout(), BeginSynchronizedUpdate)?;
            let drawn = term
                .draw(|f| {
                    view(rt, f.area(), f.buffer_mut());
                })
                .map(|frame| (frame.area.width, frame.area.height));
            execute!(std::io::stdout(), EndSynchronizedUpdate)?;
            rt.size = drawn?;
            Ok(())
        },
    );
    stop.store(true, Ordering::Relaxed);
    rt.shutdown();
    drop(term);
    drop(guard);
    let _ = std::io::stdout().flush();
    result?;
    if let Some(sig) = &rt.stopped_by {
        return Err(Stopped { signal: sig.clone() }.into());
    }
    Ok(())
}

/// The console's main loop, apart from the terminal: waits for messages
/// (no wake-up while nothing happens), handles them, and calls `draw` when
/// the screen changed: at once after a key, else at most once a `period`
/// (the frame-rate cap, which paces the workers' progress), until
/// the console quits or its channel closes. `suspend` runs after `ctrl+z`.
/// The terminal loop and the latency benchmark (`examples/latency.rs`)
/// both run it.
pub fn frame_loop(
    rt: &mut Runtime,
    period: Duration,
    mut suspend: impl FnMut() -> anyhow::Result<()>,
    mut draw: impl FnMut(&mut Runtime) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut dirty = true;
    let mut next_frame = Instant::now();
    let mut next_tick = Instant::now() + runtime::TICK;
    loop {
        let mut timeout = if dirty {
            next_frame.saturating_duration_since(Instant::now())
        } else {
            Duration::from_secs(3600)
        };
        // With a link, the clock ticks: its ages count on in silence.
        if rt.link.is_some() {
            timeout = timeout.min(next_tick.saturating_duration_since(Instant::now()));
        }
        if rt.recv_timeout(timeout) == Recv::Closed {
            break;
        }
        rt.drain();
        if rt.link.is_some() && Instant::now() >= next_tick {
            rt.tick();
            next_tick = Instant::now() + runtime::TICK;
        }
        if rt.app.quit {
            break;
        }
        if std::mem::take(&mut rt.suspend) {
            suspend()?;
            dirty = true;
        }
        dirty |= rt.take_dirty();
        // A key is answered at once; the cap paces what the workers report.
        let keyed = rt.take_keyed();
        if dirty && (keyed || Instant::now() >= next_frame) {
            draw(rt)?;
            dirty = false;
            next_frame = Instant::now() + period;
        }
    }
    Ok(())
}

/// The console stopped on a signal; it exits with 128 + the signal's number.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("stopped by {signal}")]
pub struct Stopped {
    pub signal: String,
}

impl Stopped {
    /// 128 + N, as shells report a process a signal ended.
    pub fn exit_code(&self) -> u8 {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
        let n = match self.signal.as_str() {
            "SIGHUP" => SIGHUP,
            "SIGINT" => SIGINT,
            "SIGQUIT" => SIGQUIT,
            _ => SIGTERM,
        };
        (128 + n) as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_exit_with_128_plus_their_number() {
        let code = |s: &str| Stopped { signal: s.into() }.exit_code();
        assert_eq!(code("SIGHUP"), 129);
        assert_eq!(code("SIGINT"), 130);
        assert_eq!(code("SIGQUIT"), 131);
        assert_eq!(code("SIGTERM"), 143);
    }

    #[test]
    fn timeouts_parse() {
        assert_eq!(parse_timeout("60"), Ok(Duration::from_secs(60)));
        assert_eq!(parse_timeout("0.5"), Ok(Duration::from_millis(500)));
        for bad in ["", "0", "-1", "nan", "inf", "1e9", "x"] {
            assert!(parse_timeout(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("100x30"), Ok((100, 30)));
        assert_eq!(parse_size("80X24"), Ok((80, 24)));
        assert_eq!(parse_size("1000x1000"), Ok((1000, 1000)));
        for bad in ["", "100", "x30", "0x10", "axb", "100x30x2", "-1x5"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
        for big in ["10000x10000", "1001x5", "5x99999999999999999999"] {
            let e = parse_size(big).expect_err(big);
            assert_eq!(
                e.to_string(),
                format!("{big} is larger than 1000x1000 (the most a key script renders)")
            );
        }
    }
}
