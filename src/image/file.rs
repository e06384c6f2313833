//! Choosing PNG or EXR by the file's extension, for `-o FILE.png|.exr` and for references.

use std::path::Path;

use super::{
    Encoding, ExrOptions, ImageError, PngOptions, Rendered, read_exr, read_png, write_exr,
    write_png,
};

/// The file formats illum reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// 8/16-bit display values: colour only (layers are not written).
    Png,
    /// Linear floats: colour and every layer.
    Exr,
}

impl FileFormat {
    /// From the extension, case-insensitively: `.png` or `.exr`.
    pub fn from_path(path: &Path) -> Result<Self, ImageError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(FileFormat::Png),
            Some("exr") => Ok(FileFormat::Exr),
            _ => Err(ImageError::UnsupportedExtension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Writes a render to `path` as PNG (colour through `png`; layers dropped) or EXR (colour and
/// layers, `exr`), chosen by the extension. Atomic either way.
pub fn write_image(
    rendered: &Rendered,
    path: impl AsRef<Path>,
    png: &PngOptions,
    exr: &ExrOptions,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    match FileFormat::from_path(path)? {
        FileFormat::Png => write_png(&rendered.color, path, png),
        FileFormat::Exr => write_exr(&rendered.color, &rendered.layers, path, exr),
    }
}

/// Reads a PNG (decoded with `png_encoding`, no layers) or an EXR (colour and layers).
pub fn read_image(path: &Path, png_encoding: Encoding) -> Result<Rendered, ImageError> {
    match FileFormat::from_path(path)? {
        FileFormat::Png => Ok(Rendered {
            color: read_png(path, png_encoding)?,
            layers: Vec::new(),
        }),
        FileFormat::Exr => read_exr(path),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::{Image, Layer};
    use glam::Vec4;

    #[test]
    fn extension_picks_the_format() {
        let dir = tempfile::tempdir().unwrap();
        let rendered = Rendered {
            color: Image::new(2, 2, Vec4::new(0.25, 2.0, 0.5, 1.0)),
            layers: vec![Layer {
                name: "Z".into(),
                channels: vec!["Z".into()],
                data: vec![1.0; 4],
            }],
        };
        let (png, exr) = (PngOptions::default(), ExrOptions::default());
        let exr_path = dir.path().join("x.EXR");
        write_image(&rendered, &exr_path, &png, &exr).unwrap();
        assert_eq!(read_image(&exr_path, Encoding::Linear).unwrap(), rendered);
        let png_path = dir.path().join("x.png");
        write_image(&rendered, &png_path, &png, &exr).unwrap();
        let back = read_image(&png_path, Encoding::Linear).unwrap();
        assert_eq!(
            back.color.get(1, 1),
            Vec4::new(64.0 / 255.0, 1.0, 128.0 / 255.0, 1.0)
        );
        assert!(back.layers.is_empty());
        let err = write_image(&rendered, dir.path().join("x.jpg"), &png, &exr).unwrap_err();
        assert!(
            err.to_string()
                .contains("x.jpg: unsupported file extension")
        );
    }
}
