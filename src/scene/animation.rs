//! A scene's camera animation: a frame range and a camera path, either an orbit (turntable)
//! about an axis or keyframes. Plain data: [`Animation::camera_at`] gives frame `f`'s camera
//! from the scene's own camera and `f` alone, so every frame is an independent task.
//!
//! Keyframes interpolate the eye and the field of view linearly and the orientation (the
//! rotation that `gluLookAt` builds from eye, target and up) by spherical linear interpolation
//! of quaternions: the camera turns at a constant rate along the shortest arc, roll included,
//! with no flip where the view direction passes the up vector. The target of an in-between frame
//! lies on the interpolated view direction at the interpolated eye–target distance.
//!
//! Time is optional: with `fps`, frame `f` is at `f / fps` seconds, and a keyframe or the frame
//! range may be given in seconds; a keyframe's `frame` is then `time · fps`. What the file said
//! (frames or seconds) is kept so that the scene writer writes it back unchanged.
//! `docs/scene-format.md` ("Animation") documents the file keys.

use glam::{DMat3, Mat3, Quat, Vec3};

use super::Camera;

#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// The frames the scene defines, half-open: `first..first + count`.
    pub first_frame: u32,
    pub frame_count: u32,
    /// Frames per second: frame `f` is at time `f / fps`. `None`: the animation counts frames
    /// only.
    pub fps: Option<f64>,
    /// The range as the file gave it in seconds (`start_time`, `end_time`), from which
    /// `first_frame` and `frame_count` were derived; `None` when it gave frames.
    pub time_range: Option<(f64, f64)>,
    pub path: CameraPath,
}

#[derive(Debug, Clone, PartialEq)]
pub enum CameraPath {
    Orbit(Orbit),
    /// At least one, in strictly increasing `frame` order.
    Keyframes(Vec<Keyframe>),
}

/// A turntable: frame `f`'s camera is the scene's camera turned by `degrees_per_frame · f`
/// about the line through `centre` along `axis` (right-handed: counter-clockwise seen from the
/// axis' tip), eye, target and up together. Frame 0 is the scene's camera (with `radius`, moved
/// to that distance from the axis).
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    pub centre: Vec3,
    /// Unit length.
    pub axis: Vec3,
    /// The eye's distance from the axis; `None`: as far as the scene's camera is.
    pub radius: Option<f32>,
    pub degrees_per_frame: f64,
}

/// The camera at one frame (a real number: keyframes may sit between frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Keyframe {
    pub frame: f32,
    /// The time the file gave (seconds), where it gave one: `frame` is then `time · fps`.
    pub time: Option<f64>,
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fovy_deg: f32,
}

impl Animation {
    /// The frames the scene defines, as a half-open range.
    pub fn frames(&self) -> std::ops::Range<u32> {
        self.first_frame..self.first_frame.saturating_add(self.frame_count)
    }

    /// Frame `frame`'s camera: `base` (the scene's look-at camera) moved along the path. Near
    /// and far are the base camera's. A camera given as matrices is returned unchanged (the
    /// file loader refuses an animation with one).
    pub fn camera_at(&self, base: &Camera, frame: u32) -> Camera {
        let Camera::LookAt { near, far, .. } = *base else {
            return base.clone();
        };
        let k = match &self.path {
            CameraPath::Orbit(orbit) => orbit.keyframe_at(base, frame),
            CameraPath::Keyframes(keys) => interpolate(keys, frame as f32),
        };
        Camera::LookAt {
            eye: k.eye,
            target: k.target,
            up: k.up,
            fovy_deg: k.fovy_deg,
            near,
            far,
        }
    }
}

impl Orbit {
    fn keyframe_at(&self, base: &Camera, frame: u32) -> Keyframe {
        let Camera::LookAt {
            eye,
            target,
            up,
            fovy_deg,
            ..
        } = *base
        else {
            unreachable!("camera_at passes look-at cameras only")
        };
        // In f64, so that the angle stays exact over long animations and a quarter turn
        // moves a camera exactly where one would place it by hand.
        let (centre, axis) = (self.centre.as_dvec3(), self.axis.as_dvec3());
        let mut offset = eye.as_dvec3() - centre;
        if let Some(r) = self.radius {
            let along = axis * offset.dot(axis);
            let across = offset - along;
            offset = along + across.normalize_or_zero() * f64::from(r);
        }
        let degrees = (self.degrees_per_frame * f64::from(frame)).rem_euclid(360.0);
        let turn = DMat3::from_axis_angle(axis, degrees.to_radians());
        Keyframe {
            frame: frame as f32,
            time: None,
            eye: (centre + turn * offset).as_vec3(),
            target: (centre + turn * (target.as_dvec3() - centre)).as_vec3(),
            up: (turn * up.as_dvec3()).as_vec3(),
            fovy_deg,
        }
    }
}

/// The camera at `frame` between the keyframes around it; before the first or after the last,
/// that keyframe's camera.
fn interpolate(keys: &[Keyframe], frame: f32) -> Keyframe {
    let last = keys.len() - 1;
    let next = keys.partition_point(|k| k.frame <= frame);
    if next == 0 {
        return keys[0];
    }
    if next > last {
        return keys[last];
    }
    let (a, b) = (&keys[next - 1], &keys[next]);
    if frame == a.frame {
        return *a;
    }
    let t = (frame - a.frame) / (b.frame - a.frame);
    let eye = a.eye.lerp(b.eye, t);
    let turn = orientation(a).slerp(orientation(b), t);
    let distance = lerp(a.eye.distance(a.target), b.eye.distance(b.target), t);
    Keyframe {
        frame,
        time: None,
        eye,
        target: eye + turn * Vec3::NEG_Z * distance,
        up: turn * Vec3::Y,
        fovy_deg: lerp(a.fovy_deg, b.fovy_deg, t),
    }
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// The camera's rotation (eye space → world), as `gluLookAt` builds it: eye space looks down
/// `-z` with `+y` up.
fn orientation(k: &Keyframe) -> Quat {
    let back = (k.eye - k.target).normalize();
    let right = k.up.cross(back).normalize();
    let up = back.cross(right);
    Quat::from_mat3(&Mat3::from_cols(right, up, back)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(frame: f32, eye: Vec3, target: Vec3, up: Vec3, fovy_deg: f32) -> Keyframe {
        Keyframe {
            frame,
            time: None,
            eye,
            target,
            up,
            fovy_deg,
        }
    }

    fn animation(path: CameraPath) -> Animation {
        Animation {
            first_frame: 0,
            frame_count: 100,
            fps: None,
            time_range: None,
            path,
        }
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

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    /// From +z looking at the origin to +x looking at the origin, fov 40° to 60°: halfway, the
    /// eye is at (2.5, 0, 2.5), the view has turned 45° about +y (forward (-sin 45°, 0,
    /// -cos 45°)), 5 from the eye as at both keys, and the fov is 50°.
    #[test]
    fn a_keyframe_midpoint_is_the_analytic_interpolation() {
        let keys = vec![
            key(10.0, Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 40.0),
            key(20.0, Vec3::new(5.0, 0.0, 0.0), Vec3::ZERO, Vec3::Y, 60.0),
        ];
        let a = animation(CameraPath::Keyframes(keys));
        let (eye, target, up, fovy) = look_at(&a.camera_at(&Camera::default(), 15));
        let s = std::f64::consts::FRAC_1_SQRT_2 as f32;
        assert!(close(eye, Vec3::new(2.5, 0.0, 2.5)), "{eye}");
        let forward = Vec3::new(-s, 0.0, -s);
        assert!(close(target, eye + 5.0 * forward), "{target}");
        assert!(close(up, Vec3::Y), "{up}");
        assert!((fovy - 50.0).abs() < 1e-5, "{fovy}");
    }

    /// The same view direction, up turning from +y to +x (a 90° roll): halfway the camera has
    /// rolled 45°, up = (1, 1, 0) / √2, and a quarter of the way 22.5°.
    #[test]
    fn roll_turns_at_a_constant_rate() {
        let eye = Vec3::new(0.0, 0.0, 3.0);
        let keys = vec![
            key(0.0, eye, Vec3::ZERO, Vec3::Y, 45.0),
            key(4.0, eye, Vec3::ZERO, Vec3::X, 45.0),
        ];
        let a = animation(CameraPath::Keyframes(keys));
        for (frame, degrees) in [(2u32, 45.0f64), (1, 22.5)] {
            let (_, target, up, _) = look_at(&a.camera_at(&Camera::default(), frame));
            let r = degrees.to_radians();
            let expected = Vec3::new(r.sin() as f32, r.cos() as f32, 0.0);
            assert!(close(up, expected), "frame {frame}: {up} vs {expected}");
            assert!(close(target, Vec3::ZERO), "frame {frame}: {target}");
        }
    }

    #[test]
    fn frames_outside_the_keyframes_hold_the_nearest_one() {
        let first = key(5.0, Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y, 30.0);
        let last = key(8.0, Vec3::new(0.0, 0.0, 4.0), Vec3::X, Vec3::Y, 70.0);
        let a = animation(CameraPath::Keyframes(vec![first, last]));
        let base = Camera::default();
        assert_eq!(
            look_at(&a.camera_at(&base, 0)),
            (first.eye, first.target, Vec3::Y, 30.0)
        );
        assert_eq!(
            look_at(&a.camera_at(&base, 8)),
            (last.eye, last.target, Vec3::Y, 70.0)
        );
        assert_eq!(look_at(&a.camera_at(&base, 99)).0, last.eye);
    }

    /// A quarter turn a frame about +y through (1, 0, 0): frame 1 takes the eye at (1, 0, 5)
    /// (4 along +z from the centre) to (5, 0, 0), frame 2 to (1, 0, -4); with radius 2 the
    /// eye first moves to 2 from the axis, keeping its height.
    #[test]
    fn an_orbit_turns_the_camera_about_the_axis() {
        let base = Camera::LookAt {
            eye: Vec3::new(1.0, 0.5, 4.0),
            target: Vec3::new(1.0, 0.5, 0.0),
            up: Vec3::Y,
            fovy_deg: 45.0,
            near: 0.1,
            far: 100.0,
        };
        let orbit = |radius| {
            animation(CameraPath::Orbit(Orbit {
                centre: Vec3::X,
                axis: Vec3::Y,
                radius,
                degrees_per_frame: 90.0,
            }))
        };
        let (eye, target, up, _) = look_at(&orbit(None).camera_at(&base, 1));
        assert!(close(eye, Vec3::new(5.0, 0.5, 0.0)), "{eye}");
        assert!(close(target, Vec3::new(1.0, 0.5, 0.0)), "{target}");
        assert!(close(up, Vec3::Y), "{up}");
        let (eye, ..) = look_at(&orbit(None).camera_at(&base, 2));
        assert!(close(eye, Vec3::new(1.0, 0.5, -4.0)), "{eye}");
        let (eye, ..) = look_at(&orbit(Some(2.0)).camera_at(&base, 0));
        assert!(close(eye, Vec3::new(1.0, 0.5, 2.0)), "{eye}");
        let (eye, ..) = look_at(&orbit(Some(2.0)).camera_at(&base, 1));
        assert!(close(eye, Vec3::new(3.0, 0.5, 0.0)), "{eye}");
    }
}
