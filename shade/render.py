"""The pipeline in one function chain: mesh -> camera -> vertex stage -> clip -> scan conversion."""
from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from .camera import Camera, resolve
from .errors import ShadeError
from .framebuffer import Image
from .lighting import (SPECULAR, VIEWER, Ia_DEFAULT, Lighting, Lights, Material, attach, check_lights, default_lights,
                       material_tables, pack_lights, rgb)
from .mesh import Mesh, load_mesh
from .vertex import MODES, Layout, clip_coordinates, vertex_stage

INTERP = ("perspective", "screen")
CULL = ("none", "back", "front")
BYTES_PER_PIXEL = 25  # colour 12, depth 4, face id 4, fragment count 4, mask 1
MAX_PIXELS = 64_000_000  # the default cap: about 1.5 GiB of buffers (an 8000 x 8000 image)
# The ceiling of any cap: 2^42 pixels x 25 bytes is 100 TiB, near the 128 TiB (2^47 bytes) a 64-bit
# process can address at all, so a larger image could never be allocated; under it every buffer's
# byte count stays far inside the int64 that numpy and the kernels index with.
HARD_MAX_PIXELS = 2 ** 42
MAX_SIDE = 2 ** 31 - 1  # PNG, Pillow and OpenEXR store a side as a signed 32-bit number
MAX_THREADS = 256
MAX_SSAA = 8
AUX = ("normals",)


def _choice(value, choices, name):
    if value not in choices:
        raise ShadeError(f"unknown {name} {value!r}; choose one of {', '.join(choices)}")
    return choices.index(value)


def _size(size, max_pixels: int) -> tuple[int, int]:
    """(W, H) checked: whole, positive, each side at most MAX_SIDE, W H at most max_pixels (itself
    at most HARD_MAX_PIXELS), so that no buffer is allocated for a size the kernels cannot index."""
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, (int, np.integer)) or \
            not 1 <= max_pixels <= HARD_MAX_PIXELS:
        raise ShadeError(f"max_pixels must be a whole number from 1 to {HARD_MAX_PIXELS} (2^42: 100 TiB of "
                         f"buffers), got {max_pixels!r}")
    try:
        W, H = (int(s) for s in size)
        ok = (W, H) == tuple(size)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or W <= 0 or H <= 0:
        raise ShadeError(f"size must be two positive whole numbers (W, H), got {size!r}")
    if max(W, H) > MAX_SIDE:
        raise ShadeError(f"size {W}x{H}: a side may be at most {MAX_SIDE} pixels (what PNG and Pillow can store)")
    if W * H > max_pixels:
        need = W * H * BYTES_PER_PIXEL / 2**30
        raise ShadeError(f"size {W}x{H} ({W * H} pixels) needs about {need:.1f} GiB of buffers, over the cap of "
                         f"{max_pixels} pixels; raise the cap (--max-pixels, or max_pixels=) to render it anyway")
    return W, H


def check_size(size, max_pixels: int = MAX_PIXELS, ssaa: int = 1) -> None:
    """Refuse, before any work, a size that render() would refuse: the cap counts every sample."""
    W, H = _size(size, max_pixels)
    _size((W * ssaa, H * ssaa), max_pixels)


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


def prepare(mesh, mode: str = "phong", size=(800, 600), camera: Camera | None = None,
            lights=None, material: Material | None = None, ambient=Ia_DEFAULT,
            interp: str = "perspective", normals: str | None = None, specular: str = "phong",
            viewer: str = "local", two_sided: bool = False, cull: str = "none",
            background=(0.0, 0.0, 0.0), threads: int | None = None, max_pixels: int = MAX_PIXELS,
            crease: float | None = None) -> Frame:
    """Stages 1 to 4 for render(): validate, load, resolve the camera, light, project and clip."""
    from .clip import setup
    from .kernels import cores

    mode_id = _choice(mode, MODES, "mode")
    perspective = _choice(interp, INTERP, "interpolation") == 0
    blinn = _choice(specular, SPECULAR, "specular model") == 1
    infinite = _choice(viewer, VIEWER, "viewer") == 1
    cull_id = _choice(cull, CULL, "cull mode")
    W, H = _size(size, max_pixels)
    bg = rgb(background, "background")
    if max(bg) > 1.0:
        raise ShadeError(f"background must lie in [0, 1], got {bg}")
    Ia = np.array(rgb(ambient, "ambient Ia"))
    mat = (material or Material()).checked()
    if lights is not None:
        lights = list(lights)
        check_lights(len(lights))  # before the mesh is loaded (pack_lights checks it again)
    if threads is None:
        threads = cores()
    if not (isinstance(threads, int) and 1 <= threads <= MAX_THREADS):
        raise ShadeError(f"threads must be a whole number from 1 to {MAX_THREADS}, got {threads!r}")

    if not isinstance(mesh, Mesh):
        mesh = load_mesh(mesh, normals=normals or "mean")
    elif normals is not None and normals != mesh.normals:
        mesh = mesh.with_normals(normals)
    if crease is not None:
        mesh = mesh.with_crease(crease)
    view = resolve(camera or Camera(), mesh.bounds, W, H, mesh.vertices)
    lighting = Lighting(material_tables(mesh, mat), Lights(
        table=pack_lights(default_lights(view) if lights is None else attach(lights, view)), Ia=Ia, eye=view.eye,
        Vd=-view.forward, blinn=blinn, infinite=infinite, two_sided=bool(two_sided)))

    C = clip_coordinates(mesh.vertices, view.clip_from_world)
    attr, face_rgb, layout = vertex_stage(mesh, mode, lighting, threads)
    s = setup(C, mesh.faces, attr, perspective, cull_id, W, H, threads)
    return Frame(mesh, view, lighting, mode_id, s, face_rgb, bg, threads, cull, layout)


def render(mesh, mode: str = "phong", size=(800, 600), camera: Camera | None = None,
           lights=None, material: Material | None = None, ambient=Ia_DEFAULT,
           interp: str = "perspective", normals: str | None = None, specular: str = "phong",
           viewer: str = "local", two_sided: bool = False, cull: str = "none",
           background=(0.0, 0.0, 0.0), threads: int | None = None, max_pixels: int = MAX_PIXELS,
           ssaa: int = 1, aux=(), crease: float | None = None) -> Image:
    """Render a mesh with flat, Gouraud or Phong shading and return the frame as an Image.

    Args:
        mesh: a mesh file path (OBJ, PLY, STL, OFF, GLB/glTF ... anything trimesh reads), a
            built-in shape ('sphere:K', 'torus:NU,NV', 'cube'), a trimesh.Trimesh or a shade.Mesh.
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

    if not (isinstance(ssaa, int) and 1 <= ssaa <= MAX_SSAA):
        raise ShadeError(f"ssaa must be a whole number from 1 to {MAX_SSAA} (samples per pixel side), got {ssaa!r}")
    aux = (aux,) if isinstance(aux, str) else tuple(aux)
    for a in aux:
        _choice(a, AUX, "auxiliary buffer")
    W0, H0 = _size(size, max_pixels)
    f = prepare(mesh, mode, (W0 * ssaa, H0 * ssaa), camera, lights, material, ambient, interp, normals, specular,
                viewer, two_sided, cull, background, threads, max_pixels, crease)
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
    counts = np.bincount(s.status, minlength=6)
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
    from .vertex import NORMALS, clip_coordinates

    if f.mode == MODES.index("flat"):
        return np.where(mask[..., None], f.mesh.face_normals[np.maximum(face, 0)], 0.0).astype(np.float32)
    H, W = face.shape
    C = clip_coordinates(f.mesh.vertices, f.view.clip_from_world)
    s = setup(C, f.mesh.faces, np.ascontiguousarray(f.mesh.vertex_normals), interp == "perspective",
              CULL.index(f.cull), W, H, f.threads)
    out = np.empty((H, W, 3), np.float32)
    draw(NORMAL, NORMALS, f.threads, s, f.mesh.faces, f.face_rgb, f.lighting, (0.0, 0.0, 0.0), out,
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


def cold_kernels(modes=MODES) -> tuple[str, ...]:
    """The modes whose scan-conversion kernel Numba's cache does not hold yet (each costs 10-20 s
    to compile on first use). Reads only the kernel's cache index (.nbi): nothing is compiled.
    A mode already compiled in this process is warm; when the index cannot be read the way this
    Numba version keeps it, every mode counts as warm (say nothing rather than something false).
    A mode's kernel here is that of its usual layout: untextured, kd uniform over each face."""
    from .kernels.raster import draw_kernel

    out = []
    for m in modes:
        kernel = draw_kernel(_choice(m, MODES, "mode"), Layout.of(m))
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


def warmup() -> dict:
    """Compile (or load from Numba's cache) every kernel a render of an untextured mesh without
    vertex colours uses; return seconds per step. (A textured or vertex-coloured mesh uses draw
    kernels of its own attribute layout, compiled on first use.)

    A tetrahedron whose apex lies behind the camera exercises the triangle and the clipped
    polygon paths in each mode, the 8-bit resolve and the normal map (--aux normals).
    """
    import time

    import trimesh

    from .kernels.raster import FLAT, draw_kernel

    tet = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, 3]], [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
                          process=False)
    camera = Camera(eye=(0.3, 0.3, 1.5), target=(0.3, 0.3, 0), near=0.1, far=10)
    mesh = load_mesh(tet)
    times = {}
    for mode in MODES:
        t = time.perf_counter()
        image = render(mesh, mode=mode, size=(16, 12), camera=camera)
        times[mode] = time.perf_counter() - t
    t = time.perf_counter()
    image.to_uint8()
    times["resolve"] = time.perf_counter() - t
    t = time.perf_counter()
    render(mesh, mode="phong", size=(16, 12), camera=camera, aux=("normals",))
    times["normal map"] = time.perf_counter() - t
    times["cache"] = draw_kernel(FLAT, Layout.of("flat")).stats.cache_path
    return times
