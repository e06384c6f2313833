//! Camera controls of `illum view`: orbit around the target, pan, dolly, frame all, on a
//! `gluLookAt` camera. Explicit-matrix cameras become an equivalent look-at camera first
//! ([`as_look_at`]), keeping their field of view where the projection is a perspective one.

use glam::{Mat4, Quat, Vec3};

use crate::scene::{Camera, Scene, frame_bounds};

/// The look-at form of `camera`: unchanged for [`Camera::LookAt`]; for explicit matrices the
/// eye, forward and up of the view matrix, a target `focus` units ahead, and the vertical field
/// of view, near and far of a perspective projection (45°, 0.1, 100 when it is not one).
pub fn as_look_at(camera: &Camera, focus: f32) -> Camera {
    match *camera {
        Camera::LookAt { .. } => camera.clone(),
        Camera::Matrices { view, projection } => {
            let inverse = view.inverse();
            let eye = inverse.transform_point3(Vec3::ZERO);
            let forward = inverse.transform_vector3(-Vec3::Z).normalize_or(-Vec3::Z);
            let up = inverse.transform_vector3(Vec3::Y).normalize_or(Vec3::Y);
            let (fovy_deg, near, far) = perspective_of(projection).unwrap_or((45.0, 0.1, 100.0));
            Camera::LookAt {
                eye,
                target: eye + forward * focus,
                up,
                fovy_deg,
                near,
                far,
            }
        }
    }
}

/// `(fovy°, near, far)` of a `gluPerspective` matrix, if `p` is one.
fn perspective_of(p: Mat4) -> Option<(f32, f32, f32)> {
    let (f, a, b) = (p.y_axis.y, p.z_axis.z, p.w_axis.z);
    if p.z_axis.w != -1.0 || f <= 0.0 {
        return None;
    }
    // a = (far + near) / (near - far), b = 2 far near / (near - far).
    let near = b / (a - 1.0);
    let far = b / (a + 1.0);
    (near > 0.0 && far > near).then(|| (2.0 * (1.0 / f).atan().to_degrees(), near, far))
}

/// Rotates the eye around the target: `yaw_deg` about the camera's up vector, then `pitch_deg`
/// about its right vector (positive pitch looks from higher up), keeping the distance. The
/// pitch stops 1° short of the up vector so the view never flips.
pub fn orbit(camera: &Camera, yaw_deg: f32, pitch_deg: f32) -> Camera {
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        near,
        far,
    } = as_look_at(camera, 5.0)
    else {
        unreachable!("as_look_at returns a look-at camera")
    };
    let up_n = up.normalize_or(Vec3::Y);
    let offset = eye - target;
    let offset = Quat::from_axis_angle(up_n, yaw_deg.to_radians()) * offset;
    let right = up_n.cross(offset).normalize_or(Vec3::X);
    // Angle between the offset and up, limited to [1°, 179°].
    let distance = offset.length();
    let angle = (offset.dot(up_n) / distance.max(f32::MIN_POSITIVE))
        .clamp(-1.0, 1.0)
        .acos();
    let limit = 1f32.to_radians();
    let new_angle = (angle - pitch_deg.to_radians()).clamp(limit, std::f32::consts::PI - limit);
    let offset = Quat::from_axis_angle(right, new_angle - angle) * offset;
    Camera::LookAt {
        eye: target + offset,
        target,
        up,
        fovy_deg,
        near,
        far,
    }
}

/// Moves eye and target together in the image plane by `dx`, `dy` (fractions of the visible
/// height at the target's distance; positive moves the scene content right and up on screen).
pub fn pan(camera: &Camera, dx: f32, dy: f32) -> Camera {
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        near,
        far,
    } = as_look_at(camera, 5.0)
    else {
        unreachable!("as_look_at returns a look-at camera")
    };
    let forward = (target - eye).normalize_or(-Vec3::Z);
    let right = forward.cross(up).normalize_or(Vec3::X);
    let true_up = right.cross(forward);
    let height = 2.0 * (target - eye).length() * (fovy_deg.to_radians() / 2.0).tan();
    let shift = (-right * dx - true_up * dy) * height;
    Camera::LookAt {
        eye: eye + shift,
        target: target + shift,
        up,
        fovy_deg,
        near,
        far,
    }
}

/// Moves the eye towards the target, its distance multiplied by `factor` (< 1 closer). Near
/// and far planes scale with it so the scene stays between them.
pub fn dolly(camera: &Camera, factor: f32) -> Camera {
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        near,
        far,
    } = as_look_at(camera, 5.0)
    else {
        unreachable!("as_look_at returns a look-at camera")
    };
    let factor = factor.clamp(1e-3, 1e3);
    Camera::LookAt {
        eye: target + (eye - target) * factor,
        target,
        up,
        fovy_deg,
        near: near * factor,
        far: far * factor,
    }
}

/// World-space bounds of every object's mesh.
pub fn scene_bounds(scene: &Scene) -> Option<(Vec3, Vec3)> {
    let mut bounds: Option<(Vec3, Vec3)> = None;
    for object in &scene.objects {
        let Some((lo, hi)) = object.mesh.bounds() else {
            continue;
        };
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let p = object.transform.transform_point3(corner);
            bounds = Some(match bounds {
                Some((a, b)) => (a.min(p), b.max(p)),
                None => (p, p),
            });
        }
    }
    bounds
}

/// Looks at the centre of the scene's bounds from the current direction, at the distance where
/// its bounding sphere fills the vertical field of view (as [`frame_bounds`] does from +z).
pub fn frame_all(camera: &Camera, scene: &Scene) -> Camera {
    let Some((lo, hi)) = scene_bounds(scene) else {
        return camera.clone();
    };
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        ..
    } = as_look_at(camera, 5.0)
    else {
        unreachable!("as_look_at returns a look-at camera")
    };
    let Camera::LookAt {
        eye: framed_eye,
        target: centre,
        near,
        far,
        ..
    } = frame_bounds(lo, hi, fovy_deg)
    else {
        unreachable!("frame_bounds returns a look-at camera")
    };
    let distance = (framed_eye - centre).length();
    let direction = (eye - target).normalize_or(Vec3::Z);
    Camera::LookAt {
        eye: centre + direction * distance,
        target: centre,
        up,
        fovy_deg,
        near,
        far,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::LookAt {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }

    fn eye(c: &Camera) -> Vec3 {
        c.eye()
    }

    #[test]
    fn a_quarter_orbit_moves_the_eye_from_plus_z_to_plus_x() {
        let c = orbit(&camera(), 90.0, 0.0);
        assert!(
            (eye(&c) - Vec3::new(5.0, 0.0, 0.0)).length() < 1e-5,
            "{c:?}"
        );
        let c = orbit(&camera(), 0.0, 30.0);
        let e = eye(&c);
        assert!((e.length() - 5.0).abs() < 1e-5);
        assert!((e.y - 5.0 * 0.5).abs() < 1e-5, "{e}");
    }

    #[test]
    fn pitch_stops_short_of_the_pole() {
        let c = orbit(&camera(), 0.0, 120.0);
        let e = eye(&c);
        assert!(e.y < 5.0 && e.y > 4.99, "{e}");
        assert!(e.z > 0.0, "{e}");
    }

    #[test]
    fn dolly_and_pan_move_as_asked() {
        let c = dolly(&camera(), 0.5);
        assert!((eye(&c) - Vec3::new(0.0, 0.0, 2.5)).length() < 1e-6);
        let c = pan(&camera(), 0.1, 0.0);
        let height = 2.0 * 5.0 * (22.5f32).to_radians().tan();
        // The scene moves right, so the camera moves left.
        assert!((eye(&c).x + 0.1 * height).abs() < 1e-5, "{c:?}");
    }

    #[test]
    fn explicit_matrices_become_the_same_view() {
        let c = camera();
        let m = Camera::Matrices {
            view: c.view(),
            projection: c.projection(1.5),
        };
        let back = as_look_at(&m, 5.0);
        assert!(back.view().abs_diff_eq(c.view(), 1e-5));
        assert!(back.projection(1.5).abs_diff_eq(c.projection(1.5), 1e-4));
    }
}
