"""Labels on pictures: the font (Pillow's own, the same everywhere), text fitted to a width, and the
label strips under the compare grid's cells and a turntable's frames. The views and the batch's
contact sheet draw their words with these."""
from __future__ import annotations

import numpy as np

STRIP_RGB = (16, 16, 16)
TEXT_RGB = (255, 255, 255)


def font(size: int):
    """Pillow's own scalable font at `size` pixels (Pillow >= 10.1): the same on every machine, no
    system fonts looked up."""
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _layout(labels, width: int, height: int):
    """(font, pitch, lines per label): the largest font from 9 to 16 px (about a tenth of the cell
    height) in which every label fits on one line, else 'mode' and 'N tris' on two lines."""
    top = max(9, min(16, height // 10))
    for split in (False, True):
        parts = [p for t in labels for p in (t.split(" · ") if split else [t])]
        for size in range(top, 8, -1):
            f = font(size)
            if max(f.getlength(p) for p in parts) <= width - 8:
                return f, size + 4, 1 + split
    return f, 13, 2  # a cell too narrow for any label: clipped


def _strip(text: str, width: int, font, pitch: int, lines: int) -> np.ndarray:
    """A dark label strip with the text in white, left-aligned, clipped to the strip."""
    from PIL import Image as PILImage, ImageDraw

    strip = PILImage.new("RGB", (width, lines * pitch + 4), STRIP_RGB)
    pen = ImageDraw.Draw(strip)
    for i, line in enumerate(text.split(" · ") if lines > 1 else [text]):
        pen.text((4, 2 + i * pitch), line, fill=TEXT_RGB, font=font)
    return np.asarray(strip)


def label_strips(labels, width: int, height: int) -> list[np.ndarray]:
    """One label strip (uint8, `width` wide, all the same height) per label, for pictures of
    width x height: the grid's cells here, a turntable's modes (shade.turntable)."""
    font, pitch, lines = _layout(labels, width, height)
    return [_strip(label, width, font, pitch, lines) for label in labels]


def fit_text(text: str, font, width: float, lines: int = 1) -> list[str]:
    """`text` wrapped at spaces into at most `lines` lines each at most `width` pixels wide in
    `font` (measured with font.getlength); what still does not fit ends in an ellipsis."""
    def clip(line):
        if font.getlength(line) <= width:
            return line
        while line and font.getlength(line.rstrip() + "\u2026") > width:
            line = line[:-1]
        return line.rstrip() + "\u2026" if line else ""

    out, words = [], text.split()
    while words and len(out) < lines:
        line = words.pop(0)
        while words and font.getlength(f"{line} {words[0]}") <= width:
            line += " " + words.pop(0)
        if words and len(out) == lines - 1:  # the last line: the rest, cut short
            line = " ".join([line] + words)
            words = []
        out.append(clip(line))
    return [line for line in out if line]
