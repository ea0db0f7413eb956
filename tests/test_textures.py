"""Diffuse textures: bilinear sampling, perspective-correct uv, how each mode applies them."""
import math

import numpy as np
import pytest
import trimesh
from PIL import Image as PILImage

import shade
from shade.kernels import launch
from shade.kernels.lighting import sample_points
from shade.lighting import Material, pack_textures
from conftest import MESHES, SHARED, needs_shared


def sample(texture, uv):
    tex, tinfo = pack_textures([None, texture])  # material 1: the second texture follows the first
    out = np.empty((len(uv), 3))
    launch(sample_points, 1, np.asarray(uv, float), np.ones(len(uv), np.int64), tex, tinfo, out)
    return out


def test_bilinear_sampling_by_hand():
    T = np.zeros((2, 2, 3))  # rows top to bottom: v = 1 is the top row
    T[0, 0], T[0, 1], T[1, 0], T[1, 1] = 0.1, 0.2, 0.3, 0.4
    got = sample(T, [(0.25, 0.75), (0.75, 0.75), (0.25, 0.25), (0.75, 0.25), (0.5, 0.5), (0.5, 0.75), (0.0, 0.75)])
    # texel centres exactly; the middle is the mean of the four; half-way between two; u = 0 wraps around
    assert np.allclose(got[:, 0], [0.1, 0.2, 0.3, 0.4, 0.25, 0.15, 0.15], atol=1e-15)
    assert np.allclose(sample(T, [(1.25, -0.25)]), sample(T, [(0.25, 0.75)]), atol=1e-15)  # repeats
    assert np.array_equal(pack_textures([None])[0], np.ones(3))  # no texture: white, kd kept exactly


def ramp_plane(tmp_path, tilt=True):
    """A plane z = -y (receding from a camera on +z when tilted) with u = x + 1/2, v = y + 1/2
    over [-1/2, 1/2]^2 and a texture whose red channel is u (a ramp across 256 texels)."""
    x = (np.arange(256) + 0.5) / 256
    img = np.zeros((4, 256, 3), np.uint8)
    img[..., 0] = np.round(x * 255).astype(np.uint8)
    PILImage.fromarray(img).save(tmp_path / "ramp.png")
    (tmp_path / "p.mtl").write_text("newmtl r\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nmap_Kd ramp.png\n")
    z = (lambda y: -y) if tilt else (lambda y: 0.0)
    verts = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
    text = "mtllib p.mtl\nusemtl r\n" + "".join(f"v {a} {b} {z(b)}\n" for a, b in verts)
    text += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n"
    (tmp_path / "p.obj").write_text(text)
    return tmp_path / "p.obj", np.round(x * 255) / 255


@pytest.mark.parametrize("interp", ["perspective", "screen"])
def test_uv_is_perspective_correct(tmp_path, interp):
    path, texel_values = ramp_plane(tmp_path)
    cam = shade.Camera(eye=(0.0, 0.2, 1.2), target=(0.0, 0.0, 0.0), near=0.1, far=5.0, fov=60)
    # ka = 0, ks = 0, kd = 1, lit head-on along -N: I = texture(uv) exactly, so red = u (within the ramp's steps)
    N = np.array([0.0, 1.0, 1.0]) / math.sqrt(2)
    img = shade.render(path, mode="phong", size=(64, 64), camera=cam, interp=interp, viewer="infinite",
                       lights=[shade.DirectionalLight(direction=tuple(-N))])
    view = img.view
    inv = np.linalg.inv(view.clip_from_world)
    ys, xs = np.nonzero(img.mask)
    errs = []
    for x, y in zip(xs, ys):  # the exact u where the pixel's ray meets the plane y + z = 0
        ndc = np.array([2 * (x + 0.5) / 64 - 1, 1 - 2 * (y + 0.5) / 64])
        a = inv @ [*ndc, -1, 1]
        b = inv @ [*ndc, 1, 1]
        a, b = a[:3] / a[3], b[:3] / b[3]
        t = -(a[1] + a[2]) / ((b - a)[1] + (b - a)[2])
        u = (a + t * (b - a))[0] + 0.5
        if 2 / 256 < u < 1 - 2 / 256:
            errs.append(img.color[y, x, 0] - u)
    errs = np.abs(errs)
    assert len(errs) > 1000
    if interp == "perspective":
        assert errs.max() < 1.5 / 255  # the 8-bit ramp's own steps, nothing more
    else:
        assert errs.max() > 10 / 255  # screen-space uv bends on a receding plane


def test_the_modes_apply_the_texture_as_documented(tmp_path):
    path, _ = ramp_plane(tmp_path, tilt=False)
    cam = shade.Camera(eye=(0.0, 0.0, 2.0), target=(0.0, 0.0, 0.0), near=0.5, far=5.0)
    kw = dict(size=(48, 48), camera=cam, viewer="infinite", lights=[shade.DirectionalLight(direction=(0, 0, -1))],
              ambient=0.3, material=Material(ka=0.5, kd=0.4, ks=0.2, ns=1))
    # I = min(1, texture (ka Ia + kd N.L) + ks (V.R)^ns) = red: min(1, u (0.15 + 0.4) + 0.2); green, blue: 0.2
    g = shade.render(path, mode="gouraud", **kw)
    p = shade.render(path, mode="phong", **kw)
    f = shade.render(path, mode="flat", **kw)
    m = g.mask
    assert m.sum() > 500
    assert np.allclose(g.color[m], p.color[m], atol=1e-6)  # a plane in a constant light: the same in both
    assert np.allclose(p.color[m][:, 1:], 0.2, atol=1e-6)
    red = p.color[m][:, 0]
    assert red.min() == pytest.approx(0.2 + 0.55 * (0.5 / 255), abs=0.01) and red.max() > 0.2 + 0.55 * 0.9
    mesh = shade.load_mesh(path)
    for k in (0, 1):  # flat: the texture at each triangle's centroid uv
        u = mesh.uv[mesh.faces[k]].mean(axis=0)[0]
        assert np.allclose(f.color[f.face == k][:, 0], 0.2 + 0.55 * np.round((np.floor(u * 256) + 0.5) / 256 * 255)
                           / 255, atol=0.01)


def test_the_sample_checker_cube():
    mesh = shade.load_mesh(MESHES / "checker_cube.obj")
    assert mesh.uv is not None and mesh.materials[0].texture.shape == (128, 128, 3)
    assert len(mesh.vertices) > 8  # corners split where their uv differ
    img = shade.render(mesh, mode="phong", size=(96, 72), camera=shade.Camera(fit=0.05))
    grey = img.color[img.mask].mean(axis=1)
    assert (grey < 0.2).sum() > 300 and (grey > 0.5).sum() > 300  # dark and light squares
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    assert tm.volume > 0 and tm.is_winding_consistent


@needs_shared
def test_the_duck_wears_its_gltf_base_colour_texture():
    mesh = shade.load_mesh(SHARED / "Duck.glb")
    assert mesh.uv is not None and mesh.materials[0].texture.shape == (512, 512, 3)
    for mode in ("flat", "gouraud", "phong"):
        c = shade.render(mesh, mode=mode, size=(64, 48), camera=shade.Camera(fit=0.05)).color
        lit = c[c.sum(axis=2) > 0.5]
        r, g, b = lit.mean(axis=0)
        assert r > 2 * b and g > 2 * b, mode  # yellow, not the white base colour factor
