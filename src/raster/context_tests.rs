//! Device choice and the validation messenger.

use super::*;

/// The messenger really records validation errors: an invalid fence flag must show up.
#[test]
fn validation_messages_are_recorded() {
    let ctx = match Context::new(None, true, None) {
        Ok(c) => c,
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI without Vulkan: {e}"),
        Err(e) => {
            eprintln!("skipping: no Vulkan here ({e})");
            return;
        }
    };
    if !ctx.validating() {
        assert!(
            std::env::var_os("CI").is_none() && !validation_layer_installed(),
            "the validation layer is installed but not active"
        );
        eprintln!("skipping: no validation layer here");
        return;
    }
    assert!(
        ctx.take_messages().is_empty(),
        "a clean context reports nothing"
    );
    let bogus = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::from_raw(0x100));
    // SAFETY: drivers ignore unknown flag bits; the layer reports them.
    unsafe {
        if let Ok(f) = ctx.device.create_fence(&bogus, None) {
            ctx.device.destroy_fence(f, None);
        }
    }
    let messages = ctx.take_messages();
    assert!(
        messages.iter().any(|m| m.contains("VkFenceCreateInfo")),
        "{messages:?}"
    );
}

#[test]
fn device_choice_prefers_gpus_and_reports_what_exists() {
    let cand = |index: usize, name: &str, t: vk::PhysicalDeviceType| Candidate {
        physical: vk::PhysicalDevice::null(),
        rank: kind_rank(t),
        queue_family: Some(0),
        info: DeviceInfo {
            index,
            name: name.into(),
            kind: kind_name(t).into(),
            api_version: "1.3.0".into(),
            usable: true,
        },
    };
    let all = || {
        vec![
            cand(0, "llvmpipe", vk::PhysicalDeviceType::CPU),
            cand(1, "Big GPU", vk::PhysicalDeviceType::DISCRETE_GPU),
        ]
    };
    assert_eq!(choose(all(), None).unwrap().info.name, "Big GPU");
    assert_eq!(choose(all(), Some("0")).unwrap().info.name, "llvmpipe");
    assert_eq!(choose(all(), Some("LLVM")).unwrap().info.name, "llvmpipe");
    match choose(all(), Some("radeon")) {
        Err(RasterError::DeviceNotFound { available, .. }) => {
            assert_eq!(available, "[0] llvmpipe, [1] Big GPU")
        }
        _ => panic!("expected DeviceNotFound"),
    }
    assert!(matches!(choose(vec![], None), Err(RasterError::NoDevice)));
    let mut old = all();
    old[1].info.usable = false;
    old[1].info.api_version = "1.0.0".into();
    assert!(matches!(
        choose(old, Some("1")),
        Err(RasterError::TooOld { .. })
    ));
}

/// Contexts with the validation layer on, made on many threads at once, are never alive on
/// two threads at the same time (the layer's map has no lock: see `lifetimes`), while one
/// thread may hold two.
#[test]
fn validated_contexts_never_overlap_across_threads() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let layer = match Context::new(None, true, None) {
        Ok(c) => c.validating(),
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI without Vulkan: {e}"),
        Err(_) => false,
    };
    if !layer {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI without the validation layer"
        );
        eprintln!("skipping: no validation layer here");
        return;
    }
    let (alive, most) = (AtomicUsize::new(0), AtomicUsize::new(0));
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..2 {
                    let ctx = Context::new(None, true, None).expect("context");
                    let now = alive.fetch_add(1, Ordering::SeqCst) + 1;
                    most.fetch_max(now, Ordering::SeqCst);
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    alive.fetch_sub(1, Ordering::SeqCst);
                    drop(ctx);
                }
            });
        }
    });
    assert_eq!(most.load(Ordering::SeqCst), 1);
    let first = Context::new(None, true, None).expect("first");
    let second = Context::new(None, true, None).expect("a second on the same thread");
    assert!(first.validating() && second.validating());
}
