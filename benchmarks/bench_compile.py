"""Compile time, as a newcomer meets it: each command a whole process from an empty kernel cache
(a fresh NUMBA_CACHE_DIR and XDG_CACHE_HOME), one after another in the same cache, so a row's
figure is what that command adds to the ones before it. Per kernel: the seconds Numba spent
compiling it alone (its own `numba:compile` event minus those of the helpers it compiled inside
it), and over all kernels where the time went: type inference, lowering to LLVM IR, and LLVM's
optimisation and code generation (numba's passes, by name: native_lowering includes LLVM).
'compiling' counts the command's own process: what a child it starts compiles meanwhile on the
other core (kernels.compile_in_child) shows only in the whole process's time.

    python benchmarks/bench_compile.py            # the commands below, a first render of each mode
                                                  # in a cache of its own, then `shade warmup`
    python benchmarks/bench_compile.py --no-warmup

Prints the tables and writes benchmarks/results/bench_compile.{md,json}
(--tag NAME: bench_compile_NAME.*, e.g. before/after). Never part of the tests.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
OUT = HERE / "results"
MESHES = REPO / "meshes"

COMMANDS = [
    ("render knot phong", ["render", str(MESHES / "knot.obj"), "--mode", "phong", "--size", "320x240"]),
    ("render checker_cube phong (textured)", ["render", str(MESHES / "checker_cube.obj"), "--mode", "phong",
                                              "--size", "320x240"]),
    ("render checker_cube flat", ["render", str(MESHES / "checker_cube.obj"), "--mode", "flat", "--size", "320x240"]),
    ("render knot gouraud", ["render", str(MESHES / "knot.obj"), "--mode", "gouraud", "--size", "320x240"]),
    ("render knot flat", ["render", str(MESHES / "knot.obj"), "--mode", "flat", "--size", "320x240"]),
    ("render knot phong (warm)", ["render", str(MESHES / "knot.obj"), "--mode", "phong", "--size", "320x240"]),
]

# the child: record numba's compile events, run the command, write the record
CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from numba.core import event
stack, own, passes = [], {}, {}
class Listen(event.Listener):
    def on_start(self, ev):
        stack.append([ev, time.perf_counter(), 0.0])
    def on_end(self, ev):
        e, t, inner = stack.pop()
        dt = time.perf_counter() - t
        if ev.kind == "numba:compile":  # its time is not its callers' own: up to the compile around it
            for outer in reversed(stack):
                outer[2] += dt
                if outer[0].kind == "numba:compile":
                    break
        if ev.kind == "numba:compile":
            d = ev.data["dispatcher"]
            name = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
            own[name] = own.get(name, 0.0) + dt - inner
        else:  # a pass: its own time, without the compilations nested in it
            name = ev.data["name"].split(" [")[0]
            passes[name] = passes.get(name, 0.0) + dt - inner
listen = Listen()
event.register("numba:compile", listen)
event.register("numba:run_pass", listen)
from shade_cli.main import cli
try:
    code = cli.main(sys.argv[2:], prog_name="shade")
except SystemExit as exc:
    code = exc.code
json.dump({"code": code, "kernels": own, "passes": passes, "seconds": time.perf_counter() - t0},
          open(sys.argv[1], "w"))
"""

def run(args, env, cwd):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        record = f.name
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", CHILD, record, *args], env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if out.returncode != 0:
        raise SystemExit(f"{args}: exit {out.returncode}\n{out.stderr}")
    data = json.load(open(record))
    os.unlink(record)
    data["wall"] = wall
    return data


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-warmup", action="store_true")
    parser.add_argument("--tag", default="")
    opts = parser.parse_args()
    rows, kernels, passes = [], defaultdict(float), defaultdict(float)
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(tmp, "numba"), XDG_CACHE_HOME=os.path.join(tmp, "xdg"))
        for name, args in COMMANDS:
            data = run(args + ["-o", os.path.join(tmp, "out.png")], env, tmp)
            rows.append((name, data["wall"], sum(data["kernels"].values()), data["kernels"]))
            for k, v in data["kernels"].items():
                kernels[k] += v
            for k, v in data["passes"].items():
                passes[k] += v
            print(f"{name}: {data['wall']:.2f} s whole process, {sum(data['kernels'].values()):.2f} s compiling",
                  file=sys.stderr)
        for mode in ("flat", "gouraud", "phong"):  # a newcomer's first render of each mode, a cache of its own
            env1 = dict(env, NUMBA_CACHE_DIR=os.path.join(tmp, f"numba-{mode}"), XDG_CACHE_HOME=os.path.join(tmp, f"xdg-{mode}"))
            data = run(["render", str(MESHES / "knot.obj"), "--mode", mode, "--size", "320x240", "-o",
                        os.path.join(tmp, "out.png")], env1, tmp)
            rows.append((f"first render ever: knot {mode} (empty cache of its own)", data["wall"],
                         sum(data["kernels"].values()), data["kernels"]))
            print(f"first {mode}: {data['wall']:.2f} s", file=sys.stderr)
        if not opts.no_warmup:
            # shade warmup in a cache of its own, empty
            env = dict(env, NUMBA_CACHE_DIR=os.path.join(tmp, "numba2"), XDG_CACHE_HOME=os.path.join(tmp, "xdg2"))
            data = run(["warmup"], env, tmp)
            rows.append(("warmup (empty cache of its own)", data["wall"], sum(data["kernels"].values()),
                         data["kernels"]))
            print(f"warmup: {data['wall']:.2f} s", file=sys.stderr)
            after = run(COMMANDS[0][1] + ["-o", os.path.join(tmp, "out.png")], env, tmp)
            rows.append(("render knot phong after warmup", after["wall"], sum(after["kernels"].values()),
                         after["kernels"]))
    lines = ["| command (empty cache, in order) | whole process s | compiling s (this process) | kernels compiled |",
             "|---|---:|---:|---:|"]
    for name, wall, comp, ks in rows:
        lines.append(f"| {name} | {wall:.2f} | {comp:.2f} | {len(ks)} |")
    lines += ["", "| kernel (own compile time, the commands above, not warmup) | s |", "|---|---:|"]
    for k, v in sorted(kernels.items(), key=lambda kv: -kv[1]):
        if v >= 0.05:
            lines.append(f"| {k} | {v:.2f} |")
    small = [v for v in kernels.values() if v < 0.05]
    lines.append(f"| {len(small)} others | {sum(small):.2f} |")
    total = sum(passes.values())
    lines += ["", "| numba pass (own time, the commands above) | s | share |", "|---|---:|---:|"]
    for k, v in sorted(passes.items(), key=lambda kv: -kv[1])[:8]:
        lines.append(f"| {k} | {v:.2f} | {v / total:.0%} |")
    text = "\n".join(lines)
    print(text)
    OUT.mkdir(exist_ok=True)
    stem = "bench_compile" + (f"_{opts.tag}" if opts.tag else "")
    (OUT / f"{stem}.md").write_text(f"# {stem}\n\n`python benchmarks/bench_compile.py`\n\n{text}\n")
    (OUT / f"{stem}.json").write_text(json.dumps({"rows": [r[:3] + (r[3],) for r in rows], "passes": passes},
                                                 indent=1))


if __name__ == "__main__":
    main()
