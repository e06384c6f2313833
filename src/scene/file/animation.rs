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
        eye,
        target,
        up,
        fovy_deg,
    };
    let first_frame = spec.first_frame.unwrap_or(0);
    let frame_count = spec.frame_count.ok_or_else(|| {
        fail(
            "animation.frame_count",
            "missing: how many frames the animation has (from first_frame, default 0)".into(),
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
    let path_kind = match (spec.orbit, spec.keyframes.is_empty()) {
        (Some(orbit_spec), true) => CameraPath::Orbit(orbit(orbit_spec, &base, path)?),
        (None, false) => CameraPath::Keyframes(keyframes(spec.keyframes, base, path)?),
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
    let animation = Animation {
        first_frame,
        frame_count,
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
    base: Keyframe,
    path: &Path,
) -> Result<Vec<Keyframe>, SceneError> {
    let mut keys: Vec<Keyframe> = Vec::with_capacity(specs.len());
    for (i, k) in specs.into_iter().enumerate() {
        let fail = |field: &str, message: String| {
            SceneError::invalid(path, format!("animation.keyframe[{i}].{field}"), message)
        };
        let previous = keys.last().copied().unwrap_or(base);
        if !k.frame.is_finite() {
            return Err(fail("frame", format!("{} is not finite", k.frame)));
        }
        if i > 0 && k.frame <= previous.frame {
            return Err(fail(
                "frame",
                format!(
                    "{} does not come after the previous keyframe's {}: keyframes go in \
                     increasing frame order",
                    k.frame, previous.frame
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
            frame: k.frame,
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
