"""The parsed-mesh cache: a mesh file that load_mesh read once is read again from an .npz of its
final arrays (positions, faces, face and vertex normals), without trimesh (neither its import
nor its parse: about 0.3 s of a `shade render bunny.obj` process).

Safe for files other people made, because an entry only stands in for work that succeeded:
- an entry is written only after trimesh (the loader of record) read the file and every check
  passed, and only for a plain mesh: one regular, non-archive file that names no companion file
  (MTL, texture, buffer: trimesh asked for none), with no materials, colours or uv;
- it is found by a key of the file's resolved path and the path as given, its size, mtime_ns,
  ctime_ns, inode and device, the normals method, the unpacking limit (max_unpacked), the
  versions of shade, trimesh and numpy and a hash of the loader's sources; and it is used only
  when the file's bytes still have the hash stored in it (blake2b), so an edit within one
  timestamp tick is seen;
- the limits the caller sets are checked again on a hit: max_faces against the faces the loader
  counted (the same error as a miss gives); max_unpacked is part of the key;
- an entry that is unreadable, truncated or inconsistent (shapes, dtypes, indices, non-finite
  numbers) is ignored and the file read again, never a crash; entries are read with
  allow_pickle=False and written atomically (files.atomic_write);
- the folder is bounded (MAX_BYTES, MAX_ENTRIES: the least recently used entries go first).

Where: the folder `meshes` beside the kernels' (shade/kernels CACHE_DIR's parent): in
$NUMBA_CACHE_DIR when set, else $XDG_CACHE_HOME/shade or ~/.cache/shade; only a folder of this
user's that no one else can write (so not the temporary folder the kernels fall back to: then
there is no mesh cache). SHADE_MESH_CACHE=0 turns the cache off; SHADE_MESH_CACHE=FOLDER uses
FOLDER.
"""
from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path

ENV = "SHADE_MESH_CACHE"
MAX_BYTES = 1 << 30       # all entries together; the oldest are removed past it
MAX_ENTRY = MAX_BYTES // 4  # a bigger mesh is not stored
MAX_ENTRIES = 1000        # entries kept at most (the least recently used go first)
SOURCES = ("loaders.py", "formats.py", "mesh.py", "meshcache.py", "options.py")  # what decides a mesh's arrays
FORMAT = 1
DIAGNOSTICS = ("zero_area_faces", "duplicate_faces", "boundary_edges", "non_manifold_edges", "inconsistent_edges")


def folder() -> str | None:
    """The cache folder (created, mode 0o700), or None when the cache is off or there is no folder
    of this user's that only they can write: entries stand in for meshes, so a folder another user
    can write (the temporary folder, where the kernels fall back to) is never used."""
    value = os.environ.get(ENV, "").strip()
    if value.lower() in ("0", "off", "no", "false"):
        return None
    if value and value.lower() not in ("1", "on", "yes", "true"):
        path = value
    elif os.environ.get("NUMBA_CACHE_DIR"):  # the kernels' parent folder (shade/kernels/__init__.py)
        path = os.path.join(os.environ["NUMBA_CACHE_DIR"], "meshes")
    else:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        path = os.path.join(home, "shade", "meshes")
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        st = os.stat(path)
    except OSError:
        return None
    uid = os.geteuid() if hasattr(os, "geteuid") else None
    if not stat.S_ISDIR(st.st_mode) or (uid is not None and (st.st_uid != uid or st.st_mode & 0o022)):
        return None
    return path if os.access(path, os.W_OK | os.X_OK) else None


_CODE = None


def _code() -> bytes:
    """The versions and loader sources an entry was made with: shade's version and the sources of
    its loader, the installed trimesh and numpy (their files' paths and mtimes, found without
    importing them)."""
    global _CODE
    if _CODE is None:
        import importlib.util

        from . import __version__

        h = hashlib.blake2b(digest_size=16)
        h.update(f"{FORMAT}\0{__version__}\0".encode())
        for package in ("trimesh", "numpy"):
            spec = importlib.util.find_spec(package)
            origin = getattr(spec, "origin", None) or "?"
            try:
                h.update(f"{origin}\0{os.stat(origin).st_mtime_ns}\0".encode())
            except OSError:
                h.update(f"{origin}\0".encode())
        here = Path(__file__).resolve().parent
        for name in SOURCES:
            h.update(name.encode() + b"\0" + (here / name).read_bytes())
        _CODE = h.digest()
    return _CODE


def _key(path: str, st, normals: str, limit: int) -> str:
    h = hashlib.blake2b(_code(), digest_size=20)
    for part in (os.path.realpath(path), path, st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino, st.st_dev,
                 normals, limit):
        h.update(str(part).encode("utf-8", "surrogateescape") + b"\0")
    return h.hexdigest()


def _digest(path: str) -> bytes | None:
    """blake2b of a regular file's bytes (read without blocking), or None."""
    from .files import open_regular

    try:
        h = hashlib.blake2b(digest_size=32)
        with open_regular(path) as f:
            while chunk := f.read(1 << 22):
                h.update(chunk)
        return h.digest()
    except OSError:
        return None


class Lookup:
    """One load_mesh call's entry: get() the cached mesh's fields or None, put() the Mesh the loader made."""

    def __init__(self, source, normals: str, max_unpacked: int | None):
        self.entry = self.digest = None
        where = folder()
        if where is None or not isinstance(source, (str, os.PathLike)):
            return
        self.path = os.fspath(source)
        try:
            st = os.stat(self.path)
        except (OSError, ValueError):
            return
        if not stat.S_ISREG(st.st_mode) or st.st_size == 0:
            return
        from .errors import ShadeError
        from .loaders import max_unpacked as unpacking_limit

        try:
            limit = unpacking_limit(max_unpacked)
        except ShadeError:  # the loader says what is wrong with it
            return
        self.entry = os.path.join(where, _key(self.path, st, normals, limit) + ".npz")
        self.folder, self.normals, self.size = where, normals, st.st_size

    def get(self, max_faces: int):
        """The cached mesh as the fields of a Mesh (_fields; max_faces checked against it as the loader
        would), or None. shade/mesh.py makes the Mesh: this module does not import it."""
        if self.entry is None or not os.path.isfile(self.entry):
            return None
        mesh, counted = self._read()
        if mesh is None:
            return None
        from .loaders import check_faces

        check_faces(self.path, counted, max_faces)  # a limit set now holds for a mesh read before
        try:
            os.utime(self.entry)  # recently used: kept longest
        except OSError:
            pass
        return mesh

    def _read(self):
        import numpy as np

        try:
            with np.load(self.entry, allow_pickle=False) as z:
                a = {k: z[k] for k in z.files}
            digest = self.digest = self.digest or _digest(self.path)
            if digest is None or a["digest"].tobytes() != digest:
                return None, 0
            return _fields(a, self.normals), int(a["counted"])
        except Exception:  # unreadable, truncated, wrong types or values: read the file again
            return None, 0

    def put(self, mesh, counted: int, info: dict) -> None:
        """Store `mesh` when it is a plain mesh from one self-contained file (see the module)."""
        if (self.entry is None or info.get("companions") or info.get("archive") or mesh.materials
                or mesh.face_material is not None or mesh.vertex_kd is not None or mesh.uv is not None):
            return
        import numpy as np

        from .files import atomic_write

        arrays = dict(vertices=mesh.vertices, faces=mesh.faces, face_normals=mesh.face_normals,
                      vertex_normals=mesh.vertex_normals, counted=np.int64(counted),
                      name=np.str_(mesh.name), normals=np.str_(mesh.normals), notes=np.array(mesh.notes, dtype=str))
        if mesh.position_id is not None:
            arrays["position_id"] = mesh.position_id
        d = mesh.diagnostics  # computed once here, so that a hit needs no edge sort (cli's report, diagnose)
        arrays["diagnostics"] = np.array([d[k] for k in DIAGNOSTICS], np.int64)
        if sum(getattr(v, "nbytes", 0) for v in arrays.values()) > MAX_ENTRY:
            return
        try:
            digest = self.digest or _digest(self.path)
            if digest is None:
                return
            arrays["digest"] = np.frombuffer(digest, np.uint8)
            atomic_write(self.entry, lambda f: np.savez(f, **arrays))
            prune(self.folder)
        except Exception:  # a full disk or a folder gone: the cache is only a cache
            pass


def _fields(a: dict, normals: str) -> dict:
    """The Mesh fields of an entry's arrays, each checked (a bad entry raises, so it is ignored), and
    under 'diagnostics' the mesh's diagnostics as counted when it was stored."""
    import numpy as np

    from .loaders import MAX_COORDINATE

    V, F, Nf, Nv = a["vertices"], a["faces"], a["face_normals"], a["vertex_normals"]
    n, m = len(V), len(F)
    ok = (V.dtype == np.float64 and F.dtype == np.int64 and Nf.dtype == np.float64 and Nv.dtype == np.float64
          and V.shape == (n, 3) and F.shape == (m, 3) and Nf.shape == (m, 3) and Nv.shape == (n, 3) and n > 0 and m > 0
          and str(a["normals"]) == normals and a["counted"].shape == () and a["notes"].ndim == 1)
    ok = ok and int(F.min()) >= 0 and int(F.max()) < n and bool(np.isfinite(V).all())
    ok = ok and float(np.abs(V).max()) <= MAX_COORDINATE and bool(np.isfinite(Nf).all() and np.isfinite(Nv).all())
    ids = a.get("position_id")
    if ids is not None:
        ok = ok and ids.dtype == np.int64 and ids.shape == (n,) and int(ids.min()) >= 0 and int(ids.max()) < n
    d = a["diagnostics"]
    ok = ok and d.dtype == np.int64 and d.shape == (len(DIAGNOSTICS),) and int(d.min()) >= 0
    if not ok:
        raise ValueError("not a mesh cache entry")
    return dict(vertices=np.ascontiguousarray(V), faces=np.ascontiguousarray(F), face_normals=np.ascontiguousarray(Nf),
                vertex_normals=np.ascontiguousarray(Nv), name=str(a["name"]), normals=normals,
                notes=tuple(str(x) for x in a["notes"]), position_id=ids,
                diagnostics={k: int(v) for k, v in zip(DIAGNOSTICS, d)})


def prune(where: str, limit: int = MAX_BYTES, count: int = MAX_ENTRIES) -> None:
    """Remove the least recently used entries until at most `count` are left, taking at most
    `limit` bytes, and what killed writes left behind."""
    import time

    entries, stale = [], time.time_ns() - 3600 * 10**9
    with os.scandir(where) as it:
        for e in it:
            if e.name.startswith(".") and e.name.endswith(".part"):  # a write that was killed, an hour ago
                try:
                    if e.stat(follow_symlinks=False).st_mtime_ns < stale:
                        os.unlink(e.path)
                except OSError:
                    pass
            elif e.name.endswith(".npz") and e.is_file(follow_symlinks=False):
                try:
                    s = e.stat(follow_symlinks=False)
                    entries.append((s.st_mtime_ns, s.st_size, e.path))
                except OSError:
                    continue
    total, left = sum(size for _, size, _ in entries), len(entries)
    for _, size, path in sorted(entries):
        if total <= limit and left <= count:
            break
        try:
            os.unlink(path)
        except OSError:
            pass
        total, left = total - size, left - 1
