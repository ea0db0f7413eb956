"""The illumination model's inputs: material, lights, and how they are packed for the kernels.

Per RGB channel, in world space (the kernel is shade.kernels.lighting.illuminate):
    I = ka Ia + sum_l fatt_l spot_l Il ( kd max(N.L, 0) + ks max(V.R, 0)^ns ),  R = 2 (N.L) N - L

The kernels evaluate OpenGL's fixed-function equation, of which this is the special case
(shade.gl uses the rest: per-light ambient and specular colours, emission, unclamped fatt):
    I = ke + ka Ia + sum_l fatt_l spot_l ( ka Ial + kd Il max(N.L, 0) + [N.L > 0] ks Isl s^ns )
with Ial = 0, Isl = Il, ke = 0 and fatt clamped to 1 for every light and material shade makes.

The kernels take two bundles (NamedTuples, which Numba compiles and caches like a tuple of
arrays): Materials, the material tables, and Lights, the light table (one LIGHT record per light)
with the viewer. This module imports no Numba; the kernels import LIGHT's kinds from here (so the
JIT cache is named by this file too, see shade/kernels/__init__.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, ClassVar, NamedTuple

import numpy as np

from .errors import ShadeError

POINT, DIRECTIONAL, SPOT = 0, 1, 2
"""LIGHT kinds."""
LIGHT = np.dtype([
    ("kind", np.int64),                 # POINT, DIRECTIONAL or SPOT
    ("position", np.float64, (3,)),     # point and spot lights
    ("direction", np.float64, (3,)),    # the unit direction the light travels: directional L = -direction,
                                        # a spot's axis D
    ("Il", np.float64, (3,)),           # intensity r g b
    ("atten", np.float64, (3,)),        # a0 a1 a2: fatt = min(1, 1 / (a0 + a1 d + a2 d^2)), point and spot
    ("cos_cutoff", np.float64),         # spot: cos of the cone's half-angle
    ("exponent", np.float64),           # spot: spot = max(-L.D, 0)^exponent
    ("Ial", np.float64, (3,)),          # OpenGL's per-light ambient (GL_AMBIENT): 0 for shade's lights
    ("Isl", np.float64, (3,)),          # the specular intensity (GL_SPECULAR): Il for shade's lights
    ("unclamped", np.bool_),            # OpenGL's fatt = 1 / (a0 + a1 d + a2 d^2), not min(1, ...)
], align=True)
"""One light, as the kernels read it (pack_lights fills an array of these)."""


class Lights(NamedTuple):
    """The kernels' light and viewer bundle: the light table, the ambient intensity Ia, the eye
    (local viewer: V = normalize(eye - P)) and the distant viewer's constant V (Vd, toward the
    camera), the specular model (blinn: N.H, else V.R) and the two switches."""

    table: np.ndarray   # (n,) LIGHT
    Ia: np.ndarray      # (3,)
    eye: np.ndarray     # (3,)
    Vd: np.ndarray      # (3,)
    blinn: bool
    infinite: bool      # the distant viewer: V = Vd everywhere
    two_sided: bool     # flip N toward the viewer where N.V < 0
    scale: float = 1.0  # the scene's size: Phong's float32 pass holds positions as (P - eye) / scale
    unit: bool = True   # make N unit before lighting it (OpenGL's per-vertex lighting without GL_NORMALIZE: False)


AMBIENT, DIFFUSE, SPECULAR, EMISSION = 1, 2, 4, 8
"""Materials.track bits: which of a material's colours the point's own colour (the kd a kernel is
given per face, vertex or pixel) replaces. shade's materials: DIFFUSE (kd is the point's). OpenGL's
GL_COLOR_MATERIAL: the colours it names (GL_AMBIENT_AND_DIFFUSE: AMBIENT | DIFFUSE), the rest from
the material."""


class Materials(NamedTuple):
    """The kernels' material bundle (material_tables): per material ka, ks (k x 3) and ns (k);
    per face its material fmat and kd fkd; per vertex vmat and vkd; whether kd varies within faces
    (vertex colours: Phong interpolates it); the textures, packed (pack_textures); and OpenGL's
    rest, per material: the emission ke, the material's own kd (kdm) and which colours the point's
    colour replaces (track: AMBIENT ... EMISSION bits; shade's materials: DIFFUSE, ke = 0)."""

    ka: np.ndarray
    ks: np.ndarray
    ns: np.ndarray
    fmat: np.ndarray    # (m,) material of each face
    fkd: np.ndarray     # (m, 3) kd of each face (flat, and Phong when kd does not vary)
    vmat: np.ndarray    # (n,) material of each vertex
    vkd: np.ndarray     # (n, 3) kd of each vertex (Gouraud; Phong interpolates it when varying)
    varying: bool
    tex: np.ndarray     # every material's texture, one flat float array
    tinfo: np.ndarray   # (k, 3) offset, width, height of each material's texture
    ke: np.ndarray      # (k, 3) emission (OpenGL's GL_EMISSION)
    kdm: np.ndarray     # (k, 3) the material's kd, where the point's colour does not replace it
    track: np.ndarray   # (k,) int64: the colours the point's colour replaces (AMBIENT ... EMISSION)


def plain_materials(ka, ks, ns, fmat, fkd, vmat, vkd, varying, tex, tinfo) -> Materials:
    """Materials as shade's own model has them: no emission, kd the point's (track = DIFFUSE)."""
    ka = np.asarray(ka, np.float64)
    return Materials(ka, ks, ns, fmat, fkd, vmat, vkd, varying, tex, tinfo, np.zeros_like(ka), np.zeros_like(ka),
                     np.full(len(ka), DIFFUSE, np.int64))


class Lighting(NamedTuple):
    """Everything the illumination model takes besides the point, packed once per frame; the
    kernels take it spread, (..., materials, lights, ...)."""

    materials: Materials
    lights: Lights


MAX_LIGHTS = 64  # every light is a term at every pixel (or vertex): the cost is pixels x lights. OpenGL has 8


def check_lights(count: int, where: str = "") -> None:
    """Refuse more than MAX_LIGHTS lights (`where` names the file or option they come from)."""
    if count > MAX_LIGHTS:
        raise ShadeError(f"{where}{': ' if where else ''}{count} lights, over the {MAX_LIGHTS} a picture may have "
                         "(each one costs a pass over every pixel); merge or drop some")


def rgb(value, name: str, low: float = 0.0) -> tuple[float, float, float]:
    """One number (grey) or three numbers r,g,b; finite and >= low."""
    v = np.asarray(value, dtype=np.float64).reshape(-1)
    if v.size == 1:
        v = np.repeat(v, 3)
    if v.size != 3 or not np.isfinite(v).all():
        raise ShadeError(f"{name} must be one number or three numbers r,g,b, got {value!r}")
    if (v < low).any():
        raise ShadeError(f"{name} must not be negative, got {tuple(float(x) for x in v)}")
    return tuple(float(x) for x in v)


@dataclass(frozen=True)
class Material:
    """Phong material: ambient ka, diffuse kd, specular ks reflectances (RGB) and exponent ns.
    A field left None comes from the mesh file's material, else from DEFAULT_MATERIAL."""

    ka: tuple | None = None
    kd: tuple | None = None
    ks: tuple | None = None
    ns: float | None = None
    texture: object = field(default=None, compare=False, repr=False)  # float H x W x 3 modulating kd (map_Kd)
    d: float | None = None   # opacity (MTL dissolve): the alpha of a transparent output; drawn opaque

    def checked(self) -> "Material":
        ns = None if self.ns is None else float(self.ns)
        if ns is not None and not (math.isfinite(ns) and ns >= 0.0):
            raise ShadeError(f"ns must be a number >= 0, got {self.ns}")
        return Material(*(None if v is None else rgb(v, n) for v, n in ((self.ka, "ka"), (self.kd, "kd"),
                                                                      (self.ks, "ks"))), ns, self.texture, self.d)

    def over(self, base: "Material") -> "Material":
        """This material where it says something, `base` elsewhere."""
        return Material(*(b if v is None else v for v, b in zip(
            (self.ka, self.kd, self.ks, self.ns, self.texture, self.d),
            (base.ka, base.kd, base.ks, base.ns, base.texture, base.d))))


DEFAULT_MATERIAL = Material(ka=(0.8, 0.8, 0.8), kd=(0.8, 0.8, 0.8), ks=(0.5, 0.5, 0.5), ns=32.0)


def material_tables(mesh, material: Material | None):
    """The kernels' material data for `mesh` with `material` over its file materials over
    DEFAULT_MATERIAL: tables ka, ks (k x 3), ns (k); per face its material fmat and kd fkd
    (flat's kd at the centroid: the mean of vertex colours); per vertex vmat and vkd; whether kd
    varies within faces (vertex colours), so that Phong interpolates it; and the textures packed
    (pack_textures)."""
    top = (material or Material()).checked()
    # a turntable or a benchmark asks again and again; the texture by identity (Material's equality
    # leaves it out), which the cached Material keeps alive, so its id cannot be reused meanwhile
    key = (top, id(top.texture))
    cache = mesh.__dict__.setdefault("_material_tables", {})
    tables = cache.get(key)
    if tables is None:  # (kept in a local: another thread's clear() cannot take it away)
        tables = _tables(mesh, top)
        cache.clear()
        cache[key] = tables
    return tables


def _tables(mesh, top):
    mats = [top.over(m).over(DEFAULT_MATERIAL) for m in (mesh.materials or (Material(),))]
    ka, kd, ks = (np.array([getattr(m, k) for m in mats], np.float64) for k in ("ka", "kd", "ks"))
    ns = np.array([m.ns for m in mats], np.float64)
    F, n = mesh.faces, len(mesh.vertices)
    fmat = np.zeros(len(F), np.int64) if mesh.face_material is None else mesh.face_material
    vmat = np.zeros(n, np.int64)
    vmat[F[:, ::-1].ravel()[::-1]] = np.repeat(fmat, 3)[::-1]  # a vertex's first face (materials split vertices)
    varying = mesh.vertex_kd is not None and top.kd is None
    if varying:
        vkd = mesh.vertex_kd
        fkd = mesh.vertex_kd[F].mean(axis=1)
    else:
        vkd, fkd = kd[vmat], kd[fmat]
    tex, tinfo = pack_textures([m.texture for m in mats])
    return Materials(ka, ks, ns, np.ascontiguousarray(fmat), np.ascontiguousarray(fkd), vmat, np.ascontiguousarray(vkd),
                     varying, tex, tinfo, np.zeros_like(ka), kd, np.full(len(ka), DIFFUSE, np.int64))


def pack_textures(textures):
    """Every material's texture (float H x W x 3, or None: a 1 x 1 white one, so texel() = 1 and
    kd is kept exactly) as one flat array and a table of (offset, width, height) per material."""
    flat, info, off = [], [], 0
    for t in textures:
        t = np.ones((1, 1, 3)) if t is None else np.asarray(t, np.float64)
        flat.append(t.reshape(-1))
        info.append((off, t.shape[1], t.shape[0]))
        off += t.size
    return np.ascontiguousarray(np.concatenate(flat)), np.array(info, np.int64)


VECTOR, DIRECTION, COLOUR, NUMBER = "vector", "direction", "colour", "number"
"""What a light's field is: three numbers x,y,z; three numbers not all zero; r,g,b or one number
for grey; one number. (A [[lights]] table lists its keys in this order: light_keys.)"""
WHATS = (VECTOR, DIRECTION, COLOUR, NUMBER)


@dataclass(frozen=True)
class LightField:
    """One field of a light as its --light text, recorded spec and [[lights]] table give it: what
    it is (VECTOR, DIRECTION, COLOUR, NUMBER), the label --light's messages give it, its metavar in
    the --light usage (light_usage), the value a [[lights]] table (or an omitted optional --light
    part) gives when it is left out (None: it must be given), and --light's check: `ok(value)` (and,
    for a DIRECTION, not all zero), else the message `bad` (formatted with value=)."""

    what: str
    label: str
    metavar: str
    default: object = None
    ok: Callable | None = None
    bad: str = ""

    def problem(self, value) -> str | None:
        """--light's message when `value` (parsed) fails this field's check, else None."""
        if (self.what == DIRECTION and not any(value)) or (self.ok is not None and not self.ok(value)):
            return self.bad.format(value=value)
        return None


IL = LightField(COLOUR, "light colour", "r,g,b", default=(1.0, 1.0, 1.0))

# A light type is a frozen dataclass declaring, as ClassVars, how it is written (a new one: its class
# here, its entry in LIGHT_TYPES, its physics in pack_lights and the kernel; and, since --help loads
# no numpy, its usage in --light's help text, cli/options.py):
#   kind      its name in --light's text, the recorded spec and a [[lights]] table's kind
#   record    the dataclass fields of its recorded spec [kind, ...] in order (None: an empty slot,
#             recorded as null); shade.options.light_record / light_from_record
#   text      the fields of its --light text kind:a:b... in order, the first `required` of them
#             required (cli/params.py LightSpec); cli/records.py cli_value writes them all
#   fields    {field name: LightField} for every name in record and text; a [[lights]] table's
#             keys are these names (shade/scene.py)
#   note      what --light's help says after its usage, or ""
# The kernels' side (the LIGHT record pack_lights fills, the kernel's per-kind term) is physics,
# and stays per kind: pack_lights and shade/kernels/lighting.py.


@dataclass(frozen=True)
class DirectionalLight:
    """A light at infinity; `direction` is the way the light travels, so L = normalize(-direction)."""

    direction: tuple = (1.0, -1.0, -1.0)
    Il: tuple = (1.0, 1.0, 1.0)

    kind: ClassVar[str] = "dir"
    record: ClassVar[tuple] = ("direction", "Il")
    text: ClassVar[tuple] = ("direction", "Il")
    required: ClassVar[int] = 1
    fields: ClassVar[dict] = {"direction": LightField(DIRECTION, "light direction", "dx,dy,dz",
                                                      bad="light direction must not be 0,0,0"), "Il": IL}
    note: ClassVar[str] = "the direction the light travels"


@dataclass(frozen=True)
class PointLight:
    """A point light; fatt = min(1, 1 / (a0 + a1 d + a2 d^2)), d the distance to the light."""

    position: tuple = (0.0, 0.0, 0.0)
    Il: tuple = (1.0, 1.0, 1.0)
    atten: tuple = (1.0, 0.0, 0.0)

    kind: ClassVar[str] = "point"
    record: ClassVar[tuple] = ("position", "Il")
    text: ClassVar[tuple] = ("position", "Il")
    required: ClassVar[int] = 1
    fields: ClassVar[dict] = {"position": LightField(VECTOR, "point light position", "x,y,z"), "Il": IL}
    note: ClassVar[str] = ""


_SPOT_BAD = "spot exponent must be >= 0 and its direction not 0,0,0"


@dataclass(frozen=True)
class SpotLight:
    """OpenGL spot: a point light aimed along `direction`; spot = max(-L.D, 0)^exponent inside `cutoff`."""

    position: tuple = (0.0, 0.0, 0.0)
    direction: tuple = (0.0, 0.0, -1.0)
    cutoff: float = 30.0     # half-angle of the cone, degrees; 180 = no cone
    exponent: float = 0.0
    Il: tuple = (1.0, 1.0, 1.0)
    atten: tuple = (1.0, 0.0, 0.0)

    kind: ClassVar[str] = "spot"
    record: ClassVar[tuple] = ("position", "Il", "direction", "cutoff", "exponent")
    text: ClassVar[tuple] = ("position", "direction", "cutoff", "exponent", "Il")
    required: ClassVar[int] = 3
    fields: ClassVar[dict] = {
        "position": LightField(VECTOR, "spot position", "x,y,z"),
        "direction": LightField(DIRECTION, "spot direction", "dx,dy,dz", bad=_SPOT_BAD),
        "cutoff": LightField(NUMBER, "spot cutoff", "cutoff", default=30.0,
                             ok=lambda c: 0.0 < c <= 90.0 or c == 180.0,
                             bad="spot cutoff must be in (0, 90] degrees or 180, got {value:g}"),
        "exponent": LightField(NUMBER, "spot exponent", "exponent", default=0.0, ok=lambda e: e >= 0.0, bad=_SPOT_BAD),
        "Il": IL}
    note: ClassVar[str] = ""


@dataclass(frozen=True)
class Headlight:
    """A light attached to the camera: a directional light travelling along the view direction
    (L = -forward, toward the eye), wherever the camera is."""

    Il: tuple = (1.0, 1.0, 1.0)

    kind: ClassVar[str] = "headlight"
    record: ClassVar[tuple] = (None, "Il")   # ['headlight', None, Il]: the slot of the others' vector is empty
    text: ClassVar[tuple] = ("Il",)
    required: ClassVar[int] = 0
    fields: ClassVar[dict] = {"Il": IL}
    note: ClassVar[str] = "a directional light along the view, attached to the camera"


LIGHT_TYPES = {cls.kind: cls for cls in (PointLight, DirectionalLight, SpotLight, Headlight)}
"""Every light type by its kind, in the order --light's help and the messages list them. The one
place a new light type is registered (its class declares the rest; pack_lights and the kernel's
_light give it its physics)."""


def light_type(light):
    """The registered class (LIGHT_TYPES) `light` is an instance of, or None."""
    return next((cls for cls in LIGHT_TYPES.values() if isinstance(light, cls)), None)


def light_usage(cls) -> str:
    """A light type's --light text form, e.g. spot:x,y,z:dx,dy,dz:cutoff[:exponent[:r,g,b]]."""
    metavars = [cls.fields[name].metavar for name in cls.text]
    optional = metavars[cls.required:]
    return ":".join([cls.kind] + metavars[:cls.required]) + "".join("[:" + m for m in optional) + "]" * len(optional)


def _either(words) -> str:
    words = list(words)
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def light_kinds() -> str:
    """The kinds, as messages list them: point, dir, spot or headlight."""
    return _either(LIGHT_TYPES)


def light_forms(notes: bool = False) -> str:
    """Every light type's --light text form, as messages list them (with `notes`: as --light's help
    does, each followed by its note in parentheses)."""
    return _either(light_usage(cls) + (f" ({cls.note})" if notes and cls.note else "") for cls in LIGHT_TYPES.values())


def light_keys() -> tuple:
    """A [[lights]] table's keys: kind, then every light type's fields, vectors, directions,
    colours, then numbers (each group in LIGHT_TYPES order)."""
    names = [name for cls in LIGHT_TYPES.values() for name in cls.fields]
    fields = {name: cls.fields[name] for cls in reversed(LIGHT_TYPES.values()) for name in cls.fields}
    return ("kind",) + tuple(sorted(dict.fromkeys(names), key=lambda n: WHATS.index(fields[n].what)))


def attach(lights, view) -> list:
    """The lights with every Headlight made a DirectionalLight along this view's direction."""
    return [DirectionalLight(direction=tuple(view.forward), Il=l.Il) if isinstance(l, Headlight) else l
            for l in lights]


def default_lights(view) -> list:
    """DESIGN default: one white directional light from the camera's upper left.

    In eye space the direction toward the light is normalize(-1, 1, 1), so it travels along -(that).
    """
    toward = view.eye_to_world_direction(np.array([-1.0, 1.0, 1.0]) / math.sqrt(3.0))
    return [DirectionalLight(direction=tuple(-toward))]


def _unit(v, name: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not np.isfinite(v).all() or not np.any(v != 0.0):
        raise ShadeError(f"{name} must be three finite numbers, not all zero, got {tuple(v)}")
    return v / np.linalg.norm(v)


def pack_lights(lights) -> np.ndarray:
    """Lights as an array of LIGHT records, checked."""
    check_lights(len(lights))
    table = np.zeros(len(lights), LIGHT)
    for i, light in enumerate(lights):
        if isinstance(light, Headlight):
            raise ShadeError("a headlight needs a camera to follow (lighting.attach); a screen triangle has none")
        if not isinstance(light, (DirectionalLight, PointLight, SpotLight)):
            raise ShadeError(f"not a light: {light!r}")
        table["Il"][i] = table["Isl"][i] = rgb(light.Il, "light colour Il")
        if isinstance(light, DirectionalLight):
            table["kind"][i] = DIRECTIONAL
            table["direction"][i] = _unit(light.direction, "light direction")
            continue
        pos = np.asarray(light.position, dtype=np.float64).reshape(-1)
        if pos.shape != (3,) or not np.isfinite(pos).all():
            raise ShadeError(f"light position must be three finite numbers, got {light.position!r}")
        a = np.asarray(light.atten, dtype=np.float64).reshape(-1)
        if a.shape != (3,) or not np.isfinite(a).all() or (a < 0).any() or not (a > 0).any():
            raise ShadeError(f"attenuation a0,a1,a2 must be three numbers >= 0, not all zero, got {light.atten!r}")
        table["kind"][i] = POINT
        table["position"][i], table["atten"][i] = pos, a
        if isinstance(light, SpotLight):
            if not (0.0 < light.cutoff <= 90.0 or light.cutoff == 180.0):
                raise ShadeError(f"spot cutoff must be in (0, 90] degrees or 180, got {light.cutoff}")
            if not light.exponent >= 0.0:
                raise ShadeError(f"spot exponent must be >= 0, got {light.exponent}")
            table["kind"][i] = SPOT
            table["direction"][i] = _unit(light.direction, "spot direction")
            table["cos_cutoff"][i] = math.cos(math.radians(light.cutoff))
            table["exponent"][i] = 0.0 if light.cutoff == 180.0 else light.exponent  # OpenGL: 180 is no spot, spot = 1
    return table
