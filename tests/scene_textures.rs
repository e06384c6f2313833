//! Textures in scene files: TOML texture tables (relative paths, sampler keys, defaults), PNG
//! and JPEG decoding, sRGB decoding of colour textures, MTL `map_Kd` / `map_Ke` / `map_d`
//! relative to the MTL's folder, and errors that name the material and the file.

use std::path::Path;

use illum::scene::texture::{ColorSpace, MagFilter, MinFilter, TexEnv, Wrap, srgb_decode};
use illum::scene::{ColorControl, load_scene, parse_scene};

/// A 4×2 RGBA PNG whose texel (x, y) is (60x, 100y, 7, 255 − 10x).
fn write_png(path: &Path) {
    let img = image::RgbaImage::from_fn(4, 2, |x, y| {
        image::Rgba([60 * x as u8, 100 * y as u8, 7, 255 - 10 * x as u8])
    });
    img.save(path).unwrap();
}

#[test]
fn a_texture_table_loads_relative_to_the_scene_with_its_sampler() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("tex")).unwrap();
    write_png(&dir.path().join("tex/a.png"));
    let scene_path = dir.path().join("s.toml");
    let text = r#"
[light_model]
color_control = "separate-specular-color"

[[object]]
mesh = { kind = "plane" }
material = { texture_env = "decal", alpha_cutoff = 0.25, texture = { file = "tex/a.png", min_filter = "linear-mipmap-nearest", wrap = "clamp-to-edge", wrap_t = "mirrored-repeat", scale = [2.0, 3.0] }, opacity_texture = { file = "tex/a.png" } }
"#;
    let scene = parse_scene(text, &scene_path).unwrap();
    assert_eq!(
        scene.light_model.color_control,
        ColorControl::SeparateSpecularColor
    );
    let t = scene.objects[0].material.front.textures.clone().unwrap();
    assert_eq!(t.env, TexEnv::Decal);
    assert_eq!(t.alpha_cutoff, Some(0.25));
    let d = t.diffuse.as_ref().unwrap();
    assert_eq!(d.sampler.min_filter, MinFilter::LinearMipmapNearest);
    assert_eq!(d.sampler.mag_filter, MagFilter::Linear);
    assert_eq!(d.sampler.wrap_s, Wrap::ClampToEdge);
    assert_eq!(d.sampler.wrap_t, Wrap::MirroredRepeat);
    assert_eq!(d.uv_scale, [2.0, 3.0]);
    let img = &d.image;
    assert_eq!((img.width(), img.height(), img.levels.len()), (4, 2, 3));
    assert_eq!(img.color_space, ColorSpace::Srgb);
    // Colour textures decode sRGB; alpha stays linear. Row 0 is the file's top row.
    let texel = img.texel(0, 2, 1);
    assert_eq!(texel[0], srgb_decode(120));
    assert_eq!(texel[1], srgb_decode(100));
    assert_eq!(texel[3], 235.0 / 255.0);
    // The opacity slot is linear data.
    let o = t.opacity.as_ref().unwrap();
    assert_eq!(o.image.color_space, ColorSpace::Linear);
    assert_eq!(o.image.texel(0, 2, 1)[0], 120.0 / 255.0);
    // OpenGL's defaults where the table says nothing.
    assert_eq!(o.sampler.min_filter, MinFilter::NearestMipmapLinear);
    assert_eq!(o.sampler.wrap_s, Wrap::Repeat);
}

#[test]
fn jpeg_textures_decode() {
    let dir = tempfile::tempdir().unwrap();
    let img = image::RgbImage::from_pixel(8, 8, image::Rgb([200, 100, 50]));
    img.save_with_format(dir.path().join("a.jpg"), image::ImageFormat::Jpeg)
        .unwrap();
    let text =
        "[[object]]\nmesh = { kind = \"cube\" }\nmaterial = { texture = { file = \"a.jpg\" } }\n";
    let scene = parse_scene(text, &dir.path().join("s.toml")).unwrap();
    let t = scene.objects[0].material.front.textures.clone().unwrap();
    let texel = t.diffuse.as_ref().unwrap().image.texel(0, 3, 3);
    // JPEG is lossy: within a few steps of what was written.
    assert!((texel[0] - srgb_decode(200)).abs() < 0.03, "{texel:?}");
    assert_eq!(texel[3], 1.0);
}

#[test]
fn missing_and_undecodable_textures_name_the_material_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("junk.png"), b"not a png at all").unwrap();
    let path = dir.path().join("s.toml");
    for (file, what) in [("nope.png", "No such file"), ("junk.png", "")] {
        let text = format!(
            "[materials.wood]\ntexture = {{ file = \"{file}\" }}\n\n[[object]]\nmesh = {{ kind = \"cube\" }}\nmaterial = \"wood\"\n"
        );
        let e = parse_scene(&text, &path).unwrap_err().to_string();
        assert!(e.contains("materials.wood"), "{e}");
        assert!(e.contains(file), "{e}");
        assert!(e.contains(what), "{e}");
    }
}

#[test]
fn a_textured_mesh_without_texture_coordinates_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_png(&dir.path().join("a.png"));
    let text = "[[object]]\nmesh = { kind = \"icosphere\" }\nmaterial = { texture = { file = \"a.png\" } }\n";
    let e = parse_scene(text, &dir.path().join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("objects[0].mesh.uvs"), "{e}");
}

#[test]
fn mtl_maps_load_relative_to_the_mtl_folder_and_vt_is_flipped() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir_all(lib.join("maps")).unwrap();
    write_png(&lib.join("maps/kd.png"));
    std::fs::write(
        lib.join("m.mtl"),
        "newmtl skin\nKd 1 1 1\nmap_Kd -s 2 2 1 maps/kd.png\nmap_Ke maps/kd.png\nmap_d -clamp on maps/kd.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("quad.obj"),
        "mtllib lib/m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 0.25\nvn 0 0 1\nusemtl skin\nf 1/1/1 2/2/1 3/3/1\n",
    )
    .unwrap();
    let scene = load_scene(dir.path().join("quad.obj")).unwrap();
    let o = &scene.objects[0];
    let t = o.material.front.textures.clone().unwrap();
    let kd = t.diffuse.as_ref().unwrap();
    assert_eq!(kd.uv_scale, [2.0, 2.0]);
    assert_eq!(kd.image.color_space, ColorSpace::Srgb);
    assert_eq!(
        t.emission.as_ref().unwrap().image.color_space,
        ColorSpace::Srgb
    );
    let d = t.opacity.as_ref().unwrap();
    assert_eq!(d.image.color_space, ColorSpace::Linear);
    // `map_d` is a cut-out at half (illum does not blend).
    assert_eq!(t.alpha_cutoff, Some(0.5));
    assert_eq!(d.sampler.wrap_s, Wrap::ClampToEdge);
    let uvs = o.mesh.uvs.as_ref().unwrap();
    let t_of = |v: f32| uvs.iter().any(|uv| (uv.y - v).abs() < 1e-6);
    assert!(t_of(1.0) && t_of(0.75), "{uvs:?}");

    std::fs::write(lib.join("m.mtl"), "newmtl skin\nmap_Kd maps/missing.png\n").unwrap();
    let e = load_scene(dir.path().join("quad.obj"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("m.mtl") && e.contains("skin") && e.contains("missing.png"),
        "{e}"
    );
}

#[test]
fn untextured_scenes_have_no_textures() {
    let scene = illum::scene::default_scene();
    assert!(!scene.features().textures);
    assert!(
        scene
            .objects
            .iter()
            .all(|o| o.material.front.textures.is_none())
    );
}
