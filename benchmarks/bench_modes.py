"""Benchmark shade: warm frames per mode, compile time, whole-process time, memory, and Mesa
llvmpipe on the same scenes when moderngl can open an EGL context.

    python benchmarks/bench_modes.py            # the full matrix, several minutes
    python benchmarks/bench_modes.py --quick    # two small meshes, one size, under a minute

Scenes: icospheres of 5k / 82k / 330k / 1.3M triangles and ../shared/meshes/stanford-bunny.obj
(when present), framed by shade's default camera, default light and material, at 1024x1024
and 1920x1080; every mode with 1 and 2 threads. Each figure is the median of --runs calls of
shade.render() on a loaded mesh (loading is not timed). llvmpipe draws the Phong frame of the
same scene (benchmarks/gl_reference.py), in the same run, so the ratio shade/llvmpipe is
measured under the same load. Writes benchmarks/results/bench_modes.{json,md} and, with
matplotlib, bench_modes.png (time against triangle count per mode). Never part of the tests.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
BUNNY = REPO.parent / "shared" / "meshes" / "stanford-bunny.obj"
OUT = HERE / "results"
MODES = ("flat", "gouraud", "phong")


def median_ms(fn, runs: int) -> float:
    fn()  # warm: JIT cache loaded, buffers touched once
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1000 * statistics.median(times)


def scenes(quick: bool):
    import trimesh

    import shade

    levels = (4, 6) if quick else (4, 6, 7, 8)
    for level in levels:
        yield f"icosphere-{level}", shade.load_mesh(trimesh.creation.icosphere(subdivisions=level))
    if BUNNY.exists() and not quick:
        yield "stanford-bunny", shade.load_mesh(BUNNY)


def gl_frame_ms(gl, mesh, size, runs):
    """llvmpipe's Phong frame of the scene shade draws with its defaults (same camera, light, material)."""
    import shade
    from shade.camera import Camera, resolve
    from shade.lighting import default_lights

    view = resolve(Camera(), mesh.bounds, *size)
    light = default_lights(view)[0]
    L = -np.asarray(light.direction) / np.linalg.norm(light.direction)
    m = shade.lighting.DEFAULT_MATERIAL
    renderer = gl.GLRenderer(*size)
    try:
        return renderer.frame_ms(mesh.vertices, mesh.faces, mesh.vertex_normals, view.clip_from_world,
                                 view.eye, L, m.ka, m.kd, m.ks, m.ns, (0.2, 0.2, 0.2), runs=runs)
    finally:
        renderer.release()


def subprocess_s(code: str, env=None) -> str:
    p = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env)
    return p.stdout.strip()


def process_times(runs: int) -> dict:
    """Whole `shade render` processes with a warm JIT cache, next to `python -c 'import numba'`."""
    mesh = str(BUNNY if BUNNY.exists() else REPO / "meshes" / "knot.obj")
    exe = str(Path(sys.executable).parent / "shade")
    out = os.path.join(tempfile.mkdtemp(), "x.png")

    def run(cmd):
        subprocess.run(cmd, check=True, capture_output=True)

    cmd = [exe, "render", mesh, "--size", "1024x1024", "-o", out]
    run(cmd)
    res = {"mesh": os.path.basename(mesh)}
    res["shade_render_s"] = median_ms(lambda: run(cmd), runs) / 1000
    res["import_numba_s"] = median_ms(lambda: run([sys.executable, "-c", "import numba"]), runs) / 1000
    res["shade_help_s"] = median_ms(lambda: run([exe, "--help"]), runs) / 1000
    for name, code in (("pyrender", "import pyrender"), ("pyvista", "import pyvista")):
        try:
            subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
            res[name] = "installed, not timed"
        except subprocess.CalledProcessError:
            res[name] = "not installed: skipped"
    return res


def compile_times() -> dict:
    """First run ever: a fresh process with an empty Numba cache runs `shade.warmup()`."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        t = time.perf_counter()
        out = subprocess_s("import json, shade; t = shade.warmup(); t.pop('cache'); print(json.dumps(t))", env)
        total = time.perf_counter() - t
    times = json.loads(out)
    times["process_total"] = total
    # what a new user waits for: the first `shade render` (Phong, the default), whole process
    exe = str(Path(sys.executable).parent / "shade")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        t = time.perf_counter()
        subprocess.run([exe, "render", str(REPO / "meshes" / "knot.obj"), "-o", os.path.join(cache, "x.png")],
                       check=True, capture_output=True, env=env)
        times["first_render_process"] = time.perf_counter() - t
    return times


def peak_memory(level: int, size) -> dict:
    """Peak resident memory of a Phong render of an icosphere at `size`: freed heap is returned
    to the system and the high-water mark reset (/proc/self/clear_refs) after loading, then the
    mark is read after rendering."""
    from shade.options import BYTES_PER_PIXEL  # the output buffers a pixel costs, as render() counts them

    code = f"""
import re, trimesh, shade
def status(key):
    return int(re.search(key + r":\\s+(\\d+) kB", open("/proc/self/status").read()).group(1)) / 1024
m = shade.load_mesh(trimesh.creation.icosphere(subdivisions={level}))
shade.render(m, size=(64, 64), mode="phong")  # kernels loaded, threads started
import ctypes, gc
gc.collect()
ctypes.CDLL("libc.so.6").malloc_trim(0)  # give freed heap back, so the baseline is what is live
base = status("VmRSS")
open("/proc/self/clear_refs", "w").write("5")
shade.render(m, size={tuple(size)}, mode="phong")
mesh = sum(a.nbytes for a in (m.vertices, m.faces, m.vertex_normals, m.face_normals, m.normals_and_positions))
print(base, status("VmHWM"), mesh / 2 ** 20)
"""
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    base, peak, mesh = (float(v) for v in out.split())
    return {"faces": 20 * 4 ** level, "size": list(size), "rss_before_render_MiB": base, "rss_peak_MiB": peak,
            "render_extra_MiB": peak - base, "mesh_arrays_MiB": mesh,
            "framebuffer_MiB": size[0] * size[1] * BYTES_PER_PIXEL / 2 ** 20}


def big_triangles_rate(runs: int) -> dict:
    """A few big triangles filling 1080p (a 4x4 grid quad facing the camera), Phong, one light."""
    import trimesh

    import shade

    g = np.linspace(-1, 1, 5)
    X, Y = np.meshgrid(g, g)
    V = np.stack([X.ravel() * 16 / 9, Y.ravel(), np.zeros(X.size)], 1)
    F = [[i * 5 + j, i * 5 + j + 1, (i + 1) * 5 + j + 1] for i in range(4) for j in range(4)]
    F += [[i * 5 + j, (i + 1) * 5 + j + 1, (i + 1) * 5 + j] for i in range(4) for j in range(4)]
    quad = shade.load_mesh(trimesh.Trimesh(V, F, process=False))
    cam = shade.Camera(eye=(0, 0, 1 / np.tan(np.radians(17.5))), target=(0, 0, 0), fov=35)
    res = {}
    for threads in (1, 2):
        img = shade.render(quad, size=(1920, 1080), camera=cam, threads=threads)
        ms = median_ms(lambda: shade.render(quad, size=(1920, 1080), camera=cam, threads=threads), runs)
        res[f"threads{threads}"] = {"ms": ms, "pixels": img.stats["pixels"],
                                    "Mpx_per_s": img.stats["pixels"] / ms / 1000}
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description="Benchmark shade against llvmpipe.")
    ap.add_argument("--quick", action="store_true", help="two small meshes, one size, 3 runs")
    ap.add_argument("--runs", type=int, default=None, help="calls per median (default 7, quick 3)")
    ap.add_argument("--no-gl", action="store_true", help="skip the llvmpipe column")
    args = ap.parse_args()
    runs = args.runs or (3 if args.quick else 7)
    sizes = [(1024, 1024)] if args.quick else [(1024, 1024), (1920, 1080)]

    import numba

    import shade

    sys.path.insert(0, str(HERE))
    gl, gl_note = None, "skipped: --no-gl"
    if not args.no_gl:
        import gl_reference

        ok, gl_note = gl_reference.available(threads=2)
        gl = gl_reference if ok else None
        if not ok:
            gl_note = f"skipped: {gl_note}"
    print(f"llvmpipe column: {gl_note}", file=sys.stderr)

    shade.warmup()
    rows = []
    for name, mesh in scenes(args.quick):
        for size in sizes:
            row = {"mesh": name, "faces": len(mesh.faces), "size": f"{size[0]}x{size[1]}"}
            row["llvmpipe_ms"] = gl_frame_ms(gl, mesh, size, runs) if gl else None
            for mode in MODES:
                for threads in (1, 2):
                    img = shade.render(mesh, mode=mode, size=size, threads=threads)
                    ms = median_ms(lambda: shade.render(mesh, mode=mode, size=size, threads=threads), runs)
                    row[f"{mode}/{threads}"] = {"ms": ms, "Mtri_per_s": len(mesh.faces) / ms / 1000,
                                                "Mpx_per_s": img.stats["pixels"] / ms / 1000}
            rows.append(row)
            print(f"{name} {row['size']}: " + ", ".join(f"{m} {row[m + '/2']['ms']:.1f} ms" for m in MODES)
                  + (f", llvmpipe {row['llvmpipe_ms']:.1f} ms" if gl else ""), file=sys.stderr)
    result = {
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                    "numba": numba.__version__, "numba_threads": numba.config.NUMBA_NUM_THREADS},
        "shade_version": shade.__version__, "runs": runs, "llvmpipe": gl_note, "frames": rows,
    }
    if not args.quick:
        result["big_triangles_1080p_phong"] = big_triangles_rate(runs)
        result["peak_memory"] = peak_memory(8, (1920, 1080))
        result["process"] = process_times(5)
        result["compile_empty_cache_s"] = compile_times()
    OUT.mkdir(exist_ok=True)
    stem = "bench_quick" if args.quick else "bench_modes"
    (OUT / f"{stem}.json").write_text(json.dumps(result, indent=2))
    md = markdown(result)
    (OUT / f"{stem}.md").write_text(md)
    print(md)
    plot(rows, OUT / f"{stem}.png")


def markdown(r: dict) -> str:
    lines = [f"shade {r['shade_version']}, {r['machine']['cpu_count']} cores, numba {r['machine']['numba']}; "
             f"median of {r['runs']} warm frames (ms); ratio = shade 2 threads / llvmpipe Phong; "
             f"llvmpipe {r['llvmpipe']}", "",
             "| mesh | triangles | size | flat 1t | flat 2t | gouraud 1t | gouraud 2t | phong 1t | phong 2t "
             "| llvmpipe phong | phong ratio | phong Mtri/s | phong 2t/1t |",
             "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for row in r["frames"]:
        gl = row["llvmpipe_ms"]
        cells = [f"{row[f'{m}/{t}']['ms']:.1f}" for m in MODES for t in (1, 2)]
        p2 = row["phong/2"]["ms"]
        lines.append(f"| {row['mesh']} | {row['faces']} | {row['size']} | " + " | ".join(cells)
                     + f" | {gl:.1f} | {p2 / gl:.2f}" if gl else f"| {row['mesh']} | {row['faces']} | {row['size']} | "
                     + " | ".join(cells) + " | – | –")
        lines[-1] += f" | {row['phong/2']['Mtri_per_s']:.1f} | {row['phong/1']['ms'] / p2:.2f} |"
    if "big_triangles_1080p_phong" in r:
        b = r["big_triangles_1080p_phong"]
        lines += ["", f"Big triangles filling 1080p, Phong, 1 light: {b['threads2']['Mpx_per_s']:.0f} M px/s with "
                      f"2 threads ({b['threads2']['ms']:.1f} ms), {b['threads1']['Mpx_per_s']:.0f} M px/s with 1."]
        m = r["peak_memory"]
        lines += [f"Peak memory, {m['faces']} triangles at 1920x1080 Phong: {m['render_extra_MiB']:.0f} MiB above "
                  f"the {m['rss_before_render_MiB']:.0f} MiB of the loaded process (the mesh's arrays: "
                  f"{m['mesh_arrays_MiB']:.0f} MiB; the output buffers: {m['framebuffer_MiB']:.0f} MiB)."]
        p = r["process"]
        lines += [f"Whole process `shade render {p['mesh']} --size 1024x1024`, JIT cache warm: "
                  f"{p['shade_render_s']:.2f} s; `python -c 'import numba'`: {p['import_numba_s']:.2f} s; "
                  f"`shade --help`: {p['shade_help_s']:.2f} s; pyrender {p['pyrender']}; pyvista {p['pyvista']}."]
        c = r["compile_empty_cache_s"]
        lines += [f"First run ever (empty JIT cache): `shade render knot.obj` (Phong) {c['first_render_process']:.1f} s, "
                  f"whole process; `shade.warmup()` of every kernel in a fresh process {c['process_total']:.1f} s "
                  f"({', '.join(f'{k} {v:.1f}' for k, v in c.items() if k not in ('process_total', 'first_render_process'))})."]
    return "\n".join(lines) + "\n"


def plot(rows, path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot (pip install '.[bench]')", file=sys.stderr)
        return
    fig, axes = plt.subplots(1, len({r["size"] for r in rows}), figsize=(11, 4), squeeze=False)
    for ax, size in zip(axes[0], sorted({r["size"] for r in rows})):
        sel = sorted((r for r in rows if r["size"] == size and r["mesh"].startswith("icosphere")), key=lambda r: r["faces"])
        n = [r["faces"] for r in sel]
        for mode in MODES:
            ax.plot(n, [r[f"{mode}/2"]["ms"] for r in sel], "o-", label=f"shade {mode}")
        if sel and sel[0]["llvmpipe_ms"]:
            ax.plot(n, [r["llvmpipe_ms"] for r in sel], "k--", label="llvmpipe phong")
        ax.set(xscale="log", yscale="log", xlabel="triangles", ylabel="ms per frame (2 threads)", title=size)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)


if __name__ == "__main__":
    main()
