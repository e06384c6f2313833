//! `--set PATH=VALUE`: a change to one key of a scene before it is loaded, as pbrt's and
//! Mitsuba's `-D`. PATH is the key as the TOML scene file spells it (docs/scene-format.md):
//! `camera.fovy`, `light[0].position`, `render.spp`, `materials.red.shininess`,
//! `object[2].mesh.stacks`, `light[0].position[1]` (indices from 0). VALUE is a TOML value
//! (`30`, `[0, 1, 0, 1]`, `"phong"`, `{ kind = "cube" }`); a bare word such as `phong` is read
//! as a string.
//!
//! The scene file is parsed to a TOML table, each override is put into it by its path, and the
//! result goes through the normal loader and validator, so an override is checked exactly as the
//! file's own keys are; an error names the `--set` argument and the field. For OBJ and glTF
//! scenes (and any loaded [`Scene`]) the overrides act on the TOML form of the scene's camera,
//! lights, light model and render settings ([`super::model_toml`]): the objects and materials
//! come from the file and are not reachable.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use super::schema::SceneFile;
use super::{convert, model_toml, parse_file, parse_scene};
use crate::scene::validate::validate;
use crate::scene::{Scene, SceneError};

/// One `PATH=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneOverride {
    /// As given on the command line: `camera.fovy=30`.
    pub argument: String,
    /// The key path, one step per table key or array index.
    path: Vec<Step>,
    value: toml::Value,
}

/// One step of an override's path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

impl FromStr for SceneOverride {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (path, value) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}` is not PATH=VALUE (e.g. camera.fovy=30)"))?;
        let path = parse_path(path.trim()).map_err(|why| format!("`{s}`: {why}"))?;
        let value = parse_value(value.trim()).map_err(|why| format!("`{s}`: {why}"))?;
        Ok(SceneOverride {
            argument: s.to_owned(),
            path,
            value,
        })
    }
}

/// `a.b[0].c`: keys of TOML's bare-key characters, each followed by any number of `[N]`.
fn parse_path(text: &str) -> Result<Vec<Step>, String> {
    if text.is_empty() {
        return Err("the path before `=` is empty".into());
    }
    let mut steps = Vec::new();
    for segment in text.split('.') {
        let key_end = segment.find('[').unwrap_or(segment.len());
        let key = &segment[..key_end];
        let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if key.is_empty() || !key.chars().all(bare) {
            return Err(format!(
                "`{segment}` is not a key (letters, digits, `_` and `-`, then any `[N]`)"
            ));
        }
        steps.push(Step::Key(key.to_owned()));
        let mut rest = &segment[key_end..];
        while !rest.is_empty() {
            let index = rest
                .strip_prefix('[')
                .and_then(|r| r.split_once(']'))
                .and_then(|(n, tail)| Some((n.parse::<usize>().ok()?, tail)));
            let Some((n, tail)) = index else {
                return Err(format!(
                    "`{segment}`: an index is `[N]` with N a whole number"
                ));
            };
            steps.push(Step::Index(n));
            rest = tail;
        }
    }
    Ok(steps)
}

/// A TOML value, or a bare word (`phong`, `clamp-to-edge`) as a string.
fn parse_value(text: &str) -> Result<toml::Value, String> {
    match text.parse::<toml::Value>() {
        Ok(v) => Ok(v),
        Err(_)
            if !text.is_empty()
                && text
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c)) =>
        {
            Ok(toml::Value::String(text.to_owned()))
        }
        Err(e) => Err(format!(
            "`{text}` is not a TOML value ({}); quote strings as \"text\" and write arrays as [1, 2, 3]",
            e.message().trim_end()
        )),
    }
}

/// The path as the scene file spells it: `light[0].position`.
struct PathText<'a>(&'a [Step]);

impl fmt::Display for PathText<'_> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for (i, step) in self.0.iter().enumerate() {
            match step {
                Step::Key(k) if i == 0 => write!(f, "{k}")?,
                Step::Key(k) => write!(f, ".{k}")?,
                Step::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Puts the override's value into `root` at its path. Missing tables on the way are created,
/// and `[N]` one past an array's end appends; a key directly under `materials` must name a
/// material the scene has (a typo there would otherwise add an unused material silently).
fn apply(root: &mut toml::Table, o: &SceneOverride) -> Result<(), String> {
    if let [Step::Key(top), Step::Key(name), ..] = o.path.as_slice()
        && top == "materials"
    {
        let materials = root.get("materials").and_then(toml::Value::as_table);
        if !materials.is_some_and(|m| m.contains_key(name)) {
            let names: Vec<&str> = materials
                .map(|m| m.keys().map(String::as_str).collect())
                .unwrap_or_default();
            return Err(format!(
                "`materials.{name}`: the scene has no material `{name}` (its [materials]: {})",
                if names.is_empty() {
                    "none".to_owned()
                } else {
                    names.join(", ")
                }
            ));
        }
    }
    let mut here = toml::Value::Table(std::mem::take(root));
    let result = put(&mut here, &o.path, 0, o.value.clone());
    if let toml::Value::Table(t) = here {
        *root = t;
    }
    result
}

fn put(here: &mut toml::Value, path: &[Step], at: usize, value: toml::Value) -> Result<(), String> {
    let Some(step) = path.get(at) else {
        *here = value;
        return Ok(());
    };
    // What a missing key or slot becomes: the value itself at the end, else an empty table or
    // array for the next step to fill.
    let empty = || match path.get(at + 1) {
        None => value.clone(),
        Some(Step::Key(_)) => toml::Value::Table(toml::Table::new()),
        Some(Step::Index(_)) => toml::Value::Array(Vec::new()),
    };
    let so_far = PathText(&path[..at]);
    let next = match (step, &mut *here) {
        (Step::Key(k), toml::Value::Table(t)) => t.entry(k.clone()).or_insert_with(empty),
        (Step::Index(n), toml::Value::Array(a)) => {
            if *n == a.len() {
                a.push(empty());
            }
            let len = a.len();
            a.get_mut(*n).ok_or_else(|| {
                format!(
                    "`{}`: index {n} is past the end: `{so_far}` has {len} (indices from 0; \
                     [{len}] adds one)",
                    PathText(&path[..=at]),
                )
            })?
        }
        (Step::Key(_), other) => {
            return Err(format!(
                "`{so_far}` is {}, not a table, so it has no `{}`",
                type_name(other),
                PathText(&path[..=at])
            ));
        }
        (Step::Index(_), other) => {
            return Err(format!(
                "`{so_far}` is {}, not an array, so it has no `{}`",
                type_name(other),
                PathText(&path[..=at])
            ));
        }
    };
    put(next, path, at + 1, value)
}

fn override_error(o: &SceneOverride, message: impl Into<String>) -> SceneError {
    SceneError::Override {
        argument: o.argument.clone(),
        message: message.into(),
    }
}

/// The table with `o` applied, as TOML text that the schema accepts: a path the format does not
/// have, or a value of the wrong type, is refused here, naming the override and the key.
fn applied_text(
    table: &mut toml::Table,
    o: &SceneOverride,
    path: &Path,
) -> Result<String, SceneError> {
    apply(table, o).map_err(|m| override_error(o, m))?;
    let text = toml::to_string(table).map_err(|e| override_error(o, e.to_string()))?;
    match parse_file(&text, path) {
        Ok(_) => Ok(text),
        Err(SceneError::Parse { message, .. }) => Err(override_error(o, message)),
        Err(e) => Err(override_error(o, e.to_string())),
    }
}

/// Native TOML scene text with `overrides` applied in order. Errors of the file itself come
/// first, with its lines and columns; then those of each override, naming it.
pub fn parse_scene_with(
    text: &str,
    path: &Path,
    overrides: &[SceneOverride],
) -> Result<Scene, SceneError> {
    if overrides.is_empty() {
        return parse_scene(text, path);
    }
    parse_file(text, path)?;
    let mut table: toml::Table = toml::from_str(text).map_err(|e| SceneError::Parse {
        path: path.to_path_buf(),
        line: 1,
        column: 1,
        message: e.message().to_owned(),
    })?;
    let mut texts = Vec::with_capacity(overrides.len());
    for o in overrides {
        texts.push(applied_text(&mut table, o, path)?);
    }
    let last = texts.last().map(String::as_str).unwrap_or(text);
    parse_scene(last, path).map_err(|e| {
        // Which override made a valid file invalid: the first whose prefix fails (the file alone
        // is tried first, as its own error is not an override's).
        if let Err(own) = parse_scene(text, path) {
            return own;
        }
        let k = texts[..texts.len() - 1]
            .iter()
            .position(|t| parse_scene(t, path).is_err())
            .unwrap_or(texts.len() - 1);
        override_error(&overrides[k], e.to_string())
    })
}

/// A loaded scene with `overrides` applied to the TOML form of its camera, lights, light model
/// and render settings (OBJ and glTF scenes: their objects and materials are not reachable).
pub fn override_model(
    mut scene: Scene,
    path: &Path,
    overrides: &[SceneOverride],
) -> Result<Scene, SceneError> {
    if overrides.is_empty() {
        return Ok(scene);
    }
    let mut table = model_toml::scene_table(&scene, path)?;
    let mut texts = Vec::with_capacity(overrides.len());
    for o in overrides {
        if let Some(Step::Key(top)) = o.path.first()
            && !model_toml::KEYS.contains(&top.as_str())
        {
            return Err(override_error(
                o,
                format!(
                    "`{top}`: a scene loaded from {} takes --set only under {} (its objects \
                     and materials come from the file)",
                    path.display(),
                    model_toml::KEYS.join(", ")
                ),
            ));
        }
        texts.push(applied_text(&mut table, o, path)?);
    }
    let with = |text: &str, scene: &mut Scene| -> Result<(), SceneError> {
        let file: SceneFile = parse_file(text, path)?;
        let parts = convert::scene_from_file(file, path)?;
        (
            scene.name,
            scene.camera,
            scene.lights,
            scene.light_model,
            scene.settings,
        ) = (
            parts.name,
            parts.camera,
            parts.lights,
            parts.light_model,
            parts.settings,
        );
        validate(scene, path)
    };
    let original = scene.clone();
    let last = texts.last().map(String::as_str).unwrap_or_default();
    match with(last, &mut scene) {
        Ok(()) => Ok(scene),
        Err(e) => {
            let k = texts[..texts.len() - 1]
                .iter()
                .position(|t| with(t, &mut original.clone()).is_err())
                .unwrap_or(texts.len() - 1);
            Err(override_error(&overrides[k], e.to_string()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(s: &str) -> SceneOverride {
        s.parse().unwrap()
    }

    #[test]
    fn paths_and_values_parse_as_the_file_spells_them() {
        let o = set("light[0].position=[0, 1, 0, 1]");
        assert_eq!(
            o.path,
            [
                Step::Key("light".into()),
                Step::Index(0),
                Step::Key("position".into())
            ]
        );
        assert_eq!(o.value, "[0, 1, 0, 1]".parse::<toml::Value>().unwrap());
        assert_eq!(
            set("render.shading=phong").value,
            toml::Value::String("phong".into())
        );
        assert_eq!(
            set("render.shading=\"phong\"").value,
            toml::Value::String("phong".into())
        );
        assert_eq!(set("camera.fovy = 30").value, toml::Value::Integer(30));
        assert_eq!(set("a.b[1][2]=1").path.len(), 4);
        for bad in [
            "camera.fovy",
            "=1",
            "camera..fovy=1",
            "light[x].diffuse=1",
            "a b=1",
            "c=[1,",
        ] {
            assert!(bad.parse::<SceneOverride>().is_err(), "{bad}");
        }
    }

    #[test]
    fn apply_creates_tables_appends_one_past_the_end_and_refuses_the_rest() {
        let mut t: toml::Table = toml::from_str("[[light]]\ndiffuse = [1, 1, 1]\n").unwrap();
        apply(&mut t, &set("camera.fovy=30")).unwrap();
        assert_eq!(t["camera"]["fovy"].as_integer(), Some(30));
        apply(&mut t, &set("light[1].diffuse=[0, 1, 0]")).unwrap();
        assert_eq!(t["light"].as_array().unwrap().len(), 2);
        apply(&mut t, &set("light[0].diffuse[1]=0.5")).unwrap();
        assert_eq!(t["light"][0]["diffuse"][1].as_float(), Some(0.5));
        let e = apply(&mut t, &set("light[5].diffuse=[1, 1, 1]")).unwrap_err();
        assert!(e.contains("`light` has 2"), "{e}");
        let e = apply(&mut t, &set("camera.fovy.x=1")).unwrap_err();
        assert!(
            e.contains("`camera.fovy` is an integer, not a table"),
            "{e}"
        );
        let e = apply(&mut t, &set("materials.red.shininess=20")).unwrap_err();
        assert!(e.contains("no material `red`"), "{e}");
    }

    fn load(text: &str, sets: &[&str]) -> Result<Scene, SceneError> {
        let sets: Vec<SceneOverride> = sets.iter().map(|s| set(s)).collect();
        parse_scene_with(text, Path::new("t.toml"), &sets)
    }

    fn blamed(e: SceneError) -> (String, String) {
        match e {
            SceneError::Override { argument, message } => (argument, message),
            other => panic!("not an override's error: {other}"),
        }
    }

    const SCENE: &str = "[camera]\nfovy = 45\n[[light]]\nposition = [0, 0, 1, 0]\n\
                         [materials.red]\ndiffuse = [1, 0, 0]\n\
                         [[object]]\nmesh = { kind = \"cube\" }\nmaterial = \"red\"\n";

    #[test]
    fn overrides_reach_the_loaded_scene() {
        let s = load(
            SCENE,
            &[
                "camera.fovy=30",
                "light[0].position=[0, 1, 0, 1]",
                "render.spp=8",
                "materials.red.shininess=20",
                "object[0].mesh.size=3",
            ],
        )
        .unwrap();
        let crate::scene::Camera::LookAt { fovy_deg, .. } = s.camera else {
            panic!("look-at camera")
        };
        assert_eq!(fovy_deg, 30.0);
        assert_eq!(s.lights[0].position, glam::Vec4::new(0.0, 1.0, 0.0, 1.0));
        assert_eq!(s.settings.samples_per_pixel, 8);
        assert_eq!(s.objects[0].material.front.shininess, 20.0);
        let unscaled = load(SCENE, &[]).unwrap();
        assert!(
            s.objects[0].mesh.bounds().unwrap().1.x
                > unscaled.objects[0].mesh.bounds().unwrap().1.x
        );
    }

    #[test]
    fn each_error_names_the_override_that_caused_it() {
        let (arg, why) = blamed(load(SCENE, &["camera.fov=30"]).unwrap_err());
        assert_eq!(arg, "camera.fov=30");
        assert!(
            why.contains("`camera.fov`") && why.contains("unknown field"),
            "{why}"
        );
        let (_, why) = blamed(load(SCENE, &["render.width=\"wide\""]).unwrap_err());
        assert!(why.contains("`render.width`"), "{why}");
        // Valid on their own types, invalid for the validator: the second one is to blame.
        let (arg, why) = blamed(
            load(
                SCENE,
                &["camera.fovy=30", "camera.fovy=nan", "render.spp=2"],
            )
            .unwrap_err(),
        );
        assert_eq!(arg, "camera.fovy=nan");
        assert!(why.contains("camera.fovy"), "{why}");
        let (arg, _) = blamed(load(SCENE, &["render.spp=2", "render.width=0"]).unwrap_err());
        assert_eq!(arg, "render.width=0");
        // The file's own error is the file's, not the override's.
        let bad = SCENE.replace("fovy = 45", "fovy = 200");
        let e = load(&bad, &["render.spp=2"]).unwrap_err();
        assert!(matches!(e, SceneError::Invalid { .. }), "{e}");
    }

    #[test]
    fn a_loaded_scene_takes_overrides_of_its_camera_lights_and_settings() {
        let path = Path::new("model.obj");
        let scene = crate::scene::default_scene();
        let s = override_model(
            scene.clone(),
            path,
            &[set("render.width=7"), set("light[0].enabled=false")],
        )
        .unwrap();
        assert_eq!(s.settings.width, 7);
        assert!(!s.lights[0].enabled);
        assert_eq!(s.objects.len(), scene.objects.len());
        let (arg, why) = blamed(
            override_model(scene.clone(), path, &[set("object[0].shading=\"flat\"")]).unwrap_err(),
        );
        assert_eq!(arg, "object[0].shading=\"flat\"");
        assert!(why.contains("camera, light, light_model, render"), "{why}");
        let (arg, _) = blamed(
            override_model(
                scene,
                path,
                &[set("render.spp=4"), set("light[0].attenuation=[0, 0, 0]")],
            )
            .unwrap_err(),
        );
        assert_eq!(arg, "light[0].attenuation=[0, 0, 0]");
    }
}
