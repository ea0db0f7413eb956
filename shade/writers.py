"""Image writers: 8-bit PNG (with the render record as its 'shade' text), JPEG and WebP, 16-bit PNG,
EXR, and the views' pictures; the formats an output may have and the pairs of format and options
that cannot be written. Every file through files.atomic_write (a temporary file renamed when
complete). The Image (shade/framebuffer.py) decides what goes in; this module how it is encoded."""
from __future__ import annotations

import io
import json
import os

import numpy as np

from .errors import ShadeError
from .files import atomic_write
from .metadata import METADATA_KEY

FORMATS = (".png", ".npy", ".jpg", ".jpeg", ".webp", ".exr")
JPEG_QUALITY = 95
PNG_COMPRESSION = 1  # zlib level: 1 writes a 1024x1024 frame about 3x faster than 6, files ~25% larger


def write_rgb8(f, rgb8: np.ndarray, ext: str, compression: int = PNG_COMPRESSION, metadata: dict | None = None):
    """rgb8 (H x W x 3 or 4 uint8) into the open file (or "<bytes>": returned) as ext: PNG at zlib level
    compression with metadata as its 'shade' text (JSON, keys sorted), lossless WebP, JPEG at
    JPEG_QUALITY."""
    import imageio.v3 as iio

    options = {".png": dict(compress_level=compression), ".webp": dict(lossless=True)}.get(
        ext, dict(quality=JPEG_QUALITY))
    if ext == ".png" and metadata is not None:
        from PIL.PngImagePlugin import PngInfo

        options["pnginfo"] = PngInfo()
        options["pnginfo"].add_text(METADATA_KEY, json.dumps(metadata, sort_keys=True))
    return iio.imwrite(f, rgb8, extension=ext, **options)


def png_bytes(rgb8: np.ndarray, metadata: dict | None = None) -> bytes:
    """The 8-bit PNG shade render writes (zlib level PNG_COMPRESSION, the record as its text), as bytes."""
    return write_rgb8("<bytes>", rgb8, ".png", PNG_COMPRESSION, metadata)


def companions(path, kinds=()) -> dict:
    """The files written beside an image `path`: its mask (with .npy) and the aux buffers `kinds`
    ('normals': <stem>_normals.png, or .npy beside a .npy; 'faceid': <stem>_faceid.npy)."""
    stem, ext = os.path.splitext(os.fspath(path))
    npy = ext.lower() == ".npy"
    out = {"mask": stem + "_mask.npy"} if npy else {}
    if "normals" in kinds:
        out["normals"] = stem + ("_normals.npy" if npy else "_normals.png")
    if "faceid" in kinds:
        out["faceid"] = stem + "_faceid.npy"
    return out


def check_output(path: str, ext: str, bit_depth: int, gamma: str, transparent: bool) -> None:
    """Refuse a format/option pair that cannot be written, before any render."""
    if ext == ".npy" and (bit_depth != 8 or gamma != "linear" or transparent):
        raise ShadeError(f"{path}: .npy holds the float32 linear image and its mask; bit depth, gamma and "
                         "transparency apply to .png, .jpg and .webp")
    if ext == ".exr" and (bit_depth != 8 or gamma != "linear"):
        raise ShadeError(f"{path}: EXR holds float32 linear light; bit depth and gamma apply to .png, .jpg, .webp")
    if bit_depth == 16 and ext != ".png":
        raise ShadeError(f"{path}: 16 bits per channel need .png")
    if transparent and ext in (".jpg", ".jpeg"):
        raise ShadeError(f"{path}: JPEG has no alpha channel; use .png or .webp for a transparent image")


def write_exr(path: str, pixels: dict) -> None:
    """EXR channels ({"RGB" or "RGBA": float32 H x W x C}: Image.exr_pixels) through OpenEXR
    (pip install 'shade[exr]'), ZIP-compressed scan lines, to a temporary file renamed when complete."""
    try:
        import OpenEXR
    except ImportError:
        raise ShadeError("writing .exr needs OpenEXR: pip install 'shade[exr]' (or write .npy)") from None

    def write(tmp):
        with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, pixels) as f:
            f.write(tmp)

    atomic_write(path, write, to_path=True)


def write_png16(f, pixels: np.ndarray, compression: int, metadata: dict | None = None) -> None:
    """A 16-bit RGB or RGBA PNG (pypng: Pillow writes 16-bit grey only), with the metadata as a
    tEXt chunk before the image data."""
    import png

    H, W, C = pixels.shape
    writer = png.Writer(W, H, greyscale=False, alpha=C == 4, bitdepth=16, compression=compression)
    if metadata is None:
        writer.write(f, pixels.reshape(H, W * C))
        return
    buf = io.BytesIO()
    writer.write(buf, pixels.reshape(H, W * C))
    chunks = list(png.Reader(bytes=buf.getvalue()).chunks())
    text = METADATA_KEY.encode("latin-1") + b"\0" + json.dumps(metadata, sort_keys=True).encode("latin-1", "replace")
    png.write_chunks(f, chunks[:1] + [(b"tEXt", text)] + chunks[1:])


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
    atomic_write(path, lambda f: iio.imwrite(f, rgb8, extension=".png"))
    return path
