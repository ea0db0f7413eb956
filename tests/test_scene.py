"""Scene files: parsing, transforms, per-mesh materials, and the command line over the file."""
import math

import imageio.v3 as iio
import numpy as np
import pytest
from click.testing import CliRunner

import shade
from shade.scene import load_scene, transform
from shade_cli.main import cli
from conftest import MESHES

SCENE = """mode = "gouraud"
size = [48, 36]
ambient = 0.1
[camera]
eye = [0, 0, 6]
target = [0, 0, 0]
fov = 40
[material]
ks = 0
[[lights]]
kind = "dir"
direction = [0, 0, -1]
Il = [1, 0.5, 0.5]
[[lights]]
kind = "spot"
position = [0, 0, 3]
direction = [0, 0, -1]
cutoff = 25
exponent = 2
[[meshes]]
shape = "sphere:2"
scale = 0.5
translate = [-1, 0, 0]
material = { kd = [1, 0, 0] }
[[meshes]]
file = "knot.obj"
scale = [0.2, 0.2, 0.2]
rotate = [90, 0, 0]
translate = [1, 0, 0]
"""


@pytest.fixture
def scene_file(tmp_path):
    (tmp_path / "knot.obj").write_bytes((MESHES / "knot.obj").read_bytes())
    (tmp_path / "s.toml").write_text(SCENE)
    return tmp_path / "s.toml"


def test_transform_is_scale_then_rotate_xyz_then_translate():
    M = transform((2, 1, 1), (90, 0, 90), (0, 0, 5))
    # (1, 0, 0) -> scale (2, 0, 0) -> about x: (2, 0, 0) -> about z by 90: (0, 2, 0) -> + (0, 0, 5)
    assert np.allclose(M @ [1, 0, 0, 1], [0, 2, 5, 1])
    assert np.allclose(M @ [0, 1, 0, 1], [0, 0, 6, 1])  # y -> about x: z; about z: stays z


def test_the_file_parses_into_options_and_meshes(scene_file):
    s = load_scene(scene_file)
    o = s.options
    assert (o["mode"], o["size"], o["ambient"], o["eye"], o["fov"]) == ("gouraud", [48, 36], 0.1, [0, 0, 6], 40)
    assert o["lights"] == [shade.DirectionalLight(direction=(0.0, 0.0, -1.0), Il=(1.0, 0.5, 0.5)),
                           shade.SpotLight(position=(0.0, 0.0, 3.0), direction=(0.0, 0.0, -1.0), cutoff=25.0,
                                           exponent=2.0)]
    assert "ks" not in o  # [material] sits under each mesh's own
    assert s.meshes[0]["material"] == shade.Material(kd=(1.0, 0.0, 0.0), ks=(0.0, 0.0, 0.0))
    assert s.meshes[1]["file"] == str(scene_file.parent / "knot.obj")
    mesh = s.mesh()
    sphere = mesh.vertices[:162]  # sphere:2 first: 162 vertices, radius 0.5 around (-1, 0, 0)
    assert np.allclose(np.linalg.norm(sphere - [-1, 0, 0], axis=1), 0.5)
    knot = shade.load_mesh(MESHES / "knot.obj")
    assert len(mesh.faces) == 320 + len(knot.faces)
    assert np.allclose(mesh.vertices[162:], (transform([0.2] * 3, (90, 0, 0), (1, 0, 0))[:3, :3] @ knot.vertices.T).T
                       + [1, 0, 0])
    options = s.render_options()
    assert options.camera == shade.Camera(eye=(0, 0, 6), target=(0, 0, 0), fov=40) and options.mode == "gouraud"
    assert options.lights == tuple(o["lights"]) and options.size == (48, 36) and options.ambient == (0.1,) * 3


def test_each_mesh_has_its_material(scene_file):
    s = load_scene(scene_file)
    img = shade.render(s.mesh(), s.render_options())
    left = img.color[18, 12]  # the red sphere, lit head-on by Il = (1, .5, .5): kd = (1, 0, 0)
    assert left[1] == left[2] and left[0] > 0.8 and left[1] < 0.2
    assert img.mask[:, 30:].any()  # the knot on the right


def test_the_cli_renders_the_scene_and_its_options_override_the_file(scene_file, tmp_path):
    out = tmp_path / "a.png"
    r = CliRunner().invoke(cli, ["render", "--scene", str(scene_file), "-o", str(out)])
    assert r.exit_code == 0, r.output
    s = load_scene(scene_file)
    assert np.array_equal(iio.imread(out), shade.render(s.mesh(), s.render_options()).to_uint8())
    r = CliRunner().invoke(cli, ["render", "--scene", str(scene_file), "--mode", "flat", "--size", "24x18",
                                 "--kd", "0.5", "-o", str(tmp_path / "b.png")])
    assert r.exit_code == 0
    b = iio.imread(tmp_path / "b.png")
    want = shade.render(s.mesh(), s.render_options(), mode="flat", size=(24, 18),
                        material=shade.Material(kd=0.5)).to_uint8()
    assert b.shape == (18, 24, 3) and np.array_equal(b, want)
    r = CliRunner().invoke(cli, ["render", "--from", str(out), "-o", str(tmp_path / "c.png")])
    assert r.exit_code == 0 and np.array_equal(iio.imread(tmp_path / "c.png"), iio.imread(out))
    assert CliRunner().invoke(cli, ["render", "sphere:1", "--scene", str(scene_file)]).stderr.startswith(
        "Error: give MESH or --scene, not both")


@pytest.mark.parametrize("text, message", [
    ("colour = 1\n[[meshes]]\nshape='cube'\n", "unknown key 'colour'; use mode, flat_at, size,"),
    ("[camera]\nzoom = 2\n[[meshes]]\nshape='cube'\n", "[camera]: unknown key 'zoom'; use eye, target, up"),
    ("[[lights]]\nkind = 'area'\n[[meshes]]\nshape='cube'\n", "[[lights]] 1: kind must be point, dir, spot or "
                                                             "headlight, got 'area'"),
    ("[[meshes]]\nshape='cube'\nfile='x.obj'\n", "[[meshes]] 1: give a file or a shape (one of the two)"),
    ("[[meshes]]\nshape='cube'\nscale=[1, 2]\n", "[[meshes]] 1 scale must be one number or 3 numbers, got [1, 2]"),
    ("mode = 'phong'\n", "has no [[meshes]]; add one with file = \"...\" or shape = \"sphere:3\""),
    ("mode = \n", "cannot read scene"),
    ("lights = 3\n[[meshes]]\nshape='cube'\n", "lights must be [[lights]] tables, got 3"),
    ("[[meshes]]\nshape='blob:3'\n", "[[meshes]] 1: shape must be one of sphere, torus, cube"),
    ("[[lights]]\nkind='spot'\nposition=[0,0,1]\ndirection=[0,0,-1]\ncutoff='wide'\n[[meshes]]\nshape='cube'\n",
     "could not convert string to float: 'wide'"),
    ("[[meshes]]\nshape='cube'\nmaterial={kd='red'}\n", "could not convert string to float: 'red'"),
])
def test_scene_errors_name_the_file_and_what_is_wrong(tmp_path, text, message):
    (tmp_path / "bad.toml").write_text(text)
    with pytest.raises(shade.ShadeError) as e:
        load_scene(tmp_path / "bad.toml")
    assert str(tmp_path / "bad.toml") in str(e.value) and message in str(e.value)
    r = CliRunner().invoke(cli, ["render", "--scene", str(tmp_path / "bad.toml")])
    assert r.exit_code == 1 and message in r.stderr and "Traceback" not in r.stderr


def test_the_example_scene_in_the_repo_renders():
    s = load_scene(MESHES / "scene.toml")
    img = shade.render(s.mesh(), s.render_options(size=(64, 48), ssaa=1))
    assert img.mask.mean() > 0.3 and len(s.meshes) == 3
    assert math.isclose(s.options["ambient"], 0.15)
