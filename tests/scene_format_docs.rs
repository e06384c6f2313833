//! Every ```toml example in docs/scene-format.md loads (paths resolve against docs/), and the
//! document mentions every key the loader accepts.

use std::path::Path;

use illum::scene::{parse_scene, preset_names};

fn document() -> (std::path::PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md");
    let text = std::fs::read_to_string(&path).unwrap();
    (path, text)
}

/// The ```toml blocks of `text` with the line each starts on.
fn toml_blocks(text: &str) -> Vec<(usize, String)> {
    let mut blocks = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        match &mut current {
            None if line.trim() == "```toml" => current = Some((i + 2, String::new())),
            Some(_) if line.trim() == "```" => blocks.push(current.take().unwrap()),
            Some((_, body)) => {
                body.push_str(line);
                body.push('\n');
            }
            None => {}
        }
    }
    assert!(current.is_none(), "unclosed ```toml block");
    blocks
}

#[test]
fn every_toml_example_loads() {
    let (path, text) = document();
    let blocks = toml_blocks(&text);
    assert!(blocks.len() >= 10, "only {} examples", blocks.len());
    for (line, block) in blocks {
        if let Err(e) = parse_scene(&block, &path) {
            panic!("example at docs/scene-format.md:{line} does not load: {e}");
        }
    }
}

#[test]
fn every_key_and_preset_is_documented() {
    let (_, text) = document();
    let keys = [
        "name",
        "eye",
        "target",
        "up",
        "fovy",
        "near",
        "far",
        "view",
        "projection",
        "enabled",
        "ambient",
        "diffuse",
        "specular",
        "position",
        "space",
        "attenuation",
        "spot_direction",
        "spot_cutoff",
        "spot_exponent",
        "spot_falloff",
        "spot_inner_cutoff",
        "local_viewer",
        "two_sided",
        "specular_model",
        "lighting",
        "preset",
        "emission",
        "shininess",
        "alpha",
        "metal_roughness",
        "base_color",
        "metallic",
        "roughness",
        "mesh",
        "material",
        "back_material",
        "translate",
        "rotate",
        "scale",
        "matrix",
        "shading",
        "width",
        "height",
        "background",
        "flat_source",
        "cull_face",
        "front_face",
        "normalize",
        "rescale_normal",
        "color_material",
        "face",
        "mode",
        "spp",
        "max_depth",
        "seed",
        "time_budget",
        "target_error",
        "stacks",
        "slices",
        "radius",
        "theta_min",
        "subdivisions",
        "cells_x",
        "cells_z",
        "size",
        "segments",
        "capped",
        "divisions",
        "file",
        "use_mtl",
        "crease",
        "axis",
        "angle",
        "euler",
        "color_control",
        "texture",
        "emission_texture",
        "opacity_texture",
        "texture_env",
        "alpha_cutoff",
        "min_filter",
        "mag_filter",
        "wrap",
        "wrap_s",
        "wrap_t",
        "offset",
        "first_frame",
        "frame_count",
        "orbit",
        "keyframe",
        "centre",
        "degrees_per_frame",
        "frames_per_turn",
        "frame",
    ];
    for key in keys {
        assert!(
            text.contains(&format!("`{key}`")),
            "key `{key}` is not documented"
        );
    }
    for name in preset_names() {
        assert!(
            text.contains(&format!("| `{name}` |")),
            "preset `{name}` is not in the table"
        );
    }
}

#[test]
fn preset_table_in_the_document_matches_the_presets() {
    let (_, text) = document();
    let mut rows = 0;
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let name = cells[1].trim_matches('`');
        let Some(m) = illum::scene::preset(name) else {
            continue;
        };
        if cells.len() != 7 {
            continue;
        }
        rows += 1;
        let nums = |cell: &str| -> Vec<f32> {
            cell.split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect()
        };
        let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * a.abs().max(1.0);
        for (cell, v) in [
            (cells[2], m.ambient),
            (cells[3], m.diffuse),
            (cells[4], m.specular),
        ] {
            let n = nums(cell);
            assert!(
                n.iter().zip(v.to_array()).all(|(a, b)| close(*a, b)),
                "{name}: {cell} vs {v}"
            );
        }
        assert!(close(nums(cells[5])[0], m.shininess), "{name} shininess");
    }
    assert_eq!(rows, preset_names().len());
}
