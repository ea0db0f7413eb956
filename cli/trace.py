"""`shade trace`: one polygon's scan conversion as a table (text, JSON or CSV) and a picture."""
from __future__ import annotations

import click

from .options import (LIGHTING, MODES, build_options, camera_options, check_picture, lighting_options,
                      surface_options)
from .params import Size, _numbers


MESH_ONLY = ("eye", "target", "up", "fov", "near", "far", "azimuth", "elevation", "fit", "ortho", "interp", "normals",
             "crease", "cull",
             "background", "threads", "max_pixels", "viewer", "atten")


class Numbers(click.ParamType):
    """n comma-separated numbers."""

    def __init__(self, n: int, what: str):
        self.n, self.what = n, what
        self.name = ",".join(["v"] * n) if n <= 3 else f"{n} numbers"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            return _numbers(value, self.what, (self.n,))
        except ValueError as exc:
            self.fail(str(exc), param, ctx)


@click.command(short_help="One polygon's scan conversion, step by step: edge table, spans, pixels.", epilog="""\b
Examples:
  shade trace --xy 1.2,0.7,7.6,3.1,2.9,6.4 --I 0.2,0.9,0.5        # Gouraud, the lecture's triangle
  shade trace --xy 1.2,0.7,7.6,3.1,2.9,6.4 --N 0,0,1 --N 0.6,0,0.8 --N 0,0.6,0.8 --png phong.png
  shade trace sphere:1 --face 22 --mode phong --size 64x48 --csv > face22.csv
""")
@click.argument("mesh", metavar="[MESH]", required=False)
@click.option("--face", type=click.IntRange(0), help="With MESH: the index of the face to trace.")
@click.option("--xy", type=Numbers(6, "triangle"), help="Without MESH: the triangle's screen points "
              "x0,y0,x1,y1,x2,y2 in pixels (x right, y down, pixel centres at half-integers).")
@click.option("--I", "intensities", type=Numbers(3, "intensities"),
              help="With --xy: vertex intensities I0,I1,I2 in [0, 1] (Gouraud; flat uses their mean, or I2 with "
                   "--flat-at vertex).")
@click.option("--N", "vertex_normals", type=Numbers(3, "normal"), multiple=True,
              help="With --xy, three times: vertex normals in the eye frame (x right, y up, z toward you); "
                   "Phong interpolates them, Gouraud lights them at the vertices.")
@click.option("--mode", type=click.Choice(MODES, case_sensitive=False), default=None,
              help="Surface-rendering method. [default: gouraud, or phong when normals are given]")
@click.option("--size", type=Size(), default=None,
              help="Image size in pixels. [default: 800x600 with MESH, just enough for --xy]")
@click.option("--json", "as_json", is_flag=True, help="Print the trace as JSON (every number at full precision).")
@click.option("--csv", "as_csv", is_flag=True, help="Print one CSV row per pixel (full precision).")
@click.option("--png", type=click.Path(dir_okay=False),
              help="Also write a zoomed pixel grid: pixel centres, the edges, span ends x4 (red) and x5 "
                   "(blue), covered pixels in their colour. Its path goes to stderr (stdout carries the table).")
@click.option("--zoom", type=click.IntRange(2, 200), default=None,
              help="Screen pixels per image pixel in --png. [default: fit about 1200 px]")
@surface_options
@camera_options
@lighting_options
def trace(mesh, face, xy, intensities, vertex_normals, mode, size, as_json, as_csv, png, zoom, **opts):
    """Show the scan conversion of one polygon step by step, in the lecture's notation.

    \b
    The edge table (per edge: y range, x at the first scan-line centre, dx/dy, the attribute
    and its step per line), then per scan-line the active edges, the span ends x4, x5 with
    I4, I5 (N4, N5 for Phong) and every pixel's Ip (Phong: the interpolated N, N/|N| and I).
    The numbers are the renderer's own: the draw kernel writes them down as it draws.

    Trace face --face of MESH under the same camera and lights as `shade render`, or a
    triangle given in screen coordinates with --xy and --I or --N (screen interpolation, the
    distant viewer, one light toward (-1,1,1) unless --light is given).
    """
    from shade.views.trace import trace as trace_face, trace_triangle

    if as_json and as_csv:
        raise click.UsageError("choose one of --json and --csv")
    if mesh is None:
        ctx = click.get_current_context()
        given = [n for n in opts if ctx.get_parameter_source(n) == click.core.ParameterSource.COMMANDLINE
                 and n in MESH_ONLY]
        if given:
            raise click.UsageError(f"--{given[0].replace('_', '-')} applies to a face of a MESH, not to an --xy "
                                   "triangle (which has no camera)")
    if png:
        check_picture(png, "--png")
    if mesh is None and intensities:
        ctx = click.get_current_context()
        lit = [n for n in LIGHTING if ctx.get_parameter_source(n) == click.core.ParameterSource.COMMANDLINE]
        if lit:
            raise click.UsageError(f"--{lit[0].replace('_', '-')} has no effect on given intensities (--I); "
                                   "give normals (--N) to light the triangle")
    # a face of MESH: the options of shade render; a --xy triangle: the lighting ones only
    o = build_options(opts, **({} if mesh is None else dict(mode=mode or "gouraud", size=size or (800, 600))))
    if mesh is not None:
        if xy or intensities or vertex_normals:
            raise click.UsageError("give MESH --face N, or a triangle with --xy, not both")
        if face is None:
            raise click.UsageError("which face? add --face N (the index of a face of MESH)")
        t = trace_face(mesh, face, mode=o.mode, size=o.size, options=o)
    else:
        if xy is None:
            raise click.UsageError("give MESH --face N, or a screen triangle with --xy x0,y0,x1,y1,x2,y2")
        if face is not None:
            raise click.UsageError("--face needs a MESH")
        if vertex_normals and len(vertex_normals) != 3:
            raise click.BadParameter(f"give --N three times, one per vertex (got {len(vertex_normals)})",
                                     param_hint="'--N'")
        if bool(intensities) == bool(vertex_normals):
            raise click.UsageError("give the vertex intensities (--I I0,I1,I2) or the normals (--N three times)")
        t = trace_triangle(((xy[0], xy[1]), (xy[2], xy[3]), (xy[4], xy[5])), intensities=intensities,
                           normals=vertex_normals or None, mode=mode, size=size, lights=o.lights,
                           material=o.material, ambient=o.ambient, specular=o.specular, two_sided=o.two_sided,
                           flat_at=o.flat_at)
    click.echo(t.to_json() if as_json else t.to_csv() if as_csv else t.table(), nl=not as_csv)
    if png:
        click.echo(t.save_png(png, zoom), err=True)
