//! Atomic file writes: encode into a temporary file in the target's directory, flush it to disk,
//! then rename it over the target.
//!
//! A reader therefore sees either the old file or the complete new one, never a truncated file:
//! when encoding fails the temporary file is deleted and an existing target is left untouched.
//! An abort ([`discard_pending_writes`], e.g. on a second Ctrl-C) deletes the temporaries of the
//! writes under way and lets none of them replace its target.
//!
//! - The temporary is named after its target, `.NAME.illum-XXXXXX.tmp` beside `NAME`. Only a
//!   hard kill (SIGKILL, power loss) during the write can leave one behind, and the next write
//!   to the same target removes it: a file of exactly that pattern, older than the new
//!   temporary, that no live writer holds (each writer keeps a lock on its temporary).
//! - A symbolic link as the target is written through: the file it points to (after every
//!   link in the chain) is replaced, atomically in that file's directory, and the link stays.
//! - A missing target directory is an error ([`ImageError::MissingDirectory`]); it is not
//!   created, so a typo in `-o` does not silently make new directory trees.

use std::ffi::{OsStr, OsString};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::ImageError;

/// The temporaries being written now, and whether writes were discarded (an abort).
struct Pending {
    files: Vec<PathBuf>,
    discarded: bool,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    files: Vec::new(),
    discarded: false,
});

fn pending() -> std::sync::MutexGuard<'static, Pending> {
    PENDING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Deletes the temporary file of every write under way in this process, and makes those and
/// any later writes fail ([`ImageError::Discarded`]) instead of replacing their targets. For an
/// abort just before the process exits: every existing output stays as it was.
pub fn discard_pending_writes() {
    let mut p = pending();
    p.discarded = true;
    for file in p.files.drain(..) {
        let _ = std::fs::remove_file(file);
    }
}

/// Removes its temporary from [`PENDING`] when the write ends, however it ends.
struct Registered(PathBuf);

impl Drop for Registered {
    fn drop(&mut self) {
        pending().files.retain(|f| *f != self.0);
    }
}

/// Writes `path` atomically: `encode` receives a buffered writer on a temporary file in the same
/// directory; the file replaces `path` only when `encode` returns `Ok`. A symbolic link `path`
/// is written through (the file it points to is replaced).
pub fn write_atomic<F>(path: &Path, encode: F) -> Result<(), ImageError>
where
    F: FnOnce(&mut BufWriter<&mut File>) -> Result<(), ImageError>,
{
    let io = |action| {
        let path = path.to_path_buf();
        move |source| ImageError::Io {
            path,
            action,
            source,
        }
    };
    let target = resolve_links(path).map_err(io("follow its symbolic links"))?;
    let dir = target_dir(&target);
    if !dir.is_dir() {
        return Err(ImageError::MissingDirectory {
            path: path.to_path_buf(),
            dir,
        });
    }
    let name = target.file_name().unwrap_or(OsStr::new("image"));
    let prefix = temp_prefix(name);
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp").rand_bytes(RAND_LEN);
    #[cfg(unix)]
    {
        // NamedTempFile defaults to 0600; ask for 0666 so the umask gives the usual mode.
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let discarded = || ImageError::Discarded {
        path: path.to_path_buf(),
    };
    // Created and registered under the lock, so that an abort sees every temporary there is.
    // On any early return below, `temp` is dropped, which deletes the temporary file.
    let (mut temp, _registered) = {
        let mut p = pending();
        if p.discarded {
            return Err(discarded());
        }
        let temp = builder
            .tempfile_in(&dir)
            .map_err(io("create a temporary file"))?;
        p.files.push(temp.path().to_path_buf());
        let registered = Registered(temp.path().to_path_buf());
        (temp, registered)
    };
    // Tells later writers that this temporary is alive (the lock ends with the process).
    let _ = temp.as_file().try_lock();
    remove_stale(&dir, &prefix, temp.path());
    {
        let mut writer = BufWriter::new(temp.as_file_mut());
        encode(&mut writer)?;
        writer.flush().map_err(io("write"))?;
    }
    temp.as_file().sync_all().map_err(io("flush to disk"))?;
    let p = pending();
    if p.discarded {
        return Err(discarded());
    }
    temp.persist(&target)
        .map_err(|e| io("rename into place")(e.error))?;
    Ok(())
}

/// Random characters in a temporary's name.
const RAND_LEN: usize = 6;
/// A file name's longest part kept in its temporary's name (names are at most 255 bytes).
const NAME_KEPT: usize = 200;

/// `.NAME.illum-`, with NAME cut to [`NAME_KEPT`] bytes.
fn temp_prefix(name: &OsStr) -> OsString {
    let kept = if name.len() <= NAME_KEPT {
        name.to_os_string()
    } else {
        let text = name.to_string_lossy();
        let mut cut = NAME_KEPT.min(text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        OsString::from(&text[..cut])
    };
    let mut prefix = OsString::from(".");
    prefix.push(kept);
    prefix.push(".illum-");
    prefix
}

/// Whether `file` is `PREFIX` + [`RAND_LEN`] letters or digits + `.tmp`.
fn is_temporary_of(file: &OsStr, prefix: &OsStr) -> bool {
    let Some(rest) = file
        .as_encoded_bytes()
        .strip_prefix(prefix.as_encoded_bytes())
    else {
        return false;
    };
    rest.strip_suffix(b".tmp")
        .is_some_and(|r| r.len() == RAND_LEN && r.iter().all(u8::is_ascii_alphanumeric))
}

/// Deletes temporaries of the same target that a killed writer left: the exact pattern, not
/// newer than `own`, and not locked by a live writer. Best effort: what cannot be checked or
/// removed stays.
fn remove_stale(dir: &Path, prefix: &OsStr, own: &Path) {
    let Ok(own_time) = std::fs::metadata(own).and_then(|m| m.modified()) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path == own || !is_temporary_of(&entry.file_name(), prefix) {
            continue;
        }
        let Ok(meta) = entry.metadata() else {
            continue;
        };
        if !meta.is_file() || meta.modified().map_or(true, |t| t > own_time) {
            continue;
        }
        // A live writer holds the lock; a killed one's lock went with its process.
        let Ok(file) = File::open(&path) else {
            continue;
        };
        if file.try_lock().is_ok() && std::fs::remove_file(&path).is_ok() {
            log::info!(
                "removed {}, the temporary of a write that was killed",
                path.display()
            );
        }
    }
}

/// Follows `path` through every symbolic link to the file it finally names (which need not
/// exist yet); `path` itself when it is no link.
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    // As many links as Linux follows in a path.
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)?;
                p = if link.is_absolute() {
                    link
                } else {
                    target_dir(&p).join(link)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other(
        "more than 40 symbolic links in a chain (a loop?)",
    ))
}

/// The directory a relative or absolute file path lives in (`.` for a bare file name).
fn target_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
#[path = "atomic_tests.rs"]
mod tests;
