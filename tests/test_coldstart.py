"""Cold start: the command line loads no heavy module for --help, kernels warm up on demand,
the JIT cache falls back to a per-user folder, PNG compression is the user's choice."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner

import shade
from shade_cli.main import cli
from conftest import MESHES


def test_help_and_version_load_neither_numba_nor_trimesh():
    code = ("import sys; from click.testing import CliRunner; from shade_cli.main import cli; "
            "r = [CliRunner().invoke(cli, a) for a in (['--help'], ['--version'], ['render', '--help'])]; "
            "assert all(x.exit_code == 0 for x in r); print(sorted(m for m in ('numba', 'trimesh', 'shade') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_warmup_reports_every_mode():
    r = CliRunner().invoke(cli, ["warmup"])
    assert r.exit_code == 0 and r.stdout == ""
    assert r.stderr.startswith("kernels ready in ") and "phong" in r.stderr and "cache: " in r.stderr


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
