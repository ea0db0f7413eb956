"""shade.gl: OpenGL 1.x's fixed-function API, with PyOpenGL's names, drawn by shade's kernels.

    from shade.gl import *           # or: shade run program.py (OpenGL.GL is then this module)
    ctx = Context(256, 256)          # a headless context, current once made
    glEnable(GL_LIGHTING); glEnable(GL_LIGHT0); glEnable(GL_DEPTH_TEST)
    glBegin(GL_TRIANGLES); glNormal3f(0, 0, 1); glVertex3f(-1, -1, -2) ...; glEnd()
    ctx.save("picture.png")

Every GL constant is here with the header's number (names.py); the functions of the subset
below behave as OpenGL 1.x / the compatibility profile defines them, errors included (recorded
for glGetError, the command then has no effect); any other GL function raises NotImplementedGL
naming itself. glShadeModel(GL_PHONG_WIN) (0x80EA, the old GL_WIN_phong_shading extension's
value) lights every pixel with the same equation, the normal interpolated and renormalised.
"""
from __future__ import annotations

import math

import numpy as np

from . import context as _c
from .context import Context, GLError, NotImplementedGL, current  # noqa: F401
from .names import GL as _GL, GL_FUNCTIONS as _FUNCTIONS

globals().update(_GL)
E = _GL
_CUR = _c._CURRENT


def _ctx() -> _c.Context:
    ctx = _CUR[0]
    return ctx if ctx is not None else current()


def _call(fn, args, inside_ok=False, listed=True):
    """Run a state command with GL's rules: not between glBegin and glEnd (unless inside_ok),
    recorded instead when a display list is being compiled (listed), errors recorded."""
    ctx = _ctx()
    if ctx.inside and not inside_ok:
        ctx.record(E["GL_INVALID_OPERATION"])
        return None
    if listed and ctx.compiling is not None:
        ctx.compiling[2].append(("call", fn, args))
        return None
    try:
        return fn(ctx, *args)
    except GLError as err:
        ctx.record(err.code)
        return None


def _command(inside_ok=False, listed=True):
    """A GL command: its body fn(ctx, *args) run by _call."""
    def wrap(fn):
        def command(*args):
            return _call(fn, args, inside_ok, listed)
        command.__name__ = command.__qualname__ = fn.__name__
        command.__doc__ = fn.__doc__
        return command
    return wrap


def _floats(v, n):
    a = np.asarray(v, np.float64).reshape(-1)
    if a.size < n:
        raise TypeError(f"expected {n} numbers, got {a.size}")
    return tuple(float(x) for x in a[:n])


# -- primitives ------------------------------------------------------------------------------------

def glBegin(mode):
    """Start a primitive: GL_TRIANGLES, GL_TRIANGLE_STRIP, GL_TRIANGLE_FAN, GL_QUADS, GL_QUAD_STRIP,
    GL_POLYGON (GL_POINTS and the lines are accepted and skipped)."""
    ctx = _ctx()
    try:
        ctx.begin(mode)
    except GLError as err:
        ctx.record(err.code)


def glEnd():
    ctx = _ctx()
    try:
        ctx.end()
    except GLError as err:
        ctx.record(err.code)


# The hot path: a vertex is its position (a tuple of four floats) and the current attributes
# (Context.attr: normal, colour, material version, one shared tuple), appended to the primitive
# one after the other (two appends cost less than making one tuple of twelve); glNormal and
# glColor make the next attributes. _cx is the current context (a stand-in that keeps nothing
# until one is made), a global of this module because that is the fastest thing to read.

class _NoContext:
    """Before any context: vertices go nowhere, as GL's calls without a current context do."""

    attr = (0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0)
    tail = attr[3:]

    @property
    def prim(self):
        return []


_cx = _NoContext()


def _follow(ctx):
    global _cx
    _cx = _NoContext() if ctx is None else ctx


_c.FOLLOWERS.append(_follow)
if _CUR[0] is not None:
    _follow(_CUR[0])


def glVertex3f(x, y, z):
    p = _cx.prim
    p.append((x, y, z, 1.0))
    p.append(_cx.attr)


def glVertex2f(x, y):
    p = _cx.prim
    p.append((x, y, 0.0, 1.0))
    p.append(_cx.attr)


def glVertex4f(x, y, z, w):
    p = _cx.prim
    p.append((x, y, z, w))
    p.append(_cx.attr)


def glNormal3f(x, y, z):
    c = _cx
    c.attr = (x, y, z) + c.tail


def glColor3f(r, g, b):
    c = _cx
    c.tail = t = (r, g, b, 1.0, c.tail[4])
    c.attr = c.attr[:3] + t


def glColor4f(r, g, b, alpha):
    c = _cx
    c.tail = t = (r, g, b, alpha, c.tail[4])
    c.attr = c.attr[:3] + t


glVertex2d = glVertex2i = glVertex2s = glVertex2f
glVertex3d = glVertex3i = glVertex3s = glVertex3f
glVertex4d = glVertex4i = glVertex4s = glVertex4f
glNormal3d = glNormal3f
glColor3d = glColor3f
glColor4d = glColor4f


def _vector_form(fn, n, name, conv=None):
    """fn's ...v form (one sequence or array of n numbers), each number mapped by conv if given."""
    def vector(v):
        values = _floats(v, n)
        fn(*(values if conv is None else map(conv, values)))
    vector.__name__ = vector.__qualname__ = name
    return vector


def _scalar_form(fn, conv, name):
    """fn taking GL's integers, mapped by conv onto its range."""
    def scalar(*values):
        fn(*map(conv, values))
    scalar.__name__ = scalar.__qualname__ = name
    return scalar


for _n, _fn in ((2, glVertex2f), (3, glVertex3f), (4, glVertex4f)):
    for _t in "fdis":
        globals()[f"glVertex{_n}{_t}v"] = _vector_form(_fn, _n, f"glVertex{_n}{_t}v")
for _t in "fd":
    globals()[f"glNormal3{_t}v"] = _vector_form(glNormal3f, 3, f"glNormal3{_t}v")
    globals()[f"glColor3{_t}v"] = _vector_form(glColor3f, 3, f"glColor3{_t}v")
    globals()[f"glColor4{_t}v"] = _vector_form(glColor4f, 4, f"glColor4{_t}v")


def _signed(bits):
    """GL's signed integer to [-1, 1]: (2c + 1) / (2^bits - 1)."""
    s = 1.0 / ((1 << bits) - 1)
    return lambda c: (2.0 * c + 1.0) * s


def _unsigned(bits):
    """GL's unsigned integer to [0, 1]: c / (2^bits - 1)."""
    s = 1.0 / ((1 << bits) - 1)
    return lambda c: c * s


for _t, _conv in {"b": _signed(8), "s": _signed(16), "i": _signed(32), "ub": _unsigned(8), "us": _unsigned(16),
                  "ui": _unsigned(32)}.items():
    for _name, _fn, _n in (("glNormal3", glNormal3f, 3), ("glColor3", glColor3f, 3), ("glColor4", glColor4f, 4)):
        if _name == "glNormal3" and _t.startswith("u"):
            continue  # (no unsigned normals in GL)
        globals()[_name + _t] = _scalar_form(_fn, _conv, _name + _t)
        globals()[_name + _t + "v"] = _vector_form(_fn, _n, _name + _t + "v", _conv)


def glVertex(*args):
    """PyOpenGL's glVertex: 2, 3 or 4 numbers, or one sequence of them."""
    v = _floats(args[0], np.size(args[0])) if len(args) == 1 else tuple(args)
    (glVertex2f, glVertex3f, glVertex4f)[len(v) - 2](*v)


def glNormal(*args):
    """PyOpenGL's glNormal: three numbers, or one sequence of them."""
    glNormal3f(*_floats(args[0] if len(args) == 1 else args, 3))


def glColor(*args):
    v = _floats(args[0], np.size(args[0])) if len(args) == 1 else tuple(float(a) for a in args)
    (glColor3f if len(v) == 3 else glColor4f)(*v)


# -- matrices --------------------------------------------------------------------------------------

@_command()
def glMatrixMode(ctx, mode):
    if mode not in ctx.stacks:
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.matrix_mode = mode


@_command()
def glLoadIdentity(ctx):
    ctx.stacks[ctx.matrix_mode][-1] = np.eye(4)


@_command()
def glPushMatrix(ctx):
    stack = ctx.stacks[ctx.matrix_mode]
    if len(stack) >= _c.MAX_STACK:
        raise GLError(E["GL_STACK_OVERFLOW"])
    stack.append(stack[-1].copy())


@_command()
def glPopMatrix(ctx):
    stack = ctx.stacks[ctx.matrix_mode]
    if len(stack) <= 1:
        raise GLError(E["GL_STACK_UNDERFLOW"])
    stack.pop()


def matrix(m) -> np.ndarray:
    """16 numbers in OpenGL's column-major order, or a 4 x 4 array laid out as PyOpenGL gives it
    (glGetFloatv's: row i is column i), as the 4 x 4 matrix M of M v."""
    a = np.asarray(m, np.float64).reshape(-1)
    if a.size != 16:
        raise GLError(E["GL_INVALID_VALUE"])
    return a.reshape(4, 4).T.copy()


@_command()
def glLoadMatrixf(ctx, m):
    ctx.stacks[ctx.matrix_mode][-1] = matrix(m)


@_command()
def glMultMatrixf(ctx, m):
    ctx.mult(matrix(m))


glLoadMatrixd, glMultMatrixd, glLoadMatrix, glMultMatrix = glLoadMatrixf, glMultMatrixf, glLoadMatrixf, glMultMatrixf


def translation(x, y, z) -> np.ndarray:
    M = np.eye(4)
    M[:3, 3] = (x, y, z)
    return M


def rotation(angle, x, y, z) -> np.ndarray:
    """glRotate's matrix: angle degrees counter-clockwise about the axis (x, y, z), made unit."""
    n = math.sqrt(x * x + y * y + z * z)
    M = np.eye(4)
    if n == 0.0:
        return M
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    M[:3, :3] = [[x * x * (1 - c) + c, x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                 [y * x * (1 - c) + z * s, y * y * (1 - c) + c, y * z * (1 - c) - x * s],
                 [x * z * (1 - c) - y * s, y * z * (1 - c) + x * s, z * z * (1 - c) + c]]
    return M


@_command()
def glTranslatef(ctx, x, y, z):
    ctx.mult(translation(float(x), float(y), float(z)))


@_command()
def glRotatef(ctx, angle, x, y, z):
    ctx.mult(rotation(float(angle), float(x), float(y), float(z)))


@_command()
def glScalef(ctx, x, y, z):
    ctx.mult(np.diag([float(x), float(y), float(z), 1.0]))


glTranslated = glTranslate = glTranslatef
glRotated = glRotate = glRotatef
glScaled = glScale = glScalef


def frustum(l, r, b, t, n, f) -> np.ndarray:
    M = np.zeros((4, 4))
    M[0, 0], M[0, 2] = 2 * n / (r - l), (r + l) / (r - l)
    M[1, 1], M[1, 2] = 2 * n / (t - b), (t + b) / (t - b)
    M[2, 2], M[2, 3] = -(f + n) / (f - n), -2 * f * n / (f - n)
    M[3, 2] = -1.0
    return M


def ortho(l, r, b, t, n, f) -> np.ndarray:
    M = np.eye(4)
    M[0, 0], M[0, 3] = 2 / (r - l), -(r + l) / (r - l)
    M[1, 1], M[1, 3] = 2 / (t - b), -(t + b) / (t - b)
    M[2, 2], M[2, 3] = -2 / (f - n), -(f + n) / (f - n)
    return M


@_command()
def glFrustum(ctx, l, r, b, t, n, f):
    l, r, b, t, n, f = (float(v) for v in (l, r, b, t, n, f))
    if n <= 0 or f <= 0 or l == r or b == t or n == f:
        raise GLError(E["GL_INVALID_VALUE"])
    ctx.mult(frustum(l, r, b, t, n, f))


@_command()
def glOrtho(ctx, l, r, b, t, n, f):
    l, r, b, t, n, f = (float(v) for v in (l, r, b, t, n, f))
    if l == r or b == t or n == f:
        raise GLError(E["GL_INVALID_VALUE"])
    ctx.mult(ortho(l, r, b, t, n, f))


@_command()
def glViewport(ctx, x, y, width, height):
    if width < 0 or height < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    ctx.viewport = (int(x), int(y), min(int(width), _c.MAX_VIEWPORT), min(int(height), _c.MAX_VIEWPORT))


# -- state -----------------------------------------------------------------------------------------

def _enable(ctx, cap, on):
    if cap in _c.CAPS:
        if cap == E["GL_COLOR_MATERIAL"] or cap in range(E["GL_LIGHT0"], E["GL_LIGHT0"] + _c.MAX_LIGHTS):
            if cap == E["GL_COLOR_MATERIAL"] and not on and cap in ctx.enabled:
                _settle_colour_material(ctx)
            ctx.lights_version += cap != E["GL_COLOR_MATERIAL"]
        (ctx.enabled.add if on else ctx.enabled.discard)(cap)
        if cap == E["GL_LIGHT0"] or cap == E["GL_COLOR_MATERIAL"]:
            ctx.material_changed()
        if cap in range(E["GL_LIGHT0"], E["GL_LIGHT0"] + _c.MAX_LIGHTS):
            ctx.lights[cap - E["GL_LIGHT0"]].enabled = on
        return
    name = _c.IGNORED_CAPS.get(cap)
    if name is None:
        raise GLError(E["GL_INVALID_ENUM"])
    (ctx.enabled.add if on else ctx.enabled.discard)(cap)
    if on and cap not in _c.HARMLESS_CAPS:
        ctx.warn(f"glEnable({name}) has no effect: shade does not implement it")


def _settle_colour_material(ctx):
    """Colour material switched off (or re-aimed): the material keeps the current colour in the
    properties it tracked, as GL's does."""
    from .fixed import TRACK
    bits = TRACK[ctx.cm_mode]
    faces = {E["GL_FRONT"]: (E["GL_FRONT"],), E["GL_BACK"]: (E["GL_BACK"],),
             E["GL_FRONT_AND_BACK"]: (E["GL_FRONT"], E["GL_BACK"])}[ctx.cm_face]
    c = tuple(float(x) for x in ctx.colour)
    for f in faces:
        m = ctx.materials[f]
        if bits & 1:
            m.ambient = c
        if bits & 2:
            m.diffuse = c
        if bits & 4:
            m.specular = c
        if bits & 8:
            m.emission = c
    ctx.material_changed()


@_command()
def glEnable(ctx, cap):
    _enable(ctx, cap, True)


@_command()
def glDisable(ctx, cap):
    _enable(ctx, cap, False)


def glIsEnabled(cap):
    ctx = _ctx()
    if ctx.inside:
        ctx.record(E["GL_INVALID_OPERATION"])
        return 0
    if cap not in _c.CAPS and cap not in _c.IGNORED_CAPS:
        ctx.record(E["GL_INVALID_ENUM"])
        return 0
    return int(cap in ctx.enabled)


@_command()
def glShadeModel(ctx, mode):
    if mode not in _c.SHADE_MODELS:
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.shade_model = mode


@_command()
def glCullFace(ctx, mode):
    if mode not in (E["GL_FRONT"], E["GL_BACK"], E["GL_FRONT_AND_BACK"]):
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.cull = mode


@_command()
def glFrontFace(ctx, mode):
    if mode not in (E["GL_CW"], E["GL_CCW"]):
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.front = mode


@_command()
def glDepthFunc(ctx, func):
    if not E["GL_NEVER"] <= func <= E["GL_ALWAYS"]:
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.depth_func = func


@_command()
def glDepthMask(ctx, flag):
    ctx.depth_mask = bool(flag)


@_command()
def glClearColor(ctx, r, g, b, a):
    ctx.clear_colour = tuple(min(max(float(v), 0.0), 1.0) for v in (r, g, b, a))


@_command()
def glClearDepth(ctx, d):
    ctx.clear_depth = min(max(float(d), 0.0), 1.0)


glClearDepthf = glClearDepth


@_command()
def glClear(ctx, mask):
    known = E["GL_COLOR_BUFFER_BIT"] | E["GL_DEPTH_BUFFER_BIT"] | E["GL_STENCIL_BUFFER_BIT"] | E["GL_ACCUM_BUFFER_BIT"]
    if mask & ~known:
        raise GLError(E["GL_INVALID_VALUE"])
    ctx.clear(mask)


@_command(listed=False)
def glFlush(ctx):
    ctx.flush()


@_command(listed=False)
def glFinish(ctx):
    ctx.flush()


def glGetError():
    """The first error since the last call (GL_NO_ERROR: none), and the flag cleared."""
    ctx = _ctx()
    if ctx.inside:  # not allowed between glBegin and glEnd: that is an error of its own, and 0
        ctx.record(E["GL_INVALID_OPERATION"])
        return 0
    code, ctx.error = ctx.error, 0
    return code


@_command()
def glHint(ctx, target, mode):
    if mode not in (E["GL_FASTEST"], E["GL_NICEST"], E["GL_DONT_CARE"]):
        raise GLError(E["GL_INVALID_ENUM"])


@_command()
def glPolygonMode(ctx, face, mode):
    if mode not in (E["GL_POINT"], E["GL_LINE"], E["GL_FILL"]):
        raise GLError(E["GL_INVALID_ENUM"])
    if mode != E["GL_FILL"]:
        ctx.warn("glPolygonMode(GL_LINE or GL_POINT) has no effect: shade fills polygons")


@_command()
def glLineWidth(ctx, width):
    if width <= 0:
        raise GLError(E["GL_INVALID_VALUE"])


@_command()
def glPointSize(ctx, size):
    if size <= 0:
        raise GLError(E["GL_INVALID_VALUE"])


@_command(listed=False)
def glPixelStorei(ctx, pname, param):
    pass


@_command()
def glDrawBuffer(ctx, mode):
    pass


@_command()
def glReadBuffer(ctx, mode):
    pass


# -- lighting --------------------------------------------------------------------------------------

def _values(params, n):
    a = np.asarray(params, np.float64).reshape(-1)
    if a.size < n:
        raise GLError(E["GL_INVALID_VALUE"])
    return tuple(float(x) for x in a[:n])


@_command()
def glLightfv(ctx, light, pname, params):
    i = light - E["GL_LIGHT0"]
    if not 0 <= i < _c.MAX_LIGHTS:
        raise GLError(E["GL_INVALID_ENUM"])
    l = ctx.lights[i]
    MV = ctx.stacks[E["GL_MODELVIEW"]][-1]
    if pname in (E["GL_AMBIENT"], E["GL_DIFFUSE"], E["GL_SPECULAR"]):
        v = _values(params, 4)
        setattr(l, {E["GL_AMBIENT"]: "ambient", E["GL_DIFFUSE"]: "diffuse", E["GL_SPECULAR"]: "specular"}[pname], v)
    elif pname == E["GL_POSITION"]:
        l.position = tuple(float(x) for x in MV @ np.array(_values(params, 4)))  # to eye space, now
    elif pname == E["GL_SPOT_DIRECTION"]:
        l.spot_direction = tuple(float(x) for x in MV[:3, :3] @ np.array(_values(params, 3)))
    elif pname == E["GL_SPOT_EXPONENT"]:
        e = _values(params, 1)[0]
        if not 0.0 <= e <= 128.0:
            raise GLError(E["GL_INVALID_VALUE"])
        l.exponent = e
    elif pname == E["GL_SPOT_CUTOFF"]:
        c = _values(params, 1)[0]
        if not (0.0 <= c <= 90.0 or c == 180.0):
            raise GLError(E["GL_INVALID_VALUE"])
        l.cutoff = c
    elif pname in (E["GL_CONSTANT_ATTENUATION"], E["GL_LINEAR_ATTENUATION"], E["GL_QUADRATIC_ATTENUATION"]):
        a = _values(params, 1)[0]
        if a < 0.0:
            raise GLError(E["GL_INVALID_VALUE"])
        k = (E["GL_CONSTANT_ATTENUATION"], E["GL_LINEAR_ATTENUATION"], E["GL_QUADRATIC_ATTENUATION"]).index(pname)
        att = list(l.attenuation)
        att[k] = a
        l.attenuation = tuple(att)
    else:
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.lights_version += 1


_SCALAR_PARAMS = (E["GL_SPOT_EXPONENT"], E["GL_SPOT_CUTOFF"], E["GL_CONSTANT_ATTENUATION"], E["GL_LINEAR_ATTENUATION"],
                  E["GL_QUADRATIC_ATTENUATION"])


def glLightf(light, pname, param):
    """glLightf / glLighti: the one-number parameters (spot exponent and cut-off, attenuations)."""
    if pname not in _SCALAR_PARAMS:
        _ctx().record(E["GL_INVALID_ENUM"])
        return
    glLightfv(light, pname, (param,))


glLightiv = glLightfv
glLighti = glLightf


def glLight(light, pname, params):
    """PyOpenGL's glLight: a number or a sequence."""
    glLightfv(light, pname, np.atleast_1d(np.asarray(params, np.float64)))


@_command()
def glLightModelfv(ctx, pname, params):
    if pname == E["GL_LIGHT_MODEL_AMBIENT"]:
        ctx.model_ambient = _values(params, 4)
    elif pname == E["GL_LIGHT_MODEL_LOCAL_VIEWER"]:
        ctx.local_viewer = _values(params, 1)[0] != 0.0
    elif pname == E["GL_LIGHT_MODEL_TWO_SIDE"]:
        ctx.two_side = _values(params, 1)[0] != 0.0
    elif pname == E.get("GL_LIGHT_MODEL_COLOR_CONTROL"):
        if _values(params, 1)[0] != E["GL_SINGLE_COLOR"]:
            ctx.warn("GL_SEPARATE_SPECULAR_COLOR has no effect: shade adds the specular term with the rest")
    else:
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.lights_version += 1


glLightModeliv = glLightModelfv


def glLightModelf(pname, param):
    glLightModelfv(pname, (param,))


glLightModeli = glLightModelf


def glLightModel(pname, params):
    glLightModelfv(pname, np.atleast_1d(np.asarray(params, np.float64)))


@_command(inside_ok=True)
def glMaterialfv(ctx, face, pname, params):
    faces = {E["GL_FRONT"]: (E["GL_FRONT"],), E["GL_BACK"]: (E["GL_BACK"],),
             E["GL_FRONT_AND_BACK"]: (E["GL_FRONT"], E["GL_BACK"])}.get(face)
    if faces is None:
        raise GLError(E["GL_INVALID_ENUM"])
    names = {E["GL_AMBIENT"]: ("ambient",), E["GL_DIFFUSE"]: ("diffuse",), E["GL_SPECULAR"]: ("specular",),
             E["GL_EMISSION"]: ("emission",), E["GL_AMBIENT_AND_DIFFUSE"]: ("ambient", "diffuse")}
    if pname == E["GL_SHININESS"]:
        s = _values(params, 1)[0]
        if not 0.0 <= s <= 128.0:
            raise GLError(E["GL_INVALID_VALUE"])
        for f in faces:
            ctx.materials[f].shininess = s
    elif pname in names:
        v = _values(params, 4)
        for f in faces:
            for n in names[pname]:
                setattr(ctx.materials[f], n, v)
    else:
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.material_changed()


glMaterialiv = glMaterialfv


def glMaterialf(face, pname, param):
    if pname != E["GL_SHININESS"]:
        _ctx().record(E["GL_INVALID_ENUM"])
        return
    glMaterialfv(face, pname, (param,))


glMateriali = glMaterialf


def glMaterial(face, pname, params):
    glMaterialfv(face, pname, np.atleast_1d(np.asarray(params, np.float64)))


@_command()
def glColorMaterial(ctx, face, mode):
    from .fixed import TRACK
    if face not in (E["GL_FRONT"], E["GL_BACK"], E["GL_FRONT_AND_BACK"]) or mode not in TRACK:
        raise GLError(E["GL_INVALID_ENUM"])
    if E["GL_COLOR_MATERIAL"] in ctx.enabled:
        _settle_colour_material(ctx)
    ctx.cm_face, ctx.cm_mode = face, mode
    ctx.material_changed()


# -- display lists ---------------------------------------------------------------------------------

@_command(listed=False)
def glGenLists(ctx, n):
    if n < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    if n == 0:
        return 0
    first = max(ctx.lists, default=0) + 1
    for i in range(first, first + n):
        ctx.lists[i] = []
    return first


@_command(listed=False)
def glIsList(ctx, n):
    return int(n in ctx.lists and ctx.lists[n] is not None)


@_command(listed=False)
def glDeleteLists(ctx, first, n):
    if n < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    for i in range(first, first + n):
        ctx.lists.pop(i, None)


@_command(listed=False)
def glNewList(ctx, n, mode):
    if n == 0:
        raise GLError(E["GL_INVALID_VALUE"])
    if mode not in (E["GL_COMPILE"], E["GL_COMPILE_AND_EXECUTE"]):
        raise GLError(E["GL_INVALID_ENUM"])
    if ctx.compiling is not None:
        raise GLError(E["GL_INVALID_OPERATION"])
    ctx.compiling = (n, mode, [], (ctx.attr, ctx.matver))
    ctx.set_normal(None)  # inside the list: the normal and colour the list itself gives, else the caller's
    ctx.set_colour(None)
    ctx.set_matver(None)


@_command(listed=False)
def glEndList(ctx):
    if ctx.compiling is None:
        raise GLError(E["GL_INVALID_OPERATION"])
    n, mode, ops, (attr, matver) = ctx.compiling
    if ctx.normal is not None or ctx.colour is not None:
        ops.append(("current", ctx.normal, ctx.colour))
    ctx.compiling = None
    ctx.put_attr(attr)
    ctx.matver = matver
    ctx.lists[n] = ops
    if mode == E["GL_COMPILE_AND_EXECUTE"]:
        _execute(ctx, n, 0)


def glCallList(n):
    ctx = _ctx()
    if ctx.compiling is not None:
        ctx.compiling[2].append(("list", n))
        ctx.set_normal(None)  # whatever the called list leaves
        ctx.set_colour(None)
        return
    _execute(ctx, n, 0)


def glCallLists(lists):
    for n in np.asarray(lists).reshape(-1):
        glCallList(int(n))


MAX_LIST_NESTING = 64  # GL_MAX_LIST_NESTING


def _execute(ctx, n, depth):
    """Replay display list n: its commands, and its primitives with the caller's current normal
    and colour where the list gives none (the arrays were made when the list was compiled)."""
    if depth >= MAX_LIST_NESTING:
        return
    for op in ctx.lists.get(n) or ():
        kind = op[0]
        if kind == "call":
            try:
                op[1](ctx, *op[2])
            except GLError as err:
                ctx.record(err.code)
        elif kind == "prim":  # NaN: the caller's normal or colour (the list gave none before)
            _, mode, A = op
            N, C = A[:, 4:7].copy(), A[:, 7:11].copy()
            N[np.isnan(N[:, 0])] = ctx.normal
            C[np.isnan(C[:, 0])] = ctx.colour
            ctx.draw(mode, A[:, :4], N, C, None, ctx.matver)
            if not np.isnan(A[-1, 4]):
                ctx.set_normal(A[-1, 4:7])
            if not np.isnan(A[-1, 7]):
                ctx.set_colour(A[-1, 7:11])
        elif kind == "arrays":
            _arrays(ctx, *op[1:])
        elif kind == "current":
            if op[1] is not None:
                ctx.set_normal(op[1])
            if op[2] is not None:
                ctx.set_colour(op[2])
        elif kind == "list":
            _execute(ctx, op[1], depth + 1)


# -- vertex arrays ---------------------------------------------------------------------------------

_CLIENT = (E["GL_VERTEX_ARRAY"], E["GL_NORMAL_ARRAY"], E["GL_COLOR_ARRAY"])


@_command(listed=False)
def glEnableClientState(ctx, array):
    if array not in ctx.arrays:
        if array in (E["GL_TEXTURE_COORD_ARRAY"], E["GL_INDEX_ARRAY"], E["GL_EDGE_FLAG_ARRAY"]):
            return
        raise GLError(E["GL_INVALID_ENUM"])
    ctx.arrays[array].enabled = True


@_command(listed=False)
def glDisableClientState(ctx, array):
    if array in ctx.arrays:
        ctx.arrays[array].enabled = False


_TYPES = {E["GL_FLOAT"]: np.float32, E["GL_DOUBLE"]: np.float64, E["GL_INT"]: np.int32, E["GL_SHORT"]: np.int16,
          E["GL_BYTE"]: np.int8, E["GL_UNSIGNED_BYTE"]: np.uint8, E["GL_UNSIGNED_SHORT"]: np.uint16,
          E["GL_UNSIGNED_INT"]: np.uint32}


def _rows(pointer, size, type_, stride):
    """A client array as float64 rows of `size` numbers (stride in bytes, 0: packed)."""
    if isinstance(pointer, (bytes, bytearray, memoryview)):
        a = np.frombuffer(pointer, _TYPES[type_])
    else:
        a = np.asarray(pointer, _TYPES[type_] if type_ in _TYPES else None)
    a = a.reshape(-1)
    step = stride // a.itemsize if stride else size
    if step < size:
        raise GLError(E["GL_INVALID_VALUE"])
    count = (a.size - size) // step + 1 if a.size >= size else 0
    return np.lib.stride_tricks.as_strided(a, (count, size), (step * a.itemsize, a.itemsize)).astype(np.float64)


@_command(listed=False)
def glVertexPointer(ctx, size, type_, stride, pointer):
    if size not in (2, 3, 4) or stride < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    if type_ not in (E["GL_SHORT"], E["GL_INT"], E["GL_FLOAT"], E["GL_DOUBLE"]):
        raise GLError(E["GL_INVALID_ENUM"])
    V = _rows(pointer, size, type_, stride)
    P = np.zeros((len(V), 4))
    P[:, 3] = 1.0
    P[:, :size] = V
    ctx.arrays[E["GL_VERTEX_ARRAY"]].data = P


@_command(listed=False)
def glNormalPointer(ctx, type_, stride, pointer):
    if type_ not in (E["GL_BYTE"], E["GL_SHORT"], E["GL_INT"], E["GL_FLOAT"], E["GL_DOUBLE"]):
        raise GLError(E["GL_INVALID_ENUM"])
    N = _rows(pointer, 3, type_, stride)
    if type_ in (E["GL_BYTE"], E["GL_SHORT"], E["GL_INT"]):
        bits = {E["GL_BYTE"]: 8, E["GL_SHORT"]: 16, E["GL_INT"]: 32}[type_]
        N = (2.0 * N + 1.0) / ((1 << bits) - 1)
    ctx.arrays[E["GL_NORMAL_ARRAY"]].data = N


@_command(listed=False)
def glColorPointer(ctx, size, type_, stride, pointer):
    if size not in (3, 4) or stride < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    if type_ not in _TYPES:
        raise GLError(E["GL_INVALID_ENUM"])
    C = _rows(pointer, size, type_, stride)
    kind = np.dtype(_TYPES[type_])
    if kind.kind == "u":
        C = C / float(np.iinfo(kind).max)
    elif kind.kind == "i":
        C = (2.0 * C + 1.0) / (2.0 ** (8 * kind.itemsize) - 1)
    if size == 3:
        C = np.hstack([C, np.ones((len(C), 1))])
    ctx.arrays[E["GL_COLOR_ARRAY"]].data = C


def glVertexPointerf(pointer):
    a = np.asarray(pointer, np.float32)
    glVertexPointer(a.shape[-1] if a.ndim > 1 else 3, E["GL_FLOAT"], 0, a)


def glVertexPointerd(pointer):
    a = np.asarray(pointer, np.float64)
    glVertexPointer(a.shape[-1] if a.ndim > 1 else 3, E["GL_DOUBLE"], 0, a)


def glNormalPointerf(pointer):
    glNormalPointer(E["GL_FLOAT"], 0, np.asarray(pointer, np.float32))


def glNormalPointerd(pointer):
    glNormalPointer(E["GL_DOUBLE"], 0, np.asarray(pointer, np.float64))


def glColorPointerf(pointer):
    a = np.asarray(pointer, np.float32)
    glColorPointer(a.shape[-1] if a.ndim > 1 else 3, E["GL_FLOAT"], 0, a)


def glColorPointerd(pointer):
    a = np.asarray(pointer, np.float64)
    glColorPointer(a.shape[-1] if a.ndim > 1 else 3, E["GL_DOUBLE"], 0, a)


def _draw_arrays(ctx, mode, index):
    """The enabled client arrays at `index` as one primitive (recorded into a display list being
    compiled, as GL dereferences the arrays then)."""
    if mode not in _c.PRIMITIVES:
        raise GLError(E["GL_INVALID_ENUM"])
    va, na, ca = (ctx.arrays[a] for a in _CLIENT)
    if not va.enabled or va.data is None or len(index) == 0:
        return
    lo, hi = int(index.min()), int(index.max())
    if lo < 0 or hi >= len(va.data):
        raise GLError(E["GL_INVALID_VALUE"])  # (GL reads out of bounds; shade refuses)
    for a in (na, ca):
        if a.enabled and a.data is not None and len(a.data) <= hi:
            raise GLError(E["GL_INVALID_VALUE"])
    used = slice(lo, hi + 1)  # the arrays' rows the primitive uses, each lit once
    P = va.data[used]
    N = na.data[used] if na.enabled and na.data is not None else None
    C = ca.data[used] if ca.enabled and ca.data is not None else None
    index = index - lo
    if ctx.compiling is not None:
        ctx.compiling[2].append(("arrays", mode, P, N, C, index))
        return
    _arrays(ctx, mode, P, N, C, index)


def _arrays(ctx, mode, P, N, C, index=None):
    """Draw arrays with the current normal and colour where none is given; GL leaves them as the
    arrays have them at the last vertex drawn."""
    n = len(P)
    ctx.draw(mode, P, np.broadcast_to(ctx.normal, (n, 3)) if N is None else N,
             np.broadcast_to(ctx.colour, (n, 4)) if C is None else C, None, ctx.matver, index)
    last = n - 1 if index is None else int(index[-1])
    if N is not None and n:
        ctx.set_normal(N[last])
    if C is not None and n:
        ctx.set_colour(C[last])


@_command(listed=False)
def glDrawArrays(ctx, mode, first, count):
    if count < 0 or first < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    _draw_arrays(ctx, mode, np.arange(first, first + count))


@_command(listed=False)
def glDrawElements(ctx, mode, count, type_, indices):
    if count < 0:
        raise GLError(E["GL_INVALID_VALUE"])
    if type_ not in (E["GL_UNSIGNED_BYTE"], E["GL_UNSIGNED_SHORT"], E["GL_UNSIGNED_INT"]):
        raise GLError(E["GL_INVALID_ENUM"])
    idx = np.asarray(indices).reshape(-1).astype(np.int64)[:count]
    _draw_arrays(ctx, mode, idx)


def glDrawElementsui(mode, indices):
    idx = np.asarray(indices, np.uint32).reshape(-1)
    glDrawElements(mode, len(idx), E["GL_UNSIGNED_INT"], idx)


glDrawElementsus = glDrawElementsub = glDrawElementsui


# -- queries ---------------------------------------------------------------------------------------

def _get(ctx, pname):
    MV = E["GL_MODELVIEW"]
    matrices = {E["GL_MODELVIEW_MATRIX"]: MV, E["GL_PROJECTION_MATRIX"]: E["GL_PROJECTION"],
                E["GL_TEXTURE_MATRIX"]: E["GL_TEXTURE"]}
    if pname in matrices:
        return ctx.stacks[matrices[pname]][-1].T.copy()  # PyOpenGL's layout: row i is column i
    if pname in _c.CAPS or pname in _c.IGNORED_CAPS:
        return float(pname in ctx.enabled)
    depth = {E["GL_MODELVIEW_STACK_DEPTH"]: MV, E["GL_PROJECTION_STACK_DEPTH"]: E["GL_PROJECTION"],
             E["GL_TEXTURE_STACK_DEPTH"]: E["GL_TEXTURE"]}
    if pname in depth:
        return float(len(ctx.stacks[depth[pname]]))
    values = {
        E["GL_VIEWPORT"]: ctx.viewport, E["GL_CURRENT_COLOR"]: ctx.colour, E["GL_CURRENT_NORMAL"]: ctx.normal,
        E["GL_COLOR_CLEAR_VALUE"]: ctx.clear_colour, E["GL_DEPTH_CLEAR_VALUE"]: ctx.clear_depth,
        E["GL_LIGHT_MODEL_AMBIENT"]: ctx.model_ambient, E["GL_LIGHT_MODEL_LOCAL_VIEWER"]: float(ctx.local_viewer),
        E["GL_LIGHT_MODEL_TWO_SIDE"]: float(ctx.two_side), E["GL_MATRIX_MODE"]: ctx.matrix_mode,
        E["GL_MAX_MODELVIEW_STACK_DEPTH"]: _c.MAX_STACK, E["GL_MAX_PROJECTION_STACK_DEPTH"]: _c.MAX_STACK,
        E["GL_MAX_TEXTURE_STACK_DEPTH"]: _c.MAX_STACK, E["GL_MAX_LIGHTS"]: _c.MAX_LIGHTS,
        E["GL_SHADE_MODEL"]: ctx.shade_model, E["GL_DEPTH_FUNC"]: ctx.depth_func, E["GL_CULL_FACE_MODE"]: ctx.cull,
        E["GL_FRONT_FACE"]: ctx.front, E["GL_DEPTH_WRITEMASK"]: float(ctx.depth_mask),
        E["GL_MAX_VIEWPORT_DIMS"]: (_c.MAX_VIEWPORT, _c.MAX_VIEWPORT), E["GL_MAX_LIST_NESTING"]: MAX_LIST_NESTING,
        E["GL_COLOR_MATERIAL_FACE"]: ctx.cm_face, E["GL_COLOR_MATERIAL_PARAMETER"]: ctx.cm_mode,
        E["GL_LIST_INDEX"]: 0 if ctx.compiling is None else ctx.compiling[0],
        E["GL_RED_BITS"]: 8, E["GL_GREEN_BITS"]: 8, E["GL_BLUE_BITS"]: 8, E["GL_ALPHA_BITS"]: 8,
        E["GL_DEPTH_BITS"]: 24,
    }
    if pname not in values:
        raise GLError(E["GL_INVALID_ENUM"])
    return values[pname]


def _getter(dtype, name):
    def get(pname):
        ctx = _ctx()
        if ctx.inside:
            ctx.record(E["GL_INVALID_OPERATION"])
            return None
        try:
            v = _get(ctx, pname)
        except GLError as err:
            ctx.record(err.code)
            return None
        a = np.asarray(v, np.float64)
        if dtype is np.bool_:
            a = a != 0
        a = a.astype(dtype)
        return a[()] if a.ndim == 0 else a
    get.__name__ = name
    get.__doc__ = (f"{name}(pname): PyOpenGL's return (a number, or an array; a matrix as a 4 x 4 whose row i "
                   "is column i).")
    return get


glGetFloatv = _getter(np.float32, "glGetFloatv")
glGetDoublev = _getter(np.float64, "glGetDoublev")
glGetIntegerv = _getter(np.int32, "glGetIntegerv")
glGetBooleanv = _getter(np.bool_, "glGetBooleanv")
glGetFloat, glGetDouble, glGetInteger, glGetBoolean = glGetFloatv, glGetDoublev, glGetIntegerv, glGetBooleanv


def glGetString(name):
    from .. import __version__
    strings = {E["GL_VENDOR"]: "shade", E["GL_RENDERER"]: "shade (CPU scan-line kernels)",
               E["GL_VERSION"]: f"1.5 shade {__version__}", E["GL_EXTENSIONS"]: "GL_WIN_phong_shading"}
    if name not in strings:
        _ctx().record(E["GL_INVALID_ENUM"])
        return None
    return strings[name].encode()


_FORMATS = {E["GL_RGB"]: (0, 1, 2), E["GL_RGBA"]: (0, 1, 2, 3), E["GL_RED"]: (0,), E["GL_GREEN"]: (1,),
            E["GL_BLUE"]: (2,), E["GL_ALPHA"]: (3,)}


def glReadPixels(x, y, width, height, format, type, array=None):  # noqa: A002 (GL's names)
    """The pixels of the window rectangle from (x, y) (bottom-left origin, GL's), as PyOpenGL
    returns them: bytes for GL_UNSIGNED_BYTE, else an array of shape (width, height[, components])
    holding the rows bottom first. The colour buffer is 8 bits per channel: GL_FLOAT gives c / 255."""
    ctx = _ctx()
    if ctx.inside:
        ctx.record(E["GL_INVALID_OPERATION"])
        return None
    if width < 0 or height < 0:
        ctx.record(E["GL_INVALID_VALUE"])
        return None
    if (format not in _FORMATS and format != E["GL_DEPTH_COMPONENT"]) or type not in (E["GL_UNSIGNED_BYTE"],
                                                                                     E["GL_FLOAT"]):
        ctx.record(E["GL_INVALID_ENUM"])
        return None
    ctx.flush()
    H, W = ctx.height, ctx.width
    out = np.zeros((height, width, 4), np.float64)
    x0, x1, y0, y1 = max(x, 0), min(x + width, W), max(y, 0), min(y + height, H)
    if x0 < x1 and y0 < y1:
        rows = slice(H - y0 - 1, H - y1 - 1 if H - y1 - 1 >= 0 else None, -1)  # bottom row first
        region = (slice(y0 - y, y1 - y), slice(x0 - x, x1 - x))
        if format == E["GL_DEPTH_COMPONENT"]:
            out[region + (0,)] = ctx.depth[rows, x0:x1]
        else:
            rgb8 = np.rint(np.clip(ctx.color[rows, x0:x1], 0.0, 1.0) * 255.0)
            out[region + (slice(0, 3),)] = rgb8 / 255.0
            out[region + (3,)] = np.where(ctx._mask[rows, x0:x1], 1.0, ctx.clear_colour[3])
    picked = out[..., :1] if format == E["GL_DEPTH_COMPONENT"] else out[..., list(_FORMATS[format])]
    if type == E["GL_UNSIGNED_BYTE"]:
        return np.rint(picked * 255.0).astype(np.uint8).tobytes()
    a = picked.astype(np.float32).reshape(width, height, picked.shape[-1]) if width * height else picked
    return a[..., 0] if a.shape[-1] == 1 else a


# -- the rest of GL: named, and refused when called -------------------------------------------------

def _refuse(name):
    def missing(*args, **kwargs):
        raise NotImplementedGL(f"shade.gl does not implement {name}")
    missing.__name__ = name
    missing.__doc__ = f"{name}: outside shade.gl's subset (raises NotImplementedGL)."
    return missing


_TEXT = ("glRasterPos2f", "glRasterPos2i", "glRasterPos2d", "glRasterPos3f", "glRasterPos3d", "glRasterPos2fv",
         "glRasterPos3fv", "glWindowPos2i", "glWindowPos2f", "glTexCoord2f", "glTexCoord2d", "glTexCoord2fv",
         "glTexCoord1f", "glTexCoord3f", "glEdgeFlag", "glLoadName", "glPushName", "glPopName", "glInitNames")


def _skip(name):
    def skipped(*args):
        ctx = _ctx()
        ctx.warn(f"{name} has no effect: shade draws no text, textures or selection names")
    skipped.__name__ = name
    return skipped


for _name in _TEXT:
    if _name not in globals():
        globals()[_name] = _skip(_name)
for _name in _FUNCTIONS:
    if _name not in globals():
        globals()[_name] = _refuse(_name)

__all__ = sorted(n for n in globals() if n.startswith(("gl", "GL_")) and not n.startswith("_")) + [
    "Context", "GLError", "NotImplementedGL"]
