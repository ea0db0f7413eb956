"""shade.gl.quadrics (GLU's quadrics) and shade.gl.solids (freeglut's solids).

Three kinds of check:
- by hand, needing nothing: counts of batches and vertices, primitive types, poles and seams,
  unit and outward normals, GLU_INSIDE's flipped normals and winding, bounding boxes;
- bit for bit against the installed libraries: a small C program (compiled here with gcc)
  links libGLU / libglut and defines glBegin, glEnd, glNormal3f, glVertex3f, glDrawElements,
  glDrawArrays, ... itself, so it logs every call the library makes (freeglut needs an X
  display: a private Xvfb is started when Debian's xvfb is installed);
- through Mesa's GL itself: GL feedback mode on an EGL (GLU) or Xvfb/GLX (GLUT) context, an
  FBO and a pass-through shader, so the triangles Mesa hands its rasteriser come back with
  their exact object coordinates and normals (and in Mesa's split of quads and strips).
The last two skip cleanly when gcc, the libraries, PyOpenGL, EGL or Xvfb are missing.
"""

from __future__ import annotations

import json
import math
import os
import re
import select
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from shade.gl import quadrics as Q
from shade.gl import solids as S
from shade.gl.names import GL, GLU

SMOOTH, FLAT, NONE = GLU["GLU_SMOOTH"], GLU["GLU_FLAT"], GLU["GLU_NONE"]
OUTSIDE, INSIDE = GLU["GLU_OUTSIDE"], GLU["GLU_INSIDE"]
TRIANGLES, STRIP, FAN = GL["GL_TRIANGLES"], GL["GL_TRIANGLE_STRIP"], GL["GL_TRIANGLE_FAN"]
QUADS, QUAD_STRIP, POLYGON = GL["GL_QUADS"], GL["GL_QUAD_STRIP"], GL["GL_POLYGON"]
PRE = (0.25, -0.5, 0.75)  # a current normal set before the call (exactly representable)



def feedback_triangles(batch) -> np.ndarray:
    """The vertex indices (t, 3) of a batch's triangles in the order and winding Mesa 22.3's GL
    feedback mode returns them (observed below). Feedback is not the rasteriser: llvmpipe's pixels
    split a quad along v0-v2 (shade/gl/assemble.py, tests/test_gl.py), feedback along v1-v3.

    In every row the LAST index is the primitive's provoking vertex, whose colour GL_FLAT
    shading uses: triangle strips alternate (k, k+1, k+2) and (k+1, k, k+2); fans are
    (0, k, k+1); a quad (4k .. 4k+3) is (4k, 4k+1, 4k+3), (4k+1, 4k+2, 4k+3); a quad-strip
    quad is (2k+2, 2k, 2k+3), (2k, 2k+1, 2k+3); a polygon, whose provoking vertex is its
    first, is (k, k+1, 0).
    """
    n = len(batch.vertices)
    m = batch.mode
    if m == TRIANGLES:
        return np.arange(n - n % 3).reshape(-1, 3)
    if m == STRIP:
        k = np.arange(max(n - 2, 0))
        even = (k % 2) == 0
        return np.stack([np.where(even, k, k + 1), np.where(even, k + 1, k), k + 2], axis=1)
    if m == FAN:
        k = np.arange(1, max(n - 1, 1))
        return np.stack([np.zeros_like(k), k, k + 1], axis=1)
    if m == POLYGON:
        k = np.arange(1, max(n - 1, 1))
        return np.stack([k, k + 1, np.zeros_like(k)], axis=1)
    if m == QUADS:
        q = np.arange(n // 4) * 4
        return np.stack([np.stack([q, q + 1, q + 3], 1), np.stack([q + 1, q + 2, q + 3], 1)],
                        axis=1).reshape(-1, 3)
    if m == QUAD_STRIP:
        q = np.arange(max(n // 2 - 1, 0)) * 2
        return np.stack([np.stack([q + 2, q, q + 3], 1), np.stack([q, q + 1, q + 3], 1)],
                        axis=1).reshape(-1, 3)
    raise ValueError(f"not a polygon primitive: {m}")


def tris(batches):
    """Triangles (t, 3, 3) and their normals (t, 3, 3), as Mesa splits the batches."""
    v, n = [], []
    for b in batches:
        t = feedback_triangles(b)
        v.append(b.vertices[t])
        if b.normals is not None:
            n.append(b.normals[t])
    return np.concatenate(v), (np.concatenate(n) if n else None)


def face_normals(v):
    return np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])


def unit_rows(a):
    return np.abs(np.linalg.norm(a, axis=-1) - 1)


# -- GLU by hand --------------------------------------------------------------------------


def test_sphere_batches_and_counts():
    b = Q.sphere(1.0, 16, 8)
    assert [x.mode for x in b] == [FAN, FAN] + [QUAD_STRIP] * 6
    assert [len(x.vertices) for x in b] == [18, 18] + [34] * 6
    for x in b:
        assert x.vertices.dtype == np.float64 and x.normals.shape == x.vertices.shape
    # The fans start at the poles, +Z first; every ring closes on its first vertex exactly.
    assert b[0].vertices[0].tolist() == [0, 0, 1] and b[1].vertices[0].tolist() == [0, 0, -1]
    assert np.array_equal(b[0].vertices[1], b[0].vertices[-1])
    for x in b[2:]:
        assert np.array_equal(x.vertices[:2], x.vertices[-2:])
    # GLU's seam: slice 0 is on +Y (x = r sin 0, y = r cos 0), the top ring runs backwards.
    assert b[0].vertices[-1][0] == 0 and b[0].vertices[-1][1] > 0
    assert b[0].vertices[2][0] < 0 and b[0].vertices[-2][0] > 0
    # texture on: no fans, `stacks` quad strips
    bt = Q.sphere(1.0, 16, 8, texture=True)
    assert [x.mode for x in bt] == [QUAD_STRIP] * 8
    assert len(Q.sphere(1.0, 1, 8)) == 0 and len(Q.sphere(-1.0, 8, 8)) == 0
    assert len(Q.sphere(1.0, 500, 4)[0].vertices) == 241  # slices clamped to 239


def test_sphere_smooth_normals_are_unit_radial_and_outward():
    for radius in (1.0, 2.5):
        v, n = tris(Q.sphere(radius, 24, 12))
        assert unit_rows(n).max() < 1e-6
        # The vertex normal is the vertex direction (float32 rounding apart).
        assert np.abs(n - v / radius).max() < 1e-6
        # Mesa's winding is counter-clockwise seen from outside.
        fn = face_normals(v)
        area = np.linalg.norm(fn, axis=1)
        assert (area > 0).all()
        assert (np.einsum("ij,ij->i", fn, v.mean(axis=1)) > 0).all()


def test_inside_flips_normals_and_winding():
    # quad.c negates a cylinder's radial normal for GLU_INSIDE but keeps its z component.
    for make, flip in ((lambda o: Q.sphere(1.0, 12, 6, SMOOTH, o), [-1, -1, -1]),
                       (lambda o: Q.cylinder(1.0, 0.5, 2.0, 10, 2, SMOOTH, o), [-1, -1, 1]),
                       (lambda o: Q.disk(0.0, 1.0, 10, 3, SMOOTH, o), [-1, -1, -1]),
                       (lambda o: Q.partial_disk(0.3, 1.0, 10, 2, 15.0, 120.0, SMOOTH, o), [-1, -1, -1])):
        vo, no = tris(make(OUTSIDE))
        vi, ni = tris(make(INSIDE))
        assert len(vo) == len(vi)
        # Same surface, the other way round: each vertex's normal flipped ...
        key = lambda v, n: sorted(set(map(tuple, np.round(np.concatenate([v, n], 1), 6) + 0.0)))
        assert key(vi.reshape(-1, 3), ni.reshape(-1, 3) * flip) == key(vo.reshape(-1, 3), no.reshape(-1, 3))
        # ... and each triangle wound to face its normals: OUTSIDE away from the axis (or up),
        # INSIDE towards it (or down).
        for v, n, sign in ((vo, no, 1), (vi, ni, -1)):
            fn = face_normals(v)
            ok = np.linalg.norm(fn, axis=1) > 1e-9
            assert (np.einsum("ij,ij->i", fn, n.mean(axis=1))[ok] > 0).all()
            away = v.mean(axis=1) * [1, 1, 0] + [0, 0, 1e-3]
            assert (sign * np.einsum("ij,ij->i", fn, away)[ok] > 0).all()


def test_flat_sphere_facet_normals_sit_on_provoking_vertices():
    slices, stacks = 10, 5
    b = Q.sphere(1.0, slices, stacks, FLAT, current=PRE)
    # quad.c gives the first vertices of the +Z fan no normal: they carry the previous one.
    assert b[0].normals[0].tolist() == list(PRE) and b[0].normals[1].tolist() == list(PRE)
    v, n = tris(b)
    prov = n[:, 2]
    assert unit_rows(prov).max() < 1e-6
    # The provoking normal is the facet's centre direction: (i - 1/2, j - 1/2) in angle.
    centre = v.mean(axis=1)
    centre /= np.linalg.norm(centre, axis=1, keepdims=True)
    cos = np.einsum("ij,ij->i", prov, centre)
    assert cos.min() > math.cos(math.pi / slices)
    # Both triangles of each quad share it.
    for x in b[2:]:
        t = feedback_triangles(x)
        assert np.array_equal(x.normals[t[0::2, 2]], x.normals[t[1::2, 2]])


def test_normals_none():
    for b in (Q.sphere(1, 8, 4, NONE), Q.cylinder(1, 1, 1, 8, 2, NONE), Q.disk(0, 1, 8, 2, NONE)):
        assert all(x.normals is None for x in b)


def test_cylinder_by_hand():
    base, top, height, slices, stacks = 1.0, 0.5, 2.0, 12, 3
    b = Q.cylinder(base, top, height, slices, stacks)
    assert [x.mode for x in b] == [QUAD_STRIP] * stacks
    assert all(len(x.vertices) == 2 * (slices + 1) for x in b)
    v = np.concatenate([x.vertices for x in b])
    assert v[:, 2].min() == 0 and v[:, 2].max() == np.float32(height)
    r = np.hypot(v[:, 0], v[:, 1])
    expect = base - (base - top) * v[:, 2] / height
    assert np.abs(r - expect).max() < 1e-6
    n = np.concatenate([x.normals for x in b])
    length = math.hypot(base - top, height)
    assert np.abs(n[:, 2] - (base - top) / length).max() < 1e-7
    assert unit_rows(n).max() < 1e-6
    # Each vertex pair (low, high) shares one normal.
    for x in b:
        assert np.array_equal(x.normals[0::2], x.normals[1::2])
    annulus = Q.cylinder(1.0, 0.5, 0.0, 8, 1)
    assert len(annulus) == 1 and (annulus[0].vertices[:, 2] == 0).all()
    assert (annulus[0].normals == [0, 0, 1]).all()
    assert Q.cylinder(1.0, 1.0, 0.0, 8, 1) == []  # length 0: GLU_INVALID_VALUE
    assert Q.cylinder(1.0, 1.0, 1.0, 1, 1) == [] and Q.cylinder(1.0, 1.0, 1.0, 8, 0) == []


def test_disk_by_hand():
    slices, loops, outer = 12, 3, 1.5
    b = Q.disk(0.0, outer, slices, loops)
    assert [x.mode for x in b] == [FAN] + [QUAD_STRIP] * (loops - 1)
    assert len(b[0].vertices) == slices + 2 and b[0].vertices[0].tolist() == [0, 0, 0]
    v, n = tris(b)
    assert (v[:, :, 2] == 0).all() and (n == [0, 0, 1]).all()
    # The triangles tile the regular 12-gon of radius 1.5: area (N/2) r^2 sin(2 pi / N).
    area = 0.5 * np.linalg.norm(face_normals(v), axis=1).sum()
    assert area == pytest.approx(slices / 2 * outer ** 2 * math.sin(2 * math.pi / slices), rel=1e-6)
    ring = Q.disk(0.5, 1.0, 8, 2, FLAT, INSIDE)
    assert [x.mode for x in ring] == [QUAD_STRIP] * 2
    assert all((x.normals == [0, 0, -1]).all() for x in ring)


def test_partial_disk_angles():
    start, sweep = 30.0, 135.0
    b = Q.partial_disk(0.2, 1.0, 9, 2, start, sweep)
    v = np.concatenate([x.vertices for x in b])
    # GLU's angles run clockwise from +Y: angle = atan2(x, y).
    a = np.degrees(np.arctan2(v[:, 0], v[:, 1]))
    assert a.min() == pytest.approx(start, abs=1e-4) and a.max() == pytest.approx(start + sweep, abs=1e-4)
    # A negative sweep starts at start + sweep; beyond +-360 it is a full disk.
    neg = Q.partial_disk(0.2, 1.0, 9, 2, start + sweep, -sweep)
    assert all(np.allclose(x.vertices, y.vertices, atol=2e-7) for x, y in zip(neg, b))
    full = Q.partial_disk(0.2, 1.0, 9, 2, 0.0, 400.0)
    assert all(np.array_equal(x.vertices, y.vertices) for x, y in zip(full, Q.disk(0.2, 1.0, 9, 2)))


def test_triangles_split():
    def batch(mode, n):
        return Q.Batch(mode, np.zeros((n, 3)), None)
    assert feedback_triangles(batch(QUAD_STRIP, 6)).tolist() == [[2, 0, 3], [0, 1, 3], [4, 2, 5], [2, 3, 5]]
    assert feedback_triangles(batch(QUADS, 8)).tolist() == [[0, 1, 3], [1, 2, 3], [4, 5, 7], [5, 6, 7]]
    assert feedback_triangles(batch(POLYGON, 5)).tolist() == [[1, 2, 0], [2, 3, 0], [3, 4, 0]]
    assert feedback_triangles(batch(STRIP, 5)).tolist() == [[0, 1, 2], [2, 1, 3], [2, 3, 4]]
    assert feedback_triangles(batch(FAN, 5)).tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4]]
    assert feedback_triangles(batch(TRIANGLES, 7)).tolist() == [[0, 1, 2], [3, 4, 5]]


# -- GLUT by hand -------------------------------------------------------------------------


def closed(v):
    """Every edge of the triangles (t, 3, 3) is used once each way (positions compared)."""
    pts, inv = np.unique(np.round(v.reshape(-1, 3), 6), axis=0, return_inverse=True)
    t = inv.reshape(-1, 3)
    t = t[(t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2])]
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    fwd = sorted(map(tuple, e))
    back = sorted(map(tuple, e[:, ::-1]))
    return fwd == back and len(set(fwd)) == len(fwd)


def outward(v, centre_of=None):
    fn = face_normals(v)
    ok = np.linalg.norm(fn, axis=1) > 1e-12
    c = v.mean(axis=1) if centre_of is None else centre_of(v.mean(axis=1))
    return (np.einsum("ij,ij->i", fn, c)[ok] > 0).all()


def test_glut_sphere():
    slices, stacks, r = 16, 8, 1.5
    b = S.sphere(r, slices, stacks)
    assert [x.mode for x in b] == [STRIP] * stacks
    assert all(len(x.vertices) == 2 * (slices + 1) for x in b)
    v, n = tris(b)
    assert unit_rows(n).max() < 1e-6 and np.abs(n - v / r).max() < 1e-6
    assert closed(v) and outward(v)
    # freeglut's slice 0 is on +X, the rings turn clockwise seen from +Z.
    ring = b[1].vertices[1::2]
    assert ring[0][1] == 0 and ring[0][0] > 0 and ring[1][1] < 0
    assert S.sphere(1, 8, 1) == []


def test_glut_cube():
    for size in (1.0, 2.5):
        b = S.cube(size)
        assert len(b) == 1 and b[0].mode == TRIANGLES and len(b[0].vertices) == 36
        v, n = tris(b)
        assert np.abs(v).max() == size / 2 and np.unique(np.abs(v)).tolist() == [size / 2]
        assert closed(v) and outward(v)
        assert np.array_equal(n[:, 0], n[:, 1]) and np.array_equal(n[:, 0], n[:, 2])
        assert (np.abs(face_normals(v) / np.linalg.norm(face_normals(v), axis=1)[:, None] - n[:, 0]) < 1e-12).all()
        assert np.unique(n[:, 0], axis=0).shape == (6, 3)


def test_glut_torus():
    inner, outer, sides, rings = 0.25, 1.0, 12, 20
    b = S.torus(inner, outer, sides, rings)
    assert [x.mode for x in b] == [STRIP] * sides
    assert all(len(x.vertices) == 2 * (rings + 1) for x in b)
    v, n = tris(b)
    assert unit_rows(n).max() < 1e-6
    # Each normal points from the tube's centre line to the vertex.
    p = v.reshape(-1, 3)
    c = p.copy()
    c[:, 2] = 0
    c *= outer / np.linalg.norm(c, axis=1, keepdims=True)
    assert np.abs((p - c) / inner - n.reshape(-1, 3)).max() < 1e-5
    assert np.abs(p[:, 2]).max() == pytest.approx(inner, rel=1e-6)
    assert np.hypot(p[:, 0], p[:, 1]).max() == pytest.approx(outer + inner, rel=1e-6)
    assert closed(v)

    def tube_centre(m):
        q = m.copy()
        q[:, 2] = 0
        return m - q * outer / np.linalg.norm(q, axis=1, keepdims=True)
    assert outward(v, tube_centre)


def test_glut_cone():
    base, height, slices, stacks = 1.0, 2.0, 12, 4
    b = S.cone(base, height, slices, stacks)
    assert [x.mode for x in b] == [STRIP] * (stacks + 1)
    assert all(len(x.vertices) == 2 * (slices + 1) for x in b)
    assert (b[0].normals == [0, 0, -1]).all() and (b[0].vertices[:, 2] == 0).all()
    v, n = tris(b)
    assert unit_rows(n).max() < 1e-6
    p = v.reshape(-1, 3)
    assert p[:, 2].min() == 0 and p[:, 2].max() == pytest.approx(height, rel=1e-6)
    assert np.hypot(p[:, 0], p[:, 1]).max() == pytest.approx(base, rel=1e-7)
    # Side normals are perpendicular to the slant line through the vertex.
    side = np.concatenate([x.vertices for x in b[1:]]), np.concatenate([x.normals for x in b[1:]])
    radial = side[0][:, :2] / np.maximum(np.hypot(side[0][:, 0], side[0][:, 1]), 1e-30)[:, None]
    slant = np.concatenate([-radial * base, np.full((len(radial), 1), height)], axis=1)
    ok = np.hypot(side[0][:, 0], side[0][:, 1]) > 1e-6
    assert np.abs(np.einsum("ij,ij->i", slant, side[1])[ok]).max() < 1e-6
    assert closed(v) and outward(v, lambda m: m - [0, 0, height / 4])


def test_glut_teapot(monkeypatch):
    monkeypatch.setattr(S, "_teapot_normals", None)
    b = S.teapot(1.0)
    assert len(b) == 1 and b[0].mode == TRIANGLES and len(b[0].vertices) == 32 * 49 * 6
    v, n = b[0].vertices, b[0].normals
    assert not np.isnan(n).any() and unit_rows(n).max() < 1e-6
    # The lid's knob top and the bottom's centre are patch corners (the first vertex of the
    # patches 12 and 20: 4 rotated copies of each earlier patch), hence exact:
    # (3.15 - 1.575) / 2 and -1.575 / 2 in float32, the top and bottom of the teapot.
    top = np.float32((np.float32(3.15) - np.float32(1.575)) / np.float32(2))
    bottom = -np.float32(np.float32(1.575) / np.float32(2))
    assert v[12 * 294].tolist() == [0, top, 0] and v[20 * 294].tolist() == [0, bottom, 0]
    assert v[:, 1].max() == pytest.approx(top, abs=1e-6)
    assert v[:, 1].min() == pytest.approx(bottom, abs=1e-6)
    # Spout towards +X, handle towards -X, inside freeglut's control hull (scaled by 1/2).
    assert -1.5 <= v[:, 0].min() < -1.4 and 1.6 < v[:, 0].max() <= 3.525 / 2
    # Mirror-symmetric in z: the vertex set is its own mirror image (to float rounding).
    u = np.unique(v, axis=0)
    d = np.linalg.norm(u[:, None] - (u * [1, 1, -1])[None], axis=2)
    assert d.min(axis=1).max() < 1e-6
    b2 = S.teapot(2.0)
    assert np.abs(b2[0].vertices - 2 * v).max() < 1e-5
    assert np.array_equal(b2[0].normals, n)  # freeglut keeps the first call's normals


def test_glut_polyhedra():
    # freeglut's tables give the icosahedron normals of length 0.95745 and the rhombic
    # dodecahedron's eight slanted faces normals of length 1/sqrt(2) (GL_NORMALIZE matters).
    for make, faces, radius, lengths in (
            (S.tetrahedron, 4, 1.0, [1.0]), (S.octahedron, 8, 1.0, [1.0]),
            (S.icosahedron, 20, 1.0, [0.9574541]), (S.dodecahedron, 36, math.sqrt(3), [1.0]),
            (S.rhombic_dodecahedron, 24, 1.0, [math.sqrt(0.5), 1.0])):
        b = make()
        assert len(b) == 1 and b[0].mode == TRIANGLES and len(b[0].vertices) == 3 * faces
        v, n = tris(b)
        assert np.linalg.norm(v.reshape(-1, 3), axis=1).max() == pytest.approx(radius, rel=1e-6)
        assert closed(v) and outward(v)
        length = np.linalg.norm(n, axis=-1)
        assert np.unique(np.round(length, 6)).tolist() == pytest.approx(lengths, abs=1e-6)
        fn = face_normals(v)
        fn /= np.linalg.norm(fn, axis=1, keepdims=True)
        assert np.abs(n[:, 0] / length[:, :1] - fn).max() < 1e-6  # the face's direction
    b = S.cylinder(1.0, 2.0, 10, 3)
    assert [x.mode for x in b] == [STRIP] * 5
    assert closed(tris(b)[0])


# -- bit for bit against libGLU and libglut -----------------------------------------------

DUMP_C = r"""
#include <stdio.h>
#include <string.h>
#include <GL/gl.h>
#include <GL/glu.h>
#ifdef WITH_GLUT
#include <GL/freeglut.h>
#endif
static const GLfloat *vp, *np_; static int vs, ns;
void glBegin(GLenum m) { printf("B %u\n", m); }
void glEnd(void) { printf("E\n"); }
void glNormal3f(GLfloat x, GLfloat y, GLfloat z) { printf("N %a %a %a\n", x, y, z); }
void glNormal3fv(const GLfloat *v) { glNormal3f(v[0], v[1], v[2]); }
void glVertex3f(GLfloat x, GLfloat y, GLfloat z) { printf("V %a %a %a\n", x, y, z); }
void glVertex3fv(const GLfloat *v) { glVertex3f(v[0], v[1], v[2]); }
void glTexCoord2f(GLfloat s, GLfloat t) { }
void glEnableClientState(GLenum a) { }
void glDisableClientState(GLenum a) { }
void glTexCoordPointer(GLint s, GLenum t, GLsizei st, const void *p) { }
void glVertexPointer(GLint s, GLenum t, GLsizei st, const void *p) { vp = p; vs = st ? st / 4 : s; }
void glNormalPointer(GLenum t, GLsizei st, const void *p) { np_ = p; ns = st ? st / 4 : 3; }
static void emit(int i) {
    printf("N %a %a %a\n", np_[i*ns], np_[i*ns+1], np_[i*ns+2]);
    printf("V %a %a %a\n", vp[i*vs], vp[i*vs+1], vp[i*vs+2]);
}
void glDrawArrays(GLenum m, GLint first, GLsizei n) {
    printf("B %u\n", m); for (int i = 0; i < n; i++) emit(first + i); printf("E\n");
}
void glDrawElements(GLenum m, GLsizei n, GLenum type, const void *idx) {
    printf("B %u\n", m);
    for (int i = 0; i < n; i++)
        emit(type == GL_UNSIGNED_SHORT ? ((const GLushort *)idx)[i] : ((const GLuint *)idx)[i]);
    printf("E\n");
}
int main(int argc, char **argv) {
#ifdef WITH_GLUT
    glutInit(&argc, argv); glutInitDisplayMode(GLUT_RGB); glutCreateWindow("dump");
#endif
    char line[512];
    GLUquadric *q = gluNewQuadric();
    while (fgets(line, sizeof line, stdin)) {
        char name[64]; double a[8] = {0};
        if (sscanf(line, "%63s %lf %lf %lf %lf %lf %lf %lf %lf", name, a, a+1, a+2, a+3, a+4, a+5, a+6, a+7) < 1) continue;
        printf("#\n");
        glNormal3f(0.25f, -0.5f, 0.75f);
        if (!strcmp(name, "quadric")) { gluQuadricNormals(q, (GLenum)a[0]); gluQuadricOrientation(q, (GLenum)a[1]); gluQuadricTexture(q, (GLboolean)a[2]); }
        else if (!strcmp(name, "sphere")) gluSphere(q, a[0], (int)a[1], (int)a[2]);
        else if (!strcmp(name, "cylinder")) gluCylinder(q, a[0], a[1], a[2], (int)a[3], (int)a[4]);
        else if (!strcmp(name, "disk")) gluDisk(q, a[0], a[1], (int)a[2], (int)a[3]);
        else if (!strcmp(name, "partial_disk")) gluPartialDisk(q, a[0], a[1], (int)a[2], (int)a[3], a[4], a[5]);
#ifdef WITH_GLUT
        else if (!strcmp(name, "glut_sphere")) glutSolidSphere(a[0], (int)a[1], (int)a[2]);
        else if (!strcmp(name, "glut_cube")) glutSolidCube(a[0]);
        else if (!strcmp(name, "glut_torus")) glutSolidTorus(a[0], a[1], (int)a[2], (int)a[3]);
        else if (!strcmp(name, "glut_cone")) glutSolidCone(a[0], a[1], (int)a[2], (int)a[3]);
        else if (!strcmp(name, "glut_cylinder")) glutSolidCylinder(a[0], a[1], (int)a[2], (int)a[3]);
        else if (!strcmp(name, "glut_teapot")) glutSolidTeapot(a[0]);
        else if (!strcmp(name, "glut_tetrahedron")) glutSolidTetrahedron();
        else if (!strcmp(name, "glut_octahedron")) glutSolidOctahedron();
        else if (!strcmp(name, "glut_icosahedron")) glutSolidIcosahedron();
        else if (!strcmp(name, "glut_dodecahedron")) glutSolidDodecahedron();
        else if (!strcmp(name, "glut_rhombic_dodecahedron")) glutSolidRhombicDodecahedron();
#endif
        fflush(stdout);
    }
    return 0;
}
"""


def _compile(tmp, glut):
    if shutil.which("gcc") is None:
        pytest.skip("no gcc to build the call logger")
    src = tmp / "dump.c"
    src.write_text(DUMP_C)
    exe = tmp / ("dump_glut" if glut else "dump_glu")
    libs = ["-lglut", "-lGLU", "-lGL"] if glut else ["-lGLU", "-lGL"]
    cmd = ["gcc", "-O1", "-o", str(exe), str(src), "-rdynamic"] + (["-DWITH_GLUT"] if glut else []) + libs
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode:
        pytest.skip(f"cannot build against {'libglut' if glut else 'libGLU'}: {r.stderr[-300:]}")
    return exe


def _calls(exe, lines, env=None):
    """Run the logger on the command lines: per line, the batches [(mode, V, N)] with N the
    current normal at each vertex (the logger sets PRE before each command)."""
    r = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True, text=True,
                       env=env, timeout=120)
    if r.returncode:
        pytest.skip(f"the call logger failed: {r.stderr[-300:]}")
    out, cur, b = [], None, None
    for line in r.stdout.splitlines():
        t = line.split()
        if t[0] == "#":
            out.append([])
        elif t[0] == "B":
            b = (int(t[1]), [], [])
        elif t[0] == "E":
            out[-1].append((b[0], np.array(b[1]).reshape(-1, 3), np.array(b[2]).reshape(-1, 3)))
        elif t[0] == "N":
            cur = [float.fromhex(x) for x in t[1:]]
        elif t[0] == "V":
            b[1].append([float.fromhex(x) for x in t[1:]])
            b[2].append(cur)
    return out


def _same(mine, ref, normals=True, skip_rows=()):
    assert [b.mode for b in mine] == [r[0] for r in ref]
    for k, (b, (_, v, n)) in enumerate(zip(mine, ref)):
        assert b.vertices.shape == v.shape
        assert np.array_equal(b.vertices, v), f"batch {k}: vertices differ"
        if normals:
            keep = np.ones(len(n), bool)
            keep[[r for kk, r in skip_rows if kk == k]] = False
            assert np.array_equal(b.normals[keep], n[keep], equal_nan=True), f"batch {k}: normals differ"


GLU_CASES = [("sphere", 1.0, 16, 8), ("sphere", 0.7, 5, 3), ("sphere", 2.5, 32, 16),
             ("sphere", 1.0, 7, 12), ("sphere", 1.3, 3, 2), ("sphere", 1.0, 300, 4),
             ("cylinder", 1.0, 0.5, 2.0, 12, 3), ("cylinder", 0.3, 0.3, 1.7, 20, 1),
             ("cylinder", 1.0, 0.0, 1.0, 9, 4), ("cylinder", 0.2, 0.9, 0.4, 7, 2),
             ("disk", 0.0, 1.0, 12, 3), ("disk", 0.25, 1.5, 10, 2), ("disk", 0.0, 0.8, 5, 1),
             ("partial_disk", 0.0, 1.0, 12, 3, 30.0, 135.0),
             ("partial_disk", 0.4, 1.0, 8, 2, -10.0, -200.0),
             ("partial_disk", 0.2, 1.1, 6, 2, 45.0, 500.0),
             ("partial_disk", 0.0, 2.0, 16, 4, 90.0, 360.0)]


def test_glu_bit_for_bit(tmp_path_factory):
    exe = _compile(tmp_path_factory.mktemp("glu"), glut=False)
    runs = [(nm, ori, tex, case) for nm in (SMOOTH, FLAT, NONE) for ori in (OUTSIDE, INSIDE)
            for tex in (0, 1) for case in GLU_CASES if tex == 0 or case[0] == "sphere"]
    lines = []
    for nm, ori, tex, case in runs:
        lines += [f"quadric {nm} {ori} {tex}", " ".join(map(str, case))]
    ref = _calls(exe, lines)[1::2]
    assert len(ref) == len(runs)
    for (nm, ori, tex, case), got in zip(runs, ref):
        kw = dict(texture=bool(tex)) if case[0] == "sphere" else {}
        mine = getattr(Q, case[0])(*case[1:], normals=nm, orientation=ori, current=PRE, **kw)
        skip = ()
        if case[0] == "sphere" and nm == SMOOTH and not tex and case[3] > min(case[2], 239):
            skip = ((1, 0),)  # quad.c reads an unwritten table entry for this pole normal
        _same(mine, got, normals=nm != NONE, skip_rows=skip)


@pytest.fixture(scope="module")
def xdisplay():
    """A private Xvfb display for freeglut (or skip)."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("no Xvfb (Debian: apt-get install xvfb) for freeglut's glutInit")
    r, w = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(w), "-screen", "0", "64x64x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    text = b""
    while not text.endswith(b"\n"):
        ready, _, _ = select.select([r], [], [], 20)
        chunk = os.read(r, 64) if ready else b""
        if not chunk:
            break
        text += chunk
    os.close(r)
    if not text.strip().isdigit():
        proc.kill()
        proc.wait()
        pytest.skip("Xvfb did not start")
    yield ":" + text.strip().decode()
    proc.terminate()
    proc.wait(timeout=10)


GLUT_CASES = [("teapot", 1.0), ("teapot", 0.5), ("sphere", 1.0, 16, 8), ("sphere", 0.75, 5, 3),
              ("sphere", 2.0, 32, 16), ("sphere", 1.0, 3, 2), ("cube", 1.0), ("cube", 2.5),
              ("cube", 0.3), ("torus", 0.25, 1.0, 12, 24), ("torus", 0.4, 0.8, 5, 7),
              ("torus", 0.1, 1.5, 2, 2), ("cone", 1.0, 2.0, 12, 4), ("cone", 0.5, 1.3, 7, 1),
              ("cone", 1.0, 0.0, 5, 2), ("cylinder", 1.0, 2.0, 10, 3), ("cylinder", 0.5, 0.7, 4, 1),
              ("tetrahedron",), ("octahedron",), ("icosahedron",), ("dodecahedron",),
              ("rhombic_dodecahedron",)]


def test_glut_bit_for_bit(tmp_path_factory, xdisplay, monkeypatch):
    exe = _compile(tmp_path_factory.mktemp("glut"), glut=True)
    # freeglut makes the teapot's normals at its first call's size: so do we, here as there.
    monkeypatch.setattr(S, "_teapot_normals", None)
    ref = _calls(exe, ["glut_" + " ".join(map(str, c)) for c in GLUT_CASES],
                 env=dict(os.environ, DISPLAY=xdisplay))
    assert len(ref) == len(GLUT_CASES)
    for case, got in zip(GLUT_CASES, ref):
        _same(getattr(S, case[0])(*case[1:]), got)


# -- through Mesa: GL feedback ------------------------------------------------------------

EGL_PBUFFER = r'''
from OpenGL import EGL
d = EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
if not EGL.eglInitialize(d, None, None):
    raise RuntimeError("eglInitialize")
attrs = (EGL.EGLint * 5)(EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT,
                         EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT, EGL.EGL_NONE)
cfg, n = EGL.EGLConfig(), EGL.EGLint()
EGL.eglChooseConfig(d, attrs, ctypes.pointer(cfg), 1, ctypes.pointer(n))
surf = EGL.eglCreatePbufferSurface(d, cfg, (EGL.EGLint * 5)(EGL.EGL_WIDTH, 8, EGL.EGL_HEIGHT, 8, EGL.EGL_NONE))
EGL.eglBindAPI(EGL.EGL_OPENGL_API)
ctx = EGL.eglCreateContext(d, cfg, EGL.EGL_NO_CONTEXT, None)
if not EGL.eglMakeCurrent(d, surf, surf, ctx):
    raise RuntimeError("eglMakeCurrent")
'''
"""A child script's headless Mesa context: an 8 x 8 EGL pbuffer, current (spliced in at #EGL#)."""


def _with_egl(script: str) -> str:
    """script with EGL_PBUFFER in place of each #EGL# line, at that line's indent."""
    return re.sub(r"^( *)#EGL#\n", lambda m: textwrap.indent(EGL_PBUFFER.lstrip("\n"), m.group(1)), script, flags=re.M)


FEEDBACK_PY = r'''
import ctypes, json, os, sys
import numpy as np
cases, out, how = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3]
try:
    if how == "glut":
        from OpenGL import GLUT
        GLUT.glutInit([b"feedback"])
        GLUT.glutInitDisplayMode(GLUT.GLUT_RGB)
        GLUT.glutCreateWindow(b"feedback")
    else:
        #EGL#
    from OpenGL.GL import *
    from OpenGL.GL import shaders
    from OpenGL.GLU import *
    glGetString(GL_VERSION).decode()
except Exception as e:
    print("no GL context:", repr(e)[:300])
    sys.exit(77)
# The shader puts the object coordinates, scaled by an exact 1/4, into clip space (a viewport
# of scale 4 and offset 0 gives them back as window x, y) and the normal and object z into
# the unclamped colour; an FBO keeps window y unflipped.
vs = shaders.compileShader("""#version 120
void main() { gl_Position = vec4(gl_Vertex.xyz * 0.25, 1.0);
              gl_FrontColor = vec4(gl_Normal, gl_Vertex.z); }""", GL_VERTEX_SHADER)
fs = shaders.compileShader("#version 120\nvoid main() { gl_FragColor = gl_Color; }", GL_FRAGMENT_SHADER)
glUseProgram(shaders.compileProgram(vs, fs))
glClampColor(GL_CLAMP_VERTEX_COLOR, GL_FALSE)
fbo, rb = glGenFramebuffers(1), glGenRenderbuffers(1)
glBindRenderbuffer(GL_RENDERBUFFER, rb)
glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 8, 8)
glBindFramebuffer(GL_FRAMEBUFFER, fbo)
glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb)
glViewport(-4, -4, 8, 8)
q = gluNewQuadric()
result = {}
for k, (name, args, normals, orientation) in enumerate(cases):
    glFeedbackBuffer(1 << 21, GL_4D_COLOR_TEXTURE)
    glRenderMode(GL_FEEDBACK)
    glNormal3f(0.25, -0.5, 0.75)
    if how == "glut":
        getattr(GLUT, name)(*args)
    else:
        gluQuadricNormals(q, normals)
        gluQuadricOrientation(q, orientation)
        {"sphere": gluSphere, "cylinder": gluCylinder, "disk": gluDisk,
         "partial_disk": gluPartialDisk}[name](q, *args)
    tris = []
    for rec in glRenderMode(GL_RENDER):
        assert len(rec) == 4, "not a triangle"
        tris.append([[v.vertex[0], v.vertex[1], v.color[3], v.color[0], v.color[1], v.color[2]]
                     for v in rec[1:]])
    result[str(k)] = np.array(tris, dtype=np.float64).reshape(-1, 3, 6)
np.savez(out, **result)
'''


def _feedback(tmp_path, cases, how, env):
    pytest.importorskip("OpenGL")
    out = tmp_path / "feedback.npz"
    r = subprocess.run([sys.executable, "-c", _with_egl(FEEDBACK_PY), json.dumps(cases), str(out), how],
                       capture_output=True, text=True, env=env, timeout=300)
    if r.returncode == 77:
        pytest.skip(r.stdout.strip())
    assert r.returncode == 0, r.stderr[-2000:]
    with np.load(out) as f:
        return [f[str(k)] for k in range(len(cases))]


def _triangles_of(batches):
    v, n = tris(batches)
    return np.concatenate([v, n], axis=2)


def test_glu_through_mesa_feedback(tmp_path):
    shapes = [("sphere", [1.0, 16, 8]), ("sphere", [0.9, 7, 3]), ("cylinder", [1.0, 0.0, 2.0, 9, 3]),
              ("cylinder", [0.5, 0.75, 1.5, 11, 2]), ("disk", [0.0, 1.0, 12, 3]),
              ("disk", [0.3, 1.2, 8, 2]), ("partial_disk", [0.3, 1.0, 7, 2, 20.0, 100.0])]
    cases = [(name, args, nm, ori) for nm in (SMOOTH, FLAT, NONE) for ori in (OUTSIDE, INSIDE)
             for name, args in shapes]
    env = dict(os.environ, PYOPENGL_PLATFORM="egl", EGL_PLATFORM="surfaceless")
    got = _feedback(tmp_path, cases, "egl", env)
    for (name, args, nm, ori), g in zip(cases, got):
        mine = getattr(Q, name)(*args, normals=nm, orientation=ori, current=PRE)
        if nm == NONE:  # every vertex keeps the normal current before the call
            mine = [Q.Batch(b.mode, b.vertices, np.tile(PRE, (len(b.vertices), 1))) for b in mine]
        want = _triangles_of(mine)
        assert g.shape == want.shape, (name, args, nm, ori)
        assert np.array_equal(g, want), (name, args, nm, ori)


def test_glut_through_mesa_feedback(tmp_path, xdisplay, monkeypatch):
    monkeypatch.setattr(S, "_teapot_normals", None)
    cases = [("glutSolidTeapot", [1.0]), ("glutSolidSphere", [1.0, 12, 6]), ("glutSolidCube", [1.5]),
             ("glutSolidTorus", [0.3, 1.0, 8, 12]), ("glutSolidCone", [1.0, 2.0, 10, 3]),
             ("glutSolidDodecahedron", [])]
    env = dict(os.environ, DISPLAY=xdisplay)
    env.pop("PYOPENGL_PLATFORM", None)
    got = _feedback(tmp_path, [(n, a, 0, 0) for n, a in cases], "glut", env)
    for (name, args), g in zip(cases, got):
        mine = getattr(S, {"glutSolidTeapot": "teapot", "glutSolidSphere": "sphere",
                           "glutSolidCube": "cube", "glutSolidTorus": "torus",
                           "glutSolidCone": "cone", "glutSolidDodecahedron": "dodecahedron"}[name])(*args)
        want = _triangles_of(mine)
        assert g.shape == want.shape, name
        assert np.array_equal(g, want), name


PROVOKING_PY = r'''
import ctypes, json, sys
import numpy as np
try:
    #EGL#
    from OpenGL.GL import *
except Exception as e:
    print("no GL context:", repr(e)[:300])
    sys.exit(77)
fbo, rb = glGenFramebuffers(1), glGenRenderbuffers(1)
glBindRenderbuffer(GL_RENDERBUFFER, rb)
glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 32, 32)
glBindFramebuffer(GL_FRAMEBUFFER, fbo)
glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb)
glViewport(0, 0, 32, 32)
glShadeModel(GL_FLAT)
out = {}
for mode, pts in json.loads(sys.argv[1]):
    glClearColor(0, 0, 0, 1)
    glClear(GL_COLOR_BUFFER_BIT)
    glBegin(mode)
    for k, p in enumerate(pts):  # vertex k's colour encodes k
        glColor3ub(40 * (k + 1), 0, 0)
        glVertex2f(*p)
    glEnd()
    a = np.frombuffer(glReadPixels(0, 0, 32, 32, GL_RGBA, GL_UNSIGNED_BYTE), np.uint8)
    red = sorted(set(int(r) for r in a[0::4]) - {0})
    out[str(mode)] = [r // 40 - 1 for r in red]
print(json.dumps(out))
'''


def test_flat_shading_uses_the_last_vertex_of_each_triangle(tmp_path):
    """Mesa's flat shading colours each triangle with the vertex `triangles` lists last."""
    pytest.importorskip("OpenGL")
    square = [(-0.9, -0.9), (0.9, -0.9), (0.9, 0.9), (-0.9, 0.9)]
    pentagon = [(-0.9, -0.9), (0.9, -0.9), (0.9, 0.3), (0.0, 0.9), (-0.9, 0.3)]
    prims = [(QUAD_STRIP, [(-0.9, -0.9), (-0.9, 0.9), (0.0, -0.9), (0.0, 0.9), (0.9, -0.9), (0.9, 0.9)]),
             (QUADS, square), (POLYGON, pentagon), (FAN, pentagon),
             (STRIP, [(-0.9, -0.9), (-0.9, 0.9), (0.0, -0.9), (0.0, 0.9), (0.9, -0.9)]),
             (TRIANGLES, [(-0.9, -0.9), (0.0, -0.9), (-0.9, 0.9), (0.1, 0.9), (0.9, -0.9), (0.9, 0.9)])]
    env = dict(os.environ, PYOPENGL_PLATFORM="egl", EGL_PLATFORM="surfaceless")
    r = subprocess.run([sys.executable, "-c", _with_egl(PROVOKING_PY), json.dumps(prims)],
                       capture_output=True, text=True, env=env, timeout=120)
    if r.returncode == 77:
        pytest.skip(r.stdout.strip())
    assert r.returncode == 0, r.stderr[-2000:]
    seen = json.loads(r.stdout.strip().splitlines()[-1])
    for mode, pts in prims:
        t = feedback_triangles(Q.Batch(mode, np.zeros((len(pts), 3)), None))
        assert seen[str(mode)] == sorted(set(t[:, 2].tolist())), mode
