"""Resolve kernels: the N x N supersampling box filter (downsample) and the 8-bit output
(encode8: clamp, optional sRGB encoding, floor(255 C + 0.5), one pass; quantize, the plain
quantisation of float values already encoded). The 16-bit PNG's floor(65535 C + 0.5) is numpy, in
framebuffer.py (Image.to_uint16, Image.encoded)."""
import numpy as np
from . import jit

NEAR = 1e-9
"""encode8's margin around the 8-bit rounding boundaries for sRGB: the C library's pow and numpy's
(a vectorised one on some machines) may differ in the last bits, so a value whose 255 C + 0.5 lies
within NEAR of a whole number marks its row to be redone by the numpy path (framebuffer.py
reference_uint8). The difference is a few units of 1e-16 in C: NEAR leaves a margin of 10^5."""


@jit(nogil=True)
def quantize(w, workers, color, out):
    """out = floor(255 clamp(I, 0, 1) + 0.5) over chunk w of the rows, in float64 so it is exact."""
    H, W, C = color.shape
    for y in range(w * H // workers, (w + 1) * H // workers):
        for x in range(W):
            for c in range(C):
                v = min(max(np.float64(color[y, x, c]), 0.0), 1.0)
                out[y, x, c] = np.uint8(np.floor(255.0 * v + 0.5))


@jit(nogil=True, _nrt=False)
def encode8(w, workers, color, mask, coverage, opacity, background, srgb, near, out, redo):
    """The 8-bit picture of chunk w of the rows, in one pass: per channel, in float64 and in the
    order of framebuffer.py's numpy path (Image.encoded, then quantize), so the bytes are the same:
      out = floor(255 clamp(C, 0, 1) + 0.5),  C = the clamped I, sRGB-encoded when srgb
    (12.92 I for I <= 0.0031308, else 1.055 I^(1/2.4) - 0.055). With 4 channels in `out` (a
    transparent picture) I is first un-mixed from the background, (I - (1 - c) background) / c
    where the covered fraction c (coverage, or the mask when coverage has no rows) is above 0, else
    0, and the fourth byte is the alpha: opacity, or c when opacity has no rows, quantised as is.
    redo[y] = whether row y holds an sRGB value within `near` of a rounding boundary (see NEAR)."""
    H, W = out.shape[0], out.shape[1]
    rgba = out.shape[2] == 4
    fractional = coverage.shape[0] > 0
    opaque = opacity.shape[0] == 0
    for y in range(w * H // workers, (w + 1) * H // workers):
        close = False
        for x in range(W):
            c = 1.0
            if rgba:
                c = np.float64(coverage[y, x]) if fractional else (1.0 if mask[y, x] else 0.0)
            for k in range(3):
                v = np.float64(color[y, x, k])
                if rgba:
                    v = (v - (1.0 - c) * background[k]) / c if c > 0.0 else 0.0
                if v < 0.0:  # np.clip: NaN stays NaN
                    v = 0.0
                elif v > 1.0:
                    v = 1.0
                if srgb:
                    if v <= 0.0031308:
                        v = 12.92 * v
                    else:
                        v = 1.055 * v ** (1.0 / 2.4) - 0.055
                v = min(max(v, 0.0), 1.0)
                t = 255.0 * v + 0.5
                q = np.floor(t)
                if srgb and (t - q < near or q + 1.0 - t < near):
                    close = True
                out[y, x, k] = np.uint8(q)
            if rgba:
                a = min(max(c if opaque else np.float64(opacity[y, x]), 0.0), 1.0)
                out[y, x, 3] = np.uint8(np.floor(255.0 * a + 0.5))
        redo[y] = close


@jit(nogil=True, _nrt=False)
def downsample(w, workers, N, color, depth, face, frags, mask, normal, c_out, d_out, f_out, n_out, m_out, cov_out,
               nrm_out):
    """The N x N box filter over chunk w of the output rows: colour = the sum of the block's samples
    in row order / N^2 (float64, then float32); coverage = covered / N^2; fragments summed; depth,
    face id (and normal, when normal has rows) of the nearest sample, the first in row order on a tie."""
    H, W = d_out.shape
    inv = 1.0 / (N * N)
    for y in range(w * H // workers, (w + 1) * H // workers):
        for x in range(W):
            r = g = b = 0.0
            covered = 0
            count = 0
            best = np.inf
            by, bx = y * N, x * N
            for j in range(y * N, y * N + N):
                for i in range(x * N, x * N + N):
                    r += np.float64(color[j, i, 0])
                    g += np.float64(color[j, i, 1])
                    b += np.float64(color[j, i, 2])
                    covered += mask[j, i]
                    count += frags[j, i]
                    if depth[j, i] < best:
                        best, by, bx = depth[j, i], j, i
            c_out[y, x, 0], c_out[y, x, 1], c_out[y, x, 2] = r * inv, g * inv, b * inv
            cov_out[y, x] = covered * inv
            n_out[y, x] = count
            m_out[y, x] = covered > 0
            d_out[y, x] = depth[by, bx]
            f_out[y, x] = face[by, bx] if covered > 0 else -1
            if normal.shape[0] > 0:
                nrm_out[y, x, 0], nrm_out[y, x, 1], nrm_out[y, x, 2] = normal[by, bx, 0], normal[by, bx, 1], normal[by, bx, 2]
