"""Reading mesh files that other people made, for pipeline stage 1 (shade.mesh builds the Mesh).

load() turns a source (a file, a built-in shape, a trimesh object) into checked arrays: the
Part of each mesh it holds (vertices, faces, stored normals, material, colours, uv), joined.
trimesh parses; this module decides what trimesh is given. Only regular files are opened (a
FIFO or a device as the mesh, an MTL, a texture or a glTF buffer would block or never end),
archives (.zip, .tar.gz, .tar.bz2, .bz2) are unpacked here under a byte budget (only their mesh
files, and the companions a mesh names when trimesh asks for them), and the headers that
trimesh would trust are checked against the file's size first: a glTF's accessors are charged
to the budget, and so are textures (24 bytes a texel, from the image's size before decoding; one
past the budget is left out with a note). What each format needs before and after trimesh reads
it (header checks, and the files trimesh misreads rewritten in memory) is shade/formats.py.
"""
from __future__ import annotations

import bz2
import io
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

from . import formats, shapes
from .errors import ShadeError
from .options import MAX_FACES  # faces a mesh (or a scene's meshes in all) may have
from .files import NotRegular, open_regular

MAX_UNPACKED = 1 << 30  # bytes an archive may unpack to, and a mesh's companion files may add
MAX_UNPACKED_ENV = "SHADE_MAX_UNPACKED"
ARCHIVES = ("zip", "tar.gz", "tar.bz2", "bz2")
CHUNK = 1 << 20
MAX_ARCHIVE_MESHES = 1000  # mesh files in one archive (each is a trimesh load)
MAX_ARCHIVE_MEMBERS = 10_000  # headers of a tar archive walked (each a Python object while read)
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


class Budget:
    """The bytes a mesh may still unpack or pull in; take() refuses past the limit."""

    def __init__(self, limit: int):
        self.limit, self.left = limit, limit
        self.asked = 0  # companion files trimesh asked for (found or not): the mesh is not one file alone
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


def _regular_bytes(path, budget: Budget | None = None, label: str = "") -> bytes:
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


def _resolver(source: str, budget: Budget):
    """trimesh's FilePathResolver (companions inside the mesh's folder) that reads only regular
    files and counts their bytes in the budget."""
    import trimesh

    class Resolver(trimesh.resolvers.FilePathResolver):
        def get(self, name: str) -> bytes:
            budget.asked += 1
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


def read(path: str, limit: int | None = None, budget: Budget | None = None, info: dict | None = None):
    """trimesh's reading of a mesh file with the errors a user can act on; returns (loaded,
    notes from trimesh's log and of what was left out). `limit`: see max_unpacked(); `budget`:
    one shared by several files (a scene's), instead of a new one of `limit` bytes; `info`: a dict
    that gets 'companions' (how many files trimesh asked for besides the mesh) and 'archive'."""
    import trimesh
    from PIL import Image

    budget = budget or Budget(max_unpacked(limit))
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
    if info is not None:
        info.update(companions=budget.asked, archive=ext in ARCHIVES)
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


def load(source, limit: int | None = None, max_faces: int = MAX_FACES, info: dict | None = None) -> MeshData:
    """Read a mesh file (any format trimesh reads, archives too), make a built-in shape
    ('sphere:3', see shapes.py), or take a trimesh.Trimesh/Scene; refuse more than max_faces
    faces before any is copied, then gather its parts and check their vertices. `limit`: see
    max_unpacked(); `info`: a dict that gets read()'s and 'counted', the faces checked against
    max_faces (what the mesh cache, shade/meshcache.py, checks again on a hit)."""
    name, notes = "mesh", []
    if isinstance(source, str) and shapes.is_shape(source) and not os.path.exists(source):
        check_faces(source, shapes.faces(source), max_faces)
        loaded, path, name = shapes.make(source), source, stem(source)
    elif isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        name = stem(path)
        loaded, notes = read(path, limit, info=info)
    else:
        loaded = source
        path = "mesh"
    counted = count_faces(loaded)
    if info is not None:
        info["counted"] = counted
    check_faces(path, counted, max_faces)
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
        raise formats.nonfinite_error(path, len(bad), int(bad[0]) + 1)  # numbered from 1 in the file's order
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

    from .geometry import normalize_rows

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
            N = normalize_rows(N @ inverse)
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

    def __init__(self, path: str, data: bytes, ext: str, budget: Budget):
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
        return Budget(info.size).read(f, self.what)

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


def _archive(path: str, data: bytes, ext: str, budget: Budget):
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

def _load(data: bytes, ext: str, resolver, where: str, budget: Budget):
    """trimesh.load of a mesh file's bytes, with the checks and fixes of its format."""
    import trimesh

    strips = None
    if data[:4] == b"PK\x03\x04":  # 3MF, ZAE, 3DXML: zip files that trimesh unpacks whole (to the sizes declared)
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            budget.check(sum(i.file_size for i in z.infolist()), f"{where} unpacks to")
    if ext == "stl" and (why := formats.stl_truncated(data)):
        raise ShadeError(f"cannot read mesh {where}: {why}")
    if ext == "ply":
        data, strips = formats.ply(data, where)
    if ext == "off":
        if (m := formats.OFF_KEYWORD.match(data)) and m[2].upper() in (b"OFF", b"COFF") and not m[2].isupper():
            data = data[:m.start(2)] + m[2].upper() + data[m.end(2):]  # trimesh knows only OFF and COFF
        if formats.BINARY_OFF.match(data):
            return formats.binary_off(data, where)
        formats.check_off(data, where)
    if ext == "obj":
        data = formats.fix_obj(data)
    if ext in ("gltf", "glb"):
        formats.check_gltf(data, ext, where, budget)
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
        formats.check_obj_vertices(data, where)  # unused vertices too: trimesh drops them
    if strips is not None:
        loaded = formats.with_faces(loaded, strips)
    if not _has_faces(loaded) and (what := formats.declared_faces(ext, data)):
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



def _check_surfaces(loaded, budget: Budget) -> None:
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


def _charge_textures(loaded, budget: Budget) -> None:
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
