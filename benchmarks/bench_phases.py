"""Where a frame's time goes, on one thread: the measured reasons behind bench_modes' figures.

    python benchmarks/bench_phases.py            # about two minutes
    python benchmarks/bench_phases.py --runs 15

Each row is the median of --runs warm frames of a shade.Renderer (buffers reused, no outputs but
colour and coverage), one thread, default camera, light and material, split by the frame's own
stage timings (stats["ms"]: vertex, setup, binning, draw, lighting). From them:

- the store floor: numpy writing a float32 RGB frame and its coverage mask (what any frame must
  write, the least a draw can cost) and a frame-sized copy, in GB/s;
- the empty frame: nothing in view, so the draw kernel only clears its bands and copies them to the
  frame: ns per pixel;
- the fill: two triangles covering 1920x1080 (one point light, local viewer): ns per covered
  pixel above the empty frame, and Phong's deferred lighting apart;
- fine meshes (icospheres of 82k and 1.3M triangles, the bunny when ../shared has it): ns per
  drawn face of the draw kernel above the empty frame and the fragments at the fill's cost; that
  is what scan-converting a small triangle costs (edge set-up, the rows' active edges and columns,
  the spans' set-up), the figure a small-triangle path would have to cut.

Writes benchmarks/results/bench_phases.{json,md}. Never part of the tests.
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import trimesh

import shade

HERE = Path(__file__).resolve().parent
OUT = HERE / "results"
BUNNY = HERE.parent.parent / "shared" / "meshes" / "stanford-bunny.obj"
MODES = ("flat", "gouraud", "phong")


def median_frame(renderer, mesh, runs: int, **kw) -> dict:
    """Median wall ms of renderer.render(mesh, **kw) and the median of each stage it reports."""
    image = renderer.render(mesh, **kw)  # warm: kernels loaded, buffers touched
    walls, stages = [], []
    for _ in range(runs):
        t = time.perf_counter()
        image = renderer.render(mesh, **kw)
        walls.append(1e3 * (time.perf_counter() - t))
        stages.append(image.stats["ms"])
    ms = {k: statistics.median(s.get(k, 0.0) for s in stages) for k in stages[0]}
    return dict(frame=statistics.median(walls), ms=ms, pixels=image.stats["pixels"],
                fragments=image.stats["fragments"], drawn=image.stats["drawn"])


def store_floor(runs: int) -> dict:
    """numpy's fill of a 1080p float32 RGB frame plus a bool mask, and a copy of the RGB frame."""
    color, mask = np.empty((1080, 1920, 3), np.float32), np.empty((1080, 1920), np.bool_)
    src = np.ones_like(color)
    fills, copies = [], []
    for _ in range(runs + 1):
        t = time.perf_counter()
        color.fill(0.5)
        mask.fill(True)
        fills.append(time.perf_counter() - t)
        t = time.perf_counter()
        np.copyto(color, src)
        copies.append(time.perf_counter() - t)
    nbytes = color.nbytes + mask.nbytes
    f, c = statistics.median(fills[1:]), statistics.median(copies[1:])
    return dict(fill_ms=1e3 * f, fill_GBps=nbytes / f / 1e9, copy_ms=1e3 * c, copy_GBps=2 * color.nbytes / c / 1e9)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=9, help="frames per median (default 9)")
    args = ap.parse_args()
    runs = args.runs
    a, b = 1.02 * 16 / 9, 1.02
    quad = shade.load_mesh(trimesh.Trimesh([[-a, -b, 0], [a, -b, 0], [a, b, 0], [-a, b, 0]], [[0, 1, 2], [0, 2, 3]],
                                           process=False))
    cam = shade.Camera(eye=(0, 0, 1 / np.tan(np.radians(17.5))), target=(0, 0, 0), fov=35)
    away = shade.Camera(eye=(0, 0, -5), target=(0, 0, -10))  # the quad behind the eye: nothing in view
    light = [shade.PointLight(position=(0.4, 0.3, 1.5))]
    fine = [("icosphere-6", shade.load_mesh(trimesh.creation.icosphere(6)), (1024, 1024)),
            ("icosphere-7", shade.load_mesh(trimesh.creation.icosphere(7)), (1920, 1080))]
    if BUNNY.is_file():
        fine.insert(1, ("stanford-bunny", shade.load_mesh(str(BUNNY)), (1024, 1024)))
    res = dict(machine=dict(platform=platform.platform(), python=platform.python_version()), runs=runs, threads=1,
               store=store_floor(runs), modes={})
    renderers = {}

    def renderer(size):
        if size not in renderers:
            renderers[size] = shade.Renderer(size, threads=1)
        return renderers[size]

    for mode in MODES:
        m = res["modes"][mode] = {}
        kw = dict(mode=mode, lights=light, viewer="local")
        empty = {size: median_frame(renderer(size), quad, runs, camera=away, **kw) for size in ((1920, 1080), (1024, 1024))}
        m["empty_1080p"] = empty[(1920, 1080)]
        fill = m["fill_1080p"] = median_frame(renderer((1920, 1080)), quad, runs, camera=cam, **kw)
        e = empty[(1920, 1080)]["ms"]["draw"]
        lit = fill["ms"].get("lighting", 0.0)
        m["empty_ns_per_px"] = 1e6 * e / (1920 * 1080)
        m["fill_ns_per_px"] = 1e6 * (fill["ms"]["draw"] - lit - e) / fill["pixels"]
        m["lighting_ns_per_px"] = 1e6 * lit / fill["pixels"]
        m["fine"] = []
        for name, mesh, size in fine:
            r = median_frame(renderer(size), mesh, runs, mode=mode)
            base = empty[size]["ms"]["draw"] + 1e-6 * r["fragments"] * m["fill_ns_per_px"] \
                + r["ms"].get("lighting", 0.0)
            r.update(name=name, size=f"{size[0]}x{size[1]}", ns_per_face=1e6 * (r["ms"]["draw"] - base) / r["drawn"])
            m["fine"].append(r)
        print(mode, "done", flush=True)
    OUT.mkdir(exist_ok=True)
    (OUT / "bench_phases.json").write_text(json.dumps(res, indent=2))
    md = markdown(res)
    (OUT / "bench_phases.md").write_text(md)
    print(md)


def markdown(r: dict) -> str:
    s = r["store"]
    lines = [f"`python benchmarks/bench_phases.py`: one thread, median of {r['runs']} frames of a shade.Renderer "
             f"(ms; colour and coverage only)", "",
             f"Store floor (numpy, one thread): a 1080p float32 RGB frame and its mask written in {s['fill_ms']:.1f} ms "
             f"({s['fill_GBps']:.1f} GB/s); a frame-sized copy {s['copy_ms']:.1f} ms ({s['copy_GBps']:.1f} GB/s read "
             "and written).", "",
             "| mode | empty 1080p frame: draw ms | ns/px | fill 1080p: draw ms | of it lighting | ns per covered px "
             "(above empty) | lighting ns/px |", "|---|---:|---:|---:|---:|---:|---:|"]
    for mode, m in r["modes"].items():
        f = m["fill_1080p"]["ms"]
        lines.append(f"| {mode} | {m['empty_1080p']['ms']['draw']:.2f} | {m['empty_ns_per_px']:.2f} | {f['draw']:.2f} | "
                     f"{f.get('lighting', 0.0):.2f} | {m['fill_ns_per_px']:.2f} | {m['lighting_ns_per_px']:.2f} |")
    lines += ["", "Fine meshes: the draw kernel's ns per drawn face above the empty frame, the fragments at the "
                  "fill's ns/px and the lighting (scan-converting small triangles: edge set-up, active edges and "
                  "columns per row, span set-up):", "",
              "| mesh | size | mode | frame | vertex | setup | draw | drawn faces | fragments | px/face | ns/face |",
              "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for mode, m in r["modes"].items():
        for x in m["fine"]:
            ms = x["ms"]
            lines.append(f"| {x['name']} | {x['size']} | {mode} | {x['frame']:.1f} | {ms.get('vertex', 0):.1f} | "
                         f"{ms.get('setup', 0):.1f} | {ms['draw']:.1f} | {x['drawn']} | {x['fragments']} | "
                         f"{x['fragments'] / max(x['drawn'], 1):.1f} | {x['ns_per_face']:.0f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
