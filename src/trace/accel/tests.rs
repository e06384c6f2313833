//! The acceleration structure against single rays, packets, brute force and itself.

use super::*;

fn quad(scale: f32) -> Vec<[Vec3; 3]> {
    let p = |x: f32, y: f32| Vec3::new(x * scale, y * scale, 0.0);
    vec![
        [p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0)],
        [p(-1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
    ]
}

#[test]
fn hits_at_every_scale_and_reports_world_distance() {
    for scale in [1e-4, 1.0, 1e5] {
        let (accel, order) = Accel::build(&quad(scale));
        assert_eq!(order.len(), 2);
        let o = Vec3::new(0.1 * scale, 0.2 * scale, 3.0 * scale);
        let h = accel.closest_hit(o, -Vec3::Z, f32::INFINITY).expect("hit");
        assert!((h.t / (3.0 * scale) - 1.0).abs() < 1e-5, "{scale}: {}", h.t);
        assert!(accel.occluded(o, -Vec3::Z, 4.0 * scale));
        assert!(!accel.occluded(o, -Vec3::Z, 2.9 * scale));
        assert!(accel.closest_hit(o, Vec3::Z, f32::INFINITY).is_none());
    }
}

#[test]
fn axis_parallel_rays_near_a_box_face_still_hit() {
    // A wall at z = 0 spanning x in [-1, 1]; a ray at x just inside the edge, along -z.
    let (accel, _) = Accel::build(&quad(1.0));
    let x = 1.0f32.next_down();
    assert!(
        accel
            .closest_hit(Vec3::new(x, 0.0, 1.0), -Vec3::Z, f32::INFINITY)
            .is_some()
    );
}

#[test]
fn single_and_duplicated_triangles_build_and_hit() {
    let one = vec![quad(1.0)[0]];
    let (accel, order) = Accel::build(&one);
    assert_eq!(order, vec![0]);
    let o = Vec3::new(0.5, -0.5, 1.0);
    assert!(accel.closest_hit(o, -Vec3::Z, f32::INFINITY).is_some());
    let twice = vec![one[0], one[0], one[0]];
    let (accel, _) = Accel::build(&twice);
    assert!(accel.occluded(o, -Vec3::Z, 2.0));
}

/// A sphere with a box of random triangles inside, so that rays hit near and far.
fn test_mesh() -> Vec<[Vec3; 3]> {
    let m = crate::scene::primitives::uv_sphere(40, 80, 1.0);
    let mut tris: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
    let r = |k: u32| super::super::sampler::hash(k) as f32 / u32::MAX as f32 - 0.5;
    for i in 0..300u32 {
        let c = Vec3::new(r(i * 9), r(i * 9 + 1), r(i * 9 + 2)) * 1.2;
        tris.push(
            [0, 1, 2]
                .map(|k| c + Vec3::new(r(i * 9 + 3 + k), r(i * 9 + 4 + k), r(i * 9 + 5 + k)) * 0.3),
        );
    }
    tris
}

/// Packets find what eight single rays find: the same hits and misses at the same
/// distances, and the same occlusion, for coherent packets (one origin, nearby directions), scattered ones, ones
/// whose rays differ in dominant axis (traced one by one), and with a distance limit.
#[test]
fn packets_agree_with_single_rays() {
    // A tree, and a small scene tested without one (flat, also for packets).
    let small = {
        let m = crate::scene::primitives::uv_sphere(4, 8, 1.0);
        let mut t: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
        t.extend(test_mesh().into_iter().rev().take(12));
        t
    };
    assert!(small.len() <= MAX_FLAT_TRIANGLES);
    for tris in [test_mesh(), small] {
        packets_agree_on(&tris);
    }
}

fn packets_agree_on(tris: &[[Vec3; 3]]) {
    let (accel, _) = Accel::build(tris);
    let r = |k: u32| super::super::sampler::hash(k ^ 0x51ed_270b) as f32 / u32::MAX as f32;
    let (mut hits, mut rays) = (0, 0);
    for p in 0..3000u32 {
        let eye = Vec3::new(r(p * 7) - 0.5, r(p * 7 + 1) - 0.5, 3.0 + r(p * 7 + 2));
        let aim = Vec3::new(r(p * 7 + 3) - 0.5, r(p * 7 + 4) - 0.5, 0.0) * 2.5;
        let spread = if p % 3 == 0 { 0.5 } else { 0.01 };
        let packet: [(Vec3, Vec3); 8] = std::array::from_fn(|l| {
            let k = p * 64 + l as u32 * 4;
            let o = if p % 5 == 0 {
                eye + Vec3::new(r(k), r(k + 1), 0.0) * 0.1
            } else {
                eye
            };
            let jitter = Vec3::new(r(k + 2) - 0.5, r(k + 3) - 0.5, 0.0) * spread;
            (o, (aim + jitter - o).normalize())
        });
        let t_max = if p % 4 == 0 { 3.2 } else { f32::INFINITY };
        let got = accel.closest_hit8(&packet, t_max);
        let occluded = accel.occluded8(&packet, t_max);
        for (l, (o, d)) in packet.iter().enumerate() {
            let want = accel.closest_hit(*o, *d, t_max);
            assert_eq!(
                occluded & (1 << l) != 0,
                accel.occluded(*o, *d, t_max),
                "packet {p} lane {l}: occlusion"
            );
            rays += 1;
            match (want, got[l]) {
                (None, None) => {}
                (Some(w), Some(g)) => {
                    hits += 1;
                    assert_eq!(w.t, g.t, "packet {p} lane {l}");
                    if w.prim == g.prim {
                        assert_eq!(w.b, g.b);
                    }
                }
                other => panic!("packet {p} lane {l}: {other:?}"),
            }
        }
    }
    assert!(hits > rays / 3 && hits < rays, "{hits} of {rays}");
}

/// Prefetching (on for trees larger than the caches) is only a hint: the same answers.
#[test]
fn prefetching_changes_no_answer() {
    let (mut accel, _) = Accel::build(&test_mesh());
    let r = |k: u32| super::super::sampler::hash(k) as f32 / u32::MAX as f32 - 0.5;
    let rays: Vec<(Vec3, Vec3)> = (0..2000u32)
        .map(|i| {
            let o = Vec3::new(r(i * 6), r(i * 6 + 1), r(i * 6 + 2)) * 3.0;
            let d = Vec3::new(r(i * 6 + 3), r(i * 6 + 4), r(i * 6 + 5)).normalize();
            (o, d)
        })
        .collect();
    let answers = |a: &Accel| -> Vec<(Option<Hit>, bool)> {
        rays.iter()
            .map(|(o, d)| {
                (
                    a.closest_hit(*o, *d, f32::INFINITY),
                    a.occluded(*o, *d, 2.0),
                )
            })
            .collect()
    };
    let before = answers(&accel);
    accel.bvh.prefetch = !accel.bvh.prefetch;
    assert_eq!(answers(&accel), before);
    assert!(before.iter().filter(|(h, _)| h.is_some()).count() > 500);
}

/// Thousands of copies of one triangle (collapsed geometry, instances left at the origin)
/// once made obvhs's PLOC quadratic (32k copies: 25 s); they are grouped before the build.
/// The bound is a guard against that, not a speed target.
#[test]
fn many_identical_triangles_build_quickly_and_hit() {
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let (accel, order) = Accel::build(&vec![t; 40_000]);
    assert!(
        accel.build_time.as_secs_f64() < 5.0,
        "{:?}",
        accel.build_time
    );
    let mut sorted = order.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        (0..40_000).collect::<Vec<u32>>(),
        "every triangle, once"
    );
    let o = Vec3::new(0.2, 0.3, 1.0);
    let h = accel.closest_hit(o, -Vec3::Z, f32::INFINITY).expect("hit");
    assert!((h.t - 1.0).abs() < 1e-6);
    assert!(accel.occluded(o, -Vec3::Z, 2.0));
    assert!(accel.closest_hit(o, Vec3::Z, f32::INFINITY).is_none());
}

/// Copies of a mesh on top of each other next to distinct triangles: every ray finds the
/// distance a brute-force loop over all triangles finds.
#[test]
fn grouped_copies_trace_like_brute_force() {
    let m = crate::scene::primitives::uv_sphere(6, 12, 1.0);
    let mut tris: Vec<[Vec3; 3]> = Vec::new();
    for _ in 0..30 {
        tris.extend((0..m.triangle_count()).map(|t| m.triangle(t)));
    }
    tris.extend(
        test_mesh()
            .into_iter()
            .map(|t| t.map(|p| p * 0.5 + Vec3::X)),
    );
    let (accel, _) = Accel::build(&tris);
    let r = |k: u32| super::super::sampler::hash(k ^ 0x0bad_cafe) as f32 / u32::MAX as f32;
    let mut hits = 0;
    for i in 0..1500u32 {
        let o = Vec3::new(r(i * 6), r(i * 6 + 1), r(i * 6 + 2)) * 6.0 - 3.0;
        let aim = Vec3::new(
            r(i * 6 + 3) * 2.5 - 1.0,
            r(i * 6 + 4) * 2.0 - 1.0,
            r(i * 6 + 5) * 2.0 - 1.0,
        );
        let d = (aim - o).normalize();
        let frame = RayFrame::new(Vec3A::from(o), Vec3A::from(d));
        let brute = tris
            .iter()
            .filter_map(|t| super::triangle::intersect(&frame, &t.map(Vec3A::from), f32::INFINITY))
            .map(|h| h.t)
            .fold(f32::INFINITY, f32::min);
        match accel.closest_hit(o, d, f32::INFINITY) {
            Some(h) => {
                hits += 1;
                assert!(
                    (h.t - brute).abs() <= 1e-5 * brute,
                    "ray {i}: {} vs {brute}",
                    h.t
                );
            }
            None => assert!(
                brute.is_infinite(),
                "ray {i} missed what brute force hit at {brute}"
            ),
        }
    }
    assert!(hits > 300, "{hits}");
}

/// The queries that skip rejected hits (a cut-out's holes) find what a brute-force loop over
/// all triangles finds when it skips the same ones: the nearest kept hit, and occlusion by a
/// kept one, through the tree and in a scene small enough for the flat set (which they
/// bypass), for copies of one mesh on top of each other too (one copy kept, another not).
#[test]
fn accepted_hits_trace_like_brute_force() {
    let m = crate::scene::primitives::uv_sphere(6, 12, 1.0);
    let mut big: Vec<[Vec3; 3]> = Vec::new();
    for _ in 0..3 {
        big.extend((0..m.triangle_count()).map(|t| m.triangle(t)));
    }
    big.extend(
        test_mesh()
            .into_iter()
            .map(|t| t.map(|p| p * 0.5 + Vec3::X)),
    );
    let sphere = crate::scene::primitives::uv_sphere(4, 8, 1.0);
    let mut small: Vec<[Vec3; 3]> = (0..sphere.triangle_count())
        .map(|t| sphere.triangle(t))
        .collect();
    small.extend(quad(0.5));
    assert!(small.len() <= MAX_FLAT_TRIANGLES);
    // Kept: two triangles in three, and the third where the hit is near its first vertex.
    let keep = |input: usize, b: [f32; 3]| !input.is_multiple_of(3) || b[0] > 0.5;
    for tris in [big, small] {
        let (accel, order) = Accel::build(&tris);
        let r = |k: u32| super::super::sampler::hash(k ^ 0x5eed_1234) as f32 / u32::MAX as f32;
        let (mut hits, mut rejected) = (0, 0);
        for i in 0..1500u32 {
            let o = Vec3::new(r(i * 6), r(i * 6 + 1), r(i * 6 + 2)) * 6.0 - 3.0;
            let aim = Vec3::new(r(i * 6 + 3), r(i * 6 + 4), r(i * 6 + 5)) * 2.0 - 1.0;
            let d = (aim - o).normalize();
            let t_max = if i % 4 == 0 { 3.0 } else { f32::INFINITY };
            let frame = RayFrame::new(Vec3A::from(o), Vec3A::from(d));
            let all: Vec<(usize, f32, [f32; 3])> = tris
                .iter()
                .enumerate()
                .filter_map(|(j, t)| {
                    let h = super::triangle::intersect(&frame, &t.map(Vec3A::from), t_max)?;
                    Some((j, h.t, h.b))
                })
                .collect();
            let brute = all
                .iter()
                .filter(|&&(j, _, b)| keep(j, b))
                .map(|h| h.1)
                .fold(f32::INFINITY, f32::min);
            rejected += all.iter().filter(|&&(j, _, b)| !keep(j, b)).count();
            let accept = |prim: u32, b: [f32; 3]| keep(order[prim as usize] as usize, b);
            match accel.closest_hit_where(o, d, t_max, accept) {
                Some(h) => {
                    hits += 1;
                    assert!(
                        (h.t - brute).abs() <= 1e-5 * brute,
                        "ray {i}: {} vs {brute}",
                        h.t
                    );
                    assert!(accept(h.prim, h.b), "ray {i}: a rejected hit");
                }
                None => assert!(brute.is_infinite(), "ray {i} missed a kept hit at {brute}"),
            }
            assert_eq!(
                accel.occluded_where(o, d, t_max, accept),
                brute.is_finite(),
                "ray {i}: occlusion"
            );
        }
        assert!(
            hits > 200 && rejected > 100,
            "{hits} hits, {rejected} rejected"
        );
    }
}

/// A scene small enough for the flat set finds, ray by ray, what the BVH finds: the same
/// distances and barycentrics for closest hits (the primitive too, except at exact ties on
/// a shared edge) and the same occlusion, including rays aimed at shared edges and vertices.
#[cfg(target_arch = "x86_64")]
#[test]
fn flat_set_traces_like_the_bvh() {
    let m = crate::scene::primitives::uv_sphere(4, 8, 1.0);
    let mut tris: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
    tris.extend(quad(0.5));
    assert!(tris.len() <= MAX_FLAT_TRIANGLES && tris.len() > 40);
    let (flat, _) = Accel::build(&tris);
    assert_eq!(
        flat.flat.is_some(),
        std::arch::is_x86_feature_detected!("avx")
    );
    let (mut bvh, _) = Accel::build(&tris);
    bvh.flat = None;
    let r = |k: u32| super::super::sampler::hash(k ^ 0x7a3c_11d5) as f32 / u32::MAX as f32;
    let (mut hits, mut occluded) = (0, 0);
    for i in 0..20_000u32 {
        let o = Vec3::new(r(i * 7), r(i * 7 + 1), r(i * 7 + 2)) * 4.0 - 2.0;
        let aim = if i % 4 == 0 {
            // A triangle's edge midpoint or vertex: shared with a neighbour.
            let t = tris[(i as usize / 4) % tris.len()];
            if i % 8 == 0 {
                (t[0] + t[1]) * 0.5
            } else {
                t[2]
            }
        } else {
            Vec3::new(r(i * 7 + 3), r(i * 7 + 4), r(i * 7 + 5)) * 2.0 - 1.0
        };
        let d = (aim - o).normalize();
        let t_max = if i % 3 == 0 { 1.5 } else { f32::INFINITY };
        let (a, b) = (flat.closest_hit(o, d, t_max), bvh.closest_hit(o, d, t_max));
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                hits += 1;
                assert_eq!(a.t, b.t, "ray {i}");
                if a.prim == b.prim {
                    assert_eq!(a.b, b.b, "ray {i}");
                }
            }
            other => panic!("ray {i}: {other:?}"),
        }
        let occ = flat.occluded(o, d, t_max);
        assert_eq!(occ, bvh.occluded(o, d, t_max), "ray {i}");
        occluded += usize::from(occ);
    }
    assert!(
        hits > 8000 && occluded > 8000,
        "{hits} hits, {occluded} occluded"
    );
}

#[test]
fn empty_scene_misses() {
    let (accel, _) = Accel::build(&[]);
    assert!(
        accel
            .closest_hit(Vec3::ZERO, Vec3::X, f32::INFINITY)
            .is_none()
    );
    assert!(!accel.occluded(Vec3::ZERO, Vec3::X, f32::INFINITY));
}

/// The memory a UV sphere's tree takes is what its layout says: 224-byte nodes, 144-byte blocks
/// (no stored indices) and one 4-byte number per block, with sibling leaves sharing blocks so
/// that almost every lane holds a triangle of its own. Fails if padding or indices come back.
#[test]
fn memory_per_triangle_is_what_the_layout_says() {
    assert_eq!(size_of::<wide::WideNode>(), 224);
    assert_eq!(size_of::<block::TriangleBlock>(), 144);
    let m = crate::scene::primitives::uv_sphere(100, 200, 1.0);
    let tris: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
    let (accel, order) = Accel::build(&tris);
    let b = &accel.bvh;
    assert_eq!(
        accel.memory_bytes(),
        224 * b.nodes.len() + (144 + 4) * b.blocks.len()
    );
    // Every triangle is in exactly one lane of one leaf, and lane `l` of block `k` is
    // triangle `first_prim[k] + l` of `order`.
    let mut seen = vec![false; tris.len()];
    let mut leaves = 0;
    for node in &b.nodes {
        for (slot, &c) in node.child.iter().enumerate() {
            if c & wide::LEAF == 0 || node.planes[0][slot] > node.planes[3][slot] {
                continue;
            }
            leaves += 1;
            let (k, mut lanes) = wide::leaf_lanes(c);
            while lanes != 0 {
                let l = lanes.trailing_zeros();
                lanes &= lanes - 1;
                let prim = (b.first_prim[k] + l) as usize;
                let t = tris[order[prim] as usize];
                for (v, p) in t.iter().enumerate() {
                    let lane = Vec3::new(
                        b.blocks[k].v[v][0][l as usize],
                        b.blocks[k].v[v][1][l as usize],
                        b.blocks[k].v[v][2][l as usize],
                    );
                    assert_eq!(lane, *p * accel.scale, "block {k} lane {l}");
                }
                assert!(!std::mem::replace(&mut seen[prim], true), "{prim} twice");
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
    let lanes = 4 * b.blocks.len();
    let per_triangle = accel.memory_bytes() as f64 / tris.len() as f64;
    let report = format!(
        "{} triangles in {leaves} leaves, {} blocks ({:.1} % of lanes used), {} nodes: \
         {per_triangle:.1} bytes a triangle",
        tris.len(),
        b.blocks.len(),
        100.0 * tris.len() as f64 / lanes as f64,
        b.nodes.len(),
    );
    eprintln!("{report}");
    // Nearby leaves fill each other's blocks: with a block to each leaf, as before, this
    // sphere used 80 % of its lanes at 73.6 bytes a triangle (now 93.5 %, 63.4 bytes).
    assert!(tris.len() as f64 >= 0.9 * lanes as f64, "{report}");
    assert!(per_triangle <= 64.0, "{report}");
}
