//! Where the triangles are: the world-space triangle soup in BVH order and its BVH, the part of
//! a render that depends only on the meshes and their transforms (and, for the normals, on the
//! shading). [`GeometryCache`] keeps the last one, so that a caller rendering one scene again
//! and again (the viewer's progressive stages, each camera, light or material change) builds
//! the BVH only when an object, a mesh or a transform changed; and it keeps the materials over
//! it (the [`Geometry`]: BSDFs, textures, vertex colours, cut-outs, emission, texture
//! coordinates per triangle), made again only when a material, the light model or colour
//! material changed, so that a camera or light change and the stages after the first reuse
//! them too.
//!
//! Meshes are told apart by identity (the scene's `Arc<Mesh>`, held here so that its address
//! cannot be reused while cached), transforms by their bits, textures by identity (the
//! material's `Arc`, held in the cached material) and the rest of a material by value.

use std::sync::Arc;

use super::TraceError;
use super::accel::Accel;
use super::geometry::{Geometry, Triangle, is_flat, triangles};
use crate::scene::{ColorMaterial, LightModel, Material, Mesh, Scene};

/// One object's part of the key: its mesh and its transform's bits.
#[derive(Clone)]
struct Placed {
    mesh: Arc<Mesh>,
    transform: [u32; 16],
}

impl PartialEq for Placed {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.mesh, &other.mesh) && self.transform == other.transform
    }
}

fn placed(scene: &Scene) -> Vec<Placed> {
    scene
        .objects
        .iter()
        .map(|o| Placed {
            mesh: o.mesh.clone(),
            transform: o.transform.to_cols_array().map(f32::to_bits),
        })
        .collect()
}

fn flat_objects(scene: &Scene) -> Vec<bool> {
    scene.objects.iter().map(|o| is_flat(scene, o)).collect()
}

/// The triangles of a scene in BVH order, and the BVH over them.
pub struct Shape {
    pub accel: Arc<Accel>,
    /// BVH position → the triangle's index in object order (what per-triangle tables of
    /// textures and colours are reordered by).
    pub order: Arc<Vec<u32>>,
    pub tris: Arc<Vec<Triangle>>,
    placed: Vec<Placed>,
    /// Per object, whether `tris` has its face normals (flat shading).
    flat: Vec<bool>,
}

impl Shape {
    /// Builds the triangles and the BVH of `scene` (in the current rayon pool).
    pub fn new(scene: &Scene) -> Result<Self, TraceError> {
        let tris = triangles(scene)?;
        let soup: Vec<[glam::Vec3; 3]> = tris.iter().map(|t| t.p).collect();
        let (accel, order) = Accel::build(&soup);
        let tris = order.iter().map(|&i| tris[i as usize].clone()).collect();
        Ok(Self {
            accel: Arc::new(accel),
            order: Arc::new(order),
            tris: Arc::new(tris),
            placed: placed(scene),
            flat: flat_objects(scene),
        })
    }

    /// Whether `scene` has exactly these triangles: the same meshes with the same transforms,
    /// and the same shading.
    pub fn fits(&self, scene: &Scene) -> bool {
        self.places(scene) && self.flat == flat_objects(scene)
    }

    /// Whether `scene` has the same meshes with the same transforms (its shading may differ).
    fn places(&self, scene: &Scene) -> bool {
        placed(scene) == self.placed
    }

    /// The same BVH with the triangles' normals made again for `scene`'s shading (which
    /// changed from flat to smooth or back for some object): no BVH build.
    fn reshaded(&self, scene: &Scene) -> Result<Self, TraceError> {
        let tris = triangles(scene)?;
        let tris = self
            .order
            .iter()
            .map(|&i| tris[i as usize].clone())
            .collect();
        Ok(Self {
            accel: self.accel.clone(),
            order: self.order.clone(),
            tris: Arc::new(tris),
            placed: self.placed.clone(),
            flat: flat_objects(scene),
        })
    }
}

/// What [`Geometry::over`] reads of a scene besides its shape.
struct Surfaces {
    /// Per object, front and back.
    materials: Vec<[Material; 2]>,
    light_model: LightModel,
    color_material: Option<ColorMaterial>,
}

impl Surfaces {
    fn of(scene: &Scene) -> Self {
        Self {
            materials: scene
                .objects
                .iter()
                .map(|o| [o.material.front.clone(), o.material.back.clone()])
                .collect(),
            light_model: scene.light_model.clone(),
            color_material: scene.settings.color_material,
        }
    }

    fn fit(&self, scene: &Scene) -> bool {
        self.light_model == scene.light_model
            && self.color_material == scene.settings.color_material
            && self.materials.len() == scene.objects.len()
            && self.materials.iter().zip(&scene.objects).all(|(m, o)| {
                same_material(&m[0], &o.material.front) && same_material(&m[1], &o.material.back)
            })
    }
}

/// Equal materials, their textures the same `Arc`s (comparing the texels of every level on
/// each render would cost more than what the cache saves).
fn same_material(a: &Material, b: &Material) -> bool {
    let textures = match (&a.textures, &b.textures) {
        (None, None) => true,
        (Some(x), Some(y)) => Arc::ptr_eq(x, y),
        _ => false,
    };
    let untextured = |m: &Material| Material {
        textures: None,
        ..m.clone()
    };
    textures && untextured(a) == untextured(b)
}

/// The materials over a shape, with what they were made from.
struct Dressed {
    shape: Arc<Shape>,
    surfaces: Surfaces,
    geometry: Arc<Geometry>,
}

/// The triangles and BVH of the last scene rendered through it
/// ([`render_cached`](super::render_cached)), for the next render of a scene with the same
/// meshes and transforms, and the materials over them for the next render with the same
/// materials too. Holds one scene's geometry at a time.
#[derive(Default)]
pub struct GeometryCache {
    last: Option<Arc<Shape>>,
    dressed: Option<Dressed>,
    bvh_builds: u64,
    material_builds: u64,
}

impl GeometryCache {
    /// The geometry of `scene` (materials over its shape) and whether its BVH was built just
    /// now: the last one when `scene` has its shape and materials; else the materials made
    /// again over [`Self::shape`]'s shape.
    pub(super) fn geometry(&mut self, scene: &Scene) -> Result<(Arc<Geometry>, bool), TraceError> {
        let (shape, built) = self.shape(scene)?;
        if let Some(d) = &self.dressed
            && Arc::ptr_eq(&d.shape, &shape)
            && d.surfaces.fit(scene)
        {
            return Ok((d.geometry.clone(), built));
        }
        self.dressed = None;
        let geometry = Arc::new(Geometry::over(scene, &shape));
        self.material_builds += 1;
        self.dressed = Some(Dressed {
            shape,
            surfaces: Surfaces::of(scene),
            geometry: geometry.clone(),
        });
        Ok((geometry, built))
    }

    /// Times [`Self::geometry`] made the materials (textures, vertex colours, cut-outs,
    /// emission, texture coordinates) over a shape so far.
    pub fn material_builds(&self) -> u64 {
        self.material_builds
    }

    /// The shape of `scene` and whether its BVH was built just now: the last one as it is
    /// when `scene` has its meshes, transforms and shading; its BVH with new normals when
    /// only the shading changed; else built anew (and kept instead of the last).
    pub(super) fn shape(&mut self, scene: &Scene) -> Result<(Arc<Shape>, bool), TraceError> {
        let (shape, built) = match &self.last {
            Some(last) if last.fits(scene) => return Ok((last.clone(), false)),
            Some(last) if last.places(scene) => (last.reshaded(scene)?, false),
            _ => {
                // The last one goes first: two BVHs of a large scene need not fit together.
                self.last = None;
                self.dressed = None;
                (Shape::new(scene)?, true)
            }
        };
        self.bvh_builds += built as u64;
        let shape = Arc::new(shape);
        self.last = Some(shape.clone());
        Ok((shape, built))
    }

    /// BVHs built through this cache so far.
    pub fn bvh_builds(&self) -> u64 {
        self.bvh_builds
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Shading;

    #[test]
    fn the_shape_is_kept_for_the_same_meshes_and_rebuilt_for_a_moved_one() {
        let scene = crate::scene::default_scene();
        let mut cache = GeometryCache::default();
        let (first, built) = cache.shape(&scene).unwrap();
        assert!(built);
        // A material change, a copy of the scene (the same meshes): the same shape.
        let mut edited = scene.clone();
        edited.objects[0].material.front.shininess += 10.0;
        edited.camera = crate::scene::Camera::LookAt {
            eye: glam::Vec3::new(1.0, 2.0, 5.0),
            target: glam::Vec3::ZERO,
            up: glam::Vec3::Y,
            fovy_deg: 30.0,
            near: 0.1,
            far: 100.0,
        };
        let (again, built) = cache.shape(&edited).unwrap();
        assert!(!built && Arc::ptr_eq(&first, &again));
        // Shading: the same BVH, other normals.
        edited.settings.shading = match scene.settings.shading {
            Shading::Flat => Shading::Phong,
            _ => Shading::Flat,
        };
        let (reshaded, built) = cache.shape(&edited).unwrap();
        assert!(!built && !Arc::ptr_eq(&first, &reshaded));
        assert!(Arc::ptr_eq(&first.accel, &reshaded.accel));
        assert_eq!(cache.bvh_builds(), 1);
        // A transform, then an equal mesh that is another mesh: built again.
        edited.objects[0].transform *= glam::Mat4::from_translation(glam::Vec3::X);
        assert!(cache.shape(&edited).unwrap().1);
        edited.objects[0].mesh = Arc::new((*edited.objects[0].mesh).clone());
        assert!(cache.shape(&edited).unwrap().1);
        assert_eq!(cache.bvh_builds(), 3);
    }
}
