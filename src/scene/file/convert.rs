//! Turns a parsed [`SceneFile`] into a [`Scene`]: fills OpenGL 2.1's defaults, resolves
//! materials and presets, builds meshes and transforms, and reads referenced OBJ files
//! (relative to the scene file). Problems found here name the key as the file spells it
//! (`object[1].material`); the later [`validate`](crate::scene::validate) pass names fields of
//! the loaded scene.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use glam::{EulerRot, Mat4, Quat, Vec2, Vec3, Vec4};

use super::schema::{
    CameraSpec, ColorMaterialSpec, LightSpec, MaterialRef, MaterialSpec, MeshSpec, ObjectSpec,
    RenderSpec, SceneFile, SpotFalloffSpec, TextureSpec,
};
use crate::scene::obj::{ObjOptions, load_obj_with};
use crate::scene::texture::{ColorSpace, MaterialTextures, Sampler, Texture, load_texture_image};
use crate::scene::{
    Attenuation, Camera, FacedMaterial, Light, LightModel, Material, Mesh, MetalRoughness, Object,
    RenderSettings, Scene, SceneError, Spot, SpotFalloff, presets, primitives,
};

/// Meshes larger than this many vertices are refused (a typo such as `stacks = 1000000`).
const MAX_GENERATED_VERTICES: u64 = 1 << 22;

pub fn scene_from_file(file: SceneFile, path: &Path) -> Result<Scene, SceneError> {
    let name = file.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let camera = camera(file.camera.unwrap_or_default(), path)?;
    let lights = file
        .lights
        .into_iter()
        .enumerate()
        .map(|(i, l)| light(l, i, path))
        .collect::<Result<_, _>>()?;
    let lm = file.light_model.unwrap_or_default();
    let d = LightModel::default();
    let light_model = LightModel {
        ambient: lm.ambient.map(Vec3::from_array).unwrap_or(d.ambient),
        local_viewer: lm.local_viewer.unwrap_or(d.local_viewer),
        two_sided: lm.two_sided.unwrap_or(d.two_sided),
        specular_model: lm.specular_model.unwrap_or(d.specular_model),
        lighting: lm.lighting.unwrap_or(d.lighting),
        color_control: lm.color_control.unwrap_or(d.color_control),
    };
    let mut materials = BTreeMap::new();
    for (key, spec) in &file.materials {
        let m = material(spec, &format!("materials.{key}"), path)?;
        materials.insert(key.clone(), m);
    }
    let mut objects = Vec::new();
    for (i, spec) in file.objects.into_iter().enumerate() {
        objects.extend(object(spec, i, &materials, path)?);
    }
    let settings = settings(file.render.unwrap_or_default(), path)?;
    let animation = file
        .animation
        .map(|spec| super::animation::animation(spec, &camera, path))
        .transpose()?;
    Ok(Scene {
        name,
        camera,
        lights,
        light_model,
        objects,
        settings,
        animation,
    })
}

fn camera(c: CameraSpec, path: &Path) -> Result<Camera, SceneError> {
    let look_at_given = c.eye.is_some()
        || c.target.is_some()
        || c.up.is_some()
        || c.fovy.is_some()
        || c.near.is_some()
        || c.far.is_some();
    match (c.view, c.projection) {
        (Some(view), Some(projection)) => {
            if look_at_given {
                return Err(SceneError::invalid(
                    path,
                    "camera",
                    "give either view + projection or eye/target/up/fovy/near/far, not both",
                ));
            }
            Ok(Camera::Matrices {
                view: Mat4::from_cols_array(&view),
                projection: Mat4::from_cols_array(&projection),
            })
        }
        (Some(_), None) => Err(SceneError::invalid(
            path,
            "camera.projection",
            "`view` needs `projection` too",
        )),
        (None, Some(_)) => Err(SceneError::invalid(
            path,
            "camera.view",
            "`projection` needs `view` too",
        )),
        (None, None) => {
            let Camera::LookAt {
                eye,
                target,
                up,
                fovy_deg,
                near,
                far,
            } = Camera::default()
            else {
                unreachable!("the default camera is a look-at camera")
            };
            Ok(Camera::LookAt {
                eye: c.eye.map(Vec3::from_array).unwrap_or(eye),
                target: c.target.map(Vec3::from_array).unwrap_or(target),
                up: c.up.map(Vec3::from_array).unwrap_or(up),
                fovy_deg: c.fovy.unwrap_or(fovy_deg),
                near: c.near.unwrap_or(near),
                far: c.far.unwrap_or(far),
            })
        }
    }
}

/// The `index`-th light takes `GL_LIGHT<index>`'s defaults: white for the first, black after.
fn light(l: LightSpec, index: usize, path: &Path) -> Result<Light, SceneError> {
    let d = if index == 0 {
        Light::gl_light0()
    } else {
        Light::default()
    };
    let rgb = |v: Option<[f32; 3]>, default: Vec3| v.map(Vec3::from_array).unwrap_or(default);
    let falloff = match (l.spot_falloff, l.spot_inner_cutoff) {
        (Some(SpotFalloffSpec::Gltf), inner) => SpotFalloff::Smooth {
            inner_deg: inner.unwrap_or(0.0),
        },
        (_, Some(_)) => {
            return Err(SceneError::invalid(
                path,
                format!("light[{index}].spot_inner_cutoff"),
                "an inner cone angle needs spot_falloff = \"gltf\"",
            ));
        }
        (_, None) => SpotFalloff::Exponent,
    };
    Ok(Light {
        name: l.name,
        enabled: l.enabled.unwrap_or(d.enabled),
        ambient: rgb(l.ambient, d.ambient),
        diffuse: rgb(l.diffuse, d.diffuse),
        specular: rgb(l.specular, d.specular),
        position: l.position.map(Vec4::from_array).unwrap_or(d.position),
        space: l.space.unwrap_or(d.space),
        attenuation: l
            .attenuation
            .map(|[constant, linear, quadratic]| Attenuation {
                constant,
                linear,
                quadratic,
            })
            .unwrap_or(d.attenuation),
        spot: Spot {
            direction: rgb(l.spot_direction, d.spot.direction),
            cutoff_deg: l.spot_cutoff.unwrap_or(d.spot.cutoff_deg),
            exponent: l.spot_exponent.unwrap_or(d.spot.exponent),
            falloff,
        },
    })
}

fn material(spec: &MaterialSpec, at: &str, path: &Path) -> Result<Material, SceneError> {
    let base = match (&spec.preset, &spec.metal_roughness) {
        (Some(_), Some(_)) => {
            return Err(SceneError::invalid(
                path,
                format!("{at}.metal_roughness"),
                "give either `preset` or `metal_roughness`, not both",
            ));
        }
        (Some(name), None) => presets::preset(name).ok_or_else(|| {
            SceneError::invalid(
                path,
                format!("{at}.preset"),
                format!("unknown preset `{name}` (`illum presets` lists them)"),
            )
        })?,
        (None, Some(mr)) => {
            let mr = MetalRoughness {
                base_color: mr.base_color.map(Vec3::from_array).unwrap_or(Vec3::ONE),
                metallic: mr.metallic.unwrap_or(1.0),
                roughness: mr.roughness.unwrap_or(1.0),
                specular: mr.specular.unwrap_or(1.0),
            };
            mr.check().map_err(|(key, why)| {
                SceneError::invalid(path, format!("{at}.metal_roughness.{key}"), why)
            })?;
            mr.phong(Vec3::ZERO, 1.0)
        }
        (None, None) => Material::default(),
    };
    let rgb = |v: Option<[f32; 3]>, default: Vec3| v.map(Vec3::from_array).unwrap_or(default);
    Ok(Material {
        ambient: rgb(spec.ambient, base.ambient),
        diffuse: rgb(spec.diffuse, base.diffuse),
        specular: rgb(spec.specular, base.specular),
        emission: rgb(spec.emission, base.emission),
        shininess: spec.shininess.unwrap_or(base.shininess),
        alpha: spec.alpha.unwrap_or(base.alpha),
        metal_roughness: base.metal_roughness,
        textures: textures(spec, at, path)?,
    })
}

/// The material's textures, read relative to the scene file; `None` when it names none.
fn textures(
    spec: &MaterialSpec,
    at: &str,
    path: &Path,
) -> Result<Option<Arc<MaterialTextures>>, SceneError> {
    let dir = path.parent().unwrap_or(Path::new(""));
    let load = |t: &Option<TextureSpec>, key: &str, space| -> Result<_, SceneError> {
        let Some(t) = t else { return Ok(None) };
        let field = format!("{at}.{key}");
        let image = load_texture_image(&dir.join(&t.file), space, path, &field, at)?;
        let d = Sampler::default();
        Ok(Some(Texture {
            image: Arc::new(image),
            sampler: Sampler {
                mag_filter: t.mag_filter.unwrap_or(d.mag_filter),
                min_filter: t.min_filter.unwrap_or(d.min_filter),
                wrap_s: t.wrap_s.or(t.wrap).unwrap_or(d.wrap_s),
                wrap_t: t.wrap_t.or(t.wrap).unwrap_or(d.wrap_t),
            },
            uv_set: 0,
            uv_scale: t.scale.unwrap_or([1.0, 1.0]),
            uv_offset: t.offset.unwrap_or([0.0, 0.0]),
            uv_rotation: 0.0,
        }))
    };
    if let Some(c) = spec.alpha_cutoff
        && !(0.0..=1.0).contains(&c)
    {
        return Err(SceneError::invalid(
            path,
            format!("{at}.alpha_cutoff"),
            format!("{c} is outside [0, 1]"),
        ));
    }
    let textures = MaterialTextures {
        diffuse: load(&spec.texture, "texture", ColorSpace::Srgb)?,
        emission: load(&spec.emission_texture, "emission_texture", ColorSpace::Srgb)?,
        opacity: load(&spec.opacity_texture, "opacity_texture", ColorSpace::Linear)?,
        env: spec.texture_env.unwrap_or_default(),
        alpha_cutoff: spec.alpha_cutoff,
    };
    Ok((!textures.is_empty()).then(|| Arc::new(textures)))
}

fn material_ref(
    r: &MaterialRef,
    at: &str,
    named: &BTreeMap<String, Material>,
    path: &Path,
) -> Result<Material, SceneError> {
    match r {
        MaterialRef::Named(name) => named
            .get(name)
            .cloned()
            .or_else(|| presets::preset(name))
            .ok_or_else(|| {
                SceneError::invalid(
                    path,
                    at,
                    format!("`{name}` is neither a [materials.{name}] table nor a preset"),
                )
            }),
        MaterialRef::Inline(spec) => material(spec, at, path),
    }
}

fn object(
    spec: ObjectSpec,
    index: usize,
    named: &BTreeMap<String, Material>,
    path: &Path,
) -> Result<Vec<Object>, SceneError> {
    let at = format!("object[{index}]");
    let name = spec
        .name
        .clone()
        .unwrap_or_else(|| format!("object{index}"));
    let front = spec
        .material
        .as_ref()
        .map(|r| material_ref(r, &format!("{at}.material"), named, path))
        .transpose()?;
    let back = spec
        .back_material
        .as_ref()
        .map(|r| material_ref(r, &format!("{at}.back_material"), named, path))
        .transpose()?;
    let faced = |front: Material| FacedMaterial {
        back: back.clone().unwrap_or_else(|| front.clone()),
        front,
    };
    let transform = transform(&spec, &at, path)?;
    let make = |name: String, mesh: Mesh, front: Material| Object {
        name,
        mesh: Arc::new(mesh),
        material: faced(front),
        transform,
        shading: spec.shading,
    };
    let mesh_at = format!("{at}.mesh");
    if let MeshSpec::Obj {
        file,
        use_mtl,
        crease,
    } = &spec.mesh
    {
        let file_path = path.parent().unwrap_or(Path::new("")).join(file);
        let options = ObjOptions {
            use_mtl: use_mtl.unwrap_or(true) && front.is_none(),
            crease_deg: crease.unwrap_or(crate::scene::obj::DEFAULT_CREASE_DEG),
        };
        if !(0.0..=180.0).contains(&options.crease_deg) {
            return Err(SceneError::invalid(
                path,
                format!("{mesh_at}.crease"),
                "crease angle must be in [0, 180] degrees",
            ));
        }
        let shapes = load_obj_with(&file_path, options)?;
        if shapes.is_empty() {
            return Err(SceneError::invalid(
                path,
                format!("{mesh_at}.file"),
                format!("{} has no shapes", file_path.display()),
            ));
        }
        return Ok(shapes
            .into_iter()
            .map(|s| {
                let m = front.clone().or(s.material).unwrap_or_default();
                make(format!("{name}/{}", s.name), s.mesh, m)
            })
            .collect());
    }
    let mesh = builtin_mesh(&spec.mesh, &mesh_at, path)?;
    Ok(vec![make(name, mesh, front.unwrap_or_default())])
}

fn builtin_mesh(spec: &MeshSpec, at: &str, path: &Path) -> Result<Mesh, SceneError> {
    let positive = |x: Option<f32>, default: f32, key: &str| -> Result<f32, SceneError> {
        let x = x.unwrap_or(default);
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(SceneError::invalid(
                path,
                format!("{at}.{key}"),
                format!("{x} must be a finite number > 0"),
            ))
        }
    };
    let count = |x: Option<u32>, default: u32, min: u32, key: &str| -> Result<u32, SceneError> {
        let x = x.unwrap_or(default);
        if x >= min {
            Ok(x)
        } else {
            Err(SceneError::invalid(
                path,
                format!("{at}.{key}"),
                format!("{x} is less than {min}"),
            ))
        }
    };
    let limit = |vertices: u64| {
        if vertices > MAX_GENERATED_VERTICES {
            Err(SceneError::invalid(
                path,
                at,
                format!("{vertices} vertices is more than {MAX_GENERATED_VERTICES}"),
            ))
        } else {
            Ok(())
        }
    };
    Ok(match *spec {
        MeshSpec::Sphere {
            stacks,
            slices,
            radius,
            theta_min,
        } => {
            let (st, sl) = (
                count(stacks, 32, 2, "stacks")?,
                count(slices, 64, 3, "slices")?,
            );
            limit((st as u64 + 1) * (sl as u64 + 1))?;
            let theta_min = theta_min.unwrap_or(0.0);
            if !(0.0..180.0).contains(&theta_min) {
                return Err(SceneError::invalid(
                    path,
                    format!("{at}.theta_min"),
                    format!("{theta_min}° is outside [0, 180)"),
                ));
            }
            let radius = positive(radius, 1.0, "radius")?;
            primitives::open_sphere(st, sl, radius, theta_min)
        }
        MeshSpec::Icosphere {
            subdivisions,
            radius,
        } => {
            let n = subdivisions.unwrap_or(3);
            if n > 8 {
                return Err(SceneError::invalid(
                    path,
                    format!("{at}.subdivisions"),
                    format!("{n} is more than 8"),
                ));
            }
            primitives::icosphere(n, positive(radius, 1.0, "radius")?)
        }
        MeshSpec::Plane {
            cells_x,
            cells_z,
            size,
        } => {
            let (cx, cy) = (
                count(cells_x, 1, 1, "cells_x")?,
                count(cells_z, 1, 1, "cells_z")?,
            );
            limit((cx as u64 + 1) * (cy as u64 + 1))?;
            primitives::plane(cx, cy, positive(size, 2.0, "size")?)
        }
        MeshSpec::Cube { size } => primitives::cube(positive(size, 2.0, "size")?),
        MeshSpec::Cylinder {
            segments,
            radius,
            height,
            capped,
        } => {
            let s = count(segments, 32, 3, "segments")?;
            limit(4 * (s as u64 + 1))?;
            primitives::cylinder(
                s,
                positive(radius, 1.0, "radius")?,
                positive(height, 2.0, "height")?,
                capped.unwrap_or(true),
            )
        }
        MeshSpec::Teapot { divisions } => {
            let divisions = count(divisions, 8, 1, "divisions")?;
            if divisions > 64 {
                return Err(SceneError::invalid(
                    path,
                    format!("{at}.divisions"),
                    format!("{divisions} is more than 64"),
                ));
            }
            crate::scene::teapot::teapot(divisions)
        }
        MeshSpec::Triangles {
            ref positions,
            ref normals,
            ref uvs,
            ref colors,
            ref indices,
        } => {
            limit(positions.len() as u64)?;
            let vec3s = |v: &[[f32; 3]]| v.iter().copied().map(Vec3::from_array).collect();
            Mesh {
                positions: vec3s(positions),
                normals: vec3s(normals),
                uvs: uvs
                    .as_ref()
                    .map(|uvs| uvs.iter().copied().map(Vec2::from_array).collect()),
                colors: colors
                    .as_ref()
                    .map(|c| c.iter().copied().map(Vec4::from_array).collect()),
                indices: indices.clone(),
            }
        }
        MeshSpec::Obj { .. } => unreachable!("OBJ meshes are loaded by `object`"),
    })
}

fn transform(spec: &ObjectSpec, at: &str, path: &Path) -> Result<Mat4, SceneError> {
    if let Some(m) = spec.matrix {
        if spec.translate.is_some() || spec.rotate.is_some() || spec.scale.is_some() {
            return Err(SceneError::invalid(
                path,
                format!("{at}.matrix"),
                "give either `matrix` or translate/rotate/scale, not both",
            ));
        }
        return Ok(Mat4::from_cols_array(&m));
    }
    let rotation = match &spec.rotate {
        None => Quat::IDENTITY,
        Some(r) => match (r.axis, r.angle, r.euler) {
            (Some(axis), Some(angle), None) => {
                let axis = Vec3::from_array(axis);
                let unit = axis.normalize_or_zero();
                if unit == Vec3::ZERO || !unit.is_finite() {
                    return Err(SceneError::invalid(
                        path,
                        format!("{at}.rotate.axis"),
                        "zero-length rotation axis",
                    ));
                }
                Quat::from_axis_angle(unit, angle.to_radians())
            }
            (None, None, Some([x, y, z])) => {
                // Extrinsic X, then Y, then Z: R = Rz · Ry · Rx.
                Quat::from_euler(
                    EulerRot::ZYX,
                    z.to_radians(),
                    y.to_radians(),
                    x.to_radians(),
                )
            }
            _ => {
                return Err(SceneError::invalid(
                    path,
                    format!("{at}.rotate"),
                    "give either `axis` and `angle` or `euler`",
                ));
            }
        },
    };
    let scale = spec
        .scale
        .map(|s| Vec3::from_array(s.0))
        .unwrap_or(Vec3::ONE);
    let translate = spec.translate.map(Vec3::from_array).unwrap_or(Vec3::ZERO);
    Ok(Mat4::from_scale_rotation_translation(
        scale, rotation, translate,
    ))
}

fn settings(r: RenderSpec, path: &Path) -> Result<RenderSettings, SceneError> {
    let d = RenderSettings::default();
    let background = match r.background.as_deref() {
        None => d.background,
        Some(&[r, g, b]) => Vec4::new(r, g, b, 1.0),
        Some(&[r, g, b, a]) => Vec4::new(r, g, b, a),
        Some(other) => {
            return Err(SceneError::invalid(
                path,
                "render.background",
                format!("{} numbers; expected RGB (3) or RGBA (4)", other.len()),
            ));
        }
    };
    Ok(RenderSettings {
        width: r.width.unwrap_or(d.width),
        height: r.height.unwrap_or(d.height),
        background,
        shading: r.shading.unwrap_or(d.shading),
        flat_source: r.flat_source.unwrap_or(d.flat_source),
        cull_face: r.cull_face.or(d.cull_face),
        front_face: r.front_face.unwrap_or(d.front_face),
        normalize: r.normalize.unwrap_or(d.normalize),
        rescale_normal: r.rescale_normal.unwrap_or(d.rescale_normal),
        color_material: r.color_material.map(ColorMaterialSpec::resolve),
        samples_per_pixel: r.spp.unwrap_or(d.samples_per_pixel),
        max_depth: r.max_depth.unwrap_or(d.max_depth),
        seed: r.seed.unwrap_or(d.seed),
        time_budget_s: r.time_budget.or(d.time_budget_s),
        target_error: r.target_error.or(d.target_error),
    })
}
