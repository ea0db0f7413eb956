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
        if not _distance(plane, C[v, 0], C[v, 1], C[v, 2], C[v, 3]) >= 0.0:  # NaN is outside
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


# Status of a face after setup (counted into Image.stats)
DRAWN, OUTSIDE, CLIPPED, CULLED, DEGENERATE, EMPTY = 0, 1, 2, 3, 4, 5


@jit(inline="always")
def _classify(f, area, ymin, ymax, xmin, xmax, cull, W, H, status, r0, r1):
    """Facing, culling and the scan-line rows [r0, r1) of a projected polygon of signed area `area`."""
    r0[f] = r1[f] = 0
    if not abs(area) > 0.0:  # zero area (or NaN): a degenerate face covers nothing
        status[f] = DEGENERATE
        return
    front = area < 0.0  # screen y points down: CCW in NDC, the front, has negative area here
    if (cull == CULL_BACK and not front) or (cull == CULL_FRONT and front):
        status[f] = CULLED
        return
    top = max(0, int(math.ceil(ymin - 0.5)))
    bottom = min(H, int(math.ceil(ymax - 0.5)))
    if top >= bottom or math.ceil(xmin - 0.5) >= W or math.ceil(xmax - 0.5) <= 0:
        status[f] = EMPTY  # no pixel centre inside the image
        return
    r0[f], r1[f] = top, bottom


@jit
def _finish(f, n, idx, sx, sy, cull, W, H, status, r0, r1):
    """_classify a polygon with vertex ids idx[:n] (shoelace area, summed in vertex order)."""
    area = 0.0
    ymin, ymax, xmin, xmax = np.inf, -np.inf, np.inf, -np.inf
    for k in range(n):
        i, j = idx[k], idx[(k + 1) % n]
        area += sx[i] * sy[j] - sx[j] * sy[i]
        ymin, ymax = min(ymin, sy[i]), max(ymax, sy[i])
        xmin, xmax = min(xmin, sx[i]), max(xmax, sx[i])
    _classify(f, area, ymin, ymax, xmin, xmax, cull, W, H, status, r0, r1)


@jit(inline="always")
def _finish_triangle(f, a, b, c, sx, sy, cull, W, H, status, r0, r1):
    """_finish for a triangle, unrolled; the same sums in the same order, so the same bits."""
    area = 0.0
    area += sx[a] * sy[b] - sx[b] * sy[a]
    area += sx[b] * sy[c] - sx[c] * sy[b]
    area += sx[c] * sy[a] - sx[a] * sy[c]
    _classify(f, area, min(sy[a], sy[b], sy[c]), max(sy[a], sy[b], sy[c]),
              min(sx[a], sx[b], sx[c]), max(sx[a], sx[b], sx[c]), cull, W, H, status, r0, r1)


@jit(nogil=True, _nrt=False)
def project_vertices(w, workers, C, attr, perspective, W, H, codes, sx, sy, sz, sq, sa):
    """Chunk w of the vertices: outcode and screen image (NaN behind the near plane, where only
    clipped copies of a vertex are ever drawn)."""
    nv = C.shape[0]
    for v in range(w * nv // workers, (w + 1) * nv // workers):
        codes[v] = _outcode(C, v)
        if codes[v] & 1:
            sx[v] = sy[v] = sz[v] = sq[v] = np.nan
            sa[v, :] = np.nan
        else:
            _project(C[v], attr[v], perspective, W, H, v, sx, sy, sz, sq, sa)


@jit(nogil=True, _nrt=False)
def setup_triangles(w, workers, faces, codes, sx, sy, cull, W, H, status, r0, r1):
    """Chunk w of the faces: OUTSIDE (all vertices beyond one plane), CLIPPED (some vertex beyond
    a plane: left to clip_polygons) or a whole triangle, classified with its rows [r0, r1)."""
    nf = faces.shape[0]
    for f in range(w * nf // workers, (w + 1) * nf // workers):
        a, b, c = codes[faces[f, 0]], codes[faces[f, 1]], codes[faces[f, 2]]
        r0[f] = r1[f] = 0
        if a & b & c:
            status[f] = OUTSIDE
        elif a | b | c:
            status[f] = CLIPPED
        else:
            status[f] = DRAWN
            _finish_triangle(f, faces[f, 0], faces[f, 1], faces[f, 2], sx, sy, cull, W, H, status, r0, r1)


@jit
def clip_polygons(clipped, C, faces, attr, codes, perspective, cull, W, H, sx, sy, sz, sq, sa,
                  status, r0, r1, clip_of, poly_off, poly_idx):
    """Clip the faces listed in `clipped` (in face order) into polygons whose new screen vertices
    follow the mesh's in sx.. (room for MAXV each); polygon p of a face f (clip_of[f] = p) has the
    vertex ids poly_idx[poly_off[p]:poly_off[p + 1]]. Returns (vertices used, polygons)."""
    K = attr.shape[1]
    buf = np.empty((MAXV + 1, 4 + K))
    tmp = np.empty((MAXV + 1, 4 + K))
    nextv = C.shape[0]
    npoly = 0
    poly_off[0] = 0
    for f in clipped:
        for k in range(3):
            v = faces[f, k]
            buf[k, :4] = C[v]
            buf[k, 4:] = attr[v]
        planes = codes[faces[f, 0]] | codes[faces[f, 1]] | codes[faces[f, 2]]
        n, out = _clip(buf, 3, tmp, planes, perspective)
        if n < 3:
            status[f] = OUTSIDE
            continue
        start = poly_off[npoly]
        for k in range(n):
            _project(out[k, :4], out[k, 4:], perspective, W, H, nextv, sx, sy, sz, sq, sa)
            poly_idx[start + k] = nextv
            nextv += 1
        _finish(f, n, poly_idx[start:start + n], sx, sy, cull, W, H, status, r0, r1)
        if r1[f] > r0[f]:
            clip_of[f] = npoly
            npoly += 1
            poly_off[npoly] = start + n
    return nextv, npoly
