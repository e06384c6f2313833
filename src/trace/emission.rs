//! Emission textures in the path tracer: the radiance a side emits at a point is its emission
//! (the material's, glTF's `emissiveFactor × emissiveStrength`, or a vertex colour's) times the
//! emission texture's texel there.
//!
//! Camera rays read the texel filtered by their ray cone, as the diffuse texture is read
//! (`super::texture`): a minified emitter seen directly shows its mean instead of aliasing.
//! Every other look-up — a bounce's, a light sample's — reads the finest level with the
//! magnification filter: emission found by BSDF sampling is combined by MIS with emission
//! found by light sampling (which has no cone), and the two must estimate one function of the
//! surface point or their combination is biased. A camera ray's emission has no such partner
//! (its MIS weight is 1), so filtering it changes only how a pixel averages the texels under
//! it.
//!
//! Emitters are chosen by power with the texture's mean texel (over its whole image) as the
//! factor, so a texture darker than its factor is sampled less; any texel above zero keeps the
//! triangle's probability above zero, so the estimate stays unbiased.
//!
//! Scenes without emission textures build none of this ([`SceneEmission::new`] returns
//! `None`).

use glam::{DVec3, Vec2, Vec3};

use super::texture::sample;
use crate::scene::texture::Texture;
use crate::scene::{Material, Scene};

/// One side's emission texture and its mean texel.
#[derive(Debug, Clone)]
struct Side {
    texture: Texture,
    mean: Vec3,
}

impl Side {
    fn of(m: &Material) -> Option<Self> {
        let texture = m.textures.as_ref()?.emission.clone()?;
        let level = &texture.image.levels[0];
        let (w, h) = (level.width, level.height);
        let mut sum = DVec3::ZERO;
        for y in 0..h {
            for x in 0..w {
                let [r, g, b, _] = texture.image.texel(0, x, y);
                sum += Vec3::new(r, g, b).as_dvec3();
            }
        }
        let mean = (sum / (w as f64 * h as f64).max(1.0)).as_vec3();
        Some(Self { texture, mean })
    }
}

/// The emission textures of a scene for the tracer.
#[derive(Debug, Clone)]
pub struct SceneEmission {
    /// Per object: the front and back side's texture (`None` where untextured).
    sides: Vec<[Option<Side>; 2]>,
}

impl SceneEmission {
    /// `None` when no object has an emission texture on a side that emits.
    pub fn new(scene: &Scene) -> Option<Self> {
        let two_sided = scene.light_model.two_sided;
        let emits = |m: &Material| m.has_emission();
        let sides: Vec<[Option<Side>; 2]> = scene
            .objects
            .iter()
            .map(|o| {
                let m = &o.material;
                [
                    Side::of(&m.front).filter(|_| emits(&m.front) || scene_colors_emit(scene)),
                    Side::of(&m.back)
                        .filter(|_| two_sided && (emits(&m.back) || scene_colors_emit(scene))),
                ]
            })
            .collect();
        sides
            .iter()
            .any(|s| s.iter().any(Option::is_some))
            .then_some(Self { sides })
    }

    /// The texel that multiplies the emission of the `front` (or back) side of `object` at
    /// texture coordinates `uv`, read at level of detail `lod` (`super::texture::FINEST` for
    /// all but camera rays); `None` where that side has no emission texture.
    pub fn texel(&self, object: u32, front: bool, uv: Vec2, lod: f32) -> Option<Vec3> {
        let side = self.sides[object as usize][usize::from(!front)].as_ref()?;
        let [r, g, bl, _] = sample(&side.texture, uv, lod);
        Some(Vec3::new(r, g, bl))
    }

    /// The mean texel of that side's texture, for choosing emitters by power.
    pub fn mean(&self, object: u32, front: bool) -> Option<Vec3> {
        self.sides[object as usize][usize::from(!front)]
            .as_ref()
            .map(|s| s.mean)
    }
}

/// Whether vertex colours can be the emission (colour material's emission mode): then a side
/// with a zero material emission may still emit.
fn scene_colors_emit(scene: &Scene) -> bool {
    scene
        .settings
        .color_material
        .is_some_and(|c| c.mode == crate::scene::ColorMaterialMode::Emission)
}
