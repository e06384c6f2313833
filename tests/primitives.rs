//! Built-in meshes against analytic geometry: unit outward normals, counter-clockwise fronts,
//! closed (watertight) surfaces, and areas/volumes within the tessellation error.

use std::collections::HashMap;
use std::f64::consts::PI;

use glam::{DVec3, Vec3};
use illum::scene::Mesh;
use illum::scene::primitives::{cube, cylinder, icosphere, open_sphere, plane, uv_sphere};

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

fn area(m: &Mesh) -> f64 {
    (0..m.triangle_count())
        .map(|t| {
            let [a, b, c] = m.triangle(t).map(d);
            (b - a).cross(c - a).length() / 2.0
        })
        .sum()
}

/// Signed volume by the divergence theorem: positive when fronts face outwards.
fn volume(m: &Mesh) -> f64 {
    (0..m.triangle_count())
        .map(|t| {
            let [a, b, c] = m.triangle(t).map(d);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// After welding equal positions, every directed edge must be matched by its reverse exactly
/// once: the surface is closed and consistently oriented. Returns (V, E, F) of the welded mesh.
fn assert_watertight(m: &Mesh) -> (usize, usize, usize) {
    let key = |p: Vec3| (p * 1e4).round().as_ivec3().to_array();
    let mut weld: HashMap<[i32; 3], usize> = HashMap::new();
    let ids: Vec<usize> = m
        .positions
        .iter()
        .map(|&p| {
            let n = weld.len();
            *weld.entry(key(p)).or_insert(n)
        })
        .collect();
    let mut edges: HashMap<(usize, usize), i32> = HashMap::new();
    for tri in &m.indices {
        for k in 0..3 {
            let (a, b) = (ids[tri[k] as usize], ids[tri[(k + 1) % 3] as usize]);
            assert_ne!(a, b, "degenerate edge");
            *edges.entry((a, b)).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "edge {a}-{b} used {n} times in one direction");
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} is open");
    }
    (weld.len(), edges.len() / 2, m.triangle_count())
}

/// Unit normals, one per vertex, on the front side of every triangle, and outward where the
/// outward direction is `outward(position)`.
fn assert_normals(m: &Mesh, outward: impl Fn(Vec3) -> Vec3) {
    assert_eq!(m.normals.len(), m.positions.len());
    if let Some(uv) = &m.uvs {
        assert_eq!(uv.len(), m.positions.len());
    }
    for (i, (&n, &p)) in m.normals.iter().zip(&m.positions).enumerate() {
        assert!((n.length() - 1.0).abs() < 1e-5, "normal {i} not unit: {n}");
        assert!(
            n.dot(outward(p)) > 0.0,
            "normal {i} {n} at {p} points inwards"
        );
    }
    for t in 0..m.triangle_count() {
        let f = m.face_normal(t);
        assert!(f.length() > 0.0, "triangle {t} is degenerate");
        for v in m.indices[t] {
            assert!(
                f.dot(m.normals[v as usize]) > 0.0,
                "triangle {t} winds clockwise seen from its normals"
            );
        }
    }
}

#[test]
fn uv_sphere_matches_the_sphere() {
    let (stacks, slices, r) = (32, 64, 1.5);
    let m = uv_sphere(stacks, slices, r);
    // The GL reference's sphere_32x64 has these counts too (shared/refs/gl/a_brass/scene.json).
    assert_eq!(m.positions.len(), 2145);
    assert_eq!(m.triangle_count(), 3968);
    assert_normals(&m, |p| p);
    for p in &m.positions {
        assert!((p.length() - r).abs() < 1e-5);
    }
    let (v, e, f) = assert_watertight(&m);
    assert_eq!(
        v as i64 - e as i64 + f as i64,
        2,
        "Euler characteristic of a sphere"
    );
    let r = r as f64;
    let (a, vol) = (area(&m), volume(&m));
    assert!(
        a < 4.0 * PI * r * r && a > 0.995 * 4.0 * PI * r * r,
        "area {a}"
    );
    assert!(vol < 4.0 / 3.0 * PI * r.powi(3) && vol > 0.99 * 4.0 / 3.0 * PI * r.powi(3));
}

#[test]
fn icosphere_counts_and_shape() {
    for n in 0..4 {
        let m = icosphere(n, 2.0);
        assert_eq!(m.positions.len(), 10 * 4usize.pow(n) + 2);
        assert_eq!(m.triangle_count(), 20 * 4usize.pow(n));
        assert_normals(&m, |p| p);
        let (v, e, f) = assert_watertight(&m);
        assert_eq!(v as i64 - e as i64 + f as i64, 2);
    }
    let m = icosphere(4, 2.0);
    let exact = 4.0 / 3.0 * PI * 8.0;
    assert!((volume(&m) - exact).abs() / exact < 0.01);
}

#[test]
fn plane_is_a_flat_floor_facing_y() {
    let m = plane(128, 64, 3.0);
    assert_eq!(m.positions.len(), 129 * 65);
    assert_eq!(m.triangle_count(), 2 * 128 * 64);
    assert_normals(&m, |_| Vec3::Y);
    assert!((area(&m) - 9.0).abs() < 1e-3);
    let (lo, hi) = m.bounds().unwrap();
    assert_eq!(
        (lo, hi),
        (Vec3::new(-1.5, 0.0, -1.5), Vec3::new(1.5, 0.0, 1.5))
    );
}

#[test]
fn plane_matches_the_gl_reference_grid() {
    // shared/refs/gl/meshes/plane_128x128_size8.obj: "16641 vertices, 32768 triangles",
    // v -4 0 -4, v -3.9375 0 -4, ..., f 1//1 130//130 131//131, f 1//1 131//131 2//2.
    let m = plane(128, 128, 8.0);
    assert_eq!((m.positions.len(), m.triangle_count()), (16641, 32768));
    assert_eq!(m.positions[0], Vec3::new(-4.0, 0.0, -4.0));
    assert_eq!(m.positions[1], Vec3::new(-3.9375, 0.0, -4.0));
    assert_eq!(m.positions[129], Vec3::new(-4.0, 0.0, -3.9375));
    assert_eq!(m.indices[0], [0, 129, 130]);
    assert_eq!(m.indices[1], [0, 130, 1]);
    assert_eq!(*m.positions.last().unwrap(), Vec3::new(4.0, 0.0, 4.0));
}

/// Reads the `v`, `vn` and `f a//a b//b c//c` lines of a reference OBJ.
fn reference_obj(name: &str) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gl/meshes")
        .join(name);
    let text = std::fs::read_to_string(path).unwrap();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut faces = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => positions.push(Vec3::from_slice(
                &words.map(|w| w.parse::<f32>().unwrap()).collect::<Vec<_>>(),
            )),
            Some("vn") => normals.push(Vec3::from_slice(
                &words.map(|w| w.parse::<f32>().unwrap()).collect::<Vec<_>>(),
            )),
            Some("f") => {
                let v: Vec<u32> = words
                    .map(|w| w.split('/').next().unwrap().parse::<u32>().unwrap() - 1)
                    .collect();
                faces.push([v[0], v[1], v[2]]);
            }
            _ => {}
        }
    }
    (positions, normals, faces)
}

fn assert_matches_reference(m: &Mesh, name: &str) {
    let (positions, normals, faces) = reference_obj(name);
    assert_eq!(m.positions.len(), positions.len(), "{name}");
    for (i, (a, b)) in m.positions.iter().zip(&positions).enumerate() {
        assert_eq!(a, b, "{name} vertex {i}");
    }
    assert_eq!(m.normals, normals, "{name}: normals");
    assert_eq!(m.indices, faces, "{name}: triangle order");
}

#[test]
fn uv_sphere_and_bowl_match_the_gl_reference_meshes_bit_for_bit() {
    assert_matches_reference(&uv_sphere(12, 20, 1.0), "sphere_12x20.obj");
    let bowl = open_sphere(24, 48, 1.0, 50.0);
    assert_matches_reference(&bowl, "bowl_24x48_open50.obj");
    assert_normals(&bowl, |p| p);
}

#[test]
fn cube_has_flat_faces() {
    let m = cube(2.0);
    assert_eq!((m.positions.len(), m.triangle_count()), (24, 12));
    // Each vertex normal is the axis of its face: the largest coordinate of its position.
    assert_normals(&m, |p| p);
    for (n, p) in m.normals.iter().zip(&m.positions) {
        assert_eq!(n.dot(*p), 1.0, "vertex {p} not on the face of normal {n}");
    }
    assert_watertight(&m);
    assert!((area(&m) - 24.0).abs() < 1e-9);
    assert!((volume(&m) - 8.0).abs() < 1e-9);
}

#[test]
fn cylinder_capped_and_open() {
    let (s, r, h) = (96, 0.5, 2.0);
    let m = cylinder(s, r, h, true);
    assert_eq!(m.positions.len() as u32, 2 * (s + 1) + 2 * (s + 1));
    assert_eq!(m.triangle_count() as u32, 4 * s);
    let outward = |p: Vec3| {
        if (p.y.abs() - 1.0).abs() < 1e-6 && p.x.hypot(p.z) < 0.5 - 1e-4 {
            Vec3::new(0.0, p.y, 0.0)
        } else {
            p
        }
    };
    assert_normals(&m, outward);
    assert_watertight(&m);
    let exact = PI * 0.25 * 2.0;
    assert!((volume(&m) - exact).abs() / exact < 0.001);

    let open = cylinder(s, r, h, false);
    assert_eq!(open.triangle_count() as u32, 2 * s);
    assert_normals(&open, |p| Vec3::new(p.x, 0.0, p.z));
    let side = 2.0 * PI * 0.5 * 2.0;
    assert!(area(&open) < side && area(&open) > 0.999 * side);
}
