//! Built-in meshes, the classic lighting test objects: UV sphere (and its open bowl), icosphere,
//! plane grid, cube and cylinder. All are centred on the origin, wind counter-clockwise seen
//! from outside (the front), and carry unit normals; all but the icosphere carry UVs.
//!
//! Parameters are clamped to the smallest mesh that makes sense (a sphere needs 2 stacks and 3
//! slices), so these never fail; scene files reject such values before calling.

use std::collections::HashMap;
use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use super::Mesh;

/// A UV sphere like `gluSphere` around the +y axis: `stacks` bands from the north pole (+y)
/// to the south pole and `slices` wedges, vertex `(i, j)` at polar angle `θ = π i / stacks`
/// and azimuth `φ = 2π j / slices` at `(sin θ cos φ, cos θ, −sin θ sin φ)`. Each ring, poles
/// included, has `slices + 1` vertices (the seam is duplicated for UVs; `u = j / slices`,
/// `v = 1 − i / stacks`) and the degenerate triangles at the poles are left out:
/// `(stacks + 1)(slices + 1)` vertices and `2 slices (stacks − 1)` triangles.
///
/// Vertex and triangle order are those of the OpenGL references' meshes
/// (`shared/refs/gl/meshes/sphere_*.obj`), so flat shading picks the same provoking vertices.
pub fn uv_sphere(stacks: u32, slices: u32, radius: f32) -> Mesh {
    open_sphere(stacks, slices, radius, 0.0)
}

/// A UV sphere that starts at polar angle `theta_min_deg` from +y instead of at the north
/// pole: for `theta_min_deg > 0` an open bowl with a round hole at the top, the test surface
/// for two-sided lighting (`shared/refs/gl/meshes/bowl_24x48_open50.obj` is
/// `open_sphere(24, 48, 1.0, 50.0)`). The `stacks` bands span `theta_min_deg..180°`.
pub fn open_sphere(stacks: u32, slices: u32, radius: f32, theta_min_deg: f32) -> Mesh {
    let (stacks, slices) = (stacks.max(2), slices.max(3));
    let theta_min = (theta_min_deg as f64)
        .to_radians()
        .clamp(0.0, std::f64::consts::PI * 0.999);
    let closed_top = theta_min == 0.0;
    let mut mesh = Mesh {
        uvs: Some(Vec::new()),
        colors: None,
        ..Mesh::default()
    };
    // Computed in f64 and rounded once, as the references' generator does.
    for i in 0..=stacks {
        let t = i as f64 / stacks as f64;
        let theta = theta_min + (std::f64::consts::PI - theta_min) * t;
        for j in 0..=slices {
            let phi = std::f64::consts::TAU * (j % slices) as f64 / slices as f64;
            let n = if (i == 0 && closed_top) || i == stacks {
                Vec3::new(0.0, if i == 0 { 1.0 } else { -1.0 }, 0.0)
            } else {
                let (st, ct) = theta.sin_cos();
                // Exact zeros where the trigonometry leaves rounding dust (cos 90° = 6e-17).
                let snap = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
                glam::DVec3::new(snap(st * phi.cos()), snap(ct), snap(-st * phi.sin())).as_vec3()
            };
            mesh.positions.push(n * radius);
            mesh.normals.push(n);
            push_uv(
                &mut mesh,
                Vec2::new(j as f32 / slices as f32, 1.0 - t as f32),
            );
        }
    }
    let ring = slices + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * ring + j; // upper ring
            let b = a + ring; // lower ring
            if i != stacks - 1 {
                mesh.indices.push([a, b, b + 1]);
            }
            if i != 0 || !closed_top {
                mesh.indices.push([a, b + 1, a + 1]);
            }
        }
    }
    mesh
}

/// An icosphere: an icosahedron whose triangles are split in four `subdivisions` times, every
/// new vertex pushed out onto the sphere. `10·4ⁿ + 2` vertices, `20·4ⁿ` triangles; no UVs.
/// Subdivisions are clamped to 8 (1.3 M triangles).
pub fn icosphere(subdivisions: u32, radius: f32) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from_array(*p).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions.min(8) {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = (positions[a as usize] + positions[b as usize]).normalize();
                positions.push(p);
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh {
        normals: positions.clone(),
        positions: positions.into_iter().map(|p| p * radius).collect(),
        uvs: None,
        colors: None,
        indices: faces,
    }
}

/// A flat grid in the xz plane facing +y (a floor), `size` on each side, split into
/// `cells_x × cells_z` squares of two triangles: `(cells_x + 1)(cells_z + 1)` vertices, x
/// varying fastest from `(−size/2, 0, −size/2)`, and `2 cells_x cells_z` triangles. UV (0, 0)
/// at the first vertex, (1, 1) at `(size/2, 0, size/2)`. A fine grid lets Gouraud shading
/// show a spotlight. Vertex and triangle order are those of the OpenGL references' mesh
/// (`shared/refs/gl/meshes/plane_128x128_size8.obj` is `plane(128, 128, 8.0)`).
pub fn plane(cells_x: u32, cells_z: u32, size: f32) -> Mesh {
    let (cx, cz) = (cells_x.max(1), cells_z.max(1));
    let mut mesh = Mesh {
        uvs: Some(Vec::new()),
        colors: None,
        ..Mesh::default()
    };
    for k in 0..=cz {
        for i in 0..=cx {
            let uv = Vec2::new(i as f32 / cx as f32, k as f32 / cz as f32);
            let xz = (uv - 0.5) * size;
            mesh.positions.push(Vec3::new(xz.x, 0.0, xz.y));
            mesh.normals.push(Vec3::Y);
            push_uv(&mut mesh, uv);
        }
    }
    let row = cx + 1;
    for k in 0..cz {
        for i in 0..cx {
            let a = k * row + i;
            mesh.indices.push([a, a + row, a + row + 1]);
            mesh.indices.push([a, a + row + 1, a + 1]);
        }
    }
    mesh
}

/// An axis-aligned cube with side `size`: six flat faces of four vertices each (24 vertices,
/// 12 triangles), so every face has its own normal.
pub fn cube(size: f32) -> Mesh {
    let h = size / 2.0;
    let mut mesh = Mesh {
        uvs: Some(Vec::new()),
        colors: None,
        ..Mesh::default()
    };
    // Each face: its normal and two in-plane axes (u, v) with u × v = normal.
    for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
        let u = if n.x != 0.0 {
            Vec3::Y
        } else if n.y != 0.0 {
            Vec3::Z
        } else {
            Vec3::X
        };
        let u = u * if n.x + n.y + n.z > 0.0 { 1.0 } else { -1.0 };
        let v = n.cross(u);
        let base = mesh.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.positions.push((n + u * su + v * sv) * h);
            mesh.normals.push(n);
            push_uv(&mut mesh, Vec2::new((su + 1.0) / 2.0, (sv + 1.0) / 2.0));
        }
        mesh.indices.push([base, base + 1, base + 2]);
        mesh.indices.push([base, base + 2, base + 3]);
    }
    mesh
}

/// A cylinder around the +y axis from `y = -height/2` to `height/2`, `segments` around. The
/// side has `2(segments + 1)` vertices (seam duplicated for UVs) and `2 segments` triangles,
/// with normals pointing away from the axis. `capped` adds two flat discs (a centre and a ring
/// of `segments` vertices each, `segments` triangles each). Uncapped, it is an open surface
/// whose inside shows back faces: the test object for two-sided lighting.
pub fn cylinder(segments: u32, radius: f32, height: f32, capped: bool) -> Mesh {
    let s = segments.max(3);
    let h = height / 2.0;
    let mut mesh = Mesh {
        uvs: Some(Vec::new()),
        colors: None,
        ..Mesh::default()
    };
    let dir = |k: u32| {
        let phi = TAU * k as f32 / s as f32;
        Vec3::new(phi.sin(), 0.0, phi.cos())
    };
    for k in 0..=s {
        let n = dir(k % s);
        let u = k as f32 / s as f32;
        for (y, v) in [(-h, 0.0), (h, 1.0)] {
            mesh.positions.push(n * radius + Vec3::Y * y);
            mesh.normals.push(n);
            push_uv(&mut mesh, Vec2::new(u, v));
        }
    }
    for k in 0..s {
        let (b0, t0, b1, t1) = (2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3);
        mesh.indices.push([b0, b1, t1]);
        mesh.indices.push([b0, t1, t0]);
    }
    if capped {
        for (y, n) in [(h, Vec3::Y), (-h, -Vec3::Y)] {
            let centre = mesh.positions.len() as u32;
            mesh.positions.push(Vec3::Y * y);
            mesh.normals.push(n);
            push_uv(&mut mesh, Vec2::splat(0.5));
            for k in 0..s {
                let d = dir(k);
                mesh.positions.push(d * radius + Vec3::Y * y);
                mesh.normals.push(n);
                push_uv(&mut mesh, Vec2::new(0.5 + d.x / 2.0, 0.5 + d.z / 2.0));
            }
            for k in 0..s {
                let (a, b) = (centre + 1 + k, centre + 1 + (k + 1) % s);
                // Seen from +y the ring runs clockwise (+z towards +x), so the top disc takes
                // (centre, b, a) and the bottom one the opposite.
                mesh.indices.push(if n.y > 0.0 {
                    [centre, a, b]
                } else {
                    [centre, b, a]
                });
            }
        }
    }
    mesh
}

fn push_uv(mesh: &mut Mesh, uv: Vec2) {
    if let Some(uvs) = mesh.uvs.as_mut() {
        uvs.push(uv);
    }
}
