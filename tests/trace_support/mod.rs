//! Shared helpers for the path tracer tests: scenes built directly in Rust, the Cornell box
//! loaded with tobj, the Mitsuba reference read with exr, and error metrics.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::scene::{Camera, FacedMaterial, Light, LightModel, Material, Mesh, Object, Scene};

pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cbox-area")
}

/// A Lambertian material: albedo `kd`, emission `ke`, no specular, no ambient.
pub fn lambert(kd: Vec3, ke: Vec3) -> Material {
    Material {
        ambient: Vec3::ZERO,
        diffuse: kd,
        specular: Vec3::ZERO,
        emission: ke,
        shininess: 0.0,
        alpha: 1.0,
        ..Default::default()
    }
}

pub fn object(name: &str, mesh: Mesh, material: Material) -> Object {
    Object {
        name: name.to_string(),
        mesh: Arc::new(mesh),
        material: FacedMaterial::both(material),
        transform: Mat4::IDENTITY,
        shading: None,
    }
}

/// A scene with physical defaults: no ambient, no OpenGL light, black background.
pub fn empty_scene(width: u32, height: u32, camera: Camera) -> Scene {
    let mut s = Scene {
        animation: None,
        name: "test".into(),
        camera,
        lights: Vec::new(),
        light_model: LightModel {
            ambient: Vec3::ZERO,
            ..LightModel::default()
        },
        objects: Vec::new(),
        settings: Default::default(),
    };
    s.settings.width = width;
    s.settings.height = height;
    s.settings.background = Vec4::new(0.0, 0.0, 0.0, 1.0);
    s
}

pub fn point_light(position: Vec3, diffuse: Vec3) -> Light {
    Light {
        diffuse,
        specular: Vec3::ZERO,
        position: position.extend(1.0),
        ..Light::default()
    }
}

/// A UV sphere of radius `r` at the origin, `stacks` x `slices`, counter-clockwise seen from
/// outside (`inward` flips it), with exact unit normals.
pub fn sphere(r: f32, stacks: u32, slices: u32, inward: bool) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=stacks {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let ph = 2.0 * std::f32::consts::PI * j as f32 / slices as f32;
            let n = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            m.positions.push(n * r);
            m.normals.push(if inward { -n } else { n });
        }
    }
    let row = slices + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * row + j;
            let b = a + row;
            let (t1, t2) = ([a, a + 1, b], [a + 1, b + 1, b]);
            for t in [t1, t2] {
                let t = if inward { [t[0], t[2], t[1]] } else { t };
                // Skip the zero-area triangles at the poles.
                let p = t.map(|k| m.positions[k as usize]);
                if (p[1] - p[0]).cross(p[2] - p[0]).length() > 0.0 {
                    m.indices.push(t);
                }
            }
        }
    }
    m
}

/// An axis-aligned quad in the plane `y = h`, `[-s, s]²` in x and z, facing +y.
pub fn floor(s: f32, h: f32) -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(-s, h, -s),
            Vec3::new(-s, h, s),
            Vec3::new(s, h, s),
            Vec3::new(s, h, -s),
        ],
        normals: vec![Vec3::Y; 4],
        uvs: None,
        colors: None,
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// The Cornell box of `tests/data/cbox-area`, as Mitsuba rendered it (camera, materials,
/// face normals), at `size` x `size` pixels.
pub fn cbox_scene(size: u32) -> Scene {
    let camera = Camera::LookAt {
        eye: Vec3::new(0.0, 1.0, 3.9),
        target: Vec3::new(0.0, 1.0, 0.0),
        up: Vec3::Y,
        fovy_deg: 39.3077,
        near: 0.01,
        far: 100.0,
    };
    let mut scene = empty_scene(size, size, camera);
    scene.settings.max_depth = 65;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, mats) = tobj::load_obj(data_dir().join("cbox_area.obj"), &opts).expect("cbox OBJ");
    let mats = mats.expect("cbox MTL");
    for m in models {
        let mesh = &m.mesh;
        let mut out = Mesh {
            positions: mesh
                .positions
                .chunks(3)
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect(),
            normals: Vec::new(),
            uvs: None,
            colors: None,
            indices: mesh.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
        };
        out.generate_normals(0.0);
        let mat = &mats[mesh.material_id.expect("material")];
        let kd = Vec3::from(mat.diffuse.expect("Kd"));
        let ke = Vec3::from(mat.emissive.unwrap_or([0.0; 3]));
        scene.objects.push(object(&m.name, out, lambert(kd, ke)));
    }
    scene
}

/// The Mitsuba reference, RGB in an RGBA image (alpha 1).
pub fn cbox_reference() -> Image {
    use exr::prelude::read_first_rgba_layer_from_file;
    let img = read_first_rgba_layer_from_file(
        data_dir().join("reference.exr"),
        |res, _| Image::new(res.width() as u32, res.height() as u32, Vec4::ZERO),
        |img: &mut Image, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            img.set(pos.x() as u32, pos.y() as u32, Vec4::new(r, g, b, 1.0))
        },
    )
    .expect("reference EXR");
    img.layer_data.channel_data.pixels
}

/// RMSE over RGB of two same-sized images.
pub fn rmse(a: &Image, b: &Image) -> f64 {
    let mut s = 0.0f64;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let d = (*p - *q).truncate();
        s += d.length_squared() as f64;
    }
    (s / (3.0 * a.pixels.len() as f64)).sqrt()
}

/// Mean RGB of an image.
pub fn mean_rgb(a: &Image) -> Vec3 {
    let mut s = glam::DVec3::ZERO;
    for p in &a.pixels {
        s += p.truncate().as_dvec3();
    }
    (s / a.pixels.len() as f64).as_vec3()
}

/// Writes a quick sRGB PNG for looking at a render (tests only; the library has its own writer).
pub fn save_png(img: &Image, path: &Path) {
    let enc = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        let s = if v <= 0.0031308 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0 + 0.5) as u8
    };
    let mut buf = image::RgbImage::new(img.width, img.height);
    for (i, p) in img.pixels.iter().enumerate() {
        let (x, y) = (i as u32 % img.width, i as u32 / img.width);
        buf.put_pixel(x, y, image::Rgb([enc(p.x), enc(p.y), enc(p.z)]));
    }
    let _ = buf.save(path);
}
