//! Helpers shared by the raster tests: Vulkan availability (never a silent skip under CI),
//! a minimal UV sphere, scene builders and image comparison.
#![allow(dead_code)]

pub mod aov;
pub mod gl_reference;
pub mod holes;

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::raster::{RasterOptions, Renderer};
use illum::scene::{Camera, FacedMaterial, Light, Material, Mesh, Object, Scene, Shading};

/// A renderer on the default device with validation on, or `None` (with the reason printed)
/// when this machine has no Vulkan. Under `CI` a missing device or validation layer panics.
pub fn renderer(opts: &RasterOptions) -> Option<Renderer> {
    let ci = std::env::var_os("CI").is_some();
    match Renderer::new(opts) {
        Ok(r) => {
            if ci && opts.validation {
                assert!(
                    r.validating(),
                    "CI is set but the Khronos validation layer is not active"
                );
            }
            Some(r)
        }
        Err(e) if ci => panic!("CI is set and Vulkan is unavailable: {e}"),
        Err(e) => {
            eprintln!("skipping: no Vulkan here ({e})");
            None
        }
    }
}

/// Test options: validation always on (any message fails the frame), RGBA32F colour (tests
/// of the other formats say so).
pub fn options() -> RasterOptions {
    RasterOptions {
        validation: true,
        color_format: illum::raster::ColorFormat::Rgba32F,
        ..RasterOptions::default()
    }
}

/// A UV sphere of `stacks` x `slices` quads (two triangles each, CCW seen from outside),
/// with exact unit normals.
pub fn uv_sphere(stacks: u32, slices: u32, radius: f32) -> Mesh {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = 2.0 * std::f32::consts::PI * j as f32 / slices as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            normals.push(n);
            positions.push(n * radius);
        }
    }
    let row = slices + 1;
    let mut indices = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            let (c, d) = (a + 1, b + 1);
            if i > 0 {
                indices.push([a, b, c]);
            }
            if i + 1 < stacks {
                indices.push([c, b, d]);
            }
        }
    }
    Mesh {
        positions,
        normals,
        uvs: None,
        colors: None,
        indices,
    }
}

pub fn object(mesh: Mesh, material: Material, transform: Mat4) -> Object {
    Object {
        name: "object".into(),
        mesh: Arc::new(mesh),
        material: FacedMaterial::both(material),
        transform,
        shading: None,
    }
}

pub fn brass() -> Material {
    Material {
        ambient: Vec3::new(0.329412, 0.223529, 0.027451),
        diffuse: Vec3::new(0.780392, 0.568627, 0.113725),
        specular: Vec3::new(0.992157, 0.941176, 0.807843),
        shininess: 27.8974,
        ..Material::default()
    }
}

/// A unit sphere seen from z = 5 lit by one white point light, `size` pixels square.
pub fn lit_sphere(size: u32, shading: Shading) -> Scene {
    let mut scene = Scene {
        animation: None,
        name: "lit_sphere".into(),
        camera: Camera::LookAt {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 30.0,
            near: 1.0,
            far: 20.0,
        },
        lights: vec![Light {
            position: Vec4::new(-3.0, 3.0, 5.0, 1.0),
            ..Light::gl_light0()
        }],
        objects: vec![object(uv_sphere(32, 64, 1.0), brass(), Mat4::IDENTITY)],
        ..Scene::default()
    };
    scene.settings.width = size;
    scene.settings.height = size;
    scene.settings.background = Vec4::new(0.1, 0.1, 0.15, 1.0);
    scene.settings.shading = shading;
    scene
}

/// Where tests write debug images (`target/test-output/<name>.png`).
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/test-output");
    std::fs::create_dir_all(&dir).expect("create target/test-output");
    dir
}

/// Writes `img` (clamped, linear) as an 8-bit PNG for looking at.
pub fn save_png(img: &Image, name: &str) -> PathBuf {
    let mut buf = image::RgbImage::new(img.width, img.height);
    for (x, y, p) in buf.enumerate_pixels_mut() {
        let c = img.get(x, y);
        *p = image::Rgb([c.x, c.y, c.z].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
    }
    let path = output_dir().join(format!("{name}.png"));
    buf.save(&path).expect("write debug PNG");
    path
}

/// The image as 8-bit sRGB-less RGB bytes (FLIP takes what it is given as display values).
pub fn rgb8(img: &Image) -> Vec<u8> {
    img.pixels
        .iter()
        .flat_map(|c| [c.x, c.y, c.z].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
        .collect()
}

/// Mean FLIP error between two same-size images.
pub fn flip_mean(reference: &Image, test: &Image) -> f32 {
    let r = nv_flip::FlipImageRgb8::with_data(reference.width, reference.height, &rgb8(reference));
    let t = nv_flip::FlipImageRgb8::with_data(test.width, test.height, &rgb8(test));
    let map = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    nv_flip::FlipPool::from_image(&map).mean()
}

/// Fraction of pixels whose every channel is within `tol` of the reference.
pub fn fraction_within(reference: &Image, test: &Image, tol: f32) -> f64 {
    let ok = reference
        .pixels
        .iter()
        .zip(&test.pixels)
        .filter(|(r, t)| (r.truncate() - t.truncate()).abs().max_element() <= tol)
        .count();
    ok as f64 / reference.pixels.len() as f64
}

/// Every channel of every pixel is finite.
pub fn all_finite(img: &Image) -> bool {
    img.pixels.iter().all(|p| p.is_finite())
}

/// The threshold of the 8-bit Mesa reference tests (gl-colors, gl-textures): at least 99 % of
/// pixels within 2/255 (`within`) and none beyond 4/255 (`worst`, the largest difference).
pub fn assert_matches_mesa_8bit(name: &str, within: f64, worst: f32) {
    assert!(
        within >= 0.99,
        "{name}: {:.3}% within 2/255",
        within * 100.0
    );
    assert!(
        worst <= 4.0 / 255.0 + 1e-6,
        "{name}: max {}/255",
        worst * 255.0
    );
}

/// `scene` rendered with and without `cull_hidden_faces` (which must not change the image):
/// each render's hidden faces per object and image; `None` without a Vulkan device.
pub fn with_and_without_hidden_face_culling(
    scene: &Scene,
) -> Option<Vec<(Vec<illum::raster::HiddenFaces>, Image)>> {
    let mut out = Vec::new();
    for hidden in [true, false] {
        let opts = RasterOptions {
            cull_hidden_faces: hidden,
            ..options()
        };
        let mut r = renderer(&opts)?;
        let gpu = r.upload(scene).expect("upload");
        let image = r.render(&gpu).expect("render").rendered.color;
        out.push((gpu.hidden_faces(), image));
    }
    Some(out)
}
