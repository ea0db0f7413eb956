"""End to end through shade.render: convergence to the exact sphere, mode identities,
determinism, image files."""
import math

import numpy as np
import pytest
import trimesh

import shade
from shade.camera import Camera
from conftest import MESHES

W = H = 160
EYE = np.array([0.0, 0.0, 4.0])
CAM = Camera(eye=tuple(EYE), target=(0, 0, 0), fov=35, near=1, far=10)
LIGHT = shade.DirectionalLight(direction=(1, -1, -1))
MAT = shade.lighting.DEFAULT_MATERIAL  # ka = kd = .8, ks = .5, ns = 32
Ia = 0.2


def exact_sphere():
    """Independent numpy ray cast of the unit sphere lit by LIGHT, local viewer, phong specular."""
    t = math.tan(math.radians(35) / 2)
    x = ((np.arange(W) + 0.5) / W * 2 - 1) * t
    y = (1 - (np.arange(H) + 0.5) / H * 2) * t
    X, Y = np.meshgrid(x, y)
    d = np.stack([X, Y, -np.ones_like(X)], -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    b = d @ EYE
    disc = b * b - (EYE @ EYE - 1)
    hit = disc >= 0
    tt = -b - np.sqrt(np.where(hit, disc, 0))
    P = EYE + d * tt[..., None]
    N = P
    L = -np.array(LIGHT.direction) / np.linalg.norm(LIGHT.direction)
    V = EYE - P
    V /= np.linalg.norm(V, axis=-1, keepdims=True)
    NL = N @ L
    R = 2 * NL[..., None] * N - L
    spec = np.where(NL > 0, np.maximum((R * V).sum(-1), 0) ** MAT.ns, 0)
    I = np.clip(MAT.ka[0] * Ia + MAT.kd[0] * np.maximum(NL, 0) + MAT.ks[0] * spec, 0, 1)
    return I, hit


def test_phong_converges_to_the_exact_sphere_and_beats_gouraud_and_flat():
    exact, hit = exact_sphere()
    errors = {m: [] for m in ("flat", "gouraud", "phong")}
    for level in range(1, 6):
        mesh = trimesh.creation.icosphere(subdivisions=level)
        for mode in errors:
            img = shade.render(mesh, mode=mode, size=(W, H), camera=CAM, lights=[LIGHT],
                               material=MAT, ambient=Ia)
            both = img.mask & hit
            assert both.sum() > 0.9 * hit.sum()
            err = img.color[..., 0][both] - exact[both]
            errors[mode].append(float(np.sqrt(np.mean(err ** 2))))
    print(errors)
    phong = errors["phong"]
    assert all(b < a for a, b in zip(phong, phong[1:])), phong
    assert phong[-1] < 0.01
    for k in range(5):
        assert errors["phong"][k] < errors["gouraud"][k] < errors["flat"][k], k


def test_flat_gouraud_and_phong_agree_on_a_plane():
    rng = np.random.default_rng(3)
    g = np.linspace(-1, 1, 7)
    X, Y = np.meshgrid(g, g)
    V = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], 1)
    F = []
    for i in range(6):
        for j in range(6):
            a, b, c, d = i * 7 + j, i * 7 + j + 1, (i + 1) * 7 + j + 1, (i + 1) * 7 + j
            F += [[a, b, c], [a, c, d]] if rng.random() < 0.5 else [[a, b, d], [b, c, d]]
    plane = trimesh.Trimesh(V, F, process=False)
    cam = Camera(eye=(0.4, -0.3, 3), target=(0, 0, 0))
    lights = [shade.DirectionalLight(direction=(0.3, -0.2, -1))]
    mat = shade.Material(kd=0.5, ks=0.3, ns=4)
    imgs = [shade.render(plane, mode=m, size=(96, 96), camera=cam, lights=lights, viewer="infinite", material=mat)
            for m in ("flat", "gouraud", "phong")]
    m = imgs[0].mask
    assert m.sum() > 2000 and all((i.mask == m).all() for i in imgs)
    assert 0.3 < imgs[0].color[m].min() and imgs[0].color[m].max() < 1.0
    for img in imgs[1:]:
        assert np.abs(img.color[m] - imgs[0].color[m]).max() < 1e-6


def test_perspective_and_screen_interpolation_differ_on_a_receding_plane():
    tri = trimesh.Trimesh([[-1, -1, 0], [1, -1, 0], [0, 1, -6]], [[0, 1, 2]], process=False)
    tri.vertex_normals  # noqa: B018
    lights = [shade.PointLight(position=(0, 0, 1))]
    cam = Camera(eye=(0, 0, 2), target=(0, 0, -1))
    p = shade.render(tri, mode="gouraud", size=(64, 64), camera=cam, lights=lights)
    s = shade.render(tri, mode="gouraud", size=(64, 64), camera=cam, lights=lights, interp="screen")
    assert (p.mask == s.mask).all() and (p.depth == s.depth).all()
    assert np.abs(p.color - s.color).max() > 0.02


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_bit_identical_for_any_thread_count_and_across_runs(mode):
    # 3 and 7 threads deal the 10 bands and the faces out unevenly, even on a 2-core machine
    runs = [shade.render(MESHES / "knot.obj", mode=mode, size=(200, 150), threads=t) for t in (1, 2, 2, 3, 7)]
    for img in runs[1:]:
        assert img.color.tobytes() == runs[0].color.tobytes()
        assert img.depth.tobytes() == runs[0].depth.tobytes()
        assert img.face.tobytes() == runs[0].face.tobytes()
    assert runs[0].mask.sum() > 3000


def test_cull_back_changes_nothing_on_a_closed_convex_mesh_and_front_shows_the_inside():
    none = shade.render(MESHES / "sphere_coarse.obj", size=(64, 48))
    back = shade.render(MESHES / "sphere_coarse.obj", size=(64, 48), cull="back")
    front = shade.render(MESHES / "sphere_coarse.obj", size=(64, 48), cull="front")
    assert back.color.tobytes() == none.color.tobytes()
    assert back.stats["culled"] > 0 and back.stats["fragments"] < none.stats["fragments"]
    assert (front.mask == none.mask).all() and (front.depth > none.depth)[none.mask].all()


def test_default_light_comes_from_the_upper_left():
    img = shade.render(MESHES / "sphere_fine.obj", mode="phong", size=(101, 101), material=shade.Material(ks=0))
    lum = img.color[..., 0]
    r, c = np.unravel_index(np.argmax(lum), lum.shape)
    rows, cols = np.nonzero(img.mask)
    assert r < rows.mean() and c < cols.mean()


def test_png_is_quantised_floor_255I_plus_half_and_npy_is_linear(tmp_path):
    import imageio.v3 as iio

    img = shade.render(MESHES / "torus.obj", size=(80, 60), background=(0.1, 0.2, 0.3))
    assert img.save(tmp_path / "t.png") == [str(tmp_path / "t.png")]
    png = iio.imread(tmp_path / "t.png")
    assert png.shape == (60, 80, 3) and png.dtype == np.uint8
    np.testing.assert_array_equal(png, np.floor(255 * img.color.astype(np.float64) + 0.5).astype(np.uint8))
    assert (png[0, 0] == [26, 51, 77]).all()
    paths = img.save(tmp_path / "t.npy")
    assert paths == [str(tmp_path / "t.npy"), str(tmp_path / "t_mask.npy")]
    np.testing.assert_array_equal(np.load(paths[0]), img.color)
    np.testing.assert_array_equal(np.load(paths[1]), img.mask)
    assert np.load(paths[0]).dtype == np.float32 and np.load(paths[1]).dtype == bool


def test_quantisation_is_exact_at_the_rounding_boundaries():
    k = np.arange(255, dtype=np.float64)
    edge = np.float32((k + 0.5) / 255)  # float32 values on either side of each boundary
    values = np.concatenate([np.nextafter(edge, np.float32(0)), edge, np.nextafter(edge, np.float32(1))])
    color = np.repeat(values[None, :, None], 3, axis=2).astype(np.float32)
    img = shade.Image(color=color, depth=None, mask=None, face=None, fragments=None)
    expect = np.floor(255 * color.astype(np.float64) + 0.5)
    np.testing.assert_array_equal(img.to_uint8(), expect.astype(np.uint8))


def test_a_failed_write_keeps_the_old_file_and_leaves_no_partial(tmp_path, monkeypatch):
    import imageio.v3 as iio

    img = shade.render(MESHES / "cube.obj", size=(32, 24))
    target = tmp_path / "keep.png"
    target.write_bytes(b"old")

    def broken(f, *a, **k):
        f.write(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(iio, "imwrite", broken)
    with pytest.raises(shade.ShadeError, match="No space left on device"):
        img.save(target)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.png"]


def test_bad_render_arguments_are_refused():
    for kw, msg in [(dict(mode="toon"), "unknown mode 'toon'; choose one of flat, gouraud, phong"),
                    (dict(size=(0, 10)), "size must be two positive"),
                    (dict(interp="linear"), "unknown interpolation"),
                    (dict(cull="both"), "unknown cull mode"),
                    (dict(background=(2, 0, 0)), "background must lie in"),
                    (dict(threads=0), "threads must be a whole number from 1 to 256, got 0")]:
        with pytest.raises(shade.ShadeError, match=msg):
            shade.render(MESHES / "cube.obj", **kw)
