//! `SceneFeatures`: what a scene uses, computed once, so each renderer can skip what it does not
//! need (no spot code without spots, no area-light sampling without emission, ...).

use serde::Serialize;

use super::Scene;
use super::object::Shading;

#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct SceneFeatures {
    pub lighting: bool,
    /// Enabled lights only.
    pub light_count: usize,
    pub directional_lights: usize,
    pub point_lights: usize,
    pub spot_lights: usize,
    pub eye_space_lights: usize,
    /// Some enabled point light has attenuation other than (1, 0, 0).
    pub attenuation: bool,
    /// Some enabled light has non-zero ambient.
    pub light_ambient: bool,
    /// Some material (front, or back with two-sided lighting) has specular and some light too.
    pub specular: bool,
    pub emission: bool,
    pub emissive_triangles: usize,
    pub global_ambient: bool,
    pub two_sided: bool,
    pub local_viewer: bool,
    pub phong_specular: bool,
    pub flat: bool,
    pub gouraud: bool,
    pub phong_shading: bool,
    /// Some object's material (front, or back with two-sided lighting) has a texture image.
    pub textures: bool,
    /// Some object's mesh has vertex colours that shading reads: lit through
    /// `GL_COLOR_MATERIAL`, or shown as they are with lighting off (OpenGL's current colour).
    pub vertex_colors: bool,
    /// `GL_SEPARATE_SPECULAR_COLOR` is set (it changes only specular surfaces that are textured
    /// or Gouraud-shaded).
    pub separate_specular: bool,
    pub object_count: usize,
    pub triangle_count: usize,
    pub vertex_count: usize,
}

impl SceneFeatures {
    /// Whether `object`'s vertex colours change how it looks in `scene`.
    pub fn reads_vertex_colors(scene: &Scene, object: &super::Object) -> bool {
        object.mesh.colors.is_some()
            && (scene.settings.color_material.is_some() || !scene.light_model.lighting)
    }

    pub fn of(scene: &Scene) -> Self {
        let lm = &scene.light_model;
        let lights: Vec<_> = scene.lights.iter().filter(|l| l.enabled).collect();
        let faces = |o: &super::Object| {
            let mut v = vec![o.material.front.clone()];
            if lm.two_sided {
                v.push(o.material.back.clone());
            }
            v
        };
        let any_light_specular = lights.iter().any(|l| l.specular != glam::Vec3::ZERO);
        let mut f = SceneFeatures {
            lighting: lm.lighting,
            light_count: lights.len(),
            directional_lights: lights.iter().filter(|l| l.is_directional()).count(),
            point_lights: lights
                .iter()
                .filter(|l| !l.is_directional() && !l.is_spot())
                .count(),
            spot_lights: lights.iter().filter(|l| l.is_spot()).count(),
            eye_space_lights: lights
                .iter()
                .filter(|l| l.space == super::LightSpace::Eye)
                .count(),
            attenuation: lights.iter().any(|l| l.is_attenuated()),
            light_ambient: lights.iter().any(|l| l.ambient != glam::Vec3::ZERO),
            specular: any_light_specular
                && scene
                    .objects
                    .iter()
                    .any(|o| faces(o).iter().any(|m| m.has_specular())),
            global_ambient: lm.ambient != glam::Vec3::ZERO,
            two_sided: lm.two_sided,
            local_viewer: lm.local_viewer,
            phong_specular: lm.specular_model == super::SpecularModel::Phong,
            textures: scene.objects.iter().any(|o| {
                faces(o)
                    .iter()
                    .any(|m| m.textures.as_ref().is_some_and(|t| t.has_images()))
            }),
            vertex_colors: scene
                .objects
                .iter()
                .any(|o| Self::reads_vertex_colors(scene, o)),
            separate_specular: lm.color_control == super::ColorControl::SeparateSpecularColor,
            object_count: scene.objects.len(),
            ..Default::default()
        };
        for o in &scene.objects {
            let tris = o.mesh.triangle_count();
            f.triangle_count += tris;
            f.vertex_count += o.mesh.positions.len();
            if faces(o).iter().any(|m| m.has_emission()) {
                f.emission = true;
                f.emissive_triangles += tris;
            }
            match o.shading.unwrap_or(scene.settings.shading) {
                Shading::Flat => f.flat = true,
                Shading::Gouraud => f.gouraud = true,
                Shading::Phong => f.phong_shading = true,
            }
        }
        f
    }
}
