"""Batch rendering: many meshes, each in one or more modes, on a local process pool.

A task is one mesh: a worker process loads it, renders every mode with one render thread (the
pool has one worker per core, so the machine is not oversubscribed) and returns the encoded
PNGs; the parent writes them atomically and appends one JSON line per mesh to OUTDIR's
manifest (status, outputs, triangles, seconds, the error line). A rerun skips every mesh whose
outputs exist, are newer than the mesh, and were made with the same options (--force redoes
them). One broken mesh never stops the batch; when a worker dies, the tasks that were in flight
with it run again one by one in fresh processes, and the one that dies again is recorded as failed.
A task that runs longer than its time limit is killed (its worker with it) and recorded as failed;
the others in flight run again. Workers die with the batch, even when it is killed (SIGKILL).
"""
from __future__ import annotations

import hashlib
import json
import os
import signal
import stat
import string
import sys
import time
from dataclasses import dataclass, field

from . import files
from .errors import ShadeError
from .options import Options

EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")  # the mesh formats trimesh reads
MANIFEST = "manifest.jsonl"
LOCK = ".shade-batch.lock"           # held (flock) by the batch writing to OUTDIR
LIST_MAX_BYTES = 16 * 2**20          # an @list longer than this is refused (split it)
SHIP_MAX_BYTES = 2**30               # a mesh and its companion files sent to Dask workers, at most


def read_regular(path: str, limit: int, what: str, too_big: str | None = None) -> bytes:
    """The bytes of a regular file of at most `limit` bytes (else the error too_big): a FIFO,
    device or folder is refused without blocking (opened non-blocking, checked before any read)."""
    try:
        data = files.read_regular(path, limit)
    except files.NotRegular:
        raise ShadeError(f"{what} {path} is not a regular file") from None
    except OSError as exc:
        raise ShadeError(f"cannot read {what} {path}: {exc.strerror}") from None
    if len(data) > limit:
        raise ShadeError(too_big or f"{what} {path} is larger than {_size(limit)}")
    return data


def _size(n: int) -> str:
    return f"{n / 2**20:g} MiB" if n >= 2**20 else f"{n} bytes"


def collect(inputs) -> list[str]:
    """Mesh files from paths: files as given, folders searched recursively (sorted, by
    EXTENSIONS), and @list.txt files naming one input per line (# comments, blank lines skipped)."""
    out = []
    for item in inputs:
        item = os.fspath(item)
        if item.startswith("@"):
            data = read_regular(item[1:], LIST_MAX_BYTES, "the input list", f"the input list {item[1:]} is larger "
                                f"than {_size(LIST_MAX_BYTES)}; split it into several @lists")
            try:
                lines = data.decode("utf-8").splitlines()
            except UnicodeDecodeError:
                raise ShadeError(f"the input list {item[1:]} is not UTF-8 text") from None
            base = os.path.dirname(os.path.abspath(item[1:]))
            out += collect([os.path.join(base, s.strip()) for s in lines if s.strip() and not s.lstrip().startswith("#")])
        elif os.path.isdir(item):
            for root, dirs, files in os.walk(item):
                dirs.sort()
                out += [os.path.join(root, f) for f in sorted(files) if f.lower().endswith(EXTENSIONS)]
        elif os.path.exists(item):
            out.append(item)
        else:
            raise ShadeError(f"input not found: {item}")
    seen, unique = set(), []
    for p in out:
        if os.path.abspath(p) not in seen:
            seen.add(os.path.abspath(p))
            unique.append(p)
    return unique


NAME_FIELDS = ("stem", "mode", "parent")


def output_name(template: str, path: str, mode: str) -> str:
    """The output file name for one mesh and mode: {stem}, {mode} and {parent} (the folder's name).
    It is relative to OUTDIR and may name subfolders of it (plan() checks it stays inside). Only
    the bare fields are allowed (no .attribute, [index], :spec or !conversion), so a name costs
    no more than its text."""
    if os.path.isabs(template):
        raise ShadeError(f"--name {template!r} is an absolute path; give a name inside OUTDIR")
    values = dict(stem=os.path.splitext(os.path.basename(path))[0], mode=mode,
                  parent=os.path.basename(os.path.dirname(os.path.abspath(path))))
    try:
        fields = list(string.Formatter().parse(template))
    except ValueError as exc:  # a lone { or }
        raise ShadeError(f"bad --name {template!r}: use {{stem}}, {{mode}} and {{parent}}, and {{{{ or }}}} for a "
                         f"brace ({exc})") from None
    parts = []
    for literal, name, spec, conversion in fields:
        parts.append(literal)
        if name is None:
            continue
        if name not in NAME_FIELDS or spec or conversion:
            field = "{" + name + ("!" + conversion if conversion else "") + (":" + spec if spec else "") + "}"
            raise ShadeError(f"bad --name {template!r}: {field[:60]} is not allowed; use only {{stem}}, "
                             "{mode} and {parent}, as they are (no attributes, indexes, format specs or conversions)")
        parts.append(values[name])
    name = "".join(parts)
    if not name.lower().endswith(".png"):
        raise ShadeError(f"--name must make .png files, got {name!r}")
    return name


def _separating(template: str, a, b) -> str:
    """What to add to --name so that (path, mode) a and b get different names: the fields that
    differ between them and are not in the template yet, or advice when none would."""
    used = {name for _, name, _, _ in string.Formatter().parse(template) if name}
    (pa, ma), (pb, mb) = a, b
    stem = lambda p: os.path.splitext(os.path.basename(p))[0]  # noqa: E731
    parent = lambda p: os.path.basename(os.path.dirname(os.path.abspath(p)))  # noqa: E731
    differ = [f for f, x, y in (("stem", stem(pa), stem(pb)), ("parent", parent(pa), parent(pb)), ("mode", ma, mb))
              if x != y and f not in used]
    if differ:
        return "add " + " or ".join("{" + f + "}" for f in differ) + " to it"
    return "rename one of the meshes or render them to different OUTDIRs"


@dataclass
class Task:
    path: str
    outputs: list          # [(mode, output path)]
    options: Options       # the render options (each mode replaces options.mode)
    key: str = ""          # Options.key: a rerun with other options or modes redoes the mesh
    metadata: dict = field(default_factory=dict)


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _same(path: str, want, size=None) -> bool:
    """Whether the file at path holds the bytes whose digest (and size, in newer records) the
    manifest recorded: a regular file, never a symbolic link, of that size, hashed in chunks."""
    if want is None:
        return False
    try:
        st = os.lstat(path)
        if not stat.S_ISREG(st.st_mode) or (size is not None and st.st_size != size) or st.st_size > 2**31:
            return False
        f = os.fdopen(files.open_own(path, os.O_RDONLY, create=False), "rb")
    except OSError:
        return False
    h = hashlib.sha256()
    with f:
        left = os.fstat(f.fileno()).st_size  # never past the size it has (a file that grows is not read on)
        if left != st.st_size:
            return False
        while left > 0 and (chunk := f.read(min(left, 1 << 20))):
            h.update(chunk)
            left -= len(chunk)
    return left == 0 and h.hexdigest() == want


def plan(paths, outdir: str, modes, template: str, options: Options, force: bool = False, sheet: str | None = None):
    """(tasks to run, manifest records of the meshes skipped as done). Every output is checked
    here, before any work: inside OUTDIR, none for two meshes, none an input; nor is the --sheet
    one of them, an input or the manifest. A mesh counts as done only when its manifest line says
    so with these options and every image still holds the bytes written then."""
    key = options.key(modes)  # the resume key: the same in every process for equal options
    root = os.path.realpath(outdir)
    inputs = {os.path.realpath(p): p for p in paths}
    taken = {os.path.join(root, MANIFEST): "the manifest", os.path.join(root, LOCK): "the lock file"}
    sheet = sheet and os.path.realpath(sheet)
    if sheet in taken or sheet in inputs:
        raise ShadeError(f"--sheet {sheet} is {taken.get(sheet) or 'an input'}; choose another name")
    done = {} if force else read_manifest(outdir)
    tasks, skipped, names = [], [], {}
    for p in paths:
        outputs = [(m, os.path.join(outdir, output_name(template, p, m))) for m in modes]
        for m, o in outputs:
            real = os.path.realpath(o)
            if os.path.commonpath([root, real]) != root or real == root:
                raise ShadeError(f"--name {template!r} gives {o} for {p}, outside {outdir}; names must stay inside "
                                 "OUTDIR (subfolders of it are fine)")
            if real in names:
                other = names[real][0]
                both = f"both {other} and {p}" if other != p else f"{p} in both {names[real][1]} and {m}"
                raise ShadeError(f"--name {template!r} gives {o} for {both}; "
                                 f"{_separating(template, names[real], (p, m))}")
            if real in inputs or real in taken:
                raise ShadeError(f"--name {template!r} gives {o} for {p}, which is {taken.get(real) or 'an input'}")
            if real == sheet:
                raise ShadeError(f"--sheet {sheet} is the {m} image of {p}; choose another name")
            names[real] = p, m
        r = done.get(os.path.abspath(p))
        fresh = r is not None and r.get("status") == "ok" and r.get("key") == key and all(
            os.path.exists(o) and os.path.getmtime(o) >= os.path.getmtime(p) and _same(o, want, size)
            for (_, o), want, size in zip(outputs, r.get("sha256") or [None] * len(outputs),
                                          r.get("bytes") or [None] * len(outputs)))
        if fresh:
            skipped.append(r)
        else:
            tasks.append(Task(p, outputs, options, key))
    return tasks, skipped


def read_manifest(outdir: str) -> dict:
    """The latest record of each input in OUTDIR's manifest ({} when there is none). A line cut
    short by a crash, or one that is not a record, is skipped (that mesh is simply redone); a
    manifest that is not a regular file is refused, never waited on."""
    path = os.path.join(outdir, MANIFEST)
    if not os.path.lexists(path):
        return {}
    try:
        f = os.fdopen(files.open_own(path, os.O_RDONLY, create=False), "rb")
    except OSError as exc:
        raise ShadeError(f"cannot read the manifest {path}: {exc.strerror or exc}; remove it or choose another -o") \
            from None
    latest = {}
    with f:
        for line in f:
            try:
                r = json.loads(line)
            except (ValueError, RecursionError):
                continue
            if isinstance(r, dict) and isinstance(r.get("input"), str):
                latest[r["input"]] = r
    return latest


def open_manifest(outdir: str):
    """OUTDIR's manifest opened to append records (created when missing); a FIFO or device in its
    place is refused at once (opening one to write would wait for a reader)."""
    path = os.path.join(outdir, MANIFEST)
    try:
        return os.fdopen(files.open_own(path, os.O_WRONLY | os.O_APPEND), "a", encoding="utf-8")
    except files.NotRegular as exc:
        raise ShadeError(f"the manifest {exc}; remove it or choose another -o") from None
    except OSError as exc:
        raise ShadeError(f"cannot write the manifest {path}: {exc.strerror}") from None


def record(task: Task, result: dict) -> dict:
    """The manifest record of a finished task: input, status, options key, seconds, warnings; for
    an ok one its outputs, triangles, and each image's sha256 and size (what a rerun checks), for
    a failed one the error line."""
    r = dict(input=os.path.abspath(task.path), status=result["status"], key=task.key,
             seconds=round(result.get("seconds", 0.0), 3), warnings=result.get("warnings", []))
    if result["status"] == "ok":
        images = result["images"]
        r.update(outputs=[o for _, o in task.outputs], triangles=result["triangles"],
                 sha256=[digest(data) for data in images], bytes=[len(data) for data in images])
    else:
        r["error"] = result["error"]
    return r


def write_outputs(task: Task, images) -> None:
    """Write a task's encoded images to its outputs, each atomically (subfolders of OUTDIR that
    --name gives are made)."""
    for (_, out), data in zip(task.outputs, images):
        os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
        files.atomic_write(out, lambda f, data=data: f.write(data))


def finish(task: Task, result: dict, manifest) -> dict:
    """What the parent does with each result (run's on_result): write the images of an ok task,
    then append its record to the open manifest as one JSON line, flushed (so an interrupted
    batch keeps every finished mesh). Returns the record."""
    if result["status"] == "ok":
        write_outputs(task, result["images"])
    r = record(task, result)
    manifest.write(json.dumps(r) + "\n")
    manifest.flush()
    return r


def sheet_rows(paths, outdir: str, modes, template: str) -> list:
    """contact_sheet's rows for the inputs `paths`, from OUTDIR's manifest: each mesh's images if
    its latest record is ok (the names plan() made and checked, never paths a manifest line
    names), else None and its error."""
    latest = read_manifest(outdir)
    rows = []
    for p in paths:
        r = latest.get(os.path.abspath(p), {})
        images = {m: os.path.join(outdir, output_name(template, p, m)) for m in modes}
        rows.append((p, images if r.get("status") == "ok" else None, r.get("error")))
    return rows


def write_sheet(path: str, paths, outdir: str, modes, template: str, size) -> str:
    """The contact sheet of the inputs `paths` (sheet_rows, contact_sheet) written to `path` as PNG,
    cells of at most 160 pixels wide in the images' aspect; returns the path."""
    from .writers import write_picture

    w, h = size
    scale = min(1.0, 160 / w)
    cell = (max(1, int(w * scale)), max(1, int(h * scale)))
    return write_picture(path, contact_sheet(sheet_rows(paths, outdir, modes, template), modes, cell),
                         "the contact sheet")


def lock(outdir: str):
    """Take OUTDIR's lock (a non-blocking flock on OUTDIR/.shade-batch.lock, holding this pid) for
    as long as the returned file stays open; refuse when another batch holds it. Where flock is
    missing (Windows, some network filesystems) there is no lock."""
    path = os.path.join(outdir, LOCK)
    try:
        f = os.fdopen(files.open_own(path, os.O_RDWR), "r+", encoding="utf-8")
    except files.NotRegular as exc:
        raise ShadeError(f"the lock file {exc}; remove it or choose another -o") from None
    except OSError as exc:
        raise ShadeError(f"cannot write to the output folder {outdir}: {exc.strerror}") from None
    try:
        import fcntl
    except ImportError:
        return f
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        pid = f.read().strip() or "?"
        f.close()
        raise ShadeError(f"another shade batch (pid {pid}) is writing to {outdir}; wait for it to finish, or "
                         "choose another -o") from None
    except OSError:
        return f  # a filesystem without locks (some NFS): unlocked, as on Windows
    f.seek(0)
    f.truncate()
    f.write(f"{os.getpid()}\n")
    f.flush()
    return f


_RENDERERS = None  # per thread (a Dask worker runs tasks on several): the Renderers by size
KEEP_RENDERERS = 2  # sizes whose buffers a worker thread keeps


def _renderer(size):
    """This thread's shade.Renderer of `size`, one render thread: frame after frame of a worker
    reuse its buffers. The last KEEP_RENDERERS sizes are kept."""
    import threading

    from .render import Renderer

    global _RENDERERS
    if _RENDERERS is None:
        _RENDERERS = threading.local()
    kept = getattr(_RENDERERS, "by_size", None)
    if kept is None:
        kept = _RENDERERS.by_size = {}
    size = tuple(size)
    renderer = kept.pop(size, None) or Renderer(size, threads=1)
    kept[size] = renderer  # the most recent last
    while len(kept) > KEEP_RENDERERS:
        del kept[next(iter(kept))]
    return renderer


def run_task(path: str, modes, options: Options, metadata: dict | None = None, files: dict | None = None) -> dict:
    """In a worker: load, render every mode with one thread, encode; never raise for a bad mesh.
    files: the mesh's bytes and its companions' as bundle() packs them, for a worker that cannot
    read `path` (Dask): they are written to a private temporary folder, loaded from there and
    removed; the images and errors still name `path`."""
    import shutil
    import tempfile

    from . import load_mesh
    from .diagnose import warnings
    from .writers import png_bytes

    t = time.perf_counter()
    folder = source = None
    try:
        if files is not None:
            folder = tempfile.mkdtemp(prefix="shade-task-")
            source = unpack(files, folder)
        mesh = load_mesh(source or path, normals=options.normals or "mean")
        images, said = [], {}
        renderer = _renderer(options.size)
        for m in modes:
            image = renderer.render(mesh, options, mode=m, normals=None, outputs=("face",))  # face: the warnings'
            said.update(dict.fromkeys(warnings(mesh, image, options.two_sided)))  # once each
            meta = None if metadata is None else {"mesh_path": os.path.abspath(path), **metadata, "mesh": path,
                                                  "options": dict(metadata.get("options", {}), mode=m)}
            images.append(png_bytes(renderer.to_uint8(image), meta))
        return dict(status="ok", triangles=len(mesh.faces), seconds=time.perf_counter() - t, images=images,
                    warnings=list(said))
    except ShadeError as exc:
        error = str(exc)
    except Exception as exc:  # a bug or a library's surprise: recorded, the batch goes on
        error = f"{type(exc).__name__}: {exc}"
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
    return dict(status="failed", error=error.replace(source, path) if source else error,
                seconds=time.perf_counter() - t)


def _companions(path: str, data: bytes) -> list[str]:
    """The names a mesh file refers to, as trimesh asks its resolver for them: an OBJ's first
    mtllib and that MTL's map_Kd textures; a glTF's (or GLB's) external buffers and images."""
    ext = os.path.splitext(path)[1].lower()
    if ext == ".obj":
        text = data.decode("utf-8", "replace").replace("\r\n", "\n").replace("\\\n", "")
        at = text.find("mtllib")
        if at < 0:
            return []
        end = text.find("\n", at)
        return [text[at + 6:end if end >= 0 else None].strip()]
    if ext in (".gltf", ".glb"):
        from .formats import gltf_json

        tree = gltf_json(data, ext[1:])
        if tree is None:
            return []  # not readable JSON: the worker's loader says why
        lists = [tree.get(key) for key in ("buffers", "images")]
        return [x["uri"] for items in lists if isinstance(items, list) for x in items
                if isinstance(x, dict) and isinstance(x.get("uri"), str) and "base64," not in x["uri"]]
    return []


def _textures(mtl: bytes) -> list[str]:
    names = []
    for line in mtl.decode("utf-8", "replace").splitlines():
        words = line.strip().split()
        if len(words) > 1 and words[0].lower() == "map_kd":
            names.append(line[line.lower().index("map_kd") + 6:].strip())
    return names


def _resolve(root: str, name: str) -> str | None:
    """The file `name` names as trimesh's FilePathResolver finds it (the name, without a leading
    '/', or its last part; only inside root), relative to root; None when there is none."""
    from pathlib import Path

    from .loaders import companion_candidates

    base = Path(root).resolve()
    for candidate in companion_candidates(name):
        if not candidate:
            continue
        p = (base / candidate).resolve()
        if p.is_relative_to(base) and p != base and p.exists():
            return str(p.relative_to(base))
    return None


def bundle(path: str, limit: int | None = None) -> dict:
    """{name: bytes}: the mesh (its file name) and the companion files it names (relative to its
    folder), for a Dask worker that cannot see them. Only regular files are read, companions that
    are missing or not regular files are left out (the worker's loader then notes them missing,
    as a local render does), and the total is at most `limit` bytes (SHIP_MAX_BYTES)."""
    limit = SHIP_MAX_BYTES if limit is None else limit
    over = f"{path} and its companion files are over {_size(limit)}, too much to send to the Dask workers"

    data = read_regular(path, limit, "mesh", over)
    files, left = {os.path.basename(path): data}, limit - len(data)
    root = os.path.dirname(os.path.abspath(path))
    names, is_obj = _companions(path, data), path.lower().endswith(".obj")
    while names:
        name, is_mtl, is_obj = names.pop(0), is_obj, False  # an OBJ names its MTL, which names textures
        rel = _resolve(root, name)
        if rel is None or rel in files:
            continue
        try:
            files[rel] = read_regular(os.path.join(root, rel), left, "file", over)
        except ShadeError as exc:
            if str(exc) == over:
                raise
            continue  # not a regular file, or unreadable: left out
        left -= len(files[rel])
        if is_mtl:
            names += _textures(files[rel])
    return files


def unpack(files: dict, folder: str) -> str:
    """Write bundle()'s files into `folder` (names kept; an absolute name or one with '..' is
    refused, so nothing lands outside it); returns the mesh's path there (the first file)."""
    for name in files:  # every name checked before anything is written
        parts = name.replace("\\", "/").split("/")
        if os.path.isabs(name) or ".." in parts or "" in parts:
            raise ShadeError(f"refusing to write {name!r} outside the task's folder")
    for name, data in files.items():
        target = os.path.join(folder, *name.replace("\\", "/").split("/"))
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "xb") as f:
            f.write(data)
    return os.path.join(folder, next(iter(files)))


_started = None  # in a pool worker: where each task reports (number, pid, start time)


def _init_worker(started=None, parent=None):
    """A pool worker: one render thread; SIGTERM kills it (the parent's handler is not inherited);
    it dies with the parent (prctl PR_SET_PDEATHSIG on Linux, else a thread watching getppid)."""
    global _started
    _started = started
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if parent is None:
        return
    armed = False  # (the signal comes when the thread that forked this worker ends: run()'s, which outlives it)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            armed = ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0) == 0  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)
    if not armed:
        import threading

        def watch():
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, daemon=True).start()


def _pool_task(n, path, modes, options, metadata):
    _started.put((n, os.getpid(), time.monotonic()))
    return run_task(path, modes, options, metadata)


class _TaskTimeout(BaseException):
    """--workers 0: the interval timer went off (not an Exception, so run_task does not record it)."""


def _timed_out(timeout) -> dict:
    return dict(status="failed", error=f"timed out after {timeout:g} s", seconds=float(timeout))


def _in_process(task, timeout):
    """--workers 0: the task here, under an interval timer where there is one (Unix): the limit
    interrupts Python code (a hung read, a slow loader), not a kernel, which runs to its end first."""
    import threading

    args = (task.path, [m for m, _ in task.outputs], task.options, task.metadata)
    if not timeout or not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        return run_task(*args)

    def expire(signum, frame):
        raise _TaskTimeout

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        return run_task(*args)
    except _TaskTimeout:
        return _timed_out(timeout)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _round(queue, workers, on_result, timeout) -> list:
    """Run tasks from the front of `queue` on one pool until it is empty or the pool breaks.
    Returns the tasks in flight when a worker died on its own. A task past its time limit is
    reported failed and its worker killed; the others in flight go back to the front of the queue."""
    import multiprocessing
    import queue as queues
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else None)
    started = ctx.Queue()
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker, initargs=(started, os.getpid()))
    flight, running, count = {}, {}, 0  # future: (number, task); number: (pid, start)
    try:
        while queue or flight:
            while queue and len(flight) < 2 * workers:
                task = queue.pop(0)
                count += 1
                flight[pool.submit(_pool_task, count, task.path, [m for m, _ in task.outputs], task.options,
                                   task.metadata)] = (count, task)
            due = [running[n][1] + timeout - time.monotonic() for n, _ in flight.values() if n in running] \
                if timeout else []
            finished, _ = wait(flight, timeout=min([1.0] + [max(0.0, d) + 0.01 for d in due]),
                               return_when=FIRST_COMPLETED)
            while True:
                try:
                    n, pid, t0 = started.get_nowait()
                except queues.Empty:
                    break
                running[n] = (pid, t0)
            for fut in finished:
                if not isinstance(fut.exception(), BrokenProcessPool):
                    n, task = flight.pop(fut)
                    running.pop(n, None)
                    on_result(task, fut.result())
            if any(fut in flight for fut in finished):
                return [task for _, task in flight.values()]  # the pool is gone: these died with it
            late = {fut for fut, (n, _) in flight.items()
                    if timeout and n in running and time.monotonic() - running[n][1] > timeout}
            if late:
                for fut in late:
                    try:
                        os.kill(running[flight[fut][0]][0], getattr(signal, "SIGKILL", signal.SIGTERM))
                    except ProcessLookupError:
                        pass
                wait(flight)
                for fut, (n, task) in flight.items():
                    if fut.exception() is None:
                        on_result(task, fut.result())  # it ended just before the kill
                    elif fut in late:
                        on_result(task, _timed_out(timeout))
                    else:
                        queue.insert(0, task)  # killed with the pool: run again
                return []
        return []
    except BaseException:
        for p in list((getattr(pool, "_processes", None) or {}).values()):
            p.kill()  # interrupted (Ctrl-C, SIGTERM): no worker outlives the batch
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        started.close()


def run(tasks, workers: int, on_result, timeout: float | None = None) -> None:
    """Run the tasks on `workers` processes (0: in this process), at most 2 per worker in flight,
    calling on_result(task, result) in completion order. When a worker dies, every task that was
    in flight with it is run again alone in a fresh process: the one that dies again is reported
    failed, the others succeed. A task running longer than `timeout` seconds is killed and
    reported failed ("timed out after N s"); the others in flight with it run again."""
    if workers == 0:
        for task in tasks:
            on_result(task, _in_process(task, timeout))
        return
    queue, suspects = list(tasks), []
    while queue:
        suspects += _round(queue, workers, on_result, timeout)
    for task in suspects:  # alone, so a task that kills its worker harms no other
        if _round([task], 1, on_result, timeout):
            on_result(task, dict(status="failed", error="the worker process died (twice)", seconds=0.0))


def _executing(dask_worker) -> list:
    """On a Dask worker (Client.run): the keys of the tasks it is running now."""
    return [ts.key for ts in dask_worker.state.executing]


def run_dask(tasks, scheduler: str, on_result, workers: int | None = None, timeout: float | None = None) -> None:
    """Run the tasks on a Dask cluster: `scheduler` is an address (tcp://host:8786) or 'local'
    (a LocalCluster of `workers` one-thread processes). The client submits at most 2 tasks per
    worker thread at a time, so memory stays flat on huge inputs. Each task carries its mesh's
    bytes and companion files (bundle()) and workers return the encoded images, which this process
    writes: the workers need shade installed, no shared filesystem. Dask reruns a task whose
    worker died; one that keeps killing workers is reported failed. A task still running `timeout`
    seconds after a worker was seen running it (the workers are asked about tasks in flight for
    over a second, at most twice a second) is reported failed and cancelled; Dask cannot stop a
    running task, so its worker thread stays busy until the task ends."""
    try:
        from distributed import Client, LocalCluster, wait
        from distributed.scheduler import KilledWorker
    except ImportError:
        raise ShadeError("--scheduler needs Dask: pip install 'shade[dask]'") from None
    from .kernels import cores

    cluster = None
    try:
        if scheduler == "local":
            cluster = LocalCluster(n_workers=workers or cores(), threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError) as exc:
                raise ShadeError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
            except (ValueError, TypeError) as exc:
                raise ShadeError(f"bad --scheduler address {scheduler!r} ({exc}); give tcp://HOST:PORT or "
                                 "local") from None
        with client:
            slots = 2 * max(1, sum(client.nthreads().values()))
            queue = list(tasks)
            flight = {}  # future: (task, submitted at, when a worker was first seen running it or None)

            def submit():
                while queue:
                    task = queue.pop(0)
                    try:
                        files = bundle(task.path)
                    except ShadeError as exc:
                        on_result(task, dict(status="failed", error=str(exc), seconds=0.0))
                        continue
                    if sum(map(len, files.values())) > 2**20:  # big: sent to a worker apart from the graph
                        files = client.scatter([files], hash=False)[0]
                    fut = client.submit(run_task, task.path, [m for m, _ in task.outputs], task.options,
                                        dict(task.metadata, mesh_path=os.path.abspath(task.path)), files, pure=False)
                    flight[fut] = (task, time.monotonic(), None)
                    return

            for _ in range(slots):
                submit()
            polled = 0.0
            while flight:
                now = time.monotonic()
                if timeout and now - polled > 0.5 and any(t0 is None and now - sent > 1.0
                                                          for _, sent, t0 in flight.values()):
                    polled = now  # a task in flight for a second: has a worker started it? (the clock starts then)
                    try:
                        running = {k for keys in client.run(_executing).values() for k in keys}
                    except Exception:  # a worker that cannot tell: count from the submission
                        running = {f.key for f in flight}
                    for fut, (task, sent, t0) in flight.items():
                        if t0 is None and fut.key in running:
                            flight[fut] = (task, sent, now)
                due = [t0 + timeout - now for _, _, t0 in flight.values() if t0 is not None] if timeout else []
                try:
                    finished = wait(list(flight), timeout=min([1.0] + [max(0.0, d) + 0.01 for d in due]),
                                    return_when="FIRST_COMPLETED").done
                except TimeoutError:
                    finished = ()
                for fut in finished:
                    task = flight.pop(fut)[0]
                    try:
                        result = fut.result()
                    except KilledWorker:
                        result = dict(status="failed", error="the task killed its Dask workers", seconds=0.0)
                    except Exception as exc:
                        result = dict(status="failed", error=f"{type(exc).__name__}: {exc}", seconds=0.0)
                    on_result(task, result)
                    fut.release()
                    submit()
                for fut, (task, _, t0) in list(flight.items()):
                    if timeout and t0 is not None and time.monotonic() - t0 > timeout:
                        del flight[fut]
                        fut.cancel()
                        on_result(task, _timed_out(timeout))
                        submit()
    finally:
        if cluster is not None:
            cluster.close()


def contact_sheet(rows, modes, cell=(160, 120), font_size: int = 11):
    """A labelled grid (uint8): one row per mesh, one column per mode; each cell the image scaled
    to fit `cell` (or a dark cell saying why it failed), labelled '<stem> · <mode>' beneath in
    up to two lines that fit the cell (fit_text: wrapped at spaces, an ellipsis for the rest).
    rows: [(input path, {mode: image path} or None, error or None)]."""
    from PIL import Image as PILImage, ImageDraw

    from .labels import fit_text, font as label_font

    W, H = cell
    pitch, gap = font_size + 3, 4
    label = 2 * pitch + 4
    sheet = PILImage.new("RGB", (gap + len(modes) * (W + gap), gap + len(rows) * (H + label + gap)), (48, 48, 48))
    pen = ImageDraw.Draw(sheet)
    font = label_font(font_size)
    for r, (path, images, error) in enumerate(rows):
        stem = os.path.splitext(os.path.basename(path))[0]
        for c, mode in enumerate(modes):
            x, y = gap + c * (W + gap), gap + r * (H + label + gap)
            if images and mode in images:
                with files.open_regular(images[mode]) as f, PILImage.open(f) as im:
                    im = im.convert("RGB")
                    im.thumbnail((W, H))
                    sheet.paste(im, (x + (W - im.width) // 2, y + (H - im.height) // 2))
                text = f"{stem} · {mode}"
            else:
                pen.rectangle([x, y, x + W - 1, y + H - 1], fill=(20, 20, 20))
                text = f"{stem}: failed"
                why = (error or "").replace(os.path.abspath(path), "").replace(path, "").lstrip(" :")
                for k, line in enumerate(fit_text(why, font, W - 8, max(1, (H - 8) // pitch))):
                    pen.text((x + 4, y + 4 + k * pitch), line, fill=(230, 90, 80), font=font)
            lines = fit_text(text, font, W - 4, 2)
            if images and mode in images and not (lines and lines[-1].endswith(mode)):  # keep the mode in view
                lines = fit_text(stem, font, W - 4, 1) + fit_text(f"· {mode}", font, W - 4, 1)
            for k, line in enumerate(lines):
                pen.text((x + 2, y + H + 2 + k * pitch), line, fill=(255, 255, 255), font=font)
    import numpy as np

    return np.asarray(sheet)
