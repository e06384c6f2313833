//! Tests of the teapot against hand-evaluated Bézier values and the patch data's own bounds.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use super::data::{PATCHES, VERTICES};
use super::*;

fn vertex_near(mesh: &Mesh, p: Vec3) -> Option<usize> {
    mesh.positions.iter().position(|q| q.distance(p) < 1e-5)
}

#[test]
fn triangle_count_is_two_per_cell_less_the_collapsed_edges() {
    for d in [1, 2, 5, 8] {
        let mesh = teapot(d);
        assert_eq!(
            mesh.triangle_count(),
            (64 * d * d - 8 * d) as usize,
            "d = {d}"
        );
    }
    assert_eq!(teapot(10).triangle_count(), 6320);
    // Zero divisions are clamped to one.
    assert_eq!(teapot(0).triangle_count(), 56);
}

#[test]
fn no_nan_and_unit_normals() {
    for d in [1, 3, 6] {
        let mesh = teapot(d);
        assert_eq!(mesh.normals.len(), mesh.positions.len());
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(p.is_finite(), "{p}");
            assert!((n.length() - 1.0).abs() < 1e-5, "normal {n} at {p}");
        }
    }
}

#[test]
fn no_degenerate_triangles_and_indices_in_range() {
    let mesh = teapot(6);
    for t in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.indices[t];
        assert!(a != b && b != c && a != c);
        assert!((a.max(b).max(c) as usize) < mesh.positions.len());
        assert!(mesh.face_normal(t).length() > 0.0, "triangle {t}");
    }
}

#[test]
fn winding_agrees_with_vertex_normals() {
    let mesh = teapot(8);
    for t in 0..mesh.triangle_count() {
        let average: Vec3 = mesh.indices[t]
            .iter()
            .map(|&i| mesh.normals[i as usize])
            .sum();
        assert!(
            mesh.face_normal(t).dot(average) > 0.0,
            "triangle {t} {:?}",
            mesh.triangle(t)
        );
    }
}

#[test]
fn seams_are_welded_and_consistently_oriented() {
    // Each part is welded into one surface: an interior edge is used by two triangles in opposite
    // directions; only the openings stay boundary edges — the rim's inner lip, the lid's lower
    // edge, and both ends of the handle and the spout — each a loop of 4 patch edges: 16·d.
    let d = 6;
    let mesh = teapot(d);
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for &[a, b, c] in &mesh.indices {
        for e in [(a, b), (b, c), (c, a)] {
            *directed.entry(e).or_default() += 1;
        }
    }
    assert!(
        directed.values().all(|&n| n == 1),
        "an edge repeats its direction"
    );
    let boundary = directed
        .keys()
        .filter(|&&(a, b)| !directed.contains_key(&(b, a)))
        .count();
    assert_eq!(boundary, 16 * d as usize);
}

#[test]
fn body_normals_point_away_from_the_axis() {
    // Patches 4..12 are the body: every sample's normal leans away from the vertical axis.
    for patch in 4..12 {
        for i in 0..=8 {
            for j in 0..=8 {
                let (u, v) = (i as f64 / 8.0, j as f64 / 8.0);
                let p = eval(patch, u, v);
                let n = outward_normal(patch, u, v);
                let radial = DVec3::new(p.x, p.y, 0.0);
                assert!(n.dot(radial) > 0.0, "patch {patch} ({u}, {v})");
            }
        }
    }
    let mesh = teapot(8);
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        // Mesh vertices of the body's side, away from where handle and spout attach.
        let radius = (p.x * p.x + p.z * p.z).sqrt();
        if p.y > 0.5 && p.y < 2.3 && radius > 1.6 && radius < 2.01 && p.z.abs() > 0.7 {
            assert!(n.dot(Vec3::new(p.x, 0.0, p.z)) > 0.0, "{p}");
        }
    }
}

#[test]
fn poles_have_axis_normals() {
    let mesh = teapot(4);
    let apex = vertex_near(&mesh, Vec3::new(0.0, 3.15, 0.0)).expect("lid apex");
    assert!(
        mesh.normals[apex].distance(Vec3::Y) < 1e-5,
        "{}",
        mesh.normals[apex]
    );
    let base = vertex_near(&mesh, Vec3::ZERO).expect("bottom centre");
    assert!(
        mesh.normals[base].distance(-Vec3::Y) < 1e-5,
        "{}",
        mesh.normals[base]
    );
}

#[test]
fn points_match_hand_evaluated_bezier_values() {
    // At u = 1/2 the Bernstein weights are 1/8, 3/8, 3/8, 1/8.
    // Rim patch 0, column 0 (control points 0, 4, 8, 12): x = (1.4 + 3·1.3375 + 3·1.4375 + 1.5)/8,
    // z = (2.4 + 6·2.53125 + 2.4)/8 → y-up (1.403125, 2.4984375, 0).
    // Body patch 4, column 0 (12, 48, 52, 56): x = (1.5 + 3·1.75 + 3·2 + 2)/8 = 1.84375,
    // z = (2.4 + 3·1.875 + 3·1.35 + 0.9)/8 = 1.621875.
    // Body patch 4, row 0 (12..15) at v = 1/2: x = (1.5 + 3·1.5 + 3·0.84)/8 = 1.065,
    // y = −(3·0.84 + 3·1.5 + 1.5)/8 = −1.065, z = 2.4 → y-up (1.065, 2.4, 1.065).
    let mesh = teapot(4);
    for p in [
        Vec3::new(1.403125, 2.4984375, 0.0),
        Vec3::new(1.84375, 1.621875, 0.0),
        Vec3::new(1.065, 2.4, 1.065),
        Vec3::new(2.0, 0.9, 0.0),
        Vec3::new(-3.0, 1.8, 0.0),
    ] {
        assert!(vertex_near(&mesh, p).is_some(), "no vertex at {p}");
    }
    // The normal at body patch 4 (1/2, 0): ∂P/∂u = 3·(¼(0.25, 0, −0.525) + ½(0.25, 0, −0.525)
    // + ¼(0, 0, −0.45)) = (0.5625, 0, −1.51875); ∂P/∂v points along −y, so the outward normal
    // is ∝ (1.51875, 0, 0.5625) z-up = (1.51875, 0.5625, 0) y-up.
    let i = vertex_near(&mesh, Vec3::new(1.84375, 1.621875, 0.0)).unwrap();
    let expected = Vec3::new(1.51875, 0.5625, 0.0).normalize();
    assert!(
        mesh.normals[i].distance(expected) < 1e-5,
        "{}",
        mesh.normals[i]
    );
}

#[test]
fn bounds_match_the_control_hull() {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for patch in PATCHES {
        for i in patch {
            let p = DVec3::from_array(VERTICES[i as usize]);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    // Newell's hull, z up: x −3..3.525, y −2..2, z 0..3.15.
    assert_eq!(
        (lo, hi),
        (DVec3::new(-3.0, -2.0, 0.0), DVec3::new(3.525, 2.0, 3.15))
    );
    let (min, max) = teapot(12).bounds().unwrap();
    // A Bézier patch lies inside its control hull; where the hull's extreme is a patch corner
    // (handle's back (−3, 1.8), body's widest circle ±2, base 0, lid apex 3.15) the surface
    // reaches it. The spout's lip bulges to x ≈ 3.34, inside the hull's 3.525.
    let eps = 1e-5;
    assert!(
        (min - Vec3::new(-3.0, 0.0, -2.0)).abs().max_element() < eps,
        "{min}"
    );
    assert!(
        (max.y - 3.15).abs() < eps && (max.z - 2.0).abs() < eps,
        "{max}"
    );
    assert!(max.x > 3.2 && max.x < 3.525, "{max}");
}

#[test]
fn divisions_are_clamped() {
    assert_eq!(clamp_divisions(0), 1);
    assert_eq!(clamp_divisions(u32::MAX), MAX_DIVISIONS);
}
