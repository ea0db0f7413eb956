"""Resolve kernels: the N x N supersampling box filter (downsample) and the 8-bit output
(encode8: clamp, optional sRGB encoding, floor(255 C + 0.5), one pass; quantize, the plain
quantisation of float values already encoded). The 16-bit PNG's floor(65535 C + 0.5) is numpy, in
framebuffer.py (Image.to_uint16, Image.encoded)."""
import numpy as np
from . import jit

NEAR = 1e-10
"""encode8's margin, in linear intensity, around the sRGB steps (the inputs where the byte goes up,
framebuffer.srgb_steps): they are found with numpy's own encoding, whose pow may be a vectorised
one that differs from the C library's in the last bits, so an intensity within NEAR of a step
marks its row to be redone by the numpy path (framebuffer.reference_uint8). A step moves by a few
units of 1e-16 between two pows: NEAR leaves a margin of 10^5. (Of the 1.07e9 float32 in [0, 1],
values in 21 rows of 2048 lie that near a step.)"""
BUCKETS = 4096
"""The buckets of the sRGB steps: first[i] is the byte of intensity i / BUCKETS. The steps are at
least 3.0e-4 apart (where the encoding is steepest, just above its breakpoint), more than a
bucket, so an intensity is at most one step above its bucket's first byte."""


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
def encode8(w, workers, color, mask, coverage, opacity, background, srgb, step, first, near, out, redo):
    """The 8-bit picture of chunk w of the rows in one pass, the same bytes as framebuffer.py's
    numpy path (Image.encoded, then quantize). color: float H x 3W (the image's rows); out: uint8
    H x 3W, or H x 4W for a transparent picture. Per channel, in float64:
      I clamped to [0, 1] (NaN: 0, what the numpy path's cast gives), then
      linear: floor(255 I + 0.5), the numpy path's own arithmetic;
      srgb:   the number of steps at or below I: step[k] (k = 1 .. 255, step[0] = -inf,
              step[256] = inf) is the least intensity the numpy path encodes to byte k or more
              (framebuffer.srgb_steps): first[int(BUCKETS I)], plus one when I is at or above
              the next step (see BUCKETS); a row with an I within `near` of a step is marked in
              redo (see NEAR).
    Transparent: I is first un-mixed from the background, (I - (1 - c) background) / c where the
    covered fraction c (coverage; the mask when coverage has no rows) is above 0, else 0, and the
    fourth byte is the alpha, opacity (c when opacity has no rows), quantised linearly."""
    H = out.shape[0]
    rgba = out.shape[1] != color.shape[1]
    W = color.shape[1] // 3
    fractional = coverage.shape[0] > 0
    opaque = opacity.shape[0] == 0
    for y in range(w * H // workers, (w + 1) * H // workers):
        src, dst = color[y], out[y]
        close = False
        if not rgba and not srgb:  # the common case: one flat loop, vectorised
            for i in range(3 * W):
                v = np.float64(src[i])
                v = v if v > 0.0 else 0.0
                v = v if v < 1.0 else 1.0
                dst[i] = np.uint8(np.int32(255.0 * v + 0.5))  # 255 v + 0.5 > 0: truncation is floor
        elif not rgba:
            for i in range(3 * W):
                v = np.float64(src[i])
                v = v if v > 0.0 else 0.0
                v = v if v < 1.0 else 1.0
                b = np.int32(first[np.int32(v * BUCKETS)])
                b += v >= step[b + 1]
                close |= (v - step[b] < near) | (step[b + 1] - v < near)
                dst[i] = np.uint8(b)
        else:
            for x in range(W):
                c = np.float64(coverage[y, x]) if fractional else (1.0 if mask[y, x] else 0.0)
                c = c if c > 0.0 else 0.0  # (NaN: 0, as the numpy path's c > 0 test gives)
                for k in range(3):
                    v = np.float64(src[3 * x + k])
                    v = (v - (1.0 - c) * background[k]) / c if c > 0.0 else 0.0
                    v = v if v > 0.0 else 0.0
                    v = v if v < 1.0 else 1.0
                    if srgb:
                        b = np.int32(first[np.int32(v * BUCKETS)])
                        b += v >= step[b + 1]
                        close |= (v - step[b] < near) | (step[b + 1] - v < near)
                        dst[4 * x + k] = np.uint8(b)
                    else:
                        dst[4 * x + k] = np.uint8(np.int32(255.0 * v + 0.5))
                a = c if opaque else np.float64(opacity[y, x])
                a = a if a > 0.0 else 0.0
                a = a if a < 1.0 else 1.0
                dst[4 * x + 3] = np.uint8(np.int32(255.0 * a + 0.5))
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
