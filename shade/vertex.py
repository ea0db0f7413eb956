"""Pipeline stage 3, the vertex stage: clip coordinates and what each mode interpolates.

  flat     the lighting model once per triangle, at its centroid (v0 + v1 + v2)/3 with Nf
  gouraud  the lighting model at each vertex with Nv, clamped to [0, 1] before interpolation
  phong    nothing lit yet: the vertex normal N and world position P are interpolated
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels import launch
from .kernels.lighting import shade_faces, shade_points
from .kernels.vertex import to_clip

MODES = ("flat", "gouraud", "phong")


@dataclass(frozen=True, eq=False)
class Lighting:
    """Everything the lighting kernel takes, packed once per draw."""

    lights: np.ndarray  # (n, LIGHT_WIDTH)
    ka: np.ndarray
    kd: np.ndarray
    ks: np.ndarray
    ns: float
    Ia: np.ndarray
    eye: np.ndarray
    Vd: np.ndarray      # the distant viewer's constant V: toward the camera
    blinn: bool
    infinite: bool
    two_sided: bool

    def args(self):
        return (self.lights, self.ka, self.kd, self.ks, self.ns, self.Ia, self.eye, self.Vd,
                self.blinn, self.infinite, self.two_sided)


def clip_coordinates(vertices: np.ndarray, clip_from_world: np.ndarray) -> np.ndarray:
    out = np.empty((len(vertices), 4))
    to_clip(vertices, np.ascontiguousarray(clip_from_world), out)
    return out


def vertex_stage(mesh, mode: str, lighting: Lighting, workers: int = 1):
    """Per-vertex attributes (n, K) and per-face colours (m, 3) for `mode`."""
    V, F = mesh.vertices, mesh.faces
    if mode == "flat":
        face_rgb = np.empty((len(F), 3))
        launch(shade_faces, workers, V, F, mesh.face_normals, *lighting.args(), face_rgb)
        return np.empty((len(V), 0)), face_rgb
    if mode == "gouraud":
        vertex_rgb = np.empty((len(V), 3))
        launch(shade_points, workers, V, mesh.vertex_normals, *lighting.args(), vertex_rgb)
        return vertex_rgb, np.empty((0, 3))
    return mesh.normals_and_positions, np.empty((0, 3))
