"""Random triangles thrown straight at the clip and scan-line kernels: huge, tiny, degenerate,
slivers, NaN and inf, behind or straddling the eye, far off-screen; in every mode (and the
normal map) and every attribute layout (textured or not, kd varying over faces or not). No
exception, coverage only from real faces, depth finite and inside [0, 1] where covered, the same bytes on a rerun.

test_under_bounds_checking reruns this module in a subprocess with NUMBA_BOUNDSCHECK=1 (its own
JIT cache), where any read or write outside an array raises instead of corrupting memory."""
import os
import subprocess
import sys

import numpy as np
from hypothesis import given, settings, strategies as st

from shade.kernels.raster import FLAT, GOURAUD, NORMAL, PHONG
from conftest import clip_draw, light_args

SPECIAL = [0.0, -0.0, 1e-300, -1e-300, 1e-12, 1e12, -1e12, 1e300, -1e300, np.inf, -np.inf, np.nan]
coordinate = st.one_of(st.floats(-4.0, 4.0), st.floats(-1e6, 1e6), st.sampled_from(SPECIAL))
vertex = st.tuples(coordinate, coordinate, coordinate,
                   st.one_of(st.floats(-2.0, 2.0), st.sampled_from([0.0, 1e-9, -1e-9, 1.0, np.nan, np.inf])))


@st.composite
def scenes(draw_):
    n = draw_(st.integers(3, 9))
    C = np.array(draw_(st.lists(vertex, min_size=n, max_size=n)), dtype=np.float64)
    # some vertices made ordinary (w = 1, near the view), so that much gets drawn beside the wild ones
    k = draw_(st.sampled_from([0, n // 2, n - 1, n]))
    C[:k, 3] = 1.0
    C[:k, :3] = np.clip(np.nan_to_num(C[:k, :3]), -1.5, 1.5)
    faces = np.array(draw_(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=1, max_size=12)),
                     dtype=np.int64)
    W, H = draw_(st.integers(1, 40)), draw_(st.integers(1, 40))
    mode = draw_(st.sampled_from([FLAT, GOURAUD, PHONG, NORMAL]))
    perspective = draw_(st.booleans())
    textured = mode in (GOURAUD, PHONG) and draw_(st.booleans())
    varying = mode == PHONG and draw_(st.booleans())  # Gouraud bakes vertex colours into its intensities
    return C, faces, W, H, mode, perspective, textured, varying


def attributes(rng, n, mode, textured, varying):
    """Random vertex attributes in the vertex stage's layout for the mode: Gouraud r g b (textured:
    then specular r g b and u v); Phong N, P (then kd when varying, u v when textured); the normal
    map N."""
    if mode == FLAT:
        return np.empty((n, 0))
    parts = [rng.uniform(-1, 1, (n, 3))]
    if mode == GOURAUD and textured:
        parts.append(rng.uniform(0, 1, (n, 3)))
    if mode == PHONG:
        parts.append(rng.uniform(-1, 1, (n, 3)))
        if varying:
            parts.append(rng.uniform(0, 1, (n, 3)))
    if textured:
        parts.append(rng.uniform(-3, 3, (n, 2)))  # the texture repeats outside [0, 1]
    return np.ascontiguousarray(np.hstack(parts))


def frame(C, faces, W, H, mode, perspective, textured, varying, workers):
    rng = np.random.default_rng(0)
    attr = attributes(rng, len(C), mode, textured, varying)
    face_rgb = rng.uniform(0, 1, (len(faces), 3))
    texture = rng.uniform(0, 1, (3, 5, 3)) if textured else None
    return clip_draw(C, faces, W, H, mode, attr, face_rgb, light_args(ka=0.2, ks=0.5, ns=8.0, Ia=0.3), perspective,
                     workers, texture, varying)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(scenes())
def test_random_triangles_never_break_the_kernels(scene):
    C, faces, W, H, mode, perspective, textured, varying = scene
    s, (color, depth, face, frags, mask), pixels, fragments = frame(*scene, workers=2)
    assert mask.tolist() == (face >= 0).tolist() and pixels == mask.sum() and fragments == frags.sum()
    assert ((face >= -1) & (face < len(faces))).all()
    assert (frags >= mask).all()
    drawn = np.isin(s.status, (0, 2))  # DRAWN, CLIPPED
    assert set(np.unique(face[mask])) <= set(np.flatnonzero(drawn))
    assert np.isfinite(depth[mask]).all() and (depth[mask] >= 0).all() and (depth[mask] <= 1).all()
    assert (depth[~mask] == np.inf).all() and (color[~mask] == 0).all()
    if mode == 0:
        assert np.isfinite(color[mask]).all()
    again = frame(*scene, workers=3)[1]
    for a, b in zip((color, depth, face, frags, mask), again):
        assert a.tobytes() == b.tobytes()


def test_under_bounds_checking(tmp_path):
    if os.environ.get("NUMBA_BOUNDSCHECK") == "1":
        return  # already the inner run
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", __file__,
                        "-k", "never_break"], capture_output=True, text=True, env=env, timeout=900,
                       cwd=os.path.dirname(__file__))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "1 passed" in p.stdout
