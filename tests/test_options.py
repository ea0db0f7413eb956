"""shade.options.Options: every render option in one frozen, checked object; its record (what a PNG
carries, what batch's resume key hashes); the command line, a scene file and the Python API all
making the same Options for the same settings."""
import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import shade
from shade.options import (MACHINE_KEYS, OUTPUT_KEYS, RECORDED, Options, light_from_record, light_record)
from shade.metadata import read as read_metadata
from shade.scene import load_scene

from conftest import MESHES, run

RICH = dict(mode="gouraud", size=(40, 30), ssaa=2, camera=shade.Camera(eye=(0.0, 1.0, 4.0), target=(0.0, 0.0, 0.0),
                                                                      fov=40.0, near=1.0, far=9.0),
            lights=(shade.PointLight((2.0, 2.0, 2.0), (1.0, 0.5, 0.5), atten=(1.0, 0.5, 0.0)),
                    shade.DirectionalLight((0.0, -1.0, 0.0), (0.3, 0.3, 0.3)),
                    shade.SpotLight((0.0, 0.0, 3.0), (0.0, 0.0, -1.0), 25.0, 2.0, atten=(1.0, 0.5, 0.0)),
                    shade.Headlight((0.25, 0.25, 0.25))),
            material=shade.Material(ks=(0.3, 0.3, 0.3), ns=8.0), ambient=(0.1, 0.1, 0.1), interp="screen",
            normals="area", specular="blinn", viewer="infinite", two_sided=True, cull="back",
            background=(0.0, 0.0, 0.2), crease=30.0, flat_at="vertex")


def test_the_defaults_are_renders():
    o = Options()
    assert (o.mode, o.flat_at, o.size, o.camera, o.lights, o.material, o.ambient, o.interp, o.normals, o.specular,
            o.viewer, o.two_sided, o.cull, o.background, o.threads, o.max_pixels, o.ssaa, o.aux, o.crease) == (
        "phong", "centroid", (800, 600), shade.Camera(), None, shade.Material(), (0.2, 0.2, 0.2), "perspective", None,
        "phong", "local", False, "none", (0.0, 0.0, 0.0), None, 64_000_000, 1, (), None)
    assert Options(aux="normals").aux == ("normals",) and Options(ambient=0.5).ambient == (0.5, 0.5, 0.5)
    assert Options(lights=[shade.Headlight()]).lights == (shade.Headlight(),)  # a tuple: frozen all the way


def test_options_are_frozen_and_replace_checks_again():
    o = Options()
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.mode = "flat"
    with pytest.raises(shade.ShadeError, match="unknown mode 'toon'"):
        dataclasses.replace(o, mode="toon")
    assert Options.of(o, mode="flat") == Options(mode="flat") and Options.of(o) is o
    assert {Options(**RICH): "a"}[Options(**dict(RICH, lights=list(RICH["lights"])))] == "a"  # hashable, a key
    with pytest.raises(TypeError, match="unknown render option 'colour'"):
        Options.of(None, colour=1)
    with pytest.raises(TypeError, match="unknown render option 'colour'"):
        shade.render("cube", colour=1)


@pytest.mark.parametrize("field, value, message", [
    ("mode", "toon", "unknown mode 'toon'; choose one of flat, gouraud, phong"),
    ("flat_at", "corner", "unknown flat lighting point 'corner'; choose one of centroid, vertex"),
    ("interp", "cubic", "unknown interpolation 'cubic'; choose one of perspective, screen"),
    ("specular", "cook", "unknown specular model 'cook'; choose one of phong, blinn"),
    ("viewer", "far", "unknown viewer 'far'; choose one of local, infinite"),
    ("cull", "side", "unknown cull mode 'side'; choose one of none, back, front"),
    ("normals", "x", "unknown normals method 'x'; choose one of mean, area, angle, file"),
    ("aux", ("depth",), "unknown auxiliary buffer 'depth'; choose one of normals"),
    ("ssaa", 9, "ssaa must be a whole number from 1 to 8 (samples per pixel side), got 9"),
    ("size", (0, 5), "size must be two positive whole numbers (W, H), got (0, 5)"),
    ("size", (2 ** 31, 1), "size 2147483648x1: a side may be at most 2147483647 pixels"),
    ("max_pixels", 2 ** 43, "max_pixels must be a whole number from 1 to 4398046511104"),
    ("threads", 0, "threads must be a whole number from 1 to 256, got 0"),
    ("background", (2, 0, 0), "background must lie in [0, 1], got (2.0, 0.0, 0.0)"),
    ("ambient", (1, 2), "ambient Ia must be one number or three numbers r,g,b, got (1, 2)"),
    ("camera", "above", "camera must be a shade.Camera, got 'above'"),
    ("lights", [shade.Headlight()] * 65, "65 lights, over the 64 a picture may have"),
])
def test_each_bad_field_is_one_line_naming_it(field, value, message):
    with pytest.raises(shade.ShadeError) as e:
        Options(**{field: value})
    assert str(e.value).startswith(message)
    with pytest.raises(shade.ShadeError) as e:  # the same from shade.render, before any mesh is loaded
        shade.render("no-such-file.obj", **{field: value})
    assert str(e.value).startswith(message)


def test_the_cap_counts_every_sample():
    Options(size=(100, 100), max_pixels=10_000)
    with pytest.raises(shade.ShadeError, match=r"size 200x200 \(40000 pixels\) needs about"):
        Options(size=(100, 100), max_pixels=10_000, ssaa=2)


def test_the_record_reads_back_as_the_same_options():
    o = Options(**RICH)
    r = o.record()
    assert tuple(r) == RECORDED and not set(r) & set(MACHINE_KEYS + OUTPUT_KEYS + ("aux",))
    text = json.dumps(r)  # JSON as a PNG stores it
    assert Options.from_record(json.loads(text)) == o
    assert r["lights"] == [["point", [2.0, 2.0, 2.0], [1.0, 0.5, 0.5]], ["dir", [0.0, -1.0, 0.0], [0.3, 0.3, 0.3]],
                           ["spot", [0.0, 0.0, 3.0], [1.0, 1.0, 1.0], [0.0, 0.0, -1.0], 25.0, 2.0],
                           ["headlight", None, [0.25, 0.25, 0.25]]]
    assert r["atten"] == [1.0, 0.5, 0.0] and r["ks"] == [0.3, 0.3, 0.3] and r["kd"] is None and r["eye"] == [0, 1, 4]
    for light in RICH["lights"]:
        assert light_from_record(json.loads(json.dumps(light_record(light)))) == dataclasses.replace(
            light, **({"atten": (1.0, 0.0, 0.0)} if hasattr(light, "atten") else {}))  # atten is the record's
    # threads and max_pixels never come from a record; the output's settings are not render options
    got = Options.from_record(dict(r, threads=256, max_pixels=10 ** 10, bit_depth="16", overlay=["edges"]))
    assert got == o and got.threads is None and got.max_pixels == 64_000_000
    assert Options.from_record(r, threads=2).threads == 2  # the caller's, given apart


def test_records_written_before_options_existed_still_read():
    old = dict(mode="flat", size=[20, 10], eye=None, fov=35.0, lights=[["point", [1, 2, 3], [1, 0.5, 0.5]]],
               atten=[1, 0, 0], ka=None, ns=None, threads=4, max_pixels=1000, bit_depth="8")
    o = Options.from_record(old)
    assert o.lights == (shade.PointLight((1.0, 2.0, 3.0), (1.0, 0.5, 0.5)),) and o.threads is None
    with pytest.raises(shade.ShadeError, match="unknown recorded option 'zoom'"):
        Options.from_record(dict(zoom=2))
    with pytest.raises(shade.ShadeError, match="is not a light as shade records one"):
        Options.from_record(dict(lights=[["point", [1, 2, 3]]]))


def test_what_the_flags_cannot_say_is_not_recorded():
    for o in (Options(lights=()), Options(material=shade.Material(d=0.5)),
              Options(camera=shade.Camera(ortho=True, ortho_height=2.0)),
              Options(lights=[shade.PointLight(atten=(1, 0, 0)), shade.PointLight(atten=(1, 1, 0))])):
        with pytest.raises(shade.ShadeError, match="cannot be recorded"):
            o.record()


def test_equal_options_have_one_key_in_every_process_and_other_options_another():
    a, b = Options(**RICH), Options(**{**RICH, "camera": shade.Camera(eye=[0, 1, 4], target=[0, 0, 0], fov=40,
                                                                        near=1, far=9)})
    assert a == b and a.key(["flat"]) == b.key(["flat"])  # ints and lists or floats and tuples: one key
    assert a.key(["flat"]) == Options(**RICH, threads=3, max_pixels=10_000_000).key(["flat"])  # not pixels
    assert len({a.key(["flat"]), a.key(["phong"]), a.key(["flat", "phong"]), Options().key(["flat"]),
                dataclasses.replace(a, cull="front").key(["flat"]),
                dataclasses.replace(a, ambient=0.11).key(["flat"])}) == 6
    code = ("import shade; from shade.options import Options; from test_options import RICH; "
            "print(Options(**RICH).key(['flat']))")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(__file__))
    keys = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True,
                           env=dict(env, PYTHONHASHSEED=seed)).stdout.strip() for seed in ("1", "2")}
    assert keys == {a.key(["flat"])}


def test_the_keyword_api_and_an_options_object_render_the_same_pixels():
    kw = dict(RICH, size=(24, 18), ssaa=1)
    a = shade.render("sphere:1", **kw)
    b = shade.render("sphere:1", Options(**kw))
    c = shade.render("sphere:1", Options(**dict(kw, mode="flat")), mode="gouraud")  # the keyword wins
    assert np.array_equal(a.color, b.color) and np.array_equal(a.color, c.color)


def test_the_command_line_and_the_python_api_make_the_same_options(tmp_path, monkeypatch):
    seen = []
    real = shade.render
    monkeypatch.setattr(shade, "render", lambda *a, **k: seen.append(Options.of(*a[1:], **k)) or real(*a, **k))
    out = tmp_path / "a.png"
    r = run("render", "sphere:1", "--mode", "gouraud", "--flat-at", "vertex", "--size", "40x30", "--ssaa", "2",
            "--eye", "0,1,4", "--target", "0,0,0", "--fov", "40", "--near", "1", "--far", "9", "--light", "point:2,2,2:1,0.5,0.5",
            "--light", "dir:0,-1,0:0.3", "--light", "spot:0,0,3:0,0,-1:25:2", "--light", "headlight:0.25",
            "--atten", "1,0.5,0", "--ks", "0.3", "--ns", "8", "--ambient", "0.1", "--interp", "screen",
            "--normals", "area", "--specular", "blinn", "--viewer", "infinite", "--two-sided", "--cull", "back",
            "--background", "0,0,0.2", "--crease", "30", "--bit-depth", "16", "-o", out)
    assert r.exit_code == 0, r.output
    want = Options(**RICH)
    assert seen[-1] == dataclasses.replace(want, normals=None)  # the mesh is loaded with them: render keeps its own
    meta = read_metadata(out)["options"]
    assert meta == dict(want.record(), transparent=False, bit_depth="16", gamma="linear", overlay=[],
                        png_compression=1)  # the record, then how the file is written
    assert Options.from_record(meta) == want


def test_a_scene_file_and_the_command_line_make_the_same_options(tmp_path, monkeypatch):
    (tmp_path / "s.toml").write_text(
        'mode = "flat"\nsize = [40, 30]\nambient = 0.1\natten = [1, 0.5, 0]\n'
        "[camera]\neye = [0, 1, 4]\nfov = 40\n[material]\nks = 0.3\n"
        '[[lights]]\nkind = "point"\nposition = [2, 2, 2]\nIl = [1, 0.5, 0.5]\n'
        '[[lights]]\nkind = "headlight"\n[[meshes]]\nshape = "sphere:1"\n')
    s = load_scene(tmp_path / "s.toml")
    o = s.render_options()
    assert o == Options(mode="flat", size=(40, 30), ambient=0.1, camera=shade.Camera(eye=(0.0, 1.0, 4.0), fov=40.0),
                        lights=[shade.PointLight((2.0, 2.0, 2.0), (1.0, 0.5, 0.5), (1.0, 0.5, 0.0)), shade.Headlight()])
    assert Options(**s.render_kwargs()) == o and shade.Options is Options  # the README's shade.render(mesh, **kw)
    # [material] lies under each mesh's own, so it is the scene's meshes' (Scene.mesh), not an option
    assert s.meshes[0]["material"] == shade.Material(ks=(0.3, 0.3, 0.3))
    seen = []
    real = shade.render
    monkeypatch.setattr(shade, "render", lambda *a, **k: seen.append(Options.of(*a[1:], **k)) or real(*a, **k))
    assert run("render", "--scene", tmp_path / "s.toml", "-o", tmp_path / "a.png").exit_code == 0
    assert seen[-1] == dataclasses.replace(o, normals=None)
    assert run("render", "--scene", tmp_path / "s.toml", "--atten", "1,0,0", "-o", tmp_path / "b.png").exit_code == 0
    assert seen[-1].lights[0].atten == (1.0, 0.0, 0.0)  # the command line's --atten wins over the file's


def test_the_options_module_loads_no_heavy_module():
    code = ("import sys, shade.options; print(sorted(m for m in ('numba', 'trimesh', 'numpy', 'shade.lighting', "
            "'shade.camera') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_the_choices_the_pipeline_still_names_are_the_options():
    # the pipeline's modules name the options' own tuples (one definition each)
    from shade import mesh, options, vertex
    from shade.render import CULL, MAX_PIXELS  # the module's names (shade.render is the function), still importable

    assert vertex.MODES is options.MODES and mesh.NORMALS is options.NORMALS
    assert MAX_PIXELS is options.MAX_PIXELS and CULL is options.CULL


def test_numpy_vectors_and_lists_make_equal_hashable_options():
    import numpy as np

    from shade.lighting import PointLight

    a = Options(camera=shade.Camera(eye=np.array([0.0, 0, 4])), lights=[PointLight(position=np.array([1, 2, 3]))])
    b = Options(camera=shade.Camera(eye=(0, 0, 4)), lights=(PointLight(position=[1.0, 2.0, 3.0]),))
    assert a == b and hash(a) == hash(b) and a.key() == b.key()


def test_the_mode_may_still_be_the_second_argument():
    mesh = shade.load_mesh("sphere:1")
    flat = shade.render(mesh, "flat", size=(16, 12))
    assert flat.stats["mode"] == "flat"
    assert flat.color.tobytes() == shade.render(mesh, mode="flat", size=(16, 12)).color.tobytes()
    with pytest.raises(TypeError, match="the mode is given twice"):
        shade.render(mesh, "flat", mode="phong")


@pytest.mark.parametrize("crease", [-5, float("nan"), "abc", 181, True])
def test_a_bad_crease_is_refused_when_the_options_are_made(crease):
    with pytest.raises(shade.ShadeError) as e:
        Options(crease=crease)
    assert str(e.value) == f"crease angle must be from 0 to 180 degrees, got {crease!r}"


def test_options_that_json_cannot_hold_have_no_key():
    with pytest.raises(shade.ShadeError, match="infinite or NaN number"):
        Options(camera=shade.Camera(far=float("inf"))).key()


def test_the_texture_of_a_material_is_not_taken_from_an_earlier_render():
    import numpy as np

    mesh = shade.load_mesh(MESHES / "checker_cube.obj")
    dark = shade.render(mesh, material=shade.Material(texture=np.zeros((2, 2, 3))), size=(32, 24))
    light = shade.render(mesh, material=shade.Material(texture=np.ones((2, 2, 3))), size=(32, 24))
    assert light.color[light.mask].mean() > dark.color[dark.mask].mean() + 0.1
