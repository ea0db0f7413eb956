"""Benchmark shade.Renderer against shade.render: fresh buffers every frame against buffers reused,
and the 8-bit picture through the one-pass resolve kernel against the numpy path it replaced.

    python benchmarks/bench_renderer.py                  # 1920x1080, 9 runs, about 3 minutes
    python benchmarks/bench_renderer.py --runs 5 --size 800x600 --out results/bench_renderer.md

Scenes: the icosphere of level 6 (81,920 triangles, framed by shade's default camera) and two
triangles covering the whole frame (fill rate), in every mode with 1 and 2 threads. Per scene,
mode and thread count the variants run in turn, round after round (so a load on the machine
falls on all of them alike), after one warm-up call each; each figure is the median of --runs.

    render        shade.render(mesh, ...)                     fresh buffers, every output
    render+8bit   shade.render(...).to_uint8()                what a one-off picture costs
    Renderer      Renderer.render(mesh, ...)                  buffers reused, colour and mask
    Renderer+8bit Renderer.to_uint8(Renderer.render(...))     buffers and 8-bit buffer reused
    stages        Renderer's image.stats["ms"]: vertex / setup / draw / resolve (medians)
    page faults   minor page faults per frame (getrusage), medians: what reused buffers save

and the 8-bit step alone on a rendered 1920x1080 frame: the kernel (Image.to_uint8) against the
numpy path (framebuffer.reference_uint8: Image.encoded, then the quantize kernel), linear and sRGB.
Never part of the tests.
"""
from __future__ import annotations

import argparse
import resource
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MODES = ("flat", "gouraud", "phong")


def scenes():
    import trimesh

    import shade

    yield "icosphere-6", shade.load_mesh(trimesh.creation.icosphere(subdivisions=6)), None
    quad = trimesh.Trimesh([[-10, -10, 0], [10, -10, 0], [10, 10, 0], [-10, 10, 0]], [[0, 1, 2], [0, 2, 3]],
                           process=False)
    yield "quad (2 triangles)", shade.load_mesh(quad), shade.Camera(eye=(0.0, 0.0, 1.0), target=(0.0, 0.0, 0.0))


def rounds(variants: dict, runs: int) -> tuple[dict, dict]:
    """({name: median ms}, {name: median minor page faults}) of the variants (name: function),
    called in turn round after round."""
    for fn in variants.values():
        fn()  # warm: JIT cache loaded, buffers touched once
    times = {name: [] for name in variants}
    faults = {name: [] for name in variants}
    for _ in range(runs):
        for name, fn in variants.items():
            f = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            t = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t)
            faults[name].append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f)
    return ({name: 1e3 * statistics.median(t) for name, t in times.items()},
            {name: statistics.median(f) for name, f in faults.items()})


def main(argv=None) -> int:
    import shade
    from shade.framebuffer import reference_uint8

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", default="1920x1080", help="W x H [default: 1920x1080]")
    ap.add_argument("--runs", type=int, default=9, help="rounds; each figure is their median [default: 9]")
    ap.add_argument("--threads", default="1,2", help="thread counts [default: 1,2]")
    ap.add_argument("--out", help="also write the table (markdown) to this file")
    args = ap.parse_args(argv)
    size = tuple(int(s) for s in args.size.lower().split("x"))
    threads = [int(t) for t in args.threads.split(",")]

    lines = [f"shade.render against shade.Renderer at {size[0]}x{size[1]}, median of {args.runs} rounds (ms)", "",
             "| scene | mode | threads | render | render+8bit | Renderer | Renderer+8bit | saved | "
             "stages: vertex / setup / draw / resolve | page faults: render+8bit / Renderer+8bit |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|---|"]
    print("\n".join(lines), flush=True)
    for name, mesh, camera in scenes():
        for mode in MODES:
            for n in threads:
                r = shade.Renderer(size, threads=n)
                kw = dict(mode=mode, size=size, threads=n, camera=camera)
                stages = []

                def renderer8():
                    image = r.render(mesh, **kw)
                    r.to_uint8(image)
                    stages.append(image.stats["ms"])

                ms, faults = rounds({"render": lambda: shade.render(mesh, **kw),
                             "render+8bit": lambda: shade.render(mesh, **kw).to_uint8(threads=n),
                             "Renderer": lambda: r.render(mesh, **kw),
                             "Renderer+8bit": renderer8}, args.runs)
                st = " / ".join(f"{statistics.median(s[k] for s in stages[1:]):.1f}"
                                for k in ("vertex", "setup", "draw", "resolve"))
                row = (f"| {name} | {mode} | {n} | {ms['render']:.1f} | {ms['render+8bit']:.1f} | {ms['Renderer']:.1f} | "
                       f"{ms['Renderer+8bit']:.1f} | {ms['render+8bit'] - ms['Renderer+8bit']:.1f} | {st} | "
                       f"{faults['render+8bit']:.0f} / {faults['Renderer+8bit']:.0f} |")
                lines.append(row)
                print(row, flush=True)

    name, mesh, camera = next(scenes())
    image = shade.render(mesh, mode="phong", size=size)
    out = [f"", f"The 8-bit step alone on the {name} Phong frame at {size[0]}x{size[1]} (ms)", "",
           "| picture | threads | before (numpy path) | kernel | kernel into a kept buffer |", "|---|---:|---:|---:|---:|"]
    for gamma, transparent in (("linear", False), ("srgb", False), ("srgb", True)):
        for n in threads:
            buf = np.empty(image.color.shape[:2] + (4 if transparent else 3,), np.uint8)
            ms, _ = rounds({"numpy": lambda: reference_uint8(image, gamma, transparent),
                         "kernel": lambda: image.to_uint8(n, gamma, transparent),
                         "kept": lambda: image.to_uint8(n, gamma, transparent, out=buf)}, args.runs)
            out.append(f"| {gamma}{' RGBA' if transparent else ''} | {n} | {ms['numpy']:.1f} | {ms['kernel']:.1f} | "
                       f"{ms['kept']:.1f} |")
    print("\n".join(out), flush=True)
    lines += out
    if args.out:
        Path(args.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
