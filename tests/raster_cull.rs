//! Culling the faces a closed mesh hides (`RasterOptions::cull_hidden_faces`, on by default)
//! only skips work: every OpenGL reference scene, and a mirrored sphere (whose hidden faces are
//! the front ones), render the same with and without it; the references' spheres really are
//! culled, their open bowl and floor are not.

mod common;

use common::gl_reference::{self, SCENES};
use glam::{Mat4, Vec3};
use illum::image::Image;
use illum::raster::{HiddenFaces, RasterOptions};
use illum::scene::{Scene, Shading};

/// Renders `scene` with culling on and off; returns both images and what was culled.
fn both(scene: &Scene) -> Option<(Image, Image, Vec<HiddenFaces>)> {
    let mut images = Vec::new();
    let mut hidden = Vec::new();
    for cull in [true, false] {
        let opts = RasterOptions {
            cull_hidden_faces: cull,
            ..common::options()
        };
        let mut r = common::renderer(&opts)?;
        let gpu = r.upload(scene).expect("upload");
        if cull {
            hidden = gpu.hidden_faces();
        } else {
            assert!(gpu.hidden_faces().iter().all(|h| *h == HiddenFaces::None));
        }
        images.push(r.render(&gpu).expect("render").rendered.color);
    }
    let unculled = images.pop().expect("two renders");
    Some((images.pop().expect("two renders"), unculled, hidden))
}

fn assert_same(name: &str, culled: &Image, unculled: &Image) {
    let differing = culled
        .pixels
        .iter()
        .zip(&unculled.pixels)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing, 0,
        "{name}: {differing} pixels change with culling"
    );
}

#[test]
fn culling_leaves_the_opengl_references_unchanged() {
    for name in SCENES {
        let scene = gl_reference::load(name);
        let Some((culled, unculled, hidden)) = both(&scene) else {
            return;
        };
        eprintln!("{name}: {hidden:?}");
        assert_same(name, &culled, &unculled);
        if name == "i_two_side_on" {
            // The open bowl shows its inside.
            assert!(
                hidden.iter().all(|h| *h == HiddenFaces::None),
                "{name}: {hidden:?}"
            );
        } else {
            // The spheres are closed (a floor plane, where there is one, is not).
            assert!(hidden.contains(&HiddenFaces::Back), "{name}: {hidden:?}");
        }
    }
}

#[test]
fn a_mirrored_sphere_culls_its_front_faces_and_looks_the_same() {
    for shading in [Shading::Gouraud, Shading::Phong] {
        let mut scene = common::lit_sphere(96, shading);
        let mesh = illum::scene::primitives::uv_sphere(16, 32, 1.0);
        scene.objects[0].mesh = std::sync::Arc::new(mesh);
        scene.objects[0].transform = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let Some((culled, unculled, hidden)) = both(&scene) else {
            return;
        };
        assert_eq!(hidden, vec![HiddenFaces::Front]);
        assert_same("mirrored sphere", &culled, &unculled);
    }
}
