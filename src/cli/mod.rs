//! The command line: one module per subcommand, wired in `main.rs`.

/// `writeln!` into a command's text (writing to a `String` cannot fail).
/// A command builds its whole text and sends it through [`print_out`], so
/// a closed pipe (`plan | head`) ends it quietly instead of a panic.
macro_rules! say {
    ($out:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($t)*);
    }};
}

pub mod algo;
pub mod compare;
pub mod download;
pub mod export;
pub mod fly;
pub mod grid;
pub mod inspect;
pub mod lesson;
pub mod plan;
pub mod sweep;
pub mod upload;

/// Standard output was closed by its reader (`wxplan grid --json | head`):
/// the command ends quietly, as Unix tools do.
#[derive(Debug, thiserror::Error)]
#[error("standard output closed by its reader")]
pub struct ReaderGone;

/// Writes `text` to standard output and flushes it; a closed pipe is
/// [`ReaderGone`], not a panic.
pub fn print_out(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(ReaderGone.into()),
        r => Ok(r?),
    }
}
