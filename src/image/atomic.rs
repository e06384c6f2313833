//! Atomic file writes: encode into a temporary file in the target's directory, flush it to disk,
//! then rename it over the target.
//!
//! A reader therefore sees either the old file or the complete new one, never a truncated file:
//! when encoding fails (or the process is stopped by Ctrl-C, which `ctrlc` turns into an orderly
//! unwind) the temporary file is deleted and an existing target is left untouched. Only a hard
//! kill (SIGKILL, power loss) during the write can leave a stray `.illum-*.tmp` beside the target;
//! the target itself is still intact.
//!
//! A missing target directory is an error ([`ImageError::MissingDirectory`]); it is not created,
//! so a typo in `-o` does not silently make new directory trees.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::ImageError;

/// Writes `path` atomically: `encode` receives a buffered writer on a temporary file in the same
/// directory; the file replaces `path` only when `encode` returns `Ok`.
pub fn write_atomic<F>(path: &Path, encode: F) -> Result<(), ImageError>
where
    F: FnOnce(&mut BufWriter<&mut File>) -> Result<(), ImageError>,
{
    let dir = target_dir(path);
    if !dir.is_dir() {
        return Err(ImageError::MissingDirectory {
            path: path.to_path_buf(),
            dir,
        });
    }
    let io = |action| {
        let path = path.to_path_buf();
        move |source| ImageError::Io {
            path,
            action,
            source,
        }
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".illum-").suffix(".tmp");
    #[cfg(unix)]
    {
        // NamedTempFile defaults to 0600; ask for 0666 so the umask gives the usual mode.
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // On any early return below, `temp` is dropped, which deletes the temporary file.
    let mut temp = builder
        .tempfile_in(&dir)
        .map_err(io("create a temporary file"))?;
    {
        let mut writer = BufWriter::new(temp.as_file_mut());
        encode(&mut writer)?;
        writer.flush().map_err(io("write"))?;
    }
    temp.as_file().sync_all().map_err(io("flush to disk"))?;
    temp.persist(path)
        .map_err(|e| io("rename into place")(e.error))?;
    Ok(())
}

/// The directory a relative or absolute file path lives in (`.` for a bare file name).
fn target_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn success_replaces_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.bin");
        std::fs::write(&path, b"old").unwrap();
        write_atomic(&path, |w| {
            w.write_all(b"new contents").unwrap();
            Ok(())
        })
        .unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new contents");
        assert_eq!(entries(dir.path()), ["out.bin"]);
    }

    #[test]
    fn failure_midway_leaves_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.bin");
        std::fs::write(&path, b"old").unwrap();
        let err = write_atomic(&path, |w| {
            // Half an encoding reaches the temporary file, then the encoder fails.
            w.write_all(&[7u8; 100_000]).unwrap();
            Err(ImageError::UnsupportedExtension { path: path.clone() })
        })
        .unwrap_err();
        assert!(matches!(err, ImageError::UnsupportedExtension { .. }));
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(dir.path()), ["out.bin"]);
    }

    #[test]
    fn failure_without_old_file_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("new.bin");
        let _ = write_atomic(&path, |w| {
            w.write_all(b"partial").unwrap();
            Err(ImageError::UnsupportedExtension { path: path.clone() })
        });
        assert!(entries(dir.path()).is_empty());
    }

    #[test]
    fn missing_directory_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/out.png");
        let err = write_atomic(&path, |_| Ok(())).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("no/such/dir") && msg.contains("does not exist"),
            "{msg}"
        );
        assert!(entries(dir.path()).is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn written_file_has_the_mode_of_an_ordinary_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.bin");
        write_atomic(&path, |_| Ok(())).unwrap();
        let plain = dir.path().join("plain.bin");
        std::fs::write(&plain, b"").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode();
        // NamedTempFile alone would give 0600 whatever the umask.
        assert_eq!(mode(&path), mode(&plain));
    }
}
