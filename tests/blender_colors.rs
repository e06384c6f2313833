//! glTF `COLOR_0` (vertex colours) in the path tracer against Blender: a floor whose five
//! vertices carry distinct float colours and a cube whose eight corners carry distinct byte
//! colours (Blender's FLOAT_COLOR and BYTE_COLOR attributes, a Color Attribute node as the Base
//! Color), a white wall, one point light and one sun, exported by Blender's own glTF exporter
//! (which writes `COLOR_0` as linear float VEC3) and rendered by Cycles with blender-lambert's
//! settings (tests/data/blender-colors/, made by its make.py; see its README). The path tracer on
//! the imported file must give Cycles' image mean within 2 % per channel and pass the suite's
//! per-pixel statistical test.

mod blender_support;

use std::sync::Arc;

use blender_support::{
    assert_matches_cycles, cycles_mean, data, load_at_reference_size, mean, statistical, trace,
};
use glam::{Vec3, Vec4};
use illum::image::srgb_eotf;
use illum::scene::Scene;

/// As blender_textured.rs: the same scene layout, lights and Cycles settings.
const SPP: u32 = 256;

fn scene() -> Scene {
    load_at_reference_size(&data("blender-colors"), "colors.gltf")
}

/// Changes every mesh's vertex colours with `f` (`None`: the mesh has none).
fn edit_colors(scene: &mut Scene, f: impl Fn(&mut Option<Vec<Vec4>>)) {
    for object in &mut scene.objects {
        f(&mut Arc::make_mut(&mut object.mesh).colors);
    }
}

#[test]
fn path_tracer_matches_cycles_on_a_vertex_coloured_blender_export() {
    let dir = data("blender-colors");
    let scene = scene();
    let coloured = scene
        .objects
        .iter()
        .filter(|o| o.mesh.colors.is_some())
        .count();
    assert_eq!(
        coloured, 2,
        "the floor's and the cube's COLOR_0 were not both imported"
    );
    assert!(scene.settings.color_material.is_some());
    let rendered = trace(&scene, SPP, 1);
    assert_matches_cycles(&rendered, &dir);
}

/// The test can fail: without the colours (the base colour factor, white, alone) the mean is
/// far off; with the linear `COLOR_0` decoded once more as if it were sRGB-encoded (the mistake
/// a byte colour attribute invites) the image is darker and the per-pixel test rejects it.
#[test]
fn dropped_or_wrongly_decoded_colours_are_rejected() {
    let dir = data("blender-colors");
    let mut uncoloured = scene();
    edit_colors(&mut uncoloured, |c| *c = None);
    let r = trace(&uncoloured, SPP, 2);
    let ratio = mean(&r.color) / cycles_mean(&dir);
    eprintln!("uncoloured: mean ratio {ratio}");
    assert!((ratio - Vec3::ONE).abs().max_element() > 0.1, "{ratio}");
    assert!(!statistical(&r, &dir).passed);

    let mut decoded = scene();
    edit_colors(&mut decoded, |c| {
        for v in c.iter_mut().flatten() {
            *v = Vec3::from_array(v.truncate().to_array().map(srgb_eotf)).extend(v.w);
        }
    });
    let r = trace(&decoded, SPP, 3);
    let ratio = mean(&r.color) / cycles_mean(&dir);
    let outcome = statistical(&r, &dir);
    eprintln!("decoded as sRGB: mean ratio {ratio}, {outcome}");
    assert!(!outcome.passed, "{outcome}");
}
