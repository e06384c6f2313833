//! The native TOML scene format: OpenGL 2.1's defaults, every section's keys, parse errors with
//! file/line/column/key, OBJ meshes inside scenes, and the file-level errors of the loader.

use std::path::Path;

use glam::{Mat4, Vec3, Vec4};
use illum::scene::{
    Camera, FlatSource, LightSpace, Material, SceneError, Shading, SpecularModel, default_scene,
    load_scene, parse_scene, preset,
};

fn parse(text: &str) -> illum::scene::Scene {
    parse_scene(text, Path::new("t.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn parse_err(text: &str) -> SceneError {
    parse_scene(text, Path::new("dir/t.toml")).expect_err("should fail")
}

#[test]
fn opengl_defaults() {
    let s = parse("[[light]]\n[[light]]\n[[object]]\nmesh = { kind = \"cube\" }\n");
    // glMaterial defaults: ambient 0.2, diffuse 0.8, specular 0, emission 0, shininess 0.
    let m = &s.objects[0].material.front;
    assert_eq!(m.ambient, Vec3::splat(0.2));
    assert_eq!(m.diffuse, Vec3::splat(0.8));
    assert_eq!(
        (m.specular, m.emission, m.shininess),
        (Vec3::ZERO, Vec3::ZERO, 0.0)
    );
    assert_eq!(s.objects[0].material.back, *m);
    // GL_LIGHT0 white diffuse + specular, GL_LIGHT1.. black; all ambient black; (0,0,1,0).
    let (l0, l1) = (&s.lights[0], &s.lights[1]);
    assert_eq!(
        (l0.diffuse, l0.specular, l0.ambient),
        (Vec3::ONE, Vec3::ONE, Vec3::ZERO)
    );
    assert_eq!((l1.diffuse, l1.specular), (Vec3::ZERO, Vec3::ZERO));
    for l in [l0, l1] {
        assert_eq!(l.position, Vec4::new(0.0, 0.0, 1.0, 0.0));
        assert_eq!(l.space, LightSpace::World);
        let a = l.attenuation;
        assert_eq!((a.constant, a.linear, a.quadratic), (1.0, 0.0, 0.0));
        assert_eq!(l.spot.direction, Vec3::new(0.0, 0.0, -1.0));
        assert_eq!((l.spot.cutoff_deg, l.spot.exponent), (180.0, 0.0));
        assert!(l.enabled);
    }
    // Light model: global ambient 0.2, infinite viewer, one-sided, Blinn, lighting on.
    let lm = &s.light_model;
    assert_eq!(lm.ambient, Vec3::splat(0.2));
    assert!(!lm.local_viewer && !lm.two_sided && lm.lighting);
    assert_eq!(lm.specular_model, SpecularModel::Blinn);
    assert_eq!(s.objects[0].transform, Mat4::IDENTITY);
    assert_eq!(s.objects[0].shading, None);
    assert_eq!(s.name, "t");
}

#[test]
fn every_key_reaches_the_model() {
    let s = parse(
        r#"
name = "all keys"
[camera]
eye = [1, 2, 3]
target = [0, 1, 0]
up = [0, 0, 1]
fovy = 30
near = 0.5
far = 50

[[light]]
name = "key"
enabled = false
ambient = [0.1, 0.2, 0.3]
diffuse = [0.4, 0.5, 0.6]
specular = [0.7, 0.8, 0.9]
position = [1, 2, 3, 1]
space = "eye"
attenuation = [1, 0.5, 0.25]
spot_direction = [0, -1, 0]
spot_cutoff = 30
spot_exponent = 8

[light_model]
ambient = [0.05, 0.06, 0.07]
local_viewer = true
two_sided = true
specular_model = "phong"
lighting = false

[materials.shiny]
preset = "brass"
shininess = 100

[[object]]
name = "ball"
mesh = { kind = "icosphere", subdivisions = 2, radius = 0.5 }
material = "shiny"
back_material = { diffuse = [1, 0, 0], alpha = 0.5 }
shading = "flat"

[render]
width = 64
height = 32
background = [0.1, 0.2, 0.3, 0.5]
shading = "phong"
flat_source = "face-normal"
spp = 16
max_depth = 3
seed = 7
time_budget = 2.5
target_error = 0.01
"#,
    );
    assert_eq!(s.name, "all keys");
    assert_eq!(
        s.camera,
        Camera::LookAt {
            eye: Vec3::new(1.0, 2.0, 3.0),
            target: Vec3::new(0.0, 1.0, 0.0),
            up: Vec3::Z,
            fovy_deg: 30.0,
            near: 0.5,
            far: 50.0
        }
    );
    let l = &s.lights[0];
    assert_eq!(l.name.as_deref(), Some("key"));
    assert!(!l.enabled);
    assert_eq!(l.ambient, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(l.diffuse, Vec3::new(0.4, 0.5, 0.6));
    assert_eq!(l.specular, Vec3::new(0.7, 0.8, 0.9));
    assert_eq!(l.position, Vec4::new(1.0, 2.0, 3.0, 1.0));
    assert_eq!(l.space, LightSpace::Eye);
    assert_eq!((l.attenuation.linear, l.attenuation.quadratic), (0.5, 0.25));
    assert_eq!(l.spot.direction, Vec3::NEG_Y);
    assert_eq!((l.spot.cutoff_deg, l.spot.exponent), (30.0, 8.0));
    let lm = &s.light_model;
    assert_eq!(lm.ambient, Vec3::new(0.05, 0.06, 0.07));
    assert!(lm.local_viewer && lm.two_sided && !lm.lighting);
    assert_eq!(lm.specular_model, SpecularModel::Phong);
    let o = &s.objects[0];
    assert_eq!(o.name, "ball");
    assert_eq!(o.mesh.triangle_count(), 20 * 16);
    let brass = preset("brass").unwrap();
    assert_eq!(
        o.material.front,
        Material {
            shininess: 100.0,
            ..brass
        }
    );
    assert_eq!(o.material.back.diffuse, Vec3::X);
    assert_eq!(o.material.back.ambient, Vec3::splat(0.2));
    assert_eq!(o.material.back.alpha, 0.5);
    assert_eq!(o.shading, Some(Shading::Flat));
    let r = &s.settings;
    assert_eq!((r.width, r.height), (64, 32));
    assert_eq!(r.background, Vec4::new(0.1, 0.2, 0.3, 0.5));
    assert_eq!(
        (r.shading, r.flat_source),
        (Shading::Phong, FlatSource::FaceNormal)
    );
    assert_eq!((r.samples_per_pixel, r.max_depth, r.seed), (16, 3, 7));
    assert_eq!((r.time_budget_s, r.target_error), (Some(2.5), Some(0.01)));
}

#[test]
fn camera_matrices_are_column_major() {
    let s = parse(
        "[camera]\nview = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-5,1]\n\
         projection = [2,0,0,0, 0,2,0,0, 0,0,-1,-1, 0,0,-2,0]\n",
    );
    let Camera::Matrices { view, projection } = s.camera else {
        panic!()
    };
    assert_eq!(view.w_axis, Vec4::new(0.0, 0.0, -5.0, 1.0));
    assert_eq!(projection.z_axis.w, -1.0);
    assert_eq!(s.camera.eye(), Vec3::new(0.0, 0.0, 5.0));
}

#[test]
fn transforms_scale_then_rotate_then_translate() {
    let s = parse(
        "[[object]]\nmesh = { kind = \"cube\" }\ntranslate = [1, 2, 3]\n\
         rotate = { axis = [0, 0, 1], angle = 90 }\nscale = 2\n\
         [[object]]\nmesh = { kind = \"cube\" }\nrotate = { euler = [90, 0, 90] }\nscale = [1, 2, 3]\n\
         [[object]]\nmesh = { kind = \"cube\" }\nmatrix = [1,0,0,0, 0,1,0,0, 0,0,1,0, 4,5,6,1]\n",
    );
    // (1,0,0) scaled to (2,0,0), turned 90° about z to (0,2,0), moved by (1,2,3).
    let p = s.objects[0].transform.transform_point3(Vec3::X);
    assert!((p - Vec3::new(1.0, 4.0, 3.0)).length() < 1e-5, "{p}");
    // Euler XYZ: (0,1,0) scaled to (0,2,0), about x by 90° to (0,0,2), about z: stays.
    let p = s.objects[1].transform.transform_point3(Vec3::Y);
    assert!((p - Vec3::new(0.0, 0.0, 2.0)).length() < 1e-5, "{p}");
    // (1,0,0): about x stays, about z 90° to (0,1,0).
    let p = s.objects[1].transform.transform_point3(Vec3::X);
    assert!((p - Vec3::Y).length() < 1e-5, "{p}");
    assert_eq!(s.objects[2].transform.w_axis, Vec4::new(4.0, 5.0, 6.0, 1.0));
}

#[test]
fn parse_errors_give_line_column_and_key() {
    let err = parse_err("[camera]\neye = [0, 0, 5]\n\n[[light]]\n[[light]]\ndifuse = [1, 1, 1]\n");
    let SceneError::Parse {
        path,
        line,
        column,
        message,
    } = &err
    else {
        panic!("{err:?}")
    };
    assert_eq!(
        (path.as_path(), *line, *column),
        (Path::new("dir/t.toml"), 6, 1)
    );
    assert!(
        message.contains("`light[1].difuse`") && message.contains("unknown field"),
        "{message}"
    );
    assert!(err.to_string().starts_with("dir/t.toml:6:1:"), "{err}");

    let err = parse_err(
        "[[object]]\nmesh = { kind = \"sphere\" }\nmaterial = { preset = \"gold\", shinyness = 3 }\n",
    );
    let SceneError::Parse {
        line,
        column,
        message,
        ..
    } = &err
    else {
        panic!("{err:?}")
    };
    assert_eq!((*line, *column), (3, 31));
    assert!(
        message.contains("`object[0].material.shinyness`"),
        "{message}"
    );

    let err = parse_err("[render]\nwidth = \"wide\"\n");
    let SceneError::Parse { line, message, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(*line, 2);
    assert!(
        message.contains("`render.width`") && message.contains("invalid type"),
        "{message}"
    );

    let err = parse_err("[[object]]\nmesh = { kind = \"sphear\" }\n");
    assert!(
        err.to_string().contains("unknown variant `sphear`"),
        "{err}"
    );
    assert!(err.to_string().contains("`object[0].mesh`"), "{err}");

    let err = parse_err("[camera]\nfovy = 30\n[lights]\n");
    let SceneError::Parse { line, message, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(*line, 3);
    assert!(
        message.starts_with("`lights`: unknown field `lights`"),
        "{message}"
    );

    let err = parse_err("[materials.x]\npreset = \"gold\"\nshine = 3\n");
    assert!(err.to_string().contains("`materials.x.shine`"), "{err}");

    let err = parse_err("[camera\n");
    assert!(matches!(err, SceneError::Parse { line: 1, .. }), "{err:?}");

    let err = parse_err("[[object]]\nmesh = { kind = \"cube\" }\nshading = \"gourad\"\n");
    assert!(err.to_string().contains("`object[0].shading`"), "{err}");
}

#[test]
fn loader_errors_name_the_key() {
    let cases = [
        (
            "[[object]]\nmesh = { kind = \"cube\" }\nmaterial = \"unobtainium\"\n",
            "object[0].material",
            "neither",
        ),
        (
            "[materials.x]\npreset = \"brasss\"\n",
            "materials.x.preset",
            "unknown preset",
        ),
        (
            "[camera]\nview = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
            "camera.projection",
            "needs",
        ),
        (
            "[camera]\nfovy = 30\nview = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\nprojection = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
            "camera",
            "not both",
        ),
        (
            "[[object]]\nmesh = { kind = \"cube\" }\nscale = 2\nmatrix = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
            "object[0].matrix",
            "not both",
        ),
        (
            "[[object]]\nmesh = { kind = \"cube\" }\nrotate = { axis = [0, 1, 0] }\n",
            "object[0].rotate",
            "axis",
        ),
        (
            "[[object]]\nmesh = { kind = \"cube\" }\nrotate = { axis = [0, 0, 0], angle = 3 }\n",
            "object[0].rotate.axis",
            "zero-length",
        ),
        (
            "[[object]]\nmesh = { kind = \"sphere\", stacks = 1 }\n",
            "object[0].mesh.stacks",
            "less than 2",
        ),
        (
            "[[object]]\nmesh = { kind = \"sphere\", radius = -1 }\n",
            "object[0].mesh.radius",
            "> 0",
        ),
        (
            "[[object]]\nmesh = { kind = \"plane\", cells_x = 100000, cells_z = 100000 }\n",
            "object[0].mesh",
            "vertices",
        ),
        (
            "[[object]]\nmesh = { kind = \"icosphere\", subdivisions = 9 }\n",
            "object[0].mesh.subdivisions",
            "more than 8",
        ),
        (
            "[render]\nbackground = [1, 1]\n",
            "render.background",
            "RGB",
        ),
        (
            "[[object]]\nmesh = { kind = \"obj\", file = \"missing.obj\" }\n",
            "",
            "missing.obj",
        ),
    ];
    for (text, field, needle) in cases {
        let err = parse_err(text);
        let message = err.to_string();
        assert!(
            message.contains("dir/t.toml") || message.contains("dir/missing.obj"),
            "{message}"
        );
        assert!(message.contains(needle), "`{needle}` not in: {message}");
        if !field.is_empty() {
            assert!(
                matches!(&err, SceneError::Invalid { field: f, .. } if f == field),
                "{message}"
            );
        }
    }
}

#[test]
fn teapot_is_in_the_schema() {
    let s = parse("[[object]]\nmesh = { kind = \"teapot\", divisions = 6 }\n");
    // Newell's 32 patches at 6x6 quads each, two triangles a quad, less degenerate ones.
    let tris = s.objects[0].mesh.triangle_count();
    assert!(tris > 32 * 36 && tris <= 32 * 36 * 2, "{tris} triangles");
    let err = parse_err("[[object]]\nmesh = { kind = \"teapot\", divisions = 65 }\n");
    assert!(err.to_string().contains("divisions"), "{err}");
}

#[test]
fn obj_meshes_in_scenes_resolve_relative_to_the_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let scene_path = dir.join("cbox_scene.toml");
    let text = "[[object]]\nname = \"box\"\nmesh = { kind = \"obj\", file = \"cbox-area/cbox_area.obj\" }\n\
                [[object]]\nname = \"plain\"\nmesh = { kind = \"obj\", file = \"cbox-area/light.obj\" }\n\
                material = \"gold\"\ntranslate = [0, -1, 0]\n\
                [[object]]\nmesh = { kind = \"obj\", file = \"cbox-area/light.obj\", use_mtl = false }\n";
    let s = parse_scene(text, &scene_path).unwrap();
    assert_eq!(s.objects.len(), 8 + 1 + 1);
    assert_eq!(s.objects[0].name, "box/floor");
    assert_eq!(s.objects[7].name, "box/light");
    // The MTL's light material: Ke 17 12 4.
    assert_eq!(
        s.objects[7].material.front.emission,
        Vec3::new(17.0, 12.0, 4.0)
    );
    // A material in the scene overrides the MTL.
    assert_eq!(s.objects[8].material.front, preset("gold").unwrap());
    assert_eq!(s.objects[8].transform.w_axis.y, -1.0);
    // use_mtl = false: OpenGL's default material.
    assert_eq!(s.objects[9].material.front, Material::default());
}

#[test]
fn dispatch_by_extension() {
    let err = load_scene(Path::new("scenes/x.gltf")).unwrap_err();
    assert!(
        matches!(err, SceneError::Io { .. } | SceneError::Gltf { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("x.gltf"), "{err}");
    let err = load_scene(Path::new("scenes/x.blend")).unwrap_err();
    assert!(
        err.to_string().contains("unknown scene file extension"),
        "{err}"
    );
    let err = load_scene(Path::new("/nonexistent/x.toml")).unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }), "{err:?}");
}

#[test]
fn default_scene_is_the_notes_three_materials() {
    let s = default_scene();
    assert_eq!((s.settings.width, s.settings.height), (512, 512));
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.lights[0].diffuse, Vec3::ONE);
    assert_ne!(s.lights[0].position.w, 0.0, "a point light");
    // The notes' table, typed from the notes: ambient, diffuse, specular, exponent n.
    let notes = [
        (
            "black-plastic",
            [0.0, 0.0, 0.0],
            [0.01, 0.01, 0.01],
            [0.5, 0.5, 0.5],
            32.0,
        ),
        (
            "brass",
            [0.329412, 0.223529, 0.027451],
            [0.780392, 0.568627, 0.113725],
            [0.992157, 0.941176, 0.807843],
            27.8974,
        ),
        (
            "polished-silver",
            [0.23125, 0.23125, 0.23125],
            [0.2775, 0.2775, 0.2775],
            [0.773911, 0.773911, 0.773911],
            89.6,
        ),
    ];
    assert_eq!(s.objects.len(), 3);
    for (o, (name, ka, kd, ks, n)) in s.objects.iter().zip(notes) {
        assert_eq!(o.name, name);
        let m = &o.material.front;
        assert_eq!(m.ambient.to_array(), ka, "{name}");
        assert_eq!(m.diffuse.to_array(), kd, "{name}");
        assert_eq!(m.specular.to_array(), ks, "{name}");
        assert_eq!(m.shininess, n, "{name}");
    }
}
