"""Pipeline stage 3, the vertex stage: clip coordinates and what each mode interpolates.

  flat     the lighting model once per triangle, at its centroid (v0 + v1 + v2)/3 with Nf, or
           (flat_at='vertex', OpenGL's GL_FLAT) at its provoking vertex, the last one v2, with that
           vertex's own normal Nv and kd (its vertex colour, else the face's material kd)
  gouraud  the lighting model at each vertex with Nv, clamped to [0, 1] before interpolation
  phong    nothing lit yet: the vertex normal N and world position P are interpolated (and kd,
           when vertex colours vary it within faces, and uv)
Textured, every mode does what OpenGL's modulate with a separate specular colour does:
    I = min(1, texture(uv) clamp(ka Ia + sum kd NL ...) + clamp(sum ks (V.R)^ns ...))
flat at the centroid (or the provoking vertex, with its uv), Gouraud with both parts clamped at the
vertices and interpolated, Phong per pixel.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kernels import launch
from .kernels.lighting import light_points, light_points_scratch, sample_points, shade_points_split
from .kernels.vertex import to_clip
from .options import FLAT_AT, MODES  # noqa: F401  (the modes this stage serves)



class Layout(NamedTuple):
    """Where the vertex stage puts each attribute in a row of the attributes it returns: the first
    column of each, -1 where the layout has none; width K columns in all. The scan converter is
    compiled for one layout (kernels/raster.py draw_kernel), so these are constants in its code.

      gouraud   I (r g b; textured: ambient + diffuse), S (textured: specular r g b), uv
      phong     N, P (world position), kd (vertex colours), uv
      normal map N (the NORMAL kernel)
    """

    width: int = 0
    I: int = -1
    S: int = -1
    N: int = -1
    P: int = -1
    kd: int = -1
    uv: int = -1

    @classmethod
    def of(cls, mode: str, textured: bool = False, varying: bool = False) -> "Layout":
        """The layout of a mode's attributes: textured adds uv (Gouraud: and the specular part
        apart), varying (vertex colours) adds kd to Phong's; flat interpolates nothing."""
        if mode == "flat":
            return cls()
        if mode == "gouraud":
            return cls(width=8, I=0, S=3, uv=6) if textured else cls(width=3, I=0)
        kd = 6 if varying else -1
        uv = 6 + 3 * varying if textured else -1
        return cls(width=6 + 3 * varying + 2 * textured, N=0, P=3, kd=kd, uv=uv)

    @property
    def names(self) -> tuple:
        """The name of every column, in order (the trace view's)."""
        out = [""] * self.width
        for start, names in ((self.I, ("r", "g", "b")), (self.S, ("sr", "sg", "sb")), (self.N, ("Nx", "Ny", "Nz")),
                             (self.P, ("Px", "Py", "Pz")), (self.kd, ("kdr", "kdg", "kdb")), (self.uv, ("u", "v"))):
            if start >= 0:
                out[start:start + len(names)] = names
        return tuple(out)


NORMAL_MAP = Layout(width=3, N=0)
"""The normal map's layout (kernels/raster.py NORMAL): the vertex normal alone."""


def clip_coordinates(vertices: np.ndarray, clip_from_world: np.ndarray) -> np.ndarray:
    """(n, 4) homogeneous clip coordinates of world positions. A render does not make this array:
    clip.setup(vertices, ..., clip_from_world=M) computes the same numbers inside its vertex pass."""
    out = np.empty((len(vertices), 4))
    to_clip(vertices, np.ascontiguousarray(clip_from_world), out)
    return out


NO_FACES = np.zeros((0, 3), np.int64)
OWN = np.zeros(0, np.int64)  # light_points: each point's row of fmat is its own index


def _light_points(workers: int, P, F, N, KD, M, lighting, out) -> None:
    """out = the lighting model at the points P (or the centroids of the faces F of the vertices P), in
    float32 vector code: kernels/lighting.light_points, with Phong's deferred lighting (M: each point's
    row of the materials' fmat; OWN: its own index)."""
    from .kernels.raster import PHONG
    from .raster import shader_of

    launch(light_points, workers, P, F, np.ascontiguousarray(N), np.ascontiguousarray(KD), M, *lighting,
           shader_of(PHONG, lighting), out, scratch=light_points_scratch)


def vertex_stage(mesh, mode: str, lighting, workers: int = 1, flat_at: str = "centroid"):
    """Per-vertex attributes (n, K), per-face colours (m, 3) and the attributes' Layout for `mode`,
    lit with `lighting` (lighting.Lighting); flat lights each face at `flat_at` (FLAT_AT)."""
    V, F = mesh.vertices, mesh.faces
    mat = lighting.materials
    textured = mesh.uv is not None
    layout = Layout.of(mode, textured, mat.varying)
    if mode == "flat":
        face_rgb = np.empty((len(F), 3))
        vertex = FLAT_AT.index(flat_at) == 1  # GL_FLAT: at the provoking (last) vertex v2, its Nv and own kd
        pv = F[:, 2]
        N = np.ascontiguousarray(mesh.vertex_normals[pv]) if vertex else mesh.face_normals
        kd = np.ascontiguousarray(mat.vkd[pv]) if vertex and mat.varying else mat.fkd  # centroid: vertex colours' mean
        if textured:  # texture(uv) (ambient + diffuse) + specular, as Gouraud and Phong
            P, uv = (V[pv], mesh.uv[pv]) if vertex else (V[F].mean(axis=1), mesh.uv[F].mean(axis=1))
            t, parts = np.empty((len(F), 3)), np.empty((len(F), 6))
            launch(sample_points, workers, np.ascontiguousarray(uv), mat.fmat, mat.tex, mat.tinfo, t)
            launch(shade_points_split, workers, np.ascontiguousarray(P), N, kd, mat.fmat, *lighting, parts)
            face_rgb[:] = np.minimum(1.0, t * parts[:, :3] + parts[:, 3:])
        elif vertex:
            _light_points(workers, np.ascontiguousarray(V[pv]), NO_FACES, N, kd, OWN, lighting, face_rgb)
        else:
            _light_points(workers, V, F, N, kd, OWN, lighting, face_rgb)
        return np.empty((len(V), 0)), face_rgb, layout
    if mode == "gouraud":
        if textured:  # (ambient + diffuse, specular) at the vertices, and uv: I = texture(uv) first + second
            parts = np.empty((len(V), 6))
            launch(shade_points_split, workers, V, mesh.vertex_normals, mat.vkd, mat.vmat, *lighting, parts)
            return np.ascontiguousarray(np.hstack([parts, mesh.uv])), np.empty((0, 3)), layout
        vertex_rgb = np.empty((len(V), 3))
        ids = lighting._replace(materials=mat._replace(fmat=np.arange(len(mat.ka), dtype=mat.fmat.dtype)))
        _light_points(workers, V, NO_FACES, mesh.vertex_normals, mat.vkd, mat.vmat, ids, vertex_rgb)
        return vertex_rgb, np.empty((0, 3)), layout
    if mat.varying or textured:  # N, P, then kd, then uv (Layout.of)
        extra = ([mat.vkd] if mat.varying else []) + ([mesh.uv] if textured else [])
        return np.ascontiguousarray(np.hstack([mesh.normals_and_positions] + extra)), np.empty((0, 3)), layout
    return mesh.normals_and_positions, np.empty((0, 3)), layout
