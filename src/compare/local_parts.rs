//! The local model split into its parts, by rendering variants of the scene (all HDR, so that
//! the parts add up exactly):
//!
//! - *direct* (diffuse + specular + emission): every ambient term zeroed: the global ambient
//!   (`GL_LIGHT_MODEL_AMBIENT`), each light's ambient and each material's ambient;
//! - *ambient*: the full render minus the direct one, i.e. `K_a·(g + Σ att·spot·I_a)`;
//! - the *ambient probe* `a = K_a` per pixel: global ambient 1, every light's colours, every
//!   emission and the background zero; the fitted ambient needs it.
//!
//! Plus the render as OpenGL shows it (clamped per vertex or per pixel) for the PNG. With
//! `GL_LIGHTING` off the whole image is "direct" (unlit colours) and the probe is zero.

use std::time::{Duration, Instant};

use glam::{Vec3, Vec4};

use crate::image::Image;
use crate::raster::{self, RasterError, RasterOptions, Renderer};
use crate::scene::Scene;

/// The local renders [`render_local_parts`] makes.
#[derive(Debug, Clone)]
pub struct LocalParts {
    /// As OpenGL shows it: colours clamped to [0, 1].
    pub clamped: Image,
    /// Unclamped: the image the metrics and the fit use.
    pub hdr: Image,
    /// Diffuse + specular + emission (no ambient term), unclamped.
    pub direct: Image,
    /// `hdr − direct`: what the ambient terms add.
    pub ambient: Image,
    /// Material ambient seen per pixel, `K_a` (global ambient 1, all else zero).
    pub probe: Image,
    /// Wall time of the full clamped render (device set-up included).
    pub time: Duration,
    /// Wall time of all four renders.
    pub total_time: Duration,
}

/// `scene` with every ambient term zeroed.
pub fn without_ambient(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.light_model.ambient = Vec3::ZERO;
    for l in &mut s.lights {
        l.ambient = Vec3::ZERO;
    }
    for o in &mut s.objects {
        o.material.front.ambient = Vec3::ZERO;
        o.material.back.ambient = Vec3::ZERO;
    }
    s
}

/// `scene` lit by global ambient 1 alone, on a black background: renders `K_a` per pixel.
pub fn ambient_probe(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.light_model.ambient = Vec3::ONE;
    for l in &mut s.lights {
        l.ambient = Vec3::ZERO;
        l.diffuse = Vec3::ZERO;
        l.specular = Vec3::ZERO;
    }
    for o in &mut s.objects {
        o.material.front.emission = Vec3::ZERO;
        o.material.back.emission = Vec3::ZERO;
    }
    s.settings.background = Vec4::new(0.0, 0.0, 0.0, s.settings.background.w);
    s
}

/// `a − b` in RGB, keeping `a`'s alpha.
pub fn subtract(a: &Image, b: &Image) -> Image {
    Image {
        width: a.width,
        height: a.height,
        pixels: a
            .pixels
            .iter()
            .zip(&b.pixels)
            .map(|(p, q)| (p.truncate() - q.truncate()).extend(p.w))
            .collect(),
    }
}

/// Renders the four local images; `opts.clamp` is ignored (each render picks its own).
pub fn render_local_parts(scene: &Scene, opts: &RasterOptions) -> Result<LocalParts, RasterError> {
    let start = Instant::now();
    let clamped = raster::render(
        scene,
        &RasterOptions {
            clamp: true,
            ..opts.clone()
        },
    )?
    .rendered
    .color;
    let time = start.elapsed();
    let mut hdr_renderer = Renderer::new(&RasterOptions {
        clamp: false,
        ..opts.clone()
    })?;
    let mut render = |s: &Scene| -> Result<Image, RasterError> {
        let gpu = hdr_renderer.upload(s)?;
        Ok(hdr_renderer.render(&gpu)?.rendered.color)
    };
    let hdr = render(scene)?;
    // With lighting off, surfaces show their diffuse colour and nothing depends on ambient.
    let (direct, probe) = if scene.light_model.lighting {
        (
            render(&without_ambient(scene))?,
            render(&ambient_probe(scene))?,
        )
    } else {
        let zero = Image::new(hdr.width, hdr.height, Vec4::new(0.0, 0.0, 0.0, 1.0));
        (hdr.clone(), zero)
    };
    let ambient = subtract(&hdr, &direct);
    Ok(LocalParts {
        clamped,
        hdr,
        direct,
        ambient,
        probe,
        time,
        total_time: start.elapsed(),
    })
}
