//! Textures in the path tracer: each hit's diffuse albedo multiplied by the material's diffuse
//! texture, filtered so that primary hits do not alias. The mip level comes from a ray cone
//! (`super::uvs` has the level of detail): the cone starts at the camera with one pixel's
//! spread angle and its width at a hit is `spread · distance travelled`. Levels are the scene
//! model's (Mesa's box-filtered chain), sampled with the sampler's own filters and wraps, as
//! the GPU does: bilinear within a level, linear between levels. [`sample`] serves the
//! emission and opacity textures too (`super::emission`, `super::cutout`).
//!
//! Scenes without textures build none of this ([`SceneTextures::new`] returns `None`), and the
//! integrator then runs exactly as before.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::bsdf::Bsdf;
use crate::scene::texture::{MagFilter, MaterialTextures, Texture, Wrap};
use crate::scene::{Material, Scene, SpecularModel};

/// One object's side: its material and textures.
#[derive(Debug, Clone)]
struct Side {
    material: Material,
    textures: Arc<MaterialTextures>,
}

/// The diffuse textures of a scene for the tracer.
#[derive(Debug, Clone)]
pub struct SceneTextures {
    /// Per object: front and back side (`None` where untextured).
    sides: Vec<[Option<Side>; 2]>,
    model: SpecularModel,
    two_sided: bool,
}

/// What a textured hit reads: its BSDF with the textured albedo.
pub struct TexturedHit {
    pub bsdf: Bsdf,
}

impl SceneTextures {
    /// `None` when no object has a diffuse texture (emission textures are `super::emission`'s,
    /// cut-outs `super::cutout`'s).
    pub fn new(scene: &Scene) -> Option<Self> {
        let lm = &scene.light_model;
        let side = |m: &Material| {
            let t = m.textures.as_ref()?;
            t.diffuse.as_ref()?;
            Some(Side {
                material: m.clone(),
                textures: t.clone(),
            })
        };
        let sides: Vec<[Option<Side>; 2]> = scene
            .objects
            .iter()
            .map(|o| [side(&o.material.front), side(&o.material.back)])
            .collect();
        if sides.iter().all(|s| s[0].is_none() && s[1].is_none()) {
            return None;
        }
        Some(Self {
            sides,
            model: lm.specular_model,
            two_sided: lm.two_sided,
        })
    }

    /// The textured BSDF at texture coordinates `uv` of a hit on the `front` side of `object`,
    /// read at level of detail `lod` (`super::uvs::TriangleUvs::lod`); `None` where that side
    /// has no texture. `material`, where given, is the side's material with its vertex colour
    /// in place (colour material), which the texture then modulates as OpenGL's does.
    pub fn at(
        &self,
        object: u32,
        front: bool,
        uv: Vec2,
        lod: f32,
        material: Option<&Material>,
    ) -> Option<TexturedHit> {
        let sides = &self.sides[object as usize];
        let side = if front || !self.two_sided {
            sides[0].as_ref()?
        } else {
            sides[1].as_ref()?
        };
        let texture = side.textures.diffuse.as_ref()?;
        let c = sample(texture, uv, lod);
        let mut m = material.unwrap_or(&side.material).clone();
        m.diffuse *= Vec3::new(c[0], c[1], c[2]);
        Some(TexturedHit {
            bsdf: Bsdf::from_material(&m, self.model).0,
        })
    }
}

/// Texel index `i` of a side `n` texels long under `wrap`.
fn wrap_index(i: i64, n: u32, wrap: Wrap) -> u32 {
    let n = n as i64;
    (match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m >= n { 2 * n - 1 - m } else { m }
        }
    }) as u32
}

/// One level, nearest or bilinear, at normalised coordinates `st`.
fn sample_level(t: &Texture, level: usize, st: Vec2, linear: bool) -> [f32; 4] {
    let img = &t.image;
    let (w, h) = (img.levels[level].width, img.levels[level].height);
    let s = t.sampler;
    let texel = |x: i64, y: i64| {
        img.texel(
            level,
            wrap_index(x, w, s.wrap_s),
            wrap_index(y, h, s.wrap_t),
        )
    };
    let (x, y) = (st.x as f64 * w as f64, st.y as f64 * h as f64);
    if !linear {
        return texel(x.floor() as i64, y.floor() as i64);
    }
    let (x, y) = (x - 0.5, y - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let [a, b, c, d] = [
        texel(x0, y0),
        texel(x0 + 1, y0),
        texel(x0, y0 + 1),
        texel(x0 + 1, y0 + 1),
    ];
    std::array::from_fn(|k| {
        let top = a[k] + (b[k] - a[k]) * fx;
        let bottom = c[k] + (d[k] - c[k]) * fx;
        top + (bottom - top) * fy
    })
}

/// The level of detail that reads a texture's finest level with its magnification filter: a
/// ray with no footprint (a bounce's or a light sample's look-up of emission or opacity).
pub const FINEST: f32 = f32::NEG_INFINITY;

/// `texture` at mesh coordinates `uv` (before the texture matrix) and level of detail
/// `lod_uv`, the log2 footprint in units of the whole texture (add log2 of its size for texels).
pub fn sample(texture: &Texture, uv: Vec2, lod_uv: f32) -> [f32; 4] {
    let [sx, sy] = texture.uv_scale;
    // A rotation keeps areas: the footprint scales by the scale's determinant alone.
    let st = texture.transform(uv);
    let img = &texture.image;
    let size = (img.width() as f32 * img.height() as f32 * (sx * sy).abs()).max(1e-30);
    let lambda = lod_uv + 0.5 * size.log2();
    let s = texture.sampler;
    // NaN (a degenerate triangle) counts as magnified: level 0.
    let minified = lambda > 0.0;
    if !minified || !s.min_filter.uses_mipmaps() {
        let linear = if minified {
            s.min_filter.linear_texels()
        } else {
            s.mag_filter == MagFilter::Linear
        };
        return sample_level(texture, 0, st, linear);
    }
    let last = (img.levels.len() - 1) as f32;
    let lambda = lambda.min(last);
    let linear = s.min_filter.linear_texels();
    if !s.min_filter.linear_levels() {
        return sample_level(texture, lambda.round() as usize, st, linear);
    }
    let l0 = lambda.floor();
    let f = lambda - l0;
    let a = sample_level(texture, l0 as usize, st, linear);
    if f == 0.0 {
        return a;
    }
    let b = sample_level(texture, (l0 as usize + 1).min(last as usize), st, linear);
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_follow_opengl() {
        let got: Vec<u32> = (-5..9)
            .map(|i| wrap_index(i, 4, Wrap::MirroredRepeat))
            .collect();
        assert_eq!(got, [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]);
        assert_eq!(wrap_index(-1, 4, Wrap::Repeat), 3);
        assert_eq!(wrap_index(-1, 4, Wrap::ClampToEdge), 0);
        assert_eq!(wrap_index(7, 4, Wrap::ClampToEdge), 3);
    }
}
