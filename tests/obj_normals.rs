//! Generated normals of OBJ files without `vn`: the crease angle compares the normals of faces
//! that share an edge (as Blender's auto smooth), and faces without area take no part.
//! Expectations are analytic: a cube's faces are 90° apart, a UV sphere's neighbours 11.25°.

use std::path::Path;

use glam::Vec3;
use illum::scene::obj::{ObjOptions, load_obj_with};
use illum::scene::primitives::uv_sphere;
use illum::scene::{Camera, Mesh, load_scene};

/// `mesh` as OBJ text with positions and faces only (shared vertices, no normals).
fn obj_text(mesh: &Mesh) -> String {
    let mut text = String::from("o m\n");
    for p in &mesh.positions {
        text.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for [a, b, c] in &mesh.indices {
        text.push_str(&format!("f {} {} {}\n", a + 1, b + 1, c + 1));
    }
    text
}

fn load(dir: &Path, text: &str, crease_deg: f32) -> Mesh {
    let path = dir.join("m.obj");
    std::fs::write(&path, text).unwrap();
    let options = ObjOptions {
        use_mtl: false,
        crease_deg,
    };
    let mut shapes = load_obj_with(&path, options).unwrap();
    assert_eq!(shapes.len(), 1);
    shapes.remove(0).mesh
}

/// A cube of side 2 about the origin: eight shared corners, six quads.
const CUBE: &str = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\n\
v -1 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";

fn assert_flat(m: &Mesh, what: &str) {
    for t in 0..m.triangle_count() {
        let f = m.face_normal(t).normalize();
        for v in m.indices[t] {
            let n = m.normals[v as usize];
            assert!(f.dot(n) > 1.0 - 1e-6, "{what}: face {t}: {n} vs face {f}");
        }
    }
}

#[test]
fn a_cube_is_flat_below_90_degrees_and_smooth_above() {
    let dir = tempfile::tempdir().unwrap();
    for crease in [0.0, 30.0, 89.0] {
        let m = load(dir.path(), CUBE, crease);
        assert_flat(&m, &format!("crease {crease}"));
        // Each face's two triangles stay one fan: four vertices a face.
        assert_eq!(m.positions.len(), 24, "crease {crease}");
    }
    for crease in [91.0, 180.0] {
        let m = load(dir.path(), CUBE, crease);
        assert_eq!(m.positions.len(), 8, "crease {crease}");
        // Angle-weighted: each of the three faces at a corner counts 90°, whatever the split.
        for (n, p) in m.normals.iter().zip(&m.positions) {
            assert!(
                (*n - p.normalize()).length() < 1e-6,
                "crease {crease}: {n} at {p}"
            );
        }
    }
}

#[test]
fn a_sphere_is_smooth_above_its_facet_angle_and_flat_at_zero() {
    let dir = tempfile::tempdir().unwrap();
    // 16 stacks × 32 slices: neighbouring faces are 11.25° apart.
    let sphere = uv_sphere(16, 32, 1.0);
    let text = obj_text(&sphere);
    let distinct: std::collections::HashSet<[u32; 3]> = sphere
        .positions
        .iter()
        .map(|p| (*p + Vec3::ZERO).to_array().map(f32::to_bits))
        .collect();
    let flat = load(dir.path(), &text, 0.0);
    assert_flat(&flat, "crease 0");
    for crease in [30.0, 89.0, 91.0, 180.0] {
        let m = load(dir.path(), &text, crease);
        // No vertex is split: the seam's twin vertices keep their indices, nothing is added.
        assert!(
            m.positions.len() <= sphere.positions.len(),
            "crease {crease}: {} vertices",
            m.positions.len()
        );
        let mut at_position = std::collections::HashMap::new();
        for (n, p) in m.normals.iter().zip(&m.positions) {
            assert!(
                n.dot(p.normalize()) > 2f32.to_radians().cos(),
                "crease {crease}: {n} at {p}"
            );
            // Vertices at one position (the seam) get one normal.
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            let first = *at_position.entry(key).or_insert(*n);
            assert!((first - *n).length() < 1e-6, "crease {crease}: seam at {p}");
        }
        assert_eq!(at_position.len(), distinct.len());
    }
}

/// One zero-area face made the whole file unloadable ("zero-length normal"); now it takes no
/// part, and a vertex only it uses gets some unit normal.
#[test]
fn faces_without_area_do_not_spoil_the_normals() {
    let dir = tempfile::tempdir().unwrap();
    // A unit quad, a sliver along its bottom edge through v5, a triangle with a repeated
    // vertex, and v6 used only by a collinear face.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0 0\nv 2 0 0\n\
                f 1 2 3 4\nf 1 5 2\nf 3 3 4\nf 1 2 6\n";
    let path = dir.path().join("d.obj");
    std::fs::write(&path, text).unwrap();
    let scene = load_scene(&path).unwrap();
    let m = &scene.objects[0].mesh;
    assert_eq!(m.triangle_count(), 5);
    for t in 0..2 {
        for v in m.indices[t] {
            assert_eq!(m.normals[v as usize], Vec3::Z);
        }
    }
    for n in &m.normals {
        assert!((n.length() - 1.0).abs() < 1e-6, "{n}");
    }
}

/// The tracer ignores faces without area: the same image with and without them.
#[test]
fn the_tracer_ignores_faces_without_area() {
    let dir = tempfile::tempdir().unwrap();
    let quad = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 0 0.5\nv 0 0 -0.5\nf 1 2 3 4\n";
    let with = format!("{quad}f 1 5 1\nf 5 5 6\nf 2 6 2\n");
    let render = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let mut scene = load_scene(&path).unwrap();
        // The faces without area widen the bounds: one camera for both.
        scene.camera = Camera::LookAt {
            eye: Vec3::new(0.3, 0.2, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 60.0,
            near: 0.1,
            far: 10.0,
        };
        scene.settings.width = 16;
        scene.settings.height = 16;
        let mut o = illum::trace::TraceOptions::from_scene(&scene);
        o.spp = 2;
        o.threads = Some(1);
        illum::trace::render(&scene, &o).unwrap().rendered
    };
    let plain = render("plain.obj", quad);
    let degenerate = render("with.obj", &with);
    assert!(plain.color.pixels.iter().all(|p| p.is_finite()));
    assert_eq!(plain.color, degenerate.color);
}
