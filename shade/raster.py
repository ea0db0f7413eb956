"""Pipeline stages 5 to 7, scan conversion, per-pixel shading and the z-buffer: the set-up faces
are binned to bands of BAND rows, then each worker thread draws its bands (kernels/raster.py)."""
from __future__ import annotations

import numpy as np

from .kernels import launch
from .kernels.raster import BAND, DRAW, count_bands, fill_bands, scratch


def bin_faces(r0, r1, H: int, workers: int = 1):
    """Faces per band in index order: band b lists items[off[b]:off[b + 1]]. Each worker counts
    and fills one run of faces; runs are laid out in face order, so the lists do not depend on
    the number of workers."""
    nbands = (H + BAND - 1) // BAND
    count = np.zeros((workers, nbands), np.int64)
    launch(count_bands, workers, r0, r1, count)
    start = np.cumsum(count.T.ravel()).reshape(nbands, workers).T - count  # band-major, run by run
    total = int(count.sum())
    off = np.append(start[0], total)
    items = np.empty(total, np.int64)
    launch(fill_bands, workers, r0, r1, np.ascontiguousarray(start), items)
    return off, items


NO_LOG = (np.empty((0, 0)), np.empty((0, 0)), np.empty((0, 0)), np.zeros(3, np.int64))  # trace logs, unused


def draw(mode: int, workers: int, s, faces, face_rgb, lighting_args, background, color, depth, face, fragments,
         mask):
    """Scan-convert the set-up faces `s` (clip.Setup) into the buffers with the mode's kernel;
    return the number of covered pixels and of fragments."""
    off, items = bin_faces(s.r0, s.r1, depth.shape[0], workers)
    totals = np.zeros((workers, 2), np.int64)
    launch(DRAW[mode], workers, off, items, faces, s.r0, s.r1, s.clip_of, s.poly_off, s.poly_idx,
           s.sx, s.sy, s.sz, s.sq, s.sa, face_rgb, *lighting_args, np.asarray(background, np.float32),
           color, depth, face, fragments, mask, totals, *NO_LOG, scratch=lambda: scratch(s.sa.shape[1], depth.shape[1]))
    return tuple(int(t) for t in totals.sum(axis=0))
