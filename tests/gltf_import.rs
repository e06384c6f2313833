//! glTF import checked against the numbers written in hand-made files (tests/data/gltf/), not
//! against the importer's own output. Expected values are worked out in the comments.

mod gltf_support;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use illum::scene::{Camera, SpotFalloff, load_gltf};
use serde_json::{Value, json};

use gltf_support::*;

#[test]
fn point_light_candela_becomes_watts_per_steradian() {
    let scene = base();
    let light = scene
        .lights
        .iter()
        .find(|l| l.name.as_deref() == Some("blender_50W_point"))
        .unwrap();
    // 2717.57 cd / 683 lm/W = 3.97887 W/sr of radiant intensity, which a light colour I gives
    // as π·I: I = 3.97887/π = 1.266515, times colour (1, 0.5, 0.25).
    let expected = Vec3::new(1.266514, 0.633257, 0.316629);
    assert!(close(light.diffuse, expected, 1e-4), "{}", light.diffuse);
    assert_eq!(light.specular, light.diffuse);
    assert_eq!(light.ambient, Vec3::ZERO);
    // Node "lamp_point" at (0, 4, 0); inverse-square falloff.
    assert_eq!(light.position, Vec4::new(0.0, 4.0, 0.0, 1.0));
    let att = light.attenuation;
    assert_eq!((att.constant, att.linear, att.quadratic), (0.0, 0.0, 1.0));
    assert!(!light.is_spot());
}

#[test]
fn spot_light_cone_keeps_gltf_falloff() {
    let scene = base();
    let spot = scene
        .lights
        .iter()
        .find(|l| l.name.as_deref() == Some("spot_15_30"))
        .unwrap();
    assert!(spot.is_spot());
    // 683 cd → 1 W/sr = π·(1/π); node at (2, 3, 0) rotated −90° about x: its −Z points down −Y.
    assert!(close(
        spot.diffuse,
        Vec3::splat(std::f32::consts::FRAC_1_PI),
        1e-6
    ));
    assert!(close(
        spot.position.truncate(),
        Vec3::new(2.0, 3.0, 0.0),
        1e-6
    ));
    assert_eq!(spot.position.w, 1.0);
    assert!(
        close(spot.spot.direction, Vec3::NEG_Y, 1e-6),
        "{}",
        spot.spot.direction
    );
    // outerConeAngle 0.5235988 rad = 30°.
    assert!(
        (spot.spot.cutoff_deg - 30.0).abs() < 1e-4,
        "{}",
        spot.spot.cutoff_deg
    );
    // innerConeAngle 0.2617994 rad = 15°: glTF's own falloff, no OpenGL exponent.
    let SpotFalloff::Smooth { inner_deg } = spot.spot.falloff else {
        panic!("{:?}", spot.spot.falloff)
    };
    assert!((inner_deg - 15.0).abs() < 1e-4, "{inner_deg}");
    assert_eq!(spot.spot.exponent, 0.0);
}

#[test]
fn directional_light_lux_and_direction() {
    let scene = base();
    let sun = scene
        .lights
        .iter()
        .find(|l| l.name.as_deref() == Some("sun_1W"))
        .unwrap();
    // 683 lx → 1 W/m² = π·(1/π); the node's −Z is −Y, so the light comes from +Y: position
    // (0, 1, 0, 0).
    assert!(close(
        sun.diffuse,
        Vec3::splat(std::f32::consts::FRAC_1_PI),
        1e-6
    ));
    assert!(sun.is_directional());
    assert!(
        close(sun.position.truncate(), Vec3::Y, 1e-6),
        "{}",
        sun.position
    );
    assert_eq!(scene.lights.len(), 3);
}

#[test]
fn camera_from_its_node() {
    let scene = base();
    // Node at (0, 1, 10) rotated +90° about y: looking down −Z turns into looking down −X.
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        near,
        far,
    } = scene.camera
    else {
        panic!("expected a LookAt camera, got {:?}", scene.camera);
    };
    assert!(close(eye, Vec3::new(0.0, 1.0, 10.0), 1e-6));
    assert!(close(target, Vec3::new(-1.0, 1.0, 10.0), 1e-6), "{target}");
    assert!(close(up, Vec3::Y, 1e-6));
    assert!((fovy_deg - 45.0).abs() < 1e-4);
    assert_eq!((near, far), (0.1, 100.0));
    // aspectRatio 1.5 with the default width 512: height round(512 / 1.5) = 341.
    assert_eq!((scene.settings.width, scene.settings.height), (512, 341));
}

#[test]
fn node_transforms_compose_down_the_tree() {
    let scene = base();
    // root = T(1,2,3)·S(2); child = T(0,0,−1)·R_y(90°); grandchild = T(1,0,0); R_y(90°) x = −z.
    // child's vertex (1,0,0): R → (0,0,−1), + (0,0,−1) → (0,0,−2), root → (1,2,3) + 2·(0,0,−2).
    let child = object(&scene, "child");
    let p = child.transform.transform_point3(Vec3::X);
    assert!(close(p, Vec3::new(1.0, 2.0, -1.0), 1e-5), "{p}");
    assert!(close(
        child.transform.transform_point3(Vec3::ZERO),
        Vec3::new(1.0, 2.0, 1.0),
        1e-5
    ));
    // grandchild's vertex (1,0,0): (2,0,0) in child → (0,0,−2) + (0,0,−1),
    // then root: (1,2,3) + 2·(0,0,−3).
    let grandchild = object(&scene, "grandchild");
    let p = grandchild.transform.transform_point3(Vec3::X);
    assert!(close(p, Vec3::new(1.0, 2.0, -3.0), 1e-5), "{p}");
    // instance = root · T(−3,0,0): origin (1,2,3) + 2·(−3,0,0).
    let instance = object(&scene, "instance");
    let origin = instance.transform.transform_point3(Vec3::ZERO);
    assert!(close(origin, Vec3::new(-5.0, 2.0, 3.0), 1e-5), "{origin}");
    let flat = object(&scene, "flat");
    assert_eq!(
        flat.transform,
        Mat4::from_translation(Vec3::new(0.0, 0.0, 5.0))
    );
    assert_eq!(scene.objects.len(), 4);
}

#[test]
fn shared_meshes_are_instanced_not_copied() {
    let scene = base();
    let (child, instance) = (object(&scene, "child"), object(&scene, "instance"));
    assert!(Arc::ptr_eq(&child.mesh, &instance.mesh));
    assert!(!Arc::ptr_eq(
        &child.mesh,
        &object(&scene, "grandchild").mesh
    ));
    let mesh = &child.mesh;
    assert_eq!(mesh.indices, vec![[0, 1, 2]]);
    assert_eq!(mesh.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(mesh.normals, vec![Vec3::Z; 3]);
    let uvs = mesh.uvs.as_ref().expect("TEXCOORD_0");
    assert_eq!(uvs, &vec![Vec2::ZERO, Vec2::X, Vec2::Y]);
    assert!(object(&scene, "grandchild").mesh.uvs.is_none());
}

#[test]
fn pbr_material_maps_to_phong() {
    let scene = base();
    let m = &object(&scene, "child").material.front;
    // base (1, 0.766, 0.336), metallic 0.25: diffuse = base·0.75·(1 − 0.04), the share the
    // dielectric layer leaves at normal incidence, = (0.72, 0.55152, 0.24192).
    assert!(
        close(m.diffuse, Vec3::new(0.72, 0.55152, 0.24192), 1e-6),
        "{}",
        m.diffuse
    );
    assert_eq!(m.ambient, m.diffuse);
    // specular = 0.04·0.75 + base·0.25 = (0.28, 0.2215, 0.114).
    assert!(
        close(m.specular, Vec3::new(0.28, 0.2215, 0.114), 1e-6),
        "{}",
        m.specular
    );
    // roughness 0.5: α = 0.25, n = 2/0.0625 − 2 = 30.
    assert!((m.shininess - 30.0).abs() < 1e-4, "{}", m.shininess);
    // The definition itself travels beside its Phong reading, for the path tracer.
    assert_eq!(
        m.metal_roughness,
        Some(illum::scene::MetalRoughness {
            base_color: Vec3::new(1.0, 0.766, 0.336),
            metallic: 0.25,
            roughness: 0.5,
            specular: 1.0,
        })
    );
    // emissive (0.1, 0.2, 0.3) × strength 5.
    assert!(
        close(m.emission, Vec3::new(0.5, 1.0, 1.5), 1e-6),
        "{}",
        m.emission
    );
    // BLEND keeps base alpha 0.5; doubleSided turns on two-sided lighting with back = front.
    assert_eq!(m.alpha, 0.5);
    assert_eq!(object(&scene, "child").material.back, *m);
    assert!(scene.light_model.two_sided);
}

#[test]
fn extras_give_exact_phong_values() {
    let scene = base();
    let m = &object(&scene, "grandchild").material.front;
    assert_eq!(m.ambient, Vec3::new(0.329412, 0.223529, 0.027451));
    assert_eq!(m.diffuse, Vec3::new(0.780392, 0.568627, 0.113725));
    assert_eq!(m.specular, Vec3::new(0.992157, 0.941176, 0.807843));
    assert_eq!(m.shininess, 27.8974);
    // Not in extras: emission from the (absent) emissive factor, alpha from OPAQUE.
    assert_eq!((m.emission, m.alpha), (Vec3::ZERO, 1.0));
    // Exact Phong values make a Phong material: the path tracer reads them, not glTF's BSDF.
    assert_eq!(m.metal_roughness, None);
}

#[test]
fn missing_normals_are_flat_and_missing_material_is_opengl_default() {
    let scene = base();
    let flat = object(&scene, "flat");
    // The triangle (0,0,0), (1,0,0), (0,1,0) faces +z.
    assert!(
        flat.mesh.normals.iter().all(|&n| n == Vec3::Z),
        "{:?}",
        flat.mesh.normals
    );
    assert_eq!(flat.material, illum::scene::FacedMaterial::default());
}

#[test]
fn glb_with_strip_matrix_and_orthographic_camera() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("quad.glb");
    std::fs::write(&path, quad_glb()).unwrap();
    let scene = load_gltf(&path).unwrap();
    assert_eq!(scene.name, "quad");
    let quad = object(&scene, "quad");
    // Strip 0,1,2,3 → (0,1,2) and (2,1,3) (glTF's strip order), both facing +z.
    assert_eq!(quad.mesh.indices, vec![[0, 1, 2], [2, 1, 3]]);
    assert!(quad.mesh.normals.iter().all(|&n| n == Vec3::Z));
    // Column-major matrix: scale 2, translation (4, 5, 6); vertex (1,1,0) → (6, 7, 6).
    let p = quad.transform.transform_point3(Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(p, Vec3::new(6.0, 7.0, 6.0));
    // metallic 1: diffuse 0, specular = base; roughness 0 is clamped to α = 0.01 → n = 19998.
    let m = &quad.material.front;
    assert_eq!(m.diffuse, Vec3::ZERO);
    assert!(close(m.specular, Vec3::splat(0.9), 1e-6));
    assert!((m.shininess - 19998.0).abs() < 0.5, "{}", m.shininess);
    assert!(!scene.light_model.two_sided);
    // glTF's orthographic matrix: 1/xmag, 1/ymag, 2/(n−f) = −0.2105263, (f+n)/(n−f) = −1.1052632.
    let Camera::Matrices { view, projection } = scene.camera else {
        panic!("orthographic camera → explicit matrices");
    };
    assert_eq!(projection.x_axis.x, 0.5);
    assert_eq!(projection.y_axis.y, 1.0);
    assert!((projection.z_axis.z + 0.2105263).abs() < 1e-6);
    assert!((projection.w_axis.z + 1.1052632).abs() < 1e-6);
    // Camera at (0, 0, 3) looking down −z: the view matrix moves the world by −3 in z.
    assert!(close(
        view.transform_point3(Vec3::ZERO),
        Vec3::new(0.0, 0.0, -3.0),
        1e-6
    ));
}

#[test]
fn external_buffer_resolves_next_to_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut json: Value =
        serde_json::from_str(&std::fs::read_to_string(data("lights_camera.gltf")).unwrap())
            .unwrap();
    let uri = json["buffers"][0]["uri"].as_str().unwrap().to_string();
    let bytes = base64_decode(uri.split_once(";base64,").unwrap().1);
    std::fs::write(dir.path().join("tri data.bin"), bytes).unwrap();
    json["buffers"][0]["uri"] = json!("tri%20data.bin");
    let path = dir.path().join("external.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let scene = load_gltf(&path).unwrap();
    assert_eq!(object(&scene, "child").mesh.positions[1], Vec3::X);
}

#[test]
fn light_range_is_ignored_not_applied() {
    // The base file's point light has range 10; at any distance the factor is still 1/d².
    let scene = base();
    let light = &scene.lights[0];
    assert_eq!(light.attenuation.factor(20.0), 1.0 / 400.0);
}

#[test]
fn lights_inherit_their_parents_transforms() {
    // Move the spot onto a new node T(0,1,0) under "child" (world T(1,2,1)·S(2)·R_y(90°)):
    // position (1,2,1) + 2·(0,1,0) = (1,4,1); direction R_y(90°)·(0,0,−1) = (−1,0,0).
    let scene = load_edited(|j| {
        j["nodes"][6]["extensions"] = json!({});
        j["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"name": "held", "translation": [0.0, 1.0, 0.0],
                         "extensions": {"KHR_lights_punctual": {"light": 1}}}));
        j["nodes"][1]["children"] = json!([3, 9]);
    })
    .unwrap();
    let spot = scene.lights.iter().find(|l| l.is_spot()).unwrap();
    assert!(
        close(spot.position.truncate(), Vec3::new(1.0, 4.0, 1.0), 1e-5),
        "{}",
        spot.position
    );
    assert!(
        close(spot.spot.direction, Vec3::NEG_X, 1e-5),
        "{}",
        spot.spot.direction
    );
}

#[test]
fn a_missing_texture_image_names_the_material_and_the_file() {
    let (field, message) = invalid_field(load_edited(|j| {
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
        j["textures"] = json!([{"source": 0}]);
        j["images"] = json!([{"uri": "not_there.png"}]);
    }));
    assert_eq!(field, "materials[0].pbrMetallicRoughness.baseColorTexture");
    assert!(message.contains("images[0]"), "{message}");
    assert!(message.contains("not_there.png"), "{message}");
}

#[test]
fn roughness_one_gives_shininess_zero() {
    use illum::scene::gltf_import::{pbr_to_phong, shininess_from_roughness};
    assert_eq!(shininess_from_roughness(1.0), 0.0);
    // roughness 0.5 → α = 0.25 → n = 30; roughness √0.1 → α = 0.1 → n = 198.
    assert!((shininess_from_roughness(0.5) - 30.0).abs() < 1e-4);
    assert!((shininess_from_roughness(0.1f32.sqrt()) - 198.0).abs() < 1e-2);
    let m = pbr_to_phong(Vec3::new(0.5, 0.5, 0.5), 0.0, 1.0, Vec3::ZERO, 1.0);
    assert_eq!(
        (m.diffuse, m.specular, m.shininess),
        (Vec3::splat(0.48), Vec3::splat(0.04), 0.0)
    );
    // Energy-conserving: a white dielectric's two lobes sum to 1, not 1.04.
    let white = pbr_to_phong(Vec3::ONE, 0.0, 1.0, Vec3::ZERO, 1.0);
    assert_eq!(white.diffuse + white.specular, Vec3::ONE);
}
