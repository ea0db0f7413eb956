"""Batch rendering: many meshes, each in one or more modes, on a local process pool.

A task is one mesh: a worker process loads it, renders every mode with one render thread (the
pool has one worker per core, so the machine is not oversubscribed) and returns the encoded
PNGs; the parent writes them atomically and appends one JSON line per mesh to OUTDIR's
manifest (status, outputs, triangles, seconds, the error line). A rerun skips every mesh whose
outputs exist, are newer than the mesh, and were made with the same options (--force redoes
them). One broken mesh never stops the batch; when a worker dies, the tasks that were in flight
with it run again one by one in fresh processes, and the one that dies again is recorded as failed.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass, field

from .errors import ShadeError

EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")  # the mesh formats trimesh reads
MANIFEST = "manifest.jsonl"


def collect(inputs) -> list[str]:
    """Mesh files from paths: files as given, folders searched recursively (sorted, by
    EXTENSIONS), and @list.txt files naming one input per line (# comments, blank lines skipped)."""
    out = []
    for item in inputs:
        item = os.fspath(item)
        if item.startswith("@"):
            try:
                lines = open(item[1:], encoding="utf-8").read().splitlines()
            except OSError as exc:
                raise ShadeError(f"cannot read the input list {item[1:]}: {exc.strerror}") from None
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


def output_name(template: str, path: str, mode: str) -> str:
    """The output file name for one mesh and mode: {stem}, {mode} and {parent} (the folder's name)."""
    stem = os.path.splitext(os.path.basename(path))[0]
    try:
        name = template.format(stem=stem, mode=mode, parent=os.path.basename(os.path.dirname(os.path.abspath(path))))
    except (KeyError, IndexError, ValueError) as exc:
        raise ShadeError(f"bad --name {template!r}: use {{stem}}, {{mode}} and {{parent}} ({exc})") from None
    if not name.lower().endswith(".png"):
        raise ShadeError(f"--name must make .png files, got {name!r}")
    return name


@dataclass
class Task:
    path: str
    outputs: list          # [(mode, output path)]
    kwargs: dict           # shade.render keyword arguments (no mode)
    key: str = ""          # a hash of the options: a rerun with other options redoes the mesh
    metadata: dict = field(default_factory=dict)


def options_key(modes, kwargs) -> str:
    return hashlib.sha256(json.dumps([list(modes), repr(sorted(kwargs.items()))]).encode()).hexdigest()[:16]


def plan(paths, outdir: str, modes, template: str, kwargs: dict, force: bool = False):
    """(tasks to run, manifest records of the meshes skipped as done)."""
    key = options_key(modes, kwargs)
    done = {}
    manifest = os.path.join(outdir, MANIFEST)
    if os.path.exists(manifest) and not force:
        for line in open(manifest, encoding="utf-8"):
            try:
                r = json.loads(line)
            except ValueError:
                continue  # a line cut short by a crash: that mesh is simply redone
            done[r.get("input")] = r
    tasks, skipped, names = [], [], {}
    for p in paths:
        outputs = [(m, os.path.join(outdir, output_name(template, p, m))) for m in modes]
        for _, o in outputs:
            if o in names:
                raise ShadeError(f"--name {template!r} gives {o} for both {names[o]} and {p}; add {{parent}} or "
                                 "{mode} to it")
            names[o] = p
        r = done.get(os.path.abspath(p))
        fresh = r is not None and r.get("status") == "ok" and r.get("key") == key and all(
            os.path.exists(o) and os.path.getmtime(o) >= os.path.getmtime(p) for _, o in outputs)
        if fresh:
            skipped.append(r)
        else:
            tasks.append(Task(p, outputs, kwargs, key))
    return tasks, skipped


def encode_png(rgb8, metadata: dict | None = None) -> bytes:
    """PNG bytes (zlib level 1, as shade render writes), with the render parameters as its 'shade' text."""
    import imageio.v3 as iio
    from PIL.PngImagePlugin import PngInfo

    from .framebuffer import METADATA_KEY, PNG_COMPRESSION

    info = PngInfo()
    if metadata is not None:
        info.add_text(METADATA_KEY, json.dumps(metadata, sort_keys=True))
    return iio.imwrite("<bytes>", rgb8, extension=".png", compress_level=PNG_COMPRESSION, pnginfo=info)


def run_task(path: str, modes, kwargs: dict, metadata: dict | None = None) -> dict:
    """In a worker: load, render every mode with one thread, encode; never raise for a bad mesh."""
    from . import load_mesh, render
    from .diagnose import warnings

    t = time.perf_counter()
    try:
        mesh = load_mesh(path, normals=kwargs.get("normals") or "mean")
        images, said = [], {}
        for m in modes:
            image = render(mesh, mode=m, **{**kwargs, "threads": 1, "normals": None})
            said.update(dict.fromkeys(warnings(mesh, image, kwargs.get("two_sided", False))))  # once each
            meta = None if metadata is None else dict(metadata, mesh=path, mesh_path=os.path.abspath(path),
                                                      options=dict(metadata["options"], mode=m))
            images.append(encode_png(image.to_uint8(threads=1), meta))
        return dict(status="ok", triangles=len(mesh.faces), seconds=time.perf_counter() - t, images=images,
                    warnings=list(said))
    except ShadeError as exc:
        return dict(status="failed", error=str(exc), seconds=time.perf_counter() - t)
    except Exception as exc:  # a bug or a library's surprise: recorded, the batch goes on
        return dict(status="failed", error=f"{type(exc).__name__}: {exc}", seconds=time.perf_counter() - t)


def _init_worker():
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def run(tasks, workers: int, on_result) -> None:
    """Run the tasks on `workers` processes (0: in this process), at most 2 per worker in flight,
    calling on_result(task, result) in completion order. When a worker dies, every task that was
    in flight with it is run again alone in a fresh process: the one that dies again is reported
    failed, the others succeed."""
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    def submit(pool, task):
        return pool.submit(run_task, task.path, [m for m, _ in task.outputs], task.kwargs, task.metadata)

    if workers == 0:
        for task in tasks:
            on_result(task, run_task(task.path, [m for m, _ in task.outputs], task.kwargs, task.metadata))
        return
    queue, suspects = list(tasks), []
    while queue:
        with ProcessPoolExecutor(workers, initializer=_init_worker) as pool:
            flight = {}
            while queue or flight:
                while queue and len(flight) < 2 * workers:
                    task = queue.pop(0)
                    flight[submit(pool, task)] = task
                finished, _ = wait(flight, return_when=FIRST_COMPLETED)
                for fut in finished:
                    task = flight.pop(fut)
                    try:
                        on_result(task, fut.result())
                    except BrokenProcessPool:
                        suspects.append(task)
                if any(isinstance(f.exception(), BrokenProcessPool) for f in finished if f.done()):
                    suspects += list(flight.values())  # the pool is gone: these died with it
                    break
    for task in suspects:  # alone, so a task that kills its worker harms no other
        with ProcessPoolExecutor(1, initializer=_init_worker) as pool:
            try:
                result = submit(pool, task).result()
            except BrokenProcessPool:
                result = dict(status="failed", error="the worker process died (twice)", seconds=0.0)
        on_result(task, result)


def run_dask(tasks, scheduler: str, on_result, workers: int | None = None) -> None:
    """Run the tasks on a Dask cluster: `scheduler` is an address (tcp://host:8786) or 'local'
    (a LocalCluster of `workers` one-thread processes). The client submits at most 2 tasks per
    worker thread at a time, so memory stays flat on huge inputs; workers return the encoded
    images and this process writes them, so the workers need no shared filesystem (but shade
    installed). Dask reruns a task whose worker died; one that keeps killing workers is
    reported failed."""
    try:
        from distributed import Client, LocalCluster, as_completed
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
        with client:
            slots = 2 * max(1, sum(client.nthreads().values()))
            queue = list(tasks)
            pending = as_completed()
            owner = {}

            def submit(task):
                fut = client.submit(run_task, task.path, [m for m, _ in task.outputs], task.kwargs, task.metadata,
                                    pure=False)
                owner[fut.key] = task
                pending.add(fut)

            for _ in range(min(slots, len(queue))):
                submit(queue.pop(0))
            for fut in pending:
                task = owner.pop(fut.key)
                try:
                    result = fut.result()
                except KilledWorker:
                    result = dict(status="failed", error="the task killed its Dask workers", seconds=0.0)
                except Exception as exc:
                    result = dict(status="failed", error=f"{type(exc).__name__}: {exc}", seconds=0.0)
                on_result(task, result)
                fut.release()
                if queue:
                    submit(queue.pop(0))
    finally:
        if cluster is not None:
            cluster.close()


def fit_text(text: str, font, width: float, lines: int = 1) -> list[str]:
    """`text` wrapped at spaces into at most `lines` lines each at most `width` pixels wide in
    `font` (measured with font.getlength); what still does not fit ends in an ellipsis."""
    def clip(line):
        if font.getlength(line) <= width:
            return line
        while line and font.getlength(line.rstrip() + "\u2026") > width:
            line = line[:-1]
        return line.rstrip() + "\u2026" if line else ""

    out, words = [], text.split()
    while words and len(out) < lines:
        line = words.pop(0)
        while words and font.getlength(f"{line} {words[0]}") <= width:
            line += " " + words.pop(0)
        if words and len(out) == lines - 1:  # the last line: the rest, cut short
            line = " ".join([line] + words)
            words = []
        out.append(clip(line))
    return [line for line in out if line]


def contact_sheet(rows, modes, cell=(160, 120), font_size: int = 11):
    """A labelled grid (uint8): one row per mesh, one column per mode; each cell the image scaled
    to fit `cell` (or a dark cell saying why it failed), labelled '<stem> · <mode>' beneath in
    up to two lines that fit the cell (fit_text: wrapped at spaces, an ellipsis for the rest).
    rows: [(input path, {mode: image path} or None, error or None)]."""
    from PIL import Image as PILImage, ImageDraw, ImageFont

    W, H = cell
    pitch, gap = font_size + 3, 4
    label = 2 * pitch + 4
    sheet = PILImage.new("RGB", (gap + len(modes) * (W + gap), gap + len(rows) * (H + label + gap)), (48, 48, 48))
    pen = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=font_size)
    for r, (path, images, error) in enumerate(rows):
        stem = os.path.splitext(os.path.basename(path))[0]
        for c, mode in enumerate(modes):
            x, y = gap + c * (W + gap), gap + r * (H + label + gap)
            if images and mode in images:
                with PILImage.open(images[mode]) as im:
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
