//! The Utah teapot, tessellated from Martin Newell's 32 bicubic Bézier patches (the data, with
//! its origin, is in `teapot/data.rs`).
//!
//! [`teapot`] samples each patch on a `(divisions + 1)²` grid, takes positions and analytic
//! normals from the patch and its derivatives (in `f64`), welds coincident samples within each
//! part of the teapot so smooth shading shows no seams, and drops the triangles that collapse
//! where a patch edge is a single point (the lid's apex and the bottom's centre).
//!
//! Conventions: y up (Newell's data is z up; we map `(x, y, z) → (x, z, −y)`, a rotation), the
//! spout along +x and the handle along −x, front faces wound counter-clockwise and facing out.
//! Size: Newell's units unchanged — body radius 2, rim radius 1.5, base at y = 0, lid apex at
//! y = 3.15, x from −3 (handle) to about 3.34 (spout). Scale by about 1/3 for a unit-sized pot.
//! No UVs: the patches' parameters are not continuous across the welded seams.

mod data;
#[cfg(test)]
mod tests;

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use super::mesh::Mesh;
use data::{PATCHES, VERTICES};

/// Finest tessellation accepted: 64·256² ≈ 4.2 M triangles. Larger requests are clamped.
pub const MAX_DIVISIONS: u32 = 256;

/// Parts (half-open patch ranges) whose patches meet along shared edges. Samples are welded
/// within a part only, so the handle's end that touches the body at (−2, 0.9, 0) stays a
/// separate vertex with its own normal.
const PARTS: [&[(usize, usize)]; 4] = [
    // Rim, body and bottom.
    &[(0, 12), (28, 32)],
    // Handle.
    &[(12, 16)],
    // Spout.
    &[(16, 20)],
    // Lid.
    &[(20, 28)],
];

/// Samples closer than this (in Newell's units) are one vertex.
const WELD_DISTANCE: f64 = 1e-7;

/// The teapot with `divisions` segments along each patch edge (clamped to `1..=MAX_DIVISIONS`).
///
/// It has exactly `64·d² − 8·d` triangles for `d` divisions: two per grid cell of the 32
/// patches, less one per cell along the 8 collapsed patch edges (lid top 20–23, bottom 28–31).
pub fn teapot(divisions: u32) -> Mesh {
    let d = clamp_divisions(divisions);
    let mut mesh = Mesh::default();
    let mut normal_sums: Vec<DVec3> = Vec::new();
    for part in PARTS {
        let mut welder = Welder::default();
        for &(start, end) in part.iter() {
            for patch in start..end {
                tessellate_patch(patch, d, &mut welder, &mut mesh, &mut normal_sums);
            }
        }
    }
    mesh.normals = normal_sums
        .iter()
        .map(|n| to_y_up(n.normalize_or(DVec3::Z)))
        .collect();
    mesh
}

fn clamp_divisions(divisions: u32) -> u32 {
    if divisions > MAX_DIVISIONS {
        log::warn!("teapot: {divisions} divisions clamped to {MAX_DIVISIONS}");
    }
    divisions.clamp(1, MAX_DIVISIONS)
}

/// Samples one patch, welds its samples into `mesh` and appends its non-degenerate triangles.
fn tessellate_patch(
    patch: usize,
    d: u32,
    welder: &mut Welder,
    mesh: &mut Mesh,
    normal_sums: &mut Vec<DVec3>,
) {
    let n = d as usize + 1;
    let mut grid = vec![0u32; n * n];
    for i in 0..n {
        for j in 0..n {
            let (u, v) = (i as f64 / d as f64, j as f64 / d as f64);
            let p = eval(patch, u, v);
            let normal = outward_normal(patch, u, v);
            let index = welder.weld(p, mesh, normal_sums);
            normal_sums[index as usize] += normal;
            grid[i * n + j] = index;
        }
    }
    for i in 0..d as usize {
        for j in 0..d as usize {
            let a = grid[i * n + j];
            let b = grid[(i + 1) * n + j];
            let c = grid[(i + 1) * n + j + 1];
            let e = grid[i * n + j + 1];
            // The outward normal is ∂P/∂v × ∂P/∂u: this winding is counter-clockwise from outside.
            for tri in [[a, c, b], [a, e, c]] {
                if tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2] {
                    mesh.indices.push(tri);
                }
            }
        }
    }
}

/// Merges samples of one part that lie within [`WELD_DISTANCE`], hashing them on a grid whose
/// cells are much larger than that distance (neighbouring cells are searched too).
#[derive(Default)]
struct Welder {
    cells: HashMap<[i64; 3], Vec<(DVec3, u32)>>,
}

impl Welder {
    const CELL: f64 = 1e-4;

    fn weld(&mut self, p: DVec3, mesh: &mut Mesh, normal_sums: &mut Vec<DVec3>) -> u32 {
        let key = (p / Self::CELL).floor().as_i64vec3().to_array();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let k = [key[0] + dx, key[1] + dy, key[2] + dz];
                    if let Some(found) = self.cells.get(&k).and_then(|c| {
                        c.iter()
                            .find(|(q, _)| q.distance(p) < WELD_DISTANCE)
                            .map(|&(_, i)| i)
                    }) {
                        return found;
                    }
                }
            }
        }
        let index = mesh.positions.len() as u32;
        mesh.positions.push(to_y_up(p));
        normal_sums.push(DVec3::ZERO);
        self.cells.entry(key).or_default().push((p, index));
        index
    }
}

/// Newell's z-up coordinates → ours (y up), a rotation by −90° about x.
fn to_y_up(p: DVec3) -> Vec3 {
    Vec3::new(p.x as f32, p.z as f32, -p.y as f32)
}

/// Cubic Bernstein polynomials at `t`.
fn bernstein(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t]
}

/// Derivatives of the cubic Bernstein polynomials at `t`.
fn bernstein_derivative(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * s * t,
        6.0 * s * t - 3.0 * t * t,
        3.0 * t * t,
    ]
}

/// `Σ_ij a_i(u) b_j(v) P_ij` over patch `patch`'s control points (z up).
fn combine(patch: usize, a: [f64; 4], b: [f64; 4]) -> DVec3 {
    let mut sum = DVec3::ZERO;
    for (i, ai) in a.iter().enumerate() {
        for (j, bj) in b.iter().enumerate() {
            let cp = VERTICES[PATCHES[patch][4 * i + j] as usize];
            sum += ai * bj * DVec3::from_array(cp);
        }
    }
    sum
}

/// Position of `patch` at `(u, v)`; `u` runs along the rows, `v` along the columns (z up).
fn eval(patch: usize, u: f64, v: f64) -> DVec3 {
    combine(patch, bernstein(u), bernstein(v))
}

/// Unit outward normal `∂P/∂v × ∂P/∂u` at `(u, v)` (z up).
///
/// Where a patch edge collapses to a point one derivative vanishes there. Near such an edge
/// (say `u = 0`, where `∂P/∂v = 0`) `∂P/∂v ≈ u · ∂²P/∂u∂v`, so the limit normal is
/// `∂²P/∂u∂v × ∂P/∂u`; likewise with the roles swapped, and with a sign flip at `u = 1` or `v = 1`.
/// If both first derivatives vanish, the normal is taken slightly inside the patch.
fn outward_normal(patch: usize, u: f64, v: f64) -> DVec3 {
    let (bu, bv) = (bernstein(u), bernstein(v));
    let (du_basis, dv_basis) = (bernstein_derivative(u), bernstein_derivative(v));
    let mut pu = combine(patch, du_basis, bv);
    let mut pv = combine(patch, bu, dv_basis);
    let tiny = 1e-9;
    if pu.length() < tiny || pv.length() < tiny {
        let puv = combine(patch, du_basis, dv_basis);
        if pv.length() < tiny {
            pv = if u < 0.5 { puv } else { -puv };
        }
        if pu.length() < tiny {
            pu = if v < 0.5 { puv } else { -puv };
        }
    }
    let n = pv.cross(pu);
    if n.length() > tiny {
        return n.normalize();
    }
    let inside = |t: f64| if t < 0.5 { t + 1e-4 } else { t - 1e-4 };
    let (u2, v2) = (inside(u), inside(v));
    let pu = combine(patch, bernstein_derivative(u2), bernstein(v2));
    let pv = combine(patch, bernstein(u2), bernstein_derivative(v2));
    pv.cross(pu).normalize_or(DVec3::Z)
}
