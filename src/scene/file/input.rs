//! Reading input files with bounds: every loader reads its files through [`read_input`], which
//! refuses anything that is not a regular file (a directory, a FIFO, `/dev/zero`) and files
//! larger than their format's limit, both before reading a byte. The limits are stated in
//! docs/scene-format.md ("Input limits"); a real asset fits them with room to spare, and they
//! keep the loader's peak memory (about twice the file for OBJ, three times for glTF JSON, a
//! few times more for TOML) well inside a 24 GiB machine that also holds the tracer's ~100 bytes
//! per triangle.

use std::io::Read;
use std::path::Path;

use super::super::SceneError;

const MIB: u64 = 1 << 20;
const GIB: u64 = 1 << 30;

/// A kind of input file and its size limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(in crate::scene) enum Input {
    /// A native `.toml` scene: hand-written text, kilobytes in practice.
    SceneToml,
    /// A Wavefront `.obj`: about 40–70 bytes of text per triangle, so 15–25 M triangles.
    Obj,
    /// A `.mtl` material library: a few hundred bytes per material.
    Mtl,
    /// A `.gltf` JSON document (its `data:` URIs included).
    GltfJson,
    /// A binary `.glb` container.
    Glb,
    /// An external glTF buffer (`.bin`) named by a `uri`.
    GltfBuffer,
    /// A PNG or JPEG texture.
    Texture,
}

impl Input {
    /// The largest file accepted, in bytes.
    pub(in crate::scene) fn limit(self) -> u64 {
        match self {
            Input::SceneToml | Input::Mtl => 16 * MIB,
            Input::Obj => GIB,
            Input::GltfJson => 512 * MIB,
            Input::Glb | Input::GltfBuffer => 2 * GIB,
            Input::Texture => 256 * MIB,
        }
    }

    fn what(self) -> &'static str {
        match self {
            Input::SceneToml => "TOML scene",
            Input::Obj => "OBJ file",
            Input::Mtl => "MTL file",
            Input::GltfJson => "glTF JSON file",
            Input::Glb => "GLB file",
            Input::GltfBuffer => "glTF buffer",
            Input::Texture => "texture",
        }
    }
}

/// The decoded size limit of one glTF `data:` URI, checked before it is decoded (a 512 MiB JSON
/// holds at most 384 MiB of base64 data).
pub(in crate::scene) const DATA_URI_LIMIT: u64 = 384 * MIB;

/// The limit on all buffer bytes of one glTF document together (GLB `BIN` chunk, external files
/// and `data:` URIs): about 50 M triangles.
pub(in crate::scene) const GLTF_BUFFERS_LIMIT: u64 = 2 * GIB;

pub(in crate::scene) use crate::units::size_text;

fn io_error(path: &Path, message: String) -> SceneError {
    SceneError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, message),
    }
}

/// Reads the whole of `path` if it is a regular file within `kind`'s size limit.
///
/// The file is examined with `stat` before it is opened (opening a FIFO would block), and the
/// read stops one byte past the limit, so a file that grows after the check is still refused.
pub(in crate::scene) fn read_input(path: &Path, kind: Input) -> Result<Vec<u8>, SceneError> {
    let io = |source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    };
    let metadata = std::fs::metadata(path).map_err(io)?;
    check_metadata(path, kind, &metadata)?;
    let file = std::fs::File::open(path).map_err(io)?;
    // The path may have been replaced between the two looks: check what was opened.
    let metadata = file.metadata().map_err(io)?;
    check_metadata(path, kind, &metadata)?;
    let limit = kind.limit();
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, kind, bytes.len() as u64));
    }
    Ok(bytes)
}

/// [`read_input`] for text: the bytes must be UTF-8.
pub(in crate::scene) fn read_input_text(path: &Path, kind: Input) -> Result<String, SceneError> {
    let bytes = read_input(path, kind)?;
    String::from_utf8(bytes).map_err(|e| {
        io_error(
            path,
            format!(
                "is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

fn check_metadata(
    path: &Path,
    kind: Input,
    metadata: &std::fs::Metadata,
) -> Result<(), SceneError> {
    let file_type = metadata.file_type();
    if !file_type.is_file() {
        let what = if file_type.is_dir() {
            "a directory"
        } else {
            special_kind(&file_type)
        };
        return Err(io_error(
            path,
            format!(
                "is {what}, not a regular file; a {} must be one",
                kind.what()
            ),
        ));
    }
    if metadata.len() > kind.limit() {
        return Err(too_large(path, kind, metadata.len()));
    }
    Ok(())
}

#[cfg(unix)]
fn special_kind(file_type: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if file_type.is_fifo() {
        "a FIFO"
    } else if file_type.is_char_device() {
        "a character device"
    } else if file_type.is_block_device() {
        "a block device"
    } else if file_type.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

fn too_large(path: &Path, kind: Input, len: u64) -> SceneError {
    io_error(
        path,
        format!(
            "is {} ({len} bytes), more than the {} limit of {} for a {} (docs/scene-format.md, \
             \"Input limits\")",
            size_text(len),
            kind.what(),
            size_text(kind.limit()),
            kind.what(),
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_past_its_limit_is_refused_before_it_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.mtl");
        let file = std::fs::File::create(&path).unwrap();
        // Sparse: costs no disk, and reading it would take 16 MiB of zeros.
        file.set_len(Input::Mtl.limit() + 1).unwrap();
        let e = read_input(&path, Input::Mtl).unwrap_err().to_string();
        assert!(
            e.contains("big.mtl") && e.contains("limit of 16 MiB"),
            "{e}"
        );
        file.set_len(Input::Mtl.limit()).unwrap();
        assert_eq!(
            read_input(&path, Input::Mtl).unwrap().len() as u64,
            16 * MIB
        );
    }
}
