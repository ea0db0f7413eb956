"""shade's OpenGL 1.x front end against Mesa's real fixed-function pipeline (optional).

For each program in tests/gl_programs/, the picture Mesa llvmpipe draws (benchmarks/gl_fixed.py,
PyOpenGL on a headless EGL context, a child process) and the one `shade run PROGRAM -o OUT`
draws (a child process) must agree to a PSNR of at least 40 dB on the 8-bit RGB pixels.

Skipped as a whole when PyOpenGL or an EGL llvmpipe context is unavailable, or when
`shade run --help` fails. Each program's figures (PSNR, largest difference, share of pixels
that differ) are kept in RESULTS and written to $TMPDIR/shade_gl_mesa.json;
`python benchmarks/gl_agree_fixed.py` prints the same figures as a table.
"""
import importlib.util
import json
import math
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PROGRAMS = sorted((REPO / "tests" / "gl_programs").glob("*.py"))
MIN_PSNR = 40.0
RESULTS: dict[str, dict] = {}
RESULTS_JSON = Path(tempfile.gettempdir()) / "shade_gl_mesa.json"


def _load_gl_fixed():
    spec = importlib.util.spec_from_file_location("gl_fixed", REPO / "benchmarks" / "gl_fixed.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


gl_fixed = _load_gl_fixed()


@pytest.fixture(scope="module", autouse=True)
def both_sides():
    ok, why = gl_fixed.mesa_available()
    if not ok:
        pytest.skip(f"no Mesa reference: {why}")
    ok, why = gl_fixed.shade_run_available()
    if not ok:
        pytest.skip(why)
    yield
    _write_results()


def _write_results():
    if RESULTS:
        rows = {k: {**v, "psnr": None if math.isinf(v["psnr"]) else v["psnr"]} for k, v in sorted(RESULTS.items())}
        RESULTS_JSON.write_text(json.dumps(rows, indent=1) + "\n")


def test_there_are_programs():
    assert 8 <= len(PROGRAMS) <= 12


@pytest.mark.parametrize("program", PROGRAMS, ids=lambda p: p.stem)
def test_shade_agrees_with_mesa(program, tmp_path):
    mesa = gl_fixed.run_on_mesa(program, tmp_path / "mesa.png")
    assert mesa.shape == (256, 256, 3), "every program asks for a 256x256 window"
    shade = gl_fixed.run_on_shade(program, tmp_path / "shade.png")
    assert shade.shape == mesa.shape
    figures = gl_fixed.compare(shade, mesa)
    RESULTS[program.stem] = figures
    _write_results()
    print(f"{program.stem}: PSNR {figures['psnr']:.2f} dB, max |diff| {figures['max_abs']}, "
          f"{100 * figures['share_differing']:.2f}% of pixels differ")
    assert figures["psnr"] >= MIN_PSNR, f"{program.stem}: {figures}"


def test_coverage_equals_llvmpipe_s_on_ties_snapping_and_slivers():
    # benchmarks/gl_coverage.py draws triangles one at a time on Mesa and through shade.gl, vertices on
    # pixel centres (every edge ties), on the half-pixel grid, anywhere, tiny slivers, and GL_QUADS
    # squares with corners on pixel centres: the covered pixels must be the same, triangle by triangle.
    import subprocess
    import sys

    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "gl_coverage.py"), "--count", "40"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert set(report) == {"centres", "halves", "anywhere", "slivers", "squares"}
    for kind, r in report.items():
        assert r["drawn"] == 40 and r["pixels"] > 0, (kind, r)
        assert r["differ"] == 0, (kind, r["first"])
