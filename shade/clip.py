"""Pipeline stage 4, clip and set up: the clip-space triangles become screen-space triangles and
clipped polygons with their scan-line rows, ready for scan conversion (kernels in kernels/clip.py)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kernels import launch
from .kernels.clip import CLIPPED, MAXV, clip_polygons, project_vertices, setup_faces
from .kernels.raster import BAND

SHIFT = BAND.bit_length() - 1
"""Band b holds rows [b << SHIFT, (b + 1) << SHIFT): the kernels shift rather than divide."""
assert 1 << SHIFT == BAND, "BAND must be a power of two"

_NO_BANDS = np.zeros((0, 0), np.int64)
_NO_COUNTS = np.zeros(6, np.int64)


class Setup(NamedTuple):
    """Screen vertices (the mesh's, then the clipped polygons'), and per face: status, rows
    [r0, r1) and its polygon (clip_of[f] >= 0: vertex ids poly_idx[poly_off[p]:poly_off[p + 1]]).
    setup() also counts, for raster.bin_faces, bands[w, b]: the faces of the w-th of
    len(bands) equal runs of faces (in face order) whose rows meet band b (BAND rows each), and
    counts[s]: the faces of each status s (kernels/clip.py DRAWN ... EMPTY). A Setup made by hand
    may leave both out: bin_faces then counts itself."""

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
    bands: np.ndarray = _NO_BANDS
    counts: np.ndarray = _NO_COUNTS


def setup(C, faces, attr, perspective: bool, cull: int, W: int, H: int, workers: int = 1,
          clip_from_world=None) -> Setup:
    """Project every vertex, classify every triangle (both in parallel, each one pass), clip the
    few that cross a plane (in face order) and append their polygons' vertices after the mesh's.
    C holds the vertices' clip coordinates (n, 4), or with clip_from_world (4 x 4) given, their
    world positions (n, 3), which the vertex pass then maps to clip space itself (the same sums
    as vertex.clip_coordinates, without the (n, 4) array)."""
    nv, nf, K = len(C), len(faces), attr.shape[1]
    M = np.zeros((0, 0)) if clip_from_world is None else np.ascontiguousarray(clip_from_world, np.float64)
    codes = np.empty(nv, np.uint8)
    sx, sy, sz, sq, sa = np.empty(nv), np.empty(nv), np.empty(nv), np.empty(nv), np.empty((nv, K))
    launch(project_vertices, workers, C, M, attr, perspective, W, H, codes, sx, sy, sz, sq, sa)
    status, r0, r1, clip_of = np.empty(nf, np.int8), np.empty(nf, np.int64), np.empty(nf, np.int64), np.empty(nf, np.int64)
    bands, counts = np.zeros((workers, (H + BAND - 1) // BAND), np.int64), np.zeros((workers, 6), np.int64)
    launch(setup_faces, workers, faces, codes, sx, sy, cull, W, H, SHIFT, status, r0, r1, clip_of, bands, counts)
    if not counts[:, CLIPPED].any():
        return Setup(sx, sy, sz, sq, sa, status, r0, r1, clip_of, np.zeros(1, np.int64), np.empty(0, np.int64),
                     bands, counts.sum(axis=0))
    clipped = np.flatnonzero(status == CLIPPED)
    room = len(clipped) * MAXV
    sx, sy, sz, sq = (np.concatenate((s, np.empty(room))) for s in (sx, sy, sz, sq))
    sa = np.concatenate((sa, np.empty((room, K))))
    poly_off, poly_idx = np.empty(len(clipped) + 1, np.int64), np.empty(room, np.int64)
    used, npoly = clip_polygons(clipped, C, M, faces, attr, codes, perspective, cull, W, H, SHIFT, sx, sy, sz, sq, sa,
                                status, r0, r1, clip_of, poly_off, poly_idx, bands, counts)
    return Setup(sx[:used], sy[:used], sz[:used], sq[:used], sa[:used], status, r0, r1, clip_of,
                 poly_off[:npoly + 1], poly_idx[:poly_off[npoly]], bands, counts.sum(axis=0))
