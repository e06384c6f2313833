//! Animations (`[animation]`, `illum render --frames A..B`) and several scenes at once: an
//! orbit's frame is the render of the scene with the camera moved there by hand (bit for bit,
//! globally and locally), a range writes exactly its frames and a frame is the same alone or
//! in a range, and bad animations, ranges and output patterns are refused by name.

mod cli_support;

use std::path::Path;

use cli_support::{illum, stderr};
use illum::image::read_exr;
use illum::scene::{Camera, parse_scene};
use tempfile::TempDir;

/// A small scene seen from (0, 1, 5); the placeholder CAMERA and ANIMATION take the rest.
const SCENE: &str = r#"
[camera]
CAMERA
fovy = 40.0
near = 1.0
far = 20.0

[[light]]
position = [-3.0, 4.0, 5.0, 1.0]

[[object]]
name = "floor"
mesh = { kind = "plane", size = 6.0 }
material = { diffuse = [0.6, 0.6, 0.6] }
translate = [0.0, -1.0, 0.0]

[[object]]
mesh = { kind = "sphere", stacks = 12, slices = 24 }
material = "brass"
translate = [0.5, 0.0, 0.0]

[render]
width = 24
height = 16
spp = 8
max_depth = 3

ANIMATION
"#;

const CAMERA: &str = "eye = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]";

/// 30° a frame about the vertical axis through (0.5, 0, 0).
const ORBIT: &str = "[animation]\nframe_count = 8\n\
    orbit = { centre = [0.5, 0.0, 0.0], axis = [0.0, 1.0, 0.0], degrees_per_frame = 30.0 }";

fn scene_text(camera: &str, animation: &str) -> String {
    SCENE
        .replace("CAMERA", camera)
        .replace("ANIMATION", animation)
}

fn write(dir: &TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn run_ok(args: &[&str], dir: &Path) {
    let out = illum(args, dir);
    assert!(out.status.success(), "illum {args:?}: {}", stderr(&out));
}

/// Whether Vulkan works here; under CI it must.
fn vulkan() -> bool {
    match illum::raster::Renderer::new(&illum::raster::RasterOptions {
        validation: false,
        ..Default::default()
    }) {
        Ok(_) => true,
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set and Vulkan is unavailable: {e}")
        }
        Err(e) => {
            eprintln!("skipping the local half: no Vulkan here ({e})");
            false
        }
    }
}

fn bits(path: &Path) -> Vec<u32> {
    read_exr(path)
        .unwrap()
        .color
        .pixels
        .iter()
        .flat_map(|p| p.to_array())
        .map(f32::to_bits)
        .collect()
}

/// Frame 3 is a quarter turn: the eye (0, 1, 5), 5 in front of and 0.5 left of the axis, goes
/// to (5.5, 1, 0.5) and the target (0, 0, 0) to (0.5, 0, 0.5). That scene, placed by hand,
/// renders the same images bit for bit (global EXR, local PNG).
#[test]
fn an_orbit_frame_is_the_camera_moved_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    let animated = write(&dir, "orbit.toml", &scene_text(CAMERA, ORBIT));
    let by_hand = write(
        &dir,
        "by-hand.toml",
        &scene_text("eye = [5.5, 1.0, 0.5]\ntarget = [0.5, 0.0, 0.5]", ""),
    );
    let d = dir.path();
    let modes: &[&str] = if vulkan() {
        &["global", "local"]
    } else {
        &["global"]
    };
    for mode in modes {
        let ext = if *mode == "global" { "exr" } else { "png" };
        let frames = format!("frame-#.{ext}");
        let hand = format!("hand.{ext}");
        let common = ["--mode", mode, "-q"];
        let mut a = vec![
            "render",
            animated.as_str(),
            "--frames",
            "3..4",
            "-o",
            &frames,
        ];
        a.extend(common);
        run_ok(&a, d);
        let mut b = vec!["render", by_hand.as_str(), "-o", &hand];
        b.extend(common);
        run_ok(&b, d);
        let (frame, hand) = (d.join(format!("frame-3.{ext}")), d.join(&hand));
        if *mode == "global" {
            assert_eq!(bits(&frame), bits(&hand), "global frame 3");
        } else {
            assert_eq!(
                std::fs::read(&frame).unwrap(),
                std::fs::read(&hand).unwrap()
            );
        }
    }
}

/// `--frames 2..4` is half-open: frames 2 and 3, nothing else, and each is the image of that
/// frame rendered alone; with --mode both every frame gets its -local and -global image.
#[test]
fn a_range_writes_exactly_its_frames_each_as_if_alone() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(&dir, "orbit.toml", &scene_text(CAMERA, ORBIT));
    let d = dir.path();
    let out = d.join("range");
    let pattern = out.join("f-####.exr");
    let pattern = pattern.to_str().unwrap();
    run_ok(
        &[
            "render",
            file.as_str(),
            "--mode",
            "global",
            "--frames",
            "2..4",
            "-o",
            pattern,
            "-q",
        ],
        d,
    );
    let mut written: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    assert_eq!(written, ["f-0002.exr", "f-0003.exr"]);
    let alone = d.join("alone-###.exr");
    run_ok(
        &[
            "render",
            file.as_str(),
            "--mode",
            "global",
            "--frames",
            "3..4",
            "-o",
            alone.to_str().unwrap(),
            "-q",
        ],
        d,
    );
    assert_eq!(
        bits(&out.join("f-0003.exr")),
        bits(&d.join("alone-003.exr"))
    );
    assert_ne!(bits(&out.join("f-0002.exr")), bits(&out.join("f-0003.exr")));
}

/// Without -o, frames go to ./out/NAME-FFFF-local.png and the rest, as one render does.
#[test]
fn default_names_carry_the_frame_number() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(&dir, "spin.toml", &scene_text(CAMERA, ORBIT));
    run_ok(
        &[
            "render",
            file.as_str(),
            "--mode",
            "global",
            "--frames",
            "7..8",
            "-q",
        ],
        dir.path(),
    );
    for ext in ["png", "exr"] {
        let f = dir.path().join(format!("out/spin-0007-global.{ext}"));
        assert!(f.is_file(), "{}", f.display());
    }
}

/// Keyframes through the command line: at a keyframe the camera is that keyframe's, so frame
/// 4 of a path through (0, 1, 5) at 0 and (5.5, 1, 0.5) at 4 is the by-hand render.
#[test]
fn a_keyframe_frame_is_its_camera() {
    let dir = tempfile::tempdir().unwrap();
    let keys = "[animation]\nframe_count = 5\n\
        [[animation.keyframe]]\nframe = 0\n\
        [[animation.keyframe]]\nframe = 4\neye = [5.5, 1.0, 0.5]\ntarget = [0.5, 0.0, 0.5]";
    let animated = write(&dir, "keys.toml", &scene_text(CAMERA, keys));
    let by_hand = write(
        &dir,
        "by-hand.toml",
        &scene_text("eye = [5.5, 1.0, 0.5]\ntarget = [0.5, 0.0, 0.5]", ""),
    );
    let d = dir.path();
    let g = ["--mode", "global", "-q"];
    run_ok(
        &[
            &[
                "render",
                animated.as_str(),
                "--frames",
                "all",
                "-o",
                "k-#.exr",
            ][..],
            &g,
        ]
        .concat(),
        d,
    );
    run_ok(
        &[&["render", by_hand.as_str(), "-o", "hand.exr"][..], &g].concat(),
        d,
    );
    assert_eq!(bits(&d.join("k-4.exr")), bits(&d.join("hand.exr")));
    assert_ne!(bits(&d.join("k-2.exr")), bits(&d.join("hand.exr")));
    // The loader, independently: frame 0 holds the scene camera.
    let scene = parse_scene(&scene_text(CAMERA, keys), Path::new("keys.toml")).unwrap();
    let a = scene.animation.as_ref().unwrap();
    assert_eq!(a.camera_at(&scene.camera, 0), scene.camera);
    assert!(
        matches!(a.camera_at(&scene.camera, 4), Camera::LookAt { eye, .. }
        if eye == glam::Vec3::new(5.5, 1.0, 0.5))
    );
}

/// Several scenes at once: each image is the one `illum render` writes for that scene alone;
/// `{scene}` names them, and two scenes of one name are refused before anything renders.
#[test]
fn several_scenes_render_as_each_alone() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(&dir, "a.toml", &scene_text(CAMERA, ""));
    let b = write(
        &dir,
        "b.toml",
        &scene_text(CAMERA, ORBIT).replace("brass", "ruby"),
    );
    let d = dir.path();
    let g = ["--mode", "global", "-q"];
    run_ok(
        &[
            &["render", a.as_str(), b.as_str(), "-o", "many/{scene}.exr"][..],
            &g,
        ]
        .concat(),
        d,
    );
    run_ok(
        &[&["render", b.as_str(), "-o", "b-alone.exr"][..], &g].concat(),
        d,
    );
    assert_eq!(bits(&d.join("many/b.exr")), bits(&d.join("b-alone.exr")));
    assert_ne!(bits(&d.join("many/a.exr")), bits(&d.join("many/b.exr")));
    // Frames of several scenes: every scene needs an animation (a.toml has none).
    let out = illum(
        &[
            &[
                "render",
                b.as_str(),
                a.as_str(),
                "--frames",
                "0..1",
                "-o",
                "{scene}-#.exr",
            ][..],
            &g,
        ]
        .concat(),
        d,
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("a.toml: `animation`"),
        "{}",
        stderr(&out)
    );
    assert!(
        !d.join("b-0.exr").exists(),
        "nothing renders before every scene is checked"
    );
    let twin = write(
        &dir,
        "sub-a.toml",
        &scene_text(CAMERA, "").replace("[camera]", "name = \"a\"\n[camera]"),
    );
    let out = illum(
        &[&["render", a.as_str(), twin.as_str()][..], &g].concat(),
        d,
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("both named `a`"), "{}", stderr(&out));
}

/// Bad input is refused with the file and the field, or the option, and writes nothing.
#[test]
fn bad_animations_ranges_and_patterns_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = write(&dir, "orbit.toml", &scene_text(CAMERA, ORBIT));
    let cases: &[(&[&str], i32, &str)] = &[
        (
            &["--frames", "6..9", "-o", "f-#.exr"],
            1,
            "`animation.frame_count`",
        ),
        (&["--frames", "0..2", "-o", "f.exr"], 2, "one run of `#`"),
        (
            &["--frames", "0..2", "-o", "f-#-#.exr"],
            2,
            "one run of `#`",
        ),
        (&["--frames", "2..2", "-o", "f-#.exr"], 2, "is empty"),
    ];
    for (extra, code, words) in cases {
        let out = illum(
            &[
                &["render", file.as_str(), "--mode", "global", "-q"][..],
                extra,
            ]
            .concat(),
            d,
        );
        assert_eq!(
            out.status.code(),
            Some(*code),
            "{extra:?}: {}",
            stderr(&out)
        );
        assert!(stderr(&out).contains(words), "{extra:?}: {}", stderr(&out));
    }
    let still = write(&dir, "still.toml", &scene_text(CAMERA, ""));
    let out = illum(&["render", still.as_str(), "--frames", "0..1", "-q"], d);
    assert!(
        stderr(&out).contains("still.toml: `animation`"),
        "{}",
        stderr(&out)
    );
    let files: Vec<_> = std::fs::read_dir(d).unwrap().collect();
    assert_eq!(files.len(), 2, "only the two scene files");

    let refused = [
        (
            "[animation]\norbit = { degrees_per_frame = 1.0 }",
            "animation.frame_count",
        ),
        (
            "[animation]\nframe_count = 2",
            "`animation`: no camera path",
        ),
        (
            "[animation]\nframe_count = 2\norbit = { degrees_per_frame = 1.0, frames_per_turn = 4 }",
            "`animation.orbit`",
        ),
        (
            "[animation]\nframe_count = 2\norbit = { axis = [0, 0, 0], degrees_per_frame = 1.0 }",
            "animation.orbit.axis",
        ),
        (
            "[animation]\nframe_count = 2\norbit = { axis = [0, 1, 0], centre = [0, 0, 5], radius = 2.0, degrees_per_frame = 1.0 }",
            "animation.orbit.radius",
        ),
        (
            "[animation]\nframe_count = 2\norbit = { frames_per_turn = 0 }",
            "animation.orbit.frames_per_turn",
        ),
        (
            "[animation]\nframe_count = 2\n[[animation.keyframe]]\nframe = 3\n[[animation.keyframe]]\nframe = 1",
            "animation.keyframe[1].frame",
        ),
        (
            "[animation]\nframe_count = 2\n[[animation.keyframe]]\nframe = 0\neye = [0.0, 0.0, 0.0]",
            "animation.keyframe[0].target",
        ),
        (
            "[animation]\nframe_count = 2\n[[animation.keyframe]]\nframe = 0\nfovy = 180.0",
            "animation.keyframe[0].fovy",
        ),
        ("[animation]\nframe_count = 2\nspeed = 3", "animation.speed"),
    ];
    for (animation, field) in refused {
        let err = parse_scene(&scene_text(CAMERA, animation), Path::new("bad.toml")).unwrap_err();
        let text = err.to_string();
        assert!(
            text.starts_with("bad.toml") && text.contains(field),
            "{animation}: {text}"
        );
    }
    // A camera given as matrices cannot move.
    let matrices = "view = [1.0,0.0,0.0,0.0, 0.0,1.0,0.0,0.0, 0.0,0.0,1.0,0.0, 0.0,0.0,-5.0,1.0]\n\
        projection = [1.0,0.0,0.0,0.0, 0.0,1.0,0.0,0.0, 0.0,0.0,-1.0,-1.0, 0.0,0.0,-0.2,0.0]";
    let text = scene_text(matrices, ORBIT).replace("fovy = 40.0\nnear = 1.0\nfar = 20.0\n", "");
    let err = parse_scene(&text, Path::new("bad.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("`animation`") && err.contains("look-at"),
        "{err}"
    );
}
