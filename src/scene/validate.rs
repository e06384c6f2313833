//! Validation, run once on every scene at load whatever its format, so that renderers can trust
//! what they get. Each error names the file and the field as a dotted key path into the scene
//! (`lights[2].attenuation`, `objects[0].mesh.normals[17]`); objects are numbered as loaded
//! (an OBJ file brings one object per shape) and the message names the object.
//!
//! Where OpenGL would reject a value (`GL_INVALID_VALUE`) we reject it too, except that
//! shininess and spot exponent may exceed 128.

use std::path::Path;

use glam::{Mat4, Vec3};

use super::{Camera, Light, Material, Mesh, Object, Scene, SceneError, SpotFalloff};

/// The largest image side, and the largest pixel count (2²⁶ = 8192², 1 GiB of RGBA f32).
pub const MAX_IMAGE_SIDE: u32 = 16384;
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// Checks everything a renderer relies on; the first problem found is returned.
pub fn validate(scene: &Scene, path: &Path) -> Result<(), SceneError> {
    let v = Validator { path };
    // Geometry first: a bad vertex also spoils a camera framed on the bounds.
    for (i, object) in scene.objects.iter().enumerate() {
        v.object(object, &format!("objects[{i}]"))?;
    }
    v.camera(&scene.camera)?;
    for (i, light) in scene.lights.iter().enumerate() {
        v.light(light, &format!("lights[{i}]"))?;
    }
    v.colour(scene.light_model.ambient, "light_model.ambient")?;
    v.settings(scene)
}

/// Checks only the render settings: for callers that change them (image size from the command
/// line) on a scene that [`validate`] already accepted, without walking the geometry again.
pub fn validate_settings(scene: &Scene, path: &Path) -> Result<(), SceneError> {
    Validator { path }.settings(scene)
}

struct Validator<'a> {
    path: &'a Path,
}

impl Validator<'_> {
    fn fail(&self, field: &str, message: impl Into<String>) -> SceneError {
        SceneError::invalid(self.path, field, message)
    }

    fn finite(&self, values: &[f32], field: &str) -> Result<(), SceneError> {
        match values.iter().find(|x| !x.is_finite()) {
            Some(x) => Err(self.fail(field, format!("{x} is not a finite number"))),
            None => Ok(()),
        }
    }

    fn colour(&self, c: Vec3, field: &str) -> Result<(), SceneError> {
        self.finite(&c.to_array(), field)?;
        if c.min_element() < 0.0 {
            return Err(self.fail(field, format!("colour {c} has a negative component")));
        }
        Ok(())
    }

    fn non_negative(&self, x: f32, field: &str) -> Result<(), SceneError> {
        self.finite(&[x], field)?;
        if x < 0.0 {
            return Err(self.fail(field, format!("{x} is negative")));
        }
        Ok(())
    }

    fn direction(&self, d: Vec3, field: &str) -> Result<(), SceneError> {
        self.finite(&d.to_array(), field)?;
        if d == Vec3::ZERO {
            return Err(self.fail(field, "zero-length direction"));
        }
        // Lengths beyond f32's range cannot be normalised either.
        if d.normalize_or_zero() == Vec3::ZERO {
            return Err(self.fail(field, format!("direction {d} is too long to normalise")));
        }
        Ok(())
    }

    fn matrix(&self, m: &Mat4, field: &str) -> Result<(), SceneError> {
        self.finite(&m.to_cols_array(), field)?;
        let det = m.determinant();
        if det == 0.0 || !det.is_finite() {
            return Err(self.fail(field, "matrix is singular (not invertible)"));
        }
        Ok(())
    }

    fn camera(&self, camera: &Camera) -> Result<(), SceneError> {
        match *camera {
            Camera::LookAt {
                eye,
                target,
                up,
                fovy_deg,
                near,
                far,
            } => {
                self.finite(&eye.to_array(), "camera.eye")?;
                self.finite(&target.to_array(), "camera.target")?;
                self.direction(up, "camera.up")?;
                let forward = target - eye;
                if forward == Vec3::ZERO {
                    return Err(self.fail("camera.target", "eye and target are the same point"));
                }
                let forward = forward.normalize_or_zero();
                if forward == Vec3::ZERO {
                    return Err(self.fail("camera.target", "target is too far from the eye"));
                }
                if forward.cross(up.normalize()).length() < 1e-6 {
                    return Err(self.fail("camera.up", "up is parallel to the view direction"));
                }
                self.finite(&[fovy_deg], "camera.fovy")?;
                if !(fovy_deg > 0.0 && fovy_deg < 180.0) {
                    return Err(
                        self.fail("camera.fovy", format!("{fovy_deg}° is outside (0, 180)"))
                    );
                }
                self.finite(&[near], "camera.near")?;
                self.finite(&[far], "camera.far")?;
                if near <= 0.0 {
                    return Err(self.fail("camera.near", format!("near = {near} must be > 0")));
                }
                if far <= near {
                    return Err(
                        self.fail("camera.far", format!("far = {far} must be > near = {near}"))
                    );
                }
                self.projection(camera, fovy_deg, near, far)
            }
            Camera::Matrices { view, projection } => {
                self.matrix(&view, "camera.view")?;
                self.matrix(&projection, "camera.projection")
            }
        }
    }

    /// `gluPerspective`'s matrix must be finite and invertible in `f32` (as both renderers use
    /// it) at every aspect ratio an image may have: a field of view below about 1e-38° makes
    /// its focal scale overflow, one within an ulp of 180° makes it zero or negative, and the
    /// depth terms `2·far·near / (near − far)` overflow for `far` above about 1.7e38 (or
    /// `far − near` below 3e-39) or vanish when `far · near` underflows.
    fn projection(
        &self,
        camera: &Camera,
        fovy_deg: f32,
        near: f32,
        far: f32,
    ) -> Result<(), SceneError> {
        let side = MAX_IMAGE_SIDE as f32;
        for aspect in [1.0 / side, side] {
            let p = camera.projection(aspect);
            let (sx, sy) = (p.x_axis.x, p.y_axis.y);
            if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
                return Err(self.fail(
                    "camera.fovy",
                    format!(
                        "{fovy_deg:e}° gives no finite f32 projection (its focal scale is {sy}); \
                         use a field of view between 1e-30° and 179.999°"
                    ),
                ));
            }
            let (zz, tz) = (p.z_axis.z, p.w_axis.z);
            if !(zz.is_finite() && tz.is_finite()) {
                let message = if (1.0 / (far - near)).is_finite() {
                    format!("far = {far:e} overflows the f32 projection (at most about 1.7e38)")
                } else {
                    format!(
                        "far − near = {:e} is too small for the f32 projection (1/(far − near) \
                         overflows)",
                        far - near
                    )
                };
                return Err(self.fail("camera.far", message));
            }
            if tz == 0.0 {
                return Err(self.fail(
                    "camera.near",
                    format!(
                        "near = {near:e} with far = {far:e} underflows the f32 projection \
                         (2·far·near is below f32's smallest number)"
                    ),
                ));
            }
        }
        Ok(())
    }

    fn light(&self, l: &Light, at: &str) -> Result<(), SceneError> {
        self.colour(l.ambient, &format!("{at}.ambient"))?;
        self.colour(l.diffuse, &format!("{at}.diffuse"))?;
        self.colour(l.specular, &format!("{at}.specular"))?;
        let field = format!("{at}.position");
        self.finite(&l.position.to_array(), &field)?;
        if l.position.w == 0.0 && l.position.truncate() == Vec3::ZERO {
            return Err(self.fail(
                &field,
                "a directional light (w = 0) needs a non-zero direction",
            ));
        }
        let a = l.attenuation;
        let field = format!("{at}.attenuation");
        self.finite(&[a.constant, a.linear, a.quadratic], &field)?;
        if a.constant < 0.0 || a.linear < 0.0 || a.quadratic < 0.0 {
            return Err(self.fail(&field, "attenuation factors must not be negative"));
        }
        if a.constant == 0.0 && a.linear == 0.0 && a.quadratic == 0.0 {
            return Err(self.fail(&field, "attenuation (0, 0, 0) divides by zero"));
        }
        self.direction(l.spot.direction, &format!("{at}.spot_direction"))?;
        let c = l.spot.cutoff_deg;
        let field = format!("{at}.spot_cutoff");
        self.finite(&[c], &field)?;
        if !((0.0..=90.0).contains(&c) || c == 180.0) {
            return Err(self.fail(
                &field,
                format!("cutoff {c}° is outside [0, 90] and not 180"),
            ));
        }
        self.non_negative(l.spot.exponent, &format!("{at}.spot_exponent"))?;
        if let SpotFalloff::Smooth { inner_deg } = l.spot.falloff {
            if c == 180.0 || c == 0.0 {
                return Err(self.fail(
                    &field,
                    format!("glTF's smooth falloff needs a cone: cutoff {c}° is not in (0, 90]"),
                ));
            }
            let field = format!("{at}.spot_inner_cutoff");
            self.finite(&[inner_deg], &field)?;
            if !(0.0..c).contains(&inner_deg) {
                return Err(self.fail(
                    &field,
                    format!("inner cone {inner_deg}° is outside [0, cutoff {c}°)"),
                ));
            }
            if l.spot.exponent != 0.0 {
                return Err(self.fail(
                    &format!("{at}.spot_exponent"),
                    "OpenGL's exponent does not apply to glTF's smooth falloff",
                ));
            }
        }
        Ok(())
    }

    fn material(&self, m: &Material, at: &str) -> Result<(), SceneError> {
        self.colour(m.ambient, &format!("{at}.ambient"))?;
        self.colour(m.diffuse, &format!("{at}.diffuse"))?;
        self.colour(m.specular, &format!("{at}.specular"))?;
        self.colour(m.emission, &format!("{at}.emission"))?;
        self.non_negative(m.shininess, &format!("{at}.shininess"))?;
        let field = format!("{at}.alpha");
        self.finite(&[m.alpha], &field)?;
        if !(0.0..=1.0).contains(&m.alpha) {
            return Err(self.fail(&field, format!("alpha {} is outside [0, 1]", m.alpha)));
        }
        if let Some(mr) = &m.metal_roughness {
            mr.check()
                .map_err(|(key, why)| self.fail(&format!("{at}.metal_roughness.{key}"), why))?;
        }
        Ok(())
    }

    fn object(&self, o: &Object, at: &str) -> Result<(), SceneError> {
        let named = |e: SceneError| match e {
            SceneError::Invalid {
                path,
                field,
                message,
            } => SceneError::Invalid {
                path,
                field,
                message: format!("{message} (object `{}`)", o.name),
            },
            other => other,
        };
        self.mesh(&o.mesh, &format!("{at}.mesh")).map_err(named)?;
        self.material(&o.material.front, &format!("{at}.material"))
            .map_err(named)?;
        self.material(&o.material.back, &format!("{at}.back_material"))
            .map_err(named)?;
        let textured = [&o.material.front, &o.material.back]
            .iter()
            .any(|m| m.textures.as_ref().is_some_and(|t| t.has_images()));
        if textured && o.mesh.uvs.is_none() {
            return Err(named(self.fail(
                &format!("{at}.mesh.uvs"),
                "the material has a texture but the mesh has no texture coordinates",
            )));
        }
        self.matrix(&o.transform, &format!("{at}.transform"))
            .map_err(named)
    }

    fn mesh(&self, m: &Mesh, at: &str) -> Result<(), SceneError> {
        if m.positions.is_empty() || m.indices.is_empty() {
            return Err(self.fail(at, "empty mesh (no vertices or no triangles)"));
        }
        let n = m.positions.len();
        if m.normals.len() != n {
            return Err(self.fail(
                &format!("{at}.normals"),
                format!("{} normals for {n} positions", m.normals.len()),
            ));
        }
        if let Some(uvs) = &m.uvs {
            if uvs.len() != n {
                return Err(self.fail(
                    &format!("{at}.uvs"),
                    format!("{} UVs for {n} positions", uvs.len()),
                ));
            }
            if let Some(i) = uvs.iter().position(|uv| !uv.is_finite()) {
                return Err(self.fail(&format!("{at}.uvs[{i}]"), "not a finite number"));
            }
        }
        if let Some(colors) = &m.colors {
            if colors.len() != n {
                return Err(self.fail(
                    &format!("{at}.colors"),
                    format!("{} colours for {n} positions", colors.len()),
                ));
            }
            if let Some(i) = colors.iter().position(|c| !c.is_finite()) {
                return Err(self.fail(&format!("{at}.colors[{i}]"), "not a finite number"));
            }
        }
        for (i, p) in m.positions.iter().enumerate() {
            self.finite(&p.to_array(), &format!("{at}.positions[{i}]"))?;
        }
        for (i, nrm) in m.normals.iter().enumerate() {
            let field = format!("{at}.normals[{i}]");
            self.finite(&nrm.to_array(), &field)?;
            if nrm.length_squared() < 1e-12 {
                return Err(self.fail(&field, "zero-length normal"));
            }
        }
        for (t, tri) in m.indices.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(self.fail(
                    &format!("{at}.indices[{t}]"),
                    format!("vertex index {i} out of range ({n} vertices)"),
                ));
            }
        }
        Ok(())
    }

    fn settings(&self, scene: &Scene) -> Result<(), SceneError> {
        let s = &scene.settings;
        for (side, field) in [(s.width, "render.width"), (s.height, "render.height")] {
            if side == 0 || side > MAX_IMAGE_SIDE {
                return Err(self.fail(field, format!("{side} is outside 1..={MAX_IMAGE_SIDE}")));
            }
        }
        if s.width as u64 * s.height as u64 > MAX_IMAGE_PIXELS {
            return Err(self.fail(
                "render.height",
                format!(
                    "{}x{} is more than {MAX_IMAGE_PIXELS} pixels",
                    s.width, s.height
                ),
            ));
        }
        let bg = s.background;
        self.colour(bg.truncate(), "render.background")?;
        self.finite(&[bg.w], "render.background")?;
        if !(0.0..=1.0).contains(&bg.w) {
            return Err(self.fail(
                "render.background",
                format!("alpha {} is outside [0, 1]", bg.w),
            ));
        }
        if s.samples_per_pixel == 0 {
            return Err(self.fail("render.spp", "samples per pixel must be at least 1"));
        }
        if s.max_depth == 0 {
            return Err(self.fail("render.max_depth", "path depth must be at least 1"));
        }
        for (value, field) in [
            (s.time_budget_s, "render.time_budget"),
            (s.target_error, "render.target_error"),
        ] {
            if let Some(x) = value
                && !(x.is_finite() && x > 0.0)
            {
                return Err(self.fail(field, format!("{x} must be a finite number > 0")));
            }
        }
        Ok(())
    }
}
