"""OpenGL's fixed-function vertex stage, in eye space, feeding shade's own kernels.

For a primitive's triangles (object coordinates P, normals N, colours C, a material per vertex):

    Pe = MODELVIEW P                   clip = PROJECTION Pe
    Ne = (MODELVIEW^-1)^T N            then GL_NORMALIZE (Ne / |Ne|) or GL_RESCALE_NORMAL (Ne f,
                                       f = 1 / |third row of MODELVIEW^-1's 3 x 3|) or neither
    facing = sign det [x y w] of the three clip vertices (the window-space winding, glFrontFace)
    lit colour = ke + ka Ia + sum_l fatt spot (ka Ial + kd Il max(N.L, 0) + [N.L > 0] ks Isl max(N.H, 0)^ns)

clamped per vertex (shade.kernels.lighting.shade_points, shade's own vertex-lighting kernel), with
H = normalize(L + V), V = (0, 0, 1) (the infinite viewer, GL's default) or normalize(-Pe)
(GL_LIGHT_MODEL_LOCAL_VIEWER). Two-sided lighting lights a back-facing triangle with the back
material and -Ne. Culled triangles never reach the kernels; GL_FLAT takes the provoking vertex's
colour as its face's (the flat kernel), GL_SMOOTH interpolates the vertex colours perspective-
correctly (the Gouraud kernel), GL_PHONG_WIN interpolates Ne, Pe and the colour and lights every
pixel (the Phong kernel's deferred pass, with the same equation).
"""
from __future__ import annotations

import math

import numpy as np

from ..lighting import AMBIENT, DIFFUSE, DIRECTIONAL, EMISSION, LIGHT, POINT, SPECULAR, SPOT, Lights, Materials
from .names import GL

TRACK = {GL["GL_AMBIENT"]: AMBIENT, GL["GL_DIFFUSE"]: DIFFUSE, GL["GL_SPECULAR"]: SPECULAR,
         GL["GL_EMISSION"]: EMISSION, GL["GL_AMBIENT_AND_DIFFUSE"]: AMBIENT | DIFFUSE}
"""glColorMaterial's mode as Materials.track bits: the colours the current colour replaces."""


def facing(clip: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Whether each triangle winds counter-clockwise in window space: det [x y w] > 0 of its clip
    vertices, which is the sign of its projected area times w0 w1 w2 (so also right for a triangle
    the near plane cuts, homogeneous rasterisation's facing test)."""
    a, b, c = clip[tri[:, 0]], clip[tri[:, 1]], clip[tri[:, 2]]
    det = (a[:, 0] * (b[:, 1] * c[:, 3] - c[:, 1] * b[:, 3]) - a[:, 1] * (b[:, 0] * c[:, 3] - c[:, 0] * b[:, 3])
           + a[:, 3] * (b[:, 0] * c[:, 1] - c[:, 0] * b[:, 1]))
    return det > 0.0


def eye_normals(N: np.ndarray, modelview: np.ndarray, normalize: bool, rescale: bool) -> np.ndarray:
    """Ne = (M^-1)^T N for the modelview M's upper 3 x 3, then GL_NORMALIZE or GL_RESCALE_NORMAL."""
    A = modelview[:3, :3]
    try:
        inv = np.linalg.inv(A)
    except np.linalg.LinAlgError:  # a singular modelview: GL's result is undefined; flatten to 0
        inv = np.zeros((3, 3))
    Ne = np.einsum("ij,jk->ik", N, inv)  # row vectors: (inv^T n)^T = n^T inv
    if normalize:
        length = np.sqrt((Ne * Ne).sum(axis=1, keepdims=True))
        return np.divide(Ne, length, out=np.zeros_like(Ne), where=length > 0)
    if rescale:
        r = math.sqrt(float(inv[2, 0] ** 2 + inv[2, 1] ** 2 + inv[2, 2] ** 2))  # the inverse's third row:
        return Ne * (1.0 / r if r > 0 else 0.0)  # the length a uniformly scaled modelview gave N
    return Ne


def light_table(lights) -> np.ndarray:
    """The enabled GL lights as shade's LIGHT records, in eye space: w = 0 a directional light
    travelling along -position, else a point light at position / w, a spot where the cut-off is not
    180; GL's unclamped attenuation (w = 0: none); separate ambient, diffuse, specular colours."""
    on = [l for l in lights if l.enabled]
    table = np.zeros(len(on), LIGHT)
    for i, l in enumerate(on):
        rec = table[i]
        rec["Il"], rec["Isl"], rec["Ial"] = l.diffuse[:3], l.specular[:3], l.ambient[:3]
        rec["unclamped"] = True
        x, y, z, w = l.position
        if w == 0.0:
            d = np.array([x, y, z], np.float64)
            n = np.linalg.norm(d)
            rec["kind"] = DIRECTIONAL
            rec["direction"] = -d / n if n > 0 else (0.0, 0.0, 0.0)
            continue
        rec["position"] = (x / w, y / w, z / w)
        rec["atten"] = l.attenuation
        rec["kind"] = POINT
        if l.cutoff != 180.0:
            s = np.asarray(l.spot_direction, np.float64)
            n = np.linalg.norm(s)
            rec["kind"] = SPOT
            rec["direction"] = s / n if n > 0 else s
            rec["cos_cutoff"] = math.cos(math.radians(l.cutoff))
            rec["exponent"] = l.exponent
    return table


def lights_bundle(table, model_ambient, local_viewer: bool, scale: float = 1.0) -> Lights:
    """shade's Lights for GL lighting in eye space: the eye at the origin, the infinite viewer's
    V = +z, Blinn's N.H, no two-sided flip (the vertex stage flips back faces' normals itself) and N
    taken as given (GL_NORMALIZE is the vertex stage's)."""
    return Lights(table, np.asarray(model_ambient[:3], np.float64), np.zeros(3), np.array([0.0, 0.0, 1.0]), True,
                  not local_viewer, False, scale, False)


def material_bundle(rows, faces: int = 0) -> Materials:
    """Materials from GL material rows (ambient, diffuse, specular, emission, shininess, track):
    the tables the lighting kernels read; fmat and the per-face/vertex kd are filled by the caller
    when a draw kernel needs them (Phong)."""
    k = len(rows)
    ka, kd, ks, ke = (np.array([r[j][:3] for r in rows], np.float64).reshape(k, 3) for j in range(4))
    ns = np.array([r[4] for r in rows], np.float64)
    track = np.array([r[5] for r in rows], np.int64)
    z = np.zeros((faces, 3))
    return Materials(ka, ks, ns, np.zeros(faces, np.int64), z, np.zeros(0, np.int64), np.zeros((0, 3)), True,
                     np.ones(3), np.array([[0, 1, 1]], np.int64), ke, kd, track)
