//! Reading texture files: PNG and JPEG through the `image` crate, bounded by the input limits
//! (docs/scene-format.md) and a decoded-size limit. Errors name the material and the file.

use std::io::Cursor;
use std::path::Path;

use super::{ColorSpace, TextureImage};
use crate::scene::SceneError;
use crate::scene::file::input::{Input, read_input};

/// Largest side accepted (OpenGL implementations allow 16384; lavapipe too).
const MAX_SIDE: u32 = 16384;

/// Decodes `path` as a texture of `material`. Errors are reported against `from` (the scene or
/// MTL file that names the texture) at `field`, naming the material and the texture file.
pub fn load_texture_image(
    path: &Path,
    color_space: ColorSpace,
    from: &Path,
    field: &str,
    material: &str,
) -> Result<TextureImage, SceneError> {
    let fail = |message: String| {
        SceneError::invalid(
            from,
            field,
            format!(
                "material `{material}`: texture {}: {message}",
                path.display()
            ),
        )
    };
    let bytes = read_input(path, Input::Texture).map_err(|e| match e {
        SceneError::Io { source, .. } => fail(source.to_string()),
        other => fail(other.to_string()),
    })?;
    decode_texture_image(bytes, path, color_space, fail)
}

/// Decodes PNG or JPEG `bytes` (named `source`); `fail` turns a message into the caller's
/// error.
pub fn decode_texture_image(
    bytes: Vec<u8>,
    source: &Path,
    color_space: ColorSpace,
    fail: impl Fn(String) -> SceneError,
) -> Result<TextureImage, SceneError> {
    let mut reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| fail(e.to_string()))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    reader.limits(limits);
    match reader.format() {
        Some(image::ImageFormat::Png | image::ImageFormat::Jpeg) => {}
        Some(other) => return Err(fail(format!("{other:?} is not supported (PNG or JPEG)"))),
        None => return Err(fail("not a PNG or JPEG file".into())),
    }
    let decoded = reader.decode().map_err(|e| fail(e.to_string()))?;
    let rgba = decoded.to_rgba8();
    let (width, height) = rgba.dimensions();
    Ok(TextureImage::new(
        source.to_path_buf(),
        color_space,
        width,
        height,
        rgba.into_raw(),
    ))
}
