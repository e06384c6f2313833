//! [`Renderer::upload`]: a scene's enabled lights in eye space, the lights each object can
//! reach, its per-object data and shader variant, and its vertices, indices and textures
//! through the mesh and texture caches.

use ash::vk;

use super::super::cluster_lights::{self, LightDraw, ObjectFrame};
use super::super::cull::{self, HiddenFaces};
use super::super::cull_state::Culling;
use super::super::culled_clusters;
use super::super::cutout;
use super::super::error::{RasterError, VkContext};
use super::super::gpu_scene::{self, GpuObject, GpuScene, LIGHT_FLOATS, OBJECT_FLOATS};
use super::super::light_reach::{self, LightRuns, Sphere};
use super::super::memory::Buffer;
use super::super::mesh_cache::Layout;
use super::super::prelit::{self, PrelitPass};
use super::super::texture;
use super::super::variant::Variant;
use super::super::vertex_words::VertexTextures;
use super::Renderer;
use crate::scene::{FlatSource, Scene, SceneFeatures, Shading};

/// The uniform window of the UNIFORM_LIGHTS variants: MAX_UNIFORM_LIGHTS rows of 96 bytes.
const LIGHT_WINDOW_BYTES: u64 = prelit::MAX_UNIFORM_LIGHTS as u64 * LIGHT_FLOATS as u64 * 4;

impl Renderer {
    /// Uploads a scene: enabled lights in eye space, object data, vertices and indices.
    pub fn upload(&mut self, scene: &Scene) -> Result<GpuScene, RasterError> {
        let s = &scene.settings;
        if s.width == 0 || s.height == 0 {
            return Err(RasterError::Scene {
                scene: scene.name.clone(),
                field: "settings.width/height".into(),
                message: format!("image size {}x{} is empty", s.width, s.height),
            });
        }
        let features = scene.features();
        let view = scene.camera.view();
        let projection = scene.camera.projection(s.aspect()).as_dmat4();
        let lights = gpu_scene::pack_lights(scene);
        let light_count = (lights.len() / LIGHT_FLOATS) as u32;
        let mut runs = LightRuns::new(&lights);
        // Only a point spotlight's reach depends on where the object is.
        let point_spots =
            self.opts.cull_lights && lights.chunks(LIGHT_FLOATS).any(light_reach::needs_sphere);
        let mut object_words = Vec::with_capacity(scene.objects.len() * OBJECT_FLOATS);
        let mut objects = Vec::with_capacity(scene.objects.len());
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let mut textures = Vec::new();
        self.meshes.begin();
        self.textures.begin();
        for (i, object) in scene.objects.iter().enumerate() {
            self.meshes.check(&object.mesh, || {
                gpu_scene::check_mesh(scene, i, &object.mesh)
            })?;
            let normals = gpu_scene::NormalState {
                normalize: s.normalize,
                rescale: s.rescale_normal,
            };
            let shading = object.shading.unwrap_or(s.shading);
            // Per-pixel positions stay on their triangle, in the bounds, except under MSAA,
            // which interpolates at the pixel's centre even where only a sample is covered.
            let bounded = point_spots && !(shading == Shading::Phong && self.opts.msaa > 1);
            let modelview = view.as_dmat4() * object.transform.as_dmat4();
            let sphere = bounded
                .then(|| self.meshes.bounds(&object.mesh))
                .flatten()
                .and_then(|b| Sphere::around(b, modelview));
            let kept = if self.opts.cull_lights {
                runs.kept(|row| light_reach::reaches(row, sphere))
            } else {
                (0..light_count).collect()
            };
            let (first_light, object_lights) = runs.run_of(&kept);
            gpu_scene::pack_object(
                object,
                view.as_dmat4(),
                projection,
                normals,
                first_light,
                &mut object_words,
            );
            // Specular code only for objects whose materials have some (on a visible face).
            let mut object_features = features.clone();
            let m = &object.material;
            object_features.specular &=
                m.front.has_specular() || (scene.light_model.two_sided && m.back.has_specular());
            // OpenGL binds one texture per draw: the front material's diffuse texture.
            // The opacity texture, like the tracer's cut-out, is the front material's too.
            let front_textures = m.front.textures.as_deref();
            let uv_textures = VertexTextures {
                diffuse: front_textures.and_then(|t| t.diffuse.as_ref()),
                opacity: front_textures.and_then(|t| t.opacity.as_ref()),
            };
            let diffuse = uv_textures.diffuse;
            object_features.textures = diffuse.is_some();
            object_features.vertex_colors = SceneFeatures::reads_vertex_colors(scene, object);
            if object_lights == 0
                && !(object_features.textures && object_features.separate_specular)
            {
                // Code that runs only per light: none of it is needed, and lavapipe runs a
                // loop's body once (masked) even for no iterations, so leave it out. (The
                // separate specular colour also changes the colour sum after texturing.)
                object_features.spot_lights = 0;
                object_features.attenuation = false;
                object_features.specular = false;
            }
            let variant = Variant::select(
                &object_features,
                shading,
                s.flat_source,
                self.opts.aovs,
                self.opts.all_features,
            )
            .with_opacity(uv_textures.opacity.is_some())
            .with_prelit(prelit::wanted(
                self.opts.compute_lighting,
                object.mesh.positions.len(),
                object_lights,
            ))
            .with_uniform_lights(object_lights <= prelit::MAX_UNIFORM_LIGHTS);
            // Only the FLAT_FACE variant reads the centroid attribute: unlit, flat face-normal
            // shading draws the plain layout its pipeline expects.
            let flat_source = match s.flat_source {
                FlatSource::FaceNormal if !variant.face_normal() => FlatSource::LastVertex,
                source => source,
            };
            let layout = Layout::new(
                shading,
                flat_source,
                s.normalize,
                uv_textures,
                object_features.vertex_colors && object.mesh.colors.is_some(),
            );
            let cutout = cutout::object_cutout(scene, object);
            // Through a cut-out's holes the object's own hidden faces can show.
            let cull = self.opts.cull_hidden_faces && !cutout.has_holes;
            let (mesh, shape) =
                self.meshes
                    .get(&self.ctx, &object.mesh, layout, uv_textures, cull)?;
            for (is_opacity, t) in [(false, diffuse), (true, uv_textures.opacity)] {
                let Some(t) = t else { continue };
                let gpu = self.textures.get(
                    &self.ctx,
                    self.command_buffer,
                    self.fence,
                    &t.image,
                    &t.sampler,
                )?;
                textures.push((i, is_opacity, gpu));
            }
            let mvp = gpu_scene::model_view_projection(object, view.as_dmat4(), projection);
            let hidden = match shape {
                Some(shape) => cull::hidden_faces_of(&object.mesh, &shape, mvp),
                None => HiddenFaces::None,
            };
            let culling = Culling::new(hidden, cutout.cull, s.front_face);
            let index_count = if cutout.nothing_left { 0 } else { mesh.len };
            // Clusters the rasteriser would cull whole are not drawn (see culled_clusters).
            let culled = culling
                .culled_winding()
                .filter(|_| self.opts.cull_clusters && index_count > 0 && layout.follows_order())
                .and_then(|ccw_culled| {
                    let faces = self.meshes.face_clusters(&object.mesh)?;
                    let view = culled_clusters::View {
                        mvp,
                        width: s.width,
                        height: s.height,
                        ccw_culled,
                        sub_pixel_bits: self.ctx.sub_pixel_bits,
                    };
                    let visible = culled_clusters::visible(&faces, &view)?;
                    visible.contains(&false).then_some((faces, visible))
                });
            let visible = culled.as_ref().map(|(_, v)| v.as_slice());
            let whole = LightDraw {
                first_index: 0,
                index_count,
                first_light,
                light_count: object_lights,
            };
            // Per-pixel lighting with several lights: each cluster of triangles drawn with the
            // lights that reach some pixel of it (not under MSAA, see cluster_lights).
            let clustered = self.opts.cull_lights
                && shading == Shading::Phong
                && self.opts.msaa == 1
                && object_lights >= 2
                && index_count > 0;
            let clusters = clustered
                .then(|| self.meshes.clusters(&object.mesh))
                .flatten();
            let draws = match clusters {
                Some(clusters) => {
                    let rows = runs.words[first_light as usize * LIGHT_FLOATS..]
                        [..object_lights as usize * LIGHT_FLOATS]
                        .to_vec();
                    let frame = ObjectFrame {
                        modelview,
                        two_sided: scene.light_model.two_sided,
                    };
                    cluster_lights::draws(
                        &clusters,
                        index_count,
                        &rows,
                        &kept,
                        &frame,
                        visible,
                        |k| runs.run_of(k),
                    )
                }
                None => match visible {
                    Some(v) => culled_clusters::draws(v, index_count, whole),
                    None => vec![whole],
                },
            };
            let lit_groups = culled
                .as_ref()
                .filter(|_| variant.prelit())
                .map(|(faces, v)| culled_clusters::lit_groups(faces, v));
            objects.push(GpuObject {
                variant,
                texture: None,
                opacity: None,
                texture_env: front_textures.map_or(0, |t| texture::env_code(t.env)),
                alpha_cutoff: front_textures.and_then(|t| t.alpha_cutoff).unwrap_or(-1.0),
                hidden,
                culling,
                index_count,
                light_count: object_lights,
                draws,
                lit_groups,
                mesh,
            });
        }
        self.meshes.finish();
        self.textures.finish();
        let vertices: Vec<usize> = scene
            .objects
            .iter()
            .map(|o| o.mesh.positions.len())
            .collect();
        let prelit = PrelitPass::new(
            &self.ctx,
            &self.pipelines,
            &objects,
            &vertices,
            &mut object_words,
            &runs.words,
        )?;
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
        // Zero rows after the last run, so that a uniform window of MAX_UNIFORM_LIGHTS rows
        // bound at any run lies inside the buffer.
        let mut light_words = bits(&runs.words);
        light_words.resize(
            light_words.len() + prelit::MAX_UNIFORM_LIGHTS as usize * LIGHT_FLOATS,
            0,
        );
        let lights = Buffer::with_words(
            &self.ctx,
            "lights",
            &light_words,
            storage | vk::BufferUsageFlags::UNIFORM_BUFFER,
        )?;
        let objects_buffer =
            Buffer::with_words(&self.ctx, "objects", &bits(&object_words), storage)?;
        let d = &self.ctx.device;
        let textured = textures.len() as u32;
        let mut sizes = vec![
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 3,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                descriptor_count: 1,
            },
        ];
        if textured > 0 {
            for ty in [
                vk::DescriptorType::SAMPLED_IMAGE,
                vk::DescriptorType::SAMPLER,
            ] {
                sizes.push(vk::DescriptorPoolSize {
                    ty,
                    descriptor_count: textured,
                });
            }
        }
        // SAFETY: valid create infos; the pool is destroyed by GpuScene's Drop.
        let descriptor_pool = unsafe {
            d.create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(1 + textured)
                    .pool_sizes(&sizes),
                None,
            )
        }
        .call("vkCreateDescriptorPool")?;
        let set_layouts = [self.pipelines.set_layout];
        let allocated = unsafe {
            d.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(descriptor_pool)
                    .set_layouts(&set_layouts),
            )
        };
        let descriptor_set = match allocated {
            Ok(sets) => sets[0],
            Err(e) => {
                unsafe { d.destroy_descriptor_pool(descriptor_pool, None) };
                return Err(RasterError::Vulkan {
                    call: "vkAllocateDescriptorSets",
                    result: e,
                });
            }
        };
        let infos = [&lights, &objects_buffer].map(|b| {
            [vk::DescriptorBufferInfo {
                buffer: b.buffer,
                offset: 0,
                range: vk::WHOLE_SIZE,
            }]
        });
        let writes = [0, 1].map(|i| {
            vk::WriteDescriptorSet::default()
                .dst_set(descriptor_set)
                .dst_binding(i as u32)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&infos[i])
        });
        let window = [vk::DescriptorBufferInfo {
            buffer: lights.buffer,
            offset: 0,
            range: LIGHT_WINDOW_BYTES,
        }];
        let window_write = vk::WriteDescriptorSet::default()
            .dst_set(descriptor_set)
            .dst_binding(3)
            .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
            .buffer_info(&window);
        unsafe { d.update_descriptor_sets(&[writes[0], writes[1], window_write], &[]) };
        if let Some(p) = &prelit {
            p.write_scene_set(descriptor_set);
        }
        if textured > 0 {
            let layouts = vec![self.pipelines.texture_set_layout; textured as usize];
            let allocated = unsafe {
                d.allocate_descriptor_sets(
                    &vk::DescriptorSetAllocateInfo::default()
                        .descriptor_pool(descriptor_pool)
                        .set_layouts(&layouts),
                )
            };
            let sets = match allocated {
                Ok(sets) => sets,
                Err(e) => {
                    unsafe { d.destroy_descriptor_pool(descriptor_pool, None) };
                    return Err(RasterError::Vulkan {
                        call: "vkAllocateDescriptorSets",
                        result: e,
                    });
                }
            };
            for ((i, is_opacity, gpu), set) in textures.into_iter().zip(sets) {
                texture::write_set(d, set, &gpu);
                let o = &mut objects[i];
                let slot = if is_opacity {
                    &mut o.opacity
                } else {
                    &mut o.texture
                };
                *slot = Some((gpu, set));
            }
        }
        let a = scene.light_model.ambient;
        Ok(GpuScene {
            ctx: self.ctx.clone(),
            _lights: lights,
            _objects_buffer: objects_buffer,
            objects,
            descriptor_pool,
            descriptor_set,
            prelit,
            global_ambient: [a.x, a.y, a.z, 1.0],
            color_material: gpu_scene::color_material_code(s.color_material),
            width: s.width,
            height: s.height,
            background: s.background.to_array(),
            view,
        })
    }
}
