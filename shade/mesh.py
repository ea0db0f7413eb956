"""Pipeline stage 1, the mesh: load with trimesh, face normals, vertex normals.

Face normal (CCW = front):  Nf = normalize((v1 - v0) x (v2 - v0)); zero for a zero-area face.
Vertex normal, by method:
  mean   Nv = sum(Nk) / |sum(Nk)|, Nk the UNIT normals of the faces sharing the vertex (lecture)
  area   the same sum over the unnormalised cross products (area weights)
  angle  the unit normals weighted by the corner angle at the vertex
  file   normals stored in the file
A sum that is zero (normals that cancel) falls back to the normal of one face of the vertex.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field

import numpy as np

from .errors import ShadeError

NORMALS = ("mean", "area", "angle", "file")


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh ready to render: float64 positions, int64 faces, unit normals."""

    vertices: np.ndarray        # (n, 3) float64
    faces: np.ndarray           # (m, 3) int64, CCW = front
    face_normals: np.ndarray    # (m, 3) float64, unit, zero for zero-area faces
    vertex_normals: np.ndarray  # (n, 3) float64, unit
    name: str = "mesh"
    normals: str = "mean"

    def __post_init__(self):
        used = np.zeros(len(self.vertices), dtype=bool)
        used[self.faces.ravel()] = True
        v = self.vertices[used]
        object.__setattr__(self, "bounds", np.array([v.min(axis=0), v.max(axis=0)]))

    bounds: np.ndarray = field(init=False, repr=False)  # (2, 3) box of the vertices faces use

    @functools.cached_property
    def normals_and_positions(self) -> np.ndarray:
        """(n, 6) [Nv | V]: what Phong interpolates, made once per mesh."""
        return np.ascontiguousarray(np.hstack([self.vertex_normals, self.vertices]))

    def with_normals(self, method: str) -> "Mesh":
        """The same mesh with its vertex normals recomputed by another method."""
        if method == "file":
            raise ShadeError("normals 'file' need the mesh file: pass its path, not a prepared Mesh")
        return Mesh(self.vertices, self.faces, self.face_normals,
                    vertex_normals(self.vertices, self.faces, method), name=self.name, normals=method)


def _normalize_rows(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1, keepdims=True)
    out = np.zeros_like(v)
    np.divide(v, n, out=out, where=n > 0)
    return out


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (unit Nf, unnormalised cross product (v1-v0) x (v2-v0)) per face."""
    v0, v1, v2 = (vertices[faces[:, k]] for k in range(3))
    cross = np.cross(v1 - v0, v2 - v0)
    return _normalize_rows(cross), cross


def _corner_angles(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m, 3) interior angle of each face at each of its corners."""
    p = vertices[faces]
    angles = np.zeros(faces.shape, dtype=np.float64)
    for k in range(3):
        a = _normalize_rows(p[:, (k + 1) % 3] - p[:, k])
        b = _normalize_rows(p[:, (k + 2) % 3] - p[:, k])
        angles[:, k] = np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0))
    return angles


def vertex_normals(vertices, faces, method="mean", file_normals=None) -> np.ndarray:
    """Unit vertex normals by `method` (see module docstring); zero sums fall back to a face normal."""
    if method not in NORMALS:
        raise ShadeError(f"unknown normals method {method!r}; choose one of {', '.join(NORMALS)}")
    unit, cross = face_normals(vertices, faces)
    n = len(vertices)
    if method == "file":
        if file_normals is None:
            raise ShadeError("the mesh file stores no vertex normals; use --normals mean, area or angle")
        summed = np.asarray(file_normals, dtype=np.float64)
    else:
        if method == "mean":
            weighted = np.repeat(unit[:, None, :], 3, axis=1)
        elif method == "area":
            weighted = np.repeat(cross[:, None, :], 3, axis=1)
        else:
            weighted = unit[:, None, :] * _corner_angles(vertices, faces)[:, :, None]
        corners = faces.ravel()
        w = weighted.reshape(-1, 3)
        summed = np.stack([np.bincount(corners, w[:, c], minlength=n) for c in range(3)], axis=1)
    out = _normalize_rows(summed)
    # Fallback: a vertex whose sum is zero takes the normal of its first face that has one.
    bad = ~np.any(out != 0.0, axis=1)
    if bad.any():
        has = np.any(unit != 0.0, axis=1)
        corner_face = np.repeat(np.arange(len(faces)), 3)
        corners = faces.ravel()
        keep = has[corner_face]
        cv, cf = corners[keep][::-1], corner_face[keep][::-1]
        first = np.full(n, -1, dtype=np.int64)
        first[cv] = cf  # reversed, so the lowest face index is written last and wins
        fix = bad & (first >= 0)
        out[fix] = unit[first[fix]]
    return out


def _read(path: str):
    """trimesh.load with the errors a user can act on."""
    import trimesh

    if not os.path.exists(path):
        raise ShadeError(f"mesh file not found: {path}")
    if os.path.isdir(path):
        raise ShadeError(f"{path} is a folder, not a mesh file")
    try:
        loaded = trimesh.load(path, process=False)  # processing would silently drop NaN vertices
    except Exception as exc:  # trimesh raises many types; the user needs the file and the reason
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ShadeError(f"cannot read mesh {path}: {reason}") from exc
    return loaded


def load_mesh(source, normals: str = "mean") -> Mesh:
    """Load a mesh file (any format trimesh reads) or take a trimesh.Trimesh/Scene; compute normals."""
    import trimesh

    name = "mesh"
    if isinstance(source, Mesh):
        return source if normals == source.normals else source.with_normals(normals)
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        name = os.path.splitext(os.path.basename(path))[0]
        loaded = _read(path)
    else:
        loaded = source
        path = "mesh"
    if isinstance(loaded, trimesh.Scene):
        # A scene (glTF, multi-solid STL ...): every geometry with its node transform applied.
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)] if loaded.geometry else []
        loaded = trimesh.util.concatenate(meshes) if meshes else None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise ShadeError(
            f"{path} has no triangle faces (empty file or a point cloud?); shade renders triangle meshes")
    faces = np.asarray(loaded.faces)
    nv = len(loaded.vertices)
    if faces.min() < 0 or faces.max() >= nv:
        raise ShadeError(f"{path}: faces index vertices that do not exist (only {nv} vertices)")
    finite = np.isfinite(np.asarray(loaded.vertices, dtype=np.float64)).all(axis=1)
    if not finite.all():
        bad = np.flatnonzero(~finite)
        raise ShadeError(
            f"{path}: {len(bad)} vertices have NaN or infinite coordinates (first: vertex {bad[0]}); "
            "repair the mesh before rendering")
    # Merge vertices that share a position (and normal, when the file has normals), so that
    # a triangle soup such as STL gets shared vertices and smooth normals.
    loaded = loaded.copy() if loaded is source else loaded
    loaded.process(validate=False)
    vertices = np.ascontiguousarray(loaded.vertices, dtype=np.float64)
    faces = np.ascontiguousarray(loaded.faces, dtype=np.int64)
    # trimesh keeps normals read from the file in its cache; computed ones are never cached on load.
    stored = loaded._cache.cache.get("vertex_normals") if normals == "file" else None
    if normals == "file" and stored is not None and len(stored) != len(vertices):
        stored = None
    Nf, _ = face_normals(vertices, faces)
    Nv = vertex_normals(vertices, faces, normals, stored)
    return Mesh(vertices, faces, Nf, Nv, name=name, normals=normals)
