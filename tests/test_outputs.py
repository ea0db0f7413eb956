"""Outputs: sRGB, 16-bit PNG, JPEG/WebP, transparency, supersampling, depth and auxiliary buffers."""
import io

import imageio.v3 as iio
import numpy as np
import png
import pytest
import trimesh
from click.testing import CliRunner

import shade
from shade.framebuffer import srgb
from shade_cli.main import cli

CAM = shade.Camera(eye=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0), near=1.0, far=10.0)


@pytest.fixture(scope="module")
def sphere():
    return shade.render("sphere:3", size=(64, 48), camera=CAM)


def read16(path):
    w, h, rows, info = png.Reader(filename=str(path)).asDirect()
    return np.vstack([np.asarray(r, np.uint16) for r in rows]).reshape(h, w, info["planes"]), info


def test_srgb_encoding_is_iec_61966_2_1():
    assert srgb([0.0, 1.0])[0] == 0.0 and srgb([1.0])[0] == pytest.approx(1.0, abs=1e-15)
    assert srgb([0.0031308])[0] == pytest.approx(0.0031308 * 12.92, rel=1e-12)  # 0.04045: the two pieces meet
    assert srgb([0.5])[0] == pytest.approx(1.055 * 0.5 ** (1 / 2.4) - 0.055, rel=1e-15)
    assert srgb([0.001])[0] == pytest.approx(0.01292, rel=1e-12)
    assert np.all(np.diff(srgb(np.linspace(0, 1, 1001))) > 0)


def test_png_8_and_16_bit_linear_and_srgb(tmp_path, sphere):
    I = np.clip(sphere.color.astype(np.float64), 0, 1)
    sphere.save(tmp_path / "s8.png", gamma="srgb")
    assert np.array_equal(iio.imread(tmp_path / "s8.png"), np.floor(255 * srgb(I) + 0.5).astype(np.uint8))
    sphere.save(tmp_path / "l16.png", bit_depth=16)
    got, info = read16(tmp_path / "l16.png")
    assert info["bitdepth"] == 16 and info["planes"] == 3
    assert np.array_equal(got, np.floor(65535 * I + 0.5).astype(np.uint16))
    sphere.save(tmp_path / "s16.png", bit_depth=16, gamma="srgb", transparent=True)
    got, info = read16(tmp_path / "s16.png")
    assert info["planes"] == 4 and np.array_equal(got[..., 3], np.where(sphere.mask, 65535, 0))
    assert np.array_equal(got[..., :3][sphere.mask], np.floor(65535 * srgb(I) + 0.5).astype(np.uint16)[sphere.mask])


def test_transparent_png_has_alpha_coverage_and_no_background(tmp_path):
    opaque = shade.render("sphere:3", size=(64, 48), camera=CAM, background=(0.2, 0.4, 0.6))
    opaque.save(tmp_path / "t.png", transparent=True)
    rgba = iio.imread(tmp_path / "t.png")
    assert rgba.shape == (48, 64, 4)
    assert np.array_equal(rgba[..., 3], np.where(opaque.mask, 255, 0))
    assert (rgba[~opaque.mask, :3] == 0).all()  # the background does not show
    assert np.array_equal(rgba[opaque.mask, :3], opaque.to_uint8()[opaque.mask])


def test_supersampling_is_the_box_filter_of_the_big_render():
    N = 3
    small = shade.render("sphere:2", size=(40, 30), camera=CAM, ssaa=N)
    big = shade.render("sphere:2", size=(40 * N, 30 * N), camera=CAM)
    samples = big.color.astype(np.float64).reshape(30, N, 40, N, 3).swapaxes(1, 2).reshape(30, 40, N * N, 3)
    total = np.zeros((30, 40, 3))
    for k in range(N * N):  # summed in row order, as the kernel does, then divided
        total += samples[:, :, k]
    assert np.array_equal(small.color, (total * (1.0 / (N * N))).astype(np.float32))
    assert np.allclose(small.color, samples.mean(axis=2), atol=1e-7)
    cover = big.mask.reshape(30, N, 40, N).mean(axis=(1, 3))
    assert np.array_equal(small.coverage, cover.astype(np.float32))
    assert np.array_equal(small.mask, cover > 0)
    assert ((small.coverage > 0) & (small.coverage < 1)).sum() > 40  # the silhouette is smoothed
    assert np.array_equal(shade.render("sphere:2", size=(40, 30), camera=CAM, ssaa=1).color,
                          shade.render("sphere:2", size=(40, 30), camera=CAM).color)
    d = big.depth.reshape(30, N, 40, N).min(axis=(1, 3))
    assert np.array_equal(small.depth, d)
    assert small.stats["samples"] == 9 and small.view.width == 40


def test_supersampled_edges_are_the_same_in_every_mode_and_exact_on_a_half_plane():
    covs = [shade.render("sphere:1", mode=m, size=(40, 30), camera=CAM, ssaa=4).coverage
            for m in ("flat", "gouraud", "phong")]
    assert np.array_equal(covs[0], covs[1]) and np.array_equal(covs[0], covs[2])
    # a wall covering x < 0.35 (in the plane z = 0) seen head-on: the boundary column's coverage is
    # the share of sub-sample centres left of the edge
    wall = trimesh.Trimesh([[-5, -5, 0], [0.35, -5, 0], [0.35, 5, 0], [-5, 5, 0]], [[0, 1, 2], [0, 2, 3]], process=False)
    cam = shade.Camera(eye=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0), near=1.0, far=10.0, fov=40)
    img = shade.render(wall, size=(40, 30), camera=cam, ssaa=4)
    view = img.view
    edge_x = (view.clip_from_world @ [0.35, 0, 0, 1])
    xs = (edge_x[0] / edge_x[3] + 1) / 2 * 40  # the edge in pixels
    col = int(xs)
    want = np.mean([(col + (k + 0.5) / 4) < xs for k in range(4)])
    assert np.all(img.coverage[:, col] == np.float32(want)) and 0 < want < 1
    assert np.all(img.coverage[:, :col] == 1) and np.all(img.coverage[:, col + 1:] == 0)


def test_transparent_supersampled_colour_is_straight_alpha(tmp_path):
    bg = (0.2, 0.4, 0.6)
    img = shade.render("sphere:2", size=(40, 30), camera=CAM, ssaa=4, background=bg)
    rgba = img.encoded(transparent=True)
    a = rgba[..., 3:]
    composite = rgba[..., :3] * a + np.asarray(bg) * (1 - a)  # "over" the background gives the opaque image back
    assert np.allclose(composite, img.color, atol=1e-6)
    assert np.array_equal(a[..., 0], img.coverage.astype(np.float64))
    img.save(tmp_path / "t.png", transparent=True)
    assert np.array_equal(iio.imread(tmp_path / "t.png")[..., 3], np.floor(255 * img.coverage.astype(np.float64) + 0.5))


def test_jpeg_and_webp(tmp_path, sphere):
    sphere.save(tmp_path / "s.webp")
    assert np.array_equal(iio.imread(tmp_path / "s.webp"), sphere.to_uint8())  # lossless
    sphere.save(tmp_path / "s.jpg")
    jpg = iio.imread(tmp_path / "s.jpg").astype(int)
    assert jpg.shape == (48, 64, 3) and np.abs(jpg - sphere.to_uint8()).mean() < 2
    sphere.save(tmp_path / "t.webp", transparent=True)
    assert iio.imread(tmp_path / "t.webp").shape == (48, 64, 4)


def test_depth_outputs(tmp_path, sphere):
    sphere.save_depth(tmp_path / "d.npy")
    assert np.array_equal(np.load(tmp_path / "d.npy"), sphere.depth)
    sphere.save_depth(tmp_path / "d.png")
    g = iio.imread(tmp_path / "d.png")
    assert g.dtype == np.uint16 and (g[~sphere.mask] == 65535).all()
    d = sphere.depth[sphere.mask]
    assert g[sphere.mask].min() == 0 and g[sphere.mask].max() == 65534
    assert g[sphere.mask][d.argmin()] == 0
    want = np.floor(65534 * (d.astype(np.float64) - d.min()) / (d.max() - d.min()) + 0.5)
    assert np.array_equal(g[sphere.mask], want)


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_normal_map(mode):
    mesh = shade.load_mesh("sphere:4")
    img = shade.render(mesh, mode=mode, size=(64, 48), camera=CAM, aux="normals")
    n, m = img.normal, img.mask
    assert n.dtype == np.float32 and (n[~m] == 0).all()
    assert np.allclose(np.linalg.norm(n[m], axis=1), 1, atol=1e-6)
    if mode == "flat":
        assert np.array_equal(n[m], mesh.face_normals[img.face[m]].astype(np.float32))
    else:  # the interpolated vertex normal: close to the sphere's radial normal seen head-on
        nz_centre = n[24, 32]
        assert nz_centre[2] > 0.999
        assert (n[m][:, 2] > -0.05).all()  # every visible normal faces the camera (up to the rim)
    assert np.array_equal(img.face, shade.render(mesh, mode=mode, size=(64, 48), camera=CAM).face)


def test_repr_png_for_notebooks(sphere):
    assert np.array_equal(iio.imread(io.BytesIO(sphere._repr_png_()), extension=".png"), sphere.to_uint8())


def test_cli_writes_every_output(tmp_path):
    out = tmp_path / "s.png"
    r = CliRunner().invoke(cli, ["render", "sphere:2", "--size", "40x30", "--ssaa", "2", "--transparent",
                                 "--bit-depth", "16", "--gamma", "srgb", "--depth", str(tmp_path / "d.png"),
                                 "--aux", "normals,faceid", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert r.stdout.split() == [str(out), str(tmp_path / "d.png"), str(tmp_path / "s_normals.png"),
                                str(tmp_path / "s_faceid.npy")]
    img = shade.render("sphere:2", size=(40, 30), ssaa=2, aux="normals")
    got, info = read16(out)
    assert info["planes"] == 4 and np.array_equal(got, img.to_uint16("srgb", transparent=True))
    assert np.array_equal(np.load(tmp_path / "s_faceid.npy"), img.face)
    assert np.array_equal(iio.imread(tmp_path / "s_normals.png")[img.mask],
                          np.floor(127.5 * (img.normal[img.mask] + 1) + 0.5).astype(np.uint8))


@pytest.mark.parametrize("args, message", [
    (["-o", "x.jpg", "--transparent"], "x.jpg: JPEG has no alpha channel; use .png or .webp for a transparent image"),
    (["-o", "x.webp", "--bit-depth", "16"], "x.webp: 16 bits per channel need .png"),
    (["-o", "x.exr", "--gamma", "srgb"], "x.exr: EXR holds float32 linear light; bit depth and gamma apply to .png"),
    (["-o", "x.npy", "--gamma", "srgb"], "x.npy: .npy holds the float32 linear image and its mask; bit depth, gamma "
                                         "and transparency apply to .png, .jpg and .webp"),
    (["--depth", "d.tif"], "Invalid value for '--depth': 'd.tif' must end in .npy or .png"),
    (["--aux", "uv"], "Invalid value for '--aux': 'uv' is not an auxiliary buffer; choose normals, faceid or both"),
    (["--ssaa", "9"], "Invalid value for '--ssaa': 9 is not in the range 1<=x<=8."),
])
def test_cli_refuses_impossible_outputs(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(cli, ["render", "sphere:1", "--size", "8x6", *args])
    assert r.exit_code == 2 and r.stderr.startswith(f"Error: {message}")
    assert list(tmp_path.iterdir()) == []


def test_exr_holds_float_linear_light_and_premultiplied_alpha(tmp_path):
    OpenEXR = pytest.importorskip("OpenEXR")
    img = shade.render("sphere:2", size=(40, 30), camera=CAM, ssaa=2, background=(0.2, 0.4, 0.6))
    img.save(tmp_path / "a.exr")
    with OpenEXR.File(str(tmp_path / "a.exr")) as f:
        assert np.array_equal(f.channels()["RGB"].pixels, img.color)
    img.save(tmp_path / "t.exr", transparent=True)
    with OpenEXR.File(str(tmp_path / "t.exr")) as f:
        rgba = f.channels()["RGBA"].pixels
    a = img.coverage[..., None]
    assert np.array_equal(rgba[..., 3], img.coverage)
    # premultiplied: the colour over the background is rgb + (1 - a) background
    assert np.allclose(rgba[..., :3] + (1 - a) * np.array([0.2, 0.4, 0.6]), img.color, atol=1e-6)
    with pytest.raises(shade.ShadeError, match="EXR holds float32 linear light"):
        img.save(tmp_path / "s.exr", gamma="srgb")


def test_exr_without_the_extra_says_how_to_get_it(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__
    monkeypatch.setattr(builtins, "__import__", lambda name, *a, **k: (_ for _ in ()).throw(ImportError(name))
                        if name == "OpenEXR" else real(name, *a, **k))
    img = shade.render("sphere:1", size=(8, 6))
    with pytest.raises(shade.ShadeError, match=r"^writing \.exr needs OpenEXR: pip install 'shade\[exr\]'"):
        img.save(tmp_path / "a.exr")
    assert list(tmp_path.iterdir()) == []

