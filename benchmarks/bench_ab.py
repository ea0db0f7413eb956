"""Before and after: shade.render() of this checkout against another commit's, in alternating rounds.

    python benchmarks/bench_ab.py                # against main's parent commit (HEAD~1)
    python benchmarks/bench_ab.py --base b718988 --rounds 5 --runs 9

The base commit is checked out into a temporary git worktree and imported from there (PYTHONPATH),
so both versions run with this venv's numba, numpy and trimesh. Each round runs the base, then this
checkout, each in a fresh process that renders every scene and mode --runs times after two
untimed calls (the first compiles or loads the kernels), and keeps the median; the table shows the
median over the rounds and new/base per round. Alternating rounds let a shared, noisy machine load
both sides alike; a ratio is only worth reading against its per-round spread. Never part of the tests.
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

REPO = Path(__file__).resolve().parent.parent
BUNNY = REPO.parent / "shared" / "meshes" / "stanford-bunny.obj"


def scenes():
    """(name, mesh, size): icospheres of 5k and 330k triangles, the bunny when ../shared has it, the
    textured checker cube and a vertex-coloured 82k-triangle icosphere (every attribute layout)."""
    import numpy as np
    import trimesh

    import shade

    coloured = trimesh.creation.icosphere(6)
    rng = np.random.default_rng(1)
    coloured.visual = trimesh.visual.ColorVisuals(
        coloured, vertex_colors=(rng.uniform(0, 1, (len(coloured.vertices), 4)) * 255).astype(np.uint8))
    out = [("icosphere-4", shade.load_mesh("sphere:4"), (1024, 1024)),
           ("icosphere-7", shade.load_mesh(trimesh.creation.icosphere(7)), (1920, 1080))]
    if BUNNY.is_file():
        out.append(("stanford-bunny", shade.load_mesh(str(BUNNY)), (1024, 1024)))
    out += [("checker cube (textured)", shade.load_mesh(str(REPO / "meshes" / "checker_cube.obj")), (1024, 1024)),
            ("icosphere-6 (vertex colours)", shade.load_mesh(coloured), (1024, 1024))]
    return out


def child(runs: int, threads: int) -> None:
    """One round of one version: {scene/mode: median ms} as JSON on stdout."""
    import shade

    res = {}
    for name, mesh, size in scenes():
        for mode in ("flat", "gouraud", "phong"):
            def frame():
                shade.render(mesh, mode=mode, size=size, threads=threads)
            frame()
            frame()
            times = []
            for _ in range(runs):
                t = time.perf_counter()
                frame()
                times.append(time.perf_counter() - t)
            res[f"{name} {size[0]}x{size[1]} {mode}"] = statistics.median(times) * 1000
    print(json.dumps(res))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="HEAD~1", help="the commit to compare against (default HEAD~1)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds (default 3)")
    ap.add_argument("--runs", type=int, default=7, help="frames per median (default 7)")
    ap.add_argument("--threads", type=int, default=2, help="render threads (default 2)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.runs, args.threads)
        return
    base = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", args.base], capture_output=True,
                          text=True, check=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="shade-ab-") as tmp:
        tree = os.path.join(tmp, "base")
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", tree, base], check=True)
        try:
            rounds = {"base": [], "new": []}
            for r in range(args.rounds):
                for side, path in (("base", tree), ("new", str(REPO))):
                    env = dict(os.environ, PYTHONPATH=path)
                    p = subprocess.run([sys.executable, __file__, "--child", "--runs", str(args.runs), "--threads",
                                        str(args.threads)], capture_output=True, text=True, env=env, cwd=tmp,
                                       check=True)
                    rounds[side].append(json.loads(p.stdout.splitlines()[-1]))
                print(f"round {r + 1} of {args.rounds} done", file=sys.stderr)
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", tree], check=False)
    print(f"shade.render() in ms, {args.threads} threads, median of {args.runs} frames per round, median of "
          f"{args.rounds} alternating rounds; base = {base}, new = this checkout\n")
    print("| scene | base | new | new/base | per round |\n|---|---:|---:|---:|---|")
    ratios = []
    for key in rounds["base"][0]:
        b = [r[key] for r in rounds["base"]]
        n = [r[key] for r in rounds["new"]]
        ratios.append(statistics.median(n) / statistics.median(b))
        spread = " ".join(f"{y / x:.2f}" for x, y in zip(b, n))
        print(f"| {key} | {statistics.median(b):.1f} | {statistics.median(n):.1f} | {ratios[-1]:.3f} | {spread} |")
    print(f"\ngeometric mean of new/base: {statistics.geometric_mean(ratios):.3f}")


if __name__ == "__main__":
    main()
