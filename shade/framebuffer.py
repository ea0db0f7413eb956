"""Pipeline stage 7, the framebuffer: colour, depth, coverage, face ids; resolve and write.

Resolve: clamp to [0, 1], optionally sRGB-encode (IEC 61966-2-1:
    C = 12.92 I for I <= 0.0031308, else 1.055 I^(1/2.4) - 0.055),
then quantise, floor(255 C + 0.5) for 8 bits or floor(65535 C + 0.5) for 16. `.png` holds 8- or
16-bit RGB (RGBA with transparent=True: straight alpha = coverage, the fraction of covered
samples when supersampled); `.jpg` and `.webp` hold 8-bit RGB (WebP also RGBA); `.exr` (the exr
extra) float32 linear RGB or premultiplied RGBA; `.npy` holds the
float32 H x W x 3 linear image, with the bool coverage mask beside it as <stem>_mask.npy. Files
are written to a temporary file in the target folder and renamed, so a failed write never leaves
a partial file.
"""
from __future__ import annotations

import dataclasses
import functools
import os
from dataclasses import dataclass, field

import numpy as np

from .errors import ShadeError
from .files import atomic_write
from .options import BIT_DEPTHS, GAMMA, choice  # noqa: F401  (the command's choices too)
from .writers import (FORMATS, PNG_COMPRESSION, check_output, companions, write_exr, write_picture, write_png16,
                      write_rgb8)



def srgb(I: np.ndarray) -> np.ndarray:
    """The sRGB encoding of linear I in [0, 1] (IEC 61966-2-1), float64."""
    I = np.asarray(I, dtype=np.float64)
    return np.where(I <= 0.0031308, 12.92 * I, 1.055 * np.power(np.maximum(I, 0.0031308), 1.0 / 2.4) - 0.055)


ARRAYS = ("color", "depth", "mask", "face", "fragments", "coverage", "normal", "opacity")
"""The Image fields that hold per-pixel arrays."""


@functools.cache
def srgb_steps() -> tuple[np.ndarray, np.ndarray]:
    """The sRGB 8-bit quantisation as steps, for the resolve kernel (kernels/resolve.py encode8):
    step[k], k = 1 .. 255, the least float64 intensity I in [0, 1] that the numpy path (srgb, then
    floor(255 C + 0.5)) turns into byte k or more, found by bisection over the float64 numbers with
    that path itself; step[0] = -inf, step[256] = inf. first[i], i = 0 .. BUCKETS: the byte of
    i / BUCKETS, where the kernel starts (no bucket holds two steps). byte(I) = the number of steps
    at or below I."""
    from .kernels.resolve import BUCKETS

    def byte(v):
        return np.floor(255.0 * np.minimum(np.maximum(srgb(v), 0.0), 1.0) + 0.5)

    k = np.arange(1, 256)
    lo = np.zeros(255, np.int64)  # byte(lo) < k <= byte(hi), as float64 bit patterns (ordered like the numbers)
    hi = np.full(255, np.float64(1.0).view(np.int64))
    while (hi - lo > 1).any():
        mid = (lo + hi) // 2
        up = byte(mid.view(np.float64)) >= k
        hi, lo = np.where(up, mid, hi), np.where(up, lo, mid)
    step = np.concatenate([[-np.inf], hi.view(np.float64), [np.inf]])
    if np.diff(step[1:256]).min() <= 1.0 / BUCKETS:
        raise RuntimeError("two sRGB steps in one bucket: the resolve kernel would need more buckets")
    first = np.searchsorted(step[1:256], np.arange(BUCKETS + 1) / BUCKETS, side="right").astype(np.int16)
    step.flags.writeable = first.flags.writeable = False
    return step, first


def reference_uint8(image: "Image", gamma: str = "linear", transparent: bool = False) -> np.ndarray:
    """The 8-bit picture through numpy: Image.encoded (float64), then floor(255 C + 0.5) by the
    plain quantize kernel. What Image.to_uint8 did before its one-pass kernel, and what that kernel
    is tested against; it also redoes the rows encode8 cannot decide (kernels/resolve.py NEAR)."""
    from .kernels import launch
    from .kernels.resolve import quantize

    src = image.color if gamma == "linear" and not transparent else image.encoded(gamma, transparent)
    out = np.empty(src.shape, dtype=np.uint8)
    launch(quantize, 1, np.ascontiguousarray(src), out)
    return out


@dataclass(eq=False)
class Image:
    """A rendered frame. color: float32 H x W x 3 in [0, 1] (over the background); depth: float32
    window depth in [0, 1] (z_ndc/2 + 1/2), inf where empty; mask: bool coverage; face: int32
    index of the visible face, -1 where empty; fragments: int32 fragments scan-converted per
    pixel; coverage: float32 fraction of covered samples (supersampled images, else None);
    view: the resolved camera; background: the colour the image was cleared to; normal: the
    normal map when asked for (render(aux=...)). depth, face and fragments are None when the
    frame was drawn without them (Renderer.render's outputs).

    An image from a shade.Renderer shows the renderer's own buffers: its arrays are valid until
    that renderer's next render (like a GL framebuffer); copy() keeps them."""

    color: np.ndarray
    depth: np.ndarray | None
    mask: np.ndarray
    face: np.ndarray | None
    fragments: np.ndarray | None
    stats: dict = field(default_factory=dict)
    view: object = None  # the camera.View it was rendered with (overlays project with it)
    coverage: np.ndarray | None = None
    background: tuple = (0.0, 0.0, 0.0)
    normal: np.ndarray | None = None  # float32 H x W x 3 unit normals (render(aux=("normals",)))
    opacity: np.ndarray | None = None  # float32 H x W alpha with the materials' d, when a d is below 1

    def __repr__(self) -> str:
        """Image(W x H, mode, covered pixels, face counts): a summary, not the arrays."""
        H, W = self.mask.shape
        s = self.stats
        parts = [f"{W}x{H}"] + ([s["mode"]] if "mode" in s else [])
        if s.get("samples", 1) > 1:
            parts.append(f"{s['samples']} samples per pixel")
        parts.append(f"{int(self.mask.sum())} of {W * H} pixels covered")
        if "faces" in s:
            parts.append(f"{s['faces']} faces: {s.get('drawn', 0)} drawn, {s.get('culled', 0)} culled, "
                         f"{s.get('outside', 0)} outside")
        extra = [k for k in ("coverage", "normal", "opacity") if getattr(self, k) is not None]
        parts += [f"also {', '.join(extra)}"] if extra else []
        return f"Image({', '.join(parts)})"

    @property
    def covered(self) -> np.ndarray:
        """float32 H x W: the fraction of the pixel's samples covered (0 or 1 unless supersampled)."""
        return self.mask.astype(np.float32) if self.coverage is None else self.coverage

    @property
    def alpha(self) -> np.ndarray:
        """float32 H x W: the alpha of a transparent output, the covered fraction of the samples
        weighted by the opacity (MTL d) of the surface each one shows."""
        return self.covered if self.opacity is None else self.opacity

    def encoded(self, gamma: str = "linear", transparent: bool = False) -> np.ndarray:
        """float64 H x W x 3 (x 4 when transparent) in [0, 1]: clamped, sRGB-encoded if asked.
        Transparent: straight (not premultiplied) colour, (I - (1 - a) background) / a, and alpha a."""
        choice(gamma, GAMMA, "gamma")
        I = self.color.astype(np.float64)
        if transparent:  # un-mix the background by the covered fraction; alpha may also carry opacity
            c = self.covered.astype(np.float64)[..., None]
            a = self.alpha.astype(np.float64)[..., None]
            with np.errstate(divide="ignore", invalid="ignore"):
                I = np.where(c > 0, (I - (1.0 - c) * np.asarray(self.background)) / c, 0.0)
        I = np.clip(I, 0.0, 1.0)
        if gamma == "srgb":
            I = srgb(I)
        return np.concatenate([I, a], axis=-1) if transparent else I

    def copy(self) -> "Image":
        """The image with arrays of its own (and its own stats): what to keep of a Renderer's frame
        past the renderer's next render."""
        arrays = {k: None if getattr(self, k) is None else getattr(self, k).copy() for k in ARRAYS}
        stats = {k: dict(v) if isinstance(v, dict) else v for k, v in self.stats.items()}
        return dataclasses.replace(self, stats=stats, **arrays)

    def to_uint8(self, threads: int | None = None, gamma: str = "linear", transparent: bool = False,
                 out: np.ndarray | None = None) -> np.ndarray:
        """floor(255 C + 0.5) per channel, C the clamped (and encoded) intensity: uint8 H x W x 3
        (x 4 when transparent, alpha last), in one pass of the resolve kernel (kernels/resolve.py
        encode8) on `threads` threads (None: every core), the same bytes as the numpy path
        (reference_uint8). out: a C-contiguous uint8 array of that shape to write into (what a
        Renderer reuses), else a new one."""
        from .kernels import cores, launch
        from .kernels.resolve import NEAR, encode8

        choice(gamma, GAMMA, "gamma")
        H, W = self.color.shape[:2]
        shape = (H, W, 4 if transparent else 3)
        if out is None:
            out = np.empty(shape, np.uint8)
        elif out.shape != shape or out.dtype != np.uint8 or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous uint8 array of shape {shape}, got {out.dtype} {out.shape}")
        redo = np.empty(H, np.bool_)
        none = np.empty((0, 0), np.float32)
        mask, coverage = np.empty((0, 0), np.bool_), none  # what a transparent picture un-mixes by
        if transparent and self.coverage is None and self.mask.dtype == np.bool_:
            mask = np.ascontiguousarray(self.mask)
        elif transparent:
            coverage = np.ascontiguousarray(self.covered)
        step, first = srgb_steps()
        launch(encode8, threads or cores(), np.ascontiguousarray(self.color).reshape(H, 3 * W), mask, coverage,
               none if self.opacity is None or not transparent else np.ascontiguousarray(self.opacity),
               np.asarray(self.background, np.float64), gamma == "srgb", step, first, NEAR, out.reshape(H, -1), redo)
        rows = np.flatnonzero(redo)
        if rows.size:  # an sRGB value at a rounding boundary: numpy's pow decides, as it always has
            part = Image(self.color[rows], None, None if self.mask is None else self.mask[rows], None, None,
                         background=self.background,
                         coverage=None if self.coverage is None else self.coverage[rows],
                         opacity=None if self.opacity is None else self.opacity[rows])
            out[rows] = reference_uint8(part, gamma, transparent)
        return out

    def to_uint16(self, gamma: str = "linear", transparent: bool = False) -> np.ndarray:
        """floor(65535 C + 0.5) per channel, C the clamped (and encoded) intensity."""
        return np.floor(65535.0 * self.encoded(gamma, transparent) + 0.5).astype(np.uint16)

    def _repr_png_(self) -> bytes:
        """The 8-bit PNG, so that Jupyter shows the image."""
        import imageio.v3 as iio

        return iio.imwrite("<bytes>", self.to_uint8(), extension=".png")

    def save(self, path, png_compression: int = PNG_COMPRESSION, bit_depth: int = 8, gamma: str = "linear",
             transparent: bool = False, metadata: dict | None = None) -> list[str]:
        """Write .png, .jpg, .webp or .npy (+ _mask.npy) atomically; return the paths written.
        png_compression is zlib's level, 0 (none, fastest) to 9 (smallest); bit_depth 8 or 16 (PNG);
        gamma 'linear' or 'srgb'; transparent: RGBA with alpha = coverage (PNG, WebP); metadata: a
        JSON-able dict stored in a PNG as the text chunk 'shade' (see shade.metadata.read)."""
        if png_compression not in range(10):
            raise ShadeError(f"png compression must be a whole number from 0 to 9, got {png_compression!r}")
        choice(bit_depth, BIT_DEPTHS, "bit depth")
        choice(gamma, GAMMA, "gamma")
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext not in FORMATS:
            raise ShadeError(f"cannot write {path!r}: output must end in {', '.join(FORMATS)}")
        check_output(path, ext, bit_depth, gamma, transparent)
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise ShadeError(f"output folder does not exist: {folder}")
        if ext == ".exr":
            write_exr(path, self.exr_pixels(transparent))
            return [path]
        if ext == ".npy":
            mask_path = companions(path)["mask"]
            atomic_write(path, lambda f: np.save(f, self.color.astype(np.float32)))
            atomic_write(mask_path, lambda f: np.save(f, self.mask))
            return [path, mask_path]
        if bit_depth == 16:
            atomic_write(path, lambda f: write_png16(f, self.to_uint16(gamma, transparent), png_compression, metadata))
            return [path]
        rgb8 = self.to_uint8(gamma=gamma, transparent=transparent)
        atomic_write(path, lambda f: write_rgb8(f, rgb8, ext, png_compression, metadata))
        return [path]

    def exr_pixels(self, transparent: bool = False) -> dict:
        """EXR's channels: float32 linear RGB, or with transparent RGBA with the colour premultiplied
        by alpha (the EXR convention)."""
        if not transparent:
            return {"RGB": np.ascontiguousarray(self.color, dtype=np.float32)}
        # premultiplied: the straight colour times alpha is the colour minus the background's share
        c = self.covered.astype(np.float64)[..., None]
        a = self.alpha.astype(np.float64)[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            rgb = np.where(c > 0, (self.color - (1.0 - c) * np.asarray(self.background)) * (a / c), 0.0)
        return {"RGBA": np.ascontiguousarray(np.concatenate([rgb, a], axis=-1), dtype=np.float32)}

    def save_depth(self, path) -> str:
        """Write the depth buffer: .npy float32 window depth (inf where empty), or .png 16-bit grey
        with the covered depths' range [dmin, dmax] mapped to 0..65534 (near dark) and 65535 empty."""
        import imageio.v3 as iio

        if self.depth is None:
            raise ShadeError("no depth buffer: this frame was drawn without one (Renderer.render(outputs=('depth',)))")
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext == ".npy":
            atomic_write(path, lambda f: np.save(f, self.depth.astype(np.float32)))
            return path
        if ext != ".png":
            raise ShadeError(f"cannot write {path!r}: the depth buffer goes to .npy or .png")
        d = self.depth.astype(np.float64)
        lo, hi = (d[self.mask].min(), d[self.mask].max()) if self.mask.any() else (0.0, 1.0)
        g = np.full(d.shape, 65535, np.uint16)
        g[self.mask] = np.floor(65534.0 * (d[self.mask] - lo) / ((hi - lo) or 1.0) + 0.5)
        atomic_write(path, lambda f: iio.imwrite(f, g, extension=".png"))
        return path

    def save_aux(self, path, kinds) -> list[str]:
        """Write auxiliary buffers beside `path` (names from companions): 'normals' as (N + 1)/2,
        8-bit, black where empty (.npy float32 when `path` is .npy); 'faceid' as int32 .npy."""
        names = companions(path, kinds)
        if "normals" in kinds:
            if self.normal is None:
                raise ShadeError("no normal map: render with aux=('normals',)")
            if names["normals"].endswith(".npy"):
                atomic_write(names["normals"], lambda f: np.save(f, self.normal.astype(np.float32)))
            else:
                write_picture(names["normals"], np.where(self.mask[..., None], np.floor(127.5 * (self.normal + 1.0) + 0.5),
                                                         0).astype(np.uint8))
        if "faceid" in kinds:
            if self.face is None:
                raise ShadeError("no face ids: this frame was drawn without them (Renderer.render(outputs=('face',)))")
            atomic_write(names["faceid"], lambda f: np.save(f, self.face.astype(np.int32)))
        return [names[k] for k in ("normals", "faceid") if k in kinds]


