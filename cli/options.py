"""Option groups shared by the commands that render (render, compare, trace, error, turntable,
batch), and the one function that turns their values into a shade.Options (build_options).
The choices and limits are the library's (shade.options), never copies."""
from __future__ import annotations

import click
from shade.options import (BYTES_PER_PIXEL, CAMERA_KEYS, CULL, FLAT_AT, HARD_MAX_PIXELS, INTERP, MAX_PIXELS,
                           MAX_THREADS, MODES, NORMALS, SPECULAR, VIEWER)

from .params import Atten, Color, LightSpec, Number, Vec3


class ModeList(click.ParamType):
    """Modes, comma-separated (flat,phong), in any case: each one of MODES, none twice; the
    lower-case names go on (shade.views.compare.parse_modes checks them)."""

    name = "modes"

    def get_metavar(self, param, ctx=None):
        return f"[{'|'.join(MODES)}],..."

    def convert(self, value, param, ctx):
        if isinstance(value, (tuple, list)):  # already converted
            return tuple(value)
        from shade.errors import ShadeError
        from shade.views.compare import parse_modes

        try:
            return parse_modes([p.strip().lower() for p in str(value).split(",")])
        except ShadeError as exc:
            raise click.BadParameter(str(exc), ctx, param, param_hint=param and f"'{param.opts[0]}'") from None


def modes_option(*names, default=("phong",), help=""):
    """The one way a command takes several modes: the option repeated (--mode flat --mode phong),
    comma-separated (--modes flat,phong) or both, under either name; names[0] is the one
    messages name."""
    def flatten(ctx, param, value):
        from shade.errors import ShadeError
        from shade.views.compare import parse_modes

        try:
            return parse_modes([m for v in value for m in v]) if value else default
        except ShadeError as exc:
            raise click.BadParameter(str(exc), ctx, param, param_hint=f"'{param.opts[0]}'") from None

    return click.option(*names, "modes", type=ModeList(), multiple=True, callback=flatten,
                        help=f"{help} Comma-separated or repeated, in any case. [default: {','.join(default)}]")


def _stack(*options):
    def apply(f):
        for option in reversed(options):
            f = option(f)
        return f
    return apply


camera_options = _stack(
    click.option("--eye", type=Vec3(), help="Camera position. [default: framed from --azimuth/--elevation]"),
    click.option("--target", type=Vec3(), help="Point looked at. [default: bounding-box centre]"),
    click.option("--up", type=Vec3(), default="0,1,0", show_default=True, help="Up direction (gluLookAt)."),
    click.option("--fov", type=Number(0, 180, True, True), default=35.0, show_default=True, metavar="DEG",
                 help="Vertical field of view, degrees."),
    click.option("--near", type=Number(0, low_open=True), metavar="DIST",
                 help="Near clipping distance. [default: from the bounding box]"),
    click.option("--far", type=Number(0, low_open=True), metavar="DIST",
                 help="Far clipping distance. [default: from the bounding box]"),
    click.option("--azimuth", type=Number(), default=30.0, show_default=True, metavar="DEG",
                 help="Auto-framing: degrees about +Y, from +Z toward +X."),
    click.option("--elevation", type=Number(), default=20.0, show_default=True, metavar="DEG",
                 help="Auto-framing: degrees above the horizontal."),
    click.option("--fit", type=Number(0, 1, high_open=True), metavar="FRACTION",
                 help="Auto-framing tight on the vertices, centred, leaving this fraction of the half-frame "
                      "free (0.05: 5% margins). [default: the bounding sphere with 10% to spare]"),
    click.option("--ortho/--no-ortho", default=False,
                 help="Orthographic projection (glOrtho): half-height |target - eye| tan(fov/2), or fitted "
                      "with --fit."),
)

lighting_options = _stack(
    # the light types' forms and notes: shade.lighting.light_forms(notes=True), written out because
    # --help loads no numpy (tests/test_light_types.py checks that they agree)
    click.option("--light", "lights", type=LightSpec(), multiple=True,
                 help="Add a light (repeatable): point:x,y,z[:r,g,b], dir:dx,dy,dz[:r,g,b] (the direction "
                      "the light travels), spot:x,y,z:dx,dy,dz:cutoff[:exponent[:r,g,b]] or "
                      "headlight[:r,g,b] (a directional light along the view, attached to the camera). "
                      "[default: one white directional light from the camera's upper left]"),
    click.option("--atten", type=Atten(), default="1,0,0", show_default=True,
                 help="Point/spot attenuation a0,a1,a2: fatt = min(1, 1/(a0 + a1 d + a2 d^2))."),
    click.option("--ambient", type=Color(), default="0.2", show_default=True, help="Ambient intensity Ia."),
    click.option("--ka", type=Color(), help="Ambient reflectance. [default: the file's material, else 0.8]"),
    click.option("--kd", type=Color(),
                 help="Diffuse reflectance; replaces the file's colours too. [default: the file's vertex colours "
                      "or material, else 0.8]"),
    click.option("--ks", type=Color(), help="Specular reflectance. [default: the file's material, else 0.5]"),
    click.option("--ns", type=Number(0), help="Specular exponent. [default: the file's material, else 32]"),
    click.option("--specular", type=click.Choice(SPECULAR), default=SPECULAR[0], show_default=True,
                 help="phong: max(V.R,0)^ns (the lecture's); blinn: max(N.H,0)^ns (OpenGL fixed function)."),
    click.option("--viewer", type=click.Choice(VIEWER), default=VIEWER[0], show_default=True,
                 help="local: V = normalize(eye - P); infinite: one constant V (the distant viewer)."),
    click.option("--two-sided/--no-two-sided", default=False, help="Flip N toward the viewer where N.V < 0."),
)

flat_at_option = click.option(
    "--flat-at", type=click.Choice(FLAT_AT), default=FLAT_AT[0], show_default=True,
    help="Where flat lights each triangle: centroid: at (v0+v1+v2)/3 with the face normal Nf (the lecture's); "
         "vertex: at its last (provoking) vertex with that vertex's own normal Nv and colour (OpenGL's GL_FLAT).")

_surface = (
    click.option("--interp", type=click.Choice(INTERP), default=INTERP[0],
                 show_default=True,
                 help="perspective: attribute/w and 1/w interpolated (OpenGL 'smooth'); "
                      "screen: linear in screen space, the lecture's formulas."),
    click.option("--normals", type=click.Choice(NORMALS), default=NORMALS[0],
                 show_default=True,
                 help="Vertex normals: mean of the unit face normals (the lecture's), area- or "
                      "angle-weighted, or those stored in the file."),
    click.option("--crease", type=Number(0, 180), default=None, metavar="DEG",
                 help="Keep edges sharper than DEG degrees hard: each vertex is split per group of faces "
                      "whose normals lie within DEG of each other (CAD parts, cubes). [default: all smooth]"),
    click.option("--cull", type=click.Choice(CULL), default=CULL[0], show_default=True,
                 help="Skip back- or front-facing triangles (CCW = front)."),
    click.option("--background", type=Color(high=1.0), default="0", show_default=True,
                 help="Background colour in [0, 1]."),
    click.option("--threads", type=click.IntRange(1, MAX_THREADS), default=None,
                 help="Render threads. [default: all cores] The pixels are the same for any number."),
    click.option("--max-pixels", type=click.IntRange(1, HARD_MAX_PIXELS), default=MAX_PIXELS, show_default=True,
                 help=f"Refuse images larger than this ({BYTES_PER_PIXEL} bytes of buffers per pixel: the default "
                      f"cap is about {MAX_PIXELS * BYTES_PER_PIXEL / 2**30:.1f} GiB; at most "
                      f"2^{HARD_MAX_PIXELS.bit_length() - 1}, {HARD_MAX_PIXELS * BYTES_PER_PIXEL / 2**40:.0f} TiB, "
                      "more than a 64-bit process can address)."),
)
surface_options = _stack(flat_at_option, *_surface)
grid_surface_options = _stack(*_surface)  # shade compare draws flat both ways, side by side: no --flat-at


def _reword(options, **helps):
    """The option group `options` with some helps (by parameter name) worded for another command."""
    def apply(f):
        f = options(f)
        for param in f.__click_params__:  # this command's own Option objects
            param.help = helps.get(param.name, param.help)
        return f
    return apply


# shade error draws built-in icospheres: no file, so no file's normals, colours or material
sphere_surface_options = _reword(
    surface_options,
    normals="Vertex normals: mean of the unit face normals (the lecture's), area- or angle-weighted, or file: "
            "the exact normals of the sphere (the unit vertex positions).",
    crease="Keep edges sharper than DEG degrees hard: each vertex is split per group of faces whose normals "
           "lie within DEG of each other; below an icosphere's dihedral angles Gouraud and Phong turn flat. "
           "[default: all smooth]")
sphere_lighting_options = _reword(
    lighting_options, ka="Ambient reflectance. [default: 0.8]", kd="Diffuse reflectance. [default: 0.8]",
    ks="Specular reflectance. [default: 0.5]", ns="Specular exponent. [default: 32]")

overlay_option = click.option(
    "--overlay", type=click.Choice(("edges", "normals")), multiple=True,
    help="Draw over the shaded image (repeatable): edges = the boundary of every visible triangle's "
         "pixels; normals = vertex normals as short lines (yellow), face normals at the centroids (cyan).")

CAMERA = CAMERA_KEYS
LIGHTING = ("lights", "atten", "ambient", "ka", "kd", "ks", "ns", "specular", "viewer", "two_sided")
SURFACE = ("interp", "normals", "crease", "cull", "background", "threads", "max_pixels")
OPTIONAL = ("flat_at",)  # what some commands leave out (grid_surface_options): the default there


def check_picture(path, hint: str) -> None:
    """Refuse, before any work, a picture output that is not .png or lies in a missing folder."""
    import os

    from shade.errors import ShadeError

    if os.path.splitext(path)[1].lower() != ".png":
        raise click.BadParameter(f"{path!r} must end in .png", param_hint=f"'{hint}'")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ShadeError(f"output folder does not exist: {folder}")


def compile_note(modes, mesh=None, options=None) -> None:
    """One line on a terminal's stderr before a first render waits for the compiler: the kernels
    of `modes` that Numba's cache lacks (about 9 s each, plus 5 s of shared kernels: a first
    Phong render took 13.9 s, whole process, benchmarks/results/bench_compile_after.md), for the
    attribute layout of `mesh` drawn with `options` when they are known (a texture, vertex colours
    that --kd does not replace), else the usual one."""
    import sys

    from shade.warmup import cold_kernels, compile_ahead

    compile_ahead(modes, options, mesh)  # on both cores: the lighting (light_row) in a child process
    if not sys.stderr.isatty():
        return

    textured = mesh is not None and mesh.uv is not None
    varying = mesh is not None and mesh.vertex_kd is not None and (options is None or options.material.kd is None)
    cold = cold_kernels(modes, textured=textured, varying=varying)
    if cold:
        names = cold[0] if len(cold) == 1 else f"{', '.join(cold[:-1])} and {cold[-1]}"
        click.echo(f"compiling the {names} kernels, once: about "
                   f"{5 + 9 * len(cold)} s ('shade warmup' compiles them all)", err=True)


def build_options(opts: dict, **fields):
    """The one place the command line makes its shade.Options: remove the camera, lighting and
    surface options from `opts` (a command's keyword arguments, named as its flags) and make them,
    with `fields` (mode, size, ssaa, aux: the command's own), one Options (Options.from_record,
    which gives --atten to every point and spot light). threads and max_pixels are this command
    line's, never a record's."""
    near, far = opts.get("near"), opts.get("far")
    if near is not None and far is not None and far <= near:
        raise click.BadParameter(f"far ({far:g}) must be greater than near ({near:g})", param_hint="'--far'")
    from shade.lighting import check_lights
    from shade.options import MACHINE_KEYS, Options

    check_lights(len(opts.get("lights") or ()), "--light")  # before any mesh is loaded
    values = {k: opts.pop(k) for k in CAMERA + LIGHTING + SURFACE}
    values.update({k: opts.pop(k) for k in OPTIONAL if k in opts})
    machine = {k: values.pop(k) for k in MACHINE_KEYS}
    return Options.from_record(values, **machine, **fields)
