//! Wavefront OBJ/MTL loading, checked against the text of the files (tests/data/cbox-area is the
//! Mitsuba 3 Cornell box of shared/refs/gi; small OBJ/MTL pairs are written here).

use std::path::{Path, PathBuf};

use glam::Vec3;
use illum::scene::obj::{ObjOptions, load_obj_with};
use illum::scene::{Camera, LightSpace, SceneError, load_obj, load_scene};

fn cbox(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/cbox-area")
        .join(file)
}

#[test]
fn cornell_box_shapes_and_materials_match_the_files() {
    let shapes = load_obj(&cbox("cbox_area.obj")).unwrap();
    let names: Vec<&str> = shapes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "floor",
            "ceiling",
            "backwall",
            "leftwall",
            "rightwall",
            "shortblock",
            "tallblock",
            "light"
        ]
    );
    let light = &shapes[7];
    let m = light.material.as_ref().unwrap();
    // cbox.mtl: newmtl light / Kd 0.0 0.0 0.0 / Ks 0 0 0 / Ke 17.0 12.0 4.0
    assert_eq!(m.emission, Vec3::new(17.0, 12.0, 4.0));
    assert_eq!(m.diffuse, Vec3::ZERO);
    assert_eq!(m.specular, Vec3::ZERO);
    // No Ka / Ns / d in cbox.mtl: OpenGL's defaults remain.
    assert_eq!(m.ambient, Vec3::splat(0.2));
    assert_eq!((m.shininess, m.alpha), (0.0, 1.0));
    // newmtl red / Kd 0.63 0.065 0.05 on the left wall; green on the right one.
    assert_eq!(
        shapes[3].material.as_ref().unwrap().diffuse,
        Vec3::new(0.63, 0.065, 0.05)
    );
    assert_eq!(
        shapes[4].material.as_ref().unwrap().diffuse,
        Vec3::new(0.14, 0.45, 0.091)
    );
    assert_eq!(
        shapes[0].material.as_ref().unwrap().diffuse,
        Vec3::new(0.725, 0.71, 0.68)
    );
    // The light quad: v -0.24 1.98 -0.19 ... two triangles; the file gives no normals, so
    // they are generated from the counter-clockwise winding: facing down.
    assert_eq!(light.mesh.positions.len(), 4);
    assert_eq!(light.mesh.positions[0], Vec3::new(-0.24, 1.98, -0.19));
    assert_eq!(light.mesh.indices, vec![[0, 1, 2], [0, 2, 3]]);
    for n in &light.mesh.normals {
        assert!((*n - Vec3::NEG_Y).length() < 1e-6, "{n}");
    }
    // Each block: 20 vertices, 10 triangles (five faces; the bottom is left open).
    assert_eq!(shapes[5].mesh.positions.len(), 20);
    assert_eq!(shapes[6].mesh.triangle_count(), 10);
    // Generated normals of the flat blocks keep their hard edges (crease 60°).
    let block = &shapes[6].mesh;
    for t in 0..block.triangle_count() {
        let f = block.face_normal(t).normalize();
        for v in block.indices[t] {
            assert!(f.dot(block.normals[v as usize]) > 0.999);
        }
    }
}

#[test]
fn mtl_maps_one_to_one() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.mtl"),
        "newmtl shiny\nKa 0.1 0.2 0.3\nKd 0.4 0.5 0.6\nKs 0.7 0.8 0.9\nNs 270\nKe 1 2 3\nd 0.25\n",
    )
    .unwrap();
    let obj = dir.path().join("tri.obj");
    std::fs::write(
        &obj,
        "mtllib m.mtl\no tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 0 2\nvn 0 0 2\n\
         vt 0 0\nvt 1 0\nvt 0 1\nusemtl shiny\nf 1/1/1 2/2/2 3/3/3\n",
    )
    .unwrap();
    let shapes = load_obj(&obj).unwrap();
    let m = shapes[0].material.clone().unwrap();
    assert_eq!(m.ambient, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(m.diffuse, Vec3::new(0.4, 0.5, 0.6));
    assert_eq!(m.specular, Vec3::new(0.7, 0.8, 0.9));
    assert_eq!(m.emission, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!((m.shininess, m.alpha), (270.0, 0.25));
    // `vn 0 0 2`: given normals are kept, made unit length.
    assert_eq!(shapes[0].mesh.normals, vec![Vec3::Z; 3]);
    // `vt 1 0`: OBJ's v = 0 is the image's bottom row, t = 1 in `Mesh::uvs`.
    assert_eq!(
        shapes[0].mesh.uvs.as_ref().unwrap()[1],
        glam::Vec2::new(1.0, 1.0)
    );

    let plain = load_obj_with(
        &obj,
        ObjOptions {
            use_mtl: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(plain[0].material, None);
}

#[test]
fn quads_are_triangulated() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("quad.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
    let shapes = load_obj(&obj).unwrap();
    assert_eq!(shapes[0].mesh.triangle_count(), 2);
    assert_eq!(shapes[0].material, None);
    assert!(shapes[0].mesh.normals.iter().all(|n| *n == Vec3::Z));
}

#[test]
fn missing_files_name_the_file() {
    let err = load_obj(Path::new("/nonexistent/x.obj")).unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/x.obj"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("lost.obj");
    std::fs::write(
        &obj,
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let err = load_obj(&obj).unwrap_err();
    assert!(matches!(err, SceneError::Obj { .. }), "{err:?}");
    assert!(
        err.to_string().contains("lost.obj") && err.to_string().contains("MTL"),
        "{err}"
    );
}

#[test]
fn an_obj_file_is_a_scene() {
    let scene = load_scene(cbox("cbox_area.obj")).unwrap();
    assert_eq!(scene.name, "cbox_area");
    assert_eq!(scene.objects.len(), 8);
    assert_eq!(
        scene.objects[7].material.front.emission,
        Vec3::new(17.0, 12.0, 4.0)
    );
    // One headlight: GL_LIGHT0's defaults, given in eye space.
    assert_eq!(scene.lights.len(), 1);
    assert_eq!(scene.lights[0].space, LightSpace::Eye);
    assert_eq!(scene.lights[0].diffuse, Vec3::ONE);
    // The camera looks at the centre of the box (0, 1, 0) from +z, with all of it in view.
    let Camera::LookAt {
        eye,
        target,
        near,
        far,
        ..
    } = scene.camera
    else {
        panic!("expected a look-at camera");
    };
    assert!((target - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-6);
    assert!(eye.z > 1.0 && eye.x == 0.0 && eye.y == target.y);
    let corners = [Vec3::new(-1.0, 0.0, 1.0), Vec3::new(1.0, 2.0, -1.0)];
    for c in corners {
        let d = (c - eye).length();
        assert!(d > near && d < far);
    }
}

#[test]
fn a_bad_vertex_is_reported_on_the_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("nan.obj");
    std::fs::write(
        &obj,
        "o tri\nv 0 0 0\nv 1 nan 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let err = load_scene(&obj).unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("nan.obj") && message.contains("`objects[0].mesh.positions[1]`"),
        "{message}"
    );
}

#[test]
fn transparency_tr_is_one_minus_alpha() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.mtl"),
        "newmtl glass\nKd 1 1 1\nTr 0.75\n",
    )
    .unwrap();
    let obj = dir.path().join("t.obj");
    std::fs::write(
        &obj,
        "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl glass\nf 1 2 3\n",
    )
    .unwrap();
    assert_eq!(
        load_obj(&obj).unwrap()[0].material.as_ref().unwrap().alpha,
        0.25
    );
}

/// An icosahedron written without normals: crease 180 smooths every vertex onto the sphere's
/// normal; a crease below the icosahedron's dihedral turn (41.8°) keeps every face flat.
#[test]
fn generated_normals_follow_the_crease_angle() {
    let ico = illum::scene::primitives::icosphere(0, 1.0);
    let mut text = String::from("o ico\n");
    for p in &ico.positions {
        text.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for [a, b, c] in &ico.indices {
        text.push_str(&format!("f {} {} {}\n", a + 1, b + 1, c + 1));
    }
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("ico.obj");
    std::fs::write(&obj, text).unwrap();

    let smooth = load_obj_with(
        &obj,
        ObjOptions {
            use_mtl: true,
            crease_deg: 180.0,
        },
    )
    .unwrap();
    let m = &smooth[0].mesh;
    assert_eq!(m.positions.len(), 12);
    for (n, p) in m.normals.iter().zip(&m.positions) {
        assert!(n.dot(p.normalize()) > 1.0 - 1e-6, "{n} vs {p}");
    }
    let flat = load_obj_with(
        &obj,
        ObjOptions {
            use_mtl: true,
            crease_deg: 30.0,
        },
    )
    .unwrap();
    let m = &flat[0].mesh;
    for t in 0..m.triangle_count() {
        let f = m.face_normal(t).normalize();
        for v in m.indices[t] {
            assert!(f.dot(m.normals[v as usize]) > 1.0 - 1e-6);
        }
    }
    // Default crease (60°): the icosahedron's faces deviate by about 37° from the vertex
    // average, so it stays smooth.
    let default = load_obj(&obj).unwrap();
    assert_eq!(default[0].mesh.positions.len(), 12);
}

/// Issue 12: `Kd 1` (fewer than three numbers) panicked inside tobj. The MTL format lets g and
/// b default to r, from an OBJ file and from a TOML scene that references it.
#[test]
fn short_mtl_colours_default_g_and_b_to_r() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.mtl"),
        "newmtl grey\nKd 0.5\nKs 0\nKa 0.1 0.3\nTf 1\n",
    )
    .unwrap();
    let obj = dir.path().join("s.obj");
    std::fs::write(
        &obj,
        "mtllib s.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl grey\nf 1 2 3\n",
    )
    .unwrap();
    let m = load_obj(&obj).unwrap()[0].material.clone().unwrap();
    assert_eq!(m.diffuse, Vec3::splat(0.5));
    assert_eq!(m.specular, Vec3::ZERO);
    assert_eq!(m.ambient, Vec3::new(0.1, 0.3, 0.1));
    let toml = dir.path().join("s.toml");
    std::fs::write(
        &toml,
        "[[object]]\nmesh = { kind = \"obj\", file = \"s.obj\" }\n",
    )
    .unwrap();
    let scene = load_scene(&toml).unwrap();
    assert_eq!(scene.objects[0].material.front.diffuse, Vec3::splat(0.5));
}

/// A malformed MTL line is an error naming the MTL file, its line and column; a missing MTL
/// names the MTL's path (it said "open file failed").
#[test]
fn mtl_errors_name_the_mtl_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.mtl"),
        "# comment\nnewmtl a\nKd 1 0.5 zero\n",
    )
    .unwrap();
    let obj = dir.path().join("t.obj");
    std::fs::write(
        &obj,
        "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
    )
    .unwrap();
    let e = load_scene(&obj).unwrap_err().to_string();
    let want = format!(
        "{}:3:10: MTL: `Kd`: `zero` is not a number",
        dir.path().join("bad.mtl").display()
    );
    assert_eq!(e, want);

    std::fs::write(
        &obj,
        "mtllib sub/gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let e = load_obj(&obj).unwrap_err().to_string();
    let mtl = dir.path().join("sub/gone.mtl");
    assert!(
        e.contains("t.obj") && e.contains(&mtl.display().to_string()),
        "{e}"
    );
    // A second MTL library that loads no longer hides the broken one (tobj dropped its error).
    std::fs::write(dir.path().join("good.mtl"), "newmtl a\nKd 1\n").unwrap();
    std::fs::write(
        &obj,
        "mtllib good.mtl\nmtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let e = load_obj(&obj).unwrap_err().to_string();
    assert!(e.contains("bad.mtl:3:10"), "{e}");
}
