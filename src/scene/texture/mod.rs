//! Textures in the scene model: decoded images, OpenGL 2.1's sampler state (filters, wraps),
//! the texture environment, and the per-material set of textures (diffuse / base colour,
//! emission, opacity) with an optional alpha cut-out. Backend-free: the local renderer uploads
//! [`TextureImage::levels`] as they are, the path tracer samples the same levels.

mod load;
mod mipmap;

use std::path::PathBuf;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

pub use load::{decode_texture_image, load_texture_image};
pub use mipmap::{MipLevel, srgb_decode, srgb_encode};

/// How a texture's bytes are read: colour textures are sRGB-encoded, data textures linear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorSpace {
    Srgb,
    Linear,
}

/// A decoded RGBA8 image with its mipmap chain, level 0 first, built once at load time.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureImage {
    /// The file it came from, for messages.
    pub source: PathBuf,
    pub color_space: ColorSpace,
    /// Level 0 is the image; each next level halves both sides (at least 1), down to 1×1.
    pub levels: Vec<MipLevel>,
}

impl TextureImage {
    /// An image from RGBA8 texels, row 0 at the top (as image files store them), with its
    /// mipmaps built as Mesa builds them (see `scene/texture/mipmap.rs`).
    pub fn new(
        source: PathBuf,
        color_space: ColorSpace,
        width: u32,
        height: u32,
        rgba8: Vec<u8>,
    ) -> Self {
        let base = MipLevel {
            width,
            height,
            rgba8,
        };
        let levels = mipmap::chain(base, color_space);
        Self {
            source,
            color_space,
            levels,
        }
    }

    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// The texel `(x, y)` of `level` as linear RGBA in [0, 1] (sRGB-decoded for colour).
    pub fn texel(&self, level: usize, x: u32, y: u32) -> [f32; 4] {
        let l = &self.levels[level];
        let i = 4 * (y as usize * l.width as usize + x as usize);
        let b = &l.rgba8[i..i + 4];
        let c = |v: u8| match self.color_space {
            ColorSpace::Srgb => srgb_decode(v),
            ColorSpace::Linear => v as f32 / 255.0,
        };
        [c(b[0]), c(b[1]), c(b[2]), b[3] as f32 / 255.0]
    }
}

/// `GL_TEXTURE_MAG_FILTER`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MagFilter {
    Nearest,
    /// OpenGL's default.
    #[default]
    Linear,
}

/// `GL_TEXTURE_MIN_FILTER`: the texel filter, then (for the mipmap ones) how levels are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MinFilter {
    Nearest,
    Linear,
    NearestMipmapNearest,
    LinearMipmapNearest,
    /// OpenGL's default.
    #[default]
    NearestMipmapLinear,
    LinearMipmapLinear,
}

impl MinFilter {
    pub fn uses_mipmaps(self) -> bool {
        !matches!(self, MinFilter::Nearest | MinFilter::Linear)
    }

    /// True when texels within a level are filtered bilinearly.
    pub fn linear_texels(self) -> bool {
        matches!(
            self,
            MinFilter::Linear | MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear
        )
    }

    /// True when two levels are blended (`*_MIPMAP_LINEAR`).
    pub fn linear_levels(self) -> bool {
        matches!(
            self,
            MinFilter::NearestMipmapLinear | MinFilter::LinearMipmapLinear
        )
    }
}

/// `GL_TEXTURE_WRAP_S` / `_T`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Wrap {
    /// OpenGL's default.
    #[default]
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

/// OpenGL's sampler state for one texture; defaults are OpenGL's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Sampler {
    pub mag_filter: MagFilter,
    pub min_filter: MinFilter,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
}

/// `GL_TEXTURE_ENV_MODE` for the diffuse texture in the local model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TexEnv {
    /// `C = Cf·Ct, A = Af·At` (OpenGL's default).
    #[default]
    Modulate,
    /// `C = Ct, A = At`.
    Replace,
    /// `C = Cf·(1 − At) + Ct·At, A = Af`.
    Decal,
}

/// One texture in one material slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub image: Arc<TextureImage>,
    pub sampler: Sampler,
    /// Which UV set of the mesh it reads (only set 0 is kept by meshes today: glTF's importer
    /// keeps the `TEXCOORD_n` that a material's textures read as the mesh's UVs).
    pub uv_set: u32,
    /// The texture matrix, as `glMatrixMode(GL_TEXTURE)` with a scale, a rotation and then a
    /// translation (KHR_texture_transform's `T · R · S`): see [`Texture::transform`].
    pub uv_scale: [f32; 2],
    pub uv_offset: [f32; 2],
    /// KHR_texture_transform's `rotation` in radians (0 for files without one).
    pub uv_rotation: f32,
}

impl Texture {
    /// The texture coordinates `st` of mesh coordinates `uv` through the texture matrix:
    /// `st = offset + R · (scale ⊙ uv)` with KHR_texture_transform's rotation
    /// `R = [[cos r, sin r], [−sin r, cos r]]` (rows), so that a positive `r` turns the
    /// coordinates counter-clockwise and the image clockwise on the surface.
    #[inline]
    pub fn transform(&self, uv: glam::Vec2) -> glam::Vec2 {
        let [sx, sy] = self.uv_scale;
        let [ox, oy] = self.uv_offset;
        let (x, y) = (uv.x * sx, uv.y * sy);
        if self.uv_rotation == 0.0 {
            return glam::Vec2::new(x + ox, y + oy);
        }
        let (sin, cos) = self.uv_rotation.sin_cos();
        glam::Vec2::new(cos * x + sin * y + ox, -sin * x + cos * y + oy)
    }
}

/// The textures of one material. Colour slots (diffuse, emission) are sRGB, opacity linear.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MaterialTextures {
    /// Diffuse / base colour; its alpha multiplies the material's alpha.
    pub diffuse: Option<Texture>,
    /// Multiplies the material's emission.
    pub emission: Option<Texture>,
    /// Its red channel multiplies the alpha (a linear data texture).
    pub opacity: Option<Texture>,
    pub env: TexEnv,
    /// Cut-out: fragments and hits whose alpha is below this are discarded (glTF's MASK).
    pub alpha_cutoff: Option<f32>,
}

impl MaterialTextures {
    /// True when some slot holds an image (a cut-out alone needs no texture coordinates).
    pub fn has_images(&self) -> bool {
        self.diffuse.is_some() || self.emission.is_some() || self.opacity.is_some()
    }

    pub fn is_empty(&self) -> bool {
        self.diffuse.is_none()
            && self.emission.is_none()
            && self.opacity.is_none()
            && self.alpha_cutoff.is_none()
    }
}
