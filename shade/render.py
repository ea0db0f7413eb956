"""The pipeline in one function chain: mesh -> camera -> vertex stage -> clip -> scan conversion."""
from __future__ import annotations

import dataclasses
import time
from typing import NamedTuple

import numpy as np

from .camera import resolve
from .errors import ShadeError
from .framebuffer import Image
from .lighting import Lighting, Lights, attach, default_lights, material_tables, pack_lights
from .mesh import Mesh, load_mesh
from .options import (BYTES_PER_PIXEL, CULL, HARD_MAX_PIXELS, INTERP, MAX_PIXELS, MAX_THREADS, SPECULAR,  # noqa: F401
                      VIEWER, Options, check_size)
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
    ms: dict | None = None  # milliseconds: 'vertex' (the vertex stage), 'setup' (projection, clip, set-up)


def prepare(mesh, options: Options | None = None, **kwargs) -> Frame:
    """Stages 1 to 4 for render(): load, resolve the camera, light, project and clip, with
    `options` (an Options, or Options(**kwargs); kwargs override its fields). The frame is
    options.size times options.ssaa on each side."""
    from .clip import setup
    from .kernels import cores

    o = Options.of(options, **kwargs)
    mode, normals, crease, cull, camera = o.mode, o.normals, o.crease, o.cull, o.camera
    mode_id = MODES.index(mode)
    perspective = INTERP.index(o.interp) == 0
    cull_id = CULL.index(cull)
    W, H = o.size[0] * o.ssaa, o.size[1] * o.ssaa
    bg = o.background
    threads = cores() if o.threads is None else o.threads

    if not isinstance(mesh, Mesh):
        mesh = load_mesh(mesh, normals=normals or "mean")
    elif normals is not None and normals != mesh.normals:
        mesh = mesh.with_normals(normals)
    if crease is not None:
        mesh = mesh.with_crease(crease)
    view = resolve(camera, mesh.bounds, W, H, mesh.vertices)
    lighting = lighting_of(mesh, o, view)

    if mode != "phong" and mesh.uv is None:
        compile_draw_first(mode_id)
    t0 = time.perf_counter()
    attr, face_rgb, layout = vertex_stage(mesh, mode, lighting, threads, o.flat_at)
    t1 = time.perf_counter()
    s = setup(mesh.vertices, mesh.faces, attr, perspective, cull_id, W, H, threads, view.clip_from_world)
    ms = dict(vertex=1e3 * (t1 - t0), setup=1e3 * (time.perf_counter() - t1))
    return Frame(mesh, view, lighting, mode_id, s, face_rgb, bg, threads, cull, layout, ms)


def compile_draw_first(mode: int) -> None:
    """While a child compiles the lighting into the cache (compile_ahead), compile this mode's
    projection, set-up and scan-conversion kernels here, before the vertex stage needs the lighting
    (flat's faces and Gouraud's vertices are lit by Phong's light_row, kernels/lighting.light_points):
    so the two cores compile at once and a first render waits for the slower, not for the sum.
    Draws two triangles into a 4 x 3 frame; nothing when no child runs or the kernel is warm."""
    from .clip import setup
    from .kernels import BACKGROUND, is_cold
    from .kernels.raster import draw_kernel
    from .raster import draw

    layout = Layout.of(MODES[mode])
    if not BACKGROUND or not is_cold(draw_kernel(mode, layout)):
        return
    mesh = load_mesh("cube")
    o = Options(mode=MODES[mode], size=(4, 3))
    view = resolve(o.camera, mesh.bounds, 4, 3, mesh.vertices)
    faces = mesh.faces[:2]
    s = setup(mesh.vertices, faces, np.zeros((len(mesh.vertices), layout.width)), True, 0, 4, 3, 1, view.clip_from_world)
    draw(mode, layout, 1, s, faces, np.zeros((2, 3)), lighting_of(mesh, o, view), (0.0, 0.0, 0.0),
         np.zeros((3, 4, 3), np.float32), None, None, None, np.zeros((3, 4), np.bool_))


def lighting_of(mesh, o: Options, view) -> Lighting:
    """The kernels' material tables and lights (lighting.Lighting) for mesh under the options o, seen
    by view (camera.View: the default light and a headlight follow it)."""
    lights = default_lights(view) if o.lights is None else attach(o.lights, view)
    return Lighting(material_tables(mesh, o.material), Lights(
        table=pack_lights(lights), Ia=np.array(o.ambient), eye=view.eye, Vd=-view.forward,
        blinn=SPECULAR.index(o.specular) == 1, infinite=VIEWER.index(o.viewer) == 1, two_sided=bool(o.two_sided),
        scale=scene_scale(mesh, view)))


def scene_scale(mesh, view) -> float:
    """The scene's size for the float32 lighting (lighting.Lights.scale: Phong's pass, flat's faces and
    Gouraud's vertices): the larger of
    the mesh's bounding-box diagonal and the eye's distance from the box's centre, so that (P - eye)
    / scale is of order 1 for any scene from 1e-100 to 1e100 across (a float32 square of 1e30
    overflows, of 1e-30 underflows)."""
    lo, hi = np.asarray(mesh.bounds, np.float64)
    size = max(float(np.linalg.norm(hi - lo)), float(np.linalg.norm(np.asarray(view.eye) - (lo + hi) / 2)))
    return size if np.isfinite(size) and size > 0.0 else 1.0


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
        flat_at: where flat lights each triangle: 'centroid' (default), (v0 + v1 + v2)/3 with the
            face normal Nf, or 'vertex', OpenGL's GL_FLAT: at its provoking vertex (the last, v2)
            with that vertex's normal Nv and kd (its vertex colour, else the face's material kd).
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
        An Image: color, depth, mask, face, fragments and stats (face and pixel counts, and under
        'ms' the milliseconds of the stages: see Renderer). For frame after frame of one size, a
        shade.Renderer reuses its buffers.

    Raises:
        ShadeError: for a bad argument value or a mesh that cannot be rendered.
    """
    o = Options.of(options, **kwargs)
    return Renderer(o.size, o.threads)._render(mesh, o, OUTPUTS)  # a throwaway: its buffers are the image's


OUTPUTS = ("depth", "face", "fragments")
"""The buffers a Renderer gives back only when asked (Renderer.render(outputs=...)); colour and the
coverage mask always, the normal map with aux=('normals',)."""


class Renderer:
    """Renders frame after frame of one size into buffers it keeps, so that a steady stream of
    frames (a turntable, a grid, a batch, a benchmark) allocates and page-faults no framebuffer.

        r = shade.Renderer((1920, 1080))
        for camera in cameras:
            image = r.render(mesh, mode="phong", camera=camera)  # valid until r's next render
            rgb8 = r.to_uint8(image)                             # r's 8-bit buffer, likewise
            keep = image.copy()                                  # arrays of its own

    render(mesh, options, **kwargs) takes shade.render's arguments (an Options, or its fields as
    keywords, over it) and gives the same pixels. The size is the renderer's: options asking for
    another one are an error (make a Renderer of that size). threads, when given, are the
    renderer's too (they replace the options'; the pixels are the same for any number); None
    takes the options' (None there: every core).

    The arrays of the Image it returns ARE the renderer's buffers: valid until its next render,
    which draws over them (like a GL framebuffer). Image.copy() keeps a frame. The buffers are
    allocated on the first frame that needs them (per supersampling factor, grown on demand) and
    reused after. Only the outputs asked for are returned: depth, face ids and fragment counts are
    None unless named in `outputs`, and the kernel does not draw them (each costs a frame's worth of
    stores: a fill is bound by them), except where the frame needs them itself (face ids for a
    material's opacity and flat's normal map; all of them for supersampling). One frame at a time: a
    Renderer is not for several threads at once.

    Each image's stats["ms"] holds the milliseconds of its stages: 'vertex' (the vertex stage),
    'setup' (projection, clip and set-up), 'binning', 'draw' (scan conversion, Phong's lighting
    included), 'lighting' (Phong's deferred lighting, its share of the draw), 'normals' (the normal map's draw, with aux), 'resolve' (the
    supersampling filter, and the 8-bit picture when made by Renderer.to_uint8).
    """

    def __init__(self, size=(800, 600), threads: int | None = None):
        self.size = check_size(size, HARD_MAX_PIXELS)  # the pixel cap is the options' (max_pixels)
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or
                                    not 1 <= threads <= MAX_THREADS):
            raise ShadeError(f"threads must be a whole number from 1 to {MAX_THREADS}, got {threads!r}")
        self.threads = threads
        self._store = {}  # buffer name: flat storage, viewed with the frame's shape

    def __repr__(self) -> str:
        W, H = self.size
        held = sum(b.nbytes for b in self._store.values())
        return f"Renderer({W}x{H}, threads={self.threads}, {held >> 20} MiB of buffers held)"

    def render(self, mesh, options: Options | None = None, outputs=(), **kwargs) -> Image:
        """Render `mesh` with `options` (and keywords over them) as shade.render does, into this
        renderer's buffers. outputs: any of 'depth', 'face', 'fragments' (OUTPUTS) to return
        besides colour and mask; the others are None in the image."""
        if not isinstance(options, Options):  # None or a mode's name: the renderer's size unless one is given
            kwargs.setdefault("size", self.size)
        o = Options.of(options, **kwargs)
        if o.size != self.size:
            raise ShadeError(f"this Renderer draws {self.size[0]}x{self.size[1]} frames, the options ask for "
                             f"{o.size[0]}x{o.size[1]}; make a shade.Renderer of that size")
        if self.threads is not None and o.threads != self.threads:
            o = dataclasses.replace(o, threads=self.threads)
        outputs = (outputs,) if isinstance(outputs, str) else tuple(outputs)
        for name in outputs:
            if name not in OUTPUTS:
                raise ShadeError(f"unknown output {name!r}; choose from {', '.join(OUTPUTS)}")
        return self._render(mesh, o, outputs)

    def to_uint8(self, image: Image, gamma: str = "linear", transparent: bool = False) -> np.ndarray:
        """image.to_uint8(gamma=, transparent=) into this renderer's own 8-bit buffer (valid until
        the next to_uint8 here), with its time added to image.stats['ms']['resolve']."""
        t = time.perf_counter()
        H, W = image.color.shape[:2]
        out = image.to_uint8(self.threads, gamma, transparent,
                             out=self._take("rgb8", (H, W, 4 if transparent else 3), np.uint8))
        ms = image.stats.setdefault("ms", {})
        ms["resolve"] = ms.get("resolve", 0.0) + 1e3 * (time.perf_counter() - t)
        return out

    def _take(self, name: str, shape, dtype) -> np.ndarray:
        """The buffer `name` viewed as a C-contiguous array of `shape`: the storage kept from an
        earlier frame when it is large enough, else a new one (kept for the next)."""
        n = 1
        for side in shape:
            n *= side
        buf = self._store.get(name)
        if buf is None or buf.size < n or buf.dtype != dtype:
            self._store.pop(name, None)  # the old storage goes before the new one comes
            buf = self._store[name] = np.empty(n, dtype)
        return buf[:n].reshape(shape)

    def _buffers(self, prefix: str, W: int, H: int) -> tuple:
        """The colour, depth, face id, fragment count and mask buffers `prefix` at W x H."""
        return (self._take(prefix + "color", (H, W, 3), np.float32), self._take(prefix + "depth", (H, W), np.float32),
                self._take(prefix + "face", (H, W), np.int32), self._take(prefix + "fragments", (H, W), np.int32),
                self._take(prefix + "mask", (H, W), np.bool_))

    def _render(self, mesh, o: Options, outputs) -> Image:
        from .kernels.clip import CLIPPED, CULLED, DEGENERATE, DRAWN, EMPTY, OUTSIDE
        from .raster import draw

        mode, interp, ssaa, aux = o.mode, o.interp, o.ssaa, o.aux
        W0, H0 = o.size
        f = prepare(mesh, o)
        ms = dict(f.ms)
        W, H = f.view.width, f.view.height
        try:
            color, depth, face, fragments, mask = self._buffers("", W, H)
        except MemoryError:
            raise ShadeError(f"not enough memory for a {W}x{H} image ({W * H * BYTES_PER_PIXEL >> 20} MiB of "
                             "buffers); choose a smaller size") from None
        s = f.setup
        d = np.array([1.0 if m.d is None else m.d for m in (f.mesh.materials or ())] or [1.0])
        # what the frame needs drawn besides colour and coverage: the outputs asked for, the face ids
        # for the opacity and flat's normal map, everything for the supersampling filter
        wanted = set(OUTPUTS if ssaa > 1 else outputs)
        if (d < 1.0).any() or ("normals" in aux and mode == "flat"):
            wanted.add("face")
        pixels, fragment_count, times = draw(f.mode, f.layout, f.threads, s, f.mesh.faces, f.face_rgb, f.lighting,
                                             f.background, color, depth if "depth" in wanted else None,
                                             face if "face" in wanted else None,
                                             fragments if "fragments" in wanted else None, mask)
        ms.update(times)  # binning, draw and (Phong) lighting
        counts = s.counts  # of each status, counted by the set-up
        stats = dict(drawn=int(counts[DRAWN] + counts[CLIPPED]), clipped=int(counts[CLIPPED]),
                     outside=int(counts[OUTSIDE]), culled=int(counts[CULLED]),
                     degenerate=int(counts[DEGENERATE]), empty=int(counts[EMPTY]),
                     faces=len(f.mesh.faces), fragments=fragment_count, pixels=pixels, mode=mode, ms=ms)
        image = Image(color=color, depth=depth, mask=mask, face=face, fragments=fragments, stats=stats, view=f.view,
                      background=f.background)
        if (d < 1.0).any():  # alpha = coverage x the opacity of the visible surface (no blending behind it)
            image.opacity = np.where(mask, d[f.lighting.materials.fmat[np.maximum(face, 0)]], 0.0).astype(np.float32)
        if "normals" in aux:
            t = time.perf_counter()
            image.normal = _normal_map(f, interp, face, mask, self)
            ms["normals"] = 1e3 * (time.perf_counter() - t)
        t = time.perf_counter()
        if ssaa > 1:
            small = dataclasses.replace(f.view, width=W0, height=H0)  # the same matrices: only the viewport differs
            image = resolve_ssaa(image, ssaa, small, f.threads, self)
        ms["resolve"] = 1e3 * (time.perf_counter() - t)
        for name in OUTPUTS:  # drawn into the renderer's own buffers, not given back
            if name not in outputs:
                setattr(image, name, None)
        return image


def _normal_map(f: Frame, interp: str, face, mask, renderer: Renderer | None = None) -> np.ndarray:
    """float32 H x W x 3 unit normals where covered, 0 elsewhere: Nf of the visible face in flat
    mode, else a second scan conversion (the NORMAL kernel) of the vertex normals, into the
    renderer's buffers when one is given."""
    from .clip import setup
    from .kernels.raster import NORMAL
    from .raster import draw
    from .vertex import NORMAL_MAP

    if f.mode == MODES.index("flat"):
        return np.where(mask[..., None], f.mesh.face_normals[np.maximum(face, 0)], 0.0).astype(np.float32)
    H, W = face.shape
    s = setup(f.mesh.vertices, f.mesh.faces, np.ascontiguousarray(f.mesh.vertex_normals), interp == "perspective",
              CULL.index(f.cull), W, H, f.threads, f.view.clip_from_world)
    buffers = (renderer or Renderer((W, H)))._buffers("normal ", W, H)
    draw(NORMAL, NORMAL_MAP, f.threads, s, f.mesh.faces, f.face_rgb, f.lighting, (0.0, 0.0, 0.0), buffers[0], None,
         None, None, buffers[4])  # only the colour (the normals) and the coverage
    return buffers[0]


def resolve_ssaa(big: Image, N: int, view, threads: int = 1, renderer: Renderer | None = None) -> Image:
    """The N x N box filter (kernels/resolve.py downsample): colour = the mean of the block's
    samples (background included), coverage = the fraction covered, mask = any covered, fragments
    summed; depth and face id are those of the block's nearest sample (the first in row order on
    a tie). Into the renderer's buffers when one is given."""
    from .kernels import launch
    from .kernels.resolve import downsample

    H, W = big.depth.shape[0] // N, big.depth.shape[1] // N
    r = renderer or Renderer((W, H))
    color, depth, face, frags, mask = r._buffers("small ", W, H)
    coverage = r._take("small coverage", (H, W), np.float32)
    normal = None if big.normal is None else r._take("small normal", (H, W, 3), np.float32)
    launch(downsample, threads, N, big.color, big.depth, big.face, big.fragments, big.mask,
           np.empty((0, 0, 3), np.float32) if big.normal is None else big.normal, color, depth, face, frags, mask,
           coverage, np.empty((0, 0, 3), np.float32) if normal is None else normal)
    stats = dict(big.stats, pixels=int(mask.sum()), samples=N * N)
    opacity = None
    if big.opacity is not None:  # the mean of the samples' opacities (0 where not covered)
        opacity = big.opacity.astype(np.float64).reshape(H, N, W, N).mean(axis=(1, 3)).astype(np.float32)
    return Image(color=color, depth=depth, mask=mask, face=face, fragments=frags, stats=stats, view=view,
                 coverage=coverage, background=big.background, normal=normal, opacity=opacity)
