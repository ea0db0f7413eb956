"""Coverage against Mesa llvmpipe: which pixels a triangle covers, shade.gl against Mesa's
fixed-function pipeline (benchmarks/gl_fixed.py's headless EGL context), triangle by triangle.

    python benchmarks/gl_coverage.py [--count N] [--seed S]

Draws, in a 64 x 48 window under glOrtho(0, W, 0, H) (GL window coordinates, y up), N triangles
of each kind, one at a time, white on black, on both sides, and compares the covered pixels:
  centres     vertices on pixel centres: every edge ties with some centre
  halves      vertices on a half-pixel grid: centres and corners, axis-aligned and 45-degree edges
  anywhere    vertices anywhere in the window (snapping to 1/256 pixel decides)
  slivers     tiny triangles, at most 3 pixels across
  squares     axis-aligned GL_QUADS with corners on pixel centres (the issue's 62.5 .. 187.5 case)
Prints one JSON object: per kind, triangles drawn and those whose coverage differs (with the
first few) and the pixels Mesa covered in all. Triangles that reach outside the window are left out: Mesa clips those at the window
(its draw module, in float32, making new snapped vertices there), shade only at its guard band, so
a pixel along such an edge may differ. Used by tests/test_gl_mesa.py; needs what gl_fixed.py needs.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
W, H = 64, 48


def _gl_fixed():
    spec = importlib.util.spec_from_file_location("gl_fixed", HERE / "gl_fixed.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def draw(gl, prims):
    """Clear, draw each (mode, vertices) white under glOrtho, read back: the covered pixels as a bool
    H x W array in image rows (row 0 at the top)."""
    gl.glViewport(0, 0, W, H)
    gl.glMatrixMode(gl.GL_PROJECTION)
    gl.glLoadIdentity()
    gl.glOrtho(0, W, 0, H, -1, 1)
    gl.glMatrixMode(gl.GL_MODELVIEW)
    gl.glLoadIdentity()
    gl.glDisable(gl.GL_DEPTH_TEST)
    gl.glClearColor(0, 0, 0, 1)
    gl.glClear(gl.GL_COLOR_BUFFER_BIT)
    gl.glColor3f(1, 1, 1)
    for mode, vertices in prims:
        gl.glBegin(mode)
        for x, y in vertices:
            gl.glVertex2d(x, y)
        gl.glEnd()
    gl.glFinish()
    data = gl.glReadPixels(0, 0, W, H, gl.GL_RED, gl.GL_UNSIGNED_BYTE)
    return np.frombuffer(bytes(data), np.uint8).reshape(H, W)[::-1] > 127


def cases(count: int, seed: int):
    rng = np.random.default_rng(seed)
    out = {k: [] for k in ("centres", "halves", "anywhere", "slivers", "squares")}
    for _ in range(count):
        out["centres"].append([(rng.integers(0, W) + 0.5, rng.integers(0, H) + 0.5) for _ in range(3)])
        out["halves"].append([(rng.integers(0, 2 * W) / 2, rng.integers(0, 2 * H) / 2) for _ in range(3)])
        out["anywhere"].append([(rng.uniform(0, W), rng.uniform(0, H)) for _ in range(3)])
        cx, cy = rng.uniform(2, W - 2), rng.uniform(2, H - 2)
        out["slivers"].append([(cx + rng.uniform(-1.5, 1.5), cy + rng.uniform(-1.5, 1.5)) for _ in range(3)])
        x0, x1 = sorted(rng.integers(0, W, 2) + 0.5)
        y0, y1 = sorted(rng.integers(0, H, 2) + 0.5)
        out["squares"].append([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=60)
    parser.add_argument("--seed", type=int, default=2026)
    opts = parser.parse_args()
    gl_fixed = _gl_fixed()
    gl_fixed._set_env()
    import OpenGL.GL as mesa

    import shade.gl as ours

    context = gl_fixed.EGLContext(W, H)  # noqa: F841 (current while it lives)
    ours.Context(W, H)
    report = {}
    for kind, shapes in cases(opts.count, opts.seed).items():
        differ, covered = [], 0
        for vertices in shapes:
            a = draw(mesa, [(mesa.GL_QUADS if kind == "squares" else mesa.GL_TRIANGLES, vertices)])
            b = draw(ours, [(ours.GL_QUADS if kind == "squares" else ours.GL_TRIANGLES, vertices)])
            covered += int(a.sum())
            if (a != b).any():
                differ.append({"vertices": vertices, "mesa_only": int((a & ~b).sum()), "shade_only": int((b & ~a).sum())})
        report[kind] = {"drawn": len(shapes), "pixels": covered, "differ": len(differ), "first": differ[:3]}
    json.dump(report, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
