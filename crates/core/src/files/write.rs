//! Writing output files: whole or not at all, no overwrite without `force`,
//! no symlink followed.
//!
//! [`write_file`] is the one way the program writes a file (exports, the
//! sweep's outputs, the console's exports):
//!
//! - the bytes go to a new temporary file beside the target (created with
//!   `create_new`, so it never opens an existing file or a link), which is
//!   flushed to disk and then moved into place: a reader sees the old file
//!   or the whole new one, never a part, and a failed write leaves nothing;
//! - without `force` an existing target is an error, and the move itself
//!   cannot replace a file that appears meanwhile (it is a hard link, which
//!   fails on an existing name, where the file system has them);
//! - a target that is a symbolic link is refused, with or without `force`
//!   (the link is neither followed nor replaced); so is a directory or any
//!   other non-regular file.
//!
//! [`write_set`] writes several files into one folder as a set (the sweep's
//! CSV and figures): all are written whole to a hidden staging folder
//! first, then moved into place, so a full disk leaves the whole set or
//! none of it. [`check_folder`] and [`make_folder`] refuse an output folder
//! that is a symbolic link.
//!
//! Errors are one line naming the file the user asked for (never the
//! hidden temporary it was being written through).

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why a file was not written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{path}: already exists; use --force to overwrite it")]
    Exists { path: String },
    #[error("{path}: is a symbolic link; wxplan does not write through or over links")]
    Symlink { path: String },
    #[error("{path}: is not a regular file")]
    NotAFile { path: String },
    #[error("{path}: cannot write: {err}")]
    Io { path: String, err: io::Error },
}

impl WriteError {
    fn io(path: &Path, err: io::Error) -> WriteError {
        WriteError::Io {
            path: path.display().to_string(),
            err,
        }
    }
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Checks that `path` may be written: not a link, not a directory, and not
/// existing unless `force`. [`write_file`] checks again; this lets a command
/// refuse before it does any work.
pub fn check_target(path: &Path, force: bool) -> Result<(), WriteError> {
    let shown = || path.display().to_string();
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => Err(WriteError::Symlink { path: shown() }),
        Ok(m) if !m.file_type().is_file() => Err(WriteError::NotAFile { path: shown() }),
        Ok(_) if !force => Err(WriteError::Exists { path: shown() }),
        Ok(_) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let parent = parent_of(path);
            match fs::metadata(&parent) {
                Ok(m) if m.is_dir() => Ok(()),
                Ok(_) => Err(WriteError::io(
                    path,
                    io::Error::other(format!("{} is not a folder", parent.display())),
                )),
                Err(e) => Err(WriteError::io(path, e)),
            }
        }
        Err(e) => Err(WriteError::io(path, e)),
    }
}

/// Checks that the folder `dir` may be written into: refused when it is a
/// symbolic link (as a linked file is) or not a folder. Returns whether it
/// exists (a missing folder is fine: [`make_folder`] creates it).
pub fn check_folder(dir: &Path) -> Result<bool, WriteError> {
    match fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => Err(WriteError::Symlink {
            path: dir.display().to_string(),
        }),
        Ok(m) if m.is_dir() => Ok(true),
        Ok(_) => Err(WriteError::io(dir, io::Error::other("exists and is not a folder"))),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(WriteError::io(dir, e)),
    }
}

/// Makes the folder `dir` (and its parents) if it is missing, after
/// [`check_folder`].
pub fn make_folder(dir: &Path) -> Result<(), WriteError> {
    if !check_folder(dir)? {
        fs::create_dir_all(dir).map_err(|e| WriteError::io(dir, e))?;
        // Checked again: nothing may have put a link there meanwhile.
        check_folder(dir)?;
    }
    Ok(())
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `bytes` to `path` whole or not at all (see the module).
pub fn write_file(path: &Path, bytes: &[u8], force: bool) -> Result<(), WriteError> {
    check_target(path, force)?;
    let name = path
        .file_name()
        .ok_or_else(|| WriteError::io(path, io::Error::other("no file name")))?;
    let dir = parent_of(path);
    let tmp = dir.join(format!(
        ".{}.wxplan-{}-{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = write_tmp(&tmp, path, bytes).and_then(|()| place(&tmp, path, force));
    // The temporary file is gone after a successful move; remove it in any
    // case (ignoring that it may not exist).
    let _ = fs::remove_file(&tmp);
    result
}

/// Writes `bytes` to the new file `tmp`, flushed to disk; an error names
/// `target`, the file the user asked for, never the hidden temporary.
fn write_tmp(tmp: &Path, target: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut f = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
        .map_err(|e| WriteError::io(target, e))?;
    f.write_all(bytes).map_err(|e| WriteError::io(target, e))?;
    f.sync_all().map_err(|e| WriteError::io(target, e))
}

fn place(tmp: &Path, path: &Path, force: bool) -> Result<(), WriteError> {
    if force {
        // Checked again right before the move: a link that appeared
        // meanwhile is refused rather than replaced.
        check_target(path, true)?;
        return fs::rename(tmp, path).map_err(|e| WriteError::io(path, e));
    }
    match fs::hard_link(tmp, path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
            // A link is refused as a link, anything else as existing.
            check_target(path, false)?;
            Err(WriteError::Exists {
                path: path.display().to_string(),
            })
        }
        // No hard links on this file system: check, then move.
        Err(_) => {
            check_target(path, false)?;
            fs::rename(tmp, path).map_err(|e| WriteError::io(path, e))
        }
    }
}

/// Writes the files `files` (`(name, bytes)`) into the folder `dir` as one
/// set: each is written whole to a hidden staging folder inside `dir` and
/// flushed to disk, and only then are they moved into place, one rename
/// each; if any write or move fails, the files already moved are taken
/// back out (and, with `force`, the ones they replaced put back), so `dir`
/// holds the whole new set or none of it. The same checks as
/// [`write_file`] apply to every target, all before anything is written;
/// errors name the target file. Returns the targets' paths.
pub fn write_set(dir: &Path, files: &[(&str, &[u8])], force: bool) -> Result<Vec<PathBuf>, WriteError> {
    let targets: Vec<PathBuf> = files.iter().map(|(n, _)| dir.join(n)).collect();
    for t in &targets {
        check_target(t, force)?;
    }
    let stage = dir.join(format!(
        ".wxplan-set-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let first = targets.first().map_or(dir, PathBuf::as_path);
    fs::create_dir(&stage).map_err(|e| WriteError::io(first, e))?;
    let result = stage_set(&stage, files, &targets).and_then(|staged| place_set(&stage, &staged, &targets, force));
    let _ = fs::remove_dir_all(&stage);
    sync_dir(dir);
    result.map(|()| targets)
}

/// Writes each file into `stage`; returns the staged paths.
fn stage_set(stage: &Path, files: &[(&str, &[u8])], targets: &[PathBuf]) -> Result<Vec<PathBuf>, WriteError> {
    let mut staged = Vec::with_capacity(files.len());
    for ((name, bytes), target) in files.iter().zip(targets) {
        let p = stage.join(name);
        write_tmp(&p, target, bytes)?;
        staged.push(p);
    }
    sync_dir(stage);
    Ok(staged)
}

/// Moves the staged files onto their targets; on a failure, undoes the
/// moves made so far (see [`write_set`]).
fn place_set(stage: &Path, staged: &[PathBuf], targets: &[PathBuf], force: bool) -> Result<(), WriteError> {
    // With `force`, the files replaced are first moved aside into the
    // staging folder, to be put back if the set cannot be completed.
    let mut aside: Vec<(PathBuf, PathBuf)> = Vec::new();
    let mut placed: Vec<&Path> = Vec::new();
    let mut outcome = Ok(());
    for (k, (s, t)) in staged.iter().zip(targets).enumerate() {
        if force && fs::symlink_metadata(t).is_ok() {
            let old = stage.join(format!(".old-{k}"));
            if let Err(e) = check_target(t, true).and_then(|()| fs::rename(t, &old).map_err(|e| WriteError::io(t, e))) {
                outcome = Err(e);
                break;
            }
            aside.push((old, t.clone()));
        }
        if let Err(e) = place(s, t, force) {
            outcome = Err(e);
            break;
        }
        placed.push(t);
    }
    if outcome.is_err() {
        for t in placed {
            let _ = fs::remove_file(t);
        }
        for (old, t) in aside {
            let _ = fs::rename(old, t);
        }
    }
    outcome
}

/// Flushes a folder's entries (the names just created or moved) to disk,
/// where the system allows it; a failure here loses nothing already
/// written, so it is not an error.
fn sync_dir(dir: &Path) {
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// The first of `stem.ext`, `stem-2.ext`, `stem-3.ext`, ... in `dir` for
/// which none of the extensions `exts` names an existing file (or link).
pub fn free_stem(dir: &Path, stem: &str, exts: &[&str]) -> String {
    for n in 1.. {
        let s = if n == 1 {
            stem.to_string()
        } else {
            format!("{stem}-{n}")
        };
        if exts
            .iter()
            .all(|e| fs::symlink_metadata(dir.join(format!("{s}.{e}"))).is_err())
        {
            return s;
        }
    }
    unreachable!("an unbounded range always yields a free name")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("wxplan-write-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).expect("scratch dir");
        d
    }

    #[test]
    fn writes_whole_and_refuses_to_overwrite() {
        let d = scratch("overwrite");
        let p = d.join("a.txt");
        write_file(&p, b"one", false).expect("first write");
        assert_eq!(fs::read(&p).expect("read"), b"one");
        let e = write_file(&p, b"two", false).expect_err("exists");
        assert!(matches!(e, WriteError::Exists { .. }), "{e}");
        assert!(e.to_string().contains("--force"));
        assert_eq!(fs::read(&p).expect("read"), b"one");
        write_file(&p, b"two", true).expect("forced");
        assert_eq!(fs::read(&p).expect("read"), b"two");
        // No temporary file is left behind.
        let left: Vec<_> = fs::read_dir(&d).expect("dir").flatten().collect();
        assert_eq!(left.len(), 1, "{left:?}");
        let _ = fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn never_follows_a_symlink() {
        let d = scratch("symlink");
        let target = d.join("target.txt");
        fs::write(&target, b"keep").expect("target");
        let link = d.join("link.txt");
        std::os::unix::fs::symlink(&target, &link).expect("symlink");
        for force in [false, true] {
            let e = write_file(&link, b"evil", force).expect_err("a link");
            assert!(matches!(e, WriteError::Symlink { .. }), "{e}");
        }
        assert_eq!(fs::read(&target).expect("read"), b"keep");
        // A dangling link too.
        let dangling = d.join("dangling.txt");
        std::os::unix::fs::symlink(d.join("nowhere"), &dangling).expect("symlink");
        assert!(matches!(
            write_file(&dangling, b"x", false),
            Err(WriteError::Symlink { .. })
        ));
        assert!(!d.join("nowhere").exists());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let d = scratch("set");
        let files: [(&str, &[u8]); 2] = [("a.csv", b"one"), ("b.svg", b"two")];
        let paths = write_set(&d, &files, false).expect("set");
        assert_eq!(paths, vec![d.join("a.csv"), d.join("b.svg")]);
        assert_eq!(fs::read(d.join("b.svg")).expect("read"), b"two");
        // An existing member refuses the set before anything is written.
        let e = write_set(&d, &[("c.csv", b"x"), ("a.csv", b"y")], false).expect_err("exists");
        assert!(matches!(e, WriteError::Exists { .. }), "{e}");
        assert!(!d.join("c.csv").exists());
        // A member that cannot be written: none of the set, the error names
        // the target, and no staging folder is left.
        let e = write_set(&d, &[("c.csv", b"x"), ("no/such.svg", b"y")], true).expect_err("unwritable");
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!("{}: ", d.join("no/such.svg").display())),
            "{msg}"
        );
        assert!(!msg.contains(".wxplan"), "{msg}");
        assert!(!d.join("c.csv").exists());
        let mut left: Vec<String> = fs::read_dir(&d)
            .expect("dir")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, vec!["a.csv", "b.svg"]);
        // With force, the new set replaces the old one whole.
        write_set(&d, &[("a.csv", b"1"), ("b.svg", b"2")], true).expect("forced");
        assert_eq!(fs::read(d.join("a.csv")).expect("read"), b"1");
        assert_eq!(fs::read(d.join("b.svg")).expect("read"), b"2");
        let _ = fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn a_folder_that_is_a_link_is_refused() {
        let d = scratch("folder-link");
        let real = d.join("real");
        fs::create_dir_all(&real).expect("real");
        let link = d.join("link");
        std::os::unix::fs::symlink(&real, &link).expect("symlink");
        assert!(matches!(check_folder(&link), Err(WriteError::Symlink { .. })));
        assert!(matches!(make_folder(&link), Err(WriteError::Symlink { .. })));
        assert_eq!(check_folder(&real).ok(), Some(true));
        assert_eq!(check_folder(&d.join("new")).ok(), Some(false));
        make_folder(&d.join("new/deeper")).expect("made");
        assert!(d.join("new/deeper").is_dir());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn an_unwritable_place_is_one_line_and_leaves_nothing() {
        let d = scratch("unwritable");
        let e = write_file(&d.join("no/such/dir/a.txt"), b"x", false).expect_err("no folder");
        assert!(e.to_string().contains("a.txt") && !e.to_string().contains('\n'), "{e}");
        let e = write_file(&d, b"x", true).expect_err("a folder");
        assert!(matches!(e, WriteError::NotAFile { .. }), "{e}");
        assert_eq!(free_stem(&d, "plan", &["wpl"]), "plan");
        fs::write(d.join("plan.wpl"), b"").expect("file");
        assert_eq!(free_stem(&d, "plan", &["kml", "wpl"]), "plan-2");
        let _ = fs::remove_dir_all(&d);
    }
}
