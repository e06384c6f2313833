//! The scene as the tracer sees it: one world-space triangle soup in BVH order, each triangle
//! knowing its object, plus each object's two faces read physically (BSDF and emission). Rays
//! are traced through [`Geometry::closest_hit`] and [`Geometry::occluded`], which skip the
//! holes of cut-outs where a scene has any and are the plain BVH queries where it has none.

use std::sync::Arc;

use glam::Vec3;

use super::TraceError;
use super::accel::triangle::{double_area, hit_point};
use super::accel::{Accel, Hit};
use super::bsdf::Bsdf;
use super::cutout::SceneCutouts;
use super::emission::SceneEmission;
use super::once::first_time;
use super::shape::Shape;
use super::texture::{FINEST, TexturedHit};
use super::uvs::{Cone, TriangleUvs};
use crate::scene::{EnergyNote, Material, Object, Scene, Shading};

/// Per-triangle data, in BVH order.
#[derive(Debug, Clone)]
pub struct Triangle {
    pub p: [Vec3; 3],
    /// World-space vertex normals (the face normal for flat objects).
    pub n: [Vec3; 3],
    /// False when the three vertex normals are the face normal: no interpolation needed.
    pub smooth: bool,
    /// Unit geometric normal on the front (counter-clockwise) side.
    pub ng: Vec3,
    pub area: f32,
    pub object: u32,
}

/// One object's faces: reflectance and emitted radiance (zero where a side does not emit).
#[derive(Debug, Clone)]
pub struct Faces {
    pub front: Bsdf,
    pub back: Bsdf,
    pub emit_front: Vec3,
    pub emit_back: Vec3,
    /// OpenGL's `K_a` per side, used only when ambient terms are kept (a hybrid view).
    pub ambient_front: Vec3,
    pub ambient_back: Vec3,
}

/// A ray's hit, resolved: point with error bounds, normals facing the incoming ray.
#[derive(Debug, Clone, Copy)]
pub struct Surface {
    pub p: Vec3,
    pub err: Vec3,
    /// Geometric normal on the side the ray came from.
    pub ng: Vec3,
    /// Shading normal on the same side.
    pub ns: Vec3,
    /// True when the ray hit the front (counter-clockwise) side.
    pub front: bool,
    pub prim: u32,
    pub object: u32,
    pub t: f32,
}

pub struct Geometry {
    /// Shared with the [`Shape`] it came from, and so with later renders of the same meshes.
    pub accel: Arc<Accel>,
    pub tris: Arc<Vec<Triangle>>,
    pub faces: Vec<Faces>,
    pub two_sided: bool,
    /// Texture coordinates and textured materials; `None` for an untextured scene.
    pub textures: Option<super::texture::SceneTextures>,
    /// Vertex colours read through colour material; `None` where no object has any.
    pub colors: Option<super::vertex_color::SceneColors>,
    /// Cut-outs; `None` where no object has one, and rays then meet every triangle.
    pub cutouts: Option<SceneCutouts>,
    /// Emission textures; `None` where no emitting side has one.
    pub emission: Option<SceneEmission>,
    /// Texture coordinates per triangle, where textures, cut-outs or emission textures read
    /// them.
    uvs: Option<TriangleUvs>,
}

impl Geometry {
    /// Everything built anew from `scene`, the BVH included.
    pub fn new(scene: &Scene) -> Result<Self, TraceError> {
        Ok(Self::over(scene, &Shape::new(scene)?))
    }

    /// `scene`'s materials over triangles and a BVH already built (`shape`, which must
    /// [fit](Shape::fits) `scene`): what a camera, light or material change costs.
    pub fn over(scene: &Scene, shape: &Shape) -> Self {
        let lm = &scene.light_model;
        let order = &shape.order;
        let textures = super::texture::SceneTextures::new(scene);
        let colors = super::vertex_color::SceneColors::new(scene, order);
        let cutouts = SceneCutouts::new(scene);
        let emission = SceneEmission::new(scene);
        let uvs = (textures.is_some()
            || emission.is_some()
            || cutouts.as_ref().is_some_and(SceneCutouts::needs_uvs))
        .then(|| TriangleUvs::new(scene, order, &shape.tris));
        Self {
            accel: shape.accel.clone(),
            tris: shape.tris.clone(),
            faces: faces(scene),
            two_sided: lm.two_sided,
            textures,
            colors,
            cutouts,
            emission,
            uvs,
        }
    }

    /// Whether a hit of triangle `prim` at barycentrics `b` on its `front` side counts under
    /// the cut-outs `c`, its textures read at the finest level (any ray but the camera's).
    #[inline]
    fn keeps(&self, c: &SceneCutouts, prim: u32, b: [f32; 3], front: bool) -> bool {
        self.keeps_at(c, prim, b, front, || FINEST)
    }

    /// [`Self::keeps`] with the textures read at level of detail `lod()`.
    #[inline]
    fn keeps_at(
        &self,
        c: &SceneCutouts,
        prim: u32,
        b: [f32; 3],
        front: bool,
        lod: impl Fn() -> f32,
    ) -> bool {
        let object = self.tris[prim as usize].object;
        c.keeps(
            object,
            prim,
            b,
            front,
            self.uvs.as_ref(),
            self.colors.as_ref(),
            lod,
        )
    }

    /// The level of detail of `cone` on triangle `prim` (`FINEST` where the scene has no
    /// texture coordinates, which then no texture reads).
    #[inline]
    pub fn lod(&self, prim: u32, cone: Cone) -> f32 {
        match &self.uvs {
            Some(uvs) => uvs.lod(prim, cone, self.tris[prim as usize].ng),
            None => FINEST,
        }
    }

    /// The diffuse-textured BSDF at `hit`, resolved as `s`, read at level of detail `lod`;
    /// `None` where the scene or that side has no diffuse texture. `material` as in
    /// [`super::texture::SceneTextures::at`].
    pub fn textured(
        &self,
        s: &Surface,
        hit: &Hit,
        lod: f32,
        material: Option<&Material>,
    ) -> Option<TexturedHit> {
        let (t, uvs) = (self.textures.as_ref()?, self.uvs.as_ref()?);
        t.at(s.object, s.front, uvs.at(hit.prim, hit.b), lod, material)
    }

    /// Whether a hit of triangle `prim` by a ray along `dir` lands on its front side (as
    /// [`Self::surface`] decides).
    #[inline]
    fn front_towards(&self, prim: u32, dir: Vec3) -> bool {
        let ng = self.tris[prim as usize].ng;
        ng == Vec3::ZERO || ng.dot(dir) < 0.0
    }

    /// The closest hit along `origin + t·dir`, `0 < t < t_max`, holes of cut-outs skipped.
    /// Small enough to inline where the caller was inlining the plain query: the cut-out
    /// traversal is a call of its own.
    #[inline]
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        match &self.cutouts {
            None => self.accel.closest_hit(origin, dir, t_max),
            Some(c) => self.closest_hit_cut(c, origin, dir, t_max),
        }
    }

    #[inline(never)]
    fn closest_hit_cut(&self, c: &SceneCutouts, origin: Vec3, dir: Vec3, t: f32) -> Option<Hit> {
        self.accel.closest_hit_where(origin, dir, t, |prim, b| {
            self.keeps(c, prim, b, self.front_towards(prim, dir))
        })
    }

    /// The first hit of a camera ray: [`Self::closest_hit`] with no end, where cut-outs read
    /// their textures at the level of the ray's cone (`spread` radians wide, from `origin`).
    #[inline]
    pub fn camera_hit(&self, origin: Vec3, dir: Vec3, spread: f32) -> Option<Hit> {
        match &self.cutouts {
            None => self.accel.closest_hit(origin, dir, f32::INFINITY),
            Some(c) => self.camera_hit_cut(c, origin, dir, spread),
        }
    }

    #[inline(never)]
    fn camera_hit_cut(
        &self,
        c: &SceneCutouts,
        origin: Vec3,
        dir: Vec3,
        spread: f32,
    ) -> Option<Hit> {
        self.accel
            .closest_hit_where(origin, dir, f32::INFINITY, |prim, b| {
                let lod = || {
                    let p = &self.tris[prim as usize].p;
                    let at = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
                    let width = spread * (at - origin).length();
                    self.lod(prim, Cone { width, dir })
                };
                self.keeps_at(c, prim, b, self.front_towards(prim, dir), lod)
            })
    }

    /// [`Self::camera_hit`] for eight camera rays, as a packet where the scene has no
    /// cut-outs.
    pub fn camera_hits8(&self, rays: &[(Vec3, Vec3); 8], spread: f32) -> [Option<Hit>; 8] {
        if self.cutouts.is_none() {
            return self.accel.closest_hit8(rays, f32::INFINITY);
        }
        rays.map(|(o, d)| self.camera_hit(o, d, spread))
    }

    /// True when something that counts lies along `origin + t·dir` for `0 < t < t_max`.
    #[inline]
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        match &self.cutouts {
            None => self.accel.occluded(origin, dir, t_max),
            Some(c) => self.occluded_cut(c, origin, dir, t_max),
        }
    }

    #[inline(never)]
    fn occluded_cut(&self, c: &SceneCutouts, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        self.accel.occluded_where(origin, dir, t_max, |prim, b| {
            self.keeps(c, prim, b, self.front_towards(prim, dir))
        })
    }

    /// Resolves a hit of the ray with direction `dir`.
    pub fn surface(&self, hit: &Hit, dir: Vec3) -> Surface {
        let tri = &self.tris[hit.prim as usize];
        let (p, err) = hit_point(&tri.p, hit.b);
        let mut ng = tri.ng;
        // Degenerate triangles are never hit (zero determinant); keep a usable normal anyway.
        if ng == Vec3::ZERO {
            ng = -dir;
        }
        let front = ng.dot(dir) < 0.0;
        let mut ns = ng;
        if tri.smooth {
            ns = (hit.b[0] * tri.n[0] + hit.b[1] * tri.n[1] + hit.b[2] * tri.n[2])
                .normalize_or_zero();
            if ns == Vec3::ZERO || !ns.is_finite() {
                ns = ng;
            }
            if ns.dot(ng) < 0.0 {
                ns = -ns;
            }
        }
        let (ng, ns) = if front { (ng, ns) } else { (-ng, -ns) };
        Surface {
            p,
            err,
            ng,
            ns,
            front,
            prim: hit.prim,
            object: tri.object,
            t: hit.t,
        }
    }

    /// The reflectance seen from the side that `s` was hit on.
    pub fn bsdf(&self, s: &Surface) -> &Bsdf {
        let f = &self.faces[s.object as usize];
        if s.front || !self.two_sided {
            &f.front
        } else {
            &f.back
        }
    }

    /// OpenGL's ambient coefficient on the side that `s` was hit on.
    pub fn ambient(&self, s: &Surface) -> Vec3 {
        let f = &self.faces[s.object as usize];
        if s.front {
            f.ambient_front
        } else {
            f.ambient_back
        }
    }

    /// Radiance emitted by the surface towards the ray that hit it at barycentrics `b`; `seen`
    /// is a camera ray's cone there, which filters the emission and opacity textures (`None`
    /// for every other ray: see `super::emission`).
    #[inline]
    pub fn emitted(&self, s: &Surface, b: [f32; 3], seen: Option<Cone>) -> Vec3 {
        // The plain case inline, from the object the hit already knows: no vertex colour can
        // emit, and the side emits nothing or nothing textures or cuts it. It was a call and a
        // triangle look-up per hit (callgrind: 3 % of an untextured scene's paths).
        let f = &self.faces[s.object as usize];
        let e = if s.front { f.emit_front } else { f.emit_back };
        if self.colors.is_none()
            && (e == Vec3::ZERO || (self.emission.is_none() && self.cutouts.is_none()))
        {
            return e;
        }
        self.emission_at_lod(s.prim, b, s.front, || {
            seen.map_or(FINEST, |cone| self.lod(s.prim, cone))
        })
    }

    /// Radiance the `front` (or back) side of triangle `prim` (BVH order) emits at
    /// barycentrics `b`: its vertex colour under colour material's emission mode, else its
    /// material's, times its emission texture; nothing in a cut-out's hole.
    pub fn emission_at(&self, prim: u32, b: [f32; 3], front: bool) -> Vec3 {
        self.emission_at_lod(prim, b, front, || FINEST)
    }

    /// [`Self::emission_at`] with the textures read at level of detail `lod()`, asked for
    /// only where one is read.
    #[inline(never)]
    fn emission_at_lod(&self, prim: u32, b: [f32; 3], front: bool, lod: impl Fn() -> f32) -> Vec3 {
        let object = self.tris[prim as usize].object;
        let e = self
            .colors
            .as_ref()
            .and_then(|c| c.emission(prim, b, front));
        let f = &self.faces[object as usize];
        let mut e = e.unwrap_or(if front { f.emit_front } else { f.emit_back });
        if e == Vec3::ZERO {
            return e;
        }
        if let (Some(t), Some(uvs)) = (&self.emission, &self.uvs)
            && let Some(texel) = t.texel(object, front, uvs.at(prim, b), lod())
        {
            e *= texel;
        }
        if let Some(c) = &self.cutouts
            && c.cuts(object)
            && !self.keeps_at(c, prim, b, front, &lod)
        {
            return Vec3::ZERO;
        }
        e
    }

    /// [`Self::emission_at`] averaged over the triangle, for choosing emitters by power (the
    /// emission texture counted by its mean texel, cut-outs not at all).
    pub fn mean_emission(&self, prim: u32, front: bool) -> Vec3 {
        let object = self.tris[prim as usize].object;
        let e = self
            .colors
            .as_ref()
            .and_then(|c| c.mean_emission(prim, front));
        let f = &self.faces[object as usize];
        let e = e.unwrap_or(if front { f.emit_front } else { f.emit_back });
        match self.emission.as_ref().and_then(|t| t.mean(object, front)) {
            Some(mean) => e * mean,
            None => e,
        }
    }
}

/// Each object's two faces, read physically.
fn faces(scene: &Scene) -> Vec<Faces> {
    let lm = &scene.light_model;
    let mut faces = Vec::with_capacity(scene.objects.len());
    for obj in &scene.objects {
        let m = &obj.material;
        let face = |mat, side: &'static str| {
            let (bsdf, _) = Bsdf::from_material(mat, lm.specular_model);
            if let Some(note) = EnergyNote::of(&obj.name, side, mat) {
                // An info line, not a warning: most gallery scenes use such materials on
                // purpose (`illum info` lists them). Once per process, as `illum bench` and
                // `compare` render one scene many times.
                let message = note.to_string();
                if first_time(&message) {
                    log::info!("{message}");
                } else {
                    log::debug!("{message}");
                }
            }
            bsdf
        };
        let front = face(&m.front, "front");
        let back = if lm.two_sided {
            face(&m.back, "back")
        } else {
            front.clone()
        };
        faces.push(Faces {
            front,
            back,
            emit_front: m.front.emission.max(Vec3::ZERO),
            emit_back: if lm.two_sided {
                m.back.emission.max(Vec3::ZERO)
            } else {
                Vec3::ZERO
            },
            ambient_front: m.front.ambient,
            ambient_back: if lm.two_sided {
                m.back.ambient
            } else {
                m.front.ambient
            },
        });
    }
    faces
}

/// Whether `obj` of `scene` is drawn with flat shading (its face normals).
pub(super) fn is_flat(scene: &Scene, obj: &Object) -> bool {
    obj.shading.unwrap_or(scene.settings.shading) == Shading::Flat
}

/// The world-space triangles of `scene`, object after object, with the normals its shading
/// asks for.
pub(super) fn triangles(scene: &Scene) -> Result<Vec<Triangle>, TraceError> {
    let mut tris = Vec::with_capacity(scene.features().triangle_count);
    for (oi, obj) in scene.objects.iter().enumerate() {
        let flat = is_flat(scene, obj);
        let mesh = &obj.mesh;
        let nm = obj.normal_matrix();
        let world: Vec<Vec3> = mesh
            .positions
            .iter()
            .map(|&p| obj.transform.transform_point3(p))
            .collect();
        let has_normals = mesh.normals.len() == mesh.positions.len();
        for (ti, idx) in mesh.indices.iter().enumerate() {
            let mut p = [Vec3::ZERO; 3];
            for k in 0..3 {
                let i = idx[k] as usize;
                p[k] = *world.get(i).ok_or_else(|| TraceError::Geometry {
                    object: obj.name.clone(),
                    message: format!("triangle {ti} uses vertex {i} of {}", mesh.positions.len()),
                })?;
            }
            if !p.iter().all(|v| v.is_finite()) {
                return Err(TraceError::Geometry {
                    object: obj.name.clone(),
                    message: format!("triangle {ti} has a non-finite vertex"),
                });
            }
            let area = (0.5 * double_area(&p)) as f32;
            let ng = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            let n = if flat || !has_normals {
                [ng; 3]
            } else {
                idx.map(|i| {
                    let v = (nm * mesh.normals[i as usize]).normalize_or_zero();
                    if v == Vec3::ZERO || !v.is_finite() {
                        ng
                    } else {
                        v
                    }
                })
            };
            tris.push(Triangle {
                p,
                n,
                smooth: n != [ng; 3],
                ng,
                area,
                object: oi as u32,
            });
        }
    }
    Ok(tris)
}
