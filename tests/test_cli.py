"""The `shade` command: every option has an effect on the pixels, errors are one line."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import MESHES, run

TORUS = str(MESHES / "torus.obj")
KNOT = str(MESHES / "knot.obj")


def pixels(tmp_path, *args, mesh=TORUS):
    out = tmp_path / f"img{len(list(tmp_path.iterdir()))}.npy"
    r = run("render", mesh, "--size", "48x36", "-o", out, *args)
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines() == [str(out), str(out)[:-4] + "_mask.npy"]
    return np.load(out)


@pytest.fixture
def base(tmp_path):
    return pixels(tmp_path)


@pytest.mark.parametrize("args", [
    ["--mode", "flat"], ["--mode", "gouraud"], ["--normals", "area"],
    ["--normals", "angle"], ["--normals", "file"],
    ["--eye", "0,1,4"], ["--target", "0.3,0,0"], ["--up", "1,1,0"], ["--fov", "50"],
    ["--near", "6.9"], ["--far", "7.2"], ["--azimuth", "80"], ["--elevation", "-30"],
    ["--light", "point:2,2,2"], ["--light", "dir:0,-1,0:0.5,0.2,0.1"], ["--light", "spot:0,0,3:0,0,-1:20:2"],
    ["--ambient", "0.5"], ["--ka", "0.1"], ["--kd", "0.2,0.8,0.3"], ["--ks", "0"], ["--ns", "4"],
    ["--specular", "blinn"], ["--viewer", "infinite"], ["--cull", "front"], ["--background", "0.2,0.4,0.6"],
    ["--light", "headlight"], ["--light", "headlight:0.5"], ["--ortho"], ["--fit", "0.05"], ["--ssaa", "2"],
    ["--overlay", "edges"], ["--crease", "10"],
])
def test_each_option_changes_the_picture(tmp_path, base, args):
    img = pixels(tmp_path, *args)
    assert np.abs(img - base).max() > 1e-3


def test_options_that_must_not_change_the_picture(tmp_path, base):
    assert (pixels(tmp_path, "--threads", "1") == base).all()
    assert (pixels(tmp_path, "--cull", "back") == base).all()  # a closed mesh hides its back faces
    assert (pixels(tmp_path, "--flat-at", "vertex") == base).all()  # only flat lights at a vertex
    flat = pixels(tmp_path, "--mode", "flat")
    assert (pixels(tmp_path, "--mode", "flat", "--flat-at", "centroid") == flat).all()  # the default
    assert np.abs(pixels(tmp_path, "--mode", "flat", "--flat-at", "vertex") - flat).max() > 1e-3
    assert (pixels(tmp_path, "--mode", "phong", "--interp", "perspective", "--normals", "mean",
                   "--size", "48x36", "--fov", "35", "--specular", "phong") == base).all()


def test_interp_screen_differs_where_perspective_distorts(tmp_path):
    # small triangles far away barely show it; a coarse sphere close up does
    close = ["--eye", "0,0,1.6", "--target", "0,0,0", "--fov", "80", "--mode", "gouraud"]
    sphere = str(MESHES / "sphere_coarse.obj")
    persp = pixels(tmp_path, *close, mesh=sphere)
    screen = pixels(tmp_path, *close, "--interp", "screen", mesh=sphere)
    assert np.abs(persp - screen).max() > 0.01


def test_two_sided_and_attenuation(tmp_path):
    inside = ["--eye", "0,0,0", "--target", "0,0,-1", "--near", "0.01", "--far", "5"]
    sphere = str(MESHES / "sphere_coarse.obj")
    one = pixels(tmp_path, *inside, mesh=sphere)
    two = pixels(tmp_path, *inside, "--two-sided", mesh=sphere)
    assert two.mean() > one.mean() + 0.1
    lamp = ["--light", "point:0,0,3"]
    near = pixels(tmp_path, *lamp)
    far = pixels(tmp_path, *lamp, "--atten", "1,0.5,0")
    assert far.mean() < near.mean() - 0.01


def test_lights_add_up(tmp_path):
    one = pixels(tmp_path, "--light", "dir:0,0,-1", "--ambient", "0")
    two = pixels(tmp_path, "--light", "dir:0,0,-1", "--light", "dir:0,0,-1", "--ambient", "0")
    assert two.sum() > 1.3 * one.sum()


def test_default_output_name_and_png(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("render", KNOT, "--size", "40x30", "--mode", "gouraud")
    assert r.exit_code == 0 and r.stdout == "knot_gouraud.png\n"
    assert (tmp_path / "knot_gouraud.png").stat().st_size > 100


def test_verbose_reports_counts_on_stderr(tmp_path):
    r = run("render", TORUS, "--size", "40x30", "-o", tmp_path / "v.png", "-v")
    assert r.exit_code == 0 and r.stdout == f"{tmp_path / 'v.png'}\n"
    assert "2304 faces:" in r.stderr and "pixels covered" in r.stderr


@pytest.mark.parametrize("args, code, message", [
    (["render", "nope.obj"], 1, "Error: mesh file not found: nope.obj"),
    (["render", TORUS, "--mode", "toon"], 2,
     "Error: Invalid value for '--mode': 'toon' is not one of 'flat', 'gouraud', 'phong'."),
    (["render", TORUS, "--eye", "1,2"], 2, "vector needs 3 comma-separated numbers, got '1,2'"),
    (["render", TORUS, "--eye", "1,x,2"], 2, "vector: part 2 ('x') of '1,x,2' is not a number"),
    (["render", TORUS, "--light", "point:1,2"], 2, "point light position needs 3 comma-separated numbers"),
    (["render", TORUS, "--light", "lamp:1,2,3"], 2, "'lamp:1,2,3' is not a light; use point:x,y,z"),
    (["render", TORUS, "--light", "spot:0,0,3:0,0,-1:120"], 2, "spot cutoff must be in (0, 90] degrees or 180, got 120"),
    (["render", TORUS, "--size", "640"], 2, "'640' is not WIDTHxHEIGHT"),
    (["render", TORUS, "--size", "0x10"], 2, "width and height must be positive"),
    (["render", TORUS, "--kd", "-1"], 2, "values must not be negative"),
    (["render", TORUS, "-o", "x.tif"], 2, "'x.tif' must end in .png, .npy, .jpg, .jpeg, .webp, .exr"),
    (["render", TORUS, "-o", "no/such/dir/x.png"], 1, "Error: output folder does not exist"),
    (["render", TORUS, "--fov", "0"], 2, "Error: Invalid value for '--fov': 0 is not in (0, 180)"),
    (["render", TORUS, "--fov", "nan"], 2, "'nan' is not a finite number"),
    (["render", TORUS, "--near", "2", "--far", "1"], 2, "Invalid value for '--far': far (1) must be greater than near (2)"),
    (["render", TORUS, "--near", "-1"], 2, "Invalid value for '--near': -1 is not in (0, inf]"),
    (["render", TORUS, "--ns", "-2"], 2, "Invalid value for '--ns': -2 is not in [0, inf]"),
    (["render", TORUS, "--azimuth", "inf"], 2, "Invalid value for '--azimuth': 'inf' is not a finite number"),
    (["render", TORUS, "--atten", "-1,0,0"], 2, "a0,a1,a2 must be >= 0 and not all zero"),
    (["render", TORUS, "--background", "2"], 2, "values must not exceed 1"),
    (["render", TORUS, "--threads", "999"], 2, "Invalid value for '--threads': 999 is not in the range 1<=x<=256."),
    (["render", TORUS, "--up", "0,0,0"], 1, "Error: up must not be 0,0,0"),
    (["render", TORUS, "--threads", "0"], 2, "Error: Invalid value for '--threads'"),
    (["frobnicate"], 2, "Error: No such command 'frobnicate'."),
])
def test_errors_are_one_line_with_exit_code(tmp_path, monkeypatch, args, code, message):
    monkeypatch.chdir(tmp_path)
    r = run(*args)
    assert r.exit_code == code, r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and message in lines[0], r.stderr
    assert r.stdout == "" and "Traceback" not in r.output
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_output_files_get_ordinary_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        run("render", TORUS, "--size", "16x12", "-o", tmp_path / "p.png")
        run("render", TORUS, "--size", "16x12", "-o", tmp_path / "p.npy")
    finally:
        os.umask(old)
    for name in ("p.png", "p.npy", "p_mask.npy"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o644, name


def test_mesh_without_faces_and_output_equal_to_input(tmp_path):
    points = tmp_path / "points.obj"
    points.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    r = run("render", points, "-o", tmp_path / "p.png")
    assert r.exit_code == 1 and "has no triangle faces" in r.stderr and not (tmp_path / "p.png").exists()
    mesh = tmp_path / "m.npy"
    shutil.copy(TORUS, mesh)
    r = run("render", mesh, "-o", mesh)
    assert r.exit_code == 1 and "is the input mesh" in r.stderr
    assert mesh.read_bytes() == Path(TORUS).read_bytes()


def test_help_and_version():
    r = run("--help")
    assert r.exit_code == 0 and "gouraud" in r.stdout and "render" in r.stdout
    r = run("render", "--help")
    text = " ".join(r.stdout.split())  # undo click's line wrapping
    assert r.exit_code == 0 and "--light" in text and "fatt = min(1, 1/(a0 + a1 d + a2 d^2))" in text
    r = run("--version")
    assert r.exit_code == 0 and r.stdout.startswith("shade, version ")


def test_installed_console_script(tmp_path):
    exe = shutil.which("shade", path=os.path.dirname(sys.executable)) or shutil.which("shade")
    if exe is None:
        pytest.skip("the shade console script is not installed")
    out = tmp_path / "c.png"
    p = subprocess.run([exe, "render", str(MESHES / "cube.obj"), "--size", "40x30", "-o", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and p.stdout == f"{out}\n" and out.stat().st_size > 100, p.stderr
    p = subprocess.run([exe, "render", "missing.obj"], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 1 and p.stderr == "Error: mesh file not found: missing.obj\n"


def test_the_cli_modules_import_one_way():
    # every import between the modules of cli/ (also those inside functions): main.py only assembles
    # the group, no module imports it, and no two modules import each other, even through others
    import ast

    folder = Path(__file__).resolve().parents[1] / "cli"
    graph = {}
    for path in folder.glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                deps |= {node.module} if node.module else {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("shade_cli"):
                deps.add(node.module.split(".")[1] if "." in node.module else node.names[0].name)
        graph[path.stem] = deps
    assert not any("main" in deps for deps in graph.values())
    assert graph["main"] >= {"render", "trace", "compare", "error", "info", "turntable", "batch", "warmup"}

    def reach(start, seen):
        for d in graph.get(start, ()):
            if d not in seen:
                seen.add(d)
                reach(d, seen)
        return seen

    assert [m for m in graph if m in reach(m, set())] == []
