//! Clusters of triangles the rasteriser would cull whole, left out before it sees them: when
//! an object's draw culls one window-space winding (the faces a closed mesh hides, or the
//! scene's `GL_CULL_FACE`), a cluster ([`CLUSTER_TRIANGLES`] consecutive triangles of the draw
//! order) whose every triangle has that winding by a margin gets no draw, and the compute
//! lighting pass skips the vertices only such clusters use. lavapipe shades, clips and sets up
//! every triangle it is given before culling it, so this saves that work (about a third of a
//! 1M-triangle sphere's frame) and the image does not change by a bit.
//!
//! The winding of a triangle `a, b, c` (model space, every `w > 0`) is the sign of its window
//! area, which is that of `det(H'a, H'b, H'c)` for the rows `x, y, w` of the model → clip matrix
//! `H'`. That determinant is `det(a, b, c, E) = -n · (e - E_w a)` for `n = (b - a) × (c - a)` and
//! the centre of projection `E = (e, E_w)` (the kernel of `H'`, scaled by its cofactors): the
//! side of the triangle's plane the eye is on. So a cluster is tested in model space, against
//! a cone holding its face normals and a sphere holding its vertices.
//!
//! The margin: the rasteriser sees each vertex moved by at most `δ` pixels (its sub-pixel
//! snapping plus the `f32` rounding of the vertex stage, the divide and the viewport), which
//! changes an area by less than half of `δ` times the perimeter plus `2δ²`; a cluster is
//! left out only when every triangle's window area is at least its perimeter times `δ`
//! (which exceeds that change whenever the perimeter is over `4δ`, and smaller triangles
//! cannot pass it). The
//! area is bounded below through the cone, the sphere and the cluster's smallest inradius
//! (`perimeter = 2 area / inradius`), the perimeter above through the largest stretch of the
//! projection over the sphere. Clusters that reach near the near or far plane, or beyond
//! twice the viewport's half-width (where clipping could cut a sliver out of a triangle),
//! are drawn.

use glam::{DMat3, DMat4, DVec3, DVec4, Vec3};
use rayon::prelude::*;

use super::cluster_lights::{CLUSTER_TRIANGLES, LightDraw};
use super::cone::Cone;
use super::draw_spans;
use super::vertex_order::VertexOrder;
use crate::scene::Mesh;

/// `|x/w|` and `|y/w|` a left-out cluster stays within: every guard band reaches further, so
/// none of its triangles is clipped in x or y.
const GUARD: f64 = 2.0;

/// `f32` unit roundoff.
const UNIT: f64 = 1.0 / (1u64 << 24) as f64;

/// Depth-clip margin: `w ± z` over the sphere must exceed this fraction of `w`.
const DEPTH_MARGIN: f64 = 1e-5;

/// One cluster in model space.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FaceShape {
    center: DVec3,
    radius: f64,
    /// A cone holding the normals `(b - a) × (c - a)` of its triangles that can cover pixels
    /// (`None`: they span a half space, or none can).
    faces: Option<Cone>,
    /// The least inradius of those triangles (0 when one is flat without two equal corners).
    inradius: f64,
}

/// A mesh's clusters in the draw order of its index buffer, and the workgroups of the compute
/// lighting pass (runs of `workgroup` vertices of the vertex buffer) each one uses.
#[derive(Debug, Default)]
pub struct FaceClusters {
    shapes: Vec<FaceShape>,
    /// Cluster `k` uses the workgroups `groups[starts[k]..starts[k + 1]]`.
    groups: Vec<u32>,
    starts: Vec<usize>,
}

impl FaceClusters {
    /// The clusters of `mesh` drawn in `order` (see [`super::vertex_order`]), with the
    /// compute pass's workgroups of `workgroup` vertices. A cluster with a non-finite position
    /// gets an infinite sphere (it is always drawn).
    pub fn of(mesh: &Mesh, (vertices, triangles): &VertexOrder, workgroup: u32) -> Self {
        let per_cluster: Vec<(FaceShape, Vec<u32>)> = triangles
            .par_chunks(CLUSTER_TRIANGLES)
            .map(|cluster| {
                // Each corner's position looked up once (the order's indirection is random).
                let corners: Vec<[Vec3; 3]> = cluster
                    .iter()
                    .map(|t| t.map(|k| mesh.positions[vertices[k as usize] as usize]))
                    .collect();
                let (lo, hi) = corners
                    .iter()
                    .flatten()
                    .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
                        (lo.min(p), hi.max(p))
                    });
                let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
                let center = (lo + hi) * 0.5;
                let radius = (hi - lo).length() * 0.5 * (1.0 + 1e-12);
                let finite = center.is_finite() && radius.is_finite();
                // Triangles with two equal corners have no window area whatever the view.
                let mut inradius = f64::INFINITY;
                let normals: Vec<DVec3> = corners
                    .iter()
                    .filter(|[a, b, c]| a != b && b != c && c != a)
                    .map(|t| {
                        let [a, b, c] = t.map(Vec3::as_dvec3);
                        let n = (b - a).cross(c - a);
                        let perimeter = a.distance(b) + b.distance(c) + c.distance(a);
                        inradius = inradius.min(n.length() / perimeter);
                        n
                    })
                    .collect();
                // A cluster's vertices fall in a few workgroups (numbered by first use).
                let mut groups: Vec<u32> = Vec::new();
                for &k in cluster.iter().flatten() {
                    if !groups.contains(&(k / workgroup)) {
                        groups.push(k / workgroup);
                    }
                }
                groups.sort_unstable();
                let shape = FaceShape {
                    center: if finite { center } else { DVec3::ZERO },
                    radius: if finite { radius } else { f64::INFINITY },
                    faces: Cone::around(normals.iter().copied()),
                    inradius: if inradius.is_finite() { inradius } else { 0.0 },
                };
                (shape, groups)
            })
            .collect();
        let mut out = Self {
            starts: vec![0],
            ..Self::default()
        };
        for (shape, groups) in per_cluster {
            out.shapes.push(shape);
            out.groups.extend(groups);
            out.starts.push(out.groups.len());
        }
        out
    }

    /// How many clusters there are.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }
}

/// Where an object is drawn: its model → GL clip matrix, the image size, the winding the
/// rasteriser culls and how finely it snaps vertices.
#[derive(Debug, Clone, Copy)]
pub struct View {
    /// Model → GL clip space (before the y flip for Vulkan, which keeps windings).
    pub mvp: DMat4,
    pub width: u32,
    pub height: u32,
    /// The culled winding in GL window space: counter-clockwise (`true`) or clockwise.
    pub ccw_culled: bool,
    /// The device's `subPixelPrecisionBits`.
    pub sub_pixel_bits: u32,
}

/// The centre of projection in model space, as the tests use it.
#[derive(Debug, Clone, Copy)]
enum Eye {
    /// A perspective eye at `at`; a culled triangle has `sign · u · (a − at) > 0` for its unit
    /// normal `u` and any corner `a`, and its area is `|weight|` times that, over `w³`.
    Point { at: DVec3, sign: f64, weight: f64 },
    /// An orthographic view: a culled triangle has `u · towards > 0`.
    Direction { towards: DVec3 },
}

/// Everything per object the per-cluster test needs.
struct Frame {
    eye: Eye,
    rows: [DVec4; 4],
    abs_rows: [DVec4; 4],
    snap: f64,
    width: f64,
    height: f64,
}

/// The centre of projection `E` of `mvp` in homogeneous model coordinates, scaled so that
/// `det(H'a, H'b, H'c) = det(a, b, c, E)` for the rows `x, y, w` of `mvp` (`H'`): by Cauchy–Binet,
/// `E_k = (-1)^(k+1) det(H' without column k)`.
fn centre_of_projection(mvp: DMat4) -> DVec4 {
    let h = [mvp.row(0), mvp.row(1), mvp.row(3)];
    let minor = |k: usize| {
        let cols: Vec<DVec3> = (0..4)
            .filter(|&j| j != k)
            .map(|j| DVec3::new(h[0][j], h[1][j], h[2][j]))
            .collect();
        DMat3::from_cols(cols[0], cols[1], cols[2]).determinant()
    };
    DVec4::new(-minor(0), minor(1), -minor(2), minor(3))
}

impl View {
    fn frame(&self) -> Option<Frame> {
        let rows = [0, 1, 2, 3].map(|i| self.mvp.row(i));
        let e = centre_of_projection(self.mvp);
        if !e.is_finite() || e == DVec4::ZERO {
            return None;
        }
        let sigma = if self.ccw_culled { 1.0 } else { -1.0 };
        let eye = if e.w != 0.0 {
            Eye::Point {
                at: e.truncate() / e.w,
                sign: sigma * e.w.signum(),
                weight: e.w.abs(),
            }
        } else {
            // σ u · (E_w a − e) with E_w = 0.
            Eye::Direction {
                towards: e.truncate() * -sigma,
            }
        };
        Some(Frame {
            eye,
            rows,
            abs_rows: rows.map(DVec4::abs),
            snap: 0.5f64.powi(self.sub_pixel_bits.min(30) as i32),
            width: self.width as f64,
            height: self.height as f64,
        })
    }
}

/// The least and greatest value over the sphere of the affine function `row · (p, 1)`.
fn range(row: DVec4, center: DVec3, radius: f64) -> (f64, f64) {
    let mid = row.truncate().dot(center) + row.w;
    let spread = radius * row.truncate().length();
    (mid - spread, mid + spread)
}

/// The range of `x / w` over the sphere, where `x` and `w` are affine and `w > 0`.
fn ratio_range(x: DVec4, w: (f64, f64), c: DVec3, r: f64) -> (f64, f64) {
    let (lo, hi) = range(x, c, r);
    let (w_min, w_max) = w;
    ((lo / w_min).min(lo / w_max), (hi / w_min).max(hi / w_max))
}

/// An upper bound on how much model → window (pixels) stretches any vector over the sphere.
/// The Jacobian is `J / w` with rows `(W/2)(∇x − X ∇w)` and `(H/2)(∇y − Y ∇w)` for `X = x/w`,
/// `Y = y/w`: its norm at the sphere's centre's `X, Y` exactly (the largest singular value
/// of a 2 × 3 matrix), plus what `X, Y` can move over the sphere.
fn stretch(f: &Frame, c: DVec3, r: f64, w_min: f64, w_max: f64) -> f64 {
    let [x, y, _, w] = f.rows;
    let (gx, gy, gw) = (x.truncate(), y.truncate(), w.truncate());
    let at_centre = |row: DVec4| (row.truncate().dot(c) + row.w) / (gw.dot(c) + w.w);
    let (x0, y0) = (at_centre(x), at_centre(y));
    let a = (gx - gw * x0) * (f.width / 2.0);
    let b = (gy - gw * y0) * (f.height / 2.0);
    let (aa, bb, ab) = (a.length_squared(), b.length_squared(), a.dot(b));
    let centre_norm = ((aa + bb) / 2.0 + (((aa - bb) / 2.0).powi(2) + ab * ab).sqrt()).sqrt();
    let apart = |(lo, hi): (f64, f64), mid: f64| (hi - mid).max(mid - lo).max(0.0);
    let dx = apart(ratio_range(x, (w_min, w_max), c, r), x0) * f.width / 2.0;
    let dy = apart(ratio_range(y, (w_min, w_max), c, r), y0) * f.height / 2.0;
    (centre_norm + gw.length() * dx.hypot(dy)) / w_min
}

/// Whether every triangle of `shape` is culled by the margin (see the module comment).
fn culled(shape: &FaceShape, f: &Frame) -> bool {
    let (Some(cone), c, r) = (shape.faces, shape.center, shape.radius) else {
        return false;
    };
    if shape.inradius <= 0.0 || !r.is_finite() {
        return false;
    }
    let [x, y, z, w] = f.rows;
    let (w_min, w_max) = range(w, c, r);
    let inside = |row: DVec4| range(row, c, r).0;
    if !(w_min > 0.0
        && inside(w + z) > DEPTH_MARGIN * w_max
        && inside(w - z) > DEPTH_MARGIN * w_max
        && [w * GUARD - x, w * GUARD + x, w * GUARD - y, w * GUARD + y]
            .iter()
            .all(|&row| inside(row) > 0.0))
    {
        return false;
    }
    // A lower bound on σ u · (E_w a − e) over the cone's normals and the sphere's points.
    let g = match f.eye {
        Eye::Point { at, sign, weight } => {
            let v = c - at;
            let distance = v.length();
            if distance.is_nan() || distance <= r {
                return false;
            }
            let spread = (r / distance).asin();
            let angle = (cone.axis * sign).dot(v / distance).clamp(-1.0, 1.0).acos()
                + cone.half_angle
                + spread;
            if angle >= std::f64::consts::FRAC_PI_2 {
                return false;
            }
            weight * (distance - r) * angle.cos()
        }
        Eye::Direction { towards } => {
            let Some(d) = towards.try_normalize() else {
                return false;
            };
            let angle = cone.axis.dot(d).clamp(-1.0, 1.0).acos() + cone.half_angle;
            if angle >= std::f64::consts::FRAC_PI_2 {
                return false;
            }
            towards.length() * angle.cos()
        }
    };
    let stretch = stretch(f, c, r, w_min, w_max);
    // How far the vertex stage's f32 product (and the divide and viewport after it) can move
    // a vertex, in pixels: a few roundings of |H| |p|.
    let magnitude = (c.abs() + DVec3::splat(r)).extend(1.0);
    let [ax, ay, _, aw] = f.abs_rows.map(|row| row.dot(magnitude));
    let rounding = |a: f64, size: f64| size / 2.0 * 8.0 * UNIT * (a + GUARD * aw) / w_min;
    let moved = std::f64::consts::SQRT_2
        * (f.snap
            + rounding(ax, f.width).max(rounding(ay, f.height))
            + 4.0 * UNIT * f.width.max(f.height));
    // area ≥ (W H / 8) 2A g / w³, perimeter ≤ stretch 2A / inradius; need area ≥ δ perimeter.
    f.width * f.height * g * shape.inradius >= 8.0 * moved * stretch * w_max.powi(3)
}

/// For each cluster, whether it is drawn (`false`: culled whole by the margin). `None` when
/// the view has no centre of projection to test against (a degenerate matrix).
pub fn visible(clusters: &FaceClusters, view: &View) -> Option<Vec<bool>> {
    let f = view.frame()?;
    Some(clusters.shapes.par_iter().map(|s| !culled(s, &f)).collect())
}

/// The draws of an object drawn whole but for the clusters `visible` leaves out, over its
/// `index_count` indices, lit as `whole` is.
pub fn draws(visible: &[bool], index_count: u32, whole: LightDraw) -> Vec<LightDraw> {
    let sets = visible.iter().map(|&v| v.then_some(())).collect();
    let (spans, size) = draw_spans::spans(sets, |_, _| ());
    spans
        .iter()
        .map(|s| s.draw(size, index_count, (whole.first_light, whole.light_count)))
        .filter(|d| d.index_count > 0)
        .collect()
}

/// The compute pass's workgroups the drawn clusters use, as runs `(first, count)`.
pub fn lit_groups(clusters: &FaceClusters, visible: &[bool]) -> Vec<(u32, u32)> {
    let mut used: Vec<u32> = (0..clusters.len())
        .filter(|&k| visible[k])
        .flat_map(|k| &clusters.groups[clusters.starts[k]..clusters.starts[k + 1]])
        .copied()
        .collect();
    used.sort_unstable();
    used.dedup();
    let mut runs: Vec<(u32, u32)> = Vec::new();
    for g in used {
        match runs.last_mut() {
            Some((first, count)) if *first + *count == g => *count += 1,
            _ => runs.push((g, 1)),
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, Vec3};
    use proptest::prelude::*;

    use super::*;
    use crate::scene::primitives::uv_sphere;

    /// GL window-space signed area (pixels) of a model-space triangle under `mvp`.
    fn window_area(mvp: DMat4, t: [DVec3; 3], width: f64, height: f64) -> f64 {
        let [a, b, c] = t.map(|p| {
            let q = mvp * p.extend(1.0);
            DVec3::new(q.x / q.w * width / 2.0, q.y / q.w * height / 2.0, 0.0)
        });
        (b - a).cross(c - a).z / 2.0
    }

    fn perimeter(mvp: DMat4, t: [DVec3; 3], width: f64, height: f64) -> f64 {
        let [a, b, c] = t.map(|p| {
            let q = mvp * p.extend(1.0);
            DVec3::new(q.x / q.w * width / 2.0, q.y / q.w * height / 2.0, 0.0)
        });
        a.distance(b) + b.distance(c) + c.distance(a)
    }

    fn look_at(eye: DVec3) -> DMat4 {
        glam::camera::rh::view::look_at_mat4(eye.as_vec3(), Vec3::ZERO, Vec3::Y).as_dmat4()
    }

    fn perspective(eye: DVec3, fov_deg: f32, near: f32, far: f32) -> DMat4 {
        let p =
            glam::camera::rh::proj::opengl::perspective(fov_deg.to_radians(), 4.0 / 3.0, near, far);
        p.as_dmat4() * look_at(eye)
    }

    fn orthographic(eye: DVec3, half_width: f32) -> DMat4 {
        let (w, h) = (half_width, half_width * 0.75);
        glam::camera::rh::proj::opengl::orthographic(-w, w, -h, h, 0.1, 100.0).as_dmat4()
            * look_at(eye)
    }

    #[test]
    fn the_centre_of_projection_gives_the_window_area() {
        // det(H'a, H'b, H'c) / (w_a w_b w_c) is twice the NDC area: compare it, through E,
        // with the area worked out from the projected corners.
        let matrices = [
            perspective(DVec3::new(0.3, 0.5, 4.0), 50.0, 0.1, 100.0),
            perspective(DVec3::new(-3.0, 1.0, -2.0), 20.0, 1.0, 10.0)
                * DMat4::from_scale(DVec3::new(-1.0, 2.0, 0.5)),
            orthographic(DVec3::new(1.0, 2.0, 3.0), 1.5),
        ];
        let tris = [
            [DVec3::ZERO, DVec3::X, DVec3::Y],
            [
                DVec3::new(0.2, -0.1, 0.4),
                DVec3::new(-0.5, 0.3, 0.1),
                DVec3::Z,
            ],
            [
                DVec3::new(0.2, 0.1, 0.4),
                DVec3::new(0.5, 0.3, 0.1),
                DVec3::new(0.1, 0.7, -0.3),
            ],
        ];
        for mvp in matrices {
            let e = centre_of_projection(mvp);
            for t in tris {
                let w: f64 = t.iter().map(|p| (mvp * p.extend(1.0)).w).product();
                assert!(w > 0.0);
                let n = (t[1] - t[0]).cross(t[2] - t[0]);
                let det = -n.dot(e.truncate() - e.w * t[0]);
                let area = window_area(mvp, t, 2.0, 2.0);
                assert!(
                    (det / w / 2.0 - area).abs() < 1e-9 * (1.0 + area.abs()),
                    "{det} {area}"
                );
            }
        }
    }

    fn clusters_of(mesh: &Mesh) -> FaceClusters {
        FaceClusters::of(mesh, &super::super::vertex_order::cache_friendly(mesh), 64)
    }

    fn view(mvp: DMat4, ccw_culled: bool) -> View {
        View {
            mvp,
            width: 320,
            height: 240,
            ccw_culled,
            sub_pixel_bits: 8,
        }
    }

    /// Every triangle of every left-out cluster is of the culled winding, by the
    /// perimeter times the snapping's reach (worked out in f64 from the corners themselves),
    /// and stays so when its corners are snapped to the sub-pixel grid.
    fn assert_left_out_are_culled(mesh: &Mesh, v: &View) -> usize {
        let order = super::super::vertex_order::cache_friendly(mesh);
        let clusters = FaceClusters::of(mesh, &order, 64);
        let visible = visible(&clusters, v).expect("a centre of projection");
        let (w, h) = (v.width as f64, v.height as f64);
        let reach = std::f64::consts::SQRT_2 * 0.5f64.powi(v.sub_pixel_bits as i32);
        let sigma = if v.ccw_culled { 1.0 } else { -1.0 };
        let grid = (1u32 << v.sub_pixel_bits) as f64;
        for (k, cluster) in order.1.chunks(CLUSTER_TRIANGLES).enumerate() {
            if visible[k] {
                continue;
            }
            for tri in cluster {
                let t = tri.map(|i| mesh.positions[order.0[i as usize] as usize].as_dvec3());
                for p in t {
                    let q = v.mvp * p.extend(1.0);
                    assert!(
                        q.w > 0.0 && q.z > -q.w && q.z < q.w,
                        "cluster {k}: clipped corner {q}"
                    );
                    assert!(
                        q.x.abs() < 2.0 * q.w && q.y.abs() < 2.0 * q.w,
                        "cluster {k}: {q}"
                    );
                }
                let area = window_area(v.mvp, t, w, h);
                let p = perimeter(v.mvp, t, w, h);
                assert!(
                    sigma * area >= reach * p,
                    "cluster {k}: area {area}, perimeter {p}"
                );
                let snapped = t.map(|p| {
                    let q = v.mvp * p.extend(1.0);
                    let s = |x: f64| (x * grid).round() / grid;
                    DVec3::new(s(q.x / q.w * w / 2.0), s(q.y / q.w * h / 2.0), 0.0)
                });
                let s_area = (snapped[1] - snapped[0]).cross(snapped[2] - snapped[0]).z;
                assert!(sigma * s_area > 0.0, "cluster {k}: snapped area {s_area}");
            }
        }
        visible.iter().filter(|v| !**v).count()
    }

    #[test]
    fn the_far_side_of_a_sphere_is_left_out_in_perspective_and_orthographic_views() {
        let mesh = uv_sphere(64, 128, 1.0);
        let n = clusters_of(&mesh).len();
        for (name, mvp) in [
            (
                "perspective",
                perspective(DVec3::new(0.0, 0.5, 4.0), 45.0, 0.1, 100.0),
            ),
            ("orthographic", orthographic(DVec3::new(2.0, 1.0, 3.0), 1.5)),
        ] {
            // An outward sphere under GL's usual projection hides its clockwise faces.
            let left_out = assert_left_out_are_culled(&mesh, &view(mvp, false));
            // The far side's clusters whose faces' cone fits: a few tens of degrees of them.
            assert!(
                left_out > n / 8 && left_out < n / 2,
                "{name}: {left_out} of {n}"
            );
            // Culling the counter-clockwise (visible) faces leaves out the near side.
            let near = assert_left_out_are_culled(&mesh, &view(mvp, true));
            assert!(near > n / 16, "{name}: {near} of {n}");
        }
    }

    #[test]
    fn clusters_near_the_near_plane_or_far_outside_the_view_are_drawn() {
        let mesh = uv_sphere(64, 128, 1.0);
        let n = clusters_of(&mesh).len();
        // The eye inside the sphere, looking at its side: every face turns away from it, but
        // only those wholly in front of the near plane (and within the guard band) are left
        // out (checked per triangle by assert_left_out_are_culled).
        let view_from = |eye: DVec3| {
            let p = glam::camera::rh::proj::opengl::perspective(1.2, 4.0 / 3.0, 0.1, 10.0);
            let look = glam::camera::rh::view::look_at_mat4(eye.as_vec3(), Vec3::X, Vec3::Y);
            p.as_dmat4() * look.as_dmat4()
        };
        let inside = assert_left_out_are_culled(&mesh, &view(view_from(DVec3::ZERO), false));
        assert!(inside > 0 && inside < n / 2, "{inside} of {n}");
        // Seen from far aside, the sphere lies beyond the guard band: nothing is left out.
        let aside = perspective(DVec3::new(0.0, 0.0, 4.0), 45.0, 0.1, 100.0)
            * DMat4::from_translation(DVec3::new(12.0, 0.0, 0.0));
        assert_eq!(assert_left_out_are_culled(&mesh, &view(aside, false)), 0);
    }

    #[test]
    fn flat_triangles_and_coarse_snapping_keep_clusters_drawn() {
        // A fan of slivers: nothing can be left out with 0 inradius.
        let mut mesh = uv_sphere(8, 16, 1.0);
        let v0 = mesh.positions.len() as u32;
        for p in [
            Vec3::new(0.0, 0.0, -1.5),
            Vec3::new(0.1, 0.0, -1.5),
            Vec3::new(0.2, 0.0, -1.5),
        ] {
            mesh.positions.push(p);
            mesh.normals.push(Vec3::Z);
        }
        mesh.indices = vec![[v0, v0 + 1, v0 + 2]; 64];
        let mvp = perspective(DVec3::new(0.0, 0.0, 4.0), 45.0, 0.1, 100.0);
        let clusters = clusters_of(&mesh);
        assert_eq!(visible(&clusters, &view(mvp, false)).expect("eye"), [true]);
        // A sphere 1000 pixels wide in a 320-pixel window's worth of snapping at 0 bits:
        // the margin grows with the snap, leaving fewer clusters out.
        let sphere = uv_sphere(64, 128, 1.0);
        let fine = assert_left_out_are_culled(&sphere, &view(mvp, false));
        let coarse = assert_left_out_are_culled(
            &sphere,
            &View {
                sub_pixel_bits: 0,
                ..view(mvp, false)
            },
        );
        assert!(coarse < fine, "{coarse} against {fine}");
    }

    #[test]
    fn draws_skip_left_out_clusters_and_groups_cover_the_drawn_vertices() {
        let mesh = uv_sphere(64, 128, 1.0);
        let order = super::super::vertex_order::cache_friendly(&mesh);
        let clusters = FaceClusters::of(&mesh, &order, 64);
        let mvp = perspective(DVec3::new(0.0, 0.5, 4.0), 45.0, 0.1, 100.0);
        let visible = visible(&clusters, &view(mvp, false)).expect("eye");
        let count = order.1.len() as u32 * 3;
        let whole = LightDraw {
            first_index: 0,
            index_count: count,
            first_light: 3,
            light_count: 2,
        };
        let draws = draws(&visible, count, whole);
        let mut drawn = vec![false; order.1.len()];
        for d in &draws {
            assert_eq!((d.first_light, d.light_count), (3, 2));
            for t in d.first_index / 3..(d.first_index + d.index_count) / 3 {
                drawn[t as usize] = true;
            }
        }
        for (t, &is) in drawn.iter().enumerate() {
            assert_eq!(is, visible[t / CLUSTER_TRIANGLES], "triangle {t}");
        }
        let groups = lit_groups(&clusters, &visible);
        let mut lit = vec![false; order.0.len().div_ceil(64)];
        for (first, n) in groups {
            lit[first as usize..(first + n) as usize].fill(true);
        }
        for (t, tri) in order.1.iter().enumerate() {
            if drawn[t] {
                assert!(tri.iter().all(|&k| lit[k as usize / 64]), "triangle {t}");
            }
        }
        assert!(lit.contains(&false));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Under random rotations, non-uniform (also mirroring) scales, translations and either
        /// projection, every left-out cluster's triangles are culled by the margin.
        #[test]
        fn a_left_out_cluster_is_culled_under_any_view(
            angles in prop::array::uniform3(-3.2f64..3.2),
            scale in prop::array::uniform3(0.3f64..1.5),
            mirror in any::<bool>(),
            shift in prop::array::uniform3(-1.0f64..1.0),
            distance in 6.0f64..30.0,
            ortho in any::<bool>(),
            ccw_culled in any::<bool>(),
        ) {
            let mesh = uv_sphere(64, 128, 1.0);
            let rotation = DQuat::from_euler(glam::EulerRot::XYZ, angles[0], angles[1], angles[2]);
            let s = DVec3::from(scale) * DVec3::new(if mirror { -1.0 } else { 1.0 }, 1.0, 1.0);
            let model = DMat4::from_scale_rotation_translation(s, rotation, DVec3::from(shift));
            let eye = DVec3::new(0.3, 0.4, 1.0).normalize() * distance;
            let camera = if ortho {
                orthographic(eye, 3.0)
            } else {
                perspective(eye, 40.0, 0.1, 100.0)
            };
            let left_out = assert_left_out_are_culled(&mesh, &view(camera * model, ccw_culled));
            // The sphere is in view and its triangles are several pixels wide.
            prop_assert!(distance > 15.0 || left_out > 0, "nothing left out");
        }
    }
}
