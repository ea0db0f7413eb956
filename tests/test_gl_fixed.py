"""benchmarks/gl_fixed.py, the Mesa side of the GL comparison, on itself (optional: skipped
without PyOpenGL and an EGL llvmpipe context). The values are the ones OpenGL defines: clear
colours rounded to 8 bits, GL_FLAT's provoking vertex, the window size rules."""
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
PROGRAMS = REPO / "tests" / "gl_programs"

spec = importlib.util.spec_from_file_location("gl_fixed", REPO / "benchmarks" / "gl_fixed.py")
gl_fixed = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gl_fixed)


@pytest.fixture(scope="module", autouse=True)
def mesa():
    ok, why = gl_fixed.mesa_available()
    if not ok:
        pytest.skip(f"no Mesa reference: {why}")


def test_rgb_triangle(tmp_path):
    out = tmp_path / "rgb.png"
    image = gl_fixed.run_on_mesa(PROGRAMS / "rgb_triangle.py", out)
    assert image.shape == (256, 256, 3)
    assert np.array_equal(gl_fixed.read_png(out), image)
    # glClearColor(0.15, 0.15, 0.2): 0.15 * 255 = 38.25 and 0.2 * 255 = 51 round to 38 and 51
    assert tuple(image[5, 5]) == (38, 38, 51)
    # gluOrtho2D(-2, 2, -2, 2) on 256 pixels: x = -1 -> column 64, x = +1 -> column 192; the
    # triangles' centroids are at y = -2/15 -> row 128 + 2/15 * 64 = 136.5 (top row first).
    # The right one is GL_FLAT: its provoking (last) vertex is blue.
    assert tuple(image[136, 192]) == (0, 0, 255)
    # the left one is GL_SMOOTH: at the centroid each colour is 1/3
    assert np.all(np.abs(image[136, 64].astype(int) - 85) <= 2)


def test_flat_provoking_vertices(tmp_path):
    image = gl_fixed.run_on_mesa(PROGRAMS / "flat_primitives.py", tmp_path / "flat.png")
    # glOrtho(-3, 3, -2, 2) on 256 x 256: column = (x + 3) * 256 / 6, row = (2 - y) * 64
    def at(x, y):
        return tuple(int(c) for c in image[int((2 - y) * 64), int((x + 3) * 256 / 6)])

    def rgb(*c):
        return tuple(round(v * 255) for v in c)

    # cell (2, 1), GL_POLYGON centred at (2, -1): the first vertex's colour, red (1, 0.2, 0.2)
    assert at(2.0, -1.0) == rgb(1.0, 0.2, 0.2)
    # cell (0, 1), GL_QUADS at (-2, -1): the first quad (x -2.8..-2.1, y -1.7..-1.0) takes its
    # 4th vertex's colour, yellow (1, 1, 0.2)
    assert at(-2.45, -1.35) == rgb(1.0, 1.0, 0.2)
    # cell (1, 1), GL_QUAD_STRIP at (0, -1): its first quad (x -0.8..-0.3) takes vertex 4's,
    # yellow, the second (x -0.3..0.2) vertex 6's, cyan (0.2, 1, 1)
    assert at(-0.55, -1.0) == rgb(1.0, 1.0, 0.2)
    assert at(-0.05, -1.0) == rgb(0.2, 1.0, 1.0)


def test_size_override_and_glut_shapes(tmp_path):
    # glut_shapes.py draws freeglut's own solids (the real libglut, without glutInit)
    image = gl_fixed.run_on_mesa(PROGRAMS / "glut_shapes.py", tmp_path / "shapes.png", size=(160, 96))
    assert image.shape == (96, 160, 3)
    # the clear colour (0.12, 0.12, 0.15) in the corner, a lit teapot (not the clear colour) in the middle
    assert tuple(image[0, 0]) == (31, 31, 38)
    assert tuple(image[48, 80]) != (31, 31, 38)


def test_program_without_main_loop_fails(tmp_path):
    prog = tmp_path / "nothing.py"
    prog.write_text("from OpenGL.GLUT import *\nglutInit(sys.argv)\n")
    r = subprocess.run([sys.executable, str(REPO / "benchmarks" / "gl_fixed.py"), str(prog), "-o",
                        str(tmp_path / "x.png")], capture_output=True, text=True, timeout=300)
    assert r.returncode != 0
    assert "without calling glutMainLoop" in r.stderr
    assert not (tmp_path / "x.png").exists()
