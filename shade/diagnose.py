"""Why a picture came out dark: the checks behind `warning: ...` lines, from the mesh and the
rendered image alone (numpy, O(faces + pixels), nothing drawn again).

  winding     edges whose two faces wind opposite ways: one of them is lit from behind
  inside out  a closed mesh (no boundary, no non-manifold or mixed edges) whose signed volume,
              sum of v0.(v1 x v2)/6 over the faces, is negative: its normals point inward
  back faces  more than half of the covered pixels show a face whose normal points away from
              the eye, Nf.(eye - P) < 0 (P on the face's plane: a vertex gives the same sign as
              the pixel's own point; orthographic: Nf.(-forward) < 0): a room seen
              from outside, or a closed mesh seen from inside
  empty       no pixel covered, and why (zero-area faces, outside the view or culled, too small)

With two_sided the first three light correctly, so they are not reported.
"""
from __future__ import annotations

import numpy as np

BACK_FRACTION = 0.5  # back faces in more than this fraction of the covered pixels: a warning


def signed_volume(mesh) -> float:
    """sum over the faces of v0.(v1 x v2) / 6: positive when a closed mesh's faces wind outward."""
    V = mesh.vertices - mesh.bounds.mean(axis=0)  # the same volume, fewer digits lost far from the origin
    F = mesh.faces
    (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = ((c[F[:, 0]], c[F[:, 1]], c[F[:, 2]]) for c in V.T.copy())
    return float((x0 * (y1 * z2 - z1 * y2) - y0 * (x1 * z2 - z1 * x2) + z0 * (x1 * y2 - y1 * x2)).sum()) / 6.0


def back_fraction(mesh, image) -> float:
    """The fraction of the covered pixels whose visible face points away from the eye."""
    face = image.face[image.mask]
    if face.size == 0 or image.view is None:
        return 0.0
    pixels = np.bincount(face, minlength=len(mesh.faces))  # O(pixels + faces), no sort
    shown = np.flatnonzero(pixels)
    N = mesh.face_normals[shown]
    if image.view.ortho:
        facing = N @ -np.asarray(image.view.forward, np.float64)
    else:
        corner = mesh.vertices[mesh.faces[shown, 0]]  # any point of the face's plane gives the same sign
        facing = np.einsum("ij,ij->i", N, np.asarray(image.view.eye, np.float64) - corner)
    return float(pixels[shown][facing < 0.0].sum()) / face.size


def warnings(mesh, image, two_sided: bool = False, source: str | None = None) -> list[str]:
    """The reasons the image may look dark or empty, one sentence each (without 'warning: ').
    `source` (the mesh's path), when given, starts the sentences about the mesh itself."""
    out = []
    d, s = mesh.diagnostics, image.stats
    named = f"{source}: " if source else ""
    inside_out = False
    if not two_sided:
        if d["inconsistent_edges"]:
            out.append(f"{named}{d['inconsistent_edges']} edges join faces of opposite winding, so some faces are "
                       "lit from behind; --two-sided lights both sides")
        elif d["boundary_edges"] == 0 and d["non_manifold_edges"] == 0 and signed_volume(mesh) < -1e-9 * np.ptp(mesh.bounds, axis=0).max() ** 3:
            inside_out = True
            out.append(f"{named}the mesh is closed but its faces wind inward (negative volume), so it is lit from "
                       "inside: the file is inside out; --two-sided lights it anyway")
        if not inside_out and s.get("pixels", 0) > 0:
            share = back_fraction(mesh, image)
            if share > BACK_FRACTION:
                out.append(f"{share:.0%} of the covered pixels show the back of their faces, so they are lit from "
                           "behind and dark (a room seen from outside, a closed mesh from inside?); --two-sided "
                           "lights them, or move the camera (--eye) to the side the normals face")
    if s.get("pixels", 0) == 0:
        if d["zero_area_faces"] == s["faces"]:
            why = "every face has zero area (all vertices on a line or a point?)"
        elif s["outside"] + s["culled"] == s["faces"]:
            why = (f"{s['outside']} faces lie outside the view and {s['culled']} were culled; "
                   "check --eye, --target, --near and --far")
        else:
            why = "no face covers a pixel centre; try a larger --size or move the camera closer"
        out.append(f"the image is empty: {why}")
    return out
