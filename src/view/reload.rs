//! Hot reload: watches the scene file and the files it references (OBJ, MTL, glTF buffers and
//! textures live beside it or in folders it names) and reports when one of them changed.
//!
//! The watch is on the folders that hold them, not the files, so editors that save by writing
//! a new file and renaming it over the old one are seen too. Events are debounced: a change is
//! reported once the files have been quiet for [`QUIET`].

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

use notify::{RecommendedWatcher, RecursiveMode, Watcher};

use super::ViewError;

/// How long the files must be unchanged before a reload.
pub const QUIET: Duration = Duration::from_millis(150);

/// Watches a scene's files.
pub struct SceneWatcher {
    _watcher: RecommendedWatcher,
    events: Receiver<notify::Result<notify::Event>>,
    /// Canonical paths whose changes count.
    files: BTreeSet<PathBuf>,
    /// Folders watched (changes of files in them with the scene's extensions count too).
    pending_since: Option<Instant>,
}

/// The files a scene depends on: itself, and for TOML scenes the `file = "..."` values of its
/// meshes (read textually so that a scene the loader refuses can still be watched).
pub fn scene_files(scene: &Path) -> Vec<PathBuf> {
    let mut files = vec![scene.to_path_buf()];
    let dir = scene.parent().unwrap_or(Path::new("."));
    if let Ok(text) = std::fs::read_to_string(scene) {
        if scene
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
        {
            for line in text.lines() {
                for part in line.split(',') {
                    let part = part.trim().trim_start_matches('{').trim();
                    if let Some(rest) = part.strip_prefix("file")
                        && let Some(value) = rest.trim_start().strip_prefix('=')
                    {
                        let value = value.trim().trim_end_matches('}').trim();
                        let value = value.trim_matches('"').trim_matches('\'');
                        if !value.is_empty() {
                            let obj = dir.join(value);
                            files.push(obj.with_extension("mtl"));
                            files.push(obj);
                        }
                    }
                }
            }
        } else if scene
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
        {
            files.push(scene.with_extension("mtl"));
            for line in text.lines() {
                if let Some(lib) = line.trim().strip_prefix("mtllib ") {
                    files.push(dir.join(lib.trim()));
                }
            }
        }
    }
    files
}

fn canonical(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    // A file that does not exist (yet): its folder's canonical path and its name.
    match (p.parent(), p.file_name()) {
        (Some(d), Some(n)) => d.canonicalize().unwrap_or_else(|_| d.to_path_buf()).join(n),
        _ => p.to_path_buf(),
    }
}

impl SceneWatcher {
    pub fn new(scene: &Path) -> Result<Self, ViewError> {
        let (tx, events) = mpsc::channel();
        let mut watcher = notify::recommended_watcher(move |e| {
            let _ = tx.send(e);
        })
        .map_err(|e| ViewError::Watch {
            path: scene.to_path_buf(),
            message: e.to_string(),
        })?;
        let files: BTreeSet<PathBuf> = scene_files(scene).iter().map(|p| canonical(p)).collect();
        let folders: BTreeSet<PathBuf> = files
            .iter()
            .filter_map(|f| f.parent().map(Path::to_path_buf))
            .filter(|d| d.is_dir())
            .collect();
        for dir in &folders {
            watcher
                .watch(dir, RecursiveMode::NonRecursive)
                .map_err(|e| ViewError::Watch {
                    path: dir.clone(),
                    message: e.to_string(),
                })?;
        }
        Ok(Self {
            _watcher: watcher,
            events,
            files,
            pending_since: None,
        })
    }

    /// True once when the scene's files changed and have been quiet since for [`QUIET`].
    pub fn changed(&mut self) -> bool {
        while let Ok(event) = self.events.try_recv() {
            let Ok(event) = event else { continue };
            let relevant = matches!(
                event.kind,
                notify::EventKind::Create(_)
                    | notify::EventKind::Modify(_)
                    | notify::EventKind::Remove(_)
            ) && event
                .paths
                .iter()
                .any(|p| self.files.contains(&canonical(p)));
            if relevant {
                self.pending_since = Some(Instant::now());
            }
        }
        match self.pending_since {
            Some(t) if t.elapsed() >= QUIET => {
                self.pending_since = None;
                true
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_toml_scene_depends_on_its_obj_and_mtl() {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("s.toml");
        std::fs::write(
            &scene,
            "[[object]]\nmesh = { kind = \"obj\", file = \"m/bunny.obj\" }\n",
        )
        .unwrap();
        let files = scene_files(&scene);
        assert!(files.contains(&dir.path().join("m/bunny.obj")), "{files:?}");
        assert!(files.contains(&dir.path().join("m/bunny.mtl")), "{files:?}");
    }

    #[test]
    fn an_edit_is_reported_once_after_it_settles() {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("s.toml");
        std::fs::write(&scene, "a = 1\n").unwrap();
        let mut w = SceneWatcher::new(&scene).unwrap();
        assert!(!w.changed());
        std::fs::write(dir.path().join("other.txt"), "x").unwrap();
        std::fs::write(&scene, "a = 2\n").unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        let mut seen = false;
        while Instant::now() < deadline && !seen {
            seen = w.changed();
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(seen);
        std::thread::sleep(QUIET * 2);
        assert!(!w.changed(), "reported twice");
    }
}
