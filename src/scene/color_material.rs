//! `GL_COLOR_MATERIAL`: per-vertex colours standing in for material terms, as
//! `glColorMaterial(face, mode)` has OpenGL 2.1 do (§2.14.3). The local model substitutes the
//! chosen term per vertex before lighting; the path tracer reads the same substitution
//! physically (docs/conventions.md). Only meshes with vertex colours are affected: an object
//! without them keeps its material, as if colour material were off while drawing it.

use glam::{Vec3, Vec4};
use serde::{Deserialize, Serialize};

use super::material::{FacedMaterial, Material};

/// `glColorMaterial`'s face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorMaterialFace {
    Front,
    Back,
    /// OpenGL's default.
    #[default]
    FrontAndBack,
}

/// `glColorMaterial`'s mode: which material term the vertex colour replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorMaterialMode {
    /// OpenGL's default: ambient and diffuse (and the diffuse alpha).
    #[default]
    AmbientAndDiffuse,
    /// Diffuse and the diffuse alpha.
    Diffuse,
    Ambient,
    Specular,
    Emission,
}

/// `glEnable(GL_COLOR_MATERIAL)` with `glColorMaterial(face, mode)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct ColorMaterial {
    pub face: ColorMaterialFace,
    pub mode: ColorMaterialMode,
}

impl ColorMaterial {
    /// Whether the front (`true`) or back material tracks the colour.
    pub fn affects(&self, front: bool) -> bool {
        match self.face {
            ColorMaterialFace::Front => front,
            ColorMaterialFace::Back => !front,
            ColorMaterialFace::FrontAndBack => true,
        }
    }

    /// `m` with the chosen term replaced by `color` (linear RGBA): one face's material at one
    /// vertex. The diffuse modes also take the colour's alpha (OpenGL's lit alpha is the
    /// diffuse alpha).
    pub fn apply_to(&self, m: &Material, color: Vec4) -> Material {
        let rgb: Vec3 = color.truncate();
        let mut out = m.clone();
        match self.mode {
            ColorMaterialMode::AmbientAndDiffuse => {
                out.ambient = rgb;
                out.diffuse = rgb;
                out.alpha = color.w;
            }
            ColorMaterialMode::Diffuse => {
                out.diffuse = rgb;
                out.alpha = color.w;
            }
            ColorMaterialMode::Ambient => out.ambient = rgb,
            ColorMaterialMode::Specular => out.specular = rgb,
            ColorMaterialMode::Emission => out.emission = rgb,
        }
        out
    }

    /// Both faces' materials at a vertex of colour `color`.
    pub fn apply(&self, m: &FacedMaterial, color: Vec4) -> FacedMaterial {
        let side = |material: &Material, front: bool| {
            if self.affects(front) {
                self.apply_to(material, color)
            } else {
                material.clone()
            }
        };
        FacedMaterial {
            front: side(&m.front, true),
            back: side(&m.back, false),
        }
    }

    /// Whether the mode changes the diffuse term (the term textures modulate).
    pub fn replaces_diffuse(&self) -> bool {
        matches!(
            self.mode,
            ColorMaterialMode::AmbientAndDiffuse | ColorMaterialMode::Diffuse
        )
    }

    /// The shader's code for the mode (`pc`/object data): 0 ambient and diffuse, 1 diffuse,
    /// 2 ambient, 3 specular, 4 emission.
    pub fn mode_code(&self) -> u32 {
        match self.mode {
            ColorMaterialMode::AmbientAndDiffuse => 0,
            ColorMaterialMode::Diffuse => 1,
            ColorMaterialMode::Ambient => 2,
            ColorMaterialMode::Specular => 3,
            ColorMaterialMode::Emission => 4,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mode_replaces_its_terms_on_the_chosen_faces() {
        let m = FacedMaterial::both(Material {
            specular: Vec3::splat(0.5),
            emission: Vec3::splat(0.1),
            ..Material::default()
        });
        let c = Vec4::new(0.9, 0.3, 0.1, 0.5);
        let rgb = c.truncate();
        let both = ColorMaterial::default().apply(&m, c);
        assert_eq!((both.front.ambient, both.front.diffuse), (rgb, rgb));
        assert_eq!((both.back.ambient, both.back.alpha), (rgb, 0.5));
        assert_eq!(both.front.specular, Vec3::splat(0.5));
        let back_spec = ColorMaterial {
            face: ColorMaterialFace::Back,
            mode: ColorMaterialMode::Specular,
        }
        .apply(&m, c);
        assert_eq!(back_spec.front, m.front);
        assert_eq!(back_spec.back.specular, rgb);
        assert_eq!(back_spec.back.diffuse, m.back.diffuse);
        let emission = ColorMaterial {
            face: ColorMaterialFace::Front,
            mode: ColorMaterialMode::Emission,
        }
        .apply(&m, c);
        assert_eq!(emission.front.emission, rgb);
        assert_eq!(emission.front.alpha, 1.0);
        assert_eq!(emission.back, m.back);
        let ambient = ColorMaterial {
            mode: ColorMaterialMode::Ambient,
            ..Default::default()
        }
        .apply(&m, c);
        assert_eq!(
            (ambient.front.ambient, ambient.front.diffuse),
            (rgb, m.front.diffuse)
        );
        let diffuse = ColorMaterial {
            mode: ColorMaterialMode::Diffuse,
            ..Default::default()
        }
        .apply(&m, c);
        assert_eq!(
            (diffuse.back.ambient, diffuse.back.diffuse),
            (m.back.ambient, rgb)
        );
    }
}
