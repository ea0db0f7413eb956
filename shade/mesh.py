"""Pipeline stage 1, the mesh: the Mesh, its diagnostics, scenes combined, and load_mesh.
(Reading files, shapes and trimesh objects is shade.loaders'; the normals and welding are
shade.geometry's; load_mesh joins them.)
"""
from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field

import numpy as np

from . import loaders
from .errors import ShadeError
from .options import NORMALS  # the vertex normal methods
from .loaders import MAX_FACES  # the budget load_mesh checks (scene.py counts a scene's against it too)
from .geometry import crease_normals, distinct_rows, face_normals, vertex_normals, weld



@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh ready to render: float64 positions, int64 faces, unit normals."""

    vertices: np.ndarray        # (n, 3) float64
    faces: np.ndarray           # (m, 3) int64, CCW = front
    face_normals: np.ndarray    # (m, 3) float64, unit, zero for zero-area faces
    vertex_normals: np.ndarray  # (n, 3) float64, unit
    name: str = "mesh"
    normals: str = "mean"
    notes: tuple = ()           # what the loader noticed (a missing .mtl or texture ...)
    materials: tuple = ()       # the file's materials (lighting.Material, None where a file says nothing)
    face_material: np.ndarray | None = None  # (m,) int64 index into materials
    vertex_kd: np.ndarray | None = None      # (n, 3) vertex (or face) colours, used as kd
    uv: np.ndarray | None = None             # (n, 2) texture coordinates, when a material has a texture
    position_id: np.ndarray | None = None    # (n,) vertices split only by material, colour or uv share an id:
                                             # normals, creases and diagnostics go by it, so no seams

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

    @functools.cached_property
    def diagnostics(self) -> dict:
        """Counts of what a renderer tolerates but a user may want to know about: zero-area and
        duplicate faces, boundary and non-manifold edges, and edges whose two faces disagree
        on the winding (one of them is lit from behind)."""
        F, n = self.faces, len(self.vertices)
        if self.position_id is not None:  # the surface's topology, not the splits for materials or uv
            F, n = self.position_id[F], int(self.position_id.max()) + 1
        zero = int((~np.any(self.face_normals != 0.0, axis=1)).sum())
        dup = len(F) - len(distinct_rows(np.sort(F, axis=1)))
        # each face once, rotated to start at its lowest index (the winding kept); no repeated index
        F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 2] != F[:, 0])]
        F = distinct_rows(np.take_along_axis(F, (np.argmin(F, axis=1)[:, None] + np.arange(3)) % 3, axis=1))
        a, b = F.ravel(), F[:, [1, 2, 0]].ravel()
        # one sort of (undirected edge, direction bit): each edge's faces end up side by side
        key = np.sort((np.minimum(a, b) * n + np.maximum(a, b)) * 2 + (a < b))
        edge, forward = key >> 1, key & 1
        start = np.flatnonzero(np.r_[True, edge[1:] != edge[:-1]])
        uses = np.diff(np.r_[start, len(edge)])
        # a manifold edge (two faces) is consistent when the faces run along it in opposite directions
        pair = start[uses == 2]
        mixed = int((forward[pair] == forward[pair + 1]).sum())
        return dict(zero_area_faces=zero, duplicate_faces=int(dup), boundary_edges=int((uses == 1).sum()),
                    non_manifold_edges=int((uses > 2).sum()), inconsistent_edges=mixed)

    def with_normals(self, method: str) -> "Mesh":
        """The same mesh with its vertex normals recomputed by another method."""
        if method == "file":
            raise ShadeError("normals 'file' need the mesh file: pass its path, not a prepared Mesh")
        return dataclasses.replace(self, vertex_normals=vertex_normals(self.vertices, self.faces, method,
                                                                       ids=self.position_id), normals=method)


    def with_crease(self, degrees: float) -> "Mesh":
        """The mesh with every edge sharper than `degrees` kept hard: each face corner gets the
        normal of the faces at its vertex whose normals lie within `degrees` of its own face's
        (weighted by this mesh's normals method), and a vertex is split into one vertex per
        distinct corner normal. A cube at 30 degrees gets 24 vertices and flat faces."""
        if self.normals == "file":
            raise ShadeError("--crease recomputes the vertex normals; it does not apply to --normals file")
        if not (isinstance(degrees, (int, float)) and 0.0 <= degrees <= 180.0):
            raise ShadeError(f"crease angle must be from 0 to 180 degrees, got {degrees!r}")
        N = crease_normals(self.vertices, self.faces, degrees, self.normals, ids=self.position_id)  # per corner
        key = np.ascontiguousarray(np.hstack([self.faces.reshape(-1, 1).astype(np.float64), N.reshape(-1, 3)])) + 0.0
        rows = key.view(np.dtype((np.void, key.dtype.itemsize * 4))).ravel()
        _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
        order = np.lexsort((first, self.faces.ravel()[first]))  # by old vertex, then first corner: unsplit keeps its id
        rank = np.empty(len(first), np.int64)
        rank[order] = np.arange(len(first))
        keep = first[order]
        faces = rank[inverse.ravel()].reshape(-1, 3)
        old = self.faces.ravel()[keep]
        return dataclasses.replace(self, vertices=self.vertices[old], faces=faces,
                                   vertex_normals=np.ascontiguousarray(N.reshape(-1, 3)[keep]),
                                   vertex_kd=None if self.vertex_kd is None else self.vertex_kd[old],
                                   uv=None if self.uv is None else self.uv[old],
                                   position_id=old if self.position_id is None else self.position_id[old])


def combine(parts, name: str = "scene") -> "Mesh":
    """One Mesh of several (mesh, Material) pairs: each material over the mesh's own materials
    (a kd also replaces its vertex colours); faces, materials and colours renumbered."""
    from .lighting import DEFAULT_MATERIAL, Material

    meshes = [m for m, _ in parts]
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes])
    materials, face_material, colours = [], [], []
    any_colours = any(m.vertex_kd is not None and o.kd is None for m, o in parts)
    for (m, over), off in zip(parts, offsets):
        own = m.materials or (Material(),)
        fm = np.zeros(len(m.faces), np.int64) if m.face_material is None else m.face_material
        face_material.append(fm + len(materials))
        materials += [over.over(x) for x in own]
        if any_colours:
            if m.vertex_kd is not None and over.kd is None:
                colours.append(m.vertex_kd)
            else:  # the kd of each vertex's material (materials split vertices, so one per vertex)
                vm = np.zeros(len(m.vertices), np.int64)
                vm[m.faces.ravel()] = np.repeat(fm, 3)
                kd = np.array([over.over(x).over(DEFAULT_MATERIAL).kd for x in own])
                colours.append(kd[vm])
    ids, base = [], 0
    for m in meshes:
        own = np.arange(len(m.vertices)) if m.position_id is None else m.position_id
        ids.append(own + base)
        base += int(own.max()) + 1 if len(own) else 0
    uv = None
    if any(m.uv is not None for m in meshes):
        uv = np.concatenate([m.uv if m.uv is not None else np.zeros((len(m.vertices), 2)) for m in meshes])
    return Mesh(np.concatenate([m.vertices for m in meshes]),
                np.concatenate([m.faces + o for m, o in zip(meshes, offsets)]),
                np.concatenate([m.face_normals for m in meshes]), np.concatenate([m.vertex_normals for m in meshes]),
                name=name, normals=meshes[0].normals, notes=sum((m.notes for m in meshes), ()),
                materials=tuple(materials), face_material=np.concatenate(face_material),
                vertex_kd=np.concatenate(colours) if any_colours else None, uv=uv, position_id=np.concatenate(ids))


def load_mesh(source, normals: str = "mean", max_unpacked: int | None = None, max_faces: int = MAX_FACES) -> Mesh:
    """Load a mesh file (any format trimesh reads, archives too), a built-in shape ('sphere:3',
    see shapes.py), or take a trimesh.Trimesh/Scene; compute normals. max_unpacked: the bytes an
    archive may unpack to and companion files (MTL, textures, glTF buffers) may add [default:
    $SHADE_MAX_UNPACKED, else 1 GiB]; max_faces: the faces the mesh may have, counted before any
    is copied (a shape from its spec, before it is made) [default: MAX_FACES, 6 million]. Only the
    caller raises either, never the file. The reading is loaders.load's; the geometry is here.
    A mesh file read before comes from the parsed-mesh cache (shade/meshcache.py: the same
    arrays, the limits checked again; SHADE_MESH_CACHE=0 turns it off)."""
    if isinstance(source, Mesh):  # already in memory: nothing left to protect
        return source if normals == source.normals else source.with_normals(normals)
    if normals not in NORMALS:
        raise ShadeError(f"unknown normals method {normals!r}; choose one of {', '.join(NORMALS)}")
    from .meshcache import Lookup

    cache = Lookup(source, normals, max_unpacked)
    if (fields := cache.get(max_faces)) is not None:
        diagnostics = fields.pop("diagnostics")
        mesh = Mesh(**fields)
        mesh.__dict__["diagnostics"] = diagnostics  # the cached_property's value, as counted when stored
        return mesh
    info = {}
    data = loaders.load(source, max_unpacked, max_faces, info)
    if normals == "file" and data.normals is None:
        raise ShadeError(f"{data.path} stores no vertex normals; use --normals mean, area or angle")
    # Merge vertices that share a position (and normal, when the file has normals), so that
    # a triangle soup such as STL gets shared vertices and smooth normals. Vertices of different
    # materials, colours or (when a material is textured) uv stay apart; their normals are still
    # summed by position (ids), so smooth normals have no seams along UV seams or material borders.
    vertices, faces, stored, vmat, colours, uv = weld(data.vertices, data.faces, data.normals,
                                                       data.vertex_material, data.kd, data.uv)
    vertices, faces = np.ascontiguousarray(vertices), np.ascontiguousarray(faces)
    ids = None
    if vmat is not None or uv is not None:  # split for materials, colours or uv: normals go by position
        ids = weld(vertices, np.arange(len(vertices)), stored)[1]
    Nf, _ = face_normals(vertices, faces)
    Nv = vertex_normals(vertices, faces, normals, stored, ids=ids)
    mesh = Mesh(vertices, faces, Nf, Nv, name=data.name, normals=normals, notes=data.notes, materials=data.materials,
                face_material=data.face_material, vertex_kd=None if colours is None else np.ascontiguousarray(colours),
                uv=None if uv is None else np.ascontiguousarray(uv), position_id=ids)
    cache.put(mesh, info.get("counted", 0), info)
    return mesh
