"""Primitive assembly: a glBegin/glEnd's vertices (or a glDrawArrays' or glDrawElements') as
triangles, each with its provoking vertex, in OpenGL's order.

    GL_TRIANGLES       (3i, 3i+1, 3i+2)                        provoking 3i+2
    GL_TRIANGLE_STRIP  (i, i+1, i+2), odd i (i+1, i, i+2)      provoking i+2
    GL_TRIANGLE_FAN    (0, i+1, i+2)                           provoking i+2
    GL_QUADS           (4i, 4i+1, 4i+2), (4i, 4i+2, 4i+3)      provoking 4i+3
    GL_QUAD_STRIP      (2i, 2i+1, 2i+3), (2i, 2i+3, 2i+2)      provoking 2i+3
    GL_POLYGON         (0, i+1, i+2)                           provoking 0

(0-based; the GL specification's table counts from 1.) Odd strip triangles swap their first two
vertices so that every triangle of a strip faces the way the first does. Quads, quad strips and
polygons are split along the diagonals Mesa's llvmpipe uses (measured: a quad's centre takes the
mean of its first and third vertices' colours), so that smooth shading interpolates across the
same triangles. A primitive's leftover vertices (a quad's fourth missing ...) draw nothing, as GL.
"""
from __future__ import annotations

import numpy as np

from .names import GL

POINTS, LINES, LINE_LOOP, LINE_STRIP = GL["GL_POINTS"], GL["GL_LINES"], GL["GL_LINE_LOOP"], GL["GL_LINE_STRIP"]
TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = GL["GL_TRIANGLES"], GL["GL_TRIANGLE_STRIP"], GL["GL_TRIANGLE_FAN"]
QUADS, QUAD_STRIP, POLYGON = GL["GL_QUADS"], GL["GL_QUAD_STRIP"], GL["GL_POLYGON"]
SURFACES = (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN, QUADS, QUAD_STRIP, POLYGON)
"""The primitives shade draws; points and lines (GL_POINTS ... GL_LINE_STRIP) it skips."""
PRIMITIVES = (POINTS, LINES, LINE_LOOP, LINE_STRIP) + SURFACES


def triangles(mode: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The triangles (k, 3) of a primitive `mode` of n vertices, as indices into them, and each
    triangle's provoking vertex (k,), in drawing order."""
    if mode == TRIANGLES:
        k = n // 3
        tri = np.arange(3 * k, dtype=np.int64).reshape(k, 3)
        return tri, tri[:, 2].copy()
    if mode == TRIANGLE_STRIP:
        i = np.arange(max(n - 2, 0), dtype=np.int64)
        odd = i & 1
        tri = np.stack([i + odd, i + 1 - odd, i + 2], axis=1)
        return tri, i + 2
    if mode in (TRIANGLE_FAN, POLYGON):
        i = np.arange(max(n - 2, 0), dtype=np.int64)
        tri = np.stack([np.zeros_like(i), i + 1, i + 2], axis=1)
        return tri, (i + 2 if mode == TRIANGLE_FAN else np.zeros_like(i))
    if mode == QUADS:
        q = 4 * np.arange(n // 4, dtype=np.int64)
        tri = np.stack([np.stack([q, q + 1, q + 2], axis=1), np.stack([q, q + 2, q + 3], axis=1)], axis=1)
        return tri.reshape(-1, 3), np.repeat(q + 3, 2)
    if mode == QUAD_STRIP:
        q = 2 * np.arange(max(n // 2 - 1, 0), dtype=np.int64)
        tri = np.stack([np.stack([q, q + 1, q + 3], axis=1), np.stack([q, q + 3, q + 2], axis=1)], axis=1)
        return tri.reshape(-1, 3), np.repeat(q + 3, 2)
    return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)  # points and lines: no surface
