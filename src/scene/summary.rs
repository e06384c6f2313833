//! A plain-text description of a loaded scene, for `illum info SCENE`: camera, lights, light
//! model, objects and the [`SceneFeatures`](super::SceneFeatures) the renderers will use.

use std::fmt::Write;

use glam::Vec3;

use super::{Camera, LightSpace, Scene};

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
                " spot {} cutoff {}° exponent {}",
                rgb(l.spot.direction),
                l.spot.cutoff_deg,
                l.spot.exponent
            );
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
}
