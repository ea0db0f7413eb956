"""Scan conversion: the lecture's interpolation formulas, OpenGL's fill rule (llvmpipe's), the z-buffer."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from shade.kernels.raster import FLAT, GOURAUD, PHONG
from conftest import light_args, screen_draw

# A triangle with no horizontal or vertical edge, and distinct vertex intensities.
TRI = np.array([[7.3, 3.1], [28.6, 14.7], [11.2, 27.9]])
RGB = np.array([[1.0, 0.1, 0.2], [0.2, 0.9, 0.3], [0.1, 0.3, 0.8]])


def lecture_spans(xs, ys, I):
    """For each scan-line centre yc, the two edges crossing it, with x4, x5 and
    I4 = ((y4 - y2)/(y1 - y2)) I1 + ((y1 - y4)/(y1 - y2)) I2 on each (the lecture's formula)."""
    out = {}
    for row in range(int(math.floor(ys.min())), int(math.ceil(ys.max())) + 1):
        yc = row + 0.5
        cross = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            y1, y2 = ys[a], ys[b]
            if min(y1, y2) < yc <= max(y1, y2):  # the fill rule's rows (kernels/clip.first_row)
                wa, wb = (yc - y2) / (y1 - y2), (y1 - yc) / (y1 - y2)
                cross.append((wa * xs[a] + wb * xs[b], wa * I[a] + wb * I[b]))
        if len(cross) == 2:
            (x4, I4), (x5, I5) = sorted(cross, key=lambda c: c[0])
            out[row] = (x4, I4, x5, I5)
    return out


def test_gouraud_pixels_follow_the_lecture_formulas():
    r = screen_draw(TRI, [[0, 1, 2]], (36, 32), mode=GOURAUD, attr=RGB)
    xs, ys = r["sx"], r["sy"]
    expected = np.zeros((32, 36, 3))
    covered = np.zeros((32, 36), bool)
    for row, (x4, I4, x5, I5) in lecture_spans(xs, ys, RGB).items():
        for col in range(36):
            xp = col + 0.5
            if x4 <= xp < x5:
                expected[row, col] = ((x5 - xp) / (x5 - x4)) * I4 + ((xp - x4) / (x5 - x4)) * I5
                covered[row, col] = True
    assert covered.sum() > 200
    np.testing.assert_array_equal(r["face"] >= 0, covered)
    np.testing.assert_allclose(r["color"][covered], expected[covered], atol=1e-6)
    # the intensities really vary across the triangle
    assert np.ptp(r["color"][covered][:, 0]) > 0.5


def test_phong_normal_is_interpolated_then_renormalised():
    # With L = (0, 0, 1), kd = 1 and nothing else, a pixel's intensity is the z of its unit normal.
    N = np.array([[0.9, 0.0, 0.44], [-0.5, 0.7, 0.5], [0.0, -0.8, 0.6]])
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    P = np.zeros((3, 3))
    r = screen_draw(TRI, [[0, 1, 2]], (36, 32), mode=PHONG, attr=np.hstack([N, P]), lighting=light_args())
    xs, ys = r["sx"], r["sy"]
    checked = mattered = 0
    for row, (x4, N4, x5, N5) in lecture_spans(xs, ys, N).items():
        for col in range(36):
            xp = col + 0.5
            if x4 <= xp < x5:
                Np = ((x5 - xp) / (x5 - x4)) * N4 + ((xp - x4) / (x5 - x4)) * N5
                unit_z = Np[2] / np.linalg.norm(Np)
                assert abs(r["color"][row, col, 0] - unit_z) < 1e-6
                mattered += abs(unit_z - Np[2]) > 0.01  # where skipping the renormalisation shows
                checked += 1
    assert checked > 200 and mattered > checked // 4


def test_flat_is_one_constant_colour():
    r = screen_draw(TRI, [[0, 1, 2]], (36, 32), mode=FLAT, face_rgb=[[0.25, 0.5, 0.75]])
    m = r["face"] == 0
    assert m.sum() > 200
    np.testing.assert_array_equal(r["color"][m], np.tile(np.float32([0.25, 0.5, 0.75]), (m.sum(), 1)))


def test_axis_aligned_square_on_pixel_boundaries():
    # Edges on pixel boundaries: centres 2.5 .. 5.5 lie inside, 4 x 4 pixels.
    r = screen_draw([[2, 2], [6, 2], [6, 6], [2, 6]], [[0, 1, 2], [0, 2, 3]], (10, 10))
    assert (r["fragments"][2:6, 2:6] == 1).all() and r["fragments"].sum() == 16


def test_edges_through_pixel_centres_follow_opengl_s_rule():
    # Image rows (y down). In GL's y-up window coordinates a centre on a bottom edge is inside and
    # one on a top edge outside: in image rows the square's top edge y = 2.5 leaves row 2 out and
    # its bottom edge y = 6.5 takes row 6 in. A centre on a left edge is inside, on a right edge
    # outside: columns 2 .. 5. (Mesa llvmpipe fills exactly these; test_gl_mesa_coverage.py.)
    r = screen_draw([[2.5, 2.5], [6.5, 2.5], [6.5, 6.5], [2.5, 6.5]], [[0, 1, 2], [0, 2, 3]], (10, 10))
    assert (r["fragments"][3:7, 2:6] == 1).all() and r["fragments"].sum() == 16
    # A right triangle with its hypotenuse x + y = 9 through centres: rows 3 .. 6 (yc = r + 0.5),
    # columns from 2 (left edge x = 2.5, inside) while xc < 9 - yc, i.e. i < 8 - r: 3, 2, 1, 0 pixels.
    f = screen_draw([[2.5, 2.5], [6.5, 2.5], [2.5, 6.5]], [[0, 1, 2]], (10, 10))["fragments"]
    expected = np.zeros((10, 10), np.int32)
    for row in range(3, 7):
        expected[row, 2:8 - row] = 1
    np.testing.assert_array_equal(f, expected)
    # The same triangle wound the other way covers the same pixels.
    np.testing.assert_array_equal(screen_draw([[2.5, 2.5], [2.5, 6.5], [6.5, 2.5]], [[0, 1, 2]], (10, 10))["fragments"],
                                  expected)


def test_positions_snap_to_a_256th_of_a_pixel_before_the_rule_decides():
    # 2.5 + 1/1024 lies within 1/512 of the centre 2.5, so it snaps onto it: the left edge takes
    # column 2 in. 2.5 + 1/256 is a grid point of its own, right of the centre: column 2 stays out.
    # Floating-point noise (100.5 computed as 100.50000000000001) decides nothing either.
    def columns(x0, x1, W=10):
        f = screen_draw([[x0, 1.0], [x1, 1.0], [x1, 9.0], [x0, 9.0]], [[0, 1, 2], [0, 2, 3]], (W, 10))["fragments"]
        return np.flatnonzero(f[5])

    np.testing.assert_array_equal(columns(2.5 + 1 / 1024, 6.5 + 1 / 1024), [2, 3, 4, 5])
    np.testing.assert_array_equal(columns(2.5 + 1 / 256, 6.5 + 1 / 256), [3, 4, 5, 6])
    np.testing.assert_array_equal(columns(2.5 - 1 / 256, 6.5 - 1 / 256), [2, 3, 4, 5])
    x = np.nextafter(100.5, np.inf)  # 100.50000000000001, as a glOrtho transform can make it
    np.testing.assert_array_equal(columns(x, x + 3, W=110), [100, 101, 102])


def _covered_once(xy, faces, lo, hi, size):
    f = screen_draw(xy, faces, size)["fragments"]
    inside = np.zeros(f.shape, bool)
    inside[lo:hi, lo:hi] = True
    assert (f[inside] == 1).all(), f"cracks or double hits: {np.unique(f[inside], return_counts=True)}"
    assert (f[~inside] == 0).all()


@settings(max_examples=40, deadline=None, derandomize=True)
@given(n=st.integers(2, 7), seed=st.integers(0, 2**31 - 1), snap=st.booleans())
def test_triangulated_square_covers_each_pixel_once(n, seed, snap):
    """A square [4, 44]^2 cut into a jittered grid with random diagonals. Interior vertices
    are optionally snapped to pixel centres so that edges pass exactly through centres."""
    rng = np.random.default_rng(seed)
    lo, hi = 4.0, 44.0
    g = np.linspace(lo, hi, n + 1)
    X, Y = np.meshgrid(g, g, indexing="ij")
    step = (hi - lo) / n
    interior = (X > lo) & (X < hi) & (Y > lo) & (Y < hi)
    X = X + interior * rng.uniform(-0.35, 0.35, X.shape) * step
    Y = Y + interior * rng.uniform(-0.35, 0.35, Y.shape) * step
    if snap:
        X = np.where(interior, np.floor(X) + 0.5, X)
        Y = np.where(interior, np.floor(Y) + 0.5, Y)
    xy = np.stack([X.ravel(), Y.ravel()], 1)
    faces = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1
            faces += [[a, b, c], [a, c, d]] if rng.random() < 0.5 else [[a, b, d], [b, c, d]]
    _covered_once(xy, faces, 4, 44, (48, 48))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(k=st.integers(3, 40), seed=st.integers(0, 2**31 - 1))
def test_fan_covers_each_pixel_once(k, seed):
    """A fan around a random centre inside the square, with k random points along its border."""
    rng = np.random.default_rng(seed)
    lo, hi = 4.0, 44.0
    corners = [[lo, lo], [hi, lo], [hi, hi], [lo, hi]]
    border = []
    for s in range(4):
        a, b = np.array(corners[s]), np.array(corners[(s + 1) % 4])
        ts = np.sort(rng.random(rng.integers(0, k // 4 + 1)))
        border += [a] + [a + t * (b - a) for t in ts]
    centre = rng.uniform(lo + 1, hi - 1, 2)
    xy = np.array([centre] + border)
    m = len(border)
    faces = [[0, 1 + i, 1 + (i + 1) % m] for i in range(m)]
    _covered_once(xy, faces, 4, 44, (48, 48))


def test_zbuffer_nearer_wins_and_ties_go_to_the_earlier_triangle():
    xy = [[2, 2], [30, 2], [2, 30], [2, 2], [30, 2], [2, 30]]
    for z_first, z_second, winner in ((0.6, 0.4, 1), (0.4, 0.6, 0), (0.5, 0.5, 0)):
        r = screen_draw(xy, [[0, 1, 2], [3, 4, 5]], (32, 32), z=[z_first] * 3 + [z_second] * 3)
        m = r["fragments"] > 0
        assert (r["fragments"][m] == 2).all()
        assert (r["face"][m] == winner).all()
        assert np.allclose(r["depth"][m], min(z_first, z_second))


def test_zero_area_and_between_centre_triangles_draw_nothing():
    r = screen_draw([[2, 2], [10, 10], [18, 18], [5.1, 5.1], [5.4, 5.1], [5.2, 5.4]],
                    [[0, 1, 2], [3, 4, 5]], (20, 20))
    assert r["fragments"].sum() == 0
    drawn, outside, clipped, culled, degenerate, empty = r["status"]
    assert degenerate == 1 and empty == 1 and drawn == 0


def test_a_render_compiles_only_the_draw_kernels_of_its_modes(tmp_path):
    # one draw kernel per mode, whatever the layout (an argument); Phong's lighting only in the lean
    # variant of light_row that the default scene needs (no spot, no per-light ambient, phong specular)
    import os
    import subprocess
    import sys

    from conftest import MESHES

    code = ("import shade; from shade.kernels.raster import DRAW; from shade.kernels.lighting import LIGHT_ROWS; "
            "shade.render('sphere:2', mode='phong', size=(32, 24), threads=1); "
            f"shade.render({str(MESHES / 'checker_cube.obj')!r}, mode='gouraud', size=(32, 24), threads=1); "
            f"shade.render({str(MESHES / 'checker_cube.obj')!r}, mode='phong', size=(32, 24), threads=1); "
            "print(sorted(key for key, k in DRAW.items() if k.overloads)); "
            "print(sorted(key for key, k in LIGHT_ROWS.items() if k.overloads))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path,
                       env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines() == [repr([(GOURAUD, False), (PHONG, False)]), repr([(True, False)])]


def test_help_and_readme_state_the_fill_rule():
    from pathlib import Path

    from click.testing import CliRunner

    from shade_cli.main import cli

    text = " ".join(CliRunner().invoke(cli, ["--help"]).output.split())
    assert ("positions snapped to 1/256 pixel, then a centre on a bottom or left edge (GL window coordinates, y up) "
            "is inside, on a top or right edge outside") in text
    readme = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())
    assert "snapped to 1/256 of a pixel" in readme and "a centre on a **bottom** edge or a **left** edge is inside" in readme
    assert "rows whose centre yc has y_top < yc <= y_bottom, columns whose centre xc has x_left <= xc < x_right" in readme


def test_the_kernels_mode_constants_come_from_the_one_enum():
    from shade.kernels.raster import MODE_NAMES, NORMAL
    from shade.modes import MODES, Mode
    from shade.options import MODES as OPTION_MODES

    assert OPTION_MODES is MODES == ("flat", "gouraud", "phong") == tuple(m.name.lower() for m in Mode)
    assert (FLAT, GOURAUD, PHONG) == (Mode.FLAT, Mode.GOURAUD, Mode.PHONG) == tuple(MODES.index(m) for m in MODES)
    assert MODE_NAMES[:3] == MODES and MODE_NAMES[NORMAL] == "normal" and NORMAL not in tuple(Mode)
