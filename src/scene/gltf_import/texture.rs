//! glTF textures: `baseColorTexture` (× `baseColorFactor`, through the diffuse slot) and
//! `emissiveTexture` (× `emissiveFactor` × KHR_materials_emissive_strength), their samplers
//! (all of glTF's filters and wraps are OpenGL's), KHR_texture_transform's offset, scale and
//! rotation, and `alphaMode`: `MASK` with `alphaCutoff` becomes the cut-out; `BLEND`, which illum does not
//! draw, is treated as `MASK` at 0.5 with one warning. Images are PNG or JPEG, from a buffer
//! view, a `data:` URI or a file next to the document; each is decoded once per colour space.
//!
//! Texture coordinate sets: a material's textures read `TEXCOORD_0` or `TEXCOORD_1` (a
//! `texCoord`, or KHR_texture_transform's override), and the mesh keeps the one set they read as
//! its UVs, so a texture reads set 0 of the scene model and a mesh never carries a set nobody
//! reads. Refused by name: a set above 1, and a material whose base colour and emission
//! textures read different sets.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use super::data::{self, Document};
use crate::scene::SceneError;
use crate::scene::texture::{
    ColorSpace, MagFilter, MaterialTextures, MinFilter, Sampler, Texture, TextureImage, Wrap,
    decode_texture_image,
};

/// Decoded images by (image index, colour space).
pub(super) type ImageCache = HashMap<(usize, ColorSpace), Arc<TextureImage>>;

/// The textures and cut-out of glTF material `material` (`field` names it), or `None`.
pub(super) fn material_textures(
    doc: &Document,
    path: &Path,
    field: &str,
    material: &gltf::Material,
    cache: &mut ImageCache,
) -> Result<Option<Arc<MaterialTextures>>, SceneError> {
    let pbr = material.pbr_metallic_roughness();
    let diffuse = pbr
        .base_color_texture()
        .map(|info| {
            let at = format!("{field}.pbrMetallicRoughness.baseColorTexture");
            texture(doc, path, &at, &info, ColorSpace::Srgb, cache)
        })
        .transpose()?;
    let emission = material
        .emissive_texture()
        .map(|info| {
            let at = format!("{field}.emissiveTexture");
            texture(doc, path, &at, &info, ColorSpace::Srgb, cache)
        })
        .transpose()?;
    if let (Some(d), Some(e)) = (&diffuse, &emission)
        && d.1 != e.1
    {
        return Err(SceneError::invalid(
            path,
            format!("{field}.emissiveTexture.texCoord"),
            format!(
                "reads TEXCOORD_{} while baseColorTexture reads TEXCOORD_{}: illum keeps one \
                 texture coordinate set per mesh",
                e.1, d.1
            ),
        ));
    }
    let (diffuse, emission) = (diffuse.map(|t| t.0), emission.map(|t| t.0));
    let alpha_cutoff = match material.alpha_mode() {
        gltf::material::AlphaMode::Opaque => None,
        gltf::material::AlphaMode::Mask => Some(material.alpha_cutoff().unwrap_or(0.5)),
        gltf::material::AlphaMode::Blend => {
            log::warn!(
                "{}: {field}: alphaMode BLEND is not supported; drawn as MASK with cutoff 0.5",
                path.display()
            );
            Some(0.5)
        }
    };
    let t = MaterialTextures {
        diffuse,
        emission,
        opacity: None,
        env: Default::default(),
        alpha_cutoff,
    };
    Ok((!t.is_empty()).then(|| Arc::new(t)))
}

/// The texture coordinate set that `info` reads: its `texCoord`, or KHR_texture_transform's.
fn info_set(info: &gltf::texture::Info) -> u32 {
    let set = info.tex_coord();
    info.texture_transform()
        .and_then(|t| t.tex_coord())
        .unwrap_or(set)
}

/// The texture coordinate set that `material`'s drawn textures read (its base colour
/// texture's, else its emissive texture's; 0 without either). [`material_textures`] refuses
/// a material whose two read different sets.
pub(super) fn uv_set(material: &gltf::Material) -> u32 {
    let pbr = material.pbr_metallic_roughness();
    pbr.base_color_texture()
        .or_else(|| material.emissive_texture())
        .map_or(0, |info| info_set(&info))
}

/// The texture and the coordinate set it reads.
fn texture(
    doc: &Document,
    path: &Path,
    field: &str,
    info: &gltf::texture::Info,
    space: ColorSpace,
    cache: &mut ImageCache,
) -> Result<(Texture, u32), SceneError> {
    let (mut scale, mut offset, set) = ([1.0, 1.0], [0.0, 0.0], info_set(info));
    let mut rotation = 0.0;
    if let Some(t) = info.texture_transform() {
        scale = t.scale();
        offset = t.offset();
        rotation = t.rotation();
        if !rotation.is_finite() || !scale.iter().chain(&offset).all(|v| v.is_finite()) {
            return Err(SceneError::invalid(
                path,
                format!("{field}.extensions.KHR_texture_transform"),
                "a value is not a finite number",
            ));
        }
    }
    if set > 1 {
        return Err(SceneError::invalid(
            path,
            format!("{field}.texCoord"),
            format!("TEXCOORD_{set} is not supported: illum reads TEXCOORD_0 and TEXCOORD_1"),
        ));
    }
    let tex = info.texture();
    let image = image(doc, path, field, &tex.source(), space, cache)?;
    let texture = Texture {
        image,
        sampler: sampler(&tex.sampler()),
        // The mesh's UVs are this set (see the module's comment).
        uv_set: 0,
        uv_scale: scale,
        uv_offset: offset,
        uv_rotation: rotation,
    };
    Ok((texture, set))
}

/// glTF leaves an absent filter to the implementation: linear and trilinear, as Blender and
/// most viewers draw them.
fn sampler(s: &gltf::texture::Sampler) -> Sampler {
    use gltf::texture::{MagFilter as G, MinFilter as M, WrappingMode as W};
    let wrap = |w: W| match w {
        W::Repeat => Wrap::Repeat,
        W::ClampToEdge => Wrap::ClampToEdge,
        W::MirroredRepeat => Wrap::MirroredRepeat,
    };
    Sampler {
        mag_filter: match s.mag_filter() {
            Some(G::Nearest) => MagFilter::Nearest,
            _ => MagFilter::Linear,
        },
        min_filter: match s.min_filter() {
            Some(M::Nearest) => MinFilter::Nearest,
            Some(M::Linear) => MinFilter::Linear,
            Some(M::NearestMipmapNearest) => MinFilter::NearestMipmapNearest,
            Some(M::LinearMipmapNearest) => MinFilter::LinearMipmapNearest,
            Some(M::NearestMipmapLinear) => MinFilter::NearestMipmapLinear,
            Some(M::LinearMipmapLinear) | None => MinFilter::LinearMipmapLinear,
        },
        wrap_s: wrap(s.wrap_s()),
        wrap_t: wrap(s.wrap_t()),
    }
}

/// An image, decoded; errors are reported at `at` (the material's texture that uses it) and
/// name the image and its file.
fn image(
    doc: &Document,
    path: &Path,
    at: &str,
    image: &gltf::Image,
    space: ColorSpace,
    cache: &mut ImageCache,
) -> Result<Arc<TextureImage>, SceneError> {
    let key = (image.index(), space);
    if let Some(found) = cache.get(&key) {
        return Ok(found.clone());
    }
    let field = format!("images[{}]", image.index());
    let fail = |message: String| SceneError::invalid(path, at, format!("{field}: {message}"));
    let (bytes, source) = match image.source() {
        gltf::image::Source::Uri { uri, .. } => {
            let base = path.parent().unwrap_or(Path::new("."));
            let bytes = data::read_uri(path, base, &field, uri).map_err(|e| match e {
                SceneError::Io { path, source } => {
                    fail(format!("texture {}: {source}", path.display()))
                }
                other => other,
            })?;
            let name = if uri.starts_with("data:") {
                path.to_path_buf()
            } else {
                base.join(uri)
            };
            (bytes, name)
        }
        gltf::image::Source::View { view, .. } => {
            let buffer = doc
                .buffers
                .get(view.buffer().index())
                .ok_or_else(|| fail(format!("buffer {} is missing", view.buffer().index())))?;
            let range = view.offset()..view.offset().saturating_add(view.length());
            let bytes = buffer.get(range).ok_or_else(|| {
                fail(format!(
                    "bufferView {} lies outside its buffer",
                    view.index()
                ))
            })?;
            (bytes.to_vec(), path.to_path_buf())
        }
    };
    let decoded = decode_texture_image(bytes, &source, space, |m| {
        fail(format!("texture {}: {m}", source.display()))
    })?;
    let decoded = Arc::new(decoded);
    cache.insert(key, decoded.clone());
    Ok(decoded)
}
