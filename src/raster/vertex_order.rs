//! Triangle and vertex order for lavapipe's vertex cache. Mesa's draw module shades the
//! vertices of an indexed draw in segments through a small direct-mapped cache keyed by index,
//! so a vertex is shaded again whenever its triangles are far apart in the index list or its
//! index collides with another's. Drawing triangles in Tipsify order keeps neighbours
//! together, and numbering vertices by first use keeps the indices of a neighbourhood distinct
//! in the cache. For a 1M-triangle UV sphere (row-by-row order) with 8 lights this cut the
//! frame's CPU time by about a quarter (190-200 ms to 145-150 ms); with one light, where
//! vertex shading is cheap, it made no measurable difference. A Morton order of triangle
//! centroids saved only about half as much.
//!
//! Each triangle keeps its corners in order (winding and provoking vertex are unchanged); only
//! the order in which triangles are drawn changes, which the depth test makes invisible except
//! where two triangles of one object cover a pixel at exactly the same depth.

use crate::scene::Mesh;

/// Cache size Tipsify aims at (vertices). On lavapipe, 16, 32 and 64 gave the same frame time
/// for the 1M-triangle sphere with 8 lights (within noise).
const CACHE_SIZE: u32 = 32;

/// New vertex `k` is old vertex `.0[k]`; `.1` holds the triangles in drawing order, in the new
/// numbering (see [`cache_friendly`]).
pub type VertexOrder = (Vec<u32>, Vec<[u32; 3]>);

/// Triangle order by Tipsify (Sander, Nehab and Barczak, "Fast triangle reordering for vertex
/// locality and reduced overdraw", SIGGRAPH 2007): fan out around one vertex at a time, next
/// the recently used vertex with triangles left that will still be in a cache of
/// `CACHE_SIZE`, and on a dead end the most recent vertex with triangles left. Each vertex's
/// triangles left and cache time stamp sit side by side (one cache line for both) as `u32`s.
fn tipsify(mesh: &Mesh) -> Vec<u32> {
    let n = mesh.positions.len();
    let tris = &mesh.indices;
    // Vertex -> triangles (compressed rows).
    let mut start = vec![0u32; n + 1];
    for &i in tris.iter().flatten() {
        start[i as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    // Per vertex: [triangles left, time stamp in the cache].
    let mut state: Vec<[u32; 2]> = (0..n).map(|v| [start[v + 1] - start[v], 0]).collect();
    let mut fill = start[..n].to_vec();
    let mut adjacent = vec![0u32; tris.len() * 3];
    for (t, tri) in tris.iter().enumerate() {
        for &i in tri {
            let f = &mut fill[i as usize];
            adjacent[*f as usize] = t as u32;
            *f += 1;
        }
    }
    drop(fill);
    let mut emitted = vec![false; tris.len()];
    let mut dead_ends: Vec<u32> = Vec::with_capacity(tris.len() * 3);
    let mut order = Vec::with_capacity(tris.len());
    let (mut time, mut cursor) = (CACHE_SIZE + 1, 0usize);
    let mut fan = tris.first().map(|t| t[0] as usize);
    let mut candidates: Vec<u32> = Vec::new();
    while let Some(f) = fan {
        candidates.clear();
        for &t in &adjacent[start[f] as usize..start[f + 1] as usize] {
            let done = &mut emitted[t as usize];
            if *done {
                continue;
            }
            *done = true;
            order.push(t);
            for &v in &tris[t as usize] {
                dead_ends.push(v);
                candidates.push(v);
                let [live, stamp] = &mut state[v as usize];
                *live -= 1;
                if time - *stamp > CACHE_SIZE {
                    *stamp = time;
                    time += 1;
                }
            }
        }
        // The candidate that stays in the cache longest once its triangles are drawn.
        let mut best: Option<usize> = None;
        let mut best_priority = -1i64;
        for &v in &candidates {
            let [live, stamp] = state[v as usize];
            if live > 0 {
                let age = i64::from(time - stamp);
                let priority = if age + 2 * i64::from(live) <= i64::from(CACHE_SIZE) {
                    age
                } else {
                    0
                };
                if priority > best_priority {
                    best_priority = priority;
                    best = Some(v as usize);
                }
            }
        }
        fan = best.or_else(|| {
            while let Some(d) = dead_ends.pop() {
                if state[d as usize][0] > 0 {
                    return Some(d as usize);
                }
            }
            while cursor < n {
                if state[cursor][0] > 0 {
                    return Some(cursor);
                }
                cursor += 1;
            }
            None
        });
    }
    order
}

/// The mesh's triangles reordered ([`tipsify`]) and renumbered by first use: `(vertices,
/// triangles)` where new vertex `k` is old vertex `vertices[k]` and `triangles` index the new
/// numbering. Vertices no triangle uses are left out. Indices must be in range (see
/// `gpu_scene::check_mesh`).
pub fn cache_friendly(mesh: &Mesh) -> VertexOrder {
    let order = tipsify(mesh);
    let mut new_id = vec![u32::MAX; mesh.positions.len()];
    let mut vertices = Vec::with_capacity(mesh.positions.len());
    let mut triangles = Vec::with_capacity(order.len());
    for &t in &order {
        let mut renumbered = [0u32; 3];
        for (new, &old) in renumbered.iter_mut().zip(&mesh.indices[t as usize]) {
            let id = &mut new_id[old as usize];
            if *id == u32::MAX {
                *id = vertices.len() as u32;
                vertices.push(old);
            }
            *new = *id;
        }
        triangles.push(renumbered);
    }
    (vertices, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives;

    /// Tipsify and the renumbering as first written (session 10), before the `u32` state.
    fn reference(mesh: &Mesh) -> VertexOrder {
        const CACHE: i64 = 32;
        let n = mesh.positions.len();
        let mut start = vec![0u32; n + 1];
        for &i in mesh.indices.iter().flatten() {
            start[i as usize + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut adjacent = vec![0u32; mesh.indices.len() * 3];
        for (t, tri) in mesh.indices.iter().enumerate() {
            for &i in tri {
                adjacent[fill[i as usize] as usize] = t as u32;
                fill[i as usize] += 1;
            }
        }
        let mut live: Vec<i64> = (0..n).map(|v| (start[v + 1] - start[v]) as i64).collect();
        let mut stamp = vec![0i64; n];
        let mut emitted = vec![false; mesh.indices.len()];
        let mut dead_ends: Vec<u32> = Vec::new();
        let mut order = Vec::new();
        let (mut time, mut cursor) = (CACHE + 1, 0usize);
        let mut fan = mesh.indices.first().map(|t| t[0] as usize);
        let mut candidates: Vec<u32> = Vec::new();
        while let Some(f) = fan {
            candidates.clear();
            for &t in &adjacent[start[f] as usize..start[f + 1] as usize] {
                if emitted[t as usize] {
                    continue;
                }
                emitted[t as usize] = true;
                order.push(t);
                for &v in &mesh.indices[t as usize] {
                    dead_ends.push(v);
                    candidates.push(v);
                    live[v as usize] -= 1;
                    if time - stamp[v as usize] > CACHE {
                        stamp[v as usize] = time;
                        time += 1;
                    }
                }
            }
            let mut best: Option<usize> = None;
            let mut best_priority = -1;
            for &v in &candidates {
                let v = v as usize;
                if live[v] > 0 {
                    let age = time - stamp[v];
                    let priority = if age + 2 * live[v] <= CACHE { age } else { 0 };
                    if priority > best_priority {
                        best_priority = priority;
                        best = Some(v);
                    }
                }
            }
            fan = best.or_else(|| {
                while let Some(d) = dead_ends.pop() {
                    if live[d as usize] > 0 {
                        return Some(d as usize);
                    }
                }
                while cursor < n {
                    if live[cursor] > 0 {
                        return Some(cursor);
                    }
                    cursor += 1;
                }
                None
            });
        }
        let mut new_id = vec![u32::MAX; n];
        let mut vertices = Vec::new();
        let triangles = order
            .iter()
            .map(|&t| {
                mesh.indices[t as usize].map(|i| {
                    let id = &mut new_id[i as usize];
                    if *id == u32::MAX {
                        *id = vertices.len() as u32;
                        vertices.push(i);
                    }
                    *id
                })
            })
            .collect();
        (vertices, triangles)
    }

    #[test]
    fn the_same_order_as_fanning_then_renumbering() {
        // A sphere (poles: long fans), a cube (separate corners per face), a shuffled grid
        // with unused vertices and a fan whose hub is used by every triangle.
        let mut shuffled = primitives::uv_sphere(9, 13, 1.0);
        let k = shuffled.indices.len();
        for t in 0..k {
            shuffled.indices.swap(t, (t * 7919 + 13) % k);
        }
        shuffled.positions.extend([glam::Vec3::ONE; 5]);
        shuffled.normals.extend([glam::Vec3::Y; 5]);
        let mut fan = primitives::uv_sphere(3, 40, 1.0);
        fan.indices = (1..60).map(|i| [0, i, i + 1]).collect();
        for mesh in [
            primitives::uv_sphere(24, 48, 1.0),
            primitives::cube(1.0),
            shuffled,
            fan,
            Mesh::default(),
        ] {
            assert_eq!(cache_friendly(&mesh), reference(&mesh));
        }
    }

    #[test]
    fn same_triangles_same_corners_in_order() {
        let mesh = primitives::uv_sphere(10, 20, 1.0);
        let (vertices, triangles) = cache_friendly(&mesh);
        assert_eq!(triangles.len(), mesh.indices.len());
        let mut before: Vec<[u32; 3]> = mesh.indices.clone();
        let mut after: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| vertices[i as usize]))
            .collect();
        before.sort_unstable();
        after.sort_unstable();
        assert_eq!(before, after);
        // First use numbering: the first triangle is (0, 1, 2) and indices only grow by one.
        assert_eq!(triangles[0], [0, 1, 2]);
        let mut next = 0;
        for &i in triangles.iter().flatten() {
            assert!(i <= next);
            next = next.max(i + 1);
        }
        assert_eq!(next as usize, vertices.len());
    }
}
