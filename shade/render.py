"""The pipeline in one function chain: mesh -> camera -> vertex stage -> clip -> scan conversion."""
from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from .camera import Camera, resolve
from .errors import ShadeError
from .framebuffer import Image
from .lighting import Lighting, Lights, Material, attach, default_lights, material_tables, pack_lights
from .mesh import Mesh, load_mesh
from .options import (BYTES_PER_PIXEL, CULL, INTERP, MAX_PIXELS, SPECULAR, VIEWER, Options, _choice,  # noqa: F401
                      check_size)
from .vertex import MODES, Layout, vertex_stage


class Frame(NamedTuple):
    """One frame set up to the point of scan conversion: what render() draws and trace() traces."""

    mesh: Mesh
    view: object          # camera.View
    lighting: Lighting    # the material tables and the lights, as the kernels take them
    mode: int             # index into MODES
    setup: object         # clip.Setup: the screen-space triangles and clipped polygons
    face_rgb: np.ndarray  # flat: each face's colour
    background: tuple
    threads: int
    cull: str
    layout: Layout        # where the vertex stage put each attribute (what the draw kernel is compiled for)


def prepare(mesh, options: Options | None = None, **kwargs) -> Frame:
    """Stages 1 to 4 for render(): load, resolve the camera, light, project and clip, with
    `options` (an Options, or Options(**kwargs); kwargs override its fields). The frame is
    options.size times options.ssaa on each side."""
    from .clip import setup
    from .kernels import cores

    o = Options.of(options, **kwargs)
    mode, normals, crease, cull, camera, lights, two_sided = o.mode, o.normals, o.crease, o.cull, o.camera, o.lights, \
        o.two_sided
    mode_id = MODES.index(mode)
    perspective = INTERP.index(o.interp) == 0
    blinn = SPECULAR.index(o.specular) == 1
    infinite = VIEWER.index(o.viewer) == 1
    cull_id = CULL.index(cull)
    W, H = o.size[0] * o.ssaa, o.size[1] * o.ssaa
    bg = o.background
    Ia = np.array(o.ambient)
    mat = o.material
    threads = cores() if o.threads is None else o.threads

    if not isinstance(mesh, Mesh):
        mesh = load_mesh(mesh, normals=normals or "mean")
    elif normals is not None and normals != mesh.normals:
        mesh = mesh.with_normals(normals)
    if crease is not None:
        mesh = mesh.with_crease(crease)
    view = resolve(camera, mesh.bounds, W, H, mesh.vertices)
    lighting = Lighting(material_tables(mesh, mat), Lights(
        table=pack_lights(default_lights(view) if lights is None else attach(lights, view)), Ia=Ia, eye=view.eye,
        Vd=-view.forward, blinn=blinn, infinite=infinite, two_sided=bool(two_sided)))

    attr, face_rgb, layout = vertex_stage(mesh, mode, lighting, threads)
    s = setup(mesh.vertices, mesh.faces, attr, perspective, cull_id, W, H, threads, view.clip_from_world)
    return Frame(mesh, view, lighting, mode_id, s, face_rgb, bg, threads, cull, layout)


def render(mesh, options: Options | None = None, **kwargs) -> Image:
    """Render a mesh with flat, Gouraud or Phong shading and return the frame as an Image.

    Args:
        mesh: a mesh file path (OBJ, PLY, STL, OFF, GLB/glTF ... anything trimesh reads), a
            built-in shape ('sphere:K', 'torus:NU,NV', 'cube'), a trimesh.Trimesh or a shade.Mesh.
        options: a shade.Options holding every argument below, checked once; None (default) is
            Options(); a mode's name ('flat' ...) is Options(mode=it). The keyword arguments (the
            names below) replace its fields.
        mode: 'flat' (one intensity per triangle, lit at its centroid with the face normal),
            'gouraud' (lit at the vertices, intensities interpolated) or 'phong' (normals
            interpolated, renormalised and lit at every pixel). Default 'phong'.
        size: (W, H) in pixels, positive whole numbers. Default (800, 600).
        camera: a shade.Camera (eye, target, up, fov, near, far, azimuth, elevation, ortho, fit);
            None (default) frames the mesh's bounding sphere from azimuth 30, elevation 20.
        lights: a list of DirectionalLight, PointLight, SpotLight and Headlight; None (default)
            is one white directional light from the camera's upper left (toward the light
            normalize(-1, 1, 1) in eye space).
        material: a shade.Material (ka, kd, ks, ns); a field left None comes from the mesh
            file's material, else ka 0.8, kd 0.8, ks 0.5, ns 32. Default None.
        ambient: the ambient intensity Ia, one number or (r, g, b). Default (0.2, 0.2, 0.2).
        interp: 'perspective' (attribute/w and 1/w interpolated, OpenGL 'smooth'; default) or
            'screen' (linear in screen space, the lecture's formulas).
        normals: vertex normals 'mean' (of the unit face normals, the lecture's), 'area',
            'angle' (weighted) or 'file' (stored in the file); None (default) keeps a
            shade.Mesh's own, else 'mean'.
        specular: 'phong', max(V.R, 0)^ns (default), or 'blinn', max(N.H, 0)^ns.
        viewer: 'local', V = normalize(eye - P) (default), or 'infinite', one constant V.
        two_sided: flip N toward the viewer where N.V < 0. Default False.
        cull: 'none' (default), 'back' or 'front': skip triangles facing that way (CCW = front).
        background: the colour the image is cleared to, (r, g, b) in [0, 1]. Default black.
        threads: render threads, 1 to 256; None (default) is every core. The pixels are the same
            for any number.
        max_pixels: refuse W x H (times ssaa^2) above this. Default 64,000,000 (about 1.5 GiB).
        ssaa: N = 1 to 8 draws N x N samples per pixel (a grid at the centres of N x N
            sub-pixels, so every mode has the same edges) and box-filters them (resolve_ssaa).
            Default 1.
        aux: () (default) or ('normals',): also fill Image.normal with the unit world-space
            normal of the visible surface (flat: Nf; Gouraud and Phong: Nv interpolated like
            Phong's and renormalised).
        crease: None (default, all smooth) or DEG from 0 to 180: keep edges sharper than DEG
            degrees hard (Mesh.with_crease).

    Returns:
        An Image: color, depth, mask, face, fragments and stats (face and pixel counts).

    Raises:
        ShadeError: for a bad argument value or a mesh that cannot be rendered.
    """
    from .kernels.clip import CLIPPED, CULLED, DEGENERATE, DRAWN, EMPTY, OUTSIDE
    from .raster import draw

    o = Options.of(options, **kwargs)
    mode, interp, ssaa, aux = o.mode, o.interp, o.ssaa, o.aux
    W0, H0 = o.size
    f = prepare(mesh, o)
    W, H = f.view.width, f.view.height
    try:
        color = np.empty((H, W, 3), dtype=np.float32)
        depth = np.empty((H, W), dtype=np.float32)
        face = np.empty((H, W), dtype=np.int32)
        fragments = np.empty((H, W), dtype=np.int32)
        mask = np.empty((H, W), dtype=np.bool_)
    except MemoryError:
        raise ShadeError(f"not enough memory for a {W}x{H} image ({W * H * BYTES_PER_PIXEL >> 20} MiB of "
                         "buffers); choose a smaller size") from None
    s = f.setup
    pixels, fragment_count = draw(f.mode, f.layout, f.threads, s, f.mesh.faces, f.face_rgb, f.lighting, f.background,
                                  color, depth, face, fragments, mask)
    counts = s.counts  # of each status, counted by the set-up
    stats = dict(drawn=int(counts[DRAWN] + counts[CLIPPED]), clipped=int(counts[CLIPPED]),
                 outside=int(counts[OUTSIDE]), culled=int(counts[CULLED]),
                 degenerate=int(counts[DEGENERATE]), empty=int(counts[EMPTY]),
                 faces=len(f.mesh.faces), fragments=fragment_count, pixels=pixels, mode=mode)
    image = Image(color=color, depth=depth, mask=mask, face=face, fragments=fragments, stats=stats, view=f.view,
                  background=f.background)
    d = np.array([1.0 if m.d is None else m.d for m in (f.mesh.materials or ())] or [1.0])
    if (d < 1.0).any():  # alpha = coverage x the opacity of the visible surface (no blending behind it)
        image.opacity = np.where(mask, d[f.lighting.materials.fmat[np.maximum(face, 0)]], 0.0).astype(np.float32)
    if "normals" in aux:
        image.normal = _normal_map(f, interp, face, mask)
    if ssaa == 1:
        return image
    small = dataclasses.replace(f.view, width=W0, height=H0)  # the same matrices: only the viewport differs
    return resolve_ssaa(image, ssaa, small, f.threads)


def _normal_map(f: Frame, interp: str, face, mask) -> np.ndarray:
    """float32 H x W x 3 unit normals where covered, 0 elsewhere: Nf of the visible face in flat
    mode, else a second scan conversion (the NORMAL kernel) of the vertex normals."""
    from .clip import setup
    from .kernels.raster import NORMAL
    from .raster import draw
    from .vertex import NORMAL_MAP

    if f.mode == MODES.index("flat"):
        return np.where(mask[..., None], f.mesh.face_normals[np.maximum(face, 0)], 0.0).astype(np.float32)
    H, W = face.shape
    s = setup(f.mesh.vertices, f.mesh.faces, np.ascontiguousarray(f.mesh.vertex_normals), interp == "perspective",
              CULL.index(f.cull), W, H, f.threads, f.view.clip_from_world)
    out = np.empty((H, W, 3), np.float32)
    draw(NORMAL, NORMAL_MAP, f.threads, s, f.mesh.faces, f.face_rgb, f.lighting, (0.0, 0.0, 0.0), out,
         np.empty((H, W), np.float32), np.empty((H, W), np.int32), np.empty((H, W), np.int32),
         np.empty((H, W), np.bool_))
    return out


def resolve_ssaa(big: Image, N: int, view, threads: int = 1) -> Image:
    """The N x N box filter (kernels/resolve.py downsample): colour = the mean of the block's
    samples (background included), coverage = the fraction covered, mask = any covered, fragments
    summed; depth and face id are those of the block's nearest sample (the first in row order on
    a tie)."""
    from .kernels import launch
    from .kernels.resolve import downsample

    H, W = big.depth.shape[0] // N, big.depth.shape[1] // N
    color, depth = np.empty((H, W, 3), np.float32), np.empty((H, W), np.float32)
    face, frags = np.empty((H, W), np.int32), np.empty((H, W), np.int32)
    mask, coverage = np.empty((H, W), np.bool_), np.empty((H, W), np.float32)
    normal = None if big.normal is None else np.empty((H, W, 3), np.float32)
    launch(downsample, threads, N, big.color, big.depth, big.face, big.fragments, big.mask,
           np.empty((0, 0, 3), np.float32) if big.normal is None else big.normal, color, depth, face, frags, mask,
           coverage, np.empty((0, 0, 3), np.float32) if normal is None else normal)
    stats = dict(big.stats, pixels=int(mask.sum()), samples=N * N)
    opacity = None
    if big.opacity is not None:  # the mean of the samples' opacities (0 where not covered)
        opacity = big.opacity.astype(np.float64).reshape(H, N, W, N).mean(axis=(1, 3)).astype(np.float32)
    return Image(color=color, depth=depth, mask=mask, face=face, fragments=frags, stats=stats, view=view,
                 coverage=coverage, background=big.background, normal=normal, opacity=opacity)


def cold_kernels(modes=MODES, textured: bool = False, varying: bool = False) -> tuple[str, ...]:
    """The modes whose scan-conversion kernel for the layout (vertex.Layout.of: textured, kd
    varying within faces) Numba's cache does not hold yet (each costs about 10 s to compile on
    first use). Reads only the kernel's cache index (.nbi): nothing is compiled. A mode already
    compiled in this process is warm; when the index cannot be read the way this Numba version
    keeps it, every mode counts as warm (say nothing rather than something false)."""
    from .kernels.raster import draw_kernel

    out = []
    for m in modes:
        kernel = draw_kernel(_choice(m, MODES, "mode"), Layout.of(m, textured, varying))
        if kernel.overloads:
            continue
        try:
            index = kernel._cache._cache_file._load_index()  # {} when missing or stale
            want = kernel._cache._index_key(None, kernel.targetctx.codegen())[1:]  # machine, code and closure
            if not any(tuple(key[1:]) == want for key in index):
                out.append(m)
        except Exception:  # another Numba's internals
            continue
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

    Steps: each mode renders every attribute layout (warmup_meshes) alone, with the normal map
    (aux normals) and supersampled (ssaa 2, its box filter); 'resolve' quantises to 8 bits from
    the linear and the sRGB-encoded image; 'trace' traces a face in each mode and two screen
    triangles (shade trace); 'error' lights the exact sphere (shade error). What the other
    commands draw (compare, turntable, batch, overlays) runs these same kernels.
    """
    import time

    from .kernels.raster import FLAT, draw_kernel
    from .views.error import error_maps
    from .views.trace import trace, trace_triangle

    times = {}

    def step(name, work):
        t = time.perf_counter()
        work()
        times[name] = times.get(name, 0.0) + time.perf_counter() - t

    meshes = warmup_meshes()
    image = None
    for mode in MODES:
        def draw(mode=mode):
            nonlocal image
            for mesh in meshes.values():
                image = render(mesh, mode=mode, size=(16, 12), camera=WARMUP_CAMERA)
                render(mesh, mode=mode, size=(16, 12), camera=WARMUP_CAMERA, aux=("normals",))
                render(mesh, mode=mode, size=(8, 6), camera=WARMUP_CAMERA, ssaa=2, aux=("normals",))
        step(mode, draw)
    step("resolve", lambda: (image.to_uint8(), image.to_uint8(gamma="srgb"), image.to_uint8(transparent=True)))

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
