//! Round trips and error cases of the EXR reader and writer.

use super::*;

fn test_image(width: u32, height: u32) -> Image {
    let mut img = Image::new(width, height, Vec4::ZERO);
    for y in 0..height {
        for x in 0..width {
            let v = Vec4::new(
                x as f32 * 0.37,
                y as f32 * 1.5 + 0.001,
                1e-5 * x as f32,
                0.5,
            );
            img.set(x, y, v);
        }
    }
    img
}

fn layers(pixels: usize) -> Vec<Layer> {
    let normal = (0..pixels * 3).map(|i| (i as f32 * 0.1).sin()).collect();
    let depth = (0..pixels).map(|i| 1.0 + i as f32 * 0.25).collect();
    let variance = (0..pixels * 3).map(|i| 1e-3 * i as f32).collect();
    vec![
        Layer {
            name: "Z".into(),
            channels: vec!["Z".into()],
            data: depth,
        },
        Layer {
            name: "normal".into(),
            channels: vec!["X".into(), "Y".into(), "Z".into()],
            data: normal,
        },
        Layer {
            name: "variance".into(),
            channels: vec!["R".into(), "G".into(), "B".into()],
            data: variance,
        },
    ]
}

#[test]
fn float32_round_trip_with_layers_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.exr");
    let img = test_image(7, 5);
    let layers = layers(35);
    let opts = ExrOptions {
        precision: ExrPrecision::F32,
        alpha: true,
        ..ExrOptions::default()
    };
    write_exr(&img, &layers, &path, &opts).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!(back.color, img);
    // Read back in name order: Z, normal, variance.
    assert_eq!(back.layers, layers);
}

#[test]
fn half_round_trip_is_within_half_precision_and_rgb_drops_alpha() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("h.exr");
    let img = test_image(6, 4);
    let opts = ExrOptions {
        precision: ExrPrecision::F16,
        alpha: false,
        ..ExrOptions::default()
    };
    write_exr(&img, &layers(24), &path, &opts).unwrap();
    let back = read_exr(&path).unwrap();
    for (a, b) in img.pixels.iter().zip(&back.color.pixels) {
        for c in 0..3 {
            // half: 10 mantissa bits, relative error ≤ 2^-11 for normal numbers;
            // 1e-5 is subnormal in half (step 2^-24 ≈ 6e-8).
            let tol = (a[c].abs() * 2f32.powi(-11)).max(6e-8);
            assert!((a[c] - b[c]).abs() <= tol, "{} vs {}", a[c], b[c]);
        }
        assert_eq!(b.w, 1.0, "alpha not stored reads as 1");
    }
    assert_ne!(back.color, img, "half really is lossy here");
    let names: Vec<_> = back.layers.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["Z", "normal", "variance"]);
    let depth = &back.layers[0].data;
    assert_eq!(depth[3], 1.75, "small multiples of 1/4 are exact in half");
}

#[test]
fn layer_mistakes_are_errors_naming_the_layer_and_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.exr");
    let img = test_image(4, 4);
    let mut short = layers(16);
    short[1].data.pop();
    let msg = write_exr(&img, &short, &path, &ExrOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.exr") && msg.contains("`normal`") && msg.contains("47"),
        "{msg}"
    );

    let mut twice = layers(16);
    twice.push(twice[1].clone());
    let msg = write_exr(&img, &twice, &path, &ExrOptions::default())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("normal.X") && msg.contains("twice"), "{msg}");

    let dotted = vec![Layer {
        name: "albedo".into(),
        channels: vec!["R.x".into()],
        data: vec![0.0; 16],
    }];
    assert!(write_exr(&img, &dotted, &path, &ExrOptions::default()).is_err());
    let mut absurd = img.clone();
    absurd.height = u32::MAX;
    assert!(matches!(
        write_exr(&absurd, &[], &path, &ExrOptions::default()),
        Err(ImageError::PixelCount { .. })
    ));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn reads_grey_and_multipart_files_from_other_writers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("parts.exr");
    let size = (2, 2);
    let part = |name: Option<&str>, channels: Vec<(&str, Vec<f32>)>| {
        let list = channels
            .into_iter()
            .map(|(c, v)| x::AnyChannel::new(c, x::FlatSamples::F32(v)))
            .collect::<Vec<_>>();
        let attributes = match name {
            Some(n) => x::LayerAttributes::named(n),
            None => x::LayerAttributes::default(),
        };
        x::Layer::new(
            size,
            attributes,
            x::Encoding::UNCOMPRESSED,
            x::AnyChannels::sort(list.into()),
        )
    };
    let grey = part(Some("main"), vec![("Y", vec![0.1, 0.2, 0.3, 0.4])]);
    let depth = part(Some("depth"), vec![("Z", vec![5.0, 6.0, 7.0, 8.0])]);
    x::Image::from_layers(x::ImageAttributes::with_size(size), vec![grey, depth])
        .write()
        .to_file(&path)
        .unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!(back.color.get(1, 1), Vec4::new(0.4, 0.4, 0.4, 1.0));
    assert_eq!(back.layers[0].name, "depth");
    assert_eq!(back.layers[0].channels, ["Z"]);
    assert_eq!(back.layers[0].data, [5.0, 6.0, 7.0, 8.0]);

    let path = dir.path().join("no_colour.exr");
    let only_depth = part(None, vec![("Z", vec![5.0, 6.0, 7.0, 8.0])]);
    x::Image::from_layer(only_depth)
        .write()
        .to_file(&path)
        .unwrap();
    let err = read_exr(&path).unwrap_err().to_string();
    assert!(err.contains("missing channel `R`"), "{err}");

    let path = dir.path().join("grey.exr");
    let grey = part(None, vec![("Y", vec![0.1, 0.2, 0.3, 0.4])]);
    x::Image::from_layer(grey).write().to_file(&path).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!(back.color.get(1, 0), Vec4::new(0.2, 0.2, 0.2, 1.0));
    assert_eq!(back.color.get(0, 1), Vec4::new(0.3, 0.3, 0.3, 1.0));
}

#[test]
fn multipart_layer_names_become_channel_prefixes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mp.exr");
    let size = (1, 2);
    let part = |name: &str, channels: &[&str]| {
        let list = channels
            .iter()
            .map(|c| x::AnyChannel::new(*c, x::FlatSamples::F32(vec![1.0, 2.0])))
            .collect::<Vec<_>>();
        x::Layer::new(
            size,
            x::LayerAttributes::named(name),
            x::Encoding::UNCOMPRESSED,
            x::AnyChannels::sort(list.into()),
        )
    };
    let colour = x::Layer::new(
        size,
        x::LayerAttributes::named("rgba"),
        x::Encoding::UNCOMPRESSED,
        x::AnyChannels::sort(
            ["R", "G", "B"]
                .iter()
                .map(|c| x::AnyChannel::new(*c, x::FlatSamples::F32(vec![0.5, 0.25])))
                .collect::<Vec<_>>()
                .into(),
        ),
    );
    let albedo = part("albedo", &["B", "G", "R"]);
    x::Image::from_layers(x::ImageAttributes::with_size(size), vec![colour, albedo])
        .write()
        .to_file(&path)
        .unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!(back.color.get(0, 1), Vec4::new(0.25, 0.25, 0.25, 1.0));
    assert_eq!(back.layers.len(), 1);
    assert_eq!(back.layers[0].name, "albedo");
    assert_eq!(back.layers[0].channels, ["R", "G", "B"]);
    assert_eq!(back.layers[0].data, [1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
}

#[test]
fn garbage_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("junk.exr");
    std::fs::write(&path, b"definitely not openexr").unwrap();
    let msg = read_exr(&path).unwrap_err().to_string();
    assert!(
        msg.contains("junk.exr") && msg.contains("EXR decoding"),
        "{msg}"
    );
}

/// Values beyond a format's range are held at its largest finite value with their sign and NaN
/// becomes 0; each is counted once (the counts make the one warning).
#[test]
fn out_of_range_values_are_held_and_counted() {
    let mut held = Held::default();
    let values = vec![
        1.0,
        f32::INFINITY,
        -f32::INFINITY,
        f32::NAN,
        3e38,
        7e4,
        -1e5,
    ];
    let x::FlatSamples::F32(f) = held.samples(values.clone(), ExrPrecision::F32) else {
        panic!("not f32");
    };
    assert_eq!(f, [1.0, f32::MAX, -f32::MAX, 0.0, 3e38, 7e4, -1e5]);
    assert_eq!(held, Held { beyond: 2, nan: 1 });
    let mut held = Held::default();
    let x::FlatSamples::F16(h) = held.samples(values, ExrPrecision::F16) else {
        panic!("not f16");
    };
    let h: Vec<f32> = h.iter().map(|v| v.to_f32()).collect();
    assert_eq!(h, [1.0, 65504.0, -65504.0, 0.0, 65504.0, 65504.0, -65504.0]);
    assert_eq!(held, Held { beyond: 5, nan: 1 });
}

/// Every metadata field comes back as written, UTF-8 and shell quoting included.
#[test]
fn metadata_round_trips_through_the_header() {
    use crate::image::{
        CameraMatrices, ExrMetadata, SppRange, command_line, read_exr_matrices, read_exr_metadata,
    };
    use glam::{Mat4, Vec3};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.exr");
    let date = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_797_500_000);
    let view = glam::camera::rh::view::look_at_mat4(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y);
    let projection = glam::camera::rh::proj::opengl::perspective(0.8, 1.5, 0.1, 50.0);
    let metadata = ExrMetadata {
        software: Some("illum 9.9.9".into()),
        command_line: Some(command_line(
            ["illum", "render", "my scene.toml", "--set", "it's=1"].map(String::from),
        )),
        scene: Some("café".into()),
        renderer: Some("global".into()),
        seed: Some(u64::MAX),
        spp: Some(SppRange {
            min: 3,
            mean: 5.5,
            max: 8,
        }),
        render_seconds: Some(1.25),
        date: Some(date),
        camera: Some(CameraMatrices { view, projection }),
    };
    let opts = ExrOptions {
        metadata: metadata.clone(),
        ..ExrOptions::default()
    };
    write_exr(&test_image(3, 2), &[], &path, &opts).unwrap();
    let back = read_exr_metadata(&path).unwrap();
    // A shell splits the line back into the arguments.
    let words = shlex::split(back.command_line.as_deref().unwrap()).unwrap();
    assert_eq!(
        words,
        ["illum", "render", "my scene.toml", "--set", "it's=1"]
    );
    assert_eq!(
        back,
        ExrMetadata {
            camera: None,
            ..metadata
        }
    );
    let (to_camera, to_ndc) = read_exr_matrices(&path).unwrap();
    let flip = Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0));
    assert_eq!(to_camera, Some(flip * view));
    assert!(to_ndc.is_some());
    // Without metadata the header has none of it.
    let plain = dir.path().join("plain.exr");
    write_exr(&test_image(3, 2), &[], &plain, &ExrOptions::default()).unwrap();
    assert_eq!(read_exr_metadata(&plain).unwrap(), ExrMetadata::default());
}
