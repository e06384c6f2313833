//! Clusters the rasteriser would cull whole are left out before it sees them
//! (`RasterOptions::cull_clusters`, on by default): the draws skip them, the compute lighting
//! pass skips the vertices only they use, and the image is the same to the bit as with every
//! triangle given to the rasteriser, whatever culls them (a closed mesh's hidden faces, a
//! mirroring transform, the scene's `GL_CULL_FACE`), under either projection, MSAA, and
//! per-pixel lighting with light lists per cluster.

mod common;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::raster::{GpuScene, RasterOptions};
use illum::scene::{Camera, CullFace, Light, Scene, Shading};

/// A closed sphere fine enough that its clusters' faces fit narrow cones.
fn sphere_scene(shading: Shading) -> Scene {
    let mut scene = common::lit_sphere(256, shading);
    scene.objects[0].mesh = std::sync::Arc::new(illum::scene::primitives::uv_sphere(96, 192, 1.0));
    scene
}

/// Renders `scene` with `cull_clusters` on and off: both images, and the on upload's draws
/// (indices drawn of the object's) and compute-lit workgroups.
struct Both {
    culled: Image,
    every: Image,
    drawn_indices: u32,
    all_indices: u32,
    lit_groups: Option<u32>,
}

fn both(scene: &Scene, opts: RasterOptions) -> Option<Both> {
    let mut images = Vec::new();
    let mut counts = (0, 0, None);
    for cull_clusters in [true, false] {
        let opts = RasterOptions {
            cull_clusters,
            ..opts.clone()
        };
        let mut r = common::renderer(&opts)?;
        let gpu = r.upload(scene).expect("upload");
        if cull_clusters {
            counts = drawn(&gpu);
        } else {
            let (drawn, all, groups) = drawn(&gpu);
            assert_eq!(drawn, all, "every index drawn without cull_clusters");
            assert!(groups.is_none(), "every vertex lit without cull_clusters");
        }
        images.push(r.render(&gpu).expect("render").rendered.color);
    }
    let every = images.pop()?;
    Some(Both {
        culled: images.pop()?,
        every,
        drawn_indices: counts.0,
        all_indices: counts.1,
        lit_groups: counts.2,
    })
}

/// Object 0's indices drawn, its index count, and its compute-lit workgroups when the pass
/// lights only some.
fn drawn(gpu: &GpuScene) -> (u32, u32, Option<u32>) {
    let draws = gpu.light_draws().remove(0);
    let mut end = 0;
    for d in &draws {
        assert!(d.first_index >= end, "draws in order, apart: {draws:?}");
        end = d.first_index + d.index_count;
    }
    let groups = gpu.compute_lit_groups().remove(0);
    (
        draws.iter().map(|d| d.index_count).sum(),
        gpu.index_counts()[0],
        groups.map(|g| g.iter().map(|(_, n)| n).sum()),
    )
}

fn assert_unchanged(name: &str, b: &Both) {
    let changed = b
        .culled
        .pixels
        .iter()
        .zip(&b.every.pixels)
        .filter(|(x, y)| x != y)
        .count();
    if changed > 0 {
        common::save_png(&b.culled, &format!("culled_clusters_{name}_on"));
        common::save_png(&b.every, &format!("culled_clusters_{name}_off"));
    }
    assert_eq!(changed, 0, "{name}: pixels that change with cull_clusters");
    // At most a few tenths are left out here: the UV sphere's clusters span up to tens of
    // degrees of normals, and the margin is wide at this image size.
    assert!(
        b.drawn_indices < b.all_indices / 10 * 9,
        "{name}: {} of {} indices drawn",
        b.drawn_indices,
        b.all_indices
    );
}

#[test]
fn gouraud_lit_in_the_compute_pass_skips_the_far_side_and_its_vertices() {
    let scene = sphere_scene(Shading::Gouraud);
    let opts = RasterOptions {
        compute_lighting: Some(true),
        ..common::options()
    };
    let Some(b) = both(&scene, opts) else { return };
    assert_unchanged("gouraud", &b);
    let vertices = scene.objects[0].mesh.positions.len() as u32;
    let groups = b
        .lit_groups
        .expect("the pass lights only the drawn clusters' vertices");
    assert!(
        groups < vertices.div_ceil(64) / 10 * 9,
        "{groups} workgroups of {vertices} vertices"
    );
}

#[test]
fn phong_with_light_lists_and_msaa_leave_out_the_same_clusters() {
    let mut scene = sphere_scene(Shading::Phong);
    for (i, x) in [-3.0f32, 0.0, 3.0].iter().enumerate() {
        scene.lights.push(Light {
            position: Vec4::new(*x, -2.0, 4.0 - i as f32, 1.0),
            ambient: Vec3::ZERO,
            ..Light::gl_light0()
        });
    }
    for msaa in [1, 4] {
        let opts = RasterOptions {
            msaa,
            ..common::options()
        };
        let Some(b) = both(&scene, opts) else { return };
        assert_unchanged(&format!("phong_msaa{msaa}"), &b);
    }
}

#[test]
fn mirrored_orthographic_and_front_culled_spheres_look_the_same() {
    // Mirrored: the hidden faces are the front ones.
    let mut mirrored = sphere_scene(Shading::Gouraud);
    mirrored.objects[0].transform = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    // Orthographic, seen from aside.
    let mut ortho = sphere_scene(Shading::Phong);
    ortho.camera = Camera::Matrices {
        view: glam::camera::rh::view::look_at_mat4(Vec3::new(3.0, 2.0, 4.0), Vec3::ZERO, Vec3::Y),
        projection: glam::camera::rh::proj::opengl::orthographic(-1.5, 1.5, -1.5, 1.5, 1.0, 20.0),
    };
    // GL_CULL_FACE(GL_FRONT): the sphere's inside shows, its near side is culled, and a
    // two-sided light model lights it.
    let mut front = sphere_scene(Shading::Gouraud);
    front.settings.cull_face = Some(CullFace::Front);
    front.light_model.two_sided = true;
    for (name, scene) in [("mirrored", mirrored), ("ortho", ortho), ("front", front)] {
        let Some(b) = both(&scene, common::options()) else {
            return;
        };
        assert_unchanged(name, &b);
    }
}
