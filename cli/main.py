"""`shade`: thin click layer over the shade library. Parse, call shade.render, report.

Heavy imports (numba, trimesh) happen inside the commands, so `shade --help` stays instant.
"""
from __future__ import annotations

import os
import sys
from importlib import metadata

import click

from .params import Atten, Color, LightSpec, Number, Size, Vec3

MODES = ("flat", "gouraud", "phong")


class ShadeGroup(click.Group):
    """Every error is one `Error: ...` line on stderr: exit 2 for usage, 1 for failures."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra) or 0
        except click.exceptions.NoArgsIsHelpError as exc:
            click.echo(exc.ctx.get_help() if exc.ctx else str(exc))
            code = 2
        except click.UsageError as exc:
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx else ""
            click.echo(f"Error: {exc.format_message()}{hint}", err=True)
            code = exc.exit_code
        except click.ClickException as exc:
            click.echo(f"Error: {exc.format_message()}", err=True)
            code = exc.exit_code
        except click.exceptions.Exit as exc:
            code = exc.exit_code
        except (click.Abort, KeyboardInterrupt):
            click.echo("Error: interrupted", err=True)
            code = 130
        except Exception as exc:
            from shade.errors import ShadeError

            if not isinstance(exc, ShadeError):
                raise
            click.echo(f"Error: {exc}", err=True)
            code = 1
        if standalone_mode:
            sys.exit(code)
        return code


def _version() -> str:
    try:
        return metadata.version("shade")
    except metadata.PackageNotFoundError:
        return "unknown"


@click.group(cls=ShadeGroup, context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(_version(), "--version", prog_name="shade")
def cli():
    """Render triangle meshes on the CPU with flat, Gouraud or Phong shading.

    \b
      flat     one intensity per triangle, lit at its centroid with the face normal
      gouraud  intensities lit at the vertices, interpolated along edges and spans
      phong    normals interpolated, renormalised and lit at every pixel

    Start with: shade render MESH --mode phong
    """


@cli.command(epilog="""\b
Examples:
  shade render meshes/knot.obj                         # Phong, 800x600, knot_phong.png
  shade render bunny.obj --mode gouraud -o g.png --size 1024x1024
  shade render sphere.obj --light point:3,3,3 --light dir:0,-1,0:0.3 --ks 0 --ns 8
  shade render mesh.ply --eye 0,0,5 --target 0,0,0 --fov 40 -o linear.npy
""")
@click.argument("mesh", metavar="MESH")
@click.option("--mode", type=click.Choice(MODES), default="phong", show_default=True,
              help="Surface-rendering method.")
@click.option("--interp", type=click.Choice(("perspective", "screen")), default="perspective", show_default=True,
              help="perspective: attribute/w and 1/w interpolated (OpenGL 'smooth'); "
                   "screen: linear in screen space, the lecture's formulas.")
@click.option("--normals", type=click.Choice(("mean", "area", "angle", "file")), default="mean", show_default=True,
              help="Vertex normals: mean of the unit face normals (the lecture's), area- or "
                   "angle-weighted, or those stored in the file.")
@click.option("--size", type=Size(), default="800x600", show_default=True, help="Image size in pixels.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Output file: .png (8-bit RGB) or .npy (float32 linear image + <stem>_mask.npy). "
                   "[default: <mesh stem>_<mode>.png]")
@click.option("--eye", type=Vec3(), help="Camera position. [default: framed from --azimuth/--elevation]")
@click.option("--target", type=Vec3(), help="Point looked at. [default: bounding-box centre]")
@click.option("--up", type=Vec3(), default="0,1,0", show_default=True, help="Up direction (gluLookAt).")
@click.option("--fov", type=Number(0, 180, True, True), default=35.0, show_default=True, help="Vertical field of view, degrees.")
@click.option("--near", type=Number(0, low_open=True), help="Near clipping distance. [default: from the bounding box]")
@click.option("--far", type=Number(0, low_open=True), help="Far clipping distance. [default: from the bounding box]")
@click.option("--azimuth", type=Number(), default=30.0, show_default=True,
              help="Auto-framing: degrees about +Y, from +Z toward +X.")
@click.option("--elevation", type=Number(), default=20.0, show_default=True,
              help="Auto-framing: degrees above the horizontal.")
@click.option("--light", "lights", type=LightSpec(), multiple=True,
              help="Add a light (repeatable): point:x,y,z[:r,g,b], dir:dx,dy,dz[:r,g,b] (the direction "
                   "the light travels) or spot:x,y,z:dx,dy,dz:cutoff[:exponent[:r,g,b]]. "
                   "[default: one white directional light from the camera's upper left]")
@click.option("--atten", type=Atten(), default="1,0,0", show_default=True,
              help="Point/spot attenuation a0,a1,a2: fatt = min(1, 1/(a0 + a1 d + a2 d^2)).")
@click.option("--ambient", type=Color(), default="0.2", show_default=True, help="Ambient intensity Ia.")
@click.option("--ka", type=Color(), default="0.8", show_default=True, help="Ambient reflectance.")
@click.option("--kd", type=Color(), default="0.8", show_default=True, help="Diffuse reflectance.")
@click.option("--ks", type=Color(), default="0.5", show_default=True, help="Specular reflectance.")
@click.option("--ns", type=Number(0), default=32.0, show_default=True, help="Specular exponent.")
@click.option("--specular", type=click.Choice(("phong", "blinn")), default="phong", show_default=True,
              help="phong: max(V.R,0)^ns (the lecture's); blinn: max(N.H,0)^ns (OpenGL fixed function).")
@click.option("--viewer", type=click.Choice(("local", "infinite")), default="local", show_default=True,
              help="local: V = normalize(eye - P); infinite: one constant V (the distant viewer).")
@click.option("--two-sided", is_flag=True, help="Flip N toward the viewer where N.V < 0.")
@click.option("--cull", type=click.Choice(("none", "back", "front")), default="none", show_default=True,
              help="Skip back- or front-facing triangles (CCW = front).")
@click.option("--background", type=Color(high=1.0), default="0", show_default=True, help="Background colour in [0, 1].")
@click.option("--threads", type=click.IntRange(1, 256), default=None,
              help="Render threads. [default: all cores] The pixels are the same for any number.")
@click.option("--max-pixels", type=click.IntRange(1), default=64_000_000, show_default=True,
              help="Refuse images larger than this (25 bytes of buffers per pixel: the default cap is "
                   "about 1.5 GiB).")
@click.option("--png-compression", type=click.IntRange(0, 9), default=1, show_default=True,
              help="zlib level for .png: 0 fastest and largest, 9 smallest and slowest.")
@click.option("-v", "--verbose", is_flag=True, help="Report counts (faces drawn, clipped, culled...) on stderr.")
def render(mesh, mode, interp, normals, size, output, eye, target, up, fov, near, far, azimuth,
           elevation, lights, atten, ambient, ka, kd, ks, ns, specular, viewer, two_sided, cull,
           background, threads, max_pixels, png_compression, verbose):
    """Render MESH (any file trimesh reads: OBJ, PLY, STL, OFF, GLB/glTF ...) to an image.

    Prints the path of each file written on stdout.
    """
    import shade
    from shade.errors import ShadeError
    from shade.framebuffer import FORMATS

    if output is None:
        output = f"{os.path.splitext(os.path.basename(mesh))[0]}_{mode}.png"
    ext = os.path.splitext(output)[1].lower()
    if ext not in FORMATS:  # checked here too, so that a bad name fails before the render
        raise click.BadParameter(f"{output!r} must end in {' or '.join(FORMATS)}", param_hint="'-o' / '--output'")
    if os.path.exists(mesh) and os.path.exists(output) and os.path.samefile(mesh, output):
        raise ShadeError(f"output {output} is the input mesh; choose another -o")
    if near is not None and far is not None and far <= near:
        raise click.BadParameter(f"far ({far:g}) must be greater than near ({near:g})", param_hint="'--far'")
    folder = os.path.dirname(os.path.abspath(output))
    if not os.path.isdir(folder):
        raise ShadeError(f"output folder does not exist: {folder}")
    light_objs = None
    if lights:
        light_objs = []
        for spec in lights:
            kind, vec, Il = spec[:3]
            if kind == "point":
                light_objs.append(shade.PointLight(position=vec, Il=Il, atten=atten))
            elif kind == "dir":
                light_objs.append(shade.DirectionalLight(direction=vec, Il=Il))
            else:
                light_objs.append(shade.SpotLight(position=vec, direction=spec[3], cutoff=spec[4],
                                                  exponent=spec[5], Il=Il, atten=atten))
    camera = shade.Camera(eye=eye, target=target, up=up, fov=fov, near=near, far=far,
                          azimuth=azimuth, elevation=elevation)
    loaded = shade.load_mesh(mesh, normals=normals)
    image = shade.render(loaded, mode=mode, size=size, camera=camera, lights=light_objs,
                         material=shade.Material(ka=ka, kd=kd, ks=ks, ns=ns), ambient=ambient,
                         interp=interp, specular=specular, viewer=viewer, two_sided=two_sided, cull=cull,
                         background=background, threads=threads, max_pixels=max_pixels)
    _report(mesh, loaded, image.stats, two_sided, verbose)
    for path in image.save(output, png_compression=png_compression):
        click.echo(path)


def _report(path, mesh, s, two_sided, verbose):
    """Counts on stderr with -v; warnings (an empty image, mixed winding) always."""
    d = mesh.diagnostics
    if verbose:
        for note in mesh.notes:
            click.echo(f"note: {path}: {note} (rendered without it)", err=True)
        click.echo(f"{len(mesh.vertices)} vertices, {s['faces']} faces: {d['zero_area_faces']} of zero area, "
                   f"{d['duplicate_faces']} duplicates; edges: {d['boundary_edges']} boundary, "
                   f"{d['non_manifold_edges']} non-manifold, {d['inconsistent_edges']} with mixed winding", err=True)
        click.echo(f"{s['faces']} faces: {s['drawn']} drawn, {s['clipped']} clipped, {s['outside']} outside, "
                   f"{s['culled']} culled, {s['degenerate']} degenerate, {s['empty']} between pixel centres; "
                   f"{s['fragments']} fragments, {s['pixels']} pixels covered", err=True)
    if d["inconsistent_edges"] and not two_sided:
        click.echo(f"warning: {path}: {d['inconsistent_edges']} edges join faces of opposite winding, so some "
                   "faces are lit from behind; --two-sided lights both sides", err=True)
    if s["pixels"] == 0:
        if d["zero_area_faces"] == s["faces"]:
            why = "every face has zero area (all vertices on a line or a point?)"
        elif s["outside"] + s["culled"] == s["faces"]:
            why = (f"{s['outside']} faces lie outside the view and {s['culled']} were culled; "
                   "check --eye, --target, --near and --far")
        else:
            why = "no face covers a pixel centre; try a larger --size or move the camera closer"
        click.echo(f"warning: the image is empty: {why}", err=True)


@cli.command()
def warmup():
    """Compile every kernel now (about 20 s, once), so that no render waits for the compiler.

    The compiled kernels are kept in a per-user cache folder named by a hash of the kernel
    sources (~/.cache/shade, or NUMBA_CACHE_DIR when set). Reports the time on stderr.
    """
    import time

    import shade

    t = time.perf_counter()
    times = shade.warmup()
    parts = ", ".join(f"{k} {times[k]:.1f} s" for k in ("flat", "gouraud", "phong", "resolve"))
    click.echo(f"kernels ready in {time.perf_counter() - t:.1f} s ({parts}); cache: {times['cache']}", err=True)


def main():
    cli(prog_name="shade")
