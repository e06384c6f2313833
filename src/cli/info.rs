//! `illum info`, `illum presets` and `illum devices`: what a scene, the material table and the
//! machine offer.

use std::path::Path;
use std::process::ExitCode;

use illum::raster;
use illum::scene;

use super::scene_flags::SetFlags;

pub fn info(path: &Path, set: &SetFlags, json: bool) -> anyhow::Result<ExitCode> {
    let scene = set.load(Some("info"), Some(path))?;
    let features = scene.features();
    if json {
        // The features at the top level (as before), plus the materials the path tracer scales.
        let mut value = serde_json::to_value(&features)?;
        if let Some(map) = value.as_object_mut() {
            map.insert(
                "energy_scaled".into(),
                serde_json::to_value(scene::energy_notes(&scene))?,
            );
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(ExitCode::SUCCESS);
    }
    print!("{}", scene::summary(&scene));
    println!("features:");
    let value = serde_json::to_value(&features)?;
    if let Some(map) = value.as_object() {
        for (k, v) in map {
            println!("  {k:<20} {v}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub fn presets(json: bool) -> anyhow::Result<ExitCode> {
    if json {
        let table: serde_json::Map<_, _> = scene::presets::presets()
            .map(|(name, m)| {
                (
                    name.to_string(),
                    serde_json::to_value(m).unwrap_or_default(),
                )
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&table)?);
        return Ok(ExitCode::SUCCESS);
    }
    print!("{}", scene::presets::preset_table());
    Ok(ExitCode::SUCCESS)
}

pub fn devices() -> anyhow::Result<ExitCode> {
    let devices = raster::devices()?;
    if devices.is_empty() {
        println!("no Vulkan devices");
        return Ok(ExitCode::FAILURE);
    }
    for d in devices {
        let usable = if d.usable {
            ""
        } else {
            " (not usable: needs Vulkan 1.1 graphics)"
        };
        println!(
            "[{}] {} ({}, Vulkan {}){usable}",
            d.index, d.name, d.kind, d.api_version
        );
    }
    Ok(ExitCode::SUCCESS)
}
