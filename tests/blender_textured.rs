//! glTF textures in the path tracer against Blender: a checkerboard floor and cube (glTF
//! `baseColorTexture`, a NEAREST_MIPMAP_NEAREST sampler from Blender's "Closest" image node),
//! a white wall, one point light and one sun, exported by Blender's own glTF exporter and
//! rendered by Cycles with blender-lambert's settings (tests/data/blender-textured/, made by its
//! make.py; see its README). The path tracer on the imported file must give Cycles' image mean
//! within 2 % per channel and pass the suite's per-pixel statistical test.

mod blender_support;

use std::sync::Arc;

use blender_support::{
    assert_matches_cycles, cycles_mean, data, load_at_reference_size, mean, statistical, trace,
};
use glam::Vec3;
use illum::scene::Scene;
use illum::scene::texture::{MaterialTextures, MinFilter};

/// At 64 spp 20 of the 4096 pixels are rejected, at 128 three to six (of the ten the test
/// allows): pixels lit mostly by rare indirect paths (the wall's dark corners, the cube's shadow)
/// have a variance estimate from too few of them. At 1024 spp no pixel is more than 2.4 standard
/// errors from Cycles, so it is noise, not a difference; 256 spp rejects 0 or 1 in about 2 s.
const SPP: u32 = 256;

fn scene() -> Scene {
    load_at_reference_size(&data("blender-textured"), "textured.gltf")
}

/// Changes every diffuse texture of the scene with `f`.
fn edit_textures(scene: &mut Scene, f: impl Fn(&mut MaterialTextures)) {
    for object in &mut scene.objects {
        for material in [&mut object.material.front, &mut object.material.back] {
            if let Some(textures) = &mut material.textures {
                f(Arc::make_mut(textures));
            }
        }
    }
}

#[test]
fn path_tracer_matches_cycles_on_a_textured_blender_export() {
    let dir = data("blender-textured");
    let scene = scene();
    let samplers: Vec<MinFilter> = scene
        .objects
        .iter()
        .filter_map(|o| o.material.front.textures.as_ref()?.diffuse.as_ref())
        .map(|t| t.sampler.min_filter)
        .collect();
    assert!(!samplers.is_empty(), "the checkerboard was not imported");
    assert!(
        samplers
            .iter()
            .all(|&f| f == MinFilter::NearestMipmapNearest),
        "{samplers:?}"
    );
    let rendered = trace(&scene, SPP, 1);
    assert_matches_cycles(&rendered, &dir);
}

/// The test can fail: without the texture (the base colour factor, white, alone) the mean is
/// off; with the texture upside down (v → 1 − v: the 8 × 8 board's squares swap colours) the
/// mean is nearly right and the per-pixel test rejects it.
#[test]
fn a_dropped_or_flipped_texture_is_rejected() {
    let dir = data("blender-textured");
    let mut untextured = scene();
    edit_textures(&mut untextured, |t| t.diffuse = None);
    let r = trace(&untextured, SPP, 2);
    let ratio = mean(&r.color) / cycles_mean(&dir);
    eprintln!("untextured: mean ratio {ratio}");
    assert!((ratio - Vec3::ONE).abs().max_element() > 0.1, "{ratio}");
    assert!(!statistical(&r, &dir).passed);

    let mut flipped = scene();
    edit_textures(&mut flipped, |t| {
        if let Some(d) = &mut t.diffuse {
            d.uv_scale[1] = -d.uv_scale[1];
            d.uv_offset[1] = 1.0 - d.uv_offset[1];
        }
    });
    let r = trace(&flipped, SPP, 3);
    let ratio = mean(&r.color) / cycles_mean(&dir);
    let outcome = statistical(&r, &dir);
    eprintln!("flipped: mean ratio {ratio}, {outcome}");
    assert!(!outcome.passed, "{outcome}");
}
