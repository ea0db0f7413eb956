"""The straightforward reference path: what the optimised kernels must reproduce bit for bit.

`assemble` clips and sets up every triangle serially into a compact polygon list; the draw
kernel lets every band walk every polygon through the general edge-table / active-edge-list
code. Simple and slow; the tests render scenes both ways and compare the bytes. Its span
loop repeats the fast kernel's on purpose: a comparison against shared code would prove less.
What a fragment's colour is (raster.fragment, a mode's shading), like the lighting model, is
shared: the formula tests check those against hand-worked values.
"""
import math

import numpy as np
from numba import prange

from . import jit, variant
from .clip import CULL_BACK, CULL_FRONT, MAXV, _clip, _outcode, _project, first_row, snap
from .raster import (BAND, FLAT, GOURAUD, MODE_NAMES, PHONG, column, edge_table, fragment_flat, fragment_gouraud,
                     fragment_normal, fragment_phong)


@jit
def assemble(C, faces, attr, perspective, cull, W, H):
    """Clip, project and set up every triangle, in index order, for the scan converter.

    Returns screen vertices (sx, sy, sz, sq, sa: the mesh's own vertices, then those made by
    clipping), polygons (offsets into an index list, source face, scan-line rows [r0, r1) they
    touch) and counts (outside, clipped, culled, degenerate, empty, drawn).
    """
    nv, nf, K = C.shape[0], faces.shape[0], attr.shape[1]
    codes = np.empty(nv, np.int64)
    for v in range(nv):
        codes[v] = _outcode(C, v)
    nclip = 0
    for f in range(nf):
        a, b, c = codes[faces[f, 0]], codes[faces[f, 1]], codes[faces[f, 2]]
        if (a & b & c) == 0 and (a | b | c) != 0:
            nclip += 1
    total = nv + nclip * MAXV
    sx, sy, sz, sq = np.empty(total), np.empty(total), np.empty(total), np.empty(total)
    sa = np.empty((total, K))
    for v in range(nv):
        if codes[v] & 1:  # behind the near plane: only clipped copies of it are ever drawn
            sx[v] = sy[v] = sz[v] = sq[v] = np.nan
            sa[v, :] = np.nan
        else:
            _project(C[v], attr[v], perspective, W, H, v, sx, sy, sz, sq, sa)
    poly_off = np.empty(nf + 1, np.int64)
    poly_idx = np.empty(3 * nf + 6 * nclip, np.int64)
    poly_face = np.empty(nf, np.int64)
    poly_r0 = np.empty(nf, np.int64)
    poly_r1 = np.empty(nf, np.int64)
    counts = np.zeros(6, np.int64)
    buf = np.empty((MAXV + 1, 4 + K))
    tmp = np.empty((MAXV + 1, 4 + K))
    nextv = nv
    npoly = 0
    poly_off[0] = 0
    for f in range(nf):
        a, b, c = codes[faces[f, 0]], codes[faces[f, 1]], codes[faces[f, 2]]
        if a & b & c:
            counts[0] += 1
            continue
        start = poly_off[npoly]
        if (a | b | c) == 0:
            for k in range(3):
                poly_idx[start + k] = faces[f, k]
            n = 3
        else:
            counts[1] += 1
            for k in range(3):
                v = faces[f, k]
                buf[k, :4] = C[v]
                buf[k, 4:] = attr[v]
            n, out = _clip(buf, 3, tmp, a | b | c, perspective)
            if n < 3:
                counts[0] += 1
                continue
            for k in range(n):
                _project(out[k, :4], out[k, 4:], perspective, W, H, nextv, sx, sy, sz, sq, sa)
                poly_idx[start + k] = nextv
                nextv += 1
        # signed area in screen space (y down): CCW in NDC, the front, is negative here
        area = 0.0
        ymin, ymax, xmin, xmax = np.inf, -np.inf, np.inf, -np.inf
        for k in range(n):
            i, j = poly_idx[start + k], poly_idx[start + (k + 1) % n]
            area += sx[i] * sy[j] - sx[j] * sy[i]
            ymin, ymax = min(ymin, sy[i]), max(ymax, sy[i])
            xmin, xmax = min(xmin, sx[i]), max(xmax, sx[i])
        if not abs(area) > 0.0:  # zero area (or NaN): a degenerate face covers nothing
            counts[3] += 1
            continue
        front = area < 0.0
        if (cull == CULL_BACK and not front) or (cull == CULL_FRONT and front):
            counts[2] += 1
            continue
        r0 = max(0, first_row(ymin))
        r1 = min(H, first_row(ymax))
        if r0 >= r1 or math.ceil(snap(xmin) - 0.5) >= W or math.ceil(snap(xmax) - 0.5) <= 0:
            counts[4] += 1  # no pixel centre inside the image
            continue
        poly_face[npoly], poly_r0[npoly], poly_r1[npoly] = f, r0, r1
        npoly += 1
        poly_off[npoly] = start + n
        counts[5] += 1
    return (sx[:nextv], sy[:nextv], sz[:nextv], sq[:nextv], sa[:nextv],
            poly_off[:npoly + 1], poly_idx[:poly_off[npoly]], poly_face[:npoly],
            poly_r0[:npoly], poly_r1[:npoly], counts)


def make_draw(mode, layout):
    """The scan-conversion kernel for one mode (FLAT, GOURAUD, PHONG or NORMAL) and attribute
    layout (shade.vertex.Layout: the columns of the attributes, -1 where the layout has none)."""
    cI, cS, cN, cP, kd, uv = layout.I, layout.S, layout.N, layout.P, layout.kd, layout.uv

    @variant(jit(parallel=True), f"{MODE_NAMES[mode]}_{'_'.join(str(c).replace('-', 'm') for c in layout)}")
    def draw(poly_off, poly_idx, poly_face, poly_r0, poly_r1, sx, sy, sz, sq, sa, face_rgb, mat, lights,
             color, depth, face_id, frags):
        """Scan-convert every polygon, in index order, into the buffers, shaded with the material
        tables mat and the lights (shade.lighting.Materials, Lights)."""
        H, W = depth.shape
        K = sa.shape[1]
        npoly = poly_face.shape[0]
        for band in prange((H + BAND - 1) // BAND):
            b0 = band * BAND
            b1 = min(H, b0 + BAND)
            r0 = np.empty(MAXV, np.int64)
            r1 = np.empty(MAXV, np.int64)
            order = np.empty(MAXV, np.int64)
            ends = np.empty((2, MAXV), np.int64)
            x, dx, z, dz = np.empty(MAXV), np.empty(MAXV), np.empty(MAXV), np.empty(MAXV)
            q, dq = np.empty(MAXV), np.empty(MAXV)
            a, da = np.empty((MAXV, K)), np.empty((MAXV, K))
            ael = np.empty(MAXV, np.int64)
            ael_x = np.empty(MAXV)
            cs = np.empty((2, MAXV))  # (edge_table's; the columns here come from column(), exact)
            I4, dI = np.empty(K), np.empty(K)
            for p in range(npoly):
                if poly_r1[p] <= b0 or poly_r0[p] >= b1:
                    continue
                ne = edge_table(poly_idx[poly_off[p]:poly_off[p + 1]], sx, sy, sz, sq, sa, r0, r1, x, dx, z, dz, q, dq, a, da,
                                order, ends, cs)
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
                        i0 = max(0, column(e4, y, sx, sy, ends))
                        i1 = min(W, column(e5, y, sx, sy, ends))
                        if i0 >= i1:
                            continue
                        k4, k5 = y - r0[e4], y - r0[e5]
                        inv = 1.0 / (x5 - x4) if x5 > x4 else 0.0  # per span, not per pixel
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
                                rgb = fragment_flat(cI, cS, cN, cP, kd, uv, f, t, q4 + t * dqx, I4, dI, face_rgb, mat,
                                                    lights)
                            elif mode == GOURAUD:
                                rgb = fragment_gouraud(cI, cS, cN, cP, kd, uv, f, t, q4 + t * dqx, I4, dI, face_rgb,
                                                       mat, lights)
                            elif mode == PHONG:
                                rgb = fragment_phong(cI, cS, cN, cP, kd, uv, f, t, q4 + t * dqx, I4, dI, face_rgb, mat,
                                                     lights)
                            else:
                                rgb = fragment_normal(cI, cS, cN, cP, kd, uv, f, t, q4 + t * dqx, I4, dI, face_rgb,
                                                      mat, lights)
                            color[y, i, 0], color[y, i, 1], color[y, i, 2] = rgb

    return draw


REFERENCE_DRAW = {}
"""The reference kernels built so far, by (mode, layout) (see reference_draw)."""


def reference_draw(mode, layout):
    """The reference kernel for mode and attribute layout (built on first use)."""
    key = (mode, layout)
    if key not in REFERENCE_DRAW:
        REFERENCE_DRAW[key] = make_draw(*key)
    return REFERENCE_DRAW[key]
