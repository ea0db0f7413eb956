"""Geometry: face normals, vertex normals (by method), crease normals, welding shared positions.

Face normal (CCW = front):  Nf = normalize((v1 - v0) x (v2 - v0)); zero for a zero-area face.
Vertex normal, by method:
  mean   Nv = sum(Nk) / |sum(Nk)|, Nk the UNIT normals of the faces sharing the vertex (lecture)
  area   the same sum over the unnormalised cross products (area weights)
  angle  the unit normals weighted by the corner angle at the vertex
  file   normals stored in the file
A sum that is zero (normals that cancel) falls back to the normal of one face of the vertex.
Plain numpy over arrays; the Mesh (shade/mesh.py) and the readers (shade/loaders.py) call it.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import ShadeError
from .options import NORMALS  # the vertex normal methods


def crease_normals(vertices, faces, degrees: float, method: str = "mean", chunk: int = 4_000_000,
                   ids=None) -> np.ndarray:
    """(m, 3, 3) unit normal at each face corner: N = normalize(sum of w_g over the faces g at the
    corner's vertex with Nf_g . Nf_f >= cos(degrees)), w_g the method's weight (mean: Nf_g, area:
    the cross product, angle: Nf_g times g's angle at the vertex); a zero sum gives Nf_f."""
    unit, cross = face_normals(vertices, faces)
    weight = {"mean": np.repeat(unit[:, None, :], 3, axis=1), "area": np.repeat(cross[:, None, :], 3, axis=1),
              "angle": unit[:, None, :] * _corner_angles(vertices, faces)[:, :, None]}[method].reshape(-1, 3)
    cos = math.cos(math.radians(degrees))
    cv = faces.ravel() if ids is None else ids[faces.ravel()]  # corners at one position meet, whatever their uv
    cf = np.repeat(np.arange(len(faces)), 3)
    cs = np.argsort(cv, kind="stable")  # corners grouped by vertex
    d = np.bincount(cv, minlength=len(vertices) if ids is None else int(ids.max()) + 1)
    start = np.cumsum(d) - d
    reps = d[cv[cs]]  # each corner pairs with every corner at its vertex
    out = np.zeros((len(cv), 3))
    ends = np.cumsum(reps)
    lo = 0
    while lo < len(cs):  # chunks of about `chunk` pairs keep the memory flat
        hi = max(lo + 1, int(np.searchsorted(ends, ends[lo] - reps[lo] + chunk, side="right")))
        r = reps[lo:hi]
        I = np.repeat(np.arange(lo, hi), r)
        J = start[cv[cs[I]]] + np.arange(len(I)) - np.repeat(np.cumsum(r) - r, r)
        i, j = cs[I], cs[J]
        near = np.einsum("ij,ij->i", unit[cf[i]], unit[cf[j]]) >= cos
        near |= i == j
        i, j = i[near], j[near]
        for c in range(3):
            out[:, c] += np.bincount(i, weight[j, c], minlength=len(cv))
        lo = hi
    N = normalize_rows(out)
    bad = ~np.any(N != 0.0, axis=1)
    N[bad] = unit[cf[bad]]
    return N.reshape(-1, 3, 3)


def distinct_rows(A: np.ndarray) -> np.ndarray:
    """The distinct rows of an integer array, sorted (np.unique(axis=0) is many times slower).
    Rows of non-negative values small enough to pack into one int64 are sorted as that one key
    (a single sort, 5-10 times faster than lexsort on three columns; the same order)."""
    if len(A) == 0:
        return A
    lo, hi = int(A.min()), int(A.max()) + 1
    if lo >= 0 and A.ndim == 2 and hi ** A.shape[1] < 2 ** 62:
        key = np.zeros(len(A), np.int64)
        for c in range(A.shape[1]):
            key = key * hi + A[:, c]
        key = np.sort(key)  # equal keys are equal rows: no order among them to keep
        key = key[np.r_[True, key[1:] != key[:-1]]]
        out = np.empty((len(key), A.shape[1]), A.dtype)
        for c in range(A.shape[1] - 1, -1, -1):
            key, out[:, c] = np.divmod(key, hi)
        return out
    s = A[np.lexsort(A.T[::-1])]
    return s[np.r_[True, np.any(s[1:] != s[:-1], axis=1)]]


def normalize_rows(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1, keepdims=True)
    out = np.zeros_like(v)
    np.divide(v, n, out=out, where=n > 0)
    return out


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (unit Nf, cross product (v1-v0) x (v2-v0)) per face. The cross product is taken of
    the mesh scaled by a power of two (exact) to a unit box, so that its unit normal neither
    overflows nor underflows at 1e30 or 1e-30."""
    extent = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 0.0
    scale = 2.0 ** -np.frexp(extent)[1] if extent > 0.0 else 1.0
    v0, v1, v2 = (vertices[faces[:, k]] * scale for k in range(3))
    cross = np.cross(v1 - v0, v2 - v0)
    return normalize_rows(cross), cross / (scale * scale)  # exact: the same bits as unscaled


def _corner_angles(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m, 3) interior angle of each face at each of its corners."""
    p = vertices[faces]
    angles = np.zeros(faces.shape, dtype=np.float64)
    for k in range(3):
        a = normalize_rows(p[:, (k + 1) % 3] - p[:, k])
        b = normalize_rows(p[:, (k + 2) % 3] - p[:, k])
        angles[:, k] = np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0))
    return angles


def vertex_normals(vertices, faces, method="mean", file_normals=None, ids=None) -> np.ndarray:
    """Unit vertex normals by `method` (see module docstring); zero sums fall back to a face normal.
    Method 'file' needs file_normals, the (n, 3) normals stored in the file. With ids
    (Mesh.position_id), the sums run over every vertex of the same id, so vertices split for
    materials, colours or uv keep one smooth normal."""
    if method not in NORMALS:
        raise ShadeError(f"unknown normals method {method!r}; choose one of {', '.join(NORMALS)}")
    if ids is not None and method != "file":
        first = np.empty(int(ids.max()) + 1, np.int64)
        first[ids[::-1]] = np.arange(len(ids))[::-1]  # one vertex of each id stands for its position
        return vertex_normals(vertices[first], ids[faces], method)[ids]
    unit, cross = face_normals(vertices, faces)
    n = len(vertices)
    if method == "file":  # load_mesh refuses a file without normals before it gets here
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
    out = normalize_rows(summed)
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


def weld(V, F, *attrs):
    """Merge vertices with bit-identical positions and attributes (file normals, material,
    colours; None = absent): any scale, no tolerance. Vertices keep the order of their first
    use; -0.0 and 0.0 count as equal. Returns V, F and the attributes of the kept vertices."""
    key = np.ascontiguousarray(np.hstack([V] + [a.reshape(len(V), -1) for a in attrs if a is not None])) + 0.0
    rows = key.view(np.dtype((np.void, key.dtype.itemsize * key.shape[1]))).ravel()
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty(len(first), np.int64)
    rank[order] = np.arange(len(first))
    keep = first[order]
    return (V[keep], rank[inverse.ravel()][F], *(None if a is None else a[keep] for a in attrs))
