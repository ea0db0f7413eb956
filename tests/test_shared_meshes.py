"""Real meshes from ../shared/meshes (skipped when that folder is absent)."""
import numpy as np
import pytest

import shade
from conftest import SHARED, needs_shared

SHOWCASE = ["stanford-bunny.obj", "teapot.obj", "suzanne.obj", "spot.obj", "bob_tri.obj", "fish.obj",
            "armadillo.obj", "african_head.obj", "turbineblade.ply"]


@needs_shared
@pytest.mark.parametrize("name", SHOWCASE)
def test_showcase_mesh_renders_in_every_mode(name):
    mesh = shade.load_mesh(SHARED / name)
    covered = None
    for mode in ("flat", "gouraud", "phong"):
        img = shade.render(mesh, mode=mode, size=(96, 72))
        assert img.mask.sum() > 300, (name, mode)
        assert covered is None or (img.mask == covered).all()  # the same geometry in every mode
        covered = img.mask
        lit = img.color[img.mask]
        assert np.isfinite(lit).all() and lit.std() > 0.02  # shaded, not a flat silhouette


# the files there that hold no triangles at all; every other one must render
NO_FACES = {"obj_points.obj", "points_bin.ply", "ply_empty_header.ply", "empty.stl"}


@needs_shared
def test_every_shared_file_renders_or_gives_a_clear_error():
    refused = set()
    for path in sorted(SHARED.iterdir()):
        if path.suffix.lower() not in (".obj", ".ply", ".stl", ".off", ".glb", ".gltf"):
            continue
        try:
            img = shade.render(path, size=(32, 24))
        except shade.ShadeError as exc:
            assert str(exc) == f"{path} has no triangle faces (empty, truncated, or a point cloud?); " \
                               "shade renders triangle meshes"
            refused.add(path.name)
        else:
            assert img.mask.any(), path.name
    assert refused == NO_FACES
