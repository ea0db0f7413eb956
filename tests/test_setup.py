"""The lean set-up (clip.setup: one pass over the vertices, one over the faces that also counts
statuses and bands) and the binning it feeds (raster.bin_faces: one prefix sum and one fill):
the same outputs as the straightforward reference path and a brute-force binning, for any number
of threads."""
import numpy as np
import pytest

import shade
from shade.camera import Camera, resolve
from shade.clip import setup
from shade.kernels.clip import CLIPPED, DRAWN
from shade.kernels.raster import BAND
from shade.kernels.reference import assemble
from shade.raster import bin_faces
from shade.vertex import clip_coordinates

FIELDS = ("sx", "sy", "sz", "sq", "sa", "status", "r0", "r1", "clip_of", "poly_off", "poly_idx")
W, H = 96, 70


def same(a, b):
    """Bit for bit, NaN included."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def random_scene(seed, n=400, m=900):
    """Random vertices around a camera at the origin looking down -z, some behind it, beyond the
    far plane or far outside the guard band, and random faces, some degenerate (a repeated
    vertex). Returns (world positions, faces, attributes, clip_from_world)."""
    rng = np.random.default_rng(seed)
    V = rng.normal(0, 1, (n, 3)) * (1, 1, 3) + (0, 0, -4)
    V[rng.random(n) < 0.05] *= 1e4
    F = rng.integers(0, n, (m, 3))
    F[:10, 2] = F[:10, 0]  # degenerate
    attr = np.ascontiguousarray(rng.uniform(-1, 1, (n, 3)))
    view = resolve(Camera(eye=(0, 0, 0), target=(0, 0, -1), near=1.0, far=8.0), np.array([V.min(0), V.max(0)]), W, H)
    return np.ascontiguousarray(V), np.ascontiguousarray(F, np.int64), attr, np.ascontiguousarray(view.clip_from_world)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("perspective", [True, False])
@pytest.mark.parametrize("cull", [0, 1, 2])
def test_fused_setup_equals_the_reference_path_for_any_thread_count(seed, perspective, cull):
    V, F, attr, M = random_scene(seed)
    C = clip_coordinates(V, M)
    ref = assemble(C, F, attr, perspective, cull, W, H)
    rsx, rsy, rsz, rsq, rsa, roff, ridx, rface, rr0, rr1, _ = ref
    first = None
    for workers in (1, 2, 3, 4):
        s = setup(V, F, attr, perspective, cull, W, H, workers, M)
        # the world path (the projection fused into the vertex pass) is the clip-coordinate path's bits
        t = setup(C, F, attr, perspective, cull, W, H, workers)
        for name in FIELDS + ("bands", "counts"):
            assert same(getattr(s, name), getattr(t, name)), name
        if first is None:
            first = s
        for name in FIELDS + ("counts",):  # the thread count changes nothing but the runs of bands
            assert same(getattr(s, name), getattr(first, name)), (name, workers)
        assert s.bands.shape == (workers, (H + BAND - 1) // BAND)
        assert (s.counts == np.bincount(s.status, minlength=6)).all()
        assert s.counts[CLIPPED] > 0 and s.counts[DRAWN] > 0  # both paths ran
        # every polygon of the reference, in face order, with the same rows and vertex bits
        drawn = np.flatnonzero(s.r1 > s.r0)
        assert (drawn == rface).all()
        assert (s.r0[drawn] == rr0).all() and (s.r1[drawn] == rr1).all()
        assert (s.r0[s.r1 <= s.r0] == 0).all() and (s.r1[s.r1 <= s.r0] == 0).all()
        assert np.isin(s.status[drawn], (DRAWN, CLIPPED)).all()
        nv = len(V)
        for name, r in zip(("sx", "sy", "sz", "sq", "sa"), (rsx, rsy, rsz, rsq, rsa)):
            assert same(getattr(s, name)[:nv], r[:nv]), name
        for p, f in enumerate(rface):
            c = s.clip_of[f]
            ids = F[f] if c < 0 else s.poly_idx[s.poly_off[c]:s.poly_off[c + 1]]
            rids = ridx[roff[p]:roff[p + 1]]
            assert (c >= 0) == (s.status[f] == CLIPPED)
            for name, r in zip(("sx", "sy", "sz", "sq", "sa"), (rsx, rsy, rsz, rsq, rsa)):
                assert same(getattr(s, name)[ids], r[rids]), (name, f)
        # the bins of the set-up's band counts: a brute-force listing
        assert_bins(bin_faces(s.r0, s.r1, H, workers, s.bands), s.r0, s.r1, H)


def brute_bins(r0, r1, H):
    return [[f for f in range(len(r0)) if r0[f] < r1[f] and r0[f] < (b + 1) * BAND and r1[f] > b * BAND]
            for b in range((H + BAND - 1) // BAND)]


def assert_bins(bins, r0, r1, H):
    off, items = bins
    want = brute_bins(r0, r1, H)
    assert off.dtype == np.int64 and items.dtype == np.int64 and len(off) == len(want) + 1 and off[0] == 0
    assert [list(items[off[b]:off[b + 1]]) for b in range(len(want))] == want
    assert off[-1] == len(items)


def count_runs(r0, r1, H, runs):
    """bands[w, b]: the faces of the w-th run (face order, equal runs) meeting band b, counted the slow way."""
    n, nb = len(r0), (H + BAND - 1) // BAND
    out = np.zeros((runs, nb), np.int64)
    for w in range(runs):
        for f in range(w * n // runs, (w + 1) * n // runs):
            for b in range(nb):
                if r0[f] < r1[f] and r0[f] < (b + 1) * BAND and r1[f] > b * BAND:
                    out[w, b] += 1
    return out


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("H_", [1, 16, 17, 100])
def test_bins_list_each_bands_faces_in_index_order_for_any_runs(seed, H_):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 300))
    r0 = rng.integers(0, H_, n)
    r1 = np.minimum(H_, r0 + rng.choice([0, 1, 2, 5, 17, 40, 200], n))  # some empty, some across many bands
    r0[r1 <= r0] = r1[r1 <= r0] = 0  # as the set-up leaves a face that covers no row
    r0, r1 = np.ascontiguousarray(r0, np.int64), np.ascontiguousarray(r1, np.int64)
    first = bin_faces(r0, r1, H_)  # counted here, one run
    assert_bins(first, r0, r1, H_)
    for runs in (1, 2, 3, 4):
        for workers in (1, runs, 4):
            got = bin_faces(r0, r1, H_, workers, count_runs(r0, r1, H_, runs))
            assert same(got[0], first[0]) and same(got[1], first[1]), (runs, workers)
    # counts for another height are not used: counted again
    assert_bins(bin_faces(r0, r1, H_, 2, np.zeros((2, 500), np.int64)), r0, r1, H_)


def test_render_stats_are_the_set_up_status_counts():
    torus = shade.load_mesh("torus:48,24")
    camera = Camera(eye=(1.0, 0.0, 0.1), target=(1.0, 1.0, 0.3), up=(0, 0, 1), near=0.35, far=10, fov=100)
    img = shade.render(torus, size=(160, 100), camera=camera, threads=2)
    from shade.render import prepare

    counts = np.bincount(prepare(torus, size=(160, 100), camera=camera, threads=3).setup.status, minlength=6)
    assert img.stats["clipped"] == counts[CLIPPED] > 0
    assert img.stats["drawn"] == counts[DRAWN] + counts[CLIPPED]
    assert sum(img.stats[k] for k in ("drawn", "outside", "culled", "degenerate", "empty")) == len(torus.faces)
