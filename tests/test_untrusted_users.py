"""Issue 12, first use: dark pictures say why (14), the cold-cache note (16), the library's
surface (17), help and README that agree with the program (18)."""
import dataclasses
import inspect
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import trimesh

import shade
from shade.diagnose import warnings
from shade.options import Options
from shade_cli.main import cli
from conftest import MESHES, REPO, run, write_obj

SPHERE = trimesh.creation.icosphere(2)
INSIDE_OUT = ("the mesh is closed but its faces wind inward (negative volume), so it is lit from inside: the file "
              "is inside out; --two-sided lights it anyway")


def back_faces(percent):
    return (f"warning: {percent}% of the covered pixels show the back of their faces, so they are lit from behind "
            "and dark (a room seen from outside, a closed mesh from inside?); --two-sided lights them, or move the "
            "camera (--eye) to the side the normals face\n")


# 14: pictures that come out dark say why

def test_inside_out_closed_mesh_warns_once(tmp_path):
    write_obj(tmp_path / "inv.obj", SPHERE.vertices, SPHERE.faces[:, ::-1])
    r = run("render", tmp_path / "inv.obj", "--size", "40x30", "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and r.stderr == f"warning: {tmp_path / 'inv.obj'}: {INSIDE_OUT}\n"
    r = run("render", tmp_path / "inv.obj", "--size", "40x30", "-o", tmp_path / "o.png", "--two-sided")
    assert r.exit_code == 0 and r.stderr == ""
    # a built-in cube turned inside out, through the library
    cube = shade.load_mesh("cube")
    inv = shade.load_mesh(trimesh.Trimesh(cube.vertices, cube.faces[:, ::-1], process=False))
    assert warnings(inv, shade.render(inv, size=(40, 30))) == [INSIDE_OUT]
    assert warnings(cube, shade.render(cube, size=(40, 30))) == []


def test_back_faces_warn_seen_from_inside_or_outside(tmp_path):
    write_obj(tmp_path / "ball.obj", SPHERE.vertices, SPHERE.faces)
    inside = ("--eye", "0,0,0.2", "--target", "0,0,-1", "--near", "0.01", "--size", "40x30")
    r = run("render", tmp_path / "ball.obj", *inside, "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and r.stderr == back_faces(100)
    r = run("render", tmp_path / "ball.obj", *inside, "-o", tmp_path / "o.png", "--two-sided")
    assert r.exit_code == 0 and r.stderr == ""
    # the room (faces wound to be seen from inside, open at +z) seen from behind
    r = run("render", MESHES / "room.obj", "--azimuth", "200", "--size", "40x30", "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and r.stderr == back_faces(100)
    # from the front, through its open side, the inside shows: no warning
    r = run("render", MESHES / "room.obj", "--eye", "0,0,3.4", "--target", "0,0,0", "--size", "40x30",
            "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and r.stderr == ""


def test_normal_meshes_say_nothing(tmp_path):
    write_obj(tmp_path / "ball.obj", SPHERE.vertices, SPHERE.faces)
    for mesh in (tmp_path / "ball.obj", MESHES / "knot.obj", MESHES / "cube.obj", "torus:16,8"):
        for extra in ((), ("--ortho",), ("--ssaa", "2")):
            r = run("render", mesh, "--size", "40x30", "-o", tmp_path / "o.png", *extra)
            assert r.exit_code == 0 and r.stderr == "", (mesh, extra, r.stderr)


def test_batch_manifest_records_the_warnings(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    write_obj(src / "ball.obj", SPHERE.vertices, SPHERE.faces)
    write_obj(src / "inv.obj", SPHERE.vertices, SPHERE.faces[:, ::-1])
    write_obj(src / "line.obj", [[0, 0, 0], [1, 1, 1], [2, 2, 2]], [[0, 1, 2]])
    (src / "bad.obj").write_text("not a mesh\n")
    out = tmp_path / "out"
    r = run("batch", src, "-o", out, "--workers", "0", "--size", "40x30", "-q", "--mode", "flat", "--mode", "phong")
    assert r.exit_code == 1  # bad.obj
    records = {os.path.basename(rec["input"]): rec for rec in map(json.loads, open(out / "manifest.jsonl"))}
    assert records["bad.obj"]["status"] == "failed" and records["bad.obj"]["warnings"] == []  # every record has them
    empty = "the image is empty: every face has zero area (all vertices on a line or a point?)"
    assert records["ball.obj"]["status"] == "ok" and records["ball.obj"]["warnings"] == []
    assert records["inv.obj"]["warnings"] == [INSIDE_OUT]  # once, though two modes were rendered
    assert records["line.obj"]["status"] == "ok" and records["line.obj"]["warnings"] == [empty]
    warned = [line for line in r.stderr.splitlines() if line.startswith("warning: ")]
    assert warned == [f"warning: {src / 'inv.obj'}: {INSIDE_OUT}", f"warning: {src / 'line.obj'}: {empty}"]


# 17: the library's surface

def test_submodules_are_reachable_from_import_shade(tmp_path):
    (tmp_path / "s.toml").write_text("[[meshes]]\nshape = \"sphere:1\"\n")
    code = ("import shade; s = shade.scene.load_scene(%r); print(type(s).__name__, shade.views.compare.compare.__name__,"
            " shade.batch.run_task.__name__, shade.turntable.frames.__name__, shade.shapes.__name__)"
            % str(tmp_path / "s.toml"))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[1:] == ["compare", "run_task", "frames", "shade.shapes"]
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        shade.nothing  # noqa: B018
    assert "scene" in dir(shade)


def test_image_repr_is_a_summary():
    image = shade.render("sphere:1", size=(40, 30), mode="gouraud")
    assert repr(image) == (f"Image(40x30, gouraud, {image.mask.sum()} of 1200 pixels covered, 80 faces: "
                           f"{image.stats['drawn']} drawn, 0 culled, 0 outside)")
    big = shade.render("sphere:1", size=(40, 30), ssaa=2, aux=("normals",))
    assert repr(big).startswith("Image(40x30, phong, 4 samples per pixel, ") and repr(big).endswith(
        "also coverage, normal)")
    assert len(repr(big)) < 200


def test_render_docstring_lists_every_argument():
    doc = inspect.getdoc(shade.render)
    lines = doc.splitlines()
    assert max(map(len, lines)) <= 100
    assert list(inspect.signature(shade.render).parameters) == ["mesh", "options", "kwargs"]
    fields = {f.name: f.default for f in dataclasses.fields(Options)}  # what the keyword arguments may name
    for name, default in dict(mesh=inspect.Parameter.empty, options=None, **fields).items():
        entry = [i for i, line in enumerate(lines) if line.startswith(f"    {name}: ")]
        assert len(entry) == 1, name
        if default is not inspect.Parameter.empty:  # each says its default
            text = " ".join(lines[entry[0]:entry[0] + 6])
            assert "efault" in text, name
    for kept in ("box-filters", "N x N", "sub-pixels", "Mesh.with_crease", "max(V.R, 0)^ns", "Nv interpolated"):
        assert kept in doc
    for mode in ("'flat'", "'gouraud'", "'phong'", "'perspective'", "'screen'", "'blinn'", "'infinite'", "'back'"):
        assert mode in doc


# 16: a first render says it is compiling

def test_cold_kernels_reads_the_cache_index_only(tmp_path):
    code = "from shade.warmup import cold_kernels; import shade.kernels.raster as r; print(cold_kernels()); " \
           "print(sum(len(k.overloads) for k in r.DRAW.values())); print(cold_kernels(textured=True, varying=True))"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty"))
    # cwd=tmp_path: the shade this test imports (installed or editable), never ./shade of a checkout,
    # whose other source stamps would make Numba's index stale
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:3] == ["('flat', 'gouraud', 'phong')", "0", "('flat', 'gouraud', 'phong')"]
    shade.warmup()  # fills the usual cache if it is cold: every layout
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:3] == ["()", "0", "()"]  # nothing compiled to find out


def first_line_on_a_terminal(tmp_path, *args):
    """The first line a `shade` process with an empty kernel cache writes to a terminal's stderr
    (the process is killed then: no need to pay for the compile)."""
    import pty
    import select
    import time

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty"))
    exe = os.path.join(os.path.dirname(sys.executable), "shade")
    master, slave = pty.openpty()
    p = subprocess.Popen([exe, *map(str, args)], stdout=subprocess.DEVNULL, stderr=slave, env=env, cwd=tmp_path)
    os.close(slave)
    seen, deadline = b"", time.time() + 60
    try:
        while b"\n" not in seen and time.time() < deadline and p.poll() is None:
            if select.select([master], [], [], 0.5)[0]:
                seen += os.read(master, 1024)
    finally:
        p.kill()
        p.wait()
        os.close(master)
    return seen.decode().splitlines()[0]


@pytest.mark.parametrize("command", [["turntable", "sphere:1", "--frames", "2", "-o", "t.gif"],
                                     ["batch", MESHES / "cube.obj", "-o", "out", "--workers", "1"]])
def test_turntable_and_batch_announce_a_cold_cache_too(tmp_path, command):
    assert first_line_on_a_terminal(tmp_path, *command, "--size", "8x6", "--modes", "gouraud") == (
        "compiling the gouraud kernels, once: about 14 s ('shade warmup' compiles them all)")


def test_a_cold_cache_is_announced_on_a_terminal_only(tmp_path, monkeypatch, capsys):
    line = first_line_on_a_terminal(tmp_path, "render", "sphere:1", "--size", "8x6", "--mode", "gouraud", "-o",
                                    tmp_path / "o.png")
    assert line == "compiling the gouraud kernels, once: about 14 s ('shade warmup' compiles them all)"
    # not a terminal (CliRunner), or a warm cache: nothing
    r = sys.modules["shade.warmup"]
    monkeypatch.setattr(r, "cold_kernels", lambda modes, **layout: tuple(modes))
    res = run("render", "sphere:1", "--size", "8x6", "-o", tmp_path / "o.png")
    assert res.exit_code == 0 and res.stderr == ""
    from shade_cli.options import compile_note

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    compile_note(("flat", "phong"))
    assert capsys.readouterr().err == ("compiling the flat and phong kernels, once: about 23 s ('shade warmup' "
                                       "compiles them all)\n")
    monkeypatch.setattr(r, "cold_kernels", lambda modes, **layout: ())
    compile_note(("flat", "phong"))
    assert capsys.readouterr().err == ""


# 18: help and README agree with the program

def help_text(*command):
    r = run(*command, "--help")
    assert r.exit_code == 0
    return " ".join(r.stdout.split())  # unwrapped


def test_error_help_names_the_colours_the_picture_has():
    text = help_text("error")
    assert "white lies outside both" in text and "black lies outside" not in text
    from shade.views.error import cell_rgb, error_maps

    maps = error_maps((1,), ("flat",), (40, 30))
    cell = maps.cells[(1, "flat")]
    rgb = cell_rgb(cell, float(cell.error.max()))
    outside = ~cell.image.mask & ~maps.hit
    assert outside.any() and (rgb[outside] == 1.0).all()  # white
    assert cell.mismatch.any() and (rgb[cell.mismatch] == 0.5).all()  # grey


def test_error_help_words_no_mesh_file():
    text = help_text("error")
    assert "the file's" not in text and "stored in the file" not in text and "CAD parts" not in text
    assert "--ka R,G,B Ambient reflectance. [default: 0.8]" in text
    assert "or file: the exact normals of the sphere" in text


def test_default_light_in_both_helps():
    for command in ((), ("render",)):
        assert "white directional light from the camera's upper left" in help_text(*command), command


def test_metavars_read_as_what_they_take():
    text = help_text("render")
    for want in ("--aux [normals|faceid],... ", "--crease DEG ", "--size WxH ", "--fov DEG ", "--near DIST ",
                 "--azimuth DEG ", "--fit FRACTION ", "--mode [flat|gouraud|phong] "):
        assert want in text, want
    for command in ("batch", "compare", "turntable", "error"):
        assert " [flat|gouraud|phong],... " in help_text(command), command


@pytest.mark.parametrize("command, extra, default", [
    ("batch", ["in", "-o", "out"], ("phong",)),
    ("compare", ["sphere:1"], ("flat", "gouraud", "phong")),
    ("turntable", ["sphere:1"], ("phong",)),
    ("error", [], ("flat", "gouraud", "phong")),
])
def test_several_modes_repeated_or_comma_separated_in_any_case(command, extra, default):
    def modes(*args):
        return cli.commands[command].make_context(command, [*extra, *args]).params["modes"]

    assert modes() == default
    for args in (["--mode", "flat", "--mode", "PHONG"], ["--modes", "Flat,phong"], ["--mode", "flat,Phong"],
                 ["--modes", "FLAT", "--mode", "phong"]):
        assert modes(*args) == ("flat", "phong"), args
    assert modes("--mode", "gouraud,flat", "--modes", "phong") == ("gouraud", "flat", "phong")
    primary = "--mode" if command == "batch" else "--modes"
    for args, why in ((["--modes", "flat,toon"], "unknown mode 'toon'; choose from flat, gouraud, phong"),
                      (["--mode", "flat", "--modes", "FLAT"], "mode flat is listed twice")):
        r = run(command, *extra, *args)
        assert r.exit_code == 2 and r.stderr.startswith(f"Error: Invalid value for '{primary}': {why}"), r.stderr


def test_render_and_trace_modes_are_case_insensitive(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("render", "sphere:1", "--mode", "GouRaud", "--size", "8x6")
    assert r.exit_code == 0 and r.stdout == "sphere-1_gouraud.png\n"  # the library got the lower-case name
    assert shade.metadata.read(tmp_path / "sphere-1_gouraud.png")["options"]["mode"] == "gouraud"
    assert cli.commands["trace"].make_context("trace", ["sphere:1", "--mode", "PHONG"]).params["mode"] == "phong"


@pytest.mark.parametrize("cell", [(160, 120), (60, 45)])
def test_contact_sheet_labels_fit_their_cells_and_break_between_words(tmp_path, monkeypatch, cell):
    from PIL import ImageDraw

    from shade.batch import contact_sheet

    image = tmp_path / "i.png"
    import imageio.v3 as iio

    iio.imwrite(image, np.zeros((12, 16, 3), np.uint8))
    reason = "has no triangle faces (empty, truncated, or a point cloud?); shade renders triangle meshes"
    rows = [("in/a_very_long_trefoil_knot_mesh_name.obj", {m: image for m in ("flat", "gouraud")}, None),
            ("in/cube with spaces in its name.obj", {m: image for m in ("flat", "gouraud")}, None),
            ("in/broken.obj", None, f"in/broken.obj: {reason}")]
    drawn, text = [], ImageDraw.ImageDraw.text
    monkeypatch.setattr(ImageDraw.ImageDraw, "text", lambda self, xy, s, **kw: (drawn.append((xy, s, kw["font"])),
                                                                               text(self, xy, s, **kw)))
    sheet = contact_sheet(rows, ("flat", "gouraud"), cell)
    W, gap = cell[0], 4
    assert len(drawn) >= 8
    words = set(" ".join([reason, "a_very_long_trefoil_knot_mesh_name · flat gouraud", "cube with spaces in its name",
                          "broken: failed"]).split())
    for (x, y), s, font in drawn:
        col = (x - gap) // (W + gap)
        assert x + font.getlength(s) <= gap + col * (W + gap) + W, (s, cell)  # inside its own cell
        assert x + font.getlength(s) <= sheet.shape[1]
        for w in s.split():  # whole words, or one cut short with an ellipsis
            assert w in words or (w.endswith("\u2026") and any(v.startswith(w[:-1]) for v in words)), (w, s)
    labels = [s for _, s, _ in drawn]
    assert "· gouraud" in labels or any(s.endswith("· gouraud") for s in labels)


def test_turntable_modes_are_labelled_as_compare_labels_its_cells():
    from shade import turntable as tt
    from shade.views.compare import compare

    # (not flat: compare draws it twice, adding "flat (vertex)", a label the turntable does not have)
    grid = compare("sphere:1", modes=("gouraud", "phong"), levels=(1,), size=(40, 30))
    frame = next(tt.frames("sphere:1", 1, ("gouraud", "phong"), (40, 30), grid.view.camera()))
    S = frame.shape[0] - 30
    assert S > 0
    for k, cell in enumerate(grid.cells):
        x, y, w, h = cell.rect
        assert np.array_equal(frame[30:, k * (40 + tt.GAP):k * (40 + tt.GAP) + 40], grid.picture[y + h:y + h + S, x:x + w])
        assert np.array_equal(frame[:30, k * (40 + tt.GAP):k * (40 + tt.GAP) + 40], cell.image)


def test_readme_error_table_shows_what_the_cli_prints(tmp_path):
    import re

    readme = (REPO / "README.md").read_text()
    table = readme[readme.index("| exit | when | example |"):]
    table = table[:table.index("\n\n")]
    rows = {line.split("|")[1].strip(): line for line in table.splitlines()}
    assert "--fov" not in rows["1"]
    (fov,) = [e for e in re.findall(r"`(Error: [^`]*)`", rows["2"]) if "'--fov'" in e]
    r = run("render", "sphere:1", "--fov", "0", "-o", tmp_path / "o.png")
    assert r.exit_code == 2 and r.stderr == fov.replace("'shade render", "'cli render") + "\n"
    assert list(tmp_path.iterdir()) == []
    (line,) = [s for s in readme.splitlines() if "a second. `shade warmup` compiles every kernel" in s]
    assert not line.endswith("ahead.")  # the sentence goes on: ahead of time, and how long


def test_a_textured_mesh_needs_no_kernel_of_its_own(tmp_path):
    # one scan-conversion kernel per mode serves every attribute layout (the layout is an argument):
    # once a plain mesh has been drawn, a textured one compiles nothing more, and no note says it will
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty"))
    exe = os.path.join(os.path.dirname(sys.executable), "shade")
    p = subprocess.run([exe, "render", "sphere:1", "--mode", "gouraud", "--size", "8x6", "-o", tmp_path / "a.png"],
                       capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    code = ("from shade.warmup import cold_kernels as c; print(c(('gouraud',), textured=True), "
            "c(('gouraud',)), c(('phong',), textured=True))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "() () ('phong',)"