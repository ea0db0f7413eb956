"""The comparison grid, the lecture's figure: one mesh at several tessellation levels (rows)
drawn by several surface-rendering methods (columns), every cell with the same camera and
lights and a label strip "mode · N tris". Flat has two columns side by side: "flat", lit at each
triangle's centroid with Nf (the lecture's), and "flat (vertex)", lit at its provoking vertex with
that vertex's Nv (OpenGL's GL_FLAT, flat_at='vertex').

A level is a face-count factor f relative to the mesh as given (1 = as given, 0.25 = about a
quarter of the faces, 4 = about four times as many):
  built-in shape   the same shape regenerated on the exact surface (shapes.scaled: sphere:3 at
                   0.25 is sphere:2), when the shape has such a level;
  otherwise        f < 1: quadric edge-collapse decimation of the welded mesh to round(f F) faces;
                   f > 1 (a power of 4): log4 f passes of Loop subdivision (each pass x4 faces,
                   and the shape is smoothed toward its limit surface).
The camera is resolved once from the mesh as given and passed explicitly to every cell, so a
level whose bounding box differs (decimation moves the surface) is seen from the same place;
the default lights follow the camera, so they match too.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass

import numpy as np

from .. import shapes
from ..camera import resolve
from ..errors import ShadeError
from ..labels import label_strips
from ..mesh import Mesh, load_mesh
from ..options import FLAT_AT, MODES, Options

MAX_FACES = 5_000_000  # Loop subdivision refuses to go past this many faces
GAP = 4                 # pixels between cells and around the grid
GAP_RGB = (48, 48, 48)


@dataclass(frozen=True, eq=False)
class Cell:
    """One cell: `image` (uint8 h x w x 3) is exactly the rendered (and overlaid) image, placed
    in the grid's picture at `rect` = (x, y, w, h); its label strip sits just below."""

    mode: str
    level: float
    faces: int
    label: str
    source: str        # how the level was made: 'as given', 'sphere:2', 'quadric decimation' ...
    rect: tuple
    image: np.ndarray
    flat_at: str = "centroid"  # where a flat cell's triangles were lit: 'centroid' or 'vertex'


@dataclass(eq=False)
class Grid:
    """The labelled picture (uint8 H x W x 3), its cells row by row, the mesh of each level
    and the one resolved camera every cell used."""

    picture: np.ndarray
    cells: list
    meshes: list
    view: object

    def save(self, path) -> list[str]:
        """Write the picture as PNG atomically (temporary file, then rename); return [path]."""
        from ..writers import write_picture

        return [write_picture(path, self.picture, "the comparison grid")]


def parse_levels(levels) -> tuple[float, ...]:
    """Face-count factors from '1,0.25' or a sequence of numbers: finite and positive."""
    parts = levels.split(",") if isinstance(levels, str) else list(levels)
    if not parts or parts == [""]:
        raise ShadeError("no levels given; use face-count factors such as 1,0.25")
    out = []
    for p in parts:
        try:
            v = float(p.strip() if isinstance(p, str) else p)
        except (TypeError, ValueError):
            raise ShadeError(f"level {p!r} is not a number; use face-count factors such as 1,0.25,4") from None
        if not (math.isfinite(v) and v > 0):
            raise ShadeError(f"level {p} must be a positive face-count factor (1 = the mesh as given, "
                             "0.25 = a quarter of the faces, 4 = four times as many)")
        if v > 1 and abs(math.log(v, 4) - round(math.log(v, 4))) > 1e-9:
            raise ShadeError(f"level {p} is not a power of 4: a finer level is one or more subdivision passes, "
                             "each with 4 times the faces (4, 16, 64 ...)")
        if v in out:
            raise ShadeError(f"level {p} is listed twice")
        out.append(v)
    return tuple(out)


def parse_modes(modes) -> tuple[str, ...]:
    """Modes from 'flat,phong' or a sequence: each one of flat, gouraud, phong, none twice."""
    parts = [m.strip() for m in (modes.split(",") if isinstance(modes, str) else modes)]
    if not parts or parts == [""]:
        raise ShadeError(f"no modes given; choose from {', '.join(MODES)}")
    for m in parts:
        if m not in MODES:
            raise ShadeError(f"unknown mode {m!r}; choose from {', '.join(MODES)}")
        if parts.count(m) > 1:
            raise ShadeError(f"mode {m} is listed twice")
    return tuple(parts)


def level_mesh(source, mesh: Mesh, factor: float) -> tuple[Mesh, str]:
    """`mesh` (loaded from `source`) at about `factor` times its faces, and how it was made: the
    built-in shape regenerated (shapes.scaled), else quadric decimation (factor < 1) or
    log4 factor passes of Loop subdivision (factor > 1, a power of 4) of the welded mesh."""
    import trimesh

    if factor == 1:
        return mesh, "as given"
    if isinstance(source, str) and shapes.is_shape(source) and not os.path.exists(source):
        spec = shapes.scaled(source, factor)
        if spec is not None:
            return load_mesh(spec, normals=mesh.normals), spec
    F = len(mesh.faces)
    how = "quadric decimation" if factor < 1 else "Loop subdivision"
    if mesh.normals == "file":
        raise ShadeError(f"level {factor:g} is made by {how}, which leaves no normals from the file; "
                         "use --normals mean, area or angle")
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    if factor < 1:
        target = round(factor * F)
        if target < 1:
            raise ShadeError(f"level {factor:g} of a {F}-face mesh asks for no faces at all; "
                             f"use a level of at least {1 / F:.3g}")
        try:
            out = tm.simplify_quadric_decimation(face_count=target)
        except Exception as exc:  # fast_simplification's errors are not ours; say what failed
            raise ShadeError(f"quadric decimation of the {F}-face mesh to {target} faces (level {factor:g}) "
                             f"failed: {str(exc).strip() or type(exc).__name__}") from exc
        if len(out.faces) == 0:
            raise ShadeError(f"quadric decimation of the {F}-face mesh to level {factor:g} left no faces; "
                             "choose a larger level")
        return load_mesh(out, normals=mesh.normals), how
    passes = round(math.log(factor, 4))
    if passes == 0:
        return mesh, "as given (level rounds to 0 subdivision passes)"
    if F * 4 ** passes > MAX_FACES:
        raise ShadeError(f"level {factor:g} means {passes} Loop subdivision passes of {F} faces, "
                         f"{F * 4 ** passes} faces, over the cap of {MAX_FACES}; choose a smaller level")
    try:
        V, Fs = trimesh.remesh.subdivide_loop(mesh.vertices, mesh.faces, iterations=passes)
    except Exception as exc:
        raise ShadeError(f"Loop subdivision of the {F}-face mesh (level {factor:g}) failed: "
                         f"{str(exc).strip() or type(exc).__name__}") from exc
    made = f"{passes} Loop subdivision pass{'es' if passes > 1 else ''}"
    return load_mesh(trimesh.Trimesh(V, Fs, process=False), normals=mesh.normals), made


def compare(mesh, modes=MODES, levels=(1, 0.25), size=(240, 180), overlay=(), progress=None,
            options: Options | None = None, **render_kwargs) -> Grid:
    """The grid of `modes` (columns) x tessellation `levels` (rows) of `mesh` (a path, built-in
    shape spec, trimesh object or shade.Mesh); `size` is each cell's W x H. Every cell is
    shade.render(level mesh, options, mode, size, the one camera), overlaid with `overlay`
    ('edges', 'normals'); flat is drawn twice, flat_at 'centroid' then 'vertex' (labelled "flat" and
    "flat (vertex)"), whatever the options' flat_at. render_kwargs (camera, normals, lights ...)
    replace fields of `options`.
    `progress(text)`, if given, hears about each level and cell."""
    from ..render import Renderer
    from .overlay import OVERLAYS, overlay as draw_overlay

    modes, levels = parse_modes(modes), parse_levels(levels)
    kinds = (overlay,) if isinstance(overlay, str) else tuple(overlay)
    for k in kinds:
        if k not in OVERLAYS:
            raise ShadeError(f"unknown overlay {k!r}; choose from {', '.join(OVERLAYS)}")
    o = Options.of(options, size=size, **render_kwargs)
    W, H = o.size
    say = progress or (lambda text: None)

    base = mesh if isinstance(mesh, Mesh) and o.normals is None else load_mesh(mesh, normals=o.normals or "mean")
    o = dataclasses.replace(o, normals=None)  # the level meshes keep their own
    view = resolve(o.camera, base.bounds, W, H, base.vertices)
    fixed = view.camera()

    meshes, made = [], []
    for f in levels:
        m, how = level_mesh(mesh, base, f)
        say(f"level {f:g}: {len(m.faces)} faces ({how})")
        meshes.append(m)
        made.append(how)

    columns = [(mode, at) for mode in modes for at in (FLAT_AT if mode == "flat" else (FLAT_AT[0],))]
    names = [f"{mode} ({at})" if at != FLAT_AT[0] else mode for mode, at in columns]
    labels = [f"{name} · {len(m.faces)} tris" for m in meshes for name in names]
    strips = label_strips(labels, W, H)
    strip_h = strips[0].shape[0]
    cols, rows = len(columns), len(levels)
    picture = np.empty((GAP + rows * (H + strip_h + GAP), GAP + cols * (W + GAP), 3), np.uint8)
    picture[:] = GAP_RGB
    cells = []
    renderer = Renderer((W, H))  # every cell into the same buffers (threads: the options')
    for r, (f, m, how) in enumerate(zip(levels, meshes, made)):
        for c, (mode, at) in enumerate(columns):
            label = labels[r * cols + c]
            say(f"cell {len(cells) + 1}/{rows * cols}: {label} (level {f:g})")
            image = renderer.render(m, o, mode=mode, flat_at=at, camera=fixed, outputs=("face",) if kinds else ())
            if kinds:
                image = draw_overlay(image, m, kinds)
            rgb8 = image.to_uint8(o.threads)  # the cell's own (it keeps it)
            x, y = GAP + c * (W + GAP), GAP + r * (H + strip_h + GAP)
            picture[y:y + H, x:x + W] = rgb8
            picture[y + H:y + H + strip_h, x:x + W] = strips[r * cols + c]
            cells.append(Cell(mode, f, len(m.faces), label, how, (x, y, W, H), rgb8, at))
    return Grid(picture, cells, meshes, view)
