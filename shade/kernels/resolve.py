"""Resolve kernel: the float colour buffer to 8-bit, floor(255 I + 0.5) after clamping to [0, 1]."""
import numpy as np
from numba import prange

from . import jit


@jit(parallel=True)
def quantize(color, out):
    """out = floor(255 clamp(I, 0, 1) + 0.5), computed in float64 so that it is exact."""
    H, W, C = color.shape
    for y in prange(H):
        for x in range(W):
            for c in range(C):
                v = min(max(np.float64(color[y, x, c]), 0.0), 1.0)
                out[y, x, c] = np.uint8(np.floor(255.0 * v + 0.5))
