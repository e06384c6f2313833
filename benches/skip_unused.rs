//! What a scene without textures, vertex colours or metal/roughness materials pays for them:
//! one scene (a ~100k-triangle matte brass UV sphere on a floor, one point light) drawn and
//! path-traced as it is (`plain`); with a 1×1 white texture on every material
//! (`white-texture`: MODULATE by 1, the same image); with vertex colours equal to each
//! material's diffuse colour through `GL_COLOR_MATERIAL` (DIFFUSE, both faces:
//! `vertex-colors`, the same image); for the path tracer with glTF's metal/roughness BSDF
//! (metallic 0, roughness 1, no specular layer: the same Lambertian surface through the other
//! BSDF: `metal-roughness`); and for the local renderer with the all-features shader variant
//! (every `#ifdef` on, textures and vertex colours included, read by nothing). Each variant
//! against `plain` is what its feature costs when a scene has it, and so what `plain` would
//! pay if the skip were missing (docs/performance.md, "Skip what a scene doesn't need", has
//! the numbers and the profile they came from).
//!
//! `cargo bench --bench skip_unused` (local frames at 1920×1080 on lavapipe; the path tracer at
//! 256×256, 16 spp, max depth 4, on every core).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::sync::Arc;

use divan::Bencher;
use glam::{Mat4, Vec3};
use illum::raster::{RasterOptions, Renderer};
use illum::scene::texture::{ColorSpace, MaterialTextures, Sampler, Texture, TextureImage};
use illum::scene::{
    ColorMaterial, ColorMaterialMode, Material, MetalRoughness, Scene, Shading, primitives,
};
use illum::trace::{TraceOptions, render};

fn main() {
    divan::main();
}

const VARIANTS: [&str; 3] = ["plain", "white-texture", "vertex-colors"];
/// The path tracer also reads glTF's metal/roughness BSDF; its local reading is the plain one.
const TRACE_VARIANTS: [&str; 4] = ["plain", "white-texture", "vertex-colors", "metal-roughness"];

fn scene(variant: &str, width: u32, height: u32) -> Scene {
    let mut scene = common::lit_sphere(width, Shading::Gouraud);
    scene.settings.height = height;
    scene.objects[0].mesh = Arc::new(primitives::uv_sphere(224, 224, 1.0));
    // Matte, so that a metal/roughness material with no specular layer is the same surface.
    scene.objects[0].material.front.specular = Vec3::ZERO;
    scene.objects[0].material.back.specular = Vec3::ZERO;
    let floor = Material {
        ambient: Vec3::splat(0.4),
        diffuse: Vec3::splat(0.6),
        ..Material::default()
    };
    scene.objects.push(common::object(
        primitives::plane(1, 1, 8.0),
        floor,
        Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)),
    ));
    match variant {
        "white-texture" => {
            let white = Arc::new(TextureImage::new(
                PathBuf::from("white-1x1"),
                ColorSpace::Srgb,
                1,
                1,
                vec![255; 4],
            ));
            for o in &mut scene.objects {
                let textures = Arc::new(MaterialTextures {
                    diffuse: Some(Texture {
                        image: white.clone(),
                        sampler: Sampler::default(),
                        uv_set: 0,
                        uv_scale: [1.0, 1.0],
                        uv_offset: [0.0, 0.0],
                        uv_rotation: 0.0,
                    }),
                    ..MaterialTextures::default()
                });
                o.material.front.textures = Some(textures.clone());
                o.material.back.textures = Some(textures);
            }
        }
        "vertex-colors" => {
            scene.settings.color_material = Some(ColorMaterial {
                mode: ColorMaterialMode::Diffuse,
                ..ColorMaterial::default()
            });
            for o in &mut scene.objects {
                let d = o.material.front.diffuse.extend(o.material.front.alpha);
                let mut mesh = (*o.mesh).clone();
                mesh.colors = Some(vec![d; mesh.positions.len()]);
                o.mesh = Arc::new(mesh);
            }
        }
        "metal-roughness" => {
            for o in &mut scene.objects {
                for m in [&mut o.material.front, &mut o.material.back] {
                    m.metal_roughness = Some(MetalRoughness {
                        base_color: m.diffuse,
                        metallic: 0.0,
                        roughness: 1.0,
                        specular: 0.0,
                    });
                }
            }
        }
        _ => {}
    }
    scene
}

fn local(bencher: Bencher, variant: &str, all_features: bool) {
    let scene = scene(variant, 1920, 1080);
    let opts = RasterOptions {
        validation: false,
        all_features,
        ..RasterOptions::default()
    };
    let mut r = Renderer::new(&opts).expect("Vulkan renderer");
    let gpu = r.upload(&scene).expect("upload");
    r.draw(&gpu).expect("warm-up frame (pipeline creation)");
    bencher.bench_local(|| r.draw(&gpu).expect("frame"));
}

#[divan::bench(args = VARIANTS, sample_count = 5, sample_size = 1)]
fn local_frame(bencher: Bencher, variant: &str) {
    local(bencher, variant, false);
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn local_frame_all_features(bencher: Bencher) {
    local(bencher, "plain", true);
}

#[divan::bench(args = TRACE_VARIANTS, sample_count = 5, sample_size = 1)]
fn path_trace(bencher: Bencher, variant: &str) {
    let scene = scene(variant, 256, 256);
    let opts = TraceOptions {
        spp: 16,
        max_depth: 4,
        progress: false,
        ..TraceOptions::from_scene(&scene)
    };
    bencher.bench_local(|| render(&scene, &opts).expect("render"));
}
