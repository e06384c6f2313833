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
        // Serialised straight from the structs, not through `serde_json::Value`, whose numbers
        // are f64: an f32 0.01 would print as 0.009999999776482582.
        #[derive(serde::Serialize)]
        struct Info<'a> {
            /// The features at the top level (as before), plus the materials the path tracer
            /// scales.
            #[serde(flatten)]
            features: &'a scene::SceneFeatures,
            energy_scaled: Vec<scene::EnergyNote>,
        }
        let info = Info {
            features: &features,
            energy_scaled: scene::energy_notes(&scene),
        };
        println!("{}", serde_json::to_string_pretty(&info)?);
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
        // By name, as before; serialised from the materials themselves so f32 values print
        // as written (0.01, not their f64 expansion).
        let table: std::collections::BTreeMap<_, _> = scene::presets::presets().collect();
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
