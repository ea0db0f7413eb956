"""Batch throughput: meshes per second for a few hundred generated meshes, serial (in one
process), on the local process pool, and on a 2-worker Dask LocalCluster.

    python benchmarks/bench_batch.py [--meshes 200] [--size 160x120]

Each run is a whole `shade batch` command (a fresh process, so worker start-up and kernel
loading count), into an empty folder; the JIT cache is warm. Writes benchmarks/results/bench_batch.md.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def make_meshes(folder: Path, n: int) -> None:
    """n OBJ files: icospheres of 1 to 4 subdivisions and tori of 8 to 40 sections, in turn."""
    import trimesh

    for k in range(n):
        if k % 2:
            m = trimesh.creation.icosphere(subdivisions=1 + (k // 2) % 4)
        else:
            s = 8 + (k * 7) % 33
            m = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3, major_sections=s, minor_sections=s // 2 + 3)
        m.export(folder / f"m{k:04d}.obj")


def run(args, out: Path) -> float:
    shutil.rmtree(out, ignore_errors=True)
    t = time.perf_counter()
    p = subprocess.run([str(Path(sys.executable).parent / "shade"), "batch", *args, "-o", str(out), "-q"],
                       capture_output=True, text=True)
    seconds = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"shade batch {' '.join(args)} failed:\n{p.stdout}{p.stderr}")
    return seconds


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", type=int, default=200)
    ap.add_argument("--size", default="160x120")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="shade-bench-batch-"))
    try:
        src = tmp / "in"
        src.mkdir()
        make_meshes(src, a.meshes)
        common = [str(src), "--size", a.size]
        run(common + ["--workers", "0"], tmp / "warm")  # the JIT cache and the OS file cache
        rows = []
        for name, extra in (("serial (--workers 0)", ["--workers", "0"]), ("local pool, 2 workers", ["--workers", "2"]),
                            ("Dask LocalCluster, 2 workers", ["--scheduler", "local", "--workers", "2"])):
            seconds = min(run(common + extra, tmp / "out") for _ in range(2))
            rows.append((name, seconds, a.meshes / seconds))
            print(f"{name}: {seconds:.2f} s, {a.meshes / seconds:.1f} meshes/s", flush=True)
        lines = [f"# shade batch: {a.meshes} generated meshes at {a.size}, one Phong image each",
                 "", f"Command: `python benchmarks/bench_batch.py --meshes {a.meshes} --size {a.size}`; whole "
                 f"`shade batch` process, best of 2, warm JIT cache, {os.cpu_count()} CPUs.", "",
                 "| how | seconds | meshes/s | vs serial |", "|---|---:|---:|---:|"]
        for name, seconds, rate in rows:
            lines.append(f"| {name} | {seconds:.2f} | {rate:.1f} | {rate / rows[0][2]:.2f} |")
        (HERE / "results").mkdir(exist_ok=True)
        (HERE / "results" / "bench_batch.md").write_text("\n".join(lines) + "\n")
        print(HERE / "results" / "bench_batch.md")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
