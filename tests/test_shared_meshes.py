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


@needs_shared
def test_every_shared_file_renders_or_gives_a_clear_error():
    for path in sorted(SHARED.iterdir()):
        if path.suffix.lower() not in (".obj", ".ply", ".stl", ".off", ".glb", ".gltf"):
            continue
        try:
            img = shade.render(path, size=(32, 24))
        except shade.ShadeError as exc:
            assert str(path) in str(exc) and "\n" not in str(exc)
        else:
            assert img.mask.any(), path.name
