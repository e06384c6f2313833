#!/usr/bin/env python3
"""cbox-area to RMSE 0.0065, whole process against whole process: `illum render` beside a
Python process that imports Mitsuba 3, loads the scene, renders and writes an EXR.

    python3 benches/mitsuba/cbox_process.py [ROUNDS] [ILLUM_SPP] [MITSUBA_SPP ...]

Defaults: 5 rounds, illum `--spp 45 --distribute` (seed 0), and Mitsuba's multijitter sampler at
the smallest of 64, 72, 80, 96 spp whose RMSE (mean of 3 seeds, rendered in this process first)
is at most 0.0065; give MITSUBA_SPP to skip that search. ldsampler is left out: it rounds
every count that is not a power of four up (64 gives RMSE 0.0067, the next is 256). The illum
binary is `target/release/illum` (ILLUM=path overrides; several paths separated by `:` are
timed in turn, e.g. before and after a change). Each round runs each illum process and a
Mitsuba process (its own seed) back to back, alternating which goes first,
after one untimed Mitsuba process that fills Dr.Jit's kernel cache (as any earlier run would).
It prints each process's wall and CPU time and RMSE against Mitsuba's 32768-spp reference,
then the fastest and the median of each, their ratio (illum ÷ Mitsuba; the issue's target is
≤ 0.4) and the load average. Both use 2 threads (THREADS=n changes Mitsuba's).

`cbox_process.py one SAMPLER SPP SEED OUT.exr` is the Mitsuba process itself.
"""

import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
TARGET = 0.0065


def one(sampler, spp, seed, out):
    """The Mitsuba process: import, load, render, write."""
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
    import drjit as dr
    import mitsuba as mi

    import cbox_scene

    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(int(os.environ.get("THREADS", "2")))
    scene = mi.load_dict(cbox_scene.cbox_dict(mi, sampler, int(spp)))
    img = mi.render(scene, spp=int(spp), seed=int(seed))
    mi.Bitmap(img).write(out)


def rmse(path, ref):
    import mitsuba as mi
    import numpy as np

    img = np.array(mi.Bitmap(path), np.float64)[..., :3]
    return float(np.sqrt(np.mean((img - ref) ** 2)))


def timed(cmd):
    """Wall and CPU seconds (user + system of the child) of one process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return wall, cpu


def search_spp(candidates, ref):
    """The smallest multijitter spp whose mean RMSE over 3 seeds reaches the target."""
    import mitsuba as mi
    import numpy as np

    import cbox_scene

    mi.set_variant("llvm_ad_rgb")
    for spp in candidates:
        scene = mi.load_dict(cbox_scene.cbox_dict(mi, "multijitter", spp))
        errs = []
        for seed in range(3):
            img = np.array(mi.render(scene, spp=spp, seed=100 + seed), np.float64)
            errs.append(float(np.sqrt(np.mean((img - ref) ** 2))))
        print(f"mitsuba multijitter {spp} spp: RMSE {np.mean(errs):.5f} (3 seeds)", flush=True)
        if np.mean(errs) <= TARGET:
            return spp
    return candidates[-1]


def summary(name, runs):
    walls = sorted(r[0] for r in runs)
    cpus = sorted(r[1] for r in runs)
    errs = [r[2] for r in runs]
    med = walls[len(walls) // 2]
    print(
        f"{name:34} wall fastest {walls[0]:.3f} s, median {med:.3f} s; CPU fastest "
        f"{cpus[0]:.2f} s; RMSE mean {sum(errs) / len(errs):.5f}, max {max(errs):.5f}"
    )
    return walls[0], med, cpus[0]


def main():
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
    import mitsuba as mi
    import numpy as np

    mi.set_variant("scalar_rgb")
    args = sys.argv[1:]
    rounds = int(args[0]) if args else 5
    illum_spp = int(args[1]) if len(args) > 1 else 45
    ref_path = os.path.join(ROOT, "tests", "data", "cbox-area", "reference.exr")
    ref = np.array(mi.Bitmap(ref_path), np.float64)[..., :3]
    given = [int(a) for a in args[2:]]
    mitsuba_spp = given[0] if given else search_spp([64, 72, 80, 96], ref)
    illums = os.environ.get("ILLUM", os.path.join(ROOT, "target", "release", "illum")).split(":")
    tmp = "/tmp/illum-cbox-process"
    os.makedirs(tmp, exist_ok=True)
    scene = os.path.join(ROOT, "scenes", "cbox-area.toml")
    flags = ["--mode", "global", "--spp", str(illum_spp), "--distribute", "-q", "-o"]
    cmds = {f"illum{i}": [b, "render", scene] + flags for i, b in enumerate(illums)}
    me = [sys.executable, os.path.abspath(__file__), "one", "multijitter", str(mitsuba_spp)]
    timed(me + ["99", os.path.join(tmp, "warm.exr")])
    results = {who: [] for who in list(cmds) + ["mitsuba"]}
    loads = []
    for r in range(rounds):
        order = list(results) if r % 2 == 0 else list(results)[::-1]
        for who in order:
            out = os.path.join(tmp, f"{who}-{r}.exr")
            cmd = cmds[who] + [out] if who in cmds else me + [str(r), out]
            wall, cpu = timed(cmd)
            err = rmse(out, ref)
            results[who].append((wall, cpu, err))
            print(f"round {r} {who:8} wall {wall:.3f} s, CPU {cpu:.2f} s, RMSE {err:.5f}", flush=True)
        loads.append(os.getloadavg()[0])
    m = summary(f"mitsuba multijitter {mitsuba_spp} spp", results["mitsuba"])
    for who, binary in zip(cmds, illums):
        print(f"{who}: {binary}")
        i = summary(f"{who} --spp {illum_spp} --distribute", results[who])
        print(
            f"ratio {who} / mitsuba: fastest {i[0] / m[0]:.3f}, median {i[1] / m[1]:.3f}, "
            f"CPU {i[2] / m[2]:.3f} (target <= 0.4)"
        )
    print(f"load average (1 min) during the rounds: {min(loads):.1f}-{max(loads):.1f}")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "one":
        one(*sys.argv[2:6])
    else:
        main()
