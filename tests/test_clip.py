"""Clipping: triangles crossing the near and far planes and the guard band draw exactly their
visible part, checked against an independent ray cast of the same triangle."""
import math

import numpy as np
import pytest
import trimesh

import shade
from shade.camera import Camera
from conftest import MESHES

W, H = 64, 48
FOV = 60.0


def rays(width=W, height=H, fov=FOV):
    """Unit directions through the pixel centres of a camera at the origin looking down -z."""
    t = math.tan(math.radians(fov) / 2)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * t * width / height
    y = (1 - (np.arange(height) + 0.5) / height * 2) * t
    X, Y = np.meshgrid(x, y)
    d = np.stack([X, Y, -np.ones_like(X)], -1)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def ray_cast_triangle(tri, near, far):
    """Coverage of one triangle: the ray hits it at eye depth -z between near and far."""
    a, b, c = (np.asarray(v, float) for v in tri)
    n = np.cross(b - a, c - a)
    d = rays()
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a @ n) / (d @ n)
    P = d * t[..., None]
    inside = t > 0
    for p, q in ((a, b), (b, c), (c, a)):
        inside &= (np.cross(q - p, P - p) @ n) >= 0
    return inside & (-P[..., 2] >= near) & (-P[..., 2] <= far)


def render_triangle(tri, near, far, **kw):
    mesh = trimesh.Trimesh(np.asarray(tri, float), [[0, 1, 2]], process=False)
    cam = Camera(eye=(0, 0, 0), target=(0, 0, -1), fov=FOV, near=near, far=far)
    return shade.render(mesh, size=(W, H), camera=cam, **kw)


@pytest.mark.parametrize("tri, near, far", [
    ([(-4, -1, 3), (4, -1, 3), (0, -1, -30)], 0.5, 50.0),       # floor reaching behind the eye
    ([(0, -1, 3), (6, -1, -40), (-6, -1, -40)], 0.5, 20.0),     # and past the far plane
    ([(-1, 2, 5), (1, -2, -1.5), (2, 1, -3)], 1.0, 50.0),       # leaning through the near plane
    ([(-3e5, -1e5, -5), (3e5, -1e5, -5), (0, 3e5, -5)], 0.5, 50.0),  # far beyond the guard band
    ([(-3e5, -1, 50), (3e5, -1, 50), (0, -1, -3e5)], 0.5, 1e6),      # and behind the eye too
])
def test_clipped_triangle_covers_exactly_its_visible_part(tri, near, far):
    img = render_triangle(tri, near, far)
    expected = ray_cast_triangle(tri, near, far)
    assert expected.sum() > 50
    mismatch = img.mask != expected
    assert mismatch.sum() <= 2, f"{mismatch.sum()} pixels differ"
    assert np.isfinite(img.depth[img.mask]).all()
    assert (img.depth[img.mask] >= 0).all() and (img.depth[img.mask] <= 1).all()
    assert img.stats["clipped"] == 1 and (img.fragments <= 1).all()


def test_a_floor_behind_the_eye_never_wraps_into_the_sky():
    img = render_triangle([(-4, -1, 3), (4, -1, 3), (0, -1, -30)], 0.5, 50.0)
    assert not img.mask[: H // 2].any()  # the floor is below the horizon only
    assert img.mask[-1].all()            # and it reaches the bottom row


def test_depth_of_a_huge_wall_is_the_analytic_window_depth():
    img = render_triangle([(-3e5, -1e5, -5), (3e5, -1e5, -5), (0, 3e5, -5)], 0.5, 50.0)
    assert img.mask.all()
    n, f = 0.5, 50.0
    z_ndc = ((f + n) / (n - f) * -5 + 2 * f * n / (n - f)) / 5
    np.testing.assert_allclose(img.depth, (z_ndc + 1) / 2, rtol=1e-6)


def test_everything_behind_the_camera_gives_an_empty_image():
    img = render_triangle([(-1, 0, 2), (1, 0, 2), (0, 1, 2)], 0.5, 50.0)
    assert not img.mask.any() and img.stats["outside"] == 1
    assert np.isinf(img.depth).all() and (img.face == -1).all()


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_camera_inside_a_closed_mesh_sees_it_all_around(mode):
    cam = Camera(eye=(0, 0, 0), target=(0, 0, -1), near=0.01, far=10)
    img = shade.render(MESHES / "sphere_fine.obj", mode=mode, size=(W, H), camera=cam, two_sided=True)
    assert img.mask.all()
    assert img.color.max() > 0.3  # lit from inside with the normals flipped toward the eye
