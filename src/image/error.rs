//! The one error type of image I/O: every variant names the file and what failed with it.

use std::path::PathBuf;

/// An image could not be read or written. Each variant carries the file's path.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{path}: cannot {action}: {source}")]
    Io {
        path: PathBuf,
        /// What was being done, e.g. "create a temporary file", "rename into place".
        action: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: directory {dir} does not exist (create it first)")]
    MissingDirectory { path: PathBuf, dir: PathBuf },
    #[error("{path}: PNG {action} failed: {source}")]
    Png {
        path: PathBuf,
        action: &'static str,
        #[source]
        source: ::image::ImageError,
    },
    #[error("{path}: EXR {action} failed: {source}")]
    Exr {
        path: PathBuf,
        action: &'static str,
        #[source]
        source: ::exr::error::Error,
    },
    #[error("{path}: unsupported file extension (expected .png or .exr)")]
    UnsupportedExtension { path: PathBuf },
    #[error("{path}: invalid option {option}: {reason}")]
    InvalidOption {
        path: PathBuf,
        option: &'static str,
        reason: String,
    },
    #[error("{path}: image is {width}x{height} but holds {pixels} pixels")]
    PixelCount {
        path: PathBuf,
        width: u32,
        height: u32,
        pixels: usize,
    },
    #[error("{path}: image size {width}x{height} cannot be encoded: {reason}")]
    Size {
        path: PathBuf,
        width: u32,
        height: u32,
        reason: &'static str,
    },
    #[error("{path}: pixel ({x}, {y}) channel {channel} is {value}, which a PNG cannot hold")]
    NonFinite {
        path: PathBuf,
        x: u32,
        y: u32,
        channel: char,
        value: f32,
    },
    #[error("{path}: layer `{layer}`: {reason}")]
    Layer {
        path: PathBuf,
        layer: String,
        reason: String,
    },
    #[error("{path}: not written: the process is being aborted")]
    Discarded { path: PathBuf },
    #[error("{path}: missing channel `{channel}`")]
    MissingChannel { path: PathBuf, channel: String },
}
