//! `[animation]` of a native scene file into an [`Animation`]: fills the defaults, resolves
//! keyframe keys left out (the previous keyframe's, the first's from the scene camera) and
//! refuses what cannot make a camera, naming the key as the file spells it
//! (`animation.keyframe[1].up`).

use std::path::Path;

use glam::Vec3;

use super::schema::{AnimationSpec, KeyframeSpec, OrbitSpec};
use crate::scene::{Animation, Camera, CameraPath, Keyframe, Orbit, SceneError};

pub fn animation(
    spec: AnimationSpec,
    camera: &Camera,
    path: &Path,
) -> Result<Animation, SceneError> {
    let fail = |field: &str, message: String| SceneError::invalid(path, field, message);
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        ..
    } = *camera
    else {
        return Err(fail(
            "animation",
            "a camera path moves a look-at camera (camera.eye, target, up, fovy), not \
             camera.view / camera.projection matrices"
                .into(),
        ));
    };
    let base = Keyframe {
        frame: 0.0,
        time: None,
        eye,
        target,
        up,
        fovy_deg,
    };
    let fps = match spec.fps {
        None => None,
        Some(fps) if fps.is_finite() && fps > 0.0 => Some(fps),
        Some(fps) => {
            return Err(fail(
                "animation.fps",
                format!("{fps} must be a finite number of frames per second above 0"),
            ));
        }
    };
    let (first_frame, frame_count) = frame_range(&spec, fps, path)?;
    let path_kind = match (spec.orbit, spec.keyframes.is_empty()) {
        (Some(orbit_spec), true) => CameraPath::Orbit(orbit(orbit_spec, &base, path)?),
        (None, false) => CameraPath::Keyframes(keyframes(spec.keyframes, fps, base, path)?),
        (Some(_), false) => {
            return Err(fail(
                "animation",
                "give either orbit or [[animation.keyframe]], not both".into(),
            ));
        }
        (None, true) => {
            return Err(fail(
                "animation",
                "no camera path: give orbit = { .. } or [[animation.keyframe]] tables".into(),
            ));
        }
    };
    let time_range = spec
        .end_time
        .map(|end| (spec.start_time.unwrap_or(0.0), end));
    let animation = Animation {
        first_frame,
        frame_count,
        fps,
        time_range,
        path: path_kind,
    };
    if let CameraPath::Orbit(_) = animation.path {
        // Turning is rigid: frame 0's camera (moved out to the radius) stands for every frame.
        if let Camera::LookAt {
            eye, target, up, ..
        } = animation.camera_at(camera, 0)
        {
            check_view(eye, target, up).map_err(|m| fail("animation.orbit.radius", m))?;
        }
    }
    Ok(animation)
}

/// A frame's time is within this many frames of a frame's own to count as it, so that a time
/// like 0.1 s at 30 fps (3.0000000000000004 frames in f64) means frame 3.
const FRAME_TOLERANCE: f64 = 1e-6;

/// `first_frame` and `frame_count`, or `start_time` and `end_time` (seconds, needing `fps`):
/// the frames `f` whose time `f / fps` lies in `[start_time, end_time)`.
fn frame_range(
    spec: &AnimationSpec,
    fps: Option<f64>,
    path: &Path,
) -> Result<(u32, u32), SceneError> {
    let fail = |field: &str, message: String| SceneError::invalid(path, field, message);
    let in_frames = spec.first_frame.is_some() || spec.frame_count.is_some();
    let in_seconds = spec.start_time.is_some() || spec.end_time.is_some();
    if in_frames && in_seconds {
        let field = if spec.start_time.is_some() {
            "animation.start_time"
        } else {
            "animation.end_time"
        };
        return Err(fail(
            field,
            "give the frame range either in frames (first_frame, frame_count) or in seconds \
             (start_time, end_time), not both"
                .into(),
        ));
    }
    if !in_seconds {
        let first_frame = spec.first_frame.unwrap_or(0);
        let frame_count = spec.frame_count.ok_or_else(|| {
            fail(
                "animation.frame_count",
                "missing: how many frames the animation has (from first_frame, default 0), or \
                 start_time and end_time in seconds"
                    .into(),
            )
        })?;
        if frame_count == 0 {
            return Err(fail(
                "animation.frame_count",
                "0 frames: give at least 1".into(),
            ));
        }
        if first_frame.checked_add(frame_count).is_none() {
            return Err(fail(
                "animation.frame_count",
                format!(
                    "first_frame {first_frame} + frame_count {frame_count} is past {}",
                    u32::MAX
                ),
            ));
        }
        return Ok((first_frame, frame_count));
    }
    let Some(fps) = fps else {
        let field = if spec.start_time.is_some() {
            "animation.start_time"
        } else {
            "animation.end_time"
        };
        return Err(fail(
            field,
            "a range in seconds needs animation.fps (frames per second) to name its frames".into(),
        ));
    };
    let start = spec.start_time.unwrap_or(0.0);
    if !(start.is_finite() && start >= 0.0) {
        return Err(fail(
            "animation.start_time",
            format!("{start} must be a finite number of seconds of at least 0"),
        ));
    }
    let end = spec.end_time.ok_or_else(|| {
        fail(
            "animation.end_time",
            "missing: where the range ends, in seconds (the frame at end_time is not in it)".into(),
        )
    })?;
    // The first frame at or after a time, in f64; then both ends must be u32 frames.
    let frame_at = |t: f64| (t * fps - FRAME_TOLERANCE).ceil().max(0.0);
    let (first, last) = (frame_at(start), frame_at(end));
    if !(end.is_finite() && last <= f64::from(u32::MAX)) {
        return Err(fail(
            "animation.end_time",
            format!("{end} s at {fps} fps is past frame {}", u32::MAX),
        ));
    }
    if last <= first {
        return Err(fail(
            "animation.end_time",
            format!(
                "no frame starts in [{start}, {end}) s at {fps} fps: end_time must come at \
                 least a frame after start_time"
            ),
        ));
    }
    Ok((first as u32, (last - first) as u32))
}

fn orbit(o: OrbitSpec, base: &Keyframe, path: &Path) -> Result<Orbit, SceneError> {
    let fail = |field: &str, message: String| {
        SceneError::invalid(path, format!("animation.orbit.{field}"), message)
    };
    let centre = Vec3::from_array(o.centre.unwrap_or([0.0; 3]));
    if !centre.is_finite() {
        return Err(fail("centre", format!("{centre} is not finite")));
    }
    let axis = Vec3::from_array(o.axis.unwrap_or([0.0, 1.0, 0.0]));
    if !axis.is_finite() || axis.length() < 1e-6 {
        return Err(fail("axis", format!("{axis} is not a direction")));
    }
    let axis = axis.normalize();
    if let Some(r) = o.radius {
        if !(r.is_finite() && r > 0.0) {
            return Err(fail(
                "radius",
                format!("{r} must be a finite number above 0"),
            ));
        }
        let offset = base.eye - centre;
        if (offset - axis * offset.dot(axis)).length() < 1e-6 {
            return Err(fail(
                "radius",
                "the camera's eye is on the axis: there is no direction to move it out along"
                    .into(),
            ));
        }
    }
    let degrees_per_frame = match (o.degrees_per_frame, o.frames_per_turn) {
        (Some(d), None) => {
            nonzero(d).map_err(|m| fail("degrees_per_frame", m))?;
            d
        }
        (None, Some(n)) => {
            nonzero(n).map_err(|m| fail("frames_per_turn", m))?;
            360.0 / n
        }
        _ => {
            return Err(SceneError::invalid(
                path,
                "animation.orbit",
                "give exactly one of degrees_per_frame and frames_per_turn",
            ));
        }
    };
    Ok(Orbit {
        centre,
        axis,
        radius: o.radius,
        degrees_per_frame,
    })
}

fn keyframes(
    specs: Vec<KeyframeSpec>,
    fps: Option<f64>,
    base: Keyframe,
    path: &Path,
) -> Result<Vec<Keyframe>, SceneError> {
    let by_time = specs[0].time.is_some();
    let mut keys: Vec<Keyframe> = Vec::with_capacity(specs.len());
    for (i, k) in specs.into_iter().enumerate() {
        let fail = |field: &str, message: String| {
            SceneError::invalid(path, format!("animation.keyframe[{i}].{field}"), message)
        };
        let previous = keys.last().copied().unwrap_or(base);
        let (frame, time) = keyframe_frame(&k, i, by_time, fps).map_err(|(f, m)| fail(f, m))?;
        let key_name = if by_time { "time" } else { "frame" };
        if i > 0 && frame <= previous.frame {
            return Err(fail(
                key_name,
                format!(
                    "{} does not come after the previous keyframe's {}: keyframes go in \
                     increasing {key_name} order",
                    time.map_or(f64::from(frame), |t| t),
                    previous.time.map_or(f64::from(previous.frame), |t| t),
                ),
            ));
        }
        let vector = |v: Option<[f32; 3]>, old: Vec3, field: &str| {
            let v = v.map(Vec3::from_array).unwrap_or(old);
            if v.is_finite() {
                Ok(v)
            } else {
                Err(fail(field, format!("{v} is not finite")))
            }
        };
        let key = Keyframe {
            frame,
            time,
            eye: vector(k.eye, previous.eye, "eye")?,
            target: vector(k.target, previous.target, "target")?,
            up: vector(k.up, previous.up, "up")?,
            fovy_deg: k.fovy.unwrap_or(previous.fovy_deg),
        };
        check_view(key.eye, key.target, key.up).map_err(|m| fail("target", m))?;
        if !(key.fovy_deg > 0.0 && key.fovy_deg < 180.0) {
            return Err(fail(
                "fovy",
                format!("{}° is outside (0, 180)", key.fovy_deg),
            ));
        }
        keys.push(key);
    }
    Ok(keys)
}

/// A keyframe's frame (and the time it was given at): exactly one of `frame` and `time`, the
/// same one as the first keyframe's, and `time` only with `fps`. Errors: the key and why.
fn keyframe_frame(
    k: &KeyframeSpec,
    i: usize,
    by_time: bool,
    fps: Option<f64>,
) -> Result<(f32, Option<f64>), (&'static str, String)> {
    match (k.frame, k.time) {
        (Some(_), Some(_)) => Err((
            "time",
            "give either frame or time (seconds), not both".into(),
        )),
        (None, None) => Err((
            if by_time { "time" } else { "frame" },
            "missing: where this camera is reached, as frame or time (seconds)".into(),
        )),
        (Some(_), None) if by_time => Err((
            "frame",
            format!(
                "keyframe[0] gives a time: every keyframe gives time (keyframe {i} gives frame)"
            ),
        )),
        (None, Some(_)) if !by_time => Err((
            "time",
            format!(
                "keyframe[0] gives a frame: every keyframe gives frame (keyframe {i} gives time)"
            ),
        )),
        (Some(frame), None) if frame.is_finite() => Ok((frame, None)),
        (Some(frame), None) => Err(("frame", format!("{frame} is not finite"))),
        (None, Some(time)) => {
            let Some(fps) = fps else {
                return Err((
                    "time",
                    "a keyframe in seconds needs animation.fps (frames per second)".into(),
                ));
            };
            let frame = (time * fps) as f32;
            if time.is_finite() && frame.is_finite() {
                Ok((frame, Some(time)))
            } else {
                Err(("time", format!("{time} is not finite")))
            }
        }
    }
}

/// Eye, target and up that make a view: two points apart and an up not along the view.
fn check_view(eye: Vec3, target: Vec3, up: Vec3) -> Result<(), String> {
    let view = target - eye;
    if view.length() < 1e-6 {
        return Err(format!(
            "the eye {eye} and target {target} are the same point"
        ));
    }
    if up.length() < 1e-6 || up.normalize().cross(view.normalize()).length() < 1e-4 {
        return Err(format!("up {up} is parallel to the view direction {view}"));
    }
    Ok(())
}

fn nonzero(x: f64) -> Result<(), String> {
    if x.is_finite() && x != 0.0 {
        Ok(())
    } else {
        Err(format!("{x} must be a finite number other than 0"))
    }
}
