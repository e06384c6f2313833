//! Scripted runs of `illum view --script FILE`: a TOML list of events the viewer carries out in
//! order, one per frame, as if a user had pressed the keys (for tests and demos).
//!
//! ```toml
//! [[event]]
//! do = "orbit"
//! yaw_deg = 30.0
//! [[event]]
//! do = "shininess"
//! value = 100.0          # every object's front and back; `object = 0` for one
//! [[event]]
//! do = "edit"            # any light, material or light model field, as the panel edits it
//! field = "lights[0].diffuse"
//! value = [1.0, 0.5, 0.5]
//! [[event]]
//! do = "panel"
//! open = true
//! [[event]]
//! do = "drag"            # press the panel's widget and drag it with the pointer
//! widget = "objects[0].material.shininess"
//! dx = 40.0              # window pixels; a number moves by its speed a pixel
//! [[event]]
//! do = "view"
//! view = "split"
//! [[event]]
//! do = "wait_global"     # until the path tracer's image of the current scene has this many spp
//! spp = 16
//! [[event]]
//! do = "screenshot"
//! file = "out/split.png"
//! [[event]]
//! do = "save"            # the edited scene, as TOML that loads back to it
//! file = "out/edited.toml"
//! [[event]]
//! do = "quit"
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::ViewError;
use super::state::ViewMode;
use crate::scene::{Shading, SpecularModel};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScriptFile {
    #[serde(default)]
    event: Vec<Event>,
}

/// One scripted action.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "do", rename_all = "snake_case", deny_unknown_fields)]
pub enum Event {
    /// Orbit around the target (degrees).
    Orbit {
        #[serde(default)]
        yaw_deg: f32,
        #[serde(default)]
        pitch_deg: f32,
    },
    /// Pan in fractions of the visible height.
    Pan {
        #[serde(default)]
        x: f32,
        #[serde(default)]
        y: f32,
    },
    /// Multiply the distance to the target by `factor`.
    Dolly {
        factor: f32,
    },
    FrameAll,
    /// Back to the scene's camera.
    Reset,
    /// Set the shininess of one object's materials (front and back), or of every object's.
    Shininess {
        value: f32,
        object: Option<usize>,
    },
    /// Set one field of a light, a material or the light model, as the editing panel does
    /// (see `edit::Field`): `field = "lights[0].diffuse"`, `value = [1.0, 0.5, 0.5]`. With
    /// `expect_error`, the edit must be refused with a message containing it (which the window
    /// then shows); else a refused edit fails the run.
    Edit {
        field: String,
        value: toml::Value,
        expect_error: Option<String>,
    },
    /// Move a light in the image plane (fractions of the visible height; see
    /// `ViewState::move_light`).
    MoveLight {
        index: usize,
        #[serde(default)]
        x: f32,
        #[serde(default)]
        y: f32,
    },
    /// Turn a light on or off.
    Light {
        index: usize,
        enabled: bool,
    },
    View {
        view: ViewMode,
    },
    /// The divider of the split view, 0 (left edge) to 1.
    Split {
        at: f32,
    },
    Shading {
        shading: Shading,
    },
    Specular {
        model: SpecularModel,
    },
    TwoSided {
        on: bool,
    },
    LocalViewer {
        on: bool,
    },
    /// Keep HDR values in the local image instead of clamping per vertex.
    Hdr {
        on: bool,
    },
    /// Display exposure in stops.
    Exposure {
        stops: f32,
    },
    /// Wait until the path tracer's image of the current state has at least `spp` samples
    /// per pixel (at full resolution).
    WaitGlobal {
        spp: u32,
    },
    /// Wait this many frames (to let a hot reload arrive, say).
    WaitFrames {
        frames: u32,
    },
    /// Wait until a reload of the scene file has been attempted (successful or not), at most
    /// `timeout_s` seconds (then the run fails).
    WaitReload {
        #[serde(default = "default_reload_timeout")]
        timeout_s: f64,
    },
    /// Write the current view (without the legend) as PNG or EXR, by extension.
    Screenshot {
        file: PathBuf,
    },
    /// Write the whole window as the user sees it, legend included (PNG).
    WindowShot {
        file: PathBuf,
    },
    /// Open or close the editing panel.
    Panel {
        open: bool,
    },
    /// Press the open panel's widget of `widget` (a field as `edit` names it; a colour's or a
    /// position's component `k` as `FIELD[k]`) with the left button, move `dx`, `dy` window
    /// pixels in `steps` equal moves and release: pointer events through the window's own
    /// input path, one a frame (a number's widget changes by its speed a pixel, right or up).
    Drag {
        widget: String,
        #[serde(default)]
        dx: f64,
        #[serde(default)]
        dy: f64,
        #[serde(default = "default_drag_steps")]
        steps: u32,
    },
    /// Read back the window's image as presented (the panel included) into a PNG.
    WindowCapture {
        file: PathBuf,
    },
    /// Write the edited scene as a TOML scene file (see `ViewState::edited_scene`).
    Save {
        file: PathBuf,
    },
    Quit,
}

fn default_reload_timeout() -> f64 {
    10.0
}

fn default_drag_steps() -> u32 {
    8
}

/// Reads a script; errors name the file, line and field.
pub fn load_script(path: &Path) -> Result<Vec<Event>, ViewError> {
    let text = std::fs::read_to_string(path).map_err(|e| ViewError::Script {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_script(&text, path)
}

pub fn parse_script(text: &str, path: &Path) -> Result<Vec<Event>, ViewError> {
    let file: ScriptFile = toml::from_str(text).map_err(|e| ViewError::Script {
        path: path.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    Ok(file.event)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_reads_in_order() {
        let events = parse_script(
            "[[event]]\ndo = \"orbit\"\nyaw_deg = 30\n[[event]]\ndo = \"view\"\nview = \"flip\"\n\
             [[event]]\ndo = \"screenshot\"\nfile = \"a.png\"\n[[event]]\ndo = \"quit\"\n",
            Path::new("s.toml"),
        )
        .unwrap();
        assert_eq!(
            events,
            vec![
                Event::Orbit {
                    yaw_deg: 30.0,
                    pitch_deg: 0.0
                },
                Event::View {
                    view: ViewMode::Flip
                },
                Event::Screenshot {
                    file: "a.png".into()
                },
                Event::Quit
            ]
        );
    }

    #[test]
    fn a_bad_event_names_the_file_and_the_field() {
        let e = parse_script("[[event]]\ndo = \"orbit\"\nyaw = 3\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml") && e.contains("yaw"), "{e}");
        let e = parse_script("[[event]]\ndo = \"spin\"\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("spin"), "{e}");
    }
}
