"""Cold start: the command line loads no heavy module for --help, kernels warm up on demand,
the JIT cache falls back to a per-user folder, PNG compression is the user's choice."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

import shade
from shade_cli.main import cli
from conftest import MESHES


def _heavy(code, tmp_path):
    """Run `code` in a fresh interpreter outside the checkout (so the installed shade is the one
    imported); it prints what it finds, and this returns its stdout's lines."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    return out.stdout.splitlines()


LOADED = "print(sorted(m for m in ('numba', 'trimesh') if m in sys.modules))"


def test_help_and_version_load_neither_numba_nor_trimesh(tmp_path):
    code = ("import sys; from click.testing import CliRunner; from shade_cli.main import cli; "
            "args = [['--help'], ['--version']] + [[c, '--help'] for c in sorted(cli.commands)]; "
            "r = [CliRunner().invoke(cli, a) for a in args]; "
            "assert all(x.exit_code == 0 for x in r), [x.output for x in r]; print(len(args)); "
            "print(sorted(m for m in ('numba', 'trimesh', 'numpy') if m in sys.modules)); "
            "print(sorted(m for m in sys.modules if m.startswith('shade.')))")
    count, loaded, library = _heavy(code, tmp_path)
    assert int(count) == 2 + 9 and loaded == "[]"  # render trace compare error info turntable batch run warmup
    # the options' choices and limits, which the flags and their help show: the library's own (shade.options,
    # and the modes' enum it names them from)
    assert library == "['shade.errors', 'shade.modes', 'shade.options']"


def test_import_shade_loads_neither_numba_nor_trimesh_until_a_name_needs_them(tmp_path):
    code = (f"import sys, shade; {LOADED}; print(sorted(m for m in sys.modules if m.startswith('shade.'))); "
            f"shade.ShadeError, shade.Camera; {LOADED}; "
            "from shade import render, prepare, load_mesh; "
            "print(render is shade.render and render.__module__ == 'shade.render', sorted(shade.__all__) == "
            "sorted(n for n in dir(shade) if n in shade.__all__)); "
            "from shade.warmup import warmup; print(callable(shade.render) and shade.warmup is warmup); "
            "shade.render(shade.load_mesh('cube'), size=(8, 6)); " + LOADED)
    assert _heavy(code, tmp_path) == ["[]", "[]", "[]", "True True", "True", "['numba', 'trimesh']"]


@pytest.mark.parametrize("name", ["Camera", "ShadeError", "Image", "Mesh", "load_mesh", "Options", "Material",
                                  "DirectionalLight", "PointLight", "SpotLight", "Headlight"])
def test_the_library_s_plain_names_load_no_compiler(tmp_path, name):
    # the names that describe a render (mesh, camera, materials, lights, the image) need neither numba
    # nor trimesh (a mesh file loads trimesh when it is read); render, warmup and prepare do
    assert _heavy(f"import sys, shade; shade.{name}; {LOADED}", tmp_path) == ["[]"]


def test_the_function_render_wins_over_its_module(tmp_path):
    # importing the module shade.render first (its names, or `import shade.render`) still leaves
    # shade.render the function, as when __init__ imported it eagerly
    code = ("import sys, shade.render; from shade.render import check_size; "
            "print(shade.render is sys.modules['shade.render'].render, 'render' in dir(shade))")
    assert _heavy(code, tmp_path) == ["True True"]


def test_png_compression_changes_the_file_not_the_pixels(tmp_path):
    import imageio.v3 as iio

    img = shade.render(MESHES / "torus.obj", size=(160, 120))
    img.save(tmp_path / "fast.png", png_compression=0)
    img.save(tmp_path / "small.png", png_compression=9)
    assert (tmp_path / "fast.png").stat().st_size > 2 * (tmp_path / "small.png").stat().st_size
    assert (iio.imread(tmp_path / "fast.png") == iio.imread(tmp_path / "small.png")).all()
    r = CliRunner().invoke(cli, ["render", str(MESHES / "cube.obj"), "--png-compression", "10"])
    assert r.exit_code == 2 and "Invalid value for '--png-compression'" in r.stderr


def test_jit_cache_lives_in_a_user_folder_keyed_by_the_kernel_sources(tmp_path):
    # A copy of the installed package whose kernels folder cannot hold a __pycache__ folder
    # (a plain file sits at that path), like a read-only installation: the kernels still cache,
    # in the per-user folder; a change to any kernel source moves them to a fresh folder.
    pkg = tmp_path / "site" / "shade"
    shutil.copytree(Path(shade.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "kernels" / "__pycache__").write_text("not a folder")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(tmp_path / "site"), XDG_CACHE_HOME=str(tmp_path / "cache"), HOME=str(tmp_path))
    code = ("import numpy as np, shade.kernels.resolve as r; out = np.empty((2, 2, 3), np.uint8); "
            "r.quantize(0, 1, np.full((2, 2, 3), 0.5, np.float32), out); print(r.__file__, out[0, 0, 0], "
            "r.quantize.stats.cache_path)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    where, value, cache = p.stdout.split()
    assert where.startswith(str(pkg)) and value == "128"
    assert cache.startswith(str(tmp_path / "cache" / "shade" / "shade-kernels-"))
    assert any(Path(cache).glob("resolve.quantize-*.nbi"))
    (pkg / "kernels" / "lighting.py").write_text((pkg / "kernels" / "lighting.py").read_text() + "\n# changed\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[2] != cache


HEAVY = ("trimesh", "scipy", "networkx", "dask", "distributed", "matplotlib", "pandas", "png", "shapely", "rtree",
         "fast_simplification", "tomli")
RENDER = f"""
import atexit, gc, sys
def report():
    print(sorted(m for m in {HEAVY!r} if m in sys.modules), 'numba' in sys.modules, gc.isenabled(),
          gc.get_freeze_count() > 0, file=sys.stderr)
atexit.register(report)
sys.argv = ['shade'] + sys.argv[1:]
from shade_cli.main import main
main()
"""


def _render(tmp_path, out, cache):
    mesh = tmp_path / "knot.obj"
    if not mesh.exists():
        shutil.copy(MESHES / "knot.obj", mesh)
    env = dict(os.environ, SHADE_MESH_CACHE=str(cache))
    p = subprocess.run([sys.executable, "-c", RENDER, "render", str(mesh), "--size", "64x48", "-o", out],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path, env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout == f"{out}\n"
    return p.stderr.strip().splitlines()[-1], (tmp_path / out).read_bytes()


def test_shade_render_imports_only_what_it_needs(tmp_path):
    # a mesh file read for the first time: trimesh, and nothing of what trimesh or shade could
    # pull in besides (scipy, networkx ..., the 16-bit PNG writer, the batch scheduler)
    first, a = _render(tmp_path, "a.png", tmp_path / "cache")
    assert first == "['trimesh'] True True True"  # numba loaded; the collector resumed after the imports
    # read again: from the parsed-mesh cache, without trimesh; the same picture, byte for byte,
    # as without the cache
    again, b = _render(tmp_path, "b.png", tmp_path / "cache")
    assert again == "[] True True True"
    _, c = _render(tmp_path, "c.png", "0")
    assert a == b == c
