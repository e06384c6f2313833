//! Generated vertex normals with a crease angle, as Blender's auto smooth: two faces that share
//! an edge are smooth across it when the angle between their normals is at most the crease;
//! the corners around a position are grouped into fans joined by smooth edges (a union-find
//! over corners), and each fan becomes one vertex carrying the corner-angle-weighted average of
//! its faces' normals (Thürmer and Wüthrich 1998, so that a cube's corner gets (1, 1, 1)/√3
//! however its faces are split into triangles). Face normals and angles are computed in f64.

use std::collections::HashMap;

use glam::{DVec3, Vec2, Vec3};

use super::Mesh;

/// Non-manifold edges (more than two faces) compare each face with this many following it, so
/// that a hostile file with one edge shared by a million faces stays linear.
const EDGE_WINDOW: usize = 8;

/// Two normals within this of the crease's cosine count as within it (rounding of f32
/// positions: coplanar faces are smooth at crease 0).
const COS_SLACK: f64 = 1e-9;

/// The normal given to a vertex that no face with an area uses.
const FALLBACK: Vec3 = Vec3::Z;

pub(super) struct Generated {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Option<Vec<Vec2>>,
    pub colors: Option<Vec<glam::Vec4>>,
    pub indices: Vec<[u32; 3]>,
}

pub(super) fn generate(mesh: &Mesh, crease_deg: f32) -> Generated {
    let tris = &mesh.indices;
    let pos = |v: u32| mesh.positions[v as usize].as_dvec3();
    // Unit face normals; `None` for a face without area (or with non-finite corners).
    let face: Vec<Option<DVec3>> = tris
        .iter()
        .map(|&[a, b, c]| {
            let n = (pos(b) - pos(a)).cross(pos(c) - pos(a));
            let len = n.length();
            (len > 0.0 && len.is_finite()).then(|| n / len)
        })
        .collect();
    let position_id = weld(&mesh.positions);
    let pid = |v: u32| position_id[v as usize];

    let mut sets = UnionFind::new(tris.len() * 3);
    let cos_crease = if crease_deg >= 180.0 {
        -1.0
    } else {
        (crease_deg.max(0.0) as f64).to_radians().cos()
    };
    // Every edge of a face with area, by its two position ids, sorted so that the faces of one
    // edge are together.
    let mut edges: Vec<((u32, u32), u32)> = Vec::with_capacity(tris.len() * 3);
    for (t, tri) in tris.iter().enumerate() {
        if face[t].is_none() {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (pid(tri[k]), pid(tri[(k + 1) % 3]));
            edges.push(((a.min(b), a.max(b)), t as u32));
        }
    }
    edges.sort_unstable();
    let corner_at = |t: u32, p: u32| -> usize {
        let k = (0..3)
            .find(|&k| pid(tris[t as usize][k]) == p)
            .expect("the edge's position is a corner of its face");
        t as usize * 3 + k
    };
    for run in edges.chunk_by(|x, y| x.0 == y.0) {
        let (a, b) = run[0].0;
        for (i, &(_, f)) in run.iter().enumerate() {
            for &(_, g) in run.iter().skip(i + 1).take(EDGE_WINDOW) {
                let (nf, ng) = (face[f as usize].unwrap(), face[g as usize].unwrap());
                if nf.dot(ng) >= cos_crease - COS_SLACK {
                    sets.union(corner_at(f, a), corner_at(g, a));
                    sets.union(corner_at(f, b), corner_at(g, b));
                }
            }
        }
    }

    // Each fan's normal: its faces' normals weighted by the corner angle.
    // Indexed by each fan's root corner (its smallest, which belongs to a face with area).
    let mut sum = vec![DVec3::ZERO; tris.len() * 3];
    for (t, tri) in tris.iter().enumerate() {
        let Some(n) = face[t] else { continue };
        for k in 0..3 {
            let p = pos(tri[k]);
            let angle = (pos(tri[(k + 1) % 3]) - p).angle_between(pos(tri[(k + 2) % 3]) - p);
            let weight = if angle.is_finite() { angle } else { 0.0 };
            sum[sets.find(t * 3 + k)] += weight * n;
        }
    }
    let fan_normal = |root: usize| -> Vec3 {
        // Faces that cancel out (crease 180 across a fold) fall back on the root's face.
        let first = face[root / 3].expect("a fan's root corner is on a face with area");
        sum[root].try_normalize().unwrap_or(first).as_vec3()
    };

    // A vertex keeps its index for the first fan that uses it; other fans get copies.
    let mut out = Generated {
        positions: mesh.positions.clone(),
        normals: vec![FALLBACK; mesh.positions.len()],
        uvs: mesh.uvs.clone(),
        colors: mesh.colors.clone(),
        indices: tris.clone(),
    };
    let mut used = vec![false; mesh.positions.len()];
    let mut vertex_of: HashMap<(u32, usize), u32> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        if face[t].is_none() {
            continue;
        }
        for (k, &v) in tri.iter().enumerate() {
            let root = sets.find(t * 3 + k);
            let index = *vertex_of.entry((v, root)).or_insert_with(|| {
                if !std::mem::replace(&mut used[v as usize], true) {
                    out.normals[v as usize] = fan_normal(root);
                    v
                } else {
                    out.positions.push(mesh.positions[v as usize]);
                    if let Some(uvs) = out.uvs.as_mut() {
                        let uv = uvs[v as usize];
                        uvs.push(uv);
                    }
                    if let Some(colors) = out.colors.as_mut() {
                        let c = colors[v as usize];
                        colors.push(c);
                    }
                    out.normals.push(fan_normal(root));
                    (out.positions.len() - 1) as u32
                }
            });
            out.indices[t][k] = index;
        }
    }
    // Faces without area keep their original indices: each corner then has the normal of the
    // vertex's first fan, or the fallback.
    out
}

/// An id per vertex, equal for vertices at the same position (−0 and +0 alike).
fn weld(positions: &[Vec3]) -> Vec<u32> {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    positions
        .iter()
        .map(|p| {
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect()
}

struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        let mut root = x;
        while self.parent[root] as usize != root {
            root = self.parent[root] as usize;
        }
        while self.parent[x] as usize != root {
            let next = self.parent[x] as usize;
            self.parent[x] = root as u32;
            x = next;
        }
        root
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // The smaller root wins: fans are then numbered by their first corner.
            self.parent[ra.max(rb)] = ra.min(rb) as u32;
        }
    }
}
