"""GLUT's solids (glutSolidSphere, Cube, Torus, Cone, Teapot and the polyhedra) as the draw calls
freeglut 3.4 (libglut.so.3.12, src/fg_geometry.c and src/fg_teapot.c) makes in a
compatibility context: vertex and normal arrays drawn by glDrawElements / glDrawArrays, each
call one Batch with its index array expanded in draw order (a vertex's normal is the normal
array's entry, so every vertex carries its own).

The round shapes are GL_TRIANGLE_STRIPs, one per stack (sphere, cone: the base cap is the
first strip), per side (torus); the cube and the teapot one GL_TRIANGLES batch. The
arithmetic is freeglut's: GLfloat sine/cosine tables (fghCircleTable: libm's double sin/cos of
a float angle), float products and sums in freeglut's order (the cone's rings step by
accumulation, the teapot's Bezier patches are evaluated in float at freeglut's 8 x 8 grid per
patch, 32 patches, with freeglut's fixes of the degenerate lid-top and bottom-centre normals).
freeglut computes the teapot's normals once, at the size of the first glutSolidTeapot call;
`teapot` does the same within a process.

Note freeglut's axes: glutSolidSphere/Cone/Torus start each ring on +X and turn clockwise seen
from +Z (its circle tables run backwards), the cone and the cylinder stand on z = 0 along +Z,
the teapot's spout points to +X and its lid up +Y.

freeglut's normals are its tables': the icosahedron's have length 0.957, the rhombic
dodecahedron's slanted faces' 1/sqrt(2). Drawing from arrays leaves GL's current normal as it
was (Mesa does not update it), so a caller's current normal is unchanged by these shapes.

Checked (tests/test_gl_shapes.py): bit for bit against the installed libglut.so.3.12 (a C
program whose glDrawElements/glDrawArrays log the indexed arrays, freeglut initialised on an
Xvfb display); bit for bit against the triangles Mesa receives (GL feedback on that display);
by hand: counts, closed surfaces, outward unit normals, bounding boxes, symmetry.
"""

from __future__ import annotations

import math

import numpy as np

from shade.gl import teapot as _tp
from shade.gl.names import GL
from shade.gl.quadrics import Batch

__all__ = ["sphere", "cube", "torus", "cone", "cylinder", "teapot", "tetrahedron", "octahedron",
           "icosahedron", "dodecahedron", "rhombic_dodecahedron"]

GL_TRIANGLES = GL["GL_TRIANGLES"]
GL_TRIANGLE_STRIP = GL["GL_TRIANGLE_STRIP"]
_f = np.float32


def _draw(vertices, normals, index, parts: int) -> list[Batch]:
    """fghDrawGeometrySolid: several parts are equal-length GL_TRIANGLE_STRIPs, one part is
    GL_TRIANGLES (freeglut's own rule)."""
    v = np.asarray(vertices, dtype=np.float32).reshape(-1, 3).astype(np.float64)
    n = np.asarray(normals, dtype=np.float32).reshape(-1, 3).astype(np.float64)
    index = np.asarray(index, dtype=np.int64).reshape(parts, -1)
    mode = GL_TRIANGLE_STRIP if parts > 1 else GL_TRIANGLES
    return [Batch(mode, v[i], n[i]) for i in index]


def _circle(n: int, half: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """fghCircleTable: sin and cos at |n| + 1 angles, the sign of n turning the direction; the
    last entry repeats the first (full circle) or is (0, -1) (half circle)."""
    size = abs(n)
    angle = _f(_f(1 if half else 2) * _f(math.pi)) / _f(n if n != 0 else 1)
    sin = np.empty(size + 1, dtype=np.float32)
    cos = np.empty(size + 1, dtype=np.float32)
    sin[0], cos[0] = 0.0, 1.0
    for i in range(1, size):
        a = float(angle * _f(i))
        sin[i], cos[i] = math.sin(a), math.cos(a)
    if half:
        sin[size], cos[size] = 0.0, -1.0
    else:
        sin[size], cos[size] = sin[0], cos[0]
    return sin, cos


def _strip_pairs(a, b) -> np.ndarray:
    """Indices a0, b0, a1, b1, ... then a0, b0 again (closing a ring)."""
    a, b = np.broadcast_arrays(np.asarray(a), np.asarray(b))
    return np.stack([np.append(a, a[0]), np.append(b, b[0])], axis=1).ravel()


def sphere(radius, slices, stacks) -> list[Batch]:
    """glutSolidSphere(radius, slices, stacks): centred at the origin, poles on +-Z; `stacks`
    GL_TRIANGLE_STRIPs of (slices + 1) * 2 vertices from +Z down (the pole rows repeat the
    pole vertex). Nothing for slices == 0 or stacks < 2."""
    slices, stacks = int(slices), int(stacks)
    if slices <= 0 or stacks < 2:
        return []
    r = _f(radius)
    sin1, cos1 = _circle(-slices)
    sin2, cos2 = _circle(stacks, half=True)
    x = cos1[None, :slices] * sin2[1:stacks, None]
    y = sin1[None, :slices] * sin2[1:stacks, None]
    z = np.broadcast_to(cos2[1:stacks, None], x.shape)
    unit = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    normals = np.vstack([[0, 0, 1], unit, [0, 0, -1]]).astype(np.float32)
    vertices = np.vstack([[0, 0, r], unit * r, [0, 0, -r]]).astype(np.float32)
    last = len(vertices) - 1
    j = np.arange(slices)
    strips = [_strip_pairs(j + 1, 0)]
    for i in range(stacks - 2):
        off = 1 + i * slices
        strips.append(_strip_pairs(off + j + slices, off + j))
    off = 1 + (stacks - 2) * slices
    strips.append(_strip_pairs(last, off + j))
    return _draw(vertices, normals, np.concatenate(strips), stacks)


def cone(base, height, slices, stacks) -> list[Batch]:
    """glutSolidCone(base, height, slices, stacks): base disc at z = 0 of radius `base`, apex at
    z = height; stacks + 1 GL_TRIANGLE_STRIPs, the base cap (a fan written as a strip through
    the centre) first, then the side from the base up. Nothing for slices == 0 or stacks < 1."""
    slices, stacks = int(slices), int(stacks)
    if slices <= 0 or stacks < 1:
        return []
    base, height = _f(base), _f(height)
    z_step, r_step = height / _f(stacks), base / _f(stacks)
    hyp = math.sqrt(float(height * height + base * base))
    cosn, sinn = _f(float(height) / hyp), _f(float(base) / hyp)
    sin, cos = _circle(-slices)
    sin, cos = sin[:slices], cos[:slices]
    zero = np.zeros(slices, dtype=np.float32)
    vertices = [np.zeros((1, 3), np.float32), np.stack([cos * base, sin * base, zero], 1)]
    normals = [np.array([[0, 0, -1]], np.float32),
               np.tile(np.array([0, 0, -1], np.float32), (slices, 1))]
    z, r = _f(0), base
    side = np.stack([cos * cosn, sin * cosn, np.full(slices, sinn, np.float32)], 1)
    for _ in range(stacks + 1):
        vertices.append(np.stack([cos * r, sin * r, np.full(slices, z, np.float32)], 1))
        normals.append(side)
        z = _f(z + z_step)
        r = _f(r - r_step)
    j = np.arange(slices)
    strips = [_strip_pairs(0, j + 1)]
    for i in range(stacks):
        off = 1 + (i + 1) * slices
        strips.append(_strip_pairs(off + j, off + j + slices))
    return _draw(np.vstack(vertices), np.vstack(normals), np.concatenate(strips), stacks + 1)


def cylinder(radius, height, slices, stacks) -> list[Batch]:
    """glutSolidCylinder(radius, height, slices, stacks) (a freeglut extension): z = 0 to
    z = height; stacks + 2 GL_TRIANGLE_STRIPs: the z = 0 cap, the side bands, the top cap."""
    slices, stacks = int(slices), int(stacks)
    if slices <= 0 or stacks < 1:
        return []
    r, height = _f(radius), _f(height)
    z_step = height / _f(stacks)
    sin, cos = _circle(-slices)
    sin, cos = sin[:slices], cos[:slices]
    zero = np.zeros(slices, dtype=np.float32)
    ring = np.stack([cos * r, sin * r, zero], 1)
    down = np.tile(np.array([0, 0, -1], np.float32), (slices, 1))
    vertices, normals = [np.zeros((1, 3), np.float32), ring], [down[:1], down]
    z = _f(0)
    side = np.stack([cos, sin, zero], 1)
    for _ in range(stacks + 1):
        vertices.append(np.stack([cos * r, sin * r, np.full(slices, z, np.float32)], 1))
        normals.append(side)
        z = _f(z + z_step)
    z = _f(z - z_step)
    vertices.append(np.stack([cos * r, sin * r, np.full(slices, z, np.float32)], 1))
    normals.append(-down)
    vertices.append(np.array([[0, 0, height]], np.float32))
    normals.append(-down[:1])
    vertices = np.vstack(vertices)
    last = len(vertices) - 1
    j = np.arange(slices)
    strips = [_strip_pairs(0, j + 1)]
    for i in range(stacks):
        off = 1 + (i + 1) * slices
        strips.append(_strip_pairs(off + j, off + j + slices))
    off = 1 + (stacks + 2) * slices
    strips.append(_strip_pairs(off + j, last))
    return _draw(vertices, np.vstack(normals), np.concatenate(strips), stacks + 2)


def torus(inner_radius, outer_radius, sides, rings) -> list[Batch]:
    """glutSolidTorus(inner, outer, sides, rings): about the Z axis, tube radius `inner`,
    centre-line radius `outer`; one GL_TRIANGLE_STRIP per side, (rings + 1) * 2 vertices each,
    running once around the ring. Nothing for sides < 2 or rings < 2."""
    sides, rings = int(sides), int(rings)
    if sides < 2 or rings < 2:
        return []
    ir, orad = _f(inner_radius), _f(outer_radius)
    spsi, cpsi = _circle(rings)
    sphi, cphi = _circle(-sides)
    spsi, cpsi, sphi, cphi = spsi[:rings, None], cpsi[:rings, None], sphi[None, :sides], cphi[None, :sides]
    tube = orad + cphi * ir
    vertices = np.stack(np.broadcast_arrays(cpsi * tube, spsi * tube, sphi * ir), -1)
    normals = np.stack(np.broadcast_arrays(cpsi * cphi, spsi * cphi, sphi), -1)
    j = np.arange(rings)
    strips = []
    for i in range(sides):
        ioff = -i if i == sides - 1 else 1
        strips.append(_strip_pairs(j * sides + i, j * sides + i + ioff))
    return _draw(vertices.reshape(-1, 3), normals.reshape(-1, 3), np.concatenate(strips), sides)


# -- polyhedra: faces with one normal each; quads and pentagons split into triangles ---------

_QUAD = np.array([0, 1, 2, 0, 2, 3])
_PENTAGON = np.array([0, 1, 2, 0, 2, 4, 4, 2, 3])


def _polyhedron(v, faces, normals, scale=None) -> list[Batch]:
    """fghGenerateGeometry(WithIndexArray): each face's corners with the face's normal; faces
    of 3 drawn with glDrawArrays(GL_TRIANGLES), faces of 4 or 5 split by freeglut's pattern
    and drawn with glDrawElements(GL_TRIANGLES)."""
    v = np.asarray(v, dtype=np.float32)
    faces = np.asarray(faces, dtype=np.int64)
    per = faces.shape[1]
    verts = v[faces.ravel()]
    if scale is not None:
        verts = _f(scale) * verts
    norms = np.repeat(np.asarray(normals, dtype=np.float32), per, axis=0)
    if per == 3:
        index = np.arange(len(verts))
    else:
        pattern = _QUAD if per == 4 else _PENTAGON
        index = (np.arange(len(faces))[:, None] * per + pattern[None]).ravel()
    return _draw(verts, norms, index, 1)


_CUBE_V = [(.5, .5, .5), (-.5, .5, .5), (-.5, -.5, .5), (.5, -.5, .5),
           (.5, -.5, -.5), (.5, .5, -.5), (-.5, .5, -.5), (-.5, -.5, -.5)]
_CUBE_N = [(0, 0, 1), (1, 0, 0), (0, 1, 0), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]
_CUBE_F = [(0, 1, 2, 3), (0, 3, 4, 5), (0, 5, 6, 1), (1, 6, 7, 2), (7, 4, 3, 2), (4, 7, 6, 5)]


def cube(size) -> list[Batch]:
    """glutSolidCube(size): centred at the origin, one GL_TRIANGLES batch of 36 vertices, the
    faces +Z, +X, +Y, -X, -Y, -Z, each quad (a, b, c, d) as (a, b, c), (a, c, d)."""
    size = _f(size)
    return _polyhedron(_CUBE_V, _CUBE_F, _CUBE_N, None if size == 1 else size)


_T1, _T2, _T3 = 0.942809041582, 0.471404520791, 0.816496580928
_TETRA_V = [(1, 0, 0), (-0.333333333333, _T1, 0), (-0.333333333333, -_T2, _T3),
            (-0.333333333333, -_T2, -_T3)]
_TETRA_N = [(-1, 0, 0), (0.333333333333, -_T1, 0), (0.333333333333, _T2, -_T3),
            (0.333333333333, _T2, _T3)]
_TETRA_F = [(1, 3, 2), (0, 2, 3), (0, 3, 1), (0, 1, 2)]


def tetrahedron() -> list[Batch]:
    """glutSolidTetrahedron(): vertices on the unit sphere, one GL_TRIANGLES batch."""
    return _polyhedron(_TETRA_V, _TETRA_F, _TETRA_N)


_S3 = 0.577350269189
_OCTA_V = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]
_OCTA_N = [(sx * _S3, sy * _S3, sz * _S3) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)]
_OCTA_F = [(0, 1, 2), (0, 5, 1), (0, 2, 4), (0, 4, 5), (3, 2, 1), (3, 1, 5), (3, 4, 2), (3, 5, 4)]


def octahedron() -> list[Batch]:
    """glutSolidOctahedron(): vertices at +-1 on the axes, one GL_TRIANGLES batch."""
    return _polyhedron(_OCTA_V, _OCTA_F, _OCTA_N)


_I0, _I1, _I2, _I3, _I4, _I5 = (0.447213595500, 0.894427191000, 0.276393202252, 0.850650808354,
                                0.723606797748, 0.525731112119)
_ICOSA_V = [(1, 0, 0), (_I0, _I1, 0), (_I0, _I2, _I3), (_I0, -_I4, _I5), (_I0, -_I4, -_I5),
            (_I0, _I2, -_I3), (-_I0, -_I1, 0), (-_I0, -_I2, _I3), (-_I0, _I4, _I5),
            (-_I0, _I4, -_I5), (-_I0, -_I2, -_I3), (-1, 0, 0)]
_ICOSA_N = [
    (0.760845213037948, 0.470228201835026, 0.341640786498800),
    (0.760845213036861, -0.179611190632978, 0.552786404500000),
    (0.760845213033849, -0.581234022404097, 0.0),
    (0.760845213036861, -0.179611190632978, -0.552786404500000),
    (0.760845213037948, 0.470228201835026, -0.341640786498800),
    (0.179611190628666, 0.760845213037948, 0.552786404498399),
    (0.179611190634277, -0.290617011204044, 0.894427191000000),
    (0.179611190633958, -0.940456403667806, 0.0),
    (0.179611190634278, -0.290617011204044, -0.894427191000000),
    (0.179611190628666, 0.760845213037948, -0.552786404498399),
    (-0.179611190633958, 0.940456403667806, 0.0),
    (-0.179611190634277, 0.290617011204044, 0.894427191000000),
    (-0.179611190628666, -0.760845213037948, 0.552786404498399),
    (-0.179611190628666, -0.760845213037948, -0.552786404498399),
    (-0.179611190634277, 0.290617011204044, -0.894427191000000),
    (-0.760845213036861, 0.179611190632978, -0.552786404500000),
    (-0.760845213033849, 0.581234022404097, 0.0),
    (-0.760845213036861, 0.179611190632978, 0.552786404500000),
    (-0.760845213037948, -0.470228201835026, 0.341640786498800),
    (-0.760845213037948, -0.470228201835026, -0.341640786498800),
]
_ICOSA_F = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5), (0, 5, 1), (1, 8, 2), (2, 7, 3),
            (3, 6, 4), (4, 10, 5), (5, 9, 1), (1, 9, 8), (2, 8, 7), (3, 7, 6), (4, 6, 10),
            (5, 10, 9), (11, 9, 10), (11, 8, 9), (11, 7, 8), (11, 6, 7), (11, 10, 6)]


def icosahedron() -> list[Batch]:
    """glutSolidIcosahedron(): vertices on the unit sphere, one GL_TRIANGLES batch."""
    return _polyhedron(_ICOSA_V, _ICOSA_F, _ICOSA_N)


_DX, _DZ = 0.61803398875, 1.61803398875
_DODECA_V = [(0, _DZ, _DX), (-1, 1, 1), (-_DX, 0, _DZ), (_DX, 0, _DZ), (1, 1, 1), (0, _DZ, -_DX),
             (1, 1, -1), (_DX, 0, -_DZ), (-_DX, 0, -_DZ), (-1, 1, -1), (0, -_DZ, _DX),
             (1, -1, 1), (-1, -1, 1), (0, -_DZ, -_DX), (-1, -1, -1), (1, -1, -1), (_DZ, -_DX, 0),
             (_DZ, _DX, 0), (-_DZ, _DX, 0), (-_DZ, -_DX, 0)]
_DA, _DB = 0.525731112119, 0.850650808354
_DODECA_N = [(0, _DA, _DB), (0, _DA, -_DB), (0, -_DA, _DB), (0, -_DA, -_DB), (_DB, 0, _DA),
             (-_DB, 0, _DA), (_DB, 0, -_DA), (-_DB, 0, -_DA), (_DA, _DB, 0), (_DA, -_DB, 0),
             (-_DA, _DB, 0), (-_DA, -_DB, 0)]
_DODECA_F = [(0, 1, 2, 3, 4), (5, 6, 7, 8, 9), (10, 11, 3, 2, 12), (13, 14, 8, 7, 15),
             (3, 11, 16, 17, 4), (2, 1, 18, 19, 12), (7, 6, 17, 16, 15), (8, 14, 19, 18, 9),
             (17, 6, 5, 0, 4), (16, 11, 10, 13, 15), (18, 1, 0, 5, 9), (19, 14, 13, 10, 12)]


def dodecahedron() -> list[Batch]:
    """glutSolidDodecahedron(): radius sqrt(3), each pentagon as 3 triangles, one batch."""
    return _polyhedron(_DODECA_V, _DODECA_F, _DODECA_N)


_R7, _R3 = 0.707106781187, 0.353553390594
_RHOMBIC_V = [(0, 0, 1), (_R7, 0, 0.5), (0, _R7, 0.5), (-_R7, 0, 0.5), (0, -_R7, 0.5),
              (_R7, _R7, 0), (-_R7, _R7, 0), (-_R7, -_R7, 0), (_R7, -_R7, 0), (_R7, 0, -0.5),
              (0, _R7, -0.5), (-_R7, 0, -0.5), (0, -_R7, -0.5), (0, 0, -1)]
_RHOMBIC_N = [(_R3, _R3, 0.5), (-_R3, _R3, 0.5), (-_R3, -_R3, 0.5), (_R3, -_R3, 0.5), (0, 1, 0),
              (-1, 0, 0), (0, -1, 0), (1, 0, 0), (_R3, _R3, -0.5), (-_R3, _R3, -0.5),
              (-_R3, -_R3, -0.5), (_R3, -_R3, -0.5)]
_RHOMBIC_F = [(0, 1, 5, 2), (0, 2, 6, 3), (0, 3, 7, 4), (0, 4, 8, 1), (5, 10, 6, 2),
              (6, 11, 7, 3), (7, 12, 8, 4), (8, 9, 5, 1), (5, 9, 13, 10), (6, 10, 13, 11),
              (7, 11, 13, 12), (8, 12, 13, 9)]


def rhombic_dodecahedron() -> list[Batch]:
    """glutSolidRhombicDodecahedron(): each rhombus as 2 triangles, one batch."""
    return _polyhedron(_RHOMBIC_V, _RHOMBIC_F, _RHOMBIC_N)


# -- the teapot ---------------------------------------------------------------------------

_SUBDIV = 8  # GLUT_SOLID_N_SUBDIV: an 8 x 8 grid of vertices per patch


def _bernstein(n: int) -> tuple[np.ndarray, np.ndarray]:
    """pregenBernstein/bernstein3: the cubic Bernstein weights and their derivatives at
    s / (n - 1), in freeglut's float expressions."""
    b0 = np.empty((n, 4), np.float32)
    b1 = np.empty((n, 4), np.float32)
    for s in range(n):
        x = _f(_f(s) / _f(n - 1.0))
        ix = _f(1) - x
        t = ix * ix
        b0[s, 0], b1[s, 0] = ix * t, _f(-3) * t
        b0[s, 1], b1[s, 1] = (_f(3) * x) * t, _f(3) * t - (_f(6) * x) * ix
        t = x * x
        b0[s, 2], b1[s, 2] = (_f(3) * t) * ix, (_f(6) * x) * ix - _f(3) * t
        b0[s, 3], b1[s, 3] = x * t, _f(3) * t
    return b0, b1


def _patch(cp: np.ndarray, b0: np.ndarray, b1: np.ndarray):
    """evalBezierWithNorm for one 4 x 4 patch: vertices and unit normals on the n x n grid
    (row u, column v), summed in freeglut's order in float32."""
    n = len(b0)
    verts = np.zeros((n, n, 3), np.float32)
    tan1 = np.zeros((n, n, 3), np.float32)
    tan2 = np.zeros((n, n, 3), np.float32)
    for i in range(4):
        v0 = np.zeros((n, 3), np.float32)  # over v, for this row i of control points
        v1 = np.zeros((n, 3), np.float32)
        for j in range(4):
            v0 = v0 + b0[:, j, None] * cp[i, j][None]
            v1 = v1 + b1[:, j, None] * cp[i, j][None]
        verts = verts + b0[:, i, None, None] * v0[None]
        tan1 = tan1 + b0[:, i, None, None] * v1[None]
        tan2 = tan2 + b1[:, i, None, None] * v0[None]
    nx = tan1[..., 1] * tan2[..., 2] - tan1[..., 2] * tan2[..., 1]
    ny = tan1[..., 2] * tan2[..., 0] - tan1[..., 0] * tan2[..., 2]
    nz = tan1[..., 0] * tan2[..., 1] - tan1[..., 1] * tan2[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        length = np.sqrt((nx * nx + ny * ny) + nz * nz)
        norms = np.stack([nx / length, ny / length, nz / length], axis=-1)
    return verts.reshape(-1, 3), norms.reshape(-1, 3)


def _copies(vals: np.ndarray, rotate: bool, n: int) -> list[np.ndarray]:
    """rotOrReflect: the patch and its 90/180/270-degree turns about +Y, or the patch and its
    mirror image in z (rows reversed to keep the winding)."""
    x, y, z = vals[:, 0], vals[:, 1], vals[:, 2]
    if rotate:
        return [vals, np.stack([z, y, -x], 1), np.stack([-x, y, -z], 1), np.stack([-z, y, x], 1)]
    mirrored = vals.reshape(n, n, 3)[::-1].reshape(-1, 3) * np.array([1, 1, -1], np.float32)
    return [vals, mirrored]


def _teapot_arrays(size: np.float32):
    """Vertices and normals of the 32 patches at this size, and the triangle indices."""
    b0, b1 = _bernstein(_SUBDIV)
    half = _f(2)
    z_offset = _f(1.575)
    verts, norms = [], []
    for p, patch in enumerate(_tp.PATCHES):
        c = _tp.CONTROL_POINTS[patch]
        # freeglut folds the original glRotated(270, 1, 0, 0), glScaled(size / 2) and the
        # translation by -1.575 along z into the control points.
        cp = np.stack([(c[:, 0] * size) / half, ((c[:, 2] - z_offset) * size) / half,
                       ((-c[:, 1]) * size) / half], axis=1).reshape(4, 4, 3)
        v, nrm = _patch(cp, b0, b1)
        if p == _tp.LID_TOP:
            nrm[:_SUBDIV] = (0, 1, 0)
        elif p == _tp.BOTTOM:
            nrm[:_SUBDIV] = (0, -1, 0)
        rotate = p < _tp.ROTATED
        verts += _copies(v, rotate, _SUBDIV)
        norms += _copies(nrm, rotate, _SUBDIV)
    return np.vstack(verts), np.vstack(norms)


def _teapot_index(patches: int) -> np.ndarray:
    n = _SUBDIV
    r, c = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    row1 = (r * n + c).ravel()
    row2 = row1 + n
    quad = np.stack([row1, row2, row2 + 1, row1, row2 + 1, row1 + 1], axis=1).ravel()
    return (np.arange(patches)[:, None] * n * n + quad[None]).ravel()


_teapot_normals: np.ndarray | None = None  # freeglut's normsTeapotS: made by the first call


def teapot(size) -> list[Batch]:
    """glutSolidTeapot(size): one GL_TRIANGLES batch, 32 patches x 7 x 7 quads x 2 triangles
    (9408 vertices); the teapot is centred vertically on the origin, lid up +Y, spout +X.
    As freeglut does, the normals are those computed at the size of the first call."""
    global _teapot_normals
    verts, norms = _teapot_arrays(_f(size))
    if _teapot_normals is None:
        _teapot_normals = norms
    return _draw(verts, _teapot_normals, _teapot_index(len(verts) // _SUBDIV ** 2), 1)
