//! Animations timed in seconds (`fps`, keyframe `time`, `start_time` / `end_time`): frame `f`
//! is at `f / fps`, so a keyframe at 0.5 s at 24 fps is frame 12 and a range in seconds is the
//! frames whose times lie in it; the same animation in frames gives the same camera at every
//! frame, bit for bit; mixing the two ways, or seconds without `fps`, is refused by field; the
//! scene writer writes seconds back as seconds.

use std::path::Path;

use glam::Vec3;
use illum::scene::{Animation, Camera, Scene, parse_scene, scene_to_toml};

fn scene(animation: &str) -> Result<Scene, String> {
    let text = format!(
        "[camera]\neye = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nfovy = 40.0\n\n\
         [[object]]\nmesh = {{ kind = \"sphere\" }}\n\n[animation]\n{animation}\n"
    );
    parse_scene(&text, Path::new("timed.toml")).map_err(|e| e.to_string())
}

fn animation(scene: &Scene) -> &Animation {
    scene.animation.as_ref().expect("an animation")
}

/// Three keyframes; `at` is `frame` or `time` and `t` the three places in that unit.
fn three_keys(at: &str, t: [f64; 3]) -> String {
    format!(
        "[[animation.keyframe]]\n{at} = {}\n\n\
         [[animation.keyframe]]\n{at} = {}\neye = [4.0, 2.0, 1.0]\ntarget = [0.5, 0.0, -1.0]\n\
         fovy = 30.0\n\n\
         [[animation.keyframe]]\n{at} = {}\neye = [-3.0, 1.0, 2.0]\n",
        t[0], t[1], t[2]
    )
}

fn look_at(camera: &Camera) -> (Vec3, Vec3, Vec3, f32) {
    match *camera {
        Camera::LookAt {
            eye,
            target,
            up,
            fovy_deg,
            ..
        } => (eye, target, up, fovy_deg),
        Camera::Matrices { .. } => panic!("a look-at camera"),
    }
}

/// At 24 fps the keyframe at 0.5 s is frame 12: frame 12's camera is exactly that keyframe's
/// (eye, target, fovy as written), and every frame of the timed animation equals the same
/// animation written in frames 0, 12 and 36, bit for bit.
#[test]
fn a_keyframe_at_half_a_second_at_24_fps_is_frame_12() {
    let timed = scene(&format!(
        "fps = 24\nframe_count = 48\n{}",
        three_keys("time", [0.0, 0.5, 1.5])
    ))
    .unwrap();
    let (eye, target, _, fovy) = look_at(&animation(&timed).camera_at(&timed.camera, 12));
    assert_eq!(eye, Vec3::new(4.0, 2.0, 1.0));
    assert_eq!(target, Vec3::new(0.5, 0.0, -1.0));
    assert_eq!(fovy, 30.0);

    let framed = scene(&format!(
        "frame_count = 48\n{}",
        three_keys("frame", [0.0, 12.0, 36.0])
    ))
    .unwrap();
    for f in 0..48 {
        assert_eq!(
            animation(&timed).camera_at(&timed.camera, f),
            animation(&framed).camera_at(&framed.camera, f),
            "frame {f}"
        );
    }
    // Halfway between 0.5 s and 1.5 s is 1.0 s, frame 24: the eye halfway between the keys.
    let (eye, ..) = look_at(&animation(&timed).camera_at(&timed.camera, 24));
    assert!(
        (eye - Vec3::new(0.5, 1.5, 1.5)).abs().max_element() < 1e-6,
        "{eye}"
    );
}

/// `[start_time, end_time)` holds the frames whose time `f / fps` lies in it: 0.5 s to 2 s at
/// 24 fps is frames 12 .. 47; 0.1 s to 0.2 s at 30 fps is frames 3 .. 5 (0.1 · 30 is
/// 3.0000000000000004 in f64, still frame 3); a start between frames begins at the next one.
#[test]
fn a_range_in_seconds_is_the_frames_whose_times_lie_in_it() {
    let keys = three_keys("frame", [0.0, 1.0, 2.0]);
    for (range, first, count) in [
        ("fps = 24\nstart_time = 0.5\nend_time = 2.0", 12, 36),
        ("fps = 24\nend_time = 2.0", 0, 48),
        ("fps = 30\nstart_time = 0.1\nend_time = 0.2", 3, 3),
        ("fps = 10\nstart_time = 0.25\nend_time = 0.61", 3, 4),
    ] {
        let s = scene(&format!("{range}\n{keys}")).unwrap();
        let a = animation(&s);
        assert_eq!((a.first_frame, a.frame_count), (first, count), "{range}");
    }
}

#[test]
fn mixing_frames_and_seconds_or_seconds_without_fps_is_refused_by_field() {
    let by_time = three_keys("time", [0.0, 0.5, 1.0]);
    let by_frame = three_keys("frame", [0.0, 1.0, 2.0]);
    let mixed = by_time.replacen("time = 0.5", "frame = 12", 1);
    let both = by_time.replacen("time = 0.5", "time = 0.5\nframe = 12", 1);
    let neither = by_time.replacen("time = 0.5\n", "", 1);
    for (animation, field) in [
        (
            format!("frame_count = 4\n{by_time}"),
            "`animation.keyframe[0].time`",
        ),
        (
            format!("fps = 24\nframe_count = 4\n{mixed}"),
            "`animation.keyframe[1].frame`",
        ),
        (
            format!("fps = 24\nframe_count = 4\n{both}"),
            "`animation.keyframe[1].time`",
        ),
        (
            format!("fps = 24\nframe_count = 4\n{neither}"),
            "`animation.keyframe[1].time`",
        ),
        (
            format!(
                "fps = 24\nframe_count = 4\n{}",
                three_keys("time", [0.0, 1.0, 0.5])
            ),
            "`animation.keyframe[2].time`",
        ),
        (
            format!("end_time = 2.0\n{by_frame}"),
            "`animation.end_time`",
        ),
        (
            format!("fps = 24\nframe_count = 4\nstart_time = 1.0\n{by_frame}"),
            "`animation.start_time`",
        ),
        (
            format!("fps = 24\nstart_time = 1.0\n{by_frame}"),
            "`animation.end_time`",
        ),
        (
            format!("fps = 24\nstart_time = 1.01\nend_time = 1.03\n{by_frame}"),
            "`animation.end_time`",
        ),
        (
            format!("fps = 24\nstart_time = -1.0\nend_time = 1.0\n{by_frame}"),
            "`animation.start_time`",
        ),
        (
            format!("fps = 0\nframe_count = 4\n{by_frame}"),
            "`animation.fps`",
        ),
    ] {
        let err = scene(&animation).expect_err(&animation);
        assert!(
            err.starts_with("timed.toml") && err.contains(field),
            "{animation}\nwants {field}: {err}"
        );
    }
}

/// Saved and loaded again, a timed animation is the same scene and is written in seconds (no
/// frame numbers appear that the file did not give).
#[test]
fn the_scene_writer_writes_seconds_back_as_seconds() {
    let timed = scene(&format!(
        "fps = 24\nstart_time = 0.5\nend_time = 2.0\n{}",
        three_keys("time", [0.0, 1.0 / 3.0, 1.5])
    ))
    .unwrap();
    let text = scene_to_toml(&timed, Path::new("saved.toml")).unwrap();
    let saved: toml::Table = text.parse().unwrap();
    let a = saved["animation"].as_table().unwrap();
    assert_eq!(a["fps"].as_float(), Some(24.0));
    assert_eq!(a["start_time"].as_float(), Some(0.5));
    assert_eq!(a["end_time"].as_float(), Some(2.0));
    assert!(
        !a.contains_key("first_frame") && !a.contains_key("frame_count"),
        "{text}"
    );
    let keys = a["keyframe"].as_array().unwrap();
    assert_eq!(keys[1]["time"].as_float(), Some(1.0 / 3.0));
    assert!(
        keys.iter()
            .all(|k| !k.as_table().unwrap().contains_key("frame")),
        "{text}"
    );
    let back = parse_scene(&text, Path::new("saved.toml")).unwrap();
    assert_eq!(back.animation, timed.animation);
}
