"""The three surface-rendering methods, as one enum: the options' names (MODES) and the kernels'
constants (kernels/raster.py FLAT, GOURAUD, PHONG) both come from it, so they cannot disagree.

    flat     one intensity per triangle (lit at its centroid with Nf, or at its provoking vertex)
    gouraud  intensities lit at the vertices, interpolated along edges and spans
    phong    normals interpolated, renormalised and lit at every pixel

The kernels freeze these values into their code: this file is part of the kernel cache's name
(kernels/__init__.py CONSTANTS). Adding a mode starts here."""
from enum import IntEnum


class Mode(IntEnum):
    FLAT = 0
    GOURAUD = 1
    PHONG = 2


MODES = tuple(m.name.lower() for m in Mode)
"""The modes' names, in the enum's order: ("flat", "gouraud", "phong")."""
