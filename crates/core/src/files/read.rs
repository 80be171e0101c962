//! Reading input files: one reader for every file the program reads
//! (missions, events, console configs, key scripts, GRIB files).
//!
//! - Only regular files are read. The path is looked at first (`stat`, which
//!   never opens it), so a FIFO, a device (`/dev/zero`), a socket or a
//!   directory is refused with a clear message instead of blocking forever or
//!   reading until memory runs out. The file is then opened non-blocking
//!   (`O_NONBLOCK` on Unix, which a regular file ignores) and looked at again
//!   through the open handle, so a path swapped for a FIFO in between cannot
//!   block either.
//! - Each kind of file has a size limit ([`Kind::max_bytes`]); a larger file
//!   is refused before it is read, and a file that grows while it is read
//!   stops at the limit and is refused.
//! - Text files must be UTF-8.
//!
//! Every error is one line naming the file, what it was read as and what was
//! wrong.

use std::fs::{File, Metadata};
use std::io::Read;
use std::path::Path;

/// Largest mission file (TOML) read: 4 MiB.
pub const MAX_MISSION_BYTES: u64 = 4 << 20;
/// Largest events file (TOML) read: 16 MiB.
pub const MAX_EVENTS_BYTES: u64 = 16 << 20;
/// Largest console config (TOML) read: 1 MiB.
pub const MAX_CONSOLE_CONFIG_BYTES: u64 = 1 << 20;
/// Largest lesson file read: 1 MiB (steps of text, state and claims).
pub const MAX_LESSON_BYTES: u64 = 1 << 20;
/// Largest key script read: 4 MiB.
pub const MAX_KEY_SCRIPT_BYTES: u64 = 4 << 20;
/// Largest GRIB2 file read: 2 GiB (a whole 0.25 degree GFS file is about
/// 0.5 GB; cut larger files to the fields the planner needs first, e.g.
/// with wgrib2 `-match` or ecCodes `grib_copy -w`).
pub const MAX_GRIB_BYTES: u64 = 2 << 30;

/// What a file is read as: decides its size limit and how errors name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Mission,
    Events,
    ConsoleConfig,
    KeyScript,
    Lesson,
    Grib,
}

impl Kind {
    /// The size limit of this kind of file (bytes).
    pub const fn max_bytes(self) -> u64 {
        match self {
            Kind::Mission => MAX_MISSION_BYTES,
            Kind::Events => MAX_EVENTS_BYTES,
            Kind::ConsoleConfig => MAX_CONSOLE_CONFIG_BYTES,
            Kind::KeyScript => MAX_KEY_SCRIPT_BYTES,
            Kind::Lesson => MAX_LESSON_BYTES,
            Kind::Grib => MAX_GRIB_BYTES,
        }
    }

    /// How errors name this kind of file.
    pub const fn what(self) -> &'static str {
        match self {
            Kind::Mission => "mission file",
            Kind::Events => "events file",
            Kind::ConsoleConfig => "console config",
            Kind::KeyScript => "key script",
            Kind::Lesson => "lesson file",
            Kind::Grib => "GRIB file",
        }
    }
}

/// Why a file was not read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    #[error("{path}: cannot read the {what}: {message}")]
    Io {
        path: String,
        what: &'static str,
        message: String,
    },
    #[error("{path}: the {what} is {found}, expected a regular file")]
    NotRegular {
        path: String,
        what: &'static str,
        found: &'static str,
    },
    #[error("{path}: the {what} has {size} bytes, more than the {limit} bytes a {what} may have")]
    TooLarge {
        path: String,
        what: &'static str,
        size: u64,
        limit: u64,
    },
    #[error("{path}: the {what} is not UTF-8 text (invalid bytes at byte {at})")]
    NotText {
        path: String,
        what: &'static str,
        at: usize,
    },
}

impl ReadError {
    /// The path the error names.
    pub fn path(&self) -> &str {
        match self {
            ReadError::Io { path, .. }
            | ReadError::NotRegular { path, .. }
            | ReadError::TooLarge { path, .. }
            | ReadError::NotText { path, .. } => path,
        }
    }

    /// The message without the leading `path: `.
    pub fn reason(&self) -> String {
        let full = self.to_string();
        let prefix = format!("{}: ", self.path());
        full.strip_prefix(&prefix).unwrap_or(&full).to_string()
    }
}

/// The bytes of a regular file of the given kind, within its size limit.
pub fn bytes(path: &Path, kind: Kind) -> Result<Vec<u8>, ReadError> {
    bytes_limited(path, kind.what(), kind.max_bytes())
}

/// The UTF-8 text of a regular file of the given kind, within its size limit.
pub fn text(path: &Path, kind: Kind) -> Result<String, ReadError> {
    let b = bytes(path, kind)?;
    String::from_utf8(b).map_err(|e| ReadError::NotText {
        path: path.display().to_string(),
        what: kind.what(),
        at: e.utf8_error().valid_up_to(),
    })
}

/// The bytes of a regular file, at most `limit` of them; `what` names the
/// file in errors ("mission file", ...).
pub fn bytes_limited(path: &Path, what: &'static str, limit: u64) -> Result<Vec<u8>, ReadError> {
    let name = || path.display().to_string();
    let io = |e: std::io::Error| ReadError::Io {
        path: name(),
        what,
        message: e.to_string(),
    };
    let (file, len) = open_limited(path, what, limit)?;
    let mut buf = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.take(limit.saturating_add(1)).read_to_end(&mut buf).map_err(io)?;
    if buf.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            path: name(),
            what,
            size: buf.len() as u64,
            limit,
        });
    }
    Ok(buf)
}

/// A regular file of the given kind opened for reading as [`bytes`] opens
/// it (looked at before and after opening, non-blocking, within its size
/// limit), and its length, for a reader that reads it piece by piece.
pub fn open(path: &Path, kind: Kind) -> Result<(File, u64), ReadError> {
    open_limited(path, kind.what(), kind.max_bytes())
}

fn open_limited(path: &Path, what: &'static str, limit: u64) -> Result<(File, u64), ReadError> {
    let name = || path.display().to_string();
    let io = |e: std::io::Error| ReadError::Io {
        path: name(),
        what,
        message: e.to_string(),
    };
    let check = |meta: &Metadata| -> Result<(), ReadError> {
        if !meta.is_file() {
            return Err(ReadError::NotRegular {
                path: name(),
                what,
                found: file_type_text(meta),
            });
        }
        if meta.len() > limit {
            return Err(ReadError::TooLarge {
                path: name(),
                what,
                size: meta.len(),
                limit,
            });
        }
        Ok(())
    };
    // Look before opening: opening a FIFO for reading blocks until a writer
    // comes, and a device may never end.
    check(&std::fs::metadata(path).map_err(io)?)?;
    let file = open_nonblocking(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    check(&meta)?;
    Ok((file, meta.len()))
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

/// What a path that is not a regular file is, for messages.
fn file_type_text(meta: &Metadata) -> &'static str {
    let ft = meta.file_type();
    if ft.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A fresh scratch directory for one test.
    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("wxplan-read-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("scratch dir");
        d
    }

    #[test]
    fn reads_a_regular_file_and_its_text() {
        let d = scratch("regular");
        let p = d.join("m.toml");
        std::fs::write(&p, "name = \"x\"\n").expect("write");
        assert_eq!(bytes(&p, Kind::Mission).expect("read"), b"name = \"x\"\n");
        assert_eq!(text(&p, Kind::Mission).expect("read"), "name = \"x\"\n");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn refuses_a_directory_a_device_and_a_missing_file() {
        let d = scratch("dir");
        let e = bytes(&d, Kind::Events).expect_err("a directory");
        assert_eq!(
            e.to_string(),
            format!(
                "{}: the events file is a directory, expected a regular file",
                d.display()
            )
        );
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let e = bytes(zero, Kind::Grib).expect_err("a device");
            assert_eq!(
                e.to_string(),
                "/dev/zero: the GRIB file is a character device, expected a regular file"
            );
        }
        let e = text(&d.join("absent.toml"), Kind::Mission).expect_err("missing");
        assert!(matches!(e, ReadError::Io { .. }), "{e}");
        assert!(
            e.to_string().contains("absent.toml: cannot read the mission file: "),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn refuses_a_fifo_without_blocking() {
        let d = scratch("fifo");
        let p = d.join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&p)
            .status()
            .is_ok_and(|s| s.success());
        if !made {
            eprintln!("SKIPPED: mkfifo is not available");
            return;
        }
        // With no writer, opening this FIFO for reading would block forever.
        let e = bytes(&p, Kind::KeyScript).expect_err("a FIFO");
        assert_eq!(
            e.to_string(),
            format!(
                "{}: the key script is a FIFO (named pipe), expected a regular file",
                p.display()
            )
        );
        assert!(!e.to_string().contains('\n'));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn refuses_a_file_over_the_limit_and_text_that_is_not_utf8() {
        let d = scratch("limit");
        let p = d.join("big");
        std::fs::write(&p, vec![b'a'; 101]).expect("write");
        let e = bytes_limited(&p, "console config", 100).expect_err("too large");
        assert_eq!(
            e.reason(),
            "the console config has 101 bytes, more than the 100 bytes a console config may have"
        );
        assert_eq!(
            bytes_limited(&p, "console config", 101).expect("at the limit").len(),
            101
        );
        std::fs::write(&p, b"ok \xff\xfe").expect("write");
        let e = text(&p, Kind::ConsoleConfig).expect_err("not UTF-8");
        assert!(
            e.to_string().ends_with("is not UTF-8 text (invalid bytes at byte 3)"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn every_kind_has_a_limit_and_a_name() {
        for k in [
            Kind::Mission,
            Kind::Events,
            Kind::ConsoleConfig,
            Kind::KeyScript,
            Kind::Lesson,
            Kind::Grib,
        ] {
            assert!(k.max_bytes() >= 1 << 20);
            assert!(!k.what().is_empty());
        }
    }
}
