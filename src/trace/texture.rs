//! Textures in the path tracer: each hit's diffuse albedo multiplied by the material's diffuse
//! texture, filtered so that primary hits do not alias. The mip level comes from a ray cone
//! (Akenine-Möller et al., "Texture Level of Detail Strategies for Real-Time Ray Tracing", Ray
//! Tracing Gems 2019, ch. 20): the cone starts at the camera with one pixel's spread angle,
//! its width at a hit is `spread · distance travelled`, and
//! `λ = ½·log2(texel area / world area of the triangle) + log2(width / |n·d|)`.
//! Levels are the scene model's (Mesa's box-filtered chain), sampled with the sampler's own
//! filters and wraps, as the GPU does: bilinear within a level, linear between levels.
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

/// The texture data of a scene for the tracer.
#[derive(Debug, Clone)]
pub struct SceneTextures {
    /// Per object: front and back side (`None` where untextured).
    sides: Vec<[Option<Side>; 2]>,
    /// Per triangle in BVH order: its three texture coordinates and `½·log2(1 / world area)`
    /// plus `½·log2(uv area)`, the texture-independent part of the level of detail.
    uvs: Vec<([Vec2; 3], f32)>,
    model: SpecularModel,
    two_sided: bool,
}

/// What a textured hit reads: its BSDF with the textured albedo.
pub struct TexturedHit {
    pub bsdf: Bsdf,
}

impl SceneTextures {
    /// `None` when no object has a diffuse texture (emission textures are `super::emission`'s,
    /// cut-outs `super::cutout`'s). `order` maps BVH order to the triangles
    /// in scene order (objects' triangles one after another).
    pub fn new(scene: &Scene, order: &[u32]) -> Option<Self> {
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
        let mut uvs = Vec::new();
        for o in &scene.objects {
            let mesh = &o.mesh;
            for (ti, idx) in mesh.indices.iter().enumerate() {
                let st = super::uvs::corner_uvs(mesh, *idx);
                let p = mesh.triangle(ti).map(|v| o.transform.transform_point3(v));
                let world = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
                let uv = 0.5 * (st[1] - st[0]).perp_dot(st[2] - st[0]).abs();
                let base = if world > 0.0 && uv > 0.0 {
                    0.5 * (uv / world).log2()
                } else {
                    0.0
                };
                uvs.push((st, base));
            }
        }
        let uvs = order.iter().map(|&i| uvs[i as usize]).collect();
        Some(Self {
            sides,
            uvs,
            model: lm.specular_model,
            two_sided: lm.two_sided,
        })
    }

    /// The textured BSDF at a hit of triangle `prim` (BVH order) of `object` with barycentrics
    /// `b`, on the `front` side, seen along `dir` (unit) by a cone `width` wide there, with
    /// shading normal `n`; `None` where that side has no texture. `material`, where given, is
    /// the side's material with its vertex colour in place (colour material), which the texture
    /// then modulates as OpenGL's does.
    #[allow(clippy::too_many_arguments)]
    pub fn at(
        &self,
        object: u32,
        front: bool,
        prim: u32,
        b: [f32; 3],
        width: f32,
        dir: Vec3,
        n: Vec3,
        material: Option<&Material>,
    ) -> Option<TexturedHit> {
        let sides = &self.sides[object as usize];
        let side = if front || !self.two_sided {
            sides[0].as_ref()?
        } else {
            sides[1].as_ref()?
        };
        let texture = side.textures.diffuse.as_ref()?;
        let (st, base) = self.uvs[prim as usize];
        let uv = st[0] * b[0] + st[1] * b[1] + st[2] * b[2];
        let cos = n.dot(dir).abs().max(1e-6);
        let lod = base + (width / cos).max(f32::MIN_POSITIVE).log2();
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
