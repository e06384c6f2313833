//! glTF light units and spot falloff against Blender: a Lambertian Cornell-like box with one
//! point, one spot and one sun light, exported by Blender's own glTF exporter and rendered by
//! Cycles (tests/data/blender-lambert/, made by its make.py; see its README). The path tracer on
//! the imported file must give Cycles' image mean within 2 % per channel and pass the suite's
//! per-pixel statistical test against Cycles' mean and per-sample variance.

mod blender_support;

use blender_support::{assert_matches_cycles, data, load_at_reference_size, mean, statistical};
use illum::scene::SpotFalloff;

const SPP: u32 = 128;

fn trace(scene: &illum::scene::Scene, seed: u64) -> illum::image::Rendered {
    blender_support::trace(scene, SPP, seed)
}

fn scene() -> illum::scene::Scene {
    load_at_reference_size(&data("blender-lambert"), "box.gltf")
}

#[test]
fn path_tracer_matches_cycles_on_blenders_gltf_export() {
    let scene = scene();
    // The exporter's inner = outer · (1 − blend) = 35° · 0.6.
    assert!(scene.lights.iter().any(|l| matches!(
        l.spot.falloff,
        SpotFalloff::Smooth { inner_deg } if (inner_deg - 21.0).abs() < 1e-3
    )));
    let rendered = trace(&scene, 1);
    assert_matches_cycles(&rendered, &data("blender-lambert"));
}

/// The test can fail: with the old units (÷ 683, π times too bright) or the old OpenGL
/// exponent standing in for glTF's spot falloff, the image is rejected.
#[test]
fn wrong_units_or_spot_falloff_are_rejected() {
    let dir = data("blender-lambert");
    let mut bright = scene();
    for l in &mut bright.lights {
        l.diffuse *= std::f32::consts::PI;
        l.specular *= std::f32::consts::PI;
    }
    let r = trace(&bright, 2);
    assert!(!statistical(&r, &dir).passed);
    // The previous importer's stand-in: cos^e with e = 13.8-ish chosen to agree at the mid
    // angle; e = ln(t_m²)/ln(cos θ_m) for inner 21°, outer 35°.
    let mut exponent = scene();
    for l in &mut exponent.lights {
        if let SpotFalloff::Smooth { inner_deg } = l.spot.falloff {
            let (i, o) = (
                inner_deg.to_radians() as f64,
                l.spot.cutoff_deg.to_radians() as f64,
            );
            let m = 0.5 * (i + o);
            let t = (m.cos() - o.cos()) / (i.cos() - o.cos());
            l.spot.exponent = ((t * t).ln() / m.cos().ln()) as f32;
            l.spot.falloff = SpotFalloff::Exponent;
        }
    }
    let r = trace(&exponent, 3);
    let outcome = statistical(&r, &dir);
    eprintln!("exponent stand-in: {outcome}, mean {}", mean(&r.color));
    assert!(!outcome.passed, "{outcome}");
}
