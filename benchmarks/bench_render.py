"""Time shade: JIT compile, warm frames per mode, and whole-process runs. Never part of the tests.

    python benchmarks/bench_render.py [--mesh PATH] [--size 1024x1024] [--runs 7]

Uses ../shared/meshes/stanford-bunny.obj when present, else meshes/knot.obj. Prints a Markdown
table and writes benchmarks/results.json. Medians over --runs; the machine is shared and noisy,
so `python -c "import numba"` is timed in the same run as the baseline for process start-up.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BUNNY = REPO.parent / "shared" / "meshes" / "stanford-bunny.obj"
MODES = ("flat", "gouraud", "phong")


def timed_process(cmd, env=None, runs=1):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default=str(BUNNY if BUNNY.exists() else REPO / "meshes" / "knot.obj"))
    ap.add_argument("--size", default="1024x1024")
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    W, H = (int(v) for v in args.size.split("x"))
    shade_exe = str(Path(sys.executable).parent / "shade")
    out = tempfile.mkdtemp()
    res = {"mesh": os.path.basename(args.mesh), "size": [W, H], "runs": args.runs}

    # 1. Compile: a fresh process with an empty JIT cache renders every mode once.
    code = ("import sys, time, shade; m = shade.load_mesh(sys.argv[1]); "
            "[(lambda t: (shade.render(m, mode=k, size=(64, 64)), print(k, time.perf_counter() - t)))"
            "(time.perf_counter()) for k in ('flat', 'gouraud', 'phong')]")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        p = subprocess.run([sys.executable, "-c", code, args.mesh], check=True, capture_output=True,
                           text=True, env=env)
    res["compile_s"] = {line.split()[0]: float(line.split()[1]) for line in p.stdout.splitlines()}

    # 2. Whole process, JIT cache warm, against `import numba` alone.
    cmd = [shade_exe, "render", args.mesh, "--size", f"{W}x{H}", "-o", os.path.join(out, "x.png")]
    subprocess.run(cmd, check=True, capture_output=True)  # make sure the cache is filled
    res["process_s"] = timed_process(cmd, runs=args.runs)
    res["import_numba_s"] = timed_process([sys.executable, "-c", "import numba"], runs=args.runs)

    # 3. Warm frames in this process, mesh loaded once.
    import shade

    t = time.perf_counter()
    mesh = shade.load_mesh(args.mesh)
    res["load_s"] = time.perf_counter() - t
    res["faces"] = int(len(mesh.faces))
    res["frame_ms"] = {}
    for mode in MODES:
        for threads in (1, 2):
            shade.render(mesh, mode=mode, size=(W, H), threads=threads)
            times = []
            for _ in range(args.runs):
                t = time.perf_counter()
                img = shade.render(mesh, mode=mode, size=(W, H), threads=threads)
                times.append(time.perf_counter() - t)
            res["frame_ms"][f"{mode}/{threads}"] = 1000 * statistics.median(times)
    res["pixels_covered"] = img.stats["pixels"]

    (Path(__file__).parent / "results.json").write_text(json.dumps(res, indent=2))
    print(f"{res['mesh']}: {res['faces']} faces, {W}x{H}, {res['pixels_covered']} pixels covered; "
          f"medians of {args.runs}\n")
    print("| mode | warm frame, 1 thread (ms) | warm frame, 2 threads (ms) | compile, empty cache (s) |")
    print("|---|---:|---:|---:|")
    for mode in MODES:
        print(f"| {mode} | {res['frame_ms'][mode + '/1']:.1f} | {res['frame_ms'][mode + '/2']:.1f} "
              f"| {res['compile_s'][mode]:.1f} |")
    print(f"\nwhole `shade render` process, JIT cache warm: {res['process_s']:.2f} s "
          f"(`python -c 'import numba'`: {res['import_numba_s']:.2f} s); mesh load {res['load_s']:.2f} s")


if __name__ == "__main__":
    main()
