"""The cost of OpenGL immediate mode from Python: glNormal3f + glVertex3f calls per second.

    python benchmarks/bench_gl.py                         # Mesa (PyOpenGL on EGL llvmpipe) and the baseline
    python benchmarks/bench_gl.py --vertices 300000 --runs 7
    python benchmarks/bench_gl.py --no-error-checking     # PyOpenGL with OpenGL.ERROR_CHECKING = False
    python benchmarks/bench_gl.py --shade                 # also shade.gl

One frame: glBegin(GL_TRIANGLES), then per vertex glNormal3f(nx, ny, nz) and glVertex3f(x, y, z)
(--vertices of them, 100 000 small triangles inside the viewport by default), glEnd, then the
side's `finish` (glFinish on Mesa). The same loop, `immediate_loop`, runs every side; only the
functions differ:

  mesa      PyOpenGL's OpenGL.GL on a 64x64 EGL pbuffer, Mesa llvmpipe (benchmarks/gl_fixed.py's context)
  mesa-raw  the same context, Mesa's functions called through ctypes directly: Mesa + ctypes,
            without PyOpenGL's wrappers
  baseline  a bare Python function of the same arity, `def f(x, y, z): return None`, for all four
            names: what the interpreter's loop and calls cost with no GL behind them
  shade     shade.gl (see `shade_side`; the lead fills it in)

Clock: time.thread_time of the calling thread (CPU time, robust on a shared machine), median of
--runs frames after one untimed frame. llvmpipe's rasteriser threads are not counted (its vertex
stage runs on the calling thread and is); the wall time (perf_counter) is printed beside it.
Never part of the tests.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import types
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def geometry(n_vertices: int, seed: int = 1) -> tuple[list, list]:
    """n_vertices // 3 small triangles in [-0.9, 0.9]^2 (z = 0), unit normals; Python floats."""
    n_tri = n_vertices // 3
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-0.9, 0.9, size=(n_tri, 1, 3)) * np.array([1.0, 1.0, 0.0])
    corners = centre + rng.uniform(-0.02, 0.02, size=(n_tri, 3, 3)) * np.array([1.0, 1.0, 0.0])
    normals = rng.normal(size=(n_tri, 3, 3))
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    return corners.reshape(-1, 3).tolist(), normals.reshape(-1, 3).tolist()


def immediate_loop(gl, vertices, normals) -> None:
    """One frame in immediate mode through `gl` (anything with glBegin, glNormal3f, glVertex3f,
    glEnd and GL_TRIANGLES): the loop every side runs."""
    begin, normal3f, vertex3f, end = gl.glBegin, gl.glNormal3f, gl.glVertex3f, gl.glEnd
    begin(gl.GL_TRIANGLES)
    for (nx, ny, nz), (x, y, z) in zip(normals, vertices):
        normal3f(nx, ny, nz)
        vertex3f(x, y, z)
    end()


# ---- the sides: each returns (gl-like namespace, finish(), description) ----------------------


def mesa_side(error_checking: bool = True):
    import gl_fixed

    gl_fixed._set_env()
    import OpenGL

    OpenGL.ERROR_CHECKING = error_checking
    ctx = gl_fixed.EGLContext(64, 64)
    from OpenGL import GL

    GL.glViewport(0, 0, 64, 64)
    GL.glEnable(GL.GL_LIGHTING)
    GL.glEnable(GL.GL_LIGHT0)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    renderer = GL.glGetString(GL.GL_RENDERER).decode()
    note = f"PyOpenGL {OpenGL.__version__}, ERROR_CHECKING={error_checking}, {renderer}"
    return GL, GL.glFinish, note, ctx


def mesa_raw_side():
    """Mesa's entry points called through ctypes directly (libOpenGL.so.0, glvnd; argtypes
    c_float), on the context mesa_side made current: Mesa + ctypes, without PyOpenGL's wrappers
    (its raw functions still check glGetError after each call, inside glBegin too)."""
    import ctypes
    import ctypes.util

    from OpenGL import GL

    lib = ctypes.CDLL(ctypes.util.find_library("OpenGL") or "libOpenGL.so.0")
    f3 = [ctypes.c_float] * 3
    for name, argtypes in (("glBegin", [ctypes.c_uint]), ("glNormal3f", f3), ("glVertex3f", f3), ("glEnd", [])):
        getattr(lib, name).argtypes = argtypes
        getattr(lib, name).restype = None
    gl = types.SimpleNamespace(glBegin=lib.glBegin, glNormal3f=lib.glNormal3f, glVertex3f=lib.glVertex3f,
                               glEnd=lib.glEnd, GL_TRIANGLES=int(GL.GL_TRIANGLES))
    return gl, GL.glFinish, f"ctypes on {lib._name}, no PyOpenGL wrapper", None


def baseline_side():
    def bare(x, y, z):
        return None

    def bare1(mode):
        return None

    def bare0():
        return None

    gl = types.SimpleNamespace(glBegin=bare1, glNormal3f=bare, glVertex3f=bare, glEnd=bare0, GL_TRIANGLES=4)
    return gl, bare0, "def f(x, y, z): return None", None


def shade_side():
    """shade.gl, as `shade run` gives it to a program (OpenGL.GL is shade.gl), on a 64x64 Context with
    lighting on as in mesa_side; `finish` draws the queue (what glFinish, glutSwapBuffers and
    glReadPixels do). glEnd runs the fixed-function vertex stage (numpy and the lighting kernel)."""
    import shade.gl as gl

    ctx = gl.Context(64, 64)
    gl.glViewport(0, 0, 64, 64)
    gl.glEnable(gl.GL_LIGHTING)
    gl.glEnable(gl.GL_LIGHT0)
    gl.glEnable(gl.GL_DEPTH_TEST)
    gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
    return gl, gl.glFinish, "shade.gl (glEnd: vertex stage; glFinish: the draw)", ctx


def shade_calls_side():
    """shade.gl's glBegin, glNormal3f and glVertex3f with a glEnd that drops the primitive: the
    cost of the calls alone (what a program pays per vertex before glEnd turns them into arrays)."""
    import shade.gl as gl

    ctx = gl.Context(64, 64)

    def drop():
        ctx.inside, ctx.prim = False, []

    ns = types.SimpleNamespace(glBegin=gl.glBegin, glNormal3f=gl.glNormal3f, glVertex3f=gl.glVertex3f, glEnd=drop,
                               GL_TRIANGLES=gl.GL_TRIANGLES)
    return ns, lambda: None, "shade.gl's calls only (glEnd drops the primitive)", ctx


def measure(gl, finish, vertices, normals, runs: int) -> dict:
    immediate_loop(gl, vertices, normals)  # untimed: first-call costs, caches
    finish()
    cpu, wall = [], []
    for _ in range(runs):
        t0, w0 = time.thread_time(), time.perf_counter()
        immediate_loop(gl, vertices, normals)
        finish()
        cpu.append(time.thread_time() - t0)
        wall.append(time.perf_counter() - w0)
    t, w = statistics.median(cpu), statistics.median(wall)
    n = len(vertices)
    return {"vertices": n, "cpu_s": t, "wall_s": w, "vertex3f_per_s": n / t, "ns_per_pair": 1e9 * t / n}


def mesh_frames(path, size, runs: int, mode: str = "gouraud") -> dict:
    """One mesh, one size: shade.gl's vertex arrays (glDrawElements), its display list (the same
    call compiled once) and shade.render (a Renderer, Gouraud) drawing it, each frame from the
    clear to the finished pixels, medians of `runs` frames after one untimed: seconds per frame
    (perf_counter, all threads working)."""
    import shade
    import shade.gl as gl
    import shade.glu as glu

    mesh = shade.load_mesh(path)
    V, F, N = mesh.vertices, mesh.faces, mesh.vertex_normals
    W, H = size
    r = shade.Renderer((W, H))
    view = shade.camera.resolve(shade.Camera(), mesh.bounds, W, H, V)  # shade's auto-framing, given to GL too
    out = {"faces": len(F)}

    def gl_frame(draw):
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
        draw()
        gl.glFinish()

    ctx = gl.Context(W, H)
    gl.glMatrixMode(gl.GL_PROJECTION)
    glu.gluPerspective(view.fov, W / H, view.near, view.far)
    gl.glMatrixMode(gl.GL_MODELVIEW)
    glu.gluLookAt(*view.eye, *view.target, *view.up)
    gl.glEnable(gl.GL_LIGHTING)
    gl.glEnable(gl.GL_LIGHT0)
    gl.glEnable(gl.GL_DEPTH_TEST)
    gl.glShadeModel(gl.GL_FLAT if mode == "flat" else gl.GL_PHONG_WIN if mode == "phong" else gl.GL_SMOOTH)
    gl.glEnableClientState(gl.GL_VERTEX_ARRAY)
    gl.glEnableClientState(gl.GL_NORMAL_ARRAY)
    gl.glVertexPointer(3, gl.GL_DOUBLE, 0, V)
    gl.glNormalPointer(gl.GL_DOUBLE, 0, N)
    idx = np.ascontiguousarray(F.reshape(-1), np.uint32)
    elements = lambda: gl.glDrawElements(gl.GL_TRIANGLES, len(idx), gl.GL_UNSIGNED_INT, idx)  # noqa: E731
    lst = gl.glGenLists(1)
    gl.glNewList(lst, gl.GL_COMPILE)
    elements()
    gl.glEndList()
    sides = {"glDrawElements": lambda: gl_frame(elements), "display list": lambda: gl_frame(lambda: gl.glCallList(lst)),
             "shade.render": lambda: r.render(mesh, mode=mode, size=(W, H))}
    for name, frame in sides.items():
        frame()
        ts = []
        for _ in range(runs):
            t = time.perf_counter()
            frame()
            ts.append(time.perf_counter() - t)
        out[name] = statistics.median(ts)
    del ctx
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vertices", type=int, default=300_000)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-error-checking", action="store_true", help="OpenGL.ERROR_CHECKING = False (Mesa side)")
    ap.add_argument("--shade", action="store_true", help="also run shade_side")
    ap.add_argument("--mesh", action="append", default=[],
                    help="also time shade.gl's vertex arrays and display list against shade.render on this mesh "
                         "(repeatable; e.g. ../shared/meshes/bunny.obj, or sphere:6)")
    ap.add_argument("--size", default="1024x1024", help="the frame for --mesh, WxH")
    args = ap.parse_args(argv)
    if args.mesh:
        W, H = (int(v) for v in args.size.split("x"))
        for mode in ("flat", "gouraud", "phong"):
            print(f"\n{mode}: frames of {W}x{H} (clear, draw, finish), median of {args.runs}, wall seconds")
            print(f"{'mesh':<28} {'faces':>9} {'glDrawElements':>15} {'display list':>13} {'shade.render':>13}")
            for path in args.mesh:
                m = mesh_frames(path, (W, H), args.runs, mode)
                print(f"{os.path.basename(path):<28} {m['faces']:>9,} {m['glDrawElements']:>15.4f} "
                      f"{m['display list']:>13.4f} {m['shade.render']:>13.4f}")
        return 0
    vertices, normals = geometry(args.vertices)
    sides = [("baseline", baseline_side), ("mesa", lambda: mesa_side(not args.no_error_checking)),
             ("mesa-raw", mesa_raw_side)]
    if args.shade:
        sides += [("shade", shade_side), ("shade-calls", shade_calls_side)]
    print(f"immediate mode, {len(vertices)} x (glNormal3f + glVertex3f) in one glBegin(GL_TRIANGLES), "
          f"median of {args.runs}, thread_time; {os.cpu_count()} CPUs")
    print(f"{'side':<11} {'CPU s':>7} {'wall s':>7} {'glVertex3f/s':>13} {'ns/pair':>8}  what")
    rows, keep = {}, []
    for name, make in sides:
        gl, finish, note, k = make()
        keep.append(k)  # mesa-raw draws into mesa's context
        r = measure(gl, finish, vertices, normals, args.runs)
        rows[name] = r
        print(f"{name:<11} {r['cpu_s']:>7.3f} {r['wall_s']:>7.3f} {r['vertex3f_per_s']:>13,.0f} "
              f"{r['ns_per_pair']:>8.0f}  {note}")
    base = rows["baseline"]["cpu_s"]
    for name, r in rows.items():
        if name != "baseline":
            print(f"{name}: {r['cpu_s'] / base:.1f} x the bare-call loop; "
                  f"{1e9 * (r['cpu_s'] - base) / r['vertices']:.0f} ns per pair above it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
