//! `--set PATH=VALUE` on the command line: a good override reaches the render (image size read
//! back with the `image` crate, pixels that change, a light `info` counts) for TOML, OBJ and the
//! built-in scene, in every command that loads a scene; a bad one is a usage error (exit 2) that
//! names the argument and the field, and an error of the file itself stays the file's (exit 1).

#[path = "cli_support/mod.rs"]
mod cli_support;

use std::path::Path;

use cli_support::{illum, scene, stderr, stdout};

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .to_string_lossy()
        .into_owned()
}

/// `illum render SCENE --mode global --spp 1 -o FILE ARGS...` in `dir`, which must succeed.
fn render_global(dir: &Path, scene: &str, file: &str, args: &[&str]) -> Vec<u8> {
    let mut all = vec![
        "render", scene, "--mode", "global", "--spp", "1", "-o", file,
    ];
    all.extend_from_slice(args);
    let o = illum(&all, dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::read(dir.join(file)).unwrap()
}

#[test]
fn set_reaches_the_render_of_a_toml_scene() {
    let dir = tempfile::tempdir().unwrap();
    let spot = scene("spotlight.toml");
    let small = ["--set", "render.width=24", "--set", "render.height=16"];
    let plain = render_global(dir.path(), &spot, "plain.png", &small);
    assert_eq!(
        image::image_dimensions(dir.path().join("plain.png")).unwrap(),
        (24, 16),
        "render.width and render.height set the image size"
    );
    let mut narrower = small.to_vec();
    narrower.extend(["--set", "camera.fovy=20"]);
    let zoomed = render_global(dir.path(), &spot, "zoomed.png", &narrower);
    assert_ne!(plain, zoomed, "camera.fovy=20 changes the picture");
    // An element of an array, as the file spells it: the light turned off.
    let mut dark = small.to_vec();
    dark.extend(["--set", "light[0].diffuse=[0, 0, 0]"]);
    dark.extend(["--set", "light[0].specular=[0, 0, 0]"]);
    let unlit = render_global(dir.path(), &spot, "unlit.png", &dark);
    assert_ne!(plain, unlit);
    // The command line's own flags still win over the scene, --set included.
    let mut sized = small.to_vec();
    sized.extend(["--width", "12"]);
    render_global(dir.path(), &spot, "sized.png", &sized);
    assert_eq!(
        image::image_dimensions(dir.path().join("sized.png")).unwrap(),
        (12, 8)
    );
}

#[test]
fn set_reaches_obj_and_gltf_scenes_and_the_built_in_scene() {
    let dir = tempfile::tempdir().unwrap();
    let obj = repo("tests/data/gl/meshes/sphere_12x20.obj");
    let args = ["--set", "render.width=20", "--set", "render.height=10"];
    render_global(dir.path(), &obj, "obj.png", &args);
    assert_eq!(
        image::image_dimensions(dir.path().join("obj.png")).unwrap(),
        (20, 10)
    );
    // A glTF scene the same way: through the TOML form of its camera, lights and settings.
    let gltf = repo("tests/data/blender-lambert/box.gltf");
    render_global(
        dir.path(),
        &gltf,
        "gltf.png",
        &["--set", "render.width=12", "--set", "render.height=10"],
    );
    assert_eq!(
        image::image_dimensions(dir.path().join("gltf.png")).unwrap(),
        (12, 10)
    );
    // An OBJ scene's objects come from the file: --set says what it can reach.
    let o = illum(
        &["info", &obj, "--set", "object[0].shading=\"flat\""],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("--set object[0].shading"), "{err}");
    assert!(err.contains("camera, light, light_model, render"), "{err}");
    // `illum` alone renders the built-in scene with them.
    let o = illum(
        &[
            "--set",
            "render.width=8",
            "--set",
            "render.height=6",
            "--set",
            "render.spp=1",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        image::image_dimensions(dir.path().join("out/default-global.png")).unwrap(),
        (8, 6)
    );
}

#[test]
fn info_counts_a_light_that_set_adds() {
    let dir = tempfile::tempdir().unwrap();
    let lights = |extra: &[&str]| {
        let mut args = vec!["info", "--json"];
        let point = scene("point.toml");
        args.push(&point);
        args.extend_from_slice(extra);
        let o = illum(&args, dir.path());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        v["light_count"]
            .as_u64()
            .unwrap_or_else(|| panic!("no light count in {v}"))
    };
    let before = lights(&[]);
    // One past the end of `light` appends a [[light]].
    let index = format!("light[{before}].position=[0, 1, 0, 1]");
    assert_eq!(lights(&["--set", &index]), before + 1);
}

/// Runs `illum ARGS` and returns its exit status and stderr.
fn fails(args: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(args, dir.path());
    assert!(
        !dir.path().join("out").exists(),
        "nothing may be written: {}",
        stderr(&o)
    );
    (o.status.code(), stderr(&o))
}

#[test]
fn a_bad_override_is_a_usage_error_naming_the_argument_and_the_field() {
    let spot = scene("spotlight.toml");
    let cases = [
        // unknown key
        ("camera.fov=30", "unknown field `fov`"),
        // wrong type
        ("render.width=\"wide\"", "render.width"),
        // a negative width does not fit the type
        ("render.width=-5", "render.width"),
        // NaN parses, and the validator refuses it, naming the loaded scene's field
        ("camera.fovy=nan", "not a finite number"),
        // a valid type, an invalid value
        ("render.width=0", "width"),
        ("light[7].diffuse=[1, 1, 1]", "past the end"),
        ("materials.nothing.shininess=20", "no material `nothing`"),
        ("camera.fovy.x=1", "not a table"),
    ];
    for (set, why) in cases {
        for sub in ["render", "compare", "check", "bench", "info"] {
            let mut args = vec![sub, spot.as_str(), "--set", set];
            match sub {
                "compare" | "bench" => args.extend(["-o", "out"]),
                "check" => args.extend(["--reference", "ref.png"]),
                _ => {}
            }
            let (code, err) = fails(&args);
            assert_eq!(code, Some(2), "{sub} --set {set}: {err}");
            assert!(err.contains(&format!("--set {set}")), "{sub}: {err}");
            assert!(err.contains(why), "{sub} --set {set}: {err}");
            assert!(err.contains(&format!("Usage: illum {sub}")), "{err}");
        }
    }
    // Not PATH=VALUE at all: clap refuses it while parsing.
    for bad in ["camera.fovy", "camera..fovy=1", "c=[1,"] {
        let (code, err) = fails(&["render", &spot, "--set", bad]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("--set"), "{err}");
    }
    // view refuses it before opening a window (no display needed to see that).
    let (code, err) = fails(&["view", &spot, "--set", "camera.fov=30"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--set camera.fov=30"), "{err}");
}

#[test]
fn an_error_of_the_file_itself_stays_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("typo.toml");
    std::fs::write(
        &file,
        "[[light]]\nposition = [0, 0, 1, 0]\ndifuse = [1, 1, 1]\n",
    )
    .unwrap();
    let o = illum(
        &["info", file.to_str().unwrap(), "--set", "camera.fovy=30"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("typo.toml:3:1"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("--set"), "{}", stderr(&o));
}
