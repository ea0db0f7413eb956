"""Pipeline stage 3, the vertex stage: clip coordinates and what each mode interpolates.

  flat     the lighting model once per triangle, at its centroid (v0 + v1 + v2)/3 with Nf
  gouraud  the lighting model at each vertex with Nv, clamped to [0, 1] before interpolation
  phong    nothing lit yet: the vertex normal N and world position P are interpolated (and kd,
           when vertex colours vary it within faces, and uv)
Textured, every mode does what OpenGL's modulate with a separate specular colour does:
    I = min(1, texture(uv) clamp(ka Ia + sum kd NL ...) + clamp(sum ks (V.R)^ns ...))
flat at the centroid, Gouraud with both parts clamped at the vertices and interpolated, Phong per
pixel.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels import launch
from .kernels.lighting import sample_points, shade_faces, shade_points, shade_points_split
from .kernels.vertex import to_clip

MODES = ("flat", "gouraud", "phong")


@dataclass(frozen=True, eq=False)
class Lighting:
    """Everything the lighting kernel takes, packed once per draw: the lights, the material
    tables (ka, ks: k x 3, ns: k), the viewer; and per face and per vertex the material index
    and the diffuse reflectance kd (lighting.material_tables)."""

    lights: np.ndarray  # (n, LIGHT_WIDTH)
    ka: np.ndarray
    ks: np.ndarray
    ns: np.ndarray
    Ia: np.ndarray
    eye: np.ndarray
    Vd: np.ndarray      # the distant viewer's constant V: toward the camera
    blinn: bool
    infinite: bool
    two_sided: bool
    fmat: np.ndarray    # (m,) material of each face
    fkd: np.ndarray     # (m, 3) kd of each face (flat, and Phong when kd does not vary)
    vmat: np.ndarray    # (n,) material of each vertex
    vkd: np.ndarray     # (n, 3) kd of each vertex (Gouraud; Phong interpolates it when varying)
    varying: bool = False
    tex: np.ndarray = None    # the materials' textures, packed (lighting.pack_textures)
    tinfo: np.ndarray = None  # (k, 3) offset, width, height of each material's texture

    def args(self):
        """What illuminate takes besides the point: lights, material tables, Ia, the viewer."""
        return (self.lights, self.ka, self.ks, self.ns, self.Ia, self.eye, self.Vd,
                self.blinn, self.infinite, self.two_sided)

    def draw_args(self):
        """What the draw kernels take: each face's material and kd, the textures, then args()."""
        return (self.fmat, self.fkd, self.tex, self.tinfo) + self.args()


def clip_coordinates(vertices: np.ndarray, clip_from_world: np.ndarray) -> np.ndarray:
    out = np.empty((len(vertices), 4))
    to_clip(vertices, np.ascontiguousarray(clip_from_world), out)
    return out


def vertex_stage(mesh, mode: str, lighting: Lighting, workers: int = 1):
    """Per-vertex attributes (n, K) and per-face colours (m, 3) for `mode`."""
    V, F = mesh.vertices, mesh.faces
    textured = mesh.uv is not None
    if mode == "flat":
        face_rgb = np.empty((len(F), 3))
        if textured:  # at the centroid: texture(uv) (ambient + diffuse) + specular, as Gouraud and Phong
            t, parts = np.empty((len(F), 3)), np.empty((len(F), 6))
            launch(sample_points, workers, np.ascontiguousarray(mesh.uv[F].mean(axis=1)), lighting.fmat,
                   lighting.tex, lighting.tinfo, t)
            launch(shade_points_split, workers, np.ascontiguousarray(V[F].mean(axis=1)), mesh.face_normals,
                   lighting.fkd, lighting.fmat, *lighting.args(), parts)
            face_rgb[:] = np.minimum(1.0, t * parts[:, :3] + parts[:, 3:])
            return np.empty((len(V), 0)), face_rgb
        launch(shade_faces, workers, V, F, mesh.face_normals, lighting.fkd, lighting.fmat, *lighting.args(), face_rgb)
        return np.empty((len(V), 0)), face_rgb
    if mode == "gouraud":
        if textured:  # (ambient + diffuse, specular) at the vertices, and uv: I = texture(uv) first + second
            parts = np.empty((len(V), 6))
            launch(shade_points_split, workers, V, mesh.vertex_normals, lighting.vkd, lighting.vmat, *lighting.args(),
                   parts)
            return np.ascontiguousarray(np.hstack([parts, mesh.uv])), np.empty((0, 3))
        vertex_rgb = np.empty((len(V), 3))
        launch(shade_points, workers, V, mesh.vertex_normals, lighting.vkd, lighting.vmat, *lighting.args(),
               vertex_rgb)
        return vertex_rgb, np.empty((0, 3))
    if lighting.varying or textured:
        extra = ([lighting.vkd] if lighting.varying else []) + ([mesh.uv] if textured else [])
        return np.ascontiguousarray(np.hstack([mesh.normals_and_positions] + extra)), np.empty((0, 3))
    return mesh.normals_and_positions, np.empty((0, 3))
