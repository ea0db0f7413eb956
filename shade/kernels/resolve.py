"""Resolve kernels: the N x N supersampling box filter (downsample) and the 8-bit quantisation
(quantize), floor(255 I + 0.5) after clamping to [0, 1]. The 16-bit PNG's floor(65535 C + 0.5)
and the sRGB encoding are numpy, in framebuffer.py (Image.to_uint16, Image.encoded)."""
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
