"""shade.Renderer: frames into reused buffers, the same pixels as shade.render; the one-pass 8-bit
resolve kernel against the numpy path; stage timings."""
import numpy as np
import pytest

import shade
from shade import Camera, Options, PointLight
from shade.framebuffer import Image, reference_uint8, srgb_steps
from shade.kernels import launch
from shade.kernels.resolve import encode8
from shade.render import OUTPUTS

from conftest import MESHES

SIZE = (96, 72)
FIELDS = ("color", "depth", "mask", "face", "fragments", "coverage", "normal", "opacity")


@pytest.fixture(scope="module")
def translucent(tmp_path_factory):
    """A cube whose first half of faces has MTL d 0.5: an image with an opacity buffer."""
    folder = tmp_path_factory.mktemp("translucent")
    (folder / "t.mtl").write_text("newmtl a\nKd 0.8 0.2 0.2\nd 0.5\nnewmtl b\nKd 0.2 0.8 0.2\n")
    lines = [ln for ln in (MESHES / "cube.obj").read_text().splitlines() if not ln.startswith(("mtllib", "usemtl"))]
    faces = [i for i, ln in enumerate(lines) if ln.startswith("f ")]
    lines.insert(faces[len(faces) // 2], "usemtl b")
    lines.insert(faces[0], "usemtl a")
    (folder / "t.obj").write_text("mtllib t.mtl\n" + "\n".join(lines) + "\n")
    return str(folder / "t.obj")


def frames(translucent):
    """(mesh, keywords) in a sequence that would show any leftover of an earlier frame: a mesh
    filling the frame, then small or empty ones, supersampling up and down, normal maps on and
    off, other backgrounds, a textured and a translucent mesh."""
    far = Camera(eye=(0.0, 0.0, 30.0), target=(0.0, 0.0, 0.0))
    return [
        ("sphere:3", dict(mode="phong", camera=Camera(eye=(0.0, 0.0, 1.4), target=(0.0, 0.0, 0.0)))),  # covers all
        (str(MESHES / "cube.obj"), dict(mode="flat", camera=far)),  # a few pixels: everything else cleared
        (str(MESHES / "torus.obj"), dict(mode="gouraud", ssaa=2, aux=("normals",))),
        ("sphere:2", dict(mode="phong", camera=Camera(eye=(0.0, 0.0, -30.0), target=(0.0, 0.0, -60.0)))),  # empty
        (str(MESHES / "knot.obj"), dict(mode="phong", background=(0.2, 0.4, 0.9), ssaa=3)),
        (str(MESHES / "checker_cube.obj"), dict(mode="gouraud", aux=("normals",), cull="back")),
        (translucent, dict(mode="phong", ssaa=2)),
        (translucent, dict(mode="flat")),
        (str(MESHES / "room.obj"), dict(mode="phong", lights=[PointLight(position=(2, 3, 4))], two_sided=True,
                                        interp="screen")),
        ("sphere:1", dict(mode="flat", ssaa=2, background=(1.0, 1.0, 1.0))),
    ]


def assert_same(got, want):
    for name in FIELDS:
        a, b = getattr(got, name), getattr(want, name)
        assert (a is None) == (b is None), name
        if a is not None:
            assert a.dtype == b.dtype and a.shape == b.shape, name
            assert a.tobytes() == b.tobytes(), name
    assert {k: v for k, v in got.stats.items() if k != "ms"} == {k: v for k, v in want.stats.items() if k != "ms"}
    for gamma in ("linear", "srgb"):
        for transparent in (False, True):
            assert got.to_uint8(gamma=gamma, transparent=transparent).tobytes() == \
                want.to_uint8(gamma=gamma, transparent=transparent).tobytes()


def test_frame_after_frame_the_same_bytes_as_shade_render(translucent):
    r = shade.Renderer(SIZE)
    for mesh, kw in frames(translucent):
        got = r.render(mesh, outputs=OUTPUTS, **kw)
        assert_same(got, shade.render(mesh, size=SIZE, **kw))
        assert r.to_uint8(got).tobytes() == got.to_uint8().tobytes()
    # and once more in the other order, through an Options
    for mesh, kw in reversed(frames(translucent)):
        assert_same(r.render(mesh, Options(size=SIZE, **kw), outputs=OUTPUTS), shade.render(mesh, size=SIZE, **kw))


def test_the_pixels_do_not_depend_on_the_renderers_threads(translucent):
    one, two = shade.Renderer(SIZE, threads=1), shade.Renderer(SIZE, threads=2)
    for mesh, kw in frames(translucent):
        a, b = one.render(mesh, outputs=OUTPUTS, **kw), two.render(mesh, outputs=OUTPUTS, **kw)
        assert_same(a, b)
        assert one.to_uint8(a, "srgb", True).tobytes() == two.to_uint8(b, "srgb", True).tobytes()
        assert a.to_uint8(threads=1, gamma="srgb").tobytes() == a.to_uint8(threads=2, gamma="srgb").tobytes()


def test_frames_reuse_the_same_buffers():
    r = shade.Renderer(SIZE)
    pointers = []
    for mesh, mode in (("sphere:3", "phong"), (str(MESHES / "torus.obj"), "flat"), ("sphere:1", "gouraud")):
        image = r.render(mesh, mode=mode, outputs=OUTPUTS)
        rgb8 = r.to_uint8(image)
        pointers.append([a.ctypes.data for a in (image.color, image.depth, image.mask, image.face, image.fragments,
                                                 rgb8)])
        held = {name: buf.ctypes.data for name, buf in r._store.items()}
        if len(pointers) > 1:
            assert held == before  # nothing new allocated, nothing given up
        before = held
    assert pointers[0] == pointers[1] == pointers[2]
    # supersampled frames: their own buffers, again the same from the second frame on
    a = r.render("sphere:2", ssaa=2, aux=("normals",), outputs=OUTPUTS)
    held = {name: buf.ctypes.data for name, buf in r._store.items()}
    b = r.render(str(MESHES / "knot.obj"), ssaa=2, aux=("normals",), outputs=OUTPUTS)
    assert {name: buf.ctypes.data for name, buf in r._store.items()} == held
    for name in ("color", "depth", "mask", "face", "fragments", "coverage", "normal"):
        assert getattr(a, name).ctypes.data == getattr(b, name).ctypes.data, name


def test_an_image_is_valid_until_the_next_render_and_a_copy_keeps_it():
    r = shade.Renderer(SIZE)
    first = r.render("sphere:3", outputs=("face",))
    kept = first.copy()
    second = r.render(str(MESHES / "cube.obj"), camera=Camera(eye=(0.0, 0.0, 30.0), target=(0.0, 0.0, 0.0)),
                      outputs=("face",))
    assert np.shares_memory(first.color, second.color) and (first.color == second.color).all()  # drawn over
    want = shade.render("sphere:3", size=SIZE)
    for name in ("color", "mask", "face"):
        assert getattr(kept, name).tobytes() == getattr(want, name).tobytes()
        assert not np.shares_memory(getattr(kept, name), getattr(second, name))
    assert kept.depth is None and kept.stats["ms"] is not first.stats["ms"]
    assert (kept.to_uint8() == want.to_uint8()).all()


def test_a_frame_draws_only_the_buffers_it_needs(translucent):
    """Depth, face ids and fragment counts not asked for are not drawn at all (each costs a frame of
    stores), unless the frame needs them itself: its colour, coverage and stats stay shade.render's."""
    r = shade.Renderer(SIZE)
    r.render("sphere:1", outputs=OUTPUTS)  # every buffer allocated
    for mesh, kw in frames(translucent):
        for name in OUTPUTS:
            r._store[name].fill(7)
        got = r.render(mesh, **kw)
        want = shade.render(mesh, size=SIZE, **kw)
        assert got.color.tobytes() == want.color.tobytes() and got.mask.tobytes() == want.mask.tobytes()
        assert got.to_uint8(transparent=True).tobytes() == want.to_uint8(transparent=True).tobytes()
        assert {k: v for k, v in got.stats.items() if k != "ms"} == {k: v for k, v in want.stats.items() if k != "ms"}
        needs_face = mesh == translucent or (kw["mode"] == "flat" and "normals" in kw.get("aux", ()))
        for name in OUTPUTS:
            untouched = (r._store[name] == 7).all()
            assert untouched == (kw.get("ssaa", 1) == 1 and not (name == "face" and needs_face)), (mesh, kw, name)


def test_a_draw_that_loads_needs_the_depth_buffer():
    from shade.raster import draw
    from shade.render import prepare

    f = prepare(shade.load_mesh("sphere:1"), Options(mode="flat", size=SIZE))
    color, mask = np.zeros((SIZE[1], SIZE[0], 3), np.float32), np.zeros((SIZE[1], SIZE[0]), np.bool_)
    with pytest.raises(ValueError, match="a draw that loads the buffers needs the depth buffer"):
        draw(f.mode, f.layout, 1, f.setup, f.mesh.faces, f.face_rgb, f.lighting, f.background, color, None, None, None,
             mask, load=True)


def test_outputs_not_asked_for_are_none():
    r = shade.Renderer(SIZE)
    image = r.render("sphere:2")
    assert image.depth is None and image.face is None and image.fragments is None
    assert image.color is not None and image.mask is not None
    image = r.render("sphere:2", outputs="face", ssaa=2)
    assert image.face is not None and image.depth is None and image.fragments is None and image.coverage is not None
    image = r.render("sphere:2", outputs=("depth", "fragments"))
    assert image.face is None and image.depth is not None and image.fragments is not None
    # what needs face ids or depth says so in one line
    with pytest.raises(shade.ShadeError, match=r"^no depth buffer: this frame was drawn without one "
                                               r"\(Renderer.render\(outputs=\('depth',\)\)\)$"):
        r.render("sphere:2").save_depth("x.npy")
    with pytest.raises(shade.ShadeError, match=r"^no face ids: this frame was drawn without them"):
        r.render("sphere:2").save_aux("x.png", ("faceid",))
    with pytest.raises(shade.ShadeError) as err:
        r.render("sphere:2", outputs=("normals",))
    assert str(err.value) == "unknown output 'normals'; choose from depth, face, fragments"
    # shade.render gives every buffer, as it always has
    image = shade.render("sphere:2", size=SIZE)
    assert all(getattr(image, name) is not None for name in OUTPUTS)


def test_the_size_is_the_renderers():
    r = shade.Renderer((64, 48))
    assert r.render("sphere:1").color.shape == (48, 64, 3)  # no size given: the renderer's
    assert r.render("sphere:1", Options(size=(64, 48), mode="flat")).stats["mode"] == "flat"
    assert r.render("sphere:1", "gouraud").stats["mode"] == "gouraud"
    for call in (lambda: r.render("sphere:1", Options(size=(32, 24))), lambda: r.render("sphere:1", size=(32, 24)),
                 lambda: r.render("sphere:1", Options(), size=(32, 24))):
        with pytest.raises(shade.ShadeError) as err:
            call()
        assert str(err.value) == "this Renderer draws 64x48 frames, the options ask for 32x24; make a shade.Renderer " \
                                 "of that size"
    with pytest.raises(shade.ShadeError) as err:
        r.render("sphere:1", Options())  # an Options' default size is a size it asks for
    assert str(err.value) == "this Renderer draws 64x48 frames, the options ask for 800x600; make a shade.Renderer " \
                             "of that size"
    with pytest.raises(shade.ShadeError, match=r"^size must be two positive whole numbers \(W, H\), got \(0, 5\)$"):
        shade.Renderer((0, 5))
    with pytest.raises(shade.ShadeError, match=r"^threads must be a whole number from 1 to 256, got 0$"):
        shade.Renderer((8, 8), threads=0)


def test_the_renderers_threads_replace_the_options():
    r = shade.Renderer((32, 24), threads=1)
    assert r.render("sphere:1", Options(size=(32, 24), threads=2)).color.tobytes() == \
        shade.render("sphere:1", size=(32, 24), threads=2).color.tobytes()


def test_stage_timings():
    image = shade.render("sphere:2", size=SIZE)  # Phong: its lighting's share of the draw too
    ms = image.stats["ms"]
    assert set(ms) == {"vertex", "setup", "binning", "draw", "lighting", "resolve"}
    assert all(isinstance(v, float) and v >= 0.0 for v in ms.values())
    from shade.kernels import COUNTS_CYCLES
    if COUNTS_CYCLES:
        assert 0.0 < ms["lighting"] < ms["draw"]
    assert set(shade.render("sphere:2", "flat", size=SIZE).stats["ms"]) == {"vertex", "setup", "binning", "draw",
                                                                              "resolve"}
    r = shade.Renderer(SIZE)
    image = r.render("sphere:2", ssaa=2, aux=("normals",))
    assert set(image.stats["ms"]) == {"vertex", "setup", "binning", "draw", "lighting", "normals", "resolve"}
    before = image.stats["ms"]["resolve"]
    r.to_uint8(image)
    assert image.stats["ms"]["resolve"] > before  # the 8-bit resolve counted in


# ------------------------------------------------------------------------------------------------
# the 8-bit resolve kernel against the numpy path (reference_uint8: Image.encoded, then quantize)

def srgb_inverse(C):
    C = np.asarray(C, np.float64)
    return np.where(C <= 0.04045, C / 12.92, ((C + 0.055) / 1.055) ** 2.4)


def hard_values() -> np.ndarray:
    """float32 values where an 8-bit byte is decided: a few units in the last place around every
    rounding boundary of the linear and of the sRGB quantisation, around the sRGB breakpoint
    0.0031308, at 0 and 1 and outside [0, 1] (NaN, inf, denormals, -0), and random ones."""
    k = np.arange(256, dtype=np.float64)
    centres = [(k + 0.5) / 255, srgb_inverse((k + 0.5) / 255), [0.0031308, 0.0, 1.0, 0.5]]
    out = [np.float32([np.nan, -np.inf, np.inf, -1.0, -0.0, 1e-45, 1e-38, 2.0, 1.0000001, 3e38])]
    for c in np.concatenate([np.ravel(c) for c in centres]).astype(np.float32):
        bits = np.float32(c).view(np.int32)
        out.append((bits + np.arange(-8, 9, dtype=np.int32)).view(np.float32))
    out.append(np.random.default_rng(7).random(300_000).astype(np.float32) * 1.1 - 0.05)
    return np.concatenate(out)


def as_image(v, rng, background=(0.0, 0.0, 0.0), coverage=False, opacity=False):
    n = (len(v) + 2) // 3 * 3
    W = 97
    n = (n + 3 * W - 1) // (3 * W) * 3 * W
    color = np.resize(v, n).astype(np.float32).reshape(-1, W, 3)
    H = color.shape[0]
    mask = rng.random((H, W)) < 0.7
    cov = None
    if coverage:
        cov = np.where(mask, rng.integers(1, 5, (H, W)) / 4.0, 0.0).astype(np.float32)  # 1 to 4 of 4 samples
        cov[0, :8] = [1e-7, 0.3, 1.0, 0.0, 0.9999999, 1e-30, 0.5, 0.25]
    op = rng.random((H, W)).astype(np.float32) if opacity else None
    return Image(color, None, mask, None, None, background=background, coverage=cov, opacity=op)


@pytest.mark.parametrize("gamma", ["linear", "srgb"])
def test_to_uint8_equals_the_numpy_path_bit_for_bit(gamma):
    rng = np.random.default_rng(3)
    v = hard_values()
    for kw in (dict(), dict(background=(0.1, 0.5, 0.9)), dict(background=(0.1, 0.5, 0.9), coverage=True),
               dict(coverage=True, opacity=True), dict(background=(1.0, 0.0, 0.3), opacity=True)):
        img = as_image(v, rng, **kw)
        for transparent in (False, True):
            want = reference_uint8(img, gamma, transparent)
            got = img.to_uint8(gamma=gamma, transparent=transparent)
            assert got.shape == want.shape and got.dtype == np.uint8
            assert got.tobytes() == want.tobytes(), (kw, transparent, np.argwhere(got != want)[:5])
            assert img.to_uint8(threads=2, gamma=gamma, transparent=transparent).tobytes() == want.tobytes()


def test_to_uint8_equals_the_numpy_path_on_a_sweep_of_every_float32_in_0_1():
    # every 61st float32 from 0 to 1 (17 million values): the sRGB bytes equal numpy's (a run over
    # all 1,065,353,217 of them found no difference, even without the rows redone near a step)
    bits = np.arange(0, np.float32(1.0).view(np.int32) + 1, 61, dtype=np.int32)
    v = np.resize(bits.view(np.float32), (len(bits) + 6143) // 6144 * 6144).reshape(-1, 2048, 3)
    img = Image(v, None, np.ones(v.shape[:2], bool), None, None)
    assert img.to_uint8(gamma="srgb").tobytes() == reference_uint8(img, "srgb").tobytes()
    assert img.to_uint8().tobytes() == reference_uint8(img).tobytes()


def test_the_srgb_steps_are_where_the_numpy_path_goes_up_a_byte():
    step, first = srgb_steps()
    assert step.shape == (257,) and step[0] == -np.inf and step[256] == np.inf and (np.diff(step) > 0).all()
    img = Image(np.repeat(np.concatenate([step[1:256], np.nextafter(step[1:256], 0.0)]).reshape(-1, 1, 1), 3, 2),
                None, None, None, None)
    # (float64 colour: the numpy path takes the steps as they are)
    got = reference_uint8(img, "srgb")[:, 0, 0].astype(int)
    k = np.arange(1, 256)
    assert (got[:255] == k).all() and (got[255:] == k - 1).all()
    assert (first == np.searchsorted(step[1:256], np.arange(len(first)) / (len(first) - 1), side="right")).all()


def test_rows_near_an_srgb_step_are_redone_by_numpy(monkeypatch):
    # encode8 marks the rows holding an intensity within `near` of an sRGB step; with a margin of 1
    # every row is marked (none in linear), and to_uint8 then gives numpy's bytes for all of them
    import shade.kernels.resolve as resolve

    img = as_image(hard_values(), np.random.default_rng(5), background=(0.2, 0.3, 0.4), coverage=True,
                   opacity=True)
    H, W = img.mask.shape
    step, first = srgb_steps()
    for srgb, transparent in ((True, False), (True, True), (False, False), (False, True)):
        out, redo = np.empty((H, W * (4 if transparent else 3)), np.uint8), np.zeros(H, np.bool_)
        none = np.empty((0, 0), np.float32)
        launch(encode8, 2, img.color.reshape(H, 3 * W), np.empty((0, 0), np.bool_),
               img.coverage if transparent else none, img.opacity if transparent else none,
               np.array(img.background), srgb, step, first, 1.0, out, redo)
        assert redo.all() == srgb and redo.any() == srgb
        assert out.tobytes() == reference_uint8(img, "srgb" if srgb else "linear", transparent).tobytes()
    monkeypatch.setattr(resolve, "NEAR", 1.0)
    for transparent in (False, True):
        assert img.to_uint8(gamma="srgb", transparent=transparent).tobytes() == \
            reference_uint8(img, "srgb", transparent).tobytes()


def test_to_uint8_into_a_given_array():
    img = shade.render("sphere:2", size=(32, 24))
    out = np.full((24, 32, 4), 7, np.uint8)
    assert img.to_uint8(gamma="srgb", transparent=True, out=out) is out
    assert (out == img.to_uint8(gamma="srgb", transparent=True)).all()
    with pytest.raises(ValueError, match=r"out must be a C-contiguous uint8 array of shape \(24, 32, 3\)"):
        img.to_uint8(out=out)
