//! Whether the path tracer cuts the holes the local model cuts (the tracer's rule in
//! src/trace/cutout.rs, the local model's alpha test and culled sides in src/raster/cutout.rs):
//! away from the holes' edges, a pixel the local model keeps is one whose camera rays all hit
//! in the path tracer, and a pixel it cuts is one they all miss.

use illum::image::Image;
use illum::scene::Scene;

/// How the interior pixels of a comparison went.
#[derive(Debug, Default)]
pub struct Agreement {
    pub interior: usize,
    /// Pixels the local model keeps that no tracer ray hits, or cuts that every ray hits: a
    /// hole in one renderer only.
    pub opposite: usize,
    /// Pixels that some but not all of the tracer's rays disagree on: sub-pixel geometry (a
    /// surface seen edge-on, thinner than a pixel) that the rasteriser's one sample per pixel
    /// misses.
    pub partial: usize,
}

/// Traces `scene` (case `name`, whose background alpha must be 0, as it was when `local` was
/// rendered) and compares its interior pixels with `local`. Alpha is the tracer's share of
/// hits and the local model's fragment alpha (0 where nothing was drawn). A pixel is interior
/// when the local model keeps or cuts every pixel within `radius` of it: the tracer's samples
/// spread over the pixel, and where holes have sharp corners (a triangle's 45° tip) a corner
/// can reach into a pixel without covering the centre of any of its eight neighbours.
pub fn compare(name: &str, scene: &Scene, local: &Image, radius: i64) -> Agreement {
    assert_eq!(scene.settings.background.w, 0.0, "{name}");
    let opts = illum::trace::TraceOptions {
        spp: 8,
        max_depth: 1,
        threads: Some(2),
        ..illum::trace::TraceOptions::from_scene(scene)
    };
    let traced = illum::trace::render(scene, &opts)
        .expect("trace")
        .rendered
        .color;
    let (w, h) = (local.width as i64, local.height as i64);
    let kept = |x: i64, y: i64| local.pixels[(y * w + x) as usize].w > 0.0;
    let mut out = Agreement::default();
    let r = radius;
    for y in r..h - r {
        for x in r..w - r {
            let k = kept(x, y);
            let uniform = (-r..=r).all(|dy| (-r..=r).all(|dx| kept(x + dx, y + dy) == k));
            if !uniform {
                continue;
            }
            out.interior += 1;
            let a = traced.pixels[(y * w + x) as usize].w;
            let opposite = if k { a == 0.0 } else { a == 1.0 };
            if opposite {
                out.opposite += 1;
            } else if (k && a < 1.0) || (!k && a > 0.0) {
                out.partial += 1;
            } else {
                continue;
            }
            eprintln!("{name}: pixel ({x}, {y}) kept {k}, traced alpha {a}");
        }
    }
    eprintln!("{name}: {out:?}");
    out
}

/// [`compare`] over at least an eighth of the image, required to find no opposite pixel and
/// at most `partial` partial ones.
pub fn assert_same_holes(name: &str, scene: &Scene, local: &Image, radius: i64, partial: usize) {
    let a = compare(name, scene, local, radius);
    assert!(
        a.interior > local.pixels.len() / 8,
        "{name}: {} interior pixels",
        a.interior
    );
    assert!(a.opposite == 0 && a.partial <= partial, "{name}: {a:?}");
}
