"""Issue 12, security review: what an untrusted PNG record, scene file, batch --name or camera
value can still do to the CLI. Every problem is one `Error:` line (exit 1), never a traceback or a
numpy warning, and the limits (lights, faces) are checked before the cost is paid."""
import json
import shutil
import warnings

import numpy as np
import pytest
from PIL import Image, PngImagePlugin

import shade
from shade import batch as b
from shade import shapes
from shade.camera import Camera, resolve
from shade.errors import ShadeError
from shade.lighting import MAX_LIGHTS, DirectionalLight, pack_lights
from shade.options import Options
from shade_cli.app import Terminated

from conftest import MESHES, run

KNOT_FACES = 6400  # meshes/knot.obj
BOX = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])


def crafted(path, options, mesh="sphere:1"):
    """A PNG whose 'shade' record renders `mesh` with `options` (over a tiny flat render), of the
    size its record names, as shade writes them."""
    meta = dict(shade=shade.__version__, command="render", mesh=mesh, mesh_path=mesh, scene=None,
                options=dict({"mode": "flat", "size": [8, 6]}, **options))
    info = PngImagePlugin.PngInfo()
    info.add_text("shade", json.dumps(meta))
    W, H = meta["options"]["size"]
    Image.fromarray(np.zeros((H, W, 3), np.uint8)).save(path, "PNG", pnginfo=info)
    return path


def scene_file(tmp_path, head="", tail=""):
    path = tmp_path / "s.toml"
    path.write_text(f'{head}\n[[meshes]]\nshape = "cube"\n{tail}')
    return path


def nothing_loaded(monkeypatch):
    """Loading or rendering a mesh fails the test: a limit must be checked first."""
    monkeypatch.setattr(shade, "load_mesh", lambda *a, **k: pytest.fail("a mesh was loaded"))
    monkeypatch.setattr(shade, "render", lambda *a, **k: pytest.fail("a mesh was rendered"))
    monkeypatch.setattr(shapes, "make", lambda spec: pytest.fail(f"{spec} was made"))


# --- 1. any other exception: one line, SHADE_TRACEBACK=1 shows it ----------------------------------------------

def test_a_bug_is_one_internal_error_line_and_shade_traceback_shows_it(monkeypatch, tmp_path):
    def bug(*a, **k):
        raise RuntimeError("boom\n\x1b[31mred")
    monkeypatch.setattr(shade, "load_mesh", bug)
    monkeypatch.delenv("SHADE_TRACEBACK")
    out = tmp_path / "x.png"
    r = run("render", "cube", "-o", out)
    assert (r.exit_code, r.stdout, r.stderr) == (1, "", (
        "Error: internal error: RuntimeError: boom (a bug in shade: please report it with the command and the "
        "file; SHADE_TRACEBACK=1 shows the traceback)\n")) and not out.exists()
    monkeypatch.setattr(shade, "load_mesh", lambda *a, **k: (_ for _ in ()).throw(KeyError("\x1b[2Jk")))
    r = run("render", "cube", "-o", out)
    assert r.stderr == ("Error: internal error: KeyError: '\\x1b[2Jk' (a bug in shade: please report it with the "
                        "command and the file; SHADE_TRACEBACK=1 shows the traceback)\n")
    monkeypatch.setenv("SHADE_TRACEBACK", "1")
    monkeypatch.setattr(shade, "load_mesh", bug)
    r = run("render", "cube", "-o", out)
    assert isinstance(r.exception, RuntimeError) and r.stderr == ""


@pytest.mark.parametrize("raised, code, line", [
    (KeyboardInterrupt(), 130, "\nError: interrupted\n"),  # click ends the line first
    (Terminated(), 143, "Error: terminated\n"),
    (SystemExit(3), 3, ""),
    (MemoryError(), 1, "Error: out of memory: try a smaller --size, fewer --ssaa samples or a smaller mesh\n"),
    (ShadeError("bad mesh"), 1, "Error: bad mesh\n"),
])
def test_the_last_resort_leaves_the_other_exits_alone(monkeypatch, raised, code, line):
    monkeypatch.delenv("SHADE_TRACEBACK")
    monkeypatch.setattr(shade, "load_mesh", lambda *a, **k: (_ for _ in ()).throw(raised))
    r = run("render", "cube")
    assert (r.exit_code, r.stderr) == (code, line)
    r = run("render", "cube", "--ssaa", "9")  # click's own usage errors stay exit 2
    assert r.exit_code == 2 and r.stderr.startswith("Error: Invalid value for '--ssaa'")


# --- 2. batch --name: the bare fields only ---------------------------------------------------------------------

@pytest.mark.parametrize("field", ["{stem.x}", "{mode.__class__}", "{stem:>20}", "{stem!r}", "{stem[0]}", "{0}", "{}",
                                   "{size}"])
def test_batch_names_take_only_bare_fields(field):
    with pytest.raises(ShadeError) as e:
        b.output_name(field + ".png", "a/cube.obj", "flat")
    assert str(e.value) == (f"bad --name '{field}.png': {field} is not allowed; use only {{stem}}, {{mode}} and "
                            "{parent}, as they are (no attributes, indexes, format specs or conversions)")
    assert b.output_name("{{{parent}}}_{stem}-{mode}.png", "a/cube.obj", "flat") == "{a}_cube-flat.png"


def test_batch_refuses_a_field_with_an_attribute_before_any_work(tmp_path):
    out = tmp_path / "o"
    r = run("batch", MESHES / "cube.obj", "-o", out, "--workers", "0", "--name", "{stem.x}.png")
    assert (r.exit_code, r.stderr) == (1, "Error: bad --name '{stem.x}.png': {stem.x} is not allowed; use only "
                                          "{stem}, {mode} and {parent}, as they are (no attributes, indexes, format "
                                          "specs or conversions)\n")
    assert not list(out.glob("*.png")) and not (out / "manifest.jsonl").exists()


def test_a_duplicate_name_suggests_only_fields_that_separate(tmp_path):
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        shutil.copy(MESHES / "cube.obj", tmp_path / folder / "cube.obj")
    shutil.copy(MESHES / "knot.obj", tmp_path / "b" / "knot.obj")
    a, c, k = tmp_path / "a" / "cube.obj", tmp_path / "b" / "cube.obj", tmp_path / "b" / "knot.obj"
    out = tmp_path / "out"
    cases = [  # (template, meshes, modes, what the error suggests)
        ("{stem}_{mode}.png", [a, c], ["flat"], "add {parent} to it"),  # {mode} is there, and the same for both
        ("x_{mode}.png", [a, c], ["flat"], "add {parent} to it"),  # the stems are the same: {stem} would not help
        ("x.png", [a, k], ["flat"], "add {stem} or {parent} to it"),
        ("{parent}_x.png", [c, k], ["flat"], "add {stem} to it"),
        ("{stem}.png", [a, c], ["flat", "phong"], "add {mode} to it"),  # a's two images meet first
    ]
    for template, meshes, modes, advice in cases:
        with pytest.raises(ShadeError) as e:
            b.plan([str(m) for m in meshes], str(out), modes, template, Options())
        assert str(e.value).endswith("; " + advice), (template, str(e.value))
    with pytest.raises(ShadeError) as e:
        b.plan([str(a)], str(out), ["flat", "phong"], "{parent}/{stem}.png", Options())
    assert str(e.value) == (f"--name '{{parent}}/{{stem}}.png' gives {out}/a/cube.png for {a} in both flat and "
                            "phong; add {mode} to it")
    (tmp_path / "c" / "a").mkdir(parents=True)
    shutil.copy(MESHES / "cube.obj", tmp_path / "c" / "a" / "cube.obj")
    with pytest.raises(ShadeError) as e:  # same stem, same folder name, same mode: no field separates them
        b.plan([str(a), str(tmp_path / "c" / "a" / "cube.obj")], str(out), ["flat"], "{parent}_{stem}_{mode}.png", Options())
    assert str(e.value).endswith("; rename one of the meshes or render them to different OUTDIRs")


# --- 3. at most MAX_LIGHTS lights, checked before anything is loaded --------------------------------------------

def test_the_kernels_take_at_most_max_lights():
    assert MAX_LIGHTS == 64 and pack_lights([DirectionalLight()] * MAX_LIGHTS).shape[0] == MAX_LIGHTS
    line = f"{MAX_LIGHTS + 1} lights, over the {MAX_LIGHTS} a picture may have (each one costs a pass over every " \
           "pixel); merge or drop some"
    with pytest.raises(ShadeError, match=f"^{line.replace('(', '.').replace(')', '.')}$"):
        pack_lights([DirectionalLight()] * (MAX_LIGHTS + 1))
    with pytest.raises(ShadeError, match="^65 lights, over the 64"):
        shade.render("cube", size=(4, 4), lights=[DirectionalLight()] * 65)


def test_a_png_record_with_too_many_lights_is_refused_before_any_is_read(monkeypatch, tmp_path):
    png = crafted(tmp_path / "l.png", {"lights": [["dir", [0, 0, -1], [1, 1, 1]]] * 64 + [["bogus"]]})
    nothing_loaded(monkeypatch)
    out = tmp_path / "o.png"
    tail = "recorded --light: 65 lights, over the 64 a picture may have (each one costs a pass over every pixel); " \
           "merge or drop some\n"
    r = run("render", "--from", png, "-o", out)
    assert (r.exit_code, r.stderr) == (1, f"Error: --from {png}: {tail}") and not out.exists()
    r = run("info", png)
    assert (r.exit_code, r.stdout, r.stderr) == (1, "", f"Error: {png}: {tail}")


def test_a_scene_with_too_many_lights_is_refused_before_any_is_read(monkeypatch, tmp_path):
    lights = '[[lights]]\nkind = "bogus"\n' + '[[lights]]\nkind = "dir"\ndirection = [0, 0, -1]\n' * 64
    path = scene_file(tmp_path, tail=lights)
    nothing_loaded(monkeypatch)
    r = run("render", "--scene", path, "-o", tmp_path / "o.png")
    assert (r.exit_code, r.stderr) == (1, f"Error: {path} [[lights]]: 65 lights, over the 64 a picture may have "
                                          "(each one costs a pass over every pixel); merge or drop some\n")


def test_too_many_light_options_are_refused_before_the_mesh_is_loaded(monkeypatch, tmp_path):
    nothing_loaded(monkeypatch)
    r = run("render", "cube", *["--light", "dir:0,0,-1"] * 65, "-o", tmp_path / "o.png")
    assert (r.exit_code, r.stderr) == (1, "Error: --light: 65 lights, over the 64 a picture may have (each one costs "
                                          "a pass over every pixel); merge or drop some\n")


# --- 4. cameras float64 cannot hold: the cause, no numpy warning -----------------------------------------------

@pytest.mark.parametrize("camera, scale, message", [
    (Camera(eye=(1e200, 0, 0), target=(0, 0, 0)), 1,
     "eye 1e+200,0,0 is too far from the target 0,0,0 for float64 (over 1e+150); bring the eye closer"),
    (Camera(eye=(1e308,) * 3), 1,
     "eye 1e+308,1e+308,1e+308 is too far from the target 0,0,0 for float64 (over 1e+150); bring the eye closer"),
    (Camera(fov=1e-300), 1, "fov 1e-300 is too small to compute with in float64; give at least 1e-100 degrees"),
    (Camera(fov=1e-90), 1e60,  # the auto-framing distance, 1.1 r / sin(fov/2)
     "framing the mesh (radius 1.73205e+60) at fov 1e-90 puts the eye 2.18326e+152 away, too far for float64 "
     "(over 1e+150); give a larger fov or an eye"),
])
def test_cameras_beyond_float64_name_their_cause_without_warnings(camera, scale, message):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy RuntimeWarning fails the test
        with pytest.raises(ShadeError) as e:
            resolve(camera, BOX * scale, 40, 30)
    assert str(e.value) == message


@pytest.mark.parametrize("up, like", [((1e300, 1e300, 1e300), (1, 1, 1)), ((1e-300, 0, 0), (1, 0, 0)),
                                      ((0, 1e-200, 0), (0, 1, 0))])
def test_tiny_and_huge_up_vectors_work_like_their_direction(up, like):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        view = resolve(Camera(up=up, azimuth=10, elevation=70), BOX, 40, 30)
        tiny_eye = resolve(Camera(eye=(0, 0, 1e-200), target=(0, 0, 0), near=1e-201, far=1e-199), BOX, 40, 30)
    same = resolve(Camera(up=like, azimuth=10, elevation=70), BOX, 40, 30)
    assert np.allclose(view.view, same.view, rtol=0, atol=1e-12) and np.array_equal(view.projection, same.projection)
    assert np.isfinite(tiny_eye.view).all()  # 1e-200 from the target is not "the same point"


def test_cli_cameras_beyond_float64_are_one_line(tmp_path):
    out = tmp_path / "o.png"
    png = crafted(tmp_path / "e.png", {"eye": [1e308, 1e308, 1e308]})
    for args, line in [
        (["render", "--from", png, "-o", out], "eye 1e+308,1e+308,1e+308 is too far from the target 0,0,0 for "
                                               "float64 (over 1e+150); bring the eye closer"),
        (["render", "cube", "--eye", "1e200,0,0", "-o", out], "eye 1e+200,0,0 is too far from the target 0,0,0 for "
                                                              "float64 (over 1e+150); bring the eye closer"),
        (["render", "cube", "--fov", "1e-300", "-o", out], "fov 1e-300 is too small to compute with in float64; "
                                                           "give at least 1e-100 degrees"),
    ]:
        r = run(*args)
        assert (r.exit_code, r.stderr) == (1, f"Error: {line}\n") and not out.exists()
    for up in ("1e300,1e300,1e300", "1e-300,0,0"):
        r = run("render", "cube", "--up", up, "--size", "16x12", "-o", out)
        assert (r.exit_code, r.stderr) == (0, "") and out.exists()


# --- 5. --max-faces holds for every mesh ---------------------------------------------------------------------

def test_max_faces_refuses_a_shape_before_it_is_made(monkeypatch, tmp_path):
    monkeypatch.setattr(shade, "render", lambda *a, **k: pytest.fail("a mesh was rendered"))
    monkeypatch.setattr(shapes, "make", lambda spec: pytest.fail(f"{spec} was made"))
    out = tmp_path / "o.png"
    r = run("render", "sphere:9", "--size", "4x4", "--max-faces", "1000", "-o", out)
    assert (r.exit_code, r.stderr) == (1, "Error: sphere:9 has 5242880 faces, over the budget of 1000; raise it "
                                          "(--max-faces 5242880, or max_faces= in Python) to render it anyway\n")
    assert not out.exists()
    png = crafted(tmp_path / "s.png", {"size": [4, 4]}, mesh="sphere:9")  # a record's mesh is no different
    r = run("render", "--from", png, "--max-faces", "1000", "-o", out)
    assert r.exit_code == 1 and r.stderr.startswith("Error: sphere:9 has 5242880 faces, over the budget of 1000")


def test_max_faces_refuses_a_file_before_it_is_rendered(monkeypatch, tmp_path):
    monkeypatch.setattr(shade, "render", lambda *a, **k: pytest.fail("a mesh was rendered"))
    out = tmp_path / "o.png"
    knot = MESHES / "knot.obj"
    r = run("render", knot, "--max-faces", "10", "-o", out)
    assert (r.exit_code, r.stderr) == (1, f"Error: {knot} has {KNOT_FACES} faces, over the budget of 10; raise it "
                                          f"(--max-faces {KNOT_FACES}, or max_faces= in Python) to render it anyway\n")
    assert not out.exists()
    monkeypatch.undo()
    r = run("render", knot, "--max-faces", KNOT_FACES, "--size", "16x12", "-o", out)
    assert r.exit_code == 0 and out.exists()


def test_max_faces_help_names_every_mesh():
    r = run("render", "--help")
    assert "Refuse a mesh or a --scene with more faces" in " ".join(r.stdout.split())


# --- 6. a scene's bad option values: the scene and its key, exit 1 ------------------------------------------

@pytest.mark.parametrize("head, line", [
    ("ssaa = 100", "ssaa (--ssaa): 100 is not in the range 1<=x<=8."),
    ("size = [0, 5]", "size (--size): width and height must be positive, got '0x5'"),
    ('gamma = "x"', "gamma (--gamma): 'x' is not one of 'linear', 'srgb'."),
    ("[camera]\nfov = nan", "[camera] fov (--fov): 'nan' is not a finite number"),
    ('overlay = "edges"', "overlay (--overlay): 'edges' is not a list"),
])
def test_a_scene_value_is_reported_as_the_scene_s(monkeypatch, tmp_path, head, line):
    path = scene_file(tmp_path, head)
    nothing_loaded(monkeypatch)
    out = tmp_path / "o.png"
    r = run("render", "--scene", path, "-o", out)
    assert (r.exit_code, r.stderr) == (1, f"Error: scene {path}: {line}\n") and not out.exists()


def test_a_scene_s_good_values_still_render(tmp_path):
    path = scene_file(tmp_path, 'mode = "flat"\nsize = [16, 12]\noverlay = ["edges"]\nbit_depth = 16\n'
                                "[camera]\nfov = 40\n", '[[lights]]\nkind = "point"\nposition = [3, 3, 3]\n')
    out = tmp_path / "o.png"
    r = run("render", "--scene", path, "-o", out)
    assert r.exit_code == 0, r.stderr
    with Image.open(out) as im:
        assert im.size == (16, 12)
    assert out.read_bytes()[24] == 16  # the IHDR bit depth: the scene's bit_depth = 16


def test_a_gltf_placing_one_mesh_many_times_is_counted_before_any_copy(monkeypatch, tmp_path):
    import trimesh

    import shade.loaders as sl

    scene = trimesh.Scene()
    cube = trimesh.creation.box()
    for k in range(100):  # one stored cube (12 faces), placed by 100 nodes: 1200 faces drawn
        scene.add_geometry(cube, geom_name="cube", node_name=f"n{k}",
                           transform=trimesh.transformations.translation_matrix((2.0 * k, 0, 0)))
    glb = tmp_path / "many.glb"
    glb.write_bytes(scene.export(file_type="glb"))
    monkeypatch.setattr(sl, "parts_of", lambda loaded: pytest.fail("the parts were copied"))
    with pytest.raises(shade.ShadeError, match=r"many.glb has 1200 faces, over the budget of 1000;"):
        shade.load_mesh(glb, max_faces=1000)  # the library's default (6 million) holds for every command
    out = tmp_path / "o.png"
    r = run("render", glb, "--max-faces", "1000", "-o", out)
    assert r.exit_code == 1 and r.stderr.startswith(f"Error: {glb} has 1200 faces, over the budget of 1000;")
