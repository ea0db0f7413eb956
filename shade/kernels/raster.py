"""Scan conversion kernel: edge table, active-edge list, spans, z-buffer, per-pixel shading.

Per polygon, the edge table holds for every non-horizontal edge the scan-lines it crosses
[r0, r1), x at its first scan-line centre and dx/dy, and likewise depth z, q = 1/w and the
attributes a' with their per-line steps. On each scan-line the active edges are sorted by x and
taken in pairs; along the edges the lecture's I4, I5 are interpolated, across the span
    Ip = ((x5 - xp)/(x5 - x4)) I4 + ((xp - x4)/(x5 - x4)) I5
and finally a = a' / q (q = 1 in screen-space mode). Fill rule top-left: a pixel centre
(x + 0.5, y + 0.5) belongs to a span when y0 <= yc < y1 and x4 <= xc < x5.

Rows are split into fixed bands of BAND rows, each written by one thread that visits the
polygons in index order, so the pixels do not depend on the number of threads.

`make_draw(mode)` builds one kernel per mode, with the mode a compile-time constant: the
choice is made once per draw, never per pixel.
"""
import math

import numpy as np
from numba import prange

from . import jit
from .lighting import illuminate

FLAT, GOURAUD, PHONG = 0, 1, 2
BAND = 16
MAXE = 9  # edges of a clipped triangle


@jit
def edge_table(p, poly_off, poly_idx, sx, sy, sz, sq, sa, r0, r1, x, dx, z, dz, q, dq, a, da, order):
    """Fill the edge table of polygon p; return its edge count. `order` lists edges by r0."""
    o = poly_off[p]
    n = poly_off[p + 1] - o
    ne = 0
    for k in range(n):
        i, j = poly_idx[o + k], poly_idx[o + (k + 1) % n]
        if sy[i] == sy[j]:
            continue  # horizontal: crosses no scan-line centre on its own
        top, bot = (i, j) if sy[i] < sy[j] else (j, i)
        first = math.ceil(sy[top] - 0.5)
        last = math.ceil(sy[bot] - 0.5)
        if first >= last:
            continue  # lies between two scan-line centres
        inv = 1.0 / (sy[bot] - sy[top])
        off = first + 0.5 - sy[top]  # from the top vertex to the first scan-line centre
        r0[ne], r1[ne] = first, last
        dx[ne] = (sx[bot] - sx[top]) * inv
        x[ne] = sx[top] + off * dx[ne]
        dz[ne] = (sz[bot] - sz[top]) * inv
        z[ne] = sz[top] + off * dz[ne]
        dq[ne] = (sq[bot] - sq[top]) * inv
        q[ne] = sq[top] + off * dq[ne]
        for c in range(sa.shape[1]):
            da[ne, c] = (sa[bot, c] - sa[top, c]) * inv
            a[ne, c] = sa[top, c] + off * da[ne, c]
        # insertion into the y-sorted edge table
        m = ne
        while m > 0 and r0[order[m - 1]] > first:
            order[m] = order[m - 1]
            m -= 1
        order[m] = ne
        ne += 1
    return ne


def make_draw(mode):
    """The scan-conversion kernel for one mode (FLAT, GOURAUD or PHONG)."""

    @jit(parallel=True)
    def draw(poly_off, poly_idx, poly_face, poly_r0, poly_r1, sx, sy, sz, sq, sa, face_rgb,
             lights, ka, kd, ks, ns, Ia, eye, Vd, blinn, infinite, two_sided,
             color, depth, face_id, frags):
        """Scan-convert every polygon, in index order, into the buffers."""
        H, W = depth.shape
        K = sa.shape[1]
        npoly = poly_face.shape[0]
        for band in prange((H + BAND - 1) // BAND):
            b0 = band * BAND
            b1 = min(H, b0 + BAND)
            r0 = np.empty(MAXE, np.int64)
            r1 = np.empty(MAXE, np.int64)
            order = np.empty(MAXE, np.int64)
            x, dx, z, dz = np.empty(MAXE), np.empty(MAXE), np.empty(MAXE), np.empty(MAXE)
            q, dq = np.empty(MAXE), np.empty(MAXE)
            a, da = np.empty((MAXE, K)), np.empty((MAXE, K))
            ael = np.empty(MAXE, np.int64)
            ael_x = np.empty(MAXE)
            I4, dI = np.empty(K), np.empty(K)
            for p in range(npoly):
                if poly_r1[p] <= b0 or poly_r0[p] >= b1:
                    continue
                ne = edge_table(p, poly_off, poly_idx, sx, sy, sz, sq, sa, r0, r1, x, dx, z, dz, q, dq, a, da, order)
                f = poly_face[p]
                nact = 0
                nxt = 0
                for y in range(max(b0, poly_r0[p]), min(b1, poly_r1[p])):
                    # active-edge list: drop edges that ended, add those the edge table starts here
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
                    for j in range(0, nact - 1, 2):
                        e4, e5 = ael[j], ael[j + 1]
                        x4, x5 = ael_x[j], ael_x[j + 1]
                        i0 = max(0, math.ceil(x4 - 0.5))
                        i1 = min(W, math.ceil(x5 - 0.5))
                        if i0 >= i1:
                            continue
                        k4, k5 = y - r0[e4], y - r0[e5]
                        inv = 1.0 / (x5 - x4)  # per span, not per pixel
                        z4 = z[e4] + k4 * dz[e4]
                        dzx = (z[e5] + k5 * dz[e5] - z4) * inv
                        q4 = q[e4] + k4 * dq[e4]
                        dqx = (q[e5] + k5 * dq[e5] - q4) * inv
                        for c in range(K):
                            I4[c] = a[e4, c] + k4 * da[e4, c]
                            dI[c] = (a[e5, c] + k5 * da[e5, c] - I4[c]) * inv
                        for i in range(i0, i1):
                            t = i + 0.5 - x4
                            zp = z4 + t * dzx
                            frags[y, i] += 1
                            if not zp < depth[y, i]:
                                continue  # depth test before any shading
                            depth[y, i] = zp
                            face_id[y, i] = f
                            if mode == FLAT:
                                color[y, i, 0] = face_rgb[f, 0]
                                color[y, i, 1] = face_rgb[f, 1]
                                color[y, i, 2] = face_rgb[f, 2]
                            elif mode == GOURAUD:
                                w = 1.0 / (q4 + t * dqx)
                                color[y, i, 0] = (I4[0] + t * dI[0]) * w
                                color[y, i, 1] = (I4[1] + t * dI[1]) * w
                                color[y, i, 2] = (I4[2] + t * dI[2]) * w
                            else:
                                w = 1.0 / (q4 + t * dqx)
                                color[y, i, 0], color[y, i, 1], color[y, i, 2] = illuminate(
                                    (I4[3] + t * dI[3]) * w, (I4[4] + t * dI[4]) * w, (I4[5] + t * dI[5]) * w,
                                    (I4[0] + t * dI[0]) * w, (I4[1] + t * dI[1]) * w, (I4[2] + t * dI[2]) * w,
                                    lights, ka, kd, ks, ns, Ia, eye, Vd, blinn, infinite, two_sided)

    return draw


DRAW = {m: make_draw(m) for m in (FLAT, GOURAUD, PHONG)}
