#!/usr/bin/env python3
"""Mitsuba 3 (LLVM variant, Embree inside) on the ray sets and the Cornell box of `benches/trace.rs`,
so that illum's figures can be compared with it on the machine at hand.

The issue's Embree and Mitsuba figures were measured on one machine; when the machine changes
(another CPU model), run this next to `cargo bench --bench trace` and compare ratios, not the
figures written down elsewhere.

Set-up (Debian 12): `apt-get install libllvm19 && pip install mitsuba numpy`, then
    python3 benches/mitsuba/side_by_side.py [rays|cbox|all]
It prints, fastest of 5 after a warm-up (the warm-up pays for the JIT compile):
  * rays/s of closest-hit (`ray_intersect_preliminary`: distance, triangle, barycentrics) and
    occlusion (`ray_test`) queries, 1M rays a kernel, on the same four
    sets: a ~1M-triangle UV sphere (500 x 1000, radius 1) and the Cornell box, coherent =
    1000x1000 pinhole rays (vertical FOV 39.3077 deg) from (0,0,4) / (0,1,3.9), incoherent = 1M
    rays with origins uniform in [-1,1]^3 / [-1,1]x[0,2]x[-1,1] and directions uniform;
  * the sphere scene's load time (Embree's BVH build included);
  * cbox-area at 256x256 with its best samplers: wall time and RMSE against the reference.
The render alone, in one process after a warm-up; `cbox_process.py` times whole processes
(start, import, load, render, write) of Mitsuba and of `illum render` side by side.
"""

import math
import os
import sys
import time

import numpy as np

os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402

import cbox_scene  # noqa: E402

mi.set_variant("llvm_ad_rgb")
dr.set_thread_count(int(os.environ.get("THREADS", "2")))

DATA = cbox_scene.DATA
N = 1_000_000
FOV = 39.3077


def uv_sphere(stacks=500, slices=1000):
    """The UV sphere of tests/trace_support (zero-area pole triangles dropped)."""
    th = np.pi * np.arange(stacks + 1) / stacks
    ph = 2 * np.pi * np.arange(slices + 1) / slices
    th, ph = np.meshgrid(th, ph, indexing="ij")
    v = np.stack([np.sin(th) * np.cos(ph), np.cos(th), np.sin(th) * np.sin(ph)], -1).reshape(-1, 3)
    row = slices + 1
    i, j = np.meshgrid(np.arange(stacks), np.arange(slices), indexing="ij")
    a = (i * row + j).ravel()
    b = a + row
    f = np.concatenate([np.stack([a, a + 1, b], -1), np.stack([a + 1, b + 1, b], -1)])
    p = v[f]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    f = f[area > 0]
    mesh = mi.Mesh("sphere", len(v), len(f))
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(v.astype(np.float32).ravel())
    params["faces"] = mi.UInt32(f.astype(np.uint32).ravel())
    params.update()
    return mesh, len(f)


def cbox_dict(sampler="independent", spp=1):
    return cbox_scene.cbox_dict(mi, sampler, spp)


def rays_coherent(eye, target):
    side = int(math.sqrt(N))
    eye, target = np.array(eye, np.float64), np.array(target, np.float64)
    fwd = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(fwd, [0, 1, 0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    half = math.tan(math.radians(FOV) / 2)
    x, y = np.meshgrid(np.arange(side), np.arange(side))
    sx = (2 * (x.ravel() + 0.5) / side - 1) * half
    sy = (1 - 2 * (y.ravel() + 0.5) / side) * half
    d = fwd + sx[:, None] * right + sy[:, None] * up
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(eye, d.shape), d


def rays_incoherent(lo, hi, seed=1):
    rng = np.random.default_rng(seed)
    lo, hi = np.array(lo), np.array(hi)
    o = lo + (hi - lo) * rng.random((N, 3))
    z = 1 - 2 * rng.random(N)
    r = np.sqrt(np.maximum(0, 1 - z * z))
    phi = 2 * np.pi * rng.random(N)
    return o, np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def fastest(f, runs=5):
    f()
    best = math.inf
    for _ in range(runs):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def ray_sets():
    t = time.perf_counter()
    mesh, count = uv_sphere()
    sphere = mi.load_dict({"type": "scene", "sphere": mesh})
    print(f"sphere: {count} triangles, mesh + scene (Embree build) {time.perf_counter() - t:.3f} s")
    builds = []
    for _ in range(3):
        t = time.perf_counter()
        mi.load_dict({"type": "scene", "sphere": mesh})
        builds.append(time.perf_counter() - t)
    print(f"sphere scene rebuilt from the same mesh: fastest {min(builds):.3f} s")
    cbox = mi.load_dict(cbox_dict())
    sets = {
        "sphere-coherent": (sphere, rays_coherent([0, 0, 4], [0, 0, 0])),
        "sphere-incoherent": (sphere, rays_incoherent([-1, -1, -1], [1, 1, 1])),
        "cbox-coherent": (cbox, rays_coherent([0, 1, 3.9], [0, 1, 0])),
        "cbox-incoherent": (cbox, rays_incoherent([-1, 0, -1], [1, 2, 1])),
    }
    for name, (scene, (o, d)) in sets.items():
        ray = mi.Ray3f(
            mi.Point3f(*[mi.Float(o[:, k].astype(np.float32)) for k in range(3)]),
            mi.Vector3f(*[mi.Float(d[:, k].astype(np.float32)) for k in range(3)]),
        )
        dr.eval(ray)

        def closest(coherent):
            si = scene.ray_intersect_preliminary(ray, coherent=coherent)
            dr.eval(si.t, si.prim_index, si.prim_uv)
            dr.sync_thread()

        def occluded(coherent):
            hit = scene.ray_test(ray, coherent=coherent)
            dr.eval(hit)
            dr.sync_thread()

        # Embree's coherent flag is a hint; take whichever is faster on this set.
        tc = min(fastest(lambda: closest(c)) for c in (True, False))
        to = min(fastest(lambda: occluded(c)) for c in (True, False))
        print(f"{name:18} closest hit {N / tc / 1e6:7.2f} M rays/s   occlusion {N / to / 1e6:7.2f} M rays/s")


def cbox_render():
    ref = np.array(mi.Bitmap(os.path.join(DATA, "reference.exr")), np.float64)[..., :3]
    for sampler, spp in [("multijitter", 64), ("ldsampler", 64), ("multijitter", 16), ("independent", 64)]:
        scene = mi.load_dict(cbox_dict(sampler, spp))
        results = []
        for seed in range(5):
            t = time.perf_counter()
            img = mi.render(scene, spp=spp, seed=seed)
            img = np.array(img, np.float64)
            results.append((time.perf_counter() - t, math.sqrt(np.mean((img - ref) ** 2))))
        # The first render of a configuration pays for the JIT compile.
        wall = min(r[0] for r in results[1:])
        rmse = np.mean([r[1] for r in results])
        print(f"cbox-area {sampler:12} {spp:3} spp: RMSE {rmse:.4f} (mean of 5 seeds), {wall:.3f} s (fastest of 4)")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "all"
    print(f"mitsuba {mi.__version__}, variant {mi.variant()}, {dr.thread_count()} threads")
    if what in ("rays", "all"):
        ray_sets()
    if what in ("cbox", "all"):
        cbox_render()
