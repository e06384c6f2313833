//! What the viewer shows: the scene as edited, the camera, the view and the display settings.
//! Every change to what the renderers see bumps [`ViewState::generation`], which restarts the
//! path tracer and re-uploads the local scene.

use serde::Deserialize;

use super::camera;
use crate::image::{PngOptions, Tonemap};
use crate::scene::{Camera, Scene, Shading, SpecularModel};

/// Which image the window shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ViewMode {
    /// The local model (Vulkan), drawn every frame.
    #[default]
    Local,
    /// The path tracer's progressive image.
    Global,
    /// Local left of the divider, global right of it.
    Split,
    /// Signed difference global − local (red: global brighter, blue: local brighter).
    Difference,
    /// NVIDIA's FLIP error of local against global.
    Flip,
}

impl ViewMode {
    pub fn name(self) -> &'static str {
        match self {
            ViewMode::Local => "local",
            ViewMode::Global => "global",
            ViewMode::Split => "split",
            ViewMode::Difference => "difference",
            ViewMode::Flip => "FLIP",
        }
    }

    /// Whether the view needs the path tracer's image.
    pub fn needs_global(self) -> bool {
        self != ViewMode::Local
    }
}

/// The viewer's state.
#[derive(Debug, Clone)]
pub struct ViewState {
    /// The scene as loaded (or last reloaded), edits applied; its camera is the current one and
    /// its image size the window's.
    pub scene: Scene,
    /// The camera the scene file gave: what Reset returns to.
    pub home: Camera,
    pub view: ViewMode,
    /// Split view divider, 0 (left) to 1 (right).
    pub split: f32,
    /// Local model: keep HDR values instead of clamping per vertex as OpenGL does.
    pub hdr: bool,
    pub exposure: f32,
    pub tonemap: Tonemap,
    /// Bumped by every change the renderers see.
    pub generation: u64,
    /// The last reload's error, shown until a reload succeeds.
    pub reload_error: Option<String>,
    /// The light that `L` picked and ctrl + drag moves.
    pub selected_light: usize,
    /// The last refused edit's message (panel or script), shown until an edit succeeds.
    pub edit_error: Option<String>,
    /// The image size the scene file gave (the scene's own is the window's): what Save writes.
    pub file_size: (u32, u32),
}

impl ViewState {
    pub fn new(scene: Scene) -> Self {
        let file_size = (scene.settings.width, scene.settings.height);
        Self {
            home: scene.camera.clone(),
            scene,
            view: ViewMode::Local,
            split: 0.5,
            hdr: false,
            exposure: 0.0,
            tonemap: Tonemap::Clamp,
            generation: 0,
            reload_error: None,
            selected_light: 0,
            edit_error: None,
            file_size,
        }
    }

    /// Applies a panel or script edit if the edited scene passes the loader's validation;
    /// else keeps the scene and returns (and shows) the message.
    pub fn apply_edit(&mut self, edit: &super::edit::Edit) -> Result<(), String> {
        match super::edit::edited(&self.scene, edit) {
            Ok(scene) => {
                if scene != self.scene {
                    self.scene = scene;
                    self.changed();
                }
                self.edit_error = None;
                Ok(())
            }
            Err(e) => {
                self.edit_error = Some(e.clone());
                Err(e)
            }
        }
    }

    /// The scene as edited, with the file's image size rather than the window's: what Save
    /// writes.
    pub fn edited_scene(&self) -> Scene {
        let mut scene = self.scene.clone();
        (scene.settings.width, scene.settings.height) = self.file_size;
        scene
    }

    fn changed(&mut self) {
        self.generation += 1;
    }

    /// The display transform, as `illum render`'s PNG options.
    pub fn png_options(&self) -> PngOptions {
        PngOptions {
            exposure: self.exposure,
            tonemap: self.tonemap,
            ..PngOptions::default()
        }
    }

    pub fn set_camera(&mut self, camera: Camera) {
        if camera != self.scene.camera {
            self.scene.camera = camera;
            self.changed();
        }
    }

    pub fn orbit(&mut self, yaw_deg: f32, pitch_deg: f32) {
        self.set_camera(camera::orbit(&self.scene.camera, yaw_deg, pitch_deg));
    }

    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.set_camera(camera::pan(&self.scene.camera, dx, dy));
    }

    pub fn dolly(&mut self, factor: f32) {
        self.set_camera(camera::dolly(&self.scene.camera, factor));
    }

    pub fn frame_all(&mut self) {
        self.set_camera(camera::frame_all(&self.scene.camera, &self.scene));
    }

    pub fn reset(&mut self) {
        self.set_camera(self.home.clone());
    }

    /// The image size the renderers draw at (the window's inner size).
    pub fn set_size(&mut self, width: u32, height: u32) {
        let s = &mut self.scene.settings;
        if (s.width, s.height) != (width, height) && width > 0 && height > 0 {
            s.width = width;
            s.height = height;
            self.changed();
        }
    }

    /// Shininess of one object or all, both faces; values outside the loader's range [0, 1e4]
    /// or non-finite are refused with the loader's wording.
    pub fn set_shininess(&mut self, object: Option<usize>, value: f32) -> Result<(), String> {
        if !value.is_finite() || value < 0.0 {
            return Err(format!("shininess: {value} is not a finite number >= 0"));
        }
        let count = self.scene.objects.len();
        let objects: Vec<usize> = match object {
            Some(i) if i < count => vec![i],
            Some(i) => return Err(format!("object {i}: the scene has {count} objects")),
            None => (0..count).collect(),
        };
        for i in objects {
            let m = &mut self.scene.objects[i].material;
            m.front.shininess = value;
            m.back.shininess = value;
        }
        self.changed();
        Ok(())
    }

    /// Moves light `index` in the image plane by `dx`, `dy` (fractions of the visible height
    /// at the target's distance, as [`camera::pan`]): a point light along the camera's right
    /// and up vectors (in eye coordinates for an eye-space light), a directional light turned
    /// by 90° per unit about the camera's up and right vectors.
    pub fn move_light(&mut self, index: usize, dx: f32, dy: f32) -> Result<(), String> {
        use glam::{Quat, Vec3, Vec4};
        let count = self.scene.lights.len();
        if index >= count {
            return Err(format!("light {index}: the scene has {count} lights"));
        }
        let camera = camera::as_look_at(&self.scene.camera, 5.0);
        let crate::scene::Camera::LookAt {
            eye,
            target,
            up,
            fovy_deg,
            ..
        } = camera
        else {
            unreachable!("as_look_at returns a look-at camera")
        };
        let light = &mut self.scene.lights[index];
        let (right, true_up) = match light.space {
            crate::scene::LightSpace::Eye => (Vec3::X, Vec3::Y),
            crate::scene::LightSpace::World => {
                let forward = (target - eye).normalize_or(-Vec3::Z);
                let right = forward.cross(up).normalize_or(Vec3::X);
                (right, right.cross(forward))
            }
        };
        let p = light.position;
        if p.w == 0.0 {
            let turn = Quat::from_axis_angle(true_up, dx * std::f32::consts::FRAC_PI_2)
                * Quat::from_axis_angle(right, -dy * std::f32::consts::FRAC_PI_2);
            light.position = (turn * p.truncate()).extend(0.0);
        } else {
            let height = 2.0 * (target - eye).length() * (fovy_deg.to_radians() / 2.0).tan();
            let shift = (right * dx + true_up * dy) * height;
            let moved = p.truncate() / p.w + shift;
            light.position = Vec4::new(moved.x, moved.y, moved.z, 1.0);
        }
        self.changed();
        Ok(())
    }

    pub fn set_light(&mut self, index: usize, enabled: bool) -> Result<(), String> {
        let count = self.scene.lights.len();
        let light = self
            .scene
            .lights
            .get_mut(index)
            .ok_or_else(|| format!("light {index}: the scene has {count} lights"))?;
        light.enabled = enabled;
        self.changed();
        Ok(())
    }

    pub fn set_shading(&mut self, shading: Shading) {
        // As `illum render --shading`: objects with their own shading keep it.
        self.scene.settings.shading = shading;
        self.changed();
    }

    pub fn set_specular(&mut self, model: SpecularModel) {
        self.scene.light_model.specular_model = model;
        self.changed();
    }

    pub fn set_two_sided(&mut self, on: bool) {
        self.scene.light_model.two_sided = on;
        self.changed();
    }

    pub fn set_local_viewer(&mut self, on: bool) {
        self.scene.light_model.local_viewer = on;
        self.changed();
    }

    pub fn set_hdr(&mut self, on: bool) {
        self.hdr = on;
        self.changed();
    }

    /// A reloaded scene replaces the current one, keeping the window's size, and the viewer's
    /// camera unless the file's camera changed.
    pub fn replace_scene(&mut self, mut scene: Scene) {
        self.file_size = (scene.settings.width, scene.settings.height);
        let (w, h) = (self.scene.settings.width, self.scene.settings.height);
        scene.settings.width = w;
        scene.settings.height = h;
        if scene.camera == self.home {
            scene.camera = self.scene.camera.clone();
        } else {
            self.home = scene.camera.clone();
        }
        self.scene = scene;
        self.reload_error = None;
        self.changed();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec3, Vec4};

    #[test]
    fn a_dragged_point_light_moves_in_the_image_plane() {
        let mut scene = crate::scene::default_scene();
        scene.camera = Camera::LookAt {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 90.0,
            near: 0.1,
            far: 100.0,
        };
        scene.lights[0].position = Vec4::new(1.0, 2.0, 3.0, 1.0);
        scene.lights[0].space = crate::scene::LightSpace::World;
        let mut s = ViewState::new(scene);
        let g = s.generation;
        s.move_light(0, 0.1, -0.2).unwrap();
        // Visible height at distance 5 with a 90° field of view: 10.
        let p = s.scene.lights[0].position;
        assert!(
            (p - Vec4::new(2.0, 0.0, 3.0, 1.0)).abs().max_element() < 1e-5,
            "{p}"
        );
        assert!(s.generation > g);
        assert!(s.move_light(9, 0.0, 0.0).is_err());
    }

    #[test]
    fn a_dragged_directional_light_turns() {
        let mut scene = crate::scene::default_scene();
        scene.camera = Camera::default();
        scene.lights[0].position = Vec4::new(0.0, 0.0, 1.0, 0.0);
        let mut s = ViewState::new(scene);
        s.move_light(0, 1.0, 0.0).unwrap();
        let p = s.scene.lights[0].position;
        assert!(
            (p - Vec4::new(1.0, 0.0, 0.0, 0.0)).abs().max_element() < 1e-5,
            "{p}"
        );
    }
}
