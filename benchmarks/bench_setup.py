"""Where a frame's time goes before and around the draw: per-stage times of shade.render().

    python benchmarks/bench_setup.py                      # icosphere level 8 (1.3 M triangles), 1920x1080
    python benchmarks/bench_setup.py --level 7 --runs 9 --threads 1,2
    PYTHONPATH=/path/to/other/checkout python benchmarks/bench_setup.py   # the same table for another version

Each stage function that render() calls (vertex.clip_coordinates, vertex.vertex_stage, clip.setup,
raster.bin_faces, raster.draw) is wrapped with a timer; a row is the median over --runs renders
after two untimed ones (the first compiles or loads the kernels). "draw" excludes bin_faces,
"rest" is render() minus the stages (camera, buffers, stats, ...). ns/tri/core = (clip coordinates
+ vertex stage + set-up + binning) x threads / triangles (--clock cpu: the CPU time of all threads
/ triangles). Never part of the tests.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict

STAGES = ("clip_coordinates", "vertex_stage", "setup", "bin_faces", "draw")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", type=int, default=8)
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--modes", default="flat,gouraud,phong")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="wall: perf_counter; cpu: process_time, the CPU time of all threads (less sensitive to "
                         "other processes on a shared machine; with threads > 1 it is the sum over the cores)")
    args = ap.parse_args()
    import trimesh

    import shade
    import shade.clip
    import shade.raster
    import shade.render
    import shade.vertex

    times = defaultdict(float)
    clock = time.perf_counter if args.clock == "wall" else time.process_time

    def timed(name, fn):
        def wrapper(*a, **k):
            t = clock()
            try:
                return fn(*a, **k)
            finally:
                times[name] += clock() - t
        return wrapper

    render_module = sys.modules["shade.render"]  # shade.render is also the function
    targets = [(render_module, "clip_coordinates"), (render_module, "vertex_stage"), (shade.clip, "setup"),
               (shade.raster, "bin_faces"), (shade.raster, "draw")]
    for module, name in targets:
        if hasattr(module, name):
            setattr(module, name, timed(name, getattr(module, name)))
    mesh = shade.load_mesh(trimesh.creation.icosphere(subdivisions=args.level))
    nf = len(mesh.faces)
    size = tuple(int(v) for v in args.size.split("x"))
    print(f"{shade.__file__}: icosphere {args.level}, {nf} triangles, {args.size}, medians of {args.runs} (ms, {args.clock} clock)")
    print(f"{'mode':8} {'thr':>3} " + " ".join(f"{s[:12]:>12}" for s in STAGES) + f" {'rest':>7} {'total':>7}"
          f" {'ns/tri/core':>11}")
    for mode in args.modes.split(","):
        for threads in (int(t) for t in args.threads.split(",")):
            rows = []
            for run in range(args.runs + 2):
                times.clear()
                t = clock()
                shade.render(mesh, mode=mode, size=size, threads=threads)
                total = clock() - t
                if run >= 2:
                    row = {s: times.get(s, 0.0) for s in STAGES}
                    row["draw"] -= row["bin_faces"]
                    row["rest"] = total - sum(row.values())
                    row["total"] = total
                    rows.append(row)
            med = {k: statistics.median(r[k] for r in rows) * 1e3 for k in rows[0]}
            front = sum(med[s] for s in ("clip_coordinates", "vertex_stage", "setup", "bin_faces"))
            per_core = front * 1e6 * (threads if args.clock == "wall" else 1) / nf
            print(f"{mode:8} {threads:>3} " + " ".join(f"{med[s]:12.2f}" for s in STAGES)
                  + f" {med['rest']:7.2f} {med['total']:7.2f} {per_core:11.1f}")


if __name__ == "__main__":
    main()
