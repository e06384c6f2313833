"""What the Blender references of illum's tests share: Lambertian materials, point and sun
lights, the camera, the glTF export, the Cycles settings and the seed-averaged reference EXR.

Used by the make.py of tests/data/blender-lambert, tests/data/blender-textured and
tests/data/blender-colors. `render_reference` renders the scene `seeds` times at `spp` samples each, with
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


def lambertian(name, rgb):
    """Principled BSDF, roughness 1, metallic 0 and Specular IOR Level 0: Lambertian in Cycles.
    The exporter writes KHR_materials_specular (factor 0); illum reads the same through the
    custom property `illum`, which the exporter writes as `extras.illum`."""
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    bsdf.inputs["Metallic"].default_value = 0.0
    bsdf.inputs["Specular IOR Level"].default_value = 0.0
    m["illum"] = {"specular": [0.0, 0.0, 0.0]}
    return m


def light(scene, name, kind, location, rotation_deg, energy, colour):
    """A point or spot of radius 0 with no soft falloff, or a sun of angle 0."""
    data = bpy.data.lights.new(name, kind)
    data.energy = energy
    data.color = colour
    if kind != "SUN":
        data.shadow_soft_size = 0.0  # a true point
        data.use_soft_falloff = False
    else:
        data.angle = 0.0
    ob = bpy.data.objects.new(name, data)
    ob.location = location
    ob.rotation_euler = [math.radians(a) for a in rotation_deg]
    scene.collection.objects.link(ob)
    return ob


def camera(scene, location, rotation_deg, size):
    """The scene's camera: 40° vertical field of view, a size × size image."""
    cam_data = bpy.data.cameras.new("camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle_y = math.radians(40.0)
    cam_data.clip_start = 0.1
    cam_data.clip_end = 100.0
    cam = bpy.data.objects.new("camera", cam_data)
    cam.location = location
    cam.rotation_euler = [math.radians(a) for a in rotation_deg]
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x = size
    scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    return cam


def export_gltf(path):
    """Blender's own glTF exporter: separate .gltf + .bin (+ images), cameras, lights, extras."""
    bpy.ops.export_scene.gltf(
        filepath=path,
        export_format="GLTF_SEPARATE",
        export_cameras=True,
        export_lights=True,
        export_extras=True,
        export_apply=True,
    )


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
