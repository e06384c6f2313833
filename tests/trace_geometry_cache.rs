//! `trace::render_cached`: the triangles and BVH of the last render are reused for a scene with
//! the same meshes and transforms (a camera, light, material or shading change) and built again
//! when a transform or a mesh changes; the materials over them (textures, texture coordinates,
//! BSDFs) are reused while the materials stay (a camera or light change, another image size)
//! and made again over the kept BVH when one changes; either way the image is bit for bit the
//! one a fresh `trace::render` makes of the same scene. And a cancelled render asked for no
//! image returns none.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Rendered;
use illum::scene::{Camera, Scene, Shading, default_scene, load_scene};
use illum::trace::{GeometryCache, StopReason, TraceError, TraceOptions, render, render_cached};

fn small_default_scene() -> Scene {
    let mut scene = default_scene();
    scene.settings.width = 48;
    scene.settings.height = 36;
    scene
}

fn opts(scene: &Scene) -> TraceOptions {
    TraceOptions {
        spp: 4,
        threads: Some(2),
        ..TraceOptions::from_scene(scene)
    }
}

/// Every channel of the colour and of each layer, as bits.
fn bits(r: &Rendered) -> Vec<u32> {
    let mut out: Vec<u32> = r
        .color
        .pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect();
    for layer in &r.layers {
        out.extend(layer.data.iter().map(|x| x.to_bits()));
    }
    out
}

/// Renders `scene` through `cache` and fresh; asserts the images are the same bits and returns
/// the cache's BVH count after it, and the image.
fn cached_equals_fresh(scene: &Scene, cache: &mut GeometryCache, what: &str) -> (u64, Rendered) {
    let cached = render_cached(scene, &opts(scene), cache).expect("cached render");
    let fresh = render(scene, &opts(scene)).expect("fresh render");
    assert_eq!(cached.rendered.layers.len(), fresh.rendered.layers.len());
    assert!(
        bits(&cached.rendered) == bits(&fresh.rendered),
        "{what}: the render over the kept geometry differs from a fresh one"
    );
    (cache.bvh_builds(), cached.rendered)
}

#[test]
fn kept_geometry_renders_as_fresh_and_is_rebuilt_only_when_triangles_move() {
    let scene = small_default_scene();
    let mut cache = GeometryCache::default();
    let (builds, first) = cached_equals_fresh(&scene, &mut cache, "first render");
    assert_eq!(builds, 1);

    // Camera (the viewer edits a copy of its scene: the meshes are the same `Arc`s).
    let mut edited = scene.clone();
    edited.camera = Camera::LookAt {
        eye: Vec3::new(3.0, 2.5, 4.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 45.0,
        near: 0.1,
        far: 100.0,
    };
    let (builds, orbited) = cached_equals_fresh(&edited, &mut cache, "camera");
    assert_eq!(builds, 1, "a camera change built the BVH again");
    assert_eq!(
        cache.material_builds(),
        1,
        "a camera change made the materials again"
    );
    assert!(
        bits(&orbited) != bits(&first),
        "the camera change showed nothing"
    );

    // Material and light.
    for o in &mut edited.objects {
        o.material.front.shininess = 120.0;
        o.material.back.shininess = 120.0;
        o.material.front.diffuse *= 0.5;
    }
    edited.lights[0].position += Vec4::new(1.0, 0.5, 0.0, 0.0);
    let (builds, edited_image) = cached_equals_fresh(&edited, &mut cache, "material and light");
    assert_eq!(builds, 1, "a material or light change built the BVH again");
    assert_eq!(cache.material_builds(), 2);
    assert!(bits(&edited_image) != bits(&orbited));

    // Shading: other normals over the same BVH.
    edited.settings.shading = if scene.settings.shading == Shading::Flat {
        Shading::Phong
    } else {
        Shading::Flat
    };
    for o in &mut edited.objects {
        o.shading = None;
    }
    let (builds, reshaded) = cached_equals_fresh(&edited, &mut cache, "shading");
    assert_eq!(builds, 1, "a shading change built the BVH again");
    // Other normals: other texture-coordinate footprints, so the materials are made again.
    assert_eq!(cache.material_builds(), 3);
    assert!(
        bits(&reshaded) != bits(&edited_image),
        "shading changed nothing"
    );

    // A transform: the triangles moved, so the BVH is built again.
    edited.objects[0].transform =
        Mat4::from_translation(Vec3::new(0.3, 0.0, 0.0)) * edited.objects[0].transform;
    let (builds, _) = cached_equals_fresh(&edited, &mut cache, "transform");
    assert_eq!(builds, 2, "a moved object kept the old BVH");

    // Another mesh with the same triangles is another mesh (meshes are told apart by identity).
    edited.objects[0].mesh = Arc::new((*edited.objects[0].mesh).clone());
    let (builds, _) = cached_equals_fresh(&edited, &mut cache, "new mesh");
    assert_eq!(builds, 3);
}

/// A textured scene: its textures and texture coordinates are kept over a camera change, a
/// light change and a smaller image (the viewer's preview), and made again over the same BVH
/// when a material changes; every image as a fresh render's.
#[test]
fn kept_materials_and_textures_render_as_fresh() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/textured.toml");
    let mut scene = load_scene(path).expect("the textured scene loads");
    scene.settings.width = 40;
    scene.settings.height = 30;
    let mut cache = GeometryCache::default();
    let (_, first) = cached_equals_fresh(&scene, &mut cache, "textured");
    assert_eq!(cache.material_builds(), 1);

    let mut edited = scene.clone();
    edited.camera = Camera::LookAt {
        eye: Vec3::new(2.0, 3.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 50.0,
        near: 0.1,
        far: 100.0,
    };
    edited.lights[0].diffuse *= 0.5;
    let (_, moved) = cached_equals_fresh(&edited, &mut cache, "textured, camera and light");
    assert!(bits(&moved) != bits(&first));
    edited.settings.width = 10;
    edited.settings.height = 8;
    cached_equals_fresh(&edited, &mut cache, "textured, smaller");
    assert_eq!(
        cache.material_builds(),
        1,
        "a camera, light or size change made the materials again"
    );

    // Another shininess, the same textures (the `Arc`s of the edited copy).
    edited.objects[1].material.front.shininess = 90.0;
    let (builds, _) = cached_equals_fresh(&edited, &mut cache, "textured, material");
    assert_eq!((builds, cache.material_builds()), (1, 2));
    // A texture that is another `Arc` (with the same texels) is another texture.
    let textures = edited.objects[1].material.front.textures.clone().unwrap();
    edited.objects[1].material.front.textures = Some(Arc::new((*textures).clone()));
    cached_equals_fresh(&edited, &mut cache, "textured, new texture");
    assert_eq!((cache.bvh_builds(), cache.material_builds()), (1, 3));
}

#[test]
fn a_cancelled_render_asked_for_no_image_returns_none() {
    let scene = small_default_scene();
    let cancel = Arc::new(AtomicBool::new(true));
    let base = TraceOptions {
        cancel: Some(cancel),
        ..opts(&scene)
    };
    // The default: the image so far (none of it traced here).
    let out = render(&scene, &base).expect("a cancelled render still returns");
    assert_eq!(out.stats.stop, StopReason::Cancelled);
    assert_eq!(out.rendered.color.width, 48);
    let none = TraceOptions {
        image_if_cancelled: false,
        ..base
    };
    match render_cached(&scene, &none, &mut GeometryCache::default()) {
        Err(TraceError::Cancelled) => {}
        other => panic!("expected no image, got {:?}", other.map(|o| o.stats.stop)),
    }
}
