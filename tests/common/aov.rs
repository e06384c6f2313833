//! The AOV comparison: render with per-pixel (Phong) shading in HDR with AOVs, then evaluate
//! the f64 equation of `illum::shading` at exactly the eye-space position and normal each
//! pixel saw, with the material of the object and face it saw.

use glam::{DVec3, Vec4};
use illum::image::{Layer, Rendered};
use illum::raster::{RasterOptions, Renderer};
use illum::scene::{Scene, Shading};
use illum::shading::{LightingEnv, shade_eye};

/// Result of comparing one render with the f64 reference.
#[derive(Debug, Default)]
pub struct Agreement {
    pub covered: usize,
    /// Pixels left out because an input sits on a discontinuity of the equation (n·L = 0,
    /// the spot cone's edge), where f32 and f64 may fall on different sides.
    pub skipped: usize,
    /// Largest |gpu - f64| / max(|f64|, floor) over compared channels.
    pub worst_relative: f64,
    pub worst_pixel: Option<(usize, Vec4, DVec3)>,
    pub non_finite: usize,
}

fn layer<'a>(r: &'a Rendered, name: &str) -> &'a Layer {
    r.layers
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no `{name}` layer"))
}

/// HDR options with AOVs.
pub fn aov_options() -> RasterOptions {
    RasterOptions {
        clamp: false,
        aovs: true,
        ..super::options()
    }
}

/// Renders `scene` with every object in Phong shading and compares each covered pixel.
/// `floor` is the smallest magnitude relative errors are taken against (colours below it are
/// compared absolutely against `floor`).
pub fn compare(renderer: &mut Renderer, scene: &Scene, floor: f64) -> Agreement {
    let mut scene = scene.clone();
    scene.settings.shading = Shading::Phong;
    for o in &mut scene.objects {
        o.shading = None;
    }
    let gpu = renderer.upload(&scene).expect("upload");
    let rendered = renderer.render(&gpu).expect("render").rendered;
    let env = LightingEnv::from_scene(&scene);
    let position = &layer(&rendered, "position_eye").data;
    let normal = &layer(&rendered, "normal_eye").data;
    let object = &layer(&rendered, "object").data;
    let mut a = Agreement::default();
    for (i, c) in rendered.color.pixels.iter().enumerate() {
        if !c.is_finite() {
            a.non_finite += 1;
        }
        let index = object[2 * i];
        if index < 0.0 {
            continue;
        }
        a.covered += 1;
        let front = object[2 * i + 1] > 0.5;
        let p = DVec3::new(
            position[3 * i] as f64,
            position[3 * i + 1] as f64,
            position[3 * i + 2] as f64,
        );
        let n = DVec3::new(
            normal[3 * i] as f64,
            normal[3 * i + 1] as f64,
            normal[3 * i + 2] as f64,
        );
        let material = &scene.objects[index as usize].material;
        if on_discontinuity(&env, p, n, front) {
            a.skipped += 1;
            continue;
        }
        let expected = shade_eye(&env, material, p, n, front);
        let got = c.truncate().as_dvec3();
        let rel = ((got - expected).abs() / expected.abs().max(DVec3::splat(floor))).max_element();
        // A NaN error counts as the worst possible.
        let rel = if rel.is_nan() { f64::INFINITY } else { rel };
        if rel > a.worst_relative {
            a.worst_relative = rel;
            a.worst_pixel = Some((i, *c, expected));
        }
    }
    a
}

/// True where f32 rounding can flip a branch of the equation: n·L ≈ 0 (the specular switch)
/// or a point on the edge of a spot cone.
fn on_discontinuity(env: &LightingEnv, p: DVec3, n: DVec3, front: bool) -> bool {
    let mut n = n.normalize_or_zero();
    if env.two_sided && !front {
        n = -n;
    }
    const EDGE: f64 = 1e-4;
    env.lights.iter().any(|l| {
        let to_light = if l.position.w == 0.0 {
            l.position.truncate()
        } else {
            (l.position.truncate() - p).normalize_or_zero()
        };
        let n_dot_l = n.dot(to_light);
        // OpenGL's cone has a step at its edge (for directional lights too); glTF's is smooth.
        let spot_edge = l.spot_cutoff_deg != 180.0
            && l.spot_inner_deg.is_none()
            && ((-to_light).dot(l.spot_direction) - l.spot_cutoff_deg.to_radians().cos()).abs()
                < EDGE;
        n_dot_l.abs() < EDGE || spot_edge
    })
}
