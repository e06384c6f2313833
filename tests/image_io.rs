//! PNG/EXR I/O against the independent OpenGL references in `tests/data/gl/` (real Mesa renders).

use std::path::Path;

use illum::image::{Encoding, PngOptions, read_png, write_png};

/// The default PNG options store values the way OpenGL's 8-bit framebuffer did: reading the
/// 16-bit float-render reference and writing it with the defaults reproduces the 8-bit render.
#[test]
fn default_png_encoding_is_opengl_framebuffer() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gl/a_brass");
    let linear = read_png(data.join("render_rgb16.png"), Encoding::Linear).unwrap();
    assert_eq!((linear.width, linear.height), (256, 256));

    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("brass8.png");
    write_png(&linear, &ours, &PngOptions::default()).unwrap();

    let ours = image::open(&ours).unwrap().into_rgb8().into_raw();
    let gl = image::open(data.join("render_rgb8.png"))
        .unwrap()
        .into_rgb8()
        .into_raw();
    assert_eq!(ours.len(), gl.len());
    // The 16-bit file rounds v to 1/65535, which could in principle move a value across a
    // rounding boundary of 1/255; on this render it does not: every value is identical.
    let differing = ours.iter().zip(&gl).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "{differing} of {} values differ", ours.len());
    // The picture is not trivially black: the brass sphere is lit.
    assert!(gl.iter().filter(|&&v| v > 100).count() > 1000);

    // An sRGB-encoded write would not match: the default really is linear.
    let srgb = PngOptions {
        encoding: Encoding::Srgb,
        ..PngOptions::default()
    };
    let srgb_path = dir.path().join("brass_srgb.png");
    write_png(&linear, &srgb_path, &srgb).unwrap();
    let srgb = image::open(&srgb_path).unwrap().into_rgb8().into_raw();
    assert!(srgb.iter().zip(&gl).filter(|(a, b)| a != b).count() > ours.len() / 10);
}

/// A real EXR from another writer (Mitsuba 3) reads with the mean Mitsuba itself recorded.
#[test]
fn reads_mitsuba_reference_exr() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cbox-area");
    let rendered = illum::image::read_exr(data.join("reference.exr")).unwrap();
    assert_eq!((rendered.color.width, rendered.color.height), (256, 256));
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data.join("reference_info.json")).unwrap())
            .unwrap();
    let n = rendered.color.pixels.len() as f64;
    for c in 0..3 {
        let mean = rendered
            .color
            .pixels
            .iter()
            .map(|p| p[c] as f64)
            .sum::<f64>()
            / n;
        let recorded = info["image_mean_rgb"][c].as_f64().unwrap();
        assert!(
            (mean - recorded).abs() < 1e-5 * recorded,
            "{c}: {mean} vs {recorded}"
        );
    }
}

/// No EXR holds NaN or ∞, in any layer, in either precision: what is beyond the format's range
/// is held at its largest finite value. Read back with the exr crate itself.
#[test]
fn exr_files_never_hold_nan_or_infinity() {
    use exr::prelude::*;
    use illum::image::{ExrOptions, ExrPrecision, Image, Layer, write_exr};

    let dir = tempfile::tempdir().unwrap();
    let mut color = Image::new(4, 1, glam::Vec4::ONE);
    color.pixels[0] = glam::Vec4::new(f32::INFINITY, 3e38, 1e5, 1.0);
    color.pixels[1] = glam::Vec4::new(-f32::INFINITY, f32::NAN, 65504.0, 1.0);
    let variance = Layer {
        name: "variance".into(),
        channels: vec!["R".into(), "G".into(), "B".into()],
        data: vec![
            f32::INFINITY,
            9e37,
            0.5,
            1.0,
            2.0,
            3.0,
            7e4,
            0.0,
            0.0,
            1.0,
            1.0,
            1.0,
        ],
    };
    for (precision, max) in [(ExrPrecision::F32, f32::MAX), (ExrPrecision::F16, 65504.0)] {
        let path = dir.path().join(format!("{precision:?}.exr"));
        let opts = ExrOptions {
            precision,
            alpha: true,
            ..ExrOptions::default()
        };
        write_exr(&color, std::slice::from_ref(&variance), &path, &opts).unwrap();
        let image = read_all_flat_layers_from_file(&path).unwrap();
        let channels = &image.layer_data[0].channel_data.list;
        assert_eq!(channels.len(), 7);
        let get = |name: &str| -> Vec<f32> {
            let c = channels.iter().find(|c| c.name == *name).unwrap();
            c.sample_data.values_as_f32().collect()
        };
        for c in channels {
            let v: Vec<f32> = c.sample_data.values_as_f32().collect();
            assert!(v.iter().all(|v| v.is_finite()), "{}: {v:?}", c.name);
        }
        assert_eq!(get("R")[..2], [max, -max]);
        assert_eq!(get("G")[1], 0.0, "NaN is written as 0");
        assert_eq!(get("variance.R")[0], max);
        if precision == ExrPrecision::F16 {
            assert_eq!(get("G")[0], 65504.0);
            assert_eq!(get("B")[0], 65504.0);
            assert_eq!(get("variance.R")[2], 65504.0);
        } else {
            assert_eq!(get("G")[0], 3e38);
            assert_eq!(get("B")[0], 1e5);
        }
    }
}
