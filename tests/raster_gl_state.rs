//! OpenGL state beyond the lighting equation against Mesa's real fixed-function GL (OSMesa,
//! tests/data/gl-state/, made by its make.py): spot cones on directional lights, face culling
//! (GL_BACK, GL_FRONT, GL_FRONT_AND_BACK; glFrontFace CW with two-sided lighting) and
//! GL_NORMALIZE off / GL_RESCALE_NORMAL, a cut-out of one side by its own material's alpha,
//! and GL_SEPARATE_SPECULAR_COLOR without a texture under Gouraud. The same tolerance as
//! tests/raster_gl_reference.rs: at least 99 % of pixels within 2/255 per channel and a FLIP
//! mean below 0.01.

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

/// Two-sided lighting with one side's diffuse alpha below `glAlphaFunc(GL_GEQUAL, 0.5)`'s
/// reference: OpenGL's lit alpha is the diffuse alpha of the material that lit the face
/// (§2.14.1), so that whole side is cut and the other side stays (Mesa's renders are byte for
/// byte its `cull_back` and `cull_front`). Without the cut-out neither matches.
#[test]
fn a_sides_own_alpha_cuts_that_side_as_opengl() {
    for name in ["back_alpha_cut", "front_alpha_cut"] {
        check(name);
        check_differs(name, |s| {
            for o in &mut s.objects {
                o.material.front.textures = None;
            }
        });
    }
}

/// The path tracer cuts the same side as the local model on those bowls (alone, so that the
/// floor behind them does not catch the rays that pass).
#[test]
fn the_path_tracer_cuts_the_same_side() {
    for name in ["back_alpha_cut", "front_alpha_cut"] {
        let mut scene = gl_reference::load_in(&root(), name);
        scene.objects.retain(|o| o.name == "bowl");
        scene.settings.background.w = 0.0;
        let Some(mut r) = common::renderer(&common::options()) else {
            return;
        };
        let gpu = r.upload(&scene).expect("upload");
        let local = r.render(&gpu).expect("render").rendered.color;
        // At the rim's ends the remaining wall is seen edge-on, thinner than a pixel: a few
        // pixels there have a sample or two of the tracer's hit it (6 in `back_alpha_cut`).
        common::holes::assert_same_holes(name, &scene, &local, 1, 8);
    }
}

/// `GL_SEPARATE_SPECULAR_COLOR` without a texture still matters under Gouraud shading: OpenGL
/// clamps the primary and secondary colours apart at each vertex, interpolates them apart and
/// adds them per fragment, which differs from interpolating their clamped sum wherever the
/// sum passes 1 (a sixth of this sphere's pixels by up to 52/255 in Mesa's two renders).
#[test]
fn separate_specular_colour_without_a_texture_matches_opengl_under_gouraud() {
    let name = "separate_specular_gouraud";
    check(name);
    check_differs(name, |s| {
        s.light_model.color_control = illum::scene::ColorControl::SingleColor;
    });
}

/// A closed mesh with holes shows its own inside through them: the faces it would hide are
/// drawn (with and without `cull_hidden_faces` the image is the same), and some of the inside
/// (the green back material) shows. The holes are vertex-colour alpha under colour material.
#[test]
fn hidden_faces_show_through_a_closed_meshs_holes() {
    use illum::raster::HiddenFaces;
    use illum::scene::texture::MaterialTextures;
    use illum::scene::{ColorMaterial, ColorMaterialFace, ColorMaterialMode};
    let mut scene = gl_reference::load("a_brass");
    scene.settings.width = 64;
    scene.settings.height = 64;
    scene.light_model.two_sided = true;
    scene.settings.color_material = Some(ColorMaterial {
        face: ColorMaterialFace::Front,
        mode: ColorMaterialMode::Diffuse,
    });
    let o = &mut scene.objects[0];
    o.material.back.diffuse = glam::Vec3::new(0.1, 0.6, 0.2);
    o.material.front.textures = Some(std::sync::Arc::new(MaterialTextures {
        alpha_cutoff: Some(0.5),
        ..MaterialTextures::default()
    }));
    let mesh = std::sync::Arc::make_mut(&mut o.mesh);
    let brass = o.material.front.diffuse;
    // Bands of alpha 0 and 1 around the sphere's vertical axis.
    mesh.colors = Some(
        mesh.positions
            .iter()
            .map(|p| {
                let open = (p.y * 4.0).rem_euclid(2.0) < 1.0;
                brass.extend(if open { 0.0 } else { 1.0 })
            })
            .collect(),
    );
    let Some(renders) = common::with_and_without_hidden_face_culling(&scene) else {
        return;
    };
    assert_eq!(renders[0].0, [HiddenFaces::None]);
    assert_eq!(renders[0].1.pixels, renders[1].1.pixels);
    let green = renders[0]
        .1
        .pixels
        .iter()
        .filter(|p| p.y > 2.0 * p.x && p.y > 0.05)
        .count();
    assert!(green > 100, "{green} pixels of the inside show");
}

/// The scene's culling composes with the culling of faces a closed mesh provably hides: a
/// closed sphere whose front faces the scene culls shows its inside (the hidden back faces),
/// the same with and without `cull_hidden_faces`, and under every mode and winding.
#[test]
fn scene_culling_composes_with_hidden_face_culling() {
    use illum::raster::HiddenFaces;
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
            let Some(renders) = common::with_and_without_hidden_face_culling(&scene) else {
                return;
            };
            assert_eq!(renders[0].0, [HiddenFaces::Back]);
            let images: Vec<_> = renders.into_iter().map(|(_, image)| image).collect();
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
