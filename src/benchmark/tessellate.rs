//! Re-tessellating a TOML scene's built-in primitives by a factor, for the local model's
//! cost-against-error sweep.
//!
//! The scene model keeps meshes, not the parameters they were built from, so the sweep edits the
//! scene *file*: every `[[object]]` whose `mesh` is a built-in primitive gets its tessellation
//! keys multiplied by the factor (the loader's defaults stand in for absent keys), and the text is
//! loaded again with [`parse_scene`]. Edge counts scale by the factor: sphere stacks and slices,
//! plane cells, cylinder segments, teapot divisions; an icosphere (whose edges double per level)
//! gains `round(log2 factor)` subdivision levels. OBJ meshes and cubes are left as they are.

use std::path::Path;

use toml::{Table, Value};

use crate::scene::{Scene, SceneError, parse_scene, read_scene_text};

/// `(key, the loader's default, the smallest value it accepts, the largest)`.
type CountKey = (&'static str, i64, i64, i64);

/// The tessellation keys of each primitive kind.
const KEYS: &[(&str, &[CountKey])] = &[
    (
        "sphere",
        &[("stacks", 32, 2, 1024), ("slices", 64, 3, 2048)],
    ),
    ("plane", &[("cells_x", 1, 1, 2048), ("cells_z", 1, 1, 2048)]),
    ("cylinder", &[("segments", 32, 3, 4096)]),
    ("teapot", &[("divisions", 8, 1, 64)]),
];
/// The icosphere's default subdivision level and the loader's maximum.
const ICOSPHERE: (i64, i64) = (3, 8);

/// `text` (a native TOML scene) with every built-in primitive's tessellation scaled by
/// `factor` (> 0); the result parses like the original.
pub fn tessellated_text(text: &str, factor: f64, path: &Path) -> Result<String, SceneError> {
    let invalid = |message: String| SceneError::invalid(path, "object", message);
    if !(factor.is_finite() && factor > 0.0) {
        return Err(invalid(format!("tessellation factor {factor} must be > 0")));
    }
    let mut table: Table = match text.parse() {
        Ok(table) => table,
        // The scene loader says where and why, with line and column.
        Err(e) => {
            let e: toml::de::Error = e;
            return Err(parse_scene(text, path).err().unwrap_or(SceneError::Parse {
                path: path.to_path_buf(),
                line: 1,
                column: 1,
                message: e.message().to_owned(),
            }));
        }
    };
    let Some(Value::Array(objects)) = table.get_mut("object") else {
        return Ok(text.to_owned());
    };
    for object in objects {
        let Some(Value::Table(mesh)) = object.get_mut("mesh") else {
            continue;
        };
        let kind = mesh
            .get("kind")
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_owned();
        if kind == "icosphere" {
            let level = mesh
                .get("subdivisions")
                .and_then(Value::as_integer)
                .unwrap_or(ICOSPHERE.0);
            let scaled = (level + factor.log2().round() as i64).clamp(0, ICOSPHERE.1);
            mesh.insert("subdivisions".into(), Value::Integer(scaled));
            continue;
        }
        let Some((_, keys)) = KEYS.iter().find(|(k, _)| *k == kind) else {
            continue;
        };
        for &(key, default, min, max) in keys.iter() {
            let value = mesh.get(key).and_then(Value::as_integer).unwrap_or(default);
            let scaled = ((value as f64 * factor).round() as i64).clamp(min, max);
            mesh.insert(key.into(), Value::Integer(scaled));
        }
    }
    Ok(toml::to_string(&table).expect("a TOML table serialises"))
}

/// Loads the TOML scene at `path` with its primitives tessellated by `factor`.
pub fn load_tessellated(path: &Path, factor: f64) -> Result<Scene, SceneError> {
    let text = read_scene_text(path)?;
    parse_scene(&tessellated_text(&text, factor, path)?, path)
}

/// Whether [`load_tessellated`] can scale this scene file (native TOML).
pub fn can_tessellate(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
[[object]]
mesh = { kind = "sphere", stacks = 8 }
[[object]]
mesh = { kind = "icosphere" }
[[object]]
mesh = { kind = "plane", cells_x = 3, cells_z = 4 }
[[object]]
mesh = { kind = "cylinder" }
[[object]]
mesh = { kind = "cube" }
"#;

    fn triangles(factor: f64) -> Vec<usize> {
        let path = Path::new("t.toml");
        let scene = parse_scene(&tessellated_text(TEXT, factor, path).unwrap(), path).unwrap();
        scene
            .objects
            .iter()
            .map(|o| o.mesh.triangle_count())
            .collect()
    }

    #[test]
    fn factor_one_keeps_every_mesh() {
        let path = Path::new("t.toml");
        let original = parse_scene(TEXT, path).unwrap();
        let same = parse_scene(&tessellated_text(TEXT, 1.0, path).unwrap(), path).unwrap();
        assert_eq!(original.objects, same.objects);
    }

    #[test]
    fn factor_two_doubles_edges() {
        let (one, two) = (triangles(1.0), triangles(2.0));
        // Sphere: stacks 8 -> 16 and the default 64 slices -> 128 (one triangle per pole cell);
        // plane: both directions double (4x); icosphere: one more level (4x); cylinder:
        // segments double (2x); cube: unchanged.
        let sphere = |st: usize, sl: usize| 2 * st * sl - 2 * sl;
        assert_eq!((one[0], two[0]), (sphere(8, 64), sphere(16, 128)), "sphere");
        assert_eq!(two[1], 4 * one[1], "icosphere");
        assert_eq!(two[2], 4 * one[2], "plane");
        assert_eq!(two[3], 2 * one[3], "cylinder");
        assert_eq!(two[4], one[4], "cube");
    }

    #[test]
    fn small_factors_stop_at_the_loaders_minimum() {
        let tiny = triangles(1e-3);
        let path = Path::new("t.toml");
        assert!(tiny.iter().all(|&t| t > 0));
        let text = tessellated_text(TEXT, 1e-3, path).unwrap();
        assert!(
            text.contains("stacks = 2") && text.contains("slices = 3"),
            "{text}"
        );
    }

    #[test]
    fn bad_factor_and_text_are_errors() {
        let path = Path::new("t.toml");
        assert!(tessellated_text(TEXT, 0.0, path).is_err());
        assert!(tessellated_text(TEXT, f64::NAN, path).is_err());
        assert!(tessellated_text("[[object]", 1.0, path).is_err());
    }
}
