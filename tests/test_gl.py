"""shade.gl: OpenGL 1.x's fixed-function semantics, each against hand-computed values.

The scenes are small orthographic ones (glOrtho(-1, 1, -1, 1, -1, 1) over a W x H context, so
pixel (row r, column c) of the image is at x = -1 + (c + 0.5) 2/W, y = 1 - (r + 0.5) 2/H); colours
are read from the context's float colour buffer (ctx.color, top row first) unless a test is about
the 8-bit readback. The expected values follow the GL specification's formulas, written out here.
"""
import math

import numpy as np
import pytest

import shade.gl as g
import shade.glu as glu
from shade.gl import Context

W = H = 16


def scene(w=W, h=H, lit=False, smooth=True):
    ctx = Context(w, h)
    g.glMatrixMode(g.GL_PROJECTION)
    g.glLoadIdentity()
    g.glOrtho(-1, 1, -1, 1, -1, 1)
    g.glMatrixMode(g.GL_MODELVIEW)
    g.glLoadIdentity()
    g.glShadeModel(g.GL_SMOOTH if smooth else g.GL_FLAT)
    if lit:
        g.glEnable(g.GL_LIGHTING)
        g.glEnable(g.GL_LIGHT0)
        g.glLightModelfv(g.GL_LIGHT_MODEL_AMBIENT, (0, 0, 0, 1))
        g.glMaterialfv(g.GL_FRONT_AND_BACK, g.GL_AMBIENT, (0, 0, 0, 1))
        g.glMaterialfv(g.GL_FRONT_AND_BACK, g.GL_DIFFUSE, (1, 1, 1, 1))
    return ctx


def pixel_xy(r, c, w=W, h=H):
    return -1 + (c + 0.5) * 2 / w, 1 - (r + 0.5) * 2 / h


def quad(z=0.0, normal=None, colours=None, extent=1.0):
    """A CCW square over [-extent, extent]^2 at z, with one normal or one colour per corner."""
    corners = [(-extent, -extent), (extent, -extent), (extent, extent), (-extent, extent)]
    g.glBegin(g.GL_QUADS)
    for k, (x, y) in enumerate(corners):
        if normal is not None:
            g.glNormal3f(*(normal[k] if np.ndim(normal) == 2 else normal))
        if colours is not None:
            g.glColor3f(*colours[k])
        g.glVertex3f(x, y, z)
    g.glEnd()


def flat_triangle_at(P, N, size=0.5):
    """A flat-shaded CCW triangle whose provoking (third) vertex is at P with normal N, the first two
    far enough away to cover the image's centre: its colour is P's, lit with N."""
    g.glShadeModel(g.GL_FLAT)
    g.glBegin(g.GL_TRIANGLES)
    g.glNormal3f(0, 0, 1)
    g.glVertex3f(-1, -1, P[2])
    g.glVertex3f(1, -1, P[2])
    g.glNormal3f(*N)
    g.glVertex3f(*P)
    g.glEnd()


def centre(ctx):
    ctx.flush()
    return ctx.color[ctx.height * 3 // 4, ctx.width // 2].astype(np.float64)  # inside the triangle above


# -- primitives: provoking vertices, splits ---------------------------------------------------------

COLOURS = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1), (0.5, 0.5, 0.5), (0.25, 0.75, 0.5)]


def draw_flat(mode, vertices):
    scene(32, 32, smooth=False)
    g.glBegin(mode)
    for k, v in enumerate(vertices):
        g.glColor3f(*COLOURS[k])
        g.glVertex2f(*v)
    g.glEnd()
    ctx = g.current()
    ctx.flush()
    return ctx


def colour_at(ctx, x, y):
    """The colour at the pixel whose centre is nearest (x, y)."""
    ctx.flush()
    c = min(ctx.width - 1, int((x + 1) / 2 * ctx.width))
    r = min(ctx.height - 1, int((1 - y) / 2 * ctx.height))
    return tuple(float(v) for v in ctx.color[r, c])


@pytest.mark.parametrize("mode, vertices, probes", [
    # (a point inside each triangle, the colour index of its provoking vertex)
    (g.GL_TRIANGLES, [(-1, -1), (0, -1), (-1, 0), (0, 0), (1, 0), (0, 1)], [((-0.7, -0.7), 2), ((0.3, 0.3), 5)]),
    (g.GL_TRIANGLE_STRIP, [(-1, -1), (-1, 1), (0, -1), (0, 1), (1, -1)],
     [((-0.8, -0.2), 2), ((-0.2, 0.6), 3), ((0.2, -0.6), 4)]),
    (g.GL_TRIANGLE_FAN, [(-1, -1), (1, -1), (1, 0), (0, 1)], [((0.6, -0.6), 2), ((0.3, 0.2), 3)]),
    (g.GL_QUADS, [(-1, -1), (0, -1), (0, 0), (-1, 0), (0, 0), (1, 0), (1, 1), (0, 1)],
     [((-0.3, -0.8), 3), ((-0.8, -0.3), 3), ((0.7, 0.2), 7), ((0.2, 0.7), 7)]),
    (g.GL_QUAD_STRIP, [(-1, -1), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 1)],
     [((-0.5, -0.8), 3), ((-0.5, 0.8), 3), ((0.5, -0.8), 5), ((0.5, 0.8), 5)]),
    (g.GL_POLYGON, [(-1, -1), (1, -1), (1, 1), (-1, 1), (-1.0, 0.0)], [((0.5, -0.5), 0), ((-0.5, 0.5), 0)]),
])
def test_flat_takes_the_provoking_vertex_of_every_primitive_kind(mode, vertices, probes):
    ctx = draw_flat(mode, vertices)
    for (x, y), k in probes:
        assert colour_at(ctx, x, y) == COLOURS[k], (mode, x, y)


def test_a_quad_is_split_along_its_first_and_third_vertices_as_mesa_does():
    """Smooth colours red, green, blue, white at a square's corners: on the diagonal v0-v2 the
    colour is the mean of red and blue, not of green and white (measured on llvmpipe)."""
    scene(32, 32)
    quad(colours=[(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)])
    r, gg, b = colour_at(g.current(), 0.03, 0.03)
    assert gg < 0.1 and abs(r - 0.5) < 0.1 and abs(b - 0.5) < 0.1


def test_points_and_lines_are_skipped_with_one_warning(capsys):
    ctx = scene()
    ctx.stderr = __import__("sys").stderr
    for mode in (g.GL_POINTS, g.GL_LINES, g.GL_LINE_STRIP):
        g.glBegin(mode)
        g.glVertex2f(0, 0)
        g.glVertex2f(1, 1)
        g.glEnd()
    ctx.flush()
    assert not ctx.color.any() and g.glGetError() == g.GL_NO_ERROR
    assert capsys.readouterr().err.count("points and lines are skipped") == 1


# -- the lighting equation -------------------------------------------------------------------------

def test_the_defaults_light_a_face_toward_the_viewer_at_0_84():
    """LIGHT0 at (0, 0, 1, 0), white; material ambient 0.2, diffuse 0.8; global ambient 0.2:
    0.2 x 0.2 + 0.8 x 1 x N.L (N = L = +z) = 0.84 in every channel, 214 in 8 bits."""
    ctx = Context(W, H)
    g.glEnable(g.GL_LIGHTING)
    g.glEnable(g.GL_LIGHT0)
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    assert np.allclose(centre(ctx), 0.84, atol=1e-6)
    assert ctx.image()[H * 3 // 4, W // 2].tolist() == [214, 214, 214]


def test_specular_uses_the_half_vector_of_the_infinite_viewer():
    """ks = 1, shininess 10, light toward (0, 1, 1)/sqrt2, N = +z, V = +z: H = normalize(L + V),
    N.H = cos(22.5 deg); colour = kd N.L + (N.H)^10."""
    ctx = scene(lit=True)
    g.glMaterialfv(g.GL_FRONT, g.GL_DIFFUSE, (0.5, 0.5, 0.5, 1))
    g.glMaterialfv(g.GL_FRONT, g.GL_SPECULAR, (1, 1, 1, 1))
    g.glMaterialf(g.GL_FRONT, g.GL_SHININESS, 10)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 1, 1, 0))
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    NL = 1 / math.sqrt(2)
    NH = math.cos(math.radians(22.5))
    assert np.allclose(centre(ctx), 0.5 * NL + NH ** 10, atol=1e-6)


def test_a_light_given_under_a_rotated_modelview_is_fixed_in_eye_space_then():
    """glRotatef(90, 0, 1, 0) then GL_POSITION (0, 0, 1, 0): the light lies along eye +x. A normal
    (0.6, 0, 0.8) drawn later under the identity gets N.L = 0.6 (0.8 without the rotation)."""
    ctx = scene(lit=True)
    g.glPushMatrix()
    g.glRotatef(90, 0, 1, 0)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 0, 1, 0))
    g.glPopMatrix()
    flat_triangle_at((0, 0.5, 0), (0.6, 0, 0.8))
    assert np.allclose(centre(ctx), 0.6, atol=1e-6)
    g.glLoadIdentity()
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 0, 1, 0))
    g.glClear(g.GL_COLOR_BUFFER_BIT)
    flat_triangle_at((0, 0.5, 0), (0.6, 0, 0.8))
    assert np.allclose(centre(ctx), 0.8, atol=1e-6)


@pytest.mark.parametrize("enable, expected", [
    (None, 1 / 3),                                  # Ne = (0, 1/3, 0): N.L = 1/3, the stretched normal
    (g.GL_NORMALIZE, 1.0),                          # made unit again
    (g.GL_RESCALE_NORMAL, 1 / 3),                   # f = 1 / |third row of M^-1| = 1: no help for a non-uniform scale
])
def test_a_normal_under_a_non_uniform_scale(enable, expected):
    """glScalef(1, 3, 1), normal (0, 1, 0), light along eye +y: Ne = N M^-1 = (0, 1/3, 0)."""
    ctx = scene(lit=True)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 1, 0, 0))
    if enable is not None:
        g.glEnable(enable)
    g.glScalef(1, 3, 1)
    flat_triangle_at((0, 0.2, 0), (0, 1, 0))
    assert np.allclose(centre(ctx), expected, atol=1e-6)


@pytest.mark.parametrize("enable, expected", [(None, 0.5), (g.GL_NORMALIZE, 1.0), (g.GL_RESCALE_NORMAL, 1.0)])
def test_a_normal_under_a_uniform_scale(enable, expected):
    """glScalef(2, 2, 2), normal (0, 0, 1), light along +z: Ne = N / 2, so N.L = 1/2 unless
    GL_NORMALIZE or GL_RESCALE_NORMAL (f = 2) restores it."""
    ctx = scene(lit=True)
    if enable is not None:
        g.glEnable(enable)
    g.glScalef(2, 2, 2)
    flat_triangle_at((0, 0.25, 0), (0, 0, 1))
    assert np.allclose(centre(ctx), expected, atol=1e-6)


def test_attenuation_is_gls_unclamped_one_over_a0_a1d_a2d2():
    """A point light at eye (0, 0, 2): d = 2 from the origin. Constant 0.5, linear 0.25,
    quadratic 0.125: fatt = 1 / 1.5. Constant 0.25 alone: fatt = 4, not clamped to 1 (kd 0.2: 0.8)."""
    ctx = scene(lit=True)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 0, 2, 1))
    g.glLightf(g.GL_LIGHT0, g.GL_CONSTANT_ATTENUATION, 0.5)
    g.glLightf(g.GL_LIGHT0, g.GL_LINEAR_ATTENUATION, 0.25)
    g.glLightf(g.GL_LIGHT0, g.GL_QUADRATIC_ATTENUATION, 0.125)
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    L = np.array([0, -0.5, 2]) / np.linalg.norm([0, -0.5, 2])  # toward the light from P = (0, 0.5, 0)
    d = np.linalg.norm([0, -0.5, 2])
    assert np.allclose(centre(ctx), L[2] / (0.5 + 0.25 * d + 0.125 * d * d), atol=1e-6)
    g.glLightf(g.GL_LIGHT0, g.GL_CONSTANT_ATTENUATION, 0.25)
    g.glLightf(g.GL_LIGHT0, g.GL_LINEAR_ATTENUATION, 0.0)
    g.glLightf(g.GL_LIGHT0, g.GL_QUADRATIC_ATTENUATION, 0.0)
    g.glMaterialfv(g.GL_FRONT, g.GL_DIFFUSE, (0.2, 0.2, 0.2, 1))
    g.glClear(g.GL_COLOR_BUFFER_BIT)
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    assert np.allclose(centre(ctx), 4 * 0.2 * L[2], atol=1e-6)


def test_spot_cutoff_and_exponent_per_vertex():
    """A spot at eye (0, 0, 1) aimed down -z, cut-off 30 deg, exponent 4: at P = (0, 0.5, 0),
    -L.D = 1 / |P - light| = cos 26.57 deg (inside): spot = (-L.D)^4, N.L = -L.D too; at
    P = (0, 0.7, 0), 35 deg: outside, black."""
    ctx = scene(lit=True)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 0, 1, 1))
    g.glLightfv(g.GL_LIGHT0, g.GL_SPOT_DIRECTION, (0, 0, -1))
    g.glLightf(g.GL_LIGHT0, g.GL_SPOT_CUTOFF, 30)
    g.glLightf(g.GL_LIGHT0, g.GL_SPOT_EXPONENT, 4)
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    c = 1 / math.sqrt(1 + 0.25)
    assert np.allclose(centre(ctx), c ** 4 * c, atol=1e-6)
    g.glClear(g.GL_COLOR_BUFFER_BIT)
    flat_triangle_at((0, 0.7, 0), (0, 0, 1))
    assert np.allclose(centre(ctx), 0.0)


def test_two_sided_lighting_takes_the_back_material_and_the_flipped_normal():
    """A clockwise (back-facing) triangle with normal (0, 0, -1), lit from +z: one-sided it gets
    the front material and N.L < 0 (ambient only); two-sided the back material (green) with
    N = +z, N.L = 1."""
    ctx = scene(lit=True)
    g.glLightModelfv(g.GL_LIGHT_MODEL_AMBIENT, (0.5, 0.5, 0.5, 1))
    g.glMaterialfv(g.GL_FRONT, g.GL_AMBIENT, (0.2, 0, 0, 1))
    g.glMaterialfv(g.GL_FRONT, g.GL_DIFFUSE, (1, 0, 0, 1))
    g.glMaterialfv(g.GL_BACK, g.GL_AMBIENT, (0, 0.2, 0, 1))
    g.glMaterialfv(g.GL_BACK, g.GL_DIFFUSE, (0, 0.6, 0, 1))

    def back_triangle():
        g.glShadeModel(g.GL_FLAT)
        g.glBegin(g.GL_TRIANGLES)
        g.glNormal3f(0, 0, -1)
        for x, y in ((-1, -1), (0, 1), (1, -1)):  # clockwise in the window
            g.glVertex3f(x, y, 0)
        g.glEnd()

    back_triangle()
    assert np.allclose(centre(ctx), (0.1, 0, 0), atol=1e-6)  # front ambient x global ambient
    g.glLightModeli(g.GL_LIGHT_MODEL_TWO_SIDE, g.GL_TRUE)
    g.glClear(g.GL_COLOR_BUFFER_BIT)
    back_triangle()
    assert np.allclose(centre(ctx), (0, 0.1 + 0.6, 0), atol=1e-6)


@pytest.mark.parametrize("mode, expected", [
    (g.GL_AMBIENT_AND_DIFFUSE, lambda c: 0.5 * c + 0.5 * c),   # ka = kd = colour
    (g.GL_DIFFUSE, lambda c: 0.5 * 0.2 + 0.5 * c),            # ka stays the material's 0.2
    (g.GL_EMISSION, lambda c: c + 0.5 * 0.2 + 0.5 * 0.8),      # ke = colour, ka 0.2, kd 0.8
])
def test_colour_material_tracks_gl_color(mode, expected):
    """Global ambient 0.5, light along N.L = 0.5: the colour glColorMaterial names follows glColor."""
    ctx = Context(W, H)
    g.glEnable(g.GL_LIGHTING)
    g.glEnable(g.GL_LIGHT0)
    g.glLightModelfv(g.GL_LIGHT_MODEL_AMBIENT, (0.5, 0.5, 0.5, 1))
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, math.sqrt(3) / 2, 0.5, 0))
    g.glColorMaterial(g.GL_FRONT, mode)
    g.glEnable(g.GL_COLOR_MATERIAL)
    colour = np.array([0.1, 0.4, 0.6])
    g.glColor3f(*colour)
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    assert np.allclose(centre(ctx), np.minimum(expected(colour), 1.0), atol=1e-6)


def test_colour_material_keeps_the_last_colour_when_switched_off():
    ctx = scene(lit=True)
    g.glColorMaterial(g.GL_FRONT_AND_BACK, g.GL_DIFFUSE)
    g.glEnable(g.GL_COLOR_MATERIAL)
    g.glColor3f(0.25, 0.5, 0.75)
    g.glDisable(g.GL_COLOR_MATERIAL)
    g.glColor3f(1, 0, 0)  # no longer the material's
    flat_triangle_at((0, 0.5, 0), (0, 0, 1))
    assert np.allclose(centre(ctx), (0.25, 0.5, 0.75), atol=1e-6)


def test_lit_colours_are_clamped_per_vertex_before_smooth_interpolation():
    """Emission 2 at the left corners (set by glMaterial between the vertices), 0 at the right:
    clamped to 1 at each vertex, then interpolated: (1 - x) / 2 across, not min(1, 1 - x)."""
    ctx = scene(lit=True)
    g.glDisable(g.GL_LIGHT0)
    g.glBegin(g.GL_QUADS)
    for x, y, e in ((-1, -1, 2.0), (1, -1, 0.0), (1, 1, 0.0), (-1, 1, 2.0)):
        g.glMaterialfv(g.GL_FRONT, g.GL_EMISSION, (e, e, e, 1))
        g.glVertex3f(x, y, 0)
    g.glEnd()
    ctx.flush()
    xs = np.array([pixel_xy(0, c)[0] for c in range(W)])
    assert np.allclose(ctx.color[H // 2, :, 0], (1 - xs) / 2, atol=1e-6)


# -- Phong, per pixel --------------------------------------------------------------------------------

def gl_pixel(P, N, kd, ks, ns, light, Vlocal=False):
    """The GL equation at one point, for one positional or directional light (no ambient)."""
    N = N / np.linalg.norm(N)
    pos = np.asarray(light, float)
    L = pos[:3] - P if pos[3] else pos[:3]
    d = np.linalg.norm(L)
    L = L / d
    V = -P / np.linalg.norm(P) if Vlocal else np.array([0, 0, 1.0])
    Hh = (L + V) / np.linalg.norm(L + V)
    NL = max(N @ L, 0)
    s = max(N @ Hh, 0) ** ns if NL > 0 else 0.0
    return np.clip(kd * NL + ks * s, 0, 1)


def test_phong_win_lights_every_pixel_with_the_interpolated_renormalised_normal():
    """GL_PHONG_WIN: the corners' normals (+-0.6, 0, 0.8) interpolate linearly across the square
    (orthographic: screen-linear is perspective-correct), renormalised at each pixel centre and
    lit there with the GL equation (point light, Blinn), to float32 precision."""
    ctx = scene(lit=True)
    g.glShadeModel(g.GL_PHONG_WIN)
    g.glMaterialfv(g.GL_FRONT, g.GL_DIFFUSE, (0.5, 0.5, 0.5, 1))
    g.glMaterialfv(g.GL_FRONT, g.GL_SPECULAR, (0.5, 0.5, 0.5, 1))
    g.glMaterialf(g.GL_FRONT, g.GL_SHININESS, 20)
    light = (0.3, 0.4, 1.5, 1)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, light)
    quad(normal=[(-0.6, 0, 0.8), (0.6, 0, 0.8), (0.6, 0, 0.8), (-0.6, 0, 0.8)])
    ctx.flush()
    for r, c in ((3, 3), (8, 8), (12, 5), (1, 14)):
        x, y = pixel_xy(r, c)
        N = np.array([-0.6 + 1.2 * (x + 1) / 2, 0, 0.8])
        expected = gl_pixel(np.array([x, y, 0.0]), N, 0.5, 0.5, 20, light)
        assert np.allclose(ctx.color[r, c], expected, atol=2 ** -16), (r, c)


def test_phong_win_evaluates_the_spot_at_every_pixel():
    """The spot of test_spot_cutoff_and_exponent_per_vertex over a square: each pixel lit or dark by
    its own angle (the cone's edge is a circle of radius tan 30 deg), spot^4 N.L inside."""
    ctx = scene(32, 32, lit=True)
    g.glShadeModel(g.GL_PHONG_WIN)
    g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (0, 0, 1, 1))
    g.glLightfv(g.GL_LIGHT0, g.GL_SPOT_DIRECTION, (0, 0, -1))
    g.glLightf(g.GL_LIGHT0, g.GL_SPOT_CUTOFF, 30)
    g.glLightf(g.GL_LIGHT0, g.GL_SPOT_EXPONENT, 4)
    quad(normal=(0, 0, 1))
    ctx.flush()
    for r in range(32):
        for c in range(32):
            x, y = pixel_xy(r, c, 32, 32)
            cos = 1 / math.sqrt(1 + x * x + y * y)
            if abs(cos - math.cos(math.radians(30))) < 1e-4:
                continue  # on the cone's edge: float32 decides
            expected = cos ** 5 if cos >= math.cos(math.radians(30)) else 0.0
            assert abs(ctx.color[r, c, 0] - expected) < 2 ** -16, (r, c)


def test_phong_win_interpolates_the_colour_material():
    """Colour material (ambient and diffuse) with red and blue corners: each pixel's kd is the
    interpolated colour, lit by a light along +z (N.L = 1): the colour itself."""
    ctx = scene(lit=True)
    g.glShadeModel(g.GL_PHONG_WIN)
    g.glEnable(g.GL_COLOR_MATERIAL)
    quad(normal=(0, 0, 1), colours=[(1, 0, 0), (0, 0, 1), (0, 0, 1), (1, 0, 0)])
    ctx.flush()
    xs = np.array([pixel_xy(0, c)[0] for c in range(W)])
    t = (xs + 1) / 2
    assert np.allclose(ctx.color[H // 2, :, 0], 1 - t, atol=1e-6)
    assert np.allclose(ctx.color[H // 2, :, 2], t, atol=1e-6)


def test_mode_override_turns_every_shade_model_into_the_one_asked_for():
    def picture(mode, model):
        Context(W, H, mode=mode)
        g.glMatrixMode(g.GL_PROJECTION)
        g.glOrtho(-1, 1, -1, 1, -1, 1)
        g.glMatrixMode(g.GL_MODELVIEW)
        g.glEnable(g.GL_LIGHTING)
        g.glEnable(g.GL_LIGHT0)
        g.glLightfv(g.GL_LIGHT0, g.GL_POSITION, (1, 0, 1, 0))
        g.glShadeModel(model)
        quad(normal=[(-0.6, 0, 0.8), (0.6, 0, 0.8), (0.6, 0, 0.8), (-0.6, 0, 0.8)])
        return g.current().image()
    assert np.array_equal(picture("phong", g.GL_FLAT), picture(None, g.GL_PHONG_WIN))
    assert np.array_equal(picture("flat", g.GL_SMOOTH), picture(None, g.GL_FLAT))
    assert not np.array_equal(picture(None, g.GL_FLAT), picture(None, g.GL_SMOOTH))


# -- rasterisation state ---------------------------------------------------------------------------

def cw_triangle():
    g.glBegin(g.GL_TRIANGLES)
    for x, y in ((-1, -1), (0, 1), (1, -1)):
        g.glVertex3f(x, y, 0)
    g.glEnd()


@pytest.mark.parametrize("front, cull, drawn", [
    (g.GL_CCW, g.GL_BACK, False), (g.GL_CW, g.GL_BACK, True), (g.GL_CCW, g.GL_FRONT, True),
    (g.GL_CW, g.GL_FRONT, False), (g.GL_CCW, g.GL_FRONT_AND_BACK, False)])
def test_culling_with_glfrontface(front, cull, drawn):
    ctx = scene()
    g.glEnable(g.GL_CULL_FACE)
    g.glFrontFace(front)
    g.glCullFace(cull)
    cw_triangle()
    ctx.flush()
    assert ctx.color.any() == drawn


def two_quads(first_z, second_z):
    quad(z=first_z, colours=[(1, 0, 0)] * 4)
    quad(z=second_z, colours=[(0, 0, 1)] * 4)


@pytest.mark.parametrize("test, func, clear, expected", [
    (True, g.GL_LESS, 1.0, (1, 0, 0)),      # the nearer, red, wins
    (False, g.GL_LESS, 1.0, (0, 0, 1)),     # no depth test: the later wins
    (True, g.GL_GREATER, 1.0, (0, 0, 0)),   # nothing is farther than the cleared 1.0
    (True, g.GL_GREATER, 0.0, (0, 0, 1)),   # the farther, blue, wins
    (True, g.GL_LEQUAL, 1.0, (1, 0, 0)),
    (True, g.GL_ALWAYS, 1.0, (0, 0, 1)),
    (True, g.GL_NEVER, 1.0, (0, 0, 0)),
])
def test_depth_test_and_function(test, func, clear, expected):
    """glOrtho(..., -1, 1) maps eye z = 0.5 to window depth 0.25 and z = -0.5 to 0.75: the red
    quad (eye z 0.5) is nearer than the blue one drawn after it."""
    ctx = scene()
    if test:
        g.glEnable(g.GL_DEPTH_TEST)
    g.glDepthFunc(func)
    g.glClearDepth(clear)
    g.glClear(g.GL_COLOR_BUFFER_BIT | g.GL_DEPTH_BUFFER_BIT)
    two_quads(0.5, -0.5)
    ctx.flush()
    assert tuple(ctx.color[H // 2, W // 2]) == expected


def test_equal_depths_tie_as_gl_less_and_gl_lequal_say():
    ctx = scene()
    g.glEnable(g.GL_DEPTH_TEST)
    g.glClear(g.GL_DEPTH_BUFFER_BIT)
    two_quads(0.0, 0.0)
    ctx.flush()
    assert tuple(ctx.color[H // 2, W // 2]) == (1, 0, 0)  # LESS: the second fails the tie
    g.glDepthFunc(g.GL_LEQUAL)
    g.glClear(g.GL_DEPTH_BUFFER_BIT)
    two_quads(0.0, 0.0)
    ctx.flush()
    assert tuple(ctx.color[H // 2, W // 2]) == (0, 0, 1)


def test_depth_mask_off_keeps_the_depth_buffer():
    ctx = scene()
    g.glEnable(g.GL_DEPTH_TEST)
    g.glClear(g.GL_DEPTH_BUFFER_BIT)
    g.glDepthMask(g.GL_FALSE)
    quad(z=0.5, colours=[(1, 0, 0)] * 4)
    ctx.flush()
    assert (ctx.depth == 1.0).all() and ctx.color[..., 0].all()
    depth = g.glReadPixels(0, 0, W, H, g.GL_DEPTH_COMPONENT, g.GL_FLOAT)
    assert depth.shape == (W, H) and (depth == 1.0).all()


def test_the_viewport_is_a_window_rectangle_from_the_bottom_left():
    ctx = scene(16, 8)
    g.glViewport(0, 0, 8, 4)  # the bottom-left quarter
    quad(colours=[(1, 1, 1)] * 4)
    ctx.flush()
    drawn = ctx.color[..., 0] > 0
    assert drawn[4:, :8].all() and drawn.sum() == 32


def test_clear_colour_and_8_bit_readback():
    Context(4, 2)
    g.glClearColor(1.0, 0.5, 0.0, 1.0)
    g.glClear(g.GL_COLOR_BUFFER_BIT)
    data = g.glReadPixels(0, 0, 4, 2, g.GL_RGB, g.GL_UNSIGNED_BYTE)
    assert isinstance(data, bytes) and list(data[:3]) == [255, 128, 0] and len(data) == 24
    rgba = g.glReadPixels(0, 0, 4, 2, g.GL_RGBA, g.GL_FLOAT)
    assert rgba.shape == (4, 2, 4) and np.allclose(rgba[0, 0], (1, 128 / 255, 0, 1))


# -- matrices --------------------------------------------------------------------------------------

def test_the_matrix_stack_push_pop_and_gl_get_layout():
    Context(4, 4)
    g.glMatrixMode(g.GL_MODELVIEW)
    g.glTranslatef(1, 2, 3)
    m = g.glGetFloatv(g.GL_MODELVIEW_MATRIX)
    assert m.dtype == np.float32 and m.shape == (4, 4) and m[3].tolist() == [1, 2, 3, 1]  # row 3: column 3
    g.glPushMatrix()
    g.glRotatef(90, 0, 0, 1)
    g.glScalef(2, 2, 2)
    assert g.glGetIntegerv(g.GL_MODELVIEW_STACK_DEPTH) == 2
    g.glPopMatrix()
    assert np.array_equal(g.glGetFloatv(g.GL_MODELVIEW_MATRIX), m)
    g.glLoadMatrixf(m)
    g.glMultMatrixf(np.eye(4))
    assert np.array_equal(g.glGetDoublev(g.GL_MODELVIEW_MATRIX), m.astype(np.float64))


def test_rotate_translate_scale_compose_as_gl_right_multiplies():
    Context(4, 4)
    g.glTranslatef(1, 0, 0)
    g.glRotatef(90, 0, 0, 1)
    M = g.glGetDoublev(g.GL_MODELVIEW_MATRIX).T  # back to M v form
    assert np.allclose(M @ [1, 0, 0, 1], [1, 1, 0, 1])  # rotate first, then translate


def test_stack_overflow_and_underflow_are_gl_errors_with_no_effect():
    Context(4, 4)
    assert g.glGetError() == g.GL_NO_ERROR
    g.glPopMatrix()
    assert g.glGetError() == g.GL_STACK_UNDERFLOW
    for _ in range(31):
        g.glPushMatrix()
    assert g.glGetError() == g.GL_NO_ERROR and g.glGetIntegerv(g.GL_MODELVIEW_STACK_DEPTH) == 32
    g.glPushMatrix()
    assert g.glGetError() == g.GL_STACK_OVERFLOW and g.glGetIntegerv(g.GL_MODELVIEW_STACK_DEPTH) == 32
    g.glMatrixMode(g.GL_PROJECTION)
    g.glPopMatrix()
    assert g.glGetError() == g.GL_STACK_UNDERFLOW


def test_glu_perspective_and_look_at_match_their_formulas():
    Context(4, 4)
    g.glMatrixMode(g.GL_PROJECTION)
    glu.gluPerspective(90, 2, 1, 3)
    P = g.glGetDoublev(g.GL_PROJECTION_MATRIX).T
    assert np.allclose(P, [[0.5, 0, 0, 0], [0, 1, 0, 0], [0, 0, -2, -3], [0, 0, -1, 0]])
    g.glMatrixMode(g.GL_MODELVIEW)
    glu.gluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0)
    assert np.allclose(g.glGetDoublev(g.GL_MODELVIEW_MATRIX).T @ [0, 0, 0, 1], [0, 0, -5, 1])


# -- display lists and vertex arrays ---------------------------------------------------------------

def test_a_display_list_takes_the_callers_colour_and_matrix_when_called():
    ctx = scene()
    lst = g.glGenLists(1)
    g.glNewList(lst, g.GL_COMPILE)
    g.glTranslatef(0.5, 0, 0)
    g.glBegin(g.GL_QUADS)
    for x, y in ((-0.25, -0.25), (0.25, -0.25), (0.25, 0.25), (-0.25, 0.25)):
        g.glVertex2f(x, y)
    g.glEnd()
    g.glEndList()
    ctx.flush()
    assert not ctx.color.any()  # GL_COMPILE draws nothing
    g.glColor3f(1, 0, 0)
    g.glCallList(lst)  # at x in [0.25, 0.75]
    g.glColor3f(0, 1, 0)
    g.glCallList(lst)  # translated again: [0.75, 1.25]
    ctx.flush()
    assert colour_at(ctx, 0.5, 0) == (1, 0, 0) and colour_at(ctx, 0.9, 0) == (0, 1, 0)
    assert colour_at(ctx, -0.5, 0) == (0, 0, 0)
    assert g.glIsList(lst) and not g.glIsList(lst + 1)
    g.glDeleteLists(lst, 1)
    assert not g.glIsList(lst)


def test_a_list_that_sets_the_colour_leaves_it_current_and_compile_and_execute_draws():
    ctx = scene()
    lst = g.glGenLists(1)
    g.glColor3f(0, 0, 1)
    g.glNewList(lst, g.GL_COMPILE_AND_EXECUTE)
    g.glColor3f(1, 1, 0)
    quad(extent=0.5)
    g.glEndList()
    ctx.flush()
    assert colour_at(ctx, 0, 0) == (1, 1, 0)
    assert tuple(g.glGetFloatv(g.GL_CURRENT_COLOR)) == (1, 1, 0, 1)


def test_vertex_arrays_and_lists_give_the_immediate_modes_pixels():
    rng = np.random.default_rng(3)
    V = rng.uniform(-1, 1, (30, 3))
    V[:, 2] *= 0.5
    N = rng.normal(size=(30, 3))
    idx = rng.integers(0, 30, 60).astype(np.uint32)

    def lit():
        ctx = scene(32, 32, lit=True)
        g.glEnable(g.GL_DEPTH_TEST)
        g.glEnable(g.GL_NORMALIZE)
        g.glClear(g.GL_DEPTH_BUFFER_BIT)
        return ctx

    ctx = lit()
    g.glBegin(g.GL_TRIANGLES)
    for i in idx:
        g.glNormal3f(*N[i])
        g.glVertex3f(*V[i])
    g.glEnd()
    immediate = ctx.image()
    ctx = lit()
    g.glEnableClientState(g.GL_VERTEX_ARRAY)
    g.glEnableClientState(g.GL_NORMAL_ARRAY)
    g.glVertexPointer(3, g.GL_DOUBLE, 0, V)
    g.glNormalPointer(g.GL_FLOAT, 0, N.astype(np.float32))
    g.glDrawElements(g.GL_TRIANGLES, len(idx), g.GL_UNSIGNED_INT, idx)
    arrays = ctx.image()
    ctx = lit()
    g.glEnableClientState(g.GL_VERTEX_ARRAY)
    g.glEnableClientState(g.GL_NORMAL_ARRAY)
    g.glVertexPointer(3, g.GL_FLOAT, 0, V[idx].astype(np.float32))
    g.glNormalPointer(g.GL_DOUBLE, 0, N[idx])
    lst = g.glGenLists(1)
    g.glNewList(lst, g.GL_COMPILE)
    g.glDrawArrays(g.GL_TRIANGLES, 0, len(idx))
    g.glEndList()
    g.glDisableClientState(g.GL_VERTEX_ARRAY)  # a list keeps the arrays as they were when compiled
    g.glCallList(lst)
    listed = ctx.image()
    assert immediate.any() and np.abs(immediate.astype(int) - arrays).max() <= 1
    assert np.abs(immediate.astype(int) - listed).max() <= 1  # (float32 arrays: a rounding apart)


# -- integer forms, errors, the rest ---------------------------------------------------------------

def test_integer_forms_map_onto_gls_ranges():
    Context(4, 4)
    g.glNormal3b(0, -128, 127)
    assert np.allclose(g.glGetFloatv(g.GL_CURRENT_NORMAL), (1 / 255, -1, 1))
    g.glColor3ub(255, 0, 51)
    assert np.allclose(g.glGetFloatv(g.GL_CURRENT_COLOR), (1, 0, 0.2, 1))
    g.glColor4us(65535, 0, 0, 65535)
    assert np.allclose(g.glGetFloatv(g.GL_CURRENT_COLOR), (1, 0, 0, 1))


def test_gl_errors_are_recorded_first_one_kept_and_the_command_ignored():
    Context(4, 4)
    g.glBegin(12345)
    assert g.glGetError() == g.GL_INVALID_ENUM and g.glGetError() == g.GL_NO_ERROR
    g.glEnd()
    assert g.glGetError() == g.GL_INVALID_OPERATION
    g.glBegin(g.GL_TRIANGLES)
    g.glEnable(g.GL_LIGHTING)  # not allowed between glBegin and glEnd
    g.glMatrixMode(g.GL_PROJECTION)
    g.glEnd()
    assert g.glGetError() == g.GL_INVALID_OPERATION and g.glGetError() == g.GL_NO_ERROR
    assert not g.glIsEnabled(g.GL_LIGHTING) and g.glGetIntegerv(g.GL_MATRIX_MODE) == g.GL_MODELVIEW
    g.glLightf(g.GL_LIGHT0, g.GL_SPOT_EXPONENT, 200)
    g.glLightf(g.GL_LIGHT0, g.GL_SPOT_CUTOFF, 95)
    assert g.glGetError() == g.GL_INVALID_VALUE and g.glGetError() == g.GL_NO_ERROR
    g.glEnable(0x1234)
    assert g.glGetError() == g.GL_INVALID_ENUM
    g.glViewport(0, 0, -1, 4)
    assert g.glGetError() == g.GL_INVALID_VALUE
    g.glEndList()
    assert g.glGetError() == g.GL_INVALID_OPERATION
    g.glNewList(0, g.GL_COMPILE)
    assert g.glGetError() == g.GL_INVALID_VALUE


def test_gl_state_defaults_are_gls():
    Context(4, 4)
    assert tuple(g.glGetFloatv(g.GL_CURRENT_NORMAL)) == (0, 0, 1)
    assert tuple(g.glGetFloatv(g.GL_CURRENT_COLOR)) == (1, 1, 1, 1)
    assert np.allclose(g.glGetFloatv(g.GL_LIGHT_MODEL_AMBIENT), (0.2, 0.2, 0.2, 1))
    assert g.glGetIntegerv(g.GL_DEPTH_FUNC) == g.GL_LESS and g.glGetIntegerv(g.GL_FRONT_FACE) == g.GL_CCW
    assert g.glGetIntegerv(g.GL_SHADE_MODEL) == g.GL_SMOOTH and g.glGetIntegerv(g.GL_VIEWPORT).tolist() == [0, 0, 4, 4]
    assert not any(g.glIsEnabled(c) for c in (g.GL_LIGHTING, g.GL_DEPTH_TEST, g.GL_CULL_FACE, g.GL_NORMALIZE))


def test_a_function_outside_the_subset_names_itself():
    Context(4, 4)
    with pytest.raises(g.NotImplementedGL, match=r"^shade.gl does not implement glTexImage2D$"):
        g.glTexImage2D(g.GL_TEXTURE_2D, 0, g.GL_RGB, 1, 1, 0, g.GL_RGB, g.GL_UNSIGNED_BYTE, b"\0\0\0")
    with pytest.raises(g.NotImplementedGL, match="gluNurbsSurface"):
        glu.gluNurbsSurface()


def test_a_context_renders_the_same_pixels_every_time():
    def frame():
        ctx = scene(64, 64, lit=True)
        g.glEnable(g.GL_DEPTH_TEST)
        g.glClear(g.GL_DEPTH_BUFFER_BIT)
        g.glShadeModel(g.GL_PHONG_WIN)
        g.glMaterialfv(g.GL_FRONT, g.GL_SPECULAR, (1, 1, 1, 1))
        g.glMaterialf(g.GL_FRONT, g.GL_SHININESS, 30)
        quad(normal=[(-0.6, 0, 0.8), (0.6, 0, 0.8), (0.6, 0.3, 0.8), (-0.6, 0.3, 0.8)])
        return ctx.image()
    assert np.array_equal(frame(), frame())


def test_a_viewport_beyond_the_window_draws_its_part_in_place():
    """glViewport(-8, -4, 32, 16) on a 16 x 8 window: NDC [-1, 1] spans window x -8..24, y -4..12;
    a square over NDC [-0.25, 0.25] covers window x 4..12, y 2..6 (rows 2..6 from the top), the
    same pixels as without the window's edge, and no buffer beyond the window's is made."""
    ctx = scene(16, 8)
    g.glViewport(-8, -4, 32, 16)
    quad(colours=[(1, 1, 1)] * 4, extent=0.25)
    ctx.flush()
    drawn = ctx.color[..., 0] > 0
    assert drawn[2:6, 4:12].all() and drawn.sum() == 32
    g.glViewport(0, 0, 100_000, 100_000)  # clamped to GL_MAX_VIEWPORT_DIMS, drawn in the window only
    assert g.glGetIntegerv(g.GL_VIEWPORT).tolist() == [0, 0, 16384, 16384]
    quad(colours=[(1, 0, 0)] * 4, extent=1.0)
    ctx.flush()
    assert ctx.color[..., 0].all()


def test_a_context_shows_itself_in_jupyter_as_its_png():
    import io

    import imageio.v3 as iio
    ctx = scene(8, 4)
    quad(colours=[(0, 1, 0)] * 4)
    picture = iio.imread(io.BytesIO(ctx._repr_png_()))
    assert picture.shape == (4, 8, 3) and (picture == [0, 255, 0]).all()
    assert repr(ctx) == "shade.gl.Context(8x4, 2 triangles in 1 draws)"


def test_depth_mask_off_also_keeps_the_depth_buffer_from_glclear():
    ctx = scene()
    g.glEnable(g.GL_DEPTH_TEST)
    g.glClearDepth(0.5)
    g.glClear(g.GL_DEPTH_BUFFER_BIT)
    g.glDepthMask(g.GL_FALSE)
    g.glClearDepth(1.0)
    g.glClear(g.GL_DEPTH_BUFFER_BIT)
    assert (ctx.depth == 0.5).all()
    quad(z=-0.5, colours=[(1, 0, 0)] * 4)  # window depth 0.75: behind the kept 0.5
    ctx.flush()
    assert not ctx.color.any()


def test_gl_get_error_between_begin_and_end_is_itself_an_error():
    Context(4, 4)
    g.glBegin(g.GL_TRIANGLES)
    assert g.glGetError() == 0
    g.glEnd()
    assert g.glGetError() == g.GL_INVALID_OPERATION and g.glGetError() == g.GL_NO_ERROR


@pytest.mark.parametrize("bits", ["both", "colour", "depth"])
def test_a_clear_is_done_by_the_next_draw_or_before_any_read(bits):
    """glClear is noted; the next draw over the whole window clears as it draws (both buffers) or
    the clear is applied first (one of them): either way the pixels are a clear followed by the draw."""
    ctx = scene(8, 8)
    g.glEnable(g.GL_DEPTH_TEST)
    g.glClearColor(0, 1, 0, 1)
    g.glClear(g.GL_COLOR_BUFFER_BIT | g.GL_DEPTH_BUFFER_BIT)
    quad(z=-0.5, colours=[(1, 0, 0)] * 4, extent=0.5)   # window depth 0.75 over the middle
    ctx.flush()
    g.glClearColor(0, 0, 1, 1)
    g.glClearDepth(0.6)
    g.glClearColor(0.5, 0.5, 0.5, 1)  # the values at glClear's call count
    mask = {"both": g.GL_COLOR_BUFFER_BIT | g.GL_DEPTH_BUFFER_BIT, "colour": g.GL_COLOR_BUFFER_BIT,
            "depth": g.GL_DEPTH_BUFFER_BIT}[bits]
    g.glClear(mask)
    g.glClearColor(1, 1, 1, 1)
    quad(z=0.5, colours=[(1, 1, 0)] * 4, extent=0.25)  # depth 0.25: in front of everything
    ctx.flush()
    corner, middle = tuple(ctx.color[0, 0]), tuple(ctx.color[3, 3])
    assert middle == (1, 1, 0)
    assert corner == ((0, 1, 0) if bits == "depth" else (0.5, 0.5, 0.5))
    assert ctx.depth[0, 0] == (1.0 if bits == "colour" else np.float32(0.6))
    ring = ctx.depth[2, 2]  # inside the first quad, outside the second
    assert ring == (np.float32(0.75) if bits == "colour" else np.float32(0.6))
