//! The words of a mesh's vertex and index buffers, in the layout each shading mode draws:
//! positions, normals (unit or as they are), texture coordinates after their texture
//! matrices and colours, written straight into mapped memory in parallel chunks; and the
//! per-corner layout of flat shading lit at the centroid.

use glam::DVec3;

use crate::scene::Mesh;
use crate::scene::texture::Texture;

/// Unit normal in `f64` (zero stays zero), so normals of any length upload as unit vectors.
fn unit(n: glam::Vec3) -> [f32; 3] {
    let d = n.as_dvec3();
    let len = d.length();
    let u = if len > 0.0 && len.is_finite() {
        d / len
    } else {
        DVec3::ZERO
    };
    u.as_vec3().to_array()
}

/// The textures whose coordinates the vertices carry, each after its own texture matrix.
#[derive(Debug, Clone, Copy, Default)]
pub struct VertexTextures<'a> {
    pub diffuse: Option<&'a Texture>,
    pub opacity: Option<&'a Texture>,
}

/// Words per vertex in an indexed layout ([`write_vertices`]): position and normal, two
/// texture coordinates per texture in `textures`, and the RGBA colour with `colors`.
pub fn words_per_vertex(textures: VertexTextures, colors: bool) -> usize {
    let uvs = [textures.diffuse, textures.opacity]
        .iter()
        .flatten()
        .count();
    6 + 2 * uvs + if colors { 4 } else { 0 }
}

/// Vertices written per parallel task: enough to outweigh a task's cost, few enough that
/// both threads get work for meshes of some 10k vertices.
const CHUNK: usize = 1 << 13;

/// The vertex words of an indexed draw into `out` (4 bytes a word, [`words_per_vertex`]
/// words a vertex; the buffer's mapped memory, written once without a copy in between), the
/// vertices in drawing numbering: new vertex `k` is `mesh`'s vertex `vertices[k]` (see
/// [`super::vertex_order::cache_friendly`]). Each vertex is its position, its normal as a unit
/// vector or as it is without `GL_NORMALIZE` (`normalize` false, where its length is part of
/// the lighting), with a diffuse texture in `textures` its texture coordinates after the
/// texture matrix ([`Texture::transform`], as OpenGL transforms them per vertex), then with an
/// opacity texture the coordinates after that texture's own matrix (a second texture unit's,
/// in OpenGL terms), and with `colors` its RGBA colour. Written in parallel chunks.
pub fn write_vertices(
    mesh: &Mesh,
    vertices: &[u32],
    normalize: bool,
    textures: VertexTextures,
    colors: Option<&[glam::Vec4]>,
    out: &mut [u8],
) {
    use rayon::prelude::*;
    let stride = words_per_vertex(textures, colors.is_some()) * 4;
    let uv_textures = [textures.diffuse, textures.opacity];
    let write = |v: usize, dst: &mut [u8]| {
        // At most position, normal, two texture coordinate pairs and a colour.
        let mut words = [0f32; 14];
        words[..3].copy_from_slice(&mesh.positions[v].to_array());
        let n = mesh.normals[v];
        words[3..6].copy_from_slice(&if normalize { unit(n) } else { n.to_array() });
        let mut k = 6;
        if textures.diffuse.is_some() || textures.opacity.is_some() {
            let uv = mesh.uvs.as_ref().map(|u| u[v]).unwrap_or_default();
            for t in uv_textures.iter().flatten() {
                words[k..k + 2].copy_from_slice(&t.transform(uv).to_array());
                k += 2;
            }
        }
        if let Some(cs) = colors {
            words[k..k + 4].copy_from_slice(&cs[v].to_array());
        }
        for (d, w) in dst.chunks_exact_mut(4).zip(words) {
            d.copy_from_slice(&w.to_bits().to_ne_bytes());
        }
    };
    out[..vertices.len() * stride]
        .par_chunks_mut(stride * CHUNK)
        .zip(vertices.par_chunks(CHUNK))
        .for_each(|(out, vs)| {
            for (dst, &v) in out.chunks_exact_mut(stride).zip(vs) {
                write(v as usize, dst);
            }
        });
}

/// The index list of an indexed draw into `out` (4 bytes an index), in parallel chunks. Flat
/// shading from the last vertex (OpenGL's default; `last_first`) draws each triangle
/// `(a, b, c)` as `(c, a, b)`, which keeps its winding and makes `c` Vulkan's provoking
/// (first) vertex.
pub fn write_indices(triangles: &[[u32; 3]], last_first: bool, out: &mut [u8]) {
    use rayon::prelude::*;
    out[..triangles.len() * 12]
        .par_chunks_mut(12 * CHUNK)
        .zip(triangles.par_chunks(CHUNK))
        .for_each(|(out, ts)| {
            for (dst, &[a, b, c]) in out.chunks_exact_mut(12).zip(ts) {
                let corners = if last_first { [c, a, b] } else { [a, b, c] };
                for (d, i) in dst.chunks_exact_mut(4).zip(corners) {
                    d.copy_from_slice(&i.to_ne_bytes());
                }
            }
        });
}

/// Vertex words and index list for flat shading lit at the centroid with the face normal:
/// every corner gets its own vertex carrying the geometric face normal and the triangle's
/// centroid, where the colour is lit once, then the texture coordinates as in
/// [`write_vertices`] and with `colors` the mean of the three corners' colours.
pub fn face_vertex_data(
    mesh: &Mesh,
    textures: VertexTextures,
    colors: Option<&[glam::Vec4]>,
) -> (Vec<u32>, Vec<u32>) {
    let bits = |v: [f32; 3]| v.map(f32::to_bits);
    let st = |v: usize| {
        let uv = mesh.uvs.as_ref().map(|u| u[v]).unwrap_or_default();
        [textures.diffuse, textures.opacity]
            .map(|t| t.map(|t| t.transform(uv).to_array().map(f32::to_bits)))
            .into_iter()
            .flatten()
            .flatten()
    };
    let rgba = |c: glam::Vec4| c.to_array().map(f32::to_bits);
    let mut words = Vec::with_capacity(mesh.indices.len() * 27);
    for t in 0..mesh.indices.len() {
        let corners = mesh.triangle(t);
        let [a, b, c] = corners.map(|p| p.as_dvec3());
        let normal = (b - a).cross(c - a);
        let centroid = ((a + b + c) / 3.0).as_vec3();
        let mean = colors.map(|cs| {
            let sum: glam::DVec4 = mesh.indices[t]
                .iter()
                .map(|&v| cs[v as usize].as_dvec4())
                .sum();
            (sum / 3.0).as_vec4()
        });
        for (k, p) in corners.into_iter().enumerate() {
            words.extend(bits(p.to_array()));
            words.extend(bits(unit(normal.as_vec3())));
            words.extend(bits(centroid.to_array()));
            words.extend(st(mesh.indices[t][k] as usize));
            words.extend(mean.map(rgba).into_iter().flatten());
        }
    }
    let indices = (0..mesh.indices.len() as u32 * 3).collect();
    (words, indices)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives;
    use crate::scene::texture::{ColorSpace, Sampler, TextureImage};
    use glam::{Vec2, Vec4};
    use std::sync::Arc;

    fn texture(scale: [f32; 2], offset: [f32; 2], rotation: f32) -> Texture {
        let image = TextureImage::new("t.png".into(), ColorSpace::Srgb, 1, 1, vec![255; 4]);
        Texture {
            image: Arc::new(image),
            sampler: Sampler::default(),
            uv_set: 0,
            uv_scale: scale,
            uv_offset: offset,
            uv_rotation: rotation,
        }
    }

    fn words(bytes: &[u8]) -> Vec<u32> {
        bytes
            .chunks_exact(4)
            .map(|w| u32::from_ne_bytes(w.try_into().unwrap()))
            .collect()
    }

    /// Every vertex and index lands where the draw reads it, across several parallel chunks,
    /// for each layout: the words built one vertex at a time from the mesh.
    #[test]
    fn vertices_and_indices_are_written_in_drawing_order() {
        let mut mesh = primitives::uv_sphere(140, 140, 1.0);
        assert!(mesh.positions.len() > 2 * CHUNK);
        for (i, n) in mesh.normals.iter_mut().enumerate() {
            *n *= 1.0 + (i % 3) as f32;
        }
        mesh.uvs = Some(
            (0..mesh.positions.len())
                .map(|i| Vec2::new(i as f32 * 1e-4, 0.5))
                .collect(),
        );
        let colors: Vec<Vec4> = (0..mesh.positions.len())
            .map(|i| Vec4::new(i as f32, 0.25, 0.5, 1.0))
            .collect();
        let (diffuse, opacity) = (
            texture([2.0, 3.0], [0.5, -1.0], 0.3),
            texture([1.0; 2], [0.0; 2], 0.0),
        );
        let (vertices, triangles) = super::super::vertex_order::cache_friendly(&mesh);
        for (textures, colors, normalize) in [
            (VertexTextures::default(), None, true),
            (VertexTextures::default(), None, false),
            (
                VertexTextures {
                    diffuse: Some(&diffuse),
                    opacity: None,
                },
                Some(&colors[..]),
                true,
            ),
            (
                VertexTextures {
                    diffuse: Some(&diffuse),
                    opacity: Some(&opacity),
                },
                Some(&colors[..]),
                false,
            ),
        ] {
            let stride = words_per_vertex(textures, colors.is_some());
            let mut out = vec![0u8; vertices.len() * stride * 4 + 8];
            write_vertices(&mesh, &vertices, normalize, textures, colors, &mut out);
            let mut expected = Vec::new();
            for &v in &vertices {
                let v = v as usize;
                let n = mesh.normals[v];
                let n = if normalize {
                    n.as_dvec3().normalize().as_vec3()
                } else {
                    n
                };
                let uv = mesh.uvs.as_ref().unwrap()[v];
                expected.extend(mesh.positions[v].to_array());
                expected.extend(n.to_array());
                for t in [textures.diffuse, textures.opacity].into_iter().flatten() {
                    expected.extend(t.transform(uv).to_array());
                }
                expected.extend(colors.map(|c| c[v].to_array()).into_iter().flatten());
            }
            assert_eq!(expected.len(), vertices.len() * stride);
            let expected: Vec<u32> = expected.into_iter().map(f32::to_bits).collect();
            let written = words(&out);
            assert_eq!(written[..expected.len()], expected[..]);
            // Nothing past the vertices is touched (mapped memory can be larger).
            assert_eq!(written[expected.len()..], [0, 0]);
        }
        for last_first in [false, true] {
            let mut out = vec![0u8; triangles.len() * 12];
            write_indices(&triangles, last_first, &mut out);
            let expected: Vec<u32> = triangles
                .iter()
                .flat_map(|&[a, b, c]| if last_first { [c, a, b] } else { [a, b, c] })
                .collect();
            assert_eq!(words(&out), expected);
        }
    }
}
