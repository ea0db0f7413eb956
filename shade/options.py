"""Render options: every setting of one render, parsed once at the edge into one frozen Options.

shade.render(mesh, mode=..., size=..., ...) builds one; the command line builds one from its
flags (cli/options.py build_options) and a scene file from its keys (Scene.render_options), both
through Options.from_record, so there is one place where names become fields. Options validates
every field when it is made (and again on dataclasses.replace), with one-line ShadeError messages;
the pipeline (render.prepare) takes it as it is and never sees a string it has to check.

The record (Options.record) is the same options named as `shade render`'s flags, as JSON values:
what a PNG carries (beside the output's own settings, OUTPUT_KEYS) and what shade batch hashes
for its resume key (Options.key). It never holds threads or max_pixels (MACHINE_KEYS): a machine's
and a user's settings, which no file may choose. Options.from_record reads it back.

This module loads nothing but the standard library and shade.errors (Camera, Material, the lights
and numpy are imported when an Options is made): the command line imports its names for --help.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import numbers
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .errors import ShadeError
from .modes import MODES  # ("flat", "gouraud", "phong"): the enum's names, re-exported

if TYPE_CHECKING:
    from .camera import Camera
    from .lighting import Material

FLAT_AT = ("centroid", "vertex")  # where flat lights a triangle: (v0+v1+v2)/3 with Nf, or v2 with its Nv (GL_FLAT)
INTERP = ("perspective", "screen")
NORMALS = ("mean", "area", "angle", "file")
SPECULAR = ("phong", "blinn")
VIEWER = ("local", "infinite")
CULL = ("none", "back", "front")
AUX = ("normals",)
AMBIENT = (0.2, 0.2, 0.2)  # Ia when none is given
ATTEN = (1.0, 0.0, 0.0)    # a0, a1, a2 when none is given: fatt = 1
BYTES_PER_PIXEL = 25  # colour 12, depth 4, face id 4, fragment count 4, mask 1
MAX_PIXELS = 64_000_000  # the default cap: about 1.5 GiB of buffers (an 8000 x 8000 image)
# The ceiling of any cap: 2^42 pixels x 25 bytes is 100 TiB, near the 128 TiB (2^47 bytes) a 64-bit
# process can address at all, so a larger image could never be allocated; under it every buffer's
# byte count stays far inside the int64 that numpy and the kernels index with.
HARD_MAX_PIXELS = 2 ** 42
MAX_SIDE = 2 ** 31 - 1  # PNG, Pillow and OpenEXR store a side as a signed 32-bit number
MAX_THREADS = 256
MAX_SSAA = 8
MAX_FACES = 6_000_000  # faces a mesh (or a scene's meshes in all) may have: about 1.6 GB to render
MAX_SPHERE = 9  # sphere:K's largest K (5.2M faces)
GAMMA = ("linear", "srgb")  # an output's encoding
BIT_DEPTHS = (8, 16)        # a PNG's bits per channel

# The record's names: those of `shade render`'s flags (and of a scene file's keys)
CAMERA_KEYS = ("eye", "target", "up", "fov", "near", "far", "azimuth", "elevation", "fit", "ortho")
MATERIAL_KEYS = ("ka", "kd", "ks", "ns")
RECORDED = ("mode", "flat_at", "size", "ssaa") + CAMERA_KEYS + ("lights", "atten", "ambient") + MATERIAL_KEYS + (
    "specular", "viewer", "two_sided", "interp", "normals", "crease", "cull", "background")
# How the picture is encoded and what is drawn over it afterwards: the output's settings, not
# render options; shade render records them beside the record so that --from writes the same file.
OUTPUT_KEYS = ("transparent", "bit_depth", "gamma", "overlay", "png_compression")
MACHINE_KEYS = ("threads", "max_pixels")  # never recorded, never taken from a record or a scene file


def choice(value, choices, name) -> int:
    """The index of value in choices, else a ShadeError naming the setting and its choices."""
    if value not in choices:
        raise ShadeError(f"unknown {name} {value!r}; choose one of {', '.join(map(str, choices))}")
    return choices.index(value)


def _size(size, max_pixels: int) -> tuple[int, int]:
    """(W, H) checked: whole, positive, each side at most MAX_SIDE, W H at most max_pixels (itself
    at most HARD_MAX_PIXELS), so that no buffer is allocated for a size the kernels cannot index."""
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, numbers.Integral) or \
            not 1 <= max_pixels <= HARD_MAX_PIXELS:
        raise ShadeError(f"max_pixels must be a whole number from 1 to {HARD_MAX_PIXELS} (2^42: 100 TiB of "
                         f"buffers), got {max_pixels!r}")
    try:
        W, H = (int(s) for s in size)
        ok = (W, H) == tuple(size)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or W <= 0 or H <= 0:
        raise ShadeError(f"size must be two positive whole numbers (W, H), got {size!r}")
    if max(W, H) > MAX_SIDE:
        raise ShadeError(f"size {W}x{H}: a side may be at most {MAX_SIDE} pixels (what PNG and Pillow can store)")
    if W * H > max_pixels:
        need = W * H * BYTES_PER_PIXEL / 2**30
        raise ShadeError(f"size {W}x{H} ({W * H} pixels) needs about {need:.1f} GiB of buffers, over the cap of "
                         f"{max_pixels} pixels; raise the cap (--max-pixels, or max_pixels=) to render it anyway")
    return W, H


def check_size(size, max_pixels: int = MAX_PIXELS, ssaa: int = 1) -> tuple[int, int]:
    """Refuse, before any work, a size that render() would refuse: the cap counts every sample.
    Returns (W, H) as whole numbers."""
    W, H = _size(size, max_pixels)
    _size((W * ssaa, H * ssaa), max_pixels)
    return W, H


@dataclass(frozen=True)
class Options:
    """Every option of one render, checked. The fields are shade.render's keyword arguments (see
    its docstring for what each does); camera None becomes Camera(), material None Material(),
    lights a tuple (None: the default light), size (W, H), ambient and background (r, g, b)."""

    mode: str = "phong"
    flat_at: str = "centroid"     # flat only: 'centroid' or 'vertex' (the provoking, last, vertex)
    size: tuple = (800, 600)
    camera: Camera | None = None
    lights: tuple | None = None   # DirectionalLight, PointLight, SpotLight, Headlight
    material: Material | None = None
    ambient: tuple = AMBIENT
    interp: str = "perspective"
    normals: str | None = None    # None: a shade.Mesh keeps its own, a file is loaded with 'mean'
    specular: str = "phong"
    viewer: str = "local"
    two_sided: bool = False
    cull: str = "none"
    background: tuple = (0.0, 0.0, 0.0)
    threads: int | None = None    # None: every core
    max_pixels: int = MAX_PIXELS
    ssaa: int = 1
    aux: tuple = ()
    crease: float | None = None

    def __post_init__(self):
        from .camera import Camera
        from .lighting import Material, check_lights, rgb

        def put(name, value):
            object.__setattr__(self, name, value)

        if not (isinstance(self.ssaa, int) and 1 <= self.ssaa <= MAX_SSAA):
            raise ShadeError(f"ssaa must be a whole number from 1 to {MAX_SSAA} (samples per pixel side), "
                             f"got {self.ssaa!r}")
        put("aux", (self.aux,) if isinstance(self.aux, str) else tuple(self.aux))
        for a in self.aux:
            choice(a, AUX, "auxiliary buffer")
        W, H = _size(self.size, self.max_pixels)
        put("size", (W, H))
        choice(self.mode, MODES, "mode")
        choice(self.flat_at, FLAT_AT, "flat lighting point")
        choice(self.interp, INTERP, "interpolation")
        choice(self.specular, SPECULAR, "specular model")
        choice(self.viewer, VIEWER, "viewer")
        choice(self.cull, CULL, "cull mode")
        _size((W * self.ssaa, H * self.ssaa), self.max_pixels)  # the cap counts every sample
        bg = rgb(self.background, "background")
        if max(bg) > 1.0:
            raise ShadeError(f"background must lie in [0, 1], got {bg}")
        put("background", bg)
        put("ambient", rgb(self.ambient, "ambient Ia"))
        put("material", (self.material or Material()).checked())
        if self.lights is not None:
            put("lights", tuple(_plain(l) if dataclasses.is_dataclass(l) and not isinstance(l, type) else l
                                for l in self.lights))
            check_lights(len(self.lights))  # before any mesh is loaded (pack_lights checks it again)
        if self.threads is not None and not (isinstance(self.threads, int) and 1 <= self.threads <= MAX_THREADS):
            raise ShadeError(f"threads must be a whole number from 1 to {MAX_THREADS}, got {self.threads!r}")
        if self.normals is not None:
            choice(self.normals, NORMALS, "normals method")
        if self.crease is not None:
            c = self.crease
            if isinstance(c, bool) or not isinstance(c, numbers.Real) or not 0.0 <= c <= 180.0:
                raise ShadeError(f"crease angle must be from 0 to 180 degrees, got {c!r}")  # as Mesh.with_crease
            put("crease", float(c))
        if self.camera is None:
            put("camera", Camera())
        elif not isinstance(self.camera, Camera):
            raise ShadeError(f"camera must be a shade.Camera, got {self.camera!r}")
        else:
            put("camera", _plain(self.camera))
        put("two_sided", bool(self.two_sided))

    @classmethod
    def of(cls, options: "Options | None" = None, **fields) -> "Options":
        """`options` (default Options()) with `fields` replaced: what shade.render(mesh, options,
        **kwargs) renders. `options` may also be a mode's name, as render(mesh, "flat") has always
        been written. An unknown field name is a TypeError, as for any function."""
        if isinstance(options, str):
            if "mode" in fields:
                raise TypeError("the mode is given twice: as the second argument and as mode=")
            options, fields = None, dict(fields, mode=options)
        names = {f.name for f in dataclasses.fields(cls)}
        for name in fields:
            if name not in names:
                raise TypeError(f"unknown render option {name!r}; the options are {', '.join(sorted(names))}")
        if options is None:
            return cls(**fields)
        if not isinstance(options, cls):
            raise TypeError(f"options must be a shade.Options, got {type(options).__name__}")
        return dataclasses.replace(options, **fields) if fields else options

    def record(self) -> dict:
        """The options named as `shade render`'s flags, as JSON values (RECORDED, every key, None
        where unset): camera fields (eye ... ortho) at the top level, lights as recorded specs
        (light_record) with one atten for all, the material as ka, kd, ks, ns. Never threads,
        max_pixels or aux. A ShadeError for what the flags cannot say (textures, opacity,
        ortho_height, lights=() or point lights with different attenuations)."""
        c, m = self.camera, self.material
        if c.ortho_height is not None:
            raise ShadeError("Camera.ortho_height has no flag of shade render, so it cannot be recorded")
        if m.texture is not None or m.d is not None:
            raise ShadeError("a material's texture or opacity has no flag of shade render, so it cannot be recorded")
        attens = {tuple(_floats(l.atten)) for l in self.lights or () if hasattr(l, "atten")}
        if len(attens) > 1:
            raise ShadeError("lights with different attenuations cannot be recorded as one --atten")
        if self.lights == ():
            raise ShadeError("lights=() (no light at all) cannot be recorded: no --light means the default light")
        camera = dict(eye=_floats(c.eye), target=_floats(c.target), up=_floats(c.up), fov=float(c.fov),
                      near=_float(c.near), far=_float(c.far), azimuth=float(c.azimuth),
                      elevation=float(c.elevation), fit=_float(c.fit), ortho=bool(c.ortho))
        out = dict(mode=self.mode, flat_at=self.flat_at, size=list(self.size), ssaa=self.ssaa, **camera,
                   lights=[light_record(l) for l in self.lights or ()], atten=list(attens.pop() if attens else ATTEN),
                   ambient=list(self.ambient), ka=_floats(m.ka), kd=_floats(m.kd), ks=_floats(m.ks),
                   ns=_float(m.ns), specular=self.specular, viewer=self.viewer, two_sided=self.two_sided,
                   interp=self.interp, normals=self.normals, crease=_float(self.crease), cull=self.cull,
                   background=list(self.background))
        assert tuple(out) == RECORDED
        return out

    @classmethod
    def from_record(cls, record: dict, **fields) -> "Options":
        """Options from `record`, named as `shade render`'s flags (a PNG's record, a scene file's
        keys, the command line's values): camera keys make the Camera, ka ... ns the Material,
        lights (recorded specs or light objects) the lights, with atten given to every point and
        spot light. Keys missing or None keep the defaults; OUTPUT_KEYS are not render options and
        MACHINE_KEYS never come from a record: both are left out. `fields` (Options field names:
        threads, max_pixels, aux, or any other) are set as given, over the record."""
        from .camera import Camera
        from .lighting import Material

        r = {k: v for k, v in record.items() if v is not None and k not in OUTPUT_KEYS + MACHINE_KEYS}
        unknown = sorted(set(r) - set(RECORDED))
        if unknown:
            raise ShadeError(f"unknown recorded option {unknown[0]!r}; the options are {', '.join(RECORDED)}")
        try:
            camera = {k: r.pop(k) for k in CAMERA_KEYS if k in r}  # plain floats and tuples once made (_plain)
            atten = tuple(_floats(r.pop("atten", ATTEN)))
            specs = r.pop("lights", None)
            lights = None if not specs else tuple(_attenuated(light_from_record(s), atten) for s in specs)
            material = Material(**{k: r.pop(k) for k in MATERIAL_KEYS if k in r})
        except ShadeError:
            raise
        except (TypeError, ValueError) as exc:
            raise ShadeError(f"recorded options: {exc}") from None
        return cls(**{**dict(camera=Camera(**camera), lights=lights, material=material), **r, **fields})

    def key(self, modes=()) -> str:
        """A digest of the record and `modes`: the same for equal options in any process and any
        Python (canonical JSON: sorted keys, floats as repr writes them), different when any
        recorded option differs. threads and max_pixels do not change the pixels, so not the key."""
        try:
            text = json.dumps([list(modes), self.record()], sort_keys=True, separators=(",", ":"), allow_nan=False)
        except ValueError:  # inf or NaN (a camera's far = inf): JSON has no such number
            raise ShadeError("options with an infinite or NaN number (camera, lights) have no record and no "
                             "key; give finite numbers") from None
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _plain(obj):
    """The camera (or light) with its numbers as floats and its vectors (lists, tuples, numpy
    arrays) as tuples of floats, so that equal settings compare and hash equal (eye=[0, 0, 4],
    np.array([0, 0, 4]) and (0.0, 0.0, 4.0)); what is not a number is left for the camera or
    pack_lights to refuse with its own message."""
    def real(x):
        return isinstance(x, numbers.Real) and not isinstance(x, bool)

    changes = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if real(v):
            changes[f.name] = float(v)
        elif isinstance(v, (list, tuple)) or type(v).__name__ == "ndarray":
            items = list(v.ravel()) if type(v).__name__ == "ndarray" else list(v)
            if all(real(x) for x in items):
                changes[f.name] = tuple(float(x) for x in items)
    return dataclasses.replace(obj, **changes)


def _float(x):
    return None if x is None else float(x)


def _floats(v):
    """None, or a vector (a number for grey) as a list of floats."""
    import numpy as np

    if v is None:
        return None
    return [float(x) for x in np.asarray(v, dtype=np.float64).reshape(-1)]


def _colour(v):
    c = _floats(v)
    return c * 3 if len(c) == 1 else c


def light_record(light) -> list:
    """A light as shade records it (the form --light's text gives, before the dataclass):
    ['point', position, Il], ['dir', direction, Il], ['spot', position, Il, direction, cutoff,
    exponent] or ['headlight', None, Il], every vector a list of floats: [kind] and the fields its
    class's `record` names (lighting.LIGHT_TYPES). The attenuation is not part of it: the record has
    one atten for all (Options.record)."""
    from .lighting import light_type

    cls = light_type(light)
    if cls is None:
        raise ShadeError(f"not a light: {light!r}")
    return [cls.kind] + [None if name is None else _RECORDED[cls.fields[name].what](getattr(light, name))
                         for name in cls.record]


def light_from_record(spec):
    """The light a recorded spec (light_record's form; lists or tuples) stands for; a light
    object is returned as it is."""
    from .lighting import LIGHT_TYPES, light_type

    if light_type(spec) is not None:
        return spec
    cls = LIGHT_TYPES.get(spec[0]) if isinstance(spec, (list, tuple)) and spec and isinstance(spec[0], str) else None
    if cls is None or len(cls.record) + 1 != len(spec):
        raise ShadeError(f"{spec!r} is not a light as shade records one")
    slots = [(name, value) for name, value in zip(cls.record, spec[1:]) if name is not None]
    slots.sort(key=lambda slot: cls.fields[slot[0]].what != "colour")  # the colours read first
    return cls(**{name: _READ[cls.fields[name].what](value) for name, value in slots})


# A light field's value as recorded (light_record) and as read back (light_from_record), by what it
# is (shade.lighting's VECTOR, DIRECTION, COLOUR, NUMBER: this module does not import it to load)
_RECORDED = {"vector": _floats, "direction": _floats, "colour": _colour, "number": float}
_READ = {"vector": lambda v: tuple(_floats(v)), "direction": lambda v: tuple(_floats(v)),
         "colour": lambda v: tuple(_colour(v)), "number": float}


def _attenuated(light, atten):
    return dataclasses.replace(light, atten=atten) if hasattr(light, "atten") else light
