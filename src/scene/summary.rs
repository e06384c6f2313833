//! A plain-text description of a loaded scene, for `illum info SCENE`: camera, lights, light
//! model, objects and the [`SceneFeatures`](super::SceneFeatures) the renderers will use, and
//! the materials whose `K_d + K_s` exceeds 1 ([`energy_notes`]).

use std::fmt::Write;

use glam::Vec3;
use serde::Serialize;

use super::{Camera, LightSpace, Material, Scene};

/// A material that reflects more than it receives (`K_d + K_s > 1` in some channel): the local
/// model renders it as OpenGL does, the path tracer scales it by `scale` to conserve energy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyNote {
    /// The object's name.
    pub object: String,
    /// `"front"` or `"back"` (the back material counts only with two-sided lighting).
    pub side: &'static str,
    /// The largest channel of `K_d + K_s`.
    pub sum: f32,
    /// What the path tracer multiplies `K_d` and `K_s` by: `1 / sum`.
    pub scale: f32,
}

impl EnergyNote {
    /// The note for one face's material, if it needs one.
    pub fn of(object: &str, side: &'static str, m: &Material) -> Option<Self> {
        // A metal/roughness material is traced with glTF's BSDF, never scaled.
        if m.metal_roughness.is_some() {
            return None;
        }
        m.energy_scale().map(|scale| Self {
            object: object.to_string(),
            side,
            sum: 1.0 / scale,
            scale,
        })
    }
}

impl std::fmt::Display for EnergyNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "object '{}' {} material: K_d + K_s = {:.4} exceeds 1; the path tracer scales it by \
             {:.4} to conserve energy",
            self.object, self.side, self.sum, self.scale
        )
    }
}

/// Every material of the scene that the path tracer scales down, in object order.
pub fn energy_notes(scene: &Scene) -> Vec<EnergyNote> {
    let two_sided = scene.light_model.two_sided;
    scene
        .objects
        .iter()
        .flat_map(|o| {
            let front = EnergyNote::of(&o.name, "front", &o.material.front);
            let back = two_sided
                .then(|| EnergyNote::of(&o.name, "back", &o.material.back))
                .flatten();
            front.into_iter().chain(back)
        })
        .collect()
}

fn rgb(v: Vec3) -> String {
    format!("({}, {}, {})", v.x, v.y, v.z)
}

/// The scene described line by line.
pub fn summary(scene: &Scene) -> String {
    let mut out = String::new();
    let s = &scene.settings;
    // Writing into a String cannot fail.
    let _ = writeln!(
        out,
        "scene `{}`: {}x{} pixels",
        scene.name, s.width, s.height
    );
    match &scene.camera {
        Camera::LookAt {
            eye,
            target,
            up,
            fovy_deg,
            near,
            far,
        } => {
            let _ = writeln!(
                out,
                "camera: eye {} target {} up {} fovy {fovy_deg}° near {near} far {far}",
                rgb(*eye),
                rgb(*target),
                rgb(*up)
            );
        }
        Camera::Matrices { .. } => {
            let _ = writeln!(
                out,
                "camera: explicit view and projection matrices, eye at {}",
                rgb(scene.camera.eye())
            );
        }
    }
    let lm = &scene.light_model;
    let _ = writeln!(
        out,
        "light model: ambient {} local viewer {} two-sided {} specular {:?} lighting {}",
        rgb(lm.ambient),
        lm.local_viewer,
        lm.two_sided,
        lm.specular_model,
        if lm.lighting { "on" } else { "off" }
    );
    let _ = writeln!(out, "lights: {}", scene.lights.len());
    for (i, l) in scene.lights.iter().enumerate() {
        let kind = if l.is_directional() {
            "directional"
        } else if l.is_spot() {
            "spot"
        } else {
            "point"
        };
        let space = match l.space {
            LightSpace::World => "world",
            LightSpace::Eye => "eye",
        };
        let name = l
            .name
            .as_deref()
            .map(|n| format!(" `{n}`"))
            .unwrap_or_default();
        let _ = write!(
            out,
            "  [{i}]{name} {kind} ({space} space) at {:?} ambient {} diffuse {} specular {}",
            l.position.to_array(),
            rgb(l.ambient),
            rgb(l.diffuse),
            rgb(l.specular)
        );
        if l.is_attenuated() {
            let a = l.attenuation;
            let _ = write!(
                out,
                " attenuation ({}, {}, {})",
                a.constant, a.linear, a.quadratic
            );
        }
        if l.is_spot() {
            let _ = write!(
                out,
                " spot {} cutoff {}°",
                rgb(l.spot.direction),
                l.spot.cutoff_deg
            );
            let _ = match l.spot.falloff {
                super::SpotFalloff::Exponent => write!(out, " exponent {}", l.spot.exponent),
                super::SpotFalloff::Smooth { inner_deg } => {
                    write!(out, " glTF falloff from {inner_deg}°")
                }
            };
        }
        if !l.enabled {
            let _ = write!(out, " (disabled)");
        }
        out.push('\n');
    }
    let _ = writeln!(out, "objects: {}", scene.objects.len());
    for (i, o) in scene.objects.iter().enumerate() {
        let m = &o.material.front;
        let _ = writeln!(
            out,
            "  [{i}] `{}`: {} triangles, {} vertices; Ka {} Kd {} Ks {} n {}{}{}",
            o.name,
            o.mesh.triangle_count(),
            o.mesh.positions.len(),
            rgb(m.ambient),
            rgb(m.diffuse),
            rgb(m.specular),
            m.shininess,
            if m.has_emission() {
                format!(" emission {}", rgb(m.emission))
            } else {
                String::new()
            },
            o.shading
                .map(|s| format!(" shading {s:?}"))
                .unwrap_or_default(),
        );
    }
    let notes = energy_notes(scene);
    if !notes.is_empty() {
        let _ = writeln!(out, "energy: {} materials with K_d + K_s > 1", notes.len());
        for n in &notes {
            let _ = writeln!(out, "  {n}");
        }
    }
    let f = scene.features();
    let _ = writeln!(
        out,
        "features: {} lights ({} directional, {} point, {} spot, {} in eye space), {} triangles, {} vertices",
        f.light_count,
        f.directional_lights,
        f.point_lights,
        f.spot_lights,
        f.eye_space_lights,
        f.triangle_count,
        f.vertex_count
    );
    let flags = [
        ("attenuation", f.attenuation),
        ("light-ambient", f.light_ambient),
        ("specular", f.specular),
        ("emission", f.emission),
        ("global-ambient", f.global_ambient),
        ("two-sided", f.two_sided),
        ("local-viewer", f.local_viewer),
        ("phong-specular", f.phong_specular),
        ("flat", f.flat),
        ("gouraud", f.gouraud),
        ("phong-shading", f.phong_shading),
    ];
    let on: Vec<&str> = flags.iter().filter(|(_, b)| *b).map(|(n, _)| *n).collect();
    let _ = writeln!(
        out,
        "uses: {}",
        if on.is_empty() {
            "-".into()
        } else {
            on.join(", ")
        }
    );
    let _ = writeln!(
        out,
        "path tracer: {} spp, max depth {}, seed {}",
        s.samples_per_pixel, s.max_depth, s.seed
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scene_summary() {
        let text = summary(&crate::scene::default_scene());
        assert!(
            text.starts_with("scene `default`: 512x512 pixels"),
            "{text}"
        );
        assert!(
            text.contains("lights: 1\n  [0] point (world space) at [-5.0, 5.0, 10.0, 1.0]"),
            "{text}"
        );
        // Three 32x64 UV spheres: 2 · 64 · 31 triangles each.
        assert!(
            text.contains(&format!("{} triangles, ", 3 * 2 * 64 * 31)),
            "{text}"
        );
        assert!(
            text.contains("`brass`: 3968 triangles, 2145 vertices"),
            "{text}"
        );
        assert!(
            text.contains("uses: specular, global-ambient, gouraud"),
            "{text}"
        );
    }

    #[test]
    fn materials_above_one_are_noted_with_their_sum_and_scale() {
        let mut scene = crate::scene::default_scene();
        // Brass: K_d + K_s = 0.780392 + 0.992157 in red.
        let notes = energy_notes(&scene);
        let brass: Vec<_> = notes.iter().filter(|n| n.object == "brass").collect();
        assert_eq!(brass.len(), 1, "{notes:?}");
        let sum = 0.780_392_f32 + 0.992_157;
        assert!((brass[0].sum - sum).abs() < 1e-5, "{notes:?}");
        assert!((brass[0].scale - 1.0 / sum).abs() < 1e-5, "{notes:?}");
        assert_eq!(brass[0].side, "front");
        let text = summary(&scene);
        assert!(
            text.contains("object 'brass' front material: K_d + K_s = 1.7725 exceeds 1"),
            "{text}"
        );
        // A material at exactly 1 reflects what it receives: no note.
        for o in &mut scene.objects {
            o.material.front.diffuse = Vec3::splat(0.5);
            o.material.front.specular = Vec3::splat(0.5);
        }
        assert!(energy_notes(&scene).is_empty());
        assert!(!summary(&scene).contains("energy:"));
    }
}
