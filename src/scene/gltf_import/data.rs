//! The bytes behind a glTF document: the GLB container, buffers (embedded `data:` URIs, files
//! next to the document, the GLB `BIN` chunk) and accessors read with checked bounds.
//!
//! We parse the container and read accessors ourselves instead of through the `gltf` crate's
//! importer and reader: those assert on (or overflow with) malformed input — a GLB header shorter
//! than itself, a zero-count accessor, an accessor whose type does not match its semantic, a
//! relative URI that does not percent-decode to UTF-8 — and a loader must report such files,
//! not panic on them.

use std::borrow::Cow;
use std::path::Path;

use gltf::accessor::{DataType, Dimensions};

use super::super::SceneError;
use super::super::file::input::{DATA_URI_LIMIT, GLTF_BUFFERS_LIMIT, Input, read_input, size_text};

/// A parsed glTF document with the data of each of its buffers, in buffer order. A GLB's `BIN`
/// chunk is borrowed from the file's bytes, not copied, so a GLB costs its size once.
pub(super) struct Document<'a> {
    pub gltf: gltf::Document,
    pub buffers: Vec<Cow<'a, [u8]>>,
}

/// Parses `bytes` (glTF JSON or GLB) read from `path`; relative buffer URIs resolve against
/// `path`'s directory.
pub(super) fn parse<'a>(path: &Path, bytes: &'a [u8]) -> Result<Document<'a>, SceneError> {
    let (json, blob) = if bytes.starts_with(b"glTF") {
        split_glb(path, bytes)?
    } else {
        // A `.glb` name was read with the GLB limit; JSON has its own.
        if bytes.len() as u64 > Input::GltfJson.limit() {
            return Err(gltf_error(
                path,
                format!(
                    "JSON of {} is more than the glTF JSON limit of {}",
                    size_text(bytes.len() as u64),
                    size_text(Input::GltfJson.limit())
                ),
            ));
        }
        (bytes, None)
    };
    let root = gltf::json::Root::from_slice(json).map_err(|e| gltf_error(path, e.to_string()))?;
    check_position_indices(path, &root)?;
    let gltf = gltf::Document::from_json(root).map_err(|e| gltf_error(path, e.to_string()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut buffers = Vec::new();
    let mut total: u64 = 0;
    for buffer in gltf.buffers() {
        let field = format!("buffers[{}]", buffer.index());
        // Checked before reading, from the declared length: the data must hold at least that,
        // and only that much is kept.
        total = total.saturating_add(buffer.length() as u64);
        if total > GLTF_BUFFERS_LIMIT {
            return Err(invalid(
                path,
                &format!("{field}.byteLength"),
                format!(
                    "brings the document's buffers to {}, more than the limit of {}",
                    size_text(total),
                    size_text(GLTF_BUFFERS_LIMIT)
                ),
            ));
        }
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .map(Cow::Borrowed)
                .ok_or_else(|| invalid(path, &field, "refers to a GLB BIN chunk the file lacks"))?,
            gltf::buffer::Source::Uri(uri) => Cow::Owned(read_uri(path, base, &field, uri)?),
        };
        if data.len() < buffer.length() {
            return Err(invalid(
                path,
                &format!("{field}.byteLength"),
                format!(
                    "is {} but the data has {} bytes",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        buffers.push(match data {
            Cow::Borrowed(b) => Cow::Borrowed(&b[..buffer.length()]),
            Cow::Owned(mut v) => {
                v.truncate(buffer.length());
                v.shrink_to_fit();
                Cow::Owned(v)
            }
        });
    }
    Ok(Document { gltf, buffers })
}

/// gltf-json 1.4.1's validation indexes `accessors` with each primitive's POSITION index before
/// checking it (a panic on a dangling index), so we check those indices first.
fn check_position_indices(path: &Path, root: &gltf::json::Root) -> Result<(), SceneError> {
    use gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(gltf::Semantic::Positions));
            if let Some(index) = position
                && index.value() >= root.accessors.len()
            {
                return Err(invalid(
                    path,
                    &format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    format!("accessor {} does not exist", index.value()),
                ));
            }
        }
    }
    Ok(())
}

fn gltf_error(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::Gltf {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn invalid(path: &Path, field: &str, message: impl Into<String>) -> SceneError {
    SceneError::invalid(path, field, message)
}

/// Splits a GLB file into its JSON chunk and optional BIN chunk (glTF 2.0 §4.4).
fn split_glb<'a>(path: &Path, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>), SceneError> {
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let bad = |message: String| gltf_error(path, format!("GLB: {message}"));
    let version = word(4).ok_or_else(|| bad("header shorter than 12 bytes".into()))?;
    if version != 2 {
        return Err(bad(format!("version {version}, only 2 is supported")));
    }
    let length = word(8).ok_or_else(|| bad("header shorter than 12 bytes".into()))? as usize;
    if length < 12 || length > bytes.len() {
        return Err(bad(format!(
            "header length {length} but the file has {} bytes",
            bytes.len()
        )));
    }
    let bytes = &bytes[..length];
    // A chunk: its type, its bytes and where the next one starts.
    type Chunk<'a> = (u32, &'a [u8], usize);
    let chunk = |at: usize| -> Result<Option<Chunk<'a>>, SceneError> {
        if at >= bytes.len() {
            return Ok(None);
        }
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(bad(format!("truncated chunk header at byte {at}")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&end| end <= bytes.len())
            .ok_or_else(|| bad(format!("chunk at byte {at} runs past the end of the file")))?;
        Ok(Some((kind, &bytes[start..end], end)))
    };
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    let Some((JSON, json, next)) = chunk(12)? else {
        return Err(bad("the first chunk is not JSON".into()));
    };
    match chunk(next)? {
        None => Ok((json, None)),
        Some((BIN, bin, _)) => Ok((json, Some(bin))),
        Some((kind, _, _)) => Err(bad(format!("second chunk has type {kind:#010x}, not BIN"))),
    }
}

/// Reads a buffer's `uri`: an embedded base64 `data:` URI or a relative file path.
pub(super) fn read_uri(
    path: &Path,
    base: &Path,
    field: &str,
    uri: &str,
) -> Result<Vec<u8>, SceneError> {
    let field = format!("{field}.uri");
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or_else(|| invalid(path, &field, "data URI is not base64"))?;
        let decoded = payload.len() as u64 / 4 * 3;
        if decoded > DATA_URI_LIMIT {
            return Err(invalid(
                path,
                &field,
                format!(
                    "data URI holds {}, more than the limit of {}",
                    size_text(decoded),
                    size_text(DATA_URI_LIMIT)
                ),
            ));
        }
        return decode_base64(payload)
            .ok_or_else(|| invalid(path, &field, "data URI has invalid base64"));
    }
    if uri.contains(':') {
        return Err(invalid(
            path,
            &field,
            format!("unsupported URI `{uri}` (only data: URIs and relative paths)"),
        ));
    }
    let relative = percent_decode(uri)
        .ok_or_else(|| invalid(path, &field, format!("`{uri}` is not a valid URI path")))?;
    let file = base.join(relative);
    read_input(&file, Input::GltfBuffer)
}

/// `%XX` escapes of a URI path → UTF-8; `None` when the result is not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .ok()
        .map(|s| s.into_owned())
}

/// Standard base64 (RFC 4648 §4), padding optional as data URIs in the wild vary.
pub(super) fn decode_base64(text: &str) -> Option<Vec<u8>> {
    use base64::Engine;
    use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
    const STANDARD_ANY_PADDING: GeneralPurpose = GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
    );
    STANDARD_ANY_PADDING.decode(text).ok()
}

/// What an accessor's elements may be converted from.
#[derive(Clone, Copy)]
pub(super) enum Want {
    /// `FLOAT` only (positions, normals).
    Float,
    /// `FLOAT`, or normalised `UNSIGNED_BYTE` / `UNSIGNED_SHORT` (texture coordinates).
    FloatOrUnorm,
    /// `UNSIGNED_BYTE`, `UNSIGNED_SHORT` or `UNSIGNED_INT`, not normalised (indices).
    Index,
}

/// Reads accessor `accessor` as `dims`-component elements converted to `f64` (flattened:
/// element `i` is `out[i * n..(i + 1) * n]`), checking its type and that it lies inside its
/// buffer view and buffer. `field` names it in errors.
pub(super) fn read_accessor(
    doc: &Document,
    path: &Path,
    field: &str,
    accessor: &gltf::Accessor,
    dims: Dimensions,
    want: Want,
) -> Result<Vec<f64>, SceneError> {
    let what = format!("{field} (accessor {})", accessor.index());
    let fail = |message: String| invalid(path, &what, message);
    if accessor.sparse().is_some() {
        return Err(fail("sparse accessors are not supported".into()));
    }
    if accessor.dimensions() != dims {
        return Err(fail(format!(
            "is {:?}, expected {dims:?}",
            accessor.dimensions()
        )));
    }
    let ty = accessor.data_type();
    let ok = match want {
        Want::Float => ty == DataType::F32,
        Want::FloatOrUnorm => {
            ty == DataType::F32
                || (accessor.normalized() && matches!(ty, DataType::U8 | DataType::U16))
        }
        Want::Index => {
            !accessor.normalized() && matches!(ty, DataType::U8 | DataType::U16 | DataType::U32)
        }
    };
    if !ok {
        return Err(fail(format!(
            "has component type {ty:?}{}, not allowed here",
            if accessor.normalized() {
                " (normalized)"
            } else {
                ""
            }
        )));
    }
    let count = accessor.count();
    if count == 0 {
        return Ok(Vec::new());
    }
    let view = accessor
        .view()
        .ok_or_else(|| fail("has no bufferView (all-zero accessors are not supported)".into()))?;
    let size = ty.size();
    let element = size * dims.multiplicity();
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(fail(format!(
            "byteStride {stride} is less than the element size {element}"
        )));
    }
    let buffer = &doc.buffers[view.buffer().index()];
    let view_bytes = view
        .offset()
        .checked_add(view.length())
        .and_then(|end| buffer.get(view.offset()..end))
        .ok_or_else(|| {
            fail(format!(
                "buffer view {} lies outside its buffer",
                view.index()
            ))
        })?;
    let bytes = stride
        .checked_mul(count - 1)
        .and_then(|n| n.checked_add(accessor.offset())?.checked_add(element))
        .and_then(|end| view_bytes.get(accessor.offset()..end))
        .ok_or_else(|| {
            fail(format!(
                "{count} elements at offset {} overrun buffer view {} ({} bytes)",
                accessor.offset(),
                view.index(),
                view.length()
            ))
        })?;
    let component = |b: &[u8]| -> f64 {
        match ty {
            DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            DataType::U16 => {
                let v = u16::from_le_bytes([b[0], b[1]]) as f64;
                if accessor.normalized() {
                    v / 65535.0
                } else {
                    v
                }
            }
            DataType::U8 => {
                let v = b[0] as f64;
                if accessor.normalized() { v / 255.0 } else { v }
            }
            // Excluded by the type check above.
            DataType::I8 | DataType::I16 => f64::NAN,
        }
    };
    let mut out = Vec::with_capacity(count * dims.multiplicity());
    for i in 0..count {
        let e = &bytes[i * stride..i * stride + element];
        out.extend(e.chunks_exact(size).map(component));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (text, plain) in [
            ("", ""),
            ("Zg==", "f"),
            ("Zm8=", "fo"),
            ("Zm9v", "foo"),
            ("Zm9vYg==", "foob"),
            ("Zm9vYmE=", "fooba"),
            ("Zm9vYmFy", "foobar"),
        ] {
            assert_eq!(decode_base64(text).unwrap(), plain.as_bytes(), "{text}");
        }
        assert!(decode_base64("Zm9v!").is_none());
        assert!(decode_base64("Z").is_none());
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b.bin").unwrap(), "a b.bin");
        assert!(percent_decode("%FF").is_none());
    }
}
