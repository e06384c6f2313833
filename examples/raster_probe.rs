//! Frame-time probe for the Vulkan renderer on a shared machine (Linux): prints the fastest
//! wall time and the fastest process CPU time (all threads, lavapipe's included, from
//! `/proc/self/task/*/schedstat`) per 1920x1080 frame of the benchmark's sphere. CPU time
//! varies much less than wall time when other processes compete for the cores.
//!
//! `cargo run --example raster_probe -- TRIANGLES LIGHTS gouraud|phong|unlit
//! auto|rgba32f|rgba16|rgba8 [FRAMES]`; `NO_CULL_CLUSTERS=1` turns `cull_clusters` off,
//! `COMPUTE_LIGHTING=1|0` forces Gouraud's compute lighting pass on or off.
#[path = "../tests/common/mod.rs"]
mod common;

use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use illum::raster::{RasterOptions, Renderer};
use illum::scene::{Light, Shading};

use anyhow::{Context, bail};

/// CPU nanoseconds used so far by all threads of this process (threads that have exited are
/// not counted, but lavapipe's rasterizer threads live as long as the device).
fn cpu_ns() -> anyhow::Result<u64> {
    let mut total = 0;
    for t in std::fs::read_dir("/proc/self/task").context("/proc/self/task")? {
        if let Ok(s) = std::fs::read_to_string(t?.path().join("schedstat")) {
            total += s.split_whitespace().next().unwrap_or("0").parse::<u64>()?;
        }
    }
    Ok(total)
}

fn main() -> anyhow::Result<()> {
    illum::heap_tuning::keep_freed_heap();
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 5 {
        bail!(
            "usage: raster_probe TRIANGLES LIGHTS gouraud|phong|unlit auto|rgba32f|rgba16|rgba8 [FRAMES]"
        );
    }
    let triangles: usize = a[1].parse().context("TRIANGLES")?;
    let lights: usize = a[2].parse().context("LIGHTS")?;
    let shading = match a[3].as_str() {
        "phong" => Shading::Phong,
        _ => Shading::Gouraud,
    };
    let frames: usize = match a.get(5) {
        Some(f) => f.parse().context("FRAMES")?,
        None => 10,
    };
    let mut scene = common::lit_sphere(64, shading);
    scene.settings.width = 1920;
    scene.settings.height = 1080;
    let n = ((triangles as f64 / 2.0).sqrt()).round() as u32;
    scene.objects[0].mesh = Arc::new(if std::env::var_os("OLD_SPHERE").is_some() {
        common::uv_sphere(n, n, 1.0)
    } else {
        illum::scene::primitives::uv_sphere(n, n, 1.0)
    });
    if a[3] == "unlit" {
        scene.light_model.lighting = false;
    }
    scene.lights = (0..lights)
        .map(|i| {
            let ang = i as f32 * 2.399_963;
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / lights as f32;
            let r = (1.0 - y * y).sqrt();
            Light {
                position: (Vec3::new(r * ang.cos(), y, r * ang.sin().abs()) * 4.0 + Vec3::Z)
                    .extend(1.0),
                diffuse: Vec3::splat(1.0 / lights as f32),
                specular: Vec3::splat(1.0 / lights as f32),
                ..Light::default()
            }
        })
        .collect();
    let opts = RasterOptions {
        validation: false,
        color_format: a[4].parse().map_err(anyhow::Error::msg)?,
        cull_clusters: std::env::var_os("NO_CULL_CLUSTERS").is_none(),
        compute_lighting: std::env::var("COMPUTE_LIGHTING").ok().map(|v| v == "1"),
        ..RasterOptions::default()
    };
    let mut r = Renderer::new(&opts)?;
    let gpu = r.upload(&scene)?;
    r.draw(&gpu)?;
    let (mut wall, mut cpu) = (f64::MAX, f64::MAX);
    for _ in 0..frames {
        let (t, c) = (Instant::now(), cpu_ns()?);
        r.draw(&gpu)?;
        wall = wall.min(t.elapsed().as_secs_f64() * 1e3);
        cpu = cpu.min((cpu_ns()? - c) as f64 / 1e6);
    }
    println!(
        "{} {} {} {}: wall {wall:.1} ms, cpu {cpu:.1} ms",
        a[1], a[2], a[3], a[4]
    );
    Ok(())
}
