"""Reading mesh files that other people made, for pipeline stage 1 (shade.mesh builds the Mesh).

load() turns a source (a file, a built-in shape, a trimesh object) into checked arrays: the
Part of each mesh it holds (vertices, faces, stored normals, material, colours, uv), joined.
trimesh parses; this module decides what trimesh is given. Only regular files are opened (a
FIFO or a device as the mesh, an MTL, a texture or a glTF buffer would block or never end),
archives (.zip, .tar.gz, .tar.bz2, .bz2) are unpacked here under a byte budget (only their mesh
files, and the companions a mesh names when trimesh asks for them), and the headers that
trimesh would trust are checked against the file's size first: a glTF's accessors are charged
to the budget, and so are textures (24 bytes a texel, from the image's size before decoding; one
past the budget is left out with a note). Some files
trimesh misreads are rewritten in memory: OBJ relative indices and `1.#IND`-style numbers,
PLY headers whose lines end in a bare CR, PLY triangle strips, binary OFF.
"""
from __future__ import annotations

import bz2
import io
import json
import math
import logging
import os
import re
import stat
import tarfile
import warnings
import zipfile
from typing import NamedTuple

import numpy as np

from . import shapes
from .errors import ShadeError
from .options import MAX_FACES  # faces a mesh (or a scene's meshes in all) may have
from .files import NotRegular, open_regular

MAX_UNPACKED = 1 << 30  # bytes an archive may unpack to, and a mesh's companion files may add
MAX_UNPACKED_ENV = "SHADE_MAX_UNPACKED"
ARCHIVES = ("zip", "tar.gz", "tar.bz2", "bz2")
CHUNK = 1 << 20
MAX_ARCHIVE_MESHES = 1000  # mesh files in one archive (each is a trimesh load)
MAX_ARCHIVE_MEMBERS = 10_000  # headers of a tar archive walked (each a Python object while read)
MAX_NODES = 10_000  # glTF nodes (trimesh walks their tree once per geometry)
TEXEL_BYTES = 24  # a texel as the renderer keeps it: RGB float64
MAX_COORDINATE = 1e100  # coordinates beyond this, or a mesh smaller than MIN_EXTENT, are refused:
MIN_EXTENT = 1e-100     # the camera's squares and cross products must stay normal float64 numbers

# trimesh reports missing companions only in its debug log; these are the ones a user should see
_LOG_NOTES = ("unable to load materials", "failed to load image", "not loaded")


class _Notes(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.notes: list[str] = []

    def emit(self, record):
        message = record.getMessage().splitlines()[0].strip()
        if any(key in message for key in _LOG_NOTES) and message not in self.notes:
            self.notes.append(message)


def max_unpacked(value: int | None = None) -> int:
    """The unpacking limit: `value` if given, else $SHADE_MAX_UNPACKED, else MAX_UNPACKED."""
    if value is None:
        text = os.environ.get(MAX_UNPACKED_ENV, "").strip()
        if not text:
            return MAX_UNPACKED
        try:
            value = int(text)
        except ValueError:
            raise ShadeError(f"{MAX_UNPACKED_ENV}={text!r} must be a whole number of bytes") from None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ShadeError(f"max_unpacked must be a positive number of bytes, got {value!r}")
    return value


class _Budget:
    """The bytes a mesh may still unpack or pull in; take() refuses past the limit."""

    def __init__(self, limit: int):
        self.limit, self.left = limit, limit
        self.notes: list[str] = []  # what was left out to stay under the limit (a texture ...)

    def take(self, n: int, what: str) -> None:
        """Take n bytes; `what` begins the error, e.g. 'the archive a.zip unpacks to'."""
        self.check(n, what)
        self.left -= n

    def check(self, n: int, what: str) -> None:
        """Refuse n more bytes if they do not fit (without taking them)."""
        if n > self.left:
            raise ShadeError(f"{what} more than {self.limit} bytes{_human(self.limit)}, the limit for a "
                             f"mesh's data; if you trust the file, raise it with the environment variable "
                             f"{MAX_UNPACKED_ENV}=BYTES (max_unpacked= in Python)")

    def read(self, f, what: str) -> bytes:
        """All of file object f, in chunks, taking each from the budget (whatever a header said),
        gathered in one growing buffer whose bytes are handed over uncopied."""
        out = io.BytesIO()
        while chunk := f.read(min(CHUNK, self.left + 1)):
            self.take(len(chunk), what)
            out.write(chunk)
            del chunk
        return out.getvalue()  # the buffer itself (CPython shares it), not a copy

    def limit_text(self) -> str:
        """How the limit reads in a note: '1073741824 bytes (1 GiB), the limit ...; raise it ...'."""
        return (f"{self.limit} bytes{_human(self.limit)}, the limit for a mesh's data; raise it with the "
                f"environment variable {MAX_UNPACKED_ENV}=BYTES (max_unpacked= in Python)")


def _human(n: int) -> str:
    """' (1.5 GiB)' for a byte count of a KiB or more."""
    for unit, shift in (("GiB", 30), ("MiB", 20), ("KiB", 10)):
        if n >= 1 << shift:
            return f" ({n / (1 << shift):.3g} {unit})"
    return ""


def _regular_bytes(path, budget: _Budget | None = None, label: str = "") -> bytes:
    """The bytes of a regular file, opened without blocking (a FIFO opens at once) and refused
    unless fstat says it is a regular file."""
    with open_regular(path, label) as f:
        if budget is None:
            return f.read()
        budget.check(os.fstat(f.fileno()).st_size, f"{label or path} is")
        return budget.read(f, f"{label or path} is")


def companion_candidates(name: str) -> tuple:
    """The names a companion file `name` (an MTL, a texture, a buffer a mesh names) is looked for
    under, as trimesh's FilePathResolver tries them: as given, without a leading '/', its last part."""
    return name.strip(), name.strip().lstrip("/"), os.path.split(name)[-1]


def _resolver(source: str, budget: _Budget):
    """trimesh's FilePathResolver (companions inside the mesh's folder) that reads only regular
    files and counts their bytes in the budget."""
    import trimesh

    class Resolver(trimesh.resolvers.FilePathResolver):
        def get(self, name: str) -> bytes:
            for candidate in companion_candidates(name):
                try:
                    path = self.absolute(candidate)
                except ValueError:
                    continue
                if path.exists():
                    return _regular_bytes(path, budget, f"{name} (named by the mesh)")
            try:
                self.absolute(name)
            except ValueError:
                raise FileNotFoundError(f"{name} (named by the mesh) is outside the mesh's folder; shade reads "
                                        "companion files only from the mesh's folder and below") from None
            raise FileNotFoundError(name)

        def namespaced(self, namespace: str):
            return _resolver(os.path.join(self.parent, namespace, "x"), budget)

    return Resolver(source)


def _reason(exc: BaseException) -> str:
    reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if isinstance(exc, OSError) and not isinstance(exc, NotRegular) and exc.strerror:
        reason = exc.strerror
    return reason


def read(path: str, limit: int | None = None, budget: _Budget | None = None):
    """trimesh's reading of a mesh file with the errors a user can act on; returns (loaded,
    notes from trimesh's log and of what was left out). `limit`: see max_unpacked(); `budget`:
    one shared by several files (a scene's), instead of a new one of `limit` bytes."""
    import trimesh
    from PIL import Image

    budget = budget or _Budget(max_unpacked(limit))
    if not os.path.exists(path):
        raise ShadeError(f"mesh file not found: {path}")
    if os.path.isdir(path):
        raise ShadeError(f"{path} is a folder, not a mesh file")
    if not stat.S_ISREG(os.stat(path).st_mode):
        raise ShadeError(f"{path} is not a regular file (a FIFO, device or socket?); give shade a mesh file")
    if not os.access(path, os.R_OK):
        raise ShadeError(f"cannot read mesh {path}: permission denied")
    if os.path.getsize(path) == 0:
        raise ShadeError(f"{path} is empty (0 bytes); shade renders triangle meshes")
    log = logging.getLogger("trimesh")
    notes, level = _Notes(), log.level
    log.addHandler(notes)
    log.setLevel(logging.DEBUG)
    ext = trimesh.util.split_extension(path).lower()
    budget.notes = []
    pixels, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None  # a texture's size is charged to the
    try:                                                           # budget instead (_charge_textures)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            warnings.simplefilter("ignore", RuntimeWarning)  # numpy's, of values refused or left out
            data = _regular_bytes(path)
            if ext in ARCHIVES:
                loaded = _archive(path, data, ext, budget)
            else:
                loaded = _load(data, ext, _resolver(path, budget), path, budget)
    except ShadeError:
        raise
    except Exception as exc:  # trimesh raises many types; the user needs the file and the reason
        raise ShadeError(f"cannot read mesh {path}: {_reason(exc)}") from exc
    finally:
        Image.MAX_IMAGE_PIXELS = pixels
        log.removeHandler(notes)
        log.setLevel(level)
    return loaded, notes.notes + [n for n in budget.notes if n not in notes.notes]


class _FaceIndex(Exception):
    """An IndexError of a format whose faces index its vertices (OBJ, OFF, PLY): said as such."""


# ---- what trimesh loaded, as the parts of one mesh -----------------------------------------------

class Part(NamedTuple):
    """One triangle mesh of what a file holds (a Scene has one per node that places a geometry)."""

    vertices: np.ndarray        # (n, 3) float64, the node's transform applied
    faces: np.ndarray           # (m, 3) int64, CCW = front (flipped back by a mirroring transform)
    normals: np.ndarray | None  # (n, 3) unit normals stored in the file, transformed, or None
    material: object            # the lighting.Material the file gives, or None
    kd: np.ndarray | None       # (n, 3) vertex colours, or None; face colours become one vertex per corner
    uv: np.ndarray | None       # (n, 2) texture coordinates, when the material has a texture


class MeshData(NamedTuple):
    """A mesh source read and checked, its parts joined into arrays (welded by mesh.load_mesh)."""

    path: str                           # what error messages name: the path, the shape spec or "mesh"
    name: str                           # Mesh.name: the file's stem ("mesh" for a trimesh object)
    notes: tuple                        # what the reading noticed (a missing .mtl or texture ...)
    vertices: np.ndarray                # (n, 3) float64, finite, within MAX_COORDINATE
    faces: np.ndarray                   # (m, 3) int64 into vertices
    normals: np.ndarray | None          # (n, 3) stored in the file, when every part has them
    materials: tuple                    # one per part when any part has a material or colours, else ()
    face_material: np.ndarray | None    # (m,) int64 into materials
    vertex_material: np.ndarray | None  # (n,) float64 material of each vertex, for the weld
    kd: np.ndarray | None               # (n, 3) colours, where any part has them
    uv: np.ndarray | None               # (n, 2), where any part is textured


def load(source, limit: int | None = None, max_faces: int = MAX_FACES) -> MeshData:
    """Read a mesh file (any format trimesh reads, archives too), make a built-in shape
    ('sphere:3', see shapes.py), or take a trimesh.Trimesh/Scene; refuse more than max_faces
    faces before any is copied, then gather its parts and check their vertices. `limit`: see
    max_unpacked()."""
    name, notes = "mesh", []
    if isinstance(source, str) and shapes.is_shape(source) and not os.path.exists(source):
        check_faces(source, shapes.faces(source), max_faces)
        loaded, path, name = shapes.make(source), source, stem(source)
    elif isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        name = stem(path)
        loaded, notes = read(path, limit)
    else:
        loaded = source
        path = "mesh"
    check_faces(path, count_faces(loaded), max_faces)
    with np.errstate(invalid="ignore", over="ignore"):  # NaN or inf vertices are refused below, quietly
        parts = parts_of(loaded)
    if not parts:
        raise ShadeError(f"{path} has no triangle faces (empty, truncated, or a point cloud?); "
                         "shade renders triangle meshes")
    for p in parts:
        if p.faces.size and (p.faces.min() < 0 or p.faces.max() >= len(p.vertices)):
            raise ShadeError(f"{path}: faces index vertices that do not exist (only {len(p.vertices)} vertices)")
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts])
    vertices = np.concatenate([p.vertices for p in parts])
    faces = np.concatenate([p.faces + o for p, o in zip(parts, offsets)])
    stored = None if any(p.normals is None for p in parts) else np.concatenate([p.normals for p in parts])
    materials, face_material, vmat, colours = _materials(parts)
    uv = None
    if any(p.uv is not None for p in parts):  # textures: vertices split along UV seams
        uv = np.concatenate([p.uv if p.uv is not None else np.zeros((len(p.vertices), 2)) for p in parts])
    finite_rows = np.isfinite(vertices).all(axis=1)
    if not finite_rows.all():
        bad = np.flatnonzero(~finite_rows)
        raise nonfinite_error(path, len(bad), int(bad[0]) + 1)  # numbered from 1 in the file's order
    if np.abs(vertices).max() > MAX_COORDINATE:
        raise ShadeError(f"{path}: coordinates reach {np.abs(vertices).max():.3g}; shade handles up to "
                         f"{MAX_COORDINATE:g}: scale the mesh down")
    extent = float(np.ptp(vertices, axis=0).max())
    if 0.0 < extent < MIN_EXTENT:
        raise ShadeError(f"{path}: the mesh is only {extent:.3g} across; shade handles sizes from {MIN_EXTENT:g}: "
                         "scale the mesh up")
    return MeshData(path, name, tuple(notes), vertices, faces, stored, materials, face_material, vmat, colours, uv)


def parts_of(loaded) -> list[Part]:
    """The Part of every triangle mesh in `loaded`, a Trimesh or a Scene whose node transforms
    are applied (normals by the inverse transpose, faces flipped by a mirroring transform so that
    CCW stays the front)."""
    import trimesh

    from .mesh import _normalize_rows

    check_vertices(loaded, "the mesh")

    def stored(m):
        n = m._cache.cache.get("vertex_normals")  # normals read from the file; computed ones are not cached
        return None if n is None or len(n) != len(m.vertices) else np.asarray(n, dtype=np.float64)

    def part(g, V, F, N):
        material, kd, uv = _surface(g)
        if kd is not None and len(kd) == len(F):  # face colours: one vertex per corner, welded again later
            V, N, kd = V[F.ravel()], None if N is None else N[F.ravel()], np.repeat(kd, 3, axis=0)
            F = np.arange(3 * len(F)).reshape(-1, 3)
        return Part(V, F, N, material, kd, uv)

    if isinstance(loaded, trimesh.Trimesh):
        return [part(loaded, np.asarray(loaded.vertices, np.float64), np.asarray(loaded.faces, np.int64),
                     stored(loaded))]
    if not isinstance(loaded, trimesh.Scene):
        return []
    parts = []
    for node in loaded.graph.nodes_geometry:
        T, name = loaded.graph[node]
        g = loaded.geometry.get(name)
        if not isinstance(g, trimesh.Trimesh) or len(g.faces) == 0:
            continue
        A, t = np.asarray(T[:3, :3], np.float64), np.asarray(T[:3, 3], np.float64)
        V = np.asarray(g.vertices, np.float64) @ A.T + t
        F = np.asarray(g.faces, np.int64)
        N = stored(g)
        if N is not None:  # (A^-T n) as rows; a singular A (a scale of 0) squashes the part flat: its
            try:               # faces have zero area, and the pseudo-inverse keeps its normals finite
                inverse = np.linalg.inv(A)
            except np.linalg.LinAlgError:
                inverse = np.linalg.pinv(A)
            N = _normalize_rows(N @ inverse)
        if np.linalg.det(A) < 0:
            F = F[:, ::-1]
        parts.append(part(g, V, F, N))
    return parts


def _materials(parts: list[Part]):
    """(materials, face_material, per-vertex material id for the weld, per-vertex colours) of the
    parts: one material per part that has one; colours where any part has them (the others get
    their material's kd, else DEFAULT_MATERIAL's)."""
    from .lighting import DEFAULT_MATERIAL, Material

    if all(p.material is None for p in parts) and all(p.kd is None for p in parts):
        return (), None, None, None
    materials = tuple(p.material or Material() for p in parts)
    face_material = np.concatenate([np.full(len(p.faces), k, np.int64) for k, p in enumerate(parts)])
    vmat = np.concatenate([np.full(len(p.vertices), k, np.float64) for k, p in enumerate(parts)])
    colours = None
    if any(p.kd is not None for p in parts):
        colours = np.concatenate([p.kd if p.kd is not None else
                                  np.tile(m.over(DEFAULT_MATERIAL).kd, (len(p.vertices), 1))
                                  for p, m in zip(parts, materials)])
    return materials, face_material, vmat, colours


def stem(source) -> str:
    """A file name stem for a mesh path or a built-in shape spec ('torus:32,16' -> 'torus-32-16'):
    what default output names start with, so characters that are not printable (a name a PNG
    record or a folder can hold) become '_'."""
    source = os.fspath(source)
    if shapes.is_shape(source) and not os.path.exists(source):
        return re.sub(r"[:,]", "-", source)
    return "".join(c if c.isprintable() else "_" for c in os.path.splitext(os.path.basename(source))[0])


def count_faces(loaded) -> int:
    """The faces a trimesh object draws: a Scene's geometries once per node that places them (a
    glTF can place one stored mesh thousands of times)."""
    import trimesh

    if isinstance(loaded, trimesh.Scene):
        return sum(len(getattr(loaded.geometry.get(loaded.graph[node][1]), "faces", ()))
                   for node in loaded.graph.nodes_geometry)
    return len(getattr(loaded, "faces", ()))


def check_faces(source, faces: int, max_faces: int) -> None:
    """Refuse a mesh of more than max_faces faces (about 280 bytes each to render)."""
    if isinstance(max_faces, bool) or not isinstance(max_faces, int) or max_faces < 1:
        raise ShadeError(f"max_faces must be a positive whole number, got {max_faces!r}")
    if faces > max_faces:
        raise ShadeError(f"{source} has {faces} faces, over the budget of {max_faces}; raise it (--max-faces {faces}, "
                         "or max_faces= in Python) to render it anyway")



# ---- archives ------------------------------------------------------------------------------------

class _Members:
    """An archive's regular files, unpacked only when asked for: mesh files by _archive, the
    companions they name by trimesh through resolver(); each charged to the budget as read."""

    def __init__(self, path: str, data: bytes, ext: str, budget: _Budget):
        self.path, self.ext, self.budget = path, ext, budget
        self.what = f"the archive {path} unpacks to"
        if ext == "zip":
            self.archive = zipfile.ZipFile(io.BytesIO(data))
            infos = [i for i in self.archive.infolist() if not i.is_dir()]
            budget.check(sum(i.file_size for i in infos), self.what)  # what it says; then what really comes out
            self.infos = {i.filename: i for i in infos}
        elif ext == "bz2":
            self.archive, self.infos = bz2.BZ2File(io.BytesIO(data)), {os.path.basename(path)[:-4]: None}
        else:
            self.archive, self.infos = tarfile.open(fileobj=io.BytesIO(data), mode="r:" + ext[4:]), {}
            headers = 0
            while (info := self.archive.next()) is not None:  # walked once (decompressed to be skipped)
                self.archive.members = []  # tarfile would keep every header; infos keeps the files
                headers += 1
                if headers > MAX_ARCHIVE_MEMBERS:
                    raise ShadeError(f"{path} holds more than {MAX_ARCHIVE_MEMBERS} members, over what an "
                                     "archive may hold; unpack it and render the meshes you need")
                budget.take(tarfile.BLOCKSIZE, self.what)  # a header: a stream of empty members is bounded too
                if info.isfile():
                    budget.take(info.size, self.what)
                    self.infos[info.name] = info

    def read(self, name: str) -> bytes:
        info = self.infos[name]
        if self.ext == "zip":
            with self.archive.open(info) as f:
                return self.budget.read(f, self.what)
        if self.ext == "bz2":
            return self.budget.read(self.archive, self.what)
        # tar: already charged by the walk; read into one buffer of the size the header gives
        f = self.archive.extractfile(info)
        return _Budget(info.size).read(f, self.what)

    def resolver(self):
        """trimesh's ZipResolver over the members, each read (and charged) when trimesh asks."""
        import trimesh

        members = self

        class Lazy(dict):
            def __getitem__(self, name):
                return io.BytesIO(members.read(name))

        return trimesh.resolvers.ZipResolver(Lazy.fromkeys(self.infos))

    def close(self):
        self.archive.close()


def _archive(path: str, data: bytes, ext: str, budget: _Budget):
    """A Scene of every mesh in an archive (what trimesh would load from it), each read like a
    file; companions come from the archive itself, unpacked only when a mesh names them."""
    import trimesh

    members = _Members(path, data, ext, budget)
    try:
        formats = set(trimesh.exchange.load.mesh_formats()) - set(ARCHIVES)
        meshes = [(name, kind) for name in members.infos
                  if (kind := trimesh.util.split_extension(name).lower()) in formats]
        if len(meshes) > MAX_ARCHIVE_MESHES:
            raise ShadeError(f"{path} holds {len(meshes)} mesh files, over the {MAX_ARCHIVE_MESHES} an archive "
                             "may hold; unpack it and render the meshes you need")
        loaded = []
        for name, kind in meshes:
            blob = members.read(name)
            try:
                loaded.append(_load(blob, kind, members.resolver(), f"{path}: {name}", budget))
            except ShadeError:
                raise
            except Exception as exc:
                raise ShadeError(f"cannot read mesh {path}: {name} in the archive: {_reason(exc)}") from exc
            del blob
    finally:
        members.close()
    if not loaded:
        raise ShadeError(f"{path} holds no mesh file that shade reads ({', '.join(sorted(formats))})")
    return trimesh.scene.scene.append_scenes(loaded)


# ---- one file's bytes ----------------------------------------------------------------------------

def _load(data: bytes, ext: str, resolver, where: str, budget: _Budget):
    """trimesh.load of a mesh file's bytes, with the checks and fixes of its format."""
    import trimesh

    strips = None
    if data[:4] == b"PK\x03\x04":  # 3MF, ZAE, 3DXML: zip files that trimesh unpacks whole (to the sizes declared)
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            budget.check(sum(i.file_size for i in z.infolist()), f"{where} unpacks to")
    if ext == "stl" and (why := _stl_truncated(data)):
        raise ShadeError(f"cannot read mesh {where}: {why}")
    if ext == "ply":
        data, strips = _ply(data, where)
    if ext == "off":
        if (m := _OFF_KEYWORD.match(data)) and m[2].upper() in (b"OFF", b"COFF") and not m[2].isupper():
            data = data[:m.start(2)] + m[2].upper() + data[m.end(2):]  # trimesh knows only OFF and COFF
        if _BINARY_OFF.match(data):
            return _binary_off(data, where)
        _check_off(data, where)
    if ext == "obj":
        data = _fix_obj(data)
    if ext in ("gltf", "glb"):
        _check_gltf(data, ext, where, budget)
    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=ext, resolver=resolver, process=False)
    except IndexError as exc:
        if ext not in ("obj", "off", "ply"):  # formats whose faces index their vertices
            raise
        raise _FaceIndex(f"a face refers to a vertex the file does not have ({exc})") from exc
    check_vertices(loaded, where)
    _check_surfaces(loaded, budget)
    _charge_textures(loaded, budget)
    if ext == "obj" and (b"nan" in (low := data.lower()) or b"inf" in low or _has_nonfinite(loaded)):
        _check_obj_vertices(data, where)  # unused vertices too: trimesh drops them
    if strips is not None:
        loaded = _with_faces(loaded, strips)
    if not _has_faces(loaded) and (what := _declared_faces(ext, data)):
        raise ShadeError(f"{where} has {what}, but no triangle could be read from them (unsupported or "
                         "malformed); shade renders triangle meshes")
    return loaded


def check_vertices(loaded, where: str) -> None:
    """Refuse a mesh whose vertices are not rows of 3 coordinates (an OBJ `v 0 0`, a glTF POSITION
    of another type)."""
    for g in _geometries(loaded):
        V = getattr(g, "vertices", None)
        shape = None if V is None else np.shape(V)
        if shape is not None and (len(shape) != 2 or shape[1] != 3):
            what = f"of {shape[1]} coordinates" if len(shape) == 2 else "that are not rows of coordinates"
            raise ShadeError(f"{where} has vertices {what}, not 3 (x y z); shade renders 3-D triangle meshes")


def _geometries(loaded):
    """The geometries of what trimesh loaded: a Scene's, or the one mesh."""
    return loaded.geometry.values() if hasattr(loaded, "geometry") else [loaded]


def _has_faces(loaded) -> bool:
    return any(len(getattr(g, "faces", ())) for g in _geometries(loaded))


def _has_nonfinite(loaded) -> bool:
    return any(not np.isfinite(np.asarray(g.vertices)).all() for g in _geometries(loaded) if hasattr(g, "vertices"))


def nonfinite_error(where: str, count: int, first: int) -> ShadeError:
    """The error for vertices with NaN or infinite coordinates; `first` numbered as the file does."""
    have = "vertex has" if count == 1 else "vertices have"
    return ShadeError(f"{where}: {count} {have} NaN or infinite coordinates (first: vertex {first}); "
                      "repair the mesh before rendering")


def _declared_faces(ext: str, data: bytes) -> str | None:
    """What a file says it holds in faces, when trimesh read none of them."""
    if ext == "obj":
        n = len(re.findall(rb"(?m)^[ \t]*f[ \t]", data))
        return f"{n} face line{'s' * (n != 1)}" if n else None
    if ext == "ply":
        header = _ply_header(data)
        if header is None:
            return None
        rows = [f"{count} {name} row{'s' * (count != 1)} ({', '.join(p[0] for p in props)})"
                for name, count, props in header[1] if name != "vertex" and count > 0]
        return "; ".join(rows) if rows else None
    if ext == "off" and (counts := _off_counts(data)) and counts[1] > 0:
        return f"an OFF header counting {counts[1]} face{'s' * (counts[1] != 1)}"
    return None


# ---- materials and textures ----------------------------------------------------------------------

MATERIAL_VALUES = {"ka": ("Ka", 3, 0.0, 1e6), "kd": ("Kd", 3, 0.0, 1e6), "ks": ("Ks", 3, 0.0, 1e6),
                   "ns": ("Ns", 1, 0.0, 1e6), "d": ("d", 1, None, None), "illum": ("illum", 1, None, None)}
# an MTL key: (its spelling, the numbers it has, least and most value or None)


def finite(value, n: int, least: float | None = 0.0, most: float | None = None) -> tuple | None:
    """The first n numbers of a material value read from a file, or None when it has fewer or
    one of them is not a finite number (from `least` to `most`, when given)."""
    try:
        numbers = [float(x) for x in np.asarray(value, dtype=object).reshape(-1)[:n]]
    except (TypeError, ValueError, OverflowError):
        return None
    if len(numbers) < n or not all(math.isfinite(x) and (least is None or x >= least) and (most is None or x <= most)
                                   for x in numbers):
        return None
    return tuple(numbers)


def texture_image(material):
    """(the key, the texture) of a trimesh material: its PIL image, or None when it has none."""
    from PIL import Image

    key = "baseColorTexture" if type(material).__name__ == "PBRMaterial" else "image"
    image = getattr(material, key, None)
    return key, image if isinstance(image, Image.Image) else None


def texture_uv(uv, n: int):
    """A geometry's uv as (n, 2) float64, or None when it is not n rows of at least 2 finite numbers."""
    try:
        uv = np.asarray(uv, np.float64)
    except (TypeError, ValueError):
        return None
    if uv.ndim != 2 or uv.shape[0] != n or uv.shape[1] < 2 or not np.isfinite(uv[:, :2]).all():
        return None
    return uv[:, :2]


def _surface(g):
    """(Material or None, kd per vertex or per face or None, uv or None) of a trimesh geometry.

    OBJ/MTL: Ka, Kd, Ks, Ns as the file gives them; illum 0 and 1 (no highlight) give ks = 0.
    glTF PBR (metallic-roughness; both 1 when absent, as glTF says), approximated:
    kd = base (1 - metallic / 2), ka = kd, ks = 0.04 (1 - metallic) + base metallic,
    ns = 2 / roughness^4 - 2 (the Blinn-Phong exponent of the same highlight width, alpha =
    roughness^2), from 1 to 1024. Colours (PLY, OBJ, glTF) are
    taken as stored, c / 255, with no sRGB decoding; so are textures (map_Kd, the glTF base-colour
    texture), which come with the geometry's uv."""
    from .lighting import Material

    visual = getattr(g, "visual", None)
    kind = getattr(visual, "kind", None)
    if kind in ("vertex", "face"):
        c = visual.vertex_colors if kind == "vertex" else visual.face_colors
        return None, np.asarray(c, np.float64)[:, :3] / 255.0, None
    m = getattr(visual, "material", None)
    if m is None:
        return None, None, None
    image = texture_image(m)[1]  # the loader notes what is left out (loaders._check_surfaces)
    uv = None if image is None else texture_uv(getattr(visual, "uv", None), len(g.vertices))
    texture = None if uv is None else np.asarray(image.convert("RGB"), np.float64) / 255.0  # as stored
    if type(m).__name__ == "PBRMaterial":
        base = np.asarray(finite(m.baseColorFactor, 3) or (255, 255, 255), np.float64)
        base = base[:3] / (255.0 if base.max() > 1.0 or np.asarray(m.baseColorFactor).dtype.kind in "ui" else 1.0)
        metal = (finite(m.metallicFactor, 1) or (1.0,))[0]
        rough = (finite(m.roughnessFactor, 1) or (1.0,))[0]
        kd = base * (1.0 - 0.5 * metal)  # a metal keeps half its base colour as diffuse: Phong has no
        ks = 0.04 * (1.0 - metal) + base * metal  # environment to reflect, so kd = 0 would draw it black
        ns = min(1024.0, max(1.0, 2.0 / max(rough, 1e-3) ** 4 - 2.0))
        return Material(ka=tuple(map(float, kd)), kd=tuple(map(float, kd)), ks=tuple(map(float, ks)),
                        ns=ns, texture=texture), None, uv
    kw = getattr(m, "kwargs", None) or {}

    def value(key):  # None when absent or not finite numbers (left out: the loader notes it)
        return None if kw.get(key) is None else finite(kw[key], *MATERIAL_VALUES[key][1:])

    ks = value("ks")
    illum = value("illum")
    if illum is not None and illum[0] in (0.0, 1.0):
        ks = (0.0, 0.0, 0.0)
    ns = value("ns")
    d = value("d")  # Tr is not read: exporters disagree on it (MeshLab writes Tr 1 for opaque)
    d = None if d is None else min(1.0, max(0.0, d[0]))
    return Material(ka=value("ka"), kd=value("kd"), ks=ks, ns=None if ns is None else ns[0],
                    texture=texture, d=d), None, uv



def _check_surfaces(loaded, budget: _Budget) -> None:
    """Leave out, each with a note, what a file's materials give that cannot be drawn: an MTL
    value that is not finite numbers (Kd nan, Ns x, Ks -1), a texture that is not an image, a
    texture whose uv are not pairs of finite numbers."""
    for g in _geometries(loaded):
        visual = getattr(g, "visual", None)
        m = getattr(visual, "material", None)
        if m is None:
            continue
        name = f"material {getattr(m, 'name', None) or '(unnamed)'}"
        kw = getattr(m, "kwargs", None)
        for key, (spelling, n, least, most) in MATERIAL_VALUES.items():
            if isinstance(kw, dict) and key in kw and finite(kw[key], n, least, most) is None:
                what = f"{n} finite numbers" if n > 1 else "a finite number"
                what += "" if least is None else f" from {least:g} to {most:.0f}"
                budget.notes.append(f"{name}: its {spelling} {_shown(kw.pop(key))} is not {what}")
        key, image = texture_image(m)
        if getattr(m, key, None) is not None and image is None:
            setattr(m, key, None)
            budget.notes.append(f"{name}: its texture is not an image")
        elif image is not None and texture_uv(getattr(visual, "uv", None), len(g.vertices)) is None:
            setattr(m, key, None)
            budget.notes.append(f"{name}: its texture has no texture coordinates of 2 finite numbers for "
                                "each vertex")


def _shown(value) -> str:
    text = " ".join(map(str, np.asarray(value, dtype=object).reshape(-1)))
    return repr(text if len(text) <= 40 else text[:40] + "...")


def _charge_textures(loaded, budget: _Budget) -> None:
    """Charge each texture's texels (as the renderer keeps them, TEXEL_BYTES each) to the budget,
    from the image's size before it is decoded; a texture over it is dropped with a note."""
    seen = set()
    for g in _geometries(loaded):
        m = getattr(getattr(g, "visual", None), "material", None)
        key, image = texture_image(m)
        if image is None or id(image) in seen:
            continue
        seen.add(id(image))
        (w, h), n = image.size, image.size[0] * image.size[1] * TEXEL_BYTES
        if n > budget.left:
            name = image.info.get("file_path")
            name = f"the texture {os.path.basename(str(name))}" if name else f"its {image.format or 'image'} texture"
            setattr(m, key, None)
            budget.notes.append(f"{name} is {w}x{h} texels, {n} bytes{_human(n)} to render, over "
                                f"{budget.limit_text()}")
        else:
            budget.take(n, "its textures are")


# ---- glTF ----------------------------------------------------------------------------------------

_GLTF_COMPONENTS = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}  # BYTE ... FLOAT: bytes
_GLTF_TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
MAX_NODE_DEPTH = 1000


def gltf_json(data: bytes, ext: str):
    """The JSON of a glTF or GLB, or None when it cannot be parsed (trimesh says why)."""
    if ext == "glb":
        if len(data) < 20 or data[:4] != b"glTF" or data[16:20] != b"JSON":
            return None
        data = data[20:20 + int.from_bytes(data[12:16], "little")]
    try:
        header = json.loads(data)
    except (ValueError, UnicodeDecodeError, RecursionError):
        return None
    return header if isinstance(header, dict) else None


def _check_gltf(data: bytes, ext: str, where: str, budget: _Budget) -> None:
    """Refuse a glTF whose JSON trimesh would trust: indices out of range, negative offsets,
    unknown types, broken data: URIs, node trees with cycles or too many nodes; and charge what
    its accessors ask for (trimesh fills one without a bufferView with zeros) to the budget."""
    header = gltf_json(data, ext)
    if header is None:
        return

    def bad(what):
        raise ShadeError(f"cannot read mesh {where}: {what}; the glTF is malformed or unsupported")

    def items(key):
        value = header.get(key, [])
        if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
            bad(f"its {key} is not a list of objects")
        return value

    def index(value, key, what):
        if not _whole(value) or not 0 <= value < len(header.get(key, [])):
            bad(f"{what} is {value!r}, but the file has {len(header.get(key, []))} {key}")

    def size(value, what, least=0):
        if not _whole(value) or value < least:
            bad(f"{what} is {value!r}, not a whole number of at least {least}")

    accessors, views, nodes = items("accessors"), items("bufferViews"), items("nodes")
    for key in ("buffers", "meshes", "scenes", "images", "materials", "textures"):
        items(key)
    for k, image in enumerate(header.get("images", [])):
        if "uri" in image and not isinstance(image["uri"], str):
            bad(f"image {k}'s uri is {_short(image['uri'])}, not a string")
    for k, material in enumerate(header.get("materials", [])):
        pbr = material.get("pbrMetallicRoughness", {})
        if not isinstance(pbr, dict):
            bad(f"material {k}'s pbrMetallicRoughness is not an object")
        for key, entry in [(key, pbr.get(key)) for key in ("baseColorTexture", "metallicRoughnessTexture")] + [
                (key, material.get(key)) for key in ("normalTexture", "occlusionTexture", "emissiveTexture")]:
            if entry is not None and not (isinstance(entry, dict) and "index" in entry):
                bad(f"material {k}'s {key} is {_short(entry)}, not an object with an index")
            if entry is not None:
                index(entry["index"], "textures", f"material {k}'s {key} index")
    for k, texture in enumerate(header.get("textures", [])):
        if "source" in texture:
            index(texture["source"], "images", f"texture {k}'s source")
    for k, b in enumerate(header.get("buffers", [])):
        uri = b.get("uri")
        if isinstance(uri, str) and uri.startswith("data:") and not _data_uri(uri):
            bad(f"buffer {k} has a data: URI that is not base64 data (data:...;base64,...)")
    for k, v in enumerate(views):
        index(v.get("buffer"), "buffers", f"bufferView {k}'s buffer")
        size(v.get("byteOffset", 0), f"bufferView {k}'s byteOffset")
        size(v.get("byteLength"), f"bufferView {k}'s byteLength")
        if "byteStride" in v:
            size(v["byteStride"], f"bufferView {k}'s byteStride", 1)
    if accessors and "bufferViews" not in header:  # trimesh fails ("... local variable 'access' ...")
        bad("it has accessors but no bufferViews (add \"bufferViews\": [] for accessors of zeros)")
    asked, on_view = 0, [0] * len(views)  # bytes trimesh makes beyond the buffers' (charged as read)
    for k, a in enumerate(accessors):
        kind, component = a.get("type"), a.get("componentType")
        if kind not in _GLTF_TYPES:
            bad(f"accessor {k} has type {kind!r}, which glTF does not have ({', '.join(_GLTF_TYPES)})")
        if component not in _GLTF_COMPONENTS:
            bad(f"accessor {k} has componentType {component!r}, which glTF does not have "
                f"({', '.join(map(str, _GLTF_COMPONENTS))})")
        size(a.get("count"), f"accessor {k}'s count", 1)
        size(a.get("byteOffset", 0), f"accessor {k}'s byteOffset")
        if "bufferView" in a:
            index(a["bufferView"], "bufferViews", f"accessor {k}'s bufferView")
        element = _GLTF_TYPES[kind] * _GLTF_COMPONENTS[component]
        if "bufferView" in a:  # a copy of a slice of the view (whose bytes the buffer's read counts once)
            on_view[a["bufferView"]] += a["count"] * element
        else:  # zeros of the size it says
            asked += a["count"] * element
        sparse = a.get("sparse")
        if sparse is not None:
            if not isinstance(sparse, dict):
                bad(f"accessor {k}'s sparse is not an object")
            size(sparse.get("count"), f"accessor {k}'s sparse count", 1)
            asked += sparse["count"] * (element + 4)
    asked += sum(max(0, n - v["byteLength"]) for n, v in zip(on_view, views))
    budget.take(asked, f"{where}: its glTF accessors ask for")
    for k, mesh in enumerate(header.get("meshes", [])):
        primitives = mesh.get("primitives", [])
        if not isinstance(primitives, list) or not all(isinstance(p, dict) for p in primitives):
            bad(f"mesh {k}'s primitives are not a list of objects")
        for p in primitives:
            attributes = p.get("attributes", {})
            if not isinstance(attributes, dict):
                bad(f"a primitive of mesh {k} has attributes that are not an object")
            for name, value in attributes.items():
                index(value, "accessors", f"mesh {k}'s {name} accessor")
            if "indices" in p:
                index(p["indices"], "accessors", f"mesh {k}'s indices accessor")
            for name, value in (("POSITION", attributes.get("POSITION")), ("indices", p.get("indices"))):
                a = None if value is None else accessors[value]
                if a is not None and a["type"] != (kind := "VEC3" if name == "POSITION" else "SCALAR"):
                    bad(f"mesh {k}'s {name} (accessor {value}) has type {a['type']}, not {kind}")
                if a is not None and "bufferView" not in a and "sparse" not in a and not p.get("extensions"):
                    bad(f"mesh {k}'s {name} (accessor {value}) has no bufferView, sparse values or extension to "
                        f"decode it: its {a['count']} items are zeros, which draw nothing")
            if "material" in p:
                index(p["material"], "materials", f"mesh {k}'s material")
    _check_nodes(header, nodes, bad, index)


def _check_nodes(header, nodes, bad, index) -> None:
    """Nodes that form trees: at most MAX_NODES, each child of one parent, no cycle, no deeper
    than MAX_NODE_DEPTH; and the scenes' and nodes' indices in range."""
    if len(nodes) > MAX_NODES:
        bad(f"it has {len(nodes)} nodes, over the {MAX_NODES} shade reads")
    parent = [None] * len(nodes)
    for k, node in enumerate(nodes):
        children = node.get("children", [])
        if not isinstance(children, list):
            bad(f"node {k}'s children are not a list")
        for c in children:
            index(c, "nodes", f"a child of node {k}")
            if parent[c] is not None or c == k:
                bad(f"node {c} is a child of node {parent[c] if parent[c] is not None else k} and of node {k} "
                    "(glTF nodes form trees)")
            parent[c] = k
        if "mesh" in node:
            index(node["mesh"], "meshes", f"node {k}'s mesh")
    depth = [0 if p is None else None for p in parent]
    todo = [k for k, p in enumerate(parent) if p is None]
    while todo:
        k = todo.pop()
        if depth[k] > MAX_NODE_DEPTH:
            bad(f"its nodes are nested more than {MAX_NODE_DEPTH} deep")
        for c in nodes[k].get("children", []):
            depth[c] = depth[k] + 1
            todo.append(c)
    if None in depth:
        bad(f"its nodes form a cycle (node {depth.index(None)} is its own ancestor)")
    for k, scene in enumerate(header.get("scenes", [])):
        roots = scene.get("nodes", [])
        if not isinstance(roots, list):
            bad(f"scene {k}'s nodes are not a list")
        for r in roots:
            index(r, "nodes", f"a node of scene {k}")
    if "scene" in header:
        index(header["scene"], "scenes", "its scene")


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:40] + "..."


def _whole(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _data_uri(uri: str) -> bool:
    """Whether a data: URI holds base64 data that decodes."""
    import base64
    import binascii

    head, comma, body = uri.partition(",")
    if not comma or not head.endswith(";base64"):
        return False
    try:
        base64.b64decode(body, validate=True)
    except (binascii.Error, ValueError):
        return False
    return True


# ---- STL -----------------------------------------------------------------------------------------

def _stl_truncated(data: bytes) -> str | None:
    """Why a binary STL is broken, if it is: its header counts triangles the file does not hold."""
    if len(data) < 84 or data[:5].lower() == b"solid":
        return None
    n = int.from_bytes(data[80:84], "little")
    if 84 + 50 * n != len(data):
        return (f"a binary STL whose header counts {n} triangles ({84 + 50 * n} bytes) but the file has "
                f"{len(data)} bytes (truncated or corrupt)")
    return None


# ---- OBJ -----------------------------------------------------------------------------------------

# Old Windows C runtimes print NaN and infinity as 1.#IND, -1.#QNAN, 1.#INF (and 1.#IND00 ...)
_MSVC_SPECIAL = re.compile(rb"(?i)([-+]?)\d+\.#(IND|QNAN|SNAN|NAN|INF)\d*")


def _fix_obj(data: bytes) -> bytes:
    """The OBJ with 1.#IND-style numbers written as nan/inf, and every relative (negative) index
    of its f and l lines made absolute (trimesh 5 misreads them in files with several objects):
    index -k is the k-th last v, vt or vn line read so far (the OBJ specification)."""
    if b".#" in data:  # a quick look first: the substitution takes 0.2 s per MB
        data = _MSVC_SPECIAL.sub(lambda m: b"nan" if m[2].upper() != b"INF" else m[1] + b"inf", data)
    if not re.search(rb"(?m)^[ \t]*[fl][ \t].*?(?:^|[\s/])-\d", data):
        return data
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return data
    counts = {"v": 0, "vt": 0, "vn": 0}
    out = []
    for line in text.splitlines():
        words = line.split()
        if words and words[0] in counts:
            counts[words[0]] += 1
        elif words and words[0] in ("f", "l"):
            def fix(token):
                parts = token.split("/")
                for k, (part, kind) in enumerate(zip(parts, ("v", "vt", "vn"))):
                    if part.startswith("-") and part[1:].isdigit():
                        parts[k] = str(counts[kind] + 1 + int(part))
                return "/".join(parts)
            line = " ".join([words[0]] + [fix(t) for t in words[1:]])
        out.append(line)
    return "\n".join(out).encode("utf-8")


def _check_obj_vertices(data: bytes, where: str) -> None:
    """Refuse an OBJ with a v line whose x, y or z is NaN or infinite, numbered as f lines number
    vertices (trimesh drops unused vertices and renumbers the others)."""
    from trimesh.util import decode_text

    bad = []
    for line in decode_text(data).splitlines():
        words = line.split()
        if words[:1] == ["v"]:
            bad.append(_nonfinite_words(words[1:4]))
    if any(bad):
        raise nonfinite_error(where, sum(bad), bad.index(True) + 1)


def _nonfinite_words(words) -> bool:
    try:
        return not all(np.isfinite(float(w)) for w in words)
    except ValueError:
        return False  # trimesh's problem to report


# ---- PLY -----------------------------------------------------------------------------------------

# PLY property types as numpy codes (the names trimesh knows)
_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "int64": "i8", "uint64": "u8", "float16": "f2", "float": "f4", "float32": "f4", "double": "f8",
              "float64": "f8"}


def _size(kind: str) -> int:
    return np.dtype(_PLY_TYPES[kind]).itemsize


def _ply_header(data: bytes):
    """(format, [(element, count, [(property, type or (count type, item type))]], start of the
    body) of a PLY header, or None when it is not one that can be parsed here."""
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        return None
    start = end + len(b"end_header")
    start += 2 if data[start:start + 2] == b"\r\n" else 1
    fmt, elements = None, []
    try:
        for line in data[:end].decode("ascii").splitlines():
            words = line.split()
            if words[:1] == ["format"]:
                fmt = words[1]
            elif words[:1] == ["element"]:
                elements.append((words[1], int(words[2]), []))
            elif words[:1] == ["property"] and elements:
                if words[1] == "list":
                    elements[-1][2].append((words[4], (words[2], words[3])))
                else:
                    elements[-1][2].append((words[2], words[1]))
    except (UnicodeDecodeError, IndexError, ValueError):
        return None
    return fmt, elements, start


def _ply(data: bytes, where: str):
    """(the PLY with bare-CR header lines ending in LF, triangles of its tristrips or None), once
    its element counts are checked against its size: trimesh allocates what a header says."""
    if data.startswith(b"ply\r") and not data.startswith(b"ply\r\n"):
        end = data.find(b"end_header")
        if end > 0:  # the same length: a binary body is unchanged
            data = data[:end + 11].replace(b"\r", b"\n") + data[end + 11:]
    header = _ply_header(data)
    if header is None:
        if data.startswith(b"ply") and b"end_header" in data:
            raise ShadeError(f"cannot read mesh {where}: its PLY header has an element or property line that "
                             "cannot be read (missing words or a count that is not a number?)")
        return data, None
    fmt, elements, start = header
    body = len(data) - start
    for name, count, props in elements:
        for prop, kind in props:
            for k in kind if isinstance(kind, tuple) else (kind,):
                if k not in _PLY_TYPES:
                    raise ShadeError(f"cannot read mesh {where}: its PLY property {name}.{prop} has type {k!r}, "
                                     f"which shade does not read ({', '.join(_PLY_TYPES)})")
        if count < 0:
            raise ShadeError(f"cannot read mesh {where}: its PLY header counts {count} {name!r} rows")
        if not props and (count or fmt != "ascii"):  # trimesh fails (binary: "... 'prop_pop' ...")
            raise ShadeError(f"cannot read mesh {where}: its PLY element {name!r} has no properties; "
                             "it is not supported")
    rows = sum(count for _, count, _ in elements)
    if fmt == "ascii" and rows > (body + 1) // 2:
        raise ShadeError(f"cannot read mesh {where}: an ASCII PLY whose header counts {rows} rows but whose "
                         f"{body} bytes of data hold at most {(body + 1) // 2} (truncated or corrupt)")
    if fmt != "ascii":
        least = sum(count * _row_bytes(props) for _, count, props in elements)
        if least > body:
            raise ShadeError(f"cannot read mesh {where}: a binary PLY whose header counts {rows} rows "
                             f"(at least {least} bytes) but the file has {body} bytes of data (truncated or corrupt)")
        _check_ply_lists(data, fmt, elements, start, where)
    for name, count, props in elements:
        lists = [p[0] for p in props if isinstance(p[1], tuple)]
        if name == "face" and count > 0 and not {"vertex_indices", "vertex_index"} & set(lists):
            raise ShadeError(f"cannot read mesh {where}: its PLY faces have no vertex_indices list "
                             f"(lists: {', '.join(lists) or 'none'}); it is not supported")
    strips = None
    if any(name == "tristrips" and count > 0 for name, count, _ in elements):
        strips = _tristrips(data, fmt, elements, start, where)
    return data, strips


def _check_ply_lists(data, fmt, elements, start, where) -> None:
    """Refuse a binary PLY whose first row of an element (where trimesh reads the lengths of
    every row's lists) has a list of a negative length or one past the end of the file."""
    endian = ">" if fmt == "binary_big_endian" else "<"
    pos = start
    for name, count, props in elements:
        row = 0
        if count == 0:
            continue
        for prop, kind in props:
            if not isinstance(kind, tuple):
                row += _size(kind)
                continue
            t, item = (np.dtype(endian + _PLY_TYPES[k]) for k in kind)
            n = int(np.frombuffer(data, t, 1, pos + row)[0]) if pos + row + t.itemsize <= len(data) else 0
            if n < 0 or pos + row + t.itemsize + n * item.itemsize > len(data):
                raise ShadeError(f"cannot read mesh {where}: a binary PLY whose first {name} row has a "
                                 f"{prop} list of {n} items, {'a negative length' if n < 0 else 'past the end of the file'} "
                                 "(truncated or corrupt)")
            row += t.itemsize + n * item.itemsize
        pos += count * row


def _row_bytes(props) -> int:
    """The fewest bytes a binary PLY row of these properties takes (lists may be empty)."""
    return sum(_size(p[1][0] if isinstance(p[1], tuple) else p[1]) for p in props)


def _tristrips(data, fmt, elements, start, where) -> np.ndarray:
    """(k, 3) triangles of a PLY's tristrips element: each list a run of strips separated by -1;
    triangle j of a strip is (s[j], s[j+1], s[j+2]), every other one reversed (s[j+1], s[j],
    s[j+2]) so that all keep the strip's winding; triangles with a repeated vertex are dropped."""
    index = [k for k, (name, _, _) in enumerate(elements) if name == "tristrips"][0]
    props = elements[index][2]
    names = [p[0] for p in props]
    key = "vertex_indices" if "vertex_indices" in names else "vertex_index"
    if key not in names or not isinstance(props[names.index(key)][1], tuple):
        raise ShadeError(f"cannot read mesh {where}: its PLY tristrips have no vertex_indices list; "
                         "shade reads strips from a list property named vertex_indices")
    lists = []
    if fmt == "ascii":
        lines = data[start:].decode("ascii", "replace").splitlines()
        row = sum(count for _, count, _ in elements[:index])
        for line in lines[row:row + elements[index][1]]:
            words, pos = line.split(), 0
            for name, kind in props:
                n = int(words[pos]) + 1 if isinstance(kind, tuple) else 1
                if name == key:
                    lists.append(np.array(words[pos + 1:pos + n], np.int64))
                pos += n
    else:
        if any(isinstance(p[1], tuple) for _, _, ps in elements[:index] for p in ps):
            raise ShadeError(f"cannot read mesh {where}: a binary PLY whose tristrips follow an element with "
                             "lists is not supported; convert the strips to faces (element face)")
        endian = ">" if fmt == "binary_big_endian" else "<"
        pos = start + sum(count * _row_bytes(ps) for _, count, ps in elements[:index])
        for _ in range(elements[index][1]):
            for name, kind in props:
                if isinstance(kind, tuple):
                    t, item = (np.dtype(endian + _PLY_TYPES[k]) for k in kind)
                    n = int(np.frombuffer(data, t, 1, pos)[0])
                    values = np.frombuffer(data, item, n, pos + t.itemsize)
                    pos += t.itemsize + n * item.itemsize
                    if name == key:
                        lists.append(values.astype(np.int64))
                else:
                    pos += _size(kind)
    tris = []
    for values in lists:
        cuts = np.flatnonzero(values < 0)
        for s in np.split(values, cuts):
            s = s[s >= 0]
            if len(s) < 3:
                continue
            t = np.stack([s[:-2], s[1:-1], s[2:]], axis=1)
            t[1::2, :2] = t[1::2, 1::-1]
            tris.append(t)
    tris = np.concatenate(tris) if tris else np.zeros((0, 3), np.int64)
    return tris[(tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 2] != tris[:, 0])]


def _with_faces(loaded, tris: np.ndarray):
    """The loaded PLY (a PointCloud when it had only strips, else a Trimesh) with these triangles too."""
    import trimesh

    if isinstance(loaded, trimesh.PointCloud):
        colors = np.asarray(loaded.colors) if len(loaded.colors) == len(loaded.vertices) else None
        return trimesh.Trimesh(np.asarray(loaded.vertices), tris, vertex_colors=colors, process=False)
    loaded.faces = np.concatenate([np.asarray(loaded.faces, np.int64).reshape(-1, 3), tris])
    return loaded


# ---- OFF -----------------------------------------------------------------------------------------

_OFF_KEYWORD = re.compile(rb"\A((?:\s*#[^\n]*\n)*\s*)([A-Za-z]*off)(?![A-Za-z])", re.I)  # its header, any case
_BINARY_OFF = re.compile(rb"\A\s*(ST)?(C)?(N)?(4)?(n)?OFF[ \t]+BINARY[ \t]*\r?\n")


def _off_counts(data: bytes):
    """(vertices, faces, end of the counts) of a text OFF header, or None."""
    m = re.match(rb"\A(?:\s*#[^\n]*\n)*\s*[A-Z]*OFF\s*(?:#[^\n]*\n\s*)*(\d+)\s+(\d+)", data)
    return (int(m[1]), int(m[2]), m.end()) if m else None


def _check_off(data: bytes, where: str) -> None:
    """Refuse a text OFF whose header counts more vertices and faces than its lines can hold."""
    if counts := _off_counts(data):
        nv, nf, end = counts
        body = len(data) - end
        if nv + nf > (body + 1) // 2:
            raise ShadeError(f"cannot read mesh {where}: an OFF file whose header counts {nv} vertices and {nf} "
                             f"faces but whose {body} bytes after it hold at most {(body + 1) // 2} lines "
                             "(truncated or corrupt)")


def _binary_off(data: bytes, where: str):
    """A Trimesh of a binary OFF (Geomview): after the `OFF BINARY` line, big-endian int32
    counts (vertices, faces, edges); per vertex float32 x y z, then nx ny nz with N, r g b a
    with C, s t with ST; per face int32 n, n indices, a colour count k and k float32 values.
    Polygons are triangulated as trimesh does for text OFF."""
    import trimesh

    m = _BINARY_OFF.match(data)
    if m[4] or m[5]:
        raise ShadeError(f"cannot read mesh {where}: binary OFF with 4D or n-dimensional vertices is not "
                         "supported")
    stride = 3 + 3 * bool(m[3]) + 4 * bool(m[2]) + 2 * bool(m[1])
    ints = np.frombuffer(data, ">i4", (len(data) - m.end()) // 4, m.end())
    if len(ints) < 3 or ints[0] < 0 or ints[1] < 0:
        raise ShadeError(f"cannot read mesh {where}: a binary OFF without valid vertex and face counts")
    nv, nf = int(ints[0]), int(ints[1])
    if 3 + nv * stride + 2 * nf > len(ints):
        raise ShadeError(f"cannot read mesh {where}: a binary OFF whose header counts {nv} vertices and {nf} "
                         f"faces (at least {4 * (3 + nv * stride + 2 * nf)} bytes) but the file has "
                         f"{len(data) - m.end()} bytes after its first line (truncated or corrupt)")
    V = ints[3:3 + nv * stride].view(">f4").reshape(nv, stride)[:, :3].astype(np.float64)
    rest = ints[3 + nv * stride:]
    if len(rest) >= 5 * nf and (rest[0:5 * nf:5] == 3).all() and (rest[4:5 * nf:5] == 0).all():
        F = rest[:5 * nf].reshape(nf, 5)[:, 1:4].astype(np.int64)  # all triangles without colours
    else:
        faces, pos = [], 0
        for _ in range(nf):
            n = int(rest[pos]) if pos < len(rest) else -1
            if n < 0 or pos + n + 2 > len(rest) or not 0 <= int(rest[pos + n + 1]) <= len(rest) - pos - n - 2:
                raise ShadeError(f"cannot read mesh {where}: a binary OFF whose faces run past the end of the "
                                 "file (truncated or corrupt)")
            faces.append(rest[pos + 1:pos + 1 + n].astype(np.int64))
            pos += n + 2 + int(rest[pos + n + 1])
        F = trimesh.geometry.triangulate_quads([f for f in faces if len(f) >= 3]).reshape(-1, 3)
    if len(F) and (F.min() < 0 or F.max() >= nv):
        raise ShadeError(f"cannot read mesh {where}: a face refers to a vertex the file does not have "
                         f"(only {nv} vertices)")
    return trimesh.Trimesh(V, F, process=False)
