"""The comparison grid (shade/views/compare.py, `shade compare`): every cell is exactly the
individually rendered image with the one shared camera, labelled with its mode and face count."""
import numpy as np
import pytest
from click.testing import CliRunner

import shade
from shade.camera import resolve
from shade.views.compare import compare, level_mesh
from shade.views.overlay import overlay
from shade_cli.main import cli
from conftest import MESHES

KNOT = str(MESHES / "knot.obj")
CELL = (48, 36)


def fixed_camera(source, size=CELL):
    """The camera the grid must use: resolved once from the mesh as given."""
    v = resolve(shade.Camera(), shade.load_mesh(source).bounds, *size)
    return shade.Camera(eye=tuple(v.eye), target=tuple(v.target), up=tuple(v.up), fov=v.fov, near=v.near, far=v.far)


def test_cells_are_the_individual_renders_and_counts_are_the_faces():
    g = compare("sphere:1", levels=(1, 0.25, 4), size=CELL)
    cam = fixed_camera("sphere:1")
    assert [c.faces for c in g.cells] == [80] * 4 + [20] * 4 + [320] * 4  # flat twice: centroid and vertex
    assert [m.faces.shape[0] for m in g.meshes] == [80, 20, 320]
    for c in g.cells:
        k = {1: 1, 0.25: 0, 4: 2}[c.level]
        name = "flat (vertex)" if c.flat_at == "vertex" else c.mode
        assert c.faces == 20 * 4 ** k and c.label == f"{name} · {20 * 4 ** k} tris" and c.source in ("as given",
                                                                                                   f"sphere:{k}")
        want = shade.render(shade.load_mesh(f"sphere:{k}"), mode=c.mode, flat_at=c.flat_at, size=CELL,
                            camera=cam).to_uint8()
        x, y, w, h = c.rect
        assert (w, h) == CELL
        assert np.array_equal(c.image, want) and np.array_equal(g.picture[y:y + h, x:x + w], want)
    # columns in the order of the modes, rows in the order of the levels, aligned
    assert [(c.mode, c.flat_at) for c in g.cells[:4]] == [("flat", "centroid"), ("flat", "vertex"),
                                                          ("gouraud", "centroid"), ("phong", "centroid")]
    assert len({c.rect[0] for c in g.cells}) == 4 and len({c.rect[1] for c in g.cells}) == 3
    # the label strip under each cell is dark with white text
    x, y, w, h = g.cells[0].rect
    strip = g.picture[y + h:g.cells[4].rect[1] - 4, x:x + w]
    assert strip.max() > 200 and np.median(strip) < 40


def test_sphere3_levels():
    g = compare("sphere:3", modes=("flat",), levels="1,0.25,4", size=(24, 18))
    assert [c.faces for c in g.cells] == [1280, 1280, 320, 320, 5120, 5120]
    assert [c.label for c in g.cells] == [f"{name} · {n} tris" for n in (1280, 320, 5120)
                                          for name in ("flat", "flat (vertex)")]


def test_file_levels_decimate_and_subdivide():
    knot = shade.load_mesh(KNOT)
    for f in (0.25, 0.1):
        m, how = level_mesh(KNOT, knot, f)
        assert how == "quadric decimation"
        assert abs(len(m.faces) - f * len(knot.faces)) <= 0.05 * f * len(knot.faces)
    cube = shade.load_mesh(str(MESHES / "cube.obj"))
    m, how = level_mesh(str(MESHES / "cube.obj"), cube, 16)
    assert (len(m.faces), how) == (12 * 16, "2 Loop subdivision passes")
    m, how = level_mesh("cube", shade.load_mesh("cube"), 5)  # no finer cube shape: Loop, round(log4 5) = 1
    assert (len(m.faces), how) == (48, "1 Loop subdivision pass")


def test_every_cell_uses_the_camera_of_the_mesh_as_given():
    g = compare(KNOT, modes=("gouraud",), levels=(1, 0.1), size=CELL)
    coarse = g.meshes[1]
    assert not np.array_equal(coarse.bounds, g.meshes[0].bounds)  # decimation moved the box
    cam = fixed_camera(KNOT)
    assert np.array_equal(g.view.eye, cam.eye) and np.array_equal(g.view.target, cam.target)
    want = shade.render(coarse, mode="gouraud", size=CELL, camera=cam)
    assert np.array_equal(want.view.clip_from_world, g.view.clip_from_world)
    assert np.array_equal(g.cells[1].image, want.to_uint8())
    own = shade.render(coarse, mode="gouraud", size=CELL).to_uint8()  # framed on its own box: elsewhere
    assert not np.array_equal(g.cells[1].image, own)


def test_overlay_on_every_cell():
    g = compare("sphere:1", modes=("flat", "phong"), levels=(1, 0.25), size=CELL, overlay=["edges"])
    cam = fixed_camera("sphere:1")
    for c in g.cells:
        m = g.meshes[0 if c.level == 1 else 1]
        want = overlay(shade.render(m, mode=c.mode, flat_at=c.flat_at, size=CELL, camera=cam), m,
                       ["edges"]).to_uint8()
        assert np.array_equal(c.image, want)


@pytest.mark.parametrize("levels, message", [
    ("1,x", "level 'x' is not a number; use face-count factors such as 1,0.25,4"),
    ("0", "level 0 must be a positive face-count factor (1 = the mesh as given, 0.25 = a quarter of the faces, "
          "4 = four times as many)"),
    ("1,-2", "level -2 must be a positive face-count factor (1 = the mesh as given, 0.25 = a quarter of the "
             "faces, 4 = four times as many)"),
    ("", "no levels given; use face-count factors such as 1,0.25"),
    ("1,2", "level 2 is not a power of 4: a finer level is one or more subdivision passes, each with 4 times the "
            "faces (4, 16, 64 ...)"),
    ("1,0.25,1", "level 1 is listed twice"),
])
def test_bad_levels_are_usage_errors(levels, message):
    r = CliRunner().invoke(cli, ["compare", "cube", "--levels", levels], prog_name="shade")
    assert r.exit_code == 2
    assert r.stderr == f"Error: Invalid value for '--levels': {message} (see 'shade compare --help')\n"
    with pytest.raises(shade.ShadeError) as e:
        compare("cube", levels=levels)
    assert str(e.value) == message


@pytest.mark.parametrize("mesh, levels, message", [
    ("cube", "1e-3", "level 0.001 of a 12-face mesh asks for no faces at all; use a level of at least 0.0833"),
    ("cube", "1048576", "level 1.04858e+06 means 10 Loop subdivision passes of 12 faces, 12582912 faces, over the "
                        "cap of 5000000; choose a smaller level"),
    (KNOT, "0.5", None),
])
def test_levels_that_cannot_be_made(tmp_path, mesh, levels, message):
    args = ["compare", mesh, "--levels", levels, "--size", "16x12", "-o", str(tmp_path / "g.png")]
    if message is None:  # a file has no stored normals to keep at a decimated level
        args += ["--normals", "file"]
        message = ("level 0.5 is made by quadric decimation, which leaves no normals from the file; "
                   "use --normals mean, area or angle")
    r = CliRunner().invoke(cli, args)
    assert (r.exit_code, r.stderr, r.stdout) == (1, f"Error: {message}\n", "")
    assert not (tmp_path / "g.png").exists()


def test_cli_writes_the_grid_and_prints_its_path(tmp_path, monkeypatch):
    import imageio.v3 as iio

    out = tmp_path / "grid.png"
    r = CliRunner().invoke(cli, ["compare", "sphere:1", "--modes", "gouraud,phong", "--levels", "1,4",
                                 "--size", "48x36", "--ks", "0", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert r.stdout == f"{out}\n"
    assert "cell 4/4: phong · 320 tris" in r.stderr
    want = compare("sphere:1", modes=("gouraud", "phong"), levels=(1, 4), size=CELL,
                   material=shade.Material(ks=(0, 0, 0)))
    assert np.array_equal(iio.imread(out), want.picture)
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(cli, ["compare", "torus:8,4", "--levels", "1", "--size", "32x24"])
    assert r.exit_code == 0, r.output
    assert r.stdout == "torus-8-4_compare.png\n" and (tmp_path / "torus-8-4_compare.png").is_file()
    r = CliRunner().invoke(cli, ["compare", "cube", "-o", "g.npy"])
    assert r.exit_code == 2 and "'g.npy' must end in .png" in r.stderr
