//! The viewer tracer's tests: stages, restarts, the BVH kept, the previews (their size, threads
//! and hold) and that each image is a fresh render's.

use super::*;

#[test]
fn stages_grow_by_four_and_end_at_the_target() {
    assert_eq!(stages(64), vec![1, 4, 16, 64]);
    assert_eq!(stages(100), vec![1, 4, 16, 64, 100]);
    assert_eq!(stages(1), vec![1]);
    assert_eq!(stages(0), vec![1]);
}

#[test]
fn a_restart_cancels_and_the_newest_scene_is_traced() {
    let mut scene = crate::scene::default_scene();
    scene.settings.width = 16;
    scene.settings.height = 16;
    scene.settings.samples_per_pixel = 4;
    let wakes = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let counter = wakes.clone();
    let mut tracer = Tracer::new(Some(1), move || {
        counter.fetch_add(1, Ordering::Relaxed);
    });
    tracer.restart(&scene, 1, false);
    tracer.restart(&scene, 2, false);
    let deadline = Instant::now() + Duration::from_secs(60);
    let (mut last, mut arrivals) = (None, 0);
    while Instant::now() < deadline {
        if let Some(r) = tracer.poll() {
            arrivals += 1;
            let image = r.expect("the default scene traces");
            let done = image.full_resolution && image.spp == 4;
            last = Some(image);
            if done && last.as_ref().unwrap().generation == 2 {
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let last = last.expect("an image arrived");
    assert_eq!(
        (last.generation, last.spp, last.full_resolution),
        (2, 4, true)
    );
    assert_eq!(last.rendered.color.width, 16);
    // Every image sent woke the window (a poll sees one or more of them).
    assert!(
        wakes.load(Ordering::Relaxed) >= arrivals,
        "{arrivals} arrivals"
    );
}

/// Waits for the full-resolution image of `generation` at `spp`.
fn image_of(tracer: &Tracer, generation: u64, spp: u32) -> GlobalImage {
    let deadline = Instant::now() + Duration::from_secs(60);
    while Instant::now() < deadline {
        if let Some(r) = tracer.poll() {
            let image = r.expect("the scene traces");
            if image.generation == generation && image.full_resolution && image.spp == spp {
                return image;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    panic!("no {spp} spp image of generation {generation}");
}

/// The stages and a camera, light or material change trace over the BVH built for the
/// first scene; a moved object builds a new one.
#[test]
fn the_bvh_is_built_once_until_an_object_moves() {
    let mut scene = crate::scene::default_scene();
    scene.settings.width = 16;
    scene.settings.height = 16;
    scene.settings.samples_per_pixel = 4;
    let mut tracer = Tracer::new(Some(1), || {});
    tracer.restart(&scene, 1, false);
    // The preview and two full-resolution stages, one build.
    assert_eq!(image_of(&tracer, 1, 4).bvh_builds, 1);
    let mut edited = scene.clone();
    edited.camera = crate::view::camera::orbit(&scene.camera, 30.0, 10.0);
    edited.objects[0].material.front.shininess = 200.0;
    edited.lights[0].diffuse *= 0.5;
    tracer.restart(&edited, 2, false);
    assert_eq!(image_of(&tracer, 2, 4).bvh_builds, 1);
    edited.objects[0].transform *= glam::Mat4::from_translation(glam::Vec3::Y);
    tracer.restart(&edited, 3, false);
    assert_eq!(image_of(&tracer, 3, 4).bvh_builds, 2);
}

/// Every image of `generation` in the order sent, up to its full-resolution one at `spp`.
fn images_of(tracer: &Tracer, generation: u64, spp: u32) -> Vec<GlobalImage> {
    let mut images = vec![];
    loop {
        let image = tracer
            .results
            .recv_timeout(Duration::from_secs(60))
            .expect("an image within a minute")
            .expect("the scene traces");
        if image.generation != generation {
            continue;
        }
        let last = image.full_resolution && image.spp == spp;
        images.push(image);
        if last {
            return images;
        }
    }
}

fn bits(r: &Rendered) -> Vec<u32> {
    let mut out: Vec<u32> = r
        .color
        .pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect();
    for layer in &r.layers {
        out.extend(layer.data.iter().map(|x| x.to_bits()));
    }
    out
}

/// A fresh `trace::render` of `scene` at 1/`reduction` of its size, as the tracer's stages
/// render it.
fn fresh(scene: &Scene, reduction: u32, spp: u32) -> Rendered {
    let scene = reduced(scene, reduction);
    let opts = TraceOptions {
        spp,
        threads: Some(1),
        layers: true,
        ..TraceOptions::from_scene(&scene)
    };
    trace::render(&scene, &opts).unwrap().rendered
}

/// The quarter-resolution preview alone while it fits the budget; once one took longer,
/// an eighth-resolution preview comes first, and each image is the one a fresh render of
/// its size makes, bit for bit.
#[test]
fn an_eighth_resolution_preview_comes_first_once_a_quarter_is_too_slow() {
    let mut scene = crate::scene::default_scene();
    scene.settings.width = 64;
    scene.settings.height = 40;
    scene.settings.samples_per_pixel = 1;
    let mut tracer = Tracer::new(Some(1), || {});
    tracer.preview_budget = Duration::from_secs(3600);
    tracer.restart(&scene, 1, false);
    let first: Vec<u32> = images_of(&tracer, 1, 1)
        .iter()
        .map(|i| i.reduction)
        .collect();
    assert_eq!(
        first,
        [4, 1],
        "no pace yet, or a quarter that fits: no eighth"
    );
    tracer.preview_budget = Duration::ZERO;
    tracer.restart(&scene, 2, false);
    let images = images_of(&tracer, 2, 1);
    let reductions: Vec<u32> = images.iter().map(|i| i.reduction).collect();
    assert_eq!(reductions, [8, 4, 1]);
    assert_eq!(images[0].rendered.color.width, 8);
    assert_eq!(images[0].rendered.color.height, 5);
    for image in &images {
        assert!(
            bits(&image.rendered) == bits(&fresh(&scene, image.reduction, 1)),
            "the 1/{} image differs from a fresh render",
            image.reduction
        );
    }
}

/// Without a thread count asked for, the previews take every core while the window is
/// idle and leave it one otherwise; the full-resolution stages always leave it one.
#[test]
fn previews_take_every_core_only_while_the_window_is_idle() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut scene = crate::scene::default_scene();
    scene.settings.width = 16;
    scene.settings.height = 16;
    scene.settings.samples_per_pixel = 1;
    let mut tracer = Tracer::new(None, || {});
    tracer.preview_budget = Duration::from_secs(3600);
    tracer.restart(&scene, 1, true);
    let threads: Vec<usize> = images_of(&tracer, 1, 1).iter().map(|i| i.threads).collect();
    let rest = cores.saturating_sub(1).max(1);
    assert_eq!(threads, [cores, rest]);
    tracer.restart(&scene, 2, false);
    let threads: Vec<usize> = images_of(&tracer, 2, 1).iter().map(|i| i.threads).collect();
    assert_eq!(threads, [rest, rest]);
    // A count asked for is kept for every stage.
    let mut tracer = Tracer::new(Some(1), || {});
    tracer.restart(&scene, 1, true);
    let threads: Vec<usize> = images_of(&tracer, 1, 1).iter().map(|i| i.threads).collect();
    assert_eq!(threads, [1, 1]);
}

#[test]
fn the_pace_of_an_eighth_counts_four_times_for_a_quarter() {
    let budget = Duration::from_millis(50);
    let mut pace = PreviewPace::default();
    assert_eq!(pace.reductions(budget), [4]);
    pace.record(4, Duration::from_millis(49));
    assert_eq!(pace.reductions(budget), [4]);
    pace.record(4, Duration::from_millis(51));
    assert_eq!(pace.reductions(budget), [8, 4]);
    // A slow one is remembered for the next few.
    for _ in 1..PACE_MEMORY {
        pace.record(8, Duration::from_millis(12));
        assert_eq!(pace.reductions(budget), [8, 4]);
    }
    pace.record(8, Duration::from_millis(12));
    assert_eq!(pace.reductions(budget), [4]);
    pace.record(8, Duration::from_millis(13));
    assert_eq!(pace.reductions(budget), [8, 4]);
}

#[test]
fn only_the_global_view_waits_for_a_preview_and_not_long() {
    let now = Instant::now();
    assert_eq!(
        preview_hold(true, true, Some(now)),
        Some(now + PREVIEW_HOLD)
    );
    assert_eq!(
        preview_hold(false, true, Some(now)),
        None,
        "a local image to show"
    );
    assert_eq!(
        preview_hold(true, false, Some(now)),
        None,
        "the image is here"
    );
    assert_eq!(preview_hold(true, true, None), None, "no restart");
    let long_ago = now - PREVIEW_HOLD - Duration::from_millis(1);
    assert_eq!(
        preview_hold(true, true, Some(long_ago)),
        None,
        "waited enough"
    );
}
