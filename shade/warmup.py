"""Compiling ahead: `shade warmup`, what a first render starts compiling in a child process, and which
kernels Numba's cache lacks (for the first-compile notice). Above the renderer and the views, which
it runs; nothing below imports it (a child runs precompile by name: kernels.compile_in_child)."""
from __future__ import annotations

import numpy as np

from .camera import Camera, resolve
from .framebuffer import Image
from .kernels import is_cold
from .lighting import Material
from .mesh import load_mesh
from .options import Options, choice
from .render import compile_draw_first, lighting_of, render
from .vertex import MODES, Layout


def precompile(what: str) -> None:
    """What a kernels.compile_in_child child compiles: the light_row variant of that name
    (kernels/lighting.LIGHT_ROW_NAMES: 'lean', 'lean_blinn', 'general'), or 'lighting' all three,
    each for the types a render passes it, drawn by a scene that light_row_key gives it to; then,
    always, the 8-bit resolve (Image.to_uint8's)."""
    from .lighting import SpotLight
    from .raster import shader_of

    mesh = load_mesh("cube")
    scenes = {"lean": {}, "lean_blinn": dict(specular="blinn"), "general": dict(lights=[SpotLight(exponent=2)])}
    for kw in scenes.values() if what == "lighting" else [scenes[what]]:
        o = Options(mode="phong", size=(4, 3), **kw)
        shader_of(MODES.index("phong"), lighting_of(mesh, o, resolve(o.camera, mesh.bounds, 4, 3, mesh.vertices)))
    Image(np.zeros((3, 4, 3), np.float32), None, np.zeros((3, 4), np.bool_), None, None).to_uint8(threads=1)


def compile_ahead(modes, options: Options | None = None, mesh=None) -> bool:
    """Before a first render of modes with options (of mesh, when known: its own materials can
    change the variant): when the variant of light_row it needs (kernels/lighting.light_row_key, the
    one rule: Phong lights its pixels with it, flat its faces and Gouraud its vertices, through
    light_points) is not in the cache yet, have a child process compile it and the 8-bit resolve
    while this one compiles the rest (kernels.compile_in_child; compile_draw_first).
    Returns whether it did. Nothing is looked at when every variant is warm; the material tables
    it makes are the mesh's cached ones, which the render then uses."""
    from .kernels import compile_in_child
    from .kernels.lighting import LIGHT_ROW_NAMES, LIGHT_ROWS, light_row_key

    if not modes or not any(is_cold(k) for k in LIGHT_ROWS.values()):
        return False
    if "phong" not in modes and mesh is not None and mesh.uv is not None:
        return False  # textured flat and Gouraud light their vertices in float64: no light_row
    o = Options.of(options)
    mesh = load_mesh("cube") if mesh is None else mesh
    key = light_row_key(*lighting_of(mesh, o, resolve(o.camera, mesh.bounds, *o.size, mesh.vertices)))
    if not is_cold(LIGHT_ROWS[key]):
        return False
    return compile_in_child(LIGHT_ROW_NAMES[key])


def cold_kernels(modes=MODES, textured: bool = False, varying: bool = False, gl: bool = False) -> tuple[str, ...]:
    """The modes whose kernels Numba's cache does not hold yet: the mode's scan-conversion kernel
    (one for every attribute layout: textured and varying no longer matter) and the lean variant of
    Phong's deferred lighting that a default scene uses (kernels/lighting.LIGHT_ROWS), which also
    lights flat's faces and Gouraud's vertices when untextured (not shade.gl's: gl=True, which lights
    its vertices itself, in float64).
    Reads only the kernels' cache indexes (.nbi): nothing is compiled. A kernel already compiled in
    this process is warm; when an index cannot be read the way this Numba version keeps it, the
    kernel counts as warm (say nothing rather than something false)."""
    from .kernels.lighting import LIGHT_ROWS
    from .kernels.raster import draw_kernel

    out = []
    for m in modes:
        mode = choice(m, MODES, "mode")
        lit = m == "phong" or not (textured or gl)
        kernels = [draw_kernel(mode, Layout.of(m, textured, varying))] + ([LIGHT_ROWS[(True, False)]] if lit else [])
        if any(is_cold(k) for k in kernels):
            out.append(m)
    return tuple(out)


def warmup_meshes() -> dict:
    """Small meshes of every attribute layout a render can draw, each a tetrahedron whose apex lies
    behind warmup's camera (so both the triangle and the clipped-polygon paths run): 'plain',
    'textured' (uv and a 2 x 2 texture), 'colours' (vertex colours: kd varies within faces) and
    'textured colours' (both, as a scene of a textured and a coloured mesh gives)."""
    import trimesh
    from PIL import Image as PILImage

    from .mesh import combine

    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, 3]]
    F = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
    colours = trimesh.Trimesh(V, F, vertex_colors=[[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255],
                                                   [255, 255, 0, 255]], process=False)
    textured = trimesh.Trimesh(V, F, process=False)
    texture = PILImage.fromarray(np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8))
    textured.visual = trimesh.visual.TextureVisuals(uv=[[0, 0], [1, 0], [0, 1], [1, 1]], image=texture)
    out = {"plain": load_mesh(trimesh.Trimesh(V, F, process=False)), "textured": load_mesh(textured),
           "colours": load_mesh(colours)}
    out["textured colours"] = combine([(out["textured"], Material()), (out["colours"], Material())])
    return out


WARMUP_CAMERA = Camera(eye=(0.3, 0.3, 1.5), target=(0.3, 0.3, 0), near=0.1, far=10)


def warmup() -> dict:
    """Compile (or load from Numba's cache) every kernel a command can run; return the seconds each
    step took, and the cache folder under 'cache'.

    A child process compiles the lighting variants (light_row: Phong's pixels, flat's faces and
    Gouraud's vertices) and the 8-bit resolve meanwhile, on the other core (precompile('lighting')),
    while this one compiles first what needs none of them: flat's and Gouraud's set-up and draw
    kernels (compile_draw_first) and their textured meshes. Steps: each mode renders every attribute layout
    (warmup_meshes) alone, with the normal map (aux normals) and supersampled (ssaa 2, its box
    filter); 'lighting' renders Phong with the other variants of its deferred lighting (blinn, and
    the general one: spot lights ...); 'resolve' quantises to 8 bits from the linear and the
    sRGB-encoded image; 'trace' traces a face in each mode and two screen triangles (shade trace);
    'error' lights the exact sphere (shade error). What the other
    commands draw (compare, turntable, batch, overlays) runs these same kernels.
    """
    import time

    from .framebuffer import reference_uint8
    from .kernels.raster import FLAT, draw_kernel
    from .views.error import error_maps
    from .views.trace import trace, trace_triangle

    times = {}

    def step(name, work):
        t = time.perf_counter()
        work()
        times[name] = times.get(name, 0.0) + time.perf_counter() - t

    from .kernels import compile_in_child, wait_for_background
    from .kernels.lighting import LIGHT_ROWS

    if any(is_cold(k) for k in LIGHT_ROWS.values()):
        compile_in_child("lighting")  # on the other core: Phong's lighting variants and the 8-bit resolve
    meshes = warmup_meshes()
    image = None
    # What needs no lighting variant first, while the child compiles them: flat's and Gouraud's set-up
    # and draw kernels, their textured meshes (lit per vertex in float64), then the rest
    for mode in ("flat", "gouraud"):
        step(mode, lambda mode=mode: compile_draw_first(MODES.index(mode)))
    order = sorted(meshes, key=lambda name: "textured" not in name)
    for mode in MODES:
        def draw(mode=mode):
            nonlocal image
            for mesh in (meshes[name] for name in order):
                image = render(mesh, mode=mode, size=(16, 12), camera=WARMUP_CAMERA)
                render(mesh, mode=mode, size=(16, 12), camera=WARMUP_CAMERA, aux=("normals",))
                render(mesh, mode=mode, size=(8, 6), camera=WARMUP_CAMERA, ssaa=2, aux=("normals",))
        step(mode, draw)

    def lighting():  # Phong's other variants of light_row (kernels/lighting.LIGHT_ROWS): blinn, and the general one
        from .lighting import SpotLight

        for mesh in meshes.values():
            render(mesh, mode="phong", size=(16, 12), camera=WARMUP_CAMERA, specular="blinn")
            render(mesh, mode="phong", size=(16, 12), camera=WARMUP_CAMERA,
                   lights=[SpotLight((0.3, 0.3, 2.0), direction=(0, 0, -1), cutoff=40, exponent=2)])
    step("lighting", lighting)
    wait_for_background()  # before this process compiles the resolve kernel the child compiles too
    step("resolve", lambda: (image.to_uint8(), image.to_uint8(gamma="srgb"), image.to_uint8(transparent=True),
                             reference_uint8(image, "srgb")))  # (the rows to_uint8 leaves to numpy)

    def traces():
        for mode in MODES:
            for mesh in meshes.values():
                trace(mesh, 0, mode, size=(16, 12), camera=WARMUP_CAMERA)
        xy = ((1.0, 1.0), (9.0, 2.0), (4.0, 8.0))
        for mode in ("flat", "gouraud"):
            trace_triangle(xy, intensities=(0.2, 0.5, 0.9), mode=mode)
        for mode in MODES:
            trace_triangle(xy, normals=((0, 0, 1), (0.3, 0, 1), (0, 0.3, 1)), mode=mode)
    step("trace", traces)
    step("error", lambda: error_maps(levels=(0,), size=(8, 6)))
    times["cache"] = draw_kernel(FLAT, Layout.of("flat")).stats.cache_path
    return times
