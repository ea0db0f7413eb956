"""Overlays drawn over a rendered image (the float colour buffer, so .png and .npy both get them).

  edges    the boundary of every visible triangle's pixels, taken from the face-id buffer: a
           covered pixel is an edge pixel when its face id differs from that of the pixel to its
           left or above, or when the pixel to its right or below is empty. So the lines show
           exactly which pixels the fill rule gave each triangle, an edge between two triangles
           is drawn once (on the pixels right of / below it), a silhouette on the object's own
           pixels on every side, hidden edges are never drawn, and lines are 1 px wide.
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
    """Bool H x W: face[y, x] is covered and differs from face[y, x-1] or face[y-1, x], or
    face[y, x+1] or face[y+1, x] is empty (-1)."""
    covered = face >= 0
    out = np.zeros(face.shape, bool)
    out[:, 1:] |= face[:, 1:] != face[:, :-1]
    out[1:, :] |= face[1:, :] != face[:-1, :]
    out[:, :-1] |= ~covered[:, 1:]
    out[:-1, :] |= ~covered[1:, :]
    return out & covered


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


def _clip(segments: np.ndarray, W: int, H: int) -> np.ndarray:
    """Liang-Barsky: the parts of the segments inside [-1, W+1] x [-1, H+1]; those wholly outside dropped."""
    P, D = segments[:, 0], segments[:, 1] - segments[:, 0]
    t0, t1 = np.zeros(len(P)), np.ones(len(P))
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, hi in ((0, W + 1.0), (1, H + 1.0)):
            for p, q in ((-D[:, k], P[:, k] + 1.0), (D[:, k], hi - P[:, k])):
                t = q / p
                t0 = np.where(p < 0, np.maximum(t0, t), t0)
                t1 = np.where(p > 0, np.minimum(t1, t), t1)
                t1 = np.where((p == 0) & (q < 0), -1.0, t1)  # parallel to this side and outside it
    keep = t0 <= t1
    return np.stack([P + t0[:, None] * D, P + t1[:, None] * D], axis=1)[keep]


def _draw_segments(color: np.ndarray, segments: np.ndarray, rgb) -> None:
    """1-px lines (Pillow, no anti-aliasing) painted into the float image, from the pixel that
    holds each segment's start to the pixel that holds its end (pixel (i, j) spans [i, i+1) x [j, j+1))."""
    from PIL import Image as PILImage, ImageDraw

    H, W = color.shape[:2]
    ink = PILImage.new("1", (W, H), 0)
    pen = ImageDraw.Draw(ink)
    # clipped first (Pillow walks every pixel of a line and its coordinates are C ints), then the
    # pixel indices given as integers (Pillow truncates float coordinates toward zero)
    for (x0, y0), (x1, y1) in np.floor(_clip(segments, W, H)).astype(np.int64).tolist():
        pen.line([(x0, y0), (x1, y1)], fill=1)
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
