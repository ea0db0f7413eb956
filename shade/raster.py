"""Pipeline stages 5 to 7, scan conversion, per-pixel shading and the z-buffer: the set-up faces
are binned to bands of BAND rows, then each worker thread draws its bands (kernels/raster.py)."""
from __future__ import annotations

import numpy as np

from .kernels import launch
from .kernels.raster import BAND, PHONG, Bins, Buffers, TraceLog, count_bands, draw_kernel, fill_bands, scratch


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


NO_LOG = TraceLog(np.empty((0, 0)), np.empty((0, 0)), np.empty((0, 0)), np.zeros(3, np.int64))  # for trace kernels


def draw(mode: int, layout, workers: int, s, faces, face_rgb, lighting, background, color, depth, face, fragments,
         mask):
    """Scan-convert the set-up faces `s` (clip.Setup), whose attributes are laid out as `layout`
    says (vertex.Layout), into the buffers with the kernel of that mode and layout, shaded with
    `lighting` (lighting.Lighting); return the number of covered pixels and of fragments."""
    if s.sa.shape[1] != layout.width:
        raise ValueError(f"attributes of width {s.sa.shape[1]} for a layout of width {layout.width}")
    bins = Bins(*bin_faces(s.r0, s.r1, depth.shape[0], workers))
    out = Buffers(np.asarray(background, np.float32), color, depth, face, fragments, mask,
                  np.zeros((workers, 2), np.int64))
    launch(draw_kernel(mode, layout), workers, faces, s, bins, face_rgb, *lighting, out, NO_LOG,
           scratch=lambda: (scratch(layout.width, depth.shape[1], mode == PHONG),))
    return tuple(int(t) for t in out.totals.sum(axis=0))
