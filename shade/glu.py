"""shade.glu: the GLU functions OpenGL lecture programs use, on shade.gl's current context.

Matrices (gluPerspective, gluLookAt, gluOrtho2D) multiply the current matrix as GLU's do, and the
quadrics (gluSphere, gluCylinder, gluDisk, gluPartialDisk) emit the same primitives, vertices and
normals, in the same order, as the SGI GLU library Mesa ships (shade/gl/quadrics.py), so that flat
shading picks the same provoking vertices. Any other GLU function raises NotImplementedGL.
"""
from __future__ import annotations

import math

import numpy as np

from .gl import _arrays, _call, _ctx, _refuse, ortho
from .gl.names import GL as _GL, GLU as _GLU, GLU_FUNCTIONS as _FUNCTIONS

globals().update(_GLU)
E = dict(_GL, **_GLU)


def _mult(M):
    def body(ctx):
        ctx.mult(M)
    return body


def gluPerspective(fovy, aspect, zNear, zFar):
    """The perspective projection of fovy degrees vertically, aspect = width / height."""
    f = 1.0 / math.tan(math.radians(float(fovy)) / 2.0) if math.sin(math.radians(float(fovy)) / 2.0) else 0.0
    n, far = float(zNear), float(zFar)
    if aspect == 0 or n == far or f == 0.0:
        return  # GLU leaves the matrix alone
    M = np.zeros((4, 4))
    M[0, 0], M[1, 1] = f / float(aspect), f
    M[2, 2], M[2, 3] = (far + n) / (n - far), 2.0 * far * n / (n - far)
    M[3, 2] = -1.0
    _call(_mult(M), ())


def gluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ):
    """The eye at eye looking at center, up toward up: rows s, u, -f, then a translation by -eye."""
    eye = np.array([eyeX, eyeY, eyeZ], np.float64)
    f = np.array([centerX, centerY, centerZ], np.float64) - eye
    up = np.array([upX, upY, upZ], np.float64)
    nf = np.linalg.norm(f)
    if nf == 0.0:
        return
    f /= nf
    s = np.cross(f, up)
    ns = np.linalg.norm(s)
    if ns == 0.0:
        return
    s /= ns
    u = np.cross(s, f)
    M = np.eye(4)
    M[0, :3], M[1, :3], M[2, :3] = s, u, -f
    T = np.eye(4)
    T[:3, 3] = -eye
    _call(_mult(M @ T), ())


def gluOrtho2D(left, right, bottom, top):
    if left == right or bottom == top:
        _ctx().record(E["GL_INVALID_VALUE"])
        return
    _call(_mult(ortho(float(left), float(right), float(bottom), float(top), -1.0, 1.0)), ())


class Quadric:
    """A GLU quadric object's settings (gluNewQuadric)."""

    def __init__(self):
        self.normals = E["GLU_SMOOTH"]
        self.orientation = E["GLU_OUTSIDE"]
        self.style = E["GLU_FILL"]
        self.texture = False


def gluNewQuadric():
    return Quadric()


def gluDeleteQuadric(quad):
    pass


def gluQuadricNormals(quad, normals):
    if normals not in (E["GLU_SMOOTH"], E["GLU_FLAT"], E["GLU_NONE"]):
        _ctx().record(E["GLU_INVALID_ENUM"] if "GLU_INVALID_ENUM" in E else E["GL_INVALID_ENUM"])
        return
    quad.normals = normals


def gluQuadricOrientation(quad, orientation):
    if orientation not in (E["GLU_OUTSIDE"], E["GLU_INSIDE"]):
        _ctx().record(E["GL_INVALID_ENUM"])
        return
    quad.orientation = orientation


def gluQuadricDrawStyle(quad, style):
    if style not in (E["GLU_FILL"], E["GLU_LINE"], E["GLU_POINT"], E["GLU_SILHOUETTE"]):
        _ctx().record(E["GL_INVALID_ENUM"])
        return
    quad.style = style


def gluQuadricTexture(quad, texture):
    quad.texture = bool(texture)


def emit(batches):
    """Batches of primitives (shade/gl/quadrics.py's Batch: mode, vertices, normals or None) drawn
    as glBegin/glNormal3f/glVertex3f would draw them, on the current context (recorded instead into
    a display list being compiled), as shade.gl's vertex arrays are (_arrays): the current normal
    where a batch gives none, and the last one given after."""
    ctx = _ctx()
    if ctx.inside:
        ctx.record(E["GL_INVALID_OPERATION"])
        return
    for b in batches:
        n = len(b.vertices)
        if n == 0:
            continue
        P = np.ones((n, 4))
        P[:, :3] = b.vertices
        N = None if b.normals is None else np.asarray(b.normals, np.float64)
        if ctx.compiling is not None:
            ctx.compiling[2].append(("arrays", b.mode, P, N, None, None))
            if N is not None:  # the list's own normal from here on
                ctx.set_normal(N[-1])
            continue
        _arrays(ctx, b.mode, P, N, None)


def _style(quad) -> bool:
    """Whether to draw: the fill style; lines, points and silhouettes are skipped with a warning."""
    if quad.style != E["GLU_FILL"]:
        _ctx().warn("GLU_LINE, GLU_POINT and GLU_SILHOUETTE quadrics are skipped: shade draws surfaces")
        return False
    return True


def gluSphere(quad, radius, slices, stacks):
    from .gl import quadrics
    if _style(quad):
        emit(quadrics.sphere(float(radius), int(slices), int(stacks), quad.normals, quad.orientation,
                             current=_ctx().normal or (0.0, 0.0, 1.0), texture=quad.texture))


def gluCylinder(quad, base, top, height, slices, stacks):
    from .gl import quadrics
    if _style(quad):
        emit(quadrics.cylinder(float(base), float(top), float(height), int(slices), int(stacks), quad.normals,
                               quad.orientation))


def gluDisk(quad, inner, outer, slices, loops):
    from .gl import quadrics
    if _style(quad):
        emit(quadrics.disk(float(inner), float(outer), int(slices), int(loops), quad.normals, quad.orientation))


def gluPartialDisk(quad, inner, outer, slices, loops, start, sweep):
    from .gl import quadrics
    if _style(quad):
        emit(quadrics.partial_disk(float(inner), float(outer), int(slices), int(loops), float(start), float(sweep),
                                   quad.normals, quad.orientation))


def gluErrorString(code):
    names = {0: "no error", E["GL_INVALID_ENUM"]: "invalid enumerant", E["GL_INVALID_VALUE"]: "invalid value",
             E["GL_INVALID_OPERATION"]: "invalid operation", E["GL_STACK_OVERFLOW"]: "stack overflow",
             E["GL_STACK_UNDERFLOW"]: "stack underflow", E["GL_OUT_OF_MEMORY"]: "out of memory"}
    return names.get(code, "unknown error").encode()


for _name in _FUNCTIONS:
    if _name not in globals():
        globals()[_name] = _refuse(_name)

__all__ = sorted(n for n in globals() if n.startswith(("glu", "GLU_")))
