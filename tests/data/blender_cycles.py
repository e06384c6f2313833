"""Cycles settings and the seed-averaged reference EXR that illum's Blender tests compare with.

Used by the make.py of tests/data/blender-lambert and tests/data/blender-textured. `render_reference` renders the scene `seeds` times at `spp` samples each, with
8-ish bounces of every kind, no clamping, light threshold 0, a box pixel filter of width 1, no
denoising, a black world and linear float32 output, and writes next to the caller:

  cycles.exr    the mean, with the `variance` (per-sample, R G B: spp · the variance of the seed
                means) and `samples` (N = seeds · spp) layers of illum's statistical test
  cycles.json   the settings and the image mean per channel with its standard error
"""

import json
import math
import os
import tempfile

import bpy
import numpy as np
import OpenEXR


def configure(scene, spp, bounces):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.max_bounces = bounces
    c.diffuse_bounces = bounces
    c.glossy_bounces = bounces
    c.transmission_bounces = bounces
    c.transparent_max_bounces = bounces
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.light_sampling_threshold = 0.0
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.blur_glossy = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.use_light_tree = True
    scene.world = bpy.data.worlds.new("black")
    scene.world.use_nodes = True
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.view_settings.view_transform = "Standard"
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "ZIP"
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 2


def render_reference(scene, here, size, seeds, spp, bounces, **extra):
    """Renders, writes cycles.exr and cycles.json into `here`, returns the json's dict."""
    configure(scene, spp, bounces)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(seeds):
            scene.cycles.seed = seed
            path = os.path.join(tmp, f"seed{seed}.exr")
            scene.render.filepath = path
            bpy.ops.render.render(write_still=True)
            with OpenEXR.File(path) as f:
                ch = f.channels()
                key = next(k for k in ch if k.startswith("RGB"))  # "RGB" or "RGBA"
                runs.append(np.asarray(ch[key].pixels, dtype=np.float64)[:, :, :3])
    runs = np.stack(runs)  # seeds, rows (top first), columns, rgb
    mean = runs.mean(axis=0)
    # Per-sample variance: spp · (variance of the seed means); the t-test divides by N.
    per_sample = spp * runs.var(axis=0, ddof=1)
    n = np.full((size, size), float(seeds * spp), dtype=np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    channels = {
        "R": mean[:, :, 0].astype(np.float32),
        "G": mean[:, :, 1].astype(np.float32),
        "B": mean[:, :, 2].astype(np.float32),
        "A": np.ones((size, size), dtype=np.float32),
        "variance.R": per_sample[:, :, 0].astype(np.float32),
        "variance.G": per_sample[:, :, 1].astype(np.float32),
        "variance.B": per_sample[:, :, 2].astype(np.float32),
        "samples.N": n,
    }
    with OpenEXR.File(header, channels) as f:
        f.write(os.path.join(here, "cycles.exr"))
    seed_means = runs.reshape(seeds, -1, 3).mean(axis=1)
    info = {
        "blender": bpy.app.version_string,
        "size": size,
        "seeds": seeds,
        "spp_per_seed": spp,
        "cycles_bounces": bounces,
        **extra,
        "mean_rgb": mean.reshape(-1, 3).mean(axis=0).tolist(),
        "mean_rgb_standard_error": (seed_means.std(axis=0, ddof=1) / math.sqrt(seeds)).tolist(),
    }
    with open(os.path.join(here, "cycles.json"), "w") as f:
        json.dump(info, f, indent=2)
    return info
