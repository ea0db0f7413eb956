"""The optimised pipeline (parallel setup, binning, triangle fast path, fused clear/resolve)
gives exactly the bytes of the straightforward reference path (shade/kernels/reference.py)."""
import numpy as np
import pytest

import shade
from shade.camera import Camera, resolve
from shade.kernels.reference import REFERENCE_DRAW, assemble
from shade.lighting import Material, default_lights, material_tables, pack_lights
from shade.vertex import MODES, Lighting, clip_coordinates, vertex_stage
from conftest import MESHES


def reference_render(mesh, mode, size, camera, interp="perspective", cull=0, two_sided=False):
    W, H = size
    view = resolve(camera, mesh.bounds, W, H)
    ka, ks, ns, fmat, fkd, vmat, vkd, varying, tex, tinfo = material_tables(mesh, Material())
    lighting = Lighting(lights=pack_lights(default_lights(view)), ka=ka, ks=ks, ns=ns, Ia=np.full(3, 0.2),
                        eye=view.eye, Vd=-view.forward, blinn=False, infinite=False, two_sided=two_sided,
                        fmat=fmat, fkd=fkd, vmat=vmat, vkd=vkd, varying=varying, tex=tex, tinfo=tinfo)
    C = clip_coordinates(mesh.vertices, view.clip_from_world)
    attr, face_rgb = vertex_stage(mesh, mode, lighting)
    sx, sy, sz, sq, sa, off, idx, pface, r0, r1, _ = assemble(C, mesh.faces, attr, interp == "perspective",
                                                              cull, W, H)
    color = np.zeros((H, W, 3), np.float32)
    depth = np.full((H, W), np.inf)
    face = np.full((H, W), -1, np.int32)
    frags = np.zeros((H, W), np.int32)
    REFERENCE_DRAW[MODES.index(mode)](off, idx, pface, r0, r1, sx, sy, sz, sq, sa, face_rgb,
                                      *lighting.draw_args(), color, depth, face, frags)
    return color, depth.astype(np.float32), face, frags


SCENES = {
    "knot": ("knot.obj", Camera(), "perspective", 0, False),
    "torus screen": ("torus.obj", Camera(azimuth=10, elevation=60), "screen", 0, False),
    "inside the sphere": ("sphere_fine.obj", Camera(eye=(0.1, 0.2, 0.3), target=(0, 0, -1), near=0.05), "perspective", 0, True),
    "near plane through the knot": ("knot.obj", Camera(eye=(3, 0, 0.45), target=(0, 0, 0), near=0.3, fov=90), "perspective", 0, False),
    "cull back": ("torus.obj", Camera(eye=(0, 0, 3)), "perspective", 1, False),
}


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("scene", SCENES)
def test_optimised_output_equals_the_reference_path(scene, mode):
    name, camera, interp, cull, two_sided = SCENES[scene]
    mesh = shade.load_mesh(MESHES / name)
    size = (173, 131)  # not a multiple of the band height
    img = shade.render(mesh, mode=mode, size=size, camera=camera, interp=interp,
                       cull=("none", "back", "front")[cull], two_sided=two_sided)
    color, depth, face, frags = reference_render(mesh, mode, size, camera, interp, cull, two_sided)
    assert img.mask.sum() > 1000
    assert img.color.tobytes() == color.tobytes()
    assert img.depth.tobytes() == depth.tobytes()
    assert img.face.tobytes() == face.tobytes()
    assert img.fragments.tobytes() == frags.tobytes()
    if scene.startswith("near plane"):
        assert img.stats["clipped"] > 0
