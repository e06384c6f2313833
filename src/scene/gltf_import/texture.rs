//! glTF textures: `baseColorTexture` (× `baseColorFactor`, through the diffuse slot) and
//! `emissiveTexture` (× `emissiveFactor` × KHR_materials_emissive_strength), their samplers
//! (all of glTF's filters and wraps are OpenGL's), KHR_texture_transform's offset and scale,
//! and `alphaMode`: `MASK` with `alphaCutoff` becomes the cut-out; `BLEND`, which illum does not
//! draw, is treated as `MASK` at 0.5 with one warning. Images are PNG or JPEG, from a buffer
//! view, a `data:` URI or a file next to the document; each is decoded once per colour space.
//!
//! Refused by name: a second texture coordinate set (`texCoord` ≠ 0; meshes keep `TEXCOORD_0`
//! only) and a KHR_texture_transform rotation.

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

fn texture(
    doc: &Document,
    path: &Path,
    field: &str,
    info: &gltf::texture::Info,
    space: ColorSpace,
    cache: &mut ImageCache,
) -> Result<Texture, SceneError> {
    let (mut scale, mut offset, mut set) = ([1.0, 1.0], [0.0, 0.0], info.tex_coord());
    if let Some(t) = info.texture_transform() {
        if t.rotation() != 0.0 {
            return Err(SceneError::invalid(
                path,
                format!("{field}.extensions.KHR_texture_transform.rotation"),
                "KHR_texture_transform with a rotation is not supported (offset and scale are)",
            ));
        }
        scale = t.scale();
        offset = t.offset();
        set = t.tex_coord().unwrap_or(set);
    }
    if set != 0 {
        return Err(SceneError::invalid(
            path,
            format!("{field}.texCoord"),
            format!("TEXCOORD_{set} is not supported: illum reads TEXCOORD_0 only"),
        ));
    }
    let tex = info.texture();
    let image = image(doc, path, field, &tex.source(), space, cache)?;
    Ok(Texture {
        image,
        sampler: sampler(&tex.sampler()),
        uv_set: 0,
        uv_scale: scale,
        uv_offset: offset,
    })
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
