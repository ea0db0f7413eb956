"""The render parameters a shade PNG carries (its 'shade' text chunk), read as untrusted input.

The chunk is read without decoding the image (so a decompression bomb costs nothing), from regular
files only (a FIFO or a device is refused, never waited on), and bounded in size. `recorded` checks
its structure and keeps only the options that are render parameters (PARAMETERS): never an output
path, never a limit. The values are JSON as stored; the command line's option types check them
(cli/info.py). `shade render --from` and `shade info` both read a PNG through `recorded`.
"""
from __future__ import annotations

import json
import os

from . import files
from .errors import ShadeError
from .options import MACHINE_KEYS, OUTPUT_KEYS, RECORDED

METADATA_KEY = "shade"  # the PNG text chunk holding the render parameters

# The options of `shade render` that a PNG may set: everything that makes the picture, nothing
# that names a file (-o, --depth, --aux), sets a limit (--max-pixels) or fits a machine (--threads).
# The render options (shade.options.Options.record) and the output's settings.
PARAMETERS = RECORDED + OUTPUT_KEYS
# Recorded by earlier versions and by shade batch, ignored without a word: only the command line
# sets them (the pixels are the same for any number of threads).
NOT_PARAMETERS = MACHINE_KEYS
MAX_TEXT = 1 << 20  # bytes of metadata text; shade writes about 1 KB


def open_regular(path: str, what: str = "file"):
    """files.open_regular with the errors a user reads: a FIFO, device or socket is refused."""
    try:
        return files.open_regular(path)
    except files.NotRegular:
        raise ShadeError(f"{path} is not a regular file; shade reads a {what} only from a regular file") from None
    except OSError as exc:
        raise ShadeError(f"cannot read {path}: {exc.strerror}") from None


def read_text(path) -> str | None:
    """The 'shade' text chunk of a PNG, or None; the image data is never decoded."""
    from PIL import PngImagePlugin

    path = os.fspath(path)
    with open_regular(path, "PNG") as f:
        try:
            # The plugin class reads the chunks before the image data and stops there; unlike
            # Image.open it applies no decompression-bomb check, which concerns decoding only.
            text = PngImagePlugin.PngImageFile(f).info.get(METADATA_KEY)
        except (SyntaxError, OSError, ValueError, EOFError) as exc:
            what = "not a PNG file" if str(exc) == "not a PNG file" else f"not a readable PNG ({exc})"
            raise ShadeError(f"{path}: {what}") from None
    if text is not None and not isinstance(text, str):
        return None
    if text is not None and len(text) > MAX_TEXT:
        raise ShadeError(f"{path}: its '{METADATA_KEY}' text is {len(text)} bytes, over the {MAX_TEXT} a shade "
                         "PNG can hold; it was not written by shade")
    return text


def image_size(path) -> tuple[int, int]:
    """(width, height) of a PNG, from its header: the image data is never decoded."""
    from PIL import PngImagePlugin

    with open_regular(os.fspath(path), "PNG") as f:
        try:
            return PngImagePlugin.PngImageFile(f).size
        except (SyntaxError, OSError, ValueError, EOFError) as exc:
            raise ShadeError(f"{os.fspath(path)}: not a readable PNG ({exc})") from None


def read(path):
    """The parsed 'shade' text chunk (any JSON value), or None when there is none."""
    text = read_text(path)
    if text is None:
        return None
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise ShadeError(f"{os.fspath(path)}: its '{METADATA_KEY}' text is not valid JSON "
                         f"({str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__})") from None


def _text(meta: dict, key: str, where: str, required: bool = False) -> str | None:
    value = meta.get(key)
    if value is None and not required:
        return None
    if not isinstance(value, str) or not value or "\0" in value:
        got = "nothing" if value is None else repr(value)[:60] if isinstance(value, str) else type(value).__name__
        raise ShadeError(f"{where}: the recorded {key} must be a non-empty text without NUL, got {got}")
    return value


def recorded(path) -> tuple[dict, list]:
    """(metadata, ignored) of a PNG written by shade render: metadata has the stored keys shade
    (version), command, mesh, mesh_path, scene and options, each checked for its type, options
    holding only PARAMETERS (values as stored); ignored lists the recorded option names that are
    neither PARAMETERS nor NOT_PARAMETERS (outputs of a crafted file, options of a newer shade)."""
    where = os.fspath(path)
    meta = read(path)
    if not isinstance(meta, dict) or meta.get("command") != "render":
        raise ShadeError(f"{where} carries no shade render parameters (was it written by shade render?)")
    options = meta.get("options")
    if not isinstance(options, dict):
        raise ShadeError(f"{where}: the recorded options must be a JSON object, got "
                         f"{'nothing' if options is None else type(options).__name__}")
    out = dict(shade=_text(meta, "shade", where) or "?", command="render",
               mesh=_text(meta, "mesh", where, required=meta.get("scene") is None),
               mesh_path=_text(meta, "mesh_path", where), scene=_text(meta, "scene", where),
               options={k: v for k, v in options.items() if k in PARAMETERS})
    ignored = sorted(k for k in options if k not in PARAMETERS and k not in NOT_PARAMETERS)
    return out, ignored
