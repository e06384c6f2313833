//! OpenGL state beyond the lighting equation against Mesa's real fixed-function GL (OSMesa,
//! tests/data/gl-state/, made by its make.py): spot cones on directional lights, face culling
//! (GL_BACK, GL_FRONT, GL_FRONT_AND_BACK; glFrontFace CW with two-sided lighting) and
//! GL_NORMALIZE off / GL_RESCALE_NORMAL. The same tolerance as tests/raster_gl_reference.rs:
//! at least 99 % of pixels within 2/255 per channel and a FLIP mean below 0.01.

mod common;

use std::path::PathBuf;

use common::gl_reference;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/gl-state")
}

/// Renders case `name` and returns the fraction of pixels within 2/255 and the FLIP mean;
/// `edit` may change the scene first (to show that the state matters).
fn compare(name: &str, edit: impl Fn(&mut illum::scene::Scene)) -> Option<(f64, f32)> {
    let mut r = common::renderer(&common::options())?;
    let mut scene = gl_reference::load_in(&root(), name);
    edit(&mut scene);
    let gpu = r.upload(&scene).expect("upload");
    let ours = r.render(&gpu).expect("render").rendered.color;
    let reference = gl_reference::reference_image_in(&root(), name, "render_rgb16.png");
    common::save_png(&ours, &format!("gl-state-{name}-actual"));
    let within = common::fraction_within(&reference, &ours, 2.0 / 255.0 + 1e-6);
    let flip = common::flip_mean(&reference, &ours);
    eprintln!(
        "{name}: {:.4}% within 2/255, FLIP mean {flip:.5}",
        within * 100.0
    );
    Some((within, flip))
}

fn check(name: &str) {
    if let Some((within, flip)) = compare(name, |_| {}) {
        assert!(
            within >= 0.99,
            "{name}: only {:.3}% within 2/255",
            within * 100.0
        );
        assert!(flip < 0.01, "{name}: FLIP mean {flip}");
    }
}

/// Without the state the case is about, illum must not match (the case tests something).
fn check_differs(name: &str, edit: impl Fn(&mut illum::scene::Scene)) {
    if let Some((within, _)) = compare(name, edit) {
        assert!(
            within < 0.95,
            "{name} matches even without its state: {within}"
        );
    }
}

#[test]
fn directional_light_cones_match_opengl() {
    check("dir_cone");
    check_differs("dir_cone", |s| {
        for l in &mut s.lights {
            l.spot.cutoff_deg = 180.0;
        }
    });
}

#[test]
fn face_culling_matches_opengl() {
    for name in [
        "cull_back",
        "cull_front",
        "cull_front_and_back",
        "front_face_cw",
    ] {
        check(name);
        check_differs(name, |s| s.settings.cull_face = None);
    }
    // glFrontFace(GL_CW) also decides which material two-sided lighting uses.
    check_differs("front_face_cw", |s| {
        s.settings.front_face = illum::scene::FrontFace::Ccw;
        s.settings.cull_face = Some(illum::scene::CullFace::Front);
    });
}

#[test]
fn unnormalised_and_rescaled_normals_match_opengl() {
    check("normalize_off");
    check("rescale_normal");
    check_differs("normalize_off", |s| s.settings.normalize = true);
    check_differs("rescale_normal", |s| s.settings.rescale_normal = false);
}

/// The scene's culling composes with the culling of faces a closed mesh provably hides: a
/// closed sphere whose front faces the scene culls shows its inside (the hidden back faces),
/// the same with and without `cull_hidden_faces`, and under every mode and winding.
#[test]
fn scene_culling_composes_with_hidden_face_culling() {
    use illum::raster::{HiddenFaces, RasterOptions};
    use illum::scene::{CullFace, FrontFace, Shading};
    // The brass sphere of tests/data/gl, closed, 64 pixels square.
    let mut scene = gl_reference::load("a_brass");
    scene.settings.width = 64;
    scene.settings.height = 64;
    scene.settings.shading = Shading::Gouraud;
    scene.light_model.two_sided = true;
    scene.objects[0].material.back.diffuse = glam::Vec3::new(0.1, 0.6, 0.2);
    for cull in [
        None,
        Some(CullFace::Back),
        Some(CullFace::Front),
        Some(CullFace::FrontAndBack),
    ] {
        for front in [FrontFace::Ccw, FrontFace::Cw] {
            scene.settings.cull_face = cull;
            scene.settings.front_face = front;
            let mut images = Vec::new();
            for hidden in [true, false] {
                let opts = RasterOptions {
                    cull_hidden_faces: hidden,
                    ..common::options()
                };
                let Some(mut r) = common::renderer(&opts) else {
                    return;
                };
                let gpu = r.upload(&scene).expect("upload");
                if hidden {
                    assert_eq!(gpu.hidden_faces(), [HiddenFaces::Back]);
                }
                images.push(r.render(&gpu).expect("render").rendered.color);
            }
            assert_eq!(images[0].pixels, images[1].pixels, "{cull:?} {front:?}");
            // Which side shows: the outside (brass front) unless the visible winding is culled.
            let centre = images[0].get(32, 32);
            let outside_culled = matches!(
                (cull, front),
                (Some(CullFace::Front), FrontFace::Ccw)
                    | (Some(CullFace::Back), FrontFace::Cw)
                    | (Some(CullFace::FrontAndBack), _)
            );
            let background = scene.settings.background;
            if cull == Some(CullFace::FrontAndBack) {
                assert_eq!(centre, background);
            } else {
                assert_ne!(centre, background, "{cull:?} {front:?}");
                // The inside is seen: green back material only where the front face is CCW.
                let green = centre.y > centre.x;
                assert_eq!(
                    green,
                    outside_culled && front == FrontFace::Ccw,
                    "{cull:?} {front:?}: {centre}"
                );
            }
        }
    }
}
