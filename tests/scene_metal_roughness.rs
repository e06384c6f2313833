//! `metal_roughness` in scene files: glTF's definition, its Phong reading for the local model,
//! overrides, and errors that name the key.

use std::path::Path;

use glam::Vec3;
use illum::scene::{MetalRoughness, SceneError, parse_scene};

fn parse(text: &str) -> illum::scene::Scene {
    parse_scene(text, Path::new("t.toml")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn metal_roughness_gives_the_definition_and_its_phong_reading() {
    let s = parse(
        "[materials.gold]\n\
         metal_roughness = { base_color = [1.0, 0.766, 0.336], metallic = 0.9, roughness = 0.3 }\n\
         [[object]]\nmesh = { kind = \"sphere\" }\nmaterial = \"gold\"\n\
         [[object]]\nmesh = { kind = \"cube\" }\n\
         material = { metal_roughness = { base_color = [0.5, 0.5, 0.5], metallic = 0.0 }, shininess = 7.0 }\n",
    );
    let gold = &s.objects[0].material.front;
    let mr = MetalRoughness {
        base_color: Vec3::new(1.0, 0.766, 0.336),
        metallic: 0.9,
        roughness: 0.3,
        specular: 1.0,
    };
    assert_eq!(gold.metal_roughness, Some(mr));
    assert_eq!(*gold, mr.phong(Vec3::ZERO, 1.0));
    // diffuse = base·0.1·0.96, specular = mix(0.04, base, 0.9).
    assert!(
        (gold.diffuse - Vec3::new(0.096, 0.073536, 0.032256))
            .abs()
            .max_element()
            < 1e-6
    );
    assert!(
        (gold.specular - Vec3::new(0.904, 0.6934, 0.3064))
            .abs()
            .max_element()
            < 1e-6
    );
    // Inline, with glTF's default roughness 1 and a Phong key overridden: the definition stays.
    let cube = &s.objects[1].material.front;
    assert_eq!(cube.shininess, 7.0);
    assert_eq!(cube.metal_roughness.unwrap().roughness, 1.0);
    assert_eq!(cube.diffuse, Vec3::splat(0.48));
    // Without the key a material has no metal/roughness reading.
    let plain = parse("[[object]]\nmesh = { kind = \"cube\" }\nmaterial = \"gold\"\n");
    assert_eq!(plain.objects[0].material.front.metal_roughness, None);
}

#[test]
fn bad_metal_roughness_values_name_the_key() {
    let cases = [
        (
            "[materials.m]\nmetal_roughness = { roughness = 1.5 }\n",
            "materials.m.metal_roughness.roughness",
            "[0, 1]",
        ),
        (
            "[[object]]\nmesh = { kind = \"cube\" }\nmaterial = { metal_roughness = { metallic = -0.1 } }\n",
            "object[0].material.metal_roughness.metallic",
            "[0, 1]",
        ),
        (
            "[materials.m]\nmetal_roughness = { base_color = [1.2, 0, 0] }\n",
            "materials.m.metal_roughness.base_color",
            "[0, 1]",
        ),
        (
            "[materials.m]\npreset = \"gold\"\nmetal_roughness = { metallic = 1 }\n",
            "materials.m.metal_roughness",
            "not both",
        ),
    ];
    for (text, field, needle) in cases {
        let err = parse_scene(text, Path::new("dir/t.toml")).expect_err(text);
        let message = err.to_string();
        assert!(message.contains("dir/t.toml"), "{message}");
        assert!(message.contains(needle), "`{needle}` not in: {message}");
        assert!(
            matches!(&err, SceneError::Invalid { field: f, .. } if f == field),
            "{message}"
        );
    }
    let err = parse_scene(
        "[materials.m]\nmetal_roughness = { metalic = 1 }\n",
        Path::new("dir/t.toml"),
    )
    .expect_err("typo");
    assert!(err.to_string().contains("metalic"), "{err}");
}

#[test]
fn a_programmatic_scene_is_validated_too() {
    let mut s = parse("[[object]]\nmesh = { kind = \"cube\" }\n");
    s.objects[0].material.front.metal_roughness = Some(MetalRoughness {
        base_color: Vec3::ONE,
        metallic: f32::NAN,
        roughness: 0.5,
        specular: 1.0,
    });
    let err = illum::scene::validate(&s, Path::new("x")).expect_err("NaN metallic");
    assert!(
        matches!(&err, SceneError::Invalid { field, .. }
            if field == "objects[0].material.metal_roughness.metallic"),
        "{err}"
    );
}

#[test]
fn a_metal_roughness_material_is_never_energy_scaled() {
    // The Phong keys overridden past 1: the local model draws them as given, the path tracer
    // renders glTF's BSDF, so no "scaled to conserve energy" note applies.
    let text = "[[object]]\nmesh = { kind = \"cube\" }\n\
                material = { metal_roughness = { metallic = 0.0 }, diffuse = [0.9, 0.9, 0.9], specular = [0.5, 0.5, 0.5] }\n";
    assert!(illum::scene::energy_notes(&parse(text)).is_empty());
    let phong = text.replace("metal_roughness = { metallic = 0.0 }, ", "");
    assert_eq!(illum::scene::energy_notes(&parse(&phong)).len(), 1);
}
