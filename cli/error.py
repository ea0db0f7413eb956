"""`shade error`: each mode on icospheres of rising level against the exact analytic sphere."""
from __future__ import annotations

import json
import os

import click

from .options import (build_options, camera_options, check_picture, compile_note, modes_option,
                      sphere_lighting_options, sphere_surface_options)
from .params import Number, Size
from shade.options import MAX_SPHERE


class Levels(click.ParamType):
    """K1,K2,...: distinct sphere subdivision levels 0..9."""

    name = "K,K,..."

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            levels = tuple(int(p) for p in value.split(","))
        except ValueError:
            self.fail(f"{value!r} is not a comma-separated list of whole numbers, e.g. 1,2,3,4", param, ctx)
        for k in levels:
            if not 0 <= k <= MAX_SPHERE:
                self.fail(f"level {k} is outside 0..{MAX_SPHERE} (sphere:K has 20 * 4^K faces)", param, ctx)
            if levels.count(k) > 1:
                self.fail(f"level {k} is listed twice", param, ctx)
        return levels


@click.command("error", short_help="Each mode on icospheres against the exact sphere: heat maps, PSNR, profiles.",
               epilog="""\b
Examples:
  shade error                                  # error.png: 4 levels x 3 modes, and the table
  shade error --profile 60                     # also error_profile.png: scan-line 60 at level 1
  shade error --levels 2,4 --modes gouraud,phong --scale 0.05 -o gp.png
  shade error --normals file --json            # exact vertex normals; the table as JSON
  shade error --light point:3,3,3 --ns 100 --specular blinn
""")
@click.option("--levels", type=Levels(), default="1,2,3,4", show_default=True,
              help="Sphere subdivision levels K: the icosphere sphere:K has 20 * 4^K faces.")
@modes_option("--modes", "--mode", default=("flat", "gouraud", "phong"), help="Modes to compare.")
@click.option("--size", type=Size(), default="200x150", show_default=True, help="Size of each cell in pixels.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default="error.png", show_default=True,
              help="The heat-map grid (.png).")
@click.option("--profile", "profile_row", type=click.IntRange(0), default=None, metavar="ROW",
              help="Also plot scan-line ROW (0 = top) to <output stem>_profile.png: grey intensity "
                   "(mean of RGB) of each mode and of the exact sphere, and its first difference.")
@click.option("--profile-level", type=click.IntRange(0, MAX_SPHERE), default=None, metavar="K",
              help="The level the profile shows. [default: the first of --levels]")
@click.option("--scale", type=Number(0, low_open=True), default=None, metavar="MAX",
              help="Error that maps to the top of the colour scale. [default: the largest error]")
@click.option("--json", "as_json", is_flag=True,
              help="Print the table (and the files written) as one JSON object instead of text.")
@sphere_surface_options
@camera_options
@sphere_lighting_options
def error(levels, modes, size, output, profile_row, profile_level, scale, as_json, **opts):
    """How far each surface-rendering method is from the truth: the icosphere sphere:K (vertices
    on the unit sphere) rendered flat, Gouraud and Phong against the analytic sphere, ray-cast
    through every pixel centre and lit by the same lighting kernel with the exact normals.

    \b
    The grid (rows = levels, columns = modes) shows per pixel |I - I_exact| (max over RGB)
    through the inferno colours on one shared scale, from black (no error) to pale yellow; grey
    marks pixels inside one silhouette only (the polyhedron is inscribed in the sphere), white
    lies outside both. Look for:
      flat     every facet, errors growing with the intensity's slope
      gouraud  the highlight, smeared or missed where it falls inside a triangle
      phong    what is left: small, and falling fastest with the level
    The profile (--profile ROW) shows where Mach bands come from: Gouraud's intensity is
    continuous, but its slope (the first difference) jumps at every polygon edge; flat's
    intensity itself jumps.

    Every cell sees one camera (auto-framed on the unit ball unless --eye is given) and one
    set of lights. Prints the table on stdout (level, faces, mode, PSNR = 20 log10(1/RMS) dB,
    RMS and max error over the pixels both cover, pixels in one silhouette only), then the
    paths of the files written.
    """
    from shade.views.error import error_maps, heatmap, profile

    check_picture(output, "-o' / '--output")
    W, H = size
    if profile_row is not None and profile_row >= H:
        raise click.BadParameter(f"row {profile_row} is outside the {W}x{H} cells; choose a row from 0 to {H - 1}",
                                 param_hint="'--profile'")
    if profile_level is not None and profile_level not in levels:
        raise click.BadParameter(f"level {profile_level} is not among --levels {','.join(map(str, levels))}",
                                 param_hint="'--profile-level'")
    if profile_level is not None and profile_row is None:
        raise click.UsageError("--profile-level needs --profile ROW")

    compile_note(modes)
    maps = error_maps(levels, modes, size, options=build_options(opts, size=size))
    prof = None if profile_row is None else profile(maps, profile_row, profile_level)  # errors before any write
    picture = heatmap(maps, scale)
    files = [picture.save(output)]
    if prof is not None:
        files.append(prof.save(os.path.splitext(output)[0] + "_profile.png"))

    rows = maps.rows()
    if as_json:
        v = maps.view
        click.echo(json.dumps(dict(
            size=[W, H], scale=picture.scale, rows=rows, files=files,
            camera=dict(eye=v.eye.tolist(), target=v.target.tolist(), up=v.up.tolist(), fov=v.fov,
                        near=v.near, far=v.far)), indent=1))
        return
    click.echo(f"{'level':>5} {'faces':>7}  {'mode':<8} {'PSNR dB':>8} {'RMS':>9} {'max err':>9} {'mismatch px':>11}")
    for r in rows:
        psnr = "inf" if r["psnr_db"] is None else f"{r['psnr_db']:.2f}"
        click.echo(f"{r['level']:>5} {r['faces']:>7}  {r['mode']:<8} {psnr:>8} {r['rms']:>9.6f} "
                   f"{r['max_error']:>9.6f} {r['mismatched_pixels']:>11}")
    source = "the largest error" if scale is None else "--scale"
    click.echo(f"colour scale 0 .. {picture.scale:.4g} ({source})", err=True)
    for path in files:
        click.echo(path)
