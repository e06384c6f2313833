//! The public `illum::testing` API as a user's `cargo test` calls it, on committed references.

use std::path::Path;

use illum::image::{Encoding, read_png};
use illum::testing::{CheckOptions, Metric, check_render};

/// Mesa's 16-bit float render, stored as an 8-bit PNG, matches Mesa's own 8-bit render.
/// Threshold 1.2e-4: rounding could at most move a few values by one code (< 0.1 % of values
/// gives RMSE < sqrt(0.001) / 255 ≈ 1.2e-4); a one-code shift everywhere gives 3.9e-3.
#[test]
fn mesa_16_bit_render_matches_its_8_bit_render() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gl/a_brass");
    let render = read_png(data.join("render_rgb16.png"), Encoding::Linear).unwrap();
    let out = tempfile::tempdir().unwrap();
    let options = CheckOptions {
        update: false, // never bless the independent reference
        output_dir: Some(out.path().to_path_buf()),
        ..CheckOptions::new(Metric::Rmse, 1.2e-4)
    };
    let c = check_render(&render, data.join("render_rgb8.png"), &options).unwrap();
    assert!(c.passed, "{c}");

    // One code value brighter everywhere is caught, and the pictures land in the output dir.
    let mut brighter = render.clone();
    for p in &mut brighter.pixels {
        *p += glam::Vec4::splat(1.0 / 255.0);
    }
    let c = check_render(&brighter, data.join("render_rgb8.png"), &options).unwrap();
    assert!(!c.passed, "{c}");
    assert!(out.path().join("render_rgb8-actual.png").exists());
    assert!(out.path().join("render_rgb8-difference.png").exists());
}
