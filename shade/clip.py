"""Pipeline stage 4, clip and set up: the clip-space triangles become screen-space triangles and
clipped polygons with their scan-line rows, ready for scan conversion (kernels in kernels/clip.py)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kernels import launch
from .kernels.clip import CLIPPED, MAXV, clip_polygons, project_vertices, setup_triangles


class Setup(NamedTuple):
    """Screen vertices (the mesh's, then the clipped polygons'), and per face: status, rows
    [r0, r1) and its polygon (clip_of[f] >= 0: vertex ids poly_idx[poly_off[p]:poly_off[p + 1]])."""

    sx: np.ndarray
    sy: np.ndarray
    sz: np.ndarray
    sq: np.ndarray
    sa: np.ndarray
    status: np.ndarray
    r0: np.ndarray
    r1: np.ndarray
    clip_of: np.ndarray
    poly_off: np.ndarray
    poly_idx: np.ndarray


def setup(C, faces, attr, perspective: bool, cull: int, W: int, H: int, workers: int = 1) -> Setup:
    """Project every vertex, classify every triangle (both in parallel), clip the few that cross
    a plane (in face order) and append their polygons' vertices after the mesh's."""
    nv, nf, K = len(C), len(faces), attr.shape[1]
    codes = np.empty(nv, np.int64)
    sx, sy, sz, sq, sa = np.empty(nv), np.empty(nv), np.empty(nv), np.empty(nv), np.empty((nv, K))
    launch(project_vertices, workers, C, attr, perspective, W, H, codes, sx, sy, sz, sq, sa)
    status, r0, r1 = np.empty(nf, np.int8), np.empty(nf, np.int64), np.empty(nf, np.int64)
    launch(setup_triangles, workers, faces, codes, sx, sy, cull, W, H, status, r0, r1)
    clip_of = np.full(nf, -1, np.int64)
    clipped = np.flatnonzero(status == CLIPPED)
    if not len(clipped):
        return Setup(sx, sy, sz, sq, sa, status, r0, r1, clip_of, np.zeros(1, np.int64), np.empty(0, np.int64))
    room = len(clipped) * MAXV
    sx, sy, sz, sq = (np.concatenate((s, np.empty(room))) for s in (sx, sy, sz, sq))
    sa = np.concatenate((sa, np.empty((room, K))))
    poly_off, poly_idx = np.empty(len(clipped) + 1, np.int64), np.empty(room, np.int64)
    used, npoly = clip_polygons(clipped, C, faces, attr, codes, perspective, cull, W, H, sx, sy, sz, sq, sa,
                                status, r0, r1, clip_of, poly_off, poly_idx)
    return Setup(sx[:used], sy[:used], sz[:used], sq[:used], sa[:used], status, r0, r1, clip_of,
                 poly_off[:npoly + 1], poly_idx[:poly_off[npoly]])
