"""Overlays drawn over a rendered image (the float colour buffer, so .png and .npy both get them).

  edges    the boundary of every visible triangle's pixels, taken from the face-id buffer: a
           pixel is an edge pixel when its face id differs from that of the pixel to its left or
           above and one of the two is covered. So the lines show exactly which pixels the
           fill rule gave each triangle, hidden edges are never drawn, and lines are 1 px wide.
  normals  vertex normals as short lines from the vertices of the visible triangles (yellow),
           face normals from their centroids (cyan); length 4% of the bounding-box diagonal.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import ShadeError

EDGE_RGB = (1.0, 0.55, 0.0)
VERTEX_NORMAL_RGB = (1.0, 1.0, 0.0)
FACE_NORMAL_RGB = (0.0, 1.0, 1.0)
NORMAL_LENGTH = 0.04  # of the bounding-box diagonal
OVERLAYS = ("edges", "normals")


def edge_pixels(face: np.ndarray) -> np.ndarray:
    """Bool H x W: face[y, x] differs from face[y, x-1] or face[y-1, x], one of the two covered."""
    out = np.zeros(face.shape, bool)
    left, up = face[:, 1:] != face[:, :-1], face[1:, :] != face[:-1, :]
    out[:, 1:] |= left & ((face[:, 1:] >= 0) | (face[:, :-1] >= 0))
    out[1:, :] |= up & ((face[1:, :] >= 0) | (face[:-1, :] >= 0))
    return out


def normal_segments(mesh, face: np.ndarray, view) -> tuple[np.ndarray, np.ndarray]:
    """Screen-space segments (n, 2, 2) of the vertex normals and of the face normals of the
    triangles visible in `face` whose ends lie in front of the camera."""
    visible = np.unique(face[face >= 0])
    F = mesh.faces[visible]
    L = NORMAL_LENGTH * float(np.linalg.norm(mesh.bounds[1] - mesh.bounds[0]))
    verts = np.unique(F)
    P = mesh.vertices[verts]
    C = mesh.vertices[F].mean(axis=1)
    return (_project(view, P, P + L * mesh.vertex_normals[verts]),
            _project(view, C, C + L * mesh.face_normals[visible]))


def _project(view, A, B) -> np.ndarray:
    """Segments A->B in pixel coordinates (x right, y down), dropping those not wholly in front."""
    M = view.clip_from_world
    ends = []
    for P in (A, B):
        c = np.c_[P, np.ones(len(P))] @ M.T
        ends.append(c)
    ok = (ends[0][:, 3] > 0) & (ends[1][:, 3] > 0)
    seg = np.empty((int(ok.sum()), 2, 2))
    for k, c in enumerate(ends):
        c = c[ok]
        seg[:, k, 0] = (c[:, 0] / c[:, 3] + 1.0) * 0.5 * view.width
        seg[:, k, 1] = (1.0 - c[:, 1] / c[:, 3]) * 0.5 * view.height
    return seg


def _draw_segments(color: np.ndarray, segments: np.ndarray, rgb) -> None:
    """1-px lines (Pillow, no anti-aliasing) painted into the float image."""
    from PIL import Image as PILImage, ImageDraw

    H, W = color.shape[:2]
    ink = PILImage.new("1", (W, H), 0)
    pen = ImageDraw.Draw(ink)
    for (x0, y0), (x1, y1) in segments:
        pen.line([(x0 - 0.5, y0 - 0.5), (x1 - 0.5, y1 - 0.5)], fill=1)  # Pillow: pixel centres at integers
    color[np.asarray(ink, bool)] = rgb


def overlay(image, mesh, kinds) -> object:
    """A copy of `image` (shade.Image, rendered from `mesh`) with the overlays `kinds` drawn."""
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    for k in kinds:
        if k not in OVERLAYS:
            raise ShadeError(f"unknown overlay {k!r}; choose from {', '.join(OVERLAYS)}")
    color = image.color.copy()
    if "edges" in kinds:
        color[edge_pixels(image.face)] = EDGE_RGB
    if "normals" in kinds:
        if image.view is None:
            raise ShadeError("the normals overlay needs the image's camera (image.view)")
        vertex, facen = normal_segments(mesh, image.face, image.view)
        _draw_segments(color, facen, FACE_NORMAL_RGB)
        _draw_segments(color, vertex, VERTEX_NORMAL_RGB)
    return dataclasses.replace(image, color=color)
