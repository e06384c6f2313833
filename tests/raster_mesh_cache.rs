//! One renderer uploading a sequence of related scenes (as `illum view` does every frame)
//! reuses each mesh's checks, vertex order and buffers: every frame must still equal, pixel
//! for pixel and in what it culls, a fresh renderer's upload of the same scene (which has
//! nothing cached), and the cache holds the last scene's meshes only.

mod common;

use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};
use illum::raster::{RasterOptions, Renderer};
use illum::scene::{Camera, FlatSource, Scene, Shading};

/// The lit sphere on a floor (a closed mesh that is culled and an open one that is not).
fn scene() -> Scene {
    let mut s = common::lit_sphere(48, Shading::Gouraud);
    let mut floor = s.objects[0].clone();
    floor.mesh = Arc::new(illum::scene::primitives::plane(4, 4, 4.0));
    floor.transform = Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0));
    s.objects.push(floor);
    s
}

fn orbit(s: &mut Scene, degrees: f32) {
    if let Camera::LookAt { eye, .. } = &mut s.camera {
        *eye = Mat3::from_rotation_y(degrees.to_radians()) * *eye;
    }
}

fn move_eye(s: &mut Scene, to: Vec3) {
    if let Camera::LookAt { eye, .. } = &mut s.camera {
        *eye = to;
    }
}

/// Draws `scene` with the long-lived `cached` renderer and with a fresh one; both must agree.
fn assert_as_fresh(cached: &mut Renderer, scene: &Scene, opts: &RasterOptions, step: &str) {
    let gpu = cached.upload(scene).expect("upload");
    let image = cached.render(&gpu).expect("render").rendered.color;
    let mut fresh = Renderer::new(opts).expect("renderer");
    let reference_gpu = fresh.upload(scene).expect("upload");
    let reference = fresh.render(&reference_gpu).expect("render").rendered.color;
    assert_eq!(gpu.hidden_faces(), reference_gpu.hidden_faces(), "{step}");
    assert_eq!(gpu.variant_names(), reference_gpu.variant_names(), "{step}");
    let differing = image
        .pixels
        .iter()
        .zip(&reference.pixels)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing, 0,
        "{step}: {differing} pixels differ from a fresh upload"
    );
}

#[test]
fn every_upload_of_a_changing_scene_equals_a_fresh_one() {
    let opts = common::options();
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let mut s = scene();
    assert_as_fresh(&mut r, &s, &opts, "first upload");
    assert_eq!(r.cached_meshes(), 2);
    orbit(&mut s, 30.0);
    assert_as_fresh(&mut r, &s, &opts, "orbit");
    s.objects[0].material.front.shininess = 100.0;
    s.lights[0].diffuse = Vec3::new(0.2, 0.9, 0.3);
    assert_as_fresh(&mut r, &s, &opts, "material and light");
    for (shading, flat) in [
        (Shading::Flat, FlatSource::LastVertex),
        (Shading::Flat, FlatSource::FaceNormal),
        (Shading::Phong, FlatSource::LastVertex),
    ] {
        s.settings.shading = shading;
        s.settings.flat_source = flat;
        assert_as_fresh(&mut r, &s, &opts, &format!("{shading:?} {flat:?}"));
    }
    // A mirroring transform hides the front faces instead; inside the sphere nothing is culled.
    s.objects[0].transform = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    assert_as_fresh(&mut r, &s, &opts, "mirrored");
    move_eye(&mut s, Vec3::new(0.0, 0.0, 0.5));
    assert_as_fresh(&mut r, &s, &opts, "eye inside the sphere");
    assert_eq!(r.cached_meshes(), 2);
}

#[test]
fn a_new_mesh_is_uploaded_and_the_old_one_forgotten() {
    let opts = common::options();
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let mut s = scene();
    assert_as_fresh(&mut r, &s, &opts, "first upload");
    // Another mesh (as a hot reload makes): drawn as itself, not as the cached sphere.
    s.objects[0].mesh = Arc::new(common::uv_sphere(6, 8, 1.2));
    assert_as_fresh(&mut r, &s, &opts, "new sphere");
    s.objects.truncate(1);
    assert_as_fresh(&mut r, &s, &opts, "floor removed");
    assert_eq!(r.cached_meshes(), 1);
}

/// A textured scene's texture is copied to the GPU once: a new camera or shininess binds it
/// again and still draws a fresh renderer's image; a scene without it drops it.
#[test]
fn textures_are_uploaded_once_per_scene() {
    let opts = common::options();
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/textured.toml");
    let mut s = illum::scene::load_scene(path).expect("scenes/textured.toml");
    (s.settings.width, s.settings.height) = (48, 32);
    let textures = |s: &Scene| {
        let images: Vec<_> = s
            .objects
            .iter()
            .filter_map(|o| o.material.front.textures.as_ref()?.diffuse.as_ref())
            .map(|t| (Arc::as_ptr(&t.image), t.sampler))
            .collect();
        // Distinct (image, sampler) pairs: what the renderer uploads.
        (0..images.len())
            .filter(|&i| !images[..i].contains(&images[i]))
            .count()
    };
    let count = textures(&s);
    assert!(count > 0, "textured.toml has textures");
    assert_as_fresh(&mut r, &s, &opts, "first upload");
    assert_eq!(r.cached_textures(), count);
    orbit(&mut s, 25.0);
    s.objects[0].material.front.shininess = 90.0;
    assert_as_fresh(&mut r, &s, &opts, "orbit and shininess");
    assert_eq!(r.cached_textures(), count);
    for o in &mut s.objects {
        o.material.front.textures = None;
    }
    assert_as_fresh(&mut r, &s, &opts, "textures removed");
    assert_eq!(r.cached_textures(), 0);
}

/// Texture coordinates are part of a mesh's cached buffers: changing a texture's matrix (its
/// rotation too) or adding and removing the opacity texture, whose coordinates the vertices
/// carry after the diffuse ones, must draw as a fresh upload does.
#[test]
fn texture_matrix_and_opacity_changes_upload_new_coordinates() {
    let opts = common::options();
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gl-textures/opacity_unit_decal/scene.toml");
    let mut s = illum::scene::load_scene(path).expect("scene");
    assert_as_fresh(&mut r, &s, &opts, "first upload");
    fn textures(s: &mut Scene) -> &mut illum::scene::texture::MaterialTextures {
        let t = s.objects[0].material.front.textures.as_mut();
        Arc::make_mut(t.expect("textured"))
    }
    let diffuse = textures(&mut s).diffuse.as_mut().expect("diffuse");
    diffuse.uv_rotation = 0.4;
    assert_as_fresh(&mut r, &s, &opts, "diffuse rotation");
    let opacity = textures(&mut s).opacity.as_mut().expect("opacity");
    opacity.uv_rotation = -0.3;
    assert_as_fresh(&mut r, &s, &opts, "opacity rotation");
    textures(&mut s).opacity.as_mut().expect("opacity").uv_scale = [2.0, 0.5];
    assert_as_fresh(&mut r, &s, &opts, "opacity scale");
    let kept = textures(&mut s).opacity.take();
    assert_as_fresh(&mut r, &s, &opts, "opacity removed");
    textures(&mut s).opacity = kept;
    assert_as_fresh(&mut r, &s, &opts, "opacity back");
}
