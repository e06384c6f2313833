//! What an upload keeps of a mesh for the next one, by mesh identity (the scene's `Arc<Mesh>`,
//! held here so that its address cannot be reused while cached): the range check, the
//! closed-mesh test behind culling ([`cull::MeshShape`]), the cache-friendly vertex order and
//! the vertex and index buffers of each vertex layout. A camera, light or material change then
//! uploads only the lights and per-object data; a mesh seen before costs only its near-plane
//! test. Entries the last upload did not use are dropped, so the cache holds one scene.
//!
//! Buffers are never written after creation, so scenes share them (`Arc`) safely.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;
use glam::Vec3;
use gpu_allocator::MemoryLocation;

use super::cluster_lights::Clusters;
use super::context::Context;
use super::cull::MeshShape;
use super::culled_clusters::FaceClusters;
use super::error::RasterError;
use super::light_reach;
use super::memory::Buffer;
use super::prelit;
use super::vertex_order::{self, VertexOrder};
use super::vertex_words::{self, VertexTextures};
use crate::scene::texture::Texture;
use crate::scene::{FlatSource, Mesh, Shading};

/// A mesh's vertices and indices on the GPU in one layout.
pub(crate) struct MeshBuffers {
    pub vertices: Buffer,
    pub indices: Buffer,
    /// Indices in `indices`.
    pub len: u32,
}

/// What decides a mesh's vertex words and index list (see [`vertex_words`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct Layout {
    /// Flat shading lit at the centroid with the face normal: three vertices a triangle.
    face_normals: bool,
    /// Flat shading from the last vertex: each triangle drawn as `(c, a, b)`.
    last_first: bool,
    normalize: bool,
    /// The texture matrix (scale, offset, rotation as bits) when the object is textured.
    uv: Option<[u32; 5]>,
    /// The opacity texture's matrix, when it has one (its coordinates follow the diffuse ones).
    opacity_uv: Option<[u32; 5]>,
    colors: bool,
}

/// What of a texture decides the coordinates its vertices carry: its texture matrix.
fn matrix_key(t: &Texture) -> [u32; 5] {
    let [sx, sy] = t.uv_scale;
    let [ox, oy] = t.uv_offset;
    [sx, sy, ox, oy, t.uv_rotation].map(f32::to_bits)
}

impl Layout {
    /// True when the index buffer draws the triangles in the mesh's cluster order (every
    /// layout but flat face-normal shading, which draws three fresh vertices a triangle).
    pub fn follows_order(&self) -> bool {
        !self.face_normals
    }

    pub fn new(
        shading: Shading,
        flat: FlatSource,
        normalize: bool,
        textures: VertexTextures,
        colors: bool,
    ) -> Self {
        let is_flat = shading == Shading::Flat;
        Self {
            face_normals: is_flat && flat == FlatSource::FaceNormal,
            last_first: is_flat && flat == FlatSource::LastVertex,
            normalize,
            uv: textures.diffuse.map(matrix_key),
            opacity_uv: textures.opacity.map(matrix_key),
            colors,
        }
    }
}

struct Entry {
    mesh: Arc<Mesh>,
    /// The upload that last used it.
    used: u64,
    /// `check_mesh` passed.
    checked: bool,
    shape: Option<MeshShape>,
    order: Option<Arc<VertexOrder>>,
    /// Model-space bounds, once asked for (see [`light_reach::model_bounds`]).
    bounds: Option<Option<(Vec3, Vec3)>>,
    /// The clusters of `order`, once asked for (see [`Clusters`]).
    clusters: Option<Arc<Clusters>>,
    /// The same clusters' faces, once asked for (see [`FaceClusters`]).
    face_clusters: Option<Arc<FaceClusters>>,
    buffers: HashMap<Layout, Arc<MeshBuffers>>,
}

/// The cache, owned by a [`Renderer`](super::Renderer).
#[derive(Default)]
pub(crate) struct MeshCache {
    entries: HashMap<usize, Entry>,
    upload: u64,
}

// Storage too: the compute lighting pass reads them (prelit.rs).
const VERTICES: vk::BufferUsageFlags = vk::BufferUsageFlags::from_raw(
    vk::BufferUsageFlags::VERTEX_BUFFER.as_raw() | vk::BufferUsageFlags::STORAGE_BUFFER.as_raw(),
);
const INDICES: vk::BufferUsageFlags = vk::BufferUsageFlags::INDEX_BUFFER;

/// The vertex and index buffers of an indexed layout in `order`, written straight into their
/// mapped memory (no vectors to copy from), vertices and indices side by side in parallel.
fn indexed_buffers(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    (vertices, triangles): &VertexOrder,
    layout: Layout,
    textures: VertexTextures,
    colors: Option<&[glam::Vec4]>,
) -> Result<MeshBuffers, RasterError> {
    let stride = vertex_words::words_per_vertex(textures, colors.is_some()) * 4;
    let size = |bytes: usize| bytes as u64;
    let mut vertex_buffer = Buffer::new(
        ctx,
        "vertices",
        size(vertices.len() * stride),
        VERTICES,
        MemoryLocation::CpuToGpu,
    )?;
    let mut index_buffer = Buffer::new(
        ctx,
        "indices",
        size(triangles.len() * 12),
        INDICES,
        MemoryLocation::CpuToGpu,
    )?;
    let (vertex_bytes, index_bytes) = (vertex_buffer.mapped_mut()?, index_buffer.mapped_mut()?);
    rayon::join(
        || {
            vertex_words::write_vertices(
                mesh,
                vertices,
                layout.normalize,
                textures,
                colors,
                vertex_bytes,
            )
        },
        || vertex_words::write_indices(triangles, layout.last_first, index_bytes),
    );
    vertex_buffer.sync_host(true)?;
    index_buffer.sync_host(true)?;
    Ok(MeshBuffers {
        vertices: vertex_buffer,
        indices: index_buffer,
        len: triangles.len() as u32 * 3,
    })
}

fn key(mesh: &Arc<Mesh>) -> usize {
    Arc::as_ptr(mesh) as usize
}

impl MeshCache {
    /// Starts an upload: entries used from now on are kept by [`MeshCache::finish`].
    pub fn begin(&mut self) {
        self.upload += 1;
    }

    /// Drops the entries the current upload did not use.
    pub fn finish(&mut self) {
        let upload = self.upload;
        self.entries.retain(|_, e| e.used == upload);
    }

    fn entry(&mut self, mesh: &Arc<Mesh>) -> &mut Entry {
        let upload = self.upload;
        let e = self.entries.entry(key(mesh)).or_insert_with(|| Entry {
            mesh: mesh.clone(),
            used: upload,
            checked: false,
            shape: None,
            order: None,
            bounds: None,
            clusters: None,
            face_clusters: None,
            buffers: HashMap::new(),
        });
        debug_assert!(Arc::ptr_eq(&e.mesh, mesh));
        e.used = upload;
        e
    }

    /// The mesh's model-space bounds, computed once.
    pub fn bounds(&mut self, mesh: &Arc<Mesh>) -> Option<(Vec3, Vec3)> {
        *self
            .entry(mesh)
            .bounds
            .get_or_insert_with(|| light_reach::model_bounds(mesh))
    }

    /// The mesh's clusters in the draw order of its indexed layouts, computed once; `None`
    /// before [`MeshCache::get`] made that order.
    pub fn clusters(&mut self, mesh: &Arc<Mesh>) -> Option<Arc<Clusters>> {
        let e = self.entry(mesh);
        let order = e.order.as_ref()?;
        let clusters = e
            .clusters
            .get_or_insert_with(|| Arc::new(Clusters::of(mesh, order)));
        Some(clusters.clone())
    }

    /// The faces of the same clusters, computed once; `None` before [`MeshCache::get`] made
    /// the order.
    pub fn face_clusters(&mut self, mesh: &Arc<Mesh>) -> Option<Arc<FaceClusters>> {
        let e = self.entry(mesh);
        let order = e.order.as_ref()?;
        let clusters = e
            .face_clusters
            .get_or_insert_with(|| Arc::new(FaceClusters::of(mesh, order, prelit::WORKGROUP)));
        Some(clusters.clone())
    }

    /// Runs `check` (the range check) once per mesh; only a pass is remembered.
    pub fn check(
        &mut self,
        mesh: &Arc<Mesh>,
        check: impl FnOnce() -> Result<(), RasterError>,
    ) -> Result<(), RasterError> {
        let e = self.entry(mesh);
        if !e.checked {
            check()?;
            e.checked = true;
        }
        Ok(())
    }

    /// The mesh's buffers in `layout` and, with `shape`, its closed-mesh test; what is not
    /// cached yet is computed (the two in parallel when both are missing).
    pub fn get(
        &mut self,
        ctx: &Arc<Context>,
        mesh: &Arc<Mesh>,
        layout: Layout,
        textures: VertexTextures,
        want_shape: bool,
    ) -> Result<(Arc<MeshBuffers>, Option<MeshShape>), RasterError> {
        let e = self.entry(mesh);
        let need_shape = want_shape && e.shape.is_none();
        let cached = e.buffers.get(&layout).cloned();
        let need_order = cached.is_none() && !layout.face_normals && e.order.is_none();
        let (shape, order) = match (need_shape, need_order) {
            (true, true) => {
                let (s, o) = rayon::join(
                    || MeshShape::of(mesh),
                    || vertex_order::cache_friendly(mesh),
                );
                (Some(s), Some(o))
            }
            (true, false) => (Some(MeshShape::of(mesh)), None),
            (false, true) => (None, Some(vertex_order::cache_friendly(mesh))),
            (false, false) => (None, None),
        };
        if let Some(s) = shape {
            e.shape = Some(s);
        }
        if let Some(o) = order {
            e.order = Some(Arc::new(o));
        }
        let buffers = match cached {
            Some(b) => b,
            None => {
                let textures = VertexTextures {
                    diffuse: textures.diffuse.filter(|_| layout.uv.is_some()),
                    opacity: textures.opacity.filter(|_| layout.opacity_uv.is_some()),
                };
                let colors = mesh.colors.as_deref().filter(|_| layout.colors);
                let b = Arc::new(if layout.face_normals {
                    let (vertices, indices) =
                        vertex_words::face_vertex_data(mesh, textures, colors);
                    MeshBuffers {
                        vertices: Buffer::with_words(ctx, "vertices", &vertices, VERTICES)?,
                        len: indices.len() as u32,
                        indices: Buffer::with_words(ctx, "indices", &indices, INDICES)?,
                    }
                } else {
                    let order = e
                        .order
                        .get_or_insert_with(|| Arc::new(vertex_order::cache_friendly(mesh)));
                    indexed_buffers(ctx, mesh, order, layout, textures, colors)?
                });
                e.buffers.insert(layout, b.clone());
                b
            }
        };
        Ok((buffers, e.shape.filter(|_| want_shape)))
    }

    /// Meshes cached.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
}
