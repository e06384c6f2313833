//! The per-cluster test against f64 window areas and snapping, under random views.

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
    let p = glam::camera::rh::proj::opengl::perspective(fov_deg.to_radians(), 4.0 / 3.0, near, far);
    p.as_dmat4() * look_at(eye)
}

fn orthographic(eye: DVec3, half_width: f32) -> DMat4 {
    let (w, h) = (half_width, half_width * 0.75);
    glam::camera::rh::proj::opengl::orthographic(-w, w, -h, h, 0.1, 100.0).as_dmat4() * look_at(eye)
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
