"""Clip stage kernel: clip triangles in homogeneous clip space, project, set up polygons.

Planes (inside where the distance is >= 0), near first so every later vertex has w > 0:
    near z + w,  far w - z,  and a guard band  G w +- x,  G w +- y
Inside the guard band no side clipping is needed (spans are clamped to the image); outside it
clipping keeps coordinates finite and spans bounded. A triangle crossing a plane becomes the
clipped convex polygon (Sutherland-Hodgman), never a dropped or wrapped-around shape.

Viewport: xs = (x/w + 1) W/2,  ys = (1 - y/w) H/2 (NDC y = +1 is row 0),  zs = (z/w + 1)/2.
Perspective-correct interpolation carries attribute/w and q = 1/w; `screen` carries the
attribute itself and q = 1, so the scan converter's a = a' / q is the same code for both.
"""
import math

import numpy as np

from . import jit

GUARD = 4.0
MAXV = 9  # a triangle clipped by 6 planes has at most 3 + 6 vertices
NEAR = 0

CULL_NONE, CULL_BACK, CULL_FRONT = 0, 1, 2


@jit(inline="always")
def _distance(plane, x, y, z, w):
    if plane == 0:
        return z + w
    if plane == 1:
        return w - z
    if plane == 2:
        return GUARD * w + x
    if plane == 3:
        return GUARD * w - x
    if plane == 4:
        return GUARD * w + y
    return GUARD * w - y


@jit
def _outcode(C, v):
    code = 0
    for plane in range(6):
        if _distance(plane, C[v, 0], C[v, 1], C[v, 2], C[v, 3]) < 0.0:
            code |= 1 << plane
    return code


@jit
def _project(c, a, perspective, W, H, j, sx, sy, sz, sq, sa):
    """Write clip-space vertex c (x, y, z, w) with attributes a as screen vertex j."""
    q = 1.0 / c[3]
    sx[j] = (c[0] * q + 1.0) * 0.5 * W
    sy[j] = (1.0 - c[1] * q) * 0.5 * H
    sz[j] = c[2] * q * 0.5 + 0.5
    if not perspective:
        q = 1.0
    sq[j] = q
    for k in range(a.shape[0]):
        sa[j, k] = a[k] * q


@jit
def _clip(poly, n, tmp, planes, perspective):
    """Sutherland-Hodgman over the planes in the bit set; poly rows are x, y, z, w, attributes.

    Each crossing is computed from its inside end toward its outside end, so two triangles that
    share an edge get bit-identical new vertices. In `screen` mode the attributes of a vertex made
    by a side or far plane follow the screen-space parameter s = t w_out / w_new, so they stay
    linear in screen space; at the near plane the original has no screen image and t is used.
    """
    width = poly.shape[1]
    src, dst = poly, tmp
    for plane in range(6):
        if not (planes >> plane) & 1:
            continue
        m = 0
        for i in range(n):
            j = (i + 1) % n
            dA = _distance(plane, src[i, 0], src[i, 1], src[i, 2], src[i, 3])
            dB = _distance(plane, src[j, 0], src[j, 1], src[j, 2], src[j, 3])
            if dA >= 0.0:
                for c in range(width):
                    dst[m, c] = src[i, c]
                m += 1
            if (dA >= 0.0) != (dB >= 0.0):
                a, b, da, db = (i, j, dA, dB) if dA >= 0.0 else (j, i, dB, dA)
                t = da / (da - db)
                for c in range(4):
                    dst[m, c] = src[a, c] + t * (src[b, c] - src[a, c])
                s = t
                if not perspective and plane != NEAR:
                    s = t * src[b, 3] / dst[m, 3]
                for c in range(4, width):
                    dst[m, c] = src[a, c] + s * (src[b, c] - src[a, c])
                m += 1
        n = m
        src, dst = dst, src
        if n < 3:
            return 0, src
    return n, src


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
        if not area != 0.0:  # zero area (or NaN): a degenerate face covers nothing
            counts[3] += 1
            continue
        front = area < 0.0
        if (cull == CULL_BACK and not front) or (cull == CULL_FRONT and front):
            counts[2] += 1
            continue
        r0 = max(0, int(math.ceil(ymin - 0.5)))
        r1 = min(H, int(math.ceil(ymax - 0.5)))
        if r0 >= r1 or math.ceil(xmin - 0.5) >= W or math.ceil(xmax - 0.5) <= 0:
            counts[4] += 1  # no pixel centre inside the image
            continue
        poly_face[npoly], poly_r0[npoly], poly_r1[npoly] = f, r0, r1
        npoly += 1
        poly_off[npoly] = start + n
        counts[5] += 1
    return (sx[:nextv], sy[:nextv], sz[:nextv], sq[:nextv], sa[:nextv],
            poly_off[:npoly + 1], poly_idx[:poly_off[npoly]], poly_face[:npoly],
            poly_r0[:npoly], poly_r1[:npoly], counts)
