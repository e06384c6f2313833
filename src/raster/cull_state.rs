//! The rasteriser's cull mode and front face for one object: the scene's OpenGL culling state
//! (`GL_CULL_FACE`, `glCullFace`, `glFrontFace`) composed with the faces the object provably
//! hides ([`HiddenFaces`], an optimisation that must not change the image).
//!
//! Everything is decided in window-space windings (OpenGL's, which the y flip of
//! `gl_to_vulkan_clip` keeps as Vulkan's in framebuffer coordinates). The hidden faces of a
//! closed mesh lie behind its visible ones; culling them changes nothing only while the visible
//! winding is drawn. So when the scene culls the visible winding (`GL_FRONT` on an outward
//! sphere), the hidden faces become visible and only the scene's culling applies.

use ash::vk;

use super::cull::HiddenFaces;
use crate::scene::{CullFace, FrontFace};

/// Window-space windings culled: counter-clockwise and clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Windings {
    ccw: bool,
    cw: bool,
}

/// Pipeline state: Vulkan's cull mode relative to `front_face`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Culling {
    pub mode: vk::CullModeFlags,
    pub front_face: vk::FrontFace,
}

impl Culling {
    /// The state of an object whose own hidden faces are `hidden`, under the scene's `cull` and
    /// `front`.
    pub fn new(hidden: HiddenFaces, cull: Option<CullFace>, front: FrontFace) -> Self {
        // The scene's culling in windings: GL_BACK culls the winding that is not front.
        let (front_ccw, back_ccw) = match front {
            FrontFace::Ccw => (true, false),
            FrontFace::Cw => (false, true),
        };
        let winding = |ccw: bool| Windings { ccw, cw: !ccw };
        let user = match cull {
            None => Windings::default(),
            Some(CullFace::Back) => winding(back_ccw),
            Some(CullFace::Front) => winding(front_ccw),
            Some(CullFace::FrontAndBack) => Windings {
                ccw: true,
                cw: true,
            },
        };
        // HiddenFaces::Back are clockwise in the window, ::Front counter-clockwise.
        let culled = match hidden {
            HiddenFaces::None => user,
            HiddenFaces::Back if !user.ccw => Windings { cw: true, ..user },
            HiddenFaces::Front if !user.cw => Windings { ccw: true, ..user },
            // The visible winding is culled: the hidden faces show.
            _ => user,
        };
        let (front_culled, back_culled) = if front_ccw {
            (culled.ccw, culled.cw)
        } else {
            (culled.cw, culled.ccw)
        };
        let mode = match (front_culled, back_culled) {
            (false, false) => vk::CullModeFlags::NONE,
            (true, false) => vk::CullModeFlags::FRONT,
            (false, true) => vk::CullModeFlags::BACK,
            (true, true) => vk::CullModeFlags::FRONT_AND_BACK,
        };
        Culling {
            mode,
            front_face: if front_ccw {
                vk::FrontFace::COUNTER_CLOCKWISE
            } else {
                vk::FrontFace::CLOCKWISE
            },
        }
    }

    /// The one GL window-space winding culled, counter-clockwise (`true`) or clockwise;
    /// `None` when the rasteriser culls neither or both.
    pub fn culled_winding(&self) -> Option<bool> {
        let front_ccw = self.front_face == vk::FrontFace::COUNTER_CLOCKWISE;
        match self.mode {
            vk::CullModeFlags::FRONT => Some(front_ccw),
            vk::CullModeFlags::BACK => Some(!front_ccw),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CCW: vk::FrontFace = vk::FrontFace::COUNTER_CLOCKWISE;
    const CW: vk::FrontFace = vk::FrontFace::CLOCKWISE;

    fn c(
        hidden: HiddenFaces,
        cull: Option<CullFace>,
        front: FrontFace,
    ) -> (vk::CullModeFlags, vk::FrontFace) {
        let s = Culling::new(hidden, cull, front);
        (s.mode, s.front_face)
    }

    #[test]
    fn the_scenes_state_alone() {
        use vk::CullModeFlags as M;
        assert_eq!(c(HiddenFaces::None, None, FrontFace::Ccw), (M::NONE, CCW));
        assert_eq!(
            c(HiddenFaces::None, Some(CullFace::Back), FrontFace::Ccw),
            (M::BACK, CCW)
        );
        assert_eq!(
            c(HiddenFaces::None, Some(CullFace::Front), FrontFace::Cw),
            (M::FRONT, CW)
        );
        assert_eq!(
            c(
                HiddenFaces::None,
                Some(CullFace::FrontAndBack),
                FrontFace::Cw
            ),
            (M::FRONT_AND_BACK, CW)
        );
    }

    #[test]
    fn hidden_faces_are_culled_only_while_the_visible_ones_are_drawn() {
        use vk::CullModeFlags as M;
        // An outward closed mesh hides its clockwise (back) faces.
        assert_eq!(c(HiddenFaces::Back, None, FrontFace::Ccw), (M::BACK, CCW));
        assert_eq!(
            c(HiddenFaces::Back, Some(CullFace::Back), FrontFace::Ccw),
            (M::BACK, CCW)
        );
        // Culling the visible (front) faces shows the hidden ones: they must be drawn.
        assert_eq!(
            c(HiddenFaces::Back, Some(CullFace::Front), FrontFace::Ccw),
            (M::FRONT, CCW)
        );
        // With glFrontFace(GL_CW) the hidden clockwise faces are Vulkan's front faces.
        assert_eq!(c(HiddenFaces::Back, None, FrontFace::Cw), (M::FRONT, CW));
        // GL_BACK under GL_CW culls the visible counter-clockwise faces: no hidden culling.
        assert_eq!(
            c(HiddenFaces::Back, Some(CullFace::Back), FrontFace::Cw),
            (M::BACK, CW)
        );
        // A mirrored mesh hides its counter-clockwise faces.
        assert_eq!(c(HiddenFaces::Front, None, FrontFace::Ccw), (M::FRONT, CCW));
        assert_eq!(
            c(HiddenFaces::Front, Some(CullFace::Back), FrontFace::Ccw),
            (M::BACK, CCW)
        );
    }
}
