//! The terminal's lifecycle, in one place.
//!
//! [`enter`] switches to raw mode and the alternate screen and hides the
//! cursor; [`restore`] undoes all three and is safe to call twice. The guard
//! restores on every return path, the panic hook before the panic message
//! prints (except for worker threads, whose panics go on screen), and the
//! signal thread turns SIGTERM, SIGHUP, SIGINT and SIGQUIT into a clean stop
//! and SIGTSTP (an external `kill -TSTP`; in raw mode `ctrl+z` is a key)
//! into a suspend: [`suspend`] gives the shell its terminal back (cooked,
//! main screen, cursor shown), stops, and on `fg` / SIGCONT takes it again.
//! No mouse capture unless the config asks (`mouse = true`), so text can be
//! selected and copied.

use std::io::{self, Stdout, Write, stdout};
use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::thread;
use std::time::Duration;

use crossterm::event::{
    self, DisableMouseCapture, EnableMouseCapture, Event, KeyEvent, KeyEventKind, KeyModifiers, MouseButton,
    MouseEventKind,
};
use crossterm::terminal::{self, EnterAlternateScreen, LeaveAlternateScreen};
use crossterm::{cursor, execute};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;

use super::job::WORKER_THREAD_PREFIX;
use super::runtime::Msg;
use crate::app::keys::{Key, KeyCode};

static ACTIVE: AtomicBool = AtomicBool::new(false);
/// Mouse capture asked for (`mouse = true`): on while the terminal is ours.
static MOUSE: AtomicBool = AtomicBool::new(false);
static HOOK: Once = Once::new();

pub type Term = Terminal<CrosstermBackend<Stdout>>;

/// Restores the terminal if [`enter`] changed it.
pub fn restore() {
    if ACTIVE.swap(false, Ordering::SeqCst) {
        if MOUSE.load(Ordering::SeqCst) {
            let _ = execute!(stdout(), DisableMouseCapture);
        }
        let _ = terminal::disable_raw_mode();
        let _ = execute!(stdout(), LeaveAlternateScreen, cursor::Show);
    }
}

/// Restores the terminal when dropped.
pub struct Guard(());

impl Drop for Guard {
    fn drop(&mut self) {
        restore();
    }
}

fn install_panic_hook() {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let worker = thread::current()
                .name()
                .is_some_and(|n| n.starts_with(WORKER_THREAD_PREFIX));
            if worker && ACTIVE.load(Ordering::SeqCst) {
                // Shown on screen by the worker's catch_unwind; printing here
                // would scribble over the console.
                return;
            }
            restore();
            previous(info);
        }));
    });
}

/// Enters raw mode and the alternate screen (with mouse capture when
/// `mouse`).
pub fn enter(mouse: bool) -> io::Result<(Term, Guard)> {
    install_panic_hook();
    terminal::enable_raw_mode()?;
    ACTIVE.store(true, Ordering::SeqCst);
    MOUSE.store(mouse, Ordering::SeqCst);
    let guard = Guard(());
    execute!(stdout(), EnterAlternateScreen, cursor::Hide)?;
    if mouse {
        execute!(stdout(), EnableMouseCapture)?;
    }
    let term = Terminal::new(CrosstermBackend::new(stdout()))?;
    Ok((term, guard))
}

/// A crossterm key as the console's key; `None` for keys it does not use.
pub fn convert_key(k: &KeyEvent) -> Option<Key> {
    use crossterm::event::KeyCode as C;
    let code = match k.code {
        C::Char(c) => KeyCode::Char(c),
        C::Left => KeyCode::Left,
        C::Right => KeyCode::Right,
        C::Up => KeyCode::Up,
        C::Down => KeyCode::Down,
        C::Esc => KeyCode::Esc,
        C::Enter => KeyCode::Enter,
        C::Tab => KeyCode::Tab,
        C::BackTab => KeyCode::BackTab,
        C::Backspace => KeyCode::Backspace,
        C::Home => KeyCode::Home,
        C::End => KeyCode::End,
        C::PageUp => KeyCode::PageUp,
        C::PageDown => KeyCode::PageDown,
        C::F(n) => KeyCode::F(n),
        _ => return None,
    };
    Some(
        Key {
            code,
            ctrl: k.modifiers.contains(KeyModifiers::CONTROL),
            alt: k.modifiers.contains(KeyModifiers::ALT),
            shift: k.modifiers.contains(KeyModifiers::SHIFT),
        }
        .normalized(),
    )
}

/// Suspends the process as `ctrl+z` does in a cooked terminal: restores
/// the terminal, stops (SIGTSTP's default action: SIGSTOP), and on `fg` /
/// SIGCONT enters raw mode and the alternate screen again. The caller
/// redraws the whole screen with [`redraw_all`] (not ratatui's `clear`,
/// which asks the terminal for the cursor position: the input thread
/// holds crossterm's reader while it waits for a key, so the answer never
/// comes and the console died).
pub fn suspend() -> io::Result<()> {
    restore();
    let _ = std::io::stdout().flush();
    signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGTSTP)?;
    // Continued (`fg`).
    terminal::enable_raw_mode()?;
    ACTIVE.store(true, Ordering::SeqCst);
    execute!(stdout(), EnterAlternateScreen, cursor::Hide)?;
    if MOUSE.load(Ordering::SeqCst) {
        execute!(stdout(), EnableMouseCapture)?;
    }
    Ok(())
}

/// Makes the next draw repaint the whole screen: clears it and forgets
/// what was drawn, without reading the cursor position.
pub fn redraw_all(term: &mut Term) -> io::Result<()> {
    let size = term.size()?;
    term.resize(ratatui::layout::Rect::new(0, 0, size.width, size.height))
}

/// How long the input thread waits for an event before it looks at its
/// stop flag again.
pub const INPUT_POLL: Duration = Duration::from_secs(3600);

/// Reads terminal events on a thread until `stop` is raised or the
/// receiver goes away. Only key presses pass (no repeats of releases).
pub fn spawn_input(tx: Sender<Msg>, stop: std::sync::Arc<AtomicBool>) {
    let _ = thread::Builder::new().name("wxplan-input".into()).spawn(move || {
        while !stop.load(Ordering::Relaxed) {
            // Idle means idle: it wakes only for an event (at quit, the
            // process ends with the thread still waiting, which is fine).
            match event::poll(INPUT_POLL) {
                Ok(true) => {
                    let msg = match event::read() {
                        Ok(Event::Key(k)) if k.kind == KeyEventKind::Press => match convert_key(&k) {
                            // Raw mode turns ctrl+z into a key: suspend by hand.
                            Some(key) if key == Key::ctrl('z') => Some(Msg::Suspend),
                            other => other.map(Msg::Key),
                        },
                        Ok(Event::Resize(..)) => Some(Msg::Resize),
                        Ok(Event::Mouse(m)) if m.kind == MouseEventKind::Down(MouseButton::Left) => {
                            terminal::size().ok().map(|(width, height)| Msg::Click {
                                x: m.column,
                                y: m.row,
                                width,
                                height,
                            })
                        }
                        Ok(_) => None,
                        Err(_) => break,
                    };
                    if let Some(m) = msg
                        && tx.send(m).is_err()
                    {
                        break;
                    }
                }
                Ok(false) => {}
                Err(_) => break,
            }
        }
    });
}

/// Turns SIGTERM, SIGHUP, SIGINT and SIGQUIT into [`Msg::Signal`], and
/// SIGTSTP into [`Msg::Suspend`] (the terminal loop restores the terminal
/// before it stops).
pub fn spawn_signals(tx: Sender<Msg>) -> io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGTSTP};
    let mut signals = signal_hook::iterator::Signals::new([SIGTERM, SIGHUP, SIGINT, SIGQUIT, SIGTSTP])?;
    thread::Builder::new().name("wxplan-signals".into()).spawn(move || {
        for sig in signals.forever() {
            if sig == SIGTSTP {
                if tx.send(Msg::Suspend).is_err() {
                    break;
                }
                continue;
            }
            let name = match sig {
                SIGTERM => "SIGTERM",
                SIGHUP => "SIGHUP",
                SIGINT => "SIGINT",
                _ => "SIGQUIT",
            };
            if tx.send(Msg::Signal(name.into())).is_err() {
                break;
            }
        }
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossterm::event::KeyCode as C;

    #[test]
    fn keys_convert_with_modifiers() {
        let k = KeyEvent::new(C::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(convert_key(&k), Some(Key::ctrl('c')));
        let k = KeyEvent::new(C::Char('F'), KeyModifiers::SHIFT);
        assert_eq!(convert_key(&k), Some(Key::char('F')));
        let k = KeyEvent::new(C::Char('?'), KeyModifiers::SHIFT);
        assert_eq!(convert_key(&k), Some(Key::char('?')));
        let k = KeyEvent::new(C::Left, KeyModifiers::NONE);
        assert_eq!(convert_key(&k), Some(Key::plain(KeyCode::Left)));
    }
}
