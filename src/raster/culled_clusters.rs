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
    /// Workgroups in all: one past the last any cluster uses.
    group_count: usize,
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
        out.group_count = out.groups.iter().max().map_or(0, |&g| g as usize + 1);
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
    // Marked in a table of all workgroups (each upload: no sort of the clusters' lists).
    let mut used = vec![false; clusters.group_count];
    for k in (0..clusters.len()).filter(|&k| visible[k]) {
        for &g in &clusters.groups[clusters.starts[k]..clusters.starts[k + 1]] {
            used[g as usize] = true;
        }
    }
    let mut runs: Vec<(u32, u32)> = Vec::new();
    for (g, _) in used.iter().enumerate().filter(|(_, u)| **u) {
        let g = g as u32;
        match runs.last_mut() {
            Some((first, count)) if *first + *count == g => *count += 1,
            _ => runs.push((g, 1)),
        }
    }
    runs
}

#[cfg(test)]
#[path = "culled_clusters_tests.rs"]
mod tests;
