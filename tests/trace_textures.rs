//! Diffuse textures in the path tracer, against answers that need no renderer: a constant
//! texture is the untextured material with its colour multiplied in (the same image, bit for
//! bit), and a one-texel checkerboard seen strongly minified shows its mean in every pixel,
//! because the ray cone picks the mip level (without it each pixel would show a few random
//! texels: black, white or between).

use illum::scene::parse_scene;
use illum::scene::texture::srgb_decode;
use illum::trace::{TraceOptions, render};

fn trace(text: &str, dir: &std::path::Path) -> illum::image::Image {
    let scene = parse_scene(text, &dir.join("s.toml")).unwrap();
    let opts = TraceOptions {
        lanes: false,
        threads: Some(2),
        progress: false,
        ..TraceOptions::from_scene(&scene)
    };
    render(&scene, &opts).unwrap().rendered.color
}

const SCENE: &str = r#"
[camera]
eye = [0.0, 2.0, 4.0]
target = [0.0, 0.3, 0.0]
fovy = 40.0

[[light]]
position = [1.0, 3.0, 2.0, 1.0]
diffuse = [3.0, 3.0, 3.0]

[[object]]
mesh = { kind = "plane", size = 4.0 }
material = { MATERIAL }

[[object]]
mesh = { kind = "cube", size = 0.8 }
translate = [0.0, 0.4, 0.0]
material = { MATERIAL }

[render]
width = 24
height = 24
spp = 4
max_depth = 3
"#;

#[test]
fn a_constant_texture_is_the_material_times_its_colour() {
    let dir = tempfile::tempdir().unwrap();
    let texel = [200u8, 150, 100];
    image::RgbImage::from_pixel(8, 8, image::Rgb(texel))
        .save(dir.path().join("c.png"))
        .unwrap();
    let kd = [0.9f32, 0.8, 0.7];
    let textured = SCENE.replace(
        "MATERIAL",
        "diffuse = [0.9, 0.8, 0.7], texture = { file = \"c.png\", min_filter = \"linear-mipmap-linear\" }",
    );
    let product: Vec<String> = (0..3)
        .map(|k| format!("{:?}", kd[k] * srgb_decode(texel[k])))
        .collect();
    let plain = SCENE.replace("MATERIAL", &format!("diffuse = [{}]", product.join(", ")));
    let a = trace(&textured, dir.path());
    let b = trace(&plain, dir.path());
    assert!(a.pixels.iter().any(|p| p.x > 0.05), "the scene is lit");
    assert_eq!(a.pixels, b.pixels);
}

#[test]
fn a_minified_checkerboard_shows_its_mean_in_every_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let n = 256;
    image::RgbImage::from_fn(n, n, |x, y| {
        image::Rgb(if (x + y) % 2 == 0 { [255; 3] } else { [0; 3] })
    })
    .save(dir.path().join("checker.png"))
    .unwrap();
    let text = r#"
[camera]
eye = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 30.0

[light_model]
lighting = false

[[object]]
mesh = { kind = "plane", size = 2.0 }
material = { diffuse = [1.0, 1.0, 1.0], texture = { file = "checker.png", min_filter = "linear-mipmap-linear" } }

[render]
width = 16
height = 16
spp = 4
"#;
    let img = trace(text, dir.path());
    // Mesa's box filter averages in linear light: 0.5, stored as sRGB 188 (0.503).
    let mean = srgb_decode(188);
    let worst = img
        .pixels
        .iter()
        .map(|p| (p.x - mean).abs().max((p.y - mean).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst < 0.01, "a pixel is {worst} from the mean {mean}");
}
