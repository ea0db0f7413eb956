"""The error view: the exact sphere, the error maps, the heat-map grid, the profile, `shade error`."""
import json
import math

import imageio.v3 as iio
import numpy as np
import pytest
from click.testing import CliRunner

import shade
from shade.render import prepare
from shade.views.error import (INFERNO, MISMATCH_RGB, SERIES_RGB, error_maps, exact_sphere, heatmap, inferno,
                               profile, to8)
from shade_cli.main import cli

SIZE = (120, 90)
AXIS = shade.Camera(eye=(0, 0, 4), target=(0, 0, 0), fov=35, near=1, far=10)
LIGHT = shade.DirectionalLight(direction=(1, -1, -1))  # L = (-1, 1, 1) / sqrt(3)


@pytest.fixture(scope="module")
def maps():
    return error_maps(levels=(1, 2, 3, 4), size=SIZE)


def frame(size, camera=AXIS, **kw):
    f = prepare("sphere:0", mode="phong", size=size, camera=camera, **kw)
    return f.view, f.lighting


def test_the_hit_mask_is_the_analytic_disc():
    # eye on +Z at distance 4: a pixel-centre ray hits the unit sphere when its angle theta to the
    # axis has tan(theta) <= tan(asin(1/4)) = 1/sqrt(15); the ray through NDC (x, y) has
    # tan(theta) = tan(fov/2) sqrt((x aspect)^2 + y^2)
    W, H = 80, 60
    view, lighting = frame((W, H))
    _, hit = exact_sphere(view, lighting)
    xn = 2 * (np.arange(W) + 0.5) / W - 1
    yn = 1 - 2 * (np.arange(H) + 0.5) / H
    X, Y = np.meshgrid(xn * W / H, yn)
    disc = math.tan(math.radians(17.5)) * np.hypot(X, Y) <= 1 / math.sqrt(15)
    np.testing.assert_array_equal(hit, disc)
    assert hit[29:31, 39:41].all() and not hit[0, 0] and not hit[30, 0]
    # the disc's radius in pixels is (1/sqrt 15) / tan(17.5 deg) * H/2 = 24.57; on row 29, 0.5 px above
    # the centre (40, 30), the centres x + 0.5 within sqrt(24.57^2 - 0.25) = 24.56 of 40: x = 15 .. 64
    assert hit[29].sum() == 50 and hit[29, 15] and hit[29, 64] and not hit[29, 14] and not hit[29, 65]


def test_the_centre_pixel_is_the_hand_computed_lighting_formula():
    # W = H odd: the centre pixel's ray runs down -Z and meets the sphere at P = N = V = (0, 0, 1)
    mat = shade.Material(ka=(0.8, 0.8, 0.8), kd=(0.8, 0.4, 0.2), ks=(0.5, 0.5, 0.5), ns=32)
    view, lighting = frame((65, 65), lights=[LIGHT], material=mat, ambient=0.2)
    rgb, hit = exact_sphere(view, lighting)
    NL = 1 / math.sqrt(3)  # R = 2 (N.L) N - L = (1, -1, 1)/sqrt 3, so V.R = 1/sqrt 3 as well
    expect = [0.8 * 0.2 + kd * NL + 0.5 * NL ** 32 for kd in (0.8, 0.4, 0.2)]
    assert hit[32, 32]
    np.testing.assert_allclose(rgb[32, 32], expect, rtol=0, atol=1e-12)
    # a point light on the axis at distance d = 2 with fatt = 1 / (1 + 0.5 d) = 1/2: L = R = V = N
    lamp = shade.PointLight(position=(0, 0, 3), atten=(1, 0.5, 0))
    view, lighting = frame((65, 65), lights=[lamp], material=mat, ambient=0.2)
    rgb, _ = exact_sphere(view, lighting)
    np.testing.assert_allclose(rgb[32, 32], [0.16 + 0.5 * (kd + 0.5) for kd in (0.8, 0.4, 0.2)], atol=1e-12)
    assert rgb[0, 0].tolist() == [0, 0, 0]


def test_the_exact_image_equals_an_independent_numpy_ray_cast():
    # an oblique camera and a wide image: rays by inverting clip_from_world, lighting in numpy
    W, H = 96, 54
    cam = shade.Camera(eye=(1.5, 1.2, 3.0), target=(0.1, 0, 0), fov=40)
    mat = shade.Material(ns=8)
    view, lighting = frame((W, H), camera=cam, lights=[LIGHT], material=mat)
    rgb, hit = exact_sphere(view, lighting)
    X, Y = np.meshgrid(2 * (np.arange(W) + 0.5) / W - 1, 1 - 2 * (np.arange(H) + 0.5) / H)
    far = np.stack([X, Y, np.ones_like(X), np.ones_like(X)], -1) @ np.linalg.inv(view.clip_from_world).T
    d = far[..., :3] / far[..., 3:] - view.eye
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    e = view.eye
    b = d @ e
    disc = b * b - (e @ e - 1)
    assert (hit == (disc >= 0)).all() and 0.1 * W * H < hit.sum() < 0.9 * W * H
    P = e + d * (-b - np.sqrt(np.maximum(disc, 0)))[..., None]
    N, L = P, np.array([-1, 1, 1]) / math.sqrt(3)
    V = (e - P) / np.linalg.norm(e - P, axis=-1, keepdims=True)
    NL = N @ L
    R = 2 * NL[..., None] * N - L
    I = 0.8 * 0.2 + 0.8 * np.maximum(NL, 0) + np.where(NL > 0, 0.5 * np.maximum((R * V).sum(-1), 0) ** 8, 0)
    np.testing.assert_allclose(rgb[hit], np.repeat(np.clip(I, 0, 1)[hit][:, None], 3, 1), atol=1e-12)


def test_one_camera_framed_on_the_unit_ball_for_every_cell(maps):
    assert maps.view.width == 120 and maps.view.height == 90
    assert math.isclose(np.linalg.norm(maps.view.eye), 1.1 / math.sin(math.radians(17.5)))
    for c in maps.cells.values():
        np.testing.assert_array_equal(c.image.view.clip_from_world, maps.view.clip_from_world)
    assert [c.faces for c in maps.cells.values()] == [20 * 4 ** k for k in (1, 2, 3, 4) for _ in range(3)]


def test_the_error_numbers_are_what_they_say(maps):
    for c in maps.cells.values():
        both = c.image.mask & maps.hit
        assert (c.both == both).all() and (c.mismatch == (c.image.mask != maps.hit)).all()
        diff = c.image.color.astype(np.float64) - maps.exact
        np.testing.assert_array_equal(c.error[both], np.abs(diff[both]).max(-1))
        assert (c.error[~both] == 0).all() and c.max_error == c.error.max()
        assert math.isclose(c.rms, math.sqrt(np.mean(diff[both] ** 2)))
        assert math.isclose(c.psnr, -20 * math.log10(c.rms))
        assert c.row()["mismatched_pixels"] == (c.image.mask != maps.hit).sum()
    assert maps.max_error == max(c.max_error for c in maps.cells.values())
    # the polyhedron is inscribed: its silhouette lies inside the disc, closer with every level
    for k in maps.levels:
        assert (maps.cell(k, "phong").image.mask & ~maps.hit).sum() == 0
    miss = [maps.cell(k, "flat").mismatch.sum() for k in maps.levels]
    assert all(b < a for a, b in zip(miss, miss[1:])), miss


def test_errors_fall_with_the_level_and_phong_beats_gouraud_beats_flat(maps):
    rms = {m: [maps.cell(k, m).rms for k in maps.levels] for m in maps.modes}
    # measured at 120x90: flat .078 .041 .022 .011; gouraud .037 .020 .0071 .0037; phong .021 .0078 .0028 .0010
    for m in maps.modes:
        assert all(b < a for a, b in zip(rms[m], rms[m][1:])), (m, rms[m])
    assert rms["phong"][-1] < 0.002 and rms["phong"][0] > 0.01
    for k in range(4):
        assert rms["phong"][k] < rms["gouraud"][k] < rms["flat"][k], k
    assert maps.cell(4, "phong").max_error < 0.03 < maps.cell(4, "gouraud").max_error


def test_the_inferno_colormap():
    np.testing.assert_array_equal(inferno(0.0), INFERNO[0])
    np.testing.assert_array_equal(inferno([1.0, 7.0]), [INFERNO[-1]] * 2)
    np.testing.assert_allclose(inferno(0.05), (INFERNO[0] + INFERNO[1]) / 2)
    lum = inferno(np.linspace(0, 1, 50)) @ [0.2126, 0.7152, 0.0722]
    assert (np.diff(lum) > 0).all()  # perceptual: brightness rises monotonically


@pytest.mark.parametrize("scale", [None, 0.02])
def test_the_heatmap_cells_are_the_colormap_of_the_error_maps(maps, scale):
    hm = heatmap(maps, scale)
    top = maps.max_error if scale is None else scale
    assert hm.scale == top and len(hm.boxes) == 12
    W, H = SIZE
    grey = to8(MISMATCH_RGB)
    assert grey.tolist() == [128, 128, 128]
    for (k, m), (x0, y0) in hm.boxes.items():
        c = maps.cell(k, m)
        expect = np.full((H, W, 3), 255, np.uint8)  # white outside both: zero error (black) never looks empty
        expect[c.both] = to8(inferno(c.error[c.both] / top))
        expect[c.mismatch] = grey
        np.testing.assert_array_equal(hm.rgb[y0:y0 + H, x0:x0 + W], expect, err_msg=f"{k} {m}")
    x0, y0 = hm.boxes[(1, "flat")]
    assert hm.rgb[y0:y0 + H, x0:x0 + W].reshape(-1, 3).tolist().count(to8(INFERNO[-1]).tolist()) >= 1
    assert tuple(hm.rgb[0, 0]) == (255, 255, 255)  # the figure around the cells; labels drawn on it


def test_the_profile_plots_the_rendered_row_and_shows_where_mach_bands_come_from(maps):
    row, level = 36, 1
    p = profile(maps, row, level)
    assert p.row == row and p.level == level and set(p.I) == {"exact", "flat", "gouraud", "phong"}
    for m in maps.modes:
        img = maps.cell(level, m).image
        expect = np.where(img.mask[row], img.color[row].astype(np.float64).mean(-1), np.nan)
        np.testing.assert_array_equal(p.I[m], expect)
        np.testing.assert_array_equal(p.dI[m], expect[1:] - expect[:-1])
    np.testing.assert_array_equal(p.I["exact"], np.where(maps.hit[row], maps.exact[row].mean(-1), np.nan))
    face = maps.cell(level, "flat").image.face[row]
    inside = (face[1:] == face[:-1]) & (face[:-1] >= 0)
    assert len(p.edges) >= 5 and not inside[p.edges].any()
    # flat: constant on each face, the intensity itself steps at edges
    assert (p.dI["flat"][inside] == 0).all() and (np.abs(p.dI["flat"][p.edges]) > 0.01).sum() >= 3

    # Gouraud: the slope dI is (nearly) constant within a face and jumps at edges; Phong's much less
    def jumps(name):
        d2 = np.abs(np.diff(p.dI[name]))  # d2[j] spans I[j .. j+2]
        at = np.zeros(len(d2), bool)
        at[np.clip(p.edges - 1, 0, None)] = at[np.minimum(p.edges, len(d2) - 1)] = True
        ok = np.isfinite(d2)
        return d2[at & ok].mean() / d2[~at & ok].mean()

    # measured at row 36, level 1: gouraud 32, phong 1.5
    assert jumps("gouraud") > 10 > 3 > jumps("phong")
    # the picture: two panels on white, every series drawn in its colour
    assert p.rgb.dtype == np.uint8 and p.rgb.shape[0] > 400 and p.rgb.shape[1] >= 480
    colours = set(map(tuple, p.rgb.reshape(-1, 3)))
    assert all(SERIES_RGB[n] in colours for n in p.I)


def test_library_errors():
    with pytest.raises(shade.ShadeError, match="^give at least one sphere level$"):
        error_maps(levels=())
    with pytest.raises(shade.ShadeError, match=r"^sphere level 10 is not a whole number from 0 to 9 "):
        error_maps(levels=(1, 10))
    with pytest.raises(shade.ShadeError, match="^unknown mode 'toon'; choose from flat, gouraud, phong$"):
        error_maps(modes=("flat", "toon"))
    with pytest.raises(shade.ShadeError, match="^error_maps sets mode itself"):
        error_maps(mode="flat")
    small = error_maps(levels=(1,), size=(40, 30))
    with pytest.raises(shade.ShadeError, match=r"^profile row 30 is outside the 40x30 cells; choose a row from 0 "
                                               r"to 29$"):
        profile(small, 30)
    with pytest.raises(shade.ShadeError, match=r"^profile row 0 misses the sphere; choose a row from 1 to 28$"):
        profile(small, 0)
    with pytest.raises(shade.ShadeError, match=r"^profile level 2 is not among the levels rendered \(1\)$"):
        profile(small, 15, level=2)


def run(*args):
    return CliRunner().invoke(cli, ["error", *map(str, args)])


def test_the_cli_table_and_files_are_the_librarys(tmp_path, maps):
    out = tmp_path / "e.png"
    r = run("--size", "120x90", "-o", out, "--profile", 36, "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["rows"] == maps.rows()
    assert doc["files"] == [str(out), str(tmp_path / "e_profile.png")]
    assert doc["scale"] == maps.max_error and doc["size"] == [120, 90]
    np.testing.assert_array_equal(iio.imread(out), heatmap(maps).rgb)
    np.testing.assert_array_equal(iio.imread(tmp_path / "e_profile.png"), profile(maps, 36).rgb)
    assert doc["camera"]["eye"] == maps.view.eye.tolist()

    r = run("--size", "120x90", "-o", out, "--levels", "2,4", "--modes", "phong,flat")
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["level", "faces", "mode", "PSNR", "dB", "RMS", "max", "err", "mismatch", "px"]
    assert lines[-1] == str(out) and len(lines) == 6
    for line, (k, m) in zip(lines[1:5], [(2, "phong"), (2, "flat"), (4, "phong"), (4, "flat")]):
        c = maps.cell(k, m)
        assert line.split() == [str(k), str(c.faces), m, f"{c.psnr:.2f}", f"{c.rms:.6f}", f"{c.max_error:.6f}",
                                str(c.mismatch.sum())]
    assert "colour scale 0 .. " in r.stderr


def test_cli_options_reach_the_library(tmp_path):
    args = dict(levels=(1,), size=(60, 45))
    r = run("--levels", 1, "--size", "60x45", "-o", tmp_path / "a.png", "--json", "--normals", "file", "--ns", 8,
            "--light", "point:3,3,3", "--eye", "0,0,5")
    assert r.exit_code == 0, r.output
    lib = error_maps(**args, normals="file", material=shade.Material(ns=8), lights=[shade.PointLight((3, 3, 3))],
                     camera=shade.Camera(eye=(0, 0, 5)))
    assert json.loads(r.stdout)["rows"] == lib.rows()
    assert lib.rows() != error_maps(**args).rows()


@pytest.mark.parametrize("args, code, message", [
    (["--levels", "1,x"], 2,
     "Error: Invalid value for '--levels': '1,x' is not a comma-separated list of whole numbers, e.g. 1,2,3,4"),
    (["--levels", "1,12"], 2,
     "Error: Invalid value for '--levels': level 12 is outside 0..9 (sphere:K has 20 * 4^K faces)"),
    (["--levels", "2,2"], 2, "Error: Invalid value for '--levels': level 2 is listed twice"),
    (["--modes", "flat,toon"], 2, "Error: Invalid value for '--modes': unknown mode 'toon'; choose from flat, "
                                  "gouraud, phong"),
    (["--size", "80x60", "--profile", "60"], 2,
     "Error: Invalid value for '--profile': row 60 is outside the 80x60 cells; choose a row from 0 to 59"),
    (["--levels", "1,2", "--profile", "5", "--profile-level", "3"], 2,
     "Error: Invalid value for '--profile-level': level 3 is not among --levels 1,2"),
    (["-o", "e.jpg"], 2, "Error: Invalid value for '-o' / '--output': 'e.jpg' must end in .png"),
    (["--scale", "0"], 2, "Error: Invalid value for '--scale': 0 is not in (0, inf]"),
    (["-o", "no/such/e.png"], 1, "Error: output folder does not exist: "),
    (["--size", "80x60", "--profile", "1"], 1,
     "Error: profile row 1 misses the sphere; choose a row from 3 to 56"),
    (["--eye", "0,0,-3", "--target", "0,0,-10"], 1,
     "Error: the sphere covers no pixel centre of the 200x150 view; check --eye, --target, --fov, --near and --far"),
])
def test_errors_are_one_line_and_write_nothing(tmp_path, monkeypatch, args, code, message):
    monkeypatch.chdir(tmp_path)
    r = run("--levels", "1", *args)
    assert r.exit_code == code, r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), r.stderr
    assert r.stdout == "" and list(tmp_path.iterdir()) == []


def test_help_teaches():
    r = CliRunner().invoke(cli, ["error", "--help"])
    assert r.exit_code == 0
    for words in ("|I - I_exact|", "Mach bands", "first difference", "PSNR = 20 log10(1/RMS)", "Examples:",
                  "shade error --profile 60", "<output stem>_profile.png", "--light"):
        assert words in " ".join(r.output.split()), words


def test_error_maps_refuse_supersampling():
    from shade.views.error import error_maps

    with pytest.raises(shade.ShadeError) as e:
        error_maps(levels=(0,), size=(8, 6), ssaa=2)
    assert str(e.value) == "error_maps compares each pixel centre's colour with the exact sphere's; it takes ssaa=1"
