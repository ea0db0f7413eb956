"""Shared test helpers: paths, and driving the scan converter with screen-space polygons."""
from pathlib import Path

import numpy as np
import pytest

import shade.lighting

from shade.clip import setup
from shade.kernels.clip import CULL_NONE
from shade.kernels.raster import NORMAL
from shade.lighting import LIGHT, Lighting, Lights, pack_textures, plain_materials
from shade.raster import draw
from shade.vertex import MODES, NORMAL_MAP, Layout

REPO = Path(__file__).resolve().parents[1]
MESHES = REPO / "meshes"
SHARED = REPO.parent / "shared" / "meshes"

needs_shared = pytest.mark.skipif(not SHARED.is_dir(), reason="../shared/meshes is not present")


def run(*args):
    """The `shade` command in this process (click's runner): each argument as text."""
    from click.testing import CliRunner

    from shade_cli.main import cli

    return CliRunner().invoke(cli, [str(a) for a in args])


def write_obj(path, vertices, faces):
    """An OBJ of the vertices and (0-based) faces, at full float64 precision."""
    with open(path, "w") as f:
        f.writelines("v %.17g %.17g %.17g\n" % tuple(v) for v in vertices)
        f.writelines("f %d %d %d\n" % tuple(t) for t in np.asarray(faces) + 1)
    return path


@pytest.fixture
def tree(tmp_path):
    """A folder of inputs for shade batch: cube.obj, sub/ball.obj (80 faces), a broken bad.obj and a
    notes.txt that is not a mesh."""
    import shutil

    src = tmp_path / "in"
    (src / "sub").mkdir(parents=True)
    shutil.copy(MESHES / "cube.obj", src / "cube.obj")
    shutil.copy(MESHES / "sphere_coarse.obj", src / "sub" / "ball.obj")
    (src / "bad.obj").write_text("not a mesh\n")
    (src / "notes.txt").write_text("ignored\n")
    return src


@pytest.fixture(autouse=True)
def _bugs_raise(monkeypatch):
    """A bug in shade (an exception that is not a ShadeError) reaches the test as itself, not as
    the CLI's one-line 'internal error' (tests of that line delete the variable)."""
    monkeypatch.setenv("SHADE_TRACEBACK", "1")


def light_args(L=(0.0, 0.0, 1.0), ka=0.0, kd=1.0, ks=0.0, ns=1.0, Ia=0.0):
    """The lighting for the kernels: one white directional light toward L (the distant viewer
    V = +z); one material. Returns (the material's ka kd ks ns, Lights); clip_draw gives every
    face this material."""
    table = np.zeros(1, LIGHT)
    table["kind"] = shade.lighting.DIRECTIONAL
    table["direction"][0] = -np.asarray(L) / np.linalg.norm(L)  # the way the light travels
    table["Il"] = table["Isl"] = 1.0
    g = lambda v: np.full(3, float(v))  # noqa: E731
    return (g(ka), g(kd), g(ks), float(ns)), Lights(table, g(Ia), np.array([0.0, 0.0, 10.0]), np.array([0.0, 0.0, 1.0]),
                                                    False, True, False)


def clip_draw(C, faces, W, H, mode, attr, face_rgb, lighting, perspective=True, workers=2, texture=None,
              varying=False):
    """Clip-space vertices C through the real setup and draw stages into fresh W x H buffers.
    The attributes are laid out for the mode (vertex.Layout) with uv when a `texture` (float
    h x w x 3, material 0's) is given and kd when `varying`. Returns (setup, (color, depth, face,
    fragments, mask), covered pixels, fragments)."""
    s = setup(C, faces, attr, perspective, CULL_NONE, W, H, workers)
    out = (np.empty((H, W, 3), np.float32), np.empty((H, W), np.float32), np.empty((H, W), np.int32),
           np.empty((H, W), np.int32), np.empty((H, W), np.bool_))
    (ka, kd, ks, ns), lights = lighting
    n = len(C)
    tex, tinfo = pack_textures([texture])
    materials = plain_materials(ka[None], ks[None], np.array([ns]), np.zeros(len(faces), np.int64), np.tile(kd, (len(faces), 1)),
                          np.zeros(n, np.int64), np.tile(kd, (n, 1)), varying, tex, tinfo)
    layout = NORMAL_MAP if mode == NORMAL else Layout.of(MODES[mode], texture is not None, varying)
    pixels, fragments, _ = draw(mode, layout, workers, s, faces, face_rgb, Lighting(materials, lights), np.zeros(3),
                                *out)
    return s, out, pixels, fragments


def screen_draw(xy, faces, size, mode=0, z=None, attr=None, face_rgb=None, lighting=None):
    """Scan-convert triangles given in screen coordinates (pixels, y down) through the real
    setup and scan-line (draw) stages, with w = 1. Returns the buffers and the
    screen vertices the kernels actually used."""
    W, H = size
    xy = np.asarray(xy, dtype=np.float64)
    n = len(xy)
    z = np.full(n, 0.5) if z is None else np.asarray(z, dtype=np.float64)
    C = np.empty((n, 4))
    C[:, 0] = 2.0 * xy[:, 0] / W - 1.0
    C[:, 1] = 1.0 - 2.0 * xy[:, 1] / H
    C[:, 2] = 2.0 * z - 1.0
    C[:, 3] = 1.0
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    attr = np.empty((n, 0)) if attr is None else np.ascontiguousarray(attr, dtype=np.float64)
    face_rgb = np.zeros((len(faces), 3)) if face_rgb is None else np.asarray(face_rgb, dtype=np.float64)
    s, (color, depth, face, frags, mask), pixels, fragments = clip_draw(C, faces, W, H, mode, attr, face_rgb,
                                                                       lighting or light_args())
    assert (mask == (face >= 0)).all() and pixels == mask.sum() and fragments == frags.sum()
    return dict(color=color, depth=depth, face=face, fragments=frags, sx=s.sx, sy=s.sy,
                status=np.bincount(s.status, minlength=6))
