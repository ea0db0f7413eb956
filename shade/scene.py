"""Scene files (TOML): meshes with transforms and materials, camera, lights and render options.

    mode = "phong"                 # any render option, by its name (size, ssaa, ambient, background ...)
    size = [640, 480]
    [camera]                       # eye, target, up, fov, near, far, azimuth, elevation, fit, ortho
    eye = [0, 1.5, 4]
    [material]                     # ka, kd, ks, ns for every mesh: over the files' materials,
    ks = 0.2                       #   under each mesh's own material below
    [[lights]]                     # kind = point | dir | spot | headlight; position, direction, Il,
    kind = "point"                 #   cutoff, exponent (as --light takes them; lighting.LIGHT_TYPES)
    position = [3, 3, 3]
    [[meshes]]                     # file (relative to the scene file) or shape ("sphere:3" ...)
    file = "knot.obj"
    scale = 0.5                    # a number or [sx, sy, sz]; then rotate (degrees about x, y, z,
    rotate = [0, 30, 0]            #   in that order), then translate
    translate = [1, 0, 0]
    material = { kd = [0.8, 0.2, 0.2] }   # over this mesh's own materials and colours

Scene.options keeps the file's options named as the render command's ([camera] keys at the top
level, [[lights]] as light objects, atten applying to every point and spot light); Scene.render_options
makes them one shade.Options through Options.from_record, as the command line does with its own
flags, which (--ka ... included) override everything in the file.

A scene file is someone else's text, so it is bounded before it costs anything: a regular file
of at most MAX_SCENE_BYTES (a FIFO or a device is refused, never waited on), at most MAX_MESHES
[[meshes]], and Scene.mesh refuses more than max_faces faces in all (MAX_FACES unless the caller,
or `shade render --max-faces`, says otherwise), counted from the shape specs and from each file,
read once however often it is listed, before any mesh is made. The file cannot raise a limit:
max_pixels and threads are the command line's (or the Python caller's), never the file's.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import files
from .errors import ShadeError
from .mesh import MAX_FACES  # all the meshes of a scene in all, as for one mesh
from .options import CAMERA_KEYS, MATERIAL_KEYS, OUTPUT_KEYS, RECORDED, Options

MESH_KEYS = ("file", "shape", "scale", "rotate", "translate", "material")
# The render options a scene sets at its top level (the camera's in [camera], the lights in
# [[lights]], the material in [material]) and the output's settings, but for png_compression
OPTION_KEYS = tuple(k for k in RECORDED if k not in CAMERA_KEYS + MATERIAL_KEYS + ("lights",)) + \
    tuple(k for k in OUTPUT_KEYS if k != "png_compression")
COMMAND_LINE_ONLY = {"max_pixels": "--max-pixels", "threads": "--threads"}  # limits and the machine: not a file's
MAX_SCENE_BYTES = 1 << 20  # a scene lists meshes, it does not hold them: 1 MiB is thousands of [[meshes]]
MAX_MESHES = 10_000


@dataclass(eq=False)
class Scene:
    """A parsed scene file: its meshes (source, 4x4 transform, Material) and its options, named
    as the render command's (camera keys and lights included: eye, fov, lights ...)."""

    path: str
    meshes: list = field(default_factory=list)
    options: dict = field(default_factory=dict)

    def mesh(self, normals: str = "mean", max_faces: int = MAX_FACES):
        """Every mesh loaded, transformed, with its material over its own, as one shade.Mesh.
        Refuses, before making any shape or copy, more than max_faces faces in all: shapes
        counted from their specs, each file read once (by real path, and by device and inode: hard
        links too) and counted once per [[meshes]] listing it; all the files share one unpack budget."""
        import trimesh

        from .mesh import combine, load_mesh
        from . import shapes

        files, notes = self._read_files(max_faces)
        parts = []
        for m in self.meshes:
            key = m["shape"] or m["file"]
            if key not in files:  # a shape, made once however often it is listed
                files[key] = shapes.make(key)
            loaded = files[key]
            scene = trimesh.Scene()
            if isinstance(loaded, trimesh.Scene):
                for node in loaded.graph.nodes_geometry:
                    T, name = loaded.graph[node]
                    scene.add_geometry(loaded.geometry[name], transform=m["transform"] @ T)
            else:
                scene.add_geometry(loaded, transform=m["transform"])
            parts.append((load_mesh(scene, normals=normals, max_faces=max_faces), m["material"]))
        combined = combine(parts, name=os.path.splitext(os.path.basename(self.path))[0])
        return dataclasses.replace(combined, notes=notes)  # what the loader noticed (a missing .mtl ...)

    def render_options(self, **fields) -> Options:
        """The scene's options as one shade.Options (Options.from_record), `fields` over them."""
        return Options.from_record(self.options, **fields)

    def render_kwargs(self) -> dict:
        """render_options() as shade.render's keyword arguments: shade.render(scene.mesh(), **these)."""
        o = self.render_options()
        return {f.name: getattr(o, f.name) for f in dataclasses.fields(o)}

    def _read_files(self, max_faces: int) -> tuple[dict, tuple]:
        """Each distinct file of the scene, read once ({path: loaded}, and the loader's notes on them,
        each starting with the file's name), while the faces of every
        [[meshes]] are counted against max_faces: the shapes' from their specs first, then each
        file's as it is read, so a scene over the budget stops before the next file or any copy."""
        from . import shapes
        from .loaders import Budget, count_faces, max_unpacked, read as _read

        if isinstance(max_faces, bool) or not isinstance(max_faces, int) or max_faces < 1:
            raise ShadeError(f"max_faces must be a positive whole number, got {max_faces!r}")
        total = sum(shapes.faces(m["shape"]) for m in self.meshes if m["shape"] is not None)
        self._check_faces(total, max_faces)
        budget = Budget(max_unpacked())  # one for all the scene's files: the limit is the scene's
        # read: (loaded, faces) by the file's real path (./a.obj, a link to it: once);
        # same: the real path by (device, inode), so that hard links are read once too
        files, read, same, notes = {}, {}, {}, []
        for m in self.meshes:
            if m["file"] is None:
                continue
            real = os.path.realpath(m["file"])
            if real not in read:
                try:
                    st = os.stat(real)
                    real = same.setdefault((st.st_dev, st.st_ino), real)
                except OSError:
                    pass  # _read says what is wrong with it
            if real not in read:
                loaded, said = _read(m["file"], budget=budget)
                read[real] = loaded, count_faces(loaded)
                notes += [f"{os.path.basename(m['file'])}: {note}" for note in said]
            files[m["file"]] = read[real][0]
            total += read[real][1]
            self._check_faces(total, max_faces)
        return files, tuple(notes)

    def _check_faces(self, total: int, max_faces: int) -> None:
        if total > max_faces:
            raise ShadeError(f"scene {self.path}: its [[meshes]] have {total} faces or more, over the budget of "
                             f"{max_faces}; raise it (--max-faces, or mesh(max_faces=)) to render it anyway")


def _vec(value, where, n=3):
    try:
        v = [float(x) for x in (value if isinstance(value, (list, tuple)) else [value])]
    except (TypeError, ValueError):
        v = []
    if len(v) not in ((1, n) if n == 3 else (n,)) or not all(math.isfinite(x) for x in v):
        raise ShadeError(f"{where} must be {'one number or ' if n == 3 else ''}{n} numbers, got {value!r}")
    return tuple(v * n if len(v) == 1 else v)


def _unknown(table: dict, allowed, where):
    extra = sorted(set(table) - set(allowed))
    if extra:
        raise ShadeError(f"{where}: unknown key {extra[0]!r}; use {', '.join(allowed)}")


def transform(scale=1.0, rotate=(0.0, 0.0, 0.0), translate=(0.0, 0.0, 0.0)) -> np.ndarray:
    """M = T Rz Ry Rx S: scale, then rotate about x, y and z (degrees), then translate."""
    S = np.diag(list(scale) + [1.0])
    M = S
    for axis, deg in enumerate(rotate):
        c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        R = np.eye(4)
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        M = R @ M
    M[:3, 3] = translate
    return M


def load_scene(path) -> Scene:
    """Parse a scene file (see the module docstring); raise ShadeError naming what is wrong."""
    try:
        return _load(path)
    except ShadeError:
        raise
    except RecursionError:  # tomllib (and repr) recurse into nested arrays and tables
        raise ShadeError(f"scene {os.fspath(path)}: arrays or tables nested too deeply; "
                         "see meshes/scene.toml for every key") from None
    except (TypeError, ValueError, AttributeError, KeyError) as exc:  # a value of the wrong kind somewhere
        raise ShadeError(f"scene {os.fspath(path)}: {exc}; see meshes/scene.toml for every key") from None


def _read_bytes(path: str) -> bytes:
    """The content of a regular file of at most MAX_SCENE_BYTES, opened without blocking, so that
    a FIFO or a device is refused instead of waited on."""
    try:
        data = files.read_regular(path, MAX_SCENE_BYTES)
    except FileNotFoundError:
        raise ShadeError(f"scene file not found: {path}") from None
    except files.NotRegular:
        raise ShadeError(f"scene {path} is not a regular file (a folder, FIFO or device); give a .toml file") from None
    except OSError as exc:
        raise ShadeError(f"cannot read scene {path}: {exc.strerror or exc}") from None
    if len(data) > MAX_SCENE_BYTES:
        raise ShadeError(f"scene {path} is larger than {MAX_SCENE_BYTES >> 10} KiB; a scene lists its meshes "
                         "(file = ...), it does not hold them")
    return data


def _table(data, key, path, many=False):
    """data[key] as a table (or, with many, a list of tables), or a ShadeError naming it."""
    value = data.get(key, [] if many else {})
    ok = isinstance(value, list) and all(isinstance(v, dict) for v in value) if many else isinstance(value, dict)
    if not ok:
        raise ShadeError(f"{path}: {key} must be {'[[' + key + ']] tables' if many else 'a [' + key + '] table'}, "
                         f"got {value!r}")
    return value


def _light(table: dict, where: str):
    """One [[lights]] table as its light: kind names the type (lighting.LIGHT_TYPES), the other keys
    its fields (numbers as float, the rest as _vec: one number or three), a field left out its
    default (lighting.LightField.default; none: it must be given)."""
    from .lighting import COLOUR, LIGHT_TYPES, NUMBER, light_keys, light_kinds

    _unknown(table, light_keys(), where)
    kind = table.get("kind")
    cls = LIGHT_TYPES.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ShadeError(f"{where}: kind must be {light_kinds()}, got {kind!r}")
    fields = sorted(cls.fields.items(), key=lambda item: item[1].what != COLOUR)  # the colours read first
    return cls(**{name: float(table.get(name, f.default)) if f.what == NUMBER else
                  _vec(table.get(name, f.default), f"{where} {name}") for name, f in fields})


def _load(path) -> Scene:
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib
    from .lighting import Material, check_lights

    path = os.fspath(path)
    text = _read_bytes(path)
    try:
        data = tomllib.loads(text.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ShadeError(f"cannot read scene {path}: {exc}") from exc
    for key, option in COMMAND_LINE_ONLY.items():
        if key in data:
            raise ShadeError(f"{path}: {key} cannot come from a scene file; give {option} on the command line "
                             f"(or {key}= to shade.render)")
    _unknown(data, OPTION_KEYS + ("camera", "material", "lights", "meshes"), path)
    options = {k: v for k, v in data.items() if k in OPTION_KEYS}
    camera = _table(data, "camera", path)
    _unknown(camera, CAMERA_KEYS, f"{path} [camera]")
    options.update(camera)
    material = _table(data, "material", path)
    _unknown(material, MATERIAL_KEYS, f"{path} [material]")
    base = Material(**material).checked()  # under each mesh's own [[meshes]] material, over the files'

    lights = []
    tables = _table(data, "lights", path, many=True)
    check_lights(len(tables), f"{path} [[lights]]")  # before any of them is read
    for k, light in enumerate(tables):
        lights.append(_light(light, f"{path} [[lights]] {k + 1}"))
    if lights:
        options["lights"] = lights
    meshes = []
    tables = _table(data, "meshes", path, many=True)
    if len(tables) > MAX_MESHES:
        raise ShadeError(f"{path} has {len(tables)} [[meshes]], over the {MAX_MESHES} a scene may list; "
                         "merge them into fewer files")
    for k, m in enumerate(tables):
        where = f"{path} [[meshes]] {k + 1}"
        _unknown(m, MESH_KEYS, where)
        if ("file" in m) == ("shape" in m):
            raise ShadeError(f"{where}: give a file or a shape (one of the two)")
        file = None if "file" not in m else os.path.join(os.path.dirname(os.path.abspath(path)), m["file"])
        mat = _table(m, "material", where)
        _unknown(mat, MATERIAL_KEYS, f"{where} material")
        if "shape" in m:
            from . import shapes

            if not shapes.is_shape(m["shape"]):
                raise ShadeError(f"{where}: shape must be one of {', '.join(shapes.SHAPES)} (e.g. \"sphere:3\"), "
                                 f"got {m['shape']!r}")
            shapes.faces(m["shape"])  # checks its parameters (and its size) without making it
        meshes.append(dict(file=file, shape=m.get("shape"), material=Material(**mat).checked().over(base),
                           transform=transform(_vec(m.get("scale", 1.0), f"{where} scale"),
                                               _vec(m.get("rotate", [0, 0, 0]), f"{where} rotate"),
                                               _vec(m.get("translate", [0, 0, 0]), f"{where} translate"))))
    if not meshes:
        raise ShadeError(f"{path} has no [[meshes]]; add one with file = \"...\" or shape = \"sphere:3\"")
    return Scene(path, meshes, options)
