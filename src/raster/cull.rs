//! Face culling where it provably changes nothing: the faces of a closed mesh that face away
//! from the viewer are always behind one that faces it, so the depth test hides them anyway.
//! Culling them saves lavapipe half its triangle setup, binning and rasterization (about half
//! the frame for a 1M-triangle sphere). OpenGL's references do not cull; this only skips work.
//!
//! A mesh qualifies when
//! * it is closed and consistently oriented: after welding corners with bit-identical positions,
//!   every directed edge `(a, b)` of a non-degenerate triangle occurs once and `(b, a)` once
//!   (identical positions transform to identical window positions, so the rasterizer leaves
//!   no cracks between the triangles of such an edge);
//! * every vertex lies beyond the near plane (`w > 0` and `z > -w` in GL clip space): the
//!   near plane opens no hole into the inside, and the eye is outside the mesh;
//! * its signed volume is not zero, which gives its orientation.
//!
//! Along any view ray the first surface hit is then where the ray enters the volume, a face
//! turned towards the viewer. Which window-space winding that is follows from the sign of the
//! volume and of `det(projection · modelview)` (the Jacobian of the projective map has the
//! sign of the matrix's determinant where `w > 0`): for an outward mesh under OpenGL's usual
//! projection (`det < 0`) the hidden faces are the back faces; under a mirroring transform
//! they are the front faces.

use glam::{DMat4, DVec3, DVec4, Vec3};

use crate::scene::Mesh;

/// Which window-space faces of an object are hidden by the object itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HiddenFaces {
    /// None provably: draw every triangle.
    None,
    /// The back faces (clockwise in the window): cull them.
    Back,
    /// The front faces (a mirroring transform): cull them.
    Front,
}

/// Position bits with -0 folded into +0, for exact welding.
fn key(p: glam::Vec3) -> [u32; 3] {
    (p + glam::Vec3::ZERO).to_array().map(f32::to_bits)
}

/// True when `p` is strictly beyond the near plane of `mvp` (GL clip space).
fn point_beyond_near_plane(mvp: DMat4, p: DVec3) -> bool {
    let c: DVec4 = mvp * p.extend(1.0);
    // A relative margin keeps vertices that only rounding puts in front out.
    c.w > 0.0 && c.z + c.w > 1e-9 * c.w.abs() && c.is_finite()
}

/// True when every vertex is strictly beyond the near plane of `mvp` (GL clip space).
fn beyond_near_plane(mesh: &Mesh, mvp: DMat4) -> bool {
    mesh.positions
        .iter()
        .all(|p| point_beyond_near_plane(mvp, p.as_dvec3()))
}

/// Welded vertex ids, one per position: the smallest index with the same position bits.
/// Found by sorting (position bits, index) packed in a `u128`, which is several times faster
/// than hashing or a comparator sort for a million vertices. Ids that are indices keep the
/// locality of the mesh's own numbering, which [`closed`] relies on.
fn weld(mesh: &Mesh) -> Vec<u32> {
    let mut order: Vec<u128> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let [x, y, z] = key(p).map(u128::from);
            x << 96 | y << 64 | z << 32 | i as u128
        })
        .collect();
    order.sort_unstable();
    let mut ids = vec![0u32; mesh.positions.len()];
    let mut first = 0;
    for (k, packed) in order.iter().enumerate() {
        let i = (packed & 0xffff_ffff) as u32;
        if k == 0 || order[k - 1] >> 32 != packed >> 32 {
            first = i;
        }
        ids[i as usize] = first;
    }
    ids
}

/// The welded corners of each triangle that covers pixels (two corners welded together: a
/// degenerate triangle, left out).
fn solid_triangles<'a>(mesh: &'a Mesh, ids: &'a [u32]) -> impl Iterator<Item = [u32; 3]> + 'a {
    mesh.indices
        .iter()
        .map(|t| t.map(|i| ids[i as usize]))
        .filter(|&[a, b, c]| a != b && b != c && c != a)
}

/// Closed and consistently oriented (see the module comment): every undirected edge occurs
/// exactly twice, once each way. The edges are bucketed by their smaller vertex by counting
/// (each entry the larger vertex and a bit for the direction), and each small bucket is
/// sorted: it must hold pairs `(w, rising)`, `(w, falling)` with no `w` twice. With welded ids
/// that follow the mesh's numbering the buckets are filled almost in order: about 6x faster
/// for a 1M-triangle sphere than sorting the 3M edges (whose random welded ids made the same
/// bucketing no faster in session 11).
fn closed(mesh: &Mesh, ids: &[u32]) -> bool {
    let n = ids.len();
    // Entries carry an index and a bit in a u32; no mesh is that large, and "not closed" only
    // means no culling.
    if n >= 1 << 31 {
        return false;
    }
    let mut start = vec![0u32; n + 1];
    let (mut rising, mut falling) = (0usize, 0usize);
    for [a, b, c] in solid_triangles(mesh, ids) {
        for (u, v) in [(a, b), (b, c), (c, a)] {
            start[u.min(v) as usize + 1] += 1;
            if u < v {
                rising += 1;
            } else {
                falling += 1;
            }
        }
    }
    if rising == 0 || rising != falling {
        return false;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start[..n].to_vec();
    let mut entries = vec![0u32; rising + falling];
    for [a, b, c] in solid_triangles(mesh, ids) {
        for (u, v) in [(a, b), (b, c), (c, a)] {
            let f = &mut fill[u.min(v) as usize];
            entries[*f as usize] = u.max(v) << 1 | u32::from(u > v);
            *f += 1;
        }
    }
    (0..n).all(|v| {
        let bucket = &mut entries[start[v] as usize..start[v + 1] as usize];
        bucket.sort_unstable();
        bucket.len().is_multiple_of(2)
            && bucket.chunks_exact(2).enumerate().all(|(k, pair)| {
                let w = pair[0] >> 1;
                pair[0] & 1 == 0
                    && pair[1] == pair[0] | 1
                    && (k == 0 || bucket[2 * k - 1] >> 1 != w)
            })
    })
}

/// Six times the signed volume (positive for faces wound counter-clockwise seen from outside).
fn signed_volume(mesh: &Mesh) -> f64 {
    let Some(origin) = mesh.positions.first().map(|p| p.as_dvec3()) else {
        return 0.0;
    };
    let at = |i: u32| mesh.positions[i as usize].as_dvec3() - origin;
    mesh.indices
        .iter()
        .map(|&[a, b, c]| at(a).dot(at(b).cross(at(c))))
        .sum()
}

/// What culling needs to know of a mesh whatever the camera: whether it is closed and
/// consistently oriented with a usable signed volume, and that volume's sign. Computed once
/// per mesh and kept by the renderer's mesh cache.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshShape {
    /// Six times the signed volume when the mesh qualifies (closed, volume finite and not 0).
    volume: Option<f64>,
    /// The least and greatest corner of the mesh's bounding box, when it qualifies.
    bounds: Option<[DVec3; 2]>,
}

impl MeshShape {
    pub fn of(mesh: &Mesh) -> Self {
        let unusable = Self {
            volume: None,
            bounds: None,
        };
        if mesh.indices.is_empty() {
            return unusable;
        }
        let volume = signed_volume(mesh);
        if volume == 0.0 || !volume.is_finite() || !closed(mesh, &weld(mesh)) {
            return unusable;
        }
        let (lo, hi) = mesh
            .positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        Self {
            volume: Some(volume),
            bounds: Some([lo.as_dvec3(), hi.as_dvec3()]),
        }
    }

    /// True when all eight corners of the bounding box are beyond the near plane of `mvp`.
    /// Then so is every vertex: `w` and `z + w` are affine in the position, so their least
    /// value over the box is at a corner (and `w > 0` there makes the margin affine too). This
    /// spares the per-frame loop over the vertices of a mesh seen whole (4 ms of a 1M-triangle
    /// sphere's frame in the viewer); a box the near plane cuts falls back to that loop.
    fn box_beyond_near_plane(&self, mvp: DMat4) -> bool {
        let Some([lo, hi]) = self.bounds else {
            return false;
        };
        (0..8).all(|k: u32| {
            let pick = |axis: u32, lo: f64, hi: f64| if k >> axis & 1 == 0 { lo } else { hi };
            let corner = DVec3::new(
                pick(0, lo.x, hi.x),
                pick(1, lo.y, hi.y),
                pick(2, lo.z, hi.z),
            );
            point_beyond_near_plane(mvp, corner)
        })
    }
}

/// The faces of `mesh` that its own front faces hide, drawn with `mvp` (model → GL clip).
#[cfg(test)]
pub fn hidden_faces(mesh: &Mesh, mvp: DMat4) -> HiddenFaces {
    hidden_faces_of(mesh, &MeshShape::of(mesh), mvp)
}

/// [`hidden_faces`] with the mesh's [`MeshShape`] (the renderer's mesh cache keeps it).
pub fn hidden_faces_of(mesh: &Mesh, shape: &MeshShape, mvp: DMat4) -> HiddenFaces {
    let Some(volume) = shape.volume else {
        return HiddenFaces::None;
    };
    let det = mvp.determinant();
    if det == 0.0 || !det.is_finite() {
        return HiddenFaces::None;
    }
    if !shape.box_beyond_near_plane(mvp) && !beyond_near_plane(mesh, mvp) {
        return HiddenFaces::None;
    }
    // OpenGL's projections have det < 0: an outward mesh then hides its back faces.
    if (volume < 0.0) == (det < 0.0) {
        HiddenFaces::Front
    } else {
        HiddenFaces::Back
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives;
    use glam::{DVec3, Mat4};

    fn camera(eye: DVec3, mirror: bool) -> DMat4 {
        let view =
            glam::camera::rh::view::look_at_mat4(eye.as_vec3(), glam::Vec3::ZERO, glam::Vec3::Y);
        let proj = glam::camera::rh::proj::opengl::perspective(45f32.to_radians(), 1.0, 0.1, 100.0);
        let model = if mirror {
            Mat4::from_scale(glam::Vec3::new(-1.0, 1.0, 1.0))
        } else {
            Mat4::IDENTITY
        };
        (proj * view * model).as_dmat4()
    }

    #[test]
    fn closed_sphere_seen_from_outside_hides_its_back_faces() {
        let sphere = primitives::uv_sphere(12, 24, 1.0);
        let mvp = camera(DVec3::new(0.0, 0.0, 5.0), false);
        assert_eq!(hidden_faces(&sphere, mvp), HiddenFaces::Back);
        // A mirroring transform turns the outside clockwise: the front faces are the hidden ones.
        let mirrored = camera(DVec3::new(0.0, 0.0, 5.0), true);
        assert_eq!(hidden_faces(&sphere, mirrored), HiddenFaces::Front);
    }

    #[test]
    fn inward_winding_swaps_the_hidden_side() {
        let mut sphere = primitives::uv_sphere(12, 24, 1.0);
        for t in &mut sphere.indices {
            t.swap(1, 2);
        }
        let mvp = camera(DVec3::new(0.0, 0.0, 5.0), false);
        assert_eq!(hidden_faces(&sphere, mvp), HiddenFaces::Front);
    }

    #[test]
    fn nothing_is_culled_when_the_inside_can_show() {
        let sphere = primitives::uv_sphere(12, 24, 1.0);
        // Eye inside the sphere, and eye outside but with the near plane cutting it.
        assert_eq!(
            hidden_faces(&sphere, camera(DVec3::ZERO + 0.1, false)),
            HiddenFaces::None
        );
        assert_eq!(
            hidden_faces(&sphere, camera(DVec3::new(0.0, 0.0, 1.05), false)),
            HiddenFaces::None
        );
        // An open bowl shows its inside.
        let bowl = primitives::open_sphere(12, 24, 1.0, 50.0);
        assert_eq!(
            hidden_faces(&bowl, camera(DVec3::new(0.0, 0.0, 5.0), false)),
            HiddenFaces::None
        );
        // A crack: the seam's duplicate of vertex (5, 0), moved by one ulp, no longer welds.
        let mut cracked = primitives::uv_sphere(12, 24, 1.0);
        let seam = 5 * 25 + 24;
        assert_eq!(cracked.positions[seam], cracked.positions[5 * 25]);
        cracked.positions[seam].x = f32::from_bits(cracked.positions[seam].x.to_bits() + 1);
        assert_eq!(
            hidden_faces(&cracked, camera(DVec3::new(0.0, 0.0, 5.0), false)),
            HiddenFaces::None
        );
    }

    /// A sphere seen whole is decided by its box's corners, without the vertex loop; where the
    /// near plane cuts the box but not the sphere (an eye on the box's diagonal, outside the
    /// sphere), the vertices still decide, and the sphere is culled.
    #[test]
    fn the_bounding_box_decides_only_when_the_near_plane_misses_it() {
        let sphere = primitives::uv_sphere(12, 24, 1.0);
        let shape = MeshShape::of(&sphere);
        let far = camera(DVec3::new(0.0, 0.0, 5.0), false);
        assert!(shape.box_beyond_near_plane(far));
        let diagonal = camera(DVec3::splat(1.5 / 3f64.sqrt()), false);
        assert!(!shape.box_beyond_near_plane(diagonal));
        assert!(beyond_near_plane(&sphere, diagonal));
        assert_eq!(hidden_faces(&sphere, diagonal), HiddenFaces::Back);
    }

    /// With the box's shortcut, every camera gets what the vertex loop alone gives: eyes at
    /// distances from inside the sphere to far away, in every direction.
    #[test]
    fn the_box_shortcut_agrees_with_testing_every_vertex() {
        let sphere = primitives::uv_sphere(10, 20, 1.0);
        let shape = MeshShape::of(&sphere);
        let mut state = 0x2545_f491_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut shortcut, mut culled, mut kept) = (0, 0, 0);
        for _ in 0..2000 {
            let dir = DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let eye = dir * (0.5 + 4.0 * next());
            // look_at needs an up vector off the view axis.
            if dir.cross(DVec3::Y).length() < 1e-3 {
                continue;
            }
            let mvp = camera(eye, false);
            let want = if beyond_near_plane(&sphere, mvp) {
                HiddenFaces::Back
            } else {
                HiddenFaces::None
            };
            assert_eq!(hidden_faces_of(&sphere, &shape, mvp), want, "eye {eye}");
            shortcut += usize::from(shape.box_beyond_near_plane(mvp));
            match want {
                HiddenFaces::Back => culled += 1,
                _ => kept += 1,
            }
        }
        // All three cases occur: decided by the box, culled by the vertices, not culled.
        assert!(
            shortcut > 100 && culled > shortcut && kept > 100,
            "{shortcut} {culled} {kept}"
        );
    }

    #[test]
    fn closed_means_every_edge_once_each_way() {
        let is_closed = |m: &Mesh| closed(m, &weld(m));
        // The cube's faces have their own corners: closed only once welded.
        assert!(is_closed(&primitives::cube(1.0)));
        assert!(is_closed(&primitives::uv_sphere(6, 8, 1.0)));
        let mut holed = primitives::uv_sphere(6, 8, 1.0);
        holed.indices.remove(5);
        assert!(!is_closed(&holed));
        let mut flipped = primitives::uv_sphere(6, 8, 1.0);
        flipped.indices[5].swap(1, 2);
        assert!(!is_closed(&flipped));
        assert!(!is_closed(&Mesh::default()));
    }

    /// The module comment's definition counted directly: weld by position bits in a hash map,
    /// then every directed edge of a non-degenerate triangle once, and its reverse once.
    fn closed_by_counting(mesh: &Mesh) -> bool {
        use std::collections::HashMap;
        let mut welded = HashMap::new();
        let ids: Vec<usize> = mesh
            .positions
            .iter()
            .map(|&p| {
                let next = welded.len();
                *welded.entry(key(p)).or_insert(next)
            })
            .collect();
        let mut edges: HashMap<(usize, usize), u32> = HashMap::new();
        for t in &mesh.indices {
            let [a, b, c] = t.map(|i| ids[i as usize]);
            if a == b || b == c || c == a {
                continue;
            }
            for e in [(a, b), (b, c), (c, a)] {
                *edges.entry(e).or_default() += 1;
            }
        }
        !edges.is_empty()
            && edges
                .iter()
                .all(|(&(u, v), &k)| k == 1 && edges.get(&(v, u)) == Some(&1))
    }

    #[test]
    fn bucketed_edges_agree_with_counting_them() {
        let sphere = || primitives::uv_sphere(7, 11, 1.0);
        let mut meshes = vec![
            primitives::cube(1.0),
            sphere(),
            primitives::open_sphere(7, 11, 1.0, 40.0),
            Mesh::default(),
        ];
        // Holes, a flipped triangle, a duplicate, a degenerate triangle added (still closed).
        for t in [0, 5, 40, 100] {
            let mut m = sphere();
            m.indices.remove(t);
            meshes.push(m);
            let mut m = sphere();
            m.indices[t].swap(0, 2);
            meshes.push(m);
            let mut m = sphere();
            m.indices.push(m.indices[t]);
            meshes.push(m);
        }
        let mut degenerate = sphere();
        degenerate.indices.push([3, 3, 4]);
        meshes.push(degenerate);
        // A second sphere with one edge's corners moved onto an edge of the first: that edge
        // now has four triangles (and the moved corners open cracks).
        let mut glued = sphere();
        let other = sphere();
        let base = glued.positions.len() as u32;
        let [a, b, _] = glued.indices[30];
        glued
            .positions
            .extend(other.positions.iter().map(|p| *p + glam::Vec3::X * 3.0));
        glued.normals.extend(other.normals.iter().copied());
        glued
            .indices
            .extend(other.indices.iter().map(|t| t.map(|i| i + base)));
        let [c, d, _] = other.indices[30].map(|i| i + base);
        glued.positions[c as usize] = glued.positions[a as usize];
        glued.positions[d as usize] = glued.positions[b as usize];
        meshes.push(glued);
        let answers: Vec<bool> = meshes.iter().map(closed_by_counting).collect();
        for (i, m) in meshes.iter().enumerate() {
            assert_eq!(closed(m, &weld(m)), answers[i], "mesh {i}");
        }
        // Both answers occur, so the comparison can fail either way.
        assert!(answers.contains(&true) && answers.contains(&false));
    }

    #[test]
    fn duplicated_triangles_are_not_closed() {
        let mut sphere = primitives::uv_sphere(6, 8, 1.0);
        let t = sphere.indices[3];
        sphere.indices.push(t);
        let mvp = camera(DVec3::new(0.0, 0.0, 5.0), false);
        assert_eq!(hidden_faces(&sphere, mvp), HiddenFaces::None);
    }
}
