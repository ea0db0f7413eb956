"""Vertex stage kernel: world positions to homogeneous clip coordinates."""
from . import jit


@jit
def to_clip(V, M, out):
    """out[i] = M @ (V[i], 1): clip = projection @ view @ world, written out term by term."""
    for i in range(V.shape[0]):
        x, y, z = V[i, 0], V[i, 1], V[i, 2]
        for r in range(4):
            out[i, r] = M[r, 0] * x + M[r, 1] * y + M[r, 2] * z + M[r, 3]
