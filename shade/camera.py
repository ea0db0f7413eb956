"""Pipeline stage 2, the camera: gluLookAt + gluPerspective (or glOrtho) semantics, viewport, auto-framing.

Eye space looks down -Z. NDC x in [-1, 1] maps to [0, W]; NDC y = +1 is image row 0 (top);
pixel centres sit at half-integers. Without an eye the camera frames the bounding box:
  d = (cos(el) sin(az), sin(el), cos(el) cos(az)),  eye = target + d * 1.1 r / sin(fov_y / 2)
and without near/far, with c the box centre, r its half diagonal, f the unit view direction:
  dc = (c - eye).f,  near = max(0.9 (dc - r), 1e-3 r),  far = max(1.1 (dc + r), 2 near)
With fit = p (auto-framing only) the eye moves along d to the smallest distance at which every
vertex projects inside the frame shrunk by p (see _fit_distance), and near/far default to 0.9 and
1.1 times the nearest and farthest vertex depths. ortho: glOrtho with half-height h =
|target - eye| tan(fov_y/2) (the perspective view's size at the target), or with fit the
smallest h that holds every vertex, divided by (1 - p).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ShadeError

MAX_DISTANCE = 1e150  # |target - eye|: the projection multiplies near by far, which must stay finite
MIN_FOV = 1e-100      # degrees: below it 1 / tan(fov/2) and the auto-framing distance overflow float64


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
    ortho: bool = False      # glOrtho instead of gluPerspective; half-height |target - eye| tan(fov/2)
    fit: float | None = None  # auto-framing on the vertices, leaving this fraction of the half-frame free
    ortho_height: float | None = None  # ortho: half the view's height in world units (default: see above)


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
    projection: np.ndarray  # 4x4 eye -> clip (gluPerspective, or glOrtho when ortho)
    ortho: bool = False
    half_height: float = 0.0  # ortho: half the view's height in world units
    def camera(self) -> Camera:
        """This view as an explicit Camera (eye, target, up, fov, near, far): it resolves to the same
        view whatever the mesh, so several meshes can be seen from one place."""
        def t(v):
            return tuple(float(c) for c in v)
        return Camera(eye=t(self.eye), target=t(self.target), up=t(self.up), fov=self.fov, near=self.near, far=self.far,
                      ortho=self.ortho, ortho_height=self.half_height if self.ortho else None)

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


def _length(v) -> float:
    """|v| without overflow or underflow: scaled by its largest component when the plain norm is
    out of the safe range (a zero vector has length 0; inf when |v| exceeds float64)."""
    v = np.asarray(v, dtype=np.float64)
    with np.errstate(all="ignore"):
        n = float(np.linalg.norm(v))
        if 1e-150 < n < 1e150:
            return n
        m = float(np.abs(v).max())
        return m if m == 0.0 or not math.isfinite(m) else m * float(np.linalg.norm(v / m))


def _unit(v) -> np.ndarray:
    """v / |v|, robust for tiny and huge v (exactly v / norm(v) in the safe range)."""
    v = np.asarray(v, dtype=np.float64)
    with np.errstate(all="ignore"):
        n = float(np.linalg.norm(v))
        if 1e-150 < n < 1e150:
            return v / n
        w = v / np.abs(v).max()
        return w / np.linalg.norm(w)


def look_at(eye, target, up) -> np.ndarray:
    """gluLookAt: rows s, u, -f with s = f x up / |f x up|, u = s x f; translation -R.eye."""
    f = _unit(target - eye)
    s = _unit(np.cross(f, up))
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


def orthographic(half_height: float, aspect: float, near: float, far: float) -> np.ndarray:
    """glOrtho(-h a, h a, -h, h, N, F): x' = x/(h a), y' = y/h, z' = -2 z/(F-N) - (F+N)/(F-N), w' = 1."""
    m = np.eye(4)
    m[0, 0] = 1.0 / (half_height * aspect)
    m[1, 1] = 1.0 / half_height
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def _fit_distance(points, target, d, up, fov: float, aspect: float, fit: float) -> float:
    """The smallest eye distance along d at which every point projects inside the frame shrunk by
    `fit`: D >= z + |x| / ((1 - fit) tan(fov_x/2)) and D >= z + |y| / ((1 - fit) tan(fov_y/2)), with
    x, y, z the point's coordinates along s, u and d (toward the eye) from the target."""
    s, u = _side_up(-d, up)
    q = points - target
    ty = (1.0 - fit) * math.tan(math.radians(fov) / 2.0)
    D = np.maximum(np.abs(q @ s) / (ty * aspect), np.abs(q @ u) / ty) + q @ d
    return float(D.max())


def _fit(P, target, d, up, fov, aspect, fit, ortho, centre, eye):
    """Tight framing on the points P along direction d: (target, eye, ortho half-height or None).
    The target moves sideways to the middle of the points' projected extent (unless it was
    given); then the distance (perspective) or the half-height (ortho) is the least that holds
    every point inside the frame shrunk by fit."""
    s, u = _side_up(-d, up)
    dist = float(np.linalg.norm(eye - target))
    for _ in range(3 if centre else 0):  # re-centre: exact for ortho, converging for perspective
        q = P - target
        x, y = q @ s, q @ u
        if not ortho:
            dist = _fit_distance(P, target, d, up, fov, aspect, fit)
            if not dist > 0.0:
                return target, eye, None
            depth = dist - q @ d
            x, y = x / depth * dist, y / depth * dist  # projected onto the target's plane
        target = target + s * (x.max() + x.min()) / 2.0 + u * (y.max() + y.min()) / 2.0
    q = P - target
    if ortho:
        half = float(max(np.abs(q @ u).max(), np.abs(q @ s).max() / aspect)) / (1.0 - fit)
        return target, target + d * dist, half or None
    dist = _fit_distance(P, target, d, up, fov, aspect, fit)
    return (target, target + d * dist, None) if dist > 0.0 else (target, eye, None)


def _side_up(f, up):
    s = _unit(np.cross(f, up))
    return s, np.cross(s, f)


def resolve(camera: Camera, bounds: np.ndarray, width: int, height: int, points=None) -> View:
    """Fill in what the camera leaves open from the mesh bounds (and, with fit, its vertices
    `points`), validate, build the matrices. Computed with numpy's warnings off: every result is
    checked, and a camera float64 cannot hold is one ShadeError that names its cause."""
    with np.errstate(all="ignore"):
        return _resolve(camera, bounds, width, height, points)


def _resolve(camera: Camera, bounds, width: int, height: int, points) -> View:
    fov = float(camera.fov)
    for name in ("azimuth", "elevation"):
        if not math.isfinite(getattr(camera, name)):
            raise ShadeError(f"{name} must be a finite number of degrees, got {getattr(camera, name)}")
    if not (0.0 < fov < 180.0):
        raise ShadeError(f"fov must be between 0 and 180 degrees (exclusive), got {camera.fov}")
    if fov < MIN_FOV:
        raise ShadeError(f"fov {fov:g} is too small to compute with in float64; give at least {MIN_FOV:g} degrees")
    lo, hi = np.asarray(bounds, dtype=np.float64)
    centre = (lo + hi) / 2.0
    r = float(np.linalg.norm(hi - lo)) / 2.0
    if r == 0.0:
        r = 1.0  # a single point: any scale frames it
    target = centre if camera.target is None else _vec3(camera.target, "target")
    up = _vec3(camera.up, "up")
    fit = camera.fit
    if fit is not None and not (isinstance(fit, (int, float)) and 0.0 <= fit < 1.0):
        raise ShadeError(f"fit must be a fraction of the frame from 0 to below 1, got {fit!r}")
    aspect = width / height
    half = None
    if camera.eye is None:
        az, el = math.radians(camera.azimuth), math.radians(camera.elevation)
        d = np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])
        eye = target + d * 1.1 * r / math.sin(math.radians(fov) / 2.0)
        if fit is not None and points is not None and len(points) and _length(np.cross(d, up)) > 0:
            target, eye, half = _fit(np.asarray(points, dtype=np.float64), target, d, _unit(up),
                                     fov, aspect, fit, camera.ortho, camera.target is None, eye)
    else:
        if fit is not None:
            raise ShadeError("fit frames the mesh by moving the eye; give --fit or --eye, not both")
        eye = _vec3(camera.eye, "eye")
    distance = _length(target - eye)
    if distance == 0.0:
        raise ShadeError("eye and target are the same point; move the eye or the target")
    if not distance <= MAX_DISTANCE:
        if camera.eye is not None:
            raise ShadeError(f"eye {_fmt(eye)} is too far from the target {_fmt(target)} for float64 (over "
                             f"{MAX_DISTANCE:g}); bring the eye closer")
        raise ShadeError(f"framing the mesh (radius {r:g}) at fov {fov:g} puts the eye {distance:g} away, too far "
                         f"for float64 (over {MAX_DISTANCE:g}); give a larger fov or an eye")
    f = _unit(target - eye)
    if not np.any(up != 0.0):
        raise ShadeError("up must not be 0,0,0")
    if not np.linalg.norm(np.cross(f, _unit(up))) >= 1e-9:
        raise ShadeError(f"up {_fmt(up)} is parallel to the view direction {_fmt(f)}; choose another up vector")
    dc = float(np.dot(centre - eye, f))
    near = max(0.9 * (dc - r), 1e-3 * r) if camera.near is None else float(camera.near)
    far = max(1.1 * (dc + r), 2.0 * near) if camera.far is None else float(camera.far)
    if fit is not None and points is not None and len(points):
        depth = (np.asarray(points, dtype=np.float64) - eye) @ f
        if camera.near is None and depth.min() > 0.0:
            near = 0.9 * float(depth.min())
        if camera.far is None:
            far = max(1.1 * float(depth.max()), 2.0 * near)
    if not (near > 0.0 and math.isfinite(near)):
        raise ShadeError(f"near must be a positive distance, got {near}")
    if not (far > near and math.isfinite(far)):
        raise ShadeError(f"far must be greater than near ({near}), got {far}")
    if camera.ortho:
        if camera.ortho_height is not None:
            half = float(camera.ortho_height)
            if not (half > 0.0 and math.isfinite(half)):
                raise ShadeError(f"ortho_height must be a positive length, got {camera.ortho_height}")
        half = half or float(np.linalg.norm(target - eye)) * math.tan(math.radians(fov) / 2.0)
        projection = orthographic(half, aspect, near, far)
    else:
        projection = perspective(fov, aspect, near, far)
    view = View(eye=eye, target=target, up=up, forward=f, fov=fov, near=near, far=far,
                width=width, height=height, view=look_at(eye, target, up), projection=projection,
                ortho=bool(camera.ortho), half_height=half or 0.0)
    if not (np.isfinite(view.clip_from_world).all() and np.isfinite(view.eye).all()):
        raise ShadeError(f"the camera (eye {_fmt(eye)}, near {near:g}, far {far:g}) overflows double "
                         "precision; bring eye, near and far to sensible magnitudes")
    return view


def _fmt(v) -> str:
    return ",".join(f"{float(c):g}" for c in v)
