"""The error view: each surface-rendering method on tessellated spheres against the exact sphere.

exact_sphere ray-casts the analytic sphere |P - c| = r through every pixel centre and lights each
hit point P with its exact normal N = (P - c) / r by the renderer's own illumination kernel
(shade.kernels.lighting.shade_points), so the exact image and the renders differ only by the
tessellation and the method. error_maps renders the icosphere sphere:K (20 * 4^K faces, vertices
on the unit sphere) in each mode with ONE camera and ONE set of lights, and compares, on the
pixels both cover:

    e(x, y) = max over RGB |I - I_exact|,   RMS = sqrt(mean over pixels and channels (I - I_exact)^2),
    PSNR = 20 log10(1 / RMS)  (peak 1)

Pixels covered by only one of the two (the silhouette of the inscribed polyhedron lies inside
the disc) are counted apart. heatmap draws the e maps as a grid (rows = levels, columns = modes)
through one shared colour scale; profile plots the grey intensity (mean of RGB) along one
scan-line and its first difference I[x+1] - I[x]: where the slope of I jumps at polygon edges
the eye sees Mach bands.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..camera import Camera, resolve
from ..errors import ShadeError
from ..framebuffer import Image
from ..labels import font
from ..shapes import MAX_SPHERE
from ..lighting import Lighting
from ..options import MODES, Options
from ..writers import write_picture

# A box whose half diagonal is 1: auto-framing (DESIGN, stage 2) then frames the unit ball itself
UNIT_BALL = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]) / math.sqrt(3.0)

# inferno at t = 0, 0.1, ..., 1 (sRGB 8-bit anchors), linearly interpolated in between
INFERNO = np.array([(0, 0, 4), (22, 11, 57), (66, 10, 104), (106, 23, 110), (147, 38, 103), (188, 55, 84),
                    (221, 81, 58), (243, 120, 25), (252, 165, 10), (246, 215, 70), (252, 255, 164)]) / 255.0
MISMATCH_RGB = (0.5, 0.5, 0.5)  # covered by the render or by the exact sphere, not both
OUTSIDE_RGB = (1.0, 1.0, 1.0)   # covered by neither: white like the figure, so zero error (black) never looks empty
SERIES_RGB = {"exact": (160, 160, 160), "flat": (31, 119, 180), "gouraud": (230, 110, 0), "phong": (30, 150, 40)}


# ----------------------------------------------------------------------------------------------
# the exact sphere

def pixel_rays(view) -> np.ndarray:
    """Unit world-space directions d (H x W x 3) through the pixel centres (x + 0.5, y + 0.5):
    NDC x = 2(x + 0.5)/W - 1, y = 1 - 2(y + 0.5)/H; in eye space d ~ (x/P00, y/P11, -1) by
    gluPerspective's x' = P00 x / -z, y' = P11 y / -z."""
    W, H = view.width, view.height
    P = view.projection
    xn = 2.0 * (np.arange(W) + 0.5) / W - 1.0
    yn = 1.0 - 2.0 * (np.arange(H) + 0.5) / H
    d = np.empty((H, W, 3))
    d[..., 0] = (xn / P[0, 0])[None, :]
    d[..., 1] = (yn / P[1, 1])[:, None]
    d[..., 2] = -1.0
    d = d @ view.view[:3, :3]  # eye -> world: R^T d, row by row
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def exact_sphere(view, lighting: Lighting, centre=(0.0, 0.0, 0.0), radius: float = 1.0,
                 threads: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast the sphere |P - c| = r and light it: (rgb float64 H x W x 3, hit bool H x W).

    Ray P = e + t d: t = -b -/+ sqrt(b^2 - (|e - c|^2 - r^2)), b = d.(e - c); the nearer root whose
    eye depth t (d.f) lies in [near, far] (what the renderer's clipping keeps). N = (P - c) / r,
    lit by shade_points with the renderer's lighting, the same code the Phong kernel runs per pixel."""
    from ..kernels import cores, launch
    from ..kernels.lighting import shade_points

    c = np.asarray(centre, dtype=np.float64).reshape(3)
    r = float(radius)
    if not (np.isfinite(c).all() and math.isfinite(r) and r > 0.0):
        raise ShadeError(f"the sphere needs a finite centre and a radius > 0, got {tuple(c)}, {radius}")
    d = pixel_rays(view)
    oc = view.eye - c
    b = d @ oc
    disc = b * b - (oc @ oc - r * r)
    root = np.sqrt(np.where(disc >= 0.0, disc, 0.0))
    depth = d @ view.forward  # eye depth per unit of t
    t = np.full(disc.shape, np.nan)
    for tk in (-b + root, -b - root):  # the nearer root last, so it wins where both are in range
        keep = (disc >= 0.0) & (tk * depth >= view.near) & (tk * depth <= view.far)
        t[keep] = tk[keep]
    hit = np.isfinite(t)
    P = np.ascontiguousarray(view.eye + d[hit] * t[hit][:, None])
    N = np.ascontiguousarray((P - c) / r)
    lit = np.empty((len(P), 3))
    KD = np.ascontiguousarray(np.repeat(lighting.materials.fkd[:1], len(P), axis=0))  # the sphere's one material
    launch(shade_points, threads or cores(), P, N, KD, np.zeros(len(P), np.int64), *lighting, lit)
    rgb = np.zeros(hit.shape + (3,))
    rgb[hit] = lit
    return rgb, hit


# ----------------------------------------------------------------------------------------------
# the error maps

@dataclass(eq=False)
class Cell:
    """One (level, mode): the render and its error against the exact sphere."""

    level: int
    mode: str
    faces: int
    image: Image          # colour, mask and face ids (depth and fragment counts None)
    error: np.ndarray     # float64 H x W: max over RGB |I - I_exact| where both cover, else 0
    both: np.ndarray      # bool: covered by the render and by the exact sphere
    mismatch: np.ndarray  # bool: covered by one only
    rms: float
    max_error: float
    psnr: float           # dB; inf when RMS = 0

    def row(self) -> dict:
        return dict(level=self.level, faces=self.faces, mode=self.mode,
                    psnr_db=None if math.isinf(self.psnr) else self.psnr, rms=self.rms,
                    max_error=self.max_error, mismatched_pixels=int(self.mismatch.sum()),
                    pixels_compared=int(self.both.sum()))


@dataclass(eq=False)
class ErrorMaps:
    """error_maps' result: the exact sphere and one Cell per (level, mode)."""

    levels: tuple
    modes: tuple
    view: object          # camera.View, the one camera of every cell
    lighting: Lighting
    exact: np.ndarray     # float64 H x W x 3
    hit: np.ndarray       # bool H x W
    cells: dict = field(default_factory=dict)  # (level, mode) -> Cell

    def cell(self, level: int, mode: str) -> Cell:
        return self.cells[(level, mode)]

    def rows(self) -> list[dict]:
        """The table: one dict per cell, levels outer, modes inner."""
        return [self.cells[(k, m)].row() for k in self.levels for m in self.modes]

    @property
    def max_error(self) -> float:
        return max(c.max_error for c in self.cells.values())


def _levels(levels) -> tuple:
    levels = tuple(levels)
    if not levels:
        raise ShadeError("give at least one sphere level")
    for k in levels:
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k <= MAX_SPHERE:
            raise ShadeError(f"sphere level {k!r} is not a whole number from 0 to {MAX_SPHERE} "
                             f"(sphere:K has 20 * 4^K faces)")
        if levels.count(k) > 1:
            raise ShadeError(f"sphere level {k} is listed twice")
    return tuple(int(k) for k in levels)


def _modes(modes) -> tuple:
    from .compare import parse_modes

    return parse_modes(modes)


def fixed_camera(camera: Camera | None, size, max_pixels: int | None = None) -> Camera:
    """The camera resolved once, framed on the unit ball, as an explicit Camera (eye, target, up,
    fov, near, far) that every level then sees unchanged."""
    from ..options import MAX_PIXELS, check_size

    W, H = check_size(size, max_pixels or MAX_PIXELS)
    v = resolve(camera or Camera(), UNIT_BALL, W, H)
    return v.camera()


def error_maps(levels=(1, 2, 3, 4), modes=MODES, size=(200, 150), options: Options | None = None,
               **render_kwargs) -> ErrorMaps:
    """Render sphere:K for each level K in each mode and compare with exact_sphere (module docstring).

    `options` (an Options) and render_kwargs (its fields, over it: camera, lights, material,
    ambient, interp, normals, specular, viewer, two_sided, cull, background, threads, max_pixels)
    are shade.render's; size is each cell's. A camera without an eye is framed on the unit ball
    once, so every level sees the same view and the same lights."""
    from ..render import prepare

    levels, modes = _levels(levels), _modes(modes)
    for key in ("mesh", "mode", "size"):
        if key in render_kwargs:
            raise ShadeError(f"error_maps sets {key} itself; pass levels=, modes= and size= instead")
    o = Options.of(options, size=size, **render_kwargs)
    if o.ssaa != 1:
        raise ShadeError("error_maps compares each pixel centre's colour with the exact sphere's; it takes ssaa=1")
    if o.camera.ortho or o.camera.fit is not None:
        raise ShadeError("shade error casts perspective rays and frames the unit sphere itself; drop --ortho and --fit")
    normals = o.normals or "mean"
    o = dataclasses.replace(o, camera=fixed_camera(o.camera, size, o.max_pixels), normals=None)
    frame = prepare("sphere:0", o, mode=modes[0])  # the view and the lights
    exact, hit = exact_sphere(frame.view, frame.lighting, threads=frame.threads)
    W, H = frame.view.width, frame.view.height
    if not hit.any():
        raise ShadeError(f"the sphere covers no pixel centre of the {W}x{H} view; check --eye, --target, "
                         "--fov, --near and --far")
    out = ErrorMaps(levels, modes, frame.view, frame.lighting, exact, hit)
    try:
        _fill(out, levels, modes, normals, o)
    except MemoryError:
        raise ShadeError(f"not enough memory for {len(levels) * len(modes)} cells of {W}x{H} (about "
                         f"{len(levels) * len(modes) * W * H * 80 >> 20} MiB); choose a smaller --size or fewer "
                         "levels") from None
    return out


def _fill(out, levels, modes, normals, options) -> None:
    """error_maps' cells: render each level in each mode and compare with out.exact."""
    from ..mesh import load_mesh
    from ..render import Renderer

    exact, hit = out.exact, out.hit
    renderer = Renderer(options.size)  # each cell drawn into the same buffers, and kept as a copy
    for k in levels:
        mesh = load_mesh(f"sphere:{k}", normals=normals)
        for m in modes:
            image = renderer.render(mesh, options, mode=m, outputs=("face",)).copy()  # face: the profile's
            both = image.mask & hit
            diff = image.color.astype(np.float64) - exact
            error = np.where(both, np.abs(diff).max(axis=-1), 0.0)
            rms = float(np.sqrt(np.mean(diff[both] ** 2))) if both.any() else math.nan
            psnr = math.inf if rms == 0.0 else 20.0 * math.log10(1.0 / rms)
            out.cells[(k, m)] = Cell(k, m, len(mesh.faces), image, error, both, image.mask ^ hit, rms,
                                     float(error.max()), psnr)


# ----------------------------------------------------------------------------------------------
# pictures

def inferno(t) -> np.ndarray:
    """The inferno colormap, float RGB in [0, 1], for t in [0, 1] (clamped): piecewise linear
    between its values at t = 0, 0.1, ..., 1."""
    t = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
    knots = np.linspace(0.0, 1.0, len(INFERNO))
    return np.stack([np.interp(t, knots, INFERNO[:, ch]) for ch in range(3)], axis=-1)


def to8(rgb) -> np.ndarray:
    """floor(255 v + 0.5), v clamped to [0, 1]: the same quantisation as the renderer's PNGs."""
    return np.floor(255.0 * np.clip(rgb, 0.0, 1.0) + 0.5).astype(np.uint8)


def cell_rgb(cell: Cell, scale: float) -> np.ndarray:
    """A cell's heat map, float H x W x 3: inferno(e / scale) where both cover, MISMATCH_RGB
    where only one does, OUTSIDE_RGB (white) outside both."""
    rgb = np.empty(cell.error.shape + (3,))
    rgb[:] = OUTSIDE_RGB
    rgb[cell.both] = inferno(cell.error[cell.both] / scale)
    rgb[cell.mismatch] = MISMATCH_RGB
    return rgb


def _text_width(draw, text, font) -> int:
    box = draw.textbbox((0, 0), text, font=font)
    return box[2] - box[0]


def _fmt(v: float) -> str:
    return f"{v:.3g}" if v != 0 else "0"


@dataclass(eq=False)
class HeatMap:
    """heatmap's result: the picture (uint8 RGB) and where each cell's pixels start in it."""

    rgb: np.ndarray
    boxes: dict  # (level, mode) -> (x0, y0), each box the cell's W x H pixels
    scale: float

    def save(self, path) -> str:
        return write_picture(path, self.rgb)


def heatmap(maps: ErrorMaps, scale: float | None = None) -> HeatMap:
    """The grid (rows = levels, columns = modes) of the error maps through inferno on one shared
    scale [0, scale] (default: the largest error of all cells), each cell labelled
    '<mode> · <faces> tris' over 'PSNR x dB', with a labelled colour bar underneath."""
    from PIL import Image as PILImage, ImageDraw

    auto = scale is None
    if auto:
        scale = maps.max_error or 1.0  # 1 when every cell is exact
    elif not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 0.0):
        raise ShadeError(f"the colour scale must be a number > 0, got {scale!r}")
    scale = float(scale)
    W, H = maps.view.width, maps.view.height
    pad, label, title_h, bar_h = 10, 30, 26, 76
    cols, rows = len(maps.modes), len(maps.levels)
    fig_w = max(pad + cols * (W + pad), 460)
    fig_h = title_h + rows * (label + H + pad) + bar_h
    fig = PILImage.new("RGB", (fig_w, fig_h), (255, 255, 255))
    pen = ImageDraw.Draw(fig)
    big, small = font(13), font(11)
    pen.text((pad, 6), "|I - I_exact| per pixel (max over RGB): sphere:K against the exact sphere",
             fill=(0, 0, 0), font=big)
    boxes = {}
    for i, k in enumerate(maps.levels):
        for j, m in enumerate(maps.modes):
            c = maps.cell(k, m)
            x0, y0 = pad + j * (W + pad), title_h + i * (label + H + pad) + label
            fig.paste(PILImage.fromarray(to8(cell_rgb(c, scale))), (x0, y0))
            pen.rectangle([x0 - 1, y0 - 1, x0 + W, y0 + H], outline=(190, 190, 190))  # the image's extent
            boxes[(k, m)] = (x0, y0)
            psnr = "inf" if math.isinf(c.psnr) else f"{c.psnr:.1f}"
            strip = PILImage.new("RGB", (W, label), (255, 255, 255))  # clipped to the cell's width
            draw = ImageDraw.Draw(strip)
            draw.text((0, 1), f"{m} · {c.faces} tris", fill=(0, 0, 0), font=small)
            draw.text((0, 15), f"PSNR {psnr} dB", fill=(0, 0, 0), font=small)
            fig.paste(strip, (x0, y0 - label))
    # colour bar: inferno from 0 to scale, ticks at quarters; then the mismatch and outside swatches
    y0 = fig_h - bar_h + 8
    bar_w = min(fig_w - 2 * pad, 360)
    ramp = to8(inferno(np.linspace(0.0, 1.0, bar_w)))
    fig.paste(PILImage.fromarray(np.repeat(ramp[None], 12, axis=0)), (pad, y0))
    pen.rectangle([pad - 1, y0 - 1, pad + bar_w, y0 + 12], outline=(0, 0, 0))
    for q in (0.0, 0.25, 0.5, 0.75, 1.0):
        x = pad + round(q * (bar_w - 1))
        pen.line([(x, y0 + 12), (x, y0 + 16)], fill=(0, 0, 0))
        tick = _fmt(q * scale) + ("+" if q == 1.0 and maps.max_error > scale else "")
        tw = _text_width(pen, tick, small)
        pen.text((min(max(x - tw // 2, 0), fig_w - tw), y0 + 17), tick, fill=(0, 0, 0), font=small)
    source = "the largest error" if auto else "as set"
    pen.text((pad, y0 + 32), f"abs error, max over RGB; scale 0 .. {_fmt(scale)} ({source})",
             fill=(0, 0, 0), font=small)
    x = pad
    for rgb, name in ((MISMATCH_RGB, "in one silhouette only"), (OUTSIDE_RGB, "outside both")):
        pen.rectangle([x, y0 + 48, x + 12, y0 + 60], fill=tuple(int(v) for v in to8(rgb)), outline=(0, 0, 0))
        pen.text((x + 17, y0 + 48), name, fill=(0, 0, 0), font=small)
        x += 32 + _text_width(pen, name, small)
    return HeatMap(np.asarray(fig), boxes, scale)


@dataclass(eq=False)
class Profile:
    """profile's result: grey I = mean of RGB along the row (NaN where not covered), its first
    difference dI[x] = I[x+1] - I[x], the columns where the visible face changes, the plot."""

    row: int
    level: int
    I: dict       # name ('exact', each mode) -> float64 (W,)
    dI: dict      # name -> float64 (W - 1,)
    edges: np.ndarray  # x with face[row, x] != face[row, x + 1], both covered: polygon edges crossed
    rgb: np.ndarray = None

    def save(self, path) -> str:
        return write_picture(path, self.rgb)


def profile(maps: ErrorMaps, row: int, level: int | None = None) -> Profile:
    """Grey intensity (mean of RGB) along scan-line `row` for each mode at `level` (default the
    first of maps.levels) and for the exact sphere, and I[x+1] - I[x], plotted in two panels."""
    W, H = maps.view.width, maps.view.height
    if isinstance(row, bool) or not isinstance(row, (int, np.integer)) or not 0 <= row < H:
        raise ShadeError(f"profile row {row} is outside the {W}x{H} cells; choose a row from 0 to {H - 1}")
    level = maps.levels[0] if level is None else level
    if level not in maps.levels:
        raise ShadeError(f"profile level {level} is not among the levels rendered "
                         f"({', '.join(str(k) for k in maps.levels)})")
    rows = np.nonzero(maps.hit.any(axis=1))[0]
    if not maps.hit[row].any():
        raise ShadeError(f"profile row {row} misses the sphere; choose a row from {rows[0]} to {rows[-1]}")
    I = {"exact": np.where(maps.hit[row], maps.exact[row].mean(axis=-1), np.nan)}
    for m in maps.modes:
        img = maps.cell(level, m).image
        I[m] = np.where(img.mask[row], img.color[row].astype(np.float64).mean(axis=-1), np.nan)
    dI = {name: v[1:] - v[:-1] for name, v in I.items()}
    face = maps.cell(level, maps.modes[0]).image.face[row]
    edges = np.nonzero((face[1:] != face[:-1]) & (face[1:] >= 0) & (face[:-1] >= 0))[0]
    p = Profile(row, level, I, dI, edges)
    p.rgb = _plot(p, maps)
    return p


def _ticks(lo: float, hi: float, n: int = 5) -> np.ndarray:
    """Round tick values (1, 2 or 5 times a power of ten apart) inside [lo, hi]."""
    raw = (hi - lo) / n
    if not raw > 0.0:
        return np.array([lo])  # a range of one value (a one-pixel-wide image)
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(s * mag for s in (1, 2, 5, 10) if s * mag >= raw)
    return np.arange(math.ceil(lo / step), math.floor(hi / step) + 1) * step


def _range(series, zero: bool) -> tuple[float, float]:
    v = np.concatenate([s[np.isfinite(s)] for s in series]) if series else np.zeros(1)
    lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
    if zero:
        lo, hi = min(lo, 0.0), max(hi, 0.0)
    span = hi - lo or 1e-3
    return lo - 0.06 * span, hi + 0.06 * span


def _plot(p: Profile, maps: ErrorMaps) -> np.ndarray:
    """Two stacked panels over x = 0 .. W-1: I(x), and I[x+1] - I[x] (its y range set by the
    smooth series, so flat's steps run off the panel), polygon edges as faint verticals."""
    from PIL import Image as PILImage, ImageDraw

    names = ["exact", *maps.modes]
    covered = np.nonzero(np.any([np.isfinite(p.I[n]) for n in names], axis=0))[0]
    x_lo, x_hi = max(covered[0] - 4, 0), min(covered[-1] + 4, maps.view.width - 1)  # the sphere's span
    left, right, top, gap, bottom, ph = 64, 16, 64, 52, 40, 220
    pw = max(3 * (x_hi - x_lo + 1), 480)
    fig = PILImage.new("RGB", (left + pw + right, top + 2 * ph + gap + bottom), (255, 255, 255))
    pen = ImageDraw.Draw(fig)
    big, small = font(13), font(11)
    pen.text((left, 6), f"scan-line {p.row} of sphere:{p.level} ({maps.cell(p.level, maps.modes[0]).faces} tris): "
             "grey I = mean of RGB", fill=(0, 0, 0), font=big)
    x = left  # the legend, one line under the title
    for name in names:
        pen.line([(x, 33), (x + 18, 33)], fill=SERIES_RGB[name], width=4 if name == "exact" else 2)
        pen.text((x + 23, 26), name, fill=(0, 0, 0), font=small)
        x += 40 + _text_width(pen, name, small)
    pen.line([(x, 27), (x, 39)], fill=(200, 200, 200))
    pen.text((x + 5, 26), "polygon edge", fill=(0, 0, 0), font=small)

    smooth = [p.dI[n] for n in names if n != "flat"] or [p.dI[n] for n in names]
    W = maps.view.width
    panels = [("intensity I", p.I, _range(list(p.I.values()), False), np.arange(W)),
              ("I[x+1] - I[x]", p.dI, _range(smooth, True), np.arange(W - 1) + 0.5)]
    for k, (ylabel, data, (lo, hi), xs) in enumerate(panels):
        y0 = top + k * (ph + gap)
        panel = PILImage.new("RGB", (pw, ph), (255, 255, 255))  # drawn apart, so lines clip at its frame
        dr = ImageDraw.Draw(panel)
        sx = lambda v: (v - x_lo + 0.5) / (x_hi - x_lo + 1) * pw  # noqa: E731  column x -> panel pixel
        sy = lambda v: (hi - v) / (hi - lo) * (ph - 1)  # noqa: E731
        for e in p.edges:
            dr.line([(sx(e + 0.5), 0), (sx(e + 0.5), ph)], fill=(225, 225, 225))
        if lo < 0 < hi:
            dr.line([(0, sy(0.0)), (pw, sy(0.0))], fill=(120, 120, 120))
        for name in names:
            v = data[name]
            ok = np.isfinite(v)
            # one polyline per run of covered pixels
            cuts = np.nonzero(np.diff(ok.astype(np.int8)))[0] + 1
            for run in np.split(np.arange(len(v)), cuts):
                if len(run) and ok[run[0]]:
                    pts = [(sx(xs[i]), sy(v[i])) for i in run]
                    if len(pts) == 1:
                        pts = pts * 2
                    dr.line(pts, fill=SERIES_RGB[name], width=4 if name == "exact" else 1)
        fig.paste(panel, (left, y0))
        pen.rectangle([left - 1, y0 - 1, left + pw, y0 + ph], outline=(0, 0, 0))
        for t in _ticks(lo, hi):
            y = y0 + sy(t)
            pen.line([(left - 5, y), (left - 1, y)], fill=(0, 0, 0))
            label = f"{t:.3g}" if abs(t) > 1e-12 else "0"
            pen.text((left - 8 - _text_width(pen, label, small), y - 6), label, fill=(0, 0, 0), font=small)
        for t in _ticks(x_lo, x_hi, 8):
            xx = left + sx(t)
            pen.line([(xx, y0 + ph), (xx, y0 + ph + 4)], fill=(0, 0, 0))
            label = f"{t:g}"
            pen.text((xx - _text_width(pen, label, small) / 2, y0 + ph + 6), label, fill=(0, 0, 0), font=small)
        pen.text((left, y0 - 16), ylabel, fill=(0, 0, 0), font=small)
    pen.text((left + pw / 2 - 60, fig.height - 18), "pixel column x", fill=(0, 0, 0), font=small)
    return np.asarray(fig)
