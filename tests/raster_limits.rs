//! The local renderer's limits on a real device: a target larger than the device can render is
//! refused up front with both numbers named (Vulkan itself does not check an image side), and
//! the error does not pretend Vulkan is missing.

use illum::raster::{RasterError, RasterOptions, Renderer};
use illum::scene;

#[test]
fn an_image_side_beyond_the_device_limit_names_both_numbers() {
    let mut renderer = Renderer::new(&RasterOptions::default()).expect("a Vulkan device");
    let mut scene = scene::default_scene();
    // Past scene validation (which caps sides at 16384): what a library user can still pass.
    let side = 1 << 20;
    (scene.settings.width, scene.settings.height) = (side, 1);
    let gpu = renderer.upload(&scene).expect("upload");
    let e = renderer.render(&gpu).expect_err("too wide for any device");
    let RasterError::ImageTooLarge { width, max, .. } = &e else {
        panic!("expected ImageTooLarge, got {e}");
    };
    assert_eq!(*width, side);
    assert!(*max < side, "{max}");
    let text = e.to_string();
    assert!(text.contains(&format!("{side}x1")), "{text}");
    assert!(text.contains(&max.to_string()), "{text}");
    assert!(!e.is_unavailable());
    // The renderer is still usable at a size the device allows.
    (scene.settings.width, scene.settings.height) = (8, 8);
    let gpu = renderer.upload(&scene).expect("upload");
    let image = renderer.render(&gpu).expect("an 8x8 render").rendered.color;
    assert_eq!((image.width, image.height), (8, 8));
}
