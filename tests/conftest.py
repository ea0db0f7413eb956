"""Shared test helpers: paths, and driving the scan converter with screen-space polygons."""
from pathlib import Path

import numpy as np
import pytest

from shade.kernels.clip import CULL_NONE, setup
from shade.kernels.lighting import DIRECTIONAL, LIGHT_WIDTH
from shade.kernels.raster import BAND, DRAW, bin_faces

REPO = Path(__file__).resolve().parents[1]
MESHES = REPO / "meshes"
SHARED = REPO.parent / "shared" / "meshes"

needs_shared = pytest.mark.skipif(not SHARED.is_dir(), reason="../shared/meshes is not present")


def light_args(L=(0.0, 0.0, 1.0), ka=0.0, kd=1.0, ks=0.0, ns=1.0, Ia=0.0):
    """Lighting arguments for the kernels: one white directional light toward L."""
    lights = np.zeros((1, LIGHT_WIDTH))
    lights[0, 0] = DIRECTIONAL
    lights[0, 1:4] = np.asarray(L) / np.linalg.norm(L)
    lights[0, 7:10] = 1.0
    g = lambda v: np.full(3, float(v))  # noqa: E731
    return (lights, g(ka), g(kd), g(ks), float(ns), g(Ia), np.array([0.0, 0.0, 10.0]),
            np.array([0.0, 0.0, 1.0]), False, True, False)


def screen_draw(xy, faces, size, mode=0, z=None, attr=None, face_rgb=None, lighting=None):
    """Scan-convert triangles given in screen coordinates (pixels, y down) through the real
    setup (assemble) and scan-line (draw) kernels, with w = 1. Returns the buffers and the
    screen vertices the kernels actually used."""
    W, H = size
    xy = np.asarray(xy, dtype=np.float64)
    n = len(xy)
    z = np.full(n, 0.5) if z is None else np.asarray(z, dtype=np.float64)
    C = np.empty((n, 4))
    C[:, 0] = 2.0 * xy[:, 0] / W - 1.0
    C[:, 1] = 1.0 - 2.0 * xy[:, 1] / H
    C[:, 2] = 2.0 * z - 1.0
    C[:, 3] = 1.0
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    attr = np.empty((n, 0)) if attr is None else np.ascontiguousarray(attr, dtype=np.float64)
    face_rgb = np.zeros((len(faces), 3)) if face_rgb is None else np.asarray(face_rgb, dtype=np.float64)
    sx, sy, sz, sq, sa, status, r0, r1, clip_of, off, idx = setup(C, faces, attr, True, CULL_NONE, W, H)
    band_off, band_items = bin_faces(r0, r1, (H + BAND - 1) // BAND)
    color = np.empty((H, W, 3), np.float32)
    depth = np.empty((H, W), np.float32)
    face = np.empty((H, W), np.int32)
    frags = np.empty((H, W), np.int32)
    DRAW[mode](2, band_off, band_items, faces, r0, r1, clip_of, off, idx, sx, sy, sz, sq, sa, face_rgb,
               *(lighting or light_args()), np.zeros(3, np.float32), color, depth, face, frags)
    return dict(color=color, depth=depth, face=face, fragments=frags, sx=sx, sy=sy,
                status=np.bincount(status, minlength=6))
