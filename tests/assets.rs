//! The real assets in scenes/assets/ (converted from npm by scripts/assets/npm_meshes.py) load
//! as a new user loads them, straight from the OBJ, and hold what scenes/assets/README.md says:
//! the bunny's and the teapot's triangle counts, generated unit normals, the teapot's generated
//! uvs without a squeezed seam, and its MTL's checkerboard with the `-s 2 0.5` texture matrix.

use std::path::{Path, PathBuf};

use illum::scene::{Scene, load_scene};

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes/assets")
        .join(name)
}

fn triangles(scene: &Scene) -> usize {
    scene.objects.iter().map(|o| o.mesh.indices.len()).sum()
}

fn unit_normals(scene: &Scene) {
    for o in &scene.objects {
        for n in &o.mesh.normals {
            assert!((n.length() - 1.0).abs() < 1e-4, "{}: normal {n}", o.name);
        }
    }
}

#[test]
fn the_bunny_loads_from_its_obj_with_generated_normals() {
    let scene = load_scene(asset("bunny.obj")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.objects.len(), 1);
    assert_eq!(triangles(&scene), 3674);
    unit_normals(&scene);
    // An OBJ scene gets a camera and a light that frame it: the image is not empty.
    assert!(!scene.lights.is_empty());
}

#[test]
fn the_teapot_loads_with_uvs_and_its_checkerboard() {
    let scene = load_scene(asset("teapot.obj")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(triangles(&scene), 992);
    unit_normals(&scene);
    let teapot = &scene.objects[0];
    let uvs = teapot
        .mesh
        .uvs
        .as_ref()
        .expect("the teapot's generated uvs");
    // No triangle spans more than half a turn in u: the script gave the seam's triangles
    // their own uvs (u + 1 on the low side) instead of squeezing a whole turn into them (a
    // span near 1). Half a turn exactly is a triangle across the axis, at the knob's tip and
    // the bottom's centre, where a cylindrical mapping has no good answer.
    for t in &teapot.mesh.indices {
        let u = t.map(|i| uvs[i as usize].x);
        let span =
            u.iter().cloned().fold(f32::MIN, f32::max) - u.iter().cloned().fold(f32::MAX, f32::min);
        assert!(span <= 0.5 + 1e-6, "triangle {t:?}: u {u:?}");
    }
    let texture = teapot.material.front.textures.as_ref().expect("map_Kd");
    let diffuse = texture.diffuse.as_ref().expect("map_Kd");
    assert_eq!(diffuse.uv_scale, [2.0, 0.5]);
    assert!(diffuse.image.source.ends_with("checker.png"));
    assert_eq!((diffuse.image.width(), diffuse.image.height()), (64, 64));
    // 8-pixel squares: texel (0, 0) is light, (8, 0) dark, (8, 8) light again.
    let [light, dark, again] = [(0, 0), (8, 0), (8, 8)].map(|(x, y)| diffuse.image.texel(0, x, y));
    assert!(
        light[0] > 0.7 && dark[0] < 0.1 && again == light,
        "{light:?} {dark:?}"
    );
}
