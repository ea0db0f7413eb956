"""Scan conversion kernel: edge table, active-edge list, spans, z-buffer, per-pixel shading.

Per polygon, the edge table holds for every non-horizontal edge the scan-lines it crosses
[r0, r1), x at its first scan-line centre and dx/dy, and likewise depth z, q = 1/w and the
attributes a' with their per-line steps. On each scan-line the active edges are sorted by x and
taken in pairs; along the edges the lecture's I4, I5 are interpolated, across the span
    Ip = ((x5 - xp)/(x5 - x4)) I4 + ((xp - x4)/(x5 - x4)) I5
and finally a = a' / q (q = 1 in screen-space mode). Fill rule: OpenGL's, as llvmpipe decides it.
Coverage is decided on the screen positions snapped to 1/SUB pixel (clip.snap; the attributes are
interpolated from the positions themselves, as llvmpipe does); a pixel centre (xc, yc) = (x + 0.5,
y + 0.5) belongs to the polygon when y_top < yc <= y_bottom (image rows: in GL's y-up window
coordinates a centre on a bottom edge is inside, on a top edge outside; first_row) and
x4 <= xc < x5 (on a left edge inside, on a right edge outside; column), decided exactly in integer
arithmetic, so two polygons sharing an edge cover each pixel along it once.

Rows are split into fixed bands of BAND rows, each written by one thread that visits the
polygons in index order, so the pixels do not depend on the number of threads. A band's pixels
live in its G-buffer (Scratch.gbuf, float32 rows) until the band is done: every fragment of a span
is shaded and kept where it passes the depth test, branch-free, so the span loop is vector code
(fragment(): flat, Gouraud and the normal map write their colour; Phong, deferred, writes N, P,
kd and the texture's colour (_store), and light_row lights the visible pixels row by row once the
band's faces are drawn: the lighting runs once per pixel, not once per fragment, in float32 vector
code). Then the band's colour, depth and coverage go to the frame's buffers.

`draw_kernel(mode, layout)` builds one kernel per mode, a compile-time constant; the attribute
layout (shade.vertex.Layout: the columns of N, P, kd, uv ... in the attributes) is an argument, whose
choices are loop-invariant: made once per span, never per pixel, and a render compiles only the
kernels of its mode. The kernels
here release the GIL and take their worker number w: shade/raster.py runs them on threads.

The draw kernel takes its inputs in named bundles (NamedTuples): the set-up (shade.clip.Setup),
the bins (Bins), the material tables and the lights (shade.lighting.Materials, Lights), the
buffers (Buffers), the trace log (TraceLog) and the worker's scratch space (Scratch).
"""
import math
import threading
from typing import NamedTuple

import numpy as np

from . import call_at8, cycles, jit, part, variant
from .clip import MAXV, SUB, first_row
from .lighting import GBUF, WORK, _clamp01, _light, illuminate, texel
from ..modes import MODES, Mode

FLAT, GOURAUD, PHONG = int(Mode.FLAT), int(Mode.GOURAUD), int(Mode.PHONG)  # shade/modes.py, frozen into the code
NORMAL = 3  # not a shading mode: the normal map, N interpolated and renormalised as Phong lights it
MODE_NAMES = MODES + ("normal",)  # the kernels' variant names (kernels.variant), in the constants' order
BAND = 16


class Bins(NamedTuple):
    """The faces per band, in index order: band b draws items[off[b]:off[b + 1]]."""

    off: np.ndarray
    items: np.ndarray


class Buffers(NamedTuple):
    """What a draw writes: the colour it clears to (float32 r g b), the colour, depth, face id,
    fragment count and coverage buffers (depth, face id and fragment count: an empty 2-D array for
    one the caller does not want, which the draw then does not write: they cost a frame's worth of
    memory traffic each, and a fill is bound by it), and per worker (totals) its covered pixels, its fragments,
    and the cycles of its Phong lighting and of its whole draw (kernels.cycles). OpenGL's way
    (shade.gl) besides: load draws over the colour, depth and coverage already in the buffers
    instead of clearing them; zfunc is the depth test as bits (1: pass where less, 2: equal,
    4: greater: GL_NEVER + zfunc is glDepthFunc's enum), zwrite whether a passing fragment writes
    its depth, zclear the depth a draw that does not load clears to (glClearDepth's)."""

    background: np.ndarray
    color: np.ndarray
    depth: np.ndarray
    face: np.ndarray
    frags: np.ndarray
    mask: np.ndarray
    totals: np.ndarray
    load: bool = False
    zfunc: int = 1
    zwrite: bool = True
    zclear: float = np.inf


class TraceLog(NamedTuple):
    """The trace kernels' record (see _log_edge, _log_span, _log_pixel): edge, span and fragment
    rows, and n, the rows written to each. The other kernels do not touch it."""

    edges: np.ndarray
    spans: np.ndarray
    pixels: np.ndarray
    n: np.ndarray


class Scratch(NamedTuple):
    """One worker's scratch space (scratch()): edge rows, order, active edges and ends (int),
    edge values, the span's I4, dI and the snapped edges' x, dx/dy (float), edge attributes a', da'
    and the band's z rows;
    Phong's deferred lighting: the band's G-buffer (BAND x GBUF x W float32), each band row's
    extent of drawn spans [lo, hi) and the lighting pass's work rows (WORK x W float32); the band's
    face ids and fragment counts (BAND x W int32), which go to the frame's buffers only when a
    caller asks for them (Buffers)."""

    i: np.ndarray
    f: np.ndarray
    a: np.ndarray
    zbuf: np.ndarray
    gbuf: np.ndarray
    extent: np.ndarray
    work: np.ndarray
    face: np.ndarray
    frags: np.ndarray


@part(_nrt=False)
def _offset(first, ytop, ybot):
    """From the top vertex down to the centre of the edge's first scan-line, first + 0.5 - ytop, kept
    within the edge: the rows are decided on the snapped positions, so that centre can lie up to
    1/512 pixel above ytop (or, on an edge within one row, below ybot), where an edge of a tiny
    height would extrapolate x and the attributes far."""
    return min(max(first + 0.5 - ytop, 0.0), ybot - ytop)


@part(_nrt=False)
def _edge(e, top, bot, sx, sy, r0, r1, x, dx, ends, cs):
    """Edge-table entry e for the edge from vertex top down to vertex bot (sy[top] < sy[bot]):
    scan-lines [r0, r1), x at the first scan-line centre and dx/dy; and for the coverage, the same
    two on the snapped positions (cs[0, e], cs[1, e]: _column). Returns False when no scan-line
    centre lies on the edge (snapped: first_row)."""
    first = first_row(sy[top])
    last = first_row(sy[bot])
    if first >= last:
        return False
    r0[e], r1[e] = first, last
    ends[0, e], ends[1, e] = top, bot
    dx[e] = (sx[bot] - sx[top]) * (1.0 / (sy[bot] - sy[top]))  # the same bits as _edge_values' inv
    x[e] = sx[top] + _offset(first, sy[top], sy[bot]) * dx[e]
    X, Y = np.rint(sx[top] * SUB), np.rint(sy[top] * SUB)  # whole numbers of 1/SUB pixel
    step = (np.rint(sx[bot] * SUB) - X) / (np.rint(sy[bot] * SUB) - Y)
    cs[0, e] = (X + ((first * SUB + SUB // 2) - Y) * step) * (1.0 / SUB)
    cs[1, e] = step
    return True


@part(_nrt=False)
def column(e, y, sx, sy, ends):
    """The first pixel column whose centre lies on or right of edge e on scan-line y: ceil(x - 0.5)
    for the edge's x at the line's centre, computed exactly on the snapped positions (clip.snap: integers
    in 1/SUB pixel units): with the top end (X, Y), the step (DX, DY > 0) and the centre Yc,
    ceil(N / (SUB DY)) for N = (Yc - Y) DX + (X - SUB/2) DY. A span covers [column(left),
    column(right)): a centre on its left edge is inside, one on its right edge outside, as OpenGL
    (llvmpipe) decides in window coordinates. The products stay below 2^63 for any image of at most
    2^42 pixels (the guard band keeps |x| < 2.5 W, |y| < 2.5 H: |N| < 1664 SUB W H)."""
    top, bot = ends[0, e], ends[1, e]
    X, Y = np.int64(np.rint(sx[top] * SUB)), np.int64(np.rint(sy[top] * SUB))
    DX, DY = np.int64(np.rint(sx[bot] * SUB)) - X, np.int64(np.rint(sy[bot] * SUB)) - Y
    n = (y * SUB + SUB // 2 - Y) * DX + (X - SUB // 2) * DY
    return -((-n) // (DY * SUB))


@part(_nrt=False)
def _column(e, y, r0, cs, sx, sy, ends, tol):
    """column(e, y), faster: ceil(xs - 0.5) for the snapped edge's x at the centre of line y in
    floating point (cs: _edge), which is exact unless xs - 0.5 lies within tol of a whole number:
    then, and only then, the exact integer arithmetic of column decides. tol (1e-6 pixel and more
    for wide images: the draw kernel's) is far above the rounding error of xs and far below the
    distance to a centre of any x that does not lie on it."""
    v = cs[0, e] + (y - r0[e]) * cs[1, e] - 0.5
    c = math.ceil(v)
    d = c - v
    if d < tol or d > 1.0 - tol:
        return column(e, y, sx, sy, ends)
    return c


@part(_nrt=False)
def _edge_values(e, sy, sz, sq, sa, r0, ends, z, dz, q, dq, a, da):
    """The rest of edge e's entry: z, q and the attributes a' at its first scan-line centre, and
    their per-line steps. Done only once a span of the polygon covers a pixel: most triangles of
    a fine mesh cover none."""
    top, bot = ends[0, e], ends[1, e]
    inv = 1.0 / (sy[bot] - sy[top])
    off = _offset(r0[e], sy[top], sy[bot])  # from the top vertex to the first scan-line centre
    dz[e] = (sz[bot] - sz[top]) * inv
    z[e] = sz[top] + off * dz[e]
    dq[e] = (sq[bot] - sq[top]) * inv
    q[e] = sq[top] + off * dq[e]
    for c in range(sa.shape[1]):
        da[e, c] = (sa[bot, c] - sa[top, c]) * inv
        a[e, c] = sa[top, c] + off * da[e, c]


@part
def edge_table(idx, sx, sy, sz, sq, sa, r0, r1, x, dx, z, dz, q, dq, a, da, order, ends, cs):
    """Fill the edge table of the polygon with vertex ids idx; return its edge count.
    `order` lists the edges by their first scan-line r0."""
    n = idx.shape[0]
    ne = np.int64(0)  # not a literal 0: _edge and _edge_values compile once
    for k in range(n):
        i, j = idx[k], idx[(k + 1) % n]
        if sy[i] == sy[j]:
            continue  # horizontal: crosses no scan-line centre on its own
        top, bot = (i, j) if sy[i] < sy[j] else (j, i)
        if not _edge(ne, top, bot, sx, sy, r0, r1, x, dx, ends, cs):
            continue  # lies between two scan-line centres
        _edge_values(ne, sy, sz, sq, sa, r0, ends, z, dz, q, dq, a, da)
        # insertion into the y-sorted edge table
        m = ne
        while m > 0 and r0[order[m - 1]] > r0[ne]:
            order[m] = order[m - 1]
            m -= 1
        order[m] = ne
        ne += 1
    return ne


def make_fragment(mode):
    """fragment() for one mode, a constant of its code: Numba prunes the other modes' branches
    before typing them (a mode passed as an argument is typed whole: the flat kernel compiled
    _light and texel too)."""
    @variant(part(_nrt=False), MODE_NAMES[mode])
    def fragment(cI, cS, cN, cP, ckd, cuv, f, t, q, I4, dI, face_rgb, mat, lights):
        """The colour (r, g, b) of face f's fragment at t along the span: the attributes there are
        a = (I4 + t dI) / q (q = 1/w interpolated; 1 in screen space), in the columns of the layout
        (cI ... cuv, -1 where absent: the calling kernel's layout). The one place a mode's per-pixel shading is written, for the renderer,
        the trace and the reference path (Phong: the reference path's, lit per fragment in float64;
        the renderer and the trace light Phong deferred, by light_row, the same formula in float32):
          FLAT     the face's colour (lit once, at its centroid or provoking vertex)
          GOURAUD  Ip, the interpolated intensity; textured: min(1, texture(uv) I + S)
          NORMAL   N / |N| (the normal map)
          PHONG    illuminate(P, N / |N|, kd) (kd per face, or interpolated when it varies); textured:
                   min(1, texture(uv) clamp(ambient + diffuse) + clamp(specular))"""
        if mode == FLAT:
            return face_rgb[f, 0], face_rgb[f, 1], face_rgb[f, 2]
        w = 1.0 / q
        if mode == GOURAUD:
            if cuv >= 0:  # textured: I = texture(uv) (ambient + diffuse) + specular
                tr, tg, tb = texel(mat.tex, mat.tinfo, mat.fmat[f], (I4[cuv] + t * dI[cuv]) * w,
                                   (I4[cuv + 1] + t * dI[cuv + 1]) * w)
                return (min(1.0, tr * (I4[cI] + t * dI[cI]) * w + (I4[cS] + t * dI[cS]) * w),
                        min(1.0, tg * (I4[cI + 1] + t * dI[cI + 1]) * w + (I4[cS + 1] + t * dI[cS + 1]) * w),
                        min(1.0, tb * (I4[cI + 2] + t * dI[cI + 2]) * w + (I4[cS + 2] + t * dI[cS + 2]) * w))
            return (I4[cI] + t * dI[cI]) * w, (I4[cI + 1] + t * dI[cI + 1]) * w, (I4[cI + 2] + t * dI[cI + 2]) * w
        nx, ny, nz = (I4[cN] + t * dI[cN]) * w, (I4[cN + 1] + t * dI[cN + 1]) * w, (I4[cN + 2] + t * dI[cN + 2]) * w
        if mode == NORMAL:
            nn = math.sqrt(nx * nx + ny * ny + nz * nz)
            if nn > 0.0:
                nx, ny, nz = nx / nn, ny / nn, nz / nn
            return nx, ny, nz
        if ckd >= 0:  # kd varies over the face (vertex colours): interpolated too
            kdr, kdg, kdb = (I4[ckd] + t * dI[ckd]) * w, (I4[ckd + 1] + t * dI[ckd + 1]) * w, (I4[ckd + 2] + t * dI[ckd + 2]) * w
        else:
            kdr, kdg, kdb = mat.fkd[f, 0], mat.fkd[f, 1], mat.fkd[f, 2]
        px, py, pz = (I4[cP] + t * dI[cP]) * w, (I4[cP + 1] + t * dI[cP + 1]) * w, (I4[cP + 2] + t * dI[cP + 2]) * w
        m = mat.fmat[f]
        if cuv >= 0:  # textured: texture(uv) (ambient + diffuse) + specular
            tr, tg, tb = texel(mat.tex, mat.tinfo, m, (I4[cuv] + t * dI[cuv]) * w, (I4[cuv + 1] + t * dI[cuv + 1]) * w)
            dr, dg, db, sr, sg, sb = _light(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights, True)
            return (min(1.0, tr * _clamp01(dr) + _clamp01(sr)), min(1.0, tg * _clamp01(dg) + _clamp01(sg)),
                    min(1.0, tb * _clamp01(db) + _clamp01(sb)))
        return illuminate(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights)
    return fragment


fragment_flat, fragment_gouraud, fragment_phong, fragment_normal = (make_fragment(m) for m in (FLAT, GOURAUD, PHONG,
                                                                                                NORMAL))
"""fragment() per mode. Kernels call them as globals, in a branch on their own constant mode (which
Numba prunes before typing): a dispatcher held in a closure would give the kernel a different cache
key in every process (Numba hashes the closure's pickled contents), so it would never be cached."""


@part(_nrt=False)
def _store(g, i, keep, cN, cP, ckd, cuv, f, t, q, I4, dI, mat, eye, inv):
    """Phong's fragment at t along the span into pixel i of the G-buffer row g (GBUF channels) where
    keep (it passed the depth test): N and (P - eye) inv as a = (I4 + t dI) / q (inv = 1 / the
    scene's size, lighting.Lights.scale, so float32 holds it at any scale), kd (interpolated where it
    varies, else the face's) and, textured, the texture's colour T at uv; light_row lights the
    pixels once the band's faces are drawn."""
    w = 1.0 / q
    for c in range(3):
        g[c, i] = np.float32((I4[cN + c] + t * dI[cN + c]) * w) if keep else g[c, i]
        g[3 + c, i] = np.float32(((I4[cP + c] + t * dI[cP + c]) * w - eye[c]) * inv) if keep else g[3 + c, i]
    if ckd >= 0:
        for c in range(3):
            g[6 + c, i] = np.float32((I4[ckd + c] + t * dI[ckd + c]) * w) if keep else g[6 + c, i]
    else:
        for c in range(3):
            g[6 + c, i] = np.float32(mat.fkd[f, c]) if keep else g[6 + c, i]
    if cuv >= 0:
        tr, tg, tb = texel(mat.tex, mat.tinfo, mat.fmat[f], (I4[cuv] + t * dI[cuv]) * w,
                           (I4[cuv + 1] + t * dI[cuv + 1]) * w)
        g[9, i] = np.float32(tr) if keep else g[9, i]
        g[10, i] = np.float32(tg) if keep else g[10, i]
        g[11, i] = np.float32(tb) if keep else g[11, i]


def make_draw(mode, layout, trace=False):
    """The scan-conversion kernel for one mode (FLAT, GOURAUD, PHONG or NORMAL) and attribute
    layout (shade.vertex.Layout). With trace=True, the same kernel also writes down its edge
    table, spans and pixels (TraceLog): what `shade trace` shows are the renderer's own numbers,
    not a second implementation's."""
    deferred = mode == PHONG  # Phong lights the visible fragments after the band's faces (light_row)

    @variant(jit(_nrt=False, nogil=True), MODE_NAMES[mode] + ("_trace" if trace else ""))
    def draw(worker, workers, faces, s, bins, face_rgb, mat, lights, out, log, layout, shader, tmp):
        """Clear, scan-convert the band's faces in index order, resolve depth and coverage; band
        by band, for the bands worker, worker + workers, ... out.totals[worker] = its covered
        pixels and fragments. faces and the set-up s (clip.Setup) give the polygons, bins (Bins)
        the faces of each band, face_rgb flat's colours, mat and lights (lighting.Materials,
        Lights) the shading; out (Buffers) is written, log (TraceLog) only by the trace kernels,
        layout (vertex.Layout) says where each attribute is in s.sa's rows, shader is Phong's deferred
        lighting (the address of the light_row variant for mat and lights, lighting.light_row_entry;
        0 for the other modes), tmp (Scratch) is the worker's own. The layout is chosen at run time: the span loops it selects (textured or not)
        and the branches it decides inside them (kd interpolated or per face) are loop-invariant,
        which LLVM hoists out of the loops (measured: the same vector code and speed as a kernel
        compiled per layout, one compilation per mode instead of four).

        Compiled without reference counting (scratch space comes from the caller): with it, every
        array an inlined helper takes would pay an atomic increment and decrement per triangle."""
        band_off, band_items = bins.off, bins.items
        cI, cS, cN, cP, ckd, cuv = layout.I, layout.S, layout.N, layout.P, layout.kd, layout.uv
        r0f, r1f, clip_of, poly_off, poly_idx = s.r0, s.r1, s.clip_of, s.poly_off, s.poly_idx
        sx, sy, sz, sq, sa = s.sx, s.sy, s.sz, s.sq, s.sa
        background, color, depth, face_id, frags, mask = (out.background, out.color, out.depth, out.face,
                                                          out.frags, out.mask)
        load, zwrite, zclear = out.load, out.zwrite, out.zclear
        less, equal, greater = (out.zfunc & 1) != 0, (out.zfunc & 2) != 0, (out.zfunc & 4) != 0
        log_e, log_s, log_p, nlog = log.edges, log.spans, log.pixels, log.n
        iscratch, fscratch, ascratch, zbuf = tmp.i, tmp.f, tmp.a, tmp.zbuf
        gbuf, extent, work, fid, frg = tmp.gbuf, tmp.extent, tmp.work, tmp.face, tmp.frags
        H, W = mask.shape
        keep_depth, keep_face, keep_frags = depth.shape[0] > 0, face_id.shape[0] > 0, frags.shape[0] > 0
        K = sa.shape[1]
        nbands = (H + BAND - 1) // BAND
        r0, r1, order, ael, ends = iscratch[0], iscratch[1], iscratch[2], iscratch[3], iscratch[4:6]
        x, dx, z, dz, q, dq, ael_x = (fscratch[0], fscratch[1], fscratch[2], fscratch[3], fscratch[4],
                                      fscratch[5], fscratch[6])
        a, da = ascratch[0], ascratch[1]
        I4, dI = fscratch[7, :K], fscratch[8, :K]
        cs = fscratch[9:11]  # the snapped edges' x and dx/dy (_edge, _column)
        tol = 1e-6 + 1e-12 * W  # _column's
        eye, inv_scale = lights.eye, 1.0 / lights.scale  # Phong's G-buffer holds (P - eye) / scale
        pixels = fragments = lit = 0
        E0, E1, E2 = np.int64(0), np.int64(1), np.int64(2)  # not literals: one compilation of _edge, _edge_values
        start = cycles()
        # bands are dealt out in turn, so both threads get work wherever the mesh is
        for band in range(worker, nbands, workers):
            b0 = band * BAND
            b1 = min(H, b0 + BAND)
            if deferred:
                for r in range(b1 - b0):
                    extent[0, r], extent[1, r] = W, 0
                logged = nlog[2]
            for y in range(b0, b1):
                for i in range(W):
                    zbuf[y - b0, i] = depth[y, i] if load else zclear
                    fid[y - b0, i] = -1
                    frg[y - b0, i] = 0
            for item in range(band_off[band], band_off[band + 1]):
                f = band_items[item]
                cp = clip_of[f]
                if cp < 0:
                    # A whole triangle: its edge table is the long edge top-bottom (0) and the
                    # short ones top-mid (1) and mid-bottom (2); the active pair is (0, 1 or 2).
                    v0, v1, v2 = faces[f, 0], faces[f, 1], faces[f, 2]
                    if sy[v1] < sy[v0]:
                        v0, v1 = v1, v0
                    if sy[v2] < sy[v1]:
                        v1, v2 = v2, v1
                        if sy[v1] < sy[v0]:
                            v0, v1 = v1, v0
                    _edge(E0, v0, v2, sx, sy, r0, r1, x, dx, ends, cs)
                    upper = sy[v0] != sy[v1] and _edge(E1, v0, v1, sx, sy, r0, r1, x, dx, ends, cs)
                    lower = sy[v1] != sy[v2] and _edge(E2, v1, v2, sx, sy, r0, r1, x, dx, ends, cs)
                    ready = False  # the edges' z, q and attributes are set up at the first pixel
                    if trace:
                        ne = 0
                        for e in range(3):
                            if e == 0 or (e == 1 and upper) or (e == 2 and lower):
                                _edge_values(e, sy, sz, sq, sa, r0, ends, z, dz, q, dq, a, da)
                                order[ne] = e
                                ne += 1
                        ready = True
                else:
                    # The polygon clipping made of a triangle: the general edge table.
                    ne = edge_table(poly_idx[poly_off[cp]:poly_off[cp + 1]], sx, sy, sz, sq, sa,
                                    r0, r1, x, dx, z, dz, q, dq, a, da, order, ends, cs)
                    ready = True
                    nact = 0
                    nxt = 0
                if trace and nlog[0] == 0:
                    for j in range(ne):
                        _log_edge(log_e, j, order[j], r0, r1, ends, x, dx, z, dz, q, dq, a, da)
                    nlog[0] = ne
                for y in range(max(b0, r0f[f]), min(b1, r1f[f])):
                    if cp < 0:
                        e = 1 if upper and y < r1[1] else 2
                        if e == 2 and not lower:
                            continue
                        ael[0], ael[1] = 0, e
                        ael_x[0] = x[0] + (y - r0[0]) * dx[0]
                        ael_x[1] = x[e] + (y - r0[e]) * dx[e]
                        if ael_x[1] < ael_x[0]:
                            ael[0], ael[1] = e, 0
                            ael_x[0], ael_x[1] = ael_x[1], ael_x[0]
                        nact = 2
                    else:
                        # active-edge list: drop edges that ended, add those starting here
                        kept = 0
                        for j in range(nact):
                            if r1[ael[j]] > y:
                                ael[kept] = ael[j]
                                kept += 1
                        nact = kept
                        while nxt < ne and r0[order[nxt]] <= y:
                            if r1[order[nxt]] > y:
                                ael[nact] = order[nxt]
                                nact += 1
                            nxt += 1
                        for j in range(nact):
                            e = ael[j]
                            ael_x[j] = x[e] + (y - r0[e]) * dx[e]
                            m = j  # keep the list sorted by x
                            while m > 0 and ael_x[m - 1] > ael_x[m]:
                                ael_x[m - 1], ael_x[m] = ael_x[m], ael_x[m - 1]
                                ael[m - 1], ael[m] = ael[m], ael[m - 1]
                                m -= 1
                    zrow, idrow, frow = zbuf[y - b0], fid[y - b0], frg[y - b0]  # the band's rows
                    for j in range(0, nact - 1, 2):
                        # the span between active edges e4 (left, at x4) and e5 (right, at x5)
                        e4, e5 = ael[j], ael[j + 1]
                        x4, x5 = ael_x[j], ael_x[j + 1]
                        i0 = max(0, _column(e4, y, r0, cs, sx, sy, ends, tol))
                        i1 = min(W, _column(e5, y, r0, cs, sx, sy, ends, tol))
                        if i0 >= i1 and not trace:
                            continue  # (a trace also writes down spans that cover no pixel centre)
                        if not ready:
                            _edge_values(E0, sy, sz, sq, sa, r0, ends, z, dz, q, dq, a, da)
                            if upper:
                                _edge_values(E1, sy, sz, sq, sa, r0, ends, z, dz, q, dq, a, da)
                            if lower:
                                _edge_values(E2, sy, sz, sq, sa, r0, ends, z, dz, q, dq, a, da)
                            ready = True
                        k4, k5 = y - r0[e4], y - r0[e5]
                        inv = 1.0 / (x5 - x4) if x5 > x4 else 0.0  # per span, not per pixel (snapped
                        # coverage can give a sliver a pixel where its own edges meet or cross)
                        z4 = z[e4] + k4 * dz[e4]
                        dzx = (z[e5] + k5 * dz[e5] - z4) * inv
                        q4 = q[e4] + k4 * dq[e4]
                        dqx = (q[e5] + k5 * dq[e5] - q4) * inv
                        for c in range(K):
                            I4[c] = a[e4, c] + k4 * da[e4, c]
                            dI[c] = (a[e5, c] + k5 * da[e5, c] - I4[c]) * inv
                        if trace:
                            _log_span(log_s, nlog[1], y, e4, e5, x4, x5, i0, i1, z4, dzx, q4, dqx, I4, a, da, k5)
                            nlog[1] += 1
                        g = gbuf[y - b0]
                        if deferred and i0 < i1:
                            extent[0, y - b0] = min(extent[0, y - b0], i0)
                            extent[1, y - b0] = max(extent[1, y - b0], i1)
                        if not trace and cuv < 0:
                            # Branch-free, so that it is vector code: every fragment is shaded and
                            # kept where it passes the depth test. An unsigned i carries no
                            # wraparound check; i + 0.5 is the same number as for a signed i.
                            # (Textured, a texel lookup keeps the loop scalar anyway, so the loop
                            # below tests depth first and looks up only the visible fragments.)
                            for i in range(np.uint64(max(i0, 0)), np.uint64(max(i1, 0))):
                                t = i + 0.5 - x4
                                zp = z4 + t * dzx
                                frow[i] += 1
                                # the depth test (shade's: strict less, so the earlier face wins ties)
                                zr = zrow[i]
                                keep = ((zp < zr) & less) | ((zp == zr) & equal) | ((zp > zr) & greater)
                                zrow[i] = zp if keep & zwrite else zr
                                idrow[i] = f if keep else idrow[i]
                                if deferred:
                                    _store(g, i, keep, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4, dI, mat, eye, inv_scale)
                                else:
                                    if mode == FLAT:
                                        r, gg, b = fragment_flat(cI, cS, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4, dI,
                                                                 face_rgb, mat, lights)
                                    elif mode == GOURAUD:
                                        r, gg, b = fragment_gouraud(cI, cS, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4,
                                                                    dI, face_rgb, mat, lights)
                                    else:
                                        r, gg, b = fragment_normal(cI, cS, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4,
                                                                   dI, face_rgb, mat, lights)
                                    g[0, i] = r if keep else g[0, i]
                                    g[1, i] = gg if keep else g[1, i]
                                    g[2, i] = b if keep else g[2, i]
                            continue
                        for i in range(i0, i1):
                            t = i + 0.5 - x4
                            zp = z4 + t * dzx
                            frow[i] += 1
                            zr = zrow[i]
                            if not (((zp < zr) & less) | ((zp == zr) & equal) | ((zp > zr) & greater)):
                                continue  # depth test before any shading
                            zrow[i] = zp if zwrite else zr
                            idrow[i] = f
                            if deferred:
                                _store(g, i, True, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4, dI, mat, eye, inv_scale)
                            elif mode == FLAT:
                                g[0, i], g[1, i], g[2, i] = fragment_flat(
                                    cI, cS, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4, dI, face_rgb, mat, lights)
                            elif mode == GOURAUD:
                                g[0, i], g[1, i], g[2, i] = fragment_gouraud(
                                    cI, cS, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4, dI, face_rgb, mat, lights)
                            else:
                                g[0, i], g[1, i], g[2, i] = fragment_normal(
                                    cI, cS, cN, cP, ckd, cuv, f, t, q4 + t * dqx, I4, dI, face_rgb, mat, lights)
                            if trace:
                                _log_pixel(log_p, nlog[2], mode, cN, y, i, t, zp, q4 + t * dqx, I4, dI, g)
                                nlog[2] += 1
            if deferred:  # the band's visible fragments lit, row by row: their colour into g's rows 0-2
                c = cycles()
                for y in range(b0, b1):
                    if extent[0, y - b0] < extent[1, y - b0]:
                        call_at8(shader, gbuf[y - b0], extent[0, y - b0], extent[1, y - b0], fid[y - b0], mat,
                                 lights, cuv >= 0, work)
                lit += cycles() - c
            # the band to the frame: colour (the background where nothing is), then depth, coverage
            # and counts in a loop of their own, which is vector code (fused with the colour's
            # interleaved stores, it is not: an empty 1080p frame took 8.6 ms instead of 7.2)
            bg0, bg1, bg2 = background[0], background[1], background[2]
            for y in range(b0, b1):
                g = gbuf[y - b0]  # the rows taken once (a 2-D index per pixel costs more: measured)
                crow, frow, g0, g1, g2 = color[y], fid[y - b0], g[0], g[1], g[2]
                for i in range(W):
                    covered = frow[i] >= 0
                    crow[i, 0] = g0[i] if covered else (crow[i, 0] if load else bg0)
                    crow[i, 1] = g1[i] if covered else (crow[i, 1] if load else bg1)
                    crow[i, 2] = g2[i] if covered else (crow[i, 2] if load else bg2)
            if trace and deferred:  # the trace's fragments get the colour the lighting gave them
                for row in range(logged, nlog[2]):
                    y, i = int(log_p[row, 0]), int(log_p[row, 1])
                    for c in range(3):
                        log_p[row, log_p.shape[1] - 3 + c] = color[y, i, c]
            for y in range(b0, b1):
                for i in range(W):
                    mask[y, i] = (fid[y - b0, i] >= 0) | (load & mask[y, i])
                    pixels += mask[y, i]
                    fragments += frg[y - b0, i]
            # the buffers a caller asked for (raster.draw: an empty array is one not asked for),
            # each in a loop of its own, which is vector code
            if keep_depth:
                for y in range(b0, b1):
                    for i in range(W):
                        depth[y, i] = zbuf[y - b0, i]
            if keep_face:
                for y in range(b0, b1):
                    for i in range(W):
                        face_id[y, i] = fid[y - b0, i]
            if keep_frags:
                for y in range(b0, b1):
                    for i in range(W):
                        frags[y, i] = frg[y - b0, i]
        out.totals[worker, 0] = pixels
        out.totals[worker, 1] = fragments
        out.totals[worker, 2] = lit
        out.totals[worker, 3] = cycles() - start

    return draw


@part(_nrt=False)
def _log_edge(log, row, e, r0, r1, ends, x, dx, z, dz, q, dq, a, da):
    """Trace: edge e as [e, r0, r1, top, bottom, x, dx, z, dz, q, dq, a'(K), da'(K)]."""
    K = a.shape[1]
    log[row, 0], log[row, 1], log[row, 2], log[row, 3], log[row, 4] = e, r0[e], r1[e], ends[0, e], ends[1, e]
    log[row, 5], log[row, 6], log[row, 7], log[row, 8], log[row, 9], log[row, 10] = x[e], dx[e], z[e], dz[e], q[e], dq[e]
    for c in range(K):
        log[row, 11 + c] = a[e, c]
        log[row, 11 + K + c] = da[e, c]


@part(_nrt=False)
def _log_span(log, row, y, e4, e5, x4, x5, i0, i1, z4, dzx, q4, dqx, I4, a, da, k5):
    """Trace: a span as [y, e4, e5, x4, x5, i0, i1, z4, dz/dx, q4, dq/dx, I4'(K), I5'(K)]."""
    K = a.shape[1]
    log[row, 0], log[row, 1], log[row, 2], log[row, 3], log[row, 4], log[row, 5], log[row, 6] = (
        y, e4, e5, x4, x5, i0, i1)
    log[row, 7], log[row, 8], log[row, 9], log[row, 10] = z4, dzx, q4, dqx
    for c in range(K):
        log[row, 11 + c] = I4[c]
        log[row, 11 + K + c] = a[e5, c] + k5 * da[e5, c]


@part(_nrt=False)
def _log_pixel(log, row, mode, cN, y, i, t, zp, qp, I4, dI, g):
    """Trace: a fragment as [y, i, t, z, q, a(K) = a'/q, N/|N| (3, Phong only: N from column cN),
    rgb(3)]: the interpolated values exactly as the kernel computes them (the same expressions,
    the same order)."""
    K = I4.shape[0]
    log[row, 0], log[row, 1], log[row, 2], log[row, 3], log[row, 4] = y, i, t, zp, qp
    if mode != FLAT:
        w = 1.0 / qp
        for c in range(K):
            log[row, 5 + c] = (I4[c] + t * dI[c]) * w
    if mode == PHONG:
        nx, ny, nz = log[row, 5 + cN], log[row, 6 + cN], log[row, 7 + cN]
        nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        log[row, 5 + K], log[row, 6 + K], log[row, 7 + K] = nx / nn, ny / nn, nz / nn
    log[row, log.shape[1] - 3] = g[0, i]  # Phong's: filled in once the band is lit
    log[row, log.shape[1] - 2] = g[1, i]
    log[row, log.shape[1] - 1] = g[2, i]


DRAW = {}
"""The draw kernels built so far, by (mode, layout, trace) (draw_kernel)."""
_BUILDING = threading.Lock()


def draw_kernel(mode, layout, trace=False):
    """The scan-conversion kernel for mode and layout (built on first use, compiled on its first
    call or loaded from Numba's cache). The trace kernels (trace=True) also keep a record of the
    edge table, the spans and every fragment; they are run on one face, by one worker."""
    key = (mode, trace)  # (the layout is an argument: vertex.Layout)
    kernel = DRAW.get(key)
    if kernel is None:
        with _BUILDING:  # two threads rendering at once build (and so compile) a kernel once
            kernel = DRAW.get(key)
            if kernel is None:
                kernel = DRAW[key] = make_draw(mode, layout, trace)
    return kernel


def scratch(K, W, deferred=False):
    """One worker's scratch space for the draw kernel (Scratch): edge rows and order, edge values,
    attributes, z rows; deferred (Phong): the G-buffer, extents and work rows (zeros: pixels a span
    leaves out of the G-buffer hold finite values, lit and then dropped)."""
    return Scratch(np.empty((6, MAXV), np.int64), np.empty((11, max(MAXV, K))), np.empty((2, MAXV, K)),
                   np.empty((BAND, W)), np.zeros((BAND, GBUF if deferred else 3, W), np.float32),
                   np.empty((2, BAND), np.int64), np.zeros((WORK, W if deferred else 1), np.float32),
                   np.empty((BAND, W), np.int32), np.empty((BAND, W), np.int32))
