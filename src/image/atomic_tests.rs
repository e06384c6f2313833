//! Tests of atomic writes: replacement, failure, temporaries named after their target, stale
//! temporaries, symbolic links.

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

/// A file's modification time set `secs` into the past.
fn age(path: &Path, secs: u64) {
    let f = File::options().write(true).open(path).unwrap();
    let t = std::time::SystemTime::now() - std::time::Duration::from_secs(secs);
    f.set_modified(t).unwrap();
}

#[test]
fn temporary_is_named_after_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.png");
    write_atomic(&path, |_| {
        let names = entries(dir.path());
        assert_eq!(names.len(), 1, "{names:?}");
        assert!(
            is_temporary_of(OsStr::new(&names[0]), OsStr::new(".out.png.illum-")),
            "{names:?}"
        );
        Ok(())
    })
    .unwrap();
    assert_eq!(entries(dir.path()), ["out.png"]);
    // A name too long to fit in a temporary's name beside the pattern is cut.
    let long = "é".repeat(120) + ".png";
    let prefix = temp_prefix(OsStr::new(&long));
    assert!(prefix.len() <= NAME_KEPT + ".".len() + ".illum-".len());
    write_atomic(&dir.path().join(&long), |_| Ok(())).unwrap();
}

#[test]
fn pattern_is_exact() {
    let p = OsStr::new(".out.png.illum-");
    assert!(is_temporary_of(OsStr::new(".out.png.illum-a1B2c3.tmp"), p));
    for other in [
        ".out.png.illum-a1B2c.tmp",
        ".out.png.illum-a1B2c3d.tmp",
        ".out.png.illum-a1B2c3.tmp~",
        ".out.png.illum-a1-2c3.tmp",
        "out.png.illum-a1B2c3.tmp",
        ".xout.png.illum-a1B2c3.tmp",
        ".illum-a1B2c3.tmp",
    ] {
        assert!(!is_temporary_of(OsStr::new(other), p), "{other}");
    }
}

/// The next write to a target removes the stale temporaries of that target only: the exact
/// pattern, older than the write, not held by a live writer.
#[test]
fn next_write_removes_stale_temporaries_of_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let make = |name: &str| {
        std::fs::write(d.join(name), [9u8; 1000]).unwrap();
        age(&d.join(name), 3600);
    };
    make(".out.png.illum-Stale1.tmp");
    make(".out.png.illum-Stale2.tmp");
    make(".other.png.illum-Stale3.tmp"); // another target's
    make(".out.png.illum-Stale4.tmp.bak"); // not the pattern
    make(".illum-Stale5.tmp"); // the old, target-less pattern
    // A writer still alive: it holds the lock on its temporary.
    make(".out.png.illum-Alive6.tmp");
    let alive = File::open(d.join(".out.png.illum-Alive6.tmp")).unwrap();
    alive.try_lock().unwrap();
    // Newer than the write (a writer that started after it).
    std::fs::write(d.join(".out.png.illum-Newer7.tmp"), b"x").unwrap();
    let future = std::time::SystemTime::now() + std::time::Duration::from_secs(3600);
    File::options()
        .write(true)
        .open(d.join(".out.png.illum-Newer7.tmp"))
        .unwrap()
        .set_modified(future)
        .unwrap();

    write_atomic(&d.join("out.png"), |w| {
        w.write_all(b"new").unwrap();
        Ok(())
    })
    .unwrap();
    assert_eq!(
        entries(d),
        [
            ".illum-Stale5.tmp",
            ".other.png.illum-Stale3.tmp",
            ".out.png.illum-Alive6.tmp",
            ".out.png.illum-Newer7.tmp",
            ".out.png.illum-Stale4.tmp.bak",
            "out.png"
        ]
    );
    drop(alive);
}

/// `-o link.png` writes the file the link points to, through a chain of relative and absolute
/// links, in the target's directory; the links stay links.
#[cfg(unix)]
#[test]
fn symbolic_links_are_written_through() {
    use std::os::unix::fs::symlink;
    let dir = tempfile::tempdir().unwrap();
    let (links, real) = (dir.path().join("links"), dir.path().join("real"));
    std::fs::create_dir_all(&links).unwrap();
    std::fs::create_dir_all(&real).unwrap();
    std::fs::write(real.join("image.png"), b"old").unwrap();
    symlink("../real/image.png", links.join("hop.png")).unwrap();
    symlink(links.join("hop.png"), links.join("link.png")).unwrap();
    write_atomic(&links.join("link.png"), |w| {
        // The temporary is beside the real file, so the rename stays in one directory.
        assert_eq!(entries(&real).len(), 2);
        w.write_all(b"new").unwrap();
        Ok(())
    })
    .unwrap();
    assert_eq!(std::fs::read(real.join("image.png")).unwrap(), b"new");
    for l in ["hop.png", "link.png"] {
        let m = std::fs::symlink_metadata(links.join(l)).unwrap();
        assert!(m.file_type().is_symlink(), "{l} was replaced");
    }
    assert_eq!(entries(&links), ["hop.png", "link.png"]);
    assert_eq!(entries(&real), ["image.png"]);

    // A dangling link creates its target; a loop is an error naming the path.
    symlink("new.png", real.join("dangling.png")).unwrap();
    write_atomic(&real.join("dangling.png"), |w| {
        w.write_all(b"first").unwrap();
        Ok(())
    })
    .unwrap();
    assert_eq!(std::fs::read(real.join("new.png")).unwrap(), b"first");
    symlink("loop2.png", real.join("loop1.png")).unwrap();
    symlink("loop1.png", real.join("loop2.png")).unwrap();
    let err = write_atomic(&real.join("loop1.png"), |_| Ok(()))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("loop1.png") && err.contains("symbolic links"),
        "{err}"
    );
}
