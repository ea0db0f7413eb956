"""Benchmark shade: warm frames per mode with a per-stage breakdown, llvmpipe per mode in the
same run, the fill rate, the stages of a whole `shade render` process, compile time, memory.

    python benchmarks/bench_modes.py            # the full grid, several minutes
    python benchmarks/bench_modes.py --quick    # two small meshes at 1024x1024: under a minute

Scenes: icospheres of 5k / 82k / 330k / 1.3M triangles (levels 4, 6, 7, 8) and
shared/meshes/stanford-bunny.obj (when present), framed by shade's default camera, default light
and material, at 1024x1024 and 1920x1080, in each mode on 2 threads: the median of --runs frames
of a shade.Renderer (buffers reused between frames) when shade has one, else shade.render(), on a
loaded mesh, with the median of each stage the frame's stats["ms"] reports (vertex, setup,
binning, draw, lighting, resolve; – when it does not) and the PNG encode in memory. llvmpipe
(benchmarks/gl_reference.py, 2 threads) draws the same scene in the same mode (draw + float
readback), in the same run, so the ratio shade/llvmpipe is measured under the same load. Then:
the Phong fill rate (two triangles covering 1080p, one point light, local viewer), Phong Mtri/s
of the 1.3M-triangle sphere at 1080p, the whole process `shade render bunny.obj --size
1024x1024 -o x.png` (JIT cache warm; parsed-mesh cache warm and off) with its stages and the same
file through moderngl as a whole process, `shade warmup` from an empty cache and the first
`shade render`. Prints the issue's table (figure | now | target) and writes
benchmarks/results/bench_modes.{json,md} (bench_quick.* with --quick) and, with matplotlib, a
plot. Never part of the tests.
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
BUNNY = next((p for p in (REPO.parent / "shared" / "meshes" / "stanford-bunny.obj",  # beside the checkout
                           REPO.parent.parent / "shared" / "meshes" / "stanford-bunny.obj")  # beside a worktree folder
              if p.exists()), REPO.parent / "shared" / "meshes" / "stanford-bunny.obj")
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


STAGES = ("vertex", "setup", "binning", "draw", "lighting", "resolve", "encode")
"""The per-stage columns: image.stats["ms"] keys (shade.render's own timing, when it reports it),
and encode, the PNG encode in memory (imageio, zlib level 1, as Image.save) timed here; resolve,
when stats lack it, is Image.to_uint8() timed here."""


def gl_frame_ms(gl, renderers, mesh, size, mode, runs):
    """llvmpipe's frame of the scene shade draws with its defaults (same camera, light, material),
    in `mode`: clear, one draw, glFinish and glReadPixels of the float RGBA buffer."""
    import shade
    from shade.camera import Camera, resolve
    from shade.lighting import default_lights

    view = resolve(Camera(), mesh.bounds, *size)
    light = default_lights(view)[0]
    L = -np.asarray(light.direction) / np.linalg.norm(light.direction)
    m = shade.lighting.DEFAULT_MATERIAL
    key = (size, mode)
    if key not in renderers:
        renderers[key] = gl.GLModeRenderer(*size, mode=mode, color="rgba32f", threads=2)
    r = renderers[key]
    return r.frame_readback_ms(mesh.vertices, mesh.faces, mesh.vertex_normals, view.clip_from_world,
                               view.eye, L, m.ka, m.kd, m.ks, m.ns, (0.2, 0.2, 0.2), runs=runs)


def frame_stages(mesh, mode: str, size, runs: int, threads: int = 2) -> dict:
    """The median frame time of `mode` on `threads` threads and the median of each stage: a
    shade.Renderer (buffers reused between frames) when this shade has one, else shade.render."""
    import imageio.v3 as iio

    import shade

    renderer = None
    if hasattr(shade, "Renderer"):
        renderer = shade.Renderer(size, threads=threads)

        def call():
            return renderer.render(mesh, mode=mode)
    else:
        def call():
            return shade.render(mesh, mode=mode, size=size, threads=threads)
    image = call()  # warm: kernels loaded, buffers touched
    times, stages, resolve, encode = [], [], [], []
    for _ in range(runs):
        t = time.perf_counter()
        image = call()
        times.append(time.perf_counter() - t)
        stages.append(dict((getattr(image, "stats", None) or {}).get("ms", {})))
        t = time.perf_counter()  # the 8-bit picture, into the renderer's own buffer when it has one
        rgb = image.to_uint8() if renderer is None else renderer.to_uint8(image)
        resolve.append(time.perf_counter() - t)
        t = time.perf_counter()
        iio.imwrite("<bytes>", rgb, extension=".png", compress_level=1)
        encode.append(time.perf_counter() - t)
    ms = {k: statistics.median(s[k] for s in stages) for k in sorted({k for s in stages for k in s})
          if all(k in s for s in stages)}
    # resolve: the frame's own (the supersampling filter: none here) and the 8-bit picture timed here
    ms["resolve"] = ms.get("resolve", 0.0) + 1000 * statistics.median(resolve)
    ms["resolve_is_to_uint8"] = True
    ms["encode"] = 1000 * statistics.median(encode)
    return {"ms": 1000 * statistics.median(times), "stages_ms": ms, "pixels": image.stats["pixels"],
            "Mtri_per_s": len(mesh.faces) / statistics.median(times) / 1e6,
            "Mpx_per_s": image.stats["pixels"] / statistics.median(times) / 1e6,
            "renderer": "shade.Renderer" if hasattr(shade, "Renderer") else "shade.render"}


def subprocess_s(code: str, env=None) -> str:
    p = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env)
    return p.stdout.strip()


# ---- part A: the stages of one whole `shade render` process ---------------------------------------

PROFILE_CHILD = r'''
import sys, time
_T0 = time.perf_counter()
_W0 = time.time()
import json, os, threading, importlib.machinery

WATCH = {"numpy", "numba", "llvmlite", "trimesh", "PIL", "imageio", "png", "click", "yaml", "scipy", "networkx",
         "shade", "shade_cli", "importlib.metadata", "email", "zipfile", "tarfile", "logging", "typing", "inspect"}
POST = {}          # module name: [function(module)] run after it is imported
SECTIONS = {}      # label: exclusive seconds
STACK = []         # [start, nested seconds] of the open sections (main thread only)
MAIN = threading.main_thread()


def section(label, fn, *a, **k):
    if threading.current_thread() is not MAIN:
        return fn(*a, **k)
    STACK.append([time.perf_counter(), 0.0])
    try:
        return fn(*a, **k)
    finally:
        start, inner = STACK.pop()
        dt = time.perf_counter() - start
        SECTIONS[label] = SECTIONS.get(label, 0.0) + dt - inner
        if STACK:
            STACK[-1][1] += dt


class Watch:
    def find_spec(self, name, path, target=None):
        top = name.split(".")[0]
        if top not in WATCH and name not in WATCH:
            return None
        for f in sys.meta_path:
            if f is self or not hasattr(f, "find_spec"):
                continue
            spec = f.find_spec(name, path, target)
            if spec is not None:
                break
        else:
            return None
        loader = spec.loader
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        orig = loader.exec_module
        label = "import " + (name if top in ("shade", "shade_cli") or name in WATCH else top)

        def exec_module(module):
            section(label, orig, module)
            for hook in POST.get(name, ()):
                hook(module)
        loader.exec_module = exec_module
        return spec


def wrap(obj, attr, label):
    fn = getattr(obj, attr, None)
    if fn is None:
        return
    def wrapper(*a, **k):
        return section(label, fn, *a, **k)
    setattr(obj, attr, wrapper)


def _numba(module):
    import numba.core.dispatcher as D
    orig = D.Dispatcher.compile
    def compile(self, sig):
        return section("jit load " + self.py_func.__qualname__.replace(".<locals>.", "."), orig, self, sig)
    D.Dispatcher.compile = compile


POST["numba"] = [_numba]
POST["shade.loaders"] = [lambda m: (wrap(m, "read", "mesh: read + trimesh parse"),
                                    wrap(m, "load", "mesh: checks (loaders.load)"))]
POST["shade.mesh"] = [lambda m: (wrap(m, "_weld", "mesh: weld"), wrap(m, "face_normals", "mesh: normals"),
                                 wrap(m, "vertex_normals", "mesh: normals"), wrap(m, "load_mesh", "mesh: other"))]
POST["shade.meshcache"] = [lambda m: (wrap(m.Lookup, "get", "mesh: cache lookup"),
                                      wrap(m.Lookup, "put", "mesh: cache write"))]
POST["shade.render"] = [lambda m: (wrap(m, "prepare", "render: vertex, clip, set-up"),
                                   wrap(m, "render", "render: other"))]
POST["shade.raster"] = [lambda m: wrap(m, "draw", "render: draw")]
POST["shade.framebuffer"] = [lambda m: (wrap(m.Image, "to_uint8", "to_uint8"),
                                        wrap(m, "atomic_write", "PNG encode + write"),
                                        wrap(m.Image, "save", "save: other"))]
POST["shade_cli.render"] = [lambda m: (wrap(m.render, "callback", "cli: render command"),
                                       wrap(m, "report", "cli: report (diagnostics)"))]
sys.meta_path.insert(0, Watch())


def dump():
    out = {"wall0": _W0, "sections": SECTIONS, "in_process": time.perf_counter() - _T0}
    sys.stderr.write("\nSHADE_PROFILE " + json.dumps(out) + "\n")


import atexit
atexit.register(dump)
sys.argv = ["shade"] + sys.argv[1:]
from shade_cli.main import main
section("cli: click and the group", main)
'''
"""Runs `shade render ARGS` (shade_cli.main.main) in this fresh interpreter with every stage timed,
and prints {"wall0", "sections", "in_process"} as JSON after 'SHADE_PROFILE ' on stderr at exit.
Sections are exclusive (a section's time less the sections inside it), so they add up to the
process's time: imports by top-level package (shade's modules by name), the mesh's reading,
checks, weld and normals, the parsed-mesh cache, each kernel's first dispatch (Numba's cache
load; the first one also starts Numba's typing and target machinery), the render's set-up and
draw, to_uint8, the PNG encode and write, click. Only the main thread is timed (the kernels'
other threads wait on the same compiler lock). Nothing in shade is changed for this: the hooks
wrap functions from outside, so the library has no profiling code."""


def _shade_exe() -> str:
    return str(Path(sys.executable).parent / "shade")


def process_stages(runs: int, mesh: str | None = None, size: str = "1024x1024", gl=None) -> dict:
    """Whole `shade render MESH --size 1024x1024 -o x.png` processes, JIT cache warm: the median
    wall time with the parsed-mesh cache warm and with it off (SHADE_MESH_CACHE=0), alternating
    run by run; `python -c 'import numba'`, `shade --help`; llvmpipe through moderngl as a whole
    process on the same file (gl_reference.py MESH: trimesh.load, one Phong frame, readback, PNG)
    when `gl`; and the median of each stage over `runs` profiled processes (PROFILE_CHILD), for
    both cache settings."""
    mesh = mesh or str(BUNNY if BUNNY.exists() else REPO / "meshes" / "knot.obj")
    tmp = tempfile.mkdtemp()
    cmd = [_shade_exe(), "render", mesh, "--size", size, "-o", os.path.join(tmp, "x.png")]
    env_on = {k: v for k, v in os.environ.items() if k != "SHADE_MESH_CACHE"}
    env_off = dict(env_on, SHADE_MESH_CACHE="0")

    def wall(c, env=None):
        t = time.perf_counter()
        subprocess.run(c, check=True, capture_output=True, env=env, cwd=tmp)
        return time.perf_counter() - t

    wall(cmd, env_on)  # JIT cache and mesh cache warm
    res = {"mesh": os.path.basename(mesh), "size": size, "runs": runs}
    rounds = {"cache": [], "no_cache": [], "numba": [], "help": [], "llvmpipe": []}
    gl_cmd = [sys.executable, str(HERE / "gl_reference.py"), mesh, size, os.path.join(tmp, "gl.png")]
    if gl:
        wall(gl_cmd, dict(os.environ, LP_NUM_THREADS="2"))
    for _ in range(runs):
        rounds["cache"].append(wall(cmd, env_on))
        rounds["no_cache"].append(wall(cmd, env_off))
        rounds["numba"].append(wall([sys.executable, "-c", "import numba"]))
        rounds["help"].append(wall([_shade_exe(), "--help"]))
        if gl:
            rounds["llvmpipe"].append(wall(gl_cmd, dict(os.environ, LP_NUM_THREADS="2")))
    res["shade_render_s"] = statistics.median(rounds["cache"])
    res["shade_render_no_mesh_cache_s"] = statistics.median(rounds["no_cache"])
    res["all_runs_s"] = rounds
    res["import_numba_s"] = statistics.median(rounds["numba"])
    res["shade_help_s"] = statistics.median(rounds["help"])
    res["llvmpipe_process_s"] = statistics.median(rounds["llvmpipe"]) if gl else None
    script = os.path.join(tmp, "profile_child.py")
    Path(script).write_text(PROFILE_CHILD)
    for key, env in (("stages_ms", env_on), ("stages_no_mesh_cache_ms", env_off)):
        samples = []
        for _ in range(runs):
            t0 = time.time()
            p = subprocess.run([sys.executable, script, *cmd[1:]], capture_output=True, text=True, env=env, cwd=tmp)
            end = time.time()
            line = [x for x in p.stderr.splitlines() if x.startswith("SHADE_PROFILE ")]
            if p.returncode != 0 or not line:
                raise RuntimeError(f"profiled shade render failed: {p.stderr[-500:]}")
            d = json.loads(line[-1][len("SHADE_PROFILE "):])
            stages = {"interpreter start": d["wall0"] - t0, **d["sections"],
                      "exit (atexit, interpreter shutdown)": end - d["wall0"] - d["in_process"]}
            stages["total"] = end - t0
            samples.append(stages)
        names = sorted({k for s in samples for k in s}, key=lambda k: -statistics.median(s.get(k, 0.0) for s in samples))
        res[key] = {k: 1000 * statistics.median(s.get(k, 0.0) for s in samples) for k in names}
    return res


def print_stages(p: dict, file=sys.stderr) -> None:
    print(f"\nwhole process `shade render {p['mesh']} --size {p['size']}`, JIT cache warm, median of {p['runs']}: "
          f"{p['shade_render_s']:.3f} s with the mesh cache warm, {p['shade_render_no_mesh_cache_s']:.3f} s without; "
          f"`import numba` {p['import_numba_s']:.3f} s; `shade --help` {p['shade_help_s']:.3f} s"
          + (f"; llvmpipe through moderngl {p['llvmpipe_process_s']:.3f} s" if p.get("llvmpipe_process_s") else ""),
          file=file)
    a, b = p["stages_ms"], p["stages_no_mesh_cache_ms"]
    print(f"{'stage (profiled process, exclusive ms)':52s} {'cache':>8s} {'no cache':>9s}", file=file)
    for k in sorted(set(a) | set(b), key=lambda k: (k == "total", -max(a.get(k, 0), b.get(k, 0)))):
        if max(a.get(k, 0), b.get(k, 0)) >= 0.5 or k == "total":
            print(f"  {k:50s} {a.get(k, 0):8.1f} {b.get(k, 0):9.1f}", file=file)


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


def fill_rate(runs: int) -> dict:
    """Fill rate of each mode: two triangles covering all of 1920x1080 (a quad facing the camera, a
    little larger than the view), one point light (default attenuation) in front of it, local viewer;
    frames of a shade.Renderer (its buffers reused, no outputs but colour and coverage), median ms."""
    import shade

    a, b = 1.02 * 16 / 9, 1.02
    quad = shade.load_mesh(trimesh_mesh([[-a, -b, 0], [a, -b, 0], [a, b, 0], [-a, b, 0]], [[0, 1, 2], [0, 2, 3]]))
    cam = shade.Camera(eye=(0, 0, 1 / np.tan(np.radians(17.5))), target=(0, 0, 0), fov=35)
    light = [shade.PointLight(position=(0.4, 0.3, 1.5))]
    res = {"triangles": 2, "light": "point (0.4, 0.3, 1.5)", "viewer": "local"}
    for mode in MODES:
        res[mode] = {}
        for threads in (1, 2):
            r = shade.Renderer((1920, 1080), threads=threads)
            kw = dict(camera=cam, lights=light, mode=mode, viewer="local")
            img = r.render(quad, **kw)
            pixels = img.stats["pixels"]
            ms = median_ms(lambda: r.render(quad, **kw), runs)
            res[mode][f"threads{threads}"] = {"ms": ms, "pixels": pixels, "Mpx_per_s": pixels / ms / 1000}
    return res


def trimesh_mesh(V, F):
    import trimesh

    return trimesh.Trimesh(np.asarray(V, np.float64), np.asarray(F, np.int64), process=False)


def main() -> None:
    ap = argparse.ArgumentParser(description="Benchmark shade against llvmpipe.")
    ap.add_argument("--quick", action="store_true", help="two small meshes at 1024x1024, 3 runs: under a minute")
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

    if not args.quick:
        shade.warmup()  # every kernel loaded (or compiled) before anything is timed; --quick: each scene's warm frame
    rows, renderers = [], {}
    for name, mesh in scenes(args.quick):
        for size in sizes:
            row = {"mesh": name, "faces": len(mesh.faces), "size": f"{size[0]}x{size[1]}"}
            for mode in MODES:
                row[mode] = frame_stages(mesh, mode, size, runs)
                row[mode]["llvmpipe_ms"] = gl_frame_ms(gl, renderers, mesh, size, mode, runs) if gl else None
                if gl:
                    row[mode]["ratio"] = row[mode]["ms"] / row[mode]["llvmpipe_ms"]
            rows.append(row)
            print(f"{name} {row['size']}: " + ", ".join(
                f"{m} {row[m]['ms']:.1f} ms" + (f" (llvmpipe {row[m]['llvmpipe_ms']:.1f}, ratio {row[m]['ratio']:.2f})"
                                               if gl else "") for m in MODES), file=sys.stderr)
    for r in renderers.values():
        r.release()
    result = {
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                    "numba": numba.__version__, "numba_threads": numba.config.NUMBA_NUM_THREADS},
        "shade_version": shade.__version__, "runs": runs, "threads": 2, "llvmpipe": gl_note, "frames": rows,
        "command": "python benchmarks/bench_modes.py" + (" --quick" if args.quick else "")
                   + (f" --runs {args.runs}" if args.runs else "") + (" --no-gl" if args.no_gl else ""),
    }
    result["fill_rate_1080p_point"] = fill_rate(runs)
    big = next((r for r in rows if r["faces"] == 1310720 and r["size"] == "1920x1080"), None)
    result["phong_1310720_1080p"] = None if big is None else {
        "ms": big["phong"]["ms"], "Mtri_per_s": big["phong"]["Mtri_per_s"]}
    result["process"] = process_stages(2 if args.quick else 7, gl=gl)  # alternating runs, profiled ones after
    print_stages(result["process"])
    if not args.quick:
        result["peak_memory"] = peak_memory(8, (1920, 1080))
        result["compile_empty_cache_s"] = compile_times()
    OUT.mkdir(exist_ok=True)
    stem = "bench_quick" if args.quick else "bench_modes"
    (OUT / f"{stem}.json").write_text(json.dumps(result, indent=2))
    md = markdown(result)
    (OUT / f"{stem}.md").write_text(md)
    print(md)
    plot(rows, OUT / f"{stem}.png")


def _cell(v, fmt="{:.1f}") -> str:
    return "–" if v is None else fmt.format(v)


def summary(r: dict) -> list:
    """The issue's table: (figure, now, target)."""
    ratios = [row[m]["ratio"] for row in r["frames"] for m in MODES if row[m].get("ratio") is not None]
    worst = max(((row[m]["ratio"], f"{m} on {row['mesh']} at {row['size']}") for row in r["frames"] for m in MODES
                 if row[m].get("ratio") is not None), default=None)
    f = r["fill_rate_1080p_point"]
    big = r.get("phong_1310720_1080p")
    p = r["process"]
    c = r.get("compile_empty_cache_s")
    return [
        ("shade 2-thread frame / llvmpipe draw + float readback, each mesh x mode of the grid",
         f"{min(ratios):.2f}-{max(ratios):.2f} (worst: {worst[1]})" if ratios else "– (no llvmpipe)", "<= 0.25"),
        ("Phong fill rate: two triangles covering 1920x1080, one point light, local viewer, 2 threads",
         f"{f['phong']['threads2']['Mpx_per_s']:.0f} Mpx/s", ">= 300 Mpx/s"),
        ("flat and Gouraud fill rate, the same",
         f"{f['flat']['threads2']['Mpx_per_s']:.0f} and {f['gouraud']['threads2']['Mpx_per_s']:.0f} Mpx/s",
         ">= 600 Mpx/s"),
        ("Phong, 1,310,720 triangles at 1920x1080", "–" if big is None else f"{big['Mtri_per_s']:.1f} Mtri/s",
         ">= 20 Mtri/s"),
        (f"whole process `shade render {p['mesh']} --size {p['size']} -o x.png`, JIT cache warm",
         f"{p['shade_render_s']:.2f} s (mesh cache off: {p['shade_render_no_mesh_cache_s']:.2f} s; llvmpipe through "
         f"moderngl: {_cell(p.get('llvmpipe_process_s'), '{:.2f} s')})", "<= 0.8 s"),
        ("`shade warmup` from an empty cache / first `shade render`",
         "–" if c is None else f"{c['process_total']:.0f} s / {c['first_render_process']:.1f} s", "<= 20 s / <= 10 s"),
    ]


def markdown(r: dict) -> str:
    lines = [f"`{r['command']}`: shade {r['shade_version']}, {r['machine']['cpu_count']} cores, numba "
             f"{r['machine']['numba']}; median of {r['runs']} warm frames on {r['threads']} threads (ms); llvmpipe "
             f"(2 threads, the same mode, draw + float readback): {r['llvmpipe']}", "",
             "| figure | now | target |", "|---|---|---:|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in summary(r)]
    lines += ["", "| mesh | triangles | size | " + " | ".join(f"{m} | llvmpipe {m} | ratio" for m in MODES)
              + " | phong Mtri/s |", "|---|---:|---|" + "---:|" * (3 * len(MODES) + 1)]
    for row in r["frames"]:
        cells = []
        for m in MODES:
            x = row[m]
            cells += [f"{x['ms']:.1f}", _cell(x.get("llvmpipe_ms")), _cell(x.get("ratio"), "{:.2f}")]
        lines.append(f"| {row['mesh']} | {row['faces']} | {row['size']} | " + " | ".join(cells)
                     + f" | {row['phong']['Mtri_per_s']:.1f} |")
    renderer = r["frames"][0]["phong"]["renderer"] if r["frames"] else "shade.render"
    to_uint8 = any(row[m]["stages_ms"].get("resolve_is_to_uint8") for row in r["frames"] for m in MODES)
    lines += ["", f"Stages of the 2-thread frame ({renderer}; ms, median; – where the frame's stats do not report "
                  "the stage" + ("; resolve: the 8-bit picture (Renderer.to_uint8), timed apart from the frame"
                                 if to_uint8 else "")
                  + "; encode: the PNG encode in memory, zlib level 1):", ""]
    extra = sorted({k for row in r["frames"] for m in MODES for k in row[m]["stages_ms"]} - set(STAGES)
                   - {"resolve_is_to_uint8"})  # whatever else the frame's stats report
    columns = list(STAGES[:-1]) + extra + [STAGES[-1]]
    lines += ["| mesh | size | mode | frame | " + " | ".join(columns) + " |", "|---|---|---|---:|" + "---:|" * len(columns)]
    for row in r["frames"]:
        for m in MODES:
            st = row[m]["stages_ms"]
            lines.append(f"| {row['mesh']} | {row['size']} | {m} | {row[m]['ms']:.1f} | "
                         + " | ".join(_cell(st.get(k)) for k in columns) + " |")
    f = r["fill_rate_1080p_point"]
    lines += ["", "Fill rate, two triangles covering 1920x1080, one point light, local viewer (shade.Renderer frames): "
              + "; ".join(f"{m} {f[m]['threads2']['Mpx_per_s']:.0f} Mpx/s on 2 threads ({f[m]['threads2']['ms']:.1f} ms), "
                          f"{f[m]['threads1']['Mpx_per_s']:.0f} on 1" for m in MODES) + "."]
    p = r["process"]
    lines += ["", f"Whole process `shade render {p['mesh']} --size {p['size']} -o x.png`, JIT cache warm (median of "
                  f"{p['runs']}, alternating): {p['shade_render_s']:.3f} s with the parsed-mesh cache warm, "
                  f"{p['shade_render_no_mesh_cache_s']:.3f} s with SHADE_MESH_CACHE=0; llvmpipe through moderngl "
                  f"(benchmarks/gl_reference.py MESH: trimesh.load, one Phong frame, readback, PNG): "
                  f"{_cell(p.get('llvmpipe_process_s'), '{:.3f} s')}; `python -c 'import numba'` "
                  f"{p['import_numba_s']:.3f} s; `shade --help` {p['shade_help_s']:.3f} s.", "",
              "Its stages (exclusive ms, the median of profiled processes; see PROFILE_CHILD):", "",
              "| stage | mesh cache warm | mesh cache off |", "|---|---:|---:|"]
    a, b = p["stages_ms"], p["stages_no_mesh_cache_ms"]
    for k in sorted(set(a) | set(b), key=lambda k: (k == "total", -max(a.get(k, 0), b.get(k, 0)))):
        if max(a.get(k, 0), b.get(k, 0)) >= 1.0 or k == "total":
            lines.append(f"| {k} | {a.get(k, 0):.1f} | {b.get(k, 0):.1f} |")
    if "peak_memory" in r:
        m = r["peak_memory"]
        lines += ["", f"Peak memory, {m['faces']} triangles at 1920x1080 Phong: {m['render_extra_MiB']:.0f} MiB above "
                      f"the {m['rss_before_render_MiB']:.0f} MiB of the loaded process (the mesh's arrays: "
                      f"{m['mesh_arrays_MiB']:.0f} MiB; the output buffers: {m['framebuffer_MiB']:.0f} MiB)."]
    if "compile_empty_cache_s" in r:
        c = r["compile_empty_cache_s"]
        lines += ["", f"First run ever (empty JIT cache): `shade render knot.obj` (Phong) "
                      f"{c['first_render_process']:.1f} s, whole process; `shade.warmup()` of every kernel in a fresh "
                      f"process {c['process_total']:.1f} s ("
                      + ", ".join(f"{k} {v:.1f}" for k, v in c.items() if k not in ("process_total", "first_render_process"))
                      + ")."]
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
            ax.plot(n, [r[mode]["ms"] for r in sel], "o-", label=f"shade {mode}")
        if sel and sel[0]["phong"].get("llvmpipe_ms"):
            ax.plot(n, [r["phong"]["llvmpipe_ms"] for r in sel], "k--", label="llvmpipe phong")
        ax.set(xscale="log", yscale="log", xlabel="triangles", ylabel="ms per frame (2 threads)", title=size)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)


if __name__ == "__main__":
    main()
