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
//! Tipsify is meshoptimizer's (`meshopt::optimize_vertex_cache_fifo`, the same algorithm and
//! the same order as the hand-written one it replaced, at the same speed), run on runs of
//! [`CHUNK_TRIANGLES`] consecutive triangles in parallel: on the first upload of a big mesh it
//! is the longest step. The runs depend only on the triangle count, never on the threads, so
//! the order is deterministic; a fan never crosses from one run into the next, which costs a
//! few vertices shaded twice at each seam (for the 1M sphere the cache misses per triangle of
//! a simulated 32-entry FIFO rise from 0.548 to 0.552; the mesh's own order: 1.003).
//!
//! Each triangle keeps its corners in order (winding and provoking vertex are unchanged); only
//! the order in which triangles are drawn changes, which the depth test makes invisible except
//! where two triangles of one object cover a pixel at exactly the same depth.

use rayon::prelude::*;

use crate::scene::Mesh;

/// Cache size Tipsify aims at (vertices). On lavapipe, 16, 32 and 64 gave the same frame time
/// for the 1M-triangle sphere with 8 lights (within noise).
const CACHE_SIZE: u32 = 32;

/// Triangles ordered apart from their neighbours in the index list: big enough that the seams
/// cost nothing measurable and the per-run work over all vertices (meshoptimizer sizes its
/// tables by the vertex count) stays small, small enough that a 1M-triangle mesh keeps two
/// cores busy.
const CHUNK_TRIANGLES: usize = 1 << 17;

/// New vertex `k` is old vertex `.0[k]`; `.1` holds the triangles in drawing order, in the new
/// numbering (see [`cache_friendly`]).
pub type VertexOrder = (Vec<u32>, Vec<[u32; 3]>);

/// The mesh's triangles reordered by Tipsify (Sander, Nehab and Barczak, "Fast triangle
/// reordering for vertex locality and reduced overdraw", SIGGRAPH 2007) in runs of
/// [`CHUNK_TRIANGLES`], and renumbered by first use: `(vertices, triangles)` where new vertex
/// `k` is old vertex `vertices[k]` and `triangles` index the new numbering. Vertices no
/// triangle uses are left out. Indices must be in range (see `gpu_scene::check_mesh`).
pub fn cache_friendly(mesh: &Mesh) -> VertexOrder {
    cache_friendly_in_runs(mesh, CHUNK_TRIANGLES)
}

/// One run's triangles in Tipsify order. meshoptimizer's tables are sized by the vertex count,
/// so the run's indices are shifted to start at its smallest: for a mesh numbered with any
/// locality (rows, strips) the tables then fit the run, not the mesh (for the 1M sphere in
/// runs of 2^17 triangles about 1.5x faster than tables for all vertices).
fn tipsify_run(triangles: &[[u32; 3]]) -> Vec<u32> {
    let indices = triangles.as_flattened();
    let (Some(&low), Some(&high)) = (indices.iter().min(), indices.iter().max()) else {
        return Vec::new();
    };
    let shifted: Vec<u32> = indices.iter().map(|&i| i - low).collect();
    let mut order =
        meshopt::optimize_vertex_cache_fifo(&shifted, (high - low) as usize + 1, CACHE_SIZE);
    for i in &mut order {
        *i += low;
    }
    order
}

fn cache_friendly_in_runs(mesh: &Mesh, run: usize) -> VertexOrder {
    let n = mesh.positions.len();
    let runs: Vec<Vec<u32>> = mesh.indices.par_chunks(run).map(tipsify_run).collect();
    let mut new_id = vec![u32::MAX; n];
    let mut vertices = Vec::with_capacity(n);
    let mut triangles = Vec::with_capacity(mesh.indices.len());
    for tri in runs.iter().flat_map(|r| r.chunks_exact(3)) {
        let mut renumbered = [0u32; 3];
        for (new, &old) in renumbered.iter_mut().zip(tri) {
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

    /// Vertex shadings per triangle (ACMR) through a FIFO cache of `size` entries: 1 when no
    /// vertex is ever reused from the cache, about 0.5 at best for a closed grid.
    fn misses_per_triangle((_, triangles): &VertexOrder, size: usize) -> f64 {
        let mut cache = std::collections::VecDeque::new();
        let mut misses = 0;
        for &v in triangles.iter().flatten() {
            if !cache.contains(&v) {
                misses += 1;
                cache.push_back(v);
                if cache.len() > size {
                    cache.pop_front();
                }
            }
        }
        misses as f64 / triangles.len() as f64
    }

    /// Every triangle drawn exactly once, its corners in their own order (a rotated triangle
    /// is another array), and vertices numbered by first use.
    fn assert_same_triangles(mesh: &Mesh, (vertices, triangles): &VertexOrder) {
        assert_eq!(triangles.len(), mesh.indices.len());
        let mut before: Vec<[u32; 3]> = mesh.indices.clone();
        let mut after: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| vertices[i as usize]))
            .collect();
        before.sort_unstable();
        after.sort_unstable();
        assert_eq!(before, after);
        let mut next = 0;
        for &i in triangles.iter().flatten() {
            assert!(i <= next, "vertex {i} used before {next}");
            next = next.max(i + 1);
        }
        assert_eq!(next as usize, vertices.len());
    }

    /// A sphere (poles: long fans), a cube (separate corners per face), a shuffled sphere with
    /// unused vertices, a duplicated and a degenerate triangle, and a fan whose hub every
    /// triangle uses.
    fn meshes() -> Vec<Mesh> {
        let mut shuffled = primitives::uv_sphere(9, 13, 1.0);
        let k = shuffled.indices.len();
        for t in 0..k {
            shuffled.indices.swap(t, (t * 7919 + 13) % k);
        }
        shuffled.indices.push(shuffled.indices[5]);
        shuffled.indices.push([3, 3, 4]);
        shuffled.positions.extend([glam::Vec3::ONE; 5]);
        shuffled.normals.extend([glam::Vec3::Y; 5]);
        let mut fan = primitives::uv_sphere(3, 40, 1.0);
        fan.indices = (1..60).map(|i| [0, i, i + 1]).collect();
        vec![
            primitives::uv_sphere(24, 48, 1.0),
            primitives::cube(1.0),
            shuffled,
            fan,
            Mesh::default(),
        ]
    }

    #[test]
    fn same_triangles_same_corners_in_order() {
        for mesh in meshes() {
            // One run, and runs far smaller than the mesh (seams everywhere).
            for run in [CHUNK_TRIANGLES, 7, 1] {
                assert_same_triangles(&mesh, &cache_friendly_in_runs(&mesh, run));
            }
        }
        let sphere = primitives::uv_sphere(10, 20, 1.0);
        assert_eq!(cache_friendly(&sphere).1[0], [0, 1, 2]);
    }

    #[test]
    fn runs_keep_the_order_cache_friendly() {
        // The sphere's own row-by-row order shades each vertex about twice; Tipsify about once
        // (0.55 in one run, 0.60 in runs of 1000 triangles on this small sphere).
        let mesh = primitives::uv_sphere(60, 60, 1.0);
        let identity: VertexOrder = (
            (0..mesh.positions.len() as u32).collect(),
            mesh.indices.clone(),
        );
        assert!(misses_per_triangle(&identity, 32) > 0.95);
        for run in [usize::MAX, 1000] {
            let order = cache_friendly_in_runs(&mesh, run);
            let acmr = misses_per_triangle(&order, 32);
            assert!(acmr < 0.65, "{acmr} misses per triangle in runs of {run}");
        }
    }

    #[test]
    fn deterministic_whatever_the_threads() {
        let mesh = primitives::uv_sphere(40, 40, 1.0);
        let on = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| cache_friendly_in_runs(&mesh, 100))
        };
        let one = on(1);
        assert_eq!(one, on(2));
        assert_eq!(one, on(5));
        assert_eq!(one, cache_friendly_in_runs(&mesh, 100));
    }
}
