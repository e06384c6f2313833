//! Frame time of the Vulkan renderer at 1920x1080 (on lavapipe in CI): a UV sphere
//! (`scene::primitives::uv_sphere`, closed with an exact seam) of ~100k and ~1M triangles with
//! 1, 8 and 64 point lights, Gouraud and Phong shading, with the default options (colour
//! `Auto`, i.e. RGBA16 for this clamped output; hidden faces culled). Upload is measured on
//! its own; a frame is draw + copy into the host-visible buffer + wait, and the readback into
//! an `Image` is measured separately. `skip` compares the smallest shader variant a scene needs
//! (one light, no spot/attenuation/specular) against the all-features variant.
//! `frame_gouraud_format` runs each explicit colour format (RGBA32F is what `--hdr` uses),
//! `frame_gouraud_unculled` draws every triangle. `gouraud_vertex_stage` and
//! `gouraud_compute_pass` light the Gouraud sphere in the vertex stage or in the compute pass
//! before the draw whatever its size (`frame_gouraud` takes the pass from 20k vertices).
//! `unreached_lights` shows that 64 spotlights
//! that miss the object cost nothing next to none (session 11, thin LTO, load 6-8: none 147 ms,
//! unreachable 262 ms before the lightless variant, every light evaluated 12.4 s); Mesa's
//! fixed-function GL on the same frame is `benches/mesa/local_frame.py`.
//!
//! Run: `cargo bench --bench raster` (targets on lavapipe: 100k Gouraud 1 light ≤ 40 ms,
//! 1M ≤ 165 ms). Fastest of 5, release, on the shared 2-core machine (Mesa 22.3.6 lavapipe,
//! load 4-6), back-to-back against main at 239a5fa; docs/performance.md has the method, a
//! second (dev-profile) run and what each change saved:
//!
//! | frame                       | before (ms) | now (ms) |
//! | --------------------------- | ----------: | -------: |
//! | empty (8 triangles)         |        18.1 |      6.4 |
//! | Gouraud 1 light, 100k       |        79.1 |     15.0 |
//! | Gouraud 1 light, 1M         |       335.8 |     71.4 |
//! | Gouraud 8 lights, 100k      |        60.0 |     19.8 |
//! | Gouraud 8 lights, 1M        |       466.7 |    121.3 |
//! | Gouraud 64 lights, 1M       |        1463 |      521 |
//! | Phong 1 light, 100k         |       110.4 |     37.2 |
//! | Phong 1 light, 1M           |       155.4 |     89.6 |
//! | Phong 8 lights, 1M          |       281.6 |    162.5 |
//! | upload 1M (once per scene)  |         9.9 |    196.3 |
//!
//! Now, Gouraud 1 light 100k / 1M: every triangle drawn 29.1 / 112.2; RGBA8 14.0 / 70.1;
//! RGBA32F 22.5 / 85.5.
//!
//! `upload` is a mesh never uploaded before, `upload_again` the same scene with another camera
//! (the renderer's mesh cache keeps checks, vertex order and buffers; issue 16's targets
//! ≤ 150 ms and ≤ 50 ms for 1M triangles). Session 10, thin-LTO bench build, load 3.6, fastest
//! of 5: upload 100k / 1M 17.7 / 276.7 ms (main's binary in the same minute 20.1 / 225.6),
//! upload_again 0.21 / 1.98 ms. Session 12 (linear closed-mesh test, leaner Tipsify, vertices
//! written straight into mapped memory), same build, load 11, alternating with main's binary:
//! upload 1M 278–285 ms against 447–492, 100k 21–25 against 47–51, upload_again 1M 2.0–2.1 ms
//! both (docs/performance.md). Session 13 (meshoptimizer's Tipsify in parallel runs of 2^17
//! triangles), same build, load 9-10, alternating: upload 1M 266–434 ms against 297–471.

/// The allocator of the `illum` binary (huge pages for large allocations).
#[global_allocator]
static ALLOC: illum::huge_pages::HugePageAlloc = illum::huge_pages::HugePageAlloc;

#[path = "../tests/common/mod.rs"]
mod common;

use std::sync::Arc;

use divan::Bencher;
use glam::Vec3;
use illum::raster::{ColorFormat, GpuScene, RasterOptions, Renderer};
use illum::scene::{Camera, Light, Mesh, Scene, Shading, Spot};

fn main() {
    illum::heap_tuning::keep_freed_heap();
    divan::main();
}

/// Stacks (= slices) of a UV sphere with about this many triangles (2·n² in all).
fn stacks_for(triangles: usize) -> u32 {
    ((triangles as f64 / 2.0).sqrt()).round() as u32
}

fn sphere_scene(triangles: usize, lights: usize, shading: Shading) -> Scene {
    let mut scene = common::lit_sphere(64, shading);
    scene.settings.width = 1920;
    scene.settings.height = 1080;
    let n = stacks_for(triangles);
    let mesh: Mesh = illum::scene::primitives::uv_sphere(n, n, 1.0);
    scene.objects[0].mesh = Arc::new(mesh);
    scene.lights = (0..lights)
        .map(|i| {
            let a = i as f32 * 2.399_963; // golden angle: spread the lights around
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / lights as f32;
            let r = (1.0 - y * y).sqrt();
            Light {
                position: (Vec3::new(r * a.cos(), y, r * a.sin().abs()) * 4.0 + Vec3::Z)
                    .extend(1.0),
                diffuse: Vec3::splat(1.0 / lights as f32),
                specular: Vec3::splat(1.0 / lights as f32),
                ..Light::default()
            }
        })
        .collect();
    scene
}

fn options(all_features: bool) -> RasterOptions {
    RasterOptions {
        validation: false,
        all_features,
        ..RasterOptions::default()
    }
}

fn setup(scene: &Scene, all_features: bool) -> (Renderer, GpuScene) {
    setup_with(scene, options(all_features))
}

fn setup_with(scene: &Scene, opts: RasterOptions) -> (Renderer, GpuScene) {
    let mut r = Renderer::new(&opts).expect("Vulkan renderer");
    let gpu = r.upload(scene).expect("upload");
    r.draw(&gpu).expect("warm-up frame (pipeline creation)");
    (r, gpu)
}

const TRIANGLES: [usize; 2] = [100_000, 1_000_000];
const LIGHTS: [usize; 3] = [1, 8, 64];

#[divan::bench(args = TRIANGLES, consts = LIGHTS, sample_count = 5, sample_size = 1)]
fn frame_gouraud<const L: usize>(bencher: Bencher, triangles: usize) {
    let (mut r, gpu) = setup(&sphere_scene(triangles, L, Shading::Gouraud), false);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// [`frame_gouraud`] without the copy into the host-visible buffer: draw and wait
/// (`Renderer::draw_on_gpu`, what the viewer does), the same work as the frame of
/// `benches/mesa/local_frame.py` (glClear, glDrawElements, glFinish, no glReadPixels).
#[divan::bench(args = TRIANGLES, consts = [1, 8], sample_count = 5, sample_size = 1)]
fn frame_gouraud_on_gpu<const L: usize>(bencher: Bencher, triangles: usize) {
    let (mut r, gpu) = setup(&sphere_scene(triangles, L, Shading::Gouraud), false);
    bencher.bench_local(|| r.draw_on_gpu(&gpu).expect("frame"));
}

#[divan::bench(args = TRIANGLES, consts = LIGHTS, sample_count = 5, sample_size = 1)]
fn frame_phong<const L: usize>(bencher: Bencher, triangles: usize) {
    let (mut r, gpu) = setup(&sphere_scene(triangles, L, Shading::Phong), false);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// [`frame_phong`] with `cull_lights` off: every light at every pixel, as before the lists
/// per cluster (the per-object lists keep all of this scene's point lights), for what those
/// save on a sphere whose lights are each behind part of it.
#[divan::bench(args = TRIANGLES, consts = [8, 64], sample_count = 5, sample_size = 1)]
fn frame_phong_every_light_everywhere<const L: usize>(bencher: Bencher, triangles: usize) {
    let opts = RasterOptions {
        cull_lights: false,
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&sphere_scene(triangles, L, Shading::Phong), opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// Gouraud, one light, with each explicit colour format (the default, `Auto`, is RGBA16 for
/// this clamped output).
#[divan::bench(args = TRIANGLES, consts = [8, 16, 32], sample_count = 5, sample_size = 1)]
fn frame_gouraud_format<const BITS: usize>(bencher: Bencher, triangles: usize) {
    let opts = RasterOptions {
        color_format: match BITS {
            8 => ColorFormat::Rgba8,
            16 => ColorFormat::Rgba16,
            _ => ColorFormat::Rgba32F,
        },
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&sphere_scene(triangles, 1, Shading::Gouraud), opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// Gouraud, one light, drawing every triangle (no culling of the faces the closed sphere
/// hides): what `cull_hidden_faces` saves.
#[divan::bench(args = TRIANGLES, sample_count = 5, sample_size = 1)]
fn frame_gouraud_unculled(bencher: Bencher, triangles: usize) {
    let opts = RasterOptions {
        cull_hidden_faces: false,
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&sphere_scene(triangles, 1, Shading::Gouraud), opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// Gouraud (1 and 8 lights) and Phong (8 lights), giving the rasteriser every triangle
/// (`cull_clusters: false`; the hidden faces still culled by it): beside `frame_gouraud` and
/// `frame_phong`, what leaving out the clusters it would cull whole saves.
#[divan::bench(args = TRIANGLES, consts = [1, 8], sample_count = 5, sample_size = 1)]
fn frame_every_cluster<const L: usize>(bencher: Bencher, triangles: usize) {
    let opts = RasterOptions {
        cull_clusters: false,
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&sphere_scene(triangles, L, Shading::Gouraud), opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

#[divan::bench(args = TRIANGLES, sample_count = 5, sample_size = 1)]
fn frame_every_cluster_phong_8_lights(bencher: Bencher, triangles: usize) {
    let opts = RasterOptions {
        cull_clusters: false,
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&sphere_scene(triangles, 8, Shading::Phong), opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// Triangle counts for where the compute lighting pass starts to pay: ~5k, ~20k, ~50k and
/// ~500k vertices (`frame_gouraud` takes the pass from `prelit::MIN_VERTICES` = 20k).
const PATH_TRIANGLES: [usize; 4] = [10_000, 40_000, 100_000, 1_000_000];

/// Gouraud lit in the vertex stage whatever the mesh's size (`compute_lighting: Some(false)`):
/// beside `gouraud_compute_pass`, what the pass saves and from which size.
#[divan::bench(args = PATH_TRIANGLES, consts = [1, 8], sample_count = 5, sample_size = 1)]
fn gouraud_vertex_stage<const L: usize>(bencher: Bencher, triangles: usize) {
    gouraud_lit_by(bencher, triangles, L, false);
}

/// Gouraud lit in the compute pass before the draw whatever the mesh's size
/// (`compute_lighting: Some(true)`).
#[divan::bench(args = PATH_TRIANGLES, consts = [1, 8], sample_count = 5, sample_size = 1)]
fn gouraud_compute_pass<const L: usize>(bencher: Bencher, triangles: usize) {
    gouraud_lit_by(bencher, triangles, L, true);
}

fn gouraud_lit_by(bencher: Bencher, triangles: usize, lights: usize, compute: bool) {
    let opts = RasterOptions {
        compute_lighting: Some(compute),
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&sphere_scene(triangles, lights, Shading::Gouraud), opts);
    assert_eq!(gpu.compute_lit_objects(), compute as usize);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// Upload of a mesh never uploaded before (a new `Arc<Mesh>` each time, the same renderer):
/// range check, closed-mesh test, vertex order, vertex words and buffers.
#[divan::bench(args = TRIANGLES, sample_count = 5, sample_size = 1)]
fn upload(bencher: Bencher, triangles: usize) {
    let scene = sphere_scene(triangles, 1, Shading::Gouraud);
    let mut r = Renderer::new(&options(false)).expect("Vulkan renderer");
    bencher
        .with_inputs(|| {
            let mut s = scene.clone();
            s.objects[0].mesh = Arc::new((*scene.objects[0].mesh).clone());
            s
        })
        .bench_local_refs(|s| r.upload(s).expect("upload"));
}

/// Upload of the same scene again with another camera (what `illum view` does every frame of
/// an orbit): the renderer's mesh cache keeps the checks, the vertex order and the buffers,
/// so only lights, matrices, materials and the near-plane test are redone.
#[divan::bench(args = TRIANGLES, sample_count = 5, sample_size = 1)]
fn upload_again(bencher: Bencher, triangles: usize) {
    upload_orbit(bencher, sphere_scene(triangles, 1, Shading::Gouraud));
}

/// [`upload_again`] for Phong with 64 lights: each upload also tests every light against
/// every cluster of 64 triangles (`cluster_lights`), 1,560 clusters for 100k, 15,600 for 1M.
#[divan::bench(args = TRIANGLES, sample_count = 5, sample_size = 1)]
fn upload_again_phong_64_lights(bencher: Bencher, triangles: usize) {
    upload_orbit(bencher, sphere_scene(triangles, 64, Shading::Phong));
}

fn upload_orbit(bencher: Bencher, mut scene: Scene) {
    let mut r = Renderer::new(&options(false)).expect("Vulkan renderer");
    r.upload(&scene).expect("first upload");
    bencher.bench_local(|| {
        if let Camera::LookAt { eye, .. } = &mut scene.camera {
            *eye = glam::Mat3::from_rotation_y(0.02) * *eye;
        }
        r.upload(&scene).expect("upload")
    });
}

/// Readback of a 1920x1080 frame (RGBA16, the default for clamped output) into an `Image`.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn read_back(bencher: Bencher) {
    let (r, gpu) = setup(&sphere_scene(100_000, 1, Shading::Gouraud), false);
    bencher.bench_local(|| r.read_back(&gpu).expect("read back"));
}

/// What each skip saves: a Phong scene that needs little (8 point lights, no spot, no
/// attenuation, no specular) drawn with its own variant, with the code of one feature switched
/// on (by a light or material that needs it but changes the image by ~nothing), and with the
/// all-features variant.
#[divan::bench(
    args = ["minimal", "+spot", "+attenuation", "+specular", "all-features"],
    sample_count = 5,
    sample_size = 1
)]
fn skip(bencher: Bencher, config: &str) {
    let mut scene = sphere_scene(100_000, 8, Shading::Phong);
    scene.objects[0].material.front.specular = Vec3::ZERO;
    let light = &mut scene.lights[0];
    match config {
        "+spot" => light.spot.cutoff_deg = 179.0,
        "+attenuation" => light.attenuation.linear = 1e-9,
        "+specular" => scene.objects[0].material.front.specular = Vec3::splat(1e-9),
        _ => {}
    }
    let (mut r, gpu) = setup(&scene, config == "all-features");
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// Lights that cannot reach the object cost nothing (`RasterOptions::cull_lights`): Phong,
/// 100k triangles, the benchmark's 64 lights made 30° spotlights, each pointing away from the
/// sphere (`unreachable`; `unreachable-evaluated` with culling off, every light evaluated at
/// every pixel as before) or at it (`reaching`), against no light at all (`none`).
#[divan::bench(
    args = ["none", "unreachable", "unreachable-evaluated", "reaching"],
    sample_count = 5,
    sample_size = 1
)]
fn unreached_lights(bencher: Bencher, config: &str) {
    let mut scene = sphere_scene(100_000, 64, Shading::Phong);
    for light in &mut scene.lights {
        let outwards = light.position.truncate().normalize();
        light.spot = Spot {
            direction: if config == "reaching" {
                -outwards
            } else {
                outwards
            },
            cutoff_deg: 30.0,
            ..Spot::default()
        };
    }
    if config == "none" {
        scene.lights.clear();
    }
    let opts = RasterOptions {
        cull_lights: config != "unreachable-evaluated",
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&scene, opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// The fixed cost of a 1920x1080 frame: clears, an 8-triangle sphere, copy to the host buffer.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn frame_fixed_cost(bencher: Bencher) {
    let (mut r, gpu) = setup(&sphere_scene(8, 1, Shading::Gouraud), false);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

/// What lights that reach the object but not a pixel cost per pixel (issue 16: they should
/// cost nothing in Phong mode with many lights): Phong, 100k triangles, 64 lights. `reach`
/// is the benchmark's point lights (all on the camera's side); `half-behind` moves every
/// other one behind the sphere, where it lights only faces the camera never sees (each visible
/// pixel has it behind its surface); `spots` aims 30° spotlights at the sphere's centre (each
/// covers the whole sphere), `half-spots-missed` narrows every other one to 1°, so that it
/// misses nearly every pixel. The per-object light lists keep them all (each can reach some
/// point of the object); the per-cluster ones (`cluster_lights`) leave each out of the
/// clusters of 64 triangles it cannot reach. `-every` is the same frame with `cull_lights`
/// off: every light evaluated at every pixel, as before the cluster lists. `-removed` is the
/// frame without the lights that `half-` moves or narrows: what they should cost is the
/// difference to it, nothing.
#[divan::bench(
    args = [
        "reach", "reach-every", "half-behind", "half-behind-every", "half-removed",
        "spots", "spots-every", "half-spots-missed", "half-spots-missed-every",
        "half-spots-removed",
    ],
    sample_count = 5,
    sample_size = 1
)]
fn phong_lights_missing_pixels(bencher: Bencher, config: &str) {
    let mut scene = sphere_scene(100_000, 64, Shading::Phong);
    let every = config.ends_with("-every");
    let config = config.trim_end_matches("-every");
    let removed = config.ends_with("-removed");
    let config = match config {
        "half-removed" => "reach",
        "half-spots-removed" => "spots",
        c => c,
    };
    for (i, light) in scene.lights.iter_mut().enumerate() {
        let p = light.position.truncate();
        match config {
            "half-behind" if i % 2 == 1 => light.position.z = -p.z,
            "spots" | "half-spots-missed" => {
                light.spot = Spot {
                    direction: -p.normalize(),
                    cutoff_deg: if config == "half-spots-missed" && i % 2 == 1 {
                        1.0
                    } else {
                        30.0
                    },
                    ..Spot::default()
                }
            }
            _ => {}
        }
    }
    if removed {
        // The even lights: those `half-` leaves as they are.
        scene.lights = scene.lights.iter().step_by(2).cloned().collect();
    }
    let opts = RasterOptions {
        cull_lights: !every,
        ..options(false)
    };
    let (mut r, gpu) = setup_with(&scene, opts);
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}
