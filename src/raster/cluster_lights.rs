//! Light lists per cluster of triangles, for per-pixel (Phong) lighting with many lights: a
//! light that reaches an object but none of a cluster's pixels is left out of that cluster's
//! draw, so it costs nothing there. A Phong object is drawn as a few consecutive ranges of
//! its index list, each with the lights that can reach some pixel of it.
//!
//! A light is left out of a cluster (runs of [`CLUSTER_TRIANGLES`] consecutive triangles of
//! the draw order) when its term is exactly 0 at every pixel:
//! * a spotlight whose cone misses the cluster's bounding sphere (factor 0: no ambient
//!   either), the per-object test of `light_reach` on a smaller sphere;
//! * a light with no ambient colour that lies behind the surface everywhere: `n · l ≤ 0` for
//!   every interpolated normal and every direction to the light. The pixel's normal is a
//!   positive combination of the eye-space vertex normals `N nᵢ`, and with `N` the inverse
//!   transpose of the modelview `M` (times a positive factor), `N n · M v = n · v`: the sign
//!   is the model-space one for any `M`. So the test runs in model space, on a cone holding
//!   every vertex normal of the cluster and the cone of directions from its bounding sphere
//!   to the light; its margin, scaled by `M`'s condition number, covers the shader's `f32`.
//!   Not with two-sided lighting (a back face negates the normal).
//!
//! The remaining lights keep their order, so each pixel sums the same non-zero terms in the
//! same order, plus fewer exact zeros: the image does not change by a bit. Under MSAA a
//! pixel's attributes are interpolated at its centre, possibly off the triangle, so the
//! renderer does not use these lists there.

use glam::{DMat3, DMat4, DVec3};
use rayon::prelude::*;

use super::cone::Cone;
use super::draw_spans;
use super::gpu_scene::LIGHT_FLOATS;
use super::light_reach::{self, Sphere};
use super::vertex_order::VertexOrder;
use crate::scene::Mesh;

/// Triangles per cluster: small enough that a cluster's normals fit a narrow cone on a
/// smooth mesh, big enough that the per-upload tests stay a small part of an upload.
pub const CLUSTER_TRIANGLES: usize = 64;

/// The eye-space margin on `n · l`, relative to `|n| |l|`: far above the shader's `f32`
/// rounding of positions, normals and light vectors (about 1e-6).
const EYE_DOT_MARGIN: f64 = 1e-3;
/// The model-space margin may grow with the modelview's condition number up to this sine;
/// beyond it (a very anisotropic scale) the behind test is not used.
const MAX_MODEL_MARGIN: f64 = 0.2;
/// Relative slack on the model-space sphere's radius (positions' rounding).
const RADIUS_SLACK: f64 = 1e-5;

/// One cluster in model space: a sphere holding its triangles and a cone holding its vertex
/// normals (`None`: they span a half space or more).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterShape {
    center: DVec3,
    radius: f64,
    normals: Option<Cone>,
}

/// A mesh's clusters in the draw order of its index buffer.
#[derive(Debug, Default)]
pub struct Clusters {
    shapes: Vec<ClusterShape>,
    triangles: usize,
}

impl Clusters {
    /// The clusters of `mesh` drawn in `order` (see [`super::vertex_order`]); a cluster with
    /// a non-finite position gets an infinite sphere (every light kept).
    pub fn of(mesh: &Mesh, (vertices, triangles): &VertexOrder) -> Self {
        let shapes = triangles
            .par_chunks(CLUSTER_TRIANGLES)
            .map(|cluster| {
                let corner = |k: u32| vertices[k as usize] as usize;
                let corners = cluster.iter().flatten().map(|&k| corner(k));
                let first = mesh.positions[corner(cluster[0][0])].as_dvec3();
                let (lo, hi) = corners.clone().fold((first, first), |(lo, hi), v| {
                    let p = mesh.positions[v].as_dvec3();
                    (lo.min(p), hi.max(p))
                });
                let center = (lo + hi) * 0.5;
                let radius = (hi - lo).length() * 0.5;
                let finite = center.is_finite() && radius.is_finite();
                ClusterShape {
                    center: if finite { center } else { DVec3::ZERO },
                    radius: if finite { radius } else { f64::INFINITY },
                    normals: Cone::around(corners.map(|v| mesh.normals[v].as_dvec3())),
                }
            })
            .collect();
        Self {
            shapes,
            triangles: triangles.len(),
        }
    }
}

/// A part of an object's index list drawn with its own run of the lights buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LightDraw {
    pub first_index: u32,
    pub index_count: u32,
    pub first_light: u32,
    pub light_count: u32,
}

/// What the tests of one object need to know about its frame.
pub struct ObjectFrame {
    /// Model → eye.
    pub modelview: DMat4,
    /// Two-sided lighting: the behind test is not used.
    pub two_sided: bool,
}

/// A light as the tests use it: its packed eye-space row, and in model space the direction
/// towards it (w = 0) or its position (w = 1) when the behind test may leave it out.
struct TestedLight<'a> {
    row: &'a [f32],
    behind: Option<ModelLight>,
}

#[derive(Clone, Copy)]
enum ModelLight {
    Direction(DVec3),
    Point(DVec3),
}

/// What carries the object's frame into each cluster's tests.
struct Frame {
    modelview: DMat4,
    /// `‖M₃‖_F`: no vector grows by more under `M`'s 3x3.
    stretch: f64,
    /// The sine of the model-space margin of the behind test.
    margin_sin: f64,
}

impl TestedLight<'_> {
    /// Whether some cluster could leave it out: a point spotlight (a directional one's cone is
    /// the same for every cluster, judged per object) or one the behind test may leave out.
    fn droppable(&self) -> bool {
        light_reach::needs_sphere(self.row) || self.behind.is_some()
    }
}

/// `lights` (packed rows in eye space, the object's run) as the tests use them, and the frame
/// they are tested in.
fn tested_lights<'a>(lights: &'a [f32], frame: &ObjectFrame) -> (Vec<TestedLight<'a>>, Frame) {
    let inverse = frame.modelview.inverse();
    let inverse3 = DMat3::from_mat4(inverse);
    let stretch = frobenius(DMat3::from_mat4(frame.modelview));
    // κ(M₃) ≤ ‖M₃‖_F ‖M₃⁻¹‖_F: the eye margin, in model space.
    let margin_sin = EYE_DOT_MARGIN * stretch * frobenius(inverse3);
    let behind_usable =
        !frame.two_sided && margin_sin.is_finite() && margin_sin <= MAX_MODEL_MARGIN;
    let tested: Vec<TestedLight> = lights
        .chunks_exact(LIGHT_FLOATS)
        .map(|row| {
            let v = DVec3::new(row[0] as f64, row[1] as f64, row[2] as f64);
            let no_ambient = row[4] == 0.0 && row[5] == 0.0 && row[6] == 0.0;
            let behind = (behind_usable && no_ambient)
                .then(|| match row[3] {
                    0.0 => Some(ModelLight::Direction(inverse3 * v)),
                    1.0 => Some(ModelLight::Point(inverse.transform_point3(v))),
                    _ => None, // beyond 1e30, in homogeneous form
                })
                .flatten();
            TestedLight { row, behind }
        })
        .collect();
    let f = Frame {
        modelview: frame.modelview,
        stretch,
        margin_sin,
    };
    (tested, f)
}

/// For each cluster of `clusters`, which of `lights` (packed rows in eye space, the object's
/// run) reach some pixel of it, as bits (light `i` is bit `i % 64` of word `i / 64`).
#[cfg(test)]
fn kept_bits(clusters: &Clusters, lights: &[f32], frame: &ObjectFrame) -> Vec<Vec<u64>> {
    let (tested, f) = tested_lights(lights, frame);
    bits_of(clusters, &tested, &f, |_| true)
        .into_iter()
        .map(|bits| bits.expect("every cluster drawn"))
        .collect()
}

/// [`kept_bits`] for lights already prepared by [`tested_lights`], for the clusters `drawn`
/// (by index) says are drawn; `None` for the others, whose lights are not tested.
fn bits_of(
    clusters: &Clusters,
    tested: &[TestedLight],
    f: &Frame,
    drawn: impl Fn(usize) -> bool + Sync,
) -> Vec<Option<Vec<u64>>> {
    let words = tested.len().div_ceil(64);
    clusters
        .shapes
        .par_iter()
        .enumerate()
        .map(|(k, shape)| {
            if !drawn(k) {
                return None;
            }
            let mut bits = vec![0u64; words];
            let sphere = eye_sphere(shape, f);
            for (i, light) in tested.iter().enumerate() {
                if reaches_cluster(light, shape, sphere, f) {
                    bits[i / 64] |= 1 << (i % 64);
                }
            }
            Some(bits)
        })
        .collect()
}

fn frobenius(m: DMat3) -> f64 {
    m.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The eye-space sphere holding the cluster: its centre mapped, its radius stretched by the
/// most `M` stretches any vector (`None` when not finite).
fn eye_sphere(shape: &ClusterShape, f: &Frame) -> Option<Sphere> {
    let center = f.modelview.transform_point3(shape.center);
    Sphere::with_margin(center, shape.radius * f.stretch)
}

fn reaches_cluster(
    light: &TestedLight,
    shape: &ClusterShape,
    sphere: Option<Sphere>,
    f: &Frame,
) -> bool {
    if !light_reach::reaches(light.row, sphere) {
        return false;
    }
    let (Some(model), Some(cone), Some(sphere)) = (light.behind, shape.normals, sphere) else {
        return true;
    };
    !behind_every_normal(model, cone, shape, sphere, f)
}

/// True when `n · l < 0` beyond the margin for every normal of `cone` and every direction `l`
/// from a point of the cluster's sphere to the light.
fn behind_every_normal(
    light: ModelLight,
    cone: Cone,
    shape: &ClusterShape,
    eye: Sphere,
    f: &Frame,
) -> bool {
    let (to_light, spread) = match light {
        ModelLight::Direction(d) => match d.try_normalize() {
            Some(d) => (d, 0.0),
            None => return false,
        },
        ModelLight::Point(q) => {
            let radius = shape.radius + RADIUS_SLACK * (shape.center.length() + shape.radius);
            let v = q - shape.center;
            let distance = v.length();
            // The shader's positions carry rounding of about 1e-7 of the magnitudes the
            // modelview adds up; a light nearer than this keeps the margin from covering it.
            let scale = f.stretch * (shape.center.length() + shape.radius)
                + f.modelview.w_axis.truncate().length()
                + eye.center.length()
                + eye.radius;
            let eye_light = f.modelview.transform_point3(q);
            let eye_gap = eye_light.distance(eye.center) - eye.radius;
            if !(distance > radius && eye_gap > 2e-3 * scale) {
                return false;
            }
            (v / distance, (radius / distance).asin())
        }
    };
    let angle = cone.axis.dot(to_light).clamp(-1.0, 1.0).acos();
    let needed = std::f64::consts::FRAC_PI_2 + cone.half_angle + spread + f.margin_sin.asin();
    angle > needed
}

/// The draws of an object whose lights are `lights` (the object's run, packed rows) at rows
/// `object_lights` of the scene's lights, over `index_count` indices of `clusters`' mesh:
/// consecutive clusters with the same lights share a draw; each distinct subset gets a run
/// from `run_of` (given the scene's indices of its lights, in order). Clusters that
/// `visible` (one per cluster, when given) says are culled whole get no draw.
pub fn draws(
    clusters: &Clusters,
    index_count: u32,
    lights: &[f32],
    object_lights: &[u32],
    frame: &ObjectFrame,
    visible: Option<&[bool]>,
    mut run_of: impl FnMut(&[u32]) -> (u32, u32),
) -> Vec<LightDraw> {
    let (tested, f) = tested_lights(lights, frame);
    let total = index_count.min(clusters.triangles as u32 * 3);
    let drawn = |k: usize| visible.is_none_or(|v| v[k]);
    let sets: Vec<Option<Vec<u64>>> = if tested.iter().any(TestedLight::droppable) {
        bits_of(clusters, &tested, &f, drawn)
    } else {
        // No cluster could leave a light out (lights with ambient and no cone, say): skip the
        // tests, every drawn cluster keeps every light.
        let all = vec![u64::MAX; tested.len().div_ceil(64)];
        (0..clusters.shapes.len())
            .map(|k| drawn(k).then(|| all.clone()))
            .collect()
    };
    let unite = |a: &Vec<u64>, b: &Vec<u64>| a.iter().zip(b).map(|(x, y)| x | y).collect();
    let (spans, size) = draw_spans::spans(sets, unite);
    spans
        .into_iter()
        .map(|span| {
            let kept: Vec<u32> = object_lights
                .iter()
                .enumerate()
                .filter(|&(i, _)| span.set[i / 64] >> (i % 64) & 1 == 1)
                .map(|(_, &l)| l)
                .collect();
            span.draw(size, total, run_of(&kept))
        })
        .filter(|d| d.index_count > 0)
        .collect()
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, Vec3};
    use proptest::prelude::*;

    use super::*;
    use crate::scene::primitives::uv_sphere;

    /// A packed light row: at `position` (w = 1) or towards it (w = 0), with `ambient`.
    fn light(position: [f32; 4], ambient: f32) -> Vec<f32> {
        let mut row = vec![0.0; LIGHT_FLOATS];
        row[..4].copy_from_slice(&position);
        row[4..7].fill(ambient);
        row[19] = -2.0; // no cone
        row
    }

    /// The mesh's clusters in its own triangle order.
    fn clusters_of(mesh: &Mesh) -> Clusters {
        let order = (
            (0..mesh.positions.len() as u32).collect(),
            mesh.indices.clone(),
        );
        Clusters::of(mesh, &order)
    }

    /// A patch of 2 × 32 triangles in the plane z = 0, normals +z.
    fn patch() -> Mesh {
        let mut mesh = Mesh::default();
        for j in 0..5 {
            for i in 0..9 {
                mesh.positions
                    .push(Vec3::new(i as f32 * 0.25 - 1.0, j as f32 * 0.5 - 1.0, 0.0));
                mesh.normals.push(Vec3::Z);
            }
        }
        for j in 0..4 {
            for i in 0..8 {
                let v = j * 9 + i;
                mesh.indices.push([v, v + 1, v + 10]);
                mesh.indices.push([v, v + 10, v + 9]);
            }
        }
        mesh
    }

    fn kept(mesh: &Mesh, lights: &[Vec<f32>], modelview: DMat4, two_sided: bool) -> Vec<bool> {
        let rows: Vec<f32> = lights.concat();
        let frame = ObjectFrame {
            modelview,
            two_sided,
        };
        let bits = kept_bits(&clusters_of(mesh), &rows, &frame);
        assert_eq!(bits.len(), 1);
        (0..lights.len())
            .map(|i| bits[0][0] >> i & 1 == 1)
            .collect()
    }

    #[test]
    fn a_light_behind_every_face_without_ambient_is_left_out() {
        let mesh = patch();
        assert_eq!(clusters_of(&mesh).shapes.len(), 1);
        // The eye looks down -z at the patch 5 away; lights in eye space.
        let mv = DMat4::from_translation(DVec3::new(0.0, 0.0, -5.0));
        let lights = [
            light([0.0, 0.0, -10.0, 1.0], 0.0), // behind the patch
            light([0.0, 0.0, 0.0, 1.0], 0.0),   // in front
            light([0.0, 0.0, -10.0, 1.0], 0.1), // behind, but its ambient lights it
            light([0.0, 0.0, -1.0, 0.0], 0.0),  // directional, from behind
            light([0.0, 0.0, 1.0, 0.0], 0.0),   // directional, from the front
            light([0.0, 0.0, -5.0, 1.0], 0.0),  // on the patch's plane: grazing
            light([3.0, 0.0, -5.5, 1.0], 0.0),  // just behind but far aside: grazing too
        ];
        assert_eq!(
            kept(&mesh, &lights, mv, false),
            [false, true, true, false, true, true, true]
        );
        // Two-sided lighting turns the normal of a back face: nothing is behind.
        assert_eq!(kept(&mesh, &lights, mv, true), [true; 7]);
    }

    #[test]
    fn a_spotlight_missing_the_cluster_is_left_out_whatever_its_ambient() {
        let mesh = patch();
        let mv = DMat4::from_translation(DVec3::new(0.0, 0.0, -5.0));
        let spot = |axis: [f32; 3], cutoff_deg: f32| {
            let mut row = light([0.0, 0.0, 0.0, 1.0], 0.2);
            row[16..19].copy_from_slice(&axis);
            row[19] = cutoff_deg.to_radians().cos();
            row
        };
        // The patch's corners are ~16° off the axis from the eye.
        let lights = [spot([0.0, 0.0, -1.0], 5.0), spot([0.0, 0.0, 1.0], 30.0)];
        assert_eq!(kept(&mesh, &lights, mv, false), [true, false]);
    }

    #[test]
    fn draws_cover_the_indices_in_order_with_each_clusters_lights() {
        // A sphere seen from +z, lit by a point light on the eye's side and a directional one
        // from behind, neither with ambient, and one from behind with ambient.
        let mesh = uv_sphere(40, 80, 1.0);
        // The renderer's order: the sphere's own runs round it a band at a time.
        let clusters = Clusters::of(&mesh, &super::super::vertex_order::cache_friendly(&mesh));
        let rows = [
            light([0.0, 0.0, 10.0, 1.0], 0.0),
            light([0.0, 0.0, -1.0, 0.0], 0.0),
            light([0.0, 0.0, -1.0, 0.0], 0.1),
        ]
        .concat();
        let frame = ObjectFrame {
            modelview: DMat4::from_translation(DVec3::new(0.0, 0.0, -5.0)),
            two_sided: false,
        };
        let mut asked = Vec::new();
        let count = mesh.indices.len() as u32 * 3;
        let draws = draws(&clusters, count, &rows, &[4, 5, 6], &frame, None, |k| {
            asked.push(k.to_vec());
            (100 + asked.len() as u32, k.len() as u32)
        });
        assert!(draws.len() > 1, "{draws:?}");
        let mut next = 0;
        for d in &draws {
            assert_eq!(d.first_index, next);
            assert_eq!(d.first_index % (CLUSTER_TRIANGLES as u32 * 3), 0);
            next += d.index_count;
        }
        assert_eq!(next, count);
        // The front keeps the point light, the back the directional one, the band between
        // both; the light with ambient is everywhere.
        for set in [vec![4, 6], vec![5, 6], vec![4, 5, 6]] {
            assert!(asked.contains(&set), "{set:?} in {asked:?}");
        }
        assert!(asked.iter().all(|k| k.contains(&6)), "{asked:?}");
    }

    #[test]
    fn too_many_spans_merge_neighbours_and_unite_their_lights() {
        // One light behind every other cluster's faces: a directional light along the axis
        // of strips that alternate their facing.
        let mut mesh = Mesh::default();
        let tris = CLUSTER_TRIANGLES * (2 * draw_spans::MAX_DRAWS + 2);
        for t in 0..tris {
            let z = if (t / CLUSTER_TRIANGLES).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            let x = t as f32 * 1e-3;
            for p in [
                Vec3::new(x, 0.0, 0.0),
                Vec3::new(x + 1e-3, 0.0, 0.0),
                Vec3::new(x, 1e-3, 0.0),
            ] {
                mesh.positions.push(p);
                mesh.normals.push(Vec3::new(0.0, 0.0, z));
            }
            let v = 3 * t as u32;
            mesh.indices.push([v, v + 1, v + 2]);
        }
        let clusters = clusters_of(&mesh);
        let rows = light([0.0, 0.0, 1.0, 0.0], 0.0);
        let frame = ObjectFrame {
            modelview: DMat4::IDENTITY,
            two_sided: false,
        };
        let count = tris as u32 * 3;
        let draws = draws(&clusters, count, &rows, &[0], &frame, None, |k| {
            (0, k.len() as u32)
        });
        // Pairs merged: each pair holds a facing cluster, so the light stays everywhere.
        assert_eq!(draws.len(), 1, "{draws:?}");
        assert_eq!((draws[0].index_count, draws[0].light_count), (count, 1));
    }

    /// An f64 evaluation of what the shader computes at a pixel: eye-space `n · l` for the
    /// interpolated normal `Σ bᵢ N nᵢ` and position `Σ bᵢ M pᵢ`.
    fn n_dot_l(mesh: &Mesh, tri: [u32; 3], b: [f64; 3], mv: DMat4, light: &[f32]) -> f64 {
        let normal_matrix = DMat3::from_mat4(mv).inverse().transpose();
        let (mut n, mut p) = (DVec3::ZERO, DVec3::ZERO);
        for (k, w) in tri.iter().zip(b) {
            n += w * (normal_matrix * mesh.normals[*k as usize].as_dvec3());
            p += w * mv.transform_point3(mesh.positions[*k as usize].as_dvec3());
        }
        let q = DVec3::new(light[0] as f64, light[1] as f64, light[2] as f64);
        let l = if light[3] == 0.0 { q } else { q - p };
        n.normalize().dot(l.normalize())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Under any modelview (rotation, non-uniform scale, translation), a light left out
        /// of a cluster has `n · l < 0` at every sampled point of every triangle of it, and
        /// the test does leave lights out.
        #[test]
        fn a_light_left_out_is_behind_every_pixel(
            angles in prop::array::uniform3(-3.2f64..3.2),
            scale in prop::array::uniform3(0.3f64..3.0),
            shift in prop::array::uniform3(-2.0f64..2.0),
            seeds in prop::collection::vec(prop::array::uniform4(-1.0f32..1.0), 24),
        ) {
            let mesh = uv_sphere(16, 32, 1.0);
            let order = super::super::vertex_order::cache_friendly(&mesh);
            let mv = DMat4::from_translation(DVec3::new(shift[0], shift[1], shift[2] - 6.0))
                * DMat4::from_quat(DQuat::from_euler(glam::EulerRot::XYZ, angles[0], angles[1], angles[2]))
                * DMat4::from_scale(DVec3::from(scale));
            let mut lights: Vec<Vec<f32>> = seeds
                .iter()
                .map(|s| {
                    let w = if s[3] > 0.5 { 0.0 } else { 1.0 };
                    let r = if w == 0.0 { 1.0 } else { 4.0 };
                    light([s[0] * r, s[1] * r, s[2] * r - 6.0 * w, w], 0.0)
                })
                .collect();
            let clusters = Clusters::of(&mesh, &order);
            // And one that the test must leave out of the first cluster: a directional light
            // against its normals' axis (in model space; in eye space under M).
            let axis = clusters.shapes[0].normals.expect("a compact first cluster").axis;
            let against = (DMat3::from_mat4(mv) * -axis).normalize().as_vec3();
            lights.push(light([against.x, against.y, against.z, 0.0], 0.0));
            let frame = ObjectFrame { modelview: mv, two_sided: false };
            let bits = kept_bits(&clusters, &lights.concat(), &frame);
            prop_assert!(bits[0][0] >> (lights.len() - 1) & 1 == 0);
            for (c, cluster) in order.1.chunks(CLUSTER_TRIANGLES).enumerate() {
                for (i, l) in lights.iter().enumerate() {
                    if bits[c][0] >> i & 1 == 1 {
                        continue;
                    }
                    for tri in cluster {
                        let tri = tri.map(|k| order.0[k as usize]);
                        for b in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0 / 3.0; 3], [0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]] {
                            let d = n_dot_l(&mesh, tri, b, mv, l);
                            prop_assert!(d < 0.0, "cluster {c}, light {i}: n.l = {d}");
                        }
                    }
                }
            }
        }
    }
}
