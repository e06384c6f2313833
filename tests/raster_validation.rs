//! Every path of the renderer runs clean under the Khronos validation layer: any message it
//! reports makes `Renderer::render` fail, so these renders prove there were none.

mod common;

use illum::raster::{self, RasterOptions};
use illum::scene::{FlatSource, Shading};

#[test]
fn all_modes_msaa_and_aovs_run_without_validation_messages() {
    let mut configs = vec![common::options()];
    configs.push(RasterOptions {
        aovs: true,
        clamp: false,
        ..common::options()
    });
    configs.push(RasterOptions {
        msaa: 4,
        ..common::options()
    });
    for opts in configs {
        let Some(mut r) = common::renderer(&opts) else {
            return;
        };
        if raster::validation_layer_installed() {
            assert!(r.validating(), "layer installed but not enabled");
        }
        let mut scene = common::gl_reference::load("i_two_side_on");
        scene.settings.width = 64;
        scene.settings.height = 64;
        for (shading, source) in [
            (Shading::Gouraud, FlatSource::LastVertex),
            (Shading::Phong, FlatSource::LastVertex),
            (Shading::Flat, FlatSource::FirstVertex),
            (Shading::Flat, FlatSource::FaceNormal),
        ] {
            scene.settings.shading = shading;
            scene.settings.flat_source = source;
            let gpu = r.upload(&scene).expect("upload");
            r.render(&gpu)
                .unwrap_or_else(|e| panic!("{shading:?} {opts:?}: {e}"));
        }
        // A different size rebuilds the target; lighting off picks the unlit pipeline.
        scene.settings.width = 40;
        scene.light_model.lighting = false;
        let gpu = r.upload(&scene).expect("upload");
        r.render(&gpu).expect("render after resize");
    }
}

#[test]
fn one_shot_render_api() {
    if common::renderer(&common::options()).is_none() {
        return;
    }
    let scene = common::lit_sphere(32, Shading::Gouraud);
    let out = raster::render(&scene, &common::options())
        .expect("render")
        .rendered;
    assert_eq!((out.color.width, out.color.height), (32, 32));
    assert!(out.layers.is_empty());
    // Row 0 is the top: the light is above, so the upper half is brighter.
    let rows = |r: std::ops::Range<u32>| -> f32 {
        r.flat_map(|y| (0..32).map(move |x| (x, y)))
            .map(|(x, y)| out.color.get(x, y).x)
            .sum()
    };
    assert!(rows(0..16) > rows(16..32));
}

/// No lights (an empty light buffer) and no objects are valid scenes too.
#[test]
fn empty_light_list_and_empty_scene() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let mut scene = common::lit_sphere(32, Shading::Phong);
    scene.lights.clear();
    let gpu = r.upload(&scene).expect("upload");
    let img = r.render(&gpu).expect("render").rendered.color;
    // Only global ambient (0.2) times the material's ambient remains.
    let a = scene.objects[0].material.front.ambient * 0.2;
    let centre = img.get(16, 16).truncate();
    assert!((centre - a).abs().max_element() < 1e-6, "{centre} vs {a}");
    scene.objects.clear();
    let gpu = r.upload(&scene).expect("upload");
    let img = r.render(&gpu).expect("render").rendered.color;
    assert!(img.pixels.iter().all(|p| *p == scene.settings.background));
}
