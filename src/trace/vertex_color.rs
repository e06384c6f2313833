//! Vertex colours in the path tracer: `GL_COLOR_MATERIAL` read physically. At a hit of an
//! object whose mesh has colours, the colour interpolated with the hit's barycentrics replaces
//! the material term `glColorMaterial` chose, and the hit's BSDF and emission are made from that
//! material as from any other (docs/conventions.md): ambient-and-diffuse and diffuse replace
//! K_d (ambient has no physical reading), specular replaces K_s, emission the emitted radiance.
//! On a material with glTF's metal/roughness definition, a diffuse mode scales its base colour
//! by the same factor per channel (new K_d over the material's own), so that glTF's
//! `COLOR_0 × baseColorFactor` reaches the glTF BSDF too.
//!
//! Scenes without vertex colours build none of this ([`SceneColors::new`] returns `None`).

use glam::{Vec3, Vec4};

use super::bsdf::Bsdf;
use crate::scene::{
    ColorMaterial, ColorMaterialMode, Material, Scene, SceneFeatures, SpecularModel,
};

/// The vertex colours of a scene for the tracer.
#[derive(Debug, Clone)]
pub struct SceneColors {
    /// Per triangle in BVH order: its three corner colours, `None` where its object's colours
    /// do not count (no colours, or not read by the scene's state).
    corners: Vec<Option<[Vec4; 3]>>,
    /// Per object: the front and back materials as the tracer reads them (the back one is the
    /// front one without two-sided lighting).
    sides: Vec<[Material; 2]>,
    /// `None` with lighting off: the colours are then shown as they are.
    color_material: Option<ColorMaterial>,
    model: SpecularModel,
    two_sided: bool,
}

impl SceneColors {
    /// `None` when no object's vertex colours change how it looks. `order` maps BVH order to
    /// the triangles in scene order.
    pub fn new(scene: &Scene, order: &[u32]) -> Option<Self> {
        if !scene
            .objects
            .iter()
            .any(|o| SceneFeatures::reads_vertex_colors(scene, o))
        {
            return None;
        }
        let lm = &scene.light_model;
        let mut corners = Vec::new();
        let mut sides = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            let m = &o.material;
            sides.push([
                m.front.clone(),
                if lm.two_sided {
                    m.back.clone()
                } else {
                    m.front.clone()
                },
            ]);
            let colors = o
                .mesh
                .colors
                .as_ref()
                .filter(|_| SceneFeatures::reads_vertex_colors(scene, o));
            for idx in &o.mesh.indices {
                corners.push(colors.map(|c| idx.map(|i| c[i as usize])));
            }
        }
        Some(Self {
            corners: order.iter().map(|&i| corners[i as usize]).collect(),
            sides,
            color_material: scene.settings.color_material.filter(|_| lm.lighting),
            model: lm.specular_model,
            two_sided: lm.two_sided,
        })
    }

    /// The colour of triangle `prim` (BVH order) at barycentrics `b`, where it has one.
    pub fn color(&self, prim: u32, b: [f32; 3]) -> Option<Vec4> {
        let c = self.corners[prim as usize]?;
        Some(c[0] * b[0] + c[1] * b[1] + c[2] * b[2])
    }

    /// The alpha of triangle `prim`'s colour at barycentrics `b` where colour material makes it
    /// the `front` (or back) side's diffuse alpha, as OpenGL's lit colour takes it, or where
    /// lighting is off (OpenGL then shows the colour as it is, alpha included); `None` where
    /// that side keeps its material's.
    pub fn alpha(&self, front: bool, prim: u32, b: [f32; 3]) -> Option<f32> {
        let Some(cm) = self.color_material else {
            // Lighting off (with it on, colours without colour material have no corners).
            return Some(self.color(prim, b)?.w);
        };
        let use_back = !front && self.two_sided;
        if !cm.replaces_diffuse() || !cm.affects(!use_back) {
            return None;
        }
        Some(self.color(prim, b)?.w)
    }

    /// The material a hit of `object` on its `front` side reads at colour `color`: the side's
    /// material with colour material applied, `None` where the colour does not change it.
    fn material(&self, object: u32, front: bool, color: Vec4) -> Option<Material> {
        let cm = self.color_material?;
        let use_back = !front && self.two_sided;
        if !cm.affects(!use_back) {
            return None;
        }
        let m = &self.sides[object as usize][use_back as usize];
        let mut out = cm.apply_to(m, color);
        if let Some(mr) = out.metal_roughness.as_mut()
            && cm.replaces_diffuse()
        {
            let scale = |new: f32, old: f32| if old > 0.0 { new / old } else { 1.0 };
            let (new, old) = (out.diffuse, m.diffuse);
            mr.base_color *= Vec3::new(
                scale(new.x, old.x),
                scale(new.y, old.y),
                scale(new.z, old.z),
            );
        }
        Some(out)
    }

    /// What a hit of triangle `prim` of `object` at barycentrics `b` on its `front` side reads
    /// from its colour; `None` where it has none (or the colour changes nothing there).
    pub fn at(&self, object: u32, front: bool, prim: u32, b: [f32; 3]) -> Option<ColoredHit> {
        let color = self.color(prim, b)?;
        let material = self.material(object, front, color)?;
        Some(ColoredHit {
            bsdf: Bsdf::from_material(&material, self.model).0,
            material,
        })
    }

    /// With the emission mode, the radiance the `front` (or back) side of triangle `prim`
    /// emits at barycentrics `b` when that side's material tracks the colour; `None` where the
    /// side's emission is its material's own. Without two-sided lighting back faces emit
    /// nothing, as everywhere in the tracer.
    pub fn emission(&self, prim: u32, b: [f32; 3], front: bool) -> Option<Vec3> {
        let cm = self.color_material?;
        if cm.mode != ColorMaterialMode::Emission || !(front || self.two_sided) {
            return None;
        }
        if !cm.affects(front) {
            return None;
        }
        Some(self.color(prim, b)?.truncate().max(Vec3::ZERO))
    }

    /// [`Self::emission`] at the triangle's centroid: the mean of its corners' emission, for
    /// choosing emitters by power.
    pub fn mean_emission(&self, prim: u32, front: bool) -> Option<Vec3> {
        self.emission(prim, [1.0 / 3.0; 3], front)
    }
}

/// A hit's reading of its vertex colour.
pub struct ColoredHit {
    /// The side's material with the colour in place (textures modulate its diffuse next).
    pub material: Material,
    pub bsdf: Bsdf,
}
