//! `illum info`, `illum presets` and `illum devices`: what a scene, the material table and the
//! machine offer.

use std::path::Path;
use std::process::ExitCode;

use illum::raster;
use illum::scene::{self, LightKind, Material, Scene};

pub fn info(path: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let scene = scene::load_scene(path)?;
    let features = scene.features();
    if json {
        println!("{}", serde_json::to_string_pretty(&features)?);
        return Ok(ExitCode::SUCCESS);
    }
    print_scene(&scene);
    println!("features:");
    let value = serde_json::to_value(&features)?;
    if let Some(map) = value.as_object() {
        for (k, v) in map {
            println!("  {k:<20} {v}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_scene(scene: &Scene) {
    let s = &scene.settings;
    println!("scene {}: {}x{}, {:?} shading", scene.name, s.width, s.height, s.shading);
    let view = scene.camera.view();
    println!("camera: eye {:?}", scene.camera.eye().to_array());
    println!("lights:");
    for (i, light) in scene.lights.iter().enumerate() {
        let kind = match light.in_world(view).kind {
            LightKind::Directional { direction } => format!("directional from {:?}", direction.to_array()),
            LightKind::Point { position } if light.is_spot() => format!(
                "spot at {:?}, cutoff {}°, exponent {}",
                position.to_array(),
                light.spot.cutoff_deg,
                light.spot.exponent
            ),
            LightKind::Point { position } => format!("point at {:?}", position.to_array()),
        };
        let state = if light.enabled { "" } else { " (disabled)" };
        println!("  [{i}] {kind}, {:?} space{state}", light.space);
    }
    println!("objects:");
    for o in &scene.objects {
        println!("  {}: {} triangles", o.name, o.mesh.triangle_count());
    }
}

pub fn presets(json: bool) -> anyhow::Result<ExitCode> {
    if json {
        let table: serde_json::Map<_, _> = scene::presets::presets()
            .map(|(name, m)| (name.to_string(), serde_json::to_value(m).unwrap_or_default()))
            .collect();
        println!("{}", serde_json::to_string_pretty(&table)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{:<16} {:<26} {:<26} {:<26} {:>9}",
        "name", "ambient", "diffuse", "specular", "shininess"
    );
    for (name, m) in scene::presets::presets() {
        let Material { ambient: a, diffuse: d, specular: s, shininess, .. } = m;
        let rgb = |v: glam::Vec3| format!("{:.6} {:.6} {:.6}", v.x, v.y, v.z);
        println!("{name:<16} {:<26} {:<26} {:<26} {shininess:>9.4}", rgb(a), rgb(d), rgb(s));
    }
    Ok(ExitCode::SUCCESS)
}

pub fn devices() -> anyhow::Result<ExitCode> {
    let devices = raster::devices()?;
    if devices.is_empty() {
        println!("no Vulkan devices");
        return Ok(ExitCode::FAILURE);
    }
    for d in devices {
        let usable = if d.usable { "" } else { " (not usable: needs Vulkan 1.1 graphics)" };
        println!("[{}] {} ({}, Vulkan {}){usable}", d.index, d.name, d.kind, d.api_version);
    }
    Ok(ExitCode::SUCCESS)
}
