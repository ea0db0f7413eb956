"""GLU's quadrics (gluSphere, gluCylinder, gluDisk, gluPartialDisk) as the glBegin/glEnd batches
that SGI's GLU, as Mesa ships it (libGLU 9.0, src/libutil/quad.c), issues for draw style GLU_FILL.

Same primitives (GL_TRIANGLE_FAN caps and GL_QUAD_STRIP bands), same number of batches, same
vertex order, and the same arithmetic: quad.c keeps its sine/cosine tables and vertices in
GLfloat, takes sin/cos in double of a float angle, and mixes double arguments (the radii,
the height) into some products; every rounding step is reproduced here with np.float32, so the
vertices and normals are the float32 values libGLU passes to glVertex3f / glNormal3f.

Normals: each vertex carries the CURRENT normal when it was given. With GLU_FLAT a sphere gives
its first vertices no normal of its own (quad.c sets the facet normal before the vertex that
completes a facet, i.e. the provoking vertex of GL_FLAT shading), so they inherit the normal
current before the call: pass it as `current` (GL's initial normal is (0, 0, 1)). GLU_NONE:
`normals` is None and the current normal is left alone. After a call the current normal is the
last row of the last batch's normals.

Checked (tests/test_gl_shapes.py): bit for bit against the installed libGLU 9.0.2 (a small C
program whose glBegin/glNormal3f/glVertex3f log the calls libGLU makes) for every normals x
orientation mode, texture on and off, several sizes; bit for bit against the triangles Mesa 22.3
itself receives (GL feedback mode on an EGL context, through `triangles`); by hand: counts,
unit normals, poles and seams, GLU_INSIDE's reversed winding. One known difference: a smooth
sphere with stacks > slices, where quad.c reads a never-written table entry for the -Z pole
vertex's normal (garbage times sin(pi) ~ 1e-7 in x and y; 0 here).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from shade.gl.names import GL, GLU

__all__ = ["Batch", "sphere", "cylinder", "disk", "partial_disk"]

GL_TRIANGLES = GL["GL_TRIANGLES"]
GL_TRIANGLE_STRIP = GL["GL_TRIANGLE_STRIP"]
GL_TRIANGLE_FAN = GL["GL_TRIANGLE_FAN"]
GL_QUADS = GL["GL_QUADS"]
GL_QUAD_STRIP = GL["GL_QUAD_STRIP"]
GL_POLYGON = GL["GL_POLYGON"]
GLU_SMOOTH = GLU["GLU_SMOOTH"]
GLU_FLAT = GLU["GLU_FLAT"]
GLU_NONE = GLU["GLU_NONE"]
GLU_OUTSIDE = GLU["GLU_OUTSIDE"]
GLU_INSIDE = GLU["GLU_INSIDE"]

_CACHE_SIZE = 240  # quad.c's table size: slices (and a sphere's stacks) are clamped to 239
_PI = math.pi      # quad.c's PI, 3.14159265358979323846, is this double
_f = np.float32


class Batch(NamedTuple):
    """One glBegin/glEnd (or one glDrawElements) of a shape."""

    mode: int                        # GL_TRIANGLES, GL_TRIANGLE_STRIP, ..., GL_POLYGON
    vertices: np.ndarray             # (n, 3) float64, the glVertex calls in call order
    normals: np.ndarray | None       # (n, 3) float64, the current normal at each vertex


def _sin(angle) -> np.float32:
    """SIN(angle) stored to a GLfloat: libm's double sine of a float angle."""
    return _f(math.sin(float(angle)))


def _cos(angle) -> np.float32:
    return _f(math.cos(float(angle)))


def _check_normals(normals, orientation):
    if normals not in (GLU_SMOOTH, GLU_FLAT, GLU_NONE):
        raise ValueError(f"normals must be GLU_SMOOTH, GLU_FLAT or GLU_NONE, not {normals!r}")
    if orientation not in (GLU_OUTSIDE, GLU_INSIDE):
        raise ValueError(f"orientation must be GLU_OUTSIDE or GLU_INSIDE, not {orientation!r}")


class _Calls:
    """Collects batches whose normal rows are NaN where a vertex sets no normal of its own,
    then resolves those rows to the normal current at that vertex (GL's state machine)."""

    def __init__(self, with_normals: bool, current):
        self.with_normals = with_normals
        self.current = np.asarray(current, dtype=np.float32).reshape(3)
        self.parts: list[tuple[int, np.ndarray, np.ndarray]] = []

    def add(self, mode: int, vertices: np.ndarray, normals: np.ndarray | None = None):
        vertices = np.asarray(vertices, dtype=np.float32).reshape(-1, 3)
        if normals is None:
            normals = np.full(vertices.shape, np.nan, dtype=np.float32)
        self.parts.append((mode, vertices, np.asarray(normals, dtype=np.float32).reshape(-1, 3)))

    def batches(self) -> list[Batch]:
        if not self.parts:
            return []
        if not self.with_normals:
            return [Batch(m, v.astype(np.float64), None) for m, v, _ in self.parts]
        rows = np.concatenate([self.current[None]] + [n for _, _, n in self.parts])
        given = ~np.isnan(rows[:, 0])
        last = np.maximum.accumulate(np.where(given, np.arange(len(rows)), 0))
        rows = rows[last][1:]
        out, k = [], 0
        for m, v, _ in self.parts:
            out.append(Batch(m, v.astype(np.float64), rows[k:k + len(v)].astype(np.float64)))
            k += len(v)
        return out


def _interleave(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rows a0, b0, a1, b1, ... (a quad strip's vertex pairs)."""
    out = np.empty((2 * len(a),) + a.shape[1:], dtype=a.dtype)
    out[0::2] = a
    out[1::2] = b
    return out


def _ring(r, sin, cos, z) -> np.ndarray:
    """glVertex3f(r * sin[i], r * cos[i], z) for every i, products in float32."""
    r = _f(r)
    return np.stack([r * sin, r * cos, np.full(len(sin), _f(z), dtype=np.float32)], axis=1)


def _nan(n: int) -> np.ndarray:
    return np.full((n, 3), np.nan, dtype=np.float32)


def sphere(radius, slices, stacks, normals=GLU_SMOOTH, orientation=GLU_OUTSIDE, *,
           current=(0.0, 0.0, 1.0), texture=False) -> list[Batch]:
    """gluSphere(quadric, radius, slices, stacks), draw style GLU_FILL.

    Without texture coordinates (GLU's default): a GL_TRIANGLE_FAN around the +Z pole, one
    around the -Z pole, then stacks-2 GL_QUAD_STRIPs from the +Z end down. `texture=True`
    (gluQuadricTexture on) draws stacks GL_QUAD_STRIPs and no fans, as quad.c does; the
    texture coordinates themselves are not returned. Slices and stacks are clamped to 239;
    slices < 2, stacks < 1 or radius < 0 draw nothing (GLU_INVALID_VALUE).
    """
    _check_normals(normals, orientation)
    slices, stacks = int(slices), int(stacks)
    slices = min(slices, _CACHE_SIZE - 1)
    stacks = min(stacks, _CACHE_SIZE - 1)
    if slices < 2 or stacks < 1 or radius < 0.0:
        return []
    smooth, flat = normals == GLU_SMOOTH, normals == GLU_FLAT
    out = orientation == GLU_OUTSIDE
    sgn = 1.0 if out else -1.0

    # Cache 1: positions; cache 2: normals at the vertices; cache 3: facet normals.
    a1 = [_f(2 * _PI * i / slices) for i in range(slices)]
    sin1a = np.array([_sin(a) for a in a1] + [_f(0)], dtype=np.float32)
    cos1a = np.array([_cos(a) for a in a1] + [_f(0)], dtype=np.float32)
    sin1a[slices], cos1a[slices] = sin1a[0], cos1a[0]
    sin2a, cos2a = sin1a, cos1a
    b1 = [_f(_PI * j / stacks) for j in range(stacks + 1)]
    sin2b = np.array([_f(sgn * math.sin(float(b))) for b in b1], dtype=np.float32)
    cos2b = np.array([_f(sgn * math.cos(float(b))) for b in b1], dtype=np.float32)
    sin1b = np.array([_f(radius * math.sin(float(b))) for b in b1], dtype=np.float32)
    cos1b = np.array([_f(radius * math.cos(float(b))) for b in b1], dtype=np.float32)
    sin1b[0] = sin1b[stacks] = 0  # "make sure it comes to a point"
    if flat:
        a3 = [_f(2 * _PI * (i - 0.5) / slices) for i in range(slices)]
        sin3a = np.array([_sin(a) for a in a3] + [_sin(a3[0])], dtype=np.float32)
        cos3a = np.array([_cos(a) for a in a3] + [_cos(a3[0])], dtype=np.float32)
        b3 = [_f(_PI * (j - 0.5) / stacks) for j in range(stacks + 1)]
        sin3b = np.array([_f(sgn * math.sin(float(b))) for b in b3], dtype=np.float32)
        cos3b = np.array([_f(sgn * math.cos(float(b))) for b in b3], dtype=np.float32)

    def cone_normals(sa, ca, s, c):
        """glNormal3f(sa[i] * s, ca[i] * s, c) for every i."""
        s = _f(s)
        return np.stack([sa * s, ca * s, np.full(len(sa), _f(c), dtype=np.float32)], axis=1)

    calls = _Calls(normals != GLU_NONE, current)
    fwd = np.arange(slices + 1)
    rev = fwd[::-1]
    if not texture:
        start, finish = 1, stacks - 1
        # Low end first (the +Z pole, j == 0).
        ring = _ring(sin1b[1], sin1a, cos1a, cos1b[1])
        order = rev if out else fwd
        nrm = _nan(slices + 2)
        if smooth:
            nrm[0] = (sin2a[0] * sin2b[0], cos2a[0] * sin2b[0], cos2b[0])
            nrm[1:] = cone_normals(sin2a, cos2a, sin2b[1], cos2b[1])[order]
        elif flat:
            facet = cone_normals(sin3a, cos3a, sin3b[1], cos3b[1])
            if out:  # i = slices..0, facet i+1, none at i == slices
                nrm[2:] = facet[rev[1:] + 1]
            else:
                nrm[1:] = facet[fwd]
        calls.add(GL_TRIANGLE_FAN, np.vstack([[0.0, 0.0, _f(radius)], ring[order]]), nrm)
        # High end next (the -Z pole, j == stacks - 1).
        ring = _ring(sin1b[stacks - 1], sin1a, cos1a, cos1b[stacks - 1])
        order = fwd if out else rev
        nrm = _nan(slices + 2)
        if smooth:
            # quad.c indexes the slice table with `stacks` here; past `slices` that entry is
            # never written (stack garbage in C, 0 here); it is scaled by sin(pi) ~ -8.7e-8.
            sa = sin2a[stacks] if stacks <= slices else _f(0)
            ca = cos2a[stacks] if stacks <= slices else _f(0)
            nrm[0] = (sa * sin2b[stacks], ca * sin2b[stacks], cos2b[stacks])
            nrm[1:] = cone_normals(sin2a, cos2a, sin2b[stacks - 1], cos2b[stacks - 1])[order]
        elif flat:
            facet = cone_normals(sin3a, cos3a, sin3b[stacks], cos3b[stacks])
            if out:
                nrm[1:] = facet[fwd]
            else:
                nrm[2:] = facet[rev[1:] + 1]
        calls.add(GL_TRIANGLE_FAN, np.vstack([[0.0, 0.0, _f(-radius)], ring[order]]), nrm)
    else:
        start, finish = 0, stacks
    for j in range(start, finish):
        low = _ring(sin1b[j], sin1a, cos1a, cos1b[j])
        high = _ring(sin1b[j + 1], sin1a, cos1a, cos1b[j + 1])
        first, second = (high, low) if out else (low, high)
        nrm1 = nrm2 = _nan(slices + 1)
        if smooth:
            j3, j4 = (j + 1, j) if out else (j, j + 1)
            nrm1 = cone_normals(sin2a, cos2a, sin2b[j3], cos2b[j3])
            nrm2 = cone_normals(sin2a, cos2a, sin2b[j4], cos2b[j4])
        elif flat:
            nrm2 = cone_normals(sin3a, cos3a, sin3b[j + 1], cos3b[j + 1])
        calls.add(GL_QUAD_STRIP, _interleave(first, second), _interleave(nrm1, nrm2))
    return calls.batches()


def cylinder(base, top, height, slices, stacks, normals=GLU_SMOOTH, orientation=GLU_OUTSIDE, *,
             current=(0.0, 0.0, 1.0)) -> list[Batch]:
    """gluCylinder(quadric, base, top, height, slices, stacks), draw style GLU_FILL.

    Along +Z from z = 0 (radius `base`) to z = height (radius `top`), no caps: `stacks`
    GL_QUAD_STRIPs of slices + 1 vertex pairs each, the first ring at angle 0 on +Y
    (x = r sin(a), y = r cos(a)). Each pair shares one normal (GLU_FLAT: the facet's, at the
    half-slice angle before the pair). GLU_INSIDE negates the normals' x and y but, as quad.c
    does, not their z, (base - top) / slant length. Slices are clamped to 239; slices < 2,
    stacks < 1, a negative size or base == top with height 0 draw nothing (GLU_INVALID_VALUE).
    """
    _check_normals(normals, orientation)
    slices, stacks = min(int(slices), _CACHE_SIZE - 1), int(stacks)
    if slices < 2 or stacks < 1 or base < 0.0 or top < 0.0 or height < 0.0:
        return []
    smooth, flat = normals == GLU_SMOOTH, normals == GLU_FLAT
    out = orientation == GLU_OUTSIDE
    sgn = 1.0 if out else -1.0
    delta = _f(base - top)
    length = _f(math.sqrt(float(delta * delta) + height * height))
    if length == 0.0:
        return []
    z_normal = _f(delta / length)
    ratio = _f(height / float(length))

    angles = [_f(2 * _PI * i / slices) for i in range(slices)]
    sin = np.array([_sin(a) for a in angles] + [_sin(angles[0])], dtype=np.float32)
    cos = np.array([_cos(a) for a in angles] + [_cos(angles[0])], dtype=np.float32)
    nrm = None
    if smooth or flat:
        if flat:
            angles = [_f(2 * _PI * (i - 0.5) / slices) for i in range(slices)]
        ns = [_f(sgn * float(ratio) * math.sin(float(a))) for a in angles]
        nc = [_f(sgn * float(ratio) * math.cos(float(a))) for a in angles]
        nrm = np.stack([np.array(ns + ns[:1], dtype=np.float32),
                        np.array(nc + nc[:1], dtype=np.float32),
                        np.full(slices + 1, z_normal, dtype=np.float32)], axis=1)
        nrm = np.repeat(nrm, 2, axis=0)

    calls = _Calls(normals != GLU_NONE, current)
    for j in range(stacks):
        z_low, z_high = _f(j * height / stacks), _f((j + 1) * height / stacks)
        r_low = _f(base - float(delta * (_f(j) / _f(stacks))))
        r_high = _f(base - float(delta * (_f(j + 1) / _f(stacks))))
        low, high = _ring(r_low, sin, cos, z_low), _ring(r_high, sin, cos, z_high)
        verts = _interleave(low, high) if out else _interleave(high, low)
        calls.add(GL_QUAD_STRIP, verts, nrm)
    return calls.batches()


def partial_disk(inner, outer, slices, loops, start, sweep, normals=GLU_SMOOTH,
                 orientation=GLU_OUTSIDE, *, current=(0.0, 0.0, 1.0)) -> list[Batch]:
    """gluPartialDisk(quadric, inner, outer, slices, loops, start, sweep), draw style GLU_FILL.

    In the z = 0 plane; angles in degrees clockwise from +Y (x = r sin(a), y = r cos(a)). With
    inner == 0 a GL_TRIANGLE_FAN (centre first) fills the innermost loop and loops - 1
    GL_QUAD_STRIPs the rest, from the outer rim inward; otherwise `loops` GL_QUAD_STRIPs. One
    normal, (0, 0, +-1), set before the first vertex. A sweep beyond +-360 becomes 360 (GLU's
    clamp, also for < -360); a negative sweep starts at start + sweep. Slices are clamped to
    239; slices < 2, loops < 1, outer <= 0, inner < 0 or inner > outer draw nothing.
    """
    _check_normals(normals, orientation)
    slices, loops = min(int(slices), _CACHE_SIZE - 1), int(loops)
    if slices < 2 or loops < 1 or outer <= 0.0 or inner < 0.0 or inner > outer:
        return []
    start, sweep = float(start), float(sweep)
    if sweep < -360.0:
        sweep = 360.0
    if sweep > 360.0:
        sweep = 360.0
    if sweep < 0:
        start += sweep
        sweep = -sweep
    out = orientation == GLU_OUTSIDE
    delta = _f(outer - inner)
    offset = _f(start / 180.0 * _PI)
    angles = [_f(float(offset) + ((_PI * sweep) / 180.0) * i / slices) for i in range(slices + 1)]
    sin = np.array([_sin(a) for a in angles], dtype=np.float32)
    cos = np.array([_cos(a) for a in angles], dtype=np.float32)
    if sweep == 360.0:
        sin[slices], cos[slices] = sin[0], cos[0]

    def radius(j):
        return _f(outer - float(delta * (_f(j) / _f(loops))))

    calls = _Calls(normals != GLU_NONE, current)
    first = np.array([0.0, 0.0, 1.0 if out else -1.0], dtype=np.float32)
    fwd = np.arange(slices + 1)
    if inner == 0.0:
        finish = loops - 1
        ring = _ring(radius(loops - 1), sin, cos, 0.0)[fwd[::-1] if out else fwd]
        calls.add(GL_TRIANGLE_FAN, np.vstack([np.zeros((1, 3), np.float32), ring]))
    else:
        finish = loops
    for j in range(finish):
        low, high = _ring(radius(j), sin, cos, 0.0), _ring(radius(j + 1), sin, cos, 0.0)
        calls.add(GL_QUAD_STRIP, _interleave(low, high) if out else _interleave(high, low))
    if normals != GLU_NONE:
        calls.parts[0][2][0] = first
    return calls.batches()


def disk(inner, outer, slices, loops, normals=GLU_SMOOTH, orientation=GLU_OUTSIDE, *,
         current=(0.0, 0.0, 1.0)) -> list[Batch]:
    """gluDisk(quadric, inner, outer, slices, loops): gluPartialDisk from 0 through 360 degrees."""
    return partial_disk(inner, outer, slices, loops, 0.0, 360.0, normals, orientation,
                        current=current)
