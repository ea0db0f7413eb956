"""Pipeline stage 2, the camera: gluLookAt + gluPerspective semantics, viewport, auto-framing.

Eye space looks down -Z. NDC x in [-1, 1] maps to [0, W]; NDC y = +1 is image row 0 (top);
pixel centres sit at half-integers. Without an eye the camera frames the bounding box:
  d = (cos(el) sin(az), sin(el), cos(el) cos(az)),  eye = target + d * 1.1 r / sin(fov_y / 2)
and without near/far, with c the box centre, r its half diagonal, f the unit view direction:
  dc = (c - eye).f,  near = max(0.9 (dc - r), 1e-3 r),  far = max(1.1 (dc + r), 2 near)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ShadeError


@dataclass(frozen=True)
class Camera:
    """Where the camera is and what it sees. None means: derive it from the mesh's bounding box."""

    eye: tuple | None = None
    target: tuple | None = None
    up: tuple = (0.0, 1.0, 0.0)
    fov: float = 35.0        # vertical field of view fov_y, degrees
    near: float | None = None
    far: float | None = None
    azimuth: float = 30.0    # degrees about +Y, from +Z toward +X (auto-framing only)
    elevation: float = 20.0  # degrees above the XZ plane (auto-framing only)


@dataclass(frozen=True, eq=False)
class View:
    """A camera resolved for one image: matrices and the numbers the pipeline needs."""

    eye: np.ndarray
    target: np.ndarray
    up: np.ndarray
    forward: np.ndarray     # f, unit, from eye toward target
    fov: float
    near: float
    far: float
    width: int
    height: int
    view: np.ndarray        # 4x4 world -> eye (gluLookAt)
    projection: np.ndarray  # 4x4 eye -> clip (gluPerspective)

    def camera(self) -> Camera:
        """This view as an explicit Camera (eye, target, up, fov, near, far): it resolves to the same
        view whatever the mesh, so several meshes can be seen from one place."""
        def t(v):
            return tuple(float(c) for c in v)
        return Camera(eye=t(self.eye), target=t(self.target), up=t(self.up), fov=self.fov, near=self.near, far=self.far)

    @property
    def clip_from_world(self) -> np.ndarray:
        return self.projection @ self.view

    def eye_to_world_direction(self, d) -> np.ndarray:
        """A direction given in eye space, expressed in world space."""
        return self.view[:3, :3].T @ np.asarray(d, dtype=np.float64)


def _vec3(value, name: str) -> np.ndarray:
    v = np.asarray(value, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not np.isfinite(v).all():
        raise ShadeError(f"{name} must be three finite numbers x,y,z, got {value!r}")
    return v


def look_at(eye, target, up) -> np.ndarray:
    """gluLookAt: rows s, u, -f with s = f x up / |f x up|, u = s x f; translation -R.eye."""
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective: f = cot(fov_y/2); x' = f/aspect x, y' = f y, z' = (F+N)/(N-F) z + 2FN/(N-F), w' = -z."""
    f = 1.0 / math.tan(math.radians(fov_y) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def resolve(camera: Camera, bounds: np.ndarray, width: int, height: int) -> View:
    """Fill in what the camera leaves open from the mesh bounds, validate, build the matrices."""
    fov = float(camera.fov)
    for name in ("azimuth", "elevation"):
        if not math.isfinite(getattr(camera, name)):
            raise ShadeError(f"{name} must be a finite number of degrees, got {getattr(camera, name)}")
    if not (0.0 < fov < 180.0):
        raise ShadeError(f"fov must be between 0 and 180 degrees (exclusive), got {camera.fov}")
    lo, hi = np.asarray(bounds, dtype=np.float64)
    centre = (lo + hi) / 2.0
    r = float(np.linalg.norm(hi - lo)) / 2.0
    if r == 0.0:
        r = 1.0  # a single point: any scale frames it
    target = centre if camera.target is None else _vec3(camera.target, "target")
    up = _vec3(camera.up, "up")
    if camera.eye is None:
        az, el = math.radians(camera.azimuth), math.radians(camera.elevation)
        d = np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])
        eye = target + d * 1.1 * r / math.sin(math.radians(fov) / 2.0)
    else:
        eye = _vec3(camera.eye, "eye")
    f = target - eye
    if np.linalg.norm(f) == 0.0:
        raise ShadeError("eye and target are the same point; move the eye or the target")
    f = f / np.linalg.norm(f)
    if np.linalg.norm(up) == 0.0:
        raise ShadeError("up must not be 0,0,0")
    if not np.linalg.norm(np.cross(f, up / np.linalg.norm(up))) >= 1e-9:
        raise ShadeError(f"up {_fmt(up)} is parallel to the view direction {_fmt(f)}; choose another up vector")
    dc = float(np.dot(centre - eye, f))
    near = max(0.9 * (dc - r), 1e-3 * r) if camera.near is None else float(camera.near)
    far = max(1.1 * (dc + r), 2.0 * near) if camera.far is None else float(camera.far)
    if not (near > 0.0 and math.isfinite(near)):
        raise ShadeError(f"near must be a positive distance, got {near}")
    if not (far > near and math.isfinite(far)):
        raise ShadeError(f"far must be greater than near ({near}), got {far}")
    view = View(eye=eye, target=target, up=up, forward=f, fov=fov, near=near, far=far,
                width=width, height=height, view=look_at(eye, target, up),
                projection=perspective(fov, width / height, near, far))
    with np.errstate(all="ignore"):
        finite = np.isfinite(view.clip_from_world).all() and np.isfinite(view.eye).all()
    if not finite:
        raise ShadeError(f"the camera (eye {_fmt(eye)}, near {near:g}, far {far:g}) overflows double "
                         "precision; bring eye, near and far to sensible magnitudes")
    return view


def _fmt(v) -> str:
    return ",".join(f"{float(c):g}" for c in v)
