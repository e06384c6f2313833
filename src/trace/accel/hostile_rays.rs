//! Rays no renderer should make (NaN, infinite or zero directions, NaN origins and limits) and
//! far-apart geometry: every query returns, the traversals' stacks stay bounded, hits stay right.

use super::node::NodeRay;
use super::triangle::RayFrame;
use super::*;

/// A closed sphere with 800 triangles: big enough for a tree (not the flat set).
fn sphere() -> Vec<[Vec3; 3]> {
    let m = crate::scene::primitives::uv_sphere(20, 20, 1.0);
    (0..m.triangle_count()).map(|t| m.triangle(t)).collect()
}

/// A sphere small enough for the flat set of [`super::flat`].
fn small_sphere() -> Vec<[Vec3; 3]> {
    let m = crate::scene::primitives::uv_sphere(4, 8, 1.0);
    (0..m.triangle_count()).map(|t| m.triangle(t)).collect()
}

const NAN: f32 = f32::NAN;
const INF: f32 = f32::INFINITY;

fn bad_directions() -> Vec<Vec3> {
    vec![
        Vec3::splat(NAN),
        Vec3::new(NAN, 0.0, -1.0),
        Vec3::new(0.0, 0.0, NAN),
        Vec3::splat(INF),
        Vec3::new(INF, 0.0, 0.0),
        Vec3::new(0.0, -INF, 0.0),
        Vec3::new(INF, -INF, NAN),
        Vec3::ZERO,
        Vec3::new(-0.0, 0.0, -0.0),
    ]
}

/// Every query with a hostile ray returns and finds nothing, in the tree and in the flat set,
/// one by one and in packets, where the good rays of the same packet keep their answers.
#[test]
fn hostile_rays_return_and_hit_nothing() {
    for tris in [sphere(), small_sphere()] {
        let (accel, _) = Accel::build(&tris);
        let good = (Vec3::new(0.1, 0.2, 3.0), -Vec3::Z);
        assert!(accel.closest_hit(good.0, good.1, INF).is_some());
        let mut bad: Vec<(Vec3, Vec3, f32)> = bad_directions()
            .into_iter()
            .map(|d| (good.0, d, INF))
            .collect();
        // Rays from inside, where every box is entered.
        bad.extend(bad_directions().into_iter().map(|d| (Vec3::ZERO, d, INF)));
        for o in [
            Vec3::splat(NAN),
            Vec3::new(0.0, INF, 0.0),
            Vec3::splat(-INF),
        ] {
            bad.push((o, -Vec3::Z, INF));
        }
        bad.push((good.0, good.1, NAN));
        bad.push((Vec3::ZERO, Vec3::X, NAN));
        for &(o, d, t) in &bad {
            assert_eq!(accel.closest_hit(o, d, t), None, "{o} {d} {t}");
            assert!(!accel.occluded(o, d, t), "{o} {d} {t}");
            // The bad ray in every lane of otherwise coherent packets.
            for lane in 0..8 {
                let rays: [(Vec3, Vec3); 8] = std::array::from_fn(|l| {
                    if l == lane {
                        (o, d)
                    } else {
                        let j = Vec3::new(l as f32 * 0.01, 0.0, 0.0);
                        (good.0, (good.1 + j).normalize())
                    }
                });
                let hits = accel.closest_hit8(&rays, t);
                let mask = accel.occluded8(&rays, t);
                for (l, &(ro, rd)) in rays.iter().enumerate() {
                    assert_eq!(hits[l], accel.closest_hit(ro, rd, t), "lane {l} of {o} {d}");
                    assert_eq!(mask & (1 << l) != 0, accel.occluded(ro, rd, t));
                }
                assert_eq!(hits[lane], None);
            }
        }
    }
}

/// Below the entry check, the walks themselves end for a NaN ray (which the slab test lets into
/// every child, empty slots included): each inner node is entered at most once.
#[test]
fn walks_end_for_nan_rays_that_enter_every_child() {
    let (accel, _) = Accel::build(&sphere());
    assert!(!accel.bvh.nodes.is_empty());
    let frame = RayFrame::new(Vec3A::splat(NAN), Vec3A::new(0.0, 0.0, -1.0));
    let node_ray = NodeRay::new(Vec3A::splat(NAN), Vec3A::new(1e20, 1e20, -1.0));
    let b = &accel.bvh;
    assert_eq!(
        traverse::closest_portable::<2, _>(b, &node_ray, &frame, INF, &Every),
        None
    );
    assert!(!traverse::any_portable::<2, _>(
        b, &node_ray, &frame, INF, &Every
    ));
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present.
        unsafe {
            assert_eq!(
                traverse::closest_avx::<2, _>(b, &node_ray, &frame, INF, &Every),
                None
            );
            assert!(!traverse::any_avx::<2, _>(
                b, &node_ray, &frame, INF, &Every
            ));
            let rays = [(Vec3::splat(NAN), -Vec3::Z); 8];
            let (kz, packet) = super::packet::prepare(&rays, accel.scale, INF)
                .expect("NaN rays share the fallback axis");
            assert_eq!(kz, 2);
            let hits = super::packet::closest::<2>(b, &packet);
            assert_eq!(hits, [None; 8]);
            assert_eq!(super::packet::occluded::<2>(b, &packet), 0);
        }
    }
}

/// A sphere plus one far cube (non-degenerate in f32: a hundredth of its distance across), at
/// 1e10, 1e30 and near f32's largest number: every ray finds what it finds without the cube (on
/// the sphere, at the same distance and triangle), and rays beside the sphere hit the cube.
#[test]
fn far_objects_change_no_hit() {
    let m = crate::scene::primitives::uv_sphere(30, 60, 1.0);
    let sphere: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
    let (alone, alone_order) = Accel::build(&sphere);
    for far in [1e10f32, 1e30, 3.0e38] {
        let half = far * 0.01;
        let c = crate::scene::primitives::cube(2.0 * half);
        let mut tris = sphere.clone();
        tris.extend((0..c.triangle_count()).map(|t| {
            c.triangle(t)
                .map(|p| Vec3::new(p.x, p.y, p.z.clamp(-half, half) - far + half))
        }));
        let (accel, order) = Accel::build(&tris);
        let mut hits = 0;
        for i in 0..400u32 {
            let (x, y) = ((i % 20) as f32 / 9.5 - 1.0, (i / 20) as f32 / 9.5 - 1.0);
            let o = Vec3::new(x * 1.1, y * 1.1, 3.0);
            let d = (Vec3::new(x * 0.2, y * 0.2, 0.0) - o).normalize();
            let want = alone.closest_hit(o, d, INF);
            let got = accel.closest_hit(o, d, INF);
            match (want, got) {
                (Some(w), Some(g)) => {
                    hits += 1;
                    assert!((g.t / w.t - 1.0).abs() < 1e-5, "far {far}: {} {}", g.t, w.t);
                    assert_eq!(alone_order[w.prim as usize], order[g.prim as usize]);
                }
                // Rays past the sphere go on to the far cube, far away.
                (None, Some(g)) => assert!(g.t > far * 0.9, "far {far}: {}", g.t),
                other => panic!("far {far}, ray {i}: {other:?}"),
            }
            assert_eq!(want.is_some(), accel.occluded(o, d, 10.0));
        }
        assert!(hits > 200, "far {far}: {hits}");
        // Beside the sphere, straight at the cube's face at z = far·(−1 + 0.02). Beyond 1e10
        // the frame that keeps the sphere's triangle tests finite cannot also hold the products
        // of a cube 1e28 across (no f32 frame holds both; see `build_space`): the near
        // geometry wins, and rays miss such a cube rather than the sphere.
        if far <= 1e10 {
            let o = Vec3::new(5.0, 0.0, 3.0);
            let g = accel.closest_hit(o, -Vec3::Z, INF).expect("the far cube");
            let want = 3.0 + far - 2.0 * half;
            assert!((g.t / want - 1.0).abs() < 1e-4, "far {far}: {} {want}", g.t);
        }
    }
}
