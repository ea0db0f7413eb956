"""Camera stage: gluLookAt / gluPerspective semantics, viewport orientation, auto-framing."""
import math

import numpy as np
import pytest
import trimesh

import shade
from shade.camera import Camera, look_at, perspective, resolve
from shade.errors import ShadeError
from conftest import MESHES

BOX = np.array([[-1.0, -2.0, -0.5], [3.0, 2.0, 0.5]])


def test_look_at_maps_eye_to_origin_and_target_down_minus_z():
    eye, target, up = np.array([1.0, 2.0, 3.0]), np.array([4.0, -1.0, 0.5]), np.array([0.0, 1.0, 0.0])
    M = look_at(eye, target, up)
    assert M @ np.append(eye, 1) == pytest.approx([0, 0, 0, 1])
    d = np.linalg.norm(target - eye)
    assert M @ np.append(target, 1) == pytest.approx([0, 0, -d, 1])
    assert np.linalg.det(M[:3, :3]) == pytest.approx(1.0)
    up_eye = M[:3, :3] @ up
    assert up_eye[1] > 0 and up_eye[0] == pytest.approx(0)


def test_perspective_maps_the_frustum_to_ndc():
    P = perspective(60.0, 2.0, 0.5, 20.0)
    ndc = lambda p: (P @ np.append(p, 1))[:3] / (P @ np.append(p, 1))[3]  # noqa: E731
    assert ndc([0, 0, -0.5])[2] == pytest.approx(-1)
    assert ndc([0, 0, -20])[2] == pytest.approx(1)
    t = math.tan(math.radians(30))
    assert ndc([2 * t * 7, t * 7, -7])[:2] == pytest.approx([1, 1])


def test_auto_framing_formula():
    v = resolve(Camera(), BOX, 400, 300)
    c, r = np.array([1.0, 0.0, 0.0]), math.sqrt(16 + 16 + 1) / 2
    az, el = math.radians(30), math.radians(20)
    d = np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])
    dist = 1.1 * r / math.sin(math.radians(35) / 2)
    assert v.eye == pytest.approx(c + d * dist)
    assert v.near == pytest.approx(0.9 * (dist - r)) and v.far == pytest.approx(1.1 * (dist + r))
    v = resolve(Camera(azimuth=90, elevation=0, fov=50), BOX, 400, 300)
    assert v.eye == pytest.approx(c + np.array([1, 0, 0]) * 1.1 * r / math.sin(math.radians(25)))


def test_near_never_reaches_zero_inside_the_box():
    v = resolve(Camera(eye=(1, 0, 0.2)), BOX, 100, 100)  # inside the box, 0.2 from its centre
    r = math.sqrt(33) / 2
    assert v.near == pytest.approx(1e-3 * r) and v.far == pytest.approx(1.1 * (0.2 + r))


def test_image_orientation_row0_is_up_and_x_grows_right():
    # A small triangle up and to the right of the view centre lands in the top-right quadrant.
    tri = trimesh.Trimesh([[0.5, 0.5, 0], [0.9, 0.5, 0], [0.5, 0.9, 0]], [[0, 1, 2]], process=False)
    img = shade.render(tri, size=(40, 30), camera=Camera(eye=(0, 0, 3), target=(0, 0, 0), near=0.1, far=10))
    rows, cols = np.nonzero(img.mask)
    assert len(rows) > 0 and rows.max() < 15 and cols.min() >= 20


@pytest.mark.parametrize("camera, message", [
    (Camera(fov=0), "fov must be between 0 and 180"),
    (Camera(fov=180), "fov must be between 0 and 180"),
    (Camera(near=0), "near must be a positive distance"),
    (Camera(near=2, far=1), r"far must be greater than near \(2.0\)"),
    (Camera(eye=(1, 0, 0), target=(1, 0, 0)), "eye and target are the same point"),
    (Camera(eye=(0, 5, 0), target=(0, 0, 0)), "is parallel to the view direction"),
    (Camera(eye=(0, 0, float("nan"))), "eye must be three finite numbers"),
    (Camera(azimuth=float("inf")), "azimuth must be a finite number of degrees"),
    (Camera(far=1e308), "overflows double precision"),
    (Camera(up=(0, 0, 0)), "up must not be 0,0,0"),
])
def test_bad_cameras_are_refused(camera, message):
    with pytest.raises(ShadeError, match=message):
        resolve(camera, BOX, 100, 100)


def test_a_resolved_view_as_a_camera_resolves_to_the_same_view_for_any_mesh():
    view = resolve(Camera(azimuth=50, elevation=-10, fov=28), np.array([[0, 0, 0], [1, 2, 3.0]]), 64, 48)
    again = resolve(view.camera(), np.array([[-9, -9, -9], [9, 9, 9.0]]), 64, 48)
    assert np.array_equal(again.clip_from_world, view.clip_from_world)
    assert (again.near, again.far, again.fov) == (view.near, view.far, view.fov)


def test_orthographic_projection_is_glortho_and_draws_the_sphere_its_true_size():
    from shade.camera import orthographic

    P = orthographic(2.0, 1.5, 1.0, 11.0)
    assert np.allclose(P @ [3.0, 2.0, -1.0, 1.0], [1.0, 1.0, -1.0, 1.0])  # (h a, h, -N) -> the corner, near plane
    assert np.allclose(P @ [0.0, 0.0, -11.0, 1.0], [0.0, 0.0, 1.0, 1.0])  # the far plane
    for eye_z in (7.0, 3.0):  # an orthographic image does not depend on the distance
        cam = Camera(eye=(0.0, 0.0, eye_z), target=(0.0, 0.0, 0.0), near=0.5, far=20.0, ortho=True, ortho_height=2.0)
        img = shade.render("sphere:5", size=(101, 101), camera=cam)
        assert img.view.ortho and img.view.half_height == 2.0
        # a disc of radius 1 in a view 4 units high: 101/4 pixels per unit
        assert img.mask.sum() == pytest.approx(math.pi * (101 / 4) ** 2, rel=0.02)
        assert img.mask[50].sum() == pytest.approx(2 * 101 / 4, abs=1.5)
    default = resolve(Camera(ortho=True), np.array([[-1, -1, -1], [1, 1, 1.0]]), 64, 48)
    assert default.half_height == pytest.approx(np.linalg.norm(default.eye - default.target) * math.tan(math.radians(17.5)))


@pytest.mark.parametrize("ortho", [False, True])
def test_fit_frames_the_vertices_tightly_and_centred(ortho):
    img = shade.render(MESHES / "knot.obj", size=(160, 120), camera=Camera(fit=0.05, ortho=ortho))
    ys, xs = np.nonzero(img.mask)
    # 5% of the half-frame free on the tighter (vertical) side, the same on both sides
    assert (ys.min(), 119 - ys.max()) == (3, 3)
    assert abs(xs.min() - (159 - xs.max())) <= 1
    again = shade.render(MESHES / "knot.obj", size=(160, 120), camera=img.view.camera())
    assert np.array_equal(again.color, img.color)  # the fitted view as an explicit camera
    with pytest.raises(ShadeError, match="^fit frames the mesh by moving the eye; give --fit or --eye, not both$"):
        shade.render("cube", size=(8, 6), camera=Camera(eye=(3, 3, 3), fit=0.1))
    with pytest.raises(ShadeError, match="^fit must be a fraction of the frame from 0 to below 1, got 1.5$"):
        shade.render("cube", size=(8, 6), camera=Camera(fit=1.5))


def test_headlight_travels_along_the_view_direction():
    from shade.lighting import attach

    view = resolve(Camera(azimuth=70, elevation=40), np.array([[-1, -1, -1], [1, 1, 1.0]]), 64, 48)
    (d,) = attach([shade.Headlight(Il=(0.5, 0.5, 0.5))], view)
    assert np.allclose(d.direction, view.forward) and d.Il == (0.5, 0.5, 0.5)
    # a wall facing the camera, lit by the headlight alone: I = ka Ia + kd Il (N.L = 1) everywhere
    wall = trimesh.Trimesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], [[0, 1, 2], [0, 2, 3]], process=False)
    img = shade.render(wall, mode="phong", size=(20, 15), lights=[shade.Headlight()], viewer="infinite",
                       material=shade.Material(ks=0.0),
                       camera=Camera(eye=(0, 0, 6), target=(0, 0, 0), near=1, far=10))
    assert np.allclose(img.color[img.mask], 0.8 * 0.2 + 0.8, atol=1e-6) and img.mask.all()
