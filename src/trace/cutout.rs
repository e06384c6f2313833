//! Cut-outs in the path tracer (glTF's `alphaMode: MASK` with `alphaCutoff`, a scene file's
//! `alpha_cutoff`): a hit whose alpha is below the cutoff is not a hit, for camera rays,
//! bounces and shadow rays alike, so that what the camera sees through a leaf's holes and the
//! light that falls through them agree.
//!
//! The alpha is the local model's (`shaders/local.frag`, the alpha test after texturing): the
//! side's material alpha (a vertex colour's under a diffuse colour-material mode), combined
//! with the diffuse texture's alpha by the texture environment (`modulate` multiplies,
//! `replace` takes the texel's, `decal` keeps the material's), times the opacity texture's red
//! channel. As in the local model the front material's textures and cutoff serve both faces.
//!
//! OpenGL 2.1 tests alpha after texturing (§4.1.4 after §3.8): the texel is filtered first —
//! a mipmapped texture's trilinear fetch — and the hard `alpha >= cutoff` threshold applies to
//! that filtered alpha. Camera rays do the same with the level their ray cone picks (the level
//! the diffuse texture's colour is read at, `super::texture`), so a minified fence is solid or
//! gone as in the local model, not a random scatter of holes. Bounces and shadow rays read the
//! finest level with the magnification filter: MIS combines the emitters bounce rays find with
//! light samples reached by shadow rays, and both must see the same holes; a hole is then one
//! function of the surface point for every ray but the camera's (pbrt-v4 reads its alpha
//! textures without filter footprints for all rays).
//!
//! Scenes without cut-outs build none of this ([`SceneCutouts::new`] returns `None`), and their
//! rays are traced by the plain traversals.

use super::texture::sample;
use super::uvs::TriangleUvs;
use super::vertex_color::SceneColors;
use crate::scene::texture::{TexEnv, Texture};
use crate::scene::{Object, Scene};

/// One object's cut-out.
#[derive(Debug, Clone)]
struct Cutout {
    cutoff: f32,
    /// The front and back material alpha (the back one is the front one without two-sided
    /// lighting).
    alpha: [f32; 2],
    diffuse: Option<Texture>,
    env: TexEnv,
    opacity: Option<Texture>,
}

impl Cutout {
    /// `None` where every point of the object counts: no cutoff, or one that its constant
    /// alpha always passes.
    fn of(object: &Object, two_sided: bool) -> Option<Self> {
        let m = &object.material;
        let t = m.front.textures.as_ref()?;
        let cutoff = t.alpha_cutoff?;
        let back = if two_sided { &m.back } else { &m.front };
        let c = Self {
            cutoff,
            alpha: [m.front.alpha, back.alpha],
            diffuse: t.diffuse.clone(),
            env: t.env,
            opacity: t.opacity.clone(),
        };
        let varies = c.diffuse.is_some() || c.opacity.is_some() || object.mesh.colors.is_some();
        (varies || c.alpha.iter().any(|&a| a < cutoff)).then_some(c)
    }
}

/// The cut-outs of a scene for the tracer.
#[derive(Debug, Clone)]
pub struct SceneCutouts {
    /// Per object; `None` where every hit counts.
    objects: Vec<Option<Cutout>>,
    two_sided: bool,
}

impl SceneCutouts {
    /// `None` when no object has a cut-out that can remove anything.
    pub fn new(scene: &Scene) -> Option<Self> {
        // Two-sided lighting is lighting: unlit, both sides show the front material's alpha.
        let lm = &scene.light_model;
        let two_sided = lm.two_sided && lm.lighting;
        let objects: Vec<Option<Cutout>> = scene
            .objects
            .iter()
            .map(|o| Cutout::of(o, two_sided))
            .collect();
        objects
            .iter()
            .any(Option::is_some)
            .then_some(Self { objects, two_sided })
    }

    /// True when some cut-out needs texture coordinates.
    pub fn needs_uvs(&self) -> bool {
        self.objects
            .iter()
            .flatten()
            .any(|c| c.diffuse.is_some() || c.opacity.is_some())
    }

    /// True when object `object` has a cut-out.
    pub fn cuts(&self, object: u32) -> bool {
        self.objects[object as usize].is_some()
    }

    /// Whether a hit of triangle `prim` (BVH order) of `object` at barycentrics `b`, on its
    /// `front` side, counts: its alpha is at least the cutoff. `uvs` must be given where
    /// [`Self::needs_uvs`]; `lod` gives the level of detail the textures are read at
    /// (`super::texture::FINEST` for all but camera rays), asked for only where one is read.
    #[allow(clippy::too_many_arguments)]
    pub fn keeps(
        &self,
        object: u32,
        prim: u32,
        b: [f32; 3],
        front: bool,
        uvs: Option<&TriangleUvs>,
        colors: Option<&SceneColors>,
        lod: impl Fn() -> f32,
    ) -> bool {
        let Some(c) = &self.objects[object as usize] else {
            return true;
        };
        let side = usize::from(!front && self.two_sided);
        let base = colors
            .and_then(|v| v.alpha(front, prim, b))
            .unwrap_or(c.alpha[side]);
        let mut alpha = base;
        if let Some(uvs) = uvs.filter(|_| c.diffuse.is_some() || c.opacity.is_some()) {
            let uv = uvs.at(prim, b);
            let lod = lod();
            if let Some(t) = &c.diffuse {
                let at = sample(t, uv, lod)[3];
                alpha = match c.env {
                    TexEnv::Modulate => base * at,
                    TexEnv::Replace => at,
                    TexEnv::Decal => base,
                };
            }
            if let Some(t) = &c.opacity {
                alpha *= sample(t, uv, lod)[0];
            }
        }
        alpha >= c.cutoff
    }
}
