"""Clip stage kernel: clip triangles in homogeneous clip space, project, set up polygons.

Planes (inside where the distance is >= 0), near first so every later vertex has w > 0:
    near z + w,  far w - z,  and a guard band  G w +- x,  G w +- y
Inside the guard band no side clipping is needed (spans are clamped to the image); outside it
clipping keeps coordinates finite and spans bounded. A triangle crossing a plane becomes the
clipped convex polygon (Sutherland-Hodgman), never a dropped or wrapped-around shape.

Viewport: xs = (x/w + 1) W/2,  ys = (1 - y/w) H/2 (NDC y = +1 is row 0),  zs = (z/w + 1)/2.
Coverage is decided on xs and ys snapped to 1/SUB of a pixel (snap), as llvmpipe snaps them;
attributes are interpolated from the positions themselves, as llvmpipe interpolates them.
Perspective-correct interpolation carries attribute/w and q = 1/w; `screen` carries the
attribute itself and q = 1, so the scan converter's a = a' / q is the same code for both.

The set-up is lean: one pass over the vertices (project_vertices: clip coordinates straight from
the world positions, outcodes, screen images), one over the faces (setup_faces: classification,
rows, and per thread the status and band counts binning needs), then the few clipped faces in
face order (clip_polygons) and the binning's one fill (fill_bands), each thread a contiguous run
of vertices or faces, so nothing depends on the number of threads.
"""
import math

import numpy as np

from . import jit, part

GUARD = 4.0
SUB = 256
"""Subpixel grid: coverage is decided on the screen positions snapped to 1/SUB of a pixel (snap),
llvmpipe's 8 bits of subpixel precision, so that whether a pixel centre lies inside, on or outside an
edge is decided exactly (first_row, raster.column), as llvmpipe decides it."""
MAXV = 9  # a triangle clipped by 6 planes has at most 3 + 6 vertices
NEAR = 0

CULL_NONE, CULL_BACK, CULL_FRONT = 0, 1, 2


@part(_nrt=False)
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


@part(_nrt=False)
def snap(v):
    """v rounded to the nearest multiple of 1/SUB (ties to even; NaN stays NaN)."""
    return np.rint(v * SUB) * (1.0 / SUB)


@part(_nrt=False)
def first_row(y):
    """The first scan-line whose centre lies strictly below y snapped (image rows, y down):
    floor(snap(y) - 0.5) + 1.
    OpenGL's rule as llvmpipe applies it in GL's y-up window coordinates: a centre exactly on a
    polygon's bottom edge is inside, one on its top edge outside; rows [first_row(ymin),
    first_row(ymax)) are those whose centre yc has ymin < yc <= ymax."""
    return math.floor(snap(y) - 0.5) + 1


@part
def _outcode(C, v):
    code = 0
    for plane in range(6):
        if not _distance(plane, C[v, 0], C[v, 1], C[v, 2], C[v, 3]) >= 0.0:  # NaN is outside
            code |= 1 << plane
    return code


@part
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


@part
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


@part(_nrt=False)
def _rows(area, ymin, ymax, xmin, xmax, cull, W, H):
    """Facing, culling and the scan-line rows of a projected polygon of signed area `area`:
    (DRAWN, r0, r1) with r0 < r1, or (DEGENERATE, CULLED or EMPTY, 0, 0)."""
    if not abs(area) > 0.0:  # zero area (or NaN): a degenerate face covers nothing
        return DEGENERATE, 0, 0
    front = area < 0.0  # screen y points down: CCW in NDC, the front, has negative area here
    if (cull == CULL_BACK and not front) or (cull == CULL_FRONT and front):
        return CULLED, 0, 0
    top = max(0, first_row(ymin))
    bottom = min(H, first_row(ymax))
    if top >= bottom or math.ceil(snap(xmin) - 0.5) >= W or math.ceil(snap(xmax) - 0.5) <= 0:
        return EMPTY, 0, 0  # no pixel centre inside the image
    return DRAWN, top, bottom


@part(_nrt=False)
def _classify(f, area, ymin, ymax, xmin, xmax, cull, W, H, status, r0, r1):
    """_rows into face f's rows [r0, r1); its status only when it covers no row (a drawn face keeps
    the status its caller gave it, DRAWN or CLIPPED)."""
    st, top, bottom = _rows(area, ymin, ymax, xmin, xmax, cull, W, H)
    if st != DRAWN:
        status[f] = st
    r0[f], r1[f] = top, bottom


@part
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


@part(_nrt=False)
def _clip_xyzw(X, M, v):
    """Vertex v in clip space: row v of X itself when M is empty (X holds clip coordinates), else
    M @ (X[v], 1) for world positions X and M = clip_from_world, the same sums as vertex.to_clip."""
    if M.shape[0] == 0:
        return X[v, 0], X[v, 1], X[v, 2], X[v, 3]
    x, y, z = X[v, 0], X[v, 1], X[v, 2]
    return (M[0, 0] * x + M[0, 1] * y + M[0, 2] * z + M[0, 3], M[1, 0] * x + M[1, 1] * y + M[1, 2] * z + M[1, 3],
            M[2, 0] * x + M[2, 1] * y + M[2, 2] * z + M[2, 3], M[3, 0] * x + M[3, 1] * y + M[3, 2] * z + M[3, 3])


@jit(nogil=True, _nrt=False)
def project_vertices(w, workers, X, M, attr, perspective, W, H, codes, sx, sy, sz, sq, sa):
    """Chunk w of the vertices (X: clip coordinates, or world positions that M maps to them,
    _clip_xyzw): outcode and screen image, as _outcode and _project give them (NaN behind the near
    plane, where only clipped copies of a vertex are ever drawn)."""
    nv = X.shape[0]
    K = attr.shape[1]
    for v in range(w * nv // workers, (w + 1) * nv // workers):
        x, y, z, cw = _clip_xyzw(X, M, v)
        g = GUARD * cw
        code = 0
        if not ((cw >= abs(z)) & (g >= abs(x)) & (g >= abs(y)) & (g < np.inf)):
            for plane in range(6):  # (the test above: the same answer, 0, for finite values, in fewer steps)
                if not _distance(plane, x, y, z, cw) >= 0.0:  # NaN is outside
                    code |= 1 << plane
        codes[v] = code
        if code & 1:
            sx[v] = sy[v] = sz[v] = sq[v] = np.nan
            for k in range(K):
                sa[v, k] = np.nan
            continue
        q = 1.0 / cw
        sx[v] = (x * q + 1.0) * 0.5 * W
        sy[v] = (1.0 - y * q) * 0.5 * H
        sz[v] = z * q * 0.5 + 0.5
        if not perspective:
            q = 1.0
        sq[v] = q
        for k in range(K):
            sa[v, k] = attr[v, k] * q


@jit(nogil=True, _nrt=False)
def setup_faces(w, workers, faces, codes, sx, sy, cull, W, H, shift, status, r0, r1, clip_of, bands, counts):
    """Chunk w of the faces, one pass: each OUTSIDE (all vertices beyond one plane), CLIPPED (some
    vertex beyond a plane: left to clip_polygons) or a whole triangle classified with its rows
    [r0, r1) (_rows; the sums of _finish in its order, so the same bits), clip_of = -1, and the
    chunk's counts:
    bands[w, b] the faces whose rows meet band b (rows [b << shift, (b + 1) << shift)),
    counts[w, s] the faces of status s."""
    nf = faces.shape[0]
    n_drawn = n_outside = n_clipped = n_culled = n_degenerate = n_empty = 0
    for f in range(w * nf // workers, (w + 1) * nf // workers):
        i, j, k = faces[f, 0], faces[f, 1], faces[f, 2]
        a, b, c = codes[i], codes[j], codes[k]
        clip_of[f] = -1
        top = bottom = 0
        if a & b & c:
            status[f] = OUTSIDE
            n_outside += 1
        elif a | b | c:
            status[f] = CLIPPED
            n_clipped += 1
        else:
            area = 0.0  # _finish's sums in its order
            area += sx[i] * sy[j] - sx[j] * sy[i]
            area += sx[j] * sy[k] - sx[k] * sy[j]
            area += sx[k] * sy[i] - sx[i] * sy[k]
            st, top, bottom = _rows(area, min(sy[i], sy[j], sy[k]), max(sy[i], sy[j], sy[k]),
                                    min(sx[i], sx[j], sx[k]), max(sx[i], sx[j], sx[k]), cull, W, H)
            status[f] = st
            if st == DRAWN:
                n_drawn += 1
                for band in range(top >> shift, ((bottom - 1) >> shift) + 1):
                    bands[w, band] += 1
            elif st == EMPTY:
                n_empty += 1
            elif st == CULLED:
                n_culled += 1
            else:
                n_degenerate += 1
        r0[f], r1[f] = top, bottom
    counts[w, DRAWN], counts[w, OUTSIDE], counts[w, CLIPPED] = n_drawn, n_outside, n_clipped
    counts[w, CULLED], counts[w, DEGENERATE], counts[w, EMPTY] = n_culled, n_degenerate, n_empty


@jit(nogil=True, _nrt=False)
def fill_bands(w, workers, r0, r1, shift, start, items):
    """Binning: chunk w's faces, in index order, into each band's list from start[w, b] (which this
    advances; the chunks of setup_faces, so its bands[w] counted them). The next slot of the band
    of the last face stays in a register: consecutive faces mostly share their first band."""
    nf = r0.shape[0]
    cb, ptr = -1, 0
    for f in range(w * nf // workers, (w + 1) * nf // workers):
        if r1[f] > r0[f]:
            b, e = r0[f] >> shift, (r1[f] - 1) >> shift
            if b != cb:
                if cb >= 0:
                    start[w, cb] = ptr
                cb, ptr = b, start[w, b]
            items[ptr] = f
            ptr += 1
            for band in range(b + 1, e + 1):  # the face's other bands (never cb)
                items[start[w, band]] = f
                start[w, band] += 1
    if cb >= 0:
        start[w, cb] = ptr


@jit
def clip_polygons(clipped, X, M, faces, attr, codes, perspective, cull, W, H, shift, sx, sy, sz, sq, sa,
                  status, r0, r1, clip_of, poly_off, poly_idx, bands, counts):
    """Clip the faces listed in `clipped` (in face order) into polygons whose new screen vertices
    follow the mesh's in sx.. (room for MAXV each); polygon p of a face f (clip_of[f] = p) has the
    vertex ids poly_idx[poly_off[p]:poly_off[p + 1]]. Moves each face from CLIPPED to its final
    status in counts and adds its bands, both in the row of the setup_faces chunk holding it.
    Returns (vertices used, polygons)."""
    K = attr.shape[1]
    nf, workers = faces.shape[0], bands.shape[0]
    buf = np.empty((MAXV + 1, 4 + K))
    tmp = np.empty((MAXV + 1, 4 + K))
    nextv = X.shape[0]
    npoly = 0
    poly_off[0] = 0
    w = 0
    for f in clipped:
        while (w + 1) * nf // workers <= f:  # the chunk of face f (clipped is in face order)
            w += 1
        for k in range(3):
            v = faces[f, k]
            buf[k, 0], buf[k, 1], buf[k, 2], buf[k, 3] = _clip_xyzw(X, M, v)
            buf[k, 4:] = attr[v]
        planes = codes[faces[f, 0]] | codes[faces[f, 1]] | codes[faces[f, 2]]
        n, out = _clip(buf, 3, tmp, planes, perspective)
        counts[w, CLIPPED] -= 1
        if n < 3:
            status[f] = OUTSIDE
            counts[w, OUTSIDE] += 1
            continue
        start = poly_off[npoly]
        for k in range(n):
            _project(out[k, :4], out[k, 4:], perspective, W, H, nextv, sx, sy, sz, sq, sa)
            poly_idx[start + k] = nextv
            nextv += 1
        _finish(f, n, poly_idx[start:start + n], sx, sy, cull, W, H, status, r0, r1)
        counts[w, status[f]] += 1
        if r1[f] > r0[f]:
            clip_of[f] = npoly
            npoly += 1
            poly_off[npoly] = start + n
            for b in range(r0[f] >> shift, ((r1[f] - 1) >> shift) + 1):
                bands[w, b] += 1
    return nextv, npoly
