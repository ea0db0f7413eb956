"""Issue 12, items 7, 8 and 11 (scene and size part): a scene file, a shape spec or a size cannot
cost memory out of proportion, hang or print a traceback; turntables stream their frames."""
import os
import threading
import weakref

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import shade
import shade.loaders
from shade import scene as scene_mod
from shade import shapes
from shade import turntable as tt
from shade.scene import load_scene
from shade_cli.main import cli
from conftest import MESHES

KNOT_FACES = 6400  # meshes/knot.obj


def run(*args):
    return CliRunner().invoke(cli, list(args))


def no_make(monkeypatch):
    """Built-in shapes fail loudly if anything makes one (the limits must come first)."""
    def make(spec):
        raise AssertionError(f"{spec} was made")
    monkeypatch.setattr(shapes, "make", make)


# --- 7. built-in shapes and scene budgets ---------------------------------------------------------------------

def test_shapes_count_their_faces_from_the_spec_and_a_torus_is_bounded(monkeypatch):
    assert [shapes.faces(s) for s in ("sphere:9", "sphere", "torus", "torus:1619,1619", "cube")] == \
        [5_242_880, 1280, 1024, 5_242_322, 12] and shapes.MAX_FACES == 5_242_880
    monkeypatch.setattr(np, "meshgrid", lambda *a, **k: pytest.fail("the torus was made"))
    message = ("built-in shape 'torus:100000,100000' has 20000000000 faces (2 NU NV), over the ceiling of 5242880 "
               "(sphere:9's) for a shape; choose a smaller NU and NV")
    with pytest.raises(shade.ShadeError) as e:
        shade.load_mesh("torus:100000,100000")
    assert str(e.value) == message
    r = run("render", "torus:1620,1620", "--size", "8x6")
    assert r.exit_code == 1 and r.stderr.startswith("Error: built-in shape 'torus:1620,1620' has 5248800 faces")
    assert shapes.scaled("torus:1000,1000", 16) is None  # compare's finer levels stay under the ceiling too


def scene(tmp_path, *meshes, head="", name="s.toml"):
    text = head + "".join(f"[[meshes]]\n{m}\n" for m in meshes)
    (tmp_path / name).write_text(text)
    return tmp_path / name


def test_four_big_spheres_are_refused_before_any_is_made(tmp_path, monkeypatch):
    no_make(monkeypatch)
    path = scene(tmp_path, *['shape = "sphere:9"'] * 4)
    s = load_scene(path)  # parsing makes nothing
    message = (f"scene {path}: its [[meshes]] have 20971520 faces or more, over the budget of 6000000; raise it "
               "(--max-faces, or mesh(max_faces=)) to render it anyway")
    with pytest.raises(shade.ShadeError) as e:
        s.mesh()
    assert str(e.value) == message
    out = tmp_path / "x.png"
    r = run("render", "--scene", str(path), "-o", str(out))
    assert (r.exit_code, r.stderr) == (1, f"Error: {message}\n") and not out.exists()
    # only the command line raises the budget: then the shapes are made (here: the sentinel)
    r = run("render", "--scene", str(path), "-o", str(out), "--max-faces", "21000000")
    assert isinstance(r.exception, AssertionError) and "sphere:9 was made" in str(r.exception)


def test_the_budget_cannot_come_from_the_file_or_a_png(tmp_path, monkeypatch):
    path = scene(tmp_path, 'shape = "cube"', head="max_faces = 100000000\n")
    with pytest.raises(shade.ShadeError, match="unknown key 'max_faces'"):
        load_scene(path)
    import json

    from PIL.PngImagePlugin import PngInfo

    from shade.metadata import METADATA_KEY, read as read_metadata

    small = scene(tmp_path, 'shape = "cube"', name="small.toml")
    assert run("render", "--scene", str(small), "--size", "8x6", "-o", str(tmp_path / "a.png")).exit_code == 0
    meta = read_metadata(tmp_path / "a.png")
    assert "max_faces" not in meta["options"]  # a budget is not a parameter of the picture
    meta["scene"] = str(scene(tmp_path, *['shape = "sphere:9"'] * 4, name="big.toml"))
    meta["options"]["max_faces"] = 10 ** 9  # crafted
    info = PngInfo()
    info.add_text(METADATA_KEY, json.dumps(meta))
    Image.open(tmp_path / "a.png").save(tmp_path / "crafted.png", pnginfo=info)
    no_make(monkeypatch)
    r = run("render", "--from", str(tmp_path / "crafted.png"), "-o", str(tmp_path / "b.png"))
    warning, error = r.stderr.splitlines()
    assert warning == (f"warning: --from {tmp_path / 'crafted.png'}: ignored recorded options that are not render "
                       "parameters: max_faces")
    assert r.exit_code == 1 and error.startswith(f"Error: scene {meta['scene']}: its [[meshes]] have 20971520 "
                                                 "faces or more, over the budget of 6000000;")


def test_a_file_listed_many_times_is_read_once_and_counted_each_time(tmp_path, monkeypatch):
    (tmp_path / "knot.obj").write_bytes((MESHES / "knot.obj").read_bytes())
    for k in range(3):
        (tmp_path / f"copy{k}.obj").write_bytes((MESHES / "knot.obj").read_bytes())
    reads = []
    real = shade.loaders.read
    monkeypatch.setattr(shade.loaders, "read", lambda p, **k: reads.append(p) or real(p, **k))
    moves = [f"translate = [{k}, 0, 0]" for k in range(3)]
    os.symlink(tmp_path / "knot.obj", tmp_path / "link.obj")
    same = load_scene(scene(tmp_path, *[f'file = "{name}"\n{t}' for name, t in zip(("knot.obj", "./knot.obj",
                                                                                      "link.obj"), moves)]))
    with pytest.raises(shade.ShadeError, match=f"have {3 * KNOT_FACES} faces or more, over the budget of "
                                               f"{3 * KNOT_FACES - 1};"):
        same.mesh(max_faces=3 * KNOT_FACES - 1)
    assert reads == [str(tmp_path / "knot.obj")]
    reads.clear()
    m = same.mesh(max_faces=3 * KNOT_FACES)
    assert reads == [str(tmp_path / "knot.obj")] and len(m.faces) == 3 * KNOT_FACES
    # the same as three separate files read three times
    apart = load_scene(scene(tmp_path, *[f'file = "copy{k}.obj"\n{t}' for k, t in enumerate(moves)], name="a.toml"))
    n = apart.mesh()
    for a, b in ((m.vertices, n.vertices), (m.faces, n.faces), (m.vertex_normals, n.vertex_normals)):
        assert np.array_equal(a, b)


def test_the_budget_stops_before_the_next_file_is_read(tmp_path, monkeypatch):
    for name in ("a.obj", "b.obj"):
        (tmp_path / name).write_bytes((MESHES / "knot.obj").read_bytes())
    reads = []
    real = shade.loaders.read
    monkeypatch.setattr(shade.loaders, "read", lambda p, **k: reads.append(p) or real(p, **k))
    s = load_scene(scene(tmp_path, 'file = "a.obj"', 'file = "b.obj"'))
    with pytest.raises(shade.ShadeError, match="over the budget of 100;"):
        s.mesh(max_faces=100)
    assert reads == [str(tmp_path / "a.obj")]


def test_a_scene_lists_a_bounded_number_of_meshes(tmp_path, monkeypatch):
    monkeypatch.setattr(scene_mod, "MAX_MESHES", 3)
    path = scene(tmp_path, *['shape = "cube"'] * 4)
    with pytest.raises(shade.ShadeError) as e:
        load_scene(path)
    assert str(e.value) == f"{path} has 4 [[meshes]], over the 3 a scene may list; merge them into fewer files"


@pytest.mark.parametrize("key, option", [("max_pixels = 10000000000", "--max-pixels"), ("threads = 256", "--threads")])
def test_a_scene_cannot_raise_the_limits_or_choose_the_threads(tmp_path, key, option):
    path = scene(tmp_path, 'shape = "cube"', head=key + "\n")
    name = key.split()[0]
    message = f"{path}: {name} cannot come from a scene file; give {option} on the command line (or {name}= to shade.render)"
    with pytest.raises(shade.ShadeError) as e:
        load_scene(path)
    assert str(e.value) == message
    r = run("render", "--scene", str(path), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.stderr) == (1, f"Error: {message}\n") and not (tmp_path / "x.png").exists()


def test_out_of_memory_anywhere_is_one_line(tmp_path, monkeypatch):
    def load(*a, **k):
        raise MemoryError("Unable to allocate 5.24 GiB for an array with shape (703687441,) and data type float64")
    monkeypatch.setattr(shade, "load_mesh", load)
    r = run("render", "sphere:1", "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1 and r.stderr == (
        "Error: out of memory (Unable to allocate 5.24 GiB for an array with shape (703687441,) and data type "
        "float64): try a smaller --size, fewer --ssaa samples or a smaller mesh\n")
    assert not (tmp_path / "x.png").exists()


# --- 11. deep, huge or special scene files; sizes --------------------------------------------------------------

@pytest.mark.parametrize("value", ["[" * 5000 + "]" * 5000, "{a = " * 5000 + "1" + "}" * 5000])
def test_a_deeply_nested_scene_is_one_line(tmp_path, value):
    path = tmp_path / "deep.toml"
    path.write_text(f"mode = {value}\n[[meshes]]\nshape = 'cube'\n")
    message = f"scene {path}: arrays or tables nested too deeply; see meshes/scene.toml for every key"
    with pytest.raises(shade.ShadeError) as e:
        load_scene(path)
    assert str(e.value) == message
    r = run("render", "--scene", str(path))
    assert (r.exit_code, r.stderr) == (1, f"Error: {message}\n")


def test_a_fifo_or_a_device_as_the_scene_is_refused_without_waiting(tmp_path):
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    got = []
    worker = threading.Thread(target=lambda: got.append(pytest.raises(shade.ShadeError, load_scene, fifo)),
                              daemon=True)
    worker.start()
    worker.join(30)
    assert not worker.is_alive(), "load_scene waits on a FIFO"
    assert str(got[0].value) == f"scene {fifo} is not a regular file (a folder, FIFO or device); give a .toml file"
    r = run("render", "--scene", "/dev/null")
    assert (r.exit_code, r.stderr) == (1, "Error: scene /dev/null is not a regular file (a folder, FIFO or device); "
                                          "give a .toml file\n")


def test_a_huge_scene_file_is_refused_unread(tmp_path):
    path = tmp_path / "big.toml"
    with open(path, "wb") as f:
        f.truncate(scene_mod.MAX_SCENE_BYTES + 1)  # sparse: no disk used
    with pytest.raises(shade.ShadeError) as e:
        load_scene(path)
    assert str(e.value) == (f"scene {path} is larger than 1024 KiB; a scene lists its meshes (file = ...), "
                            "it does not hold them")


@pytest.mark.parametrize("args, message", [
    (["--size", "9223372036854775808x1", "--max-pixels", "4398046511104"],
     "Error: Invalid value for '--size': a side may be at most 2147483647 pixels (what PNG and Pillow can store), "
     "got '9223372036854775808x1'"),
    (["--max-pixels", "99999999999999999999"],
     "Error: Invalid value for '--max-pixels': 99999999999999999999 is not in the range 1<=x<=4398046511104."),
])
def test_sizes_and_caps_past_what_the_kernels_take_are_usage_errors(tmp_path, args, message):
    r = run("render", "sphere:1", "-o", str(tmp_path / "x.png"), *args)
    assert r.exit_code == 2 and r.stderr.startswith(message) and "Traceback" not in r.stderr


def test_the_library_checks_sizes_before_any_work(monkeypatch):
    import sys

    monkeypatch.setattr(sys.modules["shade.render"], "prepare", lambda *a, **k: pytest.fail("prepare ran"))
    with pytest.raises(shade.ShadeError, match=r"^max_pixels must be a whole number from 1 to 4398046511104"):
        shade.render("cube", size=(2 ** 63, 1), max_pixels=2 ** 64)
    with pytest.raises(shade.ShadeError, match=r"^size 2147483648x1: a side may be at most 2147483647 pixels"):
        shade.render("cube", size=(2 ** 31, 1), max_pixels=2 ** 42)
    monkeypatch.setattr(np, "zeros", lambda *a, **k: pytest.fail("an array was allocated"))
    with pytest.raises(shade.ShadeError, match=r"^size 1x1073741824 \(1073741824 pixels\) needs about 25\.0 GiB"):
        next(tt.frames("cube", 2, size=(1, 2 ** 30)))  # before the gap between the modes is allocated


def test_a_scene_size_is_checked_like_the_command_line_one(tmp_path):
    path = scene(tmp_path, 'shape = "cube"', head="size = [3000000000, 1]\n")
    r = run("render", "--scene", str(path), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.stderr) == (1, f"Error: scene {path}: size (--size): a side may be at most 2147483647 "
                                          "pixels (what PNG and Pillow can store), got '3000000000x1'\n")


def test_the_cli_ceiling_is_the_librarys():
    from shade.options import HARD_MAX_PIXELS, MAX_SIDE
    from shade_cli import params
    from shade_cli.options import surface_options

    assert params.MAX_SIDE == MAX_SIDE
    assert [p for p in cli.commands["render"].params if p.name == "max_faces"][0].default == scene_mod.MAX_FACES
    cmd = surface_options(lambda **k: None)
    cap = [p for p in cmd.__click_params__ if p.name == "max_pixels"][0]
    assert cap.type.max == HARD_MAX_PIXELS


# --- 8. turntables stream -------------------------------------------------------------------------------------

class Counted:
    """Frames made one at a time, counting how many are alive at once (by weak references)."""

    def __init__(self, frames):
        self.frames, self.alive, self.most = frames, 0, 0

    def _gone(self):
        self.alive -= 1

    def __iter__(self):
        for f in self.frames:
            frame = f.copy()
            self.alive += 1
            self.most = max(self.most, self.alive)
            weakref.finalize(frame, self._gone)
            yield frame
            del frame


@pytest.fixture(scope="module")
def rendered():
    """Six 40x30 frames of a knot turning, the third repeated (an unchanged frame)."""
    got = list(tt.frames(str(MESHES / "knot.obj"), 5, ("phong",), (40, 30)))
    return got[:3] + [got[2]] + got[3:]


def test_a_gif_holds_every_frame_with_its_delay_and_loops(tmp_path, rendered):
    out = tmp_path / "t.gif"
    frames = Counted(rendered * 8)  # 48 frames
    assert tt.save(out, iter(frames), fps=24) == str(out)
    assert frames.most <= 2  # streamed: never more than the frame written and the next
    with Image.open(out) as im:
        assert im.n_frames == 48 and im.info["loop"] == 0
        for k in range(48):
            im.seek(k)
            assert im.info["duration"] == 40  # 1/24 s to the nearest hundredth
            got = np.asarray(im.convert("RGB"))
            want = rendered[k % 6]
            assert np.array_equal(got, np.asarray(tt.palettised(want).convert("RGB")))  # the same quantisation
            assert np.abs(got.astype(int) - want).max() <= 16  # and close to the rendered frame
    assert os.listdir(tmp_path) == ["t.gif"]


def test_a_failure_mid_stream_leaves_the_old_file_and_no_temporary(tmp_path, rendered):
    out = tmp_path / "t.gif"
    out.write_bytes(b"old")

    def frames():
        yield from rendered[:3]
        raise shade.ShadeError("frame 4 failed")
    with pytest.raises(shade.ShadeError, match="frame 4 failed"):
        tt.save(out, frames())
    assert out.read_bytes() == b"old" and os.listdir(tmp_path) == ["t.gif"]


def test_an_mp4_streams_too(tmp_path, rendered):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v3 as iio

    out = tmp_path / "t.mp4"
    frames = Counted([f[:29, :39] for f in rendered] * 4)  # odd sizes: padded per frame
    tt.save(out, iter(frames), fps=24)
    assert frames.most <= 2
    assert iio.imread(out).shape == (24, 30, 40, 3)


def test_a_scene_keeps_what_the_loader_noticed_in_its_files(tmp_path):
    (tmp_path / "a.obj").write_text("mtllib nothere.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path = scene(tmp_path, 'file = "a.obj"', 'file = "a.obj"')  # read once, noted once
    r = run("render", "--scene", str(path), "--size", "8x6", "-o", str(tmp_path / "o.png"), "-v")
    assert r.exit_code == 0
    assert r.stderr.splitlines()[0] == (f"note: {path}: a.obj: unable to load materials from: nothere.mtl "
                                        "(rendered without it)")
