"""Random triangles thrown straight at the clip and scan-line kernels: huge, tiny, degenerate,
slivers, NaN and inf, behind or straddling the eye, far off-screen. No exception, coverage only
from real faces, depth finite and inside [0, 1] where covered, the same bytes on a rerun.

test_under_bounds_checking reruns this module in a subprocess with NUMBA_BOUNDSCHECK=1 (its own
JIT cache), where any read or write outside an array raises instead of corrupting memory."""
import os
import subprocess
import sys

import numpy as np
from hypothesis import given, settings, strategies as st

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
    mode = draw_(st.integers(0, 2))
    perspective = draw_(st.booleans())
    return C, faces, W, H, mode, perspective


def frame(C, faces, W, H, mode, perspective, workers):
    rng = np.random.default_rng(0)
    attr = rng.uniform(-1, 1, (len(C), (0, 3, 6)[mode]))
    face_rgb = rng.uniform(0, 1, (len(faces), 3))
    return clip_draw(C, faces, W, H, mode, attr, face_rgb, light_args(), perspective, workers)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(scenes())
def test_random_triangles_never_break_the_kernels(scene):
    C, faces, W, H, mode, perspective = scene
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
