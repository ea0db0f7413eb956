"""`shade`: thin click layer over the shade library. Parse, call the library, report.

This module only assembles the group: each command lives in its own module (render, trace,
compare, error, info, turntable, batch, run, warmup), what they share in app.py. Heavy imports
(numba, trimesh) happen inside the commands, so `shade --help` stays instant.
"""
from __future__ import annotations

import click

from .app import ShadeGroup, on_sigterm, pause_gc, version
from .batch import batch
from .compare import compare
from .error import error
from .info import info
from .render import render
from .run import run
from .trace import trace
from .turntable import turntable
from .warmup import warmup


@click.group(cls=ShadeGroup, context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(version(), "--version", prog_name="shade")
def cli():
    """Render triangle meshes on the CPU with flat, Gouraud or Phong shading.

    \b
      flat     one intensity per triangle, lit at its centroid with the face normal
               (--flat-at vertex: at its last vertex with that vertex's normal, as GL_FLAT)
      gouraud  intensities lit at the vertices, interpolated along edges and spans
      phong    normals interpolated, renormalised and lit at every pixel

    Without --light, every command lights the mesh with one white directional light from the
    camera's upper left (toward the light: normalize(-1, 1, 1) in eye space).

    A pixel is covered when its centre is inside a triangle. A centre exactly on an edge follows
    OpenGL's fill rule as Mesa's llvmpipe applies it: positions snapped to 1/256 pixel, then a
    centre on a bottom or left edge (GL window coordinates, y up) is inside, on a top or right edge
    outside, so triangles sharing an edge cover each pixel along it once.

    Start with: shade render MESH --mode phong
    """


for command in (render, trace, compare, error, info, turntable, batch, run, warmup):
    cli.add_command(command)


def main():
    import gc
    import signal

    pause_gc()  # until the command's modules are imported (app.py)
    signal.signal(signal.SIGTERM, on_sigterm)  # raise into the running code, so its cleanup runs
    try:
        cli(prog_name="shade")
    finally:
        gc.freeze()  # exit: no collection of the million objects the imports made (0.2 s); the OS frees them
