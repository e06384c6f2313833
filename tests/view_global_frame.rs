//! `illum view`'s global view under Xvfb: its frames draw and read back no local image (the
//! tracer's image alone is composed), so a change there uploads and draws no local scene.

#[path = "cli_support/xvfb.rs"]
mod xvfb;

use std::process::Command;

use xvfb::Xvfb;

use illum::image::{Encoding, read_png};

const SCENE: &str = r#"[camera]
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 40.0

[[light]]
position = [2.0, 3.0, 4.0, 1.0]
diffuse = [0.9, 0.9, 0.9]

[[object]]
mesh = { kind = "sphere", stacks = 12, slices = 16, radius = 1.0 }
material = { diffuse = [0.7, 0.2, 0.2] }

[render]
width = 96
height = 64
spp = 1
"#;

const SCRIPT: &str = r#"[[event]]
do = "view"
view = "global"

[[event]]
do = "wait_global"
spp = 1

[[event]]
do = "orbit"
yaw_deg = 10.0

[[event]]
do = "shininess"
value = 20.0

[[event]]
do = "wait_global"
spp = 1

[[event]]
do = "window_shot"
file = "global.png"

[[event]]
do = "quit"
"#;

#[test]
fn the_global_view_draws_no_local_image() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), SCENE).unwrap();
    std::fs::write(dir.path().join("script.toml"), SCRIPT).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_illum"))
        .current_dir(dir.path())
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "illum::view=debug")
        .args(["view", "scene.toml", "--script", "script.toml"])
        .args(["--threads", "2"])
        .output()
        .expect("run illum");
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "illum failed ({}):\n{log}", o.status);
    // At most the first frame, which may come before the script's switch to the global view,
    // uploads the local scene; the two changes in the global view upload and draw nothing.
    let uploads = log.matches("view: local: upload").count();
    assert!(uploads <= 1, "{uploads} local uploads:\n{log}");
    assert!(log.contains("on screen"), "no global image shown:\n{log}");
    // The window's frame has the scene's size all the same, and shows the traced sphere.
    let shot = read_png(dir.path().join("global.png"), Encoding::Linear).unwrap();
    assert_eq!((shot.width, shot.height), (96, 64));
    let centre = shot.get(48, 40);
    assert!(centre.x > 0.05, "centre {centre}");
}
