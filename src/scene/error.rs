//! Errors from loading and validating scenes. Every variant names the file and, where there is
//! one, the field (a dotted key path such as `lights[2].attenuation.linear`).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Syntax or type error in a scene file, with the position toml reported.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A value that parsed but is not allowed (non-finite, out of range, zero-length, ...).
    #[error("{}: `{field}`: {message}", path.display())]
    Invalid {
        path: PathBuf,
        field: String,
        message: String,
    },
    /// A Wavefront OBJ/MTL file that tobj could not read.
    #[error("{}: OBJ: {message}", path.display())]
    Obj { path: PathBuf, message: String },
    /// A `--set PATH=VALUE` override that names no key of the scene, has the wrong type or
    /// makes the scene invalid; `message` names the field.
    #[error("--set {argument}: {message}")]
    Override { argument: String, message: String },
    /// A glTF file that the gltf crate could not read or that uses what we cannot map.
    #[error("{}: glTF: {message}", path.display())]
    Gltf { path: PathBuf, message: String },
}

impl SceneError {
    pub fn invalid(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        SceneError::Invalid {
            path: path.into(),
            field: field.into(),
            message: message.into(),
        }
    }
}
