"""`shade warmup` compiles every kernel a command can run into Numba's cache and reports each step:
afterwards no render, trace, error map, comparison, turntable or batch of any mode and attribute
layout, in another process, compiles anything more."""
import os
import re
import subprocess
import sys

from conftest import MESHES

# Runs in a fresh interpreter after warmup ran in another one, on the same (at first empty) Numba
# cache: everything a user can reach, listening for compiles (Numba announces only real ones, not
# loads from the cache).
SCRIPT = r'''
import importlib, json, pkgutil, sys
from pathlib import Path

import numpy as np
from click.testing import CliRunner
from numba.core import event
from numba.core.dispatcher import Dispatcher

import shade
import shade.kernels

meshes, out = Path(sys.argv[1]), Path(sys.argv[2])


def compiled():
    """(where, signature) of every kernel signature compiled or loaded so far: the dispatchers in
    shade.kernels.* modules, also inside their dicts, lists and tuples (DRAW ...)."""
    found = set()

    def walk(where, value, depth):
        if isinstance(value, Dispatcher):
            found.update((where, str(sig)) for sig in value.signatures)
        elif depth < 3 and isinstance(value, dict):
            for k, v in list(value.items()):
                walk(f"{where}[{k!r}]", v, depth + 1)
        elif depth < 3 and isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                walk(f"{where}[{i}]", v, depth + 1)

    for info in pkgutil.iter_modules(shade.kernels.__path__):
        module = importlib.import_module(f"shade.kernels.{info.name}")
        for name, value in list(vars(module).items()):
            walk(f"{module.__name__}.{name}", value, 0)
    return found



def cli(*args):
    r = CliRunner().invoke(__import__("shade_cli.main", fromlist=["cli"]).cli, [str(a) for a in args])
    assert r.exit_code == 0, (args, r.output, r.exception)


with event.install_recorder("numba:compile") as recorder:
    import trimesh
    from PIL import Image as PILImage

    from shade import Camera, DirectionalLight, Headlight, Material, PointLight, SpotLight, load_mesh, render
    from shade.scene import load_scene
    from shade.turntable import frames
    from shade.views.compare import compare
    from shade.views.error import error_maps
    from shade.views.overlay import overlay
    from shade.views.trace import trace, trace_triangle

    coloured = trimesh.creation.icosphere(1)
    coloured.visual.vertex_colors = (np.random.default_rng(1).random((len(coloured.vertices), 4)) * 255).astype(np.uint8)
    coloured.export(out / "coloured.ply")
    sources = {"shape": "sphere:1", "cube": "cube", "obj": meshes / "knot.obj", "textured": meshes / "checker_cube.obj",
               "materials": meshes / "room.obj", "coloured": out / "coloured.ply", "trimesh": coloured}
    loaded = {k: load_mesh(v) for k, v in sources.items()}
    loaded["scene"] = load_scene(meshes / "scene.toml").mesh("mean")
    lights = [PointLight((3, 3, 3)), DirectionalLight(), SpotLight((0, 0, 5), cutoff=40, exponent=2), Headlight()]
    variants = [dict(), dict(ssaa=2, aux=("normals",)), dict(ssaa=3), dict(aux="normals"), dict(interp="screen"),
                dict(cull="back", two_sided=True, specular="blinn", viewer="infinite"), dict(lights=lights),
                dict(camera=Camera(ortho=True, fit=0.05)), dict(threads=1), dict(threads=3, crease=30.0),
                dict(material=Material(kd=(0.2, 0.5, 0.9))), dict(camera=Camera(eye=(0, 0, 0.5), near=0.1))]
    for name, mesh in loaded.items():
        for mode in ("flat", "gouraud", "phong"):
            for kw in variants:
                image = render(mesh, mode=mode, size=(24, 18), **kw)
            image = render(mesh, mode=mode, size=(24, 18))
            image.to_uint8(), image.to_uint8(gamma="srgb"), image.to_uint8(transparent=True, threads=1)
            image.to_uint16(gamma="srgb")
            overlay(image, mesh, ("edges", "normals"))
            trace(mesh, int(np.argmax(np.bincount(image.face[image.face >= 0]))), mode, size=(24, 18))
    trace_triangle(((1, 1), (9, 2), (4, 8)), intensities=(0.1, 0.5, 0.9), mode="flat")
    trace_triangle(((1.2, 0.7), (7.6, 3.1), (2.9, 6.4)), normals=((0, 0, 1), (0.6, 0, 0.8), (0, 0.6, 0.8)),
                   mode="gouraud", two_sided=True)
    error_maps(levels=(1, 2), size=(20, 15), normals="file")
    compare("sphere:1", levels=(1, 0.5), size=(24, 18), overlay=("edges",))
    list(frames(loaded["textured"], 2, modes=("flat", "phong"), size=(16, 12), ssaa=2))
    cli("render", "sphere:2", "-o", out / "a.png", "--size", "20x15", "--ssaa", "2", "--aux", "normals,faceid",
        "--overlay", "edges", "--bit-depth", "16", "--gamma", "srgb", "--transparent", "--depth", out / "d.png")
    cli("render", "--scene", meshes / "scene.toml", "-o", out / "s.jpg", "--size", "20x15")
    cli("trace", "--xy", "1.2,0.7,7.6,3.1,2.9,6.4", "--I", "0.2,0.9,0.5", "--png", out / "t.png")
    cli("trace", "sphere:1", "--face", "0", "--mode", "phong", "--size", "16x12", "--csv")
    cli("error", "--levels", "1", "--size", "16x12", "-o", out / "e.png", "--profile", "4")
    cli("compare", meshes / "checker_cube.obj", "--size", "16x12", "-o", out / "c.png")
    cli("turntable", "cube", "--frames", "2", "--size", "16x12", "-o", out / "spin.gif", "--modes", "flat,phong")
    cli("batch", meshes / "cube.obj", meshes / "checker_cube.obj", "-o", out / "batch", "--workers", "0",
        "--size", "16x12", "--mode", "flat,gouraud,phong", "--sheet", out / "sheet.png")

print(json.dumps({"kernels": len(compiled()),
                  "compiled": sorted({str(e.data["dispatcher"].py_func.__qualname__) + str(e.data["args"])
                                      for _, e in recorder.buffer if e.is_start})}))
'''


def test_nothing_compiles_after_warmup(tmp_path):
    import json

    (tmp_path / "script.py").write_text(SCRIPT)
    (tmp_path / "out").mkdir()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    # the command itself, which reports each step and the cache folder on stderr
    warm = subprocess.run([os.path.join(os.path.dirname(sys.executable), "shade"), "warmup"], capture_output=True,
                          text=True, env=env, cwd=tmp_path, timeout=900)
    assert warm.returncode == 0 and warm.stdout == "", warm.stderr[-3000:]
    steps, cache = re.fullmatch(r"kernels ready in [0-9.]+ s \((.*)\); cache: (.*)\n", warm.stderr).groups()
    assert [s.rsplit(" ", 2)[0] for s in steps.split(", ")] == ["flat", "gouraud", "phong", "lighting", "resolve", "trace",
                                                                  "error"]
    assert cache.startswith(str(tmp_path / "cache")) and os.path.isdir(cache)
    p = subprocess.run([sys.executable, "script.py", str(MESHES), str(tmp_path / "out")], capture_output=True,
                       text=True, env=env, cwd=tmp_path, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    last = json.loads(p.stdout.splitlines()[-1])
    # every kernel loaded from the cache warmup filled (20 of them: the trace's triangle shares the
    # renderer's setup_faces since setup_triangles went)
    assert last["kernels"] >= 20 and last["compiled"] == []


def test_a_first_render_has_its_lighting_compiled_by_a_child_process(tmp_path):
    # compile_ahead starts one child that compiles the light_row variant the options need (and the
    # 8-bit resolve) into the shared cache: Phong lights its pixels with it, flat its faces and
    # Gouraud its vertices. A first flat render compiles its set-up and draw kernels meanwhile
    # (render.compile_draw_first), then loads the lighting from the cache instead of compiling it.
    code = r'''
import json
from numba.core import event
from shade.kernels import BACKGROUND, wait_for_background
from shade.kernels.lighting import LIGHT_ROWS
from shade.warmup import compile_ahead
from shade.kernels import is_cold as _cold
import shade

out = [compile_ahead(("flat", "gouraud")), len(BACKGROUND), _cold(LIGHT_ROWS[(True, False)])]
out += [compile_ahead(("phong",)), len(BACKGROUND)]
with event.install_recorder("numba:compile") as recorder:
    shade.render("sphere:1", mode="flat", size=(16, 12))
    out += [len(BACKGROUND)]
    image = shade.render("sphere:1", mode="phong", size=(16, 12))
    image.to_uint8()
out += [len(BACKGROUND), _cold(LIGHT_ROWS[(True, False)]), _cold(LIGHT_ROWS[(True, True)])]
names = {e.data["dispatcher"].py_func.__qualname__ for _, e in recorder.buffer if e.is_start}
out += [sorted(n for n in names if "light_row" in n or "encode8" in n)]
out += [all(f"make_draw.<locals>.draw_{m}" in names for m in ("flat", "phong")), "light_points" in names]
out += [compile_ahead(("phong",)), compile_ahead(("flat",))]
print(json.dumps(out))
'''
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    import json

    # one child for flat and Gouraud, and none more for Phong while it runs; gone once the flat
    # render needed its work; the lean phong variant in the cache, not the blinn one; neither it nor
    # the resolve compiled by this process (which compiled its draw kernels and light_points itself);
    # warm the second time: no child
    assert json.loads(p.stdout.splitlines()[-1]) == [True, 1, True, False, 1, 0, 0, False, True, [], True, True,
                                                     False, False]


def test_every_variant_of_a_kernel_factory_has_a_name_of_its_own():
    # Numba names compiled code by qualified name, argument types and a count of the process that
    # compiled it; two variants of one closure compiled by two processes to the same count shared a
    # symbol once both were loaded in a third (the test suite saw a Blinn render come out with Phong's
    # highlights after a warmup's child had filled the cache). kernels.variant gives each its own name.
    from shade.kernels.lighting import LIGHT_ROWS
    from shade.kernels.raster import (FLAT, GOURAUD, NORMAL, PHONG, draw_kernel, fragment_flat, fragment_gouraud,
                                      fragment_normal, fragment_phong)
    from shade.kernels.reference import reference_draw
    from shade.vertex import Layout

    kernels = [draw_kernel(m, None, trace=t) for m in (FLAT, GOURAUD, PHONG, NORMAL) for t in (False, True)]
    kernels += [fragment_flat, fragment_gouraud, fragment_phong, fragment_normal, *LIGHT_ROWS.values()]
    kernels += [reference_draw(m, Layout.of(name, textured)) for m, name in ((FLAT, "flat"), (PHONG, "phong"))
                for textured in (False, True)]
    names = [k.py_func.__qualname__ for k in {id(k): k for k in kernels}.values()]  # (flat: one layout)
    assert len(set(names)) == len(names) == 18, names
    assert "make_light_row.<locals>.light_row_lean_blinn" in names and "make_draw.<locals>.draw_gouraud_trace" in names


def test_a_compile_child_is_stopped_when_the_render_never_needs_it(tmp_path):
    # a process that ends before it needs its child's work (a render that fails, Ctrl-C) leaves no
    # process behind: the child, still compiling, is stopped at exit
    code = ("import sys; from shade.kernels import BACKGROUND; from shade.warmup import compile_ahead; "
            "print(compile_ahead(('phong',))); print(BACKGROUND[0].pid); sys.stdout.flush()")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert p.returncode == 0, p.stderr[-3000:]
    started, pid = p.stdout.split()
    assert started == "True"
    assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"


def test_the_child_compiles_the_variant_the_mesh_s_own_materials_need(tmp_path):
    # an MTL exponent that is not a whole number needs pow: the general light_row, not the lean one
    (tmp_path / "m.mtl").write_text("newmtl a\nKd 0.8 0.2 0.2\nNs 12.5\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n")
    code = ("import shade; from shade.kernels import wait_for_background; from shade.kernels.lighting import LIGHT_ROWS; "
            "from shade.warmup import compile_ahead; from shade.kernels import is_cold; "
            "print(compile_ahead(('phong',), None, shade.load_mesh('m.obj'))); wait_for_background(); "
            "print([is_cold(LIGHT_ROWS[k]) for k in ((True, False), (True, True), (False, False))])")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stdout.splitlines()[-2:] == ["True", "[True, True, False]"]
