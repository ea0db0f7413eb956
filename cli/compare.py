"""`shade compare`: the grid of modes x tessellation levels (shade.views.compare), one command."""
from __future__ import annotations


import click

from .options import (build_options, camera_options, check_picture, compile_note, grid_surface_options, modes_option,
                      lighting_options, overlay_option)
from .app import check_output
from .params import Size


class _List(click.ParamType):
    """A comma list checked by the library's parser (its ShadeError becomes a usage error)."""

    def __init__(self, parser: str, name: str):
        self.parser, self.name = parser, name

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        from shade.errors import ShadeError
        from shade.views import compare as views

        try:
            return getattr(views, self.parser)(value)
        except ShadeError as exc:
            self.fail(str(exc), param, ctx)


@click.command(short_help="A labelled grid of modes (columns) x tessellation levels (rows).", epilog="""\b
Examples:
  shade compare sphere:2 --levels 1,0.25,4      # icospheres of 320, 80 and 1280 triangles
  shade compare meshes/knot.obj                 # the knot as given and decimated to a quarter
  shade compare torus:16,8 --modes gouraud,phong --overlay edges
  shade compare bunny.ply --levels 1,0.1,0.01 --size 320x240 -o bunny_grid.png
""")
@click.argument("mesh", metavar="MESH")
@modes_option("--modes", "--mode", default=("flat", "gouraud", "phong"), help="Columns: surface-rendering methods.")
@click.option("--levels", type=_List("parse_levels", "F,..."), default="1,0.25", show_default=True,
              help="Rows: face-count factors relative to MESH as given (1 = as given, 0.25 = about a "
                   "quarter of the faces, 4 = about four times as many).")
@click.option("--size", type=Size(), default="240x180", show_default=True, help="Size of each cell in pixels.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Output .png. [default: <mesh stem>_compare.png]")
@overlay_option
@grid_surface_options
@camera_options
@lighting_options
def compare(mesh, modes, levels, size, output, overlay, **opts):
    """Draw MESH in a labelled grid: one column per mode, one row per tessellation level, each
    cell labelled with its mode and triangle count. The lecture's flat / Gouraud / Phong figure.
    Flat has two columns: "flat" lit at each triangle's centroid with the face normal, and
    "flat (vertex)" at its last (provoking) vertex with that vertex's normal, as OpenGL's GL_FLAT.

    \b
    How a level f is made:
      built-in shape (sphere:K, torus:NU,NV)  the same shape regenerated on the exact surface
                                              with about f times the faces (sphere:3 at 0.25 is sphere:2)
      a file, or a shape without that level   f < 1: quadric decimation to round(f x faces);
                                              f > 1, a power of 4: log4 f passes of Loop subdivision
                                              (x4 faces each; it also rounds the shape off)

    Every cell uses the same camera, resolved once from MESH as given (so a decimated level
    cannot move it), and the same lights. The camera and lighting options are those of
    'shade render'. Prints the path written on stdout; a note per level and per cell on stderr.
    """
    from shade.loaders import stem
    from shade.views.compare import compare as make_grid

    if output is None:
        output = f"{stem(mesh)}_compare.png"
    check_picture(output, "-o' / '--output")
    check_output(mesh, output)
    options = build_options(opts, size=size)
    compile_note(modes)
    grid = make_grid(mesh, modes=modes, levels=levels, size=size, overlay=overlay,
                     progress=lambda text: click.echo(text, err=True), options=options)
    for path in grid.save(output):
        click.echo(path)
