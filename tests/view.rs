//! `illum view` in a real window under Xvfb (started here; CI has no display): scripted runs
//! whose screenshots match `illum render`, hot reload that survives a bad edit, and the
//! no-display and no-Vulkan errors. Missing Xvfb or Vulkan fails these tests; it never skips
//! them (`bash scripts/setup.sh` installs both).

#[path = "cli_support/xvfb.rs"]
mod xvfb;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use xvfb::Xvfb;

use illum::image::{Encoding, read_image, read_png};
use illum::testing::{StatisticalOptions, check_statistical};

fn illum(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_illum"));
    c.current_dir(dir).env_remove("RUST_LOG");
    c
}

fn view(x: &Xvfb, dir: &Path, args: &[&str]) -> Command {
    let mut c = illum(dir);
    c.arg("view")
        .args(args)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .args(["--threads", "2"]);
    c
}

fn run(mut c: Command) -> Output {
    let o = c.output().expect("run illum");
    assert!(
        o.status.success(),
        "illum failed ({}):\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// A small scene with a specular sphere on a plane, so orbit and shininess both show.
fn scene_text(shininess: f32, eye: [f32; 3]) -> String {
    format!(
        r#"[camera]
eye = [{}, {}, {}]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 40.0

[[light]]
position = [2.0, 3.0, 4.0, 1.0]
diffuse = [0.9, 0.9, 0.9]
specular = [1.0, 1.0, 1.0]

[[object]]
mesh = {{ kind = "sphere", stacks = 24, slices = 32, radius = 1.0 }}
material = {{ diffuse = [0.7, 0.2, 0.2], specular = [0.6, 0.6, 0.6], shininess = {shininess:?} }}

[[object]]
mesh = {{ kind = "plane", size = 6.0 }}
translate = [0.0, -1.0, 0.0]
material = {{ diffuse = [0.6, 0.6, 0.6] }}

[render]
width = 160
height = 120
spp = 16
"#,
        eye[0], eye[1], eye[2]
    )
}

#[test]
fn without_a_display_view_exits_1_and_points_to_render() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(dir.path())
        .arg("view")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no display") && err.contains("illum render"),
        "{err}"
    );
}

#[test]
fn without_vulkan_view_fails_as_render_does() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let o = view(&x, dir.path(), &[])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no Vulkan"), "{err}");
    assert!(err.contains("scripts/setup.sh"), "{err}");
}

/// Orbit, set shininess, screenshot the local view (equal to `illum render` of the same camera
/// and shininess, byte for byte), then the global view after 16 spp (statistically equal to
/// an independent `illum render --mode global` with another seed), and the split window.
#[test]
fn scripted_screenshots_match_illum_render() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("scene.toml"), scene_text(10.0, [0.0, 1.0, 5.0])).unwrap();
    std::fs::write(
        d.join("events.toml"),
        r#"
[[event]]
do = "orbit"
yaw_deg = 35.0
pitch_deg = 10.0
[[event]]
do = "shininess"
value = 100.0
[[event]]
do = "screenshot"
file = "shots/local.png"
[[event]]
do = "view"
view = "global"
[[event]]
do = "wait_global"
spp = 16
[[event]]
do = "screenshot"
file = "shots/global.exr"
[[event]]
do = "view"
view = "split"
[[event]]
do = "window_shot"
file = "shots/window.png"
[[event]]
do = "quit"
"#,
    )
    .unwrap();
    run(view(&x, d, &["scene.toml", "--script", "events.toml"]));

    // The same camera, computed by the viewer's orbit, written into a scene for `illum render`.
    let original = illum::scene::load_scene(d.join("scene.toml")).unwrap();
    let orbited = illum::view::camera::orbit(&original.camera, 35.0, 10.0);
    let eye = orbited.eye();
    assert!((eye.length() - 26f32.sqrt()).abs() < 1e-4, "{eye}");
    std::fs::write(d.join("ref.toml"), scene_text(100.0, eye.to_array())).unwrap();
    run({
        let mut c = illum(d);
        c.args([
            "render",
            "ref.toml",
            "--mode",
            "local",
            "-o",
            "ref-local.png",
        ]);
        c
    });
    let shot = std::fs::read(d.join("shots/local.png")).unwrap();
    let reference = std::fs::read(d.join("ref-local.png")).unwrap();
    assert!(
        shot == reference,
        "the local screenshot differs from `illum render` of the same camera"
    );
    // And the orbit and the shininess change did change the picture.
    run({
        let mut c = illum(d);
        c.args([
            "render",
            "scene.toml",
            "--mode",
            "local",
            "-o",
            "before.png",
        ]);
        c
    });
    assert_ne!(std::fs::read(d.join("before.png")).unwrap(), shot);

    run({
        let mut c = illum(d);
        c.args([
            "render",
            "ref.toml",
            "--mode",
            "global",
            "--spp",
            "64",
            "--seed",
            "7",
            "--no-progress",
            "-o",
            "ref-global.exr",
        ]);
        c
    });
    let global = read_image(&d.join("shots/global.exr"), Encoding::Linear).unwrap();
    assert_eq!((global.color.width, global.color.height), (160, 120));
    let outcome = check_statistical(
        &global,
        d.join("ref-global.exr"),
        &StatisticalOptions {
            output_dir: Some(d.join("stat")),
            update: false,
            ..StatisticalOptions::default()
        },
    )
    .unwrap();
    assert!(outcome.passed, "{outcome}");

    // The window: local left of the divider (bytes as the local PNG), legend on top.
    let window = read_png(d.join("shots/window.png"), Encoding::Linear).unwrap();
    let local = read_png(d.join("ref-local.png"), Encoding::Linear).unwrap();
    assert_eq!((window.width, window.height), (160, 120));
    let y = 110; // below the legend
    for x in 0..70 {
        assert_eq!(window.get(x, y), local.get(x, y), "pixel {x},{y}");
    }
    assert_eq!(window.get(80, y).truncate(), glam::Vec3::ONE, "divider");
}

/// A bad edit keeps the last good scene and shows the loader's message; a good edit reloads.
#[test]
fn a_bad_hot_reload_keeps_the_last_scene() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = d.join("scene.toml");
    std::fs::write(&scene, scene_text(10.0, [0.0, 1.0, 5.0])).unwrap();
    std::fs::write(
        d.join("events.toml"),
        r#"
[[event]]
do = "screenshot"
file = "before.png"
[[event]]
do = "wait_reload"
timeout_s = 30
[[event]]
do = "screenshot"
file = "bad.png"
[[event]]
do = "window_shot"
file = "bad-window.png"
[[event]]
do = "wait_reload"
timeout_s = 30
[[event]]
do = "screenshot"
file = "good.png"
[[event]]
do = "quit"
"#,
    )
    .unwrap();
    let child = view(&x, d, &["scene.toml", "--script", "events.toml"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let wait_for = |name: &str| {
        let deadline = Instant::now() + Duration::from_secs(60);
        while !d.join(name).exists() {
            assert!(Instant::now() < deadline, "{name} never appeared");
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    wait_for("before.png");
    std::fs::write(&scene, "[camera\neye = [0, 0, 5]\n").unwrap();
    wait_for("bad-window.png");
    std::fs::write(&scene, scene_text(10.0, [0.0, 3.0, 4.0])).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let before = std::fs::read(d.join("before.png")).unwrap();
    assert_eq!(
        std::fs::read(d.join("bad.png")).unwrap(),
        before,
        "the bad edit changed the view"
    );
    // The loader's message is on screen, in the legend's red.
    let window = read_png(d.join("bad-window.png"), Encoding::Linear).unwrap();
    let red = glam::Vec4::new(1.0, 120.0 / 255.0, 120.0 / 255.0, 1.0);
    assert!(
        window
            .pixels
            .iter()
            .any(|p| (*p - red).abs().max_element() < 1e-6)
    );
    // The good edit (a new camera) shows as `illum render` of the file.
    run({
        let mut c = illum(d);
        c.args(["render", "scene.toml", "--mode", "local", "-o", "after.png"]);
        c
    });
    let good = std::fs::read(d.join("good.png")).unwrap();
    assert_ne!(good, before);
    assert_eq!(good, std::fs::read(d.join("after.png")).unwrap());
}

/// Save writes the edited scene (camera and shininess changed through the script, as the keys
/// and the panel change them) as TOML that loads back to exactly that scene.
#[test]
fn save_writes_the_edited_scene() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("scene.toml"), scene_text(10.0, [0.0, 1.0, 5.0])).unwrap();
    std::fs::write(
        d.join("events.toml"),
        r#"
[[event]]
do = "orbit"
yaw_deg = 20.0
[[event]]
do = "shininess"
value = 77.5
object = 0
[[event]]
do = "save"
file = "saved.toml"
[[event]]
do = "quit"
"#,
    )
    .unwrap();
    run(view(&x, d, &["scene.toml", "--script", "events.toml"]));

    let mut expected = illum::scene::load_scene(d.join("scene.toml")).unwrap();
    expected.camera = illum::view::camera::orbit(&expected.camera, 20.0, 0.0);
    let m = &mut expected.objects[0].material;
    m.front.shininess = 77.5;
    m.back.shininess = 77.5;
    let saved = illum::scene::load_scene(d.join("saved.toml")).unwrap();
    assert_eq!(saved.objects[0].material.front.shininess, 77.5);
    assert_eq!(saved.objects[1].material.front.shininess, 0.0);
    assert_eq!(saved, expected);
    // Only the finished file is left: no temporary beside it.
    let names: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(names.is_empty(), "{names:?}");
}

/// The editing panel, drawn by egui into the swapchain: the window as presented (read back
/// from the swapchain) changes where the panel is and nowhere else; with the panel closed it
/// is the composed frame byte for byte. An edit through the panel's code path (the script's
/// `edit`) changes the render to what `illum render` draws of the saved, edited scene, and a
/// refused edit changes nothing and shows the validator's message.
#[test]
fn the_panel_draws_over_the_window_and_its_edits_change_the_render() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("scene.toml"), scene_text(10.0, [0.0, 1.0, 5.0])).unwrap();
    std::fs::write(
        d.join("events.toml"),
        r#"
[[event]]
do = "window_shot"
file = "closed-composed.png"
[[event]]
do = "window_capture"
file = "closed.png"
[[event]]
do = "panel"
open = true
[[event]]
do = "wait_frames"
frames = 3
[[event]]
do = "window_capture"
file = "open.png"
[[event]]
do = "screenshot"
file = "before.png"
[[event]]
do = "edit"
field = "lights[0].diffuse"
value = [0.2, 0.9, 0.3]
[[event]]
do = "edit"
field = "objects[1].material.preset"
value = "jade"
[[event]]
do = "edit"
field = "lights[0].spot_cutoff"
value = 100.0
expect_error = "lights[0].spot_cutoff"
[[event]]
do = "screenshot"
file = "after.png"
[[event]]
do = "window_shot"
file = "refused.png"
[[event]]
do = "save"
file = "edited.toml"
[[event]]
do = "quit"
"#,
    )
    .unwrap();
    let (w, h) = (480, 360);
    run(view(
        &x,
        d,
        &[
            "scene.toml",
            "--script",
            "events.toml",
            "--width",
            "480",
            "--height",
            "360",
        ],
    ));

    let read = |name: &str| read_png(d.join(name), Encoding::Linear).unwrap();
    assert_eq!(
        std::fs::read(d.join("closed.png")).unwrap(),
        std::fs::read(d.join("closed-composed.png")).unwrap(),
        "the presented window differs from the composed frame"
    );
    let (closed, open) = (read("closed.png"), read("open.png"));
    assert_eq!((open.width, open.height), (w, h));
    let mut changed_left = 0;
    for y in 0..h {
        for x in 0..w {
            let same = open.get(x, y) == closed.get(x, y);
            // Right of the panel only the legend's band (moved beside the panel) may change.
            if x >= 400 && y >= 120 {
                assert!(same, "pixel {x},{y} right of the panel changed");
            } else if !same {
                changed_left += 1;
            }
        }
    }
    assert!(
        changed_left > (250 * h) as usize / 2,
        "the panel changed only {changed_left} pixels"
    );

    let edited = illum::scene::load_scene(d.join("edited.toml")).unwrap();
    assert_eq!(edited.lights[0].diffuse, glam::Vec3::new(0.2, 0.9, 0.3));
    assert_eq!(
        edited.lights[0].spot.cutoff_deg, 180.0,
        "the refused edit stuck"
    );
    assert_eq!(
        edited.objects[1].material.front,
        illum::scene::preset("jade").unwrap()
    );
    run({
        let mut c = illum(d);
        c.args(["render", "edited.toml", "--mode", "local", "-o", "ref.png"])
            .args(["--width", "480", "--height", "360"]);
        c
    });
    let after = std::fs::read(d.join("after.png")).unwrap();
    assert_ne!(after, std::fs::read(d.join("before.png")).unwrap());
    assert!(
        after == std::fs::read(d.join("ref.png")).unwrap(),
        "the edited view differs from `illum render` of the saved scene"
    );
    // The refusal is on screen, in the legend's red.
    let red = glam::Vec4::new(1.0, 120.0 / 255.0, 120.0 / 255.0, 1.0);
    assert!(
        read("refused.png")
            .pixels
            .iter()
            .any(|p| (*p - red).abs().max_element() < 1e-6)
    );
}

/// The panel's shininess widget dragged with the pointer (window events through the window's
/// own input path, as a user's drag arrives): 40 pixels right at the widget's speed of 0.5 a
/// pixel take the sphere's shininess from 10 to 30, the camera stays (the panel took the
/// drag), and the view is then `illum render` of the scene with shininess 30, byte for byte.
#[test]
fn dragging_the_panels_shininess_changes_the_scene() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let eye = [0.0, 1.0, 5.0];
    std::fs::write(d.join("scene.toml"), scene_text(10.0, eye)).unwrap();
    std::fs::write(
        d.join("events.toml"),
        r#"
[[event]]
do = "screenshot"
file = "before.png"
[[event]]
do = "panel"
open = true
[[event]]
do = "drag"
widget = "objects[0].material.shininess"
dx = 40.0
steps = 4
[[event]]
do = "screenshot"
file = "after.png"
[[event]]
do = "save"
file = "dragged.toml"
[[event]]
do = "quit"
"#,
    )
    .unwrap();
    let size = ["--width", "400", "--height", "640"];
    run(view(
        &x,
        d,
        &[&["scene.toml", "--script", "events.toml"][..], &size[..]].concat(),
    ));

    let original = illum::scene::load_scene(d.join("scene.toml")).unwrap();
    let dragged = illum::scene::load_scene(d.join("dragged.toml")).unwrap();
    let m = &dragged.objects[0].material;
    assert_eq!(
        (m.front.shininess, m.back.shininess),
        (30.0, 30.0),
        "the drag did not set the shininess it moved to"
    );
    assert_eq!(dragged.objects[1].material, original.objects[1].material);
    assert_eq!(
        dragged.camera, original.camera,
        "the drag reached the camera"
    );

    std::fs::write(d.join("ref.toml"), scene_text(30.0, eye)).unwrap();
    run({
        let mut c = illum(d);
        c.args(["render", "ref.toml", "--mode", "local", "-o", "ref.png"])
            .args(size);
        c
    });
    let after = std::fs::read(d.join("after.png")).unwrap();
    assert_ne!(after, std::fs::read(d.join("before.png")).unwrap());
    assert!(
        after == std::fs::read(d.join("ref.png")).unwrap(),
        "the dragged view differs from `illum render` with shininess 30"
    );
}
