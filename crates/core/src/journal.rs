//! A sweep's journal: every finished plan kept on disk as it finishes, so
//! that a sweep killed part way (kill -9, a lost node, a full disk) is
//! continued by `wxplan sweep ... --resume` instead of planned again.
//!
//! The journal is `sweep.journal` in the sweep's `--out` folder, JSON
//! lines:
//!
//! - the head: the format, the sweep it belongs to (the mission's name and
//!   the FNV-1a hash of its file, the altitudes, days, algorithm, seed,
//!   `--exempt-endpoints` and the shard, as [`crate::shard`] identifies a
//!   sweep), how many plans it has, and in words what a rerun will do;
//! - one line per finished plan, in the order they finished, numbered in
//!   the single run's order, every number exact (as in a shard file), each
//!   line flushed to disk (fsync) before the next plan is counted done;
//! - once the outputs are written, a last line naming them.
//!
//! A resumed sweep checks that the head is its own sweep, keeps the rows,
//! plans the rest and writes what the single run writes, byte for byte
//! (a plan depends only on the mission, its altitude and day, the
//! algorithm and the seed). A last line cut short by a kill is dropped.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use chrono::NaiveDate;
use serde::{Deserialize, Serialize};

use crate::files::write::{WriteError, check_target};
use crate::shard::{Origin, Shard, ShardRow, SweepId, difference, sweep_id};
use crate::sweep::{SweepOptions, SweepRow};

/// The journal's file name in a sweep's `--out` folder.
pub const JOURNAL_FILE: &str = "sweep.journal";
/// The `format` of the journal's head.
pub const FORMAT: &str = "wxplan-sweep-journal/1";
/// The largest journal a resume reads (a year of days at 100 altitudes is
/// ~15 MB).
const MAX_JOURNAL_BYTES: u64 = 256 * 1024 * 1024;

/// Why a journal could not be started, read or written.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    #[error("{path}: {what}")]
    At { path: String, what: String },
    #[error(transparent)]
    Write(#[from] WriteError),
}

fn at(path: &Path, what: impl Into<String>) -> JournalError {
    JournalError::At {
        path: path.display().to_string(),
        what: what.into(),
    }
}

fn io_at(path: &Path, e: io::Error) -> JournalError {
    at(path, format!("cannot write the journal: {e}"))
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Head {
    format: String,
    sweep: SweepId,
    /// `K/N` for a shard, empty for the whole sweep.
    shard: String,
    /// The plans this run makes (the shard's, or all).
    plans: usize,
    rerun: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Done {
    wrote: Vec<String>,
    rerun: String,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Line {
    Row(ShardRow),
    Done(Done),
}

/// Which sweep a journal is for: the options, where the mission came from,
/// the shard (`None`: the whole sweep) and its plans, numbered.
#[derive(Debug, Clone)]
pub struct Plans<'a> {
    pub opts: &'a SweepOptions,
    pub origin: &'a Origin,
    pub shard: Option<Shard>,
    /// `(number in the single run's order, (altitude, day))`.
    pub jobs: &'a [(usize, (f64, NaiveDate))],
    /// The files the sweep writes at the end, for the journal's words.
    pub outputs: &'a [&'a str],
}

impl Plans<'_> {
    fn head(&self) -> Head {
        let outputs = self.outputs.join(", ");
        Head {
            format: FORMAT.into(),
            sweep: sweep_id(self.opts, self.origin, self.shard.map_or(0, |s| s.n)),
            shard: self.shard.map(|s| format!("{}/{}", s.k, s.n)).unwrap_or_default(),
            plans: self.jobs.len(),
            rerun: format!(
                "the same `wxplan sweep` with --resume keeps the plans listed below, plans the others and then writes {outputs}; \
                 without --resume a sweep into this folder is refused while this journal is here, and --force starts it over"
            ),
        }
    }
}

/// An open journal, appended to as plans finish.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

/// What a resumed journal held.
#[derive(Debug, Clone, PartialEq)]
pub struct Resumed {
    /// The finished plans, by number.
    pub rows: BTreeMap<usize, SweepRow>,
    /// Whether the outputs were written after the last plan.
    pub complete: bool,
}

/// The journal's path in `dir`.
pub fn path_in(dir: &Path) -> PathBuf {
    dir.join(JOURNAL_FILE)
}

/// Whether `dir` holds a journal (or anything under its name).
pub fn exists_in(dir: &Path) -> bool {
    fs::symlink_metadata(path_in(dir)).is_ok()
}

/// Options that refuse a symbolic link as the last component.
fn no_follow(o: &mut OpenOptions) -> &mut OpenOptions {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    o
}

fn line_of<T: Serialize>(v: &T) -> String {
    // Serialising plain data to a string cannot fail.
    serde_json::to_string(v).unwrap_or_default() + "\n"
}

impl Journal {
    /// Starts the journal of `plans` in the folder `dir` (which exists):
    /// a new file holding the head, on disk before any plan runs. An
    /// existing journal is refused without `force` and replaced with it.
    pub fn start(dir: &Path, plans: &Plans<'_>, force: bool) -> Result<Journal, JournalError> {
        let path = path_in(dir);
        if fs::symlink_metadata(&path).is_ok() {
            if !force {
                return Err(at(
                    &path,
                    "holds the journal of an earlier sweep; use --resume to continue it or --force to start over",
                ));
            }
            check_target(&path, true)?;
            fs::remove_file(&path).map_err(|e| io_at(&path, e))?;
        }
        let mut file = no_follow(OpenOptions::new().read(true).write(true).create_new(true))
            .open(&path)
            .map_err(|e| io_at(&path, e))?;
        file.write_all(line_of(&plans.head()).as_bytes())
            .and_then(|()| file.sync_all())
            .map_err(|e| io_at(&path, e))?;
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(Journal {
            path,
            file: Mutex::new(file),
        })
    }

    /// Opens the journal in `dir` to continue `plans`: refused if it is
    /// another sweep's (naming what differs) or not a journal; a last line
    /// cut short is dropped from the file.
    pub fn resume(dir: &Path, plans: &Plans<'_>) -> Result<(Journal, Resumed), JournalError> {
        let path = path_in(dir);
        let meta = fs::symlink_metadata(&path).map_err(|e| at(&path, format!("cannot read the journal: {e}")))?;
        if meta.file_type().is_symlink() {
            return Err(WriteError::Symlink {
                path: path.display().to_string(),
            }
            .into());
        }
        if !meta.is_file() {
            return Err(at(&path, "is not a regular file (expected a sweep's journal)"));
        }
        if meta.len() > MAX_JOURNAL_BYTES {
            return Err(at(
                &path,
                format!(
                    "{} bytes, more than the {MAX_JOURNAL_BYTES} a journal may have",
                    meta.len()
                ),
            ));
        }
        let mut file = no_follow(OpenOptions::new().read(true).write(true))
            .open(&path)
            .map_err(|e| at(&path, format!("cannot read the journal: {e}")))?;
        let mut bytes = Vec::new();
        (&mut file)
            .take(MAX_JOURNAL_BYTES)
            .read_to_end(&mut bytes)
            .map_err(|e| at(&path, format!("cannot read the journal: {e}")))?;
        // Whole lines only: a tail without its newline was cut by a kill.
        let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let resumed = read_lines(&path, &bytes[..whole], plans)?;
        file.set_len(whole as u64)
            .and_then(|()| file.seek(SeekFrom::End(0)).map(|_| ()))
            .map_err(|e| io_at(&path, e))?;
        Ok((
            Journal {
                path,
                file: Mutex::new(file),
            },
            resumed,
        ))
    }

    /// Appends plan `index` (its number in the single run's order) and
    /// flushes it to disk.
    pub fn append(&self, index: usize, row: &SweepRow) -> Result<(), JournalError> {
        self.write_line(&line_of(&ShardRow::of(index, row)))
    }

    /// Appends the last line: the outputs are written.
    pub fn finish(&self, wrote: &[PathBuf]) -> Result<(), JournalError> {
        let done = Done {
            wrote: wrote.iter().map(|p| p.display().to_string()).collect(),
            rerun: "complete: the same `wxplan sweep` with --resume writes these files again from the rows above, without planning; --force plans the sweep over".into(),
        };
        self.write_line(&line_of(&done))
    }

    fn write_line(&self, line: &str) -> Result<(), JournalError> {
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|()| f.sync_data())
            .map_err(|e| io_at(&self.path, e))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// The rows of a journal's whole lines, checked against `plans`.
fn read_lines(path: &Path, bytes: &[u8], plans: &Plans<'_>) -> Result<Resumed, JournalError> {
    let text = std::str::from_utf8(bytes).map_err(|_| at(path, "not a journal (not UTF-8 text)"))?;
    let mut lines = text.lines();
    let head: Head = lines
        .next()
        .ok_or_else(|| at(path, "empty; expected a sweep's journal (--force starts over)"))
        .and_then(|l| {
            serde_json::from_str(l).map_err(|e| at(path, format!("line 1: not the head of a sweep's journal: {e}")))
        })?;
    if head.format != FORMAT {
        return Err(at(
            path,
            format!(
                "format `{}`, expected `{FORMAT}` (written by another version of wxplan?)",
                head.format
            ),
        ));
    }
    let want = plans.head();
    if head.sweep != want.sweep || head.shard != want.shard {
        let mut what = difference(&head.sweep, &want.sweep);
        if head.shard != want.shard {
            if !what.is_empty() {
                what.push_str(", ");
            }
            what.push_str(&format!("shard `{}` vs `{}`", head.shard, want.shard));
        }
        return Err(at(
            path,
            format!(
                "the journal of another sweep ({what}); resume with the same mission and options, or --force to start over"
            ),
        ));
    }
    let jobs: BTreeMap<usize, (f64, NaiveDate)> = plans.jobs.iter().copied().collect();
    let mut rows = BTreeMap::new();
    let mut complete = false;
    for (k, l) in lines.enumerate() {
        let n = k + 2;
        match serde_json::from_str::<Line>(l) {
            Ok(Line::Row(r)) => {
                match jobs.get(&r.index) {
                    Some(&job) if job == r.job() => {}
                    _ => {
                        return Err(at(
                            path,
                            format!("line {n}: plan {} is not one of this sweep's", r.index),
                        ));
                    }
                }
                if rows
                    .insert(r.index, r.row(plans.opts.algorithm, plans.opts.seed))
                    .is_some()
                {
                    return Err(at(path, format!("line {n}: plan {} twice", r.index)));
                }
                complete = false;
            }
            Ok(Line::Done(d)) => complete = !d.wrote.is_empty(),
            Err(_) => return Err(at(path, format!("line {n}: not a line of a sweep's journal"))),
        }
    }
    Ok(Resumed {
        complete: complete && rows.len() == jobs.len(),
        rows,
    })
}
