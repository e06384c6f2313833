"""cbox-area (tests/data/cbox-area/scene.json) as a Mitsuba 3 scene dict, shared by
`side_by_side.py` and `cbox_process.py`. Imports nothing heavy, so that a process that only
renders the scene pays for Python and Mitsuba alone."""

import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "tests", "data", "cbox-area")


def cbox_dict(mi, sampler="independent", spp=1):
    """cbox-area as its scene.json states it (the issue's reference scene)."""
    scene = json.load(open(os.path.join(DATA, "scene.json")))
    cam = scene["camera"]
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": scene["integrator"]["mitsuba_max_depth"]},
        "sensor": {
            "type": "perspective",
            "fov": cam["vfov_deg"],
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(
                origin=cam["eye"], target=cam["target"], up=cam["up"]
            ),
            "sampler": {"type": sampler, "sample_count": spp},
            "film": {
                "type": "hdrfilm",
                "width": cam["width"],
                "height": cam["height"],
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
            },
        },
    }
    # The combined OBJ has one group per object; Mitsuba's obj loader takes one mesh per file,
    # so split it by `o`/`g` lines into temporary files.
    groups, name, lines, verts = {}, None, [], []
    for line in open(os.path.join(DATA, "cbox_area.obj")):
        if line.startswith("v "):
            verts.append(line)
        elif line.startswith(("o ", "g ")):
            name = line.split()[1]
            groups.setdefault(name, [])
        elif line.startswith("f ") and name is not None:
            groups[name].append(line)
    tmp = os.path.join("/tmp", "illum-side-by-side")
    os.makedirs(tmp, exist_ok=True)
    materials = {o["name"]: o for o in scene["objects"]}
    for name, faces in groups.items():
        path = os.path.join(tmp, f"{name}.obj")
        with open(path, "w") as out:
            out.writelines(verts)
            out.writelines(faces)
        o = materials[name]
        shape = {
            "type": "obj",
            "filename": path,
            "face_normals": True,
            "bsdf": {
                "type": "twosided",
                "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": o["albedo_rgb"]}},
            },
        }
        if any(o["emission_radiance_rgb"]):
            shape["emitter"] = {
                "type": "area",
                "radiance": {"type": "rgb", "value": o["emission_radiance_rgb"]},
            }
            shape["bsdf"] = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0, 0, 0]}}
        d[name] = shape
    return d
