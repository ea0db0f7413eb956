"""Built-in shapes, usable wherever a mesh file is: `shade render sphere:2`, `shade compare torus`.

  sphere[:K]       icosphere of radius 1, K subdivisions of the icosahedron (20 * 4^K faces), K = 3
  torus[:NU,NV]    torus R = 1, r = 0.4, NU sections around the axis, NV around the tube (2 NU NV faces), 32,16
  cube             unit cube, 8 shared vertices (12 faces)

A shape has at most MAX_FACES faces (sphere:9's 5,242,880; about 1.5 GB to render, like the
default --max-pixels image), so torus NU x NV is bounded too: faces(spec) counts them from the
spec, before anything is made, and no option raises this ceiling.

Spheres and tori carry their exact analytic vertex normals (`normals="file"`). `scaled(spec, f)`
gives the same shape with about f times the faces, regenerated on the exact surface: how the
comparison grid and the error view make their tessellation levels.
"""
from __future__ import annotations

import math
import re

import numpy as np

from .errors import ShadeError
from .options import MAX_SPHERE

SHAPES = ("sphere", "torus", "cube")
_SPEC = re.compile(r"^(sphere|torus|cube)(?::(.*))?$")
MAX_FACES = 20 * 4 ** MAX_SPHERE  # the ceiling of every shape: sphere:9's 5,242,880 faces


def is_shape(spec) -> bool:
    return isinstance(spec, str) and _SPEC.match(spec) is not None


def _params(spec: str) -> tuple[str, tuple[int, ...]]:
    name, args = _SPEC.match(spec).groups()
    usage = {"sphere": "sphere:K (K = 0..9 subdivisions)", "torus": "torus:NU,NV (each 3 or more)",
             "cube": "cube (no parameters)"}[name]
    defaults = {"sphere": (3,), "torus": (32, 16), "cube": ()}[name]
    if args is None:
        return name, defaults
    try:
        values = tuple(int(a) for a in args.split(","))
    except ValueError:
        values = ()
    ok = len(values) == len(defaults) and len(values) > 0
    if name == "sphere":
        ok = ok and 0 <= values[0] <= MAX_SPHERE
    if name == "torus":
        ok = ok and min(values) >= 3
        if ok and 2 * values[0] * values[1] > MAX_FACES:
            raise ShadeError(f"built-in shape {spec!r} has {2 * values[0] * values[1]} faces (2 NU NV), over the "
                             f"ceiling of {MAX_FACES} (sphere:9's) for a shape; choose a smaller NU and NV")
    if not ok:
        raise ShadeError(f"bad built-in shape {spec!r}; use {usage}")
    return name, values


def faces(spec: str) -> int:
    """The number of faces of a shape spec, from the spec alone (a ShadeError if it is malformed)."""
    name, p = _params(spec)
    if name == "sphere":
        return 20 * 4 ** p[0]
    return 2 * p[0] * p[1] if name == "torus" else 12


def make(spec: str):
    """The trimesh.Trimesh for a shape spec such as 'sphere:2' (CCW outward)."""
    import trimesh

    name, p = _params(spec)
    if name == "sphere":
        m = trimesh.creation.icosphere(subdivisions=p[0], radius=1.0)
        V = np.asarray(m.vertices)
        V = V / np.linalg.norm(V, axis=1, keepdims=True)  # exactly on the unit sphere
        return trimesh.Trimesh(V, m.faces, vertex_normals=V.copy(), process=False)
    if name == "torus":
        nu, nv = p
        R, r = 1.0, 0.4
        u = np.arange(nu) * (2 * math.pi / nu)
        v = np.arange(nv) * (2 * math.pi / nv)
        U, Vv = np.meshgrid(u, v, indexing="ij")
        N = np.stack([np.cos(Vv) * np.cos(U), np.cos(Vv) * np.sin(U), np.sin(Vv)], -1).reshape(-1, 3)
        C = np.stack([R * np.cos(U), R * np.sin(U), np.zeros_like(U)], -1).reshape(-1, 3)
        i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        a, b = i * nv + j, ((i + 1) % nu) * nv + j
        c, d = ((i + 1) % nu) * nv + (j + 1) % nv, i * nv + (j + 1) % nv
        F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
        return trimesh.Trimesh(C + r * N, F, vertex_normals=N, process=False)
    return trimesh.creation.box(extents=(1.0, 1.0, 1.0))


def scaled(spec: str, factor: float) -> str | None:
    """The spec of the same shape with about `factor` times the faces, or None when the shape
    has no such level (a cube, a sphere beyond K = 0..9 or at a factor that is not a power of 4)."""
    name, p = _params(spec)
    if name == "sphere":
        j = math.log(factor, 4)
        k = p[0] + round(j)
        return f"sphere:{k}" if abs(j - round(j)) < 1e-9 and 0 <= k <= MAX_SPHERE else None
    if name == "torus":
        s = math.sqrt(factor)
        nu, nv = round(p[0] * s), round(p[1] * s)
        return f"torus:{nu},{nv}" if min(nu, nv) >= 3 and 2 * nu * nv <= MAX_FACES else None
    return spec if factor == 1 else None
