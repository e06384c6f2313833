//! What an object's cut-out (`alpha_cutoff`, glTF's `MASK`) asks of the rasteriser, side by side.
//!
//! OpenGL's alpha test reads the fragment's alpha: the lit colour's, which is the diffuse alpha
//! of the material that lit the face (the back material on a back face under two-sided
//! lighting, §2.14.1), or the vertex colour's where `GL_COLOR_MATERIAL` replaces that side's
//! diffuse term (or lighting is off), then the texture environment and the opacity texture. A
//! side whose alpha is one constant below the cutoff loses every fragment: it is culled (as
//! `glCullFace` of that side would, the same windings), and with both sides gone nothing is
//! drawn. A side whose alpha varies (a texture, an opacity texture, vertex colours) needs the
//! shader's alpha test, and then the object may show its own hidden faces through the holes,
//! so they are not culled. This is the path tracer's rule (src/trace/cutout.rs) too.

use crate::scene::texture::TexEnv;
use crate::scene::{CullFace, Object, Scene, SceneFeatures};

/// One object's cut-out as the rasteriser draws it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectCutout {
    /// The scene's face culling with the sides that the cut-out removes whole added.
    pub cull: Option<CullFace>,
    /// Both sides are removed whole: nothing to draw.
    pub nothing_left: bool,
    /// Some visible side may lose some fragments to the alpha test: the object's hidden faces
    /// can show through the holes.
    pub has_holes: bool,
}

/// What the cut-out of `object` in `scene` removes.
pub fn object_cutout(scene: &Scene, object: &Object) -> ObjectCutout {
    let cull = scene.settings.cull_face;
    let m = &object.material;
    let t = m.front.textures.as_deref();
    let Some(cutoff) = t.and_then(|t| t.alpha_cutoff) else {
        return ObjectCutout {
            cull,
            nothing_left: false,
            has_holes: false,
        };
    };
    let lm = &scene.light_model;
    let two_sided = lm.lighting && lm.two_sided;
    let colors = SceneFeatures::reads_vertex_colors(scene, object);
    let diffuse = t.and_then(|t| t.diffuse.as_ref());
    let opacity = t.is_some_and(|t| t.opacity.is_some());
    // A texture can raise the alpha only under `replace` (modulate multiplies by at most 1,
    // decal keeps the material's); an opacity texture only lowers it.
    let raised = diffuse.is_some() && t.is_some_and(|t| t.env == TexEnv::Replace);
    // (removed whole, may lose some fragments) for the front and back windings.
    let side = |front: bool| {
        // Without two-sided lighting both windings are lit with the front material.
        let lit_side = front || !two_sided;
        let material = if lit_side { &m.front } else { &m.back };
        let from_colors = colors
            && match scene.settings.color_material.filter(|_| lm.lighting) {
                Some(cm) => cm.replaces_diffuse() && cm.affects(lit_side),
                None => !lm.lighting,
            };
        let whole = !from_colors && !raised && material.alpha < cutoff;
        (
            whole,
            !whole && (from_colors || diffuse.is_some() || opacity),
        )
    };
    let (front, back) = (side(true), side(false));
    let removed = |face: CullFace| {
        matches!(
            (cull, face),
            (Some(CullFace::FrontAndBack), _)
                | (Some(CullFace::Front), CullFace::Front)
                | (Some(CullFace::Back), CullFace::Back)
        )
    };
    let front_gone = front.0 || removed(CullFace::Front);
    let back_gone = back.0 || removed(CullFace::Back);
    ObjectCutout {
        cull: match (front_gone, back_gone) {
            (true, true) => Some(CullFace::FrontAndBack),
            (true, false) => Some(CullFace::Front),
            (false, true) => Some(CullFace::Back),
            (false, false) => None,
        },
        nothing_left: front.0 && back.0,
        has_holes: (front.1 && !front_gone) || (back.1 && !back_gone),
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::scene::texture::MaterialTextures;
    use crate::scene::{ColorMaterial, ColorMaterialFace, FacedMaterial, Mesh};

    /// One triangle whose front and back materials have alphas `front` and `back`, cut at 0.5.
    fn scene(front: f32, back: f32, two_sided: bool) -> Scene {
        let mut s = Scene::default();
        s.light_model.two_sided = two_sided;
        let mut m = FacedMaterial::default();
        m.front.alpha = front;
        m.back.alpha = back;
        m.front.textures = Some(Arc::new(MaterialTextures {
            alpha_cutoff: Some(0.5),
            ..MaterialTextures::default()
        }));
        s.objects.push(Object {
            name: "t".into(),
            mesh: Arc::new(Mesh::default()),
            material: m,
            transform: glam::Mat4::IDENTITY,
            shading: None,
        });
        s
    }

    fn of(s: &Scene) -> ObjectCutout {
        object_cutout(s, &s.objects[0])
    }

    #[test]
    fn a_side_below_the_cutoff_is_culled_under_two_sided_lighting() {
        let back = of(&scene(1.0, 0.3, true));
        assert_eq!(
            (back.cull, back.nothing_left),
            (Some(CullFace::Back), false)
        );
        let front = of(&scene(0.3, 1.0, true));
        assert_eq!(front.cull, Some(CullFace::Front));
        assert!(of(&scene(0.3, 0.3, true)).nothing_left);
        // Without two-sided lighting (or unlit) both windings show the front material.
        assert_eq!(of(&scene(1.0, 0.3, false)).cull, None);
        assert!(of(&scene(0.3, 1.0, false)).nothing_left);
        let mut unlit = scene(1.0, 0.3, true);
        unlit.light_model.lighting = false;
        assert_eq!(of(&unlit).cull, None);
    }

    #[test]
    fn the_scenes_culling_is_kept() {
        let mut s = scene(1.0, 0.3, true);
        s.settings.cull_face = Some(CullFace::Front);
        assert_eq!(of(&s).cull, Some(CullFace::FrontAndBack));
        assert!(!of(&s).nothing_left);
        s.objects[0].material.front.textures = None;
        assert_eq!(of(&s).cull, Some(CullFace::Front));
    }

    #[test]
    fn vertex_colour_alpha_leaves_holes_on_the_sides_it_reaches() {
        let mut s = scene(0.3, 0.3, true);
        Arc::make_mut(&mut s.objects[0].mesh).colors = Some(vec![]);
        s.settings.color_material = Some(ColorMaterial {
            face: ColorMaterialFace::Front,
            ..ColorMaterial::default()
        });
        // The front's alpha is the colours', the back's its material's 0.3.
        let c = of(&s);
        assert_eq!((c.cull, c.has_holes), (Some(CullFace::Back), true));
        // A mode that leaves the diffuse alpha alone: both sides are cut whole.
        s.settings.color_material = Some(ColorMaterial {
            mode: crate::scene::ColorMaterialMode::Specular,
            ..ColorMaterial::default()
        });
        assert!(of(&s).nothing_left);
        // Unlit, the colour is shown as it is on both sides.
        s.light_model.lighting = false;
        let c = of(&s);
        assert_eq!((c.cull, c.has_holes), (None, true));
    }
}
