"""Resolve kernel: the float colour buffer to 8-bit, floor(255 I + 0.5) after clamping to [0, 1]."""
import numpy as np
from . import jit


@jit(nogil=True)
def quantize(w, workers, color, out):
    """out = floor(255 clamp(I, 0, 1) + 0.5) over chunk w of the rows, in float64 so it is exact."""
    H, W, C = color.shape
    for y in range(w * H // workers, (w + 1) * H // workers):
        for x in range(W):
            for c in range(C):
                v = min(max(np.float64(color[y, x, c]), 0.0), 1.0)
                out[y, x, c] = np.uint8(np.floor(255.0 * v + 0.5))
