//! Cut-outs (`alpha_cutoff`, glTF's MASK) and emission textures in the path tracer, against
//! answers that need no renderer. A fine mask with one hole in every 2×2 texels between a
//! light and a floor lets through a quarter of the light: the floor's radiance is a quarter of
//! what it is with no mask, for a sun (shadow rays) and for an emissive quad (shadow rays to
//! light samples and bounce rays that find the light), one path at a time and in SIMD lanes.
//! Seen from above, a quarter of the mask's area shows the floor behind it (camera rays, in
//! packets of eight). A constant alpha below the cutoff removes the surface, one above keeps
//! it whole. An emitter with a two-colour emission texture, seen directly, shows each colour
//! times its factor; with a fine pattern, it lights a floor as a constant emitter of its mean
//! does. Seen strongly minified by camera rays, textures are read at the level their ray cone
//! picks: a one-texel checkerboard emitter shows its mean in every pixel, and a one-texel
//! checkerboard fence (alpha 0 and 1, mean 0.5) is whole under a cutoff of 0.3 and gone under
//! 0.7, as OpenGL's alpha test after the trilinear fetch makes it in the local model (read
//! unfiltered, both would be a scatter of texels in every pixel).

use illum::image::Image;
use illum::scene::parse_scene;
use illum::scene::texture::srgb_decode;
use illum::trace::{TraceOptions, render};

/// The image, and whether it was rendered in SIMD lanes (asked for with `lanes`).
fn trace_lanes(text: &str, dir: &std::path::Path, lanes: bool) -> (Image, bool) {
    let scene = parse_scene(text, &dir.join("s.toml")).unwrap();
    let opts = TraceOptions {
        lanes,
        threads: Some(2),
        progress: false,
        ..TraceOptions::from_scene(&scene)
    };
    let out = render(&scene, &opts).unwrap();
    (out.rendered.color, out.stats.lanes)
}

fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

fn trace(text: &str, dir: &std::path::Path, lanes: bool) -> Image {
    trace_lanes(text, dir, lanes).0
}

fn mean_red(img: &Image) -> f64 {
    img.pixels.iter().map(|p| p.x as f64).sum::<f64>() / img.pixels.len() as f64
}

/// A 2×2 RGBA mask, white, with alpha 0 at texel (0, 0) and 255 elsewhere: a quarter open;
/// and the same pattern in the red channel of an opacity texture.
fn write_mask(dir: &std::path::Path) {
    let open = |x: u32, y: u32| x == 0 && y == 0;
    image::RgbaImage::from_fn(2, 2, |x, y| {
        image::Rgba([255, 255, 255, if open(x, y) { 0 } else { 255 }])
    })
    .save(dir.join("mask.png"))
    .unwrap();
    image::RgbImage::from_fn(2, 2, |x, y| {
        image::Rgb(if open(x, y) {
            [0, 255, 255]
        } else {
            [255, 0, 0]
        })
    })
    .save(dir.join("opacity.png"))
    .unwrap();
}

/// The mask material: texel alpha × material alpha against a 0.5 cutoff, sampled with
/// nearest filters (alpha exactly 0 or 1), repeated 256 times across the 4-unit plane.
const MASK: &str = r#"diffuse = [0.0, 0.0, 0.0], alpha_cutoff = 0.5, texture = { file = "mask.png", min_filter = "nearest", mag_filter = "nearest", scale = [256.0, 256.0] }"#;

/// The same mask as an opacity texture (red channel × material alpha): no diffuse texture, so
/// the SIMD lanes can render it.
const OPACITY_MASK: &str = r#"diffuse = [0.0, 0.0, 0.0], alpha_cutoff = 0.5, opacity_texture = { file = "opacity.png", min_filter = "nearest", mag_filter = "nearest", scale = [256.0, 256.0] }"#;

/// A floor seen from below a mask plane at height 1 (the camera at 0.5 looks straight down),
/// lit from above by LIGHT; direct lighting only.
const FLOOR_UNDER: &str = r#"
[camera]
eye = [0.0, 0.5, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 30.0

LIGHT

[[object]]
mesh = { kind = "plane", size = 4.0 }
material = { diffuse = [0.5, 0.5, 0.5] }

[[object]]
mesh = { kind = "plane", size = 4.0 }
translate = [0.0, 1.0, 0.0]
material = { MASK }

[render]
width = 16
height = 16
spp = SPP
max_depth = 2
"#;

const SUN: &str = "[[light]]\nposition = [0.0, 1.0, 0.0, 0.0]\ndiffuse = [1.0, 1.0, 1.0]";

/// An emissive quad at height 2 facing down (no delta light: the lanes' case).
const QUAD: &str = r#"[[object]]
mesh = { kind = "plane", size = 1.0 }
translate = [0.0, 2.0, 0.0]
rotate = { axis = [1.0, 0.0, 0.0], angle = 180.0 }
material = { diffuse = [0.0, 0.0, 0.0], emission = [4.0, 4.0, 4.0] }"#;

fn floor_scene(light: &str, mask: &str, spp: u32) -> String {
    FLOOR_UNDER
        .replace("LIGHT", light)
        .replace("MASK", mask)
        .replace("SPP", &spp.to_string())
}

/// The floor's mean radiance under the mask over that under the same plane with material
/// alpha 0, which the cutoff removes everywhere (the same scene with the light unblocked).
fn open_fraction(light: &str, mask: &str, spp: u32, lanes: bool) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    write_mask(dir.path());
    let (masked, used_lanes) = trace_lanes(&floor_scene(light, mask, spp), dir.path(), lanes);
    assert_eq!(used_lanes, lanes && has_avx2(), "lanes where asked for");
    let gone = mask.replace(
        "diffuse = [0.0, 0.0, 0.0]",
        "diffuse = [0.0, 0.0, 0.0], alpha = 0.0",
    );
    let open = trace(&floor_scene(light, &gone, spp), dir.path(), lanes);
    let (m, o) = (mean_red(&masked), mean_red(&open));
    assert!(o > 0.05, "the floor is lit: {o}");
    m / o
}

/// Shadow rays from the floor towards a sun meet the mask at one point each: a hole there
/// lets the light through. 4096 samples of a Bernoulli(1/4) light: σ = 0.0068.
#[test]
fn a_sun_through_a_mask_lights_the_floor_by_its_open_fraction() {
    let f = open_fraction(SUN, MASK, 16, false);
    assert!((f - 0.25).abs() < 0.03, "open fraction {f}, expected 0.25");
}

/// An emissive quad lights the floor through the mask by light samples (shadow rays) and by
/// BSDF samples that reach it (bounce rays), combined by MIS: both see a quarter of it, one
/// path at a time and in SIMD lanes (with the opacity-texture mask, which they take), and
/// with the diffuse texture's alpha as the mask.
#[test]
fn an_area_light_through_a_mask_lights_the_floor_by_its_open_fraction() {
    for (mask, lanes) in [(OPACITY_MASK, false), (OPACITY_MASK, true), (MASK, false)] {
        let f = open_fraction(QUAD, mask, 64, lanes);
        assert!(
            (f - 0.25).abs() < 0.03,
            "lanes {lanes}: open fraction {f}, expected 0.25"
        );
    }
}

/// A constant alpha below the cutoff removes the plane (the floor is lit as with no plane);
/// one at or above it keeps the plane whole (the floor is dark).
#[test]
fn a_constant_alpha_removes_or_keeps_the_whole_surface() {
    let dir = tempfile::tempdir().unwrap();
    let plain = "diffuse = [0.0, 0.0, 0.0]";
    let no_plane = floor_scene(SUN, plain, 4).replace(
        "translate = [0.0, 1.0, 0.0]",
        "translate = [0.0, -1.0, 0.0]",
    );
    let below = floor_scene(SUN, &format!("{plain}, alpha = 0.3, alpha_cutoff = 0.5"), 4);
    let at = floor_scene(SUN, &format!("{plain}, alpha = 0.5, alpha_cutoff = 0.5"), 4);
    let reference = trace(&no_plane, dir.path(), false);
    assert!(mean_red(&reference) > 0.2);
    assert_eq!(trace(&below, dir.path(), false).pixels, reference.pixels);
    assert_eq!(mean_red(&trace(&at, dir.path(), false)), 0.0);
}

/// Seen from above, unlit, the red mask plane covers three quarters of the view and the green
/// floor behind it shows through the rest: camera rays (eight per pixel, as packets) skip the
/// holes. 16·16·16 samples: σ = 0.0068.
#[test]
fn camera_rays_see_through_the_holes() {
    let dir = tempfile::tempdir().unwrap();
    write_mask(dir.path());
    let text = r#"
[camera]
eye = [0.0, 1.5, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 30.0

[light_model]
lighting = false

[[object]]
mesh = { kind = "plane", size = 4.0 }
material = { diffuse = [0.0, 1.0, 0.0] }

[[object]]
mesh = { kind = "plane", size = 4.0 }
translate = [0.0, 1.0, 0.0]
material = { MASK }

[render]
width = 16
height = 16
spp = 16
"#
    .replace("MASK", &MASK.replace("[0.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"));
    let img = trace(&text, dir.path(), false);
    let n = img.pixels.len() as f64;
    let red = mean_red(&img);
    let green = img.pixels.iter().map(|p| p.y as f64).sum::<f64>() / n;
    assert!((red - 0.75).abs() < 0.03, "mask {red}, expected 0.75");
    assert!((green - 0.25).abs() < 0.03, "floor {green}, expected 0.25");
    assert!(
        (red + green - 1.0).abs() < 1e-6,
        "every pixel sees one of the two"
    );
}

/// A 2×1 emission texture (left texel A, right texel B) on an emitter that fills the view:
/// seen directly (`max_depth` 1), each pixel away from the middle is its texel (sRGB-decoded)
/// times the emission factor, exactly.
#[test]
fn a_textured_emitter_seen_directly_is_its_texel_times_its_factor() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = ([200u8, 40, 90], [10u8, 250, 128]);
    image::RgbImage::from_fn(2, 1, |x, _| image::Rgb(if x == 0 { a } else { b }))
        .save(dir.path().join("emit.png"))
        .unwrap();
    let factor = [2.0f32, 1.0, 0.5];
    let text = r#"
[camera]
eye = [0.0, 1.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 60.0

[[object]]
mesh = { kind = "plane", size = 4.0 }
material = { diffuse = [0.0, 0.0, 0.0], emission = [2.0, 1.0, 0.5], emission_texture = { file = "emit.png", min_filter = "nearest", mag_filter = "nearest" } }

[render]
width = 16
height = 8
spp = 4
max_depth = 1
"#;
    let img = trace(text, dir.path(), false);
    let expect = |t: [u8; 3]| std::array::from_fn::<f32, 3, _>(|k| factor[k] * srgb_decode(t[k]));
    for y in 0..img.height {
        for x in (0..img.width).filter(|&x| x != 7 && x != 8) {
            let p = img.get(x, y);
            let want = expect(if x < 8 { a } else { b });
            let got = [p.x, p.y, p.z];
            assert!(
                (0..3).all(|k| (got[k] - want[k]).abs() <= 1e-6 * want[k].max(1.0)),
                "pixel ({x}, {y}): {got:?}, expected {want:?}"
            );
        }
    }
}

/// An emission texture repeated finely over a quad lights a floor as a constant emitter of
/// the texture's mean does: light sampling (which chooses points on the quad) and BSDF
/// sampling (which finds them) read the same radiance, so their MIS combination is unbiased.
#[test]
fn a_finely_textured_emitter_lights_like_its_mean() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (255u8, 64u8);
    image::RgbImage::from_fn(2, 2, |x, y| {
        image::Rgb([if (x + y) % 2 == 0 { a } else { b }; 3])
    })
    .save(dir.path().join("emit.png"))
    .unwrap();
    let mean = 0.5 * (srgb_decode(a) + srgb_decode(b));
    let scene = |material: &str| {
        floor_scene(
            &QUAD.replace("emission = [4.0, 4.0, 4.0]", material),
            "diffuse = [0.0, 0.0, 0.0]",
            64,
        )
        .replace(
            "translate = [0.0, 1.0, 0.0]",
            "translate = [0.0, -1.0, 0.0]",
        )
    };
    let textured = scene(
        r#"emission = [4.0, 4.0, 4.0], emission_texture = { file = "emit.png", min_filter = "nearest", mag_filter = "nearest", scale = [64.0, 64.0] }"#,
    );
    let constant = scene(&format!("emission = [{0}, {0}, {0}]", 4.0 * mean));
    let (t, c) = (
        mean_red(&trace(&textured, dir.path(), false)),
        mean_red(&trace(&constant, dir.path(), false)),
    );
    assert!(c > 0.01, "the floor is lit: {c}");
    assert!(
        (t / c - 1.0).abs() < 0.03,
        "textured {t} against its mean {c}"
    );
}

/// A 256×256 one-texel checkerboard (black and white), saved as `name`; with `alpha`, white
/// everywhere with the pattern in the alpha channel instead.
fn write_checker(dir: &std::path::Path, name: &str, alpha: bool) {
    let on = |x: u32, y: u32| (x + y).is_multiple_of(2);
    let n = 256;
    let img = image::RgbaImage::from_fn(n, n, |x, y| {
        let v = if on(x, y) { 255 } else { 0 };
        image::Rgba(if alpha {
            [255, 255, 255, v]
        } else {
            [v, v, v, 255]
        })
    });
    img.save(dir.join(name)).unwrap();
}

/// A one-texel checkerboard emitter seen from far (about 13 texels a pixel, max_depth 1):
/// every pixel is the texture's mean times the factor, because the camera ray's cone picks a
/// level where the box filter has averaged the pattern (at the finest level, 4 samples a pixel
/// land on a few random black and white texels).
#[test]
fn a_minified_checkerboard_emitter_shows_its_mean_in_every_pixel() {
    let dir = tempfile::tempdir().unwrap();
    write_checker(dir.path(), "emit.png", false);
    let text = r#"
[camera]
eye = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 30.0

[[object]]
mesh = { kind = "plane", size = 2.0 }
material = { diffuse = [0.0, 0.0, 0.0], emission = [2.0, 1.0, 0.5], emission_texture = { file = "emit.png", min_filter = "linear-mipmap-linear" } }

[render]
width = 16
height = 16
spp = 4
max_depth = 1
"#;
    let img = trace(text, dir.path(), false);
    // Mesa's box filter averages in linear light: 0.5, stored as sRGB 188 (0.503).
    let mean = srgb_decode(188);
    let worst = img
        .pixels
        .iter()
        .map(|p| {
            [p.x / 2.0, p.y, p.z / 0.5]
                .iter()
                .map(|v| (v - mean).abs())
                .fold(0.0f32, f32::max)
        })
        .fold(0.0f32, f32::max);
    assert!(worst < 0.01, "a pixel is {worst} from the mean {mean}");
}

/// A red fence plane (a one-texel alpha checkerboard, 1024 texels across 4 units: about 17 a
/// pixel) above a green floor, seen from above, unlit. OpenGL tests the alpha of the filtered
/// fetch: every level from the first down is the mean alpha 128/255, so a cutoff of 0.3 keeps
/// the whole fence and 0.7 removes it. The path tracer, its camera rays in packets of eight,
/// and the local model (where Vulkan runs) show exactly that in every pixel.
#[test]
fn a_minified_fence_is_cut_by_its_filtered_alpha() {
    let dir = tempfile::tempdir().unwrap();
    write_checker(dir.path(), "fence.png", true);
    let text = r#"
[camera]
eye = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 30.0

[light_model]
lighting = false

[[object]]
mesh = { kind = "plane", size = 4.0 }
material = { diffuse = [0.0, 1.0, 0.0] }

[[object]]
mesh = { kind = "plane", size = 4.0 }
translate = [0.0, 1.0, 0.0]
material = { diffuse = [1.0, 0.0, 0.0], alpha_cutoff = CUTOFF, texture = { file = "fence.png", min_filter = "linear-mipmap-linear", scale = [4.0, 4.0] } }

[render]
width = 16
height = 16
spp = 8
"#;
    let local_runs = illum::raster::Renderer::new(&illum::raster::RasterOptions::default())
        .map_err(|e| {
            assert!(std::env::var_os("CI").is_none(), "CI and no Vulkan: {e}");
            eprintln!("skipping the local half: no Vulkan here ({e})");
        })
        .is_ok();
    for (cutoff, fence) in [("0.3", true), ("0.7", false)] {
        let text = text.replace("CUTOFF", cutoff);
        let scene = parse_scene(&text, &dir.path().join("s.toml")).unwrap();
        let traced = trace(&text, dir.path(), false);
        let mut images = vec![("path tracer", traced)];
        if local_runs {
            let local = illum::raster::render(&scene, &illum::raster::RasterOptions::default())
                .unwrap()
                .rendered
                .color;
            images.push(("local model", local));
        }
        let want = if fence { [1.0, 0.0] } else { [0.0, 1.0] };
        for (who, img) in images {
            for (i, p) in img.pixels.iter().enumerate() {
                assert!(
                    (p.x - want[0]).abs() < 1e-3 && (p.y - want[1]).abs() < 1e-3,
                    "{who}, cutoff {cutoff}: pixel {i} is {p:?}, expected red {} green {}",
                    want[0],
                    want[1]
                );
            }
        }
    }
}
