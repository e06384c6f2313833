//! A frame left on the GPU for the viewer's presenter (`Renderer::draw_on_gpu`): nothing is
//! read back until asked for; `copy_back` then gives exactly the image `draw` reads back, a
//! rectangle read alone (`read_region`, the viewer's legend band) equals that rectangle of
//! it, and a renderer made with other options on the same device (`with_options`, the
//! viewer's HDR toggle) renders as a fresh renderer does.

mod common;

use illum::image::Image;
use illum::raster::{ColorFormat, RasterOptions, Region};
use illum::scene::{Camera, Shading};

fn region(image: &Image, x: u32, y: u32, w: u32, h: u32) -> Image {
    let mut out = Image::new(w, h, glam::Vec4::ZERO);
    for j in 0..h {
        for i in 0..w {
            out.set(i, j, image.get(x + i, y + j));
        }
    }
    out
}

#[test]
fn a_frame_on_the_gpu_reads_back_as_a_drawn_one() {
    // The viewer's default: 16-bit UNORM colour, clamped.
    let opts = RasterOptions {
        validation: true,
        ..RasterOptions::default()
    };
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let scene = common::lit_sphere(48, Shading::Phong);
    let gpu = r.upload(&scene).expect("upload");
    let drawn = r.render(&gpu).expect("render").rendered.color;

    r.draw_on_gpu(&gpu).expect("draw on the GPU");
    let err = r.read_back(&gpu).expect_err("nothing was copied back");
    assert!(err.to_string().contains("copy_back"), "{err}");
    // A rectangle inside, one clipped at the bottom-right corner, and one past it.
    let (w, h) = (drawn.width, drawn.height);
    let band = r.read_region(3, 0, 20, 9).expect("region");
    assert!(band == region(&drawn, 3, 0, 20, 9), "the band differs");
    let corner = r.read_region(w - 5, h - 4, 40, 40).expect("region");
    assert_eq!((corner.width, corner.height), (5, 4));
    assert!(
        corner == region(&drawn, w - 5, h - 4, 5, 4),
        "the corner differs"
    );
    let outside = r.read_region(w + 1, 0, 4, 4).expect("region");
    assert_eq!((outside.width, outside.height), (0, 0));
    // The region overwrote the buffer's start: a read back still needs the whole copy.
    assert!(r.read_back(&gpu).is_err());
    r.copy_back().expect("copy back");
    let copied = r.read_back(&gpu).expect("read back").color;
    assert!(
        copied == drawn,
        "copy_back after draw_on_gpu differs from draw"
    );
    assert_ne!(
        drawn.get(w / 2, h / 2),
        drawn.get(0, 0),
        "the sphere is not in the picture"
    );
}

/// The viewer's frame (`Renderer::submit_on_gpu`): drawn and the band copied in one
/// submission that the CPU does not wait for until `finish`, which returns the band as
/// `read_region` reads it; the frame stays on the GPU for the presenter and for `copy_back`.
#[test]
fn a_frame_submitted_in_flight_gives_its_band_and_stays_on_the_gpu() {
    let opts = RasterOptions {
        validation: true,
        ..RasterOptions::default()
    };
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let scene = common::lit_sphere(48, Shading::Phong);
    let gpu = r.upload(&scene).expect("upload");
    let drawn = r.render(&gpu).expect("render").rendered.color;
    let (w, h) = (drawn.width, drawn.height);
    // A second scene with another camera, so that a band of the first frame cannot pass.
    let mut turned = scene.clone();
    if let Camera::LookAt { eye, .. } = &mut turned.camera {
        *eye = glam::Vec3::new(2.0, 1.0, 2.0);
    }
    let gpu2 = r.upload(&turned).expect("upload");
    let other = r.render(&gpu2).expect("render").rendered.color;
    assert!(other != drawn, "the turned camera shows the same image");

    let band = Region {
        x: w / 4,
        y: h / 3,
        width: w / 2,
        height: 7,
    };
    let in_flight = r.submit_on_gpu(&gpu, Some(band)).expect("submit");
    let got = in_flight.finish().expect("finish").expect("a band");
    assert!(
        got == region(&drawn, w / 4, h / 3, w / 2, 7),
        "the band differs from the drawn frame's"
    );
    // Clipped at the corner; none asked for; none left inside the frame.
    let corner = Region {
        x: w - 3,
        y: h - 2,
        width: 50,
        height: 50,
    };
    let got = r
        .submit_on_gpu(&gpu2, Some(corner))
        .unwrap()
        .finish()
        .unwrap();
    assert!(
        got == Some(region(&other, w - 3, h - 2, 3, 2)),
        "the corner differs"
    );
    assert!(
        r.submit_on_gpu(&gpu, None)
            .unwrap()
            .finish()
            .unwrap()
            .is_none()
    );
    let past = Region { x: w, ..corner };
    assert!(
        r.submit_on_gpu(&gpu, Some(past))
            .unwrap()
            .finish()
            .unwrap()
            .is_none()
    );
    // Dropped without finish: the drop waits, and the frame is whole on the GPU.
    drop(r.submit_on_gpu(&gpu2, Some(band)).expect("submit"));
    assert!(r.read_back(&gpu2).is_err(), "the band is not the frame");
    r.copy_back().expect("copy back");
    assert!(r.read_back(&gpu2).expect("read back").color == other);
}

#[test]
fn a_renderer_with_other_options_on_the_same_device_renders_as_a_fresh_one() {
    let clamped = RasterOptions {
        validation: true,
        ..RasterOptions::default()
    };
    let Some(r) = common::renderer(&clamped) else {
        return;
    };
    let hdr = RasterOptions {
        clamp: false,
        ..clamped.clone()
    };
    let mut sibling = r
        .with_options(&hdr)
        .expect("HDR renderer on the same device");
    assert_eq!(sibling.options().color_format, ColorFormat::Rgba32F);
    let mut scene = common::lit_sphere(32, Shading::Gouraud);
    // Bright enough that clamping shows.
    for l in &mut scene.lights {
        l.diffuse *= 4.0;
    }
    let gpu = sibling.upload(&scene).expect("upload");
    let image = sibling.render(&gpu).expect("render").rendered.color;
    let reference = illum::raster::render(&scene, &hdr)
        .expect("render")
        .rendered
        .color;
    assert!(image == reference, "the sibling renderer's image differs");
    assert!(
        image.pixels.iter().any(|p| p.x > 1.0),
        "nothing above 1: the HDR options were not used"
    );
    assert!(
        r.with_options(&RasterOptions { msaa: 3, ..clamped })
            .is_err()
    );
}
