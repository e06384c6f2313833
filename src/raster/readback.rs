//! Turns the readback buffer (RGBA32F colour, then the two AOV images) into an [`Image`] and
//! AOV [`Layer`]s. Framebuffer row 0 is the top of the image, as in [`Image`].
//!
//! AOV layers (only with `aovs`), world space first as Blender's and Nuke's P and N are:
//! * `position` (X, Y, Z): world-space position each pixel was shaded at (inverse view, in
//!   `f64`; 0 where no surface is seen);
//! * `position_eye` (X, Y, Z): the same point in eye space, as the shader computed it;
//! * `normal` (X, Y, Z): the world-space normal the pixel saw, unit length, before the
//!   two-sided flip (0 where no surface is seen);
//! * `normal_eye` (X, Y, Z): the same normal in eye space, where the lighting was computed;
//! * `depth` (Z): distance along the view axis, `-z_eye` (0 where no surface is seen);
//! * `object` (index, front): object index and 1 for a front face, 0 for a back face; both -1
//!   where no surface is seen.

use glam::{DVec3, Vec4};
use rayon::prelude::*;

use super::error::RasterError;
use super::format::ColorFormat;
use super::gpu_scene::GpuScene;
use super::target::Target;
use crate::image::{Image, Layer, Rendered};

/// The pixels of `bytes` in `format`, decoded as [`ColorFormat::decode`] does, with the format
/// matched once, a fixed pixel size per loop and the rows shared out over rayon's threads: at
/// 1280x720 a per-pixel match on one thread was the largest part of the viewer's frame.
pub(super) fn pixels(bytes: &[u8], format: ColorFormat) -> Vec<Vec4> {
    fn each<const N: usize>(
        bytes: &[u8],
        decode: impl Fn(&[u8; N]) -> Vec4 + Sync + Send,
    ) -> Vec<Vec4> {
        bytes
            .par_chunks_exact(N)
            .with_min_len(4096)
            .map(|p| decode(p.try_into().expect("chunk of N bytes")))
            .collect()
    }
    match format {
        ColorFormat::Auto | ColorFormat::Rgba32F => {
            each::<16>(bytes, |p| ColorFormat::Rgba32F.decode(p))
        }
        ColorFormat::Rgba16 => each::<8>(bytes, |p| ColorFormat::Rgba16.decode(p)),
        ColorFormat::Rgba8 => each::<4>(bytes, |p| ColorFormat::Rgba8.decode(p)),
    }
}

fn layer(name: &str, channels: &[&str], data: Vec<f32>) -> Layer {
    Layer {
        name: name.into(),
        channels: channels.iter().map(|c| c.to_string()).collect(),
        data,
    }
}

pub(crate) fn decode(
    bytes: &[u8],
    scene: &GpuScene,
    target: &Target,
) -> Result<Rendered, RasterError> {
    let aov = target.aov;
    let n = scene.width as usize * scene.height as usize;
    let color_bytes = n * target.color.bytes();
    let aov_bytes = n * 16;
    let needed = color_bytes + if aov { 2 * aov_bytes } else { 0 };
    if bytes.len() < needed {
        return Err(RasterError::Option(format!(
            "readback buffer holds {} bytes, frame needs {needed}",
            bytes.len()
        )));
    }
    let color = Image {
        width: scene.width,
        height: scene.height,
        pixels: pixels(&bytes[..color_bytes], target.color),
    };
    let mut layers = Vec::new();
    if aov {
        let view = scene.view.as_dmat4();
        let inverse_view = view.inverse();
        // Normals go from world to eye by the inverse transpose of the view, so back by its
        // transpose.
        let normal_to_world = view.transpose();
        let f32s = ColorFormat::Rgba32F;
        let (p0, p1) = (color_bytes, color_bytes + aov_bytes);
        let positions = pixels(&bytes[p0..p1], f32s);
        let normals = pixels(&bytes[p1..p1 + aov_bytes], f32s);
        let mut eye = Vec::with_capacity(3 * n);
        let mut world = Vec::with_capacity(3 * n);
        let mut normal = Vec::with_capacity(3 * n);
        let mut normal_eye = Vec::with_capacity(3 * n);
        let mut depth = Vec::with_capacity(n);
        let mut object = Vec::with_capacity(2 * n);
        for (p, nrm) in positions.iter().zip(&normals) {
            let covered = p.w >= 0.0;
            eye.extend(p.truncate().to_array());
            let w = if covered {
                inverse_view
                    .transform_point3(p.truncate().as_dvec3())
                    .as_vec3()
            } else {
                glam::Vec3::ZERO
            };
            world.extend(w.to_array());
            let unit = |u: DVec3| {
                let len = u.length();
                if len > 0.0 && len.is_finite() {
                    u / len
                } else {
                    DVec3::ZERO
                }
            };
            let u = unit(nrm.truncate().as_dvec3());
            normal_eye.extend(u.as_vec3().to_array());
            let w = unit(normal_to_world.transform_vector3(u));
            normal.extend(w.as_vec3().to_array());
            depth.push(if covered { -p.z } else { 0.0 });
            object.extend([nrm.w, if covered { p.w } else { -1.0 }]);
        }
        layers.push(layer("position", &["X", "Y", "Z"], world));
        layers.push(layer("position_eye", &["X", "Y", "Z"], eye));
        layers.push(layer("normal", &["X", "Y", "Z"], normal));
        layers.push(layer("normal_eye", &["X", "Y", "Z"], normal_eye));
        layers.push(layer("depth", &["Z"], depth));
        layers.push(layer("object", &["index", "front"], object));
    }
    Ok(Rendered { color, layers })
}
