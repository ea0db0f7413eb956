"""`shade batch`: many meshes, each in one or more modes, on a local process pool; resumable."""
from __future__ import annotations

import click

from .options import build_options, camera_options, compile_note, modes_option, lighting_options, surface_options
from .app import Terminated, version
from .params import Size, printable
from shade.options import MAX_SSAA


@click.command(short_help="Render many meshes (files, folders, @lists) to OUTDIR, resumable, on all cores.",
               epilog="""\b
Examples:
  shade batch meshes/ -o previews                       # every mesh in meshes/, Phong, 320x240
  shade batch @models.txt -o out --mode flat --mode phong --name "{parent}_{stem}_{mode}.png"
  shade batch scans/ -o out --workers 2 --size 512x512   # a rerun skips what is done; --force redoes
""")
@click.argument("inputs", nargs=-1, required=True, metavar="INPUTS...")
@click.option("-o", "--outdir", type=click.Path(file_okay=False), required=True,
              help="Folder for the images and manifest.jsonl (created if missing).")
@modes_option("--mode", "--modes", help="Mode(s) to render, one image each.")
@click.option("--name", "template", default="{stem}_{mode}.png", show_default=True,
              help="Output file name inside OUTDIR: {stem}, {mode}, {parent} (the mesh's folder); it may name "
                   "subfolders of OUTDIR ({parent}/{stem}.png), which are created.")
@click.option("--size", type=Size(), default="320x240", show_default=True, help="Image size in pixels.")
@click.option("--ssaa", type=click.IntRange(1, MAX_SSAA), default=1, show_default=True, help="N x N samples per pixel.")
@click.option("--workers", type=click.IntRange(0, 256), default=None,
              help="Worker processes, one render thread each. [default: all cores; 0: in this process]")
@click.option("--scheduler", default=None, metavar="ADDRESS|local",
              help="Run on a Dask cluster: its scheduler's address (tcp://host:8786), or 'local' for a "
                   "LocalCluster of --workers processes (pip install 'shade[dask]').")
@click.option("--task-timeout", type=click.FloatRange(min=0), default=600, show_default=True, metavar="SECONDS",
              help="A mesh that takes longer (load and every mode) is stopped and recorded as failed; 0: no limit. "
                   "The default is far more than a mesh of millions of faces takes at batch sizes. With "
                   "--workers 0 the limit stops Python code, not a running kernel.")
@click.option("--force", is_flag=True, help="Render every input again, even those done before.")
@click.option("--sheet", type=click.Path(dir_okay=False),
              help="Also write a labelled contact sheet (.png) of every input: a row per mesh, a column per mode.")
@click.option("-q", "--quiet", is_flag=True, help="No progress on stderr (the summary still prints).")
@surface_options
@camera_options
@lighting_options
def batch(inputs, outdir, modes, template, size, ssaa, workers, scheduler, task_timeout, force, sheet, quiet,
          **opts):
    """Render every mesh of INPUTS (files, folders searched recursively for OBJ, PLY, STL, OFF,
    GLB/glTF, or @list.txt files of paths) into OUTDIR, each auto-framed unless a camera is given.

    One line per mesh goes to OUTDIR/manifest.jsonl (status, outputs, triangles, seconds, the error
    line). A rerun skips meshes whose images are newer than the mesh, unchanged since, and made with
    the same options. One batch at a time writes to an OUTDIR. A broken or hung mesh never stops
    the batch; exit 1 when any failed.
    """
    import os
    import sys
    import time

    from shade import batch as b
    from shade.errors import ShadeError
    from shade.kernels import cores

    options = build_options(opts, size=size, ssaa=ssaa)
    paths = b.collect(inputs)
    try:
        os.makedirs(outdir, exist_ok=True)
    except OSError as exc:
        raise ShadeError(f"cannot create the output folder {outdir}: {exc.strerror}") from None
    if sheet is not None:
        from .options import check_picture

        check_picture(sheet, "--sheet")
    click.get_current_context().call_on_close(b.lock(outdir).close)  # one batch at a time per OUTDIR
    tasks, skipped = b.plan(paths, outdir, modes, template, options, force, sheet)
    for t in tasks:  # each image's record: these options in its mode (run_task); never threads or max_pixels
        t.metadata = dict(shade=version(), command="render", options=options.record())
    counts = dict(ok=0, failed=0, skipped=len(skipped))
    tty = sys.stderr.isatty()
    start = time.perf_counter()

    def on_result(task, r):
        record = b.finish(task, r, manifest)
        for w in record["warnings"] if r["status"] == "ok" else ():  # why a picture is dark or empty (shade.diagnose)
            click.echo(("\r\033[K" if tty else "") + printable(f"warning: {task.path}: {w}"), err=True)
        counts[r["status"]] += 1
        done = counts["ok"] + counts["failed"]
        if not quiet:
            rate = done / max(time.perf_counter() - start, 1e-9)
            eta = (len(tasks) - done) / rate if rate else 0.0
            line = printable(f"[{done}/{len(tasks)}] {record['status']} {task.path}"
                             + (f": {record['error']}" if r["status"] != "ok" else "")
                             + f"  ({rate:.1f} meshes/s, ETA {eta:.0f} s)")
            click.echo(("\r\033[K" + line) if tty and r["status"] == "ok" else line, err=True, nl=not tty or
                       r["status"] != "ok")

    try:
        with b.open_manifest(outdir) as manifest:
            if tasks and not scheduler:  # the pool's workers share this machine's kernel cache
                compile_note(modes)
            if scheduler:
                b.run_dask(tasks, scheduler, on_result, workers, timeout=task_timeout)
            else:
                b.run(tasks, cores() if workers is None else workers, on_result=on_result, timeout=task_timeout)
    except (KeyboardInterrupt, Terminated):  # the manifest is closed by now, every finished mesh in it
        click.echo(f"\ninterrupted: {counts['ok']} ok, {counts['failed']} failed, {counts['skipped']} skipped; "
                   "the manifest holds every finished mesh, rerun to go on", err=True)
        raise
    if tty and not quiet:
        click.echo("", err=True)
    if sheet is not None:
        click.echo(b.write_sheet(sheet, paths, outdir, modes, template, size))
    click.echo(f"{counts['ok']} ok, {counts['failed']} failed, {counts['skipped']} skipped "
               f"({len(paths)} meshes) in {time.perf_counter() - start:.1f} s; manifest: "
               f"{os.path.join(outdir, b.MANIFEST)}")
    if counts["failed"]:
        raise SystemExit(1)
