"""Pipeline stages 5 to 7, scan conversion, per-pixel shading and the z-buffer: the set-up faces
are binned to bands of BAND rows, then each worker thread draws its bands (kernels/raster.py)."""
from __future__ import annotations

import time

import numpy as np

from .kernels import launch
from .clip import SHIFT
from .kernels.clip import fill_bands
from .kernels.lighting import GBUF, WORK, light_row_entry
from .kernels.raster import BAND, PHONG, Bins, Buffers, TraceLog, draw_kernel, scratch


def bin_faces(r0, r1, H: int, workers: int = 1, bands=None):
    """Faces per band in index order: band b lists items[off[b]:off[b + 1]]. `bands` (clip.Setup's,
    counted by the set-up) holds per run of faces the faces meeting each band; without it (or for
    another height) one run is counted here. The runs are laid out in face order and each filled by
    one thread, so the lists do not depend on the number of runs or threads."""
    nbands = (H + BAND - 1) // BAND
    if bands is None or bands.shape[0] == 0 or bands.shape[1] != nbands:
        live = r1 > r0
        edges = np.bincount(r0[live] >> SHIFT, minlength=nbands + 1)[:nbands + 1] \
            - np.bincount(((r1[live] - 1) >> SHIFT) + 1, minlength=nbands + 1)[:nbands + 1]
        bands = np.cumsum(edges)[None, :nbands]
    runs = bands.shape[0]
    ends = np.cumsum(bands.T.ravel()).reshape(nbands, runs).T  # band-major, run by run
    start = np.ascontiguousarray(ends - bands)  # fill_bands advances it
    off = np.append(start[0], ends[-1, -1] if nbands else 0)
    items = np.empty(int(off[-1]), np.int64)
    launch(fill_bands, runs, r0, r1, SHIFT, start, items)
    return off, items


def shader_of(mode: int, lighting) -> int:
    """The draw kernel's deferred lighting for mode: for Phong the address of the light_row variant
    for the lighting's materials and lights (kernels/lighting.light_row_entry), compiled for the
    rows the kernel passes it (of its Scratch: G-buffer, face ids, work rows); 0 for the other modes."""
    if mode != PHONG:
        return 0
    g = np.zeros((1, GBUF, 1), np.float32)  # the types of a Scratch's G-buffer and work rows
    return light_row_entry(*lighting, g, np.zeros((1, 1), np.int32), np.zeros((WORK, 1), np.float32))


NO_LOG = TraceLog(np.empty((0, 0)), np.empty((0, 0)), np.empty((0, 0)), np.zeros(3, np.int64))  # for trace kernels


NOT_WANTED = {np.float32: np.empty((0, 0), np.float32), np.int32: np.empty((0, 0), np.int32)}
"""The draw kernel's stand-in for a buffer the caller does not want (kernels/raster.py Buffers)."""


def draw(mode: int, layout, workers: int, s, faces, face_rgb, lighting, background, color, depth, face, fragments,
         mask, load: bool = False, zfunc: int = 1, zwrite: bool = True, zclear: float = np.inf):
    """Scan-convert the set-up faces `s` (clip.Setup), whose attributes are laid out as `layout`
    says (vertex.Layout), into the buffers with the kernel of that mode and layout, shaded with
    `lighting` (lighting.Lighting); return the number of covered pixels and of fragments, and the
    milliseconds of 'binning', 'draw' (the kernel, lighting included) and, for Phong, 'lighting'
    (the deferred pass: the draw's time times the lighting's share of the workers' cycles; nan
    where kernels.cycles cannot count). OpenGL's way (shade.gl): load draws over the buffers'
    colour and depth, zfunc is the depth test (kernels/raster.py Buffers), zwrite its depth writes,
    zclear the depth a draw that does not load clears to. depth, face and fragments may each be None:
    then the draw does not write it (a fill is bound by its stores to the frame; loading needs the
    depth)."""
    if s.sa.shape[1] != layout.width:
        raise ValueError(f"attributes of width {s.sa.shape[1]} for a layout of width {layout.width}")
    if load and depth is None:
        raise ValueError("a draw that loads the buffers needs the depth buffer")
    for buf in (depth, face, fragments):
        if buf is not None and buf.shape != mask.shape:
            raise ValueError(f"a buffer of shape {buf.shape} for a frame of shape {mask.shape}")
    depth = NOT_WANTED[np.float32] if depth is None else depth
    face = NOT_WANTED[np.int32] if face is None else face
    fragments = NOT_WANTED[np.int32] if fragments is None else fragments
    t0 = time.perf_counter()
    bins = Bins(*bin_faces(s.r0, s.r1, mask.shape[0], workers, s.bands))
    out = Buffers(np.asarray(background, np.float32), color, depth, face, fragments, mask,
                  np.zeros((workers, 4), np.int64), bool(load), int(zfunc), bool(zwrite), float(zclear))
    t1 = time.perf_counter()
    launch(draw_kernel(mode, layout), workers, faces, s, bins, face_rgb, *lighting, out, NO_LOG, layout,
           shader_of(mode, lighting), scratch=lambda: (scratch(layout.width, mask.shape[1], mode == PHONG),))
    t2 = time.perf_counter()
    pixels, fragment_count, lit, total = (int(t) for t in out.totals.sum(axis=0))
    ms = dict(binning=1e3 * (t1 - t0), draw=1e3 * (t2 - t1))
    if mode == PHONG:
        ms["lighting"] = ms["draw"] * lit / total if total > 0 else float("nan")
    return pixels, fragment_count, ms
