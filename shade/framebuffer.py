"""Pipeline stage 7, the framebuffer: colour, depth, coverage, face ids; resolve and write.

`.png` stores 8-bit RGB quantised as floor(255 I + 0.5); `.npy` stores the float32 H x W x 3
linear image, with the bool coverage mask beside it as <stem>_mask.npy. Files are written to a
temporary file in the target folder and renamed, so a failed write never leaves a partial file.
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

from .errors import ShadeError

FORMATS = (".png", ".npy")
PNG_COMPRESSION = 1  # zlib level: 1 writes a 1024x1024 frame about 3x faster than 6, files ~25% larger


@dataclass(eq=False)
class Image:
    """A rendered frame. color: float32 H x W x 3 in [0, 1]; depth: float32 window depth in
    [0, 1] (z_ndc/2 + 1/2), inf where empty; mask: bool coverage; face: int32 index of the
    visible face, -1 where empty; fragments: int32 fragments scan-converted per pixel; view: the resolved camera."""

    color: np.ndarray
    depth: np.ndarray
    mask: np.ndarray
    face: np.ndarray
    fragments: np.ndarray
    stats: dict = field(default_factory=dict)
    view: object = None  # the camera.View it was rendered with (overlays project with it)

    def to_uint8(self, threads: int | None = None) -> np.ndarray:
        """floor(255 I + 0.5) per channel, I clamped to [0, 1]."""
        from .kernels import cores, launch
        from .kernels.resolve import quantize

        out = np.empty(self.color.shape, dtype=np.uint8)
        launch(quantize, threads or cores(), np.ascontiguousarray(self.color), out)
        return out

    def save(self, path, png_compression: int = PNG_COMPRESSION) -> list[str]:
        """Write .png or .npy (+ _mask.npy) atomically; return the paths written.
        png_compression is zlib's level, 0 (none, fastest) to 9 (smallest)."""
        if png_compression not in range(10):
            raise ShadeError(f"png compression must be a whole number from 0 to 9, got {png_compression!r}")
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext not in FORMATS:
            raise ShadeError(f"cannot write {path!r}: output must end in {' or '.join(FORMATS)}")
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise ShadeError(f"output folder does not exist: {folder}")
        if ext == ".png":
            import imageio.v3 as iio

            rgb8 = self.to_uint8()
            _atomic_write(path, lambda f: iio.imwrite(f, rgb8, extension=".png", compress_level=png_compression))
            return [path]
        mask_path = os.path.splitext(path)[0] + "_mask.npy"
        _atomic_write(path, lambda f: np.save(f, self.color.astype(np.float32)))
        _atomic_write(mask_path, lambda f: np.save(f, self.mask))
        return [path, mask_path]


def write_picture(path, rgb8: np.ndarray, what: str = "the picture") -> str:
    """Write an 8-bit RGB picture (the views' grids, plots and traces) as PNG, atomically."""
    import imageio.v3 as iio

    path = os.fspath(path)
    if os.path.splitext(path)[1].lower() != ".png":
        raise ShadeError(f"cannot write {path!r}: {what} is a picture; output must end in .png")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ShadeError(f"output folder does not exist: {folder}")
    rgb8 = np.ascontiguousarray(rgb8, dtype=np.uint8)
    _atomic_write(path, lambda f: iio.imwrite(f, rgb8, extension=".png"))
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _atomic_write(path: str, write) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".part", dir=folder)
    except OSError as exc:
        raise ShadeError(f"cannot write into {folder}: {exc.strerror}") from exc
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, os.stat(path).st_mode & 0o7777 if os.path.exists(path) else 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise ShadeError(f"cannot write {path}: {exc.strerror or exc}") from exc
        raise
